//! The implicit two-level law (Sect. 4.4) as emitted C and Rust: LP (4.40) on C_s and LP
//! (4.39) on C_N outside C_s, each solved by the embedded LP kernel, joined by
//! `runtime-c/icgen_lp_two_level.c` (`runtime-rust/icgen_lp_two_level.rs`).
//!
//! Against the in-process law (`implicit_two_level_control`, the LPs solved by the
//! generator's own solver): at 10,000 random states of C_N per law c* agrees to 1e-7, and
//! u to 1e-7 or, where the optimal split is not unique, u is admissible (in U, every
//! successor in C_N); the C and the Rust module give the same bits, warm and cold; closed
//! loops warm-started through the C stay in C_N with c* non-increasing and agree with the
//! cold calls (c* to 1e-9, u to 1e-9 or admissible); the build without pivots falls back (status 3) to an admissible input; NaN and
//! outside states get the documented statuses and c* = 2; the Structured Text function
//! block equals the C bit for bit (pivots and bases included); the C's driver is clean
//! under ASan + UBSan and valgrind. Ex. 4.3 (nominal), Ex. 5.1's plant with C_3 as C_s
//! (two model vertices) and a random 3-state plant with a disturbance and C_1 as C_s
//! (`icgen::testing::random_saturated_law`'s plant, seed 2, N = 3).

use icgen::control::{implicit_two_level_control, ray_samples, OuterLaw, VertexControl};
use icgen::testing::{Pipeline, SplitMix64};
use icgen::Polytope;
use icgen_equivalence::implicit::ray_states;
use nalgebra::DVector;

/// The in-process law and what the checks need.
struct Reference {
    run: Pipeline,
}

impl Reference {
    fn of(name: &str) -> Reference {
        let toml = icgen_equivalence::TWO_LEVEL_LAWS
            .iter()
            .find(|l| l.0 == name)
            .unwrap_or_else(|| panic!("{name} is not a generated two-level law"))
            .2;
        Reference {
            run: Pipeline::run(std::path::Path::new(toml)),
        }
    }

    fn vertex_controls(&self) -> (&VertexControl, &VertexControl) {
        let Some(OuterLaw::Vertex(vc_n)) = &self.run.law.outer else {
            panic!("no vertex control over C_N")
        };
        (vc_n, self.run.law.intermediate.as_ref().unwrap())
    }

    fn domain(&self) -> &Polytope {
        &self.vertex_controls().0.set
    }

    /// c* and u of the in-process law at x.
    fn implicit(&self, x: &DVector<f64>) -> (f64, DVector<f64>) {
        let (vc_n, vc_s) = self.vertex_controls();
        let s = implicit_two_level_control(
            vc_n,
            vc_s,
            &self.run.sets.omega_max.set,
            &self.run.sets.inner_gain,
            x,
            &self.run.problem.tol,
        )
        .unwrap_or_else(|e| panic!("the in-process law at {x}: {e}"));
        (s.c, s.u)
    }

    /// Why u at x is not admissible (u outside U, or a successor for some model vertex
    /// and vertex of W outside C_N by more than `slack`).
    fn inadmissible(&self, x: &DVector<f64>, u: &DVector<f64>, slack: f64) -> Option<String> {
        let sys = &self.run.problem.system;
        let excess = sys.u().max_violation(u);
        if excess > 1e-9 {
            return Some(format!("u = {u} leaves U by {excess:e}"));
        }
        let tol = &self.run.problem.tol;
        let ws = match sys.model().disturbance() {
            Some(d) => d.w().vertices(tol).unwrap(),
            None => vec![DVector::zeros(1)],
        };
        for (j, v) in sys.model().vertices().iter().enumerate() {
            for w in &ws {
                let mut next = &v.a * x + &v.b * u;
                if let Some(d) = sys.model().disturbance() {
                    next += d.d() * w;
                }
                let by = self.domain().max_violation(&next);
                if by > slack {
                    return Some(format!(
                        "the successor {next} (model vertex {j}) leaves C_N by {by:e}"
                    ));
                }
            }
        }
        None
    }
}

/// What one evaluation returned.
#[derive(Debug, PartialEq)]
struct Out {
    status: i32,
    u: Vec<f64>,
    c: f64,
}

