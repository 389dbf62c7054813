/* Closed loops (control.h): the feed-forward knots, the statics Jacobians, the PI tick
 * and the loop runner. */
#include "control.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "linalg.h"
#include "numeric.h"
#include "simulate.h"
#include "validate.h"

#define ERR(...) arm_fail(err, "", __VA_ARGS__)

/* Default gains. From the correction v (m of tip) through J^+ the tip's response is
 * statically 1 (J^+ inverts the statics), along the arm's axis almost at once (axial
 * modes near 1e3 1/s), across it a lag of 1.5-3 s (Octarm's overdamped bending modes,
 * armsim modes). Through a sensor delay of D ticks a quasi-static loop of gain kp
 * diverges once kp nears 1 (z^D + kp = 0); measured on the shipped circle, kp 4, ki 2
 * gives 0.9 mm settled RMS undelayed but diverges at a 50 ms delay, kp 0.5 at 50 ms
 * too. kp 0.2, ki 1 (the integral's time constant 1 s, well inside the 10 ms ticks and
 * under the bending lag) stays stable to a 50 ms delay: 0.72 mm undelayed, 1.27 mm at
 * 50 ms, from rest at p_atm. lambda: the pseudo-inverse's damping, in the Jacobian's units (m/kPa), about
 * 1% of its largest singular value (Octarm's ~2e-4 m/kPa): near-singular directions
 * (the straight arm's) get bounded pressure corrections. */

/* the feed-forward solve: stop at this miss (m; shape: the fit scales' 1e-3), and the
 * pressures' weight (normalized p, per m of tip miss: tiny, a tie-break among the
 * pressures that reach the target, the least sum of (p - p_atm)^2 as arm_inverse_reach) */
#define FF_TOL 1e-7
#define FF_EPS 1e-5
#define FF_MAX_IT 30

typedef struct Knot {
  double t;
  double p[ARM_MAX_PRESSURES];  /* kPa, the feed-forward */
  double y[ARM_CONTROL_MAX_Y];  /* the measured vector's target */
  double tip[3];                /* m, the target tip (the path's; shape path: the steady state's) */
  double *pinv;                 /* np x ny, the damped pseudo-inverse of J (into c->pinv_all) */
  double *J;                    /* ny x np */
} Knot;

struct ArmController {
  const ArmModel *m;
  ArmData *d;                   /* scratch for the statics */
  int shape;                    /* 1: the shape loop */
  int ny;                       /* measured vector's size */
  double w[ARM_CONTROL_MAX_Y];  /* its scales in the feed-forward solve */
  double rate;                  /* Hz */
  double kp, ki, lambda;
  int nknots;
  Knot *knots;
  double *mat;                  /* the knots' J and pinv */
  double t_end;
  /* the statics Jacobian's scratch: dR/dq (nq x nq), dq/dp (nq x np), residuals */
  double *Kq, *Xp, *r0, *r1;
  ArmLU *lu;
  /* the loop's state */
  double integral[ARM_CONTROL_MAX_Y];
  double t_last;
  int ticked;
  ArmControlFn law;
  void *law_ctx;
  /* the sensor */
  double noise, delay;
  unsigned long seed;
  ArmRng *rng;
  double *ring;                 /* cap entries of (t, q, qd, tip, p) */
  int cap, head, count, stride;
};

/* --- the measured vector --- */

static void measure(const ArmController *c, const double *q, double *y) {
  const ArmModel *m = c->m;
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, sh);
  if (!c->shape) {
    memcpy(y, sh[m->nsec - 1].tip, 3 * sizeof *y);
    if (m->dim == 3) { y[0] = sh[m->nsec - 1].tip[0]; y[1] = sh[m->nsec - 1].tip[2]; } /* x, z */
    return;
  }
  if (m->dim == 3 && m->nsec == 1) {
    y[0] = sh[0].s;
    y[1] = sh[0].bend;
    return;
  }
  for (int j = 0; j < m->nsec; j++) {
    y[3 * j] = sh[j].s;
    y[3 * j + 1] = sh[j].theta * cos(sh[j].phi);
    y[3 * j + 2] = sh[j].theta * sin(sh[j].phi);
  }
}

static int measured_size(const ArmModel *m, int shape) {
  if (!shape) return m->dim == 3 ? 2 : 3;
  return m->dim == 3 && m->nsec == 1 ? 2 : 3 * m->nsec;
}

int arm_controller_shape_columns(const ArmModel *m) { return 1 + measured_size(m, 1); }

/* --- the statics Jacobian J = dy/dp at a steady state (q, p), implicitly:
 * R(q, p) = 0 gives dq/dp = -(dR/dq)^-1 dR/dp; J = dy/dq dq/dp. dR/dq and dy/dq by
 * differences (no solve: nq residuals), dR/dp by differences of 1 kPa (R is affine in
 * p: the pressure forces and the stiffness k1 (p - p_atm) are, so exact) --- */

