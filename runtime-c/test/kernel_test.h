/* Entry points of the runtime kernel's unit tests: each returns its number of failures. */
#ifndef ICGEN_KERNEL_TEST_H
#define ICGEN_KERNEL_TEST_H

#ifdef __cplusplus
extern "C" {
#endif

int icgen_kernel_test_box(void);
int icgen_kernel_test_polytope(void);

#ifdef __cplusplus
}
#endif

#endif
