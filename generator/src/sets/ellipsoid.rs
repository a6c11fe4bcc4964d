//! Ellipsoidal invariant sets by linear matrix inequalities (Sect. 2.3.3 and 2.4.3).
//!
//! * [`invariant_ellipsoid`]: the largest robustly invariant ellipsoid
//!   `E(P) = {x : xᵀP⁻¹x <= 1}` with a linear gain `K = Y P⁻¹` (2.29), or for a given
//!   gain, and optionally strictly contractive (2.30).
//! * [`saturated_ellipsoid`]: the largest invariant ellipsoid of `u = sat(Kx)` for a
//!   given K, with the auxiliary gain `H = Y P⁻¹` (2.55).
//! * [`saturated_gain`]: the saturated gain K that makes a given `E(P)` contractive
//!   with the largest factor `1 - g`, for a given auxiliary H (2.58).
//!
//! The book assumes symmetric constraints `|F_i x| <= 1`. Here X and U are any polytopes
//! `{F x <= g}` with the origin inside (`g > 0`): a symmetric ellipsoid lies in the
//! half-space `F_i x <= g_i` exactly when `F_i P F_iᵀ <= g_i²`, which is the book's
//! LMI (2.26) with 1 replaced by `g_i²`; the same for the input rows (2.28).
//!
//! **Tie-break.** Maximising trace P often has a whole face of optima (Ex. 2.5: the
//! state bounds pin the diagonal of P at 100 and P_12 may be anywhere in about
//! [-98.9, -20.5]). So that results do not depend on the solver's path, every
//! trace-maximising design is solved in two stages: stage 1 finds the optimal trace
//! `J*`; stage 2 maximises the strictly concave `log det P` subject to the same LMIs
//! and `trace P >= J* (1 - TRACE_TIE_REL)`. The maximiser of a strictly concave
//! function over a convex set is unique, so P is reproducible; `trace` in the results
//! is the stage-1 optimum. Y (and so K or H) is what the interior-point method returns
//! in stage 2 for that P. When stage 2 fails numerically (its feasible set is thin),
//! the verified stage-1 optimum is returned and `tie_break` is `false` in the result.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::geometry::Polytope;
use crate::model::{BoxBounds, ConstrainedSystem, ModelVertex, PolytopicModel};
use crate::opt::sdp::{Affine, MatVar, Sdp, SdpSolution, Sense, SymVar};
use crate::opt::SolverError;
use crate::tol::{CONTRACTION_MARGIN, INVARIANCE_CHECK_REL, LMI_ACCEPT_REL, TRACE_TIE_REL};
use crate::Tol;

use super::SetError;

/// The ellipsoid `E(P) = {x : xᵀ P⁻¹ x <= 1}`, `P` symmetric positive definite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ellipsoid {
    /// The shape matrix P, `nx × nx`, symmetric positive definite (not its inverse).
    pub p: DMatrix<f64>,
}

impl Ellipsoid {
    /// Whether `xᵀ P⁻¹ x <= 1 + tol.feasibility()`.
    pub fn contains(&self, x: &DVector<f64>, tol: &Tol) -> bool {
        match self.p.clone().cholesky() {
            Some(c) => x.dot(&c.solve(x)) <= 1.0 + tol.feasibility(),
            None => false,
        }
    }

    /// Support function `max {dᵀx : x ∈ E(P)} = sqrt(dᵀ P d)`.
    pub fn support(&self, d: &DVector<f64>) -> f64 {
        d.dot(&(&self.p * d)).max(0.0).sqrt()
    }
}

/// An invariant ellipsoid for a linear gain, (2.29) or (2.30).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearEllipsoid {
    /// P of `E(P)`, `nx × nx`: the log-det tie-break maximiser (see the module docs).
    pub p: DMatrix<f64>,
    /// `Y = K P`.
    pub y: DMatrix<f64>,
    /// `K = Y P⁻¹` (the given gain when one was given).
    pub k: DMatrix<f64>,
    /// Optimal trace of P (stage 1).
    pub trace: f64,
    /// Whether the log-det tie-break (stage 2) succeeded; `false` means P is the
    /// stage-1 interior-point optimum (rare; numerical difficulty in stage 2).
    pub tie_break: bool,
}

/// The invariant ellipsoid of a saturated controller `sat(Kx)`, (2.55).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SaturatedEllipsoid {
    /// P of `E(P)`, `nx × nx`: the log-det tie-break maximiser (see the module docs).
    pub p: DMatrix<f64>,
    /// `Y = H P`.
    pub y: DMatrix<f64>,
    /// The auxiliary gain `H = Y P⁻¹`.
    pub h: DMatrix<f64>,
    /// The given gain K.
    pub k: DMatrix<f64>,
    /// Optimal trace of P (stage 1).
    pub trace: f64,
    /// Whether the log-det tie-break (stage 2) succeeded; `false` means P is the
    /// stage-1 interior-point optimum (rare; numerical difficulty in stage 2).
    pub tie_break: bool,
}

/// The contraction-maximising saturated gain (2.58).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SaturatedGain {
    /// The designed gain K of `u = sat(K x)`, `nu × nx`.
    pub k: DMatrix<f64>,
    /// The contraction factor of E(P) is `1 - g`.
    pub g: f64,
}

