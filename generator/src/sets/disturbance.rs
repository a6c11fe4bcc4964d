use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::SetError;
use crate::geometry::Polytope;
use crate::Tol;

/// The additive disturbance `D w`, `w ∈ W`.
#[derive(Clone, Debug, Serialize)]
pub struct Disturbance {
    pub d: DMatrix<f64>,
    pub w: Polytope,
}

impl Disturbance {
    pub fn try_new(d: DMatrix<f64>, w: Polytope) -> Result<Self, SetError> {
        if d.ncols() != w.dim() {
            return Err(SetError::Dimensions(format!(
                "D has {} columns but W lives in R^{}",
                d.ncols(),
                w.dim()
            )));
        }
        Ok(Disturbance { d, w })
    }

    /// `max {f·D w : w ∈ W}`: how much a row `f·x <= g` must be tightened so that it
    /// still holds after the disturbance is added.
    pub fn tightening(&self, f: &DVector<f64>, tol: &Tol) -> Result<f64, SetError> {
        let dir = self.d.transpose() * f;
        if dir.amax() == 0.0 {
            return Ok(0.0);
        }
        Ok(self.w.support(&dir, tol)?.0)
    }

    /// `{x : A x <= b - h_{DW}(A)}`: the set of points that stay in `p` under every
    /// disturbance (the Pontryagin difference `p ⊖ D W`).
    pub fn tighten(&self, p: &Polytope, tol: &Tol) -> Result<Polytope, SetError> {
        let mut b = p.b().clone();
        for i in 0..p.n_rows() {
            b[i] -= self.tightening(&p.row(i).0, tol)?;
        }
        Ok(Polytope::try_new(p.a().clone(), b, tol)?)
    }
}

/// Tightens by the disturbance when there is one.
pub(crate) fn tighten(
    p: &Polytope,
    dist: Option<&Disturbance>,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    match dist {
        Some(d) => d.tighten(p, tol),
        None => Ok(p.clone()),
    }
}
