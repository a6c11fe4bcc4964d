/*
 * The QP kernel on the 1-state MPC of qp_test_mpc_tables.h with an iteration cap of 0:
 * a state that needs no working-set change is solved; one that needs a change takes the
 * shifted sequence when one is kept and feasible (status 3, shifted again), else K x
 * clamped into U (status 4).
 */
#include "qp_test.h"

#define ICGEN_QP_ITERATION_CAP 0u

#include "qp_test_mpc_tables.h"
#include "../icgen_qp.c"

static int near(icgen_real a, icgen_real b)
{
    const icgen_real d = a - b;
    return d <= 1e-12 && d >= -1e-12;
}

static int check(icgen_real x, icgen_qp_workspace *ws, int status, icgen_real u)
{
    icgen_real xs[1];
    icgen_real us[1] = { -7.0 };
    xs[0] = x;
    return (icgen_qp_evaluate(xs, us, ws) == status && near(us[0], u)) ? 0 : 1;
}

int icgen_qp_test_mpc_cap(void)
{
    icgen_qp_workspace ws;
    int failures = 0;
    icgen_qp_reset(&ws);
    /* No change needed: solved, the sequence (0.5, -0.75) kept. */
    failures += check(0.5, &ws, ICGEN_STATUS_IN_DOMAIN, 0.5);
    /* x = 1 needs a change: the kept sequence, feasible, gives u = 0.5 and is shifted to
     * (-0.75, K x_N) with x_N = 1 + 0.5 - 0.75, K x_N = -0.375. */
    failures += check(1.0, &ws, ICGEN_STATUS_SOLVER_FALLBACK, 0.5);
    failures += (ws.candidate_valid && near(ws.candidate[0], -0.75) && near(ws.candidate[1], -0.375)) ? 0 : 1;
    failures += ws.n_active == 0u ? 0 : 1;
    failures += check(3.0, &ws, ICGEN_STATUS_SOLVER_FALLBACK, -0.75);
    /* Without a kept sequence: K x clamped into U. */
    icgen_qp_reset(&ws);
    failures += check(1.0, &ws, ICGEN_STATUS_SOLVER_FALLBACK_INPUT_ONLY, -0.5);
    failures += check(3.0, &ws, ICGEN_STATUS_SOLVER_FALLBACK_INPUT_ONLY, -1.0);
    failures += check(0, 0, ICGEN_STATUS_IN_DOMAIN, 0.0);
    return failures;
}
