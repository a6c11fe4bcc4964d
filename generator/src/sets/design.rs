//! From a validated [`Problem`] to every set its law needs: the inner gain (given or
//! LQR), X_c, Ω_max, and C_N or Ω_s for the outer controller.

use nalgebra::DMatrix;
use serde::Serialize;

use super::ellipsoid::{saturated_ellipsoid, SaturatedEllipsoid};
use super::{
    admissible_set, minimal_rpi_outer, omega_max, omega_s_h, ControlledSet, Disturbance,
    InvariantSet, MinimalRpi, SetError,
};
use crate::geometry::Polytope;
use crate::model::{lqr, LqrSolution};
use crate::spec::{InnerController, OuterController, Problem};
use crate::Error;

pub use crate::spec::MAX_SET_ITERATIONS;

/// The sets of one problem, plain data (serialisable, comparable, cacheable).
#[derive(Clone, Debug, Serialize)]
pub struct ProblemSets {
    pub state_dim: usize,
    /// The inner (performance) gain `u = K x`.
    pub inner_gain: DMatrix<f64>,
    /// The Riccati solution when the inner gain is an LQR.
    pub lqr: Option<LqrSolution>,
    /// `X_c = X ∩ {K x ∈ U}`.
    pub x_c: Polytope,
    pub omega_max: InvariantSet,
    /// C_N for vertex control.
    pub c_n: Option<ControlledSet>,
    /// Ω_s for a saturated outer controller.
    pub omega_s: Option<InvariantSet>,
    /// The saturated-controller ellipsoid (2.55) of a saturated outer gain (box U), whose
    /// auxiliary gain H defines Ω_s^H.
    pub ellipsoid: Option<SaturatedEllipsoid>,
    /// Ω_s^H (Procedure 2.5) with the H of (2.55).
    pub omega_s_h: Option<InvariantSet>,
    /// Outer approximation of the minimal RPI set of `u = Kx` (with disturbances): where
    /// the closed loop converges to.
    pub mrpi: Option<MinimalRpi>,
    /// Optional figures that could not be computed, and why (the sets above are valid).
    pub notes: Vec<String>,
}

/// Steps allowed to the mRPI recursion.
const MRPI_MAX_STEPS: usize = 60;

impl ProblemSets {
    /// Model vertices as `(A_j, B_j)` pairs.
    pub fn model_pairs(p: &Problem) -> Vec<(DMatrix<f64>, DMatrix<f64>)> {
        p.model.iter().map(|v| (v.a.clone(), v.b.clone())).collect()
    }

    /// The disturbance of a problem, if any.
    pub fn disturbance(p: &Problem) -> Result<Option<Disturbance>, SetError> {
        match (&p.d, &p.w) {
            (Some(d), Some(w)) => Ok(Some(Disturbance::try_new(d.clone(), w.clone())?)),
            _ => Ok(None),
        }
    }

    /// Computes the inner gain and the sets the problem's controllers need.
    pub fn compute(p: &Problem) -> Result<Self, Error> {
        Self::compute_observed(p, &mut super::Silent)
    }

