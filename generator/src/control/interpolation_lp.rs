//! LP (4.10) of an interpolating law with a saturated outer controller in the form the
//! embedded LP kernels solve (`runtime-c/icgen_lp.c`): variables `z = (r', c)`, rows
//! `a_i·z <= b0_i + e_i·x`, every row of unit norm in z, in the order
//!
//! 1. the rows of Ω_max, `-F_o r' + g_o c <= g_o - F_o x` (the only ones that depend on
//!    x, so only they carry `e`),
//! 2. the rows of the outer set Ω_s, `F r' - g c <= 0` (at `z = (x, 1)` they are the
//!    domain test `F x <= g`),
//! 3. `c <= 1` and `-c <= 0`,
//!
//! together with the kernels' rules, a cold basis and the iteration cap. Built in the
//! units the sets were computed in ([`crate::sets::ProblemSets::units`]), where the rows
//! have unit-size data and the kernels' absolute tolerances mean the same for every
//! plant.
//!
//! The cold basis is the optimal basis of one sampled domain state (of several tried,
//! the one with the fewest pivots over a fixed sample of domain states), checked dual
//! feasible; the cap is a multiple of the worst pivot count of that sample. No vertex of
//! any set is enumerated: states are sampled along random rays of the outer set.

use nalgebra::DVector;
use serde::Serialize;

use super::LawError;
use crate::geometry::Polytope;
use crate::opt::embedded_lp::{BasisLp, KernelOutcome, KernelRules};
use crate::testing::SplitMix64;
use crate::tol::{
    EMBEDDED_LP_CAP_FACTOR, EMBEDDED_LP_CAP_MIN, EMBEDDED_LP_DEGENERATE_RUN, EMBEDDED_LP_SAMPLES,
    EMBEDDED_LP_START_CANDIDATES,
};
use crate::Tol;

/// Pivots allowed to the runs that explore bases (the kernels get the cap chosen from
/// them): far above what any LP of this size needs, so that only a cycling or failing run
/// reaches it.
const EXPLORATION_CAP: usize = 10_000;

/// Seed of the sample of domain states (fixed: the emitted tables must not depend on
/// anything but the input).
const SAMPLE_SEED: u64 = 0x1c9e_4c0d;

/// LP (4.10) in the kernels' form, with its cold basis and iteration cap.
#[derive(Clone, Debug, Serialize)]
pub struct InterpolationLp {
    /// State dimension n (the LP has n + 1 variables).
    pub nx: usize,
    /// Rows of Ω_max (the first rows; their right-hand side depends on x).
    pub n_param: usize,
    /// Rows of the outer set (after them).
    pub n_domain: usize,
    /// Row-major `n_rows × (nx + 1)`.
    pub a: Vec<f64>,
    /// Right-hand sides at x = 0.
    pub b0: Vec<f64>,
    /// Row-major `n_param × nx`: `b_i(x) = b0_i + e_i·x` for the first rows.
    pub e: Vec<f64>,
    /// Per outer row `i`: `‖(F_i, -g_i)‖`, the factor its z-row was divided by.
    pub domain_row_norm: Vec<f64>,
    /// The kernels' tolerances and cap.
    pub rules: KernelRules,
    /// The cold basis (row indices, one per variable).
    pub cold_basis: Vec<usize>,
    /// Cold runs over the sampled states: how many states (outside Ω_max), the most and
    /// the mean pivots.
    pub sample_states: usize,
    /// The most pivots of a cold run over the sample.
    pub sample_max_pivots: usize,
    /// The mean pivots of a cold run over the sample.
    pub sample_mean_pivots: f64,
}

