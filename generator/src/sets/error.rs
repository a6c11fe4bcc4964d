//! Failures of the invariant-set procedures.

use thiserror::Error;

use crate::geometry::sdp::SdpError;

/// Why an invariant set could not be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetError {
    /// The LMIs have no solution: no ellipsoid of the requested kind exists.
    #[error("no invariant ellipsoid exists: {0}")]
    NoInvariantEllipsoid(String),
    /// The solver failed (numerical difficulty, iteration cap).
    #[error("{context}: {source}")]
    Solver {
        context: String,
        #[source]
        source: SdpError,
    },
    /// Inconsistent dimensions or data outside the method's assumptions.
    #[error("invalid input to {context}: {detail}")]
    BadInput { context: String, detail: String },
}
