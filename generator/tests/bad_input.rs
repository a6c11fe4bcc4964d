//! One malformed law.toml per case: each must be rejected as invalid input (exit 2)
//! with the right error kind and the key path in the message.

use icgen::spec::parse_problem;
use icgen::{Error, SpecError};

/// A valid file (Example 4.1 with the box X written as a polytope) that the cases mutate.
const BASE: &str = r#"
name = "base"

[plant]
A = [[[1.0, 1.0], [0.0, 1.0]]]
B = [[[1.0], [0.3]]]

[constraints]
x = { F = [[1, 0], [0, 1], [-1, 0], [0, -1]], g = [10, 5, 10, 5] }
u = { lower = [-1], upper = [1] }

[inner]
lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }

[outer]
kind = "vertex"
horizon = 14

[law]
kind = "interpolating-lp"
"#;

fn with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "test bug: {from:?} not in BASE");
    BASE.replacen(from, to, 1)
}

/// Validates `text`, expects an input error, and returns it with its message.
fn reject(text: &str) -> (SpecError, String) {
    match parse_problem(text) {
        Ok(_) => panic!("accepted an invalid file:\n{text}"),
        Err(e) => {
            let msg = e.to_string();
            let e = Error::from(e);
            assert_eq!(e.exit_code(), 2, "not reported as invalid input: {e}");
            match e {
                Error::Spec(s) => (s, msg),
                other => panic!("expected a SpecError, got {other:?}"),
            }
        }
    }
}

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} does not contain {p:?}");
    }
}

#[test]
fn base_is_valid() {
    let p = parse_problem(BASE).expect("BASE must be valid");
    assert_eq!((p.nx(), p.nu(), p.nw()), (2, 1, 0));
}

#[test]
fn wrong_box_dimension() {
    let (e, m) = reject(&with(
        "u = { lower = [-1], upper = [1] }",
        "u = { lower = [-1], upper = [1, 2] }",
    ));
    assert!(matches!(e, SpecError::Dimension { .. }), "{e:?}");
    assert_has(&m, &["constraints.u.upper", "expected 1 number", "found 2"]);
}

#[test]
fn state_box_dimension_names_state_dimension() {
    let text = with(
        "x = { F = [[1, 0], [0, 1], [-1, 0], [0, -1]], g = [10, 5, 10, 5] }",
        "x = { lower = [-1, -1], upper = [1, 1, 1] }",
    );
    let (_, m) = reject(&text);
    assert_has(
        &m,
        &["constraints.x.upper: expected 2 numbers (the state dimension from plant.A), found 3"],
    );
}

#[test]
fn b_rows_do_not_match_a() {
    let (e, m) = reject(&with("B = [[[1.0], [0.3]]]", "B = [[[1.0], [0.3], [2.0]]]"));
    assert!(matches!(e, SpecError::Dimension { .. }));
    assert_has(
        &m,
        &["plant.B[0] has 3 rows but plant.A[0] is 2×2, so B needs 2 rows"],
    );
}

#[test]
fn ragged_matrix() {
    let (e, m) = reject(&with("[[1.0, 1.0], [0.0, 1.0]]", "[[1.0, 1.0], [0.0]]"));
    assert!(matches!(e, SpecError::Dimension { .. }));
    assert_has(&m, &["plant.A[0][1]", "same length"]);
}

#[test]
fn nan_in_matrix() {
    let (e, m) = reject(&with(
        "[[1.0, 1.0], [0.0, 1.0]]",
        "[[1.0, nan], [0.0, 1.0]]",
    ));
    assert!(matches!(e, SpecError::NonFinite { .. }));
    assert_has(&m, &["plant.A[0][0][1]", "finite", "NaN"]);
}

#[test]
fn infinity_in_bound() {
    let (e, m) = reject(&with("upper = [1] }", "upper = [inf] }"));
    assert!(matches!(e, SpecError::NonFinite { .. }));
    assert_has(&m, &["constraints.u.upper[0]", "inf"]);
}

#[test]
fn lower_above_upper() {
    let (e, m) = reject(&with(
        "lower = [-1], upper = [1]",
        "lower = [1], upper = [-1]",
    ));
    assert!(matches!(e, SpecError::Invalid { .. }));
    assert_has(&m, &["constraints.u.lower[0]", "lower < upper"]);
}

#[test]
fn origin_outside_x() {
    let (e, m) = reject(&with("g = [10, 5, 10, 5]", "g = [10, 5, -1, 5]"));
    assert!(matches!(e, SpecError::Assumption { .. }));
    assert_has(
        &m,
        &["constraints.x", "interior", "standing assumption", "row 2"],
    );
}

#[test]
fn origin_on_box_boundary() {
    let (e, m) = reject(&with(
        "lower = [-1], upper = [1]",
        "lower = [0], upper = [1]",
    ));
    assert!(matches!(e, SpecError::Assumption { .. }));
    assert_has(&m, &["constraints.u", "interior"]);
}

