//! Vertex control and interpolating control on the book's examples: printed gains and
//! region counts, the explicit law against the implicit LP, and the certificate.

use icgen::control::{
    explicit_interpolating_law, implicit_interpolating_control, vertex_control,
    vertex_control_towards, OuterLaw, VertexControl,
};
use icgen::geometry::Polytope;
use icgen::pwa::{verify, PwaLaw};
use icgen::sets::{ProblemSets, SetOptions, Silent};
use icgen::spec::{load_problem, Problem};
use icgen::testing::{example, SplitMix64};
use nalgebra::{dvector, DMatrix, DVector};

struct Setup {
    p: Problem,
    s: ProblemSets,
    vc: VertexControl,
    law: PwaLaw,
}

fn setup(file: &str) -> Setup {
    let p = load_problem(&example(file)).unwrap();
    let t = p.tol;
    let s = ProblemSets::compute(&p, &Silent).unwrap();
    let c_n = s.c_n.as_ref().unwrap().set.clone();
    // As the pipeline does: ties of LP (3.40) go to the input nearest K v.
    let vc = vertex_control_towards(&p.system, &c_n, &s.inner_gain, &t).unwrap();
    let law = explicit_interpolating_law(&vc, &s.omega_max.set, &s.inner_gain, &t).unwrap();
    Setup { p, s, vc, law }
}

/// Ex. 4.2: 25 regions before merging and 11 after, with the 11 printed affine laws.
#[test]
fn example_4_2_region_counts_and_printed_laws() {
    let e = setup("ex4_1.toml");
    let t = e.p.tol;
    assert_eq!(e.law.regions.len(), 25);
    let merged = e.law.merged(&t).unwrap();
    assert_eq!(merged.regions.len(), 11);
    assert_eq!(merged.regions_before_merge, 25);
    let printed: [[f64; 3]; 11] = [
        [0.0, 0.0, -1.0],
        [-0.38, 0.59, -2.23],
        [-0.02, -0.32, 0.02],
        [-0.43, -1.80, 1.65],
        [0.16, -0.41, 2.21],
        [0.0, 0.0, 1.0],
        [-0.38, 0.59, 2.23],
        [-0.02, -0.32, -0.02],
        [-0.43, -1.80, -1.65],
        [0.16, -0.41, -2.21],
        [-0.56, -0.98, 0.0],
    ];
    for want in printed {
        let hit = merged.laws.iter().any(|l| {
            (l.f[(0, 0)] - want[0]).abs() <= 0.005 + 1e-9
                && (l.f[(0, 1)] - want[1]).abs() <= 0.005 + 1e-9
                && (l.g[0] - want[2]).abs() <= 0.005 + 1e-9
        });
        assert!(hit, "printed law {want:?} not found in {:?}", merged.laws);
    }
    assert_eq!(merged.laws.len(), 11);
    // Every merged region is a union of unmerged ones: the volumes add up.
    let v0: f64 = e
        .law
        .regions
        .iter()
        .map(|r| r.set.volume(&t).unwrap())
        .sum();
    let v1: f64 = merged
        .regions
        .iter()
        .map(|r| r.set.volume(&t).unwrap())
        .sum();
    let vd = e.vc.set.volume(&t).unwrap();
    assert!((v0 - vd).abs() < 1e-6 * vd && (v1 - vd).abs() < 1e-6 * vd);
}

