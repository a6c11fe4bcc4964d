//! MPC (Sect. 3.3) against the book: the condensed QP of Ex. 3.1 to the printed digits,
//! the terminal ingredients of Ex. 3.3, the implicit closed loop (warm and cold starts),
//! the explicit law of Ex. 3.3 (7 regions, the printed laws) and Ex. 4.1 (Table 4.2: 127
//! regions, 97 after merging), and the explicit law against the implicit QP.

use icgen::control::{MpcProblem, ProblemLaw};
use icgen::sets::{ProblemSets, Silent};
use icgen::sim::{ClosedLoop, LawForm};
use icgen::spec::{load_problem, parse_problem};
use icgen::testing::SplitMix64;
use icgen::{Polytope, Tol};
use nalgebra::{dmatrix, DMatrix, DVector};

fn example(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

fn pipeline(
    text_or_file: Result<icgen::Problem, icgen::SpecError>,
) -> (icgen::Problem, ProblemSets, ProblemLaw) {
    let p = text_or_file.unwrap();
    let sets = ProblemSets::compute(&p, &Silent).unwrap();
    let law = ProblemLaw::compute(&p, &sets).unwrap();
    (p, sets, law)
}

/// Ex. 3.1 as a law.toml: N = 3, Q = I, R = 1, no terminal ingredients.
const EX3_1: &str = r#"
name = "ex3_1"
[plant]
A = [[1, 1], [0, 1]]
B = [[1], [0.7]]
[constraints]
x = { lower = [-2, -5], upper = [2, 5] }
u = { lower = [-1], upper = [1] }
[inner]
lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }
[law]
kind = "mpc"
horizon = 3
terminal = false
explicit = false
"#;

fn ex3_1_problem() -> MpcProblem {
    let x = Polytope::from_box(&[-2.0, -5.0], &[2.0, 5.0]).unwrap();
    let u = Polytope::from_box(&[-1.0], &[1.0]).unwrap();
    MpcProblem::try_new(
        &dmatrix![1.0, 1.0; 0.0, 1.0],
        &dmatrix![1.0; 0.7],
        &DMatrix::identity(2, 2),
        &dmatrix![1.0],
        &x,
        &u,
        None,
        3,
    )
    .unwrap()
}

