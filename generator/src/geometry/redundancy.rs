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
        // Test the loosest rows first: they are the likeliest to be redundant, and once
        // removed they no longer slow down the remaining LPs.
        let order: Vec<usize> = {
            let mut idx: Vec<usize> = (0..rows.len()).collect();
            idx.sort_by(|&i, &j| rows[j].1.total_cmp(&rows[i].1).then(cmp_rows(&rows[i], &rows[j])));
            idx
        };
        let mut keep = vec![true; rows.len()];
        for &i in &order {
            if is_redundant(&rows, &keep, i, tol)? {
                keep[i] = false;
            }
        }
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

/// Merges rows whose normals agree to within the redundancy tolerance, keeping the
/// smallest right-hand side.
fn dedup_rows(mut rows: Vec<(DVector<f64>, f64)>, tol: &Tol) -> Vec<(DVector<f64>, f64)> {
    rows.sort_by(cmp_rows);
    let mut out: Vec<(DVector<f64>, f64)> = Vec::with_capacity(rows.len());
    for r in rows {
        match out.iter_mut().find(|o| (&o.0 - &r.0).amax() <= tol.redundancy) {
            Some(o) => o.1 = o.1.min(r.1),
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
    let n = rows[i].0.len();
    let others: Vec<usize> = (0..rows.len()).filter(|&j| j != i && keep[j]).collect();
    let m = others.len() + 1;
    let mut a = DMatrix::zeros(m, n);
    let mut b = DVector::zeros(m);
    for (k, &j) in others.iter().enumerate() {
        a.set_row(k, &rows[j].0.transpose());
        b[k] = rows[j].1;
    }
    a.set_row(m - 1, &rows[i].0.transpose());
    b[m - 1] = rows[i].1 + 1.0;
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
