/* Inverse statics (pressures for a wanted shape) and modal analysis at a steady state. */
#include "analysis.h"
#include "numeric.h"
#include "model.h"
#include "validate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_fail(err, "", __VA_ARGS__)

const char *arm_coordinate_name(const ArmModel *m, int i, char *buf, int buf_sz) {
  for (int u = 0; u < m->view.ncoord; u++)
    if (m->view.coord[u].q == i) {
      snprintf(buf, (size_t)buf_sz, "%s", m->view.coord[u].name);
      return buf;
    }
  snprintf(buf, (size_t)buf_sz, "q%d", i + 1);
  return buf;
}

/* --- inverse statics --- */

typedef struct {
  const ArmModel *m;
  ArmData *d;
  double s, theta;        /* target: m, rad */
  double q[ARM_MAX_Q];    /* last steady state, the next solve's warm start */
  int have_q;
} InvCtx;

/* u in R maps onto [p_min, p_max] smoothly (so the bounds cannot be crossed) */
static double u_to_p(const ArmModel *m, double u) {
  return m->par.p_min + (m->par.p_max - m->par.p_min) * 0.5 * (1 + sin(u));
}
static double p_to_u(const ArmModel *m, double p) {
  double f = 2 * (p - m->par.p_min) / (m->par.p_max - m->par.p_min) - 1;
  return asin(fmax(-1.0, fmin(1.0, f)));
}

static int inv_solve(InvCtx *c, double p1, double p2, ArmShape *sh) {
  ArmEquilibrium info;
  ArmError err = {0};
  double q[ARM_MAX_Q];
  if (arm_equilibrium(c->m, c->d, (const double[]){p1, p2}, c->have_q ? c->q : NULL, q, &info, &err))
    return -1;
  memcpy(c->q, q, sizeof(double) * (size_t)c->m->nq);
  c->have_q = 1;
  *sh = arm_shape(c->m, q);
  return 0;
}

static int inv_residuals(const double *u, double *r, void *ctx) {
  InvCtx *c = ctx;
  ArmShape sh;
  if (inv_solve(c, u_to_p(c->m, u[0]), u_to_p(c->m, u[1]), &sh)) return -1;
  r[0] = (sh.s - c->s) / ARM_FIT_SCALE_S_M;
  r[1] = (sh.theta - c->theta) * (180.0 / M_PI) / ARM_FIT_SCALE_THETA_DEG;
  return 0;
}

int arm_inverse(const ArmModel *m, ArmData *d, double s_target, double theta_target,
                double *p1, double *p2, double *q, ArmShape *reached, ArmError *err) {
  InvCtx c = {m, d, s_target, theta_target, {0}, 0};
  /* start from the closest point of a coarse grid over the working range */
  const int G = 7;
  double best = INFINITY, u[2] = {0, 0}, r[2];
  for (int i = 0; i < G; i++)
    for (int j = 0; j < G; j++) {
      int jj = i % 2 ? G - 1 - j : j;  /* serpentine: each solve warm-starts the next */
      double a = m->par.p_min + (m->par.p_max - m->par.p_min) * i / (G - 1);
      double b = m->par.p_min + (m->par.p_max - m->par.p_min) * jj / (G - 1);
      double uu[2] = {p_to_u(m, a), p_to_u(m, b)};
      if (inv_residuals(uu, r, &c)) continue;
      double e = r[0] * r[0] + r[1] * r[1];
      if (e < best) {
        best = e;
        u[0] = uu[0];
        u[1] = uu[1];
      }
    }
  if (!isfinite(best)) return ERR("inverse: no steady state anywhere on the pressure grid");
  /* keep the start strictly inside, where the mapping's slope is not zero */
  for (int k = 0; k < 2; k++) u[k] = fmax(-1.4, fmin(1.4, u[k]));
  double chi2;
  int it;
  ArmError why;
  if (arm_least_squares(inv_residuals, &c, 2, 2, u, 100, NULL, &chi2, &it, &why))
    return ERR("inverse: %s", why.message);
  *p1 = u_to_p(m, u[0]);
  *p2 = u_to_p(m, u[1]);
  c.have_q = 0;  /* a clean solve at the answer, as `equilibrium` would do it */
  if (inv_solve(&c, *p1, *p2, reached)) return ERR("inverse: no steady state at the optimum");
  memcpy(q, c.q, sizeof(double) * (size_t)m->nq);
  return fabs(reached->s - s_target) < 1e-6 && fabs(reached->theta - theta_target) < 1e-5 ? 0 : 1;
}

/* --- inverse statics: a section's shape or the arm's tip --- */

