/*
 * icgen runtime LP kernel: implicit interpolating control via LP (4.10), solved online by
 * a dense dual simplex method, with a saturated outer controller (icgen_lp_saturated.c)
 * or vertex control over C_N in its LP form (3.46) (icgen_lp_vertex.c), whichever file
 * the generator inserts after this one. C99, freestanding: no
 * heap, no stdio, no libm, no recursion, no global mutable state (the caller owns the
 * workspace); every loop is bounded by a compile-time constant.
 *
 * This file is written once by hand and copied verbatim into every emitted <prefix>.c of
 * an implicit law, after the tables. Everything here is `static`, so several laws link
 * into one program.
 *
 * The LP, in the normalised units icgen computes in (x~ = x / S_x, u~ = u / S_u, S
 * diagonal powers of two, so both conversions are exact), with z = (r', c) in R^NZ,
 * NZ = NX + 1, r' = c r_v the part of x~ handled by the outer controller:
 *
 *     minimise c  subject to  a_i . z <= b_i(x~)  for every row i,
 *
 * rows in this order: the ICGEN_LP_N_PARAM rows of Omega_max, -F_o r' + g_o c <= g_o -
 * F_o x~, whose right-hand side b_i = icgen_lp_b0[i] + icgen_lp_e[i] . x~ depends on the
 * state; then the ICGEN_LP_N_DOMAIN rows of the outer set Omega_s, F r' - g c <= 0; then
 * c <= 1 and -c <= 0. Every row is scaled to unit norm in z.
 *
 * Why a dual simplex over a basis of NZ rows. The LP has few variables (NZ <= ~13) and
 * many rows (the truck: 7 and 1130). A basis is a set of NZ rows; its vertex is
 * z = A_B^-1 b_B and its multipliers y solve A_B^T y = -e_c. The multipliers, hence dual
 * feasibility (y >= 0), do not depend on b, i.e. not on the state: a basis that is
 * optimal for one state is a valid dual-feasible start for every state. So the kernel
 * starts from the previous call's optimal basis (the warm start, kept in the caller's
 * workspace), or from a basis the generator found optimal at a domain state and checked
 * for y >= 0 (the cold start, icgen_lp_cold_basis), and only ever restores primal
 * feasibility: pick the most violated row, ratio test on the multipliers, swap one row.
 * Each iteration factors the NZ x NZ basis matrix afresh (LU with partial pivoting,
 * about NZ^3/3 multiply-adds, small next to the row scan of N_ROWS x NZ): no update
 * formula, so no drift, and a corrupted workspace can do no more than cost a cold start.
 * A primal (active-set) method would need a primal-feasible start, which the state
 * moves; an interior-point method gives no vertex and no bounded iteration count.
 *
 * Rules (identical in the generator's in-process version, icgen::opt::embedded_lp, and
 * in the Rust kernel):
 *   entering row  the most violated row, a_i . z - b_i > ICGEN_LP_TOL_PRIMAL (the first
 *                 such row in row order on ties); after ICGEN_LP_DEGENERATE_RUN pivots in
 *                 a row without progress (ratio 0), Bland's rule for the rest of the call:
 *                 the first violated row in row order
 *   leaving row   Harris' two-pass ratio test on the multipliers over the directions
 *                 d = A_B^-T a_r with d_k > ICGEN_LP_TOL_PIVOT: the bound
 *                 t_max = min_k (y_k + ICGEN_LP_TOL_DUAL / 2) / d_k, then among the k with
 *                 y_k / d_k <= t_max the largest d_k (Bland: the smallest row index),
 *                 ties to the smallest row index; so every multiplier stays above
 *                 -ICGEN_LP_TOL_DUAL / 2
 *   optimal       no row violated by more than ICGEN_LP_TOL_PRIMAL (a row scan may skip
 *                 rows that provably cannot be violated, see icgen_lp_scan_state: the
 *                 same decision as a full scan)
 *   failure       a basis matrix pivot below ICGEN_LP_TOL_SINGULAR, a multiplier below
 *                 -ICGEN_LP_TOL_DUAL, no d_k > ICGEN_LP_TOL_PIVOT (the LP is infeasible),
 *                 or ICGEN_LP_ITERATION_CAP pivots without reaching the optimum.
 * A failure on the warm basis before the first pivot (an uninitialised or corrupted
 * workspace) restarts from the cold basis; any other failure gives the outer controller
 * alone, u = u_outer(x~) (sat(K_s x~), or vertex control at x~), c = 1, with
 * ICGEN_STATUS_SOLVER_FALLBACK (c = 1, r' = x~ is feasible at every state of the domain,
 * and the outer controller keeps its set invariant), and resets the workspace to the
 * cold basis. Vertex control has an LP of its own; when that fails too (it never did on
 * icgen's test states), the safe input, still with ICGEN_STATUS_SOLVER_FALLBACK.
 *
 * Inside Omega_max (every b_i(x~) of its rows >= -ICGEN_LP_TOL_PRIMAL) z = 0 is feasible,
 * hence optimal (c >= 0), and the only optimum (Omega_s is bounded, so c = 0 forces
 * r' = 0): u = K x~ without a simplex iteration. The workspace is left as it is.
 *
 * The input: u~ = u_part(r', c) + K (x~ - r') (K: the inner controller, see
 * icgen_inner_part), the outer part 0 when c <= ICGEN_LP_C_ZERO
 * (as the generator's in-process law does); then clamped into the box U as a last safety
 * net (a polytopic U: into its bounding box, then scaled radially into U), and
 * u = S_u u~. The outer part is the outer controller's share of x~ in c C:
 * c sat(K_s r' / c) for the saturated controller, computed without a division as
 * clamp(K_s r', c u_lower, c u_upper) (the same number for c > 0); vertex control is
 * positively homogeneous and is evaluated at r' itself. When vertex control's LP fails
 * at r', the outer controller alone as above.
 *
 * The including file provides:
 *   icgen_real, icgen_index       double (the generator emits implicit laws in double
 *                                 only: the tolerances below are set for it); the
 *                                 smallest unsigned type holding every row index
 *   ICGEN_NX, ICGEN_NU            state and input dimensions
 *   ICGEN_LP_NZ                   LP variables, ICGEN_NX + 1 (the basis size)
 *   ICGEN_LP_N_ROWS               LP rows
 *   ICGEN_LP_N_PARAM              rows whose right-hand side depends on x (the first)
 *   ICGEN_LP_N_DOMAIN             rows of the outer set (following them)
 *   ICGEN_LP_ITERATION_CAP        pivots per call (see the banner for the work bound)
 *   ICGEN_LP_DEGENERATE_RUN       degenerate pivots in a row before Bland's rule
 *   ICGEN_LP_TOL_PRIMAL, ICGEN_LP_TOL_DUAL, ICGEN_LP_TOL_PIVOT, ICGEN_LP_TOL_SINGULAR,
 *   ICGEN_LP_C_ZERO               the tolerances above (icgen_real constants)
 *   ICGEN_LP_INNER_IN_DOMAIN      1: Omega_max lies in the domain (checked by the
 *                                 generator), so a state in Omega_max skips the domain
 *                                 rows
 *   ICGEN_LP_DOMAIN_IMPLIED       1: every LP point the kernel accepts proves that x
 *                                 passes the domain test (the generator's bound, see
 *                                 the banner), so the domain rows are tested only after
 *                                 a failed LP (to tell status 1 from status 3): the same
 *                                 statuses as testing them first, one scan of the outer
 *                                 rows less per call
 *   ICGEN_OUT_OF_DOMAIN_SAFE      1: a state outside the domain gets icgen_safe_input;
 *                                 0: it gets the outer controller alone, u_outer(x~)
 *   icgen_lp_a[ICGEN_LP_N_ROWS][ICGEN_LP_NZ], icgen_lp_b0[ICGEN_LP_N_ROWS]
 *   icgen_lp_e[ICGEN_LP_N_PARAM][ICGEN_NX]
 *   icgen_lp_domain_slack[ICGEN_LP_N_DOMAIN]
 *                                 x~ is in the domain when it lies in the box and every
 *                                 outer row holds at z = (x~, 1) within its slack
 *   icgen_lp_cold_basis[ICGEN_LP_NZ]
 *   icgen_box_lower[ICGEN_NX], icgen_box_upper[ICGEN_NX]
 *                                 the domain's bounding box in normalised units, with
 *                                 the domain check's slack
 *   icgen_x_unit_inv[ICGEN_NX], icgen_u_unit[ICGEN_NU]   1 / S_x and S_u
 *   icgen_gain_k[ICGEN_NU][ICGEN_NX]
 *                                 the inner gain K (normalised)
 *   icgen_vindex                  the type of a vertex index of vertex control (any
 *                                 unsigned type with a saturated outer controller)
 *   icgen_u_lower[ICGEN_NU], icgen_u_upper[ICGEN_NU]
 *                                 the box U (normalised), also the saturation bounds
 *                                 (a polytopic U, vertex outer controller only: its
 *                                 bounding box)
 *   ICGEN_N_U_ROWS                rows of a polytopic U (0 for a box U), and when not 0
 *                                 icgen_u_rows[ICGEN_N_U_ROWS][ICGEN_NU] and
 *                                 icgen_u_rhs[ICGEN_N_U_ROWS] (normalised, unit norm)
 *   icgen_safe_input[ICGEN_NU]    in the user's units
 * and the outer controller's file, inserted after this one, defines the two functions
 * declared below (and reads its own tables, listed in its header); the inner
 * controller's file after it defines icgen_inner_part (icgen_lp_inner_gain.c reads
 * icgen_gain_k; on the upper level of a two-level law, where the state-dependent rows are
 * those of C_s and the outer set is C_N, icgen_lp_two_level.c defines it as the lower
 * level's vertex control over C_s). icgen_lp_base.c
 * (the status codes, icgen_is_finite, icgen_abs, icgen_dot_nx) comes before this file.
 */

