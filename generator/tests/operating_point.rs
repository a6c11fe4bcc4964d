//! `[operating_point]`: a plant with absolute constraints around (x_eq, u_eq) is the
//! deviation plant with the constraints shifted by hand (the oracle: the same sets and
//! the same law), `icgen simulate` takes and writes absolute signals, and bad points get
//! errors that name the key.

use std::process::Command;

use icgen::control::ProblemLaw;
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::{parse_problem, OperatingModel};
use icgen::testing::example;
use nalgebra::DVector;

fn two_tanks_text() -> String {
    std::fs::read_to_string(example("two_tanks.toml")).unwrap()
}

/// two_tanks.toml without [operating_point], its constraints shifted by hand.
fn two_tanks_by_hand() -> String {
    let text = two_tanks_text();
    let start = text.find("\n[operating_point]\n").unwrap() + 1;
    let end = text.find("\n[signals]\n").unwrap() + 1;
    let text = format!("{}{}", &text[..start], &text[end..]);
    text.replace(
        "x = { lower = [0.05, 0.05], upper = [2.0, 2.0] }",
        "x = { lower = [-0.95, -0.45], upper = [1.0, 1.5] }",
    )
    .replace(
        "u = { lower = [0.7], upper = [1.3] }",
        "u = { lower = [-0.30000000000000004], upper = [0.30000000000000004] }",
    )
}

#[test]
fn absolute_constraints_around_the_point_are_the_deviation_problem() {
    let p = parse_problem(&two_tanks_text()).unwrap();
    let q = parse_problem(&two_tanks_by_hand()).unwrap();
    let op = p.operating_point.as_ref().unwrap();
    assert_eq!(op.model, OperatingModel::Absolute);
    assert!(q.operating_point.is_none());
    for (a, b) in [(p.system.x(), q.system.x()), (p.system.u(), q.system.u())] {
        assert!((a.a() - b.a()).amax() <= 1e-15 && (a.b() - b.b()).amax() <= 1e-15);
    }
    let (sp, sq) = (
        ProblemSets::compute(&p, &Silent).unwrap(),
        ProblemSets::compute(&q, &Silent).unwrap(),
    );
    let (lp, lq) = (
        ProblemLaw::compute(&p, &sp).unwrap(),
        ProblemLaw::compute(&q, &sq).unwrap(),
    );
    let (ep, eq) = (lp.explicit.unwrap(), lq.explicit.unwrap());
    assert_eq!(ep.regions.len(), eq.regions.len());
    assert_eq!(ep.regions.len(), 3, "two_tanks has 3 regions");
    for (a, b) in ep.laws.iter().zip(&eq.laws) {
        assert!((&a.f - &b.f).amax() <= 1e-12 && (&a.g - &b.g).amax() <= 1e-12);
    }
    // The deviation law holds the operating point: u - u_eq = 0 at x - x_eq = 0.
    let at_eq = ep.eval(&DVector::zeros(2), &p.tol).unwrap();
    assert!(at_eq.u.amax() <= 1e-12, "{:?}", at_eq.u);
}