static int statics_jacobian(ArmController *c, const double *q, const double *p, double *J, ArmError *err) {
  const ArmModel *m = c->m;
  const int nq = m->nq, np = m->np, ny = c->ny;
  double qq[ARM_MAX_Q], pp[ARM_MAX_PRESSURES], y0[ARM_CONTROL_MAX_Y], y1[ARM_CONTROL_MAX_Y];
  memcpy(qq, q, sizeof(double) * (size_t)nq);
  memcpy(pp, p, sizeof(double) * (size_t)np);
  arm_static_residual(m, c->d, qq, pp, c->r0);
  double dydq[ARM_CONTROL_MAX_Y * ARM_MAX_Q];
  measure(c, qq, y0);
  for (int j = 0; j < nq; j++) {
    const double h = 1e-7 * fmax(1.0, fabs(q[j]));
    qq[j] = q[j] + h;
    arm_static_residual(m, c->d, qq, pp, c->r1);
    for (int i = 0; i < nq; i++) c->Kq[i * nq + j] = (c->r1[i] - c->r0[i]) / h;
    measure(c, qq, y1);
    for (int i = 0; i < ny; i++) dydq[i * nq + j] = (y1[i] - y0[i]) / h;
    qq[j] = q[j];
  }
  for (int k = 0; k < np; k++) {
    pp[k] = p[k] + 1.0;
    arm_static_residual(m, c->d, qq, pp, c->r1);
    for (int i = 0; i < nq; i++) c->Xp[i * np + k] = -(c->r1[i] - c->r0[i]); /* per kPa */
    pp[k] = p[k];
  }
  if (arm_lu_factor(c->lu, c->Kq)) return ERR("control: the statics are singular at a knot");
  double col[ARM_MAX_Q];
  for (int k = 0; k < np; k++) {
    for (int i = 0; i < nq; i++) col[i] = c->Xp[i * np + k];
    arm_lu_solve(c->lu, c->Kq, col);
    for (int i = 0; i < nq; i++) c->Xp[i * np + k] = col[i];
  }
  for (int i = 0; i < ny; i++)
    for (int k = 0; k < np; k++) {
      double s = 0;
      for (int j = 0; j < nq; j++) s += dydq[i * nq + j] * c->Xp[j * np + k];
      J[i * np + k] = s;
    }
  return 0;
}

/* pinv = J^T (J J^T + lambda^2 I)^-1 (np x ny) */
static int damped_pinv(int ny, int np, const double *J, double lambda, double *pinv) {
  double A[ARM_CONTROL_MAX_Y * ARM_CONTROL_MAX_Y];
  for (int i = 0; i < ny; i++)
    for (int k = 0; k < ny; k++) {
      double s = i == k ? lambda * lambda : 0;
      for (int j = 0; j < np; j++) s += J[i * np + j] * J[k * np + j];
      A[i * ny + k] = s;
    }
  /* one Cholesky, ny right-hand sides: the rows of J^T's transpose */
  double L[ARM_CONTROL_MAX_Y * ARM_CONTROL_MAX_Y];
  memcpy(L, A, sizeof(double) * (size_t)(ny * ny));
  if (arm_cholesky(L, ny)) return -1;
  for (int j = 0; j < np; j++) {
    double b[ARM_CONTROL_MAX_Y];
    for (int i = 0; i < ny; i++) b[i] = J[i * np + j];
    /* A x = b with A = L L^T: x is row j of pinv (A symmetric) */
    for (int i = 0; i < ny; i++) {
      double s = b[i];
      for (int k = 0; k < i; k++) s -= L[i * ny + k] * b[k];
      b[i] = s / L[i * ny + i];
    }
    for (int i = ny - 1; i >= 0; i--) {
      double s = b[i];
      for (int k = i + 1; k < ny; k++) s -= L[k * ny + i] * b[k];
      b[i] = s / L[i * ny + i];
    }
    for (int i = 0; i < ny; i++) pinv[j * ny + i] = b[i];
  }
  return 0;
}

/* --- the feed-forward: bounded Gauss-Newton (Levenberg steps) on
 *   min sum ((y(p) - y*) / w)^2 + FF_EPS^2 sum ((p - p_atm) / range)^2 / w0^2,
 * p in [p_min, p_max], warm-started from the previous knot's p and q; the pressures at
 * a bound that the gradient pushes out are held there (the active set) --- */

static double ff_cost(const ArmController *c, const double *y, const double *ystar, const double *p) {
  const ArmModel *m = c->m;
  const double range = m->par.p_max - m->par.p_min;
  double s = 0;
  for (int i = 0; i < c->ny; i++) s += pow((y[i] - ystar[i]) / c->w[i], 2);
  for (int k = 0; k < m->np; k++) s += pow(FF_EPS * (p[k] - m->par.p_atm) / range / c->w[0], 2);
  return s;
}

