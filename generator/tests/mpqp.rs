//! The multiparametric QP: hand cases with known breakpoints, random small problems
//! checked point by point against the QP solver and by volume against the feasible
//! parameter set, degenerate problems (duplicate rows, more active rows than variables,
//! weakly active rows), the caps, and bad data.

use std::time::Instant;

use icgen::geometry::Location;
use icgen::opt::mpqp::{self, CriticalRegion, MpqpError, MpqpOptions, MultiparametricQp};
use icgen::opt::qp;
use icgen::opt::SolverError;
use icgen::testing::SplitMix64;
use icgen::{Polytope, Tol};
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

fn box_set(p: usize, r: f64) -> (DMatrix<f64>, DVector<f64>) {
    let mut a = DMatrix::zeros(2 * p, p);
    for i in 0..p {
        a[(i, i)] = 1.0;
        a[(p + i, i)] = -1.0;
    }
    (a, DVector::from_element(2 * p, r))
}

fn regions(problem: &MultiparametricQp) -> Vec<CriticalRegion> {
    mpqp::critical_regions(problem, &MpqpOptions::default(), &Tol::default()).unwrap()
}

/// `[lo, hi]` of a one-dimensional region.
fn interval(p: &Polytope) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..p.n_rows() {
        let (a, b) = p.row(k);
        if a[0] > 0.0 {
            hi = hi.min(b / a[0]);
        } else {
            lo = lo.max(b / a[0]);
        }
    }
    (lo, hi)
}

#[test]
fn one_parameter_box() {
    // min ½z² - θz s.t. -1 <= z <= 1, θ ∈ [-2, 2]: z = clamp(θ), breakpoints ±1.
    let problem = MultiparametricQp {
        h: dmatrix![1.0],
        f_theta: dmatrix![-1.0],
        f: dvector![0.0],
        g: dmatrix![1.0; -1.0],
        w: dvector![1.0, 1.0],
        s: DMatrix::zeros(2, 1),
        theta_set: box_set(1, 2.0),
    };
    let r = regions(&problem);
    let active: Vec<&[usize]> = r.iter().map(|c| c.active.as_slice()).collect();
    assert_eq!(active, vec![&[][..], &[0][..], &[1][..]]);
    let close =
        |(lo, hi): (f64, f64), (l, h): (f64, f64)| (lo - l).abs() < 1e-12 && (hi - h).abs() < 1e-12;
    assert!(close(interval(&r[0].polytope), (-1.0, 1.0)));
    assert!(close(interval(&r[1].polytope), (1.0, 2.0)));
    assert!(close(interval(&r[2].polytope), (-2.0, -1.0)));
    assert!((r[0].z_gain[(0, 0)] - 1.0).abs() < 1e-14 && r[0].z_offset[0].abs() < 1e-14);
    assert!(r[1].z_gain[(0, 0)].abs() < 1e-14 && (r[1].z_offset[0] - 1.0).abs() < 1e-14);
    assert!(r[2].z_gain[(0, 0)].abs() < 1e-14 && (r[2].z_offset[0] + 1.0).abs() < 1e-14);
    // λ_0 = θ - 1 on [1, 2].
    assert!((r[1].duals(&dvector![1.5]) - dvector![0.5, 0.0]).amax() < 1e-14);
}

#[test]
fn one_parameter_two_variables() {
    // min ½|z|² - θ(z1 + 2 z2) s.t. z1 <= 1, z2 <= 1, z1 + z2 <= 1.8, θ ∈ [-2, 2]:
    // z = θ(1, 2) up to θ = 0.5, (θ, 1) up to 0.8, then (0.8, 1) with λ = (0, θ - 0.2, θ - 0.8).
    let problem = MultiparametricQp {
        h: DMatrix::identity(2, 2),
        f_theta: dmatrix![-1.0; -2.0],
        f: dvector![0.0, 0.0],
        g: dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0],
        w: dvector![1.0, 1.0, 1.8],
        s: DMatrix::zeros(3, 1),
        theta_set: box_set(1, 2.0),
    };
    let r = regions(&problem);
    let active: Vec<&[usize]> = r.iter().map(|c| c.active.as_slice()).collect();
    assert_eq!(active, vec![&[][..], &[1][..], &[1, 2][..]]);
    let expect = [(-2.0, 0.5), (0.5, 0.8), (0.8, 2.0)];
    for (c, (lo, hi)) in r.iter().zip(expect) {
        let (l, h) = interval(&c.polytope);
        assert!(
            (l - lo).abs() < 1e-12 && (h - hi).abs() < 1e-12,
            "{:?}: [{l}, {h}]",
            c.active
        );
    }
    assert!((r[1].z(&dvector![0.7]) - dvector![0.7, 1.0]).amax() < 1e-14);
    assert!((r[2].z(&dvector![1.5]) - dvector![0.8, 1.0]).amax() < 1e-14);
    assert!((r[2].duals(&dvector![1.5]) - dvector![0.0, 1.3, 0.7]).amax() < 1e-14);
}

