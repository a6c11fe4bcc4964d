//! Failures of the command line itself: usage, files, and the verdicts a command reports
//! as a failure (a certificate that does not hold, a closed loop that violates).

use std::path::PathBuf;

use thiserror::Error;

/// Why a command failed outside the pipeline stages.
#[derive(Debug, Error)]
pub enum CliError {
    /// The command line asks for something impossible (exit 2).
    #[error("{0}")]
    Usage(String),
    /// Reading or writing a file failed (exit 1).
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done: "read", "write", "create".
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A result could not be turned into JSON (a bug in icgen).
    #[error("bug in icgen: cannot serialise {what}: {message}")]
    Serialise {
        /// What was serialised.
        what: &'static str,
        /// serde_json's reason.
        message: String,
    },
    /// `icgen law` and `icgen verify`: the certificate does not hold (exit 1).
    #[error(
        "the certificate does not hold: {violations} violation(s) (worst input margin \
         {input_margin:.3e}, worst domain margin {domain_margin:.3e}; negative is violated), \
         see above"
    )]
    CertificateFails {
        /// Number of failed checks.
        violations: usize,
        /// Smallest slack of `u ∈ U`.
        input_margin: f64,
        /// Smallest slack of "successor in the domain".
        domain_margin: f64,
    },
    /// `icgen simulate`: the closed loop violated the constraints (exit 1).
    #[error(
        "the closed loop violated the constraints ({states} state, {inputs} input violations)"
    )]
    ClosedLoopViolations {
        /// Steps with a state outside X.
        states: usize,
        /// Steps with an input outside U.
        inputs: usize,
    },
}

impl CliError {
    /// Whether the command line is at fault (exit 2).
    pub fn is_input_error(&self) -> bool {
        matches!(self, CliError::Usage(_))
    }

    /// A usage error about `key` (an option), worded like the law.toml errors.
    pub(crate) fn usage(key: &str, message: &str) -> CliError {
        CliError::Usage(crate::spec::render_key_message(key, message))
    }

    /// Wraps an I/O error on `path`.
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> CliError {
        let path = path.into();
        move |source| CliError::Io {
            action,
            path,
            source,
        }
    }
}