static int feedforward(ArmController *c, const double *ystar, double *p, double *q, double *J, ArmError *err) {
  const ArmModel *m = c->m;
  const int np = m->np, ny = c->ny;
  const double range = m->par.p_max - m->par.p_min;
  ArmEquilibrium info;
  if (arm_equilibrium(m, c->d, p, q, q, &info, err)) return -1;
  double y[ARM_CONTROL_MAX_Y];
  measure(c, q, y);
  double cost = ff_cost(c, y, ystar, p), mu = 1e-3;
  for (int it = 0; it < FF_MAX_IT; it++) {
    double miss = 0;
    for (int i = 0; i < ny; i++) miss = fmax(miss, fabs(y[i] - ystar[i]) / c->w[i]);
    if (statics_jacobian(c, q, p, J, err)) return -1;
    if (miss * c->w[0] < FF_TOL && it > 0) break;
    /* the scaled problem in x = p / range: A = Js^T Js + eps^2 I, g = Js^T r + eps^2 x */
    double A[ARM_MAX_PRESSURES * ARM_MAX_PRESSURES], g[ARM_MAX_PRESSURES];
    int free_[ARM_MAX_PRESSURES];
    const double e2 = FF_EPS * FF_EPS / (c->w[0] * c->w[0]);
    for (int a = 0; a < np; a++) {
      double s = e2 * (p[a] - m->par.p_atm) / range;
      for (int i = 0; i < ny; i++) s += J[i * np + a] * range / c->w[i] * (y[i] - ystar[i]) / c->w[i];
      g[a] = s;
      free_[a] = !((p[a] <= m->par.p_min && s > 0) || (p[a] >= m->par.p_max && s < 0));
    }
    int accepted = 0;
    for (int tries = 0; tries < 8 && !accepted; tries++) {
      int nf = 0, idx[ARM_MAX_PRESSURES];
      for (int a = 0; a < np; a++)
        if (free_[a]) idx[nf++] = a;
      if (!nf) break;
      for (int u = 0; u < nf; u++)
        for (int v = 0; v < nf; v++) {
          const int a = idx[u], b = idx[v];
          double s = u == v ? e2 + mu : 0;
          for (int i = 0; i < ny; i++) s += J[i * np + a] * J[i * np + b] * range * range / (c->w[i] * c->w[i]);
          A[u * nf + v] = s;
        }
      double dx[ARM_MAX_PRESSURES];
      for (int u = 0; u < nf; u++) dx[u] = -g[idx[u]];
      if (arm_cholesky_solve(A, nf, dx)) {
        mu *= 10;
        continue;
      }
      double pn[ARM_MAX_PRESSURES], qn[ARM_MAX_Q], yn[ARM_CONTROL_MAX_Y];
      memcpy(pn, p, sizeof(double) * (size_t)np);
      for (int u = 0; u < nf; u++)
        pn[idx[u]] = fmin(m->par.p_max, fmax(m->par.p_min, p[idx[u]] + dx[u] * range));
      ArmError why;
      if (arm_equilibrium(m, c->d, pn, q, qn, &info, &why)) {
        mu *= 10;
        continue;
      }
      measure(c, qn, yn);
      const double cn = ff_cost(c, yn, ystar, pn);
      if (cn < cost) {
        cost = cn;
        memcpy(p, pn, sizeof(double) * (size_t)np);
        memcpy(q, qn, sizeof(double) * (size_t)m->nq);
        memcpy(y, yn, sizeof(double) * (size_t)ny);
        mu = fmax(mu / 10, 1e-9);
        accepted = 1;
      } else {
        mu *= 10;
      }
    }
    if (!accepted) break; /* the best there is: an unreachable target's nearest */
  }
  return 0;
}

/* --- creation --- */

static ArmController *controller_new(const ArmModel *m, int shape, double rate_hz, int nknots, ArmError *err) {
  if (!(rate_hz > 0 && rate_hz <= ARM_CONTROL_MAX_RATE_HZ)) {
    arm_fail(err, "control-rate", "control-rate: %g Hz is outside (0, %g]", rate_hz, ARM_CONTROL_MAX_RATE_HZ);
    return NULL;
  }
  const int ny = measured_size(m, shape);
  if (ny > ARM_CONTROL_MAX_Y) {
    arm_fail(err, "controller", "controller: %d shape values; at most %d", ny, ARM_CONTROL_MAX_Y);
    return NULL;
  }
  ArmController *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->m = m;
  c->shape = shape;
  c->ny = ny;
  c->rate = rate_hz;
  c->kp = ARM_CONTROL_KP;
  c->ki = ARM_CONTROL_KI;
  /* the shape loop's Jacobian is in m/kPa and rad/kPa alike: the same damping */
  c->lambda = ARM_CONTROL_LAMBDA;
  for (int i = 0; i < ny; i++)
    c->w[i] = !shape ? 1e-3 : (i % (ny == 2 ? 2 : 3)) == 0 ? ARM_FIT_SCALE_S_M : ARM_FIT_SCALE_THETA_DEG * M_PI / 180;
  const int nq = m->nq, np = m->np;
  c->d = arm_data_create(m);
  c->knots = calloc((size_t)nknots, sizeof *c->knots);
  c->mat = malloc(sizeof(double) * (size_t)nknots * (size_t)(2 * ny * np));
  c->Kq = malloc(sizeof(double) * (size_t)(nq * nq));
  c->Xp = malloc(sizeof(double) * (size_t)(nq * np));
  c->r0 = malloc(sizeof(double) * (size_t)nq);
  c->r1 = malloc(sizeof(double) * (size_t)nq);
  c->lu = arm_lu_create(nq);
  c->rng = arm_rng_create(0);
  if (!c->d || !c->knots || !c->mat || !c->Kq || !c->Xp || !c->r0 || !c->r1 || !c->lu || !c->rng) {
    arm_controller_free(c);
    arm_fail(err, "", "control: out of memory");
    return NULL;
  }
  c->nknots = nknots;
  for (int k = 0; k < nknots; k++) {
    c->knots[k].J = c->mat + (size_t)k * (size_t)(2 * ny * np);
    c->knots[k].pinv = c->knots[k].J + ny * np;
  }
  if (arm_controller_set_sensor(c, 0, 0, 0, err)) {
    arm_controller_free(c);
    return NULL;
  }
  return c;
}

void arm_controller_free(ArmController *c) {
  if (!c) return;
  arm_data_free(c->d);
  free(c->knots);
  free(c->mat);
  free(c->Kq);
  free(c->Xp);
  free(c->r0);
  free(c->r1);
  arm_lu_free(c->lu);
  arm_rng_free(c->rng);
  free(c->ring);
  free(c);
}

