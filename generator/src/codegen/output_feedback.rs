//! Output feedback in the emitted code: for a plant given as an input–output model, a
//! step function that takes the newest measured output y(k), builds the realisation's
//! state `x = T z` from it and the history it keeps (y(k−1), …, u(k−1), …, in a
//! caller-owned struct), evaluates the law, and records the input it returns.

use serde::Serialize;

use super::CodegenError;
use crate::model::{Realisation, RealisationKind};
use crate::spec::{Problem, Real};

/// The output-feedback part of an emission: sizes and the table T.
#[derive(Clone, Debug, Serialize)]
pub struct OutputFeedback {
    /// Outputs p.
    pub ny: usize,
    /// Past outputs and past inputs kept: s − 1.
    pub past: usize,
    /// Length of the history vector z: s·p + (s − 1)·m.
    pub nz: usize,
    /// `x = T z`, nx rows of nz entries; the columns are y(k), y(k−1), …, y(k−s+1),
    /// u(k−1), …, u(k−s+1).
    pub t: Vec<Vec<f64>>,
    /// `"nominal"` or `"robust"`.
    pub kind: &'static str,
    /// Whether the law's eval takes a solver workspace (implicit laws).
    pub workspace: bool,
}

impl OutputFeedback {
    /// The output-feedback part of `p`'s emission (`None` for a state-space plant).
    pub fn of(p: &Problem, workspace: bool) -> Result<Option<OutputFeedback>, CodegenError> {
        let Some(r) = &p.realisation else {
            return Ok(None);
        };
        let t: Vec<Vec<f64>> = (0..r.t.nrows())
            .map(|i| r.t.row(i).iter().copied().collect())
            .collect();
        for (i, row) in t.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                let overflows = p.codegen.real == Real::Float && !(v as f32).is_finite();
                if !v.is_finite() || overflows {
                    return Err(CodegenError::NotRepresentable {
                        table: "output_feedback_t".into(),
                        index: format!("{i}][{j}"),
                        value: v,
                        real: p.codegen.real.as_str(),
                        hint: "a coefficient of the input-output model does not fit the real type; use codegen.real = \"double\" or rescale the model",
                    });
                }
            }
        }
        Ok(Some(OutputFeedback {
            ny: r.io.ny(),
            past: r.io.order() - 1,
            nz: r.io.history_len(),
            t,
            kind: r.kind.as_str(),
            workspace,
        }))
    }

    /// Bytes of the table T.
    pub fn table_bytes(&self, real: Real) -> usize {
        let per = match real {
            Real::Double => 8,
            Real::Float => 4,
        };
        per * self.t.len() * self.nz
    }

    /// The state `T z` exactly as the emitted step functions compute it: each entry
    /// summed from 0 in column order, in `real`.
    pub fn state(&self, z: &[f64], real: Real) -> Vec<f64> {
        self.t
            .iter()
            .map(|row| match real {
                Real::Double => row.iter().zip(z).fold(0.0, |s, (t, z)| s + t * z),
                Real::Float => row
                    .iter()
                    .zip(z)
                    .fold(0.0f32, |s, (&t, &z)| s + (t as f32) * (z as f32))
                    as f64,
            })
            .collect()
    }
}

/// The banner's account of the realisation and of the step function.
pub(super) fn banner_lines(r: &Realisation, prefix: &str, s: &mut Vec<String>) {
    let io = &r.io;
    s.push(format!(
        "  Input-output model y(k+1) + E_1 y(k) + ... + E_s y(k-s+1) = N_1 u(k) + ... + N_s u(k-s+1){}, s = {}, {} coefficient set(s) (any convex combination):",
        if io.disturbance().is_some() { " + D_y w(k)" } else { "" },
        io.order(),
        io.vertices().len()
    ));
    for (j, c) in io.vertices().iter().enumerate() {
        let list = |ms: &[nalgebra::DMatrix<f64>]| {
            ms.iter()
                .map(super::banner::matrix)
                .collect::<Vec<_>>()
                .join(", ")
        };
        s.push(format!(
            "    set {}: E = {}; N = {}",
            j + 1,
            list(&c.e),
            list(&c.n)
        ));
    }
    if let Some(d) = io.disturbance() {
        s.push(format!("    D_y = {}", super::banner::matrix(d)));
    }
    s.push(format!(
        "  {} realisation ({}); the state is x = T z with z = [{}]:",
        r.kind.as_str(),
        match r.kind {
            RealisationKind::Nominal => "(6.4)-(6.6) of the book, exact for the coefficients above",
            RealisationKind::Robust =>
                "(6.12)-(6.14) of the book, x = z, for every coefficient set in their hull",
        },
        r.history_labels().join("; ")
    ));
    s.push(format!("  T = {}", super::banner::matrix(&r.t)));
    s.push(format!(
        "  {prefix}_step(h, y, u) takes the measured y(k), builds x from it and the history h, evaluates the law and records u in h."
    ));
}
