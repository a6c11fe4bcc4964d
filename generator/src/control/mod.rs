//! Control laws of the book: vertex control (Sect. 3.4) and interpolating control via
//! linear programming, implicit (Alg. 4.1 / 5.1) and explicit (Alg. 4.2).

mod design;
mod error;
mod explicit;
mod implicit;
mod saturated;
mod vertex;

pub use design::ProblemLaw;
pub use error::LawError;
pub use explicit::{explicit_interpolating_law, explicit_two_level_law};
pub use implicit::{
    implicit_interpolating_control, implicit_two_level_control, InterpolatingStep, OuterLaw,
};
pub use saturated::explicit_saturated_law;
pub use vertex::{vertex_control, vertex_control_towards, VertexControl};