/* rows of ncols values: finite, times from >= 0 increasing, at most the limits */
static int check_path(const double *path, int nrows, int ncols, ArmError *err) {
  if (nrows < 1 || nrows > ARM_CONTROL_MAX_ROWS)
    return arm_fail(err, "path", "path: %d rows; 1 to %d", nrows, ARM_CONTROL_MAX_ROWS);
  for (int r = 0; r < nrows; r++) {
    for (int k = 0; k < ncols; k++)
      if (!isfinite(path[r * ncols + k]))
        return arm_fail(err, "path", "path: row %d, column %d is not a finite number", r + 1, k + 1);
    const double t = path[r * ncols];
    if (t < 0 || t > ARM_CONTROL_MAX_T_S)
      return arm_fail(err, "path", "path: row %d: t = %g s is outside [0, %g]", r + 1, t, ARM_CONTROL_MAX_T_S);
    if (r && !(t > path[(r - 1) * ncols]))
      return arm_fail(err, "path", "path: row %d: t = %g s is not after the row before's %g s", r + 1, t,
                      path[(r - 1) * ncols]);
  }
  if (!(path[(nrows - 1) * ncols] > 0))
    return arm_fail(err, "path", "path: it ends at t = 0 s: a path runs to a time in (0, %g] s", ARM_CONTROL_MAX_T_S);
  return 0;
}

/* the path's values at t (linear between rows, held before the first and after the last) */
static void path_at(const double *path, int nrows, int ncols, double t, double *out) {
  int r = 0;
  while (r + 1 < nrows && path[(r + 1) * ncols] <= t) r++;
  if (r + 1 >= nrows || t <= path[r * ncols]) {
    memcpy(out, path + r * ncols + 1, sizeof(double) * (size_t)(ncols - 1));
    return;
  }
  const double *a = path + r * ncols, *b = a + ncols;
  const double f = (t - a[0]) / (b[0] - a[0]);
  for (int k = 1; k < ncols; k++) out[k - 1] = a[k] + f * (b[k] - a[k]);
}

/* nk tips (3 each, m) as the tip loop's measured vectors (ny each): the planar arm's x,
 * z; the others' x, y, z */
static void tips_to_y(const ArmModel *m, const double *tips, int nk, int ny, double *ys) {
  for (int n = 0; n < nk; n++) {
    double *y = ys + ny * n;
    if (m->dim == 3) {
      y[0] = tips[3 * n];
      y[1] = tips[3 * n + 2];
    } else {
      memcpy(y, tips + 3 * n, 3 * sizeof *y);
    }
  }
}

static int knot_count(double t_end) { return 1 + (int)ceil(t_end / ARM_CONTROL_KNOT_S - 1e-9); }

/* every knot's feed-forward, warm-started from the one before (the first from the
 * straight arm at p_atm), its Jacobian and pseudo-inverse */
static int precompute(ArmController *c, const double *ystars, const double *tips, ArmError *err) {
  const ArmModel *m = c->m;
  double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q];
  for (int k = 0; k < m->np; k++) p[k] = m->par.p_atm;
  arm_rest_state(m, q);
  for (int n = 0; n < c->nknots; n++) {
    Knot *kn = &c->knots[n];
    kn->t = fmin(n * ARM_CONTROL_KNOT_S, c->t_end);
    memcpy(kn->y, ystars + n * c->ny, sizeof(double) * (size_t)c->ny);
    if (feedforward(c, kn->y, p, q, kn->J, err)) {
      arm_error_prefix(err, "control: the feed-forward at t = %g s", kn->t);
      return -1;
    }
    memcpy(kn->p, p, sizeof(double) * (size_t)m->np);
    if (tips) {
      memcpy(kn->tip, tips + 3 * n, sizeof kn->tip);
    } else {
      ArmSectionShape sh[ARM_MAX_SECTIONS];
      arm_section_shapes(m, q, sh);
      memcpy(kn->tip, sh[m->nsec - 1].tip, sizeof kn->tip);
    }
    if (damped_pinv(c->ny, m->np, kn->J, c->lambda, kn->pinv))
      return ERR("control: the pseudo-inverse failed at t = %g s", kn->t);
  }
  return 0;
}

ArmController *arm_controller_create(const ArmModel *m, const char *kind, const double *path, int nrows,
                                     double rate_hz, ArmError *err) {
  int shape;
  if (kind && !strcmp(kind, "tip")) shape = 0;
  else if (kind && !strcmp(kind, "shape")) shape = 1;
  else {
    arm_fail(err, "controller", "controller: '%s' is not one of tip, shape", kind ? kind : "(null)");
    return NULL;
  }
  if (check_path(path, nrows, 4, err)) return NULL;
  for (int r = 0; r < nrows; r++)
    if (m->dim == 3 && path[4 * r + 2] != 0) {
      arm_fail(err, "path", "path: row %d: y = %g m; the planar arm's tip moves in its x-z plane (y = 0)", r + 1,
                path[4 * r + 2]);
      return NULL;
    }
  const double t_end = path[4 * (nrows - 1)];
  const int nk = knot_count(t_end);
  ArmController *c = controller_new(m, shape, rate_hz, nk, err);
  if (!c) return NULL;
  c->t_end = t_end;
  double *tips = malloc(sizeof(double) * 3 * (size_t)nk);
  double *ys = malloc(sizeof(double) * ARM_CONTROL_MAX_Y * (size_t)nk);
  if (!tips || !ys) {
    free(tips);
    free(ys);
    arm_controller_free(c);
    arm_fail(err, "", "control: out of memory");
    return NULL;
  }
  for (int n = 0; n < nk; n++) path_at(path, nrows, 4, fmin(n * ARM_CONTROL_KNOT_S, t_end), tips + 3 * n);
  int rc = 0;
  if (!shape) {
    tips_to_y(m, tips, nk, c->ny, ys);
    rc = precompute(c, ys, tips, err);
  } else {
    /* the shapes of the tip path's steady states: the tip loop's feed-forward first,
     * then the shape loop's Jacobians there */
    c->shape = 0;
    c->ny = measured_size(m, 0);
    for (int i = 0; i < c->ny; i++) c->w[i] = 1e-3;
    tips_to_y(m, tips, nk, c->ny, ys);
    rc = precompute(c, ys, tips, err);
    c->shape = 1;
    c->ny = measured_size(m, 1);
    for (int n = 0; n < nk && !rc; n++) {
      Knot *kn = &c->knots[n];
      double q[ARM_MAX_Q];
      ArmEquilibrium info;
      kn->J = c->mat + (size_t)n * (size_t)(2 * c->ny * m->np);
      kn->pinv = kn->J + c->ny * m->np;
      rc = arm_equilibrium(m, c->d, kn->p, NULL, q, &info, err);
      if (!rc) {
        measure(c, q, kn->y);
        rc = statics_jacobian(c, q, kn->p, kn->J, err);
      }
      if (!rc && damped_pinv(c->ny, m->np, kn->J, c->lambda, kn->pinv)) rc = ERR("control: the pseudo-inverse failed");
    }
    for (int i = 0; i < c->ny; i++)
      c->w[i] = (i % (c->ny == 2 ? 2 : 3)) == 0 ? ARM_FIT_SCALE_S_M : ARM_FIT_SCALE_THETA_DEG * M_PI / 180;
  }
  free(tips);
  free(ys);
  if (rc) {
    arm_controller_free(c);
    return NULL;
  }
  return c;
}