/// The explicit law equals the implicit LP (4.10): c* to 1e-7 at random points, region
/// vertices and facet midpoints; u wherever the LP optimum is unique (checked at
/// random points, where degenerate optima have measure zero).
#[test]
fn example_4_2_explicit_equals_implicit() {
    let e = setup("ex4_1.toml");
    let t = e.p.tol;
    let outer = OuterLaw::Vertex(e.vc.clone());
    let domain = &e.vc.set;
    let mut points: Vec<DVector<f64>> = Vec::new();
    let mut rng = SplitMix64::new(7);
    while points.len() < 10_000 {
        let x = dvector![rng.range(-10.0, 10.0), rng.range(-5.0, 5.0)];
        if domain.contains_point(&x, &t) {
            points.push(x);
        }
    }
    let random = points.len();
    for r in &e.law.regions {
        points.extend(r.vertices.iter().cloned());
        for i in 0..r.vertices.len() {
            let j = (i + 1) % r.vertices.len();
            points.push((&r.vertices[i] + &r.vertices[j]) * 0.5);
        }
    }
    for (idx, x) in points.iter().enumerate() {
        let ex = e
            .law
            .eval(x, &t)
            .unwrap_or_else(|| panic!("{x:?} not located"));
        let im = implicit_interpolating_control(&outer, &e.s.omega_max.set, &e.s.inner_gain, x, &t)
            .unwrap();
        assert!(
            (ex.coefficient.unwrap() - im.c).abs() <= 1e-7,
            "c* at {x:?}: {} vs {}",
            ex.coefficient.unwrap(),
            im.c
        );
        if idx < random {
            assert!(
                (&ex.u - &im.u).amax() <= 1e-7,
                "u at {x:?}: {} vs {}",
                ex.u,
                im.u
            );
        }
    }
}

/// The certificate holds for Ex. 4.2, and rejects corrupted laws naming the region.
#[test]
fn example_4_2_certificate() {
    let e = setup("ex4_1.toml");
    let t = e.p.tol;
    let cert = verify(&e.law, &e.p.system, &t).unwrap();
    assert!(cert.holds(), "{:?}", cert.violations);
    assert!(cert.coefficient_increase.unwrap() <= 1e-9);
    let merged = e.law.merged(&t).unwrap();
    assert!(verify(&merged, &e.p.system, &t).unwrap().holds());
    // A control value moved outside U.
    let mut bad = e.law.clone();
    let last = bad.regions.len() - 1;
    let li = bad.regions[last].law;
    bad.laws.push(bad.laws[li].clone());
    let new = bad.laws.len() - 1;
    bad.laws[new].g[0] += 3.0;
    bad.regions[last].law = new;
    let cert = verify(&bad, &e.p.system, &t).unwrap();
    assert!(!cert.holds());
    assert!(cert
        .violations
        .iter()
        .any(|v| v.region == last && v.what.contains("outside U")));
    // A perturbed gain in Ω_max makes successors leave the domain or raise c*.
    let mut bad = e.law.clone();
    bad.laws[bad.regions[0].law].f[(0, 1)] += 0.5;
    let cert = verify(&bad, &e.p.system, &t).unwrap();
    assert!(!cert.holds());
    assert!(cert.violations.iter().any(|v| v.region == 0));
    // The partition: a region counted twice overlaps, a missing region leaves a gap,
    // both caught although every vertex condition still holds.
    let partition = verify(&e.law, &e.p.system, &t).unwrap().partition.unwrap();
    assert!(partition.pairs_tested > 0 && partition.largest_overlap < 1e-9);
    assert!(
        (partition.regions_volume - partition.domain_volume).abs() < 1e-9 * partition.domain_volume
    );
    let mut twice = e.law.clone();
    twice.regions.push(twice.regions[3].clone());
    let cert = verify(&twice, &e.p.system, &t).unwrap();
    assert!(
        cert.violations.iter().any(|v| v.what.contains("overlap")),
        "{:?}",
        cert.violations
    );
    let mut missing = e.law.clone();
    missing.regions.remove(3);
    let cert = verify(&missing, &e.p.system, &t).unwrap();
    assert!(
        cert.violations
            .iter()
            .any(|v| v.what.contains("leave gaps")),
        "{:?}",
        cert.violations
    );
}

/// Ex. 4.1: from x(0) = [-2, 3.3284] the implicit interpolating controller reaches
/// Ω_max (c* = 0) from k = 15 on.
#[test]
fn example_4_1_closed_loop_coefficient() {
    let e = setup("ex4_1.toml");
    let t = e.p.tol;
    let outer = OuterLaw::Vertex(e.vc.clone());
    let nominal = e.p.system.model().nominal();
    let (a, b) = (&nominal.a, &nominal.b);
    let mut x = dvector![-2.0, 3.3284];
    let mut cs = Vec::new();
    for _ in 0..40 {
        let step =
            implicit_interpolating_control(&outer, &e.s.omega_max.set, &e.s.inner_gain, &x, &t)
                .unwrap();
        assert!(e.p.system.u().contains_point(&step.u, &t));
        cs.push(step.c);
        x = a * &x + b * &step.u;
        assert!(e.p.system.x().contains_point(&x, &t));
    }
    for w in cs.windows(2) {
        assert!(w[1] <= w[0] + 1e-9, "c* increased: {cs:?}");
    }
    let first_zero = cs.iter().position(|&c| c <= 1e-9).unwrap();
    assert_eq!(first_zero, 15, "c*(k) = {cs:?}");
}

