/* The C API of include/armsim/ over the model (the renderer's part: render/api.c). A thin
 * layer: each call checks what it is given, as the CLI checks its options, then calls
 * the model's own functions; the documents are the ones the CLI prints. */
#define _GNU_SOURCE /* dladdr: where the library is, to find its data */
#include "api.h"

#include <dlfcn.h>
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis.h"
#include "control.h"
#include "damping.h"
#include "numeric.h"
#include "params_io.h"
#include "report.h"
#include "simulate.h"

_Static_assert(ARMSIM_MAX_PRESSURES >= ARM_MAX_PRESSURES, "the API's room for pressures");
_Static_assert(ARMSIM_MAX_COORDS >= ARM_MAX_COORD_NAMES, "the API's room for coordinates");
_Static_assert(ARMSIM_MAX_COLUMNS >= ARM_TRAJECTORY_MAX_COLS, "the API's room for columns");
_Static_assert(sizeof(((armsim_error *)0)->field) == ARM_FIELD_SZ, "armsim_error is ArmError");
_Static_assert(sizeof(((armsim_error *)0)->message) == ARM_ERR_SZ, "armsim_error is ArmError");

struct armsim_params {
  ArmParams p;
};

#define DEG (180.0 / M_PI)

/* ArmError and armsim_error have one layout (asserted above) */
static ArmError *E(armsim_error *e) { return (ArmError *)e; }

