//! The `[[ellipsoid]]` designs of law.toml through the Problem → ProblemSets path and the
//! CLI: the book's Examples 2.4 and 2.5 (examples/ex2_4.toml, ex2_5.toml) to the digits
//! that `tests/ellipsoids.rs` asserts for the library functions, the trace weight and
//! the contraction rate, given P, `sets.designs` in the JSON and the ellipses in the SVG.

use std::process::Command;

use icgen::sets::ellipsoid::{
    invariant_ellipsoid, saturated_ellipsoid, saturated_gain, saturated_gain_margin,
};
use icgen::sets::{design_ellipsoids, DesignedEllipsoid, ProblemSets, Silent};
use icgen::spec::{parse_problem, EllipsoidDesignKind};
use icgen::testing::example;
use nalgebra::{dmatrix, DMatrix};

fn load(name: &str) -> icgen::Problem {
    icgen::spec::load_problem(&example(name)).unwrap()
}

fn designs_of(name: &str) -> (icgen::Problem, Vec<DesignedEllipsoid>) {
    let p = load(name);
    let s = ProblemSets::compute(&p, &Silent).unwrap();
    (p, s.designs)
}

/// Every entry of `got` rounds to the printed `book` value (4 decimals).
fn assert_digits(name: &str, got: &DMatrix<f64>, book: &DMatrix<f64>) {
    assert_eq!(got.shape(), book.shape(), "{name}: shape");
    for (g, b) in got.iter().zip(book.iter()) {
        assert!(
            (g - b).abs() <= 0.5e-4 + 1e-9,
            "{name}: got\n{got}\nbook\n{book}"
        );
    }
}

fn assert_close(name: &str, got: &DMatrix<f64>, book: &DMatrix<f64>, tol: f64) {
    assert_eq!(got.shape(), book.shape(), "{name}: shape");
    let d = (got - book).amax();
    assert!(d <= tol, "{name}: off by {d}: got\n{got}\nbook\n{book}");
}

/// As in tests/ellipsoids.rs: on Ex. 2.4 the trace optimum is nearly flat (the book's
/// point has the same trace to 1e-5, and relaxing the trace by 1e-7 relative moves P_12
/// by about 1e-3), so the printed entries of P and Y are compared to 5e-3, the traces
/// to 1e-4 and H to all 4 digits.
const FLAT_OPTIMUM_TOL: f64 = 5e-3;

/// The LMI margin is an absolute eigenvalue in law.toml's units; the designs are solved
/// in the normalised units of the sets, where reduced-accuracy answers are accepted to
/// `LMI_ACCEPT_REL` = 1e-7 relative. So the margin in the file's units is asserted
/// relative to the size of P.
fn assert_margin(d: &DesignedEllipsoid) {
    let scale = d.p.amax().max(1.0);
    assert!(
        d.margin >= -1e-7 * scale,
        "{}: LMI margin {} (P up to {scale})",
        d.key,
        d.margin
    );
}

#[test]
fn ex2_4_saturated_2_55_and_contractive_2_30_from_law_toml() {
    let (p, d) = designs_of("ex2_4.toml");
    assert_eq!(d.len(), 2);
    let k = dmatrix![-1.8112, -0.8092];

    let s = &d[0];
    assert_eq!(s.key, "ellipsoid[1]");
    assert_eq!(s.kind, EllipsoidDesignKind::Saturated);
    let book_p = dmatrix![5.0494, -8.9640; -8.9640, 28.4285];
    assert!((s.trace - book_p.trace()).abs() < 1e-4, "trace {}", s.trace);
    assert_close("P", &s.p, &book_p, FLAT_OPTIMUM_TOL);
    assert_close("Y", &s.y, &dmatrix![0.4365, -4.2452], FLAT_OPTIMUM_TOL);
    assert_digits(
        "H",
        s.auxiliary_gain.as_ref().unwrap(),
        &dmatrix![-0.4058, -0.2773],
    );
    assert_eq!(s.gain, k);
    assert!(s.gain_given && !s.given && s.tie_break);
    assert!(s.contraction <= 1.0 + 1e-5, "factor {}", s.contraction);
    assert_margin(s);
    // Solved in the normalised units of the sets with law.toml's objective: the same
    // design as the library function in the file's units.
    let lib = saturated_ellipsoid(&p.system, &k, &p.tol).unwrap();
    assert_close("P against the file-unit design", &s.p, &lib.p, 1e-3);
    assert!((s.trace - lib.trace).abs() < 1e-5);

    let c = &d[1];
    assert_eq!(c.kind, EllipsoidDesignKind::Contractive);
    let book_p1 = dmatrix![1.1490, -3.1747; -3.1747, 9.9824];
    assert!(
        (c.trace - book_p1.trace()).abs() < 1e-4,
        "trace {}",
        c.trace
    );
    assert_close("P_1", &c.p, &book_p1, FLAT_OPTIMUM_TOL);
    assert_close("Y = K P", &c.y, &(&k * &c.p), 1e-12);
    assert!(c.contraction < 1.0, "factor {}", c.contraction);
    assert_margin(c);
    assert!((c.log_det - c.p.determinant().ln()).abs() < 1e-9);
}

