//! Invariant-set procedures of the book's Chapter 2: the maximal robustly positively
//! invariant set Ω_max (Proc. 2.2), N-step robustly controlled invariant sets C_N
//! (Proc. 2.3), and the polyhedral sets of saturated controllers Ω_s (Proc. 2.4) and
//! Ω_s^H (Proc. 2.5); and the ellipsoidal sets of Sects. 2.3.3 and 2.4.3 (LMIs (2.29),
//! (2.30), (2.55), (2.58)), also as the `[[ellipsoid]]` designs of law.toml.

mod controlled;
mod design;
pub mod ellipsoid;
mod ellipsoid_designs;
mod error;
mod mrpi;
mod omega_max;
mod options;
mod saturated;

pub use controlled::{controlled_invariant_set, one_step_controlled_set, ControlledSet};
pub use design::{ControllerEllipsoid, ControllerSet, ProblemSets};
pub use ellipsoid_designs::{design_ellipsoids, DesignedEllipsoid};
pub use error::SetError;
pub use mrpi::{minimal_rpi_outer, MinimalRpi, MRPI_ALPHA};
pub use omega_max::{admissible_set, maximal_invariant_set, omega_max, InvariantSet};
pub use options::{AtCap, Observer, SetOptions, Silent, MAX_SET_ITERATIONS, SET_WORK_BUDGET};
pub use saturated::{omega_s, omega_s_h, omega_s_step, saturation_vertices};
