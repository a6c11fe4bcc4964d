//! The book's benchmark plants and remaining worked examples (Ch. 4-8): the figures the
//! sets stage can reproduce, read from the shipped example files and compared to the
//! digits the book prints (rows matched as sets).

use std::path::PathBuf;

use icgen::geometry::Polytope;
use icgen::model::ConstrainedSystem;
use icgen::sets::{
    controlled_invariant_set, omega_max, omega_s_h, omega_s_step, one_step_controlled_set,
    ProblemSets, SetOptions, Silent,
};
use icgen::spec::{load_problem, LawKind, Problem};
use icgen::testing::system;
use icgen::Tol;
use nalgebra::{dmatrix, DMatrix, DVector};

fn example(name: &str) -> (Problem, ProblemSets) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(format!("{name}.toml"));
    let p = load_problem(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    let s = ProblemSets::compute(&p, &Silent).unwrap_or_else(|e| panic!("{name}: {e}"));
    (p, s)
}

fn fmt_rows(p: &Polytope) -> String {
    (0..p.n_rows())
        .map(|i| {
            let a: Vec<String> = p.a().row(i).iter().map(|v| format!("{v:.4}")).collect();
            format!("[{}] <= {:.4}", a.join(" "), p.b()[i])
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Rows match as sets, to `eps` (the book prints 4 decimals).
fn assert_rows(p: &Polytope, expected: &[(Vec<f64>, f64)], eps: f64) {
    assert_eq!(
        p.n_rows(),
        expected.len(),
        "row count; got\n{}",
        fmt_rows(p)
    );
    let mut used = vec![false; p.n_rows()];
    for (a, b) in expected {
        let hit = (0..p.n_rows()).find(|&i| {
            !used[i]
                && (p.b()[i] - b).abs() <= eps
                && a.iter()
                    .enumerate()
                    .all(|(j, v)| (p.a()[(i, j)] - v).abs() <= eps)
        });
        match hit {
            Some(i) => used[i] = true,
            None => panic!("row {a:?} <= {b} not found; got\n{}", fmt_rows(p)),
        }
    }
}

/// Pairs each printed row with its negation (the book's symmetric sets).
fn symmetric(rows: &[(&[f64], f64)]) -> Vec<(Vec<f64>, f64)> {
    rows.iter()
        .flat_map(|&(a, b)| [(a.to_vec(), b), (a.iter().map(|v| -v).collect(), b)])
        .collect()
}

/// The vertices of `p` are exactly `expected`, to `eps` in every coordinate.
fn assert_vertices(p: &Polytope, expected: &[Vec<f64>], eps: f64, t: &Tol) {
    let got = p.vertices(t).unwrap();
    let shown: Vec<String> = got
        .iter()
        .map(|v| format!("{:.4?}", v.as_slice()))
        .collect();
    assert_eq!(got.len(), expected.len(), "vertex count; got {shown:?}");
    for e in expected {
        assert!(
            got.iter()
                .any(|v| v.iter().zip(e).all(|(a, b)| (a - b).abs() <= eps)),
            "vertex {e:?} not found; got {shown:?}"
        );
    }
}

fn assert_gain(k: &DMatrix<f64>, book: &DMatrix<f64>, eps: f64) {
    assert_eq!(k.shape(), book.shape());
    assert!((k - book).amax() <= eps, "K = {k:.4}, book {book:.4}");
}

fn ex4_1_model() -> Vec<(DMatrix<f64>, DMatrix<f64>)> {
    vec![(dmatrix![1.0, 1.0; 0.0, 1.0], dmatrix![1.0; 0.3])]
}

fn ex4_1_constraints() -> (Polytope, Polytope) {
    (
        Polytope::from_box(&[-10.0, -5.0], &[10.0, 5.0]).unwrap(),
        Polytope::from_box(&[-1.0], &[1.0]).unwrap(),
    )
}

/// Ω_max of `u = K x` for the model of Ex. 4.1 (the plant of Ex. 4.4 and 4.5).
fn ex4_1_omega(k: &DMatrix<f64>, t: &Tol) -> icgen::sets::InvariantSet {
    let (x, u) = ex4_1_constraints();
    let sys = system(&ex4_1_model(), &x, &u, None);
    omega_max(&sys, k, &SetOptions::default(), t).unwrap()
}

/// The truck of Sect. 7.1 with the state set `x` instead of its own.
fn with_state_set(p: &Problem, x: Polytope) -> ConstrainedSystem {
    ConstrainedSystem::try_new(
        p.system.model().clone(),
        x,
        p.system.u().clone(),
        p.system.u_box().cloned(),
    )
    .unwrap()
}

/// Every vertex of `set`, under every saturation vertex system of `u = sat(K_s x)` with a
/// single input (E = 1: `(A + B K_s) x`; E = 0: `A x + B v` for some |v| <= v_max), maps
/// into `set`: set ⊆ Pre(set), checked by direct interval arithmetic on v, no LP.
fn assert_saturated_invariant(
    set: &Polytope,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ks: &DMatrix<f64>,
    v_max: f64,
    t: &Tol,
) {
    assert_eq!(b.ncols(), 1);
    for x in set.vertices(t).unwrap() {
        let closed = (a + b * ks) * &x;
        assert!(set.max_violation(&closed) <= 1e-7, "E = 1 leaves at {x:?}");
        let ax = a * &x;
        let (mut lo, mut hi) = (-v_max, v_max);
        for i in 0..set.n_rows() {
            let row = set.a().row(i);
            let c = (row * b)[0];
            let rhs = set.b()[i] - (row * &ax)[0];
            if c.abs() < 1e-12 {
                assert!(rhs >= -1e-7, "E = 0 leaves at {x:?}");
            } else if c > 0.0 {
                hi = hi.min(rhs / c);
            } else {
                lo = lo.max(rhs / c);
            }
        }
        assert!(lo <= hi + 1e-7, "no admissible v at {x:?}: [{lo}, {hi}]");
    }
}

/// Infinite-horizon LQR by plain Riccati value iteration (independent of icgen's
/// doubling solver): returns K with u = K x.
fn lqr_by_recursion(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> DMatrix<f64> {
    let mut p = q.clone();
    for _ in 0..20_000 {
        let s = r + b.transpose() * &p * b;
        let g = s.clone().lu().solve(&(b.transpose() * &p * a)).unwrap();
        let next = q + a.transpose() * &p * a - a.transpose() * &p * b * &g;
        let done = (&next - &p).amax() <= 1e-13 * next.amax();
        p = next;
        if done {
            break;
        }
    }
    let s = r + b.transpose() * &p * b;
    -s.lu().solve(&(b.transpose() * &p * a)).unwrap()
}

/// Ch. 8 CSTR: Ω_max for K (8.5) and C_9 = C_10 with V(C_N) = [V_1 -V_1].
///
/// The book's Ω_max prints 4 rows but 5 right-hand sides (0.2501, 0.1760, 0.0291, 0.1760,
/// 0.0291); the last four pair with the rows and are what icgen finds (0.2501 is a
/// typesetting stray: no row of that value bounds the set). The book normalises
/// [1 0.0151] with a leading 1.0000 (unit 2-norm gives 0.9999), hence eps = 2e-4.
///
/// The book says C_9 = C_10; the sequence is in fact stationary one step earlier
/// (C_8 = C_9), which implies the book's statement.
#[test]
fn cstr_sets() {
    let (p, s) = example("cstr");
    let t = p.tol;
    assert_eq!(p.system.model().vertices().len(), 4);
    assert_rows(
        &s.omega_max.set,
        &symmetric(&[(&[-1.0, 0.0129], 0.1760), (&[1.0, 0.0151], 0.0291)]),
        2e-4,
    );
    let c = s.c_n.as_ref().unwrap();
    assert_eq!(c.horizon, 9);
    assert_eq!(c.converged_at, Some(8), "C_8 = C_9 (hence C_9 = C_10)");
    let v1 = [[0.3401, -20.0], [0.2385, -1.8031], [-0.0822, 20.0]];
    let expected: Vec<Vec<f64>> = v1
        .iter()
        .flat_map(|v| [v.to_vec(), vec![-v[0], -v[1]]])
        .collect();
    assert_vertices(&c.set, &expected, 1e-4, &t);
    // The book's control values U_v at the vertices keep every model vertex inside C_9
    // (to the rounding of the printed 4 digits).
    let u1 = [[-0.5, 1.0], [-0.5, 1.0], [0.3534, 1.0]];
    for (v, u) in v1.iter().zip(u1) {
        for sgn in [1.0, -1.0] {
            let x = DVector::from_vec(vec![sgn * v[0], sgn * v[1]]);
            let u = DVector::from_vec(vec![sgn * u[0], sgn * u[1]]);
            assert!(p.system.u().contains_point(&u, &t));
            for m in p.system.model().vertices() {
                let next = &m.a * &x + &m.b * &u;
                assert!(
                    c.set.max_violation(&next) <= 2e-3,
                    "book input {u:?} at {x:?} leaves C_9 by {}",
                    c.set.max_violation(&next)
                );
            }
        }
    }
}

/// Sect. 7.2: LQR gain (7.12), Ω_s of K_s (7.13) by Procedure 2.4.
///
/// The book reports Ω_s "after 10 iterations"; icgen, starting (as Procedure 2.4 says)
/// from Ω_max of u = K_s x, finds C_8 = C_9 and reports 8. The count depends on the start
/// set and on how iterations are numbered, not the limit: starting instead from Ω_max of
/// the LQR gain the recursion needs 39 steps and reaches the same 86-row set (checked
/// once by hand, too slow for this test). The test checks independently that Ω_s is a
/// fixed point of the recursion's inclusion (every vertex maps inside under both
/// saturation vertex systems, no LP) and contains Ω_max of the LQR gain.
#[test]
fn sect7_2_sets() {
    let (p, s) = example("sect7_2");
    let t = p.tol;
    assert_gain(
        &s.inner_gain,
        &dmatrix![-0.0047, -0.1082, -0.0496, 0.4110],
        5e-5,
    );
    // Not printed by the book (only a 2-D cut in Fig. 7.7): icgen's figures.
    assert_eq!(s.omega_max.set.n_rows(), 10);
    assert_eq!(s.omega_max.iterations, 4);
    let os = s.omega_s.as_ref().unwrap();
    assert_eq!(os.iterations, 8, "book: 10, see the doc comment");
    assert_eq!(os.set.n_rows(), 86);
    assert!(os.set.is_subset_of(p.system.x(), &t).unwrap());
    assert!(s.omega_max.set.is_subset_of(&os.set, &t).unwrap());
    let ks = dmatrix![0.0104, -0.0064, -0.0100, 0.0439];
    assert_saturated_invariant(
        &os.set,
        &p.system.model().vertices()[0].a,
        &p.system.model().vertices()[0].b,
        &ks,
        0.2,
        &t,
    );
    // The printed x(0) of Fig. 7.8 lies in Ω_s (on its boundary: x_1 = 5).
    let x0 = DVector::from_vec(vec![5.0, 3.0625, 2.5060, 4.6109]);
    assert!(os.set.max_violation(&x0) <= 1e-3, "x(0) outside Ω_s");
}

/// Ex. 5.2: LQR gain, Ω_max (4 rows), Ω_s (12 rows), and the book's remark that Ω_s is
/// the maximal robustly controlled invariant set (its one-step robustly controlled set
/// equals it).
#[test]
#[allow(clippy::approx_constant)] // 0.7071 is the book's printed digit, not 1/sqrt(2)
fn example_5_2_sets() {
    let (p, s) = example("ex5_2");
    let t = p.tol;
    assert_gain(&s.inner_gain, &dmatrix![-0.6136, -1.6099], 5e-5);
    assert_rows(
        &s.omega_max.set,
        &symmetric(&[(&[-0.3562, -0.9344], 0.5804), (&[0.7129, 0.7013], 1.4813)]),
        1e-4,
    );
    let os = s.omega_s.as_ref().unwrap();
    assert_rows(
        &os.set,
        &symmetric(&[
            (&[1.0, 0.0], 5.0),
            (&[0.7071, 0.7071], 3.4648),
            (&[0.4472, 0.8944], 2.5491),
            (&[0.3162, 0.9487], 2.3401),
            (&[0.2425, 0.9701], 2.4254),
            (&[0.1961, 0.9806], 2.6476),
        ]),
        1e-4,
    );
    let pre = one_step_controlled_set(&p.system, &os.set, &t).unwrap();
    assert!(pre.set_eq(&os.set, &t).unwrap(), "Ω_s is the maximal set");
}

/// Ex. 4.3: the intermediate set C_4 of Ex. 4.1 against the vertices V_s of (4.41)
/// (printed to 2 decimals).
///
/// The book prints 8 vertices; icgen's C_4 has 12: the 8 printed ones plus
/// ±(-9.7986, 1.9268) and ±(-9.1072, 2.2615), which lie outside the hull of the printed
/// vertices. The test checks a witness independently of icgen's set recursion: a point
/// between the two extra vertices, outside the printed hull, from which an explicit
/// 4-step admissible input sequence (found by one LP over u_0..u_3) keeps the state in X
/// and ends in the book's own Ω_max (4.16). So the printed V_s describes a strict subset
/// of C_4 (the book's C_s may have been simplified; its other printed sets match).
#[test]
fn example_4_3_intermediate_set() {
    let (p, s) = example("ex4_3");
    let t = p.tol;
    assert_eq!(
        p.law.kind,
        LawKind::InterpolatingTwoLevel {
            intermediate_horizon: 4
        }
    );
    let c4 = controlled_invariant_set(&p.system, &s.omega_max.set, 4, &SetOptions::default(), &t)
        .unwrap();
    assert!(
        c4.set.set_eq(&s.c_s.as_ref().unwrap().set, &t).unwrap(),
        "C_s of the sets stage"
    );
    let book = [[10.00, -0.06], [-5.95, 2.72], [-7.71, 2.86], [-10.00, 1.78]];
    let extra = [[-9.7986, 1.9268], [-9.1072, 2.2615]];
    let mut expected: Vec<Vec<f64>> = Vec::new();
    for v in book.iter().chain(&extra) {
        expected.push(v.to_vec());
        expected.push(vec![-v[0], -v[1]]);
    }
    // 2-decimal book vertices to 5e-3, icgen's extra ones to 1e-4 (both within 5e-3).
    assert_vertices(&c4.set, &expected, 5e-3 + 1e-9, &t);
    assert!(c4
        .set
        .is_subset_of(&s.c_n.as_ref().unwrap().set, &t)
        .unwrap());

    // Witness: just inside the midpoint of the two extra vertices.
    let w = DVector::from_vec(vec![
        0.999 * (extra[0][0] + extra[1][0]) / 2.0,
        0.999 * (extra[0][1] + extra[1][1]) / 2.0,
    ]);
    // Outside the printed hull: above the edge from (-10, 1.78) to (-7.71, 2.86).
    let (p1, p2) = (book[3], book[2]);
    let edge_y = p1[1] + (w[0] - p1[0]) * (p2[1] - p1[1]) / (p2[0] - p1[0]);
    assert!(
        w[1] > edge_y + 0.04,
        "witness {w:?} must lie outside the printed hull"
    );
    // LP in u = (u_0..u_3): |u_k| <= 1, x_1..x_3 in X, x_4 in the book's Ω_max (4.16).
    let nominal = p.system.model().nominal();
    let (a, b) = (&nominal.a, &nominal.b);
    let om_book = symmetric(&[
        (&[0.1627, -0.9867], 1.9746),
        (&[-0.1159, -0.9933], 1.4115),
        (&[-0.4983, -0.8670], 0.8884),
    ]);
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for k in 0..4 {
        let mut e = vec![0.0; 4];
        e[k] = 1.0;
        rows.push((e.clone(), 1.0));
        rows.push((e.iter().map(|v| -v).collect(), 1.0));
    }
    for step in 1..=4 {
        // x_step = A^step w + sum_j A^(step-1-j) B u_j.
        let free = a.pow(step as u32) * &w;
        let mut g = DMatrix::zeros(2, 4);
        for j in 0..step {
            g.set_column(j, &(a.pow((step - 1 - j) as u32) * b).column(0));
        }
        let cons: Vec<(Vec<f64>, f64)> = if step < 4 {
            vec![
                (vec![1.0, 0.0], 10.0),
                (vec![-1.0, 0.0], 10.0),
                (vec![0.0, 1.0], 5.0),
                (vec![0.0, -1.0], 5.0),
            ]
        } else {
            om_book.clone()
        };
        for (f, h) in cons {
            let f = DVector::from_vec(f);
            let coeff = g.transpose() * &f;
            rows.push((coeff.iter().copied().collect(), h - f.dot(&free)));
        }
    }
    let am = DMatrix::from_fn(rows.len(), 4, |i, j| rows[i].0[j]);
    let bm = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    let sol = icgen::opt::lp::minimize(&DVector::zeros(4), &am, &bm, &t)
        .expect("an admissible 4-step input sequence exists");
    assert!((&am * &sol.x - &bm).max() <= 1e-7);
}

const EX4_4_OMEGA_2: [(&[f64], f64); 10] = [
    (&[1.0, 0.0], 10.0),
    (&[-0.2266, -0.9740], 3.3878),
    (&[0.7948, 0.6069], 8.5177),
    (&[-0.1796, -0.9837], 3.1696),
    (&[-0.1425, -0.9898], 3.0552),
    (&[-0.1117, -0.9937], 3.0182),
    (&[-0.0850, -0.9964], 3.0449),
    (&[-0.0610, -0.9981], 3.1299),
    (&[-0.0386, -0.9993], 3.2732),
    (&[-0.0170, -0.9999], 3.4795),
];

/// Ex. 4.4 (no example file: its law interpolates between two linear gains by the QP of
/// Algorithm 4.3, which law.toml v1 cannot express): Ω_1 (4 rows) and Ω_2 (20 rows) of
/// the gains (4.67) on the plant of Ex. 4.1.
#[test]
fn example_4_4_sets() {
    let t = Tol::default();
    let o1 = ex4_1_omega(&dmatrix![-0.0942, -0.7724], &t);
    assert_rows(
        &o1.set,
        &symmetric(&[(&[1.0, 0.0], 10.0), (&[-0.1211, -0.9926], 1.2851)]),
        1e-4,
    );
    let o2 = ex4_1_omega(&dmatrix![-0.0669, -0.2875], &t);
    assert_rows(&o2.set, &symmetric(&EX4_4_OMEGA_2), 1e-4);
}

/// Ex. 4.5: Ω_1 of K_1 (4 rows) and Ω_s^{H_2} (Proc. 2.5) with the printed H_2 (4.87),
/// 20 rows, from the example file (its [[controller]] gives H_2); the book prints the same
/// set as Ω_2 of Ex. 4.4 (H_2 equals K_2 of Ex. 4.4). With the H of the LMI (2.55)
/// instead (what icgen uses when auxiliary_gain is left out), Ω_s^H has 12 rows; both are
/// inner approximations of Ω_s of sat(K_2 x) (Procedure 2.4).
#[test]
fn example_4_5_sets() {
    let (p, s) = example("ex4_5");
    let t = p.tol;
    assert_rows(
        &s.omega_max.set,
        &symmetric(&[(&[0.3919, -0.9200], 1.4521), (&[-0.6490, -0.7608], 0.6831)]),
        1e-4,
    );
    let k2 = dmatrix![-0.4230, -2.0607];
    let c2 = &s.controllers[0];
    assert_eq!(c2.gain, k2);
    assert_eq!(c2.auxiliary_gain, Some(dmatrix![-0.0669, -0.2875]));
    let osh = &c2.omega.set;
    assert_rows(osh, &symmetric(&EX4_4_OMEGA_2), 1e-4);
    let h_255 = icgen::sets::ellipsoid::saturated_ellipsoid(&p.system, &k2, &t)
        .unwrap()
        .h;
    let opts = SetOptions::default();
    let osh_255 = omega_s_h(&p.system, &k2, &h_255, &opts, &t).unwrap();
    assert_eq!(osh_255.set.n_rows(), 12);
    let start = omega_max(&p.system, &k2, &opts, &t).unwrap();
    let os = icgen::sets::omega_s(&p.system, &k2, &start.set, &opts, &t).unwrap();
    assert!(osh.is_subset_of(&os.set, &t).unwrap());
    assert!(osh_255.set.is_subset_of(&os.set, &t).unwrap());
}

/// Ex. 6.1 (output feedback, nominal realisation of the input-output model (6.11), built
/// by icgen): the realisation (A, B, D, C, T and the state constraints (6.10)), the LQR
/// gain with Q = C'C, R = 0.1, Ω_max (6 rows) and the 8 vertices of C_3 (printed to 1
/// decimal). The book says C_3 = C_4; the sequence is stationary from C_2 = C_3 on,
/// which implies it.
#[test]
fn example_6_1_sets() {
    let (p, s) = example("ex6_1");
    let t = p.tol;
    let r = p
        .realisation
        .as_ref()
        .expect("ex6_1 is an input-output plant");
    assert_eq!(r.vertices[0].a, dmatrix![2.0, 1.0; -1.0, 0.0]);
    assert_eq!(r.vertices[0].b, dmatrix![0.5; 0.5]);
    assert_eq!(r.d.as_ref().unwrap(), &dmatrix![1.0; 0.0]);
    assert_eq!(r.c, dmatrix![1.0, 0.0]);
    assert_eq!(r.t, dmatrix![1.0, 0.0, 0.0; 0.0, -1.0, 0.5]);
    assert!(p
        .system
        .x()
        .set_eq(&Polytope::from_box(&[-5.0, -7.5], &[5.0, 7.5]).unwrap(), &t)
        .unwrap());
    // Q = C'C of the book's weights.
    match &p.inner {
        icgen::spec::InnerController::Lqr { q, .. } => assert_eq!(q, &(r.c.transpose() * &r.c)),
        other => panic!("ex6_1 inner must be an LQR, found {other:?}"),
    }
    assert_gain(&s.inner_gain, &dmatrix![-2.3548, -1.3895], 5e-5);
    assert_rows(
        &s.omega_max.set,
        &symmetric(&[
            (&[1.0, 0.0], 5.0),
            (&[0.0, 1.0], 7.5),
            (&[-0.8612, -0.5082], 1.8287),
        ]),
        1e-4,
    );
    let c = s.c_n.as_ref().unwrap();
    assert_eq!(c.converged_at, Some(2), "C_2 = C_3 (hence C_3 = C_4)");
    let cols = [
        [-5.0, 7.5],
        [-0.1, 7.5],
        [5.0, -2.6],
        [0.1, 7.2],
        [-0.1, -7.2],
        [-5.0, 2.6],
        [0.1, -7.5],
        [5.0, -7.5],
    ];
    let expected: Vec<Vec<f64>> = cols.iter().map(|v| v.to_vec()).collect();
    assert_vertices(&c.set, &expected, 0.05, &t);
}

/// Ex. 6.2 (output feedback, robust realisation (6.12)-(6.14) of the Euler model (6.16)
/// with k_2 in [0.1, 3]): the printed A_1, A_2, B, D, C and X = Y x Y x U; Ω_max of the
/// book's K by Procedure 2.2 and Ω_s of its K_s by Procedure 2.4 (the book draws them,
/// Fig. 6.6, without printing them), with Ω_max inside Ω_s, and the book's x(0) of
/// Fig. 6.7 a vertex of Ω_s, the law's domain (to the printed digits).
#[test]
fn example_6_2_sets() {
    let (p, s) = example("ex6_2");
    let t = p.tol;
    let r = p
        .realisation
        .as_ref()
        .expect("ex6_2 is an input-output plant");
    assert_eq!(r.kind, icgen::model::RealisationKind::Robust);
    let a1 = dmatrix![1.99, -0.99, -0.0687; 1.0, 0.0, 0.0; 0.0, 0.0, 0.0];
    let a2 = dmatrix![1.7, -0.7, -0.0687; 1.0, 0.0, 0.0; 0.0, 0.0, 0.0];
    let model = p.system.model().vertices();
    assert_eq!(model.len(), 2);
    assert!((&model[0].a - a1).amax() < 1e-12 && (&model[1].a - a2).amax() < 1e-12);
    for v in model {
        assert_eq!(v.b, dmatrix![0.0787; 0.0; 1.0]);
    }
    assert_eq!(r.d.as_ref().unwrap(), &dmatrix![1.0; 0.0; 0.0]);
    assert_eq!(r.c, dmatrix![1.0, 0.0, 0.0]);
    let x_box = Polytope::from_box(&[-10.0, -10.0, -5.0], &[10.0, 10.0, 5.0]).unwrap();
    assert!(p.system.x().set_eq(&x_box, &t).unwrap());
    assert_gain(&s.inner_gain, &dmatrix![-22.7252, 10.7369, 0.8729], 0.0);
    let omega_s = s.omega_s.as_ref().expect("a saturated outer controller");
    assert!(omega_s.converged);
    assert!(s.omega_max.set.is_subset_of(&omega_s.set, &t).unwrap());
    // The book starts on the boundary: x(0) is a vertex of Ω_s to the 4 printed digits.
    let x0 = DVector::from_vec(vec![6.6970, 7.7760, 5.0]);
    let nearest = omega_s
        .set
        .vertices(&t)
        .unwrap()
        .iter()
        .map(|v| (v - &x0).amax())
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest <= 5e-5,
        "the book's x(0) is {nearest:.2e} from the nearest vertex of Ω_s"
    );
}

/// Ch. 8 CSTR in continuous form (cstr_continuous.toml): its A_c vertices are (8.2) at
/// Table 8.1's parameters and the corners of k_0 and −ΔH_rxn (recomputed here from the
/// table), and their forward-Euler discretisation at 0.15 min is the printed (8.3):
/// A_1..A_4 and B to one unit in the last printed digit (the book truncates: A_4's 1.4517
/// to 1.451, B's −0.91263 to −0.912). Zero-order hold gives other matrices (A_4's entry (2, 1) differs by more
/// than 10), so Euler is what the book used. The law has the printed 11 regions.
#[test]
fn cstr_continuous_model_reproduces_the_printed_discretisation() {
    let (p, s) = example("cstr_continuous");
    let sm = p.sampling.as_ref().expect("a continuous-time plant");
    assert_eq!(sm.method, icgen::model::Discretisation::ForwardEuler);
    assert_eq!(sm.sample_time, 0.15);
    // (8.2) at Table 8.1.
    let (f_v, rho_cp, e_r, ua, t_s, c_as) = (1.0, 1e6, 8330.1, 5.34e6, 394.0_f64, 0.265);
    let mut corners = Vec::new();
    for k0 in [1e9, 1e10] {
        for dh in [-1e7, -1e8] {
            let k = k0 * (-e_r / t_s).exp();
            corners.push(dmatrix![
                -f_v - k, -e_r / (t_s * t_s) * k * c_as;
                -dh * k / rho_cp, -f_v - ua / rho_cp - dh * e_r / (rho_cp * t_s * t_s) * k * c_as
            ]);
        }
    }
    let b_c = dmatrix![f_v, 0.0; 0.0, -2.098e5 * (t_s - 365.0) / rho_cp];
    for (v, a_c) in sm.continuous.iter().zip(&corners) {
        assert!(
            (&v.a - a_c).amax() <= 1e-12 * a_c.amax(),
            "A_c {} vs (8.2) {a_c}",
            v.a
        );
        assert!((&v.b - &b_c).amax() <= 1e-12);
    }
    let printed = [
        dmatrix![0.751, -0.0014; 0.986, 0.063],
        dmatrix![0.751, -0.0014; 9.864, 0.189],
        dmatrix![-0.136, -0.014; 9.864, 0.189],
        dmatrix![-0.136, -0.014; 98.644, 1.451],
    ];
    let model = p.system.model().vertices();
    for (j, (v, a)) in model.iter().zip(&printed).enumerate() {
        assert!(
            (&v.a - a).amax() <= 1e-3,
            "A_{}: {} vs printed {a}",
            j + 1,
            v.a
        );
        assert!((&v.b - dmatrix![0.15, 0.0; 0.0, -0.912]).amax() <= 1e-3);
    }
    let (a_zoh, _) = icgen::model::discretise(
        icgen::model::Discretisation::ZeroOrderHold,
        &corners[3],
        &[&b_c],
        0.15,
    );
    assert!((a_zoh[(1, 0)] - printed[3][(1, 0)]).abs() > 10.0, "{a_zoh}");
    let law = icgen::control::ProblemLaw::compute(&p, &s).unwrap();
    assert_eq!(law.explicit.as_ref().unwrap().regions.len(), 11);
}

/// Sect. 7.1 truck: the LQR gain of (7.6) for the printed A, B against (7.7).
///
/// icgen's gain solves the Riccati equation of the printed (4-digit) data: an independent
/// Riccati value iteration agrees with it to 1e-6. It differs from the printed (7.7) by
/// up to 7.2e-3 (4.5233 vs 4.5305): the book's gain comes from the unrounded model, and
/// the gain is that sensitive to the 4-digit rounding of A and B (the test shows a
/// perturbation of A within its rounding, ±5e-5 per entry, moving K by more than 1e-3).
#[test]
fn truck_lqr_gain() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/truck.toml");
    let p = load_problem(&path).unwrap();
    let t = p.tol;
    let (q, r) = match &p.inner {
        icgen::spec::InnerController::Lqr { q, r } => (q.clone(), r.clone()),
        other => panic!("truck inner must be an LQR, found {other:?}"),
    };
    let c = p.system.model().output().unwrap();
    let w = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 4.0, 2.0, 2.0]));
    assert!(
        (c.transpose() * w * c - &q).amax() < 1e-12,
        "Q = C' diag(2,4,2,2) C"
    );
    let (a, b) = (
        &p.system.model().vertices()[0].a,
        &p.system.model().vertices()[0].b,
    );
    let sol = icgen::model::lqr(a, b, &q, &r, &t).unwrap();
    let indep = lqr_by_recursion(a, b, &q, &r);
    assert!(
        (&sol.k - &indep).amax() < 1e-6,
        "K = {:.6}, recursion {indep:.6}",
        sol.k
    );
    let book = dmatrix![
        0.0057, 0.4661, 0.8373, 0.0194, 0.3996, 0.6023;
        0.0291, 2.1493, 2.6772, 1.8025, 4.5305, 3.1107
    ];
    assert_gain(&sol.k, &book, 7.5e-3);
    assert!(
        (&sol.k - &book).amax() > 5e-3,
        "closer than expected: tighten the test"
    );
    // Sensitivity: a perturbation within the printed rounding moves K by > 1e-3.
    let mut a2 = a.clone();
    for i in 0..6 {
        for j in 0..6 {
            a2[(i, j)] += if (i + j) % 2 == 0 { 5e-5 } else { -5e-5 };
        }
    }
    let k2 = lqr_by_recursion(&a2, b, &q, &r);
    assert!(
        (&k2 - &sol.k).amax() > 1e-3,
        "K moved only {}",
        (&k2 - &sol.k).amax()
    );
}

