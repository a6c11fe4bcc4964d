//! `[inner]`, `[outer]` and `[law]`: controllers and the law, and which law needs what.

use nalgebra::DMatrix;

use super::check::{definite, shape, to_matrix};
use super::error::{dimension, invalid, missing, SpecError};
use super::problem::{
    EllipsoidSettings, InnerController, IssSettings, LawKind, LawSettings, OuterController,
    QpController,
};
use super::raw::{RawController, RawInner, RawIss, RawLaw, RawLqr, RawOuter};
use super::MAX_HORIZON;
use crate::sets::MAX_SET_ITERATIONS;
use crate::Tol;

pub(crate) fn inner(
    raw: &RawInner,
    nx: usize,
    nu: usize,
    tol: &Tol,
) -> Result<InnerController, SpecError> {
    gain_or_lqr("inner", raw.gain.as_ref(), raw.lqr.as_ref(), nx, nu, tol)
}

/// Exactly one of `<key>.gain` and `<key>.lqr`.
fn gain_or_lqr(
    key: &str,
    gain_raw: Option<&Vec<Vec<f64>>>,
    lqr: Option<&RawLqr>,
    nx: usize,
    nu: usize,
    tol: &Tol,
) -> Result<InnerController, SpecError> {
    match (gain_raw, lqr) {
        (Some(_), Some(_)) => Err(invalid(
            key,
            "give either gain = [[...]] or lqr = { Q = ..., R = ... }, not both",
        )),
        (None, None) => Err(missing(
            key,
            "expected gain = [[...]] (an m×n matrix, u = K x) or lqr = { Q = [[...]], R = [[...]] }",
        )),
        (Some(k), None) => Ok(InnerController::Gain(gain(&format!("{key}.gain"), k, nx, nu)?)),
        (None, Some(lqr)) => {
            let (q, r) = weights(&format!("{key}.lqr"), lqr, nx, nu, tol)?;
            Ok(InnerController::Lqr { q, r })
        }
    }
}

