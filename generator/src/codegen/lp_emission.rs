//! The emission model of an implicit interpolating law solved online by the embedded LP
//! kernel (`runtime-c/icgen_lp.c`, `runtime-rust/icgen_lp.rs`): LP (4.10) as tables in
//! the normalised units the sets were computed in, the gains, the input box, the
//! domain check, the kernel's tolerances and cap, the outer controller (a saturated gain,
//! or vertex control over the stored vertices of C_N in its LP form (3.46), solved by a
//! second small kernel), and the banner. Target-neutral plain data, like
//! [`super::Emission`] for explicit laws.
//!
//! Why normalised units: the LP's rows are those of Ω_s and Ω_max as icgen computed
//! them, of unit-size data, so the kernel's absolute tolerances mean the same for every
//! plant; the state is scaled in and the input out by powers of two, which is exact.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::banner::{lp_banner, two_level_banner};
use super::implicit::{DomainExtent, InputSetTables, RealEntries};
use super::output_feedback::OutputFeedback;
use super::CodegenError;
use crate::control::{InterpolationLp, OuterLaw, ProblemLaw, VertexControlLp};
use crate::model::Rescale;
use crate::sets::ProblemSets;
use crate::spec::{LawKind, OutOfDomain, Problem, Real};

/// Everything the LP templates need; names follow `runtime-c/icgen_lp.c`.
#[derive(Clone, Debug, Serialize)]
pub struct LpEmission {
    /// Prefix of the public symbols and of the file names.
    pub prefix: String,
    /// Prefix of the public macros.
    pub macro_prefix: String,
    /// The arithmetic type (double only in this version).
    pub real: Real,
    /// The implicit vertex control law (`law.kind = "vertex"`): vertex control's LP
    /// (3.46) at x itself, no LP (4.10) (its tables are then empty, `n_rows` and
    /// `n_param` 0, the cold basis empty, and the cap is vertex control's).
    pub vertex_law: bool,
    /// Bytes of the smallest unsigned integer type holding every row index.
    pub index_bytes: usize,
    /// State dimension.
    pub nx: usize,
    /// Input dimension.
    pub nu: usize,
    /// LP variables, nx + 1 (the basis size).
    pub nz: usize,
    /// LP rows.
    pub n_rows: usize,
    /// Rows of Ω_max (the first; their right-hand side depends on x).
    pub n_param: usize,
    /// Rows of the outer set Ω_s (the domain).
    pub n_domain: usize,
    /// Pivots per call.
    pub iteration_cap: usize,
    /// Degenerate pivots in a row before Bland's rule.
    pub degenerate_run: usize,
    /// Primal tolerance of the kernel.
    pub tol_primal: f64,
    /// Dual tolerance of the kernel.
    pub tol_dual: f64,
    /// Ratio-test threshold.
    pub tol_pivot: f64,
    /// Smallest LU pivot of a basis matrix.
    pub tol_singular: f64,
    /// c at or below which the outer controller's part is 0 (`Tol::feasibility`, as in
    /// the in-process law).
    pub c_zero: f64,
    /// Ω_max lies in the domain (with a margin inside the slack), so a state in Ω_max
    /// needs no domain test.
    pub inner_in_domain: bool,
    /// Every LP point the kernel accepts proves that x passes the domain test (see
    /// `domain_shortcuts`), so the kernel tests the domain rows only after a failed LP.
    pub domain_implied: bool,
    /// What a state outside the domain gets.
    pub out_of_domain: OutOfDomain,
    /// LP rows `a·z <= b0 + e·x`, unit norm.
    pub lp_a: Vec<Vec<f64>>,
    /// Right-hand sides at x = 0.
    pub lp_b0: Vec<f64>,
    /// The state-dependent part of the first `n_param` right-hand sides.
    pub lp_e: Vec<Vec<f64>>,
    /// The rows of the outer set (the domain) as `(F_i, -g_i) / ‖(F_i, -g_i)‖` (the
    /// domain test at `(x~, 1)`; in an interpolating law the same numbers as its z-rows).
    pub domain_rows: Vec<Vec<f64>>,
    /// Per outer row: its slack in the units of its z-row.
    pub domain_slack: Vec<f64>,
    /// The cold basis.
    pub cold_basis: Vec<usize>,
    /// The domain's bounding box (normalised, with the slack).
    pub box_lower: Vec<f64>,
    /// Upper corner.
    pub box_upper: Vec<f64>,
    /// `1 / S_x` (powers of two).
    pub x_unit_inv: Vec<f64>,
    /// `S_u` (powers of two).
    pub u_unit: Vec<f64>,
    /// `S_x`, for the banner.
    pub x_unit: Vec<f64>,
    /// The inner gain K (normalised), per input.
    pub gain_k: Vec<Vec<f64>>,
    /// The outer gain K_s (normalised), per input; empty with a vertex outer controller.
    pub gain_ks: Vec<Vec<f64>>,
    /// Vertex control's LP (3.46), with a vertex outer controller.
    pub vertex_outer: Option<VertexOuter>,
    /// The two-level law (Sect. 4.4): its lower level, LP (4.40) between vertex control
    /// over C_s and the gain K on C_s. `self` is then the upper level, LP (4.39) between
    /// vertex control over C_N and vertex control over C_s (the lower level's, its inner
    /// controller; `gain_k` is empty), on C_N outside C_s; the banner, the output feedback
    /// and the sizes are the whole law's.
    pub lower: Option<Box<LpEmission>>,
    /// The box U in normalised units (also the saturation bounds); with a polytopic U
    /// (vertex control, or a vertex outer controller), the bounding box of U (the input is
    /// then also checked against `u_rows`: the vertex law fails over to the safe input,
    /// the interpolating law scales it radially into U).
    pub u_lower: Vec<f64>,
    /// Upper bounds.
    pub u_upper: Vec<f64>,
    /// The rows of a polytopic U in normalised units, unit norm (`u_rows·u~ <= u_rhs`);
    /// empty for a box U.
    pub u_rows: Vec<Vec<f64>>,
    /// Their right-hand sides.
    pub u_rhs: Vec<f64>,
    /// How far an input may violate a row of a polytopic U before the safety net acts:
    /// the feasibility tolerance the vertex values of LP (3.40) are solved to, and what
    /// the domain test's slack lets the gauge exceed 1 by (see `vertex_law`).
    pub tol_input: f64,
    /// The input for non-finite states (user units).
    pub safe_input: Vec<f64>,
    /// The domain check's relative slack τ (see [`super::Emission::slack_rel`]).
    pub slack_rel: f64,
    /// Domain states sampled to choose the cold basis and the cap.
    pub sample_states: usize,
    /// The most pivots a cold start needed over them.
    pub sample_max_pivots: usize,
    /// The mean.
    pub sample_mean_pivots: f64,
    /// Multiply-adds of one simplex iteration (factorisation, three solves, row scan).
    pub iteration_multiply_adds: usize,
    /// A bound on the multiply-adds of one call.
    pub worst_case_multiply_adds: usize,
    /// About how many bytes of stack one call uses for its arrays.
    pub stack_bytes: usize,
    /// Bytes of the caller's workspace (the basis, the pivot count, the scan scratch),
    /// without padding.
    pub workspace_bytes: usize,
    /// For an input–output plant: the step function's history and T.
    pub output_feedback: Option<OutputFeedback>,
    /// Comment lines at the top of every file.
    pub banner: Vec<String>,
    /// The index constants of the named signals (empty without `[signals]`).
    pub signal_indices: Vec<super::SignalIndex>,
    /// The entry point in absolute signals, with `[operating_point]`.
    pub operating_point: Option<super::OperatingPointEmission>,
    /// Bytes of the tables.
    pub table_bytes: usize,
}

