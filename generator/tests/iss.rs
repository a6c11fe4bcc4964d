//! Interpolating control via QP with the ISS cost (issue 12; Sect. 5.5, Algorithm 5.4):
//! Ex. 5.5's θ and P_11 against the book, the printed P checked against (5.72), the ISS
//! decrease (5.77) along closed loops with disturbances for the block-diagonal and the
//! full P, the QP against Clarabel's interior-point solution, and bad input.

use std::process::Command;

use icgen::control::{
    given_iss_matrix, InterpolationCost, IssData, IssMatrix, IssStructure, ProblemLaw,
    QpInterpolation,
};
use icgen::model::Rescale;
use icgen::opt::qp::{self, QuadraticProgram};
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::{load_problem, parse_problem, Problem};
use icgen::testing::{example, SplitMix64};
use icgen::Tol;
use nalgebra::{DMatrix, DVector};

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
}

fn law_of(p: &Problem) -> (ProblemSets, ProblemLaw) {
    let sets = ProblemSets::compute(p, &Silent).unwrap();
    let law = ProblemLaw::compute(p, &sets).unwrap();
    (sets, law)
}

fn iss_of(qi: &QpInterpolation) -> &IssMatrix {
    match &qi.cost {
        InterpolationCost::Iss(m) => m,
        InterpolationCost::PerController(_) => panic!("not an ISS cost"),
    }
}

/// Ex. 5.5 with the ISS cost of the given structure.
fn ex5_5(structure: &str) -> Problem {
    let text = std::fs::read_to_string(example("ex5_5.toml")).unwrap();
    parse_problem(&text.replace(
        "structure = \"block-diagonal\"",
        &format!("structure = \"{structure}\""),
    ))
    .unwrap()
}

/// The book's P of Ex. 5.5: its P_11 and its P_ss (printed as "P_33").
fn book_p(p11: Option<&DMatrix<f64>>) -> DMatrix<f64> {
    let mut p = DMatrix::zeros(6, 6);
    let book_p11 = DMatrix::from_row_slice(2, 2, &[76.2384, 11.4260, 11.4260, 3.6285]);
    p.view_mut((0, 0), (2, 2))
        .copy_from(p11.unwrap_or(&book_p11));
    p.view_mut((2, 2), (4, 4))
        .copy_from(&DMatrix::from_row_slice(
            4,
            4,
            &[
                2468.4, 1622.9, -144.2, 105.2, //
                1622.9, 4164.3, -81.6, -160.6, //
                -144.2, -81.6, 865.7, 278.4, //
                105.2, -160.6, 278.4, 967.8,
            ],
        ));
    p
}

/// Ex. 5.5: (5.73) with P block-diagonal (5.78) gives θ = 41150 as printed, and P_11 to
/// 3e-4 (76.23815 against the printed 76.2384, 11.42593 against 11.4260, 3.62848 against
/// 3.6285). P_ss differs (2142.6 against the printed 2468.4 in the corner): the printed
/// P satisfies (5.72), checked independently, but only with θ = 41198, 0.12% above the
/// optimum that the book prints and icgen's P attains, and the excess is in P_ss (with
/// icgen's P_11 in its place θ stays 41198), whose entries are printed to one decimal. The book's x(0), a vertex of Ω_3 printed to 4 decimals ("feasible for
/// u = K_3 x"), lies within 2e-5 of icgen's Ω_3.
#[test]
fn example_5_5_book_numbers() {
    let p = load_problem(&example("ex5_5.toml")).unwrap();
    let (sets, law) = law_of(&p);
    let qi = law.qp_interpolation.as_ref().unwrap();
    let m = iss_of(qi);
    assert_eq!(m.structure, IssStructure::BlockDiagonal);
    assert!(!m.given);
    assert!((m.theta - 41150.0).abs() < 0.5, "θ = {}", m.theta);
    assert!(m.margin >= -1e-8, "margin {}", m.margin);
    let book = book_p(None);
    for (i, j) in [(0, 0), (0, 1), (1, 1)] {
        assert!(
            (m.p[(i, j)] - book[(i, j)]).abs() <= 3e-4,
            "P_11 = {}",
            m.p.view((0, 0), (2, 2))
        );
    }
    assert_eq!(m.p.view((0, 2), (2, 4)).amax(), 0.0, "(5.78): no coupling");

    let gains: Vec<DMatrix<f64>> = qi.gains.clone();
    // The law is returned in law.toml's units.
    let q = DMatrix::identity(2, 2);
    let r = DMatrix::identity(1, 1);
    let data = IssData {
        model: p.system.model(),
        gains: &gains,
        q: &q,
        r: &r,
    };
    let printed = given_iss_matrix(&data, &book, "law.iss.P").unwrap();
    assert!(
        (printed.theta - 41198.0).abs() < 5.0,
        "the printed P: θ = {}",
        printed.theta
    );
    let p11 = m.p.view((0, 0), (2, 2)).into_owned();
    let mixed = given_iss_matrix(&data, &book_p(Some(&p11)), "law.iss.P").unwrap();
    // No valid P does better than the optimum; the 0.12% is in the printed P_ss.
    assert!(
        mixed.theta >= m.theta * (1.0 - 1e-7) && (mixed.theta - printed.theta).abs() < 1.0,
        "the printed P_ss with icgen's P_11: θ = {} (optimum {}, printed P {})",
        mixed.theta,
        m.theta,
        printed.theta
    );

    let x0 = DVector::from_row_slice(&[9.6145, 1.1772]);
    let o3 = &sets.controllers[1].omega.set;
    let excess = o3.max_violation(&x0);
    assert!(
        excess > 0.0 && excess < 2e-5,
        "x(0) exceeds Ω_3 by {excess}"
    );
}

