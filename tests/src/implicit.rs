//! The in-process reference of one implicit (LP) law (an interpolating LP law, or the
//! implicit vertex control law) and the states the suite evaluates.
//!
//! The sets of a law are computed once per test binary (the truck's take some 15 s) and
//! kept for the binary's lifetime.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use icgen::codegen::LpEmission;
use icgen::control::{
    implicit_interpolating_control, ray_reach, ray_samples, InterpolatingStep, InterpolationLp,
    OuterLaw, ProblemLaw, VertexControl, VertexControlLp,
};
use icgen::model::Rescale;
use icgen::opt::embedded_lp::KernelOutcome;
use icgen::opt::vertex_lp::VertexOutcome;
use icgen::sets::ProblemSets;
use icgen::spec::OutOfDomain;
use icgen::testing::{Pipeline, SplitMix64};
use icgen::{Polytope, Problem};
use nalgebra::DVector;

/// Everything the generator computed for one implicit law, in process.
pub struct LpReference {
    pub problem: Problem,
    pub sets: ProblemSets,
    pub law: ProblemLaw,
    /// The law.toml bytes.
    pub source: Vec<u8>,
    /// The law and Ω_max in the units the sets were computed in, where the LPs run (as
    /// `icgen simulate` runs them).
    pub law_n: ProblemLaw,
    pub omega_max_n: Polytope,
    /// The emission model of the C code (its tables, slack and box).
    pub emission: LpEmission,
    /// LP (4.10) in the kernels' form, the same tables as emitted.
    pub lp: InterpolationLp,
    /// With a vertex outer controller: its LP (3.46) in the kernels' form, the same
    /// tables as emitted.
    pub vertex: Option<VertexControlLp>,
    /// The outer set (the domain) in user units and in normalised ones.
    pub domain: Polytope,
    pub domain_n: Polytope,
    /// Vertices of W (empty without a disturbance).
    pub w_vertices: Vec<DVector<f64>>,
}

