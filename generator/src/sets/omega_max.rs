//! Maximal robustly positively invariant set Ω_max for `x+ = A_c(k) x + D w`
//! (Procedures 2.1/2.2, pre-image set (2.34)).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::{SetError, SetOptions};
use crate::geometry::Polytope;
use crate::model::{spectral_radius, ConstrainedSystem, PolytopicModel};
use crate::Tol;

/// An invariant set and the number of pre-image steps that produced it.
#[derive(Clone, Debug, Serialize)]
pub struct InvariantSet {
    /// The set, minimal H-representation (Ω_max, Ω_s or Ω_s^H).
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
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    if k.nrows() != sys.nu() || k.ncols() != sys.nx() {
        return Err(SetError::Dimensions(format!(
            "the gain is {}x{} but the plant has {} inputs and {} states",
            k.nrows(),
            k.ncols(),
            sys.nu(),
            sys.nx()
        )));
    }
    let ku = sys.u().preimage(k, &DVector::zeros(sys.nu()), tol)?;
    Ok(sys.x().intersect(&ku)?.minimal(tol)?)
}

/// Ω_max of `u = K x` (Procedure 2.2): the maximal robustly positively invariant set of
/// `x+ = (A_j + B_j K) x + D w` inside `X_c` ([`admissible_set`]).
pub fn omega_max(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    opts: &SetOptions,
    tol: &Tol,
) -> Result<InvariantSet, SetError> {
    let x_c = admissible_set(sys, k, tol)?;
    maximal_invariant_set(
        "Ω_max",
        &sys.model().closed_loop(k),
        &x_c,
        sys.model(),
        opts,
        tol,
    )
}

/// Procedure 2.2 for the autonomous system with vertices `a_cl` inside `constraint`
/// (`name` names the set in errors and progress):
/// repeatedly intersect with the pre-image `{x : F (A_ci x) <= g - max_w F D w}` of the
/// current set until every new row is redundant. The disturbance is `model`'s.
///
/// Each vertex's spectral radius is checked first (a necessary condition for
/// stability of the polytopic system); the iteration cap catches the rest.
pub fn maximal_invariant_set(
    name: &str,
    a_cl: &[DMatrix<f64>],
    constraint: &Polytope,
    model: &PolytopicModel,
    opts: &SetOptions,
    tol: &Tol,
) -> Result<InvariantSet, SetError> {
    let n = constraint.dim();
    for (j, a) in a_cl.iter().enumerate() {
        if a.shape() != (n, n) {
            return Err(SetError::Dimensions(format!(
                "closed-loop matrix {j} is {}x{} for a set in R^{n}",
                a.nrows(),
                a.ncols()
            )));
        }
        let radius = spectral_radius(a);
        // NaN (an overflowing gain) fails too.
        if radius.is_nan() || radius >= 1.0 {
            return Err(SetError::NotStabilising {
                gain: "the gain".into(),
                vertex: j,
                radius,
            });
        }
    }
    let empty_hint = || SetError::Empty {
        what: name.into(),
        hint: if model.disturbance().is_some() {
            "the disturbance is too large for the constraints: the minimal robustly \
             invariant set is not inside the admissible set; reduce W or relax X and U"
                .into()
        } else {
            // Without a disturbance the origin is in every step's set: an empty result
            // is a numerical failure, not a property of the plant.
            "without a disturbance the origin belongs to it, so this is a numerical \
             failure (badly scaled data?): rescale the states or loosen [tolerances]"
                .into()
        },
    };
    let mut current = constraint.minimal(tol)?;
    if current.is_empty(tol)? {
        return Err(empty_hint());
    }
    let zero = DVector::zeros(n);
    let mut change = f64::INFINITY;
    for iteration in 0..=opts.max_iterations {
        opts.observer.iteration(name, iteration, current.n_rows());
        let target = model.tighten(&current, tol)?;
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
        what: name.into(),
        iterations: opts.max_iterations,
        change,
        hint: "is A+BK stable for every model vertex (the joint spectral radius must be \
               below 1, which the vertex spectral radii do not guarantee)? is the minimal \
               RPI set inside X_c?"
            .into(),
    })
}
