//! The validated problem: plain data that every later stage starts from.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::model::{ConstrainedSystem, Realisation, Rescale, Sampling, Scaling};
use crate::Tol;

/// A validated law.toml: the plant, its constraints, the controllers and the law to build.
///
/// Built by [`Problem::try_from`] from a [`super::LawFile`] (or by
/// [`super::parse_problem`] from TOML text); every invariant listed on the fields holds.
#[derive(Clone, Debug, Serialize)]
pub struct Problem {
    /// Name of the law (a C identifier).
    pub name: String,
    /// The plant with its constraints: the model vertices (shared matrices already
    /// expanded; at least one), the disturbance D, W and the output C when given, X
    /// (with the output constraints `F_y C x <= g_y` folded in; bounded, the origin in
    /// its interior, not reduced to a minimal representation) and U (bounded, the origin
    /// in its interior; with its bounds when given as a box).
    pub system: ConstrainedSystem,
    /// For an input–output plant (`[[plant.io]]`), the realisation the system comes from:
    /// how the state is built from measured outputs and past inputs. Always in the
    /// file's units (the computing stages never read it).
    pub realisation: Option<Realisation>,
    /// For a continuous-time plant (`A_c`, `B_c`, `sample_time`): what was sampled and
    /// how; `system` holds the sampled model. In the file's units.
    pub sampling: Option<Sampling>,
    /// The normalised units of this problem's data (powers of two near the half-extents
    /// of X, U and W; see [`crate::model::Scaling`]): the computing stages run on
    /// [`Problem::normalised`].
    pub scaling: Scaling,
    /// The performance (inner) controller.
    pub inner: InnerController,
    /// The domain (outer) controller, when given.
    pub outer: Option<OuterController>,
    /// Controllers 2..s of a QP interpolation (`[[controller]]`; empty for other laws).
    /// Controller 1 is [`Problem::inner`].
    pub controllers: Vec<QpController>,
    /// Names and units of x, u and y (`[signals]`; numbered when not given).
    pub signals: super::Signals,
    /// The ISS cost of a QP interpolation (`[law.iss]`, Sect. 5.5), when given.
    pub iss: Option<IssSettings>,
    /// The ellipsoid of each controller 1..s of an interpolation over ellipsoids
    /// (`law.kind = "interpolating-ellipsoids"`; empty for other laws): controller 1
    /// from `[inner]`, 2..s from `[[controller]]` (whose gains are in
    /// [`Problem::controllers`]).
    pub ellipsoids: Vec<EllipsoidSettings>,
    /// The ellipsoidal designs of Ch. 2 to report (`[[ellipsoid]]`, in file order).
    pub ellipsoid_designs: Vec<EllipsoidDesign>,
    /// The operating point (`[operating_point]`), when given: the file's constraints were
    /// absolute and [`Problem::system`] holds them as deviations from it. In the file's
    /// units (the computing stages never read it; simulation and emission do).
    pub operating_point: Option<super::OperatingPoint>,
    /// The law to build.
    pub law: LawSettings,
    /// Options of the emitted code.
    pub codegen: CodegenSettings,
    /// Numerical tolerances (defaults overridden by `[tolerances]`).
    pub tol: Tol,
    /// What validation changed in the file's data and why (nearly parallel rows of X or U
    /// merged into one), in words for `icgen check`.
    pub notes: Vec<String>,
}

impl Problem {
    /// State dimension n.
    pub fn nx(&self) -> usize {
        self.system.nx()
    }

    /// Input dimension m.
    pub fn nu(&self) -> usize {
        self.system.nu()
    }

    /// Disturbance dimension (0 without disturbance).
    pub fn nw(&self) -> usize {
        self.system.nw()
    }

    /// The same problem in its normalised units ([`Problem::scaling`]), whose own
    /// scaling is then the identity.
    pub fn normalised(&self) -> Problem {
        self.rescale(&self.scaling)
    }
}

