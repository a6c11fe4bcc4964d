//! Ellipsoidal invariant sets (Sect. 2.3.3, 2.4.3): the book's Examples 2.4 and 2.5 to
//! the printed digits, and invariance/containment properties on random plants.

use icgen::sets::ellipsoid::{
    invariant_ellipsoid, invariant_ellipsoid_margin, saturated_ellipsoid,
    saturated_ellipsoid_margin, saturated_gain, Ellipsoid,
};
use icgen::spec::{BoxBounds, ModelVertex};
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

fn ex2_4_sets() -> (Polytope, Polytope, BoxBounds) {
    let x = Polytope::from_box(&[-10.0, -10.0], &[10.0, 10.0]).unwrap();
    let u = Polytope::from_box(&[-1.0], &[1.0]).unwrap();
    let ub = BoxBounds {
        lower: dvector![-1.0],
        upper: dvector![1.0],
    };
    (x, u, ub)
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

#[test]
fn ex2_4_saturated_ellipsoid_2_55() {
    let tol = Tol::default();
    let model = ex2_4_model();
    let (x, _, ub) = ex2_4_sets();
    let k = dmatrix![-1.8112, -0.8092];
    let r = saturated_ellipsoid(&model, &x, &ub, &k, &tol).unwrap();
    eprintln!(
        "Ex 2.4 (2.55): P = {} Y = {} H = {} trace = {}",
        r.p, r.y, r.h, r.trace
    );
    assert_digits("P", &r.p, &dmatrix![5.0494, -8.9640; -8.9640, 28.4285]);
    assert_digits("Y", &r.y, &dmatrix![0.4365, -4.2452]);
    assert_digits("H", &r.h, &dmatrix![-0.4058, -0.2773]);
    let m = saturated_ellipsoid_margin(&model, &x, &ub, &k, &r.p, &r.y).unwrap();
    assert!(m >= -MARGIN_TOL, "our point is infeasible by {m}");
}

#[test]
fn ex2_4_contractive_ellipsoid_2_30() {
    let tol = Tol::default();
    let model = ex2_4_model();
    let (x, u, _) = ex2_4_sets();
    let k = dmatrix![-1.8112, -0.8092];
    let r = invariant_ellipsoid(&model, &x, &u, Some(&k), true, &tol).unwrap();
    eprintln!("Ex 2.4 (2.30): P1 = {} trace = {}", r.p, r.trace);
    assert_digits("P1", &r.p, &dmatrix![1.1490, -3.1747; -3.1747, 9.9824]);
}

#[test]
fn ex2_5_invariant_ellipsoid_2_29_and_gain_2_58() {
    let tol = Tol::default();
    let model = ex2_4_model();
    let (x, u, _) = ex2_4_sets();
    let r = invariant_ellipsoid(&model, &x, &u, None, false, &tol).unwrap();
    eprintln!(
        "Ex 2.5 (2.29): P = {} Y = {} K = {} trace = {}",
        r.p, r.y, r.k, r.trace
    );
    // The optimum is not unique: compare the objective, check the book's point and ours.
    let book_p = dmatrix![100.0, -43.1051; -43.1051, 100.0];
    let book_y = dmatrix![-3.5691, -6.5121];
    assert!((r.trace - book_p.trace()).abs() < 1e-4, "trace {}", r.trace);
    let book_margin = invariant_ellipsoid_margin(&model, &x, &u, None, false, &book_p, &book_y);
    let our_margin = invariant_ellipsoid_margin(&model, &x, &u, None, false, &r.p, &r.y);
    eprintln!("margins: book {book_margin:e}, ours {our_margin:e}");
    // The book's numbers are rounded to 4 decimals and sit on the state bounds.
    assert!(book_margin >= -1e-3, "book point margin {book_margin}");
    assert!(our_margin >= -MARGIN_TOL, "our point margin {our_margin}");
    // H = Y P⁻¹ at the book's P, Y.
    let book_h = &book_y * book_p.clone().try_inverse().unwrap();
    assert_digits("book H", &book_h, &dmatrix![-0.0783, -0.0989]);

    // Second stage (2.58) from the book's P and H.
    let g = saturated_gain(&model, &book_p, &book_h, &tol).unwrap();
    eprintln!("Ex 2.5 (2.58): K = {} g = {}", g.k, g.g);
    assert_digits("K", &g.k, &dmatrix![-0.3342, -0.7629]);
    assert!(g.g > 0.0);
    // And from our own first stage it still contracts.
    let g2 = saturated_gain(&model, &r.p, &r.k, &tol).unwrap();
    eprintln!("(2.58) from our stage 1: K = {} g = {}", g2.k, g2.g);
    assert!(g2.g > 0.0);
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

/// Invariance of E(P) under `A_c` for every vertex: `A_cᵀ P⁻¹ A_c ⪯ P⁻¹`.
fn assert_invariant(p: &DMatrix<f64>, closed_loops: &[DMatrix<f64>], slack: f64) {
    let p_inv = p.clone().try_inverse().unwrap();
    let scale = p_inv.norm();
    for a_c in closed_loops {
        let d = &p_inv - a_c.transpose() * &p_inv * a_c;
        let d = (&d + d.transpose()) * 0.5;
        let min = d.symmetric_eigenvalues().min();
        assert!(min >= -slack * scale, "not invariant: min eig {min}");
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
        // Stable vertices: scale a random matrix to spectral radius 0.9.
        let model: Vec<ModelVertex> = (0..q)
            .map(|_| {
                let a = rng.matrix(n, n, 1.0);
                let rho = spectral_radius(&a).max(1e-3);
                ModelVertex {
                    a: a * (0.9 / rho),
                    b: rng.matrix(n, m, 1.0),
                }
            })
            .collect();
        let xl: Vec<f64> = (0..n).map(|_| -(1.0 + 4.0 * rng.next().abs())).collect();
        let xu: Vec<f64> = (0..n).map(|_| 1.0 + 4.0 * rng.next().abs()).collect();
        let ul: Vec<f64> = (0..m).map(|_| -(0.5 + rng.next().abs())).collect();
        let uu: Vec<f64> = (0..m).map(|_| 0.5 + rng.next().abs()).collect();
        let x = Polytope::from_box(&xl, &xu).unwrap();
        let u = Polytope::from_box(&ul, &uu).unwrap();
        for contractive in [false, true] {
            let r = invariant_ellipsoid(&model, &x, &u, None, contractive, &tol)
                .unwrap_or_else(|e| panic!("case {case}: {e}"));
            let e = r.ellipsoid();
            let loops: Vec<DMatrix<f64>> = model.iter().map(|v| &v.a + &v.b * &r.k).collect();
            assert_invariant(&r.p, &loops, 1e-6);
            assert_inside(&e, &x, &DMatrix::identity(n, n));
            assert_inside(&e, &u, &r.k);
            // The zero gain is admissible too (the vertices are stable), and also
            // yields an invariant ellipsoid.
            let zero = DMatrix::zeros(m, n);
            let r0 = invariant_ellipsoid(&model, &x, &u, Some(&zero), contractive, &tol);
            if let Ok(r0) = r0 {
                let loops: Vec<DMatrix<f64>> = model.iter().map(|v| v.a.clone()).collect();
                assert_invariant(&r0.p, &loops, 1e-6);
                assert!(r0.trace <= r.trace * (1.0 + 1e-6));
            }
            solved += 1;
        }
        let _ = DVector::<f64>::zeros(0);
    }
    assert_eq!(solved, 24);
}
