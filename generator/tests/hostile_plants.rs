//! Hostile random plants through the icgen binary (issue 19).
//!
//! A deterministic generator (`hostile/plants.rs`, [`icgen::testing::SplitMix64`]) writes
//! random law.toml files in eight families: plain, badly scaled (`x' = T x`,
//! `T = diag(10^k)`, `k ∈ [-4, 4]`, applied to A, B, X, W, Q and the gains, with the
//! unscaled twin run alongside), nearly parallel X rows (F/g, rows perturbed by 1e-6),
//! thin X (one bound 1e-3 of the others), tiny U, polytopic U, large (box X in 16/20/30
//! states, `check` and `sets` only) and absurd values (bounds 1e9, gains 1e155, tiny or
//! loose tolerances, a huge W). Each plant has 2–4 states, 1–2 inputs and 1–3 model
//! vertices, with or without a disturbance, a vertex (horizon 1–4) or saturated outer
//! controller, a vertex, interpolating-lp or two-level law, and double or float code.
//!
//! Each case runs `icgen check`, `law --json`, `verify` and `--target c`, each under a
//! wall-clock limit; a law that is emitted is compiled with gcc together with a driver
//! that runs the closed loop from random states of the JSON domain (hit-and-run from the
//! origin and points on its boundary) with random model combinations and disturbances,
//! and the JSON regions are checked to cover the sampled domain states. A case passes
//! when every command exits 0 with a certified law, or fails with exit 1/2 and one
//! `error:` line, within the limit, never panicking, the commands agreeing, and the
//! closed loop staying in X and U (relative excess at most 1e-6) and in the domain.
//!
//! ```sh
//! # the default run (fixed seed, nine cases, and the saved reproducers; part of make test):
//! cargo test -p icgen --test hostile_plants -- --nocapture
//! # the slow reproducers too:
//! cargo test -p icgen --test hostile_plants -- --include-ignored --nocapture
//! # a campaign through the release binary, one case at a time, on a busy machine:
//! cargo build --release -p icgen
//! ICGEN_BIN=target/release/icgen ICGEN_HOSTILE_FIRST=0 ICGEN_HOSTILE_CASES=300 RAYON_NUM_THREADS=1 \
//!   nice -n 19 cargo test -p icgen --test hostile_plants hostile_plants -- --exact --nocapture
//! ```
//!
//! Switches (environment variables):
//! - `ICGEN_HOSTILE_CASES=N` — number of cases (default 9);
//! - `ICGEN_HOSTILE_SEED=S` — seed (default 19);
//! - `ICGEN_HOSTILE_FIRST=I` — first case index (default 7: cases 7..=15 cover every
//!   family); case `i` is a function of the seed and `i` alone, so one case reruns with
//!   `ICGEN_HOSTILE_FIRST=37 ICGEN_HOSTILE_CASES=1`, a campaign with
//!   `ICGEN_HOSTILE_FIRST=0 ICGEN_HOSTILE_CASES=300`;
//! - `ICGEN_HOSTILE_TIMEOUT=SECS` — wall-clock limit per command (default 60);
//! - `ICGEN_HOSTILE_KEEP=DIR` — keep every case's files in DIR (otherwise only failing
//!   cases are kept, in a temporary directory printed at the end);
//! - `ICGEN_HOSTILE_STARTS=N`, `ICGEN_HOSTILE_STEPS=K` — closed-loop start states per
//!   emitted law (default 40, half on the domain's boundary) and steps from each
//!   (default 80);
//! - `ICGEN_BIN=PATH` — the icgen binary to test (default: this build's).
//!
//! The saved reproducers of every failure class found so far are in
//! `tests/data/hostile/` (the first line of each says what happened and with which
//! command when it was found); `hostile_reproducers` runs them through the same judge
//! (those marked `# slow` in the ignored `hostile_reproducers_slow`). A reproducer with the line
//! `# expect: certified` is a problem known to have a certified law (in other units, or
//! with the optional stage that fails left out): a clean refusal fails it too; one with
//! `# expect: invalid` must be rejected with exit 2 (like the absurd gains of 1e155); one
//! with `# expect-not: TEXT` must not fail with a message containing TEXT (a wrong
//! verdict such as a bounded box called unbounded).

mod hostile;

use std::path::{Path, PathBuf};

use hostile::harness::{env_or, expect_certified, expect_not, run_case, summary, Report, Settings};
use hostile::plants::{from_file, generate, Case, Commands, Family, CYCLE};

/// The default run: seed 19, cases 7..=15 — one of each family (the large plant first)
/// and a second badly scaled one, chosen so that the run takes about 1–2 minutes in a
/// debug build on two cores even while today's failures hit their time limits.
const DEFAULT_SEED: u64 = 19;
const DEFAULT_FIRST: usize = 7;
const DEFAULT_CASES: usize = 9;

fn run_all(settings: &Settings, cases: &[(String, Case)]) -> Vec<Report> {
    let mut reports = Vec::new();
    for (slot, case) in cases {
        let r = run_case(settings, case, slot);
        println!(
            "{:<22} {:5.1} s  {}\n    {}\n    {}",
            r.label,
            r.secs,
            r.description,
            r.timings(),
            r.outcome()
        );
        reports.push(r);
    }
    reports
}

fn assert_clean(settings: &Settings, reports: &[Report]) {
    let text = summary(reports);
    println!("{text}");
    let failing: Vec<String> = reports
        .iter()
        .filter(|r| !r.findings.is_empty())
        .map(|r| format!("{} (files in {})", r.label, r.dir.display()))
        .collect();
    assert!(
        failing.is_empty(),
        "{} of {} cases fail (work directory {}):\n  {}\n{text}",
        failing.len(),
        reports.len(),
        settings.work.display(),
        failing.join("\n  ")
    );
}

