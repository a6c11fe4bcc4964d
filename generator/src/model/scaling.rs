//! Normalised units: the coordinates icgen computes in.
//!
//! Every tolerance of [`crate::Tol`] is absolute: a distance in the units of x, u or w.
//! A plant written in millimetres and kilopascals would meet tolerances a million times
//! too tight on one axis and too loose on another, and get another answer than the same
//! plant in metres and pascals. So the stages that compute (sets, laws, certificate,
//! point-location tree) work in normalised coordinates
//!
//! ```text
//! x = S_x x̃,   u = S_u ũ,   w = S_w w̃,
//! ```
//!
//! where each diagonal entry of `S` is the power of two nearest to the half-extent
//! `max(|lower_i|, |upper_i|)` of the bounding box of X, U or W, so the normalised sets
//! have unit-size boxes and every tolerance is relative to the size of its constraint.
//! Each stage takes and returns user units ([`Rescale`] with [`Scaling::inverse`] on the
//! way out), so what is printed, stored and emitted reads as the user wrote it.
//!
//! Powers of two make the change of units exact in binary floating point, both ways
//! (short of overflow): matrices, points and gains convert without rounding, only the
//! renormalisation of polytope rows rounds. A plant whose boxes already have extents
//! near one is computed exactly as before, and a plant and its diagonally rescaled copy
//! reach the same normalised problem up to factors of two.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::geometry::Polytope;

/// The diagonal change of units `x = S_x x̃`, `u = S_u ũ`, `w = S_w w̃` (powers of two).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scaling {
    x: DVector<f64>,
    u: DVector<f64>,
    w: DVector<f64>,
}

/// The power of two nearest (in ratio) to `extent`; 1 for a zero, negative or non-finite
/// extent, so a degenerate figure never produces a degenerate scaling.
fn unit_of(extent: f64) -> f64 {
    if !(extent.is_finite() && extent > 0.0) {
        return 1.0;
    }
    // Stay inside the normal range so that both S and S⁻¹ are exact and finite.
    let e = extent.log2().round().clamp(-1000.0, 1000.0) as i32;
    2f64.powi(e)
}

impl Scaling {
    /// No change of units.
    pub fn identity(nx: usize, nu: usize, nw: usize) -> Self {
        Scaling {
            x: DVector::from_element(nx, 1.0),
            u: DVector::from_element(nu, 1.0),
            w: DVector::from_element(nw, 1.0),
        }
    }

    /// The units of sets whose bounding boxes have the half-extents `x`, `u` and `w`
    /// (`max(|lower_i|, |upper_i|)` per coordinate).
    pub fn from_extents(x: &DVector<f64>, u: &DVector<f64>, w: &DVector<f64>) -> Self {
        Scaling {
            x: x.map(unit_of),
            u: u.map(unit_of),
            w: w.map(unit_of),
        }
    }

    /// The same units with the state axes set by the half-extents `x` instead.
    pub fn with_state_extents(&self, x: &DVector<f64>) -> Self {
        Scaling {
            x: x.map(unit_of),
            ..self.clone()
        }
    }

    /// The diagonal of `S_x`.
    pub fn x(&self) -> &DVector<f64> {
        &self.x
    }

    /// The diagonal of `S_u`.
    pub fn u(&self) -> &DVector<f64> {
        &self.u
    }

    /// The diagonal of `S_w`.
    pub fn w(&self) -> &DVector<f64> {
        &self.w
    }

    /// The way back: `S⁻¹` (exact, the entries being powers of two).
    pub fn inverse(&self) -> Self {
        Scaling {
            x: self.x.map(|s| 1.0 / s),
            u: self.u.map(|s| 1.0 / s),
            w: self.w.map(|s| 1.0 / s),
        }
    }

    /// The units that remain after changing to `other`: `self ./ other` entrywise.
    pub fn relative_to(&self, other: &Scaling) -> Self {
        Scaling {
            x: self.x.component_div(&other.x),
            u: self.u.component_div(&other.u),
            w: self.w.component_div(&other.w),
        }
    }

    /// Every factor is 1.
    pub fn is_identity(&self) -> bool {
        self.x
            .iter()
            .chain(&self.u)
            .chain(&self.w)
            .all(|&s| s == 1.0)
    }

