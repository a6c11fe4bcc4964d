//! Linear programs: algorithms state them as `minimize c·x s.t. A x <= b, E x = f` with
//! dense nalgebra data and get back an [`LpSolution`] (an exact vertex of the optimal
//! face, by the dense simplex method) or a [`SolverError`]. Clarabel's interior-point
//! method solves the same problems as an independent cross-check; only its `Solved`
//! counts as success, so a caller never builds a set on a doubtful optimum.

use nalgebra::{DMatrix, DVector};

use super::clarabel::{self, Cone, ConicProgram, QuadraticTerm, Settings};
use super::{simplex, SolverError};
use crate::tol::INTERIOR_POINT_KTRATIO;
use crate::Tol;

/// An optimal point of a linear program.
#[derive(Debug, Clone)]
pub struct LpSolution {
    /// The optimal point (length `c.len()`), a vertex of the optimal face.
    pub x: DVector<f64>,
    /// `c·x` at `x`: the minimum, or for [`maximize`] the maximum.
    pub objective: f64,
    /// Multipliers of the inequality rows (`>= 0`), in row order.
    pub duals: DVector<f64>,
    /// Multipliers of the equality rows, in row order.
    pub eq_duals: DVector<f64>,
}

/// `minimize c·x s.t. A x <= b`.
pub fn minimize(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    tol: &Tol,
) -> Result<LpSolution, SolverError> {
    let empty = DMatrix::zeros(0, c.len());
    minimize_eq(c, a, b, &empty, &DVector::zeros(0), tol)
}

/// `maximize c·x s.t. A x <= b`; the objective is returned with the sign of the maximum.
pub fn maximize(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    tol: &Tol,
) -> Result<LpSolution, SolverError> {
    let mut s = minimize(&-c, a, b, tol)?;
    s.objective = -s.objective;
    Ok(s)
}

/// `minimize c·x s.t. A x <= b, E x = f`, by the dense simplex method (an exact vertex
/// of the optimal face). Equalities enter as pairs of opposite rows.
pub fn minimize_eq(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    e: &DMatrix<f64>,
    f: &DVector<f64>,
    tol: &Tol,
) -> Result<LpSolution, SolverError> {
    check_data(c, a, b, e, f)?;
    let n = c.len();
    let (m_ineq, m_eq) = (a.nrows(), e.nrows());
    let mut a_all = DMatrix::zeros(m_ineq + 2 * m_eq, n);
    let mut b_all = DVector::zeros(m_ineq + 2 * m_eq);
    a_all.view_mut((0, 0), (m_ineq, n)).copy_from(a);
    b_all.rows_mut(0, m_ineq).copy_from(b);
    a_all.view_mut((m_ineq, 0), (m_eq, n)).copy_from(e);
    b_all.rows_mut(m_ineq, m_eq).copy_from(f);
    a_all.view_mut((m_ineq + m_eq, 0), (m_eq, n)).copy_from(&-e);
    b_all.rows_mut(m_ineq + m_eq, m_eq).copy_from(&-f);
    let mut s = simplex::maximize(&-c, &a_all, &b_all, tol)?;
    s.objective = -s.objective;
    let y = s.duals.clone();
    s.duals = y.rows(0, m_ineq).into_owned();
    s.eq_duals = y.rows(m_ineq, m_eq) - y.rows(m_ineq + m_eq, m_eq);
    Ok(s)
}

fn check_data(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    e: &DMatrix<f64>,
    f: &DVector<f64>,
) -> Result<(), SolverError> {
    let n = c.len();
    if a.ncols() != n || e.ncols() != n || a.nrows() != b.len() || e.nrows() != f.len() {
        return Err(SolverError::BadData(format!(
            "c has {n} entries, A is {}x{}, b has {}, E is {}x{}, f has {}",
            a.nrows(),
            a.ncols(),
            b.len(),
            e.nrows(),
            e.ncols(),
            f.len()
        )));
    }
    let mut all = c
        .iter()
        .chain(a.iter())
        .chain(b.iter())
        .chain(e.iter())
        .chain(f.iter());
    if let Some(v) = all.find(|v| !v.is_finite()) {
        return Err(SolverError::BadData(format!("non-finite coefficient {v}")));
    }
    Ok(())
}

/// `minimize c·x s.t. A x <= b, E x = f` by Clarabel's interior-point method: an
/// independent second solver, used to cross-check the simplex method in tests.
pub fn minimize_eq_interior_point(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    e: &DMatrix<f64>,
    f: &DVector<f64>,
    tol: &Tol,
) -> Result<LpSolution, SolverError> {
    check_data(c, a, b, e, f)?;
    let n = c.len();
    let m_ineq = a.nrows();
    let m_eq = e.nrows();
    if m_ineq + m_eq == 0 {
        // Clarabel needs at least one row; with none the answer is immediate.
        return if c.iter().all(|&v| v == 0.0) {
            Ok(LpSolution {
                x: DVector::zeros(n),
                objective: 0.0,
                duals: DVector::zeros(0),
                eq_duals: DVector::zeros(0),
            })
        } else {
            Err(SolverError::Unbounded)
        };
    }
    // Rows [E; A]: the equalities first, as the cone order says.
    let columns: Vec<Vec<(usize, f64)>> = (0..n)
        .map(|j| {
            let eq = (0..m_eq).map(|i| (i, e[(i, j)]));
            let ineq = (0..m_ineq).map(|i| (m_eq + i, a[(i, j)]));
            eq.chain(ineq).filter(|&(_, v)| v != 0.0).collect()
        })
        .collect();
    let mut rhs: Vec<f64> = f.iter().copied().collect();
    rhs.extend(b.iter().copied());
    let mut cones = Vec::new();
    if m_eq > 0 {
        cones.push(Cone::Zero(m_eq));
    }
    if m_ineq > 0 {
        cones.push(Cone::Nonnegative(m_ineq));
    }
    let program = ConicProgram {
        q: c.iter().copied().collect(),
        columns,
        b: rhs,
        cones,
    };
    let first = Settings {
        accuracy: tol.solver(),
        ktratio: Some(INTERIOR_POINT_KTRATIO),
        max_iter: None,
        equilibrate: true,
    };
    let sol = clarabel::solve_with_retry(&program, &QuadraticTerm::default(), &first)?;
    let x = DVector::from_vec(sol.x);
    let objective = c.dot(&x);
    Ok(LpSolution {
        x,
        objective,
        duals: DVector::from_iterator(m_ineq, sol.z[m_eq..].iter().copied()),
        eq_duals: DVector::from_iterator(m_eq, sol.z[..m_eq].iter().copied()),
    })
}
