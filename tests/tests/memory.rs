//! Every emitted C law under AddressSanitizer + UndefinedBehaviorSanitizer and under
//! valgrind memcheck, through the driver of `runtime-c/test/driver.c`, on random,
//! vertex, facet, outside and non-finite states; the outputs must also equal the
//! in-process law.

use std::io::Write;
use std::process::{Command, Stdio};

use icgen_equivalence::implicit::{DomainStates, LpReference, VertexReference};
use icgen_equivalence::implicit_qp::QpReference;
use icgen_equivalence::points::{Reference, States};
use icgen_equivalence::{
    driver, law, lp_driver, qp_driver, vertex_driver, Driver, EmittedLaw, LpLaw, LpWarm, QpLaw,
    QpWarm, DRIVERS, LP_DRIVERS, QP_DRIVERS, VERTEX_DRIVERS,
};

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

/// The stdout of a driver built with ASan and UBSan on `input`; fails on any report.
fn sanitized_output(d: &Driver, input: &str) -> String {
    let (ok, stdout, stderr) = run(&[d.sanitized], input);
    assert!(
        ok && stderr.is_empty(),
        "{}: sanitizer report:\n{stderr}",
        d.name
    );
    stdout
}

/// The stdout of a plain driver under valgrind memcheck on `input`; fails on any report.
fn valgrind_output(d: &Driver, input: &str) -> String {
    let found = Command::new("valgrind").arg("--version").output().is_ok();
    assert!(
        found,
        "valgrind is not installed; run scripts/install-system-deps.sh (make test does)"
    );
    let (ok, stdout, stderr) = run(
        &[
            "valgrind",
            "--quiet",
            "--error-exitcode=99",
            "--leak-check=full",
            "--errors-for-leak-kinds=all",
            d.plain,
        ],
        input,
    );
    assert!(
        ok && stderr.is_empty(),
        "{}: valgrind report:\n{stderr}",
        d.name
    );
    stdout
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
    check_output(d.name, &xs, &sanitized_output(d, &input));
}

/// The law's plain driver under valgrind memcheck: no report, the right outputs.
fn emitted_c_is_clean_under_valgrind(l: &EmittedLaw) {
    let d = driver(l.name);
    let (xs, input) = states(d.name);
    check_output(d.name, &xs, &valgrind_output(d, &input));
}

