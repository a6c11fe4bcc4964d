//! Interpolation over the convex hull of invariant ellipsoids (issue 16; Sect. 4.7,
//! Alg. 4.4, and Sect. 5.6, Alg. 5.5): Ex. 4.6 and Ex. 5.6 against the book, the
//! decomposition (4.94) against an independent support-function oracle, Theorems 4.13
//! and 4.14 (recursive feasibility, λ_2 + … + λ_s non-increasing) on random model
//! realisations and random plants, and bad input named by its key.

use std::process::Command;

use icgen::control::{EllipsoidInterpolation, ProblemLaw};
use icgen::opt::ellipsoid_hull::{EllipsoidHull, BARRIER_MAX_STEPS, BARRIER_TAU_MAX};
use icgen::opt::SolverError;
use icgen::sets::ellipsoid::given_saturated_ellipsoid;
use icgen::sets::{ProblemSets, Silent};
use icgen::sim::ClosedLoop;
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

fn ellipsoid_law(law: &ProblemLaw) -> &EllipsoidInterpolation {
    law.ellipsoid_interpolation.as_ref().unwrap()
}

/// The oracle: `λ_2 + … + λ_s = t*`, the smallest t with
/// `x ∈ (1 - t) E(P_1) + t conv(E(P_2) ∪ … ∪ E(P_s))`, is by support functions
/// `sup_d (dᵀx - h_1(d)) / (h_H(d) - h_1(d))` over the directions with `dᵀx > h_1(d)`,
/// `h_i(d) = sqrt(dᵀP_i d)`, `h_H = max_{i>=2} h_i`. In 2-D, by sampling the angle.
fn oracle_outer_weight(shapes: &[DMatrix<f64>], x: &DVector<f64>) -> f64 {
    let h = |p: &DMatrix<f64>, d: &DVector<f64>| d.dot(&(p * d)).sqrt();
    let mut best = 0.0_f64;
    let samples = 200_000;
    for k in 0..samples {
        let a = std::f64::consts::TAU * k as f64 / samples as f64;
        let d = DVector::from_row_slice(&[a.cos(), a.sin()]);
        let h1 = h(&shapes[0], &d);
        let gap = d.dot(x) - h1;
        if gap <= 0.0 {
            continue;
        }
        let hh = shapes[1..].iter().map(|p| h(p, &d)).fold(0.0, f64::max);
        best = best.max(gap / (hh - h1));
    }
    best
}

/// Checks a decomposition: `Σ r_i = x`, `Σ λ_i = 1`, `λ_i >= 0`, `r_i ∈ λ_i E(P_i)`.
fn assert_decomposes(
    hull: &EllipsoidHull,
    x: &DVector<f64>,
    lambda: &[f64],
    pieces: &[DVector<f64>],
) {
    let sum: DVector<f64> = pieces.iter().fold(DVector::zeros(x.len()), |a, r| a + r);
    assert!(
        (sum - x).amax() <= 1e-12 * (1.0 + x.amax()),
        "Σ r_i != x at {x}"
    );
    assert!((lambda.iter().sum::<f64>() - 1.0).abs() <= 1e-12);
    for (i, (l, r)) in lambda.iter().zip(pieces).enumerate() {
        assert!(*l >= 0.0, "λ_{} = {l}", i + 1);
        assert!(
            hull.gauge(i, r) <= l * (1.0 + 1e-7) + 1e-12,
            "r_{} outside λ E(P): gauge {} for λ {l}",
            i + 1,
            hull.gauge(i, r)
        );
    }
}

