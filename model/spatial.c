/* The spatial arms' dynamics (spatial.h): modules of (s, bx, by), constant-curvature
 * arcs without torsion, plates at their tips, A actuators around each section.
 *
 * A module's tip in its base frame, with u = theta^2 = bx^2 + by^2,
 *   p = s (g1 bx, g1 by, g0),  R = I + g0 W + g1 W^2,  W = [(-by, bx, 0)]x,
 *   g0(u) = sin(theta)/theta,  g1(u) = (1 - cos theta)/theta^2,
 * entire functions of u, so nothing is singular at theta = 0. Derivatives come from
 * second-order Taylor jets of this map along a direction of q: along a unit vector they
 * give the module's Jacobian (dp/dq and the angular velocity's coefficients), along qd
 * its velocity and the velocity-product accelerations. With those, the chain is a tree
 * of rigid frames and the usual recursions apply, all three in O(N) per pass or entry:
 * Featherstone's articulated-body algorithm for the forward dynamics, RNEA for the
 * inverse dynamics and the statics, composite inertias for M (O(N^2), for the Newton
 * systems and the modes). Spatial vectors are (angular; linear) in the base frame at its
 * origin, so no transforms pass between bodies. */
#include "spatial.h"

#include <math.h>
#include <string.h>

#include "linalg.h"

/* per-module scratch, doubles: tip P (3), frame R (9), omega, v, a, alpha (3 each),
 * world twists of its 3 coordinates (omega_j, v_O,j: 6 each), local Jacobians Jp, Jw
 * (9 each), local bias accelerations (pdd, alphadd: 3 each), local p (3), local R (9) */
enum { O_P = 0, O_R = 3, O_W = 12, O_V = 15, O_A = 18, O_AL = 21, O_TW = 24, O_JP = 42, O_JW = 51,
       O_BP = 60, O_BA = 63, O_LP = 66, O_LR = 69,
       /* the articulated-body pass's: D^-1 U^T (3x6), D^-1 u (3), the bias acceleration c (6) */
       O_DU = 78, O_DI = 96, O_C = 99, ARM_SPATIAL_STRIDE_ = 105 };

/* after the modules' blocks: the bodies' generalized forces (3 per module) */
int arm_spatial_scratch(int modules) { return modules * (ARM_SPATIAL_STRIDE_ + 3); }
static double *tau_of(const ArmModel *m, ArmData *d) { return d->spatial + (size_t)m->n * ARM_SPATIAL_STRIDE_; }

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
static void module_local(const double *q, const double *qd, double *lp, double *lR, double *Jp,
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

/* --- small vector algebra --- */
static void cross(const double *a, const double *b, double *c) {
  const double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  c[0] = x; c[1] = y; c[2] = z;
}
static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void matvec(const double *R, const double *x, double *y) {
  const double a = R[0] * x[0] + R[1] * x[1] + R[2] * x[2], b = R[3] * x[0] + R[4] * x[1] + R[5] * x[2],
               c = R[6] * x[0] + R[7] * x[1] + R[8] * x[2];
  y[0] = a; y[1] = b; y[2] = c;
}
static void matmul(const double *A, const double *B, double *C) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}
/* the plate's inertia in the world, R diag(I, I, 2I) R^T x */
static void plate_inertia(const double *R, double I, const double *x, double *y) {
  double b[3] = {R[0] * x[0] + R[3] * x[1] + R[6] * x[2], R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
                 R[2] * x[0] + R[5] * x[1] + R[8] * x[2]};
  b[0] *= I; b[1] *= I; b[2] *= 2 * I;
  matvec(R, b, y);
}

/* k_act(p), N/m, as model.c's arm_actuator_stiffness (which sits above this file) */
static double stiffness(const ArmModel *m, double p_kpa) {
  return m->par.k0 + m->par.k1 * (p_kpa - m->par.p_atm);
}

/* 1 for the by coordinate of a planar (A = 2) section's module: held at 0 */
static int held(const ArmModel *m, int k, int c) {
  return c == 2 && m->sec[m->section_of[k]].planar;
}

