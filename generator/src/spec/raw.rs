//! The law.toml file as written (version 1): serde types that mirror the file exactly.
//!
//! Nothing is checked here beyond TOML syntax, key names and value types (every table
//! denies unknown keys); [`crate::spec::Problem`] does the validation.

use serde::{Deserialize, Serialize};

/// A matrix as written in TOML: a list of rows, each a list of numbers.
pub type RawMatrix = Vec<Vec<f64>>;

/// The whole law.toml file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LawFile {
    /// `version`: the file-format version. Optional; only `1` is accepted (default 1).
    pub version: Option<i64>,
    /// `name`: name of the law; a C identifier, used as the default symbol prefix.
    pub name: String,
    /// `[plant]`: the polytopic plant model.
    pub plant: RawPlant,
    /// `[constraints]`: state, input, disturbance and output constraints.
    pub constraints: RawConstraints,
    /// `[inner]`: the performance (inner, high-gain) controller.
    pub inner: RawInner,
    /// `[outer]`: the domain (outer, low-gain) controller. Needed by every law except `mpc`
    /// and `interpolating-qp` with `[[controller]]` tables.
    pub outer: Option<RawOuter>,
    /// `[[controller]]`: controllers 2..s of `law.kind = "interpolating-qp"` (controller 1,
    /// the performance controller, is `[inner]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controller: Vec<RawController>,
    /// `[[ellipsoid]]`: ellipsoidal invariant-set designs of Ch. 2 ((2.29), (2.30),
    /// (2.55), (2.58)) that `icgen sets` reports and draws; the law does not use them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ellipsoid: Vec<RawEllipsoidDesign>,
    /// `[law]`: which control law to build.
    pub law: RawLaw,
    /// `[codegen]`: options of the emitted code. Optional.
    pub codegen: Option<RawCodegen>,
    /// `[tolerances]`: overrides of the numerical tolerances. Optional.
    pub tolerances: Option<RawTolerances>,
    /// `[signals]`: names and units of the states, inputs and outputs. Optional.
    pub signals: Option<RawSignals>,
    /// `[operating_point]`: the equilibrium the plant runs at, in absolute signals; with
    /// it `[constraints]` and `codegen.safe_input` are absolute. Optional.
    pub operating_point: Option<RawOperatingPoint>,
}

/// `[operating_point]`: `x` (x_eq), `u` (u_eq) and what the plant matrices act on.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawOperatingPoint {
    /// `x`: the operating state x_eq, one number per state.
    pub x: Vec<f64>,
    /// `u`: the operating input u_eq, one number per input.
    pub u: Vec<f64>,
    /// `model`: `"deviation"` (default: A, B act on x - x_eq and u - u_eq, as a
    /// linearisation does) or `"absolute"` (A, B act on the absolute signals; then
    /// x_eq = A_i x_eq + B_i u_eq is checked at every model vertex).
    pub model: Option<String>,
}

/// `[signals]`: `x`, `u` and `y`, each a list of `{ name, unit }`, one per component.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawSignals {
    /// The states (state-space plants only).
    pub x: Option<Vec<RawSignal>>,
    /// The inputs.
    pub u: Option<Vec<RawSignal>>,
    /// The outputs (with `plant.C`, or an input–output plant).
    pub y: Option<Vec<RawSignal>>,
}

/// One signal: a name (an identifier) and an optional unit.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawSignal {
    /// `name`: letters, digits and `_`, starting with a letter.
    pub name: String,
    /// `unit`: free text such as `"m/s"`.
    pub unit: Option<String>,
}

/// One matrix or a list of matrices (the vertices of a polytopic model).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(
    untagged,
    expecting = "plant.A and plant.B expect a matrix (a list of rows, e.g. [[1, 0], [0, 1]]) or a list of matrices (one per model vertex)"
)]
pub enum RawMatrixList {
    /// A single matrix: a nominal (one-vertex) model for this coefficient.
    One(RawMatrix),
    /// One matrix per model vertex.
    Many(Vec<RawMatrix>),
}

