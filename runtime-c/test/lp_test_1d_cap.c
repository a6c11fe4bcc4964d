/*
 * The LP kernel on the 1-state law of lp_test_1d_tables.h with an iteration cap of 0:
 * a state that needs a pivot gets the solver fallback (status 3, the outer controller
 * alone, c = 1, the workspace reset to the cold basis); a warm basis that is already
 * optimal still solves; Omega_max needs no simplex run.
 */
#include "lp_test.h"
#include "lp_test_1d_tables.h"

#define ICGEN_LP_ITERATION_CAP 0u

#include "../icgen_lp_base.c"
#include "../icgen_lp.c"
#include "../icgen_lp_saturated.c"
#include "../icgen_lp_inner_gain.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-12 && d >= -1e-12;
}

static int check(icgen_real x, icgen_index *basis, int status, icgen_real u, icgen_real c)
{
    icgen_real xs[1];
    icgen_real us[1];
    icgen_real cs = (icgen_real)-7;
    icgen_real scratch[ICGEN_LP_N_ROWS];
    unsigned made = 99u;
    int s;
    xs[0] = x;
    s = icgen_lp_evaluate(xs, us, &cs, basis, &made, scratch, 0, 0);
    return (s == status && near(us[0], u) && near(cs, c) && made == 0u) ? 0 : 1;
}

int icgen_lp_test_1d_cap(void)
{
    icgen_index basis[2];
    int failures = 0;
    /* The cold basis needs a pivot at x = 1.5: fallback sat(-0.3 x). */
    basis[0] = 2u;
    basis[1] = 5u;
    failures += check(1.5, basis, ICGEN_STATUS_SOLVER_FALLBACK, -0.45, 1.0);
    failures += (basis[0] == 2u && basis[1] == 5u) ? 0 : 1;
    failures += check(-2.0, 0, ICGEN_STATUS_SOLVER_FALLBACK, 0.6, 1.0);
    /* The optimal basis of x = 1.5 is optimal at once for x in [1, 2]. */
    basis[0] = 2u;
    basis[1] = 0u;
    failures += check(1.5, basis, ICGEN_STATUS_IN_DOMAIN, -0.7, 0.5);
    failures += check(1.25, basis, ICGEN_STATUS_IN_DOMAIN, -0.3 * 0.5 - 0.8 * 0.75, 0.25);
    /* ... but not for x in [-2, -1]: fallback, and the workspace back at the cold basis. */
    failures += check(-1.5, basis, ICGEN_STATUS_SOLVER_FALLBACK, 0.45, 1.0);
    failures += (basis[0] == 2u && basis[1] == 5u) ? 0 : 1;
    /* Omega_max: no simplex run. */
    failures += check(0.25, basis, ICGEN_STATUS_IN_DOMAIN, -0.2, 0.0);
    return failures;
}

int icgen_lp_test_1d_cap_eval(const double x[1], double u[1], double *c, uint8_t basis[2], unsigned *pivots)
{
    icgen_real scratch[ICGEN_LP_N_ROWS];
    return icgen_lp_evaluate(x, u, c, basis, pivots, scratch, 0, 0);
}