/// Ex. 3.4: the four distinct vertex-control gains (3.53) (each appears on two opposite
/// simplices), with the book's C_N vertices (3.52).
#[test]
fn example_3_4_vertex_gains() {
    let p = load_problem(&example("ex3_4.toml")).unwrap();
    let t = p.tol;
    // C_N of (3.52), taken as printed: the example is about the vertex controller.
    let v = [
        [2.00, 1.00],
        [1.30, 1.70],
        [-0.10, 2.40],
        [-2.00, 3.03],
        [-2.00, -1.00],
        [-1.30, -1.70],
        [0.10, -2.40],
        [2.00, -3.03],
    ];
    let pts: Vec<DVector<f64>> = v.iter().map(|r| dvector![r[0], r[1]]).collect();
    let c_n: Polytope = icgen::geometry::convex_hull(&pts, &t).unwrap();
    let vc = vertex_control(&p.system, &c_n, &t).unwrap();
    assert_eq!(vc.cones.len(), 8);
    let printed = [
        [-0.25, -0.50],
        [-0.33, -0.33],
        [-0.21, -0.43],
        [-0.14, -0.42],
    ];
    for want in printed {
        let count = vc
            .gains
            .iter()
            .filter(|k| {
                (k[(0, 0)] - want[0]).abs() <= 0.006 && (k[(0, 1)] - want[1]).abs() <= 0.006
            })
            .count();
        assert_eq!(count, 2, "gain {want:?}: got {:?}", vc.gains);
    }
    // Vertex values are ±1 as printed in U_v.
    for (x, u) in vc.vertices.iter().zip(&vc.values) {
        assert!((u[0].abs() - 1.0).abs() < 1e-6, "u at {x:?} = {u}");
    }
}

/// Ex. 5.1 (robust, two model vertices): the printed control matrix U_v = [U_1 −U_1] at
/// V(C_N) = [V_1 −V_1], 27 regions before merging and 13 after as printed, the printed
/// laws, and the certificate.
///
/// LP (3.40) has a whole interval of optimal inputs at (±10, 0) (every u ∈ [−1, 0]
/// reaches μ* = 1 at (10, 0)); the tie rule (the input nearest K v) picks the book's −1.
/// Two lower facets of the Cayley polytope are not simplices and LP (4.10) has a face
/// of optimal splits over them; the paired pulling order triangulates them as mirror
/// images, so the law is odd like the book's (its second half is the first one negated).
/// Before both rules icgen had 14 regions here: u(10, 0) = 0 and a triangulation of the
/// negative half with four affine pieces instead of three.
#[test]
fn example_5_1_robust_explicit_law() {
    let e = setup("ex5_1.toml");
    let t = e.p.tol;
    let v1 = [
        [10.0, 0.0],
        [9.7, 1.5],
        [9.1, 3.0],
        [8.2, 4.5],
        [7.0, 6.0],
        [5.5, 7.5],
        [3.7, 9.0],
        [2.3, 10.0],
        [-10.0, 10.0],
    ];
    assert_eq!(e.vc.vertices.len(), 18);
    for (sign, v) in v1.iter().flat_map(|v| [(1.0, v), (-1.0, v)]) {
        let p = dvector![sign * v[0], sign * v[1]];
        let i =
            e.vc.vertices
                .iter()
                .position(|w| (w - &p).amax() < 1e-6)
                .unwrap_or_else(|| panic!("printed vertex {p:?}"));
        assert!(
            (e.vc.values[i][0] + sign).abs() < 1e-9,
            "U_v at {p:?}: {}",
            e.vc.values[i]
        );
    }
    assert_eq!(e.law.regions.len(), 27);
    let merged = e.law.merged(&t).unwrap();
    assert_eq!(merged.regions.len(), 13);
    let printed: [[f64; 3]; 6] = [
        [0.0, 0.0, 1.0],
        [-0.92, -1.25, 2.31],
        [-0.00, -0.20, 1.00],
        [0.17, -0.80, 2.72],
        [0.11, -0.56, 2.13],
        [-1.81, -0.81, 0.0],
    ];
    // Within one unit of the printed last digit: the book prints 2.13 where the exact
    // offset is 2.1354 (its other entries are rounded).
    for want in printed {
        let hit = merged.laws.iter().any(|l| {
            (l.f[(0, 0)] - want[0]).abs() <= 0.01
                && (l.f[(0, 1)] - want[1]).abs() <= 0.01
                && (l.g[0] - want[2]).abs() <= 0.01
        });
        assert!(hit, "printed law {want:?} not found");
    }
    assert!(verify(&e.law, &e.p.system, &t).unwrap().holds());
    assert!(verify(&merged, &e.p.system, &t).unwrap().holds());
    let outer = OuterLaw::Vertex(e.vc.clone());
    let mut rng = SplitMix64::new(5);
    let mut n = 0;
    while n < 10_000 {
        let x = dvector![rng.range(-10.0, 10.0), rng.range(-10.0, 10.0)];
        if !e.vc.set.contains_point(&x, &t) {
            continue;
        }
        n += 1;
        let ex = e.law.eval(&x, &t).unwrap();
        let im =
            implicit_interpolating_control(&outer, &e.s.omega_max.set, &e.s.inner_gain, &x, &t)
                .unwrap();
        assert!(
            (ex.coefficient.unwrap() - im.c).abs() <= 1e-7,
            "c* at {x:?}"
        );
        // Where the optimum is not unique the two inputs may differ; both must be
        // admissible and keep every successor in C_N.
        for u in [&ex.u, &im.u] {
            assert!(e.p.system.u().contains_point(u, &t));
            for v in e.p.system.model().vertices() {
                assert!(e.vc.set.max_violation(&(&v.a * &x + &v.b * u)) <= 1e-7);
            }
        }
    }
}

