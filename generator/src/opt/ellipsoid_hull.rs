//! The decomposition of a state over a convex hull of ellipsoids, the online problem of
//! interpolation over ellipsoids (4.93)/(4.94) (nominal) and (5.87) (robust):
//!
//! ```text
//! minimise  λ_2 + … + λ_s
//! s.t.      r_iᵀ P_i⁻¹ r_i <= λ_i²,  λ_i >= 0   (i = 1 … s)
//!           r_1 + … + r_s = x,   λ_1 + … + λ_s = 1
//! ```
//!
//! over the ellipsoids `E(P_i) = {x : xᵀP_i⁻¹x <= 1}`. The book writes the cone
//! constraints as the LMIs `[λ_i, r_iᵀ; r_i, λ_i P_i] ⪰ 0`; they are second-order cones,
//! `‖L_i⁻¹ r_i‖ <= λ_i` with `P_i = L_i L_iᵀ`, which is how they are solved here.
//!
//! [`EllipsoidHull::decompose`] solves it by Clarabel's interior-point method and then
//! makes the answer exact where the law needs it to be: every `r_i / λ_i` (i >= 2) is
//! moved onto `E(P_i)` if the solver left it a rounding error outside, and `r_1`, `λ_1`
//! absorb the equality residuals, so that `Σ r_i = x` and `Σ λ_i = 1` hold to rounding
//! and the first piece is checked to lie in `λ_1 E(P_1)`. Inside `E(P_1)` the answer is
//! the trivial one of Remark 4.12, `λ_1 = 1, r_1 = x`, without a solver call.
//!
//! [`EllipsoidHull::barrier_decompose`] is the method of the emitted kernels, in
//! process (their specification and oracle): a log-barrier method on the dual
//!
//! ```text
//! maximise  dᵀx + μ   s.t.  μ + sqrt(dᵀP_i d) <= c_i   (c_1 = 0, c_i = 1 for i >= 2)
//! ```
//!
//! over (d, μ) ∈ R^{n+1}, which has a strictly feasible start `(0, -1)` everywhere, so
//! no phase 1: minimise `f_τ = -τ(dᵀx + μ) - Σ log q_i`, `q_i = (c_i - μ)² - dᵀP_i d`,
//! by damped Newton steps (`1/(1+δ)` with δ the Newton decrement, full steps once
//! δ <= 1/4: the barrier is self-concordant, so the damped step stays feasible and
//! needs no logarithm), raising τ by [`BARRIER_GROWTH`] whenever δ <= [`BARRIER_CENTRED`],
//! up to [`BARRIER_TAU_MAX`], where it centres to δ <= [`BARRIER_FINAL_CENTRED`]. At a centre, `λ_i = 2(c_i - μ)/(τ q_i)` and
//! `r_i = 2 P_i d/(τ q_i)` satisfy `Σ r_i = x`, `Σ λ_i = 1` (the stationarity of f_τ),
//! each `r_i / λ_i = P_i d/(c_i - μ)` strictly inside E(P_i), with duality gap
//! `2s/τ`; the first piece then takes the residuals as above. A dual point with
//! `dᵀx + μ > 1` proves x outside the hull (the primal optimum is at most 1).
//!
//! Why the barrier stops at τ = 10⁷: `q_i` of an active cone is of order `1/τ` and is
//! the difference of two numbers of order 1, so λ_i carries a relative rounding error of
//! order `ε τ`, while `r_1 / λ_1` lies only `1/τ` inside E(P_1); the residual that r_1
//! absorbs stays below that margin while `ε τ² ≪ 1`. The price is a weight
//! `λ_2 + … + λ_s` at most `2s·10⁻⁷` above the optimum (checked against Clarabel in
//! the tests).

use nalgebra::{DMatrix, DVector};

use super::clarabel::{self, Cone, ConicProgram, QuadraticTerm, Settings};
use super::ellipsoid_pair::{pair_decompose, PairTables};
use super::SolverError;
use crate::tol::INTERIOR_POINT_KTRATIO;
use crate::Tol;

