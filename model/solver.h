/* Internal to model/: the SUNDIALS-backed solvers (sundials.c). */
#ifndef ARM_SOLVER_H
#define ARM_SOLVER_H

#include "model.h"

/* One KINSOL Newton solve (line search) of Q(q, p) - dV/dq = 0 from q (in/out).
 * Returns 0 on convergence, with the residual max-norm and iterations; -1 otherwise
 * with KINSOL's reason in err. */
int arm_kinsol_solve(const ArmModel *m, ArmData *d, double p1_kpa, double p2_kpa, double *q,
                     double *residual, int *iterations, char *err, int err_sz);

#endif
