/* Steady states: KINSOL's Newton from the straight rest state (or a warm start), with
 * pressure continuation when a direct solve fails. */
#ifndef ARM_EQUILIBRIUM_H
#define ARM_EQUILIBRIUM_H

#include "damping.h"
#include "sundials.h"

typedef struct ArmEquilibrium {
  double residual;     /* max-norm of Q - dV/dq at the solution, N (or N m) */
  int iterations;      /* Newton iterations, summed over continuation steps */
  int continuation;    /* pressure continuation steps used (1 = direct solve) */
} ArmEquilibrium;

/* Steady state for (p1, p2), from the straight rest state, with pressure continuation
 * when the direct solve fails. Writes q (nq). Returns 0, or -1 with err filled. If
 * q_start is non-NULL it is tried first as the initial guess (warm start). */
int arm_equilibrium(const ArmModel *m, ArmData *d, const double *p_kpa,
                    const double *q_start, double *q, ArmEquilibrium *info, ArmError *err);

#endif
