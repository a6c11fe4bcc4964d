//! The emitted output-feedback step functions (C through bindgen, and Rust) of every law
//! of an input-output plant, against the in-process realisation and law:
//!
//! - along random sequences of outputs, the step's status and input equal the emitted
//!   `eval` at the state `x = T z` of a history kept here independently (which checks the
//!   history's initialisation, shift and recording, and `set_input`), and the in-process
//!   law at that state;
//! - a non-finite output gives status 2 for its step and the next `PAST` steps, then the
//!   loop recovers;
//! - the closed loop on the input-output model itself (random coefficient sets inside the
//!   polytope, random disturbances in W, the inputs from the emitted C): y stays in Y and u
//!   in U, and the state the C builds stays in the law's domain.

use icgen::codegen::OutputFeedback;
use icgen::control::{implicit_two_level_control, ray_samples, EllipsoidInterpolation, OuterLaw};
use icgen::model::{Realisation, Rescale};
use icgen::testing::{Pipeline, SplitMix64};
use icgen::Polytope;
use icgen_equivalence::implicit::LpReference;
use icgen_equivalence::implicit_qp::QpReference;
use icgen_equivalence::points::Reference;
use icgen_equivalence::{
    ellipsoid_law, law, lp_law, qp_law, Output, OutputFeedbackLaw, OutputFeedbackLoop, QpWarm,
    OUTPUT_FEEDBACK,
};
use nalgebra::DVector;

/// The in-process law at a state (user units): u.
type InProcess = Box<dyn Fn(&DVector<f64>) -> DVector<f64>>;
/// The emitted eval at a state.
type EmittedEval = Box<dyn Fn(&[f64]) -> Output>;

/// Everything one law's tests need, computed once per test.
struct Case {
    of: &'static OutputFeedbackLaw,
    realisation: Realisation,
    emission: OutputFeedback,
    /// The law's domain, or (interpolation over ellipsoids) a polytope inside the hull of
    /// its ellipsoids, to sample start states from.
    domain: Polytope,
    /// Interpolation over ellipsoids: the law (user units), whose hull is the domain.
    hull: Option<EllipsoidInterpolation>,
    /// Y and U (user units).
    y_set: Polytope,
    u_set: Polytope,
    tol: icgen::Tol,
    /// The in-process law at a state (user units): u.
    reference: InProcess,
    /// The emitted eval at a state.
    c_eval: EmittedEval,
    /// Whether the law's input is unique at every state. Not for a two-level law: its
    /// vertex control in 3-D has facets with more than nx vertices, where the kernel's
    /// convex combination may differ from the in-process triangulation's (both
    /// admissible), so its input is checked against the in-process law or for
    /// admissibility.
    unique: bool,
    /// The state-space model's vertices (A_j, B_j), D and the vertices of W (or the zero
    /// disturbance), for that admissibility check.
    model: Vec<(nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>)>,
    disturbance: Option<nalgebra::DMatrix<f64>>,
    w_vertices: Vec<DVector<f64>>,
}

