//! Vertex and facet enumeration, Minkowski sum, triangulation and volume against
//! independent oracles (brute force over row subsets, LPs, Monte Carlo) on random
//! polytopes in 2–6 dimensions, and on degenerate inputs.

use icgen::geometry::{convex_hull, GeometryError, Incidence, Polytope};
use icgen::opt::lp;
use icgen::testing::{random_halfspaces, random_points, SplitMix64};
use icgen::Tol;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn tol() -> Tol {
    Tol::default()
}

/// Random rows plus the box |x_i| <= 2, so that the polytope is bounded.
fn random_bounded(seed: u64, n: usize, extra: usize) -> Polytope {
    let mut rng = SplitMix64::new(seed);
    let (a, b) = random_halfspaces(&mut rng, n, extra);
    let mut aa = DMatrix::zeros(extra + 2 * n, n);
    let mut bb = DVector::from_element(extra + 2 * n, 2.0);
    aa.rows_mut(0, extra).copy_from(&a);
    bb.rows_mut(0, extra).copy_from(&b);
    for i in 0..n {
        aa[(extra + i, i)] = 1.0;
        aa[(extra + n + i, i)] = -1.0;
    }
    Polytope::try_new(aa, bb, &tol()).unwrap()
}

/// Every point of `a` matches one of `b` within `eps` and vice versa.
fn same_points(a: &[DVector<f64>], b: &[DVector<f64>], eps: f64) -> bool {
    let within = |x: &[DVector<f64>], y: &[DVector<f64>]| {
        x.iter().all(|p| y.iter().any(|q| (p - q).amax() <= eps))
    };
    a.len() == b.len() && within(a, b) && within(b, a)
}

/// All combinations of `k` out of `0..m`.
fn subsets(m: usize, k: usize) -> Vec<Vec<usize>> {
    fn rec(start: usize, m: usize, k: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if cur.len() == k {
            out.push(cur.clone());
            return;
        }
        for i in start..m {
            cur.push(i);
            rec(i + 1, m, k, cur, out);
            cur.pop();
        }
    }
    let mut out = Vec::new();
    rec(0, m, k, &mut Vec::new(), &mut out);
    out
}

/// Brute-force vertices: solve every n-subset of rows, keep feasible points, dedupe.
fn brute_vertices(p: &Polytope) -> Vec<DVector<f64>> {
    let n = p.dim();
    let mut out: Vec<DVector<f64>> = Vec::new();
    for s in subsets(p.n_rows(), n) {
        let a = DMatrix::from_fn(n, n, |i, j| p.a()[(s[i], j)]);
        let b = DVector::from_fn(n, |i, _| p.b()[s[i]]);
        if a.determinant().abs() < 1e-9 {
            continue;
        }
        let Some(x) = a.lu().solve(&b) else { continue };
        if p.max_violation(&x) <= 1e-9 && !out.iter().any(|q| (q - &x).amax() <= 1e-7) {
            out.push(x);
        }
    }
    out
}

fn support(p: &Polytope, d: &DVector<f64>) -> f64 {
    lp::maximize(d, p.a(), p.b(), &tol()).unwrap().objective
}

/// Is `x` in `P ⊕ Q`? Feasibility of `x = p + q`, `p ∈ P`, `q ∈ Q`.
fn in_sum(p: &Polytope, q: &Polytope, x: &DVector<f64>) -> bool {
    let n = p.dim();
    let mut a = DMatrix::zeros(p.n_rows() + q.n_rows(), 2 * n);
    a.view_mut((0, 0), (p.n_rows(), n)).copy_from(p.a());
    a.view_mut((p.n_rows(), n), (q.n_rows(), n))
        .copy_from(q.a());
    let mut b = DVector::zeros(p.n_rows() + q.n_rows());
    b.rows_mut(0, p.n_rows()).copy_from(p.b());
    b.rows_mut(p.n_rows(), q.n_rows()).copy_from(q.b());
    let mut e = DMatrix::zeros(n, 2 * n);
    for i in 0..n {
        e[(i, i)] = 1.0;
        e[(i, n + i)] = 1.0;
    }
    lp::minimize_eq(&DVector::zeros(2 * n), &a, &b, &e, x, &tol()).is_ok()
}

