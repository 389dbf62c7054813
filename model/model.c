/* The lumped N-module model: kinematics, mass matrix, forces, energies.
 *
 * Segment k (0-based) goes from P_{k-1} to P_k (P_{-1} = base at the origin):
 *   Delta_k = s_k c(theta_k) d(phi_k),  phi_k = alpha_{k-1} + beta theta_k,
 *   d(a) = (sin a, cos a), e(a) = d'(a) = (cos a, -sin a).
 * kinematics "paper": c = 1, beta = 0 (a straight segment, the bend lumped at its tip);
 * kinematics "arc":   c = sinc(theta/2), beta = 1/2 (the chord of a circular arc).
 * Its derivatives: dDelta/ds_k = c d = v_k, dDelta/dtheta_k = s c' d + s c beta e = w_k,
 * dDelta/dtheta_j = s c e = u_k for j < k. With prefix sums S_k = u_0 + ... + u_k the
 * Jacobian of mass point P_j is: column s_a -> v_a (a <= j); column theta_b -> A_b + S_j
 * (b <= j) with A_b = w_b - S_b. Suffix sums over masses then give M in O(N^2) and any
 * J^T f in O(N), so nothing here is worse than the Cholesky solve. */
#include "model.h"
#include "linalg.h"
#include "spatial.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) (arm_fail(err, "", __VA_ARGS__), NULL)

ArmModel *arm_model_build(const ArmParams *p, ArmError *err) {
  ArmParams r = *p;
  if (arm_params_resolve(&r, err) != 0) return NULL;
  ArmModel *m = calloc(1, sizeof *m);
  if (!m) return ERR("model: out of memory");
  m->par = r;
  m->arm = r.arm;
  if (r.arm != ARM_ARM_PLANAR) {
    /* the sections' modules one after the other; pressures section by section */
    int k = 0, np = 0;
    m->nsec = r.nsections;
    for (int j = 0; j < r.nsections; j++) {
      const ArmSectionParams *sp = &r.sections[j];
      ArmSectionModel *S = &m->sec[j];
      S->n = sp->modules;
      S->first = k;
      S->actuators = sp->actuators;
      S->planar = sp->actuators == 2;
      S->p0 = np;
      S->radius = sp->actuator_radius;
      S->s0 = sp->rest_length / sp->modules;
      S->area = M_PI * sp->sleeve_diameter * sp->sleeve_diameter / 4;
      for (int a = 0; a < sp->actuators; a++) {
        S->cos_psi[a] = cos(sp->actuator_angles_deg[a] * M_PI / 180);
        S->sin_psi[a] = sin(sp->actuator_angles_deg[a] * M_PI / 180);
      }
      for (int i = 0; i < sp->modules; i++, k++) {
        m->section_of[k] = (unsigned char)j;
        m->mass[k] = sp->masses[i];
        m->inertia[k] = sp->inertias[i];
        m->damp[k] = sp->damping[i];
        m->bend_damp[k] = sp->bending_damping[i];
      }
      np += sp->actuators;
    }
    m->n = k;
    m->nq = 3 * k;
    m->np = np;
    m->s0 = m->sec[0].s0;
    m->area = m->sec[0].area;
    m->lever = m->sec[0].radius;
    return m;
  }
  m->np = 2;
  m->n = r.modules;
  m->nq = 2 * r.modules;
  m->s0 = r.rest_length / r.modules;
  m->lever = r.rod_length / 2;
  m->area = M_PI * r.sleeve_diameter * r.sleeve_diameter / 4;
  for (int i = 0; i < m->n; i++) {
    m->mass[i] = r.masses[i];
    m->inertia[i] = r.inertias[i];
    m->damp[i] = r.damping[i];
    m->bend_damp[i] = r.bending_damping[i];
  }
  m->mass_suffix[m->n] = m->inertia_suffix[m->n] = 0;
  for (int i = m->n - 1; i >= 0; i--) {
    m->mass_suffix[i] = m->mass_suffix[i + 1] + m->mass[i];
    m->inertia_suffix[i] = m->inertia_suffix[i + 1] + m->inertia[i];
  }
  return m;
}

