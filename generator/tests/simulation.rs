//! Closed-loop simulation (issue 4, item 8) and the SVG drawings (issue 3, item 7).
//!
//! Acceptance: from every vertex of the domain (for an interpolation over ellipsoids,
//! boundary points of its ellipsoids), 200 random model/disturbance sequences per
//! example with zero constraint violations, and c* non-increasing without disturbances.

use std::path::PathBuf;
use std::process::Command;

use icgen::control::ProblemLaw;
use icgen::model::{ConstrainedSystem, PolytopicModel};
use icgen::sets::{ProblemSets, Silent};
use icgen::sim::{ClosedLoop, LawForm, SimError};
use icgen::spec::{load_problem, LawKind};
use icgen::testing::example;
use nalgebra::DVector;

const SEQUENCES: u64 = 200;
const STEPS: usize = 30;

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("icgen-sim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Runs `SEQUENCES` random sequences from every vertex of the domain and checks the
/// acceptance properties; returns the number of runs.
/// `form = None`: the explicit law when the example has one, the implicit law otherwise.
fn from_every_vertex(file: &str, form: Option<LawForm>, steps: usize) -> usize {
    let mut p = load_problem(&example(file)).unwrap();
    if form == Some(LawForm::Implicit) {
        p.law.explicit = false;
    }
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let law = match ProblemLaw::compute(&p, &sets) {
        Err(icgen::control::LawError::NotAvailable(_)) if form.is_none() => {
            p.law.explicit = false;
            ProblemLaw::compute(&p, &sets).unwrap()
        }
        r => r.unwrap(),
    };
    let cl = ClosedLoop::try_new(&p, &sets, &law, form).unwrap();
    if let Some(f) = form {
        assert_eq!(cl.form(), f);
    }
    // An interpolation over ellipsoids is defined on the convex hull of its ellipsoids,
    // which has no vertices (its `domain()` is X): it starts from the boundary points
    // 0.999 L_i (±e_j) of each E(P_i) instead (P_i = L_i L_iᵀ).
    let vertices: Vec<DVector<f64>> = match &law.ellipsoid_interpolation {
        Some(e) => {
            let mut starts = Vec::new();
            for shape in e.hull().shapes() {
                let l = shape.clone().cholesky().unwrap().l();
                for j in 0..p.nx() {
                    for sign in [1.0, -1.0] {
                        starts.push(l.column(j) * (0.999 * sign));
                    }
                }
            }
            starts
        }
        None => cl.domain().vertices(&p.tol).unwrap(),
    };
    assert!(
        vertices.len() >= 3,
        "{file}: {} domain vertices",
        vertices.len()
    );
    let mut runs = 0;
    for (i, v) in vertices.iter().enumerate() {
        let x0: Vec<f64> = v.iter().copied().collect();
        for j in 0..SEQUENCES {
            let seed = 1000 * i as u64 + j;
            let t = cl
                .run(&x0, steps, seed)
                .unwrap_or_else(|e| panic!("{file} vertex {i} seed {seed}: {e}"));
            assert!(
                t.admissible(),
                "{file} vertex {i} seed {seed}: X {:?}, U {:?}",
                t.x_violations,
                t.u_violations
            );
            assert_eq!(t.x_violations.worst, 0.0);
            assert_eq!(t.u_violations.worst, 0.0);
            if p.system.model().disturbance().is_none() {
                match t.c_non_increasing {
                    Some(ok) => assert!(ok, "{file} vertex {i} seed {seed}: c* = {:?}", t.c),
                    // Vertex control, MPC and the QP interpolation (whose Lyapunov
                    // function is V_1, tested in tests/qp_interpolation.rs) have no
                    // interpolation coefficient.
                    None => assert!(
                        matches!(
                            law.kind,
                            LawKind::Vertex | LawKind::Mpc { .. } | LawKind::InterpolatingQp
                        ),
                        "{file}: no c*"
                    ),
                }
            }
            runs += 1;
        }
    }
    runs
}

#[test]
fn ex4_1_explicit_from_every_vertex() {
    assert_eq!(
        from_every_vertex("ex4_1.toml", Some(LawForm::Explicit), STEPS),
        18 * 200
    );
}

#[test]
fn ex5_1_explicit_from_every_vertex() {
    assert_eq!(
        from_every_vertex("ex5_1.toml", Some(LawForm::Explicit), STEPS),
        18 * 200
    );
}

#[test]
fn ex2_1_implicit_with_disturbance_from_every_vertex() {
    assert!(from_every_vertex("ex2_1.toml", Some(LawForm::Implicit), STEPS) >= 3 * 200);
}

#[test]
fn ex2_4_implicit_saturated_outer_from_every_vertex() {
    assert!(from_every_vertex("ex2_4.toml", Some(LawForm::Implicit), STEPS) >= 3 * 200);
}

/// Every other example in `examples/` (sorted), with its default form of the law (the
/// four above are run with 30 steps in their own tests).
#[test]
fn every_example_from_every_vertex() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 8);
    let covered = ["ex2_1.toml", "ex2_4.toml", "ex4_1.toml", "ex5_1.toml"];
    // The 4- and 6-state plants of Ch. 7 have their own tests: Sect. 7.2's closed loops
    // from the 326 vertices of Ω_s (sequential search over 967 regions) would add some
    // 40 s here, so it runs through the emitted C in tests/tests/closed_loop.rs, and the
    // truck runs from the book's x(0) direction below. The implicit MPC of Sect. 7.2 has
    // X as its domain (its QP decides feasibility, and from X's corners it is
    // infeasible); it runs from the book's x(0) in tests/comparison.rs.
    // The truck with ellipsoids runs through its emitted C in tests/tests/ellipsoid.rs.
    let too_large = [
        "sect7_2.toml",
        "sect7_2_mpc.toml",
        "truck.toml",
        "truck_ellipsoids.toml",
    ];
    for f in files
        .iter()
        .filter(|f| !covered.contains(&f.as_str()) && !too_large.contains(&f.as_str()))
    {
        // Law kinds this version cannot build (interpolating-qp with a saturated
        // controller) are reported as input errors by the law stage; there is nothing to
        // simulate.
        let p = load_problem(&example(f)).unwrap();
        if p.law.kind == icgen::spec::LawKind::InterpolatingQp && p.controllers.is_empty() {
            continue;
        }
        assert!(from_every_vertex(f, None, 20) >= 3 * 200, "{f}");
    }
}

