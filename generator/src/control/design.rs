//! From a problem and its sets to the control law it asks for (`[law]`): the outer
//! controller, and for explicit laws the PWA partition, the law to emit (with c* as a
//! last output row when `codegen.emit_coefficient`, merged when `law.merge`) and its
//! certificate. Merging and the certificate run here, once.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::{
    decrease_gains, explicit_interpolating_law, explicit_mpc_law, explicit_qp_interpolation_law,
    explicit_saturated_law, explicit_two_level_law, given_iss_matrix, given_lyapunov_matrix,
    iss_matrix, lyapunov_matrix, vertex_control_towards, EllipsoidInterpolation, InterpolationCost,
    IssData, LawError, LyapunovMatrix, MpcProblem, OuterLaw, QpInterpolation, Terminal,
    VertexControl,
};
use crate::geometry::{GeometryError, Polytope};
use crate::model::{Rescale, Scaling};
use crate::pwa::{certify, AffineLaw, Certificate, PwaLaw};
use crate::sets::ProblemSets;
use crate::spec::{InnerController, LawKind, OuterController, Problem};
use crate::Tol;

/// The law of one problem.
#[derive(Clone, Debug, Serialize)]
pub struct ProblemLaw {
    /// The law kind of law.toml.
    pub kind: LawKind,
    /// The outer controller the law uses (`None` for MPC, which has none).
    pub outer: Option<OuterLaw>,
    /// The inner gain.
    pub inner_gain: DMatrix<f64>,
    /// Vertex control over the intermediate set C_s (two-level laws).
    pub intermediate: Option<VertexControl>,
    /// The explicit law before merging (carries c* on every region of an interpolating
    /// law).
    pub unmerged: Option<PwaLaw>,
    /// The explicit law as emitted: merged when `law.merge`; with
    /// `codegen.emit_coefficient`, every affine law has c* as a last output row
    /// ([`PwaLaw::coefficient_row`]).
    pub explicit: Option<PwaLaw>,
    /// Certificate of the emitted explicit law, computed in the units of the sets
    /// ([`ProblemSets::units`]): its margins and amounts are distances in coordinates
    /// where Ω_max, U and W have unit-size bounding boxes (up to a factor of two per
    /// axis).
    pub certificate: Option<Certificate>,
    /// The MPC problem (3.20) of an MPC law, solved online by the implicit law and
    /// multiparametrically for the explicit one.
    pub mpc: Option<MpcProblem>,
    /// The QP interpolation (4.65)/(4.66) of an `interpolating-qp` law between linear
    /// controllers, solved online by the implicit law and multiparametrically for the
    /// explicit one.
    pub qp_interpolation: Option<QpInterpolation>,
    /// The interpolation over ellipsoids (4.94) of an `interpolating-ellipsoids` law,
    /// solved online (it has no explicit form).
    pub ellipsoid_interpolation: Option<EllipsoidInterpolation>,
}

impl ProblemLaw {
    /// Builds the law; explicit laws are certified (see [`crate::pwa::certify`]).
    ///
    /// The law and its certificate are computed in the units the sets were computed in
    /// ([`ProblemSets::units`]) and returned in the units of `p` and `sets`.
    pub fn compute(p: &Problem, sets: &ProblemSets) -> Result<Self, LawError> {
        let s = &sets.units;
        let back = s.inverse();
        // The P_i (or the ISS P) of a QP interpolation minimise a trace (or θ), which
        // depends on the units: they are designed in the units of law.toml, as the book
        // prints them.
        let cost = Self::interpolation_cost(p, sets)?.map(|c| match c {
            InterpolationCost::PerController(l) => {
                InterpolationCost::PerController(l.iter().map(|l| l.rescale(s)).collect())
            }
            InterpolationCost::Iss(m) => InterpolationCost::Iss(m.rescale(s)),
        });
        let law =
            Self::compute_normalised(&p.rescale(s), &sets.rescale(s), cost).map_err(
                |e| match e {
                    LawError::VertexInfeasible { vertex, v } => LawError::VertexInfeasible {
                        vertex,
                        v: back
                            .state(&DVector::from_column_slice(&v))
                            .iter()
                            .copied()
                            .collect(),
                    },
                    e => e,
                },
            )?;
        Ok(law.rescale(&back))
    }