void arm_model_free(ArmModel *m) { free(m); }

ArmData *arm_data_create(const ArmModel *m) {
  ArmData *d = calloc(1, sizeof *d);
  if (!d) return NULL;
  int n = m->n, nq = m->nq;
  /* one block: q, qd, 9 kinematic arrays of 2N, mass matrix, force, work, and the
   * spatial arms' scratch */
  const size_t spatial = m->arm != ARM_ARM_PLANAR ? (size_t)arm_spatial_scratch(n) : 0;
  size_t count = (size_t)2 * nq + 9 * 2 * n + (size_t)nq * nq + nq + 8 * n + 8 + spatial;
  double *b = calloc(count, sizeof *b);
  if (!b) { free(d); return NULL; }
  d->block = b;
  d->m = m;
  d->q = b; b += nq;
  d->qd = b; b += nq;
  double **kin[] = {&d->kin.pos, &d->kin.v, &d->kin.w, &d->kin.u,
                    &d->kin.pre, &d->kin.bias, &d->kin.vel, &d->kin.axis,
                    &d->kin.seg_bias};
  for (size_t i = 0; i < sizeof kin / sizeof kin[0]; i++) { *kin[i] = b; b += 2 * n; }
  d->mass_matrix = b; b += (size_t)nq * nq;
  d->force = b; b += nq;
  d->work = b; b += 8 * n + 8;
  d->spatial = spatial ? b : NULL;
  d->rtol = 1e-6;
  d->atol = 1e-9;
  arm_data_reset(d);
  return d;
}

void arm_data_free(ArmData *d) {
  if (!d) return;
  if (d->release) d->release(d);
  free(d->block);
  free(d);
}

void arm_rest_state(const ArmModel *m, double *q) {
  if (m->arm != ARM_ARM_PLANAR) {
    for (int j = 0; j < m->nsec; j++)
      for (int i = 0; i < m->sec[j].n; i++) {
        double *qk = q + 3 * (m->sec[j].first + i);
        qk[0] = m->sec[j].s0;
        qk[1] = qk[2] = 0;
      }
    return;
  }
  for (int i = 0; i < m->n; i++) {
    q[i] = m->s0;
    q[m->n + i] = 0;
  }
}

void arm_data_reset(ArmData *d) {
  const ArmModel *m = d->m;
  arm_rest_state(m, d->q);
  memset(d->qd, 0, sizeof(double) * (size_t)m->nq);
  d->t = 0;
  for (int i = 0; i < m->np; i++) d->p[i] = m->par.p_atm;
  d->steps = 0;
  d->failed = 0;
  d->error[0] = '\0';
  if (d->release) d->release(d); /* the integrator starts anew from this state */
}

void arm_pressure_name(const ArmModel *m, int i, char *out, size_t out_sz) {
  if (m->arm == ARM_ARM_PLANAR) {
    snprintf(out, out_sz, "p%d", i + 1);
    return;
  }
  int j = 0;
  while (j + 1 < m->nsec && i >= m->sec[j + 1].p0) j++;
  snprintf(out, out_sz, "p_%d_%d", j + 1, i - m->sec[j].p0 + 1);
}

int arm_check_pressure_vector(const ArmModel *m, const double *p, const char *prefix, ArmError *err) {
  for (int i = 0; i < m->np; i++) {
    if (p[i] >= m->par.p_min && p[i] <= m->par.p_max) continue; /* NaN falls through */
    char name[16], field[48];
    arm_pressure_name(m, i, name, sizeof name);
    snprintf(field, sizeof field, "%s%s", prefix, name);
    const char *names[1] = {field};
    return arm_params_check_pressures(&m->par, p + i, 1, names, err);
  }
  return 0;
}

