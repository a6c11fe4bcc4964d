//! Per-leaf domain checks: which rows of the domain a state reaching a leaf must still
//! be tested against.
//!
//! A state that reaches a leaf lies in the leaf's cell, the intersection of the
//! half-spaces on its path. The emitted kernel first tests the domain's bounding box
//! (2·nx comparisons); inside the box, a domain row `a·x <= b` needs testing at a leaf
//! only when the cell ∩ box reaches beyond it — decided exactly by one LP per row and
//! leaf, after a screen by the cell's own bounding box (2·nx LPs) that settles the rows
//! far from the cell. So instead of every domain row, a call tests the rows near its
//! leaf: usually a handful, none for a leaf deep inside the domain.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;

use super::{BstError, Node};
use crate::geometry::Polytope;
use crate::opt::lp;
use crate::opt::SolverError;
use crate::Tol;

/// The flat tables of a tree, as emitted, with each leaf's domain rows.
///
/// Internal nodes are numbered in breadth-first order, then the leaves in the same order.
/// A child code below `n_internal` is an internal node; a code `i >= n_internal` is
/// leaf `i - n_internal`, whose law is `leaf_law[i - n_internal]` and whose domain rows
/// (indices into the domain's rows) are `leaf_rows[i - n_internal]`. The walk is
/// `i = root; while i < n_internal { i = if a[h[i]]·x <= b[h[i]] { left[i] } else { right[i] } }`;
/// it takes at most `depth` steps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tables {
    /// Number of internal nodes.
    pub n_internal: usize,
    /// Code of the root (a leaf code when the law has a single piece).
    pub root: usize,
    /// Per internal node: the index of its hyperplane in [`super::Tree::hyperplanes`].
    pub hyperplane: Vec<usize>,
    /// Per internal node: the code of the child for `a·x <= b`.
    pub left: Vec<usize>,
    /// Per internal node: the code of the child for `a·x > b`.
    pub right: Vec<usize>,
    /// Per leaf: its law.
    pub leaf_law: Vec<usize>,
    /// Per leaf: the domain rows its cell (inside the bounding box) extends beyond.
    pub leaf_rows: Vec<Vec<usize>>,
    /// The domain's bounding box, tested before the walk.
    pub box_lower: DVector<f64>,
    /// Upper corner of the bounding box.
    pub box_upper: DVector<f64>,
}

impl Tables {
    /// The leaf reached from the root (`a·x <= b` goes left).
    pub fn leaf(&self, hyperplanes: &[(DVector<f64>, f64)], x: &[f64]) -> usize {
        let mut i = self.root;
        while i < self.n_internal {
            let (a, b) = &hyperplanes[self.hyperplane[i]];
            let ax: f64 = a.iter().zip(x).map(|(ai, xi)| ai * xi).sum();
            i = if ax <= *b {
                self.left[i]
            } else {
                self.right[i]
            };
        }
        i - self.n_internal
    }

    /// The largest number of domain rows tested at one leaf.
    pub fn max_leaf_rows(&self) -> usize {
        self.leaf_rows.iter().map(Vec::len).max().unwrap_or(0)
    }

    /// Total entries of the leaf row lists.
    pub fn n_leaf_rows(&self) -> usize {
        self.leaf_rows.iter().map(Vec::len).sum()
    }
}

/// The flat tables of the tree with nodes `nodes` over `hyperplanes`, for `domain` (see
/// the module docs).
pub(super) fn tables(
    nx: usize,
    hyperplanes: &[(DVector<f64>, f64)],
    nodes: &[Node],
    domain: &Polytope,
    tol: &Tol,
) -> Result<Tables, BstError> {
    let cells = Cells { nx, hyperplanes };
    let n = nx;
    let lp_err = |source| BstError::Lp {
        context: "bounding the domain or a leaf cell".into(),
        source,
    };
    let mut box_lower = DVector::zeros(n);
    let mut box_upper = DVector::zeros(n);
    for i in 0..n {
        let e = DVector::from_fn(n, |j, _| if i == j { 1.0 } else { 0.0 });
        box_upper[i] = lp::maximize(&e, domain.a(), domain.b(), tol)
            .map_err(lp_err)?
            .objective;
        box_lower[i] = lp::minimize(&e, domain.a(), domain.b(), tol)
            .map_err(lp_err)?
            .objective;
    }

    // Codes: internal nodes in breadth-first order, then leaves in the same order.
    let mut code = vec![0; nodes.len()];
    let (mut n_internal, mut n_leaves) = (0, 0);
    for (i, node) in nodes.iter().enumerate() {
        if let Node::Split { .. } = node {
            code[i] = n_internal;
            n_internal += 1;
        }
    }
    let mut leaf_law = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        if let Node::Leaf { law } = node {
            code[i] = n_internal + n_leaves;
            n_leaves += 1;
            leaf_law.push(*law);
        }
    }
    let (mut hyperplane, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
    for node in nodes {
        if let Node::Split {
            hyperplane: h,
            left: l,
            right: r,
        } = node
        {
            hyperplane.push(*h);
            left.push(code[*l]);
            right.push(code[*r]);
        }
    }

    // The path constraints of every node, from the root down.
    let mut paths: Vec<Vec<(usize, bool)>> = vec![Vec::new(); nodes.len()];
    let mut leaves = Vec::with_capacity(n_leaves);
    for i in 0..nodes.len() {
        match &nodes[i] {
            Node::Split {
                hyperplane: h,
                left: l,
                right: r,
            } => {
                let mut lp_path = paths[i].clone();
                lp_path.push((*h, true));
                paths[*l] = lp_path;
                let mut rp_path = paths[i].clone();
                rp_path.push((*h, false));
                paths[*r] = rp_path;
            }
            Node::Leaf { .. } => leaves.push(i),
        }
    }
    // Leaves are independent: both cores. `leaves` is in node order, which is the order
    // of the leaf codes, and `collect` keeps it whatever the schedule.
    let leaf_rows = leaves
        .par_iter()
        .map(|&i| cells.domain_rows_beyond(&paths[i], domain, &box_lower, &box_upper, tol))
        .collect::<Result<Vec<_>, _>>()
        .map_err(lp_err)?;
    Ok(Tables {
        n_internal,
        root: code[0],
        hyperplane,
        left,
        right,
        leaf_law,
        leaf_rows,
        box_lower,
        box_upper,
    })
}

