//! `LawFile` → `Problem`: every check of law.toml version 1.

use nalgebra::{DMatrix, DVector};

use super::check::{bounded, c_identifier, finite, to_vector};
use super::controllers::{ellipsoid_settings, inner, iss, law, outer, qp_controllers};
use super::error::{invalid, missing, numerical, SpecError};
use super::operating_point::{deviation_set, operating_point, OperatingPoint};
use super::plant::plant;
use super::problem::{
    CodegenSettings, InnerController, LawKind, OutOfDomain, OuterController, Problem, QpController,
    Real,
};
use super::raw::{LawFile, RawCodegen, RawConstraints, RawTolerances};
use super::sets::set;
use crate::geometry::{GeometryError, Polytope};
use crate::model::{
    ConstrainedSystem, Disturbance, ModelError, PolytopicModel, Realisation, Scaling,
};
use crate::tol::TolBuilder;
use crate::Tol;

/// Largest accepted horizon (`outer.horizon`, `law.horizon`, `law.intermediate_horizon`).
/// Beyond it the sets' complexity, not the file, is the problem.
pub const MAX_HORIZON: usize = 1000;

/// The only law.toml version this icgen reads.
pub const VERSION: i64 = 1;

impl TryFrom<&LawFile> for Problem {
    type Error = SpecError;

