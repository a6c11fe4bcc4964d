//! Interpolating control via QP between linear controllers (issue 12; Sect. 4.5,
//! Algorithm 4.3; robust: Sect. 5.3): the book's Ex. 4.4 and Ex. 5.3 to the printed
//! digits, the implicit law against the explicit one and against Clarabel's solution of
//! the same QP, the Lyapunov function V_1 along closed loops, and bad input.

use std::process::Command;

use icgen::control::{
    lyapunov_margin, InterpolationCost, LyapunovMatrix, ProblemLaw, QpInterpolation,
};
use icgen::opt::qp::{self, QuadraticProgram};
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::{load_problem, parse_problem, Problem};
use icgen::testing::{example, SplitMix64};
use icgen::Tol;
use nalgebra::{dmatrix, DMatrix, DVector};

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
}

fn law_of(p: &Problem) -> (ProblemSets, ProblemLaw) {
    let sets = ProblemSets::compute(p, &Silent).unwrap();
    let law = ProblemLaw::compute(p, &sets).unwrap();
    (sets, law)
}

/// The P_i of a law with the cost of Sect. 4.5–5.4.
fn per_controller(qi: &QpInterpolation) -> &[LyapunovMatrix] {
    match &qi.cost {
        InterpolationCost::PerController(l) => l,
        InterpolationCost::Iss(_) => panic!("an ISS cost"),
    }
}

/// `rows` (normalised, any order) equal the printed rows to the printed 4 digits.
fn assert_rows(name: &str, a: &DMatrix<f64>, b: &DVector<f64>, printed: &[[f64; 3]]) {
    assert_eq!(a.nrows(), printed.len(), "{name}: row count");
    for row in printed {
        let found = (0..a.nrows()).any(|i| {
            (a[(i, 0)] - row[0]).abs() <= 5.1e-5
                && (a[(i, 1)] - row[1]).abs() <= 5.1e-5
                && (b[i] - row[2]).abs() <= 5.1e-5
        });
        assert!(found, "{name}: no row {row:?} in\n{a}{b}");
    }
}

/// Symmetric pairs ±(a, b) of the book's listings.
fn pairs(half: &[[f64; 3]]) -> Vec<[f64; 3]> {
    half.iter()
        .flat_map(|r| [*r, [-r[0], -r[1], r[2]]])
        .collect()
}

/// Ex. 4.4: Ω_1 (4 rows) and Ω_2 (20 rows) as printed, P_2 of (4.68) to 4 digits, and
/// inside Ω_1 the law is K_1 x (the QP's trivial solution).
#[test]
fn example_4_4_book_numbers() {
    let p = load_problem(&example("ex4_4.toml")).unwrap();
    let (sets, law) = law_of(&p);
    let o1 = &sets.omega_max.set;
    assert_rows(
        "Ω_1",
        o1.a(),
        o1.b(),
        &pairs(&[[1.0, 0.0, 10.0], [-0.1211, -0.9926, 1.2851]]),
    );
    let o2 = &sets.controllers[0].omega.set;
    assert_rows(
        "Ω_2",
        o2.a(),
        o2.b(),
        &pairs(&[
            [1.0, 0.0, 10.0],
            [-0.2266, -0.9740, 3.3878],
            [0.7948, 0.6069, 8.5177],
            [-0.1796, -0.9837, 3.1696],
            [-0.1425, -0.9898, 3.0552],
            [-0.1117, -0.9937, 3.0182],
            [-0.0850, -0.9964, 3.0449],
            [-0.0610, -0.9981, 3.1299],
            [-0.0386, -0.9993, 3.2732],
            [-0.0170, -0.9999, 3.4795],
        ]),
    );
    let qi = law.qp_interpolation.as_ref().unwrap();
    let p2 = &per_controller(qi)[0].p;
    let book = dmatrix![5.1917, 9.9813; 9.9813, 101.2651];
    assert!((p2 - &book).amax() <= 5.1e-5, "P_2 = {p2}");
    assert!(!per_controller(qi)[0].given);
    assert!(per_controller(qi)[0].margin >= -1e-8);
    // Inside Ω_1: r_2 = 0, λ_2 = 0, u = K_1 x.
    let tol = Tol::default();
    for x in [[0.0, 0.0], [5.0, -0.5], [-9.0, 1.0]] {
        let x = DVector::from_row_slice(&x);
        assert!(o1.contains_point(&x, &tol));
        let s = qi.control(&x, &[], &tol).unwrap();
        assert!(s.r[1].amax() < 1e-9 && s.lambda[1].abs() < 1e-9, "{s:?}");
        assert!((&s.u - &sets.inner_gain * &x).amax() < 1e-9);
        assert!(s.v1.abs() < 1e-12);
    }
}

