//! The emission model of an implicit interpolation over the convex hull of invariant
//! ellipsoids (Sect. 4.7, Alg. 4.4; robust: Sect. 5.6, Alg. 5.5), decomposed online by
//! the embedded barrier kernel (`runtime-c/icgen_ellipsoid.c`,
//! `runtime-rust/icgen_ellipsoid.rs`, the method of
//! [`crate::opt::ellipsoid_hull::EllipsoidHull::barrier_decompose`]). The tables in the
//! normalised units the sets were computed in: the shapes P_i, their whiteners `L_i⁻¹`
//! (`P_i = L_i L_iᵀ`, for the gauges of the shortcut inside E(P_1), of the first piece
//! and of the fallback), the gains and the box U; the method's constants; the work
//! bound; and the banner. Target-neutral plain data, like [`super::QpEmission`].

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::banner::ellipsoid_banner;
use super::implicit::RealEntries;
use super::CodegenError;
use crate::control::{EllipsoidInterpolation, ProblemLaw};
use crate::model::Rescale;
use crate::opt::ellipsoid_hull::{
    BARRIER_CENTRED, BARRIER_FINAL_CENTRED, BARRIER_GROWTH, BARRIER_MAX_HALVINGS,
    BARRIER_MAX_STEPS, BARRIER_TAU_MAX, BARRIER_TAU_START,
};
use crate::opt::ellipsoid_pair::{
    PAIR_CONVERGED, PAIR_INFEASIBLE_MARGIN, PAIR_MAX_STEPS, PAIR_PAD, PAIR_PAD_GROWTH,
    PAIR_PAD_MAX, PAIR_SECULAR_MAX_STEPS, PAIR_SECULAR_TOL,
};
use crate::sets::ProblemSets;
use crate::spec::{OutOfDomain, Problem, Real};
use crate::testing::SplitMix64;

/// The margin of the infeasibility proof, `dᵀx + μ > 1 + margin`: the value that
/// [`crate::opt::ellipsoid_hull::EllipsoidHull::barrier_decompose`] uses (the tests
/// compare the kernels with it at points on both sides of the hull's boundary).
pub const INFEASIBLE_MARGIN: f64 = 1e-9;

/// Hull states sampled (random convex combinations of boundary points of the
/// ellipsoids, pulled in by [`SAMPLE_SHRINK`]) for the banner's step counts.
const SAMPLE_STATES: usize = 200;

/// How far the sampled states are pulled towards the origin.
const SAMPLE_SHRINK: f64 = 0.999;

