//! Outer approximation of the minimal robustly positively invariant (mRPI) set of
//! `x+ = A_c(k) x + D w` (book ref. [105], Raković et al. 2005), extended to polytopic
//! `A_c(k)`: the set the closed loop converges to under persistent disturbances.
//!
//! `R_k = conv(⋃_j A_cj R_{k-1}) ⊕ D W` (R_0 = {0}) are outer approximations of the
//! k-step reachable sets. If every product M of k closed-loop vertices maps R_k into
//! `α R_k` with α < 1, then `Z = R_k / (1 - α)` contains every R_i (induction on
//! `R_{i+k} ⊆ R_k ⊕ conv ⋃_M M R_i`), hence the mRPI set, and is within the factor
//! `1/(1 - α)` of it. k grows until α is below [`MRPI_ALPHA`].
//!
//! The set is an optional figure (the law does not need it), so its hulls redo a failed
//! floating-point check in exact arithmetic only for small point sets: on many points
//! the exact computation could run without bound (rational sizes grow with every step);
//! a failure here becomes a note.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::SetError;
use crate::geometry::{convex_hull_with, Arith, GeometryError, Polytope};
use crate::model::{spectral_radius, PolytopicModel};
use crate::Tol;

/// Accuracy of the outer approximation: `Z` is at most `1/(1 - MRPI_ALPHA)` times the
/// mRPI set (about 1 %).
pub const MRPI_ALPHA: f64 = 0.01;

/// An outer approximation of the mRPI set.
#[derive(Clone, Debug, Serialize)]
pub struct MinimalRpi {
    /// The outer approximation `Z = R_k / (1 - α)`, minimal H-representation.
    pub set: Polytope,
    /// Steps k of the reachable-set recursion.
    pub steps: usize,
    /// The contraction factor α of k-step products on R_k; `set = R_k / (1 - α)`.
    pub alpha: f64,
}

/// Computes the outer approximation for `u = K x` on `model` (which must have a
/// disturbance), with at most `max_steps` reachable-set steps.
pub fn minimal_rpi_outer(
    model: &PolytopicModel,
    k: &DMatrix<f64>,
    max_steps: usize,
    tol: &Tol,
) -> Result<MinimalRpi, SetError> {
    let dist = model.disturbance().ok_or_else(|| SetError::BadInput {
        context: "the minimal RPI set".into(),
        detail: "the plant has no disturbance, so the set is the origin".into(),
    })?;
    let a_cl = model.closed_loop(k);
    let w_vertices: Vec<DVector<f64>> = dist.extreme_inputs(tol)?;
    // R_1 = D W as a point set; hull only once it is full-dimensional.
    let mut points: Vec<DVector<f64>> = w_vertices.clone();
    let mut alpha = f64::INFINITY;
    for k in 1..=max_steps {
        let hull = convex_hull_with(&points, tol, Arith::Bounded)?;
        let full =
            hull.is_full_dimensional(tol)? && hull.b().iter().all(|&b| b > tol.feasibility());
        // α is tested at k = 1, 2, 4, 8, …: the product images cost k hulls each, so
        // testing every k would make the whole computation quadratic in k.
        if full && k.is_power_of_two() {
            let reach = hull.vertices_with(tol, Arith::Bounded)?;
            // conv ⋃_M M R_k over products of k vertices, pruned to its vertices after
            // every factor.
            let mut image = reach.clone();
            for _ in 0..k {
                let mapped: Vec<DVector<f64>> = image
                    .iter()
                    .flat_map(|v| a_cl.iter().map(move |a| a * v))
                    .collect();
                image = prune(&mapped, tol)?;
            }
            alpha = image.iter().map(|v| gauge(&hull, v)).fold(0.0, f64::max);
            if alpha <= MRPI_ALPHA {
                let set = hull.scale(1.0 / (1.0 - alpha))?.minimal(tol)?;
                return Ok(MinimalRpi {
                    set,
                    steps: k,
                    alpha,
                });
            }
            points = reach;
        } else if full {
            points = hull.vertices_with(tol, Arith::Bounded)?;
        }
        let next: Vec<DVector<f64>> = points
            .iter()
            .flat_map(|v| a_cl.iter().map(move |a| a * v))
            .flat_map(|v| w_vertices.iter().map(move |w| &v + w))
            .collect();
        points = prune(&next, tol)?;
    }
    Err(SetError::NoConvergence {
        what: "the minimal RPI outer approximation".into(),
        iterations: max_steps,
        change: alpha,
        hint: slow_contraction_hint(&a_cl),
    })
}

