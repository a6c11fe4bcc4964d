//! The `[[ellipsoid]]` designs of law.toml: the LMIs of Sects. 2.3.3 and 2.4.3 ((2.29),
//! (2.30), (2.55), (2.58)) solved with the sets, for `icgen sets`.
//!
//! Each design is solved in the normalised units of the sets ([`ProblemSets::units`]),
//! where the LMIs are well conditioned, with the objective of law.toml's units: trace P
//! (or `Σ w_i P_ii`) of the file's P is `Σ w_i s_i² P̃_ii` of the normalised `P̃`
//! ([`crate::spec::EllipsoidDesign`]'s rescaling), and log det differs by a constant,
//! so the optimum and its log-det tie-break are those of the file's units. The results
//! are reported in the units of law.toml, and the figures (trace, log det, the LMI
//! margin, the contraction factor) are computed there.
//!
//! [`ProblemSets::units`]: super::ProblemSets::units

use nalgebra::DMatrix;
use serde::Serialize;

use super::design::rows_of;
use super::ellipsoid::{
    contraction_factor, given_invariant_ellipsoid, given_saturated_ellipsoid, given_saturated_pair,
    invariant_ellipsoid_rate_margin, saturated_ellipsoid_margin, saturated_gain,
    saturated_gain_margin, saturated_loops, weighted_invariant_ellipsoid,
    weighted_saturated_ellipsoid,
};
use super::SetError;
use crate::model::{ConstrainedSystem, Rescale, Scaling};
use crate::spec::{EllipsoidDesign, EllipsoidDesignKind, Problem};

/// The result of one `[[ellipsoid]]` design, in the units of law.toml.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct DesignedEllipsoid {
    /// The law.toml key of the table, `ellipsoid[i]` (i from 1).
    pub key: String,
    /// The design.
    pub kind: EllipsoidDesignKind,
    /// P of `E(P) = {x : xᵀP⁻¹x <= 1}` (n×n): designed, or the given one.
    pub p: DMatrix<f64>,
    /// `Y = K P` (`invariant`, `contractive`) or `Y = H P` (`saturated`,
    /// `saturated-gain`).
    pub y: DMatrix<f64>,
    /// K: of `u = K x` (given or `Y P⁻¹`), of `u = sat(K x)` (given, `saturated`), or
    /// designed by (2.58) (`saturated-gain`).
    pub gain: DMatrix<f64>,
    /// K was given in law.toml (`gain`), rather than designed (`Y P⁻¹` or (2.58)).
    pub gain_given: bool,
    /// The auxiliary gain H of `u = sat(K x)` (`saturated`: `Y P⁻¹` or given;
    /// `saturated-gain`: the first stage's).
    pub auxiliary_gain: Option<DMatrix<f64>>,
    /// P (and for `saturated-gain`, the first stage's P and H) was given, not designed.
    pub given: bool,
    /// trace P.
    pub trace: f64,
    /// The objective `Σ w_i P_ii` that the design maximised (trace P with unit weights).
    pub objective: f64,
    /// ln det P (the tie-break objective between optima of equal trace).
    pub log_det: f64,
    /// Whether the log-det tie-break selected P (`false`: given P, or the stage-1 point
    /// when stage 2 failed numerically).
    pub tie_break: bool,
    /// The contraction rate asked for (1 for invariance).
    pub rate: f64,
    /// The factor by which the worst closed-loop vertex maps E(P) into itself,
    /// `max ‖P^(-1/2) A_c P^(1/2)‖` (`u = K x`; for `sat(K x)` over the saturation
    /// patterns with H): at most 1 invariant, below 1 contractive.
    pub contraction: f64,
    /// `saturated-gain`: the g of (2.58), E(P) contracts by `1 - g` under (2.56).
    pub g: Option<f64>,
    /// The smallest eigenvalue of the design's LMIs at the result, in the units of
    /// law.toml (>= 0 up to rounding: the result satisfies its LMIs).
    pub margin: f64,
}