int arm_data_set_pressure_vector(ArmData *d, const double *p, int np, ArmError *err) {
  const ArmModel *m = d->m;
  if (np != m->np)
    return arm_fail(err, "pressures", "pressures: %d values given, this arm has %d", np, m->np);
  if (arm_check_pressure_vector(m, p, "", err)) return -1;
  for (int i = 0; i < np; i++) {
    if (p[i] != d->p[i]) d->pressures_changed = 1;
    d->p[i] = p[i];
  }
  return 0;
}

int arm_data_set_pressures(ArmData *d, double p1, double p2, ArmError *err) {
  const double v[2] = {p1, p2};
  return arm_data_set_pressure_vector(d, v, 2, err);
}

double arm_force(const ArmModel *m, double p_kpa) {
  return m->par.force_gain * m->area * (p_kpa - m->par.p_atm) * 1e3; /* kPa -> Pa */
}

double arm_actuator_stiffness(const ArmModel *m, double p_kpa) {
  return m->par.k0 + m->par.k1 * (p_kpa - m->par.p_atm);
}

/* sinc(x) = sin(x)/x and its first two derivatives, series near 0 where the closed
 * forms cancel (errors below 1e-14 on both sides of |x| = 0.2) */
static void sinc3(double x, double *f, double *f1, double *f2) {
  double x2 = x * x;
  if (fabs(x) < 0.2) {
    *f = 1 - x2 / 6 * (1 - x2 / 20 * (1 - x2 / 42 * (1 - x2 / 72 * (1 - x2 / 110))));
    *f1 = x * (-1.0 / 3 + x2 * (1.0 / 30 + x2 * (-1.0 / 840 + x2 * (1.0 / 45360 - x2 / 3991680))));
    *f2 = -1.0 / 3 + x2 * (1.0 / 10 + x2 * (-1.0 / 168 + x2 * (1.0 / 6480 - x2 / 443520)));
  } else {
    double s = sin(x), c = cos(x);
    *f = s / x;
    *f1 = (x * c - s) / x2;
    *f2 = ((2 - x2) * s - 2 * x * c) / (x2 * x);
  }
}

void arm_kinematics(const ArmModel *m, const double *q, const double *qd, ArmKin *k) {
  const int n = m->n;
  const int arc = m->par.kinematics == ARM_KIN_ARC;
  const double beta = arc ? 0.5 : 0.0;
  double alpha = 0, omega = 0;        /* rod direction and its rate before module i */
  double px = 0, pz = 0, vx = 0, vz = 0, ax = 0, az = 0, Sx = 0, Sz = 0;
  for (int i = 0; i < n; i++) {
    const double s = q[i], th = q[n + i];
    const double sd = qd ? qd[i] : 0, thd = qd ? qd[n + i] : 0;
    double c = 1, c1 = 0, c2 = 0;
    if (arc) { /* c(theta) = sinc(theta/2) */
      sinc3(0.5 * th, &c, &c1, &c2);
      c1 *= 0.5;
      c2 *= 0.25;
    }
    const double phi = alpha + beta * th, phid = omega + beta * thd;
    const double dx = sin(phi), dz = cos(phi), ex = dz, ez = -dx;
    k->axis[2 * i] = sin(alpha);
    k->axis[2 * i + 1] = cos(alpha);
    k->v[2 * i] = c * dx;
    k->v[2 * i + 1] = c * dz;
    k->w[2 * i] = s * c1 * dx + s * c * beta * ex;
    k->w[2 * i + 1] = s * c1 * dz + s * c * beta * ez;
    k->u[2 * i] = s * c * ex;
    k->u[2 * i + 1] = s * c * ez;
    Sx += k->u[2 * i];
    Sz += k->u[2 * i + 1];
    k->pre[2 * i] = Sx;
    k->pre[2 * i + 1] = Sz;
    px += s * c * dx;
    pz += s * c * dz;
    k->pos[2 * i] = px;
    k->pos[2 * i + 1] = pz;
    /* velocity of the segment: v sd + w thd + u omega */
    vx += k->v[2 * i] * sd + k->w[2 * i] * thd + k->u[2 * i] * omega;
    vz += k->v[2 * i + 1] * sd + k->w[2 * i + 1] * thd + k->u[2 * i + 1] * omega;
    k->vel[2 * i] = vx;
    k->vel[2 * i + 1] = vz;
    /* velocity-product part of the segment's acceleration (the terms without qdd) */
    const double bd = 2 * sd * c1 * thd + s * c2 * thd * thd - s * c * phid * phid;
    const double be = 2 * sd * c * phid + 2 * s * c1 * thd * phid;
    k->seg_bias[2 * i] = bd * dx + be * ex;
    k->seg_bias[2 * i + 1] = bd * dz + be * ez;
    ax += k->seg_bias[2 * i];
    az += k->seg_bias[2 * i + 1];
    k->bias[2 * i] = ax;
    k->bias[2 * i + 1] = az;
    alpha += th;
    omega += thd;
  }
}