ArmController *arm_controller_create_shape(const ArmModel *m, const double *path, int nrows, double rate_hz,
                                           ArmError *err) {
  const int nc = arm_controller_shape_columns(m), ny = nc - 1;
  if (check_path(path, nrows, nc, err)) return NULL;
  const double t_end = path[nc * (nrows - 1)];
  const int nk = knot_count(t_end);
  ArmController *c = controller_new(m, 1, rate_hz, nk, err);
  if (!c) return NULL;
  c->t_end = t_end;
  double *ys = malloc(sizeof(double) * (size_t)ny * (size_t)nk);
  if (!ys) {
    arm_controller_free(c);
    arm_fail(err, "", "control: out of memory");
    return NULL;
  }
  for (int n = 0; n < nk; n++) {
    double v[ARM_CONTROL_MAX_Y], *y = ys + ny * n;
    path_at(path, nrows, nc, fmin(n * ARM_CONTROL_KNOT_S, t_end), v);
    if (ny == 2) {
      memcpy(y, v, 2 * sizeof *y);
    } else {
      for (int j = 0; j < ny / 3; j++) {
        const double s = v[3 * j], theta = v[3 * j + 1] * s, phi = v[3 * j + 2];
        y[3 * j] = s;
        y[3 * j + 1] = theta * cos(phi);
        y[3 * j + 2] = theta * sin(phi);
      }
    }
  }
  const int rc = precompute(c, ys, NULL, err);
  free(ys);
  if (rc) {
    arm_controller_free(c);
    return NULL;
  }
  return c;
}

/* --- settings --- */

int arm_controller_set_gains(ArmController *c, double kp, double ki, double lambda, ArmError *err) {
  if (!(kp >= 0 && isfinite(kp))) return arm_fail(err, "kp", "kp: %g is outside [0, inf)", kp);
  if (!(ki >= 0 && isfinite(ki))) return arm_fail(err, "ki", "ki: %g is outside [0, inf)", ki);
  if (!(lambda > 0 && isfinite(lambda))) return arm_fail(err, "lambda", "lambda: %g is outside (0, inf)", lambda);
  c->kp = kp;
  c->ki = ki;
  if (lambda != c->lambda) {
    c->lambda = lambda;
    for (int n = 0; n < c->nknots; n++)
      if (damped_pinv(c->ny, c->m->np, c->knots[n].J, lambda, c->knots[n].pinv))
        return ERR("control: the pseudo-inverse failed");
  }
  return 0;
}

void arm_controller_gains(const ArmController *c, double *kp, double *ki, double *lambda) {
  if (kp) *kp = c->kp;
  if (ki) *ki = c->ki;
  if (lambda) *lambda = c->lambda;
}

int arm_controller_set_sensor(ArmController *c, double noise_m, double delay_s, unsigned long seed, ArmError *err) {
  if (!(noise_m >= 0 && noise_m <= 1))
    return arm_fail(err, "sensor-noise", "sensor-noise: %g m is outside [0, 1]", noise_m);
  if (!(delay_s >= 0 && delay_s <= ARM_CONTROL_MAX_DELAY_S))
    return arm_fail(err, "sensor-delay", "sensor-delay: %g s is outside [0, %g]", delay_s, ARM_CONTROL_MAX_DELAY_S);
  const ArmModel *m = c->m;
  /* the ticks within the delay, and two more: the one seen and the one now */
  const int cap = (int)ceil(delay_s * c->rate) + 2, stride = 1 + 2 * m->nq + 3 + m->np;
  double *ring = malloc(sizeof(double) * (size_t)cap * (size_t)stride);
  if (!ring) return arm_fail(err, "", "control: out of memory");
  free(c->ring);
  c->ring = ring;
  c->cap = cap;
  c->stride = stride;
  c->noise = noise_m;
  c->delay = delay_s;
  c->seed = seed;
  arm_controller_reset(c);
  return 0;
}

void arm_controller_reset(ArmController *c) {
  memset(c->integral, 0, sizeof c->integral);
  c->ticked = 0;
  c->t_last = 0;
  c->head = c->count = 0;
  arm_rng_seed(c->rng, c->seed);
}

void arm_controller_set_law(ArmController *c, ArmControlFn fn, void *ctx) {
  c->law = fn;
  c->law_ctx = ctx;
}

double arm_controller_t_end(const ArmController *c) { return c->t_end; }
double arm_controller_rate(const ArmController *c) { return c->rate; }
int arm_controller_knots(const ArmController *c) { return c->nknots; }