/// The tables and rules of vertex control's LP (3.46) (`runtime-c/icgen_lp_vertex.c`).
#[derive(Clone, Debug, Serialize)]
pub struct VertexOuter {
    /// Vertices of C_N.
    pub n_vertices: usize,
    /// Bytes of the smallest unsigned integer type holding every vertex index.
    pub index_bytes: usize,
    /// The vertices (normalised), one row each.
    pub vertices: Vec<Vec<f64>>,
    /// Their vertex control values (normalised).
    pub values: Vec<Vec<f64>>,
    /// The cold basis (vertex indices, a facet of C_N).
    pub cold_basis: Vec<usize>,
    /// Pivots per solve.
    pub iteration_cap: usize,
    /// Degenerate pivots in a row before Bland's rule.
    pub degenerate_run: usize,
    /// Primal tolerance (a start outside the polar set by more is a bad start).
    pub tol_primal: f64,
    /// Dual tolerance (a multiplier below its negative leaves the basis).
    pub tol_dual: f64,
    /// Ratio-test threshold.
    pub tol_pivot: f64,
    /// Smallest LU pivot of a basis matrix.
    pub tol_singular: f64,
    /// States of C_N sampled to choose the cold basis and the cap.
    pub sample_states: usize,
    /// The most pivots a cold start needed over them.
    pub sample_max_pivots: usize,
    /// The mean.
    pub sample_mean_pivots: f64,
    /// Multiply-adds of one iteration (factorisation, three solves, the vertex scan).
    pub iteration_multiply_adds: usize,
    /// A bound on the multiply-adds of one solve (the feasibility scan of the start, the
    /// cap's iterations, a restart, the input).
    pub worst_case_multiply_adds: usize,
}