/* The outer controller, defined by the file that follows this one. Both write the
 * normalised input, before the box, and return 1, or 0 when the controller's own solver
 * failed (vertex control's LP; u is then unspecified). vbasis is vertex control's warm
 * start in the caller's workspace (null: cold), *vpivots (when not null) counts its
 * pivots; the saturated controller ignores both. */
/* The outer controller alone at the normalised state xs. */
static int icgen_outer_input(const icgen_real xs[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_vindex *vbasis,
                             unsigned *vpivots);
/* Its part at z = (r', c), c in (ICGEN_LP_C_ZERO, 1]: the input for r' in c C. */
static int icgen_outer_part(const icgen_real z[ICGEN_LP_NZ], icgen_real coefficient, icgen_real u[ICGEN_NU],
                            icgen_vindex *vbasis, unsigned *vpivots);
/* The inner controller, defined by the file that follows the outer controller's: the gain
 * K (icgen_lp_inner_gain.c), or on the upper level of a two-level law vertex control
 * over C_s (icgen_lp_two_level.c). Its input for r in (1 - c) times the inner set (the
 * rows of the state-dependent right-hand sides), normalised, before the box; returns 1,
 * or 0 when its own solver failed. It is positively homogeneous, so it is evaluated at r
 * itself; at x~ in the inner set (c = 0) it is the inner controller alone. */
static int icgen_inner_part(const icgen_real r[ICGEN_NX], icgen_real u[ICGEN_NU]);

/* Outcomes of one simplex run. */
#define ICGEN_LP_OPTIMAL 0
#define ICGEN_LP_BAD_START 1
#define ICGEN_LP_FAILED 2

/* As icgen_dot_nx (icgen_lp_base.c), over the NZ terms of an LP row. */
static inline icgen_real icgen_dot_nz(const icgen_real a[ICGEN_LP_NZ], const icgen_real x[ICGEN_LP_NZ])
{
    icgen_real s = (icgen_real)0;
#if ICGEN_LP_NZ > 0
    s += a[0] * x[0];
#endif
#if ICGEN_LP_NZ > 1
    s += a[1] * x[1];
#endif
#if ICGEN_LP_NZ > 2
    s += a[2] * x[2];
#endif
#if ICGEN_LP_NZ > 3
    s += a[3] * x[3];
#endif
#if ICGEN_LP_NZ > 4
    s += a[4] * x[4];
#endif
#if ICGEN_LP_NZ > 5
    s += a[5] * x[5];
#endif
#if ICGEN_LP_NZ > 6
    s += a[6] * x[6];
#endif
#if ICGEN_LP_NZ > 7
    s += a[7] * x[7];
#endif
#if ICGEN_LP_NZ > 8
    s += a[8] * x[8];
#endif
#if ICGEN_LP_NZ > 9
    s += a[9] * x[9];
#endif
#if ICGEN_LP_NZ > 10
    s += a[10] * x[10];
#endif
#if ICGEN_LP_NZ > 11
    s += a[11] * x[11];
#endif
#if ICGEN_LP_NZ > 12
    s += a[12] * x[12];
#endif
#if ICGEN_LP_NZ > 13
    s += a[13] * x[13];
#endif
#if ICGEN_LP_NZ > 14
    s += a[14] * x[14];
#endif
#if ICGEN_LP_NZ > 15
    s += a[15] * x[15];
#endif
#if ICGEN_LP_NZ > 16
    {
        unsigned j;
        for (j = 16u; j < ICGEN_LP_NZ; ++j) {
            s += a[j] * x[j];
        }
    }
#endif
    return s;
}

/* The right-hand side of row r (bp: those of the state-dependent rows). */
static icgen_real icgen_lp_rhs(const icgen_real bp[ICGEN_LP_N_PARAM], unsigned r)
{
    return r < ICGEN_LP_N_PARAM ? bp[r] : icgen_lp_b0[r];
}

/* Pricing of row r with violation v: the most violated row so far, or with Bland's rule
 * the first violated one. */
static void icgen_lp_price(unsigned r, icgen_real v, int bland, icgen_real *worst, unsigned *entering)
{
    if (v > *worst && !(bland && *entering != ICGEN_LP_N_ROWS)) {
        *worst = v;
        *entering = r;
    }
}

/* P M = L U of a basis matrix, in place: L below the diagonal (unit diagonal implied),
 * U on and above it, perm[k] the row of M at position k. (A struct, so that a const
 * pointer to it passes without C's qualifier rules for arrays of arrays.) */
typedef struct {
    icgen_real m[ICGEN_LP_NZ][ICGEN_LP_NZ];
    unsigned perm[ICGEN_LP_NZ];
} icgen_lp_lu;

/* The basis matrix (rows icgen_lp_a[basis[k]]) factored into *f. Returns 0 when a pivot is below ICGEN_LP_TOL_SINGULAR (rows have unit
 * norm, so the pivots are relative to the data). */
static int icgen_lp_factor(const icgen_index basis[ICGEN_LP_NZ], icgen_lp_lu *f)
{
    icgen_real (*m)[ICGEN_LP_NZ] = f->m;
    unsigned *perm = f->perm;
    unsigned i;
    unsigned j;
    unsigned k;
    for (k = 0u; k < ICGEN_LP_NZ; ++k) {
        for (j = 0u; j < ICGEN_LP_NZ; ++j) {
            m[k][j] = icgen_lp_a[basis[k]][j];
        }
        perm[k] = k;
    }
    for (k = 0u; k < ICGEN_LP_NZ; ++k) {
        unsigned p = k;
        icgen_real best = icgen_abs(m[k][k]);
        for (i = k + 1u; i < ICGEN_LP_NZ; ++i) {
            const icgen_real v = icgen_abs(m[i][k]);
            if (v > best) {
                best = v;
                p = i;
            }
        }
        if (!(best >= ICGEN_LP_TOL_SINGULAR)) {
            return 0;
        }
        if (p != k) {
            const unsigned t = perm[k];
            perm[k] = perm[p];
            perm[p] = t;
            for (j = 0u; j < ICGEN_LP_NZ; ++j) {
                const icgen_real v = m[k][j];
                m[k][j] = m[p][j];
                m[p][j] = v;
            }
        }
        for (i = k + 1u; i < ICGEN_LP_NZ; ++i) {
            const icgen_real l = m[i][k] / m[k][k];
            m[i][k] = l;
            for (j = k + 1u; j < ICGEN_LP_NZ; ++j) {
                m[i][j] -= l * m[k][j];
            }
        }
    }
    return 1;
}

/* Solves M z = b for the factored M: L w = P b, then U z = w. */
static void icgen_lp_solve(const icgen_lp_lu *f, const icgen_real b[ICGEN_LP_NZ], icgen_real z[ICGEN_LP_NZ])
{
    const icgen_real (*m)[ICGEN_LP_NZ] = f->m;
    const unsigned *perm = f->perm;
    unsigned i;
    unsigned j;
    for (i = 0u; i < ICGEN_LP_NZ; ++i) {
        icgen_real s = b[perm[i]];
        for (j = 0u; j < i; ++j) {
            s -= m[i][j] * z[j];
        }
        z[i] = s;
    }
    for (i = ICGEN_LP_NZ; i-- > 0u;) {
        icgen_real s = z[i];
        for (j = i + 1u; j < ICGEN_LP_NZ; ++j) {
            s -= m[i][j] * z[j];
        }
        z[i] = s / m[i][i];
    }
}

/* Solves M^T y = c for the factored M: U^T s = c, L^T t = s, y = P^T t. */
static void icgen_lp_solve_transposed(const icgen_lp_lu *f, const icgen_real c[ICGEN_LP_NZ],
                                      icgen_real y[ICGEN_LP_NZ])
{
    const icgen_real (*m)[ICGEN_LP_NZ] = f->m;
    const unsigned *perm = f->perm;
    icgen_real t[ICGEN_LP_NZ];
    unsigned i;
    unsigned j;
    for (i = 0u; i < ICGEN_LP_NZ; ++i) {
        icgen_real s = c[i];
        for (j = 0u; j < i; ++j) {
            s -= m[j][i] * t[j];
        }
        t[i] = s / m[i][i];
    }
    for (i = ICGEN_LP_NZ; i-- > 0u;) {
        icgen_real s = t[i];
        for (j = i + 1u; j < ICGEN_LP_NZ; ++j) {
            s -= m[j][i] * t[j];
        }
        t[i] = s;
    }
    for (i = 0u; i < ICGEN_LP_NZ; ++i) {
        y[perm[i]] = t[i];
    }
}

/* The row scans of one run. A full scan records every row's violation v_i = a_i.z_ref - b_i
 * at its vertex z_ref. A later scan at z skips the rows with v_i < -rho, where rho >=
 * |z - z_ref|_2 (an upper bound computed without a square root, see icgen_lp_radius): for
 * a row of unit norm |a.(z - z_ref)| <= |z - z_ref|_2, so such a row has v < 0 at z, up to
 * rounding far below ICGEN_LP_TOL_PRIMAL, and a full scan would not pick it either: both
 * pick the same row. After a scan that visited more than half of the rows the next one
 * is full again and moves z_ref. Without scratch space (w null) every scan is full. */
/* An upper bound on |z - z_ref|_2 without a square root: Newton's step g -> (g + m/g)/2
 * for sqrt(m), m = |z - z_ref|_2^2, never goes below sqrt(m) from any g > 0 (the mean of
 * g and m/g is at least their geometric mean), and three steps from g = max_k |z_k -
 * z_ref_k| (at least sqrt(m / NZ)) come within a few per mille of it; the factor
 * 1 + 1e-9 covers the rounding. */
static icgen_real icgen_lp_radius(const icgen_real z[ICGEN_LP_NZ], const icgen_real z_ref[ICGEN_LP_NZ])
{
    icgen_real m = (icgen_real)0;
    icgen_real g = (icgen_real)0;
    unsigned k;
    for (k = 0u; k < ICGEN_LP_NZ; ++k) {
        const icgen_real d = z[k] - z_ref[k];
        const icgen_real a = icgen_abs(d);
        m += d * d;
        if (a > g) {
            g = a;
        }
    }
    if (!(g > (icgen_real)0)) {
        return (icgen_real)0;
    }
    for (k = 0u; k < 3u; ++k) {
        g = (icgen_real)0.5 * (g + m / g);
    }
    return g * (icgen_real)1.000000001;
}

typedef struct {
    icgen_real *w;
    icgen_real z_ref[ICGEN_LP_NZ];
    int full;
} icgen_lp_scan_state;

/* One scan at z over the rows first .. end - 1, whose right-hand sides are b[0 ..]:
 * prices every row that the recorded violations (w, when not null) do not rule out, and
 * with `record` stores each row's violation in w. Returns the rows visited. */
static unsigned icgen_lp_scan_rows(unsigned first, unsigned end, const icgen_real *b, const icgen_real z[ICGEN_LP_NZ],
                                   icgen_real *w, int record, icgen_real radius, int bland, icgen_real *worst,
                                   unsigned *entering)
{
    unsigned visited = 0u;
    unsigned i;
    if (w == 0) {
        for (i = first; i < end; ++i) {
            icgen_lp_price(i, icgen_dot_nz(icgen_lp_a[i], z) - b[i - first], bland, worst, entering);
        }
        return end - first;
    }
    if (record) {
        for (i = first; i < end; ++i) {
            const icgen_real v = icgen_dot_nz(icgen_lp_a[i], z) - b[i - first];
            w[i] = v;
            icgen_lp_price(i, v, bland, worst, entering);
        }
        return end - first;
    }
    for (i = first; i < end; ++i) {
        if (w[i] < -radius) {
            continue;
        }
        ++visited;
        icgen_lp_price(i, icgen_dot_nz(icgen_lp_a[i], z) - b[i - first], bland, worst, entering);
    }
    return visited;
}

/* One scan at z: the entering row (ICGEN_LP_N_ROWS when none is violated). */
static void icgen_lp_scan(icgen_lp_scan_state *scan, const icgen_real bp[ICGEN_LP_N_PARAM],
                          const icgen_real z[ICGEN_LP_NZ], int bland, icgen_real *worst, unsigned *entering)
{
    const int full = scan->w == 0 || scan->full;
    const icgen_real radius = full ? (icgen_real)0 : icgen_lp_radius(z, scan->z_ref);
    unsigned visited;
    unsigned k;
    /* Rows in ascending order: the state-dependent ones, then the others. */
    visited = icgen_lp_scan_rows(0u, ICGEN_LP_N_PARAM, bp, z, scan->w, full, radius, bland, worst, entering);
    visited += icgen_lp_scan_rows(ICGEN_LP_N_PARAM, ICGEN_LP_N_ROWS, icgen_lp_b0 + ICGEN_LP_N_PARAM, z, scan->w,
                                  full, radius, bland, worst, entering);
    if (full) {
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            scan->z_ref[k] = z[k];
        }
        scan->full = 0;
    } else {
        scan->full = visited > ICGEN_LP_N_ROWS / 2u;
    }
}

