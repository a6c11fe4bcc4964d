//! `[operating_point]`: the equilibrium (x_eq, u_eq) the plant runs at.
//!
//! With an operating point the file's constraints (`constraints.x`, `.u`, `.y`) and
//! `codegen.safe_input` are absolute values, as an engineer reads them off a data sheet,
//! and everything icgen computes is in deviations x − x_eq, u − u_eq (the book's
//! setting: the origin is the equilibrium, inside every constraint set). So validation
//! shifts those sets by the point before anything else sees them, and the point itself
//! travels to the stages that talk in absolute signals: `icgen simulate` (x0 and the
//! trajectory) and the emitted `<prefix>_eval_absolute` entry points. W is not shifted:
//! the disturbance is an additive deviation at any operating point.

use nalgebra::DVector;
use serde::Serialize;

use super::check::to_vector;
use super::error::{assumption, invalid, num, SpecError};
use super::raw::{RawOperatingPoint, RawSet};
use crate::model::ModelVertex;

/// What the plant matrices act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum OperatingModel {
    /// A and B describe deviations from the point (a linearisation): nothing to check
    /// about the dynamics.
    Deviation,
    /// A and B act on the absolute signals, so the point must be an equilibrium of every
    /// model vertex (then the deviations obey the same A and B).
    Absolute,
}

/// A validated operating point, in the file's units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OperatingPoint {
    /// x_eq.
    pub x: DVector<f64>,
    /// u_eq.
    pub u: DVector<f64>,
    /// What the plant matrices act on.
    pub model: OperatingModel,
}

impl OperatingPoint {
    /// x − x_eq.
    pub fn state_deviation(&self, x: &DVector<f64>) -> DVector<f64> {
        x - &self.x
    }

    /// x̃ + x_eq.
    pub fn absolute_state(&self, dx: &DVector<f64>) -> DVector<f64> {
        dx + &self.x
    }

    /// ũ + u_eq.
    pub fn absolute_input(&self, du: &DVector<f64>) -> DVector<f64> {
        du + &self.u
    }
}

/// Relative size of the equilibrium residual `A_i x + B_i u − x`, per state against the
/// size `|A_i||x| + |B_i||u| + |x|` of that state's terms, that `model = "absolute"`
/// accepts: rounding of a point computed elsewhere to about nine digits.
const EQUILIBRIUM_TOL: f64 = 1e-9;

/// `[operating_point]` checked against the plant: sizes, finiteness, the model form and,
/// for `model = "absolute"`, the equilibrium at every model vertex. `io` says whether the
/// plant is an input–output model (refused: its state is built from past outputs).
pub(crate) fn operating_point(
    raw: &RawOperatingPoint,
    nx: usize,
    nu: usize,
    vertices: &[ModelVertex],
    io: bool,
) -> Result<OperatingPoint, SpecError> {
    if io {
        return Err(invalid(
            "operating_point",
            "is not available for an input-output plant ([[plant.io]]): its state is made of \
             past outputs and inputs, so write constraints.y and constraints.u as deviations from \
             the operating point and remove [operating_point]",
        ));
    }
    let x = to_vector("operating_point.x", &raw.x, nx, "the state dimension")?;
    let u = to_vector("operating_point.u", &raw.u, nu, "the input dimension")?;
    let model = match raw.model.as_deref() {
        None | Some("deviation") => OperatingModel::Deviation,
        Some("absolute") => OperatingModel::Absolute,
        Some(other) => {
            return Err(invalid(
                "operating_point.model",
                format!(
                    "expected \"deviation\" (A and B act on x - x_eq, u - u_eq) or \"absolute\" \
                     (A and B act on x and u), found \"{}\"",
                    super::error::quoted(other)
                ),
            ))
        }
    };
    if model == OperatingModel::Absolute {
        for (i, v) in vertices.iter().enumerate() {
            let ax = &v.a * &x;
            let bu = &v.b * &u;
            let residual = &ax + &bu - &x;
            // Per state, relative to the size of that state's own terms, so that the
            // check reads the same in any units (a state in mm and another in km).
            let size = (v.a.abs() * x.abs()) + (v.b.abs() * u.abs()) + x.abs();
            // A NaN residual fails too.
            let balanced = residual
                .iter()
                .zip(size.iter())
                .all(|(r, s)| r.abs() <= EQUILIBRIUM_TOL * s);
            if !balanced {
                return Err(assumption(
                    "operating_point",
                    format!(
                        "(x, u) is not an equilibrium of model vertex {}: A_{0} x + B_{0} u - x = [{}] \
                         (model = \"absolute\" needs x = A_i x + B_i u at every vertex); correct the \
                         point, or use model = \"deviation\" when A and B describe deviations from it",
                        i + 1,
                        residual.iter().map(|r| num(*r)).collect::<Vec<_>>().join(", ")
                    ),
                ));
            }
        }
    }
    Ok(OperatingPoint { x, u, model })
}

