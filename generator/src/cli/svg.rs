//! `--svg FILE` for `icgen sets` and `icgen law`.

use std::path::Path;

use super::CliError;
use crate::control::ProblemLaw;
use crate::plot::{partition_svg, sets_svg, Layer};
use crate::sets::ProblemSets;
use crate::spec::Problem;
use crate::Error;

/// Parses `--plot-axes i,j` (0-based, distinct, below `nx`).
pub fn parse_axes(text: Option<&str>, nx: usize) -> Result<(usize, usize), CliError> {
    let bad = |message: String| CliError::usage("--plot-axes", &message);
    let Some(text) = text else {
        if nx < 2 {
            return Err(bad(format!(
                "the plant has {nx} state(s); drawing needs at least 2"
            )));
        }
        return Ok((0, 1));
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let idx: Result<Vec<usize>, _> = parts.iter().map(|s| s.parse::<usize>()).collect();
    match idx.as_deref() {
        Ok([i, j]) if i != j && *i < nx && *j < nx => Ok((*i, *j)),
        _ => Err(bad(format!(
            "expected two distinct 0-based state indices below {nx} separated by a comma \
             (e.g. 0,1), found {text:?}"
        ))),
    }
}

fn write(target: &Path, doc: &str) -> Result<(), Error> {
    Ok(std::fs::write(target, doc).map_err(CliError::io("write", target))?)
}

/// The sets of a problem projected onto `axes`, largest first.
pub fn set_layers(p: &Problem, s: &ProblemSets, axes: (usize, usize)) -> Result<Vec<Layer>, Error> {
    let tol = &p.tol;
    let mut layers = vec![Layer::from_vertices(
        "X",
        &s.units.state_vertices(p.system.x(), tol)?,
        axes,
    )];
    if let Some(c) = &s.c_n {
        let name = format!("C_{}", c.horizon);
        layers.push(Layer::from_vertices(
            &name,
            &s.units.state_vertices(&c.set, tol)?,
            axes,
        ));
    }
    if let Some(o) = &s.omega_s {
        layers.push(Layer::from_vertices(
            "Ω_s",
            &s.units.state_vertices(&o.set, tol)?,
            axes,
        ));
    }
    if let Some(o) = &s.omega_s_h {
        layers.push(Layer::from_vertices(
            "Ω_s^H",
            &s.units.state_vertices(&o.set, tol)?,
            axes,
        ));
    }
    layers.push(Layer::from_vertices(
        "Ω_max",
        &s.units.state_vertices(&s.omega_max.set, tol)?,
        axes,
    ));
    if let Some(z) = &s.mrpi {
        layers.push(Layer::from_vertices(
            "minimal RPI (outer)",
            &s.units.state_vertices(&z.set, tol)?,
            axes,
        ));
    }
    Ok(layers)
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

/// The partition drawing needs a 2-state plant; checked before the law is computed.
pub fn check_law_drawable(p: &Problem) -> Result<(), CliError> {
    if p.nx() != 2 {
        return Err(CliError::usage(
            "--svg",
            &format!(
                "draws the partition of 2-state plants only; this plant has {} states",
                p.nx()
            ),
        ));
    }
    Ok(())
}

/// `icgen law LAW.toml --svg FILE`: the partition coloured by law (2-state plants).
pub fn law(p: &Problem, l: &ProblemLaw, target: &Path) -> Result<(), Error> {
    check_law_drawable(p)?;
    let Some(e) = &l.explicit else {
        return Err(CliError::usage("--svg", "needs an explicit law (law.explicit = true)").into());
    };
    let title = format!(
        "{}: {} regions, {} affine laws",
        p.name,
        e.regions.len(),
        e.laws.len()
    );
    write(target, &partition_svg(&title, e, &p.signals)?)
}
