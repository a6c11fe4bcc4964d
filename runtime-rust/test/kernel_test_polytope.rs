// Unit test of the Rust runtime kernel with hand-written tables, the same law as
// `runtime-c/test/kernel_test_polytope.c`: 1 state, 2 inputs, a single piece (no
// internal node), a polytopic input set (radial scaling), no coefficient row, f32
// arithmetic, and the "safe" out-of-domain policy. The domain is its bounding box, so
// no leaf tests a domain row.
//
// Domain: -1 <= x <= 2. Law: u = (x, 2x). U = {u : u0 + u1 <= 1, -u0 <= 1, -u1 <= 1}.
//
// Included by `tests/tests/kernel.rs` into a module of its own.

type Real = f32;
const NX: usize = 1;
const NU: usize = 2;
const NOUT: usize = 2;
const COEFFICIENT_MAX: Real = 1.0;
const N_INTERNAL: usize = 0;
const ROOT: usize = 0;
const TREE_DEPTH: usize = 0;
const MAX_LEAF_ROWS: usize = 0;
const U_IS_BOX: bool = false;
const OUT_OF_DOMAIN_SAFE: bool = true;

static HYPERPLANE_A: [[Real; NX]; 0] = [];
static HYPERPLANE_B: [Real; 0] = [];
static NODE_HYPERPLANE: [u8; N_INTERNAL] = [];
static NODE_LEFT: [u8; N_INTERNAL] = [];
static NODE_RIGHT: [u8; N_INTERNAL] = [];
static LAW_F: [[[Real; NX]; NOUT]; 1] = [[[1.0], [2.0]]];
static LAW_G: [[Real; NOUT]; 1] = [[0.0, 0.0]];
static LAW_X0: [[Real; NX]; 1] = [[0.0]];
static LEAF_LAW: [u8; 1] = [0];
static LEAF_ROWS_BEGIN: [u8; 0] = [];
static LEAF_ROWS: [u8; 0] = [];
// The box includes the domain check's slack, 1e-5 here.
static BOX_LOWER: [Real; NX] = [-1.00001];
static BOX_UPPER: [Real; NX] = [2.00001];
static DOMAIN_A: [[Real; NX]; 0] = [];
static DOMAIN_B: [Real; 0] = [];
static U_LOWER: [Real; 0] = [];
static U_UPPER: [Real; 0] = [];
static U_A: [[Real; NU]; 3] = [[0.70710677, 0.70710677], [-1.0, 0.0], [0.0, -1.0]];
static U_B: [Real; 3] = [0.70710677, 1.0, 1.0];
static SAFE_INPUT: [Real; NU] = [0.25, -0.5];

include!("../icgen_kernel.rs");

/// The failed checks of the C test's list, evaluated by this kernel.
pub fn failures() -> Vec<String> {
    let cases: [(Real, Status, Real, Real); 6] = [
        // Inside U: unchanged.
        (0.25, Status::InDomain, 0.25, 0.5),
        // u = (1, 2) leaves U through u0 + u1 <= 1: scaled by 1/3 towards the origin.
        (1.0, Status::InDomain, 1.0 / 3.0, 2.0 / 3.0),
        // u = (-1, -2) leaves U through -u1 <= 1: scaled by 1/2.
        (-1.0, Status::InDomain, -0.5, -1.0),
        // Outside the domain with the "safe" policy: the safe input.
        (2.5, Status::OutOfDomain, 0.25, -0.5),
        (-1.5, Status::OutOfDomain, 0.25, -0.5),
        (Real::NAN, Status::NotFinite, 0.25, -0.5),
    ];
    let near = |a: Real, b: Real| (a - b).abs() <= 1e-6;
    cases
        .iter()
        .filter_map(|&(x0, status, u0, u1)| {
            let (s, out) = evaluate(&[x0]);
            // Without a coefficient row the entry points report c* = 1.
            let split = evaluate_split(&[x0]);
            let same = split.0 == s && split.1 == out && split.2 == 1.0;
            (!same || s != status || !near(out[0], u0) || !near(out[1], u1))
                .then(|| format!("x = {x0}: {s:?} {out:?}, expected {status:?} [{u0}, {u1}]"))
        })
        .collect()
}

/// The kernel's clamp of `u` into U.
pub fn clamp(u: &[Real; NU]) -> [Real; NU] {
    let mut out = [0.0; NOUT];
    out[..NU].copy_from_slice(u);
    into_input_set(&mut out);
    out
}
