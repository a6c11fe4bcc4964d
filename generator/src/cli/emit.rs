//! `icgen --target c|rust|st LAW.toml [-o DIR] [--allow-uncertified]`: the main job.

use std::io::Write;
use std::path::Path;

use super::CliError;
use crate::bst::Tree;
use crate::codegen::{check_emittable, generate, generate_implicit, CodegenError, Target};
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
    // An implicit law this version has no embedded solver for: say so before the
    // (possibly long) sets.
    check_emittable(&p, target)?;
    // The banner carries the hash of exactly the bytes that were read.
    let source = std::fs::read(path).map_err(CliError::io("read", path))?;
    let sets = ProblemSets::compute(&p, super::progress::observer().as_ref())?;
    let law = ProblemLaw::compute(&p, &sets)?;
    if !p.law.explicit {
        let g = generate_implicit(&p, &source, &law, &sets, target)?;
        std::fs::create_dir_all(dir).map_err(CliError::io("create", dir))?;
        let mut s = format!(
            "{}: implicit {} law, {} of {} rows in {} variables solved online; at most {} {}, {} multiply-adds per call; tables {} bytes; no certificate (see the banner)\n",
            p.name,
            p.law.kind.as_str(),
            g.solver.problem(),
            g.n_rows,
            g.nz,
            g.iteration_cap,
            g.solver.iterations(),
            g.worst_case_multiply_adds,
            g.table_bytes
        );
        s += &write_files(dir, &g.files)?;
        let _ = out.write_all(s.as_bytes());
        return Ok(());
    }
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
    s += &write_files(dir, &g.files)?;
    let _ = out.write_all(s.as_bytes());
    Ok(())
}

/// Writes `files` into `dir`; the lines that say so.
fn write_files(dir: &Path, files: &[crate::codegen::EmittedFile]) -> Result<String, Error> {
    let mut s = String::new();
    for f in files {
        let target = dir.join(&f.name);
        std::fs::write(&target, f.contents.as_bytes()).map_err(CliError::io("write", &target))?;
        s += &format!("wrote {} ({} bytes)\n", target.display(), f.contents.len());
    }
    Ok(s)
}
