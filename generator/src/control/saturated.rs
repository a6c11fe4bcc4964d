//! Explicit interpolating control with a saturated outer controller (Sect. 5.2, used in
//! Sect. 7.2 and Ch. 8).
//!
//! The lower facets of conv(Ω_s × {1} ∪ Ω_max × {0}) give simplices on which c*(x) and
//! the outer part r_v(x) of the LP split are affine. The input
//! `u = c·sat(K_s r_v / c) + K (x - r_v)` clamps each channel of the affine `K_s r_v`
//! between the affine bounds `c·u_lower` and `c·u_upper`, so each simplex splits along
//! at most 2m hyperplanes into convex pieces with an affine law each.

use nalgebra::{DMatrix, DVector};

use super::explicit::{lift, lower_simplices};
use super::LawError;
use crate::geometry::{Polytope, Tol};
use crate::pwa::{affine_interpolant, simplex_polytope, AffineLaw, PwaLaw, RegionParts};

/// Builds the explicit law between `sat(K_s x)` over `omega_s` and `u = K x` over
/// `omega_max` (unmerged).
pub fn explicit_saturated_law(
    omega_s: &Polytope,
    k_s: &DMatrix<f64>,
    lower: &DVector<f64>,
    upper: &DVector<f64>,
    omega_max: &Polytope,
    k: &DMatrix<f64>,
    tol: &Tol,
) -> Result<PwaLaw, LawError> {
    let n = omega_s.dim();
    let m = k.nrows();
    let outer = omega_s.vertices(tol)?;
    let inner = omega_max.vertices(tol)?;
    // Lifted points; each carries its r_v (the point itself at height 1, zero at 0).
    let mut lifted: Vec<(DVector<f64>, DVector<f64>)> = Vec::new();
    for v in &outer {
        lifted.push((lift(v, 1.0), v.clone()));
    }
    for w in &inner {
        lifted.push((lift(w, 0.0), DVector::zeros(n)));
    }
    let points: Vec<DVector<f64>> = lifted.iter().map(|p| p.0.clone()).collect();
    let mut regions: Vec<RegionParts> = vec![(
        omega_max.clone(),
        inner.clone(),
        AffineLaw {
            f: k.clone(),
            g: DVector::zeros(m),
        },
        Some((DVector::zeros(n), 0.0)),
    )];
    for simplex in lower_simplices(&points, tol)? {
        let mut xs = Vec::new();
        let mut rvs = Vec::new();
        let mut cs = Vec::new();
        for p in &simplex {
            let rv = lifted
                .iter()
                .find(|q| (&q.0 - p).amax() <= tol.feasibility)
                .map(|q| q.1.clone())
                .ok_or_else(|| {
                    LawError::Unsupported("bug in icgen: unknown Cayley vertex".into())
                })?;
            xs.push(p.rows(0, n).into_owned());
            rvs.push(rv);
            cs.push(DVector::from_element(1, p[n]));
        }
        let flat = || LawError::Unsupported("bug in icgen: flat Cayley simplex".into());
        let set = simplex_polytope(&xs, tol).ok_or_else(flat)?;
        let rv = affine_interpolant(&xs, &rvs).ok_or_else(flat)?; // r_v = R x + r
        let c = affine_interpolant(&xs, &cs).ok_or_else(flat)?; // c = γ·x + γ0
        let gamma = c.f.row(0).transpose();
        let gamma0 = c.g[0];
        // Channel i: a_i(x) = (K_s r_v(x))_i; bounds c(x)·lower_i, c(x)·upper_i.
        let ksr = AffineLaw {
            f: k_s * &rv.f,
            g: k_s * &rv.g,
        };
        // The unsaturated part K (x - r_v).
        let base = AffineLaw {
            f: k - k * &rv.f,
            g: -(k * &rv.g),
        };
        for pattern in 0..3usize.pow(m as u32) {
            let mut rows: Vec<(DVector<f64>, f64)> = set.rows();
            let mut law = base.clone();
            let mut code = pattern;
            for i in 0..m {
                let mode = code % 3;
                code /= 3;
                let a_f = ksr.f.row(i).transpose();
                let a_g = ksr.g[i];
                // lo(x) = a(x) - c(x)·lower_i, hi(x) = a(x) - c(x)·upper_i.
                let lo_f = &a_f - &gamma * lower[i];
                let lo_g = a_g - gamma0 * lower[i];
                let hi_f = &a_f - &gamma * upper[i];
                let hi_g = a_g - gamma0 * upper[i];
                let (add_f, add_g) = match mode {
                    0 => {
                        rows.push((lo_f.clone(), -lo_g)); // a <= c·lower
                        (&gamma * lower[i], gamma0 * lower[i])
                    }
                    1 => {
                        rows.push((-lo_f.clone(), lo_g)); // a >= c·lower
                        rows.push((hi_f.clone(), -hi_g)); // a <= c·upper
                        (a_f.clone(), a_g)
                    }
                    _ => {
                        rows.push((-hi_f.clone(), hi_g)); // a >= c·upper
                        (&gamma * upper[i], gamma0 * upper[i])
                    }
                };
                let mut fr = law.f.row(i).transpose();
                fr += add_f;
                law.f.set_row(i, &fr.transpose());
                law.g[i] += add_g;
            }
            let a = DMatrix::from_fn(rows.len(), n, |r, j| rows[r].0[j]);
            let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
            let piece = Polytope::try_new(a, b, tol)?;
            let ball = match piece.chebyshev_ball(tol) {
                Ok(ball) => ball,
                Err(_) => continue,
            };
            if ball.radius <= PIECE_MIN_RADIUS_FACTOR * tol.feasibility {
                continue; // empty or lower-dimensional piece
            }
            let piece = piece.minimal(tol)?;
            let vertices = piece.vertices(tol)?;
            regions.push((piece, vertices, law, Some((gamma.clone(), gamma0))));
        }
    }
    Ok(PwaLaw::from_regions(omega_s.clone(), regions))
}

/// Pieces whose inscribed ball is below this many feasibility tolerances are slivers
/// of a clamp hyperplane through a vertex, not regions.
const PIECE_MIN_RADIUS_FACTOR: f64 = 10.0;