impl LinearEllipsoid {
    /// The set `E(P)` (a copy of P).
    pub fn ellipsoid(&self) -> Ellipsoid {
        Ellipsoid { p: self.p.clone() }
    }
}

impl SaturatedEllipsoid {
    /// The set `E(P)` (a copy of P).
    pub fn ellipsoid(&self) -> Ellipsoid {
        Ellipsoid { p: self.p.clone() }
    }
}

/// Largest robustly invariant ellipsoid with a linear controller (2.29): maximise
/// trace P subject to (2.25) for every model vertex, E(P) ⊆ X (2.26) and K·E(P) ⊆ U
/// (2.28). With `gain = Some(K)`, K is fixed (`Y = K P`); otherwise it is designed. With
/// `contractive`, the invariance LMIs are strict (2.30), see [`CONTRACTION_MARGIN`].
/// Non-unique optima are resolved as the module docs describe.
pub fn invariant_ellipsoid(
    sys: &ConstrainedSystem,
    gain: Option<&DMatrix<f64>>,
    contractive: bool,
    tol: &Tol,
) -> Result<LinearEllipsoid, SetError> {
    let rate = if contractive {
        1.0 - CONTRACTION_MARGIN
    } else {
        1.0
    };
    weighted_invariant_ellipsoid(sys, gain, rate, None, tol)
}

/// [`invariant_ellipsoid`] with a contraction rate and a trace weight: maximise
/// `Σ_i w_i P_ii` (`weight = None`: trace P) subject to `A_c E(P) ⊆ rate · E(P)` for
/// every closed-loop vertex (`rate = 1`: (2.25)/(2.29); `rate < 1`: the strict (2.30)
/// with that margin), E(P) ⊆ X and K·E(P) ⊆ U. `trace` in the result is the optimal
/// weighted trace. `0 < rate <= 1` and positive weights are the caller's to check.
pub fn weighted_invariant_ellipsoid(
    sys: &ConstrainedSystem,
    gain: Option<&DMatrix<f64>>,
    rate: f64,
    weight: Option<&DVector<f64>>,
    tol: &Tol,
) -> Result<LinearEllipsoid, SetError> {
    let contractive = rate < 1.0;
    let context = if contractive { "(2.30)" } else { "(2.29)" };
    let (model, x, u) = (sys.model().vertices(), sys.x(), sys.u());
    let (n, m) = (sys.nx(), sys.nu());
    check_dim(x, n, "X", context)?;
    check_dim(u, m, "U", context)?;
    if let Some(k) = gain {
        check_gain(k, n, m, "K", context)?;
    }
    let lmis = LinearLmis::build(model, x, u, gain, 1.0 - rate, n, m);
    let (sol, trace, tie_break) = max_trace_then_log_det(
        &lmis.sdp,
        &lmis.p,
        weight,
        tol,
        context,
        format!(
            "{context}: no P ≻ 0{} satisfies the invariance LMIs for the {} model vertices \
             together with E(P) ⊆ X and K·E(P) ⊆ U; is every vertex stabilisable{}?",
            if gain.is_some() { "" } else { " and Y" },
            model.len(),
            if gain.is_some() {
                " by the given K"
            } else {
                ""
            },
        ),
    )?;
    let p = lmis.p.value(&sol);
    let y = lmis.y.value(&sol);
    let k = match gain {
        Some(k) => k.clone(),
        None => right_divide(&y, &p, context)?,
    };
    let loops: Vec<DMatrix<f64>> = model.iter().map(|v| &v.a + &v.b * &k).collect();
    certify_invariance(&p, &loops, context)?;
    certify_inside(&p, &DMatrix::identity(n, n), x, "X", context)?;
    certify_inside(&p, &k, u, "U (through K)", context)?;
    Ok(LinearEllipsoid {
        p,
        y,
        k,
        trace,
        tie_break,
    })
}

/// Smallest margin of the constraints of [`invariant_ellipsoid`] at `(P, Y)` (the
/// smallest eigenvalue over all its LMIs): non-negative, up to rounding, exactly when
/// `(P, Y)` is feasible. With a given gain, `y` must be `K P`. For checking published
/// solutions.
pub fn invariant_ellipsoid_margin(
    sys: &ConstrainedSystem,
    gain: Option<&DMatrix<f64>>,
    contractive: bool,
    p: &DMatrix<f64>,
    y: &DMatrix<f64>,
) -> f64 {
    let rate = if contractive {
        1.0 - CONTRACTION_MARGIN
    } else {
        1.0
    };
    invariant_ellipsoid_rate_margin(sys, gain, rate, p, y)
}

/// [`invariant_ellipsoid_margin`] for the LMIs of [`weighted_invariant_ellipsoid`] with
/// contraction rate `rate`.
pub fn invariant_ellipsoid_rate_margin(
    sys: &ConstrainedSystem,
    gain: Option<&DMatrix<f64>>,
    rate: f64,
    p: &DMatrix<f64>,
    y: &DMatrix<f64>,
) -> f64 {
    let n = p.nrows();
    let m = y.nrows();
    let (model, x, u) = (sys.model().vertices(), sys.x(), sys.u());
    let lmis = LinearLmis::build(model, x, u, gain, 1.0 - rate, n, m);
    let mut v = DVector::zeros(lmis.sdp.n_vars());
    lmis.p.assign(p, &mut v);
    if gain.is_none() {
        lmis.y_var
            .expect("bug in icgen: Y is a variable")
            .assign(y, &mut v);
    }
    lmis.sdp.margin(&v)
}

