//! `LawFile` → `Problem`: every check of law.toml version 1.

use nalgebra::{DMatrix, DVector};

use super::check::{
    bounded, c_identifier, definite, finite, origin_interior, shape, to_matrix, to_vector,
};
use super::error::{dimension, invalid, missing, SpecError};
use super::problem::{
    BoxBounds, CodegenSettings, InnerController, LawKind, LawSettings, ModelVertex, OutOfDomain,
    OuterController, Problem, Real,
};
use super::raw::{
    LawFile, RawCodegen, RawInner, RawLaw, RawMatrixList, RawOuter, RawPlant, RawSet, RawTolerances,
};
use crate::geometry::{Polytope, Tol};
use crate::Error;

/// Largest accepted horizon (`outer.horizon`, `law.horizon`, `law.intermediate_horizon`).
/// Beyond it the sets' complexity, not the file, is the problem.
pub const MAX_HORIZON: usize = 1000;

/// The only law.toml version this icgen reads.
pub const VERSION: i64 = 1;

impl TryFrom<&LawFile> for Problem {
    type Error = Error;

    fn try_from(file: &LawFile) -> Result<Problem, Error> {
        if let Some(v) = file.version {
            check_version(v)?;
        }
        let tol = tolerances(file.tolerances.as_ref())?;
        c_identifier("name", &file.name)?;

        let plant = plant(&file.plant)?;
        let (nx, nu) = (plant.nx, plant.nu);

        // State constraints, with output constraints folded in.
        let (mut x, _) = set(
            "constraints.x",
            &file.constraints.x,
            nx,
            "the state dimension from plant.A",
            "x",
            &tol,
        )?;
        if let Some(ry) = &file.constraints.y {
            let c = plant.c.as_ref().ok_or_else(|| {
                missing(
                    "constraints.y",
                    "output constraints need the output matrix plant.C (y = C x); add C = [[...]] to [plant]",
                )
            })?;
            let (y, _) = set(
                "constraints.y",
                ry,
                c.nrows(),
                "the output dimension: rows of plant.C",
                "y",
                &tol,
            )?;
            let in_x = y.preimage(c, &DVector::zeros(c.nrows()), &tol)?;
            x = x.intersect(&in_x)?;
        }
        bounded("constraints.x", &x, "x", &tol)?;

        let (u, u_box) = set(
            "constraints.u",
            &file.constraints.u,
            nu,
            "the input dimension: columns of plant.B",
            "u",
            &tol,
        )?;
        bounded("constraints.u", &u, "u", &tol)?;

        // Disturbance: D defaults to the identity when only w is given.
        let (d, w) = match (&plant.d, &file.constraints.w) {
            (None, None) => (None, None),
            (Some(_), None) => {
                return Err(missing(
                    "constraints.w",
                    "plant.D is given, so the disturbance set w is required; add w = { lower = [...], upper = [...] } or remove D",
                )
                .into())
            }
            (Some(d), Some(rw)) => {
                let (w, _) = set("constraints.w", rw, d.ncols(), "the disturbance dimension: columns of plant.D", "w", &tol)?;
                (Some(d.clone()), Some(w))
            }
            (None, Some(rw)) => {
                let (w, _) = set(
                    "constraints.w",
                    rw,
                    nx,
                    "the state dimension from plant.A, because plant.D is not given and defaults to the identity",
                    "w",
                    &tol,
                )?;
                (Some(DMatrix::identity(nx, nx)), Some(w))
            }
        };
        if let Some(w) = &w {
            bounded("constraints.w", w, "w", &tol)?;
        }
        let nw = d.as_ref().map_or(0, |d| d.ncols());

        let inner = inner(&file.inner, nx, nu, &tol)?;
        let outer = file.outer.as_ref().map(|o| outer(o, nx, nu)).transpose()?;
        let law = law(&file.law, &inner, outer.as_ref())?;
        let codegen = codegen(file.codegen.as_ref(), &file.name, nu, &u, &tol)?;

        Ok(Problem {
            name: file.name.clone(),
            nx,
            nu,
            nw,
            model: plant.model,
            d,
            c: plant.c,
            x,
            u,
            u_box,
            w,
            inner,
            outer,
            law,
            codegen,
            tol,
        })
    }
}

