//! Vertex–facet incidence, pulling triangulation and volume of bounded polytopes.
//!
//! The pulling triangulation (Lee 1991; De Loera, Rambau, Santos 2010, §4.3) of a face
//! `G` of dimension `k` with more than `k + 1` vertices cones its lowest-index vertex
//! `v` over the triangulations of the facets of `G` that do not contain `v`. The facets
//! of `G` are the maximal proper intersections `G ∩ F_j` with the polytope's facets, so
//! after enumeration the recursion is purely combinatorial. Because the apex rule only
//! depends on a face's vertex set, two faces that share a sub-face triangulate it the
//! same way: the triangulations of neighbouring facets fit together.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::dd::Bitset;
use super::enumerate::{affine_hull, full_hull, Arith};
use super::{cmp_rows, GeometryError, Polytope};
use crate::Tol;

/// Vertex–facet incidence of a bounded, full-dimensional polytope.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Incidence {
    /// Vertices in canonical (lexicographic) order.
    pub vertices: Vec<DVector<f64>>,
    /// Facets `a·x <= b` (unit `a`), minimal, in canonical order.
    pub facets: Vec<(DVector<f64>, f64)>,
    /// For each facet, the sorted indices of the vertices on it.
    pub facet_vertices: Vec<Vec<usize>>,
}

/// A triangulation: simplices given as indices into `points`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Triangulation {
    /// Every vertex of the polytope, also for a facet triangulation (whose simplices
    /// then use only the facet's vertices).
    pub points: Vec<DVector<f64>>,
    /// Each simplex lists `k + 1` point indices (sorted) for a `k`-dimensional simplex.
    pub simplices: Vec<Vec<usize>>,
}

impl Triangulation {
    /// Volume of each simplex (full-dimensional simplices only, `k = n`).
    pub fn simplex_volumes(&self) -> Vec<f64> {
        self.simplices
            .iter()
            .map(|s| simplex_volume(&s.iter().map(|&i| &self.points[i]).collect::<Vec<_>>()))
            .collect()
    }
}

/// `|det(v_1 - v_0, …, v_n - v_0)| / n!` for `n + 1` points in `R^n`.
pub(crate) fn simplex_volume(v: &[&DVector<f64>]) -> f64 {
    let n = v[0].len();
    let m = DMatrix::from_fn(n, n, |i, j| v[j + 1][i] - v[0][i]);
    let fact: f64 = (1..=n).map(|k| k as f64).product();
    m.determinant().abs() / fact
}

impl Incidence {
    /// Incidence of a bounded polytope; [`GeometryError::NotFullDimensional`] when its
    /// vertices do not span `R^n`.
    pub fn of_polytope(p: &Polytope, tol: &Tol) -> Result<Self, GeometryError> {
        Self::of_points(&p.vertices(tol)?, tol)
    }

    /// Incidence of the convex hull of full-dimensional points. Only the points that are
    /// vertices of the hull are kept.
    pub fn of_points(points: &[DVector<f64>], tol: &Tol) -> Result<Self, GeometryError> {
        super::enumerate::check_points(points)?;
        let n = points[0].len();
        let (_, u, _) = affine_hull(points, tol);
        if u.ncols() < n {
            return Err(GeometryError::NotFullDimensional(format!(
                "the vertices span an affine space of dimension {} in R^{n}",
                u.ncols()
            )));
        }
        let hull = full_hull(points, tol, Arith::Auto)?;
        // A hull vertex lies on at least n facets; interior and edge points are dropped
        // by keeping points on n facets whose normals have rank n.
        let mut keep: Vec<usize> = (0..points.len())
            .filter(|&i| {
                let on: Vec<usize> = (0..hull.facets.len())
                    .filter(|&j| hull.on_facet[j].contains(i))
                    .collect();
                on.len() >= n && {
                    let a = DMatrix::from_fn(on.len(), n, |r, c| hull.facets[on[r]].0[c]);
                    a.rank(tol.zero_pivot()) == n
                }
            })
            .collect();
        keep.sort_by(|&i, &j| super::cmp_points(&points[i], &points[j]));
        keep.dedup_by(|i, j| (&points[*i] - &points[*j]).amax() <= tol.feasibility());
        let mut order: Vec<usize> = (0..hull.facets.len()).collect();
        order.sort_by(|&i, &j| cmp_rows(&hull.facets[i], &hull.facets[j]));
        let facet_vertices = order
            .iter()
            .map(|&j| {
                (0..keep.len())
                    .filter(|&k| hull.on_facet[j].contains(keep[k]))
                    .collect()
            })
            .collect();
        Ok(Incidence {
            vertices: keep.iter().map(|&i| points[i].clone()).collect(),
            facets: order.iter().map(|&j| hull.facets[j].clone()).collect(),
            facet_vertices,
        })
    }

