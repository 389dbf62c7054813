/* Closed loops (model/control.h, armsim track): a static target reached and held, the
 * shipped circle tracked, the valve supply worse than the ideal, an unreachable target
 * saturating without a failure, a callback law the same as the built-in, the CLI's
 * refusals. Octarm VI at its default 3 x 3 modules: each run is a tenth of a second. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "armsim/armsim.h"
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
  if (c && d && !arm_controller_set_sensor(c, 0, delay_s, 1, &err) && !arm_track_start(m, d, &err)) {
    d->rtol = 1e-4, d->atol = 1e-7; /* track's, from rest at p_atm as track starts */
    if (arm_track(c, d, 0.1, NULL, 0, &st, &err) == 0) rms = st.rms_error_settled_m;
  }
  if (out) *out = st;
  free(path);
  arm_data_free(d);
  arm_controller_free(c);
  arm_model_free(m);
  return rms;
}

/* The shipped circle (25 mm radius, 10 s a turn) with the ideal supply from rest at
 * p_atm: the settled RMS the README and docs/control.md state, 0.715 mm (to 0.01 mm: ten
 * times its move from track's rtol 1e-4 to 1e-6); with a 50 ms sensor delay it stays
 * bounded (measured 1.27 mm) */
static void test_circle(void) {
  ArmTrackStats st;
  const double rms = circle_rms(NULL, 0, &st);
  const double late = circle_rms(NULL, 0.05, NULL);
  printf("  circle: settled RMS %.3f mm (final %.3f mm), with a 50 ms delay %.3f mm\n", rms * 1e3,
         st.final_error_m * 1e3, late * 1e3);
  CHECK_NEAR(rms, 0.715e-3, 0.01e-3);
  CHECK(st.max_error_m < 4e-3);     /* measured 3.1 mm, on the lead-in's turn onto the circle */
  CHECK(st.final_error_m < 0.2e-3); /* measured 0.04 mm */
  CHECK(late < 2e-3);
  CHECK(late > 1.3 * rms); /* the delay costs: 1.27 against 0.71 mm */
}