pub(crate) fn check_version(v: i64) -> Result<(), SpecError> {
    if v == VERSION {
        Ok(())
    } else {
        Err(invalid(
            "version",
            format!(
                "this icgen reads law.toml version {VERSION}, found version {v}; \
                 write version = 1 (or omit it) and use the keys documented for version 1"
            ),
        ))
    }
}

fn tolerances(raw: Option<&RawTolerances>) -> Result<Tol, SpecError> {
    let d = Tol::default();
    let Some(r) = raw else { return Ok(d) };
    let pick = |key: &str, v: Option<f64>, default: f64| -> Result<f64, SpecError> {
        match v {
            None => Ok(default),
            Some(v) => {
                finite(&format!("tolerances.{key}"), v)?;
                Ok(v)
            }
        }
    };
    let tol = Tol::try_new(
        pick("feasibility", r.feasibility, d.feasibility)?,
        pick("redundancy", r.redundancy, d.redundancy)?,
        pick("containment", r.containment, d.containment)?,
        pick("zero_pivot", r.zero_pivot, d.zero_pivot)?,
        pick("solver", r.solver, d.solver)?,
    );
    tol.map_err(|e| invalid("tolerances", e.to_string()))
}

struct Plant {
    nx: usize,
    nu: usize,
    model: Vec<ModelVertex>,
    d: Option<DMatrix<f64>>,
    c: Option<DMatrix<f64>>,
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

fn plant(raw: &RawPlant) -> Result<Plant, SpecError> {
    let a = matrix_list("A", &raw.a)?;
    let b = matrix_list("B", &raw.b)?;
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
    let model: Vec<ModelVertex> = if qa == qb {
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
            "plant.B",
            format!(
                "has {qb} matrices but plant.A has {qa}; give one B (shared by every A), \
                 one A (shared by every B), or equally many of each (paired as (A_j, B_j))"
            ),
        ));
    };
    let d = raw
        .d
        .as_ref()
        .map(|d| {
            let d = to_matrix("plant.D", d)?;
            if d.nrows() != nx {
                return Err(dimension(
                    "plant.D",
                    format!(
                        "has {} rows but {a0_key} is {nx}×{nx}, so D needs {nx} rows",
                        d.nrows()
                    ),
                ));
            }
            Ok(d)
        })
        .transpose()?;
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
    })
}

