{%- if let Some(op) = m.operating_point %}
(* Absolute signals: u = u_eq + the law's input{% if op.u_box.is_some() %}, clamped into the absolute box U (the addition may
   round past its bound){% endif %}. *)
FOR i := 0 TO NU - 1 DO
    u[i] := u[i] + u_eq[i];
{%- if op.u_box.is_some() %}
    IF u[i] < u_abs_lower[i] THEN
        u[i] := u_abs_lower[i];
    ELSIF u[i] > u_abs_upper[i] THEN
        u[i] := u_abs_upper[i];
    END_IF;
{%- endif %}
END_FOR;
{%- endif %}