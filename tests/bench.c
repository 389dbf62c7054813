/* make bench: real-time factors of the model (simulated seconds per wall second).
 * Benchmarks measure; they assert nothing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <pthread.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <curl/curl.h>
#include <signal.h>
#include <sys/resource.h>

#include "model/params_io.h"
#include "model/damping.h"
#include "model/model.h"
#include "model/linalg.h"
#include "model/sundials.h"
#include "model/equilibrium.h"
#include "model/control.h"
#include "serve_util.h"
#include "render/png.h"
#include "render/render.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* A 10 s step response at 206.841/103.421 kPa, gravity on, rtol 1e-6, best of 5; the
 * accuracy beside it (the tip's largest distance, at 0.1 s intervals, from the same run
 * at rtol 1e-10); CVODE's counts per simulated second; and where the time goes, timed
 * inside a sixth run (ArmData.profile: the integrator's right-hand sides, Newton
 * matrices, factorizations and solves, the rest CVODE's own), with that run's time
 * against the best (the clock reads' own cost, and the noise) */
static ArmNewton bench_newton = ARM_NEWTON_AUTO; /* --newton chain|dense */

static void bench_step_response(int n) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_set_section_modules(&p, n);
  ArmModel *m = arm_model_create(&p, &err);
  if (!m) { fprintf(stderr, "bench: %s\n", err.message); return; }
  const double t_end = 10.0;
  double best = 1e30, tips[101][2], ref[101][2];
  ArmSolverStats st = {0}, prof = {0};
  for (int r = 0; r < 7; r++) { /* 5 at rtol 1e-6, one profiled, then the reference */
    ArmData *d = arm_data_create(m);
    d->newton = bench_newton;
    d->rtol = r < 6 ? 1e-6 : 1e-10;
    d->atol = r < 6 ? 1e-9 : 1e-13;
    d->profile = r == 5;
    arm_data_set_pressures(d, 206.841, 103.421, &err);
    double (*tip)[2] = r < 6 ? tips : ref;
    double t0 = now_s();
    int rc = 0;
    for (int k = 1; k <= 100 && !rc; k++) {
      rc = arm_integrate(d, 0.1 * k);
      const ArmShape sh = arm_shape(m, d->q);
      tip[k][0] = sh.tip[0], tip[k][1] = sh.tip[1];
    }
    double el = now_s() - t0;
    if (rc) { fprintf(stderr, "bench: %s\n", d->error); arm_data_free(d); arm_model_free(m); return; }
    if (r < 5 && el < best) best = el;
    if (r < 5) arm_integrator_stats(d, &st);
    if (r == 5) arm_integrator_stats(d, &prof);
    arm_data_free(d);
  }
  double worst = 0;
  for (int k = 1; k <= 100; k++) worst = fmax(worst, hypot(tips[k][0] - ref[k][0], tips[k][1] - ref[k][1]));
  const double tot = prof.time_total_s;
  const double own = tot - prof.time_rhs_s - prof.time_jacobian_s - prof.time_factor_s - prof.time_solve_s;
  /* the dense matrices' difference columns are counted among the right-hand sides */
  const int dense = bench_newton == ARM_NEWTON_DENSE || (bench_newton == ARM_NEWTON_AUTO && m->nq <= ARM_NEWTON_DENSE_MAX_Q);
  const long cvode_rhs = prof.rhs_evals - (dense ? prof.jac_evals * (2L * m->nq + 1) : 0);
  printf("N = %-4d %10.1fx  %8.2g mm | %6.0f %7.0f %5.1f %6.1f %7.0f %5.1f %5.1f | %4.0f%% %4.0f%% %4.0f%% %4.0f%% %4.0f%% "
         "(%4.2f) | %7.3g %7.3g %7.3g %7.3g\n",
         n, t_end / best, 1e3 * worst, st.steps / t_end, st.rhs_evals / t_end, st.jac_evals / t_end,
         st.lin_setups / t_end, st.newton_iters / t_end, st.error_test_fails / t_end, st.conv_fails / t_end,
         100 * prof.time_rhs_s / tot,
         100 * prof.time_jacobian_s / tot, 100 * prof.time_factor_s / tot, 100 * prof.time_solve_s / tot,
         100 * own / tot, tot / best, 1e6 * prof.time_rhs_s / (double)(cvode_rhs > 0 ? cvode_rhs : 1),
         1e6 * prof.time_jacobian_s / (double)(prof.jac_evals ? prof.jac_evals : 1),
         1e6 * prof.time_factor_s / (double)(prof.lin_setups ? prof.lin_setups : 1),
         1e6 * prof.time_solve_s / (double)(prof.newton_iters ? prof.newton_iters : 1));
  arm_model_free(m);
}

/* Octarm VI (3 sections of n modules, 9 pressures) under a schedule that steps every
 * 10 s to new pressures (a fixed pseudo-random sequence in the working range), 60 s of
 * it at rtol 1e-6, best of 5; the accuracy beside it: the tip's largest distance over
 * the steps' ends from the same run at rtol 1e-10; where the time goes, timed inside a
 * sixth run (prof) */
static double octarm_run(const ArmModel *m, double rtol, double *tips, double *wall, long *steps,
                         ArmSolverStats *prof) {
  ArmData *d = arm_data_create(m);
  ArmError err = {0};
  d->newton = bench_newton;
  d->profile = prof != NULL;
  d->rtol = rtol;
  d->atol = rtol * 1e-3;
  unsigned seed = 12345;
  double t0 = now_s();
  for (int k = 0; k < 6; k++) {
    double p[ARM_MAX_PRESSURES];
    for (int i = 0; i < m->np; i++) {
      seed = seed * 1103515245u + 12345u;
      p[i] = m->par.p_min + (m->par.p_max - m->par.p_min) * ((seed >> 8) & 0xffff) / 65535.0;
    }
    arm_data_set_pressure_vector(d, p, m->np, &err);
    if (arm_integrate(d, 10.0 * (k + 1))) { fprintf(stderr, "bench: %s\n", d->error); break; }
    ArmSolverStats st;
    arm_integrator_stats(d, &st);
    *steps += st.steps; /* counted since the last restart: one per pressure step */
    ArmSectionShape sh[ARM_MAX_SECTIONS];
    arm_section_shapes(m, d->q, sh);
    memcpy(tips + 3 * k, sh[m->nsec - 1].tip, 3 * sizeof *tips);
  }
  *wall = now_s() - t0;
  const double t = d->t;
  if (prof) arm_integrator_stats(d, prof); /* the times are the whole run's */
  arm_data_free(d);
  return t;
}

