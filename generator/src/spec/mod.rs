//! law.toml (version 1): the file format, its validation, and the validated [`Problem`].
//!
//! ```
//! let text = r#"
//! name = "dint"
//! [plant]
//! A = [[[1.0, 1.0], [0.0, 1.0]]]
//! B = [[[1.0], [0.3]]]
//! [constraints]
//! x = { lower = [-10, -5], upper = [10, 5] }
//! u = { lower = [-1], upper = [1] }
//! [inner]
//! lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }
//! [outer]
//! kind = "vertex"
//! horizon = 14
//! [law]
//! kind = "interpolating-lp"
//! "#;
//! let p = icgen::spec::parse_problem(text).unwrap();
//! assert_eq!((p.nx(), p.nu(), p.nw()), (2, 1, 0));
//! assert_eq!(p.system.model().vertices().len(), 1);
//! ```
//!
//! Parsing ([`parse_law_file`]) checks TOML syntax, key names and types and reports line
//! and column; validation ([`Problem::try_from`]) checks everything else and names the
//! key path. The keys are documented on the [`raw`] types and in the README (law.toml reference).

mod check;
mod controllers;
mod designs;
mod error;
mod operating_point;
mod plant;
mod problem;
pub mod raw;
mod sets;
mod signals;
mod validate;

use std::path::Path;

use serde::Deserialize;

pub(crate) use error::render as render_key_message;
pub use error::SpecError;
pub use operating_point::{OperatingModel, OperatingPoint};
pub use problem::{
    CodegenSettings, EllipsoidDesign, EllipsoidDesignKind, EllipsoidSettings, InnerController,
    IssSettings, LawKind, LawSettings, OutOfDomain, OuterController, Problem, QpController, Real,
};
pub use raw::LawFile;
pub use signals::{Signal, Signals};
pub use validate::{MAX_HORIZON, VERSION};

/// Only the `version` key, read first so that a file of another version gets a version
/// error rather than a confusing schema error.
#[derive(Deserialize)]
struct VersionProbe {
    version: Option<toml::Value>,
}

/// Parses law.toml text into the raw file type (syntax, key names and value types).
pub fn parse_law_file(text: &str) -> Result<LawFile, SpecError> {
    if let Ok(probe) = toml::from_str::<VersionProbe>(text) {
        match probe.version {
            None => {}
            Some(toml::Value::Integer(v)) => validate::check_version(v)?,
            Some(other) => {
                return Err(SpecError::Invalid {
                    key: "version".into(),
                    message: format!(
                    "expected the integer {VERSION}, found {other}; write version = 1 or omit it"
                ),
                })
            }
        }
    }
    toml::from_str::<LawFile>(text).map_err(|e| SpecError::from_toml(&e, text))
}

/// Parses and validates law.toml text.
pub fn parse_problem(text: &str) -> Result<Problem, SpecError> {
    let file = parse_law_file(text)?;
    Problem::try_from(&file)
}

/// Reads, parses and validates a law.toml file.
pub fn load_problem(path: &Path) -> Result<Problem, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_problem(&text)
}
