//! The Rust target: `<prefix>.rs`, one module with the tables, the entry points and the
//! runtime kernel copied verbatim from `runtime-rust/icgen_kernel.rs`. The syntax of
//! Rust — type names and literals — is the `filters` module; everything else comes from
//! the [`Emission`] model.

use askama::Template;

use super::emission::InputSet;
use super::{CodegenError, EllipsoidEmission, Emission, EmittedFile, LpEmission, QpEmission};

/// The hand-written kernel, part of every emitted `.rs` of an explicit law.
pub(crate) const KERNEL: &str = include_str!("../../../runtime-rust/icgen_kernel.rs");

/// The hand-written LP kernel, part of every emitted `.rs` of an implicit LP law.
pub(crate) const LP_KERNEL: &str = include_str!("../../../runtime-rust/icgen_lp.rs");

/// Its outer controller, appended to it: a saturated gain.
pub(crate) const LP_SATURATED: &str = include_str!("../../../runtime-rust/icgen_lp_saturated.rs");

/// Vertex control in its LP form (3.46): the outer controller of LP (4.10) (with
/// [`LP_VERTEX_OUTER`]) or the implicit vertex control law (after [`LP_VERTEX_LAW`]).
pub(crate) const LP_VERTEX: &str = include_str!("../../../runtime-rust/icgen_lp_vertex.rs");

/// Vertex control as the outer controller of LP (4.10).
pub(crate) const LP_VERTEX_OUTER: &str =
    include_str!("../../../runtime-rust/icgen_lp_vertex_outer.rs");

/// The implicit vertex control law (status, workspace, evaluation), before
/// [`LP_VERTEX`].
pub(crate) const LP_VERTEX_LAW: &str = include_str!("../../../runtime-rust/icgen_lp_vertex_law.rs");

/// The inner controller of LP (4.10), after the outer controller's file: the gain K.
pub(crate) const LP_INNER_GAIN: &str = include_str!("../../../runtime-rust/icgen_lp_inner_gain.rs");

/// The two-level law's join of its two levels, in the upper level's module.
pub(crate) const LP_TWO_LEVEL: &str = include_str!("../../../runtime-rust/icgen_lp_two_level.rs");

/// The hand-written QP kernel, part of every emitted `.rs` of an implicit QP law.
pub(crate) const QP_KERNEL: &str = include_str!("../../../runtime-rust/icgen_qp.rs");

/// The hand-written barrier kernel, part of every emitted `.rs` of an interpolation over
/// ellipsoids.
pub(crate) const ELLIPSOID_KERNEL: &str = include_str!("../../../runtime-rust/icgen_ellipsoid.rs");

#[derive(Template)]
#[template(path = "rust/ellipsoid_law.rs")]
struct EllipsoidModule<'a> {
    m: &'a EllipsoidEmission,
    kernel: &'a str,
}

#[derive(Template)]
#[template(path = "rust/law.rs")]
struct Module<'a> {
    m: &'a Emission,
    kernel: &'a str,
}

#[derive(Template)]
#[template(path = "rust/lp_tables.rs")]
struct LpTables<'a> {
    m: &'a LpEmission,
}

#[derive(Template)]
#[template(path = "rust/two_level_law.rs")]
struct TwoLevelModule<'a> {
    m: &'a LpEmission,
    lo: &'a LpEmission,
    lower: &'a str,
    upper: &'a str,
}

#[derive(Template)]
#[template(path = "rust/lp_law.rs")]
struct LpModule<'a> {
    m: &'a LpEmission,
    kernel: &'a str,
}

#[derive(Template)]
#[template(path = "rust/vertex_law.rs")]
struct VertexModule<'a> {
    m: &'a LpEmission,
    kernel: &'a str,
}

#[derive(Template)]
#[template(path = "rust/qp_law.rs")]
struct QpModule<'a> {
    m: &'a QpEmission,
    kernel: &'a str,
}

/// Rust spellings of the emission model's types and numbers.
mod filters {
    use askama::{Result, Values};

    use super::super::literal::real_list;
    pub use super::super::literal::shared_filters::indices;
    use crate::spec::Real;

