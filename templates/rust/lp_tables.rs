/// LP variables `z = (r', c)`, NX + 1: the size of a basis.
pub const NZ: usize = {{ m.nz }};
/// LP rows.
pub const N_ROWS: usize = {{ m.n_rows }};
/// Pivots per call at most (then the outer controller alone, `Status::SolverFallback`).
pub const ITERATION_CAP: usize = {{ m.iteration_cap }};

/// Rows of Ω_max (the first; their right-hand side depends on x).
const N_PARAM: usize = {{ m.n_param }};
/// Rows of the outer set, the domain (the next ones).
const N_DOMAIN: usize = {{ m.n_domain }};
const DEGENERATE_RUN: usize = {{ m.degenerate_run }};
const TOL_PRIMAL: Real = {{ m.tol_primal|real(m.real) }};
const TOL_DUAL: Real = {{ m.tol_dual|real(m.real) }};
const TOL_PIVOT: Real = {{ m.tol_pivot|real(m.real) }};
const TOL_SINGULAR: Real = {{ m.tol_singular|real(m.real) }};
const C_ZERO: Real = {{ m.c_zero|real(m.real) }};
/// Ω_max lies in the domain: a state in Ω_max needs no domain test.
const INNER_IN_DOMAIN: bool = {{ m.inner_in_domain }};
/// Every LP point the kernel accepts proves the domain test: the domain rows are tested
/// only after a failed LP.
const DOMAIN_IMPLIED: bool = {{ m.domain_implied }};
/// A state outside the domain gets `SAFE_INPUT` (true) or the outer controller alone.
const OUT_OF_DOMAIN_SAFE: bool = {{ m.out_of_domain_safe() }};

/// LP rows `a·z <= b0 + e·x~`, `z = (r', c)`, unit norm: Ω_max, the outer set, c <= 1,
/// -c <= 0.
#[allow(clippy::approx_constant)]
static LP_A: [[Real; NZ]; N_ROWS] = [
{%- for row in m.lp_a %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];
#[allow(clippy::approx_constant)]
static LP_B0: [Real; N_ROWS] = [{{ m.lp_b0|reals(m.real) }}];
#[allow(clippy::approx_constant)]
static LP_E: [[Real; NX]; N_PARAM] = [
{%- for row in m.lp_e %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];
/// Per outer row: the domain check's slack at `z = (x~, 1)`.
#[allow(clippy::approx_constant)]
static DOMAIN_SLACK: [Real; N_DOMAIN] = [{{ m.domain_slack|reals(m.real) }}];
/// The cold basis: optimal at a domain state, checked dual feasible.
const COLD_BASIS: [Index; NZ] = [{{ m.cold_basis|indices }}];

/// The domain's bounding box (normalised, with the slack).
#[allow(clippy::approx_constant)]
static BOX_LOWER: [Real; NX] = [{{ m.box_lower|reals(m.real) }}];
#[allow(clippy::approx_constant)]
static BOX_UPPER: [Real; NX] = [{{ m.box_upper|reals(m.real) }}];
/// Units: `x~ = x * X_UNIT_INV`, `u = u~ * U_UNIT` (powers of two).
static X_UNIT_INV: [Real; NX] = [{{ m.x_unit_inv|reals(m.real) }}];
static U_UNIT: [Real; NU] = [{{ m.u_unit|reals(m.real) }}];
{%- if !m.gain_k.is_empty() %}
/// The inner gain K{% if m.vertex_outer.is_none() %} and the outer gain K_s{% endif %} (normalised).
#[allow(clippy::approx_constant)]
static GAIN_K: [[Real; NX]; NU] = [
{%- for row in m.gain_k %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];
{%- endif %}
{%- if let Some(v) = m.vertex_outer %}

/// The type of a vertex index of vertex control's LP (3.46) (its workspace basis).
pub type VIndex = {{ v.index_bytes|index_type }};
/// Vertices of C_N.
pub const N_VERTICES: usize = {{ v.n_vertices }};
/// Pivots per solve of vertex control's LP at most.
pub const VX_ITERATION_CAP: usize = {{ v.iteration_cap }};
const VX_DEGENERATE_RUN: usize = {{ v.degenerate_run }};
const VX_TOL_PRIMAL: Real = {{ v.tol_primal|real(m.real) }};
const VX_TOL_DUAL: Real = {{ v.tol_dual|real(m.real) }};
const VX_TOL_PIVOT: Real = {{ v.tol_pivot|real(m.real) }};
const VX_TOL_SINGULAR: Real = {{ v.tol_singular|real(m.real) }};
/// The vertices of C_N and their vertex control values (normalised).
#[allow(clippy::approx_constant)]
static VX_V: [[Real; NX]; N_VERTICES] = [
{%- for row in v.vertices %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];
#[allow(clippy::approx_constant)]
static VX_U: [[Real; NU]; N_VERTICES] = [
{%- for row in v.values %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];
/// The cold basis of vertex control's LP: vertices of one facet of C_N.
const VX_COLD_BASIS: [VIndex; NX] = [{{ v.cold_basis|indices }}];
{%- else %}
#[allow(clippy::approx_constant)]
static GAIN_KS: [[Real; NX]; NU] = [
{%- for row in m.gain_ks %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];
{%- endif %}
/// The box U (normalised), also the saturation bounds (a polytopic U: its bounding box).
#[allow(clippy::approx_constant)]
static U_LOWER: [Real; NU] = [{{ m.u_lower|reals(m.real) }}];
#[allow(clippy::approx_constant)]
static U_UPPER: [Real; NU] = [{{ m.u_upper|reals(m.real) }}];
/// The rows of a polytopic U (normalised, unit norm; none for a box U): the safety net
/// scales the input radially into U after the clamp into its bounding box.
#[allow(clippy::approx_constant)]
static U_ROWS: [[Real; NU]; {{ m.u_rows.len() }}] = [
{%- for row in m.u_rows %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];
#[allow(clippy::approx_constant)]
static U_RHS: [Real; {{ m.u_rows.len() }}] = [{{ m.u_rhs|reals(m.real) }}];
#[allow(clippy::approx_constant)]
static SAFE_INPUT: [Real; NU] = [{{ m.safe_input|reals(m.real) }}];
