//! Binary search tree for point location in an explicit PWA law (Tøndel, Johansen and
//! Bemporad 2003).
//!
//! Every internal node tests one hyperplane `a·x <= b` of the partition; every leaf names
//! one affine law of the [`PwaLaw`]. Regions sharing a law share a leaf, and no leaf ever
//! mixes two laws.
//!
//! **Tie rule** (identical in the generator, the C kernel and the Rust kernel): at a node
//! with hyperplane `(a, b)`, the walk goes **left when `a·x <= b`** and right otherwise.
//! A NaN makes the comparison false, so a NaN input goes right; the emitted kernels reject
//! non-finite inputs before walking.
//!
//! The tree is plain data: [`Tree::nodes`] (enum form, for inspection and JSON) and
//! [`Tree::tables`] (flat arrays with each leaf's domain rows: exactly what the code
//! generators emit, and what [`Tree::eval`] walks).

mod build;
mod hyperplanes;
mod leaves;

pub use leaves::Tables;

use nalgebra::DVector;
use serde::Serialize;
use thiserror::Error;

use crate::geometry::GeometryError;
use crate::model::{Rescale, Scaling};
use crate::opt::SolverError;
use crate::pwa::PwaLaw;

/// Why a tree could not be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BstError {
    /// The law handed to [`Tree::build`] has an empty region list.
    #[error("the PWA law has no regions, so there is nothing to locate")]
    NoRegions,
    /// A node at depth [`Limits::max_depth`] still holds regions with more than one law,
    /// so it would need another split.
    #[error(
        "the tree would be deeper than {max_depth} levels (a node at depth {depth} still holds \
         {n_candidates} regions with different laws); merge regions with equal laws or raise \
         `Limits::max_depth`"
    )]
    TooDeep {
        /// Depth of the node that could not become a leaf (number of tests above it).
        depth: usize,
        /// The cap that was hit, [`Limits::max_depth`].
        max_depth: usize,
        /// Regions (not laws) still reaching that node.
        n_candidates: usize,
    },
    /// Splitting one more node would push the node count (internal nodes and leaves)
    /// above [`Limits::max_nodes`].
    #[error(
        "the tree would have more than {max_nodes} nodes; merge regions with equal laws or \
         raise `Limits::max_nodes`"
    )]
    TooManyNodes {
        /// The cap that was hit, [`Limits::max_nodes`].
        max_nodes: usize,
    },
    /// A node holds regions with different laws but no remaining region hyperplane has
    /// a region on each side, so no split makes progress: the regions overlap.
    #[error(
        "no region hyperplane separates regions {regions:?} (laws {laws:?}) inside the cell \
         of a node at depth {depth}: the regions overlap, so the PWA law is not a partition \
         (check the law with `icgen verify`)"
    )]
    Inseparable {
        /// Depth of the stuck node.
        depth: usize,
        /// Indices into [`PwaLaw::regions`] of the regions reaching the node.
        regions: Vec<usize>,
        /// The distinct law indices (into [`PwaLaw::laws`]) of those regions, ascending.
        laws: Vec<usize>,
    },
    /// Enumerating the vertices of, or finding the Chebyshev ball of, a region piece
    /// inside a node's cell failed (an empty piece while re-deciding sides is tolerated).
    #[error("geometry failed while {context}: {source}")]
    Geometry {
        /// What the builder was doing, as a clause ("enumerating the vertices of …").
        context: String,
        /// The underlying failure.
        #[source]
        source: GeometryError,
    },
    /// An LP bounding the domain, a leaf cell or a domain row over a cell failed (an
    /// infeasible cell is tolerated: the leaf then keeps every domain row).
    #[error("linear program failed while {context}: {source}")]
    Lp {
        /// What the builder was doing, as a clause ("bounding the domain …").
        context: String,
        /// The underlying solver failure.
        #[source]
        source: SolverError,
    },
}

