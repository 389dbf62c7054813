/* Steady states: Newton from the straight rest state, with pressure continuation. */
#include "equilibrium.h"

#include <stdio.h>
#include <string.h>

int arm_equilibrium(const ArmModel *m, ArmData *d, const double *p, const double *q_start,
                    double *q, ArmEquilibrium *info, ArmError *err) {
  const int nq = m->nq;
  const double pa = m->par.p_atm;
  double guess[ARM_MAX_Q], rest[ARM_MAX_Q], pf[ARM_MAX_PRESSURES];
  ArmError why = {0};
  int it = 0;
  info->iterations = 0;
  info->continuation = 1;
  arm_rest_state(m, rest);
  /* warm start, then the straight rest state */
  const double *starts[2] = {q_start, rest};
  for (int s = 0; s < 2; s++) {
    if (!starts[s]) continue;
    memcpy(guess, starts[s], sizeof(double) * (size_t)nq);
    if (arm_kinsol_solve(m, d, p, guess, &info->residual, &it, &why) == 0) {
      info->iterations += it;
      memcpy(q, guess, sizeof(double) * (size_t)nq);
      return 0;
    }
    info->iterations += it;
  }
  /* continuation: walk the pressures up from p_atm in ever finer steps */
  for (int steps = 4; steps <= 256; steps *= 4) {
    memcpy(guess, rest, sizeof(double) * (size_t)nq);
    int ok = 1;
    for (int k = 1; k <= steps && ok; k++) {
      const double f = (double)k / steps;
      for (int i = 0; i < m->np; i++) pf[i] = pa + f * (p[i] - pa);
      ok = arm_kinsol_solve(m, d, pf, guess,
                            &info->residual, &it, &why) == 0;
      info->iterations += it;
    }
    if (ok) {
      info->continuation = steps;
      memcpy(q, guess, sizeof(double) * (size_t)nq);
      return 0;
    }
  }
  arm_fail(err, why.field, "%s (after pressure continuation)", why.message);
  return -1;
}
