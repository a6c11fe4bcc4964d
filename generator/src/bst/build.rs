//! Tree construction.
//!
//! 1. Collect the distinct region hyperplanes ([`distinct_hyperplanes`]).
//! 2. Decide, for every region and hyperplane, on which side the region lies: `Left`
//!    (`max a·x <= b`), `Right` (`min a·x >= b`) or `Both`, up to `tol.feasibility`. A
//!    linear function attains its extremes over a polytope at vertices, so the region's
//!    vertices decide (they are checked by the enumeration to satisfy every row within
//!    `tol.feasibility`, the same accuracy as an LP answer, at a fraction of the cost).
//! 3. Breadth-first from the root, whose cell is the whole space and whose candidates are
//!    all regions. At a node whose candidates share one law, emit a leaf. Otherwise
//!    re-decide every `Both` entry over `region ∩ cell` (from the vertices of that piece;
//!    the cell is the intersection of the half-spaces on the path), and choose the hyperplane minimising
//!    the larger side (a `Both` region counts on both sides); ties go to the smaller sum
//!    of both sides, then to the lower hyperplane index. Only hyperplanes with a region on
//!    each side qualify, so every split cuts the cell and the construction ends, at the
//!    latest, at the cells of the hyperplane arrangement, each inside one region.
//! 4. A region straddling the chosen hyperplane goes to both children, unless its piece
//!    on one side has a Chebyshev radius below `tol.feasibility` (empty or
//!    lower-dimensional inside the child's cell): then it is dropped from that child.

use std::collections::{BTreeSet, VecDeque};

use nalgebra::{DMatrix, DVector};

use super::hyperplanes::distinct_hyperplanes;
use super::{BstError, Limits, Node, Tree};
use crate::geometry::{Polytope, Tol};
use crate::pwa::{PwaLaw, Region};

/// Where a region lies with respect to a hyperplane `a·x = b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    /// `a·x <= b` on the whole region (up to tolerance).
    Left,
    /// `a·x >= b` on the whole region (up to tolerance).
    Right,
    /// The hyperplane cuts the region.
    Both,
}

/// A node still to be expanded.
struct Work {
    node: usize,
    depth: usize,
    /// Region indices.
    candidates: Vec<usize>,
    /// `sides[k][h]`: side of `candidates[k]` ∩ cell with respect to hyperplane `h`.
    sides: Vec<Vec<Side>>,
    /// `cut[k]`: the last split cut `candidates[k]`, so its piece shrank and its `Both`
    /// entries must be re-decided; the sides of an uncut piece are still exact.
    cut: Vec<bool>,
    /// The path: hyperplane index and `true` for the left (`a·x <= b`) half-space.
    cell: Vec<(usize, bool)>,
}

