//! Ellipsoidal invariant sets (Sect. 2.3.3, 2.4.3): the book's Examples 2.4 and 2.5 to
//! the printed digits, and invariance/containment properties on random plants.

use icgen::model::{BoxBounds, ConstrainedSystem, ModelVertex, PolytopicModel};
use icgen::sets::ellipsoid::{
    invariant_ellipsoid, invariant_ellipsoid_margin, saturated_ellipsoid,
    saturated_ellipsoid_margin, saturated_gain, saturated_gain_margin, Ellipsoid,
};
use icgen::{Polytope, Tol};
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

/// The plant of Examples 2.4–2.6.
fn ex2_4_model() -> Vec<ModelVertex> {
    vec![
        ModelVertex {
            a: dmatrix![1.0, 0.1; 0.0, 1.0],
            b: dmatrix![0.0; 1.0],
        },
        ModelVertex {
            a: dmatrix![1.0, 0.2; 0.0, 1.0],
            b: dmatrix![0.0; 1.5],
        },
    ]
}

/// `model` with the box state set `[x_lower, x_upper]` and the box input set
/// `[u_lower, u_upper]`.
fn boxed_system(
    model: &[ModelVertex],
    x_lower: &[f64],
    x_upper: &[f64],
    u_lower: &[f64],
    u_upper: &[f64],
) -> ConstrainedSystem {
    let x = Polytope::from_box(x_lower, x_upper).unwrap();
    let u = Polytope::from_box(u_lower, u_upper).unwrap();
    let ub = BoxBounds {
        lower: DVector::from_column_slice(u_lower),
        upper: DVector::from_column_slice(u_upper),
    };
    let m = PolytopicModel::try_new(model.to_vec(), None, None).unwrap();
    ConstrainedSystem::try_new(m, x, u, Some(ub)).unwrap()
}

/// `model` with |x_i| <= 10 and |u| <= 1 (Examples 2.4–2.6).
fn ex2_4_system(model: &[ModelVertex]) -> ConstrainedSystem {
    boxed_system(model, &[-10.0, -10.0], &[10.0, 10.0], &[-1.0], &[1.0])
}

fn polytopic(model: &[ModelVertex]) -> PolytopicModel {
    PolytopicModel::try_new(model.to_vec(), None, None).unwrap()
}

/// Every entry of `got` rounds to the printed `book` value (4 decimals).
fn assert_digits(name: &str, got: &DMatrix<f64>, book: &DMatrix<f64>) {
    assert_eq!(got.shape(), book.shape(), "{name}: shape");
    for (g, b) in got.iter().zip(book.iter()) {
        assert!(
            (g - b).abs() <= 0.5e-4 + 1e-9,
            "{name}: got\n{got}\nbook\n{book}"
        );
    }
}

/// Feasibility margin accepted for rounded published numbers and for interior-point
/// answers.
const MARGIN_TOL: f64 = 1e-6;

/// The book's entries and ours agree to within this. On Ex. 2.4 the trace optimum is
/// nearly flat: the book's point has the same trace to 1e-5 and satisfies our LMIs to
/// 2e-5 (its 4-decimal rounding), and relaxing the trace by 1e-7 relative (our
/// tie-break stage) moves P_12 by about 1e-3. So the printed digits are one point of
/// an almost-flat face, and the entries are compared to 5e-3.
const FLAT_OPTIMUM_TOL: f64 = 5e-3;

fn assert_close(name: &str, got: &DMatrix<f64>, book: &DMatrix<f64>, tol: f64) {
    assert_eq!(got.shape(), book.shape(), "{name}: shape");
    let d = (got - book).amax();
    assert!(d <= tol, "{name}: off by {d}: got\n{got}\nbook\n{book}");
}

#[test]
fn ex2_4_saturated_ellipsoid_2_55() {
    let tol = Tol::default();
    let model = ex2_4_model();
    let sys = ex2_4_system(&model);
    let k = dmatrix![-1.8112, -0.8092];
    let r = saturated_ellipsoid(&sys, &k, &tol).unwrap();
    eprintln!(
        "Ex 2.4 (2.55): P = {} Y = {} H = {} trace = {}",
        r.p, r.y, r.h, r.trace
    );
    let book_p = dmatrix![5.0494, -8.9640; -8.9640, 28.4285];
    let book_y = dmatrix![0.4365, -4.2452];
    assert!((r.trace - book_p.trace()).abs() < 1e-4, "trace {}", r.trace);
    let book_margin = saturated_ellipsoid_margin(&sys, &k, &book_p, &book_y).unwrap();
    let our_margin = saturated_ellipsoid_margin(&sys, &k, &r.p, &r.y).unwrap();
    eprintln!("margins: book {book_margin:e}, ours {our_margin:e}");
    assert!(book_margin >= -1e-3, "book point margin {book_margin}");
    assert!(
        our_margin >= -MARGIN_TOL,
        "our point is infeasible by {our_margin}"
    );
    assert_close("P", &r.p, &book_p, FLAT_OPTIMUM_TOL);
    assert_close("Y", &r.y, &book_y, FLAT_OPTIMUM_TOL);
    // H = Y P⁻¹ is determined much better than P and Y: it matches all 4 digits.
    assert_digits("H", &r.h, &dmatrix![-0.4058, -0.2773]);
    assert!(r.tie_break);
}

