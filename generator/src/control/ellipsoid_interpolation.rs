//! Interpolation over the convex hull of invariant ellipsoids (Sect. 4.7, Alg. 4.4;
//! robust: Sect. 5.6, Alg. 5.5).
//!
//! Each controller i has an invariant ellipsoid E(P_i) (inside X, admissible inputs,
//! robustly invariant for `u = sat(K_i x)` or `u = K_i x`). At every step the state is
//! decomposed as `x = Σ r_i`, `r_i ∈ λ_i E(P_i)`, `Σ λ_i = 1`, with the smallest weight
//! `λ_2 + … + λ_s` on the controllers other than the performance controller 1
//! ([`crate::opt::ellipsoid_hull`], the conic problem (4.94)/(5.87)), and the input is
//! (4.90)
//!
//! ```text
//! u = Σ λ_i sat(K_i r_i / λ_i)
//! ```
//!
//! evaluated without the division as `clamp(K_i r_i, λ_i u_min, λ_i u_max)` (saturation
//! commutes with the positive scaling by λ_i), so a vanishing λ_i needs no special case;
//! a linear controller contributes `K_i r_i`. Every piece lies in `λ_i U`, so u lies in
//! U; each `x̂_i = r_i/λ_i` moves to `A x̂_i + B u_i ∈ E(P_i)`, so the successor lies in
//! the hull again (Theorem 4.13) and `λ_2 + … + λ_s` does not increase
//! (Theorem 4.14): it is the law's Lyapunov function.

use nalgebra::DVector;
use serde::Serialize;

use super::LawError;
use crate::model::{BoxBounds, Rescale, Scaling};
use crate::opt::ellipsoid_hull::{EllipsoidHull, HullDecomposition};
use crate::opt::SolverError;
use crate::sets::ControllerEllipsoid;
use crate::Tol;

/// The interpolation over ellipsoids of one problem.
#[derive(Clone, Debug, Serialize)]
pub struct EllipsoidInterpolation {
    /// Controllers 1..s with their ellipsoids; controller 1 is the performance
    /// controller.
    pub controllers: Vec<ControllerEllipsoid>,
    /// The saturation bounds (box U) of the saturated controllers.
    pub bounds: Option<BoxBounds>,
    #[serde(skip)]
    hull: EllipsoidHull,
}

/// One step of the law.
#[derive(Clone, Debug, PartialEq)]
pub struct EllipsoidStep {
    /// λ_1 … λ_s.
    pub lambda: Vec<f64>,
    /// r_1 … r_s, `Σ r_i = x`.
    pub pieces: Vec<DVector<f64>>,
    /// The input (4.90).
    pub u: DVector<f64>,
}

impl EllipsoidStep {
    /// `λ_2 + … + λ_s`, the Lyapunov function (4.92) of the law.
    pub fn outer_weight(&self) -> f64 {
        self.lambda.iter().skip(1).sum()
    }
}

impl EllipsoidInterpolation {
    /// The law of `controllers` (at least two, one state dimension); the saturated ones
    /// need `bounds`.
    pub fn try_new(
        controllers: Vec<ControllerEllipsoid>,
        bounds: Option<BoxBounds>,
    ) -> Result<Self, LawError> {
        if controllers.iter().any(|c| c.saturated) && bounds.is_none() {
            return Err(LawError::Internal(
                "a saturated controller of the interpolation over ellipsoids without box U".into(),
            ));
        }
        let shapes: Vec<_> = controllers.iter().map(|c| c.p.clone()).collect();
        let hull = EllipsoidHull::try_new(&shapes)
            .map_err(|e| LawError::Internal(format!("the ellipsoids of the law: {e}")))?;
        Ok(EllipsoidInterpolation {
            controllers,
            bounds,
            hull,
        })
    }

    /// The decomposition problem of the law's ellipsoids.
    pub fn hull(&self) -> &EllipsoidHull {
        &self.hull
    }

    /// The law at `x`: [`LawError::OutsideDomain`] outside the convex hull of the
    /// ellipsoids.
    pub fn control(&self, x: &DVector<f64>, tol: &Tol) -> Result<EllipsoidStep, LawError> {
        let d = self.hull.decompose(x, tol).map_err(|e| match e {
            SolverError::Infeasible => LawError::OutsideDomain {
                x: x.iter().copied().collect(),
                what: "it lies outside the convex hull of the controllers' ellipsoids".into(),
            },
            source => LawError::EllipsoidDecomposition {
                x: x.iter().copied().collect(),
                source,
            },
        })?;
        Ok(self.step_of(d))
    }

    /// The law at `x` with the decomposition of the emitted kernels,
    /// [`EllipsoidHull::embedded_decompose`] (their oracle: the two-ellipsoid
    /// root-finding for s = 2, the barrier method otherwise), and its Newton steps:
    /// [`LawError::OutsideDomain`] when the method proves x outside the hull,
    /// [`LawError::EllipsoidDecomposition`] at the step cap or on a numerical failure
    /// (where the kernels take their fallback).
    pub fn control_embedded(&self, x: &DVector<f64>) -> Result<(EllipsoidStep, usize), LawError> {
        let b = self.hull.embedded_decompose(x).map_err(|e| match e {
            SolverError::Infeasible => LawError::OutsideDomain {
                x: x.iter().copied().collect(),
                what: "it lies outside the convex hull of the controllers' ellipsoids".into(),
            },
            source => LawError::EllipsoidDecomposition {
                x: x.iter().copied().collect(),
                source,
            },
        })?;
        Ok((self.step_of(b.decomposition), b.steps))
    }

    /// The input (4.90) of a decomposition.
    pub fn step_of(&self, d: HullDecomposition) -> EllipsoidStep {
        let m = self.controllers[0].gain.nrows();
        let mut u = DVector::zeros(m);
        for ((c, r), &l) in self.controllers.iter().zip(&d.pieces).zip(&d.lambda) {
            let v = &c.gain * r;
            match (&self.bounds, c.saturated) {
                (Some(b), true) => {
                    for j in 0..m {
                        u[j] += v[j].clamp(l * b.lower[j], l * b.upper[j]);
                    }
                }
                _ => u += v,
            }
        }
        EllipsoidStep {
            lambda: d.lambda,
            pieces: d.pieces,
            u,
        }
    }
}

impl Rescale for EllipsoidInterpolation {
    fn rescale(&self, s: &Scaling) -> Self {
        let controllers = self.controllers.iter().map(|c| c.rescale(s)).collect();
        let bounds = self.bounds.as_ref().map(|b| BoxBounds {
            lower: s.input(&b.lower),
            upper: s.input(&b.upper),
        });
        // The scalings are powers of two, so the rescaled P_i factor exactly as the
        // originals did: the law stays valid.
        EllipsoidInterpolation::try_new(controllers, bounds)
            .expect("bug in icgen: a rescaled ellipsoid law is no longer valid")
    }
}
