{%- if let Some(op) = m.operating_point %}
    (* The deviation x - x_eq that the law evaluates ([operating_point]). *)
    x : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }};
{%- endif %}
END_VAR
{%- if let Some(op) = m.operating_point %}
VAR CONSTANT
    (* The operating point ([operating_point]) in the user's units{% if op.u_box.is_some() %}, and the absolute box U{% endif %}. *)
    x_eq : ARRAY[0..{{ m.nx|last }}] OF {{ m.real|real_type }} := [{{ op.x|reals(m.real) }}];
    u_eq : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }} := [{{ op.u|reals(m.real) }}];
{%- if let Some(b) = op.u_box %}
    u_abs_lower : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }} := [{{ b.0|reals(m.real) }}];
    u_abs_upper : ARRAY[0..{{ m.nu|last }}] OF {{ m.real|real_type }} := [{{ b.1|reals(m.real) }}];
{%- endif %}
END_VAR
(* The law evaluates the deviation x = x_abs - x_eq. *)
FOR i := 0 TO NX - 1 DO
    x[i] := x_abs[i] - x_eq[i];
END_FOR;
{%- endif %}