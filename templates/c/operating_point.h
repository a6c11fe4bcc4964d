
/*
 * The law in absolute signals (law.toml's [operating_point]): the entry points above take and
 * return deviations x - x_eq and u - u_eq; this one takes the absolute state and returns the
 * absolute input, u = u_eq + (the law at x - x_eq){% if op.u_box.is_some() %}, clamped into the absolute box U{% endif %}.
 * x_eq = { {{ op.x|reals(m.real) }} }
 * u_eq = { {{ op.u|reals(m.real) }} }
 * The status is {{ m.prefix }}_eval's at x - x_eq; a NaN or infinite state gives status 2 and the
 * safe input plus u_eq (u_eq itself with the default safe input: hold the operating input).
 */
int {{ m.prefix }}_eval_absolute(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU]{% if op.workspace %}, {{ m.prefix }}_workspace *ws{% endif %});
