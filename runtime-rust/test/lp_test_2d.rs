// The hand-written 2-state law of `runtime-c/test/lp_test_2d.c` (Ω_s = [-2, 2]², Ω_max =
// [-1, 1]², units x~ = (x_1 / 2, x_2 / 0.5), u = 4 u~, the "safe" policy) for the Rust LP
// kernel, with its domain slack of 1e-7 and the domain test implied by the LP. Included
// by `tests/tests/kernel.rs` into a module of its own, which compares
// this kernel with the C kernel and the generator's in-process method state by state.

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
const OUT_OF_DOMAIN_SAFE: bool = true;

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
static GAIN_KS: [[Real; NX]; NU] = [[-0.3, -0.2]];
static U_LOWER: [Real; NU] = [-1.0];
static U_UPPER: [Real; NU] = [1.0];
/// U is a box: no rows.
static U_ROWS: [[Real; NU]; 0] = [];
static U_RHS: [Real; 0] = [];
static SAFE_INPUT: [Real; NU] = [0.5];

include!("../icgen_lp.rs");
include!("../icgen_lp_saturated.rs");
include!("../icgen_lp_inner_gain.rs");

/// The tables as the generator's in-process method reads them: A row-major, b0, E
/// row-major (the first N_PARAM rows), the cold basis and the units of x.
#[allow(clippy::type_complexity)]
pub fn tables() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<usize>, [f64; NX]) {
    (
        LP_A.iter().flatten().copied().collect(),
        LP_B0.to_vec(),
        LP_E.iter().flatten().copied().collect(),
        COLD_BASIS.iter().map(|&r| r as usize).collect(),
        X_UNIT_INV,
    )
}

/// The kernel's evaluation at x (user units) with the workspace `ws` (its basis and
/// pivots after the call): status code, u, c.
pub fn eval(x: &[Real; NX], ws: &mut Workspace) -> (i32, [Real; NU], Real) {
    let (s, u, c) = lp_evaluate(x, ws);
    (s as i32, u, c)
}
