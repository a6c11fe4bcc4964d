//! Row-level polytope operations (redundancy, Chebyshev ball, emptiness, boundedness,
//! support, Pontryagin difference, projection, containment) against hand-checkable cases,
//! the book's Example 2.1, and LP-based oracles on random polytopes in 2–6 dimensions.

use icgen::geometry::{GeometryError, Location, Polytope};
use icgen::testing::{random_halfspaces, SplitMix64};
use icgen::Tol;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};
use proptest::prelude::*;

fn tol() -> Tol {
    Tol::default()
}

fn unit_box(n: usize) -> Polytope {
    Polytope::from_box(&vec![-1.0; n], &vec![1.0; n]).unwrap()
}

/// Asserts that two row sets agree as sets of rows to `digits` decimals (the book prints 4).
fn assert_rows_match(p: &Polytope, expected_a: &[[f64; 2]], expected_b: &[f64], eps: f64) {
    assert_eq!(p.n_rows(), expected_a.len(), "row count: got {p:?}");
    let mut used = vec![false; p.n_rows()];
    for (ea, eb) in expected_a.iter().zip(expected_b) {
        let hit = (0..p.n_rows()).find(|&i| {
            !used[i]
                && (p.a()[(i, 0)] - ea[0]).abs() < eps
                && (p.a()[(i, 1)] - ea[1]).abs() < eps
                && (p.b()[i] - eb).abs() < eps
        });
        match hit {
            Some(i) => used[i] = true,
            None => panic!("row {ea:?} <= {eb} not found in {p:?}"),
        }
    }
}

#[test]
fn normalises_rows_and_drops_trivial_ones() {
    let p = Polytope::try_new(
        dmatrix![2.0, 0.0; 0.0, 0.0; 0.0, -4.0],
        dvector![4.0, 1.0, 2.0],
        &tol(),
    )
    .unwrap();
    assert_eq!(p.n_rows(), 2);
    assert_eq!(p.row(0), (dvector![1.0, 0.0], 2.0));
    assert_eq!(p.row(1), (dvector![0.0, -1.0], 0.5));
    let empty = Polytope::try_new(dmatrix![0.0, 0.0], dvector![-1.0], &tol()).unwrap();
    assert!(empty.is_empty(&tol()).unwrap());
}

#[test]
fn rejects_bad_data() {
    assert!(matches!(
        Polytope::try_new(dmatrix![1.0, f64::NAN], dvector![1.0], &tol()),
        Err(GeometryError::NonFinite(_))
    ));
    assert!(matches!(
        Polytope::try_new(dmatrix![1.0, 0.0], dvector![1.0, 2.0], &tol()),
        Err(GeometryError::DimensionMismatch(_))
    ));
    assert!(Polytope::from_box(&[0.0, 1.0], &[1.0]).is_err());
    assert!(Polytope::from_box(&[f64::NEG_INFINITY], &[1.0]).is_err());
}

#[test]
fn locate_points() {
    let b = unit_box(2);
    assert_eq!(b.locate(&dvector![0.0, 0.0], &tol()), Location::Inside);
    assert_eq!(b.locate(&dvector![1.0, 0.3], &tol()), Location::Boundary);
    assert_eq!(b.locate(&dvector![1.1, 0.0], &tol()), Location::Outside);
}

#[test]
fn minimal_removes_duplicates_near_parallel_and_redundant_rows() {
    let t = tol();
    let a = dmatrix![
        1.0, 0.0;
        1.0, 0.0;          // exact duplicate
        2.0, 1e-12;        // near-parallel duplicate (scaled)
        0.0, 1.0;
        -1.0, 0.0;
        0.0, -1.0;
        1.0, 1.0;          // redundant: x + y <= 3 inside the unit box
        1.0, 0.0           // looser duplicate
    ];
    let b = dvector![1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 3.0, 5.0];
    let p = Polytope::try_new(a, b, &t).unwrap().minimal(&t).unwrap();
    assert_eq!(p.n_rows(), 4);
    assert!(p.set_eq(&unit_box(2), &t).unwrap());
    // Canonical order is deterministic and equal sets give equal rows.
    let q = unit_box(2).minimal(&t).unwrap();
    assert_eq!(p.n_rows(), q.n_rows());
    for i in 0..4 {
        assert!((p.a().row(i) - q.a().row(i)).amax() < 1e-9);
        assert!((p.b()[i] - q.b()[i]).abs() < 1e-9);
    }
}

