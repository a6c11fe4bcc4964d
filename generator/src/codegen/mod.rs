//! Code generation: from a certified PWA law and its point-location tree to
//! dependency-free C or Rust sources.
//!
//! The emitted code is a fixed, hand-written kernel (`runtime-c/icgen_kernel.c` for C,
//! the kernel part of `templates/rust/law.rs` for Rust) plus `static const` tables
//! rendered by askama from a target-neutral [`LawModel`]. The steps:
//!
//! 1. [`EmissionLaw::build`]: the law to emit — the explicit law, or, with
//!    `codegen.emit_coefficient`, the unmerged law with c*(x) appended to every affine
//!    law as one more output row (then merged), so that one tree walk yields both — and
//!    its certificate.
//! 2. [`Tree::build`] on that law.
//! 3. [`LawModel::new`]: every table with its numbers checked finite and formatted as
//!    exact round-trip literals, and the banner that states what the law guarantees.
//! 4. `c::render` / `rust::render`: the files.
//!
//! The output depends only on the input bytes and the icgen version: no timestamps, no
//! paths, no hash-map order.

mod c;
mod literal;
mod model;
mod rust;

pub use model::LawModel;

use serde::Serialize;
use thiserror::Error;

use crate::bst::{BstError, Report, Tree};
use crate::control::ProblemLaw;
use crate::pwa::{verify, AffineLaw, Certificate, PwaLaw, RegionParts};
use crate::sets::ProblemSets;
use crate::spec::Problem;
use crate::Error;

/// Why code could not be emitted.
#[derive(Debug, Error)]
pub enum CodegenError {
    /// The law is implicit: there are no tables to emit.
    #[error(
        "law.explicit = false: the {kind} law is evaluated online by an LP and has no tables \
         to emit; set law.explicit = true to generate code"
    )]
    NoExplicitLaw { kind: String },
    /// `codegen.emit_coefficient` asks for c*, but the law has none.
    #[error(
        "codegen.emit_coefficient = true, but the {kind} law has no interpolation coefficient \
         c* on every region; use an interpolating law or set codegen.emit_coefficient = false"
    )]
    NoCoefficient { kind: String },
    /// The certificate failed and the caller did not accept that.
    #[error(
        "the law is not certified: {violations} violation(s) of recursive feasibility \
         (see `icgen verify`); refusing to emit it (pass --allow-uncertified to emit it anyway, \
         marked UNCERTIFIED in the banner)"
    )]
    Uncertified { violations: usize },
    /// A table entry is not finite, or does not fit the chosen real type.
    #[error("{table}[{index}] = {value} cannot be emitted as a finite {real}; {hint}")]
    NotRepresentable {
        table: String,
        index: String,
        value: f64,
        real: &'static str,
        hint: &'static str,
    },
    /// The point-location tree could not be built.
    #[error(transparent)]
    Tree(#[from] BstError),
    /// A template failed to render (a bug in icgen).
    #[error("bug in icgen: template {template} failed to render: {message}")]
    Template {
        template: &'static str,
        message: String,
    },
}

impl CodegenError {
    /// Process exit status: 2 when the input asks for something this law cannot give.
    pub fn exit_code(&self) -> i32 {
        match self {
            CodegenError::NoExplicitLaw { .. } | CodegenError::NoCoefficient { .. } => 2,
            CodegenError::NotRepresentable { .. } => 2,
            CodegenError::Uncertified { .. }
            | CodegenError::Tree(_)
            | CodegenError::Template { .. } => 1,
        }
    }
}

/// The language of the emitted code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// `<prefix>.h` and `<prefix>.c`, C99 (also valid C++).
    C,
    /// `<prefix>.rs`, a `#![no_std]`-compatible module without `unsafe`.
    Rust,
}

impl Target {
    pub fn as_str(&self) -> &'static str {
        match self {
            Target::C => "c",
            Target::Rust => "rust",
        }
    }
}

/// The law as emitted, with its certificate.
#[derive(Clone, Debug, Serialize)]
pub struct EmissionLaw {
    /// Regions and affine laws. Each law has `n_out` rows: the inputs, then c* when
    /// `with_coefficient`.
    pub law: PwaLaw,
    pub nu: usize,
    pub with_coefficient: bool,
    /// Certificate of the inputs part of `law` (and of c* never increasing).
    pub certificate: Certificate,
}

