//! Vertex enumeration (H→V) and facet enumeration (V→H) by the double description
//! method on homogenised cones.
//!
//! Both run the floating-point DD first and check its result with
//! [`dd::verify_rays`]; when a check fails the DD is rerun in floating point with signs
//! decided at the rounding level, and when that fails too the combinatorial part is
//! recomputed in exact rational arithmetic on the same (exactly converted) data, and the
//! `f64` answer is rounded from the exact one. Only when that result fails its checks too is
//! [`GeometryError::Enumeration`] returned.

use std::cmp::Ordering;

use nalgebra::{DMatrix, DVector};
use num_rational::BigRational;

use super::dd::{self, Bitset, DdError, DdScalar, Ray, VerifyFailure, VerifyTol};
use super::{cmp_points, GeometryError, Polytope};
use crate::tol::STRICT_SIGN_FACTOR;
use crate::Tol;

/// Says of an enumeration failure that exact arithmetic failed too.
fn in_exact_arithmetic(e: GeometryError) -> GeometryError {
    match e {
        GeometryError::Enumeration(m) => {
            GeometryError::Enumeration(format!("{m} (also in exact rational arithmetic)"))
        }
        e => e,
    }
}

/// Most rows (or points) an [`Arith::Bounded`] computation redoes in exact arithmetic.
pub(crate) const BOUNDED_EXACT_MAX_ROWS: usize = 200;

/// The exact rerun after a failed floating-point result is not started when its work,
/// estimated from the floating-point run, exceeds this many times the budget: it would
/// spend the minute the budget allows and fail. (Exact zero sets can merge the sliver rays
/// that made the floating-point run fail, so the estimate errs high at times; a 4-state
/// plant's C_1 of 569 rows was estimated at 3.3 budgets and stopped at its budget after
/// 255 rows.)
const EXACT_RERUN_REFUSAL: u64 = 1;

/// [`BOUNDED_EXACT_MAX_ROWS`] for planar sets (cones in R^3): a random 2-state plant's
/// reachable set of 224 points is redone exactly in a second, one of 800 took minutes.
pub(crate) const BOUNDED_EXACT_MAX_ROWS_PLANE: usize = 500;

/// Which arithmetic runs the combinatorial part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Arith {
    /// `f64` with checks, exact rationals when a check fails.
    Auto,
    /// Exact rationals directly (for tests of the fallback path).
    Exact,
    /// `f64` with checks, and the exact fallback only for inputs of at most
    /// [`BOUNDED_EXACT_MAX_ROWS`] rows or points ([`BOUNDED_EXACT_MAX_ROWS_PLANE`] in the
    /// plane); a larger input whose check fails is
    /// an [`GeometryError::Enumeration`] error. For optional figures whose exact
    /// recomputation on many rows could take unbounded time (rational sizes grow with
    /// every step).
    Bounded,
    /// `f64` with checks and never exact arithmetic: a failed check is an
    /// [`GeometryError::Enumeration`] error. For callers with a cheaper correct answer
    /// than the exact one (the mRPI recursion keeps the unpruned points).
    FloatOnly,
}

fn verify_tol(tol: &Tol) -> VerifyTol {
    VerifyTol {
        tight: tol.feasibility(),
        rank: tol.zero_pivot(),
        same: tol.containment(),
        strict_sign: tol.feasibility() * STRICT_SIGN_FACTOR,
    }
}

