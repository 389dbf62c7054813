/* Uncertainty: Monte Carlo of the calibration's covariance through the steady shape. */
#include "uncertainty.h"

#include "analysis.h"
#include "damping.h"
#include "numeric.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_fail(err, "", __VA_ARGS__)
#define DEG (180.0 / M_PI)

int arm_uncertainty_init(ArmUncertainty *u, const ArmParams *p, const char *keys, const ArmDataset *ds,
                         double scale, unsigned long seed, int grid, ArmError *err) {
  memset(u, 0, sizeof *u);
  u->scale = scale, u->seed = seed, u->grid = grid;
  /* the planar arm of the same parameters: the tables' two pressures */
  ArmParams planar = *p;
  if (p->arm != ARM_ARM_PLANAR && arm_params_set_arm(&planar, ARM_ARM_PLANAR, 1, err)) return -1;
  /* a spatial arm takes the keys every arm shares (the header says why) */
  if (p->arm != ARM_ARM_PLANAR) {
    char list[256];
    snprintf(list, sizeof list, "%s", keys);
    for (char *k = strtok(list, ","); k; k = strtok(NULL, ",")) {
      const ArmParamKey *row = arm_param_key(k);
      if (row && row->scope != ARM_SCOPE_ALL && arm_fit_key_allowed(k))
        return ERR("fit: %s is the planar arm's section geometry; the %s arm's sections have their "
                   "own (a spatial arm's uncertainty takes stiffness.k0, stiffness.k1, force_gain)",
                   k, arm_kind_name(p->arm));
    }
  }
  double *q_cache = calloc((size_t)ds->n * (size_t)arm_params_coordinates(&planar), sizeof(double));
  if (!q_cache) return ERR("uncertainty: out of memory");
  const int rc = arm_calibrate(&planar, keys, ds, NULL, q_cache, &u->fit, err);
  free(q_cache);
  if (rc) return -1;
  /* the fitted values on the arm swept */
  u->arm = *p;
  for (int j = 0; j < u->fit.nkeys; j++)
    if (arm_params_set_number(&u->arm, u->fit.keys[j], u->fit.value[j], err)) return -1;
  if (arm_params_resolve(&u->arm, err)) return -1;
  u->np = arm_params_pressure_count(&u->arm);
  u->npoints = (int)lround(pow(grid, u->np));
  /* the view's readouts: a model of the nominal arm tells */
  ArmModel *m = arm_model_create(&u->arm, err);
  if (!m) return -1;
  u->nread = m->view.nread;
  /* the draws keep the nominal arm's bending dampers: a steady state does not depend on
   * them, and each draw would otherwise search its own default (and leave it in the
   * disk cache: one file a sample) */
  for (int j = 0; j < u->arm.nsections; j++) {
    ArmSectionParams *S = &u->arm.sections[j];
    memcpy(S->bending_damping, m->par.sections[j].bending_damping, sizeof S->bending_damping);
    S->bending_damping_given = 1;
    S->bending_damping_n = S->modules;
  }
  arm_model_free(m);
  /* L of the covariance: the draws' sqrt(F) L z */
  const int n = u->fit.nkeys;
  memcpy(u->chol, u->fit.cov, sizeof(double) * (size_t)n * (size_t)n);
  if (arm_cholesky(u->chol, n))
    return ERR("uncertainty: the fit's covariance is not positive definite (a key the data does not "
               "determine?)");
  return 0;
}

/* murmur3's 32-bit finalizer: a bijection of 32 bits that mixes every bit into all */
static uint32_t fmix32(uint32_t h) {
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

unsigned long arm_uncertainty_sample_seed(unsigned long seed, long k) {
  return fmix32(fmix32((uint32_t)seed) + (uint32_t)k * 0x9e3779b9u);
}

int arm_uncertainty_draw(const ArmUncertainty *u, long k, double *value) {
  const int n = u->fit.nkeys;
  double z[ARM_FIT_MAX_KEYS];
  if (arm_gaussians(arm_uncertainty_sample_seed(u->seed, k), z, n)) return -1;
  const double f = sqrt(u->scale);
  for (int j = 0; j < n; j++) {
    double dx = 0;
    for (int l = 0; l <= j; l++) dx += u->chol[j * n + l] * z[l];
    value[j] = u->fit.value[j] * exp(f * dx);
  }
  return 0;
}

int arm_uncertainty_params(const ArmUncertainty *u, const double *value, ArmParams *out, ArmError *err) {
  *out = u->arm;
  for (int j = 0; j < u->fit.nkeys; j++)
    if (arm_params_set_number(out, u->fit.keys[j], value[j], err)) return -1;
  return arm_params_resolve(out, err);
}

int arm_uncertainty_sweep(const ArmParams *p, int grid, double *rows, ArmError *err) {
  ArmModel *m = arm_model_create(p, err);
  if (!m) return -1;
  ArmData *d = arm_data_create(m);
  int rc = d ? arm_sweep(m, d, grid, rows, err) : ERR("uncertainty: out of memory");
  arm_data_free(d);
  arm_model_free(m);
  return rc;
}

int arm_uncertainty_sample(const ArmUncertainty *u, long k, double *read, ArmError *err) {
  double value[ARM_FIT_MAX_KEYS];
  ArmParams p;
  if (arm_uncertainty_draw(u, k, value)) return ERR("uncertainty: out of memory");
  if (arm_uncertainty_params(u, value, &p, err)) return -1;
  const int nc = u->np + u->nread;
  double *rows = malloc(sizeof(double) * (size_t)u->npoints * (size_t)nc);
  if (!rows) return ERR("uncertainty: out of memory");
  const int rc = arm_uncertainty_sweep(&p, u->grid, rows, err);
  if (rc == 0)
    for (int i = 0; i < u->npoints; i++)
      memcpy(read + (size_t)i * u->nread, rows + (size_t)i * nc + u->np, sizeof(double) * (size_t)u->nread);
  free(rows);
  return rc;
}

/* x in degrees into (-180, 180] */
static double wrap_deg(double x) {
  x = fmod(x, 360.0);
  if (x > 180) x -= 360;
  if (x <= -180) x += 360;
  return x;
}

ArmBand arm_band(double *v, int n, int angle_deg) {
  ArmBand b;
  if (!angle_deg) {
    b.mean = arm_mean(v, (size_t)n);
    arm_sort(v, (size_t)n);
    b.p05 = arm_quantile_sorted(v, (size_t)n, 0.05);
    b.p95 = arm_quantile_sorted(v, (size_t)n, 0.95);
    return b;
  }
  /* the circular mean, then the spread of the wrapped differences from it */
  double sx = 0, sy = 0;
  for (int i = 0; i < n; i++) sx += cos(v[i] / DEG), sy += sin(v[i] / DEG);
  b.mean = wrap_deg(atan2(sy, sx) * DEG);
  for (int i = 0; i < n; i++) v[i] = wrap_deg(v[i] - b.mean);
  arm_sort(v, (size_t)n);
  b.p05 = b.mean + arm_quantile_sorted(v, (size_t)n, 0.05);
  b.p95 = b.mean + arm_quantile_sorted(v, (size_t)n, 0.95);
  return b;
}
