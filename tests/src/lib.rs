//! Shared code of the equivalence suite: the bindings of the emitted C, the emitted Rust
//! modules, the registry of generated laws (all produced by `build.rs`), and the point
//! sets the tests evaluate.

pub mod golden;
pub mod implicit;
pub mod implicit_qp;
pub mod points;
pub mod st;

/// The embedded LP and QP kernels' last safety net on a normalised input, in their
/// operation order (so the result is bit for bit theirs): the clamp into the box
/// `lower`, `upper` (a polytopic U: its bounding box), then, for a polytopic U, the
/// scaling towards the origin by the smallest `rhs_r / (rows_r · u)` over the rows that
/// `u` violates.
pub fn into_input_set(u: &mut [f64], lower: &[f64], upper: &[f64], rows: &[Vec<f64>], rhs: &[f64]) {
    for ((v, lo), hi) in u.iter_mut().zip(lower).zip(upper) {
        if *v < *lo {
            *v = *lo;
        } else if *v > *hi {
            *v = *hi;
        }
    }
    let mut scale = 1.0;
    for (row, b) in rows.iter().zip(rhs) {
        let mut s = 0.0;
        for (a, v) in row.iter().zip(u.iter()) {
            s += a * v;
        }
        if s > *b {
            let q = *b / s;
            if q < scale {
                scale = q;
            }
        }
    }
    if scale < 1.0 {
        for v in u.iter_mut() {
            *v *= scale;
        }
    }
}

/// `bindgen` output for every emitted header and the kernel's unit tests.
#[allow(
    non_upper_case_globals,
    non_camel_case_types,
    non_snake_case,
    dead_code,
    clippy::all
)]
pub mod bindings {
    include!(concat!(env!("OUT_DIR"), "/bindings.rs"));
}

/// Every emitted Rust module, under its prefix.
pub mod rust_laws {
    include!(concat!(env!("OUT_DIR"), "/rust_laws.rs"));
}

/// What one evaluation of an emitted law returned.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// 0 in the domain, 1 outside, 2 non-finite state.
    pub status: i32,
    pub u: Vec<f64>,
    /// c*(x), for laws emitted with `codegen.emit_coefficient`.
    pub c: Option<f64>,
}

/// One generated law and its two emitted evaluators.
pub struct EmittedLaw {
    /// The example's file stem, or the variant's name.
    pub name: &'static str,
    pub prefix: &'static str,
    /// The law.toml it was generated from.
    pub toml: &'static str,
    /// The folder holding its emitted files.
    pub dir: &'static str,
    pub nx: usize,
    pub nu: usize,
    /// Emitted with `codegen.real = "float"`.
    pub float: bool,
    /// Emitted with `codegen.emit_coefficient = true`.
    pub coefficient: bool,
    /// The emitted C, called through bindgen.
    pub c_eval: Evaluator,
    /// The emitted Rust.
    pub rust_eval: Evaluator,
    /// The emitted C entry point itself, for double laws (benchmarks call it directly).
    pub c_raw: Option<RawEval>,
}

/// An emitted law called from Rust: state in, [`Output`] out.
pub type Evaluator = fn(&[f64]) -> Output;

/// `int <prefix>_eval(const double x[NX], double u[NU])`.
pub type RawEval = unsafe extern "C" fn(*const f64, *mut f64) -> std::os::raw::c_int;

/// Driver executables of one law (see `runtime-c/test/driver.c`).
pub struct Driver {
    pub name: &'static str,
    /// Built with -O2 -g, for valgrind and callgrind.
    pub plain: &'static str,
    /// Built with ASan and UBSan.
    pub sanitized: &'static str,
}

/// What one evaluation of an emitted implicit (LP) law returned.
#[derive(Clone, Debug, PartialEq)]
pub struct LpOutput {
    /// 0 in the domain, 1 outside, 2 non-finite state, 3 solver fallback.
    pub status: i32,
    pub u: Vec<f64>,
    /// c* (1 for statuses 1, 2 and 3).
    pub c: f64,
    /// The pivots of this call.
    pub pivots: u32,
    /// The pivots of vertex control's LP in this call (0 with a saturated outer
    /// controller).
    pub vertex_pivots: u32,
}

/// The warm start an implicit law's adaptor carries between calls: the workspace's basis
/// (empty: a freshly initialised workspace, the cold basis) and, with a vertex outer
/// controller, the basis of vertex control's LP (empty otherwise).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LpWarm {
    pub basis: Vec<u32>,
    pub vertex_basis: Vec<u32>,
}

/// An emitted implicit law called from Rust: state in, [`LpOutput`] out, the warm start
/// read from and written back to `LpWarm`.
pub type LpEvaluator = fn(&[f64], &mut LpWarm) -> LpOutput;

