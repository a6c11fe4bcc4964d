//! Implicit interpolating control via linear programming (Algorithm 4.1 / 5.1): at each
//! state, LP (4.10) splits x = r_v + r_o with r_v ∈ c·C (the outer controller's set)
//! and r_o ∈ (1 - c)·Ω_max, minimising c; the input is u = u_outer(r_v) + K r_o.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::{LawError, VertexControl};
use crate::geometry::{GeometryError, Polytope};
use crate::opt::{lp, SolverError};
use crate::Tol;

/// The outer (domain) controller an interpolating law blends with the inner gain.
#[derive(Clone, Debug, Serialize)]
pub enum OuterLaw {
    /// Vertex control over C_N (Sect. 3.4).
    Vertex(VertexControl),
    /// `u = sat(K_s x)` over its invariant set Ω_s, with the box bounds of U.
    Saturated {
        /// K_s, `nu × nx`.
        gain: DMatrix<f64>,
        /// Ω_s, the set `sat(K_s x)` keeps invariant (Proc. 2.4); the law's domain.
        set: Polytope,
        /// Lower bounds of the U box (length nu).
        lower: DVector<f64>,
        /// Upper bounds of the U box (length nu).
        upper: DVector<f64>,
    },
}

impl OuterLaw {
    /// The set the outer controller keeps invariant (the law's domain).
    pub fn set(&self) -> &Polytope {
        match self {
            OuterLaw::Vertex(v) => &v.set,
            OuterLaw::Saturated { set, .. } => set,
        }
    }

    /// `u_outer` at `r_v ∈ c·C`: vertex control is positively homogeneous, so it is
    /// evaluated at r_v directly; the saturated controller gives `c·sat(K_s r_v / c)`.
    pub fn eval_scaled(&self, r_v: &DVector<f64>, c: f64, tol: &Tol) -> Option<DVector<f64>> {
        match self {
            OuterLaw::Vertex(v) => {
                if r_v.amax() <= tol.feasibility() {
                    return Some(DVector::zeros(v.values[0].len()));
                }
                v.eval(r_v, tol)
            }
            OuterLaw::Saturated {
                gain, lower, upper, ..
            } => {
                if c <= tol.feasibility() {
                    return Some(DVector::zeros(gain.nrows()));
                }
                let mut u = gain * r_v / c;
                for i in 0..u.len() {
                    u[i] = u[i].clamp(lower[i], upper[i]);
                }
                Some(u * c)
            }
        }
    }
}

/// One step of the implicit interpolating controller.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InterpolatingStep {
    /// The interpolation coefficient c* of LP (4.10).
    pub c: f64,
    /// The part of x in `c·C` handled by the outer controller (in the two-level law
    /// outside C_s: the part in `c_1*·C_N`).
    pub r_v: DVector<f64>,
    /// `x - r_v`, the part in `(1 - c)·Ω_max` handled by the gain K (in the two-level
    /// law outside C_s: the part in `(1 - c_1*)·C_s`, handled by vertex control on C_s).
    pub r_o: DVector<f64>,
    /// The input applied at x (length nu): the sum of both parts' inputs.
    pub u: DVector<f64>,
}

/// Solves LP (4.10) at `x` and returns c*, the split and the input.
pub fn implicit_interpolating_control(
    outer: &OuterLaw,
    omega_max: &Polytope,
    k: &DMatrix<f64>,
    x: &DVector<f64>,
    tol: &Tol,
) -> Result<InterpolatingStep, LawError> {
    let (c, r_v) = split(outer.set(), omega_max, x, tol)?;
    let r_o = x - &r_v;
    let u_v = outer
        .eval_scaled(&r_v, c, tol)
        .ok_or_else(|| LawError::OutsideDomain {
            x: x.iter().copied().collect(),
            what: "r_v lies in no vertex-control cone".into(),
        })?;
    let u = u_v + k * &r_o;
    Ok(InterpolatingStep { c, r_v, r_o, u })
}

/// The two-level interpolating controller of Sect. 4.4: on C_N \ C_s, LP (4.39)
/// blends vertex control over C_N with vertex control over C_s; on C_s, LP (4.40)
/// blends vertex control over C_s with the gain K. The coefficient returned is
/// `1 + c_1*` outside C_s and `c_2*` inside (as in [`super::explicit_two_level_law`]).
pub fn implicit_two_level_control(
    vc_n: &VertexControl,
    vc_s: &VertexControl,
    omega_max: &Polytope,
    k: &DMatrix<f64>,
    x: &DVector<f64>,
    tol: &Tol,
) -> Result<InterpolatingStep, LawError> {
    if vc_s.set.contains_point(x, tol) {
        return implicit_interpolating_control(
            &OuterLaw::Vertex(vc_s.clone()),
            omega_max,
            k,
            x,
            tol,
        );
    }
    let (c, r_v) = split(&vc_n.set, &vc_s.set, x, tol)?;
    let r_o = x - &r_v;
    let none = || LawError::OutsideDomain {
        x: x.iter().copied().collect(),
        what: "a part of the split lies in no vertex-control cone".into(),
    };
    let u_v = OuterLaw::Vertex(vc_n.clone())
        .eval_scaled(&r_v, c, tol)
        .ok_or_else(none)?;
    let u_s = OuterLaw::Vertex(vc_s.clone())
        .eval_scaled(&r_o, 1.0 - c, tol)
        .ok_or_else(none)?;
    Ok(InterpolatingStep {
        c: 1.0 + c,
        r_v,
        r_o,
        u: u_v + u_s,
    })
}

/// LP (4.10)/(4.39)/(4.40): `min c` with `r_v ∈ c·outer`, `x - r_v ∈ (1 - c)·inner`.
fn split(
    outer: &Polytope,
    inner: &Polytope,
    x: &DVector<f64>,
    tol: &Tol,
) -> Result<(f64, DVector<f64>), LawError> {
    let n = x.len();
    let (nc, no) = (outer.n_rows(), inner.n_rows());
    // Variables z = (r_v, c).
    let rows = nc + no + 2;
    let mut a = DMatrix::zeros(rows, n + 1);
    let mut b = DVector::zeros(rows);
    for i in 0..nc {
        a.view_mut((i, 0), (1, n)).copy_from(&outer.a().row(i));
        a[(i, n)] = -outer.b()[i];
    }
    let fo_x = inner.a() * x;
    for i in 0..no {
        a.view_mut((nc + i, 0), (1, n))
            .copy_from(&(-inner.a().row(i)));
        a[(nc + i, n)] = inner.b()[i];
        b[nc + i] = inner.b()[i] - fo_x[i];
    }
    a[(nc + no, n)] = 1.0;
    b[nc + no] = 1.0;
    a[(nc + no + 1, n)] = -1.0;
    let mut cost = DVector::zeros(n + 1);
    cost[n] = 1.0;
    // Only infeasibility says something about x; any other failure is numerical.
    let s = lp::minimize(&cost, &a, &b, tol).map_err(|e| match e {
        SolverError::Infeasible => LawError::OutsideDomain {
            x: x.iter().copied().collect(),
            what: "the interpolation LP is infeasible".into(),
        },
        e => LawError::Geometry(GeometryError::lp("solving the interpolation LP (4.10)")(e)),
    })?;
    Ok((s.x[n].clamp(0.0, 1.0), s.x.rows(0, n).into_owned()))
}
