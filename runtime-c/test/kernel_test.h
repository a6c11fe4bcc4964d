/* Entry points of the runtime kernel's unit tests: each returns its number of failures. */
#ifndef ICGEN_KERNEL_TEST_H
#define ICGEN_KERNEL_TEST_H

#ifdef __cplusplus
extern "C" {
#endif

int icgen_kernel_test_box(void);
int icgen_kernel_test_polytope(void);

/* The kernels' clamp into U of each test law, for the tests against the specification
 * (icgen::codegen::InputSet::bring_into). */
void icgen_kernel_test_box_clamp(const double u[1], double out[1]);
void icgen_kernel_test_polytope_clamp(const float u[2], float out[2]);

#ifdef __cplusplus
}
#endif

#endif