/// Ex. 4.6: (2.55) for K_1 gives trace 47.07 as printed, P_1 within 0.02 of the printed
/// [42.27 2.82; 2.82 4.80]; the printed P_1 itself is refused (its best auxiliary gain
/// still lets E(P_1) grow by 4.8e-5: rounded to two decimals too far), the printed P_2,
/// P_3 are accepted, P_2 with the auxiliary gain of Ex. 4.5, H_2 = [-0.0669 -0.2875], to
/// the printed digits but the last. From the book's x(0) the loop is admissible and
/// λ_2 + λ_3 falls from 0.99 to 0 without increasing (Fig. 4.25).
#[test]
fn example_4_6_book_numbers() {
    let p = load_problem(&example("ex4_6.toml")).unwrap();
    let (sets, law) = law_of(&p);
    let e = &sets.ellipsoids;
    assert_eq!(e.len(), 3);
    assert!(!e[0].given && e[1].given && e[2].given);
    assert!((e[0].trace - 47.07).abs() < 0.005, "trace {}", e[0].trace);
    let book_p1 = dmatrix![42.27, 2.82; 2.82, 4.80];
    assert!((&e[0].p - &book_p1).amax() < 0.025, "P_1 = {}", e[0].p);
    let h2 = e[1].auxiliary_gain.as_ref().unwrap();
    assert!(
        (h2 - dmatrix![-0.0669, -0.2875]).amax() < 3e-4,
        "H_2 = {h2}"
    );
    let refused = given_saturated_ellipsoid(
        &p.system,
        &dmatrix![-0.95, -1.1137],
        &book_p1,
        "inner.ellipsoid",
        &p.tol,
    )
    .unwrap_err()
    .to_string();
    assert!(
        refused.contains("inner.ellipsoid") && refused.contains("grow by a factor 1 + 4.7"),
        "{refused}"
    );
    // Every given P is contractive with its H (the factor is reported).
    assert!(e[1].contraction.unwrap() > 0.0 && e[2].contraction.unwrap() > 0.0);

    let lp = ClosedLoop::try_new(&p, &sets, &law, None).unwrap();
    let t = lp.run(&[-0.64, -2.8], 40, 1).unwrap();
    assert!(t.admissible());
    let c = t.c.as_ref().unwrap();
    assert!(c[0] > 0.98 && c[0] < 1.0, "V(0) = {}", c[0]);
    assert_eq!(t.c_non_increasing, Some(true), "{c:?}");
    let zero_at = c.iter().position(|v| *v == 0.0).unwrap();
    assert!(zero_at <= 12, "λ_2 + λ_3 reaches 0 at k = {zero_at}");
    let lambda = t.lambda.as_ref().unwrap();
    assert_eq!(lambda.len(), 41);
    // Inside E(P_1) the law is sat(K_1 x) (Remark 4.12): λ_1 = 1 from then on.
    assert!(lambda[zero_at..].iter().all(|l| l == &vec![1.0, 0.0, 0.0]));
    let last = t.x.last().unwrap();
    assert!(last.iter().all(|v| v.abs() < 1e-3), "x(40) = {last:?}");
}

/// Ex. 5.6: the printed P_1, P_2 are robustly invariant with auxiliary gains icgen finds;
/// icgen's own (2.55) optima have the same trace 200 (the state bounds pin the diagonal at
/// 100) with other off-diagonal entries (the optimum is not unique). For random
/// realisations of α(k), λ_2 is non-increasing and reaches 0 (Fig. 5.23).
#[test]
fn example_5_6_book_numbers() {
    let p = load_problem(&example("ex5_6.toml")).unwrap();
    let (sets, law) = law_of(&p);
    let e = &sets.ellipsoids;
    assert_eq!(e[0].p, dmatrix![100.0, -64.4190; -64.4190, 100.0]);
    assert!(e[0].contraction.unwrap() > 0.0 && e[1].contraction.unwrap() > 0.0);
    let designed = parse_problem(
        &std::fs::read_to_string(example("ex5_6.toml"))
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with("ellipsoid"))
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .unwrap();
    let own = ProblemSets::compute(&designed, &Silent).unwrap();
    for o in &own.ellipsoids {
        assert!(!o.given);
        assert!((o.trace - 200.0).abs() < 1e-5, "trace {}", o.trace);
    }
    let lp = ClosedLoop::try_new(&p, &sets, &law, None).unwrap();
    for seed in 1..=5 {
        let t = lp.run(&[-2.96, -8.08], 40, seed).unwrap();
        assert!(t.admissible(), "seed {seed}");
        assert_eq!(t.c_non_increasing, Some(true), "seed {seed}: {:?}", t.c);
        let c = t.c.as_ref().unwrap();
        assert!(c[0] > 0.99 && c[0] < 1.0, "λ_2(0) = {}", c[0]);
        assert!(c.contains(&0.0), "seed {seed}: λ_2 never reaches 0");
    }
}

