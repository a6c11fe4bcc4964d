//! Per-call cost of the emitted C (gcc -O2, double), release: `cargo bench -p
//! icgen-equivalence --bench emitted`. For each law: regions, tree depth, table bytes,
//! the median time per call of the emitted C (through its bindgen binding, over 10,000
//! random domain states, median of 51 passes), its instructions per call counted by
//! callgrind on the law's driver (the difference of two runs with different repeat
//! counts, so reading the input does not count), and in the same run the in-process
//! sequential region search and the in-process implicit LP.
//!
//! Then the implicit laws (the truck, and the 2-state implicit law of Ex. 5.2 as the
//! Ex. 4.1-sized case): the emitted C's embedded LP per call, warm-started along closed
//! loops up to Ω_max (every step solves an LP with c* > 0) and cold at random domain
//! states with c* > 0, the slowest cold state, instructions per call (callgrind on the LP
//! driver), and in the same run the in-process LP (4.10).
//!
//! Then the implicit QP laws (MPC of Ex. 4.1 with N = 14 and of Sect. 7.2 with N = 17,
//! the QP interpolations of Ex. 4.4 and Ex. 5.4): the emitted C's embedded QP per call,
//! warm-started along nominal closed loops from random domain states and cold at random
//! domain states, the slowest cold state, instructions per call (callgrind on the QP
//! driver), and in the same run the in-process `PreparedQp` warm and cold.
//! Then the interpolations over ellipsoids (Ex. 4.6, Ex. 5.6, the truck): the emitted
//! C's decomposition method (the scalar root-finding of two ellipsoids, the barrier
//! method of three) per call at random states of the hull outside E(P_1) (every call
//! iterates), its Newton steps, and in the same run the in-process method and Clarabel.
//! `ICGEN_BENCH_IMPLICIT_ONLY=1` runs only the implicit laws, `ICGEN_BENCH_QP_ONLY=1`
//! only the QP and ellipsoid laws, `ICGEN_BENCH_ELLIPSOID_ONLY=1` only the ellipsoid laws.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use icgen::codegen::{generate, Target};
use icgen_equivalence::implicit::LpReference;
use icgen_equivalence::implicit_qp::QpReference;
use icgen_equivalence::points::{Reference, States};
use icgen_equivalence::{
    LpLaw, LpWarm, QpLaw, QpWarm, DRIVERS, ELLIPSOID_LAWS, LAWS, LP_DRIVERS, LP_LAWS, QP_DRIVERS,
    QP_LAWS,
};
use nalgebra::DVector;

const PASSES: usize = 51;

/// An emitted law's C over a state sequence (see `LpLaw::c_run`, `QpLaw::c_run`).
type CRun = fn(&[f64], &[bool], bool) -> f64;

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
    if std::env::var_os("ICGEN_BENCH_ELLIPSOID_ONLY").is_some() {
        ellipsoid_laws();
        return;
    }
    let qp_only = std::env::var_os("ICGEN_BENCH_QP_ONLY").is_some();
    if std::env::var_os("ICGEN_BENCH_IMPLICIT_ONLY").is_none() && !qp_only {
        explicit_laws();
    }
    if !qp_only {
        implicit_laws();
    }
    implicit_qp_laws();
    ellipsoid_laws();
}

