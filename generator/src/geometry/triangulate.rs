//! Vertex–facet incidence, pulling triangulation and volume of bounded polytopes.
//!
//! The pulling triangulation (Lee 1991; De Loera, Rambau, Santos 2010, §4.3) of a face
//! `G` of dimension `k` with more than `k + 1` vertices cones its lowest-index vertex
//! `v` over the triangulations of the facets of `G` that do not contain `v`. The facets
//! of `G` are the maximal proper intersections `G ∩ F_j` with the polytope's facets, so
//! after enumeration the recursion is purely combinatorial. Because the apex rule only
//! depends on a face's vertex set, two faces that share a sub-face triangulate it the
//! same way: the triangulations of neighbouring facets fit together.
//!
//! The argument needs only a total order of the vertices, not the index order. For a
//! polytope symmetric under a reflection `R` (for C_N the point reflection x → −x; for
//! the Cayley polytope of interpolating control the same map on x with the height
//! kept), [`Incidence::triangulate_facet_mirrored`] pulls in the *paired* order: vertex
//! `i` ranks as `min(i, σ(i))` (σ the vertex permutation of `R`, ties by index), so `v`
//! and `R v` are adjacent in the order. A face that holds no pair `{v, R v}` — every
//! proper face of a polytope with the fixed subspace of `R` through its interior — is
//! then pulled from `R` of the apex of its mirror image, so the triangulation of the
//! facet `R F` is exactly `R` applied to that of `F`: mirrored facets get mirrored
//! simplices, and a law interpolated on them is odd when its vertex values are.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::dd::Bitset;
use super::enumerate::{affine_hull, full_hull, Arith};
use super::{cmp_rows, GeometryError, Polytope};
use crate::tol::CLOSURE_REL;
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

