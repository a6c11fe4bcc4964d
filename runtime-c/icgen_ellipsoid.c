/*
 * icgen runtime ellipsoid kernel: implicit interpolating control over the convex hull of
 * invariant ellipsoids (Sect. 4.7, Alg. 4.4; robust: Sect. 5.6, Alg. 5.5), the
 * decomposition (4.94)/(5.87) solved online by a dual log-barrier method. C99,
 * freestanding: no heap, no stdio, no libm, no recursion, no global mutable state, no
 * workspace (everything lives on the stack); every loop is bounded by a compile-time
 * constant.
 *
 * This file is written once by hand and copied verbatim into every emitted <prefix>.c of
 * an interpolation over ellipsoids, after the tables. Everything here is `static`, so
 * several laws link into one program. It is, step for step, the generator's in-process
 * method icgen::opt::ellipsoid_hull::EllipsoidHull::barrier_decompose (its oracle in the
 * tests), in the normalised units icgen computes in (x~ = x / S_x, u~ = u / S_u, S
 * diagonal powers of two, so both conversions are exact and the method is the same in
 * either units: Newton's method is affine invariant).
 *
 * The problem, over the ellipsoids E(P_i) = {x : x'P_i^-1 x <= 1}, i = 1 .. S:
 *
 *     minimise lambda_2 + ... + lambda_S
 *     s.t.     r_i' P_i^-1 r_i <= lambda_i^2, lambda_i >= 0,
 *              r_1 + ... + r_S = x~, lambda_1 + ... + lambda_S = 1.
 *
 * Method:
 *   1. inside E(P_1) (gauge |L_1^-1 x~| <= 1, P_1 = L_1 L_1'): lambda_1 = 1, r_1 = x~,
 *      no iteration (Remark 4.12);
 *   2. otherwise the dual, maximise d'x~ + mu s.t. mu + sqrt(d'P_i d) <= c_i (c_1 = 0,
 *      c_i = 1 for i >= 2), over y = (d, mu) in R^(NX+1), from the strictly feasible
 *      y = (0, -1), by damped Newton steps on
 *          f_tau(y) = -tau (d'x~ + mu) - sum_i log q_i,  q_i = (c_i - mu)^2 - d'P_i d:
 *      gradient  -tau (x~, 1) + sum_i (2/q_i) (P_i d, c_i - mu),
 *      Hessian   sum_i (2/q_i) [P_i 0; 0 -1] + (2/q_i)^2 g_i g_i', g_i = (P_i d, c_i - mu),
 *      the step  -H^-1 g by a Cholesky factorisation (in place, column by column),
 *      delta = sqrt(-g'step) (the Newton decrement). When delta <= ICGEN_EL_CENTRED
 *      (and tau < ICGEN_EL_TAU_MAX) tau grows by ICGEN_EL_GROWTH and the step is not
 *      taken; at tau = ICGEN_EL_TAU_MAX the method stops once delta <=
 *      ICGEN_EL_FINAL_CENTRED. Otherwise y moves by 1/(1 + delta) of the step when
 *      delta > 1/4, else by the full step, halved (at most ICGEN_EL_MAX_HALVINGS
 *      times) while some c_i - mu or q_i is not > 0 (rounding only: the damped step of a
 *      self-concordant barrier stays inside). A new y with d'x~ + mu > 1 +
 *      ICGEN_EL_INFEASIBLE_MARGIN is a strictly feasible dual point above the primal
 *      optimum's bound 1: it proves x~ outside the hull;
 *   3. at the final centre the primal point: lambda_i = 2 (c_i - mu) / (tau q_i) and
 *      r_i = P_i d lambda_i / (c_i - mu) for i >= 2, lambda_1 = 1 - sum lambda_i, r_1 =
 *      x~ - sum r_i (so that the sums hold to rounding), accepted when lambda_1 >= 0 and
 *      |L_1^-1 r_1| <= lambda_1. The weight is within 2 S / tau_max of the optimum.
 * Failures (no strictly feasible step, a Hessian that is not positive definite, the
 * step cap ICGEN_EL_MAX_STEPS, or a first piece that does not fit) take the fallback.
 *
 * For exactly two ellipsoids (ICGEN_EL_PAIR = 1) step 2 is instead a scalar
 * root-finding on lambda = lambda_2, the method of icgen::opt::ellipsoid_pair (whose
 * docs prove it): with L_1^-1 L_2 = U Sigma V' (offline), b = T x~ (T = U' L_1^-1) and
 * r_2 = W v (W = L_2 V), lambda is feasible when f(lambda) = h(lambda) + lambda - 1 <= 0,
 * h(lambda) = min { |b - Sigma v| : |v| <= lambda }, a convex function with f(0) > 0.
 * Newton's method from lambda = 0 (f'(lambda) = 1 - mu lambda / h, f'(0) = 1 - |Sigma b|
 * / |b|) rises monotonically to the smallest root; the tangent's least value on [0, 1]
 * above ICGEN_EL_PAIR_MARGIN proves x~ outside; a slope that is not negative fails.
 * Once a step Delta <= ICGEN_EL_CONVERGED, the weight lambda + 2 Delta + pad (at most
 * 1) is tried and accepted when its decomposition passes the exact test lambda_2 =
 * |L_2^-1 r_2|, lambda_1 = 1 - lambda_2 >= 0, |L_1^-1 (x~ - r_2)| <= lambda_1; pad
 * starts at ICGEN_EL_PAD and grows by ICGEN_EL_PAD_GROWTH after a failed trial while
 * below ICGEN_EL_PAD_MAX. A lambda where f is not positive is accepted when it passes
 * the test, else it counts as a step Delta = 0.
 * The inner problem: v = Sigma^-1 b when |v| <= lambda (h = 0), else the secular
 * equation |v(mu)| = lambda, v(mu)_i = sigma_i b_i / (sigma_i^2 + mu), by Newton's method
 * on 1/|v(mu)| from mu = max(0, |Sigma b| / lambda - sigma_max^2) (below the root),
 * mu += (|v|/lambda - 1) |v|^2 / sum v_i^2 / (sigma_i^2 + mu), while a step exceeds
 * ICGEN_EL_SECULAR_TOL mu (at most
 * ICGEN_EL_SECULAR_MAX_STEPS), v then scaled onto |v| = lambda. The cap
 * ICGEN_EL_MAX_STEPS counts the Newton steps of lambda.
 *
 * The input (4.90): u~ = sum_i u_i, u_i = clamp(K_i r_i, lambda_i u_lower, lambda_i
 * u_upper) (= lambda_i sat(K_i r_i / lambda_i)) for a saturated controller, K_i r_i for a
 * linear one; then clamped into the box U as a last safety net, and u = S_u u~.
 *
 * Fallback of a failed decomposition (status ICGEN_STATUS_SOLVER_FALLBACK, 3): the first
 * controller j (in controller order) with x~ in E(P_j) (|L_j^-1 x~| <= 1) alone,
 * lambda_j = 1, r_j = x~: u = sat(K_j x) (K_j x for a linear controller), admissible and
 * recursively feasible inside E(P_j). When x~ lies in no E(P_j) (status
 * ICGEN_STATUS_SOLVER_FALLBACK_INPUT_ONLY, 4): the input of a state outside the domain.
 * Outside the hull (proved by the dual point; status 1): icgen_safe_input, or with the
 * "clamp" policy the last controller alone, sat(K_S x~) (or K_S x~) clamped into U.
 *
 * Rules (identical in the Rust kernel): every comparison is written so that a NaN takes
 * the failing branch; sums run from the first term.
 *
 * The including file provides:
 *   icgen_real                    double
 *   ICGEN_NX, ICGEN_NU            state and input dimensions
 *   ICGEN_EL_S                    the controllers (ellipsoids) S >= 2
 *   ICGEN_EL_MAX_STEPS, ICGEN_EL_MAX_HALVINGS, ICGEN_EL_TAU_START, ICGEN_EL_GROWTH,
 *   ICGEN_EL_TAU_MAX, ICGEN_EL_CENTRED, ICGEN_EL_FINAL_CENTRED,
 *   ICGEN_EL_INFEASIBLE_MARGIN    the method's constants (those of barrier_decompose)
 *   ICGEN_EL_PAIR                 1: two ellipsoids, the scalar method; 0: the barrier
 *   ICGEN_EL_SECULAR_MAX_STEPS, ICGEN_EL_SECULAR_TOL, ICGEN_EL_CONVERGED, ICGEN_EL_PAD,
 *   ICGEN_EL_PAD_GROWTH, ICGEN_EL_PAD_MAX,
 *   ICGEN_EL_PAIR_MARGIN          the scalar method's constants (those of ellipsoid_pair)
 *   icgen_el_t[ICGEN_NX][ICGEN_NX], icgen_el_sigma[ICGEN_NX], icgen_el_w[ICGEN_NX][ICGEN_NX]
 *                                 T, the singular values and W of the scalar method (all
 *                                 0, and unused, when ICGEN_EL_PAIR is 0)
 *   ICGEN_OUT_OF_DOMAIN_SAFE      1: outside the domain icgen_safe_input; 0: the last
 *                                 controller alone, clamped into U
 *   icgen_el_p[ICGEN_EL_S][ICGEN_NX][ICGEN_NX]      P_i (normalised, symmetric)
 *   icgen_el_l_inv[ICGEN_EL_S][ICGEN_NX][ICGEN_NX]  L_i^-1 (lower triangular), P_i = L_i L_i'
 *   icgen_gains[ICGEN_EL_S][ICGEN_NU][ICGEN_NX], icgen_saturated[ICGEN_EL_S]
 *   icgen_x_unit_inv[ICGEN_NX], icgen_u_unit[ICGEN_NU]     1 / S_x and S_u
 *   icgen_u_lower[ICGEN_NU], icgen_u_upper[ICGEN_NU]       the box U (normalised; a
 *                                 polytopic U, linear controllers only: its bounding box)
 *   ICGEN_N_U_ROWS                rows of a polytopic U (0 for a box U), and when not 0
 *                                 icgen_u_rows[ICGEN_N_U_ROWS][ICGEN_NU] and
 *                                 icgen_u_rhs[ICGEN_N_U_ROWS] (normalised, unit norm)
 *   icgen_safe_input[ICGEN_NU]    in the user's units
 */

