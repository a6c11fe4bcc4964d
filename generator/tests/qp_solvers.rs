//! The dual active-set QP solver: hand-checkable cases (a box, an interior optimum, an
//! equality, infeasible programs, a degenerate vertex, duplicate rows, bad data), and
//! random strictly convex QPs against Clarabel's interior-point method, the KKT
//! conditions, and warm starts.

use icgen::opt::lp;
use icgen::opt::qp::{self, QpSolution, QuadraticProgram};
use icgen::opt::SolverError;
use icgen::testing::SplitMix64;
use icgen::Tol;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};
use proptest::prelude::*;

/// `½|z - target|²` over the rows `g z <= w`.
fn distance_qp(target: DVector<f64>, g: DMatrix<f64>, w: DVector<f64>) -> QuadraticProgram {
    let n = target.len();
    QuadraticProgram::new(DMatrix::identity(n, n), -target, g, w)
}

fn unit_box(n: usize) -> (DMatrix<f64>, DVector<f64>) {
    let mut g = DMatrix::zeros(2 * n, n);
    for i in 0..n {
        g[(i, i)] = 1.0;
        g[(n + i, i)] = -1.0;
    }
    (g, DVector::from_element(2 * n, 1.0))
}

/// The largest violation of the KKT conditions of `s` for `p`: stationarity, primal
/// feasibility, complementarity, dual sign; each relative to the data's size.
fn kkt_residual(p: &QuadraticProgram, s: &QpSolution) -> f64 {
    let scale = 1.0 + p.h.amax() * s.z.amax() + p.f.amax();
    let grad = &p.h * &s.z + &p.f + p.g.transpose() * &s.duals + p.e.transpose() * &s.eq_duals;
    let mut worst = grad.amax() / scale;
    let slack = &p.w - &p.g * &s.z;
    for i in 0..p.w.len() {
        let norm = p.g.row(i).norm().max(1e-300);
        worst = worst.max(-slack[i] / norm);
        worst = worst.max((s.duals[i] * slack[i]).abs() / scale);
        worst = worst.max(-s.duals[i]);
    }
    if p.e.nrows() > 0 {
        worst = worst.max((&p.e * &s.z - &p.e_rhs).amax());
    }
    worst
}

#[test]
fn box_constrained_2d() {
    let (g, w) = unit_box(2);
    let p = distance_qp(dvector![2.0, 0.5], g, w);
    let s = qp::solve(&p, &Tol::default()).unwrap();
    assert!((&s.z - dvector![1.0, 0.5]).amax() < 1e-14);
    assert_eq!(s.active, vec![0]);
    assert!((&s.duals - dvector![1.0, 0.0, 0.0, 0.0]).amax() < 1e-14);
    // ½|z|² - target·z = 0.625 - 2.25.
    assert!((s.objective + 1.625).abs() < 1e-14);
    assert_eq!(s.iterations, 1);
    // Both coordinates clipped: the corner (1, -1).
    let (g, w) = unit_box(2);
    let s = qp::solve(&distance_qp(dvector![3.0, -2.0], g, w), &Tol::default()).unwrap();
    assert!((&s.z - dvector![1.0, -1.0]).amax() < 1e-14);
    assert_eq!(s.active, vec![0, 3]);
    assert!((&s.duals - dvector![2.0, 0.0, 0.0, 1.0]).amax() < 1e-14);
}

#[test]
fn interior_optimum_needs_no_iteration() {
    let (g, w) = unit_box(3);
    let h = dmatrix![2.0, 0.5, 0.0; 0.5, 1.0, 0.0; 0.0, 0.0, 4.0];
    let target = dvector![0.2, -0.3, 0.1];
    let f = -(&h * &target);
    let s = qp::solve(&QuadraticProgram::new(h, f, g, w), &Tol::default()).unwrap();
    assert!((&s.z - target).amax() < 1e-14);
    assert!(s.active.is_empty());
    assert_eq!(s.duals.amax(), 0.0);
    assert_eq!(s.iterations, 0);
}