#[test]
fn unknown_key() {
    let (e, m) = reject(&with("horizon = 14", "horizon = 14\nhorizn = 3"));
    assert!(matches!(e, SpecError::Syntax { .. }));
    assert_has(&m, &["horizn", "line"]);
}

#[test]
fn unknown_key_reports_line() {
    let (e, _) = reject(&with("horizon = 14", "horizon = 14\nhorizn = 3"));
    let line = BASE.lines().position(|l| l == "horizon = 14").unwrap() + 2;
    match e {
        SpecError::Syntax {
            line: l, column, ..
        } => {
            assert_eq!((l, column), (line, 1));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn missing_section() {
    let (e, m) = reject(&with("[law]\nkind = \"interpolating-lp\"", ""));
    assert!(matches!(e, SpecError::Syntax { .. }));
    assert_has(&m, &["law"]);
}

#[test]
fn unbounded_x_polytope() {
    let (e, m) = reject(&with(
        "x = { F = [[1, 0], [0, 1], [-1, 0], [0, -1]], g = [10, 5, 10, 5] }",
        "x = { F = [[1, 0], [0, 1], [0, -1]], g = [10, 5, 5] }",
    ));
    assert!(matches!(e, SpecError::Assumption { .. }), "{e:?}");
    assert_has(&m, &["constraints.x", "unbounded", "-x_1"]);
}

#[test]
fn r_not_positive_definite() {
    let (e, m) = reject(&with("R = [[1]]", "R = [[0]]"));
    assert!(matches!(e, SpecError::Matrix { .. }));
    assert_has(&m, &["inner.lqr.R", "positive definite"]);
}

#[test]
fn q_not_symmetric() {
    let (e, m) = reject(&with("Q = [[1, 0], [0, 1]]", "Q = [[1, 0.5], [0, 1]]"));
    assert!(matches!(e, SpecError::Matrix { .. }));
    assert_has(&m, &["inner.lqr.Q", "symmetric"]);
}

#[test]
fn q_not_psd() {
    let (e, m) = reject(&with("Q = [[1, 0], [0, 1]]", "Q = [[1, 2], [2, 1]]"));
    assert!(matches!(e, SpecError::Matrix { .. }));
    assert_has(&m, &["inner.lqr.Q", "semidefinite"]);
}

#[test]
fn bad_prefix() {
    for bad in ["2fast", "my-law", "int", "__x", ""] {
        let (e, m) = reject(&format!("{BASE}\n[codegen]\nprefix = \"{bad}\"\n"));
        assert!(matches!(e, SpecError::Invalid { .. }), "{bad}: {e:?}");
        assert_has(&m, &["codegen.prefix", "C identifier"]);
    }
}

#[test]
fn bad_name() {
    let (_, m) = reject(&with("name = \"base\"", "name = \"my law\""));
    assert_has(&m, &["name:", "C identifier"]);
}

#[test]
fn model_count_mismatch() {
    let text = with(
        "A = [[[1.0, 1.0], [0.0, 1.0]]]\nB = [[[1.0], [0.3]]]",
        "A = [[[1.0, 1.0], [0.0, 1.0]], [[1.0, 2.0], [0.0, 1.0]]]\n\
         B = [[[1.0], [0.3]], [[1.0], [0.4]], [[1.0], [0.5]]]",
    );
    let (e, m) = reject(&text);
    assert!(matches!(e, SpecError::Dimension { .. }));
    assert_has(&m, &["plant.B", "3 matrices", "plant.A has 2", "shared"]);
}

#[test]
fn w_without_d_has_wrong_dimension() {
    let text = with(
        "u = { lower = [-1], upper = [1] }",
        "u = { lower = [-1], upper = [1] }\nw = { lower = [-0.1], upper = [0.1] }",
    );
    let (e, m) = reject(&text);
    assert!(matches!(e, SpecError::Dimension { .. }));
    assert_has(
        &m,
        &["constraints.w.lower", "expected 2 numbers", "identity"],
    );
}

#[test]
fn d_without_w() {
    let (e, m) = reject(&with(
        "B = [[[1.0], [0.3]]]",
        "B = [[[1.0], [0.3]]]\nD = [[1], [0]]",
    ));
    assert!(matches!(e, SpecError::Missing { .. }));
    assert_has(&m, &["constraints.w", "plant.D"]);
}

#[test]
fn mixed_set_forms() {
    let (e, m) = reject(&with(
        "lower = [-1], upper = [1]",
        "lower = [-1], upper = [1], g = [1]",
    ));
    assert!(matches!(e, SpecError::Invalid { .. }));
    assert_has(&m, &["constraints.u", "mixes"]);
}

#[test]
fn incomplete_box() {
    let (e, m) = reject(&with("lower = [-1], upper = [1]", "lower = [-1]"));
    assert!(matches!(e, SpecError::Missing { .. }));
    assert_has(&m, &["constraints.u.upper"]);
}

#[test]
fn y_without_c() {
    let text = with(
        "u = { lower = [-1], upper = [1] }",
        "u = { lower = [-1], upper = [1] }\ny = { lower = [-1], upper = [1] }",
    );
    let (e, m) = reject(&text);
    assert!(matches!(e, SpecError::Missing { .. }));
    assert_has(&m, &["constraints.y", "plant.C"]);
}

#[test]
fn gain_wrong_shape() {
    let (e, m) = reject(&with(
        "lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }",
        "gain = [[1, 2, 3]]",
    ));
    assert!(matches!(e, SpecError::Dimension { .. }));
    assert_has(&m, &["inner.gain", "1×3", "1×2"]);
}

#[test]
fn both_inner_forms() {
    let (_, m) = reject(&with(
        "lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }",
        "lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }\ngain = [[1, 2]]",
    ));
    assert_has(&m, &["inner", "not both"]);
}

#[test]
fn horizon_zero() {
    let (e, m) = reject(&with("horizon = 14", "horizon = 0"));
    assert!(matches!(e, SpecError::Invalid { .. }));
    assert_has(&m, &["outer.horizon", "found 0"]);
}

#[test]
fn max_iterations_only_for_a_saturated_outer_controller() {
    let (e, m) = reject(&with("horizon = 14", "horizon = 14\nmax_iterations = 5"));
    assert!(matches!(e, SpecError::Invalid { .. }));
    assert_has(&m, &["outer.max_iterations", "saturated"]);
}

#[test]
fn max_iterations_zero_or_beyond_the_cap() {
    let saturated = "kind = \"saturated\"\ngain = [[-0.5, -1.0]]\nmax_iterations = ";
    for (n, found) in [("0", "found 0"), ("1001", "found 1001")] {
        let (e, m) = reject(&with(
            "kind = \"vertex\"\nhorizon = 14",
            &format!("{saturated}{n}"),
        ));
        assert!(matches!(e, SpecError::Invalid { .. }), "{m}");
        assert_has(&m, &["outer.max_iterations", found, "<= 1000"]);
    }
    let (_, m) = reject(&with(
        "kind = \"vertex\"\nhorizon = 14",
        &format!("{saturated}2.5"),
    ));
    // A type error is reported by the TOML layer with its line and column.
    assert_has(&m, &["line 18", "expected i64"]);
}

#[test]
fn two_level_needs_intermediate_below_horizon() {
    let (_, m) = reject(&with(
        "kind = \"interpolating-lp\"",
        "kind = \"interpolating-two-level\"\nintermediate_horizon = 14",
    ));
    assert_has(&m, &["law.intermediate_horizon", "found 14"]);
    let (_, m) = reject(&with(
        "kind = \"interpolating-lp\"",
        "kind = \"interpolating-two-level\"",
    ));
    assert_has(&m, &["law.intermediate_horizon", "needs"]);
}

#[test]
fn law_needs_outer() {
    let (e, m) = reject(&with("[outer]\nkind = \"vertex\"\nhorizon = 14", ""));
    assert!(matches!(e, SpecError::Missing { .. }));
    assert_has(&m, &["outer", "interpolating-lp"]);
}

#[test]
fn vertex_law_needs_vertex_outer() {
    let (_, m) = reject(
        &with(
            "kind = \"vertex\"\nhorizon = 14",
            "kind = \"saturated\"\ngain = [[-0.5, -1]]",
        )
        .replace("kind = \"interpolating-lp\"", "kind = \"vertex\""),
    );
    assert_has(&m, &["outer.kind", "saturated"]);
}

#[test]
fn mpc_needs_horizon_and_lqr() {
    let (_, m) = reject(&with("kind = \"interpolating-lp\"", "kind = \"mpc\""));
    assert_has(&m, &["law.horizon"]);
    let text = with("kind = \"interpolating-lp\"", "kind = \"mpc\"\nhorizon = 5").replace(
        "lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }",
        "gain = [[-0.5, -1]]",
    );
    let (_, m) = reject(&text);
    assert_has(&m, &["inner", "inner.lqr"]);
}

#[test]
fn mpc_takes_no_outer_and_terminal_only_with_mpc() {
    // BASE has an [outer] section, which MPC does not use.
    let (_, m) = reject(&with(
        "kind = \"interpolating-lp\"",
        "kind = \"mpc\"\nhorizon = 5",
    ));
    assert_has(&m, &["outer", "remove [outer]"]);
    let (_, m) = reject(&with(
        "kind = \"interpolating-lp\"",
        "kind = \"interpolating-lp\"\nterminal = false",
    ));
    assert_has(&m, &["law.terminal", "mpc"]);
}

#[test]
fn unknown_law_kind() {
    let (_, m) = reject(&with("kind = \"interpolating-lp\"", "kind = \"pid\""));
    assert_has(&m, &["law.kind", "\"pid\"", "interpolating-lp"]);
}

#[test]
fn wrong_version() {
    let (e, m) = reject(&format!("version = 2\n{BASE}"));
    assert!(matches!(e, SpecError::Invalid { .. }));
    assert_has(&m, &["version", "version 1", "found version 2"]);
}

#[test]
fn safe_input_outside_u() {
    let (_, m) = reject(&format!("{BASE}\n[codegen]\nsafe_input = [2]\n"));
    assert_has(&m, &["codegen.safe_input", "inside"]);
}

#[test]
fn bad_real() {
    let (_, m) = reject(&format!("{BASE}\n[codegen]\nreal = \"half\"\n"));
    assert_has(&m, &["codegen.real", "\"half\""]);
}

#[test]
fn bad_tolerances() {
    let (_, m) = reject(&format!("{BASE}\n[tolerances]\nfeasibility = 0.5\n"));
    assert_has(&m, &["tolerances.feasibility", "[1e-12, 1e-2)", "5.000e-1"]);
    // Below the rounding of the computation (the hostile plants' flat Cayley simplices,
    // rounding-level certificate failures and empty active sets came from such values).
    let (e, m) = reject(&format!("{BASE}\n[tolerances]\nfeasibility = 3e-14\n"));
    assert_eq!(e.key(), "tolerances.feasibility", "{m}");
    assert_has(&m, &["3.000e-14", "under the rounding"]);
    let (e, m) = reject(&format!("{BASE}\n[tolerances]\nsdp = -1e-8\n"));
    assert_eq!(e.key(), "tolerances.sdp", "{m}");
    let (e, m) = reject(&format!("{BASE}\n[tolerances]\nsolver = 1e-6\n"));
    assert_eq!(e.key(), "tolerances.solver", "{m}");
    assert_has(&m, &["must not exceed `feasibility`"]);
}

#[test]
fn toml_syntax_error_has_line_and_column() {
    let (e, m) = reject("name = \"x\"\n[plant\nA = 1\n");
    assert!(matches!(e, SpecError::Syntax { line: 2, .. }), "{e:?}");
    assert_has(&m, &["line 2, column"]);
}

#[test]
fn zero_row_in_polytope() {
    let (_, m) = reject(&with(
        "[0, 1], [-1, 0], [0, -1]]",
        "[0, 0], [-1, 0], [0, -1]]",
    ));
    assert_has(&m, &["constraints.x.F[1]", "all zeros"]);
}

/// The prefix names the emitted macros in upper case and must stay clear of the
/// kernels' own names.
#[test]
fn prefixes_that_would_collide_are_rejected() {
    let (e, m) = reject(&format!("{BASE}\n[codegen]\nprefix = \"Law\"\n"));
    assert_eq!(e.key(), "codegen.prefix", "{m}");
    assert_has(&m, &["lower case", "\"law\""]);
    let (e, m) = reject(&BASE.replace("name = \"base\"", "name = \"Base\""));
    assert_eq!(e.key(), "name", "{m}");
    assert_has(&m, &["lower case", "codegen.prefix"]);
    for p in ["icgen", "icgen_law"] {
        let (e, m) = reject(&format!("{BASE}\n[codegen]\nprefix = \"{p}\"\n"));
        assert_eq!(e.key(), "codegen.prefix", "{m}");
        assert_has(&m, &["must not start with \"icgen\""]);
    }
    // The emitted C's internal names become <prefix>_icgen_…: a prefix containing
    // "_icgen" could name its public symbols like another law's internal ones.
    for p in ["law_icgen", "a_icgen_b"] {
        let (e, m) = reject(&format!("{BASE}\n[codegen]\nprefix = \"{p}\"\n"));
        assert_eq!(e.key(), "codegen.prefix", "{m}");
        assert_has(&m, &["must not contain \"_icgen\"", "<prefix>_icgen_"]);
    }
}

/// A huge or multi-line value is quoted cut and escaped: the message stays one short
/// line, and a newline in a value cannot forge a second `error:` line.
#[test]
fn quoted_values_are_cut_and_escaped() {
    let long = "a".repeat(100_000);
    let (_, m) = reject(&format!("{BASE}\n[codegen]\nprefix = \"{long}!\"\n"));
    assert!(m.len() < 400, "{} characters", m.len());
    assert!(!m.contains('\n'), "{m}");
    let (_, m) = reject(&format!(
        "{BASE}\n[codegen]\nprefix = \"a\\nerror: forged\"\n"
    ));
    assert!(!m.contains('\n'), "{m}");
    assert_has(&m, &["\\n"]);
    // Numbers in their shortest form, not hundreds of digits.
    let (_, m) = reject(&with(
        "u = { lower = [-1], upper = [1] }",
        "u = { lower = [1e300], upper = [2e300] }",
    ));
    assert!(
        m.contains("= 1e300") && m.contains("= 2e300") && m.len() < 600,
        "{m}"
    );
}

/// A valid input-output plant (Ex. 6.1) that the cases below mutate.
const IO_BASE: &str = r#"
name = "io"

[plant]
[[plant.io]]
E = [-2.0, 1.0]
N = [0.5, 0.5]

[constraints]
y = { lower = [-5], upper = [5] }
u = { lower = [-5], upper = [5] }
w = { lower = [-0.1], upper = [0.1] }

[inner]
lqr = { Q = [[1, 0], [0, 0]], R = [[0.1]] }

[outer]
kind = "vertex"
horizon = 3

[law]
kind = "interpolating-lp"
"#;

fn io_with(from: &str, to: &str) -> String {
    assert!(IO_BASE.contains(from), "test bug: {from:?} not in IO_BASE");
    IO_BASE.replacen(from, to, 1)
}

#[test]
fn io_base_is_valid_and_realised() {
    let p = parse_problem(IO_BASE).expect("IO_BASE must be valid");
    assert_eq!((p.nx(), p.nu(), p.nw()), (2, 1, 1));
    let r = p.realisation.as_ref().unwrap();
    assert_eq!(r.kind, icgen::model::RealisationKind::Nominal);
}

#[test]
fn io_plant_rejects_state_space_keys() {
    let (_, m) = reject(&io_with(
        "[plant]\n",
        "[plant]\nA = [[1.0, 0.0], [0.0, 1.0]]\n",
    ));
    assert_has(&m, &["plant.A", "cannot be given with [[plant.io]]"]);
    let (_, m) = reject(&io_with("[plant]\n", "[plant]\nC = [[1.0, 0.0]]\n"));
    assert_has(&m, &["plant.C"]);
    let (_, m) = reject(&io_with("[plant]\n", "[plant]\nsample_time = 0.1\n"));
    assert_has(&m, &["plant.sample_time", "discrete-time"]);
    let (_, m) = reject(&io_with(
        "y = { lower",
        "x = { lower = [-5, -7.5], upper = [5, 7.5] }\ny = { lower",
    ));
    assert_has(&m, &["constraints.x", "remove x"]);
}

#[test]
fn io_plant_needs_output_constraints() {
    let (_, m) = reject(&io_with("y = { lower = [-5], upper = [5] }\n", ""));
    assert_has(&m, &["constraints.y", "output constraint set Y"]);
    let (_, m) = reject(&io_with(
        "y = { lower = [-5], upper = [5] }",
        "y = { lower = [-5, -1], upper = [5, 1] }",
    ));
    assert_has(&m, &["constraints.y", "output dimension"]);
}

#[test]
fn io_coefficient_shapes_are_checked_with_key_paths() {
    let (_, m) = reject(&io_with("N = [0.5, 0.5]", "N = [[[0.5, 1.0]], [[0.5]]]"));
    assert_has(&m, &["plant.io[0].N[1]", "p×m = 1×2"]);
    let (_, m) = reject(&io_with("E = [-2.0, 1.0]", "E = [[[-2.0, 0.0]], [[1.0]]]"));
    assert_has(&m, &["plant.io[0].E[0]"]);
    let (_, m) = reject(&io_with("E = [-2.0, 1.0]", "E = []"));
    assert_has(&m, &["plant.io[0].E", "is empty"]);
    let (_, m) = reject(&io_with(
        "N = [0.5, 0.5]\n",
        "N = [0.5, 0.5]\n[[plant.io]]\nE = [-2.0, 1.0, 0.3]\nN = [0.5]\n",
    ));
    assert_has(&m, &["plant.io[1]", "order 3", "order 2"]);
    let (_, m) = reject(&io_with("E = [-2.0, 1.0]", "E = [-2.0, nan]"));
    assert_has(&m, &["plant.io[0].E[1]"]);
}

#[test]
fn io_realisation_is_checked() {
    let (_, m) = reject(&io_with(
        "[plant]\n",
        "[plant]\nrealisation = \"minimal\"\n",
    ));
    assert_has(
        &m,
        &["plant.realisation", "\"minimal\"", "nominal", "robust"],
    );
    // Two coefficient sets cannot be realised by the nominal construction.
    let (_, m) = reject(&io_with(
        "[plant]\n",
        "[plant]\nrealisation = \"nominal\"\n[[plant.io]]\nE = [-1.9, 0.9]\nN = [0.5, 0.5]\n",
    ));
    assert_has(&m, &["plant.realisation", "2 coefficient sets", "robust"]);
    // A realisation without an input-output model.
    let (_, m) = reject(&with("[plant]\n", "[plant]\nrealisation = \"robust\"\n"));
    assert_has(&m, &["plant.realisation", "[[plant.io]]"]);
    // Neither A/B nor [[plant.io]].
    let (_, m) = reject(&with(
        "A = [[[1.0, 1.0], [0.0, 1.0]]]\nB = [[[1.0], [0.3]]]\n",
        "",
    ));
    assert_has(&m, &["plant.A", "[[plant.io]]"]);
}

/// Flatness is judged in units of X's own extent (a guard: the constraint sets' own
/// checks already refuse sets much smaller than this): Ex. 6.1 with y, w and N in units
/// 1e5 times larger (y within ±5e-5) is as valid as Ex. 6.1.
#[test]
fn io_plant_in_small_units_is_not_flat() {
    let small = io_with(
        "E = [-2.0, 1.0]\nN = [0.5, 0.5]",
        "E = [-2.0, 1.0]\nN = [0.5e-5, 0.5e-5]",
    )
    .replace(
        "y = { lower = [-5], upper = [5] }",
        "y = { lower = [-5e-5], upper = [5e-5] }",
    )
    .replace(
        "w = { lower = [-0.1], upper = [0.1] }",
        "w = { lower = [-1e-6], upper = [1e-6] }",
    );
    let p = parse_problem(&small).expect("Ex. 6.1 in small units");
    assert_eq!(p.nx(), 2);
}

#[test]
fn io_flat_state_constraints_are_refused() {
    // E_2 = 0 and N_2 = 0: x_2 = -E_2 y(k-1) + N_2 u(k-1) is always 0 (order 2 is fake).
    let (_, m) = reject(&io_with(
        "E = [-2.0, 1.0]\nN = [0.5, 0.5]",
        "E = [-2.0, 0.0]\nN = [0.5, 0.0]",
    ));
    assert_has(&m, &["plant.io", "lower-dimensional", "not minimal"]);
}

#[test]
fn io_disturbance_matrix_rows_are_checked() {
    let (_, m) = reject(&io_with("[plant]\n", "[plant]\nD = [[1.0], [0.0]]\n"));
    assert_has(&m, &["plant.D", "1 output(s)", "needs 1 row(s)"]);
}

#[test]
fn continuous_time_plant_keys_are_checked() {
    let continuous = |extra: &str| {
        with(
            "A = [[[1.0, 1.0], [0.0, 1.0]]]\nB = [[[1.0], [0.3]]]\n",
            &format!("A_c = [[0.0, 1.0], [0.0, 0.0]]\nB_c = [[0.0], [1.0]]\n{extra}"),
        )
    };
    assert!(parse_problem(&continuous("sample_time = 0.5\n")).is_ok());
    let (_, m) = reject(&continuous(""));
    assert_has(&m, &["plant.sample_time", "sampling period"]);
    let (_, m) = reject(&continuous("sample_time = -1.0\n"));
    assert_has(&m, &["plant.sample_time", "> 0"]);
    let (_, m) = reject(&continuous(
        "sample_time = 0.5\ndiscretisation = \"tustin\"\n",
    ));
    assert_has(&m, &["plant.discretisation", "\"tustin\"", "zoh", "euler"]);
    let (_, m) = reject(&continuous("sample_time = 1e300\n"));
    assert_has(&m, &["plant.sample_time", "overflow"]);
    // The size test is the fastest mode, which no choice of units changes: the double
    // integrator with its position in units 1e4 times smaller is accepted.
    let rescaled = with(
        "A = [[[1.0, 1.0], [0.0, 1.0]]]\nB = [[[1.0], [0.3]]]\n",
        "A_c = [[0.0, 1e4], [0.0, 0.0]]\nB_c = [[0.0], [1.0]]\nsample_time = 0.5\n",
    );
    assert!(parse_problem(&rescaled).is_ok());
    let fast = with(
        "A = [[[1.0, 1.0], [0.0, 1.0]]]\nB = [[[1.0], [0.3]]]\n",
        "A_c = [[-2000.0, 0.0], [0.0, -1.0]]\nB_c = [[0.0], [1.0]]\nsample_time = 0.5\n",
    );
    let (_, m) = reject(&fast);
    assert_has(&m, &["plant.sample_time", "fastest mode", "1.000e3"]);
    let (_, m) = reject(&continuous("sample_time = 0.5\nD = [[1.0], [0.0]]\n"));
    assert_has(&m, &["plant.D", "continuous-time"]);
    let (_, m) = reject(&with(
        "B = [[[1.0], [0.3]]]\n",
        "B = [[[1.0], [0.3]]]\nsample_time = 0.1\n",
    ));
    assert_has(&m, &["plant.A", "continuous-time"]);
    // Zero-order hold of two vertices gives two disturbance matrices.
    let (_, m) = reject(&with(
        "A = [[[1.0, 1.0], [0.0, 1.0]]]\nB = [[[1.0], [0.3]]]\n",
        "A_c = [[[0.0, 1.0], [0.0, 0.0]], [[0.0, 1.0], [0.0, -1.0]]]\nB_c = [[0.0], [1.0]]\nD_c = [[0.0], [1.0]]\nsample_time = 0.5\n",
    )
    .replace("[constraints]\n", "[constraints]\nw = { lower = [-0.1], upper = [0.1] }\n"));
    assert_has(&m, &["plant.discretisation", "zero-order hold", "euler"]);
}

/// BASE with `[[ellipsoid]]` tables appended.
fn with_design(tables: &str) -> String {
    format!("{BASE}\n{tables}")
}

#[test]
fn ellipsoid_design_names_and_keys_are_checked() {
    let cases: [(&str, &str, &[&str]); 12] = [
        (
            "design = \"square\"",
            "invalid",
            &["ellipsoid[1].design", "\"invariant\" (2.29)", "found \"square\""],
        ),
        (
            "design = \"saturated\"",
            "missing",
            &["ellipsoid[1].gain", "u = sat(K x)"],
        ),
        (
            "design = \"saturated-gain\"\ngain = [[-0.5, -1.0]]",
            "invalid",
            &["ellipsoid[1].gain", "(2.58) designs the gain K; remove it"],
        ),
        (
            "design = \"invariant\"\nauxiliary_gain = [[-0.5, -1.0]]",
            "invalid",
            &["ellipsoid[1].auxiliary_gain", "remove it"],
        ),
        (
            "design = \"saturated\"\ngain = [[-0.5, -1.0]]\nauxiliary_gain = [[-0.5, -1.0]]",
            "missing",
            &["ellipsoid[1].P", "give P = [[...]] too"],
        ),
        (
            "design = \"saturated-gain\"\nP = [[1.0, 0.0], [0.0, 1.0]]",
            "missing",
            &["ellipsoid[1].auxiliary_gain", "first stage"],
        ),
        (
            "design = \"invariant\"\nP = [[1.0, 0.0], [0.0, 1.0]]",
            "missing",
            &["ellipsoid[1].gain", "needs gain = [[...]]"],
        ),
        (
            "design = \"contractive\"\ncontraction_rate = 1.5",
            "invalid",
            &["ellipsoid[1].contraction_rate", "0 < λ < 1", "found 1.5"],
        ),
        (
            "design = \"invariant\"\ncontraction_rate = 0.9",
            "invalid",
            &["ellipsoid[1].contraction_rate", "only used with design = \"contractive\""],
        ),
        (
            "design = \"invariant\"\ntrace_weight = [1.0]",
            "dimension",
            &["ellipsoid[1].trace_weight has 1 numbers", "one positive weight per state"],
        ),
        (
            "design = \"invariant\"\ntrace_weight = [1.0, -2.0]",
            "invalid",
            &["ellipsoid[1].trace_weight[1]", "positive weight", "found -2.0"],
        ),
        (
            "design = \"invariant\"\ngain = [[-0.5, -1.0]]\nP = [[1.0, 0.0], [0.0, 1.0]]\ntrace_weight = [1.0, 1.0]",
            "invalid",
            &["ellipsoid[1].trace_weight", "remove one of them"],
        ),
    ];
    for (table, kind, parts) in cases {
        let (e, m) = reject(&with_design(&format!("[[ellipsoid]]\n{table}\n")));
        let found = match e {
            SpecError::Invalid { .. } => "invalid",
            SpecError::Missing { .. } => "missing",
            SpecError::Dimension { .. } => "dimension",
            _ => "other",
        };
        assert_eq!(found, kind, "{table}: {e:?}");
        assert_has(&m, parts);
    }
    // The key counts the tables from 1.
    let (_, m) = reject(&with_design(
        "[[ellipsoid]]\ndesign = \"invariant\"\n[[ellipsoid]]\ndesign = \"round\"\n",
    ));
    assert_has(&m, &["ellipsoid[2].design"]);
}

#[test]
fn ellipsoid_design_matrices_are_checked() {
    let gain = "design = \"invariant\"\ngain = [[-0.5, -1.0]]\n";
    let (e, m) = reject(&with_design(
        "[[ellipsoid]]\ndesign = \"invariant\"\ngain = [[-0.5, -1.0, 0.0]]\n",
    ));
    assert!(matches!(e, SpecError::Dimension { .. }), "{e:?}");
    assert_has(&m, &["ellipsoid[1].gain", "is 1×3", "must be 1×2"]);
    let (e, m) = reject(&with_design(&format!(
        "[[ellipsoid]]\n{gain}P = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n"
    )));
    assert!(matches!(e, SpecError::Dimension { .. }), "{e:?}");
    assert_has(&m, &["ellipsoid[1].P", "is 3×3", "must be 2×2"]);
    let (e, m) = reject(&with_design(&format!(
        "[[ellipsoid]]\n{gain}P = [[1.0, nan], [0.0, 1.0]]\n"
    )));
    assert!(matches!(e, SpecError::NonFinite { .. }), "{e:?}");
    assert_has(&m, &["ellipsoid[1].P[0][1]", "finite"]);
    let (e, m) = reject(&with_design(&format!(
        "[[ellipsoid]]\n{gain}P = [[1.0, 0.5], [0.0, 1.0]]\n"
    )));
    assert!(matches!(e, SpecError::Matrix { .. }), "{e:?}");
    assert_has(&m, &["ellipsoid[1].P", "symmetric"]);
    let (e, m) = reject(&with_design(&format!(
        "[[ellipsoid]]\n{gain}P = [[1.0, 2.0], [2.0, 1.0]]\n"
    )));
    assert!(matches!(e, SpecError::Matrix { .. }), "{e:?}");
    assert_has(&m, &["ellipsoid[1].P", "positive definite"]);
}

#[test]
fn ellipsoid_design_gains_must_stabilise_and_given_p_must_pass_its_lmi() {
    let (e, m) = reject(&with_design(
        "[[ellipsoid]]\ndesign = \"invariant\"\ngain = [[1.0, 1.0]]\n",
    ));
    assert!(matches!(e, SpecError::Invalid { .. }), "{e:?}");
    assert_has(
        &m,
        &[
            "ellipsoid[1].gain",
            "does not stabilise model vertex 0",
            "choose a stabilising gain",
        ],
    );
    // A given P that leaves X (|x_1| <= 10, sqrt(P_11) = 20).
    let (_, m) = reject(&with_design(
        "[[ellipsoid]]\ndesign = \"invariant\"\ngain = [[-0.5, -1.0]]\nP = [[400.0, 0.0], [0.0, 1.0]]\n",
    ));
    assert_has(&m, &["ellipsoid[1].P", "E(P) is not admissible", "X"]);
    // A given P that is not invariant for u = K x.
    let (_, m) = reject(&with_design(
        "[[ellipsoid]]\ndesign = \"invariant\"\ngain = [[-0.5, -1.0]]\nP = [[1.0, 0.0], [0.0, 0.01]]\n",
    ));
    assert_has(
        &m,
        &[
            "ellipsoid[1].P",
            "not invariant for u = K x",
            "give another P",
        ],
    );
}

#[test]
fn ellipsoid_designs_need_their_plant() {
    // sat(K x) needs a box U.
    let text = with(
        "u = { lower = [-1], upper = [1] }",
        "u = { F = [[1], [-1]], g = [1, 1] }",
    );
    let (_, m) = reject(&format!(
        "{text}\n[[ellipsoid]]\ndesign = \"saturated\"\ngain = [[-0.5, -1.0]]\n"
    ));
    assert_has(&m, &["ellipsoid[1].design", "needs U as a box"]);
    // No additive disturbance.
    let text = with(
        "B = [[[1.0], [0.3]]]",
        "B = [[[1.0], [0.3]]]\nD = [[1.0], [0.0]]",
    )
    .replacen(
        "u = { lower = [-1], upper = [1] }",
        "u = { lower = [-1], upper = [1] }\nw = { lower = [-0.1], upper = [0.1] }",
        1,
    );
    let (_, m) = reject(&format!("{text}\n[[ellipsoid]]\ndesign = \"invariant\"\n"));
    assert_has(&m, &["ellipsoid[1]", "without additive disturbance"]);
}

/// Validates `text` (which must pass) and solves its `[[ellipsoid]]` designs,
/// expecting an input error (exit 2); returns its message.
fn reject_design(text: &str) -> String {
    let p = parse_problem(text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    match icgen::sets::design_ellipsoids(&p, &p.scaling) {
        Ok(_) => panic!("accepted an impossible design:\n{text}"),
        Err(e) => {
            let msg = e.to_string();
            assert_eq!(Error::from(e).exit_code(), 2, "not an input error: {msg}");
            msg
        }
    }
}

#[test]
fn infeasible_designs_and_given_p_without_h_name_their_key() {
    // Two vertices, each stable (spectral radius 0.5), switching between them is not:
    // no common ellipsoid is invariant with u = 0.
    let text = with(
        "A = [[[1.0, 1.0], [0.0, 1.0]]]",
        "A = [[[0.5, 10.0], [0.0, 0.5]], [[0.5, 0.0], [10.0, 0.5]]]",
    );
    let m = reject_design(&format!(
        "{text}\n[[ellipsoid]]\ndesign = \"invariant\"\ngain = [[0.0, 0.0]]\n"
    ));
    assert_has(&m, &["ellipsoid[1]", "no ellipsoid of this design exists"]);
    // A given P of sat(K x) that no auxiliary gain H makes invariant.
    let m = reject_design(&with_design(
        "[[ellipsoid]]\ndesign = \"saturated\"\ngain = [[-0.5, -1.0]]\nP = [[1.0, 0.0], [0.0, 0.01]]\n",
    ));
    assert_has(&m, &["ellipsoid[1].P", "not invariant for u = sat(K x)"]);
}
