//! Polyhedral invariant sets for the saturated controller `u = sat(K x)`:
//! Ω_s (Procedure 2.4, with the auxiliary input v ∈ U) and Ω_s^H (Procedure 2.5, with a
//! given auxiliary gain H). Both rest on Lemma 2.1: `sat(Kx)` is a convex combination of
//! `E_j K x + E_j^- v` over the 2^m diagonal 0/1 matrices `E_j`.

use nalgebra::DMatrix;

use super::controlled::one_step_controlled_set;
use super::omega_max::{admissible_set, omega_max};
use super::progress::{Observer, Silent};
use super::{Disturbance, InvariantSet, SetError};
use crate::geometry::{Polytope, Tol};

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

/// Ω_s by Procedure 2.4: starting from `start` (Ω_max of `u = Kx`), `C_{i+1}` is X
/// intersected, over every `E_j`, with the states from which some `v ∈ U` steers the
/// system `(A_l + B_l E_j K) x + B_l E_j^- v` into `C_i` for every model vertex l.
/// The sequence grows towards Ω_s; every `C_i` is itself invariant (Remark 2.4).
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
    omega_s_observed(model, k, x, u, dist, start, max_iter, tol, &mut Silent)
}

/// [`omega_s`] reporting every iteration to `observer`.
#[allow(clippy::too_many_arguments)]
pub fn omega_s_observed(
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    k: &DMatrix<f64>,
    x: &Polytope,
    u: &Polytope,
    dist: Option<&Disturbance>,
    start: &Polytope,
    max_iter: usize,
    tol: &Tol,
    observer: &mut dyn Observer,
) -> Result<InvariantSet, SetError> {
    let m = u.dim();
    let es = saturation_vertices(m);
    let eye = DMatrix::<f64>::identity(m, m);
    let systems: Vec<Vec<(DMatrix<f64>, DMatrix<f64>)>> = es
        .iter()
        .map(|e| {
            let e_minus = &eye - e;
            model
                .iter()
                .map(|(a, b)| (a + b * e * k, b * &e_minus))
                .collect()
        })
        .collect();
    let mut current = start.minimal(tol)?;
    let mut change = f64::INFINITY;
    for iteration in 0..max_iter {
        observer.iteration("Ω_s", iteration, current.n_rows());
        let mut next = x.clone();
        for sys in &systems {
            next = next.intersect(&one_step_controlled_set(sys, x, u, dist, &current, tol)?)?;
        }
        let next = next.minimal(tol)?;
        change = next.excess_over(&current, tol)?;
        if change <= tol.redundancy {
            return Ok(InvariantSet {
                set: current,
                iterations: iteration,
            });
        }
        current = next;
    }
    Err(SetError::NoConvergence {
        what: "Ω_s (Procedure 2.4)".into(),
        iterations: max_iter,
        change,
        hint: "the growing sequence C_i approaches Ω_s only asymptotically for some plants; \
               each C_i is already invariant, so raise the cap or accept an inner \
               approximation"
            .into(),
    })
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
