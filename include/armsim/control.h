/* armsim's C API: closed loops around the simulation (docs/control.md).
 *
 * A controller at a rate of its own reads the measured state (the tip with Gaussian
 * noise, seen a delay late) and sets the commanded pressures: the built-in "tip" law
 * (feed-forward from the inverse statics of the target plus a PI correction of the tip
 * error through the statics Jacobian's damped pseudo-inverse) or "shape" (the same on
 * the sections' shapes), or a callback of yours:
 *
 *   static int hold(void *ctx, double t, const double *q, const double *qd,
 *                   const double *tip, const double *p, double *p_cmd) {
 *     for (int i = 0; i < 9; i++) p_cmd[i] = 200;       // kPa
 *     return 0;                                          // nonzero stops the run
 *   }
 *   armsim_track_options o; armsim_track_options_default(&o);
 *   o.fn = hold;
 *   armsim_track(d, path_csv, &o, &rows, &nrows, &res, &e);
 */
#ifndef ARMSIM_CONTROL_H
#define ARMSIM_CONTROL_H

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A law: the measurement at t (s): q, qd (ncoords values each, the view's coordinates
 * and rates), tip_m (3: x, y, z, m, noisy as set), p_kpa (npressures: the chambers'
 * pressures); it writes p_cmd_kpa (npressures, kPa absolute; clamped to [p_min, p_max]
 * after). Nonzero stops the run (armsim_track then fails). */
typedef int (*armsim_controller_fn)(void *ctx, double t_s, const double *q, const double *qd, const double *tip_m,
                                    const double *p_kpa, double *p_cmd_kpa);

typedef struct armsim_track_options {
  const char *controller;     /* "tip" (default) | "shape"; the built-in law */
  double control_rate_hz;     /* ticks per second, (0, 10000] (default 100) */
  double sensor_noise_m;      /* std of the noise on each tip component, m (default 0) */
  double sensor_delay_s;      /* the measurement's age, s, [0, 10] (default 0) */
  unsigned long seed;         /* the noise's (default 1) */
  double kp, ki;              /* the PI's gains (defaults 0.2, 1 1/s) */
  double dt_s;                /* the rows' interval, s (default 0.01) */
  double rtol, atol;          /* CVODE's tolerances (defaults 1e-4, 1e-7) */
  armsim_controller_fn fn;    /* non-NULL: this law replaces the built-in one (controller
                               * then ignored: the path's kind sets the targets) */
  void *ctx;                  /* fn's */
  int from_state;             /* 0 (default): start at rest at p_atm, t = 0 (the steady
                               * state of every pressure at p_atm, the data's loads kept);
                               * 1: from the data's state and time as they are */
} armsim_track_options;

typedef struct armsim_track_result {
  double rms_error_m, max_error_m, final_error_m; /* |tip - target| over every tick */
  double rms_error_settled_m;                     /* over the ticks after the first second */
  long ticks;
} armsim_track_result;

void armsim_track_options_default(armsim_track_options *o);

/* The columns of armsim_track's rows: t, target_x, target_y, target_z, tip_x, tip_y,
 * tip_z, the commands (p1_cmd, p_cmd_J_A), the chambers' pressures (p1, p_J_A); name into buf */
int armsim_track_ncolumns(const armsim_model *m);
int armsim_track_column(const armsim_model *m, int i, char *buf, int buf_sz);

/* Run d from rest at p_atm (or, with from_state, from its state) to the path's last time under
 * the loop. path_csv: a path file's text (t,x,y,z rows; docs/control.md), opt NULL for
 * the defaults. *rows (may be NULL: no rows wanted) receives nrows x
 * armsim_track_ncolumns values every dt_s (armsim_free them); res may be NULL. */
int armsim_track(armsim_data *d, const char *path_csv, const armsim_track_options *opt, double **rows, long *nrows,
                 armsim_track_result *res, armsim_error *err);

#ifdef __cplusplus
}
#endif
#endif