/// Extreme rays of `{y : M y <= 0}` (unit rows), checked; `Err` carries the reason the
/// exact path also failed, or the lineality rank.
fn checked_rays(
    m: &[Vec<f64>],
    d: usize,
    tol: &Tol,
    arith: Arith,
) -> Result<Vec<Ray<f64>>, RaysError> {
    let vt = verify_tol(tol);
    // The most work a floating-point run took: the exact rerun's cost is estimated from it.
    let mut float_work: Option<dd::DdWork> = None;
    if arith != Arith::Exact {
        // A basis singular in floating point goes straight to exact arithmetic.
        match dd::extreme_rays_counted::<f64>(m, d, tol.feasibility(), dd::WORK_BUDGET) {
            Ok((rays, work)) => {
                float_work = Some(work);
                let coords: Vec<Vec<f64>> = rays.into_iter().map(|r| r.coords).collect();
                match dd::verify_rays(m, d, &coords, &vt) {
                    Ok(checked) => return Ok(checked),
                    Err(VerifyFailure::TooComplex { rays }) => {
                        return Err(RaysError::Failed(GeometryError::TooComplex(format!(
                            "checking the {rays} rays of the double description method went \
                             past its work budget"
                        ))))
                    }
                    Err(VerifyFailure::Wrong(_)) => {}
                }
            }
            Err(DdError::SingularBasis) => {}
            Err(e) => return Err(e.into()),
        }
        // With many rows passing within the feasibility tolerance of a vertex but not
        // through it (slivers), zero sets decided at that tolerance during the
        // iteration contradict each other, and the adjacency test then combines rays
        // that are not adjacent. Deciding signs at the rounding level instead resolves
        // the slivers into separate, nearby rays, which the same check accepts; this
        // costs one more floating-point run instead of an exact one (about 100 µs
        // against 100 ms for 27 rows in R^5).
        let strict = tol.feasibility() * STRICT_SIGN_FACTOR;
        if let Ok((rays, work)) = dd::extreme_rays_counted::<f64>(m, d, strict, dd::WORK_BUDGET) {
            if float_work.is_none_or(|w| work.total > w.total) {
                float_work = Some(work);
            }
            let coords: Vec<Vec<f64>> = rays.into_iter().map(|r| r.coords).collect();
            if let Ok(checked) = dd::verify_rays(m, d, &coords, &vt) {
                return Ok(checked);
            }
        }
    }
    // Even in the plane, exact arithmetic on many rows can take minutes: the rationals
    // of points that are sums of products (the reachable sets of the mRPI recursion)
    // have hundreds of digits. Planar cones are cheaper per row, so they get more.
    let cap = if d <= 3 {
        BOUNDED_EXACT_MAX_ROWS_PLANE
    } else {
        BOUNDED_EXACT_MAX_ROWS
    };
    if arith == Arith::FloatOnly {
        return Err(RaysError::Failed(GeometryError::Enumeration(format!(
            "the floating-point result failed its checks on {} rows (exact arithmetic not asked for)",
            m.len()
        ))));
    }
    if arith == Arith::Bounded && m.len() > cap {
        return Err(RaysError::Failed(GeometryError::Enumeration(format!(
            "the floating-point result failed its checks on {} rows, and exact arithmetic \
             is not attempted for this figure beyond {cap}",
            m.len()
        ))));
    }
    // Say at once when the exact rerun would go far past its budget (it would take the
    // minute the budget allows and then fail): its steps are about those of the
    // floating-point run, each multiplication a rational one.
    if let Some(w) = float_work {
        let predicted = w.in_arithmetic(f64::MUL_COST, BigRational::MUL_COST);
        if predicted > EXACT_RERUN_REFUSAL * dd::WORK_BUDGET {
            return Err(RaysError::Failed(GeometryError::TooComplex(format!(
                "the floating-point result failed its checks on {} rows in R^{}, and the rerun \
                 in exact arithmetic would take about {:.1} times the work budget (estimated \
                 from the floating-point run, which took {:.1e} units)",
                m.len(),
                d - 1,
                predicted as f64 / dd::WORK_BUDGET as f64,
                w.total as f64
            ))));
        }
    }
    let mq: Vec<Vec<BigRational>> = m
        .iter()
        .map(|r| r.iter().map(|&x| BigRational::from_f64(x)).collect())
        .collect();
    let exact = dd::extreme_rays::<BigRational>(&mq, d, 0.0).map_err(RaysError::from)?;
    // Round each exact ray to f64 (unit norm); keep the exact zero sets.
    Ok(exact
        .into_iter()
        .map(|r| {
            let mut coords: Vec<f64> = r.coords.iter().map(|x| x.to_f64()).collect();
            f64::normalize(&mut coords);
            Ray {
                coords,
                zero: r.zero,
            }
        })
        .collect())
}

enum RaysError {
    NotPointed(usize),
    Failed(GeometryError),
}

impl From<DdError> for RaysError {
    fn from(e: DdError) -> Self {
        match e {
            DdError::NotPointed { rank } => RaysError::NotPointed(rank),
            DdError::SingularBasis => RaysError::Failed(GeometryError::Enumeration(
                "the double description method's initial basis is singular even in exact \
                 arithmetic"
                    .into(),
            )),
            DdError::TooComplex {
                rays,
                inserted,
                rows,
            } => RaysError::Failed(GeometryError::TooComplex(format!(
                "the double description method stopped at its work budget with {rays} \
                 intermediate rays after {inserted} of {rows} rows"
            ))),
        }
    }
}

/// The vector scaled to unit Euclidean norm.
fn unit(v: &[f64]) -> Vec<f64> {
    let mut v = v.to_vec();
    f64::normalize(&mut v);
    v
}

