//! The whole pipeline per example, release: `cargo bench -p icgen-equivalence --bench
//! pipeline`. For every shipped example with an explicit law: the time of each stage,
//! the peak memory, regions before and after merging, tree depth and table bytes.
//!
//! Each example runs in a child process (this binary, re-invoked with
//! `ICGEN_PIPELINE_ONE=<law.toml>`), so its peak resident memory (VmHWM) is its own.
//! Stages: `sets` = `ProblemSets::compute`; `law` = `ProblemLaw::compute`, which
//! includes merging and the certificate — both are also timed on their own by running
//! them again on the computed law; `tree` = `Tree::build` of the emitted law (with the
//! per-leaf domain rows); `emit` = `codegen::generate` for C (tables and rendering).
//!
//! Examples with an implicit law (law.explicit = false) get their sets and law stages and
//! the implicit LP (4.10) per step: a 200-step closed loop from 0.98 times the domain's
//! support point along (1, …, 1), each LP with c* > 0 timed again on its own (fastest of
//! 5 solves per state; median and worst over the states).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use icgen::bst::Tree;
use icgen::codegen::{generate, Target};
use icgen::control::{implicit_interpolating_control, ProblemLaw};
use icgen::pwa::certify;
use icgen::sets::{ProblemSets, Silent};
use icgen::sim::ClosedLoop;
use icgen::spec::load_problem;
use nalgebra::DVector;

fn ms(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Runs the pipeline on one example and prints its table row.
fn one(path: &Path) {
    let name = path.file_stem().unwrap().to_string_lossy();
    let p = load_problem(path).unwrap();
    let t0 = Instant::now();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let t_sets = ms(t0);
    let t0 = Instant::now();
    let law = match ProblemLaw::compute(&p, &sets) {
        Ok(l) => l,
        Err(e) => {
            let text = e.to_string();
            let short = text.split(';').next().unwrap_or(&text).replace('|', "/");
            println!("| `{name}` | no explicit law: {short} | | | | | | | | | | |");
            return;
        }
    };
    let t_law = ms(t0);
    let (Some(unmerged), Some(explicit)) = (&law.unmerged, &law.explicit) else {
        implicit_row(&name, &p, &sets, &law, t_sets, t_law);
        return;
    };
    let t0 = Instant::now();
    if p.law.merge {
        std::hint::black_box(unmerged.merged(&p.tol).unwrap());
    }
    let t_merge = ms(t0);
    let t0 = Instant::now();
    std::hint::black_box(certify(explicit, unmerged, &p.system, &p.tol).unwrap());
    let t_cert = ms(t0);
    let t0 = Instant::now();
    let tree = Tree::build(explicit, &p.tol).unwrap();
    let t_tree = ms(t0);
    let source = std::fs::read(path).unwrap();
    let t0 = Instant::now();
    let g = generate(&p, &source, &law, &tree, Target::C, false).unwrap();
    let t_emit = ms(t0);
    println!(
        "| `{name}` | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {} ({}) | {} | {} |",
        t_sets + t_law + t_tree + t_emit,
        t_sets,
        t_law,
        t_merge,
        t_cert,
        t_tree,
        t_emit,
        peak_rss_mib(),
        explicit.regions.len(),
        explicit.regions_before_merge,
        tree.depth,
        g.table_bytes
    );
}

/// The row of an example with an implicit law: sets and law stages, and the LP per step.
fn implicit_row(
    name: &str,
    p: &icgen::Problem,
    sets: &ProblemSets,
    law: &ProblemLaw,
    t_sets: f64,
    t_law: f64,
) {
    let tol = &p.tol;
    let cl = ClosedLoop::try_new(p, sets, law, None).unwrap();
    let ones = DVector::from_element(p.nx(), 1.0);
    let (_, far) = cl.domain().support(&ones, tol).unwrap();
    let x0 = far * 0.98;
    let run = cl.run(x0.as_slice(), 200, 1).unwrap();
    let c = run.c.as_ref().expect("an interpolating law has c*");
    let mut per_step: Vec<f64> = Vec::new();
    for (x, c) in run.x.iter().zip(c) {
        if *c <= tol.feasibility() {
            continue;
        }
        let x = DVector::from_column_slice(x);
        // The fastest of 5 solves: the LP's own cost, without the machine's other load.
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t0 = Instant::now();
            std::hint::black_box(
                implicit_interpolating_control(
                    law.outer.as_ref().unwrap(),
                    &sets.omega_max.set,
                    &sets.inner_gain,
                    &x,
                    tol,
                )
                .unwrap(),
            );
            best = best.min(t0.elapsed().as_secs_f64() * 1e6);
        }
        per_step.push(best);
    }
    per_step.sort_by(f64::total_cmp);
    let outer_rows = law.outer.as_ref().unwrap().set().n_rows();
    println!(
        "| `{name}` | {:.1} | {:.1} | {:.1} | implicit law: LP (4.10) per step {:.0} µs median, {:.0} µs worst over the {} steps with c* > 0 ({} + {} rows; {}) | | | | {:.0} | | | |",
        t_sets + t_law,
        t_sets,
        t_law,
        per_step.get(per_step.len() / 2).copied().unwrap_or(f64::NAN),
        per_step.last().copied().unwrap_or(f64::NAN),
        per_step.len(),
        outer_rows,
        sets.omega_max.set.n_rows(),
        if run.admissible() { "no violations" } else { "VIOLATIONS" },
        peak_rss_mib(),
    );
}

fn main() {
    if let Some(path) = std::env::var_os("ICGEN_PIPELINE_ONE") {
        one(Path::new(&path));
        return;
    }
    let files = icgen::testing::examples();
    println!(
        "| example | total, ms | sets, ms | law, ms | merge, ms | certificate, ms | tree, ms | emit, ms | peak memory, MiB | regions (before merging) | tree depth | table bytes |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let me = std::env::current_exe().unwrap();
    for path in files {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let out = Command::new(&me)
            .env("ICGEN_PIPELINE_ONE", &path)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        match stdout.lines().find(|l| l.starts_with('|')) {
            Some(row) if out.status.success() => println!("{row}"),
            _ => panic!(
                "{name}: the pipeline failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            ),
        }
    }
}
