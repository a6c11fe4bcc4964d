typedef {{ m.prefix }}_real icgen_real;
typedef {{ m.index_bytes|index_type }} icgen_index;
{%- if let Some(v) = m.vertex_outer %}
typedef {{ v.index_bytes|index_type }} icgen_vindex;
{%- else %}
typedef uint8_t icgen_vindex; /* unused: the outer controller is a saturated gain */
{%- endif %}

#define ICGEN_NX {{ m.nx }}u
#define ICGEN_NU {{ m.nu }}u
#define ICGEN_LP_NZ {{ m.nz }}u
#define ICGEN_LP_N_ROWS {{ m.n_rows }}u
#define ICGEN_LP_N_PARAM {{ m.n_param }}u
#define ICGEN_LP_N_DOMAIN {{ m.n_domain }}u
/* The banner's work bound is for this cap; a build may set a lower one (icgen's tests
 * do, to exercise the fallback). */
#ifndef ICGEN_LP_ITERATION_CAP
#define ICGEN_LP_ITERATION_CAP {{ m.iteration_cap }}u
#endif
#define ICGEN_LP_DEGENERATE_RUN {{ m.degenerate_run }}u
#define ICGEN_LP_TOL_PRIMAL ((icgen_real){{ m.tol_primal|real(m.real) }})
#define ICGEN_LP_TOL_DUAL ((icgen_real){{ m.tol_dual|real(m.real) }})
#define ICGEN_LP_TOL_PIVOT ((icgen_real){{ m.tol_pivot|real(m.real) }})
#define ICGEN_LP_TOL_SINGULAR ((icgen_real){{ m.tol_singular|real(m.real) }})
#define ICGEN_LP_C_ZERO ((icgen_real){{ m.c_zero|real(m.real) }})
#define ICGEN_LP_INNER_IN_DOMAIN {% if m.inner_in_domain %}1{% else %}0{% endif %}
#define ICGEN_LP_DOMAIN_IMPLIED {% if m.domain_implied %}1{% else %}0{% endif %}
#define ICGEN_OUT_OF_DOMAIN_SAFE {% if m.out_of_domain_safe() %}1{% else %}0{% endif %}

/* LP rows a.z <= b0 + e.x~, z = (r', c), unit norm: Omega_max (the first
 * ICGEN_LP_N_PARAM, with e), the outer set (the next ICGEN_LP_N_DOMAIN), c <= 1, -c <= 0. */
static const icgen_real icgen_lp_a[ICGEN_LP_N_ROWS][ICGEN_LP_NZ] = {
{%- for row in m.lp_a %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
static const icgen_real icgen_lp_b0[ICGEN_LP_N_ROWS] = { {{ m.lp_b0|reals(m.real) }} };
static const icgen_real icgen_lp_e[ICGEN_LP_N_PARAM][ICGEN_NX] = {
{%- for row in m.lp_e %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
/* Per outer row: the domain check's slack at z = (x~, 1). */
static const icgen_real icgen_lp_domain_slack[ICGEN_LP_N_DOMAIN] = { {{ m.domain_slack|reals(m.real) }} };
/* The cold basis: optimal at a domain state, checked dual feasible. */
static const icgen_index icgen_lp_cold_basis[ICGEN_LP_NZ] = { {{ m.cold_basis|indices }} };

/* The domain's bounding box (normalised, with the slack). */
static const icgen_real icgen_box_lower[ICGEN_NX] = { {{ m.box_lower|reals(m.real) }} };
static const icgen_real icgen_box_upper[ICGEN_NX] = { {{ m.box_upper|reals(m.real) }} };

/* Units: x~ = x * x_unit_inv, u = u~ * u_unit (powers of two). */
static const icgen_real icgen_x_unit_inv[ICGEN_NX] = { {{ m.x_unit_inv|reals(m.real) }} };
static const icgen_real icgen_u_unit[ICGEN_NU] = { {{ m.u_unit|reals(m.real) }} };

{%- if let Some(v) = m.vertex_outer %}
{%- if !m.gain_k.is_empty() %}
/* Gains (normalised): inner K. */
static const icgen_real icgen_gain_k[ICGEN_NU][ICGEN_NX] = {
{%- for row in m.gain_k %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
{%- endif %}

/* Vertex control's LP (3.46) (icgen_lp_vertex.c): the vertices of C_N and their control
 * values (normalised), the cold basis (a facet), the rules. */
#define ICGEN_VX_N {{ v.n_vertices }}u
#ifndef ICGEN_VX_ITERATION_CAP
#define ICGEN_VX_ITERATION_CAP {{ v.iteration_cap }}u
#endif
#define ICGEN_VX_DEGENERATE_RUN {{ v.degenerate_run }}u
#define ICGEN_VX_TOL_PRIMAL ((icgen_real){{ v.tol_primal|real(m.real) }})
#define ICGEN_VX_TOL_DUAL ((icgen_real){{ v.tol_dual|real(m.real) }})
#define ICGEN_VX_TOL_PIVOT ((icgen_real){{ v.tol_pivot|real(m.real) }})
#define ICGEN_VX_TOL_SINGULAR ((icgen_real){{ v.tol_singular|real(m.real) }})
static const icgen_real icgen_vx_v[ICGEN_VX_N][ICGEN_NX] = {
{%- for row in v.vertices %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
static const icgen_real icgen_vx_u[ICGEN_VX_N][ICGEN_NU] = {
{%- for row in v.values %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
static const icgen_vindex icgen_vx_cold_basis[ICGEN_NX] = { {{ v.cold_basis|indices }} };
{%- else %}
/* Gains (normalised): inner K, outer K_s; the box U, also the saturation bounds. */
static const icgen_real icgen_gain_k[ICGEN_NU][ICGEN_NX] = {
{%- for row in m.gain_k %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
static const icgen_real icgen_gain_ks[ICGEN_NU][ICGEN_NX] = {
{%- for row in m.gain_ks %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
{%- endif %}
static const icgen_real icgen_u_lower[ICGEN_NU] = { {{ m.u_lower|reals(m.real) }} };
static const icgen_real icgen_u_upper[ICGEN_NU] = { {{ m.u_upper|reals(m.real) }} };
#define ICGEN_N_U_ROWS {{ m.u_rows.len() }}u
{%- if !m.u_rows.is_empty() %}
/* The rows of the polytope U (normalised, unit norm): the safety net scales the input
 * radially into U after the clamp into its bounding box (icgen_u_lower, icgen_u_upper). */
static const icgen_real icgen_u_rows[ICGEN_N_U_ROWS][ICGEN_NU] = {
{%- for row in m.u_rows %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};
static const icgen_real icgen_u_rhs[ICGEN_N_U_ROWS] = { {{ m.u_rhs|reals(m.real) }} };
{%- endif %}
static const icgen_real icgen_safe_input[ICGEN_NU] = { {{ m.safe_input|reals(m.real) }} };