/// Ex. 4.3: two-level interpolation with the intermediate set C_4.
///
/// The book prints 8 vertices for C_4 (4.41) and gets 37 regions before merging and 19
/// after. icgen's C_4 has those 8 vertices and two more, (-9.7986, 1.9268) and
/// (-9.1072, 2.2615) (and their negatives), which lie outside the book's polygon. The
/// test proves the first one belongs to C_4 with an explicit admissible 4-step input
/// sequence into Ω_max (an LP over u_0..u_3, independent of the projection code), so
/// the book's C_4 is a strict subset and icgen's partition is finer: 45 regions before
/// merging, 23 after. The law is certified and equals the implicit two-level LPs.
#[test]
fn example_4_3_two_level() {
    use icgen::control::{explicit_two_level_law, implicit_two_level_control};
    use icgen::opt::lp;
    use icgen::sets::controlled_invariant_set;
    let e = setup("ex4_1.toml");
    let t = e.p.tol;
    let c4 = controlled_invariant_set(
        &e.p.system,
        &e.s.omega_max.set,
        4,
        &SetOptions::default(),
        &t,
    )
    .unwrap();
    let vc_s = vertex_control_towards(&e.p.system, &c4.set, &e.s.inner_gain, &t).unwrap();
    assert_eq!(vc_s.vertices.len(), 12);
    for v in [[10.0, -0.06], [-5.95, 2.72], [-7.71, 2.86], [-10.0, 1.78]] {
        for s in [1.0, -1.0] {
            let p = dvector![s * v[0], s * v[1]];
            assert!(
                vc_s.vertices.iter().any(|w| (w - &p).amax() < 6e-3),
                "book vertex {p:?}"
            );
        }
    }
    // Witness: x0 = (-9.7986, 1.9268) reaches Ω_max in 4 admissible steps.
    let nominal = e.p.system.model().nominal();
    let (a, b) = (&nominal.a, &nominal.b);
    let x0 = dvector![-9.79858, 1.92679];
    let steps = 4;
    let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
    let mut powers = vec![DMatrix::identity(2, 2)];
    for k in 1..=steps {
        let next = a * &powers[k - 1];
        powers.push(next);
    }
    for k in 1..=steps {
        // x_k = A^k x0 + Σ_{j<k} A^{k-1-j} B u_j must satisfy X (and Ω_max at k = 4).
        let set = if k == steps {
            e.s.omega_max.set.clone()
        } else {
            e.p.system.x().clone()
        };
        for (f, g) in set.rows() {
            let mut r = DVector::zeros(steps);
            for j in 0..k {
                r[j] = (f.transpose() * &powers[k - 1 - j] * b)[(0, 0)];
            }
            rows.push((r, g - (f.transpose() * &powers[k] * &x0)[(0, 0)]));
        }
    }
    for j in 0..steps {
        let mut r = DVector::zeros(steps);
        r[j] = 1.0;
        rows.push((r.clone(), 1.0));
        rows.push((-r, 1.0));
    }
    let am = DMatrix::from_fn(rows.len(), steps, |i, j| rows[i].0[j]);
    let bm = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1 + 1e-6));
    assert!(
        lp::minimize(&DVector::zeros(steps), &am, &bm, &t).is_ok(),
        "witness must be in C_4"
    );
    let law =
        explicit_two_level_law(&e.vc, &vc_s, &e.s.omega_max.set, &e.s.inner_gain, &t).unwrap();
    assert_eq!(law.regions.len(), 45);
    let merged = law.merged(&t).unwrap();
    assert_eq!(merged.regions.len(), 23);
    assert!(verify(&law, &e.p.system, &t).unwrap().holds());
    assert!(verify(&merged, &e.p.system, &t).unwrap().holds());
    let mut rng = SplitMix64::new(11);
    let mut n = 0;
    while n < 5_000 {
        let x = dvector![rng.range(-10.0, 10.0), rng.range(-5.0, 5.0)];
        if !e.vc.set.contains_point(&x, &t) {
            continue;
        }
        n += 1;
        let ex = law.eval(&x, &t).unwrap();
        let im =
            implicit_two_level_control(&e.vc, &vc_s, &e.s.omega_max.set, &e.s.inner_gain, &x, &t)
                .unwrap();
        assert!(
            (ex.coefficient.unwrap() - im.c).abs() <= 1e-7,
            "c at {x:?}: {} vs {}",
            ex.coefficient.unwrap(),
            im.c
        );
        assert!(
            (&ex.u - &im.u).amax() <= 1e-7,
            "u at {x:?}: {} vs {}",
            ex.u,
            im.u
        );
    }
}

