/*
 * Unit test of the runtime kernel with hand-written tables: a 2-state, 1-input law on
 * the domain {|x_i| <= 1, x0 + x1 <= 1.5} with the input box |u| <= 1, a coefficient
 * row, and the "clamp" out-of-domain policy.
 *
 * Tree: x0 <= 0 ? leaf 0 : (x1 <= 0.5 ? leaf 1 : leaf 2), leaf i with law i. Only leaf 2's
 * cell reaches beyond x0 + x1 <= 1.5 inside the box, so only leaf 2 tests that row.
 *   law 0: u = x0 + x1,   c = 0.5 x0 + 0.25
 *   law 1: u = -x0,       c = x0 - 0.5
 *   law 2: u = 2 (outside U, so the safety net clamps it to 1), c = 3 (clamped to 1)
 */
#include <stdint.h>

#include "kernel_test.h"

typedef double icgen_real;
typedef uint8_t icgen_index;

#define ICGEN_NX 2u
#define ICGEN_NU 1u
#define ICGEN_NOUT 2u
#define ICGEN_COEFFICIENT_MAX ((icgen_real)1.0)
#define ICGEN_N_INTERNAL 2u
#define ICGEN_ROOT 0u
#define ICGEN_DEPTH 2u
#define ICGEN_MAX_LEAF_ROWS 1u
#define ICGEN_U_IS_BOX 1
#define ICGEN_OUT_OF_DOMAIN_SAFE 0

static const icgen_real icgen_hyperplane_a[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
static const icgen_real icgen_hyperplane_b[2] = {0.0, 0.5};
static const icgen_index icgen_node_hyperplane[2] = {0u, 1u};
static const icgen_index icgen_node_left[2] = {2u, 3u};
static const icgen_index icgen_node_right[2] = {1u, 4u};
static const icgen_real icgen_law_f[3][2][2] = {
    {{1.0, 1.0}, {0.5, 0.0}},
    {{-1.0, 0.0}, {1.0, 0.0}},
    {{0.0, 0.0}, {0.0, 0.0}},
};
/* Law 1 is u = (-x1, x1 - 0.5) written around x0 = (0.5, 0.25): g = law(x0). */
static const icgen_real icgen_law_g[3][2] = {{0.0, 0.25}, {-0.5, 0.0}, {2.0, 3.0}};
static const icgen_real icgen_law_x0[3][2] = {{0.0, 0.0}, {0.5, 0.25}, {0.0, 0.0}};
static const icgen_index icgen_leaf_law[3] = {0u, 1u, 2u};
static const icgen_index icgen_leaf_rows_begin[4] = {0u, 0u, 0u, 1u};
static const icgen_index icgen_leaf_rows[1] = {0u};
/* The box and domain_b include the domain check's slack, 1e-9 here. */
static const icgen_real icgen_box_lower[2] = {-1.000000001, -1.000000001};
static const icgen_real icgen_box_upper[2] = {1.000000001, 1.000000001};
static const icgen_real icgen_domain_a[1][2] = {{0.7071067811865476, 0.7071067811865476}};
static const icgen_real icgen_domain_b[1] = {1.0606601727798213};
static const icgen_real icgen_u_lower[1] = {-1.0};
static const icgen_real icgen_u_upper[1] = {1.0};
static const icgen_real icgen_safe_input[1] = {0.125};

#include "../icgen_kernel.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-15 && d >= -1e-15;
}

static int check(icgen_real x0, icgen_real x1, int status, icgen_real u, icgen_real c)
{
    icgen_real x[2];
    icgen_real out[2];
    icgen_real u_entry[1];
    icgen_real c_entry = (icgen_real)-1;
    int s;
    x[0] = x0;
    x[1] = x1;
    s = icgen_evaluate(x, out);
    /* The entry points' body gives the same outputs. */
    if (icgen_eval_into(x, u_entry, &c_entry) != s || u_entry[0] != out[0] || c_entry != out[1]) {
        return 1;
    }
    return (s == status && near(out[0], u) && near(out[1], c)) ? 0 : 1;
}

int icgen_kernel_test_box(void)
{
    const icgen_real zero = 0.0;
    const icgen_real inf = 1.0 / zero;
    const icgen_real nan = zero / zero;
    int failures = 0;
    /* Interior points of each leaf. */
    failures += check(-0.5, 0.25, ICGEN_STATUS_IN_DOMAIN, -0.25, 0.0);
    failures += check(0.5, 0.25, ICGEN_STATUS_IN_DOMAIN, -0.5, 0.0);
    failures += check(0.75, -0.5, ICGEN_STATUS_IN_DOMAIN, -0.75, 0.25);
    /* The law of leaf 2 leaves U and the coefficient leaves [0, 1]: both clamped. */
    failures += check(0.5, 0.75, ICGEN_STATUS_IN_DOMAIN, 1.0, 1.0);
    /* Tie rule: a.x == b goes left. */
    failures += check(0.0, 0.25, ICGEN_STATUS_IN_DOMAIN, 0.25, 0.25);
    failures += check(0.5, 0.5, ICGEN_STATUS_IN_DOMAIN, -0.5, 0.0);
    /* A negative coefficient is clamped to 0. */
    failures += check(-1.0, 0.0, ICGEN_STATUS_IN_DOMAIN, -1.0, 0.0);
    /* On the domain boundary and within the slack: inside (u = -x0 then leaves U by
     * 5e-10 and the safety net clamps it). */
    failures += check(1.0, -1.0, ICGEN_STATUS_IN_DOMAIN, -1.0, 0.5);
    failures += check(1.0 + 5e-10, 0.0, ICGEN_STATUS_IN_DOMAIN, -1.0, 0.5 + 5e-10);
    /* Leaf 2 tests its domain row: inside below x0 + x1 = 1.5, outside above. */
    failures += check(0.6, 0.8, ICGEN_STATUS_IN_DOMAIN, 1.0, 1.0);
    failures += check(0.9, 0.9, ICGEN_STATUS_OUT_OF_DOMAIN, 1.0, 1.0);
    /* Outside: the leaf's law clamped into U, c = 1. */
    failures += check(3.0, 0.0, ICGEN_STATUS_OUT_OF_DOMAIN, -1.0, 1.0);
    failures += check(-0.5, -2.0, ICGEN_STATUS_OUT_OF_DOMAIN, -1.0, 1.0);
    failures += check(-0.5, 1.25, ICGEN_STATUS_OUT_OF_DOMAIN, 0.75, 1.0);
    /* A finite state so far out that the law overflows: the safe input, c = 1. */
    failures += check(-1e308, -1e308, ICGEN_STATUS_OUT_OF_DOMAIN, 0.125, 1.0);
    /* Non-finite: the safe input, c = 1. */
    failures += check(nan, 0.0, ICGEN_STATUS_NOT_FINITE, 0.125, 1.0);
    failures += check(0.0, inf, ICGEN_STATUS_NOT_FINITE, 0.125, 1.0);
    failures += check(-inf, nan, ICGEN_STATUS_NOT_FINITE, 0.125, 1.0);
    return failures;
}

void icgen_kernel_test_box_clamp(const double u[1], double out[1])
{
    icgen_real v[ICGEN_NOUT];
    v[0] = u[0];
    v[1] = (icgen_real)0;
    icgen_into_input_set(v);
    out[0] = v[0];
}
