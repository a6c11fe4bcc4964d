//! Minimal H-representation: duplicate and redundant rows removed, canonical order.

use nalgebra::{DMatrix, DVector};

use super::{cmp_rows, ChebyshevBall, GeometryError, Polytope};
use crate::opt::growing_lp::{GrowingLp, Outcome};
use crate::opt::lp;
use crate::tol::INTERIOR_MARGIN_FACTOR;
use crate::Tol;

impl Polytope {
    /// The minimal representation of the same set: near-duplicate rows merged (keeping
    /// the tighter), every row implied by the others removed, rows in canonical order.
    ///
    /// An empty set comes back as [`Polytope::canonical_empty`]. Rows are tested one at a
    /// time against the rows still kept, so that of two rows describing the same facet
    /// exactly one survives, also for lower-dimensional sets.
    pub fn minimal(&self, tol: &Tol) -> Result<Polytope, GeometryError> {
        self.minimal_inside(None, tol)
    }

    /// [`Polytope::minimal`], given (if known) a point inside the set and a margin every
    /// row keeps from it. Fourier–Motzkin elimination knows one (the projection of an
    /// interior point of the set it projects), and its output can have 10^5 rows, on
    /// which the Chebyshev LP alone would take longer than the redundancy removal.
    pub(crate) fn minimal_inside(
        &self,
        inside: Option<&ChebyshevBall>,
        tol: &Tol,
    ) -> Result<Polytope, GeometryError> {
        let n = self.dim();
        if self.n_rows() == 0 {
            return Ok(self.clone());
        }
        Ok(match minimal_rows(n, &self.rows(), inside, tol)? {
            Some(kept) => {
                let rows: Vec<(DVector<f64>, f64)> = kept.into_iter().map(|(r, _)| r).collect();
                Polytope::from_rows(n, &rows)
            }
            None => Polytope::canonical_empty(n),
        })
    }

    /// `true` when row `i` is implied by the other rows of this representation.
    pub fn is_row_redundant(&self, i: usize, tol: &Tol) -> Result<bool, GeometryError> {
        let rows = self.rows();
        let keep = vec![true; rows.len()];
        is_redundant(&rows, &keep, i, tol)
    }
}

/// A row `(a, b)` of a reduced system and the indices of the input rows merged into it.
pub(crate) type MergedRow = ((DVector<f64>, f64), Vec<usize>);

/// The rows of a minimal representation of `{x ∈ R^n : a·x <= b for (a, b) in rows}`
/// (unit-norm rows, at least one), in canonical order, each with the indices of the
/// input rows merged into it; `None` when the set is empty. See [`Polytope::minimal`].
pub(crate) fn minimal_rows(
    n: usize,
    rows: &[(DVector<f64>, f64)],
    inside: Option<&ChebyshevBall>,
    tol: &Tol,
) -> Result<Option<Vec<MergedRow>>, GeometryError> {
    let (mut merged, mut groups): (Vec<_>, Vec<_>) = dedup_rows(rows, tol).into_iter().unzip();
    let margin = INTERIOR_MARGIN_FACTOR * tol.feasibility();
    let ball = match inside {
        Some(ball) if ball.radius > margin => Some(ball.clone()),
        // One Chebyshev LP answers emptiness and gives the interior point.
        _ => match Polytope::from_rows(n, &merged).chebyshev_ball(tol) {
            Ok(ball) if ball.radius < -tol.feasibility() => return Ok(None),
            Ok(ball) => Some(ball),
            // Balls of every radius: not empty, but no centre to shoot from.
            Err(GeometryError::Unbounded(_)) => None,
            Err(e) => return Err(e),
        },
    };
    let keep = match ball {
        // A comfortably interior point lets Clarkson's method test rows against the
        // (small) set of rows already known to be facets.
        Some(ball) if ball.radius > margin => match clarkson(&merged, &ball.center, tol)? {
            Some(keep) => keep,
            None => sequential(&merged, tol)?,
        },
        _ => sequential(&merged, tol)?,
    };
    let mut kept: Vec<MergedRow> = merged
        .drain(..)
        .zip(groups.drain(..))
        .zip(keep)
        .filter_map(|(r, k)| k.then_some(r))
        .collect();
    kept.sort_by(|x, y| cmp_rows(&x.0, &y.0));
    Ok(Some(kept))
}

/// Ray shots used to seed Clarkson's method with known facets.
const CLARKSON_SEEDS: usize = 64;

/// Tests every row against all rows still kept, loosest first. Works for every set,
/// including lower-dimensional ones.
fn sequential(rows: &[(DVector<f64>, f64)], tol: &Tol) -> Result<Vec<bool>, GeometryError> {
    // The loosest rows are the likeliest to be redundant, and once removed they no
    // longer slow down the remaining LPs.
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&i, &j| {
        rows[j]
            .1
            .total_cmp(&rows[i].1)
            .then(cmp_rows(&rows[i], &rows[j]))
    });
    let mut keep = vec![true; rows.len()];
    for &i in &order {
        if is_redundant(rows, &keep, i, tol)? {
            keep[i] = false;
        }
    }
    Ok(keep)
}