impl LpReference {
    /// The reference of the law in `toml`, computed on the first call in this process.
    pub fn get(toml: &'static str) -> &'static LpReference {
        static CACHE: Cache<LpReference> = Cache::new();
        CACHE.get(toml, || LpReference::compute(toml))
    }

    fn compute(toml: &str) -> LpReference {
        let run = Pipeline::run(Path::new(toml));
        let units = &run.sets.units;
        let law_n = run.law.rescale(units);
        let omega_max_n = units.state_set(&run.sets.omega_max.set);
        let (domain_n, vertex) = match &law_n.outer {
            Some(OuterLaw::Saturated { set, .. }) => (set.clone(), None),
            Some(OuterLaw::Vertex(vc)) => (
                vc.set.clone(),
                Some(VertexControlLp::try_new(vc, &run.problem.tol).unwrap()),
            ),
            None => panic!("{toml}: an implicit LP law without an outer controller"),
        };
        let lp = InterpolationLp::try_new(&domain_n, &omega_max_n, &run.problem.tol).unwrap();
        let emission =
            LpEmission::new(&run.problem, &run.source, &run.law, &run.sets, "c").unwrap();
        let domain = run.law.domain(&run.problem).clone();
        let w_vertices = run
            .problem
            .system
            .model()
            .disturbance()
            .map(|d| d.w().vertices(&run.problem.tol).unwrap())
            .unwrap_or_default();
        LpReference {
            problem: run.problem,
            sets: run.sets,
            law: run.law,
            source: run.source,
            law_n,
            omega_max_n,
            emission,
            lp,
            vertex,
            domain,
            domain_n,
            w_vertices,
        }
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

    /// The in-process implicit law at x (user units), LP (4.10) solved in normalised
    /// units as `icgen simulate` does: c*, the split (normalised) and u (user units).
    pub fn implicit(&self, x: &DVector<f64>) -> InterpolatingStep {
        let xn = self.normalise(x);
        let mut s = implicit_interpolating_control(
            self.law_n.outer.as_ref().unwrap(),
            &self.omega_max_n,
            &self.law_n.inner_gain,
            &xn,
            &self.problem.tol,
        )
        .unwrap_or_else(|e| panic!("the in-process LP at {x}: {e}"));
        s.u = self.user_input(&s.u);
        s
    }

    /// The generator's in-process version of the kernels' simplex at x (user units)
    /// from `warm` (the cold basis when it is not a valid start); `None` in Ω_max.
    pub fn replica(&self, x: &DVector<f64>, warm: Option<&[usize]>) -> Option<KernelOutcome> {
        self.lp.kernel_solve(self.normalise(x).as_slice(), warm)
    }

    /// The kernels' safety net on the normalised input `u`: into the box U, a polytopic
    /// U's bounding box and then its rows (the emission model's tables).
    fn input_safety_net(&self, u: &mut DVector<f64>) {
        let m = &self.emission;
        crate::into_input_set(
            u.as_mut_slice(),
            &m.u_lower,
            &m.u_upper,
            &m.u_rows,
            &m.u_rhs,
        );
    }

    /// The generator's in-process version of vertex control's kernel at r (normalised)
    /// from `warm` (the cold basis when `None` or not a valid start).
    pub fn vertex_replica(&self, r: &[f64], warm: Option<&[usize]>) -> VertexOutcome {
        self.vertex
            .as_ref()
            .expect("a vertex outer controller")
            .solve(r, warm)
    }

    /// The outer controller's part for the LP point z = (r', c) (normalised), before the
    /// box: clamp(K_s r', c lower, c upper), or vertex control at r' from `vertex_warm`
    /// (`None` when its LP fails).
    fn outer_part(&self, z: &[f64], vertex_warm: Option<&[usize]>) -> Option<DVector<f64>> {
        let n = self.problem.nx();
        let r = &z[..n];
        let c = z[n].clamp(0.0, 1.0);
        match &self.law_n.outer {
            Some(OuterLaw::Saturated {
                gain, lower, upper, ..
            }) => {
                let mut u = gain * DVector::from_column_slice(r);
                for i in 0..u.len() {
                    u[i] = u[i].clamp(c * lower[i], c * upper[i]);
                }
                Some(u)
            }
            _ => match self.vertex_replica(r, vertex_warm) {
                VertexOutcome::Optimal { u, .. } => Some(DVector::from_vec(u)),
                _ => None,
            },
        }
    }

    /// The kernels' input at x (user units) for the LP point z = (r', c) (normalised):
    /// the outer part + K (x~ - r'), clamped into U, in user units; vertex control's LP
    /// from `vertex_warm`. `None` when that LP fails (the kernels fall back then).
    pub fn input_at(
        &self,
        x: &DVector<f64>,
        z: &[f64],
        vertex_warm: Option<&[usize]>,
    ) -> Option<DVector<f64>> {
        let k = &self.law_n.inner_gain;
        let n = self.problem.nx();
        let xn = self.normalise(x);
        let r = DVector::from_column_slice(&z[..n]);
        let c = z[n].clamp(0.0, 1.0);
        let outer = if c > self.problem.tol.feasibility() {
            self.outer_part(z, vertex_warm)?
        } else {
            DVector::zeros(k.nrows())
        };
        let mut u = DVector::zeros(k.nrows());
        for i in 0..u.len() {
            u[i] = outer[i] + (k.row(i) * (&xn - &r))[0];
        }
        self.input_safety_net(&mut u);
        Some(self.user_input(&u))
    }

    /// The outer controller alone at x (user units), clamped into U, in user units:
    /// sat(K_s x), or vertex control from `vertex_warm` (the safe input when its LP
    /// fails, as the kernels do).
    pub fn outer_alone(&self, x: &DVector<f64>, vertex_warm: Option<&[usize]>) -> DVector<f64> {
        let xn = self.normalise(x);
        let mut u = match &self.law_n.outer {
            Some(OuterLaw::Saturated { gain, .. }) => gain * &xn,
            _ => match self.vertex_replica(xn.as_slice(), vertex_warm) {
                VertexOutcome::Optimal { u, .. } => DVector::from_vec(u),
                _ => return self.problem.codegen.safe_input.clone(),
            },
        };
        self.input_safety_net(&mut u);
        self.user_input(&u)
    }

    /// What a state outside the domain gets (vertex control from its cold basis, as the
    /// kernels leave the workspace alone there).
    pub fn outside_input(&self, x: &DVector<f64>) -> DVector<f64> {
        match self.problem.codegen.out_of_domain {
            OutOfDomain::Safe => self.problem.codegen.safe_input.clone(),
            OutOfDomain::Clamp => self.outer_alone(x, None),
        }
    }

    /// Whether x (user units) passes the kernels' domain test (the box and every outer
    /// row with its slack, in normalised units), evaluated in f64 as they do.
    pub fn in_domain(&self, x: &DVector<f64>) -> bool {
        let m = &self.emission;
        let xn = self.normalise(x);
        let n = xn.len();
        (0..n).all(|j| xn[j] >= m.box_lower[j] && xn[j] <= m.box_upper[j])
            && m.lp_a[m.n_param..m.n_param + m.n_domain]
                .iter()
                .zip(&m.domain_slack)
                .all(|(a, slack)| {
                    let mut s = 0.0;
                    for j in 0..n {
                        s += a[j] * xn[j];
                    }
                    s + a[n] <= *slack
                })
    }

    /// Why u at x (user units) is not admissible: u outside U, or a successor (any model
    /// vertex, any vertex of W) outside the domain beyond `slack` (user units, relative
    /// to each row's right-hand side scale of 1). `None` when admissible.
    pub fn inadmissible(&self, x: &DVector<f64>, u: &DVector<f64>, slack: f64) -> Option<String> {
        let sys = &self.problem.system;
        let u_excess = sys.u().max_violation(u);
        if u_excess > 1e-9 {
            return Some(format!("u = {u} leaves U by {u_excess:e}"));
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

    /// `count` states of the domain (user units), along random rays of the normalised
    /// outer set at a uniform fraction of the distance to its boundary.
    pub fn random_states(&self, count: usize, seed: u64) -> Vec<DVector<f64>> {
        ray_samples(&self.domain_n, count, seed)
            .iter()
            .map(|x| self.user_state(x))
            .collect()
    }

    /// States on random rays at `fraction` of the distance to the boundary (user units).
    pub fn ray_states(&self, count: usize, seed: u64, fraction: f64) -> Vec<DVector<f64>> {
        ray_states(&self.domain_n, count, seed, fraction)
            .iter()
            .map(|x| self.user_state(x))
            .collect()
    }

    /// Finite states outside the domain: just (1e-4 of the distance) and far beyond the
    /// boundary along random rays, and huge ones.
    pub fn outside_states(&self, seed: u64) -> Vec<DVector<f64>> {
        let mut out = self.ray_states(200, seed, 1.0 + 1e-4);
        out.extend(self.ray_states(100, seed + 1, 2.0));
        out.extend(self.ray_states(20, seed + 2, 1e200));
        out
    }

    /// States with a NaN or an infinity.
    pub fn non_finite_states(&self) -> Vec<Vec<f64>> {
        non_finite_states(self.problem.nx())
    }
}

/// States on random rays of `domain` at `fraction` of the distance to its boundary (in
/// the domain's units).
pub fn ray_states(domain: &Polytope, count: usize, seed: u64, fraction: f64) -> Vec<DVector<f64>> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .filter_map(|_| {
            let d = rng.unit_vector(domain.dim());
            ray_reach(domain, &d).map(|rho| d * (rho * fraction))
        })
        .collect()
}

/// States of dimension `nx` with a NaN or an infinity.
pub fn non_finite_states(nx: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    for i in 0..nx {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut x = vec![0.0; nx];
            x[i] = bad;
            out.push(x);
        }
    }
    out.push(vec![f64::NAN; nx]);
    out
}

/// References computed once per test binary, by law.toml path, kept for its lifetime.
pub struct Cache<T: 'static>(OnceLock<Mutex<HashMap<&'static str, &'static T>>>);

impl<T: 'static> Cache<T> {
    pub const fn new() -> Self {
        Cache(OnceLock::new())
    }

    /// The value for `key`, computed by `compute` on the first call; the lock is held
    /// while computing, so a second test asking for the same law waits for it.
    pub fn get(&self, key: &'static str, compute: impl FnOnce() -> T) -> &'static T {
        let mut map = self
            .0
            .get_or_init(|| Mutex::new(HashMap::new()))
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if let Some(r) = map.get(key) {
            return r;
        }
        let r: &'static T = Box::leak(Box::new(compute()));
        map.insert(key, r);
        r
    }
}

impl<T: 'static> Default for Cache<T> {
    fn default() -> Self {
        Cache::new()
    }
}

/// A random point of the convex hull of `points`.
pub fn convex_combination(points: &[DVector<f64>], rng: &mut SplitMix64) -> DVector<f64> {
    let w: Vec<f64> = points.iter().map(|_| rng.range(0.0, 1.0)).collect();
    let total: f64 = w.iter().sum();
    points
        .iter()
        .zip(&w)
        .fold(DVector::zeros(points[0].len()), |s, (p, wi)| {
            s + p * (wi / total)
        })
}

/// The states a suite draws from a law's domain (user units).
pub trait DomainStates {
    /// `count` states of the domain along random rays.
    fn random_states(&self, count: usize, seed: u64) -> Vec<DVector<f64>>;
    /// States on random rays at `fraction` of the distance to the boundary.
    fn ray_states(&self, count: usize, seed: u64, fraction: f64) -> Vec<DVector<f64>>;
    /// Finite states outside the domain.
    fn outside_states(&self, seed: u64) -> Vec<DVector<f64>>;
    /// States with a NaN or an infinity.
    fn non_finite_states(&self) -> Vec<Vec<f64>>;
}

impl DomainStates for LpReference {
    fn random_states(&self, count: usize, seed: u64) -> Vec<DVector<f64>> {
        LpReference::random_states(self, count, seed)
    }
    fn ray_states(&self, count: usize, seed: u64, fraction: f64) -> Vec<DVector<f64>> {
        LpReference::ray_states(self, count, seed, fraction)
    }
    fn outside_states(&self, seed: u64) -> Vec<DVector<f64>> {
        LpReference::outside_states(self, seed)
    }
    fn non_finite_states(&self) -> Vec<Vec<f64>> {
        LpReference::non_finite_states(self)
    }
}

/// Everything the generator computed for one implicit vertex control law
/// (`law.kind = "vertex"`), in process.
pub struct VertexReference {
    pub problem: Problem,
    pub sets: ProblemSets,
    /// The law in the units the sets were computed in.
    pub law_n: ProblemLaw,
    /// Vertex control over C_N (normalised), as `icgen simulate` evaluates it (its cones).
    pub vc_n: VertexControl,
    /// The emission model of the C code (its tables, slack and box).
    pub emission: LpEmission,
    /// (3.46) in the kernels' form, the same tables as emitted.
    pub vertex: VertexControlLp,
    /// C_N in normalised units.
    pub domain_n: Polytope,
    /// Vertices of W (empty without a disturbance).
    pub w_vertices: Vec<DVector<f64>>,
}

impl VertexReference {
    /// The reference of the law in `toml`, computed on the first call in this process.
    pub fn get(toml: &'static str) -> &'static VertexReference {
        static CACHE: Cache<VertexReference> = Cache::new();
        CACHE.get(toml, || VertexReference::compute(toml))
    }

    fn compute(toml: &str) -> VertexReference {
        let run = Pipeline::run(Path::new(toml));
        let units = &run.sets.units;
        let law_n = run.law.rescale(units);
        let Some(OuterLaw::Vertex(vc_n)) = law_n.outer.clone() else {
            panic!("{toml}: a vertex law without vertex control");
        };
        let vertex = VertexControlLp::try_new(&vc_n, &run.problem.tol).unwrap();
        let emission =
            LpEmission::new(&run.problem, &run.source, &run.law, &run.sets, "c").unwrap();
        assert!(emission.vertex_law, "{toml}: not emitted as a vertex law");
        let w_vertices = run
            .problem
            .system
            .model()
            .disturbance()
            .map(|d| d.w().vertices(&run.problem.tol).unwrap())
            .unwrap_or_default();
        VertexReference {
            domain_n: vc_n.set.clone(),
            problem: run.problem,
            sets: run.sets,
            law_n,
            vc_n,
            emission,
            vertex,
            w_vertices,
        }
    }

    /// A state in normalised units.
    pub fn normalise(&self, x: &DVector<f64>) -> DVector<f64> {
        self.sets.units.state(x)
    }

    /// The in-process law at x (user units) as `icgen simulate` evaluates it (vertex
    /// control on the cone of the triangulation containing x), in user units.
    pub fn in_process(&self, x: &DVector<f64>) -> DVector<f64> {
        let u = self
            .vc_n
            .eval(&self.normalise(x), &self.problem.tol)
            .unwrap_or_else(|| panic!("the in-process vertex law at {x}: no cone"));
        self.sets.units.inverse().input(&u)
    }

    /// The generator's in-process version of the kernels' method at x (user units), from
    /// `warm` (the cold basis when `None`), with the cold retry after a failed warm run.
    pub fn replica(&self, x: &DVector<f64>, warm: Option<&[usize]>) -> VertexOutcome {
        self.vertex.solve_law(self.normalise(x).as_slice(), warm)
    }

    /// The kernels' input for the normalised input `un`: clamped into the box U (a
    /// polytopic U: its bounding box), in user units; `None` where a row of a polytopic
    /// U fails by more than the kernels' tolerance (they fall back then).
    pub fn kernel_input(&self, un: &[f64]) -> Option<DVector<f64>> {
        let m = &self.emission;
        let u: Vec<f64> = un
            .iter()
            .enumerate()
            .map(|(i, v)| v.clamp(m.u_lower[i], m.u_upper[i]))
            .collect();
        for (row, rhs) in m.u_rows.iter().zip(&m.u_rhs) {
            let mut s = 0.0;
            for (a, v) in row.iter().zip(&u) {
                s += a * v;
            }
            if s - rhs > m.tol_input {
                return None;
            }
        }
        Some(self.sets.units.inverse().input(&DVector::from_vec(u)))
    }

    /// What a state outside the domain gets (vertex control from the cold basis, or the
    /// safe input).
    pub fn outside_input(&self, x: &DVector<f64>) -> DVector<f64> {
        match self.problem.codegen.out_of_domain {
            OutOfDomain::Safe => self.problem.codegen.safe_input.clone(),
            OutOfDomain::Clamp => match self.vertex.solve(self.normalise(x).as_slice(), None) {
                VertexOutcome::Optimal { u, .. } => self
                    .kernel_input(&u)
                    .unwrap_or_else(|| self.problem.codegen.safe_input.clone()),
                _ => self.problem.codegen.safe_input.clone(),
            },
        }
    }

    /// Whether x (user units) passes the kernels' domain test, evaluated in f64 as they
    /// do.
    pub fn in_domain(&self, x: &DVector<f64>) -> bool {
        let m = &self.emission;
        let xn = self.normalise(x);
        let n = xn.len();
        (0..n).all(|j| xn[j] >= m.box_lower[j] && xn[j] <= m.box_upper[j])
            && m.domain_rows.iter().zip(&m.domain_slack).all(|(a, slack)| {
                let mut s = 0.0;
                for j in 0..n {
                    s += a[j] * xn[j];
                }
                s + a[n] <= *slack
            })
    }

    /// Why u at x (user units) is not admissible: u outside U, or a successor (any model
    /// vertex, any vertex of W) outside C_N beyond `slack` (normalised). `None` when
    /// admissible.
    pub fn inadmissible(&self, x: &DVector<f64>, u: &DVector<f64>, slack: f64) -> Option<String> {
        let sys = &self.problem.system;
        let u_excess = sys.u().max_violation(u);
        if u_excess > 1e-9 {
            return Some(format!("u = {u} leaves U by {u_excess:e}"));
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
                        "the successor {next} (model vertex {j}, w = {w}) leaves C_N by {by:e}"
                    ));
                }
            }
        }
        None
    }
}

impl DomainStates for VertexReference {
    fn random_states(&self, count: usize, seed: u64) -> Vec<DVector<f64>> {
        let back = self.sets.units.inverse();
        ray_samples(&self.domain_n, count, seed)
            .iter()
            .map(|x| back.state(x))
            .collect()
    }
    fn ray_states(&self, count: usize, seed: u64, fraction: f64) -> Vec<DVector<f64>> {
        let back = self.sets.units.inverse();
        ray_states(&self.domain_n, count, seed, fraction)
            .iter()
            .map(|x| back.state(x))
            .collect()
    }
    fn outside_states(&self, seed: u64) -> Vec<DVector<f64>> {
        let mut out = self.ray_states(200, seed, 1.0 + 1e-4);
        out.extend(self.ray_states(100, seed + 1, 2.0));
        out.extend(self.ray_states(20, seed + 2, 1e200));
        out
    }
    fn non_finite_states(&self) -> Vec<Vec<f64>> {
        non_finite_states(self.problem.nx())
    }
}