/// Ex. 5.3: the robust Ω_1 (8 rows) and Ω_2 (12 rows) as printed; P_2 has the book's
/// trace and diagonal to 4 digits; its off-diagonal entry is 7.9917 where the book
/// prints 7.9919. icgen's P satisfies (5.25) (checked independently of the solver) and
/// has the book's trace to the printed digits; the printed P satisfies (5.25) as well,
/// up to the rounding of its digits. Two feasible points with one trace: the printed
/// digits do not decide between them, and (5.26) asks for nothing more.
#[test]
fn example_5_3_book_numbers() {
    let p = load_problem(&example("ex5_3.toml")).unwrap();
    let (sets, law) = law_of(&p);
    let o1 = &sets.omega_max.set;
    assert_rows(
        "Ω_1",
        o1.a(),
        o1.b(),
        &pairs(&[
            [1.0, 0.0036, 1.3699],
            [0.9916, 0.1297, 1.1001],
            [0.8985, -0.4391, 2.3202],
            [-0.9130, -0.4079, 0.5041],
        ]),
    );
    let o2 = &sets.controllers[0].omega.set;
    assert_rows(
        "Ω_2",
        o2.a(),
        o2.b(),
        &pairs(&[
            [0.9352, 0.3541, 9.5779],
            [0.9806, 0.1961, 9.8058],
            [-0.5494, -0.8355, 8.2385],
            [1.0, 0.0, 10.0],
            [0.0, 1.0, 10.0],
            [-0.6142, -0.7892, 7.8137],
        ]),
    );
    let qi = law.qp_interpolation.as_ref().unwrap();
    let p2 = &per_controller(qi)[0].p;
    let book = dmatrix![17.5066, 7.9919; 7.9919, 16.7525];
    assert!((p2[(0, 0)] - book[(0, 0)]).abs() <= 5.1e-5, "P_2 = {p2}");
    assert!((p2[(1, 1)] - book[(1, 1)]).abs() <= 5.1e-5, "P_2 = {p2}");
    assert!((p2[(0, 1)] - book[(0, 1)]).abs() <= 3e-4, "P_2 = {p2}");
    assert!((p2.trace() - book.trace()).abs() <= 1e-4);
    let k2 = &sets.controllers[0].gain;
    let (q2, r2) = (DMatrix::identity(2, 2), dmatrix![0.001]);
    let model = p.system.model();
    let k2 = std::slice::from_ref(k2);
    assert!(lyapunov_margin(model, k2, &q2, &r2, p2) >= -1e-8);
    // The printed P satisfies (5.25) up to the rounding of its 4 digits.
    assert!(lyapunov_margin(model, k2, &q2, &r2, &book) >= -1e-4);
}