/// Least-squares solution of the active rows, with the smallest singular value.
fn solve_active(p: &Polytope, rows: &[usize]) -> (DVector<f64>, f64) {
    let n = p.dim();
    if rows.is_empty() {
        // No row is numerically active (tolerances far below the rounding of the data):
        // no point, and a singular value of 0 makes the caller's check reject it.
        return (DVector::zeros(n), 0.0);
    }
    let a = DMatrix::from_fn(rows.len(), n, |i, j| p.a()[(rows[i], j)]);
    let b = DVector::from_fn(rows.len(), |i, _| p.b()[rows[i]]);
    let svd = a.clone().svd(true, true);
    let smin = if rows.len() >= n {
        svd.singular_values.min()
    } else {
        0.0
    };
    // A square system is solved by LU (exact on axis-aligned rows); otherwise least squares.
    let x = if rows.len() == n && smin > 0.0 {
        a.lu().solve(&b)
    } else {
        None
    };
    let x = x.unwrap_or_else(|| svd.solve(&b, 0.0).unwrap_or_else(|_| DVector::zeros(n)));
    (x, smin)
}

impl Polytope {
    /// H→V: the vertices of a bounded polytope, deduplicated and in canonical
    /// (lexicographic) order. Works for redundant and lower-dimensional representations.
    ///
    /// Errors: [`GeometryError::Empty`], [`GeometryError::Unbounded`], and
    /// [`GeometryError::Enumeration`] when even the exact recomputation fails its checks.
    pub fn vertices(&self, tol: &Tol) -> Result<Vec<DVector<f64>>, GeometryError> {
        self.vertices_with(tol, Arith::Auto)
    }

    /// [`Polytope::vertices`] with a choice of arithmetic; `Auto` redoes the whole
    /// computation exactly when any check of the `f64` result fails.
    pub(crate) fn vertices_with(
        &self,
        tol: &Tol,
        arith: Arith,
    ) -> Result<Vec<DVector<f64>>, GeometryError> {
        match arith {
            Arith::Bounded | Arith::FloatOnly => return self.vertices_once(tol, arith),
            Arith::Auto => match self.vertices_once(tol, Arith::Auto) {
                Err(GeometryError::Enumeration(_)) => {}
                other => return other,
            },
            Arith::Exact => {}
        }
        self.vertices_once(tol, Arith::Exact)
            .map_err(in_exact_arithmetic)
    }

    fn vertices_once(&self, tol: &Tol, arith: Arith) -> Result<Vec<DVector<f64>>, GeometryError> {
        let n = self.dim();
        let n_rows = self.n_rows();
        // Homogenisation {(x, t) : a_i·x - b_i t <= 0, -t <= 0}.
        let mut m: Vec<Vec<f64>> = (0..n_rows)
            .map(|i| {
                let mut r: Vec<f64> = self.a().row(i).iter().copied().collect();
                r.push(-self.b()[i]);
                unit(&r)
            })
            .collect();
        let mut t_row = vec![0.0; n + 1];
        t_row[n] = -1.0;
        m.push(t_row);
        let rays = match checked_rays(&m, n + 1, tol, arith) {
            Ok(r) => r,
            Err(RaysError::NotPointed(rank)) => return Err(self.lineality_error(rank, tol)),
            Err(RaysError::Failed(e)) => return Err(e),
        };
        let (mut vertices, mut recession) = (Vec::new(), 0usize);
        for r in &rays {
            let t = r.coords[n];
            if t.sign(tol.zero_pivot()) == Ordering::Greater {
                let rows: Vec<usize> = r.zero.iter().filter(|&i| i < n_rows).collect();
                match self.vertex_from_rows(&rows, r, tol) {
                    Ok(v) => vertices.push(v),
                    // An exact vertex whose numerically active rows have rank below n is
                    // made by rows that are parallel within the tolerances (a sliver
                    // facet): within the feasibility tolerance it is not extreme, it
                    // lies on a face through the other vertices, so it is dropped.
                    Err(GeometryError::Enumeration(_))
                        if arith == Arith::Exact && self.sliver_vertex(r, tol) => {}
                    Err(e) => return Err(e),
                }
            } else {
                recession += 1;
            }
        }
        if vertices.is_empty() {
            return Err(GeometryError::Empty(format!(
                "the {n_rows} rows in R^{n} admit no point"
            )));
        }
        if recession > 0 {
            return Err(GeometryError::Unbounded(format!(
                "the polyhedron in R^{n} has {} vertices and {recession} recession directions",
                vertices.len()
            )));
        }
        Ok(dedupe_points(vertices, tol))
    }