/// A random strictly convex mpQP with p parameters, n variables and m rows, feasible
/// at θ = 0 (w > 0), over the box [-1, 1]^p.
fn random_mpqp(rng: &mut SplitMix64, p: usize, n: usize, m: usize) -> MultiparametricQp {
    let b = DMatrix::from_fn(n, n, |_, _| rng.normal());
    let h = b.transpose() * &b + DMatrix::identity(n, n) * rng.range(0.1, 1.0);
    MultiparametricQp {
        h,
        f_theta: DMatrix::from_fn(n, p, |_, _| 2.0 * rng.normal()),
        f: DVector::from_fn(n, |_, _| 0.5 * rng.normal()),
        g: DMatrix::from_fn(m, n, |_, _| rng.normal()),
        w: DVector::from_fn(m, |_, _| rng.range(0.2, 1.5)),
        s: DMatrix::from_fn(m, p, |_, _| 0.7 * rng.normal()),
        theta_set: box_set(p, 1.0),
    }
}

/// The feasible parameter set: the projection of `{(z, θ) : G z - S θ <= w, θ ∈ Θ}`.
fn feasible_parameters(problem: &MultiparametricQp, tol: &Tol) -> Polytope {
    let (n, p, m) = (problem.f.len(), problem.n_params(), problem.g.nrows());
    let (at, bt) = &problem.theta_set;
    let q = at.nrows();
    let mut a = DMatrix::zeros(m + q, n + p);
    a.view_mut((0, 0), (m, n)).copy_from(&problem.g);
    a.view_mut((0, n), (m, p)).copy_from(&-&problem.s);
    a.view_mut((m, n), (q, p)).copy_from(at);
    let mut b = DVector::zeros(m + q);
    b.rows_mut(0, m).copy_from(&problem.w);
    b.rows_mut(m, q).copy_from(bt);
    let keep: Vec<usize> = (n..n + p).collect();
    Polytope::try_new(a, b, tol)
        .unwrap()
        .project(&keep, tol)
        .unwrap()
}

/// Checks a partition against the QP at `samples` random parameters and by volume:
/// the QP is feasible exactly where some region contains θ, at most one region has θ
/// in its interior, and every region containing θ gives the QP's optimiser; the region
/// volumes add up to the feasible parameter set's. Returns the summed volume.
fn check_partition(
    problem: &MultiparametricQp,
    regions: &[CriticalRegion],
    rng: &mut SplitMix64,
    samples: usize,
) -> f64 {
    check_points(problem, regions, rng, samples);
    let tol = Tol::default();
    let total: f64 = regions
        .iter()
        .map(|r| r.polytope.volume(&tol).unwrap())
        .sum();
    let feasible = feasible_parameters(problem, &tol).volume(&tol).unwrap();
    assert!(
        (total - feasible).abs() <= 1e-6 * feasible.max(1e-12),
        "regions add up to {total}, the feasible parameter set has {feasible}"
    );
    for r in regions {
        assert!(
            r.polytope.volume(&tol).unwrap() > 0.0,
            "region {:?} has no volume",
            r.active
        );
    }
    total
}