/// Caps on the size of the tree; exceeding one is a [`BstError`], never a silent cut.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Limits {
    /// Largest number of hyperplane tests on a root-to-leaf path.
    pub max_depth: usize,
    /// Largest number of nodes (internal and leaves).
    pub max_nodes: usize,
}

impl Default for Limits {
    /// 64 levels and 2^20 nodes: far above the book's laws (depth below 15), and small
    /// enough that the node table fits in `uint32_t` indices.
    fn default() -> Self {
        Limits {
            max_depth: 64,
            max_nodes: 1 << 20,
        }
    }
}

/// One node of the tree. The root is `nodes[0]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Node {
    /// Test `hyperplanes[hyperplane]`: `a·x <= b` goes to `left`, otherwise to `right`
    /// (indices into [`Tree::nodes`]).
    Split {
        /// Index into [`Tree::hyperplanes`] of the tested `(a, b)`.
        hyperplane: usize,
        /// Index into [`Tree::nodes`] of the child taken when `a·x <= b`.
        left: usize,
        /// Index into [`Tree::nodes`] of the child taken when `a·x > b` (or NaN).
        right: usize,
    },
    /// The law index (into [`PwaLaw::laws`]) of every region reaching this leaf.
    Leaf {
        /// Index into [`PwaLaw::laws`]; the same for every region reaching the leaf.
        law: usize,
    },
}

/// A point-location tree over the hyperplanes of a PWA law.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tree {
    /// State dimension.
    pub nx: usize,
    /// Rows of every affine law of the law the tree was built for (inputs, and c*).
    pub n_out: usize,
    /// The hyperplanes `(a, b)` the tree tests (unit-norm `a`), in order of first use.
    pub hyperplanes: Vec<(DVector<f64>, f64)>,
    /// Nodes in breadth-first order; the root is `nodes[0]`.
    pub nodes: Vec<Node>,
    /// Number of hyperplane tests on the longest root-to-leaf path.
    pub depth: usize,
    /// Number of leaf nodes (several leaves may name the same law).
    pub n_leaves: usize,
    /// Number of regions of the law the tree was built for.
    pub n_regions: usize,
    /// Number of affine laws of the law (leaves index into them).
    pub n_laws: usize,
    /// Number of affine laws some region uses.
    pub n_used_laws: usize,
    /// Number of distinct region hyperplanes (up to sign), the candidates of every split.
    pub n_distinct_hyperplanes: usize,
    /// The flat tables the code generators emit, with the domain rows of every leaf.
    pub tables: Tables,
}

/// Sizes of a tree: what one evaluation costs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Regions of the law the tree was built for ([`Tree::n_regions`]).
    pub n_regions: usize,
    /// Affine laws of that law, used or not ([`Tree::n_laws`]).
    pub n_laws: usize,
    /// Affine laws some region uses ([`Tree::n_used_laws`]).
    pub n_used_laws: usize,
    /// Distinct region hyperplanes up to sign, the split candidates
    /// ([`Tree::n_distinct_hyperplanes`]).
    pub n_distinct_hyperplanes: usize,
    /// Hyperplanes some node actually tests (the length of [`Tree::hyperplanes`]); at
    /// most `n_distinct_hyperplanes`.
    pub n_used_hyperplanes: usize,
    /// Hyperplane tests on the longest root-to-leaf path ([`Tree::depth`]).
    pub depth: usize,
    /// All nodes, `n_internal + n_leaves`.
    pub n_nodes: usize,
    /// Split nodes ([`Tables::n_internal`]).
    pub n_internal: usize,
    /// Leaf nodes ([`Tree::n_leaves`]); at least `n_used_laws`, since leaves may share a
    /// law.
    pub n_leaves: usize,
    /// The most domain rows one leaf tests (0: the bounding box decides alone).
    pub max_leaf_rows: usize,
    /// Worst-case multiply-adds of one evaluation: `nx` per hyperplane test on the
    /// longest path, per domain row tested at a leaf, and per output row of the law.
    pub worst_case_multiply_adds: usize,
}