#[test]
fn hostile_plants() {
    let settings = Settings::from_env(env!("CARGO_BIN_EXE_icgen"), "plants");
    let seed = env_or("ICGEN_HOSTILE_SEED", DEFAULT_SEED);
    let n = env_or("ICGEN_HOSTILE_CASES", DEFAULT_CASES);
    let first = env_or("ICGEN_HOSTILE_FIRST", DEFAULT_FIRST);
    println!(
        "hostile plants: seed {seed}, cases {first}..{}, {} s per command, binary {}, files in {}",
        first + n,
        settings.limit.as_secs_f64(),
        settings.bin.display(),
        settings.work.display()
    );
    let cases: Vec<(String, Case)> = (first..first + n)
        .map(|i| (format!("case-{i:04}"), generate(seed, i)))
        .collect();
    let reports = run_all(&settings, &cases);
    assert_clean(&settings, &reports);
}

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/hostile")
}

/// Every saved reproducer but the slow ones (`# slow` in the file).
#[test]
fn hostile_reproducers() {
    run_reproducers("reproducers", false);
}

/// The reproducers marked `# slow` (20–60 s per command in release: a recursion or an
/// enumeration that now ends at its work budget).
#[test]
#[ignore = "slow: several minutes; run with --ignored"]
fn hostile_reproducers_slow() {
    run_reproducers("reproducers-slow", true);
}

fn run_reproducers(tag: &str, slow: bool) {
    let settings = Settings::from_env(env!("CARGO_BIN_EXE_icgen"), tag);
    let mut files: Vec<PathBuf> = std::fs::read_dir(data_dir())
        .expect("tests/data/hostile")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| {
            let text = std::fs::read_to_string(p).unwrap_or_default();
            text.lines().any(|l| l.starts_with("# slow")) == slow
        })
        .collect();
    files.sort();
    let cases: Vec<(String, Case)> = files
        .iter()
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            let mut case = from_file(p);
            // The large-plant reproducers need only check and sets.
            if stem.starts_with("large") {
                case.commands = Commands::CheckAndSets;
            }
            (stem, case)
        })
        .collect();
    let mut reports = run_all(&settings, &cases);
    for (report, (_, case)) in reports.iter_mut().zip(&cases) {
        if case.toml.lines().any(|l| l.trim() == "# expect: certified") {
            expect_certified(report);
        }
        for line in case.toml.lines() {
            if let Some(text) = line.trim().strip_prefix("# expect-not: ") {
                expect_not(report, text);
            }
        }
    }
    assert_clean(&settings, &reports);
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

/// The harness itself: a shipped example passes every stage, its emitted C runs the
/// closed loop without violations, and a malformed file is a clean failure.
#[test]
fn harness_passes_ex4_1() {
    let settings = Settings::from_env(env!("CARGO_BIN_EXE_icgen"), "harness");
    let case = from_file(&example("ex4_1.toml"));
    assert!(case.plant.is_some(), "ex4_1.toml reads back");
    let r = run_case(&settings, &case, "ex4_1");
    assert!(r.findings.is_empty(), "{}", r.outcome());
    assert!(r.runs.iter().all(|run| run.ok()), "{}", r.outcome());
    let s = r.closed_loop.as_ref().expect("the emitted C ran");
    assert!(s.steps >= 1000, "{s:?}");
    assert!(s.worst_x <= 1e-9 && s.worst_u <= 1e-9, "{s:?}");
    assert_eq!((s.left, s.start_rejected, s.uncovered), (0, 0, 0), "{s:?}");

    let mut bad = case.clone();
    bad.toml = bad.toml.replace("upper = [10, 5]", "upper = [10, 5, 1]");
    bad.label = "ex4_1 with a bad X".into();
    let r = run_case(&settings, &bad, "ex4_1-bad");
    assert!(r.findings.is_empty(), "{}", r.outcome());
    assert!(
        r.runs.iter().all(|run| run.code == Some(2)),
        "{}",
        r.outcome()
    );
    assert!(r.outcome().starts_with("clean failure"), "{}", r.outcome());
    let _ = std::fs::remove_dir_all(&settings.work);
}

/// The generator: the same seed gives the same files, every file is TOML, every family
/// comes up, and the closed-loop data matches the file's dimensions.
#[test]
fn generator_is_deterministic() {
    let mut seen = std::collections::BTreeSet::new();
    for i in 0..2 * CYCLE.len() {
        let a = generate(DEFAULT_SEED, i);
        let b = generate(DEFAULT_SEED, i);
        assert_eq!(a.toml, b.toml, "case {i}");
        assert_eq!(a.twin, b.twin, "case {i}");
        let v: toml::Value = toml::from_str(&a.toml)
            .unwrap_or_else(|e| panic!("case {i} is not TOML: {e}\n{}", a.toml));
        assert_eq!(v["name"].as_str(), Some(format!("hp{i}").as_str()));
        if let Some(t) = &a.twin {
            toml::from_str::<toml::Value>(t).expect("twin is TOML");
        }
        let p = a.plant.as_ref().expect("generated plants carry their data");
        assert_eq!(p.a.len(), p.b.len());
        assert_eq!(p.xf.ncols(), p.nx);
        assert_eq!(p.uf.ncols(), p.nu);
        seen.insert(CYCLE[i % CYCLE.len()]);
        assert_eq!(
            a.commands == Commands::CheckAndSets,
            CYCLE[i % CYCLE.len()] == Family::Large
        );
    }
    assert_eq!(seen.len(), 8);
    assert_ne!(
        generate(DEFAULT_SEED, 0).toml,
        generate(DEFAULT_SEED + 1, 0).toml
    );
}