    /// The vertex of a homogenised ray, recomputed in `f64` from the rows that are active
    /// there (within the feasibility tolerance) and checked: it satisfies every row and
    /// its active rows have rank `n`. Using the numerically active rows, not only the
    /// ray's zero set, keeps sliver vertices of near-parallel rows well conditioned.
    fn vertex_from_rows(
        &self,
        rows: &[usize],
        ray: &Ray<f64>,
        tol: &Tol,
    ) -> Result<DVector<f64>, GeometryError> {
        let n = self.dim();
        let from_ray = DVector::from_fn(n, |i, _| ray.coords[i] / ray.coords[n]);
        let (x0, s0) = solve_active(self, rows);
        let x0_solved = s0 > tol.zero_pivot();
        let x0 = if x0_solved { x0 } else { from_ray };
        let slack = self.a() * &x0 - self.b();
        let active: Vec<usize> = (0..self.n_rows())
            .filter(|&i| slack[i].abs() <= tol.feasibility())
            .collect();
        // Usually the numerically active rows are the ray's zero set, already solved.
        let (x, smin) = if x0_solved && active == rows {
            (x0.clone(), s0)
        } else {
            solve_active(self, &active)
        };
        // The re-solve on the numerically active rows can be worse than the ray's own
        // rows: with nearly dependent rows (smallest singular value 1e-6) inconsistent at
        // the tolerance, least squares moves along their near-null direction. Keep the
        // better of the two.
        let mut candidate = if smin > tol.zero_pivot() {
            x
        } else {
            x0.clone()
        };
        snap(candidate.as_mut_slice(), tol);
        let mut viol = self.max_violation(&candidate);
        if x0_solved && viol > tol.feasibility() {
            let mut alt = x0;
            snap(alt.as_mut_slice(), tol);
            let alt_viol = self.max_violation(&alt);
            if alt_viol < viol {
                (candidate, viol) = (alt, alt_viol);
            }
        }
        if viol > tol.feasibility() || smin <= tol.zero_pivot() {
            return Err(GeometryError::Enumeration(format!(
                "vertex {:?} has {} active rows with smallest singular value {smin:.3e} and violates a row by {viol:.3e}",
                candidate.as_slice(),
                active.len()
            )));
        }
        Ok(candidate)
    }

    /// Is the exact ray's vertex feasible with numerically active rows of rank below n?
    fn sliver_vertex(&self, ray: &Ray<f64>, tol: &Tol) -> bool {
        let n = self.dim();
        let x = DVector::from_fn(n, |i, _| ray.coords[i] / ray.coords[n]);
        let slack = self.a() * &x - self.b();
        let active: Vec<usize> = (0..self.n_rows())
            .filter(|&i| slack[i].abs() <= tol.feasibility())
            .collect();
        let (_, smin) = solve_active(self, &active);
        slack.max() <= tol.feasibility() && smin <= tol.zero_pivot()
    }

    /// A representation whose rows have rank below `n` is empty or contains a line.
    fn lineality_error(&self, rank: usize, tol: &Tol) -> GeometryError {
        let n = self.dim();
        let zero = DVector::zeros(n);
        match crate::opt::lp::minimize(&zero, self.a(), self.b(), tol) {
            Err(crate::opt::SolverError::Infeasible) => GeometryError::Empty(format!(
                "the {} rows in R^{n} admit no point",
                self.n_rows()
            )),
            _ => GeometryError::Unbounded(format!(
                "the rows span only {} of {n} directions, so the set contains a line",
                rank.saturating_sub(1)
            )),
        }
    }
}

/// Rounds entries of magnitude at most `tol.zero_pivot()` to zero, so that rounding noise
/// (`1e-17` for an exact zero) does not perturb the canonical order. A vertex moves by at
/// most `zero_pivot` per coordinate, far inside the feasibility tolerance.
fn snap(v: &mut [f64], tol: &Tol) {
    v.iter_mut()
        .filter(|x| x.abs() <= tol.zero_pivot())
        .for_each(|x| *x = 0.0);
}

/// A hull row with normal entries snapped to zero (see [`snap`]), renormalised, and the
/// right-hand side moved out to the farthest of `on` so that no point is cut off.
fn snap_row(a: &DVector<f64>, on: &[&DVector<f64>], tol: &Tol) -> (DVector<f64>, f64) {
    let mut a = a.clone();
    snap(a.as_mut_slice(), tol);
    let a = &a / a.norm();
    let b = on
        .iter()
        .map(|p| a.dot(p))
        .fold(f64::NEG_INFINITY, f64::max);
    (a, b)
}