/// Clarkson's method for a full-dimensional set with interior point `c`: row `i` is
/// tested against the rows already proven to be facets; when it is not implied by them,
/// shooting a ray from `c` to the LP's maximiser finds a new facet (the first row hit),
/// and the test is repeated. Each LP has as many rows as the set has facets, not as
/// many as the input has rows, and starts from the previous LP's optimal vertex
/// ([`GrowingLp`]): after Fourier–Motzkin elimination the input can have 10^5 rows
/// for a few hundred facets, and most tests then take a pivot or two.
///
/// `None` when the facets found leave a line free that the rays cannot close (the set
/// itself contains a line); the caller then tests every row against all others.
fn clarkson(
    rows: &[(DVector<f64>, f64)],
    c: &DVector<f64>,
    tol: &Tol,
) -> Result<Option<Vec<bool>>, GeometryError> {
    let m = rows.len();
    let n = c.len();
    // Row-major copy of the normals: every shot passes over all rows.
    let normals: Vec<f64> = rows.iter().flat_map(|(a, _)| a.iter().copied()).collect();
    let slack: Vec<f64> = rows.iter().map(|(a, b)| b - a.dot(c)).collect();
    let mut facet = vec![false; m];
    // Rows hit at a tie may touch the set only in a lower-dimensional face; they are
    // re-tested at the end.
    let mut suspect = vec![false; m];
    let mut lp = GrowingLp::new(c.clone());
    let mut steps = vec![f64::INFINITY; m];
    // Marks the first rows hit along `dir` as facets and hands new ones to the LP;
    // `false` when no row is hit at all.
    let mut shoot = |dir: &DVector<f64>,
                     facet: &mut [bool],
                     suspect: &mut [bool],
                     lp: &mut GrowingLp|
     -> bool {
        let d = dir.as_slice();
        let mut best = f64::INFINITY;
        for (j, a) in normals.chunks_exact(n).enumerate() {
            let rate: f64 = a.iter().zip(d).map(|(p, q)| p * q).sum();
            steps[j] = if rate > tol.zero_pivot() {
                slack[j] / rate
            } else {
                f64::INFINITY
            };
            best = best.min(steps[j]);
        }
        if best == f64::INFINITY {
            return false;
        }
        let cutoff = best + tol.redundancy() * (1.0 + best);
        let tied: Vec<usize> = (0..m).filter(|&j| steps[j] <= cutoff).collect();
        let unique = tied.len() == 1;
        for &j in &tied {
            if !facet[j] {
                facet[j] = true;
                suspect[j] = !unique;
                lp.add_row(&rows[j].0, rows[j].1);
            }
        }
        true
    };
    // Seed with the first row hit along the normals of the tightest rows (each shot
    // costs one pass over all rows, so seeding with every row would be quadratic).
    let mut by_slack: Vec<usize> = (0..m).collect();
    by_slack.sort_by(|&i, &j| slack[i].total_cmp(&slack[j]).then(i.cmp(&j)));
    for &i in by_slack.iter().take(CLARKSON_SEEDS) {
        shoot(&rows[i].0, &mut facet, &mut suspect, &mut lp);
    }
    for i in direction_order(rows) {
        if facet[i] {
            continue;
        }
        // The warm-started LP first; when it fails, or when shooting towards its answer
        // finds no new facet (which only a solver inaccuracy can cause), the same LP
        // from scratch; when that does not help either, the full test against every row.
        let mut from_scratch = false;
        loop {
            let warm = if from_scratch {
                None
            } else {
                lp.maximize(&rows[i].0, tol).ok()
            };
            let outcome = match warm {
                Some(o) => o,
                None => {
                    from_scratch = true;
                    over_facets(rows, &facet, i, tol)?
                }
            };
            let before = lp.n_rows();
            match outcome {
                Outcome::Optimal { x, value } => {
                    if value <= rows[i].1 + tol.redundancy() {
                        break;
                    }
                    shoot(&(&x - c), &mut facet, &mut suspect, &mut lp);
                }
                Outcome::Unbounded { direction } => {
                    shoot(&direction, &mut facet, &mut suspect, &mut lp);
                }
                Outcome::Line { direction } => {
                    let forward = shoot(&direction, &mut facet, &mut suspect, &mut lp);
                    let backward = shoot(&-&direction, &mut facet, &mut suspect, &mut lp);
                    if !forward && !backward {
                        return Ok(None);
                    }
                }
            }
            if facet[i] {
                break;
            }
            if lp.n_rows() == before {
                if !from_scratch {
                    from_scratch = true;
                    continue;
                }
                let all = vec![true; m];
                if !is_redundant(rows, &all, i, tol)? {
                    facet[i] = true;
                    suspect[i] = true;
                    lp.add_row(&rows[i].0, rows[i].1);
                }
                break;
            }
            // New facets were found: the warm LP may be tried again.
            from_scratch = false;
        }
    }
    // Rows found at ties: keep only those the other kept rows do not imply.
    for i in 0..m {
        if facet[i] && suspect[i] && is_redundant(rows, &facet, i, tol)? {
            facet[i] = false;
        }
    }
    Ok(Some(facet))
}

