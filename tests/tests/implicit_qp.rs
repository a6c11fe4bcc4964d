//! The emitted implicit QP laws (MPC and interpolation via QP), C through bindgen and
//! Rust, against the in-process implicit law (the QP solved by icgen's dual active-set
//! method in normalised units, as `icgen simulate` does), per law:
//!
//! - 10,000 random domain states, cold: u equal to the in-process law's to 1e-7 (the
//!   optimum is unique: H is positive definite); C and Rust equal bit for bit; C with a
//!   null workspace equal to C with a fresh one;
//! - warm-started closed loops (MPC: the nominal model it predicts with; interpolation:
//!   time-varying model combinations and disturbances): the warm-started output equal to
//!   a cold solve and to the in-process law warm-started alike, status 0 throughout, the
//!   state in X;
//! - states outside the domain and with NaN or infinities: the documented outputs;
//! - the builds with an iteration cap of 1: the fallbacks as documented (interpolation:
//!   a controller alone that is feasible, else the last controller clamped; MPC: the
//!   shifted sequence, else K x clamped) and their inputs admissible; along a closed loop
//!   of an MPC with terminal ingredients, the shifted sequences keep X.

use icgen::testing::SplitMix64;
use icgen_equivalence::implicit::convex_combination;
use icgen_equivalence::implicit_qp::QpReference;
use icgen_equivalence::{QpEvaluator, QpLaw, QpOutput, QpWarm};
use nalgebra::{DMatrix, DVector};

/// Random domain states per law.
const RANDOM_STATES: usize = 10_000;

/// How far a successor may leave the (normalised) domain: the kernel's QP tolerance and
/// the rounding are some 1e-8; the domain check's slack is 1e-7 relative.
const SUCCESSOR_SLACK: f64 = 1e-7;

fn bits(o: &QpOutput) -> (i32, Vec<u64>, u32) {
    (
        o.status,
        o.u.iter().map(|v| v.to_bits()).collect(),
        o.iterations,
    )
}

fn close(a: &[f64], b: &DVector<f64>, tol: f64) -> bool {
    let scale = 1.0 + b.amax();
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| (x - y).abs() <= tol * scale)
}

/// One domain state through C and Rust (each with its own workspace in `warm`): equal
/// bit for bit, status 0, u equal to the in-process law's from `in_process_warm` to
/// 1e-7. Returns the C output and the in-process working set.
fn check_state(
    l: &QpLaw,
    r: &QpReference,
    x: &DVector<f64>,
    warm: &mut QpWarm,
    in_process_warm: &[usize],
) -> (QpOutput, Vec<usize>) {
    let c_out = (l.c_eval)(x.as_slice(), warm);
    let rust_out = (l.rust_eval)(x.as_slice(), warm);
    let at = || format!("{} at x = {x}", l.name);
    assert_eq!(
        bits(&c_out),
        bits(&rust_out),
        "{}: C {c_out:?} vs Rust {rust_out:?}",
        at()
    );
    assert_eq!(c_out.status, 0, "{}: {c_out:?}", at());
    let s = r
        .implicit(x, in_process_warm)
        .unwrap_or_else(|e| panic!("{}: the in-process law: {e}", at()));
    assert!(
        close(&c_out.u, &s.u, 1e-7),
        "{}: u = {:?} emitted, {} in process",
        at(),
        c_out.u,
        s.u
    );
    (c_out, s.active)
}

