/* armsim params | simulate | equilibrium */
#include "cli.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "model/params_io.h"
#include "model/report.h"
#include "model/simulate.h"

int cmd_params(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  int r = cli_parse(cmd, argc, argv, &a);
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  const char *fmt = cli_get(&a, "format");
  if (fmt && strcmp(fmt, "json") != 0) {
    cli_error(cmd, "--format: '%s' is not one of json", fmt);
    return EXIT_USAGE;
  }
  if (cli_has(&a, "keys")) {
    static char table[8192];
    arm_params_describe(table, sizeof table, 1);
    fputs(table, stdout);
    return EXIT_OK;
  }
  ArmModel *m = cli_model(cmd, &a);
  if (!m) return EXIT_USAGE;
  char *doc = arm_params_to_json(&m->par);
  puts(doc);
  free(doc);
  arm_model_free(m);
  return EXIT_OK;
}

/* The table (CSV or JSON) written by a second thread while the integration runs: each row as soon
 * as it is complete, so that formatting and writing (a few microseconds a row) run
 * beside the simulation on a second core instead of after it */
typedef struct RowWriter {
  pthread_t thread;
  int json;         /* rows as the JSON table's "[...]", comma-separated */
  pthread_mutex_t lock;
  pthread_cond_t more;
  FILE *f;
  const ArmModel *m;
  const double *rows;
  int ncol;
  long done, total; /* rows complete, rows in all */
  int stop;         /* the run failed: write no more */
} RowWriter;

static void *row_writer(void *arg) {
  RowWriter *w = arg;
  long written = 0;
  for (;;) {
    pthread_mutex_lock(&w->lock);
    while (written == w->done && !w->stop) pthread_cond_wait(&w->more, &w->lock);
    const long upto = w->done;
    const int stop = w->stop;
    pthread_mutex_unlock(&w->lock);
    if (stop) break;
    for (; written < upto; written++) {
      const double *row = w->rows + (size_t)written * w->ncol;
      if (!w->json) {
        arm_trajectory_write_row(w->f, w->m, row);
        continue;
      }
      static char buf[32 * ARM_TRAJECTORY_MAX_COLS + 4]; /* the one writer's */
      if (written) fputc(',', w->f);
      fwrite(buf, 1, arm_json_table_row(buf, row, w->ncol), w->f);
    }
    if (written == w->total) break;
  }
  return NULL;
}

static void row_writer_post(RowWriter *w, long done, int stop) {
  pthread_mutex_lock(&w->lock);
  w->done = done;
  w->stop = stop;
  pthread_cond_signal(&w->more);
  pthread_mutex_unlock(&w->lock);
}

/* every touching point of the arm at d's time, a CSV row each (--contacts), through a
 * buffer that grows as the points do (*c of *cap; one pass unless it must grow) */
static int write_contacts(FILE *f, const ArmModel *m, ArmData *d, ArmContact **buf, int *cap) {
  int n = arm_contacts(m, d, d->q, d->qd, *buf, *cap);
  if (n > *cap) {
    ArmContact *grown = realloc(*buf, sizeof *grown * (size_t)n);
    if (!grown) return -1;
    *buf = grown, *cap = n;
    arm_contacts(m, d, d->q, d->qd, *buf, *cap);
  }
  const ArmContact *c = *buf;
  for (int i = 0; i < n; i++) {
    /* 1-based; 0: none (an object on an obstacle has no module, the arm on an object
     * no obstacle); the object's column only for an arm with objects */
    const double v[19] = {d->t, c[i].module + 1, c[i].obstacle + 1, c[i].f, c[i].x[0], c[i].x[1], c[i].x[2],
                          c[i].v[0], c[i].v[1], c[i].v[2], c[i].normal[0], c[i].normal[1], c[i].normal[2],
                          c[i].depth, c[i].fn, c[i].ft[0], c[i].ft[1], c[i].ft[2], c[i].object + 1};
    arm_csv_write_values(f, v, m->nobj ? 19 : 18);
  }
  return 0;
}

/* after each row: its contacts (--contacts), and the writer told in batches (a wake-up
 * costs more than a row) */
typedef struct RowHook {
  RowWriter *w;
  int writer;
  FILE *cf;
  ArmContact **cbuf;
  int *ccap;
} RowHook;

static int row_done(ArmData *d, long k, void *ctx) {
  RowHook *h = ctx;
  if (h->cf && write_contacts(h->cf, d->m, d, h->cbuf, h->ccap)) {
    snprintf(d->error, sizeof d->error, "--contacts: out of memory");
    return 1;
  }
  if (h->writer && ((k + 1) % 64 == 0 || k + 1 == h->w->total)) row_writer_post(h->w, k + 1, 0);
  return 0;
}

