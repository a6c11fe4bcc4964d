//! `[[ellipsoid]]`: the ellipsoidal designs of Ch. 2 that `icgen sets` reports.
//!
//! Everything that needs no LMI solve is checked here, naming the key: the design's
//! name, which keys it takes, shapes, finiteness, a given P symmetric positive
//! definite, gains that stabilise every model vertex, and a given P (with its gain, or
//! its auxiliary gain) that fails its invariance or containment conditions. What needs
//! the solver (an infeasible LMI, a given P of `sat(Kx)` without H) is reported by the
//! sets stage, naming the same keys.

use nalgebra::{DMatrix, DVector};

use super::check::{definite, finite, shape, to_matrix};
use super::controllers::gain;
use super::error::{dimension, invalid, missing, SpecError};
use super::problem::{EllipsoidDesign, EllipsoidDesignKind};
use super::raw::RawEllipsoidDesign;
use crate::model::{spectral_radius, ConstrainedSystem};
use crate::sets::ellipsoid::{contraction_factor, given_invariant_ellipsoid, given_saturated_pair};
use crate::sets::SetError;
use crate::tol::INVARIANCE_CHECK_REL;
use crate::Tol;

/// The default contraction rate of `design = "contractive"`: the strict LMI (2.30) by
/// the margin [`crate::tol::CONTRACTION_MARGIN`].
pub const DEFAULT_CONTRACTION_RATE: f64 = 1.0 - crate::tol::CONTRACTION_MARGIN;

/// Validates the `[[ellipsoid]]` tables (keys `ellipsoid[i]`, i from 1).
pub(crate) fn ellipsoid_designs(
    raw: &[RawEllipsoidDesign],
    system: &ConstrainedSystem,
    tol: &Tol,
) -> Result<Vec<EllipsoidDesign>, SpecError> {
    raw.iter()
        .enumerate()
        .map(|(i, r)| design(&format!("ellipsoid[{}]", i + 1), r, system, tol))
        .collect()
}

