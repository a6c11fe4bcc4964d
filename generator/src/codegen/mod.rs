//! Code generation: from a certified PWA law and its point-location tree, or from an
//! implicit interpolating law and its sets, to dependency-free C or Rust sources. This
//! stage only renders: the law to emit (with c* as a last row when asked), its
//! certificate and the tree with its per-leaf domain rows are computed by the stages
//! before it; for an implicit law, the LP (4.10) in the kernels' form
//! ([`crate::control::InterpolationLp`]) is built here.
//!
//! The emitted code is a fixed, hand-written kernel (`runtime-c/icgen_kernel.c`,
//! `runtime-rust/icgen_kernel.rs` for explicit laws; `runtime-c/icgen_lp.c`,
//! `runtime-rust/icgen_lp.rs`, an embedded dual simplex method, for implicit LP laws,
//! followed by their outer controller, `icgen_lp_saturated.*` or `icgen_lp_vertex.*`
//! (vertex control's LP (3.46) by a primal simplex method over the stored vertices);
//! `runtime-c/icgen_qp.c`, `runtime-rust/icgen_qp.rs`, an embedded dual active-set QP
//! method, for implicit MPC and QP-interpolation laws; `runtime-c/icgen_ellipsoid.c`,
//! `runtime-rust/icgen_ellipsoid.rs`, a dual log-barrier method, for the interpolation
//! over ellipsoids) plus `static const` tables. The steps:
//!
//! 1. [`Emission::new`] / [`LpEmission::new`] / [`QpEmission::new`]: the target-neutral
//!    model — every table
//!    as typed numbers and indices (checked finite and representable in the chosen real
//!    type), the policies, the byte count, and the banner that states what the law
//!    guarantees (or, for an implicit law, what it rests on);
//! 2. `c::render` / `rust::render` / `st::render` (and their `render_lp`, `render_qp`): each target's templates and its syntax
//!    (type names, literal formatting) as askama filters.
//!
//! The output depends only on the input bytes and the icgen version: no timestamps, no
//! paths, no hash-map order.

mod banner;
mod c;
mod ellipsoid_emission;
mod emission;
mod implicit;
mod literal;
mod lp_emission;
mod operating_point;
mod output_feedback;
mod qp_emission;
mod rust;
mod signal_index;
mod st;

pub use ellipsoid_emission::{EllipsoidEmission, INFEASIBLE_MARGIN};
pub use emission::{Emission, InputSet};
pub use lp_emission::LpEmission;
pub use operating_point::OperatingPointEmission;
pub use output_feedback::OutputFeedback;
pub use qp_emission::{QpEmission, QpLawKind};
pub use signal_index::{signal_indices, SignalIndex};

use serde::Serialize;
use thiserror::Error;

use crate::bst::{Report, Tree};
use crate::control::ProblemLaw;
use crate::spec::Problem;

