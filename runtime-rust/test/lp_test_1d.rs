// Unit test of the Rust LP kernel on the 1-state law of `lp_test_1d_tables.rs`, the
// checks of `runtime-c/test/lp_test_1d.c` (cap 8). Included by `tests/tests/kernel.rs`
// into a module of its own.

const ITERATION_CAP: usize = 8;

include!("lp_test_1d_tables.rs");
include!("../icgen_lp.rs");
include!("../icgen_lp_saturated.rs");
include!("../icgen_lp_inner_gain.rs");

/// The failed checks of the C test's list, evaluated by this kernel.
pub fn failures() -> Vec<String> {
    let mut out = Vec::new();
    let mut check = |x: Real, start: [Index; NZ], status: Status, u: Real, c: Real, pivots: Option<u32>, end: Option<[Index; NZ]>| {
        let (s, us, cs, basis, made) = eval(&[x], start);
        let near = |a: Real, b: Real| (a - b).abs() <= 1e-12;
        if s != status as i32
            || !near(us[0], u)
            || !near(cs, c)
            || pivots.is_some_and(|p| p != made)
            || end.is_some_and(|e| e != basis)
        {
            out.push(format!(
                "x = {x:e} from {start:?}: {s} u = {us:?} c = {cs} {made} pivots, basis {basis:?}; expected {status:?} u = {u} c = {c} {pivots:?} {end:?}"
            ));
        }
        basis
    };
    let cold = COLD_BASIS;
    // Cold: one pivot; warm from its basis: none.
    let b = check(1.5, cold, Status::InDomain, -0.7, 0.5, Some(1), Some([2, 0]));
    check(1.2, b, Status::InDomain, -0.3 * 0.4 - 0.8 * 0.8, 0.2, Some(0), Some([2, 0]));
    check(2.0, b, Status::InDomain, -0.6, 1.0, Some(0), Some([2, 0]));
    // A degenerate pivot, then row 3.
    let b = check(-1.5, cold, Status::InDomain, 0.7, 0.5, Some(2), Some([1, 3]));
    // Ω_max and its boundary: no pivot, basis untouched.
    check(0.5, b, Status::InDomain, -0.4, 0.0, Some(0), Some([1, 3]));
    check(-1.0, b, Status::InDomain, 0.8, 0.0, Some(0), Some([1, 3]));
    // Within the slack beyond x = 2.
    let b = check(2.0 + 5e-10, b, Status::InDomain, -0.6 + 1e-10, 1.0, Some(2), Some([2, 0]));
    // Outside ("clamp") and non-finite: no pivot, basis untouched.
    check(2.0 + 1e-8, b, Status::OutOfDomain, -0.3 * (2.0 + 1e-8), 1.0, Some(0), Some([2, 0]));
    check(-3.0, b, Status::OutOfDomain, 0.9, 1.0, Some(0), Some([2, 0]));
    check(1e300, b, Status::OutOfDomain, -1.0, 1.0, Some(0), Some([2, 0]));
    check(Real::NAN, b, Status::NotFinite, 0.125, 1.0, Some(0), Some([2, 0]));
    check(Real::INFINITY, b, Status::NotFinite, 0.125, 1.0, Some(0), Some([2, 0]));
    check(Real::NEG_INFINITY, b, Status::NotFinite, 0.125, 1.0, Some(0), Some([2, 0]));
    // No valid start: out of range, singular, a negative multiplier: a cold start.
    for start in [[7, 0], [0, 0], [2, 4], [255, 255]] {
        check(1.5, start, Status::InDomain, -0.7, 0.5, Some(1), Some([2, 0]));
    }
    out
}