/* armsim track's real-time factor: Octarm VI (3 x 3) along the shipped circle (12 s) at
 * 100 Hz control, the best of 3 (the feed-forward precomputation counted apart and in
 * the whole), beside its accuracy: the settled RMS tip error, and its move from track's
 * tolerances (1e-4, 1e-7) to 1e-6, 1e-9 */
static void bench_track(int valve) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
  if (valve) arm_params_set(&p, "supply", "valve", &err);
  ArmModel *m = arm_model_create(&p, &err);
  FILE *f = fopen("data/paths/circle.csv", "r");
  static double path[4 * 4096];
  int n = 0;
  char line[256];
  if (!m || !f) { fprintf(stderr, "bench: track: no model or data/paths/circle.csv\n"); if (f) fclose(f); arm_model_free(m); return; }
  if (!fgets(line, sizeof line, f)) n = -1;
  while (n >= 0 && n < 4096 && fgets(line, sizeof line, f))
    if (sscanf(line, "%lf,%lf,%lf,%lf", &path[4 * n], &path[4 * n + 1], &path[4 * n + 2], &path[4 * n + 3]) == 4) n++;
  fclose(f);
  double best_pre = 1e30, best_run = 1e30, rms = 0, rms_tight = 0;
  for (int r = 0; r < 4; r++) {
    const double t0 = arm_now_s();
    ArmController *c = arm_controller_create(m, "tip", path, n, 100, &err);
    const double t1 = arm_now_s();
    ArmData *d = arm_data_create(m);
    if (!c || !d) { fprintf(stderr, "bench: track: %s\n", err.message); arm_controller_free(c); arm_data_free(d); break; }
    if (r < 3) d->rtol = 1e-4, d->atol = 1e-7; /* track's; the last run at simulate's */
    if (arm_track_start(m, d, &err)) { fprintf(stderr, "bench: track: %s\n", err.message); arm_controller_free(c); arm_data_free(d); break; }
    ArmTrackStats st;
    const int rc = arm_track(c, d, 0.1, NULL, 0, &st, &err);
    const double t2 = arm_now_s();
    arm_controller_free(c);
    arm_data_free(d);
    if (rc) { fprintf(stderr, "bench: track: %s\n", err.message); break; }
    if (r < 3) {
      best_pre = fmin(best_pre, t1 - t0), best_run = fmin(best_run, t2 - t1), rms = st.rms_error_settled_m;
    } else {
      rms_tight = st.rms_error_settled_m;
    }
  }
  const double t_end = path[4 * (n - 1)];
  printf("track octarm circle 100 Hz%s %6.1fx real time  (%.3f s loop + %.3f s feed-forward for %.0f s: %.1fx whole; "
         "settled RMS %.3f mm, %.3f mm from rtol 1e-6)  target 20x\n", valve ? ", valve supply" : "", t_end / best_run, best_run, best_pre, t_end,
         t_end / (best_run + best_pre), rms * 1e3, fabs(rms - rms_tight) * 1e3);
  arm_model_free(m);
}

static void bench_octarm(int n, int valve) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_set_section_modules(&p, n);
  arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
  if (valve) arm_params_set(&p, "supply", "valve", &err); /* the chambers fill from p_atm */
  ArmModel *m = arm_model_create(&p, &err);
  if (!m) { fprintf(stderr, "bench: %s\n", err.message); return; }
  double tips[18], ref[18], wall, best = 1e30, w;
  long steps = 0, ref_steps = 0;
  for (int r = 0; r < 5; r++) {
    steps = 0;
    const double t = octarm_run(m, 1e-6, tips, &wall, &steps, NULL);
    if (t < 60) { arm_model_free(m); return; }
    best = fmin(best, wall);
  }
  ArmSolverStats pr;
  long prof_steps = 0;
  octarm_run(m, 1e-6, ref, &w, &prof_steps, &pr);
  octarm_run(m, 1e-10, ref, &w, &ref_steps, NULL);
  double err_m = 0;
  for (int k = 0; k < 6; k++)
    err_m = fmax(err_m, hypot(hypot(tips[3 * k] - ref[3 * k], tips[3 * k + 1] - ref[3 * k + 1]),
                              tips[3 * k + 2] - ref[3 * k + 2]));
  printf("octarm 3 x %-2d modules%s %9.1fx real time  (%.4f s wall for 60 s, a step every 10 s, "
         "%ld CVODE steps; tip within %.2g mm of rtol 1e-10)%s\n", n, valve ? ", valve supply" : "", 60 / best, best,
         steps, 1e3 * err_m, valve ? "  target 500x" : "");
  const double tot = pr.time_total_s;
  printf("              time in: rhs %.0f%%, Newton matrices %.0f%%, LU %.0f%%, solves %.0f%%, CVODE's own %.0f%% "
         "(timed inside a sixth run, %.2f x the best)\n", 100 * pr.time_rhs_s / tot, 100 * pr.time_jacobian_s / tot,
         100 * pr.time_factor_s / tot, 100 * pr.time_solve_s / tot,
         100 * (tot - pr.time_rhs_s - pr.time_jacobian_s - pr.time_factor_s - pr.time_solve_s) / tot, tot / best);
  arm_model_free(m);
}

/* frames/s at 640x480 over the states of a step response: rendering alone, and
 * rendering plus PNG encoding (fast settings, as the server streams), with and without
 * 4x MSAA; one thread, then two workers with a context each (as the server runs) */
enum { NSTATES = 60 };
static double states[NSTATES][6];
static ArmModel *bench_model;

typedef struct {
  int samples, encode, frames;
  double seconds;
} RenderJob;

static void *render_worker(void *arg) {
  RenderJob *job = arg;
  ArmError err = {0};
  ArmRenderer *r = arm_renderer_create(3, &err);
  if (!r) { fprintf(stderr, "bench: %s\n", err.message); return NULL; }
  ArmCamera cam;
  arm_camera_default(&cam, 640, 480);
  ArmPngBuffer png = {0};
  ArmFrameOptions fo = {job->samples, 1, 0};
  arm_render(r, bench_model, states[0], (const double[]){344.735, 137.894}, &cam, &fo, &err); /* warm */
  int frames = 0;
  double t0 = now_s(), el;
  do {
    fo.t = 0.05 * (frames % NSTATES);
    arm_render(r, bench_model, states[frames % NSTATES], (const double[]){344.735, 137.894}, &cam, &fo, &err);
    if (job->encode) arm_png_encode(r->rgba, 640, 480, ARM_PNG_FAST, &png, &err);
    frames++;
  } while ((el = now_s() - t0) < job->seconds);
  job->frames = frames;
  job->seconds = el;
  arm_png_buffer_free(&png);
  arm_renderer_free(r);
  return NULL;
}

