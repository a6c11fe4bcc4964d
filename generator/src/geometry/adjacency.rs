//! Which facets of a polytope meet in a ridge (a face of dimension n - 2).
//!
//! Fourier–Motzkin elimination on a set pulled back from a polytope C (the one-step sets
//! of Procedures 2.3 and 2.4: `{(x, u) : A x + B u ∈ C}`) pairs rows of C, and a pair
//! can only give a facet of the projection when the two facets of C meet in a ridge.
//! Knowing the ridges of C replaces the |pos|·|neg| pairs by a few per facet.
//!
//! The neighbours of facet i are the facets of the (n-1)-dimensional polytope
//! `F_i = C ∩ {a_i·x = b_i}`: Clarkson's redundancy removal in the hyperplane, from the
//! Chebyshev centre of `F_i`, one small problem per facet.

use nalgebra::DVector;

use super::redundancy::minimal_rows;
use super::{ChebyshevBall, GeometryError, Polytope};
use crate::opt::growing_lp::{GrowingLp, Outcome};
use crate::tol::INTERIOR_MARGIN_FACTOR;
use crate::Tol;

/// For each row of a polytope, the rows whose facets meet it in a ridge (sorted), or
/// `None` when that could not be decided (a facet too thin for a reliable interior
/// point): such a row counts as adjacent to every other.
#[derive(Clone, Debug)]
pub struct Adjacency {
    neighbours: Vec<Option<Vec<usize>>>,
}

impl Adjacency {
    /// `false` only when facets `i` and `j` are known not to meet in a ridge.
    pub fn may_meet(&self, i: usize, j: usize) -> bool {
        match (&self.neighbours[i], &self.neighbours[j]) {
            (Some(ni), Some(_)) => ni.binary_search(&j).is_ok(),
            _ => true,
        }
    }

    /// The known neighbours of facet `i` (`None`: undecided, adjacent to all).
    pub fn neighbours(&self, i: usize) -> Option<&[usize]> {
        self.neighbours[i].as_deref()
    }
}

impl Polytope {
    /// The ridge adjacency of the facets of a full-dimensional polytope whose rows are
    /// all facets (a [`Polytope::minimal`] representation). Rows `i` and `j` are
    /// adjacent when `{x ∈ P : a_i·x = b_i, a_j·x = b_j}` has dimension n - 2. A facet
    /// without a Chebyshev ball (unbounded, or too thin) is left undecided.
    pub fn facet_adjacency(&self, tol: &Tol) -> Result<Adjacency, GeometryError> {
        let n = self.dim();
        let k = self.n_rows();
        if n < 2 {
            // In R^1 the two facets are points and never meet.
            return Ok(Adjacency {
                neighbours: vec![Some(Vec::new()); k],
            });
        }
        let rows = self.rows();
        let margin = INTERIOR_MARGIN_FACTOR * tol.feasibility();
        let mut neighbours = Vec::with_capacity(k);
        for i in 0..k {
            let (a_i, b_i) = &rows[i];
            let basis = hyperplane_basis(a_i, tol);
            let origin = a_i * *b_i;
            // Row j restricted to the hyperplane of row i, in coordinates z of
            // x = origin + basis·z; `index[r]` is the row it came from.
            let mut restricted: Vec<(DVector<f64>, f64)> = Vec::with_capacity(k);
            let mut index: Vec<usize> = Vec::with_capacity(k);
            for (j, (a_j, b_j)) in rows.iter().enumerate() {
                if j == i {
                    continue;
                }
                let a = DVector::from_iterator(n - 1, basis.iter().map(|q| q.dot(a_j)));
                let norm = a.norm();
                let b = b_j - a_j.dot(&origin);
                if norm <= tol.zero_pivot() {
                    // Parallel to row i: it never meets facet i in a ridge.
                    continue;
                }
                restricted.push((a / norm, b / norm));
                index.push(j);
            }
            let found = if restricted.is_empty() {
                None
            } else {
                match chebyshev_in(&restricted, tol)? {
                    Some(ball) if ball.radius > margin => {
                        minimal_rows(n - 1, &restricted, Some(&ball), tol)?.map(|kept| {
                            let mut js: Vec<usize> = kept
                                .iter()
                                .flat_map(|(_, members)| members.iter().map(|&r| index[r]))
                                .collect();
                            js.sort_unstable();
                            js.dedup();
                            js
                        })
                    }
                    _ => None,
                }
            };
            neighbours.push(found);
        }
        Ok(Adjacency { neighbours })
    }
}

