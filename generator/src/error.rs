//! The library-level error: every stage's error folded into one type with an exit code.

use thiserror::Error;

use crate::codegen::CodegenError;
use crate::control::LawError;
use crate::geometry::GeometryError;
use crate::model::LqrError;
use crate::sets::SetError;
use crate::spec::SpecError;

/// Any failure of icgen.
#[derive(Debug, Error)]
pub enum Error {
    /// The input (law.toml) is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// A geometric computation failed (numerical trouble or a bug).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Controller design failed.
    #[error(transparent)]
    Lqr(#[from] LqrError),
    /// A control law could not be built.
    #[error(transparent)]
    Law(#[from] LawError),
    /// Writing a result failed.
    #[error("{0}")]
    Output(String),
    /// An invariant-set procedure failed.
    #[error(transparent)]
    Sets(#[from] SetError),
    /// Code generation failed.
    #[error(transparent)]
    Codegen(#[from] CodegenError),
}

impl Error {
    /// Process exit status: 2 for invalid input, 1 for numerical or internal failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Spec(_) => 2,
            // A plant no gain can stabilise, or a given gain that does not stabilise, is
            // a property of the input, not a numerical failure.
            Error::Lqr(LqrError::NotStabilisable { .. }) => 2,
            Error::Sets(SetError::NotStabilising { .. }) => 2,
            Error::Law(LawError::NotAvailable(_)) => 2,
            Error::Codegen(e) => e.exit_code(),
            Error::Geometry(_)
            | Error::Lqr(_)
            | Error::Sets(_)
            | Error::Law(_)
            | Error::Output(_) => 1,
        }
    }
}
