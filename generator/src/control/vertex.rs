//! Vertex control (Sect. 3.4): admissible control values at the vertices of C_N chosen
//! by LP (3.40), the simplicial partition of C_N (each boundary facet triangulated and
//! coned to the origin) and the gains K^(j) = U^(j) (V^(j))⁻¹ (3.39).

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
}

/// Solves LP (3.40) at every vertex of `c_n`: the admissible `u` that pushes the
/// successor furthest inside (minimal μ with `A_i v + B_i u + D w ∈ μ C_N` for every
/// model vertex and every w), then builds the simplicial partition.
pub fn vertex_control(
    sys: &ConstrainedSystem,
    c_n: &Polytope,
    tol: &Tol,
) -> Result<VertexControl, LawError> {
    let u_set = sys.u();
    let dist = sys.model().disturbance();
    let set = c_n.minimal(tol)?;
    let inc = Incidence::of_polytope(&set, tol)?;
    let n = set.dim();
    let m = u_set.dim();
    let mut values = Vec::new();
    let mut mus = Vec::new();
    // Disturbance tightening of every row of C_N.
    let h: Vec<f64> = (0..set.n_rows())
        .map(|i| dist.map_or(Ok(0.0), |d| d.tightening(&set.row(i).0, tol)))
        .collect::<Result<_, _>>()?;
    for (idx, v) in inc.vertices.iter().enumerate() {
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
        mus.push(s.x[m]);
        values.push(s.x.rows(0, m).into_owned());
    }
    // Cones: every boundary facet triangulated (consistently with its neighbours) and
    // coned to the origin.
    let mut cones = Vec::new();
    for f in 0..inc.facets.len() {
        for s in inc.triangulate_facet(f)?.simplices {
            cones.push(s);
        }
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
    })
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