/// `{ Q, R }`: Q n×n symmetric positive semidefinite, R m×m symmetric positive definite.
fn weights(
    key: &str,
    raw: &RawLqr,
    nx: usize,
    nu: usize,
    tol: &Tol,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SpecError> {
    let q = to_matrix(&format!("{key}.Q"), &raw.q)?;
    if q.nrows() != nx || q.ncols() != nx {
        return Err(dimension(
            format!("{key}.Q"),
            format!(
                "is {} but the state has {nx} components (from plant.A), so Q must be {nx}×{nx}",
                shape(&q)
            ),
        ));
    }
    let r = to_matrix(&format!("{key}.R"), &raw.r)?;
    if r.nrows() != nu || r.ncols() != nu {
        return Err(dimension(
            format!("{key}.R"),
            format!(
                "is {} but the input has {nu} components (from plant.B), so R must be {nu}×{nu}",
                shape(&r)
            ),
        ));
    }
    definite(&format!("{key}.Q"), &q, false, tol)?;
    definite(&format!("{key}.R"), &r, true, tol)?;
    Ok((q, r))
}

/// The `[[controller]]` tables: controllers 2..s of a QP interpolation. Keys are named
/// `controller[i]` with i counting the tables from 1.
pub(crate) fn qp_controllers(
    raw: &[RawController],
    nx: usize,
    nu: usize,
    tol: &Tol,
) -> Result<Vec<QpController>, SpecError> {
    raw.iter()
        .enumerate()
        .map(|(i, c)| {
            let key = format!("controller[{}]", i + 1);
            let gain = gain_or_lqr(&key, c.gain.as_ref(), c.lqr.as_ref(), nx, nu, tol)?;
            let saturated = c.saturated.unwrap_or(false);
            let auxiliary_gain = match (&c.auxiliary_gain, saturated) {
                (Some(_), false) => {
                    return Err(invalid(
                        format!("{key}.auxiliary_gain"),
                        "is only used with saturated = true (the H of Theorem 2.3 belongs to a saturated controller)",
                    ))
                }
                (Some(h), true) => Some(self::gain(&format!("{key}.auxiliary_gain"), h, nx, nu)?),
                (None, _) => None,
            };
            let (weight_q, weight_r) = match (&c.weights, &gain) {
                (Some(w), _) => weights(&format!("{key}.weights"), w, nx, nu, tol)?,
                (None, InnerController::Lqr { q, r }) => (q.clone(), r.clone()),
                (None, InnerController::Gain(_)) => {
                    (DMatrix::identity(nx, nx), DMatrix::identity(nu, nu))
                }
            };
            let lyapunov = c
                .lyapunov
                .as_ref()
                .map(|p| {
                    let lkey = format!("{key}.lyapunov");
                    let m = to_matrix(&lkey, p)?;
                    if m.nrows() != nx || m.ncols() != nx {
                        return Err(dimension(
                            &lkey,
                            format!(
                                "is {} but the state has {nx} components, so P must be {nx}×{nx}",
                                shape(&m)
                            ),
                        ));
                    }
                    definite(&lkey, &m, true, tol)?;
                    Ok(m)
                })
                .transpose()?;
            Ok(QpController {
                gain,
                saturated,
                auxiliary_gain,
                weight_q,
                weight_r,
                lyapunov,
            })
        })
        .collect()
}

/// `[law.iss]` of a QP interpolation between the linear controllers `controllers`
/// (2..s; `raw_controllers` their tables, to name the keys that the ISS cost replaces).
pub(crate) fn iss(
    raw: &RawIss,
    raw_controllers: &[RawController],
    controllers: &[QpController],
    nx: usize,
    nu: usize,
    tol: &Tol,
) -> Result<IssSettings, SpecError> {
    use crate::control::IssStructure;
    if let Some(i) = controllers.iter().position(|c| c.saturated) {
        let key = if i < raw_controllers.len() {
            format!("controller[{}].saturated", i + 1)
        } else {
            "outer.kind".to_string()
        };
        return Err(invalid(
            key,
            "the ISS cost of Sect. 5.5 ([law.iss]) is designed for linear controllers u = K_i x; \
             remove [law.iss] to interpolate with a saturated controller, or make every \
             controller linear",
        ));
    }
    for (i, c) in raw_controllers.iter().enumerate() {
        let key = format!("controller[{}]", i + 1);
        if c.weights.is_some() {
            return Err(invalid(
                format!("{key}.weights"),
                "is not used with [law.iss]: the ISS cost has one pair of weights for the whole \
                 loop (law.iss.Q and law.iss.R, (5.67)); remove it",
            ));
        }
        if c.lyapunov.is_some() {
            return Err(invalid(
                format!("{key}.lyapunov"),
                "is not used with [law.iss]: the ISS cost is one matrix P over [x, r_2 … r_s] \
                 (give it as law.iss.P, or law.iss.P11 and law.iss.Pss); remove it",
            ));
        }
    }
    let (q, r) = weights(
        "law.iss",
        &RawLqr {
            q: raw.q.clone(),
            r: raw.r.clone(),
        },
        nx,
        nu,
        tol,
    )?;
    let s = controllers.len() + 1;
    let square = |key: &str, m: &Vec<Vec<f64>>, size: usize, what: &str| {
        let m = to_matrix(key, m)?;
        if m.nrows() != size || m.ncols() != size {
            return Err(dimension(
                key,
                format!("is {} but {what}, so it must be {size}×{size}", shape(&m)),
            ));
        }
        definite(key, &m, true, tol)?;
        Ok(m)
    };
    let given = match (&raw.p, &raw.p11, &raw.pss) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(invalid(
                "law.iss.P",
                "give either the full P or its blocks P11 and Pss (5.78), not both",
            ))
        }
        (Some(p), None, None) => Some(square(
            "law.iss.P",
            p,
            s * nx,
            &format!("z = [x, r_2 … r_s] has {s}·{nx} components ({s} controllers)"),
        )?),
        (None, Some(p11), Some(pss)) => {
            let p11 = square("law.iss.P11", p11, nx, &format!("x has {nx} components"))?;
            let pss = square(
                "law.iss.Pss",
                pss,
                (s - 1) * nx,
                &format!("[r_2 … r_s] has {}·{nx} components", s - 1),
            )?;
            let mut p = DMatrix::zeros(s * nx, s * nx);
            p.view_mut((0, 0), (nx, nx)).copy_from(&p11);
            p.view_mut((nx, nx), ((s - 1) * nx, (s - 1) * nx))
                .copy_from(&pss);
            Some(p)
        }
        (None, Some(_), None) => {
            return Err(missing(
                "law.iss.Pss",
                "a given P11 needs its block Pss (the block of r_2 … r_s, (5.78))",
            ))
        }
        (None, None, Some(_)) => {
            return Err(missing(
                "law.iss.P11",
                "a given Pss needs its block P11 (the block of x, (5.78))",
            ))
        }
        (None, None, None) => None,
    };
    let structure = match (raw.structure.as_deref(), &given) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                "law.iss.structure",
                "is the structure of the P that (5.73) designs; a given P has its own: remove \
                 one of them",
            ))
        }
        (None | Some("block-diagonal"), _) => IssStructure::BlockDiagonal,
        (Some("full"), _) => IssStructure::Full,
        (Some(other), _) => {
            return Err(invalid(
                "law.iss.structure",
                format!("expected \"block-diagonal\" (5.78) or \"full\", found \"{other}\""),
            ))
        }
    };
    Ok(IssSettings {
        q,
        r,
        structure,
        given,
    })
}

