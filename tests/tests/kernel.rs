//! The runtime kernels' own unit tests, on hand-written tables: the C kernel
//! (`runtime-c/test/kernel_test_*.c`) and the Rust kernel (`runtime-rust/test/
//! kernel_test_*.rs`) on the same two laws — tree walk and tie rule, clamp to a box,
//! radial scaling into a polytope, c* in [0, 1], out-of-domain policies, NaN and
//! infinities, a law without internal nodes — and both kernels' clamp into U against
//! its specification, `icgen::codegen::InputSet::bring_into`.

use icgen::codegen::InputSet;
use icgen::testing::SplitMix64;
use icgen_equivalence::bindings::{
    icgen_kernel_test_box, icgen_kernel_test_box_clamp, icgen_kernel_test_polytope,
    icgen_kernel_test_polytope_clamp,
};

mod rust_box {
    include!("../../runtime-rust/test/kernel_test_box.rs");
}

mod rust_polytope {
    include!("../../runtime-rust/test/kernel_test_polytope.rs");
}

/// The QP kernel on a hand-written 1-state MPC (`runtime-c/test/qp_test_mpc.c`): the
/// hand-derived optima, warm starts, corrupted and null workspaces, outside and NaN.
#[test]
fn c_qp_kernel_on_a_hand_written_mpc() {
    use icgen_equivalence::bindings::icgen_qp_test_mpc;
    assert_eq!(unsafe { icgen_qp_test_mpc() }, 0, "failed checks");
}

/// The same law with an iteration cap of 0 (`runtime-c/test/qp_test_mpc_cap.c`): the
/// shifted sequence (status 3) and K x clamped (status 4).
#[test]
fn c_qp_kernel_falls_back_as_documented() {
    use icgen_equivalence::bindings::icgen_qp_test_mpc_cap;
    assert_eq!(unsafe { icgen_qp_test_mpc_cap() }, 0, "failed checks");
}

#[test]
fn c_kernel_box_input_set_clamp_policy() {
    assert_eq!(unsafe { icgen_kernel_test_box() }, 0, "failed checks");
}

#[test]
fn c_kernel_polytope_input_set_safe_policy_float_single_piece() {
    assert_eq!(unsafe { icgen_kernel_test_polytope() }, 0, "failed checks");
}

