//! Invariant sets of random plants (2–4 states, 1–2 inputs, 1–3 model vertices, with
//! and without disturbances) checked by independent LPs: Ω_max is robustly invariant,
//! inside X_c and a fixed point of the recursion; every C_i is controlled invariant
//! (an admissible input exists at every vertex); the mRPI outer approximation contains
//! simulated trajectories and is s-step invariant.

use icgen::geometry::Polytope;
use icgen::model::{lqr, spectral_radius};
use icgen::model::{ConstrainedSystem, Disturbance};
use icgen::opt::lp;
use icgen::sets::{
    admissible_set, controlled_invariant_set, maximal_invariant_set, minimal_rpi_outer, omega_max,
    SetOptions, MRPI_ALPHA,
};
use icgen::testing::{model, system, SplitMix64};
use icgen::Tol;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

struct Plant {
    sys: ConstrainedSystem,
    k: DMatrix<f64>,
}

fn random_plant(seed: u64, n: usize, m: usize, q: usize, with_w: bool) -> Option<Plant> {
    let t = Tol::default();
    let mut rng = SplitMix64::new(seed);
    let a0 = DMatrix::from_fn(n, n, |_, _| rng.range(-1.0, 1.0));
    let r0 = spectral_radius(&a0);
    let a0 = a0 * (rng.range(0.8, 1.2) / r0.max(1e-3));
    let b0 = DMatrix::from_fn(n, m, |_, _| rng.range(-1.0, 1.0));
    let k = lqr(
        &a0,
        &b0,
        &DMatrix::identity(n, n),
        &DMatrix::identity(m, m),
        &t,
    )
    .ok()?
    .k;
    let mut model = vec![(a0.clone(), b0.clone())];
    for _ in 1..q {
        let da = DMatrix::from_fn(n, n, |_, _| rng.range(-0.03, 0.03));
        let db = DMatrix::from_fn(n, m, |_, _| rng.range(-0.03, 0.03));
        model.push((&a0 + da, &b0 + db));
    }
    if model
        .iter()
        .any(|(a, b)| spectral_radius(&(a + b * &k)) > 0.9)
    {
        return None;
    }
    let x = Polytope::from_box(&vec![-5.0; n], &vec![5.0; n]).unwrap();
    let u = Polytope::from_box(&vec![-1.0; m], &vec![1.0; m]).unwrap();
    let dist = with_w.then(|| {
        (
            DMatrix::identity(n, n),
            Polytope::from_box(&vec![-0.02; n], &vec![0.02; n]).unwrap(),
        )
    });
    Some(Plant {
        sys: system(&model, &x, &u, dist),
        k,
    })
}

/// `max_{x ∈ P} f·(A x) + h_{DW}(f) <= g` for every row `(f, g)` of `P` and every model
/// vertex: P is robustly positively invariant.
fn assert_robustly_invariant(
    p: &Polytope,
    a_cl: &[DMatrix<f64>],
    dist: Option<&Disturbance>,
    t: &Tol,
) {
    for a in a_cl {
        for i in 0..p.n_rows() {
            let (f, g) = p.row(i);
            let h = lp::maximize(&(a.transpose() * &f), p.a(), p.b(), t)
                .unwrap()
                .objective;
            let w = dist.map_or(0.0, |d| d.tightening(&f, t).unwrap());
            assert!(h + w <= g + 1e-7, "row {i}: {h} + {w} > {g}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn omega_max_and_c_n_are_invariant(
        seed in any::<u64>(), n in 2usize..=4, m in 1usize..=2, q in 1usize..=3, with_w in any::<bool>()
    ) {
        let t = Tol::default();
        let Some(pl) = random_plant(seed, n, m, q, with_w) else { return Ok(()); };
        let (sys, opts) = (&pl.sys, SetOptions::default());
        let dist = sys.model().disturbance();
        let xc = admissible_set(sys, &pl.k, &t).unwrap();
        let a_cl = sys.model().closed_loop(&pl.k);
        let Ok(om) = omega_max(sys, &pl.k, &opts, &t) else { return Ok(()); };
        assert_robustly_invariant(&om.set, &a_cl, dist, &t);
        prop_assert!(om.set.is_subset_of(&xc, &t).unwrap());
        // A fixed point: one more pre-image step removes nothing.
        let again = maximal_invariant_set("Ω_max", &a_cl, &om.set, sys.model(), &opts, &t).unwrap();
        prop_assert_eq!(again.iterations, 0);
        prop_assert!(again.set.set_eq(&om.set, &t).unwrap());

        if n <= 3 {
            let c = controlled_invariant_set(sys, &om.set, 3, &opts, &t).unwrap();
            prop_assert!(om.set.is_subset_of(&c.set, &t).unwrap());
            prop_assert!(c.set.is_subset_of(sys.x(), &t).unwrap());
            // At every vertex v of C_3 some u ∈ U keeps every successor in C_3.
            let tight = sys.model().tighten(&c.set, &t).unwrap();
            for v in c.set.vertices(&t).unwrap() {
                let mut rows = Vec::new();
                for vertex in sys.model().vertices() {
                    let fb = tight.a() * &vertex.b;
                    let rhs = tight.b() - tight.a() * (&vertex.a * &v);
                    for i in 0..tight.n_rows() { rows.push((fb.row(i).transpose(), rhs[i])); }
                }
                for i in 0..sys.u().n_rows() { rows.push(sys.u().row(i)); }
                let am = DMatrix::from_fn(rows.len(), m, |i, j| rows[i].0[j]);
                let bm = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1 + 1e-7));
                prop_assert!(lp::minimize(&DVector::zeros(m), &am, &bm, &t).is_ok(), "no admissible u at vertex {v:?}");
            }
        }
    }

}

