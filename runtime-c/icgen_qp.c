/*
 * icgen runtime QP kernel: implicit MPC (the condensed QP (3.20)) and implicit
 * interpolating control via QP ((4.65)/(4.66) and their saturated and robust forms),
 * solved online by a dense dual active-set method. C99, freestanding: no heap, no stdio,
 * no libm, no recursion, no global mutable state (the caller owns the workspace); every
 * loop is bounded by a compile-time constant.
 *
 * This file is written once by hand and copied verbatim into every emitted <prefix>.c of
 * an implicit QP law, after the tables. Everything here is `static`, so several laws link
 * into one program.
 *
 * The QP, in the normalised units icgen computes in (x~ = x / S_x, u~ = u / S_u, S
 * diagonal powers of two, so both conversions are exact), in z in R^NZ:
 *
 *     minimise 1/2 z'Hz + f(x~)'z  subject to  a_k . z <= w_k(x~)  for every row k,
 *
 * f(x~) = icgen_qp_f x~, w_k(x~) = icgen_qp_b0[k] + icgen_qp_e[k] . x~, every row of unit
 * norm. H is positive definite, so the optimum is unique.
 *
 * Method: the dual active-set method of Goldfarb and Idnani (1983), step for step the
 * one of the generator's in-process solver (icgen::opt::qp): from the unconstrained
 * minimiser (or the previous call's working set, made dual feasible by dropping rows of
 * negative multiplier), add the most violated row, moving the point and the multipliers
 * along the directions that keep the working set's rows active; when a multiplier would
 * turn negative first, drop its row and continue (a partial step). The objective grows
 * with every added row, so no working set repeats. The working set is represented by
 * J = L^-T Q and the upper-triangular R with J'N = [R; 0] (H = L L', N the rows of the
 * working set); L^-T is computed by the generator and stored (icgen_qp_j0), so a call
 * never factors H. Adding and dropping rows update J and R by Givens rotations; after
 * every added row the point and the multipliers are recomputed from the factors, so
 * rounding does not accumulate along the iterations. Why a dual method: it needs no
 * feasible start (the state moves the feasible set), any working set is a valid warm
 * start once its negative multipliers are dropped (so a corrupted workspace costs
 * iterations, never a wrong answer), and it proves infeasibility by itself.
 *
 * Rules (identical in the Rust kernel):
 *   entering row  the most violated row, a_k . z - w_k > ICGEN_QP_TOL_PRIMAL (the first
 *                 in row order on ties)
 *   spanned       a row whose direction d = J'a has |d_{q..}| <= ICGEN_QP_ZERO_PIVOT |d|
 *                 (q rows in the working set) is linearly dependent on the working set
 *   leaving row   the first multiplier to reach zero along the dual step, over the
 *                 working-set rows whose step component exceeds ICGEN_QP_ZERO_PIVOT
 *   infeasible    a violated row spanned by the working set with no row to drop
 *   optimal       no row violated by more than ICGEN_QP_TOL_PRIMAL, and z finite
 *   failure       ICGEN_QP_ITERATION_CAP working-set changes without reaching the
 *                 optimum, or a non-finite point.
 * A failure from a warm working set is retried once from the cold start (so the answer
 * never depends on the workspace); a second failure takes the fallback.
 *
 * Fallback (status ICGEN_STATUS_SOLVER_FALLBACK, 3): a point that is feasible for the
 * QP at this state, checked row by row within ICGEN_QP_TOL_PRIMAL, so that the law's
 * guarantees carry over (see the banner):
 *   MPC           the previous call's optimal sequence shifted by one step, with the
 *                 gain of the terminal controller appended (u_1 .. u_{N-1}, K x_N), kept
 *                 in the workspace; after a fallback it is shifted again
 *   interpolation each controller alone (r_i = x~, lambda_i = 1, the others 0), from
 *                 the last (the outer controller) to the first
 * When no candidate is feasible (status ICGEN_STATUS_SOLVER_FALLBACK_INPUT_ONLY, 4):
 * MPC the terminal gain clamped into U, interpolation the last controller alone clamped
 * into U; only u in U is guaranteed then. A QP the solver proves infeasible gives status
 * 1 (outside the domain), unless a candidate is feasible (the proof was wrong: status 3).
 *
 * The input: MPC u~ = z_0 (the first NU entries); interpolation
 * u~ = K_1 (x~ - sum r_i) + sum u_i, u_i = K_i r_i, or for a saturated controller
 * clamp(K_i r_i, lambda_i u_lower, lambda_i u_upper) (= lambda_i sat(K_i r_i / lambda_i)),
 * 0 when lambda_i <= ICGEN_QP_C_ZERO; then clamped into the box U as a last safety net
 * (a polytopic U: into its bounding box, then scaled radially into U), and u = S_u u~.
 *
 * The including file provides:
 *   icgen_real, icgen_index       double; the smallest unsigned type holding every row
 *   icgen_qp_workspace            the caller's workspace type (see the header): the
 *                                 warm start (active[], n_active), the last call's
 *                                 iterations, the MPC fallback sequence (candidate[],
 *                                 candidate_valid) and the solver's scratch space of
 *                                 type icgen_qp_solver (the factors j, r of the working
 *                                 set, its rows act and multipliers lambda, q of them,
 *                                 the point z, this call's f and right-hand sides w,
 *                                 and a flag per row in_set), nothing of which is
 *                                 carried from one call to the next
 *   ICGEN_NX, ICGEN_NU            state and input dimensions
 *   ICGEN_QP_NZ, ICGEN_QP_N_ROWS  QP variables and inequality rows
 *   ICGEN_QP_N_DOMAIN             rows of the domain test
 *   ICGEN_QP_ITERATION_CAP        working-set changes per solve (see the banner)
 *   ICGEN_QP_TOL_PRIMAL, ICGEN_QP_ZERO_PIVOT, ICGEN_QP_C_ZERO   the tolerances above
 *   ICGEN_QP_HAS_LINEAR           1: f depends on x (MPC); 0: f = 0
 *   ICGEN_QP_MPC                  1: an MPC law; 0: an interpolation law
 *   ICGEN_QP_N_CONTROLLERS        interpolation: the controllers s (MPC: 1)
 *   ICGEN_OUT_OF_DOMAIN_SAFE      1: outside the domain icgen_safe_input; 0: the input
 *                                 of status 4
 *   icgen_qp_a[ICGEN_QP_N_ROWS][ICGEN_QP_NZ], icgen_qp_b0[ICGEN_QP_N_ROWS],
 *   icgen_qp_e[ICGEN_QP_N_ROWS][ICGEN_NX], icgen_qp_f[ICGEN_QP_NZ][ICGEN_NX],
 *   icgen_qp_j0[ICGEN_QP_NZ][ICGEN_QP_NZ]   the QP (J0 = L^-T, upper triangular)
 *   icgen_domain_a[ICGEN_QP_N_DOMAIN][ICGEN_NX], icgen_domain_b[ICGEN_QP_N_DOMAIN]
 *                                 the domain rows, their slack folded into b
 *   icgen_box_lower[ICGEN_NX], icgen_box_upper[ICGEN_NX]   the domain's bounding box
 *   icgen_x_unit_inv[ICGEN_NX], icgen_u_unit[ICGEN_NU]     1 / S_x and S_u
 *   icgen_u_lower[ICGEN_NU], icgen_u_upper[ICGEN_NU]       the box U (normalised; a
 *                                 polytopic U: its bounding box), also the saturation
 *                                 bounds (saturated controllers need a box U)
 *   ICGEN_N_U_ROWS                rows of a polytopic U (0 for a box U), and when not 0
 *                                 icgen_u_rows[ICGEN_N_U_ROWS][ICGEN_NU] and
 *                                 icgen_u_rhs[ICGEN_N_U_ROWS] (normalised, unit norm)
 *   icgen_safe_input[ICGEN_NU]    in the user's units
 *   MPC: icgen_gain_k[ICGEN_NU][ICGEN_NX] (the terminal gain), icgen_tail_x[ICGEN_NU]
 *        [ICGEN_NX] and icgen_tail_z[ICGEN_NU][ICGEN_QP_NZ] (K x_N = tail_x x~ + tail_z z)
 *   interpolation: icgen_gains[ICGEN_QP_N_CONTROLLERS][ICGEN_NU][ICGEN_NX],
 *        icgen_saturated[ICGEN_QP_N_CONTROLLERS]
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

/* Outcomes of one solve. */
#define ICGEN_QP_OPTIMAL 0
#define ICGEN_QP_INFEASIBLE 1
#define ICGEN_QP_FAILED 2

