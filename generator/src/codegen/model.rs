//! The target-neutral model the templates render: names, dimensions, tables as exact
//! literals, and the banner stating what the law guarantees. Every number, decision and
//! piece of text is made here; the templates only lay it out.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use sha2::{Digest, Sha256};

use super::literal::{index_type, real_literal};
use super::{CodegenError, EmissionLaw, Target};
use crate::bst::Tree;
use crate::control::ProblemLaw;
use crate::spec::{OutOfDomain, Problem, Real};
use crate::tol::FLOAT_SLACK_FACTOR;

/// Everything a template needs.
#[derive(Clone, Debug, Serialize)]
pub struct LawModel {
    /// Prefix of the public symbols (`<prefix>_eval`) and the file names.
    pub prefix: String,
    /// Prefix of the public macros (`<PREFIX>_NX`).
    pub macro_prefix: String,
    /// `double`/`float` in C, `f64`/`f32` in Rust.
    pub real_type: &'static str,
    /// `uint8_t`… in C, `u8`… in Rust.
    pub index_type: &'static str,
    pub nx: usize,
    pub nu: usize,
    /// Rows of every affine law: `nu`, or `nu + 1` with c*.
    pub n_out: usize,
    pub depth: usize,
    pub n_internal: usize,
    pub root: usize,
    pub n_hyperplanes: usize,
    pub n_laws: usize,
    pub n_regions: usize,
    pub n_domain: usize,
    /// Rows `a` of the tested hyperplanes, each as comma-separated literals.
    pub hyperplane_a: Vec<String>,
    pub hyperplane_b: String,
    pub node_hyperplane: String,
    pub node_left: String,
    pub node_right: String,
    pub n_leaves: usize,
    /// Per leaf: its law.
    pub leaf_law: String,
    /// Per leaf l: its domain rows are `leaf_rows[begin[l]..begin[l + 1]]`.
    pub leaf_rows_begin: String,
    /// `n_leaves + 1`.
    pub leaf_rows_begin_len: usize,
    pub leaf_rows: String,
    pub n_leaf_rows: usize,
    /// The most domain rows one leaf tests (0: the bounding box decides alone).
    pub max_leaf_rows: usize,
    /// The domain's bounding box.
    pub box_lower: String,
    pub box_upper: String,
    /// Per law, per output row: the row of F.
    pub law_f: Vec<Vec<String>>,
    /// Per law: g.
    pub law_g: Vec<String>,
    pub domain_a: Vec<String>,
    pub domain_b: String,
    pub domain_slack: String,
    /// `(lower, upper)` when U is a box.
    pub u_box: Option<(String, String)>,
    /// Rows of U (used when U is not a box).
    pub u_a: Vec<String>,
    pub u_b: String,
    pub n_u: usize,
    pub safe_input: String,
    pub out_of_domain_safe: bool,
    pub emit_coefficient: bool,
    /// Comment lines (without comment markers) at the top of every file.
    pub banner: Vec<String>,
    /// Bytes of all emitted tables.
    pub table_bytes: usize,
}

