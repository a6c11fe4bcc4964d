//! Discrete-time LQR by the structure-preserving doubling algorithm (SDA).
//!
//! SDA (Chu, Fan, Lin 2005) converges quadratically to the stabilising solution of the
//! discrete algebraic Riccati equation whenever one exists, without eigenvector
//! computations; the answer is accepted only after a residual and a stability check.

use nalgebra::{Complex, DMatrix};
use serde::Serialize;
use thiserror::Error;

use crate::Tol;

/// Why no LQR gain could be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LqrError {
    /// A, B, Q, R do not have the shapes `nx × nx`, `nx × nu`, `nx × nx`, `nu × nu`,
    /// or R (or `R + BᵀPB` at the solution) is singular; the text says which.
    #[error("LQR: {0}")]
    Dimensions(String),
    /// The PBH test finds an eigenvalue of A with `|λ| >= 1` for which `[A - λI, B]`
    /// loses rank: the input cannot move that mode.
    #[error(
        "LQR: (A, B) is not stabilisable: the mode λ = {re:.4}{im:+.4}i (|λ| = {abs:.4} >= 1) \
         cannot be moved by the input; no linear gain stabilises the plant"
    )]
    NotStabilisable {
        /// Real part of the uncontrollable eigenvalue λ of A.
        re: f64,
        /// Imaginary part of λ.
        im: f64,
        /// |λ|, at least 1.
        abs: f64,
    },
    /// The doubling iteration did not reach a relative change below
    /// `tol.zero_pivot()` within 60 steps, hit a singular `I + G_k H_k`, or diverged.
    #[error(
        "LQR: the Riccati iteration did not converge in {iterations} iterations (last change \
         {change:.3e}); is (Q, A) detectable? an unobservable mode on the unit circle has no \
         stabilising solution — add weight on it in Q"
    )]
    NoConvergence {
        /// Doubling steps taken, at most 60.
        iterations: usize,
        /// Relative change of the P iterate in the last step (max-abs, scaled by
        /// `max(1, |P|_max)`); infinite if the first step already failed, NaN or
        /// infinite after a diverged iteration.
        change: f64,
    },
    /// The converged P fails the acceptance check: its DARE residual is too large or
    /// `A + BK` is not Schur stable.
    #[error(
        "LQR: the Riccati solution fails its check (residual {residual:.3e}, closed-loop \
         spectral radius {radius:.6}); is (Q, A) detectable?"
    )]
    BadSolution {
        /// Max-abs DARE residual relative to `max(1, |P|_max)`; accepted up to
        /// `sqrt(tol.zero_pivot())`.
        residual: f64,
        /// Spectral radius of `A + BK`; accepted only below 1.
        radius: f64,
    },
}

/// The stabilising DARE solution and the gain in the book's sign convention `u = K x`.
#[derive(Debug, Clone, Serialize)]
pub struct LqrSolution {
    /// `K = -(R + BᵀPB)⁻¹ BᵀPA`.
    pub k: DMatrix<f64>,
    /// Solution of `P = AᵀPA - AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q`.
    pub p: DMatrix<f64>,
    /// Spectral radius of `A + BK`.
    pub closed_loop_radius: f64,
    /// Doubling steps used.
    pub iterations: usize,
}

/// Most doubling steps ever needed: each step squares the convergence factor, so 60
/// steps cover closed-loop radii up to 1 - 1e-15.
const MAX_DOUBLING_STEPS: usize = 60;

