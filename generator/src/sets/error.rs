//! Failures of the invariant-set procedures.

use thiserror::Error;

use crate::geometry::GeometryError;
use crate::model::LqrError;
use crate::opt::SolverError;

/// Why an invariant set could not be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetError {
    /// A polytope operation failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The LQR design of the inner gain failed.
    #[error(transparent)]
    Lqr(#[from] LqrError),
    /// Procedure 2.2 (Ω_max, Ω_s^H) was given a closed-loop vertex with spectral radius
    /// at least 1, so the polytopic closed loop is not stable.
    #[error(
        "{gain} does not stabilise model vertex {vertex} (A + B K has spectral radius \
         {shown}, which must be below 1; NaN means A + B K overflows: the gain is far too \
         large), so no invariant set with u = Kx exists; choose a stabilising gain (e.g. \
         [inner] lqr) or check the model vertex",
        shown = short_number(*.radius)
    )]
    NotStabilising {
        /// The law.toml key of the gain (or "the gain" when the caller did not say).
        gain: String,
        /// Index of the closed-loop vertex: for Ω_max the model vertex j of
        /// `A_j + B_j K`; for Ω_s^H an index over saturation patterns × model vertices.
        vertex: usize,
        /// Spectral radius of that closed-loop vertex: at least 1, or NaN when the
        /// closed loop overflows.
        radius: f64,
    },
    /// A set recursion (Ω_max, Ω_s, the mRPI approximation) reached its iteration cap
    /// without meeting its stopping test.
    #[error(
        "{what} did not converge in {iterations} iterations (last change {change:.3e}): {hint}"
    )]
    NoConvergence {
        /// The set being computed ("Ω_max", "Ω_s (Procedure 2.4)", …).
        what: String,
        /// The cap that was reached (`max_iterations` or `max_steps`).
        iterations: usize,
        /// The last stopping-test value: for Ω_max and Ω_s the distance by which the
        /// set still moved in the last step (`Polytope::excess_over`), to be at most
        /// `tol.redundancy()`; for the mRPI set the contraction factor α, to be at most
        /// [`MRPI_ALPHA`](super::MRPI_ALPHA).
        change: f64,
        /// A likely cause and what to try, as a sentence.
        hint: String,
    },
    /// A growing recursion (C_N, Ω_s) went past its work budget
    /// ([`SET_WORK_BUDGET`](super::SET_WORK_BUDGET)) before it ended.
    #[error(
        "{what} grew to {rows} rows at iteration {iteration}, past the work budget of the set \
         recursions (Σ rows²·n·pre-images = {work:.2e} > {budget:.0e}): {hint}"
    )]
    TooComplex {
        /// The set being computed ("C_N", "Ω_s (Procedure 2.4)").
        what: String,
        /// The iteration that went past the budget.
        iteration: usize,
        /// Rows of the set at that iteration.
        rows: usize,
        /// The work spent so far.
        work: f64,
        /// The budget.
        budget: f64,
        /// What to try, as a sentence.
        hint: String,
    },
    /// A recursion produced an empty set (Ω_max under too large a disturbance, or an
    /// empty step C_{i+1} of Procedure 2.3).
    #[error("{what} is empty: {hint}")]
    Empty {
        /// The set that came out empty ("Ω_max", "C_3", …).
        what: String,
        /// A likely cause and what to try, as a sentence.
        hint: String,
    },
    /// A gain, model vertex or closed-loop matrix has the wrong shape for the system
    /// (`nu × nx` for K, `nx × nx` for A and `A + BK`, `nx × nu` for B); the text gives
    /// both shapes.
    #[error("{0}")]
    Dimensions(String),
    /// The LMIs have no solution: no ellipsoid of the requested kind exists.
    #[error("no invariant ellipsoid exists: {0}")]
    NoInvariantEllipsoid(String),
    /// The SDP solver failed (numerical difficulty, iteration cap).
    #[error("{context}: {source}")]
    Solver {
        /// The design problem, by its book equation ("(2.29)", "(2.58)", …).
        context: String,
        /// The underlying solver failure.
        #[source]
        source: SolverError,
    },
    /// Inconsistent dimensions or data outside the method's assumptions.
    #[error("invalid input to {context}: {detail}")]
    BadInput {
        /// The procedure that rejected its input (an LMI design by its equation, or
        /// "the minimal RPI set").
        context: String,
        /// What is wrong with the input.
        detail: String,
    },
    /// The LMIs of an `[[ellipsoid]]` design have no solution (input error: the plant,
    /// the constraints or the given gain admit no such ellipsoid).
    #[error(
        "{key}: no ellipsoid of this design exists: {detail}; check the gain (a stabilising \
         gain, or none so that the LMI designs one), the design, or the constraints"
    )]
    InfeasibleDesign {
        /// The law.toml key of the design table (`ellipsoid[1]`).
        key: String,
        /// Which LMIs were infeasible.
        detail: String,
    },
    /// A given ellipsoid (law.toml's `ellipsoid = [[...]]`) that is not what its
    /// controller needs: not invariant, not admissible, or not a valid P (input error).
    #[error("{key}: {detail}")]
    GivenEllipsoid {
        /// The law.toml key of the given P.
        key: String,
        /// What is wrong, with the figures.
        detail: String,
    },
}

impl SetError {
    /// Whether the input is at fault (exit 2): a plant no gain can stabilise, or a given
    /// gain that does not stabilise. Everything else is a numerical failure (exit 1).
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            SetError::NotStabilising { .. }
                | SetError::Lqr(LqrError::NotStabilisable { .. })
                | SetError::GivenEllipsoid { .. }
                | SetError::InfeasibleDesign { .. }
        )
    }
}

impl SetError {
    /// The same error, naming the gain it is about (a law.toml key) when it is a
    /// stabilisation failure.
    pub fn for_gain(self, name: &str) -> SetError {
        match self {
            SetError::NotStabilising { vertex, radius, .. } => SetError::NotStabilising {
                gain: name.to_string(),
                vertex,
                radius,
            },
            other => other,
        }
    }
}

/// Six decimals for numbers of ordinary size, scientific notation beyond (a gain of
/// 1e155 gives a spectral radius of 156 digits).
fn short_number(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e6 {
        format!("{v:.6}")
    } else {
        format!("{v:.3e}")
    }
}