/// A constraint set in either form, checked for shape, finiteness, `lower < upper` and the
/// origin in its interior. Returns the polytope and, for the box form, its bounds.
fn set(
    key: &str,
    raw: &RawSet,
    dim: usize,
    what: &str,
    var: &str,
    tol: &Tol,
) -> Result<(Polytope, Option<BoxBounds>), Error> {
    let is_box = raw.lower.is_some() || raw.upper.is_some();
    let is_poly = raw.f.is_some() || raw.g.is_some();
    match (is_box, is_poly) {
        (true, true) => Err(invalid(
            key,
            "mixes the box form (lower, upper) and the polytope form (F, g); use one: \
             { lower = [...], upper = [...] } or { F = [[...]], g = [...] }",
        )
        .into()),
        (false, false) => Err(missing(
            key,
            "expected a box { lower = [...], upper = [...] } or a polytope { F = [[...]], g = [...] }",
        )
        .into()),
        (true, false) => {
            let lower = raw.lower.as_ref().ok_or_else(|| {
                missing(format!("{key}.lower"), "the box form needs both lower and upper")
            })?;
            let upper = raw.upper.as_ref().ok_or_else(|| {
                missing(format!("{key}.upper"), "the box form needs both lower and upper")
            })?;
            let lower = to_vector(&format!("{key}.lower"), lower, dim, what)?;
            let upper = to_vector(&format!("{key}.upper"), upper, dim, what)?;
            for i in 0..dim {
                if lower[i] >= upper[i] {
                    return Err(invalid(
                        format!("{key}.lower[{i}]"),
                        format!(
                            "lower bound {} is not below the upper bound {} ({key}.upper[{i}]); a box needs lower < upper",
                            lower[i], upper[i]
                        ),
                    )
                    .into());
                }
            }
            for i in 0..dim {
                if !(lower[i] < 0.0 && upper[i] > 0.0) {
                    return Err(super::error::assumption(
                        key,
                        format!(
                            "the origin must lie in the interior of every constraint set (the book's \
                             standing assumption), so lower[{i}] < 0 < upper[{i}] is needed; found \
                             lower[{i}] = {}, upper[{i}] = {}; shift the set or the operating point",
                            lower[i], upper[i]
                        ),
                    )
                    .into());
                }
            }
            let p = Polytope::from_box(lower.as_slice(), upper.as_slice())?;
            let p = Polytope::try_new(p.a().clone(), p.b().clone(), tol)?;
            origin_interior(key, &p, |i| format!("row {i} of the box"), tol)?;
            Ok((p, Some(BoxBounds { lower, upper })))
        }
        (false, true) => {
            let f = raw.f.as_ref().ok_or_else(|| {
                missing(format!("{key}.F"), "the polytope form needs both F and g ({var} satisfies F·{var} <= g)")
            })?;
            let g = raw.g.as_ref().ok_or_else(|| {
                missing(format!("{key}.g"), "the polytope form needs both F and g ({var} satisfies F·{var} <= g)")
            })?;
            let f = to_matrix(&format!("{key}.F"), f)?;
            if f.ncols() != dim {
                return Err(dimension(
                    format!("{key}.F"),
                    format!("expected {dim} columns ({what}), found {}", f.ncols()),
                )
                .into());
            }
            let g = to_vector(&format!("{key}.g"), g, f.nrows(), &format!("one per row of {key}.F"))?;
            for i in 0..f.nrows() {
                if f.row(i).iter().all(|v| *v == 0.0) {
                    return Err(invalid(
                        format!("{key}.F[{i}]"),
                        "is all zeros, which constrains nothing (or everything); remove the row",
                    )
                    .into());
                }
            }
            // Check the origin on the rows as written, before normalisation drops any row.
            let p = Polytope::try_new(f, g, tol)?;
            origin_interior(key, &p, |i| format!("row {i} ({key}.F[{i}]·{var} <= {key}.g[{i}])"), tol)?;
            Ok((p, None))
        }
    }
}

fn inner(raw: &RawInner, nx: usize, nu: usize, tol: &Tol) -> Result<InnerController, SpecError> {
    match (&raw.gain, &raw.lqr) {
        (Some(_), Some(_)) => Err(invalid(
            "inner",
            "give either gain = [[...]] or lqr = { Q = ..., R = ... }, not both",
        )),
        (None, None) => Err(missing(
            "inner",
            "expected gain = [[...]] (an m×n matrix, u = K x) or lqr = { Q = [[...]], R = [[...]] }",
        )),
        (Some(k), None) => Ok(InnerController::Gain(gain("inner.gain", k, nx, nu)?)),
        (None, Some(lqr)) => {
            let q = to_matrix("inner.lqr.Q", &lqr.q)?;
            if q.nrows() != nx || q.ncols() != nx {
                return Err(dimension(
                    "inner.lqr.Q",
                    format!("is {} but the state has {nx} components (from plant.A), so Q must be {nx}×{nx}", shape(&q)),
                ));
            }
            let r = to_matrix("inner.lqr.R", &lqr.r)?;
            if r.nrows() != nu || r.ncols() != nu {
                return Err(dimension(
                    "inner.lqr.R",
                    format!("is {} but the input has {nu} components (from plant.B), so R must be {nu}×{nu}", shape(&r)),
                ));
            }
            definite("inner.lqr.Q", &q, false, tol)?;
            definite("inner.lqr.R", &r, true, tol)?;
            Ok(InnerController::Lqr { q, r })
        }
    }
}

