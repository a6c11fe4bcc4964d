//! The IEC 61131-3 Structured Text target: `<prefix>.st`, one `FUNCTION_BLOCK <prefix>`
//! with the tables as `VAR CONSTANT` arrays and the runtime kernel copied verbatim from
//! `runtime-st/icgen_kernel.st` as its body. The syntax of ST — type names, literals,
//! array bounds — is the `filters` module; the tables come from the [`Emission`]
//! model, padded to one entry where the law has none (ST has no empty arrays).
//!
//! Why a `FUNCTION_BLOCK` and not a `FUNCTION`: the law has several outputs (u, the
//! status, c*), which a function block returns as named outputs in every IEC 61131-3
//! implementation (`VAR_OUTPUT` of functions is not accepted everywhere); for an
//! input–output plant the instance keeps the history of outputs and inputs between
//! calls, which a function cannot; and a function block is what PLC programmers
//! instantiate per control loop.
//!
//! Names: the function block is the only global name, and it is the prefix; its
//! constants and work variables are local to it (IEC 61131-3 scopes a POU's variables
//! to the POU), so two laws coexist in one project. The prefix is checked to be a
//! standard ST identifier that is neither a keyword nor one of those local names (ST is
//! case-insensitive).

use askama::Template;

use super::emission::InputSet;
use super::lp_emission::VertexOuter;
use super::{CodegenError, EllipsoidEmission, Emission, EmittedFile, LpEmission, QpEmission};

mod two_level;

/// The hand-written kernel, the body of every emitted explicit law's function block.
pub(crate) const KERNEL: &str = include_str!("../../../runtime-st/icgen_kernel.st");

/// The hand-written LP kernel, the body of every emitted implicit LP law's function block,
/// with the outer controller's piece in place of [`OUTER_MARKER`].
pub(crate) const LP_KERNEL: &str = include_str!("../../../runtime-st/icgen_lp.st");

/// The LP kernel's outer controller: sat(K_s x) (`runtime-c/icgen_lp_saturated.c`).
pub(crate) const LP_SATURATED: &str = include_str!("../../../runtime-st/icgen_lp_saturated.st");

/// The LP kernel's outer controller: vertex control's LP (3.46)
/// (`runtime-c/icgen_lp_vertex.c`).
pub(crate) const LP_VERTEX: &str = include_str!("../../../runtime-st/icgen_lp_vertex.st");

/// The inner controller of the LP kernel: the gain K.
pub(crate) const LP_INNER_GAIN: &str = include_str!("../../../runtime-st/icgen_lp_inner_gain.st");

/// The hand-written kernel of the implicit vertex control law (`law.kind = "vertex"`),
/// the body of its function block (`runtime-c/icgen_lp_vertex_law.c` step by step), with
/// [`LP_VERTEX`] in place of [`OUTER_MARKER`].
pub(crate) const LP_VERTEX_LAW: &str = include_str!("../../../runtime-st/icgen_lp_vertex_law.st");

/// The hand-written QP kernel, the body of every emitted implicit MPC and
/// QP-interpolation law's function block (`runtime-c/icgen_qp.c` step by step).
pub(crate) const QP_KERNEL: &str = include_str!("../../../runtime-st/icgen_qp.st");

/// The hand-written ellipsoid kernel, the body of every emitted interpolation over
/// ellipsoids' function block (`runtime-c/icgen_ellipsoid.c` step by step).
pub(crate) const ELLIPSOID_KERNEL: &str = include_str!("../../../runtime-st/icgen_ellipsoid.st");

/// The line of [`LP_KERNEL`] that the outer controller's piece replaces (the place of the
/// C's calls of `icgen_outer_part` / `icgen_outer_input`), and of [`LP_VERTEX_LAW`] that
/// [`LP_VERTEX`] replaces (the place of the C's calls of `icgen_vx_control`).
const OUTER_MARKER: &str = "(* icgen: the outer controller *)\n";

/// `host` (the file `file` of `runtime-st/`) with `piece` in place of its marker line.
fn with_piece(host: &str, file: &str, piece: &str) -> String {
    assert_eq!(
        host.matches(OUTER_MARKER).count(),
        1,
        "bug in icgen: runtime-st/{file} has not exactly one outer controller marker"
    );
    host.replacen(OUTER_MARKER, piece, 1).trim_end().to_string()
}

/// The lines of [`LP_KERNEL`] that the inner controller's piece replaces (the places of
/// the C's calls of `icgen_inner_part`: in Ω_max, and after the LP).
const INNER_MARKER: &str = "(* icgen: the inner controller *)\n";

/// `kernel` (the LP kernel with its outer controller) with `piece` in place of both inner
/// controller markers.
fn with_inner_piece(kernel: &str, piece: &str) -> String {
    assert_eq!(
        kernel.matches(INNER_MARKER).count(),
        2,
        "bug in icgen: runtime-st/icgen_lp.st has not exactly two inner controller markers"
    );
    kernel.replace(INNER_MARKER, piece)
}

/// The body of an implicit LP law's function block: the LP kernel with the piece of its
/// outer controller in place of the marker line and the gain K as its inner controller.
fn lp_kernel(vertex: bool) -> String {
    let piece = if vertex { LP_VERTEX } else { LP_SATURATED };
    with_inner_piece(&with_piece(LP_KERNEL, "icgen_lp.st", piece), LP_INNER_GAIN)
}

/// The body of an implicit vertex control law's function block: its kernel with vertex
/// control's LP (3.46) in place of the marker line.
fn vertex_law_kernel() -> String {
    with_piece(LP_VERTEX_LAW, "icgen_lp_vertex_law.st", LP_VERTEX)
}

