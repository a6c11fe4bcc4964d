//! The ISS cost of interpolating control via QP with disturbances (Sect. 5.5): one
//! quadratic form `V(z) = zᵀPz` over `z = [x, r_2 … r_s]` whose decrease along the
//! augmented dynamics (5.64) is bounded by `-xᵀQx - uᵀRu + θ ωᵀω` (5.67), with θ as
//! small as the LMI (5.72)/(5.73) allows. Unlike the P_i of (4.62)/(5.26), which each
//! look at one controller alone, P couples x with the shares r_i, so the closed loop is
//! input-to-state stable under a persistent disturbance (Theorem 5.6) instead of
//! asymptotically stable, which a disturbance makes impossible.

use nalgebra::DMatrix;
use serde::Serialize;

use super::LawError;
use crate::model::{PolytopicModel, Rescale, Scaling};
use crate::opt::sdp::{Affine, Sdp, Sense};
use crate::Tol;

/// A P (with its θ) whose condition (5.70) is violated by more than this, relative to
/// P's largest entry, is refused.
const ISS_ACCEPT_REL: f64 = 1e-6;

/// The structure asked of P.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum IssStructure {
    /// `P = diag(P_11, P_ss)` (5.78): x and the shares `r_e = [r_2 … r_s]` uncoupled, so
    /// the QP's optimum in Ω_1 is `r_e = 0`, `u = K_1 x` (Remark 5.3).
    BlockDiagonal,
    /// A full symmetric P.
    Full,
}

impl IssStructure {
    /// The name used in law.toml (`law.iss.structure`).
    pub fn as_str(&self) -> &'static str {
        match self {
            IssStructure::BlockDiagonal => "block-diagonal",
            IssStructure::Full => "full",
        }
    }
}

/// The ISS cost matrix P of (5.66) and its gain bound θ.
#[derive(Clone, Debug, Serialize)]
pub struct IssMatrix {
    /// P, `s·n × s·n`, symmetric positive definite, over `z = [x, r_2 … r_s]`.
    pub p: DMatrix<f64>,
    /// θ of (5.67): the bound on the growth of V per unit of `ωᵀω`,
    /// `ω = [w, λ_2 w … λ_s w]`; the optimum of (5.73), or for a given P the smallest θ
    /// with which P satisfies (5.70). In the units of law.toml; 0 without disturbance.
    pub theta: f64,
    /// The structure P was designed with (a given P: the one it has).
    pub structure: IssStructure,
    /// Whether P was given (`law.iss.P`, or `P11` and `Pss`) rather than computed.
    pub given: bool,
    /// The independent check: the smallest eigenvalue, over the model vertices, of the
    /// matrix of (5.70), `[P - Q_1 - R_1, 0; 0, θI] - [Φ_j Γ]ᵀ P [Φ_j Γ]`, relative to
    /// P's largest entry; `>= 0` up to rounding when (5.72) holds.
    pub margin: f64,
}

/// The gains of the interpolation (`K_1 … K_s`) with the weights of the ISS cost.
pub struct IssData<'a> {
    /// The plant (model vertices and disturbance).
    pub model: &'a PolytopicModel,
    /// K_1 … K_s.
    pub gains: &'a [DMatrix<f64>],
    /// Q (n×n).
    pub q: &'a DMatrix<f64>,
    /// R (m×m).
    pub r: &'a DMatrix<f64>,
}