#[test]
fn equality_constrained() {
    // min ½|z|² s.t. z1 + z2 = 1 (and a slack box): (½, ½), ν = -½.
    let (g, w) = unit_box(2);
    let p =
        distance_qp(dvector![0.0, 0.0], g, w).with_equalities(dmatrix![1.0, 1.0], dvector![1.0]);
    let s = qp::solve(&p, &Tol::default()).unwrap();
    assert!((&s.z - dvector![0.5, 0.5]).amax() < 1e-14);
    assert!((s.eq_duals[0] + 0.5).abs() < 1e-14);
    assert!(s.active.is_empty());
    // A repeated (scaled) equality is consistent and changes nothing but the split of ν.
    let p = distance_qp(dvector![0.0, 0.0], unit_box(2).0, unit_box(2).1)
        .with_equalities(dmatrix![1.0, 1.0; 2.0, 2.0], dvector![1.0, 2.0]);
    let s = qp::solve(&p, &Tol::default()).unwrap();
    assert!((&s.z - dvector![0.5, 0.5]).amax() < 1e-14);
    assert!((s.eq_duals[0] + 2.0 * s.eq_duals[1] + 0.5).abs() < 1e-14);
    // z1 - z2 = 3 cannot hold on the box (|z1 - z2| <= 2 there).
    let p = distance_qp(dvector![0.0, 0.0], unit_box(2).0, unit_box(2).1)
        .with_equalities(dmatrix![1.0, -1.0], dvector![3.0]);
    assert_eq!(
        qp::solve(&p, &Tol::default()).unwrap_err(),
        SolverError::Infeasible
    );
    // z1 - z2 = 1.5 with target (2, 2): the bound z1 <= 1 becomes active, z = (1, -½).
    let p = distance_qp(dvector![2.0, 2.0], unit_box(2).0, unit_box(2).1)
        .with_equalities(dmatrix![1.0, -1.0], dvector![1.5]);
    let s = qp::solve(&p, &Tol::default()).unwrap();
    assert!((&s.z - dvector![1.0, -0.5]).amax() < 1e-14);
    assert_eq!(s.active, vec![0]);
    assert!(kkt_residual(&p, &s) < 1e-14);
}

#[test]
fn infeasible_programs() {
    let t = Tol::default();
    // z1 <= -1 and z1 >= 1.
    let p = distance_qp(
        dvector![0.0, 0.0],
        dmatrix![1.0, 0.0; -1.0, 0.0],
        dvector![-1.0, -1.0],
    );
    assert_eq!(qp::solve(&p, &t).unwrap_err(), SolverError::Infeasible);
    assert_eq!(
        qp::minimize_interior_point(&p, &t).unwrap_err(),
        SolverError::Infeasible
    );
    // A triangle cut off by a fourth row: z1, z2 >= 0, z1 + z2 <= 1, z1 + z2 >= 1.5.
    let p = distance_qp(
        dvector![0.3, 0.3],
        dmatrix![-1.0, 0.0; 0.0, -1.0; 1.0, 1.0; -1.0, -1.0],
        dvector![0.0, 0.0, 1.0, -1.5],
    );
    assert_eq!(qp::solve(&p, &t).unwrap_err(), SolverError::Infeasible);
    // Inconsistent equalities z1 = 1, z1 = 2.
    let p = distance_qp(dvector![0.0, 0.0], DMatrix::zeros(0, 2), DVector::zeros(0))
        .with_equalities(dmatrix![1.0, 0.0; 1.0, 0.0], dvector![1.0, 2.0]);
    assert_eq!(qp::solve(&p, &t).unwrap_err(), SolverError::Infeasible);
    // A zero row with a negative right-hand side.
    let p = distance_qp(dvector![0.0], dmatrix![0.0], dvector![-1.0]);
    assert_eq!(qp::solve(&p, &t).unwrap_err(), SolverError::Infeasible);
}

