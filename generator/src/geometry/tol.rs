//! Every numerical tolerance of icgen, in one place.
//!
//! H-representations are normalised to unit-norm rows, so all tolerances below are
//! absolute distances in state space and do not depend on how the user scaled a row.

use serde::{Deserialize, Serialize};

use super::GeometryError;

/// Numerical tolerances, passed explicitly to every algorithm that makes a decision
/// on floating-point numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tol {
    /// A point satisfies `a·x <= b` when `a·x <= b + feasibility` (unit-norm `a`).
    pub feasibility: f64,
    /// A row is redundant when the rest of the system already implies
    /// `a·x <= b + redundancy`; two rows are duplicates when they differ by less than this.
    pub redundancy: f64,
    /// Set containment `P ⊆ Q` holds when `P` exceeds no row of `Q` by more than this.
    pub containment: f64,
    /// Pivots, determinants and norms below this are treated as zero.
    pub zero_pivot: f64,
    /// Accuracy asked of the interior-point solver (gap and feasibility).
    pub solver: f64,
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
        }
    }
}

impl Tol {
    /// Validates a set of tolerances: each must be finite and positive, below 1e-2, and
    /// they must be ordered so that decisions are consistent (the solver is at least as
    /// accurate as the feasibility test, which is at least as strict as containment).
    pub fn try_new(
        feasibility: f64,
        redundancy: f64,
        containment: f64,
        zero_pivot: f64,
        solver: f64,
    ) -> Result<Self, GeometryError> {
        let tol = Tol {
            feasibility,
            redundancy,
            containment,
            zero_pivot,
            solver,
        };
        for (name, v) in [
            ("feasibility", feasibility),
            ("redundancy", redundancy),
            ("containment", containment),
            ("zero_pivot", zero_pivot),
            ("solver", solver),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 1e-2) {
                return Err(GeometryError::InvalidTolerance(format!(
                    "tolerance `{name}` must be a finite number in (0, 1e-2), found {v}"
                )));
            }
        }
        if solver > feasibility {
            return Err(GeometryError::InvalidTolerance(format!(
                "tolerance `solver` ({solver}) must not exceed `feasibility` ({feasibility})"
            )));
        }
        if feasibility > containment {
            return Err(GeometryError::InvalidTolerance(format!(
                "tolerance `feasibility` ({feasibility}) must not exceed `containment` ({containment})"
            )));
        }
        Ok(tol)
    }
}
