//! User-facing errors of the law.toml stage.

use std::path::PathBuf;

use thiserror::Error;

use crate::geometry::GeometryError;

/// Why a law.toml file was rejected.
///
/// Every variant except [`SpecError::Io`] and [`SpecError::Syntax`] names the key path of
/// the offending value (`constraints.x.upper`, `plant.B[0]`); the message says what was
/// expected, what was found, and how to fix it. All of them are input errors (exit 2),
/// except [`SpecError::Numerical`].
#[derive(Debug, Error)]
pub enum SpecError {
    /// The file could not be read. (The message omits the path: the CLI prints it first.)
    #[error("cannot read the file: {source}")]
    Io {
        /// The path as given on the command line.
        path: PathBuf,
        /// The operating system's error (not found, permission denied, not UTF-8).
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax or schema error (unknown key, missing key, wrong type), with position.
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line of the start of the offending span (1 when TOML gives no span).
        line: usize,
        /// 1-based column, in characters, of the start of the span.
        column: usize,
        /// The TOML parser's message, trimmed.
        message: String,
    },
    /// A required key or section is absent, or keys that belong together are incomplete.
    #[error("{}", render(key, message))]
    Missing {
        /// Key path of the absent key or section (`inner`, `outer.horizon`).
        key: String,
        /// What is needed, with the syntax to write it.
        message: String,
    },
    /// A matrix or vector has the wrong shape.
    #[error("{}", render(key, message))]
    Dimension {
        /// Key path of the matrix, vector or row (`plant.B[0]`, `constraints.x.upper`).
        key: String,
        /// The shape found and the shape expected (a message starting with "has", "is",
        /// "mixes" or "must" continues the key as a sentence).
        message: String,
    },
    /// A number is NaN or infinite.
    #[error("{}", render(key, message))]
    NonFinite {
        /// Key path of the entry (`plant.A[0][1][0]`).
        key: String,
        /// The value found and what is accepted instead.
        message: String,
    },
    /// A value is out of its allowed range or is not one of the allowed choices.
    #[error("{}", render(key, message))]
    Invalid {
        /// Key path of the value (`codegen.prefix`, `inner`).
        key: String,
        /// The allowed range or choices, and the value found.
        message: String,
    },
    /// A constraint set violates an assumption of the method (origin in the interior,
    /// non-empty, bounded).
    #[error("{}", render(key, message))]
    Assumption {
        /// Key path of the set (`constraints.x`, `constraints.w`).
        key: String,
        /// Which assumption fails and how to satisfy it.
        message: String,
    },
    /// A weighting matrix is not symmetric or not (semi-)definite.
    #[error("{}", render(key, message))]
    Matrix {
        /// Key path of the weight (`inner.lqr.Q`, `inner.lqr.R`).
        key: String,
        /// What fails (asymmetry, a negative eigenvalue) with the offending figure.
        message: String,
    },
    /// A computation needed to check the value failed (numerical trouble, not a fault
    /// of the input: exit 1).
    #[error("{key}: could not be checked: {source}")]
    Numerical {
        /// Key path of the value whose check failed.
        key: String,
        /// The polytope operation that failed.
        #[source]
        source: GeometryError,
    },
}

impl SpecError {
    /// The key path the error is about (empty for I/O and syntax errors).
    pub fn key(&self) -> &str {
        match self {
            SpecError::Io { .. } | SpecError::Syntax { .. } => "",
            SpecError::Missing { key, .. }
            | SpecError::Dimension { key, .. }
            | SpecError::NonFinite { key, .. }
            | SpecError::Invalid { key, .. }
            | SpecError::Assumption { key, .. }
            | SpecError::Matrix { key, .. }
            | SpecError::Numerical { key, .. } => key,
        }
    }

    /// Whether the input is at fault (exit 2), rather than a computation (exit 1).
    pub fn is_input_error(&self) -> bool {
        !matches!(self, SpecError::Numerical { .. })
    }

    /// Converts a TOML error into [`SpecError::Syntax`], computing the 1-based line and
    /// column of its span in `text`.
    pub(crate) fn from_toml(err: &toml::de::Error, text: &str) -> SpecError {
        let (line, column) = match err.span() {
            Some(span) => line_column(text, span.start),
            None => (1, 1),
        };
        SpecError::Syntax {
            line,
            column,
            message: err.message().trim().to_string(),
        }
    }
}

/// `key: message`, or `key message` when the message continues a sentence about the key
/// ("plant.B[0] has 3 rows but …").
pub(crate) fn render(key: &str, message: &str) -> String {
    const VERBS: [&str; 4] = ["has ", "is ", "mixes ", "must "];
    if VERBS.iter().any(|v| message.starts_with(v)) {
        format!("{key} {message}")
    } else {
        format!("{key}: {message}")
    }
}

/// 1-based line and column (in characters) of byte offset `pos` in `text`.
fn line_column(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = text.get(..pos).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// Longest excerpt of a user's value quoted in a message.
const QUOTE_MAX_CHARS: usize = 60;

/// `s` as quoted in a message: control characters escaped (a newline in a value cannot
/// start a second line of the message) and cut after [`QUOTE_MAX_CHARS`] characters.
pub(crate) fn quoted(s: &str) -> String {
    let mut out = String::new();
    for (count, c) in s.chars().enumerate() {
        if count == QUOTE_MAX_CHARS {
            let rest = s.chars().count() - count;
            out += &format!("… ({rest} more characters)");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A number as a message shows it: the shortest form that reads back to it (`1e300`,
/// `1e-7`, `0.25`), never 300 digits or a rounded `0.000000`.
pub(crate) fn num(v: f64) -> String {
    format!("{v:?}")
}

/// Wraps a geometry failure met while checking `key`.
pub(crate) fn numerical(key: impl Into<String>) -> impl FnOnce(GeometryError) -> SpecError {
    let key = key.into();
    move |source| SpecError::Numerical { key, source }
}

pub(crate) fn missing(key: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError::Missing {
        key: key.into(),
        message: message.into(),
    }
}

pub(crate) fn dimension(key: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError::Dimension {
        key: key.into(),
        message: message.into(),
    }
}

pub(crate) fn invalid(key: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError::Invalid {
        key: key.into(),
        message: message.into(),
    }
}

pub(crate) fn assumption(key: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError::Assumption {
        key: key.into(),
        message: message.into(),
    }
}

pub(crate) fn matrix(key: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError::Matrix {
        key: key.into(),
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::{line_column, num, quoted};

    #[test]
    fn quoted_values_stay_on_one_short_line() {
        assert_eq!(quoted("ab\ncd"), "ab\\ncd");
        let long = "x".repeat(100_000);
        let q = quoted(&long);
        assert!(
            q.len() < 100 && q.ends_with("(99940 more characters)"),
            "{q}"
        );
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(1e-7), "1e-7");
        assert_eq!(num(0.25), "0.25");
    }

    #[test]
    fn line_and_column_are_one_based() {
        let t = "a = 1\nbc = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        assert_eq!(line_column(t, 8), (2, 3));
        assert_eq!(line_column(t, 1000), (3, 1));
    }
}