    /// The cost of a QP interpolation (`[[controller]]`): the ISS P of `[law.iss]`, given
    /// or by (5.73), or else P_2 … P_s, given or by (4.62)/(5.26), for the model
    /// vertices; `None` for other laws.
    fn interpolation_cost(
        p: &Problem,
        sets: &ProblemSets,
    ) -> Result<Option<InterpolationCost>, LawError> {
        if p.controllers.is_empty() || p.law.kind != LawKind::InterpolatingQp {
            return Ok(None);
        }
        let Some(iss) = &p.iss else {
            return Ok(Some(InterpolationCost::PerController(
                Self::lyapunov_matrices(p, sets)?,
            )));
        };
        let mut gains = vec![sets.inner_gain.clone()];
        gains.extend(sets.controllers.iter().map(|c| c.gain.clone()));
        let data = IssData {
            model: p.system.model(),
            gains: &gains,
            q: &iss.q,
            r: &iss.r,
        };
        let m = match &iss.given {
            Some(given) => given_iss_matrix(&data, given, "law.iss.P")?,
            None => iss_matrix(&data, iss.structure, "law.iss", &p.tol)?,
        };
        Ok(Some(InterpolationCost::Iss(m)))
    }

    /// P_2 … P_s of a QP interpolation between linear controllers (`[[controller]]`),
    /// given or by (4.62)/(5.26), for the model vertices.
    fn lyapunov_matrices(p: &Problem, sets: &ProblemSets) -> Result<Vec<LyapunovMatrix>, LawError> {
        if sets.controllers.len() != p.controllers.len() {
            return Err(LawError::Internal(format!(
                "{} [[controller]] tables but {} controller sets",
                p.controllers.len(),
                sets.controllers.len()
            )));
        }
        let model = p.system.model();
        p.controllers
            .iter()
            .zip(&sets.controllers)
            .enumerate()
            .map(|(i, (c, cs))| {
                let key = format!("controller[{}]", i + 1);
                let gains = decrease_gains(&cs.gain, cs.auxiliary_gain.as_ref());
                match &c.lyapunov {
                    Some(given) => given_lyapunov_matrix(
                        model,
                        &gains,
                        &c.weight_q,
                        &c.weight_r,
                        given,
                        &format!("{key}.lyapunov"),
                    ),
                    None => lyapunov_matrix(model, &gains, &c.weight_q, &c.weight_r, &key, &p.tol),
                }
            })
            .collect()
    }

