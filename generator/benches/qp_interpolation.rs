//! Interpolating control via QP (release): `cargo bench -p icgen --bench qp_interpolation`.
//! For the shipped QP-interpolation examples: the explicit law from the problem (sets,
//! P_i, critical regions, merging, certificate; for the implicit Ex. 5.5 the sets and
//! the ISS cost) and the implicit QP (4.66) (ISS: (5.75)) per step along the nominal
//! closed loop from the book's x(0), warm-started from the previous working set and
//! cold.

use std::time::Instant;

use icgen::control::ProblemLaw;
use icgen::model::Rescale;
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::load_problem;
use icgen::testing::example;
use icgen::Tol;
use nalgebra::DVector;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    println!("| QP interpolation | QP variables / rows | regions (before merging) | sets + law from problem, ms | QP per step warm, median µs | warm, p99 µs | cold, median µs |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (file, x0) in [
        ("ex4_4.toml", [6.82, 1.889]),
        ("ex5_3.toml", [0.338, 9.6181]),
        // The book's x(0) is a vertex of Ω_3 rounded to 4 decimals, 2e-5 outside it.
        ("ex5_5.toml", [9.6135, 1.1771]),
    ] {
        let p = load_problem(&example(file)).unwrap();
        let build: Vec<f64> = (0..11)
            .map(|_| {
                let t0 = Instant::now();
                let s = ProblemSets::compute(&p, &Silent).unwrap();
                ProblemLaw::compute(&p, &s).unwrap();
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        let sets = ProblemSets::compute(&p, &Silent).unwrap();
        let law = ProblemLaw::compute(&p, &sets).unwrap();
        let regions = match &law.explicit {
            Some(e) => format!("{} ({})", e.regions.len(), e.regions_before_merge),
            None => "implicit".to_string(),
        };
        // The QP in the units the implicit law solves it in.
        let qi = law.qp_interpolation.as_ref().unwrap().rescale(&sets.units);
        let tol = Tol::default();
        let model = &p.system.model().vertices()[0];
        let mut xs = vec![sets.units.state(&DVector::from_row_slice(&x0))];
        let back = sets.units.inverse();
        for _ in 0..40 {
            let x = xs.last().unwrap();
            let u = back.input(&qi.control(x, &[], &tol).unwrap().u);
            let next = &model.a * back.state(x) + &model.b * u;
            xs.push(sets.units.state(&next));
        }
        let mut warm_times = Vec::new();
        let mut cold_times = Vec::new();
        for _ in 0..200 {
            let mut warm = Vec::new();
            for x in &xs {
                let t0 = Instant::now();
                let s = qi.control(x, &warm, &tol).unwrap();
                warm_times.push(t0.elapsed().as_secs_f64() * 1e6);
                warm = s.active;
                let t0 = Instant::now();
                qi.control(x, &[], &tol).unwrap();
                cold_times.push(t0.elapsed().as_secs_f64() * 1e6);
            }
        }
        let mut sorted = warm_times.clone();
        sorted.sort_by(f64::total_cmp);
        let p99 = sorted[sorted.len() * 99 / 100];
        println!(
            "| `{file}` | {} / {} | {regions} | {:.1} | {:.2} | {:.2} | {:.2} |",
            qi.h.nrows(),
            qi.g.nrows(),
            median(build),
            median(warm_times),
            p99,
            median(cold_times)
        );
    }
}
