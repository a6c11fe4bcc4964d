//! Closed-loop simulation of a law on its uncertain, time-varying plant.
//!
//! Each step draws the plant as a random convex combination of the model vertices,
//! `(A(k), B(k)) = Σ λ_i (A_i, B_i)` with `λ` uniform on the simplex (normalised
//! exponentials), and the disturbance `w(k)` uniform in W (rejection sampling in the
//! bounding box of W's vertices). The input comes from the implicit law (an LP per step)
//! or from the explicit PWA law. Everything is reproducible from the seed
//! ([`SplitMix64`]).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use thiserror::Error;

use crate::control::{
    implicit_interpolating_control, implicit_two_level_control, LawError, OuterLaw, ProblemLaw,
};
use crate::geometry::{GeometryError, Polytope};
use crate::model::Rescale;
use crate::pwa::PwaLaw;
use crate::sets::ProblemSets;
use crate::spec::{LawKind, Problem};
use crate::testing::SplitMix64;
use crate::tol::COEFFICIENT_SLACK;
use crate::Tol;

/// Rejection sampling of w gives up after this many draws (W fills less than 1e-4 of
/// its bounding box, which a well-posed disturbance set never does).
pub const MAX_REJECTION_DRAWS: usize = 10_000;

/// Failures of a simulation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The initial state is unusable (input error); the message continues "x0 …".
    #[error("x0 {0}")]
    InitialState(String),
    /// The requested form of the law does not exist for this problem (input error).
    #[error("{0}")]
    NotAvailable(String),
    /// The state left the law's domain (the law or its certificate is wrong).
    #[error(
        "step {step}: the state {x:?} is outside the domain of the law (by {by:.3e}); \
         the closed loop is not recursively feasible from this initial state"
    )]
    OutsideDomain {
        /// The step k at which x(k) is outside (0 is checked as an initial state instead).
        step: usize,
        /// x(k) (length nx).
        x: Vec<f64>,
        /// Largest row violation of the domain at x(k), above `tol.feasibility()`.
        by: f64,
    },
    /// The law could not be evaluated.
    #[error("step {step}: {source}")]
    Law {
        /// The step k whose input could not be computed.
        step: usize,
        /// Why: for the explicit law no region contains x(k); for the implicit law the
        /// LP or a vertex-control cone failed.
        #[source]
        source: LawError,
    },
    /// Sampling W failed.
    #[error("{0}")]
    Sampling(String),
    /// A polytope operation failed (the vertices of W).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}

impl SimError {
    /// Whether the input is at fault (exit 2): an unusable initial state or a form of
    /// the law that does not exist.
    pub fn is_input_error(&self) -> bool {
        matches!(self, SimError::InitialState(_) | SimError::NotAvailable(_))
    }
}

/// Which form of the law computes the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LawForm {
    /// LP (4.10) each step (vertex control: the simplicial-cone law (3.46)).
    Implicit,
    /// The explicit PWA law (sequential region search).
    Explicit,
}

impl LawForm {
    /// The `--law` spelling, also the serialised name (`"implicit"`, `"explicit"`).
    pub fn as_str(&self) -> &'static str {
        match self {
            LawForm::Implicit => "implicit",
            LawForm::Explicit => "explicit",
        }
    }
}

/// Constraint violations along a trajectory.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Violations {
    /// Steps whose value exceeds some row by more than the feasibility tolerance.
    pub count: usize,
    /// The largest excess beyond the feasibility tolerance (0 when `count` is 0).
    pub worst: f64,
}

impl Violations {
    fn record(&mut self, set: &Polytope, v: &DVector<f64>, tol: &Tol) {
        let excess = set.max_violation(v) - tol.feasibility();
        if excess > 0.0 {
            self.count += 1;
            self.worst = self.worst.max(excess);
        }
    }
}

