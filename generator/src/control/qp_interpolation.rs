//! Interpolating control via quadratic programming between s linear controllers
//! (Sect. 4.5, Algorithm 4.3; robust: Sect. 5.3): every state of `Ω = conv(Ω_1 … Ω_s)`
//! is split as `x = r_1 + … + r_s` with `r_i ∈ λ_i Ω_i`, `Σ λ_i = 1`, and the input is
//! `u = Σ K_i r_i`. The split minimises `V_1 = Σ_{i>=2} r_iᵀ P_i r_i + λ_i²` (4.63),
//! which favours controller 1, the performance controller; the P_i solve the LMI
//! (4.62) (robust: (5.26)), which makes V_1 a Lyapunov function (Theorems 4.11, 5.3).
//! With a disturbance, the ISS cost of Sect. 5.5 replaces them: `V_1 = z_1ᵀ P_1 z_1`
//! (5.74) with one P over `[x, r_2 … r_s]` from (5.73) ([`super::iss`]), which couples x
//! with the shares, so the cost has a part linear in z and a part constant in z.
//!
//! The QP (4.65)/(4.66) (ISS: (5.75)) in `z = [r_2 … r_s, λ_2 … λ_s]` has a constant
//! Hessian, a linear term and a right-hand side affine in x, so it is prepared once
//! ([`StepQp`]) and solved per step from the previous working set (implicit law), or
//! solved over all x by the multiparametric QP engine (explicit law).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::iss::IssMatrix;
use super::saturated::{saturation_pieces, SaturatedTerm};
use super::LawError;
use crate::geometry::{convex_hull, Polytope};
use crate::model::{PolytopicModel, Rescale, Scaling};
use crate::opt::mpqp::{critical_regions, MpqpOptions, MultiparametricQp};
use crate::opt::qp::StepQp;
use crate::opt::sdp::{Affine, Sdp, Sense};
use crate::opt::SolverError;
use crate::pwa::{AffineLaw, PwaLaw, RegionParts};
use crate::Tol;

/// More critical regions than this ends the explicit law with an error naming the cap.
pub const QP_INTERPOLATION_MAX_REGIONS: usize = 20_000;

/// A P_i whose decrease condition (4.61)/(5.25) is violated by more than this (relative
/// to P_i's largest entry) is refused.
const LYAPUNOV_ACCEPT_REL: f64 = 1e-6;

/// The Lyapunov matrix P_i of one controller i >= 2.
#[derive(Clone, Debug, Serialize)]
pub struct LyapunovMatrix {
    /// P_i (n×n, symmetric positive definite).
    pub p: DMatrix<f64>,
    /// `trace(P_i)`, the objective of (4.62)/(5.26), in the units of law.toml.
    pub trace: f64,
    /// Whether P_i was given (`controller[i].lyapunov`) rather than computed.
    pub given: bool,
    /// The independent check: the smallest eigenvalue, over the model vertices, of
    /// `P_i - Q_i - K_iᵀR_iK_i - A_cjᵀ P_i A_cj` (the Schur complement of (5.25)),
    /// relative to P_i's largest entry; `>= 0` up to rounding when (5.25) holds.
    pub margin: f64,
}

/// The gains whose closed loops a controller's P_i must make decrease: `[K]` for a
/// linear controller; for `sat(K x)` with auxiliary gain H, every `Y = D K + (I - D) H`
/// with D diagonal of 0s and 1s (Lemma 2.1: sat(K x) is a convex combination of them
/// where H x ∈ U; the LMI is linear in each channel's α, so its vertices suffice, (4.83)).
pub fn decrease_gains(k: &DMatrix<f64>, auxiliary: Option<&DMatrix<f64>>) -> Vec<DMatrix<f64>> {
    let Some(h) = auxiliary else {
        return vec![k.clone()];
    };
    let m = k.nrows();
    (0..1usize << m)
        .map(|mask| {
            let mut y = h.clone();
            for i in (0..m).filter(|i| mask >> i & 1 == 1) {
                y.set_row(i, &k.row(i));
            }
            y
        })
        .collect()
}

