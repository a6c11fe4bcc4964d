//! Input–output models (6.1)/(6.2) and the state-space realisations of Chapter 6 whose
//! state is made of measured outputs and past inputs, so that output feedback needs no
//! observer: the nominal realisation (6.4)–(6.6) with its map x = T z (6.9) and state
//! constraints (6.10), and the robust, non-minimal one (6.12)–(6.14).
//!
//! The history vector of both is z(k) of (6.8):
//! `[y(k); y(k−1); …; y(k−s+1); u(k−1); …; u(k−s+1)]`.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::{ModelError, ModelVertex};
use crate::geometry::{GeometryError, Polytope};
use crate::Tol;

/// One extreme coefficient set of (6.2): `E_1..E_s` (p×p) and `N_1..N_s` (p×m), both of
/// length s (the shorter list of a file is padded with zero matrices).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct IoCoefficients {
    /// `E_1..E_s`, the output coefficients of (6.1) (left-hand side).
    pub e: Vec<DMatrix<f64>>,
    /// `N_1..N_s`, the input coefficients of (6.1).
    pub n: Vec<DMatrix<f64>>,
}

/// The input–output model
/// `y(k+1) + Σ_i E_i y(k−i+1) = Σ_i N_i u(k−i+1) + D_y w(k)` (6.1), with the coefficients
/// in the convex hull of the extreme sets (6.2).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct IoModel {
    vertices: Vec<IoCoefficients>,
    d_y: Option<DMatrix<f64>>,
}

/// Which realisation of Chapter 6.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RealisationKind {
    /// (6.4)–(6.6): minimal for SISO plants, needs the coefficients to be known (one set).
    Nominal,
    /// (6.12)–(6.14): x = z, for uncertain or time-varying coefficients.
    Robust,
}

impl RealisationKind {
    /// The law.toml name (`plant.realisation`).
    pub fn as_str(self) -> &'static str {
        match self {
            RealisationKind::Nominal => "nominal",
            RealisationKind::Robust => "robust",
        }
    }
}

/// A state-space realisation of an [`IoModel`]: `x+ = A_j x + B_j u + D w`, `y = C x`,
/// with the state built from measurements as `x(k) = T z(k)`.
#[derive(Clone, Debug, Serialize)]
pub struct Realisation {
    /// Which construction.
    pub kind: RealisationKind,
    /// The input–output model realised.
    pub io: IoModel,
    /// One (A_j, B_j) per extreme coefficient set.
    pub vertices: Vec<ModelVertex>,
    /// The disturbance input `[D_y; 0]`, when the model has a disturbance.
    pub d: Option<DMatrix<f64>>,
    /// The output matrix `[I 0 … 0]`.
    pub c: DMatrix<f64>,
    /// The map from the history z (6.8) to the state: (6.9) for the nominal realisation,
    /// the identity for the robust one.
    pub t: DMatrix<f64>,
}

impl IoModel {
    /// Checks that every coefficient set has the shapes of the first (s matrices each,
    /// p×p and p×m) and that `D_y` has p rows.
    pub fn try_new(
        vertices: Vec<IoCoefficients>,
        d_y: Option<DMatrix<f64>>,
    ) -> Result<Self, ModelError> {
        let first = vertices
            .first()
            .ok_or_else(|| ModelError("the input–output model has no coefficient set".into()))?;
        let s = first.e.len();
        if s == 0 || first.n.len() != s {
            return Err(ModelError(format!(
                "coefficient set 0 has {} output and {} input coefficients; both must have the same length s >= 1",
                first.e.len(),
                first.n.len()
            )));
        }
        let (p, m) = (first.e[0].nrows(), first.n[0].ncols());
        for (j, v) in vertices.iter().enumerate() {
            let shapes_fit = v.e.len() == s
                && v.n.len() == s
                && v.e.iter().all(|e| e.shape() == (p, p))
                && v.n.iter().all(|n| n.shape() == (p, m));
            if !shapes_fit {
                return Err(ModelError(format!(
                    "coefficient set {j} does not have s = {s} matrices E_i of {p}×{p} and N_i of {p}×{m}"
                )));
            }
        }
        if let Some(d) = &d_y {
            if d.nrows() != p {
                return Err(ModelError(format!(
                    "the disturbance matrix has {} rows for {p} outputs",
                    d.nrows()
                )));
            }
        }
        Ok(IoModel { vertices, d_y })
    }