/// The point checks of [`check_partition`], at parameters uniform in Θ's bounding box
/// (Θ must be a box, as `box_set` builds).
fn check_points(
    problem: &MultiparametricQp,
    regions: &[CriticalRegion],
    rng: &mut SplitMix64,
    samples: usize,
) {
    let tol = Tol::default();
    let loose = Tol::builder().feasibility(1e-7).build().unwrap();
    let p = problem.n_params();
    let radius: Vec<f64> = (0..p).map(|i| problem.theta_set.1[i]).collect();
    assert!(
        regions.windows(2).all(|w| w[0].active < w[1].active),
        "not sorted"
    );
    for _ in 0..samples {
        let theta = DVector::from_fn(p, |i, _| rng.range(-radius[i], radius[i]));
        let mut inside = 0;
        let mut containing = Vec::new();
        for r in regions {
            match r.polytope.locate(&theta, &loose) {
                Location::Inside => {
                    inside += 1;
                    containing.push(r);
                }
                Location::Boundary => containing.push(r),
                Location::Outside => {}
            }
        }
        assert!(inside <= 1, "θ = {theta} lies inside {inside} regions");
        match qp::solve(&problem.at(&theta), &tol) {
            Ok(s) => {
                assert!(
                    !containing.is_empty(),
                    "the QP is feasible at θ = {theta} but no region contains it"
                );
                for r in containing {
                    let z = r.z(&theta);
                    let err = (&z - &s.z).amax();
                    assert!(
                        err <= 1e-6 * (1.0 + s.z.amax()),
                        "region {:?} at θ = {theta}: z off by {err}",
                        r.active
                    );
                }
            }
            Err(SolverError::Infeasible) => {
                assert_eq!(
                    inside, 0,
                    "the QP is infeasible at θ = {theta} inside a region"
                );
            }
            Err(e) => panic!("QP at {theta}: {e}"),
        }
    }
}

#[test]
fn random_problems_cover_the_feasible_set() {
    let mut seen_regions = 0;
    for seed in 0..24u64 {
        let mut rng = SplitMix64::new(0x6d70_7170 ^ seed);
        let p = 2 + (seed % 2) as usize;
        let n = 2 + rng.below(5);
        let m = 4 + rng.below(9);
        let problem = random_mpqp(&mut rng, p, n, m);
        let r = regions(&problem);
        seen_regions += r.len();
        check_partition(&problem, &r, &mut rng, 300);
    }
    assert!(
        seen_regions > 24 * 3,
        "only {seen_regions} regions in 24 problems"
    );
}

#[test]
fn duplicate_rows_give_the_same_partition() {
    for seed in 0..12u64 {
        let mut rng = SplitMix64::new(0xd0b1e ^ seed);
        let p = 2 + (seed % 2) as usize;
        let n = 2 + rng.below(4);
        let m = 4 + rng.below(6);
        let base = random_mpqp(&mut rng, p, n, m);
        // Every row repeated: once exactly, every other row also scaled by 2.5.
        let mut rows: Vec<(usize, f64)> = Vec::new();
        for i in 0..m {
            rows.push((i, 1.0));
            rows.push((i, 1.0));
            if i % 2 == 0 {
                rows.push((i, 2.5));
            }
        }
        let pick = |x: &DMatrix<f64>| {
            DMatrix::from_fn(rows.len(), x.ncols(), |k, j| x[(rows[k].0, j)] * rows[k].1)
        };
        let problem = MultiparametricQp {
            g: pick(&base.g),
            w: DVector::from_fn(rows.len(), |k, _| base.w[rows[k].0] * rows[k].1),
            s: pick(&base.s),
            ..base.clone()
        };
        let plain = regions(&base);
        let dup = regions(&problem);
        assert_eq!(plain.len(), dup.len(), "seed {seed}");
        let v_plain = check_partition(&base, &plain, &mut rng, 150);
        let v_dup = check_partition(&problem, &dup, &mut rng, 150);
        assert!((v_plain - v_dup).abs() < 1e-9 * v_plain);
        // The same laws: each region of the duplicated problem is one of the plain ones.
        for r in &dup {
            let original: Vec<usize> = r.active.iter().map(|&k| rows[k].0).collect();
            let twin = plain
                .iter()
                .find(|c| c.active == original)
                .expect("no twin region");
            assert!(
                (&twin.z_gain - &r.z_gain).amax() < 1e-9
                    && (&twin.z_offset - &r.z_offset).amax() < 1e-9
            );
        }
    }
}

