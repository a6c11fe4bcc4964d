//! The in-process reference of one law and the states the suite evaluates.

use std::path::Path;

use icgen::bst::Tree;
use icgen::codegen::InputSet;
use icgen::control::{
    implicit_interpolating_control, implicit_two_level_control, OuterLaw, ProblemLaw,
};
use icgen::pwa::PwaLaw;
use icgen::sets::ProblemSets;
use icgen::spec::{LawKind, OutOfDomain};
use icgen::testing::{Pipeline, SplitMix64};
use icgen::{Polytope, Problem};
use nalgebra::DVector;

/// Random states in the domain per law; with the vertices, facet points, outside points
/// and non-finite states every law is evaluated at well over 10,000 states.
pub const RANDOM_STATES: usize = 10_000;

/// Everything the generator computed for one law, in process.
pub struct Reference {
    pub problem: Problem,
    pub sets: ProblemSets,
    pub law: ProblemLaw,
    pub tree: Tree,
    /// The law.toml bytes.
    pub source: Vec<u8>,
}

/// What the emitted code must return at one state.
#[derive(Clone, Debug)]
pub struct Expected {
    pub status: i32,
    pub u: DVector<f64>,
    pub c: Option<f64>,
}

impl Reference {
    pub fn compute(toml: &str) -> Reference {
        let run = Pipeline::run(Path::new(toml));
        Reference {
            problem: run.problem,
            sets: run.sets,
            law: run.law,
            tree: run.tree.expect("an emitted law is explicit"),
            source: run.source,
        }
    }

    /// The law as emitted (with c* as a last row when emitted with the coefficient).
    pub fn emitted(&self) -> &PwaLaw {
        self.law
            .explicit
            .as_ref()
            .expect("an emitted law is explicit")
    }

    pub fn domain(&self) -> &Polytope {
        &self.emitted().domain
    }

    /// Brings the inputs part of `u` into U the way the kernels do (their specification,
    /// which `tests/kernel.rs` checks both kernels against).
    pub fn into_input_set(&self, u: &DVector<f64>) -> DVector<f64> {
        DVector::from_vec(InputSet::of(&self.problem.system).bring_into(u.as_slice()))
    }

    fn split(&self, out: DVector<f64>, inside: bool) -> Expected {
        let nu = self.problem.nu();
        let u = self.into_input_set(&out.rows(0, nu).into_owned());
        let c = self.emitted().coefficient_row.then(|| {
            let c_max = self.law.kind.coefficient_max();
            if inside {
                out[nu].clamp(0.0, c_max)
            } else {
                c_max
            }
        });
        Expected {
            status: if inside { 0 } else { 1 },
            u,
            c,
        }
    }

    /// The expected output at a state in the domain: every region containing it gives
    /// one acceptable answer (a state on a shared facet may take either neighbour).
    pub fn expected_inside(&self, x: &DVector<f64>) -> Vec<Expected> {
        let e = self.emitted();
        let tol = &self.problem.tol;
        e.regions
            .iter()
            .filter(|r| r.set.contains_point(x, tol))
            .map(|r| self.split(e.laws[r.law].eval(x), true))
            .collect()
    }

    /// The expected output at a finite state outside the domain.
    pub fn expected_outside(&self, x: &DVector<f64>) -> Expected {
        let p = &self.problem;
        if p.codegen.out_of_domain == OutOfDomain::Safe {
            return Expected {
                status: 1,
                ..self.safe()
            };
        }
        let law = self.tree.eval(x.as_slice());
        self.split(self.emitted().laws[law].eval(x), false)
    }

    /// The expected output at a state with a NaN or an infinity.
    pub fn safe(&self) -> Expected {
        Expected {
            status: 2,
            u: self.problem.codegen.safe_input.clone(),
            c: self
                .emitted()
                .coefficient_row
                .then_some(self.law.kind.coefficient_max()),
        }
    }

    /// The implicit law at `x` (u and c*), or `None` for kinds without one here.
    pub fn implicit(&self, x: &DVector<f64>) -> Option<(DVector<f64>, Option<f64>)> {
        let t = &self.problem.tol;
        let omega = &self.sets.omega_max.set;
        let k = &self.sets.inner_gain;
        if let Some(qi) = &self.law.qp_interpolation {
            return Some((qi.control(x, &[], t).unwrap().u, None));
        }
        match (&self.law.kind, self.law.outer.as_ref()) {
            (LawKind::Mpc { .. }, _) => {
                let mpc = self.law.mpc.as_ref().unwrap();
                Some((mpc.control(x, &[], t).unwrap().u, None))
            }
            (LawKind::InterpolatingLp, Some(outer)) => {
                let s = implicit_interpolating_control(outer, omega, k, x, t).unwrap();
                Some((s.u, Some(s.c)))
            }
            (LawKind::InterpolatingTwoLevel { .. }, Some(OuterLaw::Vertex(vc))) => {
                let vc_s = self.law.intermediate.as_ref().unwrap();
                let s = implicit_two_level_control(vc, vc_s, omega, k, x, t).unwrap();
                Some((s.u, Some(s.c)))
            }
            (LawKind::Vertex, Some(OuterLaw::Vertex(vc))) => Some((vc.eval(x, t).unwrap(), None)),
            _ => None,
        }
    }
}