/* the knot interval of t and the fraction into it */
static int knot_at(const ArmController *c, double t, double *f) {
  if (t <= 0 || c->nknots == 1) {
    *f = 0;
    return 0;
  }
  int n = (int)floor(t / ARM_CONTROL_KNOT_S);
  if (n >= c->nknots - 1) {
    *f = 1;
    return c->nknots - 2;
  }
  const double t0 = c->knots[n].t, t1 = c->knots[n + 1].t;
  *f = fmin(1, fmax(0, (t - t0) / (t1 - t0)));
  return n;
}

static void lerp(const double *a, const double *b, double f, int n, double *out) {
  for (int i = 0; i < n; i++) out[i] = a[i] + f * (b[i] - a[i]);
}

void arm_controller_feedforward(const ArmController *c, double t, double *p_ff, double *target) {
  double f;
  const int n = knot_at(c, t, &f);
  const Knot *a = &c->knots[n], *b = &c->knots[n + (c->nknots > 1)];
  if (p_ff) lerp(a->p, b->p, f, c->m->np, p_ff);
  if (target) lerp(a->tip, b->tip, f, 3, target);
}

/* --- the tick --- */

int arm_controller_tick(ArmController *c, ArmData *d, double t, double *p_cmd, double *target, ArmError *err) {
  const ArmModel *m = c->m;
  const int nq = m->nq, np = m->np, ny = c->ny;
  for (int i = 0; i < nq; i++)
    if (!isfinite(d->q[i]) || !isfinite(d->qd[i]))
      return ERR("control: the state is not finite at t = %g s", t);
  /* this tick's measurement into the ring: t, q, qd, tip (noisy), p */
  double *e = c->ring + (size_t)c->head * (size_t)c->stride;
  e[0] = t;
  memcpy(e + 1, d->q, sizeof(double) * (size_t)nq);
  memcpy(e + 1 + nq, d->qd, sizeof(double) * (size_t)nq);
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, d->q, sh);
  double *tip = e + 1 + 2 * nq;
  for (int k = 0; k < 3; k++) {
    const double z = c->noise > 0 ? c->noise * arm_rng_gaussian(c->rng) : 0;
    tip[k] = sh[m->nsec - 1].tip[k] + (m->dim == 3 && k == 1 ? 0 : z);
  }
  memcpy(tip + 3, d->p, sizeof(double) * (size_t)np);
  c->head = (c->head + 1) % c->cap;
  if (c->count < c->cap) c->count++;
  /* the newest measurement at least `delay` old; the oldest kept before there is one */
  const double *seen = NULL;
  for (int k = 1; k <= c->count; k++) {
    const double *s = c->ring + (size_t)((c->head - k + c->cap) % c->cap) * (size_t)c->stride;
    seen = s;
    if (s[0] <= t - c->delay + 1e-9) break;
  }
  const double *sq = seen + 1, *sqd = seen + 1 + nq, *stip = seen + 1 + 2 * nq, *sp = stip + 3;

  double f;
  const int n = knot_at(c, t, &f);
  const Knot *a = &c->knots[n], *b = &c->knots[n + (c->nknots > 1)];
  double tgt[3];
  lerp(a->tip, b->tip, f, 3, tgt);
  if (target) memcpy(target, tgt, sizeof tgt);
  const double dt = c->ticked ? fmax(0, t - c->t_last) : 0;
  c->ticked = 1;
  c->t_last = t;

  if (c->law) {
    if (c->law(c->law_ctx, t, sq, sqd, stip, sp, p_cmd)) return ERR("control: the controller stopped the run at t = %g s", t);
    for (int k = 0; k < np; k++) {
      if (!isfinite(p_cmd[k])) return ERR("control: the controller's p_cmd[%d] is not finite at t = %g s", k, t);
      p_cmd[k] = fmin(m->par.p_max, fmax(m->par.p_min, p_cmd[k]));
    }
    return 0;
  }

  double y[ARM_CONTROL_MAX_Y], ystar[ARM_CONTROL_MAX_Y], err_y[ARM_CONTROL_MAX_Y], v[ARM_CONTROL_MAX_Y];
  if (c->shape) {
    measure(c, sq, y);
  } else if (m->dim == 3) {
    y[0] = stip[0];
    y[1] = stip[2];
  } else {
    memcpy(y, stip, 3 * sizeof *y);
  }
  lerp(a->y, b->y, f, ny, ystar);
  double trial[ARM_CONTROL_MAX_Y];
  for (int i = 0; i < ny; i++) {
    err_y[i] = ystar[i] - y[i];
    trial[i] = c->integral[i] + err_y[i] * dt;
    v[i] = c->kp * err_y[i] + c->ki * trial[i];
  }
  int saturated = 0;
  for (int k = 0; k < np; k++) {
    double s = a->p[k] + f * (b->p[k] - a->p[k]);
    for (int i = 0; i < ny; i++) s += (a->pinv[k * ny + i] + f * (b->pinv[k * ny + i] - a->pinv[k * ny + i])) * v[i];
    if (s > m->par.p_max || s < m->par.p_min) saturated = 1;
    p_cmd[k] = fmin(m->par.p_max, fmax(m->par.p_min, s));
  }
  /* conditional integration: a saturated command keeps the integral where it was, so it
   * does not wind up against a limit it cannot pass */
  if (!saturated) memcpy(c->integral, trial, sizeof(double) * (size_t)ny);
  return 0;
}

/* --- the runner --- */

int arm_track_ncols(const ArmModel *m) { return 7 + 2 * m->np; }

