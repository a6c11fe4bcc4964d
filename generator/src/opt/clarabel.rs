//! The one file that talks to Clarabel: conic programs
//! `minimize ½ xᵀP x + qᵀx s.t. b - A x ∈ K` in icgen's own terms (P is empty, `P = 0`,
//! for the LPs and SDPs; [`solve_with_quadratic`] adds it for the QP cross-check), Clarabel's settings chosen in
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
    /// `d` rows `(t, z)` with `t >= ‖z‖` (the second-order cone).
    SecondOrder(usize),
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

/// The quadratic term `½ xᵀP x` of a conic program: the upper triangle of the symmetric
/// positive semidefinite P (n×n), column by column as `(row, value)` pairs with
/// `row <= column`. The default, no columns, is `P = 0` (a linear objective).
///
/// It is an argument of [`solve_with_quadratic`] rather than a field of
/// [`ConicProgram`], so that every program built as a struct literal (the LP and SDP
/// modellers) stays as it is.
#[derive(Clone, Debug, Default)]
pub(crate) struct QuadraticTerm {
    pub columns: Vec<Vec<(usize, f64)>>,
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
    /// Interior-point iterations taken.
    pub iterations: u32,
}

/// Solves `program`. `accept_reduced_accuracy` lets `AlmostSolved` through (the caller
/// must check the point); every other status but `Solved` is an error.
pub(crate) fn solve(
    program: &ConicProgram,
    settings: &Settings,
    accept_reduced_accuracy: bool,
) -> Result<ConicSolution, SolverError> {
    solve_with_quadratic(
        program,
        &QuadraticTerm::default(),
        settings,
        accept_reduced_accuracy,
    )
}

/// Iteration cap of the second interior-point attempt (Clarabel's default is 200).
const RETRY_MAX_ITER: u32 = 400;

/// [`solve_with_quadratic`] (reduced accuracy refused), and when that stops on a
/// numerical difficulty a second attempt without equilibration and with a higher
/// iteration cap: interior-point methods can stall on nearly parallel rows (sets with
/// many almost equal facets), and the second attempt usually converges.
pub(crate) fn solve_with_retry(
    program: &ConicProgram,
    quadratic: &QuadraticTerm,
    first: &Settings,
) -> Result<ConicSolution, SolverError> {
    match solve_with_quadratic(program, quadratic, first, false) {
        Err(SolverError::Numerical { .. }) => solve_with_quadratic(
            program,
            quadratic,
            &Settings {
                max_iter: Some(RETRY_MAX_ITER),
                equilibrate: false,
                ..*first
            },
            false,
        ),
        other => other,
    }
}

/// [`solve`] with the objective `½ xᵀP x + qᵀx`; `quadratic` has no columns (`P = 0`)
/// or one per variable.
pub(crate) fn solve_with_quadratic(
    program: &ConicProgram,
    quadratic: &QuadraticTerm,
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
    let p = quadratic_matrix(n, quadratic)?;
    let cones: Vec<SupportedConeT<f64>> = program
        .cones
        .iter()
        .map(|c| match *c {
            Cone::Zero(k) => SupportedConeT::ZeroConeT(k),
            Cone::Nonnegative(k) => SupportedConeT::NonnegativeConeT(k),
            Cone::Exponential => SupportedConeT::ExponentialConeT(),
            Cone::SecondOrder(d) => SupportedConeT::SecondOrderConeT(d),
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
        iterations: sol.iterations,
    })
}

/// P as Clarabel's upper-triangular compressed-column matrix.
fn quadratic_matrix(n: usize, quadratic: &QuadraticTerm) -> Result<CscMatrix<f64>, SolverError> {
    if quadratic.columns.is_empty() {
        return Ok(CscMatrix::<f64>::zeros((n, n)));
    }
    if quadratic.columns.len() != n {
        return Err(SolverError::BadData(format!(
            "the quadratic term has {} columns for {n} variables",
            quadratic.columns.len()
        )));
    }
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for (j, col) in quadratic.columns.iter().enumerate() {
        let mut col = col.clone();
        col.sort_by_key(|&(r, _)| r);
        for (r, v) in col {
            if r > j {
                return Err(SolverError::BadData(format!(
                    "quadratic term entry ({r}, {j}) lies below the diagonal; give the \
                     upper triangle only"
                )));
            }
            if !v.is_finite() {
                return Err(SolverError::BadData(format!(
                    "non-finite quadratic coefficient {v} at ({r}, {j})"
                )));
            }
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    Ok(CscMatrix::new(n, n, colptr, rowval, nzval))
}