/// Ex. 4.5 (saturated controller, Sect. 4.6): Ω_1 (4 rows) and Ω_s^{H_2} (20 rows) as
/// printed, with the book's H_2 (4.87); P_2 of (4.84) as printed, to one unit in the
/// last printed digit off the diagonal (9.8906 against 9.8907: icgen's satisfies (4.83),
/// checked independently, and the trace agrees with the printed P's to 1e-4); the
/// input is `K_1 r_1 + λ_2 sat(K_2 r_2 / λ_2)`, in U even where K_2 x alone would not be.
#[test]
fn example_4_5_book_numbers() {
    let p = load_problem(&example("ex4_5.toml")).unwrap();
    let (sets, law) = law_of(&p);
    let o1 = &sets.omega_max.set;
    assert_rows(
        "Ω_1",
        o1.a(),
        o1.b(),
        &pairs(&[[0.3919, -0.9200, 1.4521], [-0.6490, -0.7608, 0.6831]]),
    );
    let c2 = &sets.controllers[0];
    assert_eq!(
        c2.auxiliary_gain.as_ref().unwrap(),
        &dmatrix![-0.0669, -0.2875]
    );
    let o2 = &c2.omega.set;
    assert_rows(
        "Ω_s^H_2",
        o2.a(),
        o2.b(),
        &pairs(&[
            [-0.0170, -0.9999, 3.4795],
            [-0.0386, -0.9993, 3.2732],
            [-0.0610, -0.9981, 3.1299],
            [-0.0850, -0.9964, 3.0449],
            [-0.1117, -0.9937, 3.0182],
            [-0.1425, -0.9898, 3.0552],
            [0.7948, 0.6069, 8.5177],
            [-0.1796, -0.9837, 3.1696],
            [1.0, 0.0, 10.0],
            [-0.2266, -0.9740, 3.3878],
        ]),
    );
    let qi = law.qp_interpolation.as_ref().unwrap();
    let p2 = &per_controller(qi)[0].p;
    let book = dmatrix![5.4929, 9.8907; 9.8907, 104.1516];
    assert!((p2[(0, 0)] - book[(0, 0)]).abs() <= 5.1e-5, "P_2 = {p2}");
    assert!((p2[(1, 1)] - book[(1, 1)]).abs() <= 5.1e-5, "P_2 = {p2}");
    assert!((p2[(0, 1)] - book[(0, 1)]).abs() <= 1.6e-4, "P_2 = {p2}");
    assert!((p2.trace() - book.trace()).abs() <= 1e-4);
    let gains = icgen::control::decrease_gains(&c2.gain, c2.auxiliary_gain.as_ref());
    assert_eq!(gains.len(), 2);
    let (q2, r2) = (DMatrix::identity(2, 2), dmatrix![0.001]);
    assert!(lyapunov_margin(p.system.model(), &gains, &q2, &r2, p2) >= -1e-8);
    // The book's x(0) lies where K_2 x alone exceeds |u| <= 1; the law's input does not.
    let tol = Tol::default();
    let x0 = DVector::from_row_slice(&[-9.79, -1.2]);
    assert!((&c2.gain * &x0)[0].abs() > 1.0);
    let s = qi.control(&x0, &[], &tol).unwrap();
    assert!(s.u[0].abs() <= 1.0 + 1e-12, "u = {}", s.u);
    let (l2, r2v) = (s.lambda[1], &s.r[1]);
    let expect = &sets.inner_gain * &s.r[0]
        + DVector::from_element(1, l2 * ((&c2.gain * r2v)[0] / l2).clamp(-1.0, 1.0));
    assert!((&s.u - expect).amax() < 1e-12);
}