/* The forward pass: frames, velocities, accelerations (qdd may be NULL: bias only),
 * twists. a_base is the base's acceleration (-g for the gravity-including RNEA). */
static void forward(const ArmModel *m, double *sc, const double *q, const double *qd,
                    const double *qdd, const double *a_base) {
  double Pp[3] = {0, 0, 0}, Rp[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, wp[3] = {0, 0, 0}, vp[3] = {0, 0, 0};
  double ap[3] = {a_base[0], a_base[1], a_base[2]}, alp[3] = {0, 0, 0};
  for (int k = 0; k < m->n; k++) {
    double *b = sc + (size_t)k * ARM_SPATIAL_STRIDE_;
    const double *qk = q + 3 * k, *qdk = qd ? qd + 3 * k : NULL;
    module_local(qk, qdk, b + O_LP, b + O_LR, b + O_JP, b + O_JW, b + O_BP, b + O_BA);
    double qdl[3] = {0, 0, 0}, qddl[3] = {0, 0, 0};
    for (int c = 0; c < 3; c++) {
      if (held(m, k, c)) continue;
      if (qd) qdl[c] = qdk[c];
      if (qdd) qddl[c] = qdd[3 * k + c];
    }
    double pd[3], wl[3], pdd[3], all[3];
    matvec(b + O_JP, qdl, pd);
    matvec(b + O_JW, qdl, wl);
    matvec(b + O_JP, qddl, pdd);
    matvec(b + O_JW, qddl, all);
    for (int i = 0; i < 3; i++) { pdd[i] += b[O_BP + i]; all[i] += b[O_BA + i]; }
    double rp[3], Rwl[3], Rpd[3], Rpdd[3], Rall[3], t1[3], t2[3];
    matvec(Rp, b + O_LP, rp);
    matvec(Rp, wl, Rwl);
    matvec(Rp, pd, Rpd);
    matvec(Rp, pdd, Rpdd);
    matvec(Rp, all, Rall);
    double *P = b + O_P, *W = b + O_W, *V = b + O_V, *A = b + O_A, *AL = b + O_AL;
    for (int i = 0; i < 3; i++) P[i] = Pp[i] + rp[i];
    matmul(Rp, b + O_LR, b + O_R);
    for (int i = 0; i < 3; i++) W[i] = wp[i] + Rwl[i];
    cross(wp, rp, t1);
    for (int i = 0; i < 3; i++) V[i] = vp[i] + t1[i] + Rpd[i];
    cross(wp, Rwl, t1);
    for (int i = 0; i < 3; i++) AL[i] = alp[i] + t1[i] + Rall[i];
    /* a = a_p + alpha_p x r + w_p x (w_p x r) + 2 w_p x (R pd) + R pdd */
    cross(alp, rp, t1);
    cross(wp, rp, t2);
    double t3[3], t4[3];
    cross(wp, t2, t3);
    cross(wp, Rpd, t4);
    for (int i = 0; i < 3; i++) A[i] = ap[i] + t1[i] + t3[i] + 2 * t4[i] + Rpdd[i];
    /* the coordinates' twists at the world origin: omega_j = R_p Jw_j,
     * v_O,j = R_p Jp_j - omega_j x P */
    for (int c = 0; c < 3; c++) {
      double *tw = b + O_TW + 6 * c;
      if (held(m, k, c)) { memset(tw, 0, 6 * sizeof *tw); continue; }
      const double jw[3] = {b[O_JW + c], b[O_JW + 3 + c], b[O_JW + 6 + c]};
      const double jp[3] = {b[O_JP + c], b[O_JP + 3 + c], b[O_JP + 6 + c]};
      matvec(Rp, jw, tw);
      matvec(Rp, jp, tw + 3);
      cross(tw, P, t1);
      for (int i = 0; i < 3; i++) tw[3 + i] -= t1[i];
    }
    memcpy(Pp, P, sizeof Pp);
    memcpy(Rp, b + O_R, sizeof Rp);
    memcpy(wp, W, sizeof wp);
    memcpy(vp, V, sizeof vp);
    memcpy(ap, A, sizeof ap);
    memcpy(alp, AL, sizeof alp);
  }
}

/* The backward pass of RNEA: the generalized forces of the bodies' inertial forces
 * m a and moments I alpha + w x I w (after forward), into tau (nq) */
static void backward(const ArmModel *m, const double *sc, double *tau) {
  double F[3] = {0, 0, 0}, N[3] = {0, 0, 0};
  for (int k = m->n - 1; k >= 0; k--) {
    const double *b = sc + (size_t)k * ARM_SPATIAL_STRIDE_;
    const double mk = m->mass[k], Ik = m->inertia[k];
    double f[3], Iw[3], Ia[3], t[3], pf[3];
    for (int i = 0; i < 3; i++) f[i] = mk * b[O_A + i];
    plate_inertia(b + O_R, Ik, b + O_W, Iw);
    plate_inertia(b + O_R, Ik, b + O_AL, Ia);
    cross(b + O_W, Iw, t);
    cross(b + O_P, f, pf);
    for (int i = 0; i < 3; i++) {
      F[i] += f[i];
      N[i] += pf[i] + Ia[i] + t[i];
    }
    for (int c = 0; c < 3; c++) {
      const double *tw = b + O_TW + 6 * c;
      tau[3 * k + c] = dot(tw + 3, F) + dot(tw, N);
    }
  }
}

/* the actuators' springs, pressure work and dampers, and the bending dampers: local to
 * each module, linear in its q (L_a = s - r (bx cos psi_a + by sin psi_a)) */
static void local_forces(const ArmModel *m, const double *q, const double *qd, const double *p,
                         double *f) {
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    double kk[ARM_MAX_ACTUATORS], F[ARM_MAX_ACTUATORS];
    for (int a = 0; a < S->actuators; a++) {
      kk[a] = S->n * stiffness(m, p[S->p0 + a]);
      F[a] = m->par.force_gain * S->area * (p[S->p0 + a] - m->par.p_atm) * 1e3; /* kPa -> Pa */
    }
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i;
      const double *qk = q + 3 * k;
      double *fk = f + 3 * k;
      const double c = m->damp[k];
      fk[0] = fk[1] = fk[2] = 0;
      for (int a = 0; a < S->actuators; a++) {
        const double gx = -S->radius * S->cos_psi[a], gy = -S->radius * S->sin_psi[a];
        const double L = qk[0] + gx * qk[1] + gy * qk[2];
        double t = F[a] - kk[a] * (L - S->s0);
        if (qd) t -= c * (qd[3 * k] + gx * qd[3 * k + 1] + gy * qd[3 * k + 2]);
        fk[0] += t;
        fk[1] += t * gx;
        fk[2] += t * gy;
      }
      if (qd) {
        fk[1] -= m->bend_damp[k] * qd[3 * k + 1];
        fk[2] -= m->bend_damp[k] * qd[3 * k + 2];
      }
      if (S->planar) fk[2] = 0;
    }
  }
}

