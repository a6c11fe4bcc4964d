/*
 * icgen runtime LP kernel: the implicit vertex control law (law.kind = "vertex",
 * law.explicit = false, Sect. 3.4). Inserted after icgen_lp_base.c and icgen_lp_vertex.c:
 * vertex control at x is exactly vertex control's LP (3.46) at x over the stored
 * vertices of C_N, which icgen_lp_vertex.c solves (the same kernel as the vertex outer
 * controller of the interpolating LP law); this file adds the domain check, the units,
 * the statuses and the fallback. C99, freestanding: no heap, no stdio, no libm, no
 * recursion, no global mutable state; every loop is bounded by a compile-time constant.
 *
 * The coefficient returned with the input is the gauge of x in C_N, sum beta* of (3.46)
 * (0 at the origin, at most 1 in C_N): vertex control's Lyapunov function.
 *
 * Steps:
 *   1. a NaN or an infinity in x: the safe input, status 2 (the workspace untouched);
 *   2. x~ = x / S_x outside the bounding box or beyond a row of C_N by more than its
 *      slack: status 1, the safe input (ICGEN_OUT_OF_DOMAIN_SAFE) or vertex control at
 *      x~ from the cold basis, clamped into U (the workspace untouched);
 *   3. (3.46) at x~ from the workspace's basis (a bad start restarts from the cold
 *      basis); should the warm run fail otherwise (the iteration cap, a singular basis,
 *      no entering vertex), once more from the cold basis; the optimal basis goes to the
 *      workspace; u = sum beta_k u_{B_k}, clamped into the box U as a last safety net
 *      (with a polytopic U: into its bounding box, and then every row of U must hold
 *      within ICGEN_U_TOL, else the safe input with status 3: the vertex values lie in U,
 *      so only a numerical failure can get there), status 0;
 *   4. should the cold run fail too: the safe input, status 3, the workspace at the cold
 *      basis. Nothing else is known admissible at every state of C_N without solving
 *      (3.46): the safe input is in U, but its successor need not lie in C_N (it does at
 *      the origin's neighbourhood only when the plant allows it). With the generator's
 *      cap (a multiple of the most pivots a cold start needed over sampled states of
 *      C_N) it never happened on icgen's test states.
 *
 * Reads, besides the tables of icgen_lp_vertex.c (all normalised):
 *   ICGEN_VX_N_DOMAIN                  rows of C_N
 *   icgen_vx_domain[ICGEN_VX_N_DOMAIN][ICGEN_NX + 1]
 *                                      the rows (F_i, -g_i) / |(F_i, -g_i)|: x~ passes
 *                                      row i when F_i x~ - g_i, so scaled, is at most
 *   icgen_vx_domain_slack[ICGEN_VX_N_DOMAIN]   its slack
 *   icgen_box_lower[ICGEN_NX], icgen_box_upper[ICGEN_NX]   the bounding box of C_N,
 *                                      with the slack
 *   icgen_x_unit_inv[ICGEN_NX], icgen_u_unit[ICGEN_NU]     1 / S_x and S_u
 *   icgen_u_lower[ICGEN_NU], icgen_u_upper[ICGEN_NU]       the box U (a polytopic U: its
 *                                      bounding box)
 *   ICGEN_N_U_ROWS                     rows of a polytopic U (0 for a box U), and when
 *                                      not 0: icgen_u_rows[ICGEN_N_U_ROWS][ICGEN_NU],
 *                                      icgen_u_rhs[ICGEN_N_U_ROWS] (normalised, unit
 *                                      norm) and ICGEN_U_TOL
 *   icgen_safe_input[ICGEN_NU]         in the user's units
 *   ICGEN_OUT_OF_DOMAIN_SAFE           1: outside, the safe input; 0: vertex control
 */

/* Clamps u (normalised) into the box U. */
static void icgen_vx_into_input_box(icgen_real u[ICGEN_NU])
{
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        if (u[i] < icgen_u_lower[i]) {
            u[i] = icgen_u_lower[i];
        } else if (u[i] > icgen_u_upper[i]) {
            u[i] = icgen_u_upper[i];
        }
    }
}

/* The safe input (user units). */
static void icgen_vx_safe_output(icgen_real u[ICGEN_NU])
{
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = icgen_safe_input[i];
    }
}

/* u (normalised) clamped into the box U (a polytopic U: its bounding box), then checked
 * against the rows of a polytopic U; scaled into the user's units. Returns 0 (u then
 * unspecified) when a row of U fails by more than ICGEN_U_TOL, or on a NaN. */
