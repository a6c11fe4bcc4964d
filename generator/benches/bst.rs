//! Point-location tree benchmarks (release): `cargo bench -p icgen --bench bst`.
//! For each example with an explicit law: regions, distinct laws, hyperplanes, tree depth,
//! nodes, table bytes, build time, and the per-call cost of the tree walk in Rust (plus
//! the walk with the affine law, and the sequential region search for comparison).

use std::path::PathBuf;
use std::time::Instant;

use icgen::bst::Tree;
use icgen::control::ProblemLaw;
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
    println!(
        "| example | regions | distinct laws | hyperplanes (distinct / in tree) | depth | nodes (internal) | table bytes | build, ms | walk, ns/call | walk + law, ns/call | sequential search, ns/call |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for file in [
        "ex4_1.toml",
        "ex4_3.toml",
        "ex5_1.toml",
        "ex5_2.toml",
        "ex2_4.toml",
        "cstr.toml",
        "ex3_4.toml",
        "ex2_3.toml",
    ] {
        let path = root.join(file);
        if !path.exists() {
            continue;
        }
        let p = load_problem(&path).expect("example must validate");
        let s = ProblemSets::compute(&p).unwrap();
        let l = ProblemLaw::compute(&p, &s).unwrap();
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

        let verts = law.domain.vertices(&p.tol).unwrap();
        let lo: Vec<f64> = (0..p.nx)
            .map(|i| verts.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min))
            .collect();
        let hi: Vec<f64> = (0..p.nx)
            .map(|i| verts.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max))
            .collect();
        let mut rng = SplitMix64::new(1);
        let mut xs: Vec<DVector<f64>> = Vec::new();
        while xs.len() < 4000 {
            let x = DVector::from_fn(p.nx, |i, _| rng.range(lo[i], hi[i]));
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
            std::hint::black_box(law.laws[k].eval(x));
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
            r.table_bytes,
        );
    }
}