impl InterpolationLp {
    /// The LP between `outer` (Ω_s, bounded, the origin inside) and `omega_max` (the
    /// origin inside), both in normalised units.
    pub fn try_new(outer: &Polytope, omega_max: &Polytope, tol: &Tol) -> Result<Self, LawError> {
        let nx = outer.dim();
        let nz = nx + 1;
        if omega_max.dim() != nx || omega_max.n_rows() == 0 || outer.n_rows() < nz {
            return Err(LawError::Internal(format!(
                "the interpolation LP needs Ω_max and the outer set in R^{nx} with rows \
                 (found {} and {} rows)",
                omega_max.n_rows(),
                outer.n_rows()
            )));
        }
        let n_param = omega_max.n_rows();
        let n_domain = outer.n_rows();
        let n_rows = n_param + n_domain + 2;
        let mut a = Vec::with_capacity(n_rows * nz);
        let mut b0 = Vec::with_capacity(n_rows);
        let mut e = Vec::with_capacity(n_param * nx);
        for (f, g) in omega_max.rows() {
            let norm = (f.norm_squared() + g * g).sqrt();
            a.extend(f.iter().map(|v| -v / norm));
            a.push(g / norm);
            b0.push(g / norm);
            e.extend(f.iter().map(|v| -v / norm));
        }
        let mut domain_row_norm = Vec::with_capacity(n_domain);
        for (f, g) in outer.rows() {
            let norm = (f.norm_squared() + g * g).sqrt();
            a.extend(f.iter().map(|v| v / norm));
            a.push(-g / norm);
            b0.push(0.0);
            domain_row_norm.push(norm);
        }
        a.extend(std::iter::repeat_n(0.0, nx));
        a.push(1.0);
        b0.push(1.0);
        a.extend(std::iter::repeat_n(0.0, nx));
        a.push(-1.0);
        b0.push(0.0);
        if a.iter().chain(&b0).chain(&e).any(|v| !v.is_finite()) {
            return Err(LawError::Internal(
                "the interpolation LP has a non-finite coefficient".into(),
            ));
        }
        let rules = KernelRules {
            primal: tol.feasibility() * crate::tol::EMBEDDED_LP_PRIMAL_FACTOR,
            dual: tol.feasibility() * crate::tol::EMBEDDED_LP_PRIMAL_FACTOR,
            pivot: tol.zero_pivot() * crate::tol::EMBEDDED_LP_PIVOT_FACTOR,
            singular: tol.zero_pivot(),
            degenerate_run: EMBEDDED_LP_DEGENERATE_RUN,
            iteration_cap: EXPLORATION_CAP,
        };
        let mut lp = InterpolationLp {
            nx,
            n_param,
            n_domain,
            a,
            b0,
            e,
            domain_row_norm,
            rules,
            cold_basis: Vec::new(),
            sample_states: 0,
            sample_max_pivots: 0,
            sample_mean_pivots: 0.0,
        };
        lp.choose_cold_basis(outer)?;
        Ok(lp)
    }

    /// Rows of the LP.
    pub fn n_rows(&self) -> usize {
        self.b0.len()
    }

