//! The Structured Text target: every emitted `<prefix>.st` (written by build.rs next to
//! the law's C) is parsed and statically checked by the third-party `iec61131` parser,
//! and executed by the test crate's interpreter of the emitted subset
//! (`icgen_equivalence::st`, IEC 61131-3 semantics: bounds-checked arrays, inclusive FOR
//! bounds, REAL in f32 and LREAL in f64 arithmetic); the executed ST must equal the
//! emitted C bit for bit (u, c* and status) at every equivalence test point — random
//! states of the domain, region vertices, points on region facets and tree hyperplanes,
//! states just and far outside the domain, huge states whose law overflows, NaN and
//! infinities. The implicit LP, vertex control and QP laws' ST (the embedded solvers of
//! `runtime-st/icgen_lp.st`, `runtime-st/icgen_lp_vertex_law.st` and
//! `runtime-st/icgen_qp.st`) equals their C bit for bit too, the iteration counts and
//! the workspaces included, cold and warm-started, along closed loops and with the
//! iteration cap of the capped C builds; and so does the interpolation over ellipsoids'
//! ST (the barrier method of `runtime-st/icgen_ellipsoid.st`: status, u, λ and the
//! Newton steps), at hull states, inside E(P_1), outside the hull, NaN/infinities, along
//! closed loops from the book's x(0), and with the step cap of the capped C builds.

use std::path::PathBuf;

use icgen_equivalence::implicit::{convex_combination, DomainStates, LpReference, VertexReference};
use icgen_equivalence::implicit_qp::QpReference;
use icgen_equivalence::points::{Reference, States};
use icgen_equivalence::st::{parse, Instance};
use icgen_equivalence::{
    EllipsoidLaw, EllipsoidOutput, EmittedLaw, LpEvaluator, LpLaw, LpOutput, LpWarm, Output,
    OutputFeedbackLoop, QpEvaluator, QpLaw, QpOutput, QpWarm, ELLIPSOID_LAWS, LAWS, LP_LAWS,
    OUTPUT_FEEDBACK, QP_LAWS, ST_SKIPPED, VERTEX_LAWS,
};

/// Laws with `[operating_point]`: their function block takes the absolute state `x_abs`
/// and returns the absolute u, so the deviation tests below skip them and
/// `st_in_absolute_signals_equals_the_c` compares them with `<prefix>_eval_absolute`.
const ABSOLUTE: &[&str] = &["two_tanks", "two_tanks_implicit"];

fn st_path(dir: &str, prefix: &str) -> PathBuf {
    PathBuf::from(dir).join(format!("{prefix}.st"))
}

/// The emitted ST of `law`, or `None` when the ST target refuses it (with its reason in
/// `ST_SKIPPED`).
fn st_source(law: &EmittedLaw) -> Option<String> {
    let path = st_path(law.dir, law.prefix);
    match std::fs::read_to_string(&path) {
        Ok(text) => Some(text),
        Err(_) => {
            assert!(
                ST_SKIPPED.iter().any(|(n, _)| *n == law.name),
                "{}: no {} and no reason in ST_SKIPPED",
                law.name,
                path.display()
            );
            None
        }
    }
}

/// A fresh instance of the single function block of `text`, named `prefix`.
fn instance(name: &str, prefix: &str, text: &str) -> Instance {
    let fbs = parse(text).unwrap_or_else(|e| panic!("{name}: the ST interpreter rejects it: {e}"));
    assert_eq!(fbs.len(), 1, "{name}: one function block");
    assert_eq!(fbs[0].name, prefix.to_ascii_uppercase());
    Instance::new(&fbs[0]).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// One call of the function block at `x`.
fn st_eval(inst: &mut Instance, law: &EmittedLaw, x: &[f64]) -> Output {
    inst.set_reals("x", x).unwrap();
    inst.call()
        .unwrap_or_else(|e| panic!("{}: at x = {x:?} the ST fails: {e}", law.name));
    Output {
        status: inst.int("status").unwrap() as i32,
        u: inst.reals("u").unwrap(),
        c: if law.coefficient {
            Some(inst.reals("c").unwrap()[0])
        } else {
            None
        },
    }
}

/// `a.x - b` in the kernel's order and the law's real type.
fn tie_residual(a: &[f64], b: f64, x: &[f64], float: bool) -> f64 {
    if float {
        let mut s = 0.0f32;
        for (aj, xj) in a.iter().zip(x) {
            s += (*aj as f32) * (*xj as f32);
        }
        (s - b as f32) as f64
    } else {
        let mut s = 0.0f64;
        for (aj, xj) in a.iter().zip(x) {
            s += aj * xj;
        }
        s - b
    }
}

/// One unit in the last place up (`dir > 0`) or down, in the law's real type.
fn next_real(v: f64, dir: f64, float: bool) -> f64 {
    if float {
        let f = v as f32;
        let up = dir > 0.0;
        let bits = f.to_bits();
        let next = if f == 0.0 {
            f32::from_bits(1) * if up { 1.0 } else { -1.0 }
        } else if (f > 0.0) == up {
            f32::from_bits(bits + 1)
        } else {
            f32::from_bits(bits - 1)
        };
        next as f64
    } else if dir > 0.0 {
        v.next_up()
    } else {
        v.next_down()
    }
}

/// States on which some tested hyperplane's `a.x <= b` holds with equality, as the
/// kernel computes it (see `st_equals_c`).
fn exact_ties(law: &EmittedLaw, r: &Reference, facets: &[nalgebra::DVector<f64>]) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    for x in facets.iter().take(400) {
        for (a, b) in &r.tree.hyperplanes {
            let (a, b) = (a.as_slice(), *b);
            let x: Vec<f64> = x
                .iter()
                .map(|v| if law.float { *v as f32 as f64 } else { *v })
                .collect();
            if tie_residual(a, b, &x, law.float).abs() > 1e-5 * (1.0 + b.abs()) {
                continue;
            }
            'coordinates: for j in 0..x.len() {
                if a[j] == 0.0 {
                    continue;
                }
                let mut y = x.clone();
                for _ in 0..64 {
                    let d = tie_residual(a, b, &y, law.float);
                    if d == 0.0 {
                        out.push(y);
                        break 'coordinates;
                    }
                    y[j] = next_real(y[j], -d * a[j], law.float);
                }
            }
        }
    }
    out
}

fn same_bits(a: &Output, b: &Output) -> bool {
    a.status == b.status
        && a.u.len() == b.u.len()
        && a.u
            .iter()
            .zip(&b.u)
            .all(|(x, y)| x.to_bits() == y.to_bits())
        && match (a.c, b.c) {
            (Some(x), Some(y)) => x.to_bits() == y.to_bits(),
            (None, None) => true,
            _ => false,
        }
}

/// Every explicit law of a state-space plant: its ST equals its C bit for bit at every
/// test point, with one
/// instance kept across all calls (an FB instance keeps its VAR between calls, so a
/// result that depended on a previous call would show).
fn st_equals_c(law: &EmittedLaw) {
    let Some(text) = st_source(law) else {
        return;
    };
    if OUTPUT_FEEDBACK.iter().any(|o| o.name == law.name) {
        // Its function block takes y, not x: `output_feedback_st_equals_c_step`.
        return;
    }
    if ABSOLUTE.contains(&law.name) {
        return;
    }
    let mut inst = instance(law.name, law.prefix, &text);
    let r = Reference::compute(law.toml);
    let states = States::new(&r, 0x51_u64 ^ law.nx as u64);
    let mut points: Vec<Vec<f64>> = states
        .inside()
        .chain(&states.outside)
        .map(|x| x.as_slice().to_vec())
        .collect();
    points.extend(states.non_finite.iter().cloned());
    // Exact ties: points of region facets moved by a few units in the last place until
    // the kernel's dot product equals the tested hyperplane's offset (the tie goes left
    // in both).
    let ties = exact_ties(law, &r, &states.facets);
    if !r.tree.hyperplanes.is_empty() {
        assert!(!ties.is_empty(), "{}: no exact tie found", law.name);
    }
    points.extend(ties);
    // States whose affine law overflows (status 1, the safe input), the extremes of
    // the real type, subnormals and signed zeros.
    let nx = law.nx;
    for v in [
        1e300,
        -1e300,
        f64::MAX,
        -f64::MAX,
        1e-310,
        -0.0,
        0.0,
        3.0e38,
    ] {
        points.push(vec![v; nx]);
        let mut one = vec![0.0; nx];
        one[nx - 1] = v;
        points.push(one);
    }
    let mut statuses = [0usize; 3];
    for x in &points {
        let c = (law.c_eval)(x);
        let st = st_eval(&mut inst, law, x);
        assert!(
            same_bits(&c, &st),
            "{}: at x = {x:?} the ST returned {st:?}, the C {c:?}",
            law.name
        );
        statuses[st.status as usize] += 1;
    }
    assert!(
        points.len() >= 10_000,
        "{}: only {} points",
        law.name,
        points.len()
    );
    assert!(
        statuses.iter().all(|&n| n > 0),
        "{}: every status is met: {statuses:?}",
        law.name
    );
}

icgen_equivalence::include_per_law_tests!();
per_law_tests!(st_equals_c);