/// The names the emitted function block declares inside itself (its interface, its
/// constants, its tables and the kernel's work variables).
const LOCAL_NAMES: &[&str] = &[
    "x",
    "u",
    "c",
    "status",
    "status_in_domain",
    "status_out_of_domain",
    "status_not_finite",
    "nx",
    "nu",
    "nout",
    "coefficient_max",
    "n_internal",
    "root",
    "depth",
    "max_leaf_rows",
    "u_is_box",
    "n_u",
    "out_of_domain_safe",
    "hyperplane_a",
    "hyperplane_b",
    "node_hyperplane",
    "node_left",
    "node_right",
    "leaf_law",
    "law_f",
    "law_g",
    "law_x0",
    "box_lower",
    "box_upper",
    "leaf_rows_begin",
    "leaf_rows",
    "domain_a",
    "domain_b",
    "u_lower",
    "u_upper",
    "u_a",
    "u_b",
    "safe_input",
    "i",
    "j",
    "k",
    "r",
    "h",
    "node",
    "leaf",
    "law",
    "level",
    "first",
    "last",
    "s",
    "q",
    "scale",
    "inside",
    "safe",
    "dx",
    "out",
    "y",
    "reset",
    "y_init",
    "u_init",
    "use_applied",
    "u_applied",
    "ny",
    "past",
    "history_len",
    "of_t",
    "z",
    "y_past",
    "u_past",
    "history",
    // The LP function block's own names.
    "cold_start",
    "pivots",
    "status_solver_fallback",
    "lp_optimal",
    "lp_bad_start",
    "lp_failed",
    "nz",
    "n_rows",
    "n_param",
    "n_domain",
    "iteration_cap",
    "degenerate_run",
    "tol_primal",
    "tol_dual",
    "tol_pivot",
    "tol_singular",
    "c_zero",
    "inner_in_domain",
    "domain_implied",
    "lp_a",
    "lp_b0",
    "lp_e",
    "domain_slack",
    "cold_basis",
    "x_unit_inv",
    "u_unit",
    "gain_k",
    "gain_ks",
    "basis",
    // The outer controller's interface in the LP kernel.
    "pass",
    "lp_solved",
    "run_outer",
    "outer_part",
    "outer_warm",
    "outer_ok",
    "alone_done",
    "boxed",
    "ro",
    "uo",
    // The inner controller's interface in the LP kernel.
    "run_inner",
    "inner_ok",
    "ri",
    "ui",
    // The two-level law's function block (its levels' names start with lo_ and hi_).
    "lower_pivots",
    "lower_vertex_pivots",
    "in_c_s",
    "answered",
    "xs_c_s",
    // Vertex control's LP (3.46).
    "vertex_pivots",
    "vertex_basis",
    "vx_optimal",
    "vx_bad_start",
    "vx_failed",
    "vx_n",
    "vx_iteration_cap",
    "vx_degenerate_run",
    "vx_tol_primal",
    "vx_tol_dual",
    "vx_tol_pivot",
    "vx_tol_singular",
    "vx_v",
    "vx_u",
    "vx_cold_basis",
    "vattempt",
    "vit",
    "vmade",
    "vdegenerate",
    "vleave",
    "venter",
    "vresult",
    "best_t",
    "best_a",
    "va",
    "slack",
    "beta",
    "vbland",
    "vfinished",
    "in_basis",
    "vwork",
    "vperm",
    "vm",
    "vy",
    "vlam",
    "vd",
    "vw",
    // The implicit vertex control law's own names.
    "vx_domain",
    "vx_domain_slack",
    "n_u_rows",
    "u_tol",
    "u_rows",
    "u_rhs",
    // The QP function block's own names.
    "iterations",
    "status_solver_fallback_input_only",
    "qp_optimal",
    "qp_infeasible",
    "qp_failed",
    "phase_warm",
    "phase_dual",
    "phase_scan",
    "phase_step",
    "upd_none",
    "upd_add",
    "upd_remove",
    "out_safe",
    "out_point",
    "out_simple",
    "n_controllers",
    "zero_pivot",
    "two_64",
    "two_m64",
    "two_32",
    "two_m32",
    "has_linear",
    "is_mpc",
    "qp_a",
    "qp_b0",
    "qp_e",
    "qp_f",
    "qp_j0",
    "tail_x",
    "tail_z",
    "gains",
    "saturated",
    "active",
    "n_active",
    "candidate",
    "candidate_valid",
    "jm",
    "rm",
    "lambda",
    "f",
    "w",
    "in_set",
    "act",
    "col",
    "ctl",
    "ev",
    "gi",
    "g",
    "phase",
    "upd",
    "out_mode",
    "wi",
    "kd",
    "scans",
    "changes",
    "solve_made",
    "n_warm",
    "row",
    "pos",
    "rm_pos",
    "pending_pos",
    "add_row",
    "r0",
    "lam_at",
    "all_sq",
    "free_sq",
    "viol",
    "d2",
    "t1",
    "ti",
    "li",
    "lambda_p",
    "add_lambda",
    "most",
    "ax",
    "ay",
    "gm",
    "gxs",
    "gys",
    "gh",
    "gc",
    "gs",
    "gr",
    "gx",
    "gy",
    "tx",
    "ty",
    "sv",
    "sc",
    "sy",
    "sq",
    "r1",
    "lam",
    "kr",
    "spanned",
    "full",
    "do_dir",
    "do_refresh",
    "pending",
    "found",
    "have",
    "feasible",
    "shift",
    "zi",
    "rate",
    "yv",
    "jtf",
    "tail",
    "p",
    "it",
    "attempt",
    "entering",
    "leaving",
    "degenerate",
    "made",
    "failure",
    "run_result",
    "swap",
    "v",
    "t",
    "t_max",
    "best",
    "l",
    "worst",
    "coefficient",
    "outer",
    "lo",
    "hi",
    "in_box",
    "in_omega_max",
    "outside",
    "in_dom",
    "bad",
    "finished",
    "singular",
    "bland",
    "better",
    "not_finite",
    "xs",
    "bp",
    "cost",
    "mult",
    "d",
    "rhs",
    "tv",
    "work",
    "perm",
    "m",
    // The ellipsoid function block's own names.
    "steps",
    "el_solved",
    "el_infeasible",
    "el_failed",
    "n1",
    "max_steps",
    "max_halvings",
    "tau_start",
    "growth",
    "tau_max",
    "centred",
    "final_centred",
    "infeasible_margin",
    "el_p",
    "el_l_inv",
    "a",
    "b",
    "sk",
    "newton",
    "alone_j",
    "gv",
    "head",
    "tau",
    "ww",
    "cw",
    "factor",
    "denom",
    "coeff",
    "dotv",
    "decrement",
    "alpha",
    "do_barrier",
    "do_alone",
    "do_input",
    "do_outside",
    "positive",
    "moved",
    "at_centre",
    "cand",
    "dy",
    "at_v",
    "at_head",
    "at_q",
    "nt_v",
    "nt_head",
    "nt_q",
    "el_pair",
    "secular_max_steps",
    "secular_tol",
    "converged",
    "pad",
    "pad_growth",
    "pad_max",
    "pair_margin",
    "el_t",
    "el_sigma",
    "el_w",
    "lam",
    "pad_now",
    "wt",
    "trial",
    "delta",
    "fv",
    "hv",
    "mu_lambda",
    "slope",
    "tl",
    "tr",
    "tmin",
    "mu",
    "nv",
    "s3",
    "sg",
    "dd",
    "dmu",
    "res",
    "x_abs",
    "x_eq",
    "u_eq",
    "u_abs_lower",
    "u_abs_upper",
    "norm_b",
    "norm_sb",
    "sigma_max2",
    "try_accept",
    "bv",
    "sb",
    "vv",
    // The ellipsoid kernel's dual point (not `y`: that is the measured output of an
    // input-output plant's function block).
    "yd",
];

