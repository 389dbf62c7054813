/* Nonlinear least squares and eigenvalues (GSL, numeric.c). Row-major arrays. */
#ifndef ARM_NUMERIC_H
#define ARM_NUMERIC_H

#include "util.h"

/* Unconstrained nonlinear least squares min |r(x)|^2 (GSL multifit_nlinear, trust
 * region with Levenberg-Marquardt steps, finite-difference Jacobian). f returns 0, or
 * nonzero when r cannot be evaluated at x (the step is then rejected as a poor one).
 * On return x is the optimum, cov (nx x nx, may be NULL) is (J^T J)^-1 there and chi2 =
 * |r|^2. Returns 0 on convergence, -1 with the reason in err. Allocates. */
typedef int (*ArmResidualFn)(const double *x, double *r, void *ctx);
int arm_least_squares(ArmResidualFn f, void *ctx, int nx, int nr, double *x, int max_iter,
                      double *cov, double *chi2, int *iterations, ArmError *err);

/* Eigenvalues (re, im) and eigenvectors of a general real n x n matrix A (row major,
 * destroyed). Column k of the eigenvectors is (vre + i vim)[j * n + k]. Allocates. */
int arm_eigen_nonsymm(double *A, int n, double *re, double *im, double *vre, double *vim);
/* The eigenvalues alone (about 3 times faster). Allocates. */
int arm_eigenvalues(double *A, int n, double *re, double *im);

/* the GSL version this build runs on, e.g. "2.7.1" */
const char *arm_gsl_version(void);

#endif