    /// The extreme coefficient sets.
    pub fn vertices(&self) -> &[IoCoefficients] {
        &self.vertices
    }

    /// The matrix multiplying w(k) in (6.1), when the model has a disturbance.
    pub fn disturbance(&self) -> Option<&DMatrix<f64>> {
        self.d_y.as_ref()
    }

    /// The order s (number of output and of input coefficients).
    pub fn order(&self) -> usize {
        self.vertices[0].e.len()
    }

    /// Output dimension p.
    pub fn ny(&self) -> usize {
        self.vertices[0].e[0].nrows()
    }

    /// Input dimension m.
    pub fn nu(&self) -> usize {
        self.vertices[0].n[0].ncols()
    }

    /// Length of the history z (6.8): s outputs and s − 1 inputs.
    pub fn history_len(&self) -> usize {
        let s = self.order();
        s * self.ny() + (s - 1) * self.nu()
    }

    /// y(k+1) by (6.1) for the coefficients `Σ_j weights[j]·(E, N)^(j)` (weights ≥ 0,
    /// summing to one), from `ys = [y(k), …, y(k−s+1)]`, `us = [u(k), …, u(k−s+1)]` and
    /// w(k) (ignored without a disturbance).
    pub fn next_output(
        &self,
        weights: &[f64],
        ys: &[DVector<f64>],
        us: &[DVector<f64>],
        w: Option<&DVector<f64>>,
    ) -> DVector<f64> {
        let mut y = DVector::zeros(self.ny());
        for (coef, &a) in self.vertices.iter().zip(weights) {
            for i in 0..self.order() {
                y += a * (&coef.n[i] * &us[i] - &coef.e[i] * &ys[i]);
            }
        }
        if let (Some(d), Some(w)) = (&self.d_y, w) {
            y += d * w;
        }
        y
    }
}

/// Writes `m` into `big` with its top-left corner at entry (`row`, `col`).
fn put(big: &mut DMatrix<f64>, row: usize, col: usize, m: &DMatrix<f64>) {
    // + 0.0: the negated zeros of −E_i are printed and emitted as 0, not −0.
    big.view_mut((row, col), m.shape())
        .copy_from(&m.map(|v| v + 0.0));
}