    /// The LP's data as the kernels' method reads it.
    pub fn basis_lp(&self) -> BasisLp<'_> {
        BasisLp {
            nz: self.nx + 1,
            a: &self.a,
        }
    }

    /// The right-hand side of every row at the (normalised) state x, summed in the
    /// kernels' order.
    pub fn rhs(&self, x: &[f64]) -> Vec<f64> {
        let mut b = self.b0.clone();
        for (i, bi) in b.iter_mut().enumerate().take(self.n_param) {
            let mut s = 0.0;
            for (ej, xj) in self.e[i * self.nx..(i + 1) * self.nx].iter().zip(x) {
                s += ej * xj;
            }
            *bi = self.b0[i] + s;
        }
        b
    }

    /// Whether z = 0 is feasible at x (x in Ω_max up to the primal tolerance), where the
    /// kernels answer c = 0 without a simplex run.
    pub fn in_omega_max(&self, b: &[f64]) -> bool {
        b.iter()
            .take(self.n_param)
            .all(|v| *v >= -self.rules.primal)
    }

    /// The kernels' run at the normalised state x from `start` with the kernels' cap.
    pub fn solve(&self, x: &[f64], start: &[usize]) -> KernelOutcome {
        self.basis_lp().run(&self.rhs(x), start, &self.rules)
    }

    /// The emitted law's simplex at x: from `warm` (the cold basis when it is a bad
    /// start), as the kernels do it; `None` when x is in Ω_max (no run).
    pub fn kernel_solve(&self, x: &[f64], warm: Option<&[usize]>) -> Option<KernelOutcome> {
        let b = self.rhs(x);
        if self.in_omega_max(&b) {
            return None;
        }
        let lp = self.basis_lp();
        let first = lp.run(&b, warm.unwrap_or(&self.cold_basis), &self.rules);
        Some(match (first, warm) {
            (KernelOutcome::BadStart, Some(_)) => lp.run(&b, &self.cold_basis, &self.rules),
            (outcome, _) => outcome,
        })
    }

    /// A dual-feasible start that needs no solve: `-c <= 0` (multiplier 1) with nx outer
    /// rows whose normals are linearly independent (multipliers 0), picked by pivoted
    /// Gram–Schmidt so that the basis matrix is well conditioned.
    fn trivial_basis(&self) -> Result<Vec<usize>, LawError> {
        let nx = self.nx;
        let nz = nx + 1;
        let mut chosen: Vec<usize> = Vec::with_capacity(nz);
        let mut q: Vec<DVector<f64>> = Vec::with_capacity(nx);
        for _ in 0..nx {
            let mut best: Option<(usize, f64, DVector<f64>)> = None;
            for i in 0..self.n_domain {
                let r = self.n_param + i;
                if chosen.contains(&r) {
                    continue;
                }
                let mut v = DVector::from_column_slice(&self.a[r * nz..r * nz + nx]);
                for qk in &q {
                    let p = qk.dot(&v);
                    v -= qk * p;
                }
                let norm = v.norm();
                if best.as_ref().is_none_or(|(_, b, _)| norm > *b) {
                    best = Some((r, norm, v));
                }
            }
            match best {
                Some((r, norm, v)) if norm > self.rules.singular.sqrt() => {
                    chosen.push(r);
                    q.push(v / norm);
                }
                _ => {
                    return Err(LawError::Internal(
                        "the outer set's normals do not span the state space (it is unbounded)"
                            .into(),
                    ))
                }
            }
        }
        chosen.push(self.n_rows() - 1);
        Ok(chosen)
    }

    /// Picks the cold basis and the iteration cap from cold runs over sampled domain
    /// states (see the module documentation).
    fn choose_cold_basis(&mut self, outer: &Polytope) -> Result<(), LawError> {
        let start = self.trivial_basis()?;
        let lp = self.basis_lp();
        let states: Vec<Vec<f64>> = ray_samples(outer, EMBEDDED_LP_SAMPLES, SAMPLE_SEED)
            .into_iter()
            .map(|x| x.iter().copied().collect::<Vec<f64>>())
            .filter(|x| !self.in_omega_max(&self.rhs(x)))
            .collect();
        let rhs: Vec<Vec<f64>> = states.iter().map(|x| self.rhs(x)).collect();
        // Candidates: the optimal bases at the first states of the sample, in order.
        let mut candidates: Vec<Vec<usize>> = Vec::new();
        for b in &rhs {
            if candidates.len() >= EMBEDDED_LP_START_CANDIDATES {
                break;
            }
            if let KernelOutcome::Optimal { basis, .. } = lp.run(b, &start, &self.rules) {
                let dual_ok = lp
                    .multipliers(&basis, self.rules.singular)
                    .is_some_and(|y| y.iter().all(|v| *v >= -self.rules.dual / 2.0));
                if dual_ok && !candidates.contains(&basis) {
                    candidates.push(basis);
                }
            }
        }
        candidates.push(start);
        // The candidate with the fewest pivots in total (a failed run counts as the
        // exploration cap); ties to the earlier one.
        let mut best: Option<(usize, Vec<usize>, usize)> = None;
        for cand in candidates {
            let mut total = 0usize;
            let mut worst = 0usize;
            for b in &rhs {
                let p = match lp.run(b, &cand, &self.rules) {
                    KernelOutcome::Optimal { pivots, .. } => pivots,
                    _ => EXPLORATION_CAP,
                };
                total += p;
                worst = worst.max(p);
            }
            if best.as_ref().is_none_or(|(t, _, _)| total < *t) {
                best = Some((total, cand, worst));
            }
        }
        let Some((total, basis, worst)) = best else {
            return Err(LawError::Internal(
                "no dual-feasible basis for the interpolation LP".into(),
            ));
        };
        if worst >= EXPLORATION_CAP {
            return Err(LawError::Internal(format!(
                "the embedded LP method failed on a sampled domain state of the \
                 interpolation LP ({} rows in {} variables)",
                self.n_rows(),
                self.nx + 1
            )));
        }
        self.sample_states = rhs.len();
        self.sample_max_pivots = worst;
        self.sample_mean_pivots = if rhs.is_empty() {
            0.0
        } else {
            total as f64 / rhs.len() as f64
        };
        self.cold_basis = basis;
        self.rules.iteration_cap = (EMBEDDED_LP_CAP_FACTOR * worst).max(EMBEDDED_LP_CAP_MIN);
        Ok(())
    }
}

/// `count` states of the bounded set `set` (the origin inside): along random directions
/// d (uniform on the sphere), at a uniform fraction of the distance `ρ(d) = min g_i /
/// (F_i·d)` to the boundary. Not uniform in volume, but dense in the set and vertex-free.
pub fn ray_samples(set: &Polytope, count: usize, seed: u64) -> Vec<DVector<f64>> {
    let n = set.dim();
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let d = rng.unit_vector(n);
        let Some(rho) = ray_reach(set, &d) else {
            continue;
        };
        out.push(d * (rho * rng.uniform()));
    }
    out
}