/// Largest invariant ellipsoid of `u = sat(Kx)` for a given K (2.55): maximise trace P
/// subject to (2.54) for every model vertex and each of the 2^m saturation patterns
/// `E_j`, E(P) ⊆ X and H·E(P) ⊆ U with `H = Y P⁻¹`. U must be a box (the saturation
/// bounds). Non-unique optima are resolved as the module docs describe.
pub fn saturated_ellipsoid(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    tol: &Tol,
) -> Result<SaturatedEllipsoid, SetError> {
    weighted_saturated_ellipsoid(sys, k, None, tol)
}

/// [`saturated_ellipsoid`] maximising the weighted trace `Σ_i w_i P_ii` (`weight =
/// None`: trace P); `trace` in the result is the optimal weighted trace.
pub fn weighted_saturated_ellipsoid(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    weight: Option<&DVector<f64>>,
    tol: &Tol,
) -> Result<SaturatedEllipsoid, SetError> {
    let context = "(2.55)";
    let (model, x) = (sys.model().vertices(), sys.x());
    let (n, m) = (sys.nx(), sys.nu());
    check_dim(x, n, "X", context)?;
    check_gain(k, n, m, "K", context)?;
    let u_poly = box_polytope(sys.u_box(), m, context)?;
    let lmis = SaturatedLmis::build(model, x, &u_poly, k, n, m);
    let (sol, trace, tie_break) = max_trace_then_log_det(
        &lmis.sdp,
        &lmis.p,
        weight,
        tol,
        context,
        format!(
            "{context}: no P ≻ 0 and Y = H P satisfy (2.54) for the {} model vertices and \
             the {} saturation patterns of K together with E(P) ⊆ X and H·E(P) ⊆ U",
            model.len(),
            1usize << m
        ),
    )?;
    let p = lmis.p.value(&sol);
    let y = lmis.y.value(&sol);
    let h = right_divide(&y, &p, context)?;
    let mut loops = Vec::new();
    for v in model {
        for mask in 0..(1usize << m) {
            let (e, e_minus) = saturation_pattern(mask, m);
            loops.push(&v.a + &v.b * (&e * k + &e_minus * &h));
        }
    }
    certify_invariance(&p, &loops, context)?;
    certify_inside(&p, &DMatrix::identity(n, n), x, "X", context)?;
    certify_inside(&p, &h, &u_poly, "U (through H)", context)?;
    Ok(SaturatedEllipsoid {
        p,
        y,
        h,
        k: k.clone(),
        trace,
        tie_break,
    })
}

/// A given ellipsoid E(P) for `u = sat(Kx)` (the book's printed P, or the user's): the
/// auxiliary gain `H = Y P⁻¹` of (2.54) that makes E(P) contract the most, by
/// maximising t subject to `[(1-t)P, A_c P; (A_c P)ᵀ, (1-t)P] ⪰ 0` for every model
/// vertex and saturation pattern (`A_c P = A P + B E_j K P + B E_j⁻ Y`) and
/// `H·E(P) ⊆ U`. E(P) ⊆ X is checked directly. Refused when no H makes E(P) invariant
/// (`t < -LMI_ACCEPT_REL`), naming `key`; the result's `trace` is trace P and
/// `tie_break` is `false` (nothing was maximised over P). Returns the ellipsoid and t.
pub fn given_saturated_ellipsoid(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    p: &DMatrix<f64>,
    key: &str,
    tol: &Tol,
) -> Result<(SaturatedEllipsoid, f64), SetError> {
    let context = "(2.55)";
    let (model, x) = (sys.model().vertices(), sys.x());
    let (n, m) = (sys.nx(), sys.nu());
    check_dim(x, n, "X", context)?;
    check_gain(k, n, m, "K", context)?;
    let p = given_shape(p, n, key)?;
    let u_poly = box_polytope(sys.u_box(), m, context)?;
    check_given_inside(&p, &DMatrix::identity(n, n), x, "X", key)?;
    let mut sdp = Sdp::new();
    let y_var = sdp.matrix(m, n);
    let t = sdp.matrix(1, 1);
    let ye = y_var.expr();
    let shrunk = Affine::constant(p.clone()).sub(&t.expr().times(&p));
    for v in model {
        for mask in 0..(1usize << m) {
            let (e, e_minus) = saturation_pattern(mask, m);
            let acl_p =
                Affine::constant(&(&v.a + &v.b * &e * k) * &p).add(&ye.lmul(&(&v.b * &e_minus)));
            sdp.psd(Affine::block(&[
                vec![shrunk.clone(), acl_p.clone()],
                vec![acl_p.transpose(), shrunk.clone()],
            ]));
        }
    }
    containment_lmis(&mut sdp, &Affine::constant(p.clone()), &ye, &u_poly);
    sdp.accept_reduced_accuracy(true);
    let refused = |why: String| SetError::GivenEllipsoid {
        key: key.into(),
        detail: format!(
            "E(P) is not invariant for u = sat(K x) with any auxiliary gain H (2.54): \
                 {why}; give a smaller or differently shaped P, or leave the key out so \
                 that icgen designs P by (2.55)"
        ),
    };
    let sol = sdp
        .solve(Sense::Maximize, &t.expr(), tol)
        .map_err(|e| match e {
            SolverError::Infeasible => refused("no H keeps H·E(P) inside U".into()),
            source => SetError::Solver {
                context: format!("{context} for the given {key}"),
                source,
            },
        })?;
    verify(
        &sdp,
        &sol,
        context,
        "maximising the contraction of the given P",
    )?;
    let margin = sol.objective;
    if margin.is_nan() || margin < -LMI_ACCEPT_REL {
        return Err(refused(format!(
            "the best H still lets E(P) grow by a factor 1 + {:.3e}",
            -margin
        )));
    }
    let y = y_var.value(&sol.x);
    let h = right_divide(&y, &p, context)?;
    let mut loops = Vec::new();
    for v in model {
        for mask in 0..(1usize << m) {
            let (e, e_minus) = saturation_pattern(mask, m);
            loops.push(&v.a + &v.b * (&e * k + &e_minus * &h));
        }
    }
    certify_invariance(&p, &loops, context)?;
    certify_inside(&p, &h, &u_poly, "U (through H)", context)?;
    Ok((
        SaturatedEllipsoid {
            trace: p.trace(),
            p,
            y,
            h,
            k: k.clone(),
            tie_break: false,
        },
        margin,
    ))
}

