//! The one file that talks to Clarabel: conic programs
//! `minimize qᵀx s.t. b - A x ∈ K` in icgen's own terms, Clarabel's settings chosen in
//! one place, and its statuses mapped onto [`SolverError`]. Only `Solved` is success;
//! `AlmostSolved` reaches a caller only when it asks for it (the SDP modeller, which
//! then checks the point itself).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::SolverError;

/// A cone of the product `K`, in row order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Cone {
    /// `s = 0` on this many rows (equalities).
    Zero(usize),
    /// `s >= 0` on this many rows (inequalities).
    Nonnegative(usize),
    /// Three rows `(a, b, c)` with `b > 0, b·exp(a / b) <= c`.
    Exponential,
    /// The upper triangle of a d×d symmetric matrix, column by column, off-diagonal
    /// entries scaled by √2: `d(d+1)/2` rows that form a PSD matrix.
    PsdTriangle(usize),
}

/// `minimize qᵀx s.t. b - A x ∈ K`, with A stored by columns as `(row, value)` pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct ConicProgram {
    pub q: Vec<f64>,
    pub columns: Vec<Vec<(usize, f64)>>,
    pub b: Vec<f64>,
    pub cones: Vec<Cone>,
}

/// How hard Clarabel should try.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Settings {
    /// Absolute and relative duality gap, and feasibility.
    pub accuracy: f64,
    /// Clarabel's `tol_ktratio` (its default when `None`).
    pub ktratio: Option<f64>,
    /// Iteration cap (Clarabel's default, 200, when `None`).
    pub max_iter: Option<u32>,
    /// Equilibrate the data first (Clarabel's default). Interior-point methods can
    /// stall on nearly parallel rows; a second attempt without equilibration often
    /// converges where the first did not.
    pub equilibrate: bool,
}

/// What Clarabel found, when it found something usable.
#[derive(Clone, Debug)]
pub(crate) struct ConicSolution {
    /// The primal point.
    pub x: Vec<f64>,
    /// The multipliers of the rows, in row order.
    pub z: Vec<f64>,
    /// Clarabel stopped at reduced accuracy (`AlmostSolved`) and the caller accepted it.
    pub reduced_accuracy: bool,
}

/// Solves `program`. `accept_reduced_accuracy` lets `AlmostSolved` through (the caller
/// must check the point); every other status but `Solved` is an error.
pub(crate) fn solve(
    program: &ConicProgram,
    settings: &Settings,
    accept_reduced_accuracy: bool,
) -> Result<ConicSolution, SolverError> {
    let n = program.q.len();
    let m = program.b.len();
    if program.columns.len() != n {
        return Err(SolverError::BadData(format!(
            "{} columns for {n} variables",
            program.columns.len()
        )));
    }
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for col in &program.columns {
        let mut col = col.clone();
        col.sort_by_key(|&(r, _)| r);
        for (r, v) in col {
            if r >= m {
                return Err(SolverError::BadData(format!("row {r} of {m}")));
            }
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, n, colptr, rowval, nzval);
    let p = CscMatrix::<f64>::zeros((n, n));
    let cones: Vec<SupportedConeT<f64>> = program
        .cones
        .iter()
        .map(|c| match *c {
            Cone::Zero(k) => SupportedConeT::ZeroConeT(k),
            Cone::Nonnegative(k) => SupportedConeT::NonnegativeConeT(k),
            Cone::Exponential => SupportedConeT::ExponentialConeT(),
            Cone::PsdTriangle(d) => SupportedConeT::PSDTriangleConeT(d),
        })
        .collect();
    let mut builder = DefaultSettingsBuilder::default();
    builder
        .verbose(false)
        .tol_gap_abs(settings.accuracy)
        .tol_gap_rel(settings.accuracy)
        .tol_feas(settings.accuracy)
        .equilibrate_enable(settings.equilibrate);
    if let Some(k) = settings.ktratio {
        builder.tol_ktratio(k);
    }
    if let Some(it) = settings.max_iter {
        builder.max_iter(it);
    }
    let built = builder
        .build()
        .map_err(|e| SolverError::BadData(format!("solver settings: {e:?}")))?;
    let mut solver = DefaultSolver::new(&p, &program.q, &a, &program.b, &cones, built)
        .map_err(|e| SolverError::BadData(format!("{e}")))?;
    solver.solve();
    let sol = &solver.solution;
    let reduced = sol.status == SolverStatus::AlmostSolved && accept_reduced_accuracy;
    match sol.status {
        SolverStatus::Solved => {}
        _ if reduced => {}
        SolverStatus::PrimalInfeasible => return Err(SolverError::Infeasible),
        SolverStatus::DualInfeasible => return Err(SolverError::Unbounded),
        other => {
            return Err(SolverError::Numerical {
                status: format!("{other:?}"),
            })
        }
    }
    Ok(ConicSolution {
        x: sol.x.clone(),
        z: sol.z.clone(),
        reduced_accuracy: reduced,
    })
}
