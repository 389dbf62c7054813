/* The C API (include/armsim/), as a user's program sees it (the PNG decoder aside, to
 * hold a frame against `armsim render`'s). Stepping
 * continues CVODE's integration (steps of 10 ms end where one call to t_end ends),
 * step_many on threads equals each data stepped alone, data on one model in two
 * threads do not disturb each other, a steady state balances, the documents are the
 * CLI's, and every refusal names its field and changes nothing. */
#include <armsim/armsim.h>

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "render/png.h"

static armsim_model *make(const char *arm, int modules) {
  armsim_error e;
  armsim_params *p = armsim_params_create("consistent", &e);
  if (!p) return NULL;
  if ((arm && armsim_params_set_arm(p, arm, &e)) || (modules && armsim_params_set_modules(p, modules, &e))) {
    armsim_params_free(p);
    return NULL;
  }
  armsim_model *m = armsim_model_create(p, &e);
  armsim_params_free(p);
  return m;
}

static const double P_PLANAR[2] = {250, 150};  /* kPa */
static const double P_OCTARM[9] = {250, 150, 150, 150, 250, 150, 150, 150, 250};

/* CVODE steps on past each t (no stop time) and answers with its interpolant: after a
 * first call (whose first step CVODE sizes from its span), nine calls of 0.1 s take
 * the steps one call to 1 s takes, so both end bit for bit alike */
static void test_api_steps_continue(void) {
  armsim_error e;
  armsim_model *m = make(NULL, 0);
  CHECK(m);
  armsim_data *a = armsim_data_create(m, &e), *b = armsim_data_create(m, &e);
  CHECK(a && b);
  CHECK(armsim_data_set_pressures(a, P_PLANAR, 2, &e) == 0);
  CHECK(armsim_data_set_pressures(b, P_PLANAR, 2, &e) == 0);
  CHECK(armsim_step(a, 0.1, &e) == 0 && armsim_step(b, 0.1, &e) == 0);
  for (int k = 1; k < 10; k++) CHECK(armsim_step(a, 0.1, &e) == 0);
  CHECK(armsim_integrate(b, 1.0, &e) == 0);
  double qa[ARMSIM_MAX_COORDS], qb[ARMSIM_MAX_COORDS], ta[3], tb[3];
  armsim_data_state(a, qa, NULL);
  armsim_data_state(b, qb, NULL);
  armsim_data_tip(a, ta);
  armsim_data_tip(b, tb);
  CHECK_NEAR(armsim_data_time(a), 1.0, 1e-15);
  CHECK(memcmp(qa, qb, sizeof(double) * (size_t)armsim_model_ncoords(m)) == 0);
  CHECK(memcmp(ta, tb, sizeof ta) == 0);
  /* the tip moved from the straight rest state (x = 0): the pressures act */
  CHECK(ta[0] > 0.01);
  armsim_data_free(a);
  armsim_data_free(b);
  armsim_model_free(m);
}

/* armsim_simulate's rows are the table's: t, then the state, and row k is the data's
 * state at k dt (the same run stepped by hand, row by row) */