/* v - v is 0 for every finite v and NaN for NaN and both infinities. */
static int icgen_is_finite(icgen_real v)
{
    return (v - v) == (icgen_real)0;
}

static icgen_real icgen_abs(icgen_real v)
{
    return v < (icgen_real)0 ? -v : v;
}

/* The square root without libm: the argument brought into [1/4, 4) by exact powers of
 * two, then six Newton steps from (1 + v) / 2, which lies above the root, so that they
 * converge from above to full precision (relative error 1/4 at most, squared by each
 * step). The Rust kernel computes the same operations, so both round alike. */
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
    for (k = 0u; k < 33u && v < (icgen_real)0.25; ++k) {
        v *= (icgen_real)4;
        scale *= (icgen_real)0.5;
    }
    y = (icgen_real)0.5 * ((icgen_real)1 + v);
    for (k = 0u; k < 6u; ++k) {
        y = (icgen_real)0.5 * (y + v / y);
    }
    return y * scale;
}

/* No loop below is a plain copy or fill of an array (each is a select or arithmetic),
 * because compilers turn such loops into calls of memcpy, memmove or memset, and the
 * emitted code links against nothing. */

/* Dot products, summed from the first term (as the Rust kernel does). */
static icgen_real icgen_dot_nx(const icgen_real a[ICGEN_NX], const icgen_real x[ICGEN_NX])
{
    icgen_real s = (icgen_real)0;
    unsigned j;
    for (j = 0u; j < ICGEN_NX; ++j) {
        s += a[j] * x[j];
    }
    return s;
}