    fn try_from(file: &LawFile) -> Result<Problem, SpecError> {
        if let Some(v) = file.version {
            check_version(v)?;
        }
        let tol = tolerances(file.tolerances.as_ref())?;
        c_identifier("name", &file.name)?;

        let plant = plant(&file.plant, file.constraints.w.is_some())?;
        let (nx, nu) = (plant.nx, plant.nu);
        let operating_point = file
            .operating_point
            .as_ref()
            .map(|raw| operating_point(raw, nx, nu, &plant.model, plant.realisation.is_some()))
            .transpose()?;
        // From here on the constraints are deviations from the operating point.
        let constraints = match &operating_point {
            Some(op) => deviation_constraints(&file.constraints, op, plant.c.as_ref())?,
            None => file.constraints.clone(),
        };

        let (u, u_box) = set(
            "constraints.u",
            &constraints.u,
            nu,
            if plant.realisation.is_some() {
                "the input dimension: columns of plant.io.N"
            } else {
                "the input dimension: columns of plant.B"
            },
            "u",
            &tol,
        )?;
        let u_extent = bounded("constraints.u", &u, "u", &tol)?;

        let x = match &plant.realisation {
            Some(r) => realised_state_constraints(r, file, &u, &tol)?,
            None => state_constraints(&constraints, nx, plant.c.as_ref(), &tol)?,
        };
        let x_extent = bounded("constraints.x", &x, "x", &tol)?;

        // Disturbance: D defaults to the identity when only w is given.
        let (d, w) = match (&plant.d, &file.constraints.w) {
            (None, None) => (None, None),
            (Some(_), None) => {
                return Err(missing(
                    "constraints.w",
                    "plant.D is given, so the disturbance set w is required; add w = { lower = [...], upper = [...] } or remove D",
                ))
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
        let w_extent = match &w {
            Some(w) => bounded("constraints.w", w, "w", &tol)?,
            None => DVector::zeros(0),
        };
        let scaling = Scaling::from_extents(&x_extent, &u_extent, &w_extent);
        let mut notes = Vec::new();
        let x = merge_parallel_rows(
            "X (the rows of constraints.x, then those of constraints.y)",
            &x,
            &scaling.state_set(&x),
            |p| scaling.inverse().state_set(p),
            &mut notes,
            &tol,
        )
        .map_err(numerical("constraints.x"))?;
        let u = if u_box.is_some() {
            u
        } else {
            merge_parallel_rows(
                "U (the rows of constraints.u)",
                &u,
                &scaling.input_set(&u),
                |p| scaling.inverse().input_set(p),
                &mut notes,
                &tol,
            )
            .map_err(numerical("constraints.u"))?
        };
        let disturbance = match (d, w) {
            (Some(d), Some(w)) => Some(Disturbance::try_new(d, w).map_err(internal)?),
            _ => None,
        };
        let realisation = plant.realisation;
        let sampling = plant.sampling;
        let model = PolytopicModel::try_new(plant.model, disturbance, plant.c).map_err(internal)?;
        let system = ConstrainedSystem::try_new(model, x, u, u_box).map_err(internal)?;

        let inner = inner(&file.inner, nx, nu, &tol)?;
        let outer = file.outer.as_ref().map(|o| outer(o, nx, nu)).transpose()?;
        let mut controllers = qp_controllers(&file.controller, nx, nu, &tol)?;
        let law = law(&file.law, &inner, outer.as_ref(), controllers.len())?;
        // A saturated [outer] of a QP interpolation is its controller 2 (the form of the
        // files written before [[controller]] existed).
        let legacy_outer = law.kind == LawKind::InterpolatingQp
            && matches!(outer, Some(OuterController::Saturated { .. }));
        let outer = match outer {
            Some(OuterController::Saturated {
                gain,
                max_iterations,
            }) if law.kind == LawKind::InterpolatingQp => {
                if max_iterations.is_some() {
                    return Err(invalid(
                        "outer.max_iterations",
                        "is not used by law.kind = \"interpolating-qp\": its saturated controller's set is Ω_s^H of Procedure 2.5",
                    ));
                }
                controllers.push(QpController {
                    gain: InnerController::Gain(gain),
                    saturated: true,
                    auxiliary_gain: None,
                    weight_q: DMatrix::identity(nx, nx),
                    weight_r: DMatrix::identity(nu, nu),
                    lyapunov: None,
                });
                None
            }
            o => o,
        };
        if let Some(i) = controllers.iter().position(|c| c.saturated) {
            if system.u_box().is_none() {
                let key = if legacy_outer {
                    "outer.kind".to_string()
                } else {
                    format!("controller[{}].saturated", i + 1)
                };
                return Err(invalid(
                    &key,
                    "a saturated controller saturates each input channel, so it needs U as a box (constraints.u = { lower = [...], upper = [...] })",
                ));
            }
        }
        let ellipsoids = ellipsoid_settings(law.kind, &file.inner, &file.controller, nx, &tol)?;
        if law.kind == LawKind::InterpolatingEllipsoids {
            if system.model().disturbance().is_some() {
                return Err(invalid(
                    "plant.D",
                    "law.kind = \"interpolating-ellipsoids\" is designed for plants without \
                     additive disturbance (Sect. 4.7, 5.6: invariant ellipsoids of \
                     x+ = A(k)x + B(k)u); remove plant.D and constraints.w, or use an \
                     interpolating law over polytopes",
                ));
            }
            if let Some(i) = ellipsoids.iter().position(|e| e.saturated) {
                if system.u_box().is_none() {
                    let key = match i {
                        0 => "inner.saturated".to_string(),
                        i => format!("controller[{i}].saturated"),
                    };
                    return Err(invalid(
                        &key,
                        "a saturated controller saturates each input channel, so it needs U as a box (constraints.u = { lower = [...], upper = [...] })",
                    ));
                }
            }
        }
        let iss = match (&file.law.iss, law.kind) {
            (None, _) => None,
            (Some(raw), LawKind::InterpolatingQp) => {
                Some(iss(raw, &file.controller, &controllers, nx, nu, &tol)?)
            }
            (Some(_), _) => {
                return Err(invalid(
                    "law.iss",
                    "is only used with law.kind = \"interpolating-qp\" (the ISS cost of \
                     Sect. 5.5); remove it",
                ))
            }
        };
        let ny = match (&realisation, system.model().output()) {
            (Some(r), _) => r.c.nrows(),
            (None, Some(c)) => c.nrows(),
            (None, None) => 0,
        };
        let signals =
            super::signals::signals(file.signals.as_ref(), nx, nu, ny, realisation.is_none())?;
        let codegen = codegen(
            file.codegen.as_ref(),
            &file.name,
            nu,
            system.u(),
            operating_point.as_ref(),
            &tol,
        )?;
        if codegen.emit_coefficient && matches!(law.kind, LawKind::Mpc { .. }) {
            return Err(invalid(
                "codegen.emit_coefficient",
                "is true, but MPC has no interpolation coefficient c*; use an interpolating \
                 law or set codegen.emit_coefficient = false",
            ));
        }
        if codegen.emit_coefficient && law.kind == LawKind::InterpolatingEllipsoids {
            return Err(invalid(
                "codegen.emit_coefficient",
                "is true, but the interpolation over ellipsoids has no single interpolation \
                 coefficient c* (its Lyapunov function is λ_2 + … + λ_s); set \
                 codegen.emit_coefficient = false",
            ));
        }
        if codegen.emit_coefficient && law.kind == LawKind::InterpolatingQp {
            return Err(invalid(
                "codegen.emit_coefficient",
                "is true, but interpolating control via QP has no interpolation coefficient c* \
                 (its Lyapunov function V_1 is quadratic); set codegen.emit_coefficient = false",
            ));
        }
        if codegen.emit_coefficient && law.kind == LawKind::Vertex {
            return Err(invalid(
                "codegen.emit_coefficient",
                "is true, but vertex control has no interpolation coefficient c*; use an \
                 interpolating law (law.kind = \"interpolating-lp\" or \
                 \"interpolating-two-level\") or set codegen.emit_coefficient = false",
            ));
        }

        let ellipsoid_designs = super::designs::ellipsoid_designs(&file.ellipsoid, &system, &tol)?;

        Ok(Problem {
            name: file.name.clone(),
            system,
            realisation,
            sampling,
            scaling,
            inner,
            outer,
            controllers,
            signals,
            iss,
            ellipsoids,
            ellipsoid_designs,
            operating_point,
            law,
            codegen,
            tol,
            notes,
        })
    }
}

/// `[constraints]` in deviations from the operating point: X, U and Y shifted (Y by
/// y_eq = C x_eq), W as written.
fn deviation_constraints(
    raw: &RawConstraints,
    op: &OperatingPoint,
    c: Option<&DMatrix<f64>>,
) -> Result<RawConstraints, SpecError> {
    let shift =
        |key: &str, set: &Option<super::raw::RawSet>, point: &DVector<f64>, point_key: &str| {
            set.as_ref()
                .map(|s| deviation_set(key, s, point, point_key))
                .transpose()
        };
    let y = match (c, &raw.y) {
        (Some(c), Some(_)) if c.ncols() == op.x.len() => {
            shift("constraints.y", &raw.y, &(c * &op.x), "C·operating_point.x")?
        }
        _ => raw.y.clone(),
    };
    Ok(RawConstraints {
        x: shift("constraints.x", &raw.x, &op.x, "operating_point.x")?,
        u: deviation_set("constraints.u", &raw.u, &op.u, "operating_point.u")?,
        w: raw.w.clone(),
        y,
    })
}

/// X of a state-space plant: `constraints.x` with the output constraints
/// `F_y C x <= g_y` of `constraints.y` folded in.
fn state_constraints(
    constraints: &RawConstraints,
    nx: usize,
    c: Option<&DMatrix<f64>>,
    tol: &Tol,
) -> Result<Polytope, SpecError> {
    let rx = constraints.x.as_ref().ok_or_else(|| {
        missing(
            "constraints.x",
            "a state-space plant needs the state constraint set; add x = { lower = [...], upper = [...] }",
        )
    })?;
    let (mut x, _) = set(
        "constraints.x",
        rx,
        nx,
        "the state dimension from plant.A",
        "x",
        tol,
    )?;
    if let Some(ry) = &constraints.y {
        let c = c.ok_or_else(|| {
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
            tol,
        )?;
        x = y
            .preimage(c, &DVector::zeros(c.nrows()), tol)
            .and_then(|in_x| x.intersect(&in_x))
            .map_err(numerical("constraints.y"))?;
    }
    Ok(x)
}

/// X of an input–output plant: computed from Y and U by the realisation ((6.10), or
/// `Y^s × U^(s−1)`), never given.
fn realised_state_constraints(
    r: &Realisation,
    file: &LawFile,
    u: &Polytope,
    tol: &Tol,
) -> Result<Polytope, SpecError> {
    if file.constraints.x.is_some() {
        return Err(invalid(
            "constraints.x",
            "cannot be given with [[plant.io]]: the realisation's state constraints follow from constraints.y and constraints.u ((6.10) of the book); remove x",
        ));
    }
    let ry = file.constraints.y.as_ref().ok_or_else(|| {
        missing(
            "constraints.y",
            "an input-output plant needs the output constraint set Y; add y = { lower = [...], upper = [...] }",
        )
    })?;
    let (y, _) = set(
        "constraints.y",
        ry,
        r.io.ny(),
        "the output dimension: rows of plant.io.E",
        "y",
        tol,
    )?;
    bounded("constraints.y", &y, "y", tol)?;
    let x = r
        .state_constraints(&y, u, tol)
        .map_err(numerical("plant.io"))?;
    // Judged in units of X's own extent: a state measured in µm is not flat.
    let extent = bounded("plant.io", &x, "x", tol)?;
    let flat = extent.iter().any(|e| e.is_nan() || *e <= 0.0)
        || !x
            .in_units(&extent)
            .is_full_dimensional(tol)
            .map_err(numerical("plant.io"))?;
    if flat {
        return Err(invalid(
            "plant.io",
            format!(
                "the {} realisation's state constraints (6.10) are flat: a part of its state can only take values in a lower-dimensional set (singular E_i and N_i), so the realisation is not minimal; use realisation = \"robust\", or a model of lower order",
                r.kind.as_str()
            ),
        ));
    }
    Ok(x)
}

/// `set` (in user units) with its nearly parallel rows merged
/// ([`Polytope::merge_parallel_rows`], judged on `normalised`, the same set in normalised
/// units, and mapped back by `to_user`); a note per merged group.
fn merge_parallel_rows(
    what: &str,
    set: &Polytope,
    normalised: &Polytope,
    to_user: impl Fn(&Polytope) -> Polytope,
    notes: &mut Vec<String>,
    tol: &Tol,
) -> Result<Polytope, GeometryError> {
    let (merged, groups) = normalised.merge_parallel_rows(tol)?;
    if groups.is_empty() {
        return Ok(set.clone());
    }
    for g in &groups {
        let rows: Vec<String> = g.rows.iter().map(|i| i.to_string()).collect();
        notes.push(format!(
            "rows {} of {what} are parallel to within {:.1e}: they are replaced by one row, \
             which moves the constraint inwards by {:.1e} of the set's size; the law is built \
             for this {set_name}, a subset of the given one (write the constraint once to avoid this)",
            rows.join(", "),
            g.normal_gap,
            g.tightening,
            set_name = &what[..1],
        ));
    }
    Ok(to_user(&merged))
}

/// A model that validation accepted but that does not fit together: a bug in icgen.
fn internal(e: ModelError) -> SpecError {
    invalid("plant", format!("bug in icgen: validation accepted an {e}"))
}

/// The prefix names every public symbol of the emitted code (`<prefix>_eval`) and, in
/// upper case, its macros and include guard (`<PREFIX>_NX`): lower case, so that two
/// prefixes never differ only in case (their macros would collide), not `icgen…`, which
/// the kernels' and templates' internal names use before the emitted C gives them the
/// law's prefix, and without `_icgen`: those internal names become `<prefix>_icgen_…`
/// (`<PREFIX>_ICGEN_…`), so a prefix `q_icgen` would name its public symbols like the
/// internal ones of a law with prefix `q` in the same program.
fn check_prefix(key: &str, prefix: &str) -> Result<(), SpecError> {
    let used_as = if key == "name" {
        " (name is the prefix of the emitted code when codegen.prefix is not given)"
    } else {
        ""
    };
    if prefix.chars().any(|c| c.is_ascii_uppercase()) {
        return Err(invalid(
            key,
            format!(
                "must be lower case{used_as}: its upper-case form names the emitted macros and \
                 the include guard, so prefixes differing only in case would collide; write \
                 \"{}\" (or set codegen.prefix)",
                prefix.to_ascii_lowercase()
            ),
        ));
    }
    if prefix.starts_with("icgen") {
        return Err(invalid(
            key,
            format!(
                "must not start with \"icgen\"{used_as}: the emitted C's internal names \
                 do (before they get the law's prefix); choose another prefix (e.g. \
                 \"law_{prefix}\")"
            ),
        ));
    }
    if prefix.contains("_icgen") {
        return Err(invalid(
            key,
            format!(
                "must not contain \"_icgen\"{used_as}: the emitted C's internal names are \
                 <prefix>_icgen_…, so this prefix's public names could be another law's \
                 internal ones in the same program; choose another prefix (e.g. \"{}\")",
                prefix.replace("_icgen", "_law")
            ),
        ));
    }
    Ok(())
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
    let Some(r) = raw else {
        return Ok(Tol::default());
    };
    let mut builder = Tol::builder();
    type Setter = fn(TolBuilder, f64) -> TolBuilder;
    let fields: [(&str, Option<f64>, Setter); 7] = [
        ("feasibility", r.feasibility, TolBuilder::feasibility),
        ("redundancy", r.redundancy, TolBuilder::redundancy),
        ("containment", r.containment, TolBuilder::containment),
        ("zero_pivot", r.zero_pivot, TolBuilder::zero_pivot),
        ("solver", r.solver, TolBuilder::solver),
        ("sdp", r.sdp, TolBuilder::sdp),
        ("law_identity", r.law_identity, TolBuilder::law_identity),
    ];
    for (key, value, set) in fields {
        if let Some(v) = value {
            finite(&format!("tolerances.{key}"), v)?;
            builder = set(builder, v);
        }
    }
    builder
        .build()
        .map_err(|e| invalid(format!("tolerances.{}", e.field), e.message))
}

fn codegen(
    raw: Option<&RawCodegen>,
    name: &str,
    nu: usize,
    u: &Polytope,
    operating_point: Option<&OperatingPoint>,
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
    let (key, prefix) = match &raw.prefix {
        Some(p) => {
            c_identifier("codegen.prefix", p)?;
            ("codegen.prefix", p.clone())
        }
        None => ("name", name.to_string()),
    };
    check_prefix(key, &prefix)?;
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
            // Given in absolute values with an operating point; U is in deviations.
            let s = match operating_point {
                Some(op) => s - &op.u,
                None => s,
            };
            if !u.contains_point(&s, tol) {
                return Err(invalid(
                    "codegen.safe_input",
                    format!(
                        "must lie inside the input set constraints.u, but it violates it by {:.3e}; choose an admissible input",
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
