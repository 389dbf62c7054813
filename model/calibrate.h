/* Calibration: parameters fitted to measurements by nonlinear least squares. */
#ifndef ARM_CALIBRATE_H
#define ARM_CALIBRATE_H

#include "validate.h"

#define ARM_FIT_MAX_KEYS 8

typedef struct ArmFit {
  int nkeys;
  char keys[ARM_FIT_MAX_KEYS][32];
  double value[ARM_FIT_MAX_KEYS];
  double std_error[ARM_FIT_MAX_KEYS];  /* from the Jacobian at the optimum, same units */
  /* the covariance of the fitted log(value)s (nkeys x nkeys, row major): s^2 (J^T J)^-1
   * with J the Jacobian of the scaled residuals at the optimum and s^2 = chi2 / (rows -
   * keys) their variance (1 with no degrees of freedom left); std_error[j] is
   * value[j] sqrt(cov[j][j]), its first-order image in the value's units */
  double cov[ARM_FIT_MAX_KEYS * ARM_FIT_MAX_KEYS];
  double chi2;                         /* sum of squared scaled residuals */
  int iterations;
} ArmFit;

/* Keys calibrate can fit: positive scalars, fitted as logarithms so they stay positive. */
int arm_fit_key_allowed(const char *key);

/* Fit the keys (a comma-separated list) of p to the rows of ds with use[i] != 0 (all if
 * use is NULL), starting from p's values. On success p holds the fitted values. */
int arm_calibrate(ArmParams *p, const char *keys, const ArmDataset *ds, const int *use,
                  double *q_cache, ArmFit *fit, ArmError *err);

#endif
