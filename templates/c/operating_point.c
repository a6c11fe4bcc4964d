
/* The operating point ([operating_point] of law.toml), in the user's units. */
static const icgen_real icgen_x_eq[ICGEN_NX] = { {{ op.x|reals(m.real) }} };
static const icgen_real icgen_u_eq[ICGEN_NU] = { {{ op.u|reals(m.real) }} };
{%- if let Some(b) = op.u_box %}
static const icgen_real icgen_u_abs_lower[ICGEN_NU] = { {{ b.0|reals(m.real) }} };
static const icgen_real icgen_u_abs_upper[ICGEN_NU] = { {{ b.1|reals(m.real) }} };
{%- endif %}

int {{ m.prefix }}_eval_absolute(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU]{% if op.workspace %}, {{ m.prefix }}_workspace *ws{% endif %})
{
    icgen_real dx[ICGEN_NX];
    unsigned int i;
    int status;
    for (i = 0u; i < ICGEN_NX; ++i) {
        dx[i] = x[i] - icgen_x_eq[i];
    }
    status = {{ m.prefix }}_eval(dx, u{% if op.workspace %}, ws{% endif %});
    for (i = 0u; i < ICGEN_NU; ++i) {
        icgen_real v = u[i] + icgen_u_eq[i];
{%- if op.u_box.is_some() %}
        /* The deviation law is inside U - u_eq; the addition may round past U's bound. */
        v = v < icgen_u_abs_lower[i] ? icgen_u_abs_lower[i] : (v > icgen_u_abs_upper[i] ? icgen_u_abs_upper[i] : v);
{%- endif %}
        u[i] = v;
    }
    return status;
}
