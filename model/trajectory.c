/* The trajectory table (trajectory.h): its columns from the model's view. */
#include "trajectory.h"
#include "supply.h"

#include <math.h>
#include <string.h>

int arm_trajectory_ncols(const ArmModel *m) {
  return 1 + 2 * m->view.ncoord + m->view.nread + m->np + arm_supply_states(m) + (m->contact ? 1 + m->nsec : 0) + 7 * m->nobj + 2;
}

int arm_trajectory_columns(const ArmModel *m, char names[][24], const char **ptrs) {
  const ArmView *v = &m->view;
  int c = 0;
  snprintf(names[c++], 24, "t");
  for (int u = 0; u < v->ncoord; u++) snprintf(names[c++], 24, "%s", v->coord[u].name);
  for (int u = 0; u < v->ncoord; u++) snprintf(names[c++], 24, "%s", v->coord[u].rate);
  for (int r = 0; r < v->nread; r++) snprintf(names[c++], 24, "%s", v->read[r].name);
  for (int i = 0; i < m->np; i++) snprintf(names[c++], 24, "%s", v->pressure[i]);
  for (int i = 0; i < arm_supply_states(m); i++) arm_pressure_cmd_name(m, i, names[c++], 24);
  if (m->contact) {
    snprintf(names[c++], 24, "contact_count");
    for (int j = 0; j < m->nsec && j < ARM_MAX_SECTIONS; j++) snprintf(names[c++], 24, "contact_force_%d", (j + 1) % 100);
  }
  static const char *const pose[7] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  for (int i = 0; i < m->nobj; i++)
    for (int a = 0; a < 7; a++) snprintf(names[c++], 24, "object_%d_%s", i + 1, pose[a]);
  snprintf(names[c++], 24, "energy");
  snprintf(names[c++], 24, "dissipated");
  for (int i = 0; i < c; i++) ptrs[i] = names[i];
  return c;
}

void arm_trajectory_row(const ArmModel *m, ArmData *d, double t, const double *q, const double *qd,
                        const double *p, double *row) {
  const int nc = m->view.ncoord;
  row[0] = t;
  arm_q_to_view(m, q, row + 1);
  arm_q_to_view(m, qd, row + 1 + nc);
  arm_readouts(m, q, row + 1 + 2 * nc);
  double *r = row + 1 + 2 * nc + m->view.nread;
  memcpy(r, p, sizeof(double) * (size_t)m->np);
  r += m->np;
  memcpy(r, d->p_cmd, sizeof(double) * (size_t)arm_supply_states(m)); /* the commands (valve) */
  r += arm_supply_states(m);
  if (m->contact) {
    r[0] = arm_contact_totals(m, d, q, qd, r + 1, NULL, 0);
    r += 1 + m->nsec;
  }
  r += arm_object_poses(d, r) * 7;
  r[0] = arm_energy(m, d, q, qd, p);
  r[1] = d->dissipated;
}

void arm_trajectory_write_row(FILE *f, const ArmModel *m, const double *row) {
  arm_csv_write_values(f, row, arm_trajectory_ncols(m));
}

void arm_trajectory_write_header(FILE *f, const ArmModel *m) {
  char names[ARM_TRAJECTORY_MAX_COLS][24];
  const char *ptrs[ARM_TRAJECTORY_MAX_COLS];
  const int ncol = arm_trajectory_columns(m, names, ptrs);
  for (int c = 0; c < ncol; c++) fprintf(f, "%s%s", ptrs[c], c + 1 < ncol ? "," : "\n");
}

void arm_trajectory_write_csv(FILE *f, const ArmModel *m, const double *rows, long nrows) {
  arm_trajectory_write_header(f, m);
  const int ncol = arm_trajectory_ncols(m);
  for (long k = 0; k < nrows; k++) arm_trajectory_write_row(f, m, rows + (size_t)k * ncol);
}
