//! Every numerical tolerance of icgen, in one place.
//!
//! The tunable ones are fields of [`Tol`], passed explicitly to every algorithm that
//! makes a decision on floating-point numbers and overridden by `[tolerances]` in
//! law.toml. The others are fixed, documented constants below: each is relative to a
//! field of [`Tol`] or to the data it is applied to, so it needs no tuning.
//!
//! H-representations are normalised to unit-norm rows, so the fields are absolute
//! distances in state space and do not depend on how the user scaled a row.

use serde::Serialize;
use thiserror::Error;

/// Numerical tolerances. Built by [`Tol::builder`] (validated) or [`Tol::default`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tol {
    feasibility: f64,
    redundancy: f64,
    containment: f64,
    zero_pivot: f64,
    solver: f64,
    sdp: f64,
    law_identity: f64,
}

/// A tolerance outside its allowed range; `field` is the name of the [`Tol`] field (and
/// of the `[tolerances]` key).
#[derive(Clone, Debug, Error, PartialEq)]
#[error("{message}")]
pub struct ToleranceError {
    /// The field (and `[tolerances]` key) at fault.
    pub field: &'static str,
    /// What is wrong and what would be accepted.
    pub message: String,
}

impl Default for Tol {
    /// Defaults chosen for problems whose sets have extents between about 1e-3 and 1e4,
    /// the range of the book's examples and of scaled industrial plants.
    fn default() -> Self {
        Tol {
            feasibility: 1e-8,
            redundancy: 1e-8,
            containment: 1e-7,
            zero_pivot: 1e-10,
            solver: 1e-10,
            sdp: 1e-8,
            law_identity: 1e-9,
        }
    }
}

impl Tol {
    /// A builder starting from the defaults.
    pub fn builder() -> TolBuilder {
        TolBuilder {
            tol: Tol::default(),
        }
    }

    /// A point satisfies `a·x <= b` when `a·x <= b + feasibility` (unit-norm `a`).
    pub fn feasibility(&self) -> f64 {
        self.feasibility
    }

    /// A row is redundant when the rest of the system already implies
    /// `a·x <= b + redundancy`; two rows are duplicates when they differ by less than this.
    pub fn redundancy(&self) -> f64 {
        self.redundancy
    }

    /// Set containment `P ⊆ Q` holds when `P` exceeds no row of `Q` by more than this;
    /// the certificate accepts violations up to it.
    pub fn containment(&self) -> f64 {
        self.containment
    }

    /// Pivots, determinants and norms below this are treated as zero.
    pub fn zero_pivot(&self) -> f64 {
        self.zero_pivot
    }

    /// Accuracy asked of Clarabel's interior-point method on LPs (gap and feasibility):
    /// the independent cross-check of the simplex method.
    pub fn solver(&self) -> f64 {
        self.solver
    }

    /// Accuracy asked of the interior-point SDP solver: `max(solver, sdp)`. Interior-point
    /// methods on PSD cones stall around 1e-9 (Clarabel reports `AlmostSolved` on the
    /// book's examples at the LP accuracy 1e-10), so the default is Clarabel's own 1e-8.
    pub fn sdp(&self) -> f64 {
        self.solver.max(self.sdp)
    }

    /// Two affine laws closer than this in every coefficient are the same law: they
    /// share a leaf of the emitted tree and may be merged.
    pub fn law_identity(&self) -> f64 {
        self.law_identity
    }

    /// The same tolerances with the feasibility test as loose as containment: for
    /// deciding which regions a point computed in floating point belongs to.
    pub(crate) fn loosened_to_containment(&self) -> Tol {
        Tol {
            feasibility: self.containment,
            ..*self
        }
    }
}

/// Builds a [`Tol`]: set the fields to change, then [`TolBuilder::build`] validates.
#[derive(Clone, Copy, Debug)]
pub struct TolBuilder {
    tol: Tol,
}

