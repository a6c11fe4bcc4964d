//! Vertex control (Sect. 3.4): admissible control values at the vertices of C_N chosen
//! by LP (3.40), the simplicial partition of C_N (each boundary facet triangulated and
//! coned to the origin) and the gains K^(j) = U^(j) (V^(j))⁻¹ (3.39).
//!
//! # Tie-breaking
//!
//! LP (3.40) often has a whole face of optimal inputs (Ex. 5.1 at (±10, 0): every
//! u ∈ [−1, 0] at (10, 0) reaches μ* = 1; the CSTR of Ch. 8), and the simplex method
//! returns whichever vertex of that face its pivoting reaches first, which depends on the
//! order of the rows. The value at a vertex is therefore fixed by a deterministic rule
//! that depends only on the problem:
//!
//! 1. *Canonical input.* After the minimal contraction μ* of (3.40), a second LP picks,
//!    among the inputs that reach it (the same rows with μ ≤ μ*), one closest in ℓ1 to a
//!    reference input `K v`: for interpolating control K is the inner gain
//!    ([`vertex_control_towards`]), so vertex control agrees with the local controller as
//!    far as the best contraction allows; without a reference ([`vertex_control`]) it is
//!    the input of least ℓ1 norm. In Ex. 5.1 the rule gives the book's control matrix
//!    U_v (−1 on V_1, +1 on −V_1). Both stages return exact vertices (active sets), so
//!    saturated values lie exactly on the bounds of U. Should the second stage fail
//!    numerically, the first stage's input (optimal for (3.40) too) is kept.
//! 2. *Symmetry.* When the problem is symmetric under x → −x — C_N and U symmetric about
//!    the origin and the disturbance tightening of every row of C_N equal to that of the
//!    opposite row (W symmetric), checked with the tolerances of [`Tol`]; the model
//!    vertices (A_i, B_i) are linear maps, so they always commute with the reflection,
//!    and so does the reference `K v` — then `(u, μ)` is optimal at `v` exactly when
//!    `(−u, μ)` is optimal at `−v`. Each pair `±v` is solved once, at the vertex that
//!    comes first in canonical order, and the other gets `u(−v) = −u(v)`.
//! 3. *Mirrored cones.* The facets of a symmetric C_N are triangulated in the paired
//!    pulling order ([`Incidence::triangulate_facet_mirrored`]), so the cones of facet −F
//!    are the mirror images of those of F and carry the same gains.
//!
//! So the vertex law (3.38) of a symmetric problem is odd, `u(−x) = −u(x)` up to
//! rounding, and so are the interpolating laws built on it (`explicit`).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::LawError;
use crate::geometry::{GeometryError, Incidence, Polytope};
use crate::model::ConstrainedSystem;
use crate::opt::{lp, SolverError};
use crate::Tol;

/// The vertex controller of a controlled invariant set.
#[derive(Clone, Debug, Serialize)]
pub struct VertexControl {
    /// The set C_N (minimal H-representation).
    pub set: Polytope,
    /// Vertices of C_N, canonical order.
    pub vertices: Vec<DVector<f64>>,
    /// Control value at each vertex.
    pub values: Vec<DVector<f64>>,
    /// The contraction μ reached at each vertex by LP (3.40).
    pub mu: Vec<f64>,
    /// Simplicial cones: n vertex indices each (with the origin they span one simplex
    /// C_N^(j)).
    pub cones: Vec<Vec<usize>>,
    /// `K^(j) = U^(j) (V^(j))⁻¹` per cone.
    pub gains: Vec<DMatrix<f64>>,
    /// `(V^(j))⁻¹` per cone: the barycentric coordinates of x in cone j.
    pub inverses: Vec<DMatrix<f64>>,
    /// For a problem symmetric under x → −x (see the module docs), the index of the
    /// vertex `−v` for each vertex `v`; `None` otherwise.
    pub mirror: Option<Vec<usize>>,
}

/// Solves LP (3.40) at every vertex of `c_n`: the admissible `u` that pushes the
/// successor furthest inside (minimal μ with `A_i v + B_i u + D w ∈ μ C_N` for every
/// model vertex and every w), of least ℓ1 norm among those (module docs), then builds
/// the simplicial partition.
pub fn vertex_control(
    sys: &ConstrainedSystem,
    c_n: &Polytope,
    tol: &Tol,
) -> Result<VertexControl, LawError> {
    let zero = DMatrix::zeros(sys.u().dim(), c_n.dim());
    vertex_control_towards(sys, c_n, &zero, tol)
}

