/* Calibration: steady-state parameters fitted to measured (s, theta) by nonlinear least
 * squares (GSL, in linalg.c), each residual scaled by its measurement uncertainty. */
#include "calibrate.h"
#include "numeric.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_fail(err, "", __VA_ARGS__)

/* positive scalars that shape the steady state */
static const char *const fit_keys[] = {"stiffness.k0", "stiffness.k1", "force_gain",
                                       "rod_length", "sleeve_diameter", "rest_length"};

int arm_fit_key_allowed(const char *key) {
  for (size_t i = 0; i < sizeof fit_keys / sizeof fit_keys[0]; i++)
    if (!strcmp(key, fit_keys[i])) return 1;
  return 0;
}

typedef struct {
  const ArmParams *base;
  const ArmFit *fit;
  const ArmDataset *ds;
  const int *use;
  double *q_cache;
  double *s, *theta;   /* ds->n each */
  int nr;
} FitCtx;

/* x = log(value) of each fitted key */
static int params_at(const FitCtx *c, const double *x, ArmParams *p) {
  ArmError err = {0};
  *p = *c->base;
  for (int j = 0; j < c->fit->nkeys; j++)
    if (arm_params_set_number(p, c->fit->keys[j], exp(x[j]), &err)) return -1;
  return arm_params_resolve(p, &err);
}

static int residuals(const double *x, double *r, void *ctx) {
  const FitCtx *c = ctx;
  ArmParams p;
  ArmError err = {0};
  if (params_at(c, x, &p) != 0) return -1;
  if (arm_predict(&p, c->ds, c->use, c->q_cache, c->s, c->theta, &err) != 0)
    return -1;
  int k = 0;
  for (int i = 0; i < c->ds->n; i++) {
    if (c->use && !c->use[i]) continue;
    const ArmMeasurement *row = &c->ds->rows[i];
    r[k++] = (c->s[i] - row->s) / ARM_FIT_SCALE_S_M;
    r[k++] = (c->theta[i] - row->theta_deg) / ARM_FIT_SCALE_THETA_DEG;
  }
  return 0;
}

int arm_calibrate(ArmParams *p, const char *keys, const ArmDataset *ds, const int *use,
                  double *q_cache, ArmFit *fit, ArmError *err) {
  memset(fit, 0, sizeof *fit);
  /* the keys */
  const char *c = keys;
  while (*c) {
    const char *comma = strchr(c, ',');
    size_t len = comma ? (size_t)(comma - c) : strlen(c);
    if (fit->nkeys == ARM_FIT_MAX_KEYS) return ERR("fit: more than %d keys", ARM_FIT_MAX_KEYS);
    if (len == 0 || len >= sizeof fit->keys[0]) return ERR("fit: empty or overlong key in '%s'", keys);
    char *k = fit->keys[fit->nkeys];
    memcpy(k, c, len);
    k[len] = '\0';
    if (!arm_fit_key_allowed(k))
      return ERR("fit: '%s' cannot be fitted (allowed: stiffness.k0, stiffness.k1, force_gain, "
                 "rod_length, sleeve_diameter, rest_length)", k);
    for (int j = 0; j < fit->nkeys; j++)
      if (!strcmp(fit->keys[j], k)) return ERR("fit: '%s' is named twice", k);
    if (!(arm_params_number(p, k) > 0)) return ERR("fit: %s must start positive, not %g", k, arm_params_number(p, k));
    fit->nkeys++;
    if (!comma) break;
    c = comma + 1;
  }
  if (fit->nkeys == 0) return ERR("fit: no keys given");
  int nr = 0;
  for (int i = 0; i < ds->n; i++) nr += use ? (use[i] != 0) : 1;
  nr *= 2;
  if (nr < fit->nkeys)
    return ERR("fit: %d rows cannot determine %d parameters", nr / 2, fit->nkeys);

  double *scratch = malloc(sizeof(double) * 2 * (size_t)ds->n);
  if (!scratch) return ERR("fit: out of memory");
  FitCtx ctx = {p, fit, ds, use, q_cache, scratch, scratch + ds->n, nr};
  double x[ARM_FIT_MAX_KEYS], cov[ARM_FIT_MAX_KEYS * ARM_FIT_MAX_KEYS];
  for (int j = 0; j < fit->nkeys; j++) x[j] = log(arm_params_number(p, fit->keys[j]));
  /* the start must be evaluable, or the reason would be lost in the trust region */
  double *r0 = malloc(sizeof(double) * (size_t)nr);
  ArmParams start;
  int rc = -1;
  if (!r0) { ERR("fit: out of memory"); goto done; }
  if (params_at(&ctx, x, &start) != 0) { arm_params_resolve(&start, err); goto done; }
  if (arm_predict(&start, ds, use, q_cache, ctx.s, ctx.theta, err) != 0) goto done;
  if (arm_least_squares(residuals, &ctx, fit->nkeys, nr, x, 200, cov, &fit->chi2,
                        &fit->iterations, err) != 0)
    goto done;
  ArmParams best;
  if (params_at(&ctx, x, &best) != 0) { ERR("fit: the optimum left the parameters' ranges"); goto done; }
  /* standard errors: covariance of log(value) scaled by the residual variance */
  int dof = nr - fit->nkeys;
  double var = dof > 0 ? fit->chi2 / dof : 1.0;
  for (int j = 0; j < fit->nkeys; j++) {
    fit->value[j] = exp(x[j]);
    fit->std_error[j] = fit->value[j] * sqrt(fabs(cov[j * fit->nkeys + j]) * var);
    for (int l = 0; l < fit->nkeys; l++) fit->cov[j * fit->nkeys + l] = cov[j * fit->nkeys + l] * var;
  }
  /* leave the cache at the optimum */
  arm_predict(&best, ds, use, q_cache, ctx.s, ctx.theta, err);
  *p = best;
  rc = 0;
done:
  free(r0);
  free(scratch);
  return rc;
}
