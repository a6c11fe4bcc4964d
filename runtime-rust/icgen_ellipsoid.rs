// icgen runtime ellipsoid kernel (Rust): implicit interpolating control over the convex
// hull of invariant ellipsoids, the decomposition (4.94)/(5.87) solved online by a dual
// log-barrier method (or, for two ellipsoids, by a scalar root-finding on λ_2). `no_std`, no `unsafe`, no heap, no recursion, no global mutable
// state, no workspace; every loop is bounded by a compile-time constant.
//
// This file is written once by hand and copied verbatim into every emitted `<prefix>.rs`
// of an interpolation over ellipsoids, after the tables. It mirrors
// `runtime-c/icgen_ellipsoid.c` step by step (same operations in the same order, so both
// round alike); the header of that file explains the problem, the method (that of
// icgen's in-process `EllipsoidHull::embedded_decompose`), the input and the fallbacks.
// The including module provides:
//
//   Real                      f64
//   NX, NU, S                 state and input dimensions, the controllers (S >= 2)
//   MAX_STEPS, MAX_HALVINGS, TAU_START, GROWTH, TAU_MAX, CENTRED, FINAL_CENTRED,
//   INFEASIBLE_MARGIN         the method's constants
//   OUT_OF_DOMAIN_SAFE        true: outside the domain SAFE_INPUT; false: the last
//                             controller alone, clamped into U
//   EL_P, EL_L_INV            P_i and L_i⁻¹ (P_i = L_i L_iᵀ), normalised
//   GAINS, SATURATED          K_1 .. K_S (normalised) and which are saturated
//   X_UNIT_INV, U_UNIT        1 / S_x and S_u
//   U_LOWER, U_UPPER          the box U (normalised; a polytopic U: its bounding box)
//   U_ROWS, U_RHS             the rows of a polytopic U (none for a box U), unit norm
//   SAFE_INPUT                in the user's units
//   PAIR                      true: two ellipsoids, the scalar method of the C header
//                             (icgen's `opt::ellipsoid_pair`); false: the barrier method
//   SECULAR_MAX_STEPS, SECULAR_TOL, CONVERGED, PAD, PAD_GROWTH, PAD_MAX, PAIR_MARGIN
//                             the scalar method's constants
//   EL_T, EL_SIGMA, EL_W      T, the singular values and W of the scalar method (all 0,
//                             and unused, when PAIR is false)

/// What the call did; the banner above says which input each case gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// x is in the convex hull of the ellipsoids: u from the decomposition.
    InDomain = 0,
    /// The decomposition method proved x outside the hull: no guarantee.
    OutOfDomain = 1,
    /// x has a NaN or an infinity: the safe input.
    NotFinite = 2,
    /// The decomposition failed; x lies in some E(P_j): u of controller j alone.
    SolverFallback = 3,
    /// The decomposition failed and x lies in no E(P_j): the input of a state outside
    /// the domain; u lies in U, nothing more.
    SolverFallbackInputOnly = 4,
}

/// One evaluation with the decomposition it used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// What the call did.
    pub status: Status,
    /// The input (user units).
    pub u: [Real; NU],
    /// λ_1 … λ_S of the decomposition used (all 0 for the safe input).
    pub lambda: [Real; S],
    /// Newton steps of the decomposition (of λ_2 for two ellipsoids; 0 inside E(P_1)).
    pub steps: u32,
}

/// The dual variables y = (d, μ).
const N1: usize = NX + 1;

/// Outcomes of one decomposition.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Run {
    Solved,
    Infeasible,
    Failed,
}

/// `P_i d`, `c_i - μ` and `q_i = (c_i - μ)² - dᵀP_i d` of every cone at y.
#[derive(Clone, Copy)]
struct Slacks {
    v: [[Real; NX]; S],
    head: [Real; S],
    q: [Real; S],
}

/// Sums from the first term, like the C kernel, so both round alike.
fn dot(a: &[Real], x: &[Real]) -> Real {
    let mut s: Real = 0.0;
    for (ai, xi) in a.iter().zip(x.iter()) {
        s += ai * xi;
    }
    s
}