#[test]
fn primal_degenerate_vertex_for_every_parameter() {
    // min ½|z|² - θᵀz s.t. z1 <= 1, z2 <= 1, z1 + z2 <= 2, θ ∈ [-3, 3]²: for θ > (1, 1)
    // all three rows are active at z = (1, 1), one more than the variables.
    let problem = MultiparametricQp {
        h: DMatrix::identity(2, 2),
        f_theta: -DMatrix::identity(2, 2),
        f: dvector![0.0, 0.0],
        g: dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0],
        w: dvector![1.0, 1.0, 2.0],
        s: DMatrix::zeros(3, 2),
        theta_set: box_set(2, 3.0),
    };
    let r = regions(&problem);
    let total = check_partition(&problem, &r, &mut SplitMix64::new(7), 400);
    assert!((total - 36.0).abs() < 1e-9);
    // The quadrant θ > (1, 1) is split in two by the perturbation, never overlapped.
    assert_eq!(
        r.len(),
        5,
        "{:?}",
        r.iter().map(|c| &c.active).collect::<Vec<_>>()
    );
    // Random problems with rows that are sums of others (LICQ fails on whole regions).
    for seed in 0..10u64 {
        let mut rng = SplitMix64::new(0x5e ^ seed);
        let p = 2;
        let n = 2 + rng.below(3);
        let m = 4 + rng.below(4);
        let base = random_mpqp(&mut rng, p, n, m);
        let m = base.g.nrows();
        let extra = [(0, 1), (1, 2), (0, 2)];
        let mut g = base.g.clone().resize_vertically(m + 3, 0.0);
        let mut w = base.w.clone().resize_vertically(m + 3, 0.0);
        let mut s = base.s.clone().resize_vertically(m + 3, 0.0);
        for (k, &(i, j)) in extra.iter().enumerate() {
            let gi = base.g.row(i) + base.g.row(j);
            g.set_row(m + k, &gi);
            w[m + k] = base.w[i] + base.w[j];
            let si = base.s.row(i) + base.s.row(j);
            s.set_row(m + k, &si);
        }
        let problem = MultiparametricQp { g, w, s, ..base };
        let r = regions(&problem);
        check_partition(&problem, &r, &mut rng, 300);
    }
}

#[test]
fn weakly_active_row_everywhere() {
    // min ½|z - θ|² s.t. z1 <= θ1, z2 <= 0.5: z = (θ1, min(θ2, ½)); the first row is
    // active with a zero multiplier for every θ.
    let problem = MultiparametricQp {
        h: DMatrix::identity(2, 2),
        f_theta: -DMatrix::identity(2, 2),
        f: dvector![0.0, 0.0],
        g: dmatrix![1.0, 0.0; 0.0, 1.0],
        w: dvector![0.0, 0.5],
        s: dmatrix![1.0, 0.0; 0.0, 0.0],
        theta_set: box_set(2, 1.0),
    };
    let r = regions(&problem);
    assert_eq!(r.len(), 2);
    let total = check_partition(&problem, &r, &mut SplitMix64::new(3), 300);
    assert!((total - 4.0).abs() < 1e-9);
}

#[test]
fn equality_as_two_opposite_rows() {
    // z1 = θ1 written as z1 <= θ1, -z1 <= -θ1 (no interior in (z, θ)), and z2 <= 0.5,
    // z1 + z2 <= 1: min ½|z|² - 2 θ2 z2.
    let problem = MultiparametricQp {
        h: DMatrix::identity(2, 2),
        f_theta: dmatrix![0.0, 0.0; 0.0, -2.0],
        f: dvector![0.0, 0.0],
        g: dmatrix![1.0, 0.0; -1.0, 0.0; 0.0, 1.0; 1.0, 1.0],
        w: dvector![0.0, 0.0, 0.5, 1.0],
        s: dmatrix![1.0, 0.0; -1.0, 0.0; 0.0, 0.0; 0.0, 0.0],
        theta_set: box_set(2, 1.0),
    };
    let r = regions(&problem);
    assert!(!r.is_empty());
    let total = check_partition(&problem, &r, &mut SplitMix64::new(9), 400);
    assert!((total - 4.0).abs() < 1e-9);
}

#[test]
fn infeasible_and_unconstrained_problems() {
    // No θ ∈ [-1, 1] makes z <= θ - 5 and -z <= 0 feasible: no regions.
    let problem = MultiparametricQp {
        h: dmatrix![1.0],
        f_theta: dmatrix![0.0],
        f: dvector![0.0],
        g: dmatrix![1.0; -1.0],
        w: dvector![-5.0, 0.0],
        s: dmatrix![1.0; 0.0],
        theta_set: box_set(1, 1.0),
    };
    assert!(regions(&problem).is_empty());
    // No rows: one region, Θ, with z = -H⁻¹(Fθ + f).
    let problem = MultiparametricQp {
        h: dmatrix![2.0, 0.0; 0.0, 1.0],
        f_theta: dmatrix![1.0, 0.0; 0.0, 1.0],
        f: dvector![1.0, 0.0],
        g: DMatrix::zeros(0, 2),
        w: DVector::zeros(0),
        s: DMatrix::zeros(0, 2),
        theta_set: box_set(2, 1.0),
    };
    let r = regions(&problem);
    assert_eq!(r.len(), 1);
    assert!((r[0].z(&dvector![1.0, 2.0]) - dvector![-1.0, -2.0]).amax() < 1e-14);
    assert!((r[0].polytope.volume(&Tol::default()).unwrap() - 4.0).abs() < 1e-12);
}

