//! Plant models and controller design: the polytopic model and the LQR gain.

mod lqr;

pub use lqr::{lqr, spectral_radius, LqrError, LqrSolution};