static icgen_real icgen_dot_nz(const icgen_real a[ICGEN_QP_NZ], const icgen_real z[ICGEN_QP_NZ])
{
    icgen_real s = (icgen_real)0;
    unsigned j;
    for (j = 0u; j < ICGEN_QP_NZ; ++j) {
        s += a[j] * z[j];
    }
    return s;
}

/* A Givens rotation (c, s) with c x + s y = r, -s x + c y = 0, scaled against overflow. */
static void icgen_givens(icgen_real x, icgen_real y, icgen_real *c, icgen_real *s, icgen_real *r)
{
    const icgen_real m = icgen_abs(x) > icgen_abs(y) ? icgen_abs(x) : icgen_abs(y);
    icgen_real xs;
    icgen_real ys;
    icgen_real h;
    if (y == (icgen_real)0) {
        *c = (icgen_real)1;
        *s = (icgen_real)0;
        *r = x;
        return;
    }
    xs = x / m;
    ys = y / m;
    h = m * icgen_sqrt(xs * xs + ys * ys);
    *c = x / h;
    *s = y / h;
    *r = h;
}

/* Columns k and k + 1 of J replaced by c J_k + s J_{k+1} and -s J_k + c J_{k+1}. */
static void icgen_qp_rotate_j(icgen_qp_solver *st, unsigned k, icgen_real c, icgen_real s)
{
    unsigned i;
    for (i = 0u; i < ICGEN_QP_NZ; ++i) {
        const icgen_real x = st->j[i][k];
        const icgen_real y = st->j[i][k + 1u];
        st->j[i][k] = c * x + s * y;
        st->j[i][k + 1u] = -s * x + c * y;
    }
}

/* d = J'a_k; returns whether the working set spans row k. */
static int icgen_qp_direction(const icgen_qp_solver *st, unsigned k, icgen_real d[ICGEN_QP_NZ])
{
    const icgen_real *a = icgen_qp_a[k];
    icgen_real all = (icgen_real)0;
    icgen_real free_part = (icgen_real)0;
    unsigned i;
    unsigned col;
    for (col = 0u; col < ICGEN_QP_NZ; ++col) {
        icgen_real v = (icgen_real)0;
        for (i = 0u; i < ICGEN_QP_NZ; ++i) {
            v += st->j[i][col] * a[i];
        }
        d[col] = v;
        all += v * v;
        if (col >= st->q) {
            free_part += v * v;
        }
    }
    return free_part <= ICGEN_QP_ZERO_PIVOT * ICGEN_QP_ZERO_PIVOT * all;
}