/* M(q) by composite inertias at the world origin: for coordinates j, l with l in the
 * later (or same) module c, M_jl = v_j . L_l + omega_j . N_l, where (L_l, N_l) is the
 * momentum of the bodies from c on moving with l's twist. Held coordinates: identity. */
static void mass_matrix(const ArmModel *m, const double *sc, double *M) {
  const int nq = m->nq;
  double mc = 0, H[3] = {0, 0, 0}, J[9] = {0};
  for (int c = m->n - 1; c >= 0; c--) {
    const double *b = sc + (size_t)c * ARM_SPATIAL_STRIDE_;
    const double mk = m->mass[c], *P = b + O_P, *R = b + O_R, I = m->inertia[c];
    mc += mk;
    const double pp = dot(P, P);
    for (int i = 0; i < 3; i++) {
      H[i] += mk * P[i];
      for (int j = 0; j < 3; j++) {
        /* R diag(I, I, 2I) R^T = I (1 + r3 r3^T) with r3 the frame's third column */
        J[3 * i + j] += I * ((i == j) + R[3 * i + 2] * R[3 * j + 2]) + mk * ((i == j) * pp - P[i] * P[j]);
      }
    }
    for (int cl = 0; cl < 3; cl++) {
      const int l = 3 * c + cl;
      const double *tw = b + O_TW + 6 * cl, *w = tw, *v = tw + 3;
      double L[3], N[3], t[3];
      cross(w, H, t);
      for (int i = 0; i < 3; i++) L[i] = mc * v[i] + t[i];
      cross(H, v, t);
      matvec(J, w, N);
      for (int i = 0; i < 3; i++) N[i] += t[i];
      for (int jj = 0; jj <= l; jj++) {
        const double *twj = sc + (size_t)(jj / 3) * ARM_SPATIAL_STRIDE_ + O_TW + 6 * (jj % 3);
        const double e = dot(twj + 3, L) + dot(twj, N);
        M[(size_t)jj * nq + l] = M[(size_t)l * nq + jj] = e;
      }
      if (held(m, c, cl)) M[(size_t)l * nq + l] = 1;
    }
  }
}