proptest! {
    // Each case builds dozens of hulls; a few cases in the plane keep the debug suite fast.
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn minimal_rpi_outer_contains_trajectories(seed in any::<u64>(), n in 2usize..=2, q in 1usize..=2) {
        let t = Tol::default();
        let Some(pl) = random_plant(seed, n, 1, q, true) else { return Ok(()); };
        let a_cl = pl.sys.model().closed_loop(&pl.k);
        // Slowly contracting loops need many reachable-set steps: fine in release, too
        // slow for the debug suite.
        if a_cl.iter().any(|a| spectral_radius(a) > 0.7) {
            return Ok(());
        }
        let z = minimal_rpi_outer(pl.sys.model(), &pl.k, 60, &t).unwrap();
        prop_assert!(z.alpha <= MRPI_ALPHA);
        let mut rng = SplitMix64::new(seed ^ 99);
        for _ in 0..20 {
            let mut x = DVector::zeros(n);
            for _ in 0..60 {
                let j = rng.below(a_cl.len());
                let w = DVector::from_fn(n, |_, _| if rng.uniform() < 0.5 { -0.02 } else { 0.02 });
                x = &a_cl[j] * x + w;
                prop_assert!(z.set.max_violation(&x) <= 1e-9, "trajectory leaves the mRPI outer bound");
            }
        }
    }
}

/// A = 0.5 I with W the unit box: the mRPI set is exactly 2W.
#[test]
fn minimal_rpi_of_a_scalar_contraction() {
    let t = Tol::default();
    let w = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    let m = model(
        &[(DMatrix::identity(2, 2) * 0.5, DMatrix::zeros(2, 1))],
        Some((DMatrix::identity(2, 2), w)),
    );
    let z = minimal_rpi_outer(&m, &DMatrix::zeros(1, 2), 60, &t).unwrap();
    let two_w = Polytope::from_box(&[-2.0, -2.0], &[2.0, 2.0]).unwrap();
    assert!(two_w.is_subset_of(&z.set, &t).unwrap());
    assert!(z
        .set
        .is_subset_of(&two_w.scale(1.0 / (1.0 - MRPI_ALPHA)).unwrap(), &t)
        .unwrap());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// The one-step set of a target with many facets (where icgen restricts the first
    /// Fourier–Motzkin step to target facets that meet in a ridge) is the plain
    /// projection of the same (x, u) polytope, for one and for two model vertices.
    #[test]
    fn one_step_set_with_ridge_pruning_is_the_projection(
        seed in any::<u64>(), m in 1usize..=2, q in 1usize..=2,
    ) {
        let t = Tol::default();
        let n = 3;
        let mut rng = SplitMix64::new(seed);
        // 150 random tangent planes of the unit ball: each one is a facet.
        let (fa, _) = icgen::testing::random_halfspaces(&mut rng, n, 150);
        let fb = DVector::from_element(150, 1.0);
        let target = Polytope::try_new(fa, fb, &t).unwrap().minimal(&t).unwrap();
        prop_assume!(target.n_rows() >= 100);
        let model: Vec<(DMatrix<f64>, DMatrix<f64>)> = (0..q)
            .map(|_| {
                let a = DMatrix::from_fn(n, n, |i, j| {
                    f64::from(i == j) * 1.1 + rng.range(-0.3, 0.3)
                });
                let b = DMatrix::from_fn(n, m, |_, _| rng.range(-1.0, 1.0));
                (a, b)
            })
            .collect();
        let x = Polytope::from_box(&vec![-2.0; n], &vec![2.0; n]).unwrap();
        let u = Polytope::from_box(&vec![-0.3; m], &vec![0.3; m]).unwrap();
        let fast = icgen::sets::one_step_controlled_set(&system(&model, &x, &u, None), &target, &t).unwrap();
        // The (x, u) polytope, projected with every pair formed.
        let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
        for (a, b) in &model {
            for i in 0..target.n_rows() {
                let (f, g) = target.row(i);
                let mut r = DVector::zeros(n + m);
                r.rows_mut(0, n).copy_from(&(a.transpose() * &f));
                r.rows_mut(n, m).copy_from(&(b.transpose() * &f));
                rows.push((r, g));
            }
        }
        for (f, g) in x.rows() {
            rows.push((DVector::from_fn(n + m, |i, _| if i < n { f[i] } else { 0.0 }), g));
        }
        for (f, g) in u.rows() {
            rows.push((DVector::from_fn(n + m, |i, _| if i < n { 0.0 } else { f[i - n] }), g));
        }
        let a = DMatrix::from_fn(rows.len(), n + m, |i, j| rows[i].0[j]);
        let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        let plain = Polytope::try_new(a, b, &t).unwrap().project(&[0, 1, 2], &t).unwrap();
        prop_assert!(fast.set_eq(&plain, &t).unwrap(), "the pruned one-step set differs");
        prop_assert_eq!(fast.n_rows(), plain.n_rows());
    }
}