    /// [`ProblemLaw::compute`] on a normalised problem (`cost`: the cost of a QP
    /// interpolation in its units).
    fn compute_normalised(
        p: &Problem,
        sets: &ProblemSets,
        cost: Option<InterpolationCost>,
    ) -> Result<Self, LawError> {
        if let LawKind::Mpc { horizon, terminal } = p.law.kind {
            return Self::compute_mpc(p, sets, horizon, terminal);
        }
        if let (LawKind::InterpolatingQp, Some(cost)) = (p.law.kind, cost) {
            return Self::compute_qp_interpolation(p, sets, cost);
        }
        if p.law.kind == LawKind::InterpolatingEllipsoids {
            let law = EllipsoidInterpolation::try_new(
                sets.ellipsoids.clone(),
                p.system.u_box().cloned(),
            )?;
            return Ok(ProblemLaw {
                kind: p.law.kind,
                outer: None,
                inner_gain: sets.inner_gain.clone(),
                intermediate: None,
                unmerged: None,
                explicit: None,
                certificate: None,
                mpc: None,
                qp_interpolation: None,
                ellipsoid_interpolation: Some(law),
            });
        }
        let tol = &p.tol;
        let sys = &p.system;
        let outer = match (&p.outer, &sets.c_n, &sets.omega_s) {
            (Some(OuterController::Vertex { .. }), Some(c), _) => OuterLaw::Vertex(
                vertex_control_towards(sys, &c.set, &sets.inner_gain, tol).map_err(|e| {
                    out_of_reach_vertices(p, &format!("C_{}", c.horizon), &c.set, e)
                })?,
            ),
            (Some(OuterController::Saturated { gain, .. }), _, Some(s)) => {
                let Some(ub) = sys.u_box() else {
                    return Err(LawError::NotAvailable(
                        "a saturated outer controller needs U as a box (constraints.u = { lower, upper })".into(),
                    ));
                };
                OuterLaw::Saturated {
                    gain: gain.clone(),
                    set: s.set.clone(),
                    lower: ub.lower.clone(),
                    upper: ub.upper.clone(),
                }
            }
            _ => {
                return Err(LawError::NotAvailable(format!(
                    "law.kind = \"{}\" needs an [outer] controller",
                    p.law.kind.as_str()
                )))
            }
        };
        let intermediate = match (&p.law.kind, &sets.c_s) {
            (LawKind::InterpolatingTwoLevel { .. }, Some(c_s)) => Some(
                vertex_control_towards(sys, &c_s.set, &sets.inner_gain, tol).map_err(|e| {
                    out_of_reach_vertices(p, &format!("C_{} (C_s)", c_s.horizon), &c_s.set, e)
                })?,
            ),
            _ => None,
        };
        let unmerged = if p.law.explicit {
            Some(
                explicit_law(p, sets, &outer, intermediate.as_ref()).map_err(|e| match e {
                    LawError::Geometry(
                        source @ (GeometryError::TooComplex(_) | GeometryError::Enumeration(_)),
                    ) => LawError::OutOfReach {
                        what: format!("the explicit {} law", p.law.kind.as_str()),
                        source: Box::new(source),
                        advice: "set law.explicit = false for the implicit law (emitted with an \
                                 embedded solver)"
                            .into(),
                    },
                    e => e,
                })?,
            )
        } else {
            None
        };
        let explicit = match &unmerged {
            Some(l) => {
                let to_emit = if p.codegen.emit_coefficient {
                    l.with_coefficient_row(tol).ok_or_else(|| {
                        LawError::Internal(format!(
                            "the {} law has a region without c*, but validation accepted \
                             codegen.emit_coefficient",
                            p.law.kind.as_str()
                        ))
                    })?
                } else {
                    l.clone()
                };
                Some(if p.law.merge {
                    to_emit.merged(tol)?
                } else {
                    to_emit
                })
            }
            None => None,
        };
        let certificate = match (&explicit, &unmerged) {
            (Some(e), Some(u)) => Some(certify(e, u, sys, tol)?),
            _ => None,
        };
        Ok(ProblemLaw {
            kind: p.law.kind,
            outer: Some(outer),
            inner_gain: sets.inner_gain.clone(),
            intermediate,
            unmerged,
            explicit,
            certificate,
            mpc: None,
            qp_interpolation: None,
            ellipsoid_interpolation: None,
        })
    }

    /// Interpolating control via QP between the linear controllers K_1 (inner) and
    /// K_2 … K_s (`[[controller]]`) of a normalised problem (Sect. 4.5, robust 5.3): the
    /// QP (4.65)/(4.66); the explicit law by multiparametric QP over X, merged when
    /// `law.merge`, certified for every model vertex (and disturbance vertex).
    fn compute_qp_interpolation(
        p: &Problem,
        sets: &ProblemSets,
        cost: InterpolationCost,
    ) -> Result<Self, LawError> {
        let tol = &p.tol;
        let sys = &p.system;
        let mut gains = vec![sets.inner_gain.clone()];
        let mut saturated = vec![false];
        let mut omegas = vec![sets.omega_max.set.clone()];
        for c in &sets.controllers {
            gains.push(c.gain.clone());
            saturated.push(c.auxiliary_gain.is_some());
            omegas.push(c.omega.set.clone());
        }
        let u_box = sys.u_box().map(|b| (b.lower.clone(), b.upper.clone()));
        let qi = QpInterpolation::try_new(gains, saturated, u_box, omegas, cost, tol)?;
        let unmerged = if p.law.explicit {
            Some(explicit_qp_interpolation_law(&qi, sys.x(), tol)?)
        } else {
            None
        };
        let mut law = Self::without_outer(p, sets, unmerged, sys)?;
        law.qp_interpolation = Some(qi);
        Ok(law)
    }

    /// A law without outer controller (MPC, QP interpolation) from its unmerged
    /// explicit law, if any: merged when `law.merge`, certified for `system`.
    fn without_outer(
        p: &Problem,
        sets: &ProblemSets,
        unmerged: Option<PwaLaw>,
        system: &crate::model::ConstrainedSystem,
    ) -> Result<Self, LawError> {
        let tol = &p.tol;
        let explicit = match &unmerged {
            Some(l) if p.law.merge => Some(l.merged(tol)?),
            Some(l) => Some(l.clone()),
            None => None,
        };
        let certificate = match (&explicit, &unmerged) {
            (Some(e), Some(u)) => Some(certify(e, u, system, tol)?),
            _ => None,
        };
        Ok(ProblemLaw {
            kind: p.law.kind,
            outer: None,
            inner_gain: sets.inner_gain.clone(),
            intermediate: None,
            unmerged,
            explicit,
            certificate,
            mpc: None,
            qp_interpolation: None,
            ellipsoid_interpolation: None,
        })
    }

