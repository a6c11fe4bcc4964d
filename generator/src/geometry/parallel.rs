//! Nearly parallel rows of a constraint set, replaced by one row that keeps the set
//! inside the given one.
//!
//! Two facets whose normals differ by 1e-6 meet in a sliver: every vertex of it is the
//! intersection of almost dependent rows, the sets built from it (pre-images, C_N) carry
//! the sliver on, and a triangulation of them has simplices of relative volume 1e-6 whose
//! affine laws have Lipschitz constants of 1e15. The sliver is not part of any
//! engineer's intent (it is a row written twice with rounding), so the constraint set is
//! tightened onto one representative row before anything is computed from it.

use nalgebra::DVector;

use super::{GeometryError, Polytope};
use crate::tol::PARALLEL_ROW_GAP;
use crate::Tol;

/// One group of nearly parallel rows that [`Polytope::merge_parallel_rows`] replaced.
#[derive(Clone, Debug, PartialEq)]
pub struct ParallelGroup {
    /// The indices of the replaced rows in the input representation.
    pub rows: Vec<usize>,
    /// The largest difference between two of their unit normals (maximum norm).
    pub normal_gap: f64,
    /// How far the representative row moved inwards from the tightest of them.
    pub tightening: f64,
}

impl Polytope {
    /// This set with every group of rows whose unit normals agree to within
    /// [`PARALLEL_ROW_GAP`] (but not to within the redundancy tolerance, which
    /// [`Polytope::minimal`] merges anyway) replaced by one row `a·x <= c`: `a` is the
    /// group's first row and `c = min_j (b_j - h_P(a_j - a))`, so that `a·x <= c` implies
    /// every row of the group at every point of this set. The new set is checked to lie
    /// inside this one (each replaced row's maximum over it, by LP); a group for which
    /// that check fails, because the replaced rows were needed to bound the set, is kept
    /// as it is.
    ///
    /// The result is a subset of this set, so a law built for it is a law for this one.
    pub fn merge_parallel_rows(
        &self,
        tol: &Tol,
    ) -> Result<(Polytope, Vec<ParallelGroup>), GeometryError> {
        let rows = self.rows();
        let groups = parallel_groups(&rows, tol);
        if groups.is_empty() {
            return Ok((self.clone(), Vec::new()));
        }
        let mut current = rows.clone();
        let mut removed = vec![false; rows.len()];
        let mut done = Vec::new();
        for group in groups {
            let (a, _) = &rows[group[0]];
            let mut c = f64::INFINITY;
            let mut gap = 0.0_f64;
            for &j in &group {
                let (aj, bj) = &rows[j];
                let d = aj - a;
                gap = gap.max(d.amax());
                let (h, _) = self.support(&d, tol)?;
                c = c.min(bj - h);
            }
            let tightest = group
                .iter()
                .map(|&j| rows[j].1)
                .fold(f64::INFINITY, f64::min);
            // Try the replacement: the group's rows out, the representative in.
            let mut trial: Vec<(DVector<f64>, f64)> = current
                .iter()
                .enumerate()
                .filter(|(i, _)| !removed[*i] && !group.contains(i))
                .map(|(_, r)| r.clone())
                .collect();
            trial.push((a.clone(), c));
            let candidate = Polytope::from_rows(self.dim(), &trial);
            if inside_rows(&candidate, &group, &rows, tol)? {
                for &j in &group {
                    removed[j] = true;
                }
                current.push((a.clone(), c));
                removed.push(false);
                done.push(ParallelGroup {
                    rows: group,
                    normal_gap: gap,
                    tightening: tightest - c,
                });
            }
        }
        let kept: Vec<(DVector<f64>, f64)> = current
            .into_iter()
            .zip(removed)
            .filter_map(|(r, gone)| (!gone).then_some(r))
            .collect();
        Ok((Polytope::from_rows(self.dim(), &kept), done))
    }
}