/// Removes points within `tol.feasibility()` (max-norm) of an earlier one and sorts.
///
/// The order is lexicographic on the coordinates rounded to a grid of `tol.feasibility()`
/// (ties broken exactly), so that last-bit noise does not reorder equal coordinates.
pub(crate) fn dedupe_points(mut pts: Vec<DVector<f64>>, tol: &Tol) -> Vec<DVector<f64>> {
    let grid = |p: &DVector<f64>| p.map(|x| (x / tol.feasibility()).round());
    pts.sort_by(|p, q| cmp_points(&grid(p), &grid(q)).then_with(|| cmp_points(p, q)));
    let mut out: Vec<DVector<f64>> = Vec::with_capacity(pts.len());
    for p in pts {
        if !out.iter().any(|q| (q - &p).amax() <= tol.feasibility()) {
            out.push(p);
        }
    }
    out
}

/// Facets of the convex hull of full-dimensional points, with the indices of the points
/// on each facet.
pub(crate) struct Hull {
    pub(crate) facets: Vec<(DVector<f64>, f64)>,
    pub(crate) on_facet: Vec<Bitset>,
}

/// The affine hull of `points`: a point `c` on it, an orthonormal basis `u` of its
/// direction space (columns) and one `w` of the complement.
pub(crate) fn affine_hull(
    points: &[DVector<f64>],
    tol: &Tol,
) -> (DVector<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = points[0].len();
    let c = points.iter().fold(DVector::zeros(n), |s, p| s + p) / points.len() as f64;
    let diffs = DMatrix::from_fn(points.len(), n, |i, j| points[i][j] - c[j]);
    let eig = (diffs.transpose() * &diffs).symmetric_eigen();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let basis = DMatrix::from_fn(n, n, |i, j| eig.eigenvectors[(i, idx[j])]);
    // Smallest r such that every point is within feasibility of the r-dimensional flat.
    let mut r = n;
    while r > 0 {
        let comp = basis.columns(r - 1, n - r + 1);
        let off = (&diffs * comp).amax();
        if off > tol.feasibility() {
            break;
        }
        r -= 1;
    }
    let u = basis.columns(0, r).into_owned();
    let mut w = basis.columns(r, n - r).into_owned();
    // Deterministic signs for the complement: first entry of largest magnitude positive.
    for mut col in w.column_iter_mut() {
        let k = col.iamax();
        if col[k] < 0.0 {
            col.neg_mut();
        }
    }
    (c, u, w)
}

/// Dimension of the affine hull of `points` (0 for a single point), within
/// `tol.feasibility()`.
pub(crate) fn affine_dimension(points: &[DVector<f64>], tol: &Tol) -> usize {
    affine_hull(points, tol).1.ncols()
}

/// Facets of the hull of points that are full-dimensional in `R^n` (`n >= 1`).
pub(crate) fn full_hull(
    points: &[DVector<f64>],
    tol: &Tol,
    arith: Arith,
) -> Result<Hull, GeometryError> {
    match arith {
        Arith::Bounded | Arith::FloatOnly => return full_hull_once(points, tol, arith),
        Arith::Auto => match full_hull_once(points, tol, Arith::Auto) {
            Err(GeometryError::Enumeration(_)) => {}
            other => return other,
        },
        Arith::Exact => {}
    }
    full_hull_once(points, tol, Arith::Exact).map_err(in_exact_arithmetic)
}

