/* Entry points of the LP kernel's unit tests: each icgen_lp_test_* returns its number of
 * failed checks; the *_eval functions expose one test law's evaluation (with its
 * workspace parts: the basis, or null for a cold start, and the pivot count) to the Rust
 * side, which compares them with the Rust kernel and the generator's in-process method. */
#ifndef ICGEN_LP_TEST_H
#define ICGEN_LP_TEST_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

int icgen_lp_test_1d(void);
int icgen_lp_test_1d_cap(void);
int icgen_lp_test_2d(void);
int icgen_lp_test_vertex(void);

/* The implicit vertex control law with a polytopic U and a corrupt vertex value
 * (lp_test_vertex_law.c): the number of failed hand-derived checks. */
int icgen_lp_test_vertex_law(void);
int icgen_lp_test_1d_eval(const double x[1], double u[1], double *c, uint8_t basis[2], unsigned *pivots);
int icgen_lp_test_1d_cap_eval(const double x[1], double u[1], double *c, uint8_t basis[2], unsigned *pivots);
int icgen_lp_test_2d_eval(const double x[2], double u[1], double *c, uint8_t basis[3], unsigned *pivots);
int icgen_lp_test_vertex_eval(const double x[2], double u[1], double *c, uint8_t basis[3], uint8_t vbasis[2],
                              unsigned *pivots, unsigned *vpivots);

#ifdef __cplusplus
}
#endif

#endif
