//! Model predictive control (Sect. 3.3): the condensed QP (3.20) of Algorithm 3.1 and its
//! implicit solution, one QP per step.
//!
//! The prediction model is the **nominal plant**, the first model vertex `(A_1, B_1)`
//! of law.toml (the one the LQR of `[inner] lqr` is designed for), without the
//! disturbance: MPC as the book states it (3.7) has one model. The law keeps a
//! polytopic or disturbed plant admissible only as far as the nominal prediction does;
//! its certificate ([`crate::pwa::certify`] on [`MpcProblem::nominal_system`]) is for
//! the nominal plant.
//!
//! With `x = [x_1; …; x_N] = A_a x_0 + B_a u` (3.13) and `u = [u_0; …; u_{N-1}]`, the
//! cost `xᵀQ_a x + uᵀR_a u` is `uᵀH u + 2 x_0ᵀF u + x_0ᵀY x_0` (3.15)-(3.16) and the
//! constraints are `G u <= E x_0 + S` (3.19). Dual mode (3.24), the default: the last
//! block of Q_a is the Riccati solution P (3.22) and `x_N` lies in the terminal set
//! Ω_max of the LQR gain (3.23), which gives recursive feasibility and stability
//! (Theorem 3.1); the cost of (3.24) is the one above plus the constant `x_0ᵀQ x_0`.
//! Without terminal ingredients (`law.terminal = false`, Ex. 3.1) every block of Q_a is
//! Q and `x_N ∈ X`.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::LawError;
use crate::geometry::Polytope;
use crate::model::{BoxBounds, ConstrainedSystem, PolytopicModel, Rescale, Scaling};
use crate::opt::mpqp::MultiparametricQp;
use crate::opt::qp::{QuadraticProgram, StepQp};
use crate::opt::SolverError;
use crate::Tol;

/// The dual-mode terminal ingredients of (3.24).
#[derive(Clone, Debug, Serialize)]
pub struct Terminal {
    /// Terminal weight P, the stabilising solution of the Riccati equation (3.22).
    pub p: DMatrix<f64>,
    /// Terminal set Ω (here Ω_max of the LQR gain (3.23), Procedure 2.2), `Ω ⊆ X`.
    pub set: Polytope,
}

/// The MPC problem of one law: its data and the condensed QP (3.20).
#[derive(Clone, Debug, Serialize)]
pub struct MpcProblem {
    /// Prediction horizon N.
    pub horizon: usize,
    /// The nominal A (first model vertex).
    pub a: DMatrix<f64>,
    /// The nominal B (first model vertex).
    pub b: DMatrix<f64>,
    /// Stage weight Q (`[inner] lqr`).
    pub q: DMatrix<f64>,
    /// Stage weight R (`[inner] lqr`).
    pub r: DMatrix<f64>,
    /// State constraints X, on x_1..x_N (x_1..x_{N-1} with a terminal set), and Θ of
    /// the explicit law.
    pub x_set: Polytope,
    /// Input constraints U, on u_0..u_{N-1}.
    pub u_set: Polytope,
    /// Terminal cost and set (3.24); `None`: Q on x_N and `x_N ∈ X`.
    pub terminal: Option<Terminal>,
    /// H of (3.16), `B_aᵀQ_aB_a + R_a` (`N nu × N nu`).
    pub h: DMatrix<f64>,
    /// F of (3.16), `A_aᵀQ_aB_a` (`nx × N nu`).
    pub f: DMatrix<f64>,
    /// Y of (3.16), `A_aᵀQ_aA_a` (`nx × nx`).
    pub y: DMatrix<f64>,
    /// G of (3.19): the rows of U for each u_t, then those of X (or Ω) for each x_t
    /// applied to `B_a u`.
    pub g: DMatrix<f64>,
    /// E of (3.19): zeros for the input rows, `-F_x^a A_a` for the state rows.
    pub e: DMatrix<f64>,
    /// S of (3.19): `g_u` for each u_t, then `g_x` (or Ω's right-hand side) per x_t.
    pub s: DVector<f64>,
    /// `2H` factored and G's rows scaled, once for all the steps of the implicit law.
    #[serde(skip)]
    step_qp: StepQp,
}