/// The first barrier weight τ of [`EllipsoidHull::barrier_decompose`].
pub const BARRIER_TAU_START: f64 = 1.0;
/// The factor τ grows by at each centre.
pub const BARRIER_GROWTH: f64 = 10.0;
/// The last τ: the weight is within `2s/τ` of the optimum (see the module docs).
pub const BARRIER_TAU_MAX: f64 = 1e7;
/// A point counts as centred when its Newton decrement is at most this.
pub const BARRIER_CENTRED: f64 = 0.05;
/// At the last τ the point is centred further, to this Newton decrement: the primal
/// point of a centre is exact only at the centre (a few full Newton steps, quadratic
/// convergence).
pub const BARRIER_FINAL_CENTRED: f64 = 1e-7;
/// The cap on Newton steps of one decomposition (the emitted kernels' work bound).
pub const BARRIER_MAX_STEPS: usize = 200;
/// The cap on step halvings when rounding makes a damped step leave the cones.
pub const BARRIER_MAX_HALVINGS: usize = 60;

/// A decomposition by a method of the emitted kernels ([`EllipsoidHull::embedded_decompose`]), with its work.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbeddedDecomposition {
    /// The decomposition.
    pub decomposition: HullDecomposition,
    /// Newton steps taken (0 inside E(P_1)).
    pub steps: usize,
}

/// The ellipsoids `E(P_1) … E(P_s)` of an interpolation, prepared for decompositions.
#[derive(Clone, Debug, PartialEq)]
pub struct EllipsoidHull {
    /// The shape matrices P_i (n×n, symmetric positive definite), in controller order.
    shapes: Vec<DMatrix<f64>>,
    /// `L_i⁻¹` with `P_i = L_i L_iᵀ` (lower triangular): `‖L_i⁻¹ r‖² = rᵀP_i⁻¹r`.
    whiteners: Vec<DMatrix<f64>>,
    /// For exactly two ellipsoids, the tables of the scalar method
    /// ([`super::ellipsoid_pair`]).
    pair: Option<PairTables>,
}

/// A decomposition `x = r_1 + … + r_s`, `r_i ∈ λ_i E(P_i)`, `Σ λ_i = 1`, `λ_i >= 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct HullDecomposition {
    /// The interpolation coefficients λ_1 … λ_s.
    pub lambda: Vec<f64>,
    /// The pieces `r_i = λ_i x̂_i` (n each).
    pub pieces: Vec<DVector<f64>>,
}

impl HullDecomposition {
    /// `λ_2 + … + λ_s`: the objective, and the Lyapunov function of Theorem 4.14.
    pub fn outer_weight(&self) -> f64 {
        self.lambda.iter().skip(1).sum()
    }
}

impl EllipsoidHull {
    /// Prepares the ellipsoids. Fails when there are fewer than two, when their shapes
    /// differ, or when a P_i is not symmetric positive definite (or not finite).
    pub fn try_new(shapes: &[DMatrix<f64>]) -> Result<Self, SolverError> {
        if shapes.len() < 2 {
            return Err(SolverError::BadData(format!(
                "{} ellipsoids: an interpolation needs at least two",
                shapes.len()
            )));
        }
        let n = shapes[0].nrows();
        let mut whiteners = Vec::with_capacity(shapes.len());
        let mut sym = Vec::with_capacity(shapes.len());
        for (i, p) in shapes.iter().enumerate() {
            if p.shape() != (n, n) || n == 0 {
                return Err(SolverError::BadData(format!(
                    "P_{} is {}×{}, expected {n}×{n}",
                    i + 1,
                    p.nrows(),
                    p.ncols()
                )));
            }
            if p.iter().any(|v| !v.is_finite()) {
                return Err(SolverError::BadData(format!(
                    "P_{} has a non-finite entry",
                    i + 1
                )));
            }
            let p = (p + p.transpose()) * 0.5;
            let l = p
                .clone()
                .cholesky()
                .ok_or_else(|| {
                    SolverError::BadData(format!("P_{} is not positive definite", i + 1))
                })?
                .l();
            let l_inv = l.try_inverse().ok_or_else(|| {
                SolverError::BadData(format!("P_{} is numerically singular", i + 1))
            })?;
            whiteners.push(l_inv);
            sym.push(p);
        }
        let pair = match whiteners.as_slice() {
            [l1_inv, l2_inv] => Some(PairTables::new(l1_inv, l2_inv)?),
            _ => None,
        };
        Ok(EllipsoidHull {
            shapes: sym,
            whiteners,
            pair,
        })
    }