/// `min λ_min(P - Q - YᵀRY - A_cᵀ P A_c) / max|P|` over the model vertices and the
/// closed-loop gains Y (`A_c = A_j + B_j Y`).
pub fn lyapunov_margin(
    model: &PolytopicModel,
    gains: &[DMatrix<f64>],
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let scale = p.amax().max(f64::MIN_POSITIVE);
    let mut worst = f64::INFINITY;
    for y in gains {
        let cost = q + y.transpose() * r * y;
        for v in model.vertices() {
            let acl = &v.a + &v.b * y;
            let m = p - &cost - acl.transpose() * p * &acl;
            let m = (&m + m.transpose()) * 0.5;
            worst = worst.min(m.symmetric_eigenvalues().min() / scale);
        }
    }
    worst
}

/// (4.62)/(5.26) and (4.84)/(5.47): `min trace(P)` subject to
/// `[P - Q - YᵀRY, A_cᵀP; P A_c, P] ⪰ 0` with `A_c = A_j + B_j Y` for every model vertex
/// j and every gain Y of [`decrease_gains`] ((5.25); (4.83) is the same condition by a
/// Schur complement); checked independently ([`lyapunov_margin`]) before it is returned.
pub fn lyapunov_matrix(
    model: &PolytopicModel,
    gains: &[DMatrix<f64>],
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    key: &str,
    tol: &Tol,
) -> Result<LyapunovMatrix, LawError> {
    let n = q.nrows();
    let mut sdp = Sdp::new();
    let pv = sdp.symmetric(n);
    let p = pv.expr();
    for y in gains {
        let cost = q + y.transpose() * r * y;
        for v in model.vertices() {
            let acl = &v.a + &v.b * y;
            let pa = p.rmul(&acl);
            sdp.psd(Affine::block(&[
                vec![p.sub(&Affine::constant(cost.clone())), pa.transpose()],
                vec![pa, p.clone()],
            ]));
        }
    }
    let fail = |detail: String| LawError::Lyapunov {
        key: key.to_string(),
        detail,
        input: false,
    };
    let sol = sdp
        .solve(Sense::Minimize, &p.trace(), tol)
        .map_err(|e| fail(format!("the LMI (5.26) for P failed: {e}")))?;
    let pm = pv.value(&sol.x);
    let pm = (&pm + pm.transpose()) * 0.5;
    let margin = lyapunov_margin(model, gains, q, r, &pm);
    let definite = pm.clone().cholesky().is_some();
    if !definite || margin < -LYAPUNOV_ACCEPT_REL {
        return Err(fail(format!(
            "the LMI solver's P violates (5.25) by {:.3e} (relative){}; the gain may be \
             close to not stabilising a model vertex",
            -margin,
            if definite {
                ""
            } else {
                " and is not positive definite"
            }
        )));
    }
    Ok(LyapunovMatrix {
        trace: pm.trace(),
        p: pm,
        given: false,
        margin,
    })
}

/// A given P_i, accepted when it is positive definite (validated) and satisfies (5.25).
pub fn given_lyapunov_matrix(
    model: &PolytopicModel,
    gains: &[DMatrix<f64>],
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
    key: &str,
) -> Result<LyapunovMatrix, LawError> {
    let margin = lyapunov_margin(model, gains, q, r, p);
    if margin < -LYAPUNOV_ACCEPT_REL {
        return Err(LawError::Lyapunov {
            key: key.to_string(),
            detail: format!(
                "the given P does not satisfy the decrease condition (4.61)/(5.25) \
                 P - Q - YᵀRY - A_cᵀPA_c ⪰ 0 (Y = K, or for a saturated controller every \
                 mix of K and H, (4.83)): its smallest eigenvalue is {:.3e} of P's \
                 largest entry at some model vertex; give a P that satisfies it for every \
                 vertex, or leave lyapunov out to have it computed",
                margin
            ),
            input: true,
        });
    }
    Ok(LyapunovMatrix {
        p: p.clone(),
        trace: p.trace(),
        given: true,
        margin,
    })
}

