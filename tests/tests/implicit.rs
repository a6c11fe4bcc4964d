//! The emitted implicit (LP) laws, C through bindgen and Rust, against the in-process
//! implicit law (LP (4.10) solved by icgen's simplex method in normalised units, as
//! `icgen simulate` does) and against the generator's in-process version of the
//! kernels' method (`icgen::opt::embedded_lp`), per law:
//!
//! - 10,000 random domain states, cold: c* equal to the in-process LP's to 1e-7; u equal
//!   to 1e-7 where the two split x alike, and where they do not, the emitted split is
//!   proven a second optimum (it is feasible with the same c*) and its u admissible (in
//!   U, every successor in the domain); C and Rust equal bit for bit; the same pivots to
//!   the same basis as the in-process method (for a vertex outer controller also those
//!   of vertex control's LP (3.46)); vertex control over the stored vertices may pick
//!   another convex combination than the in-process law's triangulation where a facet of
//!   C_N has more than nx vertices: there its u must be admissible;
//! - warm-started closed loops (time-varying model combinations, disturbances): the same
//!   checks at every step, status 0 throughout;
//! - states outside the domain and with NaN or infinities: the documented outputs;
//! - the builds with an iteration cap of 1: the solver fallback (status 3, the outer
//!   controller alone, c = 1) where a pivot more was needed, the LP's answer otherwise.

use icgen::opt::embedded_lp::KernelOutcome;
use icgen::opt::vertex_lp::VertexOutcome;
use icgen::testing::SplitMix64;
use icgen_equivalence::implicit::{convex_combination, DomainStates, LpReference, VertexReference};
use icgen_equivalence::{LpEvaluator, LpLaw, LpOutput, LpWarm};
use nalgebra::{DMatrix, DVector};

/// Random domain states per law.
const RANDOM_STATES: usize = 10_000;

/// How far a successor may leave the (normalised) domain: the kernel's LP tolerance and
/// the rounding are some 1e-9; the domain check's slack is 1e-7 relative.
const SUCCESSOR_SLACK: f64 = 1e-7;

fn bits(o: &LpOutput) -> (i32, Vec<u64>, u64, u32, u32) {
    (
        o.status,
        o.u.iter().map(|v| v.to_bits()).collect(),
        o.c.to_bits(),
        o.pivots,
        o.vertex_pivots,
    )
}

/// How the emitted input at a state related to the in-process law's.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Agreement {
    /// The same u to 1e-7.
    Same,
    /// Another optimal split of LP (4.10), its u admissible.
    SecondOptimum,
    /// The same split, another convex combination of vertex control (a facet of C_N with
    /// more than nx vertices), its u admissible.
    OtherVertexCombination,
}