/// IEC 61131-3 (3rd edition) keywords and standard type and function names that a prefix
/// must not be (lower case; ST is case-insensitive).
const RESERVED: &[&str] = &[
    "abs",
    "acos",
    "action",
    "add",
    "and",
    "and_then",
    "any",
    "array",
    "asin",
    "at",
    "atan",
    "bool",
    "by",
    "byte",
    "case",
    "char",
    "class",
    "concat",
    "configuration",
    "constant",
    "continue",
    "cos",
    "ctd",
    "ctu",
    "ctud",
    "date",
    "date_and_time",
    "dint",
    "div",
    "do",
    "dt",
    "dword",
    "else",
    "elsif",
    "end_action",
    "end_case",
    "end_class",
    "end_configuration",
    "end_for",
    "end_function",
    "end_function_block",
    "end_if",
    "end_interface",
    "end_method",
    "end_namespace",
    "end_program",
    "end_repeat",
    "end_resource",
    "end_step",
    "end_struct",
    "end_transition",
    "end_type",
    "end_var",
    "end_while",
    "eq",
    "exit",
    "exp",
    "expt",
    "extends",
    "false",
    "final",
    "for",
    "from",
    "function",
    "function_block",
    "ge",
    "gt",
    "if",
    "implements",
    "initial_step",
    "int",
    "interface",
    "internal",
    "limit",
    "lint",
    "ln",
    "ldate",
    "ldt",
    "le",
    "log",
    "lreal",
    "lt",
    "ltime",
    "lword",
    "max",
    "method",
    "min",
    "mod",
    "move",
    "mul",
    "mux",
    "namespace",
    "ne",
    "non_retain",
    "not",
    "null",
    "of",
    "on",
    "or",
    "or_else",
    "overlap",
    "override",
    "priority",
    "private",
    "program",
    "protected",
    "public",
    "read_only",
    "read_write",
    "real",
    "ref",
    "ref_to",
    "repeat",
    "resource",
    "retain",
    "return",
    "rol",
    "ror",
    "sel",
    "shl",
    "shr",
    "sin",
    "single",
    "sint",
    "sqrt",
    "step",
    "string",
    "struct",
    "sub",
    "super",
    "tan",
    "task",
    "then",
    "this",
    "time",
    "time_of_day",
    "to",
    "tod",
    "tof",
    "ton",
    "tp",
    "transition",
    "true",
    "trunc",
    "type",
    "udint",
    "uint",
    "ulint",
    "until",
    "using",
    "usint",
    "var",
    "var_access",
    "var_config",
    "var_external",
    "var_global",
    "var_in_out",
    "var_input",
    "var_output",
    "var_temp",
    "wchar",
    "while",
    "with",
    "word",
    "wstring",
    "xor",
];

/// Values of one emitted table, row by row (the last index varies fastest, as IEC
/// 61131-3 initialises multi-dimensional arrays).
enum Values {
    Real(Vec<Vec<f64>>),
    /// Indices, in the smallest unsigned type of that many bytes.
    Index(usize, Vec<Vec<usize>>),
}

/// One `VAR CONSTANT` array.
struct Table {
    name: &'static str,
    doc: &'static str,
    /// Length of each dimension (all indices start at 0).
    dims: Vec<usize>,
    values: Values,
}

#[derive(Template)]
#[template(path = "st/law.st", escape = "none")]
struct Source<'a> {
    m: &'a Emission,
    banner: Vec<String>,
    tables: Vec<Table>,
    n_u: usize,
    /// Rows of the history arrays: the past samples kept, at least 1 (ST has no empty
    /// arrays).
    past_rows: usize,
    kernel: &'a str,
}

/// ST spellings of the emission model's types and numbers.
mod filters {
    use askama::{Result, Values};

    pub use super::super::literal::shared_filters::indices;
    use crate::spec::Real;

    /// `LREAL` or `REAL`.
    #[askama::filter_fn]
    pub fn real_type(real: &Real, _: &dyn Values) -> Result<&'static str> {
        Ok(match real {
            Real::Double => "LREAL",
            Real::Float => "REAL",
        })
    }

    /// `USINT`, `UINT` or `UDINT` for 1, 2 or 4 bytes.
    #[askama::filter_fn]
    pub fn index_type(bytes: &usize, _: &dyn Values) -> Result<&'static str> {
        Ok(match bytes {
            1 => "USINT",
            2 => "UINT",
            _ => "UDINT",
        })
    }

    /// `TRUE` or `FALSE`.
    #[askama::filter_fn]
    pub fn boolean(b: bool, _: &dyn Values) -> Result<&'static str> {
        Ok(if b { "TRUE" } else { "FALSE" })
    }

    /// The last index of a dimension of `n >= 1` entries counted from 0.
    #[askama::filter_fn]
    pub fn last(n: &usize, _: &dyn Values) -> Result<usize> {
        Ok(n.saturating_sub(1))
    }

    /// Array bounds `0..n1 - 1, 0..n2 - 1, ...`.
    #[askama::filter_fn]
    pub fn bounds(dims: &[usize], _: &dyn Values) -> Result<String> {
        Ok(dims
            .iter()
            .map(|n| format!("0..{}", n.saturating_sub(1)))
            .collect::<Vec<_>>()
            .join(", "))
    }

    /// One number as an exact ST literal.
    #[askama::filter_fn]
    pub fn real(v: &f64, _: &dyn Values, real: &Real) -> Result<String> {
        Ok(super::real_literal(*v, *real))
    }

    /// Numbers as exact ST literals, separated by ", ".
    #[askama::filter_fn]
    pub fn reals(v: &[f64], _: &dyn Values, real: &Real) -> Result<String> {
        Ok(v.iter()
            .map(|x| super::real_literal(*x, *real))
            .collect::<Vec<_>>()
            .join(", "))
    }
}

