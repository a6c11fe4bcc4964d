//! `[plant]`: the polytopic model, its vertex pairing, D and C; or the input–output
//! model of `[[plant.io]]` and its realisation.

use nalgebra::DMatrix;

use super::check::{shape, to_matrix};
use super::error::{dimension, invalid, missing, SpecError};
use super::raw::{RawCoefficients, RawMatrixList, RawPlant};
use crate::model::{
    discretise, spectral_radius, Discretisation, IoCoefficients, IoModel, ModelVertex, Realisation,
    RealisationKind, Sampling, MAX_SCALED_SPECTRAL_RADIUS,
};

pub(crate) struct Plant {
    pub nx: usize,
    pub nu: usize,
    pub model: Vec<ModelVertex>,
    pub d: Option<DMatrix<f64>>,
    pub c: Option<DMatrix<f64>>,
    /// The realisation, for an input–output plant.
    pub realisation: Option<Realisation>,
    /// What was sampled, for a continuous-time plant.
    pub sampling: Option<Sampling>,
}

/// The matrices of `plant.A` or `plant.B` with their key paths.
fn matrix_list(name: &str, raw: &RawMatrixList) -> Result<Vec<(String, DMatrix<f64>)>, SpecError> {
    let list: Vec<(String, &Vec<Vec<f64>>)> = match raw {
        RawMatrixList::One(m) => vec![(format!("plant.{name}"), m)],
        RawMatrixList::Many(ms) => ms
            .iter()
            .enumerate()
            .map(|(j, m)| (format!("plant.{name}[{j}]"), m))
            .collect(),
    };
    if list.is_empty() {
        return Err(dimension(
            format!("plant.{name}"),
            "expected at least one matrix (one per vertex of the polytopic model), found an empty list",
        ));
    }
    list.into_iter()
        .map(|(key, m)| to_matrix(&key, m).map(|m| (key, m)))
        .collect()
}

