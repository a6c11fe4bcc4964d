(*
{%- for line in banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 *)
FUNCTION_BLOCK {{ m.prefix }}
(*
 * Interface. Call the instance once per sample{% if m.output_feedback.is_some() %} with the newest measured output:
 * ctrl(y := measured){% else %}: ctrl(x := state){% endif %}; then read ctrl.u and ctrl.status. The instance
 * keeps its workspace between calls: the last optimal working set of the QP (the warm
 * start of the next call){% if m.is_mpc() %} and the previous optimal input sequence shifted by one
 * step (the fallback of status 3){% endif %}, so use one instance per control loop.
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
 *   cold_start  TRUE: first reset the workspace to the cold start (as
 *               {{ m.prefix }}_workspace_init does in C); it starts there
 *   u           the input to apply (NU entries), written on every call
 *   status      0 in the domain, 1 outside it (or the QP infeasible), 2 a NaN or
 *               infinite state, 3 the solver did not finish (a point checked
 *               feasible), 4 the solver did not finish and no such point was at hand
 *               (u in U only); see the banner
 *   iterations  the working-set changes of this call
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
    status : INT;
    iterations : DINT;
END_VAR
VAR CONSTANT
    STATUS_IN_DOMAIN : INT := 0;
    STATUS_OUT_OF_DOMAIN : INT := 1;
    STATUS_NOT_FINITE : INT := 2;
    STATUS_SOLVER_FALLBACK : INT := 3;
    STATUS_SOLVER_FALLBACK_INPUT_ONLY : INT := 4;
    QP_OPTIMAL : DINT := 0;
    QP_INFEASIBLE : DINT := 1;
    QP_FAILED : DINT := 2;
    (* The kernel's events, factor updates and outputs. *)
    PHASE_WARM : DINT := 0;
    PHASE_DUAL : DINT := 1;
    PHASE_SCAN : DINT := 2;
    PHASE_STEP : DINT := 3;
    UPD_NONE : DINT := 0;
    UPD_ADD : DINT := 1;
    UPD_REMOVE : DINT := 2;
    OUT_SAFE : DINT := 0;
    OUT_POINT : DINT := 1;
    OUT_SIMPLE : DINT := 2;
    NX : DINT := {{ m.nx }};
    NU : DINT := {{ m.nu }};
    NZ : DINT := {{ m.nz }};
    N_ROWS : DINT := {{ m.n_rows }};
    N_DOMAIN : DINT := {{ m.n_domain }};
    N_U_ROWS : DINT := {{ m.u_rows.len() }};
    N_CONTROLLERS : DINT := {{ m.n_controllers }};
    (* The banner's work bound is for this cap. *)
    ITERATION_CAP : DINT := {{ m.iteration_cap }};
    TOL_PRIMAL : {{ m.real|real_type }} := {{ m.tol_primal|real(m.real) }};
    ZERO_PIVOT : {{ m.real|real_type }} := {{ m.zero_pivot|real(m.real) }};
    C_ZERO : {{ m.real|real_type }} := {{ m.c_zero|real(m.real) }};
    (* Exact powers of two for the square root: 2^64, 2^-64, 2^32, 2^-32. *)
    TWO_64 : {{ m.real|real_type }} := 18446744073709551616.0;
    TWO_M64 : {{ m.real|real_type }} := 5.421010862427522E-20;
    TWO_32 : {{ m.real|real_type }} := 4294967296.0;
    TWO_M32 : {{ m.real|real_type }} := 2.3283064365386963E-10;
    HAS_LINEAR : BOOL := {% if m.has_linear %}TRUE{% else %}FALSE{% endif %};
    IS_MPC : BOOL := {{ m.is_mpc()|boolean }};
    OUT_OF_DOMAIN_SAFE : BOOL := {{ m.out_of_domain_safe()|boolean }};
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
    (* The workspace, kept between calls: the warm-start working set (rows of qp_a){% if m.is_mpc() %}
       and the shifted sequence of the fallback{% endif %}. *)
    active : ARRAY[0..{{ m.nz|last }}] OF DINT;
    n_active : DINT;
    candidate : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    candidate_valid : BOOL;
    (* The solver's scratch: the factors J and R of the working set, the point, the
       multipliers, this call's linear term and right-hand sides, a flag per row, the
       working set's rows and their count. *)
    jm : ARRAY[0..{{ m.nz|last }}, 0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    rm : ARRAY[0..{{ m.nz|last }}, 0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    z : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    lambda : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    f : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    w : ARRAY[0..{{ m.n_rows|last }}] OF {{ m.real|real_type }};
    in_set : ARRAY[0..{{ m.n_rows|last }}] OF BOOL;
    act : ARRAY[0..{{ m.nz|last }}] OF DINT;
    q : DINT;
    i : DINT;
    j : DINT;
    k : DINT;
    col : DINT;
    ctl : DINT;
    attempt : DINT;
    ev : DINT;
    gi : DINT;
    g : DINT;
    phase : DINT;
    upd : DINT;
    out_mode : DINT;
    wi : DINT;
    kd : DINT;
    scans : DINT;
    changes : DINT;
    made : DINT;
    solve_made : DINT;
    run_result : DINT;
    n_warm : DINT;
    row : DINT;
    p : DINT;
    pos : DINT;
    rm_pos : DINT;
    pending_pos : DINT;
    worst : DINT;
    add_row : DINT;
    r0 : DINT;
    lam_at : DINT;
    s : {{ m.real|real_type }};
    v : {{ m.real|real_type }};
    all_sq : {{ m.real|real_type }};
    free_sq : {{ m.real|real_type }};
    viol : {{ m.real|real_type }};
    d2 : {{ m.real|real_type }};
    t : {{ m.real|real_type }};
    t1 : {{ m.real|real_type }};
    ti : {{ m.real|real_type }};
    li : {{ m.real|real_type }};
    lambda_p : {{ m.real|real_type }};
    add_lambda : {{ m.real|real_type }};
    most : {{ m.real|real_type }};
    best : {{ m.real|real_type }};
    ax : {{ m.real|real_type }};
    ay : {{ m.real|real_type }};
    gm : {{ m.real|real_type }};
    gxs : {{ m.real|real_type }};
    gys : {{ m.real|real_type }};
    gh : {{ m.real|real_type }};
    gc : {{ m.real|real_type }};
    gs : {{ m.real|real_type }};
    gr : {{ m.real|real_type }};
    gx : {{ m.real|real_type }};
    gy : {{ m.real|real_type }};
    tx : {{ m.real|real_type }};
    ty : {{ m.real|real_type }};
    sv : {{ m.real|real_type }};
    sc : {{ m.real|real_type }};
    sy : {{ m.real|real_type }};
    sq : {{ m.real|real_type }};
    r1 : {{ m.real|real_type }};
    lam : {{ m.real|real_type }};
    kr : {{ m.real|real_type }};
    lo : {{ m.real|real_type }};
    hi : {{ m.real|real_type }};
    not_finite : BOOL;
    outside : BOOL;
    spanned : BOOL;
    full : BOOL;
    finished : BOOL;
    do_dir : BOOL;
    do_refresh : BOOL;
    pending : BOOL;
    found : BOOL;
    have : BOOL;
    feasible : BOOL;
    shift : BOOL;
    xs : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    zi : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    d : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    rate : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    yv : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    jtf : ARRAY[0..{{ m.nz|last }}] OF {{ m.real|real_type }};
    tail : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }};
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
