//! Minimal H-representation: duplicate and redundant rows removed, canonical order.

use nalgebra::{DMatrix, DVector};

use super::lp;
use super::{cmp_rows, GeometryError, Polytope, Tol};

impl Polytope {
    /// The minimal representation of the same set: near-duplicate rows merged (keeping
    /// the tighter), every row implied by the others removed, rows in canonical order.
    ///
    /// An empty set comes back as [`Polytope::canonical_empty`]. Rows are tested one at a
    /// time against the rows still kept, so that of two rows describing the same facet
    /// exactly one survives, also for lower-dimensional sets.
    pub fn minimal(&self, tol: &Tol) -> Result<Polytope, GeometryError> {
        let n = self.dim();
        if self.n_rows() == 0 {
            return Ok(self.clone());
        }
        if self.is_empty(tol)? {
            return Ok(Polytope::canonical_empty(n));
        }
        let mut rows = dedup_rows(self.rows(), tol);
        let ball = self.chebyshev_ball(tol);
        let keep = match ball {
            // A comfortably interior point lets Clarkson's method test rows against the
            // (small) set of rows already known to be facets.
            Ok(ball) if ball.radius > INTERIOR_MARGIN_FACTOR * tol.feasibility => {
                clarkson(&rows, &ball.center, tol)?
            }
            _ => sequential(&rows, tol)?,
        };
        let mut kept: Vec<(DVector<f64>, f64)> = rows
            .drain(..)
            .zip(keep)
            .filter_map(|(r, k)| k.then_some(r))
            .collect();
        kept.sort_by(cmp_rows);
        Ok(Polytope::from_rows(n, &kept))
    }

    /// `true` when row `i` is implied by the other rows of this representation.
    pub fn is_row_redundant(&self, i: usize, tol: &Tol) -> Result<bool, GeometryError> {
        let rows = self.rows();
        let keep = vec![true; rows.len()];
        is_redundant(&rows, &keep, i, tol)
    }
}

/// How many feasibility tolerances the Chebyshev radius must exceed before its centre is
/// used as the interior point of ray shooting.
const INTERIOR_MARGIN_FACTOR: f64 = 1e3;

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
/// many as the input has rows.
fn clarkson(
    rows: &[(DVector<f64>, f64)],
    c: &DVector<f64>,
    tol: &Tol,
) -> Result<Vec<bool>, GeometryError> {
    let m = rows.len();
    let slack: Vec<f64> = rows.iter().map(|(a, b)| b - a.dot(c)).collect();
    let mut facet = vec![false; m];
    // Rows hit at a tie may touch the set only in a lower-dimensional face; they are
    // re-tested at the end.
    let mut suspect = vec![false; m];
    let shoot = |dir: &DVector<f64>, facet: &mut [bool], suspect: &mut [bool]| {
        let mut best = f64::INFINITY;
        let mut hits: Vec<(usize, f64)> = Vec::new();
        for (j, (a, _)) in rows.iter().enumerate() {
            let rate = a.dot(dir);
            if rate > tol.zero_pivot {
                let t = slack[j] / rate;
                hits.push((j, t));
                best = best.min(t);
            }
        }
        let tied: Vec<usize> = hits
            .iter()
            .filter(|(_, t)| *t <= best + tol.redundancy * (1.0 + best))
            .map(|(j, _)| *j)
            .collect();
        let unique = tied.len() == 1;
        for j in tied {
            if !facet[j] {
                facet[j] = true;
                suspect[j] = !unique;
            }
        }
    };
    // Seed with the first row hit along the normals of the tightest rows (each shot
    // costs one pass over all rows, so seeding with every row would be quadratic).
    let mut by_slack: Vec<usize> = (0..m).collect();
    by_slack.sort_by(|&i, &j| slack[i].total_cmp(&slack[j]).then(i.cmp(&j)));
    for &i in by_slack.iter().take(CLARKSON_SEEDS) {
        shoot(&rows[i].0, &mut facet, &mut suspect);
    }
    for i in 0..m {
        if facet[i] {
            continue;
        }
        loop {
            let mut probe = facet.clone();
            probe[i] = true;
            let (a_mat, b_vec) = stack(rows, &probe, Some(i));
            let s =
                lp::maximize(&rows[i].0, &a_mat, &b_vec, tol).map_err(|e| GeometryError::Lp {
                    context: format!("testing row {i} for redundancy"),
                    source: e,
                })?;
            if s.objective <= rows[i].1 + tol.redundancy {
                break;
            }
            let dir = &s.x - c;
            let before = facet.iter().filter(|&&f| f).count();
            shoot(&dir, &mut facet, &mut suspect);
            let after = facet.iter().filter(|&&f| f).count();
            if facet[i] || after == before {
                // No progress can only come from a solver inaccuracy; settle this row
                // with the full test instead of looping.
                if !facet[i] {
                    let all = vec![true; m];
                    if !is_redundant(rows, &all, i, tol)? {
                        facet[i] = true;
                        suspect[i] = true;
                    }
                }
                break;
            }
        }
    }
    // Rows found at ties: keep only those the other kept rows do not imply.
    for i in 0..m {
        if facet[i] && suspect[i] && is_redundant(rows, &facet, i, tol)? {
            facet[i] = false;
        }
    }
    Ok(facet)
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
/// smallest right-hand side.
fn dedup_rows(mut rows: Vec<(DVector<f64>, f64)>, tol: &Tol) -> Vec<(DVector<f64>, f64)> {
    rows.sort_by(cmp_rows);
    let mut out: Vec<(DVector<f64>, f64)> = Vec::with_capacity(rows.len());
    for r in rows {
        // Rows are sorted by their first coefficient, so every near-duplicate of `r`
        // kept so far sits in the trailing window whose first coefficient is within
        // the tolerance.
        let first = r.0[0];
        let mut hit = None;
        for k in (0..out.len()).rev() {
            if out[k].0[0] < first - tol.redundancy {
                break;
            }
            let close = out[k]
                .0
                .iter()
                .zip(r.0.iter())
                .all(|(u, v)| (u - v).abs() <= tol.redundancy);
            if close {
                hit = Some(k);
                break;
            }
        }
        match hit {
            Some(k) => out[k].1 = out[k].1.min(r.1),
            None => out.push(r),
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
        Ok(s) => Ok(s.objective <= rows[i].1 + tol.redundancy),
        // The other rows alone are infeasible only if the whole set is empty, which the
        // caller has excluded, so every error here is a solver failure.
        Err(e) => Err(GeometryError::Lp {
            context: format!("testing row {i} for redundancy"),
            source: e,
        }),
    }
}
