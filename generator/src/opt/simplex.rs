//! A dense simplex method for the small linear programs of polytope work: few variables
//! (the state dimension, up to a few dozen) and many rows.
//!
//! `maximize c·x s.t. A x <= b` is solved through its dual `minimize b·y s.t. Aᵀy = c,
//! y >= 0` by the revised simplex method. The basis is n×n whatever the number of rows,
//! and the simplex multipliers of the dual are a vertex of the primal: the answer is an
//! exact active set `A_B x = b_B`, never an interior point of the optimal face (which
//! is what redundancy tests, ray shooting and active-set recovery need).
//!
//! Pricing picks the most violated primal row (Dantzig); after a run of degenerate
//! pivots it switches to Bland's rule, which cannot cycle.

use nalgebra::{DMatrix, DVector};

use super::lp::LpSolution;
use super::SolverError;
use crate::tol::DEGENERATE_RUN_BEFORE_BLAND;
use crate::Tol;

/// `maximize c·x s.t. A x <= b` (x free). The duals are the multipliers `y >= 0` with
/// `Aᵀ y = c`.
pub(crate) fn maximize(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    tol: &Tol,
) -> Result<LpSolution, SolverError> {
    match solve_dual(c, a, b, tol)? {
        DualOutcome::Optimal { x, y } => Ok(LpSolution {
            objective: c.dot(&x),
            x,
            duals: y,
            eq_duals: DVector::zeros(0),
        }),
        DualOutcome::DualUnbounded => Err(SolverError::Infeasible),
        DualOutcome::DualInfeasible => {
            // The primal is unbounded or infeasible: decide with the zero objective.
            match solve_dual(&DVector::zeros(c.len()), a, b, tol)? {
                DualOutcome::Optimal { .. } => Err(SolverError::Unbounded),
                _ => Err(SolverError::Infeasible),
            }
        }
    }
}

enum DualOutcome {
    Optimal {
        x: DVector<f64>,
        y: DVector<f64>,
    },
    /// The dual is unbounded below: the primal is infeasible.
    DualUnbounded,
    /// No `y >= 0` has `Aᵀy = c`: the primal is unbounded (if feasible).
    DualInfeasible,
}

/// The basis matrix: the columns `basis` of `[Aᵀ | diag(σ)]`, built in place (this runs
/// every pivot; building it entry by entry through [`column`] allocated n² vectors).
fn basis_matrix(a: &DMatrix<f64>, sigma: &[f64], basis: &[usize]) -> DMatrix<f64> {
    let m = a.nrows();
    let n = a.ncols();
    let mut out = DMatrix::zeros(n, n);
    for (k, &j) in basis.iter().enumerate() {
        if j < m {
            for i in 0..n {
                out[(i, k)] = a[(j, i)];
            }
        } else {
            out[(j - m, k)] = sigma[j - m];
        }
    }
    out
}

/// Column `j` of the dual's constraint matrix `[Aᵀ | diag(σ)]` (artificials after the m
/// original columns).
fn column(a: &DMatrix<f64>, sigma: &[f64], j: usize) -> DVector<f64> {
    let m = a.nrows();
    if j < m {
        a.row(j).transpose()
    } else {
        let mut e = DVector::zeros(a.ncols());
        e[j - m] = sigma[j - m];
        e
    }
}

