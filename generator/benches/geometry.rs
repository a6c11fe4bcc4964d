//! Geometry benchmarks: `cargo bench --bench geometry` prints one markdown table row per
//! case (median of repeated runs, plain `std::time::Instant`).

use std::time::Instant;

use icgen::geometry::{convex_hull, Polytope};
use icgen::testing::{random_halfspaces, random_points, SplitMix64};
use icgen::Tol;

/// Median wall time in milliseconds of `runs` calls of `f`.
fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

/// Vertex enumeration of a random polytope with `m` half-spaces in `R^n`.
pub fn bench_vertices(n: usize, m: usize, runs: usize) -> (usize, f64) {
    let tol = Tol::default();
    let mut rng = SplitMix64::new(42 + n as u64);
    let (a, b) = random_halfspaces(&mut rng, n, m);
    let p = Polytope::try_new(a, b, &tol).expect("random polytope");
    let count = p.vertices(&tol).expect("bounded random polytope").len();
    (
        count,
        median_ms(runs, || {
            p.vertices(&tol).unwrap();
        }),
    )
}

/// Convex hull of `k` random points in `[-1, 1]^n`.
pub fn bench_hull(n: usize, k: usize, runs: usize) -> (usize, f64) {
    let tol = Tol::default();
    let mut rng = SplitMix64::new(7 + n as u64);
    let pts = random_points(&mut rng, n, k);
    let count = convex_hull(&pts, &tol).unwrap().n_rows();
    (
        count,
        median_ms(runs, || {
            convex_hull(&pts, &tol).unwrap();
        }),
    )
}

fn main() {
    let runs = 11;
    println!("| case | median ms |");
    println!("|---|---|");
    let (v4, t4) = bench_vertices(4, 60, runs);
    println!("| vertices, 4-D, 60 half-spaces ({v4} vertices) | {t4:.2} |");
    let (v6, t6) = bench_vertices(6, 40, runs);
    println!("| vertices, 6-D, 40 half-spaces ({v6} vertices) | {t6:.2} |");
    let (f4, th) = bench_hull(4, 200, runs);
    println!("| convex hull, 200 points in 4-D ({f4} facets) | {th:.2} |");
    let (kept, tr) = bench_redundancy(4, 200, runs);
    println!("| redundancy removal, 200 rows in 4-D ({kept} kept) | {tr:.2} |");
}

/// Redundancy removal of `m` random rows in `R^n`.
pub fn bench_redundancy(n: usize, m: usize, runs: usize) -> (usize, f64) {
    let tol = Tol::default();
    let mut rng = SplitMix64::new(2);
    let (a, b) = random_halfspaces(&mut rng, n, m);
    let p = Polytope::try_new(a, b, &tol).expect("random polytope");
    let kept = p.minimal(&tol).unwrap().n_rows();
    (
        kept,
        median_ms(runs, || {
            p.minimal(&tol).unwrap();
        }),
    )
}
