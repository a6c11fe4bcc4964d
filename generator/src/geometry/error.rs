use thiserror::Error;

use super::lp::LpError;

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
        source: LpError,
    },
    #[error("vertex or facet enumeration failed its checks even in exact arithmetic: {0}")]
    Enumeration(String),
    #[error("invalid tolerance: {0}")]
    InvalidTolerance(String),
}

impl GeometryError {
    pub(crate) fn lp(context: impl Into<String>) -> impl FnOnce(LpError) -> GeometryError {
        let context = context.into();
        move |source| GeometryError::Lp { context, source }
    }
}
