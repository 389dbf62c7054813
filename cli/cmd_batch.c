/* armsim batch: JSON-lines jobs on the farm (every core; every rank under armsim-mpi),
 * one JSON line out per job, in input order. A job is described as the Python bindings
 * and the CLI describe it (docs/batch.md) and run through the C API (include/armsim/),
 * whose refusals name their field: each job's failure is that job's result alone. */
#include "cli.h"
#include "farm.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "armsim/armsim.h"
#include "model/params.h"
#include "model/report.h"
#include "model/util.h"

#define BATCH_MAX_LINE (64L << 20) /* bytes: a job is a few hundred; a schedule may be long */

typedef struct Batch {
  FILE *in;
  long line;           /* of the last line read, 1-based */
  char *buf;
  size_t cap;
  FILE *out;
  char open_error[512]; /* --jobs could not be opened: the farm's first next() says so */
} Batch;

/* a worker's last model, kept while the jobs describe the same one (building it costs
 * more than a short job: the bending dampers' default is searched) */
typedef struct Worker {
  char *key;
  armsim_model *m;
  double scene_p[ARMSIM_MAX_PRESSURES]; /* kPa, the scene's pressures (scene_np of them) */
  int scene_np;
} Worker;

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* item input: "LINE\n" then the line's text (blank lines are no jobs) */
static int batch_next(void *ctx, long i, ArmBuf *in) {
  Batch *b = ctx;
  (void)i;
  if (b->open_error[0]) return arm_buf_printf(in, "%s", b->open_error), -1;
  for (;;) {
    errno = 0;
    const ssize_t n = getline(&b->buf, &b->cap, b->in);
    if (n < 0) {
      if (!errno || feof(b->in)) return 0;
      arm_buf_printf(in, "--jobs: cannot read line %ld: %s", b->line + 1, strerror(errno));
      return -1;
    }
    b->line++;
    size_t len = (size_t)n;
    while (len && (b->buf[len - 1] == '\n' || b->buf[len - 1] == '\r')) len--;
    size_t lead = 0;
    while (lead < len && (b->buf[lead] == ' ' || b->buf[lead] == '\t')) lead++;
    if (lead == len) continue;
    if (len - lead > BATCH_MAX_LINE) lead = len; /* no text: the worker says it was too long */
    if (arm_buf_printf(in, "%ld\n", b->line) || arm_buf_append(in, b->buf + lead, len - lead)) {
      arm_buf_printf(in, "--jobs: out of memory at line %ld", b->line);
      return -1;
    }
    return 1;
  }
}

static void *batch_worker(void *ctx) {
  (void)ctx;
  return calloc(1, sizeof(Worker));
}

static void batch_worker_free(void *w) {
  Worker *k = w;
  free(k->key);
  armsim_model_free(k->m);
  free(k);
}

/* --- a job --- */

typedef struct Job {
  const cJSON *doc;
  armsim_error err;
} Job;

