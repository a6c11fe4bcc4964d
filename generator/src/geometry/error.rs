use thiserror::Error;

use crate::opt::SolverError;

/// Failures of the polytope library.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GeometryError {
    #[error("dimension mismatch: {0}")]
    DimensionMismatch(String),
    #[error("non-finite number: {0}")]
    NonFinite(String),
    #[error("the set is empty: {0}")]
    Empty(String),
    #[error("the set is unbounded: {0}")]
    Unbounded(String),
    #[error("the set is not full-dimensional: {0}")]
    NotFullDimensional(String),
    #[error("linear program failed while {context}: {source}")]
    Lp {
        context: String,
        #[source]
        source: SolverError,
    },
    #[error("vertex or facet enumeration failed its checks even in exact arithmetic: {0}")]
    Enumeration(String),
    #[error(
        "too complex to enumerate: {0}; the set has too many vertices or facets for this \
         computation (in more than 4 dimensions a set of many rows can have millions) — \
         use a smaller set or a law that does not need them (e.g. law.explicit = false)"
    )]
    TooComplex(String),
}

impl GeometryError {
    pub(crate) fn lp(context: impl Into<String>) -> impl FnOnce(SolverError) -> GeometryError {
        let context = context.into();
        move |source| GeometryError::Lp { context, source }
    }
}
