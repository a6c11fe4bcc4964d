//! The emitted C (through bindgen) and the emitted Rust against the in-process law and
//! the implicit optimisation, for every generated law, at well over 10,000 states each:
//! random states of the domain, every region vertex, points on region facets, states
//! just and far outside the domain, and non-finite states.

use icgen_equivalence::points::{Expected, Reference, States, RANDOM_STATES};
use icgen_equivalence::{EmittedLaw, Evaluator, Output};
use nalgebra::DVector;

/// Largest accepted difference between an emitted output and the reference `v` for
/// the state `x`. Double: 1e-9 relative to the size of the terms. Float: every table
/// entry is rounded to f32 (relative error 2^-24 ≈ 6e-8) and `F x + g` sums nx + 1
/// float products, so the error is at most about (nx + 2)·6e-8·(Σ_j |F_ij x_j| + |g_i|);
/// a state within that distance of a tested hyperplane may also take the neighbouring
/// region, whose law differs by at most the Lipschitz constant times that distance.
/// 1e-4 relative to `1 + L·|x|∞ + |v|` covers both with a wide margin for nx <= 6.
fn bound(law: &EmittedLaw, lipschitz: f64, x: &DVector<f64>, v: f64) -> f64 {
    let scale = 1.0 + lipschitz * x.amax() + v.abs();
    if law.float {
        1e-4 * scale
    } else {
        1e-9 * scale
    }
}

fn agrees(law: &EmittedLaw, lipschitz: f64, x: &DVector<f64>, out: &Output, e: &Expected) -> bool {
    out.status == e.status
        && out.u.len() == e.u.len()
        && out
            .u
            .iter()
            .zip(e.u.iter())
            .all(|(a, b)| (a - b).abs() <= bound(law, lipschitz, x, *b))
        && match (out.c, e.c) {
            (Some(a), Some(b)) => (a - b).abs() <= bound(law, lipschitz, x, b),
            (None, None) => true,
            _ => false,
        }
}

/// Runs every check of one law; returns the number of states evaluated per target.
fn check_law(law: &EmittedLaw) -> usize {
    let r = Reference::compute(law.toml);
    let lipschitz = r.emitted().lipschitz();
    let states = States::new(&r, 0x1c9e_u64 ^ law.nx as u64);
    let targets: [(&str, Evaluator); 2] = [("C", law.c_eval), ("Rust", law.rust_eval)];
    for (target, eval) in targets {
        for x in states.inside() {
            let out = eval(x.as_slice());
            let accepted = r.expected_inside(x);
            assert!(
                !accepted.is_empty(),
                "{}: state {x} of the point set is in no region",
                law.name
            );
            assert!(
                accepted.iter().any(|e| agrees(law, lipschitz, x, &out, e)),
                "{} ({target}): at x = {x:?} the emitted code returned {out:?}, expected one of {accepted:?}",
                law.name
            );
        }
        for x in &states.outside {
            let out = eval(x.as_slice());
            let e = r.expected_outside(x);
            assert!(
                agrees(law, lipschitz, x, &out, &e),
                "{} ({target}): outside the domain at x = {x:?} the emitted code returned {out:?}, expected {e:?}",
                law.name
            );
        }
        for x in &states.non_finite {
            let out = eval(x);
            let e = r.safe();
            let zero = DVector::zeros(law.nx);
            assert!(
                agrees(law, lipschitz, &zero, &out, &e),
                "{} ({target}): at x = {x:?} the emitted code returned {out:?}, expected {e:?}",
                law.name
            );
        }
    }
    // The implicit optimisation at the random states (where degenerate optima, with
    // several optimal u, have measure zero).
    let mut compared = 0;
    for x in &states.random {
        let Some((u, c)) = r.implicit(x) else { break };
        compared += 1;
        let out = (law.c_eval)(x.as_slice());
        let tol = |v: f64| {
            if law.float {
                bound(law, lipschitz, x, v)
            } else {
                1e-7
            }
        };
        for (a, b) in out.u.iter().zip(u.iter()) {
            assert!(
                (a - b).abs() <= tol(*b),
                "{}: at x = {x:?} the emitted C gives u = {:?}, the implicit LP {u}",
                law.name,
                out.u
            );
        }
        if let (Some(a), Some(b)) = (out.c, c) {
            assert!(
                (a - b).abs() <= tol(b),
                "{}: at x = {x:?} the emitted C gives c* = {a}, the implicit LP {b}",
                law.name
            );
        }
    }
    assert_eq!(
        compared, RANDOM_STATES,
        "{}: no implicit form to compare with",
        law.name
    );
    states.count()
}

fn emitted_code_equals_in_process_and_implicit_law(law: &EmittedLaw) {
    let n = check_law(law);
    assert!(n >= 10_000, "{}: only {n} states", law.name);
}

icgen_equivalence::include_per_law_tests!();
per_law_tests!(emitted_code_equals_in_process_and_implicit_law);
