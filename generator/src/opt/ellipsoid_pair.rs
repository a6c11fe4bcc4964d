//! The decomposition over the convex hull of exactly two ellipsoids by a scalar
//! root-finding: the method of the emitted kernels for s = 2 (the book's Ex. 5.6 and
//! every two-controller interpolation over ellipsoids), in process, as their
//! specification and oracle.
//!
//! For s = 2 the online problem (4.94)/(5.87) has one free weight, λ = λ_2:
//!
//! ```text
//! minimise λ ∈ [0, 1]  s.t.  r_2 ∈ λ E(P_2),  x - r_2 ∈ (1 - λ) E(P_1).
//! ```
//!
//! Write `r_2 = L_2 V v` with `P_i = L_i L_iᵀ` and the singular value decomposition
//! `L_1⁻¹ L_2 = U Σ Vᵀ` (computed once, offline). Then `|L_2⁻¹ r_2| = |v|` and
//! `|L_1⁻¹(x - r_2)| = |b - Σ v|` with `b = Uᵀ L_1⁻¹ x`, and λ is feasible exactly when
//! `f(λ) = h(λ) + λ - 1 <= 0`, where
//!
//! ```text
//! h(λ) = min { |b - Σ v| : |v| <= λ }.
//! ```
//!
//! **f is convex**: `(λ, v) ↦ |b - Σ v|` is jointly convex and `{|v| <= λ}` is a convex
//! cone, so the partial minimum is convex in λ. Outside E(P_1), `f(0) = |b| - 1 > 0`,
//! so the answer is the smallest root of a convex function, and x lies outside the hull
//! exactly when f > 0 on all of [0, 1].
//!
//! **Outer iteration**: Newton's method from λ = 0. For a convex f the tangent lies
//! below the graph, so every Newton point from the left of the root stays left of it
//! (f >= 0 there) and the iterates increase monotonically to the root; quadratically
//! when f crosses zero with a negative slope, linearly (halving the gap) where it only
//! touches zero, at the hull's boundary. The tangent at λ_k also bounds f from below
//! on [0, 1]; when that bound exceeds [`PAIR_INFEASIBLE_MARGIN`], x is proved outside.
//! Once a Newton step is at most [`PAIR_CONVERGED`], the point `λ_k + 2Δ + pad`
//! (past the root, inside the feasible interval unless that is narrower than the step)
//! is tried: its decomposition is accepted when it passes the exact test in floating
//! point, `λ_1 = 1 - |L_2⁻¹ r_2| >= 0` and `|L_1⁻¹ (x - r_2)| <= λ_1`. The pad starts at
//! [`PAIR_PAD`] and grows tenfold after each failed trial up to `10·PAIR_PAD_MAX`
//! (where f crosses zero with a small slope, rounding in the test needs a larger step
//! past the root); a λ_k where f is not positive is accepted as it is when it passes
//! the test, and otherwise counts as a step Δ = 0. So the answer is always an exact
//! decomposition, with a weight at most `2Δ + pad`, typically `3·10⁻¹²`, at worst about
//! `10⁻⁷`, above the optimum.
//!
//! **Inner problem** (the distance from b to the ellipsoid `λ Σ B`): when
//! `|Σ⁻¹ b| <= λ`, v = Σ⁻¹ b and h = 0. Otherwise the minimiser is on the sphere,
//! `v(μ) = (Σ² + μ I)⁻¹ Σ b` with the multiplier μ > 0 the root of `|v(μ)| = λ`, a
//! secular equation of a diagonal matrix: Newton's method on the increasing concave
//! function `χ(μ) = 1/|v(μ)| - 1/λ` (as for trust regions) from a lower bound of the
//! root, `μ_0 = max(0, |Σ b|/λ - σ_max²)` (since `|v(μ)| >= |Σ b|/(σ_max² + μ)`), where
//! χ <= 0, stays left of the root and converges monotonically,
//!
//! ```text
//! μ ← μ + (|v|/λ - 1) |v|² / Σ_i v_i² / (σ_i² + μ),
//! ```
//!
//! stopping when a step is no longer above `PAIR_SECULAR_TOL · μ` (or at
//! [`PAIR_SECULAR_MAX_STEPS`]); v is then scaled onto the sphere `|v| = λ`, so it is
//! feasible, and `h = |b - Σ v|` is evaluated at it. By the envelope theorem
//! `h'(λ) = -μ λ / h`, so `f'(λ) = 1 - μ λ / h`; at λ = 0 (v = 0, μ λ → |Σ b|) it is
//! `1 - |Σ b| / |b|`.