    /// The state dimension n.
    pub fn dim(&self) -> usize {
        self.shapes[0].nrows()
    }

    /// The number of ellipsoids s.
    pub fn count(&self) -> usize {
        self.shapes.len()
    }

    /// The shape matrices P_1 … P_s (symmetrised).
    pub fn shapes(&self) -> &[DMatrix<f64>] {
        &self.shapes
    }

    /// `L_1⁻¹ … L_s⁻¹` (lower triangular), `P_i = L_i L_iᵀ`.
    pub fn whiteners(&self) -> &[DMatrix<f64>] {
        &self.whiteners
    }

    /// The tables of the two-ellipsoid method (`Some` exactly when s = 2).
    pub fn pair_tables(&self) -> Option<&PairTables> {
        self.pair.as_ref()
    }

    /// The decomposition of `x` by the method of the emitted kernels: the scalar
    /// root-finding of [`super::ellipsoid_pair`] for two ellipsoids, else
    /// [`EllipsoidHull::barrier_decompose`]. The errors are those of the method.
    pub fn embedded_decompose(
        &self,
        x: &DVector<f64>,
    ) -> Result<EmbeddedDecomposition, SolverError> {
        let Some(tables) = &self.pair else {
            return self.barrier_decompose(x);
        };
        let n = self.dim();
        if x.len() != n || x.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::BadData(format!(
                "the state has {} entries (expected {n}) or a non-finite one",
                x.len()
            )));
        }
        if self.gauge(0, x) <= 1.0 {
            return Ok(EmbeddedDecomposition {
                decomposition: self.trivial(x),
                steps: 0,
            });
        }
        pair_decompose(&self.whiteners, tables, x)
    }

    /// `sqrt(xᵀ P_i⁻¹ x)`: the gauge of `E(P_i)` at x (<= 1 exactly inside).
    pub fn gauge(&self, i: usize, x: &DVector<f64>) -> f64 {
        (&self.whiteners[i] * x).norm()
    }

    /// The decomposition of `x` that minimises `λ_2 + … + λ_s` (see the module docs).
    /// [`SolverError::Infeasible`] when x lies outside the convex hull of the
    /// ellipsoids; [`SolverError::BadData`] for a non-finite or wrongly sized x.
    pub fn decompose(&self, x: &DVector<f64>, tol: &Tol) -> Result<HullDecomposition, SolverError> {
        let (n, s) = (self.dim(), self.count());
        if x.len() != n || x.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::BadData(format!(
                "the state has {} entries (expected {n}) or a non-finite one",
                x.len()
            )));
        }
        if self.gauge(0, x) <= 1.0 {
            return Ok(self.trivial(x));
        }
        let sol = match clarabel::solve_with_retry(
            &self.program(x),
            &QuadraticTerm::default(),
            &Settings {
                accuracy: tol.solver(),
                ktratio: Some(INTERIOR_POINT_KTRATIO),
                max_iter: None,
                equilibrate: true,
            },
        ) {
            Ok(sol) => sol,
            // Clarabel stalls on some hulls (AlmostSolved at states well inside, e.g. a
            // thin E(P_1) of an input-output plant's realisation): the second method, the
            // emitted kernels' own, decides then; its answer passes the same exact test.
            Err(SolverError::Numerical { status }) => {
                return match self.embedded_decompose(x) {
                    Ok(b) => self.exact(x, b.decomposition.lambda, b.decomposition.pieces, tol),
                    Err(SolverError::Infeasible) => Err(SolverError::Infeasible),
                    Err(_) => Err(SolverError::Numerical { status }),
                }
            }
            Err(e) => return Err(e),
        };
        let lambda: Vec<f64> = sol.x[..s].to_vec();
        let pieces: Vec<DVector<f64>> = (0..s)
            .map(|i| DVector::from_column_slice(&sol.x[s + i * n..s + (i + 1) * n]))
            .collect();
        self.exact(x, lambda, pieces, tol)
    }

    /// The decomposition of `x` by the barrier method of the emitted kernels (see the
    /// module docs): [`SolverError::Infeasible`] outside the hull (proved by a dual
    /// point), [`SolverError::Numerical`] at the step cap or when the first piece does
    /// not fit after the residuals (the kernels' fallback cases).
    pub fn barrier_decompose(
        &self,
        x: &DVector<f64>,
    ) -> Result<EmbeddedDecomposition, SolverError> {
        let (n, s) = (self.dim(), self.count());
        if x.len() != n || x.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::BadData(format!(
                "the state has {} entries (expected {n}) or a non-finite one",
                x.len()
            )));
        }
        if self.gauge(0, x) <= 1.0 {
            return Ok(EmbeddedDecomposition {
                decomposition: self.trivial(x),
                steps: 0,
            });
        }
        let c = |i: usize| if i == 0 { 0.0 } else { 1.0 };
        // y = (d, μ).
        let mut y = DVector::zeros(n + 1);
        y[n] = -1.0;
        let mut tau = BARRIER_TAU_START;
        // P_i d, (c_i - μ) and q_i at y.
        let slacks = |y: &DVector<f64>| -> Option<Vec<(DVector<f64>, f64, f64)>> {
            let d = y.rows(0, n).into_owned();
            (0..s)
                .map(|i| {
                    let v = &self.shapes[i] * &d;
                    let head = c(i) - y[n];
                    let q = head * head - d.dot(&v);
                    (head > 0.0 && q > 0.0).then_some((v, head, q))
                })
                .collect()
        };
        let mut at = slacks(&y).ok_or_else(|| SolverError::Numerical {
            status: "the barrier's start is not strictly feasible".into(),
        })?;
        for step in 1..=BARRIER_MAX_STEPS {
            // Gradient and Hessian of f_τ.
            let mut g = DVector::zeros(n + 1);
            g.rows_mut(0, n).copy_from(&(-tau * x));
            g[n] = -tau;
            let mut h = DMatrix::zeros(n + 1, n + 1);
            for (i, (v, head, q)) in at.iter().enumerate() {
                let w = 2.0 / q;
                for a in 0..n {
                    g[a] += w * v[a];
                }
                g[n] += w * head;
                let mut gi = DVector::zeros(n + 1);
                gi.rows_mut(0, n).copy_from(v);
                gi[n] = *head;
                for a in 0..n {
                    for b in 0..n {
                        h[(a, b)] += w * self.shapes[i][(a, b)];
                    }
                }
                h[(n, n)] -= w;
                h.ger(w * w, &gi, &gi, 1.0);
            }
            let chol = h.cholesky().ok_or_else(|| SolverError::Numerical {
                status: "the barrier's Hessian is not positive definite".into(),
            })?;
            let delta_y = -chol.solve(&g);
            let decrement = (-g.dot(&delta_y)).max(0.0).sqrt();
            if tau >= BARRIER_TAU_MAX && decrement <= BARRIER_FINAL_CENTRED {
                return self.barrier_primal(x, &at, tau, step - 1);
            }
            if tau < BARRIER_TAU_MAX && decrement <= BARRIER_CENTRED {
                tau *= BARRIER_GROWTH;
                continue;
            }
            let mut alpha = if decrement > 0.25 {
                1.0 / (1.0 + decrement)
            } else {
                1.0
            };
            let mut next = None;
            for _ in 0..BARRIER_MAX_HALVINGS {
                let candidate = &y + &delta_y * alpha;
                if let Some(a) = slacks(&candidate) {
                    next = Some((candidate, a));
                    break;
                }
                alpha *= 0.5;
            }
            let (candidate, a) = next.ok_or_else(|| SolverError::Numerical {
                status: "no barrier step stays inside the cones".into(),
            })?;
            y = candidate;
            at = a;
            // A strictly dual-feasible point above the primal bound 1 proves x outside.
            if y.rows(0, n).dot(x) + y[n] > 1.0 + 1e-9 {
                return Err(SolverError::Infeasible);
            }
        }
        Err(SolverError::Numerical {
            status: format!("the barrier method took {BARRIER_MAX_STEPS} Newton steps"),
        })
    }

    /// The primal point of a barrier centre, with the first piece taking the residuals.
    fn barrier_primal(
        &self,
        x: &DVector<f64>,
        at: &[(DVector<f64>, f64, f64)],
        tau: f64,
        steps: usize,
    ) -> Result<EmbeddedDecomposition, SolverError> {
        let s = self.count();
        let mut lambda = vec![0.0; s];
        let mut pieces = vec![DVector::zeros(x.len()); s];
        let mut first = x.clone();
        let mut outer = 0.0;
        for i in 1..s {
            let (v, head, q) = &at[i];
            lambda[i] = 2.0 * head / (tau * q);
            pieces[i] = v * (lambda[i] / head);
            outer += lambda[i];
            first -= &pieces[i];
        }
        lambda[0] = 1.0 - outer;
        let g = self.gauge(0, &first);
        if lambda[0].is_nan() || g.is_nan() || lambda[0] < 0.0 || g > lambda[0] {
            return Err(SolverError::Numerical {
                status: format!(
                    "the first piece does not fit after the residuals: gauge {g:.3e} for λ_1 = \
                     {:.3e}",
                    lambda[0]
                ),
            });
        }
        pieces[0] = first;
        Ok(EmbeddedDecomposition {
            decomposition: HullDecomposition { lambda, pieces },
            steps,
        })
    }

    /// Remark 4.12: inside E(P_1), `λ_1 = 1` and `r_1 = x`.
    fn trivial(&self, x: &DVector<f64>) -> HullDecomposition {
        let (n, s) = (self.dim(), self.count());
        let mut lambda = vec![0.0; s];
        lambda[0] = 1.0;
        let mut pieces = vec![DVector::zeros(n); s];
        pieces[0] = x.clone();
        HullDecomposition { lambda, pieces }
    }

    /// The conic program in the variables `[λ_1 … λ_s, r_1 … r_s]`: rows `Σ r_i = x`
    /// and `Σ λ_i = 1` (zero cone), then for each i the second-order cone
    /// `(λ_i, L_i⁻¹ r_i)`.
    fn program(&self, x: &DVector<f64>) -> ConicProgram {
        let (n, s) = (self.dim(), self.count());
        let n_vars = s * (n + 1);
        let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n_vars];
        let cone_row = |i: usize| n + 1 + i * (n + 1);
        for i in 0..s {
            // λ_i: in Σ λ = 1 and the head of its cone.
            columns[i].push((n, 1.0));
            columns[i].push((cone_row(i), -1.0));
            for j in 0..n {
                let col = &mut columns[s + i * n + j];
                col.push((j, 1.0));
                for k in 0..n {
                    let w = self.whiteners[i][(k, j)];
                    if w != 0.0 {
                        col.push((cone_row(i) + 1 + k, -w));
                    }
                }
            }
        }
        let mut b = vec![0.0; n + 1 + s * (n + 1)];
        b[..n].copy_from_slice(x.as_slice());
        b[n] = 1.0;
        let mut cones = vec![Cone::Zero(n + 1)];
        cones.extend((0..s).map(|_| Cone::SecondOrder(n + 1)));
        let mut q = vec![0.0; n_vars];
        for v in q.iter_mut().take(s).skip(1) {
            *v = 1.0;
        }
        ConicProgram {
            q,
            columns,
            b,
            cones,
        }
    }

    /// Makes an interior-point answer exact: each `r_i` (i >= 2) inside `λ_i E(P_i)`
    /// (moved radially onto it when outside by rounding), `λ_i >= 0`, and the first
    /// piece takes the residuals, `r_1 = x - Σ_{i>=2} r_i`, `λ_1 = 1 - Σ_{i>=2} λ_i`,
    /// which must then lie in `λ_1 E(P_1)` to the solver tolerance.
    fn exact(
        &self,
        x: &DVector<f64>,
        mut lambda: Vec<f64>,
        mut pieces: Vec<DVector<f64>>,
        tol: &Tol,
    ) -> Result<HullDecomposition, SolverError> {
        let s = self.count();
        for i in 1..s {
            lambda[i] = lambda[i].max(0.0);
            let g = self.gauge(i, &pieces[i]);
            if g > lambda[i] {
                if g > 0.0 {
                    pieces[i] *= lambda[i] / g;
                } else {
                    pieces[i].fill(0.0);
                }
            }
        }
        let outer: f64 = lambda[1..].iter().sum();
        lambda[0] = 1.0 - outer;
        let mut first = x.clone();
        for r in &pieces[1..] {
            first -= r;
        }
        pieces[0] = first;
        let g = self.gauge(0, &pieces[0]);
        let slack = tol.solver().sqrt();
        if lambda[0] < -slack || g > lambda[0].max(0.0) + slack * (1.0 + x.norm()) {
            return Err(SolverError::Numerical {
                status: format!(
                    "the decomposition leaves the first ellipsoid: gauge {g:.3e} for λ_1 = \
                     {:.3e}",
                    lambda[0]
                ),
            });
        }
        lambda[0] = lambda[0].max(0.0);
        Ok(HullDecomposition { lambda, pieces })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    fn disc(r: f64) -> DMatrix<f64> {
        DMatrix::identity(2, 2) * (r * r)
    }

    #[test]
    fn inside_the_first_ellipsoid_the_answer_is_trivial() {
        let h = EllipsoidHull::try_new(&[disc(1.0), disc(2.0)]).unwrap();
        let d = h.decompose(&dvector![0.3, -0.4], &Tol::default()).unwrap();
        assert_eq!(d.lambda, vec![1.0, 0.0]);
        assert_eq!(d.pieces[0], dvector![0.3, -0.4]);
    }

    /// Two concentric discs of radii 1 and 2: a point at radius ρ ∈ [1, 2] needs
    /// `λ_2 = ρ - 1` ((1-λ)·1 + λ·2 = ρ).
    #[test]
    fn concentric_discs_need_the_radius_minus_one() {
        let h = EllipsoidHull::try_new(&[disc(1.0), disc(2.0)]).unwrap();
        let tol = Tol::default();
        for rho in [1.2, 1.5, 1.99] {
            let x = dvector![rho * 0.6, rho * 0.8];
            let d = h.decompose(&x, &tol).unwrap();
            assert!(
                (d.outer_weight() - (rho - 1.0)).abs() < 1e-6,
                "{rho}: {d:?}"
            );
            let sum = &d.pieces[0] + &d.pieces[1];
            assert!((sum - &x).norm() < 1e-12);
            assert!((d.lambda[0] + d.lambda[1] - 1.0).abs() < 1e-12);
        }
        assert_eq!(
            h.decompose(&dvector![2.1, 0.0], &tol),
            Err(SolverError::Infeasible)
        );
    }

    /// The barrier method of the kernels against the concentric-disc answer: within its
    /// gap 2s/τ, exact decompositions, and infeasibility proved outside.
    #[test]
    fn barrier_method_finds_the_concentric_answer() {
        let h = EllipsoidHull::try_new(&[disc(1.0), disc(2.0)]).unwrap();
        for rho in [1.001, 1.2, 1.5, 1.99, 1.9999] {
            let x = dvector![rho * 0.6, rho * 0.8];
            let b = h.barrier_decompose(&x).unwrap();
            let d = &b.decomposition;
            assert!(
                (d.outer_weight() - (rho - 1.0)).abs() <= 4.0 / BARRIER_TAU_MAX,
                "{rho}: {d:?}"
            );
            let sum = &d.pieces[0] + &d.pieces[1];
            assert!((sum - &x).norm() < 1e-14);
            assert!(h.gauge(0, &d.pieces[0]) <= d.lambda[0]);
            assert!(h.gauge(1, &d.pieces[1]) <= d.lambda[1]);
            assert!(b.steps < BARRIER_MAX_STEPS, "{} steps", b.steps);
        }
        assert_eq!(
            h.barrier_decompose(&dvector![2.01, 0.0]),
            Err(SolverError::Infeasible)
        );
    }

    #[test]
    fn bad_shapes_are_refused() {
        assert!(EllipsoidHull::try_new(&[disc(1.0)]).is_err());
        assert!(EllipsoidHull::try_new(&[disc(1.0), dmatrix![1.0, 2.0; 2.0, 1.0]]).is_err());
        assert!(EllipsoidHull::try_new(&[disc(1.0), DMatrix::identity(3, 3)]).is_err());
    }
}