/// 10,000 random domain states, each from a fresh workspace (and once with a null one).
fn cold_states_match_the_in_process_law(l: &QpLaw) {
    let r = QpReference::get(l.toml);
    let states = r.random_states(RANDOM_STATES, 0x51ed ^ l.nx as u64);
    let mut iterations = 0u64;
    for x in &states {
        let (out, _) = check_state(l, r, x, &mut QpWarm::default(), &[]);
        iterations += out.iterations as u64;
        assert!(
            out.iterations as usize <= r.emission.iteration_cap,
            "{}",
            l.name
        );
        let null = (l.c_null)(x.as_slice());
        assert_eq!(
            (null.status, &null.u),
            (out.status, &out.u),
            "{}: a null workspace at {x}",
            l.name
        );
    }
    let mean = iterations as f64 / states.len() as f64;
    assert!(
        mean <= r.emission.sample_mean_iterations * 2.0 + 1.0,
        "{}: {mean} working-set changes per cold solve, the generator sampled {}",
        l.name,
        r.emission.sample_mean_iterations
    );
}

/// The successor of x under u: MPC the nominal model (first vertex, no disturbance);
/// interpolation a random combination of the model vertices and of W's vertices.
fn successor(r: &QpReference, x: &DVector<f64>, u: &[f64], rng: &mut SplitMix64) -> DVector<f64> {
    let p = &r.problem;
    let sys = &p.system;
    let u = DVector::from_column_slice(u);
    if r.is_mpc() {
        let v = &sys.model().vertices()[0];
        return &v.a * x + &v.b * &u;
    }
    let lambda: Vec<f64> = sys
        .model()
        .vertices()
        .iter()
        .map(|_| rng.range(0.0, 1.0))
        .collect();
    let total: f64 = lambda.iter().sum();
    let mut a = DMatrix::zeros(p.nx(), p.nx());
    let mut b = DMatrix::zeros(p.nx(), p.nu());
    for (v, li) in sys.model().vertices().iter().zip(&lambda) {
        a += &v.a * (li / total);
        b += &v.b * (li / total);
    }
    let mut next = &a * x + &b * &u;
    if let Some(d) = sys.model().disturbance() {
        next += d.d() * convex_combination(&r.w_vertices, rng);
    }
    next
}

/// Closed loops from random domain states, through the emitted C and Rust each with its
/// own warm-started workspace: every step as `check_state` (with the in-process law
/// warm-started from its own previous working set), equal to a cold solve to 1e-9, the
/// state in X. An MPC without terminal ingredients may leave its feasible set: the loop
/// then ends with status 1 where the in-process QP is infeasible too.
fn warm_closed_loops_match_cold_solves(l: &QpLaw) {
    let r = QpReference::get(l.toml);
    let sys = &r.problem.system;
    let mut rng = SplitMix64::new(42);
    let mut steps = 0;
    let mut warm_iterations = 0u64;
    for x0 in r.random_states(12, 7) {
        let mut warm = QpWarm::default();
        let mut active: Vec<usize> = Vec::new();
        let mut x = x0.clone();
        for step in 0..60 {
            let at = format!("{}: from {x0}, step {step}, x = {x}", l.name);
            assert!(sys.x().max_violation(&x) <= 1e-6, "{at}: violates X");
            if r.implicit(&x, &active).is_err() {
                let out = (l.c_eval)(x.as_slice(), &mut warm);
                assert_eq!(out.status, 1, "{at}: infeasible in process, {out:?}");
                assert!(
                    r.emission.horizon > 0 && r.law_n.mpc.as_ref().unwrap().terminal.is_none(),
                    "{at}: only an MPC without terminal set may leave its feasible set"
                );
                break;
            }
            let (out, next_active) = check_state(l, r, &x, &mut warm, &active);
            let cold = (l.c_eval)(x.as_slice(), &mut QpWarm::default());
            assert!(
                close(&out.u, &DVector::from_vec(cold.u.clone()), 1e-9),
                "{at}: warm {:?} vs cold {:?}",
                out.u,
                cold.u
            );
            warm_iterations += out.iterations as u64;
            active = next_active;
            x = successor(r, &x, &out.u, &mut rng);
            steps += 1;
        }
    }
    assert!(steps >= 100, "{}: {steps} steps", l.name);
    let mean = warm_iterations as f64 / steps as f64;
    assert!(
        mean <= r.emission.sample_mean_iterations + 1.0,
        "{}: {mean} working-set changes per warm step, {} per sampled cold start",
        l.name,
        r.emission.sample_mean_iterations
    );
}