/// A given ellipsoid E(P) for `u = K x`: checked to be robustly invariant (2.25),
/// inside X (2.26) and mapped into U by K (2.28), to [`INVARIANCE_CHECK_REL`]. Refused
/// naming `key` otherwise. The result's `trace` is trace P, `tie_break` is `false`.
pub fn given_invariant_ellipsoid(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    p: &DMatrix<f64>,
    key: &str,
) -> Result<LinearEllipsoid, SetError> {
    let context = "(2.29)";
    let (model, x, u) = (sys.model().vertices(), sys.x(), sys.u());
    let (n, m) = (sys.nx(), sys.nu());
    check_dim(x, n, "X", context)?;
    check_dim(u, m, "U", context)?;
    check_gain(k, n, m, "K", context)?;
    let p = given_shape(p, n, key)?;
    check_given_inside(&p, &DMatrix::identity(n, n), x, "X", key)?;
    check_given_inside(&p, k, u, "U (through K)", key)?;
    let loops: Vec<DMatrix<f64>> = model.iter().map(|v| &v.a + &v.b * k).collect();
    given_invariance(&p, &loops, key, "u = K x", "(2.25)")?;
    Ok(LinearEllipsoid {
        trace: p.trace(),
        y: k * &p,
        k: k.clone(),
        p,
        tie_break: false,
    })
}

/// A given ellipsoid E(P) with a given auxiliary gain H for `u = sat(Kx)`: checked to
/// satisfy (2.54) (invariance for every model vertex and saturation pattern, to
/// [`INVARIANCE_CHECK_REL`]), E(P) ⊆ X and H·E(P) ⊆ U (U a box). Refused naming `key`
/// otherwise. The result's `trace` is trace P, `tie_break` is `false`.
pub fn given_saturated_pair(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    p: &DMatrix<f64>,
    h: &DMatrix<f64>,
    key: &str,
) -> Result<SaturatedEllipsoid, SetError> {
    let context = "(2.55)";
    let (model, x) = (sys.model().vertices(), sys.x());
    let (n, m) = (sys.nx(), sys.nu());
    check_dim(x, n, "X", context)?;
    check_gain(k, n, m, "K", context)?;
    check_gain(h, n, m, "H", context)?;
    let p = given_shape(p, n, key)?;
    let u_poly = box_polytope(sys.u_box(), m, context)?;
    check_given_inside(&p, &DMatrix::identity(n, n), x, "X", key)?;
    check_given_inside(&p, h, &u_poly, "U (through H)", key)?;
    given_invariance(
        &p,
        &saturated_loops(model, k, h),
        key,
        "u = sat(K x) with the given auxiliary gain H",
        "(2.54)",
    )?;
    Ok(SaturatedEllipsoid {
        trace: p.trace(),
        y: h * &p,
        h: h.clone(),
        k: k.clone(),
        p,
        tie_break: false,
    })
}

/// A given P is invariant for every closed loop in `loops`, to
/// [`INVARIANCE_CHECK_REL`]; refused naming `key` with the worst factor otherwise.
fn given_invariance(
    p: &DMatrix<f64>,
    loops: &[DMatrix<f64>],
    key: &str,
    controller: &str,
    equation: &str,
) -> Result<(), SetError> {
    let worst = loops
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let f = contraction_factor(p, std::slice::from_ref(a)).unwrap_or(f64::NAN);
            (i, if f.is_nan() { f64::INFINITY } else { f })
        })
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match worst {
        Some((i, f)) if f > 1.0 + INVARIANCE_CHECK_REL => Err(given(
            key,
            format!(
                "E(P) is not invariant for {controller} {equation}: closed-loop vertex {i} \
                 maps E(P) into {f:.6}·E(P), more than 1 + {INVARIANCE_CHECK_REL:e} (a P \
                 rounded from an optimum on the boundary of the LMIs can miss by its \
                 rounding); give another P, or leave P out so that icgen designs it"
            ),
        )),
        _ => Ok(()),
    }
}