static double run_render(int workers, int samples, int encode) {
  double best = 0;
  for (int rep = 0; rep < 3; rep++) {
    pthread_t th[2];
    RenderJob jobs[2];
    for (int w = 0; w < workers; w++) {
      jobs[w] = (RenderJob){samples, encode, 0, 1.0};
      pthread_create(&th[w], NULL, render_worker, &jobs[w]);
    }
    double fps = 0;
    for (int w = 0; w < workers; w++) {
      pthread_join(th[w], NULL);
      fps += jobs[w].frames / jobs[w].seconds;
    }
    if (fps > best) best = fps;
  }
  return best;
}

static void print_render(const char *how, int workers) {
  static const char *const names[4] = {"render alone, 4x MSAA", "render alone, no anti-aliasing",
                                       "render + PNG, 4x MSAA", "render + PNG, no anti-aliasing"};
  for (int k = 0; k < 4; k++)
    printf("%-32s %-28s %6.0f frames/s\n", names[k], how, run_render(workers, k % 2 ? 1 : 4, k >= 2));
}

static void bench_render(void) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_resolve(&p, &err);
  bench_model = arm_model_create(&p, &err);
  ArmData *d = arm_data_create(bench_model);
  arm_data_set_pressures(d, 344.735, 137.894, &err);
  for (int k = 0; k < NSTATES; k++) {
    arm_integrate(d, 0.05 * k);
    memcpy(states[k], d->q, sizeof states[k]);
  }
  arm_data_free(d);
  /* llvmpipe reads LP_NUM_THREADS when the first context is made: each configuration
   * runs in a process of its own */
  static const char *const how[2] = {"(1 thread, llvmpipe x2)", "(2 workers, llvmpipe x1 each)"};
  for (int c = 0; c < 2; c++) {
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
      if (c == 1) setenv("LP_NUM_THREADS", "1", 1);
      if (c == 0) {
        ArmRenderer *r = arm_renderer_create(3, &err);
        if (r) printf("== render: 640x480 frames/s, %s\n", arm_gl_renderer(r->gl));
        arm_renderer_free(r);
      }
      print_render(how[c], c + 1);
      fflush(stdout);
      _exit(0);
    }
    waitpid(pid, NULL, 0);
  }
  arm_model_free(bench_model);
}

/* --- the server, over loopback: wrk for requests/s, libcurl for event streams --- */

static pid_t serve(const char *armsim, char *base, size_t base_sz) {
  /* the load comes from one address: no per-client caps */
  static const char *const extra[] = {"--max-sessions", "1000", "--max-connections", "4000",
                                      "--client-max-sessions", "4096", "--client-max-streams", "4096", NULL};
  return serve_spawn(armsim, extra, base, base_sz);
}

static int new_session(const char *base, char *id) {
  char url[256];
  snprintf(url, sizeof url, "%s/api/sessions", base);
  CURL *c = curl_easy_init();
  Buf t = {0};
  curl_easy_setopt(c, CURLOPT_URL, url);
  curl_easy_setopt(c, CURLOPT_POST, 1L);
  curl_easy_setopt(c, CURLOPT_POSTFIELDS, "");
  /* curl would call an empty body a form, which the server refuses (415) */
  struct curl_slist *json = curl_slist_append(NULL, "Content-Type: application/json");
  curl_easy_setopt(c, CURLOPT_HTTPHEADER, json);
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, buf_collect);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &t);
  int ok = curl_easy_perform(c) == CURLE_OK && t.data && strstr(t.data, "\"id\":\"");
  curl_slist_free_all(json);
  if (ok) {
    memcpy(id, strstr(t.data, "\"id\":\"") + 6, 16);
    id[16] = '\0';
  }
  free(t.data);
  curl_easy_cleanup(c);
  return ok ? 0 : -1;
}

static double wrk(const char *url, int threads, int conns, int secs) {
  char cmd[512];
  snprintf(cmd, sizeof cmd, "wrk -t%d -c%d -d%ds '%s' 2>&1", threads, conns, secs, url);
  FILE *p = popen(cmd, "r");
  if (!p) return -1;
  char line[256];
  double rps = -1;
  while (fgets(line, sizeof line, p)) {
    if (sscanf(line, "Requests/sec: %lf", &rps) == 1) continue;
    if (strstr(line, "Non-2xx")) fprintf(stderr, "bench: %s", line);
  }
  pclose(p);
  return rps;
}

/* one stream per session, as one browser tab each; a stream misses a tick when its seq
 * jumps by more than one, or when it gets fewer events than the ticks that passed */
typedef struct { long last_seq, events, gaps; Buf buf; } Sse;
static size_t on_sse(char *p, size_t sz, size_t n, void *ud) {
  Sse *s = ud;
  if (buf_collect(p, sz, n, &s->buf) != sz * n) return 0;
  static char ev[1 << 16];
  while (sse_take(&s->buf, ev, sizeof ev)) {
    const char *q = strstr(ev, "\"seq\":");
    if (!strncmp(ev, "data: ", 6) && q) {
      long seq = atol(q + 6);
      if (s->last_seq && seq != s->last_seq + 1) s->gaps++;
      s->last_seq = seq;
      s->events++;
    }
  }
  return sz * n;
}

static int sse_hold(const char *base, int n, double secs, double *worst_rate) {
  CURLM *multi = curl_multi_init();
  CURL **h = calloc((size_t)n, sizeof *h);
  Sse *st = calloc((size_t)n, sizeof *st);
  for (int i = 0; i < n; i++) {
    char id[17], url[256];
    if (new_session(base, id)) { fprintf(stderr, "bench: no session %d\n", i); n = i; break; }
    snprintf(url, sizeof url, "%s/api/sessions/%s/events", base, id);
    h[i] = curl_easy_init();
    curl_easy_setopt(h[i], CURLOPT_URL, url);
    curl_easy_setopt(h[i], CURLOPT_WRITEFUNCTION, on_sse);
    curl_easy_setopt(h[i], CURLOPT_WRITEDATA, &st[i]);
    curl_multi_add_handle(multi, h[i]);
  }
  /* warm up 1 s (connections open, first events), then count */
  double t0 = now_s(), counted_from = 0;
  long base_events[4096] = {0}, base_gaps[4096] = {0};
  int running = 1, counting = 0;
  while (running && now_s() - t0 < secs + 1) {
    curl_multi_perform(multi, &running);
    curl_multi_poll(multi, NULL, 0, 50, NULL);
    if (!counting && now_s() - t0 >= 1) {
      counting = 1;
      counted_from = now_s();
      for (int i = 0; i < n && i < 4096; i++) { base_events[i] = st[i].events; base_gaps[i] = st[i].gaps; }
    }
  }
  double span = now_s() - counted_from;
  long gaps = 0;
  *worst_rate = 1e9;
  for (int i = 0; i < n; i++) {
    double rate = (st[i].events - base_events[i]) / span;
    if (rate < *worst_rate) *worst_rate = rate;
    gaps += st[i].gaps - base_gaps[i];
    curl_multi_remove_handle(multi, h[i]);
    curl_easy_cleanup(h[i]);
    free(st[i].buf.data);
  }
  free(h);
  free(st);
  curl_multi_cleanup(multi);
  return (int)gaps;
}