#[test]
fn degenerate_vertex_with_three_active_rows() {
    // z1 <= 1, z2 <= 1, z1 + z2 <= 2 all pass through the optimum (1, 1).
    let g = dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0; -1.0, 0.0; 0.0, -1.0];
    let w = dvector![1.0, 1.0, 2.0, 1.0, 1.0];
    for target in [dvector![2.0, 2.0], dvector![3.0, 1.5], dvector![1.2, 4.0]] {
        let p = distance_qp(target, g.clone(), w.clone());
        let s = qp::solve(&p, &Tol::default()).unwrap();
        assert!((&s.z - dvector![1.0, 1.0]).amax() < 1e-14, "{}", s.z);
        assert!(s.active.len() <= 2, "{:?}", s.active);
        assert!(kkt_residual(&p, &s) < 1e-13);
        // Every working set of the vertex, as a warm start, gives the same point.
        for start in [vec![0, 1], vec![0, 2], vec![1, 2], vec![0, 1, 2]] {
            let warm = qp::solve_warm(&p, &start, &Tol::default()).unwrap();
            assert!((&warm.z - &s.z).amax() < 1e-14);
            assert!(kkt_residual(&p, &warm) < 1e-13);
        }
    }
    // Four rows through the vertex in 2-D, one of them a positive multiple of another.
    let g = dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0; 3.0, 3.0; 2.0, 1.0];
    let w = dvector![1.0, 1.0, 2.0, 6.0, 3.0];
    let p = distance_qp(dvector![5.0, 5.0], g, w);
    let s = qp::solve(&p, &Tol::default()).unwrap();
    assert!((&s.z - dvector![1.0, 1.0]).amax() < 1e-14);
    assert!(kkt_residual(&p, &s) < 1e-13);
}

#[test]
fn duplicate_rows() {
    // z1 <= 1 three times, once scaled by 2; the optimum (1, ½) with one row working.
    let g = dmatrix![1.0, 0.0; 1.0, 0.0; 0.0, 1.0; 2.0, 0.0; 1.0, 0.0];
    let w = dvector![1.0, 1.0, 4.0, 2.0, 1.0];
    let p = distance_qp(dvector![3.0, 0.5], g, w);
    let s = qp::solve(&p, &Tol::default()).unwrap();
    assert!((&s.z - dvector![1.0, 0.5]).amax() < 1e-14);
    assert_eq!(s.active.len(), 1);
    // The multipliers of the copies add up to the single row's 2.
    let total = s.duals[0] + s.duals[1] + 2.0 * s.duals[3] + s.duals[4];
    assert!((total - 2.0).abs() < 1e-14);
    assert!(kkt_residual(&p, &s) < 1e-14);
    // Warm-started from all copies at once: the dependent ones are left out.
    let warm = qp::solve_warm(&p, &[4, 3, 1, 0, 1], &Tol::default()).unwrap();
    assert!((&warm.z - &s.z).amax() < 1e-14);
    assert_eq!(warm.active.len(), 1);
    assert_eq!(warm.iterations, 0);
    // A tighter duplicate: the looser copy is dropped for it.
    let g = dmatrix![1.0, 0.0; 1.0, 0.0];
    let p = distance_qp(dvector![3.0, 0.0], g, dvector![1.0, 0.5]);
    let s = qp::solve(&p, &Tol::default()).unwrap();
    assert!((&s.z - dvector![0.5, 0.0]).amax() < 1e-14);
    assert_eq!(s.active, vec![1]);
    let warm = qp::solve_warm(&p, &[0], &Tol::default()).unwrap();
    assert!((&warm.z - &s.z).amax() < 1e-14);
    assert_eq!(warm.active, vec![1]);
}