impl VertexOuter {
    fn of(vc: &VertexControlLp) -> VertexOuter {
        let lp = &vc.lp;
        let (nx, nu, nv) = (lp.nx, lp.nu, lp.n_vertices());
        let lu: usize = (0..nx).map(|k| (nx - 1 - k) * (nx - k)).sum();
        let iteration_multiply_adds = lu + 3 * nx * nx + 2 * nv * nx;
        // Per run: the start's feasibility scan and at most cap + 1 factorisations; a bad
        // warm start costs one more run's start; then the input.
        let run = nv * nx + (vc.rules.iteration_cap + 1) * iteration_multiply_adds;
        let worst_case_multiply_adds = 2 * run + nx * nu;
        VertexOuter {
            n_vertices: nv,
            index_bytes: crate::bst::index_bytes(nv.saturating_sub(1)).min(4),
            vertices: (0..nv).map(|j| lp.vertex(j).to_vec()).collect(),
            values: (0..nv).map(|j| lp.value(j).to_vec()).collect(),
            cold_basis: vc.cold_basis.clone(),
            iteration_cap: vc.rules.iteration_cap,
            degenerate_run: vc.rules.degenerate_run,
            tol_primal: vc.rules.primal,
            tol_dual: vc.rules.dual,
            tol_pivot: vc.rules.pivot,
            tol_singular: vc.rules.singular,
            sample_states: vc.sample_states,
            sample_max_pivots: vc.sample_max_pivots,
            sample_mean_pivots: vc.sample_mean_pivots,
            iteration_multiply_adds,
            worst_case_multiply_adds,
        }
    }
}