static void test_api_simulate_rows(void) {
  armsim_error e;
  armsim_model *m = make(NULL, 0);
  CHECK(m);
  const int nc = armsim_model_ncolumns(m);
  CHECK(nc == 21 && !strcmp(armsim_model_column(m, 0), "t") && !strcmp(armsim_model_column(m, 1), "s1") &&
        !strcmp(armsim_model_column(m, nc - 1), "dissipated") && armsim_model_column(m, nc) == NULL);
  armsim_data *a = armsim_data_create(m, &e), *b = armsim_data_create(m, &e);
  armsim_data_set_pressures(a, P_PLANAR, 2, &e);
  armsim_data_set_pressures(b, P_PLANAR, 2, &e);
  double *rows = NULL, row[ARMSIM_MAX_COLUMNS];
  long n = 0;
  CHECK(armsim_simulate(a, 0.5, 0.05, NULL, &rows, &n, &e) == 0);
  CHECK(n == 11);
  for (long k = 0; k < n; k++) {
    if (k) CHECK(armsim_integrate(b, 0.05 * (double)k, &e) == 0);
    armsim_data_row(b, row);
    CHECK(memcmp(row, rows + k * nc, sizeof(double) * (size_t)nc) == 0);
  }
  armsim_free(rows);
  /* a schedule's step at 0.2 s: the pressures columns switch there */
  armsim_data_reset(a);
  CHECK(armsim_simulate(a, 0.5, 0.1, "t,p1,p2\n0,250,150\n0.2,150,250\n", &rows, &n, &e) == 0);
  CHECK(n == 6 && rows[1 * nc + nc - 4] == 250 && rows[2 * nc + nc - 4] == 150 && rows[2 * nc + nc - 3] == 250);
  armsim_free(rows);
  armsim_data_free(a);
  armsim_data_free(b);
  armsim_model_free(m);
}

typedef struct Runner {
  armsim_data *d;
  int ok;
} Runner;

static void *run_one(void *arg) {
  Runner *r = arg;
  armsim_error e;
  r->ok = armsim_data_set_pressures(r->d, P_OCTARM, 9, &e) == 0 && armsim_integrate(r->d, 0.5, &e) == 0;
  return NULL;
}

/* Data of one model in two threads, and step_many on 2 threads, give what each data
 * gives alone: nothing is shared but the constant model */
static void test_api_threads(void) {
  armsim_error e;
  armsim_model *m = make("octarm", 0);
  CHECK(m);
  const int nq = armsim_model_ncoords(m);
  armsim_data *alone = armsim_data_create(m, &e);
  armsim_data_set_pressures(alone, P_OCTARM, 9, &e);
  CHECK(armsim_integrate(alone, 0.5, &e) == 0);
  double q0[ARMSIM_MAX_COORDS], q[ARMSIM_MAX_COORDS];
  armsim_data_state(alone, q0, NULL);
  Runner r[2];
  pthread_t t[2];
  for (int i = 0; i < 2; i++) {
    r[i] = (Runner){armsim_data_create(m, &e), 0};
    CHECK(pthread_create(&t[i], NULL, run_one, &r[i]) == 0);
  }
  for (int i = 0; i < 2; i++) pthread_join(t[i], NULL);
  for (int i = 0; i < 2; i++) {
    CHECK(r[i].ok);
    armsim_data_state(r[i].d, q, NULL);
    CHECK(memcmp(q, q0, sizeof(double) * (size_t)nq) == 0);
    armsim_data_free(r[i].d);
  }
  /* step_many: 5 data, pressures of their own, 2 threads; each against itself alone */
  enum { N = 5 };
  armsim_data *d[N];
  double p[N * 9];
  for (int i = 0; i < N; i++) {
    d[i] = armsim_data_create(m, &e);
    for (int j = 0; j < 9; j++) p[9 * i + j] = 120 + 30 * i + 10 * j;
  }
  armsim_error errs[N];
  for (int k = 0; k < 3; k++) CHECK(armsim_step_many(d, N, p, 0.05, 2, errs) == 0);
  for (int i = 0; i < N; i++) {
    armsim_data_reset(alone);
    CHECK(armsim_data_set_pressures(alone, p + 9 * i, 9, &e) == 0);
    for (int k = 0; k < 3; k++) CHECK(armsim_step(alone, 0.05, &e) == 0);
    armsim_data_state(alone, q0, NULL);
    armsim_data_state(d[i], q, NULL);
    CHECK(memcmp(q, q0, sizeof(double) * (size_t)nq) == 0);
    CHECK(errs[i].message[0] == '\0');
  }
  /* one bad row of pressures fails that data alone, the others step */
  p[9 * 2] = 9999;
  const double t2 = armsim_data_time(d[2]);
  CHECK(armsim_step_many(d, N, p, 0.05, 2, errs) == 1);
  CHECK(!strcmp(errs[2].field, "p_1_1") && strstr(errs[2].message, "9999"));
  CHECK(armsim_data_time(d[2]) == t2 && armsim_data_time(d[1]) > t2);
  for (int i = 0; i < N; i++) armsim_data_free(d[i]);
  armsim_data_free(alone);
  armsim_model_free(m);
}