/* The NaN and infinity test below (and the status 2 it gives) is what -ffast-math, or
 * its part -ffinite-math-only, allows the compiler to fold away. Refuse such a build. */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "icgen: this law detects NaN and infinite states, which -ffast-math and -ffinite-math-only assume away; compile this file without them (e.g. add -fno-fast-math for it)"
#endif

#define ICGEN_STATUS_IN_DOMAIN 0
#define ICGEN_STATUS_OUT_OF_DOMAIN 1
#define ICGEN_STATUS_NOT_FINITE 2
#define ICGEN_STATUS_SOLVER_FALLBACK 3
#define ICGEN_STATUS_SOLVER_FALLBACK_INPUT_ONLY 4

/* The dual variables y = (d, mu). */
#define ICGEN_EL_N1 (ICGEN_NX + 1u)

/* Outcomes of one decomposition. */
#define ICGEN_EL_SOLVED 0
#define ICGEN_EL_INFEASIBLE 1
#define ICGEN_EL_FAILED 2

/* v - v is 0 for every finite v and NaN for NaN and both infinities. */
static int icgen_is_finite(icgen_real v)
{
    return (v - v) == (icgen_real)0;
}

/* The square root without libm: the argument brought into [1, 4) by exact powers of two,
 * then from the quadratic c0 + c1 v + c2 v^2 (relative error at most 5.1e-3 on [1, 4),
 * the minimax fit) three Newton steps, which square the error each (1.3e-5, 8.1e-11,
 * then the rounding of double). The Rust kernel computes the same operations, so both
 * round alike. */