/* f = Q(q, p) - dV_springs/dq - dD/dqd - (the bodies' inertial and gravity forces at
 * qdd: M qdd + h - G), into f (nq): the one pass behind the forward dynamics (qdd NULL),
 * the inverse dynamics (-f) and the statics (qd, qdd NULL). Leaves the frames for M. */
static void net_force(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                      const double *qdd, const double *p, double *f) {
  double g[3];
  for (int i = 0; i < 3; i++) g[i] = -m->par.gravity_vector[i]; /* the base accelerates up */
  double *tau = tau_of(m, d);
  forward(m, d->spatial, q, qd, qdd, g);
  backward(m, d->spatial, tau);
  local_forces(m, q, qd, p, f);
  for (int i = 0; i < m->nq; i++) f[i] -= tau[i];
}

/* --- the articulated-body algorithm, in spatial vectors (angular; linear) at the base
 * frame's origin: a body's motion (omega, v_O) with v_O = v - omega x P the velocity of
 * its point passing the origin, a force (moment about the origin, force) --- */

/* a body's spatial inertia (6x6, row major): mass m at P with the plate's inertia
 * J = I (1 + r3 r3^T), [[J - m [P]x^2, m [P]x], [-m [P]x, m 1]] */
static void body_inertia(double mk, double I, const double *P, const double *R, double *X) {
  const double pp = dot(P, P);
  const double Px[9] = {0, -P[2], P[1], P[2], 0, -P[0], -P[1], P[0], 0};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      X[6 * i + j] = I * ((i == j) + R[3 * i + 2] * R[3 * j + 2]) + mk * ((i == j) * pp - P[i] * P[j]);
      X[6 * i + 3 + j] = mk * Px[3 * i + j];
      X[6 * (3 + i) + j] = -mk * Px[3 * i + j];
      X[6 * (3 + i) + 3 + j] = mk * (i == j);
    }
}

/* a body's spatial acceleration (alpha, a_O) from the forward pass's tip acceleration
 * a, alpha, velocity v and omega: a_O = d/dt (v - omega x P) = a - alpha x P - omega x v */
static void spatial_accel(const double *b, double *A) {
  double t1[3], t2[3];
  cross(b + O_AL, b + O_P, t1);
  cross(b + O_W, b + O_V, t2);
  for (int i = 0; i < 3; i++) {
    A[i] = b[O_AL + i];
    A[3 + i] = b[O_A + i] - t1[i] - t2[i];
  }
}

/* X (3 rows of nc) := D^-1 X for a symmetric positive definite 3x3 D; -1 when it is not.
 * Inline: it runs once per module per right-hand side. */