/* streams: the most that hold 30 events/s each with no gap, over the counts given (n of
 * them) or the row's own; each count on a fresh server, stopping at the first that misses */
static void bench_streams(const char *armsim, const int *given, int ngiven) {
  static const int row[] = {100, 200, 300, 400, 500, 600};
  const int *counts = ngiven ? given : row;
  const int n = ngiven ? ngiven : (int)(sizeof row / sizeof row[0]);
  char base[256];
  for (int k = 0; k < n; k++) {
    pid_t pid = serve(armsim, base, sizeof base);
    double worst;
    int gaps = sse_hold(base, counts[k], 5.0, &worst);
    kill(pid, SIGTERM);
    waitpid(pid, NULL, 0);
    int held = gaps == 0 && worst >= 29.0;
    printf("SSE %4d streams (1 session each)  slowest %5.1f events/s, %d missed ticks: %s\n",
           counts[k], worst, gaps, held ? "held" : "not held");
    if (!held && !ngiven) break;
  }
}

static void bench_server(const char *armsim) {
  if (system("command -v wrk >/dev/null 2>&1") != 0) { /* the requests/s rows need it; the streams' do not */
    printf("== server: wrk is not installed (tools/deps.sh ci): the requests/s rows left out\n");
    curl_global_init(CURL_GLOBAL_DEFAULT);
    bench_streams(armsim, NULL, 0);
    curl_global_cleanup();
    return;
  }
  curl_global_init(CURL_GLOBAL_DEFAULT);
  char base[256], id[17], url[320];
  pid_t pid = serve(armsim, base, sizeof base);
  if (pid < 0 || !base[0] || new_session(base, id)) {
    printf("== server: did not start\n");
    return;
  }
  printf("== server: loopback, wrk and the server on the same 2 cores, 30 Hz ticks\n");
  snprintf(url, sizeof url, "%s/api/sessions/%s", base, id);
  printf("GET state                        %8.0f requests/s (wrk -t2 -c64 -d5s)\n", wrk(url, 2, 64, 5));
  snprintf(url, sizeof url, "%s/api/sessions/%s/frame.png?width=640&height=480", base, id);
  printf("GET frame.png 640x480            %8.0f frames/s   (wrk -t2 -c8 -d5s)\n", wrk(url, 2, 8, 5));
  kill(pid, SIGTERM);
  waitpid(pid, NULL, 0);
  bench_streams(armsim, NULL, 0);
  curl_global_cleanup();
}

/* wall time of one run of argv (stdout and stderr to /dev/null), s */
static double run_once(char *const *argv) {
  const double t0 = now_s();
  pid_t pid = fork();
  if (pid == 0) {
    int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(argv[0], argv);
    _exit(127);
  }
  int st;
  waitpid(pid, &st, 0);
  return now_s() - t0;
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* start-up: the median of 50 runs of a command, beside a trivial C program started the
 * same way (fork, exec, wait) */
static void bench_startup(const char *armsim) {
  char trivial[4096];
  snprintf(trivial, sizeof trivial, "%s", armsim);
  char *slash = strrchr(trivial, '/');
  snprintf(slash ? slash + 1 : trivial, sizeof trivial - (size_t)(slash ? slash + 1 - trivial : 0), "trivial");
  char *const runs[][8] = {{trivial, NULL},
                           {(char *)armsim, "params", NULL},
                           {(char *)armsim, "equilibrium", "--p1", "206.841", "--p2", "103.421", NULL},
                           {(char *)armsim, "--version", NULL}};
  const char *names[] = {"a trivial C program", "armsim params", "armsim equilibrium", "armsim --version"};
  printf("== start-up: median wall time of 50 runs each (fork, exec, wait)\n");
  for (int r = 0; r < 4; r++) {
    double t[50];
    for (int k = 0; k < 50; k++) t[k] = run_once(runs[r]);
    qsort(t, 50, sizeof t[0], cmp_double);
    printf("  %-22s %7.2f ms%s\n", names[r], 1e3 * (t[24] + t[25]) / 2,
           r == 3 ? "  (loads the render and serve plugins)" : "");
  }
}

/* --- many simulations at once: `armsim batch` and `armsim sweep` on 1 and 2 threads --- */

/* best of 3 wall times of argv, s */
static double best_of_3(char *const *argv) {
  double best = 1e30;
  for (int r = 0; r < 3; r++) {
    const double t = run_once(argv);
    if (t < best) best = t;
  }
  return best;
}

static void bench_batch(const char *armsim) {
  /* 10 s planar step responses (the CLI's rtol 1e-6, rows every 10 ms) at pressures
   * drawn in [110, 440] kPa from a fixed generator: the same jobs every run */
  const char *jobs = "/tmp/armsim_bench_jobs.jsonl";
  const int n = 400;
  FILE *f = fopen(jobs, "w");
  if (!f) return;
  unsigned long x = 12345;
  for (int i = 0; i < n; i++) {
    double p[2];
    for (int k = 0; k < 2; k++) {
      x = x * 6364136223846793005UL + 1442695040888963407UL;
      p[k] = 110 + 330 * (double)(x >> 11) / 9007199254740992.0;
    }
    fprintf(f, "{\"id\":%d,\"command\":\"simulate\",\"p1\":%.3f,\"p2\":%.3f,\"t_end\":10,\"dt\":0.01}\n", i, p[0], p[1]);
  }
  fclose(f);
  printf("== many simulations at once (`armsim batch`, `armsim sweep`; best of 3 whole processes, output to /dev/null;\n"
         "   other processes on this machine: load average printed)\n");
  double rate[2];
  /* first a run whose results are counted (a failed job must not score), then the timed
   * runs, their results to /dev/null: the figure is the jobs', not the disk's */
  const char *results = "/tmp/armsim_bench_results.jsonl";
  char cmd[512];
  snprintf(cmd, sizeof cmd, "%s batch --jobs %s > %s", armsim, jobs, results);
  const int st = system(cmd);
  FILE *rf = fopen(results, "r");
  char line[64];
  int ok = 0;
  while (rf && fgets(line, sizeof line, rf)) { /* a result's start, then the rest of its long line */
    if (!strncmp(line, "{\"id\":", 6) && strstr(line, ",\"ok\":true,")) ok++;
    while (!strchr(line, '\n') && fgets(line, sizeof line, rf)) {}
  }
  if (rf) fclose(rf);
  unlink(results);
  for (int t = 1; t <= 2; t++) {
    char th[8];
    snprintf(th, sizeof th, "%d", t);
    char *argv[] = {(char *)armsim, "batch", "--threads", th, "--jobs", (char *)jobs, NULL};
    rate[t - 1] = st == 0 && ok == n ? n / best_of_3(argv) : 0;
    printf("batch   %d thread%s  %d jobs of a 10 s planar step response (rtol 1e-6): %7.1f jobs/s%s\n", t,
           t > 1 ? "s" : " ", n, rate[t - 1], st == 0 && ok == n ? "" : "  (FAILED: not every job ok)");
  }
  const double ratio = rate[0] > 0 ? rate[1] / rate[0] : 0;
  printf("batch   1 -> 2 threads: %.2fx (target 1.8x: %s)\n", ratio, ratio >= 1.8 ? "met" : "NOT met");
  unlink(jobs);
  for (int t = 1; t <= 2; t++) {
    char th[8];
    snprintf(th, sizeof th, "%d", t);
    char *argv[] = {(char *)armsim, "sweep", "--arm", "octarm", "--grid", "3", "--threads", th, NULL};
    rate[t - 1] = 19683 / best_of_3(argv);
    printf("sweep   %d thread%s  Octarm VI, 3^9 = 19683 steady states (KINSOL, force residual under 1e-11): %7.0f states/s\n", t,
           t > 1 ? "s" : " ", rate[t - 1]);
  }
  printf("sweep   1 -> 2 threads: %.2fx\n", rate[1] / rate[0]);
  double load[1];
  if (getloadavg(load, 1) == 1) printf("load average over the last minute: %.2f\n", load[0]);
}

/* --- the workloads as users run them: whole `armsim simulate` processes --- */

/* a schedule CSV: rows every `every` s from 0 to before t_end, each pressure a fixed
 * pseudo-random value in the working range (the same sequence every time) */
static void write_schedule(const char *path, int np, const char *const *names, double t_end, double every) {
  FILE *f = fopen(path, "w");
  fprintf(f, "t");
  for (int i = 0; i < np; i++) fprintf(f, ",%s", names[i]);
  fprintf(f, "\n");
  unsigned seed = 2026;
  for (long k = 0; k * every < t_end - 1e-9; k++) {
    fprintf(f, "%.10g", k * every);
    for (int i = 0; i < np; i++) {
      seed = seed * 1103515245u + 12345u;
      fprintf(f, ",%.3f", 101.325 + (448.15 - 101.325) * ((seed >> 8) & 0xffff) / 65535.0);
    }
    fprintf(f, "\n");
  }
  fclose(f);
}

/* the tip of every row of a trajectory CSV (tip_x, tip_y if there, tip_z), m; rows read */
static int read_tips(const char *path, double (*tip)[3], int max) {
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  static char line[1 << 16];
  int col[3] = {-1, -1, -1}, n = 0;
  if (fgets(line, sizeof line, f)) {
    int c = 0;
    for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), c++)
      for (int a = 0; a < 3; a++) {
        char want[8];
        snprintf(want, sizeof want, "tip_%c", "xyz"[a]);
        if (!strcmp(t, want)) col[a] = c;
      }
  }
  while (n < max && fgets(line, sizeof line, f)) {
    int c = 0;
    tip[n][0] = tip[n][1] = tip[n][2] = 0;
    for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), c++)
      for (int a = 0; a < 3; a++)
        if (c == col[a]) tip[n][a] = strtod(t, NULL);
    n++;
  }
  fclose(f);
  return n;
}

