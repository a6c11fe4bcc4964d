//! The additive disturbance `D w`, `w ∈ W`, and the tightening it asks of a set.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::ModelError;
use crate::geometry::{GeometryError, Polytope};
use crate::Tol;

/// The additive disturbance `D w`, `w ∈ W` (W bounded, the origin inside).
#[derive(Clone, Debug, Serialize)]
pub struct Disturbance {
    d: DMatrix<f64>,
    w: Polytope,
}

impl Disturbance {
    /// `D` (n×nw) and `W ⊂ R^nw`.
    pub fn try_new(d: DMatrix<f64>, w: Polytope) -> Result<Self, ModelError> {
        if d.ncols() != w.dim() {
            return Err(ModelError(format!(
                "D has {} columns but W lives in R^{}",
                d.ncols(),
                w.dim()
            )));
        }
        Ok(Disturbance { d, w })
    }

    /// The disturbance input matrix D.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }

    /// The disturbance set W.
    pub fn w(&self) -> &Polytope {
        &self.w
    }

    /// `nw`, the dimension of w.
    pub fn nw(&self) -> usize {
        self.d.ncols()
    }

    /// The images `D w` of the vertices of W: the extreme disturbances a successor can
    /// see.
    pub fn extreme_inputs(&self, tol: &Tol) -> Result<Vec<DVector<f64>>, GeometryError> {
        Ok(self.w.vertices(tol)?.iter().map(|w| &self.d * w).collect())
    }

    /// `max {f·D w : w ∈ W}`: how much a row `f·x <= g` must be tightened so that it
    /// still holds after the disturbance is added.
    pub fn tightening(&self, f: &DVector<f64>, tol: &Tol) -> Result<f64, GeometryError> {
        let dir = self.d.transpose() * f;
        if dir.amax() == 0.0 {
            return Ok(0.0);
        }
        Ok(self.w.support(&dir, tol)?.0)
    }

    /// `{x : A x <= b - h_{DW}(A)}`: the set of points that stay in `p` under every
    /// disturbance (the Pontryagin difference `p ⊖ D W`).
    pub fn tighten(&self, p: &Polytope, tol: &Tol) -> Result<Polytope, GeometryError> {
        let mut b = p.b().clone();
        for i in 0..p.n_rows() {
            b[i] -= self.tightening(&p.row(i).0, tol)?;
        }
        Polytope::try_new(p.a().clone(), b, tol)
    }
}

impl crate::model::Rescale for Disturbance {
    fn rescale(&self, s: &crate::model::Scaling) -> Self {
        Disturbance {
            d: s.disturbance_matrix(&self.d),
            w: s.disturbance_set(&self.w),
        }
    }
}
