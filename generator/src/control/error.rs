use thiserror::Error;

use crate::geometry::GeometryError;
use crate::opt::mpqp::MpqpError;
use crate::opt::SolverError;
use crate::sets::SetError;

/// Failures of the control-law stage.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LawError {
    /// A polytope operation failed: reducing, enumerating or triangulating the set of
    /// vertex control, or merging or certifying the explicit law.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A set the law needs enumerated (the vertices of vertex control's C_N, the pieces
    /// of an explicit law) is out of the enumeration's reach: too complex, or a
    /// floating-point result that failed its checks with exact arithmetic too costly.
    #[error("{what}: {source}; {advice}")]
    OutOfReach {
        /// What needed the enumeration.
        what: String,
        /// Why it failed (boxed: errors travel by value).
        source: Box<GeometryError>,
        /// What to do instead, as a clause.
        advice: String,
    },
    /// A set-stage failure carried into the law stage (for `?` on set procedures; no
    /// path in `control/` currently produces it).
    #[error(transparent)]
    Sets(#[from] SetError),
    /// LP (3.40) for one vertex of the vertex-control set failed, so that vertex has no
    /// admissible input (any LP failure is reported as this).
    #[error(
        "vertex {vertex} of the controlled invariant set {v:?} has no admissible input that \
         keeps every successor inside the set (LP (3.40) is infeasible); the set is not \
         robustly controlled invariant — recompute it with the same model and constraints"
    )]
    VertexInfeasible {
        /// Index of the vertex in [`VertexControl::vertices`](super::VertexControl::vertices).
        vertex: usize,
        /// The vertex's coordinates (length nx).
        v: Vec<f64>,
    },
    /// An online evaluation (implicit LP, vertex control, or the explicit law in a
    /// simulation) was asked for a state it cannot handle: the interpolation LP failed or
    /// a split part lies in no vertex-control cone.
    #[error("the state {x:?} is outside the domain of the law ({what})")]
    OutsideDomain {
        /// The state (length nx).
        x: Vec<f64>,
        /// Which step failed, as a clause ("the interpolation LP is infeasible").
        what: String,
    },
    /// The MPC QP (3.20) at one state failed other than by infeasibility (which is
    /// [`LawError::OutsideDomain`]).
    #[error("the MPC QP (3.20) at x = {x:?} failed: {source}")]
    Qp {
        /// The state (length nx).
        x: Vec<f64>,
        /// The solver's failure.
        #[source]
        source: SolverError,
    },
    /// The critical regions of the explicit MPC could not be computed (the region cap
    /// [`crate::control::MPC_MAX_REGIONS`] included).
    #[error("explicit MPC of horizon {horizon}: {source}")]
    Mpqp {
        /// Prediction horizon N.
        horizon: usize,
        /// The multiparametric QP's failure.
        #[source]
        source: MpqpError,
    },
    /// The interpolation QP (4.66)/(5.29) at one state failed other than by
    /// infeasibility (which is [`LawError::OutsideDomain`]).
    #[error("the interpolation QP (4.66) at x = {x:?} failed: {source}")]
    InterpolationQp {
        /// The state (length nx).
        x: Vec<f64>,
        /// The solver's failure.
        #[source]
        source: SolverError,
    },
    /// The decomposition (4.94)/(5.87) of the interpolation over ellipsoids at one state
    /// failed other than by infeasibility (which is [`LawError::OutsideDomain`]).
    #[error("the decomposition over the ellipsoids (4.94) at x = {x:?} failed: {source}")]
    EllipsoidDecomposition {
        /// The state (length nx).
        x: Vec<f64>,
        /// The solver's failure.
        #[source]
        source: SolverError,
    },
    /// The critical regions of the explicit QP interpolation could not be computed.
    #[error("explicit interpolating control via QP: {0}")]
    InterpolationMpqp(#[source] MpqpError),
    /// The Lyapunov matrix P_i of a controller: the LMI (4.62)/(5.26) failed, or a given
    /// P_i violates (4.61)/(5.25) (an input error, see [`LawError::is_input_error`]).
    #[error("{key}: {detail}")]
    Lyapunov {
        /// The law.toml key of the controller (`controller[i]`, or `controller[i].lyapunov`
        /// for a given P_i).
        key: String,
        /// What failed, with the figures.
        detail: String,
        /// Whether the law.toml data is at fault (a given P_i).
        input: bool,
    },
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
            LawError::Lyapunov { input, .. } => *input,
            LawError::Sets(e) => e.is_input_error(),
            _ => false,
        }
    }
}
