//! `icgen simulate LAW.toml [LAW2.toml ...] --x0 a,b,... --steps K [--seed S]
//! [--law implicit|explicit] [--ball R] [--csv FILE] [--svg FILE]`.
//!
//! With one law file: the closed loop's summary. With several (one plant, several
//! laws): every law runs from the same x(0) with the same model and disturbance
//! sequence, and a table compares them (the book's comparisons of interpolating control
//! with MPC).

use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};

use super::CliError;
use crate::control::{LawError, OuterLaw, ProblemLaw};
use crate::plot::{comparison_svg, trajectory_svg, Layer, PanelLimits};
use crate::sets::ProblemSets;
use crate::sim::{ClosedLoop, EvaluationTimes, LawForm, SimError, Trajectory};
use crate::spec::{load_problem, InnerController, LawKind, Problem};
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
    /// Radius of the Euclidean ball around the origin whose entry time is reported.
    pub ball: f64,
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

/// Writes `doc` to the file `target`, or to `out` when `target` is `-` (standard output,
/// as for `icgen sets --json -`; the summary is then not printed).
fn write(target: &Path, doc: &str, out: &mut dyn Write) -> Result<(), CliError> {
    if target == Path::new("-") {
        let _ = out.write_all(doc.as_bytes());
        return Ok(());
    }
    std::fs::write(target, doc).map_err(CliError::io("write", target))
}

/// Whether `--csv -` or `--svg -` sends a document to standard output in place of the
/// summary.
fn document_to_stdout(o: &Options) -> bool {
    [o.csv, o.svg]
        .iter()
        .any(|t| t.is_some_and(|t| t == Path::new("-")))
}

fn fmt_vec(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", s.join(", "))
}

/// One law file, ready to simulate: the problem, its sets and its law.
struct Prepared {
    p: Problem,
    sets: ProblemSets,
    law: ProblemLaw,
    /// Why the implicit form runs although the explicit one was the default.
    note: Option<String>,
}

impl Prepared {
    fn load(path: &Path, form: Option<LawForm>) -> Result<Self, Error> {
        let mut p = load_problem(path)?;
        if form == Some(LawForm::Implicit) {
            // The explicit law is not needed (and not available for every outer controller).
            p.law.explicit = false;
        }
        let sets = ProblemSets::compute(&p, super::progress::observer().as_ref())?;
        let mut note = None;
        let law = match ProblemLaw::compute(&p, &sets) {
            Err(LawError::NotAvailable(m)) if form.is_none() && p.law.explicit => {
                note = Some(format!(
                    "no explicit law ({m}); simulating the implicit law"
                ));
                p.law.explicit = false;
                ProblemLaw::compute(&p, &sets)?
            }
            r => r?,
        };
        Ok(Prepared { p, sets, law, note })
    }

    fn run(&self, x0: &[f64], o: &Options<'_>) -> Result<(Trajectory, EvaluationTimes), Error> {
        let cl = ClosedLoop::try_new(&self.p, &self.sets, &self.law, o.form)?;
        cl.run_timed(x0, o.steps, o.seed).map_err(|e| match e {
            SimError::InitialState(m) => Error::from(CliError::usage(
                "--x0",
                &match &self.p.operating_point {
                    // The law's domain and x0 are compared as deviations.
                    Some(op) => format!(
                        "{m} (the state is x0 - x_eq, x_eq = {})",
                        fmt_vec(op.x.as_slice())
                    ),
                    None => m,
                },
            )),
            e => e.into(),
        })
    }

    /// Q and R of the stage cost: `[inner] lqr`'s, or identities for a given gain.
    fn weights(&self) -> (DMatrix<f64>, DMatrix<f64>, &'static str) {
        match &self.p.inner {
            InnerController::Lqr { q, r } => (q.clone(), r.clone(), "[inner] lqr"),
            InnerController::Gain(_) => (
                DMatrix::identity(self.p.nx(), self.p.nx()),
                DMatrix::identity(self.p.nu(), self.p.nu()),
                "identities ([inner] gives a gain, not lqr weights)",
            ),
        }
    }