/* One workload: the first run with an empty dampers' cache (the search included), then
 * the best of 5 with it warm, and the tip's largest distance over the rows from the same
 * run at rtol 1e-10 */
static double bench_process(const char *armsim, const char *label, const char *dir, char **args, double t_sim,
                            double target) {
  char out[512], ref[512], cache[512];
  snprintf(out, sizeof out, "%s/out.csv", dir);
  snprintf(ref, sizeof ref, "%s/ref.csv", dir);
  snprintf(cache, sizeof cache, "%s/cache-%d", dir, rand());
  char *argv[40];
  int n = 0;
  argv[n++] = (char *)armsim;
  argv[n++] = "simulate";
  for (int i = 0; args[i]; i++) argv[n++] = args[i];
  argv[n++] = "--out";
  argv[n++] = out;
  argv[n] = NULL;
  setenv("ARMSIM_CACHE", cache, 1);
  const double cold = run_once(argv);
  double best = 1e30;
  for (int r = 0; r < 5; r++) best = fmin(best, run_once(argv));
  int json = 0;
  for (int i = 0; args[i]; i++) json |= !strcmp(args[i], "json");
  if (json) { /* the same numbers as the CSV's: its speed only */
    printf("  %-58s %9.1fx %9.1fx  %12s  %6.0fx\n", label, t_sim / cold, t_sim / best, "-", target);
    unsetenv("ARMSIM_CACHE");
    return best;
  }
  argv[n - 1] = ref;
  argv[n++] = "--rtol";
  argv[n++] = "1e-10";
  argv[n++] = "--atol";
  argv[n++] = "1e-13";
  argv[n] = NULL;
  run_once(argv);
  static double a[100000][3], b[100000][3];
  const int na = read_tips(out, a, 100000), nb = read_tips(ref, b, 100000);
  double worst = 0;
  for (int k = 0; k < na && k < nb; k++) worst = fmax(worst, hypot(hypot(a[k][0] - b[k][0], a[k][1] - b[k][1]), a[k][2] - b[k][2]));
  char tgt[16] = "      -";
  if (target > 0) snprintf(tgt, sizeof tgt, "%6.0fx", target);
  printf("  %-58s %9.1fx %9.1fx  %9.2g mm  %s%s\n", label, t_sim / cold, t_sim / best,
         na == nb && na > 0 ? 1e3 * worst : NAN, tgt, na == nb && na > 0 ? "" : "  (rows differ)");
  unsetenv("ARMSIM_CACHE");
  return best;
}