/// One step of the implicit law.
#[derive(Clone, Debug, PartialEq)]
pub struct QpInterpolationStep {
    /// The input `u = Σ K_i r_i` (length nu).
    pub u: DVector<f64>,
    /// `r_1 … r_s`, the split of x (`r_1 = x - Σ_{i>=2} r_i`).
    pub r: Vec<DVector<f64>>,
    /// `λ_1 … λ_s` (`λ_1 = 1 - Σ_{i>=2} λ_i`).
    pub lambda: Vec<f64>,
    /// `V_1 = Σ_{i>=2} r_iᵀ P_i r_i + λ_i²` at the optimum (4.64), the Lyapunov function
    /// (ISS: `z_1ᵀ P_1 z_1` (5.75), the ISS Lyapunov function).
    pub v1: f64,
    /// The optimal working set (rows of G), the warm start of the next step.
    pub active: Vec<usize>,
}

/// The cost the split of x minimises.
#[derive(Clone, Debug, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InterpolationCost {
    /// (4.63): `Σ_{i>=2} r_iᵀ P_i r_i + λ_i²` with P_2 … P_s of (4.62)/(5.26) or
    /// (4.84)/(5.47).
    PerController(Vec<LyapunovMatrix>),
    /// (5.74): `[x, r_2 … r_s]ᵀ P [x, r_2 … r_s] + Σ_{i>=2} λ_i²` with P of (5.73).
    Iss(IssMatrix),
}

/// The QP interpolation of one law: the controllers, their sets, the cost and the QP.
#[derive(Clone, Debug, Serialize)]
pub struct QpInterpolation {
    /// K_1 … K_s (`nu × nx`); K_1 is the performance controller.
    pub gains: Vec<DMatrix<f64>>,
    /// Which controllers are saturated, `u_i = λ_i sat(K_i r_i / λ_i)` (never the first).
    pub saturated: Vec<bool>,
    /// The bounds of the U box (needed by saturated controllers).
    pub u_box: Option<(DVector<f64>, DVector<f64>)>,
    /// Ω_1 … Ω_s.
    pub sets: Vec<Polytope>,
    /// The cost of the split: the P_i, or the ISS cost.
    pub cost: InterpolationCost,
    /// The law's domain `Ω = conv(Ω_1 … Ω_s)`.
    pub domain: Polytope,
    /// H of (4.66) (`(s-1)(n+1)` square): `diag(P_2 … P_s, I)` (ISS: `diag(P_ss, I)`
    /// with P_ss the block of P for the shares).
    pub h: DMatrix<f64>,
    /// The linear term of the QP, `f = F x` (`(s-1)(n+1) × n`): zero for the P_i; ISS:
    /// `2 [P_sx; 0]`, the coupling of x with the shares.
    pub f_x: DMatrix<f64>,
    /// The part of V_1 constant in z, `xᵀ V_x x`: zero for the P_i; ISS: P_11.
    pub v_x: DMatrix<f64>,
    /// G of (4.65).
    pub g: DMatrix<f64>,
    /// S of (4.65).
    pub s: DVector<f64>,
    /// E of (4.65) (`rows × nx`).
    pub e: DMatrix<f64>,
    /// `2H` factored and G's rows scaled, once for all the steps of the implicit law.
    #[serde(skip)]
    step_qp: StepQp,
}

