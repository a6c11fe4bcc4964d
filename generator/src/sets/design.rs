//! From a validated [`Problem`] to every set its law needs: the inner gain (given or
//! LQR), X_c, Ω_max, C_N (and the intermediate C_s of a two-level law) or Ω_s for the
//! outer controller.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::ellipsoid::{
    given_invariant_ellipsoid, given_saturated_ellipsoid, invariant_ellipsoid, saturated_ellipsoid,
    SaturatedEllipsoid,
};
use super::{
    admissible_set, controlled_invariant_set, minimal_rpi_outer, omega_max, omega_s, omega_s_h,
    AtCap, ControlledSet, InvariantSet, MinimalRpi, Observer, SetError, SetOptions,
    MAX_SET_ITERATIONS,
};
use crate::geometry::Polytope;
use crate::model::{lqr, LqrSolution, Rescale, Scaling};
use crate::spec::{InnerController, LawKind, OuterController, Problem};

/// The sets of one problem, plain data (serialisable, comparable, cacheable).
#[derive(Clone, Debug, Serialize)]
pub struct ProblemSets {
    /// State dimension n.
    pub state_dim: usize,
    /// The units the sets were computed in, and the law is ([`Scaling`] from the
    /// problem's units, refined to the box of Ω_max). [`Rescale`] leaves it as it is.
    pub units: Scaling,
    /// The inner (performance) gain `u = K x`.
    pub inner_gain: DMatrix<f64>,
    /// The Riccati solution when the inner gain is an LQR.
    pub lqr: Option<LqrSolution>,
    /// `X_c = X ∩ {K x ∈ U}`.
    pub x_c: Polytope,
    /// Ω_max of the inner gain (Procedure 2.2).
    pub omega_max: InvariantSet,
    /// C_N for vertex control.
    pub c_n: Option<ControlledSet>,
    /// The intermediate set C_s of a two-level law (Sect. 4.4): `law.intermediate_horizon`
    /// steps of Procedure 2.3 from Ω_max.
    pub c_s: Option<ControlledSet>,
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
    /// Controllers 2..s of a QP interpolation (`[[controller]]`): each gain K_i (given
    /// or LQR) with Ω_i, its maximal (robust) admissible set (Procedure 2.2).
    pub controllers: Vec<ControllerSet>,
    /// Controllers 1..s of an interpolation over ellipsoids, each with its invariant
    /// ellipsoid (empty for other laws).
    pub ellipsoids: Vec<ControllerEllipsoid>,
    /// The `[[ellipsoid]]` designs of law.toml ((2.29), (2.30), (2.55), (2.58)), in
    /// file order, in the units of law.toml (solved in [`ProblemSets::units`]).
    pub designs: Vec<super::DesignedEllipsoid>,
    /// Optional figures that could not be computed, and why (the sets above are valid).
    pub notes: Vec<String>,
}

/// One controller of an interpolation over ellipsoids (Sect. 4.7, 5.6) with its
/// invariant ellipsoid E(P_i).
#[derive(Clone, Debug, Serialize)]
pub struct ControllerEllipsoid {
    /// The gain K_i.
    pub gain: DMatrix<f64>,
    /// `u = sat(K_i x)` (E(P_i) of (2.55)) rather than `u = K_i x` (E(P_i) of (2.29)).
    pub saturated: bool,
    /// P_i of `E(P_i) = {x : xᵀP_i⁻¹x <= 1}`, robustly invariant for the controller,
    /// inside X, with admissible inputs.
    pub p: DMatrix<f64>,
    /// The auxiliary gain H_i of a saturated controller (Theorem 2.3): `H_i E(P_i) ⊆ U`
    /// and (2.54) holds.
    pub auxiliary_gain: Option<DMatrix<f64>>,
    /// P_i was given (`ellipsoid = [[...]]`) rather than designed.
    pub given: bool,
    /// trace P_i (in the units of law.toml, where it was designed).
    pub trace: f64,
    /// For a given P_i of a saturated controller: the largest t with
    /// `A_c E(P_i) ⊆ (1 - t) E(P_i)` over the closed-loop vertices with H_i (> 0:
    /// contractive; >= -1e-7: invariant to rounding).
    pub contraction: Option<f64>,
}

