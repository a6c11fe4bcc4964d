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
/* Rows of the upper level's LP (4.39) and of the lower level's LP (4.40). */
#define {{ m.macro_prefix }}_LP_ROWS {{ m.n_rows }}
#define {{ m.macro_prefix }}_LOWER_LP_ROWS {{ lo.n_rows }}
/* Pivots per call at most in the upper and in the lower level's LP. */
#define {{ m.macro_prefix }}_LP_ITERATION_CAP {{ m.iteration_cap }}
#define {{ m.macro_prefix }}_LOWER_LP_ITERATION_CAP {{ lo.iteration_cap }}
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
 * The caller-owned state of the two LP solvers, per level: the warm start (the rows of
 * the last optimal basis), the pivots of the last call (0 when the other level answered),
 * scratch space for the row scans (no value in it is carried from one call to the next),
 * and vertex control's basis and pivots. The upper level (LP (4.39), C_N outside C_s)
 * first, then the lower one (LP (4.40), C_s). One per control loop; initialise it with
 * {{ m.prefix }}_workspace_init before the first call. A workspace that was not initialised
 * or got corrupted costs one cold start, nothing else.
 */
typedef struct {
    {{ m.index_bytes|index_type }} basis[{{ m.macro_prefix }}_LP_NZ];
    unsigned int pivots;
    {{ m.prefix }}_real scratch[{{ m.macro_prefix }}_LP_ROWS];
{%- if let Some(v) = m.vertex_outer %}
    {{ v.index_bytes|index_type }} vertex_basis[{{ m.macro_prefix }}_NX];
{%- endif %}
    unsigned int vertex_pivots;
    {{ lo.index_bytes|index_type }} lower_basis[{{ m.macro_prefix }}_LP_NZ];
    unsigned int lower_pivots;
    {{ m.prefix }}_real lower_scratch[{{ m.macro_prefix }}_LOWER_LP_ROWS];
{%- if let Some(v) = lo.vertex_outer %}
    {{ v.index_bytes|index_type }} lower_vertex_basis[{{ m.macro_prefix }}_NX];
{%- endif %}
    unsigned int lower_vertex_pivots;
} {{ m.prefix }}_workspace;

/* Sets the workspace to the cold bases (ws may be null: nothing happens). */
void {{ m.prefix }}_workspace_init({{ m.prefix }}_workspace *ws);

/*
 * Evaluates the law at the state x into the input u, warm-started from ws (which it
 * updates); ws may be null for a cold start on every call (without the scratch space, so
 * every row scan visits every row: the same answer, more work).
 * Returns {{ m.macro_prefix }}_STATUS_IN_DOMAIN (0), {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN (1),
 * {{ m.macro_prefix }}_STATUS_NOT_FINITE (2) or {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK (3); u is written
 * in every case (see the status list above).
 * Reentrant: no global state, no heap, no library calls; at most
 * {{ m.macro_prefix }}_LP_ITERATION_CAP pivots in the upper level's LP or
 * {{ m.macro_prefix }}_LOWER_LP_ITERATION_CAP in the lower level's.
 */
int {{ m.prefix }}_eval(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU], {{ m.prefix }}_workspace *ws);

/*
 * As {{ m.prefix }}_eval, and also writes the interpolation coefficient c* to *c (c may be
 * null), in [0, 2]: 0 when the gain K alone acts, 1 when vertex control over C_s alone
 * acts, 2 when vertex control over C_N alone acts.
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
