(*
{%- for line in banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 *)
FUNCTION_BLOCK {{ m.prefix }}
(*
 * Interface. Call the instance once per sample{% if m.output_feedback.is_some() %} with the newest measured output:
 * ctrl(y := measured){% else %}: ctrl(x := state){% endif %}; then read ctrl.u, ctrl.c and ctrl.status. The
 * instance keeps its workspace, the last optimal basis of vertex control's LP (3.46),
 * between calls: the warm start of the next call, so use one instance per control loop.
{%- if let Some(of) = m.output_feedback %}
 * It also keeps the history (y(k-1) .. y(k-{{ of.past }}), u(k-1) .. u(k-{{ of.past }})).
 *   y           the measured output y(k) (NY entries)
 *   reset       TRUE: first set the history to y_init, u_init (row i: y(k-1-i),
 *               u(k-1-i)), as after {{ of.past }} samples with those values
 *   use_applied TRUE: first record u_applied as u(k-1) instead of the input this
 *               instance returned (the actuator applied something else)
{%- else %}
 *   x           the state (NX entries){% if m.operating_point.is_some() %}: as x_abs, the absolute state; the law
 *               evaluates x = x_abs - x_eq and u is absolute ([operating_point]){% endif %}
{%- endif %}
 *   cold_start  TRUE: first reset the workspace to the cold basis (as
 *               {{ m.prefix }}_workspace_init does in C); it starts there
 *   u           the input to apply (NU entries), written on every call
 *   c           the gauge of x in C_N, sum beta* of (3.46) (0 at the origin, at most 1
 *               in the domain; 1 for statuses 1, 2 and 3)
 *   status      0 in the domain, 1 outside it, 2 a NaN or infinite state, 3 the solver
 *               did not finish (the safe input; see the banner)
 *   pivots      the simplex pivots of this call
 *)
VAR_INPUT
{%- if let Some(of) = m.output_feedback %}
    y : ARRAY[0..{{ of.ny|last }}] OF {{ m.real|real_type }};
    reset : BOOL;
    y_init : ARRAY[0..{{ past_rows|last }}, 0..{{ of.ny|last }}] OF {{ m.real|real_type }};
    u_init : ARRAY[0..{{ past_rows|last }}, 0..{{ m.nu|last }}] OF {{ m.real|real_type }};
    use_applied : BOOL;
    u_applied : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }};
{%- else %}
{%- include "st/operating_point_input.st" %}
{%- endif %}
    cold_start : BOOL;
END_VAR
VAR_OUTPUT
    u : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }};
    c : {{ m.real|real_type }};
    status : INT;
    pivots : DINT;
