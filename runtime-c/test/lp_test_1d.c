/*
 * Unit test of the LP kernel on the hand-written 1-state law of lp_test_1d_tables.h
 * with an iteration cap of 8: answers derived by hand (see the tables' header), the
 * Omega_max shortcut, the domain slack, the "clamp" policy (the outer controller alone
 * outside the domain), NaN and infinities, warm starts, and workspaces that are not
 * valid dual-feasible bases (out of range, singular, negative multiplier), with and
 * without scratch space and a basis.
 */
#include "lp_test.h"
#include "lp_test_1d_tables.h"

#define ICGEN_LP_ITERATION_CAP 8u

#include "../icgen_lp_base.c"
#include "../icgen_lp.c"
#include "../icgen_lp_saturated.c"
#include "../icgen_lp_inner_gain.c"

static int near(icgen_real a, icgen_real b, icgen_real tol)
{
    const icgen_real d = a - b;
    return d <= tol && d >= -tol;
}

/* Evaluates at x with the workspace parts given and checks status, u, c and the pivots
 * (pivots < 0: not checked). */
static int check(icgen_real x, icgen_index *basis, icgen_real *scratch, int status, icgen_real u, icgen_real c,
                 int pivots)
{
    icgen_real xs[1];
    icgen_real us[1];
    icgen_real cs = (icgen_real)-7;
    unsigned made = 99u;
    int s;
    xs[0] = x;
    s = icgen_lp_evaluate(xs, us, &cs, basis, &made, scratch, 0, 0);
    if (s != status || !near(us[0], u, 1e-12) || !near(cs, c, 1e-12)) {
        return 1;
    }
    return (pivots < 0 || made == (unsigned)pivots) ? 0 : 1;
}

int icgen_lp_test_1d(void)
{
    const icgen_real zero = 0.0;
    const icgen_real inf = 1.0 / zero;
    const icgen_real nan = zero / zero;
    icgen_index basis[2];
    icgen_real scratch[ICGEN_LP_N_ROWS];
    int failures = 0;

    /* Cold: x = 1.5 takes one pivot (row 0 enters, row 5 leaves): c = 0.5, r' = 1,
     * u = -0.3 - 0.8 * 0.5. */
    basis[0] = 2u;
    basis[1] = 5u;
    failures += check(1.5, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.7, 0.5, 1);
    failures += (basis[0] == 2u && basis[1] == 0u) ? 0 : 1;
    /* Warm from that basis: optimal at once. */
    failures += check(1.2, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.3 * 0.4 - 0.8 * 0.8, 0.2, 0);
    failures += check(2.0, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.6, 1.0, 0);
    /* x = -1.5 from the cold basis: a degenerate pivot (row 2 leaves with multiplier 0),
     * then row 3 enters: c = 0.5, r' = -1. */
    basis[0] = 2u;
    basis[1] = 5u;
    failures += check(-1.5, basis, scratch, ICGEN_STATUS_IN_DOMAIN, 0.7, 0.5, 2);
    failures += (basis[0] == 1u && basis[1] == 3u) ? 0 : 1;
    /* Omega_max (its boundary included): u = K x, c = 0, no pivot, basis untouched. */
    failures += check(0.5, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.4, 0.0, 0);
    failures += check(-1.0, basis, scratch, ICGEN_STATUS_IN_DOMAIN, 0.8, 0.0, 0);
    failures += (basis[0] == 1u && basis[1] == 3u) ? 0 : 1;
    /* Within the slack beyond x = 2: in the domain, c clamped to 1 (from the basis of
     * x = -1.5 two pivots lead back to {2, 0}). */
    failures += check(2.0 + 5e-10, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.6 + 1e-10, 1.0, 2);
    failures += (basis[0] == 2u && basis[1] == 0u) ? 0 : 1;
    /* Outside ("clamp"): the outer controller alone, c = 1, no pivot; the basis is left
     * as it is. */
    failures += check(2.0 + 1e-8, basis, scratch, ICGEN_STATUS_OUT_OF_DOMAIN, -0.3 * (2.0 + 1e-8), 1.0, 0);
    failures += check(-3.0, basis, scratch, ICGEN_STATUS_OUT_OF_DOMAIN, 0.9, 1.0, 0);
    failures += check(1e300, basis, scratch, ICGEN_STATUS_OUT_OF_DOMAIN, -1.0, 1.0, 0);
    /* Non-finite: the safe input, c = 1. */
    failures += check(nan, basis, scratch, ICGEN_STATUS_NOT_FINITE, 0.125, 1.0, 0);
    failures += check(inf, basis, scratch, ICGEN_STATUS_NOT_FINITE, 0.125, 1.0, 0);
    failures += check(-inf, basis, scratch, ICGEN_STATUS_NOT_FINITE, 0.125, 1.0, 0);
    failures += (basis[0] == 2u && basis[1] == 0u) ? 0 : 1;
    /* Workspaces that are no valid start cost a cold start: a row out of range, a
     * singular pair, a pair with a negative multiplier (c <= 1 with r' <= 2c). */
    basis[0] = 7u;
    basis[1] = 0u;
    failures += check(1.5, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.7, 0.5, 1);
    basis[0] = 0u;
    basis[1] = 0u;
    failures += check(1.5, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.7, 0.5, 1);
    basis[0] = 2u;
    basis[1] = 4u;
    failures += check(1.5, basis, scratch, ICGEN_STATUS_IN_DOMAIN, -0.7, 0.5, 1);
    failures += (basis[0] == 2u && basis[1] == 0u) ? 0 : 1;
    /* No basis (a cold start every call) and no scratch space: the same answers. */
    failures += check(1.5, 0, 0, ICGEN_STATUS_IN_DOMAIN, -0.7, 0.5, 1);
    failures += check(-1.5, 0, scratch, ICGEN_STATUS_IN_DOMAIN, 0.7, 0.5, 2);
    failures += check(-1.5, 0, 0, ICGEN_STATUS_IN_DOMAIN, 0.7, 0.5, 2);
    failures += check(nan, 0, 0, ICGEN_STATUS_NOT_FINITE, 0.125, 1.0, 0);
    return failures;
}

int icgen_lp_test_1d_eval(const double x[1], double u[1], double *c, uint8_t basis[2], unsigned *pivots)
{
    icgen_real scratch[ICGEN_LP_N_ROWS];
    return icgen_lp_evaluate(x, u, c, basis, pivots, scratch, 0, 0);
}