impl QpInterpolation {
    /// Builds (4.65)/(4.66) for s >= 2 controllers (`saturated[i]`: controller i is
    /// `sat(K_i x)`, which needs the U box `u_box`) with their sets and the cost.
    pub fn try_new(
        gains: Vec<DMatrix<f64>>,
        saturated: Vec<bool>,
        u_box: Option<(DVector<f64>, DVector<f64>)>,
        sets: Vec<Polytope>,
        cost: InterpolationCost,
        tol: &Tol,
    ) -> Result<Self, LawError> {
        let s_count = gains.len();
        let n = sets.first().map_or(0, Polytope::dim);
        let cost_ok = match &cost {
            InterpolationCost::PerController(l) => {
                l.len() + 1 == s_count && l.iter().all(|l| l.p.shape() == (n, n))
            }
            InterpolationCost::Iss(m) => m.p.shape() == (s_count * n, s_count * n),
        };
        let shapes = sets.iter().all(|p| p.dim() == n)
            && gains
                .iter()
                .all(|k| k.ncols() == n && k.nrows() == gains[0].nrows())
            && cost_ok;
        let saturation_ok = saturated.len() == s_count
            && !saturated[0]
            && (u_box.is_some() || !saturated.iter().any(|&b| b));
        if s_count < 2 || sets.len() != s_count || !shapes || !saturation_ok {
            return Err(LawError::Internal(format!(
                "a QP interpolation of {s_count} gains and {} sets with a cost of another shape",
                sets.len(),
            )));
        }
        let mut points = Vec::new();
        for set in &sets {
            points.extend(set.vertices(tol)?);
        }
        let domain = convex_hull(&points, tol)?;
        Ok(Self::assemble(gains, saturated, u_box, sets, cost, domain))
    }

    /// The QP matrices of checked ingredients.
    fn assemble(
        gains: Vec<DMatrix<f64>>,
        saturated: Vec<bool>,
        u_box: Option<(DVector<f64>, DVector<f64>)>,
        sets: Vec<Polytope>,
        cost: InterpolationCost,
        domain: Polytope,
    ) -> Self {
        let n = domain.dim();
        let extra = gains.len() - 1;
        let nz = extra * (n + 1);
        let mut h = DMatrix::zeros(nz, nz);
        let mut f_x = DMatrix::zeros(nz, n);
        let mut v_x = DMatrix::zeros(n, n);
        match &cost {
            InterpolationCost::PerController(lyapunov) => {
                for (i, l) in lyapunov.iter().enumerate() {
                    h.view_mut((i * n, i * n), (n, n)).copy_from(&l.p);
                }
            }
            InterpolationCost::Iss(m) => {
                // zᵀPz over [x, r_e] = xᵀP_11x + 2 r_eᵀP_sx x + r_eᵀP_ss r_e.
                let shares = extra * n;
                h.view_mut((0, 0), (shares, shares))
                    .copy_from(&m.p.view((n, n), (shares, shares)));
                f_x.view_mut((0, 0), (shares, n))
                    .copy_from(&(m.p.view((n, 0), (shares, n)) * 2.0));
                v_x.copy_from(&m.p.view((0, 0), (n, n)));
            }
        }
        for i in 0..extra {
            h[(extra * n + i, extra * n + i)] = 1.0;
        }
        let lam = |i: usize| extra * n + i;
        let rows: usize = sets.iter().map(Polytope::n_rows).sum::<usize>() + extra + 1;
        let mut g = DMatrix::zeros(rows, nz);
        let mut s = DVector::zeros(rows);
        let mut e = DMatrix::zeros(rows, n);
        let mut row = 0;
        // Ω_1: F_1 (x - Σ r_i) <= (1 - Σ λ_i) g_1.
        let (f1, g1) = (sets[0].a(), sets[0].b());
        for k in 0..f1.nrows() {
            for i in 0..extra {
                for j in 0..n {
                    g[(row, i * n + j)] = -f1[(k, j)];
                }
                g[(row, lam(i))] = g1[k];
            }
            s[row] = g1[k];
            for j in 0..n {
                e[(row, j)] = -f1[(k, j)];
            }
            row += 1;
        }
        // Ω_i, i >= 2: F_i r_i <= λ_i g_i.
        for (i, set) in sets.iter().enumerate().skip(1) {
            for k in 0..set.n_rows() {
                for j in 0..n {
                    g[(row, (i - 1) * n + j)] = set.a()[(k, j)];
                }
                g[(row, lam(i - 1))] = -set.b()[k];
                row += 1;
            }
        }
        // λ_i >= 0 and Σ λ_i <= 1.
        for i in 0..extra {
            g[(row, lam(i))] = -1.0;
            row += 1;
        }
        for i in 0..extra {
            g[(row, lam(i))] = 1.0;
        }
        s[row] = 1.0;
        QpInterpolation {
            gains,
            saturated,
            u_box,
            sets,
            cost,
            domain,
            h,
            f_x,
            v_x,
            g,
            s,
            e,
            step_qp: StepQp::default(),
        }
    }

