//! The plant: the polytopic model with its disturbance and output, the constrained
//! system every set procedure takes, the LQR design, and the state-space realisations
//! of input–output models (Ch. 6).
//!
//! [`PolytopicModel`] and [`ConstrainedSystem`] are built once from the validated
//! law.toml and passed down the pipeline; no stage below the spec sees a spec type.

mod discretise;
mod disturbance;
mod lqr;
mod plant;
mod realisation;
mod scaling;
mod system;

pub use discretise::{discretise, Discretisation, Sampling, MAX_SCALED_SPECTRAL_RADIUS};
pub use disturbance::Disturbance;
pub use lqr::{check_stabilisable, lqr, spectral_radius, LqrError, LqrSolution};
pub use plant::{ModelError, ModelVertex, PolytopicModel};
pub use realisation::{IoCoefficients, IoModel, Realisation, RealisationKind};
pub use scaling::{Rescale, Scaling};
pub use system::{BoxBounds, ConstrainedSystem};