/// The plant of `[plant]`; `has_w` says whether `constraints.w` is given (an
/// input–output model's disturbance matrix defaults to the identity then).
pub(crate) fn plant(raw: &RawPlant, has_w: bool) -> Result<Plant, SpecError> {
    if !raw.io.is_empty() {
        return io_plant(raw, has_w);
    }
    if let Some(r) = &raw.realisation {
        return Err(invalid(
            "plant.realisation",
            format!(
                "= \"{}\" realises an input-output model, but [plant] has none; add [[plant.io]] tables with E and N, or remove realisation",
                super::error::quoted(r)
            ),
        ));
    }
    let continuous = raw.a_c.is_some()
        || raw.b_c.is_some()
        || raw.d_c.is_some()
        || raw.sample_time.is_some()
        || raw.discretisation.is_some();
    let (an, bn, dn) = if continuous {
        ("A_c", "B_c", "D_c")
    } else {
        ("A", "B", "D")
    };
    if continuous {
        for (key, given) in [
            ("plant.A", raw.a.is_some()),
            ("plant.B", raw.b.is_some()),
            ("plant.D", raw.d.is_some()),
        ] {
            if given {
                return Err(invalid(
                    key,
                    "cannot be given with a continuous-time plant (A_c, B_c, D_c, sample_time); give either the discrete-time A, B, D or the continuous-time A_c, B_c, D_c with sample_time",
                ));
            }
        }
    }
    let (raw_a, raw_b) = if continuous {
        (&raw.a_c, &raw.b_c)
    } else {
        (&raw.a, &raw.b)
    };
    let (a, b) = match (raw_a, raw_b) {
        (Some(a), Some(b)) => (matrix_list(an, a)?, matrix_list(bn, b)?),
        (None, _) if continuous => {
            return Err(missing(
                "plant.A_c",
                "a continuous-time plant needs A_c and B_c (and sample_time)",
            ))
        }
        (None, _) => {
            return Err(missing(
                "plant.A",
                "[plant] needs the state-space matrices A and B, or an input-output model as [[plant.io]] tables (E, N)",
            ))
        }
        (Some(_), None) => {
            return Err(missing(
                format!("plant.{bn}"),
                format!("[plant] gives {an} but not {bn}; add {bn} = [[...]] (n×m)"),
            ))
        }
    };
    let (a0_key, a0) = &a[0];
    let nx = a0.nrows();
    if a0.ncols() != nx {
        return Err(dimension(
            a0_key,
            format!("is {} but a state matrix must be square (n×n)", shape(a0)),
        ));
    }
    for (key, aj) in &a[1..] {
        if aj.nrows() != nx || aj.ncols() != nx {
            return Err(dimension(
                key,
                format!(
                    "is {} but {a0_key} is {nx}×{nx}; every model vertex needs the same state dimension",
                    shape(aj)
                ),
            ));
        }
    }
    let (b0_key, b0) = &b[0];
    let nu = b0.ncols();
    for (key, bj) in &b {
        if bj.nrows() != nx {
            return Err(dimension(
                key,
                format!(
                    "has {} rows but {a0_key} is {nx}×{nx}, so B needs {nx} rows",
                    bj.nrows()
                ),
            ));
        }
        if bj.ncols() != nu {
            return Err(dimension(
                key,
                format!(
                    "has {} columns but {b0_key} has {nu}; every model vertex needs the same number of inputs",
                    bj.ncols()
                ),
            ));
        }
    }
    let (qa, qb) = (a.len(), b.len());
    let product = match raw.vertices.as_deref() {
        None | Some("paired") => false,
        Some("product") => true,
        Some(other) => {
            return Err(invalid(
                "plant.vertices",
                format!(
                    "expected \"paired\" (A_j with B_j, or one matrix shared) or \"product\" \
                     (Theorem 2.1: every A_i with every B_j), found \"{other}\""
                ),
            ))
        }
    };
    let model: Vec<ModelVertex> = if product {
        // Theorem 2.1: x+ = Σ α_i A_i x + Σ β_j B_j u = Σ_i Σ_j α_i β_j (A_i x + B_j u).
        a.iter()
            .flat_map(|(_, a)| {
                b.iter().map(move |(_, b)| ModelVertex {
                    a: a.clone(),
                    b: b.clone(),
                })
            })
            .collect()
    } else if qa == qb {
        a.iter()
            .zip(&b)
            .map(|((_, a), (_, b))| ModelVertex {
                a: a.clone(),
                b: b.clone(),
            })
            .collect()
    } else if qb == 1 {
        a.iter()
            .map(|(_, a)| ModelVertex {
                a: a.clone(),
                b: b[0].1.clone(),
            })
            .collect()
    } else if qa == 1 {
        b.iter()
            .map(|(_, b)| ModelVertex {
                a: a[0].1.clone(),
                b: b.clone(),
            })
            .collect()
    } else {
        return Err(dimension(
            format!("plant.{bn}"),
            format!(
                "has {qb} matrices but plant.{an} has {qa}; give one {bn} (shared by every {an}), \
                 one {an} (shared by every {bn}), or equally many of each (paired as vertices); or \
                 vertices = \"product\" when A and B vary independently (Theorem 2.1)"
            ),
        ));
    };
    let d_key = format!("plant.{dn}");
    let d = if continuous { &raw.d_c } else { &raw.d }
        .as_ref()
        .map(|d| {
            let d = to_matrix(&d_key, d)?;
            if d.nrows() != nx {
                return Err(dimension(
                    &d_key,
                    format!(
                        "has {} rows but {a0_key} is {nx}×{nx}, so {dn} needs {nx} rows",
                        d.nrows()
                    ),
                ));
            }
            Ok(d)
        })
        .transpose()?;
    let (model, d, sampling) = if continuous {
        sample(raw, model, d, has_w)?
    } else {
        (model, d, None)
    };
    let c = raw
        .c
        .as_ref()
        .map(|c| {
            let c = to_matrix("plant.C", c)?;
            if c.ncols() != nx {
                return Err(dimension(
                    "plant.C",
                    format!(
                        "has {} columns but {a0_key} is {nx}×{nx}, so C (y = C x) needs {nx} columns",
                        c.ncols()
                    ),
                ));
            }
            Ok(c)
        })
        .transpose()?;
    Ok(Plant {
        nx,
        nu,
        model,
        d,
        c,
        realisation: None,
        sampling,
    })
}