/// The cells of a tree's leaves: the half-spaces on their paths.
struct Cells<'a> {
    nx: usize,
    hyperplanes: &'a [(DVector<f64>, f64)],
}

impl Cells<'_> {
    /// The domain rows that the cell of a leaf (its path half-spaces within the domain's
    /// bounding box) extends beyond. A row that the cell's own bounding box already
    /// satisfies needs no LP: most rows of a large domain are far from a small cell.
    fn domain_rows_beyond(
        &self,
        path: &[(usize, bool)],
        domain: &Polytope,
        box_lower: &DVector<f64>,
        box_upper: &DVector<f64>,
        tol: &Tol,
    ) -> Result<Vec<usize>, SolverError> {
        let n = self.nx;
        let (a, b) = self.cell_in_box(path, box_lower, box_upper);
        let mut lower = DVector::zeros(n);
        let mut upper = DVector::zeros(n);
        for i in 0..n {
            let e = DVector::from_fn(n, |j, _| if i == j { 1.0 } else { 0.0 });
            match (lp::maximize(&e, &a, &b, tol), lp::minimize(&e, &a, &b, tol)) {
                (Ok(hi), Ok(lo)) => {
                    upper[i] = hi.objective;
                    lower[i] = lo.objective;
                }
                // An empty cell (every leaf's cell holds a region, so this is only a
                // tolerance effect): keep every row, which is always safe.
                (Err(SolverError::Infeasible), _) | (_, Err(SolverError::Infeasible)) => {
                    return Ok((0..domain.n_rows()).collect());
                }
                (Err(e), _) | (_, Err(e)) => return Err(e),
            }
        }
        let mut rows = Vec::new();
        for (k, (dk, ek)) in domain.rows().iter().enumerate() {
            let box_max: f64 = (0..n)
                .map(|i| (dk[i] * lower[i]).max(dk[i] * upper[i]))
                .sum();
            if box_max <= ek + tol.feasibility() {
                continue;
            }
            match lp::maximize(dk, &a, &b, tol) {
                Ok(s) if s.objective <= ek + tol.feasibility() => {}
                // Beyond the row, or an empty cell: keep the row, which is always safe.
                Ok(_) | Err(SolverError::Infeasible) => rows.push(k),
                Err(e) => return Err(e),
            }
        }
        Ok(rows)
    }

    /// `{x : path half-spaces, lower <= x <= upper}` as `A x <= b`.
    fn cell_in_box(
        &self,
        path: &[(usize, bool)],
        lower: &DVector<f64>,
        upper: &DVector<f64>,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let n = self.nx;
        let m = path.len() + 2 * n;
        let mut a = DMatrix::zeros(m, n);
        let mut b = DVector::zeros(m);
        for (k, &(h, is_left)) in path.iter().enumerate() {
            let (c, d) = &self.hyperplanes[h];
            let s = if is_left { 1.0 } else { -1.0 };
            a.set_row(k, &(c.transpose() * s));
            b[k] = s * d;
        }
        for i in 0..n {
            a[(path.len() + 2 * i, i)] = 1.0;
            b[path.len() + 2 * i] = upper[i];
            a[(path.len() + 2 * i + 1, i)] = -1.0;
            b[path.len() + 2 * i + 1] = -lower[i];
        }
        (a, b)
    }
}
