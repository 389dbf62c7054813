/* The trajectory `simulate` makes, for the CLI and the library alike: rows every dt from
 * the data's time up to t_end (and one at t_end), the schedule's steps taken exactly at
 * their times. */
#ifndef ARM_SIMULATE_H
#define ARM_SIMULATE_H

#include "schedule.h"
#include "trajectory.h"

#define ARM_SIMULATE_MAX_ROWS 1e7

/* the rows from t0 to t_end (s) every dt: floor((t_end - t0) / dt) + 1, and one more at
 * t_end when dt does not divide the span; -1 with err (the field "--dt") past
 * ARM_SIMULATE_MAX_ROWS */
long arm_simulate_nrows(double t0, double t_end, double dt, ArmError *err);

/* After row k is in rows (k + 1 of them complete): 0 to go on, else stop (the run then
 * fails with d->error as the hook left it) */
typedef int (*ArmRowHook)(ArmData *d, long k, void *ctx);

/* Integrate d from its time t0, writing nrows rows (arm_trajectory_ncols values each)
 * at t0 + k dt (the last at t_end) into rows, applying sched's steps (may be NULL).
 * Returns the rows complete: nrows, or fewer when the integration failed (d->failed,
 * d->error) or the hook stopped it. */
long arm_simulate(ArmData *d, const ArmSchedule *sched, double t_end, double dt, long nrows, double *rows,
                  ArmRowHook hook, void *ctx);

#endif
