//! MPC benchmarks (release): `cargo bench -p icgen --bench mpc`.
//!
//! - the explicit MPC of Ex. 4.1 (N = 14, terminal set): the multiparametric QP from
//!   the condensed problem to all critical regions, and the whole law (regions, merging,
//!   certificate);
//! - the implicit MPC QP per step (dual active-set method, H factored once) along the nominal closed loop
//!   from the book's x(0), warm-started from the previous step's working set and cold,
//!   for Ex. 4.1 (N = 14) and the Sect. 7.1 truck (N = 40, terminal set);
//! - the explicit MPC of Sect. 7.2 (N = 17, the book's MPC): how far the region search
//!   gets before the region cap, and how long it takes.
//!
//! With `ICGEN_MPC_DUMP=DIR`, the condensed QPs are also written to DIR as JSON
//! (`mpc_<name>.json`: the `MpcProblem`, in the units the QPs are solved in, and the
//! trajectory's states there), which `scripts/peers.py` feeds to PPOPT and DAQP.

use std::time::Instant;

use icgen::control::{LawError, MpcProblem, ProblemLaw};
use icgen::opt::mpqp::{critical_regions, MpqpOptions};
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::{load_problem, parse_problem, Problem};
use icgen::testing::example;
use icgen::Tol;
use nalgebra::DVector;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The MPC law of a problem without its explicit form, in the units its QP runs in.
fn implicit_mpc(p: &Problem) -> (MpcProblem, ProblemSets) {
    let mut p = p.clone();
    p.law.explicit = false;
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let law = ProblemLaw::compute(&p, &sets).unwrap();
    let mpc = law.mpc.expect("an MPC law").clone();
    use icgen::model::Rescale;
    (mpc.rescale(&sets.units), sets)
}

/// The truck of Sect. 7.1 with MPC of horizon `n` and terminal set instead of its
/// interpolating law.
fn truck_mpc(n: usize) -> Problem {
    let text = std::fs::read_to_string(example("truck.toml")).unwrap();
    let plant = &text[..text.find("[outer]").expect("truck.toml has [outer]")];
    let toml = format!(
        "{plant}[law]\nkind = \"mpc\"\nhorizon = {n}\nexplicit = false\n\n\
         [codegen]\nprefix = \"truck_mpc\"\nreal = \"double\"\n"
    );
    parse_problem(&toml).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let picked = ["explicit", "implicit", "sect7_2"];
    let only = |name: &str| {
        !args.iter().any(|a| picked.contains(&a.as_str())) || args.iter().any(|a| a == name)
    };
    let dump = std::env::var_os("ICGEN_MPC_DUMP").map(std::path::PathBuf::from);
    if only("explicit") {
        explicit_ex4_1();
        println!();
    }
    if only("implicit") {
        implicit(dump.as_deref());
        println!();
    }
    if only("sect7_2") {
        sect7_2();
    }
}

