(*
{%- for line in banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 *)
FUNCTION_BLOCK {{ m.prefix }}
(*
 * Interface. Call the instance once per sample{% if m.output_feedback.is_some() %} with the newest measured output:
 * ctrl(y := measured); then read ctrl.u and ctrl.status. The instance keeps only the
 * history of outputs and inputs between calls (the work variables are rewritten by every
 * call), so use one instance per control loop.
{%- else %}: ctrl(x := state); then read ctrl.u and
 * ctrl.status. Nothing is kept between calls (the work variables are rewritten by every
 * call), so the result depends on x only.
{%- endif %}
{%- if let Some(of) = m.output_feedback %}
 * The history: y(k-1) .. y(k-{{ of.past }}), u(k-1) .. u(k-{{ of.past }}).
 *   y           the measured output y(k) (NY entries)
 *   reset       TRUE: first set the history to y_init, u_init (row i: y(k-1-i),
 *               u(k-1-i)), as after {{ of.past }} samples with those values
 *   use_applied TRUE: first record u_applied as u(k-1) instead of the input this
 *               instance returned (the actuator applied something else)
{%- else %}
 *   x           the state (NX entries){% if m.operating_point.is_some() %}: as x_abs, the absolute state; the law
 *               evaluates x = x_abs - x_eq and u is absolute ([operating_point]){% endif %}
{%- endif %}
 *   u           the input to apply (NU entries), written on every call
 *   status      0 in the hull, 1 proved outside it, 2 a NaN or infinite state, 3 the
 *               solver did not finish and x lies in some E(P_j) (controller j alone),
 *               4 the solver did not finish and x lies in no E(P_j) (as outside the
 *               hull); see the banner
 *   lambda      lambda_1 .. lambda_s of the decomposition used (controller j alone:
 *               lambda_j = 1; all 0 for the safe input)
 *   steps       the Newton steps of this call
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
END_VAR
VAR_OUTPUT
    u : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }};
    status : INT;
    lambda : ARRAY[0..{{ m.n_controllers|last }}] OF {{ m.real|real_type }};
    steps : DINT;
