//! `icgen sets LAW.toml [--json FILE|-]`: the invariant sets of a problem.

use crate::text::count;
use std::io::Write;
use std::path::Path;

use super::CliError;
use crate::geometry::{GeometryError, Polytope};
use crate::sets::ProblemSets;
use crate::spec::load_problem;
use crate::Error;

/// Computes the sets of `law` and writes the human listing to `out`, the JSON document
/// to `json` (`-` for standard output, replacing the listing), and the drawing to
/// `svg = (FILE, axes)`.
pub fn sets(
    law: &Path,
    json: Option<&Path>,
    svg: Option<(&Path, &str)>,
    vertices: VertexListing,
    out: &mut dyn Write,
) -> Result<(), Error> {
    let p = load_problem(law)?;
    let list_vertices = vertices.lists(p.nx());
    let omitted = vertices.omission(p.nx());
    // Check the axes before the (longer) set computation.
    let axes = match svg {
        Some((_, axes)) => Some(super::svg::parse_axes(Some(axes), p.nx())?),
        None => None,
    };
    let s = ProblemSets::compute(&p, super::progress::observer().as_ref())?;
    if let (Some((target, _)), Some(axes)) = (svg, axes) {
        super::svg::sets(&p, &s, target, axes)?;
    }
    if let Some(target) = json {
        let doc = serde_json::to_string_pretty(&s.to_json(&p, list_vertices)?).map_err(|e| {
            CliError::Serialise {
                what: "the sets",
                message: e.to_string(),
            }
        })? + "\n";
        if target == Path::new("-") {
            let _ = out.write_all(doc.as_bytes());
            return Ok(());
        }
        std::fs::write(target, doc).map_err(CliError::io("write", target))?;
    }
    let mut text = String::new();
    text += &format!(
        "{}: inner gain K = {}\n",
        p.name,
        fmt_row_matrix(&s.inner_gain)
    );
    if let Some(op) = &p.operating_point {
        let list = |v: &nalgebra::DVector<f64>| {
            let parts: Vec<String> = v.iter().map(|e| crate::text::significant(*e, 6)).collect();
            format!("[{}]", parts.join(", "))
        };
        text += &format!(
            "(every set in deviations from the operating point x_eq = {}, u_eq = {}: add x_eq for absolute states)\n",
            list(&op.x),
            list(&op.u)
        );
    }
    text += &listing(
        &format!(
            "Ω_max ({})",
            count(s.omega_max.iterations, "iteration", "iterations")
        ),
        &s.omega_max.set,
        (&p, &s.units),
        omitted.as_deref(),
    )?;
    for (i, c) in s.controllers.iter().enumerate() {
        text += &listing(
            &match &c.auxiliary_gain {
                None => format!(
                    "Ω_{} of controller[{}], u = K x with K = {} ({})",
                    i + 2,
                    i + 1,
                    fmt_row_matrix(&c.gain),
                    count(c.omega.iterations, "iteration", "iterations")
                ),
                Some(h) => format!(
                    "Ω_s^H_{} of controller[{}], u = sat(K x) with K = {}, H = {} ({})",
                    i + 2,
                    i + 1,
                    fmt_row_matrix(&c.gain),
                    fmt_row_matrix(h),
                    count(c.omega.iterations, "iteration", "iterations")
                ),
            },
            &c.omega.set,
            (&p, &s.units),
            omitted.as_deref(),
        )?;
    }
    if let Some(c) = &s.c_n {
        let conv = match c.converged_at {
            Some(i) => format!("C_{i} = C_{}: the maximal controlled invariant set", i + 1),
            None => format!("C_{} != C_{}", c.horizon, c.horizon + 1),
        };
        // Stationary before N: C_N is the set it became stationary at.
        let title = match c.converged_at {
            Some(i) if i < c.horizon => format!("C_{} = C_{i} ({conv})", c.horizon),
            _ => format!("C_{} ({conv})", c.horizon),
        };
        text += &listing(&title, &c.set, (&p, &s.units), omitted.as_deref())?;
    }
    if let Some(c) = &s.c_s {
        let conv = match c.converged_at {
            Some(i) => format!("C_{i} = C_{}", i + 1),
            None => format!("C_{} != C_{}", c.horizon, c.horizon + 1),
        };
        text += &listing(
            &format!(
                "intermediate set C_s = C_{} of the two-level law ({conv})",
                c.horizon
            ),
            &c.set,
            (&p, &s.units),
            omitted.as_deref(),
        )?;
    }
    if let Some(o) = &s.omega_s {
        let title = if o.converged {
            format!("Ω_s ({})", count(o.iterations, "iteration", "iterations"))
        } else {
            format!(
                "Ω_s: inner approximation C_{} (outer.max_iterations reached before Procedure 2.4 \
                 became stationary; invariant by Remark 2.4)",
                o.iterations
            )
        };
        text += &listing(&title, &o.set, (&p, &s.units), omitted.as_deref())?;
    }
    if let Some(o) = &s.omega_s_h {
        text += &listing(
            &format!("Ω_s^H ({})", count(o.iterations, "iteration", "iterations")),
            &o.set,
            (&p, &s.units),
            omitted.as_deref(),
        )?;
    }
    if let Some(e) = &s.ellipsoid {
        text += &format!(
            "saturated ellipsoid (2.55): P = {}, H = {}\n",
            fmt_row_matrix(&e.p),
            fmt_row_matrix(&e.h)
        );
    }
    text += &ellipsoid_lines(&s.ellipsoids);
    text += &design_lines(&s.designs);
    if let Some(z) = &s.mrpi {
        text += &listing(
            &format!(
                "minimal RPI outer approximation ({} steps, within 1/(1-{:.4}))",
                z.steps, z.alpha
            ),
            &z.set,
            (&p, &s.units),
            omitted.as_deref(),
        )?;
    }
    for n in &s.notes {
        text += &format!("note: {n}\n");
    }
    let _ = out.write_all(text.as_bytes());
    Ok(())
}

