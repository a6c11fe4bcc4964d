//! The library-level error: every stage's error folded into one type, once, with the
//! exit code the command line reports.

use thiserror::Error;

use crate::bst::BstError;
use crate::cli::CliError;
use crate::codegen::CodegenError;
use crate::control::LawError;
use crate::geometry::GeometryError;
use crate::plot::PlotError;
use crate::sets::SetError;
use crate::sim::SimError;
use crate::spec::SpecError;

/// Any failure of icgen. Each variant is one stage's own error type, which says whether
/// the input is at fault.
#[derive(Debug, Error)]
pub enum Error {
    /// The input (law.toml) is invalid, or could not be checked.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// An invariant-set procedure failed.
    #[error(transparent)]
    Sets(#[from] SetError),
    /// A control law could not be built.
    #[error(transparent)]
    Law(#[from] LawError),
    /// The point-location tree could not be built.
    #[error(transparent)]
    Tree(#[from] BstError),
    /// Code generation failed.
    #[error(transparent)]
    Codegen(#[from] CodegenError),
    /// A simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A picture could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A polytope operation of a command's own (listing vertices) failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The command line: usage, files, and verdicts a command reports as failures.
    #[error(transparent)]
    Cli(#[from] CliError),
}

impl Error {
    /// Whether the input (the file or the command line) is at fault.
    pub fn is_input_error(&self) -> bool {
        match self {
            Error::Spec(e) => e.is_input_error(),
            Error::Sets(e) => e.is_input_error(),
            Error::Law(e) => e.is_input_error(),
            Error::Tree(_) | Error::Geometry(_) => false,
            Error::Codegen(e) => e.is_input_error(),
            Error::Sim(e) => e.is_input_error(),
            Error::Plot(e) => e.is_input_error(),
            Error::Cli(e) => e.is_input_error(),
        }
    }

    /// Process exit status: 2 for invalid input, 1 for numerical or internal failures
    /// (and for verdicts: an uncertified law, a violating closed loop).
    pub fn exit_code(&self) -> i32 {
        if self.is_input_error() {
            2
        } else {
            1
        }
    }
}