/// Why code could not be emitted.
#[derive(Debug, Error)]
pub enum CodegenError {
    /// The law is implicit: there are no tables to emit.
    #[error(
        "law.explicit = false: the {kind} law is evaluated online and has no tables to emit; \
         set law.explicit = true to generate code"
    )]
    NoExplicitLaw {
        /// The law.toml name of the law kind (`law.kind`, e.g. `"interpolating-lp"`).
        kind: String,
    },
    /// The implicit law has no embedded solver in this version.
    #[error("the implicit {kind} law cannot be emitted {what}")]
    ImplicitNotEmittable {
        /// The law.toml name of the law kind.
        kind: String,
        /// Which combination, and what to do instead, as a clause.
        what: String,
    },
    /// The certificate failed and the caller did not accept that.
    #[error(
        "the law is not certified: {violations} violation(s) of recursive feasibility \
         (see `icgen verify`); refusing to emit it (pass --allow-uncertified to emit it anyway, \
         marked NOT CERTIFIED in the banner)"
    )]
    Uncertified {
        /// Number of failed certificate checks (`Certificate::violations`), at least 1.
        violations: usize,
    },
    /// A table entry is not finite, or does not fit the chosen real type.
    #[error("{table}[{index}] = {value} cannot be emitted as a finite {real}; {hint}")]
    NotRepresentable {
        /// Name of the emitted table (`hyperplane_a`, `law_f`, `domain_b`, …).
        table: String,
        /// The entry's index inside the table, written as it appears between the outer
        /// brackets (`"3"`, or `"2][0"` for a two-dimensional table).
        index: String,
        /// The offending value in f64: NaN, infinite, or (for `float`) infinite once
        /// rounded to f32.
        value: f64,
        /// The chosen real type, `"double"` or `"float"` (`codegen.real`).
        real: &'static str,
        /// What to do about it, as a clause appended to the message.
        hint: &'static str,
    },
    /// The law cannot be written in this target.
    #[error("cannot emit --target {target}: {what}")]
    TargetUnsupported {
        /// The `--target` spelling.
        target: &'static str,
        /// Why, and what to do instead, as a clause.
        what: String,
    },
    /// A stage before rendering failed where it cannot for valid input (a bug in icgen).
    #[error("bug in icgen: {0}")]
    Internal(String),
    /// A template failed to render (a bug in icgen).
    #[error("bug in icgen: template {template} failed to render: {message}")]
    Template {
        /// Template path under `templates/` (`"c/law.h"`, `"c/law.c"`, `"rust/law.rs"`).
        template: &'static str,
        /// askama's error, as text.
        message: String,
    },
}

impl CodegenError {
    /// Whether the input asks for something this law cannot give (exit 2).
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            CodegenError::NoExplicitLaw { .. }
                | CodegenError::ImplicitNotEmittable { .. }
                | CodegenError::NotRepresentable { .. }
                | CodegenError::TargetUnsupported { .. }
        )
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
    /// `<prefix>.st`, an IEC 61131-3 Structured Text function block.
    St,
}

impl Target {
    /// The `--target` spelling (`"c"`, `"rust"`), also written into the banner.
    pub fn as_str(&self) -> &'static str {
        match self {
            Target::C => "c",
            Target::Rust => "rust",
            Target::St => "st",
        }
    }
}

/// One emitted file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct EmittedFile {
    /// File name (no directory).
    pub name: String,
    /// The whole file: LF line endings and a final newline.
    pub contents: String,
}

/// The result of code generation.
#[derive(Clone, Debug, Serialize)]
pub struct Generated {
    /// The language the files are written in.
    pub target: Target,
    /// The emitted files in a fixed order: for C the header then the source; for Rust
    /// one module; for ST one function block.
    pub files: Vec<EmittedFile>,
    /// Tree and table figures.
    pub report: Report,
    /// Bytes of the emitted tables in the chosen real type.
    pub table_bytes: usize,
    /// Whether the certificate holds; `false` only when the caller passed
    /// `allow_uncertified`, and then the banner says NOT CERTIFIED.
    pub certified: bool,
}

/// Emits `target` code for the explicit law of `l`, located by `tree` (built on that
/// law); `source` is the law.toml text, hashed into the banner. Refuses an uncertified
/// law unless `allow_uncertified`.
pub fn generate(
    p: &Problem,
    source: &[u8],
    l: &ProblemLaw,
    tree: &Tree,
    target: Target,
    allow_uncertified: bool,
) -> Result<Generated, CodegenError> {
    let Some(certificate) = &l.certificate else {
        return Err(CodegenError::NoExplicitLaw {
            kind: l.kind.as_str().to_string(),
        });
    };
    let certified = certificate.holds();
    if !certified && !allow_uncertified {
        return Err(CodegenError::Uncertified {
            violations: certificate.violations.len(),
        });
    }
    let model = Emission::new(p, source, l, tree, target.as_str())?;
    let files = match target {
        Target::C => c::render(&model)?,
        Target::Rust => rust::render(&model)?,
        Target::St => st::render(&model)?,
    };
    Ok(Generated {
        target,
        files,
        report: tree.report(),
        table_bytes: model.table_bytes,
        certified,
    })
}

