//! `icgen check LAW.toml`: validate and summarise.

use std::io::Write;
use std::path::Path;

use crate::geometry::{GeometryError, Polytope};
use crate::model::{
    check_stabilisable, spectral_radius, Discretisation, Realisation, RealisationKind, Sampling,
};
use crate::spec::{load_problem, InnerController, OuterController, Problem};
use crate::text::count;
use crate::Error;
use crate::Tol;

/// Validates `path` and writes the summary to `out`.
pub fn check(path: &Path, out: &mut dyn Write) -> Result<(), Error> {
    let p = load_problem(path)?;
    let text = summary(&p)?;
    // A closed stdout (e.g. `| head`) is not an icgen failure.
    let _ = out.write_all(text.as_bytes());
    Ok(())
}

/// Sets of more states than this are summarised without their vertex count: a set of
/// n states can have exponentially many (a box: 2^n), and counting is not validation.
const COUNT_VERTICES_UP_TO_STATES: usize = 4;

fn set_line(label: &str, p: &Polytope, tol: &Tol) -> Result<String, GeometryError> {
    if p.dim() > COUNT_VERTICES_UP_TO_STATES {
        return Ok(format!(
            "  {label}: {} rows (vertices not counted in {} dimensions)\n",
            p.n_rows(),
            p.dim()
        ));
    }
    let v = p.vertices(tol)?;
    Ok(format!(
        "  {label}: {} rows, {} vertices\n",
        p.n_rows(),
        v.len()
    ))
}

