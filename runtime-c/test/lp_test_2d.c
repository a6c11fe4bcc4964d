/*
 * Unit test of the LP kernel on a hand-written 2-state, 1-input law in units other than
 * 1, with the "safe" policy: Omega_s = [-2, 2]^2 with u~ = sat(-0.3 x~_1 - 0.2 x~_2),
 * Omega_max = [-1, 1]^2 with u~ = -0.5 x~_1 - 0.4 x~_2, U~ = [-1, 1], in normalised units
 * x~ = (x_1 / 2, x_2 / 0.5), u = 4 u~. Omega_s = 2 Omega_max, so c* = |x~|_inf - 1 outside
 * Omega_max. The LP is degenerate: at x~ = (1.5, 1.5) four rows are active at the optimum
 * and the first two rows are violated equally at the cold vertex (a tie in the pricing);
 * at x~ = (1.5, 0) the optimal split is not unique (r'_2 anywhere in [-0.5, 0.5]).
 *
 * Rows z = (r'_1, r'_2, c), unit norm (s2 = 1/sqrt 2, s5 = 1/sqrt 5):
 *   0..3  Omega_max, (-f, 1) s2 . z <= s2 - s2 f.x~ for f = e1, e2, -e1, -e2
 *   4..7  Omega_s,   (f, -2) s5 . z <= 0         for f = e1, e2, -e1, -e2
 *   8, 9  c <= 1, -c <= 0
 * Cold basis {4, 5, 9}: multipliers (0, 0, 1), vertex 0.
 * Domain slack 1e-7 relative (the box [-2 - 2e-7, 2 + 2e-7]^2, 2e-7 s5 on each outer row),
 * wide enough for the LP to imply the domain test (ICGEN_LP_DOMAIN_IMPLIED): the bound
 * 1e-9 (1 + (sqrt 2 + 2) / sqrt 5) is far below half of it.
 */
#include <stdint.h>

#include "lp_test.h"

typedef double icgen_real;
typedef uint8_t icgen_index;
typedef uint8_t icgen_vindex;

#define ICGEN_NX 2u
#define ICGEN_NU 1u
#define ICGEN_LP_NZ 3u
#define ICGEN_LP_N_ROWS 10u
#define ICGEN_LP_N_PARAM 4u
#define ICGEN_LP_N_DOMAIN 4u
#define ICGEN_LP_ITERATION_CAP 8u
#define ICGEN_LP_DEGENERATE_RUN 8u
#define ICGEN_LP_TOL_PRIMAL ((icgen_real)1e-9)
#define ICGEN_LP_TOL_DUAL ((icgen_real)1e-9)
#define ICGEN_LP_TOL_PIVOT ((icgen_real)1e-9)
#define ICGEN_LP_TOL_SINGULAR ((icgen_real)1e-10)
#define ICGEN_LP_C_ZERO ((icgen_real)1e-8)
#define ICGEN_LP_INNER_IN_DOMAIN 1
#define ICGEN_LP_DOMAIN_IMPLIED 1
#define ICGEN_OUT_OF_DOMAIN_SAFE 1

