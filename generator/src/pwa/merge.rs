//! Region merging: regions that share an affine control law are merged whenever their
//! union is convex, greedily in index order, so the result is deterministic. As in the
//! book (Ex. 4.2), only the control law counts: a merged region keeps the interpolation
//! coefficient c* only when all its parts have the same one (c* of the unmerged law is
//! still available for monitoring and for the certificate).

use nalgebra::DVector;

use super::{PwaLaw, Region, LAW_IDENTITY_EPS};
use crate::geometry::{convex_hull, GeometryError, Tol};

impl PwaLaw {
    /// Merges regions with identical laws whose union is convex. The union of two
    /// polytopes with disjoint interiors is convex exactly when the volume of their
    /// convex hull is the sum of their volumes.
    pub fn merged(&self, tol: &Tol) -> Result<PwaLaw, GeometryError> {
        let mut regions: Vec<(Region, f64)> = self
            .regions
            .iter()
            .map(|r| Ok((r.clone(), r.set.volume(tol)?)))
            .collect::<Result<_, GeometryError>>()?;
        // First, whole groups: all regions of one law whose union is convex become one
        // region (greedy pairwise merging can get stuck on an order-dependent pair).
        let mut laws_in_order: Vec<usize> = regions.iter().map(|(r, _)| r.law).collect();
        laws_in_order.dedup();
        let mut seen = Vec::new();
        for law in laws_in_order {
            if seen.contains(&law) {
                continue;
            }
            seen.push(law);
            let idx: Vec<usize> = (0..regions.len())
                .filter(|&i| regions[i].0.law == law)
                .collect();
            if idx.len() < 3 {
                continue;
            }
            let pts: Vec<DVector<f64>> = idx
                .iter()
                .flat_map(|&i| regions[i].0.vertices.clone())
                .collect();
            let hull = convex_hull(&pts, tol)?;
            let vol = hull.volume(tol)?;
            let sum: f64 = idx.iter().map(|&i| regions[i].1).sum();
            if (vol - sum).abs() <= MERGE_VOLUME_REL * sum.max(1.0) {
                let coefficient = idx
                    .iter()
                    .skip(1)
                    .try_fold(regions[idx[0]].0.clone(), |acc, &i| {
                        common_coefficient(&acc, &regions[i].0).map(|c| Region {
                            coefficient: Some(c),
                            ..acc
                        })
                    })
                    .and_then(|r| r.coefficient);
                let vertices = hull.vertices(tol)?;
                regions[idx[0]] = (
                    Region {
                        set: hull,
                        vertices,
                        law,
                        coefficient,
                    },
                    sum,
                );
                for &i in idx.iter().skip(1).rev() {
                    regions.remove(i);
                }
            }
        }
        loop {
            let mut merged_any = false;
            'outer: for i in 0..regions.len() {
                for j in i + 1..regions.len() {
                    if regions[i].0.law != regions[j].0.law {
                        continue;
                    }
                    let mut pts: Vec<DVector<f64>> = regions[i].0.vertices.clone();
                    pts.extend(regions[j].0.vertices.iter().cloned());
                    let hull = convex_hull(&pts, tol)?;
                    let vol = hull.volume(tol)?;
                    let sum = regions[i].1 + regions[j].1;
                    if (vol - sum).abs() <= MERGE_VOLUME_REL * sum.max(1.0) {
                        let vertices = hull.vertices(tol)?;
                        let region = Region {
                            set: hull,
                            vertices,
                            law: regions[i].0.law,
                            coefficient: common_coefficient(&regions[i].0, &regions[j].0),
                        };
                        regions[i] = (region, sum);
                        regions.remove(j);
                        merged_any = true;
                        break 'outer;
                    }
                }
            }
            if !merged_any {
                break;
            }
        }
        // Renumber the laws still in use, in order of first use.
        let mut used: Vec<usize> = Vec::new();
        for (r, _) in &regions {
            if !used.contains(&r.law) {
                used.push(r.law);
            }
        }
        let laws = used.iter().map(|&l| self.laws[l].clone()).collect();
        let regions = regions
            .into_iter()
            .map(|(mut r, _)| {
                r.law = used.iter().position(|&l| l == r.law).unwrap_or(0);
                r
            })
            .collect();
        Ok(PwaLaw {
            nx: self.nx,
            nu: self.nu,
            domain: self.domain.clone(),
            regions,
            laws,
            regions_before_merge: self.regions_before_merge,
        })
    }
}

/// Relative volume mismatch below which a union counts as convex.
const MERGE_VOLUME_REL: f64 = 1e-9;

fn common_coefficient(a: &Region, b: &Region) -> Option<(DVector<f64>, f64)> {
    match (&a.coefficient, &b.coefficient) {
        (Some((ga, ca)), Some((gb, cb)))
            if (ga - gb).amax() <= LAW_IDENTITY_EPS && (ca - cb).abs() <= LAW_IDENTITY_EPS =>
        {
            a.coefficient.clone()
        }
        _ => None,
    }
}
