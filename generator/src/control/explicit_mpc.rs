//! Explicit MPC (Sect. 3.3.3): the critical regions of the multiparametric QP (3.20)
//! over Θ = X, and on each the affine law of u_0.

use nalgebra::DVector;

use super::{LawError, MpcProblem};
use crate::geometry::convex_hull;
use crate::opt::mpqp::{critical_regions, MpqpOptions};
use crate::pwa::{AffineLaw, PwaLaw, RegionParts};
use crate::Tol;

/// More critical regions than this ends the explicit MPC with an error naming the cap
/// ([`crate::opt::mpqp::MpqpError::RegionCap`]): a partition of this size is far beyond
/// what fits a controller's memory (Ex. 4.1 with N = 14 has 127 regions).
pub const MPC_MAX_REGIONS: usize = 20_000;

/// More working sets evaluated than this is an error as well (about a minute of LPs).
pub const MPC_MAX_EXPLORED: usize = 1_000_000;

/// The explicit MPC law: one region per critical region of (3.20) with `θ = x ∈ X`,
/// the law `u_0 = K x + k` (the first nu rows of the optimiser's affine form), the
/// region's vertices, and as domain the feasible set (the union of the critical
/// regions, convex as the projection of a polytope: the hull of their vertices).
pub fn explicit_mpc_law(mpc: &MpcProblem, tol: &Tol) -> Result<PwaLaw, LawError> {
    let opts = MpqpOptions {
        max_regions: MPC_MAX_REGIONS,
        max_explored: MPC_MAX_EXPLORED,
    };
    let regions =
        critical_regions(&mpc.multiparametric(), &opts, tol).map_err(|source| LawError::Mpqp {
            horizon: mpc.horizon,
            source,
        })?;
    if regions.is_empty() {
        return Err(LawError::NotAvailable(format!(
            "the MPC problem of horizon {} is feasible for no state of X (on a set of \
             positive volume); lengthen law.horizon or check the constraints",
            mpc.horizon
        )));
    }
    let nu = mpc.nu();
    let mut parts: Vec<RegionParts> = Vec::with_capacity(regions.len());
    let mut all_vertices: Vec<DVector<f64>> = Vec::new();
    for cr in regions {
        let vertices = cr.polytope.vertices(tol)?;
        all_vertices.extend(vertices.iter().cloned());
        let law = AffineLaw {
            f: cr.z_gain.rows(0, nu).into_owned(),
            g: cr.z_offset.rows(0, nu).into_owned(),
        };
        parts.push((cr.polytope, vertices, law, None));
    }
    let domain = convex_hull(&all_vertices, tol)?;
    Ok(PwaLaw::from_regions(domain, parts, tol))
}