fn matrix_inline(m: &nalgebra::DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            let r: Vec<String> = m.row(i).iter().map(|v| format!("{v}")).collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

/// The realisation of an input–output plant: how the state is built, the matrices, and
/// the state constraints with their bounding box.
fn realisation(r: &Realisation, x: &Polytope, tol: &Tol) -> Result<String, GeometryError> {
    let io = &r.io;
    let (s_ord, p, m) = (io.order(), io.ny(), io.nu());
    let plural = |n: usize, word: &str| count(n, word, &format!("{word}s"));
    let mut s = format!(
        "input-output plant (6.1): order s = {s_ord}, {}, {}, {}; {} realisation {}\n",
        plural(p, "output"),
        plural(m, "input"),
        plural(io.vertices().len(), "coefficient set"),
        r.kind.as_str(),
        match r.kind {
            RealisationKind::Nominal => "(6.4)-(6.6)",
            RealisationKind::Robust => "(6.12)-(6.14)",
        }
    );
    s += &format!("  x = T z, z = [{}]\n", r.history_labels().join("; "));
    for (j, c) in io.vertices().iter().enumerate() {
        let list = |ms: &[nalgebra::DMatrix<f64>]| {
            ms.iter().map(matrix_inline).collect::<Vec<_>>().join(", ")
        };
        s += &format!(
            "  coefficient set {}: E = {}; N = {}\n",
            j + 1,
            list(&c.e),
            list(&c.n)
        );
    }
    s += &format!("  T = {}\n", matrix_inline(&r.t));
    for (j, v) in r.vertices.iter().enumerate() {
        let tag = if r.vertices.len() == 1 {
            String::new()
        } else {
            format!("_{}", j + 1)
        };
        s += &format!(
            "  A{tag} = {}, B{tag} = {}\n",
            matrix_inline(&v.a),
            matrix_inline(&v.b)
        );
    }
    if let Some(d) = &r.d {
        s += &format!("  D = {}\n", matrix_inline(d));
    }
    s += &format!("  C = {}\n", matrix_inline(&r.c));
    let bounds: Vec<String> = (0..x.dim())
        .map(|i| {
            let e = nalgebra::DVector::from_fn(x.dim(), |k, _| if k == i { 1.0 } else { 0.0 });
            let hi = x.support(&e, tol)?.0;
            let lo = -x.support(&-e, tol)?.0;
            Ok(format!(
                "x_{} in [{}, {}]",
                i + 1,
                crate::text::significant(lo, 6),
                crate::text::significant(hi, 6)
            ))
        })
        .collect::<Result<_, GeometryError>>()?;
    s += &format!(
        "  X by {}: {} rows, {}\n",
        match r.kind {
            RealisationKind::Nominal => "(6.10)",
            RealisationKind::Robust => "Y^s x U^(s-1)",
        },
        x.n_rows(),
        bounds.join(", ")
    );
    Ok(s)
}

/// A continuous-time plant: how it was sampled and the discrete-time model it gave.
fn sampled(sm: &Sampling, p: &Problem) -> String {
    let mut s = format!(
        "continuous-time plant sampled every T = {} by {}:\n",
        sm.sample_time,
        match sm.method {
            Discretisation::ZeroOrderHold =>
                "zero-order hold (A = e^(A_c T), B = ∫ e^(A_c t) dt B_c)",
            Discretisation::ForwardEuler => "forward Euler (A = I + T A_c, B = T B_c)",
        }
    );
    let q = p.system.model().vertices().len();
    for (j, v) in p.system.model().vertices().iter().enumerate() {
        let tag = if q == 1 {
            String::new()
        } else {
            format!("_{}", j + 1)
        };
        s += &format!(
            "  A{tag} = {}, B{tag} = {}\n",
            matrix_inline(&v.a),
            matrix_inline(&v.b)
        );
    }
    if let Some(d) = p.system.model().disturbance().map(|d| d.d()) {
        s += &format!("  D = {}\n", matrix_inline(d));
    }
    s
}

/// What `check` can test cheaply beyond validity: every model vertex stabilisable (PBH),
/// and every given gain stabilising every model vertex (spectral radius of A_j + B_j K).
fn warnings(p: &Problem) -> Vec<String> {
    let vertices = p.system.model().vertices();
    let mut out = Vec::new();
    for (j, v) in vertices.iter().enumerate() {
        if let Err(e) = check_stabilisable(&v.a, &v.b, &p.tol) {
            out.push(format!(
                "model vertex {}: {}",
                j + 1,
                e.to_string().trim_start_matches("LQR: ")
            ));
        }
    }
    let mut gains: Vec<(String, &nalgebra::DMatrix<f64>)> = Vec::new();
    if let InnerController::Gain(k) = &p.inner {
        gains.push(("inner.gain".into(), k));
    }
    if let Some(OuterController::Saturated { gain, .. }) = &p.outer {
        gains.push(("outer.gain".into(), gain));
    }
    for (i, c) in p.controllers.iter().enumerate() {
        if let InnerController::Gain(k) = &c.gain {
            gains.push((format!("controller[{}].gain", i + 1), k));
        }
    }
    for (key, k) in gains {
        for (j, v) in vertices.iter().enumerate() {
            let r = spectral_radius(&(&v.a + &v.b * k));
            if r.is_nan() || r >= 1.0 {
                out.push(format!(
                    "{key} does not stabilise model vertex {} (spectral radius of A + B K = {r:.4} >= 1): no set is invariant under it; choose a stabilising gain (or lqr weights)",
                    j + 1
                ));
            }
        }
    }
    out
}

/// The human summary of a valid problem.
pub fn summary(p: &Problem) -> Result<String, Error> {
    let mut s = String::new();
    let warnings = warnings(p);
    if warnings.is_empty() {
        s += &format!("{}: valid\n", p.name);
    } else {
        s += &format!(
            "{}: valid, with {} (the later stages will fail or give a weak law)\n",
            p.name,
            count(warnings.len(), "warning", "warnings")
        );
    }
    s += &format!("  nx = {}, nu = {}, nw = {}\n", p.nx(), p.nu(), p.nw());
    s += &format!("  model vertices: {}\n", p.system.model().vertices().len());
    if p.signals.given {
        let list = |n: usize, label: &dyn Fn(usize) -> String| {
            (0..n).map(label).collect::<Vec<_>>().join(", ")
        };
        let sg = &p.signals;
        s += &format!(
            "  signals: x = {}; u = {}{}\n",
            list(sg.x.len(), &|i| sg.x_label(i)),
            list(sg.u.len(), &|i| sg.u_label(i)),
            if sg.y.is_empty() {
                String::new()
            } else {
                format!("; y = {}", list(sg.y.len(), &|i| sg.y_label(i)))
            }
        );
    }
    if let Some(op) = &p.operating_point {
        let list = |v: &nalgebra::DVector<f64>| {
            let parts: Vec<String> = v.iter().map(|e| crate::text::significant(*e, 6)).collect();
            format!("[{}]", parts.join(", "))
        };
        s += &format!(
            "  operating point: x_eq = {}, u_eq = {} ({}); the constraints below are deviations from it\n",
            list(&op.x),
            list(&op.u),
            match op.model {
                crate::spec::OperatingModel::Deviation => "A and B act on deviations",
                crate::spec::OperatingModel::Absolute =>
                    "A and B act on absolute signals; an equilibrium of every model vertex",
            }
        );
    }
    if let Some(r) = &p.realisation {
        s += &realisation(r, p.system.x(), &p.tol)?;
    }
    if let Some(sm) = &p.sampling {
        s += &sampled(sm, p);
    }
    s += "constraint sets:\n";
    // Counted in normalised units: a W of ±1e9 is a box, not a line, for the rank tests
    // of the enumeration.
    s += &set_line("X", &p.scaling.state_set(p.system.x()), &p.tol)?;
    s += &set_line("U", &p.scaling.input_set(p.system.u()), &p.tol)?;
    if let Some(w) = p.system.model().disturbance().map(|d| d.w()) {
        s += &set_line("W", &p.scaling.disturbance_set(w), &p.tol)?;
    }
    s += "controllers:\n";
    s += &match &p.inner {
        InnerController::Gain(k) => format!("  inner: gain K = {}\n", matrix_inline(k)),
        InnerController::Lqr { q, r } => format!(
            "  inner: LQR with Q = {}, R = {}\n",
            matrix_inline(q),
            matrix_inline(r)
        ),
    };
    s += &match &p.outer {
        None => "  outer: none\n".to_string(),
        Some(OuterController::Vertex { horizon }) => {
            format!("  outer: vertex control over C_N, N = {horizon}\n")
        }
        Some(OuterController::Saturated {
            gain,
            max_iterations,
        }) => format!(
            "  outer: saturated, K_s = {}{}\n",
            matrix_inline(gain),
            match max_iterations {
                Some(n) => format!(", Procedure 2.4 capped at {n} iterations"),
                None => String::new(),
            }
        ),
    };
    for (i, c) in p.controllers.iter().enumerate() {
        let gain = match &c.gain {
            InnerController::Gain(k) => format!("gain K = {}", matrix_inline(k)),
            InnerController::Lqr { q, r } => {
                format!(
                    "LQR with Q = {}, R = {}",
                    matrix_inline(q),
                    matrix_inline(r)
                )
            }
        };
        // With the ISS cost, or over ellipsoids, the controllers have no weights.
        let ellipsoidal = p.law.kind == crate::spec::LawKind::InterpolatingEllipsoids;
        let cost = match (&p.iss, &c.lyapunov) {
            _ if ellipsoidal => match p.ellipsoids.get(i + 1).and_then(|e| e.given.as_ref()) {
                Some(pm) => format!(", given ellipsoid P = {}", matrix_inline(pm)),
                None => format!(
                    ", ellipsoid by the LMI ({})",
                    if c.saturated { "2.55" } else { "2.29" }
                ),
            },
            (Some(_), _) => String::new(),
            (None, Some(pm)) => format!(
                ", weights Q = {}, R = {}, given P = {}",
                matrix_inline(&c.weight_q),
                matrix_inline(&c.weight_r),
                matrix_inline(pm)
            ),
            (None, None) => format!(
                ", weights Q = {}, R = {}",
                matrix_inline(&c.weight_q),
                matrix_inline(&c.weight_r)
            ),
        };
        s += &format!(
            "  controller[{}] (controller {} of the interpolation): {gain}{cost}{}\n",
            i + 1,
            i + 2,
            if c.saturated { ", saturated" } else { "" }
        );
    }
    if let Some(iss) = &p.iss {
        s += &format!(
            "  ISS cost (Sect. 5.5, [law.iss]): Q = {}, R = {}, {}\n",
            matrix_inline(&iss.q),
            matrix_inline(&iss.r),
            match &iss.given {
                Some(pm) => format!("given P = {}", matrix_inline(pm)),
                None => format!("P by the LMI (5.73), {} (min θ)", iss.structure.as_str()),
            }
        );
    }
    if let Some(e) = p.ellipsoids.first() {
        s += &format!(
            "  controller 1 ([inner]) of the interpolation over ellipsoids: {}{}\n",
            if e.saturated {
                "saturated, u = sat(K_1 x)"
            } else {
                "linear, u = K_1 x"
            },
            match &e.given {
                Some(pm) => format!(", given ellipsoid P = {}", matrix_inline(pm)),
                None => format!(
                    ", ellipsoid by the LMI ({})",
                    if e.saturated { "2.55" } else { "2.29" }
                ),
            }
        );
    }
    for (i, d) in p.ellipsoid_designs.iter().enumerate() {
        use crate::spec::EllipsoidDesignKind as D;
        let gain = match (&d.gain, d.kind) {
            (Some(k), _) => format!(", K = {}", matrix_inline(k)),
            (None, D::SaturatedGain) => ", K by (2.58)".to_string(),
            (None, _) => ", K designed".to_string(),
        };
        let shape = match (&d.given_p, d.kind) {
            (Some(pm), _) => format!(", given P = {}", matrix_inline(pm)),
            (None, D::SaturatedGain) => ", E(P) and H by (2.29)".to_string(),
            (None, _) => String::new(),
        };
        let rate = if d.kind == D::Contractive {
            format!(", contraction rate {}", d.rate)
        } else {
            String::new()
        };
        s += &format!(
            "ellipsoid[{}]: design \"{}\" (LMI ({})){gain}{shape}{rate} (icgen sets reports it)\n",
            i + 1,
            d.kind.as_str(),
            d.kind.equation()
        );
    }
    s += &format!(
        "law: {} ({}, {})\n",
        p.law.kind.as_str(),
        if p.law.explicit {
            "explicit"
        } else {
            "implicit"
        },
        if !p.law.explicit {
            "no regions"
        } else if p.law.merge {
            "merge regions"
        } else {
            "no merging"
        }
    );
    if let crate::spec::LawKind::Mpc { horizon, terminal } = p.law.kind {
        s += &format!(
            "  horizon N = {horizon}, nominal model (first vertex), {}\n",
            if terminal {
                "terminal cost P and terminal set Ω_max of inner.lqr (3.24)"
            } else {
                "no terminal ingredients (Q on x_N, x_N ∈ X)"
            }
        );
    }
    s += &format!(
        "codegen: prefix {}, real {}, out of domain {}\n",
        p.codegen.prefix,
        p.codegen.real.as_str(),
        p.codegen.out_of_domain.as_str()
    );
    for n in &p.notes {
        s += &format!("note: {n}\n");
    }
    for w in &warnings {
        s += &format!("warning: {w}\n");
    }
    Ok(s)
}
