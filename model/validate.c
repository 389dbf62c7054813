/* Measurement tables (CSV), steady-state predictions for them, RMS per table. */
#include "validate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_fail(err, "", __VA_ARGS__)
#define DEG (180.0 / M_PI)

extern const char arm_paper_tables_csv[];

enum { C_P1, C_P2, C_G, C_S, C_TH, C_SP, C_THP, NCOLS };
static const char *const col_names[NCOLS] = {
    "p1_kpa", "p2_kpa", "gravity", "s_measured_m", "theta_measured_deg", "s_paper_m",
    "theta_paper_deg"};

static int count_fields(const char *s) {
  int n = 1;
  for (; *s; s++) n += *s == ',';
  return n;
}

int arm_dataset_parse(const char *text, const char *name, ArmDataset *ds, ArmError *err) {
  ds->rows = NULL;
  ds->n = 0;
  int col[NCOLS], ncol = 0, cap = 0, rc = -1, failed = 0;
  ArmCsvReader rd;
  arm_csv_begin(&rd, text);
  char *s;
  while ((s = arm_csv_next(&rd, name, err, &failed))) {
    const int lineno = rd.line;
    int nf = count_fields(s);
    if (nf > NCOLS) { ERR("%s line %d: %d fields, expected at most %d", name, lineno, nf, NCOLS); goto done; }
    char *f[NCOLS];
    arm_csv_fields(s, f, nf);
    if (ncol == 0) { /* the header */
      for (int k = 0; k < NCOLS; k++) col[k] = -1;
      for (int j = 0; j < nf; j++) {
        int k = 0;
        while (k < NCOLS && strcmp(f[j], col_names[k])) k++;
        if (k == NCOLS) { ERR("%s line %d: unknown column '%s' (expected p1_kpa, p2_kpa, gravity, s_measured_m, theta_measured_deg[, s_paper_m, theta_paper_deg])", name, lineno, f[j]); goto done; }
        if (col[k] >= 0) { ERR("%s line %d: column '%s' appears twice", name, lineno, f[j]); goto done; }
        col[k] = j;
      }
      for (int k = 0; k <= C_TH; k++)
        if (col[k] < 0) { ERR("%s line %d: header lacks the column '%s'", name, lineno, col_names[k]); goto done; }
      ncol = nf;
      continue;
    }
    if (nf != ncol) { ERR("%s line %d: %d fields, the header has %d", name, lineno, nf, ncol); goto done; }
    double v[NCOLS];
    for (int k = 0; k < NCOLS; k++) {
      v[k] = NAN;
      if (col[k] < 0) continue;
      const char *t = f[col[k]];
      if (k >= C_SP && !*t) continue; /* optional, left empty */
      if (arm_parse_double(t, &v[k]) != 0) { ERR("%s line %d: %s '%s' is not a finite number", name, lineno, col_names[k], t); goto done; }
    }
    if (!(v[C_P1] > 0 && v[C_P1] <= 1e4)) { ERR("%s line %d: p1_kpa %g is outside (0, 1e4] kPa", name, lineno, v[C_P1]); goto done; }
    if (!(v[C_P2] > 0 && v[C_P2] <= 1e4)) { ERR("%s line %d: p2_kpa %g is outside (0, 1e4] kPa", name, lineno, v[C_P2]); goto done; }
    if (v[C_G] != 0 && v[C_G] != 1) { ERR("%s line %d: gravity %g is not 0 (horizontal) or 1 (hanging)", name, lineno, v[C_G]); goto done; }
    if (!(v[C_S] > 0 && v[C_S] <= 10)) { ERR("%s line %d: s_measured_m %g is outside (0, 10] m", name, lineno, v[C_S]); goto done; }
    if (!(fabs(v[C_TH]) <= 720)) { ERR("%s line %d: theta_measured_deg %g is outside [-720, 720] deg", name, lineno, v[C_TH]); goto done; }
    if (ds->n == ARM_DATASET_MAX_ROWS) { ERR("%s line %d: more than %d rows", name, lineno, ARM_DATASET_MAX_ROWS); goto done; }
    if (ds->n == cap) {
      cap = cap ? 2 * cap : 32;
      ArmMeasurement *grown = realloc(ds->rows, sizeof *grown * (size_t)cap);
      if (!grown) { ERR("%s: out of memory", name); goto done; }
      ds->rows = grown;
    }
    ds->rows[ds->n++] = (ArmMeasurement){v[C_P1], v[C_P2], (int)v[C_G], v[C_S], v[C_TH],
                                         v[C_SP], v[C_THP], lineno};
  }
  if (failed) goto done;
  if (ncol == 0) { ERR("%s: no header line (p1_kpa,p2_kpa,gravity,s_measured_m,theta_measured_deg)", name); goto done; }
  if (ds->n == 0) { ERR("%s: no data rows", name); goto done; }
  rc = 0;
done:
  if (rc) arm_dataset_free(ds);
  return rc;
}

