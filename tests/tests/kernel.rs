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
