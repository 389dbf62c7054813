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
 * (by = 0) it is bdot about y. Nothing here allocates; everything is inline, for the
 * recursions call it once per module per right-hand side. The velocity-product terms
 * come from second-order Taylor jets of the map along qd. */
#ifndef ARM_JOINT_H
#define ARM_JOINT_H

#include <math.h>
#include <string.h>

#include "arm.h"

typedef struct ArmJoint {
  double p[3];               /* m, the tip in the base frame */
  double R[9];               /* the tip frame, row major */
  double Jp[9];              /* dp/dq, 3 x 3 row major, column c = coordinate c (nv used) */
  double Jw[9];              /* omega = Jw qd (base frame), likewise */
  double bp[3];              /* m/s^2, d^2p/dt^2 at qdd = 0 (0 without qd) */
  double ba[3];              /* rad/s^2, domega/dt at qdd = 0 */
} ArmJoint;

/* --- the module map's scalar functions --- */

/* the six rows of gfun's series by Horner's rule, K terms each (K a constant where it
 * is inlined, so the loops unroll) */
static inline __attribute__((always_inline)) void arm_horner_(const double C[6][11], const int K, double u,
                                                              double *v) {
  for (int r = 0; r < 6; r++) {
    double e = C[r][K - 1];
    for (int k = K - 2; k >= 0; k--) e = e * u + C[r][k];
    v[r] = e;
  }
}

/* g0, g1 and their first two derivatives in u: series below u = 1, closed forms above */
static inline void arm_gfun_(double u, double g0[3], double g1[3]) {
  if (u < 1) {
    /* g0 = sum (-u)^k/(2k+1)!, g1 = sum (-u)^k/(2k+2)! and their derivatives, up to 11
     * terms each (what is left is below 1e-20 of each at u = 1): rows g0, g0', g0'', g1,
     * g1', g1'' */
    static const double C[6][11] = {
      {1, -0.16666666666666666, 0.0083333333333333332, -0.00019841269841269841, 2.7557319223985893e-06, -2.505210838544172e-08, 1.6059043836821613e-10, -7.6471637318198164e-13, 2.8114572543455206e-15, -8.2206352466243295e-18, 1.9572941063391263e-20},
      {-0.16666666666666666, 0.016666666666666666, -0.00059523809523809529, 1.1022927689594357e-05, -1.2526054192720859e-07, 9.6354263020929685e-10, -5.3530146122738714e-12, 2.2491658034764165e-14, -7.3985717219618967e-17, 1.9572941063391261e-19, -4.2549871876937527e-22},
      {0.016666666666666666, -0.0011904761904761906, 3.3068783068783071e-05, -5.0104216770883435e-07, 4.8177131510464836e-09, -3.2118087673643227e-11, 1.5744160624334916e-13, -5.9188573775695174e-16, 1.7615646957052136e-18, -4.2549871876937523e-21, 8.5099743753875047e-24},
      {0.5, -0.041666666666666664, 0.0013888888888888889, -2.4801587301587302e-05, 2.7557319223985888e-07, -2.08767569878681e-09, 1.1470745597729725e-11, -4.7794773323873853e-14, 1.5619206968586225e-16, -4.1103176233121648e-19, 8.8967913924505741e-22},
      {-0.041666666666666664, 0.0027777777777777779, -7.4404761904761911e-05, 1.1022927689594355e-06, -1.043837849393405e-08, 6.882447358637835e-11, -3.3456341326711696e-13, 1.249536557486898e-15, -3.6992858609809485e-18, 8.8967913924505745e-21, -1.7729113282057301e-23},
      {0.0027777777777777779, -0.00014880952380952382, 3.3068783068783066e-06, -4.17535139757362e-08, 3.4412236793189173e-10, -2.0073804796027017e-12, 8.746755902408286e-15, -2.9594286887847588e-17, 8.007112253205517e-20, -1.7729113282057302e-22, 3.2730670674567329e-25}};
    /* as many terms as u needs: the first left out, C[r][K] u^K, is below 1e-19 of
     * each row's value for K = 6 at u < 0.04 (|b| < 0.2 rad, a module's usual bend) and
     * K = 8 at u < 0.25 */
    double v[6];
    if (u < 0.04) arm_horner_(C, 6, u, v);
    else if (u < 0.25) arm_horner_(C, 8, u, v);
    else arm_horner_(C, 11, u, v);
    g0[0] = v[0], g0[1] = v[1], g0[2] = v[2];
    g1[0] = v[3], g1[1] = v[4], g1[2] = v[5];
    return;
  }
  const double t = sqrt(u), s = sin(t), c = cos(t);
  const double t2 = u, t3 = u * t, t4 = u * u, t5 = t4 * t, t6 = t4 * u;
  g0[0] = s / t;
  g0[1] = (t * c - s) / (2 * t3);
  g0[2] = (3 * s - 3 * t * c - t2 * s) / (4 * t5);
  g1[0] = (1 - c) / t2;
  g1[1] = (t * s - 2 + 2 * c) / (2 * t4);
  g1[2] = (t2 * c - 5 * t * s + 8 - 8 * c) / (4 * t6);
}

