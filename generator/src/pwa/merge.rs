//! Region merging: regions that share an affine control law are merged whenever their
//! union is convex, greedily in index order, so the result is deterministic. As in the
//! book (Ex. 4.2), only the control law counts: a merged region keeps the interpolation
//! coefficient c* only when all its parts have the same one (c* of the unmerged law is
//! still available for monitoring and for the certificate).
//!
//! Two polytopes `P`, `Q` with disjoint interiors have a convex union exactly when a
//! hyperplane `H` bounds both from opposite sides (`P ⊆ H⁻`, `Q ⊆ H⁺`, a row of each)
//! and every other row of `P` holds on `Q` and every other row of `Q` on `P`. Then
//! `E`, the intersection of those other rows, satisfies `E ∩ H⁻ = P ∩ rows(Q) = P` and
//! likewise `E ∩ H⁺ = Q`, so `E = P ∪ Q`; conversely a convex union is cut by the
//! hyperplane separating the parts into them, so that hyperplane bounds both and every
//! facet of the union is a facet of a part. Since rows hold on a polytope when they hold
//! on its vertices, the test needs only inner products — no hull, no LP — and the
//! facets and vertices of the union are those of the parts that pass the facet and
//! vertex tests of [`Incidence::from_candidate_rows`].

use std::collections::BTreeMap;

use nalgebra::DVector;

use super::{PwaLaw, Region};
use crate::geometry::{convex_hull, GeometryError, Incidence};
use crate::tol::MERGE_VOLUME_REL;
use crate::Tol;

impl PwaLaw {
    /// Merges regions with identical laws whose union is convex: first whole groups of
    /// one law, then pairs, always the first mergeable pair in index order.
    pub fn merged(&self, tol: &Tol) -> Result<PwaLaw, GeometryError> {
        let mut regions: Vec<Region> = self.regions.clone();
        merge_whole_groups(&mut regions, tol)?;
        let regions = merge_pairs(regions, tol)?;
        // Renumber the laws still in use, in order of first use.
        let mut used: Vec<usize> = Vec::new();
        for r in &regions {
            if !used.contains(&r.law) {
                used.push(r.law);
            }
        }
        let laws = used.iter().map(|&l| self.laws[l].clone()).collect();
        let regions = regions
            .into_iter()
            .map(|mut r| {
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
            coefficient_row: self.coefficient_row,
            regions_before_merge: self.regions_before_merge,
        })
    }
}

/// All regions of one law whose union is convex become one region, placed at the first
/// of them (greedy pairwise merging can get stuck: three triangles around an interior
/// point of a triangle have a convex union but no convex pair).
fn merge_whole_groups(regions: &mut Vec<Region>, tol: &Tol) -> Result<(), GeometryError> {
    let mut laws_in_order: Vec<usize> = regions.iter().map(|r| r.law).collect();
    laws_in_order.dedup();
    let mut seen = Vec::new();
    for law in laws_in_order {
        if seen.contains(&law) {
            continue;
        }
        seen.push(law);
        let idx: Vec<usize> = (0..regions.len())
            .filter(|&i| regions[i].law == law)
            .collect();
        if idx.len() < 3 || !group_may_be_convex(regions, &idx, tol) {
            continue;
        }
        let pts: Vec<DVector<f64>> = idx
            .iter()
            .flat_map(|&i| regions[i].vertices.clone())
            .collect();
        let hull = Incidence::of_points(&pts, tol)?;
        let vol = hull.volume();
        let mut sum = 0.0;
        for &i in &idx {
            sum += Incidence::of_points(&regions[i].vertices, tol)?.volume();
        }
        if (vol - sum).abs() > MERGE_VOLUME_REL * sum.max(1.0) {
            continue;
        }
        let coefficient = idx
            .iter()
            .skip(1)
            .try_fold(regions[idx[0]].clone(), |acc, &i| {
                common_coefficient(&acc, &regions[i], tol).map(|c| Region {
                    coefficient: Some(c),
                    ..acc
                })
            })
            .and_then(|r| r.coefficient);
        regions[idx[0]] = Region {
            set: convex_hull(&pts, tol)?,
            vertices: hull.vertices,
            law,
            coefficient,
        };
        for &i in idx.iter().skip(1).rev() {
            regions.remove(i);
        }
    }
    Ok(())
}

/// A necessary condition for the union of the regions `idx` to be convex, from inner
/// products only: a facet of the union is a facet of a part, so a region row that some
/// vertex of the group violates must be an inner wall, with the opposite row in another
/// region of the group. Most groups fail this, which spares them a hull.
fn group_may_be_convex(regions: &[Region], idx: &[usize], tol: &Tol) -> bool {
    idx.iter().all(|&i| {
        regions[i].set.rows().iter().all(|row| {
            let violated = idx.iter().any(|&j| {
                regions[j]
                    .vertices
                    .iter()
                    .any(|v| row.0.dot(v) - row.1 > tol.feasibility())
            });
            !violated
                || idx
                    .iter()
                    .any(|&j| j != i && opposite_row(&regions[j], row, tol).is_some())
        })
    })
}

