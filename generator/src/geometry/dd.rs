//! The double description method (Motzkin, Raiffa, Thompson, Thrall 1953; in the form of
//! Fukuda and Prodon 1996): the extreme rays of a pointed polyhedral cone `{y : M y <= 0}`.
//!
//! The method is generic over [`DdScalar`], implemented for `f64` (sign decisions with a
//! tolerance) and for exact rationals (`BigRational`, no tolerance), so that a result
//! that fails its checks in floating point can be recomputed exactly with the same code.
//!
//! Rows are inserted one at a time (static lexicographic order after an initial
//! simplicial cone). Two rays are adjacent when their common zero set has at least
//! `d - 2` rows and no third ray's zero set contains it (the combinatorial test), which
//! is exact under any degeneracy as long as sign decisions are right.
//!
//! [`verify_rays`] checks a floating-point result independently of how it was found:
//! every ray is feasible, has `d - 1` linearly independent tight rows, and walking along
//! every edge of the cone from every ray ends at a ray of the list (so, the graph of a
//! pointed cone being connected, no ray is missing).

use std::cmp::Ordering;
use std::fmt::Debug;

use nalgebra::{DMatrix, DVector};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive, Zero};

/// Number type of the double description method.
pub(crate) trait DdScalar: Clone + Debug {
    /// The cost of one multiplication in units of one zero-set test (for the work
    /// budget): exact rationals grow and reduce by gcd at every operation, so theirs is
    /// set for the long numerators of a deep run (microseconds, not nanoseconds).
    const MUL_COST: u64;
    fn from_f64(v: f64) -> Self;
    fn to_f64(&self) -> f64;
    fn zero() -> Self;
    /// Sign of the value; for `f64`, values within `eps` of zero are zero.
    fn sign(&self, eps: f64) -> Ordering;
    fn plus(&self, o: &Self) -> Self;
    fn minus(&self, o: &Self) -> Self;
    fn times(&self, o: &Self) -> Self;
    fn over(&self, o: &Self) -> Self;
    /// Rescales a ray by a positive factor to keep its entries well-sized.
    fn normalize(v: &mut [Self]);
}

impl DdScalar for f64 {
    const MUL_COST: u64 = 1;
    fn from_f64(v: f64) -> Self {
        v
    }
    fn to_f64(&self) -> f64 {
        *self
    }
    fn zero() -> Self {
        0.0
    }
    fn sign(&self, eps: f64) -> Ordering {
        if *self > eps {
            Ordering::Greater
        } else if *self < -eps {
            Ordering::Less
        } else {
            Ordering::Equal
        }
    }
    fn plus(&self, o: &Self) -> Self {
        self + o
    }
    fn minus(&self, o: &Self) -> Self {
        self - o
    }
    fn times(&self, o: &Self) -> Self {
        self * o
    }
    fn over(&self, o: &Self) -> Self {
        self / o
    }
    /// Unit Euclidean norm, so that the sign tolerance is a distance.
    fn normalize(v: &mut [Self]) {
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            v.iter_mut().for_each(|x| *x /= norm);
        }
    }
}

impl DdScalar for BigRational {
    const MUL_COST: u64 = 10_000;
    /// Exact: every finite `f64` is a dyadic rational.
    fn from_f64(v: f64) -> Self {
        BigRational::from_float(v).unwrap_or_else(|| panic!("bug in icgen: non-finite {v} in DD"))
    }
    fn to_f64(&self) -> f64 {
        ToPrimitive::to_f64(self).unwrap_or(f64::NAN)
    }
    fn zero() -> Self {
        BigRational::from_integer(BigInt::zero())
    }
    fn sign(&self, _eps: f64) -> Ordering {
        if self.is_positive() {
            Ordering::Greater
        } else if self.is_negative() {
            Ordering::Less
        } else {
            Ordering::Equal
        }
    }
    fn plus(&self, o: &Self) -> Self {
        self + o
    }
    fn minus(&self, o: &Self) -> Self {
        self - o
    }
    fn times(&self, o: &Self) -> Self {
        self * o
    }
    fn over(&self, o: &Self) -> Self {
        self / o
    }
    /// Divides by the absolute value of the first nonzero entry (keeps sizes bounded).
    fn normalize(v: &mut [Self]) {
        if let Some(p) = v.iter().find(|x| !x.is_zero()).map(|x| x.abs()) {
            v.iter_mut().for_each(|x| *x = &*x / &p);
        }
    }
}