/// The interpolations over ellipsoids: the emitted C per call at 2,000 random hull
/// states outside E(P_1) (convex combinations of boundary points, pulled in by 0.999),
/// median of the passes, next to the in-process method (`control_embedded`) and Clarabel.
fn ellipsoid_laws() {
    use icgen::control::ProblemLaw;
    use icgen::model::Rescale;
    use icgen::sets::{ProblemSets, Silent};
    use icgen::testing::SplitMix64;
    println!();
    println!(
        "| interpolation over ellipsoids | controllers s | emitted C, µs/call: median, fastest pass | method | Newton steps: mean, max | in-process method, µs/call | in-process Clarabel, µs/call |"
    );
    println!("|---|---:|---:|---|---:|---:|---:|");
    for l in ELLIPSOID_LAWS {
        let p = icgen::spec::load_problem(std::path::Path::new(l.toml)).unwrap();
        let sets = ProblemSets::compute(&p, &Silent).unwrap();
        let law = ProblemLaw::compute(&p, &sets).unwrap();
        let e = law.ellipsoid_interpolation.expect("an ellipsoid law");
        let scaled = e.rescale(&sets.units);
        let factors: Vec<_> = e
            .hull()
            .shapes()
            .iter()
            .map(|m| m.clone().cholesky().unwrap().l())
            .collect();
        let mut rng = SplitMix64::new(0xe11);
        let mut xs: Vec<DVector<f64>> = Vec::new();
        while xs.len() < 2000 {
            let w: Vec<f64> = factors
                .iter()
                .map(|_| -rng.uniform().max(1e-300).ln())
                .collect();
            let total: f64 = w.iter().sum();
            let mut x = DVector::zeros(l.nx);
            for (f, wi) in factors.iter().zip(&w) {
                x += f * rng.unit_vector(l.nx) * (wi / total);
            }
            x *= 0.999;
            if e.hull().gauge(0, &x) > 1.0 {
                xs.push(x);
            }
        }
        let steps: Vec<u32> = xs.iter().map(|x| (l.c_eval)(x.as_slice()).steps).collect();
        let mean_steps = steps.iter().map(|s| f64::from(*s)).sum::<f64>() / steps.len() as f64;
        let max_steps = steps.iter().copied().max().unwrap_or(0);
        let mut u = vec![0.0; l.nu];
        let passes: Vec<f64> = (0..PASSES)
            .map(|_| {
                let t0 = Instant::now();
                for x in &xs {
                    // SAFETY: x has NX entries and u has NU, as the prototype requires.
                    let s = unsafe { (l.c_raw)(std::hint::black_box(x.as_ptr()), u.as_mut_ptr()) };
                    std::hint::black_box((s, &u));
                }
                t0.elapsed().as_secs_f64() * 1e6 / xs.len() as f64
            })
            .collect();
        let fastest = passes.iter().copied().fold(f64::INFINITY, f64::min);
        let c_us = median(passes);
        let t0 = Instant::now();
        for x in &xs {
            std::hint::black_box(scaled.control_embedded(&sets.units.state(x)).ok());
        }
        let method_us = t0.elapsed().as_secs_f64() * 1e6 / xs.len() as f64;
        let some = &xs[..200];
        let t0 = Instant::now();
        for x in some {
            std::hint::black_box(e.control(x, &p.tol).ok());
        }
        let clarabel_us = t0.elapsed().as_secs_f64() * 1e6 / some.len() as f64;
        println!(
            "| {} | {} | {c_us:.3}, {fastest:.3} | {} | {mean_steps:.1}, {max_steps} | {method_us:.2} | {clarabel_us:.1} |",
            l.name,
            l.s,
            if l.s == 2 { "scalar (two ellipsoids)" } else { "barrier" }
        );
    }
}

