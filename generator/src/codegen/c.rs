//! The C target: `<prefix>.h` (API, banner) and `<prefix>.c` (tables, entry points and
//! the runtime kernel copied verbatim from `runtime-c/icgen_kernel.c`). The syntax of
//! C — type names and literals — is the `filters` module; everything else comes from
//! the [`Emission`] model.

use askama::Template;

use super::emission::InputSet;
use super::{CodegenError, EllipsoidEmission, Emission, EmittedFile, LpEmission, QpEmission};

/// The hand-written kernel, part of every emitted `.c` of an explicit law.
pub(crate) const KERNEL: &str = include_str!("../../../runtime-c/icgen_kernel.c");

/// The common part of the LP kernels (status codes, scalar helpers), first in every
/// emitted `.c` of an implicit LP law.
pub(crate) const LP_BASE: &str = include_str!("../../../runtime-c/icgen_lp_base.c");

/// The hand-written LP kernel, part of every emitted `.c` of an implicit LP law.
pub(crate) const LP_KERNEL: &str = include_str!("../../../runtime-c/icgen_lp.c");

/// Its outer controller, inserted after it: a saturated gain.
pub(crate) const LP_SATURATED: &str = include_str!("../../../runtime-c/icgen_lp_saturated.c");

/// Vertex control in its LP form (3.46): the outer controller of LP (4.10) (with
/// [`LP_VERTEX_OUTER`]) or the implicit vertex control law (with [`LP_VERTEX_LAW`]).
pub(crate) const LP_VERTEX: &str = include_str!("../../../runtime-c/icgen_lp_vertex.c");

/// Vertex control as the outer controller of LP (4.10).
pub(crate) const LP_VERTEX_OUTER: &str = include_str!("../../../runtime-c/icgen_lp_vertex_outer.c");

/// The implicit vertex control law: vertex control's LP (3.46) at x, after
/// [`LP_VERTEX`].
pub(crate) const LP_VERTEX_LAW: &str = include_str!("../../../runtime-c/icgen_lp_vertex_law.c");

/// The inner controller of LP (4.10), after the outer controller's file: the gain K.
pub(crate) const LP_INNER_GAIN: &str = include_str!("../../../runtime-c/icgen_lp_inner_gain.c");

/// The two-level law's join of its two levels, after both.
pub(crate) const LP_TWO_LEVEL: &str = include_str!("../../../runtime-c/icgen_lp_two_level.c");

/// The hand-written QP kernel, part of every emitted `.c` of an implicit QP law.
pub(crate) const QP_KERNEL: &str = include_str!("../../../runtime-c/icgen_qp.c");

/// The hand-written barrier kernel, part of every emitted `.c` of an interpolation over
/// ellipsoids.
pub(crate) const ELLIPSOID_KERNEL: &str = include_str!("../../../runtime-c/icgen_ellipsoid.c");

#[derive(Template)]
#[template(path = "c/ellipsoid_law.h")]
struct EllipsoidHeader<'a> {
    m: &'a EllipsoidEmission,
}

#[derive(Template)]
#[template(path = "c/ellipsoid_law.c")]
struct EllipsoidSource<'a> {
    m: &'a EllipsoidEmission,
    kernel: &'a str,
}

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
#[template(path = "c/lp_tables.c")]
struct LpTables<'a> {
    m: &'a LpEmission,
}

#[derive(Template)]
#[template(path = "c/two_level_law.h")]
struct TwoLevelHeader<'a> {
    m: &'a LpEmission,
    lo: &'a LpEmission,
}

#[derive(Template)]
#[template(path = "c/two_level_law.c")]
struct TwoLevelSource<'a> {
    m: &'a LpEmission,
    lower: &'a str,
    upper: &'a str,
    glue: &'a str,
}

#[derive(Template)]
#[template(path = "c/vertex_law.h")]
struct VertexHeader<'a> {
    m: &'a LpEmission,
}

#[derive(Template)]
#[template(path = "c/vertex_law.c")]
struct VertexSource<'a> {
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

/// `<prefix>.h` and `<prefix>.c`, each with a final newline, the internal names
/// prefixed (see [`prefix_internal_names`]).
fn pair(prefix: &str, header: String, source: String) -> Vec<EmittedFile> {
    vec![
        EmittedFile {
            name: format!("{prefix}.h"),
            contents: prefix_internal_names(&header, prefix) + "\n",
        },
        EmittedFile {
            name: format!("{prefix}.c"),
            contents: prefix_internal_names(&source, prefix) + "\n",
        },
    ]
}

