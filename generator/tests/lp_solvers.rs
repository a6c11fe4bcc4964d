//! The dense simplex method against Clarabel's interior-point method on random LPs,
//! plus hand-checkable cases for infeasible, unbounded and degenerate programs.

use icgen::opt::lp;
use icgen::opt::SolverError;
use icgen::testing::{random_halfspaces, SplitMix64};
use icgen::Tol;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};
use proptest::prelude::*;

#[test]
fn small_cases() {
    let t = Tol::default();
    // max x + y on the unit box: vertex (1, 1).
    let a = dmatrix![1.0, 0.0; 0.0, 1.0; -1.0, 0.0; 0.0, -1.0];
    let b = dvector![1.0, 1.0, 1.0, 1.0];
    let s = lp::maximize(&dvector![1.0, 1.0], &a, &b, &t).unwrap();
    assert!((s.objective - 2.0).abs() < 1e-12);
    assert!((&s.x - dvector![1.0, 1.0]).amax() < 1e-12);
    assert!((&s.duals - dvector![1.0, 1.0, 0.0, 0.0]).amax() < 1e-12);
    // Degenerate: the optimum x_1 = 1 is a whole edge; any vertex of it is fine.
    let s = lp::maximize(&dvector![1.0, 0.0], &a, &b, &t).unwrap();
    assert!((s.objective - 1.0).abs() < 1e-12 && (s.x[1].abs() - 1.0).abs() < 1e-12);
    // Infeasible and unbounded.
    let inf = dmatrix![1.0, 0.0; -1.0, 0.0];
    assert_eq!(
        lp::maximize(&dvector![0.0, 1.0], &inf, &dvector![-1.0, -1.0], &t).unwrap_err(),
        SolverError::Infeasible
    );
    assert_eq!(
        lp::maximize(&dvector![0.0, 1.0], &inf, &dvector![1.0, 1.0], &t).unwrap_err(),
        SolverError::Unbounded
    );
    assert_eq!(
        lp::maximize(
            &dvector![1.0, 0.0],
            &DMatrix::zeros(0, 2),
            &DVector::zeros(0),
            &t
        )
        .unwrap_err(),
        SolverError::Unbounded
    );
    // Rank-deficient rows with the objective in their span: x_2 is free but irrelevant.
    let s = lp::maximize(&dvector![1.0, 0.0], &inf, &dvector![2.0, 1.0], &t).unwrap();
    assert!((s.objective - 2.0).abs() < 1e-12);
    // Equalities: min x + y s.t. x - y = 1, x, y >= 0 -> (1, 0).
    let s = lp::minimize_eq(
        &dvector![1.0, 1.0],
        &dmatrix![-1.0, 0.0; 0.0, -1.0],
        &dvector![0.0, 0.0],
        &dmatrix![1.0, -1.0],
        &dvector![1.0],
        &Tol::default(),
    )
    .unwrap();
    assert!((s.objective - 1.0).abs() < 1e-12 && (&s.x - dvector![1.0, 0.0]).amax() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Same optimal value as Clarabel on random bounded LPs in 2–8 variables, and the
    /// simplex answer is feasible with a complementary dual.
    #[test]
    fn simplex_agrees_with_interior_point(seed in any::<u64>(), n in 2usize..=8, extra in 0usize..40) {
        let t = Tol::default();
        let mut rng = SplitMix64::new(seed);
        let (a, b) = random_halfspaces(&mut rng, n, 3 * n + extra);
        let c = rng.unit_vector(n);
        let e = DMatrix::zeros(0, n);
        let f = DVector::zeros(0);
        let ip = lp::minimize_eq_interior_point(&c, &a, &b, &e, &f, &t);
        let sx = lp::minimize_eq(&c, &a, &b, &e, &f, &t);
        match (ip, sx) {
            (Ok(ip), Ok(sx)) => {
                prop_assert!((ip.objective - sx.objective).abs() < 1e-7, "{} vs {}", ip.objective, sx.objective);
                prop_assert!((&a * &sx.x - &b).max() < 1e-9);
                prop_assert!((a.transpose() * &sx.duals + &c).amax() < 1e-9);
                prop_assert!(sx.duals.min() >= 0.0);
            }
            (Err(SolverError::Unbounded), Err(SolverError::Unbounded)) => {}
            (ip, sx) => prop_assert!(false, "solvers disagree: {:?} vs {:?}", ip.map(|s| s.objective), sx.map(|s| s.objective)),
        }
    }
}