impl ControllerEllipsoid {
    /// The equation E(P_i) comes from: "2.55" (saturated) or "2.29" (linear).
    pub fn equation(&self) -> &'static str {
        if self.saturated {
            "2.55"
        } else {
            "2.29"
        }
    }

    /// The JSON object of `icgen sets --json` and `icgen law --json` (matrices as rows).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "P": rows_of(&self.p),
            "gain": rows_of(&self.gain),
            "saturated": self.saturated,
            "auxiliary_gain": self.auxiliary_gain.as_ref().map(rows_of),
            "given": self.given,
            "trace": self.trace,
            "contraction": self.contraction,
            "equation": self.equation(),
        })
    }
}

/// A further controller of a QP interpolation and its invariant set.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerSet {
    /// The gain K_i: `u = K_i x`, or `u = sat(K_i x)` when `auxiliary_gain` is set.
    pub gain: DMatrix<f64>,
    /// The auxiliary gain H_i of a saturated controller (given, or the H of (2.55)).
    pub auxiliary_gain: Option<DMatrix<f64>>,
    /// Ω_i of K_i (Procedure 2.2), or Ω_s^{H_i} of `sat(K_i x)` (Procedure 2.5).
    pub omega: InvariantSet,
}

/// Steps allowed to the mRPI recursion.
const MRPI_MAX_STEPS: usize = 60;

/// The optional mRPI outer approximation is computed for plants of at most this many
/// states (its hulls of point sets grow quickly with the dimension).
const OPTIONAL_MRPI_MAX_STATES: usize = 4;

/// The optional (2.55) ellipsoid and Ω_s^H are computed for plants of at most this
/// many states: the LMIs grow with 2^m·q blocks of size 2n, and the interior-point
/// method's time with their cube, for figures the law does not use.
const OPTIONAL_ELLIPSOID_MAX_STATES: usize = 8;

impl ProblemSets {
    /// Computes the inner gain and the sets the problem's controllers need, reporting
    /// the iterations of the recursions to `observer`.
    ///
    /// The sets are computed in normalised units ([`ProblemSets::units`]: those of
    /// [`Problem::scaling`] with the state axes refined to the box of Ω_max) and
    /// returned in the units of `p`; the (2.55) ellipsoid, whose trace objective depends
    /// on the units, is designed in the units of `p`. The `[[ellipsoid]]` designs are
    /// solved in the sets' units with the objective of `p`'s ([`super::design_ellipsoids`]).
    pub fn compute(p: &Problem, observer: &dyn Observer) -> Result<Self, SetError> {
        let (units, omega_in_units) = Self::computing_units(p);
        let mut sets =
            Self::compute_normalised(&p.rescale(&units), p, &units, omega_in_units, observer)?;
        sets.units = units.clone();
        let mut sets = sets.rescale(&units.inverse());
        sets.ellipsoids = match controller_ellipsoids(p) {
            // The trace objective is a figure of law.toml's units, as the book prints
            // it; when those units make the LMIs too ill-conditioned for the solver
            // (the truck: |x_i| <= 1000 around sets of size 10), the designs run in the
            // units the sets are computed in instead, and say so.
            Err(SetError::Solver { context, source }) if !units.is_identity() => {
                let designed = controller_ellipsoids(&p.rescale(&units))?;
                sets.notes.push(format!(
                    "the ellipsoids were designed in the normalised units of the sets (their \
                     trace is that of the normalised state): in the units of law.toml the \
                     LMI {context} stopped ({source})"
                ));
                let back = units.inverse();
                designed.iter().map(|e| e.rescale(&back)).collect()
            }
            other => other?,
        };
        sets.designs = super::design_ellipsoids(p, &units)?;
        Ok(sets)
    }

