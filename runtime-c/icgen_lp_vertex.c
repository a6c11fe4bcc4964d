/*
 * icgen runtime LP kernel, the outer controller: vertex control over C_N (Sect. 3.4) in
 * its LP form (3.46), over the stored vertices, without a triangulation. Inserted after
 * icgen_lp_base.c (icgen_abs, icgen_dot_nx) and, in an interpolating law, after
 * icgen_lp.c, whose header explains that law (icgen_lp_vertex_outer.c then follows and
 * defines the two functions icgen_lp.c declares); in the implicit vertex control law
 * (law.kind = "vertex") icgen_lp_vertex_law.c follows instead.
 *
 * (3.46): minimise sum beta_i subject to sum beta_i v_i = r, 0 <= beta_i <= 1, and
 * u = sum beta_i u_i. For r in C_N (the origin in its interior) sum beta* is the gauge of
 * r, at most 1, so the upper bounds never bind and are dropped; what is left is the dual
 * of  maximise r.y  subject to  v_j.y <= 1 for every vertex j,  an LP over the polar set
 * of C_N, which is bounded and does not depend on r. It is solved by the primal simplex
 * method over bases of ICGEN_NX vertices: a basis B gives the point y = V_B^-1 1 and the
 * multipliers lambda = V_B^-T r, the beta of the basis vertices (r = sum lambda_k
 * v_{B_k}). A basis is feasible or not whatever r is, so the previous call's optimal basis
 * (the warm start, in the caller's workspace) is a feasible start for every state: no
 * phase 1. The cold basis is a facet of C_N (the generator's choice, checked).
 *
 * Rules (identical in the generator's in-process version, icgen::opt::vertex_lp, and in
 * the Rust kernel):
 *   leaving vertex   the most negative multiplier below -ICGEN_VX_TOL_DUAL (the first on
 *                    ties); after ICGEN_VX_DEGENERATE_RUN pivots in a row without
 *                    progress, Bland's rule for the rest of the call: the smallest
 *                    vertex index
 *   entering vertex  the ratio test over the vertices outside the basis with
 *                    a_j = v_j.d > ICGEN_VX_TOL_PIVOT (V_B d = -e_leave): the least
 *                    max(0, 1 - v_j.y) / a_j, ties to the larger a_j (Bland: the smaller
 *                    index)
 *   optimal          every multiplier at least -ICGEN_VX_TOL_DUAL; beta = max(lambda, 0)
 *   failure          an LU pivot below ICGEN_VX_TOL_SINGULAR, no entering vertex, or
 *                    ICGEN_VX_ITERATION_CAP pivots; a bad start (an index out of range, a
 *                    singular basis, or y outside the polar set by more than
 *                    ICGEN_VX_TOL_PRIMAL, i.e. a corrupted workspace) restarts once from
 *                    the cold basis. On failure the workspace gets the cold basis.
 *
 * Reads (all normalised):
 *   ICGEN_VX_N                          vertices of C_N
 *   ICGEN_VX_ITERATION_CAP, ICGEN_VX_DEGENERATE_RUN, ICGEN_VX_TOL_PRIMAL,
 *   ICGEN_VX_TOL_DUAL, ICGEN_VX_TOL_PIVOT, ICGEN_VX_TOL_SINGULAR   the rules above
 *   icgen_vx_v[ICGEN_VX_N][ICGEN_NX]    the vertices
 *   icgen_vx_u[ICGEN_VX_N][ICGEN_NU]    their control values
 *   icgen_vx_cold_basis[ICGEN_NX]       the cold basis
 */

#define ICGEN_VX_OPTIMAL 0
#define ICGEN_VX_BAD_START 1
#define ICGEN_VX_FAILED 2

/* P M = L U of the matrix whose rows are the basis vertices, as icgen_lp_lu. */
typedef struct {
    icgen_real m[ICGEN_NX][ICGEN_NX];
    unsigned perm[ICGEN_NX];
} icgen_vx_lu;