use nalgebra::{DMatrix, DVector};

use super::ellipsoid_hull::{EmbeddedDecomposition, HullDecomposition};
use super::SolverError;

/// The cap on outer Newton steps of one decomposition (the kernels' work bound).
pub const PAIR_MAX_STEPS: usize = 60;
/// The cap on secular Newton steps of one inner problem.
pub const PAIR_SECULAR_MAX_STEPS: usize = 50;
/// An inner step below this fraction of μ ends the inner iteration.
pub const PAIR_SECULAR_TOL: f64 = 1e-15;
/// A Newton step of λ at most this starts the trial of a feasible point past the root.
pub const PAIR_CONVERGED: f64 = 1e-10;
/// The trial point lies this far beyond `λ_k + 2Δ`, so that it clears the rounding of
/// the exact test where the root is simple.
pub const PAIR_PAD: f64 = 1e-12;
/// After a trial that fails the exact test (rounding, where f crosses zero with a
/// small slope), the next trial's pad grows by this factor …
pub const PAIR_PAD_GROWTH: f64 = 10.0;
/// … while it is below this: the weight stays within `2Δ + PAIR_PAD_MAX·10` of the
/// optimum.
pub const PAIR_PAD_MAX: f64 = 1e-8;
/// The lower bound of f that proves x outside the hull must exceed this (a rounding
/// margin: f is evaluated at an inner solution that is optimal only to rounding).
pub const PAIR_INFEASIBLE_MARGIN: f64 = 1e-9;

/// The offline tables of the method: `T = Uᵀ L_1⁻¹`, the singular values σ of
/// `L_1⁻¹ L_2`, and `W = L_2 V`.
#[derive(Clone, Debug, PartialEq)]
pub struct PairTables {
    /// `Uᵀ L_1⁻¹` (n×n): `b = T x`.
    pub t: DMatrix<f64>,
    /// The singular values σ_1 … σ_n of `L_1⁻¹ L_2` (positive).
    pub sigma: DVector<f64>,
    /// `L_2 V` (n×n): `r_2 = W v`.
    pub w: DMatrix<f64>,
}

impl PairTables {
    /// The tables of the whiteners `L_1⁻¹`, `L_2⁻¹` (lower triangular, invertible).
    pub fn new(l1_inv: &DMatrix<f64>, l2_inv: &DMatrix<f64>) -> Result<PairTables, SolverError> {
        let l2 = l2_inv
            .clone()
            .try_inverse()
            .ok_or_else(|| SolverError::BadData("P_2 is numerically singular".into()))?;
        let m = l1_inv * &l2;
        let svd = m.svd(true, true);
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            return Err(SolverError::Numerical {
                status: "the singular value decomposition of L_1⁻¹ L_2 failed".into(),
            });
        };
        let sigma = svd.singular_values;
        if sigma.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(SolverError::BadData(format!(
                "L_1⁻¹ L_2 has singular values {:?}: the ellipsoids are degenerate",
                sigma.as_slice()
            )));
        }
        Ok(PairTables {
            t: u.transpose() * l1_inv,
            sigma,
            w: l2 * v_t.transpose(),
        })
    }
}

/// The inner problem at λ > 0: the feasible v, `h = |b - Σ v|` and `μ λ`.
struct Inner {
    v: DVector<f64>,
    h: f64,
    mu_lambda: f64,
}

fn inner(tables: &PairTables, b: &DVector<f64>, lambda: f64, mu_start: f64) -> Inner {
    let sigma = &tables.sigma;
    let n = b.len();
    let mut mu = 0.0;
    let mut v = DVector::from_fn(n, |i, _| b[i] / sigma[i]);
    if v.norm_squared() > lambda * lambda {
        let mut nv = lambda;
        mu = mu_start;
        for _ in 0..PAIR_SECULAR_MAX_STEPS {
            let mut s3 = 0.0;
            for i in 0..n {
                let inv = 1.0 / (sigma[i] * sigma[i] + mu);
                v[i] = sigma[i] * b[i] * inv;
                s3 += v[i] * v[i] * inv;
            }
            nv = v.norm();
            // Written so that a NaN stops the iteration too.
            let outside = nv > lambda;
            if !outside {
                break;
            }
            let step = (nv / lambda - 1.0) * (nv * nv) / s3;
            let moves = step > PAIR_SECULAR_TOL * mu;
            if !moves {
                break;
            }
            mu += step;
        }
        if nv > lambda {
            v *= lambda / nv;
        }
    }
    let residual = DVector::from_fn(n, |i, _| b[i] - sigma[i] * v[i]);
    Inner {
        h: residual.norm(),
        mu_lambda: mu * lambda,
        v,
    }
}

