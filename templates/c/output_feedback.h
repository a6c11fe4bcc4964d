
/*
 * Output feedback ({{ of.kind }} realisation of the input-output model): the caller keeps a
 * {{ m.prefix }}_history per control loop, with the {{ m.macro_prefix }}_PAST last outputs and inputs,
 * newest first. {{ m.prefix }}_step takes the measured y(k), builds the state x = T z from
 * z = [y(k), y(k-1), ..., u(k-1), ...] (T in the banner), evaluates the law as {{ m.prefix }}_eval
 * does, returns its status, writes u(k), and records y(k) and u(k) in the history.
 * A non-finite y gives status 2 (the safe input) for that step and, while it is in the
 * history, for the next {{ m.macro_prefix }}_PAST steps too: the state is unknown until then.
 * If the plant received another input than u(k) (manual mode, an actuator limit), call
 * {{ m.prefix }}_history_set_input with the applied one before the next step.
 */
#define {{ m.macro_prefix }}_NY {{ of.ny }}
#define {{ m.macro_prefix }}_PAST {{ of.past }}
#define {{ m.macro_prefix }}_HISTORY_LEN {{ of.nz }}

typedef struct {
{%- if of.past > 0 %}
    {{ m.prefix }}_real y_past[{{ m.macro_prefix }}_PAST][{{ m.macro_prefix }}_NY]; /* y(k-1), y(k-2), ... */
    {{ m.prefix }}_real u_past[{{ m.macro_prefix }}_PAST][{{ m.macro_prefix }}_NU]; /* u(k-1), u(k-2), ... */
{%- endif %}
    int last_status; /* status of the last step (-1 before the first) */
} {{ m.prefix }}_history;

/*
 * Starts a history from y_past = {% if of.past == 1 %}{y(k-1)}{% else %}{y(k-1), ..., y(k-{{ of.past }})}{% endif %} and u_past = {% if of.past == 1 %}{u(k-1)}{% else %}{u(k-1), ..., u(k-{{ of.past }})}{% endif %}
 * (flat arrays, newest first, {{ m.macro_prefix }}_PAST * {{ m.macro_prefix }}_NY and {{ m.macro_prefix }}_PAST * {{ m.macro_prefix }}_NU
 * numbers); a null pointer means zeros (a plant at rest at the origin). h may be null.
 */
void {{ m.prefix }}_history_init({{ m.prefix }}_history *h, const {{ m.prefix }}_real *y_past, const {{ m.prefix }}_real *u_past);

/* Replaces the newest recorded input u(k-1) by the one the plant received (h may be null). */
void {{ m.prefix }}_history_set_input({{ m.prefix }}_history *h, const {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU]);

/*
 * One control step from the measured output y(k): the status and u as {{ m.prefix }}_eval gives them
 * at x = T z{% if of.workspace %} (ws as for {{ m.prefix }}_eval){% endif %}. h must point to an initialised history.
 */
int {{ m.prefix }}_step({{ m.prefix }}_history *h, const {{ m.prefix }}_real y[{{ m.macro_prefix }}_NY], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU]{% if of.workspace %}, {{ m.prefix }}_workspace *ws{% endif %});