impl LawModel {
    /// Builds the model of `emission` located by `tree`, for `target`.
    pub fn new(
        p: &Problem,
        source: &[u8],
        l: &ProblemLaw,
        emission: &EmissionLaw,
        tree: &Tree,
        target: Target,
    ) -> Result<LawModel, CodegenError> {
        let real = p.codegen.real;
        let law = &emission.law;
        let nx = p.nx;
        let n_out = emission.n_out();
        let tables = tree.leaf_tables(&law.domain, &p.tol)?;
        let lit = |v: f64, table: &str, index: String| real_literal(v, real, target, table, &index);
        let row = |values: &[f64], table: &str, index: &str| -> Result<String, CodegenError> {
            values
                .iter()
                .enumerate()
                .map(|(j, v)| lit(*v, table, format!("{index}][{j}")))
                .collect::<Result<Vec<_>, _>>()
                .map(|v| v.join(", "))
        };
        let list = |values: &[f64], table: &str| -> Result<String, CodegenError> {
            values
                .iter()
                .enumerate()
                .map(|(j, v)| lit(*v, table, j.to_string()))
                .collect::<Result<Vec<_>, _>>()
                .map(|v| v.join(", "))
        };
        let join = |values: &[usize]| {
            values
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };

        let mut hyperplane_a = Vec::with_capacity(tree.hyperplanes.len());
        let mut hyperplane_b = Vec::with_capacity(tree.hyperplanes.len());
        for (i, (a, b)) in tree.hyperplanes.iter().enumerate() {
            hyperplane_a.push(row(a.as_slice(), "hyperplane_a", &i.to_string())?);
            hyperplane_b.push(*b);
        }
        let mut law_f = Vec::with_capacity(law.laws.len());
        let mut law_g = Vec::with_capacity(law.laws.len());
        for (k, al) in law.laws.iter().enumerate() {
            let rows = (0..n_out)
                .map(|r| {
                    let f: Vec<f64> = al.f.row(r).iter().copied().collect();
                    row(&f, "law_f", &format!("{k}][{r}"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            law_f.push(rows);
            law_g.push(row(al.g.as_slice(), "law_g", &k.to_string())?);
        }
        let domain_rows = law.domain.rows();
        let domain_a = domain_rows
            .iter()
            .enumerate()
            .map(|(i, (a, _))| row(a.as_slice(), "domain_a", &i.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        let domain_b: Vec<f64> = domain_rows.iter().map(|(_, b)| *b).collect();
        let scale = domain_b.iter().fold(1.0_f64, |m, b| m.max(b.abs()));
        let slack = match real {
            Real::Double => p.tol.containment() * scale,
            Real::Float => {
                p.tol
                    .containment()
                    .max(FLOAT_SLACK_FACTOR * nx as f64 * f32::EPSILON as f64)
                    * scale
            }
        };
        let u_box = match &p.u_box {
            Some(bx) => Some((
                list(bx.lower.as_slice(), "u_lower")?,
                list(bx.upper.as_slice(), "u_upper")?,
            )),
            None => None,
        };
        let u_rows = p.u.rows();
        let u_a = u_rows
            .iter()
            .enumerate()
            .map(|(i, (a, _))| row(a.as_slice(), "u_a", &i.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        let u_b: Vec<f64> = u_rows.iter().map(|(_, b)| *b).collect();

        let n_leaves = tables.leaf_law.len();
        let n_leaf_rows = tables.n_leaf_rows();
        let mut begin = vec![0];
        let mut flat_rows = Vec::with_capacity(n_leaf_rows);
        for rows in &tables.leaf_rows {
            flat_rows.extend_from_slice(rows);
            begin.push(flat_rows.len());
        }
        let (index_c, index_rust, index_bytes) = index_type(
            (tables.n_internal + n_leaves)
                .max(tree.hyperplanes.len())
                .max(law.laws.len())
                .max(domain_rows.len())
                .max(n_leaf_rows + 1)
                .saturating_sub(1),
        );
        let real_bytes = match real {
            Real::Double => 8,
            Real::Float => 4,
        };
        let u_entries = match &p.u_box {
            Some(_) => 2 * p.nu,
            None => u_rows.len() * (p.nu + 1),
        };
        let max_leaf_rows = tables.max_leaf_rows();
        let domain_entries = if max_leaf_rows > 0 {
            domain_rows.len() * (nx + 1)
        } else {
            0
        };
        let table_bytes = real_bytes
            * (tree.hyperplanes.len() * (nx + 1)
                + law.laws.len() * n_out * (nx + 1)
                + domain_entries
                + 2 * nx
                + u_entries
                + p.nu)
            + index_bytes
                * (3 * tables.n_internal
                    + n_leaves
                    + if max_leaf_rows > 0 {
                        n_leaves + 1 + n_leaf_rows
                    } else {
                        0
                    });

        let mut model = LawModel {
            prefix: p.codegen.prefix.clone(),
            macro_prefix: p.codegen.prefix.to_ascii_uppercase(),
            real_type: match (target, real) {
                (Target::C, Real::Double) => "double",
                (Target::C, Real::Float) => "float",
                (Target::Rust, Real::Double) => "f64",
                (Target::Rust, Real::Float) => "f32",
            },
            index_type: match target {
                Target::C => index_c,
                Target::Rust => index_rust,
            },
            nx,
            nu: p.nu,
            n_out,
            depth: tree.depth,
            n_internal: tables.n_internal,
            root: tables.root,
            n_hyperplanes: tree.hyperplanes.len(),
            n_laws: law.laws.len(),
            n_regions: law.regions.len(),
            n_domain: domain_rows.len(),
            hyperplane_a,
            hyperplane_b: list(&hyperplane_b, "hyperplane_b")?,
            node_hyperplane: join(&tables.hyperplane),
            node_left: join(&tables.left),
            node_right: join(&tables.right),
            n_leaves,
            leaf_law: join(&tables.leaf_law),
            leaf_rows_begin: join(&begin),
            leaf_rows_begin_len: begin.len(),
            leaf_rows: join(&flat_rows),
            n_leaf_rows,
            max_leaf_rows,
            box_lower: list(tables.box_lower.as_slice(), "box_lower")?,
            box_upper: list(tables.box_upper.as_slice(), "box_upper")?,
            law_f,
            law_g,
            domain_a,
            domain_b: list(&domain_b, "domain_b")?,
            domain_slack: lit(slack, "domain_slack", "0".into())?,
            u_box,
            u_a,
            u_b: list(&u_b, "u_b")?,
            n_u: u_rows.len(),
            safe_input: list(p.codegen.safe_input.as_slice(), "safe_input")?,
            out_of_domain_safe: p.codegen.out_of_domain == OutOfDomain::Safe,
            emit_coefficient: emission.with_coefficient,
            banner: Vec::new(),
            table_bytes,
        };
        model.banner = banner(p, source, l, emission, tree, target, &model, slack);
        Ok(model)
    }
}

fn matrix(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            let r: Vec<String> = m.row(i).iter().map(|v| format!("{v:?}")).collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

fn vector(v: &DVector<f64>) -> String {
    let r: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", r.join(", "))
}

fn set_lines(name: &str, set: &crate::geometry::Polytope, out: &mut Vec<String>) {
    out.push(format!("  {name}: {} rows a.x <= b", set.n_rows()));
    for (a, b) in set.rows() {
        out.push(format!("    {} . x <= {b:?}", vector(&a)));
    }
}

#[allow(clippy::too_many_arguments)]
fn banner(
    p: &Problem,
    source: &[u8],
    l: &ProblemLaw,
    emission: &EmissionLaw,
    tree: &Tree,
    target: Target,
    m: &LawModel,
    slack: f64,
) -> Vec<String> {
    let hash: String = Sha256::digest(source)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let law = &emission.law;
    let report = tree.report();
    let cert = &emission.certificate;
    let mut s = Vec::new();
    s.push(format!(
        "{}: explicit {} control law, generated by icgen {}.",
        p.name,
        l.kind.as_str(),
        env!("CARGO_PKG_VERSION")
    ));
    s.push(format!("Input: law.toml with SHA-256 {hash}."));
    s.push(format!(
        "Regenerate with `icgen --target {} law.toml`; do not edit: the tables are certified as a whole.",
        target.as_str()
    ));
    s.push(String::new());
    s.push(format!(
        "Plant: x+ = A_j x + B_j u{}, nx = {}, nu = {}{}, {} model {} (any convex combination, varying in time):",
        if p.w.is_some() { " + D w" } else { "" },
        p.nx,
        p.nu,
        if p.w.is_some() { format!(", nw = {}", p.nw) } else { String::new() },
        p.model.len(),
        if p.model.len() == 1 { "vertex" } else { "vertices" }
    ));
    for (j, v) in p.model.iter().enumerate() {
        s.push(format!("  A_{} = {}", j + 1, matrix(&v.a)));
        s.push(format!("  B_{} = {}", j + 1, matrix(&v.b)));
    }
    if let Some(d) = &p.d {
        s.push(format!("  D = {}", matrix(d)));
    }
    s.push("Constraints:".into());
    set_lines("X (state)", &p.x, &mut s);
    match &p.u_box {
        Some(bx) => s.push(format!(
            "  U (input): box {} <= u <= {}",
            vector(&bx.lower),
            vector(&bx.upper)
        )),
        None => set_lines("U (input)", &p.u, &mut s),
    }
    if let Some(w) = &p.w {
        set_lines("W (disturbance)", w, &mut s);
    }
    s.push("Domain (the set the law is certified on; table domain_a, domain_b):".into());
    set_lines("domain", &law.domain, &mut s);
    s.push(String::new());
    s.push(format!(
        "Law: {} regions ({} before merging), {} affine laws{}; Lipschitz constant {:.6}.",
        law.regions.len(),
        law.regions_before_merge,
        law.laws.len(),
        if emission.with_coefficient {
            ", each with the interpolation coefficient c*(x) as a last row"
        } else {
            ""
        },
        law.lipschitz()
    ));
    s.push(format!(
        "Tree: depth {}, {} nodes ({} tests, {} leaves), {} hyperplanes; tables {} bytes; at most {} multiply-adds per call.",
        report.depth,
        report.n_nodes,
        report.n_internal,
        report.n_leaves,
        report.n_used_hyperplanes,
        m.table_bytes,
        (report.depth + m.max_leaf_rows + m.n_out) * p.nx
    ));
    s.push(format!(
        "Domain check: the bounding box, then at most {} of the {} domain rows (those the reached leaf's cell extends beyond).",
        m.max_leaf_rows, m.n_domain
    ));
    if cert.holds() {
        s.push(format!(
            "Certificate: HOLDS. At every region vertex, for every model vertex and every vertex of W, u lies in U and the successor lies in the domain ({} checks; worst input margin {:.3e}, worst domain margin {:.3e}){}.",
            cert.checks,
            cert.input_margin,
            cert.domain_margin,
            match cert.coefficient_increase {
                Some(v) => format!("; c* never increases along a successor (largest change {v:.3e})"),
                None => String::new(),
            }
        ));
        s.push(
            "Guarantee: for x in the domain and any plant in the convex hull of the model vertices"
                .into(),
        );
        s.push(
            "(and any w in W), u = law(x) lies in U and the successor lies in the domain again, so from"
                .into(),
        );
        s.push(format!(
            "any state of the domain every constraint holds for all time, up to the tolerances below and {} rounding.",
            m.real_type
        ));
    } else {
        s.push(format!(
            "Certificate: NOT CERTIFIED. {} violation(s) of recursive feasibility were found (see `icgen verify`);",
            cert.violations.len()
        ));
        s.push("this code was emitted with --allow-uncertified and carries NO guarantee.".into());
    }
    s.push(format!(
        "Tolerances: certificate containment {:e}; the domain check accepts a.x <= b + {slack:e}.",
        p.tol.containment()
    ));
    s.push(String::new());
    let fallback = if m.out_of_domain_safe {
        format!("the safe input {}", vector(&p.codegen.safe_input))
    } else if p.u_box.is_some() {
        "the law of the leaf the tree reaches, clamped to U per channel".to_string()
    } else {
        "the law of the leaf the tree reaches, scaled towards the origin into U".to_string()
    };
    let c_note = if emission.with_coefficient {
        "; c* = 1"
    } else {
        ""
    };
    s.push("Status (return value):".into());
    s.push(format!(
        "  0  x is in the domain: u = law(x), brought into U as a last safety net against rounding{}.",
        if emission.with_coefficient {
            "; c* in [0, 1]"
        } else {
            ""
        }
    ));
    s.push(format!(
        "  1  x is outside the domain: u = {fallback}{c_note}. No guarantee holds there."
    ));
    s.push(format!(
        "  2  x has a NaN or an infinity: u = the safe input {}{c_note}.",
        vector(&p.codegen.safe_input)
    ));
    s.push("Tie rule: a state on a tested hyperplane a.x = b takes the a.x <= b side; on a facet shared".into());
    s.push("by two regions both laws agree (the law is continuous), up to rounding.".into());
    s.push("Do not compile with -ffast-math: the NaN test relies on IEEE arithmetic.".into());
    s
}