impl Realisation {
    /// The nominal realisation (6.4)–(6.6) with T of (6.9). Needs a model with one
    /// coefficient set: the state is only measurable when the coefficients are known.
    pub fn nominal(io: &IoModel) -> Result<Self, ModelError> {
        if io.vertices.len() != 1 {
            return Err(ModelError(format!(
                "the nominal realisation (6.4)-(6.6) builds the state from the coefficients, so it needs them known: one coefficient set, found {}",
                io.vertices.len()
            )));
        }
        let coef = &io.vertices[0];
        let (s, p, m) = (io.order(), io.ny(), io.nu());
        let n = s * p;
        let eye = DMatrix::<f64>::identity(p, p);
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, m);
        // x_1+ = −E_1 x_1 + x_s + N_1 u; x_2+ = −E_s x_1 + N_s u;
        // x_i+ = −E_{s+2−i} x_1 + x_{i−1} + N_{s+2−i} u (i = 3..s), 1-based as in (6.5).
        put(&mut a, 0, 0, &-&coef.e[0]);
        put(&mut b, 0, 0, &coef.n[0]);
        if s >= 2 {
            put(&mut a, 0, (s - 1) * p, &eye);
        }
        for i in 2..=s {
            let k = s + 2 - i; // coefficient index, 1-based
            put(&mut a, (i - 1) * p, 0, &-&coef.e[k - 1]);
            put(&mut b, (i - 1) * p, 0, &coef.n[k - 1]);
            if i >= 3 {
                put(&mut a, (i - 1) * p, (i - 2) * p, &eye);
            }
        }
        // x_1 = y(k); x_i = Σ_{j=1}^{i−1} (−E_{s+1−i+j} y(k−j) + N_{s+1−i+j} u(k−j)).
        let mut t = DMatrix::zeros(n, io.history_len());
        put(&mut t, 0, 0, &eye);
        for i in 2..=s {
            for j in 1..i {
                let k = s + 1 - i + j;
                put(&mut t, (i - 1) * p, j * p, &-&coef.e[k - 1]);
                put(&mut t, (i - 1) * p, s * p + (j - 1) * m, &coef.n[k - 1]);
            }
        }
        Ok(Realisation {
            kind: RealisationKind::Nominal,
            io: io.clone(),
            vertices: vec![ModelVertex { a, b }],
            d: io.d_y.as_ref().map(|d| Self::disturbance_input(d, n)),
            c: Self::output_matrix(p, n),
            t,
        })
    }

    /// The robust realisation (6.12)–(6.14): the state is the history z itself, and each
    /// extreme coefficient set gives one model vertex (A_j, B_j).
    pub fn robust(io: &IoModel) -> Self {
        let (s, p, m) = (io.order(), io.ny(), io.nu());
        let n = io.history_len();
        let u0 = s * p; // first row/column of the u(k−1) block
        let vertices = io
            .vertices
            .iter()
            .map(|coef| {
                let mut a = DMatrix::zeros(n, n);
                let mut b = DMatrix::zeros(n, m);
                for i in 0..s {
                    put(&mut a, 0, i * p, &-&coef.e[i]);
                }
                for i in 1..s {
                    put(&mut a, 0, u0 + (i - 1) * m, &coef.n[i]);
                    // y(k−i+1)+ = y(k−i+2): the shift of the outputs.
                    put(&mut a, i * p, (i - 1) * p, &DMatrix::identity(p, p));
                }
                put(&mut b, 0, 0, &coef.n[0]);
                if s >= 2 {
                    put(&mut b, u0, 0, &DMatrix::identity(m, m));
                    for i in 2..s {
                        put(
                            &mut a,
                            u0 + (i - 1) * m,
                            u0 + (i - 2) * m,
                            &DMatrix::identity(m, m),
                        );
                    }
                }
                ModelVertex { a, b }
            })
            .collect();
        Realisation {
            kind: RealisationKind::Robust,
            io: io.clone(),
            vertices,
            d: io.d_y.as_ref().map(|d| Self::disturbance_input(d, n)),
            c: Self::output_matrix(p, n),
            t: DMatrix::identity(n, n),
        }
    }

    fn disturbance_input(d_y: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
        let mut d = DMatrix::zeros(n, d_y.ncols());
        put(&mut d, 0, 0, d_y);
        d
    }

    fn output_matrix(p: usize, n: usize) -> DMatrix<f64> {
        let mut c = DMatrix::zeros(p, n);
        put(&mut c, 0, 0, &DMatrix::identity(p, p));
        c
    }

    /// State dimension n.
    pub fn nx(&self) -> usize {
        self.t.nrows()
    }

    /// The names of the entries of the history z, block by block: `y(k)`, `y(k-1)`, …,
    /// `u(k-1)`, …
    pub fn history_labels(&self) -> Vec<String> {
        let s = self.io.order();
        let mut z: Vec<String> = (0..s)
            .map(|i| {
                if i == 0 {
                    "y(k)".into()
                } else {
                    format!("y(k-{i})")
                }
            })
            .collect();
        z.extend((1..s).map(|i| format!("u(k-{i})")));
        z
    }

    /// The state `T z` of the history `z = [y(k); …; y(k−s+1); u(k−1); …; u(k−s+1)]`.
    pub fn state(&self, z: &DVector<f64>) -> DVector<f64> {
        &self.t * z
    }

    /// The state constraints implied by y ∈ Y and u ∈ U: for the nominal realisation
    /// `X_1 × … × X_s` of the Minkowski recursion (6.10); for the robust one
    /// `Y^s × U^(s−1)`.
    pub fn state_constraints(
        &self,
        y: &Polytope,
        u: &Polytope,
        tol: &Tol,
    ) -> Result<Polytope, GeometryError> {
        let s = self.io.order();
        let factors: Vec<Polytope> = match self.kind {
            RealisationKind::Robust => std::iter::repeat_n(y.clone(), s)
                .chain(std::iter::repeat_n(u.clone(), s - 1))
                .collect(),
            RealisationKind::Nominal => {
                let coef = &self.io.vertices[0];
                let p = self.io.ny();
                let zero = DVector::zeros(p);
                let image = |m: &DMatrix<f64>, set: &Polytope| set.affine_image(m, &zero, tol);
                let mut xs = vec![y.clone()];
                for i in 2..=s {
                    let k = s + 2 - i;
                    // E_k (−X_1) = (−E_k) X_1.
                    let mut xi = image(&-&coef.e[k - 1], y)?
                        .minkowski_sum(&image(&coef.n[k - 1], u)?, tol)?;
                    if i >= 3 {
                        xi = xi.minkowski_sum(&xs[i - 2], tol)?;
                    }
                    xs.push(xi);
                }
                xs
            }
        };
        product(&factors, tol)
    }
}

