/* Closed loops (model/control.h, armsim track): a static target reached and held, the
 * shipped circle tracked, the valve supply worse than the ideal, an unreachable target
 * saturating without a failure, a callback law the same as the built-in, the CLI's
 * refusals. Octarm VI at its default 3 x 3 modules: each run is a tenth of a second. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "model/control.h"
#include "model/damping.h"
#include "model/params_io.h"

static ArmModel *octarm(const char *supply) {
  ArmParams p;
  ArmError err = {0};
  if (arm_params_preset(&p, "consistent", &err) || arm_params_set_name(&p, "arm", "octarm", &err)) return NULL;
  if (supply && arm_params_set(&p, "supply", supply, &err)) return NULL;
  return arm_model_create(&p, &err);
}

static double *read_path(const char *file, int *nrows) {
  ArmError err = {0};
  char *text = arm_read_text_file("path", file, 1 << 20, &err);
  double *rows = NULL;
  int nc = 0, shape = 0;
  ArmModel *m = octarm(NULL);
  if (!text || !m || arm_control_path_parse(m, text, &rows, nrows, &nc, &shape, &err)) rows = NULL;
  free(text);
  arm_model_free(m);
  return rows;
}

/* a target held for 10 s: within 1 mm once the bending lag (1.5-3 s) has passed, and
 * held there over the last 2 s; measured 0.2 mm at most there */
static void test_static_target(void) {
  ArmModel *m = octarm(NULL);
  ArmError err = {0};
  const double path[] = {0, 0.02, -0.01, 1.35, 10, 0.02, -0.01, 1.35};
  ArmController *c = arm_controller_create(m, "tip", path, 2, 100, &err);
  CHECK(c);
  ArmData *d = arm_data_create(m);
  const long n = arm_track_nrows(10, 0.1, &err);
  const int nc = arm_track_ncols(m);
  double *rows = malloc(sizeof(double) * (size_t)(n * nc));
  ArmTrackStats st;
  CHECK(arm_track(c, d, 0.1, rows, n, &st, &err) == 0);
  double worst = 0;
  for (long k = 0; k < n; k++)
    if (rows[k * nc] >= 8 - 1e-9)
      worst = fmax(worst, sqrt(pow(rows[k * nc + 4] - 0.02, 2) + pow(rows[k * nc + 5] + 0.01, 2) +
                               pow(rows[k * nc + 6] - 1.35, 2)));
  printf("  static target: miss over the last 2 s at most %.4f mm, final %.4f mm\n", worst * 1e3,
         st.final_error_m * 1e3);
  CHECK(worst < 1e-3);
  CHECK(st.final_error_m < 1e-3);
  free(rows);
  arm_data_free(d);
  arm_controller_free(c);
  arm_model_free(m);
}

static double circle_rms(const char *supply, double delay_s, ArmTrackStats *out) {
  ArmModel *m = octarm(supply);
  ArmError err = {0};
  int nrows = 0;
  double *path = read_path("data/paths/circle.csv", &nrows);
  ArmController *c = path && m ? arm_controller_create(m, "tip", path, nrows, 100, &err) : NULL;
  ArmData *d = m ? arm_data_create(m) : NULL;
  double rms = INFINITY;
  ArmTrackStats st = {0};
  if (c && d && !arm_controller_set_sensor(c, 0, delay_s, 1, &err)) {
    d->rtol = 1e-4, d->atol = 1e-7; /* track's */
    if (arm_track(c, d, 0.1, NULL, 0, &st, &err) == 0) rms = st.rms_error_settled_m;
  }
  if (out) *out = st;
  free(path);
  arm_data_free(d);
  arm_controller_free(c);
  arm_model_free(m);
  return rms;
}

/* The shipped circle (25 mm radius, 10 s a turn) with the ideal supply: the settled RMS
 * docs/control.md states, 2.67 mm (most of it the lead-in's first seconds), within 4
 * mm; with a 50 ms sensor delay it stays bounded (measured 5.1 mm) */
static void test_circle(void) {
  ArmTrackStats st;
  const double rms = circle_rms(NULL, 0, &st);
  const double late = circle_rms(NULL, 0.05, NULL);
  printf("  circle: settled RMS %.3f mm (final %.3f mm), with a 50 ms delay %.3f mm\n", rms * 1e3,
         st.final_error_m * 1e3, late * 1e3);
  CHECK(rms < 4e-3);
  CHECK(st.final_error_m < 0.2e-3); /* measured 0.03 mm; 0.7 mm without the integral */
  CHECK(late < 8e-3);
  CHECK(late > 1.3 * rms); /* the delay costs: 5.1 against 2.7 mm */
}