/// States for one implicit law, as the LP driver reads them: sequences (separated by an
/// empty line, each warm-started from its own start) of random domain states, a closed
/// loop's worth of nearby states, states outside the domain, and non-finite ones.
fn lp_states(r: &dyn DomainStates, count: usize) -> (Vec<Vec<Vec<f64>>>, String) {
    let mut sequences: Vec<Vec<Vec<f64>>> = Vec::new();
    let random: Vec<Vec<f64>> = r
        .random_states(count, 21)
        .iter()
        .map(|x| x.as_slice().to_vec())
        .collect();
    // Two sequences of random states: the second starts from a fresh workspace.
    let (first, second) = random.split_at(random.len() / 2);
    sequences.push(first.to_vec());
    sequences.push(second.to_vec());
    // States close to one another along a ray (warm starts with few pivots).
    let ray: Vec<Vec<f64>> = (0..50)
        .map(|k| {
            r.ray_states(1, 5, 0.999 - 0.01 * k as f64)[0]
                .as_slice()
                .to_vec()
        })
        .collect();
    sequences.push(ray);
    let mut odd: Vec<Vec<f64>> = r
        .outside_states(3)
        .iter()
        .take(60)
        .map(|x| x.as_slice().to_vec())
        .collect();
    odd.extend(r.non_finite_states());
    sequences.push(odd);
    let input: String = sequences
        .iter()
        .map(|seq| {
            seq.iter()
                .map(|x| format_state(x) + "\n")
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n");
    (sequences, input)
}

/// The LP driver's printed outputs ("status c pivots u...") equal the emitted C called
/// in process with the same warm starts.
fn check_lp_output(l: &LpLaw, sequences: &[Vec<Vec<f64>>], stdout: &str) {
    let mut lines = stdout.lines();
    for seq in sequences {
        let mut warm = LpWarm::default();
        for x in seq {
            let line = lines
                .next()
                .unwrap_or_else(|| panic!("{}: the driver printed too few lines", l.name));
            let mut it = line.split_whitespace();
            let status: i32 = it.next().unwrap().parse().unwrap();
            let c: f64 = it.next().unwrap().parse().unwrap();
            let pivots: u32 = it.next().unwrap().parse().unwrap();
            let u: Vec<f64> = it.map(|v| v.parse().unwrap()).collect();
            let direct = (l.c_eval)(x, &mut warm);
            assert_eq!(
                (status, c, pivots, u),
                (direct.status, direct.c, direct.pivots, direct.u),
                "{}: at {x:?}",
                l.name
            );
        }
    }
    assert!(
        lines.next().is_none(),
        "{}: the driver printed too many lines",
        l.name
    );
}

/// The implicit law's driver built with ASan and UBSan: no report, the right outputs.
fn emitted_lp_c_is_clean_under_asan_and_ubsan(l: &LpLaw) {
    let (sequences, input) = lp_states(LpReference::get(l.toml), 2000);
    check_lp_output(l, &sequences, &sanitized_output(lp_driver(l.name), &input));
}

/// The implicit law's plain driver under valgrind memcheck: no report, the right outputs.
fn emitted_lp_c_is_clean_under_valgrind(l: &LpLaw) {
    let (sequences, input) = lp_states(LpReference::get(l.toml), 300);
    check_lp_output(l, &sequences, &valgrind_output(lp_driver(l.name), &input));
}

/// The implicit vertex law's driver (the LP driver: its workspace has `pivots` too)
/// built with ASan and UBSan: no report, the right outputs.
fn emitted_vertex_c_is_clean_under_asan_and_ubsan(l: &LpLaw) {
    let (sequences, input) = lp_states(VertexReference::get(l.toml), 2000);
    check_lp_output(
        l,
        &sequences,
        &sanitized_output(vertex_driver(l.name), &input),
    );
}

/// The implicit vertex law's plain driver under valgrind memcheck: no report, the right
/// outputs.
fn emitted_vertex_c_is_clean_under_valgrind(l: &LpLaw) {
    let (sequences, input) = lp_states(VertexReference::get(l.toml), 300);
    check_lp_output(
        l,
        &sequences,
        &valgrind_output(vertex_driver(l.name), &input),
    );
}

/// States for one implicit QP law, as the QP driver reads them: two sequences of random
/// domain states, a closed loop's worth of nearby states, states outside the domain and
/// non-finite ones; the first state of each sequence is also evaluated with a null
/// workspace (a "null" line before it).
fn qp_states(l: &QpLaw, count: usize) -> (Vec<Vec<Vec<f64>>>, String) {
    let r = QpReference::get(l.toml);
    let random: Vec<Vec<f64>> = r
        .random_states(count, 21)
        .iter()
        .map(|x| x.as_slice().to_vec())
        .collect();
    let (first, second) = random.split_at(random.len() / 2);
    let x0 = r.random_states(1, 5)[0].clone();
    let ray: Vec<Vec<f64>> = (0..50)
        .map(|k| (&x0 * (1.0 - 0.02 * k as f64)).as_slice().to_vec())
        .collect();
    let mut odd: Vec<Vec<f64>> = r
        .outside_states(3)
        .iter()
        .take(60)
        .map(|x| x.as_slice().to_vec())
        .collect();
    odd.extend(r.non_finite_states());
    let sequences = vec![first.to_vec(), second.to_vec(), ray, odd];
    let input: String = sequences
        .iter()
        .map(|seq| {
            let mut text = String::from("null\n");
            text += &format_state(&seq[0]);
            text += "\n";
            text + &seq
                .iter()
                .map(|x| format_state(x) + "\n")
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n");
    (sequences, input)
}

/// The QP driver's printed outputs ("status iterations u...") equal the emitted C called
/// in process with the same workspaces (the null-workspace call first).
fn check_qp_output(l: &QpLaw, sequences: &[Vec<Vec<f64>>], stdout: &str) {
    let mut lines = stdout.lines();
    let mut next = |x: &[f64]| -> (i32, u32, Vec<f64>) {
        let line = lines
            .next()
            .unwrap_or_else(|| panic!("{}: the driver printed too few lines at {x:?}", l.name));
        let mut it = line.split_whitespace();
        let status: i32 = it.next().unwrap().parse().unwrap();
        let iterations: u32 = it.next().unwrap().parse().unwrap();
        (status, iterations, it.map(|v| v.parse().unwrap()).collect())
    };
    for seq in sequences {
        let null = (l.c_null)(&seq[0]);
        assert_eq!(
            next(&seq[0]),
            (null.status, 0, null.u),
            "{}: null workspace",
            l.name
        );
        let mut warm = QpWarm::default();
        for x in seq {
            let direct = (l.c_eval)(x, &mut warm);
            assert_eq!(
                next(x),
                (direct.status, direct.iterations, direct.u),
                "{}: at {x:?}",
                l.name
            );
        }
    }
}

/// The implicit QP law's driver built with ASan and UBSan: no report, the right outputs.
fn emitted_qp_c_is_clean_under_asan_and_ubsan(l: &QpLaw) {
    let (sequences, input) = qp_states(l, 2000);
    check_qp_output(l, &sequences, &sanitized_output(qp_driver(l.name), &input));
}

/// The implicit QP law's plain driver under valgrind memcheck: no report, the right
/// outputs.
fn emitted_qp_c_is_clean_under_valgrind(l: &QpLaw) {
    let (sequences, input) = qp_states(l, 300);
    check_qp_output(l, &sequences, &valgrind_output(qp_driver(l.name), &input));
}

icgen_equivalence::include_per_law_tests!();

mod lp_asan_ubsan {
    use super::*;
    per_lp_law_tests!(emitted_lp_c_is_clean_under_asan_and_ubsan);
}

mod lp_valgrind {
    use super::*;
    per_lp_law_tests!(emitted_lp_c_is_clean_under_valgrind);
}

mod vertex_asan_ubsan {
    use super::*;
    per_vertex_law_tests!(emitted_vertex_c_is_clean_under_asan_and_ubsan);
}

mod vertex_valgrind {
    use super::*;
    per_vertex_law_tests!(emitted_vertex_c_is_clean_under_valgrind);
}

mod qp_asan_ubsan {
    use super::*;
    per_qp_law_tests!(emitted_qp_c_is_clean_under_asan_and_ubsan);
}

mod qp_valgrind {
    use super::*;
    per_qp_law_tests!(emitted_qp_c_is_clean_under_valgrind);
}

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
    assert_eq!(LP_DRIVERS.len(), icgen_equivalence::LP_LAWS.len());
    assert_eq!(VERTEX_DRIVERS.len(), icgen_equivalence::VERTEX_LAWS.len());
    let vertex: Vec<&str> = VERTEX_DRIVERS.iter().map(|d| d.name).collect();
    assert_eq!(
        vertex,
        ["ex3_4_implicit", "vertex_diamond", "random3_vertex_law"]
    );
    assert_eq!(QP_DRIVERS.len(), icgen_equivalence::QP_LAWS.len());
}