    /// Incidence of `conv(points)` when a superset of its facet rows is already known:
    /// `rows` (unit normals) must hold on every point, and every facet of the hull must be
    /// among them — as for a union of polytopes that is known to be convex, whose facets
    /// are facets of the parts. No enumeration is needed, so this is exact in structure
    /// and costs only products: a row is a facet when the points on it (within
    /// `tol.feasibility()`) span a hyperplane, and a point is a vertex when the facets
    /// through it have rank `n`, as in [`Incidence::of_points`].
    pub(crate) fn from_candidate_rows(
        points: &[DVector<f64>],
        rows: &[(DVector<f64>, f64)],
        tol: &Tol,
    ) -> Result<Self, GeometryError> {
        super::enumerate::check_points(points)?;
        let n = points[0].len();
        let points = super::enumerate::dedupe_points(points.to_vec(), tol);
        let on = |(a, b): &(DVector<f64>, f64)| -> Vec<usize> {
            (0..points.len())
                .filter(|&i| (a.dot(&points[i]) - b).abs() <= tol.feasibility())
                .collect()
        };
        let mut facets: Vec<(DVector<f64>, f64)> = Vec::new();
        for row in rows {
            let duplicate = facets.iter().any(|(a, b)| {
                (a - &row.0).amax() <= tol.redundancy() && (b - row.1).abs() <= tol.redundancy()
            });
            if duplicate {
                continue;
            }
            let tight: Vec<DVector<f64>> = on(row).into_iter().map(|i| points[i].clone()).collect();
            if tight.len() >= n && affine_hull(&tight, tol).1.ncols() + 1 == n {
                facets.push(row.clone());
            }
        }
        facets.sort_by(cmp_rows);
        let through: Vec<Vec<usize>> = facets.iter().map(on).collect();
        let vertices: Vec<usize> = (0..points.len())
            .filter(|&i| {
                let at: Vec<usize> = (0..facets.len())
                    .filter(|&f| through[f].contains(&i))
                    .collect();
                at.len() >= n && {
                    let a = DMatrix::from_fn(at.len(), n, |r, c| facets[at[r]].0[c]);
                    a.rank(tol.zero_pivot()) == n
                }
            })
            .collect();
        let facet_vertices = through
            .iter()
            .map(|on_f| {
                (0..vertices.len())
                    .filter(|&k| on_f.contains(&vertices[k]))
                    .collect()
            })
            .collect();
        Ok(Incidence {
            vertices: vertices.iter().map(|&i| points[i].clone()).collect(),
            facets,
            facet_vertices,
        })
    }

    /// The facets as a (minimal, canonically ordered) H-representation.
    pub fn polytope(&self) -> Polytope {
        let n = self.vertices[0].len();
        Polytope::from_rows(n, &self.facets)
    }

    /// Volume of the hull (pulling triangulation).
    pub fn volume(&self) -> f64 {
        self.triangulate().simplex_volumes().iter().sum()
    }

    fn facet_sets(&self) -> Vec<Bitset> {
        self.facet_vertices
            .iter()
            .map(|f| {
                let mut s = Bitset::new(self.vertices.len());
                f.iter().for_each(|&i| s.insert(i));
                s
            })
            .collect()
    }

    /// Pulling triangulation of the polytope: `n`-simplices on the vertices.
    pub fn triangulate(&self) -> Triangulation {
        let n = self.vertices[0].len();
        let facets = self.facet_sets();
        let mut all = Bitset::new(self.vertices.len());
        (0..self.vertices.len()).for_each(|i| all.insert(i));
        let simplices = pull(&all, n, &facets, &mut HashMap::new());
        Triangulation {
            points: self.vertices.clone(),
            simplices,
        }
    }