static int refuse(Job *j, const char *field, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int refuse(Job *j, const char *field, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  snprintf(j->err.field, sizeof j->err.field, "%s", field);
  vsnprintf(j->err.message, sizeof j->err.message, fmt, ap);
  va_end(ap);
  return -1;
}

/* every job's keys, then each command's own (a key of another command fails the job: an
 * equilibrium given t_end was meant as something else) */
static const char *const job_keys[] = {"id", "command", "arm", "preset", "sections", "modules", "gravity",
                                       "params", "scene", "set", "loads", NULL};
static const char *const simulate_keys[] = {"pressures", "p1", "p2", "schedule", "t_end", "dt", "q0", "qd0",
                                            "rtol", "atol", NULL};
static const char *const equilibrium_keys[] = {"pressures", "p1", "p2", NULL};
static const char *const inverse_keys[] = {"tip", "s", "theta", "kappa", "phi", "section", NULL};

static int in_list(const char *const *list, const char *key) {
  for (int i = 0; list[i]; i++)
    if (!strcmp(list[i], key)) return 1;
  return 0;
}
/* those that describe the model: a worker keeps a model while these stay the same */
static const char *const model_keys[] = {"arm", "preset", "sections", "modules", "gravity", "params", "scene", "set", "loads", NULL};

static const cJSON *get(const Job *j, const char *key) { return cJSON_GetObjectItemCaseSensitive(j->doc, key); }

static int number(Job *j, const char *key, double def, double lo, double hi, const char *unit, double *v) {
  const cJSON *x = get(j, key);
  *v = def;
  if (!x) return 0;
  if (!cJSON_IsNumber(x) || !(x->valuedouble >= lo && x->valuedouble <= hi)) {
    char *shown = cJSON_PrintUnformatted(x);
    refuse(j, key, "%s: '%.40s' is not a number in [%g, %g]%s%s", key, shown ? shown : "?", lo, hi, *unit ? " " : "", unit);
    free(shown);
    return -1;
  }
  *v = x->valuedouble;
  return 0;
}

static int text(Job *j, const char *key, const char **v) {
  const cJSON *x = get(j, key);
  *v = NULL;
  if (!x) return 0;
  if (!cJSON_IsString(x)) return refuse(j, key, "%s: is not a string", key);
  *v = x->valuestring;
  return 0;
}

/* a list of n numbers (n < 0: any length up to -n), into v; its length or -1 */
static int list(Job *j, const char *key, int n, double *v) {
  const cJSON *x = get(j, key);
  const int max = n < 0 ? -n : n, len = cJSON_GetArraySize(x);
  if (!cJSON_IsArray(x) || (n >= 0 && len != n) || len > max)
    return n >= 0 ? refuse(j, key, "%s: is not a list of %d numbers", key, n)
                  : refuse(j, key, "%s: is not a list of at most %d numbers", key, max);
  int i = 0;
  const cJSON *e;
  cJSON_ArrayForEach(e, x) {
    if (!cJSON_IsNumber(e)) return refuse(j, key, "%s: element %d is not a number", key, i + 1);
    v[i++] = e->valuedouble;
  }
  return len;
}

static armsim_model *job_model(Job *j, Worker *w, double *scene_p, int *scene_np) {
  /* the model's description, canonical: the same text, the same model */
  cJSON *k = cJSON_CreateObject();
  for (int i = 0; model_keys[i]; i++) {
    const cJSON *x = get(j, model_keys[i]);
    if (x) cJSON_AddItemToObject(k, model_keys[i], cJSON_Duplicate(x, 1));
  }
  char *key = cJSON_PrintUnformatted(k);
  cJSON_Delete(k);
  *scene_np = 0;
  if (key && w->key && !strcmp(w->key, key)) { /* the worker's: the same description */
    free(key);
    memcpy(scene_p, w->scene_p, sizeof w->scene_p);
    *scene_np = w->scene_np;
    return w->m;
  }
  armsim_params *p = NULL;
  const char *preset, *arm, *scene, *grav;
  double mods, secs;
  if (!key) return refuse(j, "", "out of memory"), NULL;
  if (text(j, "preset", &preset) || text(j, "arm", &arm) || text(j, "scene", &scene) || text(j, "gravity", &grav) ||
      number(j, "modules", 0, 1, ARM_MAX_SECTION_MODULES, "", &mods) || number(j, "sections", 0, 1, ARM_MAX_SECTIONS, "", &secs))
    goto bad;
  if ((mods && mods != floor(mods)) || (secs && secs != floor(secs))) {
    if (mods != floor(mods)) refuse(j, "modules", "modules: '%g' is not a whole number in [1, %d]", mods, ARM_MAX_SECTION_MODULES);
    else refuse(j, "sections", "sections: '%g' is not a whole number in [1, %d]", secs, ARM_MAX_SECTIONS);
    goto bad;
  }
  if (!(p = armsim_params_create(preset ? preset : "consistent", &j->err))) goto bad;
  if (scene && armsim_params_load_world(p, scene, scene_p, scene_np, &j->err)) goto bad;
  const cJSON *doc = get(j, "params");
  if (doc) {
    char *t = cJSON_IsObject(doc) ? cJSON_PrintUnformatted(doc) : NULL;
    const int rc = cJSON_IsString(doc) ? armsim_params_load_file(p, doc->valuestring, &j->err)
                   : t ? armsim_params_apply_json(p, t, &j->err)
                       : refuse(j, "params", "params: is not a document (an object) or a file's path");
    free(t);
    if (rc) goto bad;
  }
  if ((arm && armsim_params_set_arm(p, arm, &j->err)) || (secs && armsim_params_set_sections(p, (int)secs, &j->err)) ||
      (mods && armsim_params_set_modules(p, (int)mods, &j->err)))
    goto bad;

  if (grav && (strcmp(grav, "on") && strcmp(grav, "off"))) {
    refuse(j, "gravity", "gravity: '%s' is not one of on, off", grav);
    goto bad;
  }
  if (grav && armsim_params_set_gravity(p, !strcmp(grav, "on"), &j->err)) goto bad;
  const cJSON *set = get(j, "set"), *e;
  if (set && !cJSON_IsObject(set)) {
    refuse(j, "set", "set: is not an object of key: value (as --set KEY=VALUE)");
    goto bad;
  }
  cJSON_ArrayForEach(e, set) {
    char v[64];
    if (cJSON_IsNumber(e)) snprintf(v, sizeof v, "%.17g", e->valuedouble);
    else if (cJSON_IsString(e)) snprintf(v, sizeof v, "%s", e->valuestring);
    else {
      refuse(j, "set", "set: %s is not a number or a string", e->string);
      goto bad;
    }
    if (armsim_params_set(p, e->string, v, &j->err)) goto bad;
  }
  const cJSON *loads = get(j, "loads");
  if (loads) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "loads", cJSON_Duplicate(loads, 1));
    char *t = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    const int rc = !t || armsim_params_apply_json(p, t, &j->err);
    free(t);
    if (rc) {
      if (!j->err.field[0]) snprintf(j->err.field, sizeof j->err.field, "loads");
      goto bad;
    }
  }
  armsim_model *m = armsim_model_create(p, &j->err);
  armsim_params_free(p);
  if (!m) {
    free(key);
    return NULL;
  }
  armsim_model_free(w->m);
  free(w->key);
  w->m = m, w->key = key;
  memcpy(w->scene_p, scene_p, sizeof w->scene_p);
  w->scene_np = *scene_np;
  return m;