/* Returns 0 when a pivot is below ICGEN_VX_TOL_SINGULAR (or NaN). */
static int icgen_vx_factor(const icgen_vindex basis[ICGEN_NX], icgen_vx_lu *f)
{
    unsigned i;
    unsigned j;
    unsigned k;
    for (k = 0u; k < ICGEN_NX; ++k) {
        for (j = 0u; j < ICGEN_NX; ++j) {
            f->m[k][j] = icgen_vx_v[basis[k]][j];
        }
        f->perm[k] = k;
    }
    for (j = 0u; j < ICGEN_NX; ++j) {
        unsigned p = j;
        for (i = j + 1u; i < ICGEN_NX; ++i) {
            if (icgen_abs(f->m[i][j]) > icgen_abs(f->m[p][j])) {
                p = i;
            }
        }
        if (!(icgen_abs(f->m[p][j]) >= ICGEN_VX_TOL_SINGULAR)) {
            return 0;
        }
        if (p != j) {
            const unsigned t = f->perm[j];
            for (k = 0u; k < ICGEN_NX; ++k) {
                const icgen_real v = f->m[j][k];
                f->m[j][k] = f->m[p][k];
                f->m[p][k] = v;
            }
            f->perm[j] = f->perm[p];
            f->perm[p] = t;
        }
        for (i = j + 1u; i < ICGEN_NX; ++i) {
            const icgen_real l = f->m[i][j] / f->m[j][j];
            f->m[i][j] = l;
            for (k = j + 1u; k < ICGEN_NX; ++k) {
                f->m[i][k] -= l * f->m[j][k];
            }
        }
    }
    return 1;
}

/* M x = b. */
static void icgen_vx_solve(const icgen_vx_lu *f, const icgen_real b[ICGEN_NX], icgen_real x[ICGEN_NX])
{
    unsigned i;
    unsigned k;
    for (i = 0u; i < ICGEN_NX; ++i) {
        x[i] = b[f->perm[i]];
    }
    for (i = 0u; i < ICGEN_NX; ++i) {
        icgen_real s = x[i];
        for (k = 0u; k < i; ++k) {
            s -= f->m[i][k] * x[k];
        }
        x[i] = s;
    }
    for (i = ICGEN_NX; i-- > 0u;) {
        icgen_real s = x[i];
        for (k = i + 1u; k < ICGEN_NX; ++k) {
            s -= f->m[i][k] * x[k];
        }
        x[i] = s / f->m[i][i];
    }
}

/* M^T x = b. */
static void icgen_vx_solve_transposed(const icgen_vx_lu *f, const icgen_real b[ICGEN_NX], icgen_real x[ICGEN_NX])
{
    icgen_real w[ICGEN_NX];
    unsigned i;
    unsigned k;
    for (i = 0u; i < ICGEN_NX; ++i) {
        icgen_real s = b[i];
        for (k = 0u; k < i; ++k) {
            s -= f->m[k][i] * w[k];
        }
        w[i] = s / f->m[i][i];
    }
    for (i = ICGEN_NX; i-- > 0u;) {
        icgen_real s = w[i];
        for (k = i + 1u; k < ICGEN_NX; ++k) {
            s -= f->m[k][i] * w[k];
        }
        w[i] = s;
    }
    for (i = 0u; i < ICGEN_NX; ++i) {
        x[f->perm[i]] = w[i];
    }
}

/* One run of the primal simplex method at r from basis (updated in place); u receives
 * sum beta_k u_{B_k} at the optimum, *made the pivots. */