static int cholesky3_solve(const double *D, double *X, int nc) {
  const double l00 = D[0], l10 = D[3], l20 = D[6];
  if (!(l00 > 0)) return -1;
  const double a = sqrt(l00), b = l10 / a, c = l20 / a;
  const double d2 = D[4] - b * b;
  if (!(d2 > 0)) return -1;
  const double d = sqrt(d2), e = (D[7] - c * b) / d;
  const double f2 = D[8] - c * c - e * e;
  if (!(f2 > 0)) return -1;
  const double f = sqrt(f2);
  for (int j = 0; j < nc; j++) { /* L y = x, then L^T z = y */
    const double y0 = X[j] / a, y1 = (X[nc + j] - b * y0) / d, y2 = (X[2 * nc + j] - c * y0 - e * y1) / f;
    const double z2 = y2 / f, z1 = (y1 - e * z2) / d, z0 = (y0 - b * z1 - c * z2) / a;
    X[j] = z0;
    X[nc + j] = z1;
    X[2 * nc + j] = z2;
  }
  return 0;
}

/* Forward dynamics after forward() at qdd = 0 (the frames, the twists S and the bias
 * accelerations, with the base accelerating at a_base): tau (nq) in, qdd (nq) out, may
 * be the same array. Per module, the joint's three coordinates (a held one has S = 0 and
 * gets D = 1, u = 0: its qdd is exactly 0). -1 when a D is not positive definite. */
static int articulated(const ArmModel *m, double *sc, const double *a_base, const double *tau,
                       double *qdd) {
  double Ia[36] = {0}, pa[6] = {0}; /* the child's articulated inertia and bias, passed on */
  double Ak[6];                      /* this body's spatial bias acceleration, then its parent's */
  spatial_accel(sc + (size_t)(m->n - 1) * ARM_SPATIAL_STRIDE_, Ak);
  for (int k = m->n - 1; k >= 0; k--) {
    double *b = sc + (size_t)k * ARM_SPATIAL_STRIDE_;
    const double mk = m->mass[k], *P = b + O_P, *w = b + O_W;
    double IA[36], pA[6];
    body_inertia(mk, m->inertia[k], P, b + O_R, IA);
    /* the velocity-product force v x* (I v): with h = m v_tip, L = J w + P x h,
     * v x* (L, h) = (w x L + v_O x h, w x h) */
    double h[3], L[3], vO[3], t1[3], t2[3];
    for (int i = 0; i < 3; i++) h[i] = mk * b[O_V + i];
    plate_inertia(b + O_R, m->inertia[k], w, L);
    cross(P, h, t1);
    for (int i = 0; i < 3; i++) L[i] += t1[i];
    cross(w, P, t1);
    for (int i = 0; i < 3; i++) vO[i] = b[O_V + i] - t1[i];
    cross(w, L, t1);
    cross(vO, h, t2);
    for (int i = 0; i < 3; i++) pA[i] = t1[i] + t2[i] + pa[i];
    cross(w, h, t1);
    for (int i = 0; i < 3; i++) pA[3 + i] = t1[i] + pa[3 + i];
    for (int i = 0; i < 36; i++) IA[i] += Ia[i];
    /* U = IA S (6x3), D = S^T U, u = tau - S^T pA */
    const double *S = b + O_TW; /* column c at S + 6 c */
    double U[18], D[9], u[3];
    for (int i = 0; i < 6; i++)
      for (int c = 0; c < 3; c++) {
        double e = 0;
        for (int j = 0; j < 6; j++) e += IA[6 * i + j] * S[6 * c + j];
        U[3 * i + c] = e;
      }
    for (int c = 0; c < 3; c++) {
      double e = 0;
      for (int j = 0; j < 6; j++) e += S[6 * c + j] * pA[j];
      u[c] = tau[3 * k + c] - e;
      for (int l = c; l < 3; l++) {
        double f = 0;
        for (int j = 0; j < 6; j++) f += S[6 * c + j] * U[3 * j + l];
        D[3 * c + l] = D[3 * l + c] = f;
      }
    }
    for (int c = 0; c < 3; c++)
      if (held(m, k, c)) {
        for (int l = 0; l < 3; l++) D[3 * c + l] = D[3 * l + c] = 0;
        D[4 * c] = 1;
        u[c] = 0;
      }
    /* D^-1 [U^T u] by the 3x3 Cholesky factor */
    double *DU = b + O_DU, *Du = b + O_DI;
    double X[3][7];
    for (int c = 0; c < 3; c++) {
      for (int j = 0; j < 6; j++) X[c][j] = U[3 * j + c];
      X[c][6] = u[c];
    }
    if (cholesky3_solve(D, &X[0][0], 7) != 0) return -1;
    for (int c = 0; c < 3; c++) {
      for (int j = 0; j < 6; j++) DU[6 * c + j] = X[c][j];
      Du[c] = X[c][6];
    }
    /* c = A_k - A_{k-1} at qdd = 0 */
    double Ap[6] = {0, 0, 0, a_base[0], a_base[1], a_base[2]};
    if (k > 0) spatial_accel(b - ARM_SPATIAL_STRIDE_, Ap);
    double *C = b + O_C;
    for (int i = 0; i < 6; i++) C[i] = Ak[i] - Ap[i], Ak[i] = Ap[i];
    if (k == 0) break;
    /* passed on: Ia = IA - U D^-1 U^T, pa = pA + Ia c + U D^-1 u */
    for (int i = 0; i < 6; i++) /* symmetric: the upper triangle, mirrored */
      for (int j = i; j < 6; j++)
        Ia[6 * i + j] = Ia[6 * j + i] =
            IA[6 * i + j] - U[3 * i] * DU[j] - U[3 * i + 1] * DU[6 + j] - U[3 * i + 2] * DU[12 + j];
    for (int i = 0; i < 6; i++) {
      double e = pA[i] + U[3 * i] * Du[0] + U[3 * i + 1] * Du[1] + U[3 * i + 2] * Du[2];
      for (int j = 0; j < 6; j++) e += Ia[6 * i + j] * C[j];
      pa[i] = e;
    }
  }
  /* outward: a' = a_parent + c, qdd = D^-1 u - D^-1 U^T a', a = a' + S qdd */
  double a[6] = {0, 0, 0, a_base[0], a_base[1], a_base[2]};
  for (int k = 0; k < m->n; k++) {
    const double *b = sc + (size_t)k * ARM_SPATIAL_STRIDE_, *S = b + O_TW;
    for (int i = 0; i < 6; i++) a[i] += b[O_C + i];
    double x[3];
    for (int c = 0; c < 3; c++) {
      double e = b[O_DI + c];
      for (int j = 0; j < 6; j++) e -= b[O_DU + 6 * c + j] * a[j];
      x[c] = e;
    }
    for (int c = 0; c < 3; c++) {
      qdd[3 * k + c] = x[c];
      for (int i = 0; i < 6; i++) a[i] += S[6 * c + i] * x[c];
    }
  }
  return 0;
}

