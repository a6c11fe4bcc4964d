//! The C target: `<prefix>.h` (API, banner) and `<prefix>.c` (tables, entry points and
//! the runtime kernel copied verbatim from `runtime-c/icgen_kernel.c`). The syntax of
//! C — type names and literals — is the `filters` module; everything else comes from
//! the [`Emission`] model.

use askama::Template;

use super::emission::InputSet;
use super::{CodegenError, Emission, EmittedFile, LpEmission, QpEmission};

/// The hand-written kernel, part of every emitted `.c` of an explicit law.
pub(crate) const KERNEL: &str = include_str!("../../../runtime-c/icgen_kernel.c");

/// The hand-written LP kernel, part of every emitted `.c` of an implicit LP law.
pub(crate) const LP_KERNEL: &str = include_str!("../../../runtime-c/icgen_lp.c");

/// Its outer controller, inserted after it: a saturated gain.
pub(crate) const LP_SATURATED: &str = include_str!("../../../runtime-c/icgen_lp_saturated.c");

/// Or vertex control in its LP form (3.46).
pub(crate) const LP_VERTEX: &str = include_str!("../../../runtime-c/icgen_lp_vertex.c");

/// The hand-written QP kernel, part of every emitted `.c` of an implicit QP law.
pub(crate) const QP_KERNEL: &str = include_str!("../../../runtime-c/icgen_qp.c");

#[derive(Template)]
#[template(path = "c/law.h")]
struct Header<'a> {
    m: &'a Emission,
}

#[derive(Template)]
#[template(path = "c/law.c")]
struct Source<'a> {
    m: &'a Emission,
    kernel: &'a str,
}

#[derive(Template)]
#[template(path = "c/lp_law.h")]
struct LpHeader<'a> {
    m: &'a LpEmission,
}

#[derive(Template)]
#[template(path = "c/lp_law.c")]
struct LpSource<'a> {
    m: &'a LpEmission,
    kernel: &'a str,
}

#[derive(Template)]
#[template(path = "c/qp_law.h")]
struct QpHeader<'a> {
    m: &'a QpEmission,
}

#[derive(Template)]
#[template(path = "c/qp_law.c")]
struct QpSource<'a> {
    m: &'a QpEmission,
    kernel: &'a str,
}

/// C spellings of the emission model's types and numbers.
mod filters {
    use askama::{Result, Values};

    use super::super::literal::real_list;
    pub use super::super::literal::shared_filters::indices;
    use crate::spec::Real;

    /// `double` or `float`.
    #[askama::filter_fn]
    pub fn real_type(real: &Real, _: &dyn Values) -> Result<&'static str> {
        Ok(match real {
            Real::Double => "double",
            Real::Float => "float",
        })
    }

    /// `uint8_t`, `uint16_t` or `uint32_t` for 1, 2 or 4 bytes.
    #[askama::filter_fn]
    pub fn index_type(bytes: &usize, _: &dyn Values) -> Result<&'static str> {
        Ok(match bytes {
            1 => "uint8_t",
            2 => "uint16_t",
            _ => "uint32_t",
        })
    }

    /// One number as an exact literal.
    #[askama::filter_fn]
    pub fn real(v: &f64, _: &dyn Values, real: &Real) -> Result<String> {
        Ok(real_list(&[*v], *real, "f"))
    }

    /// Numbers as exact C literals, separated by ", ".
    #[askama::filter_fn]
    pub fn reals(v: &[f64], _: &dyn Values, real: &Real) -> Result<String> {
        Ok(real_list(v, *real, "f"))
    }
}

/// One template rendered, its failure named.
fn rendered<T: Template>(t: &T, template: &'static str) -> Result<String, CodegenError> {
    t.render().map_err(|e| CodegenError::Template {
        template,
        message: e.to_string(),
    })
}

/// `<prefix>.h` and `<prefix>.c`, each with a final newline.
fn pair(prefix: &str, header: String, source: String) -> Vec<EmittedFile> {
    vec![
        EmittedFile {
            name: format!("{prefix}.h"),
            contents: header + "\n",
        },
        EmittedFile {
            name: format!("{prefix}.c"),
            contents: source + "\n",
        },
    ]
}

pub(super) fn render(m: &Emission) -> Result<Vec<EmittedFile>, CodegenError> {
    let header = rendered(&Header { m }, "c/law.h")?;
    let source = rendered(&Source { m, kernel: KERNEL }, "c/law.c")?;
    Ok(pair(&m.prefix, header, source))
}

pub(super) fn render_lp(m: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let header = rendered(&LpHeader { m }, "c/lp_law.h")?;
    let outer = if m.vertex_outer.is_some() {
        LP_VERTEX
    } else {
        LP_SATURATED
    };
    let kernel = format!("{LP_KERNEL}\n{outer}");
    let source = rendered(&LpSource { m, kernel: &kernel }, "c/lp_law.c")?;
    Ok(pair(&m.prefix, header, source))
}

pub(super) fn render_qp(m: &QpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let header = rendered(&QpHeader { m }, "c/qp_law.h")?;
    let source = rendered(
        &QpSource {
            m,
            kernel: QP_KERNEL,
        },
        "c/qp_law.c",
    )?;
    Ok(pair(&m.prefix, header, source))
}
