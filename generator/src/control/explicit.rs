//! Explicit interpolating control via LP (Algorithm 4.2) as one convex hull.
//!
//! The pairs (x, c) feasible for LP (4.10) form the Cayley polytope
//! conv(C_N × {1} ∪ Ω_max × {0}) in R^{n+1}, and c*(x) is its lower boundary. Its
//! lower facets other than Ω_max × {0}, triangulated consistently, project onto a
//! simplicial partition of C_N \ Ω_max on which c* and the interpolated input are
//! affine: vertex-control values at the vertices of C_N, u = Kv at those of Ω_max.
//! Inside Ω_max the law is u = Kx.
//!
//! When C_N and Ω_max are symmetric about the origin, so is the Cayley polytope under
//! `(x, h) → (−x, h)`, and its lower facets are triangulated in the paired pulling
//! order ([`Incidence::triangulate_facet_mirrored`]): the simplices over `−F` are the
//! mirror images of those over `F`. With the odd vertex values of a symmetric problem
//! (see `vertex`) and `u = Kx` on Ω_max, the interpolating law is then odd,
//! `u(−x) = −u(x)`, and c* even, up to rounding.

use nalgebra::{DMatrix, DVector};

use super::{LawError, VertexControl};
use crate::geometry::{Incidence, Polytope};
use crate::pwa::{affine_interpolant, simplex_polytope, AffineLaw, PwaLaw, RegionParts};
use crate::Tol;

/// Builds the explicit interpolating law between vertex control `vc` over C_N and the
/// gain `k` over `omega_max` (unmerged; see [`PwaLaw::merged`]).
pub fn explicit_interpolating_law(
    vc: &VertexControl,
    omega_max: &Polytope,
    k: &DMatrix<f64>,
    tol: &Tol,
) -> Result<PwaLaw, LawError> {
    let inner_vertices = omega_max.vertices(tol)?;
    let outer: Vec<(DVector<f64>, DVector<f64>)> = vc
        .vertices
        .iter()
        .cloned()
        .zip(vc.values.iter().cloned())
        .collect();
    let inner: Vec<(DVector<f64>, DVector<f64>)> =
        inner_vertices.iter().map(|w| (w.clone(), k * w)).collect();
    let mut all = vec![omega_max_region(omega_max, inner_vertices, k)];
    all.extend(interpolation_partition(&outer, &inner, 0.0, tol)?);
    Ok(PwaLaw::from_regions(vc.set.clone(), all, tol))
}

/// The explicit two-level interpolating law of Sect. 4.4: between vertex control over
/// C_N and vertex control over the intermediate set C_s on C_N \ C_s, between vertex
/// control over C_s and the gain `k` on C_s \ Ω_max, and `u = Kx` on Ω_max. The
/// coefficient reported is `1 + c_1*` on the outer level and `c_2*` on the inner one, a
/// single quantity that never increases along the closed loop.
pub fn explicit_two_level_law(
    vc_n: &VertexControl,
    vc_s: &VertexControl,
    omega_max: &Polytope,
    k: &DMatrix<f64>,
    tol: &Tol,
) -> Result<PwaLaw, LawError> {
    let inner_vertices = omega_max.vertices(tol)?;
    let outer: Vec<(DVector<f64>, DVector<f64>)> = vc_n
        .vertices
        .iter()
        .cloned()
        .zip(vc_n.values.iter().cloned())
        .collect();
    let middle: Vec<(DVector<f64>, DVector<f64>)> = vc_s
        .vertices
        .iter()
        .cloned()
        .zip(vc_s.values.iter().cloned())
        .collect();
    let inner: Vec<(DVector<f64>, DVector<f64>)> =
        inner_vertices.iter().map(|w| (w.clone(), k * w)).collect();
    let mut all = vec![omega_max_region(omega_max, inner_vertices, k)];
    all.extend(interpolation_partition(&middle, &inner, 0.0, tol)?);
    all.extend(interpolation_partition(&outer, &middle, 1.0, tol)?);
    Ok(PwaLaw::from_regions(vc_n.set.clone(), all, tol))
}

fn omega_max_region(
    omega_max: &Polytope,
    vertices: Vec<DVector<f64>>,
    k: &DMatrix<f64>,
) -> RegionParts {
    let n = omega_max.dim();
    (
        omega_max.clone(),
        vertices,
        AffineLaw {
            f: k.clone(),
            g: DVector::zeros(k.nrows()),
        },
        Some((DVector::zeros(n), 0.0)),
    )
}