    /// Pulling triangulation of facet `facet` (an index into `facets`): `(n-1)`-simplices
    /// whose indices refer to all polytope vertices, consistent with the triangulations of
    /// the neighbouring facets.
    pub fn triangulate_facet(&self, facet: usize) -> Result<Triangulation, GeometryError> {
        if facet >= self.facets.len() {
            return Err(GeometryError::DimensionMismatch(format!(
                "facet index {facet} out of range: the polytope has {} facets",
                self.facets.len()
            )));
        }
        let n = self.vertices[0].len();
        let facets = self.facet_sets();
        let simplices = pull(&facets[facet], n - 1, &facets, &mut HashMap::new());
        Ok(Triangulation {
            points: self.vertices.clone(),
            simplices,
        })
    }
}

/// Pulling triangulation of the face with vertex set `face` and dimension `dim`.
fn pull(
    face: &Bitset,
    dim: usize,
    facets: &[Bitset],
    memo: &mut HashMap<Bitset, Vec<Vec<usize>>>,
) -> Vec<Vec<usize>> {
    if face.len() == dim + 1 {
        return vec![face.iter().collect()];
    }
    if let Some(s) = memo.get(face) {
        return s.clone();
    }
    let apex = face
        .iter()
        .next()
        .expect("bug in icgen: empty face in triangulation");
    let mut subs: Vec<Bitset> = facets
        .iter()
        .map(|f| face.and(f))
        .filter(|s| s.len() > 0 && s != face)
        .collect();
    subs.sort();
    subs.dedup();
    let maximal: Vec<&Bitset> = subs
        .iter()
        .filter(|s| !subs.iter().any(|t| t != *s && s.is_subset(t)))
        .collect();
    let mut out = Vec::new();
    for s in maximal.into_iter().filter(|s| !s.contains(apex)) {
        for mut simplex in pull(s, dim - 1, facets, memo) {
            simplex.push(apex);
            simplex.sort_unstable();
            out.push(simplex);
        }
    }
    out.sort();
    memo.insert(face.clone(), out.clone());
    out
}

impl Polytope {
    /// Vertex–facet incidence (see [`Incidence::of_polytope`]).
    pub fn incidence(&self, tol: &Tol) -> Result<Incidence, GeometryError> {
        Incidence::of_polytope(self, tol)
    }

    /// Pulling triangulation of a bounded, full-dimensional polytope.
    pub fn triangulate(&self, tol: &Tol) -> Result<Triangulation, GeometryError> {
        Ok(self.incidence(tol)?.triangulate())
    }

    /// Volume: the sum of the simplex volumes of a triangulation; 0 for empty and
    /// lower-dimensional sets, [`GeometryError::Unbounded`] for unbounded ones.
    pub fn volume(&self, tol: &Tol) -> Result<f64, GeometryError> {
        let vertices = match self.vertices(tol) {
            Ok(v) => v,
            Err(GeometryError::Empty(_)) => return Ok(0.0),
            Err(e) => return Err(e),
        };
        let (_, u, _) = affine_hull(&vertices, tol);
        if u.ncols() < self.dim() {
            return Ok(0.0);
        }
        let t = Incidence::of_points(&vertices, tol)?.triangulate();
        Ok(t.simplex_volumes().iter().sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_volume_and_triangulation() {
        let tol = Tol::default();
        let cube = Polytope::from_box(&[0.0, 0.0, 0.0], &[1.0, 2.0, 3.0]).unwrap();
        let inc = cube.incidence(&tol).unwrap();
        assert_eq!(inc.vertices.len(), 8);
        assert_eq!(inc.facets.len(), 6);
        assert!(inc.facet_vertices.iter().all(|f| f.len() == 4));
        let t = inc.triangulate();
        let vols = t.simplex_volumes();
        assert!(vols.iter().all(|&v| v > 1e-9));
        assert!((vols.iter().sum::<f64>() - 6.0).abs() < 1e-9);
        assert!((cube.volume(&tol).unwrap() - 6.0).abs() < 1e-9);
        // A square facet splits into two triangles.
        let f = inc.triangulate_facet(0).unwrap();
        assert_eq!(f.simplices.len(), 2);
        assert!(f.simplices.iter().all(|s| s.len() == 3));
    }

    #[test]
    fn segment_in_the_plane_has_zero_volume() {
        let tol = Tol::default();
        let a = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0]);
        let b = DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0]);
        let p = Polytope::try_new(a, b, &tol).unwrap();
        assert_eq!(p.volume(&tol).unwrap(), 0.0);
        assert!(matches!(
            p.incidence(&tol),
            Err(GeometryError::NotFullDimensional(_))
        ));
    }
}