/// A fixed-size set of row indices.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Bitset(Vec<u64>);

impl Bitset {
    pub(crate) fn new(n: usize) -> Self {
        Bitset(vec![0; n.div_ceil(64).max(1)])
    }
    pub(crate) fn insert(&mut self, i: usize) {
        self.0[i / 64] |= 1 << (i % 64);
    }
    pub(crate) fn contains(&self, i: usize) -> bool {
        self.0[i / 64] >> (i % 64) & 1 == 1
    }
    pub(crate) fn len(&self) -> usize {
        self.0.iter().map(|w| w.count_ones() as usize).sum()
    }
    pub(crate) fn and(&self, o: &Bitset) -> Bitset {
        Bitset(self.0.iter().zip(&o.0).map(|(a, b)| a & b).collect())
    }
    pub(crate) fn and_len(&self, o: &Bitset) -> usize {
        self.0
            .iter()
            .zip(&o.0)
            .map(|(a, b)| (a & b).count_ones() as usize)
            .sum()
    }
    pub(crate) fn is_subset(&self, o: &Bitset) -> bool {
        self.0.iter().zip(&o.0).all(|(a, b)| a & !b == 0)
    }
    pub(crate) fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.0.iter().enumerate().flat_map(|(k, &w)| {
            (0..64)
                .filter(move |b| w >> b & 1 == 1)
                .map(move |b| 64 * k + b)
        })
    }
}

/// An extreme ray and the set of rows of `M` that are zero on it.
#[derive(Clone, Debug)]
pub(crate) struct Ray<S> {
    pub(crate) coords: Vec<S>,
    pub(crate) zero: Bitset,
}

/// Why the double description method could not run.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum DdError {
    /// `M` has rank below `d`: the cone contains a line.
    NotPointed { rank: usize },
    /// The initial basis chosen at the sign tolerance is singular when inverted
    /// (floating point only: rows independent within the tolerance but not beyond it).
    SingularBasis,
    /// The pair and adjacency tests exceeded [`WORK_BUDGET`] before every row was
    /// inserted.
    TooComplex {
        rays: usize,
        inserted: usize,
        rows: usize,
    },
}

/// Work allowed in one run, counted in zero-set tests (ray pairs, one unit per 64 rows
/// of the system, and each candidate pair's scan over the rays) plus the multiplications of the ray updates weighted by
/// [`DdScalar::MUL_COST`]: about a minute on this project's 2-core reference machine. The method's cost
/// grows with the cube of the intermediate ray count, so a set too complex to enumerate
/// (a 6-D polytope of a thousand rows has up to millions of vertices) would otherwise
/// run for hours; counting operations, not time, keeps the cut-off deterministic.
pub(crate) const WORK_BUDGET: u64 = 10_000_000_000;

fn dot<S: DdScalar>(a: &[S], b: &[S]) -> S {
    let mut s = S::zero();
    for (x, y) in a.iter().zip(b) {
        s = s.plus(&x.times(y));
    }
    s
}

/// Lexicographic order on the rows (by their `f64` values, identical for both scalars).
fn lexmin_order<S: DdScalar>(m: &[Vec<S>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..m.len()).collect();
    order.sort_by(|&i, &j| {
        for (x, y) in m[i].iter().zip(&m[j]) {
            match x.to_f64().total_cmp(&y.to_f64()) {
                Ordering::Equal => {}
                o => return o,
            }
        }
        i.cmp(&j)
    });
    order
}