/// The closed loops `A_i + B_i (E_j K + E_j⁻ H)` of `u = sat(Kx)` with the auxiliary
/// gain H, over the model vertices i and the 2^m saturation patterns j.
pub fn saturated_loops(
    model: &[ModelVertex],
    k: &DMatrix<f64>,
    h: &DMatrix<f64>,
) -> Vec<DMatrix<f64>> {
    let m = k.nrows();
    let mut loops = Vec::new();
    for v in model {
        for mask in 0..(1usize << m) {
            let (e, e_minus) = saturation_pattern(mask, m);
            loops.push(&v.a + &v.b * (&e * k + &e_minus * h));
        }
    }
    loops
}

/// The factor by which the worst closed loop maps E(P) into itself,
/// `max_i ‖L⁻¹ A_c,i L‖₂` with `P = L Lᵀ` (`A_c E(P) ⊆ factor · E(P)`; at most 1:
/// invariant, below 1: contractive). `None` when P is not positive definite.
pub fn contraction_factor(p: &DMatrix<f64>, loops: &[DMatrix<f64>]) -> Option<f64> {
    let l = p.clone().cholesky()?.l();
    let l_inv = l.clone().try_inverse()?;
    Some(
        loops
            .iter()
            .map(|a_c| (&l_inv * a_c * &l).singular_values().max())
            .fold(0.0, f64::max),
    )
}

/// A given P checked for its shape and for being symmetric positive definite;
/// returned symmetrised.
fn given_shape(p: &DMatrix<f64>, n: usize, key: &str) -> Result<DMatrix<f64>, SetError> {
    if p.shape() != (n, n) {
        return Err(given(
            key,
            format!("P is {}×{}, expected {n}×{n}", p.nrows(), p.ncols()),
        ));
    }
    if p.iter().any(|v| !v.is_finite()) {
        return Err(given(key, "P has a non-finite entry".into()));
    }
    let asym = (p - p.transpose()).abs().max();
    if asym > 1e-9 * p.abs().max().max(1.0) {
        return Err(given(
            key,
            format!("P is not symmetric (entries differ by {asym:e})"),
        ));
    }
    let p = (p + p.transpose()) * 0.5;
    if p.clone().cholesky().is_none() {
        return Err(given(key, "P is not positive definite".into()));
    }
    Ok(p)
}

/// `map · E(P) ⊆ set` for a given P, refused naming `key` (see [`certify_inside`]).
fn check_given_inside(
    p: &DMatrix<f64>,
    map: &DMatrix<f64>,
    set: &Polytope,
    name: &str,
    key: &str,
) -> Result<(), SetError> {
    certify_inside(p, map, set, name, key).map_err(|e| match e {
        SetError::Solver {
            source: SolverError::Numerical { status },
            ..
        } => given(key, format!("E(P) is not admissible: {status}")),
        e => e,
    })
}

/// The error of a given P, naming its key.
fn given(key: &str, detail: String) -> SetError {
    SetError::GivenEllipsoid {
        key: key.into(),
        detail,
    }
}

/// Smallest margin of the constraints of [`saturated_ellipsoid`] at `(P, Y)`.
pub fn saturated_ellipsoid_margin(
    sys: &ConstrainedSystem,
    k: &DMatrix<f64>,
    p: &DMatrix<f64>,
    y: &DMatrix<f64>,
) -> Result<f64, SetError> {
    let (n, m) = (p.nrows(), k.nrows());
    let (model, x) = (sys.model().vertices(), sys.x());
    let u_poly = box_polytope(sys.u_box(), m, "(2.55)")?;
    let lmis = SaturatedLmis::build(model, x, &u_poly, k, n, m);
    let mut v = DVector::zeros(lmis.sdp.n_vars());
    lmis.p.assign(p, &mut v);
    lmis.y_var.assign(y, &mut v);
    Ok(lmis.sdp.margin(&v))
}

/// Saturated gain that makes a given invariant ellipsoid E(P) contractive with the
/// largest factor `1 - g` (2.58): maximise g over (g, K) subject to (2.57),
/// `[(1-g)P⁻¹, A_ijᵀ; A_ij, P] ⪰ 0` with `A_ij = A_i + B_i(E_j K + (I - E_j) H)`, for
/// every model vertex and every saturation pattern `E_j ≠ 0`. H is the auxiliary gain
/// of the first stage (from (2.29) or (2.55)).
pub fn saturated_gain(
    model: &PolytopicModel,
    p: &DMatrix<f64>,
    h: &DMatrix<f64>,
    tol: &Tol,
) -> Result<SaturatedGain, SetError> {
    let context = "(2.58)";
    let (n, m) = (model.nx(), model.nu());
    let model = model.vertices();
    let (mut sdp, g, kv) = gain_lmis(model, p, h, n, m, context)?;
    sdp.accept_reduced_accuracy(true);
    let sol = sdp
        .solve(Sense::Maximize, &g.expr(), tol)
        .map_err(|e| match e {
            SolverError::Infeasible => SetError::NoInvariantEllipsoid(format!(
                "{context}: no saturated gain keeps E(P) invariant for the {} model vertices",
                model.len()
            )),
            source => SetError::Solver {
                context: context.into(),
                source,
            },
        })?;
    verify(&sdp, &sol, context, "maximising g")?;
    Ok(SaturatedGain {
        k: kv.value(&sol.x),
        g: sol.objective,
    })
}

