/* The bending dampers' default: the paper's "the model is critically damped", read for
 * the motion a user sees.
 *
 * Dampers on the actuator struts alone, set critical for the axial modes, leave the
 * slowest bend almost undamped (a bend moves a strut by r theta only). So each module
 * also has a damper on its bend rates, c_b,i (N m s/rad), shaped like the mass: c_b,i =
 * scale x M_b_i,b_i, the diagonal of the mass matrix at module i's bend (its bx) at the
 * straight rest state (mass-proportional, as classical Rayleigh damping, so that no light
 * module is overdamped into a creep). One scale (1/s) for the arm, from the first
 * section's bending_damping_ratio, by the arm's bending_damping_rule:
 *   ratio < 1           the scale at which the straight arm's slowest complex bend pair,
 *                       followed from scale 0 with the strut dampers only, has that
 *                       damping ratio
 *   ratio 1, critical   the smallest scale at which that pair turns real (the planar
 *                       arm's default: its followed pair, the pendulum-like bend)
 *   ratio 1, settling   the scale at which the slowest of all bends decays fastest (the
 *                       other arms' default: their coupled bends split into creeps of
 *                       two minutes at the pair's critical point)
 * The two rules are different points: on the planar arm (N = 3) the pair turns real at
 * 45.8 1/s, where a creep decays at 0.35 1/s, while the slowest bend decays fastest at
 * 7.5 1/s (2.1 1/s, the pair at a damping ratio of 0.32). Explicit bending_damping values
 * win.
 *
 * At the straight rest state (every pressure p_atm) the linearized dynamics split into
 * axial and bending parts by symmetry, so only the bending part in bx, N x N, is solved:
 * its 2N eigenvalues once per step of the search (GSL's QR; LAPACK's dgeev from 2N =
 * 64, 3.4 times faster at 2N = 400): 0.10 s at N = 100, 0.5 s at N = 200. So the result
 * is kept, keyed by the whole resolved parameter document: in the
 * process (the last 8 sets: a server's sessions share them) and on disk for the next
 * process, one small file per set in $ARMSIM_CACHE (a directory; "off" for none), else
 * $XDG_CACHE_HOME/armsim, else ~/.cache/armsim. A file is read only when its tag, its
 * values' checksum and its key match whole, so the numbers are the search's own, to
 * the bit; anything else (no directory, a damaged file) costs the search only. */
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
  double mdiag[ARM_MAX_MODULES]; /* kg m^2, the bends' diagonal of M at the straight rest state */
} ArmBend;
int arm_bend_followed(const ArmParams *r, double scale, ArmBend *out, ArmError *err);

/* The scale for a ratio in [0, 1] (out->scale; out the pair there). */
int arm_bend_scale(const ArmParams *r, double ratio, ArmBend *out, ArmError *err);

/* The scale at which the slowest of all bends decays fastest (out->scale; out->re that
 * rate, negated): the settling rule's. */
int arm_bend_scale_settling(const ArmParams *r, ArmBend *out, ArmError *err);

#endif