/// The explicit laws.
fn explicit_laws() {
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

/// States of closed loops through the emitted C of an implicit law, from near the
/// boundary along random rays, up to the step that enters Ω_max (where the law needs no
/// LP): the sequences a warm-started controller meets. Flattened, with the sequence
/// starts.
fn lp_trajectories(l: &LpLaw, r: &LpReference, count: usize) -> (Vec<f64>, Vec<bool>) {
    let p = &r.problem;
    let v = &p.system.model().vertices()[0];
    let mut states = Vec::new();
    let mut starts = Vec::new();
    for x0 in r.ray_states(count, 99, 0.999) {
        let mut x = x0;
        let mut warm = LpWarm::default();
        for step in 0..400 {
            let out = (l.c_eval)(x.as_slice(), &mut warm);
            if out.status != 0 || out.c <= 0.0 {
                break;
            }
            states.extend(x.iter().copied());
            starts.push(step == 0);
            x = &v.a * &x + &v.b * DVector::from_vec(out.u);
        }
    }
    (states, starts)
}

/// µs per call of the emitted C over `states` (warm along the sequences, or cold): the
/// median and the fastest of the passes (on a shared machine the fastest is the figure
/// that repeats).
fn lp_time(run: CRun, states: &[f64], starts: &[bool], cold: bool) -> (f64, f64) {
    let n = starts.len().max(1) as f64;
    let passes: Vec<f64> = (0..PASSES)
        .map(|_| {
            let t0 = Instant::now();
            std::hint::black_box(run(std::hint::black_box(states), starts, cold));
            t0.elapsed().as_secs_f64() * 1e6 / n
        })
        .collect();
    let fastest = passes.iter().copied().fold(f64::INFINITY, f64::min);
    (median(passes), fastest)
}

/// The slowest state: per state the fastest of 5 timed cold calls, then the largest.
fn lp_worst_cold(run: CRun, nx: usize, states: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for x in states.chunks_exact(nx) {
        let best = (0..5)
            .map(|_| {
                let t0 = Instant::now();
                std::hint::black_box(run(std::hint::black_box(x), &[true], true));
                t0.elapsed().as_secs_f64() * 1e6
            })
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(best);
    }
    worst
}

/// Instructions per call of the LP driver (callgrind; two repeat counts).
fn lp_instructions(driver: &str, input: &str, calls: usize, cold: bool) -> String {
    let run = |repeat: usize| {
        let mut args = vec!["--tool=callgrind", "--callgrind-out-file=/dev/null", driver];
        let repeat = repeat.to_string();
        args.push(&repeat);
        if cold {
            args.push("cold");
        }
        let mut child = Command::new("valgrind")
            .args(&args)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .ok()?;
        child.stdin.take()?.write_all(input.as_bytes()).ok()?;
        let out = child.wait_with_output().ok()?;
        let stderr = String::from_utf8_lossy(&out.stderr);
        let line = stderr.lines().find(|l| l.contains("Collected :"))?;
        line.split(':').nth(1)?.trim().parse::<f64>().ok()
    };
    match (run(1), run(3)) {
        (Some(a), Some(b)) => format!("{:.0}", (b - a) / (2.0 * calls as f64)),
        _ => "n/a (valgrind missing)".to_string(),
    }
}

/// The driver's input: one state per line, an empty line between sequences.
fn lp_input(nx: usize, states: &[f64], starts: &[bool]) -> String {
    let mut s = String::new();
    for (x, &start) in states.chunks_exact(nx).zip(starts) {
        if start && !s.is_empty() {
            s.push('\n');
        }
        s += &x
            .iter()
            .map(|v| format!("{v:e}"))
            .collect::<Vec<_>>()
            .join(" ");
        s.push('\n');
    }
    s
}

/// The implicit laws: the shipped examples' and the 2-state implicit variants of Ex. 5.2
/// (saturated outer controller) and Ex. 4.1 (vertex control's LP (3.46) as well).
fn implicit_laws() {
    println!();
    println!(
        "| implicit law | LP rows × variables | cap | emitted C warm, µs/call: median, fastest pass (pivots) | emitted C cold, µs/call: median, fastest pass (pivots) | cold, slowest state µs | instructions/call warm | instructions/call cold | in-process LP, µs/call |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for l in LP_LAWS.iter().filter(|l| {
        l.toml.contains("/examples/") || ["ex5_2_implicit", "ex4_1_implicit"].contains(&l.name)
    }) {
        let r = LpReference::get(l.toml);
        let m = &r.emission;
        let (warm_states, warm_starts) = lp_trajectories(l, r, 30);
        let cold: Vec<f64> = r
            .random_states(2000, 5)
            .iter()
            .filter(|x| r.implicit(x).c > 0.0)
            .flat_map(|x| x.iter().copied().collect::<Vec<f64>>())
            .collect();
        let cold_starts = vec![true; cold.len() / l.nx];
        // Mean pivots per call, of LP (4.10) and (with a vertex outer controller, after
        // a "+") of vertex control's LP.
        let pivots = |states: &[f64], starts: &[bool], cold: bool| {
            let mut warm = LpWarm::default();
            let (mut total, mut vertex) = (0u64, 0u64);
            for (x, &start) in states.chunks_exact(l.nx).zip(starts) {
                if cold || start {
                    warm = LpWarm::default();
                }
                let out = (l.c_eval)(x, &mut warm);
                total += out.pivots as u64;
                vertex += out.vertex_pivots as u64;
            }
            let calls = starts.len().max(1) as f64;
            if r.vertex.is_some() {
                format!("{:.2} + {:.2}", total as f64 / calls, vertex as f64 / calls)
            } else {
                format!("{:.2}", total as f64 / calls)
            }
        };
        let warm_us = lp_time(l.c_run, &warm_states, &warm_starts, false);
        let cold_us = lp_time(l.c_run, &cold, &cold_starts, true);
        let worst = lp_worst_cold(l.c_run, l.nx, &cold);
        let driver = LP_DRIVERS.iter().find(|d| d.name == l.name).unwrap().plain;
        let warm_instr = lp_instructions(
            driver,
            &lp_input(l.nx, &warm_states, &warm_starts),
            warm_starts.len(),
            false,
        );
        let cold_instr = lp_instructions(
            driver,
            &lp_input(l.nx, &cold, &cold_starts),
            cold_starts.len(),
            true,
        );
        let sample: Vec<DVector<f64>> = cold
            .chunks_exact(l.nx)
            .take(500)
            .map(DVector::from_column_slice)
            .collect();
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
            "| {} | {} × {} | {} | {:.2}, {:.2} ({}) | {:.2}, {:.2} ({}) | {worst:.2} | {warm_instr} | {cold_instr} | {lp_us:.1} |",
            l.name,
            m.n_rows,
            m.nz,
            m.iteration_cap,
            warm_us.0,
            warm_us.1,
            pivots(&warm_states, &warm_starts, false),
            cold_us.0,
            cold_us.1,
            pivots(&cold, &cold_starts, true),
        );
        println!(
            "<!-- {}: warm over {} steps of {} closed loops up to Ω_max, cold over {} random domain states with c* > 0 -->",
            l.name,
            warm_starts.len(),
            warm_starts.iter().filter(|s| **s).count(),
            cold_starts.len()
        );
    }
}

