//! `icgen --target c|rust LAW.toml [-o DIR] [--allow-uncertified]`: the main job.

use std::io::Write;
use std::path::Path;

use super::CliError;
use crate::bst::Tree;
use crate::codegen::{generate, CodegenError, Target};
use crate::control::ProblemLaw;
use crate::sets::ProblemSets;
use crate::spec::load_problem;
use crate::Error;

/// Computes, certifies and emits the law of `path` into `dir`; prints what it wrote.
pub fn emit(
    path: &Path,
    target: Target,
    dir: &Path,
    allow_uncertified: bool,
    out: &mut dyn Write,
) -> Result<(), Error> {
    let p = load_problem(path)?;
    // An implicit law has nothing to emit: say so before the (possibly long) sets.
    if !p.law.explicit {
        return Err(CodegenError::NoExplicitLaw {
            kind: p.law.kind.as_str().to_string(),
        }
        .into());
    }
    // The banner carries the hash of exactly the bytes that were read.
    let source = std::fs::read(path).map_err(CliError::io("read", path))?;
    let sets = ProblemSets::compute(&p, super::progress::observer().as_ref())?;
    let law = ProblemLaw::compute(&p, &sets)?;
    let explicit = law
        .explicit
        .as_ref()
        .ok_or_else(|| CodegenError::NoExplicitLaw {
            kind: p.law.kind.as_str().to_string(),
        })?;
    let tree = Tree::build(explicit, &p.tol)?;
    let g = generate(&p, &source, &law, &tree, target, allow_uncertified)?;
    std::fs::create_dir_all(dir).map_err(CliError::io("create", dir))?;
    let r = &g.report;
    let mut s = format!(
        "{}: {} regions, {} affine laws; tree depth {}, {} nodes, {} hyperplanes; tables {} bytes; {}\n",
        p.name,
        r.n_regions,
        r.n_laws,
        r.depth,
        r.n_nodes,
        r.n_used_hyperplanes,
        g.table_bytes,
        if g.certified {
            "certificate holds"
        } else {
            "NOT CERTIFIED (--allow-uncertified)"
        }
    );
    for f in &g.files {
        let target = dir.join(&f.name);
        std::fs::write(&target, f.contents.as_bytes()).map_err(CliError::io("write", &target))?;
        s += &format!("wrote {} ({} bytes)\n", target.display(), f.contents.len());
    }
    let _ = out.write_all(s.as_bytes());
    Ok(())
}