int cmd_simulate(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  int r = cli_parse(cmd, argc, argv, &a), rc = EXIT_USAGE;
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  ArmModel *m = NULL;
  ArmData *d = NULL;
  ArmSchedule sched = {NULL, 0};
  double *rows = NULL;
  CliOutput out = {0}, cout = {0};
  ArmError err = {0};
  FILE *cf = NULL;
  ArmContact *cbuf = NULL;
  int ccap = 0;

  const char *fmt = cli_get(&a, "format");
  if (fmt && strcmp(fmt, "csv") && strcmp(fmt, "json")) {
    cli_error(cmd, "--format: '%s' is not one of csv, json", fmt);
    goto done;
  }
  int json = fmt && !strcmp(fmt, "json");
  const char *contacts = cli_get(&a, "contacts");
  if (contacts && !strcmp(contacts, "-")) {
    cli_error(cmd, "--contacts: a file, not standard output (the table goes there)");
    goto done;
  }
  const char *nw = cli_get(&a, "newton");
  if (nw && strcmp(nw, "auto") && strcmp(nw, "chain") && strcmp(nw, "dense")) {
    cli_error(cmd, "--newton: '%s' is not one of auto, chain, dense", nw);
    goto done;
  }
  if (!(m = cli_model(cmd, &a))) goto done;
  const ArmParams *p = &m->par;
  double t_end, dt, rtol, atol, p0[ARM_MAX_PRESSURES];
  for (int i = 0; i < m->np; i++) p0[i] = p->p_atm;
  if (cli_number(cmd, &a, "t-end", 2.0, 1e-9, 1e6, "s", &t_end) ||
      cli_number(cmd, &a, "dt", 0.01, 1e-9, 1e6, "s", &dt) ||
      cli_number(cmd, &a, "rtol", 1e-6, 1e-14, 1e-1, "", &rtol) ||
      cli_number(cmd, &a, "atol", 1e-9, 1e-16, 1e-1, "", &atol))
    goto done;
  if (cli_has(&a, "schedule")) {
    /* the pressures before the first row: p_atm unless given (or the world's) */
    if (cli_world_pressures(cmd, &a, m, p0) < 0) goto done;
    if (cli_has(&a, "pressures") && cli_pressure_vector(cmd, &a, m, p0)) goto done;
    if ((cli_has(&a, "p1") || cli_has(&a, "p2")) &&
        (cli_number(cmd, &a, "p1", p->p_atm, p->p_min, p->p_max, "kPa", &p0[0]) ||
         cli_number(cmd, &a, "p2", p->p_atm, p->p_min, p->p_max, "kPa", &p0[1])))
      goto done;
    if (arm_schedule_load(cli_get(&a, "schedule"), m, &sched, &err)) {
      cli_error(cmd, "%s", err.message);
      goto done;
    }
  } else if (cli_pressure_vector(cmd, &a, m, p0)) {
    goto done;
  }
  const long nrows = arm_simulate_nrows(0, t_end, dt, &err);
  if (nrows < 0) {
    cli_error(cmd, "%s", err.message);
    goto done;
  }
  d = arm_data_create(m);
  d->rtol = rtol;
  d->atol = atol;
  d->newton = !nw || !strcmp(nw, "auto") ? ARM_NEWTON_AUTO : !strcmp(nw, "chain") ? ARM_NEWTON_CHAIN : ARM_NEWTON_DENSE;
  /* --q0, --qd0 name the view's coordinates (s1..sN, theta1..thetaN; s_J_I, bx_J_I, by_J_I) */
  static const char *const initial[2] = {"q0", "qd0"};
  for (int i = 0; i < 2; i++) {
    double v[ARM_MAX_COORD_NAMES];
    char field[8];
    snprintf(field, sizeof field, "--%s", initial[i]);
    if (cli_has(&a, initial[i]) && (cli_list(cmd, &a, initial[i], m->view.ncoord, v) ||
                                    arm_q_from_view(m, v, m->view.ncoord, field, i ? d->qd : d->q, &err))) {
      if (err.message[0]) cli_error(cmd, "%s", err.message);
      goto done;
    }
  }
  for (int k = 0; k < m->n; k++) {
    const double s = d->q[m->qadr[k]];
    if (!(s > 0)) {
      cli_error(cmd, "--q0: the length of module %d, %g m, must be > 0", k + 1, s);
      goto done;
    }
  }
  if (cli_has(&a, "q0") && arm_check_clear(m, d, d->q, "--q0", &err)) {
    cli_error(cmd, "%s", err.message);
    goto done;
  }
  arm_data_set_pressure_vector(d, p0, m->np, &err);
  if (contacts && m->contact) {
    cf = cli_output_begin(&cout, contacts);
    fputs(m->nobj ? "t,module,obstacle,f,x,y,z,vx,vy,vz,nx,ny,nz,depth,fn,ftx,fty,ftz,object\n"
                  : "t,module,obstacle,f,x,y,z,vx,vy,vz,nx,ny,nz,depth,fn,ftx,fty,ftz\n", cf);
  } else if (contacts) {
    cli_error(cmd, "--contacts: the arm has no obstacles or objects (the parameter document's obstacles, objects)");
    goto done;
  }

  static char names[ARM_TRAJECTORY_MAX_COLS][24];
  const char *cols[ARM_TRAJECTORY_MAX_COLS];
  const int ncol = arm_trajectory_columns(m, names, cols);
  rows = malloc(sizeof(double) * (size_t)ncol * (size_t)nrows);
  if (!rows) {
    cli_error(cmd, "out of memory for %ld rows", nrows);
    goto done;
  }
  FILE *f = cli_output_begin(&out, cli_get(&a, "out"));
  RowWriter w = {.f = f, .m = m, .rows = rows, .ncol = ncol, .total = nrows, .json = json};
  if (json) {
    char *open = arm_json_table_open(cols, ncol);
    if (open) fputs(open, f);
    free(open);
  } else {
    arm_trajectory_write_header(f, m);
  }
  pthread_mutex_init(&w.lock, NULL);
  pthread_cond_init(&w.more, NULL);
  const int writer = pthread_create(&w.thread, NULL, row_writer, &w) == 0;
  RowHook hook = {&w, writer, cf, &cbuf, &ccap};
  const long k = arm_simulate(d, &sched, t_end, dt, nrows, rows, row_done, &hook);
  const int failed = k < nrows;
  if (writer) {
    if (failed) row_writer_post(&w, w.done, 1);
    pthread_join(w.thread, NULL);
  } else if (!failed) { /* no thread: the rows now, on this one */
    w.done = nrows;
    row_writer(&w);
  }
  pthread_mutex_destroy(&w.lock);
  pthread_cond_destroy(&w.more);
  if (failed) {
    cli_output_abort(&out);
    if (cf) cli_output_abort(&cout);
    cli_error(cmd, "%s", d->error);
    rc = EXIT_SOLVER;
    goto done;
  }
  if (json) fputs("]}\n", f);
  if (cf) rc = cli_output_commit_pair(cmd, &out, "--out", &cout, "--contacts") ? EXIT_USAGE : EXIT_OK;
  else rc = cli_output_commit(cmd, &out) ? EXIT_USAGE : EXIT_OK;
  cf = NULL;
done:
  if (cf) cli_output_abort(&cout);
  free(cbuf);
  free(rows);
  arm_schedule_free(&sched);
  arm_data_free(d);
  arm_model_free(m);
  return rc;
}