macro_rules! two_level_suite {
    ($name:ident, $ws:ident, $init:ident, $eval:ident, $cap_init:ident, $cap_eval:ident) => {
        mod $name {
            use super::*;
            use icgen_equivalence::bindings as c;
            use icgen_equivalence::rust_laws::$name as law;

            fn c_eval(x: &[f64], ws: Option<&mut c::$ws>) -> Out {
                let mut u = vec![0.0; law::NU];
                let mut coefficient = 0.0;
                let ws = ws.map_or(std::ptr::null_mut(), |w| w as *mut c::$ws);
                let status = unsafe { c::$eval(x.as_ptr(), u.as_mut_ptr(), &mut coefficient, ws) };
                Out {
                    status,
                    u,
                    c: coefficient,
                }
            }

            fn c_workspace() -> c::$ws {
                let mut ws = c::$ws::default();
                unsafe { c::$init(&mut ws) };
                ws
            }

            fn rust_eval(x: &[f64], ws: &mut law::Workspace) -> Out {
                let mut s = [0.0; law::NX];
                s.copy_from_slice(x);
                let (status, u, c) = law::eval_with_coefficient(&s, ws);
                Out {
                    status: status as i32,
                    u: u.to_vec(),
                    c,
                }
            }

            fn reference() -> &'static Reference {
                static R: std::sync::OnceLock<Reference> = std::sync::OnceLock::new();
                R.get_or_init(|| Reference::of(stringify!($name)))
            }

            /// 10,000 random states of C_N: c* against the in-process law to 1e-7, u to
            /// 1e-7 or admissible; the C warm and cold and the Rust warm and cold give
            /// the same bits; both levels answer.
            #[test]
            fn random_states_against_the_in_process_law() {
                let r = reference();
                let states = ray_samples(r.domain(), 10_000, 7);
                assert_eq!(states.len(), 10_000);
                let mut ws = c_workspace();
                let mut rws = law::Workspace::new();
                let (mut lower, mut upper, mut unique) = (0, 0, 0);
                for x in &states {
                    let warm = c_eval(x.as_slice(), Some(&mut ws));
                    let cold = c_eval(x.as_slice(), None);
                    assert_eq!(warm.status, 0, "{x}: {warm:?}");
                    assert_eq!(rust_eval(x.as_slice(), &mut rws), warm, "{x}: Rust warm");
                    assert_eq!(
                        rust_eval(x.as_slice(), &mut law::Workspace::new()),
                        cold,
                        "{x}: Rust cold"
                    );
                    let (c_ref, u_ref) = r.implicit(x);
                    assert!(
                        (warm.c - c_ref).abs() <= 1e-7,
                        "{x}: c* {} against {c_ref}",
                        warm.c
                    );
                    assert!(
                        (cold.c - c_ref).abs() <= 1e-7,
                        "{x}: cold c* {} against {c_ref}",
                        cold.c
                    );
                    if warm.c > 1.0 + 1e-9 {
                        upper += 1
                    } else if warm.c < 1.0 - 1e-9 {
                        lower += 1
                    }
                    for out in [&warm, &cold] {
                        let u = DVector::from_vec(out.u.clone());
                        if (&u - &u_ref).amax() <= 1e-7 {
                            unique += 1;
                        } else if let Some(why) = r.inadmissible(x, &u, 1e-7) {
                            panic!("{x}: u = {u} (in process {u_ref}): {why}");
                        }
                    }
                }
                assert!(
                    lower > 100 && upper > 100,
                    "{lower} states on C_s, {upper} outside"
                );
                assert!(
                    unique > 10_000,
                    "u equal to the in-process law at {unique} of 20,000 calls"
                );
            }

            /// Closed loops from random states of C_N through the warm-started C (a random
            /// model vertex combination each step, w at a random vertex of W): the state
            /// stays in C_N, c* never increases, every call agrees with a cold call.
            #[test]
            fn warm_started_closed_loops() {
                let r = reference();
                let sys = &r.run.problem.system;
                let tol = &r.run.problem.tol;
                let models = sys.model().vertices();
                let ws_vertices = sys
                    .model()
                    .disturbance()
                    .map(|d| d.w().vertices(tol).unwrap());
                let mut rng = SplitMix64::new(11);
                let mut steps = 0;
                for x0 in ray_samples(r.domain(), 30, 13) {
                    let mut ws = c_workspace();
                    let mut x = x0;
                    let mut last_c = f64::INFINITY;
                    for _ in 0..40 {
                        let out = c_eval(x.as_slice(), Some(&mut ws));
                        // The warm start may end at another optimal basis (the same c*, u
                        // up to rounding, or another optimal split).
                        let cold = c_eval(x.as_slice(), None);
                        assert_eq!((out.status, cold.status), (0, 0), "{x}");
                        assert!(
                            (out.c - cold.c).abs() <= 1e-9,
                            "{x}: c* {} warm, {} cold",
                            out.c,
                            cold.c
                        );
                        let close = out
                            .u
                            .iter()
                            .zip(&cold.u)
                            .all(|(a, b)| (a - b).abs() <= 1e-9);
                        if !close {
                            let u = DVector::from_vec(out.u.clone());
                            if let Some(why) = r.inadmissible(&x, &u, 1e-7) {
                                panic!("{x}: warm u = {u}, cold {:?}: {why}", cold.u);
                            }
                        }
                        if sys.model().disturbance().is_none() {
                            assert!(out.c <= last_c + 1e-9, "{x}: c* {} after {last_c}", out.c);
                        }
                        last_c = out.c;
                        let u = DVector::from_vec(out.u);
                        let weights: Vec<f64> =
                            models.iter().map(|_| rng.range(0.0, 1.0)).collect();
                        let total: f64 = weights.iter().sum();
                        let mut next = DVector::zeros(x.len());
                        for (m, w) in models.iter().zip(&weights) {
                            next += (&m.a * &x + &m.b * &u) * (w / total);
                        }
                        if let (Some(d), Some(wv)) = (sys.model().disturbance(), &ws_vertices) {
                            next +=
                                d.d() * &wv[(rng.uniform() * wv.len() as f64) as usize % wv.len()];
                        }
                        let by = r.domain().max_violation(&next);
                        assert!(by <= 1e-7, "{next} leaves C_N by {by:e}");
                        x = next;
                        steps += 1;
                    }
                }
                assert_eq!(steps, 30 * 40);
            }

            /// The build without pivots: states that need a pivot fall back (status 3,
            /// c* = 1 in C_s, 2 outside) to an admissible input; the others equal the
            /// uncapped build.
            #[test]
            fn no_pivots_falls_back_to_an_admissible_input() {
                let r = reference();
                let mut fallbacks = 0;
                for x in ray_samples(r.domain(), 2_000, 17) {
                    let mut ws = c::$ws::default();
                    unsafe { c::$cap_init(&mut ws) };
                    let mut u = vec![0.0; law::NU];
                    let mut coefficient = 0.0;
                    let status = unsafe {
                        c::$cap_eval(x.as_ptr(), u.as_mut_ptr(), &mut coefficient, &mut ws)
                    };
                    let full = c_eval(x.as_slice(), None);
                    if status == 3 {
                        fallbacks += 1;
                        assert!(
                            coefficient == 1.0 || coefficient == 2.0,
                            "{x}: c* = {coefficient}"
                        );
                        let u = DVector::from_vec(u);
                        if let Some(why) = r.inadmissible(&x, &u, 1e-7) {
                            panic!("{x}: the fallback u = {u}: {why}");
                        }
                    } else {
                        assert_eq!(
                            Out {
                                status,
                                u,
                                c: coefficient
                            },
                            full,
                            "{x}"
                        );
                    }
                }
                assert!(fallbacks > 100, "{fallbacks} fallbacks");
            }

            /// The Structured Text function block (one instance, its workspace kept between
            /// calls) equals the C with a workspace bit for bit, pivots included: along a
            /// sequence of random states of C_N, closed loops, outside and non-finite
            /// states, with cold starts in between.
            #[test]
            fn st_equals_c() {
                use icgen_equivalence::st::{parse, Instance};
                let r = reference();
                let (_, prefix, _, dir) = *icgen_equivalence::TWO_LEVEL_LAWS
                    .iter()
                    .find(|l| l.0 == stringify!($name))
                    .unwrap();
                let text =
                    std::fs::read_to_string(std::path::Path::new(dir).join(format!("{prefix}.st")))
                        .unwrap();
                let fbs =
                    parse(&text).unwrap_or_else(|e| panic!("the ST interpreter rejects it: {e}"));
                assert_eq!(fbs.len(), 1);
                let mut inst = Instance::new(&fbs[0]).unwrap();
                let mut ws = c_workspace();
                let mut states: Vec<DVector<f64>> = ray_samples(r.domain(), 1_500, 29);
                states.extend(ray_states(r.domain(), 50, 31, 1.0 + 1e-4));
                states.extend(ray_states(r.domain(), 10, 37, 1e200));
                // Closed loops through the C's inputs (the nominal first model vertex).
                let model = &r.run.problem.system.model().vertices()[0];
                for x0 in ray_samples(r.domain(), 10, 41) {
                    let mut x = x0;
                    for _ in 0..25 {
                        states.push(x.clone());
                        let out = c_eval(x.as_slice(), None);
                        x = &model.a * &x + &model.b * DVector::from_vec(out.u);
                    }
                }
                let mut nan = vec![0.5; law::NX];
                nan[0] = f64::NAN;
                states.push(DVector::from_vec(nan));
                let (mut upper, mut lower) = (0, 0);
                for (k, x) in states.iter().enumerate() {
                    let cold = k % 97 == 0;
                    if cold {
                        unsafe { c::$init(&mut ws) };
                    }
                    let expected = c_eval(x.as_slice(), Some(&mut ws));
                    inst.set_reals("x", x.as_slice()).unwrap();
                    inst.set_bool("cold_start", cold).unwrap();
                    inst.call()
                        .unwrap_or_else(|e| panic!("{x}: the ST fails: {e}"));
                    let got = Out {
                        status: inst.int("status").unwrap() as i32,
                        u: inst.reals("u").unwrap(),
                        c: inst.reals("c").unwrap()[0],
                    };
                    assert_eq!(got, expected, "{x}: ST against C");
                    let pivots = [
                        inst.int("pivots").unwrap() as u32,
                        inst.int("vertex_pivots").unwrap() as u32,
                        inst.int("lower_pivots").unwrap() as u32,
                        inst.int("lower_vertex_pivots").unwrap() as u32,
                    ];
                    assert_eq!(
                        pivots,
                        [
                            ws.pivots,
                            ws.vertex_pivots,
                            ws.lower_pivots,
                            ws.lower_vertex_pivots
                        ],
                        "{x}: pivots"
                    );
                    let basis: Vec<i64> = inst.ints("hi_basis").unwrap();
                    assert_eq!(
                        basis,
                        ws.basis.iter().map(|&b| b as i64).collect::<Vec<_>>(),
                        "{x}: the upper basis"
                    );
                    let basis: Vec<i64> = inst.ints("lo_basis").unwrap();
                    assert_eq!(
                        basis,
                        ws.lower_basis.iter().map(|&b| b as i64).collect::<Vec<_>>(),
                        "{x}: the lower basis"
                    );
                    if expected.status == 0 {
                        if expected.c > 1.0 {
                            upper += 1
                        } else {
                            lower += 1
                        }
                    }
                }
                assert!(upper > 100 && lower > 100, "{upper} upper, {lower} lower");
            }

            /// The driver (runtime-c/test/lp_driver.c on this law) under ASan + UBSan and
            /// under valgrind memcheck, no report from either, prints what the C called in
            /// process gives with the same warm starts: random states of C_N, a sequence
            /// along a ray, outside and non-finite states.
            #[test]
            fn clean_under_the_memory_checkers() {
                let r = reference();
                let d = icgen_equivalence::TWO_LEVEL_DRIVERS
                    .iter()
                    .find(|d| d.name == stringify!($name))
                    .unwrap();
                let mut sequences: Vec<Vec<DVector<f64>>> = vec![ray_samples(r.domain(), 150, 43)];
                sequences.push((0..40).map(|k| ray_states(r.domain(), 1, 47, 0.999 - 0.02 * k as f64)[0].clone()).collect());
                let mut odd = ray_states(r.domain(), 20, 53, 1.0 + 1e-4);
                odd.extend(ray_states(r.domain(), 5, 59, 1e200));
                let mut nan = vec![0.5; law::NX];
                nan[law::NX - 1] = f64::NAN;
                odd.push(DVector::from_vec(nan));
                let mut inf = vec![0.5; law::NX];
                inf[0] = f64::NEG_INFINITY;
                odd.push(DVector::from_vec(inf));
                sequences.push(odd);
                let text = |v: f64| if v.is_nan() { "nan".to_string() } else if v.is_infinite() { if v > 0.0 { "inf".into() } else { "-inf".into() } } else { format!("{v:e}") };
                let input = sequences
                    .iter()
                    .map(|seq| seq.iter().map(|x| x.iter().map(|&v| text(v)).collect::<Vec<_>>().join(" ") + "\n").collect::<String>())
                    .collect::<Vec<_>>()
                    .join("\n");
                let mut expected = String::new();
                for seq in &sequences {
                    let mut ws = c_workspace();
                    for x in seq {
                        let out = c_eval(x.as_slice(), Some(&mut ws));
                        expected += &format!("{} {:.17e} {}", out.status, out.c, ws.pivots);
                        for v in &out.u {
                            expected += &format!(" {v:.17e}");
                        }
                        expected += "\n";
                    }
                }
                let run = |program: &[&str]| {
                    use std::io::Write;
                    let mut child = std::process::Command::new(program[0])
                        .args(&program[1..])
                        .stdin(std::process::Stdio::piped())
                        .stdout(std::process::Stdio::piped())
                        .stderr(std::process::Stdio::piped())
                        .spawn()
                        .unwrap_or_else(|e| panic!("cannot run {program:?}: {e}"));
                    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
                    let out = child.wait_with_output().unwrap();
                    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
                    assert!(out.status.success() && stderr.is_empty(), "{program:?}: {stderr}");
                    String::from_utf8_lossy(&out.stdout).into_owned()
                };
                // The driver prints %.17g; compare the numbers, not their spelling.
                let numbers = |s: &str| -> Vec<f64> { s.split_whitespace().map(|w| w.parse::<f64>().unwrap()).collect() };
                let want = numbers(&expected);
                assert_eq!(numbers(&run(&[d.sanitized])), want, "ASan/UBSan driver");
                assert!(
                    std::process::Command::new("valgrind").arg("--version").output().is_ok(),
                    "valgrind is not installed; run scripts/install-system-deps.sh (make test does)"
                );
                let memcheck = run(&["valgrind", "--quiet", "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=all", d.plain]);
                assert_eq!(numbers(&memcheck), want, "valgrind");
            }

            /// NaN and infinities: status 2, the safe input, c* = 2; finite states outside
            /// C_N: status 1, c* = 2, a finite input in U; the same from the Rust module.
            #[test]
            fn non_finite_and_outside_states() {
                let r = reference();
                let p = &r.run.problem;
                let nx = p.nx();
                let safe: Vec<f64> = p.codegen.safe_input.iter().copied().collect();
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    for i in 0..nx {
                        let mut x = vec![0.5; nx];
                        x[i] = bad;
                        let out = c_eval(&x, Some(&mut c_workspace()));
                        assert_eq!((out.status, out.c), (2, 2.0), "{x:?}");
                        assert_eq!(out.u, safe);
                        assert_eq!(rust_eval(&x, &mut law::Workspace::new()), out);
                    }
                }
                let mut outside = ray_states(r.domain(), 200, 19, 1.0 + 1e-4);
                outside.extend(ray_states(r.domain(), 50, 23, 1e200));
                for x in outside {
                    let out = c_eval(x.as_slice(), Some(&mut c_workspace()));
                    assert_eq!((out.status, out.c), (1, 2.0), "{x}: {out:?}");
                    let u = DVector::from_vec(out.u.clone());
                    assert!(
                        u.iter().all(|v| v.is_finite()) && p.system.u().max_violation(&u) <= 1e-9,
                        "{x}: {u}"
                    );
                    assert_eq!(rust_eval(x.as_slice(), &mut law::Workspace::new()), out);
                }
            }
        }
    };
}

