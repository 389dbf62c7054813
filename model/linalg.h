/* Dense linear systems: the right-hand side's Cholesky solve and the Newton systems' LU.
 * Row-major arrays, as everywhere in model/; nothing allocates but arm_lu_create.
 *
 * Up to order ARM_SMALL_DENSE they go to SUNDIALS' unblocked kernels: blocked LAPACK's
 * fixed cost per call outweighs the arithmetic of small systems (the step-response
 * benchmark's crossover lies between N = 14, 6% faster here, and N = 16). Above it, to
 * LAPACK from the serial OpenBLAS, loaded with dlopen at the first large solve: a
 * command that never solves one never loads it, and the serial build starts no threads
 * (the threaded one starts a pool as it loads). Without it, SUNDIALS' kernels serve
 * every order, 4x slower at N = 100. */
#ifndef ARM_LINALG_H
#define ARM_LINALG_H

#include <stdint.h>

#define ARM_DENSE_MAX 600   /* ARM_MAX_Q (params.h): the largest system the model makes */
#define ARM_SMALL_DENSE 28

/* 1 when large systems go to LAPACK (loading it now), 0 when SUNDIALS' kernels serve */
int arm_linalg_large_path(void);

/* Solve M x = b for symmetric positive definite M (n x n, overwritten by its Cholesky
 * factor); b is overwritten by x. Returns -1 if M is not positive definite. */
int arm_cholesky_solve(double *M, int n, double *b);

/* The eigenvalues of a general n x n matrix (overwritten) by LAPACK's dgeev, blocked:
 * 3.4 times GSL's unblocked QR at n = 400, the same at n = 40. 0; -1 when it fails; 1
 * (nothing done) below ARM_EIGEN_LAPACK_MIN or without OpenBLAS: the caller's own then. */
#define ARM_EIGEN_LAPACK_MIN 64
int arm_lapack_eigenvalues(double *A, int n, double *re, double *im);

/* LU factorization with partial pivoting of an n x n matrix, factored in place. */
typedef struct ArmLU ArmLU;
ArmLU *arm_lu_create(int n);
void arm_lu_free(ArmLU *lu);
int arm_lu_factor(ArmLU *lu, double *A);             /* -1 if singular */
int arm_lu_solve(const ArmLU *lu, const double *A, double *b); /* in place */

#endif