/* r = sum_j J_j^T f_j for per-mass-point forces f (2N), in O(N). */
static void jacobian_transpose(const ArmModel *m, const ArmKin *k, const double *f, double *r) {
  const int n = m->n;
  double Fx = 0, Fz = 0, G = 0; /* suffix sums of f and of S_j . f_j */
  for (int i = n - 1; i >= 0; i--) {
    Fx += f[2 * i];
    Fz += f[2 * i + 1];
    G += k->pre[2 * i] * f[2 * i] + k->pre[2 * i + 1] * f[2 * i + 1];
    const double Ax = k->w[2 * i] - k->pre[2 * i], Az = k->w[2 * i + 1] - k->pre[2 * i + 1];
    r[i] = k->v[2 * i] * Fx + k->v[2 * i + 1] * Fz;
    r[n + i] = Ax * Fx + Az * Fz + G;
  }
}

void arm_mass_matrix(const ArmModel *m, const ArmKin *k, double *M) {
  const int n = m->n, nq = m->nq;
  /* suffix sums over mass points j >= c: mu (kg), sigma = sum m_j S_j, tau = sum m_j S_j.S_j,
   * computed on the fly from the last module back */
  double mu = 0, sgx = 0, sgz = 0, tau = 0;
  for (int c = n - 1; c >= 0; c--) {
    const double mj = m->mass[c], Sx = k->pre[2 * c], Sz = k->pre[2 * c + 1];
    mu += mj;
    sgx += mj * Sx;
    sgz += mj * Sz;
    tau += mj * (Sx * Sx + Sz * Sz);
    /* row/column c against every a <= c: the entries whose max index is c */
    const double vcx = k->v[2 * c], vcz = k->v[2 * c + 1];
    const double Acx = k->w[2 * c] - Sx, Acz = k->w[2 * c + 1] - Sz;
    for (int a = 0; a <= c; a++) {
      const double vax = k->v[2 * a], vaz = k->v[2 * a + 1];
      const double Aax = k->w[2 * a] - k->pre[2 * a], Aaz = k->w[2 * a + 1] - k->pre[2 * a + 1];
      const double ss = mu * (vax * vcx + vaz * vcz);
      const double s_a_th_c = vax * (mu * Acx + sgx) + vaz * (mu * Acz + sgz);
      const double s_c_th_a = vcx * (mu * Aax + sgx) + vcz * (mu * Aaz + sgz);
      const double tt = mu * (Aax * Acx + Aaz * Acz) + (Aax + Acx) * sgx + (Aaz + Acz) * sgz + tau;
      M[a * nq + c] = M[c * nq + a] = ss;
      M[a * nq + (n + c)] = M[(n + c) * nq + a] = s_a_th_c;
      M[c * nq + (n + a)] = M[(n + a) * nq + c] = s_c_th_a;
      M[(n + a) * nq + (n + c)] = M[(n + c) * nq + (n + a)] = tt;
    }
  }
  /* rods: abs, 1/2 I_k (sum_{j<=k} thetad_j)^2; paper, 1/2 I_k sum_{j<=k} thetad_j^2 */
  for (int a = 0; a < n; a++) {
    if (m->par.rotation == ARM_ROT_ABS) {
      for (int b = 0; b < n; b++) M[(n + a) * nq + (n + b)] += m->inertia_suffix[a > b ? a : b];
    } else {
      M[(n + a) * nq + (n + a)] += m->inertia_suffix[a];
    }
  }
}

