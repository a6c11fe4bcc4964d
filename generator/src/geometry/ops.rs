//! Support function, Pontryagin difference and affine image.

use nalgebra::{DMatrix, DVector};

use super::{convex_hull, GeometryError, Polytope};
use crate::opt::lp;
use crate::opt::SolverError;
use crate::Tol;

impl Polytope {
    /// Support function `h_P(d) = max {d·x : x ∈ P}` and a maximiser.
    pub fn support(
        &self,
        d: &DVector<f64>,
        tol: &Tol,
    ) -> Result<(f64, DVector<f64>), GeometryError> {
        if d.len() != self.dim() {
            return Err(GeometryError::DimensionMismatch(format!(
                "support direction has {} entries for a set in R^{}",
                d.len(),
                self.dim()
            )));
        }
        match lp::maximize(d, self.a(), self.b(), tol) {
            Ok(s) => Ok((s.objective, s.x)),
            Err(SolverError::Infeasible) => Err(GeometryError::Empty(
                "the support function of an empty set is -inf".into(),
            )),
            Err(SolverError::Unbounded) => Err(GeometryError::Unbounded(format!(
                "the set is unbounded in direction {:?}",
                d.as_slice()
            ))),
            Err(e) => Err(GeometryError::Lp {
                context: "evaluating a support function".into(),
                source: e,
            }),
        }
    }

    /// Pontryagin difference `P ⊖ Q = {x : x + q ∈ P for every q ∈ Q}`, which for
    /// `P = {A x <= b}` is `{A x <= b - h_Q(A)}` row by row. Not reduced; may be empty.
    pub fn pontryagin_difference(
        &self,
        q: &Polytope,
        tol: &Tol,
    ) -> Result<Polytope, GeometryError> {
        if q.dim() != self.dim() {
            return Err(GeometryError::DimensionMismatch(format!(
                "Pontryagin difference of a set in R^{} by one in R^{}",
                self.dim(),
                q.dim()
            )));
        }
        let mut b = self.b().clone();
        for i in 0..self.n_rows() {
            let (ai, _) = self.row(i);
            b[i] -= q.support(&ai, tol)?.0;
        }
        Polytope::try_new(self.a().clone(), b, tol)
    }

    /// Image under the affine map `x ↦ M x + t`.
    ///
    /// An invertible square `M` maps rows exactly; otherwise a bounded set is mapped
    /// through its vertices, and an unbounded one by projecting the graph
    /// `{(x, y) : y = M x + t, x ∈ P}`.
    pub fn affine_image(
        &self,
        m: &DMatrix<f64>,
        t: &DVector<f64>,
        tol: &Tol,
    ) -> Result<Polytope, GeometryError> {
        if m.ncols() != self.dim() || t.len() != m.nrows() {
            return Err(GeometryError::DimensionMismatch(format!(
                "affine image of a set in R^{} needs M with {} columns and t with M's row count; found M {}x{}, t of length {}",
                self.dim(),
                self.dim(),
                m.nrows(),
                m.ncols(),
                t.len()
            )));
        }
        let p = m.nrows();
        if p == self.dim() {
            let svd = m.clone().svd(false, false);
            let smin = svd.singular_values.min();
            let smax = svd.singular_values.max();
            if smin > tol.zero_pivot().sqrt() * smax.max(1.0) {
                if let Some(inv) = m.clone().try_inverse() {
                    // y = M x + t  ⇔  x = M⁻¹ (y - t):  A M⁻¹ y <= b + A M⁻¹ t.
                    let am = self.a() * &inv;
                    let b = self.b() + &am * t;
                    return Polytope::try_new(am, b, tol)?.minimal(tol);
                }
            }
        }
        if self.is_empty(tol)? {
            return Ok(Polytope::canonical_empty(p));
        }
        if self.is_bounded(tol)? {
            let image: Vec<DVector<f64>> = self.vertices(tol)?.iter().map(|v| m * v + t).collect();
            return convex_hull(&image, tol);
        }
        // Graph in (y, x) coordinates: y - M x <= t, -(y - M x) <= -t, A x <= b.
        let n = self.dim();
        let rows = 2 * p + self.n_rows();
        let mut g = DMatrix::zeros(rows, p + n);
        let mut h = DVector::zeros(rows);
        for i in 0..p {
            g[(i, i)] = 1.0;
            g[(p + i, i)] = -1.0;
            for j in 0..n {
                g[(i, p + j)] = -m[(i, j)];
                g[(p + i, p + j)] = m[(i, j)];
            }
            h[i] = t[i];
            h[p + i] = -t[i];
        }
        g.view_mut((2 * p, p), (self.n_rows(), n))
            .copy_from(self.a());
        h.rows_mut(2 * p, self.n_rows()).copy_from(self.b());
        let graph = Polytope::try_new(g, h, tol)?;
        graph.project(&(0..p).collect::<Vec<_>>(), tol)
    }
}