/// Greedy pairwise merging: repeatedly merges the first pair `(i, j)`, `i < j`, in
/// lexicographic order whose union is convex; the merged region takes the place of `i`.
///
/// Only pairs involving the merged region can change status, so after a merge at `i` the
/// next first pair is either `(a, i)` for the smallest such `a < i`, or the first pair
/// `(i, j)`; scanning continues from there instead of from the start.
fn merge_pairs(regions: Vec<Region>, tol: &Tol) -> Result<Vec<Region>, GeometryError> {
    let mut live: Vec<Option<Region>> = regions.into_iter().map(Some).collect();
    // Live region indices by law, ascending: candidates never cross laws.
    let mut by_law: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, r) in live.iter().enumerate() {
        if let Some(r) = r {
            by_law.entry(r.law).or_default().push(i);
        }
    }
    fn region(live: &[Option<Region>], i: usize) -> &Region {
        live[i]
            .as_ref()
            .expect("bug in icgen: a merged-away region is still a candidate")
    }
    let mut i = 0;
    while i < live.len() {
        let Some(law) = live[i].as_ref().map(|r| r.law) else {
            i += 1;
            continue;
        };
        // Forward: the first j > i that merges with i.
        let mut merged_any = false;
        let candidates: Vec<usize> = by_law[&law].iter().copied().filter(|&j| j > i).collect();
        for j in candidates {
            if let Some(u) = union_if_convex(region(&live, i), region(&live, j), tol)? {
                live[i] = Some(u);
                live[j] = None;
                by_law.entry(law).or_default().retain(|&k| k != j);
                merged_any = true;
                break;
            }
        }
        if !merged_any {
            i += 1;
            continue;
        }
        // Backward: the merged region may now merge with an earlier one; that pair comes
        // first in the order, and the region it forms is scanned again.
        loop {
            let earlier: Vec<usize> = by_law[&law].iter().copied().filter(|&a| a < i).collect();
            let mut hit = None;
            for a in earlier {
                if let Some(u) = union_if_convex(region(&live, a), region(&live, i), tol)? {
                    hit = Some((a, u));
                    break;
                }
            }
            let Some((a, u)) = hit else { break };
            live[a] = Some(u);
            live[i] = None;
            by_law.entry(law).or_default().retain(|&k| k != i);
            i = a;
        }
    }
    Ok(live.into_iter().flatten().collect())
}

/// The row of `r` on the hyperplane of `row` with the opposite orientation.
fn opposite_row(r: &Region, row: &(DVector<f64>, f64), tol: &Tol) -> Option<usize> {
    let (a, b) = row;
    (0..r.set.n_rows()).find(|&k| {
        let (c, d) = r.set.row(k);
        (&c + a).amax() <= tol.redundancy() && (d + b).abs() <= tol.redundancy()
    })
}

/// `P ∪ Q` as one region when it is convex (see the module docs), else `None`.
fn union_if_convex(p: &Region, q: &Region, tol: &Tol) -> Result<Option<Region>, GeometryError> {
    let holds_on = |row: &(DVector<f64>, f64), r: &Region| {
        r.vertices
            .iter()
            .all(|v| row.0.dot(v) - row.1 <= tol.feasibility())
    };
    let p_rows = p.set.rows();
    for (k, wall) in p_rows.iter().enumerate() {
        let Some(l) = opposite_row(q, wall, tol) else {
            continue;
        };
        let q_rows = q.set.rows();
        let others_p: Vec<(DVector<f64>, f64)> = p_rows
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != k)
            .map(|(_, r)| r.clone())
            .collect();
        let others_q: Vec<(DVector<f64>, f64)> = q_rows
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != l)
            .map(|(_, r)| r.clone())
            .collect();
        if !(others_p.iter().all(|r| holds_on(r, q)) && others_q.iter().all(|r| holds_on(r, p))) {
            continue;
        }
        let mut points = p.vertices.clone();
        points.extend(q.vertices.iter().cloned());
        let mut rows = others_p;
        rows.extend(others_q);
        let inc = Incidence::from_candidate_rows(&points, &rows, tol)?;
        return Ok(Some(Region {
            set: inc.polytope(),
            vertices: inc.vertices,
            law: p.law,
            coefficient: common_coefficient(p, q, tol),
        }));
    }
    Ok(None)
}