/// Every law of the registry has its ST: every explicit law, every implicit LP law,
/// every implicit vertex control law (law.kind = "vertex"), every implicit QP law
/// (MPC and interpolation via QP), every interpolation over ellipsoids and every
/// implicit two-level law (its ST checked in tests/two_level.rs); the ST target refuses
/// none of them.
#[test]
fn every_law_has_its_st() {
    assert!(
        ST_SKIPPED.is_empty(),
        "laws the ST target refuses: {ST_SKIPPED:?}"
    );
    let mut emitted = 0;
    for law in LAWS {
        if st_source(law).is_some() {
            emitted += 1;
        }
    }
    assert_eq!(emitted, LAWS.len(), "every explicit law has its ST");
    for l in LP_LAWS {
        assert!(st_path(l.dir, l.prefix).exists(), "{}: no ST", l.name);
    }
    for l in QP_LAWS {
        assert!(st_path(l.dir, l.prefix).exists(), "{}: no ST", l.name);
    }
    let vertex_laws: Vec<&str> = VERTEX_LAWS.iter().map(|l| l.name).collect();
    assert_eq!(
        vertex_laws,
        ["ex3_4_implicit", "vertex_diamond", "random3_vertex_law"]
    );
    for l in VERTEX_LAWS {
        assert!(st_path(l.dir, l.prefix).exists(), "{}: no ST", l.name);
    }
    // Each interpolation over ellipsoids has its ST and its test in `mod ellipsoid`.
    let ellipsoid_laws: Vec<&str> = ELLIPSOID_LAWS.iter().map(|l| l.name).collect();
    assert_eq!(
        ellipsoid_laws,
        [
            "ex4_6",
            "ex5_6",
            "truck_ellipsoids",
            "io_ellipsoids",
            "ellipsoid_interval"
        ]
    );
    for l in ELLIPSOID_LAWS {
        assert!(st_path(l.dir, l.prefix).exists(), "{}: no ST", l.name);
    }
    for &(name, prefix, _, dir) in icgen_equivalence::TWO_LEVEL_LAWS {
        assert!(st_path(dir, prefix).exists(), "{name}: no ST");
    }
    assert!(
        QP_LAWS.len() >= 9,
        "only {} implicit QP laws",
        QP_LAWS.len()
    );
}