/// Sect. 7.1 truck: Ω_max of the LQR gain (Procedure 2.2; the book only draws it, Fig.
/// 7.3), icgen's figures: 76 rows after 19 iterations.
///
/// X of the book is given by |y| <= 8 only, which leaves directions of R^6 open; the
/// example file adds a loose box |x_i| <= 1000 to make X bounded. The test checks that
/// the box does not shape the set: with a box ten times larger Ω_max is the same set.
#[test]
fn truck_omega_max() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/truck.toml");
    let p = load_problem(&path).unwrap();
    let t = p.tol;
    let (q, r) = match &p.inner {
        icgen::spec::InnerController::Lqr { q, r } => (q.clone(), r.clone()),
        other => panic!("truck inner must be an LQR, found {other:?}"),
    };
    let nominal = p.system.model().nominal();
    let k = icgen::model::lqr(&nominal.a, &nominal.b, &q, &r, &t)
        .unwrap()
        .k;
    let om = omega_max(&p.system, &k, &SetOptions::default(), &t).unwrap();
    assert_eq!(om.set.n_rows(), 76);
    assert_eq!(om.iterations, 19);
    assert!(om.set.is_subset_of(p.system.x(), &t).unwrap());
    // The same problem with |x_i| <= 10^4 instead of 10^3.
    let c = p.system.model().output().unwrap();
    let n = 6;
    let mut f = DMatrix::zeros(2 * n + 8, n);
    let mut g = DVector::zeros(2 * n + 8);
    for i in 0..n {
        f[(2 * i, i)] = 1.0;
        f[(2 * i + 1, i)] = -1.0;
        g[2 * i] = 1e4;
        g[2 * i + 1] = 1e4;
    }
    for i in 0..4 {
        f.set_row(2 * n + 2 * i, &c.row(i));
        f.set_row(2 * n + 2 * i + 1, &(-c.row(i)));
        g[2 * n + 2 * i] = 8.0;
        g[2 * n + 2 * i + 1] = 8.0;
    }
    let x_wide = Polytope::try_new(f, g, &t).unwrap();
    let wide = with_state_set(&p, x_wide);
    let om_wide = omega_max(&wide, &k, &SetOptions::default(), &t).unwrap();
    assert!(
        om_wide.set.set_eq(&om.set, &t).unwrap(),
        "the box shapes Ω_max"
    );
}