fn full_hull_once(points: &[DVector<f64>], tol: &Tol, arith: Arith) -> Result<Hull, GeometryError> {
    let n = points[0].len();
    let c = points.iter().fold(DVector::zeros(n), |s, p| s + p) / points.len() as f64;
    if n == 1 {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[0]), h.max(p[0]))
            });
        let mut on_hi = Bitset::new(points.len());
        let mut on_lo = Bitset::new(points.len());
        for (i, p) in points.iter().enumerate() {
            if (p[0] - hi).abs() <= tol.feasibility() {
                on_hi.insert(i);
            }
            if (p[0] - lo).abs() <= tol.feasibility() {
                on_lo.insert(i);
            }
        }
        return Ok(Hull {
            facets: vec![
                (DVector::from_element(1, 1.0), hi),
                (DVector::from_element(1, -1.0), -lo),
            ],
            on_facet: vec![on_hi, on_lo],
        });
    }
    let m = hull_cone_rows(points, &c);
    let rays = match checked_rays(&m, n + 1, tol, arith) {
        Ok(r) => r,
        Err(RaysError::NotPointed(rank)) => {
            return Err(GeometryError::NotFullDimensional(format!(
                "the points span an affine space of dimension {} in R^{n}",
                rank.saturating_sub(1)
            )))
        }
        Err(RaysError::Failed(e)) => return Err(e),
    };
    let mut facets = Vec::with_capacity(rays.len());
    let mut on_facet: Vec<Bitset> = Vec::with_capacity(rays.len());
    for r in rays {
        let a = DVector::from_fn(n, |i, _| r.coords[i]);
        let norm = a.norm();
        if norm <= tol.zero_pivot() {
            continue;
        }
        let a = a / norm;
        let beta = r.coords[n] / norm;
        let pts: Vec<usize> = r.zero.iter().collect();
        // Right-hand side from the points on the facet (more accurate than the ray).
        let b = pts.iter().map(|&i| a.dot(&points[i])).sum::<f64>() / pts.len().max(1) as f64;
        let b = if pts.is_empty() { beta + a.dot(&c) } else { b };
        let worst = points
            .iter()
            .map(|p| a.dot(p) - b)
            .fold(f64::NEG_INFINITY, f64::max);
        if worst > tol.feasibility() {
            return Err(GeometryError::Enumeration(format!(
                "hull facet {:?}·x <= {b} is violated by {worst:.3e}",
                a.as_slice()
            )));
        }
        // Exact arithmetic on rounded points also finds facets at ridges of the hull:
        // where three or more points of a 2-face (n = 4; generally n - 1 or more
        // points of an (n - 2)-face) are coplanar only up to rounding, some tilted
        // hyperplane through them supports all the points. Within the tolerance its
        // points span only the ridge, not a hyperplane, and it cuts off nothing the
        // tolerance can see: drop it. (A floating-point result that passed its check
        // has no such facet: its tight rows have full rank.)
        let tight: Vec<DVector<f64>> = points
            .iter()
            .filter(|p| (a.dot(p) - b).abs() <= tol.feasibility())
            .cloned()
            .collect();
        if affine_dimension(&tight, tol) + 1 < n {
            continue;
        }
        // Exact arithmetic splits facets whose points are coplanar only within the
        // tolerance into slivers with (numerically) the same row: merge them.
        if let Some(k) = facets.iter().position(|(fa, fb): &(DVector<f64>, f64)| {
            (fa - &a).amax() <= tol.redundancy() && (fb - b).abs() <= tol.redundancy()
        }) {
            let merged: Vec<usize> = on_facet[k].iter().chain(r.zero.iter()).collect();
            merged.into_iter().for_each(|i| on_facet[k].insert(i));
            continue;
        }
        facets.push((a, b));
        on_facet.push(r.zero);
    }
    Ok(Hull { facets, on_facet })
}

/// The rows (unit) of the cone `{(a, β) : a·(v_i - c) - β <= 0}` whose extreme rays are
/// the facets of conv(points); `c` is interior, so every extreme ray has β > 0.
fn hull_cone_rows(points: &[DVector<f64>], c: &DVector<f64>) -> Vec<Vec<f64>> {
    points
        .iter()
        .map(|p| {
            let mut r: Vec<f64> = (p - c).iter().copied().collect();
            r.push(-1.0);
            unit(&r)
        })
        .collect()
}

/// A facet row `a·x <= b` (unit `a`) with the indices of the points on it.
pub(crate) type LatticeFacet = ((DVector<f64>, f64), Bitset);

/// The facets of the convex hull of full-dimensional `points` with their exact zero
/// sets: the double description method in rational arithmetic on the (rounded) rows,
/// every extreme ray kept, nothing decided at a tolerance. The zero sets then form the
/// face lattice of the hull of (a rounding of) the points, consistent to the last point,
/// which is what a triangulation needs; [`full_hull`]'s clean-up at the tolerances
/// (dropping facets that only a rounding tilts, merging slivers) gives a better
/// H-representation but can leave holes in that lattice.
pub(crate) fn exact_hull_lattice(
    points: &[DVector<f64>],
) -> Result<Vec<LatticeFacet>, GeometryError> {
    let n = points[0].len();
    let c = points.iter().fold(DVector::zeros(n), |s, p| s + p) / points.len() as f64;
    let m = hull_cone_rows(points, &c);
    let mq: Vec<Vec<BigRational>> = m
        .iter()
        .map(|r| r.iter().map(|&x| BigRational::from_f64(x)).collect())
        .collect();
    let rays = match dd::extreme_rays::<BigRational>(&mq, n + 1, 0.0) {
        Ok(r) => r,
        Err(e) => match RaysError::from(e) {
            RaysError::Failed(e) => return Err(e),
            RaysError::NotPointed(rank) => {
                return Err(GeometryError::NotFullDimensional(format!(
                    "the points span an affine space of dimension {} in R^{n}",
                    rank.saturating_sub(1)
                )))
            }
        },
    };
    Ok(rays
        .into_iter()
        .filter_map(|r| {
            let a = DVector::from_fn(n, |i, _| r.coords[i].to_f64());
            let norm = a.norm();
            (norm > 0.0).then(|| {
                let a = a / norm;
                let on: Vec<usize> = r.zero.iter().collect();
                let b = on.iter().map(|&i| a.dot(&points[i])).sum::<f64>() / on.len().max(1) as f64;
                ((a, b), r.zero)
            })
        })
        .collect())
}

