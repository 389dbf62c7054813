/* Piecewise-constant input schedules: CSV rows `t,p1,p2` (s, kPa absolute), a step at
 * each row; a spatial arm's rows are `t,p_1_1,p_1_2,...`, its np pressures in the order
 * of the pressure vector. '#' comments, blank lines and that header are allowed.
 *
 * Loads are scheduled the same way: after the pressures, columns named by the header
 * `fx_K`, `fy_K`, `fz_K` (N) and `tx_K`, `ty_K`, `tz_K` (N m), K a module 1..N over the
 * arm or `tip`: a load in the base frame at that module's tip, each row's in force from
 * its t on, after the model's own loads (the document's and the CLI's). */
#ifndef ARM_SCHEDULE_H
#define ARM_SCHEDULE_H

#include <stddef.h>

#include "model.h"

typedef struct ArmStep {
  double t;        /* s, when the step happens */
  double p[ARM_MAX_PRESSURES]; /* kPa absolute, from t on (the model's np) */
} ArmStep;

#define ARM_SCHEDULE_MAX_LOAD_COLUMNS (6 * ARM_MAX_LOADS)

typedef struct ArmSchedule {
  ArmStep *steps;  /* malloc'd, times strictly increasing */
  int n;
  /* the load columns: each one's load (index into the row's loads) and component
   * (0..5: fx, fy, fz, tx, ty, tz); the loads' modules (0: the tip) */
  int ncols, nloads;
  unsigned char col_load[ARM_SCHEDULE_MAX_LOAD_COLUMNS], col_comp[ARM_SCHEDULE_MAX_LOAD_COLUMNS];
  int load_module[ARM_MAX_LOADS];
  double *values;  /* malloc'd, n x ncols (NULL without load columns) */
} ArmSchedule;

#define ARM_SCHEDULE_MAX_ROWS 1000000

/* Parse text (NUL-terminated) with pressures checked against m's working range and loads
 * against the arm. Returns -1 with "schedule line L: ..." in err on the first bad row. */
int arm_schedule_parse(const char *text, const ArmModel *m, ArmSchedule *out, ArmError *err);
int arm_schedule_load(const char *path, const ArmModel *m, ArmSchedule *out, ArmError *err);
void arm_schedule_free(ArmSchedule *s);

/* Row k's inputs into d: its pressures, and the model's loads followed by its own */
void arm_schedule_apply(const ArmSchedule *s, int k, ArmData *d);

#endif