/// Largest g for which K satisfies (2.57), by bisection on the LMI margin.
fn max_g(
    model: &icgen::model::PolytopicModel,
    p: &DMatrix<f64>,
    h: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> f64 {
    let (mut lo, mut hi) = (-1.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if saturated_gain_margin(model, p, h, k, mid).unwrap() >= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[test]
fn ex2_5_invariant_2_29_and_saturated_gain_2_58_from_law_toml() {
    let (p, d) = designs_of("ex2_5.toml");
    assert_eq!(d.len(), 2);

    let s1 = &d[0];
    assert_eq!(s1.kind, EllipsoidDesignKind::Invariant);
    // Trace 200 with P_12 anywhere in about [-98.9, -20.5]: the log-det tie-break picks
    // the end nearest 0, as the library test asserts.
    assert!((s1.trace - 200.0).abs() < 1e-4, "trace {}", s1.trace);
    assert!((s1.p[(0, 1)] + 20.5).abs() < 0.1, "P_12 = {}", s1.p[(0, 1)]);
    assert!(!s1.gain_given && s1.tie_break);
    assert_margin(s1);
    let lib = invariant_ellipsoid(&p.system, None, false, &p.tol).unwrap();
    assert_close("P against the file-unit design", &s1.p, &lib.p, 0.05);

    // Stage 2 from the book's stage 1 as printed (P, H): the optimal g; the book's K
    // reaches it to 1e-3 (the maximiser is not unique).
    let s2 = &d[1];
    assert_eq!(s2.kind, EllipsoidDesignKind::SaturatedGain);
    let book_p = dmatrix![100.0, -43.1051; -43.1051, 100.0];
    let h = dmatrix![-0.0783, -0.0989];
    assert_eq!(s2.p, book_p);
    assert_eq!(s2.auxiliary_gain.as_ref(), Some(&h));
    assert!(s2.given && !s2.gain_given);
    let g = s2.g.unwrap();
    let lib = saturated_gain(p.system.model(), &book_p, &h, &p.tol).unwrap();
    assert!((g - lib.g).abs() < 1e-6, "g {g} vs library {}", lib.g);
    let book_k = dmatrix![-0.3342, -0.7629];
    let g_book = max_g(p.system.model(), &book_p, &h, &book_k);
    assert!(g > 0.0);
    assert!(g_book <= g + 1e-6, "the book's K beats the optimum");
    assert!(g_book >= g - 1e-3, "book g {g_book} vs optimum {g}");
    assert!(s2.contraction < 1.0, "factor {}", s2.contraction);
    assert_margin(s2);
}

/// The Ex. 2.4 plant with `tables` appended.
fn ex2_4_with(tables: &str) -> icgen::Problem {
    let text = std::fs::read_to_string(example("ex2_4.toml")).unwrap();
    let cut = text.find("[[ellipsoid]]").unwrap();
    let cut = text[..cut].rfind("\n#").unwrap_or(cut);
    parse_problem(&format!("{}\n{tables}", &text[..cut])).unwrap()
}

fn designs(p: &icgen::Problem) -> Vec<DesignedEllipsoid> {
    design_ellipsoids(p, &p.scaling).unwrap()
}

#[test]
fn trace_weight_and_contraction_rate_change_the_optimum() {
    let p = ex2_4_with(
        r#"
[[ellipsoid]]
design = "invariant"
[[ellipsoid]]
design = "invariant"
trace_weight = [1.0, 10.0]
[[ellipsoid]]
design = "contractive"
gain = [[-1.8112, -0.8092]]
[[ellipsoid]]
design = "contractive"
gain = [[-1.8112, -0.8092]]
contraction_rate = 0.98
"#,
    );
    let d = designs(&p);
    let w = |d: &DesignedEllipsoid| d.p[(0, 0)] + 10.0 * d.p[(1, 1)];
    // Each design is optimal for its own objective.
    assert!((d[1].objective - w(&d[1])).abs() < 1e-9);
    assert!(d[1].objective >= w(&d[0]) - 1e-6 * d[1].objective);
    assert!(d[0].trace >= d[1].trace - 1e-6 * d[0].trace);
    assert!(d[1].p[(1, 1)] > d[0].p[(1, 1)], "the weight favours x2");
    // The rate is met, and costs trace.
    assert_eq!(d[3].rate, 0.98);
    assert!(
        d[3].contraction <= 0.98 * (1.0 + 1e-5),
        "{}",
        d[3].contraction
    );
    assert!(d[3].trace < d[2].trace);
    for x in &d {
        assert_margin(x);
    }
}

#[test]
fn given_ellipsoids_are_checked_and_completed() {
    let p = ex2_4_with(
        r#"
[[ellipsoid]]
design = "invariant"
gain = [[-0.0783, -0.0989]]
P = [[100.0, -43.1051], [-43.1051, 100.0]]
[[ellipsoid]]
design = "saturated"
gain = [[-1.8112, -0.8092]]
P = [[1.0948, -3.0414], [-3.0414, 9.6571]]
"#,
    );
    let d = designs(&p);
    assert!(d[0].given && !d[0].tie_break);
    // Ex. 2.5's printed stage 1 (u = H x with H = Y P⁻¹) is invariant to its rounding.
    assert_eq!(d[0].p, dmatrix![100.0, -43.1051; -43.1051, 100.0]);
    assert!(d[0].contraction <= 1.0 + 1e-5);
    // A given P of sat(K x) (the (2.30) design of K at the rate 0.98, rounded to 4
    // decimals) gets the auxiliary gain H that contracts it the most: H = K contracts
    // it by 0.98, so the best H does at least as well.
    assert!(d[1].given);
    let h = d[1].auxiliary_gain.as_ref().unwrap();
    assert_close("Y = H P", &d[1].y, &(h * &d[1].p), 1e-12);
    assert!(d[1].contraction <= 0.98 + 1e-3, "{}", d[1].contraction);
}

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
}

fn run_ok(args: &[&str]) -> String {
    let out = icgen().args(args).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "icgen {args:?}\nstderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn sets_reports_the_designs_as_text_json_and_svg() {
    let law = example("ex2_4.toml");
    let law = law.to_str().unwrap();
    let text = run_ok(&["sets", law, "--vertices", "never"]);
    for part in [
        "ellipsoid designs ([[ellipsoid]])",
        "ellipsoid[1] (design = \"saturated\", LMI (2.55))",
        "H = [-0.4058 -0.2773]",
        "K = [-1.8112 -0.8092] (given)",
        "trace P = 33.4779",
        "ellipsoid[2] (design = \"contractive\", LMI (2.30))",
        "trace P = 11.1314",
        "LMI check margin",
    ] {
        assert!(text.contains(part), "no {part:?} in\n{text}");
    }

    let json = run_ok(&["sets", law, "--json", "-", "--vertices", "never"]);
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    let list = doc["sets"]["designs"].as_array().expect("sets.designs");
    assert_eq!(list.len(), 2);
    for key in [
        "key",
        "design",
        "equation",
        "P",
        "Y",
        "gain",
        "gain_given",
        "auxiliary_gain",
        "given",
        "trace",
        "objective",
        "log_det",
        "tie_break",
        "rate",
        "contraction",
        "g",
        "margin",
    ] {
        assert!(list[0].get(key).is_some(), "sets.designs[0] has no {key}");
    }
    assert_eq!(list[0]["design"], "saturated");
    assert_eq!(list[0]["equation"], "2.55");
    assert_eq!(list[1]["design"], "contractive");
    assert!((list[0]["trace"].as_f64().unwrap() - 33.4779).abs() < 1e-4);

    let dir = std::env::temp_dir().join(format!("icgen-designs-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("ex2_4.svg");
    run_ok(&[
        "sets",
        law,
        "--vertices",
        "never",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let picture = std::fs::read_to_string(&svg).unwrap();
    for name in ["E(P) of ellipsoid[1] (2.55)", "E(P) of ellipsoid[2] (2.30)"] {
        assert!(
            picture.contains(&format!(">\n{name}\n</text>")),
            "no legend {name:?}"
        );
    }
    // Each ellipse is a smooth outline: a polygon of 180 points.
    let longest = picture
        .split("<polygon")
        .skip(1)
        .map(|poly| {
            let end = poly.find("/>").unwrap_or(poly.len());
            poly[..end].matches(',').count()
        })
        .max()
        .unwrap_or(0);
    assert!(longest >= 180, "no ellipse outline ({longest} points)");
}

#[test]
fn the_projection_of_a_3_state_design_is_the_2x2_block() {
    let p = icgen::plot::ellipse_outline(
        &dmatrix![4.0, 0.5, 1.0; 0.5, 9.0, 2.0; 1.0, 2.0, 1.0],
        (0, 2),
    );
    // Extents along the axes are sqrt(P_11) = 2 and sqrt(P_33) = 1.
    let xmax = p.iter().map(|q| q.0).fold(f64::MIN, f64::max);
    let ymax = p.iter().map(|q| q.1).fold(f64::MIN, f64::max);
    assert!((xmax - 2.0).abs() < 1e-3, "{xmax}");
    assert!((ymax - 1.0).abs() < 1e-3, "{ymax}");
}

/// Each vertex is stable (spectral radius 0.5) but switching between them is not, so no
/// common ellipsoid is invariant with u = 0: through `icgen sets` (in the units of the
/// sets, where the solver may stall, and again in others until infeasibility is proved)
/// this is invalid input naming the table.
#[test]
fn an_infeasible_design_is_an_input_error_naming_its_table() {
    let text = r#"name = "switching"
[plant]
A = [[[0.5, 10.0], [0.0, 0.5]], [[0.5, 0.0], [10.0, 0.5]]]
B = [[[1.0], [0.3]]]
[constraints]
x = { lower = [-10, -5], upper = [10, 5] }
u = { lower = [-1], upper = [1] }
[inner]
gain = [[0.0, 0.0]]
[outer]
kind = "vertex"
horizon = 2
[law]
kind = "interpolating-lp"
[[ellipsoid]]
design = "invariant"
gain = [[0.0, 0.0]]
"#;
    let dir = std::env::temp_dir().join(format!("icgen-designs-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("switching.toml");
    std::fs::write(&path, text).unwrap();
    let out = icgen()
        .args(["sets", path.to_str().unwrap(), "--vertices", "never"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("ellipsoid[1]: no ellipsoid of this design exists"),
        "{err}"
    );
}

/// A 3-state plant: the design is drawn as the ellipse of the 2×2 block of P on the
/// plotted states, and its extent along a plotted axis is sqrt(P_ii).
#[test]
fn a_3_state_design_is_drawn_projected() {
    let text = r#"name = "three"
[plant]
A = [[0.9, 0.2, 0.0], [0.0, 0.8, 0.1], [0.0, 0.0, 0.7]]
B = [[0.0], [0.0], [1.0]]
[constraints]
x = { lower = [-1, -2, -3], upper = [1, 2, 3] }
u = { lower = [-1], upper = [1] }
[inner]
gain = [[0.0, 0.0, -0.3]]
[outer]
kind = "vertex"
horizon = 2
[law]
kind = "interpolating-lp"
[[ellipsoid]]
design = "invariant"
gain = [[0.0, 0.0, -0.3]]
"#;
    let p = parse_problem(text).unwrap();
    let d = ProblemSets::compute(&p, &Silent).unwrap().designs;
    assert_eq!(d.len(), 1);
    assert_margin(&d[0]);
    let dir = std::env::temp_dir().join(format!("icgen-designs-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let law = dir.join("three.toml");
    std::fs::write(&law, text).unwrap();
    let svg = dir.join("three.svg");
    run_ok(&[
        "sets",
        law.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--plot-axes",
        "1,3",
    ]);
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.contains(">\nE(P) of ellipsoid[1] (2.29)\n</text>"));
    let outline = icgen::plot::ellipse_outline(&d[0].p, (0, 2));
    let xmax = outline.iter().map(|q| q.0).fold(f64::MIN, f64::max);
    assert!((xmax - d[0].p[(0, 0)].sqrt()).abs() < 1e-3 * xmax);
}