/// Rows `[G_i | E_i | S_i]` of `rows` in a canonical order (to compare blocks whose
/// row order within X or U is a convention).
fn sorted_rows(
    g: &DMatrix<f64>,
    e: &DMatrix<f64>,
    s: &[f64],
    rows: std::ops::Range<usize>,
) -> Vec<Vec<f64>> {
    let mut v: Vec<Vec<f64>> = rows
        .map(|i| {
            let mut r: Vec<f64> = g.row(i).iter().copied().collect();
            r.extend(e.row(i).iter());
            r.push(s[i]);
            r
        })
        .collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

#[test]
fn example_3_1_condensed_qp_has_the_printed_matrices() {
    let mpc = ex3_1_problem();
    let h_book = dmatrix![
        12.12, 6.76, 2.89;
        6.76, 5.87, 2.19;
        2.89, 2.19, 2.49
    ];
    let f_book = dmatrix![
        5.1, 2.7, 1.0;
        13.7, 8.5, 3.7
    ];
    assert!((&mpc.h - &h_book).amax() < 5e-5, "H = {}", mpc.h);
    assert!((&mpc.f - &f_book).amax() < 5e-5, "F = {}", mpc.f);
    // G, E of (3.19) as printed (18 rows); S from its definition [g_u^a; g_x^a]: the
    // printed S has 20 entries for these 18 rows, two "2, 5" pairs too many.
    let g_book = dmatrix![
        1.0, 0.0, 0.0; -1.0, 0.0, 0.0; 0.0, 1.0, 0.0; 0.0, -1.0, 0.0; 0.0, 0.0, 1.0; 0.0, 0.0, -1.0;
        1.0, 0.0, 0.0; 0.7, 0.0, 0.0; -1.0, 0.0, 0.0; -0.7, 0.0, 0.0;
        1.7, 1.0, 0.0; 0.7, 0.7, 0.0; -1.7, -1.0, 0.0; -0.7, -0.7, 0.0;
        2.4, 1.7, 1.0; 0.7, 0.7, 0.7; -2.4, -1.7, -1.0; -0.7, -0.7, -0.7
    ];
    let e_book = dmatrix![
        0.0, 0.0; 0.0, 0.0; 0.0, 0.0; 0.0, 0.0; 0.0, 0.0; 0.0, 0.0;
        -1.0, -1.0; 0.0, -1.0; 1.0, 1.0; 0.0, 1.0;
        -1.0, -2.0; 0.0, -1.0; 1.0, 2.0; 0.0, 1.0;
        -1.0, -3.0; 0.0, -1.0; 1.0, 3.0; 0.0, 1.0
    ];
    let s_book = [
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 5.0, 2.0, 5.0, 2.0, 5.0, 2.0, 5.0, 2.0, 5.0, 2.0, 5.0,
    ];
    assert_eq!(mpc.g.shape(), (18, 3));
    assert_eq!(mpc.e.shape(), (18, 2));
    // Block by block (u_0, u_1, u_2, then x_1, x_2, x_3), up to the order of rows of X
    // and U inside a block.
    let blocks = [0..2, 2..4, 4..6, 6..10, 10..14, 14..18];
    for b in blocks {
        let ours = sorted_rows(&mpc.g, &mpc.e, mpc.s.as_slice(), b.clone());
        let book = sorted_rows(&g_book, &e_book, &s_book, b.clone());
        for (o, k) in ours.iter().zip(&book) {
            let d = o
                .iter()
                .zip(k)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(d < 5e-5, "rows {b:?}: {o:?} vs {k:?}");
        }
    }
}

#[test]
fn example_3_3_terminal_ingredients_need_r_0_1() {
    let (_, sets, law) = pipeline(load_problem(&example("ex3_3_mpc.toml")));
    let mpc = law.mpc.as_ref().unwrap();
    let terminal = mpc.terminal.as_ref().unwrap();
    let p_book = dmatrix![1.5076, -0.1173; -0.1173, 1.2014];
    assert!((&terminal.p - &p_book).amax() < 5e-5, "P = {}", terminal.p);
    let k_book = dmatrix![-0.7015, -1.0576];
    assert!(
        (&sets.inner_gain - &k_book).amax() < 5e-5,
        "K = {}",
        sets.inner_gain
    );
    assert_eq!(terminal.set.n_rows(), 6);
    // The printed Ω: rows (±0.7979, ∓0.6029) <= 2.5740, ±x1 <= 2, ±(0.5528, 0.8333) <= 0.7879.
    for (a, b) in [
        ([0.7979, -0.6029], 2.5740),
        ([1.0, 0.0], 2.0),
        ([-0.5528, -0.8333], 0.7879),
    ] {
        for sign in [1.0, -1.0] {
            let found = (0..6).any(|i| {
                let (r, c) = terminal.set.row(i);
                (r[0] - sign * a[0]).abs() < 5e-5
                    && (r[1] - sign * a[1]).abs() < 5e-5
                    && (c - b).abs() < 5e-5
            });
            assert!(found, "row {a:?} <= {b} (sign {sign}) of the printed Ω");
        }
    }
}

#[test]
fn example_3_1_closed_loop_is_admissible_and_converges_warm_equals_cold() {
    let (p, sets, law) = pipeline(parse_problem(EX3_1));
    let cl = ClosedLoop::try_new(&p, &sets, &law, Some(LawForm::Implicit)).unwrap();
    let t = cl.run(&[2.0, 1.0], 40, 1).unwrap();
    assert!(t.admissible(), "{:?} {:?}", t.x_violations, t.u_violations);
    let last = t.x.last().unwrap();
    assert!(
        last[0].abs() < 1e-6 && last[1].abs() < 1e-6,
        "x(40) = {last:?}"
    );
    // The same loop by hand, warm- and cold-started: the same inputs.
    let mpc = law.mpc.as_ref().unwrap();
    let tol = &p.tol;
    let mut x = DVector::from_column_slice(&[2.0, 1.0]);
    let mut warm = Vec::new();
    let (mut warm_iterations, mut cold_iterations) = (0, 0);
    for k in 0..40 {
        let w = mpc.control(&x, &warm, tol).unwrap();
        let c = mpc.control(&x, &[], tol).unwrap();
        assert!((&w.u - &c.u).amax() < 1e-9, "step {k}: {} vs {}", w.u, c.u);
        assert!((w.u[0] - t.u[k][0]).abs() < 1e-12, "step {k}");
        warm_iterations += w.iterations;
        cold_iterations += c.iterations;
        warm = w.active;
        x = &mpc.a * &x + &mpc.b * &w.u;
    }
    assert!(
        warm_iterations <= cold_iterations,
        "{warm_iterations} > {cold_iterations}"
    );
}

#[test]
fn example_3_3_explicit_law_has_the_printed_seven_regions() {
    let (_, _, law) = pipeline(load_problem(&example("ex3_3_mpc.toml")));
    let e = law.explicit.as_ref().unwrap();
    assert_eq!(e.regions_before_merge, 7);
    assert_eq!(e.regions.len(), 7);
    assert!(law.certificate.as_ref().unwrap().holds());
    // The printed laws (2 digits): K x on Ω, ±1, and -0.56 x1 - 1.17 x2 ± 0.47.
    let printed: [([f64; 2], f64, usize); 5] = [
        ([-0.70, -1.06], 0.0, 1),
        ([0.0, 0.0], -1.0, 2),
        ([0.0, 0.0], 1.0, 2),
        ([-0.56, -1.17], 0.47, 1),
        ([-0.56, -1.17], -0.47, 1),
    ];
    for (f, g, count) in printed {
        let n = e
            .regions
            .iter()
            .filter(|r| {
                let l = &e.laws[r.law];
                (l.f[0] - f[0]).abs() < 5e-3
                    && (l.f[1] - f[1]).abs() < 5e-3
                    && (l.g[0] - g).abs() < 5e-3
            })
            .count();
        assert_eq!(n, count, "regions with u = {f:?} x + {g}");
    }
}

#[test]
fn example_4_1_explicit_mpc_matches_table_4_2_and_the_implicit_qp() {
    let (p, _, law) = pipeline(load_problem(&example("ex4_1_mpc.toml")));
    let e = law.explicit.as_ref().unwrap();
    assert_eq!(law.unmerged.as_ref().unwrap().regions.len(), 127);
    assert_eq!(e.regions_before_merge, 127);
    assert_eq!(e.regions.len(), 97);
    assert!(law.certificate.as_ref().unwrap().holds());
    let mpc = law.mpc.as_ref().unwrap();
    let tol = Tol::default();
    let mut rng = SplitMix64::new(41);
    let mut checked = 0;
    while checked < 3000 {
        let x = DVector::from_fn(2, |i, _| rng.range(-[10.0, 5.0][i], [10.0, 5.0][i]));
        if !e.domain.contains_point(&x, &tol) {
            // Outside the feasible set the QP is infeasible.
            if e.domain.max_violation(&x) > 1e-6 {
                assert!(mpc.control(&x, &[], &p.tol).is_err(), "{x}");
            }
            continue;
        }
        let ev = e.eval(&x, &tol).unwrap();
        let u = mpc.control(&x, &[], &p.tol).unwrap().u;
        assert!(
            (&ev.u - &u).amax() < 1e-7,
            "x = {x}: explicit {} vs QP {}",
            ev.u,
            u
        );
        checked += 1;
    }
}

#[test]
fn mpc_without_terminal_set_is_the_ex_3_1_problem() {
    let (_, _, law) = pipeline(parse_problem(EX3_1));
    let mpc = law.mpc.as_ref().unwrap();
    let by_hand = ex3_1_problem();
    assert!(mpc.terminal.is_none());
    assert!((&mpc.h - &by_hand.h).amax() < 1e-12);
    assert!((&mpc.f - &by_hand.f).amax() < 1e-12);
    assert!(law.explicit.is_none());
}
