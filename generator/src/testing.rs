//! Shared helpers of the tests and benchmarks: deterministic random problems, and
//! constrained systems built from raw matrices.
//!
//! A tiny SplitMix64 generator keeps random instances identical across machines and
//! dependency upgrades, so a benchmark or a failing seed means the same thing everywhere.

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};

use crate::geometry::Polytope;
use crate::model::{BoxBounds, ConstrainedSystem, Disturbance, PolytopicModel};

/// SplitMix64 (Steele, Lea, Flood 2014): 64-bit state, passes BigCrush, trivially seedable.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// Standard normal by Box–Muller.
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A point uniform on the unit sphere in R^n.
    pub fn unit_vector(&mut self, n: usize) -> DVector<f64> {
        loop {
            let v = DVector::from_fn(n, |_, _| self.normal());
            let norm = v.norm();
            if norm > 1e-12 {
                return v / norm;
            }
        }
    }
}

/// `m` random half-spaces `a·x <= b` with `a` uniform on the sphere and `b` in [0.5, 1.5]:
/// a bounded polytope containing the unit-radius-0.5 ball when `m` is large enough to
/// surround the origin (about 4n rows or more), with many redundant rows.
pub fn random_halfspaces(rng: &mut SplitMix64, n: usize, m: usize) -> (DMatrix<f64>, DVector<f64>) {
    let mut a = DMatrix::zeros(m, n);
    let mut b = DVector::zeros(m);
    for i in 0..m {
        let ai = rng.unit_vector(n);
        a.set_row(i, &ai.transpose());
        b[i] = rng.range(0.5, 1.5);
    }
    (a, b)
}

/// `k` random points uniform in the cube [-1, 1]^n.
pub fn random_points(rng: &mut SplitMix64, n: usize, k: usize) -> Vec<DVector<f64>> {
    (0..k)
        .map(|_| DVector::from_fn(n, |_, _| rng.range(-1.0, 1.0)))
        .collect()
}

/// The constrained system with model vertices `pairs` (A_j, B_j), state set `x`, input
/// set `u` and the disturbance `D w, w ∈ W` given as `(D, W)`. Panics on inconsistent
/// data (a broken test).
pub fn system(
    pairs: &[(DMatrix<f64>, DMatrix<f64>)],
    x: &Polytope,
    u: &Polytope,
    disturbance: Option<(DMatrix<f64>, Polytope)>,
) -> ConstrainedSystem {
    ConstrainedSystem::try_new(model(pairs, disturbance), x.clone(), u.clone(), None)
        .expect("a consistent test system")
}

/// [`system`] with U the box `lower <= u <= upper` (saturation bounds).
pub fn system_with_box(
    pairs: &[(DMatrix<f64>, DMatrix<f64>)],
    x: &Polytope,
    lower: &[f64],
    upper: &[f64],
    disturbance: Option<(DMatrix<f64>, Polytope)>,
) -> ConstrainedSystem {
    let u = Polytope::from_box(lower, upper).expect("a test box");
    let bounds = BoxBounds {
        lower: DVector::from_column_slice(lower),
        upper: DVector::from_column_slice(upper),
    };
    ConstrainedSystem::try_new(model(pairs, disturbance), x.clone(), u, Some(bounds))
        .expect("a consistent test system")
}

/// The polytopic model with vertices `pairs` and the disturbance `(D, W)`.
pub fn model(
    pairs: &[(DMatrix<f64>, DMatrix<f64>)],
    disturbance: Option<(DMatrix<f64>, Polytope)>,
) -> PolytopicModel {
    let m = PolytopicModel::from_pairs(pairs).expect("a consistent test model");
    match disturbance {
        Some((d, w)) => m
            .with_disturbance(Disturbance::try_new(d, w).expect("a test disturbance"))
            .expect("a consistent test disturbance"),
        None => m,
    }
}

/// The shipped example `name` (`examples/<name>`), from any crate of the workspace.
pub fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