    /// How the law is evaluated: its region count, or the online problem.
    fn evaluation(&self, t: &Trajectory) -> String {
        match (t.law, &self.law.explicit) {
            (LawForm::Explicit, Some(e)) => format!("{} regions", e.regions.len()),
            _ => match self.law.kind {
                LawKind::Mpc { .. } | LawKind::InterpolatingQp => "QP per step".into(),
                LawKind::Vertex => "cone search per step".into(),
                LawKind::InterpolatingEllipsoids => "second-order cone program per step".into(),
                _ => "LP per step".into(),
            },
        }
    }
}

/// The sampling of the plant: `None` for a single model without disturbance.
fn sampling(p: &Problem) -> String {
    match (
        p.system.model().vertices().len(),
        p.system.model().disturbance().map(|d| d.w()),
    ) {
        (1, None) => String::new(),
        (1, Some(_)) => "; w uniform in W".to_string(),
        (q, w) => format!(
            "; random convex combinations of {q} model vertices{}",
            if w.is_some() { ", w uniform in W" } else { "" }
        ),
    }
}

fn check_steps(steps: usize) -> Result<(), Error> {
    if steps > MAX_STEPS {
        return Err(CliError::usage(
            "--steps",
            &format!(
                "is {steps}, above the limit of {MAX_STEPS} steps (the trajectory is kept in \
                 memory); run shorter simulations from the last state"
            ),
        )
        .into());
    }
    Ok(())
}

fn check_ball(ball: f64) -> Result<(), Error> {
    if !(ball.is_finite() && ball > 0.0) {
        return Err(CliError::usage(
            "--ball",
            &format!("is {ball}; give a positive radius (in the units of the states)"),
        )
        .into());
    }
    Ok(())
}

fn micros(d: std::time::Duration) -> String {
    let us = d.as_secs_f64() * 1e6;
    if us < 10.0 {
        format!("{us:.2} µs")
    } else {
        format!("{us:.1} µs")
    }
}

/// The lines every run reports: cost, time to the ball, largest input, evaluation time.
fn performance_lines(
    t: &Trajectory,
    times: &EvaluationTimes,
    (q, r, source): &(DMatrix<f64>, DMatrix<f64>, &str),
    ball: f64,
) -> String {
    let mut s = format!(
        "cost Σ x'Qx + u'Ru over the {} steps = {:.4} (Q, R: {source})\n",
        t.u.len(),
        t.cost(q, r)
    );
    s += &match t.settling_step(ball) {
        Some(k) => format!("stays in the ball |x| <= {ball} from k = {k}\n"),
        None => format!("not in the ball |x| <= {ball} at the last step\n"),
    };
    s += &format!(
        "max |u| = {:.4}; law evaluation in process: mean {}, max {} per step\n",
        t.max_abs_input(),
        micros(times.mean()),
        micros(times.max)
    );
    s
}

