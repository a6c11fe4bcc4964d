//! The runtime kernel's own unit tests (`runtime-c/test/kernel_test_*.c`, hand-written
//! tables: tree walk and tie rule, clamp to a box, radial scaling into a polytope, c* in
//! [0, 1], out-of-domain policies, NaN and infinities, a law without internal nodes).

use icgen_equivalence::bindings::{icgen_kernel_test_box, icgen_kernel_test_polytope};

#[test]
fn kernel_box_input_set_clamp_policy() {
    assert_eq!(unsafe { icgen_kernel_test_box() }, 0, "failed checks");
}

#[test]
fn kernel_polytope_input_set_safe_policy_float_single_piece() {
    assert_eq!(unsafe { icgen_kernel_test_polytope() }, 0, "failed checks");
}