fn explicit_ex4_1() {
    let p = load_problem(&example("ex4_1_mpc.toml")).unwrap();
    let (mpc, _) = implicit_mpc(&p);
    let tol = Tol::default();
    let opts = MpqpOptions {
        max_regions: icgen::control::MPC_MAX_REGIONS,
        max_explored: icgen::control::MPC_MAX_EXPLORED,
    };
    let mpqp = mpc.multiparametric();
    let mut count = 0;
    let search: Vec<f64> = (0..21)
        .map(|_| {
            let t0 = Instant::now();
            count = critical_regions(&mpqp, &opts, &tol).unwrap().len();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let mut merged = 0;
    let mut unmerged = 0;
    let whole: Vec<f64> = (0..7)
        .map(|_| {
            let t0 = Instant::now();
            let law = ProblemLaw::compute(&p, &sets).unwrap();
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            merged = law.explicit.as_ref().unwrap().regions.len();
            unmerged = law.unmerged.as_ref().map_or(merged, |u| u.regions.len());
            ms
        })
        .collect();
    println!("| explicit MPC, Ex. 4.1 (N = 14, terminal set) | critical regions | mpQP to all regions, ms | law (regions, merging, certificate), ms | regions after merging |");
    println!("|---|---:|---:|---:|---:|");
    println!(
        "| `ex4_1_mpc.toml` | {count} ({unmerged} in the law) | {:.1} | {:.1} | {merged} |",
        median(search),
        median(whole)
    );
}

/// The nominal closed loop from `x0` under the QP's own inputs, in the QP's units.
fn trajectory(mpc: &MpcProblem, x0: &DVector<f64>, steps: usize) -> Vec<DVector<f64>> {
    let tol = Tol::default();
    let mut xs = vec![x0.clone()];
    let mut warm = Vec::new();
    for _ in 0..steps {
        let x = xs.last().unwrap();
        let step = mpc.control(x, &warm, &tol).unwrap();
        warm = step.active;
        xs.push(&mpc.a * x + &mpc.b * &step.u);
    }
    xs
}

/// Median and 99th-percentile µs per step over the trajectory's states (all passes),
/// warm-started and cold. (The maximum would measure the machine's other work, not the
/// solver.)
fn per_step(mpc: &MpcProblem, xs: &[DVector<f64>], passes: usize) -> [(f64, f64); 2] {
    let tol = Tol::default();
    let mut out = [(0.0, 0.0); 2];
    for (slot, warm_start) in [(0, true), (1, false)] {
        let mut times = Vec::new();
        for _ in 0..passes {
            let mut warm = Vec::new();
            for x in xs {
                let t0 = Instant::now();
                let step = mpc.control(x, if warm_start { &warm } else { &[] }, &tol);
                times.push(t0.elapsed().as_secs_f64() * 1e6);
                warm = step.unwrap().active;
            }
        }
        times.sort_by(f64::total_cmp);
        let p99 = times[(times.len() * 99) / 100];
        out[slot] = (median(times), p99);
    }
    out
}

fn implicit(dump: Option<&std::path::Path>) {
    println!("| implicit MPC QP per step | variables | constraint rows | steps | warm, median µs | warm, p99 µs | cold, median µs | cold, p99 µs |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    let ex4_1 = load_problem(&example("ex4_1_mpc.toml")).unwrap();
    let truck = truck_mpc(40);
    let cases: [(&str, &Problem, Vec<f64>, usize, usize); 2] = [
        ("Ex. 4.1, N = 14", &ex4_1, vec![-2.0, 3.3284], 30, 200),
        (
            "truck (Sect. 7.1), N = 40",
            &truck,
            // 0.988 x(0) of the book, as the interpolating law's simulation.
            vec![-185.6830, 9.1019, 1.1120, 8.0000, -1.1019, -4.9729]
                .into_iter()
                .map(|v| 0.988 * v)
                .collect(),
            40,
            5,
        ),
    ];
    for (name, p, x0, steps, passes) in cases {
        let (mpc, sets) = implicit_mpc(p);
        let x0 = sets.units.state(&DVector::from_vec(x0));
        let xs = trajectory(&mpc, &x0, steps);
        let [(wm, ww), (cm, cw)] = per_step(&mpc, &xs, passes);
        println!(
            "| {name} | {} | {} | {steps} | {wm:.2} | {ww:.2} | {cm:.2} | {cw:.2} |",
            mpc.h.nrows(),
            mpc.g.nrows()
        );
        if let Some(dir) = dump {
            std::fs::create_dir_all(dir).unwrap();
            let doc = serde_json::json!({ "mpc": &mpc, "states": &xs });
            let file = dir.join(format!("mpc_{}.json", p.name));
            std::fs::write(&file, serde_json::to_string(&doc).unwrap()).unwrap();
        }
    }
}

fn sect7_2() {
    let mut p = load_problem(&example("sect7_2_mpc.toml")).unwrap();
    p.law.explicit = true;
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let t0 = Instant::now();
    let result = ProblemLaw::compute(&p, &sets);
    let s = t0.elapsed().as_secs_f64();
    println!("| explicit MPC, Sect. 7.2 (N = 17, the book's MPC) | outcome | time, s |");
    println!("|---|---|---:|");
    let outcome = match result {
        Ok(law) => format!(
            "complete: {} regions",
            law.explicit.map_or(0, |e| e.regions.len())
        ),
        Err(LawError::Mpqp { source, .. }) => format!("stopped: {source}"),
        Err(e) => format!("failed: {e}"),
    };
    println!("| `sect7_2_mpc.toml` with law.explicit = true | {outcome} | {s:.1} |");
}