/// V→H: the minimal, normalised H-representation of the convex hull of `points`, rows
/// in canonical order.
///
/// When the points are not full-dimensional, the result is the hull inside their affine
/// hull plus each equality `w·x = w·c` of the affine hull as the pair of rows
/// `w·x <= w·c`, `-w·x <= -w·c`.
pub fn convex_hull(points: &[DVector<f64>], tol: &Tol) -> Result<Polytope, GeometryError> {
    convex_hull_with(points, tol, Arith::Auto)
}

pub(crate) fn convex_hull_with(
    points: &[DVector<f64>],
    tol: &Tol,
    arith: Arith,
) -> Result<Polytope, GeometryError> {
    check_points(points)?;
    let n = points[0].len();
    let (c, u, w) = affine_hull(points, tol);
    let r = u.ncols();
    let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
    if r == n {
        rows = full_hull(points, tol, arith)?.facets;
    } else if r > 0 {
        let local: Vec<DVector<f64>> = points.iter().map(|p| u.transpose() * (p - &c)).collect();
        for (a, beta) in full_hull(&local, tol, arith)?.facets {
            let ax = &u * a;
            let b = beta + ax.dot(&c);
            rows.push((ax, b));
        }
    }
    for col in w.column_iter() {
        let col = col.into_owned();
        let b = col.dot(&c);
        rows.push((-&col, -b));
        rows.push((col, b));
    }
    let rows: Vec<(DVector<f64>, f64)> = rows
        .iter()
        .map(|(a, _)| {
            // The farthest input point along a: the row's own facet points (every point
            // satisfies the row, and the facet points attain the maximum).
            let refs: Vec<&DVector<f64>> = points.iter().collect();
            snap_row(a, &refs, tol)
        })
        .collect();
    Ok(Polytope::from_rows(n, &rows).canonical_order())
}

