// The hand-written law of `runtime-c/test/lp_test_vertex_law.c` (the implicit vertex
// control law with the diamond U and a corrupt vertex value) for the Rust kernel.
// Included by `tests/tests/kernel.rs` into a module of its own, which checks the same
// hand-derived answers as the C test.

type Real = f64;
type VIndex = u8;
const NX: usize = 2;
const NU: usize = 2;
const N_DOMAIN: usize = 4;
const OUT_OF_DOMAIN_SAFE: bool = true;
const N_VERTICES: usize = 4;
const VX_ITERATION_CAP: usize = 8;
const VX_DEGENERATE_RUN: usize = 8;
const VX_TOL_PRIMAL: Real = 1e-9;
const VX_TOL_DUAL: Real = 1e-9;
const VX_TOL_PIVOT: Real = 1e-9;
const VX_TOL_SINGULAR: Real = 1e-10;
static VX_V: [[Real; NX]; N_VERTICES] = [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]];
static VX_U: [[Real; NU]; N_VERTICES] = [[0.8, 0.8], [0.0, -0.5], [0.5, 0.0], [-0.5, 0.0]];
const VX_COLD_BASIS: [VIndex; NX] = [0, 3];
#[allow(clippy::approx_constant)]
const S2: Real = 0.7071067811865476;
static VX_DOMAIN: [[Real; NX + 1]; N_DOMAIN] = [
    [S2, 0.0, -S2],
    [-S2, 0.0, -S2],
    [0.0, S2, -S2],
    [0.0, -S2, -S2],
];
static DOMAIN_SLACK: [Real; N_DOMAIN] = [1e-9; N_DOMAIN];
static BOX_LOWER: [Real; NX] = [-1.000000001, -1.000000001];
static BOX_UPPER: [Real; NX] = [1.000000001, 1.000000001];
static X_UNIT_INV: [Real; NX] = [1.0, 1.0];
static U_UNIT: [Real; NU] = [1.0, 1.0];
static U_LOWER: [Real; NU] = [-1.0, -1.0];
static U_UPPER: [Real; NU] = [1.0, 1.0];
static U_ROWS: [[Real; NU]; 4] = [[S2, S2], [S2, -S2], [-S2, S2], [-S2, -S2]];
static U_RHS: [Real; 4] = [S2, S2, S2, S2];
const U_TOL: Real = 1e-9;
static SAFE_INPUT: [Real; NU] = [0.0, 0.25];

include!("../icgen_lp_vertex_law.rs");
include!("../icgen_lp_vertex.rs");

/// The kernel's evaluation at x from the cold basis: status code, u, the gauge, the
/// basis after the call and its pivots.
pub fn eval(x: &[Real; NX]) -> (i32, [Real; NU], Real, [VIndex; NX], u32) {
    let mut ws = Workspace::from_basis(VX_COLD_BASIS);
    let (s, u, c) = vx_evaluate(x, &mut ws);
    (s as i32, u, c, ws.basis(), ws.pivots())
}
