//! `icgen simulate` with several law files of one plant (issue 13, item 4): the same
//! x(0), model and disturbance sequence for every law, and a table whose figures are
//! checked here against the CSV the same command writes.

use std::path::PathBuf;
use std::process::Command;

use icgen::sim::Trajectory;
use icgen::testing::example;

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("icgen-compare-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = icgen().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// One law's run in the comparison CSV: its name, states and inputs.
type CsvRun = (String, Vec<Vec<f64>>, Vec<Vec<f64>>);

/// The runs of the comparison CSV, in file order.
fn read_csv(path: &PathBuf) -> Vec<CsvRun> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(head[0], "law");
    let nx = head.iter().filter(|h| h.starts_with('x')).count();
    let nu = head.iter().filter(|h| h.starts_with('u')).count();
    let mut laws: Vec<CsvRun> = Vec::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if laws.last().map(|l| l.0.as_str()) != Some(cells[0]) {
            laws.push((cells[0].to_string(), Vec::new(), Vec::new()));
        }
        let l = laws.last_mut().unwrap();
        let num = |s: &str| s.parse::<f64>().unwrap();
        l.1.push(cells[2..2 + nx].iter().map(|s| num(s)).collect());
        if !cells[2 + nx].is_empty() {
            l.2.push(cells[2 + nx..2 + nx + nu].iter().map(|s| num(s)).collect());
        }
    }
    laws
}

/// The table row of `law`, split into its columns (two or more spaces apart).
fn row<'a>(table: &'a str, law: &str) -> Vec<&'a str> {
    let line = table
        .lines()
        .find(|l| l.split("  ").next() == Some(law))
        .unwrap_or_else(|| panic!("no row for {law} in\n{table}"));
    line.split("  ")
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .collect()
}

