//! From a problem and its sets to the control law it asks for (`[law]`): the outer
//! controller, and for explicit laws the PWA partition (merged when `law.merge`) with
//! its certificate.

use nalgebra::DMatrix;
use serde::Serialize;

use super::{
    explicit_interpolating_law, explicit_saturated_law, explicit_two_level_law, vertex_control,
    LawError, OuterLaw, VertexControl,
};
use crate::pwa::{verify, AffineLaw, Certificate, PwaLaw};
use crate::sets::{controlled_invariant_set, ProblemSets};
use crate::spec::{LawKind, OuterController, Problem};
use crate::Error;

/// The law of one problem.
#[derive(Clone, Debug, Serialize)]
pub struct ProblemLaw {
    pub kind: LawKind,
    /// The outer controller the law uses.
    pub outer: OuterLaw,
    /// The inner gain.
    pub inner_gain: DMatrix<f64>,
    /// Vertex control over the intermediate set C_s (two-level laws).
    pub intermediate: Option<VertexControl>,
    /// The explicit law before merging (carries c* on every region).
    pub unmerged: Option<PwaLaw>,
    /// The explicit law as emitted (merged when `law.merge`).
    pub explicit: Option<PwaLaw>,
    /// Certificate of the emitted explicit law.
    pub certificate: Option<Certificate>,
}

impl ProblemLaw {
    /// Builds the law; explicit laws are certified (see [`crate::pwa::verify`]).
    pub fn compute(p: &Problem, sets: &ProblemSets) -> Result<Self, Error> {
        let tol = &p.tol;
        let model = ProblemSets::model_pairs(p);
        let dist = ProblemSets::disturbance(p)?;
        let outer = match (&p.outer, &sets.c_n, &sets.omega_s) {
            (Some(OuterController::Vertex { .. }), Some(c), _) => {
                OuterLaw::Vertex(vertex_control(&model, &c.set, &p.u, dist.as_ref(), tol)?)
            }
            (Some(OuterController::Saturated { gain, .. }), _, Some(s)) => {
                let Some(ub) = &p.u_box else {
                    return Err(LawError::NotAvailable(
                        "a saturated outer controller needs U as a box (constraints.u = { lower, upper })".into(),
                    )
                    .into());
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
                ))
                .into())
            }
        };
        let intermediate = match (&p.law.kind, &sets.c_n) {
            (
                LawKind::InterpolatingTwoLevel {
                    intermediate_horizon,
                },
                Some(_),
            ) => {
                let c_s = controlled_invariant_set(
                    &model,
                    &p.x,
                    &p.u,
                    dist.as_ref(),
                    &sets.omega_max.set,
                    *intermediate_horizon,
                    tol,
                )?;
                Some(vertex_control(&model, &c_s.set, &p.u, dist.as_ref(), tol)?)
            }
            _ => None,
        };
        let mut unmerged = None;
        if p.law.explicit {
            unmerged = Some(match (&p.law.kind, &outer) {
                (LawKind::InterpolatingLp, OuterLaw::Vertex(vc)) => {
                    explicit_interpolating_law(vc, &sets.omega_max.set, &sets.inner_gain, tol)?
                }
                (LawKind::Vertex, OuterLaw::Vertex(vc)) => explicit_vertex_law(vc, tol)?,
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
                )?,
                (LawKind::InterpolatingTwoLevel { .. }, OuterLaw::Vertex(vc)) => {
                    let vc_s = intermediate.as_ref().ok_or_else(|| {
                        LawError::Unsupported("bug in icgen: no intermediate set".into())
                    })?;
                    explicit_two_level_law(vc, vc_s, &sets.omega_max.set, &sets.inner_gain, tol)?
                }
                (kind, outer) => {
                    return Err(LawError::NotAvailable(format!(
                        "the explicit form of law.kind = \"{}\" with a {} outer controller is not \
                         available in this version; set law.explicit = false for the implicit law",
                        kind.as_str(),
                        match outer {
                            OuterLaw::Vertex(_) => "vertex",
                            OuterLaw::Saturated { .. } => "saturated",
                        }
                    ))
                    .into())
                }
            });
        }
        let explicit = match &unmerged {
            Some(l) if p.law.merge => Some(l.merged(tol)?),
            Some(l) => Some(l.clone()),
            None => None,
        };
        let certificate = match (&explicit, &unmerged) {
            (Some(e), Some(u)) => {
                let mut c = verify(e, &model, &p.u, dist.as_ref(), tol)?;
                // Merged regions may lose the affine c*; the unmerged law proves that c*
                // never increases.
                if c.coefficient_increase.is_none() {
                    let cu = verify(u, &model, &p.u, dist.as_ref(), tol)?;
                    c.coefficient_increase = cu.coefficient_increase;
                    c.violations.extend(cu.violations);
                }
                Some(c)
            }
            _ => None,
        };
        Ok(ProblemLaw {
            kind: p.law.kind,
            outer,
            inner_gain: sets.inner_gain.clone(),
            intermediate,
            unmerged,
            explicit,
            certificate,
        })
    }
}

/// Vertex control (3.38) as an explicit PWA law: one simplex C_N^(j) per cone, u = K^(j) x.
fn explicit_vertex_law(vc: &VertexControl, tol: &crate::Tol) -> Result<PwaLaw, LawError> {
    let n = vc.set.dim();
    let m = vc.values[0].len();
    let mut regions = Vec::new();
    for (cone, gain) in vc.cones.iter().zip(&vc.gains) {
        let mut xs: Vec<nalgebra::DVector<f64>> = vec![nalgebra::DVector::zeros(n)];
        xs.extend(cone.iter().map(|&i| vc.vertices[i].clone()));
        let set = crate::pwa::simplex_polytope(&xs, tol).ok_or_else(|| {
            LawError::Unsupported("bug in icgen: a vertex-control simplex is flat".into())
        })?;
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