bad:
  armsim_params_free(p);
  free(key);
  return NULL;
}

/* the job's pressures (kPa): "pressures", or "p1", "p2" for an arm of two, else the
 * scene's, else p_atm; -1 refused; 0 none given (and none required) */
static int job_pressures(Job *j, const armsim_model *m, const double *scene_p, int scene_np, int required, double *p) {
  const int np = armsim_model_npressures(m);
  double lo, hi, atm;
  armsim_model_pressure_range(m, &lo, &hi, &atm);
  for (int i = 0; i < np; i++) p[i] = scene_np == np ? scene_p[i] : atm;
  const int has_list = get(j, "pressures") != NULL, has_pair = get(j, "p1") || get(j, "p2");
  if (has_list && has_pair) return refuse(j, "pressures", "pressures: give pressures or p1, p2, not both");
  if (has_pair) {
    if (np != 2) return refuse(j, "p1", "p1: this arm has %d pressures: give \"pressures\" (a list of %d, kPa)", np, np);
    if (!get(j, "p1") || !get(j, "p2")) /* as the CLI: one of the two is no job */
      return refuse(j, get(j, "p1") ? "p2" : "p1", "%s: is required with %s (kPa absolute in [%g, %g])",
                    get(j, "p1") ? "p2" : "p1", get(j, "p1") ? "p1" : "p2", lo, hi);
    if (number(j, "p1", atm, lo, hi, "kPa", &p[0]) || number(j, "p2", atm, lo, hi, "kPa", &p[1])) return -1;
    return 1;
  }
  if (has_list) {
    if (list(j, "pressures", np, p) < 0) return -1;
    for (int i = 0; i < np; i++)
      if (!(p[i] >= lo && p[i] <= hi))
        return refuse(j, "pressures", "pressures: %s = %g kPa is not in [%g, %g] kPa", armsim_model_pressure_name(m, i), p[i], lo, hi);
    return 1;
  }
  if (required && scene_np != np)
    return refuse(j, np == 2 ? "p1" : "pressures", "%s: is required (%s, kPa absolute in [%g, %g])", np == 2 ? "p1" : "pressures",
                  np == 2 ? "p1 and p2, or pressures" : "pressures: a list of the arm's", lo, hi);
  return 0;
}