fn design(
    key: &str,
    r: &RawEllipsoidDesign,
    system: &ConstrainedSystem,
    tol: &Tol,
) -> Result<EllipsoidDesign, SpecError> {
    use EllipsoidDesignKind as D;
    let (nx, nu) = (system.nx(), system.nu());
    let kind = match r.design.as_str() {
        "invariant" => D::Invariant,
        "contractive" => D::Contractive,
        "saturated" => D::Saturated,
        "saturated-gain" => D::SaturatedGain,
        other => {
            return Err(invalid(
                format!("{key}.design"),
                format!(
                    "expected \"invariant\" (2.29), \"contractive\" (2.30), \"saturated\" \
                     (2.55) or \"saturated-gain\" (2.58), found \"{}\"",
                    super::error::quoted(other)
                ),
            ))
        }
    };
    let name = kind.as_str();
    if system.model().disturbance().is_some() {
        return Err(invalid(
            key,
            "the ellipsoidal designs of Ch. 2 are for plants without additive disturbance \
             (x+ = A(k)x + B(k)u); remove this [[ellipsoid]] table, or plant.D and \
             constraints.w",
        ));
    }
    let saturated = matches!(kind, D::Saturated | D::SaturatedGain);
    if saturated && system.u_box().is_none() {
        return Err(invalid(
            format!("{key}.design"),
            format!(
                "\"{name}\" is a design for u = sat(K x), which saturates each input \
                 channel, so it needs U as a box (constraints.u = {{ lower = [...], upper = \
                 [...] }})"
            ),
        ));
    }
    let k = match (&r.gain, kind) {
        (Some(_), D::SaturatedGain) => {
            return Err(invalid(
                format!("{key}.gain"),
                "is not used with design = \"saturated-gain\": (2.58) designs the gain K; \
                 remove it (give the first stage's E(P) as P and auxiliary_gain, or leave \
                 them out so that (2.29) designs them)",
            ))
        }
        (None, D::Saturated) => {
            return Err(missing(
                format!("{key}.gain"),
                "design = \"saturated\" needs gain = [[...]] (m×n, the K of u = sat(K x))",
            ))
        }
        (Some(g), _) => Some(gain(&format!("{key}.gain"), g, nx, nu)?),
        (None, _) => None,
    };
    let given_p =
        r.p.as_ref()
            .map(|p| {
                let pkey = format!("{key}.P");
                let m = to_matrix(&pkey, p)?;
                if m.nrows() != nx || m.ncols() != nx {
                    return Err(dimension(
                        &pkey,
                        format!(
                            "is {} but the state has {nx} components, so P must be {nx}×{nx}",
                            shape(&m)
                        ),
                    ));
                }
                definite(&pkey, &m, true, tol)?;
                Ok(m)
            })
            .transpose()?;
    let given_h = match (&r.auxiliary_gain, saturated) {
        (Some(_), false) => {
            return Err(invalid(
                format!("{key}.auxiliary_gain"),
                format!(
                    "is not used with design = \"{name}\" (the auxiliary gain H belongs to \
                     u = sat(K x): design = \"saturated\" or \"saturated-gain\"); remove it"
                ),
            ))
        }
        (Some(h), true) => Some(gain(&format!("{key}.auxiliary_gain"), h, nx, nu)?),
        (None, _) => None,
    };
    match (&given_p, &given_h, kind) {
        (None, Some(_), _) => {
            return Err(missing(
                format!("{key}.P"),
                "a given auxiliary_gain H belongs to a given ellipsoid E(P); give P = [[...]] \
                 too, or leave auxiliary_gain out so that icgen designs it",
            ))
        }
        (Some(_), None, D::SaturatedGain) => {
            return Err(missing(
                format!("{key}.auxiliary_gain"),
                "design = \"saturated-gain\" with a given P needs the first stage's auxiliary \
                 gain H (u = H x keeps E(P) invariant, (2.29)) as auxiliary_gain = [[...]]; or \
                 leave P out so that (2.29) designs both",
            ))
        }
        (Some(_), _, D::Invariant | D::Contractive) if k.is_none() => {
            return Err(missing(
                format!("{key}.gain"),
                format!(
                    "a given P is checked for u = K x, so design = \"{name}\" with P needs \
                     gain = [[...]]; or leave P out so that icgen designs P and K"
                ),
            ))
        }
        _ => {}
    }
    let rate = match (r.contraction_rate, kind) {
        (Some(_), k) if k != D::Contractive => {
            return Err(invalid(
                format!("{key}.contraction_rate"),
                format!(
                    "is only used with design = \"contractive\" (2.30); design = \"{name}\" \
                     does not take it: remove it"
                ),
            ))
        }
        (Some(l), _) => {
            finite(&format!("{key}.contraction_rate"), l)?;
            if !(l > 0.0 && l < 1.0) {
                return Err(invalid(
                    format!("{key}.contraction_rate"),
                    format!(
                        "expected a number with 0 < λ < 1 (every closed-loop vertex maps \
                         E(P) into λ·E(P)), found {}",
                        super::error::num(l)
                    ),
                ));
            }
            l
        }
        (None, D::Contractive) => DEFAULT_CONTRACTION_RATE,
        (None, _) => 1.0,
    };
    let trace_weight = match &r.trace_weight {
        None => DVector::from_element(nx, 1.0),
        Some(_) if given_p.is_some() => {
            return Err(invalid(
                format!("{key}.trace_weight"),
                "weighs the objective of a designed P; with a given P nothing is maximised \
                 over P: remove one of them",
            ))
        }
        Some(w) => {
            let wkey = format!("{key}.trace_weight");
            if w.len() != nx {
                return Err(dimension(
                    &wkey,
                    format!(
                        "has {} numbers but the state has {nx} components; give one positive \
                         weight per state",
                        w.len()
                    ),
                ));
            }
            for (i, v) in w.iter().enumerate() {
                finite(&format!("{wkey}[{i}]"), *v)?;
                if *v <= 0.0 {
                    return Err(invalid(
                        format!("{wkey}[{i}]"),
                        format!(
                            "expected a positive weight (the objective is Σ w_i P_ii), found {}",
                            super::error::num(*v)
                        ),
                    ));
                }
            }
            DVector::from_column_slice(w)
        }
    };
    // Near the origin sat(K x) = K x, so every design needs A_j + B_j K stable (and
    // below the rate for a contractive one); the same for a given H.
    for (gkey, g) in [("gain", &k), ("auxiliary_gain", &given_h)] {
        let Some(g) = g else { continue };
        let bound = if kind == D::Contractive { rate } else { 1.0 };
        for (j, v) in system.model().vertices().iter().enumerate() {
            let radius = spectral_radius(&(&v.a + &v.b * g));
            if radius.is_nan() || radius > bound * (1.0 + INVARIANCE_CHECK_REL) {
                return Err(invalid(
                    format!("{key}.{gkey}"),
                    format!(
                        "does not stabilise model vertex {j}: A_{j} + B_{j} K has spectral \
                         radius {radius:.6}, {}, so no ellipsoid around the origin is {}; \
                         choose a stabilising gain{}",
                        if kind == D::Contractive {
                            format!("which must be below the contraction rate {rate}")
                        } else {
                            "which must be at most 1".to_string()
                        },
                        if kind == D::Contractive {
                            "contractive"
                        } else {
                            "invariant"
                        },
                        if matches!(kind, D::Invariant | D::Contractive) {
                            " (or leave gain out so that the LMI designs one)"
                        } else {
                            ""
                        }
                    ),
                ));
            }
        }
    }
    if let Some(p) = &given_p {
        check_given(key, kind, system, k.as_ref(), p, given_h.as_ref(), rate)?;
    }
    Ok(EllipsoidDesign {
        kind,
        gain: k,
        given_p,
        given_h,
        rate,
        trace_weight,
    })
}