static int fail(armsim_error *e, const char *field, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(armsim_error *e, const char *field, const char *fmt, ...) {
  if (!e) return -1;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(e->message, sizeof e->message, fmt, ap);
  va_end(ap);
  snprintf(e->field, sizeof e->field, "%s", field);
  return -1;
}

static void clear(armsim_error *e) {
  if (e) e->field[0] = e->message[0] = '\0';
}

#define NEED(x, what)                                             \
  do {                                                            \
    if (!(x)) return fail(err, "", "%s: NULL", what);             \
  } while (0)

/* --- common --- */

const char *armsim_version(void) { return ARMSIM_VERSION_STRING; }

static char build_info[512];
static pthread_once_t build_once = PTHREAD_ONCE_INIT;
static void build_info_make(void) {
  char sundials[256];
  arm_sundials_build(sundials, (int)sizeof sundials);
  snprintf(build_info, sizeof build_info, "armsim %s\n%s\nGSL %s\ncJSON %s\n", ARMSIM_VERSION_STRING, sundials,
           arm_gsl_version(), arm_cjson_version());
}
const char *armsim_build_info(void) {
  pthread_once(&build_once, build_info_make);
  return build_info;
}

void armsim_free(void *p) { free(p); }

/* --- parameters --- */

armsim_params *armsim_params_create(const char *preset, armsim_error *err) {
  clear(err);
  armsim_params *ap = malloc(sizeof *ap);
  if (!ap) {
    fail(err, "", "out of memory");
    return NULL;
  }
  if (arm_params_preset(&ap->p, preset ? preset : "consistent", E(err))) {
    free(ap);
    return NULL;
  }
  return ap;
}

armsim_params *armsim_params_copy(const armsim_params *p) {
  if (!p) return NULL;
  armsim_params *c = malloc(sizeof *c);
  if (c) *c = *p;
  return c;
}

void armsim_params_free(armsim_params *p) { free(p); }

/* a call on a copy, kept only when it succeeds: a refusal changes nothing */
#define ON_COPY(p, call)                  \
  do {                                    \
    ArmParams tmp_ = (p)->p;              \
    if ((call) != 0) return -1;           \
    (p)->p = tmp_;                        \
  } while (0)

int armsim_params_apply_json(armsim_params *p, const char *json, armsim_error *err) {
  clear(err);
  NEED(p && json, "params");
  ON_COPY(p, arm_params_apply_json(&tmp_, json, 1, E(err)));
  return 0;
}

int armsim_params_load_file(armsim_params *p, const char *path, armsim_error *err) {
  clear(err);
  NEED(p && path, "params");
  ON_COPY(p, arm_params_load_file(&tmp_, path, E(err)));
  return 0;
}

/* The shipped worlds: $ARMSIM_DATA_DIR/worlds, then beside the library (an install's
 * PREFIX/lib/../share/armsim/worlds; a build tree's build/../data/worlds), then the
 * working directory's data/worlds. */
static int world_path(const char *name, char *out, size_t out_sz) {
  char here[PATH_MAX] = ".";
  Dl_info info;
  if (dladdr((void *)world_path, &info) && info.dli_fname) {
    char buf[PATH_MAX];
    snprintf(buf, sizeof buf, "%s", info.dli_fname);
    if (!realpath(buf, here)) snprintf(here, sizeof here, "%s", buf);
    snprintf(buf, sizeof buf, "%s", here);
    snprintf(here, sizeof here, "%s", dirname(buf));
  }
  const char *env = getenv("ARMSIM_DATA_DIR");
  char dirs[4][PATH_MAX + 32];
  int n = 0;
  if (env && *env) snprintf(dirs[n++], sizeof dirs[0], "%s/worlds", env);
  snprintf(dirs[n++], sizeof dirs[0], "%s/../share/armsim/worlds", here);
  snprintf(dirs[n++], sizeof dirs[0], "%s/../data/worlds", here);
  snprintf(dirs[n++], sizeof dirs[0], "data/worlds");
  for (int i = 0; i < n; i++) {
    snprintf(out, out_sz, "%s/%s.json", dirs[i], name);
    if (access(out, R_OK) == 0) return 0;
  }
  return -1;
}

int armsim_params_load_world(armsim_params *p, const char *world, double *pressures_kpa, int *npressures,
                             armsim_error *err) {
  clear(err);
  NEED(p && world, "world");
  char path[PATH_MAX + 64];
  const size_t len = strlen(world);
  const int is_path = strchr(world, '/') || (len > 5 && !strcmp(world + len - 5, ".json"));
  if (is_path) {
    snprintf(path, sizeof path, "%s", world);
  } else {
    for (const char *c = world; *c; c++)
      if (!(*c == '_' || *c == '-' || (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
            (*c >= '0' && *c <= '9')))
        return fail(err, "world", "world: '%.64s' is neither a file (a path or NAME.json) nor a shipped world's name",
                    world);
    if (len > 64 || world_path(world, path, sizeof path))
      return fail(err, "world", "world: no shipped world '%.64s' (data/worlds/; $ARMSIM_DATA_DIR/worlds)", world);
  }
  ArmWorld w;
  ON_COPY(p, arm_world_load_file(&tmp_, path, &w, E(err)));
  if (pressures_kpa) memcpy(pressures_kpa, w.pressures, sizeof(double) * (size_t)w.npressures);
  if (npressures) *npressures = w.npressures;
  return 0;
}

int armsim_params_set(armsim_params *p, const char *key, const char *value, armsim_error *err) {
  clear(err);
  NEED(p && key && value, "set");
  ON_COPY(p, arm_params_set(&tmp_, key, value, E(err)));
  return 0;
}

/* a setter's result on the copy tmp, kept when it succeeded; its message named as the
 * CLI's option ("--arm: ...") */
static int as_option(armsim_params *p, const ArmParams *tmp, int rc, armsim_error *err) {
  if (rc) {
    arm_error_prefix(E(err), "--");
    return -1;
  }
  p->p = *tmp;
  return 0;
}

int armsim_params_set_arm(armsim_params *p, const char *arm, armsim_error *err) {
  clear(err);
  NEED(p && arm, "arm");
  ArmParams tmp = p->p;
  return as_option(p, &tmp, arm_params_set_name(&tmp, "arm", arm, E(err)), err);
}

int armsim_params_set_sections(armsim_params *p, int sections, armsim_error *err) {
  clear(err);
  NEED(p, "sections");
  ArmParams tmp = p->p;
  return as_option(p, &tmp, arm_params_set_sections(&tmp, sections, E(err)), err);
}

int armsim_params_set_modules(armsim_params *p, int modules, armsim_error *err) {
  clear(err);
  NEED(p, "modules");
  if (modules < 1 || modules > ARM_MAX_SECTION_MODULES)
    return fail(err, "--modules", "--modules: '%d' is outside 1..%d (modules of each section)", modules,
                ARM_MAX_SECTION_MODULES);
  arm_params_set_section_modules(&p->p, modules);
  return 0;
}

int armsim_params_set_gravity(armsim_params *p, int on, armsim_error *err) {
  clear(err);
  NEED(p, "gravity");
  p->p.gravity_vector[0] = p->p.gravity_vector[1] = 0;
  p->p.gravity_vector[2] = on ? 9.81 : 0;
  return 0;
}

int armsim_params_validate(const armsim_params *p, armsim_error *err) {
  clear(err);
  NEED(p, "params");
  ArmParams tmp = p->p; /* resolved on a copy: p stays as it was laid together */
  return arm_params_resolve(&tmp, E(err));
}

char *armsim_params_to_json(const armsim_params *p, armsim_error *err) {
  clear(err);
  if (!p) {
    fail(err, "", "params: NULL");
    return NULL;
  }
  ArmParams tmp = p->p;
  if (arm_params_resolve(&tmp, E(err))) return NULL;
  return arm_params_to_json(&tmp);
}

/* --- the model --- */

armsim_model *armsim_model_create(const armsim_params *p, armsim_error *err) {
  clear(err);
  if (!p) {
    fail(err, "", "params: NULL");
    return NULL;
  }
  armsim_model *am = calloc(1, sizeof *am);
  if (!am || !(am->m = arm_model_create(&p->p, E(err)))) {
    if (am && err && !err->message[0]) fail(err, "", "out of memory");
    if (!am) fail(err, "", "out of memory");
    free(am);
    return NULL;
  }
  ArmModel *m = am->m;
  if (m->contact) { /* the start, as the CLI's commands check it: the straight rest state */
    ArmData *d = arm_data_create(m);
    const int rc = !d || arm_check_clear(m, d, d->q, "the arm's straight rest state", E(err));
    arm_data_free(d);
    if (rc) {
      arm_model_free(m);
      free(am);
      return NULL;
    }
  }
  am->ncol = arm_trajectory_ncols(m);
  const char *ptrs[ARM_TRAJECTORY_MAX_COLS];
  if (!(am->names = malloc(sizeof *am->names * (size_t)am->ncol))) {
    armsim_model_free(am);
    fail(err, "", "out of memory");
    return NULL;
  }
  arm_trajectory_columns(m, am->names, ptrs);
  return am;
}

void armsim_model_free(armsim_model *m) {
  if (!m) return;
  arm_model_free(m->m);
  free(m->names);
  free(m);
}

char *armsim_model_params_json(const armsim_model *m) { return m ? arm_params_to_json(&m->m->par) : NULL; }

int armsim_model_npressures(const armsim_model *m) { return m->m->np; }
int armsim_model_ncoords(const armsim_model *m) { return m->m->view.ncoord; }
int armsim_model_nmodules(const armsim_model *m) { return m->m->n; }
int armsim_model_nsections(const armsim_model *m) { return m->m->nsec; }
int armsim_model_ntip(const armsim_model *m) { return m->m->view.ntip; }

const char *armsim_model_pressure_name(const armsim_model *m, int i) {
  return i >= 0 && i < m->m->np ? m->m->view.pressure[i] : NULL;
}
const char *armsim_model_coordinate_name(const armsim_model *m, int i) {
  return i >= 0 && i < m->m->view.ncoord ? m->m->view.coord[i].name : NULL;
}
const char *armsim_model_rate_name(const armsim_model *m, int i) {
  return i >= 0 && i < m->m->view.ncoord ? m->m->view.coord[i].rate : NULL;
}

void armsim_model_pressure_range(const armsim_model *m, double *p_min_kpa, double *p_max_kpa, double *p_atm_kpa) {
  if (p_min_kpa) *p_min_kpa = m->m->par.p_min;
  if (p_max_kpa) *p_max_kpa = m->m->par.p_max;
  if (p_atm_kpa) *p_atm_kpa = m->m->par.p_atm;
}

int armsim_model_has_contact(const armsim_model *m) { return m->m->contact != 0; }
int armsim_model_ncolumns(const armsim_model *m) { return m->ncol; }
const char *armsim_model_column(const armsim_model *m, int i) {
  return i >= 0 && i < m->ncol ? m->names[i] : NULL;
}

void armsim_model_rest_state(const armsim_model *m, double *q) {
  double qi[ARM_MAX_Q];
  arm_rest_state(m->m, qi);
  arm_q_to_view(m->m, qi, q);
}

static void tip_of(const ArmModel *m, const double *q, double *tip) {
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, sh);
  memcpy(tip, sh[m->nsec - 1].tip, sizeof sh[0].tip);
}

/* the view's coordinates (ncoord finite values, lengths > 0) into q */
static int from_view(const ArmModel *m, const double *view, const char *field, double *q, armsim_error *err) {
  for (int i = 0; i < m->view.ncoord; i++)
    if (!isfinite(view[i]))
      return fail(err, field, "%s: %s = %g is not a finite number", field, m->view.coord[i].name, view[i]);
  if (arm_q_from_view(m, view, m->view.ncoord, field, q, E(err))) return -1;
  return 0;
}

static int check_lengths(const ArmModel *m, const double *q, const char *field, armsim_error *err) {
  for (int k = 0; k < m->n; k++)
    if (!(q[m->qadr[k]] > 0))
      return fail(err, field, "%s: the length of module %d, %g m, must be > 0", field, k + 1, q[m->qadr[k]]);
  return 0;
}

int arm_api_q_from_view(const ArmModel *m, const double *view, const char *field, double *q, armsim_error *err) {
  return from_view(m, view, field, q, err) || check_lengths(m, q, field, err) ? -1 : 0;
}

int armsim_model_tip(const armsim_model *m, const double *q, double tip_m[3], armsim_error *err) {
  clear(err);
  NEED(m && q && tip_m, "tip");
  double qi[ARM_MAX_Q];
  if (from_view(m->m, q, "q", qi, err) || check_lengths(m->m, qi, "q", err)) return -1;
  tip_of(m->m, qi, tip_m);
  return 0;
}

/* --- the data --- */

armsim_data *armsim_data_create(const armsim_model *m, armsim_error *err) {
  clear(err);
  armsim_data *ad = m ? malloc(sizeof *ad) : NULL;
  if (!ad || !(ad->d = arm_data_create(m->m))) {
    free(ad);
    fail(err, "", m ? "out of memory" : "model: NULL");
    return NULL;
  }
  ad->am = m;
  return ad;
}

void armsim_data_free(armsim_data *d) {
  if (!d) return;
  arm_data_free(d->d);
  free(d);
}

void armsim_data_reset(armsim_data *d) {
  const double rtol = d->d->rtol, atol = d->d->atol;
  arm_data_reset(d->d);
  d->d->rtol = rtol, d->d->atol = atol; /* settings, not state */
}

const armsim_model *armsim_data_model(const armsim_data *d) { return d->am; }

static int check_pressures(const ArmModel *m, const double *p, int n, armsim_error *err) {
  if (n != m->np)
    return fail(err, "pressures", "pressures: expects %d values (kPa, %s%s%s), got %d", m->np, m->view.pressure[0],
                m->np == 2 ? "," : ",...,", m->view.pressure[m->np - 1], n);
  return arm_check_pressure_vector(m, p, "", E(err));
}

int arm_api_check_pressures(const ArmModel *m, const double *p, int n, armsim_error *err) {
  return check_pressures(m, p, n, err);
}

int armsim_data_set_pressures(armsim_data *d, const double *p_kpa, int n, armsim_error *err) {
  clear(err);
  NEED(d && p_kpa, "pressures");
  if (check_pressures(d->d->m, p_kpa, n, err)) return -1;
  return arm_data_set_pressure_vector(d->d, p_kpa, n, E(err));
}

void armsim_data_pressures(const armsim_data *d, double *p_kpa) {
  memcpy(p_kpa, d->d->p, sizeof(double) * (size_t)d->d->m->np);
}

void armsim_data_pressures_cmd(const armsim_data *d, double *p_cmd_kpa) {
  memcpy(p_cmd_kpa, d->d->p_cmd, sizeof(double) * (size_t)d->d->m->np);
}

int armsim_data_set_state(armsim_data *d, const double *q, const double *qd, armsim_error *err) {
  clear(err);
  NEED(d, "state");
  const ArmModel *m = d->d->m;
  double qi[ARM_MAX_Q], qdi[ARM_MAX_Q];
  memcpy(qi, d->d->q, sizeof(double) * (size_t)m->nq);
  memcpy(qdi, d->d->qd, sizeof(double) * (size_t)m->nq);
  if (q && (from_view(m, q, "q", qi, err) || check_lengths(m, qi, "q", err) ||
            (m->contact && arm_check_clear(m, d->d, qi, "q", E(err)))))
    return -1;
  if (qd && from_view(m, qd, "qd", qdi, err)) return -1;
  memcpy(d->d->q, qi, sizeof(double) * (size_t)m->nq);
  memcpy(d->d->qd, qdi, sizeof(double) * (size_t)m->nq);
  d->d->failed = 0;
  d->d->error[0] = '\0';
  arm_integrator_restart(d->d);
  return 0;
}

void armsim_data_state(const armsim_data *d, double *q, double *qd) {
  if (q) arm_q_to_view(d->d->m, d->d->q, q);
  if (qd) arm_q_to_view(d->d->m, d->d->qd, qd);
}

double armsim_data_time(const armsim_data *d) { return d->d->t; }

void armsim_data_tip(const armsim_data *d, double tip_m[3]) { tip_of(d->d->m, d->d->q, tip_m); }

int armsim_data_set_tolerances(armsim_data *d, double rtol, double atol, armsim_error *err) {
  clear(err);
  NEED(d, "tolerances");
  /* simulate's --rtol, --atol ranges */
  if (!(rtol >= 1e-14 && rtol <= 1e-1)) return fail(err, "rtol", "rtol: '%g' is not a number in [1e-14, 0.1]", rtol);
  if (!(atol >= 1e-16 && atol <= 1e-1)) return fail(err, "atol", "atol: '%g' is not a number in [1e-16, 0.1]", atol);
  d->d->rtol = rtol;
  d->d->atol = atol;
  arm_integrator_restart(d->d);
  return 0;
}

void armsim_data_row(armsim_data *d, double *row) {
  arm_trajectory_row(d->d->m, d->d, d->d->t, d->d->q, d->d->qd, d->d->p, row);
}

void armsim_data_stats(const armsim_data *d, long *steps, long *rhs_evals, long *jac_evals) {
  ArmSolverStats st;
  arm_integrator_stats(d->d, &st);
  if (steps) *steps = st.steps;
  if (rhs_evals) *rhs_evals = st.rhs_evals;
  if (jac_evals) *jac_evals = st.jac_evals;
}

/* --- dynamics --- */

int armsim_integrate(armsim_data *d, double t_end_s, armsim_error *err) {
  clear(err);
  NEED(d, "data");
  ArmData *ad = d->d;
  if (!isfinite(t_end_s) || t_end_s < ad->t || t_end_s > ad->t + 1e6)
    return fail(err, "t_end", "t_end: '%g' is not a number in [%g, %g] s (the data's time on)", t_end_s, ad->t, ad->t + 1e6);
  if (arm_integrate(ad, t_end_s)) return fail(err, "", "%s", ad->error);
  return 0;
}

int armsim_step(armsim_data *d, double dt_s, armsim_error *err) {
  clear(err);
  NEED(d, "data");
  if (!(dt_s > 0 && dt_s <= 1e6)) return fail(err, "dt", "dt: '%g' is not a number in (0, 1e+06] s", dt_s);
  return armsim_integrate(d, d->d->t + dt_s, err);
}

typedef struct StepJob {
  armsim_data *const *d;
  const double *p;
  int from, to, np;
  double dt;
  armsim_error *errs;
  int failed;
} StepJob;

static void *step_run(void *arg) {
  StepJob *j = arg;
  for (int i = j->from; i < j->to; i++) {
    armsim_error e, *ei = j->errs ? &j->errs[i] : &e;
    clear(ei);
    if (!j->d[i] || !j->d[0] || j->d[i]->am != j->d[0]->am) { /* the rows of pressures are one model's */
      fail(ei, "data", j->d[i] ? "data %d: of another model than data 0's" : "data %d: NULL", i);
      j->failed++;
      continue;
    }
    if ((j->p && armsim_data_set_pressures(j->d[i], j->p + (size_t)i * j->np, j->np, ei)) ||
        armsim_step(j->d[i], j->dt, ei))
      j->failed++;
  }
  return NULL;
}

#define STEP_MAX_THREADS 256

int armsim_step_many(armsim_data *const *d, int n, const double *pressures_kpa, double dt_s, int threads,
                     armsim_error *errs) {
  if (!d || n < 1) return 0;
  if (threads <= 0) {
    const long cores = sysconf(_SC_NPROCESSORS_ONLN);
    threads = cores > 0 ? (int)cores : 1;
  }
  if (threads > n) threads = n;
  if (threads > STEP_MAX_THREADS) threads = STEP_MAX_THREADS;
  const int np = d[0] ? d[0]->d->m->np : 0;
  StepJob jobs[STEP_MAX_THREADS];
  pthread_t tid[STEP_MAX_THREADS];
  int started[STEP_MAX_THREADS] = {0};
  for (int t = 0; t < threads; t++) {
    jobs[t] = (StepJob){d, pressures_kpa, (int)((long)n * t / threads), (int)((long)n * (t + 1) / threads), np,
                        dt_s, errs, 0};
    /* the first run on this thread; the others each on a thread of their own */
    if (t > 0) started[t] = pthread_create(&tid[t], NULL, step_run, &jobs[t]) == 0;
  }
  step_run(&jobs[0]);
  int failed = jobs[0].failed;
  for (int t = 1; t < threads; t++) {
    if (started[t]) pthread_join(tid[t], NULL);
    else step_run(&jobs[t]); /* no thread to be had: here, after the first */
    failed += jobs[t].failed;
  }
  return failed;
}

int armsim_simulate(armsim_data *d, double t_end_s, double dt_s, const char *schedule_csv, double **rows,
                    long *nrows, armsim_error *err) {
  clear(err);
  NEED(d && rows && nrows, "simulate");
  *rows = NULL;
  *nrows = 0;
  ArmData *ad = d->d;
  const ArmModel *m = ad->m;
  /* simulate's --t-end, --dt ranges, from the data's time */
  if (!(t_end_s >= ad->t + 1e-9 && t_end_s <= ad->t + 1e6))
    return fail(err, "t_end", "t_end: '%g' is not a number in [%g, %g] s", t_end_s, ad->t + 1e-9, ad->t + 1e6);
  if (!(dt_s >= 1e-9 && dt_s <= 1e6)) return fail(err, "dt", "dt: '%g' is not a number in [1e-09, 1e+06] s", dt_s);
  ArmSchedule sched = {NULL, 0};
  if (schedule_csv && arm_schedule_parse(schedule_csv, m, &sched, E(err))) {
    if (err && !err->field[0]) snprintf(err->field, sizeof err->field, "schedule"); /* "schedule line L: ..." */
    return -1;
  }
  const long n = arm_simulate_nrows(ad->t, t_end_s, dt_s, E(err));
  if (n < 0) {
    arm_schedule_free(&sched);
    if (err) { /* "--dt: ..." as the CLI names it; here the argument dt */
      memmove(err->message, err->message + 2, strlen(err->message + 2) + 1);
      snprintf(err->field, sizeof err->field, "dt");
    }
    return -1;
  }
  double *out = malloc(sizeof(double) * (size_t)arm_trajectory_ncols(m) * (size_t)n);
  if (!out) {
    arm_schedule_free(&sched);
    return fail(err, "", "out of memory for %ld rows", n);
  }
  const long done = arm_simulate(ad, &sched, t_end_s, dt_s, n, out, NULL, NULL);
  arm_schedule_free(&sched);
  if (done < n) {
    free(out);
    return fail(err, "", "%s", ad->error);
  }
  *rows = out;
  *nrows = n;
  return 0;
}

/* --- statics --- */

/* a data of the model's for one call's scratch */
static ArmData *scratch(const armsim_model *m, armsim_error *err) {
  ArmData *d = arm_data_create(m->m);
  if (!d) fail(err, "", "out of memory");
  return d;
}

int armsim_equilibrium(const armsim_model *m, const double *p_kpa, int np, const double *q_start, double *q,
                       armsim_equilibrium_info *info, armsim_error *err) {
  clear(err);
  NEED(m && p_kpa && q, "equilibrium");
  const ArmModel *am = m->m;
  double start[ARM_MAX_Q], qi[ARM_MAX_Q];
  if (check_pressures(am, p_kpa, np, err)) return -1;
  if (q_start && (from_view(am, q_start, "q_start", start, err) || check_lengths(am, start, "q_start", err)))
    return -1;
  ArmData *d = scratch(m, err);
  if (!d) return -1;
  ArmEquilibrium eq;
  const int rc = arm_equilibrium(am, d, p_kpa, q_start ? start : NULL, qi, &eq, E(err));
  arm_data_free(d);
  if (rc) return -1;
  arm_q_to_view(am, qi, q);
  if (info) *info = (armsim_equilibrium_info){eq.residual, eq.iterations, eq.continuation};
  return 0;
}

char *armsim_equilibrium_json(const armsim_model *m, const double *p_kpa, int np, armsim_error *err) {
  clear(err);
  if (!m || !p_kpa) {
    fail(err, "", "equilibrium: NULL");
    return NULL;
  }
  const ArmModel *am = m->m;
  double qi[ARM_MAX_Q];
  ArmEquilibrium eq;
  if (check_pressures(am, p_kpa, np, err)) return NULL;
  ArmData *d = scratch(m, err);
  if (!d) return NULL;
  const int rc = arm_equilibrium(am, d, p_kpa, NULL, qi, &eq, E(err));
  arm_data_free(d);
  return rc ? NULL : arm_json_equilibrium(am, qi, p_kpa, &eq);
}

/* the pressures as the CLI lists them beside a target out of reach: "p1 = 250.000, ..." */
static void pressure_list(const ArmModel *m, const double *p, char *out, size_t out_sz) {
  size_t k = 0;
  out[0] = '\0';
  for (int i = 0; i < m->np && k < out_sz; i++)
    k += (size_t)snprintf(out + k, out_sz - k, "%s%s = %.3f", i ? ", " : "", m->view.pressure[i], p[i]);
}

/* section = -1: the tip; else a section's shape (target: s, theta cos phi, theta sin phi) */
static char *inverse_reach(const armsim_model *m, int section, const double *target, armsim_error *err) {
  const ArmModel *am = m->m;
  double p[ARM_MAX_PRESSURES], qi[ARM_MAX_Q], got[3];
  for (int i = 0; i < am->np; i++) p[i] = am->par.p_atm; /* the held ones (a section: the others') */
  ArmData *d = scratch(m, err);
  if (!d) return NULL;
  const int rc = arm_inverse_reach(am, d, section, target, p, qi, got, E(err));
  arm_data_free(d);
  if (rc < 0) return NULL;
  if (rc == 1) {
    char names[512];
    pressure_list(am, p, names, sizeof names);
    if (section < 0)
      fail(err, "tip", "tip (%g, %g, %g) m is out of reach within [%g, %g] kPa; nearest: (%.4f, %.4f, %.4f) m at %s kPa",
           target[0], target[1], target[2], am->par.p_min, am->par.p_max, got[0], got[1], got[2], names);
    else
      fail(err, "s", "s = %g m, kappa = %g 1/m, phi = %g deg is out of reach within [%g, %g] kPa; nearest: s = %.4f m, "
           "kappa = %.4f 1/m, phi = %.2f deg at %s kPa", target[0], hypot(target[1], target[2]) / target[0],
           atan2(target[2], target[1]) * DEG, am->par.p_min, am->par.p_max, got[0], hypot(got[1], got[2]) / got[0],
           atan2(got[2], got[1]) * DEG, names);
    return NULL;
  }
  ArmEquilibrium info = {0};
  return arm_json_equilibrium(am, qi, p, &info);
}

char *armsim_inverse_tip_json(const armsim_model *m, const double tip_m[3], armsim_error *err) {
  clear(err);
  if (!m || !tip_m) {
    fail(err, "tip", "tip: NULL");
    return NULL;
  }
  for (int i = 0; i < 3; i++)
    if (!isfinite(tip_m[i]) || fabs(tip_m[i]) > 100) {
      fail(err, "tip", "tip: %g m is not a finite number in [-100, 100] m", tip_m[i]);
      return NULL;
    }
  return inverse_reach(m, -1, tip_m, err);
}

char *armsim_inverse_section_json(const armsim_model *m, int section, double s_m, double kappa_per_m,
                                  double phi_deg, armsim_error *err) {
  clear(err);
  if (!m) {
    fail(err, "", "model: NULL");
    return NULL;
  }
  /* inverse's --s, --kappa, --phi, --section ranges */
  if (!(s_m >= 1e-3 && s_m <= 10)) fail(err, "s", "s: '%g' is not a number in [0.001, 10] m", s_m);
  else if (!(kappa_per_m >= 0 && kappa_per_m <= 1000)) fail(err, "kappa", "kappa: '%g' is not a number in [0, 1000] 1/m", kappa_per_m);
  else if (!(phi_deg >= -360 && phi_deg <= 360)) fail(err, "phi", "phi: '%g' is not a number in [-360, 360] deg", phi_deg);
  else if (section < 1 || section > m->m->nsec) fail(err, "section", "section: '%d' is not a number in [1, %d]", section, m->m->nsec);
  else {
    const double target[3] = {s_m, kappa_per_m * s_m * cos(phi_deg / DEG), kappa_per_m * s_m * sin(phi_deg / DEG)};
    return inverse_reach(m, section - 1, target, err);
  }
  return NULL;
}

char *armsim_inverse_bend_json(const armsim_model *m, double s_m, double theta_deg, armsim_error *err) {
  clear(err);
  if (!m) {
    fail(err, "", "model: NULL");
    return NULL;
  }
  const ArmModel *am = m->m;
  if (am->np != 2) {
    fail(err, "theta", "theta: the bend of an arm of two pressures; this arm has %d (a section's shape, or the tip)",
         am->np);
    return NULL;
  }
  if (!(s_m >= 1e-3 && s_m <= 10)) {
    fail(err, "s", "s: '%g' is not a number in [0.001, 10] m", s_m);
    return NULL;
  }
  if (!(theta_deg >= -720 && theta_deg <= 720)) {
    fail(err, "theta", "theta: '%g' is not a number in [-720, 720] deg", theta_deg);
    return NULL;
  }
  double p1, p2, qi[ARM_MAX_Q];
  ArmShape sh;
  ArmData *d = scratch(m, err);
  if (!d) return NULL;
  const int rc = arm_inverse(am, d, s_m, theta_deg / DEG, &p1, &p2, qi, &sh, E(err));
  arm_data_free(d);
  if (rc < 0) return NULL;
  if (rc == 1) {
    fail(err, "s", "s = %g m, theta = %g deg is out of reach within [%g, %g] kPa; nearest: s = %.4f m, theta = %.2f deg "
         "at %s = %.3f, %s = %.3f kPa", s_m, theta_deg, am->par.p_min, am->par.p_max, sh.s, sh.theta * DEG,
         am->view.pressure[0], p1, am->view.pressure[1], p2);
    return NULL;
  }
  return arm_json_inverse(p1, p2, &sh, 1);
}

char *armsim_modes_json(const armsim_model *m, const double *p_kpa, int np, armsim_error *err) {
  clear(err);
  if (!m || !p_kpa) {
    fail(err, "", "modes: NULL");
    return NULL;
  }
  const ArmModel *am = m->m;
  if (check_pressures(am, p_kpa, np, err)) return NULL;
  ArmMode *modes = malloc(sizeof *modes * 2 * (size_t)am->nq);
  ArmData *d = scratch(m, err);
  double qi[ARM_MAX_Q];
  ArmEquilibrium info;
  char *doc = NULL;
  int n;
  if (!modes) fail(err, "", "out of memory");
  else if (d && !arm_equilibrium(am, d, p_kpa, NULL, qi, &info, E(err)) &&
           (n = arm_modes(am, d, qi, p_kpa, modes, E(err))) >= 0)
    doc = arm_json_modes(am, p_kpa, modes, n);
  arm_data_free(d);
  free(modes);
  return doc;
}

/* --- the world --- */

/* a body {"KEY": [...]}, or the bare list wrapped in one */
static char *wrap_list(const char *key, const char *json) {
  const char *c = json;
  while (*c == ' ' || *c == '\t' || *c == '\n' || *c == '\r') c++;
  if (*c != '[') return NULL;
  const size_t n = strlen(json) + strlen(key) + 8;
  char *body = malloc(n);
  if (body) snprintf(body, n, "{\"%s\": %s}", key, json);
  return body;
}

int armsim_data_set_loads_json(armsim_data *d, const char *json, armsim_error *err) {
  clear(err);
  NEED(d && json, "loads");
  ArmLoad loads[ARM_MAX_LOADS];
  int n = 0;
  char *body = wrap_list("loads", json);
  const int rc = arm_loads_parse_json(body ? body : json, loads, &n, E(err));
  free(body);
  if (rc) return -1;
  return arm_data_set_loads(d->d, loads, n, E(err));
}

int armsim_data_set_obstacles_json(armsim_data *d, const char *json, armsim_error *err) {
  clear(err);
  NEED(d && json, "obstacles");
  ArmObstacle obs[ARM_MAX_OBSTACLES];
  int n = 0;
  char *body = wrap_list("obstacles", json);
  const int rc = arm_obstacles_parse_json(body ? body : json, obs, &n, E(err));
  free(body);
  if (rc) return -1;
  return arm_data_set_obstacles(d->d, obs, n, E(err));
}

char *armsim_data_world_json(const armsim_data *d) {
  const ArmData *ad = d->d;
  const ArmModel *m = ad->m;
  ArmObject objs[ARM_MAX_OBJECTS];
  double pose[7 * ARM_MAX_OBJECTS];
  const int n = arm_object_poses(ad, pose);
  for (int k = 0; k < n; k++) { /* the document's objects where they are now */
    objs[k] = m->par.objects[k];
    memcpy(objs[k].position, pose + 7 * k, sizeof objs[k].position);
    memcpy(objs[k].orientation, pose + 7 * k + 3, sizeof objs[k].orientation);
  }
  return arm_world_state_json(ad->loads, ad->nloads, ad->obstacles, ad->nobstacles, objs, n);
}

int armsim_data_object_poses(const armsim_data *d, double *pose) { return arm_object_poses(d->d, pose); }

void armsim_data_energy(armsim_data *d, double *energy_j, double *dissipated_j) {
  ArmData *ad = d->d;
  if (energy_j) *energy_j = arm_energy(ad->m, ad, ad->q, ad->qd, ad->p);
  if (dissipated_j) *dissipated_j = ad->dissipated;
}

/* --- closed loops (control.h) --- */

void armsim_track_options_default(armsim_track_options *o) {
  memset(o, 0, sizeof *o);
  o->controller = "tip";
  o->control_rate_hz = 100;
  o->seed = 1;
  o->kp = ARM_CONTROL_KP;
  o->ki = ARM_CONTROL_KI;
  o->dt_s = 0.01;
  o->rtol = 1e-4;
  o->atol = 1e-7;
}

int armsim_track_ncolumns(const armsim_model *m) { return m ? arm_track_ncols(m->m) : 0; }

int armsim_track_column(const armsim_model *m, int i, char *buf, int buf_sz) {
  if (!m || !buf || buf_sz < 1 || i < 0 || i >= arm_track_ncols(m->m)) return -1;
  arm_track_column(m->m, i, buf, (size_t)buf_sz);
  return 0;
}

/* the user's law sees the view's coordinates: q turned at each tick, in buffers made once */
typedef struct {
  const ArmModel *m;
  armsim_controller_fn fn;
  void *ctx;
  double view_q[ARMSIM_MAX_COORDS], view_qd[ARMSIM_MAX_COORDS];
} TrackLaw;

static int track_law(void *ctx, double t, const double *q, const double *qd, const double *tip, const double *p,
                     double *p_cmd) {
  TrackLaw *l = ctx;
  arm_q_to_view(l->m, q, l->view_q);
  arm_q_to_view(l->m, qd, l->view_qd);
  return l->fn(l->ctx, t, l->view_q, l->view_qd, tip, p, p_cmd);
}

int armsim_track(armsim_data *d, const char *path_csv, const armsim_track_options *opt, double **rows, long *nrows,
                 armsim_track_result *res, armsim_error *err) {
  clear(err);
  NEED(d && path_csv, "track");
  if (rows) *rows = NULL;
  if (nrows) *nrows = 0;
  armsim_track_options o;
  if (opt) o = *opt;
  else armsim_track_options_default(&o);
  ArmData *ad = d->d;
  const ArmModel *m = ad->m;
  if (!(o.dt_s >= 1e-6 && o.dt_s <= 1e3)) return fail(err, "dt", "dt: %g s is outside [1e-06, 1000]", o.dt_s);
  if (!(o.rtol >= 1e-12 && o.rtol <= 0.1 && o.atol >= 1e-15 && o.atol <= 0.1))
    return fail(err, "rtol", "rtol, atol: %g, %g are outside [1e-12, 0.1], [1e-15, 0.1]", o.rtol, o.atol);
  double *path = NULL;
  int np = 0, nc = 0, shape = 0;
  if (arm_control_path_parse(m, path_csv, &path, &np, &nc, &shape, E(err))) return -1;
  /* a law of one's own replaces the built-in one: the controller names only which
   * targets the errors are measured against, the path's (a shape path's are shapes) */
  const char *kind = o.fn ? (shape ? "shape" : "tip") : o.controller ? o.controller : "tip";
  ArmController *c = arm_controller_from_path(m, kind, path, np, nc, shape, o.control_rate_hz, E(err));
  free(path);
  if (!c) return -1;
  TrackLaw *law = NULL;
  double *out = NULL;
  long n = 0;
  int rc = -1;
  if (arm_controller_set_gains(c, o.kp, o.ki, ARM_CONTROL_LAMBDA, E(err)) ||
      arm_controller_set_sensor(c, o.sensor_noise_m, o.sensor_delay_s, o.seed, E(err)))
    goto done;
  if (o.fn) {
    if (!(law = malloc(sizeof *law))) {
      fail(err, "", "out of memory");
      goto done;
    }
    law->m = m, law->fn = o.fn, law->ctx = o.ctx;
    arm_controller_set_law(c, track_law, law);
  }
  if (rows) {
    n = arm_track_nrows(arm_controller_t_end(c), o.dt_s, E(err));
    if (n < 0) goto done;
    if (!(out = malloc(sizeof(double) * (size_t)n * (size_t)arm_track_ncols(m)))) {
      fail(err, "", "out of memory for %ld rows", n);
      goto done;
    }
  }
  if (!o.from_state && arm_track_start(m, ad, E(err))) goto done;
  const double keep_rtol = ad->rtol, keep_atol = ad->atol;
  ad->rtol = o.rtol;
  ad->atol = o.atol;
  arm_integrator_restart(ad);
  ArmTrackStats st;
  const int failed = arm_track(c, ad, o.dt_s, out, n, &st, E(err));
  arm_integrator_restart(ad); /* the data's own tolerances from its next step */
  ad->rtol = keep_rtol, ad->atol = keep_atol;
  if (failed) goto done;
  if (res) {
    res->rms_error_m = st.rms_error_m, res->max_error_m = st.max_error_m, res->final_error_m = st.final_error_m;
    res->rms_error_settled_m = st.rms_error_settled_m, res->ticks = st.ticks;
  }
  if (rows) {
    *rows = out;
    out = NULL;
    if (nrows) *nrows = n;
  }
  rc = 0;
done:
  free(out);
  free(law);
  arm_controller_free(c);
  return rc;
}
