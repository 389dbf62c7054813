/* Piecewise-constant pressure schedules: CSV rows `t,p1,p2` (s, kPa absolute), a step
 * at each row; a spatial arm's rows are `t,p_1_1,p_1_2,...`, its np pressures in the
 * order of the pressure vector. '#' comments, blank lines and that header are allowed. */
#ifndef ARM_SCHEDULE_H
#define ARM_SCHEDULE_H

#include <stddef.h>

#include "model.h"

typedef struct ArmStep {
  double t;        /* s, when the step happens */
  double p[ARM_MAX_PRESSURES]; /* kPa absolute, from t on (the model's np) */
} ArmStep;

typedef struct ArmSchedule {
  ArmStep *steps;  /* malloc'd, times strictly increasing */
  int n;
} ArmSchedule;

#define ARM_SCHEDULE_MAX_ROWS 1000000

/* Parse text (NUL-terminated) with pressures checked against m's working range.
 * Returns -1 with "schedule line L: ..." in err on the first bad row. */
int arm_schedule_parse(const char *text, const ArmModel *m, ArmSchedule *out, ArmError *err);
int arm_schedule_load(const char *path, const ArmModel *m, ArmSchedule *out, ArmError *err);
void arm_schedule_free(ArmSchedule *s);

#endif
