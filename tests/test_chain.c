/* The chain's algorithms against each other (chain.h): the articulated bodies against
 * the composite-inertia mass matrix solved densely, at every size the issue names and
 * every switch combination, and which side's rounding is the larger. */
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "model/damping.h"
#include "model/linalg.h"
#include "model/params_io.h"
#include "model/joint.h"
#include "model/chain.h"
#include "model/sundials.h"

static unsigned rng = 4242;
static double urand(double lo, double hi) { /* deterministic, so failures repeat */
  rng = rng * 1103515245u + 12345u;
  return lo + (hi - lo) * ((rng >> 8) & 0xffffff) / (double)0xffffff;
}

/* x = M^-1 f in long double (Cholesky on the same M and f, 64-bit mantissa): the
 * solution of the double M and f that both sides approximate */
static void solve_long(const double *M, const double *f, int n, long double *x) {
  long double *L = malloc(sizeof *L * (size_t)n * n);
  for (int i = 0; i < n * n; i++) L[i] = M[i];
  for (int j = 0; j < n; j++) {
    long double d = L[j * n + j];
    for (int k = 0; k < j; k++) d -= L[j * n + k] * L[j * n + k];
    d = sqrtl(d);
    L[j * n + j] = d;
    for (int i = j + 1; i < n; i++) {
      long double e = L[i * n + j];
      for (int k = 0; k < j; k++) e -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = e / d;
    }
  }
  for (int i = 0; i < n; i++) { /* L y = f, then L^T x = y */
    long double e = f[i];
    for (int k = 0; k < i; k++) e -= L[i * n + k] * x[k];
    x[i] = e / L[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    long double e = x[i];
    for (int k = i + 1; k < n; k++) e -= L[k * n + i] * x[k];
    x[i] = e / L[i * n + i];
  }
  free(L);
}

/* The modules' own springs and dampers and the factored M + gamma C + gamma^2 K
 * (chain.h). K and C against differences of those forces (they are linear in q and
 * qd, so a difference has rounding error only: ~1e-16 f / h of K, h = 1e-4 gives 1e-10
 * of the largest, held to 1e-8); the factor's solve of a random right-hand side against
 * the dense Cholesky solve of M plus the blocks, at gamma 1e-3 s (a typical step).
 * The solve's worst difference of the largest value into *worst. */
static void newton_matrix(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                          const double *pr, double *M, double *x, double *worst_out) {
  const int nq = m->nq, n = m->n;
  double *K = malloc(sizeof(double) * 18 * (size_t)n), *C = K + 9 * (size_t)n;
  double *f0 = malloc(sizeof(double) * 4 * (size_t)nq), *f1 = f0 + nq, *qq = f1 + nq, *dense = qq + nq;
  arm_module_stiffness(m, pr, K, C);
  /* K, C against differences of the springs and the dampers */
  double kworst = 0, kbig = 0;
  for (int k = 0; k < n; k++)
    for (int i = 0; i < 9; i++) kbig = fmax(kbig, fmax(fabs(K[9 * k + i]), fabs(C[9 * k + i])));
  for (int part = 0; part < 2; part++)
    for (int j = 0; j < nq; j++) {
      const int parts = part ? ARM_F_DAMPERS : ARM_F_SPRINGS;
      memcpy(qq, part ? qd : q, sizeof(double) * (size_t)nq);
      const double h = 1e-4;
      arm_forces(m, d, part ? q : qq, part ? qq : qd, NULL, pr, parts, f0);
      qq[j] += h;
      arm_forces(m, d, part ? q : qq, part ? qq : qd, NULL, pr, parts, f1);
      for (int i = 0; i < nq; i++) {
        int ki = -1;
        for (int k = 0; k < n; k++)
          if (i >= m->qadr[k] && i < m->qadr[k] + m->nv[k]) ki = k;
        const int r = i - m->qadr[ki], c = j - m->qadr[ki];
        const double *B = part ? C : K;
        const double want = c >= 0 && c < m->nv[ki] ? B[9 * ki + 3 * r + c] : 0;
        kworst = fmax(kworst, fabs(-(f1[i] - f0[i]) / h - want));
      }
    }
  CHECK(kworst < 1e-8 * kbig);
  const double gamma = 1e-3;
  double *B = malloc(sizeof(double) * 9 * (size_t)n);
  for (int i = 0; i < 9 * n; i++) B[i] = gamma * C[i] + gamma * gamma * K[i];
  void *F = malloc(arm_mass_factor_size(m));
  CHECK(arm_mass_factor(m, d, q, B, F) == 0);
  arm_mass(m, d, q, M);
  for (int k = 0; k < n; k++)
    for (int r = 0; r < m->nv[k]; r++)
      for (int c = 0; c < m->nv[k]; c++) M[(size_t)(m->qadr[k] + r) * nq + m->qadr[k] + c] += B[9 * k + 3 * r + c];
  for (int i = 0; i < nq; i++) x[i] = dense[i] = urand(-1, 1);
  arm_mass_solve(m, F, x);
  CHECK(arm_cholesky_solve(M, nq, dense) == 0);
  double worst = 0, big = 0;
  for (int i = 0; i < nq; i++) big = fmax(big, fabs(dense[i]));
  for (int i = 0; i < nq; i++) worst = fmax(worst, fabs(x[i] - dense[i]) / big);
  free(F);
  free(B);
  free(f0);
  free(K);
  *worst_out = fmax(*worst_out, worst);
}

/* one arm: every switch combination, random states; the worst differences (of the
 * largest acceleration) between the two routes and of each against the long-double
 * solve */
static void compare(ArmKind arm, int modules, const char *label) {
  double worst = 0, worst_aba = 0, worst_dense = 0, worst_newton = 0;
  for (int sw = 0; sw < 8; sw++) {
    ArmParams p;
    ArmError err = {0};
    arm_params_preset(&p, "consistent", &err);
    arm_params_set_section_modules(&p, modules);
    if (arm != ARM_ARM_PLANAR) arm_params_set_arm(&p, arm, 3, &err);
    /* the switches are the chain's, whatever the arm; dampers given, so that no search
     * runs (the dynamics are what is compared) */
    p.kinematics = sw & 1 ? ARM_KIN_ARC : ARM_KIN_PAPER;
    p.actuation = sw & 2 ? ARM_ACT_WORK : ARM_ACT_PAPER;
    p.rotation = sw & 4 ? ARM_ROT_ABS : ARM_ROT_PAPER;
    p.gravity_vector[0] = arm == ARM_ARM_PLANAR ? 0 : 2.5; /* a tilted gravity on the spatial arm */
    for (int j = 0; j < p.nsections; j++) p.sections[j].bending_damping_ratio = 0;
    ArmModel *m = arm_model_create(&p, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    const int nq = m->nq;
    double *M = malloc(sizeof(double) * (size_t)nq * nq), *q = malloc(sizeof(double) * 5 * (size_t)nq);
    double *qd = q + nq, *aba = qd + nq, *f = aba + nq, *dense = f + nq;
    long double *x = malloc(sizeof *x * (size_t)nq);
    double pr[ARM_MAX_PRESSURES];
    for (int trial = 0; trial < 3; trial++) {
      for (int i = 0; i < m->np; i++) pr[i] = urand(101.325, 448.15);
      arm_rest_state(m, q);
      /* bends of up to 1 rad over the arm, whatever N: a module's share of it */
      const double bend = 1.0 / m->n;
      for (int k = 0; k < m->n; k++) {
        double *qk = q + m->qadr[k], *qdk = qd + m->qadr[k];
        qk[0] *= urand(0.8, 1.3);
        qdk[0] = urand(-0.3, 0.3) * qk[0];
        for (int c = 1; c < m->nv[k]; c++) qk[c] = urand(-bend, bend) * (1 + 3 * urand(0, 1)), qdk[c] = urand(-2, 2);
      }
      CHECK(arm_accel(m, d, q, qd, pr, aba) == 0);
      arm_forces(m, d, q, qd, NULL, pr, ARM_F_ALL, f);
      arm_mass(m, d, q, M);
      solve_long(M, f, nq, x);
      memcpy(dense, f, sizeof(double) * (size_t)nq);
      double *F = malloc(sizeof(double) * (size_t)nq * nq);
      memcpy(F, M, sizeof(double) * (size_t)nq * nq);
      CHECK(arm_cholesky_solve(F, nq, dense) == 0);
      free(F);
      double big = 0;
      for (int i = 0; i < nq; i++) big = fmax(big, fabs((double)x[i]));
      for (int i = 0; i < nq; i++) {
        worst = fmax(worst, fabs(aba[i] - dense[i]) / big);
        worst_aba = fmax(worst_aba, (double)fabsl(aba[i] - x[i]) / big);
        worst_dense = fmax(worst_dense, (double)fabsl(dense[i] - x[i]) / big);
      }
      newton_matrix(m, d, q, qd, pr, M, f, &worst_newton);
    }
    free(x);
    free(q);
    free(M);
    arm_data_free(d);
    arm_model_free(m);
  }
  printf("  %-22s articulated vs dense %.2g; against the long-double solve: articulated %.2g, dense %.2g\n",
         label, worst, worst_aba, worst_dense);
  /* Both sides round. Measured (this machine, every switch set): at N = 3 both within
   * 1e-13 of the long-double solve; from N = 30 on the dense solve's error is the larger
   * (planar N = 200: dense 6e-10, articulated 2e-10; Octarm 3 x 20: 7e-10 and 5e-10),
   * growing about as M's conditioning. 1e-8 is the bound, 15 times the worst. */
  CHECK(worst < 1e-8);
  /* the factored Newton matrix against the dense solve of the same matrix: the same
   * rounding as the accelerations' (the matrix is M plus well-conditioned blocks) */
  printf("  %-22s Newton matrix M + gamma C + gamma^2 K factored by the articulated pass vs dense %.2g\n",
         label, worst_newton);
  CHECK(worst_newton < 1e-8);
}

static void test_articulated_at_every_size(void) {
  static const int ns[4] = {3, 30, 100, 200};
  char label[48];
  for (int k = 0; k < 4; k++) {
    snprintf(label, sizeof label, "planar N = %d:", ns[k]);
    compare(ARM_ARM_PLANAR, ns[k], label);
  }
  compare(ARM_ARM_OCTARM, 3, "Octarm VI 3 x 3:");
  compare(ARM_ARM_OCTARM, 20, "Octarm VI 3 x 20:");
}

/* An arm in its x-z plane has passes of its own (three-component vectors, the plane's
 * module map): against the spatial ones on the same arm. The maps: the plane's closed
 * forms against the spatial map's jets at by = 0, for both maps and random (s, b, sd,
 * bd). The passes: a planar arm's accelerations and inverse dynamics with its model's
 * dim 3 against the same model run through the six-component passes. */
static void test_planar_passes_are_the_spatial_ones(void) {
  double worst_map = 0;
  for (int map = 0; map < 2; map++)
    for (int trial = 0; trial < 50; trial++) {
      const double q[3] = {urand(0.05, 0.2), urand(-2, 2), 0}, qd[3] = {urand(-1, 1), urand(-5, 5), 0};
      ArmJointPlane pl;
      ArmJoint sp;
      arm_joint_plane((ArmModuleMap)map, q, qd, &pl);
      arm_arc_spatial_(q, qd, sp.p, sp.R, sp.Jp, sp.Jw, sp.bp, sp.ba);
      if (map == ARM_MAP_STRAIGHT) { /* the straight map: the same turn, the tip up the axis */
        memset(sp.p, 0, sizeof sp.p), memset(sp.bp, 0, sizeof sp.bp);
        for (int i = 0; i < 9; i++) sp.Jp[i] = i == 6;
        sp.p[2] = q[0];
      }
      const double pairs[][2] = {{pl.x, sp.p[0]},   {pl.z, sp.p[2]},    {pl.c, sp.R[0]},  {pl.s, sp.R[2]},
                                 {-pl.s, sp.R[6]},  {pl.c, sp.R[8]},    {pl.xs, sp.Jp[0]}, {pl.xb, sp.Jp[1]},
                                 {pl.zs, sp.Jp[6]}, {pl.zb, sp.Jp[7]},  {pl.bx, sp.bp[0]}, {pl.bz, sp.bp[2]},
                                 {1, sp.Jw[4]},     {0, sp.Jw[1]},      {0, sp.Jw[7]},     {0, sp.ba[0]},
                                 {0, sp.ba[1]},     {0, sp.ba[2]},      {0, sp.p[1]},      {0, sp.bp[1]}};
      for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++)
        worst_map = fmax(worst_map, fabs(pairs[i][0] - pairs[i][1]) / (1 + fabs(pairs[i][0])));
    }
  double worst = 0;
  for (int sw = 0; sw < 8; sw++) {
    ArmParams p;
    ArmError err = {0};
    arm_params_preset(&p, "consistent", &err);
    arm_params_set_section_modules(&p, 7);
    p.kinematics = sw & 1 ? ARM_KIN_ARC : ARM_KIN_PAPER;
    p.actuation = sw & 2 ? ARM_ACT_WORK : ARM_ACT_PAPER;
    p.rotation = sw & 4 ? ARM_ROT_ABS : ARM_ROT_PAPER;
    p.sections[0].bending_damping_ratio = 0;
    ArmModel *m = arm_model_create(&p, &err);
    CHECK(m && m->dim == 3);
    if (!m) return;
    ArmModel *m6 = malloc(sizeof *m6);
    *m6 = *m;
    m6->dim = 6; /* the same arm through the six-component passes */
    ArmData *d = arm_data_create(m), *d6 = arm_data_create(m6);
    double q[ARM_MAX_Q], qd[ARM_MAX_Q], a3[ARM_MAX_Q], a6[ARM_MAX_Q], r3[ARM_MAX_Q], r6[ARM_MAX_Q];
    const double pr[2] = {urand(101.325, 448.15), urand(101.325, 448.15)};
    arm_rest_state(m, q);
    for (int i = 0; i < m->nq; i++) qd[i] = urand(-1, 1), q[i] += i % 2 ? urand(-0.4, 0.4) : 0;
    CHECK(arm_accel(m, d, q, qd, pr, a3) == 0 && arm_accel(m6, d6, q, qd, pr, a6) == 0);
    arm_inverse_dynamics(m, d, q, qd, a3, pr, r3);
    arm_inverse_dynamics(m6, d6, q, qd, a3, pr, r6);
    double big = 0;
    for (int i = 0; i < m->nq; i++) big = fmax(big, fabs(a3[i]));
    for (int i = 0; i < m->nq; i++)
      worst = fmax(worst, fabs(a3[i] - a6[i]) / big);
    double rworst = 0; /* the residual of a3 in both: rounding of the forces, about eps of them */
    for (int i = 0; i < m->nq; i++) rworst = fmax(rworst, fabs(r3[i] - r6[i]));
    double fbig = 0, f[ARM_MAX_Q];
    arm_forces(m, d, q, qd, NULL, pr, ARM_F_ALL, f);
    for (int i = 0; i < m->nq; i++) fbig = fmax(fbig, fabs(f[i]));
    worst = fmax(worst, rworst / fbig);
    arm_data_free(d6);
    arm_data_free(d);
    free(m6);
    arm_model_free(m);
  }
  if (getenv("ARMSIM_TEST_VERBOSE"))
    printf("  maps: worst %.2g; passes: accelerations and inverse dynamics within %.2g\n", worst_map, worst);
  /* the maps: the plane's closed forms and the spatial map's jets round differently,
   * measured 1.4e-14; the passes measured identical to the last bit (the six-component
   * sums add exact zeros to the same terms in the same order), held to 1e-11 so that a
   * compiler contracting them differently does not fail the suite */
  CHECK(worst_map < 1e-12);
  CHECK(worst < 1e-11);
}

/* One step response with a pressure step at 0.5 s, to 1.5 s: the tip (3) and the
 * counts summed over both starts */
static void step_run(const ArmModel *m, ArmNewton newton, double rtol, double *tip, long *steps,
                     long *iters, long *fails) {
  ArmError err = {0};
  ArmData *d = arm_data_create(m);
  d->newton = newton;
  d->rtol = rtol;
  d->atol = rtol * 1e-3;
  double pr[ARM_MAX_PRESSURES];
  *steps = *iters = *fails = 0;
  for (int leg = 0; leg < 2; leg++) {
    for (int i = 0; i < m->np; i++) pr[i] = i % 3 == leg ? 300 + 50 * leg : 150 - 30 * leg;
    CHECK(arm_data_set_pressure_vector(d, pr, m->np, &err) == 0);
    CHECK(arm_integrate(d, leg ? 1.5 : 0.5) == 0);
    ArmSolverStats st;
    arm_integrator_stats(d, &st);
    *steps += st.steps, *iters += st.newton_iters, *fails += st.conv_fails;
  }
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, d->q, sh);
  memcpy(tip, sh[m->nsec - 1].tip, 3 * sizeof *tip);
  arm_data_free(d);
}