/// The square root without `std`: the same operations as the C kernel's `icgen_sqrt`
/// (reduction into [1, 4), a quadratic start, three Newton steps).
fn sqrt(mut v: Real) -> Real {
    const TWO64: Real = 18446744073709551616.0;
    const TWO_M64: Real = 5.421010862427522e-20;
    // 0 and negative rounding residues give 0; NaN and infinity pass through.
    if v.is_nan() || v.is_infinite() {
        return v;
    }
    if v <= 0.0 {
        return 0.0;
    }
    let mut scale: Real = 1.0;
    let mut k = 0;
    while k < 17 && v >= TWO64 {
        v *= TWO_M64;
        scale *= 4294967296.0;
        k += 1;
    }
    k = 0;
    while k < 18 && v < TWO_M64 {
        v *= TWO64;
        scale *= 2.3283064365386963e-10;
        k += 1;
    }
    k = 0;
    while k < 33 && v >= 4.0 {
        v *= 0.25;
        scale *= 2.0;
        k += 1;
    }
    k = 0;
    while k < 33 && v < 1.0 {
        v *= 4.0;
        scale *= 0.5;
        k += 1;
    }
    let mut y = 0.5185571295045823 + v * (0.5260112405011804 + v * -0.03954130180070492);
    for _ in 0..3 {
        y = 0.5 * (y + v / y);
    }
    y * scale
}

/// The gauge `|L_i⁻¹ x| = sqrt(xᵀ P_i⁻¹ x)` of E(P_i) at x (<= 1 exactly inside).
fn gauge(l_inv: &[[Real; NX]; NX], x: &[Real; NX]) -> Real {
    let mut s: Real = 0.0;
    for row in l_inv {
        let v = dot(row, x);
        s += v * v;
    }
    sqrt(s)
}

/// The slacks at y; `None` as soon as one cone is not strictly feasible (a NaN is not).
#[allow(clippy::needless_range_loop)]
fn slacks_at(y: &[Real; N1]) -> Option<Slacks> {
    let mut at = Slacks {
        v: [[0.0; NX]; S],
        head: [0.0; S],
        q: [0.0; S],
    };
    for i in 0..S {
        let c: Real = if i == 0 { 0.0 } else { 1.0 };
        for a in 0..NX {
            at.v[i][a] = dot(&EL_P[i][a], y);
        }
        let head = c - y[NX];
        let q = head * head - dot(y, &at.v[i]);
        let strictly_inside = head > 0.0 && q > 0.0;
        if !strictly_inside {
            return None;
        }
        at.head[i] = head;
        at.q[i] = q;
    }
    Some(at)
}

/// The primal point of a centre, the first piece taking the residuals; `false` when it
/// does not fit in λ_1 E(P_1).
#[allow(clippy::needless_range_loop)]
fn primal(
    xs: &[Real; NX],
    at: &Slacks,
    tau: Real,
    lambda: &mut [Real; S],
    r: &mut [[Real; NX]; S],
) -> bool {
    let mut outer: Real = 0.0;
    r[0] = *xs;
    for i in 1..S {
        let head = at.head[i];
        lambda[i] = 2.0 * head / (tau * at.q[i]);
        for a in 0..NX {
            r[i][a] = at.v[i][a] * (lambda[i] / head);
        }
        outer += lambda[i];
        for a in 0..NX {
            r[0][a] -= r[i][a];
        }
    }
    lambda[0] = 1.0 - outer;
    let g = gauge(&EL_L_INV[0], &r[0]);
    lambda[0] >= 0.0 && g <= lambda[0]
}