/// States of nominal closed loops through the emitted C of an implicit QP law from random
/// domain states (`steps` each, or until the QP is infeasible): the sequences a
/// warm-started controller meets. Flattened, with the sequence starts.
fn qp_trajectories(
    l: &QpLaw,
    r: &QpReference,
    count: usize,
    steps: usize,
) -> (Vec<f64>, Vec<bool>) {
    let v = &r.problem.system.model().vertices()[0];
    let mut states = Vec::new();
    let mut starts = Vec::new();
    for x0 in r.random_states(count, 99) {
        let mut x = x0;
        let mut warm = QpWarm::default();
        for step in 0..steps {
            let out = (l.c_eval)(x.as_slice(), &mut warm);
            if out.status != 0 {
                break;
            }
            states.extend(x.iter().copied());
            starts.push(step == 0);
            x = &v.a * &x + &v.b * DVector::from_vec(out.u);
        }
    }
    (states, starts)
}

/// µs per call of the in-process law (PreparedQp) over a state sequence, warm-started
/// along it (or cold): the median of 5 passes.
fn in_process_qp_time(
    r: &QpReference,
    nx: usize,
    states: &[f64],
    starts: &[bool],
    cold: bool,
) -> f64 {
    let xs: Vec<DVector<f64>> = states
        .chunks_exact(nx)
        .map(DVector::from_column_slice)
        .collect();
    median(
        (0..5)
            .map(|_| {
                let mut active: Vec<usize> = Vec::new();
                let t0 = Instant::now();
                for (x, &start) in xs.iter().zip(starts) {
                    if cold || start {
                        active.clear();
                    }
                    if let Ok(s) = r.implicit(x, &active) {
                        active = s.active;
                    }
                }
                t0.elapsed().as_secs_f64() * 1e6 / xs.len().max(1) as f64
            })
            .collect(),
    )
}