/// The result of one implicit MPC step.
#[derive(Clone, Debug, PartialEq)]
pub struct MpcStep {
    /// u_0, the input applied (length nu).
    pub u: DVector<f64>,
    /// The whole optimal input sequence `u_0..u_{N-1}` (length `N nu`).
    pub sequence: DVector<f64>,
    /// The optimal working set: rows of G, the warm start of the next step.
    pub active: Vec<usize>,
    /// Active-set iterations of the QP solver.
    pub iterations: usize,
}

impl MpcProblem {
    /// Builds H, F, Y (3.16) and G, E, S (3.19) for `x+ = A x + B u`, stage weights Q
    /// and R, constraints X and U, horizon N and the optional terminal ingredients.
    #[allow(clippy::too_many_arguments)]
    pub fn try_new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
        x_set: &Polytope,
        u_set: &Polytope,
        terminal: Option<Terminal>,
        horizon: usize,
    ) -> Result<Self, LawError> {
        let nx = a.nrows();
        let nu = b.ncols();
        let n = horizon;
        let shapes_ok = a.ncols() == nx
            && b.nrows() == nx
            && q.shape() == (nx, nx)
            && r.shape() == (nu, nu)
            && x_set.dim() == nx
            && u_set.dim() == nu
            && terminal
                .as_ref()
                .is_none_or(|t| t.p.shape() == (nx, nx) && t.set.dim() == nx);
        if !shapes_ok || n == 0 {
            return Err(LawError::Internal(format!(
                "MPC data of inconsistent shapes (A {}×{}, B {}×{}, Q {}×{}, R {}×{}, \
                 horizon {n})",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols(),
                q.nrows(),
                q.ncols(),
                r.nrows(),
                r.ncols()
            )));
        }
        // A_a and B_a of (3.13): block t-1 is x_t = A^t x_0 + Σ_{j<t} A^{t-1-j} B u_j.
        let mut powers = vec![DMatrix::identity(nx, nx)];
        for t in 0..n {
            let next = a * &powers[t];
            powers.push(next);
        }
        let mut a_a = DMatrix::zeros(n * nx, nx);
        let mut b_a = DMatrix::zeros(n * nx, n * nu);
        for t in 1..=n {
            a_a.view_mut(((t - 1) * nx, 0), (nx, nx))
                .copy_from(&powers[t]);
            for j in 0..t {
                b_a.view_mut(((t - 1) * nx, j * nu), (nx, nu))
                    .copy_from(&(&powers[t - 1 - j] * b));
            }
        }
        let mut q_a = DMatrix::zeros(n * nx, n * nx);
        let mut r_a = DMatrix::zeros(n * nu, n * nu);
        for t in 0..n {
            let weight = match (&terminal, t + 1 == n) {
                (Some(term), true) => &term.p,
                _ => q,
            };
            q_a.view_mut((t * nx, t * nx), (nx, nx)).copy_from(weight);
            r_a.view_mut((t * nu, t * nu), (nu, nu)).copy_from(r);
        }
        let h = b_a.transpose() * &q_a * &b_a + r_a;
        let h = (&h + h.transpose()) * 0.5;
        let f = a_a.transpose() * &q_a * &b_a;
        let y = a_a.transpose() * &q_a * &a_a;

        // (3.17)-(3.19): F_u^a u <= g_u^a, F_x^a (A_a x_0 + B_a u) <= g_x^a.
        let (fu, gu) = (u_set.a(), u_set.b());
        let state_rows: Vec<(&DMatrix<f64>, &DVector<f64>)> = (1..=n)
            .map(|t| match (&terminal, t == n) {
                (Some(term), true) => (term.set.a(), term.set.b()),
                _ => (x_set.a(), x_set.b()),
            })
            .collect();
        let m_u = n * fu.nrows();
        let m_x: usize = state_rows.iter().map(|(f, _)| f.nrows()).sum();
        let mut g = DMatrix::zeros(m_u + m_x, n * nu);
        let mut e = DMatrix::zeros(m_u + m_x, nx);
        let mut s = DVector::zeros(m_u + m_x);
        for t in 0..n {
            let row = t * fu.nrows();
            g.view_mut((row, t * nu), (fu.nrows(), nu)).copy_from(fu);
            s.rows_mut(row, fu.nrows()).copy_from(gu);
        }
        let mut row = m_u;
        for (t, (fx, gx)) in state_rows.iter().enumerate() {
            let k = fx.nrows();
            let b_rows = b_a.rows(t * nx, nx);
            let a_rows = a_a.rows(t * nx, nx);
            g.rows_mut(row, k).copy_from(&(*fx * b_rows));
            e.rows_mut(row, k).copy_from(&(-(*fx * a_rows)));
            s.rows_mut(row, k).copy_from(gx);
            row += k;
        }
        Ok(MpcProblem {
            horizon,
            a: a.clone(),
            b: b.clone(),
            q: q.clone(),
            r: r.clone(),
            x_set: x_set.clone(),
            u_set: u_set.clone(),
            terminal,
            h,
            f,
            y,
            g,
            e,
            s,
            step_qp: StepQp::default(),
        })
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        self.a.nrows()
    }

    /// Input dimension.
    pub fn nu(&self) -> usize {
        self.b.ncols()
    }

    /// QP (3.20) at `x`, scaled for [`crate::opt::qp::solve`]: `½ uᵀ(2H)u + (2Fᵀx)ᵀu` subject to
    /// `G u <= S + E x`.
    pub fn qp_at(&self, x: &DVector<f64>) -> QuadraticProgram {
        QuadraticProgram::new(
            &self.h * 2.0,
            self.f.transpose() * x * 2.0,
            self.g.clone(),
            &self.s + &self.e * x,
        )
    }

    /// (3.20) with θ = x(k) as a multiparametric QP over Θ = X.
    pub fn multiparametric(&self) -> MultiparametricQp {
        MultiparametricQp {
            h: &self.h * 2.0,
            f_theta: self.f.transpose() * 2.0,
            f: DVector::zeros(self.h.nrows()),
            g: self.g.clone(),
            w: self.s.clone(),
            s: self.e.clone(),
            theta_set: (self.x_set.a().clone(), self.x_set.b().clone()),
        }
    }

    /// One step of Algorithm 3.1: solves (3.20) at `x` by the dual active-set method,
    /// warm-started from `warm` (the previous step's [`MpcStep::active`]; `&[]` is a
    /// cold start; either gives the same optimum), and returns u_0.
    pub fn control(
        &self,
        x: &DVector<f64>,
        warm: &[usize],
        tol: &Tol,
    ) -> Result<MpcStep, LawError> {
        let qp_error = |source| LawError::Qp {
            x: x.iter().copied().collect(),
            source,
        };
        let f = self.f.transpose() * x * 2.0;
        let w = &self.s + &self.e * x;
        match self.step_qp.solve(&self.h, &self.g, &f, &w, warm, tol) {
            Ok(sol) => Ok(MpcStep {
                u: sol.z.rows(0, self.nu()).into_owned(),
                sequence: sol.z,
                active: sol.active,
                iterations: sol.iterations,
            }),
            Err(SolverError::Infeasible) => Err(LawError::OutsideDomain {
                x: x.iter().copied().collect(),
                what: format!(
                    "the MPC QP (3.20) of horizon {} is infeasible there",
                    self.horizon
                ),
            }),
            Err(source) => Err(qp_error(source)),
        }
    }

    /// The system the explicit law is certified for: the nominal model alone, without
    /// disturbance, with X and U (and the box of U when `u_box`).
    pub fn nominal_system(&self, u_box: Option<&BoxBounds>) -> Result<ConstrainedSystem, LawError> {
        let model = PolytopicModel::from_pairs(&[(self.a.clone(), self.b.clone())])
            .map_err(|e| LawError::Internal(format!("the nominal MPC model: {}", e.0)))?;
        ConstrainedSystem::try_new(
            model,
            self.x_set.clone(),
            self.u_set.clone(),
            u_box.cloned(),
        )
        .map_err(|e| LawError::Internal(format!("the nominal MPC system: {}", e.0)))
    }
}

impl Rescale for MpcProblem {
    /// The same problem in other units: the ingredients are rescaled and the condensed
    /// matrices rebuilt from them.
    fn rescale(&self, sc: &Scaling) -> Self {
        let terminal = self.terminal.as_ref().map(|t| Terminal {
            p: sc.state_form(&t.p),
            set: sc.state_set(&t.set),
        });
        MpcProblem::try_new(
            &sc.state_matrix(&self.a),
            &sc.input_matrix(&self.b),
            &sc.state_form(&self.q),
            &sc.input_form(&self.r),
            &sc.state_set(&self.x_set),
            &sc.input_set(&self.u_set),
            terminal,
            self.horizon,
        )
        .expect("bug in icgen: rescaling kept the shapes of a valid MPC problem")
    }
}