/// Saturated outer controller (Ex. 2.4/2.6 plant, and Ex. 5.2 with its disturbance):
/// the explicit law with clamp-split pieces equals the implicit LP with
/// `c·sat(K_s r_v / c)`, and is certified.
#[test]
fn saturated_outer_explicit_equals_implicit() {
    saturated_equivalence("ex2_4.toml", 10.0, 10.0);
    saturated_equivalence("ex5_2.toml", 5.0, 5.0);
}

fn saturated_equivalence(file: &str, h1: f64, h2: f64) {
    use icgen::control::ProblemLaw;
    let p = load_problem(&example(file)).unwrap();
    let t = p.tol;
    let s = ProblemSets::compute(&p, &Silent).unwrap();
    let l = ProblemLaw::compute(&p, &s).unwrap();
    let law = l.unmerged.as_ref().unwrap();
    assert!(l.certificate.as_ref().unwrap().holds());
    let domain = l.outer.as_ref().unwrap().set().clone();
    let mut rng = SplitMix64::new(3);
    let mut n = 0;
    while n < 10_000 {
        let x = dvector![rng.range(-h1, h1), rng.range(-h2, h2)];
        if !domain.contains_point(&x, &t) {
            continue;
        }
        n += 1;
        let ex = law.eval(&x, &t).unwrap();
        let im = implicit_interpolating_control(
            l.outer.as_ref().unwrap(),
            &s.omega_max.set,
            &s.inner_gain,
            &x,
            &t,
        )
        .unwrap();
        assert!((ex.coefficient.unwrap() - im.c).abs() <= 1e-7, "c at {x:?}");
        assert!(
            (&ex.u - &im.u).amax() <= 1e-7,
            "u at {x:?}: {} vs {}",
            ex.u,
            im.u
        );
    }
}