/// Picks `d` linearly independent rows (in `order`), or reports the rank.
fn initial_basis<S: DdScalar>(
    m: &[Vec<S>],
    d: usize,
    order: &[usize],
    eps: f64,
) -> Result<Vec<usize>, DdError> {
    let mut echelon: Vec<(usize, Vec<S>)> = Vec::new();
    let mut chosen = Vec::new();
    for &i in order {
        let mut r = m[i].clone();
        for (c, e) in &echelon {
            if r[*c].sign(0.0) != Ordering::Equal {
                let f = r[*c].over(&e[*c]);
                for k in 0..d {
                    r[k] = r[k].minus(&f.times(&e[k]));
                }
            }
        }
        let (c, mag) = r
            .iter()
            .enumerate()
            .map(|(k, x)| (k, x.to_f64().abs()))
            .fold((0, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if r[c].sign(eps) != Ordering::Equal && mag > 0.0 {
            echelon.push((c, r));
            chosen.push(i);
            if chosen.len() == d {
                return Ok(chosen);
            }
        }
    }
    Err(DdError::NotPointed { rank: chosen.len() })
}

/// Inverse of a square matrix by Gauss–Jordan elimination with partial pivoting; `None`
/// when a pivot column is zero (rows chosen independent at a sign tolerance can still
/// be dependent in floating point).
fn inverse<S: DdScalar>(b: &[Vec<S>]) -> Option<Vec<Vec<S>>> {
    let d = b.len();
    let mut a: Vec<Vec<S>> = b.to_vec();
    let mut inv: Vec<Vec<S>> = (0..d)
        .map(|i| {
            (0..d)
                .map(|j| S::from_f64(if i == j { 1.0 } else { 0.0 }))
                .collect()
        })
        .collect();
    for col in 0..d {
        let p = (col..d)
            .filter(|&r| a[r][col].sign(0.0) != Ordering::Equal)
            .max_by(|&r, &s| {
                a[r][col]
                    .to_f64()
                    .abs()
                    .total_cmp(&a[s][col].to_f64().abs())
            })?;
        a.swap(col, p);
        inv.swap(col, p);
        let piv = a[col][col].clone();
        for k in 0..d {
            a[col][k] = a[col][k].over(&piv);
            inv[col][k] = inv[col][k].over(&piv);
        }
        for r in 0..d {
            if r != col && a[r][col].sign(0.0) != Ordering::Equal {
                let f = a[r][col].clone();
                for k in 0..d {
                    a[r][k] = a[r][k].minus(&f.times(&a[col][k]));
                    inv[r][k] = inv[r][k].minus(&f.times(&inv[col][k]));
                }
            }
        }
    }
    Some(inv)
}

/// Extreme rays of the pointed cone `{y ∈ R^d : M y <= 0}` (rows of `m`, each of length
/// `d >= 2`). For `f64`, rows should have unit norm; signs within `eps` count as zero.
/// The zero set of each returned ray lists every row of `M` that vanishes on it.
/// An empty result means the cone is `{0}`.
pub(crate) fn extreme_rays<S: DdScalar>(
    m: &[Vec<S>],
    d: usize,
    eps: f64,
) -> Result<Vec<Ray<S>>, DdError> {
    extreme_rays_within(m, d, eps, WORK_BUDGET)
}

/// What one run of the method cost, in the units of [`WORK_BUDGET`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct DdWork {
    /// The work counted against the budget.
    pub(crate) total: u64,
    /// The scalar multiplications in it (each counted [`DdScalar::MUL_COST`] times).
    pub(crate) multiplications: u64,
}

impl DdWork {
    /// The work of the same steps in a scalar type with multiplications of `mul_cost`:
    /// an estimate of what a rerun in that arithmetic costs (its zero sets, decided
    /// exactly, may differ).
    pub(crate) fn in_arithmetic(&self, from_mul_cost: u64, mul_cost: u64) -> u64 {
        let combinatorial = self.total - from_mul_cost * self.multiplications;
        combinatorial.saturating_add(mul_cost.saturating_mul(self.multiplications))
    }
}

/// [`extreme_rays`] with a work budget (zero-set tests, see [`WORK_BUDGET`]).
pub(crate) fn extreme_rays_within<S: DdScalar>(
    m: &[Vec<S>],
    d: usize,
    eps: f64,
    budget: u64,
) -> Result<Vec<Ray<S>>, DdError> {
    extreme_rays_counted(m, d, eps, budget).map(|(rays, _)| rays)
}

/// [`extreme_rays_within`], also returning the work the run took.
pub(crate) fn extreme_rays_counted<S: DdScalar>(
    m: &[Vec<S>],
    d: usize,
    eps: f64,
    budget: u64,
) -> Result<(Vec<Ray<S>>, DdWork), DdError> {
    assert!(d >= 2, "bug in icgen: DD needs d >= 2, got {d}");
    let n_rows = m.len();
    let order = lexmin_order(m);
    let basis = initial_basis(m, d, &order, eps)?;
    // Initial simplicial cone {y : B y <= 0}: its rays are the columns of -B^{-1}.
    let bmat: Vec<Vec<S>> = basis.iter().map(|&i| m[i].clone()).collect();
    let inv = inverse(&bmat).ok_or(DdError::SingularBasis)?;
    let mut rays: Vec<Ray<S>> = (0..d)
        .map(|j| {
            let mut coords: Vec<S> = (0..d).map(|k| S::zero().minus(&inv[k][j])).collect();
            S::normalize(&mut coords);
            let mut zero = Bitset::new(n_rows);
            for (k, &i) in basis.iter().enumerate() {
                if k != j {
                    zero.insert(i);
                }
            }
            Ray { coords, zero }
        })
        .collect();
    let mut in_basis = vec![false; n_rows];
    basis.iter().for_each(|&i| in_basis[i] = true);

    // Max-cutoff insertion order: next, the row that cuts off the most current rays,
    // ties broken by the lexicographic order. The counts come from f64 approximations of
    // M y, kept per ray; they only steer the order, never a sign decision.
    let mf: Vec<Vec<f64>> = m
        .iter()
        .map(|r| r.iter().map(|x| x.to_f64()).collect())
        .collect();
    let approx_of = |r: &Ray<S>| -> Vec<f64> {
        let c: Vec<f64> = r.coords.iter().map(|x| x.to_f64()).collect();
        mf.iter()
            .map(|row| row.iter().zip(&c).map(|(a, b)| a * b).sum())
            .collect()
    };
    let mut approx: Vec<Vec<f64>> = rays.iter().map(approx_of).collect();
    let mut count = vec![0usize; n_rows];
    let tally = |count: &mut Vec<usize>, a: &[f64], add: bool| {
        for (c, v) in count.iter_mut().zip(a) {
            if *v > eps {
                if add {
                    *c += 1;
                } else {
                    *c -= 1;
                }
            }
        }
    };
    approx.iter().for_each(|a| tally(&mut count, a, true));
    let mut pending: Vec<usize> = order.iter().copied().filter(|&i| !in_basis[i]).collect();
    let mut work = 0u64;
    let mut multiplications = 0u64;

    while !pending.is_empty() {
        let mut pick = 0;
        for (k, &i) in pending.iter().enumerate() {
            if count[i] > count[pending[pick]] {
                pick = k;
            }
        }
        let i = pending.remove(pick);
        work += (rays.len() * d) as u64 * S::MUL_COST;
        multiplications += (rays.len() * d) as u64;
        let vals: Vec<S> = rays.iter().map(|r| dot(&m[i], &r.coords)).collect();
        let signs: Vec<Ordering> = vals.iter().map(|v| v.sign(eps)).collect();
        if signs.iter().all(|s| *s != Ordering::Greater) {
            for (r, s) in rays.iter_mut().zip(&signs) {
                if *s == Ordering::Equal {
                    r.zero.insert(i);
                }
            }
            continue;
        }
        let pos: Vec<usize> = (0..rays.len())
            .filter(|&k| signs[k] == Ordering::Greater)
            .collect();
        let neg: Vec<usize> = (0..rays.len())
            .filter(|&k| signs[k] == Ordering::Less)
            .collect();
        let mut new_rays = Vec::new();
        // A zero-set intersection costs one unit per 64 rows of the system.
        let words = n_rows.div_ceil(64) as u64;
        for &p in &pos {
            // Every pair costs a zero-set intersection; the pairs that pass it, a scan.
            // (Checked here too: in high dimension most pairs fail the cheap test, and
            // those alone can take minutes.)
            work += neg.len() as u64 * words;
            if work > budget {
                return Err(DdError::TooComplex {
                    rays: rays.len() + new_rays.len(),
                    inserted: n_rows - pending.len(),
                    rows: n_rows,
                });
            }
            for &q in &neg {
                if rays[p].zero.and_len(&rays[q].zero) + 2 < d {
                    continue;
                }
                work += rays.len() as u64 + 2 * d as u64 * S::MUL_COST;
                multiplications += 2 * d as u64;
                if work > budget {
                    return Err(DdError::TooComplex {
                        rays: rays.len() + new_rays.len(),
                        inserted: n_rows - pending.len(),
                        rows: n_rows,
                    });
                }
                let z = rays[p].zero.and(&rays[q].zero);
                let adjacent = rays
                    .iter()
                    .enumerate()
                    .all(|(k, r)| k == p || k == q || !z.is_subset(&r.zero));
                if !adjacent {
                    continue;
                }
                // vals[p] > 0 > vals[q]: both coefficients below are positive.
                let mut coords: Vec<S> = (0..d)
                    .map(|k| {
                        vals[p]
                            .times(&rays[q].coords[k])
                            .minus(&vals[q].times(&rays[p].coords[k]))
                    })
                    .collect();
                S::normalize(&mut coords);
                let mut zero = z;
                zero.insert(i);
                new_rays.push(Ray { coords, zero });
            }
        }
        let mut kept = Vec::with_capacity(rays.len() - pos.len() + new_rays.len());
        let mut kept_approx = Vec::with_capacity(kept.capacity());
        for ((mut r, a), s) in rays.into_iter().zip(approx).zip(signs) {
            match s {
                Ordering::Greater => tally(&mut count, &a, false),
                Ordering::Equal => {
                    r.zero.insert(i);
                    kept.push(r);
                    kept_approx.push(a);
                }
                Ordering::Less => {
                    kept.push(r);
                    kept_approx.push(a);
                }
            }
        }
        for r in new_rays {
            let a = approx_of(&r);
            tally(&mut count, &a, true);
            kept.push(r);
            kept_approx.push(a);
        }
        rays = kept;
        approx = kept_approx;
        if rays.is_empty() {
            return Ok((
                rays,
                DdWork {
                    total: work,
                    multiplications,
                },
            ));
        }
    }
    Ok((
        rays,
        DdWork {
            total: work,
            multiplications,
        },
    ))
}

/// Why [`verify_rays`] rejects a list.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum VerifyFailure {
    /// A ray is wrong or missing (the message says which).
    Wrong(String),
    /// The check itself went past [`WORK_BUDGET`] on a list of `rays` rays.
    TooComplex { rays: usize },
}