    fn nx(&self) -> usize {
        self.e.ncols()
    }

    /// The input of a split `z = [r_2 … r_s, λ_2 … λ_s]` at x:
    /// `u = K_1 r_1 + Σ_{i>=2} u_i` with `u_i = K_i r_i`, or `λ_i sat(K_i r_i / λ_i)`
    /// for a saturated controller (0 when λ_i vanishes, as r_i does with it).
    fn input(&self, x: &DVector<f64>, z: &DVector<f64>, tol: &Tol) -> DVector<f64> {
        let n = self.nx();
        let extra = self.gains.len() - 1;
        let mut u = &self.gains[0] * x;
        for (i, k) in self.gains.iter().enumerate().skip(1) {
            let r = z.rows((i - 1) * n, n);
            u -= &self.gains[0] * r;
            match (&self.u_box, self.saturated[i]) {
                (Some((lo, hi)), true) => {
                    let lambda = z[extra * n + i - 1];
                    if lambda > tol.feasibility() {
                        let v = k * r / lambda;
                        for j in 0..u.len() {
                            u[j] += lambda * v[j].clamp(lo[j], hi[j]);
                        }
                    }
                }
                _ => u += k * r,
            }
        }
        u
    }

    /// One step of Algorithm 4.3: QP (4.66)/(4.65) at `x`, warm-started from `warm`.
    pub fn control(
        &self,
        x: &DVector<f64>,
        warm: &[usize],
        tol: &Tol,
    ) -> Result<QpInterpolationStep, LawError> {
        let qp_error = |source| LawError::InterpolationQp {
            x: x.iter().copied().collect(),
            source,
        };
        let w = &self.s + &self.e * x;
        let f = &self.f_x * x;
        let sol = match self.step_qp.solve(&self.h, &self.g, &f, &w, warm, tol) {
            Ok(sol) => sol,
            Err(SolverError::Infeasible) => {
                return Err(LawError::OutsideDomain {
                    x: x.iter().copied().collect(),
                    what: "the interpolation QP (4.66) is infeasible (x is outside the convex \
                           hull of the controllers' sets)"
                        .into(),
                })
            }
            Err(e) => return Err(qp_error(e)),
        };
        let n = self.nx();
        let extra = self.gains.len() - 1;
        let z = sol.z;
        let mut r = vec![x.clone()];
        let mut lambda = vec![1.0];
        for i in 0..extra {
            let ri = z.rows(i * n, n).into_owned();
            r[0] -= &ri;
            r.push(ri);
            let li = z[extra * n + i];
            lambda[0] -= li;
            lambda.push(li);
        }
        Ok(QpInterpolationStep {
            u: self.input(x, &z, tol),
            v1: z.dot(&(&self.h * &z)) + f.dot(&z) + x.dot(&(&self.v_x * x)),
            r,
            lambda,
            active: sol.active,
        })
    }

    /// (4.66)/(4.65) with θ = x over `theta_set` (X): the infeasible parameters are those
    /// outside Ω.
    pub fn multiparametric(&self, theta_set: &Polytope) -> MultiparametricQp {
        let nz = self.h.nrows();
        MultiparametricQp {
            h: &self.h * 2.0,
            f_theta: self.f_x.clone(),
            f: DVector::zeros(nz),
            g: self.g.clone(),
            w: self.s.clone(),
            s: self.e.clone(),
            theta_set: (theta_set.a().clone(), theta_set.b().clone()),
        }
    }
}