/* Appends row k with d = J'a_k (not spanned): rotations zero d below position q, and
 * the rest becomes R's new column. */
static void icgen_qp_add(icgen_qp_solver *st, unsigned k, icgen_real d[ICGEN_QP_NZ], icgen_real lambda)
{
    const unsigned q = st->q;
    unsigned i;
    for (i = ICGEN_QP_NZ - 1u; i > q; --i) {
        icgen_real c;
        icgen_real s;
        icgen_real r;
        icgen_givens(d[i - 1u], d[i], &c, &s, &r);
        if (s != (icgen_real)0) {
            icgen_qp_rotate_j(st, i - 1u, c, s);
            d[i - 1u] = r;
            d[i] = (icgen_real)0;
        }
    }
    for (i = 0u; i <= q; ++i) {
        st->r[i][q] = d[i];
    }
    st->act[q] = (icgen_index)k;
    st->lambda[q] = lambda;
    st->in_set[k] = 1u;
    st->q = q + 1u;
}

/* Removes the row at working-set position pos: R's columns shift left and rotations of
 * rows i, i + 1 (and of J's columns) restore the triangle. */
static void icgen_qp_remove(icgen_qp_solver *st, unsigned pos)
{
    const unsigned q = st->q;
    unsigned i;
    unsigned col;
    st->in_set[st->act[pos]] = 0u;
    for (col = pos; col + 1u < q; ++col) {
        for (i = 0u; i < q; ++i) {
            st->r[i][col] = st->r[i][col + 1u];
        }
        st->act[col] = st->act[col + 1u];
        st->lambda[col] = st->lambda[col + 1u];
    }
    for (i = 0u; i < q; ++i) {
        st->r[i][q - 1u] = (icgen_real)0;
    }
    for (i = pos; i + 1u < q; ++i) {
        icgen_real c;
        icgen_real s;
        icgen_real rr;
        icgen_givens(st->r[i][i], st->r[i + 1u][i], &c, &s, &rr);
        if (s != (icgen_real)0) {
            for (col = i + 1u; col + 1u < q; ++col) {
                const icgen_real x = st->r[i][col];
                const icgen_real y = st->r[i + 1u][col];
                st->r[i][col] = c * x + s * y;
                st->r[i + 1u][col] = -s * x + c * y;
            }
            st->r[i][i] = rr;
            st->r[i + 1u][i] = (icgen_real)0;
            icgen_qp_rotate_j(st, i, c, s);
        }
    }
    st->q = q - 1u;
}

/* The minimiser on the working set and its multipliers, from the factors:
 * z = J_1 R^-T c_A - J_2 J_2'f, lambda = -R^-1 (R^-T c_A + J_1'f). */
static void icgen_qp_refresh(icgen_qp_solver *st)
{
    const unsigned q = st->q;
    icgen_real y[ICGEN_QP_NZ];
    icgen_real jtf[ICGEN_QP_NZ];
    unsigned i;
    unsigned k;
    for (i = 0u; i < q; ++i) {
        icgen_real v = st->w[st->act[i]];
        for (k = 0u; k < i; ++k) {
            v -= st->r[k][i] * y[k];
        }
        y[i] = v / st->r[i][i];
    }
    for (k = 0u; k < ICGEN_QP_NZ; ++k) {
        icgen_real v = (icgen_real)0;
        for (i = 0u; i < ICGEN_QP_NZ; ++i) {
            v += st->j[i][k] * st->f[i];
        }
        jtf[k] = v;
    }
    for (i = q; i < ICGEN_QP_NZ; ++i) {
        y[i] = -jtf[i];
    }
    for (i = 0u; i < ICGEN_QP_NZ; ++i) {
        icgen_real v = (icgen_real)0;
        for (k = 0u; k < ICGEN_QP_NZ; ++k) {
            v += st->j[i][k] * y[k];
        }
        st->z[i] = v;
    }
    for (i = q; i-- > 0u;) {
        icgen_real v = -(y[i] + jtf[i]);
        for (k = i + 1u; k < q; ++k) {
            v -= st->r[i][k] * st->lambda[k];
        }
        st->lambda[i] = v / st->r[i][i];
    }
}

/* One solve from the working set warm[0 .. n_warm) (rows out of range and repeats are
 * skipped); *made receives the working-set changes of the iterations. */
