//! Point-location tree benchmarks (release): `cargo bench -p icgen --bench bst`.
//! For each example with an explicit law: regions, distinct laws, hyperplanes, tree depth,
//! nodes, table bytes, build time, and the per-call cost of the tree walk in Rust (plus
//! the walk with the affine law, and the sequential region search for comparison).

use std::time::Instant;

use icgen::bst::Tree;
use icgen::codegen::{generate, Target};
use icgen::control::ProblemLaw;
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::load_problem;
use icgen::testing::{examples, SplitMix64};
use nalgebra::DVector;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    println!(
        "| example | regions | distinct laws | hyperplanes (distinct / in tree) | depth | nodes (internal) | table bytes | build, ms | walk, ns/call | walk + law, ns/call | sequential search, ns/call |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    // Every shipped example with an explicit law of at most 3 states (the 4-state Sect. 7.2
    // tree has its own stage table in the `law` benchmark).
    for path in examples() {
        let file = path.file_name().unwrap().to_string_lossy().to_string();
        let p = load_problem(&path).expect("example must validate");
        if !p.law.explicit || p.nx() > 3 {
            continue;
        }
        let s = ProblemSets::compute(&p, &Silent).unwrap();
        let Ok(l) = ProblemLaw::compute(&p, &s) else {
            continue;
        };
        let Some(law) = l.explicit.as_ref() else {
            continue;
        };
        let build_ms = median(
            (0..5)
                .map(|_| {
                    let t0 = Instant::now();
                    std::hint::black_box(Tree::build(law, &p.tol).unwrap());
                    t0.elapsed().as_secs_f64() * 1e3
                })
                .collect(),
        );
        let tree = Tree::build(law, &p.tol).unwrap();
        let r = tree.report();
        let source = std::fs::read(&path).unwrap();
        let table_bytes = generate(&p, &source, &l, &tree, Target::C, false)
            .unwrap()
            .table_bytes;

        let verts = law.domain.vertices(&p.tol).unwrap();
        let lo: Vec<f64> = (0..p.nx())
            .map(|i| verts.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min))
            .collect();
        let hi: Vec<f64> = (0..p.nx())
            .map(|i| verts.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max))
            .collect();
        let mut rng = SplitMix64::new(1);
        let mut xs: Vec<DVector<f64>> = Vec::new();
        while xs.len() < 4000 {
            let x = DVector::from_fn(p.nx(), |i, _| rng.range(lo[i], hi[i]));
            if law.domain.contains_point(&x, &p.tol) {
                xs.push(x);
            }
        }
        let per_call = |f: &dyn Fn(&DVector<f64>)| {
            median(
                (0..21)
                    .map(|_| {
                        let t0 = Instant::now();
                        for x in &xs {
                            f(x);
                        }
                        t0.elapsed().as_secs_f64() * 1e9 / xs.len() as f64
                    })
                    .collect(),
            )
        };
        let walk = per_call(&|x| {
            std::hint::black_box(tree.eval(std::hint::black_box(x.as_slice())));
        });
        let walk_law = per_call(&|x| {
            let k = tree.eval(std::hint::black_box(x.as_slice()));
            std::hint::black_box(law.input(k, x));
        });
        let sequential = per_call(&|x| {
            std::hint::black_box(law.eval(std::hint::black_box(x), &p.tol));
        });
        println!(
            "| `{file}` | {} | {} | {} / {} | {} | {} ({}) | {} | {build_ms:.1} | {walk:.0} | {walk_law:.0} | {sequential:.0} |",
            r.n_regions,
            r.n_used_laws,
            r.n_distinct_hyperplanes,
            r.n_used_hyperplanes,
            r.depth,
            r.n_nodes,
            r.n_internal,
            table_bytes,
        );
    }
}
