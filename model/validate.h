/* Validation against measurements: the paper's Table II/III format
 * (data/paper_tables.csv), the steady state of every row, and RMS errors per table.
 *
 *   p1_kpa, p2_kpa, gravity, s_measured_m, theta_measured_deg[, s_paper_m, theta_paper_deg]
 * one steady state per row; gravity 1 = hanging from the clamp (Table II), 0 = lying on a
 * horizontal surface (Table III). */
#ifndef ARM_VALIDATE_H
#define ARM_VALIDATE_H

#include "equilibrium.h"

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
int arm_dataset_parse(const char *text, const char *name, ArmDataset *ds, ArmError *err);
int arm_dataset_load(const char *path, ArmDataset *ds, ArmError *err);
/* The paper's Tables II and III (data/paper_tables.csv, linked in). */
int arm_dataset_paper(ArmDataset *ds, ArmError *err);
void arm_dataset_free(ArmDataset *ds);

/* The parameters a row is predicted with: p with gravity on (p's value, or 9.81 m/s^2
 * when p has none) or off, as the row says. */
void arm_params_for_row(const ArmParams *p, const ArmMeasurement *row, ArmParams *out);

/* Steady states for every row (rows with use[i] == 0 are skipped when use is given).
 * q_cache (ds->n x 2 p->modules, or NULL) warm-starts each solve and receives the
 * solution. s_model (m) and theta_model (deg) get one value per row. */
int arm_predict(const ArmParams *p, const ArmDataset *ds, const int *use, double *q_cache,
                double *s_model, double *theta_model_deg, ArmError *err);

/* RMS errors of one table (gravity 1 or 0) against the measurements: the paper's
 * simulation (NAN if the data has none) and the given predictions. */
typedef struct ArmTableRms {
  int rows;
  double s_paper_mm, theta_paper_deg;
  double s_model_mm, theta_model_deg;
} ArmTableRms;
ArmTableRms arm_table_rms(const ArmDataset *ds, int gravity, const double *s_model,
                          const double *theta_model_deg);

/* Residual scales: what one unit of misfit is worth, the measurement uncertainty. */
#define ARM_FIT_SCALE_S_M 0.005
#define ARM_FIT_SCALE_THETA_DEG 5.0

#endif
