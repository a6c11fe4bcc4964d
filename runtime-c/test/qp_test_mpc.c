/*
 * The QP kernel on the 1-state MPC of qp_test_mpc_tables.h: the hand-derived optima (no
 * row active, the coupling row alone, two box rows added in turn with a tie broken to
 * the first row), warm starts from a working set whose multipliers turn negative, a
 * corrupted workspace, a null workspace, a state outside the domain and NaN.
 */
#include "qp_test.h"
#include "qp_test_mpc_tables.h"

#include "../icgen_qp.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-12 && d >= -1e-12;
}

static int check(icgen_real x, icgen_qp_workspace *ws, int status, icgen_real u, int iterations)
{
    icgen_real xs[1];
    icgen_real us[1] = { -7.0 };
    int s;
    xs[0] = x;
    s = icgen_qp_evaluate(xs, us, ws);
    if (s != status || !near(us[0], u)) {
        return 1;
    }
    return (ws == 0 || iterations < 0 || ws->iterations == (unsigned)iterations) ? 0 : 1;
}

int icgen_qp_test_mpc(void)
{
    icgen_qp_workspace ws;
    int failures = 0;
    icgen_qp_reset(&ws);
    /* No row active: z = (x, x), no working-set change. */
    failures += check(0.5, &ws, ICGEN_STATUS_IN_DOMAIN, 0.5, 0);
    failures += ws.n_active == 0u ? 0 : 1;
    /* The shifted sequence (z_1, K x_N) = (0.5, -0.5 (0.5 + 0.5 + 0.5)) is kept. */
    failures += (ws.candidate_valid && near(ws.candidate[0], 0.5) && near(ws.candidate[1], -0.75)) ? 0 : 1;
    /* The coupling row alone: (0.75, 0.75), one change. */
    icgen_qp_reset(&ws);
    failures += check(1.0, &ws, ICGEN_STATUS_IN_DOMAIN, 0.75, 1);
    failures += (ws.n_active == 1u && ws.active[0] == 4u) ? 0 : 1;
    /* At x = 3 the coupling row is the most violated (3.18 against 2 for the box rows). */
    icgen_qp_reset(&ws);
    failures += check(3.0, &ws, ICGEN_STATUS_IN_DOMAIN, 0.75, 1);
    /* At x = -3 the box rows -z_0 <= 1 and -z_1 <= 1 tie: the first is added first. */
    icgen_qp_reset(&ws);
    failures += check(-3.0, &ws, ICGEN_STATUS_IN_DOMAIN, -1.0, 2);
    failures += (ws.n_active == 2u && ws.active[0] == 1u && ws.active[1] == 3u) ? 0 : 1;
    /* Warm from {1, 3} at x = 1: both multipliers turn negative and are dropped, then
     * the coupling row is added: the cold answer. */
    failures += check(1.0, &ws, ICGEN_STATUS_IN_DOMAIN, 0.75, 1);
    /* Warm from {4}: already optimal at x = 2, no change. */
    failures += check(2.0, &ws, ICGEN_STATUS_IN_DOMAIN, 0.75, 0);
    /* A corrupted workspace (a row out of range, a repeat, a count beyond NZ): the same
     * answers. */
    ws.active[0] = 200u;
    ws.active[1] = 1u;
    ws.n_active = 9u;
    failures += check(3.0, &ws, ICGEN_STATUS_IN_DOMAIN, 0.75, -1);
    ws.active[0] = 1u;
    ws.active[1] = 1u;
    ws.n_active = 2u;
    failures += check(-0.25, &ws, ICGEN_STATUS_IN_DOMAIN, -0.25, -1);
    /* A null workspace: a cold start. */
    failures += check(3.0, 0, ICGEN_STATUS_IN_DOMAIN, 0.75, -1);
    failures += check(-3.0, 0, ICGEN_STATUS_IN_DOMAIN, -1.0, -1);
    /* Outside the domain: K x clamped into U; NaN: the safe input. */
    failures += check(5.0, &ws, ICGEN_STATUS_OUT_OF_DOMAIN, -1.0, 0);
    failures += check(-4.5, &ws, ICGEN_STATUS_OUT_OF_DOMAIN, 1.0, 0);
    {
        icgen_real xs[1];
        icgen_real us[1];
        const icgen_real zero = (icgen_real)0;
        xs[0] = zero / zero;
        failures += (icgen_qp_evaluate(xs, us, &ws) == ICGEN_STATUS_NOT_FINITE && near(us[0], 0.25)) ? 0 : 1;
        xs[0] = (icgen_real)1 / zero;
        failures += (icgen_qp_evaluate(xs, us, &ws) == ICGEN_STATUS_NOT_FINITE && near(us[0], 0.25)) ? 0 : 1;
    }
    /* The kernel's square root. */
    failures += (near(icgen_sqrt(2.0), 1.4142135623730951) && near(icgen_sqrt(0.0), 0.0) &&
                 near(icgen_sqrt(1e300) / 1e150, 1.0) && near(icgen_sqrt(1e-300) / 1e-150, 1.0) &&
                 icgen_sqrt(-1e-20) == 0.0)
                    ? 0
                    : 1;
    return failures;
}