/// The states one law is evaluated at.
pub struct States {
    /// Uniformly random in the domain (rejection sampling in its bounding box).
    pub random: Vec<DVector<f64>>,
    /// Every vertex of every region.
    pub vertices: Vec<DVector<f64>>,
    /// Points on region facets: the centroid of each facet's vertices and a random
    /// point of it. Inside the domain they lie on a facet shared by two regions.
    pub facets: Vec<DVector<f64>>,
    /// Just outside the domain (beyond the kernel's slack) and far outside.
    pub outside: Vec<DVector<f64>>,
    /// With a NaN or an infinity.
    pub non_finite: Vec<Vec<f64>>,
}

impl States {
    pub fn new(r: &Reference, seed: u64) -> States {
        let tol = &r.problem.tol;
        let domain = r.domain();
        let nx = r.problem.nx();
        let dv = domain.vertices(tol).unwrap();
        let lo: Vec<f64> = (0..nx)
            .map(|i| dv.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min))
            .collect();
        let hi: Vec<f64> = (0..nx)
            .map(|i| dv.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max))
            .collect();
        let mut rng = SplitMix64::new(seed);
        let mut random = Vec::with_capacity(RANDOM_STATES);
        while random.len() < RANDOM_STATES {
            let x = DVector::from_fn(nx, |i, _| rng.range(lo[i], hi[i]));
            if domain.contains_point(&x, tol) {
                random.push(x);
            }
        }

        let mut vertices = Vec::new();
        let mut facets = Vec::new();
        for region in &r.emitted().regions {
            vertices.extend(region.vertices.iter().cloned());
            for (a, b) in region.set.rows() {
                let on: Vec<&DVector<f64>> = region
                    .vertices
                    .iter()
                    .filter(|v| (a.dot(v) - b).abs() <= 1e-9 * b.abs().max(1.0))
                    .collect();
                if on.len() < nx {
                    continue;
                }
                let centroid = on.iter().fold(DVector::zeros(nx), |s, v| s + *v) / on.len() as f64;
                facets.push(centroid);
                let w: Vec<f64> = on.iter().map(|_| rng.range(0.0, 1.0) + 1e-3).collect();
                let total: f64 = w.iter().sum();
                let point = on
                    .iter()
                    .zip(&w)
                    .fold(DVector::zeros(nx), |s, (v, wi)| s + *v * (wi / total));
                facets.push(point);
            }
        }

        // Beyond every domain facet by 1e-4 of the domain's size, far beyond the
        // kernel's slack (about 1e-7 of it), and at twice every domain vertex.
        let size = domain.b().iter().fold(1.0_f64, |m, b| m.max(b.abs()));
        let mut outside = Vec::new();
        for (a, b) in domain.rows() {
            let on: Vec<&DVector<f64>> = dv
                .iter()
                .filter(|v| (a.dot(v) - b).abs() <= 1e-9 * b.abs().max(1.0))
                .collect();
            if on.is_empty() {
                continue;
            }
            let centroid = on.iter().fold(DVector::zeros(nx), |s, v| s + *v) / on.len() as f64;
            outside.push(&centroid + &a * (1e-4 * size));
        }
        outside.extend(dv.iter().map(|v| v * 2.0));
        outside.extend(dv.iter().map(|v| v * (1.0 + 1e-4)));
        outside.retain(|x| domain.max_violation(x) > 1e-5 * size);

        let mut non_finite = Vec::new();
        for i in 0..nx {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut x = vec![0.0; nx];
                x[i] = bad;
                non_finite.push(x);
            }
        }
        non_finite.push(vec![f64::NAN; nx]);
        let mut mixed: Vec<f64> = dv[0].iter().copied().collect();
        mixed[nx - 1] = f64::INFINITY;
        non_finite.push(mixed);

        States {
            random,
            vertices,
            facets,
            outside,
            non_finite,
        }
    }

    /// States in the domain: random, vertices and facet points.
    pub fn inside(&self) -> impl Iterator<Item = &DVector<f64>> {
        self.random
            .iter()
            .chain(self.vertices.iter())
            .chain(self.facets.iter())
    }

    pub fn count(&self) -> usize {
        self.random.len()
            + self.vertices.len()
            + self.facets.len()
            + self.outside.len()
            + self.non_finite.len()
    }
}
