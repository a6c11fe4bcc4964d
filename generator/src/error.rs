//! The library-level error: every stage's error folded into one type with an exit code.

use thiserror::Error;

use crate::geometry::GeometryError;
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
    /// An invariant-set computation failed.
    #[error(transparent)]
    Sets(#[from] SetError),
}

impl Error {
    /// Process exit status: 2 for invalid input, 1 for numerical or internal failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Spec(_) => 2,
            Error::Geometry(_) | Error::Sets(_) => 1,
        }
    }
}