/* One simplex run from `basis` (replaced by the last basis): the vertex z of an optimal
 * basis and ICGEN_LP_OPTIMAL, ICGEN_LP_BAD_START when the starting basis is not a
 * valid dual-feasible basis, or ICGEN_LP_FAILED. bp holds the right-hand sides of the
 * ICGEN_LP_N_PARAM state-dependent rows; *pivots counts the pivots made; scratch (null,
 * or ICGEN_LP_N_ROWS reals) lets the row scans skip rows that cannot be violated. */
static int icgen_lp_run(const icgen_real bp[ICGEN_LP_N_PARAM], icgen_index basis[ICGEN_LP_NZ],
                        icgen_real z[ICGEN_LP_NZ], unsigned *pivots, icgen_real *scratch)
{
    icgen_lp_scan_state scan;
    icgen_lp_lu f;
    icgen_real rhs[ICGEN_LP_NZ];
    icgen_real cost[ICGEN_LP_NZ];
    icgen_real y[ICGEN_LP_NZ];
    icgen_real d[ICGEN_LP_NZ];
    unsigned degenerate = 0u;
    int bland = 0;
    unsigned it;
    unsigned k;
    *pivots = 0u;
    scan.w = scratch;
    scan.full = 1;
    for (k = 0u; k < ICGEN_LP_NZ; ++k) {
        if ((unsigned)basis[k] >= ICGEN_LP_N_ROWS) {
            return ICGEN_LP_BAD_START;
        }
        cost[k] = (icgen_real)0;
        scan.z_ref[k] = (icgen_real)0;
    }
    cost[ICGEN_LP_NZ - 1u] = (icgen_real)-1;
    for (it = 0u; it <= ICGEN_LP_ITERATION_CAP; ++it) {
        const int failure = it == 0u ? ICGEN_LP_BAD_START : ICGEN_LP_FAILED;
        unsigned entering = ICGEN_LP_N_ROWS;
        unsigned leaving = ICGEN_LP_NZ;
        icgen_real worst = ICGEN_LP_TOL_PRIMAL;
        icgen_real t_max;
        if (!icgen_lp_factor(basis, &f)) {
            return failure;
        }
        /* Multipliers: A_B^T y = -e_c. */
        icgen_lp_solve_transposed(&f, cost, y);
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            if (!(y[k] >= -ICGEN_LP_TOL_DUAL)) {
                return failure;
            }
        }
        /* Vertex: A_B z = b_B. */
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            rhs[k] = icgen_lp_rhs(bp, basis[k]);
        }
        icgen_lp_solve(&f, rhs, z);
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            if (!icgen_is_finite(z[k])) {
                return failure;
            }
        }
        /* Pricing: the most violated row (Bland: the first violated one). */
        icgen_lp_scan(&scan, bp, z, bland, &worst, &entering);
        if (entering == ICGEN_LP_N_ROWS) {
            return ICGEN_LP_OPTIMAL;
        }
        if (it == ICGEN_LP_ITERATION_CAP) {
            break;
        }
        /* Ratio test (Harris): the bound, then the largest direction within it. */
        icgen_lp_solve_transposed(&f, icgen_lp_a[entering], d);
        t_max = (icgen_real)-1;
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            if (d[k] > ICGEN_LP_TOL_PIVOT) {
                const icgen_real t = (y[k] + ICGEN_LP_TOL_DUAL / (icgen_real)2) / d[k];
                if (t_max < (icgen_real)0 || t < t_max) {
                    t_max = t;
                }
            }
        }
        if (t_max < (icgen_real)0) {
            /* No multiplier limits the step: the dual is unbounded, the LP infeasible. */
            return ICGEN_LP_FAILED;
        }
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            if (d[k] > ICGEN_LP_TOL_PIVOT && y[k] / d[k] <= t_max) {
                int better;
                if (leaving == ICGEN_LP_NZ) {
                    better = 1;
                } else if (bland) {
                    better = basis[k] < basis[leaving];
                } else {
                    better = d[k] > d[leaving] || (d[k] == d[leaving] && basis[k] < basis[leaving]);
                }
                if (better) {
                    leaving = k;
                }
            }
        }
        /* Unreachable: the k that attains t_max qualifies. Kept for corrupted tables. */
        if (leaving == ICGEN_LP_NZ) {
            return ICGEN_LP_FAILED;
        }
        if (y[leaving] <= (icgen_real)0) {
            ++degenerate;
            if (degenerate >= ICGEN_LP_DEGENERATE_RUN) {
                bland = 1;
            }
        } else {
            degenerate = 0u;
        }
        basis[leaving] = (icgen_index)entering;
        ++*pivots;
    }
    return ICGEN_LP_FAILED;
}