/// One closed-loop run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trajectory {
    /// The form of the law that computed the inputs.
    pub law: LawForm,
    /// Seed of the model-weight and disturbance draws; the same seed and x(0) give the
    /// same trajectory.
    pub seed: u64,
    /// x(0), …, x(K).
    pub x: Vec<Vec<f64>>,
    /// u(0), …, u(K-1).
    pub u: Vec<Vec<f64>>,
    /// w(0), …, w(K-1) (empty without a disturbance).
    pub w: Vec<Vec<f64>>,
    /// The convex weights of the model vertices at each step.
    pub model_weights: Vec<Vec<f64>>,
    /// c*(0), …, c*(K) when the law has an interpolation coefficient.
    pub c: Option<Vec<f64>>,
    /// Violations of X by x(0), …, x(K).
    pub x_violations: Violations,
    /// Violations of U by u(0), …, u(K-1).
    pub u_violations: Violations,
    /// The first k with x(k) ∈ Ω_max.
    pub entered_omega_max: Option<usize>,
    /// Whether c* never increased (by more than [`COEFFICIENT_SLACK`]).
    pub c_non_increasing: Option<bool>,
    /// The largest step-to-step increase of c* (negative when it always decreased).
    pub c_largest_increase: Option<f64>,
    /// V_1(0), …, V_1(K), the Lyapunov function (4.64) of a QP interpolation (computed
    /// by its QP at every state, whichever form of the law gave the input).
    pub lyapunov: Option<Vec<f64>>,
    /// With the ISS cost of Sect. 5.5, for k < K the bound (5.77) on the step of V_1:
    /// `V_1(k+1) - V_1(k) <= -x(k)ᵀQx(k) - u(k)ᵀRu(k) + θ ω(k)ᵀω(k)`, with
    /// `ω = [w, λ_2 w … λ_s w]` (Theorem 5.6); V_1 may rise near the origin, this may not.
    pub iss_bound: Option<Vec<f64>>,
    /// λ_1(k) … λ_s(k), k = 0 … K, of an interpolation over ellipsoids (4.94), whose
    /// c* is `λ_2 + … + λ_s`, its Lyapunov function (4.92).
    pub lambda: Option<Vec<Vec<f64>>>,
    /// y(0), …, y(K) = C x(k), the measured outputs, for an input-output plant (whose
    /// state is made of past outputs and inputs).
    pub y: Option<Vec<Vec<f64>>>,
}

impl Trajectory {
    /// `true` when neither X nor U was violated.
    pub fn admissible(&self) -> bool {
        self.x_violations.count == 0 && self.u_violations.count == 0
    }

    /// The quadratic cost `Σ_{k<K} x(k)ᵀ Q x(k) + u(k)ᵀ R u(k)` of the run (the steps
    /// that have an input), the measure the book's comparisons use.
    pub fn cost(&self, q: &DMatrix<f64>, r: &DMatrix<f64>) -> f64 {
        let form = |m: &DMatrix<f64>, v: &[f64]| {
            let v = DVector::from_column_slice(v);
            (v.transpose() * m * &v)[(0, 0)]
        };
        self.u
            .iter()
            .zip(&self.x)
            .map(|(u, x)| form(q, x) + form(r, u))
            .sum()
    }

    /// The first k from which the state stays in the Euclidean ball of `radius` around
    /// the origin until the end of the run (`None`: it is outside at the last step).
    pub fn settling_step(&self, radius: f64) -> Option<usize> {
        let inside = |x: &Vec<f64>| x.iter().map(|v| v * v).sum::<f64>().sqrt() <= radius;
        let outside_after = self.x.iter().rposition(|x| !inside(x));
        match outside_after {
            None => Some(0),
            Some(k) if k + 1 < self.x.len() => Some(k + 1),
            Some(_) => None,
        }
    }

    /// The largest |u_i(k)| over the run (0 for a run without steps).
    pub fn max_abs_input(&self) -> f64 {
        self.u
            .iter()
            .flatten()
            .fold(0.0, |m: f64, v| m.max(v.abs()))
    }

    /// The trajectory as CSV: `k,x1..xn,[y1..yp,]u1..um,c[,v1]`; the last row (k = K)
    /// has no input.
    pub fn to_csv(&self) -> String {
        let nx = self.x.first().map_or(0, Vec::len);
        let nu = self.u.first().map_or(0, Vec::len);
        let ny = self.y.as_ref().and_then(|y| y.first()).map_or(0, Vec::len);
        self.to_csv_named(&crate::spec::Signals::numbered(nx, nu, ny))
    }