#[test]
fn simulate_takes_and_writes_absolute_signals() {
    let dir = std::env::temp_dir().join(format!("icgen-op-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("two_tanks.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_icgen"))
        .arg("simulate")
        .arg(example("two_tanks.toml"))
        .args(["--x0", "1.3,0.1", "--steps", "60", "--csv"])
        .arg(&csv)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("from x0 = [1.3000, 0.1000]"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .skip(1)
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert!(
        text.starts_with("k,level_upper,level_lower,inflow"),
        "{text}"
    );
    // x0 went through x0 - x_eq and back: equal to rounding.
    assert!(
        (rows[0][0] - 1.3).abs() <= 1e-15 && (rows[0][1] - 0.1).abs() <= 1e-15,
        "{:?}",
        rows[0]
    );
    // The pump's absolute range, and the plant settles at the operating point.
    for r in &rows[..rows.len() - 1] {
        assert!(r[2] >= 0.7 - 1e-12 && r[2] <= 1.3 + 1e-12, "inflow {r:?}");
    }
    let last = &rows[rows.len() - 2];
    assert!(
        (last[0] - 1.0).abs() < 1e-3 && (last[1] - 0.5).abs() < 1e-3,
        "{last:?}"
    );
    assert!((last[2] - 1.0).abs() < 1e-3, "{last:?}");

    // A start outside the domain says that it was compared as a deviation.
    let out = Command::new(env!("CARGO_BIN_EXE_icgen"))
        .arg("simulate")
        .arg(example("two_tanks.toml"))
        .args(["--x0", "0.2,1.8", "--steps", "3"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("x0 - x_eq"), "{stderr}");

    // check prints the point.
    let out = Command::new(env!("CARGO_BIN_EXE_icgen"))
        .arg("check")
        .arg(example("two_tanks.toml"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("operating point: x_eq = [1, 0.5], u_eq = [1]"),
        "{stdout}"
    );
}

fn error_of(text: &str) -> String {
    match parse_problem(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_operating_points_name_the_key() {
    let base = two_tanks_text();
    let with = |old: &str, new: &str| {
        assert!(base.contains(old), "{old}");
        base.replace(old, new)
    };
    let e = error_of(&with("x = [1.0, 0.5]\n", "x = [1.0, 0.5, 2.0]\n"));
    assert!(
        e.contains("operating_point.x") && e.contains("expected 2"),
        "{e}"
    );
    let e = error_of(&with("x = [1.0, 0.5]\nu", "x = [1.0, nan]\nu"));
    assert!(e.contains("operating_point.x"), "{e}");
    let e = error_of(&with("model = \"absolute\"", "model = \"linearised\""));
    assert!(
        e.contains("operating_point.model") && e.contains("\"deviation\""),
        "{e}"
    );
    // Not an equilibrium: h2 = 0.6 does not satisfy 0.1 h1 = 0.2 h2 at h1 = 1.
    let e = error_of(&with("x = [1.0, 0.5]\n", "x = [1.0, 0.6]\n"));
    assert!(e.contains("not an equilibrium of model vertex 1"), "{e}");
    // ... which is fine when the matrices are deviations.
    assert!(parse_problem(&with(
        "x = [1.0, 0.5]\nu = [1.0]\nmodel = \"absolute\"",
        "x = [1.0, 0.6]\nu = [1.0]"
    ))
    .is_ok());
    // The point on the boundary of U, and outside X.
    let e = error_of(&with("u = [1.0]\n", "u = [1.3]\n").replace("model = \"absolute\"", ""));
    assert!(
        e.contains("constraints.u") && e.contains("operating_point.u[0] = 1.3"),
        "{e}"
    );
    let e = error_of(&with(
        "x = [1.0, 0.5]\nu = [1.0]\nmodel = \"absolute\"",
        "x = [2.5, 0.5]\nu = [1.0]",
    ));
    assert!(
        e.contains("constraints.x") && e.contains("lower[0] < operating_point.x[0] < upper[0]"),
        "{e}"
    );
    // codegen.safe_input is absolute too.
    assert!(parse_problem(&format!("{base}\n[codegen]\nsafe_input = [1.2]\n")).is_ok());
    let e = error_of(&format!("{base}\n[codegen]\nsafe_input = [0.2]\n"));
    assert!(e.contains("codegen.safe_input"), "{e}");
    let p = parse_problem(&format!("{base}\n[codegen]\nsafe_input = [1.25]\n")).unwrap();
    assert!((p.codegen.safe_input[0] - 0.25).abs() <= 1e-15);
}

#[test]
fn input_output_plants_refuse_an_operating_point() {
    let text = std::fs::read_to_string(example("ex6_1.toml")).unwrap();
    let e = error_of(&format!(
        "{text}\n[operating_point]\nx = [0.0]\nu = [0.0]\n"
    ));
    assert!(
        e.contains("operating_point") && e.contains("input-output plant"),
        "{e}"
    );
}

#[test]
fn a_comparison_needs_one_operating_point() {
    let dir = std::env::temp_dir().join(format!("icgen-op-cmp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let other = dir.join("two_tanks_moved.toml");
    let text = two_tanks_text().replace(
        "x = [1.0, 0.5]\nu = [1.0]\nmodel = \"absolute\"",
        "x = [1.1, 0.5]\nu = [1.0]",
    );
    std::fs::write(&other, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_icgen"))
        .arg("simulate")
        .arg(example("two_tanks.toml"))
        .arg(&other)
        .args(["--x0", "1.2,0.5", "--steps", "3"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("another [operating_point]"), "{stderr}");
}