int arm_spatial_accel(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                      const double *p, double *qdd) {
  double g[3];
  for (int i = 0; i < 3; i++) g[i] = -m->par.gravity_vector[i]; /* the base accelerates up */
  forward(m, d->spatial, q, qd, NULL, g);
  local_forces(m, q, qd, p, qdd);
  return articulated(m, d->spatial, g, qdd, qdd);
}

void arm_spatial_mass_matrix(const ArmModel *m, ArmData *d, const double *q, double *M) {
  const double zero[3] = {0, 0, 0};
  forward(m, d->spatial, q, NULL, NULL, zero);
  mass_matrix(m, d->spatial, M);
}

void arm_spatial_inverse_dynamics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                                  const double *qdd, const double *p, double *r) {
  net_force(m, d, q, qd, qdd, p, r);
  for (int i = 0; i < m->nq; i++) r[i] = -r[i];
  for (int k = 0; k < m->n; k++)
    if (held(m, k, 2)) r[3 * k + 2] = qdd[3 * k + 2];
}

void arm_spatial_static_residual(const ArmModel *m, ArmData *d, const double *q, const double *p,
                                 double *res) {
  net_force(m, d, q, NULL, NULL, p, res);
  for (int k = 0; k < m->n; k++)
    if (held(m, k, 2)) res[3 * k + 2] = -q[3 * k + 2]; /* rad: by held at 0 */
}

