//! How a set recursion runs: its iteration cap, what reaching the cap means, and who
//! hears of each iteration (a progress display on long computations).

/// Iteration cap of the set recursions (Ω_max, Ω_s, Ω_s^H), and the largest accepted
/// `outer.max_iterations`. Each iteration is cheap; plants whose sets need more are
/// ill-conditioned and better rescaled.
pub const MAX_SET_ITERATIONS: usize = 1000;

/// Work budget of the growing set recursions (C_N by Procedure 2.3, Ω_s by Procedure
/// 2.4): the sum over their iterations of `rows² · n · k`, a proxy for the redundancy
/// removal each step runs (one LP over about `rows` rows for each of the `k · rows`
/// candidate rows, `k` the pre-images a step intersects: one per model vertex, for Ω_s
/// one per model vertex and saturation pattern). The 6-state truck (k = 4) reaches its
/// C_3 (after 126, 266, 556 rows) at 9.5e6, about 8 s in release; the step from C_3 (1052
/// rows, another 30 s) would bring it to 3.6e7 and is refused. A 4-state Ω_s with three
/// model vertices that grows by 20 % a step (the hostile reproducer
/// omega-s-recursion-hang.toml) stops after about 5 s instead of running on for minutes.
pub const SET_WORK_BUDGET: f64 = 2e7;

/// The budget bookkeeping of one recursion.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Work(f64);

impl Work {
    /// Charges one iteration on a set of `rows` rows in `n` dimensions whose step
    /// intersects `preimages` pre-images; past the budget, the error for `what` with
    /// `hint`.
    pub(crate) fn charge(
        &mut self,
        what: &str,
        iteration: usize,
        (rows, n, preimages): (usize, usize, usize),
        hint: &str,
    ) -> Result<(), super::SetError> {
        self.0 += (rows as f64).powi(2) * n as f64 * preimages.max(1) as f64;
        if self.0 > SET_WORK_BUDGET {
            return Err(super::SetError::TooComplex {
                what: what.into(),
                iteration,
                rows,
                work: self.0,
                budget: SET_WORK_BUDGET,
                hint: hint.into(),
            });
        }
        Ok(())
    }
}

/// Receives one call per iteration of a set recursion. Called from the thread that runs
/// the recursion; `Sync` so that options can be shared with parallel helpers.
pub trait Observer: Sync {
    /// `what` (e.g. "Ω_s"), the iteration index and the row count of the current set.
    fn iteration(&self, what: &str, iteration: usize, rows: usize);
}

/// An observer that ignores everything.
pub struct Silent;

impl Observer for Silent {
    fn iteration(&self, _what: &str, _iteration: usize, _rows: usize) {}
}

/// What Procedure 2.4 does when its iteration cap is reached before the sequence C_i
/// becomes stationary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtCap {
    /// Fail with [`super::SetError::NoConvergence`]: the caller asked for the limit set.
    Fail,
    /// Return the last C_i with `converged = false`: it is invariant (Remark 2.4), an inner
    /// approximation of Ω_s (`outer.max_iterations` in law.toml).
    InnerApproximation,
}

/// The options of a set recursion.
#[derive(Clone, Copy)]
pub struct SetOptions<'a> {
    /// Iteration cap (Ω_max, Ω_s, Ω_s^H; C_N stops at its horizon).
    pub max_iterations: usize,
    /// What the cap means for the growing recursion of Ω_s (the shrinking ones always
    /// fail at the cap: their intermediate sets are not invariant).
    pub at_cap: AtCap,
    /// Hears of every iteration.
    pub observer: &'a dyn Observer,
}

impl Default for SetOptions<'_> {
    /// [`MAX_SET_ITERATIONS`], failing at the cap, silent.
    fn default() -> Self {
        SetOptions {
            max_iterations: MAX_SET_ITERATIONS,
            at_cap: AtCap::Fail,
            observer: &Silent,
        }
    }
}

impl std::fmt::Debug for SetOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SetOptions")
            .field("max_iterations", &self.max_iterations)
            .field("at_cap", &self.at_cap)
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_work_budget_stops_a_growing_recursion_with_its_figures() {
        let mut w = Work::default();
        // The truck's C_0..C_2 (6 states, 2 inputs: four saturation patterns) stay
        // within the budget…
        for (i, rows) in [126, 266, 556].into_iter().enumerate() {
            w.charge("Ω_s", i, (rows, 6, 4), "hint").unwrap();
        }
        // …and the step from C_3 does not.
        match w.charge("Ω_s", 3, (1052, 6, 4), "lower outer.max_iterations") {
            Err(crate::sets::SetError::TooComplex {
                what,
                iteration,
                rows,
                work,
                budget,
                hint,
            }) => {
                assert_eq!((what.as_str(), iteration, rows), ("Ω_s", 3, 1052));
                assert!(work > budget && budget == SET_WORK_BUDGET);
                assert_eq!(hint, "lower outer.max_iterations");
            }
            other => panic!("expected TooComplex, got {other:?}"),
        }
    }
}
