//! Closed loops through the emitted C: from every vertex of the domain, the plant is a
//! random convex combination of the model vertices at every step (time-varying) with a
//! random disturbance in W, and the input comes from the emitted code. Zero constraint
//! violations: the state stays in the domain (status 0) and in X, the input in U.

use icgen::testing::SplitMix64;
use icgen_equivalence::points::Reference;
use icgen_equivalence::{EmittedLaw, LAWS};
use nalgebra::{DMatrix, DVector};

const STEPS: usize = 60;

/// A random point of the convex hull of `points` (random convex weights).
fn convex_combination(points: &[DVector<f64>], rng: &mut SplitMix64) -> DVector<f64> {
    let w: Vec<f64> = points.iter().map(|_| rng.range(0.0, 1.0)).collect();
    let total: f64 = w.iter().sum();
    points
        .iter()
        .zip(&w)
        .fold(DVector::zeros(points[0].len()), |s, (p, wi)| {
            s + p * (wi / total)
        })
}

/// Closed loops from every vertex of the domain through the emitted C.
fn closed_loops_through_the_emitted_c_never_violate_a_constraint(l: &EmittedLaw) {
    let r = Reference::compute(l.toml);
    let p = &r.problem;
    let tol = &p.tol;
    let domain = r.domain();
    let w_vertices = p
        .system
        .model()
        .disturbance()
        .map(|d| d.w())
        .map(|w| w.vertices(tol).unwrap());
    let scale = domain.b().iter().fold(1.0_f64, |m, b| m.max(b.abs()));
    // Float laws compute u in float: their successor may leave a set by the float
    // rounding of u times |B|, far below 1e-4 of the domain's size.
    let slack = if l.float {
        1e-4 * scale
    } else {
        tol.containment() * scale
    };
    let mut rng = SplitMix64::new(42);
    let mut steps = 0;
    for (k, x0) in domain.vertices(tol).unwrap().iter().enumerate() {
        let mut x = x0.clone();
        for step in 0..STEPS {
            let out = (l.c_eval)(x.as_slice());
            let u = DVector::from_vec(out.u.clone());
            let at = || format!("{}: from domain vertex {k}, step {step}, x = {x}", l.name);
            assert_eq!(out.status, 0, "{} left the domain", at());
            assert!(
                p.system.u().max_violation(&u) <= 1e-9,
                "{} u = {u} violates U",
                at()
            );
            assert!(
                p.system.x().max_violation(&x) <= slack,
                "{} violates X",
                at()
            );
            assert!(
                domain.max_violation(&x) <= slack,
                "{} outside the domain",
                at()
            );
            let lambda: Vec<f64> = p
                .system
                .model()
                .vertices()
                .iter()
                .map(|_| rng.range(0.0, 1.0))
                .collect();
            let total: f64 = lambda.iter().sum();
            let mut a = DMatrix::zeros(p.nx(), p.nx());
            let mut b = DMatrix::zeros(p.nx(), p.nu());
            for (v, li) in p.system.model().vertices().iter().zip(&lambda) {
                a += &v.a * (li / total);
                b += &v.b * (li / total);
            }
            let mut next = &a * &x + &b * &u;
            if let (Some(d), Some(wv)) =
                (p.system.model().disturbance().map(|d| d.d()), &w_vertices)
            {
                next += d * convex_combination(wv, &mut rng);
            }
            x = next;
            steps += 1;
        }
    }
    assert!(steps >= STEPS * 3, "{}: only {steps} steps", l.name);
}

icgen_equivalence::include_per_law_tests!();
per_law_tests!(closed_loops_through_the_emitted_c_never_violate_a_constraint);