/// The ST literal of the finite `v` in the real type `real`.
///
/// IEC 61131-3 writes a real literal as `digits.digits` with an optional exponent
/// (`E-7`); a bare `1e-7` is not one. So this is Rust's shortest round-trip decimal
/// (`{:?}`, the string C and Rust get too, see `literal.rs`) with `.0` added to an
/// exponent form that has no point and the exponent letter written `E`.
///
/// For `REAL` the value is first rounded to f32, then printed as the shortest decimal
/// of *that f32 value as an f64* (`0.1` becomes `0.10000000149011612`): an IDE that
/// reads the literal as LREAL and converts it to REAL, and one that reads it as REAL
/// directly, both get exactly the rounded f32 (the decimal is within half an f64 unit
/// of an f32 value, so no double rounding can cross an f32 midpoint). The shortest f32
/// string would be ambiguous under the first reading.
pub(crate) fn real_literal(v: f64, real: crate::spec::Real) -> String {
    let v = match real {
        crate::spec::Real::Double => v,
        crate::spec::Real::Float => v as f32 as f64,
    };
    let s = format!("{v:?}");
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => format!("{mantissa}E{exponent}"),
        Some((mantissa, exponent)) => format!("{mantissa}.0E{exponent}"),
        None => s,
    }
}

/// Whether `name` is an IEC 61131-3 identifier: a letter or an underscore followed by a
/// letter or digit, then letters and digits with single underscores between them, not
/// ending in an underscore.
fn is_st_identifier(name: &str) -> bool {
    let b = name.as_bytes();
    let Some(&first) = b.first() else {
        return false;
    };
    if !(first.is_ascii_alphabetic() || first == b'_') || name.ends_with('_') {
        return false;
    }
    if name.contains("__") {
        return false;
    }
    b.iter().all(|c| c.is_ascii_alphanumeric() || *c == b'_')
}

/// Refuses a prefix that cannot name the function block.
fn check_prefix(prefix: &str) -> Result<(), CodegenError> {
    let refuse = |why: String| {
        Err(CodegenError::TargetUnsupported {
            target: "st",
            what: format!(
                "codegen.prefix = {prefix:?} cannot name the Structured Text function block: {why}; \
                 choose another codegen.prefix"
            ),
        })
    };
    let lower = prefix.to_ascii_lowercase();
    if !is_st_identifier(prefix) {
        return refuse(
            "an IEC 61131-3 identifier has no double underscore and does not end in one".into(),
        );
    }
    if RESERVED.contains(&lower.as_str()) {
        return refuse("it is an IEC 61131-3 keyword or standard name".into());
    }
    if LOCAL_NAMES.contains(&lower.as_str()) {
        return refuse(
            "the function block declares a variable of that name (ST is case-insensitive)".into(),
        );
    }
    Ok(())
}

/// The workspace line of an implicit LP law's ST banner.
const LP_WORKSPACE: &str = "Workspace: the function block's variable basis (the warm-start basis), kept in the instance: one instance per control loop; cold_start := TRUE resets it.";

/// The workspace line of an implicit vertex control law's ST banner.
const VERTEX_WORKSPACE: &str = "Workspace: the function block's variable vertex_basis (the warm-start basis), kept in the instance: one instance per control loop; cold_start := TRUE resets it.";

/// The workspace line of an implicit QP law's ST banner.
fn qp_workspace(m: &QpEmission) -> String {
    format!(
        "Workspace: the function block's variables active and n_active (the warm-start working set){} and the solver's scratch, kept in the instance: one instance per control loop; cold_start := TRUE resets it.",
        if m.is_mpc() {
            ", candidate and candidate_valid (the shifted sequence of the fallback)"
        } else {
            ""
        }
    )
}

/// The banner in an ST comment: the C banner's lines, with the C-specific compiler
/// advice replaced, the C workspace line replaced by `workspace` (the function block's
/// own variables), and no comment delimiter inside.
fn st_banner(lines: &[String], workspace: &str) -> Vec<String> {
    lines
        .iter()
        .map(|line| {
            if line.starts_with("Do not compile with -ffast-math") {
                "The NaN test ((v - v) = 0.0) relies on IEEE 754 arithmetic: do not enable floating-point exceptions for this POU.".to_string()
            } else if line.contains("_step(h, y, u) takes the measured y(k)") {
                "  The function block takes the measured y(k) as its input y, builds x from it and the history it keeps, evaluates the law and records u in the history.".to_string()
            } else if line.starts_with("Workspace: ") {
                workspace.to_string()
            } else if line.starts_with("Work: at most ") && line.contains("_ICGEN_EL_MAX_STEPS)") {
                // The ellipsoid kernel's C cap macro, `(<PREFIX>_ICGEN_EL_MAX_STEPS)`, is
                // the ST's constant MAX_STEPS; the sentence goes on on the next line.
                match (line.find("_ICGEN_EL_MAX_STEPS)"), line.find('(')) {
                    (Some(end), Some(start)) if start < end => format!(
                        "{}(MAX_STEPS){}",
                        &line[..start],
                        &line[end + "_ICGEN_EL_MAX_STEPS)".len()..]
                    ),
                    _ => line.clone(),
                }
            } else if !line.starts_with("Work: ") && line.contains(" bytes of stack; no workspace;") {
                // The ellipsoid kernel's C stack (the second line of its work bound): in
                // ST the work variables are the function block's own.
                line.split("; about ").next().unwrap_or_default().to_string()
                    + "; no workspace (the work variables are the function block's own, rewritten by every call);"
            } else if line.starts_with("Work: at most ") {
                // The C's cap macro, `(<PREFIX>_ICGEN_LP_ITERATION_CAP)` or
                // `(<PREFIX>_ICGEN_QP_ITERATION_CAP)`, is the ST's constant ITERATION_CAP;
                // the vertex law's `(<PREFIX>_ICGEN_VX_ITERATION_CAP)` its VX_ITERATION_CAP.
                let (marker, constant) = if line.contains("_ICGEN_QP_ITERATION_CAP)") {
                    ("_ICGEN_QP_ITERATION_CAP)", "ITERATION_CAP")
                } else if line.contains("_ICGEN_VX_ITERATION_CAP)") {
                    ("_ICGEN_VX_ITERATION_CAP)", "VX_ITERATION_CAP")
                } else {
                    ("_ICGEN_LP_ITERATION_CAP)", "ITERATION_CAP")
                };
                let line = match (line.find(marker), line.find('(')) {
                    (Some(end), Some(start)) if start < end => format!(
                        "{}({constant}){}",
                        &line[..start],
                        &line[end + marker.len()..]
                    ),
                    _ => line.clone(),
                };
                line.replace(
                        "three solves, the scan of every row",
                        "three solves, the scan of every row (the ST always scans every row)",
                    )
                    .split("; about ")
                    .next()
                    .unwrap_or_default()
                    .to_string()
                    + "."
            } else if line.starts_with("Status (return value)") {
                line.replacen("Status (return value)", "Status (output status)", 1)
            } else {
                line.replace("(*", "( *").replace("*)", "* )")
            }
        })
        .collect()
}