static int icgen_vx_run(const icgen_real r[ICGEN_NX], icgen_vindex basis[ICGEN_NX], icgen_real u[ICGEN_NU],
                        unsigned *made)
{
    icgen_vx_lu f;
    icgen_real ones[ICGEN_NX];
    icgen_real y[ICGEN_NX];
    icgen_real lambda[ICGEN_NX];
    icgen_real e[ICGEN_NX];
    icgen_real d[ICGEN_NX];
    unsigned degenerate = 0u;
    int bland = 0;
    unsigned iteration;
    unsigned i;
    unsigned j;
    unsigned k;

    *made = 0u;
    for (k = 0u; k < ICGEN_NX; ++k) {
        if (basis[k] >= ICGEN_VX_N) {
            return ICGEN_VX_BAD_START;
        }
        ones[k] = (icgen_real)1;
    }
    for (iteration = 0u; iteration <= ICGEN_VX_ITERATION_CAP; ++iteration) {
        unsigned leave = ICGEN_NX;
        unsigned enter = ICGEN_VX_N;
        icgen_real worst = -ICGEN_VX_TOL_DUAL;
        icgen_real best_t = (icgen_real)0;
        icgen_real best_a = (icgen_real)0;
        if (!icgen_vx_factor(basis, &f)) {
            return *made == 0u ? ICGEN_VX_BAD_START : ICGEN_VX_FAILED;
        }
        icgen_vx_solve(&f, ones, y);
        if (*made == 0u) {
            /* The start must be a point of the polar set: every stored basis is (up to
             * rounding), a corrupted one need not be. */
            for (j = 0u; j < ICGEN_VX_N; ++j) {
                if (!(icgen_dot_nx(icgen_vx_v[j], y) - (icgen_real)1 <= ICGEN_VX_TOL_PRIMAL)) {
                    return ICGEN_VX_BAD_START;
                }
            }
        }
        icgen_vx_solve_transposed(&f, r, lambda);
        for (k = 0u; k < ICGEN_NX; ++k) {
            if (bland) {
                if (lambda[k] < -ICGEN_VX_TOL_DUAL && (leave == ICGEN_NX || basis[k] < basis[leave])) {
                    leave = k;
                }
            } else if (lambda[k] < worst) {
                worst = lambda[k];
                leave = k;
            }
        }
        if (leave == ICGEN_NX) {
            for (i = 0u; i < ICGEN_NU; ++i) {
                icgen_real s = (icgen_real)0;
                for (k = 0u; k < ICGEN_NX; ++k) {
                    const icgen_real beta = lambda[k] < (icgen_real)0 ? (icgen_real)0 : lambda[k];
                    s += beta * icgen_vx_u[basis[k]][i];
                }
                u[i] = s;
            }
            return ICGEN_VX_OPTIMAL;
        }
        if (iteration == ICGEN_VX_ITERATION_CAP) {
            return ICGEN_VX_FAILED;
        }
        for (k = 0u; k < ICGEN_NX; ++k) {
            e[k] = (icgen_real)0;
        }
        e[leave] = (icgen_real)-1;
        icgen_vx_solve(&f, e, d);
        for (j = 0u; j < ICGEN_VX_N; ++j) {
            int in_basis = 0;
            icgen_real a;
            icgen_real slack;
            icgen_real t;
            for (k = 0u; k < ICGEN_NX; ++k) {
                if (basis[k] == j) {
                    in_basis = 1;
                }
            }
            if (in_basis) {
                continue;
            }
            a = icgen_dot_nx(icgen_vx_v[j], d);
            if (!(a > ICGEN_VX_TOL_PIVOT)) {
                continue;
            }
            slack = (icgen_real)1 - icgen_dot_nx(icgen_vx_v[j], y);
            if (slack < (icgen_real)0) {
                slack = (icgen_real)0;
            }
            t = slack / a;
            if (enter == ICGEN_VX_N || t < best_t || (!bland && t == best_t && a > best_a)) {
                enter = j;
                best_t = t;
                best_a = a;
            }
        }
        if (enter == ICGEN_VX_N) {
            return ICGEN_VX_FAILED;
        }
        if (best_t <= (icgen_real)0) {
            degenerate += 1u;
            if (degenerate >= ICGEN_VX_DEGENERATE_RUN) {
                bland = 1;
            }
        } else {
            degenerate = 0u;
        }
        basis[leave] = (icgen_vindex)enter;
        *made += 1u;
    }
    return ICGEN_VX_FAILED;
}

/* Vertex control at r from the workspace's basis (vbasis null: the cold basis), with one
 * cold restart after a bad warm start; the workspace gets the optimal basis, or the cold
 * basis after a failure. */
static int icgen_vx_control(const icgen_real r[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_vindex *vbasis,
                            unsigned *vpivots)
{
    icgen_vindex work[ICGEN_NX];
    unsigned made = 0u;
    unsigned k;
    int run;
    for (k = 0u; k < ICGEN_NX; ++k) {
        work[k] = vbasis != 0 ? vbasis[k] : icgen_vx_cold_basis[k];
    }
    run = icgen_vx_run(r, work, u, &made);
    if (run == ICGEN_VX_BAD_START && vbasis != 0) {
        for (k = 0u; k < ICGEN_NX; ++k) {
            work[k] = icgen_vx_cold_basis[k];
        }
        run = icgen_vx_run(r, work, u, &made);
    }
    if (vpivots != 0) {
        *vpivots += made;
    }
    if (vbasis != 0) {
        for (k = 0u; k < ICGEN_NX; ++k) {
            vbasis[k] = run == ICGEN_VX_OPTIMAL ? work[k] : icgen_vx_cold_basis[k];
        }
    }
    return run == ICGEN_VX_OPTIMAL;
}