/// The decomposition (4.94) against the support-function oracle on Ex. 4.6's three
/// ellipsoids and Ex. 5.6's two, at points spread over the hull; and outside the hull it
/// reports infeasibility.
#[test]
fn decomposition_agrees_with_the_support_function_oracle() {
    let tol = Tol::default();
    let mut rng = SplitMix64::new(46);
    let mut max_steps = 0;
    for name in ["ex4_6.toml", "ex5_6.toml"] {
        let p = load_problem(&example(name)).unwrap();
        let (_, law) = law_of(&p);
        let hull = ellipsoid_law(&law).hull();
        let shapes = hull.shapes().to_vec();
        for _ in 0..12 {
            // A random point of the hull: a convex combination of boundary points.
            let w: Vec<f64> = (0..shapes.len()).map(|_| rng.uniform()).collect();
            let total: f64 = w.iter().sum();
            let mut x = DVector::zeros(2);
            for (p_i, w_i) in shapes.iter().zip(&w) {
                let d = rng.unit_vector(2);
                let l = p_i.clone().cholesky().unwrap().l();
                x += (l * d) * (w_i / total);
            }
            let d = hull.decompose(&x, &tol).unwrap();
            assert_decomposes(hull, &x, &d.lambda, &d.pieces);
            // The emitted kernels' barrier method: exact decomposition, weight within
            // its gap 2s/τ of Clarabel's.
            let b = hull.barrier_decompose(&x).unwrap();
            let bd = &b.decomposition;
            assert_decomposes(hull, &x, &bd.lambda, &bd.pieces);
            let gap = 2.0 * shapes.len() as f64 / BARRIER_TAU_MAX;
            assert!(
                (bd.outer_weight() - d.outer_weight()).abs() <= gap + 1e-7,
                "{name} at {x}: barrier {} against Clarabel {}",
                bd.outer_weight(),
                d.outer_weight()
            );
            max_steps = max_steps.max(b.steps);
            let oracle = oracle_outer_weight(&shapes, &x);
            assert!(
                (d.outer_weight() - oracle).abs() < 2e-6,
                "{name} at {x}: {} against the oracle's {oracle}",
                d.outer_weight()
            );
        }
        let far = DVector::from_row_slice(&[30.0, 30.0]);
        assert!(hull.decompose(&far, &tol).is_err());
        assert_eq!(hull.barrier_decompose(&far), Err(SolverError::Infeasible));
    }
    assert!(
        max_steps < BARRIER_MAX_STEPS / 2,
        "{max_steps} Newton steps"
    );
}

/// A random plant with two random gains: the controllers' ellipsoids by (2.55), and one
/// step of the law from random points of the hull for random model realisations stays
/// in the hull with an admissible input and no larger λ_2 + … + λ_s (Theorems 4.13,
/// 4.14).
#[test]
fn one_step_of_the_law_keeps_the_hull_and_does_not_raise_the_weight() {
    let tol = Tol::default();
    let mut rng = SplitMix64::new(2026);
    let mut tried = 0;
    let mut checked = 0;
    while checked < 3 && tried < 40 {
        tried += 1;
        let a1 = DMatrix::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 })
            + DMatrix::from_fn(2, 2, |_, _| rng.range(-0.3, 0.3));
        let a2 = &a1 + DMatrix::from_fn(2, 2, |_, _| rng.range(-0.05, 0.05));
        let b = DMatrix::from_fn(2, 1, |_, _| rng.range(0.2, 1.2));
        let k1 = DMatrix::from_fn(1, 2, |_, _| rng.range(-1.5, -0.1));
        let k2 = &k1 * rng.range(0.3, 0.7);
        let toml = format!(
            "name = \"random\"\n[plant]\nA = [{}, {}]\nB = [{}, {}]\n\
             [constraints]\nx = {{ lower = [-5, -5], upper = [5, 5] }}\nu = {{ lower = [-1], upper = [1] }}\n\
             [inner]\ngain = {}\nsaturated = true\n[[controller]]\ngain = {}\nsaturated = true\n\
             [law]\nkind = \"interpolating-ellipsoids\"\n",
            toml_matrix(&a1),
            toml_matrix(&a2),
            toml_matrix(&b),
            toml_matrix(&b),
            toml_matrix(&k1),
            toml_matrix(&k2)
        );
        let Ok(p) = parse_problem(&toml) else {
            continue;
        };
        // Gains that do not stabilise the plant have no invariant ellipsoid: skip them.
        let Ok(sets) = ProblemSets::compute(&p, &Silent) else {
            continue;
        };
        let law = ProblemLaw::compute(&p, &sets).unwrap();
        let ei = ellipsoid_law(&law);
        let hull = ei.hull();
        let model = p.system.model().vertices();
        for _ in 0..20 {
            let w = rng.uniform();
            let mut x = DVector::zeros(2);
            for (i, p_i) in hull.shapes().iter().enumerate() {
                let l = p_i.clone().cholesky().unwrap().l();
                let share = if i == 0 { w } else { 1.0 - w };
                x += (l * rng.unit_vector(2)) * (share * 0.999);
            }
            let s = ei.control(&x, &tol).unwrap();
            assert_decomposes(hull, &x, &s.lambda, &s.pieces);
            let b = hull.barrier_decompose(&x).unwrap().decomposition;
            assert_decomposes(hull, &x, &b.lambda, &b.pieces);
            assert!((b.outer_weight() - s.outer_weight()).abs() <= 4.0 / BARRIER_TAU_MAX + 1e-7);
            assert!(s.u.amax() <= 1.0 + 1e-12, "u = {}", s.u);
            let alpha = rng.uniform();
            let next = (&model[0].a * alpha + &model[1].a * (1.0 - alpha)) * &x
                + (&model[0].b * alpha + &model[1].b * (1.0 - alpha)) * &s.u;
            let after = ei.control(&next, &tol).unwrap();
            assert!(
                after.outer_weight() <= s.outer_weight() + 1e-6,
                "weight rises from {} to {}",
                s.outer_weight(),
                after.outer_weight()
            );
        }
        checked += 1;
    }
    assert_eq!(
        checked, 3,
        "only {checked} of {tried} random plants had ellipsoids"
    );
}

