/* Input schedule CSV: pressures, and loads by named columns. */
#include "schedule.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_fail(err, "", __VA_ARGS__)

/* "fx_tip", "tz_12": the component (0..5) and module (0: tip); -1 when it is not one */
static int load_column(const char *name, int *comp, int *module) {
  static const char *const comps[6] = {"fx_", "fy_", "fz_", "tx_", "ty_", "tz_"};
  for (int c = 0; c < 6; c++)
    if (!strncmp(name, comps[c], 3)) {
      *comp = c;
      if (!strcmp(name + 3, "tip")) return *module = 0;
      return arm_parse_int(name + 3, module) == 0 && *module >= 1 ? 0 : -1;
    }
  return -1;
}

/* the header's load columns (fields past the pressures), into out */
static int header_loads(char **f, int nf, const ArmModel *m, int lineno, ArmSchedule *out, ArmError *err) {
  for (int i = 0; i < nf; i++) {
    int comp, module;
    if (load_column(f[i], &comp, &module))
      return ERR("schedule line %d: column '%s' is not a load's (fx_K, fy_K, fz_K, tx_K, ty_K, tz_K; K a module or tip)",
                 lineno, f[i]);
    if (module > m->n) return ERR("schedule line %d: column '%s': module %d is outside 1..%d (or tip)", lineno, f[i], module, m->n);
    int l = 0;
    while (l < out->nloads && out->load_module[l] != module) l++;
    if (l == out->nloads) {
      if (out->nloads + m->par.nloads == ARM_MAX_LOADS)
        return ERR("schedule line %d: loads at more than %d modules with the model's %d", lineno,
                   ARM_MAX_LOADS - m->par.nloads, m->par.nloads);
      out->load_module[out->nloads++] = module;
    }
    for (int j = 0; j < i; j++)
      if (out->col_load[j] == l && out->col_comp[j] == comp) return ERR("schedule line %d: column '%s' twice", lineno, f[i]);
    out->col_load[i] = (unsigned char)l;
    out->col_comp[i] = (unsigned char)comp;
  }
  out->ncols = nf;
  return 0;
}

/* the loads of a row whose values are v (the schedule's columns), after the model's */
static int row_loads(const ArmSchedule *s, const ArmModel *m, const double *v, ArmLoad *l) {
  const int base = m->par.nloads;
  memcpy(l, m->par.loads, sizeof *l * (size_t)base);
  memset(l + base, 0, sizeof *l * (size_t)s->nloads);
  for (int j = 0; j < s->nloads; j++) l[base + j].module = s->load_module[j];
  for (int c = 0; c < s->ncols; c++) {
    ArmLoad *x = &l[base + s->col_load[c]];
    if (s->col_comp[c] < 3) x->force[s->col_comp[c]] = v[c];
    else x->torque[s->col_comp[c] - 3] = v[c];
  }
  return base + s->nloads;
}