static const icgen_real icgen_lp_a[ICGEN_LP_N_ROWS][ICGEN_LP_NZ] = {
    {-0.7071067811865476, 0.0, 0.7071067811865476},
    {0.0, -0.7071067811865476, 0.7071067811865476},
    {0.7071067811865476, 0.0, 0.7071067811865476},
    {0.0, 0.7071067811865476, 0.7071067811865476},
    {0.4472135954999579, 0.0, -0.8944271909999159},
    {0.0, 0.4472135954999579, -0.8944271909999159},
    {-0.4472135954999579, 0.0, -0.8944271909999159},
    {0.0, -0.4472135954999579, -0.8944271909999159},
    {0.0, 0.0, 1.0},
    {0.0, 0.0, -1.0},
};
static const icgen_real icgen_lp_b0[ICGEN_LP_N_ROWS] = {
    0.7071067811865476, 0.7071067811865476, 0.7071067811865476, 0.7071067811865476, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
};
static const icgen_real icgen_lp_e[ICGEN_LP_N_PARAM][ICGEN_NX] = {
    {-0.7071067811865476, 0.0},
    {0.0, -0.7071067811865476},
    {0.7071067811865476, 0.0},
    {0.0, 0.7071067811865476},
};
static const icgen_real icgen_lp_domain_slack[ICGEN_LP_N_DOMAIN] = {
    8.94427190999916e-8, 8.94427190999916e-8, 8.94427190999916e-8, 8.94427190999916e-8,
};
static const icgen_index icgen_lp_cold_basis[ICGEN_LP_NZ] = {4u, 5u, 9u};
static const icgen_real icgen_box_lower[ICGEN_NX] = {-2.0000002, -2.0000002};
static const icgen_real icgen_box_upper[ICGEN_NX] = {2.0000002, 2.0000002};
static const icgen_real icgen_x_unit_inv[ICGEN_NX] = {0.5, 2.0};
static const icgen_real icgen_u_unit[ICGEN_NU] = {4.0};
static const icgen_real icgen_gain_k[ICGEN_NU][ICGEN_NX] = {{-0.5, -0.4}};
static const icgen_real icgen_gain_ks[ICGEN_NU][ICGEN_NX] = {{-0.3, -0.2}};
static const icgen_real icgen_u_lower[ICGEN_NU] = {-1.0};
static const icgen_real icgen_u_upper[ICGEN_NU] = {1.0};
#define ICGEN_N_U_ROWS 0u /* U is a box */
static const icgen_real icgen_safe_input[ICGEN_NU] = {0.5};

#include "../icgen_lp_base.c"
#include "../icgen_lp.c"
#include "../icgen_lp_saturated.c"
#include "../icgen_lp_inner_gain.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-12 && d >= -1e-12;
}

/* x in user units; u in user units; u < -9 means: not checked (only that it lies in U). */
static int check(icgen_real x0, icgen_real x1, int status, icgen_real u, icgen_real c)
{
    icgen_real x[2];
    icgen_real us[1];
    icgen_real cs = (icgen_real)-7;
    icgen_index basis[3];
    icgen_real scratch[ICGEN_LP_N_ROWS];
    unsigned made;
    int s;
    x[0] = x0;
    x[1] = x1;
    basis[0] = 4u;
    basis[1] = 5u;
    basis[2] = 9u;
    s = icgen_lp_evaluate(x, us, &cs, basis, &made, scratch, 0, 0);
    if (s != status || !near(cs, c)) {
        return 1;
    }
    if (u < -9.0) {
        return (us[0] >= -4.0 && us[0] <= 4.0) ? 0 : 1;
    }
    return near(us[0], u) ? 0 : 1;
}

int icgen_lp_test_2d(void)
{
    const icgen_real zero = 0.0;
    int failures = 0;
    /* x~ = (1.5, 1.5): c = 0.5, r' = (1, 1) (unique), u~ = -0.5 - 0.45. */
    failures += check(3.0, 0.75, ICGEN_STATUS_IN_DOMAIN, -3.8, 0.5);
    failures += check(-3.0, -0.75, ICGEN_STATUS_IN_DOMAIN, 3.8, 0.5);
    /* Omega_max: u~ = K x~. */
    failures += check(1.0, -0.25, ICGEN_STATUS_IN_DOMAIN, -0.2, 0.0);
    /* A corner of Omega_s: c = 1, u~ = sat(K_s x~) = 0.2. */
    failures += check(-4.0, 1.0, ICGEN_STATUS_IN_DOMAIN, 0.8, 1.0);
    /* Degenerate: c = 0.5, u not unique (only checked to lie in U). */
    failures += check(3.0, 0.0, ICGEN_STATUS_IN_DOMAIN, -10.0, 0.5);
    failures += check(0.5, 0.9, ICGEN_STATUS_IN_DOMAIN, -10.0, 0.8);
    /* Outside ("safe"): the safe input, c = 1. */
    failures += check(5.0, 0.0, ICGEN_STATUS_OUT_OF_DOMAIN, 0.5, 1.0);
    failures += check(0.0, -1.01, ICGEN_STATUS_OUT_OF_DOMAIN, 0.5, 1.0);
    failures += check(zero / zero, 0.0, ICGEN_STATUS_NOT_FINITE, 0.5, 1.0);
    return failures;
}

int icgen_lp_test_2d_eval(const double x[2], double u[1], double *c, uint8_t basis[3], unsigned *pivots)
{
    icgen_real scratch[ICGEN_LP_N_ROWS];
    return icgen_lp_evaluate(x, u, c, basis, pivots, scratch, 0, 0);
}
