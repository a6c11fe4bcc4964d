//! Invariant-set benchmarks (release): `cargo bench -p icgen --bench sets`.
//! Prints one markdown table row per case: median wall time of the whole set
//! computation from the validated problem (LQR, X_c, Ω_max and the outer set).

use std::path::PathBuf;
use std::time::Instant;

use icgen::sets::ProblemSets;
use icgen::spec::load_problem;

fn median_ms(mut f: impl FnMut(), reps: usize) -> f64 {
    f();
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
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    println!("| example | sets computed | median ms |");
    println!("|---|---|---:|");
    for (file, what) in [
        ("ex2_2.toml", "Ω_max (Ex. 2.2) and C_7 (Ex. 2.3)"),
        ("ex4_1.toml", "Ω_max and C_14 (Ex. 4.1)"),
        (
            "ex2_4.toml",
            "Ω_max, Ω_s (137 iterations), (2.55) ellipsoid and Ω_s^H (Ex. 2.6)",
        ),
        ("ex5_1.toml", "Ω_max and C_27 (Ex. 5.1)"),
        ("cstr.toml", "Ω_max and C_9 (Ch. 8 CSTR)"),
        ("sect7_2.toml", "Ω_max and Ω_s (Sect. 7.2, 4 states)"),
    ] {
        let path = root.join(file);
        if !path.exists() {
            continue;
        }
        let p = load_problem(&path).expect("example must validate");
        let reps = if file.starts_with("sect7_2") { 3 } else { 11 };
        let t = median_ms(
            || {
                ProblemSets::compute(&p).expect("sets must compute");
            },
            reps,
        );
        println!("| `{file}` | {what} | {t:.1} |");
    }
    // The 6-state truck's Ω_s (Procedure 2.4) does not finish in 20 minutes yet: the
    // Fourier–Motzkin projection in 8 dimensions is the bottleneck (open issue).
    println!("| `truck.toml` | Ω_s (Sect. 7.1, 6 states) | not finished in 20 min (open) |");
}