/* the schedule: a CSV file's path, or rows [t, pressures...] (s, kPa) */
static char *job_schedule(Job *j, const armsim_model *m) {
  const cJSON *s = get(j, "schedule"), *row;
  ArmError e = {0};
  if (cJSON_IsString(s)) {
    char *t = arm_read_text_file("schedule", s->valuestring, 64L << 20, &e);
    if (!t) refuse(j, "schedule", "%s", e.message);
    return t;
  }
  const int np = armsim_model_npressures(m);
  if (!cJSON_IsArray(s)) return refuse(j, "schedule", "schedule: is not a file's path or a list of rows [t, p...]"), NULL;
  ArmBuf b = {0};
  arm_buf_printf(&b, "t");
  for (int i = 0; i < np; i++) arm_buf_printf(&b, ",%s", armsim_model_pressure_name(m, i));
  arm_buf_printf(&b, "\n");
  int r = 0;
  cJSON_ArrayForEach(row, s) {
    r++;
    const cJSON *x;
    if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != np + 1) {
      refuse(j, "schedule", "schedule: row %d is not [t, %d pressures] (s, kPa)", r, np);
      arm_buf_free(&b);
      return NULL;
    }
    int c = 0;
    cJSON_ArrayForEach(x, row) {
      if (!cJSON_IsNumber(x)) {
        refuse(j, "schedule", "schedule: row %d, value %d is not a number", r, c + 1);
        arm_buf_free(&b);
        return NULL;
      }
      arm_buf_printf(&b, "%s%.17g", c++ ? "," : "", x->valuedouble);
    }
    arm_buf_printf(&b, "\n");
  }
  return b.p;
}

/* simulate: the columns and rows `simulate --format json` prints, into out */
static int run_simulate(Job *j, armsim_model *m, const double *scene_p, int scene_np, ArmBuf *out) {
  double p[ARMSIM_MAX_PRESSURES], t_end, dt, rtol, atol, *rows = NULL;
  char *sched = NULL;
  long nrows = 0;
  int rc = -1;
  armsim_data *d = NULL;
  const int has_sched = get(j, "schedule") != NULL;
  if (job_pressures(j, m, scene_p, scene_np, !has_sched, p) < 0 ||
      number(j, "t_end", 2.0, 1e-9, 1e6, "s", &t_end) || number(j, "dt", 0.01, 1e-9, 1e6, "s", &dt) ||
      number(j, "rtol", 1e-6, 1e-14, 1e-1, "", &rtol) || number(j, "atol", 1e-9, 1e-16, 1e-1, "", &atol))
    return -1;
  if (has_sched && !(sched = job_schedule(j, m))) return -1;
  if (!(d = armsim_data_create(m, &j->err)) || armsim_data_set_tolerances(d, rtol, atol, &j->err) ||
      armsim_data_set_pressures(d, p, armsim_model_npressures(m), &j->err))
    goto done;
  const int nc = armsim_model_ncoords(m);
  double q0[ARMSIM_MAX_COORDS], qd0[ARMSIM_MAX_COORDS];
  const int has_q0 = get(j, "q0") != NULL, has_qd0 = get(j, "qd0") != NULL;
  if ((has_q0 && list(j, "q0", nc, q0) < 0) || (has_qd0 && list(j, "qd0", nc, qd0) < 0)) goto done;
  if ((has_q0 || has_qd0) && armsim_data_set_state(d, has_q0 ? q0 : NULL, has_qd0 ? qd0 : NULL, &j->err)) {
    /* the API names q, qd; the job q0, qd0 */
    if (!strcmp(j->err.field, "q") || !strcmp(j->err.field, "qd")) strcat(j->err.field, "0");
    goto done;
  }
  if (armsim_simulate(d, t_end, dt, sched, &rows, &nrows, &j->err)) goto done;
  const int ncol = armsim_model_ncolumns(m);
  arm_buf_printf(out, "\"columns\":[");
  for (int c = 0; c < ncol; c++) arm_buf_printf(out, "%s\"%s\"", c ? "," : "", armsim_model_column(m, c));
  arm_buf_printf(out, "],\"rows\":[");
  for (long r = 0; r < nrows; r++) {
    if (arm_buf_reserve(out, 32 * (size_t)ncol + 4)) {
      refuse(j, "", "out of memory for %ld rows", nrows);
      goto done;
    }
    if (r) out->p[out->len++] = ',';
    out->len += arm_json_table_row(out->p + out->len, rows + (size_t)r * ncol, ncol);
  }
  rc = arm_buf_printf(out, "]");
done:
  armsim_free(rows);
  armsim_free(sched);
  armsim_data_free(d);
  return rc;
}