/// An m×n gain.
fn gain(key: &str, raw: &[Vec<f64>], nx: usize, nu: usize) -> Result<DMatrix<f64>, SpecError> {
    let k = to_matrix(key, &raw.to_vec())?;
    if k.nrows() != nu || k.ncols() != nx {
        return Err(dimension(
            key,
            format!(
                "is {} but u has {nu} component{} (columns of plant.B) and x has {nx} (from plant.A), so the gain must be {nu}×{nx} (u = K x)",
                shape(&k),
                if nu == 1 { "" } else { "s" }
            ),
        ));
    }
    Ok(k)
}

fn horizon(key: &str, v: i64, min: usize, max: usize, why: &str) -> Result<usize, SpecError> {
    if v < min as i64 || v > max as i64 {
        return Err(invalid(
            key,
            format!("expected an integer with {min} <= value <= {max}{why}, found {v}"),
        ));
    }
    Ok(v as usize)
}

fn outer(raw: &RawOuter, nx: usize, nu: usize) -> Result<OuterController, SpecError> {
    match raw.kind.as_str() {
        "vertex" => {
            if raw.gain.is_some() {
                return Err(invalid(
                    "outer.gain",
                    "is only used with kind = \"saturated\"; vertex control takes its values from LPs at the vertices of C_N",
                ));
            }
            let n = raw.horizon.ok_or_else(|| {
                missing(
                    "outer.horizon",
                    "kind = \"vertex\" needs horizon = N (the N of C_N, N >= 1)",
                )
            })?;
            Ok(OuterController::Vertex {
                horizon: horizon("outer.horizon", n, 1, MAX_HORIZON, "")?,
            })
        }
        "saturated" => {
            if raw.horizon.is_some() {
                return Err(invalid(
                    "outer.horizon",
                    "is only used with kind = \"vertex\"; a saturated controller's domain is its invariant set Ω_s",
                ));
            }
            let k = raw.gain.as_ref().ok_or_else(|| {
                missing(
                    "outer.gain",
                    "kind = \"saturated\" needs gain = [[...]] (m×n, u = sat(K_s x))",
                )
            })?;
            Ok(OuterController::Saturated {
                gain: gain("outer.gain", k, nx, nu)?,
            })
        }
        other => Err(invalid(
            "outer.kind",
            format!("expected \"vertex\" or \"saturated\", found \"{other}\""),
        )),
    }
}