#[test]
fn caps_give_their_errors() {
    let mut rng = SplitMix64::new(11);
    let problem = random_mpqp(&mut rng, 2, 4, 10);
    let all = regions(&problem);
    assert!(all.len() > 3, "{} regions", all.len());
    let options = MpqpOptions {
        max_regions: 3,
        ..MpqpOptions::default()
    };
    match mpqp::critical_regions(&problem, &options, &Tol::default()) {
        Err(
            e @ MpqpError::RegionCap {
                cap: 3, found: 4, ..
            },
        ) => {
            assert!(
                e.to_string().contains("more than 3 critical regions"),
                "{e}"
            );
        }
        other => panic!("expected the region cap, got {other:?}"),
    }
    let options = MpqpOptions {
        max_explored: 5,
        ..MpqpOptions::default()
    };
    match mpqp::critical_regions(&problem, &options, &Tol::default()) {
        Err(e @ MpqpError::ExploredCap { cap: 5, .. }) => {
            assert!(e.to_string().contains("more than 5 working sets"), "{e}");
        }
        other => panic!("expected the explored cap, got {other:?}"),
    }
}

#[test]
fn bad_data_is_named() {
    let good = MultiparametricQp {
        h: dmatrix![1.0],
        f_theta: dmatrix![-1.0],
        f: dvector![0.0],
        g: dmatrix![1.0; -1.0],
        w: dvector![1.0, 1.0],
        s: DMatrix::zeros(2, 1),
        theta_set: box_set(1, 2.0),
    };
    let msg = |p: &MultiparametricQp| match mpqp::critical_regions(
        p,
        &MpqpOptions::default(),
        &Tol::default(),
    ) {
        Err(MpqpError::BadData(m)) => m,
        other => panic!("expected BadData, got {other:?}"),
    };
    let mut p = good.clone();
    p.h = dmatrix![-1.0];
    assert!(msg(&p).contains("not positive definite"));
    let mut p = good.clone();
    p.theta_set = (dmatrix![1.0], dvector![1.0]);
    assert!(msg(&p).contains("unbounded"));
    let mut p = good.clone();
    p.s = DMatrix::zeros(2, 2);
    assert!(msg(&p).contains("S 2x1"));
    let mut p = good;
    p.w[1] = f64::NAN;
    assert!(msg(&p).contains("non-finite"));
}

