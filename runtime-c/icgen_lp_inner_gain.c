/*
 * icgen runtime LP kernel, the inner controller: the gain K of Omega_max. Inserted after
 * the outer controller's file; defines icgen_inner_part, declared in icgen_lp.c. Reads
 *   icgen_gain_k[ICGEN_NU][ICGEN_NX]   the inner gain K (normalised)
 * Linear: it cannot fail.
 */

static int icgen_inner_part(const icgen_real r[ICGEN_NX], icgen_real u[ICGEN_NU])
{
    unsigned i;
    for (i = 0u; i < ICGEN_NU; ++i) {
        u[i] = icgen_dot_nx(icgen_gain_k[i], r);
    }
    return 1;
}