/// One state of the domain: the emitted C and Rust from `warm` (updated), checked
/// against the in-process LP and the in-process kernel method. Returns the C output and
/// how it agreed with the in-process law.
fn check_state(
    l: &LpLaw,
    r: &LpReference,
    x: &DVector<f64>,
    warm_c: &mut LpWarm,
    warm_rust: &mut LpWarm,
) -> (LpOutput, Agreement) {
    let start: Option<Vec<usize>> =
        (!warm_c.basis.is_empty()).then(|| warm_c.basis.iter().map(|&b| b as usize).collect());
    let vertex_start: Option<Vec<usize>> = (!warm_c.vertex_basis.is_empty())
        .then(|| warm_c.vertex_basis.iter().map(|&b| b as usize).collect());
    let vertex_before = warm_c.vertex_basis.clone();
    let c_out = (l.c_eval)(x.as_slice(), warm_c);
    let rust_out = (l.rust_eval)(x.as_slice(), warm_rust);
    let at = || format!("{} at x = {x}", l.name);
    assert_eq!(
        bits(&c_out),
        bits(&rust_out),
        "{}: C {c_out:?} vs Rust {rust_out:?}",
        at()
    );
    assert_eq!(warm_c.basis, warm_rust.basis, "{}: bases", at());
    assert_eq!(
        warm_c.vertex_basis,
        warm_rust.vertex_basis,
        "{}: vertex control's bases",
        at()
    );
    assert_eq!(c_out.status, 0, "{}: {c_out:?}", at());
    let s = r.implicit(x);
    assert!(
        (c_out.c - s.c).abs() <= 1e-7,
        "{}: c* = {} emitted, {} in process",
        at(),
        c_out.c,
        s.c
    );
    let u = DVector::from_vec(c_out.u.clone());
    let z = match r.replica(x, start.as_deref()) {
        None => {
            // Ω_max: u = K x, no pivot.
            assert_eq!((c_out.pivots, c_out.vertex_pivots), (0, 0), "{}", at());
            assert!((&u - &s.u).amax() <= 1e-9, "{}: u = {u} vs {}", at(), s.u);
            if !vertex_before.is_empty() {
                assert_eq!(warm_c.vertex_basis, vertex_before, "{}", at());
            }
            return (c_out, Agreement::Same);
        }
        Some(KernelOutcome::Optimal { z, basis, pivots }) => {
            let basis: Vec<u32> = basis.iter().map(|&b| b as u32).collect();
            assert_eq!(
                (&basis, pivots as u32),
                (&warm_c.basis, c_out.pivots),
                "{}: the in-process method's basis and pivots",
                at()
            );
            z
        }
        Some(other) => panic!("{}: the in-process method: {other:?}", at()),
    };
    // Vertex control's LP at r': the in-process method's basis and pivots.
    let n = r.problem.nx();
    if r.vertex.is_some() && z[n].clamp(0.0, 1.0) > r.problem.tol.feasibility() {
        match r.vertex_replica(&z[..n], vertex_start.as_deref()) {
            VertexOutcome::Optimal { basis, pivots, .. } => {
                let basis: Vec<u32> = basis.iter().map(|&b| b as u32).collect();
                assert_eq!(
                    (&basis, pivots as u32),
                    (&warm_c.vertex_basis, c_out.vertex_pivots),
                    "{}: vertex control's basis and pivots",
                    at()
                );
            }
            other => panic!("{}: vertex control's LP in process: {other:?}", at()),
        }
    }
    // The emitted u is the kernels' input at their LP point.
    let u_z = r
        .input_at(x, &z, vertex_start.as_deref())
        .unwrap_or_else(|| panic!("{}: vertex control's LP failed in process", at()));
    assert!(
        (&u - &u_z).amax() <= 1e-12 * (1.0 + u.amax()),
        "{}: u = {u}, at the LP point {u_z}",
        at()
    );
    if (&u - &s.u).amax() <= 1e-7 {
        return (c_out, Agreement::Same);
    }
    // Two different inputs: both splits must be optimal (the same c* to 1e-7, and the
    // emitted LP point feasible: every row within the kernel's tolerance), the split
    // points different, and the emitted input admissible.
    let b = r.lp.rhs(r.normalise(x).as_slice());
    let lp = r.lp.basis_lp();
    for (i, bi) in b.iter().enumerate() {
        let v: f64 = lp.row(i).iter().zip(&z).map(|(a, zj)| a * zj).sum();
        assert!(
            v - bi <= 1e-8,
            "{}: the emitted LP point violates row {i}",
            at()
        );
    }
    let r_emitted = DVector::from_column_slice(&z[..n]);
    let same_split = (&r_emitted - &s.r_v).amax() <= 1e-9;
    assert!(
        !same_split || r.vertex.is_some(),
        "{}: the same split {r_emitted}, yet u = {u} vs {}",
        at(),
        s.u
    );
    if let Some(why) = r.inadmissible(x, &u, SUCCESSOR_SLACK) {
        panic!("{}: another optimum ({same_split}), but {why}", at());
    }
    if same_split {
        (c_out, Agreement::OtherVertexCombination)
    } else {
        (c_out, Agreement::SecondOptimum)
    }
}

