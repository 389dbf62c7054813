/* Pressure schedule CSV. */
#include "schedule.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_errorf(err, err_sz, __VA_ARGS__)

static char *trim(char *s) {
  while (isspace((unsigned char)*s)) s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
  return s;
}

char *arm_csv_next_line(const char **text, char *line, size_t line_sz, int *too_long) {
  const char *c = *text;
  *too_long = 0;
  if (!*c) return NULL;
  const char *nl = strchr(c, '\n');
  size_t len = nl ? (size_t)(nl - c) : strlen(c);
  *text = c + len + (nl ? 1 : 0);
  if (len >= line_sz) {
    *too_long = 1;
    len = 0;
  }
  memcpy(line, c, len);
  line[len] = '\0';
  char *s = trim(line);
  return *s == '#' ? s + strlen(s) : s;
}

/* split a line into exactly n comma-separated fields; -1 on another count */
int arm_csv_fields(char *line, char **fields, int n) {
  int k = 0;
  char *p = line;
  for (;;) {
    char *comma = strchr(p, ',');
    if (k == n) return -1;
    if (comma) *comma = '\0';
    fields[k++] = trim(p);
    if (!comma) break;
    p = comma + 1;
  }
  return k == n ? 0 : -1;
}

int arm_schedule_parse(const char *text, const ArmModel *m, ArmSchedule *out, char *err,
                       int err_sz) {
  const ArmParams *p = &m->par;
  out->steps = NULL;
  out->n = 0;
  int cap = 0, lineno = 0, rc = -1;
  const char *c = text;
  char line[1024];
  char *s;
  int too_long;
  while ((s = arm_csv_next_line(&c, line, sizeof line, &too_long))) {
    lineno++;
    if (too_long) { ERR("schedule line %d: longer than %zu characters", lineno, sizeof line - 1); goto done; }
    if (!*s) continue;
    char *f[3];
    if (arm_csv_fields(s, f, 3) != 0) { ERR("schedule line %d: expects 3 fields t,p1,p2", lineno); goto done; }
    if (out->n == 0 && !strcmp(f[0], "t") && !strcmp(f[1], "p1") && !strcmp(f[2], "p2")) continue;
    ArmStep st;
    if (arm_parse_double(f[0], &st.t) || st.t < 0 || st.t > 1e6) { ERR("schedule line %d: t '%s' is not a time in [0, 1e6] s", lineno, f[0]); goto done; }
    if (arm_parse_double(f[1], &st.p1) || st.p1 < p->p_min || st.p1 > p->p_max) { ERR("schedule line %d: p1 '%s' is outside [%g, %g] kPa", lineno, f[1], p->p_min, p->p_max); goto done; }
    if (arm_parse_double(f[2], &st.p2) || st.p2 < p->p_min || st.p2 > p->p_max) { ERR("schedule line %d: p2 '%s' is outside [%g, %g] kPa", lineno, f[2], p->p_min, p->p_max); goto done; }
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
  if (out->n == 0) { ERR("schedule: no rows t,p1,p2"); goto done; }
  rc = 0;
done:
  if (rc) arm_schedule_free(out);
  return rc;
}

int arm_schedule_load(const char *path, const ArmModel *m, ArmSchedule *out, char *err,
                      int err_sz) {
  char *buf = arm_read_text_file("schedule", path, 256L << 20, err, err_sz);
  if (!buf) return -1;
  int rc = arm_schedule_parse(buf, m, out, err, err_sz);
  free(buf);
  return rc;
}

void arm_schedule_free(ArmSchedule *s) {
  free(s->steps);
  s->steps = NULL;
  s->n = 0;
}