/// An m×n gain.
pub(crate) fn gain(
    key: &str,
    raw: &[Vec<f64>],
    nx: usize,
    nu: usize,
) -> Result<DMatrix<f64>, SpecError> {
    let k = to_matrix(key, &raw.to_vec())?;
    if k.nrows() != nu || k.ncols() != nx {
        return Err(dimension(
            key,
            format!(
                "is {} but u has {nu} component{} (columns of plant.B) and x has {nx} (from plant.A), so the gain must be {nu}×{nx} (u = K x)",
                shape(&k),
                if nu == 1 { "" } else { "s" }
            ),
        ));
    }
    Ok(k)
}

fn horizon(key: &str, v: i64, min: usize, max: usize, why: &str) -> Result<usize, SpecError> {
    if v < min as i64 || v > max as i64 {
        return Err(invalid(
            key,
            format!("expected an integer with {min} <= value <= {max}{why}, found {v}"),
        ));
    }
    Ok(v as usize)
}

pub(crate) fn outer(raw: &RawOuter, nx: usize, nu: usize) -> Result<OuterController, SpecError> {
    match raw.kind.as_str() {
        "vertex" => {
            if raw.gain.is_some() {
                return Err(invalid(
                    "outer.gain",
                    "is only used with kind = \"saturated\"; vertex control takes its values from LPs at the vertices of C_N",
                ));
            }
            if raw.max_iterations.is_some() {
                return Err(invalid(
                    "outer.max_iterations",
                    "is only used with kind = \"saturated\" (it caps Procedure 2.4); for vertex control the horizon N sets the iterations of C_N",
                ));
            }
            let n = raw.horizon.ok_or_else(|| {
                missing(
                    "outer.horizon",
                    "kind = \"vertex\" needs horizon = N (the N of C_N, N >= 1)",
                )
            })?;
            Ok(OuterController::Vertex {
                horizon: horizon("outer.horizon", n, 1, MAX_HORIZON, "")?,
            })
        }
        "saturated" => {
            if raw.horizon.is_some() {
                return Err(invalid(
                    "outer.horizon",
                    "is only used with kind = \"vertex\"; a saturated controller's domain is its invariant set Ω_s",
                ));
            }
            let k = raw.gain.as_ref().ok_or_else(|| {
                missing(
                    "outer.gain",
                    "kind = \"saturated\" needs gain = [[...]] (m×n, u = sat(K_s x))",
                )
            })?;
            let max_iterations = raw
                .max_iterations
                .map(|n| {
                    horizon(
                        "outer.max_iterations",
                        n,
                        1,
                        MAX_SET_ITERATIONS,
                        " (the number of Procedure 2.4 steps)",
                    )
                })
                .transpose()?;
            Ok(OuterController::Saturated {
                gain: gain("outer.gain", k, nx, nu)?,
                max_iterations,
            })
        }
        other => Err(invalid(
            "outer.kind",
            format!("expected \"vertex\" or \"saturated\", found \"{other}\""),
        )),
    }
}