/// The decomposition of xs (normalised, finite, outside E(P_1)) by the barrier method
/// into lambda and r, and the Newton steps taken.
#[allow(clippy::needless_range_loop)]
fn barrier(xs: &[Real; NX], lambda: &mut [Real; S], r: &mut [[Real; NX]; S]) -> (Run, u32) {
    let mut y = [0.0; N1];
    y[NX] = -1.0;
    let Some(mut at) = slacks_at(&y) else {
        return (Run::Failed, 0);
    };
    let mut tau: Real = TAU_START;
    let mut step: u32 = 1;
    while (step as usize) <= MAX_STEPS {
        // Gradient and Hessian of f_τ.
        let mut g = [0.0; N1];
        for a in 0..NX {
            g[a] = -tau * xs[a];
        }
        g[NX] = -tau;
        let mut h = [[0.0; N1]; N1];
        let mut gi = [0.0; N1];
        for i in 0..S {
            let w = 2.0 / at.q[i];
            let ww = w * w;
            for a in 0..NX {
                g[a] += w * at.v[i][a];
                gi[a] = at.v[i][a] + 0.0;
            }
            g[NX] += w * at.head[i];
            gi[NX] = at.head[i] + 0.0;
            for a in 0..NX {
                for b in 0..NX {
                    h[a][b] += w * EL_P[i][a][b];
                }
            }
            h[NX][NX] -= w;
            for b in 0..N1 {
                let col = ww * gi[b];
                for a in 0..N1 {
                    h[a][b] += col * gi[a];
                }
            }
        }
        // H = L Lᵀ in place (the lower triangle), column by column.
        for b in 0..N1 {
            for k in 0..b {
                let factor = -h[b][k];
                for a in b..N1 {
                    h[a][b] += factor * h[a][k];
                }
            }
            let positive = h[b][b] > 0.0;
            if !positive {
                return (Run::Failed, step - 1);
            }
            let denom = sqrt(h[b][b]);
            h[b][b] = denom;
            for a in b + 1..N1 {
                h[a][b] /= denom;
            }
        }
        // The step -H⁻¹g: L z = g by columns, then Lᵀ s = z, then negated.
        let mut dy = g;
        for a in 0..N1 {
            let coeff = dy[a] / h[a][a];
            dy[a] = coeff;
            for b in a + 1..N1 {
                dy[b] += -coeff * h[b][a];
            }
        }
        for a in (0..N1).rev() {
            let mut d: Real = 0.0;
            for b in a + 1..N1 {
                d += h[b][a] * dy[b];
            }
            dy[a] = (dy[a] - d) / h[a][a];
        }
        let mut decrement: Real = 0.0;
        for a in 0..N1 {
            dy[a] = -dy[a];
            decrement += g[a] * dy[a];
        }
        decrement = -decrement;
        let decrement = sqrt(if decrement > 0.0 { decrement } else { 0.0 });
        if tau >= TAU_MAX && decrement <= FINAL_CENTRED {
            let run = if primal(xs, &at, tau, lambda, r) {
                Run::Solved
            } else {
                Run::Failed
            };
            return (run, step - 1);
        }
        if tau < TAU_MAX && decrement <= CENTRED {
            tau *= GROWTH;
            step += 1;
            continue;
        }
        let mut alpha: Real = if decrement > 0.25 {
            1.0 / (1.0 + decrement)
        } else {
            1.0
        };
        let mut moved = None;
        for _ in 0..MAX_HALVINGS {
            let mut cand = [0.0; N1];
            for a in 0..N1 {
                cand[a] = y[a] + dy[a] * alpha;
            }
            if let Some(next) = slacks_at(&cand) {
                moved = Some((cand, next));
                break;
            }
            alpha *= 0.5;
        }
        let Some((cand, next)) = moved else {
            return (Run::Failed, step);
        };
        y = cand;
        at = next;
        // A strictly dual-feasible point above the primal bound 1 proves xs outside.
        if dot(&y[..NX], xs) + y[NX] > 1.0 + INFEASIBLE_MARGIN {
            return (Run::Infeasible, step);
        }
        step += 1;
    }
    (Run::Failed, step - 1)
}

/// `|v|` over the state dimension.
fn norm(v: &[Real; NX]) -> Real {
    sqrt(dot(v, v))
}

/// The inner problem of the scalar method at λ > 0: a feasible minimiser v (`|v| <= λ`)
/// of `|b - Σ v|`, `h = |b - Σ v|` and `μ λ`; the secular iteration from `mu_start`, a
/// lower bound of its root.
#[allow(clippy::needless_range_loop)]
fn pair_inner(b: &[Real; NX], lambda: Real, mu_start: Real, v: &mut [Real; NX]) -> (Real, Real) {
    let mut mu: Real = 0.0;
    for i in 0..NX {
        v[i] = b[i] / EL_SIGMA[i];
    }
    if dot(v, v) > lambda * lambda {
        let mut nv = lambda;
        mu = mu_start;
        for _ in 0..SECULAR_MAX_STEPS {
            let mut s3: Real = 0.0;
            for i in 0..NX {
                let s = EL_SIGMA[i];
                let inv = 1.0 / (s * s + mu);
                v[i] = s * b[i] * inv;
                s3 += v[i] * v[i] * inv;
            }
            nv = norm(v);
            let outside = nv > lambda;
            if !outside {
                break;
            }
            let step = (nv / lambda - 1.0) * (nv * nv) / s3;
            let moving = step > SECULAR_TOL * mu;
            if !moving {
                break;
            }
            mu += step;
        }
        if nv > lambda {
            let scale = lambda / nv;
            for vi in v.iter_mut() {
                *vi *= scale;
            }
        }
    }
    let mut h: Real = 0.0;
    for i in 0..NX {
        let res = b[i] - EL_SIGMA[i] * v[i];
        h += res * res;
    }
    (sqrt(h), mu * lambda)
}