/// Volume of the convex hull of `points` (0 when they are not full-dimensional): the
/// triangulation of
/// [`Incidence::of_points`] when its facets close up ([`Incidence::closure_defect`]
/// within [`CLOSURE_REL`]), otherwise that of the exact lattice
/// ([`Incidence::of_points_exact`]).
pub fn hull_volume(points: &[DVector<f64>], tol: &Tol) -> Result<f64, GeometryError> {
    match Incidence::of_points(points, tol) {
        Ok(inc) => inc.hull_volume_of(points, tol),
        // Points that span less than R^n within the tolerances (a sliver region of
        // nearly equal nested sets) have no volume.
        Err(GeometryError::NotFullDimensional(_)) => Ok(0.0),
        Err(e) => Err(e),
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

    /// Incidence of the convex hull of full-dimensional points from their exact face
    /// lattice (`exact_hull_lattice` in `enumerate.rs`): a point is a vertex when the
    /// facets through it meet in it alone. The facets may include hyperplanes that only
    /// a rounding of the points tilts (so this is no minimal H-representation), but the
    /// lattice has no holes, so its triangulation covers the hull. Costs an exact
    /// enumeration: [`hull_volume`] uses it only when [`Incidence::of_points`] fails
    /// its closure test.
    pub fn of_points_exact(points: &[DVector<f64>], tol: &Tol) -> Result<Self, GeometryError> {
        super::enumerate::check_points(points)?;
        let mut pts = points.to_vec();
        pts.sort_by(super::cmp_points);
        pts.dedup();
        if pts[0].len() == 1 {
            return Self::of_points(&pts, tol);
        }
        let lattice = super::enumerate::exact_hull_lattice(&pts)?;
        let mut all = Bitset::new(pts.len());
        (0..pts.len()).for_each(|i| all.insert(i));
        let keep: Vec<usize> = (0..pts.len())
            .filter(|&i| {
                let mut meet = all.clone();
                let mut on_any = false;
                for (_, zero) in lattice.iter().filter(|(_, z)| z.contains(i)) {
                    meet = meet.and(zero);
                    on_any = true;
                }
                on_any && meet.len() == 1
            })
            .collect();
        let mut order: Vec<usize> = (0..lattice.len()).collect();
        order.sort_by(|&i, &j| cmp_rows(&lattice[i].0, &lattice[j].0));
        Ok(Incidence {
            vertices: keep.iter().map(|&i| pts[i].clone()).collect(),
            facets: order.iter().map(|&j| lattice[j].0.clone()).collect(),
            facet_vertices: order
                .iter()
                .map(|&j| {
                    (0..keep.len())
                        .filter(|&k| lattice[j].1.contains(keep[k]))
                        .collect()
                })
                .collect(),
        })
    }

    /// The volume of `conv(points)`, given that this is `Incidence::of_points(points)`:
    /// its own triangulation's when it passes the closure test, otherwise that of the
    /// exact lattice (see [`hull_volume`]).
    pub fn hull_volume_of(&self, points: &[DVector<f64>], tol: &Tol) -> Result<f64, GeometryError> {
        if self.closure_defect() <= CLOSURE_REL {
            Ok(self.volume())
        } else {
            Ok(Incidence::of_points_exact(points, tol)?.volume())
        }
    }

    /// `|Σ_F area(F) a_F| / Σ_F area(F)` over the facets, each facet's area from its
    /// triangulation: 0 (up to rounding) for the boundary of a polytope, by the
    /// divergence theorem; a lattice with a hole (a missing or truncated facet) leaves
    /// a defect of the size of the hole.
    pub fn closure_defect(&self) -> f64 {
        let n = self.vertices[0].len();
        if n == 1 {
            return 0.0;
        }
        let facets = self.facet_sets();
        let rank: Vec<usize> = (0..self.vertices.len()).collect();
        let mut memo = HashMap::new();
        let mut sum = DVector::zeros(n);
        let mut total = 0.0;
        let fact: f64 = (1..n).map(|k| k as f64).product();
        for (f, (a, _)) in facets.iter().zip(&self.facets) {
            for s in pull(f, n - 1, &facets, &rank, &mut memo) {
                let v0 = &self.vertices[s[0]];
                let mut m = DMatrix::zeros(n, n);
                for (k, &i) in s.iter().enumerate().skip(1) {
                    m.set_column(k - 1, &(&self.vertices[i] - v0));
                }
                m.set_column(n - 1, a);
                let area = m.determinant().abs() / fact;
                sum += a * area;
                total += area;
            }
        }
        if total > 0.0 {
            sum.norm() / total
        } else {
            f64::INFINITY
        }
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
        let rank: Vec<usize> = (0..self.vertices.len()).collect();
        let simplices = pull(&all, n, &facets, &rank, &mut HashMap::new());
        Triangulation {
            points: self.vertices.clone(),
            simplices,
        }
    }

    /// Pulling triangulation of facet `facet` (an index into `facets`): `(n-1)`-simplices
    /// whose indices refer to all polytope vertices, consistent with the triangulations of
    /// the neighbouring facets.
    pub fn triangulate_facet(&self, facet: usize) -> Result<Triangulation, GeometryError> {
        let rank: Vec<usize> = (0..self.vertices.len()).collect();
        self.triangulate_facet_ranked(facet, &rank)
    }

    /// The permutation σ of the vertices under the reflection that negates the first
    /// `flipped` coordinates and keeps the others (`flipped = n`: the point reflection
    /// x → −x), when it maps the vertex set onto itself within `tol.feasibility()`;
    /// `None` otherwise.
    pub fn reflection(&self, flipped: usize, tol: &Tol) -> Option<Vec<usize>> {
        let reflect = |v: &DVector<f64>| {
            DVector::from_fn(v.len(), |i, _| if i < flipped { -v[i] } else { v[i] })
        };
        let sigma: Vec<usize> = self
            .vertices
            .iter()
            .map(|v| {
                let r = reflect(v);
                self.vertices
                    .iter()
                    .position(|w| (w - &r).amax() <= tol.feasibility())
            })
            .collect::<Option<_>>()?;
        // Within the tolerance two vertices could claim one image; a permutation that is
        // its own inverse rules that out.
        (0..sigma.len())
            .all(|i| sigma[sigma[i]] == i)
            .then_some(sigma)
    }

    /// [`Incidence::triangulate_facet`] pulled in the paired order of the vertex
    /// permutation `mirror` of a reflection (see [`Incidence::reflection`] and the
    /// module docs): the triangulation of facet `σ(F)` is σ applied to that of `F`,
    /// and the triangulations of all facets still fit together.
    pub fn triangulate_facet_mirrored(
        &self,
        facet: usize,
        mirror: &[usize],
    ) -> Result<Triangulation, GeometryError> {
        if mirror.len() != self.vertices.len() {
            return Err(GeometryError::DimensionMismatch(format!(
                "the vertex permutation has {} entries for {} vertices",
                mirror.len(),
                self.vertices.len()
            )));
        }
        let rank: Vec<usize> = mirror.iter().enumerate().map(|(i, &j)| i.min(j)).collect();
        self.triangulate_facet_ranked(facet, &rank)
    }

    /// The pulling triangulation of facet `facet` in the order of `(rank[i], i)`.
    fn triangulate_facet_ranked(
        &self,
        facet: usize,
        rank: &[usize],
    ) -> Result<Triangulation, GeometryError> {
        if facet >= self.facets.len() {
            return Err(GeometryError::DimensionMismatch(format!(
                "facet index {facet} out of range: the polytope has {} facets",
                self.facets.len()
            )));
        }
        let n = self.vertices[0].len();
        let facets = self.facet_sets();
        let simplices = pull(&facets[facet], n - 1, &facets, rank, &mut HashMap::new());
        Ok(Triangulation {
            points: self.vertices.clone(),
            simplices,
        })
    }
}

/// Pulling triangulation of the face with vertex set `face` and dimension `dim`, pulling
/// first the vertex that comes first in the order of `(rank[i], i)`.
fn pull(
    face: &Bitset,
    dim: usize,
    facets: &[Bitset],
    rank: &[usize],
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
        .min_by_key(|&i| (rank[i], i))
        .expect("bug in icgen: empty face in triangulation");
    if dim == 0 {
        // A vertex that the incidences list as several points (near-duplicate vertices
        // of nearly parallel rows): one of them stands for it.
        return vec![vec![apex]];
    }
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
        for mut simplex in pull(s, dim - 1, facets, rank, memo) {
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
        hull_volume(&vertices, tol)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 90 points in R^4 (the vertices of a saturated law's regions, issue 19's
    /// parallel-dd-singular-basis-panic plant): groups of them are coplanar only to
    /// 1e-7..1e-4, and the hull's clean-up at the tolerances left holes in its lattice
    /// (volume 550.8 instead of about 599, facet areas summing to a vector of length 41).
    fn near_coplanar_points() -> Vec<DVector<f64>> {
        let text = include_str!("testdata/near_coplanar_hull.json");
        let pts: Vec<Vec<f64>> = serde_json::from_str(text).unwrap();
        pts.into_iter().map(DVector::from_vec).collect()
    }

    #[test]
    fn a_hull_with_a_hole_is_recomputed_from_its_exact_lattice() {
        let tol = Tol::default();
        let pts = near_coplanar_points();
        let loose = Incidence::of_points(&pts, &tol).unwrap();
        assert!(loose.closure_defect() > 1e-3, "{}", loose.closure_defect());
        let exact = Incidence::of_points_exact(&pts, &tol).unwrap();
        assert!(
            exact.closure_defect() < CLOSURE_REL,
            "{}",
            exact.closure_defect()
        );
        let v = hull_volume(&pts, &tol).unwrap();
        assert_eq!(v, exact.volume());
        // A second method: the 107 regions of the law these points are the vertices of,
        // each a well-conditioned hull of its own, add up to 598.9301 (and a Monte-Carlo
        // estimate of 10^6 samples of the law's domain gave 599.0 ± 0.7).
        assert!((v - 598.9301).abs() < 1e-4, "volume {v}");
        assert!((loose.volume() - v).abs() > 40.0);
        // The same set listed in another order and translated.
        let shift = DVector::from_vec(vec![0.5, -0.25, 2.0, 1.0]);
        let moved: Vec<DVector<f64>> = pts.iter().rev().map(|p| p + &shift).collect();
        let w = hull_volume(&moved, &tol).unwrap();
        assert!((w - v).abs() < 1e-9 * v, "{w} against {v}");
    }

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

    /// σ applied to a simplex, sorted.
    fn mirrored(simplex: &[usize], sigma: &[usize]) -> Vec<usize> {
        let mut m: Vec<usize> = simplex.iter().map(|&i| sigma[i]).collect();
        m.sort_unstable();
        m
    }

    /// The facet of `inc` whose vertex set is `σ` of that of facet `f`.
    fn opposite_facet(inc: &Incidence, f: usize, sigma: &[usize]) -> usize {
        let want = mirrored(&inc.facet_vertices[f], sigma);
        (0..inc.facets.len())
            .find(|&g| inc.facet_vertices[g] == want)
            .unwrap()
    }

    #[test]
    fn mirrored_pulling_triangulates_opposite_facets_as_mirror_images() {
        let tol = Tol::default();
        // A cube and a hexagonal prism, centred: every facet has 4 or 6 vertices, so
        // a triangulation is a choice.
        let cube = Polytope::from_box(&[-1.0, -2.0, -3.0], &[1.0, 2.0, 3.0]).unwrap();
        let hexagon: Vec<[f64; 2]> = (0..6)
            .map(|k| {
                let t = std::f64::consts::PI / 3.0 * k as f64 + 0.1;
                [2.0 * t.cos(), t.sin()]
            })
            .collect();
        let prism_points: Vec<DVector<f64>> = hexagon
            .iter()
            .flat_map(|p| [-1.0, 1.0].map(|z| DVector::from_row_slice(&[p[0], p[1], z])))
            .collect();
        let prism = Incidence::of_points(&prism_points, &tol).unwrap();
        let mut plain_breaks_symmetry = false;
        for inc in [cube.incidence(&tol).unwrap(), prism] {
            let sigma = inc.reflection(3, &tol).expect("a centred polytope");
            assert!((0..sigma.len()).all(|i| sigma[i] != i && sigma[sigma[i]] == i));
            let mut volume = 0.0;
            for f in 0..inc.facets.len() {
                let g = opposite_facet(&inc, f, &sigma);
                let t = inc.triangulate_facet_mirrored(f, &sigma).unwrap();
                let mut image: Vec<Vec<usize>> =
                    t.simplices.iter().map(|s| mirrored(s, &sigma)).collect();
                image.sort();
                assert_eq!(
                    image,
                    inc.triangulate_facet_mirrored(g, &sigma).unwrap().simplices
                );
                let mut plain: Vec<Vec<usize>> = inc
                    .triangulate_facet(f)
                    .unwrap()
                    .simplices
                    .iter()
                    .map(|s| mirrored(s, &sigma))
                    .collect();
                plain.sort();
                plain_breaks_symmetry |= plain != inc.triangulate_facet(g).unwrap().simplices;
                // Coned to the centre, the facet simplices tile the polytope.
                let origin = DVector::zeros(3);
                for s in &t.simplices {
                    let mut v: Vec<&DVector<f64>> = s.iter().map(|&i| &inc.vertices[i]).collect();
                    v.push(&origin);
                    volume += simplex_volume(&v);
                }
            }
            assert!((volume - inc.volume()).abs() < 1e-9 * inc.volume());
        }
        // The index order does not mirror (which is why the paired order exists).
        assert!(plain_breaks_symmetry);
    }

    #[test]
    fn reflection_of_some_coordinates_and_of_an_asymmetric_polytope() {
        let tol = Tol::default();
        // A box over [0, 1] in the last coordinate: symmetric in the first two only, as
        // the Cayley polytope of a symmetric pair of sets.
        let lifted = Polytope::from_box(&[-1.0, -1.0, 0.0], &[1.0, 1.0, 1.0]).unwrap();
        let inc = lifted.incidence(&tol).unwrap();
        let sigma = inc.reflection(2, &tol).unwrap();
        for (i, &j) in sigma.iter().enumerate() {
            let (v, w) = (&inc.vertices[i], &inc.vertices[j]);
            assert_eq!((w[0], w[1], w[2]), (-v[0], -v[1], v[2]));
        }
        assert!(inc.reflection(3, &tol).is_none());
        let shifted = Polytope::from_box(&[-1.0, -1.0, -1.0], &[1.0, 1.0, 1.5]).unwrap();
        assert!(shifted
            .incidence(&tol)
            .unwrap()
            .reflection(3, &tol)
            .is_none());
        assert!(inc.triangulate_facet_mirrored(0, &sigma[1..]).is_err());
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