/// [`vertex_control`] whose tie-breaking stage picks, among the optimal inputs of LP
/// (3.40) at a vertex `v`, one closest in ℓ1 to `reference · v` (`reference` is `nu × nx`;
/// interpolating control passes its inner gain K) instead of one of least norm.
pub fn vertex_control_towards(
    sys: &ConstrainedSystem,
    c_n: &Polytope,
    reference: &DMatrix<f64>,
    tol: &Tol,
) -> Result<VertexControl, LawError> {
    let u_set = sys.u();
    if reference.shape() != (u_set.dim(), c_n.dim()) {
        return Err(LawError::Internal(format!(
            "the reference gain of vertex control is {}×{}, but the plant has {} inputs \
             and {} states",
            reference.nrows(),
            reference.ncols(),
            u_set.dim(),
            c_n.dim()
        )));
    }
    let dist = sys.model().disturbance();
    let set = c_n.minimal(tol)?;
    let inc = Incidence::of_polytope(&set, tol)?;
    let n = set.dim();
    let m = u_set.dim();
    let mut values: Vec<DVector<f64>> = Vec::new();
    let mut mus = Vec::new();
    // Disturbance tightening of every row of C_N.
    let h: Vec<f64> = (0..set.n_rows())
        .map(|i| dist.map_or(Ok(0.0), |d| d.tightening(&set.row(i).0, tol)))
        .collect::<Result<_, _>>()?;
    let mirror = point_symmetry(&set, &inc, &h, &u_set.minimal(tol)?, tol);
    for (idx, v) in inc.vertices.iter().enumerate() {
        if let Some(j) = mirror.as_ref().map(|s| s[idx]).filter(|&j| j < idx) {
            // The opposite vertex was solved first: mirror its solution.
            values.push(-&values[j]);
            mus.push(mus[j]);
            continue;
        }
        // Variables (u, μ): F (A v + B u) + h <= μ g, F_u u <= g_u, 0 <= μ <= 1.
        let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
        for vertex in sys.model().vertices() {
            let fa = set.a() * (&vertex.a * v);
            let fb = set.a() * &vertex.b;
            for i in 0..set.n_rows() {
                let mut r = DVector::zeros(m + 1);
                r.rows_mut(0, m).copy_from(&fb.row(i).transpose());
                r[m] = -set.b()[i];
                rows.push((r, -fa[i] - h[i]));
            }
        }
        for (f, g) in u_set.rows() {
            let mut r = DVector::zeros(m + 1);
            r.rows_mut(0, m).copy_from(&f);
            rows.push((r, g));
        }
        let mut up = DVector::zeros(m + 1);
        up[m] = 1.0;
        rows.push((up.clone(), 1.0));
        rows.push((-up.clone(), 0.0));
        let a = DMatrix::from_fn(rows.len(), m + 1, |i, j| rows[i].0[j]);
        let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        // Only infeasibility says the set is not controlled invariant; any other
        // failure is numerical.
        let s = lp::minimize(&up, &a, &b, tol).map_err(|e| match e {
            SolverError::Infeasible => LawError::VertexInfeasible {
                vertex: idx,
                v: v.iter().copied().collect(),
            },
            e => LawError::Geometry(GeometryError::lp(format!(
                "solving LP (3.40) at vertex {idx} of the controlled invariant set"
            ))(e)),
        })?;
        let mu = s.x[m];
        let u = closest_optimal_input(&a, &b, mu, &(reference * v), tol)
            .unwrap_or_else(|| s.x.rows(0, m).into_owned());
        mus.push(mu);
        values.push(u);
    }
    // Cones: every boundary facet triangulated (consistently with its neighbours, and
    // mirrored on opposite facets of a symmetric set) and coned to the origin.
    let mut cones = Vec::new();
    for f in 0..inc.facets.len() {
        let t = match &mirror {
            Some(sigma) => inc.triangulate_facet_mirrored(f, sigma)?,
            None => inc.triangulate_facet(f)?,
        };
        cones.extend(t.simplices);
    }
    cones.sort();
    cones.dedup();
    let mut gains = Vec::new();
    let mut inverses = Vec::new();
    for cone in &cones {
        let v = DMatrix::from_fn(n, n, |i, j| inc.vertices[cone[j]][i]);
        let inv = v.clone().try_inverse().ok_or_else(|| {
            LawError::Internal(format!(
                "the cone on vertices {cone:?} is degenerate (does C_N contain the origin in its interior?)"
            ))
        })?;
        let u = DMatrix::from_fn(m, n, |i, j| values[cone[j]][i]);
        gains.push(&u * &inv);
        inverses.push(inv);
    }
    Ok(VertexControl {
        set,
        vertices: inc.vertices,
        values,
        mu: mus,
        cones,
        gains,
        inverses,
        mirror,
    })
}