/// The file with its array initialisers `:= [ ... ]` removed. `iec61131` 0.7.0 has no
/// array initialisation (its expression parser has no case for `[`, so
/// `a : ARRAY[0..1] OF LREAL := [1.0, 2.0];` fails with "Unexpected token in expression:
/// LBracket"), and standard ST has no other way to give a constant array its values;
/// the interpreter's parser reads the lists and checks each one's length against its
/// array (see `st_equals_c`).
fn without_array_initialisers(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find(":= [") {
        out.push_str(&rest[..at]);
        let close = rest[at..].find(']').expect("a closed initialiser") + at;
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    out
}

/// A law's name and prefix.
struct Named {
    name: &'static str,
    prefix: &'static str,
}

/// Names a statement list reads or writes, upper case.
fn names_in(stmts: &[iec61131::Statement], out: &mut Vec<String>) {
    use iec61131::Statement as S;
    for s in stmts {
        match s {
            S::Assignment { target, value, .. } => {
                variable_names(target, out);
                expression_names(value, out);
            }
            S::If {
                condition,
                then_body,
                elsif_parts,
                else_body,
                ..
            } => {
                expression_names(condition, out);
                names_in(then_body, out);
                for (c, b) in elsif_parts {
                    expression_names(c, out);
                    names_in(b, out);
                }
                if let Some(b) = else_body {
                    names_in(b, out);
                }
            }
            S::For {
                control_var,
                start,
                end,
                step,
                body,
                ..
            } => {
                out.push(control_var.to_ascii_uppercase());
                expression_names(start, out);
                expression_names(end, out);
                if let Some(s) = step {
                    expression_names(s, out);
                }
                names_in(body, out);
            }
            S::Exit { .. } => {}
            other => panic!("statement outside the emitted subset: {other:?}"),
        }
    }
}

fn variable_names(v: &iec61131::Variable, out: &mut Vec<String>) {
    use iec61131::Variable as V;
    match v {
        V::Simple(n) => out.push(n.to_ascii_uppercase()),
        V::ArrayAccess { base, indices } => {
            variable_names(base, out);
            for i in indices {
                expression_names(i, out);
            }
        }
        other => panic!("a pointer, direct or member access in the emitted ST: {other:?}"),
    }
}

fn expression_names(e: &iec61131::Expression, out: &mut Vec<String>) {
    use iec61131::Expression as E;
    match e {
        E::Literal(_) => {}
        E::Variable(v) => variable_names(v, out),
        E::Unary { operand, .. } => expression_names(operand, out),
        E::Binary { left, right, .. } => {
            expression_names(left, out);
            expression_names(right, out);
        }
        E::Parenthesized(x) => expression_names(x, out),
        E::Call { function, .. } => panic!("a call of {function} in the emitted ST"),
    }
}

/// Every emitted ST file (explicit, implicit LP, QP and vertex control laws, and the
/// interpolations over ellipsoids) parses with
/// `iec61131` (one FUNCTION_BLOCK named after the prefix), and its statements stay in the emitted subset: only assignments, IF, FOR and
/// EXIT (no WHILE, REPEAT, CASE, RETURN, calls or pointers), every name declared, FOR
/// bounds that are constants, no unreachable code, and a bounded nesting depth.
#[test]
fn emitted_st_parses_with_iec61131() {
    use iec61131::analysis::{max_nesting_depth, CfgBuilder};
    use iec61131::{Parser, PouDeclaration, TypeSpec};
    let mut checked = 0;
    let files = LAWS
        .iter()
        .filter_map(|l| st_source(l).map(|t| (l.name, l.prefix, t)))
        .chain(LP_LAWS.iter().map(|l| {
            let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
            (l.name, l.prefix, text)
        }))
        .chain(QP_LAWS.iter().map(|l| {
            let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
            (l.name, l.prefix, text)
        }))
        .chain(VERTEX_LAWS.iter().map(|l| {
            let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
            (l.name, l.prefix, text)
        }))
        .chain(ELLIPSOID_LAWS.iter().map(|l| {
            let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
            (l.name, l.prefix, text)
        }))
        .chain(
            icgen_equivalence::TWO_LEVEL_LAWS
                .iter()
                .map(|&(name, prefix, _, dir)| {
                    let text = std::fs::read_to_string(st_path(dir, prefix)).unwrap();
                    (name, prefix, text)
                }),
        );
    for (name, prefix, text) in files {
        let law = Named { name, prefix };
        // The file as emitted fails exactly at its first array initialiser.
        let whole = Parser::new(&text).parse();
        let e = whole.expect_err("iec61131 0.7.0 has no array initialisation");
        assert!(
            e.message.contains("LBracket"),
            "{}: iec61131 fails elsewhere than at an array initialiser: {e}",
            law.name
        );
        let stripped = without_array_initialisers(&text);
        let cu = Parser::new(&stripped)
            .parse()
            .unwrap_or_else(|e| panic!("{}: iec61131 rejects the ST: {e}", law.name));
        assert_eq!(cu.declarations.len(), 1, "{}", law.name);
        let PouDeclaration::FunctionBlock(fb) = &cu.declarations[0] else {
            panic!("{}: not a FUNCTION_BLOCK", law.name);
        };
        assert_eq!(fb.name, law.prefix);
        let body = fb.body.as_ref().expect("a body");
        let declared: Vec<&iec61131::VarDecl> = fb
            .inputs
            .iter()
            .chain(&fb.outputs)
            .chain(&fb.vars)
            .collect();
        for d in &declared {
            assert!(
                !matches!(d.var_type, TypeSpec::Ref(_) | TypeSpec::UserDefined(_)),
                "{}: {} has a pointer or user type",
                law.name,
                d.name
            );
        }
        let constants: Vec<String> = fb
            .vars
            .iter()
            .filter(|d| d.is_constant)
            .map(|d| d.name.to_ascii_uppercase())
            .collect();
        assert!(
            constants.len() >= 20,
            "{}: the VAR CONSTANT tables",
            law.name
        );
        let names: Vec<String> = declared
            .iter()
            .map(|d| d.name.to_ascii_uppercase())
            .collect();
        let mut used = Vec::new();
        names_in(body, &mut used);
        for n in &used {
            assert!(names.contains(n), "{}: {n} is not declared", law.name);
        }
        // FOR loops run between constants.
        fn for_ends(stmts: &[iec61131::Statement], out: &mut Vec<iec61131::Expression>) {
            use iec61131::Statement as S;
            for s in stmts {
                match s {
                    S::For { end, body, .. } => {
                        out.push(end.clone());
                        for_ends(body, out);
                    }
                    S::If {
                        then_body,
                        elsif_parts,
                        else_body,
                        ..
                    } => {
                        for_ends(then_body, out);
                        for (_, b) in elsif_parts {
                            for_ends(b, out);
                        }
                        if let Some(b) = else_body {
                            for_ends(b, out);
                        }
                    }
                    _ => {}
                }
            }
        }
        let mut ends = Vec::new();
        for_ends(body, &mut ends);
        assert!(ends.len() >= 10, "{}", law.name);
        for end in &ends {
            let mut refs = Vec::new();
            expression_names(end, &mut refs);
            for n in refs {
                assert!(
                    constants.contains(&n),
                    "{}: a FOR bound reads the variable {n}",
                    law.name
                );
            }
        }
        let cfg = CfgBuilder::new().build(body);
        assert!(
            cfg.unreachable_nodes().is_empty(),
            "{}: unreachable code",
            law.name
        );
        let depth = max_nesting_depth(body);
        assert!(
            (3..=12).contains(&depth),
            "{}: nesting depth {depth}",
            law.name
        );
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} ST files checked");
}

/// The interpreter itself: bounds, FOR semantics, REAL arithmetic, no short circuit,
/// and the refusals that make it a checker of the subset.
#[test]
fn interpreter_follows_the_standard() {
    let run = |body: &str| -> Result<Instance, String> {
        let text = format!(
            "FUNCTION_BLOCK t\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; cnt : DINT; b : BOOL; END_VAR\n\
             VAR CONSTANT N : DINT := 3; a : ARRAY[0..2] OF REAL := [0.1, 0.2, 0.3]; END_VAR\n\
             VAR i : DINT; k : USINT; END_VAR\n{body}\nEND_FUNCTION_BLOCK\n"
        );
        let fbs = parse(&text).map_err(|e| e.to_string())?;
        let mut inst = Instance::new(&fbs[0]).map_err(|e| e.to_string())?;
        inst.call().map_err(|e| e.to_string())?;
        Ok(inst)
    };
    // FOR bounds are inclusive; the sum is in f32, from the f32 table entries.
    let i =
        run("y := 0.0; FOR i := 0 TO N - 1 DO y := y + a[i]; cnt := cnt + 1; END_FOR;").unwrap();
    assert_eq!(i.int("cnt").unwrap(), 3);
    let want = 0.0f32 + 0.1f32 + 0.2f32 + 0.3f32;
    assert_eq!(i.reals("y").unwrap()[0], want as f64);
    // EXIT leaves the innermost loop only.
    let i = run("FOR i := 0 TO 4 DO IF i = 2 THEN EXIT; END_IF; cnt := cnt + 1; END_FOR;").unwrap();
    assert_eq!(i.int("cnt").unwrap(), 2);
    // Out of bounds, overflow, type mixing, assignment to constants and unbounded loops
    // are errors.
    for bad in [
        "FOR i := 0 TO N DO y := a[i]; END_FOR;",
        "k := 255; k := k + 1;",
        "y := 1;",
        "N := 2;",
        "x := 1.0;",
        "FOR i := 0 TO cnt DO y := 0.0; END_FOR;",
        "FOR i := 0 TO 2 DO i := 5; END_FOR;",
        "WHILE b DO y := 0.0; END_WHILE;",
        "y := SQRT(x);",
        "y := a;",
        "cnt := 1; cnt := cnt / 2;",
    ] {
        assert!(run(bad).is_err(), "accepted: {bad}");
    }
    // Both operands of AND are evaluated: an out-of-bounds right operand fails even when
    // the left one is FALSE.
    assert!(run("i := 7; b := FALSE AND a[i] > 0.0;").is_err());
    assert!(run("i := 2; b := FALSE AND a[i] > 0.0;").is_ok());
    // The harness's copy of a kept variable: a VAR of the body, declared alike in both
    // instances, continues from the other instance's value; inputs, outputs, constants
    // and unknown names are refused.
    let from = run("i := 2; k := 3;").unwrap();
    let mut to = run("").unwrap();
    to.copy_var(&from, "i").unwrap();
    to.copy_var(&from, "k").unwrap();
    assert_eq!((to.int("i").unwrap(), to.int("k").unwrap()), (2, 3));
    for name in ["x", "y", "a", "none"] {
        assert!(to.copy_var(&from, name).is_err(), "{name} copied");
    }
}

/// `--target st` for a law it cannot emit is invalid input (exit 2) with a message that
/// says why and what to do, before any set is computed.
#[test]
fn refuses_what_it_cannot_emit() {
    use icgen::cli::{run, Cli, EmitArgs, TargetArg};
    let dir = std::env::temp_dir().join(format!("icgen-st-refusals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let cases = [
        (
            // An implicit MPC law is emitted, but not under a name its function block
            // declares (a variable of the QP kernel).
            "ex4_1_mpc_implicit",
            std::fs::read_to_string(root.join("examples/ex4_1_mpc.toml"))
                .unwrap()
                .replace("explicit = true", "explicit = false")
                .replace("prefix = \"ex4_1_mpc\"", "prefix = \"lambda\""),
            "function block declares a variable of that name",
        ),
        (
            "bad_prefix",
            std::fs::read_to_string(root.join("examples/ex4_1.toml"))
                .unwrap()
                .replace("prefix = \"ex4_1\"", "prefix = \"node\""),
            "function block declares a variable of that name",
        ),
    ];
    for (name, text, why) in cases {
        let law = dir.join(format!("{name}.toml"));
        std::fs::write(&law, text).unwrap();
        let cli = Cli {
            command: None,
            emit: EmitArgs {
                target: Some(TargetArg::St),
                law: Some(law.clone()),
                out: dir.join("out"),
                allow_uncertified: false,
            },
        };
        let (_, e) = run(&cli).expect_err(name);
        assert_eq!(e.exit_code(), 2, "{name}: {e}");
        let msg = e.to_string();
        assert!(
            msg.contains("--target st") && msg.contains(why),
            "{name}: {msg}"
        );
        assert!(!dir.join("out").join(format!("{name}.st")).exists());
    }
}

/// The ST of Ex. 4.1 (double), of its float variant, of the implicit LP laws of Ex. 5.2
/// and Ex. 4.1, of the implicit QP laws of Ex. 4.1's MPC and Ex. 4.4, of the implicit
/// vertex control laws of Ex. 3.4 and of the diamond plant, and of the interpolations
/// over ellipsoids of Ex. 4.6 and Ex. 5.6 is in tests/golden
/// (`ICGEN_BLESS=1` rewrites it after an intended change), and a second computation of
/// every stage gives the bytes build.rs wrote.
#[test]
fn emitted_st_matches_the_golden_files_and_is_deterministic() {
    use icgen::codegen::{generate, Target};
    let golden_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("golden");
    let bless = std::env::var_os("ICGEN_BLESS").is_some();
    for name in ["ex4_1", "ex4_1_float"] {
        let law = icgen_equivalence::law(name);
        let file = format!("{}.st", law.prefix);
        let emitted = std::fs::read_to_string(st_path(law.dir, law.prefix)).unwrap();
        assert!(emitted.ends_with('\n') && !emitted.contains('\r'), "{file}");
        let golden = golden_dir.join(&file);
        if bless {
            std::fs::write(&golden, &emitted).unwrap();
        } else {
            let expected = std::fs::read_to_string(&golden)
                .unwrap_or_else(|e| panic!("{}: {e} (ICGEN_BLESS=1 writes it)", golden.display()));
            if let Err(diff) = icgen_equivalence::golden::same_up_to_rounding(&expected, &emitted) {
                panic!(
                    "{} differs from the emitted file ({diff}); if the change is intended, rerun with ICGEN_BLESS=1",
                    golden.display()
                );
            }
        }
        let r = Reference::compute(law.toml);
        let g = generate(&r.problem, &r.source, &r.law, &r.tree, Target::St, false).unwrap();
        assert_eq!(g.files.len(), 1);
        assert_eq!(g.files[0].name, file);
        assert_eq!(g.files[0].contents, emitted, "{name}: a second run differs");
    }
    // The implicit LP laws of Ex. 5.2 (the LP kernel and template, a saturated outer
    // controller) and of Ex. 4.1 (vertex control's LP as the outer controller).
    for name in ["ex5_2_implicit", "ex4_1_implicit"] {
        let l = icgen_equivalence::lp_law(name);
        let file = format!("{}.st", l.prefix);
        let emitted = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
        assert!(emitted.ends_with('\n') && !emitted.contains('\r'), "{file}");
        let golden = golden_dir.join(&file);
        if bless {
            std::fs::write(&golden, &emitted).unwrap();
        } else {
            let expected = std::fs::read_to_string(&golden)
                .unwrap_or_else(|e| panic!("{}: {e} (ICGEN_BLESS=1 writes it)", golden.display()));
            if let Err(diff) = icgen_equivalence::golden::same_up_to_rounding(&expected, &emitted) {
                panic!(
                    "{} differs from the emitted file ({diff}); if the change is intended, rerun with ICGEN_BLESS=1",
                    golden.display()
                );
            }
        }
        let r = LpReference::get(l.toml);
        let g =
            icgen::codegen::generate_implicit(&r.problem, &r.source, &r.law, &r.sets, Target::St)
                .unwrap();
        assert_eq!(g.files[0].contents, emitted, "{name}: a second run differs");
    }
    // The implicit QP laws of Ex. 4.1's MPC (the QP kernel and template, MPC) and of
    // Ex. 4.4 (interpolation via QP).
    for name in ["ex4_1_mpc_implicit", "ex4_4_implicit"] {
        let l = icgen_equivalence::qp_law(name);
        let file = format!("{}.st", l.prefix);
        let emitted = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
        assert!(emitted.ends_with('\n') && !emitted.contains('\r'), "{file}");
        let golden = golden_dir.join(&file);
        if bless {
            std::fs::write(&golden, &emitted).unwrap();
        } else {
            let expected = std::fs::read_to_string(&golden)
                .unwrap_or_else(|e| panic!("{}: {e} (ICGEN_BLESS=1 writes it)", golden.display()));
            if let Err(diff) = icgen_equivalence::golden::same_up_to_rounding(&expected, &emitted) {
                panic!(
                    "{} differs from the emitted file ({diff}); if the change is intended, rerun with ICGEN_BLESS=1",
                    golden.display()
                );
            }
        }
        let r = QpReference::get(l.toml);
        let g =
            icgen::codegen::generate_implicit(&r.problem, &r.source, &r.law, &r.sets, Target::St)
                .unwrap();
        assert_eq!(g.files[0].contents, emitted, "{name}: a second run differs");
    }
    // The implicit vertex control laws of Ex. 3.4 (a box U, the clamp policy) and of the
    // diamond plant (a polytopic U, its rows checked).
    for name in ["ex3_4_implicit", "vertex_diamond"] {
        let l = icgen_equivalence::vertex_law(name);
        let file = format!("{}.st", l.prefix);
        let emitted = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
        assert!(emitted.ends_with('\n') && !emitted.contains('\r'), "{file}");
        let golden = golden_dir.join(&file);
        if bless {
            std::fs::write(&golden, &emitted).unwrap();
        } else {
            let expected = std::fs::read_to_string(&golden)
                .unwrap_or_else(|e| panic!("{}: {e} (ICGEN_BLESS=1 writes it)", golden.display()));
            if let Err(diff) = icgen_equivalence::golden::same_up_to_rounding(&expected, &emitted) {
                panic!(
                    "{} differs from the emitted file ({diff}); if the change is intended, rerun with ICGEN_BLESS=1",
                    golden.display()
                );
            }
        }
        let r = VertexReference::get(l.toml);
        let law = icgen::control::ProblemLaw::compute(&r.problem, &r.sets).unwrap();
        let source = std::fs::read(l.toml).unwrap();
        let g = icgen::codegen::generate_implicit(&r.problem, &source, &law, &r.sets, Target::St)
            .unwrap();
        assert_eq!(g.files[0].contents, emitted, "{name}: a second run differs");
    }
    // The interpolations over ellipsoids of Ex. 4.6 (three controllers) and Ex. 5.6 (two).
    for name in ["ex4_6", "ex5_6"] {
        let l = icgen_equivalence::ellipsoid_law(name);
        let file = format!("{}.st", l.prefix);
        let emitted = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
        assert!(emitted.ends_with('\n') && !emitted.contains('\r'), "{file}");
        let golden = golden_dir.join(&file);
        if bless {
            std::fs::write(&golden, &emitted).unwrap();
        } else {
            let expected = std::fs::read_to_string(&golden)
                .unwrap_or_else(|e| panic!("{}: {e} (ICGEN_BLESS=1 writes it)", golden.display()));
            if let Err(diff) = icgen_equivalence::golden::same_up_to_rounding(&expected, &emitted) {
                panic!(
                    "{} differs from the emitted file ({diff}); if the change is intended, rerun with ICGEN_BLESS=1",
                    golden.display()
                );
            }
        }
        let p = icgen::spec::load_problem(std::path::Path::new(l.toml)).unwrap();
        let sets = icgen::sets::ProblemSets::compute(&p, &icgen::sets::Silent).unwrap();
        let law = icgen::control::ProblemLaw::compute(&p, &sets).unwrap();
        let source = std::fs::read(l.toml).unwrap();
        let g = icgen::codegen::generate_implicit(&p, &source, &law, &sets, Target::St).unwrap();
        assert_eq!(g.files.len(), 1);
        assert_eq!(g.files[0].contents, emitted, "{name}: a second run differs");
    }
}

/// The ST of an input-output plant's law (explicit, implicit LP, QP, ellipsoid or two-level) against
/// the emitted C step function: along
/// random output sequences (from a zero history, and from a given one), with NaN and
/// infinite outputs (which poison the state for the next PAST steps), outputs beyond Y,
/// and recorded inputs replaced (`use_applied` against `<prefix>_history_set_input`), one
/// instance returns the C's status and u bit for bit at every step.
#[test]
fn output_feedback_st_equals_c_step() {
    use icgen::testing::SplitMix64;
    let mut checked = 0;
    for of in OUTPUT_FEEDBACK {
        let (text, lo, hi) = if of.form == "explicit" {
            let law = icgen_equivalence::law(of.name);
            let text = st_source(law).expect("the ST of an explicit law");
            let r = Reference::compute(law.toml);
            let t = &r.tree.tables;
            (
                text,
                t.box_lower.as_slice().to_vec(),
                t.box_upper.as_slice().to_vec(),
            )
        } else if of.form == "lp" {
            let l = icgen_equivalence::lp_law(of.name);
            let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
            let e = &LpReference::get(l.toml).emission;
            let user =
                |b: &[f64]| -> Vec<f64> { b.iter().zip(&e.x_unit).map(|(v, s)| v * s).collect() };
            (text, user(&e.box_lower), user(&e.box_upper))
        } else if of.form == "qp" {
            let l = icgen_equivalence::qp_law(of.name);
            let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
            let e = &QpReference::get(l.toml).emission;
            let user =
                |b: &[f64]| -> Vec<f64> { b.iter().zip(&e.x_unit).map(|(v, s)| v * s).collect() };
            (text, user(&e.box_lower), user(&e.box_upper))
        } else {
            // An interpolation over ellipsoids (the hull lies in X) or a two-level law:
            // outputs from X's bounding box.
            let (dir, prefix, toml) = match icgen_equivalence::TWO_LEVEL_LAWS
                .iter()
                .find(|l| l.0 == of.name)
            {
                Some(&(_, prefix, toml, dir)) => (dir, prefix, toml),
                None => {
                    let l = icgen_equivalence::ellipsoid_law(of.name);
                    (l.dir, l.prefix, l.toml)
                }
            };
            let text = std::fs::read_to_string(st_path(dir, prefix)).unwrap();
            let p = icgen::spec::load_problem(std::path::Path::new(toml)).unwrap();
            let vertices = p.system.x().vertices(&p.tol).unwrap();
            let (lo, hi): (Vec<f64>, Vec<f64>) = (0..p.nx())
                .map(|j| {
                    vertices
                        .iter()
                        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v[j]), b.max(v[j])))
                })
                .unzip();
            (text, lo, hi)
        };
        let mut rng = SplitMix64::new(0x57 ^ of.past as u64);
        let mut statuses = [0usize; 5];
        for run in 0..3 {
            let mut inst = instance(of.name, of.prefix, &text);
            // Run 0: the zero history both start from; runs 1, 2: a given history.
            let y_init: Vec<f64> = (0..of.past * of.ny)
                .map(|k| 0.3 * rng.range(lo[k % of.ny], hi[k % of.ny]))
                .collect();
            let u_init: Vec<f64> = (0..of.past * of.nu).map(|_| rng.range(-0.5, 0.5)).collect();
            let mut c_loop: Box<dyn OutputFeedbackLoop> = if run == 0 {
                (of.c_loop)(None, None)
            } else {
                (of.c_loop)(Some(&y_init), Some(&u_init))
            };
            let rows = of.past.max(1);
            let pad = |v: &[f64], w: usize| {
                let mut p = v.to_vec();
                p.resize(rows * w, 0.0);
                p
            };
            inst.set_reals("y_init", &pad(&y_init, of.ny)).unwrap();
            inst.set_reals("u_init", &pad(&u_init, of.nu)).unwrap();
            for k in 0..300 {
                let scale = if k % 40 < 30 { 0.3 } else { 1.5 };
                let mut y: Vec<f64> = (0..of.ny)
                    .map(|j| scale * rng.range(lo[j], hi[j]))
                    .collect();
                if k == 50 {
                    y[0] = f64::NAN;
                }
                if k == 120 {
                    y[of.ny - 1] = f64::NEG_INFINITY;
                }
                let applied = (run == 2 && k % 7 == 3).then(|| {
                    (0..of.nu)
                        .map(|_| rng.range(-0.5, 0.5))
                        .collect::<Vec<f64>>()
                });
                if let Some(a) = &applied {
                    c_loop.set_input(a);
                    inst.set_reals("u_applied", a).unwrap();
                }
                inst.set_bool("use_applied", applied.is_some()).unwrap();
                inst.set_bool("reset", run > 0 && k == 0).unwrap();
                inst.set_reals("y", &y).unwrap();
                inst.call()
                    .unwrap_or_else(|e| panic!("{}: step {k} of run {run}: {e}", of.name));
                let st = Output {
                    status: inst.int("status").unwrap() as i32,
                    u: inst.reals("u").unwrap(),
                    c: None,
                };
                let c = c_loop.step(&y);
                let c = Output { c: None, ..c };
                assert!(
                    same_bits(&c, &st),
                    "{}: step {k} of run {run} (y = {y:?}): the ST returned {st:?}, the C {c:?}",
                    of.name
                );
                statuses[st.status as usize] += 1;
            }
        }
        assert!(
            statuses[..3].iter().all(|&n| n > 0),
            "{}: statuses 0, 1 and 2 are met: {statuses:?}",
            of.name
        );
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} input-output laws");
}