/* Clamps u (normalised) into the box U; a polytopic U (vertex outer controller only):
 * into its bounding box, then scaled radially towards the origin (inside U) until every
 * row of U holds, as the explicit laws' safety net does. */
static void icgen_into_input_box(icgen_real u[ICGEN_NU])
{
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        if (u[i] < icgen_u_lower[i]) {
            u[i] = icgen_u_lower[i];
        } else if (u[i] > icgen_u_upper[i]) {
            u[i] = icgen_u_upper[i];
        }
    }
#if ICGEN_N_U_ROWS > 0
    {
        icgen_real scale = (icgen_real)1;
        unsigned r;
        for (r = 0u; r < ICGEN_N_U_ROWS; ++r) {
            icgen_real s = (icgen_real)0;
            for (i = 0u; i < ICGEN_NU; ++i) {
                s += icgen_u_rows[r][i] * u[i];
            }
            if (s > icgen_u_rhs[r]) {
                const icgen_real q = icgen_u_rhs[r] / s;
                if (q < scale) {
                    scale = q;
                }
            }
        }
        if (scale < (icgen_real)1) {
            for (i = 0u; i < ICGEN_NU; ++i) {
                u[i] *= scale;
            }
        }
    }
#endif
}

/* Scales the normalised input u into the user's units. */
static void icgen_to_user_input(icgen_real u[ICGEN_NU])
{
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] *= icgen_u_unit[i];
    }
}