/// Everything the ellipsoid templates need; names follow `runtime-c/icgen_ellipsoid.c`.
#[derive(Clone, Debug, Serialize)]
pub struct EllipsoidEmission {
    /// Prefix of the public symbols and of the file names.
    pub prefix: String,
    /// Prefix of the public macros.
    pub macro_prefix: String,
    /// The arithmetic type (double only in this version).
    pub real: Real,
    /// State dimension.
    pub nx: usize,
    /// Input dimension.
    pub nu: usize,
    /// The controllers (ellipsoids) s.
    pub n_controllers: usize,
    /// Two ellipsoids: the scalar method of [`crate::opt::ellipsoid_pair`] instead of
    /// the barrier method.
    pub pair: bool,
    /// Newton steps per call at most (of λ_2 for the scalar method).
    pub max_steps: usize,
    /// The scalar method's secular steps per inner problem at most.
    pub secular_max_steps: usize,
    /// Its relative stopping rule of the secular steps.
    pub secular_tol: f64,
    /// Its Newton step of λ_2 that starts the trial of a feasible point.
    pub converged: f64,
    /// Its trial point's first distance beyond `λ + 2Δ`.
    pub pad: f64,
    /// The factor the distance grows by after a failed trial.
    pub pad_growth: f64,
    /// The distance grows while below this.
    pub pad_max: f64,
    /// Its margin of the infeasibility proof.
    pub pair_margin: f64,
    /// `T = Uᵀ L_1⁻¹` of the scalar method (zeros for s >= 3).
    pub pair_t: Vec<Vec<f64>>,
    /// The singular values of `L_1⁻¹ L_2` (zeros for s >= 3).
    pub pair_sigma: Vec<f64>,
    /// `W = L_2 V` (zeros for s >= 3).
    pub pair_w: Vec<Vec<f64>>,
    /// Step halvings per Newton step at most.
    pub max_halvings: usize,
    /// The first barrier weight τ.
    pub tau_start: f64,
    /// The factor τ grows by.
    pub growth: f64,
    /// The last τ.
    pub tau_max: f64,
    /// The Newton decrement of a centre.
    pub centred: f64,
    /// The Newton decrement of the final centre.
    pub final_centred: f64,
    /// The margin of the infeasibility proof.
    pub infeasible_margin: f64,
    /// What a state outside the hull gets.
    pub out_of_domain: OutOfDomain,
    /// P_1 … P_s (normalised, symmetric), each row by row.
    pub shapes: Vec<Vec<Vec<f64>>>,
    /// `L_i⁻¹` (lower triangular), `P_i = L_i L_iᵀ`.
    pub whiteners: Vec<Vec<Vec<f64>>>,
    /// K_1 … K_s (normalised), each per input.
    pub gains: Vec<Vec<Vec<f64>>>,
    /// Which controllers are saturated.
    pub saturated: Vec<bool>,
    /// The same as 1 and 0.
    pub saturated_flags: Vec<usize>,
    /// `1 / S_x`.
    pub x_unit_inv: Vec<f64>,
    /// `S_u` (powers of two).
    pub u_unit: Vec<f64>,
    /// `S_x`, for the banner.
    pub x_unit: Vec<f64>,
    /// The box U in normalised units.
    pub u_lower: Vec<f64>,
    /// Upper bounds.
    pub u_upper: Vec<f64>,
    /// The rows of a polytopic U in normalised units, unit norm (`u_rows·u~ <= u_rhs`);
    /// empty for a box U. Only with linear controllers (a saturated one needs a box).
    pub u_rows: Vec<Vec<f64>>,
    /// Their right-hand sides.
    pub u_rhs: Vec<f64>,
    /// The input for non-finite states (user units).
    pub safe_input: Vec<f64>,
    /// Hull states sampled for the step counts (those the barrier decomposed).
    pub sample_states: usize,
    /// The most Newton steps over them.
    pub sample_max_steps: usize,
    /// The mean.
    pub sample_mean_steps: f64,
    /// Multiply-adds of one Newton step without halvings (gradient and Hessian, the
    /// factorisation, the two triangular solves, one trial point); for the scalar
    /// method, of one Newton step of λ_2 with its inner problem at the secular cap.
    pub step_multiply_adds: usize,
    /// Multiply-adds of one trial point (a halving; for the scalar method, the trial
    /// of a feasible point: an inner problem and the exact test).
    pub trial_multiply_adds: usize,
    /// A bound on the multiply-adds of one call (every step with every halving).
    pub worst_case_multiply_adds: usize,
    /// About how many bytes of stack one call uses for its arrays.
    pub stack_bytes: usize,
    /// Comment lines at the top of every file.
    pub banner: Vec<String>,
    /// The index constants of the named signals (empty without `[signals]`).
    pub signal_indices: Vec<super::SignalIndex>,
    /// For an input–output plant: the step function's history and T.
    pub output_feedback: Option<super::output_feedback::OutputFeedback>,
    /// The entry point in absolute signals, with `[operating_point]`.
    pub operating_point: Option<super::OperatingPointEmission>,
    /// Bytes of the tables.
    pub table_bytes: usize,
}

/// A matrix as rows.
fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

