// The hand-written tables of `runtime-c/test/lp_test_1d_tables.h` (see its header: a
// 1-state law with Ω_s = [-2, 2], u = sat(-0.3 x), Ω_max = [-1, 1], u = -0.8 x, U = [-1,
// 1], units 1, the "clamp" policy), for the Rust LP kernel's tests. Included by
// `lp_test_1d.rs` and `lp_test_1d_cap.rs`, which set ITERATION_CAP.

type Real = f64;
type Index = u8;
const NX: usize = 1;
const NU: usize = 1;
const NZ: usize = 2;
const N_ROWS: usize = 6;
const N_PARAM: usize = 2;
const N_DOMAIN: usize = 2;
const DEGENERATE_RUN: usize = 8;
const TOL_PRIMAL: Real = 1e-9;
const TOL_DUAL: Real = 1e-9;
const TOL_PIVOT: Real = 1e-9;
const TOL_SINGULAR: Real = 1e-10;
const C_ZERO: Real = 1e-8;
const INNER_IN_DOMAIN: bool = true;
const DOMAIN_IMPLIED: bool = false;
const OUT_OF_DOMAIN_SAFE: bool = false;

#[allow(clippy::approx_constant)]
static LP_A: [[Real; NZ]; N_ROWS] = [
    [-0.7071067811865476, 0.7071067811865476],
    [0.7071067811865476, 0.7071067811865476],
    [0.4472135954999579, -0.8944271909999159],
    [-0.4472135954999579, -0.8944271909999159],
    [0.0, 1.0],
    [0.0, -1.0],
];
#[allow(clippy::approx_constant)]
static LP_B0: [Real; N_ROWS] = [0.7071067811865476, 0.7071067811865476, 0.0, 0.0, 1.0, 0.0];
#[allow(clippy::approx_constant)]
static LP_E: [[Real; NX]; N_PARAM] = [[-0.7071067811865476], [0.7071067811865476]];
static DOMAIN_SLACK: [Real; N_DOMAIN] = [8.94427190999916e-10, 8.94427190999916e-10];
const COLD_BASIS: [Index; NZ] = [2, 5];
static BOX_LOWER: [Real; NX] = [-2.000000002];
static BOX_UPPER: [Real; NX] = [2.000000002];
static X_UNIT_INV: [Real; NX] = [1.0];
static U_UNIT: [Real; NU] = [1.0];
static GAIN_K: [[Real; NX]; NU] = [[-0.8]];
static GAIN_KS: [[Real; NX]; NU] = [[-0.3]];
static U_LOWER: [Real; NU] = [-1.0];
static U_UPPER: [Real; NU] = [1.0];
/// U is a box: no rows.
static U_ROWS: [[Real; NU]; 0] = [];
static U_RHS: [Real; 0] = [];
static SAFE_INPUT: [Real; NU] = [0.125];

/// The kernel's evaluation with a workspace at `basis`: status code, u, c, the basis
/// after the call and the pivots.
pub fn eval(x: &[Real; NX], basis: [Index; NZ]) -> (i32, [Real; NU], Real, [Index; NZ], u32) {
    let mut ws = Workspace::from_basis(basis);
    let (s, u, c) = lp_evaluate(x, &mut ws);
    (s as i32, u, c, ws.basis(), ws.pivots())
}