/// `[plant]`: `x(k+1) = A(k) x(k) + B(k) u(k) + D w(k)`, `y = C x`, with
/// `(A(k), B(k))` in the convex hull of the vertices `(A_j, B_j)`; or, with `[[plant.io]]`
/// tables instead of `A` and `B`, the input–output model (6.1)/(6.2) that icgen realises
/// in state space (Ch. 6).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawPlant {
    /// `A`: list of n×n matrices (a single matrix is accepted as a one-entry list).
    #[serde(rename = "A")]
    pub a: Option<RawMatrixList>,
    /// `B`: list of n×m matrices. With q entries of `A` and one of `B`, B is shared (and
    /// vice versa); equal counts pair up as `(A_j, B_j)`.
    #[serde(rename = "B")]
    pub b: Option<RawMatrixList>,
    /// `D`: optional n×d disturbance input matrix. Requires `constraints.w`. With
    /// `[[plant.io]]`: the p×d matrix multiplying w(k) in (6.1) (default the identity).
    #[serde(rename = "D")]
    pub d: Option<RawMatrix>,
    /// `C`: optional p×n output matrix, needed by `constraints.y` (not with
    /// `[[plant.io]]`: the realisation's C is `[I 0 … 0]`).
    #[serde(rename = "C")]
    pub c: Option<RawMatrix>,
    /// `A_c`: continuous-time state matrices (n×n, one per vertex), instead of `A`;
    /// needs `sample_time`.
    #[serde(rename = "A_c")]
    pub a_c: Option<RawMatrixList>,
    /// `B_c`: continuous-time input matrices, instead of `B` (paired with `A_c` as `B`
    /// is with `A`).
    #[serde(rename = "B_c")]
    pub b_c: Option<RawMatrixList>,
    /// `D_c`: continuous-time disturbance input, instead of `D`.
    #[serde(rename = "D_c")]
    pub d_c: Option<RawMatrix>,
    /// `sample_time`: the sampling period T of a continuous-time plant (> 0).
    pub sample_time: Option<f64>,
    /// `vertices`: `"paired"` (default: A_j with B_j, or one matrix shared) or
    /// `"product"` (Theorem 2.1: A and B vary independently, every (A_i, B_j) is a model
    /// vertex).
    pub vertices: Option<String>,
    /// `discretisation`: `"zoh"` (zero-order hold, default) or `"euler"` (forward Euler).
    pub discretisation: Option<String>,
    /// `[[plant.io]]`: one table per extreme coefficient set of the input–output model
    /// `y(k+1) + E_1 y(k) + … + E_s y(k−s+1) = N_1 u(k) + … + N_s u(k−s+1) + D w(k)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub io: Vec<RawIoCoefficients>,
    /// `realisation`: `"nominal"` ((6.4)–(6.6), minimal for SISO; one coefficient set) or
    /// `"robust"` ((6.12)–(6.14), state = past outputs and inputs). Default: nominal with
    /// one `[[plant.io]]` table, robust with several.
    pub realisation: Option<String>,
}

/// `[[plant.io]]`: the coefficients `E_1..E_s` and `N_1..N_r` of one extreme realisation
/// of (6.2). The shorter list is padded with zero matrices.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawIoCoefficients {
    /// `E`: the output coefficients, p×p matrices (or numbers when p = 1).
    #[serde(rename = "E")]
    pub e: RawCoefficients,
    /// `N`: the input coefficients, p×m matrices (or numbers when p = m = 1).
    #[serde(rename = "N")]
    pub n: RawCoefficients,
}

/// A list of coefficient matrices, or of numbers for a single-output (and, for `N`,
/// single-input) model.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(
    untagged,
    expecting = "plant.io.E and plant.io.N expect a list of numbers (one output and one input) or a list of matrices (E_i is p×p, N_i is p×m)"
)]
pub enum RawCoefficients {
    /// One number per coefficient (1×1 matrices).
    Numbers(Vec<f64>),
    /// One matrix per coefficient.
    Matrices(Vec<RawMatrix>),
}

/// `[constraints]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawConstraints {
    /// `x`: state constraint set X (required for a state-space plant; not with
    /// `[[plant.io]]`, whose X icgen computes from `y` and `u`).
    pub x: Option<RawSet>,
    /// `u`: input constraint set U.
    pub u: RawSet,
    /// `w`: disturbance set W (optional; required when `plant.D` is given).
    pub w: Option<RawSet>,
    /// `y`: output constraint set on `y = C x` (optional; requires `plant.C`; required
    /// with `[[plant.io]]`).
    pub y: Option<RawSet>,
}

/// A constraint set: either a box `{ lower = [...], upper = [...] }` or a polytope
/// `{ F = [[...]], g = [...] }` meaning `{ v : F v <= g }`. Exactly one form.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawSet {
    /// `lower`: lower bounds of the box form.
    pub lower: Option<Vec<f64>>,
    /// `upper`: upper bounds of the box form.
    pub upper: Option<Vec<f64>>,
    /// `F`: row matrix of the polytope form.
    #[serde(rename = "F")]
    pub f: Option<RawMatrix>,
    /// `g`: right-hand side of the polytope form.
    pub g: Option<Vec<f64>>,
}