/// The start of the secular iteration at λ > 0: `max(0, |Σ b| / λ - σ_max²)`.
fn mu_start(sigma_b: Real, sigma_max2: Real, lambda: Real) -> Real {
    let m = sigma_b / lambda - sigma_max2;
    if m > 0.0 {
        m
    } else {
        0.0
    }
}

/// The exact test of the decomposition `r_2 = W v` of xs; fills lambda and r.
#[allow(clippy::needless_range_loop)]
fn pair_accept(
    xs: &[Real; NX],
    v: &[Real; NX],
    lambda: &mut [Real; S],
    r: &mut [[Real; NX]; S],
) -> bool {
    for a in 0..NX {
        r[1][a] = dot(&EL_W[a], v);
    }
    lambda[1] = gauge(&EL_L_INV[1], &r[1]);
    lambda[0] = 1.0 - lambda[1];
    for a in 0..NX {
        r[0][a] = xs[a] - r[1][a];
    }
    let g = gauge(&EL_L_INV[0], &r[0]);
    lambda[0] >= 0.0 && g <= lambda[0]
}

/// The decomposition of xs (normalised, finite, outside E(P_1)) over two ellipsoids by
/// the scalar method, and the Newton steps of λ.
#[allow(clippy::needless_range_loop)]
fn pair(xs: &[Real; NX], lambda: &mut [Real; S], r: &mut [[Real; NX]; S]) -> (Run, u32) {
    let mut b = [0.0; NX];
    let mut sb = [0.0; NX];
    let mut v = [0.0; NX];
    let mut sigma_max2: Real = 0.0;
    for a in 0..NX {
        let s2 = EL_SIGMA[a] * EL_SIGMA[a];
        b[a] = dot(&EL_T[a], xs);
        sb[a] = EL_SIGMA[a] * b[a];
        sigma_max2 = if s2 > sigma_max2 { s2 } else { sigma_max2 };
    }
    let norm_b = norm(&b);
    let norm_sb = norm(&sb);
    let mut lam: Real = 0.0;
    let mut pad: Real = PAD;
    let mut step: u32 = 1;
    while (step as usize) <= MAX_STEPS {
        let (h, mu_lambda) = if lam > 0.0 {
            pair_inner(&b, lam, mu_start(norm_sb, sigma_max2, lam), &mut v)
        } else {
            v = [0.0; NX];
            (norm_b, norm_sb)
        };
        let f = h + lam - 1.0;
        let delta = if f > 0.0 {
            let slope = 1.0 - mu_lambda / h;
            // The tangent's least value on [0, 1] bounds f from below (f is convex).
            let left = slope * (1.0 - lam);
            let right = -slope * lam;
            if f + (if left < right { left } else { right }) > PAIR_MARGIN {
                return (Run::Infeasible, step);
            }
            let descending = slope < 0.0;
            if !descending {
                return (Run::Failed, step);
            }
            -f / slope
        } else {
            if pair_accept(xs, &v, lambda, r) {
                return (Run::Solved, step);
            }
            // At the root to rounding, but the exact test fails: try past it.
            0.0
        };
        if delta <= CONVERGED {
            let mut trial = lam + 2.0 * delta + pad;
            if trial > 1.0 {
                trial = 1.0;
            }
            let _ = pair_inner(&b, trial, mu_start(norm_sb, sigma_max2, trial), &mut v);
            if pair_accept(xs, &v, lambda, r) {
                return (Run::Solved, step);
            }
            if pad < PAD_MAX {
                pad *= PAD_GROWTH;
            }
        }
        lam += delta;
        step += 1;
    }
    (Run::Failed, step - 1)
}