static icgen_real icgen_sqrt(icgen_real v)
{
    const icgen_real two64 = (icgen_real)18446744073709551616.0;
    const icgen_real two_m64 = (icgen_real)5.421010862427522e-20;
    icgen_real scale = (icgen_real)1;
    icgen_real y;
    unsigned k;
    if (!(v > (icgen_real)0) || !icgen_is_finite(v)) {
        /* 0 and negative rounding residues give 0; NaN and infinity pass through. */
        return v == v && v <= (icgen_real)0 ? (icgen_real)0 : v;
    }
    for (k = 0u; k < 17u && v >= two64; ++k) {
        v *= two_m64;
        scale *= (icgen_real)4294967296.0;
    }
    for (k = 0u; k < 18u && v < two_m64; ++k) {
        v *= two64;
        scale *= (icgen_real)2.3283064365386963e-10;
    }
    for (k = 0u; k < 33u && v >= (icgen_real)4; ++k) {
        v *= (icgen_real)0.25;
        scale *= (icgen_real)2;
    }
    for (k = 0u; k < 33u && v < (icgen_real)1; ++k) {
        v *= (icgen_real)4;
        scale *= (icgen_real)0.5;
    }
    y = (icgen_real)0.5185571295045823 + v * ((icgen_real)0.5260112405011804 + v * (icgen_real)-0.03954130180070492);
    for (k = 0u; k < 3u; ++k) {
        y = (icgen_real)0.5 * (y + v / y);
    }
    return y * scale;
}

/* No loop below is a plain copy or fill of an array (each is a select or arithmetic),
 * because compilers turn such loops into calls of memcpy, memmove or memset, and the
 * emitted code links against nothing. */

/* a . x over the state dimension, summed from the first term (as the Rust kernel does). */
static icgen_real icgen_dot_nx(const icgen_real a[ICGEN_NX], const icgen_real x[ICGEN_NX])
{
    icgen_real s = (icgen_real)0;
    unsigned j;
    for (j = 0u; j < ICGEN_NX; ++j) {
        s += a[j] * x[j];
    }
    return s;
}

