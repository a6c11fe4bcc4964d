/*
 * icgen runtime LP kernels, the common part: the status codes, the refusal of fast-math
 * builds, and the scalar helpers of the interpolating LP law (icgen_lp.c) and of the
 * implicit vertex control law (icgen_lp_vertex_law.c), inserted before either. C99,
 * freestanding; everything `static`. The including file provides icgen_real and
 * ICGEN_NX.
 */

/* The NaN and infinity test below (and the status 2 it gives) is what -ffast-math, or
 * its part -ffinite-math-only, allows the compiler to fold away: a NaN state would then
 * get an arbitrary status and input. Refuse such a build rather than run it. (MSVC's
 * /fp:fast defines no macro; do not use it either.) */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "icgen: this law detects NaN and infinite states, which -ffast-math and -ffinite-math-only assume away; compile this file without them (e.g. add -fno-fast-math for it)"
#endif

#define ICGEN_STATUS_IN_DOMAIN 0
#define ICGEN_STATUS_OUT_OF_DOMAIN 1
#define ICGEN_STATUS_NOT_FINITE 2
#define ICGEN_STATUS_SOLVER_FALLBACK 3

/* v - v is 0 for every finite v and NaN for NaN and both infinities. */
static int icgen_is_finite(icgen_real v)
{
    return (v - v) == (icgen_real)0;
}

static icgen_real icgen_abs(icgen_real v)
{
    return v < (icgen_real)0 ? -v : v;
}

/* Dot products, summed from the first term (the Rust kernel and the generator's
 * in-process version sum in the same order, so all three round alike). The first 16
 * terms are written out, each kept or dropped by the preprocessor, so that the compiler
 * needs no loop for them at any optimisation level (the row scans are nearly all of the
 * work); beyond 16 a loop takes the rest. */
static inline icgen_real icgen_dot_nx(const icgen_real a[ICGEN_NX], const icgen_real x[ICGEN_NX])
{
    icgen_real s = (icgen_real)0;
#if ICGEN_NX > 0
    s += a[0] * x[0];
#endif
#if ICGEN_NX > 1
    s += a[1] * x[1];
#endif
#if ICGEN_NX > 2
    s += a[2] * x[2];
#endif
#if ICGEN_NX > 3
    s += a[3] * x[3];
#endif
#if ICGEN_NX > 4
    s += a[4] * x[4];
#endif
#if ICGEN_NX > 5
    s += a[5] * x[5];
#endif
#if ICGEN_NX > 6
    s += a[6] * x[6];
#endif
#if ICGEN_NX > 7
    s += a[7] * x[7];
#endif
#if ICGEN_NX > 8
    s += a[8] * x[8];
#endif
#if ICGEN_NX > 9
    s += a[9] * x[9];
#endif
#if ICGEN_NX > 10
    s += a[10] * x[10];
#endif
#if ICGEN_NX > 11
    s += a[11] * x[11];
#endif
#if ICGEN_NX > 12
    s += a[12] * x[12];
#endif
#if ICGEN_NX > 13
    s += a[13] * x[13];
#endif
#if ICGEN_NX > 14
    s += a[14] * x[14];
#endif
#if ICGEN_NX > 15
    s += a[15] * x[15];
#endif
#if ICGEN_NX > 16
    {
        unsigned j;
        for (j = 16u; j < ICGEN_NX; ++j) {
            s += a[j] * x[j];
        }
    }
#endif
    return s;
}