/// `rows`, or one row of `width` zeros when there are none.
fn padded_real(rows: &[Vec<f64>], width: usize) -> Vec<Vec<f64>> {
    if rows.is_empty() {
        vec![vec![0.0; width.max(1)]]
    } else {
        rows.to_vec()
    }
}

/// A one-dimensional table as lines of at most [`PER_LINE`] entries.
fn lines<T: Clone>(v: &[T]) -> Vec<Vec<T>> {
    v.chunks(PER_LINE).map(|c| c.to_vec()).collect()
}

/// Entries per line of a one-dimensional table.
const PER_LINE: usize = 8;

/// A one-dimensional real table (an empty one gets one unused entry: ST has no empty
/// arrays).
fn real1(name: &'static str, doc: &'static str, v: &[f64]) -> Table {
    Table {
        name,
        doc,
        dims: vec![v.len().max(1)],
        values: Values::Real(lines(if v.is_empty() { &[0.0] } else { v })),
    }
}

/// A two-dimensional real table of rows of `width` entries (an empty one gets one
/// unused row).
fn real2(name: &'static str, doc: &'static str, rows: &[Vec<f64>], width: usize) -> Table {
    let rows = padded_real(rows, width);
    Table {
        name,
        doc,
        dims: vec![rows.len(), width],
        values: Values::Real(rows),
    }
}

/// The input set of an implicit law as its kernel reads it: `u_lower`, `u_upper` (a box
/// U, also the saturation bounds; a polytopic U's bounding box), then `u_rows`, `u_rhs`
/// (a polytopic U's rows; unused for a box U); `what` says what the rows do.
fn input_set_tables(
    lower: &[f64],
    upper: &[f64],
    rows: &[Vec<f64>],
    rhs: &[f64],
    nu: usize,
    what: &'static str,
) -> [Table; 4] {
    let polytope = !rows.is_empty();
    [
        real1(
            "u_lower",
            if polytope {
                "The bounding box of the polytope U (normalised), the last safety net."
            } else {
                "The box U (normalised), the last safety net."
            },
            lower,
        ),
        real1("u_upper", "Upper bounds.", upper),
        real2(
            "u_rows",
            if polytope {
                what
            } else {
                "Unused (U is a box)."
            },
            rows,
            nu,
        ),
        real1(
            "u_rhs",
            if polytope {
                "u_rhs."
            } else {
                "Unused (U is a box)."
            },
            rhs,
        ),
    ]
}

/// The tables of `m` in the kernel's names and order.
fn tables(m: &Emission) -> (Vec<Table>, usize) {
    let nx = m.nx;
    let nu = m.nu;
    let index1 = |name, doc, v: &[usize]| Table {
        name,
        doc,
        dims: vec![v.len().max(1)],
        values: Values::Index(m.index_bytes, lines(if v.is_empty() { &[0] } else { v })),
    };
    let mut t = vec![
        real2(
            "hyperplane_a",
            "Tree: the tested hyperplanes a.x <= b (left).",
            &m.hyperplane_a,
            nx,
        ),
        real1("hyperplane_b", "Their offsets.", &m.hyperplane_b),
        index1(
            "node_hyperplane",
            "Per internal node: its hyperplane, and the child codes (below N_INTERNAL: a node; otherwise leaf code - N_INTERNAL).",
            &m.node_hyperplane,
        ),
        index1("node_left", "Child for a.x <= b.", &m.node_left),
        index1("node_right", "Child for a.x > b.", &m.node_right),
        index1("leaf_law", "Per leaf: its law.", &m.leaf_law),
    ];
    let law_f: Vec<Vec<f64>> = m.law_f.iter().flatten().cloned().collect();
    t.push(Table {
        name: "law_f",
        doc: if m.emit_coefficient {
            "Affine laws out = g + F (x - x0), the last row c*, each around a point x0 of its regions: F."
        } else {
            "Affine laws out = g + F (x - x0), each around a point x0 of its regions: F."
        },
        dims: vec![m.n_laws(), m.n_out, nx],
        values: Values::Real(law_f),
    });
    t.push(real2("law_g", "g.", &m.law_g, m.n_out));
    t.push(real2("law_x0", "x0.", &m.law_x0, nx));
    t.push(real1(
        "box_lower",
        "Domain: its bounding box (with the slack).",
        &m.box_lower,
    ));
    t.push(real1("box_upper", "Upper corner.", &m.box_upper));
    t.push(index1(
        "leaf_rows_begin",
        "Per leaf l: its domain rows are leaf_rows[begin[l] .. begin[l + 1] - 1].",
        &m.leaf_rows_begin,
    ));
    t.push(index1("leaf_rows", "The rows.", &m.leaf_rows));
    t.push(real2(
        "domain_a",
        "Domain rows a.x <= b (with the slack).",
        &m.domain_a,
        nx,
    ));
    t.push(real1("domain_b", "Their offsets.", &m.domain_b));
    let n_u = match &m.input_set {
        InputSet::Box { lower, upper } => {
            t.push(real1("u_lower", "Input set U: lower bounds.", lower));
            t.push(real1("u_upper", "Upper bounds.", upper));
            t.push(real2("u_a", "Unused (U is a box).", &[], nu));
            t.push(real1("u_b", "Unused (U is a box).", &[]));
            1
        }
        InputSet::Polytope { a, b } => {
            t.push(real1("u_lower", "Unused (U is a polytope).", &[]));
            t.push(real1("u_upper", "Unused (U is a polytope).", &[]));
            t.push(real2("u_a", "Input set U: rows a.u <= b.", a, nu));
            t.push(real1("u_b", "Their offsets (positive).", b));
            b.len()
        }
    };
    t.push(real1(
        "safe_input",
        "The input for non-finite states (and outside the domain with the safe policy).",
        &m.safe_input,
    ));
    (t, n_u)
}