/// Ch. 8 CSTR (4 model vertices, 2 inputs): the explicit law has the 11 regions of the
/// book's law, with the printed laws of Ω_max and of the regions where the vertex
/// control values are unique. In the remaining regions LP (3.40) has several optimal
/// control values at a vertex of C_9 (the optimal μ is attained on a segment of U), and
/// the book's solver picked another one; both laws are certified.
#[test]
fn cstr_explicit_law() {
    use icgen::control::ProblemLaw;
    let p = load_problem(&example("cstr.toml")).unwrap();
    let s = ProblemSets::compute(&p, &Silent).unwrap();
    let l = ProblemLaw::compute(&p, &s).unwrap();
    let law = l.explicit.as_ref().unwrap();
    assert_eq!(law.regions.len(), 11);
    assert!(l.certificate.as_ref().unwrap().holds());
    let printed: [([f64; 4], [f64; 2]); 5] = [
        ([-2.84, 0.04, 34.41, 0.52], [0.0, 0.0]),
        ([0.0, 0.0, 33.70, 0.53], [0.50, -0.13]),
        ([0.0, 0.0, 33.70, 0.53], [-0.50, 0.13]),
        ([0.0, 0.0, 0.0, 0.0], [-0.50, 1.00]),
        ([0.0, 0.0, 0.0, 0.0], [0.50, -1.00]),
    ];
    for (f, g) in printed {
        let hit = law.laws.iter().any(|l| {
            (l.f[(0, 0)] - f[0]).abs() <= 0.01
                && (l.f[(0, 1)] - f[1]).abs() <= 0.01
                && (l.f[(1, 0)] - f[2]).abs() <= 0.05
                && (l.f[(1, 1)] - f[3]).abs() <= 0.01
                && (l.g[0] - g[0]).abs() <= 0.01
                && (l.g[1] - g[1]).abs() <= 0.01
        });
        assert!(hit, "printed law {f:?} {g:?} not found in {:?}", law.laws);
    }
}

/// Sect. 7.2 (4 states, saturated global controller over Ω_s with 326 vertices): the
/// parametric LP (4.10) has the book's 945 cells — 944 lower facets of the Cayley
/// polytope, each with its own affine c*, and Ω_max — which the saturation of
/// `c·sat(K_s r_v / c)` splits into 971 regions, 967 after merging; the law is certified
/// and equals the implicit LP (c* and u, the split being unique on every cell) at random
/// states of Ω_s. (Its point-location tree is tested in `bst.rs`.)
#[test]
fn sect_7_2_explicit_law() {
    use icgen::control::ProblemLaw;
    let p = load_problem(&example("sect7_2.toml")).unwrap();
    let t = p.tol;
    let s = ProblemSets::compute(&p, &Silent).unwrap();
    let l = ProblemLaw::compute(&p, &s).unwrap();
    let unmerged = l.unmerged.as_ref().unwrap();
    let merged = l.explicit.as_ref().unwrap();
    let mut cells: Vec<(Vec<f64>, f64)> = Vec::new();
    for r in &unmerged.regions {
        let (a, b) = r.coefficient.as_ref().unwrap();
        let known = cells.iter().any(|(ca, cb)| {
            ca.iter().zip(a.iter()).all(|(x, y)| (x - y).abs() <= 1e-9) && (cb - b).abs() <= 1e-9
        });
        if !known {
            cells.push((a.iter().copied().collect(), *b));
        }
    }
    assert_eq!(cells.len(), 945);
    assert_eq!(unmerged.regions.len(), 971);
    assert_eq!(merged.regions.len(), 967);
    assert_eq!(merged.regions_before_merge, 971);
    assert_eq!(merged.laws.len(), 671);
    let certificate = l.certificate.as_ref().unwrap();
    assert!(certificate.holds(), "{:?}", certificate.violations);

    let domain = l.outer.as_ref().unwrap().set().clone();
    let verts = domain.vertices(&t).unwrap();
    let lo: Vec<f64> = (0..p.nx())
        .map(|i| verts.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min))
        .collect();
    let hi: Vec<f64> = (0..p.nx())
        .map(|i| verts.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max))
        .collect();
    let mut rng = SplitMix64::new(72);
    let mut n = 0;
    while n < 3000 {
        let x = DVector::from_fn(p.nx(), |i, _| rng.range(lo[i], hi[i]));
        if !domain.contains_point(&x, &t) {
            continue;
        }
        n += 1;
        let im = implicit_interpolating_control(
            l.outer.as_ref().unwrap(),
            &s.omega_max.set,
            &s.inner_gain,
            &x,
            &t,
        )
        .unwrap();
        for law in [unmerged, merged] {
            let ex = law.eval(&x, &t).unwrap();
            assert!(
                (&ex.u - &im.u).amax() <= 1e-7,
                "u at {x:?}: {} vs {}",
                ex.u,
                im.u
            );
        }
        let c = unmerged.eval(&x, &t).unwrap().coefficient.unwrap();
        assert!((c - im.c).abs() <= 1e-7, "c* at {x:?}: {c} vs {}", im.c);
    }
}

