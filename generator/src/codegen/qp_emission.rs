//! The emission model of an implicit QP law solved online by the embedded QP kernel
//! (`runtime-c/icgen_qp.c`, `runtime-rust/icgen_qp.rs`): implicit MPC (the condensed QP
//! (3.20)) and implicit interpolating control via QP ((4.65)/(4.66)). The QP as tables in
//! the normalised units the law was computed in, with its rows scaled to unit norm and
//! `L⁻ᵀ` of its Hessian computed here (so a call never factors H), the domain test, the
//! gains of the input and of the fallbacks, the kernel's tolerances and cap, and the
//! banner. Target-neutral plain data, like [`super::LpEmission`].

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::banner::qp_banner;
use super::implicit::{DomainExtent, InputSetTables, RealEntries};
use super::output_feedback::OutputFeedback;
use super::CodegenError;
use crate::control::{ray_samples, ProblemLaw};
use crate::model::Rescale;
use crate::opt::qp::{inverse_factor, PreparedQp};
use crate::sets::ProblemSets;
use crate::spec::{OutOfDomain, Problem, Real};
use crate::Polytope;

/// Domain states sampled (cold solves) to choose the iteration cap.
const SAMPLE_STATES: usize = 300;

/// The iteration cap: this many times the most working-set changes a sampled cold start
/// needed, and at least [`MIN_ITERATION_CAP`].
const CAP_FACTOR: usize = 3;

/// The smallest iteration cap.
const MIN_ITERATION_CAP: usize = 16;

/// Which law the QP belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum QpLawKind {
    /// MPC: z is the input sequence, u = z_0.
    Mpc,
    /// Interpolation via QP: z = (r_2 … r_s, λ_2 … λ_s).
    Interpolation,
}