/// The controllers of an interpolation over ellipsoids with their ellipsoids, one
/// paragraph each (empty for other laws).
pub(crate) fn ellipsoid_lines(list: &[crate::sets::ControllerEllipsoid]) -> String {
    let mut text = String::new();
    if list.is_empty() {
        return text;
    }
    text += &format!(
        "invariant ellipsoids E(P_i) = {{x : x'P_i^-1 x <= 1}} of the {} controllers; the law's \
         domain is their convex hull\n",
        list.len()
    );
    for (i, e) in list.iter().enumerate() {
        let how = match (e.given, e.contraction) {
            (true, Some(t)) => {
                format!("given; the auxiliary gain H contracts it by the factor 1 - {t:.3e}")
            }
            (true, None) => "given; invariant, inside X, K E(P) inside U".to_string(),
            (false, _) => format!("LMI ({}), max trace {:.4}", e.equation(), e.trace),
        };
        text += &format!(
            "  controller {} ({}): E(P_{}) {how}\n    K = {}\n    P = {}\n",
            i + 1,
            if e.saturated {
                "u = sat(K x)"
            } else {
                "u = K x"
            },
            i + 1,
            fmt_row_matrix(&e.gain),
            fmt_row_matrix(&e.p),
        );
        if let Some(h) = &e.auxiliary_gain {
            text += &format!("    H = {}\n", fmt_row_matrix(h));
        }
    }
    text
}

/// The `[[ellipsoid]]` designs, one paragraph each (empty without designs): P, Y, the
/// gains, the figures the design optimises and the LMI check margin.
pub(crate) fn design_lines(list: &[crate::sets::DesignedEllipsoid]) -> String {
    use crate::spec::EllipsoidDesignKind as D;
    let mut text = String::new();
    if list.is_empty() {
        return text;
    }
    text += "ellipsoid designs ([[ellipsoid]]), E(P) = {x : x'P^-1 x <= 1}:\n";
    for d in list {
        let what = match d.kind {
            D::Invariant => "largest robustly invariant ellipsoid, u = K x",
            D::Contractive => "largest contractive ellipsoid, u = K x",
            D::Saturated => "largest invariant ellipsoid of u = sat(K x)",
            D::SaturatedGain => "saturated gain K contracting E(P) the most, u = sat(K x)",
        };
        let origin = match (d.given, d.kind) {
            (true, D::SaturatedGain) => "E(P) and H given (first stage)",
            (true, _) => "P given and checked",
            (false, D::SaturatedGain) => "E(P) and H by (2.29) (first stage)",
            (false, _) => "P designed",
        };
        text += &format!(
            "  {} (design = \"{}\", LMI ({})): {what}; {origin}\n",
            d.key,
            d.kind.as_str(),
            d.kind.equation()
        );
        text += &format!("    P = {}\n", fmt_row_matrix(&d.p));
        let y_of = if d.auxiliary_gain.is_some() {
            "H P"
        } else {
            "K P"
        };
        text += &format!("    Y = {y_of} = {}\n", fmt_row_matrix(&d.y));
        let k_of = match d.kind {
            D::SaturatedGain => "designed by (2.58)",
            _ if d.gain_given => "given",
            _ => "designed, Y P^-1",
        };
        text += &format!("    K = {} ({k_of})\n", fmt_row_matrix(&d.gain));
        if let Some(h) = &d.auxiliary_gain {
            text += &format!("    H = {}\n", fmt_row_matrix(h));
        }
        let objective = if (d.objective - d.trace).abs() > 1e-12 * d.trace.abs().max(1.0) {
            format!(", weighted trace Σ w_i P_ii = {:.4}", d.objective)
        } else {
            String::new()
        };
        let tie = if d.tie_break {
            "; P is the log-det maximiser among the trace optima"
        } else {
            ""
        };
        text += &format!(
            "    trace P = {:.4}{objective}, log det P = {:.4}{tie}\n",
            d.trace, d.log_det
        );
        if let Some(g) = d.g {
            text += &format!(
                "    g = {g:.6}: sat(K x) maps E(P) into sqrt(1 - g) E(P) = {:.6} E(P) when \
                 some input is unsaturated (2.56)\n",
                (1.0 - g).max(0.0).sqrt()
            );
        }
        let rate = if d.rate < 1.0 {
            format!(" (asked: at most {})", d.rate)
        } else {
            String::new()
        };
        text += &format!(
            "    worst closed-loop vertex maps E(P) into {:.6} E(P){rate}; LMI check margin \
             (smallest eigenvalue) {:.3e}\n",
            d.contraction, d.margin
        );
    }
    text
}

