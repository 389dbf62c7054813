/* make bench: real-time factors of the model (simulated seconds per wall second).
 * Benchmarks measure; they assert nothing. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <pthread.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "model/model.h"
#include "render/png.h"
#include "render/render.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* a 10 s step response at 206.841/103.421 kPa, gravity on, rtol 1e-6 */
static void bench_step_response(int n) {
  ArmParams p;
  char err[ARM_ERR_SZ];
  arm_params_preset(&p, "consistent", err, sizeof err);
  p.modules = n;
  ArmModel *m = arm_model_create(&p, err, sizeof err);
  if (!m) { fprintf(stderr, "bench: %s\n", err); return; }
  const double t_end = 10.0;
  double best = 1e30;
  ArmSolverStats st = {0};
  int reps = n <= 10 ? 20 : (n <= 30 ? 3 : 1);
  for (int r = 0; r < reps; r++) {
    ArmData *d = arm_data_create(m);
    d->rtol = 1e-6;
    arm_data_set_pressures(d, 206.841, 103.421, err, sizeof err);
    double t0 = now_s();
    int rc = arm_integrate(d, t_end);
    double el = now_s() - t0;
    if (rc) { fprintf(stderr, "bench: %s\n", d->error); arm_data_free(d); break; }
    if (el < best) best = el;
    arm_integrator_stats(d, &st);
    arm_data_free(d);
  }
  printf("step response N=%-4d  %9.1fx real time  (%.4f s wall for %.0f s; steps %ld, rhs %ld, "
         "jac %ld, setups %ld, newton %ld)\n", n, t_end / best, best, t_end, st.steps,
         st.rhs_evals, st.jac_evals, st.lin_setups, st.newton_iters);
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
  char err[ARM_ERR_SZ];
  ArmRenderer *r = arm_renderer_create(3, err, sizeof err);
  if (!r) { fprintf(stderr, "bench: %s\n", err); return NULL; }
  ArmCamera cam;
  arm_camera_default(&cam, 640, 480);
  ArmPngBuffer png = {0};
  ArmFrameOptions fo = {job->samples, 1, 0};
  arm_render(r, bench_model, states[0], 344.735, 137.894, &cam, &fo, err, sizeof err); /* warm */
  int frames = 0;
  double t0 = now_s(), el;
  do {
    fo.t = 0.05 * (frames % NSTATES);
    arm_render(r, bench_model, states[frames % NSTATES], 344.735, 137.894, &cam, &fo, err, sizeof err);
    if (job->encode) arm_png_encode(r->rgba, 640, 480, ARM_PNG_FAST, &png, err, sizeof err);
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
  char err[ARM_ERR_SZ];
  arm_params_preset(&p, "consistent", err, sizeof err);
  arm_params_resolve(&p, err, sizeof err);
  bench_model = arm_model_create(&p, err, sizeof err);
  ArmData *d = arm_data_create(bench_model);
  arm_data_set_pressures(d, 344.735, 137.894, err, sizeof err);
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
        ArmRenderer *r = arm_renderer_create(3, err, sizeof err);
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

int main(int argc, char **argv) {
  setvbuf(stdout, NULL, _IOLBF, 0);
  printf("== model: 10 s step response, 206.841/103.421 kPa, gravity on, rtol 1e-6 "
         "(best of several runs)\n");
  const int ns[] = {3, 10, 30, 100};
  if (argc > 1) { /* one N from the command line */
    bench_step_response(atoi(argv[1]));
    return 0;
  }
  for (int i = 0; i < 4; i++) bench_step_response(ns[i]);
  bench_render();
  return 0;
}