/// The constraint set `raw` (absolute values) as a set of deviations from `point`:
/// bounds minus the point, `g − F point`. First checks that the point lies strictly
/// inside, with a message in absolute values. A set whose sizes do not match the point
/// is returned unchanged, for the set's own check to name the wrong size.
pub(crate) fn deviation_set(
    key: &str,
    raw: &RawSet,
    point: &DVector<f64>,
    point_key: &str,
) -> Result<RawSet, SpecError> {
    let n = point.len();
    let mut out = raw.clone();
    if let (Some(lo), Some(hi)) = (&raw.lower, &raw.upper) {
        if lo.len() == n && hi.len() == n {
            for i in 0..n {
                let inside = lo[i] < point[i] && point[i] < hi[i];
                if !inside {
                    return Err(assumption(
                        key,
                        format!(
                            "the operating point must lie in the interior of every constraint set, so \
                             lower[{i}] < {point_key}[{i}] < upper[{i}] is needed; found lower[{i}] = {}, \
                             {point_key}[{i}] = {}, upper[{i}] = {}",
                            num(lo[i]),
                            num(point[i]),
                            num(hi[i])
                        ),
                    ));
                }
            }
            out.lower = Some(lo.iter().zip(point.iter()).map(|(l, p)| l - p).collect());
            out.upper = Some(hi.iter().zip(point.iter()).map(|(h, p)| h - p).collect());
        }
    }
    if let (Some(f), Some(g)) = (&raw.f, &raw.g) {
        if f.len() == g.len() && f.iter().all(|row| row.len() == n) {
            let mut shifted = Vec::with_capacity(g.len());
            for (i, (row, gi)) in f.iter().zip(g).enumerate() {
                let fp: f64 = row.iter().zip(point.iter()).map(|(a, p)| a * p).sum();
                let inside = fp < *gi;
                if !inside {
                    return Err(assumption(
                        key,
                        format!(
                            "the operating point must lie in the interior of every constraint set, but \
                             row {i} gives F[{i}]·{point_key} = {} against g[{i}] = {}",
                            num(fp),
                            num(*gi)
                        ),
                    ));
                }
                shifted.push(gi - fp);
            }
            out.g = Some(shifted);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn vertex(a: &[f64], b: &[f64]) -> ModelVertex {
        ModelVertex {
            a: DMatrix::from_row_slice(2, 2, a),
            b: DMatrix::from_row_slice(2, 1, b),
        }
    }

    #[test]
    fn absolute_models_need_an_equilibrium_at_every_vertex() {
        // x+ = A x + B u with A = [[0.5, 0], [0, 0.5]], B = [1, 1]: x = 2u is an equilibrium.
        let good = vertex(&[0.5, 0.0, 0.0, 0.5], &[1.0, 1.0]);
        let other = vertex(&[0.5, 0.0, 0.0, 0.25], &[1.0, 1.0]);
        let raw = RawOperatingPoint {
            x: vec![2.0, 2.0],
            u: vec![1.0],
            model: Some("absolute".into()),
        };
        let p = operating_point(&raw, 2, 1, std::slice::from_ref(&good), false).unwrap();
        assert_eq!(p.model, OperatingModel::Absolute);
        let err = operating_point(&raw, 2, 1, &[good.clone(), other], false).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("model vertex 2") && text.contains("-0.5"),
            "{text}"
        );
        // The same point is fine when the matrices are deviations.
        let dev = RawOperatingPoint { model: None, ..raw };
        assert!(operating_point(&dev, 2, 1, std::slice::from_ref(&good), false).is_ok());
        assert!(operating_point(&dev, 2, 1, &[good], true).is_err());
    }

    #[test]
    fn the_equilibrium_check_reads_the_same_in_any_units() {
        // The plant of the test above with x_1 in units 1e3 times smaller and x_2 in
        // units 1e4 times larger (x' = T x, A' = T A T^-1, B' = T B).
        let scaled = vertex(&[0.5, 0.0, 0.0, 0.5], &[1e3, 1e-4]);
        let point = |x2: f64| RawOperatingPoint {
            x: vec![2e3, x2],
            u: vec![1.0],
            model: Some("absolute".into()),
        };
        assert!(operating_point(&point(2e-4), 2, 1, std::slice::from_ref(&scaled), false).is_ok());
        // 1e-6 off in the small state: refused although the large state dwarfs it.
        let err = operating_point(&point(2e-4 * (1.0 + 1e-6)), 2, 1, &[scaled], false);
        assert!(err.is_err());
    }

    #[test]
    fn sets_shift_to_deviations_and_the_point_must_be_inside() {
        let point = DVector::from_vec(vec![1.0, -2.0]);
        let boxed = RawSet {
            lower: Some(vec![0.0, -3.0]),
            upper: Some(vec![4.0, 0.0]),
            f: None,
            g: None,
        };
        let d = deviation_set("constraints.x", &boxed, &point, "operating_point.x").unwrap();
        assert_eq!(d.lower, Some(vec![-1.0, -1.0]));
        assert_eq!(d.upper, Some(vec![3.0, 2.0]));
        let poly = RawSet {
            lower: None,
            upper: None,
            f: Some(vec![vec![1.0, 1.0], vec![-1.0, 0.0]]),
            g: Some(vec![0.5, 0.0]),
        };
        let d = deviation_set("constraints.x", &poly, &point, "operating_point.x").unwrap();
        assert_eq!(d.g, Some(vec![1.5, 1.0]));
        let outside = DVector::from_vec(vec![5.0, -2.0]);
        let err =
            deviation_set("constraints.x", &boxed, &outside, "operating_point.x").unwrap_err();
        assert!(
            err.to_string().contains("operating_point.x[0] = 5"),
            "{err}"
        );
        let err = deviation_set("constraints.x", &poly, &outside, "operating_point.x").unwrap_err();
        assert!(err.to_string().contains("row 0"), "{err}");
    }
}