/// The implicit QP laws: Ex. 4.1 MPC (N = 14), Sect. 7.2 MPC (N = 17), Ex. 4.4 and
/// Ex. 5.4 QP interpolation.
fn implicit_qp_laws() {
    println!();
    println!(
        "| implicit QP law | QP rows × variables | cap | emitted C warm, µs/call: median, fastest pass (changes) | emitted C cold, µs/call: median, fastest pass (changes) | cold, slowest state µs | instructions/call warm | instructions/call cold | in-process PreparedQp warm, cold µs/call |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in [
        "ex4_1_mpc_implicit",
        "sect7_2_mpc",
        "ex4_4_implicit",
        "ex5_4_implicit",
    ] {
        let Some(l) = QP_LAWS.iter().find(|l| l.name == name) else {
            continue;
        };
        let r = QpReference::get(l.toml);
        let m = &r.emission;
        let (warm_states, warm_starts) = qp_trajectories(l, r, 30, 40);
        let cold: Vec<f64> = r
            .random_states(2000, 5)
            .iter()
            .flat_map(|x| x.iter().copied().collect::<Vec<f64>>())
            .collect();
        let cold_starts = vec![true; cold.len() / l.nx];
        let changes = |states: &[f64], starts: &[bool], cold: bool| {
            let mut warm = QpWarm::default();
            let mut total = 0u64;
            for (x, &start) in states.chunks_exact(l.nx).zip(starts) {
                if cold || start {
                    warm = QpWarm::default();
                }
                total += (l.c_eval)(x, &mut warm).iterations as u64;
            }
            total as f64 / starts.len().max(1) as f64
        };
        let warm_us = lp_time(l.c_run, &warm_states, &warm_starts, false);
        let cold_us = lp_time(l.c_run, &cold, &cold_starts, true);
        let worst = lp_worst_cold(l.c_run, l.nx, &cold);
        let driver = QP_DRIVERS.iter().find(|d| d.name == l.name).unwrap().plain;
        let warm_instr = lp_instructions(
            driver,
            &lp_input(l.nx, &warm_states, &warm_starts),
            warm_starts.len(),
            false,
        );
        let cold_instr = lp_instructions(
            driver,
            &lp_input(l.nx, &cold, &cold_starts),
            cold_starts.len(),
            true,
        );
        let in_warm = in_process_qp_time(r, l.nx, &warm_states, &warm_starts, false);
        let in_cold = in_process_qp_time(r, l.nx, &cold, &cold_starts, true);
        println!(
            "| {} | {} × {} | {} | {:.2}, {:.2} ({:.2}) | {:.2}, {:.2} ({:.2}) | {worst:.2} | {warm_instr} | {cold_instr} | {in_warm:.2}, {in_cold:.2} |",
            l.name,
            m.n_rows,
            m.nz,
            m.iteration_cap,
            warm_us.0,
            warm_us.1,
            changes(&warm_states, &warm_starts, false),
            cold_us.0,
            cold_us.1,
            changes(&cold, &cold_starts, true),
        );
        println!(
            "<!-- {}: warm over {} steps of {} nominal closed loops from random domain states, cold over {} random domain states -->",
            l.name,
            warm_starts.len(),
            warm_starts.iter().filter(|s| **s).count(),
            cold_starts.len()
        );
    }
}
