//! Containment and equality of polytopes.

use super::{GeometryError, Polytope};
use crate::Tol;

impl Polytope {
    /// The largest amount by which this set exceeds a row of `other`:
    /// `max_i (h_self(q_i) - g_i)`. Non-positive exactly when `self ⊆ other`.
    /// `+inf` when this set is unbounded in the direction of a row of `other`.
    pub fn excess_over(&self, other: &Polytope, tol: &Tol) -> Result<f64, GeometryError> {
        if self.dim() != other.dim() {
            return Err(GeometryError::DimensionMismatch(format!(
                "comparing a set in R^{} with one in R^{}",
                self.dim(),
                other.dim()
            )));
        }
        if self.is_empty(tol)? {
            return Ok(f64::NEG_INFINITY);
        }
        let mut worst = f64::NEG_INFINITY;
        for i in 0..other.n_rows() {
            let (qi, gi) = other.row(i);
            match self.support(&qi, tol) {
                Ok((h, _)) => worst = worst.max(h - gi),
                Err(GeometryError::Unbounded(_)) => return Ok(f64::INFINITY),
                Err(e) => return Err(e),
            }
        }
        Ok(worst)
    }

    /// `self ⊆ other` up to the containment tolerance.
    pub fn is_subset_of(&self, other: &Polytope, tol: &Tol) -> Result<bool, GeometryError> {
        Ok(self.excess_over(other, tol)? <= tol.containment())
    }

    /// Set equality up to the containment tolerance (both inclusions).
    pub fn set_eq(&self, other: &Polytope, tol: &Tol) -> Result<bool, GeometryError> {
        Ok(self.is_subset_of(other, tol)? && other.is_subset_of(self, tol)?)
    }
}