/// Outside the domain: status 1 and the documented input (the safe input, or the input
/// of status 4); for an MPC also the states of X where its QP is infeasible; NaN and
/// infinities: status 2, the safe input. A domain state after them is solved as usual.
fn outside_and_non_finite_states_get_the_documented_outputs(l: &QpLaw) {
    let r = QpReference::get(l.toml);
    let safe = &r.problem.codegen.safe_input;
    let mut outside = r.outside_states(11);
    if r.is_mpc() {
        let infeasible: Vec<DVector<f64>> = icgen::control::ray_samples(&r.domain_n, 400, 5)
            .iter()
            .map(|xn| r.user_state(xn))
            .filter(|x| r.implicit(x, &[]).is_err())
            .take(50)
            .collect();
        outside.extend(infeasible);
    }
    let evaluators: [(&str, QpEvaluator); 2] = [("C", l.c_eval), ("Rust", l.rust_eval)];
    for (target, eval) in evaluators {
        let mut warm = QpWarm::default();
        for x in &outside {
            let out = eval(x.as_slice(), &mut warm);
            let want = r.outside_input(x);
            assert_eq!(out.status, 1, "{} {target} at {x}: {out:?}", l.name);
            assert!(
                close(&out.u, &want, 1e-12),
                "{} {target} at {x}: u = {:?}, documented {want}",
                l.name,
                out.u
            );
        }
        for x in r.non_finite_states() {
            let out = eval(&x, &mut warm);
            assert_eq!(
                (out.status, &out.u),
                (2, &safe.iter().copied().collect::<Vec<f64>>()),
                "{} {target} at {x:?}",
                l.name
            );
        }
        let x = &r.random_states(1, 3)[0];
        let out = eval(x.as_slice(), &mut warm);
        let s = r.implicit(x, &[]).unwrap();
        assert!(
            out.status == 0 && close(&out.u, &s.u, 1e-7),
            "{} {target}",
            l.name
        );
    }
}

/// What the cap-1 build returned at x is what the status says: 0 the optimum; 3 (an
/// interpolation) the input of a controller alone that is feasible there, admissible;
/// 3 (an MPC) an input in U; 4 the input of status 4, and (interpolation) no controller
/// alone feasible.
fn check_capped_output(l: &QpLaw, r: &QpReference, x: &DVector<f64>, out: &QpOutput, at: &str) {
    let u = DVector::from_vec(out.u.clone());
    match out.status {
        0 => {
            let s = r.implicit(x, &[]).unwrap();
            assert!(close(&out.u, &s.u, 1e-7), "{at}: u = {u}, optimum {}", s.u);
        }
        3 if !r.is_mpc() => {
            let singles = r.feasible_single_controllers(x, 1e-8);
            assert!(
                singles.iter().any(|v| close(&out.u, v, 1e-9)),
                "{at}: status 3 with u = {u}, feasible controllers alone give {singles:?}"
            );
        }
        3 => {}
        4 => {
            assert!(
                close(&out.u, &r.simple_input(x), 1e-12),
                "{at}: status 4 with u = {u}, documented {}",
                r.simple_input(x)
            );
            assert!(
                r.feasible_single_controllers(x, 1e-9).is_empty(),
                "{at}: status 4 although a controller alone is feasible"
            );
        }
        s => panic!("{at}: status {s} at a domain state ({})", l.name),
    }
    if let Some(why) = r.inadmissible(x, &u, SUCCESSOR_SLACK) {
        assert!(out.status == 4, "{at}: status {}, but {why}", out.status);
    }
}

