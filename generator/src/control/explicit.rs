//! Explicit interpolating control via LP (Algorithm 4.2) as one convex hull.
//!
//! The pairs (x, c) feasible for LP (4.10) form the Cayley polytope
//! conv(C_N × {1} ∪ Ω_max × {0}) in R^{n+1}, and c*(x) is its lower boundary. Its
//! lower facets other than Ω_max × {0}, triangulated consistently, project onto a
//! simplicial partition of C_N \ Ω_max on which c* and the interpolated input are
//! affine: vertex-control values at the vertices of C_N, u = Kv at those of Ω_max.
//! Inside Ω_max the law is u = Kx.

use nalgebra::{DMatrix, DVector};

use super::{LawError, VertexControl};
use crate::geometry::{Incidence, Polytope, Tol};
use crate::pwa::{affine_interpolant, simplex_polytope, AffineLaw, PwaLaw};

/// Builds the explicit interpolating law between vertex control `vc` over C_N and the
/// gain `k` over `omega_max` (unmerged; see [`PwaLaw::merged`]).
pub fn explicit_interpolating_law(
    vc: &VertexControl,
    omega_max: &Polytope,
    k: &DMatrix<f64>,
    tol: &Tol,
) -> Result<PwaLaw, LawError> {
    let n = vc.set.dim();
    let m = k.nrows();
    let inner_vertices = omega_max.vertices(tol)?;
    // Lifted points with their control values and heights.
    let mut lifted: Vec<(DVector<f64>, DVector<f64>, f64)> = Vec::new();
    for (v, u) in vc.vertices.iter().zip(&vc.values) {
        lifted.push((lift(v, 1.0), u.clone(), 1.0));
    }
    for w in &inner_vertices {
        lifted.push((lift(w, 0.0), k * w, 0.0));
    }
    let points: Vec<DVector<f64>> = lifted.iter().map(|p| p.0.clone()).collect();
    let inc = Incidence::of_points(&points, tol)?;
    // Values of the incidence's vertices (it keeps hull vertices only, reordered).
    let value_of = |p: &DVector<f64>| -> Result<(DVector<f64>, f64), LawError> {
        lifted
            .iter()
            .find(|q| (&q.0 - p).amax() <= tol.feasibility)
            .map(|q| (q.1.clone(), q.2))
            .ok_or_else(|| {
                LawError::Unsupported("bug in icgen: a Cayley-polytope vertex has no source".into())
            })
    };
    let mut regions = Vec::new();
    let mut omega_region = false;
    for (f, (normal, _)) in inc.facets.iter().enumerate() {
        if normal[n] >= -tol.zero_pivot {
            continue; // upper or vertical facet
        }
        let on = &inc.facet_vertices[f];
        if on
            .iter()
            .all(|&i| inc.vertices[i][n].abs() <= tol.feasibility)
        {
            omega_region = true; // Ω_max × {0}
            continue;
        }
        for simplex in inc.triangulate_facet(f)?.simplices {
            let mut xs = Vec::with_capacity(n + 1);
            let mut us = Vec::with_capacity(n + 1);
            let mut cs = Vec::with_capacity(n + 1);
            for &i in &simplex {
                let p = &inc.vertices[i];
                let (u, h) = value_of(p)?;
                xs.push(p.rows(0, n).into_owned());
                us.push(u);
                cs.push(DVector::from_element(1, h));
            }
            let (Some(set), Some(law), Some(c)) = (
                simplex_polytope(&xs, tol),
                affine_interpolant(&xs, &us),
                affine_interpolant(&xs, &cs),
            ) else {
                return Err(LawError::Unsupported(format!(
                    "bug in icgen: a lower facet of the Cayley polytope gave a flat simplex {:?}",
                    xs.iter().map(|x| x.as_slice().to_vec()).collect::<Vec<_>>()
                )));
            };
            let coefficient = (c.f.row(0).transpose(), c.g[0]);
            regions.push((set, xs, law, Some(coefficient)));
        }
    }
    if !omega_region {
        return Err(LawError::Unsupported(
            "bug in icgen: Ω_max × {0} is not a facet of the Cayley polytope (is Ω_max full-dimensional and inside C_N?)".into(),
        ));
    }
    // Ω_max first: the emitted tree and the sequential search find it first.
    let mut all = vec![(
        omega_max.clone(),
        inner_vertices,
        AffineLaw {
            f: k.clone(),
            g: DVector::zeros(m),
        },
        Some((DVector::zeros(n), 0.0)),
    )];
    all.extend(regions);
    Ok(PwaLaw::from_regions(vc.set.clone(), all))
}

fn lift(x: &DVector<f64>, h: f64) -> DVector<f64> {
    let n = x.len();
    let mut p = DVector::zeros(n + 1);
    p.rows_mut(0, n).copy_from(x);
    p[n] = h;
    p
}