/// Sect. 7.1 truck: Procedure 2.4 for u = sat(K_s x), K_s of (7.5) (the book: Ω_s after 5
/// iterations), icgen's figures for the first three steps.
///
/// About 20 s in the test profile (in release C_1 takes 0.9 s, C_2 2.2 s, C_3 7.8 s, C_4
/// 31 s, C_5 102 s, both past `SET_WORK_BUDGET`; `cargo bench --bench sets` times C_1..C_3). The sequence does not
/// become stationary in reach: C_1..C_5 have 266, 556, 1052, 1744,
/// 2552 rows, the excess of C_{i+1} over C_i is 2.78, 1.94, 1.41, 1.18, 1.16 (icgen
/// stops below 1e-8), and the set still widens along x_1 (sup x_1 = 587, 677, 769, 827,
/// 869 for |x_1| <= 1000 in X) and x_5. Every C_i is invariant (Remark 2.4), which the
/// test checks for C_3 independently of the projection code.
///
/// The book's x(0) of Fig. 7.4 cannot be in C_i for i <= 10: the saturation vertex
/// system E = I has no auxiliary input, so x ∈ C_i implies (A + B K_s) x ∈ C_{i-1} and
/// by induction (A + B K_s)^i x ∈ C_0 = Ω_max(K_s); the linear trajectory from x(0)
/// enters Ω_max(K_s) only at step 11 (asserted below, with the printed 4-digit A and B).
/// The book's "Ω_s after 5 iterations" containing x(0) is therefore not reproducible
/// from the printed data. truck.toml stops Procedure 2.4 at C_3
/// (`outer.max_iterations = 3`).
#[test]
fn truck_omega_s() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/truck.toml");
    let p = load_problem(&path).unwrap();
    let t = p.tol;
    let ks = match &p.outer {
        Some(icgen::spec::OuterController::Saturated { gain, .. }) => gain.clone(),
        other => panic!("truck outer must be saturated, found {other:?}"),
    };
    let nominal = p.system.model().nominal();
    let (a, b) = (&nominal.a, &nominal.b);
    let c0 = omega_max(&p.system, &ks, &SetOptions::default(), &t)
        .unwrap()
        .set;
    assert_eq!(c0.n_rows(), 126);
    let book_x0 = DVector::from_vec(vec![-185.6830, 9.1019, 1.1120, 8.0000, -1.1019, -4.9729]);
    let a_s = a + b * &ks;
    let entry = (0..100)
        .scan(book_x0.clone(), |x, k| {
            let here = (k, c0.max_violation(x) <= 0.0);
            *x = &a_s * &*x;
            Some(here)
        })
        .find(|&(_, inside)| inside)
        .map(|(k, _)| k);
    assert_eq!(entry, Some(11), "(A + B K_s)^k x(0) enters Ω_max(K_s)");
    let mut sets = vec![c0];
    for rows in [266, 556, 1052] {
        let next = omega_s_step(&p.system, &ks, sets.last().unwrap(), &t).unwrap();
        assert_eq!(next.n_rows(), rows);
        assert!(next.is_subset_of(p.system.x(), &t).unwrap());
        assert!(
            sets.last().unwrap().is_subset_of(&next, &t).unwrap(),
            "C_i ⊆ C_(i+1)"
        );
        sets.push(next);
    }
    let c3 = sets.last().unwrap();
    // E = I: u = K_s x everywhere, (A + B K_s) C_3 ⊆ C_3 by one LP per row.
    let a_cl = a + b * &ks;
    for i in 0..c3.n_rows() {
        let (f, g) = c3.row(i);
        let (h, _) = c3.support(&(a_cl.transpose() * &f), &t).unwrap();
        assert!(
            h <= g + 1e-7,
            "E = I leaves C_3 through row {i} by {}",
            h - g
        );
    }
    // The other saturation vertex systems, and the saturated loop itself, at the
    // vertices of C_3 that maximise its row normals: some v ∈ U steers each system in.
    let eye = DMatrix::<f64>::identity(2, 2);
    for i in 0..c3.n_rows() {
        let (_, x) = c3.support(&c3.row(i).0, &t).unwrap();
        let sat = (&ks * &x).map(|v| v.clamp(-0.5, 0.5));
        assert!(
            c3.max_violation(&(a * &x + b * sat)) <= 1e-7,
            "sat(K_s x) leaves C_3"
        );
        for e in icgen::sets::saturation_vertices(2) {
            let free = b * (&eye - &e);
            let fixed = (a + b * &e * &ks) * &x;
            // v ∈ [-0.5, 0.5]^2 with F (fixed + free v) <= g.
            let mut rows_a = DMatrix::zeros(c3.n_rows() + 4, 2);
            let mut rows_b = DVector::zeros(c3.n_rows() + 4);
            rows_a
                .view_mut((0, 0), (c3.n_rows(), 2))
                .copy_from(&(c3.a() * &free));
            rows_b
                .rows_mut(0, c3.n_rows())
                .copy_from(&(c3.b() - c3.a() * &fixed));
            for k in 0..2 {
                rows_a[(c3.n_rows() + 2 * k, k)] = 1.0;
                rows_a[(c3.n_rows() + 2 * k + 1, k)] = -1.0;
                rows_b[c3.n_rows() + 2 * k] = 0.5;
                rows_b[c3.n_rows() + 2 * k + 1] = 0.5;
            }
            // Minimising the worst row excess s: feasible iff s* <= 0.
            let mut a_s = DMatrix::zeros(rows_a.nrows(), 3);
            a_s.view_mut((0, 0), (rows_a.nrows(), 2)).copy_from(&rows_a);
            for r in 0..c3.n_rows() {
                a_s[(r, 2)] = -1.0;
            }
            let c = DVector::from_vec(vec![0.0, 0.0, 1.0]);
            let s = icgen::opt::lp::minimize(&c, &a_s, &rows_b, &t).unwrap();
            assert!(
                s.objective <= 1e-7,
                "E = diag({}, {}) has no admissible v at a vertex of C_3: {}",
                e[(0, 0)],
                e[(1, 1)],
                s.objective
            );
        }
    }
    // The book's x(0): outside, as the doc comment explains.
    let x0 = DVector::from_vec(vec![-185.6830, 9.1019, 1.1120, 8.0000, -1.1019, -4.9729]);
    for set in &sets[1..] {
        let v = set.max_violation(&x0);
        assert!(v > 0.1 && v < 0.15, "x(0) exceeds C_i by {v}");
    }
}
