//! Control-law benchmarks (release): `cargo bench -p icgen --bench law`.
//! For each example with an explicit law: the time from the validated problem to the
//! certified explicit law (sets, law, merging, certificate), the region counts, and the
//! per-call cost of the in-process explicit evaluation (sequential region search)
//! against the implicit interpolation LP.

use std::path::PathBuf;
use std::time::Instant;

use icgen::control::{implicit_interpolating_control, ProblemLaw};
use icgen::sets::ProblemSets;
use icgen::spec::load_problem;
use icgen::testing::SplitMix64;
use nalgebra::DVector;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    println!("| example | regions (before merging) | law from problem, ms | explicit eval, µs/call | implicit LP, µs/call |");
    println!("|---|---:|---:|---:|---:|");
    for file in [
        "ex4_1.toml",
        "ex4_3.toml",
        "ex5_1.toml",
        "ex5_2.toml",
        "ex2_4.toml",
        "cstr.toml",
    ] {
        let path = root.join(file);
        if !path.exists() {
            continue;
        }
        let p = load_problem(&path).expect("example must validate");
        let times: Vec<f64> = (0..7)
            .map(|_| {
                let t0 = Instant::now();
                let s = ProblemSets::compute(&p).unwrap();
                ProblemLaw::compute(&p, &s).unwrap();
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        let s = ProblemSets::compute(&p).unwrap();
        let l = ProblemLaw::compute(&p, &s).unwrap();
        let law = l.explicit.as_ref().expect("explicit law");
        let domain = l.outer.set().clone();
        // Random states of the domain by rejection from its bounding box.
        let lo: Vec<f64> = (0..p.nx)
            .map(|i| {
                domain
                    .vertices(&p.tol)
                    .unwrap()
                    .iter()
                    .map(|v| v[i])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let hi: Vec<f64> = (0..p.nx)
            .map(|i| {
                domain
                    .vertices(&p.tol)
                    .unwrap()
                    .iter()
                    .map(|v| v[i])
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        let mut rng = SplitMix64::new(1);
        let mut xs = Vec::new();
        while xs.len() < 2000 {
            let x = DVector::from_fn(p.nx, |i, _| rng.range(lo[i], hi[i]));
            if domain.contains_point(&x, &p.tol) {
                xs.push(x);
            }
        }
        let explicit = median(
            (0..5)
                .map(|_| {
                    let t0 = Instant::now();
                    for x in &xs {
                        std::hint::black_box(law.eval(x, &p.tol));
                    }
                    t0.elapsed().as_secs_f64() * 1e6 / xs.len() as f64
                })
                .collect(),
        );
        let implicit = if l.intermediate.is_none() {
            let v = median(
                (0..3)
                    .map(|_| {
                        let t0 = Instant::now();
                        for x in &xs {
                            std::hint::black_box(
                                implicit_interpolating_control(
                                    &l.outer,
                                    &s.omega_max.set,
                                    &s.inner_gain,
                                    x,
                                    &p.tol,
                                )
                                .ok(),
                            );
                        }
                        t0.elapsed().as_secs_f64() * 1e6 / xs.len() as f64
                    })
                    .collect(),
            );
            format!("{v:.2}")
        } else {
            "two-level: see tests".into()
        };
        println!(
            "| `{file}` | {} ({}) | {:.1} | {explicit:.3} | {implicit} |",
            law.regions.len(),
            law.regions_before_merge,
            median(times)
        );
    }
}