#[derive(Template)]
#[template(path = "st/lp_law.st", escape = "none")]
struct LpSource<'a> {
    m: &'a LpEmission,
    banner: Vec<String>,
    tables: Vec<Table>,
    past_rows: usize,
    kernel: &'a str,
}

/// The tables of an implicit LP law in the LP kernel's names and order.
fn lp_tables(m: &LpEmission) -> Vec<Table> {
    let mut t = vec![
        real2(
            "lp_a",
            "LP rows a.z <= b0 + e.x~, z = (r', c), unit norm: Omega_max (the first N_PARAM, with e), the outer set (the next N_DOMAIN), c <= 1, -c <= 0.",
            &m.lp_a,
            m.nz,
        ),
        real1("lp_b0", "b0.", &m.lp_b0),
        real2("lp_e", "e.", &m.lp_e, m.nx),
        real1(
            "domain_slack",
            "Per outer row: the domain check's slack at z = (x~, 1).",
            &m.domain_slack,
        ),
        Table {
            name: "cold_basis",
            doc: "The cold basis: optimal at a domain state, checked dual feasible.",
            dims: vec![m.cold_basis.len()],
            values: Values::Index(m.index_bytes, lines(&m.cold_basis)),
        },
        real1(
            "box_lower",
            "The domain's bounding box (normalised, with the slack).",
            &m.box_lower,
        ),
        real1("box_upper", "Upper corner.", &m.box_upper),
        real1(
            "x_unit_inv",
            "Units: x~ = x * x_unit_inv, u = u~ * u_unit (powers of two).",
            &m.x_unit_inv,
        ),
        real1("u_unit", "u_unit.", &m.u_unit),
    ];
    // Not on the upper level of a two-level law, whose inner controller is vertex control.
    if !m.gain_k.is_empty() {
        t.push(real2(
            "gain_k",
            "Gains (normalised): inner K.",
            &m.gain_k,
            m.nx,
        ));
    }
    match &m.vertex_outer {
        Some(v) => {
            t.push(real2(
                "vx_v",
                "Vertex control's LP (3.46): the vertices of C_N (normalised).",
                &v.vertices,
                m.nx,
            ));
            t.push(real2(
                "vx_u",
                "Their control values (normalised).",
                &v.values,
                m.nu,
            ));
            t.push(Table {
                name: "vx_cold_basis",
                doc: "Its cold basis (vertex indices, a facet of C_N).",
                dims: vec![v.cold_basis.len()],
                values: Values::Index(v.index_bytes, lines(&v.cold_basis)),
            });
        }
        None => t.push(real2("gain_ks", "Outer K_s.", &m.gain_ks, m.nx)),
    }
    t.extend(input_set_tables(
        &m.u_lower,
        &m.u_upper,
        &m.u_rows,
        &m.u_rhs,
        m.nu,
        "The rows of U: u_rows.u~ <= u_rhs (normalised, unit norm); the input is scaled radially into U.",
    ));
    t.extend([
        real1(
            "safe_input",
            "The input for non-finite states (and outside the domain with the safe policy), in the user's units.",
            &m.safe_input,
        ),
    ]);
    t
}

/// `<prefix>.st` of an implicit LP law, or of the implicit vertex control law.
pub(super) fn render_lp(m: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    check_prefix(&m.prefix)?;
    if m.vertex_law {
        return render_vertex_law(m);
    }
    if let Some(lo) = m.lower.as_deref() {
        return two_level::render_two_level(m, lo);
    }
    let kernel = lp_kernel(m.vertex_outer.is_some());
    let source = LpSource {
        m,
        banner: st_banner(&m.banner, LP_WORKSPACE),
        tables: lp_tables(m),
        past_rows: m.output_feedback.as_ref().map_or(1, |of| of.past.max(1)),
        kernel: &kernel,
    };
    let text = source.render().map_err(|e| CodegenError::Template {
        template: "st/lp_law.st",
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{}.st", m.prefix),
        contents: text + "\n",
    }])
}

#[derive(Template)]
#[template(path = "st/vertex_law.st", escape = "none")]
struct VertexSource<'a> {
    m: &'a LpEmission,
    banner: Vec<String>,
    tables: Vec<Table>,
    past_rows: usize,
    kernel: &'a str,
}

/// The tables of an implicit vertex control law in its kernel's names and order (those
/// of `templates/c/vertex_law.c`); a box U's rows are one unused row of zeros.
fn vertex_law_tables(m: &LpEmission, v: &VertexOuter) -> Vec<Table> {
    let mut t = Vec::new();
    t.extend([
        real2(
            "vx_v",
            "Vertex control's LP (3.46): the vertices of C_N (normalised).",
            &v.vertices,
            m.nx,
        ),
        real2(
            "vx_u",
            "Their control values (normalised).",
            &v.values,
            m.nu,
        ),
        Table {
            name: "vx_cold_basis",
            doc: "Its cold basis (vertex indices, a facet of C_N).",
            dims: vec![v.cold_basis.len()],
            values: Values::Index(v.index_bytes, lines(&v.cold_basis)),
        },
        real2(
            "vx_domain",
            "The domain C_N: rows (F_i, -g_i) / |(F_i, -g_i)|, at (x~, 1).",
            &m.domain_rows,
            m.nx + 1,
        ),
        real1("vx_domain_slack", "Their slack.", &m.domain_slack),
        real1(
            "box_lower",
            "The domain's bounding box (normalised, with the slack).",
            &m.box_lower,
        ),
        real1("box_upper", "Upper corner.", &m.box_upper),
        real1(
            "x_unit_inv",
            "Units: x~ = x * x_unit_inv, u = u~ * u_unit (powers of two).",
            &m.x_unit_inv,
        ),
        real1("u_unit", "u_unit.", &m.u_unit),
    ]);
    t.extend(input_set_tables(
        &m.u_lower,
        &m.u_upper,
        &m.u_rows,
        &m.u_rhs,
        m.nu,
        "The rows of U: u_rows.u~ <= u_rhs (normalised, unit norm).",
    ));
    t.push(
        real1(
            "safe_input",
            "The input for non-finite states (and outside the domain with the safe policy), in the user's units.",
            &m.safe_input,
        ),
    );
    t
}

