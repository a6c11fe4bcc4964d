//! Optimisation: every solver icgen uses, behind small APIs that read like the book.
//!
//! - [`lp`]: `minimize c·x s.t. A x <= b, E x = f` by the project's dense dual simplex
//!   method (`simplex`, exact active sets), with Clarabel's interior-point method as
//!   an independent cross-check;
//! - [`qp`]: `minimize ½ zᵀH z + fᵀz s.t. G z <= w, E z = e` (H positive definite) by
//!   the dual active-set method of Goldfarb and Idnani, cold or warm-started, with
//!   Clarabel as the cross-check;
//! - [`mpqp`]: the same QP with the linear term and the right-hand side affine in a
//!   parameter θ: its critical regions and affine optimisers, by active-set enumeration;
//! - [`embedded_lp`]: the dual simplex method of the emitted LP kernels
//!   (`runtime-c/icgen_lp.c`), in process: from a dual-feasible basis, `nz` rows at a
//!   time, with the kernels' rules and caps (cold bases and caps of emitted laws, and
//!   the kernels' oracle);
//! - [`vertex_lp`]: vertex control's LP (3.46) by the primal simplex method of the
//!   emitted kernels (`runtime-c/icgen_lp_vertex.c`) over bases of `nx` vertices, in
//!   process (their oracle, and the cold basis and cap of emitted laws);
//! - `growing_lp`: many objectives over a row set that only grows, warm-started (the
//!   redundancy removal of large polytopes);
//! - [`ellipsoid_hull`]: the decomposition of a state over a convex hull of ellipsoids
//!   (4.94), the online problem of interpolation over ellipsoids (second-order cones,
//!   by Clarabel, and by the barrier method of the emitted kernels);
//! - [`ellipsoid_pair`]: the same for two ellipsoids by a scalar Newton root-finding
//!   on the weight λ_2 with a nested secular equation (the kernels' method for s = 2);
//! - [`sdp`]: the LMI modeller of the book's ellipsoid designs;
//! - `clarabel`: the one file that talks to Clarabel (data assembly, settings, the
//!   mapping of its statuses onto [`SolverError`]).
//!
//! One error type, [`SolverError`], for all of them; the multiparametric QP adds its
//! caps in [`mpqp::MpqpError`].

mod clarabel;
pub mod ellipsoid_hull;
pub mod ellipsoid_pair;
pub mod embedded_lp;
mod error;
pub(crate) mod growing_lp;
pub mod lp;
pub mod mpqp;
pub mod qp;
pub mod sdp;
mod simplex;
pub mod vertex_lp;

pub use error::SolverError;
