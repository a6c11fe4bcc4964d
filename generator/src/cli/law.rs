//! `icgen law LAW.toml [--json FILE|-]` and `icgen verify LAW.toml [--json FILE|-]`.

use crate::text::{fixed, offset};
use std::io::Write;
use std::path::Path;

use super::CliError;
use crate::control::{InterpolationCost, ProblemLaw};
use crate::pwa::Certificate;
use crate::sets::ProblemSets;
use crate::spec::load_problem;
use crate::Error;

fn compute(p: &crate::Problem) -> Result<ProblemLaw, Error> {
    let sets = ProblemSets::compute(p, super::progress::observer().as_ref())?;
    Ok(ProblemLaw::compute(p, &sets)?)
}

/// The P_i (or the ISS P) of a QP interpolation, in the units of law.toml, with how
/// they were found.
fn lyapunov_lines(l: &ProblemLaw) -> String {
    let Some(qi) = &l.qp_interpolation else {
        return String::new();
    };
    let matrix = |p: &nalgebra::DMatrix<f64>| -> String {
        let rows: Vec<String> = (0..p.nrows())
            .map(|r| {
                let c: Vec<String> = p.row(r).iter().map(|v| format!("{v:.4}")).collect();
                format!("[{}]", c.join(" "))
            })
            .collect();
        rows.join(" ")
    };
    let mut s = String::new();
    match &qi.cost {
        InterpolationCost::PerController(lyapunov) => {
            for (i, lm) in lyapunov.iter().enumerate() {
                s += &format!(
                    "  P_{} ({}; trace {:.4}; decrease condition (5.25)/(4.83) holds with margin {:.3e} of max|P|): {}\n",
                    i + 2,
                    match (lm.given, qi.saturated.get(i + 1) == Some(&true)) {
                        (true, _) => "given",
                        (false, false) => "LMI (4.62)/(5.26), min trace",
                        (false, true) => "LMI (4.84)/(5.47), min trace",
                    },
                    lm.trace,
                    lm.margin,
                    matrix(&lm.p)
                );
            }
        }
        InterpolationCost::Iss(m) => {
            s += &format!(
                "  ISS cost P over [x, r_2 … r_s] ({}, {}): θ = {:.6} (the ISS gain bound of \
                 (5.67)); (5.70) holds with margin {:.3e} of max|P|\n  P = {}\n",
                if m.given {
                    "given"
                } else {
                    "LMI (5.73), min θ"
                },
                m.structure.as_str(),
                m.theta,
                m.margin,
                matrix(&m.p)
            );
        }
    }
    s
}

/// The cost of a QP interpolation as JSON, matrices as lists of rows:
/// `{"per_controller": [{"p", "trace", "given", "margin"}, …]}` (P_2 … P_s) or
/// `{"iss": {"p", "theta", "structure", "given", "margin"}}`.
fn cost_json(cost: &InterpolationCost) -> serde_json::Value {
    let rows = |m: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect()
    };
    match cost {
        InterpolationCost::PerController(lyapunov) => serde_json::json!({
            "per_controller": lyapunov
                .iter()
                .map(|lm| serde_json::json!({
                    "p": rows(&lm.p),
                    "trace": lm.trace,
                    "given": lm.given,
                    "margin": lm.margin,
                }))
                .collect::<Vec<_>>(),
        }),
        InterpolationCost::Iss(m) => serde_json::json!({
            "iss": {
                "p": rows(&m.p),
                "theta": m.theta,
                "structure": m.structure.as_str(),
                "given": m.given,
                "margin": m.margin,
            }
        }),
    }
}

