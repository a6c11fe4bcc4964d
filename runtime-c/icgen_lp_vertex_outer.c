/*
 * icgen runtime LP kernel: vertex control (icgen_lp_vertex.c) as the outer controller of
 * the interpolating law of icgen_lp.c; inserted after both, it defines the two functions
 * icgen_lp.c declares.
 */

static int icgen_outer_input(const icgen_real xs[ICGEN_NX], icgen_real u[ICGEN_NU], icgen_vindex *vbasis,
                             unsigned *vpivots)
{
    return icgen_vx_control(xs, u, vbasis, vpivots);
}

/* Vertex control is positively homogeneous: its input for r' in c C_N is its value at
 * r' (sum beta = gauge(r') <= c). */
static int icgen_outer_part(const icgen_real z[ICGEN_LP_NZ], icgen_real coefficient, icgen_real u[ICGEN_NU],
                            icgen_vindex *vbasis, unsigned *vpivots)
{
    (void)coefficient;
    return icgen_vx_control(z, u, vbasis, vpivots);
}