/// `[plant] sample_time`, `discretisation`: the discrete-time model of a continuous-time
/// plant, vertex by vertex, and what was sampled. `has_w`: D_c defaults to the identity
/// when `constraints.w` is given, as D does.
#[allow(clippy::type_complexity)]
fn sample(
    raw: &RawPlant,
    continuous: Vec<ModelVertex>,
    d_c: Option<DMatrix<f64>>,
    has_w: bool,
) -> Result<(Vec<ModelVertex>, Option<DMatrix<f64>>, Option<Sampling>), SpecError> {
    let t = raw.sample_time.ok_or_else(|| {
        missing(
            "plant.sample_time",
            "a continuous-time plant (A_c, B_c) needs the sampling period: add sample_time = T (in the time unit of A_c)",
        )
    })?;
    if !(t.is_finite() && t > 0.0) {
        return Err(invalid(
            "plant.sample_time",
            format!("= {t}, but the sampling period must be a finite number > 0"),
        ));
    }
    let method = match raw.discretisation.as_deref() {
        None | Some("zoh") => Discretisation::ZeroOrderHold,
        Some("euler") => Discretisation::ForwardEuler,
        Some(other) => {
            return Err(invalid(
                "plant.discretisation",
                format!(
                    "= \"{}\" is not a discretisation; use \"zoh\" (zero-order hold, exact) or \"euler\" (forward Euler, I + T A_c)",
                    super::error::quoted(other)
                ),
            ))
        }
    };
    let n = continuous[0].a.nrows();
    let d_c = d_c.or_else(|| has_w.then(|| DMatrix::identity(n, n)));
    let mut model = Vec::with_capacity(continuous.len());
    let mut ds: Vec<DMatrix<f64>> = Vec::new();
    for (j, v) in continuous.iter().enumerate() {
        let mut inputs = vec![&v.b];
        if let Some(d) = &d_c {
            inputs.push(d);
        }
        let rate = spectral_radius(&v.a) * t;
        if rate.is_nan() || rate > MAX_SCALED_SPECTRAL_RADIUS {
            return Err(invalid(
                "plant.sample_time",
                format!(
                    "times the fastest mode of model vertex {j} (T·ρ(A_c) = {rate:.3e}) exceeds {MAX_SCALED_SPECTRAL_RADIUS}: the sampled model would overflow or lose every digit; use a shorter sample time"
                ),
            ));
        }
        let (a, mut bs) = discretise(method, &v.a, &inputs, t);
        if a.iter().chain(bs.iter().flatten()).any(|x| !x.is_finite()) {
            return Err(invalid(
                "plant.sample_time",
                format!(
                    "= {t} makes the sampled model of vertex {j} overflow (a non-finite entry); use a shorter sample time or rescale the model"
                ),
            ));
        }
        if d_c.is_some() {
            ds.push(bs.pop().expect("the disturbance block"));
        }
        model.push(ModelVertex {
            a,
            b: bs.pop().expect("the input block"),
        });
    }
    // The model has one D: under zero-order hold each vertex has its own.
    let d = match ds.split_first() {
        None => None,
        Some((first, rest)) => {
            let scale = first.amax().max(f64::MIN_POSITIVE);
            if rest.iter().any(|d| (d - first).amax() > 1e-12 * scale) {
                return Err(invalid(
                    "plant.discretisation",
                    "is zero-order hold, under which each model vertex has its own disturbance matrix ∫e^{A_c τ}dτ·D_c, but the model holds one D; use discretisation = \"euler\" (D = T·D_c), or the discrete-time A, B, D",
                ));
            }
            Some(first.clone())
        }
    };
    Ok((
        model,
        d,
        Some(Sampling {
            method,
            sample_time: t,
            continuous,
            d_c,
        }),
    ))
}

/// The coefficient matrices of `key` (`plant.io[j].E`), numbers read as 1×1 matrices.
fn coefficients(key: &str, raw: &RawCoefficients) -> Result<Vec<DMatrix<f64>>, SpecError> {
    match raw {
        RawCoefficients::Numbers(v) => v
            .iter()
            .enumerate()
            .map(|(i, &x)| to_matrix(&format!("{key}[{i}]"), &vec![vec![x]]))
            .collect(),
        RawCoefficients::Matrices(ms) => ms
            .iter()
            .enumerate()
            .map(|(i, m)| to_matrix(&format!("{key}[{i}]"), m))
            .collect(),
    }
}