END_VAR
VAR CONSTANT
    STATUS_IN_DOMAIN : INT := 0;
    STATUS_OUT_OF_DOMAIN : INT := 1;
    STATUS_NOT_FINITE : INT := 2;
    STATUS_SOLVER_FALLBACK : INT := 3;
    NX : DINT := {{ m.nx }};
    NU : DINT := {{ m.nu }};
    N_DOMAIN : DINT := {{ m.n_domain }};
    N_U_ROWS : DINT := {{ m.u_rows.len() }};
    (* How far u~ may leave a row of a polytopic U (normalised). *)
    U_TOL : {{ m.real|real_type }} := {{ m.tol_input|real(m.real) }};
    OUT_OF_DOMAIN_SAFE : BOOL := {{ m.out_of_domain_safe()|boolean }};
{%- if let Some(v) = m.vertex_outer %}
    (* Vertex control's LP (3.46). *)
    VX_OPTIMAL : DINT := 0;
    VX_BAD_START : DINT := 1;
    VX_FAILED : DINT := 2;
    VX_N : DINT := {{ v.n_vertices }};
    (* The banner's work bound is for this cap. *)
    VX_ITERATION_CAP : DINT := {{ v.iteration_cap }};
    VX_DEGENERATE_RUN : DINT := {{ v.degenerate_run }};
    VX_TOL_PRIMAL : {{ m.real|real_type }} := {{ v.tol_primal|real(m.real) }};
    VX_TOL_DUAL : {{ m.real|real_type }} := {{ v.tol_dual|real(m.real) }};
    VX_TOL_PIVOT : {{ m.real|real_type }} := {{ v.tol_pivot|real(m.real) }};
    VX_TOL_SINGULAR : {{ m.real|real_type }} := {{ v.tol_singular|real(m.real) }};
{%- endif %}
{%- if let Some(of) = m.output_feedback %}
    NY : DINT := {{ of.ny }};
    PAST : DINT := {{ of.past }};
    HISTORY_LEN : DINT := {{ of.nz }};
    (* Output feedback ({{ of.kind }} realisation): x = T z. *)
    of_t : ARRAY[0..{{ m.nx|last }}, 0..{{ of.nz|last }}] OF {{ m.real|real_type }} := [
{%- for row in of.t %}
        {{ row|reals(m.real) }}{% if !loop.last %},{% endif %}
{%- endfor %}
    ];
{%- endif %}
{%- for t in tables %}
    (* {{ t.doc }} *)
{%- match t.values %}
{%- when Values::Real(rows) %}
    {{ t.name }} : ARRAY[{{ t.dims|bounds }}] OF {{ m.real|real_type }} := [
{%- for row in rows %}
        {{ row|reals(m.real) }}{% if !loop.last %},{% endif %}
{%- endfor %}
    ];
{%- when Values::Index(bytes, rows) %}
    {{ t.name }} : ARRAY[{{ t.dims|bounds }}] OF {{ bytes|index_type }} := [
{%- for row in rows %}
        {{ row|indices }}{% if !loop.last %},{% endif %}
{%- endfor %}
    ];
{%- endmatch %}
{%- endfor %}
END_VAR
VAR
{%- if let Some(v) = m.vertex_outer %}
    (* The workspace, kept between calls: the warm-start basis (rows of vx_v). *)
    vertex_basis : ARRAY[0..{{ m.nx|last }}] OF DINT := [{{ v.cold_basis|indices }}];
{%- endif %}
    vertex_pivots : DINT;
    i : DINT;
    j : DINT;
    k : DINT;
    p : DINT;
    swap : DINT;
    s : {{ m.real|real_type }};
    v : {{ m.real|real_type }};
    t : {{ m.real|real_type }};
    best : {{ m.real|real_type }};
    l : {{ m.real|real_type }};
    worst : {{ m.real|real_type }};
    coefficient : {{ m.real|real_type }};
    not_finite : BOOL;
    in_dom : BOOL;
    bad : BOOL;
    singular : BOOL;
    better : BOOL;
    xs : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    pass : DINT;
    run_outer : BOOL;
    outer_warm : BOOL;
    outer_ok : BOOL;
    ro : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    uo : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }};
    vattempt : DINT;
    vit : DINT;
    vmade : DINT;
    vdegenerate : DINT;
    vleave : DINT;
    venter : DINT;
    vresult : DINT;
    best_t : {{ m.real|real_type }};
    best_a : {{ m.real|real_type }};
    va : {{ m.real|real_type }};
    slack : {{ m.real|real_type }};
    beta : {{ m.real|real_type }};
    vbland : BOOL;
    vfinished : BOOL;
    in_basis : BOOL;
    vwork : ARRAY[0..{{ m.nx|last }}] OF DINT;
    vperm : ARRAY[0..{{ m.nx|last }}] OF DINT;
    vm : ARRAY[0..{{ m.nx|last }}, 0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    vy : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    vlam : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    vd : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    vw : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
{%- if let Some(of) = m.output_feedback %}
    x : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    history : ARRAY[0..{{ of.nz|last }}] OF {{ m.real|real_type }};
    (* The history, kept between calls (row i: y(k-1-i), u(k-1-i)). *)
    y_past : ARRAY[0..{{ past_rows|last }}, 0..{{ of.ny|last }}] OF {{ m.real|real_type }};
    u_past : ARRAY[0..{{ past_rows|last }}, 0..{{ m.nu|last }}] OF {{ m.real|real_type }};
{%- endif %}
{%- include "st/operating_point_prologue.st" %}
{%- if m.output_feedback.is_some() %}
{% include "st/output_feedback_state.st" %}
{%- endif %}
{{ kernel }}
{%- if m.output_feedback.is_some() %}
{% include "st/output_feedback_record.st" %}
{%- endif %}
{%- include "st/operating_point_epilogue.st" %}
END_FUNCTION_BLOCK
