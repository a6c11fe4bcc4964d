//! The operating point in the emitted code: with `[operating_point]` in law.toml every
//! emitted law gets a second entry point in absolute signals, `<prefix>_eval_absolute`
//! (Rust: `eval_absolute`), that subtracts x_eq, evaluates the law in deviations as
//! `<prefix>_eval` does, and adds u_eq. The status is the law's; a NaN state gives the
//! safe input plus u_eq (with the default safe input, u_eq: hold the operating input).

use serde::Serialize;

use super::CodegenError;
use crate::spec::{Problem, Real};

/// The operating-point part of an emission, in the file's units.
#[derive(Clone, Debug, Serialize)]
pub struct OperatingPointEmission {
    /// x_eq.
    pub x: Vec<f64>,
    /// u_eq.
    pub u: Vec<f64>,
    /// The absolute box U (`u_eq` plus the deviation bounds) when U is a box: the
    /// absolute input is clamped into it, so the addition of u_eq cannot round it out.
    pub u_box: Option<(Vec<f64>, Vec<f64>)>,
    /// Whether the law's eval takes a solver workspace (implicit laws).
    pub workspace: bool,
}

impl OperatingPointEmission {
    /// The operating-point part of `p`'s emission (`None` without `[operating_point]`).
    pub fn of(p: &Problem, workspace: bool) -> Result<Option<Self>, CodegenError> {
        let Some(op) = &p.operating_point else {
            return Ok(None);
        };
        let x: Vec<f64> = op.x.iter().copied().collect();
        let u: Vec<f64> = op.u.iter().copied().collect();
        for (table, values) in [("operating_point_x", &x), ("operating_point_u", &u)] {
            for (i, &v) in values.iter().enumerate() {
                if p.codegen.real == Real::Float && !(v as f32).is_finite() {
                    return Err(CodegenError::NotRepresentable {
                        table: table.into(),
                        index: i.to_string(),
                        value: v,
                        real: p.codegen.real.as_str(),
                        hint: "the operating point does not fit the real type; use codegen.real = \"double\"",
                    });
                }
            }
        }
        let u_box = p.system.u_box().map(|b| {
            (
                b.lower.iter().zip(&u).map(|(l, e)| l + e).collect(),
                b.upper.iter().zip(&u).map(|(h, e)| h + e).collect(),
            )
        });
        Ok(Some(OperatingPointEmission {
            x,
            u,
            u_box,
            workspace,
        }))
    }
}