impl LpEmission {
    /// The model of the implicit law `l` of `p` with the sets `sets`, for the target
    /// called `target`; `source` is hashed into the banner.
    pub fn new(
        p: &Problem,
        source: &[u8],
        l: &ProblemLaw,
        sets: &ProblemSets,
        target: &str,
    ) -> Result<LpEmission, CodegenError> {
        super::check_implicit_emittable(p)?;
        if p.law.kind == crate::spec::LawKind::Vertex {
            return Self::vertex_law(p, source, l, sets, target);
        }
        let units = &sets.units;
        let tol = &p.tol;
        let law = l.rescale(units);
        let omega_max = units.state_set(&sets.omega_max.set);
        if let LawKind::InterpolatingTwoLevel { .. } = l.kind {
            return Self::two_level(p, source, l, &law, sets, &omega_max, target);
        }
        // The outer controller: its set (the domain), K_s or vertex control's LP, and the
        // box U in normalised units.
        let (set, gain, vertex_outer, input_set) = match &law.outer {
            Some(OuterLaw::Saturated {
                gain,
                set,
                lower,
                upper,
            }) => (
                set,
                rows_of(gain),
                None,
                InputSetTables {
                    lower: list_of(lower),
                    upper: list_of(upper),
                    rows: Vec::new(),
                    rhs: Vec::new(),
                },
            ),
            Some(OuterLaw::Vertex(vc)) => {
                let vlp = VertexControlLp::try_new(vc, tol)
                    .map_err(|e| CodegenError::Internal(format!("vertex control's LP: {e}")))?;
                (
                    &vc.set,
                    Vec::new(),
                    Some(VertexOuter::of(&vlp)),
                    InputSetTables::of(p, units, tol)?,
                )
            }
            None => {
                return Err(CodegenError::Internal(format!(
                    "the implicit {} law has no outer controller",
                    l.kind.as_str()
                )))
            }
        };
        let mut m = Self::level(
            p,
            sets,
            set,
            &omega_max,
            rows_of(&law.inner_gain),
            gain,
            vertex_outer,
            input_set,
        )?;
        m.banner = lp_banner(p, source, l, sets, set, target, &m);
        Ok(m)
    }

    /// The model of the implicit two-level law of `p` (Sect. 4.4): the upper level, LP
    /// (4.39) between vertex control over C_N and vertex control over C_s (its inner
    /// controller, evaluated by the lower level's tables), carrying the lower level, LP
    /// (4.40) between vertex control over C_s and the gain K, as [`LpEmission::lower`].
    fn two_level(
        p: &Problem,
        source: &[u8],
        l: &ProblemLaw,
        law: &ProblemLaw,
        sets: &ProblemSets,
        omega_max: &crate::Polytope,
        target: &str,
    ) -> Result<LpEmission, CodegenError> {
        let tol = &p.tol;
        let (Some(OuterLaw::Vertex(vc_n)), Some(vc_s)) = (&law.outer, &law.intermediate) else {
            return Err(CodegenError::Internal(
                "the two-level law needs vertex control over C_N and over C_s".into(),
            ));
        };
        let vertex_lp = |vc| {
            VertexControlLp::try_new(vc, tol)
                .map(|v| VertexOuter::of(&v))
                .map_err(|e| CodegenError::Internal(format!("vertex control's LP: {e}")))
        };
        let lower = Self::level(
            p,
            sets,
            &vc_s.set,
            omega_max,
            rows_of(&law.inner_gain),
            Vec::new(),
            Some(vertex_lp(vc_s)?),
            InputSetTables::of(p, &sets.units, tol)?,
        )?;
        let mut m = Self::level(
            p,
            sets,
            &vc_n.set,
            &vc_s.set,
            Vec::new(),
            Vec::new(),
            Some(vertex_lp(vc_n)?),
            InputSetTables::of(p, &sets.units, tol)?,
        )?;
        // One call: the test of C_s, the lower level (and the upper one after a status 1
        // of the lower level), and the upper level's inner part, vertex control over C_s
        // from its cold basis.
        let inner_vertex = lower
            .vertex_outer
            .as_ref()
            .map_or(0, |v| v.worst_case_multiply_adds);
        m.worst_case_multiply_adds +=
            m.n_param * m.nx + lower.worst_case_multiply_adds + inner_vertex;
        m.workspace_bytes += lower.workspace_bytes;
        m.stack_bytes = m.stack_bytes.max(lower.stack_bytes);
        m.table_bytes += lower.count_table_bytes();
        m.lower = Some(Box::new(lower));
        m.banner = two_level_banner(p, source, l, sets, &vc_n.set, &vc_s.set, target, &m);
        Ok(m)
    }