/* the valve supply's chambers lag their commands: the same loop tracks worse */
static void test_circle_valve(void) {
  const double ideal = circle_rms("ideal", 0, NULL), valve = circle_rms("valve", 0, NULL);
  printf("  circle: settled RMS ideal %.3f mm, valve %.3f mm\n", ideal * 1e3, valve * 1e3);
  CHECK_NEAR(valve, 0.785e-3, 0.01e-3); /* the README's figure */
  CHECK(valve > 1.05 * ideal);           /* 0.785 against 0.715 mm */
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
  int at_limit = 9;
  for (int k = 20; k <= 29; k++) { /* t = 2 to 2.9 s: saturated, and held there */
    const double *rk = rows + k * nc;
    int here = 0;
    for (int i = 0; i < m->np; i++) {
      CHECK(rk[7 + i] >= m->par.p_min && rk[7 + i] <= m->par.p_max);
      here += rk[7 + i] == m->par.p_min || rk[7 + i] == m->par.p_max;
    }
    at_limit = here < at_limit ? here : at_limit;
  }
  const double *r = rows + 29 * nc; /* t = 2.9 s */
  const double miss = sqrt(pow(r[4] - 0.3, 2) + pow(r[5], 2) + pow(r[6] - 1.3, 2));
  printf("  unreachable: %d of %d commands at a limit, miss %.1f mm; then reachable, final miss %.3f mm\n", at_limit,
         m->np, miss * 1e3, st.final_error_m * 1e3);
  CHECK(at_limit >= 5); /* measured 5 of 9 over the whole second */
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

static ArmModel *planar(void) {
  ArmParams p;
  ArmError err = {0};
  if (arm_params_preset(&p, "consistent", &err)) return NULL;
  return arm_model_create(&p, &err);
}

/* The shape loop's run to a static shape: the shape path text built from the steady
 * state of p_target (so reachable), parsed as `armsim track --path` does, held to
 * t_end; each tick's shapes after t_hold are compared with the target's, the worst
 * returned: ds (m), dtheta (rad: the planar arm's bend, or a spatial section's bend
 * vector theta (cos phi, sin phi), whose difference has no singularity at theta = 0) */
static int shape_run(ArmModel *m, const double *p_target, double t_end, double t_hold, double *ds, double *dtheta) {
  ArmError err = {0};
  ArmData *d = arm_data_create(m);
  double q[ARM_MAX_Q];
  ArmEquilibrium info;
  if (!d || arm_equilibrium(m, d, p_target, NULL, q, &info, &err)) {
    arm_data_free(d);
    return -1;
  }
  ArmSectionShape want[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, want);
  char text[2048], row[1024];
  size_t n = 0;
  const int planar_arm = m->dim == 3 && m->nsec == 1;
  n += (size_t)snprintf(text + n, sizeof text - n, "# a static shape\nt");
  for (int j = 0; j < m->nsec; j++)
    n += planar_arm ? (size_t)snprintf(text + n, sizeof text - n, ",s,theta_deg")
                    : (size_t)snprintf(text + n, sizeof text - n, ",s_%d,kappa_%d,phi_deg_%d", j + 1, j + 1, j + 1);
  size_t r = 0;
  for (int j = 0; j < m->nsec; j++)
    r += planar_arm ? (size_t)snprintf(row + r, sizeof row - r, ",%.17g,%.17g", want[0].s, want[0].bend * 180 / M_PI)
                    : (size_t)snprintf(row + r, sizeof row - r, ",%.17g,%.17g,%.17g", want[j].s, want[j].kappa,
                                       want[j].phi * 180 / M_PI);
  n += (size_t)snprintf(text + n, sizeof text - n, "\n0%s\n%g%s\n", row, t_end, row);
  double *path = NULL;
  int nrows = 0, ncols = 0, shape = 0;
  ArmController *c = NULL;
  if (arm_control_path_parse(m, text, &path, &nrows, &ncols, &shape, &err) || !shape ||
      !(c = arm_controller_from_path(m, "shape", path, nrows, ncols, shape, 100, &err))) {
    fprintf(stderr, "  shape path: %s\n%s", err.message, text);
    free(path);
    arm_data_free(d);
    return -1;
  }
  free(path);
  arm_data_free(d); /* the steady state's scratch: the run starts on a fresh state */
  if (!(d = arm_data_create(m))) {
    arm_controller_free(c);
    return -1;
  }
  d->rtol = 1e-4, d->atol = 1e-7; /* track's */
  double p_cmd[ARM_MAX_PRESSURES];
  *ds = *dtheta = 0;
  int rc = 0;
  for (int k = 0; k <= (int)lround(t_end * 100) && !rc; k++) { /* the runner's loop: integrate, tick, set */
    const double t = k * 0.01;
    rc = arm_integrate(d, t) || arm_controller_tick(c, d, t, p_cmd, NULL, &err) ||
         arm_data_set_pressure_vector(d, p_cmd, m->np, &err);
    if (rc || t < t_hold - 1e-9) continue;
    ArmSectionShape got[ARM_MAX_SECTIONS];
    arm_section_shapes(m, d->q, got);
    for (int j = 0; j < m->nsec; j++) {
      *ds = fmax(*ds, fabs(got[j].s - want[j].s));
      if (planar_arm) {
        *dtheta = fmax(*dtheta, fabs(got[j].bend - want[j].bend));
      } else {
        const double bx = got[j].theta * cos(got[j].phi) - want[j].theta * cos(want[j].phi);
        const double by = got[j].theta * sin(got[j].phi) - want[j].theta * sin(want[j].phi);
        *dtheta = fmax(*dtheta, sqrt(bx * bx + by * by));
      }
    }
  }
  arm_controller_free(c);
  arm_data_free(d);
  return rc ? -1 : 0;
}

/* the planar arm's shape path t,s,theta_deg to the steady state of 250, 150 kPa (s 0.445
 * m, theta 15 deg), held 10 s: within 1 mm and 0.1 deg from 5 s on, to the end. The
 * bend's error decays with the integral's time constant, about 1.2 s ((1 + kp) / ki:
 * the start's transient wound it up); measured 0.15 deg at 3 s, 0.025 deg at 5 s,
 * 0.0006 deg at 10 s */
static void test_shape_planar(void) {
  ArmModel *m = planar();
  CHECK(m);
  const double p[] = {250, 150};
  double ds = 0, dth = 0;
  const int rc = shape_run(m, p, 10, 5, &ds, &dth);
  printf("  shape, planar: from 5 s to 10 s, s within %.4f mm, theta within %.4f deg\n", ds * 1e3, dth * 180 / M_PI);
  arm_model_free(m);
  CHECK(rc == 0);
  CHECK(ds < 1e-3);
  CHECK(dth < 0.1 * M_PI / 180);
}

/* Octarm VI's shape path t,s_1,kappa_1,phi_deg_1,... to the steady state of pressures
 * bending each section another way (theta 3, 9, 23 deg), held 14 s: every section
 * within 1 mm in s and 0.1 deg in its bend vector from 10 s on (the bending lag's and
 * the integral's tails first; measured 0.18 mm, 0.18 deg at 6 s, 0.08 mm, 0.07 deg at 8
 * s) */
static void test_shape_octarm(void) {
  ArmModel *m = octarm(NULL);
  CHECK(m);
  const double p[] = {250, 150, 150, 101.325, 200, 101.325, 101.325, 101.325, 180};
  double ds = 0, dth = 0;
  const int rc = shape_run(m, p, 14, 10, &ds, &dth);
  printf("  shape, octarm: from 10 s to 14 s, s within %.4f mm, bend within %.4f deg\n", ds * 1e3,
         dth * 180 / M_PI);
  arm_model_free(m);
  CHECK(rc == 0);
  CHECK(ds < 1e-3);
  CHECK(dth < 0.1 * M_PI / 180);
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
  CHECK(!strncmp(text, "t,target_x,target_y,target_z,tip_x,tip_y,tip_z,p_cmd_1_1,", 57));
  int lines = 0;
  for (const char *s = text; *s; s++) lines += *s == '\n';
  CHECK(lines == 1 + 25); /* 0, 0.5, .., 12 s */
  unlink(out);
}

/* The public API's callback: armsim_track with a C law holding every command at 200 kPa
 * from rest at p_atm: every row after the first tick commands 200 kPa, the tip settles
 * where `armsim equilibrium` at 200 kPa puts it, and
 * a law that returns nonzero stops the run with an error */
static int hold200(void *ctx, double t, const double *q, const double *qd, const double *tip, const double *p,
                   double *p_cmd) {
  (void)t, (void)q, (void)qd, (void)tip, (void)p;
  int *calls = ctx;
  for (int i = 0; i < 2; i++) p_cmd[i] = 200; /* kPa */
  return ++*calls > 100000;
}
static int stop_at_3(void *ctx, double t, const double *q, const double *qd, const double *tip, const double *p,
                     double *p_cmd) {
  (void)ctx, (void)q, (void)qd, (void)tip, (void)p, (void)p_cmd;
  return t > 0.03;
}
static void test_api_callback(void) {
  armsim_error e;
  armsim_params *par = armsim_params_create("consistent", &e);
  armsim_model *m = armsim_model_create(par, &e);
  armsim_params_free(par);
  CHECK(m);
  armsim_data *d = armsim_data_create(m, &e);
  CHECK(armsim_data_set_tolerances(d, 1e-7, 1e-10, &e) == 0);
  armsim_track_options o;
  armsim_track_options_default(&o);
  int calls = 0;
  o.fn = hold200, o.ctx = &calls;
  double *rows = NULL;
  long n = 0;
  armsim_track_result res;
  const char *path = "t,x,y,z\n0,0,0,0.4\n3,0,0,0.4\n";
  CHECK(armsim_track(d, path, &o, &rows, &n, &res, &e) == 0);
  CHECK(calls == 301 && res.ticks == 301 && n == 301); /* 100 Hz over 3 s, both ends */
  const int nc = armsim_track_ncolumns(m);
  CHECK(rows[7] == 101.325 && rows[nc + 7] == 200 && rows[(n - 1) * nc + 8] == 200); /* p1_cmd, p2_cmd */
  const double p200[2] = {200, 200};
  char *eq = armsim_equilibrium_json(m, p200, 2, &e);
  CHECK(eq);
  const char *z = strstr(eq, "\"tip\"");
  double tx = 0, tz = 0;
  CHECK(z && sscanf(z, "\"tip\": [%lf, %lf]", &tx, &tz) == 2);
  armsim_free(eq);
  CHECK_NEAR(rows[(n - 1) * nc + 6], tz, 1e-5); /* m: the last of the settling at 3 s */
  CHECK(armsim_track(d, path, (o.fn = stop_at_3, &o), NULL, NULL, NULL, &e) == -1 && strlen(e.message) > 0);
  armsim_free(rows);
  armsim_data_free(d);
  armsim_model_free(m);
}

const TestCase control_tests[] = {
    {"control: the C API's callback law (armsim_track)", test_api_callback},
    {"control: a reachable static target is reached within 1 mm and held", test_static_target},
    {"control: the shipped circle tracked within the stated RMS", test_circle},
    {"control: the valve supply tracks worse than the ideal", test_circle_valve},
    {"control: an unreachable target saturates without a failure", test_unreachable},
    {"control: the shape loop reaches a planar shape path's static shape and holds it", test_shape_planar},
    {"control: the shape loop reaches Octarm's shape path, each section's s, kappa, phi", test_shape_octarm},
    {"control: a callback law replaces the built-in one", test_callback},
    {"control: the sensor noise repeats with its seed", test_noise_seeded},
    {"control: track refuses bad paths and options, writing nothing", test_refusals},
    {"control: track --format json and --out", test_cli_json},
    {NULL, NULL},
};
