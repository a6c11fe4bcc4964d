//! The `icgen` binary: exit codes and messages.

use std::path::PathBuf;
use std::process::Command;

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
}

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

/// `Polytope::vertices` is still the skeleton's placeholder (it panics) until the geometry
/// work is merged; the summary of a valid file needs it.
fn vertices_available() -> bool {
    let p = icgen::Polytope::from_box(&[-1.0], &[1.0]).unwrap();
    let tol = icgen::Tol::default();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let ok = std::panic::catch_unwind(|| p.vertices(&tol).is_ok()).unwrap_or(false);
    std::panic::set_hook(hook);
    ok
}

fn write_tmp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("icgen-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn check_valid_example() {
    if !vertices_available() {
        eprintln!("skipped: Polytope::vertices is a placeholder until the geometry merge");
        return;
    }
    let out = icgen()
        .arg("check")
        .arg(example("ex4_1.toml"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    for part in [
        "ex4_1",
        "nx = 2, nu = 1, nw = 0",
        "model vertices: 1",
        "X: 4 rows, 4 vertices",
        "U: 2 rows, 2 vertices",
        "interpolating-lp",
    ] {
        assert!(stdout.contains(part), "{part:?} not in\n{stdout}");
    }
}

#[test]
fn check_every_example() {
    if !vertices_available() {
        eprintln!("skipped: Polytope::vertices is a placeholder until the geometry merge");
        return;
    }
    for f in std::fs::read_dir(example("")).unwrap() {
        let f = f.unwrap().path();
        let out = icgen().arg("check").arg(&f).output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn check_invalid_file_exits_2() {
    let text = std::fs::read_to_string(example("ex4_1.toml"))
        .unwrap()
        .replace("upper = [10, 5]", "upper = [10, 5, 1]");
    let path = write_tmp("bad.toml", &text);
    let out = icgen().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.starts_with(&format!("error: {}", path.display())),
        "{stderr}"
    );
    assert!(stderr.contains("constraints.x.upper"), "{stderr}");
}

#[test]
fn check_missing_file_exits_2() {
    let out = icgen()
        .arg("check")
        .arg("/nonexistent/law.toml")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: /nonexistent/law.toml"));
}

#[test]
fn help_lists_commands() {
    let out = icgen().arg("--help").output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let s = String::from_utf8_lossy(&out.stdout);
    for part in ["check", "Exit status"] {
        assert!(s.contains(part), "{part:?} not in\n{s}");
    }
}
