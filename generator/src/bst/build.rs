//! Tree construction.
//!
//! 1. Collect the distinct region hyperplanes ([`distinct_hyperplanes`]).
//! 2. Decide, for every region and hyperplane, on which side the region lies: `Left`
//!    (`max a·x <= b`), `Right` (`min a·x >= b`) or `Both`, up to `tol.feasibility()`. A
//!    linear function attains its extremes over a polytope at vertices, so the region's
//!    vertices decide (they are checked by the enumeration to satisfy every row within
//!    `tol.feasibility()`, the same accuracy as an LP answer, at a fraction of the cost).
//! 3. Breadth-first from the root, whose cell is the whole space and whose candidates are
//!    all regions. At a node whose candidates share one law, emit a leaf. Otherwise
//!    re-decide every `Both` entry over `region ∩ cell` (from the vertices of that piece;
//!    the cell is the intersection of the half-spaces on the path), and choose the hyperplane minimising
//!    the larger side (a `Both` region counts on both sides); ties go to the smaller sum
//!    of both sides, then to the lower hyperplane index. Only hyperplanes with a region on
//!    each side qualify, so every split cuts the cell and the construction ends, at the
//!    latest, at the cells of the hyperplane arrangement, each inside one region. A
//!    hyperplane that does not qualify at a node never does below it, so each node
//!    passes on only the hyperplanes that still may.
//! 4. A region straddling the chosen hyperplane goes to both children, unless its piece
//!    on one side has a Chebyshev radius below `tol.feasibility()` (empty or
//!    lower-dimensional inside the child's cell): then it is dropped from that child.

use std::collections::BTreeSet;
use std::sync::Arc;

use nalgebra::DVector;
use rayon::prelude::*;

use super::hyperplanes::distinct_hyperplanes;
use super::{BstError, Limits, Node, Tree};
use crate::geometry::{GeometryError, Polytope};
use crate::pwa::PwaLaw;
use crate::Tol;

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

/// A region at a node, with what is known about its piece `region ∩ cell`.
struct Candidate {
    region: usize,
    /// `sides[j]`: side of the piece with respect to hyperplane `live[j]` of the node.
    sides: Vec<Side>,
    /// An H-representation of the piece: the region's rows and those of the path, pruned
    /// to the rows that touch the piece whenever its vertices are computed (a row that
    /// holds strictly at every vertex of a polytope is implied by the others, and stays
    /// so in every sub-piece), so enumerations deeper in the tree stay small.
    rows: Arc<Vec<(DVector<f64>, f64)>>,
    /// Vertices of the piece known without an enumeration: those of the last enumerated
    /// (or the whole region) that every later split kept strictly inside. When they
    /// already straddle a hyperplane, so does the piece.
    known: Arc<Vec<DVector<f64>>>,
    /// The last split cut the piece, so it shrank and its `Both` entries must be
    /// re-decided; the sides of an uncut piece are still exact.
    cut: bool,
}

/// A node still to be expanded.
struct Work {
    depth: usize,
    /// The hyperplanes that may still split, ascending: not on the path, and with
    /// candidates on both sides at the parent. A hyperplane with every candidate on one
    /// side stays so below (candidates only drop out, and only `Both` entries change),
    /// so it is dropped for good, with its side entries.
    live: Vec<usize>,
    candidates: Vec<Candidate>,
}

/// What a node becomes.
enum Expansion {
    Leaf {
        law: usize,
        depth: usize,
    },
    Split {
        hyperplane: usize,
        children: [Work; 2],
    },
}

