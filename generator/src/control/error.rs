use thiserror::Error;

use crate::geometry::GeometryError;
use crate::sets::SetError;

/// Failures of the control-law stage.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LawError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Sets(#[from] SetError),
    #[error(
        "vertex {vertex} of the controlled invariant set {v:?} has no admissible input that \
         keeps every successor inside the set (LP (3.40) is infeasible); the set is not \
         robustly controlled invariant — recompute it with the same model and constraints"
    )]
    VertexInfeasible { vertex: usize, v: Vec<f64> },
    #[error("the state {x:?} is outside the domain of the law ({what})")]
    OutsideDomain { x: Vec<f64>, what: String },
    /// A combination of settings this version cannot build (input error).
    #[error("{0}")]
    NotAvailable(String),
    /// An internal inconsistency: a bug in icgen.
    #[error("bug in icgen: {0}")]
    Internal(String),
}

impl LawError {
    /// Whether the input is at fault (exit 2): a combination of settings this version
    /// cannot build, or a set stage input error.
    pub fn is_input_error(&self) -> bool {
        match self {
            LawError::NotAvailable(_) => true,
            LawError::Sets(e) => e.is_input_error(),
            _ => false,
        }
    }
}
