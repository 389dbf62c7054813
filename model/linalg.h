/* Dense linear algebra for the model, on GSL (BLAS from OpenBLAS). Row-major arrays;
 * nothing here allocates except arm_lu_create. */
#ifndef ARM_LINALG_H
#define ARM_LINALG_H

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