double arm_spatial_kinetic_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd) {
  const double zero[3] = {0, 0, 0};
  forward(m, d->spatial, q, qd, NULL, zero);
  double T = 0;
  for (int k = 0; k < m->n; k++) {
    const double *b = d->spatial + (size_t)k * ARM_SPATIAL_STRIDE_;
    double Iw[3];
    plate_inertia(b + O_R, m->inertia[k], b + O_W, Iw);
    T += 0.5 * m->mass[k] * dot(b + O_V, b + O_V) + 0.5 * dot(b + O_W, Iw);
  }
  return T;
}

double arm_spatial_potential_energy(const ArmModel *m, ArmData *d, const double *q, const double *p) {
  const double zero[3] = {0, 0, 0};
  forward(m, d->spatial, q, NULL, NULL, zero);
  double V = 0;
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i;
      const double *qk = q + 3 * k;
      V -= m->mass[k] * dot(m->par.gravity_vector, d->spatial + (size_t)k * ARM_SPATIAL_STRIDE_ + O_P);
      for (int a = 0; a < S->actuators; a++) {
        const double kk = S->n * stiffness(m, p[S->p0 + a]);
        const double e = qk[0] - S->radius * (S->cos_psi[a] * qk[1] + S->sin_psi[a] * qk[2]) - S->s0;
        V += 0.5 * kk * e * e;
      }
    }
  }
  return V;
}

double arm_spatial_pressure_work(const ArmModel *m, const double *q, const double *p) {
  double W = 0;
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    for (int i = 0; i < S->n; i++) {
      const double *qk = q + 3 * (S->first + i);
      for (int a = 0; a < S->actuators; a++) {
        const double F = m->par.force_gain * S->area * (p[S->p0 + a] - m->par.p_atm) * 1e3;
        W += F * (qk[0] - S->radius * (S->cos_psi[a] * qk[1] + S->sin_psi[a] * qk[2]) - S->s0);
      }
    }
  }
  return W;
}

void arm_spatial_frames(const ArmModel *m, ArmData *d, const double *q, double *P, double *R) {
  const double zero[3] = {0, 0, 0};
  forward(m, d->spatial, q, NULL, NULL, zero);
  for (int k = 0; k < m->n; k++) {
    const double *b = d->spatial + (size_t)k * ARM_SPATIAL_STRIDE_;
    if (P) memcpy(P + 3 * k, b + O_P, 3 * sizeof *P);
    if (R) memcpy(R + 9 * k, b + O_R, 9 * sizeof *R);
  }
}

void arm_spatial_module_point(const double *q, double f, double *p, double *R) {
  /* the arc's point at fraction f: the same map with (f s, f b) */
  const double qf[3] = {f * q[0], f * q[1], f * q[2]}, zero[3] = {0, 0, 0};
  Jet pj[3], Rj[9];
  double g0v[3], g1v[3];
  gfun(qf[1] * qf[1] + qf[2] * qf[2], g0v, g1v);
  module_map(qf, zero, g0v, g1v, pj, Rj);
  for (int i = 0; i < 3; i++) p[i] = pj[i].c[0];
  if (R)
    for (int i = 0; i < 9; i++) R[i] = Rj[i].c[0];
}

void arm_section_shapes(const ArmModel *m, const double *q, ArmSectionShape *out) {
  double P[3] = {0, 0, 0}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    double s = 0, bx = 0, by = 0;
    for (int i = 0; i < S->n; i++) {
      const double *qk = q + 3 * (S->first + i);
      double lp[3], lR[9], rp[3], Rn[9];
      arm_spatial_module_point(qk, 1, lp, lR);
      matvec(R, lp, rp);
      for (int c = 0; c < 3; c++) P[c] += rp[c];
      matmul(R, lR, Rn);
      memcpy(R, Rn, sizeof R);
      s += qk[0];
      bx += qk[1];
      by += qk[2];
    }
    ArmSectionShape *o = &out[j];
    o->s = s;
    o->theta = hypot(bx, by);
    o->phi = atan2(by, bx);
    o->kappa = o->theta / s;
    memcpy(o->tip, P, sizeof P);
  }
}