/// One generated implicit law and its emitted evaluators.
pub struct LpLaw {
    /// The example's file stem, or the variant's name.
    pub name: &'static str,
    pub prefix: &'static str,
    /// The law.toml it was generated from.
    pub toml: &'static str,
    /// The folder holding its emitted files.
    pub dir: &'static str,
    pub nx: usize,
    pub nu: usize,
    /// The emitted C, called through bindgen.
    pub c_eval: LpEvaluator,
    /// The emitted Rust.
    pub rust_eval: LpEvaluator,
    /// The same C and Rust built with an iteration cap of 1, for some laws.
    pub c_capped: Option<LpEvaluator>,
    pub rust_capped: Option<LpEvaluator>,
    /// The emitted C over a sequence of states (flattened), with one workspace: initialised
    /// where `starts` is true (or before every call when `cold`); returns a checksum.
    /// For the benchmarks.
    pub c_run: fn(&[f64], &[bool], bool) -> f64,
}

/// One control loop of an emitted output-feedback step function: the emitted history
/// (and, for an implicit law, the workspace) kept across steps.
pub trait OutputFeedbackLoop {
    /// `<prefix>_step` with the measured output `y`.
    fn step(&mut self, y: &[f64]) -> Output;
    /// `<prefix>_history_set_input`.
    fn set_input(&mut self, u: &[f64]);
    /// The status of the last step as the history records it (-1 before the first).
    fn last_status(&self) -> i32;
}

/// A new loop from the past outputs and inputs (flat, newest first; `None`: zeros).
pub type OutputFeedbackStart = fn(Option<&[f64]>, Option<&[f64]>) -> Box<dyn OutputFeedbackLoop>;

/// One generated law of an input-output plant, with its step functions.
pub struct OutputFeedbackLaw {
    pub name: &'static str,
    pub prefix: &'static str,
    pub toml: &'static str,
    pub ny: usize,
    pub nu: usize,
    /// Past outputs and inputs kept (the model's order minus one).
    pub past: usize,
    /// `"explicit"` (an entry of `LAWS`), `"lp"` (of `LP_LAWS`), `"qp"` (of `QP_LAWS`),
    /// `"ellipsoid"` (of `ELLIPSOID_LAWS`) or `"two-level"` (of `TWO_LEVEL_LAWS`).
    pub form: &'static str,
    pub c_loop: OutputFeedbackStart,
    pub rust_loop: OutputFeedbackStart,
}

/// What one evaluation of an emitted implicit QP law returned.
#[derive(Clone, Debug, PartialEq)]
pub struct QpOutput {
    /// 0 in the domain, 1 outside, 2 non-finite state, 3 solver fallback with a feasible
    /// point, 4 solver fallback with u in U only.
    pub status: i32,
    pub u: Vec<f64>,
    /// The working-set changes of this call (0 for a null workspace).
    pub iterations: u32,
}

/// The workspaces an implicit QP law's adaptors carry between calls (C and Rust each
/// their own; `None`: a freshly initialised one on the next call).
#[derive(Default)]
pub struct QpWarm {
    pub c: Option<Box<dyn std::any::Any>>,
    pub rust: Option<Box<dyn std::any::Any>>,
}

/// An emitted implicit QP law called from Rust: state in, [`QpOutput`] out, the
/// workspace kept in `QpWarm`.
pub type QpEvaluator = fn(&[f64], &mut QpWarm) -> QpOutput;

/// One generated implicit QP law and its emitted evaluators.
pub struct QpLaw {
    /// The example's file stem, or the variant's name.
    pub name: &'static str,
    pub prefix: &'static str,
    /// The law.toml it was generated from.
    pub toml: &'static str,
    /// The folder holding its emitted files.
    pub dir: &'static str,
    pub nx: usize,
    pub nu: usize,
    /// The emitted C, called through bindgen.
    pub c_eval: QpEvaluator,
    /// The emitted C with a null workspace (a cold start in a workspace on its stack).
    pub c_null: fn(&[f64]) -> QpOutput,
    /// The emitted Rust.
    pub rust_eval: QpEvaluator,
    /// The same C and Rust built with an iteration cap of 1, for some laws.
    pub c_capped: Option<QpEvaluator>,
    pub rust_capped: Option<QpEvaluator>,
    /// The emitted C over a sequence of states (flattened), with one workspace: initialised
    /// where `starts` is true (or before every call when `cold`); returns a checksum.
    pub c_run: fn(&[f64], &[bool], bool) -> f64,
}

/// What one evaluation of an emitted interpolation over ellipsoids returned
/// (`<prefix>_eval_detail`, `eval_detail`).
#[derive(Clone, Debug, PartialEq)]
pub struct EllipsoidOutput {
    /// 0 in the hull, 1 outside (proved), 2 non-finite state, 3 solver fallback with x in
    /// some E(P_j), 4 solver fallback with x in none.
    pub status: i32,
    pub u: Vec<f64>,
    /// λ_1 … λ_s of the decomposition used.
    pub lambda: Vec<f64>,
    /// The Newton steps of the call.
    pub steps: u32,
}