impl Case {
    fn new(of: &'static OutputFeedbackLaw) -> Case {
        let run = Pipeline::run(std::path::Path::new(of.toml));
        let p = &run.problem;
        let realisation = p.realisation.clone().expect("an input-output plant");
        let emission = OutputFeedback::of(p, matches!(of.form, "lp" | "qp" | "two-level"))
            .unwrap()
            .expect("output feedback emitted");
        let tol = p.tol;
        let domain = run.law.domain(p).clone();
        // Y: the first block of X (x_1 = y(k) in both realisations).
        let y_set = p
            .system
            .x()
            .project(&(0..of.ny).collect::<Vec<_>>(), &tol)
            .unwrap();
        let u_set = p.system.u().clone();
        let (reference, c_eval): (InProcess, EmittedEval) = match of.form {
            "lp" => {
                let r = LpReference::get(of.toml);
                let l = lp_law(of.name);
                (
                    Box::new(move |x| r.implicit(x).u),
                    Box::new(move |x| {
                        let o = (l.c_eval)(x, &mut Default::default());
                        Output {
                            status: o.status,
                            u: o.u,
                            c: None,
                        }
                    }),
                )
            }
            "qp" => {
                let r = QpReference::get(of.toml);
                let l = qp_law(of.name);
                (
                    Box::new(move |x| r.implicit(x, &[]).unwrap().u),
                    Box::new(move |x| {
                        let o = (l.c_eval)(x, &mut QpWarm::default());
                        Output {
                            status: o.status,
                            u: o.u,
                            c: None,
                        }
                    }),
                )
            }
            "two-level" => {
                // Both levels' LPs in process, in the units the sets were computed in.
                let units = run.sets.units.clone();
                let law_n = run.law.rescale(&units);
                let omega_n = units.state_set(&run.sets.omega_max.set);
                let t = tol;
                let eval = icgen_equivalence::TWO_LEVEL_EVALS
                    .iter()
                    .find(|e| e.0 == of.name)
                    .expect("a two-level law's eval")
                    .1;
                (
                    Box::new(move |x| {
                        let Some(OuterLaw::Vertex(vc_n)) = &law_n.outer else {
                            panic!("no vertex control over C_N")
                        };
                        let s = implicit_two_level_control(
                            vc_n,
                            law_n.intermediate.as_ref().expect("C_s"),
                            &omega_n,
                            &law_n.inner_gain,
                            &units.state(x),
                            &t,
                        )
                        .unwrap_or_else(|e| panic!("the in-process law at {x}: {e}"));
                        units.inverse().input(&s.u)
                    }),
                    Box::new(eval),
                )
            }
            "ellipsoid" => {
                // The kernels' own method in process, in the units they run in (as
                // tests/tests/ellipsoid.rs checks the law).
                let units = run.sets.units.clone();
                let scaled = run
                    .law
                    .ellipsoid_interpolation
                    .as_ref()
                    .expect("an ellipsoid law")
                    .rescale(&units);
                let l = ellipsoid_law(of.name);
                (
                    Box::new(move |x| {
                        let (step, _) = scaled
                            .control_embedded(&units.state(x))
                            .unwrap_or_else(|e| panic!("the kernels' method at {x}: {e}"));
                        step.u.component_mul(units.u())
                    }),
                    Box::new(move |x| {
                        let o = (l.c_eval)(x);
                        Output {
                            status: o.status,
                            u: o.u,
                            c: None,
                        }
                    }),
                )
            }
            _ => {
                let r = Reference::compute(of.toml);
                let l = law(of.name);
                (
                    Box::new(move |x| {
                        let e = r.expected_inside(x);
                        assert!(!e.is_empty(), "{x} is in no region of the law");
                        e[0].u.clone()
                    }),
                    Box::new(move |x| (l.c_eval)(x)),
                )
            }
        };
        // An MPC's domain is X, where its QP may be infeasible: its tests start in the
        // terminal set Ω_max, from which the nominal closed loop stays feasible.
        let hull = run.law.ellipsoid_interpolation.clone();
        let domain = if of.form == "qp" && run.law.mpc.is_some() {
            run.sets.omega_max.set.clone()
        } else if let Some(law) = &hull {
            // The hull of points on the ellipsoids' boundaries, L_i (±e_j) with
            // P_i = L_i L_i', pulled in a little: inside the hull of the ellipsoids.
            let mut points = Vec::new();
            for p in law.hull().shapes() {
                let l = p.clone().cholesky().expect("P_i is positive definite").l();
                for j in 0..l.ncols() {
                    points.push(l.column(j) * 0.999);
                    points.push(l.column(j) * -0.999);
                }
            }
            icgen::geometry::convex_hull(&points, &tol).unwrap()
        } else {
            domain
        };
        let sys = &run.problem.system;
        let model = sys
            .model()
            .vertices()
            .iter()
            .map(|v| (v.a.clone(), v.b.clone()))
            .collect();
        let disturbance = sys.model().disturbance().map(|d| d.d().clone());
        let w_vertices = match sys.model().disturbance() {
            Some(d) => d.w().vertices(&tol).unwrap(),
            None => vec![DVector::zeros(1)],
        };
        Case {
            of,
            realisation,
            emission,
            domain,
            hull,
            y_set,
            u_set,
            tol,
            reference,
            c_eval,
            unique: of.form != "two-level",
            model,
            disturbance,
            w_vertices,
        }
    }

