//! Control laws of the book: vertex control (Sect. 3.4), interpolating control via
//! linear programming, implicit (Alg. 4.1 / 5.1) and explicit (Alg. 4.2), and MPC
//! (Sect. 3.3), implicit (Alg. 3.1) and explicit (multiparametric QP), and interpolating
//! control via QP between several linear controllers (Sect. 4.5, 5.3), implicit
//! (Alg. 4.3) and explicit (multiparametric QP).

mod design;
mod ellipsoid_interpolation;
mod error;
mod explicit;
mod explicit_mpc;
mod implicit;
mod interpolation_lp;
mod iss;
mod mpc;
mod qp_interpolation;
mod saturated;
mod vertex;
mod vertex_lp;

pub use design::ProblemLaw;
pub use ellipsoid_interpolation::{EllipsoidInterpolation, EllipsoidStep};
pub use error::LawError;
pub use explicit::{explicit_interpolating_law, explicit_two_level_law};
pub use explicit_mpc::{explicit_mpc_law, MPC_MAX_EXPLORED, MPC_MAX_REGIONS};
pub use implicit::{
    implicit_interpolating_control, implicit_two_level_control, InterpolatingStep, OuterLaw,
};
pub use interpolation_lp::{ray_reach, ray_samples, InterpolationLp};
pub use iss::{given_iss_matrix, iss_matrix, IssData, IssMatrix, IssStructure};
pub use mpc::{MpcProblem, MpcStep, Terminal};
pub use qp_interpolation::{
    decrease_gains, explicit_qp_interpolation_law, given_lyapunov_matrix, lyapunov_margin,
    lyapunov_matrix, InterpolationCost, LyapunovMatrix, QpInterpolation, QpInterpolationStep,
    QP_INTERPOLATION_MAX_REGIONS,
};
pub use saturated::explicit_saturated_law;
pub use vertex::{vertex_control, vertex_control_towards, VertexControl};
pub use vertex_lp::VertexControlLp;