#[test]
fn minimal_keeps_both_sides_of_a_lower_dimensional_set() {
    let t = tol();
    // The segment {0 <= x <= 1, y = 0} written with y <= 0, -y <= 0 and a duplicate.
    let a = dmatrix![1.0, 0.0; -1.0, 0.0; 0.0, 1.0; 0.0, -1.0; 0.0, 1.0];
    let b = dvector![1.0, 0.0, 0.0, 0.0, 0.0];
    let p = Polytope::try_new(a, b, &t).unwrap();
    let m = p.minimal(&t).unwrap();
    assert_eq!(m.n_rows(), 4);
    assert!(!m.is_full_dimensional(&t).unwrap());
    assert!(!m.is_empty(&t).unwrap());
}

#[test]
fn empty_and_unbounded_sets_are_detected() {
    let t = tol();
    let empty = Polytope::try_new(dmatrix![1.0, 0.0; -1.0, 0.0], dvector![-1.0, 0.5], &t).unwrap();
    assert!(empty.is_empty(&t).unwrap());
    assert_eq!(empty.minimal(&t).unwrap(), Polytope::canonical_empty(2));
    let strip = Polytope::try_new(dmatrix![1.0, 0.0; -1.0, 0.0], dvector![1.0, 1.0], &t).unwrap();
    assert!(!strip.is_bounded(&t).unwrap());
    let d = strip.recession_direction(&t).unwrap().unwrap();
    assert!(d[0].abs() < 1e-9 && (d[1].abs() - 1.0).abs() < 1e-9);
    assert!(matches!(
        strip.support(&dvector![0.0, 1.0], &t),
        Err(GeometryError::Unbounded(_))
    ));
    let cone = Polytope::try_new(
        dmatrix![-1.0, 0.0; 0.0, -1.0; -1.0, -1.0],
        dvector![0.0, 0.0, 1.0],
        &t,
    )
    .unwrap();
    assert!(!cone.is_bounded(&t).unwrap());
    assert!(unit_box(3).is_bounded(&t).unwrap());
    let triangle = Polytope::try_new(
        dmatrix![-1.0, 0.0; 0.0, -1.0; 1.0, 1.0],
        dvector![0.0, 0.0, 1.0],
        &t,
    )
    .unwrap();
    assert!(triangle.is_bounded(&t).unwrap());
    assert!(matches!(
        Polytope::universe(2).chebyshev_ball(&t),
        Err(GeometryError::Unbounded(_))
    ));
}

#[test]
fn chebyshev_ball_of_a_rectangle_and_a_triangle() {
    let t = tol();
    let r = Polytope::from_box(&[-1.0, -2.0], &[3.0, 2.0]).unwrap();
    let ball = r.chebyshev_ball(&t).unwrap();
    assert!((ball.radius - 2.0).abs() < 1e-7);
    assert!(ball.center[1].abs() < 1e-7);
    // Right triangle with legs 1: inradius (2 - sqrt 2)/2.
    let tri = Polytope::try_new(
        dmatrix![-1.0, 0.0; 0.0, -1.0; 1.0, 1.0],
        dvector![0.0, 0.0, 1.0],
        &t,
    )
    .unwrap();
    let ball = tri.chebyshev_ball(&t).unwrap();
    let r = (2.0 - 2f64.sqrt()) / 2.0;
    assert!((ball.radius - r).abs() < 1e-7);
    assert!((ball.center[0] - r).abs() < 1e-6 && (ball.center[1] - r).abs() < 1e-6);
}

#[test]
fn support_pontryagin_and_scaling_on_boxes() {
    let t = tol();
    let p = Polytope::from_box(&[-3.0, -3.0], &[3.0, 3.0]).unwrap();
    let (h, _) = p.support(&dvector![1.0, 1.0], &t).unwrap();
    assert!((h - 6.0).abs() < 1e-7);
    let w = Polytope::from_box(&[-0.2, -0.5], &[0.2, 0.5]).unwrap();
    let d = p.pontryagin_difference(&w, &t).unwrap();
    let expected = Polytope::from_box(&[-2.8, -2.5], &[2.8, 2.5]).unwrap();
    assert!(d.set_eq(&expected, &t).unwrap());
    // A difference that is empty.
    let big = Polytope::from_box(&[-4.0, -4.0], &[4.0, 4.0]).unwrap();
    assert!(p
        .pontryagin_difference(&big, &t)
        .unwrap()
        .is_empty(&t)
        .unwrap());
    assert!(p
        .scale(0.5)
        .unwrap()
        .set_eq(&Polytope::from_box(&[-1.5, -1.5], &[1.5, 1.5]).unwrap(), &t)
        .unwrap());
    let shifted = unit_box(2).translate(&dvector![1.0, 0.0]).unwrap();
    assert!(shifted
        .set_eq(&Polytope::from_box(&[0.0, -1.0], &[2.0, 1.0]).unwrap(), &t)
        .unwrap());
}

