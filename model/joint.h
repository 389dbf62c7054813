/* A module's map: its tip frame in its base frame, as a function of its coordinates, and
 * what the recursions need of it (chain.h): the Jacobians and the velocity-product part
 * of the tip's acceleration. The joints of Pinocchio's trees, for this arm: every
 * algorithm over the chain calls this and never asks which map it holds.
 *
 * q = (s, bx, by) (m, rad, rad) for a module of a spatial section, (s, b) for one of a
 * two-actuator section, whose bend stays in its x-z plane (by = 0). The bend vector b
 * turns the tip frame by theta = |b| about w = (-by, bx, 0), toward (bx, by)/theta:
 *   R = exp([w]x) = I + g0 W + g1 W^2,  W = [w]x,
 *   g0(u) = sin(theta)/theta,  g1(u) = (1 - cos theta)/theta^2,  u = theta^2,
 * entire functions of u (series below u = 1), so nothing is singular at theta = 0.
 *   arc (constant curvature):         p = s (g1 bx, g1 by, g0)
 *   straight (the paper's eqs. 1-3):  p = (0, 0, s), the bend lumped at the tip
 * The angular velocity is omega = J_l(w) wdot with SO(3)'s left Jacobian, for w, wdot in
 * the xy plane g0 wdot + g1 (w x wdot) + g2 (w . wdot) w, g2 = (1 - g0)/u; in the plane
 * (by = 0) it is bdot about y. Nothing here allocates. */
#ifndef ARM_JOINT_H
#define ARM_JOINT_H

#include "arm.h"

typedef struct ArmJoint {
  double p[3];               /* m, the tip in the base frame */
  double R[9];               /* the tip frame, row major */
  double Jp[9];              /* dp/dq, 3 x 3 row major, column c = coordinate c (nv used) */
  double Jw[9];              /* omega = Jw qd (base frame), likewise */
  double bp[3];              /* m/s^2, d^2p/dt^2 at qdd = 0 (0 without qd) */
  double ba[3];              /* rad/s^2, domega/dt at qdd = 0 */
} ArmJoint;

/* the map at q (nv values), with its velocity-product terms at qd (NULL: none) */
void arm_joint_map(ArmModuleMap map, int nv, const double *q, const double *qd, ArmJoint *out);

/* the point (m) and frame (NULL: not wanted) at fraction f in [0, 1] of the module from
 * its base, in its base frame: for drawing */
void arm_joint_point(ArmModuleMap map, int nv, const double *q, double f, double *p, double *R);

#endif