/// The builds with an iteration cap of 1, cold at random domain states (C and Rust bit
/// for bit) and along closed loops (C; the first step by the uncapped build, whose
/// workspace the capped build continues from).
fn capped_builds_take_the_documented_fallbacks(l: &QpLaw) {
    let (Some(c_capped), Some(rust_capped)) = (l.c_capped, l.rust_capped) else {
        return;
    };
    let r = QpReference::get(l.toml);
    let sys = &r.problem.system;
    let mut statuses = [0usize; 5];
    for x in r.random_states(2000, 17) {
        let out = c_capped(x.as_slice(), &mut QpWarm::default());
        let rust = rust_capped(x.as_slice(), &mut QpWarm::default());
        assert_eq!(bits(&out), bits(&rust), "{}: C vs Rust at {x}", l.name);
        check_capped_output(l, r, &x, &out, &format!("{} cold at {x}", l.name));
        statuses[out.status as usize] += 1;
    }
    assert!(
        statuses[3] + statuses[4] > 0,
        "{}: the cap of 1 never bound ({statuses:?})",
        l.name
    );
    let mut rng = SplitMix64::new(8);
    let terminal = r.law_n.mpc.as_ref().is_some_and(|m| m.terminal.is_some());
    let mut loop_statuses = [0usize; 5];
    for x0 in r.random_states(8, 9) {
        let mut warm = QpWarm::default();
        let first = (l.c_eval)(x0.as_slice(), &mut warm);
        assert_eq!(first.status, 0, "{}", l.name);
        let mut x = successor(r, &x0, &first.u, &mut rng);
        for step in 0..40 {
            let at = format!("{}: capped loop from {x0}, step {step}, x = {x}", l.name);
            if r.is_mpc() && !terminal && r.implicit(&x, &[]).is_err() {
                break;
            }
            let out = c_capped(x.as_slice(), &mut warm);
            assert!(out.status != 1, "{at}: {out:?}");
            check_capped_output(l, r, &x, &out, &at);
            if r.is_mpc() && terminal {
                // The shifted sequences of an MPC with terminal ingredients stay feasible
                // for the nominal model: no status 4, X held.
                assert!(out.status != 4, "{at}: {out:?}");
            }
            assert!(sys.x().max_violation(&x) <= 1e-6, "{at}: violates X");
            loop_statuses[out.status as usize] += 1;
            x = successor(r, &x, &out.u, &mut rng);
        }
    }
    assert!(
        loop_statuses[3] > 0 || !r.is_mpc(),
        "{}: no fallback along the capped loops ({loop_statuses:?})",
        l.name
    );
}

icgen_equivalence::include_per_law_tests!();

mod cold {
    use super::*;
    per_qp_law_tests!(cold_states_match_the_in_process_law);
}

mod warm {
    use super::*;
    per_qp_law_tests!(warm_closed_loops_match_cold_solves);
}

mod outside {
    use super::*;
    per_qp_law_tests!(outside_and_non_finite_states_get_the_documented_outputs);
}

mod capped {
    use super::*;
    per_qp_law_tests!(capped_builds_take_the_documented_fallbacks);
}

/// The implicit QP laws the suite generates: the shipped implicit MPC, implicit variants
/// of MPC and QP-interpolation examples, an MPC of an input-output plant, and random
/// plants.
#[test]
fn every_emittable_implicit_qp_law_is_generated() {
    let names: Vec<&str> = icgen_equivalence::QP_LAWS.iter().map(|l| l.name).collect();
    assert_eq!(
        names,
        [
            "ex5_5",
            "sect7_2_mpc",
            "ex4_1_mpc_implicit",
            "ex4_4_implicit",
            "ex5_3_implicit",
            "ex5_4_implicit",
            "ex5_5_full",
            "io_mpc",
            "mpc_diamond",
            "qpi_diamond",
            "random3_mpc",
            "random4_mpc",
            "random3_qpi"
        ]
    );
    assert_eq!(
        icgen_equivalence::QP_LAWS
            .iter()
            .filter(|l| l.c_capped.is_some())
            .count(),
        4
    );
}