#[test]
fn containment() {
    let t = tol();
    let small = unit_box(3);
    let big = Polytope::from_box(&[-2.0; 3], &[2.0; 3]).unwrap();
    assert!(small.is_subset_of(&big, &t).unwrap());
    assert!(!big.is_subset_of(&small, &t).unwrap());
    assert!(small.set_eq(&small.minimal(&t).unwrap(), &t).unwrap());
    let strip = Polytope::try_new(
        dmatrix![1.0, 0.0, 0.0; -1.0, 0.0, 0.0],
        dvector![1.0, 1.0],
        &t,
    )
    .unwrap();
    assert!(!strip.is_subset_of(&big, &t).unwrap());
    assert!(Polytope::canonical_empty(3)
        .is_subset_of(&small, &t)
        .unwrap());
}

#[test]
fn projection_of_a_rotated_cube_and_a_simplex() {
    let t = tol();
    // Simplex {x >= 0, x1 + x2 + x3 <= 1} projects onto (x1, x2) as a triangle.
    let s = Polytope::try_new(
        dmatrix![-1.0, 0.0, 0.0; 0.0, -1.0, 0.0; 0.0, 0.0, -1.0; 1.0, 1.0, 1.0],
        dvector![0.0, 0.0, 0.0, 1.0],
        &t,
    )
    .unwrap();
    let p = s.project(&[0, 1], &t).unwrap();
    let tri = Polytope::try_new(
        dmatrix![-1.0, 0.0; 0.0, -1.0; 1.0, 1.0],
        dvector![0.0, 0.0, 1.0],
        &t,
    )
    .unwrap();
    assert_eq!(p.n_rows(), 3);
    assert!(p.set_eq(&tri, &t).unwrap());
    // Keeping coordinates in another order permutes them.
    let q = s.project(&[2, 0], &t).unwrap();
    assert!(q.set_eq(&tri, &t).unwrap());
    // Projection of an unbounded set stays unbounded.
    let slab = Polytope::try_new(
        dmatrix![0.0, 1.0, 1.0; 0.0, -1.0, -1.0],
        dvector![1.0, 1.0],
        &t,
    )
    .unwrap();
    assert!(!slab.project(&[0, 1], &t).unwrap().is_bounded(&t).unwrap());
    assert!(s.project(&[3], &t).is_err());
    assert!(s.project(&[0, 0], &t).is_err());
}

/// The cross-polytope `{Σ|x_i| <= 1}` is as degenerate as a polytope gets: each of its
/// 2n vertices lies on 2^(n-1) facets. Eliminating 2 or 3 coordinates (after a rotation,
/// so no row is parallel to an axis) has to give the hull of the projected vertices;
/// a Fourier–Motzkin pruning rule that counts the rows a combination comes from
/// (Chernikov's) would drop facets here, the rank test must not.
#[test]
fn projection_of_a_rotated_cross_polytope() {
    let t = tol();
    for n in [4usize, 5] {
        let mut rng = SplitMix64::new(n as u64);
        let m = DMatrix::from_fn(n, n, |_, _| rng.range(-0.5, 0.5));
        let rot = m.qr().q();
        let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
        for signs in 0..1usize << n {
            let s = DVector::from_fn(n, |i, _| if signs >> i & 1 == 1 { 1.0 } else { -1.0 });
            // {x : s·(Rᵀ x) <= 1} is the cross-polytope rotated by R.
            rows.push((&rot * s, 1.0));
        }
        let a = DMatrix::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
        let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        let p = Polytope::try_new(a, b, &t).unwrap();
        for k in [2usize, 3] {
            let keep: Vec<usize> = (0..n - k).collect();
            let q = p.project(&keep, &t).unwrap();
            let projected: Vec<DVector<f64>> = (0..n)
                .flat_map(|i| {
                    let v = rot.column(i).rows(0, n - k).into_owned();
                    [v.clone(), -v]
                })
                .collect();
            let hull = icgen::geometry::convex_hull(&projected, &t).unwrap();
            assert!(
                hull.set_eq(&q, &t).unwrap(),
                "n = {n}, k = {k}: projection differs from the hull"
            );
            assert_eq!(q.n_rows(), hull.n_rows(), "n = {n}, k = {k}");
        }
    }
}

