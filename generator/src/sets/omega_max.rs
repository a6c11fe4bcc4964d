//! Maximal robustly positively invariant set Ω_max for `x+ = A_c(k) x + D w`
//! (Procedures 2.1/2.2, pre-image set (2.34)).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::disturbance::tighten;
use super::{Disturbance, SetError};
use crate::geometry::Polytope;
use crate::model::spectral_radius;
use crate::Tol;

/// An invariant set and the number of pre-image steps that produced it.
#[derive(Clone, Debug, Serialize)]
pub struct InvariantSet {
    pub set: Polytope,
    /// Number of pre-image intersections performed before the set stopped changing (or,
    /// when `converged` is false, before the iteration cap stopped them).
    pub iterations: usize,
    /// False when a growing recursion (Procedure 2.4) was stopped at its cap: the set is
    /// still invariant, but only an inner approximation of the limit.
    pub converged: bool,
}

/// `X_c = X ∩ {x : K x ∈ U}` (2.33): the states where `u = Kx` is admissible.
pub fn admissible_set(
    x: &Polytope,
    u: &Polytope,
    k: &DMatrix<f64>,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    if k.nrows() != u.dim() || k.ncols() != x.dim() {
        return Err(SetError::Dimensions(format!(
            "the gain is {}x{} but the plant has {} inputs and {} states",
            k.nrows(),
            k.ncols(),
            u.dim(),
            x.dim()
        )));
    }
    let ku = u.preimage(k, &DVector::zeros(u.dim()), tol)?;
    Ok(x.intersect(&ku)?.minimal(tol)?)
}

/// Ω_max for the closed-loop vertices `a_cl` inside `x_c` (Procedure 2.2): repeatedly
/// intersect with the pre-image `{x : F (A_ci x) <= g - max_w F D w}` of the current set
/// until every new row is redundant.
///
/// Each vertex's spectral radius is checked first (a necessary condition for
/// stability of the polytopic system); the iteration cap catches the rest.
pub fn omega_max(
    a_cl: &[DMatrix<f64>],
    x_c: &Polytope,
    dist: Option<&Disturbance>,
    max_iter: usize,
    tol: &Tol,
) -> Result<InvariantSet, SetError> {
    let n = x_c.dim();
    for (j, a) in a_cl.iter().enumerate() {
        if a.shape() != (n, n) {
            return Err(SetError::Dimensions(format!(
                "closed-loop matrix {j} is {}x{} for a set in R^{n}",
                a.nrows(),
                a.ncols()
            )));
        }
        let radius = spectral_radius(a);
        if radius >= 1.0 {
            return Err(SetError::NotStabilising { vertex: j, radius });
        }
    }
    let empty_hint = || SetError::Empty {
        what: "Ω_max".into(),
        hint: "the disturbance is too large for the constraints: the minimal robustly \
               invariant set is not inside X_c; reduce W or relax X and U"
            .into(),
    };
    let mut current = x_c.minimal(tol)?;
    if current.is_empty(tol)? {
        return Err(empty_hint());
    }
    let zero = DVector::zeros(n);
    let mut change = f64::INFINITY;
    for iteration in 0..=max_iter {
        let target = tighten(&current, dist, tol)?;
        let mut pre = Polytope::universe(n);
        for a in a_cl {
            pre = pre.intersect(&target.preimage(a, &zero, tol)?)?;
        }
        if target.is_empty(tol)? {
            return Err(empty_hint());
        }
        change = current.excess_over(&pre, tol)?;
        if change <= tol.redundancy() {
            return Ok(InvariantSet {
                set: current,
                iterations: iteration,
                converged: true,
            });
        }
        current = current.intersect(&pre)?.minimal(tol)?;
        if current.is_empty(tol)? {
            return Err(empty_hint());
        }
    }
    Err(SetError::NoConvergence {
        what: "Ω_max".into(),
        iterations: max_iter,
        change,
        hint: "is A+BK stable for every model vertex (the joint spectral radius must be \
               below 1, which the vertex spectral radii do not guarantee)? is the minimal \
               RPI set inside X_c?"
            .into(),
    })
}