typedef struct {
  const ArmModel *m;
  ArmData *d;
  int tip;                /* 1: the arm's tip at target (m); 0: section sec's s, bend vector */
  int sec;                /* the section solved for (tip: all of them) */
  int first, count;       /* the pressures solved for: p[first .. first + count) */
  double p[ARM_MAX_PRESSURES]; /* the others', held */
  double target[3];       /* tip: x, y, z (m); section: s (m), theta cos phi, theta sin phi (rad) */
  double eps;             /* weight of the pressures' least-squares term */
  double q[ARM_MAX_Q];
  int have_q;
} SpatialInv;

static void spatial_reached(const SpatialInv *c, const double *q, double *got) {
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(c->m, q, sh);
  if (c->tip) {
    memcpy(got, sh[c->m->nsec - 1].tip, 3 * sizeof *got);
    return;
  }
  const ArmSectionShape *s = &sh[c->sec];
  got[0] = s->s;
  got[1] = s->theta * cos(s->phi);
  got[2] = s->theta * sin(s->phi);
}

/* the targets' misses in their scales (tip: 1 mm; section: the calibration's 5 mm and
 * 5 deg), then eps (p - p_atm)/(p_max - p_min) per pressure: the least sum of squares
 * among the pressures that reach it, for a redundant arm */
static int spatial_residuals(const double *u, double *r, void *ctx) {
  SpatialInv *c = ctx;
  const ArmModel *m = c->m;
  double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q], got[3];
  memcpy(p, c->p, sizeof p);
  for (int i = 0; i < c->count; i++) p[c->first + i] = u_to_p(m, u[i]);
  ArmEquilibrium info;
  ArmError err = {0};
  if (arm_equilibrium(m, c->d, p, c->have_q ? c->q : NULL, q, &info, &err)) return -1;
  memcpy(c->q, q, sizeof(double) * (size_t)m->nq);
  c->have_q = 1;
  spatial_reached(c, q, got);
  for (int k = 0; k < 3; k++) {
    const double scale = c->tip ? 1e-3 : k == 0 ? ARM_FIT_SCALE_S_M : ARM_FIT_SCALE_THETA_DEG * M_PI / 180;
    r[k] = (got[k] - c->target[k]) / scale;
  }
  for (int i = 0; i < c->count; i++)
    r[3 + i] = c->eps * (p[c->first + i] - m->par.p_atm) / (m->par.p_max - m->par.p_min);
  return 0;
}

static double miss(const double *r) { return r[0] * r[0] + r[1] * r[1] + r[2] * r[2]; }

int arm_inverse_reach(const ArmModel *m, ArmData *d, int section, const double *target, double *p,
                      double *q, double *reached, ArmError *err) {
  if (section < -1 || section >= m->nsec) return ERR("inverse: section %d of %d", section + 1, m->nsec);
  const int tip = section < 0;
  SpatialInv c = {m, d, tip, tip ? 0 : section, tip ? 0 : m->sec[section].p0,
                  tip ? m->np : m->sec[section].actuators, {0}, {target[0], target[1], target[2]}, 0, {0}, 0};
  memcpy(c.p, p, sizeof(double) * (size_t)m->np);
  const int n = c.count, nr = 3 + n;
  /* redundant (more pressures than the 3 targets): continuation on the pressures'
   * weight; exactly determined: no weight */
  const int redundant = n > 3;
  double u[ARM_MAX_PRESSURES], best_u[ARM_MAX_PRESSURES], r[3 + ARM_MAX_PRESSURES], best = INFINITY;
  /* starts: each section pressed on the side away from the target's direction (a bend
   * goes away from its high pressures), at two levels, and the middle of the range */
  const double dir = tip ? atan2(target[1], target[0]) : atan2(target[2], target[1]);
  for (int start = 0; start < 3; start++) {
    for (int j = 0; j < m->nsec; j++)
      for (int a = 0; a < m->sec[j].actuators; a++) {
        const int i = m->sec[j].p0 + a - c.first;
        if (i < 0 || i >= n) continue;
        const double psi = atan2(m->sec[j].sin_psi[a], m->sec[j].cos_psi[a]);
        const double f = start == 2 ? 0.5 : (start ? 0.8 : 0.4) * fmax(0, -cos(psi - dir));
        u[i] = fmax(-1.4, fmin(1.4, p_to_u(m, m->par.p_min + f * (m->par.p_max - m->par.p_min))));
      }
    c.have_q = 0;
    if (spatial_residuals(u, r, &c) == 0 && miss(r) < best) {
      best = miss(r);
      memcpy(best_u, u, sizeof(double) * (size_t)n);
    }
  }
  if (!isfinite(best)) return ERR("inverse: no steady state at any start");
  memcpy(u, best_u, sizeof(double) * (size_t)n);
  static const double weights[] = {1e-1, 1e-2, 1e-3, 1e-4};
  for (int k = 0; k < (redundant ? 4 : 1); k++) {
    c.eps = redundant ? weights[k] : 0;
    double chi2;
    int it;
    ArmError why;
    /* a stage that runs out of iterations still hands on its best point; whether the
     * target is reached is judged below, by the steady state itself */
    arm_least_squares(spatial_residuals, &c, n, nr, u, 500, NULL, &chi2, &it, &why);
  }
  for (int i = 0; i < n; i++) p[c.first + i] = u_to_p(m, u[i]);
  ArmEquilibrium info;
  ArmError why = {0};
  if (arm_equilibrium(m, d, p, NULL, q, &info, &why)) return ERR("inverse: no steady state at the optimum");
  spatial_reached(&c, q, reached);
  /* reached: within 0.1 mm (tip), or 1e-6 m and 1e-5 rad (section) */
  double worst = 0;
  for (int k = 0; k < 3; k++) worst = fmax(worst, fabs(reached[k] - target[k]) / (tip ? 1e-4 : k ? 1e-5 : 1e-6));
  return worst <= 1 ? 0 : 1;
}

