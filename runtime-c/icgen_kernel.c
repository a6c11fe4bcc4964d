/*
 * icgen runtime kernel: evaluation of an explicit piecewise-affine law by binary-tree
 * point location. C99, freestanding: no heap, no stdio, no libm, no recursion, no
 * mutable state; every loop is bounded by a compile-time constant.
 *
 * This file is written once by hand and copied verbatim into every emitted <prefix>.c,
 * after the tables. Everything here is `static`, so several laws link into one program.
 *
 * The including file provides:
 *   icgen_real              float or double
 *   icgen_index             the smallest unsigned integer type holding every index
 *   ICGEN_NX, ICGEN_NU      state and input dimensions
 *   ICGEN_NOUT              rows of every affine law: ICGEN_NU, or ICGEN_NU + 1 when the
 *                           last row is the interpolation coefficient c*(x)
 *   ICGEN_COEFFICIENT_MAX   the coefficient of the outer controller alone (1; 2 for a
 *                           two-level law, whose coefficient is 1 + c_1* on the outer
 *                           level), when ICGEN_NOUT > ICGEN_NU
 *   ICGEN_N_INTERNAL        internal tree nodes (0 when the law has a single piece)
 *   ICGEN_ROOT, ICGEN_DEPTH root code and longest root-to-leaf path
 *   ICGEN_MAX_LEAF_ROWS     the most domain rows one leaf tests (0: none ever)
 *   ICGEN_U_IS_BOX          1: U is the box icgen_u_lower <= u <= icgen_u_upper;
 *                           0: U is {u : icgen_u_a u <= icgen_u_b} (ICGEN_N_U rows,
 *                           icgen_u_b > 0, so the origin is inside U)
 *   ICGEN_OUT_OF_DOMAIN_SAFE 1: a state outside the domain gets icgen_safe_input;
 *                           0: it gets the law of the leaf it reaches, brought into U
 *   icgen_hyperplane_a[][ICGEN_NX], icgen_hyperplane_b[]   the tested hyperplanes
 *   icgen_node_hyperplane[], icgen_node_left[], icgen_node_right[]
 *                           per internal node: the hyperplane and the two child codes.
 *                           A code below ICGEN_N_INTERNAL is an internal node; a code
 *                           c >= ICGEN_N_INTERNAL is leaf c - ICGEN_N_INTERNAL
 *   icgen_leaf_law[]        per leaf: its law
 *   icgen_leaf_rows_begin[], icgen_leaf_rows[]
 *                           per leaf l: the domain rows icgen_leaf_rows[begin[l] ..
 *                           begin[l + 1]) that the leaf's cell (inside the box) reaches
 *                           beyond; every other domain row holds on the whole cell
 *   icgen_law_f[][ICGEN_NOUT][ICGEN_NX], icgen_law_g[][ICGEN_NOUT], icgen_law_x0[][ICGEN_NX]
 *                           out = g + F (x - x0): each law is written around a point x0
 *                           of its regions, so g is a value the law takes there (of the
 *                           size of u) and the float evaluation does not cancel
 *   icgen_box_lower[ICGEN_NX], icgen_box_upper[ICGEN_NX]   the domain's bounding box
 *   icgen_domain_a[][ICGEN_NX], icgen_domain_b[]   the domain rows (when
 *                           ICGEN_MAX_LEAF_ROWS > 0)
 *                           (the box and domain_b include the domain check's slack, so a
 *                           state is in the domain when it satisfies them as they are)
 *   icgen_safe_input[ICGEN_NU]
 *
 * Tie rule (identical in the generator and the Rust kernel): a node with hyperplane
 * (a, b) sends x left when a.x <= b, right otherwise.
 */

/* The NaN and infinity test below (and the status 2 it gives) is what -ffast-math, or
 * its part -ffinite-math-only, allows the compiler to fold away: a NaN state would then
 * get status 1 and an arbitrary input. Refuse such a build rather than run it. (MSVC's
 * /fp:fast defines no macro; do not use it either.) */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "icgen: this law detects NaN and infinite states, which -ffast-math and -ffinite-math-only assume away; compile this file without them (e.g. add -fno-fast-math for it)"
#endif

#define ICGEN_STATUS_IN_DOMAIN 0
#define ICGEN_STATUS_OUT_OF_DOMAIN 1
#define ICGEN_STATUS_NOT_FINITE 2

/* v - v is 0 for every finite v and NaN for NaN and both infinities (a build with
 * -ffast-math, which may fold it away, stops at the #error above). */
static int icgen_is_finite(icgen_real v)
{
    return (v - v) == (icgen_real)0;
}

static icgen_real icgen_dot(const icgen_real a[ICGEN_NX], const icgen_real x[ICGEN_NX])
{
    icgen_real s = (icgen_real)0;
    unsigned j;
    for (j = 0u; j < ICGEN_NX; ++j) {
        s += a[j] * x[j];
    }
    return s;
}

/* The output for a non-finite state (and, with ICGEN_OUT_OF_DOMAIN_SAFE, for a state
 * outside the domain): the safe input, and the coefficient of the outer controller
 * alone. */
static void icgen_safe_output(icgen_real out[ICGEN_NOUT])
{
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        out[i] = icgen_safe_input[i];
    }
#if ICGEN_NOUT > ICGEN_NU
    out[ICGEN_NU] = ICGEN_COEFFICIENT_MAX;
#endif
}

/* Brings u into U. Inside the domain the law already lies in U (the certificate proves
 * it up to rounding), so this is a last safety net there; outside the domain it is the
 * documented fallback. A box is clamped per channel; a polytope is scaled radially
 * towards the origin, which lies inside U. */
