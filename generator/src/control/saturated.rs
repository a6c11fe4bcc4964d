//! Explicit interpolating control with a saturated outer controller (Sect. 5.2, used in
//! Sect. 7.2 and Ch. 8).
//!
//! The lower facets of conv(Ω_s × {1} ∪ Ω_max × {0}) project onto the cells of the
//! parametric LP (4.10) on conv(Ω_s ∪ Ω_max) \ Ω_max (Ω_s \ Ω_max when Ω_max ⊆ Ω_s, the
//! usual case), on which c*(x) is affine. A lower facet is the
//! hull of a face F of Ω_s at height 1 and a face G of Ω_max at height 0, and
//! `dim F + dim G >= n - 1`. When equality holds (the usual, general-position case) the
//! split `x = r_v + r_o`, `r_v ∈ c F`, `r_o ∈ (1 - c) G` is unique, so r_v(x) is affine
//! on the whole cell, and — as the book notes in Sect. 7.2, step 2 of Algorithm 4.2 is
//! not needed with a saturated global controller — the cell is used as it is. Otherwise
//! the optimal r_v is not unique and the cell is triangulated, which selects one affine
//! r_v per simplex, continuous across simplices.
//!
//! The input `u = c·sat(K_s r_v / c) + K (x - r_v)` clamps each channel of the affine
//! `K_s r_v` between the affine bounds `c·u_lower` and `c·u_upper`, so each cell (or
//! simplex) splits along at most 2m hyperplanes into convex pieces with an affine law
//! each.

use nalgebra::{DMatrix, DVector};

use super::explicit::{lift, lower_facets};
use super::LawError;
use crate::geometry::{affine_dimension, convex_hull, Polytope};
use crate::pwa::{affine_interpolant, simplex_polytope, AffineLaw, PwaLaw, RegionParts};
use crate::tol::PIECE_MIN_RADIUS_FACTOR;
use crate::Tol;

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
    let mut points: Vec<DVector<f64>> = outer.iter().map(|v| lift(v, 1.0)).collect();
    points.extend(inner.iter().map(|w| lift(w, 0.0)));
    let mut regions: Vec<RegionParts> = vec![(
        omega_max.clone(),
        inner.clone(),
        AffineLaw {
            f: k.clone(),
            g: DVector::zeros(m),
        },
        Some((DVector::zeros(n), 0.0)),
    )];
    let clamp = Clamp {
        k_s,
        lower,
        upper,
        k,
    };
    for facet in lower_facets(&points, tol)? {
        let project = |on_top: bool| -> Vec<DVector<f64>> {
            facet
                .vertices
                .iter()
                .filter(|p| (p[n] > 0.5) == on_top)
                .map(|p| p.rows(0, n).into_owned())
                .collect()
        };
        let (top, bottom) = (project(true), project(false));
        if affine_dimension(&top, tol) + affine_dimension(&bottom, tol) + 1 == n {
            // A fine cell: r_v and c are affine on all of it, so any simplex of the
            // facet gives their (common) affine maps.
            // Any simplex of the facet that is not flat; a facet made of flat ones only
            // covers no volume.
            let Some((rv, c)) = facet.simplices.iter().find_map(|s| interpolants(s, n)) else {
                continue;
            };
            let mut cell_points = top;
            cell_points.extend(bottom);
            let cell = convex_hull(&cell_points, tol)?;
            regions.extend(clamp.pieces(&cell, &rv, &c, tol)?);
        } else {
            for simplex in &facet.simplices {
                // A flat simplex covers no volume, so it is no region; the certificate's
                // partition check proves that the others still cover the domain.
                let Some((rv, c)) = interpolants(simplex, n) else {
                    continue;
                };
                let xs: Vec<DVector<f64>> =
                    simplex.iter().map(|p| p.rows(0, n).into_owned()).collect();
                let Some(set) = simplex_polytope(&xs, tol) else {
                    continue;
                };
                regions.extend(clamp.pieces(&set, &rv, &c, tol)?);
            }
        }
    }
    // The lower facets cover conv(Ω_s ∪ Ω_max), which is the law's domain: its
    // successors stay in c·Ω_s + (1 - c)·Ω_max. That is Ω_s itself when Ω_max ⊆ Ω_s
    // (the usual case); Ω_s of a saturated gain need not contain Ω_max of the inner
    // gain, and the law is then certified on the hull.
    let domain = if inner.iter().all(|w| omega_s.contains_point(w, tol)) {
        omega_s.clone()
    } else {
        let mut all = outer.clone();
        all.extend(inner.iter().cloned());
        convex_hull(&all, tol)?
    };
    Ok(PwaLaw::from_regions(domain, regions, tol))
}

