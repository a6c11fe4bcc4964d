use thiserror::Error;

use crate::opt::SolverError;

/// Failures of the polytope library.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GeometryError {
    /// Operands of different dimensions, a matrix whose shape does not match its
    /// right-hand side, or an index out of range; the text names both sides.
    #[error("dimension mismatch: {0}")]
    DimensionMismatch(String),
    /// A NaN or infinite entry in a constraint row, bound or point given to a
    /// constructor; the text names the entry.
    #[error("non-finite number: {0}")]
    NonFinite(String),
    /// The operation needs a non-empty set (vertices, support values, a hull of no
    /// points) and the set has no point.
    #[error("the set is empty: {0}")]
    Empty(String),
    /// The operation needs a bounded set (vertices, a Chebyshev ball, a support value)
    /// and the set extends to infinity in some direction.
    #[error("the set is unbounded: {0}")]
    Unbounded(String),
    /// The operation needs interior points (incidence, triangulation, a hull) and the
    /// set or point cloud lies in a lower-dimensional affine subspace.
    #[error("the set is not full-dimensional: {0}")]
    NotFullDimensional(String),
    /// An LP behind a geometric operation failed; where an infeasible or unbounded LP
    /// means an empty or unbounded set, the operation reports `Empty` or `Unbounded`
    /// instead.
    #[error("linear program failed while {context}: {source}")]
    Lp {
        /// What was being computed, as a clause ("computing the Chebyshev ball").
        context: String,
        /// The underlying solver failure.
        #[source]
        source: SolverError,
    },
    /// A vertex or facet enumeration fails its checks (a vertex violating a row, a facet
    /// cutting off a point) even after the rerun in exact rational arithmetic.
    #[error("vertex or facet enumeration failed its checks: {0}")]
    Enumeration(String),
    /// The double description method hit its deterministic work budget; the text gives
    /// the intermediate ray count and how many rows had been inserted.
    #[error(
        "too complex to enumerate: {0}; the set has too many vertices or facets for this \
         computation (in more than 4 dimensions a set of many rows can have millions)"
    )]
    TooComplex(String),
}

impl GeometryError {
    pub(crate) fn lp(context: impl Into<String>) -> impl FnOnce(SolverError) -> GeometryError {
        let context = context.into();
        move |source| GeometryError::Lp { context, source }
    }
}