int arm_schedule_parse(const char *text, const ArmModel *m, ArmSchedule *out, ArmError *err) {
  memset(out, 0, sizeof *out);
  int cap = 0, rc = -1, failed = 0;
  ArmCsvReader rd;
  arm_csv_begin(&rd, text);
  char *s;
  while ((s = arm_csv_next(&rd, "schedule", err, &failed))) {
    const int lineno = rd.line, np = m->np;
    char *f[1 + ARM_MAX_PRESSURES + ARM_SCHEDULE_MAX_LOAD_COLUMNS + 1], name[16];
    const int want = 1 + np + out->ncols;
    const int nf = arm_csv_split(s, f, (int)(sizeof f / sizeof f[0]));
    if (out->n == 0 && !out->ncols && nf >= 1 + np && !strcmp(f[0], "t")) { /* the header, named as the columns */
      int header = 1;
      for (int k = 0; header && k < np; k++) {
        arm_pressure_name(m, k, name, sizeof name);
        header &= !strcmp(f[1 + k], name);
      }
      if (header) {
        if (nf - 1 - np > ARM_SCHEDULE_MAX_LOAD_COLUMNS) { ERR("schedule line %d: more than %d load columns", lineno, ARM_SCHEDULE_MAX_LOAD_COLUMNS); goto done; }
        if (header_loads(f + 1 + np, nf - 1 - np, m, lineno, out, err)) goto done;
        continue;
      }
    }
    if (nf != want) {
      ERR("schedule line %d: expects %d fields t,%s%s", lineno, want, np > 2 ? "p_1_1,..." : "p1,p2",
          out->ncols ? " and the header's load columns" : "");
      goto done;
    }
    ArmStep st;
    if (arm_parse_double(f[0], &st.t) || st.t < 0 || st.t > 1e6) { ERR("schedule line %d: t '%s' is not a time in [0, 1e6] s", lineno, f[0]); goto done; }
    for (int k = 0; k < np; k++)
      if (arm_parse_double(f[1 + k], &st.p[k])) {
        arm_pressure_name(m, k, name, sizeof name);
        arm_fail(err, name, "schedule line %d: %s '%s' is not a number of kPa", lineno, name, f[1 + k]);
        goto done;
      }
    if (arm_check_pressure_vector(m, st.p, "", err)) {
      arm_error_prefix(err, "schedule line %d: ", lineno);
      goto done;
    }
    double v[ARM_SCHEDULE_MAX_LOAD_COLUMNS];
    for (int c = 0; c < out->ncols; c++)
      if (arm_parse_double(f[1 + np + c], &v[c])) {
        ERR("schedule line %d: column %d '%s' is not a number (N or N m)", lineno, 2 + np + c, f[1 + np + c]);
        goto done;
      }
    if (out->ncols) {
      ArmLoad l[ARM_MAX_LOADS];
      const int nl = row_loads(out, m, v, l);
      if (arm_loads_check(&m->par, l + m->par.nloads, nl - m->par.nloads, "@", err)) {
        arm_error_prefix(err, "schedule line %d: ", lineno);
        goto done;
      }
    }
    if (out->n > 0 && !(st.t > out->steps[out->n - 1].t)) { ERR("schedule line %d: t = %g s is not after the previous row's %g s", lineno, st.t, out->steps[out->n - 1].t); goto done; }
    if (out->n == ARM_SCHEDULE_MAX_ROWS) { ERR("schedule line %d: more than %d rows", lineno, ARM_SCHEDULE_MAX_ROWS); goto done; }
    if (out->n == cap) {
      cap = cap ? 2 * cap : 64;
      ArmStep *grown = realloc(out->steps, sizeof *grown * (size_t)cap);
      double *vals = out->ncols ? realloc(out->values, sizeof *vals * (size_t)cap * (size_t)out->ncols) : NULL;
      if (grown) out->steps = grown;
      if (vals) out->values = vals;
      if (!grown || (out->ncols && !vals)) { ERR("schedule: out of memory"); goto done; }
    }
    if (out->ncols) memcpy(out->values + (size_t)out->n * (size_t)out->ncols, v, sizeof *v * (size_t)out->ncols);
    out->steps[out->n++] = st;
  }
  if (failed) goto done;
  if (out->n == 0) { ERR("schedule: no rows t,%s", m->np > 2 ? "p_1_1,..." : "p1,p2"); goto done; }
  rc = 0;
done:
  if (rc) arm_schedule_free(out);
  return rc;
}

int arm_schedule_load(const char *path, const ArmModel *m, ArmSchedule *out, ArmError *err) {
  char *buf = arm_read_text_file("schedule", path, 256L << 20, err);
  if (!buf) return -1;
  int rc = arm_schedule_parse(buf, m, out, err);
  free(buf);
  return rc;
}

void arm_schedule_free(ArmSchedule *s) {
  free(s->steps);
  free(s->values);
  memset(s, 0, sizeof *s);
}

void arm_schedule_apply(const ArmSchedule *s, int k, ArmData *d) {
  ArmError err = {0};
  arm_data_set_pressure_vector(d, s->steps[k].p, d->m->np, &err); /* checked when parsed */
  if (!s->ncols) return;
  ArmLoad l[ARM_MAX_LOADS];
  const int n = row_loads(s, d->m, s->values + (size_t)k * (size_t)s->ncols, l);
  arm_data_set_loads(d, l, n, &err);
}
