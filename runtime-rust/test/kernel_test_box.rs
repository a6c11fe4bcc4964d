// Unit test of the Rust runtime kernel with hand-written tables, the same law as
// `runtime-c/test/kernel_test_box.c`: 2 states, 1 input, the domain
// {|x_i| <= 1, x0 + x1 <= 1.5}, the input box |u| <= 1, a coefficient row, and the
// "clamp" out-of-domain policy.
//
// Tree: x0 <= 0 ? leaf 0 : (x1 <= 0.5 ? leaf 1 : leaf 2), leaf i with law i. Only leaf 2's
// cell reaches beyond x0 + x1 <= 1.5 inside the box, so only leaf 2 tests that row.
//   law 0: u = x0 + x1,   c = 0.5 x0 + 0.25
//   law 1: u = -x0,       c = x0 - 0.5
//   law 2: u = 2 (outside U, so the safety net clamps it to 1), c = 3 (clamped to 1)
//
// Included by `tests/tests/kernel.rs` into a module of its own.

type Real = f64;
const NX: usize = 2;
const NU: usize = 1;
const NOUT: usize = 2;
const COEFFICIENT_MAX: Real = 1.0;
const N_INTERNAL: usize = 2;
const ROOT: usize = 0;
const TREE_DEPTH: usize = 2;
const MAX_LEAF_ROWS: usize = 1;
const U_IS_BOX: bool = true;
const OUT_OF_DOMAIN_SAFE: bool = false;

static HYPERPLANE_A: [[Real; NX]; 2] = [[1.0, 0.0], [0.0, 1.0]];
static HYPERPLANE_B: [Real; 2] = [0.0, 0.5];
static NODE_HYPERPLANE: [u8; N_INTERNAL] = [0, 1];
static NODE_LEFT: [u8; N_INTERNAL] = [2, 3];
static NODE_RIGHT: [u8; N_INTERNAL] = [1, 4];
static LAW_F: [[[Real; NX]; NOUT]; 3] = [
    [[1.0, 1.0], [0.5, 0.0]],
    [[-1.0, 0.0], [1.0, 0.0]],
    [[0.0, 0.0], [0.0, 0.0]],
];
// Law 1 is u = (-x1, x1 - 0.5) written around x0 = (0.5, 0.25): g = law(x0).
static LAW_G: [[Real; NOUT]; 3] = [[0.0, 0.25], [-0.5, 0.0], [2.0, 3.0]];
static LAW_X0: [[Real; NX]; 3] = [[0.0, 0.0], [0.5, 0.25], [0.0, 0.0]];
static LEAF_LAW: [u8; 3] = [0, 1, 2];
static LEAF_ROWS_BEGIN: [u8; 4] = [0, 0, 0, 1];
static LEAF_ROWS: [u8; 1] = [0];
// The box and DOMAIN_B include the domain check's slack, 1e-9 here.
static BOX_LOWER: [Real; NX] = [-1.000000001, -1.000000001];
static BOX_UPPER: [Real; NX] = [1.000000001, 1.000000001];
#[allow(clippy::approx_constant)]
static DOMAIN_A: [[Real; NX]; 1] = [[0.7071067811865476, 0.7071067811865476]];
static DOMAIN_B: [Real; 1] = [1.0606601727798213];
static U_LOWER: [Real; NU] = [-1.0];
static U_UPPER: [Real; NU] = [1.0];
static U_A: [[Real; NU]; 0] = [];
static U_B: [Real; 0] = [];
static SAFE_INPUT: [Real; NU] = [0.125];

include!("../icgen_kernel.rs");

/// The failed checks of the C test's list, evaluated by this kernel.
pub fn failures() -> Vec<String> {
    let inf = Real::INFINITY;
    let nan = Real::NAN;
    let cases: [(Real, Real, Status, Real, Real); 18] = [
        // Interior points of each leaf.
        (-0.5, 0.25, Status::InDomain, -0.25, 0.0),
        (0.5, 0.25, Status::InDomain, -0.5, 0.0),
        (0.75, -0.5, Status::InDomain, -0.75, 0.25),
        // The law of leaf 2 leaves U and the coefficient leaves [0, 1]: both clamped.
        (0.5, 0.75, Status::InDomain, 1.0, 1.0),
        // Tie rule: a.x == b goes left.
        (0.0, 0.25, Status::InDomain, 0.25, 0.25),
        (0.5, 0.5, Status::InDomain, -0.5, 0.0),
        // A negative coefficient is clamped to 0.
        (-1.0, 0.0, Status::InDomain, -1.0, 0.0),
        // On the domain boundary and within the slack: inside.
        (1.0, -1.0, Status::InDomain, -1.0, 0.5),
        (1.0 + 5e-10, 0.0, Status::InDomain, -1.0, 0.5 + 5e-10),
        // Leaf 2 tests its domain row: inside below x0 + x1 = 1.5, outside above.
        (0.6, 0.8, Status::InDomain, 1.0, 1.0),
        (0.9, 0.9, Status::OutOfDomain, 1.0, 1.0),
        // Outside: the leaf's law clamped into U, c = 1.
        (3.0, 0.0, Status::OutOfDomain, -1.0, 1.0),
        (-0.5, -2.0, Status::OutOfDomain, -1.0, 1.0),
        (-0.5, 1.25, Status::OutOfDomain, 0.75, 1.0),
        // A finite state so far out that the law overflows: the safe input, c = 1.
        (-1e308, -1e308, Status::OutOfDomain, 0.125, 1.0),
        // Non-finite: the safe input, c = 1.
        (nan, 0.0, Status::NotFinite, 0.125, 1.0),
        (0.0, inf, Status::NotFinite, 0.125, 1.0),
        (-inf, nan, Status::NotFinite, 0.125, 1.0),
    ];
    let near = |a: Real, b: Real| (a - b).abs() <= 1e-15;
    cases
        .iter()
        .filter_map(|&(x0, x1, status, u, c)| {
            let (s, out) = evaluate(&[x0, x1]);
            let split = evaluate_split(&[x0, x1]);
            let same = split.0 == s && split.1[0].to_bits() == out[0].to_bits() && split.2.to_bits() == out[1].to_bits();
            (!same || s != status || !near(out[0], u) || !near(out[1], c))
                .then(|| format!("x = ({x0}, {x1}): {s:?} {out:?}, expected {status:?} [{u}, {c}]"))
        })
        .collect()
}

/// The kernel's clamp of `u` into U (the coefficient slot left at 0).
pub fn clamp(u: &[Real; NU]) -> [Real; NU] {
    let mut out = [0.0; NOUT];
    out[..NU].copy_from_slice(u);
    into_input_set(&mut out);
    let mut v = [0.0; NU];
    v.copy_from_slice(&out[..NU]);
    v
}