#[test]
fn invertible_affine_image_and_preimage() {
    let t = tol();
    let m = dmatrix![2.0, 1.0; 0.0, 1.0];
    let shift = dvector![1.0, -1.0];
    let img = unit_box(2).affine_image(&m, &shift, &t).unwrap();
    // The preimage of the image is the original set.
    let back = img.preimage(&m, &shift, &t).unwrap();
    assert!(back.set_eq(&unit_box(2), &t).unwrap());
    for (x, y) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
        let v = &m * dvector![x, y] + &shift;
        assert_eq!(img.locate(&v, &t), Location::Boundary);
    }
}

/// Example 2.1 of the book (with |u| <= 1, see the foundation issue): X_c reduces to the
/// 4 printed normalised rows, and its one-step pre-image has the 8 printed rows.
#[test]
fn book_example_2_1() {
    let t = tol();
    let a1 = dmatrix![1.1, 1.0; 0.0, 1.0];
    let a2 = dmatrix![0.6, 1.0; 0.0, 1.0];
    let b = dmatrix![0.0; 1.0];
    let k = dmatrix![-0.3856, -1.0024];
    let x = Polytope::from_box(&[-3.0, -3.0], &[3.0, 3.0]).unwrap();
    let u = Polytope::from_box(&[-1.0], &[1.0]).unwrap();
    let w = Polytope::from_box(&[-0.2, -0.2], &[0.2, 0.2]).unwrap();
    let xu = u.preimage(&k, &dvector![0.0], &t).unwrap();
    let xc = x.intersect(&xu).unwrap().minimal(&t).unwrap();
    assert_rows_match(
        &xc,
        &[
            [1.0, 0.0],
            [-1.0, 0.0],
            [-0.3590, -0.9333],
            [0.3590, 0.9333],
        ],
        &[3.0, 3.0, 0.9311, 0.9311],
        5e-5,
    );
    let zero = DVector::zeros(2);
    let mut pre = xc.clone();
    for ai in [&a1, &a2] {
        let ac: DMatrix<f64> = ai + &b * &k;
        let tightened = xc.pontryagin_difference(&w, &t).unwrap();
        pre = pre
            .intersect(&tightened.preimage(&ac, &zero, &t).unwrap())
            .unwrap();
    }
    let pre = pre.minimal(&t).unwrap();
    assert_rows_match(
        &pre,
        &[
            [1.0, 0.0],
            [-1.0, 0.0],
            [-0.3590, -0.9333],
            [0.3590, 0.9333],
            [0.7399, 0.6727],
            [-0.7399, -0.6727],
            [0.3753, -0.9269],
            [-0.3753, 0.9269],
        ],
        &[3.0, 3.0, 0.9311, 0.9311, 1.8835, 1.8835, 1.7474, 1.7474],
        5e-5,
    );
}

// ---------------------------------------------------------------------------------------
// Random polytopes against LP oracles.

fn random_polytope(seed: u64, n: usize, m: usize) -> Polytope {
    let mut rng = SplitMix64::new(seed);
    let (a, b) = random_halfspaces(&mut rng, n, m);
    Polytope::try_new(a, b, &tol()).unwrap()
}