pub(super) fn build(law: &PwaLaw, tol: &Tol, limits: &Limits) -> Result<Tree, BstError> {
    if law.regions.is_empty() {
        return Err(BstError::NoRegions);
    }
    let planes = distinct_hyperplanes(law, tol);
    let nh = planes.len();

    let sides: Vec<Vec<Side>> = law
        .regions
        .iter()
        .map(|region| {
            planes
                .iter()
                .map(|p| side_of_points(&region.vertices, p, tol))
                .collect()
        })
        .collect();

    let mut nodes = vec![Node::Leaf { law: usize::MAX }];
    let mut queue = VecDeque::from([Work {
        node: 0,
        depth: 0,
        candidates: (0..law.regions.len()).collect(),
        cut: vec![false; law.regions.len()],
        sides,
        cell: Vec::new(),
    }]);
    let (mut depth, mut n_leaves) = (0, 0);

    while let Some(mut w) = queue.pop_front() {
        let laws: BTreeSet<usize> = w.candidates.iter().map(|&r| law.regions[r].law).collect();
        if laws.len() == 1 {
            let l = *laws
                .first()
                .expect("bug in icgen: a tree node has no regions");
            nodes[w.node] = Node::Leaf { law: l };
            n_leaves += 1;
            depth = depth.max(w.depth);
            continue;
        }
        if w.depth >= limits.max_depth {
            return Err(BstError::TooDeep {
                depth: w.depth,
                max_depth: limits.max_depth,
                n_candidates: w.candidates.len(),
            });
        }
        let mut on_path = vec![false; nh];
        for &(h, _) in &w.cell {
            on_path[h] = true;
        }

        // Re-decide straddling regions inside the cell.
        if !w.cell.is_empty() {
            for (k, &r) in w.candidates.iter().enumerate() {
                if !w.cut[k] || !(0..nh).any(|h| !on_path[h] && w.sides[k][h] == Side::Both) {
                    continue;
                }
                let piece = piece_vertices(&law.regions[r], &w.cell, &planes, tol)?;
                for h in 0..nh {
                    if !on_path[h] && w.sides[k][h] == Side::Both {
                        w.sides[k][h] = side_of_points(&piece, &planes[h], tol);
                    }
                }
            }
        }

        // The hyperplane minimising the larger side.
        let mut best: Option<(usize, usize, usize)> = None;
        for h in (0..nh).filter(|&h| !on_path[h]) {
            let (mut l, mut r) = (0, 0);
            for s in &w.sides {
                match s[h] {
                    Side::Left => l += 1,
                    Side::Right => r += 1,
                    Side::Both => {
                        l += 1;
                        r += 1;
                    }
                }
            }
            if l == 0 || r == 0 {
                continue;
            }
            let key = (l.max(r), l + r, h);
            if best.is_none_or(|b| key < b) {
                best = Some(key);
            }
        }
        let Some((_, _, h)) = best else {
            let mut laws: Vec<usize> = laws.into_iter().collect();
            laws.sort_unstable();
            return Err(BstError::Inseparable {
                depth: w.depth,
                regions: w.candidates.clone(),
                laws,
            });
        };

        if nodes.len() + 2 > limits.max_nodes {
            return Err(BstError::TooManyNodes {
                max_nodes: limits.max_nodes,
            });
        }
        let mut children = Vec::with_capacity(2);
        for go_left in [true, false] {
            let keep = if go_left { Side::Left } else { Side::Right };
            let mut cell = w.cell.clone();
            cell.push((h, go_left));
            let mut candidates = Vec::new();
            let mut child_sides = Vec::new();
            let mut cut = Vec::new();
            // The thickest dropped piece, kept if every piece is dropped.
            let mut thickest: Option<(f64, usize)> = None;
            for (k, &r) in w.candidates.iter().enumerate() {
                let s = w.sides[k][h];
                if s == keep {
                    candidates.push(r);
                    child_sides.push(w.sides[k].clone());
                    cut.push(false);
                } else if s == Side::Both {
                    let radius = piece_radius(&law.regions[r], &cell, &planes, tol)?;
                    if radius > tol.feasibility {
                        candidates.push(r);
                        child_sides.push(w.sides[k].clone());
                        cut.push(true);
                    } else if thickest.is_none_or(|(t, _)| radius > t) {
                        thickest = Some((radius, k));
                    }
                }
            }
            if candidates.is_empty() {
                let (_, k) = thickest.expect("bug in icgen: a split left a side without regions");
                candidates.push(w.candidates[k]);
                child_sides.push(w.sides[k].clone());
                cut.push(true);
            }
            nodes.push(Node::Leaf { law: usize::MAX });
            children.push(nodes.len() - 1);
            queue.push_back(Work {
                node: nodes.len() - 1,
                depth: w.depth + 1,
                candidates,
                sides: child_sides,
                cut,
                cell,
            });
        }
        nodes[w.node] = Node::Split {
            hyperplane: h,
            left: children[0],
            right: children[1],
        };
    }

    // Keep only the hyperplanes the tree tests, numbered in order of first use.
    let mut renumber = vec![usize::MAX; nh];
    let mut hyperplanes = Vec::new();
    for n in &mut nodes {
        if let Node::Split { hyperplane, .. } = n {
            if renumber[*hyperplane] == usize::MAX {
                renumber[*hyperplane] = hyperplanes.len();
                hyperplanes.push(planes[*hyperplane].clone());
            }
            *hyperplane = renumber[*hyperplane];
        }
    }
    let n_used_laws = law
        .regions
        .iter()
        .map(|r| r.law)
        .collect::<BTreeSet<_>>()
        .len();
    Ok(Tree {
        nx: law.nx,
        nu: law.nu,
        hyperplanes,
        nodes,
        depth,
        n_leaves,
        n_regions: law.regions.len(),
        n_laws: law.laws.len(),
        n_used_laws,
        n_distinct_hyperplanes: nh,
    })
}