/// Solves the DARE for `(A, B, Q, R)` and returns the LQR gain (`u = K x`).
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    tol: &Tol,
) -> Result<LqrSolution, LqrError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(LqrError::Dimensions(format!(
            "A is {}x{}, B {}x{}, Q {}x{}, R {}x{}",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            q.nrows(),
            q.ncols(),
            r.nrows(),
            r.ncols()
        )));
    }
    check_stabilisable(a, b, tol)?;
    let r_inv = r
        .clone()
        .try_inverse()
        .ok_or_else(|| LqrError::Dimensions("R is singular".into()))?;
    let eye = DMatrix::<f64>::identity(n, n);
    let mut ak = a.clone();
    let mut gk = b * &r_inv * b.transpose();
    let mut hk = q.clone();
    let mut iterations = 0;
    let mut change = f64::INFINITY;
    while iterations < MAX_DOUBLING_STEPS {
        iterations += 1;
        let w = &eye + &gk * &hk;
        let w_inv = w
            .try_inverse()
            .ok_or(LqrError::NoConvergence { iterations, change })?;
        let a_next = &ak * &w_inv * &ak;
        let g_next = &gk + &ak * &w_inv * &gk * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &w_inv * &ak;
        change = (&h_next - &hk).amax() / h_next.amax().max(1.0);
        ak = a_next;
        gk = (&g_next + g_next.transpose()) * 0.5;
        hk = (&h_next + h_next.transpose()) * 0.5;
        if !hk.iter().all(|v| v.is_finite()) {
            break;
        }
        if change <= f64::EPSILON * 16.0 {
            break;
        }
    }
    // NaN (a diverged iteration) must fail this test too.
    if change.is_nan() || change > tol.zero_pivot() {
        return Err(LqrError::NoConvergence { iterations, change });
    }
    let p = hk;
    let s = r + b.transpose() * &p * b;
    let s_inv = s
        .try_inverse()
        .ok_or_else(|| LqrError::Dimensions("R + BᵀPB is singular".into()))?;
    let k = -(&s_inv * b.transpose() * &p * a);
    let residual_m =
        a.transpose() * &p * a - &p - a.transpose() * &p * b * &s_inv * b.transpose() * &p * a + q;
    let residual = residual_m.amax() / p.amax().max(1.0);
    let radius = spectral_radius(&(a + b * &k));
    if residual.is_nan() || residual > tol.zero_pivot().sqrt() || radius.is_nan() || radius >= 1.0 {
        return Err(LqrError::BadSolution { residual, radius });
    }
    Ok(LqrSolution {
        k,
        p,
        closed_loop_radius: radius,
        iterations,
    })
}

/// Largest eigenvalue modulus; NaN when the matrix or an eigenvalue is not finite (a
/// gain so large that `A + B K` overflows), so that `radius < 1.0` fails for it.
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    if a.iter().any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, |m: f64, v| {
            if v.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.max(v)
            }
        })
}

/// PBH test: every eigenvalue with `|λ| >= 1` must leave `[A - λI, B]` with full row rank
/// (`Err(NotStabilisable)` names the first mode that does not).
pub fn check_stabilisable(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: &Tol) -> Result<(), LqrError> {
    let n = a.nrows();
    let m = b.ncols();
    // The rank of [A - λI, B] does not change when a column of B or a row of the
    // matrix is scaled, so both are equilibrated first: the verdict must not depend on
    // the units of u (a tiny U makes B tiny in normalised units) or of x.
    let a_scale = if a.amax() > 0.0 { a.amax() } else { 1.0 };
    let b_cols: Vec<f64> = (0..m)
        .map(|j| {
            let c = b.column(j).amax();
            if c > 0.0 {
                a_scale / c
            } else {
                1.0
            }
        })
        .collect();
    for lambda in a.complex_eigenvalues().iter() {
        if lambda.norm() < 1.0 {
            continue;
        }
        let mut pbh = DMatrix::<Complex<f64>>::zeros(n, n + m);
        for i in 0..n {
            for j in 0..n {
                pbh[(i, j)] = Complex::new(a[(i, j)], 0.0)
                    - if i == j {
                        *lambda
                    } else {
                        Complex::new(0.0, 0.0)
                    };
            }
            for j in 0..m {
                pbh[(i, n + j)] = Complex::new(b[(i, j)] * b_cols[j], 0.0);
            }
        }
        let global = pbh
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        for i in 0..n {
            let row = (0..n + m).map(|j| pbh[(i, j)].norm()).fold(0.0, f64::max);
            // Rows of rounding noise are left alone: scaling them up would hide a
            // rank deficiency.
            if row > crate::tol::PBH_NOISE_ROW_REL * global {
                for j in 0..n + m {
                    pbh[(i, j)] /= row;
                }
            }
        }
        let scale = pbh
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let sv = pbh.svd(false, false).singular_values;
        // Rank test relative to the data scale: eigenvalues carry rounding errors of
        // about sqrt(eps)·scale for defective matrices.
        if sv.min() <= tol.zero_pivot().sqrt() * scale {
            return Err(LqrError::NotStabilisable {
                re: lambda.re,
                im: lambda.im,
                abs: lambda.norm(),
            });
        }
    }
    Ok(())
}

impl super::Rescale for LqrSolution {
    fn rescale(&self, s: &super::Scaling) -> Self {
        LqrSolution {
            k: s.gain(&self.k),
            p: s.state_form(&self.p),
            closed_loop_radius: self.closed_loop_radius,
            iterations: self.iterations,
        }
    }
}