    /// The units the sets and the law are computed in: those of X, U and W
    /// ([`Problem::scaling`]), with each state axis refined to the bounding box of
    /// Ω_max of the inner gain. Every set a law uses lies between Ω_max and X, so the
    /// tolerances are relative to the sets themselves even when X is a loose box (the
    /// truck's |x_i| <= 1000 around sets of size 10). Without Ω_max (its computation
    /// fails in the units of X; the real computation then reports why), the units of X.
    /// When the refined units are those of X, the Ω_max computed to find them is returned
    /// too (it is the one the sets need, in their units), so it is not computed twice.
    fn computing_units(p: &Problem) -> (Scaling, Option<InvariantSet>) {
        let first = p.normalised();
        let refined = || -> Option<(Scaling, InvariantSet)> {
            let (k, _) = inner_gain(&first).ok()?;
            let omega = omega_max(&first.system, &k, &SetOptions::default(), &first.tol).ok()?;
            let n = p.nx();
            let mut extent = DVector::zeros(n);
            for i in 0..n {
                for sign in [1.0, -1.0] {
                    let mut d = DVector::zeros(n);
                    d[i] = sign;
                    let (h, _) = omega.set.support(&d, &first.tol).ok()?;
                    extent[i] = f64::max(extent[i], h.abs());
                }
            }
            Some((
                p.scaling
                    .with_state_extents(&extent.component_mul(p.scaling.x())),
                omega,
            ))
        };
        match refined() {
            Some((units, omega)) if units == p.scaling => (units, Some(omega)),
            Some((units, _)) => (units, None),
            None => (p.scaling.clone(), None),
        }
    }

    /// [`ProblemSets::compute`] on `p`, the form of `user` in the units `units`.
    fn compute_normalised(
        p: &Problem,
        user: &Problem,
        units: &Scaling,
        omega_in_units: Option<InvariantSet>,
        observer: &dyn Observer,
    ) -> Result<Self, SetError> {
        let tol = &p.tol;
        let sys = &p.system;
        let opts = SetOptions {
            observer,
            ..SetOptions::default()
        };
        let (inner_gain, lqr_solution) = inner_gain(p)?;
        let inner_name = match &p.inner {
            InnerController::Gain(_) => "the inner gain (inner.gain)",
            InnerController::Lqr { .. } => "the LQR gain of inner.lqr",
        };
        let x_c = admissible_set(sys, &inner_gain, tol)?;
        let omega = match omega_in_units {
            Some(omega) => omega,
            None => omega_max(sys, &inner_gain, &opts, tol).map_err(|e| e.for_gain(inner_name))?,
        };
        let mut c_n = None;
        let mut c_s = None;
        let mut omega_s_set = None;
        let mut ellipsoid = None;
        let mut omega_s_h_set = None;
        let mut notes = Vec::new();
        let mut mrpi = None;
        if sys.model().disturbance().is_some() && sys.nx() > OPTIONAL_MRPI_MAX_STATES {
            notes.push(format!(
                "the minimal RPI outer approximation is an optional figure, computed for up to \
                 {OPTIONAL_MRPI_MAX_STATES} states (this plant has {}): its reachable sets are \
                 convex hulls whose size grows quickly with the dimension",
                sys.nx()
            ));
        } else if sys.model().disturbance().is_some() {
            match minimal_rpi_outer(sys.model(), &inner_gain, MRPI_MAX_STEPS, tol) {
                Ok(z) => mrpi = Some(z),
                Err(e) => notes.push(format!("minimal RPI outer approximation: {e}")),
            }
        }
        match &p.outer {
            Some(OuterController::Vertex { horizon }) => {
                c_n = Some(controlled_invariant_set(
                    sys, &omega.set, *horizon, &opts, tol,
                )?);
                if let LawKind::InterpolatingTwoLevel {
                    intermediate_horizon,
                } = p.law.kind
                {
                    c_s = Some(controlled_invariant_set(
                        sys,
                        &omega.set,
                        intermediate_horizon,
                        &opts,
                        tol,
                    )?);
                }
            }
            Some(OuterController::Saturated {
                gain,
                max_iterations,
            }) => {
                // Ω_s starts from Ω_max of the saturated gain itself (Procedure 2.4).
                let start = omega_max(sys, gain, &opts, tol)
                    .map_err(|e| e.for_gain("the saturated gain (outer.gain)"))?;
                let growing = SetOptions {
                    max_iterations: max_iterations.unwrap_or(MAX_SET_ITERATIONS),
                    at_cap: match max_iterations {
                        Some(_) => AtCap::InnerApproximation,
                        None => AtCap::Fail,
                    },
                    ..opts
                };
                omega_s_set = Some(omega_s(sys, gain, &start.set, &growing, tol)?);
                if sys.nx() > OPTIONAL_ELLIPSOID_MAX_STATES {
                    notes.push(format!(
                        "the saturated ellipsoid (2.55) and Ω_s^H are figures of the book the law \
                         does not need; they are computed for up to {OPTIONAL_ELLIPSOID_MAX_STATES} \
                         states (this plant has {})",
                        sys.nx()
                    ));
                } else if sys.u_box().is_some() {
                    let user_gain = match &user.outer {
                        Some(OuterController::Saturated { gain, .. }) => gain,
                        _ => gain,
                    };
                    match saturated_ellipsoid(&user.system, user_gain, tol) {
                        Ok(e) => {
                            let e = e.rescale(units);
                            // Ω_s^H is a figure of the book, not needed by the law: its
                            // failure is a note.
                            match omega_s_h(sys, gain, &e.h, &opts, tol) {
                                Ok(set) => omega_s_h_set = Some(set),
                                Err(err) => notes.push(format!("Ω_s^H (Procedure 2.5): {err}")),
                            }
                            ellipsoid = Some(e);
                        }
                        Err(e) => {
                            notes.push(format!("saturated ellipsoid (2.55), so no Ω_s^H: {e}"))
                        }
                    }
                } else {
                    notes.push(
                        "U is not a box, so the saturated ellipsoid (2.55) and Ω_s^H are not computed"
                            .into(),
                    );
                }
            }
            None => {}
        }
        let mut controllers = Vec::with_capacity(p.controllers.len());
        // The controllers of an interpolation over ellipsoids have ellipsoids, not Ω_i
        // (designed in the units of law.toml by `controller_ellipsoids`).
        let polyhedral = p.law.kind != LawKind::InterpolatingEllipsoids;
        for (i, c) in p.controllers.iter().enumerate().filter(|_| polyhedral) {
            let gain = controller_gain(p, &c.gain)?;
            let name = format!("the gain of controller[{}]", i + 1);
            if !c.saturated {
                let omega = omega_max(sys, &gain, &opts, tol).map_err(|e| e.for_gain(&name))?;
                controllers.push(ControllerSet {
                    gain,
                    auxiliary_gain: None,
                    omega,
                });
                continue;
            }
            let h = match &c.auxiliary_gain {
                Some(h) => h.clone(),
                // (2.55) is designed in the units of law.toml, as the book prints H.
                None => {
                    let user_gain = controller_gain(user, &user.controllers[i].gain)?;
                    saturated_ellipsoid(&user.system, &user_gain, tol)?
                        .rescale(units)
                        .h
                }
            };
            let omega = omega_s_h(sys, &gain, &h, &opts, tol).map_err(|e| {
                e.for_gain(&format!(
                    "sat(K x) with the auxiliary gain H of controller[{}]",
                    i + 1
                ))
            })?;
            controllers.push(ControllerSet {
                gain,
                auxiliary_gain: Some(h),
                omega,
            });
        }
        Ok(ProblemSets {
            state_dim: p.nx(),
            units: Scaling::identity(p.nx(), p.nu(), p.nw()),
            inner_gain,
            lqr: lqr_solution,
            x_c,
            omega_max: omega,
            c_n,
            c_s,
            omega_s: omega_s_set,
            ellipsoid,
            omega_s_h: omega_s_h_set,
            mrpi,
            controllers,
            ellipsoids: Vec::new(),
            designs: Vec::new(),
            notes,
        })
    }