static void bench_processes(const char *armsim) {
  char dir[] = "/tmp/armsim_bench.XXXXXX";
  if (!mkdtemp(dir)) return;
  char planar[600], octarm[600];
  snprintf(planar, sizeof planar, "%s/planar_2000s.csv", dir);
  snprintf(octarm, sizeof octarm, "%s/octarm_600s.csv", dir);
  static const char *const pn[2] = {"p1", "p2"};
  static const char *const on[9] = {"p_1_1", "p_1_2", "p_1_3", "p_2_1", "p_2_2", "p_2_3", "p_3_1", "p_3_2", "p_3_3"};
  write_schedule(planar, 2, pn, 2000, 10);
  write_schedule(octarm, 9, on, 600, 10);
  printf("== whole `armsim simulate` processes (start-up and the dampers' default included), rtol 1e-6, a row every 10 s\n"
         "   (1 s for the 10 s runs): real time of the first run (the dampers' default searched) and the best of\n"
         "   5 after it (read from its cache), the tip's largest distance over the rows from rtol 1e-10, the target\n");
  char *c1[] = {"--schedule", planar, "--t-end", "2000", "--dt", "10", NULL};
  bench_process(armsim, "planar N = 3, 2,000 s schedule stepping every 10 s", dir, c1, 2000, 14900);
  char *c2[] = {"--modules", "100", "--p1", "206.841", "--p2", "103.421", "--t-end", "10", "--dt", "1", NULL};
  bench_process(armsim, "planar N = 100, 10 s step response", dir, c2, 10, 30);
  char *c3[] = {"--modules", "200", "--p1", "206.841", "--p2", "103.421", "--t-end", "10", "--dt", "1", NULL};
  bench_process(armsim, "planar N = 200, 10 s step response", dir, c3, 10, 10);
  char *c4[] = {"--arm", "octarm", "--schedule", octarm, "--t-end", "600", "--dt", "10", NULL};
  bench_process(armsim, "Octarm VI 3 x 3, 600 s of random pressures every 10 s", dir, c4, 600, 3000);
  char *c5[] = {"--arm", "octarm", "--modules", "20", "--schedule", octarm, "--t-end", "20", "--dt", "10", NULL};
  bench_process(armsim, "Octarm VI 3 x 20, the first 20 s of that schedule", dir, c5, 20, 50);
  char *c6[] = {"--arm", "octarm", "--schedule", octarm, "--t-end", "600", "--dt", "0.1", NULL};
  char *c7[] = {"--arm", "octarm", "--schedule", octarm, "--t-end", "600", "--dt", "600", NULL};
  char *c8[] = {"--arm", "octarm", "--schedule", octarm, "--t-end", "600", "--dt", "0.1", "--format", "json", NULL};
  const double rows = bench_process(armsim, "Octarm VI 3 x 3, the same, a row every 0.1 s (6,000 rows)", dir, c6, 600, 3000);
  const double one = bench_process(armsim, "Octarm VI 3 x 3, the same, one row (--dt 600)", dir, c7, 600, 3000);
  const double js = bench_process(armsim, "Octarm VI 3 x 3, 6,000 rows as JSON", dir, c8, 600, 3000);
  printf("  6,000 rows cost %.2f (CSV) and %.2f (JSON) times the one-row run (target: within 1.1)\n", rows / one, js / one);
  /* a controller's rate as a schedule: pressures every 10 ms for 10 s (steps per change: bench controller) */
  char p10[600], o10[600];
  snprintf(p10, sizeof p10, "%s/planar_10ms.csv", dir);
  snprintf(o10, sizeof o10, "%s/octarm_10ms.csv", dir);
  write_schedule(p10, 2, pn, 10, 0.01);
  write_schedule(o10, 9, on, 10, 0.01);
  char *c9[] = {"--schedule", p10, "--t-end", "10", "--dt", "0.01", NULL};
  bench_process(armsim, "planar N = 3, pressures every 10 ms, 10 s (a row each)", dir, c9, 10, 0);
  char *c10[] = {"--arm", "octarm", "--schedule", o10, "--t-end", "10", "--dt", "0.01", NULL};
  bench_process(armsim, "Octarm VI 3 x 3, pressures every 10 ms, 10 s (a row each)", dir, c10, 10, 0);
  /* the arm in a world: Octarm VI between two walls 35 mm either side of its axis,
   * the first 60 s of the 600 s schedule (the 500x target) */
  char walls[600];
  snprintf(walls, sizeof walls, "%s/walls.json", dir);
  FILE *wf = fopen(walls, "w");
  if (wf) {
    fputs("{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.035, 0, 0], \"normal\": [-1, 0, 0]}, "
          "{\"type\": \"plane\", \"point\": [-0.035, 0, 0], \"normal\": [1, 0, 0]}]}", wf);
    fclose(wf);
    char *c11[] = {"--arm", "octarm", "--params", walls, "--schedule", octarm, "--t-end", "60", "--dt", "1", NULL};
    bench_process(armsim, "Octarm VI 3 x 3 between two walls, 60 s of that schedule", dir, c11, 60, 500);
    char *c12[] = {"--arm", "octarm", "--schedule", octarm, "--t-end", "60", "--dt", "1", NULL};
    bench_process(armsim, "Octarm VI 3 x 3, the same 60 s without them", dir, c12, 60, 0);
    char *c12v[] = {"--arm", "octarm", "--schedule", octarm, "--t-end", "60", "--dt", "1", "--set", "supply=valve", NULL};
    bench_process(armsim, "Octarm VI 3 x 3, the same 60 s, valve supply", dir, c12v, 60, 500);
  }
  /* the wall case: the wall world, its distal section pressed on the wall at a
   * new level every 10 s (p_3_2 in [275, 448] kPa, p_3_1 half-way, p_3_3 at p_atm: toward
   * +x), the proximal sections' pressures random below 200 kPa */
  char wsched[600];
  snprintf(wsched, sizeof wsched, "%s/wall_push.csv", dir);
  FILE *sf = fopen(wsched, "w");
  if (sf) {
    unsigned seed = 21;
    fputs("t,p_1_1,p_1_2,p_1_3,p_2_1,p_2_2,p_2_3,p_3_1,p_3_2,p_3_3\n", sf);
    for (int k = 0; k < 6; k++) {
      fprintf(sf, "%d", 10 * k);
      for (int i = 0; i < 6; i++) fprintf(sf, ",%.3f", 101.325 + 100.0 * rand_r(&seed) / RAND_MAX);
      const double p2 = 275 + 173.15 * rand_r(&seed) / RAND_MAX;
      fprintf(sf, ",%.3f,%.3f,101.325\n", 101.325 + 0.5 * (p2 - 101.325), p2);
    }
    fclose(sf);
    char *c13[] = {"--world", "data/worlds/wall_octarm.json", "--schedule", wsched, "--t-end", "60", "--dt", "1", NULL};
    bench_process(armsim, "Octarm VI 3 x 3 pushing on a wall (wall_octarm), 60 s, a level every 10 s", dir, c13, 60, 500);
  }
  char *c14[] = {"--world", "data/worlds/wrap_octarm.json", "--t-end", "20", "--dt", "0.1", NULL};
  bench_process(armsim, "Octarm VI 3 x 10 curling around a pole (wrap_octarm), 20 s", dir, c14, 20, 20);
  char cmd[700];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0) fprintf(stderr, "bench: could not remove %s\n", dir);
}