impl Rescale for Problem {
    fn rescale(&self, s: &Scaling) -> Self {
        Problem {
            name: self.name.clone(),
            system: self.system.rescale(s),
            realisation: self.realisation.clone(),
            sampling: self.sampling.clone(),
            scaling: self.scaling.relative_to(s),
            inner: match &self.inner {
                InnerController::Gain(k) => InnerController::Gain(s.gain(k)),
                InnerController::Lqr { q, r } => InnerController::Lqr {
                    q: s.state_form(q),
                    r: s.input_form(r),
                },
            },
            controllers: self.controllers.iter().map(|c| c.rescale(s)).collect(),
            iss: self.iss.as_ref().map(|i| i.rescale(s)),
            ellipsoids: self
                .ellipsoids
                .iter()
                .map(|e| EllipsoidSettings {
                    saturated: e.saturated,
                    given: e.given.as_ref().map(|p| s.state_shape(p)),
                })
                .collect(),
            ellipsoid_designs: self
                .ellipsoid_designs
                .iter()
                .map(|d| d.rescale(s))
                .collect(),
            signals: self.signals.clone(),
            operating_point: self.operating_point.clone(),
            outer: self.outer.as_ref().map(|o| match o {
                OuterController::Saturated {
                    gain,
                    max_iterations,
                } => OuterController::Saturated {
                    gain: s.gain(gain),
                    max_iterations: *max_iterations,
                },
                o @ OuterController::Vertex { .. } => o.clone(),
            }),
            law: self.law,
            codegen: CodegenSettings {
                safe_input: s.input(&self.codegen.safe_input),
                ..self.codegen.clone()
            },
            tol: self.tol,
            notes: self.notes.clone(),
        }
    }
}

/// The inner (performance) controller.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum InnerController {
    /// A given gain, `u = K x` (m×n).
    Gain(DMatrix<f64>),
    /// LQR with weights Q (n×n, symmetric PSD) and R (m×m, symmetric PD).
    Lqr {
        /// State weight Q, `nx × nx`, symmetric positive semidefinite.
        q: DMatrix<f64>,
        /// Input weight R, `nu × nu`, symmetric positive definite.
        r: DMatrix<f64>,
    },
}

/// One more controller of a QP interpolation, linear (Sect. 4.5, 5.3) or saturated
/// (Sect. 4.6, 5.4): its gain, the weights of its Lyapunov decrease condition (4.60),
/// and optionally a given auxiliary gain and a given Lyapunov matrix.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct QpController {
    /// The gain K_i: given, or the LQR gain of given weights.
    pub gain: InnerController,
    /// `u = sat(K_i x)` over Ω_s^{H_i} (Sect. 4.6, 5.4) rather than `u = K_i x` over Ω_i.
    pub saturated: bool,
    /// A given auxiliary gain H_i (m×n) of a saturated controller; `None`: (2.55)'s.
    pub auxiliary_gain: Option<DMatrix<f64>>,
    /// Q_i of (4.60) (n×n, symmetric positive semidefinite).
    pub weight_q: DMatrix<f64>,
    /// R_i of (4.60) (m×m, symmetric positive definite).
    pub weight_r: DMatrix<f64>,
    /// A given P_i (n×n, symmetric positive definite) instead of (4.62)/(5.26)'s.
    pub lyapunov: Option<DMatrix<f64>>,
}

impl Rescale for QpController {
    fn rescale(&self, s: &Scaling) -> Self {
        QpController {
            gain: match &self.gain {
                InnerController::Gain(k) => InnerController::Gain(s.gain(k)),
                InnerController::Lqr { q, r } => InnerController::Lqr {
                    q: s.state_form(q),
                    r: s.input_form(r),
                },
            },
            saturated: self.saturated,
            auxiliary_gain: self.auxiliary_gain.as_ref().map(|h| s.gain(h)),
            weight_q: s.state_form(&self.weight_q),
            weight_r: s.input_form(&self.weight_r),
            lyapunov: self.lyapunov.as_ref().map(|p| s.state_form(p)),
        }
    }
}

/// How the invariant ellipsoid E(P_i) of one controller of an interpolation over
/// ellipsoids is obtained.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EllipsoidSettings {
    /// `u = sat(K_i x)` with E(P_i) of (2.55) (box U), rather than `u = K_i x` with
    /// E(P_i) of (2.29) (`K_i E(P_i) ⊆ U`).
    pub saturated: bool,
    /// A given P_i (n×n, symmetric positive definite) instead of the designed one; it
    /// is checked (and, when saturated, given the auxiliary gain H_i that contracts it
    /// the most).
    pub given: Option<DMatrix<f64>>,
}