    /// Whether the emitted input u at x agrees with the in-process law's `reference`: to
    /// `eps`, or (a law whose input need not be unique) u is admissible: in U, and every
    /// successor (each model vertex, each vertex of W) in the domain within 1e-7.
    fn agrees(&self, x: &DVector<f64>, u: &[f64], reference: &[f64], eps: f64) -> bool {
        if close(u, reference, eps) {
            return true;
        }
        if self.unique {
            return false;
        }
        let u = DVector::from_column_slice(u);
        if self.u_set.max_violation(&u) > 1e-9 {
            return false;
        }
        self.model.iter().all(|(a, b)| {
            self.w_vertices.iter().all(|w| {
                let mut next = a * x + b * &u;
                if let Some(d) = &self.disturbance {
                    next += d * w;
                }
                self.domain.max_violation(&next) <= 1e-7
            })
        })
    }

    /// Whether x (user units) lies in the law's domain (interpolation over ellipsoids: in
    /// the hull of the ellipsoids).
    fn in_domain(&self, x: &DVector<f64>) -> bool {
        match &self.hull {
            Some(law) => law.control(x, &self.tol).is_ok(),
            None => self.domain.contains_point(x, &self.tol),
        }
    }

    /// Domain states (user units) at up to 90 % of the way to the boundary.
    fn domain_states(&self, count: usize, seed: u64) -> Vec<DVector<f64>> {
        ray_samples(&self.domain, count, seed)
            .into_iter()
            .map(|x| x * 0.9)
            .collect()
    }

    /// A history z with `T z = x`: z = x for the robust realisation, the least-norm
    /// solution for the nominal one (T has full row rank).
    fn history_of(&self, x: &DVector<f64>) -> DVector<f64> {
        let t = &self.realisation.t;
        let z = t.clone().pseudo_inverse(1e-12).unwrap() * x;
        assert!((t * &z - x).norm() <= 1e-9 * (1.0 + x.norm()), "T z != x");
        z
    }
}

/// The history as the test keeps it: y(k−1).., u(k−1).. newest first.
struct History {
    ny: usize,
    nu: usize,
    y_past: Vec<Vec<f64>>,
    u_past: Vec<Vec<f64>>,
}

impl History {
    /// From z = [y(k); y(k−1); …; u(k−1); …]: the past part, and y(k).
    fn from_z(case: &Case, z: &DVector<f64>) -> (History, Vec<f64>) {
        let (ny, nu, past) = (case.of.ny, case.of.nu, case.of.past);
        let block = |start: usize, len: usize| z.rows(start, len).iter().copied().collect();
        let y_past = (1..=past).map(|i| block(i * ny, ny)).collect();
        let u_past = (0..past)
            .map(|i| block((past + 1) * ny + i * nu, nu))
            .collect();
        (
            History {
                ny,
                nu,
                y_past,
                u_past,
            },
            block(0, ny),
        )
    }

    fn flat(v: &[Vec<f64>]) -> Vec<f64> {
        v.iter().flatten().copied().collect()
    }

    fn z(&self, y: &[f64]) -> Vec<f64> {
        let mut z = y.to_vec();
        z.extend(Self::flat(&self.y_past));
        z.extend(Self::flat(&self.u_past));
        z
    }

    fn record(&mut self, y: &[f64], u: &[f64]) {
        if self.y_past.is_empty() {
            return;
        }
        self.y_past.rotate_right(1);
        self.u_past.rotate_right(1);
        self.y_past[0] = y[..self.ny].to_vec();
        self.u_past[0] = u[..self.nu].to_vec();
    }
}

fn loops(case: &Case, h: &History) -> Vec<(&'static str, Box<dyn OutputFeedbackLoop>)> {
    let (yp, up) = (History::flat(&h.y_past), History::flat(&h.u_past));
    vec![
        ("C", (case.of.c_loop)(Some(&yp), Some(&up))),
        ("Rust", (case.of.rust_loop)(Some(&yp), Some(&up))),
    ]
}

fn close(a: &[f64], b: &[f64], eps: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= eps * (1.0 + y.abs()))
}