/// Every shipped example, sorted, so a new example is tested the day it is added.
pub fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(example(""))
        .expect("the examples folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

/// Every stage of one law.toml, run in order (what `icgen --target` does): the problem,
/// its sets, its law and, for an explicit law, the point-location tree.
pub struct Pipeline {
    /// The file.
    pub path: PathBuf,
    /// Its bytes (hashed into the banner of emitted code).
    pub source: Vec<u8>,
    /// The validated problem.
    pub problem: crate::Problem,
    /// The sets stage.
    pub sets: crate::sets::ProblemSets,
    /// The law stage.
    pub law: crate::control::ProblemLaw,
    /// The tree stage, for explicit laws.
    pub tree: Option<crate::bst::Tree>,
}

impl Pipeline {
    /// Runs the stages on `path`; panics naming the file and the stage on a failure.
    pub fn run(path: &std::path::Path) -> Pipeline {
        let name = path.display();
        let source = std::fs::read(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let problem = crate::spec::load_problem(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        Self::from_problem(path, source, problem)
    }

    /// Runs the stages after the spec on `problem`.
    pub fn from_problem(
        path: &std::path::Path,
        source: Vec<u8>,
        problem: crate::Problem,
    ) -> Pipeline {
        let name = path.display();
        let sets = crate::sets::ProblemSets::compute(&problem, &crate::sets::Silent)
            .unwrap_or_else(|e| panic!("{name}: sets: {e}"));
        let law = crate::control::ProblemLaw::compute(&problem, &sets)
            .unwrap_or_else(|e| panic!("{name}: law: {e}"));
        let tree = law.explicit.as_ref().map(|l| {
            crate::bst::Tree::build(l, &problem.tol).unwrap_or_else(|e| panic!("{name}: tree: {e}"))
        });
        Pipeline {
            path: path.to_path_buf(),
            source,
            problem,
            sets,
            law,
            tree,
        }
    }

    /// The emitted code for `target` (the law must be explicit).
    pub fn generate(
        &self,
        target: crate::codegen::Target,
        allow_uncertified: bool,
    ) -> Result<crate::codegen::Generated, crate::codegen::CodegenError> {
        let tree = self.tree.as_ref().expect("an explicit law has a tree");
        crate::codegen::generate(
            &self.problem,
            &self.source,
            &self.law,
            tree,
            target,
            allow_uncertified,
        )
    }
}

/// The law.toml of a random plant with a saturated outer controller and an implicit law:
/// `n` states, `m` inputs, A with spectral radius in [1, 1.15) (open-loop unstable), B
/// uniform in [-1, 1], X the box |x_i| <= 5, U the box |u_i| <= 1, the inner gain the
/// LQR gain of Q = I, R = 0.1 I, the outer gain that of Q = I, R = 10 I (printed with
/// 6 digits), Procedure 2.4 capped at `outer_iterations`. `None` when the LQR gains do not
/// exist. The same seed gives the same text on every machine.
pub fn random_saturated_law(
    name: &str,
    seed: u64,
    n: usize,
    m: usize,
    outer_iterations: usize,
) -> Option<String> {
    let tol = crate::Tol::default();
    let mut rng = SplitMix64::new(seed);
    let a0 = DMatrix::from_fn(n, n, |_, _| rng.range(-1.0, 1.0));
    let r0 = crate::model::spectral_radius(&a0);
    let a = a0 * (rng.range(1.0, 1.15) / r0.max(1e-3));
    let b = DMatrix::from_fn(n, m, |_, _| rng.range(-1.0, 1.0));
    // Printed to 6 digits: the plant is what the file says.
    let round = |v: f64| (v * 1e6).round() / 1e6;
    let a = a.map(round);
    let b = b.map(round);
    let q = DMatrix::identity(n, n);
    let k_s = crate::model::lqr(&a, &b, &q, &(DMatrix::identity(m, m) * 10.0), &tol)
        .ok()?
        .k
        .map(round);
    let matrix = |x: &DMatrix<f64>| {
        let rows: Vec<String> = (0..x.nrows())
            .map(|i| {
                let r: Vec<String> = x.row(i).iter().map(|v| format!("{v:?}")).collect();
                format!("[{}]", r.join(", "))
            })
            .collect();
        format!("[{}]", rows.join(", "))
    };
    let ones = |v: f64, k: usize| format!("[{}]", vec![format!("{v:?}"); k].join(", "));
    let identity = |k: usize, v: f64| matrix(&(DMatrix::identity(k, k) * v));
    Some(format!(
        "# A random plant (icgen::testing::random_saturated_law, seed {seed}).\n\
         name = \"{name}\"\n\n[plant]\nA = {}\nB = {}\n\n[constraints]\n\
         x = {{ lower = {}, upper = {} }}\nu = {{ lower = {}, upper = {} }}\n\n\
         [inner]\nlqr = {{ Q = {}, R = {} }}\n\n[outer]\nkind = \"saturated\"\ngain = {}\n\
         max_iterations = {outer_iterations}\n\n[law]\nkind = \"interpolating-lp\"\nexplicit = false\n",
        matrix(&a),
        matrix(&b),
        ones(-5.0, n),
        ones(5.0, n),
        ones(-1.0, m),
        ones(1.0, m),
        identity(n, 1.0),
        identity(m, 0.1),
        matrix(&k_s),
    ))
}