/// An orthonormal basis of the hyperplane `a·x = 0` (`a` unit): the unit vectors with
/// `a` projected out, Gram–Schmidt, dropping the one that `a` is closest to.
fn hyperplane_basis(a: &DVector<f64>, tol: &Tol) -> Vec<DVector<f64>> {
    let n = a.len();
    let skip = a.iamax();
    let mut basis: Vec<DVector<f64>> = Vec::with_capacity(n - 1);
    for k in (0..n).filter(|&k| k != skip) {
        let mut v = DVector::from_fn(n, |i, _| f64::from(i == k));
        v -= a * a[k];
        for q in &basis {
            let c = q.dot(&v);
            v -= q * c;
        }
        let norm = v.norm();
        debug_assert!(
            norm > tol.zero_pivot(),
            "bug in icgen: degenerate hyperplane basis"
        );
        basis.push(v / norm);
    }
    basis
}

/// The Chebyshev ball of `{z : a·z <= b}` (unit rows) by the warm-started simplex method
/// on `max r s.t. a·z + r <= b`, started from `z = 0` and a radius below every slack;
/// `None` when the LP is unbounded or the solver gives up.
fn chebyshev_in(
    rows: &[(DVector<f64>, f64)],
    tol: &Tol,
) -> Result<Option<ChebyshevBall>, GeometryError> {
    let d = rows[0].0.len();
    let lowest = rows.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let mut interior = DVector::zeros(d + 1);
    interior[d] = lowest.min(0.0) - 1.0;
    let mut lp = GrowingLp::new(interior);
    let scale = 2f64.sqrt();
    for (a, b) in rows {
        let mut lifted = DVector::zeros(d + 1);
        lifted.rows_mut(0, d).copy_from(a);
        lifted[d] = 1.0;
        lp.add_row(&(lifted / scale), b / scale);
    }
    let mut objective = DVector::zeros(d + 1);
    objective[d] = 1.0;
    Ok(match lp.maximize(&objective, tol) {
        Ok(Outcome::Optimal { x, .. }) => Some(ChebyshevBall {
            center: x.rows(0, d).into_owned(),
            radius: x[d],
        }),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn cube_facets_meet_all_but_the_opposite_one() {
        let t = Tol::default();
        let cube = Polytope::from_box(&[-1.0, -2.0, -3.0], &[1.0, 2.0, 3.0]).unwrap();
        let adj = cube.facet_adjacency(&t).unwrap();
        // Rows: x1 <= 1, x2 <= 2, x3 <= 3, -x1 <= 1, -x2 <= 2, -x3 <= 3.
        for i in 0..6 {
            let opposite = (i + 3) % 6;
            let expected: Vec<usize> = (0..6).filter(|&j| j != i && j != opposite).collect();
            assert_eq!(adj.neighbours(i), Some(&expected[..]), "row {i}");
            assert!(!adj.may_meet(i, opposite));
        }
    }

    #[test]
    fn square_pyramid_apex_is_not_a_ridge() {
        let t = Tol::default();
        // Base z >= 0 and four sides through the apex (0, 0, 1): opposite sides meet
        // only at the apex (a vertex), neighbouring sides along an edge.
        let p = Polytope::try_new(
            dmatrix![0.0, 0.0, -1.0; 1.0, 0.0, 1.0; -1.0, 0.0, 1.0; 0.0, 1.0, 1.0; 0.0, -1.0, 1.0],
            DVector::from_vec(vec![0.0, 1.0, 1.0, 1.0, 1.0]),
            &t,
        )
        .unwrap();
        let adj = p.facet_adjacency(&t).unwrap();
        assert_eq!(adj.neighbours(0), Some(&[1, 2, 3, 4][..]));
        assert_eq!(adj.neighbours(1), Some(&[0, 3, 4][..]));
        assert!(!adj.may_meet(1, 2));
        assert!(!adj.may_meet(3, 4));
    }
}