/// Why the recursion did not converge, in words that fit the plant: an unstable
/// closed-loop vertex is named; otherwise the loop is stable but too slow.
fn slow_contraction_hint(a_cl: &[DMatrix<f64>]) -> String {
    let radii: Vec<f64> = a_cl.iter().map(spectral_radius).collect();
    match radii.iter().position(|r| r.is_nan() || *r >= 1.0) {
        Some(j) => format!(
            "A + BK of model vertex {} has spectral radius {:.4} >= 1: the closed loop is not stable there, so no bounded set is invariant under it",
            j + 1,
            radii[j]
        ),
        None => format!(
            "A + BK is stable at every model vertex (largest spectral radius {:.4}), but the polytopic loop contracts too slowly for the reachable-set recursion (or D W is not full-dimensional in the reachable subspace); the figure is optional and the law does not use it",
            radii.iter().copied().fold(0.0, f64::max)
        ),
    }
}

/// Most points the recursion carries: when pruning fails, the points are kept
/// unpruned (still correct), and this bounds the work that can cost.
const MRPI_MAX_POINTS: usize = 50_000;

/// The points of `points` that can be vertices of their hull: the hull's vertices, or
/// all of them when they are not yet full-dimensional (pruning would need the affine
/// hull) or when the floating-point hull fails its checks.
///
/// The points are kept rather than pruned in exact arithmetic: every later use (the
/// next hull, the gauges) is as correct on a superset of the vertices, while exact
/// hulls of these points (images of R_k under long products of a fast closed loop:
/// clustered, nearly coplanar, with rationals of hundreds of digits) took minutes for
/// the 3-state Example 6.2. The hull is taken of the points divided by their largest
/// coordinate, since the checks' tolerances are absolute and the images shrink.
fn prune(points: &[DVector<f64>], tol: &Tol) -> Result<Vec<DVector<f64>>, SetError> {
    let scale = points.iter().map(|p| p.amax()).fold(0.0, f64::max);
    if scale == 0.0 {
        return Ok(points.iter().take(1).cloned().collect());
    }
    let scaled: Vec<DVector<f64>> = points.iter().map(|p| p / scale).collect();
    let pruned = match convex_hull_with(&scaled, tol, Arith::FloatOnly) {
        Ok(h) if h.is_full_dimensional(tol)? => match h.vertices_with(tol, Arith::FloatOnly) {
            Ok(v) => v.into_iter().map(|v| v * scale).collect(),
            Err(GeometryError::Enumeration(_)) => points.to_vec(),
            Err(e) => return Err(e.into()),
        },
        Ok(_) | Err(GeometryError::Enumeration(_)) => points.to_vec(),
        Err(e) => return Err(e.into()),
    };
    if pruned.len() > MRPI_MAX_POINTS {
        return Err(SetError::BadInput {
            context: "the minimal RPI outer approximation".into(),
            detail: format!(
                "the reachable-set recursion carries {} points (more than {MRPI_MAX_POINTS}) whose hull cannot be pruned in floating point",
                pruned.len()
            ),
        });
    }
    Ok(pruned)
}

/// Minkowski gauge `min {t >= 0 : v ∈ t P}` of a polytope with the origin inside.
fn gauge(p: &Polytope, v: &DVector<f64>) -> f64 {
    (0..p.n_rows())
        .map(|i| p.a().row(i).transpose().dot(v) / p.b()[i])
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    /// The hint of a non-converging recursion asks about stability only when a closed-loop
    /// vertex is unstable, and names it.
    #[test]
    fn the_hint_says_whether_the_loop_is_stable() {
        let stable = dmatrix![0.99, 0.0; 0.0, 0.5];
        let unstable = dmatrix![1.01, 0.0; 0.0, 0.5];
        let h = slow_contraction_hint(std::slice::from_ref(&stable));
        assert!(h.contains("stable at every model vertex"), "{h}");
        let h = slow_contraction_hint(&[stable, unstable]);
        assert!(
            h.contains("model vertex 2") && h.contains("not stable"),
            "{h}"
        );
    }
}