/// Everything the QP templates need; names follow `runtime-c/icgen_qp.c`.
#[derive(Clone, Debug, Serialize)]
pub struct QpEmission {
    /// Prefix of the public symbols and of the file names.
    pub prefix: String,
    /// Prefix of the public macros.
    pub macro_prefix: String,
    /// The arithmetic type (double only in this version).
    pub real: Real,
    /// Bytes of the smallest unsigned integer type holding every row index.
    pub index_bytes: usize,
    /// MPC or interpolation.
    pub kind: QpLawKind,
    /// State dimension.
    pub nx: usize,
    /// Input dimension.
    pub nu: usize,
    /// QP variables.
    pub nz: usize,
    /// QP inequality rows.
    pub n_rows: usize,
    /// Rows of the domain test.
    pub n_domain: usize,
    /// MPC: the horizon N (0 otherwise).
    pub horizon: usize,
    /// Interpolation: the controllers s (MPC: 1, the terminal gain).
    pub n_controllers: usize,
    /// Whether the linear term f depends on x (MPC).
    pub has_linear: bool,
    /// Working-set changes per solve.
    pub iteration_cap: usize,
    /// Primal tolerance (rows of unit norm, normalised units).
    pub tol_primal: f64,
    /// Linear-dependence and step threshold.
    pub zero_pivot: f64,
    /// λ_i at or below which a saturated controller's part is 0.
    pub c_zero: f64,
    /// What a state outside the domain gets.
    pub out_of_domain: OutOfDomain,
    /// QP rows `a·z <= b0 + e·x~`, unit norm.
    pub qp_a: Vec<Vec<f64>>,
    /// Right-hand sides at x = 0.
    pub qp_b0: Vec<f64>,
    /// The state-dependent part of the right-hand sides.
    pub qp_e: Vec<Vec<f64>>,
    /// The linear term `f = F x~` (rows of F; empty without one).
    pub qp_f: Vec<Vec<f64>>,
    /// `L⁻ᵀ`, `H = L Lᵀ`.
    pub qp_j0: Vec<Vec<f64>>,
    /// Domain rows `a·x~ <= b` with the slack folded into b.
    pub domain_a: Vec<Vec<f64>>,
    /// Their right-hand sides.
    pub domain_b: Vec<f64>,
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
    /// MPC: the terminal (LQR) gain K (normalised), per input.
    pub gain_k: Vec<Vec<f64>>,
    /// MPC: `K A^N`, the state part of `K x_N`.
    pub tail_x: Vec<Vec<f64>>,
    /// MPC: `K [A^{N-1}B … B]`, the sequence part of `K x_N`.
    pub tail_z: Vec<Vec<f64>>,
    /// Interpolation: `K_1 … K_s` (normalised), each per input (MPC: `[K]`).
    pub gains: Vec<Vec<Vec<f64>>>,
    /// Which controllers are saturated.
    pub saturated: Vec<bool>,
    /// The same as 1 and 0.
    pub saturated_flags: Vec<usize>,
    /// The box U in normalised units (a polytopic U: its bounding box), also the
    /// saturation bounds (saturated controllers need a box U).
    pub u_lower: Vec<f64>,
    /// Upper bounds.
    pub u_upper: Vec<f64>,
    /// The rows of a polytopic U in normalised units, unit norm (`u_rows·u~ <= u_rhs`);
    /// empty for a box U. The safety net scales the input radially into U.
    pub u_rows: Vec<Vec<f64>>,
    /// Their right-hand sides.
    pub u_rhs: Vec<f64>,
    /// The input for non-finite states (user units).
    pub safe_input: Vec<f64>,
    /// The domain check's relative slack τ.
    pub slack_rel: f64,
    /// Interpolation: the outer (last) controller's set contains the domain, so status 4
    /// cannot occur there (MPC: false).
    pub outer_covers_domain: bool,
    /// Domain states sampled to choose the cap (those where the QP is feasible).
    pub sample_states: usize,
    /// The most working-set changes a cold start needed over them.
    pub sample_max_iterations: usize,
    /// The mean.
    pub sample_mean_iterations: f64,
    /// Multiply-adds of one working-set change (the row scan, the direction, the factor
    /// update and the recomputed point).
    pub iteration_multiply_adds: usize,
    /// A bound on the multiply-adds of one call.
    pub worst_case_multiply_adds: usize,
    /// About how many bytes of stack one call uses for its arrays (with a workspace).
    pub stack_bytes: usize,
    /// Bytes of the caller's workspace, without padding.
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

/// The QP of one law in the kernels' form, before its rows are scaled.
struct RawQp {
    /// The Hessian of `½ zᵀHz` (already the factor 2 of (3.20) and (4.66) included).
    h: DMatrix<f64>,
    /// `f = F x`.
    f: DMatrix<f64>,
    g: DMatrix<f64>,
    w: DVector<f64>,
    e: DMatrix<f64>,
    /// The domain (normalised).
    domain: Polytope,
}

impl QpEmission {
    /// The model of the implicit QP law `l` of `p` (MPC or interpolation via QP), for
    /// the target called `target`; `source` is hashed into the banner.
    pub fn new(
        p: &Problem,
        source: &[u8],
        l: &ProblemLaw,
        sets: &ProblemSets,
        target: &str,
    ) -> Result<QpEmission, CodegenError> {
        super::check_implicit_emittable(p)?;
        let units = &sets.units;
        let tol = &p.tol;
        let law = l.rescale(units);
        let nx = p.nx();
        let nu = p.nu();
        let InputSetTables {
            lower: u_lower,
            upper: u_upper,
            rows: u_rows,
            rhs: u_rhs,
        } = InputSetTables::of(p, units, tol)?;
        let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
            (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect()
        };

        let (kind, raw, horizon) = match (&law.mpc, &law.qp_interpolation) {
            (Some(mpc), _) => (
                QpLawKind::Mpc,
                RawQp {
                    h: &mpc.h * 2.0,
                    f: mpc.f.transpose() * 2.0,
                    g: mpc.g.clone(),
                    w: mpc.s.clone(),
                    e: mpc.e.clone(),
                    domain: mpc.x_set.clone(),
                },
                mpc.horizon,
            ),
            (None, Some(qi)) => (
                QpLawKind::Interpolation,
                RawQp {
                    h: &qi.h * 2.0,
                    // Zero but for the ISS cost, which couples x with the shares.
                    f: qi.f_x.clone(),
                    g: qi.g.clone(),
                    w: qi.s.clone(),
                    e: qi.e.clone(),
                    domain: qi.domain.clone(),
                },
                0,
            ),
            (None, None) => {
                return Err(CodegenError::Internal(format!(
                    "the implicit {} law has no QP",
                    l.kind.as_str()
                )))
            }
        };
        let nz = raw.h.nrows();
        let qp_error = |e: crate::opt::SolverError| {
            CodegenError::Internal(format!("the QP of the {} law: {e}", l.kind.as_str()))
        };
        let j0 = inverse_factor(&raw.h, tol).map_err(qp_error)?;

        // Rows of unit norm; a row without z part only constrains x and joins the domain
        // test (`0 <= w + e·x`).
        let largest = (0..raw.g.nrows())
            .map(|i| raw.g.row(i).norm())
            .fold(1.0_f64, f64::max);
        let (mut qp_a, mut qp_b0, mut qp_e) = (Vec::new(), Vec::new(), Vec::new());
        let mut state_rows: Vec<(DVector<f64>, f64)> = Vec::new();
        for i in 0..raw.g.nrows() {
            let r = raw.g.row(i).norm();
            if r > tol.zero_pivot() * largest {
                qp_a.push(raw.g.row(i).iter().map(|v| v / r).collect::<Vec<f64>>());
                qp_b0.push(raw.w[i] / r);
                qp_e.push(raw.e.row(i).iter().map(|v| v / r).collect::<Vec<f64>>());
            } else {
                let a: DVector<f64> = -raw.e.row(i).transpose();
                let norm = a.norm();
                if norm > 0.0 {
                    state_rows.push((a / norm, raw.w[i] / norm));
                } else if raw.w[i] < -tol.feasibility() {
                    return Err(CodegenError::Internal(format!(
                        "row {i} of the {} QP is infeasible at every state",
                        l.kind.as_str()
                    )));
                }
            }
        }
        let n_rows = qp_a.len();
        if n_rows == 0 {
            return Err(CodegenError::Internal(format!(
                "the {} QP has no inequality row",
                l.kind.as_str()
            )));
        }

        // The domain test: the domain's rows and the state-only rows of the QP, each with
        // its slack relative to its own scale.
        let extent = DomainExtent::of(&raw.domain, tol)?;
        let slack_rel = tol.containment();
        let mut domain_a = Vec::new();
        let mut domain_b = Vec::new();
        for (a, b) in raw.domain.rows().into_iter().chain(state_rows) {
            domain_b.push(b + slack_rel * extent.row_scale(&a));
            domain_a.push(a.iter().copied().collect::<Vec<f64>>());
        }
        let (box_lower, box_upper) = extent.widened(slack_rel);

        // The cap from cold solves at sampled domain states (the in-process solver, the
        // same method and rules).
        let prepared =
            PreparedQp::new(&raw.h, &raw.g, &DMatrix::zeros(0, nz), tol).map_err(qp_error)?;
        let mut iterations = Vec::new();
        for x in ray_samples(&raw.domain, SAMPLE_STATES, 0x9e37_79b9) {
            let f = &raw.f * &x;
            let w = &raw.w + &raw.e * &x;
            if let Ok(sol) = prepared.solve_warm(&f, &w, &DVector::zeros(0), &[], tol) {
                iterations.push(sol.iterations);
            }
        }
        let sample_max_iterations = iterations.iter().copied().max().unwrap_or(0);
        let sample_mean_iterations = if iterations.is_empty() {
            0.0
        } else {
            iterations.iter().sum::<usize>() as f64 / iterations.len() as f64
        };
        let iteration_cap = (CAP_FACTOR * sample_max_iterations).max(MIN_ITERATION_CAP);

        let (gain_k, tail_x, tail_z, gains, saturated, outer_covers_domain) = match kind {
            QpLawKind::Mpc => {
                let mpc = law.mpc.as_ref().expect("checked above");
                let k = &law.inner_gain;
                // x_N = A^N x + Σ_j A^{N-1-j} B u_j.
                let mut power = DMatrix::identity(nx, nx);
                let mut tail_z = DMatrix::zeros(nu, nz);
                for j in (0..horizon).rev() {
                    tail_z
                        .view_mut((0, j * nu), (nu, nu))
                        .copy_from(&(k * &power * &mpc.b));
                    power = &mpc.a * power;
                }
                let tail_x = k * power;
                (
                    rows(k),
                    rows(&tail_x),
                    rows(&tail_z),
                    vec![rows(k)],
                    vec![false],
                    false,
                )
            }
            QpLawKind::Interpolation => {
                let qi = law.qp_interpolation.as_ref().expect("checked above");
                let last = qi.sets.last().expect("s >= 2 controllers");
                let covers = raw
                    .domain
                    .is_subset_of(last, tol)
                    .map_err(|e| CodegenError::Internal(format!("Ω ⊆ Ω_s: {e}")))?;
                (
                    Vec::new(),
                    Vec::new(),
                    Vec::new(),
                    qi.gains.iter().map(&rows).collect(),
                    qi.saturated.clone(),
                    covers,
                )
            }
        };
        let n_controllers = gains.len();
        let has_linear = raw.f.iter().any(|v| *v != 0.0);
        let qp_f = if has_linear { rows(&raw.f) } else { Vec::new() };
        let n_domain = domain_a.len();

        // Work per working-set change: the row scan (n_rows·nz), the direction (nz²), the
        // step of the multipliers and of the point (nz² each), the rotations of J (at most
        // nz of 4·nz) and the recomputed point (3·nz²). Per call: the right-hand sides,
        // the domain rows, two solves (a failed warm start is retried cold) of at most
        // cap changes and one more scan, each after a warm working set of at most nz rows
        // (nz directions and rotations, nz + 1 recomputations), the fallback's candidates
        // (one scan each) and the input.
        let iteration_multiply_adds = n_rows * nz + 10 * nz * nz;
        let warm_setup = nz * 5 * nz * nz + (nz + 1) * 3 * nz * nz;
        let candidates = if kind == QpLawKind::Mpc {
            1
        } else {
            n_controllers
        };
        let worst_case_multiply_adds = n_rows * nx
            + nz * nx
            + n_domain * nx
            + 2 * ((iteration_cap + 1) * iteration_multiply_adds + warm_setup)
            + candidates * n_rows * nz
            + 2 * nu * (nx + nz)
            + n_controllers * nu * nx;
        let index_bytes = crate::bst::index_bytes(n_rows.saturating_sub(1)).min(4);
        // xs, the candidate, the direction and step, the recomputation's two vectors.
        let stack_bytes = 8 * (nx + 5 * nz + nu);
        // The warm start, the MPC candidate, the counts, and the scratch (J, R, z, λ, f,
        // w, the row flags, the working set).
        let workspace_bytes = index_bytes * nz
            + 8 * nz
            + 3 * 4
            + 8 * (2 * nz * nz + 3 * nz + n_rows)
            + n_rows
            + index_bytes * nz
            + 4;

        let mut m = QpEmission {
            output_feedback: OutputFeedback::of(p, true)?,
            prefix: p.codegen.prefix.clone(),
            macro_prefix: p.codegen.prefix.to_ascii_uppercase(),
            real: p.codegen.real,
            index_bytes,
            kind,
            nx,
            nu,
            nz,
            n_rows,
            n_domain,
            horizon,
            n_controllers,
            has_linear,
            iteration_cap,
            tol_primal: tol.feasibility(),
            zero_pivot: tol.zero_pivot(),
            c_zero: tol.feasibility(),
            out_of_domain: p.codegen.out_of_domain,
            qp_a,
            qp_b0,
            qp_e,
            qp_f,
            qp_j0: rows(&j0),
            domain_a,
            domain_b,
            box_lower,
            box_upper,
            x_unit_inv: units.x().iter().map(|s| 1.0 / s).collect(),
            u_unit: units.u().iter().copied().collect(),
            x_unit: units.x().iter().copied().collect(),
            gain_k,
            tail_x,
            tail_z,
            gains,
            saturated_flags: saturated.iter().map(|&s| usize::from(s)).collect(),
            saturated,
            u_lower,
            u_upper,
            u_rows,
            u_rhs,
            safe_input: p.codegen.safe_input.iter().copied().collect(),
            slack_rel,
            outer_covers_domain,
            sample_states: iterations.len(),
            sample_max_iterations,
            sample_mean_iterations,
            iteration_multiply_adds,
            worst_case_multiply_adds,
            stack_bytes,
            workspace_bytes,
            banner: Vec::new(),
            signal_indices: super::signal_indices(p),
            operating_point: super::OperatingPointEmission::of(p, true)?,
            table_bytes: 0,
        };
        let entries = m.real_entries();
        entries.check_finite(m.real)?;
        m.table_bytes = 8 * entries.0.len()
            + m.n_controllers
            + m.output_feedback
                .as_ref()
                .map_or(0, |o| o.table_bytes(m.real));
        m.banner = qp_banner(p, source, l, target, &m);
        Ok(m)
    }

