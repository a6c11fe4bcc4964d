//! Polyhedral invariant sets for the saturated controller `u = sat(K x)`:
//! Ω_s (Procedure 2.4, with the auxiliary input v ∈ U) and Ω_s^H (Procedure 2.5, with a
//! given auxiliary gain H). Both rest on Lemma 2.1: `sat(Kx)` is a convex combination of
//! `E_j K x + E_j^- v` over the 2^m diagonal 0/1 matrices `E_j`.

use nalgebra::{DMatrix, DVector};

use super::controlled::{one_step_into, Target};
use super::omega_max::{admissible_set, omega_max};
use super::progress::{Observer, Silent};
use super::{Disturbance, InvariantSet, SetError};
use crate::geometry::Polytope;
use crate::Tol;

/// The 2^m diagonal matrices with 0/1 diagonal (the set D_m of Lemma 2.1), in binary
/// order of their diagonals.
pub fn saturation_vertices(m: usize) -> Vec<DMatrix<f64>> {
    (0..1usize << m)
        .map(|mask| {
            DMatrix::from_fn(m, m, |i, j| {
                if i == j && mask >> i & 1 == 1 {
                    1.0
                } else {
                    0.0
                }
            })
        })
        .collect()
}

/// One saturation vertex system of (2.60) for a fixed `E_j`: the model vertices
/// `(A_l + B_l E_j K, B_l E_j^-)` with `B_l E_j^-` cut down to the columns of the inputs
/// that `E_j` leaves to the auxiliary input v (the other columns are zero).
struct VertexSystem {
    /// `(A_l + B_l E_j K, B_l restricted to free_inputs)` for every model vertex l.
    model: Vec<(DMatrix<f64>, DMatrix<f64>)>,
    /// The inputs taken by v under `E_j` (the ones on the diagonal of `E_j^-`).
    free_inputs: Vec<usize>,
    /// The range of those inputs: U projected onto them (U itself when all are free).
    v_range: Option<Polytope>,
}

impl VertexSystem {
    fn build(
        model: &[(DMatrix<f64>, DMatrix<f64>)],
        k: &DMatrix<f64>,
        e: &DMatrix<f64>,
        u: &Polytope,
        tol: &Tol,
    ) -> Result<Self, SetError> {
        let m = u.dim();
        let free_inputs: Vec<usize> = (0..m).filter(|&i| e[(i, i)] == 0.0).collect();
        let model = model
            .iter()
            .map(|(a, b)| (a + b * e * k, b.select_columns(free_inputs.iter())))
            .collect();
        let v_range = match free_inputs.len() {
            0 => None,
            f if f == m => Some(u.clone()),
            _ => Some(u.project(&free_inputs, tol)?),
        };
        Ok(VertexSystem {
            model,
            free_inputs,
            v_range,
        })
    }

    /// `bound ∩ P_j^{(n)}`: the states of `bound` from which some v steers every model
    /// vertex of this system into `target` (for every disturbance).
    ///
    /// The rows of `bound` go into the lifted (x, v) polytope before v is eliminated: the
    /// result is the same set as projecting first and intersecting after, but every row
    /// of the lifted polytope that `bound` already implies is removed before
    /// Fourier–Motzkin pairs it with others, which is what keeps the projection small.
    fn controlled_within(
        &self,
        bound: &Polytope,
        target: &Target,
        tol: &Tol,
    ) -> Result<Polytope, SetError> {
        match &self.v_range {
            Some(v_range) => one_step_into(&self.model, bound, v_range, target, tol),
            None => {
                // E_j = I: every input follows Kx, no auxiliary input, so P_j^{(n)} is a
                // plain pre-image.
                let zero = DVector::zeros(bound.dim());
                let mut next = bound.clone();
                for (a_cl, _) in &self.model {
                    next = next.intersect(&target.tightened().preimage(a_cl, &zero, tol)?)?;
                }
                Ok(next.minimal(tol)?)
            }
        }
    }
}

/// What Procedure 2.4 does when its iteration cap is reached before the sequence C_i
/// becomes stationary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtCap {
    /// Fail with [`SetError::NoConvergence`]: the caller asked for Ω_s itself.
    Fail,
    /// Return the last C_i with `converged = false`: it is invariant (Remark 2.4), an inner
    /// approximation of Ω_s (`outer.max_iterations` in law.toml).
    InnerApproximation,
}