    /// One level of an interpolating law: LP (4.10) between the outer controller over
    /// `set` (the domain) and the inner controller over `inner` (Ω_max, or C_s on the
    /// upper level of a two-level law), both normalised; `gain_k` is the inner gain
    /// (normalised rows; empty when the inner controller is vertex control over C_s),
    /// `gain_ks` the saturated outer gain (empty with vertex control). No banner.
    #[allow(clippy::too_many_arguments)]
    fn level(
        p: &Problem,
        sets: &ProblemSets,
        set: &crate::Polytope,
        inner: &crate::Polytope,
        gain_k: Vec<Vec<f64>>,
        gain_ks: Vec<Vec<f64>>,
        vertex_outer: Option<VertexOuter>,
        input_set: InputSetTables,
    ) -> Result<LpEmission, CodegenError> {
        let units = &sets.units;
        let tol = &p.tol;
        let lp = InterpolationLp::try_new(set, inner, tol)
            .map_err(|e| CodegenError::Internal(format!("the interpolation LP: {e}")))?;
        let nx = p.nx();
        let nu = p.nu();
        let nz = nx + 1;
        let n_rows = lp.n_rows();

        // The domain's bounding box and the slack of each domain row relative to its own
        // scale, as for explicit laws.
        let extent = DomainExtent::of(set, tol)?;
        let slack_rel = tol.containment();
        let domain_slack: Vec<f64> = set
            .rows()
            .iter()
            .zip(&lp.domain_row_norm)
            .map(|((a, _), norm)| slack_rel * extent.row_scale(a) / norm)
            .collect();
        let (box_lower, box_upper) = extent.widened(slack_rel);
        let (inner_in_domain, domain_implied) =
            domain_shortcuts(set, inner, &lp, &domain_slack, tol)?;

        let lp_a: Vec<Vec<f64>> = lp.a.chunks(nz).map(|r| r.to_vec()).collect();
        let domain_rows = lp_a[lp.n_param..lp.n_param + lp.n_domain].to_vec();
        let lp_e: Vec<Vec<f64>> = lp.e.chunks(nx).map(|r| r.to_vec()).collect();

        // Work: per iteration the LU factorisation (Σ_k (nz-1-k)² multiply-adds and
        // nz - 1 - k divisions per column), three triangular solve pairs (nz² each) and
        // the row scan (n_rows·nz); per call the right-hand sides, the domain rows and the
        // input, and at most cap + 2 iterations (a rejected warm start costs one).
        let lu: usize = (0..nz).map(|k| (nz - 1 - k) * (nz - k)).sum();
        let iteration_multiply_adds = lu + 3 * nz * nz + n_rows * nz;
        // With vertex control, its LP runs once per call, twice when it fails at r' (the
        // outer controller alone then solves it again at x).
        let worst_case_multiply_adds = lp.n_param * nx
            + lp.n_domain * nx
            + (lp.rules.iteration_cap + 2) * iteration_multiply_adds
            + 2 * nu * nx
            + vertex_outer
                .as_ref()
                .map_or(0, |v| 2 * v.worst_case_multiply_adds);
        let stack_bytes = 8 * (nz * nz + 6 * nz + lp.n_param + 2 * nx) + 4 * 2 * nz;
        let index_bytes = crate::bst::index_bytes(n_rows.saturating_sub(1)).min(4);
        let workspace_bytes = index_bytes * nz
            + 4
            + 8 * n_rows
            + vertex_outer.as_ref().map_or(0, |v| v.index_bytes * nx + 4);
        let stack_bytes = stack_bytes
            + vertex_outer
                .as_ref()
                .map_or(0, |_| 8 * (nx * nx + 6 * nx) + 4 * 2 * nx);

        let mut m = LpEmission {
            output_feedback: OutputFeedback::of(p, true)?,
            prefix: p.codegen.prefix.clone(),
            macro_prefix: p.codegen.prefix.to_ascii_uppercase(),
            real: p.codegen.real,
            vertex_law: false,
            index_bytes,
            nx,
            nu,
            nz,
            n_rows,
            n_param: lp.n_param,
            n_domain: lp.n_domain,
            iteration_cap: lp.rules.iteration_cap,
            degenerate_run: lp.rules.degenerate_run,
            tol_primal: lp.rules.primal,
            tol_dual: lp.rules.dual,
            tol_pivot: lp.rules.pivot,
            tol_singular: lp.rules.singular,
            c_zero: tol.feasibility(),
            inner_in_domain,
            domain_implied,
            out_of_domain: p.codegen.out_of_domain,
            lp_a,
            lp_b0: lp.b0.clone(),
            lp_e,
            domain_rows,
            domain_slack,
            cold_basis: lp.cold_basis.clone(),
            box_lower,
            box_upper,
            x_unit_inv: units.x().iter().map(|s| 1.0 / s).collect(),
            u_unit: list_of(units.u()),
            x_unit: list_of(units.x()),
            gain_k,
            gain_ks,
            vertex_outer,
            lower: None,
            u_lower: input_set.lower,
            u_upper: input_set.upper,
            u_rows: input_set.rows,
            u_rhs: input_set.rhs,
            tol_input: tol.feasibility(),
            safe_input: list_of(&p.codegen.safe_input),
            slack_rel,
            sample_states: lp.sample_states,
            sample_max_pivots: lp.sample_max_pivots,
            sample_mean_pivots: lp.sample_mean_pivots,
            iteration_multiply_adds,
            worst_case_multiply_adds,
            stack_bytes,
            workspace_bytes,
            banner: Vec::new(),
            signal_indices: super::signal_indices(p),
            operating_point: super::OperatingPointEmission::of(p, true)?,
            table_bytes: 0,
        };
        m.check_finite()?;
        m.table_bytes = m.count_table_bytes()
            + m.output_feedback
                .as_ref()
                .map_or(0, |o| o.table_bytes(m.real));
        Ok(m)
    }

