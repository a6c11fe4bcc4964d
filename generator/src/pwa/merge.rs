//! Region merging: regions that share an affine control law are merged whenever their
//! union is convex, into as few regions as possible, deterministically. As in the book
//! (Ex. 4.2), only the control law counts: a merged region keeps the interpolation
//! coefficient c* only when all its parts have the same one (c* of the unmerged law is
//! still available for monitoring and for the certificate).
//!
//! In the spirit of optimal complexity reduction (Geyer, Torrisi, Morari; the book's
//! ref. [45]), each group of regions with one law is partitioned exactly: the candidate
//! blocks are the connected unions of regions of the group (neighbours share a wall)
//! whose union is convex (the hull's volume equals the sum of the parts'), and a
//! branch-and-bound search over exact covers of the group by such blocks finds one with
//! the fewest blocks. The blocks are unions of whole regions, so the result is still a
//! partition of the domain. A group whose candidate blocks or search nodes exceed the
//! work caps (`MERGE_MAX_BLOCKS`, `MERGE_MAX_NODES`) falls back to the greedy merge
//! below; the exact search is never worse than the greedy one, which is one of the
//! covers it considers.
//!
//! The greedy merge: whole groups of one law when their union is convex, then pairs,
//! always the first mergeable pair in index order.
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
use crate::geometry::{convex_hull, hull_volume, GeometryError, Incidence};
use crate::tol::MERGE_VOLUME_REL;
use crate::Tol;