void arm_track_column(const ArmModel *m, int i, char *name, size_t sz) {
  static const char *first[] = {"t", "target_x", "target_y", "target_z", "tip_x", "tip_y", "tip_z"};
  if (i < 7) snprintf(name, sz, "%s", first[i]);
  else if (i < 7 + m->np) arm_pressure_cmd_name(m, i - 7, name, sz); /* simulate's names: p1_cmd, p_cmd_J_A */
  else snprintf(name, sz, "%s", m->view.pressure[i - 7 - m->np]);
}

long arm_track_nrows(double t_end, double dt, ArmError *err) { return arm_simulate_nrows(0, t_end, dt, err); }

static void track_row(const ArmController *c, ArmData *d, double t, const double *p_cmd, double *row) {
  const ArmModel *m = c->m;
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, d->q, sh);
  row[0] = t;
  arm_controller_feedforward(c, t, NULL, row + 1);
  memcpy(row + 4, sh[m->nsec - 1].tip, 3 * sizeof *row);
  memcpy(row + 7, p_cmd, sizeof(double) * (size_t)m->np);
  memcpy(row + 7 + m->np, d->p, sizeof(double) * (size_t)m->np);
}

int arm_track_start(const ArmModel *m, ArmData *d, ArmError *err) {
  double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q];
  for (int i = 0; i < m->np; i++) p[i] = m->par.p_atm;
  ArmEquilibrium info;
  if (arm_equilibrium(m, d, p, NULL, q, &info, err)) return -1;
  arm_integrator_restart(d);
  memcpy(d->q, q, sizeof(double) * (size_t)m->nq);
  memset(d->qd, 0, sizeof(double) * (size_t)m->nq);
  memcpy(d->p, p, sizeof(double) * (size_t)m->np);
  memcpy(d->p_cmd, p, sizeof(double) * (size_t)m->np);
  arm_object_start(m, d->obj);
  d->t = 0;
  d->dissipated = 0;
  d->failed = 0;
  d->error[0] = '\0';
  return 0;
}

int arm_track(ArmController *c, ArmData *d, double dt, double *rows, long nrows, ArmTrackStats *stats, ArmError *err) {
  const ArmModel *m = c->m;
  const int nc = arm_track_ncols(m);
  const double t0 = d->t, t_end = c->t_end, period = 1 / c->rate;
  ArmTrackStats st = {0};
  double sum2 = 0, sum2_settled = 0;
  long settled = 0, row = 0;
  double p_cmd[ARM_MAX_PRESSURES], target[3];
  memcpy(p_cmd, d->p_cmd, sizeof p_cmd);
  arm_controller_reset(c);
  if (t_end <= t0) return ERR("track: the path ends at %g s, not after the data's time %g s", t_end, t0);
  for (long k = 0;; k++) {
    const double t = t0 + (double)k * period;
    if (t > t_end + 1e-9) break;
    /* rows due before this tick's command, at the state there */
    while (rows && row < nrows && t0 + (double)row * dt <= t + 1e-9) {
      const double tr = fmin(t0 + (double)row * dt, t_end);
      if (arm_integrate(d, tr)) return arm_fail(err, "", "track: %s", d->error);
      track_row(c, d, tr, p_cmd, rows + row * nc);
      row++;
    }
    if (arm_integrate(d, t)) return arm_fail(err, "", "track: %s", d->error);
    if (arm_controller_tick(c, d, t, p_cmd, target, err)) return -1;
    ArmSectionShape sh[ARM_MAX_SECTIONS];
    arm_section_shapes(m, d->q, sh);
    double e2 = 0;
    for (int i = 0; i < 3; i++) e2 += pow(sh[m->nsec - 1].tip[i] - target[i], 2);
    sum2 += e2;
    st.max_error_m = fmax(st.max_error_m, sqrt(e2));
    st.final_error_m = sqrt(e2);
    st.ticks++;
    if (t - t0 >= ARM_TRACK_SETTLE_S - 1e-9) {
      sum2_settled += e2;
      settled++;
    }
    if (arm_data_set_pressure_vector(d, p_cmd, m->np, err)) return -1;
  }
  while (rows && row < nrows) {
    const double tr = fmin(t0 + (double)row * dt, t_end);
    if (arm_integrate(d, tr)) return arm_fail(err, "", "track: %s", d->error);
    track_row(c, d, tr, p_cmd, rows + row * nc);
    row++;
  }
  if (!rows && arm_integrate(d, t_end)) return arm_fail(err, "", "track: %s", d->error);
  st.rms_error_m = st.ticks ? sqrt(sum2 / (double)st.ticks) : 0;
  st.rms_error_settled_m = settled ? sqrt(sum2_settled / (double)settled) : st.rms_error_m;
  if (stats) *stats = st;
  return 0;
}

/* --- path files --- */