    /// `f64` or `f32`.
    #[askama::filter_fn]
    pub fn real_type(real: &Real, _: &dyn Values) -> Result<&'static str> {
        Ok(match real {
            Real::Double => "f64",
            Real::Float => "f32",
        })
    }

    /// `u8`, `u16` or `u32` for 1, 2 or 4 bytes.
    #[askama::filter_fn]
    pub fn index_type(bytes: &usize, _: &dyn Values) -> Result<&'static str> {
        Ok(match bytes {
            1 => "u8",
            2 => "u16",
            _ => "u32",
        })
    }

    /// One number as an exact literal.
    #[askama::filter_fn]
    pub fn real(v: &f64, _: &dyn Values, real: &Real) -> Result<String> {
        Ok(real_list(&[*v], *real, ""))
    }

    /// Numbers as exact Rust literals, separated by ", ".
    #[askama::filter_fn]
    pub fn reals(v: &[f64], _: &dyn Values, real: &Real) -> Result<String> {
        Ok(real_list(v, *real, ""))
    }
}

/// `<prefix>.rs` from one template, with a final newline.
fn module<T: Template>(
    prefix: &str,
    t: &T,
    template: &'static str,
) -> Result<Vec<EmittedFile>, CodegenError> {
    let text = t.render().map_err(|e| CodegenError::Template {
        template,
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{prefix}.rs"),
        contents: text + "\n",
    }])
}

pub(super) fn render(m: &Emission) -> Result<Vec<EmittedFile>, CodegenError> {
    let kernel = KERNEL.trim_end();
    module(&m.prefix, &Module { m, kernel }, "rust/law.rs")
}

pub(super) fn render_lp(m: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    if let Some(lo) = m.lower.as_deref() {
        return render_two_level(m, lo);
    }
    let parts: &[&str] = if m.vertex_law {
        &[LP_VERTEX_LAW, LP_VERTEX]
    } else if m.vertex_outer.is_some() {
        &[LP_KERNEL, LP_VERTEX, LP_VERTEX_OUTER, LP_INNER_GAIN]
    } else {
        &[LP_KERNEL, LP_SATURATED, LP_INNER_GAIN]
    };
    let kernel = joined(parts);
    if m.vertex_law {
        return module(
            &m.prefix,
            &VertexModule { m, kernel: &kernel },
            "rust/vertex_law.rs",
        );
    }
    module(
        &m.prefix,
        &LpModule { m, kernel: &kernel },
        "rust/lp_law.rs",
    )
}

/// Kernel files, one after the other.
fn joined(parts: &[&str]) -> String {
    parts
        .iter()
        .map(|p| p.trim_end())
        .collect::<Vec<_>>()
        .join("\n\n")
}

/// `text` with every non-empty line indented by `by` spaces (for a module's body; the
/// kernels have no multi-line literals).
fn indented(text: &str, by: usize) -> String {
    let pad = " ".repeat(by);
    text.lines()
        .map(|l| {
            if l.is_empty() {
                String::new()
            } else {
                format!("{pad}{l}")
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The two-level law: each level's tables and kernel files in a module of its own,
/// `lower` and its child `upper`, where `icgen_lp_two_level.rs` joins them.
fn render_two_level(m: &LpEmission, lo: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let tables = |l| {
        LpTables { m: l }
            .render()
            .map_err(|e| CodegenError::Template {
                template: "rust/lp_tables.rs",
                message: e.to_string(),
            })
    };
    let lower = format!(
        "{}\n\n{}",
        tables(lo)?.trim_end(),
        joined(&[LP_KERNEL, LP_VERTEX, LP_VERTEX_OUTER, LP_INNER_GAIN])
    );
    let upper = format!(
        "{}\n\n{}",
        tables(m)?.trim_end(),
        joined(&[LP_KERNEL, LP_VERTEX, LP_VERTEX_OUTER, LP_TWO_LEVEL])
    );
    module(
        &m.prefix,
        &TwoLevelModule {
            m,
            lo,
            lower: &indented(&lower, 4),
            upper: &indented(&upper, 8),
        },
        "rust/two_level_law.rs",
    )
}

pub(super) fn render_qp(m: &QpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let kernel = QP_KERNEL.trim_end();
    module(&m.prefix, &QpModule { m, kernel }, "rust/qp_law.rs")
}

pub(super) fn render_ellipsoid(m: &EllipsoidEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let kernel = ELLIPSOID_KERNEL.trim_end();
    module(
        &m.prefix,
        &EllipsoidModule { m, kernel },
        "rust/ellipsoid_law.rs",
    )
}