fn fmt_row_matrix(m: &nalgebra::DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            let r: Vec<String> = m.row(i).iter().map(|v| format!("{v:.4}")).collect();
            format!("[{}]", r.join(" "))
        })
        .collect();
    rows.join("; ")
}

/// `--vertices auto|always|never` of `icgen sets`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum VertexListing {
    /// List the vertices of plants with at most 4 states.
    Auto,
    /// Always list them.
    Always,
    /// Never list them (H-representations only).
    Never,
}

impl VertexListing {
    /// Vertex enumeration grows like rows^(n/2): in 6-D a set of a thousand rows can have
    /// millions of vertices, so `auto` stops at 4 states (every book example up to Sect.
    /// 7.2 lists in well under a second).
    pub fn lists(self, nx: usize) -> bool {
        match self {
            VertexListing::Auto => nx <= 4,
            VertexListing::Always => true,
            VertexListing::Never => false,
        }
    }

    /// Why the vertices are not listed (`None` when they are), for the listing's heading.
    pub fn omission(self, nx: usize) -> Option<String> {
        match self {
            _ if self.lists(nx) => None,
            VertexListing::Never => Some("vertices not listed: --vertices never".into()),
            _ => Some(format!(
                "vertices not listed for {nx} states: --vertices always lists them"
            )),
        }
    }
}

/// `name: k rows, v vertices` then the rows `a·x <= b` and the vertices, 4 decimals
/// (the book's format); without the vertices when `omitted` says why.
fn listing(
    name: &str,
    set: &Polytope,
    (p, units): (&crate::Problem, &crate::model::Scaling),
    omitted: Option<&str>,
) -> Result<String, Error> {
    // Enumerated in the units the sets were computed in, where the tolerances are
    // relative to the sets. A set too complex to enumerate is listed without its
    // vertices, saying why, rather than failing the whole listing.
    let mut why_not = omitted.map(str::to_string);
    let vertices = match omitted {
        None => match units.listed_state_vertices(set, &p.tol) {
            Ok(v) => Some(v),
            Err(e @ (GeometryError::TooComplex(_) | GeometryError::Enumeration(_))) => {
                why_not = Some(format!(
                    "vertices not listed: {e}; --vertices never skips the attempt"
                ));
                None
            }
            Err(e) => return Err(e.into()),
        },
        Some(_) => None,
    };
    let mut s = match &vertices {
        Some(v) => format!("{name}: {} rows, {} vertices\n", set.n_rows(), v.len()),
        None => format!(
            "{name}: {} rows ({})\n",
            set.n_rows(),
            why_not.unwrap_or_default()
        ),
    };
    for i in 0..set.n_rows() {
        let (a, b) = set.row(i);
        let a: Vec<String> = a.iter().map(|x| format!("{x:8.4}")).collect();
        s += &format!("  [{}] x <= {b:.4}\n", a.join(" "));
    }
    if let Some(v) = vertices {
        s += "  vertices:\n";
        for x in v {
            let c: Vec<String> = x.iter().map(|x| format!("{x:8.4}")).collect();
            s += &format!("    ({})\n", c.join(", "));
        }
    }
    Ok(s)
}
