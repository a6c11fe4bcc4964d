//! Invariant-set benchmarks (release): `cargo bench -p icgen --bench sets`.
//! Prints one markdown table row per case: median wall time of the whole set
//! computation from the validated problem (LQR, X_c, Ω_max and the outer set).

use std::time::Instant;

use icgen::sets::{omega_max, omega_s_step, ProblemSets, SetOptions, Silent};
use icgen::spec::{load_problem, OuterController};
use icgen::testing::examples;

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

/// What the sets stage computed, for the table: every set with its row count.
fn computed(s: &ProblemSets) -> String {
    let mut parts = vec![format!("Ω_max ({} rows)", s.omega_max.set.n_rows())];
    if let Some(c) = &s.c_n {
        parts.push(format!("C_{} ({} rows)", c.horizon, c.set.n_rows()));
    }
    if let Some(c) = &s.c_s {
        parts.push(format!("C_s = C_{} ({} rows)", c.horizon, c.set.n_rows()));
    }
    if let Some(o) = &s.omega_s {
        parts.push(if o.converged {
            format!("Ω_s ({} iterations, {} rows)", o.iterations, o.set.n_rows())
        } else {
            format!(
                "Ω_s stopped at C_{} ({} rows)",
                o.iterations,
                o.set.n_rows()
            )
        });
    }
    if s.ellipsoid.is_some() {
        parts.push("(2.55) ellipsoid".into());
    }
    if let Some(o) = &s.omega_s_h {
        parts.push(format!("Ω_s^H ({} rows)", o.set.n_rows()));
    }
    if let Some(z) = &s.mrpi {
        parts.push(format!("mRPI outer ({} rows)", z.set.n_rows()));
    }
    for (i, c) in s.controllers.iter().enumerate() {
        let name = if c.auxiliary_gain.is_some() {
            "Ω_s^H"
        } else {
            "Ω"
        };
        parts.push(format!("{name}_{} ({} rows)", i + 2, c.omega.set.n_rows()));
    }
    parts.join(", ")
}

fn main() {
    println!("| example | states | sets computed | median ms |");
    println!("|---|---:|---|---:|");
    for path in examples() {
        let file = path.file_name().unwrap().to_string_lossy().to_string();
        let p = load_problem(&path).expect("example must validate");
        // Large plants take seconds to minutes per run.
        let reps = match p.nx() {
            0..=3 => 11,
            4..=5 => 3,
            _ => 1,
        };
        let mut sets = None;
        let t = median_ms(
            || {
                sets = Some(ProblemSets::compute(&p, &Silent).expect("sets must compute"));
            },
            reps,
        );
        let what = computed(sets.as_ref().unwrap());
        println!("| `{file}` | {} | {what} | {t:.1} |", p.nx());
        if p.nx() >= 6 {
            if let Some(OuterController::Saturated { .. }) = &p.outer {
                truck_procedure_2_4(&path);
            }
        }
    }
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
    let t0 = Instant::now();
    let mut c = omega_max(&p.system, gain, &SetOptions::default(), &p.tol)
        .expect("Ω_max of K_s")
        .set;
    let mut steps = vec![format!(
        "C_0 {} rows {:.1} s",
        c.n_rows(),
        t0.elapsed().as_secs_f64()
    )];
    for i in 1..=3 {
        let t = Instant::now();
        c = omega_s_step(&p.system, gain, &c, &p.tol).expect("Procedure 2.4 step");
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