/// The input (4.90) of a decomposition, clamped into U and in the user's units.
#[allow(clippy::needless_range_loop)]
fn input(lambda: &[Real; S], r: &[[Real; NX]; S]) -> [Real; NU] {
    let mut u = [0.0; NU];
    for i in 0..NU {
        let mut v: Real = 0.0;
        for c in 0..S {
            let kr = dot(&GAINS[c][i], &r[c]);
            if SATURATED[c] {
                let lo = lambda[c] * U_LOWER[i];
                let hi = lambda[c] * U_UPPER[i];
                v += if kr < lo {
                    lo
                } else if kr > hi {
                    hi
                } else {
                    kr
                };
            } else {
                v += kr;
            }
        }
        if v < U_LOWER[i] {
            v = U_LOWER[i];
        } else if v > U_UPPER[i] {
            v = U_UPPER[i];
        }
        u[i] = v;
    }
    // A polytopic U (linear controllers only): scaled radially towards the origin until
    // every row of U holds.
    let mut scale: Real = 1.0;
    for (row, rhs) in U_ROWS.iter().zip(U_RHS.iter()) {
        let mut s: Real = 0.0;
        for (a, v) in row.iter().zip(u.iter()) {
            s += a * v;
        }
        if s > *rhs {
            let q = *rhs / s;
            if q < scale {
                scale = q;
            }
        }
    }
    if scale < 1.0 {
        for v in u.iter_mut() {
            *v *= scale;
        }
    }
    for (v, s) in u.iter_mut().zip(U_UNIT.iter()) {
        *v *= s;
    }
    u
}

/// Controller j alone at xs: λ_j = 1, r_j = xs, the others 0.
fn alone(xs: &[Real; NX], j: usize, lambda: &mut [Real; S], r: &mut [[Real; NX]; S]) {
    for (i, (l, ri)) in lambda.iter_mut().zip(r.iter_mut()).enumerate() {
        *l = if i == j { 1.0 } else { 0.0 };
        *ri = if i == j { *xs } else { [0.0; NX] };
    }
}

/// The output for a finite state outside the domain (and for status 4), with the
/// decomposition used (all 0 for the safe input).
fn outside(xs: &[Real; NX], lambda: &mut [Real; S], r: &mut [[Real; NX]; S]) -> [Real; NU] {
    if OUT_OF_DOMAIN_SAFE {
        *lambda = [0.0; S];
        SAFE_INPUT
    } else {
        alone(xs, S - 1, lambda, r);
        input(lambda, r)
    }
}

/// Evaluates the law at x (user units): the status, u (user units), the decomposition's
/// λ and the Newton steps.
fn el_evaluate(x: &[Real; NX]) -> Evaluation {
    let mut lambda = [0.0; S];
    let mut r = [[0.0; NX]; S];
    if x.iter().any(|v| !v.is_finite()) {
        return Evaluation {
            status: Status::NotFinite,
            u: SAFE_INPUT,
            lambda,
            steps: 0,
        };
    }
    let mut xs = [0.0; NX];
    for (s, (xi, inv)) in xs.iter_mut().zip(x.iter().zip(X_UNIT_INV.iter())) {
        *s = xi * inv;
    }
    let done = |status, u, lambda, steps| Evaluation {
        status,
        u,
        lambda,
        steps,
    };
    if gauge(&EL_L_INV[0], &xs) <= 1.0 {
        alone(&xs, 0, &mut lambda, &mut r);
        let u = input(&lambda, &r);
        return done(Status::InDomain, u, lambda, 0);
    }
    let (run, steps) = if PAIR {
        pair(&xs, &mut lambda, &mut r)
    } else {
        barrier(&xs, &mut lambda, &mut r)
    };
    match run {
        Run::Solved => {
            let u = input(&lambda, &r);
            done(Status::InDomain, u, lambda, steps)
        }
        Run::Infeasible => {
            let u = outside(&xs, &mut lambda, &mut r);
            done(Status::OutOfDomain, u, lambda, steps)
        }
        Run::Failed => {
            for (j, l_inv) in EL_L_INV.iter().enumerate() {
                if gauge(l_inv, &xs) <= 1.0 {
                    alone(&xs, j, &mut lambda, &mut r);
                    let u = input(&lambda, &r);
                    return done(Status::SolverFallback, u, lambda, steps);
                }
            }
            let u = outside(&xs, &mut lambda, &mut r);
            done(Status::SolverFallbackInputOnly, u, lambda, steps)
        }
    }
}
