//! The one place where icgen talks to Clarabel.
//!
//! Algorithms state their linear programs as `minimize c·x s.t. A x <= b, E x = f`
//! with dense nalgebra data and get back an [`LpSolution`] or an [`LpError`]. Only
//! Clarabel's `Solved` counts as success: a reduced-accuracy answer is reported as
//! [`LpError::Numerical`] so that a caller never builds a set on a doubtful optimum.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};
use thiserror::Error;

use super::simplex;
use crate::tol::INTERIOR_POINT_KTRATIO;
use crate::Tol;

/// Why a linear program has no usable optimum.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LpError {
    #[error("the linear program is infeasible")]
    Infeasible,
    #[error("the linear program is unbounded")]
    Unbounded,
    #[error("the solver stopped with status {status} (numerical difficulty)")]
    Numerical { status: String },
    #[error("bad linear program data: {0}")]
    BadData(String),
}

/// An optimal point of a linear program.
#[derive(Debug, Clone)]
pub struct LpSolution {
    pub x: DVector<f64>,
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
) -> Result<LpSolution, LpError> {
    let empty = DMatrix::zeros(0, c.len());
    minimize_eq(c, a, b, &empty, &DVector::zeros(0), tol)
}

/// `maximize c·x s.t. A x <= b`; the objective is returned with the sign of the maximum.
pub fn maximize(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    tol: &Tol,
) -> Result<LpSolution, LpError> {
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
) -> Result<LpSolution, LpError> {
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
) -> Result<(), LpError> {
    let n = c.len();
    if a.ncols() != n || e.ncols() != n || a.nrows() != b.len() || e.nrows() != f.len() {
        return Err(LpError::BadData(format!(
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
        return Err(LpError::BadData(format!("non-finite coefficient {v}")));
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
) -> Result<LpSolution, LpError> {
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
            Err(LpError::Unbounded)
        };
    }

    // Stack [E; A] column by column into compressed sparse column form.
    let m = m_eq + m_ineq;
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..n {
        for i in 0..m_eq {
            let v = e[(i, j)];
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        for i in 0..m_ineq {
            let v = a[(i, j)];
            if v != 0.0 {
                rowval.push(m_eq + i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    let a_csc = CscMatrix::new(m, n, colptr, rowval, nzval);
    let p_csc = CscMatrix::<f64>::zeros((n, n));
    let mut rhs: Vec<f64> = f.iter().copied().collect();
    rhs.extend(b.iter().copied());
    let mut cones = Vec::new();
    if m_eq > 0 {
        cones.push(SupportedConeT::ZeroConeT(m_eq));
    }
    if m_ineq > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(m_ineq));
    }
    let q: Vec<f64> = c.iter().copied().collect();
    // Interior-point methods can stall on nearly parallel rows (sets with many almost
    // equal facets); a second attempt without equilibration and with static
    // regularisation off usually converges where the default did not.
    let mut solver = run_clarabel(&p_csc, &q, &a_csc, &rhs, &cones, tol, true)?;
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::PrimalInfeasible | SolverStatus::DualInfeasible
    ) {
        solver = run_clarabel(&p_csc, &q, &a_csc, &rhs, &cones, tol, false)?;
    }
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved => {
            let x = DVector::from_vec(sol.x.clone());
            let objective = c.dot(&x);
            Ok(LpSolution {
                x,
                objective,
                duals: DVector::from_iterator(m_ineq, sol.z[m_eq..].iter().copied()),
                eq_duals: DVector::from_iterator(m_eq, sol.z[..m_eq].iter().copied()),
            })
        }
        SolverStatus::PrimalInfeasible => Err(LpError::Infeasible),
        SolverStatus::DualInfeasible => Err(LpError::Unbounded),
        other => Err(LpError::Numerical {
            status: format!("{other:?}"),
        }),
    }
}

fn run_clarabel(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
    tol: &Tol,
    first_attempt: bool,
) -> Result<DefaultSolver<f64>, LpError> {
    let mut builder = DefaultSettingsBuilder::default();
    builder
        .verbose(false)
        .tol_gap_abs(tol.solver())
        .tol_gap_rel(tol.solver())
        .tol_feas(tol.solver())
        .tol_ktratio(INTERIOR_POINT_KTRATIO);
    if !first_attempt {
        builder.equilibrate_enable(false).max_iter(400);
    }
    let settings = builder
        .build()
        .map_err(|e| LpError::BadData(format!("solver settings: {e:?}")))?;
    let mut solver = DefaultSolver::new(p, q, a, b, cones, settings)
        .map_err(|e| LpError::BadData(format!("{e}")))?;
    solver.solve();
    Ok(solver)
}