/// Prints the explicit law's summary (or writes its JSON), and draws it to `svg =
/// (FILE, --slice-at)`.
pub fn law(
    path: &Path,
    json: Option<&Path>,
    svg: Option<(&Path, Option<&str>)>,
    out: &mut dyn Write,
) -> Result<(), Error> {
    let p = load_problem(path)?;
    // Check the slice before the (longer) law computation.
    let slice = match svg {
        Some((_, at)) => super::svg::parse_slice(at, &p)?,
        None => None,
    };
    let l = compute(&p)?;
    if let Some((target, _)) = svg {
        super::svg::law(&p, &l, target, slice.as_ref())?;
    }
    let mut lyapunov = lyapunov_lines(&l);
    if let Some(ei) = &l.ellipsoid_interpolation {
        lyapunov += &super::sets::ellipsoid_lines(&ei.controllers);
    }
    // The cost of a QP interpolation (its P_i, or the ISS P and θ), in law.toml's units.
    let cost = l.qp_interpolation.as_ref().map(|qi| cost_json(&qi.cost));
    let write_json = |doc: serde_json::Value, target: &Path, out: &mut dyn Write| {
        let doc = serde_json::to_string_pretty(&doc).map_err(|err| CliError::Serialise {
            what: "the law",
            message: err.to_string(),
        })? + "\n";
        if target == Path::new("-") {
            let _ = out.write_all(doc.as_bytes());
            return Ok(true);
        }
        std::fs::write(target, doc).map_err(CliError::io("write", target))?;
        Ok::<bool, CliError>(false)
    };
    let Some(e) = &l.explicit else {
        if let Some(target) = json {
            // An implicit law has no regions: its name, kind and cost.
            let mut doc = serde_json::json!({
                "name": p.name,
                "kind": l.kind.as_str(),
                "explicit": false,
            });
            if let Some(c) = cost {
                doc["cost"] = c;
            }
            if let Some(ei) = &l.ellipsoid_interpolation {
                doc["ellipsoids"] = ei.controllers.iter().map(|e| e.to_json()).collect();
            }
            if write_json(doc, target, out)? {
                return Ok(());
            }
        }
        let _ = write!(
            out,
            "{}: law.explicit = false: the {} law is evaluated online (implicit); nothing to list\n{lyapunov}",
            p.name,
            l.kind.as_str()
        );
        return Ok(());
    };
    // A law that fails its certificate is listed (with the failures) but is no success:
    // exit 1, as for `icgen verify`.
    let verdict = match &l.certificate {
        Some(c) if !c.holds() => Err(uncertified(c)),
        _ => Ok(()),
    };
    if let Some(target) = json {
        let mut doc = e.to_json();
        if let Some(c) = &l.certificate {
            doc["certificate"] = certificate_json(c)?;
        }
        if let Some(c) = cost {
            doc["cost"] = c;
        }
        if write_json(doc, target, out)? {
            return verdict;
        }
    }
    let mut s = format!(
        "{}: explicit {} law, {} regions ({} before merging), {} distinct affine laws, Lipschitz constant {:.4}\n",
        p.name,
        l.kind.as_str(),
        e.regions.len(),
        e.regions_before_merge,
        e.laws.len(),
        e.lipschitz()
    ) + &lyapunov;
    if p.operating_point.is_some() {
        // The regions and laws below are those the deviation entry points evaluate.
        s += "(x and u below are deviations from the operating point: x - x_eq, u - u_eq)\n";
    }
    for (i, law) in e.laws.iter().enumerate() {
        let rows: Vec<String> = (0..law.f.nrows())
            .map(|r| {
                let c: Vec<String> = law.f.row(r).iter().map(|v| fixed(*v, 4)).collect();
                format!("[{}] x {}", c.join(" "), offset(law.g[r], 4))
            })
            .collect();
        let count = e.regions.iter().filter(|r| r.law == i).count();
        s += &format!(
            "  law {i}: u = {} ({count} region{})\n",
            rows.join("; "),
            if count == 1 { "" } else { "s" }
        );
    }
    if let Some(c) = &l.certificate {
        s += &certificate_text(c);
    }
    let _ = out.write_all(s.as_bytes());
    verdict
}

fn uncertified(c: &Certificate) -> Error {
    CliError::CertificateFails {
        violations: c.violations.len(),
        input_margin: c.input_margin,
        domain_margin: c.domain_margin,
    }
    .into()
}

fn certificate_text(c: &Certificate) -> String {
    let mut s = format!(
        "certificate: {} ({} vertex checks; worst input margin {:.3e}, worst domain margin {:.3e}: the least slack of an input inside U and of a successor inside the domain, >= 0 where the law holds up to rounding, negative where it is violated{})\n",
        if c.holds() { "holds" } else { "FAILS" },
        c.checks,
        // A zero slack is printed unsigned ("-0.000e0" reads as a violation).
        c.input_margin + 0.0,
        c.domain_margin + 0.0,
        match c.coefficient_increase {
            Some(v) => format!(", largest change of c* along a successor {v:.3e}"),
            None => String::new(),
        }
    );
    for v in c.violations.iter().take(20) {
        if v.vertex.is_empty() {
            s += &format!("  partition: {} (by {:.3e})\n", v.what, v.amount);
        } else {
            s += &format!(
                "  region {} vertex {:?}: {} (by {:.3e})\n",
                v.region, v.vertex, v.what, v.amount
            );
        }
    }
    if c.violations.len() > 20 {
        s += &format!("  … and {} more\n", c.violations.len() - 20);
    }
    s
}

/// The certificate as JSON: its fields (margins and amounts in the normalised units the
/// law was certified in), `holds`, and a note on those units.
fn certificate_json(c: &Certificate) -> Result<serde_json::Value, Error> {
    let mut v = serde_json::to_value(c).map_err(|err| CliError::Serialise {
        what: "the certificate",
        message: err.to_string(),
    })?;
    v["holds"] = serde_json::Value::Bool(c.holds());
    v["units"] = serde_json::Value::String(
        "margins, amounts and vertices in icgen's normalised units (Ω_max, U and W have \
         unit-size bounding boxes up to a factor of two); margins are least slacks: >= 0 (up to rounding) where the check holds, negative where it is violated"
            .into(),
    );
    Ok(v)
}

/// Runs the certificate (and writes it as JSON to `json`, `-` for standard output
/// instead of the listing); an error (exit 1) when it does not hold.
pub fn verify(path: &Path, json: Option<&Path>, out: &mut dyn Write) -> Result<(), Error> {
    let p = load_problem(path)?;
    let l = compute(&p)?;
    let Some(c) = &l.certificate else {
        return Err(CliError::Usage(format!(
            "{}: there is no explicit law to verify (law.explicit = false)",
            p.name
        ))
        .into());
    };
    if let Some(target) = json {
        let doc = serde_json::json!({ "name": p.name, "certificate": certificate_json(c)? });
        let doc = serde_json::to_string_pretty(&doc).map_err(|err| CliError::Serialise {
            what: "the certificate",
            message: err.to_string(),
        })? + "\n";
        if target == Path::new("-") {
            let _ = out.write_all(doc.as_bytes());
            return if c.holds() {
                Ok(())
            } else {
                Err(uncertified(c))
            };
        }
        std::fs::write(target, doc).map_err(CliError::io("write", target))?;
    }
    let _ = write!(out, "{}: {}", p.name, certificate_text(c));
    if c.holds() {
        Ok(())
    } else {
        Err(uncertified(c))
    }
}
