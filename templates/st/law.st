(*
{%- for line in banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 *)
FUNCTION_BLOCK {{ m.prefix }}
(*
 * Interface. Call the instance once per sample: ctrl(x := state); then read ctrl.u
 * and ctrl.status. No state is kept between calls (the VAR block is work space), so
 * one instance may serve any number of calls.
 *   x       the state (NX entries)
 *   u       the input to apply (NU entries), written on every call
{%- if m.emit_coefficient %}
 *   c       the interpolation coefficient c*(x): 0 when the performance controller
 *           alone acts, {{ m.coefficient_max|real(m.real) }} when the outer controller alone acts
{%- endif %}
 *   status  0 in the domain, 1 outside it, 2 a NaN or infinite state (see the banner)
 *)
VAR_INPUT
    x : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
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
{%- for t in tables %}
    (* {{ t.doc }} *)
{%- match t.values %}
{%- when Values::Real(rows) %}
    {{ t.name }} : ARRAY[{{ t.dims|bounds }}] OF {{ m.real|real_type }} := [
{%- for row in rows %}
        {{ row|reals(m.real) }}{% if !loop.last %},{% endif %}
{%- endfor %}
    ];
{%- when Values::Index(rows) %}
    {{ t.name }} : ARRAY[{{ t.dims|bounds }}] OF {{ m.index_bytes|index_type }} := [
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
END_VAR
{{ kernel }}

FOR i := 0 TO NU - 1 DO
    u[i] := out[i];
END_FOR;
{%- if m.emit_coefficient %}
c := out[NU];
{%- endif %}
END_FUNCTION_BLOCK