/// The start of the secular iteration: `|v(μ)| >= |Σ b| / (σ_max² + μ)` gives the root
/// `μ* >= |Σ b| / λ - σ_max²`, so from `max(0, that)` the iterates still rise
/// monotonically to it (and fewer are needed).
fn mu_start(sigma_b: f64, sigma_max2: f64, lambda: f64) -> f64 {
    (sigma_b / lambda - sigma_max2).max(0.0)
}

/// The exact test of the decomposition `r_2 = W v`: `λ_2 = |L_2⁻¹ r_2|`, `λ_1 = 1 - λ_2
/// >= 0` and `|L_1⁻¹ (x - r_2)| <= λ_1`.
fn accept(
    whiteners: &[DMatrix<f64>],
    tables: &PairTables,
    x: &DVector<f64>,
    v: &DVector<f64>,
) -> Option<HullDecomposition> {
    let r2 = &tables.w * v;
    let lambda2 = (&whiteners[1] * &r2).norm();
    let lambda1 = 1.0 - lambda2;
    let r1 = x - &r2;
    let g1 = (&whiteners[0] * &r1).norm();
    (lambda1 >= 0.0 && g1 <= lambda1).then(|| HullDecomposition {
        lambda: vec![lambda1, lambda2],
        pieces: vec![r1, r2],
    })
}