/// `[inner]`: exactly one of `gain` or `lqr`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawInner {
    /// `gain`: m×n state-feedback gain K, `u = K x` (book sign convention).
    pub gain: Option<RawMatrix>,
    /// `lqr`: LQR weights; the gain is computed from the nominal (first) model vertex.
    pub lqr: Option<RawLqr>,
    /// `saturated`: for `law.kind = "interpolating-ellipsoids"`, controller 1 is
    /// `u = sat(K_1 x)` with its ellipsoid of (2.55) (default false: `u = K_1 x` with
    /// its ellipsoid of (2.29)).
    pub saturated: Option<bool>,
    /// `ellipsoid`: for `law.kind = "interpolating-ellipsoids"`, a given n×n P_1 of the
    /// invariant ellipsoid E(P_1) instead of the designed one.
    pub ellipsoid: Option<RawMatrix>,
}

/// `lqr = { Q = [[...]], R = [[...]] }`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawLqr {
    /// `Q`: n×n state weight, symmetric positive semidefinite.
    #[serde(rename = "Q")]
    pub q: RawMatrix,
    /// `R`: m×m input weight, symmetric positive definite.
    #[serde(rename = "R")]
    pub r: RawMatrix,
}

/// `[[controller]]`: one more controller of a QP interpolation, linear (Sect. 4.5, 5.3)
/// or saturated (Sect. 4.6, 5.4).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawController {
    /// `gain`: m×n gain K_i, `u = K_i x`. Exactly one of `gain` and `lqr`.
    pub gain: Option<RawMatrix>,
    /// `lqr`: the gain K_i is the LQR gain of these weights (nominal model).
    pub lqr: Option<RawLqr>,
    /// `saturated`: the controller is `u = sat(K_i x)` over Ω_s^{H_i} (Sect. 4.6, 5.4)
    /// instead of `u = K_i x` over Ω_i (default false).
    pub saturated: Option<bool>,
    /// `auxiliary_gain`: the m×n auxiliary gain H_i of Theorem 2.3 for a saturated
    /// controller; default: the H of the LMI (2.55).
    pub auxiliary_gain: Option<RawMatrix>,
    /// `weights`: Q_i and R_i of the decrease condition (4.60) that the Lyapunov matrix
    /// P_i of (4.62)/(5.26) satisfies; default: `lqr`'s weights, or identities.
    pub weights: Option<RawLqr>,
    /// `lyapunov`: a given n×n P_i (symmetric positive definite, satisfying (4.61) or
    /// (5.25)) instead of the one computed by (4.62)/(5.26).
    pub lyapunov: Option<RawMatrix>,
    /// `ellipsoid`: for `law.kind = "interpolating-ellipsoids"`, a given n×n P_i of the
    /// invariant ellipsoid E(P_i) instead of the designed one.
    pub ellipsoid: Option<RawMatrix>,
}

/// `[[ellipsoid]]`: one ellipsoidal design of Sects. 2.3.3 and 2.4.3.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawEllipsoidDesign {
    /// `design`: `"invariant"` (2.29), `"contractive"` (2.30), `"saturated"` (2.55) or
    /// `"saturated-gain"` (2.58).
    pub design: String,
    /// `gain`: the m×n gain K of `u = K x` (`invariant`, `contractive`: optional, designed
    /// as `K = Y P⁻¹` when left out) or of `u = sat(K x)` (`saturated`: required); not
    /// with `saturated-gain`, which designs K.
    pub gain: Option<RawMatrix>,
    /// `P`: a given n×n shape matrix of `E(P) = {x : xᵀP⁻¹x <= 1}`, checked instead of
    /// designed (with `saturated-gain`: the E(P) of the first stage, with
    /// `auxiliary_gain`).
    #[serde(rename = "P")]
    pub p: Option<RawMatrix>,
    /// `auxiliary_gain`: a given m×n auxiliary gain H (Theorem 2.3) with a given `P`
    /// (`saturated`, `saturated-gain`).
    pub auxiliary_gain: Option<RawMatrix>,
    /// `contraction_rate`: λ with `0 < λ < 1` (`contractive` only): every closed-loop
    /// vertex maps E(P) into λ·E(P) (default `1 - 1e-6`, the strict (2.30)).
    pub contraction_rate: Option<f64>,
    /// `trace_weight`: n positive numbers w; the design maximises `Σ w_i P_ii` instead
    /// of trace P (default all 1, the book's objective).
    pub trace_weight: Option<Vec<f64>>,
}

