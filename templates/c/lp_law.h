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
#define {{ m.macro_prefix }}_LP_NZ {{ m.nz }}
#define {{ m.macro_prefix }}_LP_ROWS {{ m.n_rows }}
#define {{ m.macro_prefix }}_LP_ITERATION_CAP {{ m.iteration_cap }}
#define {{ m.macro_prefix }}_STATUS_IN_DOMAIN 0
#define {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN 1
#define {{ m.macro_prefix }}_STATUS_NOT_FINITE 2
#define {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK 3
{% include "c/signal_indices.h" %}
#ifdef __cplusplus
extern "C" {
#endif

typedef {{ m.real|real_type }} {{ m.prefix }}_real;

/*
 * The caller-owned state of the LP solver: the warm start (the rows of the last optimal
 * basis), the pivots of the last call (a diagnostic), and scratch space for the row
 * scans (no value in it is carried from one call to the next){% if m.vertex_outer.is_some() %}; and the same two for
 * vertex control's LP (3.46): the vertices of its last optimal basis and its pivots{% endif %}. One per control loop;
 * initialise it with {{ m.prefix }}_workspace_init before the first call. A workspace that
 * was not initialised or got corrupted costs one cold start, nothing else.
 */
typedef struct {
    {{ m.index_bytes|index_type }} basis[{{ m.macro_prefix }}_LP_NZ];
    unsigned int pivots;
    {{ m.prefix }}_real scratch[{{ m.macro_prefix }}_LP_ROWS];
{%- if let Some(v) = m.vertex_outer %}
    {{ v.index_bytes|index_type }} vertex_basis[{{ m.macro_prefix }}_NX];
    unsigned int vertex_pivots;
{%- endif %}
} {{ m.prefix }}_workspace;

/* Sets the workspace to the cold basis (ws may be null: nothing happens). */
void {{ m.prefix }}_workspace_init({{ m.prefix }}_workspace *ws);

/*
 * Evaluates the law at the state x into the input u, warm-started from ws (which it
 * updates); ws may be null for a cold start on every call (without the scratch space, so
 * every row scan visits every row: the same answer, more work).
 * Returns {{ m.macro_prefix }}_STATUS_IN_DOMAIN (0), {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN (1),
 * {{ m.macro_prefix }}_STATUS_NOT_FINITE (2) or {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK (3); u is written
 * in every case (see the status list above).
 * Reentrant: no global state, no heap, no library calls; at most
 * {{ m.macro_prefix }}_LP_ITERATION_CAP pivots.
 */
int {{ m.prefix }}_eval(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU], {{ m.prefix }}_workspace *ws);

/*
 * As {{ m.prefix }}_eval, and also writes the interpolation coefficient c* to *c (c may be
 * null): 0 when the performance controller alone acts, 1 when the outer controller alone
 * acts.
 */
int {{ m.prefix }}_eval_coefficient(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU], {{ m.prefix }}_real *c, {{ m.prefix }}_workspace *ws);

{%- if let Some(of) = m.output_feedback %}
{% include "c/output_feedback.h" %}
{%- endif %}{%- if let Some(op) = m.operating_point %}
{% include "c/operating_point.h" %}
{%- endif %}

#ifdef __cplusplus
}
#endif

#endif