/* springs and dampers of module i: actuator lengths s +/- (l/2) theta */
static void spring_damper(const ArmModel *m, const double *q, const double *qd, const double *p,
                          double *f) {
  const int n = m->n;
  const double p1 = p[0], p2 = p[1];
  const double k1 = n * arm_actuator_stiffness(m, p1), k2 = n * arm_actuator_stiffness(m, p2);
  const double L = m->lever, s0 = m->s0;
  for (int i = 0; i < n; i++) {
    const double e1 = q[i] + L * q[n + i] - s0, e2 = q[i] - L * q[n + i] - s0;
    f[i] -= k1 * e1 + k2 * e2;
    f[n + i] -= L * (k1 * e1 - k2 * e2);
    if (qd) { /* the struts' dampers (eq. 6) and the bending damper */
      const double c = m->damp[i];
      f[i] -= 2 * c * qd[i];
      f[n + i] -= (2 * c * L * L + m->bend_damp[i]) * qd[n + i];
    }
  }
}

void arm_actuation_force(const ArmModel *m, const ArmKin *k, const double *p, double *Q,
                         double *work) {
  const int n = m->n;
  const double p1 = p[0], p2 = p[1];
  const double F1 = arm_force(m, p1), F2 = arm_force(m, p2), L = m->lever;
  if (m->par.actuation == ARM_ACT_WORK) {
    for (int i = 0; i < n; i++) {
      Q[i] = F1 + F2;
      Q[n + i] = L * (F1 - F2);
    }
    return;
  }
  /* (F1 + F2) at P_k along module k's base axis, and (l/2)(F1 - F2) on rod k, which
   * turns with every theta_i, i <= k: eqs. 7-12 for N = 3 */
  double *fk = work;
  for (int i = 0; i < n; i++) {
    fk[2 * i] = (F1 + F2) * k->axis[2 * i];
    fk[2 * i + 1] = (F1 + F2) * k->axis[2 * i + 1];
  }
  jacobian_transpose(m, k, fk, Q);
  for (int i = 0; i < n; i++) Q[n + i] += L * (F1 - F2) * (n - i);
}

void arm_generalized_force(const ArmModel *m, const ArmKin *k, const double *q,
                           const double *qd, const double *p, double *f, double *work) {
  const int n = m->n;
  /* gravity and velocity-product terms act through the mass points: m_j (g z - bias_j) */
  double *fm = work, *Q = work + 2 * n;
  const double g = m->par.gravity;
  for (int i = 0; i < n; i++) {
    fm[2 * i] = -m->mass[i] * (qd ? k->bias[2 * i] : 0);
    fm[2 * i + 1] = m->mass[i] * (g - (qd ? k->bias[2 * i + 1] : 0));
  }
  jacobian_transpose(m, k, fm, f);
  spring_damper(m, q, qd, p, f);
  arm_actuation_force(m, k, p, Q, work + 4 * n);
  for (int i = 0; i < m->nq; i++) f[i] += Q[i];
}

