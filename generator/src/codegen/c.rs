//! The C target: `<prefix>.h` (API, banner) and `<prefix>.c` (tables, entry points and
//! the runtime kernel copied verbatim from `runtime-c/icgen_kernel.c`). The syntax of
//! C — type names and literals — is the `filters` module; everything else comes from
//! the [`Emission`] model.

use askama::Template;

use super::emission::InputSet;
use super::{CodegenError, Emission, EmittedFile, LpEmission};

/// The hand-written kernel, part of every emitted `.c` of an explicit law.
pub(crate) const KERNEL: &str = include_str!("../../../runtime-c/icgen_kernel.c");

/// The hand-written LP kernel, part of every emitted `.c` of an implicit law.
pub(crate) const LP_KERNEL: &str = include_str!("../../../runtime-c/icgen_lp.c");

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

pub(super) fn render(m: &Emission) -> Result<Vec<EmittedFile>, CodegenError> {
    let header = Header { m }.render().map_err(|e| CodegenError::Template {
        template: "c/law.h",
        message: e.to_string(),
    })?;
    let source = Source { m, kernel: KERNEL }
        .render()
        .map_err(|e| CodegenError::Template {
            template: "c/law.c",
            message: e.to_string(),
        })?;
    Ok(vec![
        EmittedFile {
            name: format!("{}.h", m.prefix),
            contents: header + "\n",
        },
        EmittedFile {
            name: format!("{}.c", m.prefix),
            contents: source + "\n",
        },
    ])
}

pub(super) fn render_lp(m: &LpEmission) -> Result<Vec<EmittedFile>, CodegenError> {
    let header = LpHeader { m }
        .render()
        .map_err(|e| CodegenError::Template {
            template: "c/lp_law.h",
            message: e.to_string(),
        })?;
    let source = LpSource {
        m,
        kernel: LP_KERNEL,
    }
    .render()
    .map_err(|e| CodegenError::Template {
        template: "c/lp_law.c",
        message: e.to_string(),
    })?;
    Ok(vec![
        EmittedFile {
            name: format!("{}.h", m.prefix),
            contents: header + "\n",
        },
        EmittedFile {
            name: format!("{}.c", m.prefix),
            contents: source + "\n",
        },
    ])
}