/* The integrator on the chain's Newton matrix against the dense exact one: planar N =
 * 30 and Octarm VI 3 x 3. At rtol 1e-8 the two take different paths to the same
 * solution: the tips agree to the tolerance's error (measured 1e-10 and 1e-9 m; held
 * to 1e-8 m). At rtol 1e-6, where the steps are long against the axial modes, the
 * chain's matrix, which leaves out only slow terms, converges about as fast as the
 * exact one, in as many steps: measured 1.4-1.5 iterations a step, no convergence
 * failure, 1,578 steps against the dense one's 1,651 at planar N = 30 (held to 2, 1
 * failure in 200 steps, 1.3 times the steps); a matrix without its spring blocks takes
 * 4,190 steps with 55 failures there, one without its dampers' term more iterations. */
static void test_newton_chain_against_dense(void) {
  for (int arm = 0; arm < 2; arm++) {
    ArmParams p;
    ArmError err = {0};
    arm_params_preset(&p, "consistent", &err);
    arm_params_set_section_modules(&p, arm ? 3 : 30);
    if (arm) arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
    for (int j = 0; j < p.nsections; j++) p.sections[j].bending_damping_ratio = 0.5; /* quick to find */
    ArmModel *m = arm_model_create(&p, &err);
    CHECK(m);
    double tip[2][3], loose[3];
    long steps[4], iters[4], fails[4];
    step_run(m, ARM_NEWTON_CHAIN, 1e-8, tip[0], &steps[0], &iters[0], &fails[0]);
    step_run(m, ARM_NEWTON_DENSE, 1e-8, tip[1], &steps[1], &iters[1], &fails[1]);
    step_run(m, ARM_NEWTON_CHAIN, 1e-6, loose, &steps[2], &iters[2], &fails[2]);
    step_run(m, ARM_NEWTON_DENSE, 1e-6, loose, &steps[3], &iters[3], &fails[3]);
    const double dist = hypot(hypot(tip[0][0] - tip[1][0], tip[0][1] - tip[1][1]), tip[0][2] - tip[1][2]);
    if (getenv("ARMSIM_TEST_VERBOSE"))
      printf("  %s: tips %.2g m apart; Newton iterations a step: chain %.2f, dense %.2f; at rtol 1e-6 %.2f, "
             "%ld convergence failures in %ld steps (dense %ld)\n", arm ? "Octarm 3 x 3" : "planar N = 30", dist,
             (double)iters[0] / steps[0], (double)iters[1] / steps[1], (double)iters[2] / steps[2], fails[2], steps[2],
             steps[3]);
    CHECK(dist < 1e-8);
    CHECK(iters[0] < 2 * steps[0] && iters[2] < 2 * steps[2]);
    CHECK(200 * fails[2] < steps[2]);
    CHECK(steps[2] < 1.3 * steps[3]);
    arm_model_free(m);
  }
}