/// One call of an implicit LP law's function block at `x`; `cold`: reset the workspace
/// to the cold basis first. The vertex pivots are 0 for a law whose function block has
/// none (a saturated outer controller, as in the C).
fn st_lp_eval(inst: &mut Instance, name: &str, x: &[f64], cold: bool) -> LpOutput {
    inst.set_reals("x", x).unwrap();
    inst.set_bool("cold_start", cold).unwrap();
    inst.call()
        .unwrap_or_else(|e| panic!("{name}: at x = {x:?} the ST fails: {e}"));
    LpOutput {
        status: inst.int("status").unwrap() as i32,
        u: inst.reals("u").unwrap(),
        c: inst.reals("c").unwrap()[0],
        pivots: inst.int("pivots").unwrap() as u32,
        vertex_pivots: if inst.has("vertex_pivots") {
            inst.int("vertex_pivots").unwrap() as u32
        } else {
            0
        },
    }
}

/// The function block's workspace after a call, as the C adaptor's `LpWarm`: the LP's
/// basis and, with a vertex outer controller, vertex control's basis.
fn st_lp_warm(inst: &Instance) -> LpWarm {
    let ints = |name: &str| -> Vec<u32> {
        inst.ints(name)
            .unwrap()
            .iter()
            .map(|&v| u32::try_from(v).expect("a basis index"))
            .collect()
    };
    LpWarm {
        basis: ints("basis"),
        vertex_basis: if inst.has("vertex_basis") {
            ints("vertex_basis")
        } else {
            Vec::new()
        },
    }
}

