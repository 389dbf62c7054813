/* The bending dampers' default: the paper's "the model is critically damped", read for
 * the motion a user sees.
 *
 * Dampers on the actuator struts alone, set critical for the axial modes, leave the
 * slowest bend almost undamped (a bend moves a strut by (l/2) theta only). So each module
 * also has a damper on its bend rate, c_b,i (N m s/rad), shaped like the mass: c_b,i =
 * scale x M_theta_i,theta_i, the theta_i diagonal of the mass matrix at the straight rest
 * state (mass-proportional, as classical Rayleigh damping, so that no light module is
 * overdamped into a creep). One scale (1/s) is solved for: follow the complex pair of
 * the straight arm's slowest bend at rest, with the strut dampers only, as the scale
 * grows from 0. bending_damping_ratio < 1 is the scale that gives that pair that damping
 * ratio; 1 (the default) is the smallest scale at which the pair turns real. Explicit
 * bending_damping values win.
 *
 * At the straight rest state (both pressures p_atm) the linearized dynamics split into
 * axial and bending parts by symmetry, so only the bending part, N x N, is solved: its
 * 2N eigenvalues (GSL) once per step of the search. */
#ifndef ARM_DAMPING_H
#define ARM_DAMPING_H

#include "model.h"

/* The model, with the bending dampers' default derived as above when p does not give
 * them. NULL with err filled on bad parameters. Free with arm_model_free. */
ArmModel *arm_model_create(const ArmParams *p, ArmError *err);

/* The followed pair at a scale (1/s): the damping ratio of the straight arm's slowest
 * bend, its eigenvalue (1/s), and whether it has turned real (ratio 1 then). r must be
 * resolved (arm_params_resolve). -1 with err on a failure. */
typedef struct ArmBend {
  double zeta;            /* damping ratio, 1 once real */
  double re, im;          /* eigenvalue, 1/s (im >= 0) */
  int real;               /* the pair has split into two real eigenvalues */
  double scale;           /* 1/s */
  double mdiag[ARM_MAX_MODULES]; /* kg m^2, the theta diagonal of M at the straight rest state */
} ArmBend;
int arm_bend_followed(const ArmParams *r, double scale, ArmBend *out, ArmError *err);

/* The scale for a ratio in [0, 1] (out->scale; out the pair there). */
int arm_bend_scale(const ArmParams *r, double ratio, ArmBend *out, ArmError *err);

/* The scale at which the slowest of all bends decays fastest (out->scale; out->re that
 * rate, negated). Where one pair is the slowest, as on the planar arm, this is the
 * pair's critical point above; a spatial arm's coupled sections split its bends into
 * overdamped creeps there, so its default (ratio 1) is this scale. */
int arm_bend_scale_settling(const ArmParams *r, ArmBend *out, ArmError *err);

#endif