int arm_control_path_parse(const ArmModel *m, const char *text, double **rows_out, int *nrows_out, int *ncols_out,
                           int *shape_out, ArmError *err) {
  *rows_out = NULL;
  ArmCsvReader r;
  arm_csv_begin(&r, text);
  int failed = 0;
  char *line = arm_csv_next(&r, "path", err, &failed);
  if (!line) return failed ? -1 : arm_fail(err, "path", "path: empty; want a header t,x,y,z");
  /* the header: a tip path or the model's shape columns */
  char want[ARM_CONTROL_MAX_Y + 1][16];
  int nshape = 1;
  snprintf(want[0], sizeof want[0], "t");
  if (m->dim == 3 && m->nsec == 1) {
    snprintf(want[1], sizeof want[1], "s");
    snprintf(want[2], sizeof want[2], "theta_deg");
    nshape = 3;
  } else {
    for (int j = 0; j < m->nsec && j < ARM_MAX_SECTIONS && nshape + 3 <= ARM_CONTROL_MAX_Y + 1; j++) {
      const int J = (j + 1) % 100; /* 1..ARM_MAX_SECTIONS: two digits at most */
      snprintf(want[nshape++], sizeof want[0], "s_%d", J);
      snprintf(want[nshape++], sizeof want[0], "kappa_%d", J);
      snprintf(want[nshape++], sizeof want[0], "phi_deg_%d", J);
    }
  }
  static const char *tipcols[] = {"t", "x", "y", "z"};
  char *f[ARM_CONTROL_MAX_Y + 2];
  const int nf = arm_csv_split(line, f, ARM_CONTROL_MAX_Y + 2);
  int shape = 0;
  if (nf == 4 && !strcmp(f[0], "t") && !strcmp(f[1], "x") && !strcmp(f[2], "y") && !strcmp(f[3], "z")) {
    shape = 0;
  } else {
    int ok = nf == nshape;
    for (int k = 0; ok && k < nf; k++) ok = !strcmp(f[k], want[k]);
    if (!ok) {
      char shapes[256] = "";
      size_t n = 0;
      for (int k = 0; k < nshape && n < sizeof shapes; k++)
        n += (size_t)snprintf(shapes + n, sizeof shapes - n, "%s%s", k ? "," : "", want[k]);
      return arm_fail(err, "path", "path line %d: header '%s' is neither t,x,y,z nor %s", r.line,
                      nf > 0 ? f[0] : "", shapes);
    }
    shape = 1;
  }
  const int nc = shape ? nshape : 4;
  int cap = 256, n = 0;
  double *rows = malloc(sizeof(double) * (size_t)cap * (size_t)nc);
  if (!rows) return arm_fail(err, "", "path: out of memory");
  while ((line = arm_csv_next(&r, "path", err, &failed))) {
    if (n >= ARM_CONTROL_MAX_ROWS) {
      arm_fail(err, "path", "path line %d: more than %d rows", r.line, ARM_CONTROL_MAX_ROWS);
      free(rows);
      return -1;
    }
    if (n == cap) {
      cap *= 2;
      double *more = realloc(rows, sizeof(double) * (size_t)cap * (size_t)nc);
      if (!more) {
        arm_fail(err, "", "path: out of memory");
        free(rows);
        return -1;
      }
      rows = more;
    }
    if (arm_csv_fields(line, f, nc) < 0) {
      arm_fail(err, "path", "path line %d: want %d values (%s...), one per header column", r.line, nc,
                      shape ? want[0] : "t,x,y,z");
      free(rows);
      return -1;
    }
    double *row = rows + (size_t)n * (size_t)nc;
    for (int k = 0; k < nc; k++) {
      const char *col = shape ? want[k] : tipcols[k];
      if (arm_parse_double(f[k], &row[k])) {
        arm_fail(err, "path", "path line %d, column %s: '%s' is not a number", r.line, col, f[k]);
        free(rows);
        return -1;
      }
      const int is_phi = shape && strncmp(col, "phi", 3) == 0, is_theta = shape && !strcmp(col, "theta_deg");
      if (!shape && k == 2 && m->dim == 3 && row[k] != 0) {
        arm_fail(err, "path", "path line %d, column y: %g m; the planar arm's tip moves in its x-z plane (y = 0)",
                 r.line, row[k]);
        free(rows);
        return -1;
      }
      if (k == 0 && !(row[0] >= 0 && row[0] <= ARM_CONTROL_MAX_T_S)) {
        arm_fail(err, "path", "path line %d, column t: %g s is outside [0, %g]", r.line, row[0], ARM_CONTROL_MAX_T_S);
        free(rows);
        return -1;
      }
      if (k == 0 && n > 0 && !(row[0] > row[-nc])) {
        arm_fail(err, "path", "path line %d, column t: %g s is not after the row before's %g s", r.line, row[0],
                        row[-nc]);
        free(rows);
        return -1;
      }
      if (!shape && k > 0 && !(fabs(row[k]) <= 100)) {
        arm_fail(err, "path", "path line %d, column %s: %g m is outside [-100, 100]", r.line, col, row[k]);
        free(rows);
        return -1;
      }
      if (shape && k > 0 && !is_phi && !is_theta && !(row[k] >= 0 && row[k] <= 1000)) {
        arm_fail(err, "path", "path line %d, column %s: %g is outside [0, 1000]", r.line, col, row[k]);
        free(rows);
        return -1;
      }
      if ((is_phi || is_theta) && !(fabs(row[k]) <= 360)) {
        arm_fail(err, "path", "path line %d, column %s: %g deg is outside [-360, 360]", r.line, col, row[k]);
        free(rows);
        return -1;
      }
      if (is_phi || is_theta) row[k] *= M_PI / 180;
    }
    n++;
  }
  if (failed) {
    free(rows);
    return -1;
  }
  if (n == 0) {
    arm_fail(err, "path", "path: no rows after the header");
    free(rows);
    return -1;
  }
  *rows_out = rows;
  *nrows_out = n;
  *ncols_out = nc;
  *shape_out = shape;
  return 0;
}

ArmController *arm_controller_from_path(const ArmModel *m, const char *kind, const double *rows, int nrows,
                                        int ncols, int shape, double rate_hz, ArmError *err) {
  if (!shape) return arm_controller_create(m, kind, rows, nrows, rate_hz, err);
  if (!kind || strcmp(kind, "shape")) {
    arm_fail(err, "controller", "controller: '%s' wants a tip path (t,x,y,z); a shape path is the shape controller's",
             kind ? kind : "(null)");
    return NULL;
  }
  (void)ncols;
  return arm_controller_create_shape(m, rows, nrows, rate_hz, err);
}
