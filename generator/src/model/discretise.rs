//! Continuous-time plants `ẋ = A_c x + B_c u + D_c w` sampled every T: the exact
//! zero-order-hold discretisation of each model vertex (the input and the disturbance
//! held constant over a sample), or the forward-Euler one (`I + T A_c`, `T B_c`,
//! `T D_c`), which is what many texts (the book's CSTR, Ch. 8, among them) use.
//!
//! For a polytopic model the vertices are discretised one by one. Euler is affine in
//! (A_c, B_c), so the hull of the discretised vertices is exactly the set of
//! discretised plants; the matrix exponential is not, so under zero-order hold the hull
//! of the discretised vertices contains the discretisations of the vertices exactly and
//! those of interior plants only approximately (to second order in T).

use nalgebra::DMatrix;
use serde::Serialize;

/// How a continuous-time plant is sampled.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Discretisation {
    /// Zero-order hold: `A = e^{A_c T}`, `[B D] = ∫_0^T e^{A_c τ} dτ [B_c D_c]`.
    ZeroOrderHold,
    /// Forward Euler: `A = I + T A_c`, `B = T B_c`, `D = T D_c`.
    ForwardEuler,
}

impl Discretisation {
    /// The law.toml name (`plant.discretisation`).
    pub fn as_str(self) -> &'static str {
        match self {
            Discretisation::ZeroOrderHold => "zoh",
            Discretisation::ForwardEuler => "euler",
        }
    }
}

/// A continuous-time plant and how it was sampled into the model.
#[derive(Clone, Debug, Serialize)]
pub struct Sampling {
    /// The method.
    pub method: Discretisation,
    /// The sampling period T (in the time unit of A_c).
    pub sample_time: f64,
    /// The continuous-time vertices (A_c, B_c), as paired.
    pub continuous: Vec<super::ModelVertex>,
    /// The continuous-time disturbance matrix D_c, when the plant has a disturbance.
    pub d_c: Option<DMatrix<f64>>,
}

/// Largest `T·ρ(A_c)` accepted (ρ: the spectral radius, which no choice of units
/// changes): beyond it e^{A_c T} has modes of e^{500} ≈ 1e217 or 1e-217, and a plant
/// sampled that slowly cannot be controlled anyway.
pub const MAX_SCALED_SPECTRAL_RADIUS: f64 = 500.0;

/// The discrete-time `(A, [B_1 … B_r])` of `ẋ = A_c x + Σ B_i v_i` sampled every `t`
/// (`inputs` are the input and disturbance matrices, each held constant over a sample).
/// The caller checks `T·ρ(A_c) <= MAX_SCALED_SPECTRAL_RADIUS`, that the data are finite,
/// and that the result is (a badly scaled plant can still overflow).
pub fn discretise(
    method: Discretisation,
    a_c: &DMatrix<f64>,
    inputs: &[&DMatrix<f64>],
    t: f64,
) -> (DMatrix<f64>, Vec<DMatrix<f64>>) {
    let n = a_c.nrows();
    match method {
        Discretisation::ForwardEuler => (
            DMatrix::identity(n, n) + a_c * t,
            inputs.iter().map(|b| *b * t).collect(),
        ),
        Discretisation::ZeroOrderHold => {
            // exp([[A_c, B_c], [0, 0]] T) = [[A, B], [0, I]] (Van Loan).
            let m: usize = inputs.iter().map(|b| b.ncols()).sum();
            let mut big = DMatrix::zeros(n + m, n + m);
            big.view_mut((0, 0), (n, n)).copy_from(&(a_c * t));
            let mut col = n;
            for b in inputs {
                big.view_mut((0, col), (n, b.ncols())).copy_from(&(*b * t));
                col += b.ncols();
            }
            let e = big.exp();
            let a = e.view((0, 0), (n, n)).into_owned();
            let mut col = n;
            let bs = inputs
                .iter()
                .map(|b| {
                    let bd = e.view((0, col), (n, b.ncols())).into_owned();
                    col += b.ncols();
                    bd
                })
                .collect();
            (a, bs)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    /// The double integrator ẍ = u: A = [1 T; 0 1], B = [T²/2; T] exactly.
    #[test]
    fn zero_order_hold_of_the_double_integrator_is_exact() {
        let a_c = dmatrix![0.0, 1.0; 0.0, 0.0];
        let b_c = dmatrix![0.0; 1.0];
        let t = 0.3;
        let (a, bs) = discretise(Discretisation::ZeroOrderHold, &a_c, &[&b_c], t);
        assert!((a - dmatrix![1.0, t; 0.0, 1.0]).amax() < 1e-15);
        assert!((&bs[0] - dmatrix![t * t / 2.0; t]).amax() < 1e-15);
    }

    /// A scalar plant ẋ = −a x + b u + d w: A = e^{−aT}, B = b(1 − e^{−aT})/a, D likewise.
    #[test]
    fn zero_order_hold_of_a_first_order_plant_with_disturbance() {
        let (a, b, d, t): (f64, f64, f64, f64) = (2.0, 3.0, 0.5, 0.1);
        let (ad, bs) = discretise(
            Discretisation::ZeroOrderHold,
            &dmatrix![-a],
            &[&dmatrix![b], &dmatrix![d]],
            t,
        );
        let e = (-a * t).exp();
        assert!((ad[(0, 0)] - e).abs() < 1e-15);
        assert!((bs[0][(0, 0)] - b * (1.0 - e) / a).abs() < 1e-15);
        assert!((bs[1][(0, 0)] - d * (1.0 - e) / a).abs() < 1e-15);
    }

    /// Zero-order hold and Euler agree to first order in T and differ at second order.
    #[test]
    fn euler_is_the_first_order_of_zero_order_hold() {
        let a_c = dmatrix![-1.0, 0.5; -0.3, -2.0];
        let b_c = dmatrix![1.0; 0.4];
        for t in [1e-2, 1e-3] {
            let (az, bz) = discretise(Discretisation::ZeroOrderHold, &a_c, &[&b_c], t);
            let (ae, be) = discretise(Discretisation::ForwardEuler, &a_c, &[&b_c], t);
            let gap = (az - ae).amax().max((&bz[0] - &be[0]).amax());
            assert!(
                gap > 0.1 * t * t && gap < 10.0 * t * t,
                "T = {t}: gap {gap}"
            );
        }
    }
}