/// Runs the simulation of one law and prints its summary.
pub fn simulate(path: &Path, o: &Options<'_>, out: &mut dyn Write) -> Result<(), Error> {
    check_steps(o.steps)?;
    check_ball(o.ball)?;
    let run = Prepared::load(path, o.form)?;
    let p = &run.p;
    let x0 = parse_x0(o.x0, p.nx())?;
    // The run is in deviations (costs and settling read them); the CSV and the picture
    // are in absolute signals.
    let (t, times) = run.run(&deviation_of(p, &x0), o)?;

    let mut s = run
        .note
        .as_ref()
        .map(|n| format!("note: {n}\n"))
        .unwrap_or_default();
    s += &format!(
        "{}: {} steps from x0 = {} with the {} law (seed {}{})\n",
        p.name,
        o.steps,
        fmt_vec(&x0),
        t.law.as_str(),
        o.seed,
        sampling(p)
    );
    s += &format!(
        "constraint violations: X {} (worst excess {:.3e}), U {} (worst excess {:.3e})\n",
        t.x_violations.count, t.x_violations.worst, t.u_violations.count, t.u_violations.worst
    );
    if let (Some(c), Some(l)) = (&t.c, &t.lambda) {
        // The c* of an interpolation over ellipsoids is its Lyapunov function.
        let v = match l.first().map_or(0, Vec::len) {
            0..=2 => "λ_2".to_string(),
            3 => "λ_2 + λ_3".to_string(),
            s => format!("λ_2 + … + λ_{s}"),
        };
        s += &format!(
            "V = {v} (Lyapunov function (4.92) of the interpolation over ellipsoids, shown as \
             c*): V(0) = {:.4}, V({}) = {:.4}, largest increase {:.3e}: {}\n",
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
        for (k, lk) in l.iter().enumerate().take(10) {
            let vals: Vec<String> = lk.iter().map(|v| format!("{v:.4}")).collect();
            s += &format!("  λ({k:>3}) = [{}]\n", vals.join(" "));
        }
        if l.len() > 10 {
            s += &format!("  … ({} steps more in --csv)\n", l.len() - 10);
        }
    } else if let Some(c) = &t.c {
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
    if let (Some(v), Some(bound)) = (&t.lyapunov, &t.iss_bound) {
        // Rounding of the QP: relative to the largest value.
        let scale = 1e-9 * v.iter().copied().fold(1.0, f64::max);
        let worst = v
            .windows(2)
            .zip(bound)
            .map(|(w, b)| b - (w[1] - w[0]))
            .enumerate()
            .fold((0, f64::INFINITY), |acc, (k, slack)| {
                if slack < acc.1 {
                    (k, slack)
                } else {
                    acc
                }
            });
        s += &format!(
            "V_1 (ISS Lyapunov function (5.75)): V_1(0) = {:.4e}, V_1({}) = {:.4e}; the ISS \
             decrease (5.77) V_1(k+1) - V_1(k) <= -x'Qx - u'Ru + θ ω'ω {}\n",
            v[0],
            v.len() - 1,
            v[v.len() - 1],
            if bound.is_empty() {
                "(no step)".to_string()
            } else if worst.1 >= -scale {
                format!(
                    "holds at every step (smallest slack {:.3e} at k = {})",
                    worst.1, worst.0
                )
            } else {
                format!("FAILS at k = {} by {:.3e}", worst.0, -worst.1)
            }
        );
    } else if let Some(v) = &t.lyapunov {
        let rise = v
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::NEG_INFINITY, f64::max);
        s += &format!(
            "V_1 (Lyapunov function (4.64)): V_1(0) = {:.4e}, V_1({}) = {:.4e}, largest increase {:.3e}: {}\n",
            v[0],
            v.len() - 1,
            v[v.len() - 1],
            if v.len() > 1 { rise } else { 0.0 },
            // Rounding of the QP: relative to the largest value.
            if rise <= 1e-9 * v.iter().copied().fold(1.0, f64::max) {
                "non-increasing"
            } else {
                "INCREASES"
            }
        );
    }
    s += &match t.entered_omega_max {
        Some(k) => format!("entered Ω_max at k = {k}\n"),
        None => format!("did not enter Ω_max within {} steps\n", o.steps),
    };
    s += &performance_lines(&t, &times, &run.weights(), o.ball);
    if !document_to_stdout(o) {
        let _ = out.write_all(s.as_bytes());
    }

    if let Some(target) = o.csv {
        write(
            target,
            &absolute_trajectory(p, t.clone()).to_csv_named(&p.signals),
            out,
        )?;
    }
    if let Some(target) = o.svg {
        let absolute = absolute_trajectory(p, t.clone());
        write(target, &svg(p, &run.sets, &run.law, &absolute)?, out)?;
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

/// Why the second plant is not the first one (the comparison needs one plant, so that
/// one seed gives every law the same model and disturbance sequence).
fn plant_difference(first: &Problem, other: &Problem) -> Option<String> {
    let (m1, m2) = (first.system.model(), other.system.model());
    if (first.nx(), first.nu()) != (other.nx(), other.nu()) {
        return Some(format!(
            "has {} states and {} inputs, the first file {} and {}",
            other.nx(),
            other.nu(),
            first.nx(),
            first.nu()
        ));
    }
    if m1.vertices().len() != m2.vertices().len() {
        return Some(format!(
            "has {} model vertices, the first file {}",
            m2.vertices().len(),
            m1.vertices().len()
        ));
    }
    // x0 and the trajectories are absolute with an operating point: one point for all.
    let point = |p: &Problem| {
        p.operating_point
            .as_ref()
            .map(|op| (op.x.clone(), op.u.clone()))
    };
    if point(first) != point(other) {
        return Some("has another [operating_point] than the first file".to_string());
    }
    for (i, (v1, v2)) in m1.vertices().iter().zip(m2.vertices()).enumerate() {
        if v1.a != v2.a || v1.b != v2.b {
            return Some(format!(
                "has another A or B at model vertex {} than the first file",
                i + 1
            ));
        }
    }
    match (m1.disturbance(), m2.disturbance()) {
        (None, None) => None,
        (Some(d1), Some(d2))
            if d1.d() == d2.d() && d1.w().a() == d2.w().a() && d1.w().b() == d2.w().b() =>
        {
            None
        }
        _ => Some("has another disturbance (D or W) than the first file".into()),
    }
}

/// Runs several laws of one plant from the same x(0) with the same model and
/// disturbance sequence and prints a comparison table. An error comes with the file it
/// is about.
pub fn compare(
    paths: &[PathBuf],
    o: &Options<'_>,
    out: &mut dyn Write,
) -> Result<(), (Option<PathBuf>, Error)> {
    check_steps(o.steps).map_err(|e| (None, e))?;
    check_ball(o.ball).map_err(|e| (None, e))?;
    let mut runs = Vec::new();
    for path in paths {
        let at = |e: Error| (Some(path.clone()), e);
        let run = Prepared::load(path, o.form).map_err(at)?;
        if let Some(first) = runs.first().map(|(_, r, _, _): &(_, Prepared, _, _)| &r.p) {
            if let Some(why) = plant_difference(first, &run.p) {
                return Err(at(CliError::Usage(format!(
                    "the laws of a comparison must share one plant, but this file {why}"
                ))
                .into()));
            }
        }
        let x0 = parse_x0(o.x0, run.p.nx()).map_err(|e| at(e.into()))?;
        let (t, times) = run.run(&deviation_of(&run.p, &x0), o).map_err(at)?;
        runs.push((path.clone(), run, t, times));
    }
    let (first_path, first, first_t, _) = &runs[0];
    // The draws depend on the seed and the plant only; the same plant was checked above.
    for (path, _, t, _) in &runs[1..] {
        if t.model_weights != first_t.model_weights || t.w != first_t.w {
            return Err((
                Some(path.clone()),
                CliError::Usage(
                    "bug in icgen: the laws of the comparison saw different plant sequences".into(),
                )
                .into(),
            ));
        }
    }
    let weights = first.weights();
    let x0 = &first_t.x[0];
    let mut s = format!(
        "{} laws of one plant: {} steps from x0 = {} (seed {}{}; the same model and \
         disturbance sequence for every law)\n",
        runs.len(),
        o.steps,
        fmt_vec(x0),
        o.seed,
        sampling(&first.p)
    );
    s += &format!(
        "cost Σ x'Qx + u'Ru with Q, R of {} ({})\n",
        first_path.display(),
        weights.2
    );
    for (path, run, _, _) in &runs {
        if let Some(n) = &run.note {
            s += &format!("note: {}: {n}\n", path.display());
        }
        if run.weights().0 != weights.0 || run.weights().1 != weights.1 {
            s += &format!(
                "note: {} has other stage weights; its cost is measured with the first file's\n",
                path.display()
            );
        }
    }
    let mut rows = vec![[
        "law".to_string(),
        "form".into(),
        "evaluation".into(),
        "cost".into(),
        format!("in |x|<={} from k", o.ball),
        "max |u|".into(),
        "X viol.".into(),
        "U viol.".into(),
        "entered Ω_max".into(),
        "mean / max per step".into(),
    ]];
    for (path, run, t, times) in &runs {
        rows.push([
            law_name(path),
            t.law.as_str().into(),
            run.evaluation(t),
            format!("{:.4}", t.cost(&weights.0, &weights.1)),
            t.settling_step(o.ball)
                .map_or_else(|| "not reached".into(), |k| k.to_string()),
            format!("{:.4}", t.max_abs_input()),
            t.x_violations.count.to_string(),
            t.u_violations.count.to_string(),
            t.entered_omega_max
                .map_or_else(|| "no".into(), |k| format!("k = {k}")),
            format!("{} / {}", micros(times.mean()), micros(times.max)),
        ]);
    }
    s += &table(&rows);
    s += "(per-step times: the law's evaluation in process, domain check included)\n";
    if !document_to_stdout(o) {
        let _ = out.write_all(s.as_bytes());
    }

    // The CSV and the picture in absolute signals (with an operating point).
    let absolute: Vec<Trajectory> = runs
        .iter()
        .map(|(_, run, t, _)| absolute_trajectory(&run.p, t.clone()))
        .collect();
    let named: Vec<(String, &Trajectory)> = runs
        .iter()
        .zip(&absolute)
        .map(|((p, _, _, _), t)| (law_name(p), t))
        .collect();
    if let Some(target) = o.csv {
        let mut doc = String::new();
        let signals = &runs[0].1.p.signals;
        for (i, (name, t)) in named.iter().enumerate() {
            for (j, line) in t.to_csv_named(signals).lines().enumerate() {
                match (i, j) {
                    (0, 0) => doc += &format!("law,{line}\n"),
                    (_, 0) => {}
                    _ => doc += &format!("{name},{line}\n"),
                }
            }
        }
        write(target, &doc, out).map_err(|e| (None, e.into()))?;
    }
    if let Some(target) = o.svg {
        let doc = comparison_plot(&runs, &named).map_err(|e| (None, e))?;
        write(target, &doc, out).map_err(|e| (None, e.into()))?;
    }
    let (states, inputs) = runs.iter().fold((0, 0), |(x, u), (_, _, t, _)| {
        (x + t.x_violations.count, u + t.u_violations.count)
    });
    if states + inputs > 0 {
        return Err((
            None,
            CliError::ClosedLoopViolations { states, inputs }.into(),
        ));
    }
    Ok(())
}

/// A law's name in tables, CSV and legends: its file name without `.toml`.
fn law_name(path: &Path) -> String {
    path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// Left-aligned columns separated by two spaces.
fn table<const N: usize>(rows: &[[String; N]]) -> String {
    let mut width = [0usize; N];
    for row in rows {
        for (w, cell) in width.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut s = String::new();
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .zip(width)
            .map(|(c, w)| format!("{c}{}", " ".repeat(w - c.chars().count())))
            .collect();
        s += cells.join("  ").trim_end();
        s += "\n";
    }
    s
}

fn comparison_plot(
    runs: &[(PathBuf, Prepared, Trajectory, EvaluationTimes)],
    named: &[(String, &Trajectory)],
) -> Result<String, Error> {
    let first = &runs[0].1;
    let mut layers = Vec::new();
    if first.p.nx() == 2 {
        for (path, run, _, _) in runs {
            layers.push(Layer::from_vertices(
                &format!("domain of {}", law_name(path)),
                &absolute_vertices(&run.p, run.law.domain(&run.p).vertices(&run.p.tol)?),
                (0, 1),
            ));
        }
        layers.push(Layer::from_vertices(
            "Ω_max",
            &absolute_vertices(&first.p, first.sets.omega_max.set.vertices(&first.p.tol)?),
            (0, 1),
        ));
    }
    let title = format!(
        "{}: {} laws, seed {}",
        first.p.name,
        runs.len(),
        named[0].1.seed
    );
    Ok(comparison_svg(
        &title,
        named,
        &layers,
        &panel_limits(&first.p)?,
        &first.p.signals,
    )?)
}

/// The X and U limits of the time panels (absolute with an operating point).
fn panel_limits(p: &crate::Problem) -> Result<PanelLimits, Error> {
    let mut x = super::svg::limits(p.system.x(), "X", &p.tol)?;
    let mut u = super::svg::limits(p.system.u(), "U", &p.tol)?;
    if let Some(op) = &p.operating_point {
        for (limits, eq) in [(&mut x, &op.x), (&mut u, &op.u)] {
            for (interval, e) in limits.intervals.iter_mut().zip(eq.iter()) {
                *interval = (interval.0 + e, interval.1 + e);
            }
        }
    }
    Ok(PanelLimits {
        x: Some(x),
        u: Some(u),
    })
}

/// x0 as icgen computes with it: the deviation from the operating point (x0 itself
/// without one).
fn deviation_of(p: &crate::Problem, x0: &[f64]) -> Vec<f64> {
    match &p.operating_point {
        Some(op) => x0.iter().zip(op.x.iter()).map(|(x, e)| x - e).collect(),
        None => x0.to_vec(),
    }
}

/// The trajectory in absolute signals (x + x_eq, u + u_eq) with an operating point, for
/// the report, the CSV and the pictures; the violation counts and c* are unchanged.
fn absolute_trajectory(p: &crate::Problem, mut t: Trajectory) -> Trajectory {
    if let Some(op) = &p.operating_point {
        for x in &mut t.x {
            for (xi, e) in x.iter_mut().zip(op.x.iter()) {
                *xi += e;
            }
        }
        for u in &mut t.u {
            for (ui, e) in u.iter_mut().zip(op.u.iter()) {
                *ui += e;
            }
        }
    }
    t
}

/// The vertices of a set of deviations, drawn in absolute signals.
fn absolute_vertices(p: &crate::Problem, vertices: Vec<DVector<f64>>) -> Vec<DVector<f64>> {
    match &p.operating_point {
        Some(op) => vertices.into_iter().map(|v| v + &op.x).collect(),
        None => vertices,
    }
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
            (Some(OuterLaw::Vertex(_)), Some(c)) => super::svg::c_n_label(c),
            (Some(OuterLaw::Vertex(_)), None) => "C_N".to_string(),
            (Some(OuterLaw::Saturated { .. }), _) => "Ω_s".to_string(),
            // A QP interpolation's domain is the hull of its controllers' sets.
            (None, _) if law.qp_interpolation.is_some() => "conv(Ω_1 … Ω_s)".to_string(),
            (None, _) if law.explicit.is_some() => "feasible set".to_string(),
            (None, _) => "X".to_string(),
        };
        layers.push(Layer::from_vertices(
            &name,
            &absolute_vertices(p, law.domain(p).vertices(&p.tol)?),
            (0, 1),
        ));
        layers.push(Layer::from_vertices(
            "Ω_max",
            &absolute_vertices(p, sets.omega_max.set.vertices(&p.tol)?),
            (0, 1),
        ));
    }
    let title = format!(
        "{}: closed loop, {} law, seed {}",
        p.name,
        t.law.as_str(),
        t.seed
    );
    Ok(trajectory_svg(
        &title,
        t,
        &layers,
        &panel_limits(p)?,
        &p.signals,
    )?)
}