/// `[[plant.io]]`: the coefficient sets, checked against the first one, and the
/// realisation of `plant.realisation`.
fn io_plant(raw: &RawPlant, has_w: bool) -> Result<Plant, SpecError> {
    for (key, given) in [
        ("plant.A", raw.a.is_some()),
        ("plant.B", raw.b.is_some()),
        ("plant.C", raw.c.is_some()),
        ("plant.A_c", raw.a_c.is_some()),
        ("plant.B_c", raw.b_c.is_some()),
        ("plant.D_c", raw.d_c.is_some()),
        ("plant.sample_time", raw.sample_time.is_some()),
        ("plant.discretisation", raw.discretisation.is_some()),
        ("plant.vertices", raw.vertices.is_some()),
    ] {
        if given {
            return Err(invalid(
                key,
                "cannot be given with [[plant.io]]: an input-output model is discrete-time, and icgen builds the realisation's A, B and C from E and N; remove it (or the [[plant.io]] tables)",
            ));
        }
    }
    let mut sets = Vec::new();
    let (mut p, mut m, mut s) = (0, 0, 0);
    for (j, io) in raw.io.iter().enumerate() {
        let e_key = format!("plant.io[{j}].E");
        let n_key = format!("plant.io[{j}].N");
        let mut e = coefficients(&e_key, &io.e)?;
        let mut n = coefficients(&n_key, &io.n)?;
        if e.is_empty() || n.is_empty() {
            let key = if e.is_empty() { e_key } else { n_key };
            return Err(dimension(
                key,
                "is empty; the model needs at least one output coefficient E_1 and one input coefficient N_1 (write 0 for a coefficient that is zero)",
            ));
        }
        if j == 0 {
            p = e[0].nrows();
            m = n[0].ncols();
            s = e.len().max(n.len());
        }
        for (i, ei) in e.iter().enumerate() {
            if ei.shape() != (p, p) {
                return Err(dimension(
                    format!("{e_key}[{i}]"),
                    format!(
                        "is {} but E_i must be p×p with p = {p} outputs (from plant.io[0].E[0])",
                        shape(ei)
                    ),
                ));
            }
        }
        for (i, ni) in n.iter().enumerate() {
            if ni.shape() != (p, m) {
                return Err(dimension(
                    format!("{n_key}[{i}]"),
                    format!(
                        "is {} but N_i must be p×m = {p}×{m} (outputs from plant.io[0].E[0], inputs from plant.io[0].N[0])",
                        shape(ni)
                    ),
                ));
            }
        }
        if j > 0 && e.len().max(n.len()) != s {
            return Err(dimension(
                format!("plant.io[{j}]"),
                format!(
                    "has order {} but plant.io[0] has order {s}; every coefficient set needs the same number of coefficients (pad with zeros)",
                    e.len().max(n.len())
                ),
            ));
        }
        // (6.1) with r ≠ s: the missing coefficients are zero.
        e.resize(s, DMatrix::zeros(p, p));
        n.resize(s, DMatrix::zeros(p, m));
        sets.push(IoCoefficients { e, n });
    }
    let d_y = match &raw.d {
        Some(d) => {
            let d = to_matrix("plant.D", d)?;
            if d.nrows() != p {
                return Err(dimension(
                    "plant.D",
                    format!(
                        "has {} rows but the input-output model has {p} output(s), so D (the matrix of w(k) in the model equation) needs {p} row(s)",
                        d.nrows()
                    ),
                ));
            }
            Some(d)
        }
        None if has_w => Some(DMatrix::identity(p, p)),
        None => None,
    };
    let q = sets.len();
    let io = IoModel::try_new(sets, d_y).map_err(|e| invalid("plant.io", e.0))?;
    let kind = match raw.realisation.as_deref() {
        None if q == 1 => RealisationKind::Nominal,
        None | Some("robust") => RealisationKind::Robust,
        Some("nominal") => RealisationKind::Nominal,
        Some(other) => {
            return Err(invalid(
                "plant.realisation",
                format!(
                    "= \"{}\" is not a realisation; use \"nominal\" ((6.4)-(6.6), known coefficients) or \"robust\" ((6.12)-(6.14))",
                    super::error::quoted(other)
                ),
            ))
        }
    };
    let realisation = match kind {
        RealisationKind::Robust => Realisation::robust(&io),
        RealisationKind::Nominal => Realisation::nominal(&io).map_err(|_| {
            invalid(
                "plant.realisation",
                format!(
                    "= \"nominal\" builds the state from known coefficients, but [[plant.io]] gives {q} coefficient sets (an uncertain model); use realisation = \"robust\""
                ),
            )
        })?,
    };
    Ok(Plant {
        nx: realisation.nx(),
        nu: m,
        model: realisation.vertices.clone(),
        d: realisation.d.clone(),
        c: Some(realisation.c.clone()),
        realisation: Some(realisation),
        sampling: None,
    })
}
