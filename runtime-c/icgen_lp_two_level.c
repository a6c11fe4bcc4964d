/*
 * icgen runtime LP kernel: the two-level interpolating law of Sect. 4.4, from two levels
 * of the interpolating LP law (icgen_lp.c). The generator emits each level as the tables
 * and kernel files of an implicit LP law with a vertex outer controller
 * (icgen_lp_base.c, icgen_lp.c, icgen_lp_vertex.c, icgen_lp_vertex_outer.c), and puts a
 * prefix in front of every internal name of each, so that both live in one file:
 *   icgen_lo_  the lower level, LP (4.40): min c, x~ = r' + r, r' in c C_s,
 *              r in (1 - c) Omega_max; outer controller vertex control over C_s, inner
 *              controller the gain K (icgen_lp_inner_gain.c); its domain is C_s;
 *   icgen_hi_  the upper level, LP (4.39): min c, x~ = r' + r, r' in c C_N,
 *              r in (1 - c) C_s (its state-dependent rows are those of C_s); outer
 *              controller vertex control over C_N, inner controller vertex control over
 *              C_s, the lower level's, defined below; its domain is C_N.
 * This file follows both. C99, freestanding, everything `static`.
 *
 * A state in C_s (every row of C_s holds at x~ within the upper level's primal
 * tolerance, computed as the upper level computes its own test of its inner set) gets
 * the lower level, c* = c in [0, 1]; every other state, and a state the lower level
 * finds outside its domain (status 1: a state on the boundary of C_s within the
 * tolerance but beyond the lower level's slack), gets the upper level, c* = 1 + c in
 * [1, 2]. So the upper level meets a state of C_s only after that status 1, and answers
 * it with its inner part alone (c = 0). Both levels meet on the boundary of C_s: there the lower level's
 * c = 1 (vertex control over C_s alone) and the upper level's c = 0 (its inner part,
 * the same vertex control, alone), so c* = 1 and u is the same from either side.
 * The upper level's inner part solves vertex control over C_s from its cold basis: its
 * warm start in the workspace belongs to the lower level's outer controller.
 */

/* The upper level's inner controller: the lower level's vertex control over C_s at r
 * (normalised, in (1 - c) C_s), from its cold basis. */
static int icgen_hi_icgen_inner_part(const icgen_hi_icgen_real r[ICGEN_HI_ICGEN_NX],
                                     icgen_hi_icgen_real u[ICGEN_HI_ICGEN_NU])
{
    return icgen_lo_icgen_vx_control(r, u, 0, 0);
}

/* Whether x (user units) lies in C_s, tested as the upper level tests its inner set: in
 * normalised units, every state-dependent right-hand side of LP (4.39) at least
 * -ICGEN_LP_TOL_PRIMAL. A NaN fails. */
static int icgen_two_level_in_c_s(const icgen_hi_icgen_real x[ICGEN_HI_ICGEN_NX])
{
    icgen_hi_icgen_real xs[ICGEN_HI_ICGEN_NX];
    unsigned i;
    for (i = 0u; i < ICGEN_HI_ICGEN_NX; ++i) {
        xs[i] = x[i] * icgen_hi_icgen_x_unit_inv[i];
    }
    for (i = 0u; i < ICGEN_HI_ICGEN_LP_N_PARAM; ++i) {
        const icgen_hi_icgen_real b = icgen_hi_icgen_lp_b0[i] + icgen_hi_icgen_dot_nx(icgen_hi_icgen_lp_e[i], xs);
        if (!(b >= -ICGEN_HI_ICGEN_LP_TOL_PRIMAL)) {
            return 0;
        }
    }
    return 1;
}

/* The caller's workspace of one level (null pointers: a cold start, no scratch). */
typedef struct {
    icgen_lo_icgen_index *basis;
    unsigned *pivots;
    icgen_lo_icgen_real *scratch;
    icgen_lo_icgen_vindex *vbasis;
    unsigned *vpivots;
} icgen_two_level_lower_ws;

typedef struct {
    icgen_hi_icgen_index *basis;
    unsigned *pivots;
    icgen_hi_icgen_real *scratch;
    icgen_hi_icgen_vindex *vbasis;
    unsigned *vpivots;
} icgen_two_level_upper_ws;

/* Evaluates the two-level law at x (user units) into u (user units) and *c (in [0, 2]);
 * returns the ICGEN_STATUS_* code of the level that answered (the codes of both levels
 * are the same numbers). The pivot counts of the level that did not run are set to 0. */
static int icgen_two_level_evaluate(const icgen_hi_icgen_real x[ICGEN_HI_ICGEN_NX],
                                    icgen_hi_icgen_real u[ICGEN_HI_ICGEN_NU], icgen_hi_icgen_real *c,
                                    const icgen_two_level_lower_ws *lo, const icgen_two_level_upper_ws *hi)
{
    int status;
    if (icgen_two_level_in_c_s(x)) {
        status = icgen_lo_icgen_lp_evaluate(x, u, c, lo->basis, lo->pivots, lo->scratch, lo->vbasis, lo->vpivots);
        if (status != ICGEN_LO_ICGEN_STATUS_OUT_OF_DOMAIN) {
            if (hi->pivots != 0) {
                *hi->pivots = 0u;
            }
            if (hi->vpivots != 0) {
                *hi->vpivots = 0u;
            }
            return status;
        }
    }
    if (lo->pivots != 0) {
        *lo->pivots = 0u;
    }
    if (lo->vpivots != 0) {
        *lo->vpivots = 0u;
    }
    status = icgen_hi_icgen_lp_evaluate(x, u, c, hi->basis, hi->pivots, hi->scratch, hi->vbasis, hi->vpivots);
    *c += (icgen_hi_icgen_real)1;
    return status;
}