    /// The JSON document of `icgen sets --json`: each set with its minimal normalised
    /// H-representation, its vertices when `list_vertices`, and iteration figures. Keys
    /// are sorted.
    pub fn to_json(&self, p: &Problem, list_vertices: bool) -> Result<serde_json::Value, SetError> {
        use serde_json::{json, Map, Value};
        let tol = &p.tol;
        let h_rep = |s: &Polytope| -> Result<Map<String, Value>, SetError> {
            let mut m = Map::new();
            m.insert("A".into(), json!(rows_of(s.a())));
            m.insert("b".into(), json!(s.b().as_slice()));
            if list_vertices {
                // Enumerated in the units the sets were computed in.
                let v: Vec<Vec<f64>> = self
                    .units
                    .listed_state_vertices(s, tol)?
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
        if let Some(c) = &self.c_s {
            let mut m = h_rep(&c.set)?;
            m.insert("horizon".into(), json!(c.horizon));
            m.insert("converged_at".into(), json!(c.converged_at));
            sets.insert("c_s".into(), Value::Object(m));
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
        if !self.ellipsoids.is_empty() {
            let list: Vec<Value> = self.ellipsoids.iter().map(|e| e.to_json()).collect();
            sets.insert("ellipsoids".into(), Value::Array(list));
        }
        if !self.designs.is_empty() {
            let list: Vec<Value> = self.designs.iter().map(|d| d.to_json()).collect();
            sets.insert("designs".into(), Value::Array(list));
        }
        if let Some(z) = &self.mrpi {
            let mut m = h_rep(&z.set)?;
            m.insert("steps".into(), json!(z.steps));
            m.insert("alpha".into(), json!(z.alpha));
            sets.insert("mrpi_outer".into(), Value::Object(m));
        }
        if !self.controllers.is_empty() {
            let mut list = Vec::new();
            for c in &self.controllers {
                let mut m = h_rep(&c.omega.set)?;
                m.insert("iterations".into(), json!(c.omega.iterations));
                m.insert("gain".into(), json!(rows_of(&c.gain)));
                if let Some(h) = &c.auxiliary_gain {
                    m.insert("auxiliary_gain".into(), json!(rows_of(h)));
                }
                list.push(Value::Object(m));
            }
            sets.insert("controllers".into(), Value::Array(list));
        }
        let mut doc = json!({ "state_dim": self.state_dim, "sets": Value::Object(sets), "notes": self.notes });
        if let Some(op) = &p.operating_point {
            // Every set above is in deviations x - x_eq (u - u_eq for U).
            doc["operating_point"] = json!({
                "x": op.x.as_slice(),
                "u": op.u.as_slice(),
                "model": op.model,
            });
        }
        if let Some(r) = &p.realisation {
            let x = &p.system.x();
            doc["realisation"] = json!({
                "kind": r.kind.as_str(),
                "order": r.io.order(),
                "outputs": r.io.ny(),
                "inputs": r.io.nu(),
                "A": r.vertices.iter().map(|v| rows_of(&v.a)).collect::<Vec<_>>(),
                "B": r.vertices.iter().map(|v| rows_of(&v.b)).collect::<Vec<_>>(),
                "D": r.d.as_ref().map(rows_of),
                "C": rows_of(&r.c),
                "T": rows_of(&r.t),
                "X": { "A": rows_of(x.a()), "b": x.b().as_slice() },
            });
        }
        Ok(doc)
    }
}

/// A matrix as a list of rows.
pub(crate) fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

impl Rescale for InvariantSet {
    fn rescale(&self, s: &Scaling) -> Self {
        InvariantSet {
            set: s.state_set(&self.set),
            ..self.clone()
        }
    }
}

impl Rescale for ControlledSet {
    fn rescale(&self, s: &Scaling) -> Self {
        ControlledSet {
            set: s.state_set(&self.set),
            ..self.clone()
        }
    }
}

impl Rescale for MinimalRpi {
    fn rescale(&self, s: &Scaling) -> Self {
        MinimalRpi {
            set: s.state_set(&self.set),
            ..self.clone()
        }
    }
}

impl Rescale for SaturatedEllipsoid {
    fn rescale(&self, s: &Scaling) -> Self {
        SaturatedEllipsoid {
            p: s.state_shape(&self.p),
            y: s.gain_times_shape(&self.y),
            h: s.gain(&self.h),
            k: s.gain(&self.k),
            // The trace of stage 1 is a figure of the units it was optimised in.
            trace: self.trace,
            tie_break: self.tie_break,
        }
    }
}

impl Rescale for ProblemSets {
    fn rescale(&self, s: &Scaling) -> Self {
        ProblemSets {
            state_dim: self.state_dim,
            units: self.units.clone(),
            inner_gain: s.gain(&self.inner_gain),
            lqr: self.lqr.rescale(s),
            x_c: s.state_set(&self.x_c),
            omega_max: self.omega_max.rescale(s),
            c_n: self.c_n.rescale(s),
            c_s: self.c_s.rescale(s),
            omega_s: self.omega_s.rescale(s),
            ellipsoid: self.ellipsoid.rescale(s),
            omega_s_h: self.omega_s_h.rescale(s),
            mrpi: self.mrpi.rescale(s),
            controllers: self
                .controllers
                .iter()
                .map(|c| ControllerSet {
                    gain: s.gain(&c.gain),
                    auxiliary_gain: c.auxiliary_gain.as_ref().map(|h| s.gain(h)),
                    omega: c.omega.rescale(s),
                })
                .collect(),
            ellipsoids: self.ellipsoids.iter().map(|e| e.rescale(s)).collect(),
            designs: self.designs.iter().map(|d| d.rescale(s)).collect(),
            notes: self.notes.clone(),
        }
    }
}

impl Rescale for ControllerEllipsoid {
    fn rescale(&self, s: &Scaling) -> Self {
        ControllerEllipsoid {
            gain: s.gain(&self.gain),
            p: s.state_shape(&self.p),
            auxiliary_gain: self.auxiliary_gain.as_ref().map(|h| s.gain(h)),
            ..self.clone()
        }
    }
}

/// The controllers of an interpolation over ellipsoids with their ellipsoids, in the
/// units of `p` (the trace objective of (2.29)/(2.55) depends on the units, and the
/// book prints its P_i in the units of the plant): each E(P_i) designed, or given and
/// checked. Empty for other laws.
fn controller_ellipsoids(p: &Problem) -> Result<Vec<ControllerEllipsoid>, SetError> {
    if p.law.kind != LawKind::InterpolatingEllipsoids {
        return Ok(Vec::new());
    }
    let mut gains = vec![controller_gain(p, &p.inner)?];
    for c in &p.controllers {
        gains.push(controller_gain(p, &c.gain)?);
    }
    gains
        .into_iter()
        .zip(&p.ellipsoids)
        .enumerate()
        .map(|(i, (k, e))| {
            let key = match i {
                0 => "inner.ellipsoid".to_string(),
                i => format!("controller[{i}].ellipsoid"),
            };
            let who = match i {
                0 => "controller 1 ([inner])".to_string(),
                i => format!("controller {} (controller[{i}])", i + 1),
            };
            let named = |e: SetError| match e {
                SetError::NoInvariantEllipsoid(m) => {
                    SetError::NoInvariantEllipsoid(format!("{who}: {m}"))
                }
                e => e,
            };
            let tol = &p.tol;
            Ok(match (e.saturated, &e.given) {
                (true, None) => {
                    let s = saturated_ellipsoid(&p.system, &k, tol).map_err(named)?;
                    ControllerEllipsoid {
                        gain: k,
                        saturated: true,
                        trace: s.trace,
                        p: s.p,
                        auxiliary_gain: Some(s.h),
                        given: false,
                        contraction: None,
                    }
                }
                (true, Some(given)) => {
                    let (s, t) = given_saturated_ellipsoid(&p.system, &k, given, &key, tol)?;
                    ControllerEllipsoid {
                        gain: k,
                        saturated: true,
                        trace: s.trace,
                        p: s.p,
                        auxiliary_gain: Some(s.h),
                        given: true,
                        contraction: Some(t),
                    }
                }
                (false, None) => {
                    let l = invariant_ellipsoid(&p.system, Some(&k), false, tol).map_err(named)?;
                    ControllerEllipsoid {
                        gain: k,
                        saturated: false,
                        trace: l.trace,
                        p: l.p,
                        auxiliary_gain: None,
                        given: false,
                        contraction: None,
                    }
                }
                (false, Some(given)) => {
                    let l = given_invariant_ellipsoid(&p.system, &k, given, &key)?;
                    ControllerEllipsoid {
                        gain: k,
                        saturated: false,
                        trace: l.trace,
                        p: l.p,
                        auxiliary_gain: None,
                        given: true,
                        contraction: None,
                    }
                }
            })
        })
        .collect()
}

/// A controller's gain: given, or the LQR gain of the nominal model.
fn controller_gain(p: &Problem, c: &InnerController) -> Result<DMatrix<f64>, SetError> {
    Ok(match c {
        InnerController::Gain(k) => k.clone(),
        InnerController::Lqr { q, r } => {
            let nominal = p.system.model().nominal();
            lqr(&nominal.a, &nominal.b, q, r, &p.tol)?.k
        }
    })
}

/// The inner gain of `p` (given, or the LQR of the nominal model) with its Riccati
/// solution.
fn inner_gain(p: &Problem) -> Result<(DMatrix<f64>, Option<LqrSolution>), SetError> {
    Ok(match &p.inner {
        InnerController::Gain(k) => (k.clone(), None),
        // The LQR is designed for the first model vertex (the nominal model); the sets
        // are robust over all vertices regardless.
        InnerController::Lqr { q, r } => {
            let nominal = p.system.model().nominal();
            let s = lqr(&nominal.a, &nominal.b, q, r, &p.tol)?;
            (s.k.clone(), Some(s))
        }
    })
}