pub(crate) fn law(
    raw: &RawLaw,
    inner: &InnerController,
    outer: Option<&OuterController>,
    controllers: usize,
) -> Result<LawSettings, SpecError> {
    let kind_str = raw.kind.as_str();
    let needs_outer = |what: &str| {
        missing(
            "outer",
            format!("law.kind = \"{kind_str}\" needs an [outer] section with {what}"),
        )
    };
    let vertex_horizon = || {
        match outer {
        Some(OuterController::Vertex { horizon }) => Ok(*horizon),
        Some(OuterController::Saturated { .. }) => Err(invalid(
            "outer.kind",
            format!("law.kind = \"{kind_str}\" needs kind = \"vertex\" (with horizon = N), found \"saturated\""),
        )),
        None => Err(needs_outer("kind = \"vertex\" and horizon = N")),
    }
    };
    let kind = match kind_str {
        "vertex" => {
            vertex_horizon()?;
            LawKind::Vertex
        }
        "interpolating-lp" => {
            if outer.is_none() {
                return Err(needs_outer("kind = \"vertex\" (horizon = N) or kind = \"saturated\" (gain)"));
            }
            LawKind::InterpolatingLp
        }
        "interpolating-two-level" => {
            let n = vertex_horizon()?;
            let s = raw.intermediate_horizon.ok_or_else(|| {
                missing(
                    "law.intermediate_horizon",
                    format!("kind = \"interpolating-two-level\" needs intermediate_horizon = s, the index of the intermediate set C_s (1 <= s < outer.horizon = {n})"),
                )
            })?;
            if n < 2 {
                return Err(invalid(
                    "outer.horizon",
                    "two-level interpolation needs outer.horizon >= 2, so that an intermediate set C_s with 1 <= s < N exists",
                ));
            }
            LawKind::InterpolatingTwoLevel {
                intermediate_horizon: horizon(
                    "law.intermediate_horizon",
                    s,
                    1,
                    n - 1,
                    &format!(" (below outer.horizon = {n})"),
                )?,
            }
        }
        "interpolating-qp" => {
            match (outer, controllers) {
                (Some(OuterController::Vertex { .. }), _) => {
                    return Err(invalid(
                        "outer.kind",
                        "law.kind = \"interpolating-qp\" blends gains (Sect. 4.5, 4.6); give the \
                         other controllers as [[controller]] tables (or a saturated [outer]), or \
                         use law.kind = \"interpolating-lp\" with vertex control",
                    ))
                }
                (Some(OuterController::Saturated { .. }), n) if n > 0 => {
                    return Err(invalid(
                        "controller",
                        "give the controllers 2..s either as [[controller]] tables or as one \
                         saturated [outer], not both",
                    ))
                }
                (None, 0) => {
                    return Err(missing(
                        "controller",
                        "law.kind = \"interpolating-qp\" needs at least two controllers: \
                         [inner] (controller 1, the performance controller) and one or more \
                         [[controller]] tables with gain = [[...]] or lqr = { Q, R }",
                    ))
                }
                _ => {}
            }
            LawKind::InterpolatingQp
        }
        "interpolating-ellipsoids" => {
            if outer.is_some() {
                return Err(invalid(
                    "outer",
                    "law.kind = \"interpolating-ellipsoids\" interpolates between [inner] \
                     (controller 1) and the [[controller]] tables, each with its invariant \
                     ellipsoid; remove [outer] and give its gain as a [[controller]] table",
                ));
            }
            if controllers == 0 {
                return Err(missing(
                    "controller",
                    "law.kind = \"interpolating-ellipsoids\" needs at least two controllers: \
                     [inner] (controller 1, the performance controller) and one or more \
                     [[controller]] tables with gain = [[...]] or lqr = { Q, R }",
                ));
            }
            if raw.explicit == Some(true) {
                return Err(invalid(
                    "law.explicit",
                    "is true, but the interpolation over ellipsoids has no polyhedral explicit \
                     form (its cells are bounded by quadrics); set law.explicit = false or \
                     leave it out",
                ));
            }
            LawKind::InterpolatingEllipsoids
        }
        "mpc" => {
            let h = raw.horizon.ok_or_else(|| {
                missing("law.horizon", "kind = \"mpc\" needs horizon = N (the prediction horizon, N >= 1)")
            })?;
            if !matches!(inner, InnerController::Lqr { .. }) {
                return Err(invalid(
                    "inner",
                    "law.kind = \"mpc\" takes its stage cost from inner.lqr (Q, R) and its terminal set from the LQR gain; replace inner.gain by inner.lqr",
                ));
            }
            if outer.is_some() {
                return Err(invalid(
                    "outer",
                    "law.kind = \"mpc\" does not use an [outer] section (its domain is the \
                     feasible set of the MPC problem, its terminal set Ω_max of inner.lqr); \
                     remove [outer]",
                ));
            }
            LawKind::Mpc {
                horizon: horizon("law.horizon", h, 1, MAX_HORIZON, "")?,
                terminal: raw.terminal.unwrap_or(true),
            }
        }
        other => {
            return Err(invalid(
                "law.kind",
                format!(
                    "expected one of \"vertex\", \"interpolating-lp\", \"interpolating-two-level\", \"interpolating-qp\", \"interpolating-ellipsoids\", \"mpc\"; found \"{other}\""
                ),
            ))
        }
    };
    if controllers > 0
        && !matches!(
            kind,
            LawKind::InterpolatingQp | LawKind::InterpolatingEllipsoids
        )
    {
        return Err(invalid(
            "controller",
            format!(
                "[[controller]] tables are only used with law.kind = \"interpolating-qp\" \
                 or \"interpolating-ellipsoids\" (found \"{kind_str}\")"
            ),
        ));
    }
    if raw.horizon.is_some() && !matches!(kind, LawKind::Mpc { .. }) {
        return Err(invalid(
            "law.horizon",
            "is only used with kind = \"mpc\"; the horizon of C_N is outer.horizon",
        ));
    }
    if raw.terminal.is_some() && !matches!(kind, LawKind::Mpc { .. }) {
        return Err(invalid(
            "law.terminal",
            "is only used with kind = \"mpc\" (it switches the terminal cost and set of (3.24))",
        ));
    }
    if raw.intermediate_horizon.is_some() && !matches!(kind, LawKind::InterpolatingTwoLevel { .. })
    {
        return Err(invalid(
            "law.intermediate_horizon",
            "is only used with kind = \"interpolating-two-level\"",
        ));
    }
    Ok(LawSettings {
        kind,
        explicit: raw
            .explicit
            .unwrap_or(kind != LawKind::InterpolatingEllipsoids),
        merge: raw.merge.unwrap_or(true),
    })
}