/// `<prefix>.st` of an implicit vertex control law (`law.kind = "vertex"`).
fn render_vertex_law(m: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let Some(v) = &m.vertex_outer else {
        return Err(CodegenError::Internal(
            "the implicit vertex control law has no vertex control tables".into(),
        ));
    };
    let kernel = vertex_law_kernel();
    let source = VertexSource {
        m,
        banner: st_banner(&m.banner, VERTEX_WORKSPACE),
        tables: vertex_law_tables(m, v),
        past_rows: m.output_feedback.as_ref().map_or(1, |of| of.past.max(1)),
        kernel: &kernel,
    };
    let text = source.render().map_err(|e| CodegenError::Template {
        template: "st/vertex_law.st",
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{}.st", m.prefix),
        contents: text + "\n",
    }])
}

#[derive(Template)]
#[template(path = "st/qp_law.st", escape = "none")]
struct QpSource<'a> {
    m: &'a QpEmission,
    banner: Vec<String>,
    tables: Vec<Table>,
    past_rows: usize,
    kernel: &'a str,
}

/// The tables of an implicit QP law in the QP kernel's names and order (those of
/// `templates/c/qp_law.c`); the tables of the other law kind (MPC: the controllers'
/// gains beyond the terminal one; interpolation: the terminal gain and the tail of
/// K x_N) and the linear term of an interpolation hold one row of zeros, never read.
fn qp_tables(m: &QpEmission) -> Vec<Table> {
    let gains: Vec<Vec<f64>> = m.gains.iter().flatten().cloned().collect();
    let mut t = Vec::new();
    t.extend([
        real2(
            "qp_a",
            "QP rows a.z <= b0 + e.x~, unit norm.",
            &m.qp_a,
            m.nz,
        ),
        real1("qp_b0", "b0.", &m.qp_b0),
        real2("qp_e", "e.", &m.qp_e, m.nx),
        real2(
            "qp_f",
            if m.has_linear {
                "The linear term f = F x~."
            } else {
                "Unused (f = 0)."
            },
            &m.qp_f,
            m.nx,
        ),
        real2(
            "qp_j0",
            "L^-T for H = L L' (upper triangular): the factors of the empty working set.",
            &m.qp_j0,
            m.nz,
        ),
        real2(
            "domain_a",
            "The domain rows a.x~ <= b, the slack folded into b.",
            &m.domain_a,
            m.nx,
        ),
        real1("domain_b", "b.", &m.domain_b),
        real1(
            "box_lower",
            "The domain's bounding box (normalised, with the slack).",
            &m.box_lower,
        ),
        real1("box_upper", "Upper corner.", &m.box_upper),
        real1(
            "x_unit_inv",
            "Units: x~ = x * x_unit_inv, u = u~ * u_unit (powers of two).",
            &m.x_unit_inv,
        ),
        real1("u_unit", "u_unit.", &m.u_unit),
        real2(
            "gain_k",
            if m.is_mpc() {
                "MPC: the terminal gain K (normalised)."
            } else {
                "Unused (an interpolation law)."
            },
            &m.gain_k,
            m.nx,
        ),
        real2(
            "tail_x",
            if m.is_mpc() {
                "MPC: K x_N = tail_x x~ + tail_z z of a sequence z."
            } else {
                "Unused (an interpolation law)."
            },
            &m.tail_x,
            m.nx,
        ),
        real2(
            "tail_z",
            if m.is_mpc() {
                "tail_z."
            } else {
                "Unused (an interpolation law)."
            },
            &m.tail_z,
            m.nz,
        ),
        Table {
            name: "gains",
            doc: if m.is_mpc() {
                "Unused (an MPC law; its one entry is the terminal gain)."
            } else {
                "The controllers' gains K_1 ... K_s (normalised)."
            },
            dims: vec![m.n_controllers, m.nu, m.nx],
            values: Values::Real(gains),
        },
        Table {
            name: "saturated",
            doc: "Per controller: 1 saturated, 0 linear.",
            dims: vec![m.n_controllers],
            values: Values::Index(1, lines(m.saturated_flags())),
        },
    ]);
    t.extend(input_set_tables(
        &m.u_lower,
        &m.u_upper,
        &m.u_rows,
        &m.u_rhs,
        m.nu,
        "The rows of U: u_rows.u~ <= u_rhs (normalised, unit norm); the input is scaled radially into U.",
    ));
    t.push(real1(
        "safe_input",
        "The input for non-finite states (and outside the domain with the safe policy), in the user's units.",
        &m.safe_input,
    ));
    t
}

/// `<prefix>.st` of an implicit MPC or QP-interpolation law.
pub(super) fn render_qp(m: &QpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    check_prefix(&m.prefix)?;
    let source = QpSource {
        m,
        banner: st_banner(&m.banner, &qp_workspace(m)),
        tables: qp_tables(m),
        past_rows: m.output_feedback.as_ref().map_or(1, |of| of.past.max(1)),
        kernel: QP_KERNEL.trim_end(),
    };
    let text = source.render().map_err(|e| CodegenError::Template {
        template: "st/qp_law.st",
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{}.st", m.prefix),
        contents: text + "\n",
    }])
}

#[derive(Template)]
#[template(path = "st/ellipsoid_law.st", escape = "none")]
struct EllipsoidSource<'a> {
    m: &'a EllipsoidEmission,
    banner: Vec<String>,
    tables: Vec<Table>,
    /// The dual variables y = (d, mu): nx + 1.
    n1: usize,
    /// Rows of the history arrays (the past, at least 1: ST has no empty arrays).
    past_rows: usize,
    kernel: &'a str,
}