/// Ω_s by Procedure 2.4: starting from `start` (Ω_max of `u = Kx`), `C_{i+1}` is X
/// intersected, over every `E_j`, with the states from which some `v ∈ U` steers the
/// system `(A_l + B_l E_j K) x + B_l E_j^- v` into `C_i` for every model vertex l.
/// The sequence grows towards Ω_s; every `C_i` is itself invariant (Remark 2.4).
/// Fails when the sequence has not become stationary after `max_iter` steps.
#[allow(clippy::too_many_arguments)]
pub fn omega_s(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    k: &DMatrix<f64>,
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    start: &Polytope,
    max_iter: usize,
    tol: &Tol,
) -> Result<InvariantSet, SetError> {
    omega_s_observed(
        model,
        k,
        x,
        u,
        dist,
        start,
        max_iter,
        AtCap::Fail,
        tol,
        &mut Silent,
    )
}

/// [`omega_s`] with a choice of what the cap means, reporting every iteration to
/// `observer`.
#[allow(clippy::too_many_arguments)]
pub fn omega_s_observed(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    k: &DMatrix<f64>,
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    start: &Polytope,
    max_iter: usize,
    at_cap: AtCap,
    tol: &Tol,
    observer: &mut dyn Observer,
) -> Result<InvariantSet, SetError> {
    let systems = vertex_systems(model, k, u, tol)?;
    let mut current = start.minimal(tol)?;
    let mut change = f64::INFINITY;
    for iteration in 0..max_iter {
        observer.iteration("Ω_s", iteration, current.n_rows());
        let next = next_set(&systems, x, dist, &current, tol)?;
        change = next.excess_over(&current, tol)?;
        if change <= tol.redundancy() {
            return Ok(InvariantSet {
                set: current,
                iterations: iteration,
                converged: true,
            });
        }
        current = next;
    }
    if at_cap == AtCap::InnerApproximation {
        return Ok(InvariantSet {
            set: current,
            iterations: max_iter,
            converged: false,
        });
    }
    Err(SetError::NoConvergence {
        what: "Ω_s (Procedure 2.4)".into(),
        iterations: max_iter,
        change,
        hint: "the growing sequence C_i approaches Ω_s only asymptotically for some plants; \
               each C_i is already invariant, so raise the cap or accept an inner \
               approximation (outer.max_iterations in law.toml)"
            .into(),
    })
}

/// One step of Procedure 2.4: `C_{i+1}` from `C_i = current`. Every `C_i` is invariant
/// (Remark 2.4), so when the sequence approaches Ω_s only slowly, a few steps from Ω_max
/// already give an invariant inner approximation of it.
pub fn omega_s_step(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    k: &DMatrix<f64>,
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    current: &Polytope,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    next_set(&vertex_systems(model, k, u, tol)?, x, dist, current, tol)
}

/// The 2^m saturation vertex systems, in the order their one-step sets are intersected:
/// the intersection over j does not depend on it, and systems with fewer free inputs
/// are cheap (no or short eliminations) and cut X down first, so the expensive
/// eliminations of the systems with many free inputs start from a tight bound.
fn vertex_systems(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    k: &DMatrix<f64>,
    u: &Polytope,
    tol: &Tol,
) -> Result<Vec<VertexSystem>, SetError> {
    let mut systems = saturation_vertices(u.dim())
        .iter()
        .map(|e| VertexSystem::build(model, k, e, u, tol))
        .collect::<Result<Vec<_>, _>>()?;
    systems.sort_by_key(|s| s.free_inputs.len());
    Ok(systems)
}

/// `C_{i+1} = X ∩ ⋂_j P_j^{(n)}(C_i)` (minimal).
fn next_set(
    systems: &[VertexSystem],
    x: &Polytope,
    dist: Option<&Disturbance>,
    current: &Polytope,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    let target = Target::new(current, dist, tol)?;
    let mut next = x.minimal(tol)?;
    for sys in systems {
        next = sys.controlled_within(&next, &target, tol)?;
    }
    Ok(next)
}

/// Ω_s^H by Procedure 2.5: the maximal invariant set inside `X_H = X ∩ {H x ∈ U}` of the
/// polytopic system with vertices `A_l + B_l (E_j K + E_j^- H)`.
#[allow(clippy::too_many_arguments)]
pub fn omega_s_h(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    k: &DMatrix<f64>,
    h: &DMatrix<f64>,
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    max_iter: usize,
    tol: &Tol,
) -> Result<InvariantSet, SetError> {
    let m = u.dim();
    let eye = DMatrix::<f64>::identity(m, m);
    let mut vertices = Vec::new();
    for e in saturation_vertices(m) {
        let gain = &e * k + (&eye - &e) * h;
        for (a, b) in model {
            vertices.push(a + b * &gain);
        }
    }
    let x_h = admissible_set(x, u, h, tol)?;
    omega_max(&vertices, &x_h, dist, max_iter, tol)
}