/// Stage 2 of the tie-breaking rule (module docs): among the `(u, μ)` feasible for the
/// rows `a (u, μ) <= b` of LP (3.40) with `μ <= mu_star`, an input closest to `target`
/// in ℓ1, by the LP in `(u, μ, t)`: minimise `Σ t_j` with `−t <= u − target <= t`.
/// `None` when the solver fails (the caller keeps the first stage's input, which is
/// optimal too).
fn closest_optimal_input(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    mu_star: f64,
    target: &DVector<f64>,
    tol: &Tol,
) -> Option<DVector<f64>> {
    let m = target.len();
    let (rows, cols) = (a.nrows(), a.ncols());
    let mut a2 = DMatrix::zeros(rows + 1 + 2 * m, cols + m);
    a2.view_mut((0, 0), (rows, cols)).copy_from(a);
    let mut b2 = DVector::zeros(rows + 1 + 2 * m);
    b2.rows_mut(0, rows).copy_from(b);
    a2[(rows, m)] = 1.0;
    b2[rows] = mu_star;
    for j in 0..m {
        // u_j - t_j <= 0 and -u_j - t_j <= 0.
        a2[(rows + 1 + 2 * j, j)] = 1.0;
        a2[(rows + 1 + 2 * j, cols + j)] = -1.0;
        b2[rows + 1 + 2 * j] = target[j];
        a2[(rows + 2 + 2 * j, j)] = -1.0;
        a2[(rows + 2 + 2 * j, cols + j)] = -1.0;
        b2[rows + 2 + 2 * j] = -target[j];
    }
    let mut c = DVector::zeros(cols + m);
    c.rows_mut(cols, m).fill(1.0);
    lp::minimize(&c, &a2, &b2, tol)
        .ok()
        .map(|s| s.x.rows(0, m).into_owned())
}

/// The vertex permutation of x → −x when the problem at the vertices of C_N is
/// symmetric (module docs): C_N's vertices and rows come in opposite pairs, the
/// disturbance tightening `h` of each row equals that of its opposite row, and every
/// row of the minimal `u_set` has its opposite row. `None` otherwise.
fn point_symmetry(
    set: &Polytope,
    inc: &Incidence,
    h: &[f64],
    u_set: &Polytope,
    tol: &Tol,
) -> Option<Vec<usize>> {
    let sigma = inc.reflection(set.dim(), tol)?;
    let opposite = |p: &Polytope, i: usize| -> Option<usize> {
        let (a, b) = p.row(i);
        (0..p.n_rows()).find(|&j| {
            let (c, d) = p.row(j);
            (&c + &a).amax() <= tol.redundancy() && (d - b).abs() <= tol.redundancy()
        })
    };
    let rows_paired = (0..set.n_rows())
        .all(|i| opposite(set, i).is_some_and(|j| (h[i] - h[j]).abs() <= tol.feasibility()));
    let u_paired = (0..u_set.n_rows()).all(|i| opposite(u_set, i).is_some());
    (rows_paired && u_paired).then_some(sigma)
}

impl VertexControl {
    /// The cone containing `x` (the first in order whose barycentric coordinates are all
    /// non-negative within the feasibility tolerance).
    pub fn cone_of(&self, x: &DVector<f64>, tol: &Tol) -> Option<usize> {
        (0..self.cones.len()).find(|&j| (&self.inverses[j] * x).min() >= -tol.feasibility())
    }