/* jets x0 + x1 t + x2 t^2 */
typedef struct { double c[3]; } ArmJet_;
static inline ArmJet_ arm_jet_mul_(ArmJet_ a, ArmJet_ b) {
  return (ArmJet_){{a.c[0] * b.c[0], a.c[0] * b.c[1] + a.c[1] * b.c[0],
                a.c[0] * b.c[2] + a.c[1] * b.c[1] + a.c[2] * b.c[0]}};
}
static inline ArmJet_ arm_jet_scale_(ArmJet_ a, double k) { return (ArmJet_){{k * a.c[0], k * a.c[1], k * a.c[2]}}; }
static inline ArmJet_ arm_jet_compose_(const double g[3], ArmJet_ u) { /* g(u(t)) */
  return (ArmJet_){{g[0], g[1] * u.c[1], g[1] * u.c[2] + 0.5 * g[2] * u.c[1] * u.c[1]}};
}

/* The module map along q(t) = q + t dq: p (3 jets) and R (9 jets, row major); g0v, g1v
 * are gfun at q's u (one call serves every direction) */
static inline void arm_module_map_(const double *q, const double *dq, const double *g0v, const double *g1v,
                       ArmJet_ p[3], ArmJet_ R[9]) {
  const ArmJet_ s = {{q[0], dq[0], 0}}, bx = {{q[1], dq[1], 0}}, by = {{q[2], dq[2], 0}};
  const ArmJet_ u = {{q[1] * q[1] + q[2] * q[2], 2 * (q[1] * dq[1] + q[2] * dq[2]),
                  dq[1] * dq[1] + dq[2] * dq[2]}};
  const ArmJet_ g0 = arm_jet_compose_(g0v, u), g1 = arm_jet_compose_(g1v, u);
  const ArmJet_ g1bx = arm_jet_mul_(g1, bx), g1by = arm_jet_mul_(g1, by), g0bx = arm_jet_mul_(g0, bx), g0by = arm_jet_mul_(g0, by);
  p[0] = arm_jet_mul_(s, g1bx);
  p[1] = arm_jet_mul_(s, g1by);
  p[2] = arm_jet_mul_(s, g0);
  const ArmJet_ xx = arm_jet_mul_(g1bx, bx), xy = arm_jet_mul_(g1bx, by), yy = arm_jet_mul_(g1by, by), uu = arm_jet_mul_(g1, u);
  R[0] = arm_jet_scale_(xx, -1); R[0].c[0] += 1;
  R[1] = arm_jet_scale_(xy, -1);
  R[2] = g0bx;
  R[3] = arm_jet_scale_(xy, -1);
  R[4] = arm_jet_scale_(yy, -1); R[4].c[0] += 1;
  R[5] = g0by;
  R[6] = arm_jet_scale_(g0bx, -1);
  R[7] = arm_jet_scale_(g0by, -1);
  R[8] = arm_jet_scale_(uu, -1); R[8].c[0] += 1;
}