/// Ex. 5.4 (robust, saturated, the book's H_2 (5.51)): Ω_1 (8 rows) and Ω_s^{H_2}
/// (12 rows) as printed (the same sets as Ex. 5.3's: H_2 here is K_2 there); P_2 of
/// (4.84) with the printed diagonal and trace, and the off-diagonal entry one unit in
/// the last printed digit away (7.9918 against 7.9919), checked against (4.83) at both
/// model vertices.
#[test]
fn example_5_4_book_numbers() {
    let p = load_problem(&example("ex5_4.toml")).unwrap();
    let (sets, law) = law_of(&p);
    assert_rows(
        "Ω_1",
        sets.omega_max.set.a(),
        sets.omega_max.set.b(),
        &pairs(&[
            [1.0, 0.0036, 1.3699],
            [0.9916, 0.1297, 1.1001],
            [0.8985, -0.4391, 2.3202],
            [-0.9130, -0.4079, 0.5041],
        ]),
    );
    let c2 = &sets.controllers[0];
    assert_rows(
        "Ω_s^H_2",
        c2.omega.set.a(),
        c2.omega.set.b(),
        &pairs(&[
            [0.9352, 0.3541, 9.5779],
            [0.9806, 0.1961, 9.8058],
            [-0.5494, -0.8355, 8.2385],
            [1.0, 0.0, 10.0],
            [0.0, 1.0, 10.0],
            [-0.6142, -0.7892, 7.8137],
        ]),
    );
    let p2 = &per_controller(law.qp_interpolation.as_ref().unwrap())[0].p;
    let book = dmatrix![17.5066, 7.9919; 7.9919, 16.7524];
    assert!((p2[(0, 0)] - book[(0, 0)]).abs() <= 5.1e-5, "P_2 = {p2}");
    assert!((p2[(1, 1)] - book[(1, 1)]).abs() <= 5.1e-5, "P_2 = {p2}");
    assert!((p2[(0, 1)] - book[(0, 1)]).abs() <= 1.6e-4, "P_2 = {p2}");
    assert!((p2.trace() - book.trace()).abs() <= 1.1e-4);
    let gains = icgen::control::decrease_gains(&c2.gain, c2.auxiliary_gain.as_ref());
    let (q2, r2) = (DMatrix::identity(2, 2), dmatrix![1e-4]);
    assert!(lyapunov_margin(p.system.model(), &gains, &q2, &r2, p2) >= -1e-8);
}

/// The QP at random states of Ω equals Clarabel's solution of the same program (an
/// independent interior-point method), and the explicit law's input equals the
/// implicit one's (the QP is strictly convex, so its optimum is unique); both laws'
/// inputs lie in U.
#[test]
fn implicit_equals_explicit_and_interior_point() {
    let tol = Tol::default();
    let oracle = Tol::builder().solver(1e-12).build().unwrap();
    for file in ["ex4_4.toml", "ex5_3.toml", "ex4_5.toml", "ex5_4.toml"] {
        let p = load_problem(&example(file)).unwrap();
        let (_, law) = law_of(&p);
        let qi = law.qp_interpolation.as_ref().unwrap();
        let explicit = law.explicit.as_ref().unwrap();
        let domain = &qi.domain;
        let vs = domain.vertices(&tol).unwrap();
        let mut rng = SplitMix64::new(7);
        let mut checked = 0;
        while checked < 2000 {
            // Random convex combinations of the domain's vertices.
            let w: Vec<f64> = vs.iter().map(|_| -(1.0 - rng.uniform()).ln()).collect();
            let total: f64 = w.iter().sum();
            let x = vs
                .iter()
                .zip(&w)
                .fold(DVector::zeros(2), |acc, (v, wi)| acc + v * (wi / total));
            let step = qi.control(&x, &[], &tol).unwrap();
            let e = explicit.eval(&x, &tol).expect("x in the explicit domain");
            assert!(
                (&e.u - &step.u).amax() <= 1e-7,
                "{file} x = {x}: {} vs {}",
                e.u,
                step.u
            );
            assert!(p.system.u().max_violation(&step.u) <= 1e-9);
            if checked % 20 == 0 {
                let program = QuadraticProgram::new(
                    &qi.h * 2.0,
                    DVector::zeros(qi.h.nrows()),
                    qi.g.clone(),
                    &qi.s + &qi.e * &x,
                );
                let ip = qp::minimize_interior_point(&program, &oracle).unwrap();
                let v_ip = ip.z.dot(&(&qi.h * &ip.z));
                assert!(
                    (v_ip - step.v1).abs() <= 1e-6 * (1.0 + step.v1),
                    "{file} x = {x}: V_1 {} vs Clarabel {v_ip}",
                    step.v1
                );
            }
            checked += 1;
        }
    }
}

