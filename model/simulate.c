/* The trajectory table's rows, integrated (simulate.h) */
#include "simulate.h"

#include <math.h>
#include <stdio.h>

#include "sundials.h"

long arm_simulate_nrows(double t0, double t_end, double dt, ArmError *err) {
  const double span = t_end - t0, steps = floor(span / dt * (1 + 1e-12));
  if (!(steps <= ARM_SIMULATE_MAX_ROWS))
    return arm_fail(err, "--dt", "--dt: %g s gives %.0f rows over %g s; at most 1e7", dt, steps, span);
  return (long)steps + 1 + (steps * dt < span * (1 - 1e-12));
}

long arm_simulate(ArmData *d, const ArmSchedule *sched, double t_end, double dt, long nrows, double *rows,
                  ArmRowHook hook, void *ctx) {
  const ArmModel *m = d->m;
  const int ncol = arm_trajectory_ncols(m);
  const double t0 = d->t;
  int next = 0;
  while (sched && next < sched->n && sched->steps[next].t < t0) next++; /* steps already past */
  long k = 0;
  for (; k < nrows; k++) {
    const double t = k == nrows - 1 ? t_end : t0 + k * dt;
    /* steps at or before this row: stop exactly at each, then switch */
    while (sched && next < sched->n && sched->steps[next].t <= t) {
      if (arm_integrate(d, sched->steps[next].t)) break;
      arm_schedule_apply(sched, next, d);
      next++;
    }
    if (d->failed || arm_integrate(d, t)) break;
    arm_trajectory_row(m, d, d->t, d->q, d->qd, d->p, rows + (size_t)k * ncol);
    if (hook && hook(d, k, ctx)) break;
  }
  return k;
}
