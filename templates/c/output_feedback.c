
/* Output feedback: x = T z, z = [y(k), y(k-1), ..., y(k-{{ of.past }}), u(k-1), ..., u(k-{{ of.past }})]. */
static const {{ m.prefix }}_real icgen_of_t[{{ m.macro_prefix }}_NX][{{ m.macro_prefix }}_HISTORY_LEN] = {
{%- for row in of.t %}
    { {{ row|reals(m.real) }} },
{%- endfor %}
};

void {{ m.prefix }}_history_init({{ m.prefix }}_history *h, const {{ m.prefix }}_real *y_past, const {{ m.prefix }}_real *u_past)
{
{%- if of.past > 0 %}
    unsigned int i, j;
{%- else %}
    (void)y_past;
    (void)u_past;
{%- endif %}
    if (!h) {
        return;
    }
{%- if of.past > 0 %}
    for (i = 0; i < {{ m.macro_prefix }}_PAST; ++i) {
        for (j = 0; j < {{ m.macro_prefix }}_NY; ++j) {
            h->y_past[i][j] = y_past ? y_past[i * {{ m.macro_prefix }}_NY + j] : ({{ m.prefix }}_real)0;
        }
        for (j = 0; j < {{ m.macro_prefix }}_NU; ++j) {
            h->u_past[i][j] = u_past ? u_past[i * {{ m.macro_prefix }}_NU + j] : ({{ m.prefix }}_real)0;
        }
    }
{%- endif %}
    h->last_status = -1;
}

void {{ m.prefix }}_history_set_input({{ m.prefix }}_history *h, const {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU])
{
{%- if of.past > 0 %}
    unsigned int j;
    if (!h || !u) {
        return;
    }
    for (j = 0; j < {{ m.macro_prefix }}_NU; ++j) {
        h->u_past[0][j] = u[j];
    }
{%- else %}
    (void)h;
    (void)u;
{%- endif %}
}

int {{ m.prefix }}_step({{ m.prefix }}_history *h, const {{ m.prefix }}_real y[{{ m.macro_prefix }}_NY], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU]{% if of.workspace %}, {{ m.prefix }}_workspace *ws{% endif %})
{
    {{ m.prefix }}_real z[{{ m.macro_prefix }}_HISTORY_LEN];
    {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX];
    unsigned int i, j;
    int status;
    for (j = 0; j < {{ m.macro_prefix }}_NY; ++j) {
        z[j] = y[j];
    }
{%- if of.past > 0 %}
    for (i = 0; i < {{ m.macro_prefix }}_PAST; ++i) {
        for (j = 0; j < {{ m.macro_prefix }}_NY; ++j) {
            z[(i + 1) * {{ m.macro_prefix }}_NY + j] = h->y_past[i][j];
        }
        for (j = 0; j < {{ m.macro_prefix }}_NU; ++j) {
            z[({{ m.macro_prefix }}_PAST + 1) * {{ m.macro_prefix }}_NY + i * {{ m.macro_prefix }}_NU + j] = h->u_past[i][j];
        }
    }
{%- endif %}
    for (i = 0; i < {{ m.macro_prefix }}_NX; ++i) {
        {{ m.prefix }}_real s = ({{ m.prefix }}_real)0;
        for (j = 0; j < {{ m.macro_prefix }}_HISTORY_LEN; ++j) {
            s += icgen_of_t[i][j] * z[j];
        }
        x[i] = s;
    }
    status = {{ m.prefix }}_eval(x, u{% if of.workspace %}, ws{% endif %});
{%- if of.past > 0 %}
    /* Shift the history by one step, newest first. */
    for (i = {{ m.macro_prefix }}_PAST - 1; i > 0; --i) {
        for (j = 0; j < {{ m.macro_prefix }}_NY; ++j) {
            h->y_past[i][j] = h->y_past[i - 1][j];
        }
        for (j = 0; j < {{ m.macro_prefix }}_NU; ++j) {
            h->u_past[i][j] = h->u_past[i - 1][j];
        }
    }
    for (j = 0; j < {{ m.macro_prefix }}_NY; ++j) {
        h->y_past[0][j] = y[j];
    }
    for (j = 0; j < {{ m.macro_prefix }}_NU; ++j) {
        h->u_past[0][j] = u[j];
    }
{%- endif %}
    h->last_status = status;
    return status;
}
