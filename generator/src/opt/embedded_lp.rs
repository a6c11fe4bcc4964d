//! The embedded LP kernels' method, in process: `minimise z_last s.t. A z <= b` by the
//! dense dual simplex method over a basis of `nz` rows, started from a given
//! dual-feasible basis.
//!
//! This is the algorithm of `runtime-c/icgen_lp.c` and `runtime-rust/icgen_lp.rs`, step
//! by step and with the same rules (see the header of `icgen_lp.c` for why a dual
//! simplex and the rules themselves): the code generator uses it to choose the cold
//! basis and the iteration cap of an emitted law, and the tests use it as the kernels'
//! oracle. The answer is an exact vertex with its basis, never an interior point.
//!
//! Rows are expected to have (about) unit norm: the tolerances are absolute.

use serde::Serialize;

/// The tolerances and caps of one run (emitted into the kernels as constants).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct KernelRules {
    /// A row is violated when `a·z - b` exceeds this.
    pub primal: f64,
    /// A multiplier below `-dual` means the basis is not dual feasible; Harris' ratio
    /// test keeps every multiplier above `-dual / 2`.
    pub dual: f64,
    /// Ratio-test directions `d_k` must exceed this.
    pub pivot: f64,
    /// An LU pivot of the basis matrix below this means a singular basis.
    pub singular: f64,
    /// Degenerate pivots in a row after which Bland's rule takes over.
    pub degenerate_run: usize,
    /// Pivots per run.
    pub iteration_cap: usize,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum KernelOutcome {
    /// An optimal basis and its vertex.
    Optimal {
        /// The vertex `A_B⁻¹ b_B`.
        z: Vec<f64>,
        /// The optimal basis (row indices, in basis positions).
        basis: Vec<usize>,
        /// Pivots made.
        pivots: usize,
    },
    /// The starting basis is not a valid dual-feasible basis (an index out of range, a
    /// singular matrix, a negative multiplier or a non-finite vertex before the first
    /// pivot).
    BadStart,
    /// A failure after the first pivot: singular basis, negative multiplier, an
    /// infeasible LP, or the iteration cap.
    Failed {
        /// Which of them.
        why: &'static str,
        /// Pivots made.
        pivots: usize,
    },
}

/// The LP `minimise z_last s.t. A z <= b`, A with `nz` columns, row-major.
#[derive(Clone, Debug)]
pub struct BasisLp<'a> {
    /// Columns (variables).
    pub nz: usize,
    /// `n_rows × nz` entries, row by row.
    pub a: &'a [f64],
}

/// `P M = L U` of the basis matrix, in place, as the kernels factor it.
struct Lu {
    nz: usize,
    m: Vec<f64>,
    perm: Vec<usize>,
}

impl Lu {
    fn factor(lp: &BasisLp, basis: &[usize], singular: f64) -> Option<Lu> {
        let nz = lp.nz;
        let mut m = vec![0.0; nz * nz];
        for (k, &r) in basis.iter().enumerate() {
            m[k * nz..(k + 1) * nz].copy_from_slice(&lp.a[r * nz..(r + 1) * nz]);
        }
        let mut perm: Vec<usize> = (0..nz).collect();
        for k in 0..nz {
            let mut p = k;
            let mut best = m[k * nz + k].abs();
            for i in k + 1..nz {
                let v = m[i * nz + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            // A NaN pivot fails too.
            if best.is_nan() || best < singular {
                return None;
            }
            if p != k {
                perm.swap(k, p);
                for j in 0..nz {
                    m.swap(k * nz + j, p * nz + j);
                }
            }
            for i in k + 1..nz {
                let l = m[i * nz + k] / m[k * nz + k];
                m[i * nz + k] = l;
                for j in k + 1..nz {
                    m[i * nz + j] -= l * m[k * nz + j];
                }
            }
        }
        Some(Lu { nz, m, perm })
    }

    /// `M z = b`.
    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let nz = self.nz;
        let m = &self.m;
        let mut z = vec![0.0; nz];
        for i in 0..nz {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= m[i * nz + j] * z[j];
            }
            z[i] = s;
        }
        for i in (0..nz).rev() {
            let mut s = z[i];
            for j in i + 1..nz {
                s -= m[i * nz + j] * z[j];
            }
            z[i] = s / m[i * nz + i];
        }
        z
    }