fn same_lp_bits(a: &LpOutput, b: &LpOutput) -> bool {
    a.status == b.status
        && a.pivots == b.pivots
        && a.vertex_pivots == b.vertex_pivots
        && a.c.to_bits() == b.c.to_bits()
        && a.u.len() == b.u.len()
        && a.u
            .iter()
            .zip(&b.u)
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The ST with its iteration cap set to `cap` (the C's `ICGEN_LP_ITERATION_CAP` override
/// of the capped builds).
fn with_cap(text: &str, cap: usize) -> String {
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("ITERATION_CAP : DINT := "))
        .expect("an ITERATION_CAP line");
    text.replacen(line, &format!("    ITERATION_CAP : DINT := {cap};"), 1)
}

/// Every implicit LP law of a state-space plant: its ST equals its C bit for bit (status,
/// u, c*, pivots) — from a cold start at random domain states, states outside the domain
/// and NaN/infinities; warm-started along that state sequence and along closed loops with
/// random time-varying model combinations and disturbances, one instance against one C
/// workspace; and, for the laws whose C is also built with an iteration cap of 1, with
/// the same cap, where the solver falls back to the outer controller (status 3).
fn st_lp_equals_c(l: &LpLaw) {
    use icgen::testing::SplitMix64;
    use nalgebra::{DMatrix, DVector};
    if OUTPUT_FEEDBACK.iter().any(|o| o.name == l.name) {
        // Its function block takes y, not x: `output_feedback_st_equals_c_step`.
        return;
    }
    if ABSOLUTE.contains(&l.name) {
        return;
    }
    let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
    let r = LpReference::get(l.toml);
    let mut statuses = [0usize; 4];
    // Calls in which vertex control's LP pivoted.
    let mut vertex_calls = 0usize;
    let mut check = |inst: &mut Instance,
                     eval: LpEvaluator,
                     warm: &mut LpWarm,
                     x: &[f64],
                     cold: bool,
                     what: &str| {
        if cold {
            *warm = LpWarm::default();
        }
        let c = eval(x, warm);
        let st = st_lp_eval(inst, l.name, x, cold);
        assert!(
            same_lp_bits(&c, &st),
            "{} ({what}): at x = {x:?} the ST returned {st:?}, the C {c:?}",
            l.name
        );
        // The workspaces agree too: the warm start of the next call.
        let st_warm = st_lp_warm(inst);
        assert_eq!(
            &st_warm, warm,
            "{} ({what}): at x = {x:?} the ST's workspace differs from the C's",
            l.name
        );
        statuses[st.status as usize] += 1;
        if c.vertex_pivots > 0 {
            vertex_calls += 1;
        }
        c
    };
    // The interpreter scans every row at every pivot: fewer states for large LPs.
    let count = (2_000_000 / (r.emission.n_rows * r.emission.nz)).clamp(100, 1500);
    let random: Vec<Vec<f64>> = r
        .random_states(count, 11)
        .iter()
        .map(|x| x.as_slice().to_vec())
        .collect();
    let mut others: Vec<Vec<f64>> = r
        .outside_states(12)
        .iter()
        .map(|x| x.as_slice().to_vec())
        .collect();
    others.extend(r.non_finite_states());
    let mut inst = instance(l.name, l.prefix, &text);
    let mut warm = LpWarm::default();
    for x in random.iter().chain(&others) {
        check(&mut inst, l.c_eval, &mut warm, x, true, "cold");
    }
    // Warm starts from whatever the previous state left.
    let mut inst = instance(l.name, l.prefix, &text);
    let mut warm = LpWarm::default();
    for (k, x) in random.iter().chain(&others).enumerate() {
        check(&mut inst, l.c_eval, &mut warm, x, k == 0, "warm sequence");
    }
    // Closed loops.
    let sys = &r.problem.system;
    let mut rng = SplitMix64::new(42);
    for x0 in r.ray_states(6, 7, 0.999) {
        let mut inst = instance(l.name, l.prefix, &text);
        let mut warm = LpWarm::default();
        let mut x = x0.clone();
        for step in 0..40 {
            let out = check(
                &mut inst,
                l.c_eval,
                &mut warm,
                x.as_slice(),
                step == 0,
                "closed loop",
            );
            let lambda: Vec<f64> = sys
                .model()
                .vertices()
                .iter()
                .map(|_| rng.range(0.0, 1.0))
                .collect();
            let total: f64 = lambda.iter().sum();
            let mut a = DMatrix::zeros(r.problem.nx(), r.problem.nx());
            let mut b = DMatrix::zeros(r.problem.nx(), r.problem.nu());
            for (v, li) in sys.model().vertices().iter().zip(&lambda) {
                a += &v.a * (li / total);
                b += &v.b * (li / total);
            }
            let mut next = &a * &x + &b * DVector::from_vec(out.u.clone());
            if let Some(d) = sys.model().disturbance() {
                next += d.d() * convex_combination(&r.w_vertices, &mut rng);
            }
            x = next;
        }
    }
    if let Some(capped) = l.c_capped {
        let capped_text = with_cap(&text, 1);
        let mut inst = instance(l.name, l.prefix, &capped_text);
        let mut warm = LpWarm::default();
        for (k, x) in random.iter().take(count.min(500)).enumerate() {
            check(&mut inst, capped, &mut warm, x, k % 50 == 0, "cap 1");
        }
        assert!(
            statuses[3] > 0,
            "{}: the cap-1 build never fell back",
            l.name
        );
    }
    assert!(
        statuses[..3].iter().all(|&n| n > 0),
        "{}: every status is met: {statuses:?}",
        l.name
    );
    if r.emission.vertex_outer.is_some() {
        assert!(
            vertex_calls > 0,
            "{}: vertex control's LP never pivoted",
            l.name
        );
    }
}

mod lp {
    use super::*;
    per_lp_law_tests!(st_lp_equals_c);
}

/// One call of an implicit vertex control law's function block at `x`; `cold`: reset the
/// workspace to the cold basis first. Its pivots are those of vertex control's LP (3.46),
/// the law's only LP, as in the C adaptor (whose `vertex_pivots` is 0).
fn st_vertex_eval(inst: &mut Instance, name: &str, x: &[f64], cold: bool) -> LpOutput {
    inst.set_reals("x", x).unwrap();
    inst.set_bool("cold_start", cold).unwrap();
    inst.call()
        .unwrap_or_else(|e| panic!("{name}: at x = {x:?} the ST fails: {e}"));
    LpOutput {
        status: inst.int("status").unwrap() as i32,
        u: inst.reals("u").unwrap(),
        c: inst.reals("c").unwrap()[0],
        pivots: inst.int("pivots").unwrap() as u32,
        vertex_pivots: 0,
    }
}

/// The vertex control law's workspace after a call, as the C adaptor's `LpWarm`: vertex
/// control's basis as `basis`.
fn st_vertex_warm(inst: &Instance) -> LpWarm {
    LpWarm {
        basis: inst
            .ints("vertex_basis")
            .unwrap()
            .iter()
            .map(|&v| u32::try_from(v).expect("a basis index"))
            .collect(),
        vertex_basis: Vec::new(),
    }
}

/// Every implicit vertex control law (law.kind = "vertex") of a state-space plant: its
/// ST (`runtime-st/icgen_lp_vertex_law.st` around vertex control's LP (3.46)) equals its
/// C bit for bit (status, u, the gauge c and the pivots) and leaves the same workspace,
/// one function block instance against one C workspace — from a cold start at random
/// states of C_N, states on rays just inside and just outside its boundary (where the
/// domain test's slack decides), states far outside and NaN/infinities; warm-started
/// along that sequence and along closed loops with random time-varying model
/// combinations and disturbances; and, for the laws whose C is also built with vertex
/// control's iteration cap at 1, with the same cap along a warm-started sequence and
/// from the optimal basis at -x, where warm runs fail and cold runs answer or the law
/// falls back to the safe input (status 3).
fn st_vertex_law_equals_c(l: &LpLaw) {
    use icgen::testing::SplitMix64;
    use nalgebra::{DMatrix, DVector};
    if OUTPUT_FEEDBACK.iter().any(|o| o.name == l.name) {
        // Its function block takes y, not x: `output_feedback_st_equals_c_step`.
        return;
    }
    let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
    let r = VertexReference::get(l.toml);
    let mut statuses = [0usize; 4];
    // Calls that pivoted, and calls that needed a second (cold) run.
    let mut pivoted = 0usize;
    let mut retried = 0usize;
    let mut check = |inst: &mut Instance,
                     eval: LpEvaluator,
                     warm: &mut LpWarm,
                     x: &[f64],
                     cold: bool,
                     what: &str| {
        if cold {
            *warm = LpWarm::default();
        }
        let before = warm.clone();
        let c = eval(x, warm);
        let st = st_vertex_eval(inst, l.name, x, cold);
        assert!(
            same_lp_bits(&c, &st),
            "{} ({what}): at x = {x:?} the ST returned {st:?}, the C {c:?}",
            l.name
        );
        let st_warm = st_vertex_warm(inst);
        assert_eq!(
            &st_warm, warm,
            "{} ({what}): at x = {x:?} the ST's workspace differs from the C's (before: {before:?})",
            l.name
        );
        statuses[st.status as usize] += 1;
        if c.pivots > 0 {
            pivoted += 1;
        }
        c
    };
    let random: Vec<Vec<f64>> = r
        .random_states(1500, 11)
        .iter()
        .map(|x| x.as_slice().to_vec())
        .collect();
    let mut others: Vec<Vec<f64>> = r
        .outside_states(12)
        .iter()
        .map(|x| x.as_slice().to_vec())
        .collect();
    for (k, fraction) in [1.0 - 1e-9, 1.0, 1.0 + 1e-9, 1.0 + 1e-7, 1.0 + 1e-6]
        .iter()
        .enumerate()
    {
        others.extend(
            r.ray_states(20, 100 + k as u64, *fraction)
                .iter()
                .map(|x| x.as_slice().to_vec()),
        );
    }
    others.extend(r.non_finite_states());
    let mut inst = instance(l.name, l.prefix, &text);
    let mut warm = LpWarm::default();
    for x in random.iter().chain(&others) {
        check(&mut inst, l.c_eval, &mut warm, x, true, "cold");
    }
    // Warm starts from whatever the previous state left.
    let mut inst = instance(l.name, l.prefix, &text);
    let mut warm = LpWarm::default();
    for (k, x) in random.iter().chain(&others).enumerate() {
        check(&mut inst, l.c_eval, &mut warm, x, k == 0, "warm sequence");
    }
    // Closed loops.
    let sys = &r.problem.system;
    let mut rng = SplitMix64::new(42);
    for x0 in r.ray_states(6, 7, 0.999) {
        let mut inst = instance(l.name, l.prefix, &text);
        let mut warm = LpWarm::default();
        let mut x = x0.clone();
        for step in 0..40 {
            let out = check(
                &mut inst,
                l.c_eval,
                &mut warm,
                x.as_slice(),
                step == 0,
                "closed loop",
            );
            let lambda: Vec<f64> = sys
                .model()
                .vertices()
                .iter()
                .map(|_| rng.range(0.0, 1.0))
                .collect();
            let total: f64 = lambda.iter().sum();
            let mut a = DMatrix::zeros(r.problem.nx(), r.problem.nx());
            let mut b = DMatrix::zeros(r.problem.nx(), r.problem.nu());
            for (v, li) in sys.model().vertices().iter().zip(&lambda) {
                a += &v.a * (li / total);
                b += &v.b * (li / total);
            }
            let mut next = &a * &x + &b * DVector::from_vec(out.u.clone());
            if let Some(d) = sys.model().disturbance() {
                next += d.d() * convex_combination(&r.w_vertices, &mut rng);
            }
            x = next;
        }
    }
    if let Some(capped) = l.c_capped {
        let capped_text = with_vertex_cap(&text, 1);
        let mut inst = instance(l.name, l.prefix, &capped_text);
        let mut warm = LpWarm::default();
        let mut fallbacks = 0;
        for (k, x) in random.iter().take(500).enumerate() {
            let out = check(&mut inst, capped, &mut warm, x, k % 50 == 0, "vertex cap 1");
            // A run makes at most one pivot under the cap: two are a warm run that
            // failed and a cold one after it.
            if out.status == 0 && out.pivots > 1 {
                retried += 1;
            }
            if out.status == 3 {
                fallbacks += 1;
            }
        }
        assert!(fallbacks > 0, "{}: the cap-1 build never fell back", l.name);
        // From a warm basis far from the optimum (the optimal basis at -x, from an
        // uncapped instance, as in tests/tests/implicit.rs): the warm run hits the cap
        // and the cold run answers where one pivot is enough for it.
        let mut uncapped = instance(l.name, l.prefix, &text);
        for x in &random {
            let minus: Vec<f64> = x.iter().map(|v| -v).collect();
            let mut far = LpWarm::default();
            let first = check(&mut uncapped, l.c_eval, &mut far, &minus, true, "at -x");
            if first.status != 0 {
                continue;
            }
            inst.copy_var(&uncapped, "vertex_basis").unwrap();
            let out = check(
                &mut inst,
                capped,
                &mut far,
                x,
                false,
                "vertex cap 1, from -x",
            );
            if out.status == 0 && out.pivots > 1 {
                retried += 1;
            }
        }
        assert!(
            retried > 0,
            "{}: no warm run failed before a cold one under the cap",
            l.name
        );
    }
    assert!(
        statuses[..3].iter().all(|&n| n > 0),
        "{}: every status is met: {statuses:?}",
        l.name
    );
    assert!(pivoted > 0, "{}: vertex control's LP never pivoted", l.name);
}

mod vertex_law {
    use super::*;
    per_vertex_law_tests!(st_vertex_law_equals_c);
}

/// The ST with vertex control's iteration cap set to `cap`.
fn with_vertex_cap(text: &str, cap: usize) -> String {
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("VX_ITERATION_CAP : DINT := "))
        .expect("a VX_ITERATION_CAP line");
    text.replacen(line, &format!("    VX_ITERATION_CAP : DINT := {cap};"), 1)
}

