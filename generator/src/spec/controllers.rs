//! `[inner]`, `[outer]` and `[law]`: controllers and the law, and which law needs what.

use nalgebra::DMatrix;

use super::check::{definite, shape, to_matrix};
use super::error::{dimension, invalid, missing, SpecError};
use super::problem::{InnerController, LawKind, LawSettings, OuterController, QpController};
use super::raw::{RawController, RawInner, RawLaw, RawLqr, RawOuter};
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

/// An m×n gain.
fn gain(key: &str, raw: &[Vec<f64>], nx: usize, nu: usize) -> Result<DMatrix<f64>, SpecError> {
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
                    "expected one of \"vertex\", \"interpolating-lp\", \"interpolating-two-level\", \"interpolating-qp\", \"mpc\"; found \"{other}\""
                ),
            ))
        }
    };
    if controllers > 0 && kind != LawKind::InterpolatingQp {
        return Err(invalid(
            "controller",
            format!(
                "[[controller]] tables are only used with law.kind = \"interpolating-qp\" \
                 (found \"{kind_str}\")"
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
        explicit: raw.explicit.unwrap_or(true),
        merge: raw.merge.unwrap_or(true),
    })
}
