//! The in-process reference of one implicit QP law (MPC or interpolation via QP) and the
//! states the suite evaluates. The law is solved in the normalised units the sets were
//! computed in, as `icgen simulate` does.

use std::path::Path;

use icgen::codegen::QpEmission;
use icgen::control::{ray_samples, LawError, ProblemLaw};
use icgen::model::Rescale;
use icgen::sets::ProblemSets;
use icgen::spec::OutOfDomain;
use icgen::testing::Pipeline;
use icgen::{Polytope, Problem};
use nalgebra::DVector;

use super::implicit::Cache;

/// One in-process step: u (user units) and the optimal working set.
pub struct QpStep {
    pub u: DVector<f64>,
    pub active: Vec<usize>,
}

/// Everything the generator computed for one implicit QP law, in process.
pub struct QpReference {
    pub problem: Problem,
    pub sets: ProblemSets,
    pub law: ProblemLaw,
    /// The law.toml bytes.
    pub source: Vec<u8>,
    /// The law in the units the sets were computed in.
    pub law_n: ProblemLaw,
    /// The emission model of the C code (its tables and cap).
    pub emission: QpEmission,
    /// The domain (MPC: X; interpolation: conv(Ω_1 … Ω_s)), normalised.
    pub domain_n: Polytope,
    /// Vertices of W (empty without a disturbance).
    pub w_vertices: Vec<DVector<f64>>,
}