/// `max a_i·x` over the rows flagged in `facet` (and row i loosened by 1, which keeps
/// the LP bounded), by the dense simplex method from scratch.
fn over_facets(
    rows: &[(DVector<f64>, f64)],
    facet: &[bool],
    i: usize,
    tol: &Tol,
) -> Result<Outcome, GeometryError> {
    let mut probe = facet.to_vec();
    probe[i] = true;
    let (a, b) = stack(rows, &probe, Some(i));
    let s = lp::maximize(&rows[i].0, &a, &b, tol).map_err(|e| GeometryError::Lp {
        context: format!("testing row {i} for redundancy"),
        source: e,
    })?;
    Ok(Outcome::Optimal {
        x: s.x,
        value: s.objective,
    })
}

/// Row indices in an order where consecutive normals point in similar directions (a
/// Z-order curve over the quantised coordinates of the unit normals), so that each
/// warm-started LP in [`clarkson`] starts near its optimum.
fn direction_order(rows: &[(DVector<f64>, f64)]) -> Vec<usize> {
    let n = rows.first().map_or(1, |r| r.0.len());
    let bits = (64 / n).clamp(1, 10);
    let levels = (1u64 << bits) as f64;
    let key = |a: &DVector<f64>| -> u64 {
        let cells: Vec<u64> = a
            .iter()
            .map(|&v| (((v + 1.0) * 0.5 * levels) as u64).min((1u64 << bits) - 1))
            .collect();
        let mut k = 0u64;
        for bit in (0..bits).rev() {
            for c in &cells {
                k = (k << 1) | ((c >> bit) & 1);
            }
        }
        k
    };
    let keys: Vec<u64> = rows.iter().map(|(a, _)| key(a)).collect();
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by_key(|&i| (keys[i], i));
    order
}

/// The rows flagged in `keep`, with row `relax` (if any) loosened by 1 so that LPs
/// maximising along it stay bounded.
fn stack(
    rows: &[(DVector<f64>, f64)],
    keep: &[bool],
    relax: Option<usize>,
) -> (DMatrix<f64>, DVector<f64>) {
    let idx: Vec<usize> = (0..rows.len()).filter(|&j| keep[j]).collect();
    let n = rows[0].0.len();
    let mut a = DMatrix::zeros(idx.len(), n);
    let mut b = DVector::zeros(idx.len());
    for (k, &j) in idx.iter().enumerate() {
        a.set_row(k, &rows[j].0.transpose());
        b[k] = rows[j].1 + if Some(j) == relax { 1.0 } else { 0.0 };
    }
    (a, b)
}

/// Merges rows whose normals agree to within the redundancy tolerance, keeping the
/// smallest right-hand side; each merged row comes with the indices of the input rows
/// it stands for. Output in canonical order of the first row of each group.
fn dedup_rows(rows: &[(DVector<f64>, f64)], tol: &Tol) -> Vec<MergedRow> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&i, &j| cmp_rows(&rows[i], &rows[j]));
    let mut out: Vec<MergedRow> = Vec::with_capacity(rows.len());
    for i in order {
        let r = &rows[i];
        // Rows are sorted by their first coefficient, so every near-duplicate of `r`
        // kept so far sits in the trailing window whose first coefficient is within
        // the tolerance.
        let first = r.0[0];
        let mut hit = None;
        for k in (0..out.len()).rev() {
            if out[k].0 .0[0] < first - tol.redundancy() {
                break;
            }
            let close = out[k]
                .0
                 .0
                .iter()
                .zip(r.0.iter())
                .all(|(u, v)| (u - v).abs() <= tol.redundancy());
            if close {
                hit = Some(k);
                break;
            }
        }
        match hit {
            Some(k) => {
                out[k].0 .1 = out[k].0 .1.min(r.1);
                out[k].1.push(i);
            }
            None => out.push((r.clone(), vec![i])),
        }
    }
    out
}

/// Row `i` is redundant when `max a_i·x` over the other kept rows (and `a_i·x <= b_i + 1`,
/// which keeps the LP bounded without changing the answer) stays within `b_i`.
fn is_redundant(
    rows: &[(DVector<f64>, f64)],
    keep: &[bool],
    i: usize,
    tol: &Tol,
) -> Result<bool, GeometryError> {
    let mut probe = keep.to_vec();
    probe[i] = true;
    let (a, b) = stack(rows, &probe, Some(i));
    match lp::maximize(&rows[i].0, &a, &b, tol) {
        Ok(s) => Ok(s.objective <= rows[i].1 + tol.redundancy()),
        // The other rows alone are infeasible only if the whole set is empty, which the
        // caller has excluded, so every error here is a solver failure.
        Err(e) => Err(GeometryError::Lp {
            context: format!("testing row {i} for redundancy"),
            source: e,
        }),
    }
}