/// Bytes of the smallest unsigned integer type holding `max`.
pub fn index_bytes(max: usize) -> usize {
    if max <= u8::MAX as usize {
        1
    } else if max <= u16::MAX as usize {
        2
    } else if max <= u32::MAX as usize {
        4
    } else {
        8
    }
}

impl Tree {
    /// Builds the tree with the default [`Limits`].
    pub fn build(law: &PwaLaw, tol: &crate::Tol) -> Result<Tree, BstError> {
        Self::build_with_limits(law, tol, &Limits::default())
    }

    /// Builds the tree (see `build.rs` for the method) and its flat tables with the
    /// domain rows of every leaf (`leaves.rs`).
    ///
    /// The construction runs in units where the law's domain has a unit-size bounding
    /// box (powers of two, [`Scaling`]), so its tolerances are relative to the domain;
    /// the tree is returned in the units of `law`.
    pub fn build_with_limits(
        law: &PwaLaw,
        tol: &crate::Tol,
        limits: &Limits,
    ) -> Result<Tree, BstError> {
        let mut extent = DVector::zeros(law.nx);
        for v in law.regions.iter().flat_map(|r| &r.vertices) {
            extent = extent.zip_map(v, |e: f64, x: f64| e.max(x.abs()));
        }
        let s = Scaling::from_extents(&extent, &DVector::zeros(0), &DVector::zeros(0));
        if s.is_identity() {
            return build::build(law, tol, limits);
        }
        let tree = build::build(&law.rescale(&s), tol, limits)?;
        Ok(tree.rescale(&s.inverse()))
    }

    /// The law index reached by walking the flat tables from the root (`a·x <= b` goes
    /// left), as the emitted kernels do. There is no domain check: a point outside the
    /// domain reaches some leaf.
    pub fn eval(&self, x: &[f64]) -> usize {
        self.tables.leaf_law[self.tables.leaf(&self.hyperplanes, x)]
    }

    /// The law index reached by walking [`Tree::nodes`]; equals [`Tree::eval`].
    pub fn eval_nodes(&self, x: &[f64]) -> usize {
        let mut i = 0;
        loop {
            match &self.nodes[i] {
                Node::Leaf { law } => return *law,
                Node::Split {
                    hyperplane,
                    left,
                    right,
                } => {
                    let (a, b) = &self.hyperplanes[*hyperplane];
                    let ax: f64 = a.iter().zip(x).map(|(ai, xi)| ai * xi).sum();
                    i = if ax <= *b { *left } else { *right };
                }
            }
        }
    }

    /// Depth, node counts and the worst-case work of one evaluation.
    pub fn report(&self) -> Report {
        let t = &self.tables;
        Report {
            n_regions: self.n_regions,
            n_laws: self.n_laws,
            n_used_laws: self.n_used_laws,
            n_distinct_hyperplanes: self.n_distinct_hyperplanes,
            n_used_hyperplanes: self.hyperplanes.len(),
            depth: self.depth,
            n_nodes: self.nodes.len(),
            n_internal: t.n_internal,
            n_leaves: self.n_leaves,
            max_leaf_rows: t.max_leaf_rows(),
            worst_case_multiply_adds: (self.depth + t.max_leaf_rows() + self.n_out) * self.nx,
        }
    }
}

impl Rescale for Tree {
    /// Hyperplanes and the bounding box change units; the topology does not.
    fn rescale(&self, s: &Scaling) -> Self {
        let mut tree = self.clone();
        for (a, b) in &mut tree.hyperplanes {
            let mut row = s.state_functional(a);
            let norm = row.norm();
            row.unscale_mut(norm);
            *a = row;
            *b /= norm;
        }
        tree.tables.box_lower = s.state(&self.tables.box_lower);
        tree.tables.box_upper = s.state(&self.tables.box_upper);
        tree
    }
}