/// V_1 is a Lyapunov function (Theorems 4.11, 5.3): along closed loops from the book's
/// x(0) and from the domain's vertices, with random model sequences for Ex. 5.3, V_1
/// never increases, the constraints hold, and warm starts give the cold-start input.
#[test]
fn v1_decreases_along_closed_loops() {
    let tol = Tol::default();
    for (file, book_x0) in [
        ("ex4_4.toml", [6.82, 1.889]),
        ("ex5_3.toml", [0.338, 9.6181]),
    ] {
        let p = load_problem(&example(file)).unwrap();
        let (_, law) = law_of(&p);
        let qi: &QpInterpolation = law.qp_interpolation.as_ref().unwrap();
        let mut starts = vec![DVector::from_row_slice(&book_x0)];
        starts.extend(qi.domain.vertices(&tol).unwrap());
        let model = p.system.model().vertices();
        let mut rng = SplitMix64::new(3);
        for x0 in starts {
            let mut x = x0.clone();
            let mut warm = Vec::new();
            let mut last = f64::INFINITY;
            for k in 0..60 {
                let s = qi.control(&x, &warm, &tol).unwrap();
                let cold = qi.control(&x, &[], &tol).unwrap();
                assert!((&s.u - &cold.u).amax() <= 1e-9);
                assert!(
                    s.v1 <= last + 1e-9 * (1.0 + last.abs().min(1e12)),
                    "{file} from {x0}: V_1({k}) = {} > {last}",
                    s.v1
                );
                assert!(
                    p.system.x().max_violation(&x) <= 1e-9,
                    "{file}: x({k}) = {x}"
                );
                assert!(p.system.u().max_violation(&s.u) <= 1e-9);
                last = s.v1;
                warm = s.active;
                let a = rng.uniform();
                let (m0, m1) = (&model[0], &model[model.len() - 1]);
                x = (&m0.a * &x + &m0.b * &s.u) * a + (&m1.a * &x + &m1.b * &s.u) * (1.0 - a);
            }
            assert!(last < 1e-6, "{file} from {x0}: V_1(60) = {last}");
        }
    }
}

fn parse_err(toml: &str) -> String {
    match parse_problem(toml) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted:\n{toml}"),
    }
}

const PLANT: &str = r#"
name = "t"
[plant]
A = [[1.0, 1.0], [0.0, 1.0]]
B = [[1.0], [0.3]]
[constraints]
x = { lower = [-10, -5], upper = [10, 5] }
u = { lower = [-1], upper = [1] }
[inner]
gain = [[-0.0942, -0.7724]]
"#;

