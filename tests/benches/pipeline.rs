//! The whole pipeline per example, release: `cargo bench -p icgen-equivalence --bench
//! pipeline`. For every shipped example with an explicit law: the time of each stage,
//! the peak memory, regions before and after merging, tree depth and table bytes.
//!
//! Each example runs in a child process (this binary, re-invoked with
//! `ICGEN_PIPELINE_ONE=<law.toml>`), so its peak resident memory (VmHWM) is its own.
//! Stages: `sets` = `ProblemSets::compute`; `law` = `ProblemLaw::compute`, which
//! includes merging and the certificate — both are also timed on their own by running
//! them again on the computed law; `tree` = `Tree::build` of the emitted law; `emit` =
//! `codegen::generate` for C (emission law, tree, tables, rendering).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use icgen::bst::Tree;
use icgen::codegen::{generate, EmissionLaw, Target};
use icgen::control::ProblemLaw;
use icgen::pwa::verify;
use icgen::sets::ProblemSets;
use icgen::spec::load_problem;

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
    let sets = ProblemSets::compute(&p).unwrap();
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
        println!("| `{name}` | implicit law | | | | | | | | | | |");
        return;
    };
    let t0 = Instant::now();
    if p.law.merge {
        std::hint::black_box(unmerged.merged(&p.tol).unwrap());
    }
    let t_merge = ms(t0);
    let model = ProblemSets::model_pairs(&p);
    let dist = ProblemSets::disturbance(&p).unwrap();
    let t0 = Instant::now();
    std::hint::black_box(verify(explicit, &model, &p.u, dist.as_ref(), &p.tol).unwrap());
    let t_cert = ms(t0);
    let emission = EmissionLaw::build(&p, &law).unwrap();
    let t0 = Instant::now();
    let tree = Tree::build(&emission.law, &p.tol).unwrap();
    let t_tree = ms(t0);
    let source = std::fs::read(path).unwrap();
    let t0 = Instant::now();
    let g = generate(&p, &source, &law, Target::C, false).unwrap();
    let t_emit = ms(t0);
    println!(
        "| `{name}` | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {} ({}) | {} | {} |",
        t_sets + t_law + t_emit,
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

fn main() {
    if let Some(path) = std::env::var_os("ICGEN_PIPELINE_ONE") {
        one(Path::new(&path));
        return;
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    println!(
        "| example | total, ms | sets, ms | law, ms | merge, ms | certificate, ms | tree, ms | emit, ms | peak memory, MiB | regions (before merging) | tree depth | table bytes |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let me = std::env::current_exe().unwrap();
    for path in files {
        let p = load_problem(&path).unwrap();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if !p.law.explicit {
            println!("| `{name}` | implicit law (law.explicit = false) | | | | | | | | | | |");
            continue;
        }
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