impl DesignedEllipsoid {
    /// The JSON object of `icgen sets --json` (`sets.designs`, matrices as rows).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "key": self.key,
            "design": self.kind.as_str(),
            "equation": self.kind.equation(),
            "P": rows_of(&self.p),
            "Y": rows_of(&self.y),
            "gain": rows_of(&self.gain),
            "gain_given": self.gain_given,
            "auxiliary_gain": self.auxiliary_gain.as_ref().map(rows_of),
            "given": self.given,
            "trace": self.trace,
            "objective": self.objective,
            "log_det": self.log_det,
            "tie_break": self.tie_break,
            "rate": self.rate,
            "contraction": self.contraction,
            "g": self.g,
            "margin": self.margin,
        })
    }
}

impl Rescale for DesignedEllipsoid {
    /// The matrices in the units `s`; the figures stay those of law.toml's units.
    fn rescale(&self, s: &Scaling) -> Self {
        DesignedEllipsoid {
            p: s.state_shape(&self.p),
            y: s.gain_times_shape(&self.y),
            gain: s.gain(&self.gain),
            auxiliary_gain: self.auxiliary_gain.as_ref().map(|h| s.gain(h)),
            ..self.clone()
        }
    }
}

/// The designs of `p` (law.toml's units), solved in the units `units`. A design whose
/// SDP stops for numerical reasons there is solved again in the units of
/// [`Problem::scaling`] and then in law.toml's own (the same objective in each), and the
/// first answer that is not a numerical failure stands: the interior-point method can
/// stall on an infeasible problem in one scaling and prove it infeasible in another.
pub fn design_ellipsoids(p: &Problem, units: &Scaling) -> Result<Vec<DesignedEllipsoid>, SetError> {
    if p.ellipsoid_designs.is_empty() {
        return Ok(Vec::new());
    }
    let identity = Scaling::identity(p.nx(), p.nu(), p.nw());
    let mut tries: Vec<&Scaling> = vec![units];
    for s in [&p.scaling, &identity] {
        if !tries.contains(&s) {
            tries.push(s);
        }
    }
    let problems: Vec<Problem> = tries.iter().map(|s| p.rescale(s)).collect();
    (0..p.ellipsoid_designs.len())
        .map(|i| {
            let key = format!("ellipsoid[{}]", i + 1);
            let mut last = None;
            for (s, q) in tries.iter().zip(&problems) {
                match solve(&key, &q.ellipsoid_designs[i], &q.system, &q.tol) {
                    Err(e @ SetError::Solver { .. }) => last = Some(e),
                    Err(e) => return Err(e),
                    Ok(r) => {
                        let r = r.rescale(&s.inverse());
                        return Ok(figures(r, &p.ellipsoid_designs[i], &p.system));
                    }
                }
            }
            Err(last.unwrap_or_else(|| internal(&key)))
        })
        .collect()
}