/// 10,000 random domain states, each from a fresh workspace (the cold basis).
fn cold_states_match_the_in_process_lp(l: &LpLaw) {
    let r = LpReference::get(l.toml);
    let states = r.random_states(RANDOM_STATES, 0x1c9e ^ l.nx as u64);
    let mut second_optima = 0;
    for x in &states {
        let agreement = check_state(l, r, x, &mut LpWarm::default(), &mut LpWarm::default()).1;
        if agreement == Agreement::SecondOptimum {
            second_optima += 1;
        }
    }
    // A second optimum needs a degenerate LP at x: rare at random states, never most.
    assert!(
        second_optima * 10 < states.len(),
        "{}: {second_optima} of {} states had a second optimum",
        l.name,
        states.len()
    );
}

/// Closed loops from states near the domain's boundary, through the emitted C and Rust
/// each with its own warm-started workspace: every step checked as above, status 0, the
/// state in X and in the domain, c* non-increasing for a single nominal model without
/// disturbance (Theorem 4.2).
fn warm_closed_loops_match_the_in_process_lp(l: &LpLaw) {
    let r = LpReference::get(l.toml);
    let p = &r.problem;
    let sys = &p.system;
    let mut rng = SplitMix64::new(42);
    let lyapunov = sys.model().vertices().len() == 1 && sys.model().disturbance().is_none();
    let mut steps = 0;
    let mut warm_pivots = 0u64;
    for x0 in r.ray_states(12, 7, 0.999) {
        let (mut warm_c, mut warm_rust) = (LpWarm::default(), LpWarm::default());
        let mut x = x0.clone();
        let mut last_c = f64::INFINITY;
        for step in 0..60 {
            let (out, _) = check_state(l, r, &x, &mut warm_c, &mut warm_rust);
            warm_pivots += out.pivots as u64;
            let at = format!("{}: from {x0}, step {step}, x = {x}", l.name);
            assert!(sys.x().max_violation(&x) <= 1e-6, "{at}: violates X");
            assert!(r.in_domain(&x), "{at}: outside the domain");
            if lyapunov {
                assert!(
                    out.c <= last_c + 1e-7,
                    "{at}: c* rose {last_c} -> {}",
                    out.c
                );
            }
            last_c = out.c;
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
            let u = DVector::from_vec(out.u.clone());
            let mut next = &a * &x + &b * &u;
            if let Some(d) = sys.model().disturbance() {
                next += d.d() * convex_combination(&r.w_vertices, &mut rng);
            }
            x = next;
            steps += 1;
        }
    }
    assert!(steps >= 600, "{}: {steps} steps", l.name);
    // Warm starts along a trajectory need far fewer pivots than the cap.
    let mean = warm_pivots as f64 / steps as f64;
    assert!(
        mean < r.emission.iteration_cap as f64 / 4.0,
        "{}: {mean} pivots per warm step",
        l.name
    );
}