    /// The model of the implicit vertex control law of `p` (`law.kind = "vertex"`):
    /// vertex control's LP (3.46) at x over the stored vertices of C_N, the domain test
    /// of C_N's rows, the box U and the units; no LP (4.10).
    fn vertex_law(
        p: &Problem,
        source: &[u8],
        l: &ProblemLaw,
        sets: &ProblemSets,
        target: &str,
    ) -> Result<LpEmission, CodegenError> {
        let units = &sets.units;
        let tol = &p.tol;
        let law = l.rescale(units);
        let Some(OuterLaw::Vertex(vc)) = &law.outer else {
            return Err(CodegenError::Internal(
                "the implicit vertex control law has no vertex controller".into(),
            ));
        };
        // The box U, or a polytopic U's bounding box and rows (normalised, unit norm).
        let InputSetTables {
            lower: u_lower,
            upper: u_upper,
            rows: u_rows,
            rhs: u_rhs,
        } = InputSetTables::of(p, units, tol)?;
        let vlp = VertexControlLp::try_new(vc, tol)
            .map_err(|e| CodegenError::Internal(format!("vertex control's LP: {e}")))?;
        let v = VertexOuter::of(&vlp);
        let set = &vc.set;
        let (nx, nu) = (p.nx(), p.nu());
        let extent = DomainExtent::of(set, tol)?;
        let slack_rel = tol.containment();
        let mut domain_rows = Vec::with_capacity(set.n_rows());
        let mut domain_slack = Vec::with_capacity(set.n_rows());
        for (f, g) in set.rows() {
            let norm = (f.norm_squared() + g * g).sqrt();
            let mut row: Vec<f64> = f.iter().map(|a| a / norm).collect();
            row.push(-g / norm);
            domain_rows.push(row);
            domain_slack.push(slack_rel * extent.row_scale(&f) / norm);
        }
        let (box_lower, box_upper) = extent.widened(slack_rel);
        let n_domain = domain_rows.len();
        // The domain test accepts states beyond C_N by its slack: row i of C_N
        // (F_i x <= g_i, g_i > 0 with the origin inside) at g_i + ν_i s_i, so the gauge
        // up to 1 + ε, ε = max_i ν_i s_i / g_i, and vertex control's input, Σβ u_i with
        // Σβ <= 1 + ε, may leave a row u_rows_j·u~ <= u_rhs_j of U by ε |u_rhs_j|. The
        // safety net allows that, and the feasibility tolerance of the vertex values.
        let epsilon = domain_rows
            .iter()
            .zip(&domain_slack)
            .map(|(row, slack)| slack / (-row[nx]).max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max);
        let tol_input =
            tol.feasibility() + epsilon * u_rhs.iter().map(|b: &f64| b.abs()).fold(0.0, f64::max);
        // Per call: the domain rows, at most two solves of (3.46) (a warm one and, after
        // a failure, a cold one; each with its restart after a bad start and the
        // factorisation of the gauge), the units.
        let worst_case_multiply_adds = n_domain * (nx + 1)
            + 2 * (v.worst_case_multiply_adds + v.iteration_multiply_adds)
            + nx
            + nu;
        let stack_bytes = 8 * (2 * nx * nx + 7 * nx + nu) + 4 * 2 * nx;
        let workspace_bytes = v.index_bytes * nx + 4;
        let mut m = LpEmission {
            output_feedback: OutputFeedback::of(p, true)?,
            prefix: p.codegen.prefix.clone(),
            macro_prefix: p.codegen.prefix.to_ascii_uppercase(),
            real: p.codegen.real,
            vertex_law: true,
            index_bytes: v.index_bytes,
            nx,
            nu,
            nz: nx,
            n_rows: 0,
            n_param: 0,
            n_domain,
            iteration_cap: v.iteration_cap,
            degenerate_run: v.degenerate_run,
            tol_primal: v.tol_primal,
            tol_dual: v.tol_dual,
            tol_pivot: v.tol_pivot,
            tol_singular: v.tol_singular,
            c_zero: tol.feasibility(),
            inner_in_domain: false,
            domain_implied: false,
            out_of_domain: p.codegen.out_of_domain,
            lp_a: Vec::new(),
            lp_b0: Vec::new(),
            lp_e: Vec::new(),
            domain_rows,
            domain_slack,
            cold_basis: Vec::new(),
            box_lower,
            box_upper,
            x_unit_inv: units.x().iter().map(|s| 1.0 / s).collect(),
            u_unit: list_of(units.u()),
            x_unit: list_of(units.x()),
            gain_k: Vec::new(),
            gain_ks: Vec::new(),
            u_lower,
            u_upper,
            u_rows,
            u_rhs,
            tol_input,
            safe_input: list_of(&p.codegen.safe_input),
            slack_rel,
            sample_states: v.sample_states,
            sample_max_pivots: v.sample_max_pivots,
            sample_mean_pivots: v.sample_mean_pivots,
            iteration_multiply_adds: v.iteration_multiply_adds,
            worst_case_multiply_adds,
            stack_bytes,
            workspace_bytes,
            vertex_outer: Some(v),
            lower: None,
            banner: Vec::new(),
            signal_indices: super::signal_indices(p),
            operating_point: super::OperatingPointEmission::of(p, true)?,
            table_bytes: 0,
        };
        m.check_finite()?;
        m.table_bytes = m.count_table_bytes()
            + m.output_feedback
                .as_ref()
                .map_or(0, |o| o.table_bytes(m.real));
        m.banner = super::banner::vertex_law_banner(p, source, l, sets, set, target, &m);
        Ok(m)
    }