    /// A state in the new units: `S_x⁻¹ x`.
    pub fn state(&self, x: &DVector<f64>) -> DVector<f64> {
        x.component_div(&self.x)
    }

    /// An input in the new units: `S_u⁻¹ u`.
    pub fn input(&self, u: &DVector<f64>) -> DVector<f64> {
        u.component_div(&self.u)
    }

    /// A set of states in the new units: `{x̃ : A S_x x̃ <= b}`.
    pub fn state_set(&self, p: &Polytope) -> Polytope {
        p.in_units(&self.x)
    }

    /// The vertices of a set of states (given in the old units), enumerated in the new
    /// units, where the tolerances of the enumeration are relative to the set, and
    /// returned in the old units (the factors are powers of two, so both conversions are
    /// exact).
    pub fn state_vertices(
        &self,
        p: &Polytope,
        tol: &crate::Tol,
    ) -> Result<Vec<DVector<f64>>, crate::GeometryError> {
        Ok(self
            .state_set(p)
            .vertices(tol)?
            .iter()
            .map(|v| v.component_mul(&self.x))
            .collect())
    }

    /// [`Scaling::state_vertices`] for listing: a polygon's vertices (two states) in
    /// cyclic order, counter-clockwise from the lexicographically smallest, so that
    /// consecutive vertices share an edge and a plot can join them as they come; in more
    /// dimensions the canonical (lexicographic) order.
    pub fn listed_state_vertices(
        &self,
        p: &Polytope,
        tol: &crate::Tol,
    ) -> Result<Vec<DVector<f64>>, crate::GeometryError> {
        let mut v = self.state_vertices(p, tol)?;
        if v.len() >= 3 && v[0].len() == 2 {
            // The centroid is inside the polygon, so the angles around it order the
            // vertices along the boundary.
            let n = v.len() as f64;
            let (cx, cy) = (
                v.iter().map(|p| p[0]).sum::<f64>() / n,
                v.iter().map(|p| p[1]).sum::<f64>() / n,
            );
            let angle = |p: &DVector<f64>| (p[1] - cy).atan2(p[0] - cx);
            v.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
            let first = (0..v.len())
                .min_by(|&i, &j| {
                    v[i][0]
                        .total_cmp(&v[j][0])
                        .then(v[i][1].total_cmp(&v[j][1]))
                })
                .unwrap_or(0);
            v.rotate_left(first);
        }
        Ok(v)
    }

    /// A set of inputs in the new units.
    pub fn input_set(&self, p: &Polytope) -> Polytope {
        p.in_units(&self.u)
    }

    /// A set of disturbances in the new units.
    pub fn disturbance_set(&self, p: &Polytope) -> Polytope {
        p.in_units(&self.w)
    }

    /// A linear functional of the state, `a·x = (S_x a)·x̃`.
    pub fn state_functional(&self, a: &DVector<f64>) -> DVector<f64> {
        a.component_mul(&self.x)
    }

    /// A state feedback gain `u = K x`: `S_u⁻¹ K S_x`. With `outputs` rows beyond the
    /// inputs (an affine law carrying c* as a last row), those rows are unitless and
    /// only their columns change.
    pub fn gain(&self, k: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(k.nrows(), k.ncols(), |i, j| {
            k[(i, j)] * self.x[j] / self.output_unit(i)
        })
    }

    /// An offset of the input, `S_u⁻¹ g` (rows beyond the inputs unchanged).
    pub fn input_offset(&self, g: &DVector<f64>) -> DVector<f64> {
        DVector::from_fn(g.len(), |i, _| g[i] / self.output_unit(i))
    }

    /// The unit of output row `i` of a law: the input's, 1 for the rows beyond (c*).
    fn output_unit(&self, i: usize) -> f64 {
        self.u.get(i).copied().unwrap_or(1.0)
    }

