//! Polyhedral invariant sets for the saturated controller `u = sat(K x)`:
//! Ω_s (Procedure 2.4, with the auxiliary input v ∈ U) and Ω_s^H (Procedure 2.5, with a
//! given auxiliary gain H). Both rest on Lemma 2.1: `sat(Kx)` is a convex combination of
//! `E_j K x + E_j^- v` over the 2^m diagonal 0/1 matrices `E_j`.

use nalgebra::{DMatrix, DVector};

use super::controlled::{one_step_into, Target};
use super::omega_max::{admissible_set, maximal_invariant_set};
use super::{AtCap, InvariantSet, SetError, SetOptions};
use crate::geometry::Polytope;
use crate::model::{ConstrainedSystem, ModelVertex, PolytopicModel};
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
    model: Vec<ModelVertex>,
    /// The inputs taken by v under `E_j` (the ones on the diagonal of `E_j^-`).
    free_inputs: Vec<usize>,
    /// The range of those inputs: U projected onto them (U itself when all are free).
    v_range: Option<Polytope>,
}

impl VertexSystem {
    fn build(
        model: &PolytopicModel,
        k: &DMatrix<f64>,
        e: &DMatrix<f64>,
        u: &Polytope,
        tol: &Tol,
    ) -> Result<Self, SetError> {
        let m = u.dim();
        let free_inputs: Vec<usize> = (0..m).filter(|&i| e[(i, i)] == 0.0).collect();
        let model = model
            .vertices()
            .iter()
            .map(|v| ModelVertex {
                a: &v.a + &v.b * e * k,
                b: v.b.select_columns(free_inputs.iter()),
            })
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
                for v in &self.model {
                    next = next.intersect(&target.tightened().preimage(&v.a, &zero, tol)?)?;
                }
                Ok(next.minimal(tol)?)
            }
        }
    }
}

/// Ω_s by Procedure 2.4: starting from `start` (Ω_max of `u = Kx`), `C_{i+1}` is X
/// intersected, over every `E_j`, with the states from which some `v ∈ U` steers the
/// system `(A_l + B_l E_j K) x + B_l E_j^- v` into `C_i` for every model vertex l.
/// The sequence grows towards Ω_s; every `C_i` is itself invariant (Remark 2.4). After
/// `opts.max_iterations` steps without becoming stationary it fails or returns the last
/// `C_i`, as `opts.at_cap` says.
pub fn omega_s(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    start: &Polytope,
    opts: &SetOptions,
    tol: &Tol,
) -> Result<InvariantSet, SetError> {
    let systems = vertex_systems(sys.model(), k, sys.u(), tol)?;
    let mut current = start.minimal(tol)?;
    let mut change = f64::INFINITY;
    let max_iter = opts.max_iterations;
    let mut work = super::options::Work::default();
    for iteration in 0..max_iter {
        opts.observer.iteration("Ω_s", iteration, current.n_rows());
        work.charge(
            "Ω_s (Procedure 2.4)",
            iteration,
            (
                current.n_rows(),
                current.dim(),
                systems.len() * sys.model().vertices().len(),
            ),
            "every C_i is invariant, so outer.max_iterations below this iteration gives an \
             inner approximation of Ω_s within the budget",
        )?;
        let next = next_set(&systems, sys, &current, tol)?;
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
    if opts.at_cap == AtCap::InnerApproximation {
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
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    current: &Polytope,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    let systems = vertex_systems(sys.model(), k, sys.u(), tol)?;
    next_set(&systems, sys, current, tol)
}

/// The 2^m saturation vertex systems, in the order their one-step sets are intersected:
/// the intersection over j does not depend on it, and systems with fewer free inputs
/// are cheap (no or short eliminations) and cut X down first, so the expensive
/// eliminations of the systems with many free inputs start from a tight bound.
fn vertex_systems(
    model: &PolytopicModel,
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
    sys: &ConstrainedSystem,
    current: &Polytope,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    let target = Target::new(current, sys.model(), tol)?;
    let mut next = sys.x().minimal(tol)?;
    for sys in systems {
        next = sys.controlled_within(&next, &target, tol)?;
    }
    Ok(next)
}

/// Ω_s^H by Procedure 2.5: the maximal invariant set inside `X_H = X ∩ {H x ∈ U}` of the
/// polytopic system with vertices `A_l + B_l (E_j K + E_j^- H)`.
pub fn omega_s_h(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    h: &DMatrix<f64>,
    opts: &SetOptions,
    tol: &Tol,
) -> Result<InvariantSet, SetError> {
    let m = sys.nu();
    let eye = DMatrix::<f64>::identity(m, m);
    let mut vertices = Vec::new();
    for e in saturation_vertices(m) {
        let gain = &e * k + (&eye - &e) * h;
        vertices.extend(sys.model().closed_loop(&gain));
    }
    let x_h = admissible_set(sys, h, tol)?;
    maximal_invariant_set("Ω_s^H", &vertices, &x_h, sys.model(), opts, tol)
}