/// The ISS decrease (5.77) `V_1(k+1) - V_1(k) <= -xᵀQx - uᵀRu + θ ωᵀω`,
/// `ω = [w, λ_2 w, λ_3 w]`, along closed loops from 0.9999·x(0) and from the domain's
/// vertices with random model weights and disturbances (vertices of W and interior
/// points), for the block-diagonal and the full P; X and U hold, warm starts give the
/// cold-start input, and inside Ω_1 the block-diagonal law is K_1 x (Remark 5.3).
#[test]
fn iss_decrease_holds_along_closed_loops() {
    let tol = Tol::default();
    for structure in ["block-diagonal", "full"] {
        let p = ex5_5(structure);
        let (sets, law) = law_of(&p);
        let units = &sets.units;
        let back = units.inverse();
        let qi = law.qp_interpolation.as_ref().unwrap().rescale(units);
        let m = iss_of(law.qp_interpolation.as_ref().unwrap());
        let theta = m.theta;
        let model = p.system.model().vertices();
        let d = p.system.model().disturbance().unwrap();
        let w_vertices = d.w().vertices(&tol).unwrap();
        let q = DMatrix::identity(2, 2);
        let domain = law.qp_interpolation.as_ref().unwrap().domain.clone();
        let mut starts = vec![DVector::from_row_slice(&[9.6145, 1.1772]) * 0.9999];
        starts.extend(
            domain
                .vertices(&tol)
                .unwrap()
                .into_iter()
                .map(|v| v * 0.9999),
        );
        let mut rng = SplitMix64::new(11);
        let mut worst: f64 = f64::INFINITY;
        let mut steps = 0;
        for x0 in starts {
            let mut x = x0.clone();
            let mut warm = Vec::new();
            for k in 0..40 {
                let xs = units.state(&x);
                let s = qi.control(&xs, &warm, &tol).unwrap();
                let cold = qi.control(&xs, &[], &tol).unwrap();
                assert!((&s.u - &cold.u).amax() <= 1e-9, "{structure} k = {k}");
                // Back to law.toml's units: u = S_u ũ.
                let u = back.input(&s.u);
                assert!(
                    p.system.x().max_violation(&x) <= 1e-9,
                    "{structure}: x({k}) = {x}"
                );
                assert!(
                    p.system.u().max_violation(&u) <= 1e-9,
                    "{structure}: u = {u}"
                );
                if structure == "block-diagonal" && sets.omega_max.set.contains_point(&x, &tol) {
                    let k1 = &qi.gains[0];
                    assert!(
                        (&s.u - k1 * &xs).amax() <= 1e-9,
                        "Remark 5.3: inside Ω_1 u = K_1 x, at {x}"
                    );
                }
                let a = rng.uniform();
                let w = if rng.below(2) == 0 {
                    w_vertices[rng.below(w_vertices.len())].clone()
                } else {
                    DVector::from_fn(2, |_, _| rng.range(-0.1, 0.1))
                };
                let (m0, m1) = (&model[0], &model[1]);
                let next = (&m0.a * &x + &m0.b * &u) * a
                    + (&m1.a * &x + &m1.b * &u) * (1.0 - a)
                    + d.d() * &w;
                let after = qi.control(&units.state(&next), &[], &tol).unwrap();
                let shares: f64 = 1.0 + s.lambda.iter().skip(1).map(|l| l * l).sum::<f64>();
                let bound = theta * w.norm_squared() * shares - x.dot(&(&q * &x)) - u.dot(&u);
                let slack = bound - (after.v1 - s.v1);
                assert!(
                    slack >= -1e-7 * (1.0 + s.v1),
                    "{structure} from {x0}, k = {k}: V_1 {} -> {}, bound {bound}",
                    s.v1,
                    after.v1
                );
                worst = worst.min(slack);
                steps += 1;
                warm = s.active;
                x = next;
            }
        }
        assert!(steps > 100 && worst.is_finite());
    }
}

