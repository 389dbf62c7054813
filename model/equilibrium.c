/* Steady states: Newton from the straight rest state, with pressure continuation. */
#include "equilibrium.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* the arm let go from its straight rest state under p and d's loads, integrated until it
 * is still (every rate below 1e-6, checked each 0.5 s, at most 120 s): its state into q */
static int relax(const ArmModel *m, const ArmData *d, const double *p, double *q) {
  ArmData *r = arm_data_create(m);
  ArmError err = {0};
  if (!r || arm_data_set_pressure_vector(r, p, m->np, &err) || arm_data_set_loads(r, d->loads, d->nloads, &err)) {
    arm_data_free(r);
    return -1;
  }
  /* d's world: its obstacles, and its objects held where they are (a steady state's) */
  memcpy(r->obstacles, d->obstacles, sizeof r->obstacles);
  r->nobstacles = d->nobstacles;
  memcpy(r->obj, d->obj, sizeof r->obj);
  r->hold_objects = 1;
  int still = 0;
  for (int k = 1; k <= 240 && !still; k++) {
    if (arm_integrate(r, 0.5 * k)) break;
    still = 1;
    for (int i = 0; i < m->nq && still; i++) still = fabs(r->qd[i]) < 1e-6;
  }
  if (still) memcpy(q, r->q, sizeof(double) * (size_t)m->nq);
  arm_data_free(r);
  return still ? 0 : -1;
}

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
  /* among obstacles the residual has kinks where points touch, and Newton can stall on
   * them: let the arm settle there by its own dynamics (dampers and friction in), then
   * solve from where it came to rest */
  const int contact = m->contact || d->nobstacles > 0; /* the data's own, if placed later */
  if (contact && relax(m, d, p, guess) == 0 && arm_kinsol_solve(m, d, p, guess, &info->residual, &it, &why) == 0) {
    info->iterations += it;
    info->continuation = 0;
    memcpy(q, guess, sizeof(double) * (size_t)nq);
    return 0;
  }
  arm_fail(err, why.field, "%s (after pressure continuation%s)", why.message, contact ? " and settling" : "");
  return -1;
}