/// `|u(x) + u(−x)|` and `|c*(x) − c*(−x)|` at `points` (both in the domain), the
/// largest of each.
fn odd_defect(law: &PwaLaw, points: &[DVector<f64>], t: &icgen::Tol) -> (f64, f64) {
    let (mut du, mut dc) = (0.0f64, 0.0f64);
    for x in points {
        let a = law
            .eval(x, t)
            .unwrap_or_else(|| panic!("{x:?} not located"));
        let b = law
            .eval(&-x, t)
            .unwrap_or_else(|| panic!("{:?} not located", -x));
        du = du.max((&a.u + &b.u).amax());
        if let (Some(ca), Some(cb)) = (a.coefficient, b.coefficient) {
            dc = dc.max((ca - cb).abs());
        }
    }
    (du, dc)
}

/// 10,000 random states of the domain and every region vertex of the unmerged law.
fn states_of(law: &PwaLaw, seed: u64, t: &icgen::Tol) -> Vec<DVector<f64>> {
    let verts = law.domain.vertices(t).unwrap();
    let n = law.nx;
    let lo: Vec<f64> = (0..n)
        .map(|i| verts.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min))
        .collect();
    let hi: Vec<f64> = (0..n)
        .map(|i| verts.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max))
        .collect();
    let mut rng = SplitMix64::new(seed);
    let mut points = Vec::new();
    while points.len() < 10_000 {
        let x = DVector::from_fn(n, |i, _| rng.range(lo[i], hi[i]));
        if law.domain.contains_point(&x, t) {
            points.push(x);
        }
    }
    points.extend(law.regions.iter().flat_map(|r| r.vertices.iter().cloned()));
    points
}

/// Ex. 4.1/4.2 and Ex. 5.1 are symmetric under x → −x, and so are their laws: the
/// vertex values, the unmerged explicit law and the merged law as emitted are odd (and
/// c* even) at random states and at every region vertex, up to rounding.
#[test]
fn symmetric_book_examples_have_odd_laws() {
    use icgen::testing::Pipeline;
    for file in ["ex4_1.toml", "ex5_1.toml"] {
        let run = Pipeline::run(&example(file));
        let t = run.problem.tol;
        let Some(OuterLaw::Vertex(vc)) = &run.law.outer else {
            panic!("{file}: vertex outer controller expected")
        };
        let sigma = vc.mirror.as_ref().expect("a symmetric problem");
        for (i, &j) in sigma.iter().enumerate() {
            assert!((&vc.vertices[i] + &vc.vertices[j]).amax() < 1e-9);
            assert!(
                (&vc.values[i] + &vc.values[j]).amax() == 0.0,
                "{file}: vertex {i}"
            );
        }
        let unmerged = run.law.unmerged.as_ref().unwrap();
        let merged = run.law.explicit.as_ref().unwrap();
        let points = states_of(unmerged, 19, &t);
        for law in [unmerged, merged] {
            let (du, dc) = odd_defect(law, &points, &t);
            assert!(
                du <= 1e-9 && dc <= 1e-9,
                "{file}: u defect {du:e}, c* defect {dc:e}"
            );
        }
        // Vertex control alone is odd too.
        for x in &points {
            let (a, b) = (vc.eval(x, &t).unwrap(), vc.eval(&-x, &t).unwrap());
            assert!((a + b).amax() <= 1e-9, "{file}: vertex control at {x:?}");
        }
    }
}