/// The embedded solver of an implicit law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImplicitSolver {
    /// The dual simplex method of `runtime-c/icgen_lp.c` (LP (4.10)).
    Lp,
    /// The dual active-set method of `runtime-c/icgen_qp.c` (MPC, interpolation via QP).
    Qp,
    /// The dual log-barrier method of `runtime-c/icgen_ellipsoid.c` (the decomposition
    /// over ellipsoids (4.94)/(5.87)).
    Ellipsoid,
}

impl ImplicitSolver {
    /// `"LP"`, `"QP"` or `"SOCP"`.
    pub fn problem(&self) -> &'static str {
        match self {
            ImplicitSolver::Lp => "LP",
            ImplicitSolver::Qp => "QP",
            ImplicitSolver::Ellipsoid => "SOCP",
        }
    }

    /// What the iteration cap counts: `"pivots"`, `"working-set changes"` or `"Newton
    /// steps"`.
    pub fn iterations(&self) -> &'static str {
        match self {
            ImplicitSolver::Lp => "pivots",
            ImplicitSolver::Qp => "working-set changes",
            ImplicitSolver::Ellipsoid => "Newton steps",
        }
    }
}

/// The result of code generation for an implicit law.
#[derive(Clone, Debug, Serialize)]
pub struct GeneratedLp {
    /// The language the files are written in.
    pub target: Target,
    /// The embedded solver.
    pub solver: ImplicitSolver,
    /// The emitted files in a fixed order, as for [`Generated`].
    pub files: Vec<EmittedFile>,
    /// LP or QP rows (the ellipsoid law: its cones, one per controller; a two-level law:
    /// the larger of its two LPs).
    pub n_rows: usize,
    /// LP or QP variables (the ellipsoid law: the dual variables (d, μ), nx + 1).
    pub nz: usize,
    /// Pivots (LP; a two-level law: per LP, the larger level's), working-set changes (QP,
    /// per solve) or Newton steps (the ellipsoid law) per call at most.
    pub iteration_cap: usize,
    /// A bound on the multiply-adds of one call.
    pub worst_case_multiply_adds: usize,
    /// Bytes of the emitted tables.
    pub table_bytes: usize,
}

/// Whether [`generate_implicit`] can emit the law of `p` (checked before the sets are
/// computed, which may take long): `Err` with the reason otherwise.
pub fn check_implicit_emittable(p: &Problem) -> Result<(), CodegenError> {
    use crate::spec::{LawKind, OuterController, Real};
    let kind = p.law.kind.as_str().to_string();
    let refuse = |what: &str| {
        Err(CodegenError::ImplicitNotEmittable {
            kind: kind.clone(),
            what: what.to_string(),
        })
    };
    let solver =
        match (&p.law.kind, &p.outer) {
            (LawKind::InterpolatingLp, _) => "LP",
            (LawKind::InterpolatingTwoLevel { .. }, _) => "LP",
            (LawKind::Vertex, Some(OuterController::Vertex { .. })) => "LP",
            (LawKind::Mpc { .. }, _) => "QP",
            (LawKind::InterpolatingQp, _) if !p.controllers.is_empty() => "QP",
            (LawKind::InterpolatingEllipsoids, _) => "SOCP",
            _ => return refuse(
                "(vertex, interpolating-lp, interpolating-qp, interpolating-ellipsoids and mpc \
                 have an embedded solver; this law kind has none yet); use law.explicit = true",
            ),
        };
    if p.codegen.real != Real::Double {
        return refuse(&format!(
            "with codegen.real = \"float\" (the embedded {solver} solver's tolerances are set for \
             double); use codegen.real = \"double\""
        ));
    }
    Ok(())
}