/* The steady state: its residual at Newton's tolerance, the tip bent toward the weaker
 * actuator's side (p1 > p2: +x), the JSON the CLI's keys */
static void test_api_equilibrium(void) {
  armsim_error e;
  armsim_model *m = make(NULL, 0);
  CHECK(m);
  double q[ARMSIM_MAX_COORDS], tip[3];
  armsim_equilibrium_info info;
  CHECK(armsim_equilibrium(m, P_PLANAR, 2, NULL, q, &info, &e) == 0);
  CHECK(info.residual < 1e-8 && info.iterations > 0);
  CHECK(armsim_model_tip(m, q, tip, &e) == 0);
  CHECK(tip[0] > 0.02 && tip[1] == 0);
  char *doc = armsim_equilibrium_json(m, P_PLANAR, 2, &e);
  CHECK(doc && strstr(doc, "\"theta_deg\"") && strstr(doc, "\"residual\"") && strstr(doc, "\"p1\":\t250"));
  armsim_free(doc);
  /* a warm start from the answer: Newton has nothing left to do */
  double q2[ARMSIM_MAX_COORDS];
  CHECK(armsim_equilibrium(m, P_PLANAR, 2, q, q2, &info, &e) == 0);
  CHECK(info.iterations <= 1);
  for (int i = 0; i < armsim_model_ncoords(m); i++) CHECK_NEAR(q2[i], q[i], 1e-12);
  /* the inverse of its shape finds its pressures back (the bend form: s, theta) */
  char *inv = armsim_inverse_bend_json(m, 0.445055689216, 14.953082, &e);
  CHECK(inv && strstr(inv, "\"reachable\":\ttrue"));
  armsim_free(inv);
  char *modes = armsim_modes_json(m, P_PLANAR, 2, &e);
  CHECK(modes && strstr(modes, "\"frequency_hz\""));
  armsim_free(modes);
  armsim_model_free(m);
}

