/* Closed loops around the simulation: a controller that, at a rate of its own, reads
 * the measured state of a run and sets the commanded pressures.
 *
 * Built in (docs/control.md has the laws and the gains' reasons):
 *   tip    feed-forward from the inverse statics of the target tip (a bounded
 *          Gauss-Newton of its own, warm-started knot to knot: arm_inverse_reach
 *          starts each solve from rest), plus a PI correction of the measured tip's error through the statics
 *          Jacobian J = d tip / d p at the feed-forward point:
 *            p_cmd = clamp(p_ff(t) + J^+ (Kp e + Ki int e), p_min, p_max)
 *          J^+ the damped least-squares pseudo-inverse J^T (J J^T + lambda^2 I)^-1.
 *   shape  the same loop on the sections' shapes instead of the tip: the planar arm's
 *          (s, theta), each spatial section's (s, theta cos phi, theta sin phi) (its
 *          summed bend vector: no singularity at theta = 0, where phi has none). Its
 *          targets are the shapes of the feed-forward's steady states of a tip path,
 *          or given (arm_controller_create_shape).
 * The feed-forward and the Jacobians are computed ahead at knots along the path (every
 * ARM_CONTROL_KNOT_S of path time, each inverse warm-started from the previous knot's)
 * and interpolated linearly between them: a tick costs no solve.
 *
 * Commands saturate at [p_min, p_max]; the integral then stops growing (conditional
 * integration, the anti-windup), so an unreachable target ends at the limits, not in a
 * failure.
 *
 * The measurement: the data's tip (and q, qd, p), with Gaussian noise of a set standard
 * deviation (m) on each tip component (GSL's MT19937, a fixed seed: runs repeat), seen
 * a set delay late (a ring of the past ticks' measurements, sized when the delay is set;
 * before the first tick's time plus the delay, the first tick's measurement). The shape
 * loop reads its shapes from q, without noise.
 *
 * Nothing allocates per tick. A controller belongs to one thread at a time. */
#ifndef ARM_CONTROL_H
#define ARM_CONTROL_H

#include "analysis.h"

typedef struct ArmController ArmController;

/* the built-in laws' gains, the one place they are set (docs/control.md says why):
 * kp, ki (1/s) and the pseudo-inverse's damping lambda (m/kPa) */
#define ARM_CONTROL_KP 0.2
#define ARM_CONTROL_KI 1.0
#define ARM_CONTROL_LAMBDA 2e-6
#define ARM_CONTROL_KNOT_S 0.1        /* s of path time between feed-forward knots */
#define ARM_CONTROL_MAX_ROWS 100000   /* a path's rows */
#define ARM_CONTROL_MAX_T_S 3600.0    /* s, a path's last time */
#define ARM_CONTROL_MAX_DELAY_S 10.0  /* s, the sensor's delay */
#define ARM_CONTROL_MAX_RATE_HZ 10000.0
#define ARM_CONTROL_MAX_Y 24          /* the measured vector: 3 (tip) | 3 per section */

/* A controller of kind "tip" or "shape" following path (nrows rows of 4: t (s), x, y,
 * z (m, base frame); times increasing from >= 0; the planar arm's y 0), at rate_hz. Does
 * the feed-forward precomputation (inverse statics at every knot: may take a while,
 * about 10 ms a knot on Octarm; callers run it off their hot thread). A knot out of
 * reach takes the nearest reachable pressures (no failure). NULL with err naming the
 * field ("path", "rate", "controller") and its range. */
ArmController *arm_controller_create(const ArmModel *m, const char *kind, const double *path, int nrows,
                                     double rate_hz, ArmError *err);
/* A "shape" controller following given shapes: nrows rows of 1 + ny values, t (s) then
 * per section its target: the planar arm's s (m), theta (rad); else each section's s
 * (m), kappa (1/m), phi (rad). ny = arm_controller_shape_columns(m) - 1. */
ArmController *arm_controller_create_shape(const ArmModel *m, const double *path, int nrows, double rate_hz,
                                           ArmError *err);
int arm_controller_shape_columns(const ArmModel *m);
void arm_controller_free(ArmController *c);

/* One tick at time t (s, >= the last tick's): reads d's state as the measurement (noise
 * and delay as configured), writes the commanded pressures (kPa, m->np, within [p_min,
 * p_max]) into p_cmd and the target tip now (m, 3: x, y, z) into target (may be NULL).
 * It does NOT set them on d: the caller does (arm_data_set_pressure_vector), so a page
 * or a test may look first. 0, or -1 with err (a non-finite state). */
int arm_controller_tick(ArmController *c, ArmData *d, double t, double *p_cmd, double *target, ArmError *err);
/* Back to before the first tick (the integral, the ring, the noise's seed), keeping the
 * path, gains, noise and delay. */