/// Vertex control's failure paths in the ST (no C is built with vertex control capped,
/// so the C's cold starts are the oracle, as in `runtime-c/test/lp_test_vertex.c`): with
/// a cap of 0 pivots for its LP, at every random domain state and state outside the
/// domain, from a cold start, where the C's vertex control needed no pivot the ST equals
/// the C bit for bit; where it needed some, the ST's vertex control fails: the LP's part
/// is as in the C, the status is 3 (1 outside the domain, or with the LP's own fallback
/// 3) with c* = 1, the vertex basis is reset to the cold basis, and when the outer
/// controller alone cannot be evaluated either the input is the safe input.
#[test]
fn st_vertex_control_failure_paths() {
    let mut checked = 0;
    for l in LP_LAWS {
        if ABSOLUTE.contains(&l.name) {
            // Its function block takes x_abs (`st_in_absolute_signals_equals_the_c`).
            continue;
        }
        let r = LpReference::get(l.toml);
        let Some(v) = &r.emission.vertex_outer else {
            continue;
        };
        let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
        let mut inst = instance(l.name, l.prefix, &with_vertex_cap(&text, 0));
        let cold: Vec<u32> = v.cold_basis.iter().map(|&b| b as u32).collect();
        let mut states: Vec<Vec<f64>> = r
            .random_states(300, 13)
            .iter()
            .chain(&r.outside_states(12))
            .map(|x| x.as_slice().to_vec())
            .collect();
        states.extend(r.non_finite_states());
        let (mut same, mut failed) = (0, 0);
        for x in &states {
            let mut warm = LpWarm::default();
            let c = (l.c_eval)(x, &mut warm);
            let st = st_lp_eval(&mut inst, l.name, x, true);
            let st_warm = st_lp_warm(&inst);
            let what = format!("{}, vertex cap 0, at x = {x:?}: ST {st:?}, C {c:?}", l.name);
            if c.vertex_pivots == 0 {
                assert!(same_lp_bits(&c, &st), "{what}");
                assert_eq!(st_warm, warm, "{what}");
                same += 1;
                continue;
            }
            failed += 1;
            assert_eq!(st.vertex_pivots, 0, "{what}");
            assert_eq!(st.pivots, c.pivots, "{what}");
            assert_eq!(st_warm.basis, warm.basis, "{what}");
            assert_eq!(st_warm.vertex_basis, cold, "{what}");
            assert_eq!(st.c, 1.0, "{what}");
            let expected_status = if c.status == 0 { 3 } else { c.status };
            assert_eq!(st.status, expected_status, "{what}");
            if c.status != 0 {
                // The outer controller alone from the cold basis needed pivots in the C.
                assert_eq!(st.u, r.emission.safe_input, "{what}");
            }
        }
        assert!(
            same > 0 && failed > 0,
            "{}: {same} equal, {failed} failed",
            l.name
        );
        checked += 1;
    }
    assert!(checked >= 3, "only {checked} laws with vertex control");
}

/// One call of an implicit QP law's function block at `x`; `cold`: reset the workspace
/// first (`<prefix>_workspace_init` in C).
fn st_qp_eval(inst: &mut Instance, name: &str, x: &[f64], cold: bool) -> QpOutput {
    inst.set_reals("x", x).unwrap();
    inst.set_bool("cold_start", cold).unwrap();
    inst.call()
        .unwrap_or_else(|e| panic!("{name}: at x = {x:?} the ST fails: {e}"));
    QpOutput {
        status: inst.int("status").unwrap() as i32,
        u: inst.reals("u").unwrap(),
        iterations: u32::try_from(inst.int("iterations").unwrap()).expect("a count"),
    }
}