/// The ellipsoid of each controller of an interpolation over ellipsoids (`[inner]`
/// first, then the `[[controller]]` tables), and the keys of other laws that it does
/// not use; for other laws, the check that no ellipsoid key is given.
pub(crate) fn ellipsoid_settings(
    kind: LawKind,
    raw_inner: &RawInner,
    raw_controllers: &[RawController],
    nx: usize,
    tol: &Tol,
) -> Result<Vec<EllipsoidSettings>, SpecError> {
    let keys = std::iter::once((
        "inner".to_string(),
        raw_inner.saturated,
        raw_inner.ellipsoid.as_ref(),
    ))
    .chain(raw_controllers.iter().enumerate().map(|(i, c)| {
        (
            format!("controller[{}]", i + 1),
            c.saturated,
            c.ellipsoid.as_ref(),
        )
    }));
    if kind != LawKind::InterpolatingEllipsoids {
        if raw_inner.saturated.is_some() {
            return Err(invalid(
                "inner.saturated",
                "is only used with law.kind = \"interpolating-ellipsoids\" (controller 1 of \
                 the other laws is linear, u = K x); remove it",
            ));
        }
        for (key, _, given) in keys {
            if given.is_some() {
                return Err(invalid(
                    format!("{key}.ellipsoid"),
                    "is only used with law.kind = \"interpolating-ellipsoids\" (the invariant \
                     ellipsoid E(P) of that controller); remove it",
                ));
            }
        }
        return Ok(Vec::new());
    }
    for (i, c) in raw_controllers.iter().enumerate() {
        let key = format!("controller[{}]", i + 1);
        for (name, given, why) in [
            ("weights", c.weights.is_some(), "the weights of the QP interpolation's decrease condition (4.60)"),
            ("lyapunov", c.lyapunov.is_some(), "the Lyapunov matrix of the QP interpolation; give the ellipsoid's P as ellipsoid = [[...]]"),
            ("auxiliary_gain", c.auxiliary_gain.is_some(), "the auxiliary gain H: icgen computes the H that makes E(P) contract the most, with the ellipsoid"),
        ] {
            if given {
                return Err(invalid(
                    format!("{key}.{name}"),
                    format!("is not used by law.kind = \"interpolating-ellipsoids\" ({why}); remove it"),
                ));
            }
        }
    }
    keys.map(|(key, saturated, given)| {
        let given = given
            .map(|p| {
                let ekey = format!("{key}.ellipsoid");
                let m = to_matrix(&ekey, p)?;
                if m.nrows() != nx || m.ncols() != nx {
                    return Err(dimension(
                        &ekey,
                        format!(
                            "is {} but the state has {nx} components, so P must be {nx}×{nx}",
                            shape(&m)
                        ),
                    ));
                }
                definite(&ekey, &m, true, tol)?;
                Ok(m)
            })
            .transpose()?;
        Ok(EllipsoidSettings {
            saturated: saturated.unwrap_or(false),
            given,
        })
    })
    .collect()
}