/* Every refusal: the field named, the range in the message, nothing changed */
static void test_api_refusals(void) {
  armsim_error e;
  armsim_params *p = armsim_params_create("consistent", &e);
  CHECK(p);
  char *before = armsim_params_to_json(p, &e);
  CHECK(before);
  CHECK(armsim_params_set(p, "no_such_key", "1", &e) == -1 && strstr(e.message, "no_such_key"));
  CHECK(armsim_params_set_modules(p, 0, &e) == -1 && !strcmp(e.field, "--modules") && strstr(e.message, "1..200"));
  CHECK(armsim_params_set_arm(p, "tentacle", &e) == -1 && strstr(e.message, "--arm"));
  CHECK(armsim_params_apply_json(p, "{\"p_max\": ", &e) == -1 && e.message[0]);
  /* a good key before a bad one: the document is taken whole or not at all */
  CHECK(armsim_params_apply_json(p, "{\"p_max\": 400, \"no_such_key\": 1}", &e) == -1 && strstr(e.message, "no_such_key"));
  CHECK(armsim_params_load_world(p, "no_such_world", NULL, NULL, &e) == -1 && !strcmp(e.field, "world"));
  CHECK(armsim_params_load_world(p, "../../etc/passwd", NULL, NULL, &e) == -1);
  CHECK(armsim_params_create("fastest", &e) == NULL && strstr(e.message, "fastest"));
  CHECK(armsim_params_validate(p, &e) == 0);
  /* a key within its own range whose document is inconsistent: validate says so, and
   * leaves it (the model refuses it alike) */
  armsim_params *pq = armsim_params_copy(p);
  CHECK(pq && armsim_params_set(pq, "p_max", "50", &e) == 0);
  CHECK(armsim_params_validate(pq, &e) == -1 && e.message[0]);
  CHECK(armsim_model_create(pq, &e) == NULL);
  armsim_params_free(pq);
  char *after = armsim_params_to_json(p, &e);
  CHECK(after && !strcmp(before, after));
  armsim_free(before);
  armsim_free(after);
  armsim_params_free(p);

  armsim_model *m = make(NULL, 0);
  CHECK(m);
  armsim_data *d = armsim_data_create(m, &e);
  CHECK(armsim_data_set_pressures(d, P_PLANAR, 2, &e) == 0 && armsim_step(d, 0.1, &e) == 0);
  double q[ARMSIM_MAX_COORDS], qd[ARMSIM_MAX_COORDS], p0[2], q1[ARMSIM_MAX_COORDS], qd1[ARMSIM_MAX_COORDS], p1[2];
  armsim_data_state(d, q, qd);
  armsim_data_pressures(d, p0);
  const double bad_p[2] = {999, 150}, nan_p[2] = {NAN, 150};
  CHECK(armsim_data_set_pressures(d, bad_p, 2, &e) == -1 && !strcmp(e.field, "p1") && strstr(e.message, "448.15"));
  CHECK(armsim_data_set_pressures(d, nan_p, 2, &e) == -1 && !strcmp(e.field, "p1"));
  CHECK(armsim_data_set_pressures(d, P_PLANAR, 3, &e) == -1 && !strcmp(e.field, "pressures"));
  double qbad[ARMSIM_MAX_COORDS];
  memcpy(qbad, q, sizeof qbad);
  qbad[0] = -0.1; /* s1 < 0 */
  CHECK(armsim_data_set_state(d, qbad, NULL, &e) == -1 && strstr(e.message, "module 1"));
  qbad[0] = NAN;
  CHECK(armsim_data_set_state(d, qbad, NULL, &e) == -1 && strstr(e.message, "s1"));
  CHECK(armsim_step(d, 0, &e) == -1 && !strcmp(e.field, "dt"));
  CHECK(armsim_step(d, NAN, &e) == -1 && !strcmp(e.field, "dt"));
  CHECK(armsim_integrate(d, 0.05, &e) == -1 && !strcmp(e.field, "t_end")); /* before the data's time */
  CHECK(armsim_data_set_tolerances(d, 0.5, 1e-9, &e) == -1 && !strcmp(e.field, "rtol"));
  CHECK(armsim_data_set_loads_json(d, "{\"loads\": [{\"module\": 99, \"force\": [0, 0, 1]}]}", &e) == -1 &&
        strstr(e.message, "99"));
  CHECK(armsim_data_set_loads_json(d, "[{\"module\": ", &e) == -1);
  double *rows = (double *)&e;
  long n = 7;
  CHECK(armsim_simulate(d, 0.2, 1e-12, NULL, &rows, &n, &e) == -1 && !strcmp(e.field, "dt"));
  CHECK(rows == NULL && n == 0);
  CHECK(armsim_simulate(d, 0.2, 0.01, "t,p1,p2\n0,9999,150\n", &rows, &n, &e) == -1 && strstr(e.message, "line"));
  armsim_data_state(d, q1, qd1);
  armsim_data_pressures(d, p1);
  CHECK(memcmp(q, q1, sizeof(double) * 6) == 0 && memcmp(qd, qd1, sizeof(double) * 6) == 0);
  CHECK(memcmp(p0, p1, sizeof p0) == 0 && armsim_data_time(d) == 0.1);
  /* and it steps on as if nothing had been asked */
  CHECK(armsim_step(d, 0.1, &e) == 0);
  /* the statics refuse what the dynamics do */
  CHECK(armsim_equilibrium_json(m, bad_p, 2, &e) == NULL && !strcmp(e.field, "p1"));
  const double three[3] = {250, 150, 150};
  CHECK(armsim_equilibrium_json(m, three, 3, &e) == NULL && !strcmp(e.field, "pressures"));
  CHECK(armsim_inverse_bend_json(m, 0.4, 9999, &e) == NULL && !strcmp(e.field, "theta"));
  CHECK(armsim_inverse_section_json(m, 2, 0.4, 1, 0, &e) == NULL && !strcmp(e.field, "section"));
  armsim_data_free(d);
  armsim_model_free(m);
}