END_VAR
VAR CONSTANT
    STATUS_IN_DOMAIN : INT := 0;
    STATUS_OUT_OF_DOMAIN : INT := 1;
    STATUS_NOT_FINITE : INT := 2;
    STATUS_SOLVER_FALLBACK : INT := 3;
    STATUS_SOLVER_FALLBACK_INPUT_ONLY : INT := 4;
    (* Outcomes of one decomposition. *)
    EL_SOLVED : DINT := 0;
    EL_INFEASIBLE : DINT := 1;
    EL_FAILED : DINT := 2;
    NX : DINT := {{ m.nx }};
    NU : DINT := {{ m.nu }};
    N_U_ROWS : DINT := {{ m.u_rows.len() }};
    (* The dual variables y = (d, mu). *)
    N1 : DINT := {{ n1 }};
    N_CONTROLLERS : DINT := {{ m.n_controllers }};
    (* The banner's work bound is for this cap. *)
    MAX_STEPS : DINT := {{ m.max_steps }};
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
    MAX_HALVINGS : DINT := {{ m.max_halvings }};
    TAU_START : {{ m.real|real_type }} := {{ m.tau_start|real(m.real) }};
    GROWTH : {{ m.real|real_type }} := {{ m.growth|real(m.real) }};
    TAU_MAX : {{ m.real|real_type }} := {{ m.tau_max|real(m.real) }};
    CENTRED : {{ m.real|real_type }} := {{ m.centred|real(m.real) }};
    FINAL_CENTRED : {{ m.real|real_type }} := {{ m.final_centred|real(m.real) }};
    INFEASIBLE_MARGIN : {{ m.real|real_type }} := {{ m.infeasible_margin|real(m.real) }};
    (* Two ellipsoids: the scalar method on lambda_2 (MAX_STEPS counts its Newton steps). *)
    EL_PAIR : BOOL := {% if m.pair %}TRUE{% else %}FALSE{% endif %};
    SECULAR_MAX_STEPS : DINT := {{ m.secular_max_steps }};
    SECULAR_TOL : {{ m.real|real_type }} := {{ m.secular_tol|real(m.real) }};
    CONVERGED : {{ m.real|real_type }} := {{ m.converged|real(m.real) }};
    PAD : {{ m.real|real_type }} := {{ m.pad|real(m.real) }};
    PAD_GROWTH : {{ m.real|real_type }} := {{ m.pad_growth|real(m.real) }};
    PAD_MAX : {{ m.real|real_type }} := {{ m.pad_max|real(m.real) }};
    PAIR_MARGIN : {{ m.real|real_type }} := {{ m.pair_margin|real(m.real) }};
    (* Exact powers of two for the square root: 2^64, 2^-64, 2^32, 2^-32. *)
    TWO_64 : {{ m.real|real_type }} := 18446744073709551616.0;
    TWO_M64 : {{ m.real|real_type }} := 5.421010862427522E-20;
    TWO_32 : {{ m.real|real_type }} := 4294967296.0;
    TWO_M32 : {{ m.real|real_type }} := 2.3283064365386963E-10;
    OUT_OF_DOMAIN_SAFE : BOOL := {{ m.out_of_domain_safe()|boolean }};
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
    (* The work variables (nothing in them is read before this call writes it). *)
    i : DINT;
    j : DINT;
    k : DINT;
    a : DINT;
    b : DINT;
    ctl : DINT;
    sk : DINT;
    newton : DINT;
    run_result : DINT;
    pass : DINT;
    alone_j : DINT;
    s : {{ m.real|real_type }};
    v : {{ m.real|real_type }};
    sv : {{ m.real|real_type }};
    sc : {{ m.real|real_type }};
    sy : {{ m.real|real_type }};
    sq : {{ m.real|real_type }};
    gv : {{ m.real|real_type }};
    c : {{ m.real|real_type }};
    head : {{ m.real|real_type }};
    q : {{ m.real|real_type }};
    tau : {{ m.real|real_type }};
    w : {{ m.real|real_type }};
    ww : {{ m.real|real_type }};
    cw : {{ m.real|real_type }};
    factor : {{ m.real|real_type }};
    denom : {{ m.real|real_type }};
    coeff : {{ m.real|real_type }};
    dotv : {{ m.real|real_type }};
    decrement : {{ m.real|real_type }};
    alpha : {{ m.real|real_type }};
    outer : {{ m.real|real_type }};
    kr : {{ m.real|real_type }};
    lo : {{ m.real|real_type }};
    hi : {{ m.real|real_type }};
    lam : {{ m.real|real_type }};
    pad_now : {{ m.real|real_type }};
    wt : {{ m.real|real_type }};
    trial : {{ m.real|real_type }};
    delta : {{ m.real|real_type }};
    fv : {{ m.real|real_type }};
    hv : {{ m.real|real_type }};
    mu_lambda : {{ m.real|real_type }};
    slope : {{ m.real|real_type }};
    tl : {{ m.real|real_type }};
    tr : {{ m.real|real_type }};
    tmin : {{ m.real|real_type }};
    mu : {{ m.real|real_type }};
    nv : {{ m.real|real_type }};
    s3 : {{ m.real|real_type }};
    sg : {{ m.real|real_type }};
    dd : {{ m.real|real_type }};
    dmu : {{ m.real|real_type }};
    scale : {{ m.real|real_type }};
    res : {{ m.real|real_type }};
    norm_b : {{ m.real|real_type }};
    norm_sb : {{ m.real|real_type }};
    sigma_max2 : {{ m.real|real_type }};
    not_finite : BOOL;
    do_barrier : BOOL;
    do_alone : BOOL;
    do_input : BOOL;
    do_outside : BOOL;
    feasible : BOOL;
    positive : BOOL;
    moved : BOOL;
    at_centre : BOOL;
    finished : BOOL;
    found : BOOL;
    try_accept : BOOL;
    xs : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    yd : ARRAY[0..{{ m.nx }}] OF {{ m.real|real_type }};
    cand : ARRAY[0..{{ m.nx }}] OF {{ m.real|real_type }};
    g : ARRAY[0..{{ m.nx }}] OF {{ m.real|real_type }};
    dy : ARRAY[0..{{ m.nx }}] OF {{ m.real|real_type }};
    gi : ARRAY[0..{{ m.nx }}] OF {{ m.real|real_type }};
    h : ARRAY[0..{{ m.nx }}, 0..{{ m.nx }}] OF {{ m.real|real_type }};
    r : ARRAY[0..{{ m.n_controllers|last }}, 0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    (* The slacks P_i d, c_i - mu, q_i at y and at the trial point. *)
    at_v : ARRAY[0..{{ m.n_controllers|last }}, 0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    at_head : ARRAY[0..{{ m.n_controllers|last }}] OF {{ m.real|real_type }};
    at_q : ARRAY[0..{{ m.n_controllers|last }}] OF {{ m.real|real_type }};
    nt_v : ARRAY[0..{{ m.n_controllers|last }}, 0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    nt_head : ARRAY[0..{{ m.n_controllers|last }}] OF {{ m.real|real_type }};
    nt_q : ARRAY[0..{{ m.n_controllers|last }}] OF {{ m.real|real_type }};
    (* The scalar method's b = T x~, Sigma b and v. *)
    bv : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    sb : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    vv : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
{%- if let Some(of) = m.output_feedback %}
    x : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    history : ARRAY[0..{{ of.nz|last }}] OF {{ m.real|real_type }};
END_VAR
VAR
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