fn same_qp_bits(a: &QpOutput, b: &QpOutput) -> bool {
    a.status == b.status
        && a.iterations == b.iterations
        && a.u.len() == b.u.len()
        && a.u
            .iter()
            .zip(&b.u)
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The successor of x under u: MPC the nominal model it predicts with (the first model
/// vertex, no disturbance); interpolation a random combination of the model vertices
/// and of W's vertices.
fn qp_successor(
    r: &QpReference,
    x: &nalgebra::DVector<f64>,
    u: &[f64],
    rng: &mut icgen::testing::SplitMix64,
) -> nalgebra::DVector<f64> {
    use nalgebra::{DMatrix, DVector};
    let p = &r.problem;
    let sys = &p.system;
    let u = DVector::from_column_slice(u);
    if r.is_mpc() {
        let v = &sys.model().vertices()[0];
        return &v.a * x + &v.b * &u;
    }
    let lambda: Vec<f64> = sys
        .model()
        .vertices()
        .iter()
        .map(|_| rng.range(0.0, 1.0))
        .collect();
    let total: f64 = lambda.iter().sum();
    let mut a = DMatrix::zeros(p.nx(), p.nx());
    let mut b = DMatrix::zeros(p.nx(), p.nu());
    for (v, li) in sys.model().vertices().iter().zip(&lambda) {
        a += &v.a * (li / total);
        b += &v.b * (li / total);
    }
    let mut next = &a * x + &b * &u;
    if let Some(d) = sys.model().disturbance() {
        next += d.d() * convex_combination(&r.w_vertices, rng);
    }
    next
}

/// Every implicit QP law (MPC and interpolation via QP) of a state-space plant: its ST
/// equals its C bit for bit (status, u and the working-set changes of the call), one
/// function block instance against one C workspace:
/// - cold starts (`cold_start := TRUE` on every call, a fresh C workspace) at random
///   domain states, states outside the domain (for an MPC also states of X where its QP
///   is infeasible: status 1 from the solver's proof) and NaN/infinities; the same
///   status and u as the C with a null workspace;
/// - warm starts along that sequence, from whatever the previous state left;
/// - closed loops from random domain states (MPC: the nominal model; interpolation:
///   random time-varying model combinations and disturbances), warm-started;
/// - for the laws whose C is also built with an iteration cap of 1: the ST with the
///   same cap, from cold starts and along warm-started closed loops, where the solver
///   falls back (status 3 from a point checked feasible: an MPC's kept shifted
///   sequence, an interpolation's controller alone; or status 4).
fn st_qp_equals_c(l: &QpLaw) {
    use icgen::testing::SplitMix64;
    if OUTPUT_FEEDBACK.iter().any(|o| o.name == l.name) {
        // Its function block takes y, not x: `output_feedback_st_equals_c_step`.
        return;
    }
    let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
    let r = QpReference::get(l.toml);
    let statuses = std::cell::RefCell::new([0usize; 5]);
    let check = |inst: &mut Instance,
                 eval: QpEvaluator,
                 warm: &mut QpWarm,
                 x: &[f64],
                 cold: bool,
                 what: &str| {
        if cold {
            *warm = QpWarm::default();
        }
        let c = eval(x, warm);
        let st = st_qp_eval(inst, l.name, x, cold);
        assert!(
            same_qp_bits(&c, &st),
            "{} ({what}): at x = {x:?} the ST returned {st:?}, the C {c:?}",
            l.name
        );
        statuses.borrow_mut()[st.status as usize] += 1;
        c
    };
    // The interpreter is slow: fewer states for large QPs.
    let (n_rows, nz) = (r.emission.n_rows, r.emission.nz);
    let count = (3_000_000 / (n_rows * nz + 10 * nz * nz)).clamp(100, 1000);
    let random: Vec<Vec<f64>> = r
        .random_states(count, 0x57)
        .iter()
        .map(|x| x.as_slice().to_vec())
        .collect();
    let mut others: Vec<Vec<f64>> = r
        .outside_states(12)
        .iter()
        .take(40)
        .map(|x| x.as_slice().to_vec())
        .collect();
    if r.is_mpc() {
        // States of X outside the feasible set of the horizon.
        let infeasible: Vec<Vec<f64>> = icgen::control::ray_samples(&r.domain_n, 400, 5)
            .iter()
            .map(|xn| r.user_state(xn))
            .filter(|x| r.implicit(x, &[]).is_err())
            .take(20)
            .map(|x| x.as_slice().to_vec())
            .collect();
        others.extend(infeasible);
    }
    others.extend(r.non_finite_states());
    let mut inst = instance(l.name, l.prefix, &text);
    let mut warm = QpWarm::default();
    for x in random.iter().chain(&others) {
        let c = check(&mut inst, l.c_eval, &mut warm, x, true, "cold");
        let null = (l.c_null)(x);
        assert_eq!(
            (null.status, &null.u),
            (c.status, &c.u),
            "{}: the C with a null workspace at x = {x:?}",
            l.name
        );
    }
    // Warm starts from whatever the previous state left.
    let mut inst = instance(l.name, l.prefix, &text);
    let mut warm = QpWarm::default();
    for (k, x) in random.iter().chain(&others).enumerate() {
        check(&mut inst, l.c_eval, &mut warm, x, k == 0, "warm sequence");
    }
    // Closed loops.
    let mut rng = SplitMix64::new(42);
    for x0 in r.random_states(6, 7) {
        let mut inst = instance(l.name, l.prefix, &text);
        let mut warm = QpWarm::default();
        let mut x = x0.clone();
        for step in 0..30 {
            let out = check(
                &mut inst,
                l.c_eval,
                &mut warm,
                x.as_slice(),
                step == 0,
                "closed loop",
            );
            if out.status == 1 {
                // An MPC without terminal ingredients left its feasible set.
                break;
            }
            x = qp_successor(r, &x, &out.u, &mut rng);
        }
    }
    let met = *statuses.borrow();
    assert!(
        met[..3].iter().all(|&n| n > 0),
        "{}: statuses 0, 1 and 2 are met: {met:?}",
        l.name
    );
    if let Some(capped) = l.c_capped {
        let capped_text = with_cap(&text, 1);
        let before = met;
        let mut inst = instance(l.name, l.prefix, &capped_text);
        let mut warm = QpWarm::default();
        for x in random.iter().take(300) {
            check(&mut inst, capped, &mut warm, x, true, "cap 1, cold");
        }
        // Closed loops whose first step is taken by the uncapped law, whose workspace
        // (the MPC's shifted sequence included) the capped one continues from, as in
        // tests/tests/implicit_qp.rs.
        for x0 in r.random_states(8, 9) {
            let mut first = instance(l.name, l.prefix, &text);
            let mut warm = QpWarm::default();
            let out = check(
                &mut first,
                l.c_eval,
                &mut warm,
                x0.as_slice(),
                true,
                "closed loop, uncapped first step",
            );
            let mut inst = instance(l.name, l.prefix, &capped_text);
            for name in ["active", "n_active", "candidate", "candidate_valid"] {
                inst.copy_var(&first, name).unwrap();
            }
            let mut x = qp_successor(r, &x0, &out.u, &mut rng);
            for _ in 0..30 {
                let out = check(
                    &mut inst,
                    capped,
                    &mut warm,
                    x.as_slice(),
                    false,
                    "cap 1, closed loop",
                );
                if out.status == 1 {
                    break;
                }
                x = qp_successor(r, &x, &out.u, &mut rng);
            }
        }
        let after = *statuses.borrow();
        let fallbacks = after[3] - before[3] + after[4] - before[4];
        assert!(fallbacks > 0, "{}: the cap-1 build never fell back", l.name);
        if r.is_mpc() {
            assert!(
                after[3] > before[3],
                "{}: no fallback to the kept sequence: {after:?}",
                l.name
            );
        }
    }
}

mod qp {
    use super::*;
    per_qp_law_tests!(st_qp_equals_c);
}

/// One call of an interpolation over ellipsoids' function block at `x`.
fn st_el_eval(inst: &mut Instance, name: &str, x: &[f64]) -> EllipsoidOutput {
    inst.set_reals("x", x).unwrap();
    inst.call()
        .unwrap_or_else(|e| panic!("{name}: at x = {x:?} the ST fails: {e}"));
    EllipsoidOutput {
        status: inst.int("status").unwrap() as i32,
        u: inst.reals("u").unwrap(),
        lambda: inst.reals("lambda").unwrap(),
        steps: u32::try_from(inst.int("steps").unwrap()).expect("a count"),
    }
}

fn same_el_bits(a: &EllipsoidOutput, b: &EllipsoidOutput) -> bool {
    let bits = |p: &[f64], q: &[f64]| {
        p.len() == q.len() && p.iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits())
    };
    a.status == b.status && a.steps == b.steps && bits(&a.u, &b.u) && bits(&a.lambda, &b.lambda)
}

/// The ST with its Newton step cap set to `cap` (the C's `ICGEN_EL_MAX_STEPS` override
/// of the capped builds).
fn with_el_cap(text: &str, cap: usize) -> String {
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("MAX_STEPS : DINT := "))
        .expect("a MAX_STEPS line");
    text.replacen(line, &format!("    MAX_STEPS : DINT := {cap};"), 1)
}

/// What the ellipsoid tests sample with: the Cholesky factors L_i of P_i (user units,
/// L_i z for |z| = 1 on the boundary of E(P_i)), the shapes, the model vertices.
struct ElSampler {
    factors: Vec<nalgebra::DMatrix<f64>>,
    shapes: Vec<nalgebra::DMatrix<f64>>,
    vertices: Vec<(nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>)>,
}

fn el_sampler(toml: &str) -> ElSampler {
    use icgen::sets::{ProblemSets, Silent};
    let p = icgen::spec::load_problem(std::path::Path::new(toml)).unwrap();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let l = icgen::control::ProblemLaw::compute(&p, &sets).unwrap();
    let law = l.ellipsoid_interpolation.expect("an ellipsoid law");
    let shapes: Vec<nalgebra::DMatrix<f64>> = law.hull().shapes().to_vec();
    ElSampler {
        factors: shapes
            .iter()
            .map(|p| p.clone().cholesky().unwrap().l())
            .collect(),
        shapes,
        vertices: p
            .system
            .model()
            .vertices()
            .iter()
            .map(|v| (v.a.clone(), v.b.clone()))
            .collect(),
    }
}

/// Every interpolation over ellipsoids (Ex. 4.6: three controllers, the barrier method;
/// Ex. 5.6 and the truck in 6-D: two, the scalar method): its ST
/// (`runtime-st/icgen_ellipsoid.st`, `runtime-c/icgen_ellipsoid.c` step by step)
/// equals its C (`<prefix>_eval_detail`) bit
/// for bit — status, u, λ_1 … λ_s and the Newton steps — with one instance kept across
/// all calls: at 400 random hull states (convex combinations of boundary points of the
/// ellipsoids, pulled in by 0.999, as tests/tests/ellipsoid.rs samples them), 200 states
/// inside E(P_1), 300 states outside the hull (k h(c) c, k from 1.001 to 1e3, h the
/// hull's support function), NaN and infinities in each coordinate, extreme and signed
/// zero states, and 5 closed loops of 80 steps from the book's x(0) (the truck: 400 steps
/// from 0.99 of the largest multiple of Sect. 7.1's x(0) in the hull; every step a random
/// point of the model polytope, driven by the C's u); and with a cap of one Newton step
/// against the C built with that cap, where the fallbacks (statuses 3 and 4) answer.
fn st_ellipsoid_equals_c(l: &EllipsoidLaw) {
    use icgen::testing::SplitMix64;
    use nalgebra::DVector;
    if OUTPUT_FEEDBACK.iter().any(|o| o.name == l.name) {
        // Its function block takes y, not x: `output_feedback_st_equals_c_step`.
        return;
    }
    let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
    let r = el_sampler(l.toml);
    let nx = l.nx;
    let statuses = std::cell::RefCell::new([0usize; 5]);
    let check = |inst: &mut Instance, capped: bool, x: &[f64], what: &str| {
        let c = if capped {
            (l.c_capped)(x)
        } else {
            (l.c_eval)(x)
        };
        let st = st_el_eval(inst, l.name, x);
        assert!(
            same_el_bits(&c, &st),
            "{} ({what}): at x = {x:?} the ST returned {st:?}, the C {c:?}",
            l.name
        );
        statuses.borrow_mut()[st.status as usize] += 1;
        c
    };
    let mut rng = SplitMix64::new(0x5eed_e115);
    let hull_point = |rng: &mut SplitMix64| {
        let w: Vec<f64> = r
            .factors
            .iter()
            .map(|_| -rng.uniform().max(1e-300).ln())
            .collect();
        let total: f64 = w.iter().sum();
        let mut x = DVector::zeros(nx);
        for (f, wi) in r.factors.iter().zip(&w) {
            x += f * rng.unit_vector(nx) * (wi / total);
        }
        (x * 0.999).as_slice().to_vec()
    };
    let mut hull: Vec<Vec<f64>> = (0..400).map(|_| hull_point(&mut rng)).collect();
    let inside: Vec<Vec<f64>> = (0..200)
        .map(|_| {
            let x = &r.factors[0] * rng.unit_vector(nx) * rng.range(0.0, 0.99);
            x.as_slice().to_vec()
        })
        .collect();
    let outside: Vec<Vec<f64>> = (0..300)
        .map(|i| {
            let k = [1.001, 1.01, 1.2, 3.0, 1e3][i % 5];
            let c = rng.unit_vector(nx);
            let h = r
                .shapes
                .iter()
                .map(|p| c.dot(&(p * &c)).sqrt())
                .fold(0.0, f64::max);
            (c * (h * k)).as_slice().to_vec()
        })
        .collect();
    let mut odd: Vec<Vec<f64>> = Vec::new();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..nx {
            let mut x = vec![0.0; nx];
            x[i] = bad;
            odd.push(x);
        }
    }
    for v in [1e300, -1e300, f64::MAX, 1e-310, -0.0, 0.0] {
        odd.push(vec![v; nx]);
        let mut one = vec![0.0; nx];
        one[nx - 1] = v;
        odd.push(one);
    }
    let mut inst = instance(l.name, l.prefix, &text);
    for (what, points) in [
        ("hull", &hull),
        ("inside E(P_1)", &inside),
        ("outside", &outside),
        ("non-finite and extreme", &odd),
    ] {
        for x in points {
            check(&mut inst, false, x, what);
        }
    }
    let met = *statuses.borrow();
    assert!(
        met[..3].iter().all(|&n| n > 0),
        "{}: statuses 0, 1 and 2 are met: {met:?}",
        l.name
    );
    // Closed loops from the book's x(0), the plant a random point of the model polytope.
    let (x0, steps) = match l.name {
        "ex4_6" => (vec![-0.64, -2.8], 80),
        "ex5_6" => (vec![-2.96, -8.08], 80),
        // Sect. 7.1's x(0) lies outside the hull: 0.99 of its largest multiple that the
        // C decomposes (bisection on its status), as tests/tests/ellipsoid.rs starts.
        "truck_ellipsoids" => {
            let book = [-185.6830, 9.1019, 1.1120, 8.0000, -1.1019, -4.9729];
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                let x: Vec<f64> = book.iter().map(|v| v * mid).collect();
                if (l.c_eval)(&x).status == 0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            assert!(lo > 0.05 && lo < 1.0, "truck: the hull holds {lo} x(0)");
            (book.iter().map(|v| v * 0.99 * lo).collect(), 400)
        }
        other => panic!("no book start for {other}"),
    };
    for run in 0..5 {
        let mut x = DVector::from_column_slice(&x0);
        for k in 0..steps {
            let out = check(
                &mut inst,
                false,
                x.as_slice(),
                &format!("closed loop {run}, step {k}"),
            );
            assert_eq!(out.status, 0, "{}: closed loop {run}, step {k}", l.name);
            let theta: Vec<f64> = r.vertices.iter().map(|_| rng.uniform()).collect();
            let total: f64 = theta.iter().sum();
            let u = DVector::from_vec(out.u.clone());
            let mut next = DVector::zeros(nx);
            for ((a, b), t) in r.vertices.iter().zip(&theta) {
                next += (a * &x + b * &u) * (t / total);
            }
            x = next;
        }
    }
    // With a cap of one Newton step: the fallbacks.
    let before = *statuses.borrow();
    let mut inst = instance(l.name, l.prefix, &with_el_cap(&text, 1));
    hull.truncate(300);
    for x in hull.iter().chain(&outside).chain(&odd) {
        check(&mut inst, true, x, "cap 1");
    }
    let after = *statuses.borrow();
    assert!(
        after[3] > before[3] && after[4] > before[4],
        "{}: the cap-1 build meets statuses 3 and 4: {after:?}",
        l.name
    );
}