#[test]
fn bad_data_is_named() {
    let t = Tol::default();
    let (g, w) = unit_box(2);
    let msg = |p: &QuadraticProgram| match qp::solve(p, &t) {
        Err(SolverError::BadData(m)) => m,
        other => panic!("expected BadData, got {other:?}"),
    };
    let mut p = distance_qp(dvector![0.0, 0.0], g.clone(), w.clone());
    p.h[(0, 1)] = 0.5;
    assert!(msg(&p).contains("not symmetric"));
    p.h = dmatrix![1.0, 0.0; 0.0, -1.0];
    assert!(msg(&p).contains("not positive definite"));
    p.h = dmatrix![1.0, 0.0; 0.0, 1e-14];
    assert!(msg(&p).contains("positive definite only within rounding"));
    p.h = DMatrix::identity(3, 3);
    assert!(msg(&p).contains("H must be 2x2"));
    p.h = DMatrix::identity(2, 2);
    p.w = dvector![1.0, 1.0, f64::NAN, 1.0];
    assert!(msg(&p).contains("non-finite"));
    p.w = w.clone();
    assert!(matches!(
        qp::solve_warm(&p, &[7], &t),
        Err(SolverError::BadData(m)) if m.contains("row 7")
    ));
    assert!(matches!(
        qp::minimize_interior_point(
            &distance_qp(dvector![0.0], dmatrix![1.0], dvector![f64::INFINITY]),
            &t
        ),
        Err(SolverError::BadData(_))
    ));
}

#[test]
fn no_rows_and_interior_point_oracle_on_the_box() {
    let t = Tol::default();
    let p = distance_qp(dvector![1.0, -2.0], DMatrix::zeros(0, 2), DVector::zeros(0));
    let s = qp::solve(&p, &t).unwrap();
    assert!((&s.z - dvector![1.0, -2.0]).amax() < 1e-14);
    let ip = qp::minimize_interior_point(&p, &t).unwrap();
    assert!((&ip.z - dvector![1.0, -2.0]).amax() < 1e-8);
    let (g, w) = unit_box(2);
    let p = distance_qp(dvector![3.0, -2.0], g, w);
    let ip = qp::minimize_interior_point(&p, &t).unwrap();
    assert!((&ip.z - dvector![1.0, -1.0]).amax() < 1e-8);
    assert_eq!(ip.active, vec![0, 3]);
    assert!((&ip.duals - dvector![2.0, 0.0, 0.0, 1.0]).amax() < 1e-7);
}

#[test]
fn iteration_cap_formula() {
    assert_eq!(qp::iteration_cap(100, 300), 4100);
    assert_eq!(qp::iteration_cap(0, 0), 100);
}

/// A random strictly convex QP with n variables, m inequality rows and k equalities whose
/// constraint set contains a point strictly inside the inequalities; `degenerate` adds
/// duplicates and combinations of rows that are tight at a common point.
fn random_qp(
    rng: &mut SplitMix64,
    n: usize,
    m: usize,
    k: usize,
    degenerate: bool,
) -> QuadraticProgram {
    let b = DMatrix::from_fn(n, n, |_, _| rng.normal());
    let h = b.transpose() * &b + DMatrix::identity(n, n) * rng.range(0.05, 1.0);
    let f = DVector::from_fn(n, |_, _| 3.0 * rng.normal());
    let z0 = DVector::from_fn(n, |_, _| rng.normal());
    let mut rows: Vec<(DVector<f64>, f64)> = (0..m)
        .map(|_| {
            let a = rng.unit_vector(n) * rng.range(0.5, 2.0);
            let slack = rng.range(0.1, 2.0);
            let rhs = a.dot(&z0) + slack;
            (a, rhs)
        })
        .collect();
    if degenerate && m >= 2 {
        // Rows through one point z1: several of them tight there, some duplicated, some
        // positive combinations of others (more tight rows than variables).
        let z1 = &z0 + rng.unit_vector(n) * 2.0;
        let tight: Vec<(DVector<f64>, f64)> = (0..n + 2)
            .map(|_| {
                let a = rng.unit_vector(n);
                let rhs = a.dot(&z1);
                (a, rhs)
            })
            .filter(|(a, rhs)| a.dot(&z0) < *rhs)
            .collect();
        for (i, r) in tight.iter().enumerate() {
            rows.push(r.clone());
            if i % 2 == 0 {
                rows.push((r.0.clone() * 2.0, r.1 * 2.0));
            }
        }
        for pair in tight.windows(2) {
            let (a, rhs) = (&pair[0].0 + &pair[1].0, pair[0].1 + pair[1].1);
            rows.push((a, rhs));
        }
        rows.push(rows[0].clone());
    }
    let g = DMatrix::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
    let w = DVector::from_fn(rows.len(), |i, _| rows[i].1);
    let e = DMatrix::from_fn(k, n, |_, _| rng.normal());
    let e_rhs = &e * &z0;
    QuadraticProgram::new(h, f, g, w).with_equalities(e, e_rhs)
}