    /// A state matrix `x+ = A x`: `S_x⁻¹ A S_x`.
    pub fn state_matrix(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| {
            a[(i, j)] * self.x[j] / self.x[i]
        })
    }

    /// An input matrix `x+ = B u`: `S_x⁻¹ B S_u`.
    pub fn input_matrix(&self, b: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(b.nrows(), b.ncols(), |i, j| {
            b[(i, j)] * self.u[j] / self.x[i]
        })
    }

    /// A disturbance matrix `x+ = D w`: `S_x⁻¹ D S_w`.
    pub fn disturbance_matrix(&self, d: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(d.nrows(), d.ncols(), |i, j| {
            d[(i, j)] * self.w[j] / self.x[i]
        })
    }

    /// An output matrix `y = C x` (y keeps its units): `C S_x`.
    pub fn output_matrix(&self, c: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(c.nrows(), c.ncols(), |i, j| c[(i, j)] * self.x[j])
    }

    /// A quadratic form of the state, `xᵀ Q x`: `S_x Q S_x`.
    pub fn state_form(&self, q: &DMatrix<f64>) -> DMatrix<f64> {
        self.stacked_state_form(q)
    }

    /// A quadratic form of a stack of states `z = [x_1 … x_k]` (each of n components,
    /// all in the state's units): `diag(S_x … S_x) P diag(S_x … S_x)`.
    pub fn stacked_state_form(&self, p: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.x.len();
        DMatrix::from_fn(p.nrows(), p.ncols(), |i, j| {
            p[(i, j)] * self.x[i % n] * self.x[j % n]
        })
    }

    /// A quadratic form of the input, `uᵀ R u`: `S_u R S_u`.
    pub fn input_form(&self, r: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(r.nrows(), r.ncols(), |i, j| {
            r[(i, j)] * self.u[i] * self.u[j]
        })
    }

    /// The shape matrix of an ellipsoid `{x : xᵀ P⁻¹ x <= 1}`: `S_x⁻¹ P S_x⁻¹`.
    pub fn state_shape(&self, p: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(p.nrows(), p.ncols(), |i, j| {
            p[(i, j)] / (self.x[i] * self.x[j])
        })
    }

    /// `Y = H P` of an ellipsoid design (input rows, shape columns): `S_u⁻¹ Y S_x⁻¹`.
    pub fn gain_times_shape(&self, y: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(y.nrows(), y.ncols(), |i, j| {
            y[(i, j)] / (self.u[i] * self.x[j])
        })
    }
}

/// An object that can be expressed in other units.
pub trait Rescale {
    /// The same object in the units `s` (`x = S_x x̃`): [`Scaling::inverse`] converts
    /// back.
    fn rescale(&self, s: &Scaling) -> Self;
}

impl<T: Rescale> Rescale for Option<T> {
    fn rescale(&self, s: &Scaling) -> Self {
        self.as_ref().map(|t| t.rescale(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_powers_of_two_nearest_the_extent() {
        let s = Scaling::from_extents(
            &DVector::from_vec(vec![10.0, 0.003, 0.0]),
            &DVector::from_vec(vec![1.0]),
            &DVector::from_vec(vec![f64::INFINITY]),
        );
        assert_eq!(s.x().as_slice(), &[8.0, 2f64.powi(-8), 1.0]);
        assert_eq!(s.u().as_slice(), &[1.0]);
        assert_eq!(s.w().as_slice(), &[1.0]);
        assert!(!s.is_identity());
        assert!(s.relative_to(&s).is_identity());
    }

    #[test]
    fn the_way_back_is_exact() {
        let s = Scaling::from_extents(
            &DVector::from_vec(vec![1e3, 1e-4]),
            &DVector::from_vec(vec![3e-6]),
            &DVector::zeros(0),
        );
        let a = DMatrix::from_row_slice(2, 2, &[0.1, 0.7, -1.3, 0.9]);
        let b = DMatrix::from_row_slice(2, 1, &[0.3, 1.7]);
        let k = DMatrix::from_row_slice(1, 2, &[-0.4, 2.5]);
        let inv = s.inverse();
        assert_eq!(inv.state_matrix(&s.state_matrix(&a)), a);
        assert_eq!(inv.input_matrix(&s.input_matrix(&b)), b);
        assert_eq!(inv.gain(&s.gain(&k)), k);
        // A closed loop in new units is the old one in new units.
        let acl = &a + &b * &k;
        let acl_s = s.state_matrix(&a) + s.input_matrix(&b) * s.gain(&k);
        assert!((s.state_matrix(&acl) - acl_s).amax() < 1e-12);
        // A point stays in its set.
        let x = DVector::from_vec(vec![300.0, -2e-5]);
        let xs = s.state(&x);
        assert_eq!(inv.state(&xs), x);
    }
}
