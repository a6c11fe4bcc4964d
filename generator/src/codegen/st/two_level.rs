//! The implicit two-level law as Structured Text: one function block holding both levels
//! of the interpolating LP law, each the declarations and body of the LP law's function
//! block (`templates/st/lp_law.st` with `runtime-st/icgen_lp.st` and its pieces) with
//! every name it declares prefixed, `lo_` for the lower level (LP (4.40) on C_s) and
//! `hi_` for the upper one (LP (4.39) on C_N outside C_s); ST has no namespaces, and one
//! function block keeps the C's single workspace and order of operations. The upper
//! level's inner controller is vertex control over C_s: `runtime-st/icgen_lp_vertex.st`
//! on the lower level's tables and work variables (scratch while the upper level runs),
//! with its interface mapped to the upper level's inner controller (`ri`, `ui`,
//! `inner_ok`), from the cold basis, as the C's `icgen_lp_two_level.c` calls the lower
//! level's `icgen_vx_control` with null pointers.

use std::collections::{HashMap, HashSet};

use askama::Template;

use super::super::{CodegenError, EmittedFile, LpEmission};
use super::filters;
use super::{lp_tables, st_banner, with_inner_piece, with_piece, LpSource, LP_KERNEL, LP_VERTEX};

#[derive(Template)]
#[template(path = "st/two_level_law.st", escape = "none")]
struct TwoLevelSource<'a> {
    m: &'a LpEmission,
    banner: Vec<String>,
    past_rows: usize,
    lower_constants: &'a str,
    upper_constants: &'a str,
    lower_vars: &'a str,
    upper_vars: &'a str,
    lower_body: &'a str,
    upper_body: &'a str,
}

/// One level's function block, split: its constants (`VAR CONSTANT`), its variables
/// (its interface and `VAR`), its body, and every name it declares (upper case).
struct Level {
    constants: String,
    vars: String,
    body: String,
    names: HashSet<String>,
}

/// `<prefix>.st` of the two-level law `m` (the upper level, carrying the lower one `lo`).
pub(in super::super) fn render_two_level(
    m: &LpEmission,
    lo: &LpEmission,
) -> Result<Vec<EmittedFile>, CodegenError> {
    let lower_prefix = m.prefix.to_ascii_lowercase();
    if lower_prefix.starts_with("lo_") || lower_prefix.starts_with("hi_") {
        return Err(CodegenError::TargetUnsupported {
            target: "st",
            what: format!(
                "codegen.prefix = {:?} cannot name the Structured Text function block of a \
                 two-level law, whose levels' names start with lo_ and hi_; choose another \
                 codegen.prefix",
                m.prefix
            ),
        });
    }
    let lower_kernel = super::lp_kernel(true);
    let upper_kernel = with_piece(LP_KERNEL, "icgen_lp.st", LP_VERTEX);
    let lower = level(lo, &lower_kernel)?;
    let upper = level(m, &upper_kernel)?;
    // The upper level's inner controller: vertex control over C_s on the lower level's
    // names, its interface mapped to the upper level's inner controller.
    let interface: HashMap<&str, &str> = [
        ("RO", "hi_ri"),
        ("UO", "hi_ui"),
        ("RUN_OUTER", "hi_run_inner"),
        ("OUTER_OK", "hi_inner_ok"),
        ("OUTER_WARM", "hi_inner_warm"),
        ("PASS", "hi_inner_pass"),
        ("COLD_START", "hi_inner_cold"),
        ("VERTEX_PIVOTS", "hi_inner_pivots"),
        ("VERTEX_BASIS", "hi_inner_basis"),
    ]
    .into_iter()
    .collect();
    let inner = renamed(LP_VERTEX, &lower.names, "lo_", &interface);
    let upper_body = with_inner_piece(
        &renamed(&upper.body, &upper.names, "hi_", &HashMap::new()),
        &inner,
    );
    let lower_body = renamed(&lower.body, &lower.names, "lo_", &HashMap::new());
    let none = HashMap::new();
    let source = TwoLevelSource {
        m,
        banner: st_banner(&m.banner, TWO_LEVEL_WORKSPACE),
        past_rows: m.output_feedback.as_ref().map_or(1, |of| of.past.max(1)),
        lower_constants: &renamed(&lower.constants, &lower.names, "lo_", &none),
        upper_constants: &renamed(&upper.constants, &upper.names, "hi_", &none),
        lower_vars: &renamed(&lower.vars, &lower.names, "lo_", &none),
        upper_vars: &renamed(&upper.vars, &upper.names, "hi_", &none),
        lower_body: &indented(&lower_body),
        upper_body: &indented(&upper_body),
    };
    let text = source.render().map_err(|e| CodegenError::Template {
        template: "st/two_level_law.st",
        message: e.to_string(),
    })?;
    Ok(vec![EmittedFile {
        name: format!("{}.st", m.prefix),
        contents: text + "\n",
    }])
}

const TWO_LEVEL_WORKSPACE: &str = "Workspace: the function block's variables lo_basis, lo_vertex_basis, hi_basis and hi_vertex_basis (the warm-start bases of both levels), kept in the instance: one instance per control loop; cold_start := TRUE resets them.";