/// Random plants that are symmetric by construction (X, U and W symmetric about the
/// origin, 2 and 3 states, one or two model vertices): the vertex controller over C_N
/// and the explicit interpolating law are odd. In three states the facets of C_N and
/// the lower facets of the Cayley polytope are polygons and polyhedra with many
/// vertices, so the mirrored triangulation is exercised.
#[test]
fn random_symmetric_plants_have_odd_laws() {
    use icgen::model::{lqr, spectral_radius};
    use icgen::sets::{controlled_invariant_set, omega_max};
    use icgen::testing::system;
    let t = icgen::Tol::default();
    let mut checked = [0usize; 2];
    for seed in 0..200u64 {
        let n = 2 + (seed % 2) as usize;
        if checked[n - 2] >= 3 {
            continue;
        }
        let mut rng = SplitMix64::new(seed);
        let a0 = DMatrix::from_fn(n, n, |_, _| rng.range(-1.0, 1.0));
        let a0 = &a0 * (rng.range(0.9, 1.2) / spectral_radius(&a0).max(1e-3));
        let b0 = DMatrix::from_fn(n, 1, |_, _| rng.range(-1.0, 1.0));
        let Ok(k) = lqr(
            &a0,
            &b0,
            &DMatrix::identity(n, n),
            &DMatrix::identity(1, 1),
            &t,
        ) else {
            continue;
        };
        let k = k.k;
        let mut pairs = vec![(a0.clone(), b0.clone())];
        if rng.below(2) == 1 {
            let da = DMatrix::from_fn(n, n, |_, _| rng.range(-0.02, 0.02));
            pairs.push((&a0 + da, &b0 * rng.range(0.9, 1.1)));
        }
        if pairs
            .iter()
            .any(|(a, b)| spectral_radius(&(a + b * &k)) > 0.9)
        {
            continue;
        }
        // X: a box with two random pairs of opposite rows; U: a box; W: a small box.
        let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
        for i in 0..n {
            let e = DVector::from_fn(n, |j, _| if i == j { 1.0 } else { 0.0 });
            rows.push((e.clone(), 5.0));
            rows.push((-e, 5.0));
        }
        for _ in 0..2 {
            let a = rng.unit_vector(n);
            let b = rng.range(3.0, 6.0);
            rows.push((a.clone(), b));
            rows.push((-a, b));
        }
        let x = Polytope::try_new(
            DMatrix::from_fn(rows.len(), n, |i, j| rows[i].0[j]),
            DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1)),
            &t,
        )
        .unwrap();
        let u = Polytope::from_box(&[-1.0], &[1.0]).unwrap();
        let w = (rng.below(2) == 1).then(|| {
            (
                DMatrix::identity(n, n),
                Polytope::from_box(&vec![-0.01; n], &vec![0.01; n]).unwrap(),
            )
        });
        let sys = system(&pairs, &x, &u, w);
        let opts = SetOptions::default();
        let Ok(om) = omega_max(&sys, &k, &opts, &t) else {
            continue;
        };
        let Ok(c) = controlled_invariant_set(&sys, &om.set, 2, &opts, &t) else {
            continue;
        };
        let Ok(vc) = vertex_control_towards(&sys, &c.set, &k, &t) else {
            continue;
        };
        let Ok(law) = explicit_interpolating_law(&vc, &om.set, &k, &t) else {
            continue;
        };
        let sigma = vc
            .mirror
            .as_ref()
            .unwrap_or_else(|| panic!("seed {seed}: not detected as symmetric"));
        for (i, &j) in sigma.iter().enumerate() {
            assert!((&vc.values[i] + &vc.values[j]).amax() == 0.0, "seed {seed}");
        }
        let points = states_of(&law, seed, &t);
        let (du, dc) = odd_defect(&law, &points, &t);
        assert!(
            du <= 1e-8 && dc <= 1e-8,
            "seed {seed} (n = {n}): u defect {du:e}, c* defect {dc:e}"
        );
        let (du, _) = odd_defect(&law.merged(&t).unwrap(), &points, &t);
        assert!(du <= 1e-8, "seed {seed} merged: u defect {du:e}");
        assert!(verify(&law, &sys, &t).unwrap().holds(), "seed {seed}");
        checked[n - 2] += 1;
    }
    assert_eq!(checked, [3, 3], "too few random plants got a law");
}