/// The oracle's accuracy: near a weakly active row an interior point's distance to the
/// optimum is about the square root of its duality gap, so comparing points to 1e-6
/// needs Clarabel's gap at the smallest tolerance icgen accepts.
fn oracle_tol() -> Tol {
    Tol::builder().solver(1e-12).build().unwrap()
}

fn rel_close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The dual active-set optimum matches Clarabel's (objective and point within 1e-6
    /// relative) and satisfies the KKT conditions, on random programs with and without
    /// equalities and degenerate rows.
    #[test]
    fn agrees_with_interior_point_and_kkt(
        seed in any::<u64>(), n in 1usize..=12, m in 0usize..=40, k in 0usize..=2, degenerate in any::<bool>()
    ) {
        let t = Tol::default();
        let mut rng = SplitMix64::new(seed);
        let k = k.min(n - 1);
        let p = random_qp(&mut rng, n, m, k, degenerate);
        let s = qp::solve(&p, &t).unwrap();
        let ip = qp::minimize_interior_point(&p, &oracle_tol()).unwrap();
        prop_assert!(rel_close(s.objective, ip.objective, 1e-6), "{} vs {}", s.objective, ip.objective);
        let dz = (&s.z - &ip.z).amax();
        prop_assert!(dz <= 1e-6 * (1.0 + s.z.amax()), "z differs by {dz}");
        let kkt = kkt_residual(&p, &s);
        prop_assert!(kkt < 1e-9, "KKT residual {kkt}");
        prop_assert!(s.duals.min() >= 0.0);
        prop_assert!(s.active.windows(2).all(|w| w[0] < w[1]));
        prop_assert!(s.active.len() + k <= n);
        for &i in &s.active {
            let slack = p.w[i] - p.g.row(i).dot(&s.z.transpose());
            prop_assert!(slack.abs() < 1e-9 * (1.0 + p.w[i].abs()), "working row {i} has slack {slack}");
        }
        prop_assert!(s.iterations <= qp::iteration_cap(n, p.g.nrows() + k));
    }

    /// A warm start from the optimal working set of a nearby program (f and w moved by
    /// 1e-6) gives the same optimum in no more iterations than the cold start; one from a
    /// random set of rows still gives the optimum.
    #[test]
    fn warm_starts(seed in any::<u64>(), n in 1usize..=12, m in 1usize..=40, degenerate in any::<bool>()) {
        let t = Tol::default();
        let mut rng = SplitMix64::new(seed);
        let p = random_qp(&mut rng, n, m, 0, degenerate);
        let cold = qp::solve(&p, &t).unwrap();
        let mut near = p.clone();
        near.f += DVector::from_fn(n, |_, _| 1e-6 * rng.normal());
        near.w += DVector::from_fn(p.w.len(), |_, _| 1e-6 * rng.uniform());
        let near_active = qp::solve(&near, &t).unwrap().active;
        let warm = qp::solve_warm(&p, &near_active, &t).unwrap();
        prop_assert!((&warm.z - &cold.z).amax() <= 1e-9 * (1.0 + cold.z.amax()));
        prop_assert!(rel_close(warm.objective, cold.objective, 1e-12));
        prop_assert!(warm.iterations <= cold.iterations, "warm {} > cold {}", warm.iterations, cold.iterations);
        let own = qp::solve_warm(&p, &cold.active, &t).unwrap();
        prop_assert_eq!(own.iterations, 0);
        prop_assert_eq!(&own.active, &cold.active);
        let wrong: Vec<usize> = (0..p.w.len()).filter(|_| rng.uniform() < 0.4).collect();
        let warm = qp::solve_warm(&p, &wrong, &t).unwrap();
        prop_assert!((&warm.z - &cold.z).amax() <= 1e-9 * (1.0 + cold.z.amax()));
        prop_assert!(kkt_residual(&p, &warm) < 1e-9);
    }

    /// On random row sets that are often infeasible, the dual method reports
    /// `Infeasible` exactly when the simplex method finds no feasible point.
    #[test]
    fn infeasibility_matches_the_lp(seed in any::<u64>(), n in 1usize..=6, m in 1usize..=20) {
        let t = Tol::default();
        let mut rng = SplitMix64::new(seed);
        let g = DMatrix::from_fn(m, n, |_, _| rng.normal());
        let w = DVector::from_fn(m, |_, _| rng.range(-1.0, 0.5));
        let p = distance_qp(DVector::from_fn(n, |_, _| rng.normal()), g.clone(), w.clone());
        let feasible = match lp::minimize(&DVector::zeros(n), &g, &w, &t) {
            Ok(_) => true,
            Err(SolverError::Infeasible) => false,
            Err(e) => panic!("LP failed: {e}"),
        };
        match qp::solve(&p, &t) {
            Ok(s) => {
                prop_assert!(feasible, "the QP found {} but the LP says infeasible", s.z);
                prop_assert!(kkt_residual(&p, &s) < 1e-9);
            }
            Err(SolverError::Infeasible) => prop_assert!(!feasible, "the QP says infeasible"),
            Err(e) => panic!("QP failed: {e}"),
        }
    }
}

