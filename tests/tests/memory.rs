//! Every emitted C law under AddressSanitizer + UndefinedBehaviorSanitizer and under
//! valgrind memcheck, through the driver of `runtime-c/test/driver.c`, on random,
//! vertex, facet, outside and non-finite states; the outputs must also equal the
//! in-process law.

use std::io::Write;
use std::process::{Command, Stdio};

use icgen_equivalence::points::{Reference, States};
use icgen_equivalence::{driver, law, EmittedLaw, DRIVERS};

fn format_state(x: &[f64]) -> String {
    x.iter()
        .map(|v| {
            if v.is_nan() {
                "nan".to_string()
            } else if v.is_infinite() {
                if *v > 0.0 { "inf" } else { "-inf" }.to_string()
            } else {
                format!("{v:e}")
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn run(program: &[&str], input: &str) -> (bool, String, String) {
    let mut child = Command::new(program[0])
        .args(&program[1..])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {program:?}: {e}"));
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// States for one law (a subset of the equivalence suite's: memcheck is slow).
fn states(name: &str) -> (Vec<Vec<f64>>, String) {
    let l = law(name);
    let r = Reference::compute(l.toml);
    let s = States::new(&r, 11);
    let mut xs: Vec<Vec<f64>> = s
        .random
        .iter()
        .take(500)
        .map(|x| x.as_slice().to_vec())
        .collect();
    xs.extend(s.vertices.iter().map(|x| x.as_slice().to_vec()));
    xs.extend(s.facets.iter().map(|x| x.as_slice().to_vec()));
    xs.extend(s.outside.iter().map(|x| x.as_slice().to_vec()));
    xs.extend(s.non_finite.iter().cloned());
    let input: String = xs.iter().map(|x| format_state(x) + "\n").collect();
    (xs, input)
}

/// The driver's printed outputs equal the emitted code called in process.
fn check_output(name: &str, xs: &[Vec<f64>], stdout: &str) {
    let l = law(name);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines.len(),
        xs.len(),
        "{name}: driver printed {} lines",
        lines.len()
    );
    for (x, line) in xs.iter().zip(lines) {
        let mut it = line.split_whitespace();
        let status: i32 = it.next().unwrap().parse().unwrap();
        let u: Vec<f64> = it.map(|v| v.parse().unwrap()).collect();
        let direct = (l.c_eval)(x);
        assert_eq!(status, direct.status, "{name}: status at {x:?}");
        for (a, b) in u.iter().zip(&direct.u) {
            // The driver reads the state back from 17 significant digits: the same
            // double, so the same output (floats are rounded the same way).
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "{name}: u at {x:?}: {a} vs {b}"
            );
        }
    }
}

/// The law's driver built with ASan and UBSan: no report, the right outputs.
fn emitted_c_is_clean_under_asan_and_ubsan(l: &EmittedLaw) {
    let d = driver(l.name);
    let (xs, input) = states(d.name);
    let (ok, stdout, stderr) = run(&[d.sanitized], &input);
    assert!(
        ok && stderr.is_empty(),
        "{}: sanitizer report:\n{stderr}",
        d.name
    );
    check_output(d.name, &xs, &stdout);
}

/// The law's plain driver under valgrind memcheck: no report, the right outputs.
fn emitted_c_is_clean_under_valgrind(l: &EmittedLaw) {
    let found = Command::new("valgrind").arg("--version").output().is_ok();
    assert!(
        found,
        "valgrind is not installed; run scripts/install-system-deps.sh (make test does)"
    );
    let d = driver(l.name);
    let (xs, input) = states(d.name);
    let (ok, stdout, stderr) = run(
        &[
            "valgrind",
            "--quiet",
            "--error-exitcode=99",
            "--leak-check=full",
            "--errors-for-leak-kinds=all",
            d.plain,
        ],
        &input,
    );
    assert!(
        ok && stderr.is_empty(),
        "{}: valgrind report:\n{stderr}",
        d.name
    );
    check_output(d.name, &xs, &stdout);
}

icgen_equivalence::include_per_law_tests!();

mod asan_ubsan {
    use super::*;
    per_law_tests!(emitted_c_is_clean_under_asan_and_ubsan);
}

mod valgrind {
    use super::*;
    per_law_tests!(emitted_c_is_clean_under_valgrind);
}

/// Every law has a driver.
#[test]
fn every_law_has_a_driver() {
    assert_eq!(DRIVERS.len(), icgen_equivalence::LAWS.len());
}