/// Whether the law of `p` can be emitted as `target` (checked before the sets are
/// computed): [`check_implicit_emittable`] for an implicit law. Every target has every
/// embedded solver: C and Rust, and Structured Text with its LP, QP and barrier kernels
/// (`runtime-st/icgen_lp.st`, `runtime-st/icgen_lp_vertex_law.st`,
/// `runtime-st/icgen_qp.st` and `runtime-st/icgen_ellipsoid.st`).
pub fn check_emittable(p: &Problem, _target: Target) -> Result<(), CodegenError> {
    if p.law.explicit {
        return Ok(());
    }
    check_implicit_emittable(p)
}

/// Emits `target` code for the implicit law `l` of `p`: interpolating control via LP
/// (4.10) with a saturated outer controller or vertex control over C_N (its LP form
/// (3.46) over the stored vertices), solved online by the embedded LP kernel, vertex
/// control itself (`law.kind = "vertex"`: (3.46) at x, the same kernel),
/// or MPC and interpolation via QP, solved online by the embedded QP kernel, or the
/// interpolation over ellipsoids, decomposed online by the embedded barrier kernel; `sets` are
/// the problem's sets (Ω_max and the units), `source` the law.toml text, hashed into the
/// banner.
pub fn generate_implicit(
    p: &Problem,
    source: &[u8],
    l: &ProblemLaw,
    sets: &crate::sets::ProblemSets,
    target: Target,
) -> Result<GeneratedLp, CodegenError> {
    check_emittable(p, target)?;
    let generated =
        |solver, files, n_rows, nz, iteration_cap, worst_case_multiply_adds, table_bytes| {
            GeneratedLp {
                target,
                solver,
                files,
                n_rows,
                nz,
                iteration_cap,
                worst_case_multiply_adds,
                table_bytes,
            }
        };
    if l.ellipsoid_interpolation.is_some() {
        let m = EllipsoidEmission::new(p, source, l, sets, target.as_str())?;
        let files = match target {
            Target::C => c::render_ellipsoid(&m)?,
            Target::Rust => rust::render_ellipsoid(&m)?,
            Target::St => st::render_ellipsoid(&m)?,
        };
        return Ok(generated(
            ImplicitSolver::Ellipsoid,
            files,
            m.n_controllers,
            m.nx + 1,
            m.max_steps,
            m.worst_case_multiply_adds,
            m.table_bytes,
        ));
    }
    if l.mpc.is_some() || l.qp_interpolation.is_some() {
        let m = QpEmission::new(p, source, l, sets, target.as_str())?;
        let files = match target {
            Target::C => c::render_qp(&m)?,
            Target::Rust => rust::render_qp(&m)?,
            Target::St => st::render_qp(&m)?,
        };
        return Ok(generated(
            ImplicitSolver::Qp,
            files,
            m.n_rows,
            m.nz,
            m.iteration_cap,
            m.worst_case_multiply_adds,
            m.table_bytes,
        ));
    }
    let m = LpEmission::new(p, source, l, sets, target.as_str())?;
    let files = match target {
        Target::C => c::render_lp(&m)?,
        Target::Rust => rust::render_lp(&m)?,
        Target::St => st::render_lp(&m)?,
    };
    // The vertex law's LP is the dual of (3.46): one row v_j.y <= 1 per vertex of C_N;
    // a two-level law reports its larger level.
    let (n_rows, iteration_cap) = match (&m.vertex_outer, m.lower.as_deref()) {
        (Some(v), _) if m.vertex_law => (v.n_vertices, m.iteration_cap),
        (_, Some(lo)) => (
            m.n_rows.max(lo.n_rows),
            m.iteration_cap.max(lo.iteration_cap),
        ),
        _ => (m.n_rows, m.iteration_cap),
    };
    Ok(generated(
        ImplicitSolver::Lp,
        files,
        n_rows,
        m.nz,
        iteration_cap,
        m.worst_case_multiply_adds,
        m.table_bytes,
    ))
}
