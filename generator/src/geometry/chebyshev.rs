//! Chebyshev ball, emptiness, dimension and boundedness tests: each one linear program.

use nalgebra::{DMatrix, DVector};

use super::{GeometryError, Polytope};
use crate::opt::lp;
use crate::opt::SolverError;
use crate::Tol;

/// The largest ball `{c + r·e : |e| <= 1}` inside a polytope.
///
/// The radius may be negative: the LP `max r s.t. a_i·x + r <= b_i` is always feasible,
/// and a negative optimum measures how far the system is from having a solution.
#[derive(Clone, Debug, PartialEq)]
pub struct ChebyshevBall {
    /// Centre `c` (length n); inside the set when `radius >= 0`.
    pub center: DVector<f64>,
    /// Radius `r`, the smallest slack `b_i - a_i·c` (rows are unit-norm); negative when
    /// the set is empty, about zero when it is lower-dimensional.
    pub radius: f64,
}

impl Polytope {
    /// Chebyshev ball (centre and radius). `Unbounded` when the set contains balls of any
    /// radius (e.g. a half-space or the whole space).
    pub fn chebyshev_ball(&self, tol: &Tol) -> Result<ChebyshevBall, GeometryError> {
        let n = self.dim();
        if self.n_rows() == 0 {
            return Err(GeometryError::Unbounded(
                "a set with no constraints has no Chebyshev ball".into(),
            ));
        }
        let m = self.n_rows();
        let mut a = DMatrix::zeros(m, n + 1);
        a.view_mut((0, 0), (m, n)).copy_from(self.a());
        a.column_mut(n).fill(1.0);
        let mut c = DVector::zeros(n + 1);
        c[n] = 1.0;
        match lp::maximize(&c, &a, self.b(), tol) {
            Ok(s) => Ok(ChebyshevBall {
                center: s.x.rows(0, n).into_owned(),
                radius: s.x[n],
            }),
            Err(SolverError::Unbounded) => Err(GeometryError::Unbounded(
                "the set contains balls of every radius".into(),
            )),
            Err(e) => Err(GeometryError::Lp {
                context: "computing the Chebyshev ball".into(),
                source: e,
            }),
        }
    }

    /// `true` when no point satisfies every row (up to the feasibility tolerance).
    pub fn is_empty(&self, tol: &Tol) -> Result<bool, GeometryError> {
        match self.chebyshev_ball(tol) {
            Ok(ball) => Ok(ball.radius < -tol.feasibility()),
            Err(GeometryError::Unbounded(_)) => Ok(false),
            Err(e) => Err(e),
        }
    }

    /// `true` when the set contains a ball of radius above the feasibility tolerance.
    pub fn is_full_dimensional(&self, tol: &Tol) -> Result<bool, GeometryError> {
        match self.chebyshev_ball(tol) {
            Ok(ball) => Ok(ball.radius > tol.feasibility()),
            Err(GeometryError::Unbounded(_)) => Ok(true),
            Err(e) => Err(e),
        }
    }

    /// `true` when the recession cone `{d : A d <= 0}` is `{0}`, i.e. the set (if not
    /// empty) is bounded.
    ///
    /// By Stiemke's alternative the cone is `{0}` exactly when `A` has full column rank
    /// and some `y > 0` has `Aᵀ y = 0`; scaling makes `y >= 1` equivalent, one LP.
    pub fn is_bounded(&self, tol: &Tol) -> Result<bool, GeometryError> {
        let n = self.dim();
        let m = self.n_rows();
        if m <= n {
            return Ok(false);
        }
        let rank = self.a().clone().svd(false, false).rank(tol.zero_pivot());
        if rank < n {
            return Ok(false);
        }
        let ineq = -DMatrix::<f64>::identity(m, m);
        let rhs = -DVector::<f64>::from_element(m, 1.0);
        let eq = self.a().transpose();
        let zero = DVector::zeros(n);
        // Minimising the sum keeps y, and the solver's numbers, of moderate size.
        let c = DVector::from_element(m, 1.0);
        match lp::minimize_eq(&c, &ineq, &rhs, &eq, &zero, tol) {
            Ok(_) => Ok(true),
            Err(SolverError::Infeasible) => Ok(false),
            Err(e) => Err(GeometryError::Lp {
                context: "testing boundedness".into(),
                source: e,
            }),
        }
    }

    /// A direction `d`, `|d| = 1`, with `A d <= 0` when the set is unbounded, for error
    /// messages that tell the user which way the set is open.
    pub fn recession_direction(&self, tol: &Tol) -> Result<Option<DVector<f64>>, GeometryError> {
        if self.is_bounded(tol)? {
            return Ok(None);
        }
        let n = self.dim();
        // Search ± each axis and the row-space complement: max e·d over {A d <= 0, |d|_inf <= 1}.
        let mut a = DMatrix::zeros(self.n_rows() + 2 * n, n);
        a.view_mut((0, 0), (self.n_rows(), n)).copy_from(self.a());
        let mut b = DVector::zeros(self.n_rows() + 2 * n);
        for j in 0..n {
            a[(self.n_rows() + j, j)] = 1.0;
            a[(self.n_rows() + n + j, j)] = -1.0;
            b[self.n_rows() + j] = 1.0;
            b[self.n_rows() + n + j] = 1.0;
        }
        for j in 0..n {
            for sign in [1.0, -1.0] {
                let mut c = DVector::zeros(n);
                c[j] = sign;
                let s = lp::maximize(&c, &a, &b, tol)
                    .map_err(GeometryError::lp("finding a recession direction"))?;
                // A non-trivial cone reaches 1 in some ±e_j within the unit box.
                if s.objective > 0.5 {
                    let d = &s.x / s.x.norm();
                    return Ok(Some(d));
                }
            }
        }
        Ok(None)
    }
}
