(*
{%- for line in banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 *)
FUNCTION_BLOCK {{ m.prefix }}
(*
{%- if let Some(of) = m.output_feedback %}
 * Interface. Call the instance once per sample with the newest measured output:
 * ctrl(y := measured); then read ctrl.u and ctrl.status. The instance keeps the
 * history (y(k-1) .. y(k-{{ of.past }}), u(k-1) .. u(k-{{ of.past }})) between calls, so use one
 * instance per control loop; it starts from a zero history.
 *   y           the measured output y(k) (NY entries)
 *   reset       TRUE: first set the history to y_init, u_init (row i: y(k-1-i),
 *               u(k-1-i)), as after {{ of.past }} samples with those values
 *   use_applied TRUE: first record u_applied as u(k-1) instead of the input this
 *               instance returned (the actuator applied something else)
 *   u       the input to apply (NU entries), written on every call; the state the law
 *           is evaluated at is x = T z, z = [y(k), y(k-1), .., u(k-1), ..]
{%- else %}
 * Interface. Call the instance once per sample: ctrl(x := state); then read ctrl.u
 * and ctrl.status. No state is kept between calls (the VAR block is work space), so
 * one instance may serve any number of calls.
 *   x       the state (NX entries){% if m.operating_point.is_some() %}: as x_abs, the absolute state; the law
 *           evaluates x = x_abs - x_eq and u is absolute ([operating_point]){% endif %}
 *   u       the input to apply (NU entries), written on every call
{%- endif %}
{%- if m.emit_coefficient %}
 *   c       the interpolation coefficient c*(x): 0 when the performance controller
 *           alone acts, {{ m.coefficient_max|real(m.real) }} when the outer controller alone acts
{%- endif %}
 *   status  0 in the domain, 1 outside it, 2 a NaN or infinite state (see the banner)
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
{%- if m.emit_coefficient %}
    c : {{ m.real|real_type }};
{%- endif %}
    status : INT;
END_VAR
VAR CONSTANT
    STATUS_IN_DOMAIN : INT := 0;
    STATUS_OUT_OF_DOMAIN : INT := 1;
    STATUS_NOT_FINITE : INT := 2;
    NX : DINT := {{ m.nx }};
    NU : DINT := {{ m.nu }};
    NOUT : DINT := {{ m.n_out }};
    COEFFICIENT_MAX : {{ m.real|real_type }} := {{ m.coefficient_max|real(m.real) }};
    N_INTERNAL : DINT := {{ m.n_internal }};
    ROOT : DINT := {{ m.root }};
    DEPTH : DINT := {{ m.depth }};
    MAX_LEAF_ROWS : DINT := {{ m.max_leaf_rows }};
    U_IS_BOX : BOOL := {{ m.u_is_box()|boolean }};
    N_U : DINT := {{ n_u }};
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
    i : DINT;
    j : DINT;
    k : DINT;
    r : DINT;
    h : DINT;
    node : DINT;
    leaf : DINT;
    law : DINT;
    level : DINT;
    first : DINT;
    last : DINT;
    s : {{ m.real|real_type }};
    q : {{ m.real|real_type }};
    scale : {{ m.real|real_type }};
    inside : BOOL;
    safe : BOOL;
    dx : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    out : ARRAY[0..{{ m.nu }}] OF {{ m.real|real_type }};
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

FOR i := 0 TO NU - 1 DO
    u[i] := out[i];
END_FOR;
{%- if m.emit_coefficient %}
c := out[NU];
{%- endif %}
{%- if m.output_feedback.is_some() %}
{% include "st/output_feedback_record.st" %}
{%- endif %}
{%- include "st/operating_point_epilogue.st" %}
END_FUNCTION_BLOCK
