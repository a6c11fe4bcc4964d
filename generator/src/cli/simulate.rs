//! `icgen simulate LAW.toml --x0 a,b,... --steps K [--seed S] [--law implicit|explicit]
//! [--csv FILE] [--svg FILE]`.

use std::io::Write;
use std::path::Path;

use super::CliError;
use crate::control::{LawError, OuterLaw, ProblemLaw};
use crate::plot::{trajectory_svg, Layer};
use crate::sets::ProblemSets;
use crate::sim::{ClosedLoop, LawForm, SimError, Trajectory};
use crate::spec::load_problem;
use crate::Error;

/// Longest simulation `icgen simulate` runs: its trajectory (states, inputs, c*) stays
/// in memory, about 100 bytes a step for a small plant.
const MAX_STEPS: usize = 10_000_000;

/// The options of `icgen simulate` after parsing.
pub struct Options<'a> {
    pub x0: &'a str,
    pub steps: usize,
    pub seed: u64,
    pub form: Option<LawForm>,
    pub csv: Option<&'a Path>,
    pub svg: Option<&'a Path>,
}

/// `a,b,...` as numbers of the right count (finiteness and the domain are checked by
/// [`ClosedLoop::check_initial_state`]).
fn parse_x0(text: &str, nx: usize) -> Result<Vec<f64>, CliError> {
    let bad = |message: String| CliError::usage("--x0", &message);
    let mut x = Vec::new();
    for (i, part) in text.split(',').enumerate() {
        let part = part.trim();
        let v: f64 = part.parse().map_err(|_| {
            bad(format!(
                "component {} is {part:?}, not a number; give {nx} numbers separated by commas",
                i + 1
            ))
        })?;
        x.push(v);
    }
    if x.len() != nx {
        return Err(bad(format!(
            "has {} component(s) but the plant has {nx} states, so give {nx} numbers \
             separated by commas",
            x.len()
        )));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(bad(format!(
            "component {} is {}; every component must be a finite number",
            i + 1,
            x[i]
        )));
    }
    Ok(x)
}

fn write(target: &Path, doc: &str) -> Result<(), CliError> {
    std::fs::write(target, doc).map_err(CliError::io("write", target))
}

fn fmt_vec(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", s.join(", "))
}

/// Runs the simulation and prints its summary.
pub fn simulate(path: &Path, o: &Options<'_>, out: &mut dyn Write) -> Result<(), Error> {
    if o.steps > MAX_STEPS {
        return Err(CliError::usage(
            "--steps",
            &format!(
                "is {}, above the limit of {MAX_STEPS} steps (the trajectory is kept in \
                 memory); run shorter simulations from the last state",
                o.steps
            ),
        )
        .into());
    }
    let mut p = load_problem(path)?;
    let x0 = parse_x0(o.x0, p.nx())?;
    if o.form == Some(LawForm::Implicit) {
        // The explicit law is not needed (and not available for every outer controller).
        p.law.explicit = false;
    }
    let sets = ProblemSets::compute(&p, super::progress::observer().as_ref())?;
    let mut note = None;
    let law = match ProblemLaw::compute(&p, &sets) {
        Err(LawError::NotAvailable(m)) if o.form.is_none() && p.law.explicit => {
            note = Some(format!(
                "note: no explicit law ({m}); simulating the implicit law\n"
            ));
            p.law.explicit = false;
            ProblemLaw::compute(&p, &sets)?
        }
        r => r?,
    };
    let cl = ClosedLoop::try_new(&p, &sets, &law, o.form)?;
    let t = cl.run(&x0, o.steps, o.seed).map_err(|e| match e {
        SimError::InitialState(m) => Error::from(CliError::usage("--x0", &m)),
        e => e.into(),
    })?;

    let mut s = note.unwrap_or_default();
    s += &format!(
        "{}: {} steps from x0 = {} with the {} law (seed {}{})\n",
        p.name,
        o.steps,
        fmt_vec(&x0),
        t.law.as_str(),
        o.seed,
        match (
            p.system.model().vertices().len(),
            p.system.model().disturbance().map(|d| d.w())
        ) {
            (1, None) => String::new(),
            (q, w) => format!(
                "; random convex combinations of {q} model vertices{}",
                if w.is_some() { ", w uniform in W" } else { "" }
            ),
        }
    );
    s += &format!(
        "constraint violations: X {} (worst excess {:.3e}), U {} (worst excess {:.3e})\n",
        t.x_violations.count, t.x_violations.worst, t.u_violations.count, t.u_violations.worst
    );
    if let Some(c) = &t.c {
        s += &format!(
            "c*: c*(0) = {:.4}, c*({}) = {:.4}, largest increase {:.3e}: {}\n",
            c[0],
            c.len() - 1,
            c[c.len() - 1],
            t.c_largest_increase.unwrap_or(0.0),
            if t.c_non_increasing == Some(true) {
                "non-increasing"
            } else {
                "INCREASES"
            }
        );
        let vals: Vec<String> = c.iter().map(|v| format!("{v:.4}")).collect();
        for (i, chunk) in vals.chunks(10).enumerate() {
            s += &format!("  c*({:>3}..): {}\n", i * 10, chunk.join(" "));
        }
    }
    if t.c.is_none() {
        s += "c*: none (the law has no interpolation coefficient)\n";
    }
    s += &match t.entered_omega_max {
        Some(k) => format!("entered Ω_max at k = {k}\n"),
        None => format!("did not enter Ω_max within {} steps\n", o.steps),
    };
    let _ = out.write_all(s.as_bytes());

    if let Some(target) = o.csv {
        write(target, &t.to_csv())?;
    }
    if let Some(target) = o.svg {
        write(target, &svg(&p, &sets, &law, &t)?)?;
    }
    if !t.admissible() {
        return Err(CliError::ClosedLoopViolations {
            states: t.x_violations.count,
            inputs: t.u_violations.count,
        }
        .into());
    }
    Ok(())
}

fn svg(
    p: &crate::Problem,
    sets: &ProblemSets,
    law: &ProblemLaw,
    t: &Trajectory,
) -> Result<String, Error> {
    let mut layers = Vec::new();
    if p.nx() == 2 {
        let name = match (&law.outer, &sets.c_n) {
            (Some(OuterLaw::Vertex(_)), Some(c)) => format!("C_{}", c.horizon),
            (Some(OuterLaw::Vertex(_)), None) => "C_N".to_string(),
            (Some(OuterLaw::Saturated { .. }), _) => "Ω_s".to_string(),
            (None, _) if law.explicit.is_some() => "feasible set".to_string(),
            (None, _) => "X".to_string(),
        };
        layers.push(Layer::from_vertices(
            &name,
            &law.domain(p).vertices(&p.tol)?,
            (0, 1),
        ));
        layers.push(Layer::from_vertices(
            "Ω_max",
            &sets.omega_max.set.vertices(&p.tol)?,
            (0, 1),
        ));
    }
    let title = format!(
        "{}: closed loop, {} law, seed {}",
        p.name,
        t.law.as_str(),
        t.seed
    );
    Ok(trajectory_svg(&title, t, &layers)?)
}