/// The QP (5.75) by the dual active-set method equals Clarabel's interior-point
/// solution of the same program (H, the linear term f = F x, G, w + E x) at random
/// domain states, for the full P (whose linear term is not zero).
#[test]
fn iss_qp_agrees_with_clarabel() {
    let tol = Tol::default();
    let oracle = Tol::builder().solver(1e-12).build().unwrap();
    let p = ex5_5("full");
    let (sets, law) = law_of(&p);
    let qi = law.qp_interpolation.as_ref().unwrap().rescale(&sets.units);
    assert!(qi.f_x.amax() > 0.0, "a full P couples x with the shares");
    let vs = qi.domain.vertices(&tol).unwrap();
    let mut rng = SplitMix64::new(5);
    for _ in 0..200 {
        let w: Vec<f64> = vs.iter().map(|_| -(1.0 - rng.uniform()).ln()).collect();
        let total: f64 = w.iter().sum();
        let x = vs
            .iter()
            .zip(&w)
            .fold(DVector::zeros(2), |acc, (v, wi)| acc + v * (wi / total));
        let step = qi.control(&x, &[], &tol).unwrap();
        let program =
            QuadraticProgram::new(&qi.h * 2.0, &qi.f_x * &x, qi.g.clone(), &qi.s + &qi.e * &x);
        let ip = qp::minimize_interior_point(&program, &oracle).unwrap();
        let v_ip = ip.z.dot(&(&qi.h * &ip.z)) + (&qi.f_x * &x).dot(&ip.z) + x.dot(&(&qi.v_x * &x));
        assert!(
            (v_ip - step.v1).abs() <= 1e-6 * (1.0 + step.v1.abs()),
            "x = {x}: V_1 {} against Clarabel {v_ip}",
            step.v1
        );
    }
}

fn parse_err(toml: &str) -> String {
    match parse_problem(toml) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted:\n{toml}"),
    }
}