/// The checks of a given P that need no LMI solve.
fn check_given(
    key: &str,
    kind: EllipsoidDesignKind,
    system: &ConstrainedSystem,
    k: Option<&DMatrix<f64>>,
    p: &DMatrix<f64>,
    h: Option<&DMatrix<f64>>,
    rate: f64,
) -> Result<(), SpecError> {
    use EllipsoidDesignKind as D;
    let pkey = format!("{key}.P");
    let refused = |e: SetError| {
        let detail = match e {
            SetError::GivenEllipsoid { detail, .. } => detail,
            e => e.to_string(),
        };
        invalid(&pkey, detail)
    };
    match (kind, k, h) {
        (D::Invariant | D::Contractive, Some(k), _) => {
            given_invariant_ellipsoid(system, k, p, &pkey).map_err(refused)?;
            if kind == D::Contractive {
                let loops: Vec<DMatrix<f64>> = system
                    .model()
                    .vertices()
                    .iter()
                    .map(|v| &v.a + &v.b * k)
                    .collect();
                let f = contraction_factor(p, &loops).unwrap_or(f64::NAN);
                if f.is_nan() || f > rate * (1.0 + INVARIANCE_CHECK_REL) {
                    return Err(invalid(
                        &pkey,
                        format!(
                            "E(P) is invariant for u = K x but not contractive at the rate \
                             {rate}: the worst closed-loop vertex maps E(P) into {f:.6}·E(P) \
                             (2.30); give another P, a larger contraction_rate, or leave P out \
                             so that icgen designs it"
                        ),
                    ));
                }
            }
        }
        (D::Saturated, Some(k), Some(h)) => {
            given_saturated_pair(system, k, p, h, &pkey).map_err(refused)?;
        }
        (D::SaturatedGain, None, Some(h)) => {
            // The first stage: u = H x keeps E(P) invariant and admissible (2.29).
            given_invariant_ellipsoid(system, h, p, &pkey).map_err(|e| {
                let detail = match e {
                    SetError::GivenEllipsoid { detail, .. } => detail,
                    e => e.to_string(),
                };
                invalid(
                    &pkey,
                    format!(
                        "is not a first stage of (2.58) with auxiliary_gain H: {detail} (with \
                         K = H)"
                    ),
                )
            })?;
        }
        // A saturated P without H: its H comes from an LMI, in the sets stage.
        _ => {}
    }
    Ok(())
}