/// The affine interpolants over a lifted simplex of r_v (the point itself at height 1,
/// zero at height 0) and of c (the height); `None` when the simplex is flat.
fn interpolants(simplex: &[DVector<f64>], n: usize) -> Option<(AffineLaw, AffineLaw)> {
    let xs: Vec<DVector<f64>> = simplex.iter().map(|p| p.rows(0, n).into_owned()).collect();
    let rvs: Vec<DVector<f64>> = simplex
        .iter()
        .zip(&xs)
        .map(|(p, x)| {
            if p[n] > 0.5 {
                x.clone()
            } else {
                DVector::zeros(n)
            }
        })
        .collect();
    let cs: Vec<DVector<f64>> = simplex
        .iter()
        .map(|p| DVector::from_element(1, p[n]))
        .collect();
    let rv = affine_interpolant(&xs, &rvs)?; // r_v = R x + r
    let c = affine_interpolant(&xs, &cs)?; // c = γ·x + γ0
    Some((rv, c))
}

/// The saturated outer controller and the inner gain.
struct Clamp<'a> {
    k_s: &'a DMatrix<f64>,
    lower: &'a DVector<f64>,
    upper: &'a DVector<f64>,
    k: &'a DMatrix<f64>,
}

impl Clamp<'_> {
    /// The pieces of `set` (where r_v and c are the affine maps `rv`, `c`) on which each
    /// channel of `c·sat(K_s r_v / c)` is in one mode (below, between, above the bounds),
    /// with the law of each.
    fn pieces(
        &self,
        set: &Polytope,
        rv: &AffineLaw,
        c: &AffineLaw,
        tol: &Tol,
    ) -> Result<Vec<RegionParts>, LawError> {
        // The unsaturated part K (x - r_v).
        let base = AffineLaw {
            f: self.k - self.k * &rv.f,
            g: -(self.k * &rv.g),
        };
        let term = SaturatedTerm {
            gain: self.k_s,
            r: rv.clone(),
            scale: c.clone(),
        };
        let coefficient = (c.f.row(0).transpose(), c.g[0]);
        saturation_pieces(
            set,
            &base,
            &[term],
            (self.lower, self.upper),
            Some(coefficient),
            tol,
        )
    }
}

/// A saturated part `λ(x)·sat(K r(x) / λ(x))` of an input, with r and λ affine on a set
/// (λ as a one-row law): each channel clamps the affine `K r` between the affine bounds
/// `λ·lower` and `λ·upper`.
pub(super) struct SaturatedTerm<'a> {
    /// The saturated gain K.
    pub gain: &'a DMatrix<f64>,
    /// r(x).
    pub r: AffineLaw,
    /// λ(x), one row.
    pub scale: AffineLaw,
}