#[test]
fn rust_kernel_box_input_set_clamp_policy() {
    let failed = rust_box::failures();
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn rust_kernel_polytope_input_set_safe_policy_float_single_piece() {
    let failed = rust_polytope::failures();
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Random inputs inside, on the boundary of and far outside U.
fn random_inputs(seed: u64, m: usize) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(seed);
    let mut out: Vec<Vec<f64>> = (0..10_000)
        .map(|_| {
            let scale = [0.5, 1.0, 3.0, 1e3][rng.below(4)];
            (0..m).map(|_| rng.range(-scale, scale)).collect()
        })
        .collect();
    out.push(vec![1.0; m]);
    out.push(vec![-1.0; m]);
    out.push(vec![0.0; m]);
    out
}

/// The box clamp is exact, so both kernels equal the specification bit for bit.
#[test]
fn both_kernels_clamp_to_a_box_as_specified() {
    let spec = InputSet::Box {
        lower: vec![-1.0],
        upper: vec![1.0],
    };
    for u in random_inputs(1, 1) {
        let want = spec.bring_into(&u);
        let mut c = [0.0];
        unsafe { icgen_kernel_test_box_clamp(u.as_ptr(), c.as_mut_ptr()) };
        let r = rust_box::clamp(&[u[0]]);
        assert_eq!(c[0].to_bits(), want[0].to_bits(), "C at {u:?}");
        assert_eq!(r[0].to_bits(), want[0].to_bits(), "Rust at {u:?}");
    }
}

/// The radial scaling, in float: the specification evaluated on the same f32 data, in
/// f64, bounds the kernels' f32 rounding; the two kernels agree bit for bit.
#[test]
fn both_kernels_scale_into_a_polytope_as_specified() {
    let s = 0.70710677_f32 as f64;
    let spec = InputSet::Polytope {
        a: vec![vec![s, s], vec![-1.0, 0.0], vec![0.0, -1.0]],
        b: vec![s, 1.0, 1.0],
    };
    for u in random_inputs(2, 2) {
        let uf = [u[0] as f32, u[1] as f32];
        let want = spec.bring_into(&[uf[0] as f64, uf[1] as f64]);
        let mut c = [0.0_f32; 2];
        unsafe { icgen_kernel_test_polytope_clamp(uf.as_ptr(), c.as_mut_ptr()) };
        let r = rust_polytope::clamp(&uf);
        assert_eq!(
            (c[0].to_bits(), c[1].to_bits()),
            (r[0].to_bits(), r[1].to_bits()),
            "C and Rust at {u:?}"
        );
        for i in 0..2 {
            let scale = want[i].abs().max(1.0);
            assert!(
                (c[i] as f64 - want[i]).abs() <= 1e-6 * scale,
                "at {u:?}: kernel {c:?}, specification {want:?}"
            );
        }
    }
}

// ---- The LP kernel (runtime-c/icgen_lp.c, runtime-rust/icgen_lp.rs) ----

mod rust_lp_1d {
    include!("../../runtime-rust/test/lp_test_1d.rs");
}

mod rust_lp_1d_cap {
    include!("../../runtime-rust/test/lp_test_1d_cap.rs");
}

mod rust_lp_2d {
    include!("../../runtime-rust/test/lp_test_2d.rs");
}

mod rust_lp_vertex {
    include!("../../runtime-rust/test/lp_test_vertex.rs");
}

mod rust_lp_vertex_law {
    include!("../../runtime-rust/test/lp_test_vertex_law.rs");
}

/// Hand-derived answers of the 1-state law: one pivot, a degenerate pivot, warm starts,
/// Ω_max, the slack, the "clamp" policy, NaN, bad workspaces, no basis, no scratch.
#[test]
fn c_lp_kernel_hand_checked_law() {
    use icgen_equivalence::bindings::icgen_lp_test_1d;
    assert_eq!(unsafe { icgen_lp_test_1d() }, 0, "failed checks");
}

/// The iteration cap: the solver fallback, and an optimal warm basis still solving.
#[test]
fn c_lp_kernel_cap_fallback() {
    use icgen_equivalence::bindings::icgen_lp_test_1d_cap;
    assert_eq!(unsafe { icgen_lp_test_1d_cap() }, 0, "failed checks");
}

/// A degenerate 2-state law in units other than 1 with the "safe" policy.
#[test]
fn c_lp_kernel_degenerate_law_in_units() {
    use icgen_equivalence::bindings::icgen_lp_test_2d;
    assert_eq!(unsafe { icgen_lp_test_2d() }, 0, "failed checks");
}

/// The implicit vertex control law with a polytopic U and a corrupt vertex value: the
/// safety net checks U's rows (status 3, the safe input, where vertex control's input
/// leaves U), C and Rust with the same hand-derived answers.
#[test]
fn lp_kernel_vertex_law_checks_a_polytopic_u() {
    use icgen_equivalence::bindings::icgen_lp_test_vertex_law;
    assert_eq!(unsafe { icgen_lp_test_vertex_law() }, 0, "failed checks");
    let cases: [([f64; 2], i32, f64, [f64; 2]); 7] = [
        ([0.0, 0.0], 0, 0.0, [0.0, 0.0]),
        ([-0.5, -0.5], 0, 0.5, [0.25, 0.0]),
        ([0.5, 0.5], 0, 0.5, [0.4, 0.4]),
        ([0.7, 0.7], 3, 1.0, [0.0, 0.25]),
        ([1.0, 0.0], 0, 1.0, [0.15, 0.4]),
        ([1.5, 0.0], 1, 1.0, [0.0, 0.25]),
        ([f64::NAN, 0.0], 2, 1.0, [0.0, 0.25]),
    ];
    for (x, status, c, u) in cases {
        let (s, got, gauge, basis, pivots) = rust_lp_vertex_law::eval(&x);
        assert_eq!(s, status, "at {x:?}");
        assert!(basis.iter().all(|&b| b < 4) && pivots <= 8, "at {x:?}");
        assert!((gauge - c).abs() <= 1e-12, "at {x:?}: gauge {gauge}");
        for (a, b) in got.iter().zip(&u) {
            assert!((a - b).abs() <= 1e-12, "at {x:?}: u = {got:?}");
        }
    }
}

/// Vertex control as the outer controller, its LP capped at 0 pivots: solved where no
/// pivot is needed, the fallback to the safe input where it is, warm, singular and
/// out-of-range vertex bases, the "clamp" policy leaving the workspace alone.
#[test]
fn c_lp_kernel_vertex_outer_controller() {
    use icgen_equivalence::bindings::icgen_lp_test_vertex;
    assert_eq!(unsafe { icgen_lp_test_vertex() }, 0, "failed checks");
}

/// The vertex law at random states (and NaN), both kernels from random bases of both LPs
/// (some of them invalid): the same status, u, c, bases and pivots, bit for bit; and the
/// statuses the cap of 0 allows.
#[test]
fn both_lp_kernels_agree_bit_for_bit_on_the_vertex_law() {
    use icgen_equivalence::bindings::icgen_lp_test_vertex_eval;
    let mut rng = SplitMix64::new(11);
    let mut seen = [0usize; 4];
    for k in 0..4000 {
        let x = if k % 97 == 0 {
            [f64::NAN, 0.0]
        } else {
            [rng.range(-5.0, 5.0), rng.range(-1.2, 1.2)]
        };
        let basis = if k % 5 == 0 { [0u8, 1, 2] } else { [4u8, 5, 9] };
        let vertex_basis = [rng.below(5) as u8, rng.below(5) as u8];
        let (mut u, mut c, mut b, mut vb, mut p, mut vp) =
            ([0.0], 0.0, basis, vertex_basis, 0u32, 0u32);
        let s = unsafe {
            icgen_lp_test_vertex_eval(
                x.as_ptr(),
                u.as_mut_ptr(),
                &mut c,
                b.as_mut_ptr(),
                vb.as_mut_ptr(),
                &mut p,
                &mut vp,
            )
        };
        let r = rust_lp_vertex::eval(&x, basis, vertex_basis);
        assert_eq!(
            (s, u[0].to_bits(), c.to_bits(), b, vb, p, vp),
            (r.0, r.1[0].to_bits(), r.2.to_bits(), r.3, r.4, r.5, r.6),
            "x = {x:?} from {basis:?}, {vertex_basis:?}"
        );
        assert!(
            u[0].is_finite() && (-4.0..=4.0).contains(&u[0]),
            "u = {u:?}"
        );
        seen[s as usize] += 1;
    }
    // Every status occurs: in the domain, outside, NaN, and the cap's fallback.
    assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
}

#[test]
fn rust_lp_kernel_vertex_outer_controller() {
    // The C test's checks, through the Rust kernel: x, the vertex basis, the status, u
    // (NaN: only checked to lie in U), c and the vertex basis after the call.
    type Case = ([f64; 2], [u8; 2], i32, f64, f64, [u8; 2]);
    let cases: [Case; 8] = [
        ([3.0, 0.75], [0, 3], 0, -3.8, 0.5, [0, 3]),
        ([0.0, 0.9], [0, 3], 3, 0.5, 1.0, [0, 3]),
        ([0.0, 0.9], [0, 1], 0, f64::NAN, 0.8, [0, 1]),
        ([3.0, 0.75], [0, 2], 0, -3.8, 0.5, [0, 3]),
        ([3.0, 0.75], [9, 1], 0, -3.8, 0.5, [0, 3]),
        ([6.0, 0.0], [0, 1], 1, -3.6, 1.0, [0, 1]),
        ([1.0, -0.25], [0, 1], 0, -0.2, 0.0, [0, 1]),
        ([f64::NAN, 0.0], [0, 1], 2, 0.5, 1.0, [0, 1]),
    ];
    for (x, vb, status, u, c, vb_after) in cases {
        let r = rust_lp_vertex::eval(&x, [4, 5, 9], vb);
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-12;
        assert!(
            r.0 == status
                && near(r.2, c)
                && r.4 == vb_after
                && (-4.0..=4.0).contains(&r.1[0])
                && (u.is_nan() || near(r.1[0], u)),
            "x = {x:?} from {vb:?}: {r:?}"
        );
    }
}

#[test]
fn rust_lp_kernel_hand_checked_law() {
    let failed = rust_lp_1d::failures();
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn rust_lp_kernel_cap_fallback() {
    let failed = rust_lp_1d_cap::failures();
    assert!(failed.is_empty(), "{failed:#?}");
}

/// The 1-state law at random states, cold and warm-started from the previous state, in
/// both kernels (uncapped and capped): the same status, u, c, basis and pivots, bit for
/// bit.
#[test]
fn both_lp_kernels_agree_bit_for_bit_on_the_1d_law() {
    use icgen_equivalence::bindings::{icgen_lp_test_1d_cap_eval, icgen_lp_test_1d_eval};
    let mut rng = SplitMix64::new(5);
    type CEval = unsafe extern "C" fn(*const f64, *mut f64, *mut f64, *mut u8, *mut u32) -> i32;
    type RustEval = fn(&[f64; 1], [u8; 2]) -> (i32, [f64; 1], f64, [u8; 2], u32);
    let pairs: [(CEval, RustEval); 2] = [
        (icgen_lp_test_1d_eval, rust_lp_1d::eval),
        (icgen_lp_test_1d_cap_eval, rust_lp_1d_cap::eval),
    ];
    for (c_eval, rust_eval) in pairs {
        let mut warm = [2u8, 5u8];
        for k in 0..4000 {
            let x = if k % 97 == 0 {
                f64::NAN
            } else {
                rng.range(-2.5, 2.5)
            };
            let start = if k % 3 == 0 { [2u8, 5u8] } else { warm };
            let (mut u, mut c, mut basis, mut pivots) = ([0.0], 0.0, start, 0u32);
            let s = unsafe { c_eval(&x, u.as_mut_ptr(), &mut c, basis.as_mut_ptr(), &mut pivots) };
            let r = rust_eval(&[x], start);
            assert_eq!(
                (s, u[0].to_bits(), c.to_bits(), basis, pivots),
                (r.0, r.1[0].to_bits(), r.2.to_bits(), r.3, r.4),
                "x = {x} from {start:?}"
            );
            warm = basis;
        }
    }
}

/// The degenerate 2-state law on a grid and at random states, warm-started along the
/// sequence: C and Rust agree bit for bit (status, u, c, basis, pivots); the generator's
/// in-process method takes the same pivots to the same basis and vertex; c* is the
/// closed form |x~|_inf - 1 outside Ω_max; u lies in U.
#[test]
fn lp_kernels_and_the_in_process_method_agree_on_the_degenerate_law() {
    use icgen::opt::embedded_lp::{BasisLp, KernelOutcome, KernelRules};
    use icgen_equivalence::bindings::icgen_lp_test_2d_eval;
    let (a, b0, e, cold, x_unit_inv) = rust_lp_2d::tables();
    let lp = BasisLp { nz: 3, a: &a };
    let rules = KernelRules {
        primal: 1e-9,
        dual: 1e-9,
        pivot: 1e-9,
        singular: 1e-10,
        degenerate_run: 8,
        iteration_cap: 8,
    };
    let mut states: Vec<[f64; 2]> = Vec::new();
    for i in -10..=10 {
        for j in -10..=10 {
            // Grid points of x~ in [-2, 2]^2 (exact ties included), in user units.
            states.push([0.2 * i as f64 * 2.0, 0.2 * j as f64 * 0.5]);
        }
    }
    let mut rng = SplitMix64::new(9);
    for _ in 0..3000 {
        states.push([rng.range(-4.2, 4.2), rng.range(-1.05, 1.05)]);
    }
    let mut warm = [4u8, 5, 9];
    let mut ws = rust_lp_2d::Workspace::from_basis([4, 5, 9]);
    assert_eq!(ws, rust_lp_2d::Workspace::new());
    let mut solved = 0;
    for x in &states {
        let start = warm;
        let (mut u, mut c, mut basis, mut pivots) = ([0.0], 0.0, start, 0u32);
        let s = unsafe {
            icgen_lp_test_2d_eval(
                x.as_ptr(),
                u.as_mut_ptr(),
                &mut c,
                basis.as_mut_ptr(),
                &mut pivots,
            )
        };
        let r = rust_lp_2d::eval(x, &mut ws);
        assert_eq!(
            (s, u[0].to_bits(), c.to_bits(), basis, pivots),
            (
                r.0,
                r.1[0].to_bits(),
                r.2.to_bits(),
                ws.basis(),
                ws.pivots()
            ),
            "C and Rust at {x:?}"
        );
        warm = basis;
        let xn = [x[0] * x_unit_inv[0], x[1] * x_unit_inv[1]];
        let inf_norm = xn[0].abs().max(xn[1].abs());
        if inf_norm > 2.0000002 {
            assert_eq!((s, u[0], c), (1, 0.5, 1.0), "outside at {x:?}");
            continue;
        }
        assert_eq!(s, 0, "at {x:?}");
        assert!(
            (c - (inf_norm - 1.0).max(0.0)).abs() <= 1e-9,
            "c = {c} at {x:?}"
        );
        assert!(u[0].abs() <= 4.0, "u = {} at {x:?}", u[0]);
        if inf_norm <= 1.0 {
            assert_eq!(pivots, 0, "Ω_max at {x:?}");
            continue;
        }
        let mut rhs = b0.clone();
        for i in 0..4 {
            rhs[i] = b0[i] + (e[2 * i] * xn[0] + e[2 * i + 1] * xn[1]);
        }
        let starts: Vec<usize> = start.iter().map(|&v| v as usize).collect();
        match lp.run(&rhs, &starts, &rules) {
            KernelOutcome::Optimal {
                z,
                basis: b,
                pivots: p,
            } => {
                let b: Vec<u8> = b.iter().map(|&v| v as u8).collect();
                assert_eq!((b.as_slice(), p as u32), (&basis[..], pivots), "at {x:?}");
                assert_eq!(z[2].clamp(0.0, 1.0).to_bits(), c.to_bits(), "c at {x:?}");
                solved += 1;
            }
            KernelOutcome::BadStart => {
                // Never: every basis a kernel leaves in the workspace is dual feasible.
                panic!("bad start {start:?} at {x:?} (cold {cold:?})");
            }
            other => panic!("{other:?} at {x:?}"),
        }
    }
    assert!(solved > 1500, "{solved} states needed the simplex");
}
