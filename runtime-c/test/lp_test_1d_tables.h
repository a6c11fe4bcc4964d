/*
 * Hand-written tables of a 1-state, 1-input implicit law for the LP kernel's unit tests
 * (runtime-c/test/lp_test_1d.c with the emitted cap, lp_test_1d_cap.c with cap 0).
 *
 * Outer set Omega_s = [-2, 2] with u = sat(-0.3 x), Omega_max = [-1, 1] with u = -0.8 x,
 * U = [-1, 1], units 1. LP (4.10): min c s.t. r' in c [-2, 2], x - r' in (1 - c) [-1, 1].
 * For 1 <= |x| <= 2: c* = |x| - 1, r' = 2 c sign(x), and
 * u = c sat(-0.3 r'/c) - 0.8 (x - r') = -0.3 r' - 0.8 (x - r') (no saturation).
 *
 * Rows z = (r', c), unit norm (s2 = 1/sqrt 2, s5 = 1/sqrt 5):
 *   0  (-r' + c) s2 <= (1 - x) s2        Omega_max: x - r' <= 1 - c
 *   1  ( r' + c) s2 <= (1 + x) s2        Omega_max: -(x - r') <= 1 - c
 *   2  ( r' - 2c) s5 <= 0                Omega_s:   r' <= 2 c
 *   3  (-r' - 2c) s5 <= 0                Omega_s:  -r' <= 2 c
 *   4  c <= 1
 *   5  -c <= 0
 * Cold basis {2, 5}: multipliers (0, 1), vertex z = 0.
 * Domain slack 1e-9 relative: a.x <= b + 1e-9 * |a| * 2 on each outer row, the box
 * [-2 - 2e-9, 2 + 2e-9].
 */
#include <stdint.h>

typedef double icgen_real;
typedef uint8_t icgen_index;
typedef uint8_t icgen_vindex;

#define ICGEN_NX 1u
#define ICGEN_NU 1u
#define ICGEN_LP_NZ 2u
#define ICGEN_LP_N_ROWS 6u
#define ICGEN_LP_N_PARAM 2u
#define ICGEN_LP_N_DOMAIN 2u
#define ICGEN_LP_DEGENERATE_RUN 8u
#define ICGEN_LP_TOL_PRIMAL ((icgen_real)1e-9)
#define ICGEN_LP_TOL_DUAL ((icgen_real)1e-9)
#define ICGEN_LP_TOL_PIVOT ((icgen_real)1e-9)
#define ICGEN_LP_TOL_SINGULAR ((icgen_real)1e-10)
#define ICGEN_LP_C_ZERO ((icgen_real)1e-8)
#define ICGEN_LP_INNER_IN_DOMAIN 1
#define ICGEN_LP_DOMAIN_IMPLIED 0
#define ICGEN_OUT_OF_DOMAIN_SAFE 0

static const icgen_real icgen_lp_a[ICGEN_LP_N_ROWS][ICGEN_LP_NZ] = {
    {-0.7071067811865476, 0.7071067811865476},
    {0.7071067811865476, 0.7071067811865476},
    {0.4472135954999579, -0.8944271909999159},
    {-0.4472135954999579, -0.8944271909999159},
    {0.0, 1.0},
    {0.0, -1.0},
};
static const icgen_real icgen_lp_b0[ICGEN_LP_N_ROWS] = {0.7071067811865476, 0.7071067811865476, 0.0, 0.0, 1.0, 0.0};
static const icgen_real icgen_lp_e[ICGEN_LP_N_PARAM][ICGEN_NX] = {{-0.7071067811865476}, {0.7071067811865476}};
static const icgen_real icgen_lp_domain_slack[ICGEN_LP_N_DOMAIN] = {8.94427190999916e-10, 8.94427190999916e-10};
static const icgen_index icgen_lp_cold_basis[ICGEN_LP_NZ] = {2u, 5u};
static const icgen_real icgen_box_lower[ICGEN_NX] = {-2.000000002};
static const icgen_real icgen_box_upper[ICGEN_NX] = {2.000000002};
static const icgen_real icgen_x_unit_inv[ICGEN_NX] = {1.0};
static const icgen_real icgen_u_unit[ICGEN_NU] = {1.0};
static const icgen_real icgen_gain_k[ICGEN_NU][ICGEN_NX] = {{-0.8}};
static const icgen_real icgen_gain_ks[ICGEN_NU][ICGEN_NX] = {{-0.3}};
static const icgen_real icgen_u_lower[ICGEN_NU] = {-1.0};
static const icgen_real icgen_u_upper[ICGEN_NU] = {1.0};
#define ICGEN_N_U_ROWS 0u /* U is a box */
static const icgen_real icgen_safe_input[ICGEN_NU] = {0.125};