/* The gauge |L_i^-1 x| = sqrt(x' P_i^-1 x) of E(P_i) at x (<= 1 exactly inside). */
static icgen_real icgen_el_gauge(unsigned i, const icgen_real x[ICGEN_NX])
{
    icgen_real s = (icgen_real)0;
    unsigned a;
    for (a = 0u; a < ICGEN_NX; ++a) {
        const icgen_real v = icgen_dot_nx(icgen_el_l_inv[i][a], x);
        s += v * v;
    }
    return icgen_sqrt(s);
}

/* P_i d, c_i - mu and q_i = (c_i - mu)^2 - d'P_i d of every cone at y = (d, mu). */
typedef struct {
    icgen_real v[ICGEN_EL_S][ICGEN_NX];
    icgen_real head[ICGEN_EL_S];
    icgen_real q[ICGEN_EL_S];
} icgen_el_slacks;

/* The slacks at y; 0 as soon as one cone is not strictly feasible (a NaN is not). */
static int icgen_el_slacks_at(const icgen_real y[ICGEN_EL_N1], icgen_el_slacks *at)
{
    unsigned i;
    unsigned a;
    for (i = 0u; i < ICGEN_EL_S; ++i) {
        const icgen_real c = i == 0u ? (icgen_real)0 : (icgen_real)1;
        icgen_real head;
        icgen_real q;
        for (a = 0u; a < ICGEN_NX; ++a) {
            at->v[i][a] = icgen_dot_nx(icgen_el_p[i][a], y);
        }
        head = c - y[ICGEN_NX];
        q = head * head - icgen_dot_nx(y, at->v[i]);
        if (!(head > (icgen_real)0 && q > (icgen_real)0)) {
            return 0;
        }
        at->head[i] = head;
        at->q[i] = q;
    }
    return 1;
}

/* The primal point of a centre (step 3 of the header), the first piece taking the
 * residuals; ICGEN_EL_FAILED when it does not fit in lambda_1 E(P_1). */
static int icgen_el_primal(const icgen_real xs[ICGEN_NX], const icgen_el_slacks *at, icgen_real tau, icgen_real lambda[ICGEN_EL_S], icgen_real r[ICGEN_EL_S][ICGEN_NX])
{
    icgen_real outer = (icgen_real)0;
    icgen_real g;
    unsigned i;
    unsigned a;
    for (a = 0u; a < ICGEN_NX; ++a) {
        r[0][a] = xs[a] + (icgen_real)0;
    }
    for (i = 1u; i < ICGEN_EL_S; ++i) {
        const icgen_real head = at->head[i];
        lambda[i] = (icgen_real)2 * head / (tau * at->q[i]);
        for (a = 0u; a < ICGEN_NX; ++a) {
            r[i][a] = at->v[i][a] * (lambda[i] / head);
        }
        outer += lambda[i];
        for (a = 0u; a < ICGEN_NX; ++a) {
            r[0][a] -= r[i][a];
        }
    }
    lambda[0] = (icgen_real)1 - outer;
    g = icgen_el_gauge(0u, r[0]);
    if (!(lambda[0] >= (icgen_real)0 && g <= lambda[0])) {
        return ICGEN_EL_FAILED;
    }
    return ICGEN_EL_SOLVED;
}

/* The decomposition of xs (normalised, finite, outside E(P_1)) by the barrier method of
 * the header into lambda and r; *steps receives the Newton steps taken. */