void arm_controller_reset(ArmController *c);

/* Gains (default: docs/control.md): kp (1/s... dimensionless: m of tip error to m of
 * correction), ki (1/s), lambda (m/kPa, the pseudo-inverse's damping). -1 when negative
 * or not finite. */
int arm_controller_set_gains(ArmController *c, double kp, double ki, double lambda, ArmError *err);
void arm_controller_gains(const ArmController *c, double *kp, double *ki, double *lambda);
/* The sensor: noise_m (standard deviation, m, on each tip component, >= 0), delay_s (s,
 * in [0, ARM_CONTROL_MAX_DELAY_S]), the noise's seed. Allocates the delay ring (here, not
 * per tick). -1 with err naming "sensor-noise" / "sensor-delay". */
int arm_controller_set_sensor(ArmController *c, double noise_m, double delay_s, unsigned long seed,
                              ArmError *err);
/* the path's last time (s); the rate (Hz); the feed-forward knots' count */
double arm_controller_t_end(const ArmController *c);
double arm_controller_rate(const ArmController *c);
int arm_controller_knots(const ArmController *c);
/* The feed-forward at t (s): pressures (np, kPa), target tip (3, m); what the loop adds
 * its correction to. */
void arm_controller_feedforward(const ArmController *c, double t, double *p_ff, double *target);

/* A law in place of the built-in one: at each tick, the measurement (delayed, noisy as
 * configured) q, qd (nq), tip (3, m), p (np, kPa: the chambers'), and it writes
 * p_cmd (np, kPa; clamped to the range after). Nonzero stops the run. */
typedef int (*ArmControlFn)(void *ctx, double t_s, const double *q, const double *qd, const double *tip_m,
                            const double *p_kpa, double *p_cmd_kpa);
void arm_controller_set_law(ArmController *c, ArmControlFn fn, void *ctx);

/* --- path files ---
 * CSV text with a header: t,x,y,z (s, m: a tip path), or a shape path, the planar arm's
 * t,s,theta_deg and the others' t,s_1,kappa_1,phi_deg_1,...,s_S,kappa_S,phi_deg_S (s, m,
 * 1/m, deg). Blank lines and '#' comments skipped. On success *rows (malloc'd: free it)
 * holds nrows rows of ncols values in the units arm_controller_create(_shape) takes
 * (deg turned to rad), *shape 1 for a shape path. -1 with err naming the line and
 * column ("path line 4, column y: ...") and the range. */
int arm_control_path_parse(const ArmModel *m, const char *text, double **rows, int *nrows, int *ncols,
                           int *shape, ArmError *err);
/* A controller from a parsed path: kind "tip" wants a tip path; "shape" either (a tip
 * path's shapes are its steady states'). */
ArmController *arm_controller_from_path(const ArmModel *m, const char *kind, const double *rows, int nrows,
                                        int ncols, int shape, double rate_hz, ArmError *err);

/* --- the loop runner --- */

/* The tracking errors of a run: |tip - target| (m) over every tick */
typedef struct ArmTrackStats {
  double rms_error_m, max_error_m, final_error_m;
  double rms_error_settled_m; /* over the ticks after the first ARM_TRACK_SETTLE_S */
  long ticks;
} ArmTrackStats;
#define ARM_TRACK_SETTLE_S 1.0

/* The columns of arm_track's rows: t, target_x, target_y, target_z, tip_x, tip_y,
 * tip_z, then the commanded pressures (simulate's names: p1_cmd, p_cmd_J_A), then the
 * chambers' pressures (the view's names) */
int arm_track_ncols(const ArmModel *m);
void arm_track_column(const ArmModel *m, int i, char *name, size_t name_sz);
/* rows from t0 to t_end every dt: the count (arm_simulate_nrows's rule) */
long arm_track_nrows(double t_end, double dt, ArmError *err);

/* d at rest at p_atm, where a track starts: t = 0, every command and chamber at p_atm,
 * the arm at its steady state there (hanging under gravity and the data's loads), at
 * rest, the integrator to start anew. 0, or -1 with err (the steady state's solver). */
int arm_track_start(const ArmModel *m, ArmData *d, ArmError *err);

/* Run d (at rest at p_atm or wherever it is, its time t0 = d->t, normally 0) under c to
 * the path's last time: a tick every 1 / rate s (the commands set with
 * arm_data_set_pressure_vector, held until the next), rows (may be NULL; nrows of
 * arm_track_ncols values, nrows = arm_track_nrows(t_end, dt)) every dt. stats may be
 * NULL. 0, or -1 with err (an integration failure, a law that stopped it). */
int arm_track(ArmController *c, ArmData *d, double dt, double *rows, long nrows, ArmTrackStats *stats,
              ArmError *err);

#endif