#[test]
fn every_input_output_example_is_emitted_with_a_step_function() {
    let names: Vec<&str> = OUTPUT_FEEDBACK.iter().map(|l| l.name).collect();
    for expected in [
        "ex6_1",
        "ex6_2",
        "ex6_2_implicit",
        "io_order3",
        "io_mpc",
        "io_mimo",
        "io_ellipsoids",
        "io_two_level",
    ] {
        assert!(
            names.contains(&expected),
            "{expected} missing from {names:?}"
        );
    }
}

/// Random sequences of measured outputs (not a closed loop: any y in a box around Y):
/// the step equals the emitted eval at T z of the history kept here, exactly, and the
/// in-process law where the state is in the domain.
#[test]
fn step_is_eval_at_the_realised_state() {
    for of in OUTPUT_FEEDBACK {
        let case = Case::new(of);
        let eps = if of.form == "explicit" { 1e-9 } else { 1e-7 };
        for (seed, x0) in case.domain_states(20, 7).iter().enumerate() {
            let (mut h, y0) = History::from_z(&case, &case.history_of(x0));
            let mut loops = loops(&case, &h);
            let mut rng = SplitMix64::new(seed as u64);
            let mut y = y0;
            for k in 0..30 {
                let z = h.z(&y);
                let x = case.emission.state(&z, icgen::spec::Real::Double);
                let expected = (case.c_eval)(&x);
                let xv = DVector::from_column_slice(&x);
                let in_domain = case.in_domain(&xv);
                let mut outputs = Vec::new();
                for (side, l) in loops.iter_mut() {
                    let out = l.step(&y);
                    assert_eq!(
                        out.status, expected.status,
                        "{} {side} step {k}: status {} but eval at T z gives {}",
                        of.name, out.status, expected.status
                    );
                    assert!(
                        close(&out.u, &expected.u, eps),
                        "{} {side} step {k}: u = {:?} but eval at T z = {:?} gives {:?}",
                        of.name,
                        out.u,
                        x,
                        expected.u
                    );
                    assert_eq!(
                        l.last_status(),
                        out.status,
                        "{} {side}: last_status",
                        of.name
                    );
                    outputs.push(out.u);
                }
                if in_domain {
                    let r = (case.reference)(&xv);
                    assert!(
                        case.agrees(&xv, &outputs[0], r.as_slice(), 1e-7),
                        "{} step {k}: C gives {:?}, the in-process law {r} at {xv}",
                        of.name,
                        outputs[0]
                    );
                }
                // Every fifth step the plant is said to have received another input.
                let mut applied = outputs[0].clone();
                if k % 5 == 4 {
                    applied.iter_mut().for_each(|v| *v *= 0.5);
                    for (_, l) in loops.iter_mut() {
                        l.set_input(&applied);
                    }
                }
                h.record(&y, &applied);
                // The next measurement: anywhere in a box a little larger than Y.
                let yb = case
                    .y_set
                    .vertices(&case.tol)
                    .unwrap()
                    .iter()
                    .map(|v| v.amax())
                    .fold(0.0, f64::max);
                y = (0..of.ny).map(|_| rng.range(-1.1 * yb, 1.1 * yb)).collect();
            }
        }
    }
}

#[test]
fn a_non_finite_output_poisons_the_state_for_past_steps_then_the_loop_recovers() {
    for of in OUTPUT_FEEDBACK {
        let case = Case::new(of);
        let origin = DVector::zeros(case.realisation.nx());
        let (h, y0) = History::from_z(&case, &case.history_of(&origin));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (side, mut l) in loops(&case, &h) {
                assert_eq!(
                    l.last_status(),
                    -1,
                    "{} {side}: before the first step",
                    of.name
                );
                assert_eq!(l.step(&y0).status, 0, "{} {side}: the origin", of.name);
                let mut y = vec![0.0; of.ny];
                y[0] = bad;
                assert_eq!(l.step(&y).status, 2, "{} {side}: y = {bad}", of.name);
                let zero = vec![0.0; of.ny];
                for k in 0..of.past {
                    let out = l.step(&zero);
                    assert_eq!(
                        out.status,
                        2,
                        "{} {side}: {bad} is still in the history {} step(s) later",
                        of.name,
                        k + 1
                    );
                }
                // The safe input (zeros) was recorded: the history is clean again.
                let out = l.step(&zero);
                assert_eq!(
                    out.status, 0,
                    "{} {side}: recovered after {} steps",
                    of.name, of.past
                );
            }
        }
    }
}