/* a document's members (cJSON's text) into out, without its braces */
static int splice(Job *j, char *doc, ArmBuf *out) {
  if (!doc) return j->err.message[0] ? -1 : refuse(j, "", "out of memory");
  cJSON *o = doc ? cJSON_Parse(doc) : NULL;
  armsim_free(doc);
  char *t = o ? cJSON_PrintUnformatted(o) : NULL;
  cJSON_Delete(o);
  const size_t n = t ? strlen(t) : 0;
  const int rc = n >= 2 ? arm_buf_append(out, t + 1, n - 2) : refuse(j, "", "out of memory");
  free(t);
  return rc;
}

static int run_inverse(Job *j, armsim_model *m, ArmBuf *out) {
  const int has_tip = get(j, "tip") != NULL, has_s = get(j, "s") != NULL, has_theta = get(j, "theta") != NULL,
            has_kappa = get(j, "kappa") != NULL;
  double s, v, phi, section;
  if (has_tip) {
    double tip[3];
    if (has_s || has_theta || has_kappa) return refuse(j, "tip", "tip: give tip alone (or s with theta or kappa)");
    if (list(j, "tip", 3, tip) < 0) return -1;
    return splice(j, armsim_inverse_tip_json(m, tip, &j->err), out);
  }
  if (!has_s || has_theta == has_kappa)
    return refuse(j, "s", "s: an inverse takes tip [x, y, z] (m), s with theta (m, deg), or s with kappa (m, 1/m)");
  if (number(j, "s", 0, -1e300, 1e300, "m", &s)) return -1;
  if (has_theta) {
    if (get(j, "phi") || get(j, "section")) return refuse(j, "theta", "theta: s, theta take no phi or section");
    if (number(j, "theta", 0, -1e300, 1e300, "deg", &v)) return -1;
    return splice(j, armsim_inverse_bend_json(m, s, v, &j->err), out);
  }
  if (number(j, "kappa", 0, -1e300, 1e300, "1/m", &v) || number(j, "phi", 0, -1e300, 1e300, "deg", &phi) ||
      number(j, "section", 1, 1, armsim_model_nsections(m), "", &section))
    return -1;
  if (section != floor(section)) return refuse(j, "section", "section: is not a whole number in [1, %d]", armsim_model_nsections(m));
  return splice(j, armsim_inverse_section_json(m, (int)section, s, v, phi, &j->err), out); /* 1-based */
}

static int run_job(Job *j, Worker *w, ArmBuf *out) {
  const char *command;
  if (text(j, "command", &command)) return -1;
  if (!command) return refuse(j, "command", "command: required: simulate, equilibrium or inverse");
  const int sim = !strcmp(command, "simulate"), eq = !strcmp(command, "equilibrium"), inv = !strcmp(command, "inverse");
  if (!sim && !eq && !inv) return refuse(j, "command", "command: '%s' is not one of simulate, equilibrium, inverse", command);
  const char *const *own = sim ? simulate_keys : eq ? equilibrium_keys : inverse_keys;
  for (const cJSON *e = j->doc->child; e; e = e->next)
    if (!in_list(job_keys, e->string) && !in_list(own, e->string))
      return refuse(j, e->string,
                    in_list(simulate_keys, e->string) || in_list(inverse_keys, e->string)
                        ? "%s: is not a key of a%s %s job (docs/batch.md)"
                        : "%s: is not a job's key%s%s (docs/batch.md)",
                    e->string, in_list(simulate_keys, e->string) || in_list(inverse_keys, e->string) ? (eq || inv ? "n" : "") : "",
                    in_list(simulate_keys, e->string) || in_list(inverse_keys, e->string) ? command : "");
  double scene_p[ARMSIM_MAX_PRESSURES], p[ARMSIM_MAX_PRESSURES];
  int scene_np;
  armsim_model *m = job_model(j, w, scene_p, &scene_np);
  if (!m) return -1;
  if (sim) return run_simulate(j, m, scene_p, scene_np, out);
  if (inv) return run_inverse(j, m, out);
  if (job_pressures(j, m, scene_p, scene_np, 1, p) < 0) return -1;
  return splice(j, armsim_equilibrium_json(m, p, armsim_model_npressures(m), &j->err), out);
}