/// The Cartesian product of polytopes (block-diagonal rows).
fn product(factors: &[Polytope], tol: &Tol) -> Result<Polytope, GeometryError> {
    let n: usize = factors.iter().map(Polytope::dim).sum();
    let rows: usize = factors.iter().map(Polytope::n_rows).sum();
    let mut a = DMatrix::zeros(rows, n);
    let mut b = DVector::zeros(rows);
    let (mut r, mut c) = (0, 0);
    for f in factors {
        put(&mut a, r, c, f.a());
        b.rows_mut(r, f.n_rows()).copy_from(f.b());
        r += f.n_rows();
        c += f.dim();
    }
    Polytope::try_new(a, b, tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(v: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, v)
    }

    /// Ex. 6.1: y(k+1) − 2y(k) + y(k−1) = 0.5u(k) + 0.5u(k−1) + w(k).
    fn ex6_1() -> IoModel {
        IoModel::try_new(
            vec![IoCoefficients {
                e: vec![scalar(-2.0), scalar(1.0)],
                n: vec![scalar(0.5), scalar(0.5)],
            }],
            Some(scalar(1.0)),
        )
        .unwrap()
    }

    #[test]
    fn example_6_1_nominal_realisation_is_the_books() {
        let r = Realisation::nominal(&ex6_1()).unwrap();
        let m = |rows: usize, v: &[f64]| DMatrix::from_row_slice(rows, v.len() / rows, v);
        assert_eq!(r.vertices[0].a, m(2, &[2.0, 1.0, -1.0, 0.0]));
        assert_eq!(r.vertices[0].b, m(2, &[0.5, 0.5]));
        assert_eq!(r.d.as_ref().unwrap(), &m(2, &[1.0, 0.0]));
        assert_eq!(r.c, m(1, &[1.0, 0.0]));
        assert_eq!(r.t, m(2, &[1.0, 0.0, 0.0, 0.0, -1.0, 0.5]));
        let tol = Tol::default();
        let y = Polytope::from_box(&[-5.0], &[5.0]).unwrap();
        let u = Polytope::from_box(&[-5.0], &[5.0]).unwrap();
        let x = r.state_constraints(&y, &u, &tol).unwrap();
        let expected = Polytope::from_box(&[-5.0, -7.5], &[5.0, 7.5]).unwrap();
        assert!(x.set_eq(&expected, &tol).unwrap());
    }

    #[test]
    fn nominal_realisation_refuses_uncertain_coefficients() {
        let mut io = ex6_1();
        io.vertices.push(io.vertices[0].clone());
        let e = Realisation::nominal(&io).unwrap_err();
        assert!(e.0.contains("one coefficient set, found 2"), "{e}");
    }

    /// A deterministic pseudo-random stream (no dependency for a unit test).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    fn random_model(s: usize, p: usize, m: usize, q: usize, seed: u64) -> IoModel {
        let mut r = stream(seed);
        let mut mat = |rows: usize, cols: usize| DMatrix::from_fn(rows, cols, |_, _| 0.5 * r());
        let vertices = (0..q)
            .map(|_| IoCoefficients {
                e: (0..s).map(|_| mat(p, p)).collect(),
                n: (0..s).map(|_| mat(p, m)).collect(),
            })
            .collect();
        IoModel::try_new(vertices, Some(DMatrix::identity(p, p))).unwrap()
    }

    /// Runs the input–output recursion (6.1) with random inputs, disturbances and
    /// coefficient weights, and checks at every step that the realisation's state
    /// x(k) = T z(k) follows x(k+1) = A x(k) + B u(k) + D w(k) and y(k) = C x(k).
    fn realisation_reproduces_the_recursion(r: &Realisation, seed: u64) {
        let io = &r.io;
        let (s, p, m) = (io.order(), io.ny(), io.nu());
        let mut rnd = stream(seed);
        let mut vec = |len: usize| DVector::from_fn(len, |_, _| rnd());
        let mut ys: Vec<DVector<f64>> = (0..s).map(|_| vec(p)).collect(); // y(k)..y(k−s+1)
        let mut us: Vec<DVector<f64>> = (0..s).map(|_| vec(m)).collect(); // u(k)..u(k−s+1)
        let history = |ys: &[DVector<f64>], us: &[DVector<f64>]| {
            let parts: Vec<&DVector<f64>> = ys.iter().chain(us[1..].iter()).collect();
            DVector::from_iterator(
                io.history_len(),
                parts.iter().flat_map(|v| v.iter().copied()),
            )
        };
        for _ in 0..20 {
            let weights = if io.vertices.len() == 1 {
                vec![1.0]
            } else {
                let raw: Vec<f64> = (0..io.vertices.len()).map(|_| rnd().abs() + 0.01).collect();
                let total: f64 = raw.iter().sum();
                raw.iter().map(|v| v / total).collect()
            };
            let w = DVector::from_fn(p, |_, _| rnd());
            let x = r.state(&history(&ys, &us));
            assert!((&r.c * &x - &ys[0]).norm() < 1e-12);
            let y_next = io.next_output(&weights, &ys, &us, Some(&w));
            let mut a = DMatrix::zeros(r.nx(), r.nx());
            let mut b = DMatrix::zeros(r.nx(), m);
            for (v, &wt) in r.vertices.iter().zip(&weights) {
                a += wt * &v.a;
                b += wt * &v.b;
            }
            let x_next = &a * &x + &b * &us[0] + r.d.as_ref().unwrap() * &w;
            ys.rotate_right(1);
            ys[0] = y_next;
            us.rotate_right(1);
            us[0] = DVector::from_fn(m, |_, _| rnd());
            let x_measured = r.state(&history(&ys, &us));
            assert!(
                (&x_next - &x_measured).norm() < 1e-10 * (1.0 + x_next.norm()),
                "{:?}: A x + B u + D w = {x_next} but T z(k+1) = {x_measured}",
                r.kind
            );
        }
    }

    #[test]
    fn nominal_realisation_follows_the_input_output_model() {
        for (seed, (s, p, m)) in [
            (1, 1, 1),
            (2, 1, 1),
            (3, 1, 1),
            (4, 2, 1),
            (3, 2, 3),
            (5, 1, 2),
        ]
        .into_iter()
        .enumerate()
        {
            let r = Realisation::nominal(&random_model(s, p, m, 1, seed as u64)).unwrap();
            realisation_reproduces_the_recursion(&r, 100 + seed as u64);
        }
    }

    #[test]
    fn robust_realisation_follows_the_input_output_model() {
        for (seed, (s, p, m, q)) in [
            (1, 1, 1, 2),
            (2, 1, 1, 2),
            (3, 1, 1, 3),
            (2, 2, 1, 2),
            (3, 2, 2, 4),
        ]
        .into_iter()
        .enumerate()
        {
            let r = Realisation::robust(&random_model(s, p, m, q, seed as u64));
            realisation_reproduces_the_recursion(&r, 200 + seed as u64);
        }
    }

    #[test]
    fn example_6_2_robust_realisation_is_the_books() {
        // (6.16) with k_1 = 0.787 and k_2 ∈ {0.1, 3}; the u(k−1) coefficient is
        // 0.01 − 0.1 k_1 (see the README: (6.16) prints k_2 there).
        let set = |k2: f64| IoCoefficients {
            e: vec![scalar(-(2.0 - 0.1 * k2)), scalar(1.0 - 0.1 * k2)],
            n: vec![scalar(0.1 * 0.787), scalar(0.01 - 0.1 * 0.787)],
        };
        let io = IoModel::try_new(vec![set(0.1), set(3.0)], Some(scalar(1.0))).unwrap();
        let r = Realisation::robust(&io);
        let a1 =
            DMatrix::from_row_slice(3, 3, &[1.99, -0.99, -0.0687, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let a2 = DMatrix::from_row_slice(3, 3, &[1.7, -0.7, -0.0687, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((&r.vertices[0].a - a1).amax() < 1e-12);
        assert!((&r.vertices[1].a - a2).amax() < 1e-12);
        let b = DMatrix::from_row_slice(3, 1, &[0.0787, 0.0, 1.0]);
        assert!((&r.vertices[0].b - &b).amax() < 1e-12 && r.vertices[1].b == r.vertices[0].b);
        assert_eq!(r.t, DMatrix::identity(3, 3));
        let tol = Tol::default();
        let y = Polytope::from_box(&[-10.0], &[10.0]).unwrap();
        let u = Polytope::from_box(&[-5.0], &[5.0]).unwrap();
        let x = r.state_constraints(&y, &u, &tol).unwrap();
        let expected = Polytope::from_box(&[-10.0, -10.0, -5.0], &[10.0, 10.0, 5.0]).unwrap();
        assert!(x.set_eq(&expected, &tol).unwrap());
    }
}