/// `true` when every row in `group` holds on `candidate` (its maximum over the set, by
/// LP, within the feasibility tolerance). An unbounded maximum is `false`.
fn inside_rows(
    candidate: &Polytope,
    group: &[usize],
    rows: &[(DVector<f64>, f64)],
    tol: &Tol,
) -> Result<bool, GeometryError> {
    for &j in group {
        match candidate.support(&rows[j].0, tol) {
            Ok((h, _)) if h <= rows[j].1 + tol.feasibility() => {}
            Ok(_) | Err(GeometryError::Unbounded(_)) => return Ok(false),
            Err(e) => return Err(e),
        }
    }
    Ok(true)
}

/// Groups of at least two rows whose unit normals agree within [`PARALLEL_ROW_GAP`]
/// (maximum norm) and do not all agree within the redundancy tolerance; each group in
/// increasing index order, groups ordered by their first row. Grouping is by the first
/// row of a group (single linkage would chain a slow rotation into one group).
fn parallel_groups(rows: &[(DVector<f64>, f64)], tol: &Tol) -> Vec<Vec<usize>> {
    let mut taken = vec![false; rows.len()];
    let mut groups = Vec::new();
    for i in 0..rows.len() {
        if taken[i] {
            continue;
        }
        let mut group = vec![i];
        for j in i + 1..rows.len() {
            if !taken[j] && (&rows[j].0 - &rows[i].0).amax() <= PARALLEL_ROW_GAP {
                group.push(j);
            }
        }
        let spread = group
            .iter()
            .map(|&j| (&rows[j].0 - &rows[i].0).amax())
            .fold(0.0, f64::max);
        if group.len() > 1 && spread > tol.redundancy() {
            for &j in &group {
                taken[j] = true;
            }
            groups.push(group);
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn square_with_copy(eps: f64) -> Polytope {
        // The unit box with its row x1 <= 1 written a second time, rotated by eps.
        let a =
            DMatrix::from_row_slice(5, 2, &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0, 1.0, eps]);
        let b = DVector::from_vec(vec![1.0, 1.0, 1.0, 1.0, 1.0 + eps * 0.3]);
        Polytope::try_new(a, b, &Tol::default()).unwrap()
    }

    #[test]
    fn a_rotated_copy_is_merged_into_a_subset() {
        let tol = Tol::default();
        let p = square_with_copy(1e-6);
        let (q, groups) = p.merge_parallel_rows(&tol).unwrap();
        assert_eq!(q.n_rows(), 4);
        assert_eq!(groups.len(), 1);
        assert_eq!(groups[0].rows, vec![0, 4]);
        // The copy cuts the corner (1, 1) by 0.7e-6: the merged row moves that far in.
        assert!(
            (groups[0].tightening - 0.7e-6).abs() < 1e-9,
            "{:?}",
            groups[0]
        );
        for (a, b) in p.rows() {
            let (h, _) = q.support(&a, &tol).unwrap();
            assert!(h <= b + 1e-12, "row {a:?} <= {b} exceeded: {h}");
        }
    }

    #[test]
    fn rows_further_apart_are_kept() {
        let tol = Tol::default();
        let p = square_with_copy(1e-3);
        let (q, groups) = p.merge_parallel_rows(&tol).unwrap();
        assert!(groups.is_empty());
        assert_eq!(q, p);
    }

    #[test]
    fn a_group_that_bounds_the_set_is_kept() {
        // A wedge x2 >= -1, x2 <= 1 - 1e-6 |x1|: its two nearly parallel rows are what
        // bounds x1, and one row in their place would leave the set unbounded.
        let tol = Tol::default();
        let a = DMatrix::from_row_slice(3, 2, &[0.0, -1.0, 1e-6, 1.0, -1e-6, 1.0]);
        let b = DVector::from_vec(vec![1.0, 1.0, 1.0]);
        let p = Polytope::try_new(a, b, &tol).unwrap();
        let (q, groups) = p.merge_parallel_rows(&tol).unwrap();
        assert!(groups.is_empty(), "{groups:?}");
        assert_eq!(q, p);
    }
}