/* A frame: `armsim render`'s PNG pixel for pixel, labels add text, the size and the
 * camera are checked */
static void test_api_render(void) {
  armsim_error e;
  armsim_model *m = make(NULL, 0);
  armsim_renderer *r = armsim_renderer_create(&e);
  CHECK(m && r);
  enum { W = 160, H = 120 };
  unsigned char *a = malloc(W * H * 3), *b = malloc(W * H * 3);
  CHECK(a && b);
  CHECK(armsim_render(r, m, NULL, P_PLANAR, W, H, NULL, 0, a, &e) == 0);
  CHECK(armsim_render(r, m, NULL, P_PLANAR, W, H, NULL, 1, b, &e) == 0);
  long differ = 0;
  for (int i = 0; i < W * H * 3; i++) differ += a[i] != b[i];
  CHECK(differ > 100);      /* the labels' text */
  CHECK(harness_run("render --p1 250 --p2 150 --width 160 --height 120 --out build/api_render.png") == 0);
  uint8_t *png = NULL;
  int pw = 0, ph = 0;
  CHECK(arm_png_read_file("build/api_render.png", &png, &pw, &ph, (ArmError *)&e) == 0);
  CHECK(pw == W && ph == H);
  long same = 0;
  for (int i = 0; i < W * H; i++) same += !memcmp(b + 3 * i, png + 4 * i, 3);
  free(png);
  CHECK(same == W * H);
  /* a run drawn as it is: `render --t`'s frame of the same run, labels (and its time) too */
  armsim_data *d = armsim_data_create(m, &e);
  CHECK(armsim_data_set_pressures(d, P_PLANAR, 2, &e) == 0 && armsim_integrate(d, 0.3, &e) == 0);
  CHECK(armsim_render_data(r, d, W, H, NULL, 1, a, &e) == 0);
  CHECK(harness_run("render --p1 250 --p2 150 --t 0.3 --width 160 --height 120 --out build/api_render.png") == 0);
  CHECK(arm_png_read_file("build/api_render.png", &png, &pw, &ph, (ArmError *)&e) == 0);
  same = 0;
  for (int i = 0; i < W * H; i++) same += !memcmp(a + 3 * i, png + 4 * i, 3);
  free(png);
  armsim_data_free(d);
  CHECK(same == W * H);
  const double cam_bad[3] = {0, 95, 1};
  memset(b, 7, W * H * 3);
  CHECK(armsim_render(r, m, NULL, P_PLANAR, W, H, cam_bad, 0, b, &e) == -1 && !strcmp(e.field, "camera"));
  CHECK(armsim_render(r, m, NULL, P_PLANAR, 8, H, NULL, 0, b, &e) == -1 && !strcmp(e.field, "width"));
  CHECK(b[0] == 7 && b[W * H * 3 - 1] == 7); /* nothing written */
  free(a);
  free(b);
  armsim_renderer_free(r);
  armsim_model_free(m);
}

const TestCase api_tests[] = {
    {"api_steps_continue", test_api_steps_continue},
    {"api_simulate_rows", test_api_simulate_rows},
    {"api_threads", test_api_threads},
    {"api_equilibrium", test_api_equilibrium},
    {"api_refusals", test_api_refusals},
    {"api_render", test_api_render},
    {NULL, NULL},
};