fn toml_matrix(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            let r: Vec<String> = m.row(i).iter().map(|v| format!("{v:?}")).collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

fn parse_err(toml: &str) -> String {
    match parse_problem(toml) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted:\n{toml}"),
    }
}

/// Bad input is refused with the key named.
#[test]
fn bad_input_is_named() {
    let text = std::fs::read_to_string(example("ex4_6.toml")).unwrap();
    let with = |from: &str, to: &str| {
        assert!(text.contains(from), "{from}");
        text.replacen(from, to, 1)
    };
    let cases = [
        (with("kind = \"interpolating-ellipsoids\"", "kind = \"interpolating-ellipsoids\"\nexplicit = true"), "law.explicit"),
        (with("[law]", "[outer]\nkind = \"saturated\"\ngain = [[-0.4, -2.0]]\n[law]"), "outer"),
        (with("ellipsoid = [[100.00, -3.10], [-3.10, 8.12]]", "ellipsoid = [[100.00, -3.10], [-3.10, 8.12]]\nweights = { Q = [[1, 0], [0, 1]], R = [[1]] }"), "controller[1].weights"),
        (with("ellipsoid = [[100.00, -3.10], [-3.10, 8.12]]", "ellipsoid = [[100.00, -3.10], [-3.10, 8.12]]\nauxiliary_gain = [[-0.07, -0.29]]"), "controller[1].auxiliary_gain"),
        (with("ellipsoid = [[100.00, -3.10], [-3.10, 8.12]]", "ellipsoid = [[1.0, 2.0], [2.0, 1.0]]"), "controller[1].ellipsoid"),
        (with("ellipsoid = [[100.00, -3.10], [-3.10, 8.12]]", "ellipsoid = [[1.0, 0.0, 0.0]]"), "controller[1].ellipsoid"),
        (with("u = { lower = [-1], upper = [1] }", "u = { F = [[1], [-1]], g = [1, 1] }"), "controller[1].saturated"),
        (with("kind = \"interpolating-ellipsoids\"", "kind = \"interpolating-qp\""), "inner.saturated"),
        (
            with("A = [[[1.0, 1.0], [0.0, 1.0]]]", "A = [[[1.0, 1.0], [0.0, 1.0]]]\nD = [[1.0], [0.0]]")
                .replacen("u = { lower = [-1], upper = [1] }", "u = { lower = [-1], upper = [1] }\nw = { lower = [-0.1], upper = [0.1] }", 1),
            "plant.D",
        ),
    ];
    for (toml, key) in cases {
        let e = parse_err(&toml);
        assert!(e.contains(key), "expected {key} in: {e}");
    }
    // One controller only.
    let single: String = text.split("[[controller]]").next().unwrap().to_string()
        + "[law]\nkind = \"interpolating-ellipsoids\"\n";
    assert!(parse_err(&single).contains("controller"));
    // An ellipsoid key with another law.
    let other = std::fs::read_to_string(example("ex4_5.toml"))
        .unwrap()
        .replacen(
            "saturated = true",
            "saturated = true\nellipsoid = [[100, 0], [0, 8]]",
            1,
        );
    assert!(parse_err(&other).contains("controller[1].ellipsoid"));
    // A given P that is not invariant: exit 2 with the key.
    let bad = with(
        "ellipsoid = [[100.00, -3.10], [-3.10, 8.12]]",
        "ellipsoid = [[100.00, 0.0], [0.0, 25.0]]",
    );
    let dir = std::env::temp_dir().join(format!("icgen-ellipsoids-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(&file, bad).unwrap();
    let out = icgen().arg("sets").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("controller[1].ellipsoid"), "{err}");
}

/// `icgen sets --json`, `icgen law --json` and `icgen simulate --csv` carry the
/// ellipsoids and the λ's.
#[test]
fn cli_reports_ellipsoids_and_lambdas() {
    let file = example("ex4_6.toml");
    let out = icgen()
        .args(["sets", "--json", "-"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = doc["sets"]["ellipsoids"].as_array().unwrap();
    assert_eq!(list.len(), 3);
    assert_eq!(
        list[1]["P"],
        serde_json::json!([[100.0, -3.1], [-3.1, 8.12]])
    );
    assert_eq!(list[0]["equation"], "2.55");
    assert_eq!(list[1]["given"], true);

    let out = icgen()
        .args(["law", "--json", "-"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["kind"], "interpolating-ellipsoids");
    assert_eq!(doc["ellipsoids"].as_array().unwrap().len(), 3);

    let dir = std::env::temp_dir().join(format!("icgen-ellipsoid-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let out = icgen()
        .args(["simulate", "--x0=-0.64,-2.8", "--steps", "20", "--csv"])
        .arg(&csv)
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let table = std::fs::read_to_string(&csv).unwrap();
    let header = table.lines().next().unwrap();
    assert!(header.ends_with(",c,lambda1,lambda2,lambda3"), "{header}");
    assert!(text.contains("Lyapunov function (4.92)") && text.contains("non-increasing"));
}

/// The truck (Sect. 7.1, 6 states) with the interpolation over ellipsoids between its
/// saturated LQR gain and its saturated outer gain, against the polyhedral domain of the
/// shipped truck law (Ω_s, Procedure 2.4 capped at C_3): the extent of either domain along
/// random directions. Slow (two 6-state set computations): run with
/// `cargo test --release -p icgen --test ellipsoid_interpolation -- --ignored --nocapture`;
/// the README reports its figures.
#[test]
#[ignore]
fn truck_region_of_attraction_against_c3() {
    let tol = Tol::default();
    let text = std::fs::read_to_string(example("truck.toml")).unwrap();
    let polyhedral = parse_problem(&text).unwrap();
    let c3 = ProblemSets::compute(&polyhedral, &Silent)
        .unwrap()
        .omega_s
        .unwrap()
        .set;
    let outer_start = text.find("[outer]").unwrap();
    let law_start = text.find("[law]").unwrap();
    let controller = text[outer_start..law_start]
        .replace("[outer]\nkind = \"saturated\"\n", "[[controller]]\n")
        .replace("max_iterations = 3\n", "saturated = true\n");
    let law_end = text[law_start..]
        .find("\n[")
        .map_or(text.len(), |e| law_start + e + 1);
    let ellipsoidal = format!(
        "{}{controller}[law]\nkind = \"interpolating-ellipsoids\"\n{}",
        &text[..outer_start].replacen("[inner]\n", "[inner]\nsaturated = true\n", 1),
        &text[law_end..]
    );
    let p = parse_problem(&ellipsoidal).unwrap();
    let (_, law) = law_of(&p);
    let hull = ellipsoid_law(&law).hull();
    let mut rng = SplitMix64::new(7);
    let mut ratios = Vec::new();
    for _ in 0..200 {
        let d = rng.unit_vector(6);
        // Extent of C_3 along d: min over rows with a·d > 0 of b / (a·d).
        let poly = c3
            .rows()
            .into_iter()
            .filter_map(|(a, b)| (a.dot(&d) > 0.0).then(|| b / a.dot(&d)))
            .fold(f64::INFINITY, f64::min);
        // Extent of the hull along d, by bisection on membership.
        let (mut lo, mut hi) = (0.0, 2.0 * poly.max(1.0));
        while hull.decompose(&(&d * hi), &tol).is_ok() {
            hi *= 2.0;
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if hull.decompose(&(&d * mid), &tol).is_ok() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        ratios.push(lo / poly);
    }
    ratios.sort_by(f64::total_cmp);
    let q = |f: f64| ratios[((ratios.len() - 1) as f64 * f) as usize];
    println!(
        "truck: extent of conv(E(P_1), E(P_2)) over the extent of C_3 along 200 random \
         directions: min {:.3}, median {:.3}, max {:.3}; trace P_1 {:.4e}, P_2 {:.4e}",
        q(0.0),
        q(0.5),
        q(1.0),
        hull.shapes()[0].trace(),
        hull.shapes()[1].trace()
    );
    assert!(ratios.iter().all(|r| r.is_finite() && *r > 0.0));
}

/// `icgen sets --svg` draws the law's invariant ellipsoids E(P_1) … E(P_s), each as a
/// smooth outline named after its controller and equation.
#[test]
fn sets_svg_draws_the_laws_ellipsoids() {
    let dir = std::env::temp_dir().join(format!("icgen-ellipsoid-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("ex4_6.svg");
    let out = icgen()
        .args(["sets", "--vertices", "never", "--svg"])
        .arg(&svg)
        .arg(example("ex4_6.toml"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let picture = std::fs::read_to_string(&svg).unwrap();
    for name in ["E(P_1) (2.55)", "E(P_2) (2.55)", "E(P_3) (2.55)"] {
        assert!(
            picture.contains(&format!(">\n{name}\n</text>")),
            "no legend {name:?}"
        );
    }
    let outlines = picture
        .split("<polygon")
        .skip(1)
        .filter(|poly| {
            let end = poly.find("/>").unwrap_or(poly.len());
            poly[..end].matches(',').count() >= 180
        })
        .count();
    assert!(outlines >= 3, "{outlines} ellipse outlines");
}

/// An input–output plant's realised hull on which Clarabel stalls (AlmostSolved at a
/// state well inside, found by the equivalence suite's `io_ellipsoids`): the law still
/// decomposes it, by the second method (the emitted kernels' own), and the answer agrees
/// with the support-function oracle and passes the exact test.
#[test]
fn a_hull_clarabel_stalls_on_is_decomposed_by_the_second_method() {
    let p = parse_problem(
        r#"name = "io_ellipsoids"
[plant]
realisation = "nominal"
[[plant.io]]
E = [-1.6, 0.7]
N = [0.3, 0.2]
[constraints]
y = { lower = [-3], upper = [3] }
u = { lower = [-1], upper = [1] }
[inner]
lqr = { Q = [[1, 0], [0, 0.1]], R = [[1]] }
[[controller]]
lqr = { Q = [[1, 0], [0, 0.1]], R = [[30]] }
saturated = true
[law]
kind = "interpolating-ellipsoids"
"#,
    )
    .unwrap();
    let (_, law) = law_of(&p);
    let law = ellipsoid_law(&law);
    let x = DVector::from_column_slice(&[-2.1299975150641286, 2.2325154627742325]);
    let step = law
        .control(&x, &p.tol)
        .unwrap_or_else(|e| panic!("a hull state is not decomposed: {e}"));
    let oracle = oracle_outer_weight(law.hull().shapes(), &x);
    assert!(
        (step.outer_weight() - oracle).abs() <= 1e-6,
        "λ_2 = {} against the oracle's {oracle}",
        step.outer_weight()
    );
    let (embedded, _) = law.control_embedded(&x).unwrap();
    for (a, b) in step.u.iter().zip(embedded.u.iter()) {
        assert!(
            (a - b).abs() <= 1e-9,
            "u = {} against {}",
            step.u,
            embedded.u
        );
    }
}