/// Outside the domain: status 1, the documented input (the outer controller alone, or
/// the safe input), c = 1, the workspace's basis untouched; NaN and infinities: status
/// 2, the safe input.
fn outside_and_non_finite_states_get_the_documented_outputs(l: &LpLaw) {
    let r = LpReference::get(l.toml);
    let evaluators: [(&str, LpEvaluator); 2] = [("C", l.c_eval), ("Rust", l.rust_eval)];
    for (target, eval) in evaluators {
        let mut warm = LpWarm::default();
        eval(r.random_states(1, 3)[0].as_slice(), &mut warm);
        let kept = warm.clone();
        for x in r.outside_states(11) {
            assert!(!r.in_domain(&x), "{}: {x} should be outside", l.name);
            let out = eval(x.as_slice(), &mut warm);
            let want = r.outside_input(&x);
            // (With the domain test implied by the LP, a state inside the box runs the LP
            // before its domain rows are tested: pivots are not 0 then.)
            assert_eq!(
                (out.status, out.c),
                (1, 1.0),
                "{} ({target}) at {x}",
                l.name
            );
            assert!(
                (DVector::from_vec(out.u.clone()) - &want).amax() <= 1e-12 * (1.0 + want.amax()),
                "{} ({target}) at {x}: u = {:?}, expected {want}",
                l.name,
                out.u
            );
            assert!(out.u.iter().all(|v| v.is_finite()));
            assert!(
                r.problem
                    .system
                    .u()
                    .max_violation(&DVector::from_vec(out.u.clone()))
                    <= 1e-12
            );
            assert_eq!(warm, kept, "{} ({target}): the workspace changed", l.name);
        }
        // Around the boundary, within and just beyond the domain test's slack: status 1
        // exactly where the kernels' domain test fails (whether it runs before the LP or,
        // implied by the LP, after a failed one), else 0 (or 3 where the LP has no point
        // within its tolerance, in the slack band).
        for (k, fraction) in [
            1.0 - 1e-9,
            1.0,
            1.0 + 1e-9,
            1.0 + 1e-8,
            1.0 + 1e-7,
            1.0 + 1e-6,
        ]
        .iter()
        .enumerate()
        {
            for x in r.ray_states(50, 100 + k as u64, *fraction) {
                let out = eval(x.as_slice(), &mut LpWarm::default());
                if r.in_domain(&x) {
                    assert!(
                        out.status == 0 || out.status == 3,
                        "{} ({target}) at {x} (in the domain): {out:?}",
                        l.name
                    );
                } else {
                    assert_eq!(out.status, 1, "{} ({target}) at {x} (outside)", l.name);
                }
            }
        }
        for x in r.non_finite_states() {
            let out = eval(&x, &mut warm);
            assert_eq!(
                (out.status, out.c),
                (2, 1.0),
                "{} ({target}) at {x:?}",
                l.name
            );
            assert_eq!(
                out.u,
                r.problem.codegen.safe_input.as_slice().to_vec(),
                "{} ({target})",
                l.name
            );
            assert_eq!(warm, kept);
        }
    }
}

/// The builds with an iteration cap of 1: where the cold basis needs more than one
/// pivot, the solver fallback (status 3, the outer controller alone, c = 1, the workspace back at the
/// cold basis); where it needs at most one, the LP's answer. C and Rust alike.
fn capped_builds_fall_back_to_the_outer_controller(l: &LpLaw) {
    let (Some(c_capped), Some(rust_capped)) = (l.c_capped, l.rust_capped) else {
        return;
    };
    let r = LpReference::get(l.toml);
    let cold: Vec<u32> = r.lp.cold_basis.iter().map(|&b| b as u32).collect();
    let (mut fallbacks, mut solved) = (0, 0);
    for x in r.random_states(2000, 17) {
        let Some(outcome) = r.replica(&x, None) else {
            continue;
        };
        let KernelOutcome::Optimal { pivots, .. } = outcome else {
            panic!("{}: {outcome:?} at {x}", l.name);
        };
        let mut warm_c = LpWarm::default();
        let mut warm_rust = LpWarm::default();
        let c_out = c_capped(x.as_slice(), &mut warm_c);
        let rust_out = rust_capped(x.as_slice(), &mut warm_rust);
        assert_eq!(bits(&c_out), bits(&rust_out), "{} at {x}", l.name);
        if pivots <= 1 {
            solved += 1;
            assert_eq!(c_out.status, 0, "{} at {x}", l.name);
            assert!(
                (c_out.c - r.implicit(&x).c).abs() <= 1e-7,
                "{} at {x}",
                l.name
            );
        } else {
            fallbacks += 1;
            assert_eq!((c_out.status, c_out.c), (3, 1.0), "{} at {x}", l.name);
            let want = r.outer_alone(&x, None);
            assert!(
                (DVector::from_vec(c_out.u.clone()) - &want).amax() <= 1e-12 * (1.0 + want.amax()),
                "{} at {x}: u = {:?}, expected the outer controller alone, {want}",
                l.name,
                c_out.u
            );
            assert_eq!(
                warm_c.basis, cold,
                "{}: the workspace was not reset",
                l.name
            );
            assert_eq!(warm_c.vertex_basis, warm_rust.vertex_basis, "{}", l.name);
            // The fallback is admissible: the outer controller keeps Ω_s invariant.
            let u = DVector::from_vec(c_out.u.clone());
            if let Some(why) = r.inadmissible(&x, &u, SUCCESSOR_SLACK) {
                panic!("{} at {x}: the fallback is not admissible: {why}", l.name);
            }
        }
    }
    assert!(fallbacks > 100, "{}: {fallbacks} fallbacks", l.name);
    assert!(solved > 0, "{}: no state solved within the cap", l.name);
}

