/* Analyses built on the steady state: validation against measurements, calibration,
 * inverse statics, modal analysis and the reachable workspace.
 *
 * Measurements are the paper's Table II/III format (data/paper_tables.csv):
 *   p1_kpa, p2_kpa, gravity, s_measured_m, theta_measured_deg[, s_paper_m, theta_paper_deg]
 * one steady state per row; gravity 1 = hanging from the clamp (Table II), 0 = lying on a
 * horizontal surface (Table III). */
#ifndef ARM_ANALYSIS_H
#define ARM_ANALYSIS_H

#include "model.h"

typedef struct ArmMeasurement {
  double p1, p2;            /* kPa absolute */
  int gravity;              /* 1 hanging (Table II), 0 horizontal (Table III) */
  double s, theta_deg;      /* measured: m, deg */
  double s_paper, theta_paper_deg;  /* the paper's simulation, NAN when not given */
  int line;                 /* line in the file, for messages */
} ArmMeasurement;

typedef struct ArmDataset {
  ArmMeasurement *rows;     /* malloc'd */
  int n;
} ArmDataset;

#define ARM_DATASET_MAX_ROWS 10000

/* Parse CSV text: a header naming the columns (any order; the paper columns optional),
 * '#' comments and blank lines. Returns -1 with "NAME line L: ..." in err. */
int arm_dataset_parse(const char *text, const char *name, ArmDataset *ds, char *err, int err_sz);
int arm_dataset_load(const char *path, ArmDataset *ds, char *err, int err_sz);
/* The paper's Tables II and III (data/paper_tables.csv, linked in). */
int arm_dataset_paper(ArmDataset *ds, char *err, int err_sz);
void arm_dataset_free(ArmDataset *ds);

/* The parameters a row is predicted with: p with gravity on (p's value, or 9.81 m/s^2
 * when p has none) or off, as the row says. */
void arm_params_for_row(const ArmParams *p, const ArmMeasurement *row, ArmParams *out);

/* Steady states for every row (rows with use[i] == 0 are skipped when use is given).
 * q_cache (ds->n x 2 p->modules, or NULL) warm-starts each solve and receives the
 * solution. s_model (m) and theta_model (deg) get one value per row. */
int arm_predict(const ArmParams *p, const ArmDataset *ds, const int *use, double *q_cache,
                double *s_model, double *theta_model_deg, char *err, int err_sz);

/* RMS errors of one table (gravity 1 or 0) against the measurements: the paper's
 * simulation (NAN if the data has none) and the given predictions. */
typedef struct ArmTableRms {
  int rows;
  double s_paper_mm, theta_paper_deg;
  double s_model_mm, theta_model_deg;
} ArmTableRms;
ArmTableRms arm_table_rms(const ArmDataset *ds, int gravity, const double *s_model,
                          const double *theta_model_deg);

/* --- calibration --- */

/* Residual scales: what one unit of misfit is worth, the measurement uncertainty. */
#define ARM_FIT_SCALE_S_M 0.005
#define ARM_FIT_SCALE_THETA_DEG 5.0
#define ARM_FIT_MAX_KEYS 8

typedef struct ArmFit {
  int nkeys;
  char keys[ARM_FIT_MAX_KEYS][32];
  double value[ARM_FIT_MAX_KEYS];
  double std_error[ARM_FIT_MAX_KEYS];  /* from the Jacobian at the optimum, same units */
  double chi2;                         /* sum of squared scaled residuals */
  int iterations;
} ArmFit;

/* Keys calibrate can fit: positive scalars, fitted as logarithms so they stay positive. */
int arm_fit_key_allowed(const char *key);

/* Fit the keys (a comma-separated list) of p to the rows of ds with use[i] != 0 (all if
 * use is NULL), starting from p's values. On success p holds the fitted values. */
int arm_calibrate(ArmParams *p, const char *keys, const ArmDataset *ds, const int *use,
                  double *q_cache, ArmFit *fit, char *err, int err_sz);

/* --- inverse statics --- */

/* Pressures in [p_min, p_max] whose steady state has total arc length s_target (m) and
 * bend theta_target (rad). Returns 0 when reached (within 1e-6 m and 1e-5 rad), 1 when
 * unreachable: p1, p2 and reached are then the nearest reachable shape (in the
 * calibration scales), -1 on a solver failure. q (nq) receives the steady state. */
int arm_inverse(const ArmModel *m, ArmData *d, double s_target, double theta_target,
                double *p1, double *p2, double *q, ArmShape *reached, char *err, int err_sz);

/* --- workspace --- */

/* Steady states over a G x G grid of (p1, p2) spanning [p_min, p_max], each solve
 * warm-started from its neighbour. rows (6 G^2): p1, p2 (kPa), s (m), theta (deg),
 * tip_x, tip_z (m), row i G + j for p1 index i, p2 index j. -1 with err on a failure. */
int arm_sweep(const ArmModel *m, ArmData *d, int grid, double *rows, char *err, int err_sz);

/* --- modes --- */

typedef struct ArmMode {
  double re, im;          /* 1/s, eigenvalue of the linearized first-order system */
  double frequency_hz;    /* natural frequency |lambda| / 2 pi */
  double damping_ratio;   /* -re / |lambda| */
  int coordinate;         /* index into q of the dominant coordinate */
} ArmMode;

/* Linearize the dynamics at the steady state q_eq of (p1, p2) and return its modes: one
 * per complex-conjugate pair (the one with im > 0) and one per real eigenvalue (an
 * overdamped pair gives two), sorted by natural frequency. modes has room for 2 nq. Returns the count, or
 * -1 with err filled. */
int arm_modes(const ArmModel *m, ArmData *d, const double *q_eq, double p1, double p2,
              ArmMode *modes, char *err, int err_sz);

/* Name of coordinate i of q ("s1", "theta3"), into buf. */
const char *arm_coordinate_name(const ArmModel *m, int i, char *buf, int buf_sz);

#endif