/// An emitted interpolation over ellipsoids called from Rust.
pub type EllipsoidEvaluator = fn(&[f64]) -> EllipsoidOutput;

/// One generated interpolation over ellipsoids and its emitted evaluators.
pub struct EllipsoidLaw {
    /// The example's file stem, or the variant's name.
    pub name: &'static str,
    pub prefix: &'static str,
    /// The law.toml it was generated from.
    pub toml: &'static str,
    /// The folder holding its emitted files.
    pub dir: &'static str,
    pub nx: usize,
    pub nu: usize,
    /// The controllers (ellipsoids).
    pub s: usize,
    /// The emitted C, called through bindgen.
    pub c_eval: EllipsoidEvaluator,
    /// The emitted Rust.
    pub rust_eval: EllipsoidEvaluator,
    /// The same C and Rust built with a cap of one Newton step.
    pub c_capped: EllipsoidEvaluator,
    pub rust_capped: EllipsoidEvaluator,
    /// The emitted C entry point itself (benchmarks call it directly).
    pub c_raw: RawEval,
}

/// The interpolation over ellipsoids of `name` in the registry.
pub fn ellipsoid_law(name: &str) -> &'static EllipsoidLaw {
    ELLIPSOID_LAWS
        .iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no generated interpolation over ellipsoids named {name}"))
}

/// The registry written by `build.rs` (`LAWS`, `LP_LAWS`, `SKIPPED`, `ST_SKIPPED`, `UNDEFINED_SYMBOLS`,
/// `DRIVERS`, `LP_DRIVERS`, `CLANG_CHECKED`). Its adaptors convert to and from the law's
/// real type, which is `f64` for most laws.
#[allow(clippy::unnecessary_cast, non_camel_case_types)]
mod registry {
    use super::{
        Driver, EllipsoidLaw, EllipsoidOutput, EmittedLaw, Evaluator, LpLaw, LpOutput, LpWarm,
        Output, OutputFeedbackLaw, OutputFeedbackLoop, QpLaw, QpOutput, QpWarm,
    };
    include!(concat!(env!("OUT_DIR"), "/registry.rs"));
}
pub use registry::{
    CLANG_CHECKED, C_FLAGS, DRIVERS, ELLIPSOID_LAWS, LAWS, LP_DRIVERS, LP_LAWS, OUTPUT_FEEDBACK,
    QP_DRIVERS, QP_LAWS, RUST_PANIC_SYMBOLS, SKIPPED, ST_SKIPPED, TWO_LEVEL_DRIVERS,
    TWO_LEVEL_EVALS, TWO_LEVEL_LAWS, UNDEFINED_SYMBOLS, VERTEX_DRIVERS, VERTEX_LAWS,
};

/// `per_law_tests!(check)`: one `#[test]` per generated law, named after it, calling
/// `check(law(name))` (written by build.rs).
#[macro_export]
macro_rules! include_per_law_tests {
    () => {
        include!(concat!(env!("OUT_DIR"), "/per_law_tests.rs"));
    };
}

/// The driver executables of the law `name`.
pub fn driver(name: &str) -> &'static Driver {
    DRIVERS
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("no driver for the law {name}"))
}

/// The driver executables of the implicit law `name`.
pub fn lp_driver(name: &str) -> &'static Driver {
    LP_DRIVERS
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("no driver for the implicit law {name}"))
}

/// The driver executables of the implicit vertex control law `name`.
pub fn vertex_driver(name: &str) -> &'static Driver {
    VERTEX_DRIVERS
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("no driver for the implicit vertex law {name}"))
}

/// The implicit vertex control law (`law.kind = "vertex"`) of `name` in the registry:
/// its evaluators' `LpWarm::basis` is vertex control's basis (`vertex_basis` stays
/// empty), `LpOutput::c` the gauge of x in C_N and `pivots` those of (3.46).
pub fn vertex_law(name: &str) -> &'static LpLaw {
    VERTEX_LAWS
        .iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no generated implicit vertex law named {name}"))
}

/// The driver executables of the implicit QP law `name`.
pub fn qp_driver(name: &str) -> &'static Driver {
    QP_DRIVERS
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("no driver for the implicit QP law {name}"))
}

/// The implicit QP law of `name` in the registry.
pub fn qp_law(name: &str) -> &'static QpLaw {
    QP_LAWS
        .iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no generated implicit QP law named {name}"))
}

/// The implicit law of `name` in the registry.
pub fn lp_law(name: &str) -> &'static LpLaw {
    LP_LAWS
        .iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no generated implicit law named {name}"))
}

/// The law of `name` in the registry.
pub fn law(name: &str) -> &'static EmittedLaw {
    LAWS.iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no generated law named {name}"))
}