static int icgen_qp_solve(icgen_qp_solver *st, const icgen_index *warm, unsigned n_warm, unsigned *made)
{
    icgen_real d[ICGEN_QP_NZ];
    icgen_real step[ICGEN_QP_NZ];
    unsigned i;
    unsigned k;
    unsigned outer;
    unsigned changes = 0u;

    /* J = J0 + 0 and R = 0 * J0 (the signs of zeros aside, J0 and 0), and no row in the
     * working set (w is finite, so w != w is 0): arithmetic, not copies and fills. */
    for (i = 0u; i < ICGEN_QP_NZ; ++i) {
        for (k = 0u; k < ICGEN_QP_NZ; ++k) {
            st->j[i][k] = icgen_qp_j0[i][k] + (icgen_real)0;
            st->r[i][k] = icgen_qp_j0[i][k] * (icgen_real)0;
        }
    }
    for (k = 0u; k < ICGEN_QP_N_ROWS; ++k) {
        st->in_set[k] = (unsigned char)(st->w[k] != st->w[k]);
    }
    st->q = 0u;
    *made = 0u;
    for (i = 0u; i < n_warm && i < ICGEN_QP_NZ; ++i) {
        const unsigned row = (unsigned)warm[i];
        if (row < ICGEN_QP_N_ROWS && !st->in_set[row] && !icgen_qp_direction(st, row, d)) {
            icgen_qp_add(st, row, d, (icgen_real)0);
        }
    }
    /* Dual feasibility of the initial working set: drop the most negative multiplier
     * until none is negative (at most NZ drops). */
    for (k = 0u; k <= ICGEN_QP_NZ; ++k) {
        unsigned worst = ICGEN_QP_NZ;
        icgen_real most = (icgen_real)0;
        icgen_qp_refresh(st);
        for (i = 0u; i < st->q; ++i) {
            if (st->lambda[i] < most) {
                most = st->lambda[i];
                worst = i;
            }
        }
        if (worst == ICGEN_QP_NZ) {
            break;
        }
        icgen_qp_remove(st, worst);
    }

    for (outer = 0u; outer <= ICGEN_QP_ITERATION_CAP; ++outer) {
        icgen_real best = ICGEN_QP_TOL_PRIMAL;
        unsigned p = ICGEN_QP_N_ROWS;
        icgen_real lambda_p = (icgen_real)0;
        /* Step 1: the most violated row. */
        for (k = 0u; k < ICGEN_QP_N_ROWS; ++k) {
            if (!st->in_set[k]) {
                const icgen_real v = icgen_dot_nz(icgen_qp_a[k], st->z) - st->w[k];
                if (v > best) {
                    best = v;
                    p = k;
                }
            }
        }
        if (p == ICGEN_QP_N_ROWS) {
            /* A NaN point violates no row: only a finite one is an optimum. */
            for (i = 0u; i < ICGEN_QP_NZ; ++i) {
                if (!icgen_is_finite(st->z[i])) {
                    return ICGEN_QP_FAILED;
                }
            }
            return ICGEN_QP_OPTIMAL;
        }
        /* Step 2: raise p's multiplier until p holds, dropping rows on the way. */
        for (;;) {
            const int spanned = icgen_qp_direction(st, p, d);
            const unsigned q = st->q;
            icgen_real viol;
            icgen_real d2 = (icgen_real)0;
            icgen_real t;
            icgen_real t1 = (icgen_real)0;
            unsigned pos = ICGEN_QP_NZ;
            int full;
            if (++changes > ICGEN_QP_ITERATION_CAP) {
                *made = changes - 1u;
                return ICGEN_QP_FAILED;
            }
            /* step = R^-1 d_1, the multipliers' rate of change. */
            for (i = q; i-- > 0u;) {
                icgen_real v = d[i];
                for (k = i + 1u; k < q; ++k) {
                    v -= st->r[i][k] * step[k];
                }
                step[i] = v / st->r[i][i];
            }
            viol = icgen_dot_nz(icgen_qp_a[p], st->z) - st->w[p];
            for (i = q; i < ICGEN_QP_NZ; ++i) {
                d2 += d[i] * d[i];
            }
            for (i = 0u; i < q; ++i) {
                if (step[i] > ICGEN_QP_ZERO_PIVOT) {
                    const icgen_real li = st->lambda[i] > (icgen_real)0 ? st->lambda[i] : (icgen_real)0;
                    const icgen_real ti = li / step[i];
                    if (pos == ICGEN_QP_NZ || ti < t1) {
                        t1 = ti;
                        pos = i;
                    }
                }
            }
            if (spanned) {
                if (pos == ICGEN_QP_NZ) {
                    *made = changes;
                    return ICGEN_QP_INFEASIBLE;
                }
                full = 0;
                t = t1;
            } else if (pos != ICGEN_QP_NZ && t1 < viol / d2) {
                full = 0;
                t = t1;
            } else {
                full = 1;
                t = viol / d2;
            }
            if (!spanned) {
                /* z -= t J_2 d_2. */
                for (i = 0u; i < ICGEN_QP_NZ; ++i) {
                    icgen_real v = (icgen_real)0;
                    for (k = q; k < ICGEN_QP_NZ; ++k) {
                        v += st->j[i][k] * d[k];
                    }
                    st->z[i] -= t * v;
                }
            }
            for (i = 0u; i < q; ++i) {
                st->lambda[i] -= t * step[i];
            }
            lambda_p += t;
            if (full) {
                icgen_qp_add(st, p, d, lambda_p);
                icgen_qp_refresh(st);
                break;
            }
            icgen_qp_remove(st, pos);
        }
        *made = changes;
    }
    *made = changes;
    return ICGEN_QP_FAILED;
}