/* vee of the skew part of A B^T (3x3 row major) */
static inline void arm_vee_abt_(const double *A, const double *B, double *w) {
  double S[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      S[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
  w[0] = 0.5 * (S[7] - S[5]);
  w[1] = 0.5 * (S[2] - S[6]);
  w[2] = 0.5 * (S[3] - S[1]);
}

/* g2(u) = (theta - sin theta)/theta^3 = (1 - g0)/u, the left Jacobian's third
 * coefficient; series below u = 1 as gfun's (terms fall as u^k/(2k+3)!) */
static inline double arm_g2fun_(double u, double g0) {
  if (u >= 1) return (1 - g0) / u;
  double c = 1.0 / 6, up = 1, g2 = 0;
  for (int k = 0; k < 12 && fabs(c) * up > 1e-19; k++) {
    g2 += c * up;
    up *= u;
    c *= -1.0 / ((2 * k + 4) * (2 * k + 5));
  }
  return g2;
}

/* local map at q: p, R, and Jacobians Jp, Jw (3x3, column j = coordinate j); with qd,
 * also the local velocity-product accelerations pdd and alphadd. The Jacobians in closed
 * form: dp/dq from p = s (g1 bx, g1 by, g0), and omega = J_l(w) wdot with SO(3)'s left
 * Jacobian J_l = 1 + g1 [w]x + g2 [w]x^2, which for w, wdot in the xy plane is
 *   omega = g0 wdot + g1 (w x wdot) + g2 (w . wdot) w,  w = (-by, bx, 0). */
static inline void arm_arc_spatial_(const double *q, const double *qd, double *lp, double *lR, double *Jp,
                        double *Jw, double *bp, double *ba) {
  ArmJet_ p[3], R[9];
  double R0[9], R2[9], g0v[3], g1v[3];
  const double s = q[0], bx = q[1], by = q[2], u = bx * bx + by * by;
  arm_gfun_(u, g0v, g1v);
  const double g0 = g0v[0], g1 = g1v[0], g2 = arm_g2fun_(u, g0), d0 = 2 * g0v[1], d1 = 2 * g1v[1];
  /* columns s, bx, by; d0, d1: dg/du times du/db's factor 2 */
  Jp[0] = g1 * bx, Jp[1] = s * (g1 + d1 * bx * bx), Jp[2] = s * d1 * bx * by;
  Jp[3] = g1 * by, Jp[4] = s * d1 * bx * by,        Jp[5] = s * (g1 + d1 * by * by);
  Jp[6] = g0,      Jp[7] = s * d0 * bx,             Jp[8] = s * d0 * by;
  Jw[0] = 0, Jw[1] = -g2 * bx * by,     Jw[2] = -g0 - g2 * by * by;
  Jw[3] = 0, Jw[4] = g0 + g2 * bx * bx, Jw[5] = g2 * bx * by;
  Jw[6] = 0, Jw[7] = -g1 * by,          Jw[8] = g1 * bx;
  const double zero[3] = {0, 0, 0};
  arm_module_map_(q, qd ? qd : zero, g0v, g1v, p, R);
  for (int i = 0; i < 3; i++) lp[i] = p[i].c[0];
  for (int i = 0; i < 9; i++) R0[i] = R[i].c[0];
  memcpy(lR, R0, sizeof R0);
  if (!qd) {
    bp[0] = bp[1] = bp[2] = ba[0] = ba[1] = ba[2] = 0;
    return;
  }
  for (int i = 0; i < 9; i++) R2[i] = 2 * R[i].c[2];
  /* alpha = vee(Rdd R^T + Rd Rd^T); Rd Rd^T is symmetric, so only Rdd R^T counts; the
   * Jacobian part (Jw qdd) is added by the caller */
  arm_vee_abt_(R2, R0, ba);
  for (int i = 0; i < 3; i++) bp[i] = 2 * p[i].c[2];
}

/* A two-actuator section's module in its x-z plane: what the planar passes read */
typedef struct ArmJointPlane {
  double x, z;               /* m, the tip in the base frame */
  double c, s;               /* the tip frame's turn about y: cos b, sin b */
  double xs, xb, zs, zb;     /* dp/ds, dp/db: dx/ds, dx/db, dz/ds, dz/db */
  double bx, bz;             /* m/s^2, d^2p/dt^2 at qdd = 0 (0 without qd) */
} ArmJointPlane;

/* the plane's map (by = 0): R turns about y by b, omega = bdot about y exactly; for
 * the arc p = s (g1 b, 0, g0), whose velocity-product terms are those of x = s F(b),
 * F = g1(b^2) b, and z = s G(b), G = g0(b^2) */
static inline void arm_joint_plane(ArmModuleMap map, const double *q, const double *qd, ArmJointPlane *o) {
  const double s = q[0], b = q[1], u = b * b;
  double g0[3], g1[3];
  arm_gfun_(u, g0, g1);
  o->c = 1 - g1[0] * u, o->s = g0[0] * b;
  o->bx = o->bz = 0;
  if (map == ARM_MAP_STRAIGHT) {
    o->x = 0, o->z = s;
    o->xs = o->xb = o->zb = 0, o->zs = 1;
    return;
  }
  const double F1 = g1[0] + 2 * u * g1[1], G1 = 2 * b * g0[1]; /* dF/db, dG/db */
  o->x = s * g1[0] * b;
  o->z = s * g0[0];
  o->xs = g1[0] * b, o->xb = s * F1;
  o->zs = g0[0], o->zb = s * G1;
  if (!qd) return;
  const double sd = qd[0], bd = qd[1];
  const double F2 = 6 * b * g1[1] + 4 * u * b * g1[2], G2 = 2 * g0[1] + 4 * u * g0[2];
  o->bx = 2 * sd * F1 * bd + s * F2 * bd * bd;
  o->bz = 2 * sd * G1 * bd + s * G2 * bd * bd;
}

/* the map at q (nv values), with its velocity-product terms at qd (NULL: none); inline:
 * it runs once per module per right-hand side */
static inline void arm_joint_map(ArmModuleMap map, int nv, const double *q, const double *qd, ArmJoint *o) {
  if (nv == 2) { /* the plane's, in three dimensions */
    ArmJointPlane j;
    arm_joint_plane(map, q, qd, &j);
    memset(o, 0, sizeof *o);
    o->p[0] = j.x, o->p[2] = j.z;
    o->R[0] = j.c, o->R[2] = j.s, o->R[4] = 1, o->R[6] = -j.s, o->R[8] = j.c;
    o->Jp[0] = j.xs, o->Jp[1] = j.xb, o->Jp[6] = j.zs, o->Jp[7] = j.zb;
    o->Jw[4] = 1;
    o->bp[0] = j.bx, o->bp[2] = j.bz;
    return;
  }
  arm_arc_spatial_(q, qd, o->p, o->R, o->Jp, o->Jw, o->bp, o->ba);
  if (map == ARM_MAP_STRAIGHT) { /* the same turn, the tip straight up the base axis */
    memset(o->p, 0, sizeof o->p);
    memset(o->Jp, 0, sizeof o->Jp);
    memset(o->bp, 0, sizeof o->bp);
    o->p[2] = q[0];
    o->Jp[6] = 1;
  }
}

/* the tip's position p (m) and its Jacobian Jp = dp/dq (3 x 3 row major, nv columns used)
 * alone, without the frame or the velocity terms: what a point of contact needs */
static inline void arm_joint_position(ArmModuleMap map, int nv, const double *q, double *p, double *Jp) {
  memset(Jp, 0, 9 * sizeof *Jp);
  if (map == ARM_MAP_STRAIGHT) {
    p[0] = p[1] = 0, p[2] = q[0];
    Jp[6] = 1;
    return;
  }
  if (nv == 2) {
    ArmJointPlane j;
    arm_joint_plane(map, q, NULL, &j);
    p[0] = j.x, p[1] = 0, p[2] = j.z;
    Jp[0] = j.xs, Jp[1] = j.xb, Jp[6] = j.zs, Jp[7] = j.zb;
    return;
  }
  double g0v[3], g1v[3];
  const double s = q[0], bx = q[1], by = q[2];
  arm_gfun_(bx * bx + by * by, g0v, g1v);
  const double g0 = g0v[0], g1 = g1v[0], d0 = 2 * g0v[1], d1 = 2 * g1v[1];
  p[0] = s * g1 * bx, p[1] = s * g1 * by, p[2] = s * g0;
  /* as arm_arc_spatial_'s */
  Jp[0] = g1 * bx, Jp[1] = s * (g1 + d1 * bx * bx), Jp[2] = s * d1 * bx * by;
  Jp[3] = g1 * by, Jp[4] = s * d1 * bx * by, Jp[5] = s * (g1 + d1 * by * by);
  Jp[6] = g0, Jp[7] = s * d0 * bx, Jp[8] = s * d0 * by;
}

/* the point (m) and frame (NULL: not wanted) at fraction f in [0, 1] of the module from
 * its base, in its base frame: for drawing */
static inline void arm_joint_point(ArmModuleMap map, int nv, const double *q, double f, double *p, double *R) {
  ArmJoint o;
  double qf[3] = {q[0], q[1], nv > 2 ? q[2] : 0};
  if (map == ARM_MAP_STRAIGHT) { /* straight along the base axis; the tip turns at f = 1 */
    if (f < 1) qf[1] = qf[2] = 0;
    qf[0] *= f;
  } else { /* the arc's point at fraction f: the same map with (f s, f b) */
    for (int i = 0; i < 3; i++) qf[i] *= f;
  }
  arm_joint_map(map, nv, qf, NULL, &o);
  memcpy(p, o.p, sizeof o.p);
  if (R) memcpy(R, o.R, sizeof o.R);
}

#endif
