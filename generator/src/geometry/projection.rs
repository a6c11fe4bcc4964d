//! Orthogonal projection by Fourier–Motzkin elimination, with redundancy removal after
//! every step and a rank test that skips the combinations that cannot be facets.
//!
//! One step eliminates a coordinate by pairing every row with a positive coefficient
//! with every row with a negative one, which squares the row count; most of the pairs
//! are redundant. Each row remembers the rows of the starting system it is a positive
//! combination of (its *origin*). If a combination is tight at a point of the projection,
//! every row of its origin is tight at every lift of that point; a facet of the
//! projection after k eliminations from R^N has dimension N - k - 1, so the origin rows
//! of a row defining it hold with equality on a set of that dimension and their normals
//! span at most k + 1 dimensions. A pair whose joint origin has larger rank is skipped:
//! it is never a facet, and every facet keeps a defining pair that passes (Chernikov's
//! rule counts origin rows instead, which is the same test for rows in general position
//! but drops facets of degenerate sets, where more rows than that are tight).

use nalgebra::{DMatrix, DVector};

use super::redundancy::minimal_rows;
use super::{ChebyshevBall, GeometryError, Polytope};
use crate::Tol;

/// Origins kept per row: merged near-duplicate rows bring theirs along, and any one of
/// them passing the rank test keeps a pair; beyond this many the test is waived, which
/// only costs redundant rows (removed by the next reduction).
const MAX_ORIGINS: usize = 8;

/// A row `a·x <= b` during elimination and the origins it can be formed from (sorted
/// indices into the starting system). An empty list waives the rank test.
struct FmRow {
    a: DVector<f64>,
    b: f64,
    origins: Vec<Vec<u32>>,
}

impl Polytope {
    /// Orthogonal projection onto the coordinates `keep` (in that order), by
    /// Fourier–Motzkin elimination of the other coordinates with redundancy removal
    /// after each step. Works for unbounded sets too; the result is minimal.
    pub fn project(&self, keep: &[usize], tol: &Tol) -> Result<Polytope, GeometryError> {
        self.project_pairing(keep, &|_, _| true, tol)
    }

    /// [`Polytope::project`] told which pairs of rows of this representation can meet
    /// in a face of the dimension a facet of the first elimination needs (`may_pair(i,
    /// j)` false only when they cannot): the first step forms no other pairs. The
    /// one-step sets know this from the ridges of their target set.
    pub(crate) fn project_pairing(
        &self,
        keep: &[usize],
        may_pair: &dyn Fn(usize, usize) -> bool,
        tol: &Tol,
    ) -> Result<Polytope, GeometryError> {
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
        let reordered = Polytope::try_new(a, self.b().clone(), tol)?;
        if eliminate.is_empty() {
            return reordered.minimal(tol);
        }
        // Unit rows are kept as they are by `try_new`, so row i is still row i of self.
        let Some(kept) = minimal_rows(n, &reordered.rows(), None, tol)? else {
            return Ok(Polytope::canonical_empty(keep.len()));
        };
        let start_rows: Vec<(DVector<f64>, f64)> = kept.iter().map(|(r, _)| r.clone()).collect();
        let members: Vec<Vec<usize>> = kept.into_iter().map(|(_, m)| m).collect();
        let start = Polytope::from_rows(n, &start_rows);
        let start_pairs = |p: usize, q: usize| {
            members[p]
                .iter()
                .any(|&i| members[q].iter().any(|&j| may_pair(i, j)))
        };
        // A ball inside the set projects onto a ball of the same radius inside every
        // projection: its centre serves as the interior point of each reduction.
        let ball = match start.chebyshev_ball(tol) {
            Ok(ball) => Some(ball),
            Err(GeometryError::Unbounded(_)) => None,
            Err(e) => return Err(e),
        };
        let base: Vec<DVector<f64>> = (0..start.n_rows()).map(|i| start.row(i).0).collect();
        let mut rows: Vec<FmRow> = (0..start.n_rows())
            .map(|i| {
                let (a, b) = start.row(i);
                FmRow {
                    a,
                    b,
                    origins: vec![vec![i as u32]],
                }
            })
            .collect();
        for (step, width) in (keep.len() + 1..=n).rev().enumerate() {
            let inside = ball.as_ref().map(|b| ChebyshevBall {
                center: b.center.rows(0, width - 1).into_owned(),
                radius: b.radius,
            });
            let first = (step == 0).then_some(&start_pairs as &dyn Fn(usize, usize) -> bool);
            let Some(raw) = eliminate_last(&rows, width, step + 1, &base, first, tol) else {
                return Ok(Polytope::canonical_empty(keep.len()));
            };
            let pairs: Vec<(DVector<f64>, f64)> = raw.iter().map(|r| (r.a.clone(), r.b)).collect();
            let Some(kept) = minimal_rows(width - 1, &pairs, inside.as_ref(), tol)? else {
                return Ok(Polytope::canonical_empty(keep.len()));
            };
            rows = kept
                .into_iter()
                .map(|((a, b), members)| FmRow {
                    a,
                    b,
                    origins: merge_origins(members.iter().map(|&k| &raw[k].origins)),
                })
                .collect();
        }
        let rows: Vec<(DVector<f64>, f64)> = rows.into_iter().map(|r| (r.a, r.b)).collect();
        Ok(Polytope::from_rows(keep.len(), &rows))
    }
}

