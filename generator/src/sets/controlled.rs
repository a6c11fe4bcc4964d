//! N-step robustly controlled invariant sets C_N (Definition 2.31, Procedure 2.3).

use nalgebra::DMatrix;
use serde::Serialize;

use super::disturbance::tighten;
use super::progress::{Observer, Silent};
use super::{Disturbance, SetError};
use crate::geometry::{Polytope, Tol};

/// The result of Procedure 2.3.
#[derive(Clone, Debug, Serialize)]
pub struct ControlledSet {
    /// `C_N` (equal to the maximal robustly controlled invariant set when
    /// `converged_at` is set).
    pub set: Polytope,
    /// The N asked for.
    pub horizon: usize,
    /// The first index i with `C_i = C_{i+1}`, if it is at most N.
    pub converged_at: Option<usize>,
    /// Number of rows of every `C_i`, i = 0..=N (or up to convergence).
    pub rows_per_step: Vec<usize>,
}

/// One-step robustly controlled set (2.36) of `target` inside `x`:
/// `{x ∈ X : ∃u ∈ U, A_j x + B_j u + D w ∈ target ∀j, ∀w ∈ W}`, by projecting the
/// `(x, u)` polytope onto `x`.
pub fn one_step_controlled_set(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    target: &Polytope,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    let n = x.dim();
    let m = u.dim();
    let tight = tighten(target, dist, tol)?;
    let mut rows = Vec::new();
    for (a, b) in model {
        if a.shape() != (n, n) || b.shape() != (n, m) {
            return Err(SetError::Dimensions(format!(
                "model vertex is A {}x{}, B {}x{} for n = {n}, m = {m}",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols()
            )));
        }
        let fa = tight.a() * a;
        let fb = tight.a() * b;
        for i in 0..tight.n_rows() {
            let mut r = nalgebra::DVector::zeros(n + m);
            r.rows_mut(0, n).copy_from(&fa.row(i).transpose());
            r.rows_mut(n, m).copy_from(&fb.row(i).transpose());
            rows.push((r, tight.b()[i]));
        }
    }
    for (f, g) in x.rows() {
        let mut r = nalgebra::DVector::zeros(n + m);
        r.rows_mut(0, n).copy_from(&f);
        rows.push((r, g));
    }
    for (f, g) in u.rows() {
        let mut r = nalgebra::DVector::zeros(n + m);
        r.rows_mut(n, m).copy_from(&f);
        rows.push((r, g));
    }
    let mut a_xu = DMatrix::zeros(rows.len(), n + m);
    let mut b_xu = nalgebra::DVector::zeros(rows.len());
    for (i, (r, g)) in rows.iter().enumerate() {
        a_xu.set_row(i, &r.transpose());
        b_xu[i] = *g;
    }
    let xu = Polytope::try_new(a_xu, b_xu, tol)?;
    Ok(xu.project(&(0..n).collect::<Vec<_>>(), tol)?)
}

/// Procedure 2.3: `C_0 = target` (usually Ω_max), `C_{i+1}` the one-step controlled set
/// of `C_i` in X. Stops at `C_N`, or earlier when `C_{i+1} = C_i`; when N is reached
/// first, one more step tells whether `C_N` is already the maximal set.
pub fn controlled_invariant_set(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    target: &Polytope,
    horizon: usize,
    tol: &Tol,
) -> Result<ControlledSet, SetError> {
    controlled_invariant_set_observed(model, x, u, dist, target, horizon, tol, &mut Silent)
}

/// [`controlled_invariant_set`] reporting every step to `observer`.
#[allow(clippy::too_many_arguments)]
pub fn controlled_invariant_set_observed(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    target: &Polytope,
    horizon: usize,
    tol: &Tol,
    observer: &mut dyn Observer,
) -> Result<ControlledSet, SetError> {
    let mut current = target.minimal(tol)?;
    let mut rows_per_step = vec![current.n_rows()];
    for i in 0..=horizon {
        observer.iteration("C_N", i, current.n_rows());
        let next = one_step_controlled_set(model, x, u, dist, &current, tol)?;
        if next.is_empty(tol)? {
            return Err(SetError::Empty {
                what: format!("C_{}", i + 1),
                hint: "no admissible input keeps any state inside the target set; is the \
                       target set (Ω_max) robustly invariant and non-empty?"
                    .into(),
            });
        }
        if next.set_eq(&current, tol)? {
            return Ok(ControlledSet {
                set: current,
                horizon,
                converged_at: Some(i),
                rows_per_step,
            });
        }
        if i == horizon {
            break;
        }
        current = next;
        rows_per_step.push(current.n_rows());
    }
    Ok(ControlledSet {
        set: current,
        horizon,
        converged_at: None,
        rows_per_step,
    })
}
