//! The Rust target: `<prefix>.rs`, one module with the tables and the kernel.

use askama::Template;

use super::{CodegenError, EmittedFile, LawModel};

#[derive(Template)]
#[template(path = "rust/law.rs")]
struct Module<'a> {
    m: &'a LawModel,
}

pub(super) fn render(m: &LawModel) -> Result<Vec<EmittedFile>, CodegenError> {
    let module = Module { m }.render().map_err(|e| CodegenError::Template {
        template: "rust/law.rs",
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{}.rs", m.prefix),
        contents: module + "\n",
    }])
}