/// The origins of a row merged from near-duplicates: all of theirs, without repeats,
/// or none (test waived) when there are too many.
fn merge_origins<'a>(lists: impl Iterator<Item = &'a Vec<Vec<u32>>>) -> Vec<Vec<u32>> {
    let mut all: Vec<Vec<u32>> = Vec::new();
    for list in lists {
        if list.is_empty() {
            return Vec::new();
        }
        for o in list {
            if !all.contains(o) {
                all.push(o.clone());
            }
        }
    }
    if all.len() > MAX_ORIGINS {
        return Vec::new();
    }
    all
}

/// One Fourier–Motzkin step: eliminates coordinate `width - 1` (the `eliminated`-th
/// elimination) from rows whose coordinates at and beyond `width` were already
/// eliminated. Rows come out unit-norm; a pair is formed only when some pair of the
/// parents' origins passes the rank test (and, in the first step, `may_pair` of the
/// two starting rows). `None` when a combination proves the set empty.
fn eliminate_last(
    rows: &[FmRow],
    width: usize,
    eliminated: usize,
    base: &[DVector<f64>],
    may_pair: Option<&dyn Fn(usize, usize) -> bool>,
    tol: &Tol,
) -> Option<Vec<FmRow>> {
    let j = width - 1;
    let mut pos = Vec::new();
    let mut neg = Vec::new();
    let mut out: Vec<FmRow> = Vec::new();
    for r in rows {
        let c = r.a[j];
        if c > tol.zero_pivot() {
            pos.push(r);
        } else if c < -tol.zero_pivot() {
            neg.push(r);
        } else {
            out.push(FmRow {
                a: r.a.rows(0, j).into_owned(),
                b: r.b,
                origins: r.origins.clone(),
            });
        }
    }
    for p in &pos {
        for q in &neg {
            // In the first step every row is one row of the starting system.
            if let Some(pair) = may_pair {
                if !pair(p.origins[0][0] as usize, q.origins[0][0] as usize) {
                    continue;
                }
            }
            let origins = joint_origins(&p.origins, &q.origins, eliminated, base, tol);
            if matches!(&origins, Some(o) if o.is_empty()) {
                continue;
            }
            let alpha = p.a[j];
            let beta = -q.a[j];
            let a = (&p.a * beta + &q.a * alpha).rows(0, j).into_owned();
            let b = p.b * beta + q.b * alpha;
            out.push(FmRow {
                a,
                b,
                origins: origins.unwrap_or_default(),
            });
        }
    }
    let mut normalised = Vec::with_capacity(out.len());
    for r in out {
        let norm = r.a.norm();
        if norm <= tol.zero_pivot() * r.b.abs().max(1.0) {
            // 0 <= b: says nothing, unless b < 0, which no point satisfies.
            if r.b < -tol.feasibility() {
                return None;
            }
            continue;
        }
        normalised.push(FmRow {
            a: r.a / norm,
            b: r.b / norm,
            origins: r.origins,
        });
    }
    Some(normalised)
}

/// The origins of the combination of two rows that pass the rank test after
/// `eliminated` eliminations: `Some(empty)` when none does (skip the pair), `None`
/// when the test is waived for either parent.
fn joint_origins(
    p: &[Vec<u32>],
    q: &[Vec<u32>],
    eliminated: usize,
    base: &[DVector<f64>],
    tol: &Tol,
) -> Option<Vec<Vec<u32>>> {
    if p.is_empty() || q.is_empty() {
        return None;
    }
    let mut passing: Vec<Vec<u32>> = Vec::new();
    for op in p {
        for oq in q {
            let union = sorted_union(op, oq);
            if (union.len() <= eliminated + 1 || rank_at_most(&union, eliminated + 1, base, tol))
                && !passing.contains(&union)
            {
                passing.push(union);
            }
        }
    }
    if passing.len() > MAX_ORIGINS {
        return None;
    }
    Some(passing)
}

fn sorted_union(x: &[u32], y: &[u32]) -> Vec<u32> {
    let mut u = Vec::with_capacity(x.len() + y.len());
    let (mut i, mut k) = (0, 0);
    while i < x.len() || k < y.len() {
        let next = match (x.get(i), y.get(k)) {
            (Some(&a), Some(&b)) if a == b => {
                i += 1;
                k += 1;
                a
            }
            (Some(&a), Some(&b)) if a < b => {
                i += 1;
                a
            }
            (Some(_), Some(&b)) => {
                k += 1;
                b
            }
            (Some(&a), None) => {
                i += 1;
                a
            }
            (None, Some(&b)) => {
                k += 1;
                b
            }
            (None, None) => unreachable!(),
        };
        u.push(next);
    }
    u
}

/// `true` when the normals of the rows `idx` of `base` span at most `limit` dimensions.
/// Nearly dependent normals count as dependent (a residual below the square root of the
/// zero-pivot tolerance): that keeps a pair the test could have skipped, never the
/// other way round.
fn rank_at_most(idx: &[u32], limit: usize, base: &[DVector<f64>], tol: &Tol) -> bool {
    let mut span: Vec<DVector<f64>> = Vec::with_capacity(limit + 1);
    for &i in idx {
        let mut v = base[i as usize].clone();
        for q in &span {
            let c = q.dot(&v);
            v -= q * c;
        }
        let norm = v.norm();
        if norm > tol.zero_pivot().sqrt() {
            span.push(v / norm);
            if span.len() > limit {
                return false;
            }
        }
    }
    true
}