/* Whether the point z satisfies every row at this call's right-hand sides within
 * ICGEN_QP_TOL_PRIMAL (written so that a NaN fails). */
static int icgen_qp_feasible(const icgen_real z[ICGEN_QP_NZ], const icgen_real w[ICGEN_QP_N_ROWS])
{
    unsigned k;
    for (k = 0u; k < ICGEN_QP_N_ROWS; ++k) {
        if (!(icgen_dot_nz(icgen_qp_a[k], z) - w[k] <= ICGEN_QP_TOL_PRIMAL)) {
            return 0;
        }
    }
    return 1;
}

/* u~ clamped into the box U (a polytopic U: into its bounding box, then scaled radially
 * towards the origin, which lies inside U, until every row of U holds), then in the
 * user's units. */
static void icgen_qp_output(icgen_real u[ICGEN_NU])
{
    unsigned i;
#if ICGEN_N_U_ROWS > 0
    icgen_real scale = (icgen_real)1;
    unsigned r;
#endif
    for (i = 0u; i < ICGEN_NU; ++i) {
        if (u[i] < icgen_u_lower[i]) {
            u[i] = icgen_u_lower[i];
        } else if (u[i] > icgen_u_upper[i]) {
            u[i] = icgen_u_upper[i];
        }
    }
#if ICGEN_N_U_ROWS > 0
    for (r = 0u; r < ICGEN_N_U_ROWS; ++r) {
        icgen_real s = (icgen_real)0;
        for (i = 0u; i < ICGEN_NU; ++i) {
            s += icgen_u_rows[r][i] * u[i];
        }
        if (s > icgen_u_rhs[r]) {
            const icgen_real q = icgen_u_rhs[r] / s;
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

/* The input of the QP point z at the normalised state xs, in the user's units. */
static void icgen_qp_input(const icgen_real xs[ICGEN_NX], const icgen_real z[ICGEN_QP_NZ], icgen_real u[ICGEN_NU])
{
    unsigned i;
#if ICGEN_QP_MPC
    (void)xs;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = z[i] + (icgen_real)0;
    }
#else
    unsigned c;
    unsigned j;
    for (i = 0u; i < ICGEN_NU; ++i) {
        /* K_1 r_1 with r_1 = x~ - sum r_i. */
        icgen_real v = (icgen_real)0;
        for (j = 0u; j < ICGEN_NX; ++j) {
            icgen_real r1 = xs[j];
            for (c = 1u; c < ICGEN_QP_N_CONTROLLERS; ++c) {
                r1 -= z[(c - 1u) * ICGEN_NX + j];
            }
            v += icgen_gains[0][i][j] * r1;
        }
        for (c = 1u; c < ICGEN_QP_N_CONTROLLERS; ++c) {
            const icgen_real *r = &z[(c - 1u) * ICGEN_NX];
            const icgen_real lambda = z[(ICGEN_QP_N_CONTROLLERS - 1u) * ICGEN_NX + c - 1u];
            const icgen_real kr = icgen_dot_nx(icgen_gains[c][i], r);
            if (!icgen_saturated[c]) {
                v += kr;
            } else if (lambda > ICGEN_QP_C_ZERO) {
                const icgen_real lo = lambda * icgen_u_lower[i];
                const icgen_real hi = lambda * icgen_u_upper[i];
                v += kr < lo ? lo : (kr > hi ? hi : kr);
            }
        }
        u[i] = v;
    }
#endif
    icgen_qp_output(u);
}

#if ICGEN_QP_MPC
/* The shifted sequence (z_1 .. z_{N-1}, K x_N) of the sequence z at the normalised state
 * xs, into out; out may be z itself (K x_N is computed first, and every entry is read
 * before it is written). */
static void icgen_qp_shift(const icgen_real xs[ICGEN_NX], const icgen_real *z, icgen_real *out)
{
    icgen_real tail[ICGEN_NU];
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        tail[i] = icgen_dot_nx(icgen_tail_x[i], xs) + icgen_dot_nz(icgen_tail_z[i], z);
    }
    for (i = 0u; i + ICGEN_NU < ICGEN_QP_NZ; ++i) {
        out[i] = z[i + ICGEN_NU] + (icgen_real)0;
    }
    for (i = 0u; i < ICGEN_NU; ++i) {
        out[ICGEN_QP_NZ - ICGEN_NU + i] = tail[i];
    }
}
#endif

#if !ICGEN_QP_MPC
/* The point of controller c alone (0-based): r_c = x~, lambda_c = 1, the rest 0 (z = 0
 * for the first controller). */
static void icgen_qp_alone(const icgen_real xs[ICGEN_NX], unsigned c, icgen_real z[ICGEN_QP_NZ])
{
    const unsigned r0 = (c - 1u) * ICGEN_NX;
    const unsigned lambda = (ICGEN_QP_N_CONTROLLERS - 1u) * ICGEN_NX + c - 1u;
    unsigned i;
    for (i = 0u; i < ICGEN_QP_NZ; ++i) {
        if (c > 0u && i >= r0 && i < r0 + ICGEN_NX) {
            z[i] = xs[i - r0];
        } else {
            z[i] = c > 0u && i == lambda ? (icgen_real)1 : (icgen_real)0;
        }
    }
}
#endif

/* The input of status 4 (and, with the "clamp" policy, of a state outside the domain):
 * MPC the terminal gain K x~, interpolation the last controller alone; into U. */
static void icgen_qp_simple_input(const icgen_real xs[ICGEN_NX], icgen_real u[ICGEN_NU])
{
#if ICGEN_QP_MPC
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = icgen_dot_nx(icgen_gain_k[i], xs);
    }
    icgen_qp_output(u);
#else
    icgen_real z[ICGEN_QP_NZ];
    icgen_qp_alone(xs, ICGEN_QP_N_CONTROLLERS - 1u, z);
    icgen_qp_input(xs, z, u);
#endif
}

