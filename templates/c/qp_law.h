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
#define {{ m.macro_prefix }}_QP_NZ {{ m.nz }}
#define {{ m.macro_prefix }}_QP_ROWS {{ m.n_rows }}
#define {{ m.macro_prefix }}_QP_ITERATION_CAP {{ m.iteration_cap }}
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

/* The solver's scratch space inside the workspace: nothing in it is carried from one
 * call to the next (the factors J and R of the working set, its rows and multipliers,
 * the point, this call's linear term and right-hand sides, a flag per row). */
typedef struct {
    {{ m.prefix }}_real j[{{ m.macro_prefix }}_QP_NZ][{{ m.macro_prefix }}_QP_NZ];
    {{ m.prefix }}_real r[{{ m.macro_prefix }}_QP_NZ][{{ m.macro_prefix }}_QP_NZ];
    {{ m.prefix }}_real z[{{ m.macro_prefix }}_QP_NZ];
    {{ m.prefix }}_real lambda[{{ m.macro_prefix }}_QP_NZ];
    {{ m.prefix }}_real f[{{ m.macro_prefix }}_QP_NZ];
    {{ m.prefix }}_real w[{{ m.macro_prefix }}_QP_ROWS];
    unsigned char in_set[{{ m.macro_prefix }}_QP_ROWS];
    {{ m.index_bytes|index_type }} act[{{ m.macro_prefix }}_QP_NZ];
    unsigned q;
} {{ m.prefix }}_qp_scratch;

/*
 * The caller-owned state of the QP solver: the warm start (the rows of the last optimal
 * working set), the working-set changes of the last call (a diagnostic),{% if m.is_mpc() %} the
 * previous optimal input sequence shifted by one step (the fallback of status 3),{% endif %} and
 * the solver's scratch space. One per control loop; initialise it with
 * {{ m.prefix }}_workspace_init before the first call. Any content is a valid warm start:
 * a corrupted workspace costs iterations, never a wrong answer.
 */
typedef struct {
    {{ m.index_bytes|index_type }} active[{{ m.macro_prefix }}_QP_NZ];
    unsigned n_active;
    unsigned iterations;
    {{ m.prefix }}_real candidate[{{ m.macro_prefix }}_QP_NZ];
    unsigned candidate_valid;
    {{ m.prefix }}_qp_scratch scratch;
} {{ m.prefix }}_workspace;

/* Sets the workspace to the cold start (ws may be null: nothing happens). */
void {{ m.prefix }}_workspace_init({{ m.prefix }}_workspace *ws);

/*
 * Evaluates the law at the state x into the input u, warm-started from ws (which it
 * updates); ws may be null for a cold start on every call (the solver's scratch then
 * lives on the stack: {{ m.workspace_bytes }} bytes more).
 * Returns {{ m.macro_prefix }}_STATUS_IN_DOMAIN (0), {{ m.macro_prefix }}_STATUS_OUT_OF_DOMAIN (1),
 * {{ m.macro_prefix }}_STATUS_NOT_FINITE (2), {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK (3) or
 * {{ m.macro_prefix }}_STATUS_SOLVER_FALLBACK_INPUT_ONLY (4); u is written in every case (see the
 * status list above).
 * Reentrant: no global state, no heap, no library calls; at most
 * {{ m.macro_prefix }}_QP_ITERATION_CAP working-set changes per solve.
 */
int {{ m.prefix }}_eval(const {{ m.prefix }}_real x[{{ m.macro_prefix }}_NX], {{ m.prefix }}_real u[{{ m.macro_prefix }}_NU], {{ m.prefix }}_workspace *ws);

{%- if let Some(of) = m.output_feedback %}
{% include "c/output_feedback.h" %}
{%- endif %}{%- if let Some(op) = m.operating_point %}
{% include "c/operating_point.h" %}
{%- endif %}

#ifdef __cplusplus
}
#endif

#endif