    /// The vertex control law (3.38): `u = K^(j) x` on the cone containing x. It is
    /// positively homogeneous, so it also evaluates `u_v(r_v)` on `c · C_N`.
    pub fn eval(&self, x: &DVector<f64>, tol: &Tol) -> Option<DVector<f64>> {
        self.cone_of(x, tol).map(|j| &self.gains[j] * x)
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{dmatrix, dvector};

    use super::*;
    use crate::testing::system;

    /// x⁺ = x + (0, u): the first state is not controlled, so at a vertex (1, ±1) of the
    /// unit box every u that keeps x_2 + u in [−1, 1] reaches μ* = 1, a whole interval.
    fn drift_system(u_lower: f64) -> ConstrainedSystem {
        let a = DMatrix::identity(2, 2);
        let b = dmatrix![0.0; 1.0];
        let x = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
        let u = Polytope::from_box(&[u_lower], &[1.0]).unwrap();
        system(&[(a, b)], &x, &u, None)
    }

    fn value_at(vc: &VertexControl, v: &DVector<f64>) -> f64 {
        let i = vc
            .vertices
            .iter()
            .position(|w| (w - v).amax() < 1e-12)
            .unwrap();
        vc.values[i][0]
    }

    #[test]
    fn ties_go_to_the_least_norm_or_to_the_reference_input() {
        let tol = Tol::default();
        let sys = drift_system(-1.0);
        let c_n = sys.x().clone();
        // At (1, 1) the optimal inputs are [−1, 0]: least norm 0; towards K v = −0.9 for
        // K = (−0.3, −0.6); towards K v = −4 (outside U) the bound −1.
        let vc = vertex_control(&sys, &c_n, &tol).unwrap();
        assert!(vc.mu.iter().all(|&mu| (mu - 1.0).abs() < 1e-12));
        assert_eq!(value_at(&vc, &dvector![1.0, 1.0]), 0.0);
        let k = dmatrix![-0.3, -0.6];
        let vc = vertex_control_towards(&sys, &c_n, &k, &tol).unwrap();
        assert!((value_at(&vc, &dvector![1.0, 1.0]) + 0.9).abs() < 1e-12);
        assert!((value_at(&vc, &dvector![1.0, -1.0]) - 0.3).abs() < 1e-12);
        let vc = vertex_control_towards(&sys, &c_n, &dmatrix![-2.0, -2.0], &tol).unwrap();
        assert_eq!(value_at(&vc, &dvector![1.0, 1.0]), -1.0);
        assert!(vertex_control_towards(&sys, &c_n, &dmatrix![1.0], &tol).is_err());
    }

    #[test]
    fn symmetric_problems_get_odd_values_and_mirrored_cones() {
        let tol = Tol::default();
        let sys = drift_system(-1.0);
        let vc = vertex_control_towards(&sys, sys.x(), &dmatrix![-0.3, -0.6], &tol).unwrap();
        let sigma = vc.mirror.clone().expect("the problem is symmetric");
        for (i, &j) in sigma.iter().enumerate() {
            assert_eq!(vc.vertices[j], -&vc.vertices[i]);
            assert_eq!(vc.values[j], -&vc.values[i]);
        }
        for cone in &vc.cones {
            let mut image: Vec<usize> = cone.iter().map(|&i| sigma[i]).collect();
            image.sort_unstable();
            assert!(vc.cones.contains(&image));
        }
        for x in [dvector![0.3, 0.9], dvector![-0.7, 0.2], dvector![1.0, -0.4]] {
            let (u, w) = (vc.eval(&x, &tol).unwrap(), vc.eval(&-&x, &tol).unwrap());
            assert!((u + w).amax() < 1e-12);
        }
        // An asymmetric U: no mirror, and the value at (−1, 1) is solved on its own
        // (the optimal inputs there are [−1, 0] ∩ U, nearest to K v = −0.3).
        let sys = drift_system(-0.5);
        let vc = vertex_control_towards(&sys, sys.x(), &dmatrix![-0.3, -0.6], &tol).unwrap();
        assert!(vc.mirror.is_none());
        assert!((value_at(&vc, &dvector![-1.0, 1.0]) + 0.3).abs() < 1e-12);
        assert_eq!(value_at(&vc, &dvector![1.0, 1.0]), -0.5);
    }
}