#[test]
fn ex2_4_contractive_ellipsoid_2_30() {
    let tol = Tol::default();
    let model = ex2_4_model();
    let sys = ex2_4_system(&model);
    let k = dmatrix![-1.8112, -0.8092];
    let r = invariant_ellipsoid(&sys, Some(&k), true, &tol).unwrap();
    eprintln!("Ex 2.4 (2.30): P1 = {} trace = {}", r.p, r.trace);
    let book_p1 = dmatrix![1.1490, -3.1747; -3.1747, 9.9824];
    assert!(
        (r.trace - book_p1.trace()).abs() < 1e-4,
        "trace {}",
        r.trace
    );
    let book_y = &k * &book_p1;
    let book_margin = invariant_ellipsoid_margin(&sys, Some(&k), true, &book_p1, &book_y);
    let our_margin = invariant_ellipsoid_margin(&sys, Some(&k), true, &r.p, &r.y);
    eprintln!("margins: book {book_margin:e}, ours {our_margin:e}");
    assert!(book_margin >= -1e-3, "book point margin {book_margin}");
    assert!(our_margin >= -MARGIN_TOL, "our point margin {our_margin}");
    assert_close("P1", &r.p, &book_p1, FLAT_OPTIMUM_TOL);
}

#[test]
fn ex2_5_invariant_ellipsoid_2_29_and_gain_2_58() {
    let tol = Tol::default();
    let model = ex2_4_model();
    let sys = ex2_4_system(&model);
    let r = invariant_ellipsoid(&sys, None, false, &tol).unwrap();
    eprintln!(
        "Ex 2.5 (2.29): P = {} Y = {} K = {} trace = {}",
        r.p, r.y, r.k, r.trace
    );
    // The optimum is not unique: compare the objective, check the book's point and ours.
    let book_p = dmatrix![100.0, -43.1051; -43.1051, 100.0];
    let book_y = dmatrix![-3.5691, -6.5121];
    assert!((r.trace - book_p.trace()).abs() < 1e-4, "trace {}", r.trace);
    let book_margin = invariant_ellipsoid_margin(&sys, None, false, &book_p, &book_y);
    let our_margin = invariant_ellipsoid_margin(&sys, None, false, &r.p, &r.y);
    eprintln!("margins: book {book_margin:e}, ours {our_margin:e}");
    // The book's numbers are rounded to 4 decimals and sit on the state bounds.
    assert!(book_margin >= -1e-3, "book point margin {book_margin}");
    assert!(our_margin >= -MARGIN_TOL, "our point margin {our_margin}");
    // The log-det tie-break picks the end of the optimal face nearest to P_12 = 0
    // (the range is about [-98.9, -20.5]).
    assert!((r.p[(0, 1)] + 20.5).abs() < 0.1, "P_12 = {}", r.p[(0, 1)]);
    // H = Y P⁻¹ at the book's P, Y.
    let book_h = &book_y * book_p.clone().try_inverse().unwrap();
    assert_digits("book H", &book_h, &dmatrix![-0.0783, -0.0989]);

    // Second stage (2.58) from the book's P and H: the optimal g, and the book's K
    // attains it (the maximiser is not unique either).
    let s = saturated_gain(&polytopic(&model), &book_p, &book_h, &tol).unwrap();
    let book_k = dmatrix![-0.3342, -0.7629];
    let g_book = max_g(&polytopic(&model), &book_p, &book_h, &book_k);
    eprintln!(
        "Ex 2.5 (2.58): K = {} g = {}, book K reaches g = {g_book}",
        s.k, s.g
    );
    assert!(s.g > 0.0);
    assert!(g_book <= s.g + 1e-6, "the book's K beats our optimum");
    assert!(g_book >= s.g - 1e-3, "book g {g_book} vs optimum {}", s.g);
    let m = saturated_gain_margin(&polytopic(&model), &book_p, &book_h, &s.k, s.g).unwrap();
    assert!(m >= -MARGIN_TOL, "our K margin {m}");
    // And from our own first stage it still contracts.
    let s2 = saturated_gain(&polytopic(&model), &r.p, &r.k, &tol).unwrap();
    eprintln!("(2.58) from our stage 1: K = {} g = {}", s2.k, s2.g);
    assert!(s2.g > 0.0);
}