/* The output for a non-finite state (and, with ICGEN_OUT_OF_DOMAIN_SAFE, for a state
 * outside the domain): the safe input, in the user's units. */
static void icgen_safe_output(icgen_real u[ICGEN_NU])
{
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = icgen_safe_input[i];
    }
}

/* The outer controller alone at the normalised state xs, clamped into U, in the user's
 * units; the safe input when its solver fails. */
static void icgen_outer_alone(const icgen_real xs[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_vindex *vbasis,
                              unsigned *vpivots)
{
    if (!icgen_outer_input(xs, u, vbasis, vpivots)) {
        icgen_safe_output(u);
        return;
    }
    icgen_into_input_box(u);
    icgen_to_user_input(u);
}

/* The output for a finite state outside the domain: the safe input, or with the "clamp"
 * policy the outer controller alone (vertex control from its cold basis: the workspace
 * is left as it is outside the domain); c = 1. */
static void icgen_outside_output(const icgen_real xs[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_real *c,
                                 unsigned *vpivots)
{
#if ICGEN_OUT_OF_DOMAIN_SAFE
    (void)xs;
    (void)vpivots;
    icgen_safe_output(u);
#else
    icgen_outer_alone(xs, u, 0, vpivots);
#endif
    *c = (icgen_real)1;
}

/* Whether the normalised state xs, inside the bounding box, is in the domain: every
 * outer row holds at z = (xs, 1) within its slack. Written so that a NaN fails. */
static int icgen_lp_in_domain(const icgen_real xs[ICGEN_NX])
{
    unsigned i;
    for (i = 0u; i < ICGEN_LP_N_DOMAIN; ++i) {
        const icgen_real *a = icgen_lp_a[ICGEN_LP_N_PARAM + i];
        const icgen_real v = icgen_dot_nx(a, xs) + a[ICGEN_NX];
        if (!(v <= icgen_lp_domain_slack[i])) {
            return 0;
        }
    }
    return 1;
}

/* Evaluates the law at x (user units) into u (user units) and *c; returns an
 * ICGEN_STATUS_* code. `basis` is the warm start, replaced by the optimal basis of this
 * call (by the cold basis after a fallback), or null for a cold start on every call;
 * *pivots (when not null) receives the pivots this call made; scratch (null, or
 * ICGEN_LP_N_ROWS reals of the caller's workspace, no value carried between calls)
 * speeds up the row scans without changing any decision; vbasis and *vpivots are the
 * same for vertex control's LP (unused with a saturated outer controller). */
static int icgen_lp_evaluate(const icgen_real x[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_real *c,
                             icgen_index *basis, unsigned *pivots, icgen_real *scratch, icgen_vindex *vbasis,
                             unsigned *vpivots)
{
    icgen_real xs[ICGEN_NX];
    icgen_real bp[ICGEN_LP_N_PARAM];
    icgen_real z[ICGEN_LP_NZ];
    icgen_index work[ICGEN_LP_NZ];
    icgen_real coefficient;
    icgen_real outer[ICGEN_NU];
    icgen_real inner[ICGEN_NU];
    icgen_real rest[ICGEN_NX];
    unsigned made = 0u;
    unsigned i;
    unsigned k;
    int in_box = 1;
    int in_omega_max = 1;
    int run;

    if (pivots != 0) {
        *pivots = 0u;
    }
    if (vpivots != 0) {
        *vpivots = 0u;
    }
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!icgen_is_finite(x[i])) {
            icgen_safe_output(u);
            *c = (icgen_real)1;
            return ICGEN_STATUS_NOT_FINITE;
        }
        xs[i] = x[i] * icgen_x_unit_inv[i];
    }
    /* The box first, so that the rows below only meet bounded states. */
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!(xs[i] >= icgen_box_lower[i] && xs[i] <= icgen_box_upper[i])) {
            in_box = 0;
        }
    }
    if (in_box) {
        for (i = 0u; i < ICGEN_LP_N_PARAM; ++i) {
            bp[i] = icgen_lp_b0[i] + icgen_dot_nx(icgen_lp_e[i], xs);
            if (!(bp[i] >= -ICGEN_LP_TOL_PRIMAL)) {
                in_omega_max = 0;
            }
        }
    }
    /* The domain rows: skipped in Omega_max when it lies in the domain, and deferred to
     * a failed LP when every solved LP implies them (ICGEN_LP_DOMAIN_IMPLIED). */
    if (!in_box || !((ICGEN_LP_INNER_IN_DOMAIN && in_omega_max) || ICGEN_LP_DOMAIN_IMPLIED ||
                     icgen_lp_in_domain(xs))) {
        icgen_outside_output(xs, u, c, vpivots);
        return ICGEN_STATUS_OUT_OF_DOMAIN;
    }
    if (in_omega_max) {
        /* In Omega_max: z = 0 is the only optimum, u = K x~ (the inner controller alone). */
        if (!icgen_inner_part(xs, u)) {
            icgen_outer_alone(xs, u, vbasis, vpivots);
            *c = (icgen_real)1;
            return ICGEN_STATUS_SOLVER_FALLBACK;
        }
        icgen_into_input_box(u);
        icgen_to_user_input(u);
        *c = (icgen_real)0;
        return ICGEN_STATUS_IN_DOMAIN;
    }

    for (k = 0u; k < ICGEN_LP_NZ; ++k) {
        work[k] = basis != 0 ? basis[k] : icgen_lp_cold_basis[k];
    }
    run = icgen_lp_run(bp, work, z, &made, scratch);
    if (run == ICGEN_LP_BAD_START && basis != 0) {
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            work[k] = icgen_lp_cold_basis[k];
        }
        run = icgen_lp_run(bp, work, z, &made, scratch);
    }
    if (pivots != 0) {
        *pivots = made;
    }
    if (run != ICGEN_LP_OPTIMAL) {
        if (ICGEN_LP_DOMAIN_IMPLIED && !icgen_lp_in_domain(xs)) {
            /* The status the domain test would have given before the LP; the workspace is
             * left as it is, as for every state outside the domain. */
            icgen_outside_output(xs, u, c, vpivots);
            return ICGEN_STATUS_OUT_OF_DOMAIN;
        }
        if (basis != 0) {
            for (k = 0u; k < ICGEN_LP_NZ; ++k) {
                basis[k] = icgen_lp_cold_basis[k];
            }
        }
        icgen_outer_alone(xs, u, vbasis, vpivots);
        *c = (icgen_real)1;
        return ICGEN_STATUS_SOLVER_FALLBACK;
    }
    if (basis != 0) {
        for (k = 0u; k < ICGEN_LP_NZ; ++k) {
            basis[k] = work[k];
        }
    }

    coefficient = z[ICGEN_NX];
    if (coefficient < (icgen_real)0) {
        coefficient = (icgen_real)0;
    } else if (coefficient > (icgen_real)1) {
        coefficient = (icgen_real)1;
    }
    for (i = 0u; i < ICGEN_NU; ++i) {
        outer[i] = (icgen_real)0;
    }
    if (coefficient > ICGEN_LP_C_ZERO && !icgen_outer_part(z, coefficient, outer, vbasis, vpivots)) {
        /* Vertex control's LP failed at r': the outer controller alone (the LP's basis,
         * optimal, stays). */
        icgen_outer_alone(xs, u, vbasis, vpivots);
        *c = (icgen_real)1;
        return ICGEN_STATUS_SOLVER_FALLBACK;
    }
    /* The inner part at x~ - r' (K (x~ - r'), summed as icgen_dot_nx sums). */
    for (i = 0u; i < ICGEN_NX; ++i) {
        rest[i] = xs[i] - z[i];
    }
    if (!icgen_inner_part(rest, inner)) {
        icgen_outer_alone(xs, u, vbasis, vpivots);
        *c = (icgen_real)1;
        return ICGEN_STATUS_SOLVER_FALLBACK;
    }
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = outer[i] + inner[i];
    }
    icgen_into_input_box(u);
    icgen_to_user_input(u);
    *c = coefficient;
    return ICGEN_STATUS_IN_DOMAIN;
}
