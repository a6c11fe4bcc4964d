//! `--svg FILE` for `icgen sets`, `icgen law` and `icgen simulate`: the layers, limits
//! and options (`--plot-axes`, `--slice-at`) of the pictures; the `[[ellipsoid]]`
//! designs as ellipse outlines (projections of E(P)).

use std::path::Path;

use super::CliError;
use nalgebra::DVector;

use crate::control::ProblemLaw;
use crate::geometry::Polytope;
use crate::plot::{partition_svg, sets_svg, Layer, Limits, Slice};
use crate::sets::{ControlledSet, ProblemSets};
use crate::spec::Problem;
use crate::Error;

/// Parses `--plot-axes i,j`: state numbers counted from 1 (as the labels x1 … xn and the
/// CSV columns count them), distinct, at most `nx`; returned 0-based.
pub fn parse_axes(text: Option<&str>, nx: usize) -> Result<(usize, usize), CliError> {
    let bad = |message: String| CliError::usage("--plot-axes", &message);
    if nx < 2 {
        return Err(bad(format!(
            "the plant has {nx} state(s); drawing needs at least 2"
        )));
    }
    let Some(text) = text else {
        return Ok((0, 1));
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let idx: Result<Vec<usize>, _> = parts.iter().map(|s| s.parse::<usize>()).collect();
    match idx.as_deref() {
        Ok([i, j]) if i.min(j) == &0 => Err(bad(format!(
            "state numbers count from 1 (x1 … x{nx}, as the labels and CSV columns do), \
             found {text:?}"
        ))),
        Ok([i, j]) if i != j && *i <= nx && *j <= nx => Ok((*i - 1, *j - 1)),
        _ => Err(bad(format!(
            "expected two distinct state numbers from 1 to {nx} separated by a comma \
             (e.g. 1,2), found {text:?}"
        ))),
    }
}

/// Parses `--slice-at x3=0.5,...` for a plant of `nx` states: exactly `nx - 2` states
/// fixed, each by its number (`x3`, counted from 1) or its `[signals]` name; the two
/// states left free are the axes. Without the option, `x3 … xn` are fixed at 0.
pub fn parse_slice(text: Option<&str>, p: &Problem) -> Result<Option<Slice>, CliError> {
    let nx = p.nx();
    let bad = |message: String| CliError::usage("--slice-at", &message);
    if nx <= 2 {
        return match text {
            None => Ok(None),
            Some(_) => Err(bad(format!(
                "slices a partition of more than 2 states; this plant has {nx}, and its \
                 partition is drawn as it is"
            ))),
        };
    }
    let mut point = DVector::zeros(nx);
    let mut fixed = vec![false; nx];
    match text {
        None => fixed[2..].iter_mut().for_each(|f| *f = true),
        Some(text) => {
            for item in text.split(',').map(str::trim) {
                let Some((name, value)) = item.split_once('=') else {
                    return Err(bad(format!(
                        "expected STATE=VALUE items separated by commas (e.g. x3=0.5), \
                         found {item:?}"
                    )));
                };
                let (name, value) = (name.trim(), value.trim());
                let i = state_index(name, p).ok_or_else(|| {
                    bad(format!(
                        "{name:?} is not a state: use x1 … x{nx} or a name from [signals]"
                    ))
                })?;
                let v: f64 = value
                    .parse()
                    .ok()
                    .filter(|v: &f64| v.is_finite())
                    .ok_or_else(|| bad(format!("{name} = {value:?} is not a finite number")))?;
                if fixed[i] {
                    return Err(bad(format!("{name} is fixed twice")));
                }
                fixed[i] = true;
                point[i] = v;
            }
        }
    }
    let free: Vec<usize> = (0..nx).filter(|&i| !fixed[i]).collect();
    let [a, b] = free[..] else {
        return Err(bad(format!(
            "fix {} of the {nx} states, so that two are left to draw; {} are fixed",
            nx - 2,
            nx - free.len()
        )));
    };
    Ok(Some(Slice {
        axes: (a, b),
        point,
    }))
}

/// State `xK` (K from 1) or the state named `name` in `[signals]`, 0-based.
fn state_index(name: &str, p: &Problem) -> Option<usize> {
    let nx = p.nx();
    if let Some(i) = p.signals.x.iter().position(|s| s.name == name) {
        return Some(i);
    }
    let k: usize = name.strip_prefix('x')?.parse().ok()?;
    (1..=nx).contains(&k).then(|| k - 1)
}

fn write(target: &Path, doc: &str) -> Result<(), Error> {
    Ok(std::fs::write(target, doc).map_err(CliError::io("write", target))?)
}

/// The legend name of C_N: the horizon it has, `C_44 (= C_∞)` when Procedure 2.3
/// converged at 44, `C_N` for the N asked for otherwise.
pub fn c_n_label(c: &ControlledSet) -> String {
    match c.converged_at {
        Some(i) => format!("C_{i} (= C_∞)"),
        None => format!("C_{}", c.horizon),
    }
}

/// The sets of a problem projected onto `axes` (the drawing orders them by area).
pub fn set_layers(p: &Problem, s: &ProblemSets, axes: (usize, usize)) -> Result<Vec<Layer>, Error> {
    let tol = &p.tol;
    let layer = |name: &str, set: &Polytope| -> Result<Layer, Error> {
        Ok(Layer::from_vertices(
            name,
            &s.units.state_vertices(set, tol)?,
            axes,
        ))
    };
    let mut layers = vec![layer("X", p.system.x())?];
    if let Some(c) = &s.c_n {
        layers.push(layer(&c_n_label(c), &c.set)?);
    }
    if let Some(c) = &s.c_s {
        layers.push(layer(&format!("C_s = {}", c_n_label(c)), &c.set)?);
    }
    for (i, c) in s.controllers.iter().enumerate() {
        let name = match c.auxiliary_gain {
            None => format!("Ω_{}", i + 2),
            Some(_) => format!("Ω_s^H_{}", i + 2),
        };
        layers.push(layer(&name, &c.omega.set)?);
    }
    if let Some(o) = &s.omega_s {
        layers.push(layer("Ω_s", &o.set)?);
    }
    if let Some(o) = &s.omega_s_h {
        layers.push(layer("Ω_s^H", &o.set)?);
    }
    layers.push(layer("Ω_max", &s.omega_max.set)?);
    if let Some(z) = &s.mrpi {
        layers.push(layer("minimal RPI (outer)", &z.set)?);
    }
    // The invariant ellipsoids of an interpolation over ellipsoids (its domain is their
    // convex hull).
    for (i, e) in s.ellipsoids.iter().enumerate() {
        layers.push(Layer {
            name: format!("E(P_{}) ({})", i + 1, e.equation()),
            points: crate::plot::ellipse_outline(&e.p, axes),
        });
    }
    for d in &s.designs {
        let name = format!("E(P) of {} ({})", d.key, d.kind.equation());
        layers.push(Layer {
            name,
            points: crate::plot::ellipse_outline(&d.p, axes),
        });
    }
    Ok(layers)
}

/// Rows of a box have one entry of magnitude above this (rows are unit-norm).
const BOX_ENTRY: f64 = 1e-12;

/// The limits a time panel draws for the set `set` (named `name`, e.g. "X"): its box
/// bounds per coordinate, or for a polytopic set its extent along each coordinate (the
/// support function in ±e_i).
pub fn limits(set: &Polytope, name: &str, tol: &crate::Tol) -> Result<Limits, Error> {
    let n = set.dim();
    let is_box = (0..set.n_rows()).all(|r| {
        set.a()
            .row(r)
            .iter()
            .filter(|v| v.abs() > BOX_ENTRY)
            .count()
            == 1
    });
    let mut intervals = Vec::with_capacity(n);
    for i in 0..n {
        let e = DVector::from_fn(n, |k, _| if k == i { 1.0 } else { 0.0 });
        let (hi, _) = set.support(&e, tol)?;
        let (lo, _) = set.support(&-e, tol)?;
        intervals.push((-lo, hi));
    }
    let label = if is_box {
        format!("bounds of {name}")
    } else {
        format!("extent of {name} (polytopic)")
    };
    Ok(Limits { intervals, label })
}

/// `icgen sets LAW.toml --svg FILE [--plot-axes i,j]`: draws sets already computed.
pub fn sets(
    p: &Problem,
    s: &ProblemSets,
    target: &Path,
    axes: (usize, usize),
) -> Result<(), Error> {
    let layers = set_layers(p, s, axes)?;
    let title = if p.nx() == 2 {
        format!("{}: invariant sets", p.name)
    } else {
        format!(
            "{}: invariant sets projected onto ({}, {})",
            p.name, p.signals.x[axes.0].name, p.signals.x[axes.1].name
        )
    };
    write(target, &sets_svg(&title, axes, &layers, &p.signals)?)
}

/// `icgen law LAW.toml --svg FILE [--slice-at x3=V,...]`: the partition coloured by law
/// and numbered by region; for more than 2 states its slice through `slice`.
pub fn law(p: &Problem, l: &ProblemLaw, target: &Path, slice: Option<&Slice>) -> Result<(), Error> {
    let Some(e) = &l.explicit else {
        return Err(CliError::usage("--svg", "needs an explicit law (law.explicit = true)").into());
    };
    let title = match slice {
        None => format!("{}: explicit partition", p.name),
        Some(s) => {
            let fixed: Vec<String> = (0..p.nx())
                .filter(|&i| i != s.axes.0 && i != s.axes.1)
                .map(|i| {
                    let name = p
                        .signals
                        .x
                        .get(i)
                        .map_or(format!("x{}", i + 1), |x| x.name.clone());
                    format!("{name} = {}", s.point[i])
                })
                .collect();
            format!("{}: slice of the partition at {}", p.name, fixed.join(", "))
        }
    };
    write(target, &partition_svg(&title, e, slice, &p.signals)?)
}