/// Smallest margin of the constraints (2.57) at a given gain K and factor g (the
/// smallest eigenvalue over its LMIs): non-negative exactly when `sat(Kx)` contracts
/// E(P) by `1 - g`. For checking published solutions.
pub fn saturated_gain_margin(
    model: &PolytopicModel,
    p: &DMatrix<f64>,
    h: &DMatrix<f64>,
    k: &DMatrix<f64>,
    g: f64,
) -> Result<f64, SetError> {
    let context = "(2.58)";
    let (n, m) = (model.nx(), model.nu());
    let model = model.vertices();
    check_gain(k, n, m, "K", context)?;
    let (sdp, g_var, kv) = gain_lmis(model, p, h, n, m, context)?;
    let mut v = DVector::zeros(sdp.n_vars());
    kv.assign(k, &mut v);
    g_var.assign(&DMatrix::from_element(1, 1, g), &mut v);
    Ok(sdp.margin(&v))
}

/// The LMIs (2.57) in the variables g (1×1) and K (m×n).
fn gain_lmis(
    model: &[ModelVertex],
    p: &DMatrix<f64>,
    h: &DMatrix<f64>,
    n: usize,
    m: usize,
    context: &str,
) -> Result<(Sdp, MatVar, MatVar), SetError> {
    check_gain(h, n, m, "H", context)?;
    if p.shape() != (n, n) {
        return Err(bad(
            context,
            format!("P is {}×{}, expected {n}×{n}", p.nrows(), p.ncols()),
        ));
    }
    let p_sym = (p + p.transpose()) * 0.5;
    let p_inv = p_sym
        .clone()
        .cholesky()
        .ok_or_else(|| bad(context, "P is not positive definite".into()))?
        .inverse();
    let p_inv = (&p_inv + p_inv.transpose()) * 0.5;
    let mut sdp = Sdp::new();
    let g = sdp.matrix(1, 1);
    let kv = sdp.matrix(m, n);
    let k_expr = kv.expr();
    // (1 - g) P⁻¹.
    let lhs = Affine::constant(p_inv.clone()).sub(&g.expr().times(&p_inv));
    let p_c = Affine::constant(p_sym);
    for v in model {
        for mask in 1..(1usize << m) {
            let (e, e_minus) = saturation_pattern(mask, m);
            // A_i + B_i (E_j K + E_j⁻ H).
            let a_c = Affine::constant(&v.a + &v.b * &e_minus * h).add(&k_expr.lmul(&(&v.b * &e)));
            sdp.psd(Affine::block(&[
                vec![lhs.clone(), a_c.transpose()],
                vec![a_c, p_c.clone()],
            ]));
        }
    }
    Ok((sdp, g, kv))
}

/// The LMIs of (2.29)/(2.30) in the variables P (and Y unless the gain is given).
struct LinearLmis {
    sdp: Sdp,
    p: SymVar,
    y_var: Option<MatVar>,
    /// `Y` as an expression (`K P` for a given gain).
    y: Affine,
}

impl LinearLmis {
    fn build(
        model: &[ModelVertex],
        x: &Polytope,
        u: &Polytope,
        gain: Option<&DMatrix<f64>>,
        margin: f64,
        n: usize,
        m: usize,
    ) -> Self {
        let mut sdp = Sdp::new();
        let p = sdp.symmetric(n);
        let pe = p.expr();
        let (y_var, ye) = match gain {
            Some(k) => (None, pe.lmul(k)),
            None => {
                let y = sdp.matrix(m, n);
                (Some(y), y.expr())
            }
        };
        for v in model {
            // (2.25): [P, A P + B Y; (A P + B Y)ᵀ, P] ⪰ 0.
            let ap_by = pe.lmul(&v.a).add(&ye.lmul(&v.b));
            invariance_lmi(&mut sdp, &pe, ap_by, margin);
        }
        containment_lmis(&mut sdp, &pe, &pe, x); // (2.26)
        containment_lmis(&mut sdp, &pe, &ye, u); // (2.28)
        LinearLmis {
            sdp,
            p,
            y_var,
            y: ye,
        }
    }
}

/// The LMIs of (2.55) in the variables P and Y = H P.
struct SaturatedLmis {
    sdp: Sdp,
    p: SymVar,
    y_var: MatVar,
    y: Affine,
}