/* the valve supply's chambers lag their commands: the same loop tracks worse */
static void test_circle_valve(void) {
  const double ideal = circle_rms("ideal", 0, NULL), valve = circle_rms("valve", 0, NULL);
  printf("  circle: settled RMS ideal %.3f mm, valve %.3f mm\n", ideal * 1e3, valve * 1e3);
  CHECK(isfinite(valve));
  CHECK(valve > ideal);
}

/* a target far out of reach for 3 s, then one within: no failure, the commands at the
 * pressure limits and within them while out of reach, and the integral not wound up
 * there (conditional integration), so the reachable target is neared soon after (measured
 * 2.3 mm 6 s on, the bending lag's tail; wound up, 30 mm) */
static void test_unreachable(void) {
  ArmModel *m = octarm(NULL);
  ArmError err = {0};
  const double path[] = {0, 0.3, 0, 1.3, 3, 0.3, 0, 1.3, 3.01, 0.01, 0, 1.33, 9, 0.01, 0, 1.33};
  ArmController *c = arm_controller_create(m, "tip", path, 4, 100, &err);
  CHECK(c);
  ArmData *d = arm_data_create(m);
  ArmTrackStats st;
  const long n = arm_track_nrows(9, 0.1, &err);
  const int nc = arm_track_ncols(m);
  double *rows = malloc(sizeof(double) * (size_t)(n * nc));
  CHECK(arm_track(c, d, 0.1, rows, n, &st, &err) == 0);
  int at_limit = 0;
  const double *r = rows + 29 * nc; /* t = 2.9 s */
  for (int i = 0; i < m->np; i++) {
    CHECK(r[7 + i] >= m->par.p_min && r[7 + i] <= m->par.p_max);
    at_limit += r[7 + i] == m->par.p_min || r[7 + i] == m->par.p_max;
  }
  const double miss = sqrt(pow(r[4] - 0.3, 2) + pow(r[5], 2) + pow(r[6] - 1.3, 2));
  printf("  unreachable: %d of %d commands at a limit, miss %.1f mm; then reachable, final miss %.3f mm\n", at_limit,
         m->np, miss * 1e3, st.final_error_m * 1e3);
  CHECK(at_limit > 0);
  CHECK(miss > 0.2);
  CHECK(st.final_error_m < 10e-3);
  free(rows);
  arm_data_free(d);
  arm_controller_free(c);
  arm_model_free(m);
}

/* a law that holds a constant command gives the trajectory the constant pressures do */
static int hold_law(void *ctx, double t, const double *q, const double *qd, const double *tip, const double *p,
                    double *p_cmd) {
  (void)t, (void)q, (void)qd, (void)tip, (void)p;
  const ArmModel *m = ctx;
  for (int i = 0; i < m->np; i++) p_cmd[i] = i % 3 == 0 ? 250 : 150;
  return 0;
}

static void test_callback(void) {
  ArmModel *m = octarm(NULL);
  ArmError err = {0};
  const double path[] = {0, 0, 0, 1.3, 1, 0, 0, 1.3};
  ArmController *c = arm_controller_create(m, "tip", path, 2, 100, &err);
  CHECK(c);
  arm_controller_set_law(c, hold_law, m);
  ArmData *d = arm_data_create(m), *e = arm_data_create(m);
  CHECK(arm_track(c, d, 0.1, NULL, 0, NULL, &err) == 0);
  double p[ARM_MAX_PRESSURES];
  for (int i = 0; i < m->np; i++) p[i] = i % 3 == 0 ? 250 : 150;
  CHECK(arm_data_set_pressure_vector(e, p, m->np, &err) == 0);
  CHECK(arm_integrate(e, 1) == 0);
  /* the loop re-sets the same command every tick (a restart each): the two differ by
   * the integrator's tolerance, not by the law */
  for (int i = 0; i < m->nq; i++) CHECK_NEAR(d->q[i], e->q[i], 1e-5);
  arm_data_free(d);
  arm_data_free(e);
  arm_controller_free(c);
  arm_model_free(m);
}