/// One prepared program (H, G, E fixed) solved for many f and right-hand sides, as the
/// implicit MPC does from step to step, equals solving each whole program afresh, cold
/// and warm-started from the previous solve's working set; a wrong-length f or w is
/// named.
#[test]
fn prepared_program_equals_fresh_solves() {
    let t = Tol::default();
    let mut rng = SplitMix64::new(41);
    for case in 0..40 {
        let n = 1 + case % 8;
        let base = random_qp(&mut rng, n, 3 * n + 4, case % 2, case % 3 == 0);
        let prepared = qp::PreparedQp::new(&base.h, &base.g, &base.e, &t).unwrap();
        let mut warm: Vec<usize> = Vec::new();
        for _ in 0..10 {
            let mut p = base.clone();
            p.f = DVector::from_fn(n, |_, _| 3.0 * rng.normal());
            // Loosen or tighten the rows a little (the point z0 stays feasible).
            p.w = p.w.map(|v| v + rng.range(0.0, 0.3));
            let fresh = qp::solve(&p, &t).unwrap();
            for start in [&[][..], &warm[..]] {
                let s = prepared
                    .solve_warm(&p.f, &p.w, &p.e_rhs, start, &t)
                    .unwrap();
                assert!((&s.z - &fresh.z).amax() <= 1e-9 * (1.0 + fresh.z.amax()));
                assert!(rel_close(s.objective, fresh.objective, 1e-9));
                assert!(kkt_residual(&p, &s) < 1e-7);
            }
            warm = fresh.active;
        }
        let short = DVector::zeros(base.w.len() + 1);
        assert!(matches!(
            prepared.solve_warm(&base.f, &short, &base.e_rhs, &[], &t),
            Err(SolverError::BadData(m)) if m.contains("inequality and")
        ));
    }
}