/// The tables of an interpolation over ellipsoids in the ellipsoid kernel's names and
/// order (those of `templates/c/ellipsoid_law.c`).
fn ellipsoid_tables(m: &EllipsoidEmission) -> Vec<Table> {
    let stacked = |name, doc, mats: &[Vec<Vec<f64>>], rows: usize, cols: usize| Table {
        name,
        doc,
        dims: vec![m.n_controllers, rows, cols],
        values: Values::Real(mats.iter().flatten().cloned().collect()),
    };
    vec![
        stacked(
            "el_p",
            "The shapes P_i of E(P_i) = {x : x'P_i^-1 x <= 1} (normalised).",
            &m.shapes,
            m.nx,
            m.nx,
        ),
        stacked(
            "el_l_inv",
            "L_i^-1 (lower triangular) with P_i = L_i L_i': the gauge of E(P_i) is |L_i^-1 x|.",
            &m.whiteners,
            m.nx,
            m.nx,
        ),
        stacked(
            "gains",
            "The controllers' gains K_1 ... K_s (normalised).",
            &m.gains,
            m.nu,
            m.nx,
        ),
        Table {
            name: "saturated",
            doc: "Per controller: 1 saturated, 0 linear.",
            dims: vec![m.n_controllers],
            values: Values::Index(1, lines(m.saturated_flags())),
        },
        real1(
            "x_unit_inv",
            "Units: x~ = x * x_unit_inv, u = u~ * u_unit (powers of two).",
            &m.x_unit_inv,
        ),
        real1("u_unit", "u_unit.", &m.u_unit),
        real1("u_lower", "The box U (normalised).", &m.u_lower),
        real1("u_upper", "Upper bounds.", &m.u_upper),
        real2(
            "u_rows",
            if m.u_rows.is_empty() {
                "Unused (U is a box)."
            } else {
                "The rows of U: u_rows.u~ <= u_rhs (normalised, unit norm); the input is scaled radially into U."
            },
            &m.u_rows,
            m.nu,
        ),
        real1(
            "u_rhs",
            if m.u_rows.is_empty() {
                "Unused (U is a box)."
            } else {
                "u_rhs."
            },
            &m.u_rhs,
        ),
        real1(
            "safe_input",
            "The input for non-finite states (and outside the hull with the safe policy), in the user's units.",
            &m.safe_input,
        ),
        Table {
            name: "el_t",
            doc: "The scalar method of two ellipsoids (all 0, and unused, for three or more): T = U' L_1^-1, with L_1^-1 L_2 = U Sigma V'.",
            dims: vec![m.nx, m.nx],
            values: Values::Real(m.pair_t.clone()),
        },
        real1("el_sigma", "The singular values Sigma.", &m.pair_sigma),
        Table {
            name: "el_w",
            doc: "W = L_2 V.",
            dims: vec![m.nx, m.nx],
            values: Values::Real(m.pair_w.clone()),
        },
    ]
}

/// `<prefix>.st` of an interpolation over ellipsoids.
pub(super) fn render_ellipsoid(m: &EllipsoidEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    check_prefix(&m.prefix)?;
    let source = EllipsoidSource {
        m,
        banner: st_banner(&m.banner, ""),
        tables: ellipsoid_tables(m),
        n1: m.nx + 1,
        past_rows: m.output_feedback.as_ref().map_or(1, |of| of.past.max(1)),
        kernel: ELLIPSOID_KERNEL.trim_end(),
    };
    let text = source.render().map_err(|e| CodegenError::Template {
        template: "st/ellipsoid_law.st",
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{}.st", m.prefix),
        contents: text + "\n",
    }])
}

/// `<prefix>.st` of an explicit law.
pub(super) fn render(m: &Emission) -> Result<Vec<EmittedFile>, CodegenError> {
    check_prefix(&m.prefix)?;
    let (tables, n_u) = tables(m);
    let source = Source {
        m,
        banner: st_banner(&m.banner, LP_WORKSPACE),
        tables,
        n_u,
        past_rows: m.output_feedback.as_ref().map_or(1, |of| of.past.max(1)),
        kernel: KERNEL.trim_end(),
    };
    let text = source.render().map_err(|e| CodegenError::Template {
        template: "st/law.st",
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{}.st", m.prefix),
        contents: text + "\n",
    }])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::Real;

    #[test]
    fn literals_are_iec_reals_that_round_trip() {
        for v in [
            0.0,
            -0.0,
            1.0,
            0.1,
            -0.5609,
            1e-7,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
            -2.5e300,
        ] {
            let s = real_literal(v, Real::Double);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} printed as {s}");
            let (mantissa, _) = s.split_once('E').unwrap_or((&s, ""));
            assert!(mantissa.contains('.'), "{s} has no decimal point");
            assert!(!s.contains('e'), "{s}: exponent letter E");
        }
        assert_eq!(real_literal(1e-7, Real::Double), "1.0E-7");
        assert_eq!(real_literal(1.5e300, Real::Double), "1.5E300");
        assert_eq!(real_literal(-0.0, Real::Double), "-0.0");
    }

    #[test]
    fn float_literals_read_back_to_the_f32_either_way() {
        for v in [0.1, 1.0 / 3.0, 1e-30, 3.0e38, -7.25, 1e-45] {
            let s = real_literal(v, Real::Float);
            let as_f32: f32 = s.parse().unwrap();
            let via_f64 = s.parse::<f64>().unwrap() as f32;
            assert_eq!(as_f32.to_bits(), (v as f32).to_bits(), "{v:e}: {s}");
            assert_eq!(via_f64.to_bits(), (v as f32).to_bits(), "{v:e}: {s}");
        }
        assert_eq!(real_literal(0.1, Real::Float), "0.10000000149011612");
    }

    #[test]
    fn prefixes_that_cannot_name_a_function_block_are_refused() {
        for bad in ["a__b", "law_", "step", "real", "out", "node"] {
            assert!(check_prefix(bad).is_err(), "{bad} accepted");
        }
        for good in ["ex4_1", "_law", "cstr_coefficient", "plant2"] {
            assert!(check_prefix(good).is_ok(), "{good} refused");
        }
    }

    #[test]
    fn local_names_cover_the_kernels() {
        // Every identifier the kernel bodies assign or read is one the function block
        // declares, so a prefix cannot shadow it.
        let kernels = format!(
            "{KERNEL}\n{}\n{}\n{}\n{QP_KERNEL}\n{ELLIPSOID_KERNEL}",
            lp_kernel(false),
            lp_kernel(true),
            vertex_law_kernel()
        );
        let mut body = String::new();
        let mut rest = kernels.as_str();
        while let Some(start) = rest.find("(*") {
            body.push_str(&rest[..start]);
            let end = rest[start..].find("*)").expect("a closed comment") + start + 2;
            rest = &rest[end..];
        }
        body.push_str(rest);
        let mut word = String::new();
        let mut words = Vec::new();
        for ch in body.chars().chain(std::iter::once(' ')) {
            if ch.is_ascii_alphanumeric() || ch == '_' {
                word.push(ch);
            } else if !word.is_empty() {
                words.push(std::mem::take(&mut word));
            }
        }
        for w in words {
            let lower = w.to_ascii_lowercase();
            if w.chars().next().is_some_and(|c| c.is_ascii_digit()) {
                continue;
            }
            assert!(
                LOCAL_NAMES.contains(&lower.as_str()) || RESERVED.contains(&lower.as_str()),
                "{w} in runtime-st/ is neither declared nor a keyword"
            );
        }
    }
}
