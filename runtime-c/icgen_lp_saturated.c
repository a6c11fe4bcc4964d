/*
 * icgen runtime LP kernel, the outer controller: sat(K_s x) over its invariant set
 * Omega_s (Proc. 2.4). Inserted after icgen_lp.c, whose header explains the law; it
 * defines the two functions icgen_lp.c declares. Reads
 *   icgen_gain_ks[ICGEN_NU][ICGEN_NX]   the outer gain K_s (normalised)
 *   icgen_u_lower, icgen_u_upper        the box U, the saturation bounds
 * Closed form: it cannot fail.
 */

static int icgen_outer_input(const icgen_real xs[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_vindex *vbasis,
                             unsigned *vpivots)
{
    unsigned i;
    (void)vbasis;
    (void)vpivots;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = icgen_dot_nx(icgen_gain_ks[i], xs);
    }
    return 1;
}

/* c sat(K_s r' / c) as clamp(K_s r', c u_lower, c u_upper). */
static int icgen_outer_part(const icgen_real z[ICGEN_LP_NZ], icgen_real coefficient, icgen_real u[ICGEN_NU],
                            icgen_vindex *vbasis, unsigned *vpivots)
{
    unsigned i;
    (void)vbasis;
    (void)vpivots;
    for (i = 0u; i < ICGEN_NU; ++i) {
        const icgen_real lo = coefficient * icgen_u_lower[i];
        const icgen_real hi = coefficient * icgen_u_upper[i];
        icgen_real v = icgen_dot_nx(icgen_gain_ks[i], z);
        if (v < lo) {
            v = lo;
        } else if (v > hi) {
            v = hi;
        }
        u[i] = v;
    }
    return 1;
}