pub(super) fn build(law: &PwaLaw, tol: &Tol, limits: &Limits) -> Result<Tree, BstError> {
    if law.regions.is_empty() {
        return Err(BstError::NoRegions);
    }
    let planes = distinct_hyperplanes(law, tol);
    let nh = planes.len();

    let root = Work {
        depth: 0,
        live: (0..nh).collect(),
        candidates: law
            .regions
            .par_iter()
            .enumerate()
            .map(|(r, region)| Candidate {
                region: r,
                sides: planes
                    .iter()
                    .map(|p| side_of_points(&region.vertices, p, tol))
                    .collect(),
                rows: Arc::new(region.set.rows()),
                known: Arc::new(region.vertices.clone()),
                cut: false,
            })
            .collect(),
    };

    // Breadth-first, one level at a time: the nodes of a level are expanded
    // independently, then numbered in order, so the tree is the same as with a queue.
    let mut nodes = vec![Node::Leaf { law: usize::MAX }];
    let mut level = vec![(0usize, root)];
    let (mut depth, mut n_leaves) = (0, 0);
    while !level.is_empty() {
        // Both cores; `collect` keeps the level's order, so the tree does not depend on
        // the schedule.
        let expansions: Vec<(usize, Result<Expansion, BstError>)> = level
            .into_par_iter()
            .map(|(id, w)| (id, expand(w, law, &planes, tol, limits)))
            .collect();
        let mut next = Vec::new();
        for (id, expansion) in expansions {
            match expansion? {
                Expansion::Leaf { law, depth: d } => {
                    nodes[id] = Node::Leaf { law };
                    n_leaves += 1;
                    depth = depth.max(d);
                }
                Expansion::Split {
                    hyperplane,
                    children: [left, right],
                } => {
                    if nodes.len() + 2 > limits.max_nodes {
                        return Err(BstError::TooManyNodes {
                            max_nodes: limits.max_nodes,
                        });
                    }
                    let (l, r) = (nodes.len(), nodes.len() + 1);
                    nodes.push(Node::Leaf { law: usize::MAX });
                    nodes.push(Node::Leaf { law: usize::MAX });
                    nodes[id] = Node::Split {
                        hyperplane,
                        left: l,
                        right: r,
                    };
                    next.push((l, left));
                    next.push((r, right));
                }
            }
        }
        level = next;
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
    let tables = super::leaves::tables(law.nx, &hyperplanes, &nodes, &law.domain, tol)?;
    Ok(Tree {
        nx: law.nx,
        n_out: law.n_out(),
        hyperplanes,
        nodes,
        depth,
        n_leaves,
        n_regions: law.regions.len(),
        n_laws: law.laws.len(),
        n_used_laws,
        n_distinct_hyperplanes: nh,
        tables,
    })
}

/// Expands one node: a leaf when its candidates share one law, else the split
/// minimising the larger side, with the candidates of both children.
fn expand(
    mut w: Work,
    law: &PwaLaw,
    planes: &[(DVector<f64>, f64)],
    tol: &Tol,
    limits: &Limits,
) -> Result<Expansion, BstError> {
    let laws: BTreeSet<usize> = w
        .candidates
        .iter()
        .map(|c| law.regions[c.region].law)
        .collect();
    if laws.len() == 1 {
        let l = *laws
            .first()
            .expect("bug in icgen: a tree node has no regions");
        return Ok(Expansion::Leaf {
            law: l,
            depth: w.depth,
        });
    }
    if w.depth >= limits.max_depth {
        return Err(BstError::TooDeep {
            depth: w.depth,
            max_depth: limits.max_depth,
            n_candidates: w.candidates.len(),
        });
    }
    // Re-decide the straddling pieces the last split cut.
    for c in w.candidates.iter_mut().filter(|c| c.cut) {
        let confirmed = |s: &Side, h: usize| {
            *s != Side::Both || side_of_points(&c.known, &planes[h], tol) == Side::Both
        };
        if c.sides.iter().zip(&w.live).all(|(s, &h)| confirmed(s, h)) {
            continue;
        }
        let piece = match piece_vertices(&c.rows, law.nx, tol) {
            Ok(v) => v,
            // A piece kept only because every piece on its side was thinner than the
            // tolerance may be empty in floating point; its old sides remain valid
            // (they describe a larger set).
            Err(BstError::Geometry {
                source: GeometryError::Empty(_),
                ..
            }) => continue,
            Err(e) => return Err(e),
        };
        for (s, &h) in c.sides.iter_mut().zip(&w.live) {
            if *s == Side::Both {
                *s = side_of_points(&piece, &planes[h], tol);
            }
        }
        let touching: Vec<(DVector<f64>, f64)> = c
            .rows
            .iter()
            .filter(|(a, b)| {
                piece
                    .iter()
                    .any(|v| (a.dot(v) - b).abs() <= tol.feasibility())
            })
            .cloned()
            .collect();
        c.rows = Arc::new(touching);
        c.known = Arc::new(piece);
    }

    // The hyperplane minimising the larger side. Counted candidate by candidate, so
    // that each pass runs along one contiguous row of sides.
    let n_live = w.live.len();
    let mut n_left = vec![0usize; n_live];
    let mut n_right = vec![0usize; n_live];
    for c in &w.candidates {
        for ((l, r), s) in n_left.iter_mut().zip(n_right.iter_mut()).zip(&c.sides) {
            *l += usize::from(*s != Side::Right);
            *r += usize::from(*s != Side::Left);
        }
    }
    let mut best: Option<(usize, usize, usize, usize)> = None;
    let mut still_live = Vec::with_capacity(n_live);
    for (j, &h) in w.live.iter().enumerate() {
        let (l, r) = (n_left[j], n_right[j]);
        if l == 0 || r == 0 {
            continue;
        }
        still_live.push(j);
        let key = (l.max(r), l + r, h, j);
        if best.is_none_or(|b| key < b) {
            best = Some(key);
        }
    }
    let Some((_, _, h, chosen)) = best else {
        let mut laws: Vec<usize> = laws.into_iter().collect();
        laws.sort_unstable();
        return Err(BstError::Inseparable {
            depth: w.depth,
            regions: w.candidates.iter().map(|c| c.region).collect(),
            laws,
        });
    };

    // The children's live hyperplanes, and their side entries.
    let kept: Vec<usize> = still_live.into_iter().filter(|&j| j != chosen).collect();
    let child_live: Vec<usize> = kept.iter().map(|&j| w.live[j]).collect();
    let compress = |sides: &[Side]| -> Vec<Side> { kept.iter().map(|&j| sides[j]).collect() };
    let mut children = Vec::with_capacity(2);
    for go_left in [true, false] {
        let keep = if go_left { Side::Left } else { Side::Right };
        let (a, b) = &planes[h];
        let half_space = if go_left { (a.clone(), *b) } else { (-a, -*b) };
        let mut candidates = Vec::new();
        // The thickest dropped piece, kept if every piece is dropped.
        let mut thickest: Option<(f64, Candidate)> = None;
        for c in &w.candidates {
            let s = c.sides[chosen];
            if s == keep {
                candidates.push(Candidate {
                    region: c.region,
                    sides: compress(&c.sides),
                    rows: Arc::clone(&c.rows),
                    known: Arc::clone(&c.known),
                    cut: false,
                });
            } else if s == Side::Both {
                let mut rows = (*c.rows).clone();
                rows.push(half_space.clone());
                let radius = piece_radius(&rows, law.nx, tol)?;
                // Vertices strictly inside the kept half-space stay vertices.
                let (a, b) = &half_space;
                let known: Vec<DVector<f64>> = c
                    .known
                    .iter()
                    .filter(|v| a.dot(v) - b < -tol.feasibility())
                    .cloned()
                    .collect();
                let child = Candidate {
                    region: c.region,
                    sides: compress(&c.sides),
                    rows: Arc::new(rows),
                    known: Arc::new(known),
                    cut: true,
                };
                if radius > tol.feasibility() {
                    candidates.push(child);
                } else if thickest.as_ref().is_none_or(|(t, _)| radius > *t) {
                    thickest = Some((radius, child));
                }
            }
        }
        if candidates.is_empty() {
            let (_, c) = thickest.expect("bug in icgen: a split left a side without regions");
            candidates.push(c);
        }
        children.push(Work {
            depth: w.depth + 1,
            live: child_live.clone(),
            candidates,
        });
    }
    let right = children.pop().expect("bug in icgen: two children");
    let left = children.pop().expect("bug in icgen: two children");
    Ok(Expansion::Split {
        hyperplane: h,
        children: [left, right],
    })
}

/// Side of the polytope with vertices `points` with respect to `plane`, up to
/// `tol.feasibility()`.
fn side_of_points(points: &[DVector<f64>], plane: &(DVector<f64>, f64), tol: &Tol) -> Side {
    let (a, b) = plane;
    let a = a.as_slice();
    let (lo, hi) = points
        .iter()
        .map(|v| a.iter().zip(v.as_slice()).map(|(x, y)| x * y).sum::<f64>())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
    if hi <= b + tol.feasibility() {
        Side::Left
    } else if lo >= b - tol.feasibility() {
        Side::Right
    } else {
        Side::Both
    }
}

/// Vertices of the piece `{x : a·x <= b for every row}` in `R^nx`.
fn piece_vertices(
    rows: &[(DVector<f64>, f64)],
    nx: usize,
    tol: &Tol,
) -> Result<Vec<DVector<f64>>, BstError> {
    Polytope::from_rows(nx, rows)
        .vertices(tol)
        .map_err(|source| BstError::Geometry {
            context: "enumerating the vertices of a region piece inside a tree cell".into(),
            source,
        })
}

/// Chebyshev radius of the piece `{x : a·x <= b for every row}` (negative when empty).
fn piece_radius(rows: &[(DVector<f64>, f64)], nx: usize, tol: &Tol) -> Result<f64, BstError> {
    Polytope::from_rows(nx, rows)
        .chebyshev_ball(tol)
        .map(|ball| ball.radius)
        .map_err(|source| BstError::Geometry {
            context: "measuring a region piece inside a tree cell".into(),
            source,
        })
}