    /// The MPC law (Sect. 3.3) of a normalised problem: the QP (3.20) for the nominal
    /// model with the stage cost of `inner.lqr`, with the terminal cost P and set
    /// Ω_max of the sets stage when `terminal`; the explicit law by multiparametric QP,
    /// merged when `law.merge`, certified for the nominal model without disturbance
    /// (the model MPC predicts with).
    fn compute_mpc(
        p: &Problem,
        sets: &ProblemSets,
        horizon: usize,
        terminal: bool,
    ) -> Result<Self, LawError> {
        let tol = &p.tol;
        let sys = &p.system;
        let InnerController::Lqr { q, r } = &p.inner else {
            return Err(LawError::Internal(
                "validation accepted law.kind = \"mpc\" without inner.lqr".into(),
            ));
        };
        let terminal = if terminal {
            let lqr = sets.lqr.as_ref().ok_or_else(|| {
                LawError::Internal(
                    "the sets stage computed no Riccati solution for inner.lqr".into(),
                )
            })?;
            // Ω_max is robust over every model vertex, hence invariant for the nominal one.
            Some(Terminal {
                p: lqr.p.clone(),
                set: sets.omega_max.set.clone(),
            })
        } else {
            None
        };
        let nominal = sys.model().nominal();
        let mpc = MpcProblem::try_new(
            &nominal.a,
            &nominal.b,
            q,
            r,
            sys.x(),
            sys.u(),
            terminal,
            horizon,
        )?;
        let unmerged = if p.law.explicit {
            Some(explicit_mpc_law(&mpc, tol)?)
        } else {
            None
        };
        let mut law = Self::without_outer(p, sets, unmerged, &mpc.nominal_system(sys.u_box())?)?;
        law.mpc = Some(mpc);
        Ok(law)
    }

    /// The set the law is defined on: the outer controller's set, conv(Ω_1 … Ω_s) of a
    /// QP interpolation, the explicit law's
    /// domain (the feasible set of an explicit MPC), or X for an implicit MPC (whose
    /// QP reports the states it cannot handle).
    pub fn domain<'a>(&'a self, p: &'a Problem) -> &'a Polytope {
        match (&self.outer, &self.qp_interpolation, &self.explicit) {
            (Some(o), _, _) => o.set(),
            (None, Some(q), _) => &q.domain,
            (None, None, Some(e)) => &e.domain,
            (None, None, None) => p.system.x(),
        }
    }
}

/// The unmerged explicit law of the problem's kind.
fn explicit_law(
    p: &Problem,
    sets: &ProblemSets,
    outer: &OuterLaw,
    intermediate: Option<&VertexControl>,
) -> Result<PwaLaw, LawError> {
    let tol = &p.tol;
    match (&p.law.kind, outer) {
        (LawKind::InterpolatingLp, OuterLaw::Vertex(vc)) => {
            explicit_interpolating_law(vc, &sets.omega_max.set, &sets.inner_gain, tol)
        }
        (LawKind::Vertex, OuterLaw::Vertex(vc)) => explicit_vertex_law(vc, tol),
        (
            LawKind::InterpolatingLp,
            OuterLaw::Saturated {
                gain,
                set,
                lower,
                upper,
            },
        ) => explicit_saturated_law(
            set,
            gain,
            lower,
            upper,
            &sets.omega_max.set,
            &sets.inner_gain,
            tol,
        ),
        (LawKind::InterpolatingTwoLevel { .. }, OuterLaw::Vertex(vc)) => {
            let vc_s = intermediate.ok_or_else(|| {
                LawError::Internal("the two-level law has no intermediate set C_s".into())
            })?;
            explicit_two_level_law(vc, vc_s, &sets.omega_max.set, &sets.inner_gain, tol)
        }
        (kind, outer) => Err(LawError::NotAvailable(format!(
            "the explicit form of law.kind = \"{}\" with a {} outer controller is not \
             available in this version; set law.explicit = false for the implicit law",
            kind.as_str(),
            match outer {
                OuterLaw::Vertex(_) => "vertex",
                OuterLaw::Saturated { .. } => "saturated",
            }
        ))),
    }
}