/// Bad input is refused with the key named: too few controllers, [[controller]] with
/// another law, both gain and lqr, wrong sizes, a non-definite P, and (exit 2 from the
/// law stage) a given P that violates (4.61) and a gain that does not stabilise.
#[test]
fn bad_controllers_are_named() {
    let law = "[law]\nkind = \"interpolating-qp\"\n";
    let m = parse_err(&format!("{PLANT}{law}"));
    assert!(
        m.contains("controller") && m.contains("at least two"),
        "{m}"
    );
    let m = parse_err(&format!(
        "{PLANT}[[controller]]\ngain = [[-0.07, -0.29]]\n[outer]\nkind = \"vertex\"\nhorizon = 5\n[law]\nkind = \"interpolating-lp\"\n"
    ));
    assert!(
        m.contains("only used with law.kind = \"interpolating-qp\""),
        "{m}"
    );
    let m = parse_err(&format!(
        "{PLANT}[[controller]]\ngain = [[-0.07, -0.29]]\nlqr = {{ Q = [[1, 0], [0, 1]], R = [[1]] }}\n{law}"
    ));
    assert!(m.contains("controller[1]") && m.contains("not both"), "{m}");
    let m = parse_err(&format!(
        "{PLANT}[[controller]]\ngain = [[-0.07, -0.29, 1]]\n{law}"
    ));
    assert!(m.contains("controller[1].gain"), "{m}");
    let m = parse_err(&format!(
        "{PLANT}[[controller]]\ngain = [[-0.07, -0.29]]\nweights = {{ Q = [[1]], R = [[1]] }}\n{law}"
    ));
    assert!(m.contains("controller[1].weights.Q"), "{m}");
    let m = parse_err(&format!(
        "{PLANT}[[controller]]\ngain = [[-0.07, -0.29]]\nlyapunov = [[1, 2], [2, 1]]\n{law}"
    ));
    assert!(m.contains("controller[1].lyapunov"), "{m}");
    let m = parse_err(&format!(
        "{PLANT}[[controller]]\ngain = [[-0.07, -0.29]]\nauxiliary_gain = [[-0.06, -0.28]]\n{law}"
    ));
    assert!(
        m.contains("controller[1].auxiliary_gain") && m.contains("saturated = true"),
        "{m}"
    );
    let m = parse_err(
        &format!("{PLANT}[[controller]]\ngain = [[-0.4, -2.0]]\nsaturated = true\n{law}").replace(
            "u = { lower = [-1], upper = [1] }",
            "u = { F = [[1], [-1]], g = [1, 1] }",
        ),
    );
    assert!(
        m.contains("controller[1].saturated") && m.contains("box"),
        "{m}"
    );

    let dir = std::env::temp_dir().join(format!("icgen-qpi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, extra, expect) in [
        (
            "bad_p.toml",
            "[[controller]]\ngain = [[-0.0669, -0.2875]]\nlyapunov = [[1, 0], [0, 1]]\n",
            "controller[1].lyapunov",
        ),
        (
            "unstable.toml",
            "[[controller]]\ngain = [[0.5, 0.5]]\n",
            "controller[1]",
        ),
    ] {
        let f = dir.join(name);
        std::fs::write(&f, format!("{PLANT}{extra}{law}")).unwrap();
        let out = icgen().args(["law", f.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(expect), "{name}: {err}");
    }
}

/// `icgen simulate` reports V_1 (non-increasing from the book's x(0)) and writes it as
/// the CSV's `v1` column, which equals the QP's V_1 at the CSV's states in law.toml's
/// units (V_1 does not depend on the units the QP is solved in).
#[test]
fn simulate_reports_v1() {
    let tol = Tol::default();
    let path = example("ex4_4.toml");
    let csv = std::env::temp_dir().join(format!("icgen-qpi-v1-{}.csv", std::process::id()));
    let out = icgen()
        .args([
            "simulate",
            path.to_str().unwrap(),
            "--x0",
            "6.82,1.889",
            "--steps",
            "25",
            "--law",
            "implicit",
            "--csv",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("V_1 (Lyapunov function (4.64))"), "{text}");
    assert!(text.contains("non-increasing"), "{text}");
    let p = load_problem(&path).unwrap();
    let (_, law) = law_of(&p);
    let qi = law.qp_interpolation.as_ref().unwrap();
    let doc = std::fs::read_to_string(&csv).unwrap();
    let mut lines = doc.lines();
    assert_eq!(lines.next(), Some("k,x1,x2,u1,c,v1"));
    for line in lines {
        let cells: Vec<f64> = line
            .split(',')
            .map(|c| {
                if c.is_empty() {
                    f64::NAN
                } else {
                    c.parse().unwrap()
                }
            })
            .collect();
        let x = DVector::from_row_slice(&cells[1..3]);
        let v1 = qi.control(&x, &[], &tol).unwrap().v1;
        assert!(
            (cells[5] - v1).abs() <= 1e-7 * (1.0 + v1),
            "{line}: V_1 = {v1}"
        );
    }
}
