(*
{%- for line in banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 *)
FUNCTION_BLOCK {{ m.prefix }}
(*
 * Interface. Call the instance once per sample{% if m.output_feedback.is_some() %} with the newest measured output:
 * ctrl(y := measured){% else %}: ctrl(x := state){% endif %}; then read ctrl.u, ctrl.c and ctrl.status. The
 * instance keeps its workspace, the last optimal bases of both levels' LPs and of their
 * vertex control, between calls: the warm start of the next call, so use one instance
 * per control loop.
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
 *   cold_start  TRUE: first reset the workspace to the cold bases (as
 *               {{ m.prefix }}_workspace_init does in C); it starts there
 *   u           the input to apply (NU entries), written on every call
 *   c           the interpolation coefficient c* in [0, 2] (2 for statuses 1 and 2)
 *   status      0 in the domain, 1 outside it, 2 a NaN or infinite state, 3 a solver
 *               did not finish (the level's outer controller alone; see the banner)
 *   pivots, vertex_pivots
 *               the pivots of the upper level's LP (4.39) and of its vertex control over
 *               C_N in this call (0 when the lower level answered)
 *   lower_pivots, lower_vertex_pivots
 *               the same of the lower level, LP (4.40) (0 when the upper level answered)
 *
 * The body: the test of C_s (runtime-c/icgen_lp_two_level.c), then the LP kernel of the
 * lower level and, when it does not answer, that of the upper level
 * (runtime-st/icgen_lp.st with their pieces), each level's names prefixed lo_ and hi_.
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
    vertex_pivots : DINT;
    lower_pivots : DINT;
    lower_vertex_pivots : DINT;
END_VAR
VAR CONSTANT
    NX : DINT := {{ m.nx }};
    NU : DINT := {{ m.nu }};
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
    (* The lower level: LP (4.40) on C_s. *)
{{ lower_constants }}
    (* The upper level: LP (4.39) on C_N outside C_s. *)
{{ upper_constants }}
END_VAR
VAR
    i : DINT;
    j : DINT;
    k : DINT;
    s : {{ m.real|real_type }};
    in_c_s : BOOL;
    answered : BOOL;
    xs_c_s : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
    (* The lower level (its workspace: lo_basis, lo_vertex_basis). *)
{{ lower_vars }}
    (* The upper level (its workspace: hi_basis, hi_vertex_basis). *)
{{ upper_vars }}
    (* The upper level's inner controller, vertex control over C_s on the lower level's
       tables and work variables: from its cold basis, outside the passes of the outer
       controller, its pivots not counted (as the C passes null pointers). *)
    hi_inner_warm : BOOL := FALSE;
    hi_inner_cold : BOOL := FALSE;
    hi_inner_pass : DINT := 0;
    hi_inner_pivots : DINT;
    hi_inner_basis : ARRAY[0..{{ m.nx|last }}] OF DINT;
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
(* cold_start resets both levels' workspaces (each level's own reset is not used: a
   level that does not run on this call would keep its old bases). *)
IF cold_start THEN
    FOR k := 0 TO NX DO
        lo_basis[k] := lo_cold_basis[k];
        hi_basis[k] := hi_cold_basis[k];
    END_FOR;
    FOR k := 0 TO NX - 1 DO
        lo_vertex_basis[k] := lo_vx_cold_basis[k];
        hi_vertex_basis[k] := hi_vx_cold_basis[k];
    END_FOR;
END_IF;
lo_cold_start := FALSE;
hi_cold_start := FALSE;
(* Whether x lies in C_s, tested as the upper level tests its inner set (a NaN fails). *)
in_c_s := TRUE;
FOR i := 0 TO NX - 1 DO
    xs_c_s[i] := x[i] * hi_x_unit_inv[i];
END_FOR;
FOR i := 0 TO hi_N_PARAM - 1 DO
    s := 0.0;
    FOR j := 0 TO NX - 1 DO
        s := s + hi_lp_e[i, j] * xs_c_s[j];
    END_FOR;
    IF NOT (hi_lp_b0[i] + s >= -hi_TOL_PRIMAL) THEN
        in_c_s := FALSE;
    END_IF;
END_FOR;
answered := FALSE;
IF in_c_s THEN
    FOR i := 0 TO NX - 1 DO
        lo_x[i] := x[i];
    END_FOR;
{{ lower_body }}
    IF lo_status <> lo_STATUS_OUT_OF_DOMAIN THEN
        FOR i := 0 TO NU - 1 DO
            u[i] := lo_u[i];
        END_FOR;
        c := lo_c;
        status := lo_status;
        pivots := 0;
        vertex_pivots := 0;
        lower_pivots := lo_pivots;
        lower_vertex_pivots := lo_vertex_pivots;
        answered := TRUE;
    END_IF;
END_IF;
IF NOT answered THEN
    FOR i := 0 TO NX - 1 DO
        hi_x[i] := x[i];
    END_FOR;
{{ upper_body }}
    FOR i := 0 TO NU - 1 DO
        u[i] := hi_u[i];
    END_FOR;
    c := hi_c + 1.0;
    status := hi_status;
    pivots := hi_pivots;
    vertex_pivots := hi_vertex_pivots;
    lower_pivots := 0;
    lower_vertex_pivots := 0;
END_IF;
{%- if m.output_feedback.is_some() %}
{% include "st/output_feedback_record.st" %}
{%- endif %}
{%- include "st/operating_point_epilogue.st" %}
END_FUNCTION_BLOCK