/* The step observer (ArmData.on_step): one call per CVODE step, at increasing times
 * ending at or past the integration's end, whose step sizes add up to the time
 * covered; the weighted local errors are CVODE's own test quantity, so their RMS norm
 * passes the error test (at most 1) on every accepted step, and the state at the end is
 * the one arm_integrate gives without it (the interpolant at t_end either way: to the
 * rounding of the same steps, measured identical) */
typedef struct { long calls; double t_last, h_sum, worst_norm; int ordered; int n2; } StepLog;
static void log_step(const ArmData *d, double t, double h, const double *werr, void *ctx) {
  StepLog *l = ctx;
  (void)d;
  double s = 0;
  for (int i = 0; i < l->n2; i++) s += werr[i] * werr[i];
  l->worst_norm = fmax(l->worst_norm, sqrt(s / l->n2));
  if (!(t > l->t_last)) l->ordered = 0;
  l->t_last = t;
  l->h_sum += h;
  l->calls++;
}

static void test_step_observer(void) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m), *plain = arm_data_create(m);
  StepLog l = {0, 0, 0, 0, 1, 2 * m->nq};
  d->on_step = log_step;
  d->on_step_ctx = &l;
  CHECK(arm_data_set_pressures(d, 300, 150, &err) == 0 && arm_data_set_pressures(plain, 300, 150, &err) == 0);
  CHECK(arm_integrate(d, 1.0) == 0 && arm_integrate(plain, 1.0) == 0);
  ArmSolverStats st;
  arm_integrator_stats(d, &st);
  CHECK(l.calls == st.steps && l.ordered && l.t_last >= 1.0);
  CHECK(fabs(l.h_sum - l.t_last) < 1e-12);
  CHECK(l.worst_norm <= 1.0 && l.worst_norm > 1e-3);
  for (int i = 0; i < m->nq; i++) CHECK(d->q[i] == plain->q[i] && d->qd[i] == plain->qd[i]);
  arm_data_free(d);
  arm_data_free(plain);
  arm_model_free(m);
}

const TestCase chain_tests[] = {
    {"chain: articulated bodies = dense M^-1 f at every size, every switch set", test_articulated_at_every_size},
    {"chain: the integrator on the chain's Newton matrix = on the dense one", test_newton_chain_against_dense},
    {"chain: where the steps go: the step observer", test_step_observer},
    {"chain: an arm in its plane: the planar passes and map = the spatial ones", test_planar_passes_are_the_spatial_ones},
    {NULL, NULL},
};