    /// [`Trajectory::to_csv`] with the columns of x, y and u named by `signals`
    /// (`[signals]`; the units are not in the header, which stays one word per column).
    pub fn to_csv_named(&self, signals: &crate::spec::Signals) -> String {
        let nu = self.u.first().map_or(signals.u.len(), Vec::len);
        let mut head = vec!["k".to_string()];
        head.extend(signals.x.iter().map(|s| s.name.clone()));
        if self.y.is_some() {
            head.extend(signals.y.iter().map(|s| s.name.clone()));
        }
        head.extend(signals.u.iter().map(|s| s.name.clone()));
        head.push("c".into());
        if self.lyapunov.is_some() {
            head.push("v1".into());
        }
        let s_count = self
            .lambda
            .as_ref()
            .and_then(|l| l.first())
            .map_or(0, Vec::len);
        head.extend((1..=s_count).map(|i| format!("lambda{i}")));
        let mut s = head.join(",") + "\n";
        for (k, x) in self.x.iter().enumerate() {
            let mut row = vec![k.to_string()];
            row.extend(x.iter().map(|v| format!("{v:e}")));
            if let Some(y) = &self.y {
                row.extend(y[k].iter().map(|v| format!("{v:e}")));
            }
            match self.u.get(k) {
                Some(u) => row.extend(u.iter().map(|v| format!("{v:e}"))),
                None => row.extend(std::iter::repeat_n(String::new(), nu)),
            }
            row.push(match &self.c {
                Some(c) => format!("{:e}", c[k]),
                None => String::new(),
            });
            if let Some(v) = &self.lyapunov {
                row.push(format!("{:e}", v[k]));
            }
            if let Some(l) = &self.lambda {
                row.extend(l[k].iter().map(|v| format!("{v:e}")));
            }
            s += &(row.join(",") + "\n");
        }
        s
    }
}

/// Wall-clock time the law took per step of a run (the domain check, and the
/// explicit law's region search or the implicit law's LP or QP), measured in process.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EvaluationTimes {
    /// Number of evaluations (K + 1: every state of the run, the last one included).
    pub count: usize,
    /// Sum over the evaluations.
    pub total: std::time::Duration,
    /// The slowest evaluation.
    pub max: std::time::Duration,
}

impl EvaluationTimes {
    fn record(&mut self, d: std::time::Duration) {
        self.count += 1;
        self.total += d;
        self.max = self.max.max(d);
    }

    /// The mean time per evaluation (zero without evaluations).
    pub fn mean(&self) -> std::time::Duration {
        match u32::try_from(self.count) {
            Ok(n) if n > 0 => self.total / n,
            _ => std::time::Duration::ZERO,
        }
    }
}

/// The disturbance `D w` with what sampling W needs.
struct Sampler {
    d: DMatrix<f64>,
    w: Polytope,
    /// Bounding box of W (from its vertices).
    lo: DVector<f64>,
    hi: DVector<f64>,
}

/// A problem's closed loop, ready to simulate many times.
pub struct ClosedLoop<'a> {
    p: &'a Problem,
    sets: &'a ProblemSets,
    law: &'a ProblemLaw,
    form: LawForm,
    w: Option<Sampler>,
    /// For the implicit form: the law and Ω_max in the units the sets were computed in
    /// ([`ProblemSets::units`]), where the online LPs and QPs run, so that their
    /// tolerances are relative to the sets as in every other stage.
    normalised: Option<(ProblemLaw, Polytope)>,
}

impl<'a> ClosedLoop<'a> {
    /// The closed loop with the given form of the law (`None`: explicit when the law has
    /// an explicit form, implicit otherwise).
    pub fn try_new(
        p: &'a Problem,
        sets: &'a ProblemSets,
        law: &'a ProblemLaw,
        form: Option<LawForm>,
    ) -> Result<Self, SimError> {
        let form = match form {
            Some(LawForm::Explicit) if law.explicit.is_none() => {
                return Err(SimError::NotAvailable(format!(
                    "{}: the law has no explicit form (law.explicit = false or not available \
                     for this outer controller); use --law implicit",
                    p.name
                )))
            }
            Some(f) => f,
            None if law.explicit.is_some() => LawForm::Explicit,
            None => LawForm::Implicit,
        };
        let implicit_qp = (law.kind == LawKind::InterpolatingQp && law.qp_interpolation.is_some())
            || law.ellipsoid_interpolation.is_some();
        if form == LawForm::Implicit
            && !implicit_qp
            && !matches!(
                law.kind,
                LawKind::Vertex
                    | LawKind::InterpolatingLp
                    | LawKind::InterpolatingTwoLevel { .. }
                    | LawKind::Mpc { .. }
            )
        {
            return Err(SimError::NotAvailable(format!(
                "the implicit form of law.kind = \"{}\" cannot be simulated in this version",
                law.kind.as_str()
            )));
        }
        let w = match p.system.model().disturbance() {
            Some(dist) => {
                let vs = dist.w().vertices(&p.tol)?;
                let nw = dist.nw();
                let mut lo = DVector::from_element(nw, f64::INFINITY);
                let mut hi = DVector::from_element(nw, f64::NEG_INFINITY);
                for v in &vs {
                    for i in 0..nw {
                        lo[i] = lo[i].min(v[i]);
                        hi[i] = hi[i].max(v[i]);
                    }
                }
                Some(Sampler {
                    d: dist.d().clone(),
                    w: dist.w().clone(),
                    lo,
                    hi,
                })
            }
            None => None,
        };
        let normalised = (form == LawForm::Implicit).then(|| {
            (
                law.rescale(&sets.units),
                sets.units.state_set(&sets.omega_max.set),
            )
        });
        Ok(ClosedLoop {
            p,
            sets,
            law,
            form,
            w,
            normalised,
        })
    }

