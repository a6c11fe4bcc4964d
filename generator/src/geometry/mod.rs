//! Polytope library: H- and V-representations and the operations the invariant-set
//! procedures of the book need, in general dimension.
//!
//! Linear programs go through [`lp`] (the only module that knows Clarabel); vertex and
//! facet enumeration results are checked before they are used, and redone in exact
//! rational arithmetic when a check fails.

mod error;
pub mod lp;
mod polytope;
pub mod sdp;
mod tol;

mod chebyshev;
mod compare;
mod enumerate;
mod ops;
mod redundancy;

pub use chebyshev::ChebyshevBall;
pub use enumerate::convex_hull;
pub use error::GeometryError;
pub use polytope::{Location, Polytope};
pub use tol::Tol;

pub(crate) use polytope::{cmp_points, cmp_rows};
