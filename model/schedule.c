/* Pressure schedule CSV. */
#include "schedule.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_fail(err, "", __VA_ARGS__)

int arm_schedule_parse(const char *text, const ArmModel *m, ArmSchedule *out, ArmError *err) {
  out->steps = NULL;
  out->n = 0;
  int cap = 0, rc = -1, failed = 0;
  ArmCsvReader rd;
  arm_csv_begin(&rd, text);
  char *s;
  while ((s = arm_csv_next(&rd, "schedule", err, &failed))) {
    const int lineno = rd.line, np = m->np;
    char *f[1 + ARM_MAX_PRESSURES], name[16];
    if (arm_csv_fields(s, f, 1 + np) != 0) {
      ERR("schedule line %d: expects %d fields t,%s", lineno, 1 + np, np > 2 ? "p_1_1,..." : "p1,p2");
      goto done;
    }
    if (out->n == 0 && !strcmp(f[0], "t")) { /* the header, named as the columns */
      int header = 1;
      for (int k = 0; k < np; k++) {
        arm_pressure_name(m, k, name, sizeof name);
        header &= !strcmp(f[1 + k], name);
      }
      if (header) continue;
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
    if (out->n > 0 && !(st.t > out->steps[out->n - 1].t)) { ERR("schedule line %d: t = %g s is not after the previous row's %g s", lineno, st.t, out->steps[out->n - 1].t); goto done; }
    if (out->n == ARM_SCHEDULE_MAX_ROWS) { ERR("schedule line %d: more than %d rows", lineno, ARM_SCHEDULE_MAX_ROWS); goto done; }
    if (out->n == cap) {
      cap = cap ? 2 * cap : 64;
      ArmStep *grown = realloc(out->steps, sizeof *grown * (size_t)cap);
      if (!grown) { ERR("schedule: out of memory"); goto done; }
      out->steps = grown;
    }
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
  s->steps = NULL;
  s->n = 0;
}