/// Vertex control (3.38) as an explicit PWA law: one simplex C_N^(j) per cone, u = K^(j) x.
fn explicit_vertex_law(vc: &VertexControl, tol: &Tol) -> Result<PwaLaw, LawError> {
    let n = vc.set.dim();
    let m = vc.values[0].len();
    let mut regions = Vec::new();
    for (cone, gain) in vc.cones.iter().zip(&vc.gains) {
        let mut xs: Vec<nalgebra::DVector<f64>> = vec![nalgebra::DVector::zeros(n)];
        xs.extend(cone.iter().map(|&i| vc.vertices[i].clone()));
        let set = crate::pwa::simplex_polytope(&xs, tol)
            .ok_or_else(|| LawError::Internal("a vertex-control simplex is flat".into()))?;
        regions.push((
            set,
            xs,
            AffineLaw {
                f: gain.clone(),
                g: nalgebra::DVector::zeros(m),
            },
            None,
        ));
    }
    Ok(PwaLaw::from_regions(vc.set.clone(), regions, tol))
}

impl Rescale for VertexControl {
    fn rescale(&self, s: &Scaling) -> Self {
        VertexControl {
            set: s.state_set(&self.set),
            vertices: self.vertices.iter().map(|v| s.state(v)).collect(),
            values: self.values.iter().map(|u| s.input(u)).collect(),
            mu: self.mu.clone(),
            cones: self.cones.clone(),
            mirror: self.mirror.clone(),
            gains: self.gains.iter().map(|k| s.gain(k)).collect(),
            // (S⁻¹ V)⁻¹ = V⁻¹ S: the barycentric coordinates are unitless.
            inverses: self
                .inverses
                .iter()
                .map(|inv| {
                    DMatrix::from_fn(inv.nrows(), inv.ncols(), |i, j| inv[(i, j)] * s.x()[j])
                })
                .collect(),
        }
    }
}

impl Rescale for OuterLaw {
    fn rescale(&self, s: &Scaling) -> Self {
        match self {
            OuterLaw::Vertex(vc) => OuterLaw::Vertex(vc.rescale(s)),
            OuterLaw::Saturated {
                gain,
                set,
                lower,
                upper,
            } => OuterLaw::Saturated {
                gain: s.gain(gain),
                set: s.state_set(set),
                lower: s.input(lower),
                upper: s.input(upper),
            },
        }
    }
}

impl Rescale for ProblemLaw {
    fn rescale(&self, s: &Scaling) -> Self {
        ProblemLaw {
            kind: self.kind,
            outer: self.outer.rescale(s),
            inner_gain: s.gain(&self.inner_gain),
            intermediate: self.intermediate.rescale(s),
            unmerged: self.unmerged.rescale(s),
            explicit: self.explicit.rescale(s),
            certificate: self.certificate.rescale(s),
            mpc: self.mpc.rescale(s),
            qp_interpolation: self.qp_interpolation.rescale(s),
            ellipsoid_interpolation: self.ellipsoid_interpolation.rescale(s),
        }
    }
}

/// The error of a vertex control over `set` (`name` in the messages) whose vertices are
/// out of the enumeration's reach, with advice that works for the law kind: a saturated
/// outer controller needs no vertex at all (no stage of its implicit law enumerates).
fn out_of_reach_vertices(p: &Problem, name: &str, set: &Polytope, e: LawError) -> LawError {
    let LawError::Geometry(source @ (GeometryError::TooComplex(_) | GeometryError::Enumeration(_))) =
        e
    else {
        return e;
    };
    let advice = match p.law.kind {
        LawKind::Vertex => "give a shorter outer.horizon (a smaller C_N), or use law.kind = \
                            \"interpolating-lp\" with outer.kind = \"saturated\", which needs no vertex"
            .to_string(),
        LawKind::InterpolatingTwoLevel { .. } => "give a shorter outer.horizon or \
                            law.intermediate_horizon, or use law.kind = \"interpolating-lp\" with \
                            outer.kind = \"saturated\", which needs no vertex"
            .to_string(),
        _ => "use outer.kind = \"saturated\" with a gain (the implicit interpolating law then \
              enumerates no vertex), or give a shorter outer.horizon (a smaller C_N)"
            .to_string(),
    };
    LawError::OutOfReach {
        what: format!(
            "vertex control over {name} ({} rows in R^{}) needs its vertices",
            set.n_rows(),
            set.dim()
        ),
        source: Box::new(source),
        advice,
    }
}