    /// Every real table entry.
    fn real_entries(&self) -> RealEntries {
        let mut out = RealEntries::default();
        out.rows("lp_a", &self.lp_a);
        out.list("lp_b0", &self.lp_b0);
        out.rows("lp_e", &self.lp_e);
        if self.vertex_law {
            out.rows("vx_domain", &self.domain_rows);
        }
        out.list("lp_domain_slack", &self.domain_slack);
        out.list("box_lower", &self.box_lower);
        out.list("box_upper", &self.box_upper);
        out.list("x_unit_inv", &self.x_unit_inv);
        out.list("u_unit", &self.u_unit);
        out.rows("gain_k", &self.gain_k);
        out.rows("gain_ks", &self.gain_ks);
        if let Some(v) = &self.vertex_outer {
            out.rows("vx_v", &v.vertices);
            out.rows("vx_u", &v.values);
        }
        out.list("u_lower", &self.u_lower);
        out.list("u_upper", &self.u_upper);
        out.rows("u_rows", &self.u_rows);
        out.list("u_rhs", &self.u_rhs);
        out.list("safe_input", &self.safe_input);
        out
    }

    /// Every real entry is finite.
    fn check_finite(&self) -> Result<(), CodegenError> {
        self.real_entries().check_finite(self.real)
    }

