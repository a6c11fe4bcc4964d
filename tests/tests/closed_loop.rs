//! Closed loops through the emitted C: from every vertex of the domain, the plant is a
//! random convex combination of the model vertices at every step (time-varying) with a
//! random disturbance in W, and the input comes from the emitted code. Zero constraint
//! violations: the state stays in the domain (status 0) and in X, the input in U.

use icgen::testing::SplitMix64;
use icgen_equivalence::points::Reference;
use icgen_equivalence::LAWS;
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

#[test]
fn closed_loops_through_the_emitted_c_never_violate_a_constraint() {
    for l in LAWS {
        let r = Reference::compute(l.toml);
        let p = &r.problem;
        let tol = &p.tol;
        let domain = r.domain();
        let w_vertices = p.w.as_ref().map(|w| w.vertices(tol).unwrap());
        let scale = domain.b().iter().fold(1.0_f64, |m, b| m.max(b.abs()));
        // Float laws compute u in float: their successor may leave a set by the float
        // rounding of u times |B|, far below 1e-4 of the domain's size.
        let slack = if l.float {
            1e-4 * scale
        } else {
            tol.containment * scale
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
                assert!(p.u.max_violation(&u) <= 1e-9, "{} u = {u} violates U", at());
                assert!(p.x.max_violation(&x) <= slack, "{} violates X", at());
                assert!(
                    domain.max_violation(&x) <= slack,
                    "{} outside the domain",
                    at()
                );
                let lambda: Vec<f64> = p.model.iter().map(|_| rng.range(0.0, 1.0)).collect();
                let total: f64 = lambda.iter().sum();
                let mut a = DMatrix::zeros(p.nx, p.nx);
                let mut b = DMatrix::zeros(p.nx, p.nu);
                for (v, li) in p.model.iter().zip(&lambda) {
                    a += &v.a * (li / total);
                    b += &v.b * (li / total);
                }
                let mut next = &a * &x + &b * &u;
                if let (Some(d), Some(wv)) = (&p.d, &w_vertices) {
                    next += d * convex_combination(wv, &mut rng);
                }
                x = next;
                steps += 1;
            }
        }
        assert!(steps >= STEPS * 3, "{}: only {steps} steps", l.name);
    }
}