fn directions(seed: u64, n: usize, k: usize) -> Vec<DVector<f64>> {
    let mut rng = SplitMix64::new(seed ^ 0xD1B5_4A32_D192_ED03);
    (0..k).map(|_| rng.unit_vector(n)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Redundancy removal preserves the set (support functions agree), every removed row
    /// is implied by the kept ones, and every kept row is irredundant.
    #[test]
    fn minimal_preserves_the_set(seed in any::<u64>(), n in 2usize..=6, extra in 0usize..20) {
        let t = tol();
        let p = random_polytope(seed, n, 4 * n + extra);
        prop_assume!(p.is_bounded(&t).unwrap());
        let m = p.minimal(&t).unwrap();
        prop_assert!(m.n_rows() <= p.n_rows());
        for d in directions(seed, n, 20) {
            let (h1, _) = p.support(&d, &t).unwrap();
            let (h2, _) = m.support(&d, &t).unwrap();
            prop_assert!((h1 - h2).abs() < 1e-6, "support differs: {h1} vs {h2}");
        }
        for i in 0..m.n_rows() {
            prop_assert!(!m.is_row_redundant(i, &t).unwrap(), "kept row {i} is redundant");
        }
        for i in 0..p.n_rows() {
            let (ai, bi) = p.row(i);
            let (h, _) = m.support(&ai, &t).unwrap();
            prop_assert!(h <= bi + 1e-6, "row {i} of the input is violated by the minimal set");
        }
    }

    /// Fourier–Motzkin projection has the support function of the original set in every
    /// direction of the kept subspace, each of its rows is tight, and it equals the hull
    /// of the projected vertices.
    #[test]
    fn projection_matches_support_function(seed in any::<u64>(), n in 3usize..=5, k in 1usize..=2) {
        let t = tol();
        let p = random_polytope(seed, n, 3 * n + 2);
        prop_assume!(p.is_bounded(&t).unwrap());
        let keep: Vec<usize> = (0..n - k).collect();
        let q = p.project(&keep, &t).unwrap();
        prop_assert_eq!(q.dim(), n - k);
        let embed = |d: &DVector<f64>| {
            let mut e = DVector::zeros(n);
            e.rows_mut(0, n - k).copy_from(d);
            e
        };
        for d in directions(seed, n - k, 16) {
            let (h1, _) = q.support(&d, &t).unwrap();
            let (h2, _) = p.support(&embed(&d), &t).unwrap();
            prop_assert!((h1 - h2).abs() < 1e-6, "support differs: {h1} vs {h2}");
        }
        for i in 0..q.n_rows() {
            let (ai, bi) = q.row(i);
            let (h, _) = p.support(&embed(&ai), &t).unwrap();
            prop_assert!((h - bi).abs() < 1e-6, "row {i} is not tight");
        }
        // Second oracle: the hull of the projected vertices is the same set.
        let projected: Vec<DVector<f64>> = p
            .vertices(&t)
            .unwrap()
            .iter()
            .map(|v| v.rows(0, n - k).into_owned())
            .collect();
        let hull = icgen::geometry::convex_hull(&projected, &t).unwrap();
        let loose = Tol::builder().containment(1e-6).build().unwrap();
        let same = hull.set_eq(&q, &loose).unwrap();
        prop_assert!(same, "the hull of the projected vertices differs");
    }

    /// Pontryagin difference by its definition: sampled points of P ⊖ Q stay in P when
    /// shifted by every vertex of the box Q, and points just outside it do not.
    #[test]
    fn pontryagin_difference_by_definition(seed in any::<u64>(), n in 2usize..=4) {
        let t = tol();
        let p = random_polytope(seed, n, 4 * n + 4);
        prop_assume!(p.is_bounded(&t).unwrap());
        let mut rng = SplitMix64::new(seed.wrapping_add(7));
        let half: Vec<f64> = (0..n).map(|_| rng.range(0.01, 0.15)).collect();
        let q = Polytope::from_box(&half.iter().map(|h| -h).collect::<Vec<_>>(), &half).unwrap();
        let corners: Vec<DVector<f64>> = (0..1usize << n)
            .map(|mask| DVector::from_fn(n, |i, _| if mask >> i & 1 == 1 { half[i] } else { -half[i] }))
            .collect();
        let d = p.pontryagin_difference(&q, &t).unwrap();
        prop_assume!(!d.is_empty(&t).unwrap());
        for _ in 0..200 {
            let x = DVector::from_fn(n, |_, _| rng.range(-1.6, 1.6));
            let shifted_inside = corners.iter().all(|c| p.max_violation(&(&x + c)) <= 1e-9);
            let v = d.max_violation(&x);
            if v <= -1e-9 {
                prop_assert!(shifted_inside, "point of P ⊖ Q leaves P when shifted");
            } else if v >= 1e-9 {
                prop_assert!(!shifted_inside, "point outside P ⊖ Q stays in P for every shift");
            }
        }
    }
}