/// Tolerances of [`verify_rays`].
pub(crate) struct VerifyTol {
    /// A row is tight on a (unit) ray when `|m_i·r| <= tight`; feasible when `m_i·r <= tight`.
    pub(crate) tight: f64,
    /// Singular values of tight rows below this count as zero in the rank test.
    pub(crate) rank: f64,
    /// Two unit rays are the same when they differ by at most this in every entry.
    pub(crate) same: f64,
    /// Sign tolerance of the second try at a ray's local cone (see pass 2).
    pub(crate) strict_sign: f64,
}

/// Checks a floating-point list of extreme rays of `{y : M y <= 0}` (unit rows) and
/// returns the rays refined to the null vector of their tight rows, with tight sets.
/// Errors describe the first failed check.
pub(crate) fn verify_rays(
    m: &[Vec<f64>],
    d: usize,
    rays: &[Vec<f64>],
    tol: &VerifyTol,
) -> Result<Vec<Ray<f64>>, VerifyFailure> {
    verify_rays_within(m, d, rays, tol, WORK_BUDGET)
}

/// [`verify_rays`] with a work budget (ray scans, in the units of [`WORK_BUDGET`]).
fn verify_rays_within(
    m: &[Vec<f64>],
    d: usize,
    rays: &[Vec<f64>],
    tol: &VerifyTol,
    budget: u64,
) -> Result<Vec<Ray<f64>>, VerifyFailure> {
    let n_rows = m.len();
    // The edge walk scans, for each edge of each ray, the rays on the row it reaches:
    // for a 16-D box (65536 rays, half of them on each row) that alone is 1e11 scans.
    let mut work = 0u64;
    let mm = DMatrix::from_fn(n_rows, d, |i, j| m[i][j]);
    let tight_set = |r: &DVector<f64>| -> (Bitset, f64) {
        let v = &mm * r;
        let mut z = Bitset::new(n_rows);
        for (i, x) in v.iter().enumerate() {
            if x.abs() <= tol.tight {
                z.insert(i);
            }
        }
        (z, v.max())
    };
    // Pass 1: feasibility, rank d-1 of the tight rows, refinement.
    let mut out: Vec<Ray<f64>> = Vec::with_capacity(rays.len());
    let mut complements: Vec<DMatrix<f64>> = Vec::with_capacity(rays.len());
    for (k, r0) in rays.iter().enumerate() {
        let mut r = DVector::from_column_slice(r0);
        r /= r.norm();
        let (z, _) = tight_set(&r);
        let rows: Vec<usize> = z.iter().collect();
        let mt = DMatrix::from_fn(rows.len(), d, |a, j| m[rows[a]][j]);
        let eig = (mt.transpose() * &mt).symmetric_eigen();
        let mut idx: Vec<usize> = (0..d).collect();
        idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let second = eig.eigenvalues[idx[1]].max(0.0).sqrt();
        if second <= tol.rank {
            return Err(VerifyFailure::Wrong(format!(
                "ray {k} has {} tight rows of rank below {} (second singular value {second:.3e})",
                rows.len(),
                d - 1
            )));
        }
        let mut refined: DVector<f64> = eig.eigenvectors.column(idx[0]).into_owned();
        if refined.dot(&r) < 0.0 {
            refined = -refined;
        }
        let (z, worst) = tight_set(&refined);
        if worst > tol.tight {
            return Err(VerifyFailure::Wrong(format!(
                "ray {k} violates a row by {worst:.3e}"
            )));
        }
        let q = DMatrix::from_fn(d, d - 1, |i, j| eig.eigenvectors[(i, idx[j + 1])]);
        complements.push(q);
        out.push(Ray {
            coords: refined.iter().copied().collect(),
            zero: z,
        });
    }
    // Index: the rays on which each row is tight.
    let mut on_row: Vec<Vec<usize>> = vec![Vec::new(); n_rows];
    for (k, r) in out.iter().enumerate() {
        r.zero.iter().for_each(|i| on_row[i].push(k));
    }
    // Pass 2: every edge from every ray leads to a listed ray. The edge directions are
    // the extreme rays of the local cone of the tight rows, found by the DD again; when
    // many tight rows are nearly parallel, signs decided at `tol.tight` can give a
    // direction that is no edge, so a failed walk is retried with the local cone
    // enumerated at `tol.strict_sign` before the list is rejected.
    for (k, ray) in out.iter().enumerate() {
        let r = DVector::from_column_slice(&ray.coords);
        let q = &complements[k];
        let rows: Vec<usize> = ray.zero.iter().collect();
        let local: Vec<Vec<f64>> = rows
            .iter()
            .map(|&i| {
                let mut v: Vec<f64> = (q.transpose() * DVector::from_column_slice(&m[i]))
                    .iter()
                    .copied()
                    .collect();
                f64::normalize(&mut v);
                v
            })
            .collect();
        let mr = &mm * &r;
        let mut walk = |sign_eps: f64| -> Result<(), VerifyFailure> {
            let directions: Vec<DVector<f64>> = if d - 1 == 1 {
                [1.0, -1.0]
                    .iter()
                    .filter(|&&s| local.iter().all(|row| s * row[0] <= tol.tight))
                    .map(|&s| q.column(0) * s)
                    .collect()
            } else {
                extreme_rays::<f64>(&local, d - 1, sign_eps)
                    .map_err(|e| {
                        VerifyFailure::Wrong(format!(
                            "local cone of ray {k} is not pointed ({e:?})"
                        ))
                    })?
                    .into_iter()
                    .map(|w| q * DVector::from_column_slice(&w.coords))
                    .collect()
            };
            for e in directions {
                // Rotate from r towards e inside the 2-face: y(θ) = cos θ r + sin θ e
                // hits row i (slack at r, so m_i·r < 0) at θ_i ∈ (0, π) with
                // cot θ_i = (m_i·e) / (-m_i·r); the first row hit (largest cotangent,
                // the cotangent being decreasing on (0, π)) gives the neighbouring
                // ray, proportional to (m_i·e) r - (m_i·r) e.
                let me = &mm * &e;
                let mut best: Option<(f64, usize)> = None;
                for i in 0..n_rows {
                    if !ray.zero.contains(i) {
                        let cot = me[i] / -mr[i];
                        if best.is_none_or(|(b, _)| cot > b) {
                            best = Some((cot, i));
                        }
                    }
                }
                let Some((_, i)) = best else {
                    return Err(VerifyFailure::Wrong(format!(
                        "ray {k} has no slack row: the cone is not pointed"
                    )));
                };
                let mut nb = &r * me[i] - &e * mr[i];
                nb /= nb.norm();
                work += (on_row[i].len() * d + n_rows) as u64;
                if work > budget {
                    return Err(VerifyFailure::TooComplex { rays: out.len() });
                }
                let found = on_row[i].iter().any(|&c| {
                    out[c]
                        .coords
                        .iter()
                        .zip(nb.iter())
                        .all(|(x, y)| (x - y).abs() <= tol.same)
                });
                if !found {
                    return Err(VerifyFailure::Wrong(format!(
                        "an edge from ray {k} ends at a ray that is not in the list: {:?}",
                        nb.as_slice()
                    )));
                }
            }
            Ok(())
        };
        walk(tol.tight).or_else(|_| walk(tol.strict_sign))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The homogenised cube [-1, 1]^n: 2n rows in R^(n+1), 2^n extreme rays.
    fn cube_cone(n: usize) -> Vec<Vec<f64>> {
        let s = 0.5f64.sqrt();
        (0..2 * n)
            .map(|k| {
                let mut r = vec![0.0; n + 1];
                r[k / 2] = if k % 2 == 0 { s } else { -s };
                r[n] = -s;
                r
            })
            .collect()
    }

    #[test]
    fn the_check_of_a_large_list_stops_at_its_budget() {
        // The 8-cube's 256 rays: the edge walk scans 128 rays per edge.
        let m = cube_cone(8);
        let rays: Vec<Vec<f64>> = extreme_rays::<f64>(&m, 9, 1e-9)
            .unwrap()
            .into_iter()
            .map(|r| r.coords)
            .collect();
        let tol = VerifyTol {
            tight: 1e-9,
            rank: 1e-9,
            same: 1e-7,
            strict_sign: 1e-12,
        };
        assert_eq!(verify_rays(&m, 9, &rays, &tol).map(|r| r.len()), Ok(256));
        assert_eq!(
            verify_rays_within(&m, 9, &rays, &tol, 10_000).map(|r| r.len()),
            Err(VerifyFailure::TooComplex { rays: 256 })
        );
    }

    #[test]
    fn work_budget_stops_the_method_with_its_figures() {
        let m = cube_cone(5);
        let all = extreme_rays_within::<f64>(&m, 6, 1e-9, WORK_BUDGET).unwrap();
        assert_eq!(all.len(), 32);
        match extreme_rays_within::<f64>(&m, 6, 1e-9, 100) {
            Err(DdError::TooComplex { rows, inserted, .. }) => {
                assert_eq!(rows, 10);
                assert!(inserted < rows);
            }
            other => panic!("expected TooComplex, got {:?}", other.map(|r| r.len())),
        }
    }

    fn square_cone() -> Vec<Vec<f64>> {
        // {(x, y, t) : |x| <= t, |y| <= t}: the homogenised unit square.
        let s = 0.5f64.sqrt();
        vec![
            vec![s, 0.0, -s],
            vec![-s, 0.0, -s],
            vec![0.0, s, -s],
            vec![0.0, -s, -s],
        ]
    }

    #[test]
    fn square_has_four_rays_in_both_arithmetics() {
        let m = square_cone();
        let rays = extreme_rays::<f64>(&m, 3, 1e-9).unwrap();
        assert_eq!(rays.len(), 4);
        for r in &rays {
            assert_eq!(r.zero.len(), 2);
            let t = r.coords[2];
            assert!((r.coords[0].abs() - t).abs() < 1e-12 && (r.coords[1].abs() - t).abs() < 1e-12);
        }
        let mq: Vec<Vec<BigRational>> = m
            .iter()
            .map(|r| r.iter().map(|&x| BigRational::from_f64(x)).collect())
            .collect();
        let exact = extreme_rays::<BigRational>(&mq, 3, 0.0).unwrap();
        assert_eq!(exact.len(), 4);
        let coords: Vec<Vec<f64>> = rays.iter().map(|r| r.coords.clone()).collect();
        let tol = VerifyTol {
            tight: 1e-9,
            rank: 1e-9,
            same: 1e-7,
            strict_sign: 1e-13,
        };
        assert!(verify_rays(&m, 3, &coords, &tol).is_ok());
        // Dropping a ray is detected by the edge walk.
        assert!(verify_rays(&m, 3, &coords[1..], &tol).is_err());
    }

    #[test]
    fn lineality_is_reported() {
        let m = vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]];
        assert_eq!(
            extreme_rays::<f64>(&m, 3, 1e-9).unwrap_err(),
            DdError::NotPointed { rank: 2 }
        );
    }

    #[test]
    fn bitset_operations() {
        let mut a = Bitset::new(130);
        let mut b = Bitset::new(130);
        for i in [1, 64, 129] {
            a.insert(i);
        }
        b.insert(64);
        assert!(b.is_subset(&a) && !a.is_subset(&b));
        assert_eq!(a.and_len(&b), 1);
        assert_eq!(a.iter().collect::<Vec<_>>(), vec![1, 64, 129]);
        assert!(a.contains(129) && !a.contains(2));
    }
}
