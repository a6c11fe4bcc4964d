// The Rust LP kernel on the 1-state law of `lp_test_1d_tables.rs` with an iteration cap
// of 0, the checks of `runtime-c/test/lp_test_1d_cap.c`. Included by
// `tests/tests/kernel.rs` into a module of its own.

const ITERATION_CAP: usize = 0;

include!("lp_test_1d_tables.rs");
include!("../icgen_lp.rs");
include!("../icgen_lp_saturated.rs");
include!("../icgen_lp_inner_gain.rs");

/// The failed checks of the C test's list, evaluated by this kernel.
pub fn failures() -> Vec<String> {
    let mut out = Vec::new();
    let mut check = |x: Real, start: [Index; NZ], status: Status, u: Real, c: Real, end: [Index; NZ]| {
        let (s, us, cs, basis, made) = eval(&[x], start);
        let near = |a: Real, b: Real| (a - b).abs() <= 1e-12;
        if s != status as i32 || !near(us[0], u) || !near(cs, c) || made != 0 || basis != end {
            out.push(format!(
                "x = {x:e} from {start:?}: {s} u = {us:?} c = {cs} {made} pivots, basis {basis:?}; expected {status:?} u = {u} c = {c} {end:?}"
            ));
        }
    };
    check(1.5, COLD_BASIS, Status::SolverFallback, -0.45, 1.0, COLD_BASIS);
    check(-2.0, COLD_BASIS, Status::SolverFallback, 0.6, 1.0, COLD_BASIS);
    check(1.5, [2, 0], Status::InDomain, -0.7, 0.5, [2, 0]);
    check(1.25, [2, 0], Status::InDomain, -0.3 * 0.5 - 0.8 * 0.75, 0.25, [2, 0]);
    check(-1.5, [2, 0], Status::SolverFallback, 0.45, 1.0, COLD_BASIS);
    check(0.25, [2, 0], Status::InDomain, -0.2, 0.0, [2, 0]);
    out
}