static void add_error(ArmBuf *out, const char *id, const armsim_error *e) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "field", e->field);
  cJSON_AddStringToObject(o, "message", e->message[0] ? e->message : "failed");
  char *t = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  arm_buf_printf(out, "{\"id\":%s,\"ok\":false,\"error\":%s", id, t ? t : "{}");
  free(t);
}

static int batch_work(void *ctx, void *wv, long i, const char *in, size_t in_len, ArmBuf *out) {
  (void)ctx, (void)i, (void)in_len;
  const double t0 = now_s();
  char *end;
  const long line = strtol(in, &end, 10);
  const char *text_ = end + 1, *parse_end = NULL;
  Job j = {0};
  cJSON *doc = cJSON_ParseWithOpts(text_, &parse_end, 1);
  char *id = NULL;
  const cJSON *idv = cJSON_IsObject(doc) ? cJSON_GetObjectItemCaseSensitive(doc, "id") : NULL;
  id = idv ? cJSON_PrintUnformatted(idv) : NULL;
  if (!doc || !cJSON_IsObject(doc)) {
    refuse(&j, "line", "line %ld: %s", line,
           !*text_ ? "longer than 64 MiB"
           : !doc  ? "not JSON (a job is one object on one line)"
                   : "not a job (a JSON object)");
    if (!doc && parse_end && parse_end > text_)
      snprintf(j.err.message + strlen(j.err.message), sizeof j.err.message - strlen(j.err.message),
               " near byte %ld", (long)(parse_end - text_) + 1);
    add_error(out, "null", &j.err);
    arm_buf_printf(out, ",\"line\":%ld,\"wall_s\":%.6f}", line, now_s() - t0);
  } else {
    j.doc = doc;
    const size_t mark = out->len;
    arm_buf_printf(out, "{\"id\":%s,\"ok\":true,", id ? id : "null");
    const size_t body = out->len;
    if (run_job(&j, wv, out)) {
      out->len = mark; /* the error alone */
      if (!j.err.field[0] && !j.err.message[0]) snprintf(j.err.message, sizeof j.err.message, "failed");
      add_error(out, id ? id : "null", &j.err);
      arm_buf_printf(out, ",\"line\":%ld", line);
    } else if (out->len == body) {
      out->len--; /* no members: drop the comma */
    }
    arm_buf_printf(out, ",\"wall_s\":%.6f}", now_s() - t0);
  }
  free(id);
  cJSON_Delete(doc);
  if (!out->p || arm_buf_printf(out, "\n")) {
    out->len = 0;
    arm_buf_printf(out, "out of memory for job %ld's result (line %ld)", i + 1, line);
    return 1;
  }
  return 0;
}

static int batch_emit(void *ctx, long i, const char *out, size_t len) {
  Batch *b = ctx;
  (void)i;
  /* each result as soon as it and those before it are done: a script waiting on one reads it */
  return fwrite(out, 1, len, b->out) != len || fflush(b->out) != 0;
}

int cmd_batch(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  const int r = cli_parse(cmd, argc, argv, &a);
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  double threads;
  if (cli_number(cmd, &a, "threads", 0, 1, 256, "threads", &threads)) return EXIT_USAGE;
  if (threads != floor(threads)) {
    cli_error(cmd, "--threads: %g is not a whole number in [1, 256]", threads);
    return EXIT_USAGE;
  }
  Batch b = {.in = stdin, .out = stdout};
  const char *jobs = cli_get(&a, "jobs");
  /* rank 0's input that cannot be opened ends the farm from its first next(), so that no
   * other rank is left waiting in it */
  if (jobs && strcmp(jobs, "-") && arm_farm_rank() == 0 && !(b.in = fopen(jobs, "r")))
    snprintf(b.open_error, sizeof b.open_error, "--jobs: cannot open '%s': %s", jobs, strerror(errno));
  ArmFarmJob job = {.ctx = &b, .next = batch_next, .worker_create = batch_worker, .worker_free = batch_worker_free,
                    .work = batch_work, .emit = batch_emit, .threads = (int)threads};
  char why[256];
  const int rc = arm_farm_run(&job, why, sizeof why);
  if (rc) cli_error(cmd, "%s", why);
  if (b.in && b.in != stdin) fclose(b.in);
  free(b.buf);
  return rc ? EXIT_USAGE : EXIT_OK;
}
