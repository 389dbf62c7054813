/* Dense linear systems on SUNDIALS' unblocked kernels (sundials_dense.h): the right-hand
 * side's Cholesky solve and the Newton systems' LU, at every order. Row-major arrays, as
 * everywhere in model/; nothing allocates but arm_lu_create. Blocked BLAS (OpenBLAS)
 * was measured faster only from order ~30 up (N = 15); its fixed cost per call, a
 * buffer under a mutex and a thread pool at load, is paid by every command, so the
 * model does without it. */
#ifndef ARM_LINALG_H
#define ARM_LINALG_H

#include <stdint.h>

#define ARM_DENSE_MAX 400   /* 2 ARM_MAX_MODULES: the largest system the model makes */

/* Solve M x = b for symmetric positive definite M (n x n, overwritten by its Cholesky
 * factor); b is overwritten by x. Returns -1 if M is not positive definite. */
int arm_cholesky_solve(double *M, int n, double *b);

/* LU factorization with partial pivoting of an n x n matrix, factored in place. */
typedef struct ArmLU ArmLU;
ArmLU *arm_lu_create(int n);
void arm_lu_free(ArmLU *lu);
int arm_lu_factor(ArmLU *lu, double *A);             /* -1 if singular */
int arm_lu_solve(const ArmLU *lu, const double *A, double *b); /* in place */

#endif