int cmd_equilibrium(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  int r = cli_parse(cmd, argc, argv, &a), rc = EXIT_USAGE;
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  const char *fmt = cli_get(&a, "format");
  if (fmt && strcmp(fmt, "csv") && strcmp(fmt, "json")) {
    cli_error(cmd, "--format: '%s' is not one of json, csv", fmt);
    return EXIT_USAGE;
  }
  ArmModel *m = cli_model(cmd, &a);
  if (!m) return EXIT_USAGE;
  ArmData *d = NULL;
  double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q];
  ArmError err = {0};
  ArmEquilibrium info;
  if (cli_pressure_vector(cmd, &a, m, p)) goto done;
  d = arm_data_create(m);
  if (arm_equilibrium(m, d, p, NULL, q, &info, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  CliOutput out;
  FILE *f = cli_output_begin(&out, cli_get(&a, "out"));
  if (fmt && !strcmp(fmt, "csv")) {
    /* the pressures, the readouts, the residual, the coordinates: one row */
    const ArmView *v = &m->view;
    double read[ARM_MAX_READOUTS], user[ARM_MAX_COORD_NAMES];
    arm_readouts(m, q, read);
    arm_q_to_view(m, q, user);
    for (int i = 0; i < m->np; i++) fprintf(f, "%s,", v->pressure[i]);
    for (int k = 0; k < v->nread; k++) fprintf(f, "%s,", v->read[k].name);
    fprintf(f, "residual");
    for (int u = 0; u < v->ncoord; u++) fprintf(f, ",%s", v->coord[u].name);
    fputc('\n', f);
    for (int i = 0; i < m->np; i++) fprintf(f, "%.12g,", p[i]);
    for (int k = 0; k < v->nread; k++) fprintf(f, "%.12g,", read[k]);
    fprintf(f, "%.3g", info.residual);
    for (int u = 0; u < v->ncoord; u++) fprintf(f, ",%.12g", user[u]);
    fputc('\n', f);
  } else {
    char *doc = arm_json_equilibrium(m, q, p, &info);
    fprintf(f, "%s\n", doc);
    free(doc);
  }
  rc = cli_output_commit(cmd, &out) ? EXIT_USAGE : EXIT_OK;
done:
  arm_data_free(d);
  arm_model_free(m);
  return rc;
}
