/*
{%- for line in m.banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 */
#ifndef {{ m.macro_prefix }}_H
#define {{ m.macro_prefix }}_H

#define {{ m.macro_prefix }}_NX {{ m.nx }}
#define {{ m.macro_prefix }}_NU {{ m.nu }}
#define {{ m.macro_prefix }}_TREE_DEPTH {{ m.depth }}
#define {{ m.macro_prefix }}_N_REGIONS {{ m.n_regions }}
#define {{ m.macro_prefix }}_STATUS_IN_DOMAIN 0
#define {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN 1
#define {{ m.macro_prefix }}_STATUS_NOT_FINITE 2
{% include "c/signal_indices.h" %}
#ifdef __cplusplus
extern "C" {
#endif

typedef {{ m.real|real_type }} {{ m.prefix }}_real;

/*
 * Evaluates the law at the state x into the input u.
 * Returns {{ m.macro_prefix }}_STATUS_IN_DOMAIN (0), {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN (1) or
 * {{ m.macro_prefix }}_STATUS_NOT_FINITE (2); u is written in every case (see the status list above).
 * Reentrant: no global state, no heap, no library calls.
 */
int {{ m.prefix }}_eval(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU]);
{%- if m.emit_coefficient %}

/*
 * As {{ m.prefix }}_eval, and also writes the interpolation coefficient c*(x) to *c: 0 when
 * the performance controller alone acts, 1 when the outer controller alone acts.
 */
int {{ m.prefix }}_eval_coefficient(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU], {{ m.prefix }}_real *c);
{%- endif %}

{%- if let Some(of) = m.output_feedback %}
{% include "c/output_feedback.h" %}
{%- endif %}{%- if let Some(op) = m.operating_point %}
{% include "c/operating_point.h" %}
{%- endif %}

#ifdef __cplusplus
}
#endif

#endif