    /// Every real table entry.
    fn real_entries(&self) -> RealEntries {
        let mut out = RealEntries::default();
        out.rows("qp_a", &self.qp_a);
        out.list("qp_b0", &self.qp_b0);
        out.rows("qp_e", &self.qp_e);
        out.rows("qp_f", &self.qp_f);
        out.rows("qp_j0", &self.qp_j0);
        out.rows("domain_a", &self.domain_a);
        out.list("domain_b", &self.domain_b);
        out.list("box_lower", &self.box_lower);
        out.list("box_upper", &self.box_upper);
        out.list("x_unit_inv", &self.x_unit_inv);
        out.list("u_unit", &self.u_unit);
        out.rows("gain_k", &self.gain_k);
        out.rows("tail_x", &self.tail_x);
        out.rows("tail_z", &self.tail_z);
        for g in &self.gains {
            out.rows("gains", g);
        }
        out.list("u_lower", &self.u_lower);
        out.list("u_upper", &self.u_upper);
        out.rows("u_rows", &self.u_rows);
        out.list("u_rhs", &self.u_rhs);
        out.list("safe_input", &self.safe_input);
        out
    }

    /// Whether a state outside the domain gets the safe input.
    pub fn out_of_domain_safe(&self) -> bool {
        self.out_of_domain == OutOfDomain::Safe
    }

    /// Whether this is an MPC law.
    pub fn is_mpc(&self) -> bool {
        self.kind == QpLawKind::Mpc
    }

    /// `1`/`0` per controller, for the C table of saturated controllers.
    pub fn saturated_flags(&self) -> &[usize] {
        &self.saturated_flags
    }
}