/// Which LMI design of Ch. 2 an `[[ellipsoid]]` table asks for.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum EllipsoidDesignKind {
    /// (2.29): the largest robustly invariant E(P) with `u = K x` (K given or designed).
    Invariant,
    /// (2.30): as (2.29), strictly contractive.
    Contractive,
    /// (2.55): the largest invariant E(P) of `u = sat(K x)`, with the auxiliary gain H.
    Saturated,
    /// (2.58): the saturated gain K that contracts a given (or (2.29)-designed) E(P)
    /// the most.
    SaturatedGain,
}

impl EllipsoidDesignKind {
    /// The name used in law.toml.
    pub fn as_str(&self) -> &'static str {
        match self {
            EllipsoidDesignKind::Invariant => "invariant",
            EllipsoidDesignKind::Contractive => "contractive",
            EllipsoidDesignKind::Saturated => "saturated",
            EllipsoidDesignKind::SaturatedGain => "saturated-gain",
        }
    }

    /// The book's equation of the design: "2.29", "2.30", "2.55" or "2.58".
    pub fn equation(&self) -> &'static str {
        match self {
            EllipsoidDesignKind::Invariant => "2.29",
            EllipsoidDesignKind::Contractive => "2.30",
            EllipsoidDesignKind::Saturated => "2.55",
            EllipsoidDesignKind::SaturatedGain => "2.58",
        }
    }
}

/// One `[[ellipsoid]]` table after validation: an ellipsoidal design of Sects. 2.3.3
/// and 2.4.3 that `icgen sets` reports (the law does not use it).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EllipsoidDesign {
    /// The design.
    pub kind: EllipsoidDesignKind,
    /// The gain K (m×n): required for `saturated`, optional for `invariant` and
    /// `contractive` (designed when `None`), `None` for `saturated-gain`.
    pub gain: Option<DMatrix<f64>>,
    /// A given P (n×n, symmetric positive definite), checked instead of designed.
    pub given_p: Option<DMatrix<f64>>,
    /// A given auxiliary gain H (m×n), only with `given_p` (`saturated`,
    /// `saturated-gain`).
    pub given_h: Option<DMatrix<f64>>,
    /// The contraction rate λ: `A_c E(P) ⊆ λ E(P)` (1 for `invariant`, `saturated`,
    /// `saturated-gain`; `0 < λ < 1` for `contractive`).
    pub rate: f64,
    /// The weights w of the objective `Σ w_i P_ii` (all 1: trace P), positive.
    pub trace_weight: DVector<f64>,
}

impl Rescale for EllipsoidDesign {
    fn rescale(&self, s: &Scaling) -> Self {
        // Σ w_i P_ii = Σ w_i s_i² P̃_ii with P = S P̃ S: the objective is the same.
        let sx = s.x();
        EllipsoidDesign {
            kind: self.kind,
            gain: self.gain.as_ref().map(|k| s.gain(k)),
            given_p: self.given_p.as_ref().map(|p| s.state_shape(p)),
            given_h: self.given_h.as_ref().map(|h| s.gain(h)),
            rate: self.rate,
            trace_weight: self.trace_weight.component_mul(&sx.component_mul(sx)),
        }
    }
}

/// `[law.iss]` after validation: the weights of the ISS cost (5.67), the structure of
/// its P, and a given P.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct IssSettings {
    /// Q of (5.67) (n×n, symmetric positive semidefinite).
    pub q: DMatrix<f64>,
    /// R of (5.67) (m×m, symmetric positive definite).
    pub r: DMatrix<f64>,
    /// The structure of P designed by (5.73).
    pub structure: crate::control::IssStructure,
    /// A given P (s·n square, symmetric positive definite) instead of (5.73)'s.
    pub given: Option<DMatrix<f64>>,
}

impl Rescale for IssSettings {
    fn rescale(&self, s: &Scaling) -> Self {
        IssSettings {
            q: s.state_form(&self.q),
            r: s.input_form(&self.r),
            structure: self.structure,
            given: self.given.as_ref().map(|p| s.stacked_state_form(p)),
        }
    }
}

/// The outer (domain) controller.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum OuterController {
    /// Vertex control over the controlled invariant set C_N, `horizon = N >= 1`.
    Vertex {
        /// N of C_N, `1 <= N <= MAX_HORIZON`.
        horizon: usize,
    },
    /// Saturated controller `sat(K_s x)` (m×n) over its invariant set Ω_s. With
    /// `max_iterations`, Procedure 2.4 stops there and the last C_i (invariant, an inner
    /// approximation of Ω_s) stands in for Ω_s; without it, Ω_s must converge.
    Saturated {
        /// K_s, `nu × nx`.
        gain: DMatrix<f64>,
        /// Cap on the steps of Procedure 2.4, `1..=MAX_SET_ITERATIONS`; `None`: run to
        /// convergence (failing at `MAX_SET_ITERATIONS`).
        max_iterations: Option<usize>,
    },
}