static int icgen_el_barrier(const icgen_real xs[ICGEN_NX], icgen_real lambda[ICGEN_EL_S], icgen_real r[ICGEN_EL_S][ICGEN_NX], unsigned *steps)
{
    icgen_real y[ICGEN_EL_N1];
    icgen_real cand[ICGEN_EL_N1];
    icgen_real g[ICGEN_EL_N1];
    icgen_real dy[ICGEN_EL_N1];
    icgen_real gi[ICGEN_EL_N1];
    icgen_real h[ICGEN_EL_N1][ICGEN_EL_N1];
    icgen_el_slacks at;
    icgen_el_slacks next;
    icgen_real tau = (icgen_real)ICGEN_EL_TAU_START;
    unsigned step;
    unsigned i;
    unsigned a;
    unsigned b;
    unsigned k;

    *steps = 0u;
    for (a = 0u; a < ICGEN_EL_N1; ++a) {
        y[a] = a == ICGEN_NX ? (icgen_real)-1 : (icgen_real)0;
    }
    if (!icgen_el_slacks_at(y, &at)) {
        return ICGEN_EL_FAILED;
    }
    for (step = 1u; step <= ICGEN_EL_MAX_STEPS; ++step) {
        icgen_real decrement = (icgen_real)0;
        icgen_real alpha;
        int moved = 0;
        /* Gradient and Hessian of f_tau. */
        for (a = 0u; a < ICGEN_NX; ++a) {
            g[a] = -tau * xs[a];
        }
        g[ICGEN_NX] = -tau;
        for (a = 0u; a < ICGEN_EL_N1; ++a) {
            for (b = 0u; b < ICGEN_EL_N1; ++b) {
                h[a][b] = (icgen_real)0;
            }
        }
        for (i = 0u; i < ICGEN_EL_S; ++i) {
            const icgen_real w = (icgen_real)2 / at.q[i];
            const icgen_real ww = w * w;
            for (a = 0u; a < ICGEN_NX; ++a) {
                g[a] += w * at.v[i][a];
                gi[a] = at.v[i][a] + (icgen_real)0;
            }
            g[ICGEN_NX] += w * at.head[i];
            gi[ICGEN_NX] = at.head[i] + (icgen_real)0;
            for (a = 0u; a < ICGEN_NX; ++a) {
                for (b = 0u; b < ICGEN_NX; ++b) {
                    h[a][b] += w * icgen_el_p[i][a][b];
                }
            }
            h[ICGEN_NX][ICGEN_NX] -= w;
            for (b = 0u; b < ICGEN_EL_N1; ++b) {
                const icgen_real col = ww * gi[b];
                for (a = 0u; a < ICGEN_EL_N1; ++a) {
                    h[a][b] += col * gi[a];
                }
            }
        }
        /* H = L L' in place (the lower triangle), column by column. */
        for (b = 0u; b < ICGEN_EL_N1; ++b) {
            icgen_real denom;
            for (k = 0u; k < b; ++k) {
                const icgen_real factor = -h[b][k];
                for (a = b; a < ICGEN_EL_N1; ++a) {
                    h[a][b] += factor * h[a][k];
                }
            }
            if (!(h[b][b] > (icgen_real)0)) {
                *steps = step - 1u;
                return ICGEN_EL_FAILED;
            }
            denom = icgen_sqrt(h[b][b]);
            h[b][b] = denom;
            for (a = b + 1u; a < ICGEN_EL_N1; ++a) {
                h[a][b] /= denom;
            }
        }
        /* The step -H^-1 g: L z = g by columns, then L' s = z, then negated. */
        for (a = 0u; a < ICGEN_EL_N1; ++a) {
            dy[a] = g[a] + (icgen_real)0;
        }
        for (a = 0u; a < ICGEN_EL_N1; ++a) {
            const icgen_real coeff = dy[a] / h[a][a];
            dy[a] = coeff;
            for (b = a + 1u; b < ICGEN_EL_N1; ++b) {
                dy[b] += -coeff * h[b][a];
            }
        }
        for (a = ICGEN_EL_N1; a-- > 0u;) {
            icgen_real dot = (icgen_real)0;
            for (b = a + 1u; b < ICGEN_EL_N1; ++b) {
                dot += h[b][a] * dy[b];
            }
            dy[a] = (dy[a] - dot) / h[a][a];
        }
        for (a = 0u; a < ICGEN_EL_N1; ++a) {
            dy[a] = -dy[a];
            decrement += g[a] * dy[a];
        }
        decrement = -decrement;
        decrement = icgen_sqrt(decrement > (icgen_real)0 ? decrement : (icgen_real)0);
        if (tau >= (icgen_real)ICGEN_EL_TAU_MAX && decrement <= (icgen_real)ICGEN_EL_FINAL_CENTRED) {
            *steps = step - 1u;
            return icgen_el_primal(xs, &at, tau, lambda, r);
        }
        if (tau < (icgen_real)ICGEN_EL_TAU_MAX && decrement <= (icgen_real)ICGEN_EL_CENTRED) {
            tau *= (icgen_real)ICGEN_EL_GROWTH;
            continue;
        }
        alpha = decrement > (icgen_real)0.25 ? (icgen_real)1 / ((icgen_real)1 + decrement) : (icgen_real)1;
        for (k = 0u; k < ICGEN_EL_MAX_HALVINGS; ++k) {
            for (a = 0u; a < ICGEN_EL_N1; ++a) {
                cand[a] = y[a] + dy[a] * alpha;
            }
            if (icgen_el_slacks_at(cand, &next)) {
                moved = 1;
                break;
            }
            alpha *= (icgen_real)0.5;
        }
        if (!moved) {
            *steps = step;
            return ICGEN_EL_FAILED;
        }
        for (a = 0u; a < ICGEN_EL_N1; ++a) {
            y[a] = cand[a] + (icgen_real)0;
        }
        at = next;
        /* A strictly dual-feasible point above the primal bound 1 proves xs outside. */
        if (icgen_dot_nx(y, xs) + y[ICGEN_NX] > (icgen_real)1 + (icgen_real)ICGEN_EL_INFEASIBLE_MARGIN) {
            *steps = step;
            return ICGEN_EL_INFEASIBLE;
        }
    }
    *steps = ICGEN_EL_MAX_STEPS;
    return ICGEN_EL_FAILED;
}

