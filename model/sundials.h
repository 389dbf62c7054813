/* SUNDIALS: CVODE integrates the dynamics, KINSOL solves the statics. The one file that
 * uses CVODE and KINSOL (linalg.c uses SUNDIALS' dense kernels alone). */
#ifndef ARM_SUNDIALS_H
#define ARM_SUNDIALS_H

#include "model.h"

/* Integrate from d->t to t_end (s) under the pressures in force; restarts the
 * integrator when they changed. Returns 0, or -1 with d->error set (d->failed = 1)
 * giving the time and SUNDIALS' reason. The data then hold the state at t_end (CVODE's
 * interpolant where its last step ended past it: rows cost no steps of their own). */
int arm_integrate(ArmData *d, double t_end);
/* Drop the integrator state, so that the next arm_integrate starts anew from (q, qd). */
void arm_integrator_restart(ArmData *d);

/* Counters of the integrator since its last (re)start. With d->profile set, where the
 * time inside arm_integrate went (s): CVODE's right-hand sides, the Newton matrices (M
 * and the inverse dynamics' differences; their right-hand side counted there, not in
 * time_rhs_s), their LU factorizations, the linear solves; the rest is CVODE's own. */
typedef struct ArmSolverStats {
  long steps, rhs_evals, jac_evals, lin_setups, newton_iters, error_test_fails, conv_fails;
  double time_rhs_s, time_jacobian_s, time_factor_s, time_solve_s, time_total_s;
} ArmSolverStats;
void arm_integrator_stats(const ArmData *d, ArmSolverStats *st);
/* Which SUNDIALS the build links, e.g. "SUNDIALS 6.4.1, built -O2 from source ..."
 * (benchmarks print it beside their figures) */
void arm_sundials_build(char *text, int text_sz);

/* One KINSOL Newton solve (line search) of Q(q, p) - dV/dq = 0 from q (in/out).
 * Returns 0 on convergence, with the residual max-norm and iterations; -1 otherwise
 * with KINSOL's reason in err. */
int arm_kinsol_solve(const ArmModel *m, ArmData *d, const double *p_kpa, double *q,
                     double *residual, int *iterations, ArmError *err);

#endif
