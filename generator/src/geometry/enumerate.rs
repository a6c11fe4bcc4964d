//! PLACEHOLDER (skeleton commit): vertex and facet enumeration are being written.
use nalgebra::DVector;

use super::{GeometryError, Polytope, Tol};

impl Polytope {
    /// H→V: the vertices of a bounded polytope, in canonical (lexicographic) order.
    pub fn vertices(&self, _tol: &Tol) -> Result<Vec<DVector<f64>>, GeometryError> {
        unimplemented!("skeleton")
    }
}

/// V→H: the minimal, normalised H-representation of the convex hull of `points`.
pub fn convex_hull(_points: &[DVector<f64>], _tol: &Tol) -> Result<Polytope, GeometryError> {
    unimplemented!("skeleton")
}
