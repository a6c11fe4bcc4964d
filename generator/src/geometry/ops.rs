//! Support function, Pontryagin difference, projection and affine image.

use nalgebra::{DMatrix, DVector};

use super::lp::{self, LpError};
use super::{convex_hull, GeometryError, Polytope, Tol};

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
            Err(LpError::Infeasible) => Err(GeometryError::Empty(
                "the support function of an empty set is -inf".into(),
            )),
            Err(LpError::Unbounded) => Err(GeometryError::Unbounded(format!(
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

    /// Orthogonal projection onto the coordinates `keep` (in that order), by
    /// Fourier–Motzkin elimination of the other coordinates with redundancy removal
    /// after each step. Works for unbounded sets too; the result is minimal.
    pub fn project(&self, keep: &[usize], tol: &Tol) -> Result<Polytope, GeometryError> {
        let n = self.dim();
        if keep.is_empty() || keep.iter().any(|&k| k >= n) {
            return Err(GeometryError::DimensionMismatch(format!(
                "projection onto coordinates {keep:?} of a set in R^{n}"
            )));
        }
        let mut sorted = keep.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != keep.len() {
            return Err(GeometryError::DimensionMismatch(format!(
                "projection coordinates {keep:?} repeat an index"
            )));
        }
        if self.is_empty(tol)? {
            return Ok(Polytope::canonical_empty(keep.len()));
        }
        // Reorder columns so the kept coordinates come first, then eliminate the last
        // column repeatedly.
        let eliminate: Vec<usize> = (0..n).filter(|j| !keep.contains(j)).collect();
        let order: Vec<usize> = keep.iter().chain(eliminate.iter()).copied().collect();
        let a = DMatrix::from_fn(self.n_rows(), n, |i, j| self.a()[(i, order[j])]);
        let mut current = Polytope::try_new(a, self.b().clone(), tol)?.minimal(tol)?;
        for width in (keep.len() + 1..=n).rev() {
            current = eliminate_last(&current, width, tol)?.minimal(tol)?;
        }
        Ok(current)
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
            if smin > tol.zero_pivot.sqrt() * smax.max(1.0) {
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

/// One Fourier–Motzkin step: eliminates coordinate `width - 1` from a polytope whose
/// coordinates at and beyond `width` were already eliminated (and are ignored).
fn eliminate_last(p: &Polytope, width: usize, tol: &Tol) -> Result<Polytope, GeometryError> {
    let j = width - 1;
    let mut pos = Vec::new();
    let mut neg = Vec::new();
    let mut out: Vec<(DVector<f64>, f64)> = Vec::new();
    for i in 0..p.n_rows() {
        let (ai, bi) = p.row(i);
        let ai = ai.rows(0, width).into_owned();
        let c = ai[j];
        if c > tol.zero_pivot {
            pos.push((ai, bi));
        } else if c < -tol.zero_pivot {
            neg.push((ai, bi));
        } else {
            out.push((ai.rows(0, j).into_owned(), bi));
        }
    }
    for (ap, bp) in &pos {
        for (an, bn) in &neg {
            let alpha = ap[j];
            let beta = -an[j];
            let a = (ap * beta + an * alpha).rows(0, j).into_owned();
            out.push((a, bp * beta + bn * alpha));
        }
    }
    let mut a = DMatrix::zeros(out.len(), j);
    let mut b = DVector::zeros(out.len());
    for (i, (ai, bi)) in out.iter().enumerate() {
        a.set_row(i, &ai.transpose());
        b[i] = *bi;
    }
    if j == 0 {
        return Err(GeometryError::DimensionMismatch(
            "bug in icgen: Fourier–Motzkin eliminated every coordinate".into(),
        ));
    }
    Polytope::try_new(a, b, tol)
}