static void icgen_into_input_set(icgen_real u[ICGEN_NOUT])
{
    unsigned i;
#if ICGEN_U_IS_BOX
    for (i = 0u; i < ICGEN_NU; ++i) {
        if (u[i] < icgen_u_lower[i]) {
            u[i] = icgen_u_lower[i];
        } else if (u[i] > icgen_u_upper[i]) {
            u[i] = icgen_u_upper[i];
        }
    }
#else
    icgen_real scale = (icgen_real)1;
    unsigned r;
    for (r = 0u; r < ICGEN_N_U; ++r) {
        icgen_real s = (icgen_real)0;
        for (i = 0u; i < ICGEN_NU; ++i) {
            s += icgen_u_a[r][i] * u[i];
        }
        if (s > icgen_u_b[r]) {
            const icgen_real q = icgen_u_b[r] / s;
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
#endif
}

/* Evaluates the law at x into out[ICGEN_NOUT]; returns an ICGEN_STATUS_* code.
 * Domain membership is decided in two parts: the bounding box before the walk, and
 * after it only the domain rows the reached leaf's cell extends beyond (the others hold
 * on the whole cell, which x lies in). */
static int icgen_evaluate(const icgen_real x[ICGEN_NX], icgen_real out[ICGEN_NOUT])
{
    unsigned i;
    unsigned node;
    unsigned leaf;
    unsigned law;
    int inside = 1;
    icgen_real dx[ICGEN_NX];

    for (i = 0u; i < ICGEN_NX; ++i) {
        if (!icgen_is_finite(x[i])) {
            icgen_safe_output(out);
            return ICGEN_STATUS_NOT_FINITE;
        }
    }
    for (i = 0u; i < ICGEN_NX; ++i) {
        if (x[i] < icgen_box_lower[i] || x[i] > icgen_box_upper[i]) {
            inside = 0;
            break;
        }
    }

    node = ICGEN_ROOT;
#if ICGEN_N_INTERNAL > 0
    {
        unsigned step;
        for (step = 0u; step < ICGEN_DEPTH && node < ICGEN_N_INTERNAL; ++step) {
            const unsigned h = icgen_node_hyperplane[node];
            node = icgen_dot(icgen_hyperplane_a[h], x) <= icgen_hyperplane_b[h]
                       ? (unsigned)icgen_node_left[node]
                       : (unsigned)icgen_node_right[node];
        }
        if (node < ICGEN_N_INTERNAL) {
            /* Unreachable: every path ends at a leaf within ICGEN_DEPTH tests. Kept so
             * that corrupted tables cannot make the kernel read out of bounds. */
            icgen_safe_output(out);
            return ICGEN_STATUS_OUT_OF_DOMAIN;
        }
    }
#endif
    leaf = node - ICGEN_N_INTERNAL;

#if ICGEN_MAX_LEAF_ROWS > 0
    if (inside) {
        const unsigned begin = icgen_leaf_rows_begin[leaf];
        const unsigned end = icgen_leaf_rows_begin[leaf + 1u];
        unsigned k;
        for (k = 0u; k < ICGEN_MAX_LEAF_ROWS && begin + k < end; ++k) {
            const unsigned r = icgen_leaf_rows[begin + k];
            if (icgen_dot(icgen_domain_a[r], x) > icgen_domain_b[r]) {
                inside = 0;
                break;
            }
        }
    }
#endif
#if ICGEN_OUT_OF_DOMAIN_SAFE
    if (!inside) {
        icgen_safe_output(out);
        return ICGEN_STATUS_OUT_OF_DOMAIN;
    }
#endif

    law = icgen_leaf_law[leaf];
    for (i = 0u; i < ICGEN_NX; ++i) {
        dx[i] = x[i] - icgen_law_x0[law][i];
    }
    for (i = 0u; i < ICGEN_NOUT; ++i) {
        out[i] = icgen_law_g[law][i] + icgen_dot(icgen_law_f[law][i], dx);
    }
    for (i = 0u; i < ICGEN_NOUT; ++i) {
        if (!icgen_is_finite(out[i])) {
            /* A finite state so far outside the domain that the affine law overflows:
             * the safe input, so that every output of every status is finite. */
            icgen_safe_output(out);
            return ICGEN_STATUS_OUT_OF_DOMAIN;
        }
    }
    icgen_into_input_set(out);
#if ICGEN_NOUT > ICGEN_NU
    /* The coefficient lies in [0, ICGEN_COEFFICIENT_MAX] on the domain (up to rounding);
     * outside it the outer controller is in charge. */
    if (!inside || out[ICGEN_NU] > ICGEN_COEFFICIENT_MAX) {
        out[ICGEN_NU] = ICGEN_COEFFICIENT_MAX;
    } else if (out[ICGEN_NU] < (icgen_real)0) {
        out[ICGEN_NU] = (icgen_real)0;
    }
#endif
    return inside ? ICGEN_STATUS_IN_DOMAIN : ICGEN_STATUS_OUT_OF_DOMAIN;
}

/* The entry points' common body: evaluates the law at x, writes the inputs to u and,
 * when the law has a coefficient row and c is not null, c* to *c. */
static int icgen_eval_into(const icgen_real x[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_real *c)
{
    icgen_real out[ICGEN_NOUT];
    unsigned i;
    const int status = icgen_evaluate(x, out);
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = out[i];
    }
#if ICGEN_NOUT > ICGEN_NU
    if (c != 0) {
        *c = out[ICGEN_NU];
    }
#else
    (void)c;
#endif
    return status;
}
