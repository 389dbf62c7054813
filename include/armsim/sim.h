/* armsim's C API: time stepping, steady states and the analyses on them.
 *
 * A step response with a pressure change, printing the tip (examples/step_response.c):
 *
 *   armsim_data *d = armsim_data_create(m, &e);
 *   double p[2] = {250, 150};                          // kPa absolute
 *   armsim_data_set_pressures(d, p, 2, &e);
 *   for (int k = 1; k <= 100; k++) {
 *     if (armsim_step(d, 0.01, &e)) break;             // 10 ms
 *     double tip[3]; armsim_data_tip(d, tip);
 *   }
 *
 * Stepping continues CVODE's integration; a change of pressures, loads or state
 * restarts it at the data's time. */
#ifndef ARMSIM_SIM_H
#define ARMSIM_SIM_H

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* --- dynamics (one data, one thread) --- */

/* Integrate from the data's time to t_end (s) under the pressures and loads in force.
 * -1 (the data then marked failed until reset or a new state) with the time and
 * SUNDIALS' reason. */
int armsim_integrate(armsim_data *d, double t_end_s, armsim_error *err);
/* armsim_integrate to the data's time + dt (s) */
int armsim_step(armsim_data *d, double dt_s, armsim_error *err);
/* Step n data of one model by dt each (n >= 1), on `threads` threads (0: one per
 * core), each thread a contiguous run of them; pressures[i * np ..] (NULL: keep each
 * data's) are set first. Returns the number that failed; errs (n of them, may be NULL) holds each
 * one's error ("" for those that stepped). */
int armsim_step_many(armsim_data *const *d, int n, const double *pressures_kpa, double dt_s, int threads,
                     armsim_error *errs);

/* A trajectory, as `armsim simulate` makes it: from the data's state, rows every dt
 * (s) up to t_end (and one at t_end), under the data's pressures; schedule_csv (NULL:
 * none) a schedule file's text (t, then pressure and load columns: docs/cli.md).
 * *rows receives nrows x ncolumns values (armsim_free them), *nrows their count. */
int armsim_simulate(armsim_data *d, double t_end_s, double dt_s, const char *schedule_csv, double **rows,
                    long *nrows, armsim_error *err);

/* --- statics (a model; scratch of its own: any thread) --- */

typedef struct armsim_equilibrium_info {
  double residual;    /* max-norm of the generalized force balance, N (or N m) */
  int iterations;     /* Newton iterations */
  int continuation;   /* pressure continuation steps (1: a direct solve) */
} armsim_equilibrium_info;

/* The steady state at pressures p (kPa, npressures) into q (ncoords), from q_start
 * (NULL: the straight rest state); info may be NULL. */
int armsim_equilibrium(const armsim_model *m, const double *p_kpa, int np, const double *q_start, double *q,
                       armsim_equilibrium_info *info, armsim_error *err);
/* the same as `armsim equilibrium --format json` prints it */
char *armsim_equilibrium_json(const armsim_model *m, const double *p_kpa, int np, armsim_error *err);

/* Inverse statics, as `armsim inverse --format json` answers: the equilibrium document
 * at the pressures found (the planar arm's bend form: {p1, p2, s, theta_deg, tip,
 * reachable}). A target out of reach is an error naming the nearest shape reached.
 *   tip      the arm's tip at (x, y, z) m, from every pressure (`--tip X,Y,Z`); when
 *            there are more pressures than 3, the least sum of (p - p_atm)^2
 *   section  section J's (1-based) arc length s (m), curvature kappa (1/m) and bend
 *            direction phi (deg), from its own pressures (`--s --kappa --phi --section`)
 *   bend     an arm of two pressures: arc length s (m), bend theta (deg) (`--s --theta`) */
char *armsim_inverse_tip_json(const armsim_model *m, const double tip_m[3], armsim_error *err);
char *armsim_inverse_section_json(const armsim_model *m, int section, double s_m, double kappa_per_m,
                                  double phi_deg, armsim_error *err);
char *armsim_inverse_bend_json(const armsim_model *m, double s_m, double theta_deg, armsim_error *err);

/* Modes of the dynamics linearized at the steady state of p, as `armsim modes
 * --format json` prints them. */
char *armsim_modes_json(const armsim_model *m, const double *p_kpa, int np, armsim_error *err);

#ifdef __cplusplus
}
#endif
#endif
