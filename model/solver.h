/* Internal to model/: the SUNDIALS-backed solvers (sundials.c). */
#ifndef ARM_SOLVER_H
#define ARM_SOLVER_H

#include "model.h"

#include <stdint.h>

/* Dense systems up to this order go to SUNDIALS' unblocked kernels (sundials_dense.h)
 * instead of GSL and OpenBLAS, whose fixed cost per call (a buffer taken under a mutex
 * for each triangular solve) outweighs the arithmetic of small systems. The crossover
 * of the step-response benchmark lies between 28 (N = 14, 6% faster here) and 32
 * (N = 16, 5% slower). linalg.c chooses; arrays are row major, as everywhere in model/. */
#define ARM_SMALL_DENSE 28
int arm_small_cholesky_solve(double *M, int n, double *b);  /* -1 if not positive definite */
int arm_small_lu_factor(double *A, int n, int64_t *piv);    /* -1 if singular */
void arm_small_lu_solve(const double *A, int n, const int64_t *piv, double *b);

/* One KINSOL Newton solve (line search) of Q(q, p) - dV/dq = 0 from q (in/out).
 * Returns 0 on convergence, with the residual max-norm and iterations; -1 otherwise
 * with KINSOL's reason in err. */
int arm_kinsol_solve(const ArmModel *m, ArmData *d, double p1_kpa, double p2_kpa, double *q,
                     double *residual, int *iterations, char *err, int err_sz);

#endif
