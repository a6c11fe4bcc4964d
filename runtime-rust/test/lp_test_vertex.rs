// The hand-written law of `runtime-c/test/lp_test_vertex.c` (the 2-state law of
// `lp_test_2d.c` with the "clamp" policy and vertex control over the square, its LP capped
// at 0 pivots) for the Rust LP kernel. Included by `tests/tests/kernel.rs` into a module
// of its own, which compares it with the C kernel state by state.

type Real = f64;
type Index = u8;
const NX: usize = 2;
const NU: usize = 1;
const NZ: usize = 3;
const N_ROWS: usize = 10;
const N_PARAM: usize = 4;
const N_DOMAIN: usize = 4;
const ITERATION_CAP: usize = 8;
const DEGENERATE_RUN: usize = 8;
const TOL_PRIMAL: Real = 1e-9;
const TOL_DUAL: Real = 1e-9;
const TOL_PIVOT: Real = 1e-9;
const TOL_SINGULAR: Real = 1e-10;
const C_ZERO: Real = 1e-8;
const INNER_IN_DOMAIN: bool = true;
const DOMAIN_IMPLIED: bool = true;
const OUT_OF_DOMAIN_SAFE: bool = false;

#[allow(clippy::approx_constant)]
const S2: Real = 0.7071067811865476;
const S5: Real = 0.4472135954999579;
const S5X2: Real = 0.8944271909999159;
static LP_A: [[Real; NZ]; N_ROWS] = [
    [-S2, 0.0, S2],
    [0.0, -S2, S2],
    [S2, 0.0, S2],
    [0.0, S2, S2],
    [S5, 0.0, -S5X2],
    [0.0, S5, -S5X2],
    [-S5, 0.0, -S5X2],
    [0.0, -S5, -S5X2],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];
static LP_B0: [Real; N_ROWS] = [S2, S2, S2, S2, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
static LP_E: [[Real; NX]; N_PARAM] = [[-S2, 0.0], [0.0, -S2], [S2, 0.0], [0.0, S2]];
static DOMAIN_SLACK: [Real; N_DOMAIN] = [8.94427190999916e-8; N_DOMAIN];
const COLD_BASIS: [Index; NZ] = [4, 5, 9];
static BOX_LOWER: [Real; NX] = [-2.0000002, -2.0000002];
static BOX_UPPER: [Real; NX] = [2.0000002, 2.0000002];
static X_UNIT_INV: [Real; NX] = [0.5, 2.0];
static U_UNIT: [Real; NU] = [4.0];
static GAIN_K: [[Real; NX]; NU] = [[-0.5, -0.4]];
static U_LOWER: [Real; NU] = [-1.0];
static U_UPPER: [Real; NU] = [1.0];
/// U is a box: no rows.
static U_ROWS: [[Real; NU]; 0] = [];
static U_RHS: [Real; 0] = [];
static SAFE_INPUT: [Real; NU] = [0.5];

type VIndex = u8;
const N_VERTICES: usize = 4;
const VX_ITERATION_CAP: usize = 0;
const VX_DEGENERATE_RUN: usize = 8;
const VX_TOL_PRIMAL: Real = 1e-9;
const VX_TOL_DUAL: Real = 1e-9;
const VX_TOL_PIVOT: Real = 1e-9;
const VX_TOL_SINGULAR: Real = 1e-10;
static VX_V: [[Real; NX]; N_VERTICES] = [[2.0, 2.0], [-2.0, 2.0], [-2.0, -2.0], [2.0, -2.0]];
static VX_U: [[Real; NU]; N_VERTICES] = [[-1.0], [0.2], [1.0], [-0.2]];
const VX_COLD_BASIS: [VIndex; NX] = [0, 3];

include!("../icgen_lp.rs");
include!("../icgen_lp_vertex.rs");
include!("../icgen_lp_vertex_outer.rs");
include!("../icgen_lp_inner_gain.rs");

/// The kernel's evaluation at x (user units) from the bases `basis` and `vertex_basis`:
/// status code, u, c, the bases after the call and the pivots of both LPs.
#[allow(clippy::type_complexity)]
pub fn eval(
    x: &[Real; NX],
    basis: [Index; NZ],
    vertex_basis: [VIndex; NX],
) -> (i32, [Real; NU], Real, [Index; NZ], [VIndex; NX], u32, u32) {
    let mut ws = Workspace::from_bases(basis, vertex_basis);
    let (s, u, c) = lp_evaluate(x, &mut ws);
    (
        s as i32,
        u,
        c,
        ws.basis(),
        ws.vertex_basis(),
        ws.pivots(),
        ws.vertex_pivots(),
    )
}
