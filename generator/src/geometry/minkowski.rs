//! Minkowski sum of two bounded polytopes, as the convex hull of pairwise vertex sums.

use super::{convex_hull, GeometryError, Polytope};
use crate::Tol;

impl Polytope {
    /// `P ⊕ Q = {p + q : p ∈ P, q ∈ Q}` for bounded `P` and `Q` (used for output-feedback
    /// sets, (6.10) of the book). The result is minimal, normalised and canonically
    /// ordered; lower-dimensional sums carry their affine hull as pairs of rows.
    pub fn minkowski_sum(&self, other: &Polytope, tol: &Tol) -> Result<Polytope, GeometryError> {
        if self.dim() != other.dim() {
            return Err(GeometryError::DimensionMismatch(format!(
                "cannot add a set in R^{} to one in R^{}",
                self.dim(),
                other.dim()
            )));
        }
        let vp = self.vertices(tol)?;
        let vq = other.vertices(tol)?;
        let sums: Vec<_> = vp
            .iter()
            .flat_map(|p| vq.iter().map(move |q| p + q))
            .collect();
        convex_hull(&sums, tol)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_plus_square_is_a_bigger_square() {
        let tol = Tol::default();
        let p = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
        let q = Polytope::from_box(&[0.0, 0.0], &[2.0, 1.0]).unwrap();
        let s = p.minkowski_sum(&q, &tol).unwrap();
        let expected = Polytope::from_box(&[-1.0, -1.0], &[3.0, 2.0])
            .unwrap()
            .canonical_order();
        assert_eq!(s.n_rows(), 4);
        for i in 0..4 {
            let (a, b) = s.row(i);
            let (ea, eb) = expected.row(i);
            assert!((a - ea).amax() < 1e-12 && (b - eb).abs() < 1e-9);
        }
    }
}
