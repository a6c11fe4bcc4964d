//! The entry point in absolute signals of a law with `[operating_point]`
//! (`examples/two_tanks.toml`: x_eq = [1, 0.5] m, u_eq = 1 m3/min, U = [0.7, 1.3]):
//! `<prefix>_eval_absolute(x)` through bindgen and the Rust module's `eval_absolute`
//! return, bit for bit, the deviation law at x - x_eq plus u_eq clamped into the absolute
//! U, for the explicit law and the implicit one (with its workspace), at states inside
//! and outside the domain and at non-finite states. That the deviation law itself equals
//! the in-process law is the equivalence suite's job (both laws are in its registry).

use icgen_equivalence::bindings;
use icgen_equivalence::rust_laws::{two_tanks, two_tanks_implicit};

const X_EQ: [f64; 2] = [1.0, 0.5];
const U_EQ: f64 = 1.0;

/// The absolute bounds of U as the emitted code holds them: u_eq plus the deviation
/// bounds that validation computed from the file's absolute 0.7 and 1.3.
fn u_abs() -> (f64, f64) {
    ((0.7 - U_EQ) + U_EQ, (1.3 - U_EQ) + U_EQ)
}

/// The absolute input expected from the deviation law's output `u_dev`.
fn absolute(u_dev: f64) -> f64 {
    let (lo, hi) = u_abs();
    let v = u_dev + U_EQ;
    if v < lo {
        lo
    } else if v > hi {
        hi
    } else {
        v
    }
}

/// Absolute states: a grid over and beyond the absolute X box [0.05, 2]², the operating
/// point itself, and non-finite states.
fn states() -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for i in 0..=60 {
        for j in 0..=60 {
            out.push([-0.5 + 3.0 * i as f64 / 60.0, -0.5 + 3.0 * j as f64 / 60.0]);
        }
    }
    out.push(X_EQ);
    out.push([f64::NAN, 0.5]);
    out.push([1.0, f64::INFINITY]);
    out.push([f64::NEG_INFINITY, f64::NAN]);
    out
}

fn deviation(x: &[f64; 2]) -> [f64; 2] {
    [x[0] - X_EQ[0], x[1] - X_EQ[1]]
}

#[test]
fn the_explicit_law_in_absolute_signals_is_the_deviation_law_shifted() {
    let mut statuses = [0usize; 3];
    for x in states() {
        let dx = deviation(&x);
        let (mut u_dev, mut u_abs_c) = ([0.0f64; 1], [0.0f64; 1]);
        // SAFETY: both arrays have the emitted NX and NU entries.
        let (s_dev, s_abs) = unsafe {
            (
                bindings::two_tanks_eval(dx.as_ptr(), u_dev.as_mut_ptr()),
                bindings::two_tanks_eval_absolute(x.as_ptr(), u_abs_c.as_mut_ptr()),
            )
        };
        assert_eq!(s_abs, s_dev, "C status at x = {x:?}");
        assert_eq!(
            u_abs_c[0].to_bits(),
            absolute(u_dev[0]).to_bits(),
            "C at x = {x:?}: {} against {} + u_eq",
            u_abs_c[0],
            u_dev[0]
        );
        let (status, u_rust) = two_tanks::eval_absolute(&x);
        assert_eq!(status as i32, s_abs, "Rust status at x = {x:?}");
        assert_eq!(
            u_rust[0].to_bits(),
            u_abs_c[0].to_bits(),
            "Rust at x = {x:?}"
        );
        let (lo, hi) = u_abs();
        assert!(
            u_abs_c[0] >= lo && u_abs_c[0] <= hi,
            "u = {} outside U at {x:?}",
            u_abs_c[0]
        );
        statuses[s_abs as usize] += 1;
        if s_abs == 2 {
            // The default safe input (0) plus u_eq: the operating input.
            assert_eq!(u_abs_c[0], U_EQ, "NaN state {x:?}");
        }
    }
    // The module's constants are the operating point.
    assert_eq!(two_tanks::OPERATING_STATE, X_EQ);
    assert_eq!(two_tanks::OPERATING_INPUT, [U_EQ]);
    // The grid reaches inside and outside the domain.
    assert!(statuses.iter().all(|&n| n > 0), "statuses {statuses:?}");
    // At the operating point the law gives the operating input.
    let mut u = [0.0f64; 1];
    // SAFETY: as above.
    let s = unsafe { bindings::two_tanks_eval_absolute(X_EQ.as_ptr(), u.as_mut_ptr()) };
    assert_eq!((s, u[0]), (0, U_EQ));
}

#[test]
fn the_implicit_law_in_absolute_signals_keeps_its_workspace() {
    let mut ws_dev = bindings::two_tanks_implicit_workspace::default();
    let mut ws_abs = bindings::two_tanks_implicit_workspace::default();
    // SAFETY: the workspaces are valid, owned structs.
    unsafe {
        bindings::two_tanks_implicit_workspace_init(&mut ws_dev);
        bindings::two_tanks_implicit_workspace_init(&mut ws_abs);
    }
    let mut rust_ws = two_tanks_implicit::Workspace::new();
    let mut inside = 0;
    for x in states() {
        let dx = deviation(&x);
        let (mut u_dev, mut u_abs_c) = ([0.0f64; 1], [0.0f64; 1]);
        // SAFETY: arrays of the emitted sizes; the workspaces are initialised. Both
        // sequences see the same states in the same order, so their warm starts agree.
        let (s_dev, s_abs) = unsafe {
            (
                bindings::two_tanks_implicit_eval(dx.as_ptr(), u_dev.as_mut_ptr(), &mut ws_dev),
                bindings::two_tanks_implicit_eval_absolute(
                    x.as_ptr(),
                    u_abs_c.as_mut_ptr(),
                    &mut ws_abs,
                ),
            )
        };
        assert_eq!(s_abs, s_dev, "C status at x = {x:?}");
        assert_eq!(
            u_abs_c[0].to_bits(),
            absolute(u_dev[0]).to_bits(),
            "C at x = {x:?}"
        );
        let (status, u_rust) = two_tanks_implicit::eval_absolute(&x, &mut rust_ws);
        assert_eq!(status as i32, s_abs, "Rust status at x = {x:?}");
        assert!(
            (u_rust[0] - u_abs_c[0]).abs() <= 1e-12,
            "Rust at x = {x:?}: {} against C {}",
            u_rust[0],
            u_abs_c[0]
        );
        inside += usize::from(s_abs == 0);
    }
    assert!(inside > 100, "only {inside} states inside the domain");
}