/// One state of a vertex law's domain: the emitted C and Rust from `warm` (updated),
/// equal bit for bit, status 0, the same basis, pivots and u as the in-process version
/// of the kernels' method, the gauge its Σβ (at most 1); u admissible (in U, every
/// successor in C_N for every model vertex and disturbance vertex). Returns the C output
/// and whether u equals the in-process law's (the triangulation's cone: where the optimum
/// of (3.46) is unique they must agree; where a facet of C_N has more than nx vertices
/// the LP may pick another convex combination).
fn check_vertex_state(
    l: &LpLaw,
    r: &VertexReference,
    x: &DVector<f64>,
    warm_c: &mut LpWarm,
    warm_rust: &mut LpWarm,
) -> (LpOutput, bool) {
    let start: Option<Vec<usize>> =
        (!warm_c.basis.is_empty()).then(|| warm_c.basis.iter().map(|&b| b as usize).collect());
    let c_out = (l.c_eval)(x.as_slice(), warm_c);
    let rust_out = (l.rust_eval)(x.as_slice(), warm_rust);
    let at = || format!("{} at x = {x}", l.name);
    assert_eq!(
        bits(&c_out),
        bits(&rust_out),
        "{}: C {c_out:?} vs Rust {rust_out:?}",
        at()
    );
    assert_eq!(warm_c.basis, warm_rust.basis, "{}: bases", at());
    assert_eq!(c_out.status, 0, "{}: {c_out:?}", at());
    let VertexOutcome::Optimal {
        u: u_n,
        beta,
        basis,
        pivots,
    } = r.replica(x, start.as_deref())
    else {
        panic!("{}: the in-process method failed", at());
    };
    let basis: Vec<u32> = basis.iter().map(|&b| b as u32).collect();
    assert_eq!(
        (&basis, pivots as u32),
        (&warm_c.basis, c_out.pivots),
        "{}: the in-process method's basis and pivots",
        at()
    );
    let u = DVector::from_vec(c_out.u.clone());
    let u_kernel = r
        .kernel_input(&u_n)
        .unwrap_or_else(|| panic!("{}: the in-process method's u = {u_n:?} leaves U", at()));
    assert!(
        (&u - &u_kernel).amax() <= 1e-12 * (1.0 + u.amax()),
        "{}: u = {u}, in-process method {u_kernel}",
        at()
    );
    let gauge: f64 = beta.iter().map(|b| b.max(0.0)).sum();
    assert!(
        (c_out.c - gauge).abs() <= 1e-12 && c_out.c <= 1.0 + 1e-7,
        "{}: gauge {} vs Σβ = {gauge}",
        at(),
        c_out.c
    );
    if let Some(why) = r.inadmissible(x, &u, SUCCESSOR_SLACK) {
        panic!("{}: {why}", at());
    }
    let same = (&u - &r.in_process(x)).amax() <= 1e-7;
    (c_out, same)
}

/// 10,000 random states of C_N, each from a fresh workspace (the cold basis).
fn vertex_cold_states_match_the_in_process_law(l: &LpLaw) {
    let r = VertexReference::get(l.toml);
    let states = r.random_states(RANDOM_STATES, 0x3a46 ^ l.nx as u64);
    let mut same = 0;
    for x in &states {
        if check_vertex_state(l, r, x, &mut LpWarm::default(), &mut LpWarm::default()).1 {
            same += 1;
        }
    }
    // The triangulation's cone law and (3.46) differ only where a facet of C_N has more
    // than nx vertices; never where every facet is a simplex.
    let simplicial = r.vc_n.cones.len() == r.domain_n.n_rows();
    assert!(
        !simplicial || same == states.len(),
        "{}: {} of {} states differ from the in-process law on simplicial facets",
        l.name,
        states.len() - same,
        states.len()
    );
    assert!(
        same > 0,
        "{}: no state agreed with the in-process law",
        l.name
    );
}