/// The pieces of `set` on which `base(x) + Σ_t λ_t sat(K_t r_t / λ_t)` is affine: every
/// channel of every term in one mode (below, between, above its bounds), each piece
/// with its affine law (and `coefficient`, the c* of every piece, when given).
pub(super) fn saturation_pieces(
    set: &Polytope,
    base: &AffineLaw,
    terms: &[SaturatedTerm<'_>],
    (lower, upper): (&DVector<f64>, &DVector<f64>),
    coefficient: Option<(DVector<f64>, f64)>,
    tol: &Tol,
) -> Result<Vec<RegionParts>, LawError> {
    let n = set.dim();
    let m = base.f.nrows();
    // lo_i(x) = a_i(x) - λ(x)·lower_i and hi_i(x) = a_i(x) - λ(x)·upper_i, with
    // a_i = (K r)_i. When one vanishes on the whole set (a vertex of the saturated
    // controller's set on the saturation boundary, with r = λ·v there), the
    // neighbouring modes give the same law on the same set: only the middle one is
    // kept, or the set would be covered twice.
    let corners = set.vertices(tol)?;
    struct Channel {
        lo: (DVector<f64>, f64),
        hi: (DVector<f64>, f64),
        a: (DVector<f64>, f64),
        bound: (f64, f64),
        gamma: (DVector<f64>, f64),
        row: usize,
    }
    let mut channels = Vec::new();
    for t in terms {
        let kr = AffineLaw {
            f: t.gain * &t.r.f,
            g: t.gain * &t.r.g,
        };
        let gamma = t.scale.f.row(0).transpose();
        let gamma0 = t.scale.g[0];
        for i in 0..m {
            let a_f = kr.f.row(i).transpose();
            let a_g = kr.g[i];
            channels.push(Channel {
                lo: (&a_f - &gamma * lower[i], a_g - gamma0 * lower[i]),
                hi: (&a_f - &gamma * upper[i], a_g - gamma0 * upper[i]),
                a: (a_f, a_g),
                bound: (lower[i], upper[i]),
                gamma: (gamma.clone(), gamma0),
                row: i,
            });
        }
    }
    let vanishes = |(f, g): &(DVector<f64>, f64), bound: f64, (gf, g0): &(DVector<f64>, f64)| {
        corners.iter().all(|v| {
            let lambda = gf.dot(v) + g0;
            (f.dot(v) + g).abs() <= tol.feasibility() * (1.0 + (bound * lambda).abs())
        })
    };
    let mut out = Vec::new();
    'patterns: for pattern in 0..3usize.pow(channels.len() as u32) {
        let mut rows: Vec<(DVector<f64>, f64)> = set.rows();
        let mut law = base.clone();
        let mut code = pattern;
        for ch in &channels {
            let mode = code % 3;
            code /= 3;
            if (mode == 0 && vanishes(&ch.lo, ch.bound.0, &ch.gamma))
                || (mode == 2 && vanishes(&ch.hi, ch.bound.1, &ch.gamma))
            {
                continue 'patterns;
            }
            let (gamma, gamma0) = (&ch.gamma.0, ch.gamma.1);
            let (add_f, add_g) = match mode {
                0 => {
                    rows.push((ch.lo.0.clone(), -ch.lo.1)); // a <= λ·lower
                    (gamma * ch.bound.0, gamma0 * ch.bound.0)
                }
                1 => {
                    rows.push((-ch.lo.0.clone(), ch.lo.1)); // a >= λ·lower
                    rows.push((ch.hi.0.clone(), -ch.hi.1)); // a <= λ·upper
                    (ch.a.0.clone(), ch.a.1)
                }
                _ => {
                    rows.push((-ch.hi.0.clone(), ch.hi.1)); // a >= λ·upper
                    (gamma * ch.bound.1, gamma0 * ch.bound.1)
                }
            };
            let mut fr = law.f.row(ch.row).transpose();
            fr += add_f;
            law.f.set_row(ch.row, &fr.transpose());
            law.g[ch.row] += add_g;
        }
        let a = DMatrix::from_fn(rows.len(), n, |r, j| rows[r].0[j]);
        let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        let piece = Polytope::try_new(a, b, tol)?;
        // The piece lies in the (bounded) set, so every failure here is numerical: an
        // error, never a silently missing piece.
        let ball = piece.chebyshev_ball(tol)?;
        if ball.radius <= PIECE_MIN_RADIUS_FACTOR * tol.feasibility() {
            continue; // empty or lower-dimensional piece
        }
        let piece = piece.minimal(tol)?;
        let vertices = piece.vertices(tol)?;
        out.push((piece, vertices, law, coefficient.clone()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use nalgebra::{dvector, DMatrix, DVector};

    use super::*;
    use crate::control::{implicit_interpolating_control, OuterLaw};
    use crate::testing::SplitMix64;

    /// Ω_s the box [-2, 2]², Ω_max the octagon |x_i| <= 1, |x_1| + |x_2| <= 1.5. Each
    /// axis edge of the octagon is parallel to an edge of the box, so the Cayley facet
    /// over them is a trapezoid on which r_v is not unique (triangulated, 2 simplices);
    /// each diagonal edge meets a box corner in a triangle (a fine cell, used whole).
    #[test]
    fn fine_cells_whole_degenerate_cells_triangulated() {
        let tol = Tol::default();
        let omega_s = Polytope::from_box(&[-2.0, -2.0], &[2.0, 2.0]).unwrap();
        let mut rows = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0])
            .unwrap()
            .rows();
        for (s1, s2) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let a: DVector<f64> = dvector![s1, s2] / 2f64.sqrt();
            rows.push((a, 1.5 / 2f64.sqrt()));
        }
        let omega_max = Polytope::from_rows(2, &rows);
        let k_s = DMatrix::from_row_slice(1, 2, &[-0.4, -0.6]);
        let k = DMatrix::from_row_slice(1, 2, &[-0.7, -1.1]);
        let (lower, upper) = (dvector![-1.0], dvector![1.0]);
        let law =
            explicit_saturated_law(&omega_s, &k_s, &lower, &upper, &omega_max, &k, &tol).unwrap();
        let corner_cells: Vec<Polytope> = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
            .iter()
            .map(|&(s1, s2)| {
                let xs = [
                    dvector![2.0 * s1, 2.0 * s2],
                    dvector![1.0 * s1, 0.5 * s2],
                    dvector![0.5 * s1, 1.0 * s2],
                ];
                simplex_polytope(&xs, &tol).unwrap()
            })
            .collect();
        // Each fine corner cell is one region (the clamp does not cut it here).
        for cell in &corner_cells {
            let whole = law
                .regions
                .iter()
                .filter(|r| r.set.set_eq(cell, &tol).unwrap())
                .count();
            assert_eq!(whole, 1, "corner cell {cell:?}");
        }
        // Each trapezoid is two triangles (one of them cut once by the clamp here):
        // 1 + 4 + 4 · 3 regions, every one but Ω_max a triangle, covering the box.
        assert_eq!(law.regions.len(), 17);
        assert!(law.regions[1..].iter().all(|r| r.vertices.len() == 3));
        let area: f64 = law
            .regions
            .iter()
            .map(|r| r.set.volume(&tol).unwrap())
            .sum();
        assert!((area - 16.0).abs() < 1e-9, "area {area}");
        let outer = OuterLaw::Saturated {
            gain: k_s.clone(),
            set: omega_s.clone(),
            lower,
            upper,
        };
        let mut rng = SplitMix64::new(11);
        let mut in_corners = 0;
        for _ in 0..4000 {
            let x = dvector![rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
            let ex = law.eval(&x, &tol).unwrap();
            let im = implicit_interpolating_control(&outer, &omega_max, &k, &x, &tol).unwrap();
            assert!(
                (ex.coefficient.unwrap() - im.c).abs() <= 1e-7,
                "c* at {x:?}"
            );
            // Off the trapezoids the split, hence u, is unique.
            if corner_cells.iter().any(|c| c.max_violation(&x) < -1e-6)
                || omega_max.max_violation(&x) < -1e-6
            {
                in_corners += 1;
                assert!(
                    (&ex.u - &im.u).amax() <= 1e-7,
                    "u at {x:?}: {} vs {}",
                    ex.u,
                    im.u
                );
            }
        }
        assert!(in_corners > 500);
    }
}
