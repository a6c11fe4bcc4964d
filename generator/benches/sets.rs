//! Invariant-set benchmarks (release): `cargo bench -p icgen --bench sets`.
//! Prints one markdown table row per case: median wall time of the whole set
//! computation from the validated problem (LQR, X_c, Ω_max and the outer set).

use std::path::PathBuf;
use std::time::Instant;

use icgen::sets::{admissible_set, omega_max, omega_s_step, ProblemSets};
use icgen::spec::{load_problem, OuterController};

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
        (
            "truck.toml",
            "Ω_max and Ω_s stopped at C_3 by outer.max_iterations (Sect. 7.1, 6 states), Ω_s^H attempted",
        ),
    ] {
        let path = root.join(file);
        if !path.exists() {
            continue;
        }
        let p = load_problem(&path).expect("example must validate");
        let reps = match file {
            "truck.toml" => 1,
            "sect7_2.toml" => 3,
            _ => 11,
        };
        let t = median_ms(
            || {
                ProblemSets::compute(&p).expect("sets must compute");
            },
            reps,
        );
        println!("| `{file}` | {what} | {t:.1} |");
    }
    truck_procedure_2_4(&root.join("truck.toml"));
}

/// The 6-state truck's Procedure 2.4 does not become stationary in reach (see
/// `tests/sets_plants.rs::truck_omega_s`): its steps C_1..C_3 from Ω_max of K_s one by
/// one, one run each (a step takes seconds, and the next one several times more).
fn truck_procedure_2_4(path: &std::path::Path) {
    if !path.exists() {
        return;
    }
    let p = load_problem(path).expect("example must validate");
    let Some(OuterController::Saturated { gain, .. }) = &p.outer else {
        return;
    };
    let (a, b) = (&p.model[0].a, &p.model[0].b);
    let model = vec![(a.clone(), b.clone())];
    let t0 = Instant::now();
    let xs = admissible_set(&p.x, &p.u, gain, &p.tol).expect("X_s");
    let mut c = omega_max(&[a + b * gain], &xs, None, 1000, &p.tol)
        .expect("Ω_max of K_s")
        .set;
    let mut steps = vec![format!(
        "C_0 {} rows {:.1} s",
        c.n_rows(),
        t0.elapsed().as_secs_f64()
    )];
    for i in 1..=3 {
        let t = Instant::now();
        c = omega_s_step(&model, gain, &p.x, &p.u, None, &c, &p.tol).expect("Procedure 2.4 step");
        steps.push(format!(
            "C_{i} {} rows {:.1} s",
            c.n_rows(),
            t.elapsed().as_secs_f64()
        ));
    }
    println!(
        "| `truck.toml` | Procedure 2.4, first 3 steps (Sect. 7.1, 6 states; {}) | {:.1} |",
        steps.join(", "),
        t0.elapsed().as_secs_f64() * 1e3
    );
}