/// The trajectory through the library: the same seed gives the same run, x0 outside
/// the domain is an error that names the problem, not a panic.
#[test]
fn library_reproducible_and_rejects_bad_initial_states() {
    let p = load_problem(&example("ex5_1.toml")).unwrap();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let law = ProblemLaw::compute(&p, &sets).unwrap();
    let cl = ClosedLoop::try_new(&p, &sets, &law, None).unwrap();
    assert_eq!(cl.form(), LawForm::Explicit);
    let a = cl.run(&[1.0, 0.5], 20, 3).unwrap();
    let b = cl.run(&[1.0, 0.5], 20, 3).unwrap();
    let c = cl.run(&[1.0, 0.5], 20, 4).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.x, c.x);
    assert_eq!(a.x.len(), 21);
    assert_eq!(a.u.len(), 20);
    for w in &a.model_weights {
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(w.iter().all(|&l| l >= 0.0));
    }
    assert!(matches!(
        cl.run(&[1.0], 5, 0),
        Err(SimError::InitialState(_))
    ));
    assert!(matches!(
        cl.run(&[f64::NAN, 0.0], 5, 0),
        Err(SimError::InitialState(_))
    ));
    assert!(matches!(
        cl.run(&[100.0, 0.0], 5, 0),
        Err(SimError::InitialState(_))
    ));
}

