/* Analyses built on the steady state: inverse statics, the reachable workspace and
 * modal analysis. */
#ifndef ARM_ANALYSIS_H
#define ARM_ANALYSIS_H

#include "equilibrium.h"

/* --- inverse statics --- */

/* Pressures in [p_min, p_max] whose steady state has total arc length s_target (m) and
 * bend theta_target (rad). Returns 0 when reached (within 1e-6 m and 1e-5 rad), 1 when
 * unreachable: p1, p2 and reached are then the nearest reachable shape (in the
 * calibration scales), -1 on a solver failure. q (nq) receives the steady state. */
int arm_inverse(const ArmModel *m, ArmData *d, double s_target, double theta_target,
                double *p1, double *p2, double *q, ArmShape *reached, ArmError *err);

/* Pressures (kPa) whose steady state puts the arm where wanted. section = -1:
 * the arm's tip at target (x, y, z, m), from all np pressures; section = J (0-based):
 * that section's shape, target = (s (m), theta cos phi, theta sin phi (rad)), its
 * summed bend vector, from its own pressures, the others held at p's values. When
 * there are more pressures than targets (Octarm's 9 for a tip), the one of least sum of
 * (p - p_atm)^2 (weighted into the least squares, the weight taken down to 1e-4).
 * p (np) holds the held pressures on entry and the answer on return. Returns 0 when
 * reached (tip within 0.1 mm; section within 1e-6 m and 1e-5 rad), 1 when not (p, q
 * and reached then the nearest found), -1 on a solver failure. reached: as target. */
int arm_inverse_reach(const ArmModel *m, ArmData *d, int section, const double *target, double *p,
                      double *q, double *reached, ArmError *err);

/* --- workspace --- */

/* Steady states over a grid of G values of every pressure across [p_min, p_max] (G^np
 * of them, at most ARM_SWEEP_MAX_POINTS). Rows of arm_sweep_columns values: the
 * pressures (kPa), then the view's readouts (m->view.read: the planar arm's s,
 * theta_deg, tip_x, tip_z; the others' s_J, kappa_J, phi_deg_J, tip_x, tip_y, tip_z), in
 * lexicographic order of the pressures' grid indices (the last fastest). The grid is
 * solved in chunks of arm_sweep_chunk_points (whole lines of the last pressure), each
 * from rest and then warm-started along a back-and-forth walk of its lines, so that a
 * chunk's rows depend on that chunk alone: a sweep split among threads or ranks is
 * byte-identical to one made in order. -1 with err on a failure. */
#define ARM_SWEEP_MAX_POINTS 200000 /* arm_sweep's, in memory */
#define ARM_SWEEP_MAX_GRID 1e12     /* arm_sweep_chunk's, a grid streamed by chunks */
int arm_sweep_columns(const ArmModel *m);
int arm_sweep(const ArmModel *m, ArmData *d, int grid, double *rows, ArmError *err);
long arm_sweep_chunk_points(const ArmModel *m, int grid);
/* points first .. first + count - 1 (whole lines: multiples of grid) into rows (count rows) */
int arm_sweep_chunk(const ArmModel *m, ArmData *d, int grid, long first, long count, double *rows, ArmError *err);

/* --- modes --- */

typedef struct ArmMode {
  double re, im;          /* 1/s, eigenvalue of the linearized first-order system */
  double frequency_hz;    /* natural frequency |lambda| / 2 pi */
  double damping_ratio;   /* -re / |lambda| */
  int coordinate;         /* index into q of the dominant coordinate */
  int damper;             /* which dampers take most of its energy: ARM_DAMPER_* */
} ArmMode;

/* The dampers a mode's dissipation comes from: the actuator struts (eq. 6) or the bending
 * dampers; judged by the power each takes at the mode's velocity shape. */
enum { ARM_DAMPER_STRUTS, ARM_DAMPER_BENDING };
const char *arm_damper_name(int damper);

/* Linearize the dynamics at the steady state q_eq of (p1, p2) and return its modes: one
 * per complex-conjugate pair (the one with im > 0) and one per real eigenvalue (an
 * overdamped pair gives two), sorted by natural frequency. modes has room for 2 nq. Returns the count, or
 * -1 with err filled. */
int arm_modes(const ArmModel *m, ArmData *d, const double *q_eq, const double *p_kpa,
              ArmMode *modes, ArmError *err);

/* Name of coordinate i of q ("s1", "theta3"), into buf. */
const char *arm_coordinate_name(const ArmModel *m, int i, char *buf, int buf_sz);

#endif