impl TolBuilder {
    /// See [`Tol::feasibility`].
    pub fn feasibility(mut self, v: f64) -> Self {
        self.tol.feasibility = v;
        self
    }

    /// See [`Tol::redundancy`].
    pub fn redundancy(mut self, v: f64) -> Self {
        self.tol.redundancy = v;
        self
    }

    /// See [`Tol::containment`].
    pub fn containment(mut self, v: f64) -> Self {
        self.tol.containment = v;
        self
    }

    /// See [`Tol::zero_pivot`].
    pub fn zero_pivot(mut self, v: f64) -> Self {
        self.tol.zero_pivot = v;
        self
    }

    /// See [`Tol::solver`].
    pub fn solver(mut self, v: f64) -> Self {
        self.tol.solver = v;
        self
    }

    /// See [`Tol::sdp`].
    pub fn sdp(mut self, v: f64) -> Self {
        self.tol.sdp = v;
        self
    }

    /// See [`Tol::law_identity`].
    pub fn law_identity(mut self, v: f64) -> Self {
        self.tol.law_identity = v;
        self
    }

    /// Validates the set: each tolerance must be finite and in [`MIN_TOLERANCE`, 1e-2), and they must
    /// be ordered so that decisions are consistent (the solver is at least as accurate
    /// as the feasibility test, which is at least as strict as containment).
    pub fn build(self) -> Result<Tol, ToleranceError> {
        let t = self.tol;
        for (field, v) in [
            ("feasibility", t.feasibility),
            ("redundancy", t.redundancy),
            ("containment", t.containment),
            ("zero_pivot", t.zero_pivot),
            ("solver", t.solver),
            ("sdp", t.sdp),
            ("law_identity", t.law_identity),
        ] {
            if !(v.is_finite() && (MIN_TOLERANCE..1e-2).contains(&v)) {
                return Err(ToleranceError {
                    field,
                    message: format!(
                        "tolerance `{field}` must be a finite number in [1e-12, 1e-2), found \
                         {v:.3e}{}",
                        if v > 0.0 && v < MIN_TOLERANCE {
                            " (below 1e-12 a tolerance lies under the rounding of the computation)"
                        } else {
                            ""
                        }
                    ),
                });
            }
        }
        if t.solver > t.feasibility {
            return Err(ToleranceError {
                field: "solver",
                message: format!(
                    "tolerance `solver` ({}) must not exceed `feasibility` ({})",
                    t.solver, t.feasibility
                ),
            });
        }
        if t.feasibility > t.containment {
            return Err(ToleranceError {
                field: "feasibility",
                message: format!(
                    "tolerance `feasibility` ({}) must not exceed `containment` ({})",
                    t.feasibility, t.containment
                ),
            });
        }
        Ok(t)
    }
}

// ---- Fixed tolerances: each relative to a field above or to the data. ----

/// How many feasibility tolerances the Chebyshev radius must exceed before its centre is
/// used as the interior point of ray shooting (redundancy removal, facet adjacency).
pub(crate) const INTERIOR_MARGIN_FACTOR: f64 = 1e3;

/// The sign tolerance of the second floating-point double description run, as a
/// fraction of `feasibility`: `1e-12` for the default tolerances, some thousand times
/// the rounding error of products of unit vectors in the dimensions icgen meets.
pub(crate) const STRICT_SIGN_FACTOR: f64 = 1e-4;

/// Clamp-split pieces of a saturated law whose inscribed ball is below this many
/// feasibility tolerances are slivers of a clamp hyperplane through a vertex, not
/// regions.
pub(crate) const PIECE_MIN_RADIUS_FACTOR: f64 = 10.0;

/// Relative volume mismatch below which the union of a group of regions counts as
/// convex when merging (the hull's volume against the sum of the pieces').
pub(crate) const MERGE_VOLUME_REL: f64 = 1e-9;

