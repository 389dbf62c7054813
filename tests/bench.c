/* make bench: real-time factors of the model (simulated seconds per wall second).
 * Benchmarks measure; they assert nothing. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "model/model.h"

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
  return 0;
}