/// Side of the polytope with vertices `points` with respect to `plane`, up to
/// `tol.feasibility`.
fn side_of_points(points: &[DVector<f64>], plane: &(DVector<f64>, f64), tol: &Tol) -> Side {
    let (a, b) = plane;
    let (lo, hi) = points
        .iter()
        .map(|v| a.dot(v))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
    if hi <= b + tol.feasibility {
        Side::Left
    } else if lo >= b - tol.feasibility {
        Side::Right
    } else {
        Side::Both
    }
}

/// Vertices of `region ∩ cell`.
fn piece_vertices(
    region: &Region,
    cell: &[(usize, bool)],
    planes: &[(DVector<f64>, f64)],
    tol: &Tol,
) -> Result<Vec<DVector<f64>>, BstError> {
    let (a, b) = region_in_cell(region, cell, planes);
    let n = a.ncols();
    let rows: Vec<(DVector<f64>, f64)> = (0..a.nrows())
        .map(|i| (a.row(i).transpose(), b[i]))
        .collect();
    Polytope::from_rows(n, &rows)
        .vertices(tol)
        .map_err(|source| BstError::Geometry {
            context: "enumerating the vertices of a region piece inside a tree cell".into(),
            source,
        })
}

/// The rows of `region ∩ cell` (the cell given by its path).
fn region_in_cell(
    region: &Region,
    cell: &[(usize, bool)],
    planes: &[(DVector<f64>, f64)],
) -> (DMatrix<f64>, DVector<f64>) {
    let (ra, rb) = (region.set.a(), region.set.b());
    let n = ra.ncols();
    let m = ra.nrows() + cell.len();
    let mut a = DMatrix::zeros(m, n);
    let mut b = DVector::zeros(m);
    a.rows_mut(0, ra.nrows()).copy_from(ra);
    b.rows_mut(0, ra.nrows()).copy_from(rb);
    for (i, &(h, left)) in cell.iter().enumerate() {
        let (c, d) = &planes[h];
        let s = if left { 1.0 } else { -1.0 };
        a.set_row(ra.nrows() + i, &(c.transpose() * s));
        b[ra.nrows() + i] = s * d;
    }
    (a, b)
}

/// Chebyshev radius of `region ∩ cell` (negative when empty).
fn piece_radius(
    region: &Region,
    cell: &[(usize, bool)],
    planes: &[(DVector<f64>, f64)],
    tol: &Tol,
) -> Result<f64, BstError> {
    let (a, b) = region_in_cell(region, cell, planes);
    let n = a.ncols();
    let rows: Vec<(DVector<f64>, f64)> = (0..a.nrows())
        .map(|i| (a.row(i).transpose(), b[i]))
        .collect();
    Polytope::from_rows(n, &rows)
        .chebyshev_ball(tol)
        .map(|ball| ball.radius)
        .map_err(|source| BstError::Geometry {
            context: "measuring a region piece inside a tree cell".into(),
            source,
        })
}
