/* The trajectory table (trajectory.h). */
#include "trajectory.h"

#include <math.h>

#include "spatial.h"

int arm_trajectory_ncols(const ArmModel *m) {
  if (m->arm != ARM_ARM_PLANAR) return 1 + 2 * m->nq + 3 * m->nsec + 3 + m->np;
  return 4 * m->n + 7;
}

/* t, s_J_I, bx_J_I, by_J_I, their dots, s_J, kappa_J, phi_deg_J, tip_x, tip_y, tip_z, p_J_A */
static int spatial_columns(const ArmModel *m, char names[][24]) {
  int c = 0;
  snprintf(names[c++], 24, "t");
  static const char *const stem[2][3] = {{"s", "bx", "by"}, {"sdot", "bxdot", "bydot"}};
  for (int g = 0; g < 2; g++)
    for (int j = 0; j < m->nsec; j++)
      for (int i = 0; i < m->sec[j].n; i++)
        for (int v = 0; v < 3; v++) snprintf(names[c++], 24, "%s_%u_%u", stem[g][v], (unsigned char)(j + 1), (unsigned char)(i + 1));
  static const char *const shape[3] = {"s", "kappa", "phi_deg"};
  for (int j = 0; j < m->nsec; j++)
    for (int v = 0; v < 3; v++) snprintf(names[c++], 24, "%s_%u", shape[v], (unsigned char)(j + 1));
  static const char *const tip[3] = {"tip_x", "tip_y", "tip_z"};
  for (int v = 0; v < 3; v++) snprintf(names[c++], 24, "%s", tip[v]);
  for (int i = 0; i < m->np; i++) arm_pressure_name(m, i, names[c++], 24);
  return c;
}

int arm_trajectory_columns(const ArmModel *m, char names[][24], const char **ptrs) {
  int c = 0;
  if (m->arm != ARM_ARM_PLANAR) {
    c = spatial_columns(m, names);
    for (int i = 0; i < c; i++) ptrs[i] = names[i];
    return c;
  }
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
                        const double *p, double *row) {
  int c = 0;
  row[c++] = t;
  for (int i = 0; i < m->nq; i++) row[c++] = q[i];
  for (int i = 0; i < m->nq; i++) row[c++] = qd[i];
  if (m->arm != ARM_ARM_PLANAR) {
    ArmSectionShape sh[ARM_MAX_SECTIONS];
    arm_section_shapes(m, q, sh);
    for (int j = 0; j < m->nsec; j++) {
      row[c++] = sh[j].s;
      row[c++] = sh[j].kappa;
      row[c++] = sh[j].phi * 180.0 / M_PI;
    }
    for (int v = 0; v < 3; v++) row[c++] = sh[m->nsec - 1].tip[v];
    for (int i = 0; i < m->np; i++) row[c++] = p[i];
    return;
  }
  const double p1 = p[0], p2 = p[1];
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
  for (int c = 0; c < ncol; c++) fprintf(f, "%.12g%s", row[c], c + 1 < ncol ? "," : "\n");
}

void arm_trajectory_write_csv(FILE *f, const ArmModel *m, const double *rows, long nrows) {
  static char names[ARM_TRAJECTORY_MAX_COLS][24];
  const char *ptrs[ARM_TRAJECTORY_MAX_COLS];
  const int ncol = arm_trajectory_columns(m, names, ptrs);
  for (int c = 0; c < ncol; c++) fprintf(f, "%s%s", ptrs[c], c + 1 < ncol ? "," : "\n");
  for (long k = 0; k < nrows; k++) arm_trajectory_write_row(f, m, rows + (size_t)k * ncol);
}
