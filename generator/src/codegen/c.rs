//! The C target: `<prefix>.h` (API, banner) and `<prefix>.c` (tables, entry points and
//! the runtime kernel copied verbatim from `runtime-c/icgen_kernel.c`).

use askama::Template;

use super::{CodegenError, EmittedFile, LawModel};

/// The hand-written kernel, part of every emitted `.c`.
pub(crate) const KERNEL: &str = include_str!("../../../runtime-c/icgen_kernel.c");

#[derive(Template)]
#[template(path = "c/law.h")]
struct Header<'a> {
    m: &'a LawModel,
}

#[derive(Template)]
#[template(path = "c/law.c")]
struct Source<'a> {
    m: &'a LawModel,
    kernel: &'a str,
}

pub(super) fn render(m: &LawModel) -> Result<Vec<EmittedFile>, CodegenError> {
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