impl EmissionLaw {
    /// Rows of every affine law.
    pub fn n_out(&self) -> usize {
        self.nu + usize::from(self.with_coefficient)
    }

    /// The law `p` asks to emit (see the module docs).
    pub fn build(p: &Problem, l: &ProblemLaw) -> Result<EmissionLaw, Error> {
        let kind = l.kind.as_str().to_string();
        let (Some(explicit), Some(unmerged), Some(certificate)) =
            (&l.explicit, &l.unmerged, &l.certificate)
        else {
            return Err(CodegenError::NoExplicitLaw { kind }.into());
        };
        if !p.codegen.emit_coefficient {
            return Ok(EmissionLaw {
                law: explicit.clone(),
                nu: p.nu,
                with_coefficient: false,
                certificate: certificate.clone(),
            });
        }
        let mut parts: Vec<RegionParts> = Vec::with_capacity(unmerged.regions.len());
        for r in &unmerged.regions {
            let Some((a, b)) = &r.coefficient else {
                return Err(CodegenError::NoCoefficient { kind }.into());
            };
            let law = &unmerged.laws[r.law];
            let mut f = law.f.clone().insert_row(p.nu, 0.0);
            f.row_mut(p.nu).copy_from(&a.transpose());
            let g = law.g.clone().insert_row(p.nu, *b);
            parts.push((
                r.set.clone(),
                r.vertices.clone(),
                AffineLaw { f, g },
                Some((a.clone(), *b)),
            ));
        }
        let augmented = PwaLaw::from_regions(unmerged.domain.clone(), parts, &p.tol);
        let augmented = if p.law.merge {
            augmented.merged(&p.tol)?
        } else {
            augmented
        };
        // Certify exactly what is emitted: the inputs rows of the augmented law, with
        // its last row as c*.
        let inputs_part = PwaLaw::from_regions(
            augmented.domain.clone(),
            augmented
                .regions
                .iter()
                .map(|r| {
                    let law = &augmented.laws[r.law];
                    let coefficient = (law.f.row(p.nu).transpose().into_owned(), law.g[p.nu]);
                    (
                        r.set.clone(),
                        r.vertices.clone(),
                        AffineLaw {
                            f: law.f.rows(0, p.nu).into_owned(),
                            g: law.g.rows(0, p.nu).into_owned(),
                        },
                        Some(coefficient),
                    )
                })
                .collect(),
            &p.tol,
        );
        let model = ProblemSets::model_pairs(p);
        let dist = ProblemSets::disturbance(p)?;
        let certificate = verify(&inputs_part, &model, &p.u, dist.as_ref(), &p.tol)?;
        Ok(EmissionLaw {
            law: augmented,
            nu: p.nu,
            with_coefficient: true,
            certificate,
        })
    }
}

/// One emitted file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct EmittedFile {
    /// File name (no directory).
    pub name: String,
    pub contents: String,
}

/// The result of code generation.
#[derive(Clone, Debug, Serialize)]
pub struct Generated {
    pub target: Target,
    pub files: Vec<EmittedFile>,
    /// Tree and table figures.
    pub report: Report,
    /// Bytes of the emitted tables in the chosen real type.
    pub table_bytes: usize,
    pub certified: bool,
}

/// Emits `target` code for the law of `p` (`source` is the law.toml text, hashed into
/// the banner). Refuses an uncertified law unless `allow_uncertified`.
pub fn generate(
    p: &Problem,
    source: &[u8],
    l: &ProblemLaw,
    target: Target,
    allow_uncertified: bool,
) -> Result<Generated, Error> {
    let emission = EmissionLaw::build(p, l)?;
    let certified = emission.certificate.holds();
    if !certified && !allow_uncertified {
        return Err(CodegenError::Uncertified {
            violations: emission.certificate.violations.len(),
        }
        .into());
    }
    let tree = Tree::build(&emission.law, &p.tol).map_err(CodegenError::from)?;
    let model = LawModel::new(p, source, l, &emission, &tree, target)?;
    let files = match target {
        Target::C => c::render(&model)?,
        Target::Rust => rust::render(&model)?,
    };
    Ok(Generated {
        target,
        files,
        report: tree.report(),
        table_bytes: model.table_bytes,
        certified,
    })
}
