/*
 * Unit test of the LP kernel with vertex control as its outer controller
 * (icgen_lp_vertex.c), on the law of lp_test_2d.c (Omega_s = [-2, 2]^2 in normalised
 * units, Omega_max = [-1, 1]^2, units x~ = (x_1 / 2, x_2 / 0.5), u = 4 u~), the "clamp"
 * policy, and vertex control over the square whose values make it the linear law
 * u~ = -0.3 x~_1 - 0.2 x~_2, with a cap of 0 pivots for its LP: where r' lies in the cone
 * of the stored basis it solves, elsewhere the solver fallback falls through to the safe
 * input. Also warm, singular and out-of-range vertex bases.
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
#define ICGEN_OUT_OF_DOMAIN_SAFE 0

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
static const icgen_real icgen_u_lower[ICGEN_NU] = {-1.0};
static const icgen_real icgen_u_upper[ICGEN_NU] = {1.0};
#define ICGEN_N_U_ROWS 0u /* U is a box */
static const icgen_real icgen_safe_input[ICGEN_NU] = {0.5};

/* Vertex control over the square: vertices 0..3 = (2, 2), (-2, 2), (-2, -2), (2, -2),
 * values u~ = -0.3 v_1 - 0.2 v_2 (so vertex control is that linear law); cold basis
 * {0, 3}, the facet x~_1 = 2. A cap of 0 pivots: every solve that needs a pivot fails. */
#define ICGEN_VX_N 4u
#define ICGEN_VX_ITERATION_CAP 0u
#define ICGEN_VX_DEGENERATE_RUN 8u
#define ICGEN_VX_TOL_PRIMAL ((icgen_real)1e-9)
#define ICGEN_VX_TOL_DUAL ((icgen_real)1e-9)
#define ICGEN_VX_TOL_PIVOT ((icgen_real)1e-9)
#define ICGEN_VX_TOL_SINGULAR ((icgen_real)1e-10)
static const icgen_real icgen_vx_v[ICGEN_VX_N][ICGEN_NX] = {{2.0, 2.0}, {-2.0, 2.0}, {-2.0, -2.0}, {2.0, -2.0}};
static const icgen_real icgen_vx_u[ICGEN_VX_N][ICGEN_NU] = {{-1.0}, {0.2}, {1.0}, {-0.2}};
static const icgen_vindex icgen_vx_cold_basis[ICGEN_NX] = {0u, 3u};

#include "../icgen_lp_base.c"
#include "../icgen_lp.c"
#include "../icgen_lp_vertex.c"
#include "../icgen_lp_vertex_outer.c"
#include "../icgen_lp_inner_gain.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-12 && d >= -1e-12;
}

/* x in user units from the vertex basis (v0, v1); u < -9: only checked to lie in U.
 * Checks the status, c, u and the vertex basis after the call (w0, w1). */
static int check(icgen_real x0, icgen_real x1, icgen_vindex v0, icgen_vindex v1, int status, icgen_real u,
                 icgen_real c, icgen_vindex w0, icgen_vindex w1)
{
    icgen_real x[2];
    icgen_real us[1];
    icgen_real cs = (icgen_real)-7;
    icgen_index basis[3];
    icgen_vindex vbasis[2];
    icgen_real scratch[ICGEN_LP_N_ROWS];
    unsigned made;
    unsigned vmade;
    int s;
    x[0] = x0;
    x[1] = x1;
    basis[0] = 4u;
    basis[1] = 5u;
    basis[2] = 9u;
    vbasis[0] = v0;
    vbasis[1] = v1;
    s = icgen_lp_evaluate(x, us, &cs, basis, &made, scratch, vbasis, &vmade);
    if (s != status || !near(cs, c) || vbasis[0] != w0 || vbasis[1] != w1) {
        return 1;
    }
    if (u < -9.0) {
        return (us[0] >= -4.0 && us[0] <= 4.0) ? 0 : 1;
    }
    return near(us[0], u) ? 0 : 1;
}

int icgen_lp_test_vertex(void)
{
    const icgen_real zero = 0.0;
    int failures = 0;
    /* x~ = (1.5, 1.5): c = 0.5, r' = (1, 1) on the cold facet's edge: no pivot, u~ =
     * -0.5 - 0.45 (as with sat(K_s x) of lp_test_2d.c). */
    failures += check(3.0, 0.75, 0u, 3u, ICGEN_STATUS_IN_DOMAIN, -3.8, 0.5, 0u, 3u);
    /* x~ = (0, 1.8): c = 0.8, r' = (r_1, 1.6) on the facet x~_2 = 2, a pivot away from the
     * cold basis: the cap fails it, and vertex control alone at x~ too: the safe input,
     * status 3, the cold basis. */
    failures += check(0.0, 0.9, 0u, 3u, ICGEN_STATUS_SOLVER_FALLBACK, 0.5, 1.0, 0u, 3u);
    /* The same from the facet's basis {0, 1}: solved without a pivot. */
    failures += check(0.0, 0.9, 0u, 1u, ICGEN_STATUS_IN_DOMAIN, -10.0, 0.8, 0u, 1u);
    /* A singular basis ((2, 2), (-2, -2)) and one out of range: one cold restart. */
    failures += check(3.0, 0.75, 0u, 2u, ICGEN_STATUS_IN_DOMAIN, -3.8, 0.5, 0u, 3u);
    failures += check(3.0, 0.75, 9u, 1u, ICGEN_STATUS_IN_DOMAIN, -3.8, 0.5, 0u, 3u);
    /* Outside ("clamp"): vertex control at x~ = (3, 0) from the cold basis (no pivot),
     * beta = (0.75, 0.75): u~ = -0.9; the workspace's basis is left as it is. */
    failures += check(6.0, 0.0, 0u, 1u, ICGEN_STATUS_OUT_OF_DOMAIN, -3.6, 1.0, 0u, 1u);
    /* Omega_max: u~ = K x~, no vertex LP. */
    failures += check(1.0, -0.25, 0u, 1u, ICGEN_STATUS_IN_DOMAIN, -0.2, 0.0, 0u, 1u);
    failures += check(zero / zero, 0.0, 0u, 1u, ICGEN_STATUS_NOT_FINITE, 0.5, 1.0, 0u, 1u);
    return failures;
}

int icgen_lp_test_vertex_eval(const double x[2], double u[1], double *c, uint8_t basis[3], uint8_t vbasis[2],
                              unsigned *pivots, unsigned *vpivots)
{
    icgen_real scratch[ICGEN_LP_N_ROWS];
    return icgen_lp_evaluate(x, u, c, basis, pivots, scratch, vbasis, vpivots);
}