impl EllipsoidEmission {
    /// The model of the interpolation over ellipsoids `l` of `p`, for the target called
    /// `target`; `source` is hashed into the banner.
    pub fn new(
        p: &Problem,
        source: &[u8],
        l: &ProblemLaw,
        sets: &ProblemSets,
        target: &str,
    ) -> Result<EllipsoidEmission, CodegenError> {
        super::check_implicit_emittable(p)?;
        let units = &sets.units;
        let Some(law) = &l.ellipsoid_interpolation else {
            return Err(CodegenError::Internal(format!(
                "the implicit {} law has no interpolation over ellipsoids",
                l.kind.as_str()
            )));
        };
        // The box U, or a polytopic U's bounding box and rows (linear controllers only).
        let input_set = super::implicit::InputSetTables::of(p, units, &p.tol)?;
        let law: EllipsoidInterpolation = law.rescale(units);
        let (nx, nu) = (p.nx(), p.nu());
        let s = law.controllers.len();
        let hull = law.hull();
        let mut whiteners = Vec::with_capacity(s);
        let mut factors = Vec::with_capacity(s);
        // The same operations as EllipsoidHull::try_new, so that the kernels' gauges
        // are those of the in-process method.
        for (i, shape) in hull.shapes().iter().enumerate() {
            let sym = (shape + shape.transpose()) * 0.5;
            let factor = sym.cholesky().map(|c| c.l()).ok_or_else(|| {
                CodegenError::Internal(format!("P_{} is not positive definite", i + 1))
            })?;
            let inverse = factor.clone().try_inverse().ok_or_else(|| {
                CodegenError::Internal(format!("P_{} is numerically singular", i + 1))
            })?;
            whiteners.push(rows(&inverse));
            factors.push(factor);
        }

        // Step counts over hull states: x = 0.999 Σ θ_i L_i z_i (θ on the simplex, z_i
        // unit vectors), the boundary points L_i z_i of E(P_i).
        let mut rng = SplitMix64::new(0x2545_f491_4f6c_dd1d);
        let mut steps = Vec::new();
        for _ in 0..SAMPLE_STATES {
            let weights: Vec<f64> = (0..s).map(|_| -rng.uniform().max(1e-300).ln()).collect();
            let total: f64 = weights.iter().sum();
            let mut x = DVector::zeros(nx);
            for (factor, w) in factors.iter().zip(&weights) {
                x += factor * rng.unit_vector(nx) * (w / total);
            }
            x *= SAMPLE_SHRINK;
            if let Ok(b) = hull.embedded_decompose(&x) {
                steps.push(b.steps);
            }
        }
        let sample_max_steps = steps.iter().copied().max().unwrap_or(0);
        let sample_mean_steps = if steps.is_empty() {
            0.0
        } else {
            steps.iter().sum::<usize>() as f64 / steps.len() as f64
        };

        // Work: a trial point is s cones of P_i d (nx²) and d'P_i d (nx); a step adds
        // the gradient and Hessian (s (nx² + (nx+1)² + 2nx + 1)), the factorisation
        // ((nx+1)³/6 + (nx+1)² multiply-adds and divisions), the two solves (2(nx+1)²)
        // and the infeasibility test (nx). A call: the gauge of E(P_1) (nx²), the
        // steps, the primal point (2 s nx + nx²), the fallback's gauges (s nx²) and
        // the input (s nu nx).
        let n1 = nx + 1;
        let trial_multiply_adds = s * (nx * nx + nx) + n1;
        let step_multiply_adds = s * (nx * nx + n1 * n1 + 2 * nx + 1)
            + n1 * n1 * n1 / 6
            + n1 * n1
            + 2 * n1 * n1
            + nx
            + trial_multiply_adds;
        let worst_case_multiply_adds = nx * nx
            + BARRIER_MAX_STEPS
                * (step_multiply_adds + (BARRIER_MAX_HALVINGS - 1) * trial_multiply_adds)
            + 2 * s * nx
            + nx * nx
            + s * nx * nx
            + s * nu * nx;
        // y, the candidate, g, the step, g_i; H; two sets of slacks; r, λ, x~.
        let stack_bytes = 8 * (5 * n1 + n1 * n1 + 2 * s * (nx + 2) + s * nx + s + nx);

        // The scalar method of two ellipsoids. An inner problem at the secular cap:
        // v = Σ⁻¹b and its norm (2 nx), per secular step v, |v| and the cubic sum
        // (8 nx), the scaling and h (4 nx). A Newton step of λ_2: one inner problem; the
        // trial of a feasible point: one more and the exact test (W v and two gauges,
        // 3 nx² + nx). A call: b = T x~ and Σ b (nx² + nx), the steps, the fallback's
        // gauges and the input.
        let pair = hull.pair_tables();
        let (
            max_steps,
            step_multiply_adds,
            trial_multiply_adds,
            worst_case_multiply_adds,
            stack_bytes,
        ) = if pair.is_some() {
            let inner = (6 + 8 * PAIR_SECULAR_MAX_STEPS) * nx;
            let step = inner + 4;
            let trial = inner + 3 * nx * nx + nx;
            let worst = nx * nx
                + nx
                + nx * nx
                + PAIR_MAX_STEPS * (step + trial)
                + s * nx * nx
                + s * nu * nx;
            // x~, b, Σb, v; r and λ.
            (
                PAIR_MAX_STEPS,
                step,
                trial,
                worst,
                8 * (4 * nx + s * (nx + 1)),
            )
        } else {
            (
                BARRIER_MAX_STEPS,
                step_multiply_adds,
                trial_multiply_adds,
                worst_case_multiply_adds,
                stack_bytes,
            )
        };
        let zeros = vec![vec![0.0; nx]; nx];
        let (pair_t, pair_sigma, pair_w) = match pair {
            Some(tables) => (
                rows(&tables.t),
                tables.sigma.iter().copied().collect(),
                rows(&tables.w),
            ),
            None => (zeros.clone(), vec![0.0; nx], zeros),
        };

        let mut m = EllipsoidEmission {
            prefix: p.codegen.prefix.clone(),
            macro_prefix: p.codegen.prefix.to_ascii_uppercase(),
            real: p.codegen.real,
            nx,
            nu,
            n_controllers: s,
            pair: pair.is_some(),
            max_steps,
            secular_max_steps: PAIR_SECULAR_MAX_STEPS,
            secular_tol: PAIR_SECULAR_TOL,
            converged: PAIR_CONVERGED,
            pad: PAIR_PAD,
            pad_growth: PAIR_PAD_GROWTH,
            pad_max: PAIR_PAD_MAX,
            pair_margin: PAIR_INFEASIBLE_MARGIN,
            pair_t,
            pair_sigma,
            pair_w,
            max_halvings: BARRIER_MAX_HALVINGS,
            tau_start: BARRIER_TAU_START,
            growth: BARRIER_GROWTH,
            tau_max: BARRIER_TAU_MAX,
            centred: BARRIER_CENTRED,
            final_centred: BARRIER_FINAL_CENTRED,
            infeasible_margin: INFEASIBLE_MARGIN,
            out_of_domain: p.codegen.out_of_domain,
            shapes: hull.shapes().iter().map(rows).collect(),
            whiteners,
            gains: law.controllers.iter().map(|c| rows(&c.gain)).collect(),
            saturated_flags: law
                .controllers
                .iter()
                .map(|c| usize::from(c.saturated))
                .collect(),
            saturated: law.controllers.iter().map(|c| c.saturated).collect(),
            x_unit_inv: units.x().iter().map(|v| 1.0 / v).collect(),
            u_unit: units.u().iter().copied().collect(),
            x_unit: units.x().iter().copied().collect(),
            u_lower: input_set.lower,
            u_upper: input_set.upper,
            u_rows: input_set.rows,
            u_rhs: input_set.rhs,
            safe_input: p.codegen.safe_input.iter().copied().collect(),
            sample_states: steps.len(),
            sample_max_steps,
            sample_mean_steps,
            step_multiply_adds,
            trial_multiply_adds,
            worst_case_multiply_adds,
            stack_bytes,
            banner: Vec::new(),
            signal_indices: super::signal_indices(p),
            output_feedback: super::output_feedback::OutputFeedback::of(p, false)?,
            operating_point: super::OperatingPointEmission::of(p, false)?,
            table_bytes: 0,
        };
        let entries = m.real_entries();
        entries.check_finite(m.real)?;
        m.table_bytes = 8 * entries.0.len()
            + m.n_controllers
            + m.output_feedback
                .as_ref()
                .map_or(0, |o| o.table_bytes(m.real));
        m.banner = ellipsoid_banner(p, source, l, target, &m);
        Ok(m)
    }

    /// Every real table entry.
    fn real_entries(&self) -> RealEntries {
        let mut out = RealEntries::default();
        for p in &self.shapes {
            out.rows("el_p", p);
        }
        for w in &self.whiteners {
            out.rows("el_l_inv", w);
        }
        for g in &self.gains {
            out.rows("gains", g);
        }
        out.rows("el_t", &self.pair_t);
        out.list("el_sigma", &self.pair_sigma);
        out.rows("el_w", &self.pair_w);
        out.list("x_unit_inv", &self.x_unit_inv);
        out.list("u_unit", &self.u_unit);
        out.list("u_lower", &self.u_lower);
        out.list("u_upper", &self.u_upper);
        out.rows("u_rows", &self.u_rows);
        out.list("u_rhs", &self.u_rhs);
        out.list("safe_input", &self.safe_input);
        out
    }

    /// Whether a state outside the hull gets the safe input.
    pub fn out_of_domain_safe(&self) -> bool {
        self.out_of_domain == OutOfDomain::Safe
    }

    /// `1`/`0` per controller, for the C table of saturated controllers.
    pub fn saturated_flags(&self) -> &[usize] {
        &self.saturated_flags
    }
}
