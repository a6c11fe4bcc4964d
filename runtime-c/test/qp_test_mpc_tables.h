/*
 * A hand-written 1-state MPC law for the QP kernel's unit tests: horizon 2, H = I, the
 * linear term f = -(x, x) (so the unconstrained minimiser is z = (x, x)), the box
 * |z_i| <= 1 and the coupling row z_0 + z_1 <= 1.5 (scaled to unit norm), none of them
 * depending on x. The answers follow by hand: z = (x, x) for |x| <= 0.75, the projection
 * (0.75, 0.75) onto the coupling row for x >= 0.75, the corner (-1, -1) for x <= -1.
 * Domain |x| <= 4, U = [-1, 1], terminal gain K = -0.5 with x_N = x + z_0 + z_1 (A = B = 1),
 * safe input 0.25, units 1.
 */
#include <stdint.h>

typedef double icgen_real;
typedef uint8_t icgen_index;

#define ICGEN_NX 1u
#define ICGEN_NU 1u
#define ICGEN_QP_NZ 2u
#define ICGEN_QP_N_ROWS 5u
#define ICGEN_QP_N_DOMAIN 2u
#ifndef ICGEN_QP_ITERATION_CAP
#define ICGEN_QP_ITERATION_CAP 8u
#endif
#define ICGEN_QP_TOL_PRIMAL ((icgen_real)1e-8)
#define ICGEN_QP_ZERO_PIVOT ((icgen_real)1e-10)
#define ICGEN_QP_C_ZERO ((icgen_real)1e-8)
#define ICGEN_QP_HAS_LINEAR 1
#define ICGEN_QP_MPC 1
#define ICGEN_QP_N_CONTROLLERS 1u
#define ICGEN_OUT_OF_DOMAIN_SAFE 0

typedef struct {
    icgen_real j[ICGEN_QP_NZ][ICGEN_QP_NZ];
    icgen_real r[ICGEN_QP_NZ][ICGEN_QP_NZ];
    icgen_real z[ICGEN_QP_NZ];
    icgen_real lambda[ICGEN_QP_NZ];
    icgen_real f[ICGEN_QP_NZ];
    icgen_real w[ICGEN_QP_N_ROWS];
    unsigned char in_set[ICGEN_QP_N_ROWS];
    icgen_index act[ICGEN_QP_NZ];
    unsigned q;
} icgen_qp_solver;

typedef struct {
    icgen_index active[ICGEN_QP_NZ];
    unsigned n_active;
    unsigned iterations;
    icgen_real candidate[ICGEN_QP_NZ];
    unsigned candidate_valid;
    icgen_qp_solver scratch;
} icgen_qp_workspace;

static const icgen_real icgen_qp_a[ICGEN_QP_N_ROWS][ICGEN_QP_NZ] = {
    { 1.0, 0.0 },
    { -1.0, 0.0 },
    { 0.0, 1.0 },
    { 0.0, -1.0 },
    { 0.7071067811865476, 0.7071067811865476 },
};
static const icgen_real icgen_qp_b0[ICGEN_QP_N_ROWS] = { 1.0, 1.0, 1.0, 1.0, 1.0606601717798212 };
static const icgen_real icgen_qp_e[ICGEN_QP_N_ROWS][ICGEN_NX] = { { 0.0 }, { 0.0 }, { 0.0 }, { 0.0 }, { 0.0 } };
static const icgen_real icgen_qp_f[ICGEN_QP_NZ][ICGEN_NX] = { { -1.0 }, { -1.0 } };
static const icgen_real icgen_qp_j0[ICGEN_QP_NZ][ICGEN_QP_NZ] = { { 1.0, 0.0 }, { 0.0, 1.0 } };
static const icgen_real icgen_domain_a[ICGEN_QP_N_DOMAIN][ICGEN_NX] = { { 1.0 }, { -1.0 } };
static const icgen_real icgen_domain_b[ICGEN_QP_N_DOMAIN] = { 4.0, 4.0 };
static const icgen_real icgen_box_lower[ICGEN_NX] = { -4.0 };
static const icgen_real icgen_box_upper[ICGEN_NX] = { 4.0 };
static const icgen_real icgen_x_unit_inv[ICGEN_NX] = { 1.0 };
static const icgen_real icgen_u_unit[ICGEN_NU] = { 1.0 };
static const icgen_real icgen_gain_k[ICGEN_NU][ICGEN_NX] = { { -0.5 } };
static const icgen_real icgen_tail_x[ICGEN_NU][ICGEN_NX] = { { -0.5 } };
static const icgen_real icgen_tail_z[ICGEN_NU][ICGEN_QP_NZ] = { { -0.5, -0.5 } };
static const icgen_real icgen_u_lower[ICGEN_NU] = { -1.0 };
static const icgen_real icgen_u_upper[ICGEN_NU] = { 1.0 };
#define ICGEN_N_U_ROWS 0u /* U is a box */
static const icgen_real icgen_safe_input[ICGEN_NU] = { 0.25 };