/// Closed loops from states near the boundary of C_N (random model combinations and
/// disturbances), each with its own warm-started workspace: every step checked as above,
/// the state in X and in C_N, status 0; warm starts need few pivots.
fn vertex_warm_closed_loops_match_the_in_process_law(l: &LpLaw) {
    let r = VertexReference::get(l.toml);
    let p = &r.problem;
    let sys = &p.system;
    let mut rng = SplitMix64::new(43);
    let (mut steps, mut warm_pivots, mut cold_pivots) = (0, 0u64, 0u64);
    let nominal = sys.model().vertices().len() == 1 && sys.model().disturbance().is_none();
    for x0 in r.ray_states(12, 7, 0.999) {
        let (mut warm_c, mut warm_rust) = (LpWarm::default(), LpWarm::default());
        let mut x = x0.clone();
        let mut last_gauge = f64::INFINITY;
        for step in 0..60 {
            let (out, _) = check_vertex_state(l, r, &x, &mut warm_c, &mut warm_rust);
            if step > 0 {
                warm_pivots += out.pivots as u64;
                if let VertexOutcome::Optimal { pivots, .. } = r.replica(&x, None) {
                    cold_pivots += pivots as u64;
                }
            }
            let at = format!("{}: from {x0}, step {step}, x = {x}", l.name);
            assert!(sys.x().max_violation(&x) <= 1e-6, "{at}: violates X");
            assert!(r.in_domain(&x), "{at}: outside C_N");
            // The gauge is vertex control's Lyapunov function: it does not increase for a
            // single nominal model without disturbance.
            if nominal {
                assert!(
                    out.c <= last_gauge + 1e-9,
                    "{at}: the gauge rose {last_gauge} -> {}",
                    out.c
                );
            }
            last_gauge = out.c;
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
            let u = DVector::from_vec(out.u.clone());
            let mut next = &a * &x + &b * &u;
            if let Some(d) = sys.model().disturbance() {
                next += d.d() * convex_combination(&r.w_vertices, &mut rng);
            }
            x = next;
            steps += 1;
        }
    }
    assert!(steps >= 600, "{}: {steps} steps", l.name);
    // Warm starts are not always cheaper here: the previous step's basis is a facet cone
    // of C_N, and a vertex controller may move the state across many facets in a step
    // (random3_vertex_law: some 16 pivots warm against 9 cold per step, ex3_4: 0.5
    // against 2). Bounded by the cap either way; a regression would show here.
    let mean = warm_pivots as f64 / steps as f64;
    let cold_mean = cold_pivots as f64 / steps as f64;
    assert!(
        mean < r.emission.iteration_cap as f64 / 2.0 && mean <= 2.0 * cold_mean + 1.0,
        "{}: {mean} pivots per warm step, {cold_mean} cold",
        l.name
    );
}