/* The output for a finite state outside the domain. */
static void icgen_qp_outside(const icgen_real xs[ICGEN_NX], icgen_real u[ICGEN_NU])
{
#if ICGEN_OUT_OF_DOMAIN_SAFE
    unsigned i;
    (void)xs;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = icgen_safe_input[i];
    }
#else
    icgen_qp_simple_input(xs, u);
#endif
}

/* A point for the fallback, checked feasible at this call's right-hand sides (see the
 * header), or null: MPC the workspace's shifted sequence, interpolation a controller
 * alone built in z. */
static const icgen_real *icgen_qp_candidate(const icgen_real xs[ICGEN_NX], icgen_qp_workspace *ws, icgen_real z[ICGEN_QP_NZ])
{
#if ICGEN_QP_MPC
    (void)xs;
    (void)z;
    return ws->candidate_valid && icgen_qp_feasible(ws->candidate, ws->scratch.w) ? ws->candidate : 0;
#else
    unsigned c;
    for (c = ICGEN_QP_N_CONTROLLERS; c-- > 0u;) {
        icgen_qp_alone(xs, c, z);
        if (icgen_qp_feasible(z, ws->scratch.w)) {
            return z;
        }
    }
    return 0;
#endif
}

/* Sets the workspace to the cold start (no working set, no MPC candidate). */
static void icgen_qp_reset(icgen_qp_workspace *ws)
{
    ws->n_active = 0u;
    ws->iterations = 0u;
    ws->candidate_valid = 0u;
}