impl PwaLaw {
    /// Merges regions with identical laws whose union is convex into as few regions as
    /// the exact search finds (module docs); groups beyond its work caps are merged
    /// greedily: first whole groups of one law, then pairs, always the first mergeable
    /// pair in index order.
    pub fn merged(&self, tol: &Tol) -> Result<PwaLaw, GeometryError> {
        let mut regions = merge_groups_exactly(&self.regions, tol)?;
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

/// Most candidate blocks (convex unions of connected regions) tested per group before the
/// exact partition gives up on it; most groups of the book's examples have fewer than 100.
const MERGE_MAX_BLOCKS: usize = 4096;

/// Most nodes of the branch-and-bound search for the fewest blocks, per group.
const MERGE_MAX_NODES: usize = 200_000;

/// Groups of one law, each partitioned into the fewest convex unions of its regions when
/// the search finishes within the work caps, and left as they are otherwise (for the
/// greedy merge). A merged region takes the place of its first part; the others go.
fn merge_groups_exactly(regions: &[Region], tol: &Tol) -> Result<Vec<Region>, GeometryError> {
    let mut groups: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, r) in regions.iter().enumerate() {
        groups.entry(r.law).or_default().push(i);
    }
    let mut replaced: Vec<Option<Region>> = regions.iter().cloned().map(Some).collect();
    for idx in groups.values() {
        if idx.len() < 2 || idx.len() > 64 {
            continue;
        }
        let Some(blocks) = fewest_convex_blocks(regions, idx, tol)? else {
            continue;
        };
        for block in blocks {
            let parts: Vec<usize> = (0..idx.len())
                .filter(|&k| block & (1u64 << k) != 0)
                .map(|k| idx[k])
                .collect();
            if parts.len() < 2 {
                continue;
            }
            let merged = union_of(regions, &parts, tol)?;
            replaced[parts[0]] = Some(merged);
            for &i in &parts[1..] {
                replaced[i] = None;
            }
        }
    }
    Ok(replaced.into_iter().flatten().collect())
}

/// The regions `parts` (whose union is convex) as one region: the hull, with c* when all
/// parts share it.
fn union_of(regions: &[Region], parts: &[usize], tol: &Tol) -> Result<Region, GeometryError> {
    let pts: Vec<DVector<f64>> = parts
        .iter()
        .flat_map(|&i| regions[i].vertices.clone())
        .collect();
    let hull = Incidence::of_points(&pts, tol)?;
    let coefficient = parts
        .iter()
        .skip(1)
        .try_fold(regions[parts[0]].clone(), |acc, &i| {
            common_coefficient(&acc, &regions[i], tol).map(|c| Region {
                coefficient: Some(c),
                ..acc
            })
        })
        .and_then(|r| r.coefficient);
    Ok(Region {
        set: convex_hull(&pts, tol)?,
        vertices: hull.vertices,
        law: regions[parts[0]].law,
        coefficient,
    })
}

/// The fewest blocks (bit masks over positions in `idx`) that partition the group `idx`
/// into convex unions of its regions, or `None` past the work caps.
fn fewest_convex_blocks(
    regions: &[Region],
    idx: &[usize],
    tol: &Tol,
) -> Result<Option<Vec<u64>>, GeometryError> {
    let k = idx.len();
    // Neighbours: a row of one region is the opposite of a row of the other (a superset
    // of the regions sharing a wall, which is all connectivity needs).
    let adj: Vec<u64> = (0..k)
        .map(|a| {
            (0..k)
                .filter(|&b| {
                    b != a
                        && regions[idx[a]]
                            .set
                            .rows()
                            .iter()
                            .any(|row| opposite_row(&regions[idx[b]], row, tol).is_some())
                })
                .fold(0u64, |m, b| m | (1u64 << b))
        })
        .collect();
    let mut connected = Vec::new();
    if !connected_subsets(&adj, MERGE_MAX_BLOCKS, &mut connected) {
        return Ok(None);
    }
    let volumes: Vec<f64> = idx
        .iter()
        .map(|&i| hull_volume(&regions[i].vertices, tol))
        .collect::<Result<_, _>>()?;
    let mut blocks: Vec<u64> = (0..k).map(|b| 1u64 << b).collect();
    for mask in connected {
        let members: Vec<usize> = (0..k)
            .filter(|&b| mask & (1u64 << b) != 0)
            .map(|b| idx[b])
            .collect();
        if !group_may_be_convex(regions, &members, tol) {
            continue;
        }
        let pts: Vec<DVector<f64>> = members
            .iter()
            .flat_map(|&i| regions[i].vertices.clone())
            .collect();
        let sum: f64 = (0..k)
            .filter(|&b| mask & (1u64 << b) != 0)
            .map(|b| volumes[b])
            .sum();
        let vol = hull_volume(&pts, tol)?;
        if (vol - sum).abs() <= MERGE_VOLUME_REL * sum.max(1.0) {
            blocks.push(mask);
        }
    }
    Ok(exact_cover(k, &blocks, MERGE_MAX_NODES))
}

/// Every connected subset of at least two nodes of the graph `adj` (bit masks, at most
/// 64 nodes), each once (Wernicke's ESU enumeration: a subset grows from its smallest
/// node by exclusive neighbours above it). `false` when there are more than `cap`.
fn connected_subsets(adj: &[u64], cap: usize, out: &mut Vec<u64>) -> bool {
    fn grow(
        sub: u64,
        nbhd: u64,
        mut ext: u64,
        above: u64,
        adj: &[u64],
        cap: usize,
        out: &mut Vec<u64>,
    ) -> bool {
        if sub.count_ones() >= 2 {
            if out.len() >= cap {
                return false;
            }
            out.push(sub);
        }
        while ext != 0 {
            let w = ext.trailing_zeros() as usize;
            ext &= ext - 1;
            let new = adj[w] & above & !sub & !nbhd;
            if !grow(
                sub | (1u64 << w),
                nbhd | adj[w],
                ext | new,
                above,
                adj,
                cap,
                out,
            ) {
                return false;
            }
        }
        true
    }
    let k = adj.len();
    (0..k).all(|v| {
        let above = if v + 1 >= 64 { 0 } else { !0u64 << (v + 1) };
        let above = above & if k >= 64 { !0 } else { (1u64 << k) - 1 };
        grow(1u64 << v, adj[v], adj[v] & above, above, adj, cap, out)
    })
}

/// The fewest `blocks` (bit masks over `k` items, the singletons among them) that cover
/// every item exactly once, by branch and bound: the lowest uncovered item is covered
/// next, by its blocks from the largest down; a branch stops when even blocks of the
/// largest size could not beat the best cover. `None` past `max_nodes` nodes.
fn exact_cover(k: usize, blocks: &[u64], max_nodes: usize) -> Option<Vec<u64>> {
    let mut by_item: Vec<Vec<u64>> = vec![Vec::new(); k];
    for &b in blocks {
        let first = b.trailing_zeros() as usize;
        by_item[first].push(b);
    }
    for list in &mut by_item {
        // Largest first, ties by mask: a deterministic order.
        list.sort_by(|a, b| b.count_ones().cmp(&a.count_ones()).then(a.cmp(b)));
        list.dedup();
    }
    let largest = blocks.iter().map(|b| b.count_ones()).max().unwrap_or(1) as usize;
    struct Search<'a> {
        by_item: &'a [Vec<u64>],
        all: u64,
        largest: usize,
        nodes: usize,
        max_nodes: usize,
        best: Option<Vec<u64>>,
        chosen: Vec<u64>,
    }
    impl Search<'_> {
        fn run(&mut self, covered: u64) -> bool {
            self.nodes += 1;
            if self.nodes > self.max_nodes {
                return false;
            }
            if covered == self.all {
                if self
                    .best
                    .as_ref()
                    .is_none_or(|b| self.chosen.len() < b.len())
                {
                    self.best = Some(self.chosen.clone());
                }
                return true;
            }
            let left = (self.all & !covered).count_ones() as usize;
            let bound = self.chosen.len() + left.div_ceil(self.largest);
            if self.best.as_ref().is_some_and(|b| bound >= b.len()) {
                return true;
            }
            // A block is filed under its lowest item, so the lowest uncovered item is
            // covered by one of its own blocks.
            let item = (!covered & self.all).trailing_zeros() as usize;
            for &b in &self.by_item[item] {
                if b & covered != 0 {
                    continue;
                }
                self.chosen.push(b);
                let ok = self.run(covered | b);
                self.chosen.pop();
                if !ok {
                    return false;
                }
            }
            true
        }
    }
    let mut search = Search {
        by_item: &by_item,
        all: if k >= 64 { !0 } else { (1u64 << k) - 1 },
        largest,
        nodes: 0,
        max_nodes,
        best: None,
        chosen: Vec::new(),
    };
    if search.run(0) {
        search.best
    } else {
        None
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
        let vol = hull.hull_volume_of(&pts, tol)?;
        let mut sum = 0.0;
        for &i in &idx {
            sum += hull_volume(&regions[i].vertices, tol)?;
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
    fn exact_partition_beats_greedy_pairs() {
        // A plus without its right arm: middle, left, top, bottom. Greedy merges the
        // first convex pair (middle, left) and is stuck with three regions; the column
        // bottom–middle–top plus the left square is two.
        let tol = Tol::default();
        let domain = Polytope::from_box(&[0.0, 0.0], &[2.0, 3.0]).unwrap();
        let l = PwaLaw::from_regions(
            domain,
            vec![
                square(1.0, 1.0, 1.0),
                square(0.0, 1.0, 1.0),
                square(1.0, 2.0, 1.0),
                square(1.0, 0.0, 1.0),
            ],
            &tol,
        );
        let m = l.merged(&tol).unwrap();
        assert_eq!(m.regions.len(), 2);
        let column = Polytope::from_box(&[1.0, 0.0], &[2.0, 3.0]).unwrap();
        assert!(m.regions[0].set.set_eq(&column, &tol).unwrap());
        assert_eq!(m.regions[0].vertices.len(), 4);
        assert!((total_volume(&m, &tol) - 4.0).abs() < 1e-12);
        // The greedy merge alone would have left three.
        let mut greedy = l.regions.clone();
        merge_whole_groups(&mut greedy, &tol).unwrap();
        assert_eq!(merge_pairs(greedy, &tol).unwrap().len(), 3);
    }

    #[test]
    fn connected_subsets_and_exact_covers_of_small_graphs() {
        // A path 0 – 1 – 2: {0,1}, {1,2}, {0,1,2}, each once.
        let adj = [0b010, 0b101, 0b010];
        let mut out = Vec::new();
        assert!(connected_subsets(&adj, 100, &mut out));
        out.sort_unstable();
        assert_eq!(out, vec![0b011, 0b110, 0b111]);
        let mut capped = Vec::new();
        assert!(!connected_subsets(&adj, 2, &mut capped));
        // Items 0..4 with blocks {0,1}, {1,2,3} and singletons: taking {0,1} first leaves
        // three blocks; the fewest exact cover is {0} + {1,2,3}.
        let blocks = [0b0001, 0b0010, 0b0100, 0b1000, 0b0011, 0b1110];
        let mut cover = exact_cover(4, &blocks, 1000).unwrap();
        cover.sort_unstable();
        assert_eq!(cover, vec![0b0001, 0b1110]);
        assert!(exact_cover(4, &blocks, 1).is_none());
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