/* The contacts' cost: a right-hand side of Octarm VI against a wall it touches (at the
 * pressed steady state), against the same arm without the wall, per touching point;
 * and against the wall while it is out of reach (the quick bound's cost) */
static void bench_contact(void) {
  printf("== the contacts' cost per right-hand side (Octarm VI 3 x 3, 5 points a module)\n");
  for (int touching = 1; touching >= 0; touching--) {
    ArmParams p, bare;
    ArmError err = {0};
    arm_params_preset(&p, "consistent", &err);
    arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
    bare = p;
    char doc[200];
    snprintf(doc, sizeof doc, "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, %g, 0], \"normal\": [0, -1, 0]}]}",
             touching ? 0.03 : 0.5);
    arm_params_apply_json(&p, doc, 0, &err);
    ArmModel *m = arm_model_create(&p, &err), *m0 = arm_model_create(&bare, &err);
    if (!m || !m0) { fprintf(stderr, "bench: %s\n", err.message); return; }
    ArmData *d = arm_data_create(m), *d0 = arm_data_create(m0);
    double pr[ARM_MAX_PRESSURES], q[ARM_MAX_Q], qd[ARM_MAX_Q] = {0}, a[ARM_MAX_Q];
    for (int i = 0; i < m->np; i++) pr[i] = p.p_min;
    pr[7] = pr[8] = p.p_max; /* the distal section toward +y, into the wall */
    ArmEquilibrium info;
    if (arm_equilibrium(m, d, pr, NULL, q, &info, &err)) { fprintf(stderr, "bench: %s\n", err.message); return; }
    for (int i = 0; i < m->nq; i++) qd[i] = 0.01 * ((i * 7919) % 13 - 6);
    const int n = arm_contacts(m, d, q, qd, NULL, 0);
    double best = 1e30, best0 = 1e30;
    for (int r = 0; r < 5; r++) {
      double t0 = now_s();
      for (int k = 0; k < 20000; k++) arm_accel(m, d, q, qd, pr, a);
      best = fmin(best, (now_s() - t0) / 20000);
      t0 = now_s();
      for (int k = 0; k < 20000; k++) arm_accel(m0, d0, q, qd, pr, a);
      best0 = fmin(best0, (now_s() - t0) / 20000);
    }
    if (touching)
      printf("  %d points touching: %.2f us a right-hand side against %.2f us without the wall: %.3f us a point\n", n,
             1e6 * best, 1e6 * best0, n ? 1e6 * (best - best0) / n : NAN);
    else
      printf("  the wall out of reach: %.2f us against %.2f us (the bound's cost)\n", 1e6 * best, 1e6 * best0);
    arm_data_free(d);
    arm_data_free(d0);
    arm_model_free(m);
    arm_model_free(m0);
  }
}

/* Pressures changing every 10 ms, a controller's rate, in the library: planar N = 3 and
 * Octarm VI 3 x 3, 10 s of changes drawn as the schedules above, rtol 1e-6; real time
 * (best of 5), CVODE steps per change, and the tip's largest distance at the changes
 * from rtol 1e-10 */
static void bench_controller(void) {
  printf("== pressures changing every 10 ms (a controller's rate), 10 s, rtol 1e-6, best of 5\n");
  for (int arm = 0; arm < 2; arm++) {
    ArmParams p;
    ArmError err = {0};
    arm_params_preset(&p, "consistent", &err);
    if (arm) arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
    ArmModel *m = arm_model_create(&p, &err);
    if (!m) { fprintf(stderr, "bench: %s\n", err.message); return; }
    enum { CHANGES = 1000 };
    static double tips[2][CHANGES][3];
    double best = 1e30;
    long steps = 0;
    for (int r = 0; r < 6; r++) {
      ArmData *d = arm_data_create(m);
      d->newton = bench_newton;
      d->rtol = r < 5 ? 1e-6 : 1e-10;
      d->atol = r < 5 ? 1e-9 : 1e-13;
      unsigned seed = 99;
      long st_sum = 0;
      const double t0 = now_s();
      for (int k = 0; k < CHANGES; k++) {
        double pr[ARM_MAX_PRESSURES];
        for (int i = 0; i < m->np; i++) {
          seed = seed * 1103515245u + 12345u;
          pr[i] = 150 + 200 * ((seed >> 8) & 0xffff) / 65535.0;
        }
        arm_data_set_pressure_vector(d, pr, m->np, &err);
        if (arm_integrate(d, 0.01 * (k + 1))) { fprintf(stderr, "bench: %s\n", d->error); break; }
        ArmSolverStats st;
        arm_integrator_stats(d, &st);
        st_sum += st.steps;
        ArmSectionShape sh[ARM_MAX_SECTIONS];
        arm_section_shapes(m, d->q, sh);
        memcpy(tips[r < 5 ? 0 : 1][k], sh[m->nsec - 1].tip, sizeof tips[0][0]);
      }
      const double el = now_s() - t0;
      if (r < 5) best = fmin(best, el), steps = st_sum;
      arm_data_free(d);
    }
    double worst = 0;
    for (int k = 0; k < CHANGES; k++)
      worst = fmax(worst, hypot(hypot(tips[0][k][0] - tips[1][k][0], tips[0][k][1] - tips[1][k][1]), tips[0][k][2] - tips[1][k][2]));
    printf("  %-22s %9.1fx real time, %5.1f CVODE steps per change, tip within %.2g mm of rtol 1e-10\n",
           arm ? "Octarm VI 3 x 3" : "planar N = 3", 10 / best, (double)steps / CHANGES, 1e3 * worst);
    arm_model_free(m);
  }
}

/* --- where the steps go: which state component's error bounds each step --- */

typedef struct StepTally {
  const ArmModel *m;
  double t_change;            /* the last pressure step, s */
  long steps[2];              /* in the first second after a pressure step, and after */
  long by[2][2 * ARM_MAX_Q];  /* the steps whose largest weighted error was component i */
  double h_sum[2];
} StepTally;

static void tally_step(const ArmData *d, double t, double h, const double *werr, void *ctx) {
  StepTally *st = ctx;
  const int n2 = 2 * d->m->nq;
  int worst = 0;
  for (int i = 1; i < n2; i++)
    if (fabs(werr[i]) > fabs(werr[worst])) worst = i;
  const int w = t - st->t_change > 1.0;
  st->steps[w]++;
  st->by[w][worst]++;
  st->h_sum[w] += h;
}

/* a state component's name as the trajectory table has it */
static const char *component_name(const ArmModel *m, int i) {
  const int rate = i >= m->nq, qi = rate ? i - m->nq : i;
  for (int c = 0; c < m->view.ncoord; c++)
    if (m->view.coord[c].q == qi) return rate ? m->view.coord[c].rate : m->view.coord[c].name;
  return "?";
}

