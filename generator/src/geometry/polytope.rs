//! The H-representation `{x : A x <= b}` and the operations that need nothing more
//! than row arithmetic.

use std::cmp::Ordering;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::GeometryError;
use crate::Tol;

/// Where a point lies with respect to a closed set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Location {
    /// Every row holds with slack larger than the feasibility tolerance.
    Inside,
    /// No row is violated by more than the tolerance, and some row is within it.
    Boundary,
    /// Some row is violated by more than the tolerance.
    Outside,
}

/// A closed convex polyhedron `{x ∈ R^n : A x <= b}` with unit-norm rows.
///
/// Construction normalises every row to unit Euclidean norm, so `b_i` is the distance
/// of the hyperplane from the origin and tolerances are distances. A row with `a = 0`
/// and `b >= 0` says nothing and is dropped; one with `b < 0` makes the set empty and is
/// replaced by the canonical empty system `x_1 <= -1, -x_1 <= -1`.
///
/// The representation is not automatically minimal: call [`Polytope::minimal`] (which
/// also puts the rows into canonical order) before comparing or printing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Polytope {
    a: DMatrix<f64>,
    b: DVector<f64>,
}

impl Polytope {
    /// Validates dimensions and finiteness and normalises the rows.
    pub fn try_new(a: DMatrix<f64>, b: DVector<f64>, tol: &Tol) -> Result<Self, GeometryError> {
        if a.nrows() != b.len() {
            return Err(GeometryError::DimensionMismatch(format!(
                "A has {} rows but b has {} entries",
                a.nrows(),
                b.len()
            )));
        }
        if a.ncols() == 0 {
            return Err(GeometryError::DimensionMismatch(
                "a polytope needs at least one coordinate (A has 0 columns)".into(),
            ));
        }
        if let Some(v) = a.iter().chain(b.iter()).find(|v| !v.is_finite()) {
            return Err(GeometryError::NonFinite(format!(
                "polytope data contains {v}; every entry of A and b must be finite"
            )));
        }
        let n = a.ncols();
        let mut rows: Vec<(DVector<f64>, f64)> = Vec::with_capacity(a.nrows());
        let mut empty = false;
        for i in 0..a.nrows() {
            let ai: DVector<f64> = a.row(i).transpose();
            let norm = ai.norm();
            let bi = b[i];
            if norm <= tol.zero_pivot() * bi.abs().max(1.0) {
                if bi < -tol.feasibility() {
                    empty = true;
                }
                continue;
            }
            rows.push((ai / norm, bi / norm));
        }
        if empty {
            return Ok(Self::canonical_empty(n));
        }
        Ok(Self::from_rows(n, &rows))
    }

    /// The canonical representation of the empty set in `R^n`.
    pub fn canonical_empty(n: usize) -> Self {
        let mut a = DMatrix::zeros(2, n);
        a[(0, 0)] = 1.0;
        a[(1, 0)] = -1.0;
        Polytope {
            a,
            b: DVector::from_vec(vec![-1.0, -1.0]),
        }
    }

    /// The whole space `R^n` (no rows).
    pub fn universe(n: usize) -> Self {
        Polytope {
            a: DMatrix::zeros(0, n),
            b: DVector::zeros(0),
        }
    }

    /// The box `{x : lower <= x <= upper}`; rows in the order `x_1 <= u_1, …, -x_1 <= -l_1, …`.
    pub fn from_box(lower: &[f64], upper: &[f64]) -> Result<Self, GeometryError> {
        if lower.len() != upper.len() || lower.is_empty() {
            return Err(GeometryError::DimensionMismatch(format!(
                "box bounds have {} lower and {} upper entries",
                lower.len(),
                upper.len()
            )));
        }
        if let Some(v) = lower.iter().chain(upper).find(|v| !v.is_finite()) {
            return Err(GeometryError::NonFinite(format!("box bound {v}")));
        }
        let n = lower.len();
        let mut a = DMatrix::zeros(2 * n, n);
        let mut b = DVector::zeros(2 * n);
        for i in 0..n {
            a[(i, i)] = 1.0;
            b[i] = upper[i];
            a[(n + i, i)] = -1.0;
            b[n + i] = -lower[i];
        }
        Ok(Polytope { a, b })
    }

