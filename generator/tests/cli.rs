//! The `icgen` binary: exit codes and messages.

use std::path::PathBuf;
use std::process::Command;

use icgen::testing::example;

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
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

#[test]
fn sets_prints_the_book_sets_of_example_4_1() {
    let out = icgen()
        .arg("sets")
        .arg(example("ex4_1.toml"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("inner gain K = [-0.5609 -0.9758]"), "{s}");
    assert!(
        s.contains("Ω_max (2 iterations): 6 rows, 6 vertices"),
        "{s}"
    );
    assert!(
        s.contains("C_14 (C_14 != C_15): 18 rows, 18 vertices"),
        "{s}"
    );
    assert!(s.contains("-10.0000,   3.8368"), "{s}");
    // A recursion stationary before N says which C_i the listed C_N is.
    let out = icgen()
        .arg("sets")
        .arg(example("ex3_4.toml"))
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("C_10 = C_5 (C_5 = C_6: the maximal controlled invariant set)"),
        "{s}"
    );
}

#[test]
fn sets_json_has_the_documented_shape() {
    let out = icgen()
        .args(["sets", "--json", "-"])
        .arg(example("ex2_4.toml"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["state_dim"], 2);
    let sets = &v["sets"];
    for key in ["omega_max", "omega_s", "omega_s_h", "ellipsoid"] {
        assert!(sets.get(key).is_some(), "missing {key} in {v}");
    }
    assert!(sets.get("c_n").is_none());
    assert_eq!(sets["omega_s"]["A"].as_array().unwrap().len(), 18);
    assert_eq!(sets["omega_s"]["vertices"].as_array().unwrap().len(), 18);
    assert_eq!(sets["omega_s_h"]["b"].as_array().unwrap().len(), 12);
    assert_eq!(sets["omega_s"]["converged"], true);
    let h = sets["ellipsoid"]["gain"][0].as_array().unwrap();
    assert!((h[0].as_f64().unwrap() - -0.4058).abs() < 5e-5);
    // The same input gives the same bytes.
    let again = icgen()
        .args(["sets", "--json", "-"])
        .arg(example("ex2_4.toml"))
        .output()
        .unwrap();
    assert_eq!(out.stdout, again.stdout);
}

/// `--vertices never` keeps the H-representations and drops the vertex listings (text and
/// JSON); `outer.max_iterations` below the convergence index of Procedure 2.4 reports
/// the last C_i as an inner approximation (this plant's Ω_s, Ex. 2.6, takes 137 steps;
/// capped at 5 here).
#[test]
fn sets_without_vertices_and_with_a_capped_procedure_2_4() {
    let text = std::fs::read_to_string(example("ex2_4.toml")).unwrap();
    let capped = text.replace("[outer]\n", "[outer]\nmax_iterations = 5\n");
    assert_ne!(capped, text, "ex2_4.toml has an [outer] table");
    let dir = std::env::temp_dir().join(format!("icgen-cli-cap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ex2_4_capped.toml");
    std::fs::write(&path, capped).unwrap();
    let out = icgen()
        .args(["sets", "--vertices", "never"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("Ω_s: inner approximation C_5"), "{s}");
    assert!(s.contains("(vertices not listed: --vertices never)"), "{s}");
    assert!(!s.contains("vertices:"), "{s}");
    let out = icgen()
        .args(["sets", "--vertices", "never", "--json", "-"])
        .arg(&path)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let omega_s = &v["sets"]["omega_s"];
    assert_eq!(omega_s["converged"], false);
    assert_eq!(omega_s["iterations"], 5);
    assert!(omega_s.get("vertices").is_none());
    assert!(v["sets"]["omega_max"].get("vertices").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sets_rejects_a_destabilising_gain_with_exit_2() {
    let text = std::fs::read_to_string(example("ex4_1.toml"))
        .unwrap()
        .replace(
            "lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }",
            "gain = [[0.5, 0.5]]",
        );
    let path = write_tmp("unstable.toml", &text);
    let out = icgen().arg("sets").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("does not stabilise model vertex 0"), "{err}");
    assert!(err.contains("the inner gain (inner.gain)"), "{err}");
}

/// A gain so large that A + B K overflows (spectral radius NaN) is not stabilising:
/// exit 2 naming the key, where the NaN once passed the check and the law was
/// "certified" on 4% of its domain.
#[test]
fn an_overflowing_gain_is_rejected() {
    let text = std::fs::read_to_string(example("ex2_4.toml")).unwrap();
    // The gain of the [outer] table (the file's [[ellipsoid]] tables have gains too).
    let outer = text.find("[outer]").unwrap();
    let start = outer + text[outer..].find("gain = [[").unwrap();
    let end = start + text[start..].find('\n').unwrap();
    let text = format!("{}gain = [[1e155, 1e155]]{}", &text[..start], &text[end..]);
    let path = write_tmp("huge-gain.toml", &text);
    for command in ["sets", "verify"] {
        let out = icgen().arg(command).arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {err}");
        assert!(err.contains("outer.gain") && err.contains("NaN"), "{err}");
    }
}

#[test]
fn law_json_has_the_documented_shape_and_is_deterministic() {
    let run = || {
        icgen()
            .args(["law", "--json", "-"])
            .arg(example("ex4_1.toml"))
            .output()
            .unwrap()
    };
    let out = run();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["state_dim"], 2);
    assert_eq!(v["input_dim"], 1);
    assert_eq!(v["regions_before_merge"], 25);
    assert_eq!(v["regions_after_merge"], 11);
    assert_eq!(v["regions"].as_array().unwrap().len(), 11);
    assert_eq!(v["laws"].as_array().unwrap().len(), 11);
    assert!(v["domain"]["A"].as_array().unwrap().len() == 18);
    for r in v["regions"].as_array().unwrap() {
        assert!(r["law"].as_u64().unwrap() < 11);
        assert_eq!(
            r["A"].as_array().unwrap().len(),
            r["b"].as_array().unwrap().len()
        );
    }
    // The certificate, as `icgen verify --json` writes it.
    let c = &v["certificate"];
    assert_eq!(c["holds"], true, "{c}");
    assert_eq!(c["checks"], 50, "{c}");
    assert!(c["input_margin"].as_f64().unwrap() <= 1e-9, "{c}");
    assert!(c["domain_margin"].as_f64().unwrap() <= 1e-9, "{c}");
    assert!(c["violations"].as_array().unwrap().is_empty(), "{c}");
    assert!(c["units"].as_str().unwrap().contains("normalised"), "{c}");
    assert_eq!(out.stdout, run().stdout, "same input, same bytes");
    let out = icgen()
        .args(["verify", "--json", "-"])
        .arg(example("ex4_1.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let w: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(w["name"], "ex4_1");
    assert_eq!(&w["certificate"], c, "law --json and verify --json agree");
}

#[test]
fn verify_holds_on_the_book_examples() {
    for f in [
        "ex3_4.toml",
        "ex4_1.toml",
        "ex4_3.toml",
        "ex5_1.toml",
        "ex5_2.toml",
        "cstr.toml",
    ] {
        let out = icgen().arg("verify").arg(example(f)).output().unwrap();
        let s = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{f}: {s}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(s.contains("certificate: holds"), "{f}: {s}");
    }
}

#[test]
fn verify_without_an_explicit_law_is_an_error() {
    let text = std::fs::read_to_string(example("ex4_1.toml"))
        .unwrap()
        .replace("explicit = true", "explicit = false");
    let path = write_tmp("implicit.toml", &text);
    let out = icgen().arg("verify").arg(&path).output().unwrap();
    // Asking to verify a law the file makes implicit is a usage error.
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no explicit law to verify"));
}

/// An implicit interpolating law with a saturated outer controller is emitted with the
/// embedded LP solver: the files it lists, the same bytes on a second run, a summary
/// that says what the code rests on.
#[test]
fn target_emits_an_implicit_saturated_law() {
    let text = std::fs::read_to_string(example("ex5_2.toml"))
        .unwrap()
        .replace("explicit = true", "explicit = false");
    let path = write_tmp("ex5_2-implicit.toml", &text);
    let dir = std::env::temp_dir().join(format!("icgen-cli-emit-lp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (target, files) in [
        ("c", vec!["ex5_2.h", "ex5_2.c"]),
        ("rust", vec!["ex5_2.rs"]),
    ] {
        let run = || {
            icgen()
                .args(["--target", target])
                .arg(&path)
                .arg("-o")
                .arg(&dir)
                .output()
                .unwrap()
        };
        let out = run();
        assert_eq!(
            out.status.code(),
            Some(0),
            "stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("implicit interpolating-lp law"), "{stdout}");
        assert!(stdout.contains("no certificate"), "{stdout}");
        let first: Vec<Vec<u8>> = files
            .iter()
            .map(|f| {
                assert!(stdout.contains(f), "{f} not listed in {stdout}");
                std::fs::read(dir.join(f)).unwrap()
            })
            .collect();
        assert!(String::from_utf8_lossy(&first[0]).contains("Certificate: NONE"));
        assert_eq!(run().status.code(), Some(0));
        for (f, bytes) in files.iter().zip(&first) {
            assert_eq!(&std::fs::read(dir.join(f)).unwrap(), bytes, "{f} changed");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Implicit MPC and QP-interpolation laws are emitted with the embedded QP solver: the
/// shipped implicit MPC of Sect. 7.2 in C, Ex. 4.4's implicit law in Rust, each summary
/// and banner saying what the code rests on and what the fallbacks give; an implicit MPC
/// with a polytopic U is emitted too, its banner saying how the safety net brings an
/// input into U.
#[test]
fn target_emits_implicit_qp_laws() {
    let dir = std::env::temp_dir().join(format!("icgen-cli-emit-qp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ex4_4 = write_tmp(
        "ex4_4-implicit.toml",
        &std::fs::read_to_string(example("ex4_4.toml"))
            .unwrap()
            .replace("explicit = true", "explicit = false"),
    );
    for (target, path, file, summary) in [
        (
            "c",
            example("sect7_2_mpc.toml"),
            "sect7_2_mpc.h",
            "implicit mpc law, QP of",
        ),
        (
            "rust",
            ex4_4,
            "ex4_4.rs",
            "implicit interpolating-qp law, QP of",
        ),
    ] {
        let out = icgen()
            .args(["--target", target])
            .arg(&path)
            .arg("-o")
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains(summary), "{stdout}");
        assert!(stdout.contains("working-set changes"), "{stdout}");
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        for part in [
            "Certificate: NONE",
            "  3  solver fallback",
            "  4  solver fallback",
        ] {
            assert!(text.contains(part), "{part:?} not in {file}");
        }
    }
    let text = std::fs::read_to_string(example("ex4_1_mpc.toml"))
        .unwrap()
        .replace("explicit = true", "explicit = false")
        .replace(
            "u = { lower = [-1], upper = [1] }",
            "u = { F = [[1.0], [-1.0]], g = [1.0, 1.0] }",
        );
    let path = write_tmp("mpc-polytope-u.toml", &text);
    let polytope = dir.join("polytope");
    let out = icgen()
        .args(["--target", "c"])
        .arg(&path)
        .arg("-o")
        .arg(&polytope)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let h = std::fs::read_to_string(polytope.join("ex4_1_mpc.h")).unwrap();
    assert!(h.contains("U is a polytope: \"clamped into U\""), "{h}");
    let c = std::fs::read_to_string(polytope.join("ex4_1_mpc.c")).unwrap();
    assert!(
        c.contains("#define EX4_1_MPC_ICGEN_N_U_ROWS 2u"),
        "the C has no rows of U"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The main job: `icgen --target c|rust LAW -o DIR` writes the files it lists, the same
/// bytes on a second run.
#[test]
fn target_c_and_rust_write_the_emitted_files() {
    let dir = std::env::temp_dir().join(format!("icgen-cli-emit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (target, files) in [
        ("c", vec!["ex4_1.h", "ex4_1.c"]),
        ("rust", vec!["ex4_1.rs"]),
    ] {
        let run = || {
            icgen()
                .args(["--target", target])
                .arg(example("ex4_1.toml"))
                .arg("-o")
                .arg(&dir)
                .output()
                .unwrap()
        };
        let out = run();
        assert_eq!(
            out.status.code(),
            Some(0),
            "stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains("11 regions") && stdout.contains("certificate holds"),
            "{stdout}"
        );
        let first: Vec<Vec<u8>> = files
            .iter()
            .map(|f| {
                assert!(
                    stdout.contains(&format!("{f} (")),
                    "{f} not listed in {stdout}"
                );
                std::fs::read(dir.join(f)).unwrap()
            })
            .collect();
        assert_eq!(run().status.code(), Some(0));
        for (f, bytes) in files.iter().zip(first) {
            assert_eq!(std::fs::read(dir.join(f)).unwrap(), bytes, "{f} changed");
        }
    }
    let h = std::fs::read_to_string(dir.join("ex4_1.h")).unwrap();
    for part in [
        "int ex4_1_eval(const ex4_1_real x[EX4_1_NX], ex4_1_real u[EX4_1_NU]);",
        "#define EX4_1_TREE_DEPTH",
        "Certificate: HOLDS",
        "SHA-256",
    ] {
        assert!(h.contains(part), "{part:?} not in the header");
    }
}

#[test]
fn target_refuses_implicit_laws_it_has_no_solver_for_and_needs_a_target() {
    // The implicit law with a vertex outer controller is emitted with vertex control's
    // LP (3.46) over the stored vertices, also with a polytopic U (its banner says how the
    // safety net brings an input into U).
    let text = std::fs::read_to_string(example("ex4_1.toml"))
        .unwrap()
        .replace("explicit = true", "explicit = false");
    let dir = std::env::temp_dir().join(format!("icgen-cli-implicit-{}", std::process::id()));
    let path = write_tmp("implicit-emit.toml", &text);
    let out = icgen()
        .args(["--target", "c"])
        .arg(&path)
        .arg("-o")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let h = std::fs::read_to_string(dir.join("ex4_1.h")).unwrap();
    for part in [
        "in its LP form (3.46)",
        "vertex_basis[EX4_1_NX];",
        "u = vertex control at x",
    ] {
        assert!(h.contains(part), "{part:?} not in the header");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let path = write_tmp(
        "implicit-emit-polytope-u.toml",
        &text.replace(
            "u = { lower = [-1], upper = [1] }",
            "u = { F = [[1.0], [-1.0]], g = [1.0, 1.0] }",
        ),
    );
    let out = icgen()
        .args(["--target", "c"])
        .arg(&path)
        .arg("-o")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let h = std::fs::read_to_string(dir.join("ex4_1.h")).unwrap();
    assert!(h.contains("U is a polytope: \"clamped into U\""), "{h}");
    let _ = std::fs::remove_dir_all(&dir);
    // The truck's implicit law in float: refused before its sets (they take seconds).
    let text =
        std::fs::read_to_string(example("truck.toml")).unwrap() + "\n[codegen]\nreal = \"float\"\n";
    let path = write_tmp("truck-float.toml", &text);
    let started = std::time::Instant::now();
    let out = icgen()
        .args(["--target", "rust"])
        .arg(&path)
        .arg("-o")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("codegen.real = \"double\""), "{stderr}");
    assert!(
        started.elapsed().as_secs() < 5,
        "refused after {:?}",
        started.elapsed()
    );
    assert!(!dir.exists(), "{} was created", dir.display());

    // A law file without --target or a subcommand is bad usage: exit 2, one line.
    let out = icgen().arg(example("ex4_1.toml")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--target"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");

    let out = icgen()
        .args(["--target", "fortran"])
        .arg(example("ex4_1.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// emit_coefficient on a vertex-control law (no c*) is an input error naming the key.
#[test]
fn emit_coefficient_without_a_coefficient_is_an_input_error() {
    let text = std::fs::read_to_string(example("ex3_4.toml")).unwrap()
        + "\n[codegen]\nemit_coefficient = true\n";
    let path = write_tmp("vertex-coefficient.toml", &text);
    let out = icgen().args(["--target", "c"]).arg(&path).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("codegen.emit_coefficient"), "{stderr}");
}

/// The two-level law's intermediate set C_s belongs to the sets stage: `icgen sets`
/// lists it and the JSON has it.
#[test]
fn sets_lists_the_intermediate_set_of_a_two_level_law() {
    let out = icgen()
        .arg("sets")
        .arg(example("ex4_3.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("intermediate set C_s = C_4 of the two-level law"),
        "{stdout}"
    );
    // icgen's C_4 has 12 vertices (the book prints 8; see tests/sets_plants.rs).
    assert!(stdout.contains("12 vertices"), "{stdout}");
    let out = icgen()
        .arg("sets")
        .arg(example("ex4_3.toml"))
        .args(["--json", "-"])
        .output()
        .unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["sets"]["c_s"]["horizon"], 4);
    assert_eq!(doc["sets"]["c_s"]["vertices"].as_array().unwrap().len(), 12);
}

/// A law whose certificate fails is listed with its failures, but `icgen law` exits 1
/// (it exited 0 after printing "certificate: FAILS", which read as a success; issue 19).
#[test]
fn law_exits_1_when_the_certificate_fails() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/hostile/loose-tolerances-uncertified-exit-0.toml");
    let out = icgen().arg("law").arg(&path).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stdout.contains("certificate: FAILS"), "{stdout}");
    assert!(stderr.contains("the certificate does not hold"), "{stderr}");
    let json = icgen()
        .args(["law", "--json", "-"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(json.status.code(), Some(1));
}

/// An input-output plant: `check` prints the realisation (A, B, D, C, T and X's bounds),
/// `sets --json` carries it, and `simulate` writes the outputs.
#[test]
fn input_output_plant_realisation_is_shown() {
    let out = icgen()
        .arg("check")
        .arg(example("ex6_1.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    for part in [
        "input-output plant (6.1): order s = 2, 1 output, 1 input, 1 coefficient set; nominal realisation (6.4)-(6.6)",
        "x = T z, z = [y(k); y(k-1); u(k-1)]",
        "T = [[1, 0, 0], [0, -1, 0.5]]",
        "A = [[2, 1], [-1, 0]], B = [[0.5], [0.5]]",
        "D = [[1], [0]]",
        "C = [[1, 0]]",
        "X by (6.10): 4 rows, x_1 in [-5, 5], x_2 in [-7.5, 7.5]",
    ] {
        assert!(stdout.contains(part), "missing {part:?} in\n{stdout}");
    }
    let out = icgen()
        .args(["sets", "--json", "-"])
        .arg(example("ex6_2.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &doc["realisation"];
    assert_eq!(r["kind"], "robust");
    assert_eq!(r["order"], 2);
    assert_eq!(r["A"].as_array().unwrap().len(), 2);
    assert_eq!(
        r["T"],
        serde_json::json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    );
    assert_eq!(r["X"]["b"].as_array().unwrap().len(), 6);
    let csv = std::env::temp_dir().join(format!("icgen-cli-io-{}.csv", std::process::id()));
    let out = icgen()
        .arg("simulate")
        .arg(example("ex6_1.toml"))
        .args(["--x0", "-0.1,7.4", "--steps", "5", "--csv"])
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("k,x1,x2,y1,u1,c"));
    // y = C x = x_1.
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[1], f[3], "{line}");
    }
    // `--csv -`: the same CSV on standard output in place of the summary, and no file
    // named "-" (run in a fresh folder, where one would appear).
    let dir = std::env::temp_dir().join(format!("icgen-cli-csv-stdout-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = icgen()
        .current_dir(&dir)
        .arg("simulate")
        .arg(example("ex6_1.toml"))
        .args(["--x0", "-0.1,7.4", "--steps", "5", "--csv", "-"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(String::from_utf8_lossy(&out.stdout), text);
    assert!(!dir.join("-").exists(), "a file named - was written");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Wording of the reports: an affine law's negative offset reads `x - 2.2148`, never
/// `x + -2.2148`, no number is printed as `-0.0000`, the certificate says which sign of
/// its margins is good, and one model vertex with a disturbance is not "1 model
/// vertices".
#[test]
fn reports_read_as_written_by_hand() {
    let out = icgen()
        .arg("law")
        .arg(example("ex4_1.toml"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains("+ -"), "{stdout}");
    assert!(!stdout.contains("-0.0000"), "{stdout}");
    assert!(stdout.contains("x - "), "{stdout}");
    // The margins are slacks: the text must say which sign is good, and say it right.
    assert!(stdout.contains(">= 0 where the law holds"), "{stdout}");
    let out = icgen()
        .arg("simulate")
        .arg(example("ex5_2.toml"))
        .args(["--x0", "1,1", "--steps", "3"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("; w uniform in W)"), "{stdout}");
    assert!(!stdout.contains("1 model vertices"), "{stdout}");
}

/// `check` runs the cheap controllability checks: a plant no gain can stabilise, and a
/// given gain that does not stabilise a model vertex, are warnings naming the vertex
/// and the key, and the verdict says so.
#[test]
fn check_warns_about_unstabilisable_plants_and_gains() {
    let path = write_tmp(
        "unstabilisable.toml",
        r#"
name = "unstabilisable"
[plant]
A = [[1.2, 0.0], [0.0, 1.0]]
B = [[0.0], [1.0]]
[constraints]
x = { lower = [-1, -1], upper = [1, 1] }
u = { lower = [-1], upper = [1] }
[inner]
gain = [[0.0, -0.5]]
[outer]
kind = "vertex"
horizon = 3
[law]
kind = "interpolating-lp"
"#,
    );
    let out = icgen().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    for part in [
        "unstabilisable: valid, with 2 warnings",
        "warning: model vertex 1: (A, B) is not stabilisable: the mode λ = 1.2000",
        "warning: inner.gain does not stabilise model vertex 1 (spectral radius of A + B K = 1.2000 >= 1)",
    ] {
        assert!(stdout.contains(part), "missing {part:?} in\n{stdout}");
    }
    let out = icgen()
        .arg("check")
        .arg(example("ex4_1.toml"))
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&out.stdout).contains("warning"));
}

/// A 4-state two-cart plant (ZOH of two unit masses and a unit spring, 0.1 s) whose C_1
/// (568 rows in R^4) has vertices the enumeration cannot reach (its floating-point
/// result fails its checks, and the exact rerun is estimated past its budget).
const TWO_CART: &str = r#"name = "twocart"
[plant]
A_c = [[0, 1, 0, 0], [-1, 0, 1, 0], [0, 0, 0, 1], [1, 0, -1, 0]]
B_c = [[0], [1], [0], [0]]
sample_time = 0.1
[constraints]
x = { lower = [-2, -1, -2, -1], upper = [2, 1, 2, 1] }
u = { lower = [-1], upper = [1] }
[inner]
lqr = { Q = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], R = [[1]] }
[outer]
kind = "vertex"
horizon = 1
[law]
kind = "interpolating-lp"
explicit = false
"#;

/// Vertex control over a C_N whose vertices are out of reach: the implicit law is
/// refused naming the set and the estimate, with advice that works (a saturated outer
/// controller needs no vertex), not `law.explicit = false` (it already is); `icgen sets`
/// lists the set without its vertices and says why.
#[test]
fn vertices_out_of_reach_get_advice_that_works() {
    let path = write_tmp("twocart.toml", TWO_CART);
    let dir = std::env::temp_dir().join(format!("icgen-cli-twocart-{}", std::process::id()));
    let out = icgen()
        .args(["--target", "c"])
        .arg(&path)
        .arg("-o")
        .arg(&dir)
        .output()
        .unwrap();
    // Exit 1, as for the other work budgets: the input is valid, the set out of reach.
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    for part in [
        "vertex control over C_1 (568 rows in R^4) needs its vertices",
        "the rerun in exact arithmetic would take about",
        "use outer.kind = \"saturated\"",
        "shorter outer.horizon",
    ] {
        assert!(stderr.contains(part), "{part:?} not in {stderr}");
    }
    assert!(!stderr.contains("law.explicit = false"), "{stderr}");
    assert!(!dir.exists());
    let out = icgen().arg("sets").arg(&path).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout
            .contains("C_1 (C_1 != C_2): 568 rows (vertices not listed: too complex to enumerate"),
        "{stdout}"
    );
    assert!(
        stdout.contains("--vertices never skips the attempt"),
        "{stdout}"
    );
}

/// The vertices of a 2-state set are listed in cyclic order (counter-clockwise from the
/// lexicographically smallest): consecutive vertices, and the last and the first, share
/// a row of the set, so a plot can join them as they come.
#[test]
fn planar_vertices_are_listed_in_cyclic_order() {
    let out = icgen()
        .args(["sets", "--json", "-"])
        .arg(example("ex4_1.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for name in ["omega_max", "c_n"] {
        let set = &v["sets"][name];
        let rows: Vec<(Vec<f64>, f64)> = set["A"]
            .as_array()
            .unwrap()
            .iter()
            .zip(set["b"].as_array().unwrap())
            .map(|(a, b)| {
                let a: Vec<f64> = a
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect();
                (a, b.as_f64().unwrap())
            })
            .collect();
        let vertices: Vec<Vec<f64>> = set["vertices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                p.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect();
        assert!(vertices.len() >= 6, "{name}");
        let on = |(a, b): &(Vec<f64>, f64), p: &[f64]| {
            (a[0] * p[0] + a[1] * p[1] - b).abs() <= 1e-6 * (1.0 + b.abs())
        };
        for i in 0..vertices.len() {
            let (p, q) = (&vertices[i], &vertices[(i + 1) % vertices.len()]);
            assert!(
                rows.iter().any(|r| on(r, p) && on(r, q)),
                "{name}: vertices {i} and the next share no row: {p:?} {q:?}"
            );
        }
        // Counter-clockwise: a positive signed area.
        let area: f64 = (0..vertices.len())
            .map(|i| {
                let (p, q) = (&vertices[i], &vertices[(i + 1) % vertices.len()]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum();
        assert!(area > 0.0, "{name}: signed area {area}");
    }
}

/// `icgen init` writes a commented law.toml that checks, builds a certified law and
/// emits C; it refuses to overwrite without --force; `-` writes the same text to
/// standard output; and the alternatives it shows as comments are valid when
/// uncommented (a given gain, a continuous-time plant, a disturbance).
#[test]
fn init_writes_a_valid_commented_template() {
    let dir = std::env::temp_dir().join(format!("icgen-init-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("law.toml");
    let _ = std::fs::remove_file(&file);
    let out = icgen()
        .args(["init", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(
        text.lines().filter(|l| l.starts_with('#')).count() > 40,
        "{text}"
    );
    for args in [
        vec!["check"],
        vec!["law"],
        vec!["--target", "c", "-o", dir.to_str().unwrap()],
    ] {
        let mut a = args.clone();
        a.insert(
            if a[0] == "--target" { 2 } else { 1 },
            file.to_str().unwrap(),
        );
        let out = icgen().args(&a).output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{a:?}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(dir.join("my_law.c").exists());
    let header = std::fs::read_to_string(dir.join("my_law.h")).unwrap();
    assert!(
        header.contains(" * Signals: x[0] position [m], x[1] velocity [m/s]; u[0] force [N]"),
        "the banner names the signals"
    );

    // The template's [signals] name the CSV columns and label the pictures.
    let csv = dir.join("run.csv");
    let svg = dir.join("run.svg");
    let out = icgen()
        .args([
            "simulate",
            file.to_str().unwrap(),
            "--x0",
            "5,-2",
            "--steps",
            "10",
            "--csv",
            csv.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(doc.lines().next(), Some("k,position,velocity,force,c"));
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.contains("position [m]") && picture.contains("force [N]"));
    let out = icgen()
        .args(["check", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout)
        .contains("signals: x = position [m], velocity [m/s]; u = force [N]"));

    let out = icgen()
        .args(["init", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    let out = icgen()
        .args(["init", file.to_str().unwrap(), "--force"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let out = icgen().args(["init", "-"]).output().unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stdout), text);

    for (what, from, to) in [
        (
            "a given gain",
            "lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }\n# gain = [[-0.5, -1.0]]",
            "gain = [[-0.5, -1.0]]",
        ),
        (
            "a continuous-time plant",
            "A = [[1.0, 1.0], [0.0, 1.0]]\nB = [[1.0], [0.3]]",
            "",
        ),
        ("a disturbance", "# w = { lower", "w = { lower"),
        (
            "an operating point",
            "# [operating_point]\n# x = [0.0, 0.0]\n# u = [0.0]\n# model = \"deviation\"",
            "[operating_point]\nx = [0.0, 0.0]\nu = [0.0]\nmodel = \"deviation\"",
        ),
    ] {
        assert!(text.contains(from), "{what}: {from}");
        let mut edited = text.replace(from, to);
        if what == "a continuous-time plant" {
            edited = edited
                .replace("# A_c = ", "A_c = ")
                .replace("# B_c = ", "B_c = ")
                .replace("# sample_time = ", "sample_time = ");
        }
        let f = write_tmp(&format!("init_{}.toml", what.replace(' ', "_")), &edited);
        let out = icgen()
            .args(["check", f.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{what}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// Bad `[signals]` are refused with the key named: a wrong count, a name that is not an
/// identifier, a duplicate name (also one that differs only in case), a unit with a quote, outputs without plant.C, and state
/// names for an input–output plant.
#[test]
fn bad_signals_are_named() {
    let base = std::fs::read_to_string(example("ex4_1.toml")).unwrap();
    for (signals, key) in [
        ("x = [{ name = \"p\" }]", "signals.x"),
        ("u = [{ name = \"2f\" }]", "signals.u[1].name"),
        (
            "x = [{ name = \"p\" }, { name = \"p\" }]",
            "signals.x[2].name",
        ),
        // Upper-case index constants in the emitted code: names differ without case.
        (
            "x = [{ name = \"pos\" }, { name = \"Pos\" }]",
            "signals.x[2].name",
        ),
        (
            "u = [{ name = \"f\", unit = \"N'\\\"\" }]",
            "signals.u[1].unit",
        ),
        ("y = [{ name = \"y\" }]", "signals.y"),
    ] {
        let f = write_tmp(
            "bad_signals.toml",
            &format!("{base}\n[signals]\n{signals}\n"),
        );
        let out = icgen()
            .args(["check", f.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{signals}: {err}");
        assert!(err.contains(key), "{signals}: {err}");
    }
    let io = std::fs::read_to_string(example("ex6_1.toml")).unwrap();
    let f = write_tmp(
        "io_signals.toml",
        &format!("{io}\n[signals]\nx = [{{ name = \"a\" }}, {{ name = \"b\" }}]\n"),
    );
    let out = icgen()
        .args(["check", f.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("signals.x") && err.contains("input–output"),
        "{err}"
    );
}

/// The implicit two-level law (Ex. 4.3 with `law.explicit = false`) is emitted for every
/// target, the summary naming the law, and simulated in process: c*(0) is that of the
/// explicit law's run, 1.9999.
#[test]
fn target_emits_and_simulate_runs_the_implicit_two_level_law() {
    let text = std::fs::read_to_string(example("ex4_3.toml"))
        .unwrap()
        .replace("explicit = true", "explicit = false");
    let path = write_tmp("ex4_3-implicit.toml", &text);
    let dir = std::env::temp_dir().join(format!("icgen-cli-two-level-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (target, files) in [
        ("c", vec!["ex4_3.h", "ex4_3.c"]),
        ("rust", vec!["ex4_3.rs"]),
        ("st", vec!["ex4_3.st"]),
    ] {
        let out = icgen()
            .args(["--target", target])
            .arg(&path)
            .arg("-o")
            .arg(&dir)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{target}: {stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            stdout.contains("implicit interpolating-two-level law"),
            "{target}: {stdout}"
        );
        for f in files {
            assert!(dir.join(f).is_file(), "{target}: no {f}");
        }
    }
    let header = std::fs::read_to_string(dir.join("ex4_3.h")).unwrap();
    assert!(header.contains("LP (4.39)") && header.contains("LP (4.40)"));
    let out = icgen()
        .args([
            "simulate",
            "--law",
            "implicit",
            "--x0",
            "-2,3.3284",
            "--steps",
            "30",
        ])
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("with the implicit law"), "{stdout}");
    assert!(stdout.contains("c*(  0..): 1.9999"), "{stdout}");
    assert!(stdout.contains("non-increasing"), "{stdout}");
}
