//! Failures of the invariant-set procedures.

use thiserror::Error;

use crate::geometry::GeometryError;
use crate::model::LqrError;
use crate::opt::SolverError;

/// Why an invariant set could not be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetError {
    /// A polytope operation failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The LQR design of the inner gain failed.
    #[error(transparent)]
    Lqr(#[from] LqrError),
    #[error(
        "{gain} does not stabilise model vertex {vertex} (A + B K has spectral radius \
         {radius:.6}, which must be below 1; NaN means A + B K overflows: the gain is far too \
         large), so no invariant set with u = Kx exists; choose a stabilising gain (e.g. \
         [inner] lqr) or check the model vertex"
    )]
    NotStabilising {
        gain: String,
        vertex: usize,
        radius: f64,
    },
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
    /// The LMIs have no solution: no ellipsoid of the requested kind exists.
    #[error("no invariant ellipsoid exists: {0}")]
    NoInvariantEllipsoid(String),
    /// The SDP solver failed (numerical difficulty, iteration cap).
    #[error("{context}: {source}")]
    Solver {
        context: String,
        #[source]
        source: SolverError,
    },
    /// Inconsistent dimensions or data outside the method's assumptions.
    #[error("invalid input to {context}: {detail}")]
    BadInput { context: String, detail: String },
}

impl SetError {
    /// Whether the input is at fault (exit 2): a plant no gain can stabilise, or a given
    /// gain that does not stabilise. Everything else is a numerical failure (exit 1).
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            SetError::NotStabilising { .. } | SetError::Lqr(LqrError::NotStabilisable { .. })
        )
    }
}

impl SetError {
    /// The same error, naming the gain it is about (a law.toml key) when it is a
    /// stabilisation failure.
    pub fn for_gain(self, name: &str) -> SetError {
        match self {
            SetError::NotStabilising { vertex, radius, .. } => SetError::NotStabilising {
                gain: name.to_string(),
                vertex,
                radius,
            },
            other => other,
        }
    }
}