/// The condensed MPC problem of the double integrator of the book's Ex. 4.1,
/// `x+ = [1 1; 0 1] x + [1; 0.3] u`, horizon N: |u| <= 1, |x1| <= 10, |x2| <= 5 on
/// x_1..x_N, stage cost `xᵀx + u²`, terminal weight the identity or (`lqr_terminal`)
/// the LQR cost matrix; θ = x_0 ∈ X.
fn double_integrator_mpc(horizon: usize, lqr_terminal: bool) -> MultiparametricQp {
    let a = dmatrix![1.0, 1.0; 0.0, 1.0];
    let b = dvector![1.0, 0.3];
    let nn = horizon;
    let terminal = if lqr_terminal {
        riccati(&a, &b)
    } else {
        DMatrix::identity(2, 2)
    };
    // x_k = Φ_k x0 + Γ_k u with Φ_k = A^k, Γ_k = [A^(k-1) B, …, B, 0, …].
    let mut phi = vec![DMatrix::identity(2, 2)];
    for k in 0..nn {
        let next = &a * &phi[k];
        phi.push(next);
    }
    let gamma = |k: usize| {
        let mut g = DMatrix::zeros(2, nn);
        for i in 0..k {
            g.set_column(i, &(&phi[k - 1 - i] * &b));
        }
        g
    };
    // J = uᵀ(I + ΣΓᵀWΓ)u + 2 x0ᵀ ΣΦᵀWΓ u + const = ½uᵀH u + (F x0)ᵀu + const.
    let mut h = DMatrix::identity(nn, nn);
    let mut f_theta = DMatrix::zeros(nn, 2);
    for (k, phi_k) in phi.iter().enumerate().skip(1) {
        let gk = gamma(k);
        let weight = if k == nn {
            terminal.clone()
        } else {
            DMatrix::identity(2, 2)
        };
        h += gk.transpose() * &weight * &gk;
        f_theta += gk.transpose() * &weight * phi_k;
    }
    let m = 2 * nn + 4 * nn;
    let mut g = DMatrix::zeros(m, nn);
    let mut w = DVector::zeros(m);
    let mut s = DMatrix::zeros(m, 2);
    for i in 0..nn {
        g[(2 * i, i)] = 1.0;
        g[(2 * i + 1, i)] = -1.0;
        w[2 * i] = 1.0;
        w[2 * i + 1] = 1.0;
    }
    let bounds = [10.0, 5.0];
    for (k, phi_k) in phi.iter().enumerate().skip(1) {
        let gk = gamma(k);
        for (c, bound) in bounds.iter().enumerate() {
            for (sign, off) in [(1.0, 0), (-1.0, 1)] {
                let row = 2 * nn + 4 * (k - 1) + 2 * c + off;
                g.set_row(row, &(gk.row(c) * sign));
                w[row] = *bound;
                s.set_row(row, &(phi_k.row(c) * -sign));
            }
        }
    }
    MultiparametricQp {
        h: h * 2.0,
        f_theta: f_theta * 2.0,
        f: DVector::zeros(nn),
        g,
        w,
        s,
        theta_set: (
            dmatrix![1.0, 0.0; 0.0, 1.0; -1.0, 0.0; 0.0, -1.0],
            dvector![10.0, 5.0, 10.0, 5.0],
        ),
    }
}

/// The LQR cost matrix for Q = I, R = 1 by the Riccati recursion, to convergence.
fn riccati(a: &DMatrix<f64>, b: &DVector<f64>) -> DMatrix<f64> {
    let mut p = DMatrix::<f64>::identity(2, 2);
    for _ in 0..10_000 {
        let pb = &p * b;
        let gain = (b.transpose() * &p * a) / (1.0 + b.dot(&pb));
        let next = DMatrix::identity(2, 2) + a.transpose() * &p * a - (a.transpose() * &pb) * gain;
        if (&next - &p).amax() <= 1e-13 * p.amax() {
            return next;
        }
        p = next;
    }
    panic!("the Riccati recursion did not converge in 10000 steps");
}

#[test]
fn mpc_partitions_cover_their_feasible_sets() {
    for (horizon, lqr_terminal) in [(4, false), (14, true)] {
        let problem = double_integrator_mpc(horizon, lqr_terminal);
        let r = regions(&problem);
        assert!(r.len() > 5);
        check_points(&problem, &r, &mut SplitMix64::new(horizon as u64), 2000);
        let tol = Tol::default();
        let total: f64 = r.iter().map(|c| c.polytope.volume(&tol).unwrap()).sum();
        let feasible = feasible_parameters(&problem, &tol).volume(&tol).unwrap();
        assert!(
            (total - feasible).abs() <= 1e-6 * feasible,
            "{total} vs {feasible}"
        );
    }
}

/// Prints the time of the largest problems; never asserts on time.
#[test]
#[ignore]
fn speed() {
    for lqr_terminal in [false, true] {
        for horizon in [5, 10, 14, 20] {
            let problem = double_integrator_mpc(horizon, lqr_terminal);
            let start = Instant::now();
            let r = regions(&problem);
            println!(
                "Ex. 4.1 MPC, horizon {horizon} ({} variables, {} rows, terminal weight {}): \
                 {} regions in {:.3} s",
                problem.f.len(),
                problem.g.nrows(),
                if lqr_terminal { "LQR" } else { "I" },
                r.len(),
                start.elapsed().as_secs_f64()
            );
        }
    }
    let mut rng = SplitMix64::new(99);
    let problem = random_mpqp(&mut rng, 3, 6, 12);
    let start = Instant::now();
    let r = regions(&problem);
    println!(
        "random mpQP p=3 n=6 m=12: {} regions in {:.3} s",
        r.len(),
        start.elapsed().as_secs_f64()
    );
}
