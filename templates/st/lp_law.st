(*
{%- for line in banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 *)
FUNCTION_BLOCK {{ m.prefix }}
(*
 * Interface. Call the instance once per sample{% if m.output_feedback.is_some() %} with the newest measured output:
 * ctrl(y := measured){% else %}: ctrl(x := state){% endif %}; then read ctrl.u, ctrl.c and ctrl.status. The
 * instance keeps its workspace, the last optimal basis of the LP, between calls: the
 * warm start of the next call, so use one instance per control loop.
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
 *   c           the interpolation coefficient c* (1 for statuses 1, 2 and 3)
 *   status      0 in the domain, 1 outside it, 2 a NaN or infinite state, 3 the solver
 *               did not finish (the outer controller alone; see the banner)
 *   pivots      the simplex pivots of this call
{%- if m.vertex_outer.is_some() %}
 *   vertex_pivots  the pivots of the outer controller's LP (vertex control (3.46))
 *               in this call; the instance also keeps that LP's last optimal basis,
 *               reset by cold_start as well
{%- endif %}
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
{%- if m.vertex_outer.is_some() %}
    vertex_pivots : DINT;
{%- endif %}
END_VAR
VAR CONSTANT
    STATUS_IN_DOMAIN : INT := 0;
    STATUS_OUT_OF_DOMAIN : INT := 1;
    STATUS_NOT_FINITE : INT := 2;
    STATUS_SOLVER_FALLBACK : INT := 3;
    LP_OPTIMAL : DINT := 0;
    LP_BAD_START : DINT := 1;
    LP_FAILED : DINT := 2;
    NX : DINT := {{ m.nx }};
    NU : DINT := {{ m.nu }};
    NZ : DINT := {{ m.nz }};
    N_ROWS : DINT := {{ m.n_rows }};
    N_PARAM : DINT := {{ m.n_param }};
    N_DOMAIN : DINT := {{ m.n_domain }};
    N_U_ROWS : DINT := {{ m.u_rows.len() }};
    (* The banner's work bound is for this cap. *)
    ITERATION_CAP : DINT := {{ m.iteration_cap }};
    DEGENERATE_RUN : DINT := {{ m.degenerate_run }};
    TOL_PRIMAL : {{ m.real|real_type }} := {{ m.tol_primal|real(m.real) }};
    TOL_DUAL : {{ m.real|real_type }} := {{ m.tol_dual|real(m.real) }};
    TOL_PIVOT : {{ m.real|real_type }} := {{ m.tol_pivot|real(m.real) }};
    TOL_SINGULAR : {{ m.real|real_type }} := {{ m.tol_singular|real(m.real) }};
    C_ZERO : {{ m.real|real_type }} := {{ m.c_zero|real(m.real) }};
    INNER_IN_DOMAIN : BOOL := {% if m.inner_in_domain %}TRUE{% else %}FALSE{% endif %};
    DOMAIN_IMPLIED : BOOL := {% if m.domain_implied %}TRUE{% else %}FALSE{% endif %};
    OUT_OF_DOMAIN_SAFE : BOOL := {{ m.out_of_domain_safe()|boolean }};
{%- if let Some(v) = m.vertex_outer %}
    (* Vertex control's LP (3.46): the outer controller. *)
    VX_OPTIMAL : DINT := 0;
    VX_BAD_START : DINT := 1;
    VX_FAILED : DINT := 2;
    VX_N : DINT := {{ v.n_vertices }};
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
    (* The workspace, kept between calls: the warm-start basis (rows of lp_a). *)
    basis : ARRAY[0..{{ m.nz|last }}] OF DINT := [{{ m.cold_basis|indices }}];
    i : DINT;
    j : DINT;
    k : DINT;
    p : DINT;
    it : DINT;
    attempt : DINT;
    entering : DINT;
    leaving : DINT;
    degenerate : DINT;
    made : DINT;
    failure : DINT;
    run_result : DINT;
    swap : DINT;
    s : {{ m.real|real_type }};
    v : {{ m.real|real_type }};
    t : {{ m.real|real_type }};
    t_max : {{ m.real|real_type }};
    best : {{ m.real|real_type }};
    l : {{ m.real|real_type }};
    worst : {{ m.real|real_type }};
    coefficient : {{ m.real|real_type }};
    outer : {{ m.real|real_type }};
    lo : {{ m.real|real_type }};
    hi : {{ m.real|real_type }};
    in_box : BOOL;
    in_omega_max : BOOL;
    outside : BOOL;
    in_dom : BOOL;
    bad : BOOL;
    finished : BOOL;
    singular : BOOL;
    bland : BOOL;
    better : BOOL;
    not_finite : BOOL;
    xs : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    bp : ARRAY[0..{{ m.n_param|last }}] OF {{ m.real|real_type }};
    z : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    cost : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    mult : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    d : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    rhs : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    tv : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    work : ARRAY[0..{{ m.nz|last }}] OF DINT;
    perm : ARRAY[0..{{ m.nz|last }}] OF DINT;
    m : ARRAY[0..{{ m.nz|last }}, 0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    pass : DINT;
    lp_solved : BOOL;
    run_outer : BOOL;
    outer_part : BOOL;
    outer_warm : BOOL;
    outer_ok : BOOL;
    alone_done : BOOL;
    boxed : BOOL;
    ro : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    uo : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }};
    run_inner : BOOL;
    inner_ok : BOOL;
    ri : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    ui : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }};
{%- if let Some(v) = m.vertex_outer %}
    (* Vertex control's workspace, kept between calls: its warm-start basis (rows of
       vx_v). *)
    vertex_basis : ARRAY[0..{{ m.nx|last }}] OF DINT := [{{ v.cold_basis|indices }}];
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
{%- endif %}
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