fn common_coefficient(a: &Region, b: &Region, tol: &Tol) -> Option<(DVector<f64>, f64)> {
    match (&a.coefficient, &b.coefficient) {
        (Some((ga, ca)), Some((gb, cb)))
            if (ga - gb).amax() <= tol.law_identity() && (ca - cb).abs() <= tol.law_identity() =>
        {
            a.coefficient.clone()
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};

    use super::*;
    use crate::geometry::Polytope;
    use crate::pwa::{simplex_polytope, AffineLaw, RegionParts};

    fn law(g: f64) -> AffineLaw {
        AffineLaw {
            f: DMatrix::zeros(1, 2),
            g: DVector::from_element(1, g),
        }
    }

    fn square(x0: f64, y0: f64, g: f64) -> RegionParts {
        let set = Polytope::from_box(&[x0, y0], &[x0 + 1.0, y0 + 1.0]).unwrap();
        let vertices = set.vertices(&Tol::default()).unwrap();
        (set, vertices, law(g), None)
    }

    fn triangle(pts: [[f64; 2]; 3], g: f64) -> RegionParts {
        let xs: Vec<DVector<f64>> = pts.iter().map(|p| DVector::from_row_slice(p)).collect();
        let set = simplex_polytope(&xs, &Tol::default()).unwrap();
        (set, xs, law(g), None)
    }

    fn total_volume(l: &PwaLaw, tol: &Tol) -> f64 {
        l.regions.iter().map(|r| r.set.volume(tol).unwrap()).sum()
    }

    #[test]
    fn l_shape_merges_one_pair() {
        let tol = Tol::default();
        let domain = Polytope::from_box(&[0.0, 0.0], &[2.0, 2.0]).unwrap();
        let l = PwaLaw::from_regions(
            domain,
            vec![
                square(0.0, 0.0, 1.0),
                square(1.0, 0.0, 1.0),
                square(0.0, 1.0, 1.0),
            ],
            &Tol::default(),
        );
        let m = l.merged(&tol).unwrap();
        assert_eq!(m.regions.len(), 2);
        // The first pair in index order is merged: [0, 2] x [0, 1].
        assert_eq!(m.regions[0].vertices.len(), 4);
        assert!((m.regions[0].set.volume(&tol).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(m.regions[0].set.n_rows(), 4);
        assert!((total_volume(&m, &tol) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn different_laws_stay_apart() {
        let tol = Tol::default();
        let domain = Polytope::from_box(&[0.0, 0.0], &[2.0, 1.0]).unwrap();
        let l = PwaLaw::from_regions(
            domain,
            vec![square(0.0, 0.0, 1.0), square(1.0, 0.0, 2.0)],
            &Tol::default(),
        );
        assert_eq!(l.merged(&tol).unwrap().regions.len(), 2);
    }

    #[test]
    fn fan_around_an_interior_point_merges_as_a_group() {
        // No two of the three triangles have a convex union, all three do.
        let tol = Tol::default();
        let (a, b, c, o) = ([0.0, 0.0], [4.0, 0.0], [0.0, 4.0], [1.0, 1.0]);
        let domain =
            simplex_polytope(&[a, b, c].map(|p| DVector::from_row_slice(&p)), &tol).unwrap();
        let l = PwaLaw::from_regions(
            domain,
            vec![
                triangle([a, b, o], 1.0),
                triangle([b, c, o], 1.0),
                triangle([c, a, o], 1.0),
            ],
            &Tol::default(),
        );
        let m = l.merged(&tol).unwrap();
        assert_eq!(m.regions.len(), 1);
        assert_eq!(m.regions[0].vertices.len(), 3);
        assert_eq!(m.regions[0].set.n_rows(), 3);
        assert!((total_volume(&m, &tol) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn union_drops_the_wall_and_the_vertices_on_it() {
        // Two triangles of a square: the diagonal goes, the four corners stay.
        let tol = Tol::default();
        let p = triangle([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], 1.0);
        let q = triangle([[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]], 1.0);
        let domain = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
        let l = PwaLaw::from_regions(domain.clone(), vec![p, q], &Tol::default());
        let m = l.merged(&tol).unwrap();
        assert_eq!(m.regions.len(), 1);
        assert!(m.regions[0].set.set_eq(&domain, &tol).unwrap());
        assert_eq!(m.regions[0].vertices.len(), 4);
        // A point set with an interior point and a redundant candidate row.
        let pts: Vec<DVector<f64>> = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.5, 0.5]]
            .iter()
            .map(|p| DVector::from_row_slice(p))
            .collect();
        let mut rows = domain.rows();
        let s = 0.5f64.sqrt();
        rows.push((DVector::from_row_slice(&[s, s]), 2.0 * s));
        let inc = Incidence::from_candidate_rows(&pts, &rows, &tol).unwrap();
        assert_eq!(inc.facets.len(), 4);
        assert_eq!(inc.vertices.len(), 4);
        assert!(inc.facet_vertices.iter().all(|f| f.len() == 2));
        assert!((inc.volume() - 1.0).abs() < 1e-12);
    }
}