/* --- workspace --- */

int arm_sweep_columns(const ArmModel *m) { return m->np + m->view.nread; }

long arm_sweep_chunk_points(const ArmModel *m, int G) {
  /* whole lines of the last pressure, about 64 points: tens of milliseconds of work, a
   * cold start (a few more Newton steps) in every 64 solves */
  (void)m;
  const long lines = G >= 64 ? 1 : 64 / G;
  return lines * G;
}

int arm_sweep_chunk(const ArmModel *m, ArmData *d, int G, long first, long count, double *rows, ArmError *err) {
  const int np = m->np, nc = arm_sweep_columns(m);
  const double total = pow(G, np);
  if (G < 2) return ERR("sweep: grid %d is below 2", G);
  if (total > ARM_SWEEP_MAX_GRID)
    return ERR("sweep: %d^%d = %.3g steady states; at most %.0e", G, np, total, ARM_SWEEP_MAX_GRID);
  if (first < 0 || count < 0 || first + count > (long)total || first % G || count % G)
    return ERR("sweep: points %ld..%ld are not whole lines of the %.0f", first, first + count, total);
  double q[ARM_MAX_Q], prev[ARM_MAX_Q], p[ARM_MAX_PRESSURES];
  int have_prev = 0;
  /* the chunk's lines walked alternately forward and back along the last pressure, so
   * each solve warm-starts from a neighbour's; the first from rest, so that a chunk's
   * rows depend on nothing outside it (any split of the chunks gives the same bytes) */
  for (long j = 0; j < count; j++) {
    const long line = j / G, along = j % G;
    const long k = first + line * G + (line % 2 ? G - 1 - along : along); /* lexicographic */
    long rest = k;
    for (int i = np - 1; i >= 0; i--) {
      const int dgt = (int)(rest % G);
      rest /= G;
      p[i] = m->par.p_min + (m->par.p_max - m->par.p_min) * dgt / (G - 1);
    }
    ArmEquilibrium info;
    ArmError why;
    if (arm_equilibrium(m, d, p, have_prev ? prev : NULL, q, &info, &why)) {
      char at[160];
      int n = 0;
      for (int i = 0; i < np && n < (int)sizeof at - 24; i++)
        n += snprintf(at + n, sizeof at - (size_t)n, "%s%s = %g", i ? ", " : "", m->view.pressure[i], p[i]);
      return ERR("sweep: no steady state at %s kPa: %s", at, why.message);
    }
    memcpy(prev, q, sizeof(double) * (size_t)m->nq);
    have_prev = 1;
    double *row = rows + (size_t)(k - first) * nc;
    memcpy(row, p, sizeof(double) * (size_t)np);
    arm_readouts(m, q, row + np);
  }
  return 0;
}

int arm_sweep(const ArmModel *m, ArmData *d, int G, double *rows, ArmError *err) {
  const double total = pow(G, m->np);
  if (G < 2) return ERR("sweep: grid %d is below 2", G);
  if (total > ARM_SWEEP_MAX_POINTS)
    return ERR("sweep: %d^%d = %.0f steady states; at most %d", G, m->np, total, ARM_SWEEP_MAX_POINTS);
  const long B = arm_sweep_chunk_points(m, G), n = (long)total;
  for (long first = 0; first < n; first += B) {
    const long count = first + B <= n ? B : n - first;
    if (arm_sweep_chunk(m, d, G, first, count, rows + (size_t)first * arm_sweep_columns(m), err)) return -1;
  }
  return 0;
}

