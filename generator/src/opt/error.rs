//! The failure of an optimisation problem, whichever solver met it.

use thiserror::Error;

/// Why an optimisation problem (LP, SDP) has no usable optimum.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolverError {
    /// No point satisfies the constraints.
    #[error("the problem is infeasible")]
    Infeasible,
    /// The objective is unbounded over the feasible set.
    #[error("the problem is unbounded")]
    Unbounded,
    /// The solver stopped without a certified answer (iteration cap, reduced accuracy,
    /// numerical difficulty); `status` is the solver's own word for it.
    #[error("the solver stopped with status {status} (numerical difficulty)")]
    Numerical {
        /// The solver's status.
        status: String,
    },
    /// The data is malformed: inconsistent shapes, non-finite numbers (a bug in the
    /// caller, or an input that validation should have caught).
    #[error("bad problem data: {0}")]
    BadData(String),
}