/* |v| over the state dimension. */
static icgen_real icgen_el_norm(const icgen_real v[ICGEN_NX])
{
    return icgen_sqrt(icgen_dot_nx(v, v));
}

/* The inner problem of the scalar method at lambda > 0 (header): a feasible minimiser
 * v (|v| <= lambda) of |b - Sigma v|; returns h = |b - Sigma v| and *mu_lambda = mu
 * lambda. The secular iteration starts from mu_start, a lower bound of the root (so the
 * iterates still rise monotonically to it): |v(mu)| >= |Sigma b| / (sigma_max^2 + mu)
 * gives mu* >= |Sigma b| / lambda - sigma_max^2. Its cubic sum is sum v_i^2 / d_i. */
static icgen_real icgen_el_pair_inner(const icgen_real b[ICGEN_NX], icgen_real lambda, icgen_real mu_start, icgen_real v[ICGEN_NX], icgen_real *mu_lambda)
{
    icgen_real mu = (icgen_real)0;
    icgen_real h = (icgen_real)0;
    unsigned i;
    unsigned k;
    for (i = 0u; i < ICGEN_NX; ++i) {
        v[i] = b[i] / icgen_el_sigma[i];
    }
    if (icgen_dot_nx(v, v) > lambda * lambda) {
        icgen_real nv = lambda;
        mu = mu_start;
        for (k = 0u; k < ICGEN_EL_SECULAR_MAX_STEPS; ++k) {
            icgen_real s3 = (icgen_real)0;
            icgen_real step;
            for (i = 0u; i < ICGEN_NX; ++i) {
                const icgen_real s = icgen_el_sigma[i];
                const icgen_real inv = (icgen_real)1 / (s * s + mu);
                v[i] = s * b[i] * inv;
                s3 += v[i] * v[i] * inv;
            }
            nv = icgen_el_norm(v);
            if (!(nv > lambda)) {
                break;
            }
            step = (nv / lambda - (icgen_real)1) * (nv * nv) / s3;
            if (!(step > (icgen_real)ICGEN_EL_SECULAR_TOL * mu)) {
                break;
            }
            mu += step;
        }
        if (nv > lambda) {
            const icgen_real scale = lambda / nv;
            for (i = 0u; i < ICGEN_NX; ++i) {
                v[i] *= scale;
            }
        }
    }
    for (i = 0u; i < ICGEN_NX; ++i) {
        const icgen_real res = b[i] - icgen_el_sigma[i] * v[i];
        h += res * res;
    }
    *mu_lambda = mu * lambda;
    return icgen_sqrt(h);
}

/* The start of the secular iteration at lambda > 0: max(0, |Sigma b| / lambda -
 * sigma_max^2). */
static icgen_real icgen_el_mu_start(icgen_real sigma_b, icgen_real sigma_max2, icgen_real lambda)
{
    const icgen_real m = sigma_b / lambda - sigma_max2;
    return m > (icgen_real)0 ? m : (icgen_real)0;
}

/* The exact test of the decomposition r_2 = W v of xs (header); fills lambda and r. */
static int icgen_el_pair_accept(const icgen_real xs[ICGEN_NX], const icgen_real v[ICGEN_NX], icgen_real lambda[ICGEN_EL_S], icgen_real r[ICGEN_EL_S][ICGEN_NX])
{
    icgen_real g;
    unsigned a;
    for (a = 0u; a < ICGEN_NX; ++a) {
        r[1][a] = icgen_dot_nx(icgen_el_w[a], v);
    }
    lambda[1] = icgen_el_gauge(1u, r[1]);
    lambda[0] = (icgen_real)1 - lambda[1];
    for (a = 0u; a < ICGEN_NX; ++a) {
        r[0][a] = xs[a] - r[1][a];
    }
    g = icgen_el_gauge(0u, r[0]);
    return lambda[0] >= (icgen_real)0 && g <= lambda[0];
}

/* The decomposition of xs (normalised, finite, outside E(P_1)) over two ellipsoids by
 * the scalar method of the header; *steps receives the Newton steps of lambda. */