static void bench_where_steps_go(int octarm, int n) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_set_section_modules(&p, n);
  if (octarm) arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
  ArmModel *m = arm_model_create(&p, &err);
  if (!m) { fprintf(stderr, "bench: %s\n", err.message); return; }
  static StepTally st;
  memset(&st, 0, sizeof st);
  st.m = m;
  ArmData *d = arm_data_create(m);
  d->newton = bench_newton;
  d->on_step = tally_step;
  d->on_step_ctx = &st;
  unsigned seed = 12345;
  for (int k = 0; k < 6; k++) { /* the 60 s benchmark's schedule */
    double pr[ARM_MAX_PRESSURES];
    for (int i = 0; i < m->np; i++) {
      seed = seed * 1103515245u + 12345u;
      pr[i] = m->par.p_min + (m->par.p_max - m->par.p_min) * ((seed >> 8) & 0xffff) / 65535.0;
    }
    arm_data_set_pressure_vector(d, pr, m->np, &err);
    st.t_change = d->t;
    if (arm_integrate(d, 10.0 * (k + 1))) { fprintf(stderr, "bench: %s\n", d->error); break; }
  }
  printf("  %s, 60 s, a pressure step every 10 s: %ld steps in the first second after a step (%.0f%%, mean %.2g ms), "
         "%ld in the other 9 s (mean %.2g ms)\n", octarm ? "Octarm VI 3 x 3" : "planar", st.steps[0],
         100.0 * st.steps[0] / (st.steps[0] + st.steps[1]), 1e3 * st.h_sum[0] / (st.steps[0] ? st.steps[0] : 1), st.steps[1],
         1e3 * st.h_sum[1] / (st.steps[1] ? st.steps[1] : 1));
  for (int w = 0; w < 2; w++) {
    printf("    %s, the components whose error bounds the step:", w ? "after" : "first second");
    long total = 0, axial = 0;
    for (int i = 0; i < 2 * m->nq; i++) {
      total += st.by[w][i];
      const char *nm = component_name(m, i);
      if (nm[0] == 's') axial += st.by[w][i];
    }
    for (int shown = 0; shown < 5; shown++) {
      int best = -1;
      for (int i = 0; i < 2 * m->nq; i++)
        if (st.by[w][i] > 0 && (best < 0 || st.by[w][i] > st.by[w][best])) best = i;
      if (best < 0) break;
      printf(" %s %.0f%%", component_name(m, best), 100.0 * st.by[w][best] / (total ? total : 1));
      st.by[w][best] = -st.by[w][best]; /* shown */
    }
    printf("; axial (s, sdot) %.0f%%, bending %.0f%%\n", 100.0 * axial / (total ? total : 1),
           100.0 * (total - axial) / (total ? total : 1));
  }
  arm_data_free(d);
  arm_model_free(m);
}

static void step_header(const char *sundials) {
  printf("== model, planar arm: 10 s step response, 206.841/103.421 kPa, gravity on, rtol 1e-6, best of 5 (%s)\n"
         "   real time | tip vs rtol 1e-10 | per simulated s: steps, right-hand sides, Newton matrices, "
         "factorizations, linear solves, error test and Newton convergence failures | time in (timed inside a sixth run): rhs, Newton matrices, LU, "
         "solves, CVODE's own (that run's time / the best) | us per: rhs, matrix, LU, solve\n", sundials);
}

int main(int argc, char **argv) {
  setvbuf(stdout, NULL, _IOLBF, 0);
  /* hundreds of streams need hundreds of descriptors (the server raises its own) */
  struct rlimit rl;
  if (getrlimit(RLIMIT_NOFILE, &rl) == 0) {
    rl.rlim_cur = rl.rlim_max;
    setrlimit(RLIMIT_NOFILE, &rl);
  }
  char sundials[128];
  arm_sundials_build(sundials, (int)sizeof sundials);
  const int ns[] = {3, 10, 30, 100, 200};
  const char *armsim = "build/armsim";
  if (argc > 2 && !strcmp(argv[1], "--armsim")) {
    armsim = argv[2];
    argc -= 2;
    argv += 2;
  }
  if (argc > 2 && !strcmp(argv[1], "--newton")) {
    bench_newton = !strcmp(argv[2], "dense") ? ARM_NEWTON_DENSE : !strcmp(argv[2], "chain") ? ARM_NEWTON_CHAIN : ARM_NEWTON_AUTO;
    argc -= 2;
    argv += 2;
  }
  if (argc > 1 && !strcmp(argv[1], "server")) {
    bench_server(armsim);
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "streams")) { /* streams [N...]: the SSE row alone, or those counts */
    int given[16], ngiven = 0;
    for (int i = 2; i < argc && ngiven < 16; i++) given[ngiven++] = atoi(argv[i]);
    curl_global_init(CURL_GLOBAL_DEFAULT);
    bench_streams(armsim, given, ngiven);
    curl_global_cleanup();
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "octarm")) { /* octarm [N]: both figures, or one N */
    if (argc > 2) bench_octarm(atoi(argv[2]), argc > 3 && !strcmp(argv[3], "valve"));
    else {
      bench_octarm(3, 0);
      bench_octarm(3, 1);
      bench_octarm(20, 0);
    }
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "track")) { /* the closed loop on both supplies */
    bench_track(0);
    bench_track(1);
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "processes")) { /* the workloads, whole processes */
    bench_processes(armsim);
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "batch")) {
    bench_batch(armsim);
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "controller")) {
    bench_controller();
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "contact")) {
    bench_contact();
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "steps")) { /* steps [N]: where the steps go */
    printf("== where the steps go: the state component with the largest weighted local error at each step\n");
    bench_where_steps_go(1, 3);
    bench_where_steps_go(0, argc > 2 ? atoi(argv[2]) : 30);
    return 0;
  }
  if (argc > 1 && strcmp(argv[1], "startup")) { /* one N from the command line */
    step_header(sundials);
    bench_step_response(atoi(argv[1]));
    return 0;
  }
  if (argc > 1 && !strcmp(argv[1], "startup")) {
    bench_startup(armsim);
    return 0;
  }
  bench_startup(armsim);
  bench_processes(armsim);
  bench_controller();
  bench_contact();
  step_header(sundials);
  for (int i = 0; i < 5; i++) bench_step_response(ns[i]);
  bench_octarm(3, 0);
  bench_octarm(3, 1);
  bench_octarm(20, 0);
  bench_track(0);
  bench_track(1);
  bench_render();
  bench_batch(armsim);
  bench_server(armsim);
  return 0;
}