fn law(
    raw: &RawLaw,
    inner: &InnerController,
    outer: Option<&OuterController>,
) -> Result<LawSettings, SpecError> {
    let kind_str = raw.kind.as_str();
    let needs_outer = |what: &str| {
        missing(
            "outer",
            format!("law.kind = \"{kind_str}\" needs an [outer] section with {what}"),
        )
    };
    let vertex_horizon = || {
        match outer {
        Some(OuterController::Vertex { horizon }) => Ok(*horizon),
        Some(OuterController::Saturated { .. }) => Err(invalid(
            "outer.kind",
            format!("law.kind = \"{kind_str}\" needs kind = \"vertex\" (with horizon = N), found \"saturated\""),
        )),
        None => Err(needs_outer("kind = \"vertex\" and horizon = N")),
    }
    };
    let kind = match kind_str {
        "vertex" => {
            vertex_horizon()?;
            LawKind::Vertex
        }
        "interpolating-lp" => {
            if outer.is_none() {
                return Err(needs_outer("kind = \"vertex\" (horizon = N) or kind = \"saturated\" (gain)"));
            }
            LawKind::InterpolatingLp
        }
        "interpolating-two-level" => {
            let n = vertex_horizon()?;
            let s = raw.intermediate_horizon.ok_or_else(|| {
                missing(
                    "law.intermediate_horizon",
                    format!("kind = \"interpolating-two-level\" needs intermediate_horizon = s, the index of the intermediate set C_s (1 <= s < outer.horizon = {n})"),
                )
            })?;
            if n < 2 {
                return Err(invalid(
                    "outer.horizon",
                    "two-level interpolation needs outer.horizon >= 2, so that an intermediate set C_s with 1 <= s < N exists",
                ));
            }
            LawKind::InterpolatingTwoLevel {
                intermediate_horizon: horizon(
                    "law.intermediate_horizon",
                    s,
                    1,
                    n - 1,
                    &format!(" (below outer.horizon = {n})"),
                )?,
            }
        }
        "interpolating-qp" => {
            if outer.is_none() {
                return Err(needs_outer("kind = \"saturated\" (the second gain) or kind = \"vertex\""));
            }
            LawKind::InterpolatingQp
        }
        "mpc" => {
            let h = raw.horizon.ok_or_else(|| {
                missing("law.horizon", "kind = \"mpc\" needs horizon = N (the prediction horizon, N >= 1)")
            })?;
            if !matches!(inner, InnerController::Lqr { .. }) {
                return Err(invalid(
                    "inner",
                    "law.kind = \"mpc\" takes its stage cost from inner.lqr (Q, R) and its terminal set from the LQR gain; replace inner.gain by inner.lqr",
                ));
            }
            LawKind::Mpc {
                horizon: horizon("law.horizon", h, 1, MAX_HORIZON, "")?,
            }
        }
        other => {
            return Err(invalid(
                "law.kind",
                format!(
                    "expected one of \"vertex\", \"interpolating-lp\", \"interpolating-two-level\", \"interpolating-qp\", \"mpc\"; found \"{other}\""
                ),
            ))
        }
    };
    if raw.horizon.is_some() && !matches!(kind, LawKind::Mpc { .. }) {
        return Err(invalid(
            "law.horizon",
            "is only used with kind = \"mpc\"; the horizon of C_N is outer.horizon",
        ));
    }
    if raw.intermediate_horizon.is_some() && !matches!(kind, LawKind::InterpolatingTwoLevel { .. })
    {
        return Err(invalid(
            "law.intermediate_horizon",
            "is only used with kind = \"interpolating-two-level\"",
        ));
    }
    Ok(LawSettings {
        kind,
        explicit: raw.explicit.unwrap_or(true),
        merge: raw.merge.unwrap_or(true),
    })
}

fn codegen(
    raw: Option<&RawCodegen>,
    name: &str,
    nu: usize,
    u: &Polytope,
    tol: &Tol,
) -> Result<CodegenSettings, SpecError> {
    let default = RawCodegen {
        prefix: None,
        real: None,
        out_of_domain: None,
        safe_input: None,
        emit_coefficient: None,
    };
    let raw = raw.unwrap_or(&default);
    let prefix = match &raw.prefix {
        Some(p) => {
            c_identifier("codegen.prefix", p)?;
            p.clone()
        }
        None => name.to_string(),
    };
    let real = match raw.real.as_deref() {
        None | Some("double") => Real::Double,
        Some("float") => Real::Float,
        Some(other) => {
            return Err(invalid(
                "codegen.real",
                format!("expected \"double\" or \"float\", found \"{other}\""),
            ))
        }
    };
    let out_of_domain = match raw.out_of_domain.as_deref() {
        None | Some("clamp") => OutOfDomain::Clamp,
        Some("safe") => OutOfDomain::Safe,
        Some(other) => {
            return Err(invalid(
                "codegen.out_of_domain",
                format!("expected \"clamp\" or \"safe\", found \"{other}\""),
            ))
        }
    };
    let safe_input = match &raw.safe_input {
        None => DVector::zeros(nu),
        Some(s) => {
            let s = to_vector(
                "codegen.safe_input",
                s,
                nu,
                "the input dimension: columns of plant.B",
            )?;
            if !u.contains_point(&s, tol) {
                return Err(invalid(
                    "codegen.safe_input",
                    format!(
                        "must lie inside the input set constraints.u, but it violates it by {:.6}; choose an admissible input",
                        u.max_violation(&s)
                    ),
                ));
            }
            s
        }
    };
    Ok(CodegenSettings {
        prefix,
        real,
        out_of_domain,
        safe_input,
        emit_coefficient: raw.emit_coefficient.unwrap_or(false),
    })
}