    /// The same set in coordinates `y` with `x = diag(s) y` (`s > 0`): every row
    /// `a·x <= b` becomes `(a ⊙ s)·y <= b`, renormalised. Rows stay rows (no row
    /// vanishes), so the representation keeps its order.
    pub fn in_units(&self, s: &DVector<f64>) -> Polytope {
        let mut a = self.a.clone();
        let mut b = self.b.clone();
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                a[(i, j)] *= s[j];
            }
            let norm = a.row(i).norm();
            if norm > 0.0 && norm.is_finite() {
                a.row_mut(i).unscale_mut(norm);
                b[i] /= norm;
            }
        }
        Polytope { a, b }
    }

    /// Assembles a polytope from rows that are already unit-norm and finite.
    pub(crate) fn from_rows(n: usize, rows: &[(DVector<f64>, f64)]) -> Self {
        let mut a = DMatrix::zeros(rows.len(), n);
        let mut b = DVector::zeros(rows.len());
        for (i, (ai, bi)) in rows.iter().enumerate() {
            a.set_row(i, &ai.transpose());
            b[i] = *bi;
        }
        Polytope { a, b }
    }

    /// Ambient dimension `n`.
    pub fn dim(&self) -> usize {
        self.a.ncols()
    }

    /// Number of rows of the representation.
    pub fn n_rows(&self) -> usize {
        self.a.nrows()
    }

    /// The row matrix `A` (unit-norm rows).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// The right-hand side `b`.
    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }

    /// Row `i` as `(a_i, b_i)`.
    pub fn row(&self, i: usize) -> (DVector<f64>, f64) {
        (self.a.row(i).transpose(), self.b[i])
    }

    /// All rows as `(a_i, b_i)` pairs.
    pub fn rows(&self) -> Vec<(DVector<f64>, f64)> {
        (0..self.n_rows()).map(|i| self.row(i)).collect()
    }

    /// Largest violation `max_i (a_i·x - b_i)`; `-inf` for the universe.
    pub fn max_violation(&self, x: &DVector<f64>) -> f64 {
        let r = &self.a * x - &self.b;
        r.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// Locates a point: `Inside` when every row holds with slack above the feasibility
    /// tolerance, `Boundary` when some row is within it, `Outside` otherwise.
    pub fn locate(&self, x: &DVector<f64>, tol: &Tol) -> Location {
        let v = self.max_violation(x);
        if v > tol.feasibility() {
            Location::Outside
        } else if v >= -tol.feasibility() {
            Location::Boundary
        } else {
            Location::Inside
        }
    }

    /// `true` when `x` satisfies every row up to the feasibility tolerance.
    ///
    /// For finite `x`, equal to `locate(x, tol) != Outside`, but stops at the first violated row and
    /// allocates nothing: point location scans many regions, most of which a point
    /// leaves through one of their first rows.
    pub fn contains_point(&self, x: &DVector<f64>, tol: &Tol) -> bool {
        (0..self.n_rows()).all(|i| {
            let ax: f64 = self.a.row(i).iter().zip(x.iter()).map(|(a, x)| a * x).sum();
            ax - self.b[i] <= tol.feasibility()
        })
    }

    /// Intersection: the rows of both sets (not reduced; call [`Polytope::minimal`]).
    pub fn intersect(&self, other: &Polytope) -> Result<Polytope, GeometryError> {
        if self.dim() != other.dim() {
            return Err(GeometryError::DimensionMismatch(format!(
                "cannot intersect a set in R^{} with one in R^{}",
                self.dim(),
                other.dim()
            )));
        }
        let mut rows = self.rows();
        rows.extend(other.rows());
        Ok(Polytope::from_rows(self.dim(), &rows))
    }

    /// Pre-image under the affine map `x ↦ M x + t`: `{x : A (M x + t) <= b}`.
    pub fn preimage(
        &self,
        m: &DMatrix<f64>,
        t: &DVector<f64>,
        tol: &Tol,
    ) -> Result<Polytope, GeometryError> {
        if m.nrows() != self.dim() || t.len() != self.dim() {
            return Err(GeometryError::DimensionMismatch(format!(
                "pre-image of a set in R^{} needs a map with {} rows, found M {}x{} and t of length {}",
                self.dim(),
                self.dim(),
                m.nrows(),
                m.ncols(),
                t.len()
            )));
        }
        Polytope::try_new(&self.a * m, &self.b - &self.a * t, tol)
    }

    /// The set translated by `t`: `{x + t : x ∈ P}`.
    pub fn translate(&self, t: &DVector<f64>) -> Result<Polytope, GeometryError> {
        if t.len() != self.dim() {
            return Err(GeometryError::DimensionMismatch(format!(
                "translation of length {} for a set in R^{}",
                t.len(),
                self.dim()
            )));
        }
        Ok(Polytope {
            a: self.a.clone(),
            b: &self.b + &self.a * t,
        })
    }

    /// The set scaled about the origin: `{s x : x ∈ P}` for `s > 0`.
    pub fn scale(&self, s: f64) -> Result<Polytope, GeometryError> {
        if !(s.is_finite() && s > 0.0) {
            return Err(GeometryError::NonFinite(format!(
                "scale factor must be finite and positive, found {s}"
            )));
        }
        Ok(Polytope {
            a: self.a.clone(),
            b: &self.b * s,
        })
    }

    /// Puts the rows into canonical order (lexicographic in `(a, b)`), so that equal
    /// minimal representations are equal row by row.
    pub fn canonical_order(&self) -> Polytope {
        let mut rows = self.rows();
        rows.sort_by(cmp_rows);
        Polytope::from_rows(self.dim(), &rows)
    }
}

/// Lexicographic total order on `(a, b)` rows.
pub(crate) fn cmp_rows(x: &(DVector<f64>, f64), y: &(DVector<f64>, f64)) -> Ordering {
    for (u, v) in x.0.iter().zip(y.0.iter()) {
        match u.total_cmp(v) {
            Ordering::Equal => {}
            o => return o,
        }
    }
    x.1.total_cmp(&y.1)
}

/// Lexicographic total order on points.
pub(crate) fn cmp_points(x: &DVector<f64>, y: &DVector<f64>) -> Ordering {
    for (u, v) in x.iter().zip(y.iter()) {
        match u.total_cmp(v) {
            Ordering::Equal => {}
            o => return o,
        }
    }
    x.len().cmp(&y.len())
}