/// Every identifier of the C text that starts with `icgen_` or `ICGEN_` (the kernels'
/// and templates' internal names, `static` or macros) gets the law's prefix in front,
/// `<prefix>_icgen_…` and `<PREFIX>_ICGEN_…`, so that any number of laws compile into
/// one translation unit (a unity build) and a prefix of `icgen` clashes with nothing.
/// Comments and string and character literals are left as they are (they name the
/// runtime files). No public name contains `_icgen`: the spec refuses such prefixes, so
/// the internal names of one law never equal the public names of another.
pub(crate) fn prefix_internal_names(text: &str, prefix: &str) -> String {
    let upper = prefix.to_ascii_uppercase();
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    let mut i = 0;
    // Copies text[from..to] unchanged.
    let copy = |out: &mut String, from: usize, to: usize| out.push_str(&text[from..to]);
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
            let end = text[i + 2..]
                .find("*/")
                .map_or(bytes.len(), |k| i + 2 + k + 2);
            copy(&mut out, i, end);
            i = end;
        } else if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            let end = text[i..].find('\n').map_or(bytes.len(), |k| i + k);
            copy(&mut out, i, end);
            i = end;
        } else if c == b'"' || c == b'\'' {
            // A literal up to its unescaped closing quote (or the end of the line).
            let mut j = i + 1;
            while j < bytes.len() && bytes[j] != c && bytes[j] != b'\n' {
                j += if bytes[j] == b'\\' { 2 } else { 1 };
            }
            let end = (j + 1).min(bytes.len());
            copy(&mut out, i, end);
            i = end;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let mut j = i + 1;
            while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_') {
                j += 1;
            }
            let word = &text[i..j];
            if word.starts_with("icgen_") {
                out.push_str(prefix);
                out.push('_');
            } else if word.starts_with("ICGEN_") {
                out.push_str(&upper);
                out.push('_');
            }
            out.push_str(word);
            i = j;
        } else if c.is_ascii_digit() {
            // A number, suffixes included (`16u`, `1e-9`), is no identifier.
            let mut j = i + 1;
            while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'.') {
                j += 1;
            }
            copy(&mut out, i, j);
            i = j;
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            copy(&mut out, i, i + len);
            i += len;
        }
    }
    out
}

pub(super) fn render(m: &Emission) -> Result<Vec<EmittedFile>, CodegenError> {
    let header = rendered(&Header { m }, "c/law.h")?;
    let source = rendered(&Source { m, kernel: KERNEL }, "c/law.c")?;
    Ok(pair(&m.prefix, header, source))
}

pub(super) fn render_lp(m: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    if m.vertex_law {
        let header = rendered(&VertexHeader { m }, "c/vertex_law.h")?;
        let kernel = format!("{LP_BASE}\n{LP_VERTEX}\n{LP_VERTEX_LAW}");
        let source = rendered(&VertexSource { m, kernel: &kernel }, "c/vertex_law.c")?;
        return Ok(pair(&m.prefix, header, source));
    }
    if let Some(lo) = m.lower.as_deref() {
        return render_two_level(m, lo);
    }
    let header = rendered(&LpHeader { m }, "c/lp_law.h")?;
    let kernel = if m.vertex_outer.is_some() {
        format!("{LP_BASE}\n{LP_KERNEL}\n{LP_VERTEX}\n{LP_VERTEX_OUTER}\n{LP_INNER_GAIN}")
    } else {
        format!("{LP_BASE}\n{LP_KERNEL}\n{LP_SATURATED}\n{LP_INNER_GAIN}")
    };
    let source = rendered(&LpSource { m, kernel: &kernel }, "c/lp_law.c")?;
    Ok(pair(&m.prefix, header, source))
}

/// The two-level law: each level's tables and kernel files with its own prefix in front
/// of the internal names (`icgen_lo_…`, `icgen_hi_…`; the law's prefix then goes in front
/// of both, as for every law), joined by `icgen_lp_two_level.c`, which defines the upper
/// level's inner controller.
fn render_two_level(m: &LpEmission, lo: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let level = |l: &LpEmission, inner: &str, name: &str| -> Result<String, CodegenError> {
        let tables = rendered(&LpTables { m: l }, "c/lp_tables.c")?;
        let text =
            format!("{tables}\n{LP_BASE}\n{LP_KERNEL}\n{LP_VERTEX}\n{LP_VERTEX_OUTER}{inner}");
        Ok(prefix_internal_names(&text, name))
    };
    let lower = level(lo, &format!("\n{LP_INNER_GAIN}"), "icgen_lo")?;
    let upper = level(m, "", "icgen_hi")?;
    let header = rendered(&TwoLevelHeader { m, lo }, "c/two_level_law.h")?;
    let source = rendered(
        &TwoLevelSource {
            m,
            lower: &lower,
            upper: &upper,
            glue: LP_TWO_LEVEL,
        },
        "c/two_level_law.c",
    )?;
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

pub(super) fn render_ellipsoid(m: &EllipsoidEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let header = rendered(&EllipsoidHeader { m }, "c/ellipsoid_law.h")?;
    let source = rendered(
        &EllipsoidSource {
            m,
            kernel: ELLIPSOID_KERNEL,
        },
        "c/ellipsoid_law.c",
    )?;
    Ok(pair(&m.prefix, header, source))
}

#[cfg(test)]
mod tests {
    use super::prefix_internal_names;

    #[test]
    fn internal_names_get_the_prefix_outside_comments_and_literals() {
        let text = "/* icgen_lp.c: ICGEN_NX */\n#define ICGEN_NX 2u\nstatic const icgen_real icgen_a[ICGEN_NX] = {1e-9, 2.0};\n#error \"icgen: no\" // icgen_x\nint law_eval(void); char q = 'i'; int xicgen_y, icgen2;";
        assert_eq!(
            prefix_internal_names(text, "law"),
            "/* icgen_lp.c: ICGEN_NX */\n#define LAW_ICGEN_NX 2u\nstatic const law_icgen_real law_icgen_a[LAW_ICGEN_NX] = {1e-9, 2.0};\n#error \"icgen: no\" // icgen_x\nint law_eval(void); char q = 'i'; int xicgen_y, icgen2;"
        );
    }
}
