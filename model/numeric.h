/* Nonlinear least squares, eigenvalues, random numbers and statistics (GSL, numeric.c).
 * Row-major arrays. */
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

/* The lower Cholesky factor L (L L^T = A) of a symmetric positive definite n x n A, in
 * place (above the diagonal zeroed). -1 when A is not positive definite. */
int arm_cholesky(double *A, int n);
/* n standard normal deviates (gsl_ran_gaussian) from a generator of its own, GSL's
 * MT19937 seeded with seed (its low 32 bits; 0 is MT19937's default seed 4357): the same
 * seed, the same numbers. 0, or -1 out of memory. */
int arm_gaussians(unsigned long seed, double *z, int n);
/* A generator kept across calls (GSL's MT19937, seeded as arm_gaussians): a loop's
 * noise drawn one at a time with no allocation per draw. NULL out of memory. */
typedef struct ArmRng ArmRng;
ArmRng *arm_rng_create(unsigned long seed);
void arm_rng_seed(ArmRng *r, unsigned long seed);
double arm_rng_gaussian(ArmRng *r); /* one standard normal deviate */
void arm_rng_free(ArmRng *r);
/* ascending sort in place; the f-quantile (0..1) of sorted data, interpolated
 * (gsl_stats_quantile_from_sorted_data); the arithmetic mean */
void arm_sort(double *v, size_t n);
double arm_quantile_sorted(const double *sorted, size_t n, double f);
double arm_mean(const double *v, size_t n);

/* the GSL version this build runs on, e.g. "2.7.1" */
const char *arm_gsl_version(void);

#endif