    /// `Mᵀ y = c`.
    fn solve_transposed(&self, c: &[f64]) -> Vec<f64> {
        let nz = self.nz;
        let m = &self.m;
        let mut t = vec![0.0; nz];
        for i in 0..nz {
            let mut s = c[i];
            for j in 0..i {
                s -= m[j * nz + i] * t[j];
            }
            t[i] = s / m[i * nz + i];
        }
        for i in (0..nz).rev() {
            let mut s = t[i];
            for j in i + 1..nz {
                s -= m[j * nz + i] * t[j];
            }
            t[i] = s;
        }
        let mut y = vec![0.0; nz];
        for i in 0..nz {
            y[self.perm[i]] = t[i];
        }
        y
    }
}

/// Sums from the first term, like the kernels.
fn dot(a: &[f64], z: &[f64]) -> f64 {
    let mut s = 0.0;
    for (ai, zi) in a.iter().zip(z) {
        s += ai * zi;
    }
    s
}

impl BasisLp<'_> {
    /// Rows of the LP.
    pub fn n_rows(&self) -> usize {
        self.a.len() / self.nz.max(1)
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.a[i * self.nz..(i + 1) * self.nz]
    }

    /// The multipliers `y` of `basis` (`A_Bᵀ y = -e_last`), or `None` for a singular
    /// basis matrix.
    pub fn multipliers(&self, basis: &[usize], singular: f64) -> Option<Vec<f64>> {
        if basis.len() != self.nz || basis.iter().any(|&r| r >= self.n_rows()) {
            return None;
        }
        let lu = Lu::factor(self, basis, singular)?;
        let mut cost = vec![0.0; self.nz];
        cost[self.nz - 1] = -1.0;
        Some(lu.solve_transposed(&cost))
    }

    /// One run of the kernels' dual simplex method from `start` with right-hand sides
    /// `b` (one per row).
    pub fn run(&self, b: &[f64], start: &[usize], rules: &KernelRules) -> KernelOutcome {
        let nz = self.nz;
        let n_rows = self.n_rows();
        if start.len() != nz || b.len() != n_rows || start.iter().any(|&r| r >= n_rows) {
            return KernelOutcome::BadStart;
        }
        let mut basis = start.to_vec();
        let mut cost = vec![0.0; nz];
        cost[nz - 1] = -1.0;
        let mut degenerate = 0usize;
        let mut bland = false;
        let mut pivots = 0usize;
        for it in 0..=rules.iteration_cap {
            let fail = |why: &'static str| {
                if it == 0 {
                    KernelOutcome::BadStart
                } else {
                    KernelOutcome::Failed { why, pivots }
                }
            };
            let Some(lu) = Lu::factor(self, &basis, rules.singular) else {
                return fail("singular basis");
            };
            let y = lu.solve_transposed(&cost);
            if y.iter().any(|v| v.is_nan() || *v < -rules.dual) {
                return fail("negative multiplier");
            }
            let rhs: Vec<f64> = basis.iter().map(|&r| b[r]).collect();
            let z = lu.solve(&rhs);
            if z.iter().any(|v| !v.is_finite()) {
                return fail("non-finite vertex");
            }
            let mut worst = rules.primal;
            let mut entering = None;
            for (i, bi) in b.iter().enumerate() {
                let v = dot(self.row(i), &z) - bi;
                if v > worst {
                    worst = v;
                    entering = Some(i);
                    if bland {
                        break;
                    }
                }
            }
            let Some(r) = entering else {
                return KernelOutcome::Optimal { z, basis, pivots };
            };
            if it == rules.iteration_cap {
                break;
            }
            let d = lu.solve_transposed(self.row(r));
            let mut t_max: Option<f64> = None;
            for k in 0..nz {
                if d[k] > rules.pivot {
                    let t = (y[k] + rules.dual / 2.0) / d[k];
                    if t_max.is_none_or(|m| t < m) {
                        t_max = Some(t);
                    }
                }
            }
            let Some(t_max) = t_max else {
                return KernelOutcome::Failed {
                    why: "infeasible LP",
                    pivots,
                };
            };
            let mut leaving: Option<usize> = None;
            for k in 0..nz {
                if d[k] > rules.pivot && y[k] / d[k] <= t_max {
                    let better = match leaving {
                        None => true,
                        Some(l) if bland => basis[k] < basis[l],
                        Some(l) => d[k] > d[l] || (d[k] == d[l] && basis[k] < basis[l]),
                    };
                    if better {
                        leaving = Some(k);
                    }
                }
            }
            let Some(l) = leaving else {
                return KernelOutcome::Failed {
                    why: "empty ratio test",
                    pivots,
                };
            };
            if y[l] <= 0.0 {
                degenerate += 1;
                if degenerate >= rules.degenerate_run {
                    bland = true;
                }
            } else {
                degenerate = 0;
            }
            basis[l] = r;
            pivots += 1;
        }
        KernelOutcome::Failed {
            why: "iteration cap",
            pivots,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rules() -> KernelRules {
        KernelRules {
            primal: 1e-9,
            dual: 1e-9,
            pivot: 1e-9,
            singular: 1e-11,
            degenerate_run: 8,
            iteration_cap: 20,
        }
    }

    const S: f64 = std::f64::consts::FRAC_1_SQRT_2;

    /// z = (z0, c): rows z0 - c <= 1, -z0 - c <= 1 (unit norm), -c <= 0, and row 3.
    fn rows(row3: [f64; 2]) -> Vec<f64> {
        vec![S, -S, -S, -S, 0.0, -1.0, row3[0], row3[1]]
    }

    /// With row 3 `c >= 0.5` the optimum is c = 0.5; from {0, 2} (multipliers (0, 1))
    /// the dual simplex adds row 3 in one pivot and reaches the vertex (1.5, 0.5).
    #[test]
    fn one_pivot_to_the_optimum() {
        let a = rows([0.0, -1.0]);
        let lp = BasisLp { nz: 2, a: &a };
        let b = [S, S, 0.0, -0.5];
        let y = lp.multipliers(&[0, 2], 1e-11).unwrap();
        assert_eq!(y, vec![0.0, 1.0]);
        match lp.run(&b, &[0, 2], &rules()) {
            KernelOutcome::Optimal { z, basis, pivots } => {
                assert!(
                    (z[0] - 1.5).abs() < 1e-12 && (z[1] - 0.5).abs() < 1e-12,
                    "{z:?}"
                );
                assert_eq!((basis, pivots), (vec![0, 3], 1));
            }
            other => panic!("{other:?}"),
        }
    }

    /// A start with a row outside the table, a singular one (rows 2 and 3 are the same)
    /// and one with a negative multiplier are bad starts, found before any pivot.
    #[test]
    fn bad_starts_are_reported_before_any_pivot() {
        let a = rows([0.0, -1.0]);
        let lp = BasisLp { nz: 2, a: &a };
        let b = [S, S, 0.0, -0.5];
        assert_eq!(lp.run(&b, &[0, 7], &rules()), KernelOutcome::BadStart);
        assert_eq!(lp.run(&b, &[2, 3], &rules()), KernelOutcome::BadStart);
        // Row 3 as c <= 1 has multiplier -1 in {0, 3}: not dual feasible.
        let a = rows([0.0, 1.0]);
        let lp = BasisLp { nz: 2, a: &a };
        let b = [S, S, 0.0, 1.0];
        assert_eq!(lp.run(&b, &[0, 3], &rules()), KernelOutcome::BadStart);
    }

    #[test]
    fn cap_and_infeasibility_are_failures() {
        let a = rows([0.0, -1.0]);
        let lp1 = BasisLp { nz: 2, a: &a };
        let b = [S, S, 0.0, -0.5];
        let capped = KernelRules {
            iteration_cap: 0,
            ..rules()
        };
        assert_eq!(
            lp1.run(&b, &[0, 2], &capped),
            KernelOutcome::Failed {
                why: "iteration cap",
                pivots: 0
            }
        );
        // Row 3 c <= -1 contradicts c >= 0.
        let a = rows([0.0, 1.0]);
        let lp2 = BasisLp { nz: 2, a: &a };
        let b = [S, S, 0.0, -1.0];
        assert!(matches!(
            lp2.run(&b, &[0, 2], &rules()),
            KernelOutcome::Failed {
                why: "infeasible LP",
                ..
            }
        ));
    }
}
