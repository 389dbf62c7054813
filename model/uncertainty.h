/* Uncertainty: the calibration's parameter uncertainty carried to the steady shape over
 * the pressure range by Monte Carlo (`armsim uncertainty`, `plot --uncertainty`).
 *
 * The fit (calibrate.h) gives the fitted keys' log(value)s x_hat and their covariance
 * Cov. Sample k draws x = x_hat + sqrt(F) L z, L L^T = Cov (Cholesky), z standard normal
 * from a generator seeded by (seed, k) alone, so a sample is the same whichever worker
 * draws it and in whatever order; exp(x) stays positive. Each draw's parameters are swept
 * over the grid of pressures (arm_sweep) and every point's readouts summarized by their
 * mean and 5th and 95th percentiles (arm_band).
 *
 * The measurement tables have two pressures a row, so the fit is always of the planar
 * arm. A spatial arm (octarm, sections) is fitted as the planar arm made from its own
 * parameters (arm_params_set_arm: the first section's modules and geometry, the same
 * stiffness and force law) and the draws are set on the spatial arm's parameters: the
 * keys every arm shares (stiffness.k0, stiffness.k1, force_gain: the actuator's laws,
 * one value for all its sections) mean the same there. The planar arm's geometry keys
 * (rod_length, sleeve_diameter, rest_length) are per section on a spatial arm, which
 * refuses them. */
#ifndef ARM_UNCERTAINTY_H
#define ARM_UNCERTAINTY_H

#include "calibrate.h"

/* samples x points steady states at most (memory: each keeps its readouts) */
#define ARM_UNC_MAX_STATES 2000000

typedef struct ArmUncertainty {
  ArmParams arm;     /* the arm swept with the fitted values: the nominal (calibrated) model */
  ArmFit fit;        /* of the planar arm (arm itself when planar) */
  double chol[ARM_FIT_MAX_KEYS * ARM_FIT_MAX_KEYS]; /* L of fit.cov (log space), row major */
  double scale;      /* F: draws from F Cov */
  unsigned long seed;
  int grid;          /* G points per pressure */
  int npoints;       /* G^np */
  int np, nread;     /* the arm's pressures and readouts (its view) */
} ArmUncertainty;

/* Fit `keys` of p's planar arm to ds (all rows) and set up the draws. -1 with err:
 * "fit: ..." for bad keys or data (a usage error), else a solver's failure. */
int arm_uncertainty_init(ArmUncertainty *u, const ArmParams *p, const char *keys, const ArmDataset *ds,
                         double scale, unsigned long seed, int grid, ArmError *err);

/* Sample k's generator seed: a hash of (seed, k) alone (murmur3's 32-bit finalizer of
 * fmix(seed) + k * 0x9e3779b9, one-to-one in k for a given seed up to 2^32 samples). */
unsigned long arm_uncertainty_sample_seed(unsigned long seed, long k);
/* sample k's values of the fitted keys (fit.nkeys) */
int arm_uncertainty_draw(const ArmUncertainty *u, long k, double *value);
/* u->arm with the keys at these values, resolved. -1 with err when out of range. */
int arm_uncertainty_params(const ArmUncertainty *u, const double *value, ArmParams *out, ArmError *err);
/* p swept over the grid (arm_sweep's rows: npoints x (np + nread)) on a model of its own. */
int arm_uncertainty_sweep(const ArmParams *p, int grid, double *rows, ArmError *err);
/* Sample k: its draw swept, the readouts alone into read (npoints x nread). -1 with err
 * when the draw leaves the parameters' ranges or a steady state is not found. */
int arm_uncertainty_sample(const ArmUncertainty *u, long k, double *read, ArmError *err);

/* The band of n values (v is reordered): their arithmetic mean and 0.05 and 0.95
 * quantiles (gsl_stats_quantile_from_sorted_data). angle_deg: an angle in degrees (phi,
 * undefined where its section is straight): the circular mean (atan2 of the mean sine
 * and cosine) in (-180, 180], and p05, p95 the mean plus the quantiles of each value's
 * difference from it wrapped into (-180, 180] (so p05 <= mean <= p95, perhaps past
 * +/-180). */
typedef struct ArmBand {
  double mean, p05, p95;
} ArmBand;
ArmBand arm_band(double *v, int n, int angle_deg);

#endif