/// The certificate's partition check accepts regions whose volumes add up to the
/// domain's within this fraction of it (volumes come from triangulations in floating
/// point; a gap or overlap of this relative size is far below what a closed loop can
/// reach between two samples).
pub const COVERAGE_REL: f64 = 1e-6;

/// How far c*(k+1) may exceed c*(k) in a simulation and still count as non-increasing:
/// the LP returns c* to about the solver tolerance, and the acceptance tests compare c*
/// to 1e-7.
pub const COEFFICIENT_SLACK: f64 = 1e-7;

/// Relative slack on the optimal trace in the log-det tie-break stage of the ellipsoid
/// designs (see `sets::ellipsoid`): small against the 4 digits the book prints, and ten
/// times the default SDP accuracy so that stage 2 stays strictly feasible even when
/// stage 1 overestimates the optimum (with 1e-9 Clarabel reports
/// `AlmostPrimalInfeasible` on random plants).
pub const TRACE_TIE_REL: f64 = 1e-7;

/// Margin that turns the non-strict invariance LMI (2.25) into the strict (2.30):
/// `[P, A_c P; P A_cᵀ, P] ⪰ CONTRACTION_MARGIN · diag(P, P)`, which is
/// `A_c P A_cᵀ ⪯ (1 - CONTRACTION_MARGIN)² P`: every vertex contracts E(P) by at least
/// this factor (scale-free, unlike a margin on the identity).
pub const CONTRACTION_MARGIN: f64 = 1e-6;

/// Interior-point SDP answers are accepted at Clarabel's reduced accuracy
/// (`AlmostSolved`, which the trace-maximisation faces provoke) only after the point is
/// checked directly: every LMI's smallest eigenvalue, relative to the size of the
/// matrix, must be at least `-LMI_ACCEPT_REL`.
pub const LMI_ACCEPT_REL: f64 = 1e-7;

/// Every ellipsoid is certified after solving, independently of the solver's status:
/// `‖L⁻¹ A_c L‖₂ <= 1 + INVARIANCE_CHECK_REL` (`P = L Lᵀ`) for every closed-loop vertex
/// `A_c`, which is exactly `A_cᵀ P⁻¹ A_c ⪯ P⁻¹` up to the tolerance and does not depend
/// on how P is scaled or conditioned (an LMI eigenvalue test does).
pub const INVARIANCE_CHECK_REL: f64 = 1e-5;

/// Clarabel's `tol_ktratio` for LPs (its default is 1e-6): the ratio κ/τ below which
/// an iterate counts as a solution rather than a certificate of infeasibility. Tighter
/// than the default so that nearly infeasible LPs are not reported as solved.
pub(crate) const INTERIOR_POINT_KTRATIO: f64 = 1e-7;

/// The smallest tolerance `[tolerances]` accepts. The computations run in normalised
/// units (data of size about 1, [`crate::model::Scaling`]), where an LP answer or a
/// vertex carries a rounding error of a few hundred ε times the conditioning of its
/// rows; a tolerance below 1e-12 would judge that noise (the certificate then fails by
/// 1e-15, a Cayley simplex comes out flat, no row of a vertex counts as active).
pub const MIN_TOLERANCE: f64 = 1e-12;

/// Rows of a constraint set (in normalised units, unit normals) whose normals differ by
/// less than this in every coordinate are one constraint written twice with rounding:
/// they are replaced by one row that keeps the set inside the given one (see
/// `Polytope::merge_parallel_rows`). Normals 1e-6 apart meet in slivers whose vertices
/// carry conditioning of 1e6 into every set and law built on them; 1e-5 still tightens
/// a set of size 1 by at most about 1e-5.
pub const PARALLEL_ROW_GAP: f64 = 1e-5;

/// A triangulated hull whose facet areas, weighted by their unit normals, do not sum to
/// zero within this fraction of the total area has a hole in its face lattice (see
/// `Incidence::closure_defect`); its volume is then recomputed from the exact lattice.
/// Rounding in the areas of a closed boundary is some 1e-14 of the total.
pub const CLOSURE_REL: f64 = 1e-9;