void arm_potential_gradient(const ArmModel *m, ArmData *d, const double *q, const double *p,
                            double *dV) {
  const int n = m->n;
  if (m->arm != ARM_ARM_PLANAR) {
    arm_spatial_static_residual(m, d, q, p, dV);
    for (int i = 0; i < m->nq; i++) dV[i] = -dV[i];
    return;
  }
  double *fm = d->work;
  arm_kinematics(m, q, NULL, &d->kin);
  for (int i = 0; i < n; i++) {
    fm[2 * i] = 0;
    fm[2 * i + 1] = m->mass[i] * m->par.gravity;
  }
  jacobian_transpose(m, &d->kin, fm, dV); /* the gravity force, -dV_g/dq */
  spring_damper(m, q, NULL, p, dV);
  for (int i = 0; i < m->nq; i++) dV[i] = -dV[i];
}

/* Forward dynamics: M(q) qdd = f(q, qd), M formed in O(N^2) and factored by Cholesky.
 * (An O(N) articulated-body recursion was tried: the rods' tiny inertias make it lose
 * digits exponentially with N, 1e-3 relative at N = 20. M stays well conditioned.) */
void arm_mass(const ArmModel *m, ArmData *d, const double *q, double *M) {
  if (m->arm != ARM_ARM_PLANAR) {
    arm_spatial_mass_matrix(m, d, q, M);
    return;
  }
  arm_kinematics(m, q, NULL, &d->kin);
  arm_mass_matrix(m, &d->kin, M);
}

int arm_accel(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *p,
              double *qdd) {
  if (m->arm != ARM_ARM_PLANAR) return arm_spatial_accel(m, d, q, qd, p, qdd);
  arm_kinematics(m, q, qd, &d->kin);
  arm_mass_matrix(m, &d->kin, d->mass_matrix);
  arm_generalized_force(m, &d->kin, q, qd, p, qdd, d->work);
  return arm_cholesky_solve(d->mass_matrix, m->nq, qdd);
}

void arm_inverse_dynamics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                          const double *qdd, const double *p, double *r) {
  const int n = m->n;
  if (m->arm != ARM_ARM_PLANAR) {
    arm_spatial_inverse_dynamics(m, d, q, qd, qdd, p, r);
    return;
  }
  ArmKin *k = &d->kin;
  /* M qdd = sum_j m_j J_j^T (J_j qdd) + rods: the velocity recursion run on qdd gives J_j qdd */
  arm_kinematics(m, q, qdd, k);
  double *fm = d->work, *Mq = d->work + 2 * n;
  for (int i = 0; i < 2 * n; i++) fm[i] = m->mass[i / 2] * k->vel[i];
  jacobian_transpose(m, k, fm, Mq);
  double prefix = 0, suffix = 0;
  for (int i = 0; i < n; i++) prefix += qdd[n + i];
  for (int i = n - 1; i >= 0; i--) {
    if (m->par.rotation == ARM_ROT_ABS) {
      /* sum over rods k >= i of I_k (thetadd_1 + ... + thetadd_k) */
      suffix += m->inertia[i] * prefix;
      prefix -= qdd[n + i];
      Mq[n + i] += suffix;
    } else {
      Mq[n + i] += m->inertia_suffix[i] * qdd[n + i];
    }
  }
  for (int i = 0; i < m->nq; i++) r[i] = Mq[i];
  arm_kinematics(m, q, qd, k);
  arm_generalized_force(m, k, q, qd, p, d->force, d->work);
  for (int i = 0; i < m->nq; i++) r[i] -= d->force[i];
}

void arm_static_residual(const ArmModel *m, ArmData *d, const double *q, const double *p,
                         double *res) {
  if (m->arm != ARM_ARM_PLANAR) {
    arm_spatial_static_residual(m, d, q, p, res);
    return;
  }
  arm_kinematics(m, q, NULL, &d->kin);
  arm_generalized_force(m, &d->kin, q, NULL, p, res, d->work);
}