/* --- modes --- */

const char *arm_damper_name(int damper) { return damper == ARM_DAMPER_BENDING ? "bending" : "struts"; }

static int cmp_mode(const void *a, const void *b) {
  const ArmMode *x = a, *y = b;
  return (x->frequency_hz > y->frequency_hz) - (x->frequency_hz < y->frequency_hz);
}

/* adds the power the struts' dampers (sum_a c dL_a/dt^2) and the bending dampers
 * (c_b |bend rate|^2) take at velocities v (nq) */
static void damper_powers(const ArmModel *m, const double *v, double *struts, double *bending) {
  for (int k = 0; k < m->n; k++) {
    const ArmSectionModel *S = &m->sec[m->section_of[k]];
    const double *vk = v + m->qadr[k], vy = m->nv[k] > 2 ? vk[2] : 0;
    for (int a = 0; a < S->actuators; a++) {
      const double Ld = vk[0] - S->radius * (S->cos_psi[a] * vk[1] + S->sin_psi[a] * vy);
      *struts += m->damp[k] * Ld * Ld;
    }
    *bending += m->bend_damp[k] * (vk[1] * vk[1] + vy * vy);
  }
}

int arm_modes(const ArmModel *m, ArmData *d, const double *q_eq, const double *p,
              ArmMode *modes, ArmError *err) {
  const int nq = m->nq, nx = 2 * nq;
  double *A = calloc((size_t)nx * nx * 3 + 5 * (size_t)nx, sizeof(double));
  if (!A) return ERR("modes: out of memory");
  double *vre = A + (size_t)nx * nx, *vim = vre + (size_t)nx * nx, *re = vim + (size_t)nx * nx;
  double *im = re + nx, *x = im + nx, *y = x + nx, *acc = y + nx; /* acc: 2 x nq */
  int rc = -1;
  /* first-order system x = (q, qd): dq/dt = qd, dqd/dt = qdd(q, qd); central differences
   * of qdd about the steady state (qd = 0) */
  memcpy(x, q_eq, sizeof(double) * (size_t)nq);
  for (int j = 0; j < nx; j++) {
    double h = j < nq ? 1e-6 * fmax(fabs(x[j]), 0.01) : 1e-6;
    for (int side = 0; side < 2; side++) {
      memcpy(y, x, sizeof(double) * (size_t)nx);
      y[j] += side ? -h : h;
      if (arm_accel(m, d, y, y + nq, p, acc + side * nq) != 0) {
        ERR("modes: the mass matrix is not positive definite at the steady state");
        goto done;
      }
    }
    for (int i = 0; i < nq; i++) {
      A[(size_t)i * nx + j] = j == nq + i ? 1.0 : 0.0;
      A[(size_t)(nq + i) * nx + j] = (acc[i] - acc[nq + i]) / (2 * h);
    }
  }
  /* the mass matrix diagonal weighs the eigenvector's coordinates by kinetic energy */
  arm_mass(m, d, q_eq, d->mass_matrix);
  if (arm_eigen_nonsymm(A, nx, re, im, vre, vim) != 0) {
    ERR("modes: the eigenvalue solver did not converge");
    goto done;
  }
  int count = 0;
  for (int k = 0; k < nx; k++) {
    if (im[k] < 0) continue;  /* the conjugate of a pair kept once */
    ArmMode *md = &modes[count++];
    md->re = re[k];
    md->im = im[k];
    double mag = hypot(re[k], im[k]);
    md->frequency_hz = mag / (2 * M_PI);
    md->damping_ratio = mag > 0 ? -re[k] / mag : 1.0;
    /* the power each kind of damper takes at the mode's velocities (the qd part) */
    double struts = 0, bending = 0;
    for (int part = 0; part < 2; part++) {
      const double *v = part ? vim : vre;
      for (int i = 0; i < nq; i++) x[nq + i] = v[(size_t)(nq + i) * nx + k];
      damper_powers(m, x + nq, &struts, &bending);
    }
    md->damper = bending > struts ? ARM_DAMPER_BENDING : ARM_DAMPER_STRUTS;
    double big = -1;
    md->coordinate = 0;
    for (int i = 0; i < nq; i++) {
      double w = hypot(vre[(size_t)i * nx + k], vim[(size_t)i * nx + k]) *
                 sqrt(d->mass_matrix[(size_t)i * nq + i]);
      if (w > big) {
        big = w;
        md->coordinate = i;
      }
    }
  }
  qsort(modes, (size_t)count, sizeof *modes, cmp_mode);
  rc = count;
done:
  free(A);
  return rc;
}
