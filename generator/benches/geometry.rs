//! Geometry benchmarks (release): `cargo bench -p icgen --bench geometry`.
//! Prints one markdown table row per case with the median wall time.

use std::time::Instant;

use icgen::geometry::{Polytope, Tol};
use icgen::testing::{random_halfspaces, SplitMix64};

fn median_ms(mut f: impl FnMut(), reps: usize) -> f64 {
    f(); // warm-up
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[reps / 2]
}

fn main() {
    let tol = Tol::default();
    println!("| case | median ms |");
    println!("|---|---:|");
    let mut rng = SplitMix64::new(2);
    let (a, b) = random_halfspaces(&mut rng, 4, 200);
    let p = Polytope::try_new(a, b, &tol).unwrap();
    let kept = p.minimal(&tol).unwrap().n_rows();
    let t = median_ms(
        || {
            p.minimal(&tol).unwrap();
        },
        11,
    );
    println!("| redundancy removal, 200 rows in 4-D ({kept} kept) | {t:.2} |");
}