/// A row of the PBH matrix `[A - λI, B]` whose largest entry is below this fraction of
/// the matrix's largest is rounding noise: the stabilisability test equilibrates every
/// other row, and leaves such a row alone so that scaling it up cannot hide a rank
/// deficiency.
pub(crate) const PBH_NOISE_ROW_REL: f64 = 1e-12;

/// Factor on `f32::EPSILON · nx` in the domain slack of emitted `float` code: the
/// rounding error of a float dot product of `nx` terms is at most about
/// `nx · ε · Σ|a_j x_j|`, and with unit-norm rows `Σ|a_j x_j| <= √nx |x|`; 8 covers `√nx`
/// for nx <= 64 with margin.
pub(crate) const FLOAT_SLACK_FACTOR: f64 = 8.0;

/// Degenerate pivots in a row (no objective progress) after which the simplex methods
/// switch from the steepest rule to Bland's rule, which cannot cycle.
pub(crate) const DEGENERATE_RUN_BEFORE_BLAND: usize = 50;

/// The embedded LP kernels' primal and dual tolerances as a fraction of `feasibility`
/// (rows of unit norm in normalised units): a row counts as violated beyond
/// `0.1·feasibility`, so the LP point the kernels return satisfies every row of LP
/// (4.10) ten times tighter than the in-process feasibility test accepts.
pub(crate) const EMBEDDED_LP_PRIMAL_FACTOR: f64 = 0.1;

/// The embedded LP kernels' ratio-test threshold as a multiple of `zero_pivot`
/// (directions below it are rounding noise of a unit-norm row solved against a basis).
pub(crate) const EMBEDDED_LP_PIVOT_FACTOR: f64 = 10.0;

/// Degenerate pivots in a row after which the embedded LP kernels switch to Bland's rule
/// for the rest of the call. Smaller than [`DEGENERATE_RUN_BEFORE_BLAND`]: the kernels'
/// iteration cap is a few dozen pivots.
pub(crate) const EMBEDDED_LP_DEGENERATE_RUN: usize = 8;

/// Domain states sampled (along random rays) to choose an emitted LP's cold basis and
/// iteration cap.
pub(crate) const EMBEDDED_LP_SAMPLES: usize = 300;

/// Optimal bases tried as the cold basis of an emitted LP (those of the first sampled
/// states), besides the trivial dual-feasible one.
pub(crate) const EMBEDDED_LP_START_CANDIDATES: usize = 8;

/// The emitted LP's iteration cap is this multiple of the most pivots a cold run needed
/// over the sample (warm starts need fewer; the cap only bounds a rare hard state, which
/// then gets the outer controller alone).
pub(crate) const EMBEDDED_LP_CAP_FACTOR: usize = 3;

/// The least iteration cap of an emitted LP.
pub(crate) const EMBEDDED_LP_CAP_MIN: usize = 16;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builder_validates_range_and_order() {
        assert_eq!(Tol::builder().build().unwrap(), Tol::default());
        let t = Tol::builder().containment(1e-6).build().unwrap();
        assert_eq!(t.containment(), 1e-6);
        assert_eq!(t.feasibility(), 1e-8);
        let e = Tol::builder().feasibility(f64::NAN).build().unwrap_err();
        assert_eq!(e.field, "feasibility");
        let e = Tol::builder().solver(1e-6).build().unwrap_err();
        assert_eq!(e.field, "solver");
        let e = Tol::builder().feasibility(1e-6).build().unwrap_err();
        assert_eq!(e.field, "feasibility");
        assert!(Tol::builder().law_identity(0.5).build().is_err());
    }

    #[test]
    fn sdp_accuracy_is_never_finer_than_the_lp_accuracy() {
        let t = Tol::builder().sdp(1e-12).build().unwrap();
        assert_eq!(t.sdp(), t.solver());
        assert_eq!(Tol::default().sdp(), 1e-8);
    }
}