static int icgen_el_pair(const icgen_real xs[ICGEN_NX], icgen_real lambda[ICGEN_EL_S], icgen_real r[ICGEN_EL_S][ICGEN_NX], unsigned *steps)
{
    icgen_real b[ICGEN_NX];
    icgen_real sb[ICGEN_NX];
    icgen_real v[ICGEN_NX];
    icgen_real lam = (icgen_real)0;
    icgen_real pad = (icgen_real)ICGEN_EL_PAD;
    icgen_real norm_b;
    icgen_real norm_sb;
    icgen_real sigma_max2 = (icgen_real)0;
    unsigned step;
    unsigned a;

    *steps = 0u;
    for (a = 0u; a < ICGEN_NX; ++a) {
        const icgen_real s2 = icgen_el_sigma[a] * icgen_el_sigma[a];
        b[a] = icgen_dot_nx(icgen_el_t[a], xs);
        sb[a] = icgen_el_sigma[a] * b[a];
        sigma_max2 = s2 > sigma_max2 ? s2 : sigma_max2;
    }
    norm_b = icgen_el_norm(b);
    norm_sb = icgen_el_norm(sb);
    for (step = 1u; step <= ICGEN_EL_MAX_STEPS; ++step) {
        icgen_real h;
        icgen_real mu_lambda;
        icgen_real f;
        icgen_real delta;
        *steps = step;
        if (lam > (icgen_real)0) {
            h = icgen_el_pair_inner(b, lam, icgen_el_mu_start(norm_sb, sigma_max2, lam), v, &mu_lambda);
        } else {
            for (a = 0u; a < ICGEN_NX; ++a) {
                v[a] = (icgen_real)0;
            }
            h = norm_b;
            mu_lambda = norm_sb;
        }
        f = h + lam - (icgen_real)1;
        if (f > (icgen_real)0) {
            const icgen_real slope = (icgen_real)1 - mu_lambda / h;
            /* The tangent's least value on [0, 1] bounds f from below (f is convex). */
            const icgen_real left = slope * ((icgen_real)1 - lam);
            const icgen_real right = -slope * lam;
            if (f + (left < right ? left : right) > (icgen_real)ICGEN_EL_PAIR_MARGIN) {
                return ICGEN_EL_INFEASIBLE;
            }
            if (!(slope < (icgen_real)0)) {
                return ICGEN_EL_FAILED;
            }
            delta = -f / slope;
        } else {
            if (icgen_el_pair_accept(xs, v, lambda, r)) {
                return ICGEN_EL_SOLVED;
            }
            /* At the root to rounding, but the exact test fails: try past it. */
            delta = (icgen_real)0;
        }
        if (delta <= (icgen_real)ICGEN_EL_CONVERGED) {
            icgen_real trial = lam + (icgen_real)2 * delta + pad;
            if (trial > (icgen_real)1) {
                trial = (icgen_real)1;
            }
            (void)icgen_el_pair_inner(b, trial, icgen_el_mu_start(norm_sb, sigma_max2, trial), v, &mu_lambda);
            if (icgen_el_pair_accept(xs, v, lambda, r)) {
                return ICGEN_EL_SOLVED;
            }
            if (pad < (icgen_real)ICGEN_EL_PAD_MAX) {
                pad *= (icgen_real)ICGEN_EL_PAD_GROWTH;
            }
        }
        lam += delta;
    }
    *steps = ICGEN_EL_MAX_STEPS;
    return ICGEN_EL_FAILED;
}

/* The input (4.90) of a decomposition at the normalised state, clamped into U and in the
 * user's units (r is only read: it is not const because C99 does not convert a
 * two-dimensional array to a pointer to const rows). */
static void icgen_el_input(const icgen_real lambda[ICGEN_EL_S], icgen_real r[ICGEN_EL_S][ICGEN_NX], icgen_real u[ICGEN_NU])
{
    unsigned i;
    unsigned c;
#if ICGEN_N_U_ROWS > 0
    icgen_real scale = (icgen_real)1;
    unsigned k;
#endif
    for (i = 0u; i < ICGEN_NU; ++i) {
        icgen_real v = (icgen_real)0;
        for (c = 0u; c < ICGEN_EL_S; ++c) {
            const icgen_real kr = icgen_dot_nx(icgen_gains[c][i], r[c]);
            if (icgen_saturated[c]) {
                const icgen_real lo = lambda[c] * icgen_u_lower[i];
                const icgen_real hi = lambda[c] * icgen_u_upper[i];
                v += kr < lo ? lo : (kr > hi ? hi : kr);
            } else {
                v += kr;
            }
        }
        if (v < icgen_u_lower[i]) {
            v = icgen_u_lower[i];
        } else if (v > icgen_u_upper[i]) {
            v = icgen_u_upper[i];
        }
        u[i] = v;
    }
#if ICGEN_N_U_ROWS > 0
    /* A polytopic U (linear controllers only): scaled radially towards the origin until
     * every row of U holds. */
    for (k = 0u; k < ICGEN_N_U_ROWS; ++k) {
        icgen_real s = (icgen_real)0;
        for (i = 0u; i < ICGEN_NU; ++i) {
            s += icgen_u_rows[k][i] * u[i];
        }
        if (s > icgen_u_rhs[k]) {
            const icgen_real q = icgen_u_rhs[k] / s;
            if (q < scale) {
                scale = q;
            }
        }
    }
    if (scale < (icgen_real)1) {
        for (i = 0u; i < ICGEN_NU; ++i) {
            u[i] *= scale;
        }
    }
#endif
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] *= icgen_u_unit[i];
    }
}