double arm_kinetic_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd) {
  if (m->arm != ARM_ARM_PLANAR) return arm_spatial_kinetic_energy(m, d, q, qd);
  arm_kinematics(m, q, qd, &d->kin);
  double T = 0, omega = 0, sq = 0;
  for (int i = 0; i < m->n; i++) {
    const double vx = d->kin.vel[2 * i], vz = d->kin.vel[2 * i + 1], thd = qd[m->n + i];
    T += 0.5 * m->mass[i] * (vx * vx + vz * vz);
    omega += thd;
    sq += thd * thd;
    T += 0.5 * m->inertia[i] * (m->par.rotation == ARM_ROT_ABS ? omega * omega : sq);
  }
  return T;
}

double arm_potential_energy(const ArmModel *m, ArmData *d, const double *q, const double *p) {
  if (m->arm != ARM_ARM_PLANAR) return arm_spatial_potential_energy(m, d, q, p);
  const int n = m->n;
  const double p1 = p[0], p2 = p[1];
  arm_kinematics(m, q, NULL, &d->kin);
  const double k1 = n * arm_actuator_stiffness(m, p1), k2 = n * arm_actuator_stiffness(m, p2);
  double V = 0;
  for (int i = 0; i < n; i++) {
    const double e1 = q[i] + m->lever * q[n + i] - m->s0, e2 = q[i] - m->lever * q[n + i] - m->s0;
    V += -m->mass[i] * m->par.gravity * d->kin.pos[2 * i + 1];
    V += 0.5 * k1 * e1 * e1 + 0.5 * k2 * e2 * e2;
  }
  return V;
}

ArmShape arm_shape(const ArmModel *m, const double *q) {
  ArmShape sh = {0, 0, {0, 0}};
  double pos[2];
  for (int i = 0; i < m->n; i++) {
    sh.s += q[i];
    sh.theta += q[m->n + i];
  }
  arm_module_polyline(m, q, m->n - 1, 0, 1, pos);
  sh.tip[0] = pos[0];
  sh.tip[1] = pos[1];
  return sh;
}

int arm_module_polyline(const ArmModel *m, const double *q, int k, double offset, int npts,
                        double *xz) {
  if (k < 0 || k >= m->n || npts < 1) return -1;
  const int arc = m->par.kinematics == ARM_KIN_ARC;
  /* walk to the base of module k */
  double alpha = 0, bx = 0, bz = 0;
  for (int i = 0; i < k; i++) {
    const double s = q[i], th = q[m->n + i];
    const double c = arc ? (fabs(th) < 1e-12 ? 1.0 : sin(0.5 * th) / (0.5 * th)) : 1.0;
    const double phi = alpha + (arc ? 0.5 * th : 0);
    bx += s * c * sin(phi);
    bz += s * c * cos(phi);
    alpha += th;
  }
  const double s = q[k], th = q[m->n + k];
  /* points at fraction f of the module, f = 1 for a single point (its tip) */
  for (int j = 0; j < npts; j++) {
    const double f = npts == 1 ? 1.0 : (double)j / (npts - 1);
    double x, z, dir;
    if (arc) {
      const double a = f * th, c = fabs(a) < 1e-12 ? 1.0 : sin(0.5 * a) / (0.5 * a);
      x = bx + f * s * c * sin(alpha + 0.5 * a);
      z = bz + f * s * c * cos(alpha + 0.5 * a);
      dir = alpha + a;
    } else {
      /* straight segment along alpha; the rod at its tip turns to alpha + theta */
      x = bx + f * s * sin(alpha);
      z = bz + f * s * cos(alpha);
      dir = f < 1 ? alpha : alpha + th;
    }
    /* offset along e(dir), the +x side of the unbent arm: actuator 1 (longer when
     * theta > 0, the outside of a +x bend) is at -l/2, actuator 2 at +l/2 */
    xz[2 * j] = x + offset * cos(dir);
    xz[2 * j + 1] = z - offset * sin(dir);
  }
  return 0;
}