/// Barycentric coordinates of `x` in the simplex with vertices `v`.
fn barycentric(v: &[&DVector<f64>], x: &DVector<f64>) -> DVector<f64> {
    let n = x.len();
    let m = DMatrix::from_fn(n, n, |i, j| v[j + 1][i] - v[0][i]);
    let l = m.lu().solve(&(x - v[0])).unwrap();
    let mut out = DVector::zeros(n + 1);
    out[0] = 1.0 - l.sum();
    out.rows_mut(1, n).copy_from(&l);
    out
}

/// The cross-polytope {x : Σ|x_i| <= 1} in H-form (2^n rows, 2^(n-1) at every vertex).
fn cross_polytope(n: usize) -> Polytope {
    let m = 1 << n;
    let a = DMatrix::from_fn(m, n, |r, c| if r >> c & 1 == 1 { -1.0 } else { 1.0 });
    Polytope::try_new(a, DVector::from_element(m, 1.0), &tol()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn vertices_match_brute_force(seed in any::<u64>(), n in 2usize..=6, extra in 2usize..=4) {
        let p = random_bounded(seed, n, extra);
        let v = p.vertices(&tol()).unwrap();
        let brute = brute_vertices(&p);
        prop_assert!(same_points(&v, &brute, 1e-7), "{} vs {} vertices", v.len(), brute.len());
        // Canonical order: sorted lexicographically.
        for w in v.windows(2) {
            prop_assert!(w[0].iter().zip(w[1].iter()).find(|(a, b)| (*a - *b).abs() > 1e-8)
                .is_none_or(|(a, b)| a < b));
        }
    }

    #[test]
    fn h_to_v_to_h_round_trip(seed in any::<u64>(), n in 2usize..=5, extra in 4usize..=12) {
        let p = random_bounded(seed, n, extra);
        let v = p.vertices(&tol()).unwrap();
        let h = convex_hull(&v, &tol()).unwrap();
        let back = h.vertices(&tol()).unwrap();
        prop_assert!(same_points(&v, &back, 1e-7));
        // Every hull row is one of the input rows (the input may have redundant ones).
        for (a, b) in h.rows() {
            prop_assert!((a.norm() - 1.0).abs() < 1e-12);
            prop_assert!(p.rows().iter().any(|(pa, pb)| (pa - &a).amax() < 1e-7 && (pb - b).abs() < 1e-7));
        }
    }

    #[test]
    fn hull_of_random_points(seed in any::<u64>(), n in 2usize..=5, k in 6usize..=20) {
        let mut rng = SplitMix64::new(seed);
        let pts = random_points(&mut rng, n, if n == 5 { k.min(12) } else { k } + n);
        let h = convex_hull(&pts, &tol()).unwrap();
        for p in &pts {
            prop_assert!(h.contains_point(p, &tol()));
        }
        // Vertices of the hull are input points, so the hull is exactly conv(points).
        let v = h.vertices(&tol()).unwrap();
        for x in &v {
            prop_assert!(pts.iter().any(|p| (p - x).amax() < 1e-7));
        }
        // Each facet carries at least n points, and the rows are minimal (no duplicates).
        for (i, (a, b)) in h.rows().iter().enumerate() {
            let on = pts.iter().filter(|p| (a.dot(p) - b).abs() < 1e-7).count();
            prop_assert!(on >= n);
            for (a2, b2) in h.rows().iter().skip(i + 1) {
                prop_assert!((a - a2).amax() > 1e-7 || (b - b2).abs() > 1e-7);
            }
        }
    }

    #[test]
    fn minkowski_sum_support_and_membership(seed in any::<u64>(), n in 2usize..=3) {
        let p = random_bounded(seed, n, 3);
        let q = random_bounded(seed ^ 0x5555, n, 2).scale(0.5).unwrap();
        let s = p.minkowski_sum(&q, &tol()).unwrap();
        let mut rng = SplitMix64::new(seed.wrapping_add(1));
        for _ in 0..4 {
            let d = rng.unit_vector(n);
            let lhs = support(&s, &d);
            let rhs = support(&p, &d) + support(&q, &d);
            prop_assert!((lhs - rhs).abs() < 1e-6, "{lhs} vs {rhs}");
        }
        for x in random_points(&mut rng, n, 6) {
            let x = x * 3.0;
            let margin = s.max_violation(&x);
            if margin.abs() > 1e-6 {
                prop_assert_eq!(margin < 0.0, in_sum(&p, &q, &x));
            }
        }
    }

    #[test]
    fn volume_against_monte_carlo(seed in any::<u64>(), n in 2usize..=4) {
        let p = random_bounded(seed, n, n + 4);
        let vol = p.volume(&tol()).unwrap();
        let mut rng = SplitMix64::new(seed ^ 0xabc);
        let samples = 4000;
        let hits = (0..samples)
            .filter(|_| {
                let x = DVector::from_fn(n, |_, _| rng.range(-2.0, 2.0));
                p.contains_point(&x, &tol())
            })
            .count();
        let box_vol = 4f64.powi(n as i32);
        let frac = hits as f64 / samples as f64;
        let sigma = (frac * (1.0 - frac) / samples as f64).sqrt().max(1.0 / samples as f64);
        prop_assert!((vol / box_vol - frac).abs() <= 5.0 * sigma, "{vol} vs {}", frac * box_vol);
    }

    #[test]
    fn triangulation_is_a_partition(seed in any::<u64>(), n in 2usize..=4) {
        let p = random_bounded(seed, n, n + 3);
        let inc = p.incidence(&tol()).unwrap();
        let t = inc.triangulate();
        let verts = p.vertices(&tol()).unwrap();
        prop_assert!(same_points(&t.points, &verts, 1e-9));
        let vols = t.simplex_volumes();
        prop_assert!(vols.iter().all(|&v| v > 1e-12));
        prop_assert!((vols.iter().sum::<f64>() - p.volume(&tol()).unwrap()).abs() < 1e-9);
        // No overlap: the centroid of each simplex is interior to no other simplex, and
        // random points of P lie in exactly one simplex interior (or on shared faces).
        let simplex = |s: &Vec<usize>| s.iter().map(|&i| &t.points[i]).collect::<Vec<_>>();
        let mut rng = SplitMix64::new(seed ^ 0x77);
        let mut probes: Vec<DVector<f64>> = t.simplices.iter().map(|s| {
            simplex(s).iter().fold(DVector::zeros(n), |a, v| a + *v) / (n + 1) as f64
        }).collect();
        probes.extend(random_points(&mut rng, n, 20).into_iter().map(|x| x * 2.0).filter(|x| p.contains_point(x, &tol())));
        for x in &probes {
            let bary: Vec<DVector<f64>> = t.simplices.iter().map(|s| barycentric(&simplex(s), x)).collect();
            let interior = bary.iter().filter(|l| l.min() > 1e-9).count();
            let closed = bary.iter().filter(|l| l.min() > -1e-9).count();
            prop_assert!(interior <= 1 && closed >= 1);
        }
        // Coning the facet triangulations to an interior point gives the volume too.
        let c = verts.iter().fold(DVector::zeros(n), |a, v| a + v) / verts.len() as f64;
        let mut total = 0.0;
        for j in 0..inc.facets.len() {
            let ft = inc.triangulate_facet(j).unwrap();
            for s in &ft.simplices {
                prop_assert_eq!(s.len(), n);
                prop_assert!(s.iter().all(|i| inc.facet_vertices[j].contains(i)));
                let mut vs: Vec<&DVector<f64>> = vec![&c];
                vs.extend(s.iter().map(|&i| &ft.points[i]));
                let m = DMatrix::from_fn(n, n, |r, k| vs[k + 1][r] - vs[0][r]);
                total += m.determinant().abs() / (1..=n).product::<usize>() as f64;
            }
        }
        prop_assert!((total - vols.iter().sum::<f64>()).abs() < 1e-9);
    }
}

#[test]
fn box_and_simplex_volumes_are_exact() {
    let tol = tol();
    for n in 2..=5 {
        let lo: Vec<f64> = (0..n).map(|i| -(i as f64) * 0.5).collect();
        let hi: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let b = Polytope::from_box(&lo, &hi).unwrap();
        let exact: f64 = (0..n).map(|i| hi[i] - lo[i]).product();
        assert!((b.volume(&tol).unwrap() - exact).abs() < 1e-9 * exact);
        // Simplex conv(0, s_i e_i): volume Π s_i / n!.
        let mut pts = vec![DVector::zeros(n)];
        for i in 0..n {
            let mut e = DVector::zeros(n);
            e[i] = 1.0 + i as f64;
            pts.push(e);
        }
        let s = convex_hull(&pts, &tol).unwrap();
        assert_eq!(s.n_rows(), n + 1);
        let exact: f64 = (0..n).map(|i| 1.0 + i as f64).product::<f64>()
            / (1..=n).map(|k| k as f64).product::<f64>();
        assert!((s.volume(&tol).unwrap() - exact).abs() < 1e-9);
        assert_eq!(s.triangulate(&tol).unwrap().simplices.len(), 1);
    }
}

#[test]
fn cube_is_highly_degenerate_but_exact() {
    let tol = tol();
    for n in 2..=6 {
        let cube = Polytope::from_box(&vec![0.0; n], &vec![1.0; n]).unwrap();
        let v = cube.vertices(&tol).unwrap();
        assert_eq!(v.len(), 1 << n);
        let h = convex_hull(&v, &tol).unwrap();
        let c = cube.canonical_order();
        assert_eq!(h.n_rows(), c.n_rows());
        assert!((h.a() - c.a()).amax() < 1e-12 && (h.b() - c.b()).amax() < 1e-12);
        let t = cube.triangulate(&tol).unwrap();
        // Pulling triangulations of the n-cube use n! simplices of volume 1/n!.
        let fact: usize = (1..=n).product();
        assert_eq!(t.simplices.len(), fact);
    }
}

#[test]
fn cross_polytope_has_degenerate_vertices() {
    let tol = tol();
    for n in 2..=6 {
        let c = cross_polytope(n);
        let v = c.vertices(&tol).unwrap();
        assert_eq!(v.len(), 2 * n);
        let fact: f64 = (1..=n).map(|k| k as f64).product();
        assert!((c.volume(&tol).unwrap() - 2f64.powi(n as i32) / fact).abs() < 1e-9);
        assert_eq!(convex_hull(&v, &tol).unwrap().n_rows(), 1 << n);
    }
}

#[test]
fn duplicate_redundant_and_near_parallel_rows() {
    let tol = tol();
    let p = random_bounded(3, 3, 8);
    let v = p.vertices(&tol).unwrap();
    let mut rows = p.rows();
    // Duplicates, a redundant row, and a near-parallel copy of every row.
    rows.extend(p.rows());
    rows.push((DVector::from_vec(vec![1.0, 0.0, 0.0]), 10.0));
    for (a, b) in p.rows() {
        let mut a2 = a.clone();
        a2[0] += 1e-13;
        rows.push((a2.clone() / a2.norm(), b + 1e-13));
    }
    let a = DMatrix::from_fn(rows.len(), 3, |i, j| rows[i].0[j]);
    let b = DVector::from_fn(rows.len(), |i, _| rows[i].1);
    let q = Polytope::try_new(a, b, &tol).unwrap();
    let w = q.vertices(&tol).unwrap();
    assert!(same_points(&v, &w, 1e-8), "{} vs {}", v.len(), w.len());
}

#[test]
fn square_embedded_in_three_dimensions() {
    let tol = tol();
    // 0 <= x, y <= 1, z = 0.5 as a pair of inequalities.
    let a = DMatrix::from_row_slice(
        6,
        3,
        &[
            1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
            -1.0,
        ],
    );
    let b = DVector::from_vec(vec![1.0, 0.0, 1.0, 0.0, 0.5, -0.5]);
    let p = Polytope::try_new(a, b, &tol).unwrap();
    let v = p.vertices(&tol).unwrap();
    assert_eq!(v.len(), 4);
    assert!(v.iter().all(|x| (x[2] - 0.5).abs() < 1e-12));
    assert_eq!(p.volume(&tol).unwrap(), 0.0);
    let h = convex_hull(&v, &tol).unwrap();
    assert_eq!(h.n_rows(), 6);
    assert!(same_points(&h.vertices(&tol).unwrap(), &v, 1e-9));
    // A segment and a point.
    let seg = convex_hull(&v[..2], &tol).unwrap();
    assert_eq!(seg.n_rows(), 6);
    assert!(same_points(&seg.vertices(&tol).unwrap(), &v[..2], 1e-9));
    let pt = convex_hull(&v[..1], &tol).unwrap();
    assert!(same_points(&pt.vertices(&tol).unwrap(), &v[..1], 1e-9));
    assert!(matches!(
        Incidence::of_points(&v, &tol),
        Err(GeometryError::NotFullDimensional(_))
    ));
}

#[test]
fn unbounded_and_empty_are_detected() {
    let tol = tol();
    let p = random_bounded(5, 3, 4);
    // Drop the box rows that bound x_1 from above: a half-open prism, or keep only
    // rows with a_1 <= 0, which leaves the +x_1 direction free.
    let rows: Vec<_> = p.rows().into_iter().filter(|(a, _)| a[0] <= 0.0).collect();
    let a = DMatrix::from_fn(rows.len(), 3, |i, j| rows[i].0[j]);
    let b = DVector::from_fn(rows.len(), |i, _| rows[i].1);
    let u = Polytope::try_new(a, b, &tol).unwrap();
    assert!(matches!(u.vertices(&tol), Err(GeometryError::Unbounded(_))));
    assert!(matches!(u.volume(&tol), Err(GeometryError::Unbounded(_))));
    // x_1 <= -1 and x_1 >= 1 inside the box.
    let mut rows = p.rows();
    rows.push((DVector::from_vec(vec![1.0, 0.0, 0.0]), -1.0));
    rows.push((DVector::from_vec(vec![-1.0, 0.0, 0.0]), -1.0));
    let a = DMatrix::from_fn(rows.len(), 3, |i, j| rows[i].0[j]);
    let b = DVector::from_fn(rows.len(), |i, _| rows[i].1);
    let e = Polytope::try_new(a, b, &tol).unwrap();
    assert!(matches!(e.vertices(&tol), Err(GeometryError::Empty(_))));
    assert_eq!(e.volume(&tol).unwrap(), 0.0);
    assert!(matches!(
        Polytope::canonical_empty(2).vertices(&tol),
        Err(GeometryError::Empty(_))
    ));
    assert!(matches!(
        convex_hull(&[], &tol),
        Err(GeometryError::Empty(_))
    ));
}

/// A case that once produced a flat simplex (sliver facets in the incidence).
#[test]
fn triangulation_regression_seed() {
    let tol = tol();
    let p = random_bounded(5_094_049_522_497_275_452, 3, 6);
    let t = p.triangulate(&tol).unwrap();
    assert!(t.simplex_volumes().iter().all(|&v| v > 1e-12));
}