/// Outside C_N: status 1, the documented input, coefficient 1, the workspace untouched;
/// around the boundary status 1 exactly where the kernels' domain test fails; NaN and
/// infinities: status 2, the safe input.
fn vertex_outside_and_non_finite_states_get_the_documented_outputs(l: &LpLaw) {
    let r = VertexReference::get(l.toml);
    let evaluators: [(&str, LpEvaluator); 2] = [("C", l.c_eval), ("Rust", l.rust_eval)];
    for (target, eval) in evaluators {
        let mut warm = LpWarm::default();
        eval(r.random_states(1, 3)[0].as_slice(), &mut warm);
        let kept = warm.clone();
        for x in r.outside_states(11) {
            assert!(!r.in_domain(&x), "{}: {x} should be outside", l.name);
            let out = eval(x.as_slice(), &mut warm);
            let want = r.outside_input(&x);
            assert_eq!(
                (out.status, out.c),
                (1, 1.0),
                "{} ({target}) at {x}",
                l.name
            );
            assert!(
                (DVector::from_vec(out.u.clone()) - &want).amax() <= 1e-12 * (1.0 + want.amax()),
                "{} ({target}) at {x}: u = {:?}, expected {want}",
                l.name,
                out.u
            );
            assert!(
                r.problem
                    .system
                    .u()
                    .max_violation(&DVector::from_vec(out.u.clone()))
                    <= 1e-12
            );
            assert_eq!(warm, kept, "{} ({target}): the workspace changed", l.name);
        }
        for (k, fraction) in [
            1.0 - 1e-9,
            1.0,
            1.0 + 1e-9,
            1.0 + 1e-8,
            1.0 + 1e-7,
            1.0 + 1e-6,
        ]
        .iter()
        .enumerate()
        {
            for x in r.ray_states(50, 100 + k as u64, *fraction) {
                let out = eval(x.as_slice(), &mut LpWarm::default());
                let want = if r.in_domain(&x) { 0 } else { 1 };
                assert_eq!(out.status, want, "{} ({target}) at {x}: {out:?}", l.name);
            }
        }
        for x in r.non_finite_states() {
            let out = eval(&x, &mut warm);
            assert_eq!(
                (out.status, out.c),
                (2, 1.0),
                "{} ({target}) at {x:?}",
                l.name
            );
            assert_eq!(
                out.u,
                r.problem.codegen.safe_input.as_slice().to_vec(),
                "{} ({target})",
                l.name
            );
            assert_eq!(warm, kept);
        }
    }
}

/// The builds with an iteration cap of 1: where the cold basis needs at most one pivot,
/// the LP's answer; where it needs more, the fallback (status 3, the safe input,
/// coefficient 1, the workspace back at the cold basis) after the warm and the cold run.
/// And from a warm basis far from the optimum (the optimal basis at -x) where the cold
/// basis needs at most one pivot: the warm run hits the cap, the cold run answers.
fn vertex_capped_builds_fall_back_to_the_safe_input(l: &LpLaw) {
    let (Some(c_capped), Some(rust_capped)) = (l.c_capped, l.rust_capped) else {
        return;
    };
    let r = VertexReference::get(l.toml);
    let cold: Vec<u32> = r.vertex.cold_basis.iter().map(|&b| b as u32).collect();
    let (mut fallbacks, mut solved, mut retried) = (0, 0, 0);
    let both = |x: &DVector<f64>, warm: &LpWarm| {
        let (mut warm_c, mut warm_rust) = (warm.clone(), warm.clone());
        let c_out = c_capped(x.as_slice(), &mut warm_c);
        let rust_out = rust_capped(x.as_slice(), &mut warm_rust);
        assert_eq!(bits(&c_out), bits(&rust_out), "{} at {x}", l.name);
        assert_eq!(warm_c, warm_rust, "{} at {x}", l.name);
        (c_out, warm_c)
    };
    for x in r.random_states(2000, 17) {
        let VertexOutcome::Optimal {
            u, basis, pivots, ..
        } = r.replica(&x, None)
        else {
            panic!("{}: the in-process method failed at {x}", l.name);
        };
        let (c_out, warm) = both(&x, &LpWarm::default());
        if pivots <= 1 {
            solved += 1;
            assert_eq!(c_out.status, 0, "{} at {x}", l.name);
            let want = r
                .kernel_input(&u)
                .expect("an admissible vertex control input");
            assert!(
                (DVector::from_vec(c_out.u.clone()) - &want).amax() <= 1e-12 * (1.0 + want.amax()),
                "{} at {x}",
                l.name
            );
            let basis: Vec<u32> = basis.iter().map(|&b| b as u32).collect();
            assert_eq!(warm.basis, basis, "{} at {x}", l.name);
            // From the optimum at -x: when that run needs more than one pivot, it fails and
            // the cold run answers, with the pivots of both.
            let VertexOutcome::Optimal { basis: far, .. } = r.replica(&-&x, None) else {
                continue;
            };
            let far_warm = LpWarm {
                basis: far.iter().map(|&b| b as u32).collect(),
                ..LpWarm::default()
            };
            let (out, after) = both(&x, &far_warm);
            assert_eq!(out.status, 0, "{} at {x} from {far:?}", l.name);
            // The same run without the cap: more than one pivot means the capped warm run
            // failed after its one pivot and the cold run answered.
            let uncapped = r.vertex.solve(r.normalise(&x).as_slice(), Some(&far));
            let VertexOutcome::Optimal {
                pivots: warm_pivots,
                ..
            } = uncapped
            else {
                panic!("{} at {x}: the warm in-process run failed", l.name);
            };
            if warm_pivots > 1 {
                retried += 1;
                assert_eq!(out.pivots, 1 + pivots as u32, "{} at {x}", l.name);
                assert_eq!(
                    after.basis, basis,
                    "{} at {x}: the cold run's basis",
                    l.name
                );
                assert!(
                    (DVector::from_vec(out.u.clone()) - &want).amax()
                        <= 1e-12 * (1.0 + want.amax()),
                    "{} at {x} from {far:?}",
                    l.name
                );
            } else if let Some(why) =
                r.inadmissible(&x, &DVector::from_vec(out.u.clone()), SUCCESSOR_SLACK)
            {
                panic!("{} at {x} from {far:?}: {why}", l.name);
            }
        } else {
            fallbacks += 1;
            assert_eq!((c_out.status, c_out.c), (3, 1.0), "{} at {x}", l.name);
            assert_eq!(
                c_out.u,
                r.problem.codegen.safe_input.as_slice().to_vec(),
                "{} at {x}",
                l.name
            );
            assert_eq!(warm.basis, cold, "{}: the workspace was not reset", l.name);
        }
    }
    assert!(fallbacks > 100, "{}: {fallbacks} fallbacks", l.name);
    assert!(solved > 0, "{}: no state solved within the cap", l.name);
    assert!(
        retried > 0,
        "{}: no warm run failed before a cold one",
        l.name
    );
}