/// One level rendered as the LP law's function block (without the banner, the output
/// feedback and the operating point, which belong to the whole law) and split.
fn level(l: &LpEmission, kernel: &str) -> Result<Level, CodegenError> {
    let mut bare = l.clone();
    bare.output_feedback = None;
    bare.operating_point = None;
    bare.lower = None;
    let text = LpSource {
        m: &bare,
        banner: Vec::new(),
        tables: lp_tables(&bare),
        past_rows: 1,
        kernel,
    }
    .render()
    .map_err(|e| CodegenError::Template {
        template: "st/lp_law.st",
        message: e.to_string(),
    })?;
    split(&text).ok_or_else(|| {
        CodegenError::Internal("the LP law's function block has an unexpected layout".into())
    })
}

/// The blocks of a rendered LP function block: `VAR_INPUT`, `VAR_OUTPUT` and `VAR`
/// declarations become variables, `VAR CONSTANT` constants; the body is what follows the
/// last `END_VAR` up to `END_FUNCTION_BLOCK`.
fn split(text: &str) -> Option<Level> {
    let mut constants = String::new();
    let mut vars = String::new();
    let mut body = String::new();
    let mut block: Option<bool> = None; // Some(true): constants, Some(false): variables
    let mut in_body = false;
    let mut seen_var = false;
    for line in text.lines() {
        let t = line.trim();
        if in_body {
            if t == "END_FUNCTION_BLOCK" {
                return Some(Level {
                    names: declared_names(&constants, &vars),
                    constants: constants.trim_end().to_string(),
                    vars: vars.trim_end().to_string(),
                    body: body.trim_end().to_string(),
                });
            }
            body.push_str(line);
            body.push('\n');
            continue;
        }
        match t {
            "VAR_INPUT" | "VAR_OUTPUT" | "VAR" => block = Some(false),
            "VAR CONSTANT" => block = Some(true),
            "END_VAR" => {
                block = None;
                seen_var = true;
            }
            _ => match block {
                Some(true) => {
                    constants.push_str(line);
                    constants.push('\n');
                }
                Some(false) => {
                    vars.push_str(line);
                    vars.push('\n');
                }
                // The body starts at the first line after the declarations.
                None if seen_var && !t.starts_with("VAR") => {
                    in_body = true;
                    body.push_str(line);
                    body.push('\n');
                }
                None => {}
            },
        }
    }
    None
}

/// The names declared in `constants` and `vars` (a declaration is a line `name : ...`),
/// upper case.
fn declared_names(constants: &str, vars: &str) -> HashSet<String> {
    constants
        .lines()
        .chain(vars.lines())
        .filter_map(|line| {
            let t = line.trim_start();
            let end = t.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))?;
            let (name, rest) = t.split_at(end);
            (!name.is_empty()
                && !name.starts_with(|c: char| c.is_ascii_digit())
                && rest.starts_with(" : "))
            .then(|| name.to_ascii_uppercase())
        })
        .collect()
}

/// `text` with every identifier outside comments that is in `names` (upper case) renamed:
/// to its entry in `map` when it has one, else `prefix` + the identifier.
fn renamed(text: &str, names: &HashSet<String>, prefix: &str, map: &HashMap<&str, &str>) -> String {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len() + text.len() / 4);
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'(' && bytes.get(i + 1) == Some(&b'*') {
            let end = text[i + 2..]
                .find("*)")
                .map_or(bytes.len(), |k| i + 2 + k + 2);
            out.push_str(&text[i..end]);
            i = end;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let mut j = i + 1;
            while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_') {
                j += 1;
            }
            let word = &text[i..j];
            let upper = word.to_ascii_uppercase();
            if let Some(to) = map.get(upper.as_str()) {
                out.push_str(to);
            } else if names.contains(&upper) {
                out.push_str(prefix);
                out.push_str(word);
            } else {
                out.push_str(word);
            }
            i = j;
        } else if c.is_ascii_digit() {
            // A number (1.0e-9, 16#FF) is no identifier.
            let mut j = i + 1;
            while j < bytes.len()
                && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'.' || bytes[j] == b'#')
            {
                j += 1;
            }
            out.push_str(&text[i..j]);
            i = j;
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.push_str(&text[i..i + len]);
            i += len;
        }
    }
    out
}

/// A level's body inside the dispatch's `IF` (four spaces deeper).
fn indented(text: &str) -> String {
    text.lines()
        .map(|l| {
            if l.is_empty() {
                String::new()
            } else {
                format!("    {l}")
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::{declared_names, renamed};
    use std::collections::HashMap;

    #[test]
    fn declared_names_are_renamed_outside_comments() {
        let names = declared_names(
            "    NX : DINT := 2;\n",
            "    x : ARRAY[0..1] OF LREAL;\n    (* s : no *)\n",
        );
        assert_eq!(names.len(), 2);
        let map: HashMap<&str, &str> = [("X", "hi_y")].into_iter().collect();
        assert_eq!(
            renamed(
                "(* x NX *) x[NX - 1] := 1.0e-9 + nx2; FOR i := 0 TO NX DO",
                &names,
                "lo_",
                &HashMap::new()
            ),
            "(* x NX *) lo_x[lo_NX - 1] := 1.0e-9 + nx2; FOR i := 0 TO lo_NX DO"
        );
        assert_eq!(renamed("x := NX;", &names, "lo_", &map), "hi_y := lo_NX;");
    }
}