    /// [`ProblemSets::compute`] reporting the iterations of C_N and Ω_s to `observer`.
    pub fn compute_observed(
        p: &Problem,
        observer: &mut dyn super::Observer,
    ) -> Result<Self, Error> {
        let tol = &p.tol;
        let (inner_gain, lqr_solution) = match &p.inner {
            InnerController::Gain(k) => (k.clone(), None),
            // The LQR is designed for the first model vertex (the nominal model); the
            // sets below are robust over all vertices regardless.
            InnerController::Lqr { q, r } => {
                let s = lqr(&p.model[0].a, &p.model[0].b, q, r, tol)?;
                (s.k.clone(), Some(s))
            }
        };
        let model = Self::model_pairs(p);
        let dist = Self::disturbance(p)?;
        let x_c = admissible_set(&p.x, &p.u, &inner_gain, tol)?;
        let closed: Vec<DMatrix<f64>> = model.iter().map(|(a, b)| a + b * &inner_gain).collect();
        let omega = omega_max(&closed, &x_c, dist.as_ref(), MAX_SET_ITERATIONS, tol)?;
        let mut c_n = None;
        let mut omega_s_set = None;
        let mut ellipsoid = None;
        let mut omega_s_h_set = None;
        let mut notes = Vec::new();
        let mut mrpi = None;
        if let Some(d) = &dist {
            match minimal_rpi_outer(&closed, d, MRPI_MAX_STEPS, tol) {
                Ok(z) => mrpi = Some(z),
                Err(e) => notes.push(format!("minimal RPI outer approximation: {e}")),
            }
        }
        match &p.outer {
            Some(OuterController::Vertex { horizon }) => {
                c_n = Some(super::controlled_invariant_set_observed(
                    &model,
                    &p.x,
                    &p.u,
                    dist.as_ref(),
                    &omega.set,
                    *horizon,
                    tol,
                    observer,
                )?);
            }
            Some(OuterController::Saturated {
                gain,
                max_iterations,
            }) => {
                // Ω_s starts from Ω_max of the saturated gain itself (Procedure 2.4).
                let xs = admissible_set(&p.x, &p.u, gain, tol)?;
                let closed_s: Vec<DMatrix<f64>> = model.iter().map(|(a, b)| a + b * gain).collect();
                let start = omega_max(&closed_s, &xs, dist.as_ref(), MAX_SET_ITERATIONS, tol)?;
                omega_s_set = Some(super::omega_s_observed(
                    &model,
                    gain,
                    &p.x,
                    &p.u,
                    dist.as_ref(),
                    &start.set,
                    max_iterations.unwrap_or(MAX_SET_ITERATIONS),
                    match max_iterations {
                        Some(_) => super::AtCap::InnerApproximation,
                        None => super::AtCap::Fail,
                    },
                    tol,
                    observer,
                )?);
                match &p.u_box {
                    Some(ub) => match saturated_ellipsoid(&p.model, &p.x, ub, gain, tol) {
                        Ok(e) => {
                            omega_s_h_set = Some(omega_s_h(
                                &model,
                                gain,
                                &e.h,
                                &p.x,
                                &p.u,
                                dist.as_ref(),
                                MAX_SET_ITERATIONS,
                                tol,
                            )?);
                            ellipsoid = Some(e);
                        }
                        Err(e) => notes.push(format!("saturated ellipsoid (2.55), so no Ω_s^H: {e}")),
                    },
                    None => notes.push(
                        "U is not a box, so the saturated ellipsoid (2.55) and Ω_s^H are not computed"
                            .into(),
                    ),
                }
            }
            None => {}
        }
        Ok(ProblemSets {
            state_dim: p.nx,
            inner_gain,
            lqr: lqr_solution,
            x_c,
            omega_max: omega,
            c_n,
            omega_s: omega_s_set,
            ellipsoid,
            omega_s_h: omega_s_h_set,
            mrpi,
            notes,
        })
    }

    /// The JSON document of `icgen sets --json`: each set with its minimal normalised
    /// H-representation, its vertices when `list_vertices`, and iteration figures. Keys
    /// are sorted.
    pub fn to_json(&self, p: &Problem, list_vertices: bool) -> Result<serde_json::Value, Error> {
        use serde_json::{json, Map, Value};
        let tol = &p.tol;
        let h_rep = |s: &Polytope| -> Result<Map<String, Value>, Error> {
            let mut m = Map::new();
            m.insert("A".into(), json!(rows_of(s.a())));
            m.insert("b".into(), json!(s.b().as_slice()));
            if list_vertices {
                let v: Vec<Vec<f64>> = s
                    .vertices(tol)?
                    .iter()
                    .map(|v| v.as_slice().to_vec())
                    .collect();
                m.insert("vertices".into(), json!(v));
            }
            Ok(m)
        };
        let mut sets = Map::new();
        let mut om = h_rep(&self.omega_max.set)?;
        om.insert("iterations".into(), json!(self.omega_max.iterations));
        om.insert("gain".into(), json!(rows_of(&self.inner_gain)));
        sets.insert("omega_max".into(), Value::Object(om));
        if let Some(c) = &self.c_n {
            let mut m = h_rep(&c.set)?;
            m.insert("horizon".into(), json!(c.horizon));
            m.insert("converged_at".into(), json!(c.converged_at));
            sets.insert("c_n".into(), Value::Object(m));
        }
        if let Some(s) = &self.omega_s {
            let mut m = h_rep(&s.set)?;
            m.insert("iterations".into(), json!(s.iterations));
            m.insert("converged".into(), json!(s.converged));
            sets.insert("omega_s".into(), Value::Object(m));
        }
        if let Some(s) = &self.omega_s_h {
            let mut m = h_rep(&s.set)?;
            m.insert("iterations".into(), json!(s.iterations));
            sets.insert("omega_s_h".into(), Value::Object(m));
        }
        if let Some(e) = &self.ellipsoid {
            sets.insert(
                "ellipsoid".into(),
                json!({ "P": rows_of(&e.p), "gain": rows_of(&e.h), "equation": "2.55" }),
            );
        }
        if let Some(z) = &self.mrpi {
            let mut m = h_rep(&z.set)?;
            m.insert("steps".into(), json!(z.steps));
            m.insert("alpha".into(), json!(z.alpha));
            sets.insert("mrpi_outer".into(), Value::Object(m));
        }
        Ok(json!({ "state_dim": self.state_dim, "sets": Value::Object(sets), "notes": self.notes }))
    }
}

/// A matrix as a list of rows.
pub(crate) fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}
