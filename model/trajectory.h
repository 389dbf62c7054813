/* The trajectory table that `simulate` prints and the server's trajectory.csv serves:
 * one layout, one writer, its names the model's view (model.h): t (s), the coordinates
 * (m, rad), their rates (m/s, rad/s), the readouts, the pressures (kPa absolute).
 * The planar arm: t, s1..sN, theta1..thetaN, sdot1..sdotN, thetadot1..thetadotN, s (m),
 * theta_deg, tip_x, tip_z (m), p1, p2. Any other: t, s_J_I, bx_J_I, by_J_I (section J,
 * module I, 1-based), sdot_J_I, bxdot_J_I, bydot_J_I, then per section s_J (m), kappa_J
 * (1/m), phi_deg_J, then tip_x, tip_y, tip_z (m), then the pressures p_J_A (in the
 * chambers), and under supply valve the commands beside them, p_cmd_J_A (the planar
 * arm's p1_cmd, p2_cmd; under supply ideal they are p_J_A itself). An arm with
 * obstacles or objects then has contact_count (the touching points) and contact_force_J
 * (N, the magnitude of the contacts' total force on section J); one with objects each
 * one's pose object_K_x, _y, _z (m) and object_K_qw, _qx, _qy, _qz; every arm ends with
 * energy (J, arm_energy: T + V - W and the contacts' springs) and dissipated (J, what
 * the dampers and friction have taken since t = 0). The state is the data's own (the
 * objects' poses and the dissipated energy are read from d). */
#ifndef ARM_TRAJECTORY_H
#define ARM_TRAJECTORY_H

#include <stdio.h>

#include "model.h"

#define ARM_TRAJECTORY_MAX_COLS \
  (1 + 2 * ARM_MAX_COORD_NAMES + ARM_MAX_READOUTS + 2 * ARM_MAX_PRESSURES + 1 + ARM_MAX_SECTIONS + 7 * ARM_MAX_OBJECTS + 2)

/* the number of columns for m */
int arm_trajectory_ncols(const ArmModel *m);
/* the column names: names[i] (24 characters each) and ptrs[i] pointing at them; the count */
int arm_trajectory_columns(const ArmModel *m, char names[][24], const char **ptrs);
/* one row (arm_trajectory_ncols values) of the state at t under pressures (kPa); d is
 * scratch for the contacts' columns (the data's bodies; unused without obstacles) */
void arm_trajectory_row(const ArmModel *m, ArmData *d, double t, const double *q, const double *qd,
                        const double *p_kpa, double *row);

/* the header line, then nrows rows of ncols values, as CSV (12 significant digits) */
void arm_trajectory_write_csv(FILE *f, const ArmModel *m, const double *rows, long nrows);
/* one row of the table, as a CSV line */
void arm_trajectory_write_row(FILE *f, const ArmModel *m, const double *row);
/* the header line alone (the columns' names) */
void arm_trajectory_write_header(FILE *f, const ArmModel *m);

#endif