impl IssData<'_> {
    fn n(&self) -> usize {
        self.q.nrows()
    }

    fn s(&self) -> usize {
        self.gains.len()
    }

    /// Φ_j of (5.65) for the model vertex `(a, b)`.
    fn phi(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        let (n, s) = (self.n(), self.s());
        let k1 = &self.gains[0];
        let mut phi = DMatrix::zeros(s * n, s * n);
        phi.view_mut((0, 0), (n, n)).copy_from(&(a + b * k1));
        for (i, k) in self.gains.iter().enumerate().skip(1) {
            phi.view_mut((0, i * n), (n, n)).copy_from(&(b * (k - k1)));
            phi.view_mut((i * n, i * n), (n, n)).copy_from(&(a + b * k));
        }
        phi
    }

    /// Γ of (5.64): `diag(D … D)`, s blocks; `None` without disturbance.
    fn gamma(&self) -> Option<DMatrix<f64>> {
        let d = self.model.disturbance()?.d();
        let (n, s, nw) = (self.n(), self.s(), d.ncols());
        let mut g = DMatrix::zeros(s * n, s * nw);
        for i in 0..s {
            g.view_mut((i * n, i * nw), (n, nw)).copy_from(d);
        }
        Some(g)
    }

    /// `Q_1 + R_1` of (5.69): `xᵀQx + uᵀRu` as a form in z, with
    /// `u = K_1 x + Σ (K_i - K_1) r_i` (5.60).
    fn stage_weight(&self) -> DMatrix<f64> {
        let (n, s) = (self.n(), self.s());
        let k1 = &self.gains[0];
        let mut l = DMatrix::zeros(k1.nrows(), s * n);
        l.view_mut((0, 0), (k1.nrows(), n)).copy_from(k1);
        for (i, k) in self.gains.iter().enumerate().skip(1) {
            l.view_mut((0, i * n), (k1.nrows(), n)).copy_from(&(k - k1));
        }
        let mut w = l.transpose() * self.r * &l;
        let mut top = w.view_mut((0, 0), (n, n));
        top += self.q;
        w
    }

    /// The matrix of (5.70) at the model vertex `(a, b)`:
    /// `[P - W - ΦᵀPΦ, -ΦᵀPΓ; -ΓᵀPΦ, θI - ΓᵀPΓ]` (without disturbance the first block),
    /// with `W` = [`IssData::stage_weight`] and Γ = [`IssData::gamma`].
    fn decrease_matrix(
        &self,
        (p, theta): (&DMatrix<f64>, f64),
        (weight, gamma): (&DMatrix<f64>, Option<&DMatrix<f64>>),
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
    ) -> DMatrix<f64> {
        let phi = self.phi(a, b);
        let top = p - weight - phi.transpose() * p * &phi;
        let m = match gamma {
            None => top,
            Some(g) => {
                let (nz, nom) = (top.nrows(), g.ncols());
                let mut m = DMatrix::zeros(nz + nom, nz + nom);
                m.view_mut((0, 0), (nz, nz)).copy_from(&top);
                let cross = -(phi.transpose() * p * g);
                m.view_mut((0, nz), (nz, nom)).copy_from(&cross);
                m.view_mut((nz, 0), (nom, nz)).copy_from(&cross.transpose());
                let tail = DMatrix::identity(nom, nom) * theta - g.transpose() * p * g;
                m.view_mut((nz, nz), (nom, nom)).copy_from(&tail);
                m
            }
        };
        (&m + m.transpose()) * 0.5
    }

    /// The independent check of `(P, θ)`: the smallest eigenvalue of (5.70) over the
    /// model vertices, relative to P's largest entry.
    pub fn margin(&self, p: &DMatrix<f64>, theta: f64) -> f64 {
        let scale = p.amax().max(f64::MIN_POSITIVE);
        let (weight, gamma) = (self.stage_weight(), self.gamma());
        self.model
            .vertices()
            .iter()
            .map(|v| {
                self.decrease_matrix((p, theta), (&weight, gamma.as_ref()), &v.a, &v.b)
                    .symmetric_eigenvalues()
                    .min()
                    / scale
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// (5.73): `min θ` subject to (5.72) at every model vertex, P of the given structure;
/// without disturbance (θ plays no part) `min trace(P)`. Checked independently
/// ([`IssData::margin`]) before it is returned.
pub fn iss_matrix(
    data: &IssData,
    structure: IssStructure,
    key: &str,
    tol: &Tol,
) -> Result<IssMatrix, LawError> {
    let (n, s) = (data.n(), data.s());
    let nz = s * n;
    let mut sdp = Sdp::new();
    let p = match structure {
        IssStructure::Full => sdp.symmetric(nz).expr(),
        IssStructure::BlockDiagonal => {
            let p11 = sdp.symmetric(n).expr();
            let pss = sdp.symmetric(nz - n).expr();
            Affine::block(&[
                vec![p11, Affine::zeros(n, nz - n)],
                vec![Affine::zeros(nz - n, n), pss],
            ])
        }
    };
    let gamma = data.gamma();
    let theta = gamma.as_ref().map(|_| sdp.scalar());
    let weight = Affine::constant(data.stage_weight());
    for v in data.model.vertices() {
        let pphi = p.rmul(&data.phi(&v.a, &v.b));
        let lmi = match (&gamma, &theta) {
            (Some(g), Some(t)) => {
                let nom = g.ncols();
                let pg = p.rmul(g);
                Affine::block(&[
                    vec![p.sub(&weight), Affine::zeros(nz, nom), pphi.transpose()],
                    vec![
                        Affine::zeros(nom, nz),
                        t.times(&DMatrix::identity(nom, nom)),
                        pg.transpose(),
                    ],
                    vec![pphi, pg, p.clone()],
                ])
            }
            _ => Affine::block(&[
                vec![p.sub(&weight), pphi.transpose()],
                vec![pphi, p.clone()],
            ]),
        };
        sdp.psd(lmi);
    }
    let fail = |detail: String| LawError::Lyapunov {
        key: key.to_string(),
        detail,
        input: false,
    };
    let objective = theta.clone().unwrap_or_else(|| p.trace());
    let sol = sdp.solve(Sense::Minimize, &objective, tol).map_err(|e| {
        fail(format!(
            "the LMI (5.73) for the ISS cost failed: {e}; every gain K_i must stabilise every \
             model vertex for (5.72) to be feasible"
        ))
    })?;
    let pm = p.value(&sol.x);
    let pm = (&pm + pm.transpose()) * 0.5;
    let theta = theta.map_or(0.0, |t| t.value(&sol.x)[(0, 0)]);
    accept(data, pm, theta, structure, false, key)
}

/// A given P, accepted when it is positive definite (validated) and satisfies (5.70)
/// for some θ: θ is the smallest one, `max_j λ_max(ΓᵀPΓ + ΓᵀPΦ_j A_j⁻¹ Φ_jᵀPΓ)` with
/// `A_j = P - Q_1 - R_1 - Φ_jᵀPΦ_j ≻ 0` (the Schur complement of (5.70)).
pub fn given_iss_matrix(
    data: &IssData,
    p: &DMatrix<f64>,
    key: &str,
) -> Result<IssMatrix, LawError> {
    let refuse = |detail: String| LawError::Lyapunov {
        key: key.to_string(),
        detail,
        input: true,
    };
    let (n, s) = (data.n(), data.s());
    if p.shape() != (s * n, s * n) {
        return Err(refuse(format!(
            "P is {}×{} but z = [x, r_2 … r_s] has {} components for {s} controllers",
            p.nrows(),
            p.ncols(),
            s * n
        )));
    }
    let scale = p.amax().max(f64::MIN_POSITIVE);
    let (weight, gamma) = (data.stage_weight(), data.gamma());
    let mut theta: f64 = 0.0;
    for (j, v) in data.model.vertices().iter().enumerate() {
        let phi = data.phi(&v.a, &v.b);
        let a = p - &weight - phi.transpose() * p * &phi;
        let a = (&a + a.transpose()) * 0.5;
        let smallest = a.symmetric_eigenvalues().min() / scale;
        let Some(chol) = a.clone().cholesky().filter(|_| smallest > ISS_ACCEPT_REL) else {
            return Err(refuse(format!(
                "the given P does not make V = zᵀPz decrease along the augmented dynamics \
                 (5.64): P - Q_1 - R_1 - Φ_jᵀPΦ_j has the smallest eigenvalue {smallest:.3e} \
                 (of P's largest entry) at model vertex {}, and no θ can make (5.70) hold; \
                 give a P that satisfies (5.72), or leave it out to have it computed",
                j + 1
            )));
        };
        if let Some(g) = &gamma {
            let c = phi.transpose() * p * g;
            let m = g.transpose() * p * g + c.transpose() * chol.solve(&c);
            let m = (&m + m.transpose()) * 0.5;
            theta = theta.max(m.symmetric_eigenvalues().max());
        }
    }
    let structure = if p.view((0, n), (n, (s - 1) * n)).amax() == 0.0 {
        IssStructure::BlockDiagonal
    } else {
        IssStructure::Full
    };
    accept(data, p.clone(), theta, structure, true, key)
}

fn accept(
    data: &IssData,
    p: DMatrix<f64>,
    theta: f64,
    structure: IssStructure,
    given: bool,
    key: &str,
) -> Result<IssMatrix, LawError> {
    let margin = data.margin(&p, theta);
    let definite = p.clone().cholesky().is_some();
    if !definite || margin < -ISS_ACCEPT_REL {
        return Err(LawError::Lyapunov {
            key: key.to_string(),
            detail: format!(
                "the ISS cost's P violates (5.70) by {:.3e} (relative){}; a gain may be close \
                 to not stabilising a model vertex",
                -margin,
                if definite {
                    ""
                } else {
                    " and is not positive definite"
                }
            ),
            input: given,
        });
    }
    Ok(IssMatrix {
        p,
        theta,
        structure,
        given,
        margin,
    })
}

impl Rescale for IssMatrix {
    /// P in the new units: a form in z, whose blocks are all states (`S_x P_ij S_x`);
    /// θ and the margin stay figures of the units P was designed in.
    fn rescale(&self, sc: &Scaling) -> Self {
        IssMatrix {
            p: sc.stacked_state_form(&self.p),
            ..self.clone()
        }
    }
}