impl SaturatedLmis {
    fn build(
        model: &[ModelVertex],
        x: &Polytope,
        u: &Polytope,
        k: &DMatrix<f64>,
        n: usize,
        m: usize,
    ) -> Self {
        let mut sdp = Sdp::new();
        let p = sdp.symmetric(n);
        let y_var = sdp.matrix(m, n);
        let pe = p.expr();
        let ye = y_var.expr();
        for v in model {
            for mask in 0..(1usize << m) {
                let (e, e_minus) = saturation_pattern(mask, m);
                // (2.54): A P + B E_j K P + B E_j⁻ Y.
                let acl_p = pe
                    .lmul(&(&v.a + &v.b * &e * k))
                    .add(&ye.lmul(&(&v.b * &e_minus)));
                invariance_lmi(&mut sdp, &pe, acl_p, 0.0);
            }
        }
        containment_lmis(&mut sdp, &pe, &pe, x);
        containment_lmis(&mut sdp, &pe, &ye, u);
        SaturatedLmis {
            sdp,
            p,
            y_var,
            y: ye,
        }
    }
}

/// `[P, M; Mᵀ, P] ⪰ margin · diag(P, P)` with `M = A_c P`: `A_c E(P) ⊆ (1 - margin) E(P)`.
fn invariance_lmi(sdp: &mut Sdp, p: &Affine, acl_p: Affine, margin: f64) {
    let pm = p.scale(1.0 - margin);
    sdp.psd(Affine::block(&[
        vec![pm.clone(), acl_p.clone()],
        vec![acl_p.transpose(), pm],
    ]));
}

/// For every row `F_i z <= g_i` of `set` (in the space of `rows_of`, which is `Z P` for
/// some Z): `[g_i², F_i Z P; (F_i Z P)ᵀ, P] ⪰ 0`, i.e. `F_i Z P Zᵀ F_iᵀ <= g_i²`
/// ((2.26) with Z = I, (2.28) with Z = K).
fn containment_lmis(sdp: &mut Sdp, p: &Affine, rows_of: &Affine, set: &Polytope) {
    for (f, g) in set.rows() {
        let f_row = DMatrix::from_row_slice(1, f.len(), f.as_slice());
        let fz = rows_of.lmul(&f_row);
        sdp.psd(Affine::block(&[
            vec![Affine::scalar(g * g), fz.clone()],
            vec![fz.transpose(), p.clone()],
        ]));
    }
}

/// Stage 1: maximise trace P (or `Σ_i w_i P_ii` with `weight`); stage 2: maximise
/// log det P with that objective within `TRACE_TIE_REL` of its optimum. Returns the stage-2 point (the stage-1 point if
/// stage 2 fails numerically), the stage-1 trace and whether stage 2 succeeded.
fn max_trace_then_log_det(
    sdp: &Sdp,
    p: &SymVar,
    weight: Option<&DVector<f64>>,
    tol: &Tol,
    context: &str,
    infeasible: String,
) -> Result<(DVector<f64>, f64, bool), SetError> {
    let map = |stage: &'static str| {
        let infeasible = infeasible.clone();
        move |e: SolverError| match e {
            SolverError::Infeasible => SetError::NoInvariantEllipsoid(infeasible),
            source => SetError::Solver {
                context: format!("{context} ({stage})"),
                source,
            },
        }
    };
    let trace = match weight {
        Some(w) => p.expr().lmul(&DMatrix::from_diagonal(w)).trace(),
        None => p.expr().trace(),
    };
    let mut stage1 = sdp.clone();
    stage1.accept_reduced_accuracy(true);
    let s1 = stage1
        .solve(Sense::Maximize, &trace, tol)
        .map_err(map("maximising trace P"))?;
    verify(&stage1, &s1, context, "maximising trace P")?;
    let j = s1.objective;
    if j.is_nan() || j <= tol.zero_pivot() {
        return Err(SetError::NoInvariantEllipsoid(infeasible));
    }
    let mut tie = stage1.clone();
    tie.leq(&Affine::scalar(j * (1.0 - TRACE_TIE_REL)), &trace);
    // The stage-1 point is feasible for stage 2, so a stage-2 failure is numerical
    // (the trace slack leaves a thin feasible set); fall back to the stage-1 point,
    // which is a verified optimum, and say so in the result.
    let s2 = tie
        .maximize_with_log_det(&Affine::scalar(0.0), p, tol)
        .map_err(map("log det tie-break"))
        .and_then(|s2| verify(&tie, &s2, context, "log det tie-break").map(|()| s2));
    Ok(match s2 {
        Ok(s2) => (s2.x, j, true),
        Err(_) => (s1.x, j, false),
    })
}

/// Accepts a reduced-accuracy answer only when its LMIs hold to [`LMI_ACCEPT_REL`].
fn verify(sdp: &Sdp, sol: &SdpSolution, context: &str, stage: &str) -> Result<(), SetError> {
    if !sol.reduced_accuracy {
        return Ok(());
    }
    let margin = sdp.relative_margin(&sol.x);
    if margin >= -LMI_ACCEPT_REL {
        Ok(())
    } else {
        Err(SetError::Solver {
            context: format!("{context} ({stage})"),
            source: SolverError::Numerical {
                status: format!(
                    "AlmostSolved with an LMI violated by {:e} (relative)",
                    -margin
                ),
            },
        })
    }
}

