/* The trajectory table (trajectory.h). */
#include "trajectory.h"

#include <math.h>

int arm_trajectory_ncols(const ArmModel *m) { return 4 * m->n + 7; }

int arm_trajectory_columns(const ArmModel *m, char names[][24], const char **ptrs) {
  int c = 0;
  snprintf(names[c++], 24, "t");
  static const char *const stem[4] = {"s", "theta", "sdot", "thetadot"};
  for (int g = 0; g < 4; g++)
    for (int i = 0; i < m->n; i++) snprintf(names[c++], 24, "%s%d", stem[g], i + 1);
  static const char *const tail[6] = {"s", "theta_deg", "tip_x", "tip_z", "p1", "p2"};
  for (int i = 0; i < 6; i++) snprintf(names[c++], 24, "%s", tail[i]);
  for (int i = 0; i < c; i++) ptrs[i] = names[i];
  return c;
}

void arm_trajectory_row(const ArmModel *m, double t, const double *q, const double *qd,
                        double p1, double p2, double *row) {
  int c = 0;
  row[c++] = t;
  for (int i = 0; i < m->nq; i++) row[c++] = q[i];
  for (int i = 0; i < m->nq; i++) row[c++] = qd[i];
  const ArmShape sh = arm_shape(m, q);
  row[c++] = sh.s;
  row[c++] = sh.theta * 180.0 / M_PI;
  row[c++] = sh.tip[0];
  row[c++] = sh.tip[1];
  row[c++] = p1;
  row[c++] = p2;
}

void arm_trajectory_write_row(FILE *f, const ArmModel *m, const double *row) {
  const int ncol = arm_trajectory_ncols(m);
  for (int c = 0; c < ncol; c++) fprintf(f, "%.10g%s", row[c], c + 1 < ncol ? "," : "\n");
}

void arm_trajectory_write_csv(FILE *f, const ArmModel *m, const double *rows, long nrows) {
  static char names[ARM_TRAJECTORY_MAX_COLS][24];
  const char *ptrs[ARM_TRAJECTORY_MAX_COLS];
  const int ncol = arm_trajectory_columns(m, names, ptrs);
  for (int c = 0; c < ncol; c++) fprintf(f, "%s%s", ptrs[c], c + 1 < ncol ? "," : "\n");
  for (long k = 0; k < nrows; k++) arm_trajectory_write_row(f, m, rows + (size_t)k * ncol);
}
