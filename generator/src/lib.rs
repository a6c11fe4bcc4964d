//! icgen: certified interpolating-control code generation for constrained, uncertain,
//! time-varying linear discrete-time plants.
//!
//! The crate follows the data flow `spec → model → geometry → sets → control → pwa →
//! bst → codegen`; each stage turns the previous stage's plain data into its own.

#![warn(missing_docs)]

pub mod bst;
#[doc(hidden)]
pub mod cli;
pub mod codegen;
pub mod control;
mod error;
pub mod geometry;
pub mod model;
pub mod opt;
pub mod plot;
pub mod pwa;
pub mod sets;
pub mod sim;
pub mod spec;
#[doc(hidden)]
pub mod testing;
pub mod text;
pub mod tol;

// Clarabel's SDP support (feature `sdp`) calls BLAS/LAPACK; `blas-src`/`lapack-src`
// leave the choice of library to us, and every binary links Debian's OpenBLAS: shared by
// default, static with the feature `static-blas`. OpenBLAS's LAPACK is Fortran, so the
// static build also takes gfortran's run-time libraries; "-bundle" leaves them to the
// final link, whose compiler driver knows where its own libgfortran.a lives.
#[cfg(not(feature = "static-blas"))]
#[link(name = "openblas")]
unsafe extern "C" {}
#[cfg(feature = "static-blas")]
#[link(name = "openblas", kind = "static", modifiers = "-bundle")]
#[link(name = "gfortran", kind = "static", modifiers = "-bundle")]
#[link(name = "quadmath", kind = "static", modifiers = "-bundle")]
unsafe extern "C" {}

pub use error::Error;
pub use geometry::{GeometryError, Polytope};
pub use sets::SetError;
pub use spec::{LawFile, Problem, SpecError};
pub use tol::Tol;