/* Evaluates the law at x (user units) into u (user units); returns an ICGEN_STATUS_*
 * code. ws holds the warm start and receives this call's working set (and for MPC the
 * shifted sequence); null gives a cold start in a workspace on the stack. */
static int icgen_qp_evaluate(const icgen_real x[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_qp_workspace *ws)
{
    icgen_qp_workspace local;
    icgen_real xs[ICGEN_NX];
    icgen_real zc[ICGEN_QP_NZ];
    const icgen_real *fallback;
    unsigned made = 0u;
    unsigned i;
    unsigned k;
    int run;

    if (ws == 0) {
        icgen_qp_reset(&local);
        ws = &local;
    }
    ws->iterations = 0u;
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!icgen_is_finite(x[i])) {
            for (k = 0u; k < ICGEN_NU; ++k) {
                u[k] = icgen_safe_input[k];
            }
            return ICGEN_STATUS_NOT_FINITE;
        }
        xs[i] = x[i] * icgen_x_unit_inv[i];
    }
    /* The box first, so that the rows below only meet bounded states. */
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!(xs[i] >= icgen_box_lower[i] && xs[i] <= icgen_box_upper[i])) {
            icgen_qp_outside(xs, u);
            return ICGEN_STATUS_OUT_OF_DOMAIN;
        }
    }
    for (k = 0u; k < ICGEN_QP_N_DOMAIN; ++k) {
        if (!(icgen_dot_nx(icgen_domain_a[k], xs) <= icgen_domain_b[k])) {
            icgen_qp_outside(xs, u);
            return ICGEN_STATUS_OUT_OF_DOMAIN;
        }
    }
    for (k = 0u; k < ICGEN_QP_N_ROWS; ++k) {
        ws->scratch.w[k] = icgen_qp_b0[k] + icgen_dot_nx(icgen_qp_e[k], xs);
    }
    for (i = 0u; i < ICGEN_QP_NZ; ++i) {
#if ICGEN_QP_HAS_LINEAR
        ws->scratch.f[i] = icgen_dot_nx(icgen_qp_f[i], xs);
#else
        ws->scratch.f[i] = (icgen_real)0;
#endif
    }

    run = icgen_qp_solve(&ws->scratch, ws->active, ws->n_active, &made);
    if (run == ICGEN_QP_FAILED && ws->n_active > 0u) {
        unsigned again = 0u;
        run = icgen_qp_solve(&ws->scratch, ws->active, 0u, &again);
        made += again;
    }
    ws->iterations = made;
    if (run == ICGEN_QP_OPTIMAL) {
        for (i = 0u; i < ICGEN_QP_NZ; ++i) {
            ws->active[i] = i < ws->scratch.q ? ws->scratch.act[i] : (icgen_index)0;
        }
        ws->n_active = ws->scratch.q;
        icgen_qp_input(xs, ws->scratch.z, u);
#if ICGEN_QP_MPC
        icgen_qp_shift(xs, ws->scratch.z, ws->candidate);
        ws->candidate_valid = 1u;
#endif
        return ICGEN_STATUS_IN_DOMAIN;
    }
    ws->n_active = 0u;
    fallback = icgen_qp_candidate(xs, ws, zc);
    if (fallback != 0) {
        icgen_qp_input(xs, fallback, u);
#if ICGEN_QP_MPC
        icgen_qp_shift(xs, ws->candidate, ws->candidate);
#endif
        return ICGEN_STATUS_SOLVER_FALLBACK;
    }
#if ICGEN_QP_MPC
    ws->candidate_valid = 0u;
#endif
    if (run == ICGEN_QP_INFEASIBLE) {
        icgen_qp_outside(xs, u);
        return ICGEN_STATUS_OUT_OF_DOMAIN;
    }
    icgen_qp_simple_input(xs, u);
    return ICGEN_STATUS_SOLVER_FALLBACK_INPUT_ONLY;
}
