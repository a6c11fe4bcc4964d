/*
 * Unit test of the runtime kernel with hand-written tables: a 1-state, 2-input law with
 * a single piece (no internal node), a polytopic input set (radial scaling), no
 * coefficient row, float arithmetic, and the "safe" out-of-domain policy. The domain
 * is its bounding box, so no leaf tests a domain row.
 *
 * Domain: -1 <= x <= 2. Law: u = (x, 2x). U = {u : u0 + u1 <= 1, -u0 <= 1, -u1 <= 1}.
 */
#include <stdint.h>

#include "kernel_test.h"

typedef float icgen_real;
typedef uint8_t icgen_index;

#define ICGEN_NX 1u
#define ICGEN_NU 2u
#define ICGEN_NOUT 2u
#define ICGEN_N_INTERNAL 0u
#define ICGEN_ROOT 0u
#define ICGEN_DEPTH 0u
#define ICGEN_MAX_LEAF_ROWS 0u
#define ICGEN_U_IS_BOX 0
#define ICGEN_N_U 3u
#define ICGEN_OUT_OF_DOMAIN_SAFE 1

static const icgen_real icgen_law_f[1][2][1] = {{{1.0f}, {2.0f}}};
static const icgen_real icgen_law_g[1][2] = {{0.0f, 0.0f}};
static const icgen_real icgen_law_x0[1][1] = {{0.0f}};
static const icgen_index icgen_leaf_law[1] = {0u};
/* The box includes the domain check's slack, 1e-5 here. */
static const icgen_real icgen_box_lower[1] = {-1.00001f};
static const icgen_real icgen_box_upper[1] = {2.00001f};
static const icgen_real icgen_u_a[3][2] = {{0.70710677f, 0.70710677f}, {-1.0f, 0.0f}, {0.0f, -1.0f}};
static const icgen_real icgen_u_b[3] = {0.70710677f, 1.0f, 1.0f};
static const icgen_real icgen_safe_input[2] = {0.25f, -0.5f};

#include "../icgen_kernel.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-6f && d >= -1e-6f;
}

static int check(icgen_real x0, int status, icgen_real u0, icgen_real u1)
{
    icgen_real x[1];
    icgen_real out[2];
    icgen_real u_entry[2];
    int s;
    x[0] = x0;
    s = icgen_evaluate(x, out);
    /* The entry points' body gives the same inputs (no coefficient row: c is untouched). */
    if (icgen_eval_into(x, u_entry, 0) != s || u_entry[0] != out[0] || u_entry[1] != out[1]) {
        return 1;
    }
    return (s == status && near(out[0], u0) && near(out[1], u1)) ? 0 : 1;
}

int icgen_kernel_test_polytope(void)
{
    const icgen_real zero = 0.0f;
    int failures = 0;
    /* Inside U: unchanged. */
    failures += check(0.25f, ICGEN_STATUS_IN_DOMAIN, 0.25f, 0.5f);
    /* u = (1, 2) leaves U through u0 + u1 <= 1: scaled by 1/3 towards the origin. */
    failures += check(1.0f, ICGEN_STATUS_IN_DOMAIN, 1.0f / 3.0f, 2.0f / 3.0f);
    /* u = (-1, -2) leaves U through -u1 <= 1: scaled by 1/2. */
    failures += check(-1.0f, ICGEN_STATUS_IN_DOMAIN, -0.5f, -1.0f);
    /* Outside the domain with the "safe" policy: the safe input. */
    failures += check(2.5f, ICGEN_STATUS_OUT_OF_DOMAIN, 0.25f, -0.5f);
    failures += check(-1.5f, ICGEN_STATUS_OUT_OF_DOMAIN, 0.25f, -0.5f);
    failures += check(zero / zero, ICGEN_STATUS_NOT_FINITE, 0.25f, -0.5f);
    return failures;
}

void icgen_kernel_test_polytope_clamp(const float u[2], float out[2])
{
    icgen_real v[ICGEN_NOUT];
    v[0] = u[0];
    v[1] = u[1];
    icgen_into_input_set(v);
    out[0] = v[0];
    out[1] = v[1];
}
