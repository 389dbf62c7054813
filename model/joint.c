/* The modules' maps (joint.h): the arc and the straight segment, in the plane and in
 * space, with their Jacobians in closed form and their velocity-product terms from
 * second-order Taylor jets of the map along qd. */
#include "joint.h"

#include <math.h>
#include <string.h>

/* --- the module map's scalar functions --- */

/* g0, g1 and their first two derivatives in u; series below u = 1 (terms fall as
 * u^k/(2k+2)!, so 12 of them leave 1e-21 there), closed forms above */
static void gfun(double u, double g0[3], double g1[3]) {
  if (u < 1) {
    /* g0 = sum (-u)^k/(2k+1)!, g1 = sum (-u)^k/(2k+2)!, differentiated term by term */
    double c0 = 1, c1 = 0.5; /* coefficients of u^k */
    double up = 1;           /* u^k */
    g0[0] = g0[1] = g0[2] = g1[0] = g1[1] = g1[2] = 0;
    double um1 = 0, um2 = 0; /* u^(k-1), u^(k-2) */
    for (int k = 0; k < 14; k++) {
      /* the terms left are below 1e-17 of the values (and their derivatives') */
      if (k > 3 && fabs(c0) * um2 < 1e-18) break;
      g0[0] += c0 * up;
      g1[0] += c1 * up;
      if (k >= 1) { g0[1] += k * c0 * um1; g1[1] += k * c1 * um1; }
      if (k >= 2) { g0[2] += k * (k - 1) * c0 * um2; g1[2] += k * (k - 1) * c1 * um2; }
      um2 = um1;
      um1 = up;
      up *= u;
      c0 *= -1.0 / ((2 * k + 2) * (2 * k + 3));
      c1 *= -1.0 / ((2 * k + 3) * (2 * k + 4));
    }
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
typedef struct { double c[3]; } Jet;
static Jet jmul(Jet a, Jet b) {
  return (Jet){{a.c[0] * b.c[0], a.c[0] * b.c[1] + a.c[1] * b.c[0],
                a.c[0] * b.c[2] + a.c[1] * b.c[1] + a.c[2] * b.c[0]}};
}
static Jet jscale(Jet a, double k) { return (Jet){{k * a.c[0], k * a.c[1], k * a.c[2]}}; }
static Jet jcompose(const double g[3], Jet u) { /* g(u(t)) */
  return (Jet){{g[0], g[1] * u.c[1], g[1] * u.c[2] + 0.5 * g[2] * u.c[1] * u.c[1]}};
}

/* The module map along q(t) = q + t dq: p (3 jets) and R (9 jets, row major); g0v, g1v
 * are gfun at q's u (one call serves every direction) */
static void module_map(const double *q, const double *dq, const double *g0v, const double *g1v,
                       Jet p[3], Jet R[9]) {
  const Jet s = {{q[0], dq[0], 0}}, bx = {{q[1], dq[1], 0}}, by = {{q[2], dq[2], 0}};
  const Jet u = {{q[1] * q[1] + q[2] * q[2], 2 * (q[1] * dq[1] + q[2] * dq[2]),
                  dq[1] * dq[1] + dq[2] * dq[2]}};
  const Jet g0 = jcompose(g0v, u), g1 = jcompose(g1v, u);
  const Jet g1bx = jmul(g1, bx), g1by = jmul(g1, by), g0bx = jmul(g0, bx), g0by = jmul(g0, by);
  p[0] = jmul(s, g1bx);
  p[1] = jmul(s, g1by);
  p[2] = jmul(s, g0);
  const Jet xx = jmul(g1bx, bx), xy = jmul(g1bx, by), yy = jmul(g1by, by), uu = jmul(g1, u);
  R[0] = jscale(xx, -1); R[0].c[0] += 1;
  R[1] = jscale(xy, -1);
  R[2] = g0bx;
  R[3] = jscale(xy, -1);
  R[4] = jscale(yy, -1); R[4].c[0] += 1;
  R[5] = g0by;
  R[6] = jscale(g0bx, -1);
  R[7] = jscale(g0by, -1);
  R[8] = jscale(uu, -1); R[8].c[0] += 1;
}

/* vee of the skew part of A B^T (3x3 row major) */
static void vee_abt(const double *A, const double *B, double *w) {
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
static double g2fun(double u, double g0) {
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
static void arc_spatial(const double *q, const double *qd, double *lp, double *lR, double *Jp,
                        double *Jw, double *bp, double *ba) {
  Jet p[3], R[9];
  double R0[9], R2[9], g0v[3], g1v[3];
  const double s = q[0], bx = q[1], by = q[2], u = bx * bx + by * by;
  gfun(u, g0v, g1v);
  const double g0 = g0v[0], g1 = g1v[0], g2 = g2fun(u, g0), d0 = 2 * g0v[1], d1 = 2 * g1v[1];
  /* columns s, bx, by; d0, d1: dg/du times du/db's factor 2 */
  Jp[0] = g1 * bx, Jp[1] = s * (g1 + d1 * bx * bx), Jp[2] = s * d1 * bx * by;
  Jp[3] = g1 * by, Jp[4] = s * d1 * bx * by,        Jp[5] = s * (g1 + d1 * by * by);
  Jp[6] = g0,      Jp[7] = s * d0 * bx,             Jp[8] = s * d0 * by;
  Jw[0] = 0, Jw[1] = -g2 * bx * by,     Jw[2] = -g0 - g2 * by * by;
  Jw[3] = 0, Jw[4] = g0 + g2 * bx * bx, Jw[5] = g2 * bx * by;
  Jw[6] = 0, Jw[7] = -g1 * by,          Jw[8] = g1 * bx;
  const double zero[3] = {0, 0, 0};
  module_map(q, qd ? qd : zero, g0v, g1v, p, R);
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
  vee_abt(R2, R0, ba);
  for (int i = 0; i < 3; i++) bp[i] = 2 * p[i].c[2];
}

/* the plane's map (by = 0): R turns about y by b, omega = bdot about y exactly; for
 * the arc p = s (g1 b, 0, g0), whose velocity-product terms are those of x = s F(b),
 * F = g1(b^2) b, and z = s G(b), G = g0(b^2) */
static void planar(ArmModuleMap map, const double *q, const double *qd, ArmJoint *o) {
  const double s = q[0], b = q[1], u = b * b;
  double g0[3], g1[3];
  gfun(u, g0, g1);
  memset(o, 0, sizeof *o);
  const double c = 1 - g1[0] * u, sn = g0[0] * b;
  o->R[0] = c, o->R[2] = sn, o->R[4] = 1, o->R[6] = -sn, o->R[8] = c;
  o->Jw[4] = 1;
  if (map == ARM_MAP_STRAIGHT) {
    o->p[2] = s;
    o->Jp[6] = 1;
    return;
  }
  const double F1 = g1[0] + 2 * u * g1[1], G1 = 2 * b * g0[1]; /* dF/db, dG/db */
  o->p[0] = s * g1[0] * b;
  o->p[2] = s * g0[0];
  o->Jp[0] = g1[0] * b, o->Jp[1] = s * F1;
  o->Jp[6] = g0[0], o->Jp[7] = s * G1;
  if (!qd) return;
  const double sd = qd[0], bd = qd[1];
  const double F2 = 6 * b * g1[1] + 4 * u * b * g1[2], G2 = 2 * g0[1] + 4 * u * g0[2];
  o->bp[0] = 2 * sd * F1 * bd + s * F2 * bd * bd;
  o->bp[2] = 2 * sd * G1 * bd + s * G2 * bd * bd;
}

void arm_joint_map(ArmModuleMap map, int nv, const double *q, const double *qd, ArmJoint *o) {
  if (nv == 2) {
    planar(map, q, qd, o);
    return;
  }
  arc_spatial(q, qd, o->p, o->R, o->Jp, o->Jw, o->bp, o->ba);
  if (map == ARM_MAP_STRAIGHT) { /* the same turn, the tip straight up the base axis */
    memset(o->p, 0, sizeof o->p);
    memset(o->Jp, 0, sizeof o->Jp);
    memset(o->bp, 0, sizeof o->bp);
    o->p[2] = q[0];
    o->Jp[6] = 1;
  }
}

void arm_joint_point(ArmModuleMap map, int nv, const double *q, double f, double *p, double *R) {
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