/// Bad `[law.iss]` input is refused with the key named (exit 2 for a given P that no θ
/// makes satisfy (5.70)); a given P is used as given, with its θ.
#[test]
fn bad_iss_input_is_named() {
    let text = std::fs::read_to_string(example("ex5_5.toml")).unwrap();
    let with = |from: &str, to: &str| {
        assert!(text.contains(from), "{from}");
        text.replace(from, to)
    };
    let m = parse_err(&with(
        "structure = \"block-diagonal\"",
        "structure = \"diagonal\"",
    ));
    assert!(m.contains("law.iss.structure"), "{m}");
    let m = parse_err(&with("R = [[1]]\n", "R = [[1, 0], [0, 1]]\n"));
    assert!(m.contains("law.iss.R"), "{m}");
    let m = parse_err(&with(
        "gain = [[-0.0878, -0.1176]]\n",
        "gain = [[-0.0878, -0.1176]]\nweights = { Q = [[1, 0], [0, 1]], R = [[1]] }\n",
    ));
    assert!(m.contains("controller[1].weights"), "{m}");
    let m = parse_err(&with(
        "gain = [[-0.0979, -0.0499]]\n",
        "gain = [[-0.0979, -0.0499]]\nsaturated = true\n",
    ));
    assert!(
        m.contains("controller[2].saturated") && m.contains("linear"),
        "{m}"
    );
    let m = parse_err(&with(
        "structure = \"block-diagonal\"",
        "P11 = [[76.2384, 11.4260], [11.4260, 3.6285]]",
    ));
    assert!(m.contains("law.iss.Pss"), "{m}");
    let m = parse_err(&with(
        "structure = \"block-diagonal\"",
        "P = [[1, 0], [0, 1]]",
    ));
    assert!(m.contains("law.iss.P") && m.contains("6×6"), "{m}");
    let other = std::fs::read_to_string(example("ex5_2.toml")).unwrap();
    let m = parse_err(&format!(
        "{other}\n[law.iss]\nQ = [[1, 0], [0, 1]]\nR = [[1]]\n"
    ));
    assert!(
        m.contains("law.iss") && m.contains("interpolating-qp"),
        "{m}"
    );

    let dir = std::env::temp_dir().join(format!("icgen-iss-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // P = I: V does not decrease along (5.64), for no θ.
    let identity: Vec<String> = (0..6)
        .map(|i| {
            let row: Vec<&str> = (0..6).map(|j| if i == j { "1" } else { "0" }).collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let f = dir.join("bad_p.toml");
    std::fs::write(
        &f,
        with(
            "structure = \"block-diagonal\"",
            &format!("P = [{}]", identity.join(", ")),
        ),
    )
    .unwrap();
    let out = icgen().args(["law", f.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("law.iss.P") && err.contains("no θ"), "{err}");

    // The printed P, given: accepted with its θ.
    let f = dir.join("book_p.toml");
    std::fs::write(
        &f,
        with(
            "structure = \"block-diagonal\"",
            "P11 = [[76.2384, 11.4260], [11.4260, 3.6285]]\nPss = [[2468.4, 1622.9, -144.2, 105.2], [1622.9, 4164.3, -81.6, -160.6], [-144.2, -81.6, 865.7, 278.4], [105.2, -160.6, 278.4, 967.8]]",
        ),
    )
    .unwrap();
    let out = icgen().args(["law", f.to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("(given, block-diagonal): θ = 4119"), "{text}");
}

/// `icgen law` prints θ and P; `icgen simulate` from (near) the book's x(0) reports the
/// ISS decrease (5.77) holding at every step, and the closed loop stays in X and U.
#[test]
fn cli_reports_the_iss_cost() {
    let path = example("ex5_5.toml");
    let out = icgen()
        .args(["law", path.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        text.contains("LMI (5.73), min θ, block-diagonal): θ = 41149.7"),
        "{text}"
    );
    let out = icgen()
        .args(["law", path.to_str().unwrap(), "--json", "-"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["explicit"], false);
    let iss = &doc["cost"]["iss"];
    assert!(
        (iss["theta"].as_f64().unwrap() - 41150.0).abs() < 0.5,
        "{doc}"
    );
    assert_eq!(iss["structure"], "block-diagonal");
    assert_eq!(iss["p"].as_array().unwrap().len(), 6);
    assert!((iss["p"][0][0].as_f64().unwrap() - 76.2384).abs() <= 3e-4);
    let out = icgen()
        .args([
            "simulate",
            path.to_str().unwrap(),
            "--x0",
            "9.6135,1.1771",
            "--steps",
            "60",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("constraint violations: X 0"), "{text}");
    assert!(text.contains("ISS Lyapunov function (5.75)"), "{text}");
    assert!(text.contains("holds at every step"), "{text}");
}

/// With two controllers the explicit ISS law is reached (the cone of Ω_3 that stops the
/// multiparametric QP of Ex. 5.5 is gone): Ex. 5.5 without K_3, block-diagonal and full
/// P (the full one puts the linear term into the multiparametric QP), certified, and
/// equal to the implicit law at random domain states.
#[test]
fn explicit_iss_law_with_two_controllers_equals_the_implicit_one() {
    let tol = Tol::default();
    let text = std::fs::read_to_string(example("ex5_5.toml")).unwrap();
    let two = text
        .replace("[[controller]]\ngain = [[-0.0979, -0.0499]]\n", "")
        .replace("explicit = false", "explicit = true");
    for structure in ["block-diagonal", "full"] {
        let p = parse_problem(&two.replace(
            "structure = \"block-diagonal\"",
            &format!("structure = \"{structure}\""),
        ))
        .unwrap();
        let (sets, law) = law_of(&p);
        assert!(law.certificate.as_ref().unwrap().holds(), "{structure}");
        let explicit = law.explicit.as_ref().unwrap();
        let qi = law.qp_interpolation.as_ref().unwrap().rescale(&sets.units);
        let back = sets.units.inverse();
        let vs = qi.domain.vertices(&tol).unwrap();
        let mut rng = SplitMix64::new(17);
        for _ in 0..1000 {
            let w: Vec<f64> = vs.iter().map(|_| -(1.0 - rng.uniform()).ln()).collect();
            let total: f64 = w.iter().sum();
            let xs = vs
                .iter()
                .zip(&w)
                .fold(DVector::zeros(2), |acc, (v, wi)| acc + v * (wi / total));
            let implicit = back.input(&qi.control(&xs, &[], &tol).unwrap().u);
            let x = back.state(&xs);
            let e = explicit.eval(&x, &tol).expect("x in the explicit domain");
            assert!(
                (&e.u - &implicit).amax() <= 1e-7,
                "{structure} x = {x}: {} against {implicit}",
                e.u
            );
        }
    }
}