/// Sect. 7.2 (Fig. 7.8): the closed loop from the book's x(0) = [5 3.0625 2.5060 4.6109]
/// through the emitted C. x(0) lies on the boundary of Ω_s (x_1 = 5); with the printed
/// 4-digit data it is outside icgen's Ω_s by the amount asserted below, so the loop starts
/// at the closest point of the ray through x(0) inside the domain. At every step: status
/// 0, |x_i| <= 5, |u| <= 0.2, u equal to the implicit LP (4.10), and c* (from the LP)
/// non-increasing — the book's Lyapunov function — until the state reaches Ω_max.
#[test]
fn sect7_2_from_the_books_initial_state() {
    let l = LAWS
        .iter()
        .find(|l| l.name == "sect7_2")
        .expect("sect7_2 is generated");
    let r = Reference::compute(l.toml);
    let p = &r.problem;
    let tol = &p.tol;
    let domain = r.domain();
    let book_x0 = DVector::from_vec(vec![5.0, 3.0625, 2.5060, 4.6109]);
    let excess = domain.max_violation(&book_x0);
    assert!(excess <= 1e-3, "x(0) outside the domain by {excess}");
    let mut scale = 1.0;
    while domain.max_violation(&(&book_x0 * scale)) > 0.0 {
        scale -= 1e-6;
    }
    assert!(scale > 1.0 - 1e-3, "x(0) scaled by {scale}");
    let (a, b) = (
        &p.system.model().vertices()[0].a,
        &p.system.model().vertices()[0].b,
    );
    let mut x = &book_x0 * scale;
    let mut last_c = f64::INFINITY;
    for step in 0..200 {
        let out = (l.c_eval)(x.as_slice());
        let at = || format!("step {step}, x = {x}");
        assert_eq!(out.status, 0, "{}: left the domain", at());
        let u = DVector::from_vec(out.u.clone());
        assert!(x.amax() <= 5.0 + 1e-9, "{}: |x| > 5", at());
        assert!(
            u.amax() <= 0.2 + 1e-12,
            "{}: |u| = {} > 0.2",
            at(),
            u.amax()
        );
        let (u_lp, c) = r.implicit(&x).expect("the implicit LP");
        let c = c.expect("c*");
        assert!((&u - &u_lp).amax() <= 1e-7, "{}: C {u} vs LP {u_lp}", at());
        assert!(
            c <= last_c + tol.containment(),
            "{}: c* rose {last_c} -> {c}",
            at()
        );
        last_c = c;
        x = a * &x + b * &u;
    }
    assert!(last_c <= tol.feasibility(), "c* = {last_c} after 200 steps");
    assert!(x.amax() < 1e-3, "x(200) = {x}");
}

/// Sect. 7.1 (Figs. 7.4–7.6): the truck's closed loop through the emitted C of its
/// implicit law, warm-started from step to step, from the largest multiple of the book's
/// x(0) = [-185.6830 9.1019 1.1120 8.0000 -1.1019 -4.9729] inside the domain (the book's
/// x(0) lies outside C_3, see generator/tests/simulation.rs). At every step: status 0, no
/// violation of |y_i| <= 8 and |u_i| <= 0.5, c* equal to the in-process LP's and
/// non-increasing; c* reaches 0 (Ω_max) and the state converges.
#[test]
fn truck_from_the_books_initial_state_direction() {
    use icgen_equivalence::implicit::LpReference;
    use icgen_equivalence::{lp_law, LpWarm};
    let l = lp_law("truck");
    let r = LpReference::get(l.toml);
    let p = &r.problem;
    let book_x0 = DVector::from_vec(vec![-185.6830, 9.1019, 1.1120, 8.0000, -1.1019, -4.9729]);
    assert!(!r.in_domain(&book_x0), "the book's x(0) lies outside C_3");
    let mut scale = 1.0;
    while !r.in_domain(&(&book_x0 * scale)) {
        scale -= 1e-4;
    }
    assert!(scale > 0.985, "x(0) scaled by {scale}");
    let (a, b) = (
        &p.system.model().vertices()[0].a,
        &p.system.model().vertices()[0].b,
    );
    let c_out = p
        .system
        .model()
        .output()
        .expect("the truck has outputs y = C x");
    let mut x = &book_x0 * scale;
    let mut warm = LpWarm::default();
    let mut last_c = f64::INFINITY;
    let mut first_c = None;
    let mut pivots = 0u64;
    for step in 0..500 {
        let out = (l.c_eval)(x.as_slice(), &mut warm);
        let at = || format!("step {step}, x = {x}");
        assert_eq!(out.status, 0, "{}: {out:?}", at());
        let u = DVector::from_vec(out.u.clone());
        let y = c_out * &x;
        assert!(y.amax() <= 8.0 + 1e-7, "{}: |y| = {} > 8", at(), y.amax());
        assert!(
            u.amax() <= 0.5 + 1e-12,
            "{}: |u| = {} > 0.5",
            at(),
            u.amax()
        );
        let lp = r.implicit(&x);
        assert!(
            (out.c - lp.c).abs() <= 1e-7,
            "{}: c* {} vs {}",
            at(),
            out.c,
            lp.c
        );
        assert!(
            out.c <= last_c + 1e-7,
            "{}: c* rose {last_c} -> {}",
            at(),
            out.c
        );
        first_c.get_or_insert(out.c);
        last_c = out.c;
        pivots += out.pivots as u64;
        x = a * &x + b * &u;
    }
    assert!(first_c.unwrap() > 0.99, "c*(0) = {first_c:?}");
    assert!(last_c <= p.tol.feasibility(), "c*(499) = {last_c}");
    assert!(x.amax() < 1e-6, "x(500) = {x}");
    assert!(pivots > 0, "the loop never needed a pivot");
}