    fn count_table_bytes(&self) -> usize {
        8 * self.real_entries().0.len()
            + self.index_bytes * self.cold_basis.len()
            + self
                .vertex_outer
                .as_ref()
                .map_or(0, |v| v.index_bytes * v.cold_basis.len())
    }

    /// Whether a state outside the domain gets the safe input.
    pub fn out_of_domain_safe(&self) -> bool {
        self.out_of_domain == OutOfDomain::Safe
    }

    /// The rows of Ω_s in the banner are listed up to this many; beyond, the banner
    /// points to the tables.
    pub fn lists_domain_rows(&self) -> bool {
        self.n_domain <= BANNER_MAX_ROWS
    }
}

fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

fn list_of(v: &DVector<f64>) -> Vec<f64> {
    v.iter().copied().collect()
}

/// The most rows of a set the banner lists one per line.
pub(super) const BANNER_MAX_ROWS: usize = 64;

/// Whether Ω_max lies in the domain (a state in Ω_max then needs no domain test), and
/// whether a successful LP implies the domain test (the kernel then tests the domain
/// rows only after a failed LP): one support LP of each outer row over Ω_max.
///
/// Why an LP point implies the domain test. In z-row units (rows of unit norm) the kernel
/// accepts z = (r', c) when every row holds within τ: `F_i r' - g_i c <= ν_i τ` for the
/// outer rows and `G_j (x - r') <= (1 - c) h_j + μ_j τ` for the rows of Ω_max (ν, μ: the
/// norms the z-rows were divided by). For a multiplier vector λ_i >= 0 with `Gᵀ λ_i = F_i`
/// (the dual solution of `h_i = max {F_i y : G y <= h}`), weak duality gives
/// `F_i (x - r') <= λ_i·((1 - c) h + μ τ) = (1 - c) h_i + τ Λ_i`, `Λ_i = Σ_j λ_ij μ_j`, so
///
/// ```text
/// (F_i x - g_i) / ν_i <= τ + ((1 - c)(h_i - g_i) + τ Λ_i) / ν_i
///                     <= τ (1 + (Λ_i + g_i) / ν_i) + max(0, h_i - g_i) / ν_i
/// ```
///
/// for every c in [-τ, 1 + τ] (h_i >= 0, the origin lying in Ω_max). When that bound is at
/// most half of row i's slack for every row, the domain test passes at every state whose
/// LP the kernel solves: testing the rows first would change no status.
fn domain_shortcuts(
    outer: &crate::Polytope,
    omega_max: &crate::Polytope,
    lp: &InterpolationLp,
    domain_slack: &[f64],
    tol: &crate::Tol,
) -> Result<(bool, bool), CodegenError> {
    let tau = lp.rules.primal;
    // μ_j: the norm each Ω_max row's z-row was divided by.
    let mu: Vec<f64> = omega_max
        .rows()
        .iter()
        .map(|(g, h)| (g.norm_squared() + h * h).sqrt())
        .collect();
    let mut inner_in_domain = true;
    let mut implied = true;
    for (((f, g), nu), slack) in outer
        .rows()
        .iter()
        .zip(&lp.domain_row_norm)
        .zip(domain_slack)
    {
        let s = crate::opt::lp::maximize(f, omega_max.a(), omega_max.b(), tol).map_err(|e| {
            CodegenError::Internal(format!("a support LP of an outer row over Ω_max: {e}"))
        })?;
        let h = s.objective;
        let lambda: f64 = s.duals.iter().zip(&mu).map(|(l, m)| l.max(0.0) * m).sum();
        // In Ω_max with half the slack to spare.
        if (h - g) / nu > 0.5 * slack {
            inner_in_domain = false;
        }
        let bound = tau * (1.0 + (lambda + g) / nu) + (h - g).max(0.0) / nu;
        if bound.is_nan() || bound > 0.5 * slack {
            implied = false;
        }
    }
    Ok((inner_in_domain, inner_in_domain && implied))
}
