/* Dense linear algebra, least squares and eigenvalues on GSL (BLAS from OpenBLAS): the
 * one file that uses GSL. Systems up to order ARM_SMALL_DENSE (solver.h) go to SUNDIALS'
 * dense kernels instead, which are faster there. Row-major arrays; the factorizations
 * used by the integrator do not allocate (arm_lu_create does, once). */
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

/* Unconstrained nonlinear least squares min |r(x)|^2 (GSL multifit_nlinear, trust
 * region with Levenberg-Marquardt steps, finite-difference Jacobian). f returns 0, or
 * nonzero when r cannot be evaluated at x (the step is then rejected as a poor one).
 * On return x is the optimum, cov (nx x nx, may be NULL) is (J^T J)^-1 there and chi2 =
 * |r|^2. Returns 0 on convergence, -1 with the reason in err. Allocates. */
typedef int (*ArmResidualFn)(const double *x, double *r, void *ctx);
int arm_least_squares(ArmResidualFn f, void *ctx, int nx, int nr, double *x, int max_iter,
                      double *cov, double *chi2, int *iterations, char *err, int err_sz);

/* Eigenvalues (re, im) and eigenvectors of a general real n x n matrix A (row major,
 * destroyed). Column k of the eigenvectors is (vre + i vim)[j * n + k]. Allocates. */
int arm_eigen_nonsymm(double *A, int n, double *re, double *im, double *vre, double *vim);

/* the GSL version this build runs on, e.g. "2.7.1" */
const char *arm_gsl_version(void);

#endif