two_level_suite!(
    ex4_3_implicit,
    ex4_3_implicit_workspace,
    ex4_3_implicit_workspace_init,
    ex4_3_implicit_eval_coefficient,
    ex4_3_implicit_cap1_workspace_init,
    ex4_3_implicit_cap1_eval_coefficient
);
two_level_suite!(
    ex5_1_two_level,
    ex5_1_two_level_workspace,
    ex5_1_two_level_workspace_init,
    ex5_1_two_level_eval_coefficient,
    ex5_1_two_level_cap1_workspace_init,
    ex5_1_two_level_cap1_eval_coefficient
);

two_level_suite!(
    random3_two_level,
    random3_two_level_workspace,
    random3_two_level_workspace_init,
    random3_two_level_eval_coefficient,
    random3_two_level_cap1_workspace_init,
    random3_two_level_cap1_eval_coefficient
);

/// The registry has exactly these two-level laws (`io_two_level`, of an input-output
/// plant, is tested through its step function in tests/output_feedback.rs and st.rs).
#[test]
fn the_two_level_laws() {
    let names: Vec<&str> = icgen_equivalence::TWO_LEVEL_LAWS
        .iter()
        .map(|l| l.0)
        .collect();
    assert_eq!(
        names,
        [
            "ex4_3_implicit",
            "ex5_1_two_level",
            "io_two_level",
            "random3_two_level"
        ]
    );
}