/// The distance from the origin to the boundary of `set` along the unit direction d:
/// `min {g_i / (F_i·d) : F_i·d > 0}`, `None` when no row bounds the ray.
pub fn ray_reach(set: &Polytope, d: &DVector<f64>) -> Option<f64> {
    let a = set.a();
    let b = set.b();
    let mut rho = f64::INFINITY;
    for i in 0..set.n_rows() {
        let s = a.row(i).dot(&d.transpose());
        if s > 0.0 {
            rho = rho.min(b[i] / s);
        }
    }
    rho.is_finite().then_some(rho.max(0.0))
}

#[cfg(test)]
mod tests {
    use nalgebra::{dvector, DMatrix, DVector};

    use super::*;
    use crate::control::{implicit_interpolating_control, OuterLaw};

    /// Ω_s the box [-2, 2]², Ω_max the octagon |x_i| <= 1, |x_1| + |x_2| <= 1.5 (the
    /// explicit saturated law's test case).
    fn sets() -> (Polytope, Polytope) {
        let omega_s = Polytope::from_box(&[-2.0, -2.0], &[2.0, 2.0]).unwrap();
        let mut rows = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0])
            .unwrap()
            .rows();
        for (s1, s2) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let a: DVector<f64> = dvector![s1, s2] / 2f64.sqrt();
            rows.push((a, 1.5 / 2f64.sqrt()));
        }
        (omega_s, Polytope::from_rows(2, &rows))
    }

    #[test]
    fn rows_cold_basis_and_c_star_match_the_in_process_lp() {
        let tol = Tol::default();
        let (omega_s, omega_max) = sets();
        let lp = InterpolationLp::try_new(&omega_s, &omega_max, &tol).unwrap();
        assert_eq!((lp.n_param, lp.n_domain, lp.n_rows()), (8, 4, 14));
        // Unit rows; the domain rows at z = (x, 1) are the box rows scaled.
        for r in lp.a.chunks(3) {
            let norm: f64 = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-15, "{r:?}");
        }
        // The cold basis is dual feasible.
        let y = lp
            .basis_lp()
            .multipliers(&lp.cold_basis, lp.rules.singular)
            .unwrap();
        assert!(y.iter().all(|v| *v >= -lp.rules.dual / 2.0), "{y:?}");
        assert!(lp.rules.iteration_cap >= EMBEDDED_LP_CAP_MIN);
        let outer = OuterLaw::Saturated {
            gain: DMatrix::from_row_slice(1, 2, &[-0.4, -0.6]),
            set: omega_s.clone(),
            lower: dvector![-1.0],
            upper: dvector![1.0],
        };
        let k = DMatrix::from_row_slice(1, 2, &[-0.7, -1.1]);
        let mut warm: Option<Vec<usize>> = None;
        let mut inside = 0;
        for x in ray_samples(&omega_s, 2000, 3) {
            let s = implicit_interpolating_control(&outer, &omega_max, &k, &x, &tol).unwrap();
            let Some(outcome) = lp.kernel_solve(x.as_slice(), warm.as_deref()) else {
                inside += 1;
                assert!(s.c <= 1e-9, "c* = {} in Ω_max at {x}", s.c);
                continue;
            };
            let KernelOutcome::Optimal { z, basis, .. } = outcome else {
                panic!("{outcome:?} at {x}");
            };
            assert!((z[2] - s.c).abs() <= 1e-9, "c* {} vs {} at {x}", z[2], s.c);
            // Every row holds at the answer.
            let b = lp.rhs(x.as_slice());
            for (i, bi) in b.iter().enumerate() {
                let v: f64 = lp
                    .basis_lp()
                    .row(i)
                    .iter()
                    .zip(&z)
                    .map(|(a, z)| a * z)
                    .sum();
                assert!(v - bi <= lp.rules.primal, "row {i} at {x}");
            }
            warm = Some(basis);
        }
        assert!(inside > 50 && inside < 1900, "{inside} states in Ω_max");
    }

    #[test]
    fn ray_samples_lie_in_the_set() {
        let (omega_s, _) = sets();
        let xs = ray_samples(&omega_s, 500, 1);
        assert_eq!(xs.len(), 500);
        assert!(xs.iter().all(|x| omega_s.max_violation(x) <= 1e-12));
        let d = dvector![1.0, 0.0];
        assert!((ray_reach(&omega_s, &d).unwrap() - 2.0).abs() < 1e-15);
        assert_eq!(ray_reach(&Polytope::universe(2), &d), None);
    }
}