/// `E_j` (diagonal 0/1 with the bits of `mask`) and `E_j⁻ = I - E_j`.
fn saturation_pattern(mask: usize, m: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let e = DMatrix::from_fn(m, m, |i, j| {
        if i == j && (mask >> i) & 1 == 1 {
            1.0
        } else {
            0.0
        }
    });
    let e_minus = DMatrix::identity(m, m) - &e;
    (e, e_minus)
}

/// Checks `‖L⁻¹ A_c L‖₂ <= 1 + INVARIANCE_CHECK_REL` for every closed loop (see
/// [`INVARIANCE_CHECK_REL`]). A P that is numerically singular means that only a flat
/// ellipsoid is invariant, which is reported as "no invariant ellipsoid".
fn certify_invariance(
    p: &DMatrix<f64>,
    loops: &[DMatrix<f64>],
    context: &str,
) -> Result<(), SetError> {
    let flat = || {
        SetError::NoInvariantEllipsoid(format!(
            "{context}: the largest invariant ellipsoid is flat (P is singular); \
             no full-dimensional ellipsoid is robustly invariant for these model vertices"
        ))
    };
    let l = p.clone().cholesky().ok_or_else(flat)?.l();
    let l_inv = l.clone().try_inverse().ok_or_else(flat)?;
    for (i, a_c) in loops.iter().enumerate() {
        let norm = (&l_inv * a_c * &l).singular_values().max();
        if norm.is_nan() || norm > 1.0 + INVARIANCE_CHECK_REL {
            let eig = p.symmetric_eigenvalues();
            return Err(SetError::NoInvariantEllipsoid(format!(
                "{context}: the solver's best ellipsoid is not invariant for closed-loop \
                 vertex {i} (‖P^(-1/2) A_c P^(1/2)‖ = {norm:.6}, eigenvalues of P from \
                 {:.3e} to {:.3e}); a nearly flat P means that no full-dimensional \
                 ellipsoid is invariant",
                eig.min(),
                eig.max()
            )));
        }
    }
    Ok(())
}

/// Checks `map · E(P) ⊆ set` by support functions, `sqrt(f map P mapᵀ fᵀ) <= g` for
/// every row `f z <= g`, to the relative tolerance [`INVARIANCE_CHECK_REL`].
fn certify_inside(
    p: &DMatrix<f64>,
    map: &DMatrix<f64>,
    set: &Polytope,
    name: &str,
    context: &str,
) -> Result<(), SetError> {
    let e = Ellipsoid { p: p.clone() };
    for (i, (f, g)) in set.rows().into_iter().enumerate() {
        let h = e.support(&(map.transpose() * &f));
        if h.is_nan() || h > g * (1.0 + INVARIANCE_CHECK_REL) {
            return Err(SetError::Solver {
                context: context.into(),
                source: SolverError::Numerical {
                    status: format!("the ellipsoid leaves {name}: row {i} has support {h} > {g}"),
                },
            });
        }
    }
    Ok(())
}

/// `Y P⁻¹` for symmetric positive definite P.
fn right_divide(
    y: &DMatrix<f64>,
    p: &DMatrix<f64>,
    context: &str,
) -> Result<DMatrix<f64>, SetError> {
    let c = p.clone().cholesky().ok_or_else(|| {
        SetError::NoInvariantEllipsoid(format!(
            "{context}: the optimal P is not positive definite (the ellipsoid is flat)"
        ))
    })?;
    Ok(c.solve(&y.transpose()).transpose())
}

fn box_polytope(u: Option<&BoxBounds>, m: usize, context: &str) -> Result<Polytope, SetError> {
    let u = u.ok_or_else(|| {
        bad(
            context,
            "U must be a box (constraints.u = { lower, upper }): the saturation bounds".into(),
        )
    })?;
    if u.lower.len() != m || u.upper.len() != m {
        return Err(bad(
            context,
            format!("U has {} bounds, expected {m}", u.lower.len()),
        ));
    }
    Polytope::from_box(u.lower.as_slice(), u.upper.as_slice())
        .map_err(|e| bad(context, format!("U: {e}")))
}

fn check_dim(set: &Polytope, d: usize, name: &str, context: &str) -> Result<(), SetError> {
    if set.dim() != d {
        return Err(bad(
            context,
            format!("{name} has dimension {}, expected {d}", set.dim()),
        ));
    }
    if let Some((_, g)) = set.rows().into_iter().find(|(_, g)| *g <= 0.0) {
        return Err(bad(
            context,
            format!("{name} must contain the origin in its interior (a row has bound {g})"),
        ));
    }
    Ok(())
}

fn check_gain(
    k: &DMatrix<f64>,
    n: usize,
    m: usize,
    name: &str,
    context: &str,
) -> Result<(), SetError> {
    if k.shape() != (m, n) {
        return Err(bad(
            context,
            format!("{name} is {}×{}, expected {m}×{n}", k.nrows(), k.ncols()),
        ));
    }
    Ok(())
}

fn bad(context: &str, detail: String) -> SetError {
    SetError::BadInput {
        context: context.into(),
        detail,
    }
}
