/* Piecewise-constant pressure schedules: CSV rows `t,p1,p2` (s, kPa absolute), a step
 * at each row. '#' comments, blank lines and a `t,p1,p2` header are allowed. */
#ifndef ARM_SCHEDULE_H
#define ARM_SCHEDULE_H

#include <stddef.h>

#include "model.h"

typedef struct ArmStep {
  double t;        /* s, when the step happens */
  double p1, p2;   /* kPa absolute, from t on */
} ArmStep;

typedef struct ArmSchedule {
  ArmStep *steps;  /* malloc'd, times strictly increasing */
  int n;
} ArmSchedule;

#define ARM_SCHEDULE_MAX_ROWS 1000000

/* Parse text (NUL-terminated) with pressures checked against m's working range.
 * Returns -1 with "schedule line L: ..." in err on the first bad row. */
int arm_schedule_parse(const char *text, const ArmModel *m, ArmSchedule *out, char *err,
                       int err_sz);
int arm_schedule_load(const char *path, const ArmModel *m, ArmSchedule *out, char *err,
                      int err_sz);
void arm_schedule_free(ArmSchedule *s);

/* The next line of *text (which moves past it) into line, trimmed: a pointer into line,
 * or NULL at the end of the text; *too_long is set for a line of line_sz or more
 * characters. Blank lines and '#' comments come back as "". */
char *arm_csv_next_line(const char **text, char *line, size_t line_sz, int *too_long);

/* Split a CSV line in place into exactly n trimmed fields; -1 on another count. */
int arm_csv_fields(char *line, char **fields, int n);

#endif
