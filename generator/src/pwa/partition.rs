//! The partition part of the certificate: the regions of a law lie in its domain, their
//! interiors are pairwise disjoint, and their volumes add up to the domain's.
//!
//! Together these prove that the regions cover the domain up to a set of measure at
//! most `COVERAGE_REL` of the domain's volume: a region outside the domain is caught by
//! its vertices, an overlap by a ball inside two regions, and (with both excluded) a
//! gap by the missing volume. The vertex conditions of the certificate then hold at
//! every state the regions cover.

use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;

use super::{PwaLaw, Violation};
use crate::geometry::{hull_volume, GeometryError};
use crate::tol::COVERAGE_REL;
use crate::Tol;

/// What the partition check measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Partition {
    /// Volume of the domain.
    pub domain_volume: f64,
    /// Sum of the volumes of the regions.
    pub regions_volume: f64,
    /// Pairs of regions whose bounding boxes meet, each tested for a common interior
    /// point by one LP (the Chebyshev ball of their intersection).
    pub pairs_tested: usize,
    /// The largest ball found inside two regions at once (0 when none has a positive
    /// radius): an overlap when above the containment tolerance.
    pub largest_overlap: f64,
}

/// Checks that the regions of `law` partition its domain; appends the failures to
/// `violations`.
pub(super) fn check_partition(
    law: &PwaLaw,
    violations: &mut Vec<Violation>,
    tol: &Tol,
) -> Result<Partition, GeometryError> {
    let regions = &law.regions;
    // Every region inside the domain: its vertices are.
    for (ri, r) in regions.iter().enumerate() {
        if let Some((v, by)) = r
            .vertices
            .iter()
            .map(|v| (v, law.domain.max_violation(v)))
            .filter(|(_, by)| *by > tol.containment())
            .max_by(|a, b| a.1.total_cmp(&b.1))
        {
            violations.push(Violation {
                region: ri,
                vertex: v.iter().copied().collect(),
                what: "the region reaches outside the domain".into(),
                amount: by,
            });
        }
    }
    // Volumes (each region's from its vertices: a triangulation of their hull).
    let volumes = regions
        .par_iter()
        .map(|r| hull_volume(&r.vertices, tol))
        .collect::<Result<Vec<f64>, GeometryError>>()?;
    let regions_volume: f64 = volumes.iter().sum();
    let domain_volume = law.domain.volume(tol)?;
    let gap = domain_volume - regions_volume;
    if gap.abs() > COVERAGE_REL * domain_volume {
        violations.push(Violation {
            region: usize::MAX,
            vertex: Vec::new(),
            what: format!(
                "the regions' volumes add up to {regions_volume:.6e}, the domain's is \
                 {domain_volume:.6e}: the regions {} the domain",
                if gap > 0.0 {
                    "leave gaps in"
                } else {
                    "overlap or exceed"
                }
            ),
            amount: gap.abs() / domain_volume.max(f64::MIN_POSITIVE),
        });
    }
    // Overlaps: pairs whose bounding boxes meet, by a sweep along the first coordinate.
    let boxes: Vec<(DVector<f64>, DVector<f64>)> = regions
        .iter()
        .map(|r| bounding_box(&r.vertices, law.nx))
        .collect();
    let mut order: Vec<usize> = (0..regions.len()).collect();
    order.sort_by(|&i, &j| boxes[i].0[0].total_cmp(&boxes[j].0[0]));
    let slack = tol.containment();
    let mut pairs = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if boxes[j].0[0] > boxes[i].1[0] - slack {
                break;
            }
            let meet = (0..law.nx).all(|d| {
                boxes[i].0[d] < boxes[j].1[d] - slack && boxes[j].0[d] < boxes[i].1[d] - slack
            });
            if meet {
                pairs.push((i.min(j), i.max(j)));
            }
        }
    }
    pairs.sort_unstable();
    let radii = pairs
        .par_iter()
        .map(|&(i, j)| {
            let both = regions[i].set.intersect(&regions[j].set)?;
            Ok(both.chebyshev_ball(tol)?.radius)
        })
        .collect::<Result<Vec<f64>, GeometryError>>()?;
    let mut largest_overlap: f64 = 0.0;
    for (&(i, j), &r) in pairs.iter().zip(&radii) {
        largest_overlap = largest_overlap.max(r);
        if r > tol.containment() {
            violations.push(Violation {
                region: i,
                vertex: Vec::new(),
                what: format!("regions {i} and {j} overlap: a ball of radius {r:.3e} lies in both"),
                amount: r,
            });
        }
    }
    Ok(Partition {
        domain_volume,
        regions_volume,
        pairs_tested: pairs.len(),
        largest_overlap,
    })
}

/// The componentwise bounds of a point set.
fn bounding_box(points: &[DVector<f64>], n: usize) -> (DVector<f64>, DVector<f64>) {
    let mut lo = DVector::from_element(n, f64::INFINITY);
    let mut hi = DVector::from_element(n, f64::NEG_INFINITY);
    for p in points {
        for d in 0..n {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}