/// The explicit law (Sect. 4.5 by multiparametric QP): one region per critical region of
/// (4.66) over X, each with the affine input `u = K_1 x + Σ (K_i - K_1) r_i(x)`, on the
/// domain Ω (the union of the critical regions).
pub fn explicit_qp_interpolation_law(
    qi: &QpInterpolation,
    x_set: &Polytope,
    tol: &Tol,
) -> Result<PwaLaw, LawError> {
    let opts = MpqpOptions {
        max_regions: QP_INTERPOLATION_MAX_REGIONS,
        max_explored: super::MPC_MAX_EXPLORED,
    };
    let regions = critical_regions(&qi.multiparametric(x_set), &opts, tol)
        .map_err(LawError::InterpolationMpqp)?;
    if regions.is_empty() {
        return Err(LawError::Internal(
            "the interpolation QP is feasible on no set of positive volume, but Ω_1 ⊆ Ω is \
             full-dimensional"
                .into(),
        ));
    }
    let n = qi.nx();
    let extra = qi.gains.len() - 1;
    let k1 = &qi.gains[0];
    let mut parts: Vec<RegionParts> = Vec::with_capacity(regions.len());
    for cr in regions {
        // u = K_1 x + Σ_linear (K_i - K_1) r_i - Σ_saturated K_1 r_i + the saturated
        // terms λ_i sat(K_i r_i / λ_i), with r_i, λ_i affine on the region.
        let mut base = AffineLaw {
            f: k1.clone(),
            g: DVector::zeros(k1.nrows()),
        };
        let mut terms = Vec::new();
        for (i, k) in qi.gains.iter().enumerate().skip(1) {
            let r = AffineLaw {
                f: cr.z_gain.rows((i - 1) * n, n).into_owned(),
                g: cr.z_offset.rows((i - 1) * n, n).into_owned(),
            };
            base.f -= k1 * &r.f;
            base.g -= k1 * &r.g;
            if qi.saturated[i] {
                let scale = AffineLaw {
                    f: cr.z_gain.rows(extra * n + i - 1, 1).into_owned(),
                    g: cr.z_offset.rows(extra * n + i - 1, 1).into_owned(),
                };
                terms.push(SaturatedTerm { gain: k, r, scale });
            } else {
                base.f += k * &r.f;
                base.g += k * &r.g;
            }
        }
        match (&qi.u_box, terms.is_empty()) {
            (_, true) => {
                let vertices = cr.polytope.vertices(tol)?;
                parts.push((cr.polytope, vertices, base, None));
            }
            (Some((lo, hi)), false) => {
                parts.extend(saturation_pieces(
                    &cr.polytope,
                    &base,
                    &terms,
                    (lo, hi),
                    None,
                    tol,
                )?);
            }
            (None, false) => {
                return Err(LawError::Internal(
                    "a saturated controller without the U box".into(),
                ))
            }
        }
    }
    Ok(PwaLaw::from_regions(qi.domain.clone(), parts, tol))
}

impl Rescale for LyapunovMatrix {
    fn rescale(&self, s: &Scaling) -> Self {
        LyapunovMatrix {
            p: s.state_form(&self.p),
            // Trace and margin are figures of the units P was designed in.
            ..self.clone()
        }
    }
}

impl Rescale for QpInterpolation {
    fn rescale(&self, sc: &Scaling) -> Self {
        let gains: Vec<DMatrix<f64>> = self.gains.iter().map(|k| sc.gain(k)).collect();
        let sets: Vec<Polytope> = self.sets.iter().map(|p| sc.state_set(p)).collect();
        let cost = match &self.cost {
            InterpolationCost::PerController(l) => {
                InterpolationCost::PerController(l.iter().map(|l| l.rescale(sc)).collect())
            }
            InterpolationCost::Iss(m) => InterpolationCost::Iss(m.rescale(sc)),
        };
        // The same construction in the new units, from the images of its ingredients.
        let u_box = self
            .u_box
            .as_ref()
            .map(|(lo, hi)| (sc.input(lo), sc.input(hi)));
        QpInterpolation::assemble(
            gains,
            self.saturated.clone(),
            u_box,
            sets,
            cost,
            sc.state_set(&self.domain),
        )
    }
}