int arm_dataset_load(const char *path, ArmDataset *ds, ArmError *err) {
  char *buf = arm_read_text_file("data", path, 16L << 20, err);
  if (!buf) return -1;
  int rc = arm_dataset_parse(buf, path, ds, err);
  free(buf);
  return rc;
}

int arm_dataset_paper(ArmDataset *ds, ArmError *err) {
  return arm_dataset_parse(arm_paper_tables_csv, "data/paper_tables.csv", ds, err);
}

void arm_dataset_free(ArmDataset *ds) {
  free(ds->rows);
  ds->rows = NULL;
  ds->n = 0;
}

void arm_params_for_row(const ArmParams *p, const ArmMeasurement *row, ArmParams *out) {
  *out = *p;
  /* the row's gravity along +z, the arm's own when it has one */
  out->gravity_vector[2] = row->gravity ? (p->gravity_vector[2] > 0 ? p->gravity_vector[2] : 9.81) : 0.0;
}

int arm_predict(const ArmParams *p, const ArmDataset *ds, const int *use, double *q_cache,
                double *s_model, double *theta_model_deg, ArmError *err) {
  ArmModel *models[2] = {NULL, NULL};
  ArmData *data[2] = {NULL, NULL};
  int rc = 0;
  for (int i = 0; i < ds->n && rc == 0; i++) {
    const ArmMeasurement *row = &ds->rows[i];
    s_model[i] = theta_model_deg[i] = NAN;
    if (use && !use[i]) continue;
    int g = row->gravity;
    if (!models[g]) {
      ArmParams pr;
      arm_params_for_row(p, row, &pr);
      if (!(models[g] = arm_model_build(&pr, err)) ||
          !(data[g] = arm_data_create(models[g]))) {
        rc = -1;
        break;
      }
    }
    const ArmModel *m = models[g];
    static const char *const names[2] = {"p1_kpa", "p2_kpa"};
    const double press[2] = {row->p1, row->p2};
    if (arm_params_check_pressures(&m->par, press, 2, names, err)) {
      arm_error_prefix(err, "data line %d: ", row->line);
      rc = -1;
      break;
    }
    double q[ARM_MAX_Q], *warm = q_cache ? q_cache + (size_t)i * m->nq : NULL;
    /* a cache entry of zeros (never solved) is no warm start */
    if (warm && warm[0] == 0) warm = NULL;
    ArmEquilibrium info;
    ArmError why;
    if (arm_equilibrium(m, data[g], press, warm, q, &info, &why) != 0) {
      rc = ERR("data line %d: no steady state at %g, %g kPa: %s", row->line, row->p1, row->p2, why.message);
      break;
    }
    if (q_cache) memcpy(q_cache + (size_t)i * m->nq, q, sizeof(double) * (size_t)m->nq);
    ArmShape sh = arm_shape(m, q);
    s_model[i] = sh.s;
    theta_model_deg[i] = sh.theta * DEG;
  }
  for (int g = 0; g < 2; g++) {
    arm_data_free(data[g]);
    arm_model_free(models[g]);
  }
  return rc;
}

ArmTableRms arm_table_rms(const ArmDataset *ds, int gravity, const double *s_model,
                          const double *theta_model_deg) {
  ArmTableRms r = {0};
  double sp = 0, tp = 0, sm = 0, tm = 0;
  int np = 0, nm = 0;
  for (int i = 0; i < ds->n; i++) {
    const ArmMeasurement *row = &ds->rows[i];
    if (row->gravity != gravity) continue;
    r.rows++;
    if (isfinite(row->s_paper) && isfinite(row->theta_paper_deg)) {
      sp += pow(row->s_paper - row->s, 2);
      tp += pow(row->theta_paper_deg - row->theta_deg, 2);
      np++;
    }
    if (s_model && isfinite(s_model[i])) {
      sm += pow(s_model[i] - row->s, 2);
      tm += pow(theta_model_deg[i] - row->theta_deg, 2);
      nm++;
    }
  }
  r.s_paper_mm = np ? 1e3 * sqrt(sp / np) : NAN;
  r.theta_paper_deg = np ? sqrt(tp / np) : NAN;
  r.s_model_mm = nm ? 1e3 * sqrt(sm / nm) : NAN;
  r.theta_model_deg = nm ? sqrt(tm / nm) : NAN;
  return r;
}