fn solve_dual(
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    tol: &Tol,
) -> Result<DualOutcome, SolverError> {
    let m = a.nrows();
    let n = a.ncols();
    let scale = 1.0 + c.amax();
    let sigma: Vec<f64> = c
        .iter()
        .map(|&v| if v >= 0.0 { 1.0 } else { -1.0 })
        .collect();
    // Basis: one variable per dual equation; start with the artificials, y = 0.
    let mut basis: Vec<usize> = (m..m + n).collect();
    let max_pivots = 50 * (m + n) + 1000;
    let mut in_basis = vec![false; m + n];

    // Phase 1 minimises the artificials, phase 2 minimises b·y with artificials barred.
    for phase in 1..=2 {
        let cost = |j: usize| -> f64 {
            match (phase, j < m) {
                (1, true) => 0.0,
                (1, false) => 1.0,
                (_, true) => b[j],
                (_, false) => 0.0,
            }
        };
        let mut degenerate_run = 0usize;
        let mut pivots = 0usize;
        loop {
            pivots += 1;
            if pivots > max_pivots {
                return Err(SolverError::Numerical {
                    status: format!("simplex exceeded {max_pivots} pivots"),
                });
            }
            let basis_matrix = basis_matrix(a, &sigma, &basis);
            let lu = basis_matrix.clone().lu();
            // Basic values y_B = M⁻¹ c, recomputed every pivot so no error accumulates.
            let values = lu.solve(c).ok_or_else(|| SolverError::Numerical {
                status: "singular simplex basis".into(),
            })?;
            let c_b = DVector::from_iterator(n, basis.iter().map(|&j| cost(j)));
            // Multipliers π with Mᵀ π = c_B; in phase 2 π is the primal point x.
            let pi = match lu_transpose_solve(&basis_matrix, &c_b) {
                Some(p) => p,
                None => {
                    return Err(SolverError::Numerical {
                        status: "singular simplex basis".into(),
                    })
                }
            };
            // Price: reduced cost of column j is cost_j - col_jᵀ π; for the m original
            // columns that is one matrix-vector product (A is column-major, so this
            // streams through memory instead of striding row by row).
            let bland = degenerate_run >= DEGENERATE_RUN_BEFORE_BLAND;
            let a_pi = a * &pi;
            in_basis.fill(false);
            for &j in &basis {
                in_basis[j] = true;
            }
            let mut entering: Option<(usize, f64)> = None;
            let candidates = if phase == 1 { m + n } else { m };
            for j in 0..candidates {
                if in_basis[j] {
                    continue;
                }
                let col_pi = if j < m {
                    a_pi[j]
                } else {
                    sigma[j - m] * pi[j - m]
                };
                let rc = cost(j) - col_pi;
                let threshold = tol.feasibility() * (1.0 + cost(j).abs());
                if rc < -threshold {
                    match entering {
                        None => entering = Some((j, rc)),
                        Some((_, best)) if !bland && rc < best => entering = Some((j, rc)),
                        _ => {}
                    }
                    if bland {
                        break;
                    }
                }
            }
            let Some((j_in, _)) = entering else {
                break; // optimal for this phase
            };
            let d = match lu.solve(&column(a, &sigma, j_in)) {
                Some(d) => d,
                None => {
                    return Err(SolverError::Numerical {
                        status: "singular simplex basis".into(),
                    })
                }
            };
            // Ratio test (Bland tie-break on the basic variable's index).
            let mut leave: Option<(usize, f64)> = None;
            for i in 0..n {
                if d[i] > tol.zero_pivot() {
                    let ratio = values[i].max(0.0) / d[i];
                    match leave {
                        None => leave = Some((i, ratio)),
                        Some((li, best)) => {
                            if ratio < best - tol.zero_pivot()
                                || (ratio <= best + tol.zero_pivot() && basis[i] < basis[li])
                            {
                                leave = Some((i, ratio));
                            }
                        }
                    }
                }
            }
            let Some((i_out, step)) = leave else {
                if phase == 1 {
                    return Err(SolverError::Numerical {
                        status: "unbounded phase-1 simplex (bug in icgen)".into(),
                    });
                }
                return Ok(DualOutcome::DualUnbounded);
            };
            if step <= tol.zero_pivot() {
                degenerate_run += 1;
            } else {
                degenerate_run = 0;
            }
            basis[i_out] = j_in;
        }
        if phase == 1 {
            let basis_matrix = basis_matrix(a, &sigma, &basis);
            let values = basis_matrix
                .lu()
                .solve(c)
                .ok_or_else(|| SolverError::Numerical {
                    status: "singular simplex basis".into(),
                })?;
            let infeasibility: f64 = basis
                .iter()
                .zip(values.iter())
                .filter(|(&j, _)| j >= m)
                .map(|(_, &v)| v.abs())
                .sum();
            if infeasibility > tol.feasibility() * scale * 10.0 {
                return Ok(DualOutcome::DualInfeasible);
            }
            drive_out_artificials(a, &sigma, &mut basis, tol);
        }
    }
    // Primal point: the active rows of the basis, A_B x = b_B; an artificial left in the
    // basis marks a direction the rows do not fix (rank-deficient A), set to zero.
    let mut mat = DMatrix::zeros(n, n);
    let mut rhs = DVector::zeros(n);
    for (k, &j) in basis.iter().enumerate() {
        if j < m {
            mat.set_row(k, &a.row(j));
            rhs[k] = b[j];
        } else {
            mat[(k, j - m)] = 1.0;
        }
    }
    let x = mat.lu().solve(&rhs).ok_or_else(|| SolverError::Numerical {
        status: "singular final basis".into(),
    })?;
    let basis_matrix = basis_matrix(a, &sigma, &basis);
    let y_b = basis_matrix
        .lu()
        .solve(c)
        .ok_or_else(|| SolverError::Numerical {
            status: "singular final basis".into(),
        })?;
    let mut y = DVector::zeros(m);
    for (k, &j) in basis.iter().enumerate() {
        if j < m {
            y[j] = y_b[k].max(0.0);
        }
    }
    Ok(DualOutcome::Optimal { x, y })
}

/// Solves `Mᵀ π = c`.
fn lu_transpose_solve(m: &DMatrix<f64>, c: &DVector<f64>) -> Option<DVector<f64>> {
    m.transpose().lu().solve(c)
}

/// Replaces artificials that phase 1 left in the basis at level zero by original
/// columns (degenerate pivots), so that phase 2 works on the original problem.
fn drive_out_artificials(a: &DMatrix<f64>, sigma: &[f64], basis: &mut [usize], tol: &Tol) {
    let m = a.nrows();
    let n = a.ncols();
    for pos in 0..n {
        if basis[pos] < m {
            continue;
        }
        let basis_matrix = basis_matrix(a, sigma, basis);
        let lu = basis_matrix.lu();
        let mut best: Option<(usize, f64)> = None;
        for j in 0..m {
            if basis.contains(&j) {
                continue;
            }
            if let Some(d) = lu.solve(&a.row(j).transpose()) {
                let v = d[pos].abs();
                if v > tol.zero_pivot().sqrt() && best.is_none_or(|(_, bv)| v > bv) {
                    best = Some((j, v));
                }
            }
        }
        if let Some((j, _)) = best {
            basis[pos] = j;
        }
    }
}
