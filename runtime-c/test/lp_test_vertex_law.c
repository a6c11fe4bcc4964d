/*
 * A hand-written implicit vertex control law (runtime-c/icgen_lp_vertex_law.c) with a
 * polytopic U: C_N the square |x_i| <= 1 (vertices (1, 1), (-1, 1), (-1, -1), (1, -1)),
 * U the diamond |u_1| + |u_2| <= 1, the "safe" policy, units 1. The value at (1, 1) is
 * deliberately outside U, (0.8, 0.8) (|u_1| + |u_2| = 1.6), as a corrupted table would
 * be: where vertex control's input leaves U by more than ICGEN_U_TOL, the safety net must
 * give the safe input with status 3. The answers are derived by hand.
 */
#include <stdint.h>

#include "lp_test.h"

typedef double icgen_real;
typedef uint8_t icgen_vindex;

#define ICGEN_NX 2u
#define ICGEN_NU 2u
#define ICGEN_OUT_OF_DOMAIN_SAFE 1
#define ICGEN_VX_N 4u
#define ICGEN_VX_ITERATION_CAP 8u
#define ICGEN_VX_DEGENERATE_RUN 8u
#define ICGEN_VX_TOL_PRIMAL ((icgen_real)1e-9)
#define ICGEN_VX_TOL_DUAL ((icgen_real)1e-9)
#define ICGEN_VX_TOL_PIVOT ((icgen_real)1e-9)
#define ICGEN_VX_TOL_SINGULAR ((icgen_real)1e-10)
static const icgen_real icgen_vx_v[ICGEN_VX_N][ICGEN_NX] = {
    {1.0, 1.0}, {-1.0, 1.0}, {-1.0, -1.0}, {1.0, -1.0}};
static const icgen_real icgen_vx_u[ICGEN_VX_N][ICGEN_NU] = {
    {0.8, 0.8}, {0.0, -0.5}, {0.5, 0.0}, {-0.5, 0.0}};
static const icgen_vindex icgen_vx_cold_basis[ICGEN_NX] = {0u, 3u};

#define S2 0.7071067811865476
#define ICGEN_VX_N_DOMAIN 4u
static const icgen_real icgen_vx_domain[ICGEN_VX_N_DOMAIN][ICGEN_NX + 1u] = {
    {S2, 0.0, -S2}, {-S2, 0.0, -S2}, {0.0, S2, -S2}, {0.0, -S2, -S2}};
static const icgen_real icgen_vx_domain_slack[ICGEN_VX_N_DOMAIN] = {1e-9, 1e-9, 1e-9, 1e-9};
static const icgen_real icgen_box_lower[ICGEN_NX] = {-1.000000001, -1.000000001};
static const icgen_real icgen_box_upper[ICGEN_NX] = {1.000000001, 1.000000001};
static const icgen_real icgen_x_unit_inv[ICGEN_NX] = {1.0, 1.0};
static const icgen_real icgen_u_unit[ICGEN_NU] = {1.0, 1.0};
static const icgen_real icgen_u_lower[ICGEN_NU] = {-1.0, -1.0};
static const icgen_real icgen_u_upper[ICGEN_NU] = {1.0, 1.0};
#define ICGEN_N_U_ROWS 4u
#define ICGEN_U_TOL ((icgen_real)1e-9)
static const icgen_real icgen_u_rows[ICGEN_N_U_ROWS][ICGEN_NU] = {{S2, S2}, {S2, -S2}, {-S2, S2}, {-S2, -S2}};
static const icgen_real icgen_u_rhs[ICGEN_N_U_ROWS] = {S2, S2, S2, S2};
static const icgen_real icgen_safe_input[ICGEN_NU] = {0.0, 0.25};

#include "../icgen_lp_base.c"
#include "../icgen_lp_vertex.c"
#include "../icgen_lp_vertex_law.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-12 && d >= -1e-12;
}

/* Checks the status, the gauge and u at x from the cold basis. */
static int check(icgen_real x0, icgen_real x1, int status, icgen_real c, icgen_real u0, icgen_real u1)
{
    icgen_real x[2];
    icgen_real u[2];
    icgen_real cs = (icgen_real)-7;
    icgen_vindex basis[2];
    unsigned pivots;
    int s;
    x[0] = x0;
    x[1] = x1;
    basis[0] = icgen_vx_cold_basis[0];
    basis[1] = icgen_vx_cold_basis[1];
    s = icgen_vx_evaluate(x, u, &cs, basis, &pivots);
    return (s == status && near(cs, c) && near(u[0], u0) && near(u[1], u1)) ? 0 : 1;
}

int icgen_lp_test_vertex_law(void)
{
    const icgen_real zero = 0.0;
    int failures = 0;
    /* The origin: beta = 0, u = 0. */
    failures += check(0.0, 0.0, ICGEN_STATUS_IN_DOMAIN, 0.0, 0.0, 0.0);
    /* 0.5 (-1, -1): beta = 0.5 at (-1, -1), u = (0.25, 0), in U. */
    failures += check(-0.5, -0.5, ICGEN_STATUS_IN_DOMAIN, 0.5, 0.25, 0.0);
    /* 0.5 (1, 1): u = (0.4, 0.4), |u_1| + |u_2| = 0.8: in U despite the corrupt value. */
    failures += check(0.5, 0.5, ICGEN_STATUS_IN_DOMAIN, 0.5, 0.4, 0.4);
    /* 0.7 (1, 1): u = (0.56, 0.56), 1.12 > 1: the safety net, the safe input, status 3. */
    failures += check(0.7, 0.7, ICGEN_STATUS_SOLVER_FALLBACK, 1.0, 0.0, 0.25);
    /* (1, 0) = 0.5 (1, 1) + 0.5 (1, -1): u = (0.15, 0.4), 0.55: in U. */
    failures += check(1.0, 0.0, ICGEN_STATUS_IN_DOMAIN, 1.0, 0.15, 0.4);
    /* Outside ("safe") and NaN. */
    failures += check(1.5, 0.0, ICGEN_STATUS_OUT_OF_DOMAIN, 1.0, 0.0, 0.25);
    failures += check(zero / zero, 0.0, ICGEN_STATUS_NOT_FINITE, 1.0, 0.0, 0.25);
    return failures;
}
