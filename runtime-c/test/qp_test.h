/* Entry points of the QP kernel's unit tests: each icgen_qp_test_* returns its number of
 * failed checks. */
#ifndef ICGEN_QP_TEST_H
#define ICGEN_QP_TEST_H

#ifdef __cplusplus
extern "C" {
#endif

int icgen_qp_test_mpc(void);
int icgen_qp_test_mpc_cap(void);

#ifdef __cplusplus
}
#endif

#endif
