use thiserror::Error;

use crate::geometry::GeometryError;

/// Failures of the invariant-set procedures.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(
        "the gain does not stabilise model vertex {vertex} (A + B K has spectral radius \
         {radius:.6} >= 1), so no invariant set with u = Kx exists; choose a stabilising gain \
         (e.g. [inner] lqr) or check the model vertex"
    )]
    NotStabilising { vertex: usize, radius: f64 },
    #[error(
        "{what} did not converge in {iterations} iterations (last change {change:.3e}): {hint}"
    )]
    NoConvergence {
        what: String,
        iterations: usize,
        change: f64,
        hint: String,
    },
    #[error("{what} is empty: {hint}")]
    Empty { what: String, hint: String },
    #[error("{0}")]
    Dimensions(String),
}