icgen_equivalence::include_per_law_tests!();

mod cold {
    use super::*;
    per_lp_law_tests!(cold_states_match_the_in_process_lp);
}

mod warm {
    use super::*;
    per_lp_law_tests!(warm_closed_loops_match_the_in_process_lp);
}

mod outside {
    use super::*;
    per_lp_law_tests!(outside_and_non_finite_states_get_the_documented_outputs);
}

mod capped {
    use super::*;
    per_lp_law_tests!(capped_builds_fall_back_to_the_outer_controller);
}

mod vertex_cold {
    use super::*;
    per_vertex_law_tests!(vertex_cold_states_match_the_in_process_law);
}

mod vertex_warm {
    use super::*;
    per_vertex_law_tests!(vertex_warm_closed_loops_match_the_in_process_law);
}

mod vertex_outside {
    use super::*;
    per_vertex_law_tests!(vertex_outside_and_non_finite_states_get_the_documented_outputs);
}

mod vertex_capped {
    use super::*;
    per_vertex_law_tests!(vertex_capped_builds_fall_back_to_the_safe_input);
}

/// The implicit laws the suite generates: the truck, implicit variants of saturated
/// examples (one of an input-output plant, one with an operating point) and random plants.
#[test]
fn every_emittable_implicit_law_is_generated() {
    let names: Vec<&str> = icgen_equivalence::LP_LAWS.iter().map(|l| l.name).collect();
    assert_eq!(
        names,
        [
            "truck",
            "ex5_2_implicit",
            "ex2_5_implicit",
            "ex4_1_implicit",
            "ex5_1_implicit",
            "ex6_2_implicit",
            "two_tanks_implicit",
            "interp_diamond",
            "random3",
            "random4",
            "random3_vertex"
        ]
    );
    assert!(
        icgen_equivalence::LP_LAWS
            .iter()
            .filter(|l| l.c_capped.is_some())
            .count()
            == 4
    );
    let vertex: Vec<&str> = icgen_equivalence::VERTEX_LAWS
        .iter()
        .map(|l| l.name)
        .collect();
    assert_eq!(
        vertex,
        ["ex3_4_implicit", "vertex_diamond", "random3_vertex_law"]
    );
    assert!(icgen_equivalence::VERTEX_LAWS
        .iter()
        .all(|l| l.c_capped.is_some() && l.rust_capped.is_some()));
}
