/*
{%- for line in m.banner %}
 *{% if !line.is_empty() %} {{ line }}{% endif %}
{%- endfor %}
 */
#ifndef {{ m.macro_prefix }}_H
#define {{ m.macro_prefix }}_H

#include <stdint.h>

#define {{ m.macro_prefix }}_NX {{ m.nx }}
#define {{ m.macro_prefix }}_NU {{ m.nu }}
#define {{ m.macro_prefix }}_EL_S {{ m.n_controllers }}
#define {{ m.macro_prefix }}_EL_MAX_STEPS {{ m.max_steps }}
#define {{ m.macro_prefix }}_STATUS_IN_DOMAIN 0
#define {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN 1
#define {{ m.macro_prefix }}_STATUS_NOT_FINITE 2
#define {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK 3
#define {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK_INPUT_ONLY 4
{% include "c/signal_indices.h" %}
#ifdef __cplusplus
extern "C" {
#endif

typedef {{ m.real|real_type }} {{ m.prefix }}_real;

/*
 * Evaluates the law at the state x into the input u.
 * Returns {{ m.macro_prefix }}_STATUS_IN_DOMAIN (0), {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN (1),
 * {{ m.macro_prefix }}_STATUS_NOT_FINITE (2), {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK (3) or
 * {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK_INPUT_ONLY (4); u is written in every case (see the
 * status list above).
 * Reentrant: no global state, no heap, no library calls, no workspace; at most
 * {{ m.macro_prefix }}_EL_MAX_STEPS Newton steps.
 */
int {{ m.prefix }}_eval(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU]);

/*
 * The same, and the decomposition it used: lambda receives lambda_1 .. lambda_s (controller
 * j alone for status 3, and with the "clamp" policy for statuses 1 and 4: lambda_j = 1;
 * all 0 for the safe input), steps the Newton steps taken. lambda and steps may be null.
 */
int {{ m.prefix }}_eval_detail(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU], {{ m.prefix }}_real *lambda, unsigned *steps);
{%- if let Some(of) = m.output_feedback %}
{% include "c/output_feedback.h" %}
{%- endif %}{%- if let Some(op) = m.operating_point %}
{% include "c/operating_point.h" %}
{%- endif %}

#ifdef __cplusplus
}
#endif

#endif
