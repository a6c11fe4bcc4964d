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

use super::Tol;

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

/// `minimize c·x s.t. A x <= b, E x = f`.
pub fn minimize_eq(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    e: &DMatrix<f64>,
    f: &DVector<f64>,
    tol: &Tol,
) -> Result<LpSolution, LpError> {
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
    let all_finite = c.iter().chain(a.iter()).chain(b.iter()).chain(e.iter()).chain(f.iter());
    if let Some(v) = all_finite.into_iter().find(|v| !v.is_finite()) {
        return Err(LpError::BadData(format!("non-finite coefficient {v}")));
    }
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
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(tol.solver)
        .tol_gap_rel(tol.solver)
        .tol_feas(tol.solver)
        .tol_ktratio(1e-7)
        .build()
        .map_err(|e| LpError::BadData(format!("solver settings: {e:?}")))?;
    let q: Vec<f64> = c.iter().copied().collect();
    let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &rhs, &cones, settings)
        .map_err(|e| LpError::BadData(format!("{e}")))?;
    solver.solve();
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