impl QpReference {
    /// The reference of the law in `toml`, computed on the first call in this process.
    pub fn get(toml: &'static str) -> &'static QpReference {
        static CACHE: Cache<QpReference> = Cache::new();
        CACHE.get(toml, || QpReference::compute(toml))
    }

    fn compute(toml: &str) -> QpReference {
        let run = Pipeline::run(Path::new(toml));
        let units = &run.sets.units;
        let law_n = run.law.rescale(units);
        let domain_n = match (&law_n.mpc, &law_n.qp_interpolation) {
            (Some(m), _) => m.x_set.clone(),
            (None, Some(q)) => q.domain.clone(),
            (None, None) => panic!("{toml}: not a QP law"),
        };
        let emission =
            QpEmission::new(&run.problem, &run.source, &run.law, &run.sets, "c").unwrap();
        let w_vertices = run
            .problem
            .system
            .model()
            .disturbance()
            .map(|d| d.w().vertices(&run.problem.tol).unwrap())
            .unwrap_or_default();
        QpReference {
            problem: run.problem,
            sets: run.sets,
            law: run.law,
            source: run.source,
            law_n,
            emission,
            domain_n,
            w_vertices,
        }
    }

    /// Whether this is an MPC law.
    pub fn is_mpc(&self) -> bool {
        self.law_n.mpc.is_some()
    }

    /// A state in normalised units.
    pub fn normalise(&self, x: &DVector<f64>) -> DVector<f64> {
        self.sets.units.state(x)
    }

    /// A state in user units.
    pub fn user_state(&self, xn: &DVector<f64>) -> DVector<f64> {
        self.sets.units.inverse().state(xn)
    }

    /// An input in user units.
    pub fn user_input(&self, un: &DVector<f64>) -> DVector<f64> {
        self.sets.units.inverse().input(un)
    }

    /// The in-process implicit law at x (user units) from the working set `warm`.
    pub fn implicit(&self, x: &DVector<f64>, warm: &[usize]) -> Result<QpStep, LawError> {
        let xn = self.normalise(x);
        let tol = &self.problem.tol;
        let (u, active) = match (&self.law_n.mpc, &self.law_n.qp_interpolation) {
            (Some(m), _) => {
                let s = m.control(&xn, warm, tol)?;
                (s.u, s.active)
            }
            (None, Some(q)) => {
                let s = q.control(&xn, warm, tol)?;
                (s.u, s.active)
            }
            (None, None) => unreachable!("checked in compute"),
        };
        Ok(QpStep {
            u: self.user_input(&u),
            active,
        })
    }

    /// The input of status 4 (and of the "clamp" policy outside the domain), user units:
    /// MPC the terminal gain clamped into U; interpolation the last controller alone.
    pub fn simple_input(&self, x: &DVector<f64>) -> DVector<f64> {
        let xn = self.normalise(x);
        let m = &self.emission;
        let un = match &self.law_n.qp_interpolation {
            None => &self.law_n.inner_gain * &xn,
            Some(q) => {
                let k = q.gains.last().unwrap();
                let mut v = k * &xn;
                if *q.saturated.last().unwrap() {
                    for i in 0..v.len() {
                        v[i] = v[i].clamp(m.u_lower[i], m.u_upper[i]);
                    }
                }
                v
            }
        };
        let mut clamped = un.clone();
        crate::into_input_set(
            clamped.as_mut_slice(),
            &m.u_lower,
            &m.u_upper,
            &m.u_rows,
            &m.u_rhs,
        );
        self.user_input(&clamped)
    }

    /// What a state outside the domain gets.
    pub fn outside_input(&self, x: &DVector<f64>) -> DVector<f64> {
        match self.problem.codegen.out_of_domain {
            OutOfDomain::Safe => self.problem.codegen.safe_input.clone(),
            OutOfDomain::Clamp => self.simple_input(x),
        }
    }

    /// Interpolation: the inputs of the controllers alone whose point (r_i = x, λ_i = 1)
    /// is feasible for the QP at x within `tol` (normalised rows of unit norm), user
    /// units: the inputs status 3 may return.
    pub fn feasible_single_controllers(&self, x: &DVector<f64>, tol: f64) -> Vec<DVector<f64>> {
        let Some(q) = &self.law_n.qp_interpolation else {
            return Vec::new();
        };
        let xn = self.normalise(x);
        let n = xn.len();
        let s = q.gains.len();
        let w = &q.s + &q.e * &xn;
        let mut out = Vec::new();
        for c in 0..s {
            let mut z = DVector::zeros(q.h.nrows());
            if c > 0 {
                z.rows_mut((c - 1) * n, n).copy_from(&xn);
                z[(s - 1) * n + c - 1] = 1.0;
            }
            let feasible = (0..q.g.nrows()).all(|i| {
                let norm = q.g.row(i).norm();
                norm == 0.0 || ((q.g.row(i) * &z)[0] - w[i]) / norm <= tol
            });
            if feasible {
                let mut u = &q.gains[c] * &xn;
                if q.saturated[c] {
                    let m = &self.emission;
                    for i in 0..u.len() {
                        u[i] = u[i].clamp(m.u_lower[i], m.u_upper[i]);
                    }
                }
                out.push(self.user_input(&u));
            }
        }
        out
    }

    /// Why u at x (user units) is not admissible: u outside U, or (interpolation) a
    /// successor for some model vertex and vertex of W outside the domain beyond `slack`
    /// (normalised). `None` when admissible.
    pub fn inadmissible(&self, x: &DVector<f64>, u: &DVector<f64>, slack: f64) -> Option<String> {
        let sys = &self.problem.system;
        let u_excess = sys.u().max_violation(u);
        if u_excess > 1e-9 {
            return Some(format!("u = {u} leaves U by {u_excess:e}"));
        }
        if self.is_mpc() {
            return None;
        }
        let zero = [DVector::zeros(self.problem.nw().max(1))];
        let ws: &[DVector<f64>] = if self.w_vertices.is_empty() {
            &zero
        } else {
            &self.w_vertices
        };
        for (j, v) in sys.model().vertices().iter().enumerate() {
            for w in ws {
                let mut next = &v.a * x + &v.b * u;
                if let Some(d) = sys.model().disturbance() {
                    next += d.d() * w;
                }
                let by = self.domain_n.max_violation(&self.normalise(&next));
                if by > slack {
                    return Some(format!(
                        "the successor {next} (model vertex {j}, w = {w}) leaves the domain by {by:e}"
                    ));
                }
            }
        }
        None
    }

    /// `count` states of the domain where the in-process QP is feasible (user units),
    /// along random rays at a uniform fraction of the distance to the boundary.
    pub fn random_states(&self, count: usize, seed: u64) -> Vec<DVector<f64>> {
        let mut out = Vec::with_capacity(count);
        let mut round = 0;
        while out.len() < count {
            for xn in ray_samples(&self.domain_n, count, seed.wrapping_add(round)) {
                let x = self.user_state(&xn);
                if out.len() < count && self.implicit(&x, &[]).is_ok() {
                    out.push(x);
                }
            }
            round += 1;
            assert!(round < 100, "too few feasible states in the domain");
        }
        out
    }

    /// States on random rays at `fraction` of the distance to the boundary (user units).
    pub fn ray_states(&self, count: usize, seed: u64, fraction: f64) -> Vec<DVector<f64>> {
        super::implicit::ray_states(&self.domain_n, count, seed, fraction)
            .iter()
            .map(|x| self.user_state(x))
            .collect()
    }

    /// Finite states outside the domain: twice the distance to the boundary along
    /// random rays, and huge ones.
    pub fn outside_states(&self, seed: u64) -> Vec<DVector<f64>> {
        let mut out = self.ray_states(100, seed, 2.0);
        out.extend(self.ray_states(20, seed + 2, 1e200));
        out
    }

    /// States with a NaN or an infinity.
    pub fn non_finite_states(&self) -> Vec<Vec<f64>> {
        super::implicit::non_finite_states(self.problem.nx())
    }
}