/// Which control law to build, with its own parameters.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// Vertex control (Sect. 3.4) over C_N.
    Vertex,
    /// Interpolating control via LP (Sect. 4.2–4.3, 5.2).
    InterpolatingLp,
    /// Two-level interpolating control (Sect. 4.4) with intermediate set C_s,
    /// `1 <= intermediate_horizon < outer horizon`.
    InterpolatingTwoLevel {
        /// s of C_s, `1 <= s < outer.horizon`.
        intermediate_horizon: usize,
    },
    /// Interpolating control via QP (Sect. 4.5).
    InterpolatingQp,
    /// Interpolation over the convex hull of invariant ellipsoids (Sect. 4.7, 5.6),
    /// implicit only: the conic problem (4.94)/(5.87) at every step.
    InterpolatingEllipsoids,
    /// MPC with a quadratic cost (Sect. 3.3), the comparison peer.
    Mpc {
        /// Prediction horizon N, `1 <= N <= MAX_HORIZON`.
        horizon: usize,
        /// Dual-mode MPC (3.24): terminal cost `x_Nᵀ P x_N` with P of the Riccati
        /// equation (3.22) and terminal set `x_N ∈ Ω_max` of the LQR gain (3.23)
        /// (`true`, the default); `false`: stage cost Q on x_N and `x_N ∈ X` (Ex. 3.1).
        terminal: bool,
    },
}

impl LawKind {
    /// The interpolation coefficient of the outer controller alone: 1, or 2 for the
    /// two-level law, whose coefficient is `1 + c_1*` on the outer level (Sect. 4.4).
    pub fn coefficient_max(&self) -> f64 {
        match self {
            LawKind::InterpolatingTwoLevel { .. } => 2.0,
            _ => 1.0,
        }
    }

    /// The name used in law.toml.
    pub fn as_str(&self) -> &'static str {
        match self {
            LawKind::Vertex => "vertex",
            LawKind::InterpolatingLp => "interpolating-lp",
            LawKind::InterpolatingTwoLevel { .. } => "interpolating-two-level",
            LawKind::InterpolatingQp => "interpolating-qp",
            LawKind::InterpolatingEllipsoids => "interpolating-ellipsoids",
            LawKind::Mpc { .. } => "mpc",
        }
    }
}

/// `[law]` after validation.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
pub struct LawSettings {
    /// The law to build, with its own parameters (`law.kind`).
    pub kind: LawKind,
    /// Build the explicit PWA law (true) or evaluate it implicitly.
    pub explicit: bool,
    /// Merge regions with identical affine laws.
    pub merge: bool,
}

/// Floating-point type of the emitted code.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Real {
    /// `double` in C, `f64` in Rust (the default).
    Double,
    /// `float` in C, `f32` in Rust; tables are rounded to f32.
    Float,
}

impl Real {
    /// The name used in law.toml (and the C type).
    pub fn as_str(&self) -> &'static str {
        match self {
            Real::Double => "double",
            Real::Float => "float",
        }
    }
}

/// What the emitted code outputs for a state outside the domain.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum OutOfDomain {
    /// The law of the leaf the tree reaches, brought into U.
    Clamp,
    /// `safe_input`.
    Safe,
}

impl OutOfDomain {
    /// The name used in law.toml.
    pub fn as_str(&self) -> &'static str {
        match self {
            OutOfDomain::Clamp => "clamp",
            OutOfDomain::Safe => "safe",
        }
    }
}

/// `[codegen]` after validation.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CodegenSettings {
    /// C identifier (not a keyword, not reserved) that starts every public symbol.
    pub prefix: String,
    /// Floating-point type of the tables and of the entry points' arguments.
    pub real: Real,
    /// What the emitted code outputs for a state outside the domain.
    pub out_of_domain: OutOfDomain,
    /// m numbers inside U.
    pub safe_input: DVector<f64>,
    /// Also emit an entry point that returns c*(x) with u (`<prefix>_eval_coefficient`
    /// in C, `eval_with_coefficient` in Rust); validation rejects it for `vertex`.
    pub emit_coefficient: bool,
}
