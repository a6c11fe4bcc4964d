//! Control-law benchmarks (release): `cargo bench -p icgen --bench law`.
//! For each example with an explicit law: the time from the validated problem to the
//! certified explicit law (sets, law, merging, certificate), the region counts, and the
//! per-call cost of the in-process explicit evaluation (sequential region search)
//! against the implicit interpolation LP. Then the Sect. 7.2 pipeline stage by stage,
//! from the problem to the point-location tree.
//!
//! `cargo bench -p icgen --bench law -- examples` or `-- sect7_2` runs one table only.

use std::path::PathBuf;
use std::time::Instant;

use icgen::bst::Tree;
use icgen::control::{explicit_saturated_law, implicit_interpolating_control, ProblemLaw};
use icgen::pwa::certify;
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::OuterController;
use icgen::spec::{load_problem, LawKind};
use icgen::testing::SplitMix64;
use nalgebra::DVector;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let only = |name: &str| {
        let picked = ["examples", "sect7_2"];
        !args.iter().any(|a| picked.contains(&a.as_str())) || args.iter().any(|a| a == name)
    };
    if only("examples") {
        examples();
    }
    if only("examples") && only("sect7_2") {
        println!();
    }
    if only("sect7_2") {
        sect7_2();
    }
}

fn examples() {
    println!("| example | regions (before merging) | law from problem, ms | explicit eval, µs/call | implicit LP, µs/call |");
    println!("|---|---:|---:|---:|---:|");
    // Every shipped example with an explicit interpolating law of at most 3 states
    // (Sect. 7.2 has its own stage table below).
    for path in icgen::testing::examples() {
        let file = path.file_name().unwrap().to_string_lossy().to_string();
        let p = load_problem(&path).expect("example must validate");
        let interpolating = matches!(
            p.law.kind,
            LawKind::InterpolatingLp | LawKind::InterpolatingTwoLevel { .. }
        );
        if !(p.law.explicit && interpolating && p.nx() <= 3) {
            continue;
        }
        let times: Vec<f64> = (0..7)
            .map(|_| {
                let t0 = Instant::now();
                let s = ProblemSets::compute(&p, &Silent).unwrap();
                ProblemLaw::compute(&p, &s).unwrap();
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        let s = ProblemSets::compute(&p, &Silent).unwrap();
        let l = ProblemLaw::compute(&p, &s).unwrap();
        let law = l.explicit.as_ref().expect("explicit law");
        let domain = l.domain(&p).clone();
        // Random states of the domain by rejection from its bounding box.
        let lo: Vec<f64> = (0..p.nx())
            .map(|i| {
                domain
                    .vertices(&p.tol)
                    .unwrap()
                    .iter()
                    .map(|v| v[i])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let hi: Vec<f64> = (0..p.nx())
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
            let x = DVector::from_fn(p.nx(), |i, _| rng.range(lo[i], hi[i]));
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
        let implicit = if let Some(mpc) = &l.mpc {
            // The implicit MPC: one QP per state, warm-started from the previous one.
            let v = median(
                (0..3)
                    .map(|_| {
                        let t0 = Instant::now();
                        let mut warm = Vec::new();
                        for x in &xs {
                            if let Ok(step) = mpc.control(x, &warm, &p.tol) {
                                warm = std::hint::black_box(step).active;
                            }
                        }
                        t0.elapsed().as_secs_f64() * 1e6 / xs.len() as f64
                    })
                    .collect(),
            );
            format!("{v:.2} (QP)")
        } else if let (Some(outer), None) = (&l.outer, &l.intermediate) {
            let v = median(
                (0..3)
                    .map(|_| {
                        let t0 = Instant::now();
                        for x in &xs {
                            std::hint::black_box(
                                implicit_interpolating_control(
                                    outer,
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

/// The Sect. 7.2 law (4 states, Ω_s with 326 vertices) stage by stage, median of 3 runs.
fn sect7_2() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/sect7_2.toml");
    let p = load_problem(&path).expect("example must validate");
    let tol = p.tol;
    let Some(OuterController::Saturated { gain, .. }) = &p.outer else {
        panic!("sect7_2.toml has a saturated outer controller");
    };
    let u_box = p.system.u_box().expect("sect7_2.toml has a box U");
    let mut stages: Vec<Vec<f64>> = vec![Vec::new(); 6];
    let mut labels = Vec::new();
    for _ in 0..3 {
        let mut clock = Instant::now();
        let mut lap = |k: usize, stages: &mut Vec<Vec<f64>>| {
            stages[k].push(clock.elapsed().as_secs_f64() * 1e3);
            clock = Instant::now();
        };
        let t0 = Instant::now();
        let s = ProblemSets::compute(&p, &Silent).unwrap();
        lap(0, &mut stages);
        let omega_s = &s.omega_s.as_ref().expect("Ω_s").set;
        let unmerged = explicit_saturated_law(
            omega_s,
            gain,
            &u_box.lower,
            &u_box.upper,
            &s.omega_max.set,
            &s.inner_gain,
            &tol,
        )
        .unwrap();
        lap(1, &mut stages);
        let merged = unmerged.merged(&tol).unwrap();
        lap(2, &mut stages);
        // As `ProblemLaw::compute`: merged regions lose c*, the unmerged law proves it.
        let c = certify(&merged, &unmerged, &p.system, &tol).unwrap();
        assert!(c.holds(), "the Sect. 7.2 certificate must hold");
        lap(3, &mut stages);
        let tree = Tree::build(&merged, &tol).unwrap();
        lap(4, &mut stages);
        stages[5].push(t0.elapsed().as_secs_f64() * 1e3);
        let r = tree.report();
        labels = vec![
            format!(
                "sets (Ω_max, Ω_s: {} vertices)",
                omega_s.vertices(&tol).unwrap().len()
            ),
            format!("explicit law ({} regions)", unmerged.regions.len()),
            format!("merging ({} regions)", merged.regions.len()),
            format!("certificate ({} vertex checks)", c.checks),
            format!(
                "point-location tree (depth {}, {} nodes)",
                r.depth, r.n_nodes
            ),
            "total".to_string(),
        ];
    }
    println!("| Sect. 7.2 stage | median ms |");
    println!("|---|---:|");
    for (label, times) in labels.iter().zip(stages) {
        println!("| {label} | {:.0} |", median(times));
    }
}