/* Controller j alone at xs: lambda_j = 1, r_j = xs, the others 0. */
static void icgen_el_alone(const icgen_real xs[ICGEN_NX], unsigned j, icgen_real lambda[ICGEN_EL_S], icgen_real r[ICGEN_EL_S][ICGEN_NX])
{
    unsigned i;
    unsigned a;
    for (i = 0u; i < ICGEN_EL_S; ++i) {
        lambda[i] = i == j ? (icgen_real)1 : (icgen_real)0;
        for (a = 0u; a < ICGEN_NX; ++a) {
            r[i][a] = i == j ? xs[a] + (icgen_real)0 : (icgen_real)0;
        }
    }
}

/* The output for a finite state outside the domain (and for status 4); lambda is set to
 * the decomposition used (all 0 for the safe input). */
static void icgen_el_outside(const icgen_real xs[ICGEN_NX], icgen_real lambda[ICGEN_EL_S], icgen_real r[ICGEN_EL_S][ICGEN_NX], icgen_real u[ICGEN_NU])
{
#if ICGEN_OUT_OF_DOMAIN_SAFE
    unsigned i;
    (void)xs;
    (void)r;
    for (i = 0u; i < ICGEN_EL_S; ++i) {
        lambda[i] = (icgen_real)0;
    }
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = icgen_safe_input[i];
    }
#else
    icgen_el_alone(xs, ICGEN_EL_S - 1u, lambda, r);
    icgen_el_input(lambda, r, u);
#endif
}

/* Evaluates the law at x (user units) into u (user units) and lambda (lambda_1 ..
 * lambda_S of the decomposition used: 0 for the safe input); *steps receives the Newton
 * steps. Returns an ICGEN_STATUS_* code. */
static int icgen_el_evaluate(const icgen_real x[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_real lambda[ICGEN_EL_S], unsigned *steps)
{
    icgen_real xs[ICGEN_NX];
    icgen_real r[ICGEN_EL_S][ICGEN_NX];
    unsigned i;
    unsigned k;
    int run;

    *steps = 0u;
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!icgen_is_finite(x[i])) {
            for (k = 0u; k < ICGEN_NU; ++k) {
                u[k] = icgen_safe_input[k];
            }
            for (k = 0u; k < ICGEN_EL_S; ++k) {
                lambda[k] = (icgen_real)0;
            }
            return ICGEN_STATUS_NOT_FINITE;
        }
        xs[i] = x[i] * icgen_x_unit_inv[i];
    }
    if (icgen_el_gauge(0u, xs) <= (icgen_real)1) {
        icgen_el_alone(xs, 0u, lambda, r);
        icgen_el_input(lambda, r, u);
        return ICGEN_STATUS_IN_DOMAIN;
    }
    run = ICGEN_EL_PAIR ? icgen_el_pair(xs, lambda, r, steps) : icgen_el_barrier(xs, lambda, r, steps);
    if (run == ICGEN_EL_SOLVED) {
        icgen_el_input(lambda, r, u);
        return ICGEN_STATUS_IN_DOMAIN;
    }
    if (run == ICGEN_EL_INFEASIBLE) {
        icgen_el_outside(xs, lambda, r, u);
        return ICGEN_STATUS_OUT_OF_DOMAIN;
    }
    for (k = 0u; k < ICGEN_EL_S; ++k) {
        if (icgen_el_gauge(k, xs) <= (icgen_real)1) {
            icgen_el_alone(xs, k, lambda, r);
            icgen_el_input(lambda, r, u);
            return ICGEN_STATUS_SOLVER_FALLBACK;
        }
    }
    icgen_el_outside(xs, lambda, r, u);
    return ICGEN_STATUS_SOLVER_FALLBACK_INPUT_ONLY;
}