/// The closed loop on the input-output model (6.1) with the emitted C in the loop:
/// coefficient sets drawn inside the polytope (6.2) at every step, disturbances in W.
#[test]
fn closed_loop_on_the_input_output_plant_keeps_y_and_u_admissible() {
    for of in OUTPUT_FEEDBACK {
        let case = Case::new(of);
        let io = &case.realisation.io;
        let q = io.vertices().len();
        let (s, m) = (io.order(), io.nu());
        let run = Pipeline::run(std::path::Path::new(of.toml));
        let w_box = run.problem.system.model().disturbance().map(|d| {
            let v = d.w().vertices(&case.tol).unwrap();
            let hi: Vec<f64> = (0..d.nw())
                .map(|i| v.iter().map(|w| w[i]).fold(f64::MIN, f64::max))
                .collect();
            let lo: Vec<f64> = (0..d.nw())
                .map(|i| v.iter().map(|w| w[i]).fold(f64::MAX, f64::min))
                .collect();
            (lo, hi)
        });
        for (seed, x0) in case.domain_states(12, 11).iter().enumerate() {
            let mut rng = SplitMix64::new(100 + seed as u64);
            let z0 = case.history_of(x0);
            let (h, y0) = History::from_z(&case, &z0);
            let mut c_loop = (of.c_loop)(
                Some(&History::flat(&h.y_past)),
                Some(&History::flat(&h.u_past)),
            );
            // ys = [y(k), …, y(k−s+1)], us = [u(k), …, u(k−s+1)] for (6.1).
            let mut ys: Vec<DVector<f64>> = std::iter::once(DVector::from_vec(y0))
                .chain(h.y_past.iter().map(|v| DVector::from_column_slice(v)))
                .collect();
            let mut us: Vec<DVector<f64>> = std::iter::once(DVector::zeros(m))
                .chain(h.u_past.iter().map(|v| DVector::from_column_slice(v)))
                .collect();
            assert_eq!((ys.len(), us.len()), (s, s));
            for k in 0..80 {
                // The state from the plant's own past, independently of any history code.
                let z = DVector::from_iterator(
                    io.history_len(),
                    ys.iter()
                        .chain(us[1..].iter())
                        .flat_map(|v| v.iter().copied()),
                );
                let x = case.realisation.state(&z);
                assert!(
                    case.in_domain(&x),
                    "{} run {seed} step {k}: the state {x} left the law's domain",
                    of.name
                );
                let out = c_loop.step(ys[0].as_slice());
                let expected = (case.reference)(&x);
                assert!(
                    case.agrees(&x, &out.u, expected.as_slice(), 1e-7),
                    "{} run {seed} step {k}: C gives {:?}, the in-process law {expected} at {x}",
                    of.name,
                    out.u
                );
                assert_eq!(out.status, 0, "{} run {seed} step {k}: status", of.name);
                let u = DVector::from_vec(out.u);
                assert!(
                    case.u_set.contains_point(&u, &case.tol),
                    "{} run {seed} step {k}: u = {u} outside U",
                    of.name
                );
                us[0] = u;
                let weights: Vec<f64> = {
                    let e: Vec<f64> = (0..q).map(|_| -(1.0 - rng.uniform()).ln()).collect();
                    let total: f64 = e.iter().sum();
                    e.iter().map(|v| v / total).collect()
                };
                let w = w_box
                    .as_ref()
                    .map(|(lo, hi)| DVector::from_fn(lo.len(), |i, _| rng.range(lo[i], hi[i])));
                let y_next = io.next_output(&weights, &ys, &us, w.as_ref());
                assert!(
                    case.y_set.contains_point(&y_next, &case.tol),
                    "{} run {seed} step {k}: y = {y_next} outside Y",
                    of.name
                );
                ys.rotate_right(1);
                ys[0] = y_next;
                us.rotate_right(1);
            }
        }
    }
}