fn run_ok(args: &[&str]) -> String {
    let out = icgen().args(args).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "icgen {args:?}\nstdout: {}\nstderr: {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The book's Ex. 4.1: from x(0) = [-2, 3.3284], c* = 0 (x ∈ Ω_max) from k = 15 on,
/// with both forms of the law.
#[test]
fn cli_ex4_1_enters_omega_max_at_15() {
    let law = example("ex4_1.toml");
    let law = law.to_str().unwrap();
    for form in ["explicit", "implicit"] {
        let csv = tmp(&format!("ex4_1_{form}.csv"));
        let s = run_ok(&[
            "simulate",
            law,
            "--x0",
            "-2,3.3284",
            "--steps",
            "30",
            "--law",
            form,
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert!(s.contains("entered Ω_max at k = 15"), "{s}");
        assert!(s.contains("X 0 (worst excess 0.000e0)"), "{s}");
        assert!(s.contains("U 0 (worst excess 0.000e0)"), "{s}");
        assert!(s.contains("non-increasing"), "{s}");
        assert!(s.contains(&format!("the {form} law")), "{s}");
        let text = std::fs::read_to_string(&csv).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows[0], "k,x1,x2,u1,c");
        assert_eq!(rows.len(), 32);
        // c* = 0 from k = 15 on, positive before.
        for (k, row) in rows[1..].iter().enumerate() {
            let c: f64 = row.rsplit(',').next().unwrap().parse().unwrap();
            if k >= 15 {
                assert!(c <= 1e-7, "{form}: c*({k}) = {c}");
            } else {
                assert!(c > 1e-7, "{form}: c*({k}) = {c}");
            }
        }
    }
}

#[test]
fn cli_same_seed_same_csv_bytes() {
    let law = example("ex5_1.toml");
    let law = law.to_str().unwrap();
    let mut docs = Vec::new();
    for (name, seed) in [("a.csv", "7"), ("b.csv", "7"), ("c.csv", "8")] {
        let f = tmp(name);
        run_ok(&[
            "simulate",
            law,
            "--x0",
            "2,-1",
            "--steps",
            "25",
            "--seed",
            seed,
            "--csv",
            f.to_str().unwrap(),
        ]);
        docs.push(std::fs::read(&f).unwrap());
    }
    assert_eq!(docs[0], docs[1]);
    assert_ne!(docs[0], docs[2]);
}

#[test]
fn cli_bad_x0_exits_2() {
    let law = example("ex4_1.toml");
    let law = law.to_str().unwrap();
    for (x0, expect) in [
        ("1,2,3", "3 component(s) but the plant has 2 states"),
        ("1", "1 component(s) but the plant has 2 states"),
        ("NaN,0", "finite"),
        ("1,abc", "not a number"),
        ("9.9,4.9", "outside the domain"),
    ] {
        let out = icgen()
            .args(["simulate", law, "--x0", x0, "--steps", "5"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--x0 {x0}: {err}");
        assert!(err.contains("--x0"), "--x0 {x0}: {err}");
        assert!(err.contains(expect), "--x0 {x0}: {err}");
    }
}

fn assert_svg(path: &PathBuf) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(200)]);
    assert!(s.contains("<polygon") || s.contains("<path"), "no shapes");
    assert!(s.contains("<text"), "no text");
    assert!(s.trim_end().ends_with("</svg>"));
}

#[test]
fn cli_svg_files() {
    let ex4 = example("ex4_1.toml");
    let ex4 = ex4.to_str().unwrap();
    let sim = tmp("sim.svg");
    run_ok(&[
        "simulate",
        ex4,
        "--x0",
        "-2,3.3284",
        "--steps",
        "20",
        "--svg",
        sim.to_str().unwrap(),
    ]);
    assert_svg(&sim);
    let s = std::fs::read_to_string(&sim).unwrap();
    assert!(s.contains("<polyline"), "trajectory lines");

    let sets = tmp("sets.svg");
    run_ok(&["sets", ex4, "--svg", sets.to_str().unwrap()]);
    assert_svg(&sets);
    let s = std::fs::read_to_string(&sets).unwrap();
    assert!(s.contains("<polygon"));
    assert!(s.contains("Ω_max") && s.contains("C_14"));

    let law = tmp("law.svg");
    run_ok(&["law", ex4, "--svg", law.to_str().unwrap()]);
    assert_svg(&law);
    let s = std::fs::read_to_string(&law).unwrap();
    assert_eq!(s.matches("<polygon").count(), 11, "one polygon per region");
}

#[test]
fn cli_sets_svg_disturbed_and_bad_axes() {
    let ex2 = example("ex2_2.toml");
    let ex2 = ex2.to_str().unwrap();
    let f = tmp("sets_ex2_2.svg");
    run_ok(&[
        "sets",
        ex2,
        "--svg",
        f.to_str().unwrap(),
        "--plot-axes",
        "2,1",
    ]);
    assert_svg(&f);
    for axes in ["0,2", "0,1", "1,3", "2,2", "0,0", "a,b", "1", "1,2,3"] {
        let out = icgen()
            .args([
                "sets",
                ex2,
                "--svg",
                f.to_str().unwrap(),
                "--plot-axes",
                axes,
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--plot-axes {axes}: {err}");
        assert!(err.contains("--plot-axes"), "{err}");
        if axes.starts_with('0') {
            // Counted from 1, as the labels x1, x2 and the CSV columns are.
            assert!(err.contains("count from 1"), "--plot-axes {axes}: {err}");
        } else {
            assert!(err.contains("from 1 to 2"), "--plot-axes {axes}: {err}");
        }
    }
}

/// For n > 2 the sets are projected onto the chosen axes.
#[test]
fn projection_of_a_box_onto_two_axes() {
    use icgen::plot::{sets_svg, Layer};
    let mut v = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-2.0, 2.0] {
            for c in [-3.0, 3.0] {
                v.push(DVector::from_vec(vec![a, b, c]));
            }
        }
    }
    let l = Layer::from_vertices("box", &v, (1, 2));
    assert_eq!(l.points.len(), 4);
    assert!(l.points.contains(&(2.0, 3.0)));
    let s = sets_svg(
        "box",
        (1, 2),
        &[l],
        &icgen::spec::Signals::numbered(3, 1, 0),
    )
    .unwrap();
    assert!(
        s.contains("x2") && s.contains("x3"),
        "the axes are x2 and x3"
    );
    assert!(s.starts_with("<svg") && s.contains("<polygon"));
}

/// A 3-state plant: `icgen sets --svg` projects onto the chosen axes, and
/// `icgen simulate --svg` draws the time panels (no phase plane).
#[test]
fn cli_three_state_projection_and_simulation() {
    let law = tmp("three.toml");
    std::fs::write(
        &law,
        r#"name = "three"
[plant]
A = [[0.9, 0.2, 0.0], [0.0, 0.8, 0.1], [0.0, 0.0, 0.7]]
B = [[0.0], [0.0], [1.0]]
[constraints]
x = { lower = [-1, -2, -3], upper = [1, 2, 3] }
u = { lower = [-1], upper = [1] }
[inner]
gain = [[0.0, 0.0, -0.2]]
[outer]
kind = "vertex"
horizon = 2
[law]
kind = "interpolating-lp"
explicit = false
"#,
    )
    .unwrap();
    let law = law.to_str().unwrap();
    let sets = tmp("three_sets.svg");
    run_ok(&[
        "sets",
        law,
        "--svg",
        sets.to_str().unwrap(),
        "--plot-axes",
        "2,3",
    ]);
    assert_svg(&sets);
    let s = std::fs::read_to_string(&sets).unwrap();
    assert!(s.contains("projected onto (x2, x3)"));
    let sim = tmp("three_sim.svg");
    let out = run_ok(&[
        "simulate",
        law,
        "--x0",
        "0.5,1,1.5",
        "--steps",
        "10",
        "--svg",
        sim.to_str().unwrap(),
    ]);
    assert!(out.contains("the implicit law"), "{out}");
    // Time panels only: lines, no set polygons.
    let s = std::fs::read_to_string(&sim).unwrap();
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
    assert!(s.contains("<polyline") && s.contains("<text"));
    assert!(!s.contains("state trajectory"));
}

/// A plant the law was not designed for leaves the domain: an error naming the step.
#[test]
fn leaving_the_domain_is_an_error_naming_the_step() {
    let p = load_problem(&example("ex4_1.toml")).unwrap();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let law = ProblemLaw::compute(&p, &sets).unwrap();
    let mut wrong = p.clone();
    let mut vertices = p.system.model().vertices().to_vec();
    vertices[0].a *= 1.5;
    wrong.system = ConstrainedSystem::try_new(
        PolytopicModel::try_new(vertices, None, None).unwrap(),
        p.system.x().clone(),
        p.system.u().clone(),
        p.system.u_box().cloned(),
    )
    .unwrap();
    let cl = ClosedLoop::try_new(&wrong, &sets, &law, Some(LawForm::Explicit)).unwrap();
    match cl.run(&[-2.0, 3.3284], 50, 0) {
        Err(e @ SimError::OutsideDomain { step, .. }) => {
            assert!(step > 0);
            assert!(e.to_string().contains(&format!("step {step}")), "{e}");
            let e: icgen::Error = e.into();
            assert_eq!(e.exit_code(), 1);
            assert!(e.to_string().contains("step"), "{e}");
        }
        other => panic!("expected OutsideDomain, got {other:?}"),
    }
}

/// Sect. 7.1 truck end to end through the library, as `icgen simulate` runs it: the sets
/// of truck.toml (Ω_max of the LQR gain; Ω_s stopped by `outer.max_iterations = 3` at
/// C_3, an invariant inner approximation — Procedure 2.4 does not become stationary in
/// reach, see `sets_plants.rs::truck_omega_s`), the implicit IC via LP (4.10) between
/// sat(K_s x) and the LQR gain, 500 steps. The book's x(0) is outside C_3 (by the
/// asserted margin; it cannot lie in C_i for i <= 10, see `truck_omega_s`), so the run
/// starts from the largest multiple of it inside C_3. Zero violations of |y| <= 8 and |u| <= 0.5, c*
/// never increases and reaches 0 (Ω_max), the state converges.
#[test]
fn truck_implicit_law_from_the_books_x0_direction() {
    let p = load_problem(&example("truck.toml")).unwrap();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let os = sets.omega_s.as_ref().unwrap();
    assert!(
        !os.converged,
        "Procedure 2.4 became stationary at {}",
        os.iterations
    );
    assert_eq!((os.iterations, os.set.n_rows()), (3, 1052));
    let law = ProblemLaw::compute(&p, &sets).unwrap();
    let cl = ClosedLoop::try_new(&p, &sets, &law, None).unwrap();
    assert_eq!(cl.form(), LawForm::Implicit);
    let book_x0 = DVector::from_vec(vec![-185.6830, 9.1019, 1.1120, 8.0000, -1.1019, -4.9729]);
    let excess = os.set.max_violation(&book_x0);
    assert!(
        (excess - 0.1287).abs() < 1e-3,
        "x(0) outside C_3 by {excess}"
    );
    let mut scale = 1.0;
    while os.set.max_violation(&(&book_x0 * scale)) > 0.0 {
        scale -= 1e-4;
    }
    assert!(scale > 0.985, "x(0) scaled by {scale}");
    let x0 = &book_x0 * scale;
    let run = cl.run(x0.as_slice(), 500, 1).unwrap();
    assert!(
        run.admissible(),
        "{:?} {:?}",
        run.x_violations,
        run.u_violations
    );
    let c_out = p.system.model().output().unwrap();
    for (k, x) in run.x.iter().enumerate() {
        let y = c_out * DVector::from_column_slice(x);
        assert!(y.amax() <= 8.0 + 1e-7, "|y| = {} > 8 at step {k}", y.amax());
    }
    for (k, u) in run.u.iter().enumerate() {
        let u = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(u <= 0.5 + 1e-9, "|u| = {u} > 0.5 at step {k}");
    }
    assert_eq!(
        run.c_non_increasing,
        Some(true),
        "{:?}",
        run.c_largest_increase
    );
    let c = run.c.as_ref().unwrap();
    assert!(c[0] > 0.99, "c*(0) = {}", c[0]);
    assert!(c[500] <= p.tol.feasibility(), "c*(500) = {}", c[500]);
    assert!(run.entered_omega_max.is_some_and(|k| k < 100));
    let x_end = run.x.last().unwrap();
    assert!(x_end.iter().all(|v| v.abs() < 1e-6), "x(500) = {x_end:?}");
}

/// The implicit two-level law of Ex. 4.3 (LP (4.39) over C_14 and C_4, LP (4.40) over C_4
/// and Ω_max, vertex control on both levels), as `icgen simulate --law implicit` runs it:
/// from every vertex of C_14 with 200 sequences each, no violation and c* (in [0, 2])
/// never increasing; and along the book's run from x(0) = (-2, 3.3284) its inputs and
/// coefficients are the explicit law's (Fig. 4.14) to 1e-7.
#[test]
fn ex4_3_implicit_two_level_from_every_vertex_and_as_the_explicit_law() {
    assert!(from_every_vertex("ex4_3.toml", Some(LawForm::Implicit), 20) >= 3 * 200);
    let p = load_problem(&example("ex4_3.toml")).unwrap();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let law = ProblemLaw::compute(&p, &sets).unwrap();
    let explicit = ClosedLoop::try_new(&p, &sets, &law, Some(LawForm::Explicit))
        .unwrap()
        .run(&[-2.0, 3.3284], 30, 1)
        .unwrap();
    let implicit = ClosedLoop::try_new(&p, &sets, &law, Some(LawForm::Implicit))
        .unwrap()
        .run(&[-2.0, 3.3284], 30, 1)
        .unwrap();
    assert_eq!(implicit.law, LawForm::Implicit);
    let (ci, ce) = (implicit.c.unwrap(), explicit.c.unwrap());
    assert!((ci[0] - 2.0).abs() < 1e-3, "c*(0) = {}", ci[0]);
    assert!(ci.iter().any(|&c| c > 0.0 && c < 1.0));
    for (k, (a, b)) in implicit.u.iter().zip(&explicit.u).enumerate() {
        assert!(
            (a[0] - b[0]).abs() < 1e-7,
            "u({k}): {} against {}",
            a[0],
            b[0]
        );
    }
    for (k, (a, b)) in ci.iter().zip(&ce).enumerate() {
        assert!((a - b).abs() < 1e-7, "c*({k}): {a} against {b}");
    }
}