/// Largest g for which K satisfies (2.57), by bisection on the LMI margin.
fn max_g(model: &PolytopicModel, p: &DMatrix<f64>, h: &DMatrix<f64>, k: &DMatrix<f64>) -> f64 {
    let (mut lo, mut hi) = (-1.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if saturated_gain_margin(model, p, h, k, mid).unwrap() >= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

fn load_example(name: &str) -> icgen::Problem {
    icgen::spec::load_problem(&icgen::testing::example(name)).unwrap()
}

/// The example files drive the same computations: (2.55) from examples/ex2_4.toml's
/// saturated gain, (2.58) from examples/ex2_5.toml's H.
#[test]
fn example_files_drive_the_ellipsoid_designs() {
    let p = load_example("ex2_4.toml");
    let Some(icgen::spec::OuterController::Saturated { gain, .. }) = &p.outer else {
        panic!("ex2_4.toml: expected a saturated outer controller");
    };
    let r = saturated_ellipsoid(&p.system, gain, &p.tol).unwrap();
    assert!((r.trace - 33.4779).abs() < 1e-4, "trace {}", r.trace);

    let p = load_example("ex2_5.toml");
    let r = invariant_ellipsoid(&p.system, None, false, &p.tol).unwrap();
    assert!((r.trace - 200.0).abs() < 1e-4, "trace {}", r.trace);
    let icgen::spec::InnerController::Gain(h) = &p.inner else {
        panic!("ex2_5.toml: expected inner.gain = H");
    };
    let book_p = dmatrix![100.0, -43.1051; -43.1051, 100.0];
    let s = saturated_gain(p.system.model(), &book_p, h, &p.tol).unwrap();
    let Some(icgen::spec::OuterController::Saturated { gain: book_k, .. }) = &p.outer else {
        panic!("ex2_5.toml: expected a saturated outer controller");
    };
    let g_book = max_g(p.system.model(), &book_p, h, book_k);
    assert!(
        (g_book - s.g).abs() < 1e-3,
        "book K g = {g_book}, optimum {}",
        s.g
    );
}

#[test]
fn ellipsoid_support_and_contains() {
    let tol = Tol::default();
    let e = Ellipsoid {
        p: dmatrix![4.0, 0.0; 0.0, 1.0],
    };
    assert!((e.support(&dvector![1.0, 0.0]) - 2.0).abs() < 1e-12);
    assert!((e.support(&dvector![0.0, -1.0]) - 1.0).abs() < 1e-12);
    assert!(e.contains(&dvector![2.0, 0.0], &tol));
    assert!(!e.contains(&dvector![2.0, 0.1], &tol));
}

/// A small deterministic generator (no extra dependencies, reproducible).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn matrix(&mut self, r: usize, c: usize, scale: f64) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| scale * self.next())
    }
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Invariance of E(P) under `A_c` for every vertex, `A_cᵀ P⁻¹ A_c ⪯ P⁻¹`, checked in
/// the scale-free form `‖L⁻¹ A_c L‖₂ <= 1` with `P = L Lᵀ` (the largest eigenvalue of
/// `P^{1/2} A_cᵀ P⁻¹ A_c P^{1/2}` is that norm squared).
fn assert_invariant(p: &DMatrix<f64>, closed_loops: &[DMatrix<f64>], slack: f64, what: &str) {
    let l = p.clone().cholesky().expect("P is positive definite").l();
    let l_inv = l.clone().try_inverse().unwrap();
    for a_c in closed_loops {
        let norm = (&l_inv * a_c * &l).singular_values().max();
        assert!(
            norm <= 1.0 + slack,
            "{what}: not invariant, ‖L⁻¹A_cL‖ = {norm}"
        );
    }
}

fn assert_inside(e: &Ellipsoid, set: &Polytope, map: &DMatrix<f64>) {
    for (f, g) in set.rows() {
        // Row f of the set applied to map·E(P): support of mapᵀ f.
        let d = map.transpose() * &f;
        let s = e.support(&d);
        assert!(s <= g + 1e-6 * g.max(1.0), "support {s} exceeds {g}");
    }
}

#[test]
fn random_stable_plants_give_invariant_admissible_ellipsoids() {
    let tol = Tol::default();
    let mut rng = Lcg(0x1c6e);
    let mut solved = 0;
    for case in 0..12 {
        let n = 2 + case % 3;
        let m = 1 + case % 2;
        let q = 1 + case % 3;
        // Vertices close to one stable matrix (spectral radius 0.9), so that a common
        // quadratic Lyapunov function, and hence an invariant ellipsoid, exists even
        // with K = 0.
        let a0 = rng.matrix(n, n, 1.0);
        let a0 = &a0 * (0.9 / spectral_radius(&a0).max(1e-3));
        let b0 = rng.matrix(n, m, 1.0);
        let model: Vec<ModelVertex> = (0..q)
            .map(|_| ModelVertex {
                a: &a0 + rng.matrix(n, n, 0.01),
                b: &b0 + rng.matrix(n, m, 0.1),
            })
            .collect();
        let xl: Vec<f64> = (0..n).map(|_| -(1.0 + 4.0 * rng.next().abs())).collect();
        let xu: Vec<f64> = (0..n).map(|_| 1.0 + 4.0 * rng.next().abs()).collect();
        let ul: Vec<f64> = (0..m).map(|_| -(0.5 + rng.next().abs())).collect();
        let uu: Vec<f64> = (0..m).map(|_| 0.5 + rng.next().abs()).collect();
        let sys = boxed_system(&model, &xl, &xu, &ul, &uu);
        let (x, u) = (sys.x().clone(), sys.u().clone());
        for contractive in [false, true] {
            let r = invariant_ellipsoid(&sys, None, contractive, &tol)
                .unwrap_or_else(|e| panic!("case {case}: {e}"));
            let e = r.ellipsoid();
            let loops: Vec<DMatrix<f64>> = model.iter().map(|v| &v.a + &v.b * &r.k).collect();
            assert_invariant(
                &r.p,
                &loops,
                1e-6,
                &format!("case {case} contractive {contractive}"),
            );
            assert_inside(&e, &x, &DMatrix::identity(n, n));
            assert_inside(&e, &u, &r.k);
            // The zero gain is admissible too (the vertices are stable), and also
            // yields an invariant ellipsoid.
            let zero = DMatrix::zeros(m, n);
            let r0 = invariant_ellipsoid(&sys, Some(&zero), contractive, &tol);
            {
                let r0 = r0.unwrap_or_else(|e| panic!("case {case}, K = 0: {e}"));
                let loops: Vec<DMatrix<f64>> = model.iter().map(|v| v.a.clone()).collect();
                assert_invariant(&r0.p, &loops, 1e-5, &format!("case {case} K = 0"));
                assert!(r0.trace <= r.trace * (1.0 + 1e-6));
            }
            solved += 1;
        }
        // Saturated controller with the designed K (2.55): H = K with the P of (2.29)
        // is one feasible point, so this must succeed; E(P) is invariant for every
        // saturation pattern.
        let lin = invariant_ellipsoid(&sys, None, false, &tol).unwrap();
        let k_sat = lin.k.clone();
        let sat = saturated_ellipsoid(&sys, &k_sat, &tol)
            .unwrap_or_else(|e| panic!("case {case} (2.55): {e}"));
        let mut loops = Vec::new();
        for v in &model {
            for mask in 0..(1usize << m) {
                let e = DMatrix::from_fn(m, m, |i, j| {
                    if i == j && (mask >> i) & 1 == 1 {
                        1.0
                    } else {
                        0.0
                    }
                });
                let e_minus = DMatrix::identity(m, m) - &e;
                loops.push(&v.a + &v.b * (&e * &k_sat + &e_minus * &sat.h));
            }
        }
        assert_invariant(&sat.p, &loops, 1e-5, &format!("case {case} (2.55)"));
        let es = sat.ellipsoid();
        assert_inside(&es, &x, &DMatrix::identity(n, n));
        assert_inside(&es, &u, &sat.h);
        // (2.58) on that ellipsoid: g >= 0 because K = H is feasible with g = 0.
        let gain = saturated_gain(&polytopic(&model), &sat.p, &sat.h, &tol)
            .unwrap_or_else(|e| panic!("case {case} (2.58): {e}"));
        assert!(gain.g >= -1e-6, "case {case}: g = {}", gain.g);
    }
    assert_eq!(solved, 24);
}

#[test]
fn errors_name_the_problem() {
    let tol = Tol::default();
    // An unstable mode the input cannot reach: only the flat ellipsoid is invariant.
    let model = vec![ModelVertex {
        a: dmatrix![2.0, 0.0; 0.0, 0.5],
        b: dmatrix![0.0; 1.0],
    }];
    let sys = ex2_4_system(&model);
    let e = invariant_ellipsoid(&sys, None, false, &tol).unwrap_err();
    assert!(
        matches!(e, icgen::sets::SetError::NoInvariantEllipsoid(_)),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with("no invariant ellipsoid exists"),
        "{e}"
    );
    // A gain of the wrong shape.
    let e = invariant_ellipsoid(&sys, Some(&dmatrix![1.0]), false, &tol).unwrap_err();
    assert!(matches!(e, icgen::sets::SetError::BadInput { .. }), "{e:?}");
    assert!(e.to_string().contains("K is 1×1, expected 1×2"), "{e}");
}