    /// The form of the law in use.
    pub fn form(&self) -> LawForm {
        self.form
    }

    /// The law's domain (C_N, Ω_s, the feasible set of an explicit MPC, or X for an
    /// implicit MPC, whose QP reports the states it cannot handle).
    pub fn domain(&self) -> &Polytope {
        self.law.domain(self.p)
    }

    /// Checks an initial state: right length, finite, inside the domain.
    pub fn check_initial_state(&self, x0: &[f64]) -> Result<DVector<f64>, SimError> {
        let nx = self.p.nx();
        if x0.len() != nx {
            return Err(SimError::InitialState(format!(
                "has {} component(s) but the plant has {nx} states, so give {nx} numbers \
                 separated by commas",
                x0.len()
            )));
        }
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(SimError::InitialState(format!(
                "component {} is {}; every component must be a finite number",
                i + 1,
                x0[i]
            )));
        }
        let x = DVector::from_column_slice(x0);
        let by = self.domain().max_violation(&x);
        if by > self.p.tol.feasibility() {
            return Err(SimError::InitialState(format!(
                "{x0:?} is outside the domain of the law (it exceeds a row of the domain by \
                 {by:.4}); pick a point inside (see `icgen sets` for its vertices)"
            )));
        }
        Ok(x)
    }

    /// Input and c* at `x` (step `k` only names errors); `warm` is the working set of
    /// the previous implicit MPC step, replaced by this step's; `lambda` receives the
    /// λ_1 … λ_s of an interpolation over ellipsoids (whose c* is λ_2 + … + λ_s).
    fn control(
        &self,
        k: usize,
        x: &DVector<f64>,
        warm: &mut Vec<usize>,
        lambda: &mut Option<Vec<f64>>,
    ) -> Result<(DVector<f64>, Option<f64>), SimError> {
        let tol = &self.p.tol;
        let by = self.domain().max_violation(x);
        if by > tol.feasibility() {
            return Err(SimError::OutsideDomain {
                step: k,
                x: x.iter().copied().collect(),
                by,
            });
        }
        let outside = |what: &str| SimError::Law {
            step: k,
            source: LawError::OutsideDomain {
                x: x.iter().copied().collect(),
                what: what.into(),
            },
        };
        match self.form {
            LawForm::Explicit => {
                let e: &PwaLaw = self
                    .law
                    .explicit
                    .as_ref()
                    .ok_or_else(|| SimError::NotAvailable("no explicit law".into()))?;
                let ev = e
                    .eval(x, tol)
                    .ok_or_else(|| outside("no region of the explicit law contains it"))?;
                // Merged regions may lose the affine c*; the unmerged law carries it.
                let c = match (ev.coefficient, &self.law.unmerged) {
                    (Some(c), _) => Some(c),
                    (None, Some(u)) => u.eval(x, tol).and_then(|e| e.coefficient),
                    (None, None) => None,
                };
                Ok((ev.u, c))
            }
            LawForm::Implicit => {
                let (law, omega_max) = self.normalised.as_ref().ok_or_else(|| {
                    SimError::NotAvailable("bug in icgen: no normalised implicit law".into())
                })?;
                let units = &self.sets.units;
                let xn = units.state(x);
                let user_input = |u: &DVector<f64>| units.inverse().input(u);
                if let Some(ei) = &law.ellipsoid_interpolation {
                    let step = ei
                        .control(&xn, tol)
                        .map_err(|source| SimError::Law { step: k, source })?;
                    let c = step.outer_weight();
                    *lambda = Some(step.lambda);
                    return Ok((user_input(&step.u), Some(c)));
                }
                if let Some(qi) = &law.qp_interpolation {
                    let step = qi
                        .control(&xn, warm, tol)
                        .map_err(|source| SimError::Law { step: k, source })?;
                    *warm = step.active;
                    return Ok((user_input(&step.u), None));
                }
                match (&law.kind, &law.outer, &law.mpc) {
                    (LawKind::Mpc { .. }, _, Some(mpc)) => {
                        let step = mpc
                            .control(&xn, warm, tol)
                            .map_err(|source| SimError::Law { step: k, source })?;
                        *warm = step.active;
                        Ok((user_input(&step.u), None))
                    }
                    (LawKind::Vertex, Some(OuterLaw::Vertex(vc)), _) => {
                        let u = vc
                            .eval(&xn, tol)
                            .ok_or_else(|| outside("no vertex-control cone contains it"))?;
                        Ok((user_input(&u), None))
                    }
                    (LawKind::InterpolatingTwoLevel { .. }, Some(OuterLaw::Vertex(vc)), _) => {
                        let vc_s = law.intermediate.as_ref().ok_or_else(|| {
                            SimError::NotAvailable(
                                "bug in icgen: the two-level law has no intermediate set".into(),
                            )
                        })?;
                        let s = implicit_two_level_control(
                            vc,
                            vc_s,
                            omega_max,
                            &law.inner_gain,
                            &xn,
                            tol,
                        )
                        .map_err(|source| SimError::Law { step: k, source })?;
                        Ok((user_input(&s.u), Some(s.c)))
                    }
                    (_, Some(outer), _) => {
                        let s = implicit_interpolating_control(
                            outer,
                            omega_max,
                            &law.inner_gain,
                            &xn,
                            tol,
                        )
                        .map_err(|source| SimError::Law { step: k, source })?;
                        Ok((user_input(&s.u), Some(s.c)))
                    }
                    (kind, None, _) => Err(SimError::NotAvailable(format!(
                        "the implicit form of law.kind = \"{}\" has no controller",
                        kind.as_str()
                    ))),
                }
            }
        }
    }

    /// The law's QP interpolation in the units the sets were computed in, where the
    /// implicit law solves it. (V_1 does not depend on the units: the λ_i have none and
    /// `r_iᵀP_i r_i` is a form.)
    fn normalised_qp_interpolation(&self) -> Option<crate::control::QpInterpolation> {
        match &self.normalised {
            Some((law, _)) => law.qp_interpolation.clone(),
            None => self
                .law
                .qp_interpolation
                .as_ref()
                .map(|q| q.rescale(&self.sets.units)),
        }
    }

    /// Uniform weights on the simplex: normalised exponentials.
    fn model_weights(&self, rng: &mut SplitMix64) -> Vec<f64> {
        let q = self.p.system.model().vertices().len();
        if q == 1 {
            return vec![1.0];
        }
        let e: Vec<f64> = (0..q)
            .map(|_| -(1.0 - rng.uniform()).ln()) // 1 - U ∈ (0, 1]
            .collect();
        let s: f64 = e.iter().sum();
        if s <= 0.0 {
            return vec![1.0 / q as f64; q];
        }
        e.iter().map(|v| v / s).collect()
    }

    fn disturbance(&self, rng: &mut SplitMix64) -> Result<Option<DVector<f64>>, SimError> {
        let Some(Sampler { w, lo, hi, .. }) = &self.w else {
            return Ok(None);
        };
        for _ in 0..MAX_REJECTION_DRAWS {
            let v = DVector::from_fn(lo.len(), |i, _| rng.range(lo[i], hi[i]));
            if w.max_violation(&v) <= 0.0 {
                return Ok(Some(v));
            }
        }
        Err(SimError::Sampling(format!(
            "no sample of W accepted in {MAX_REJECTION_DRAWS} draws from its bounding box"
        )))
    }

    /// Simulates `steps` steps from `x0` with the random sequences of `seed`.
    pub fn run(&self, x0: &[f64], steps: usize, seed: u64) -> Result<Trajectory, SimError> {
        self.run_timed(x0, steps, seed).map(|(t, _)| t)
    }

    /// [`ClosedLoop::run`], also timing the law at every step. The model-weight and
    /// disturbance sequences depend on the seed and the plant only, not on the law, so
    /// two laws of one plant run with one seed see the same plant.
    pub fn run_timed(
        &self,
        x0: &[f64],
        steps: usize,
        seed: u64,
    ) -> Result<(Trajectory, EvaluationTimes), SimError> {
        let tol = &self.p.tol;
        let mut times = EvaluationTimes::default();
        let mut x = self.check_initial_state(x0)?;
        let mut rng = SplitMix64::new(seed);
        let omega_max = &self.sets.omega_max.set;
        let mut t = Trajectory {
            law: self.form,
            seed,
            x: vec![x.iter().copied().collect()],
            u: Vec::with_capacity(steps),
            w: Vec::new(),
            model_weights: Vec::with_capacity(steps),
            c: None,
            x_violations: Violations::default(),
            u_violations: Violations::default(),
            entered_omega_max: None,
            c_non_increasing: None,
            c_largest_increase: None,
            lyapunov: None,
            iss_bound: None,
            lambda: None,
            y: None,
        };
        let qp_interpolation = self.normalised_qp_interpolation();
        let iss = match (&qp_interpolation, &self.p.iss) {
            (Some(qi), Some(settings)) => match &qi.cost {
                crate::control::InterpolationCost::Iss(m) => Some((settings, m.theta)),
                crate::control::InterpolationCost::PerController(_) => None,
            },
            _ => None,
        };
        let mut v1 = Vec::new();
        let mut iss_bound = Vec::new();
        let mut shares = 0.0;
        let mut cs = Vec::with_capacity(steps + 1);
        let mut has_c = true;
        let mut warm = Vec::new();
        let mut lambdas = Vec::new();
        for k in 0..=steps {
            t.x_violations.record(self.p.system.x(), &x, tol);
            if t.entered_omega_max.is_none() && omega_max.contains_point(&x, tol) {
                t.entered_omega_max = Some(k);
            }
            let started = std::time::Instant::now();
            let mut lambda = None;
            let (u, c) = self.control(k, &x, &mut warm, &mut lambda)?;
            times.record(started.elapsed());
            if let Some(l) = lambda {
                lambdas.push(l);
            }
            if let Some(qi) = &qp_interpolation {
                // Outside the timed evaluation: a figure of the run, not of the law.
                let step = qi
                    .control(&self.sets.units.state(&x), &[], tol)
                    .map_err(|source| SimError::Law { step: k, source })?;
                v1.push(step.v1);
                // ωᵀω = wᵀw (1 + Σ_{i>=2} λ_i²).
                shares = 1.0 + step.lambda.iter().skip(1).map(|l| l * l).sum::<f64>();
            }
            match c {
                // The coefficient lies in [0, 1] (two-level: [0, 2]); the clamp removes
                // only the solver's rounding, and `+ 0.0` turns a -0 into 0.
                Some(c) => cs.push(c.clamp(0.0, self.law.kind.coefficient_max()) + 0.0),
                None => has_c = false,
            }
            if k == steps {
                break;
            }
            t.u_violations.record(self.p.system.u(), &u, tol);
            let lambda = self.model_weights(&mut rng);
            let mut next = DVector::zeros(x.len());
            for (l, m) in lambda.iter().zip(self.p.system.model().vertices()) {
                next += (&m.a * &x + &m.b * &u) * *l;
            }
            if let Some(w) = self.disturbance(&mut rng)? {
                let d = &self.w.as_ref().expect("bug in icgen: W without D").d;
                next += d * &w;
                if let Some((settings, theta)) = iss {
                    iss_bound.push(
                        theta * w.norm_squared() * shares
                            - x.dot(&(&settings.q * &x))
                            - u.dot(&(&settings.r * &u)),
                    );
                }
                t.w.push(w.iter().copied().collect());
            } else if let Some((settings, _)) = iss {
                iss_bound.push(-x.dot(&(&settings.q * &x)) - u.dot(&(&settings.r * &u)));
            }
            t.u.push(u.iter().copied().collect());
            t.model_weights.push(lambda);
            x = next;
            t.x.push(x.iter().copied().collect());
        }
        if has_c {
            let inc = cs
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::NEG_INFINITY, f64::max);
            if cs.len() > 1 {
                t.c_largest_increase = Some(inc);
                t.c_non_increasing = Some(inc <= COEFFICIENT_SLACK);
            } else {
                t.c_non_increasing = Some(true);
            }
            t.c = Some(cs);
        }
        if qp_interpolation.is_some() {
            t.lyapunov = Some(v1);
        }
        if !lambdas.is_empty() {
            t.lambda = Some(lambdas);
        }
        if iss.is_some() {
            t.iss_bound = Some(iss_bound);
        }
        if let Some(r) = &self.p.realisation {
            t.y = Some(
                t.x.iter()
                    .map(|x| {
                        (&r.c * DVector::from_column_slice(x))
                            .iter()
                            .copied()
                            .collect()
                    })
                    .collect(),
            );
        }
        Ok((t, times))
    }
}