/// Ex. 4.1 against its MPC (Fig. 4.3: N = 14, Q = I, R = 1, from x(0) = [-2 3.3284]):
/// both laws admissible; the cost in the table is Σ x'x + u² of the CSV's trajectory;
/// the ball entry step agrees with the CSV; MPC with the terminal cost P is the
/// constrained infinite-horizon LQ optimum from x(0), so its cost is not above the
/// interpolating controller's; both forms of each law give the same trajectories.
#[test]
fn ex4_1_against_mpc() {
    let (ic, mpc) = (example("ex4_1.toml"), example("ex4_1_mpc.toml"));
    let mut costs = Vec::new();
    for form in ["explicit", "implicit"] {
        let csv = tmp(&format!("ex4_1_{form}.csv"));
        let svg = tmp(&format!("ex4_1_{form}.svg"));
        let (code, out, err) = run(&[
            "simulate",
            ic.to_str().unwrap(),
            mpc.to_str().unwrap(),
            "--x0",
            "-2,3.3284",
            "--steps",
            "40",
            "--law",
            form,
            "--csv",
            csv.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{out}\n{err}");
        assert!(out.contains("2 laws of one plant: 40 steps"), "{out}");
        let (ic_row, mpc_row) = (row(&out, "ex4_1"), row(&out, "ex4_1_mpc"));
        assert_eq!(ic_row[1], form);
        if form == "explicit" {
            assert_eq!(ic_row[2], "11 regions", "{out}");
            assert_eq!(mpc_row[2], "97 regions", "{out}");
        } else {
            assert_eq!(ic_row[2], "LP per step", "{out}");
            assert_eq!(mpc_row[2], "QP per step", "{out}");
        }
        // No violations; Ω_max entered at k = 15 by the interpolating controller (the
        // book: c* = 0 from k = 15 on).
        assert_eq!(&ic_row[6..9], &["0", "0", "k = 15"], "{out}");
        assert_eq!(&mpc_row[6..8], &["0", "0"], "{out}");

        let runs = read_csv(&csv);
        assert_eq!(runs.len(), 2);
        for (name, table_row) in [("ex4_1", &ic_row), ("ex4_1_mpc", &mpc_row)] {
            let (_, x, u) = runs.iter().find(|r| r.0 == name).unwrap();
            assert_eq!(x.len(), 41);
            assert_eq!(u.len(), 40);
            assert_eq!(x[0], vec![-2.0, 3.3284]);
            let t = Trajectory {
                x: x.clone(),
                u: u.clone(),
                ..empty()
            };
            let cost: f64 = x
                .iter()
                .zip(u)
                .map(|(x, u)| x[0] * x[0] + x[1] * x[1] + u[0] * u[0])
                .sum();
            let printed: f64 = table_row[3].parse().unwrap();
            assert!((printed - cost).abs() < 1e-3, "{name}: {printed} vs {cost}");
            let settled = (0..x.len())
                .find(|&k| x[k..].iter().all(|x| x[0].hypot(x[1]) <= 0.01))
                .unwrap();
            assert_eq!(table_row[4], settled.to_string(), "{name}");
            assert_eq!(t.settling_step(0.01), Some(settled));
            let umax = u.iter().map(|u| u[0].abs()).fold(0.0, f64::max);
            assert!((table_row[5].parse::<f64>().unwrap() - umax).abs() < 1e-4);
            assert!(umax <= 1.0 + 1e-9, "{name}: |u| = {umax}");
            costs.push((form, name, cost));
        }
        let s = std::fs::read_to_string(&svg).unwrap();
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert!(s.contains("ex4_1_mpc") && s.contains("state x2(k)"));
    }
    let cost =
        |form: &str, name: &str| costs.iter().find(|c| c.0 == form && c.1 == name).unwrap().2;
    assert!(cost("explicit", "ex4_1_mpc") <= cost("explicit", "ex4_1"));
    for name in ["ex4_1", "ex4_1_mpc"] {
        let (e, i) = (cost("explicit", name), cost("implicit", name));
        assert!(
            (e - i).abs() <= 1e-6 * e,
            "{name}: explicit {e}, implicit {i}"
        );
    }
}

/// Sect. 7.2 against the book's implicit MPC with N = 17 (Figs. 7.8, 7.9), from the
/// book's x(0) scaled by 0.9998 into icgen's Ω_s (see examples/sect7_2_mpc.toml): both
/// admissible (|x_i| <= 5, |u| <= 0.2), the same first state, both regulated to the
/// origin, and the costs within 10 % of each other (the book: "the performance of the
/// two controllers is comparable").
#[test]
fn sect7_2_against_mpc() {
    let (ic, mpc) = (example("sect7_2.toml"), example("sect7_2_mpc.toml"));
    let csv = tmp("sect7_2.csv");
    let (code, out, err) = run(&[
        "simulate",
        ic.to_str().unwrap(),
        mpc.to_str().unwrap(),
        "--x0",
        "4.999,3.0619,2.5055,4.61",
        "--steps",
        "40",
        "--law",
        "implicit",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let runs = read_csv(&csv);
    let mut costs = Vec::new();
    for (name, x, u) in &runs {
        assert!(x.iter().flatten().all(|v| v.abs() <= 5.0 + 1e-9), "{name}");
        assert!(u.iter().flatten().all(|v| v.abs() <= 0.2 + 1e-9), "{name}");
        assert!(
            x[40].iter().all(|v| v.abs() < 1e-2),
            "{name}: x(40) = {:?}",
            x[40]
        );
        costs.push(row(&out, name)[3].parse::<f64>().unwrap());
    }
    assert_eq!(runs.len(), 2);
    assert!((costs[0] - costs[1]).abs() <= 0.1 * costs[1], "{out}");
}

fn empty() -> Trajectory {
    Trajectory {
        law: icgen::sim::LawForm::Implicit,
        seed: 0,
        x: Vec::new(),
        u: Vec::new(),
        w: Vec::new(),
        model_weights: Vec::new(),
        c: None,
        x_violations: Default::default(),
        u_violations: Default::default(),
        entered_omega_max: None,
        c_non_increasing: None,
        c_largest_increase: None,
        lyapunov: None,
        iss_bound: None,
        lambda: None,
        y: None,
    }
}

/// The run metrics on a hand-made trajectory.
#[test]
fn trajectory_metrics() {
    let t = Trajectory {
        x: vec![
            vec![3.0, 4.0],
            vec![0.0, 0.005],
            vec![0.2, 0.0],
            vec![0.0, 0.0],
        ],
        u: vec![vec![-2.0], vec![0.5], vec![1.0]],
        ..empty()
    };
    let q = nalgebra::DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0]);
    let r = nalgebra::DMatrix::from_element(1, 1, 3.0);
    // Σ over the 3 steps with an input: (18 + 16 + 12) + (0.000025 + 0.75) + (0.08 + 3).
    assert!((t.cost(&q, &r) - 49.830025).abs() < 1e-12);
    assert_eq!(t.settling_step(0.01), Some(3));
    assert_eq!(t.settling_step(0.3), Some(1));
    assert_eq!(t.settling_step(5.0), Some(0));
    assert_eq!(t.max_abs_input(), 2.0);
    let out = Trajectory {
        x: vec![vec![0.0, 0.0], vec![1.0, 0.0]],
        ..empty()
    };
    assert_eq!(out.settling_step(0.5), None);
}

/// Laws of two plants are refused (one seed must give every law the same plant); a
/// bad --ball is a usage error.
#[test]
fn comparison_needs_one_plant() {
    let (a, b) = (example("ex4_1.toml"), example("ex5_1.toml"));
    let (code, _, err) = run(&[
        "simulate",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--x0",
        "1,1",
        "--steps",
        "5",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("ex5_1.toml"), "{err}");
    assert!(err.contains("must share one plant"), "{err}");
    assert!(err.contains("model vertices"), "{err}");
    let (code, _, err) = run(&[
        "simulate",
        a.to_str().unwrap(),
        "--x0",
        "1,1",
        "--steps",
        "5",
        "--ball",
        "0",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--ball"), "{err}");
}
