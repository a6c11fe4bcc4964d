//! Per-call cost of the emitted C (gcc -O2, double), release: `cargo bench -p
//! icgen-equivalence --bench emitted`. For each law: regions, tree depth, table bytes,
//! the median time per call of the emitted C (through its bindgen binding, over 10,000
//! random domain states, median of 51 passes), its instructions per call counted by
//! callgrind on the law's driver (the difference of two runs with different repeat
//! counts, so reading the input does not count), and in the same run the in-process
//! sequential region search and the in-process implicit LP.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use icgen::codegen::{generate, Target};
use icgen_equivalence::points::{Reference, States};
use icgen_equivalence::{DRIVERS, LAWS};

const PASSES: usize = 51;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Instructions executed by `program REPEAT < input`, from callgrind's summary.
fn instructions(program: &str, repeat: usize, input: &str) -> Option<f64> {
    let mut child = Command::new("valgrind")
        .args([
            "--tool=callgrind",
            "--callgrind-out-file=/dev/null",
            program,
        ])
        .arg(repeat.to_string())
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .ok()?;
    child.stdin.take()?.write_all(input.as_bytes()).ok()?;
    let out = child.wait_with_output().ok()?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = stderr.lines().find(|l| l.contains("Collected :"))?;
    line.split(':').nth(1)?.trim().parse().ok()
}

fn main() {
    println!(
        "| law | regions | tree depth | table bytes | emitted C, ns/call | emitted C, instructions/call | sequential search, ns/call | implicit LP, µs/call |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    // Every shipped example's law (the variants exercise options, not speed).
    for l in LAWS
        .iter()
        .filter(|l| l.toml.contains("/examples/") && !l.float)
    {
        let name = l.name;
        let r = Reference::compute(l.toml);
        let states = States::new(&r, 5);
        let xs: Vec<Vec<f64>> = states
            .random
            .iter()
            .map(|x| x.as_slice().to_vec())
            .collect();
        let report = r.tree.report();

        let eval = l.c_raw.expect("benchmarked laws are double");
        let mut u = vec![0.0; l.nu];
        let c_ns = median(
            (0..PASSES)
                .map(|_| {
                    let t0 = Instant::now();
                    for x in &xs {
                        // SAFETY: x has NX entries and u has NU, as the prototype requires.
                        let s = unsafe { eval(std::hint::black_box(x.as_ptr()), u.as_mut_ptr()) };
                        std::hint::black_box((s, &u));
                    }
                    t0.elapsed().as_secs_f64() * 1e9 / xs.len() as f64
                })
                .collect(),
        );
        let table_bytes = generate(&r.problem, &r.source, &r.law, &r.tree, Target::C, false)
            .unwrap()
            .table_bytes;

        let input: String = xs
            .iter()
            .map(|x| {
                x.iter()
                    .map(|v| format!("{v:e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        let driver = DRIVERS.iter().find(|d| d.name == name).unwrap();
        let per_call = match (
            instructions(driver.plain, 1, &input),
            instructions(driver.plain, 6, &input),
        ) {
            (Some(a), Some(b)) => format!("{:.0}", (b - a) / (5.0 * xs.len() as f64)),
            _ => "n/a (valgrind missing)".to_string(),
        };

        let tol = &r.problem.tol;
        let law_in_process = r.emitted();
        let seq_ns = median(
            (0..5)
                .map(|_| {
                    let t0 = Instant::now();
                    for x in &states.random {
                        std::hint::black_box(law_in_process.eval(std::hint::black_box(x), tol));
                    }
                    t0.elapsed().as_secs_f64() * 1e9 / states.random.len() as f64
                })
                .collect(),
        );
        let sample: Vec<_> = states.random.iter().take(2000).collect();
        let lp_us = median(
            (0..3)
                .map(|_| {
                    let t0 = Instant::now();
                    for x in &sample {
                        std::hint::black_box(r.implicit(x));
                    }
                    t0.elapsed().as_secs_f64() * 1e6 / sample.len() as f64
                })
                .collect(),
        );
        println!(
            "| {name} | {} | {} | {} | {c_ns:.1} | {per_call} | {seq_ns:.0} | {lp_us:.1} |",
            report.n_regions, report.depth, table_bytes
        );
    }
}