/// The decomposition of `x` (finite, n entries, outside E(P_1)) over two ellipsoids
/// with whiteners `whiteners` (see the module docs). [`SolverError::Infeasible`] when x
/// is proved outside the hull; [`SolverError::Numerical`] at the step cap, at a
/// tangency inside the margin, or when no trial point passes the exact test (the
/// kernels' fallback cases). `steps` counts the outer Newton steps.
pub(crate) fn pair_decompose(
    whiteners: &[DMatrix<f64>],
    tables: &PairTables,
    x: &DVector<f64>,
) -> Result<EmbeddedDecomposition, SolverError> {
    let b = &tables.t * x;
    let sigma_b = DVector::from_fn(b.len(), |i, _| tables.sigma[i] * b[i]).norm();
    let sigma_max2 = tables.sigma.iter().map(|s| s * s).fold(0.0, f64::max);
    let mut lambda = 0.0;
    let mut pad = PAIR_PAD;
    for step in 1..=PAIR_MAX_STEPS {
        let at = if lambda > 0.0 {
            inner(tables, &b, lambda, mu_start(sigma_b, sigma_max2, lambda))
        } else {
            Inner {
                v: DVector::zeros(b.len()),
                h: b.norm(),
                mu_lambda: sigma_b,
            }
        };
        let f = at.h + lambda - 1.0;
        let delta = if f > 0.0 {
            let slope = 1.0 - at.mu_lambda / at.h;
            // The tangent's least value on [0, 1] bounds f from below (f is convex).
            let bound = f + (slope * (1.0 - lambda)).min(-slope * lambda);
            if bound > PAIR_INFEASIBLE_MARGIN {
                return Err(SolverError::Infeasible);
            }
            let descends = slope < 0.0;
            if !descends {
                return Err(SolverError::Numerical {
                    status: "the weight's function touches zero within the margin (x on \
                             the hull's boundary)"
                        .into(),
                });
            }
            -f / slope
        } else {
            if let Some(decomposition) = accept(whiteners, tables, x, &at.v) {
                return Ok(EmbeddedDecomposition {
                    decomposition,
                    steps: step,
                });
            }
            // At the root to rounding, but the exact test fails: try past it.
            0.0
        };
        if delta <= PAIR_CONVERGED {
            let trial = (lambda + 2.0 * delta + pad).min(1.0);
            let at = inner(tables, &b, trial, mu_start(sigma_b, sigma_max2, trial));
            if let Some(decomposition) = accept(whiteners, tables, x, &at.v) {
                return Ok(EmbeddedDecomposition {
                    decomposition,
                    steps: step,
                });
            }
            if pad < PAIR_PAD_MAX {
                pad *= PAIR_PAD_GROWTH;
            }
        }
        lambda += delta;
    }
    Err(SolverError::Numerical {
        status: format!("the two-ellipsoid method took {PAIR_MAX_STEPS} Newton steps"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::opt::ellipsoid_hull::EllipsoidHull;
    use crate::testing::SplitMix64;
    use crate::Tol;
    use nalgebra::dvector;

    fn disc(r: f64) -> DMatrix<f64> {
        DMatrix::identity(2, 2) * (r * r)
    }

    /// A random symmetric positive definite n×n matrix with eigenvalues in [lo, hi].
    fn shape(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |_, _| rng.uniform() - 0.5);
        let q = a.qr().q();
        let d = DMatrix::from_diagonal(&DVector::from_fn(n, |_, _| lo + (hi - lo) * rng.uniform()));
        &q * d * q.transpose()
    }

    /// Two concentric discs of radii 1 and 2: at radius ρ ∈ [1, 2] the weight is
    /// ρ - 1, and beyond radius 2 the state is proved outside.
    #[test]
    fn concentric_discs_need_the_radius_minus_one() {
        let h = EllipsoidHull::try_new(&[disc(1.0), disc(2.0)]).unwrap();
        for rho in [1.001, 1.2, 1.5, 1.99, 1.9999, 2.0] {
            let x = dvector![rho * 0.6, rho * 0.8];
            let b = h.embedded_decompose(&x).unwrap();
            let d = &b.decomposition;
            assert!(
                (d.outer_weight() - (rho - 1.0)).abs() <= 1e-9,
                "{rho}: {d:?}"
            );
            assert!((&d.pieces[0] + &d.pieces[1] - &x).norm() < 1e-14);
            assert!(h.gauge(0, &d.pieces[0]) <= d.lambda[0]);
            assert!(h.gauge(1, &d.pieces[1]) <= d.lambda[1] * (1.0 + 1e-15));
            assert!(b.steps <= 8, "{rho}: {} steps", b.steps);
        }
        assert_eq!(
            h.embedded_decompose(&dvector![2.01, 0.0]),
            Err(SolverError::Infeasible)
        );
    }

    /// Random pairs of ellipsoids in 2 to 6 dimensions, condition numbers up to 10⁴:
    /// at hull states the method returns an exact decomposition whose weight is
    /// Clarabel's to 1e-6, and beyond the hull's support function it proves x outside.
    #[test]
    fn random_pairs_match_clarabel() {
        let mut rng = SplitMix64::new(20261225);
        let tol = Tol::default();
        let mut solved = 0;
        let (mut max_steps, mut worst_gap) = (0, f64::MIN);
        for case in 0..60 {
            let n = 2 + case % 5;
            let p1 = shape(&mut rng, n, 0.01, 1.0);
            let p2 = shape(&mut rng, n, 0.01, 100.0);
            let h = EllipsoidHull::try_new(&[p1.clone(), p2.clone()]).unwrap();
            let l1 = p1.cholesky().unwrap().l();
            let l2 = p2.cholesky().unwrap().l();
            for _ in 0..10 {
                let t = rng.uniform();
                let x =
                    (&l1 * rng.unit_vector(n) * (1.0 - t) + &l2 * rng.unit_vector(n) * t) * 0.999;
                let reference = h.decompose(&x, &tol).unwrap();
                match h.embedded_decompose(&x) {
                    Ok(b) => {
                        let d = &b.decomposition;
                        let sum = &d.pieces[0] + &d.pieces[1];
                        assert!((sum - &x).norm() <= 1e-12 * (1.0 + x.norm()), "{case}");
                        assert!(
                            d.lambda[0] >= 0.0 && (d.lambda[0] + d.lambda[1] - 1.0).abs() <= 1e-15
                        );
                        assert!(h.gauge(0, &d.pieces[0]) <= d.lambda[0], "{case}");
                        assert!(
                            (d.outer_weight() - reference.outer_weight()).abs() <= 1e-6,
                            "case {case}: {} against Clarabel's {}",
                            d.outer_weight(),
                            reference.outer_weight()
                        );
                        max_steps = max_steps.max(b.steps);
                        worst_gap = worst_gap.max(d.outer_weight() - reference.outer_weight());
                        solved += 1;
                    }
                    Err(e) => panic!("case {case}: {e} at a hull state"),
                }
                // Far beyond the hull along x (where Clarabel agrees).
                let far = &x * 50.0;
                if h.decompose(&far, &tol) == Err(SolverError::Infeasible) {
                    assert_eq!(h.embedded_decompose(&far), Err(SolverError::Infeasible));
                }
            }
        }
        assert_eq!(solved, 600);
        eprintln!("max steps {max_steps}, worst weight above Clarabel's {worst_gap:e}");
        // Quadratic convergence from the left: a handful of Newton steps of λ_2.
        assert!(max_steps <= 15, "{max_steps} steps");
    }
}