/// The simplices of conv(outer × {1} ∪ inner × {0}) \ inner, from the lower facets of
/// the Cayley polytope, with the affine interpolants of the control values and of the
/// height (the interpolation coefficient, shifted by `offset`).
fn interpolation_partition(
    outer: &[(DVector<f64>, DVector<f64>)],
    inner: &[(DVector<f64>, DVector<f64>)],
    offset: f64,
    tol: &Tol,
) -> Result<Vec<RegionParts>, LawError> {
    let n = outer[0].0.len();
    let mut lifted: Vec<(DVector<f64>, DVector<f64>, f64)> = Vec::new();
    for (v, u) in outer {
        lifted.push((lift(v, 1.0), u.clone(), 1.0));
    }
    for (w, u) in inner {
        lifted.push((lift(w, 0.0), u.clone(), 0.0));
    }
    let points: Vec<DVector<f64>> = lifted.iter().map(|p| p.0.clone()).collect();
    let value_of = |p: &DVector<f64>| -> Result<(DVector<f64>, f64), LawError> {
        lifted
            .iter()
            .find(|q| (&q.0 - p).amax() <= tol.feasibility())
            .map(|q| (q.1.clone(), q.2))
            .ok_or_else(|| LawError::Internal("a Cayley-polytope vertex has no source".into()))
    };
    let mut regions = Vec::new();
    for simplex in lower_simplices(&points, tol)? {
        let mut xs = Vec::with_capacity(n + 1);
        let mut us = Vec::with_capacity(n + 1);
        let mut cs = Vec::with_capacity(n + 1);
        for p in &simplex {
            let (u, h) = value_of(p)?;
            xs.push(p.rows(0, n).into_owned());
            us.push(u);
            cs.push(DVector::from_element(1, h + offset));
        }
        // A flat simplex (its points span less than R^n within the tolerances: nearly
        // parallel rows, or a tiny cell) covers no volume, so it is no region; the
        // certificate's partition check proves that the others still cover the domain.
        let (Some(set), Some(law), Some(c)) = (
            simplex_polytope(&xs, tol),
            affine_interpolant(&xs, &us),
            affine_interpolant(&xs, &cs),
        ) else {
            continue;
        };
        regions.push((set, xs, law, Some((c.f.row(0).transpose(), c.g[0]))));
    }
    Ok(regions)
}

/// `(x, h)` in R^{n+1}: a point of the Cayley polytope at height h.
pub(super) fn lift(x: &DVector<f64>, h: f64) -> DVector<f64> {
    let n = x.len();
    let mut p = DVector::zeros(n + 1);
    p.rows_mut(0, n).copy_from(x);
    p[n] = h;
    p
}

/// A lower facet of the Cayley polytope other than its bottom facet, as lifted points
/// `(x, h)`, with the simplices of its part of a consistent triangulation.
pub(super) struct LowerFacet {
    pub(super) vertices: Vec<DVector<f64>>,
    pub(super) simplices: Vec<Vec<DVector<f64>>>,
}

/// The simplices, as lifted points `(x, h)`, of a consistent triangulation of the lower
/// facets of the Cayley polytope `conv(points)` other than its bottom facet (the inner
/// set at height 0, which must be a facet).
pub(super) fn lower_simplices(
    points: &[DVector<f64>],
    tol: &Tol,
) -> Result<Vec<Vec<DVector<f64>>>, LawError> {
    Ok(lower_facets(points, tol)?
        .into_iter()
        .flat_map(|f| f.simplices)
        .collect())
}

/// The lower facets of the Cayley polytope `conv(points)` other than its bottom facet
/// (which must be a facet), in canonical facet order.
pub(super) fn lower_facets(
    points: &[DVector<f64>],
    tol: &Tol,
) -> Result<Vec<LowerFacet>, LawError> {
    let n = points[0].len() - 1;
    let inc = Incidence::of_points(points, tol)?;
    let mirror = inc.reflection(n, tol);
    let mut facets = Vec::new();
    let mut bottom = false;
    for (f, (normal, _)) in inc.facets.iter().enumerate() {
        if normal[n] >= -tol.zero_pivot() {
            continue; // upper or vertical facet
        }
        if inc.facet_vertices[f]
            .iter()
            .all(|&i| inc.vertices[i][n].abs() <= tol.feasibility())
        {
            bottom = true; // inner × {0}
            continue;
        }
        let triangulation = match &mirror {
            Some(sigma) => inc.triangulate_facet_mirrored(f, sigma)?,
            None => inc.triangulate_facet(f)?,
        };
        let simplices = triangulation
            .simplices
            .iter()
            .map(|simplex| simplex.iter().map(|&i| inc.vertices[i].clone()).collect())
            .collect();
        facets.push(LowerFacet {
            vertices: inc.facet_vertices[f]
                .iter()
                .map(|&i| inc.vertices[i].clone())
                .collect(),
            simplices,
        });
    }
    if !bottom {
        return Err(LawError::Internal(
            "the inner set × {0} is not a facet of the Cayley polytope (is it \
             full-dimensional and inside the outer set?)"
                .into(),
        ));
    }
    Ok(facets)
}