/* the same seed, the same noisy run; another seed, another */
static void test_noise_seeded(void) {
  ArmModel *m = octarm(NULL);
  ArmError err = {0};
  const double path[] = {0, 0.01, 0, 1.33, 1, 0.01, 0, 1.33};
  double fin[3];
  for (int k = 0; k < 3; k++) {
    ArmController *c = arm_controller_create(m, "tip", path, 2, 100, &err);
    CHECK(c && arm_controller_set_sensor(c, 1e-3, 0.02, k == 2 ? 7 : 3, &err) == 0);
    ArmData *d = arm_data_create(m);
    ArmTrackStats st;
    CHECK(arm_track(c, d, 0.1, NULL, 0, &st, &err) == 0);
    fin[k] = d->p_cmd[0];
    arm_data_free(d);
    arm_controller_free(c);
  }
  CHECK(fin[0] == fin[1]);
  CHECK(fin[0] != fin[2]);
  arm_model_free(m);
}

static int file_exists(const char *p) { return access(p, F_OK) == 0; }

/* each refusal: one line naming the field, exit 2, no --out (nor its .part) */
static void test_refusals(void) {
  char bad[64], planar[64], out[64];
  snprintf(bad, sizeof bad, "/tmp/armsim_track_bad.%d.csv", (int)getpid());
  snprintf(planar, sizeof planar, "/tmp/armsim_track_y.%d.csv", (int)getpid());
  snprintf(out, sizeof out, "/tmp/armsim_track_out.%d.csv", (int)getpid());
  FILE *f = fopen(bad, "w");
  fputs("t,x,y,z\n0,0,0,1.3\n1,0,zero,1.3\n", f);
  fclose(f);
  f = fopen(planar, "w");
  fputs("t,x,y,z\n0,0.01,0.02,0.4\n1,0.01,0,0.4\n", f);
  fclose(f);
  struct { const char *args, *want; } cases[] = {
      {"track --arm octarm --path %s --out %s", "line 3, column y"},
      {"track --arm octarm --path data/paths/circle.csv --control-rate 0 --out %2$s", "--control-rate"},
      {"track --arm octarm --path data/paths/circle.csv --controller pid --out %2$s", "--controller"},
      {"track --path %3$s --out %2$s", "column y"},
      {"track --arm octarm --path /nonexistent.csv --out %2$s", "--path"},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    char args[512];
    snprintf(args, sizeof args, cases[k].args, bad, out, planar);
    const int rc = harness_run(args);
    char part[80];
    snprintf(part, sizeof part, "%s.part", out);
    const int lines = (int)(strchr(harness_err, '\n') ? 1 : 0) + (strchr(harness_err, '\n') && strchr(harness_err, '\n')[1] ? 1 : 0);
    if (rc != 2 || !strstr(harness_err, cases[k].want) || lines != 1 || file_exists(out) || file_exists(part))
      fprintf(stderr, "  %s: rc %d, stderr %s", args, rc, harness_err);
    CHECK(rc == 2);
    CHECK(strstr(harness_err, cases[k].want));
    CHECK(lines == 1);
    CHECK(!file_exists(out) && !file_exists(part));
  }
  unlink(bad);
  unlink(planar);
}

/* --format json's fields, and --out's columns */
static void test_cli_json(void) {
  char out[64];
  snprintf(out, sizeof out, "/tmp/armsim_track_ok.%d.csv", (int)getpid());
  char args[256];
  snprintf(args, sizeof args, "track --arm octarm --path data/paths/circle.csv --format json --dt 0.5 --out %s", out);
  CHECK(harness_run(args) == 0);
  CHECK(strstr(harness_out, "\"rms_error_m\"") && strstr(harness_out, "\"max_error_m\"") &&
        strstr(harness_out, "\"final_error_m\"") && strstr(harness_out, "\"rms_error_settled_m\""));
  static char text[1 << 16];
  harness_slurp(out, text, sizeof text);
  CHECK(!strncmp(text, "t,target_x,target_y,target_z,tip_x,tip_y,tip_z,cmd_p_1_1,", 57));
  int lines = 0;
  for (const char *s = text; *s; s++) lines += *s == '\n';
  CHECK(lines == 1 + 25); /* 0, 0.5, .., 12 s */
  unlink(out);
}

const TestCase control_tests[] = {
    {"control: a reachable static target is reached within 1 mm and held", test_static_target},
    {"control: the shipped circle tracked within the stated RMS", test_circle},
    {"control: the valve supply tracks worse than the ideal", test_circle_valve},
    {"control: an unreachable target saturates without a failure", test_unreachable},
    {"control: a callback law replaces the built-in one", test_callback},
    {"control: the sensor noise repeats with its seed", test_noise_seeded},
    {"control: track refuses bad paths and options, writing nothing", test_refusals},
    {"control: track --format json and --out", test_cli_json},
    {NULL, NULL},
};