/// Validates a point list: nonempty, one dimension `>= 1`, finite.
pub(crate) fn check_points(points: &[DVector<f64>]) -> Result<(), GeometryError> {
    let Some(first) = points.first() else {
        return Err(GeometryError::Empty(
            "the convex hull of no points is empty".into(),
        ));
    };
    let n = first.len();
    if n == 0 {
        return Err(GeometryError::DimensionMismatch(
            "points need at least one coordinate".into(),
        ));
    }
    for (i, p) in points.iter().enumerate() {
        if p.len() != n {
            return Err(GeometryError::DimensionMismatch(format!(
                "point {i} has {} coordinates but point 0 has {n}",
                p.len()
            )));
        }
        if let Some(v) = p.iter().find(|v| !v.is_finite()) {
            return Err(GeometryError::NonFinite(format!(
                "point {i} has coordinate {v}"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{random_halfspaces, random_points, SplitMix64};

    fn close(a: &[DVector<f64>], b: &[DVector<f64>], eps: f64) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).amax() <= eps)
    }

    #[test]
    fn triangle_vertices() {
        let tol = Tol::default();
        let a = DMatrix::from_row_slice(3, 2, &[-1.0, 0.0, 0.0, -1.0, 1.0, 1.0]);
        let p = Polytope::try_new(a, DVector::from_vec(vec![0.0, 0.0, 1.0]), &tol).unwrap();
        let v = p.vertices(&tol).unwrap();
        let expected = [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]].map(|x| DVector::from_row_slice(&x));
        assert!(close(&v, &expected, 1e-12), "{v:?}");
    }

    #[test]
    fn empty_and_unbounded_are_reported() {
        let tol = Tol::default();
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0]);
        let p = Polytope::try_new(a.clone(), DVector::from_vec(vec![1.0, 1.0, 1.0]), &tol).unwrap();
        assert!(matches!(p.vertices(&tol), Err(GeometryError::Unbounded(_))));
        let q = Polytope::try_new(a, DVector::from_vec(vec![-1.0, -1.0, 1.0]), &tol).unwrap();
        assert!(matches!(q.vertices(&tol), Err(GeometryError::Empty(_))));
        // Pointed but unbounded: the positive quadrant.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]);
        let r = Polytope::try_new(a, DVector::zeros(2), &tol).unwrap();
        assert!(matches!(r.vertices(&tol), Err(GeometryError::Unbounded(_))));
    }

    #[test]
    fn exact_and_float_paths_agree() {
        let tol = Tol::default();
        let mut rng = SplitMix64::new(7);
        for (n, m) in [(2, 9), (3, 16), (4, 18)] {
            let (a, b) = random_halfspaces(&mut rng, n, m);
            let p = Polytope::try_new(a, b, &tol).unwrap();
            let Ok(v) = p.vertices_with(&tol, Arith::Auto) else {
                continue;
            };
            let w = p.vertices_with(&tol, Arith::Exact).unwrap();
            assert!(close(&v, &w, 1e-9), "n = {n}");
            let pts = random_points(&mut rng, n, 12);
            let h = convex_hull_with(&pts, &tol, Arith::Auto).unwrap();
            let g = convex_hull_with(&pts, &tol, Arith::Exact).unwrap();
            assert_eq!(h.n_rows(), g.n_rows());
            assert!((h.a() - g.a()).amax() < 1e-9 && (h.b() - g.b()).amax() < 1e-9);
        }
    }

    #[test]
    fn cube_and_cross_polytope() {
        let tol = Tol::default();
        for n in 2..=5 {
            let cube = Polytope::from_box(&vec![-1.0; n], &vec![1.0; n]).unwrap();
            assert_eq!(cube.vertices(&tol).unwrap().len(), 1 << n);
            // Cross-polytope: its vertices are ±e_i; its hull has 2^n facets.
            let pts: Vec<DVector<f64>> = (0..2 * n)
                .map(|k| {
                    let mut e = DVector::zeros(n);
                    e[k % n] = if k < n { 1.0 } else { -1.0 };
                    e
                })
                .collect();
            let cross = convex_hull(&pts, &tol).unwrap();
            assert_eq!(cross.n_rows(), 1 << n);
            let back = cross.vertices(&tol).unwrap();
            assert!(
                close(&back, &dedupe_points(pts, &tol), 1e-9),
                "{n}: {back:?}"
            );
        }
    }

    #[test]
    fn square_in_three_dimensions() {
        let tol = Tol::default();
        let pts: Vec<DVector<f64>> = [
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
            [1.0, 1.0, 1.0],
        ]
        .iter()
        .map(|x| DVector::from_row_slice(x))
        .collect();
        let h = convex_hull(&pts, &tol).unwrap();
        assert_eq!(h.n_rows(), 6);
        let v = h.vertices(&tol).unwrap();
        assert!(close(&v, &dedupe_points(pts, &tol), 1e-9), "{v:?}");
    }

    /// Rows of a piece of the Sect. 7.2 point-location tree (a region of the law cut by
    /// the hyperplanes on a tree path): many rows pass within 1e-8 of vertices without
    /// passing through them, and the DD at the feasibility tolerance returns a ray that
    /// violates a row by 1e-2. The strict floating-point rerun must pass the check and
    /// agree with exact arithmetic.
    #[test]
    fn sliver_piece_needs_the_strict_rerun_not_exact_arithmetic() {
        let tol = Tol::default();
        let rows: Vec<Vec<f64>> = include_str!("testdata/sect7_2_sliver_piece.txt")
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .collect();
        let a = DMatrix::from_fn(rows.len(), 4, |i, j| rows[i][j]);
        let b = DVector::from_fn(rows.len(), |i, _| rows[i][4]);
        let p = Polytope::try_new(a, b, &tol).unwrap();
        let mut m: Vec<Vec<f64>> = p
            .rows()
            .iter()
            .map(|(a, b)| {
                let mut r: Vec<f64> = a.iter().copied().collect();
                r.push(-b);
                unit(&r)
            })
            .collect();
        m.push(vec![0.0, 0.0, 0.0, 0.0, -1.0]);
        let loose: Vec<Vec<f64>> = dd::extreme_rays::<f64>(&m, 5, tol.feasibility())
            .unwrap()
            .into_iter()
            .map(|r| r.coords)
            .collect();
        assert!(dd::verify_rays(&m, 5, &loose, &verify_tol(&tol)).is_err());
        let strict: Vec<Vec<f64>> =
            dd::extreme_rays::<f64>(&m, 5, tol.feasibility() * STRICT_SIGN_FACTOR)
                .unwrap()
                .into_iter()
                .map(|r| r.coords)
                .collect();
        assert!(dd::verify_rays(&m, 5, &strict, &verify_tol(&tol)).is_ok());
        let v = p.vertices_with(&tol, Arith::Auto).unwrap();
        let w = p.vertices_with(&tol, Arith::Exact).unwrap();
        assert!(close(&v, &w, 1e-9), "{} vs {} vertices", v.len(), w.len());
    }
}