/// The matrices of a design; the figures are filled in by [`figures`].
fn solve(
    key: &str,
    d: &EllipsoidDesign,
    sys: &ConstrainedSystem,
    tol: &crate::Tol,
) -> Result<DesignedEllipsoid, SetError> {
    use EllipsoidDesignKind as D;
    let named = |e: SetError| match e {
        SetError::NoInvariantEllipsoid(detail) => SetError::InfeasibleDesign {
            key: key.to_string(),
            detail,
        },
        SetError::Solver { context, source } => SetError::Solver {
            context: format!("{key} {context}"),
            source,
        },
        e => e,
    };
    let pkey = format!("{key}.P");
    let weight = Some(&d.trace_weight);
    let result = |p, y, gain, auxiliary_gain, given, tie_break| DesignedEllipsoid {
        key: key.to_string(),
        kind: d.kind,
        p,
        y,
        gain,
        gain_given: d.gain.is_some(),
        auxiliary_gain,
        given,
        trace: f64::NAN,
        objective: f64::NAN,
        log_det: f64::NAN,
        tie_break,
        rate: d.rate,
        contraction: f64::NAN,
        g: None,
        margin: f64::NAN,
    };
    Ok(match (d.kind, &d.given_p) {
        (D::Invariant | D::Contractive, None) => {
            let l = weighted_invariant_ellipsoid(sys, d.gain.as_ref(), d.rate, weight, tol)
                .map_err(named)?;
            result(l.p, l.y, l.k, None, false, l.tie_break)
        }
        (D::Invariant | D::Contractive, Some(given)) => {
            let k = d.gain.as_ref().ok_or_else(|| internal(key))?;
            let l = given_invariant_ellipsoid(sys, k, given, &pkey)?;
            result(l.p, l.y, l.k, None, true, false)
        }
        (D::Saturated, given) => {
            let k = d.gain.as_ref().ok_or_else(|| internal(key))?;
            let s = match (given, &d.given_h) {
                (None, _) => weighted_saturated_ellipsoid(sys, k, weight, tol).map_err(named)?,
                (Some(p), Some(h)) => given_saturated_pair(sys, k, p, h, &pkey)?,
                (Some(p), None) => given_saturated_ellipsoid(sys, k, p, &pkey, tol)?.0,
            };
            let given = given.is_some();
            result(s.p, s.y, s.k, Some(s.h), given, s.tie_break)
        }
        (D::SaturatedGain, given) => {
            let (p, h, tie_break) = match (given, &d.given_h) {
                (Some(p), Some(h)) => {
                    let l = given_invariant_ellipsoid(sys, h, p, &pkey)?;
                    (l.p, l.k, false)
                }
                (None, _) => {
                    let l =
                        weighted_invariant_ellipsoid(sys, None, 1.0, weight, tol).map_err(named)?;
                    (l.p, l.k, l.tie_break)
                }
                (Some(_), None) => return Err(internal(key)),
            };
            let s = saturated_gain(sys.model(), &p, &h, tol).map_err(named)?;
            let mut r = result(p.clone(), &h * &p, s.k, Some(h), given.is_some(), tie_break);
            r.g = Some(s.g);
            r
        }
    })
}

/// trace, objective, log det, contraction factor and LMI margin of `r` in the units of
/// `sys` (law.toml's).
fn figures(
    mut r: DesignedEllipsoid,
    d: &EllipsoidDesign,
    sys: &ConstrainedSystem,
) -> DesignedEllipsoid {
    use EllipsoidDesignKind as D;
    let p = &r.p;
    r.trace = p.trace();
    r.objective = (0..p.nrows()).map(|i| d.trace_weight[i] * p[(i, i)]).sum();
    r.log_det = p
        .clone()
        .cholesky()
        .map_or(f64::NAN, |c| 2.0 * c.l().diagonal().map(f64::ln).sum());
    let model = sys.model().vertices();
    let linear =
        |k: &DMatrix<f64>| -> Vec<DMatrix<f64>> { model.iter().map(|v| &v.a + &v.b * k).collect() };
    let loops = match (&r.auxiliary_gain, d.kind) {
        (Some(h), D::Saturated | D::SaturatedGain) => saturated_loops(model, &r.gain, h),
        _ => linear(&r.gain),
    };
    r.contraction = contraction_factor(p, &loops).unwrap_or(f64::NAN);
    r.margin = match d.kind {
        D::Invariant | D::Contractive => {
            invariant_ellipsoid_rate_margin(sys, d.gain.as_ref(), r.rate, p, &r.y)
        }
        D::Saturated => saturated_ellipsoid_margin(sys, &r.gain, p, &r.y).unwrap_or(f64::NAN),
        D::SaturatedGain => {
            let h = r.auxiliary_gain.as_ref();
            match (h, r.g) {
                (Some(h), Some(g)) => {
                    saturated_gain_margin(sys.model(), p, h, &r.gain, g).unwrap_or(f64::NAN)
                }
                _ => f64::NAN,
            }
        }
    };
    r
}

fn internal(key: &str) -> SetError {
    SetError::BadInput {
        context: key.to_string(),
        detail: "bug in icgen: the spec stage let through a design without the keys it needs"
            .into(),
    }
}