mod ellipsoid {
    use super::*;

    #[test]
    fn ex4_6() {
        st_ellipsoid_equals_c(icgen_equivalence::ellipsoid_law("ex4_6"));
    }

    #[test]
    fn ex5_6() {
        st_ellipsoid_equals_c(icgen_equivalence::ellipsoid_law("ex5_6"));
    }

    #[test]
    fn truck_ellipsoids() {
        st_ellipsoid_equals_c(icgen_equivalence::ellipsoid_law("truck_ellipsoids"));
    }
}

/// The safe out-of-domain policy, which neither example uses (both keep the default
/// "clamp"): Ex. 4.6 with `codegen.out_of_domain = "safe"` and a non-zero safe input,
/// emitted as ST in this process. Where the C of the clamp policy answers with status 0
/// or 2 (hull states, inside E(P_1), NaN) the policy plays no part and the ST equals it
/// bit for bit, the safe input of status 2 aside; beyond the hull (status 1) and where
/// the one-step cap finds x in no E(P_j) (status 4) it returns the safe input with
/// λ = 0, with the C's status and steps.
#[test]
fn st_ellipsoid_safe_policy() {
    use icgen::testing::SplitMix64;
    let l = icgen_equivalence::ellipsoid_law("ex4_6");
    let text = std::fs::read_to_string(l.toml).unwrap().replace(
        "[codegen]\n",
        "[codegen]\nout_of_domain = \"safe\"\nsafe_input = [0.25]\n",
    );
    assert!(
        text.contains("out_of_domain = \"safe\""),
        "no [codegen] table"
    );
    let dir = std::env::temp_dir().join(format!("icgen-st-ellipsoid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("ex4_6_safe.toml");
    std::fs::write(&toml, &text).unwrap();
    let p = icgen::spec::load_problem(&toml).unwrap();
    let sets = icgen::sets::ProblemSets::compute(&p, &icgen::sets::Silent).unwrap();
    let law = icgen::control::ProblemLaw::compute(&p, &sets).unwrap();
    let g = icgen::codegen::generate_implicit(
        &p,
        text.as_bytes(),
        &law,
        &sets,
        icgen::codegen::Target::St,
    )
    .unwrap();
    let st = &g.files[0].contents;
    assert!(st.contains("OUT_OF_DOMAIN_SAFE : BOOL := TRUE;"));
    let r = el_sampler(l.toml);
    let mut rng = SplitMix64::new(0x5afe);
    let mut points: Vec<Vec<f64>> = Vec::new();
    for i in 0..200 {
        let c = rng.unit_vector(l.nx);
        let h = r
            .shapes
            .iter()
            .map(|p| c.dot(&(p * &c)).sqrt())
            .fold(0.0, f64::max);
        let k = [0.3, 0.9, 0.999, 1.01, 3.0][i % 5];
        points.push((c * (h * k)).as_slice().to_vec());
    }
    points.push(vec![f64::NAN; l.nx]);
    for (capped, text) in [(false, st.clone()), (true, with_el_cap(st, 1))] {
        let mut inst = instance(l.name, l.prefix, &text);
        let mut met = [0usize; 5];
        for x in &points {
            let c = if capped {
                (l.c_capped)(x)
            } else {
                (l.c_eval)(x)
            };
            let out = st_el_eval(&mut inst, l.name, x);
            met[out.status as usize] += 1;
            assert_eq!((out.status, out.steps), (c.status, c.steps), "at {x:?}");
            match c.status {
                1 | 2 | 4 => {
                    assert_eq!(out.u, [0.25], "at {x:?}");
                    assert!(out.lambda.iter().all(|v| *v == 0.0), "at {x:?}: {out:?}");
                }
                _ => assert!(same_el_bits(&c, &out), "at {x:?}: ST {out:?}, C {c:?}"),
            }
        }
        assert!(met[0] > 0 && met[1] > 0 && met[2] > 0, "{met:?}");
        if capped {
            assert!(met[4] > 0, "cap 1: {met:?}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The function blocks of `examples/two_tanks.toml` (explicit) and its implicit variant
/// in absolute signals: at a grid of absolute states over and beyond X (the operating
/// point, NaN and infinities included) status and u equal the C's
/// `<prefix>_eval_absolute` bit for bit, the implicit one warm-started along the same
/// sequence as the C's workspace.
#[test]
fn st_in_absolute_signals_equals_the_c() {
    use icgen_equivalence::bindings;
    let mut states: Vec<[f64; 2]> = Vec::new();
    for i in 0..=40 {
        for j in 0..=40 {
            states.push([-0.5 + 3.0 * i as f64 / 40.0, -0.5 + 3.0 * j as f64 / 40.0]);
        }
    }
    states.extend([[1.0, 0.5], [f64::NAN, 0.5], [1.0, f64::INFINITY]]);
    let law = LAWS.iter().find(|l| l.name == "two_tanks").unwrap();
    let mut inst = instance(law.name, law.prefix, &st_source(law).unwrap());
    let mut statuses = [0usize; 3];
    for x in &states {
        inst.set_reals("x_abs", x).unwrap();
        inst.call().unwrap();
        let (st_status, st_u) = (inst.int("status").unwrap() as i32, inst.reals("u").unwrap());
        let mut u = [0.0f64; 1];
        // SAFETY: arrays of the emitted NX and NU entries.
        let status = unsafe { bindings::two_tanks_eval_absolute(x.as_ptr(), u.as_mut_ptr()) };
        assert_eq!(
            (st_status, st_u[0].to_bits()),
            (status, u[0].to_bits()),
            "two_tanks at {x:?}"
        );
        statuses[status as usize] += 1;
    }
    assert!(statuses.iter().all(|&n| n > 0), "statuses {statuses:?}");

    let l = LP_LAWS
        .iter()
        .find(|l| l.name == "two_tanks_implicit")
        .unwrap();
    let text = std::fs::read_to_string(st_path(l.dir, l.prefix)).unwrap();
    let mut inst = instance(l.name, l.prefix, &text);
    let mut ws = bindings::two_tanks_implicit_workspace::default();
    // SAFETY: an owned workspace.
    unsafe { bindings::two_tanks_implicit_workspace_init(&mut ws) };
    for (k, x) in states.iter().enumerate() {
        // Cold at the first state (the C's fresh workspace), warm after it.
        inst.set_reals("x_abs", x).unwrap();
        inst.set_bool("cold_start", k == 0).unwrap();
        inst.call().unwrap();
        let (st_status, st_u) = (inst.int("status").unwrap() as i32, inst.reals("u").unwrap());
        let mut u = [0.0f64; 1];
        // SAFETY: as above; the workspace is initialised.
        let status = unsafe {
            bindings::two_tanks_implicit_eval_absolute(x.as_ptr(), u.as_mut_ptr(), &mut ws)
        };
        assert_eq!(
            (st_status, st_u[0].to_bits()),
            (status, u[0].to_bits()),
            "two_tanks_implicit at {x:?} (call {k})"
        );
    }
}