/// `[outer]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawOuter {
    /// `kind`: `"vertex"` or `"saturated"`.
    pub kind: String,
    /// `horizon`: N of the controlled invariant set C_N (kind `"vertex"`).
    pub horizon: Option<i64>,
    /// `gain`: m×n gain K_s of the saturated controller `sat(K_s x)` (kind `"saturated"`).
    pub gain: Option<RawMatrix>,
    /// `max_iterations`: stop Procedure 2.4 after this many steps (kind `"saturated"`). When
    /// the sequence C_i has not become stationary by then, the last C_i is used: it is
    /// invariant for `sat(K_s x)` (Remark 2.4), an inner approximation of Ω_s.
    pub max_iterations: Option<i64>,
}

/// `[law]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawLaw {
    /// `kind`: `"vertex"`, `"interpolating-lp"`, `"interpolating-two-level"`,
    /// `"interpolating-qp"` or `"mpc"`.
    pub kind: String,
    /// `explicit`: build the explicit PWA law (default true) or solve online.
    pub explicit: Option<bool>,
    /// `merge`: merge regions with identical affine laws (default true).
    pub merge: Option<bool>,
    /// `intermediate_horizon`: s of the intermediate set C_s (`interpolating-two-level`).
    pub intermediate_horizon: Option<i64>,
    /// `horizon`: prediction horizon (`mpc`).
    pub horizon: Option<i64>,
    /// `terminal`: dual-mode terminal ingredients (3.24), terminal cost P and terminal
    /// set Ω_max of the LQR gain (`mpc`; default true).
    pub terminal: Option<bool>,
    /// `[law.iss]`: the ISS cost of Sect. 5.5 (`interpolating-qp` between linear
    /// controllers) instead of the P_i of (4.62)/(5.26).
    pub iss: Option<RawIss>,
}

/// `[law.iss]`: one quadratic cost over `z = [x, r_2 … r_s]` designed by the LMI
/// (5.72)/(5.73) (Sect. 5.5).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawIss {
    /// `Q`: n×n state weight of (5.67), symmetric positive semidefinite.
    #[serde(rename = "Q")]
    pub q: RawMatrix,
    /// `R`: m×m input weight of (5.67), symmetric positive definite.
    #[serde(rename = "R")]
    pub r: RawMatrix,
    /// `structure`: `"block-diagonal"` (5.78) (default) or `"full"`.
    pub structure: Option<String>,
    /// `P11`: a given n×n block of P for x (with `Pss`, block-diagonal).
    #[serde(rename = "P11")]
    pub p11: Option<RawMatrix>,
    /// `Pss`: a given (s-1)n square block of P for `r_2 … r_s` (with `P11`).
    #[serde(rename = "Pss")]
    pub pss: Option<RawMatrix>,
    /// `P`: a given full s·n square P.
    #[serde(rename = "P")]
    pub p: Option<RawMatrix>,
}

/// `[codegen]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawCodegen {
    /// `prefix`: C identifier that starts every public symbol (default: `name`).
    pub prefix: Option<String>,
    /// `real`: `"double"` (default) or `"float"`.
    pub real: Option<String>,
    /// `out_of_domain`: `"clamp"` (default) or `"safe"`.
    pub out_of_domain: Option<String>,
    /// `safe_input`: m numbers in U, output on NaN/infinite input (default zeros).
    pub safe_input: Option<Vec<f64>>,
    /// `emit_coefficient`: also emit an entry point returning c*(x) (default false).
    pub emit_coefficient: Option<bool>,
}

/// `[tolerances]`: each key overrides the field of the same name of [`crate::Tol`].
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawTolerances {
    /// `feasibility`: slack of the test `a·x <= b` (default 1e-8;
    /// [`crate::Tol::feasibility`]).
    pub feasibility: Option<f64>,
    /// `redundancy`: slack for dropping implied or duplicate rows (default 1e-8;
    /// [`crate::Tol::redundancy`]).
    pub redundancy: Option<f64>,
    /// `containment`: slack of `P ⊆ Q` and of the certificate (default 1e-7;
    /// [`crate::Tol::containment`]).
    pub containment: Option<f64>,
    /// `zero_pivot`: magnitude below which pivots and norms count as zero (default 1e-10;
    /// [`crate::Tol::zero_pivot`]).
    pub zero_pivot: Option<f64>,
    /// `solver`: accuracy asked of the interior-point LP solver (default 1e-10;
    /// [`crate::Tol::solver`]).
    pub solver: Option<f64>,
    /// `sdp`: accuracy asked of the SDP solver, used as `max(solver, sdp)` (default 1e-8;
    /// [`crate::Tol::sdp`]).
    pub sdp: Option<f64>,
    /// `law_identity`: coefficient distance under which two affine laws are one (default
    /// 1e-9; [`crate::Tol::law_identity`]).
    pub law_identity: Option<f64>,
}
