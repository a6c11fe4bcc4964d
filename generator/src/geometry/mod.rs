//! Polytope library: H- and V-representations and the operations the invariant-set
//! procedures of the book need, in general dimension.
//!
//! Linear programs go through [`crate::opt::lp`] (the dense simplex method, exact active
//! sets); vertex and facet enumeration results are checked before they are used, and
//! redone in exact rational arithmetic when a check fails.

mod error;
mod polytope;

mod adjacency;
mod chebyshev;
mod compare;
mod dd;
mod enumerate;
mod minkowski;
mod ops;
mod parallel;
mod projection;
mod redundancy;
mod triangulate;

pub use adjacency::Adjacency;
pub use chebyshev::ChebyshevBall;
pub use enumerate::convex_hull;
pub use error::GeometryError;
pub use parallel::ParallelGroup;
pub use polytope::{Location, Polytope};
pub use triangulate::{hull_volume, Incidence, Triangulation};

pub(crate) use enumerate::{affine_dimension, convex_hull_with, Arith};
pub(crate) use polytope::{cmp_points, cmp_rows};