static int icgen_vx_user_output(icgen_real u[ICGEN_NU])
{
    unsigned i;
    icgen_vx_into_input_box(u);
#if ICGEN_N_U_ROWS > 0
    for (i = 0u; i < ICGEN_N_U_ROWS; ++i) {
        icgen_real s = (icgen_real)0;
        unsigned j;
        for (j = 0u; j < ICGEN_NU; ++j) {
            s += icgen_u_rows[i][j] * u[j];
        }
        if (!(s - icgen_u_rhs[i] <= ICGEN_U_TOL)) {
            return 0;
        }
    }
#endif
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] *= icgen_u_unit[i];
    }
    return 1;
}

/* Vertex control at xs from work (updated as icgen_vx_control does) into u, and the
 * gauge sum beta* into *gauge; *made accumulates the pivots. Returns 0 on failure. */
static int icgen_vx_law_run(const icgen_real xs[ICGEN_NX], icgen_vindex work[ICGEN_NX], icgen_real u[ICGEN_NU],
                            icgen_real *gauge, unsigned *made)
{
    icgen_vx_lu f;
    icgen_real lambda[ICGEN_NX];
    unsigned k;
    if (!icgen_vx_control(xs, u, work, made)) {
        return 0;
    }
    /* The gauge: the multipliers of the optimal basis in the workspace copy, as the run
     * summed them into u (negative ones count 0). One factorisation more. */
    if (!icgen_vx_factor(work, &f)) {
        return 0;
    }
    icgen_vx_solve_transposed(&f, xs, lambda);
    *gauge = (icgen_real)0;
    for (k = 0u; k < ICGEN_NX; ++k) {
        if (lambda[k] > (icgen_real)0) {
            *gauge += lambda[k];
        }
    }
    return 1;
}

/* Evaluates vertex control at x (user units) into u (user units) and *c (the gauge;
 * 1 for statuses 1, 2 and 3); returns an ICGEN_STATUS_* code. basis is the warm start
 * (replaced by the optimal basis, by the cold basis after a failure), or null for a
 * cold start on every call; *pivots (when not null) receives this call's pivots. */
static int icgen_vx_evaluate(const icgen_real x[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_real *c,
                             icgen_vindex *basis, unsigned *pivots)
{
    icgen_real xs[ICGEN_NX];
    icgen_vindex work[ICGEN_NX];
    icgen_real gauge = (icgen_real)0;
    unsigned made = 0u;
    unsigned i;
    unsigned k;
    int in_domain = 1;
    int solved;

    if (pivots != 0) {
        *pivots = 0u;
    }
    *c = (icgen_real)1;
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!icgen_is_finite(x[i])) {
            icgen_vx_safe_output(u);
            return ICGEN_STATUS_NOT_FINITE;
        }
        xs[i] = x[i] * icgen_x_unit_inv[i];
    }
    /* The box first, so that the rows only meet bounded states. */
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!(xs[i] >= icgen_box_lower[i] && xs[i] <= icgen_box_upper[i])) {
            in_domain = 0;
        }
    }
    for (i = 0u; in_domain && i < ICGEN_VX_N_DOMAIN; ++i) {
        const icgen_real v = icgen_dot_nx(icgen_vx_domain[i], xs) + icgen_vx_domain[i][ICGEN_NX];
        if (!(v <= icgen_vx_domain_slack[i])) {
            in_domain = 0;
        }
    }
    if (!in_domain) {
#if ICGEN_OUT_OF_DOMAIN_SAFE
        icgen_vx_safe_output(u);
#else
        /* Vertex control from the cold basis (the workspace is left as it is outside the
         * domain); the safe input should its LP fail. */
        for (k = 0u; k < ICGEN_NX; ++k) {
            work[k] = icgen_vx_cold_basis[k];
        }
        if (!icgen_vx_control(xs, u, work, &made) || !icgen_vx_user_output(u)) {
            icgen_vx_safe_output(u);
        }
        if (pivots != 0) {
            *pivots = made;
        }
#endif
        return ICGEN_STATUS_OUT_OF_DOMAIN;
    }

    for (k = 0u; k < ICGEN_NX; ++k) {
        work[k] = basis != 0 ? basis[k] : icgen_vx_cold_basis[k];
    }
    solved = icgen_vx_law_run(xs, work, u, &gauge, &made);
    if (!solved && basis != 0) {
        /* The warm run failed (icgen_vx_control reset work to the cold basis): once more
         * from the cold basis. */
        solved = icgen_vx_law_run(xs, work, u, &gauge, &made);
    }
    if (pivots != 0) {
        *pivots = made;
    }
    if (basis != 0) {
        for (k = 0u; k < ICGEN_NX; ++k) {
            basis[k] = solved ? work[k] : icgen_vx_cold_basis[k];
        }
    }
    if (!solved || !icgen_vx_user_output(u)) {
        icgen_vx_safe_output(u);
        return ICGEN_STATUS_SOLVER_FALLBACK;
    }
    *c = gauge;
    return ICGEN_STATUS_IN_DOMAIN;
}
