/* The arm in a world: loads on its modules (ArmData.loads, the document's `loads`, the
 * CLI's --tip-force and --load): their generalized forces against the virtual work of
 * finite displacements, the steady state as the stationary point of V - W, the small-load
 * compliance J K^-1 J^T F, the articulated pass with them, and what is refused. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "harness.h"
#include "model/equilibrium.h"
#include "model/linalg.h"
#include "model/model.h"
#include "model/params_io.h"
#include "model/schedule.h"
#include "model/joint.h"

#define PA 101.325

static double urand(double lo, double hi) { return lo + (hi - lo) * (rand() / (double)RAND_MAX); }

/* the planar arm (N = 3) or Octarm VI (3 x 3, gravity tilted) of the consistent preset */
static ArmModel *arm_of(int octarm, ArmError *err) {
  ArmParams p;
  arm_params_preset(&p, "consistent", err);
  if (octarm) {
    arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, err);
    p.gravity_vector[0] = 3.0, p.gravity_vector[1] = -2.0, p.gravity_vector[2] = 9.0; /* m/s^2 */
  }
  return arm_model_create(&p, err);
}

/* two loads: a world force and torque at module 2, a follower force and torque at the
 * tip (the planar arm's in its x-z plane) */
static int two_loads(int octarm, ArmLoad *l) {
  memset(l, 0, 2 * sizeof *l);
  l[0].module = 2;
  l[0].force[0] = 1.0, l[0].force[2] = -0.5;  /* N */
  l[0].torque[1] = 0.2;                       /* N m */
  l[1].module = 0;
  l[1].local = 1;
  l[1].force[0] = 0.3, l[1].force[2] = 0.4;
  l[1].torque[1] = -0.1;
  if (octarm) {
    l[0].force[1] = 0.7, l[0].torque[0] = 0.1, l[0].torque[2] = -0.05;
    l[1].force[1] = -0.2, l[1].torque[0] = 0.03, l[1].torque[2] = 0.08;
  }
  return 2;
}

static void random_state(const ArmModel *m, double *q, double *qd, double *p) {
  for (int i = 0; i < m->np; i++) p[i] = urand(PA, 448);
  for (int k = 0; k < m->n; k++) {
    double *qk = q + m->qadr[k];
    qk[0] = urand(0.08, 0.15);
    for (int c = 1; c < m->nv[k]; c++) qk[c] = urand(-0.9, 0.9);
    if (qd)
      for (int c = 0; c < m->nv[k]; c++) qd[m->qadr[k] + c] = urand(-2, 2);
  }
}

/* The loads' generalized forces are their virtual work: Q_i = F . dP_k/dq_i + tau .
 * omega_k,i, with dP/dq and omega (the vee of dR/dq_i R^T) by central differences of
 * the frames (h = 1e-6: truncation ~1e-12, rounding ~1e-10 of the largest), the
 * follower loads turned by the tip frame at q */
static void test_loads_virtual_work(void) {
  ArmError err = {0};
  srand(41);
  for (int octarm = 0; octarm < 2; octarm++) {
    ArmModel *m = arm_of(octarm, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    ArmLoad l[2];
    CHECK(arm_data_set_loads(d, l, two_loads(octarm, l), &err) == 0);
    const int nq = m->nq, n = m->n;
    double q[ARM_MAX_Q], p[ARM_MAX_PRESSURES], f[ARM_MAX_Q], P0[3 * ARM_MAX_MODULES], R0[9 * ARM_MAX_MODULES],
        Pp[3 * ARM_MAX_MODULES], Rp[9 * ARM_MAX_MODULES], Pm[3 * ARM_MAX_MODULES], Rm[9 * ARM_MAX_MODULES];
    double worst = 0, scale = 0;
    for (int trial = 0; trial < 5; trial++) {
      random_state(m, q, NULL, p);
      arm_forces(m, d, q, NULL, NULL, p, ARM_F_LOADS, f);
      arm_frames(m, d, q, P0, R0);
      for (int i = 0; i < nq; i++) {
        const double keep = q[i], h = 1e-6;
        q[i] = keep + h;
        arm_frames(m, d, q, Pp, Rp);
        q[i] = keep - h;
        arm_frames(m, d, q, Pm, Rm);
        q[i] = keep;
        double Q = 0;
        for (int j = 0; j < 2; j++) {
          const int k = l[j].module ? l[j].module - 1 : n - 1;
          const double *R = R0 + 9 * k;
          double F[3], T[3], W[9], w[3];
          for (int r = 0; r < 3; r++) {
            F[r] = l[j].local ? R[3 * r] * l[j].force[0] + R[3 * r + 1] * l[j].force[1] + R[3 * r + 2] * l[j].force[2]
                              : l[j].force[r];
            T[r] = l[j].local ? R[3 * r] * l[j].torque[0] + R[3 * r + 1] * l[j].torque[1] + R[3 * r + 2] * l[j].torque[2]
                              : l[j].torque[r];
          }
          for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) {
              double e = 0;
              for (int s = 0; s < 3; s++) e += (Rp[9 * k + 3 * r + s] - Rm[9 * k + 3 * r + s]) / (2 * h) * R[3 * c + s];
              W[3 * r + c] = e;
            }
          w[0] = 0.5 * (W[7] - W[5]), w[1] = 0.5 * (W[2] - W[6]), w[2] = 0.5 * (W[3] - W[1]);
          for (int r = 0; r < 3; r++) Q += F[r] * (Pp[3 * k + r] - Pm[3 * k + r]) / (2 * h) + T[r] * w[r];
        }
        worst = fmax(worst, fabs(f[i] - Q));
        scale = fmax(scale, fabs(Q));
      }
    }
    printf("  %s: the loads' generalized forces within %.2g of their virtual work (largest %.3g)\n",
           octarm ? "Octarm VI 3 x 3" : "planar N = 3", worst, scale);
    CHECK(scale > 0.05 && worst < 1e-7 * scale);
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* the tip's position at q */
static void tip_at(const ArmModel *m, ArmData *d, const double *q, double *tip) {
  double P[3 * ARM_MAX_MODULES];
  arm_frames(m, d, q, P, NULL);
  memcpy(tip, P + 3 * (m->n - 1), 3 * sizeof *tip);
}

/* The steady state under world forces is the stationary point of V - W_p - sum F . P_k
 * (the springs' and gravity's potential, the pressures' work, the loads'): its
 * gradient by central differences is 0 to 1e-7 of the springs' forces (KINSOL stops at
 * 1e-11 N). A small tip force moves the tip by J K^-1 J^T F from the stiffness K and the
 * tip's Jacobian J at the unloaded steady state (by differences): the difference is of
 * second order in F (measured 5e-4 of the displacement at 1-2 mN; held to 3e-3) and
 * halves as F does. */
static void test_loads_steady_state(void) {
  ArmError err = {0};
  for (int octarm = 0; octarm < 2; octarm++) {
    ArmModel *m = arm_of(octarm, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    const int nq = m->nq, n = m->n;
    double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q], q0[ARM_MAX_Q], dV[ARM_MAX_Q];
    for (int i = 0; i < m->np; i++) p[i] = 150 + 40 * i % 200;
    ArmLoad l[2];
    memset(l, 0, sizeof l);
    l[0].module = 2, l[0].force[0] = 0.6, l[0].force[2] = 0.3;
    l[1].module = 0, l[1].force[0] = -0.2, l[1].force[2] = 0.5;
    if (octarm) l[0].force[1] = -0.4, l[1].force[1] = 0.3;
    CHECK(arm_data_set_loads(d, l, 2, &err) == 0);
    ArmEquilibrium info;
    CHECK(arm_equilibrium(m, d, p, NULL, q, &info, &err) == 0);
    arm_potential_gradient(m, d, q, p, dV);
    double fs = 0, worst = 0;
    for (int i = 0; i < nq; i++) fs = fmax(fs, fabs(dV[i]));
    for (int i = 0; i < nq; i++) {
      double Pi[2];
      for (int s = 0; s < 2; s++) {
        const double keep = q[i], h = 1e-6;
        q[i] = keep + (s ? -h : h);
        double P[3 * ARM_MAX_MODULES];
        arm_frames(m, d, q, P, NULL);
        double W = 0;
        for (int j = 0; j < 2; j++) {
          const int k = l[j].module ? l[j].module - 1 : n - 1;
          for (int r = 0; r < 3; r++) W += l[j].force[r] * P[3 * k + r];
        }
        Pi[s] = arm_potential_energy(m, d, q, p) - arm_pressure_work(m, q, p) - W;
        q[i] = keep;
      }
      worst = fmax(worst, fabs(Pi[0] - Pi[1]) / 2e-6);
    }
    printf("  %s: at the loaded steady state |grad (V - W)| %.2g against forces of %.3g\n",
           octarm ? "Octarm VI 3 x 3" : "planar N = 3", worst, fs);
    CHECK(fs > 1 && worst < 1e-7 * fs);

    /* the compliance: unloaded steady state, K and J there */
    CHECK(arm_data_set_loads(d, NULL, 0, &err) == 0);
    CHECK(arm_equilibrium(m, d, p, NULL, q0, &info, &err) == 0);
    double *K = malloc(sizeof(double) * (size_t)nq * nq), J[3][ARM_MAX_Q], rp[ARM_MAX_Q], rm[ARM_MAX_Q], tp[3], tm[3];
    for (int j = 0; j < nq; j++) {
      const double keep = q0[j], h = 1e-7;
      q0[j] = keep + h;
      arm_static_residual(m, d, q0, p, rp);
      tip_at(m, d, q0, tp);
      q0[j] = keep - h;
      arm_static_residual(m, d, q0, p, rm);
      tip_at(m, d, q0, tm);
      q0[j] = keep;
      for (int i = 0; i < nq; i++) K[(size_t)i * nq + j] = -(rp[i] - rm[i]) / (2 * h);
      for (int r = 0; r < 3; r++) J[r][j] = (tp[r] - tm[r]) / (2 * h);
    }
    double t0[3];
    tip_at(m, d, q0, t0);
    double rel[2];
    for (int s = 0; s < 2; s++) {
      const double F[3] = {1e-3 / (1 + s), octarm ? -2e-3 / (1 + s) : 0, 1e-3 / (1 + s)}; /* N */
      ArmLoad tipl = {0};
      memcpy(tipl.force, F, sizeof F);
      double x[ARM_MAX_Q];
      for (int i = 0; i < nq; i++) x[i] = J[0][i] * F[0] + J[1][i] * F[1] + J[2][i] * F[2];
      double *Kc = malloc(sizeof(double) * (size_t)nq * nq);
      memcpy(Kc, K, sizeof(double) * (size_t)nq * nq);
      ArmLU *lu = arm_lu_create(nq);
      CHECK(lu && arm_lu_factor(lu, Kc) == 0 && arm_lu_solve(lu, Kc, x) == 0);
      arm_lu_free(lu);
      free(Kc);
      double pred[3] = {0, 0, 0}, t1[3];
      for (int r = 0; r < 3; r++)
        for (int i = 0; i < nq; i++) pred[r] += J[r][i] * x[i];
      CHECK(arm_data_set_loads(d, &tipl, 1, &err) == 0);
      CHECK(arm_equilibrium(m, d, p, q0, q, &info, &err) == 0);
      tip_at(m, d, q, t1);
      const double moved = hypot(hypot(t1[0] - t0[0], t1[1] - t0[1]), t1[2] - t0[2]);
      rel[s] = hypot(hypot(t1[0] - t0[0] - pred[0], t1[1] - t0[1] - pred[1]), t1[2] - t0[2] - pred[2]) / moved;
      if (!s) printf("  a %.0f mN tip force moves the tip %.3g mm; J K^-1 J^T F within %.2g of it", 1e3 * hypot(hypot(F[0], F[1]), F[2]), 1e3 * moved, rel[s]);
    }
    printf(", %.2g at half the force\n", rel[1]);
    CHECK(rel[0] < 3e-3 && rel[1] < 0.7 * rel[0]);
    free(K);
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* The articulated pass with loads (world and follower) solves M qdd = f with f the
 * forces RNEA gives them (rounding, as in the unloaded test: 1e-9 of the largest); taking
 * the loads off gives the unloaded accelerations to the bit */
static void test_loads_dynamics(void) {
  ArmError err = {0};
  srand(43);
  for (int octarm = 0; octarm < 2; octarm++) {
    ArmModel *m = arm_of(octarm, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m), *bare = arm_data_create(m);
    ArmLoad l[2];
    CHECK(!d->pressures_changed);
    CHECK(arm_data_set_loads(d, l, two_loads(octarm, l), &err) == 0);
    CHECK(d->pressures_changed); /* a step in the force: the integrator restarts there */
    d->pressures_changed = 0;
    CHECK(arm_data_set_loads(d, l, 2, &err) == 0 && !d->pressures_changed); /* the same: no step */
    const int nq = m->nq;
    double *M = malloc(sizeof(double) * (size_t)nq * nq), q[ARM_MAX_Q], qd[ARM_MAX_Q], p[ARM_MAX_PRESSURES],
           aba[ARM_MAX_Q], f[ARM_MAX_Q], zero[ARM_MAX_Q] = {0}, a0[ARM_MAX_Q], a1[ARM_MAX_Q];
    double worst = 0, moved = 0;
    for (int trial = 0; trial < 5; trial++) {
      random_state(m, q, qd, p);
      CHECK(arm_accel(m, d, q, qd, p, aba) == 0);
      arm_inverse_dynamics(m, d, q, qd, zero, p, f);
      for (int i = 0; i < nq; i++) f[i] = -f[i];
      arm_mass(m, d, q, M);
      CHECK(arm_cholesky_solve(M, nq, f) == 0);
      double am = 0;
      for (int i = 0; i < nq; i++) am = fmax(am, fabs(f[i]));
      for (int i = 0; i < nq; i++) worst = fmax(worst, fabs(aba[i] - f[i]) / am);
      CHECK(arm_accel(m, bare, q, qd, p, a0) == 0);
      for (int i = 0; i < nq; i++) moved = fmax(moved, fabs(aba[i] - a0[i]) / am);
    }
    /* off again: the same data, no loads */
    CHECK(arm_data_set_loads(d, NULL, 0, &err) == 0 && d->nloads == 0);
    CHECK(arm_accel(m, d, q, qd, p, a1) == 0 && arm_accel(m, bare, q, qd, p, a0) == 0);
    CHECK(!memcmp(a0, a1, sizeof(double) * (size_t)nq));
    printf("  %s: with loads qdd within %.2g of M^-1 f (the loads move it by %.2g)\n",
           octarm ? "Octarm VI 3 x 3" : "planar N = 3", worst, moved);
    CHECK(worst < 1e-9 && moved > 1e-3);
    free(M);
    arm_data_free(d);
    arm_data_free(bare);
    arm_model_free(m);
  }
}

/* Refused loads name the field and the range and change nothing: the data's loads, the
 * document, a CLI run's output file */
static void test_loads_refused(void) {
  ArmError err = {0};
  ArmModel *m = arm_of(0, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  ArmLoad good = {.module = 0, .force = {0.2, 0, 0.1}}, keep[ARM_MAX_LOADS];
  CHECK(arm_data_set_loads(d, &good, 1, &err) == 0);
  d->pressures_changed = 0;
  memcpy(keep, d->loads, sizeof keep);
  struct { ArmLoad l; const char *says; } bad[] = {
      {{.module = 4, .force = {1, 0, 0}}, "module 4 is outside 1..3"},
      {{.module = -1}, "module -1 is outside"},
      {{.module = 1, .force = {0, 0.5, 0}}, "fy = 0.5 is out of the planar arm's x-z plane"},
      {{.module = 1, .torque = {0.5, 0, 0}}, "tx = 0.5 is out of the planar arm's x-z plane"},
      {{.module = 0, .force = {NAN, 0, 0}}, "fx = nan is outside [-10000, 10000] N"},
      {{.module = 0, .torque = {0, INFINITY, 0}}, "ty = inf is outside [-1000, 1000] N m"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    err.message[0] = '\0';
    CHECK(arm_data_set_loads(d, &bad[i].l, 1, &err) == -1);
    CHECK(strstr(err.message, bad[i].says) != NULL);
    if (!strstr(err.message, bad[i].says)) fprintf(stderr, "  said: %s\n", err.message);
    CHECK(d->nloads == 1 && !memcmp(keep, d->loads, sizeof keep) && !d->pressures_changed);
  }
  CHECK(arm_data_set_loads(d, keep, ARM_MAX_LOADS + 1, &err) == -1 && d->nloads == 1);
  arm_data_free(d);
  arm_model_free(m);

  /* the document: all or nothing */
  ArmParams p, before;
  arm_params_preset(&p, "consistent", &err);
  CHECK(arm_params_apply_json(&p, "{\"loads\": [{\"module\": \"tip\", \"force\": [0.5, 0, 0]}]}", 0, &err) == 0);
  CHECK(p.nloads == 1 && p.loads[0].module == 0 && p.loads[0].force[0] == 0.5 && !p.loads[0].local);
  before = p;
  static const char *const docs[][2] = {
      {"{\"loads\": {\"module\": 1}}", "loads: expects a list of load objects"},
      {"{\"loads\": [{\"force\": [1, 0, 0]}]}", "loads[1].module: missing"},
      {"{\"loads\": [{\"module\": 0}]}", "loads[1].module: expects a module 1..N over the arm, or \"tip\""},
      {"{\"loads\": [{\"module\": 1.5}]}", "loads[1].module: expects a module"},
      {"{\"loads\": [{\"module\": 1, \"force\": [1, 0]}]}", "loads[1].force: expects a list of 3 numbers"},
      {"{\"loads\": [{\"module\": 1, \"torque\": [1, \"a\", 0]}]}", "loads[1].torque[1]: not a finite number"},
      {"{\"loads\": [{\"module\": 1, \"frame\": \"tip\"}]}", "loads[1].frame: expects \"world\""},
      {"{\"loads\": [{\"module\": 1, \"mass\": 2}]}", "loads[1].mass: unknown key (module, force, torque, frame)"},
      {"{\"loads\": [{\"module\": 1, \"module\": 2}]}", "loads[1].module: duplicate key"},
  };
  for (size_t i = 0; i < sizeof docs / sizeof docs[0]; i++) {
    err.message[0] = '\0';
    CHECK(arm_params_apply_json(&p, docs[i][0], 0, &err) == -1);
    if (!strstr(err.message, docs[i][1])) fprintf(stderr, "  %s said: %s\n", docs[i][0], err.message);
    CHECK(strstr(err.message, docs[i][1]) != NULL);
    CHECK(!memcmp(&p, &before, sizeof p));
  }
  /* the document's loads printed and read back */
  CHECK(arm_params_apply_json(&p, "{\"loads\": [{\"module\": 2, \"force\": [0.1, 0, 0.2], \"torque\": [0, 0.3, 0], "
                                  "\"frame\": \"local\"}, {\"module\": \"tip\", \"force\": [0, 0, -1]}]}", 0, &err) == 0);
  CHECK(p.nloads == 2 && p.loads[0].module == 2 && p.loads[0].local && p.loads[0].torque[1] == 0.3);
  CHECK(p.loads[1].module == 0 && !p.loads[1].local && p.loads[1].force[2] == -1);
  char *doc = arm_params_to_json(&p);
  ArmParams back;
  arm_params_preset(&back, "consistent", &err);
  CHECK(doc && arm_params_apply_json(&back, doc, 0, &err) == 0);
  CHECK(back.nloads == 2 && !memcmp(back.loads, p.loads, sizeof p.loads));
  free(doc);

  /* the CLI: refused whole, no file written */
  const char *out = "/tmp/armsim_test_loads.csv";
  unlink(out);
  CHECK(harness_run("simulate --p1 200 --p2 150 --t-end 0.1 --tip-force 0,1,0 --out /tmp/armsim_test_loads.csv") == 2);
  CHECK(strstr(harness_err, "--tip-force: fy = 1 is out of the planar arm's x-z plane"));
  struct stat st;
  CHECK(stat(out, &st) != 0);
  CHECK(harness_run("equilibrium --p1 200 --p2 150 --load 5:1,0,0") == 2);
  CHECK(strstr(harness_err, "--load: module 5 is outside 1..3 (or tip)"));
  CHECK(harness_run("equilibrium --p1 200 --p2 150 --load tip:1,0") == 2);
  CHECK(strstr(harness_err, "--load: 'tip:1,0': the force expects K:FX,FY,FZ"));
}

/* --tip-force F is --load tip:F is the document's {"module": "tip", "force": F}, to the
 * character; the document shows the CLI's loads after its own */
static void test_loads_cli(void) {
  static char a[1 << 16], b[1 << 16];
  CHECK(harness_run("equilibrium --p1 200 --p2 150 --tip-force 0.5,0,-0.2") == 0);
  memcpy(a, harness_out, sizeof a - 1);
  CHECK(harness_run("equilibrium --p1 200 --p2 150 --load tip:0.5,0,-0.2:world") == 0);
  CHECK(!strcmp(a, harness_out));
  FILE *f = fopen("/tmp/armsim_test_loads.json", "w");
  fputs("{\"loads\": [{\"module\": \"tip\", \"force\": [0.5, 0, -0.2]}]}", f);
  fclose(f);
  CHECK(harness_run("equilibrium --p1 200 --p2 150 --params /tmp/armsim_test_loads.json") == 0);
  CHECK(!strcmp(a, harness_out));
  CHECK(harness_run("equilibrium --p1 200 --p2 150") == 0);
  memcpy(b, harness_out, sizeof b - 1);
  CHECK(strcmp(a, b)); /* the load moved it */
  CHECK(harness_run("params --params /tmp/armsim_test_loads.json --load 2:0,0,1:0,0.1,0:local") == 0);
  CHECK(strstr(harness_out, "\"module\":\t\"tip\"") && strstr(harness_out, "\"module\":\t2") &&
        strstr(harness_out, "\"frame\":\t\"local\""));
  unlink("/tmp/armsim_test_loads.json");
}

/* Loads scheduled like the pressures: a schedule's fx_K..tz_K columns (K a module or
 * tip) step them at its rows, after the model's own; a run stepped by the schedule ends
 * where one stepped by hand does (the same calls: to the bit); refused columns and
 * values name the line */
static void test_loads_scheduled(void) {
  ArmError err = {0};
  ArmParams p;
  arm_params_preset(&p, "consistent", &err);
  CHECK(arm_params_apply_json(&p, "{\"loads\": [{\"module\": 1, \"force\": [0, 0, 0.2]}]}", 0, &err) == 0);
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  ArmSchedule s;
  CHECK(arm_schedule_parse("t,p1,p2,fx_tip,fz_tip,ty_2\n0,200,150,0.3,0,0\n0.2,250,150,0,-0.4,0.05\n0.4,250,150,0,0,0\n",
                           m, &s, &err) == 0);
  CHECK(s.n == 3 && s.ncols == 3 && s.nloads == 2);
  ArmData *d = arm_data_create(m), *e = arm_data_create(m);
  d->rtol = e->rtol = 1e-8;
  for (int k = 0; k < 3; k++) {
    CHECK(arm_integrate(d, s.steps[k].t) == 0);
    arm_schedule_apply(&s, k, d);
    CHECK(d->nloads == 3 && d->loads[0].module == 1 && d->loads[0].force[2] == 0.2); /* the model's first */
  }
  CHECK(d->loads[1].module == 0 && d->loads[2].module == 2 && d->loads[1].force[0] == 0 && d->loads[2].torque[1] == 0);
  CHECK(arm_integrate(d, 0.6) == 0);
  /* by hand */
  const ArmLoad rows[3][3] = {
      {{.module = 1, .force = {0, 0, 0.2}}, {.module = 0, .force = {0.3, 0, 0}}, {.module = 2}},
      {{.module = 1, .force = {0, 0, 0.2}}, {.module = 0, .force = {0, 0, -0.4}}, {.module = 2, .torque = {0, 0.05, 0}}},
      {{.module = 1, .force = {0, 0, 0.2}}, {.module = 0}, {.module = 2}}};
  const double pr[3][2] = {{200, 150}, {250, 150}, {250, 150}};
  for (int k = 0; k < 3; k++) {
    CHECK(arm_integrate(e, s.steps[k].t) == 0);
    CHECK(arm_data_set_pressure_vector(e, pr[k], 2, &err) == 0 && arm_data_set_loads(e, rows[k], 3, &err) == 0);
  }
  CHECK(arm_integrate(e, 0.6) == 0);
  CHECK(!memcmp(d->q, e->q, sizeof(double) * (size_t)m->nq));
  arm_schedule_free(&s);
  static const char *const bad[][2] = {
      {"t,p1,p2,fy_tip\n0,200,150,1\n", "schedule line 2: the load at the tip: fy = 1 is out of the planar arm's x-z plane"},
      {"t,p1,p2,fx_4\n0,200,150,1\n", "schedule line 1: column 'fx_4': module 4 is outside 1..3"},
      {"t,p1,p2,fq_tip\n0,200,150,1\n", "schedule line 1: column 'fq_tip' is not a load's"},
      {"t,p1,p2,fx_tip,fx_tip\n0,200,150,1,1\n", "schedule line 1: column 'fx_tip' twice"},
      {"t,p1,p2,fx_tip\n0,200,150\n", "schedule line 2: expects 4 fields"},
      {"t,p1,p2,fx_tip\n0,200,150,abc\n", "schedule line 2: column 4 'abc' is not a number"},
      {"t,p1,p2,fx_tip\n0,200,150,2e4\n", "fx = 20000 is outside [-10000, 10000] N"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    err.message[0] = '\0';
    CHECK(arm_schedule_parse(bad[i][0], m, &s, &err) == -1 && s.n == 0 && !s.values);
    if (!strstr(err.message, bad[i][1])) fprintf(stderr, "  said: %s\n", err.message);
    CHECK(strstr(err.message, bad[i][1]));
  }
  arm_data_free(d);
  arm_data_free(e);
  arm_model_free(m);
  /* the CLI: simulate --schedule with a load column moves the tip after its row */
  FILE *f = fopen("/tmp/armsim_test_load_schedule.csv", "w");
  fputs("t,p1,p2,fx_tip\n0,200,200,0\n0.5,200,200,0.5\n", f); /* equal pressures: straight until the push */
  fclose(f);
  CHECK(harness_run("simulate --schedule /tmp/armsim_test_load_schedule.csv --t-end 1 --dt 0.5") == 0);
  double t0, x0, t1, x1, t2, x2;
  const char *row = strchr(harness_out, '\n') + 1;
  CHECK(sscanf(row, "%lf", &t0) == 1);
  /* tip_x is the sixth from last column: ...,tip_x,tip_z,p1,p2,energy,dissipated */
  char *lines[3];
  char *copy = strdup(row);
  lines[0] = strtok(copy, "\n"), lines[1] = strtok(NULL, "\n"), lines[2] = strtok(NULL, "\n");
  CHECK(lines[2] != NULL);
  double *xs[3] = {&x0, &x1, &x2}, *ts[3] = {&t0, &t1, &t2};
  for (int k = 0; k < 3 && lines[k]; k++) {
    char *c[40], *save = NULL;
    int n = 0;
    for (char *t = strtok_r(lines[k], ",", &save); t && n < 40; t = strtok_r(NULL, ",", &save)) c[n++] = t;
    *ts[k] = atof(c[0]);
    *xs[k] = atof(c[n - 6]);
  }
  free(copy);
  CHECK(t1 == 0.5 && t2 == 1 && fabs(x1 - x0) < 1e-4 && x2 - x1 > 0.02); /* 0.5 N pushes the tip along +x */
  unlink("/tmp/armsim_test_load_schedule.csv");
}

/* --- contact --- */

/* the planar arm (N = 3) with a wall at x = 0.05 m, or Octarm VI (3 x 3) with a sphere
 * beside its distal section, from the consistent preset; undamped: no strut, bending or
 * contact dampers and no friction */
static ArmModel *arm_in_world(int octarm, int undamped, ArmError *err) {
  ArmParams p;
  arm_params_preset(&p, "consistent", err);
  if (undamped) p.sections[0].damping_ratio = p.sections[0].bending_damping_ratio = 0;
  if (octarm) arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, err);
  const char *doc = octarm ? "{\"obstacles\": [{\"type\": \"sphere\", \"center\": [0.065, 0.0375, 1.30], \"radius\": 0.05}, "
                             "{\"type\": \"capsule\", \"a\": [-0.1, -0.0395, 0.87], \"b\": [0.1, -0.0395, 0.87], \"radius\": 0.02}]}"
                           : "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.05, 0, 0], \"normal\": [-1, 0, 0]}]}";
  if (arm_params_apply_json(&p, doc, 0, err)) return NULL;
  if (undamped) p.contact_damping = p.friction = 0;
  return arm_model_create(&p, err);
}

/* pressures that press the arm into its obstacles: the planar arm at p_max against
 * p_min (toward +x); Octarm's distal section toward 30 deg (its actuator at 210 deg: bx
 * and by both move), its middle one toward -y (at 90 deg), into the sphere and the
 * capsule */
static void pressing(const ArmModel *m, double *p) {
  for (int i = 0; i < ARM_MAX_PRESSURES; i++) p[i] = m->par.p_min;
  if (m->np == 2) p[0] = m->par.p_max;
  else p[7] = p[3] = m->par.p_max;
}

/* a contact point's centreline position at q: P_{k-1} + R_{k-1} p(f q_k) */
static void contact_point(const ArmModel *m, ArmData *d, const double *q, int k, double f, double *x) {
  double P[3 * ARM_MAX_MODULES], R[9 * ARM_MAX_MODULES], pl[3];
  arm_frames(m, d, q, P, R);
  arm_joint_point(m->map, m->nv[k], q + m->qadr[k], f, pl, NULL);
  static const double zero[3] = {0, 0, 0}, one[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double *P0 = k ? P + 3 * (k - 1) : zero, *R0 = k ? R + 9 * (k - 1) : one;
  for (int r = 0; r < 3; r++) x[r] = P0[r] + R0[3 * r] * pl[0] + R0[3 * r + 1] * pl[1] + R0[3 * r + 2] * pl[2];
}

/* The contacts' generalized forces are the virtual work of their forces at their points
 * (F . dx/dq by central differences of the points, h = 1e-6: ~1e-10 of the largest), in
 * the pressed motion where it first touches every obstacle (dampers and friction in) */
static void test_contact_virtual_work(void) {
  ArmError err = {0};
  for (int octarm = 0; octarm < 2; octarm++) {
    ArmModel *m = arm_in_world(octarm, 0, &err);
    if (!m) fprintf(stderr, "  %s\n", err.message);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    const int nq = m->nq;
    double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q], f[ARM_MAX_Q];
    pressing(m, p);
    CHECK(arm_data_set_pressure_vector(d, p, m->np, &err) == 0);
    /* each state of the pressed motion that touches an obstacle kind not yet checked */
    ArmContact c[256];
    int checked = 0, states = 0;
    const int all = octarm ? 6 : 1;
    double worst = 0, scale = 0;
    for (int step = 1; step <= 200 && checked != all; step++) {
      CHECK(arm_integrate(d, 0.01 * step) == 0);
      const int n = arm_contacts(m, d, d->q, d->qd, c, 256);
      int kinds = 0;
      for (int i = 0; i < n && i < 256; i++) kinds |= 1 << m->par.obstacles[c[i].obstacle].type;
      if (!(kinds & ~checked)) continue;
      checked |= kinds;
      states++;
      memcpy(q, d->q, sizeof(double) * (size_t)nq);
      /* each point's velocity is the rate of its position along qd (central differences,
       * h = 1e-6 s: ~1e-10 of it), friction opposes its slip with mu fn |v_t| /
       * sqrt(|v_t|^2 + v_f^2), and the normal force never pulls */
      for (int i = 0; i < n && i < 256; i++) {
        double qp[ARM_MAX_Q], qm[ARM_MAX_Q], xp[3], xm[3], vt[3];
        for (int j = 0; j < nq; j++) qp[j] = q[j] + 1e-6 * d->qd[j], qm[j] = q[j] - 1e-6 * d->qd[j];
        contact_point(m, d, qp, c[i].module, c[i].f, xp);
        contact_point(m, d, qm, c[i].module, c[i].f, xm);
        const double vn = c[i].v[0] * c[i].normal[0] + c[i].v[1] * c[i].normal[1] + c[i].v[2] * c[i].normal[2];
        double dv = 0, vv = 0, slip = 0, along = 0, ftn = 0;
        for (int r = 0; r < 3; r++) {
          dv = fmax(dv, fabs((xp[r] - xm[r]) / 2e-6 - c[i].v[r]));
          vv = fmax(vv, fabs(c[i].v[r]));
          vt[r] = c[i].v[r] - vn * c[i].normal[r];
          slip += vt[r] * vt[r];
          along += c[i].ft[r] * vt[r];
          ftn += c[i].ft[r] * c[i].ft[r];
        }
        const double mu = m->par.friction, vf = m->par.friction_velocity;
        CHECK(dv <= 1e-7 * vv + 1e-12);
        CHECK(c[i].fn >= 0 && along <= 0);
        CHECK(fabs(sqrt(ftn) - mu * c[i].fn * sqrt(slip) / sqrt(slip + vf * vf)) <= 1e-12 * (1 + c[i].fn));
      }
      arm_forces(m, d, q, d->qd, NULL, p, ARM_F_CONTACT, f);
      for (int j = 0; j < nq; j++) {
        double Q = 0;
        for (int i = 0; i < n; i++) {
          double xp[3], xm[3];
          const double keep = q[j], h = 1e-6;
          q[j] = keep + h;
          contact_point(m, d, q, c[i].module, c[i].f, xp);
          q[j] = keep - h;
          contact_point(m, d, q, c[i].module, c[i].f, xm);
          q[j] = keep;
          for (int r = 0; r < 3; r++) Q += c[i].force[r] * (xp[r] - xm[r]) / (2 * h);
        }
        worst = fmax(worst, fabs(Q - f[j]));
        scale = fmax(scale, fabs(Q));
      }
    }
    printf("  %s: %d states touching every kind of obstacle, generalized forces within %.2g of their virtual "
           "work (largest %.3g)\n", octarm ? "Octarm VI 3 x 3" : "planar N = 3", states, worst, scale);
    CHECK(checked == all && scale > 0.01 && worst < 1e-7 * scale);
    arm_data_free(d);
    arm_model_free(m);
  }
}

static double world_energy(const ArmModel *m, ArmData *d, const double *p) {
  return arm_kinetic_energy(m, d, d->q, d->qd) + arm_potential_energy(m, d, d->q, p) - arm_pressure_work(m, d->q, p) +
         arm_contact_energy(m, d, d->q);
}

/* Undamped and frictionless, a pressure step that throws the arm against its obstacles
 * conserves T + V - W_p + 1/2 k depth^2 to the integrator's tolerance (rtol 1e-10 over
 * 2 s; measured 1e-8 to 1e-7 of the energy scale, held to 1e-6: the contacts' onsets are
 * kinks the steps must find); with the dampers and friction it never rises (1e-9:
 * rounding) */
static void test_contact_energy(void) {
  ArmError err = {0};
  for (int octarm = 0; octarm < 2; octarm++)
    for (int undamped = 1; undamped >= 0; undamped--) {
      ArmModel *m = arm_in_world(octarm, undamped, &err);
      CHECK(m);
      ArmData *d = arm_data_create(m);
      double p[ARM_MAX_PRESSURES];
      pressing(m, p);
      CHECK(arm_data_set_pressure_vector(d, p, m->np, &err) == 0);
      d->rtol = 1e-10;
      d->atol = 1e-12;
      const double E0 = world_energy(m, d, p), scale = fabs(arm_potential_energy(m, d, d->q, p)) + fabs(E0);
      double drift = 0, rise = 0, last = E0, touched = 0;
      for (int k = 1; k <= 40; k++) {
        if (arm_integrate(d, 0.05 * k)) { fprintf(stderr, "  %s\n", d->error); break; }
        const double E = world_energy(m, d, p);
        /* the model's own sum (simulate's energy column) is this one */
        if (!(fabs(arm_energy(m, d, d->q, d->qd, p) - E) <= 1e-12 * scale)) {
          fprintf(stderr, "  arm_energy %.12g against %.12g\n", arm_energy(m, d, d->q, d->qd, p), E);
          CHECK(0);
        }
        drift = fmax(drift, fabs(E - E0));
        rise = fmax(rise, E - last);
        last = E;
        touched = fmax(touched, arm_contact_energy(m, d, d->q));
      }
      CHECK(d->t > 1.99);
      printf("  %s, %s: energy %s %.2g of %.3g J (contact springs up to %.2g J)\n", octarm ? "Octarm VI 3 x 3" : "planar N = 3",
             undamped ? "undamped, frictionless" : "damped, friction", undamped ? "drifted" : "rose at most",
             undamped ? drift : rise, scale, touched);
      CHECK(touched > 1e-6);
      if (undamped) CHECK(drift < 1e-6 * scale);
      else CHECK(rise <= 1e-9 * scale && last < E0);
      arm_data_free(d);
      arm_model_free(m);
    }
}

/* The defaults hold the surface: the planar arm stretched at p_max into a floor across
 * its tip, its whole force on one point, goes in by under 3 mm; Octarm VI lying on a
 * table under its own weight by under 1 mm (its steady state found by settling, the
 * kinks stalling Newton from straight); pressed sideways into the wall the steady
 * state's tip is where the wall stops it (x = 0.05 - contact_radius, within the depth) */
static void test_contact_defaults_and_refusals(void) {
  ArmError err = {0};
  for (int octarm = 0; octarm < 2; octarm++) {
    ArmParams pf;
    arm_params_preset(&pf, "consistent", &err);
    CHECK(arm_params_apply_json(&pf, octarm ? "{\"arm\": \"octarm\", \"gravity_vector\": [9.81, 0, 0], \"obstacles\": "
                                              "[{\"type\": \"plane\", \"point\": [0.02, 0, 0], \"normal\": [-1, 0, 0]}]}"
                                            : "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0.44], \"normal\": [0, 0, -1]}]}",
                                0, &err) == 0);
    ArmModel *mf = arm_model_create(&pf, &err);
    CHECK(mf);
    ArmData *df = arm_data_create(mf);
    double pr[ARM_MAX_PRESSURES], qf[ARM_MAX_Q];
    for (int i = 0; i < mf->np; i++) pr[i] = octarm ? mf->par.p_atm : mf->par.p_max;
    ArmEquilibrium info;
    CHECK(arm_equilibrium(mf, df, pr, NULL, qf, &info, &err) == 0);
    const int n = arm_contacts(mf, df, qf, NULL, NULL, 0);
    ArmContact *cs = malloc(sizeof *cs * (size_t)(n ? n : 1));
    arm_contacts(mf, df, qf, NULL, cs, n);
    double deepest = 0, total = 0;
    for (int i = 0; i < n; i++) deepest = fmax(deepest, cs[i].depth), total += cs[i].fn;
    printf("  %s: %d points carry %.3g N, the deepest %.3g mm in\n",
           octarm ? "Octarm VI on a table, its weight" : "planar N = 3 at p_max into a floor", n, total, 1e3 * deepest);
    CHECK(n >= 1 && deepest < (octarm ? 1e-3 : 3e-3) && total > (octarm ? 10 : 20));
    free(cs);
    arm_data_free(df);
    arm_model_free(mf);
  }
  ArmModel *m = arm_in_world(0, 0, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  double p[ARM_MAX_PRESSURES], q[6];
  pressing(m, p);
  ArmEquilibrium info;
  CHECK(arm_equilibrium(m, d, p, NULL, q, &info, &err) == 0);
  ArmContact c[64];
  const int n = arm_contacts(m, d, q, NULL, c, 64);
  double deepest = 0, total = 0;
  for (int i = 0; i < n; i++) deepest = fmax(deepest, c[i].depth), total += c[i].fn;
  ArmSectionShape shapes[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, shapes);
  const ArmSectionShape sh = shapes[m->nsec - 1];
  printf("  planar N = 3 at p_max against the wall: %d points, %.3g N, deepest %.3g mm, tip x %.4f m\n", n, total,
         1e3 * deepest, sh.tip[0]);
  CHECK(n >= 1 && deepest > 0 && deepest < 3e-3);
  CHECK(fabs(sh.tip[0] - (0.05 - m->sec[0].contact_radius)) <= deepest + 1e-9);
  arm_data_free(d);
  arm_model_free(m);
  /* refused: the arm starting inside, and malformed obstacles; the document unchanged */
  ArmParams pp, before;
  arm_params_preset(&pp, "consistent", &err);
  CHECK(arm_params_apply_json(&pp, "{\"obstacles\": [{\"type\": \"sphere\", \"center\": [0, 0, 0.2], \"radius\": 0.01}]}", 0, &err) == 0);
  err.message[0] = '\0';
  ArmModel *mi = arm_model_create(&pp, &err);
  ArmData *di = mi ? arm_data_create(mi) : NULL;
  CHECK(di && arm_check_clear(mi, di, di->q, "the arm's straight rest state", &err) == -1);
  CHECK(strstr(err.message, "obstacle 1 overlaps the arm's straight rest state by 19.1 mm (module 2)"));
  if (!strstr(err.message, "obstacle 1 overlaps")) fprintf(stderr, "  said: %s\n", err.message);
  arm_data_free(di);
  arm_model_free(mi);
  before = pp;
  static const char *const docs[][2] = {
      {"{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 1], \"normal\": [0, 0, 0]}]}", "obstacles[1].normal: is zero"},
      {"{\"obstacles\": [{\"type\": \"sphere\", \"center\": [0, 0, 1], \"radius\": -1}]}", "obstacles[1].radius: expects a radius in (0, 100] m"},
      {"{\"obstacles\": [{\"type\": \"sphere\", \"center\": [0, 0, 1]}]}", "obstacles[1].radius: missing"},
      {"{\"obstacles\": [{\"type\": \"cube\"}]}", "obstacles[1].type: expects \"plane\", \"sphere\" or \"capsule\""},
      {"{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 1], \"normal\": [0, 0, 1], \"radius\": 1}]}", "obstacles[1].radius: not a key of a plane"},
      {"{\"obstacles\": [{\"type\": \"capsule\", \"a\": [0, 0, 1], \"b\": [0, 1e9, 1], \"radius\": 0.1}]}", "obstacles[1]: a coordinate is outside [-1000, 1000] m"},
      {"{\"obstacles\": [{\"type\": \"capsule\", \"a\": [0, 0], \"b\": [0, 1, 1], \"radius\": 0.1}]}", "obstacles[1].a: expects a list of 3 numbers"},
      {"{\"obstacles\": 1}", "obstacles: expects a list"},
  };
  for (size_t i = 0; i < sizeof docs / sizeof docs[0]; i++) {
    err.message[0] = '\0';
    CHECK(arm_params_apply_json(&pp, docs[i][0], 0, &err) == -1);
    if (!strstr(err.message, docs[i][1])) fprintf(stderr, "  %s said: %s\n", docs[i][0], err.message);
    CHECK(strstr(err.message, docs[i][1]) != NULL);
    CHECK(!memcmp(&pp, &before, sizeof pp));
  }
  /* a normal is normalised */
  CHECK(arm_params_apply_json(&pp, "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.2, 0, 0], \"normal\": [-3, 0, 4]}]}", 0, &err) == 0);
  CHECK(pp.nobstacles == 1 && fabs(pp.obstacles[0].b[0] + 0.6) < 1e-15 && fabs(pp.obstacles[0].b[2] - 0.8) < 1e-15);
  /* the CLI: exit 2, nothing written */
  FILE *f = fopen("/tmp/armsim_test_inside.json", "w");
  fputs("{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.01, 0, 0], \"normal\": [-1, 0, 0]}]}", f);
  fclose(f);
  unlink("/tmp/armsim_test_inside.csv");
  CHECK(harness_run("simulate --p1 300 --p2 150 --params /tmp/armsim_test_inside.json --out /tmp/armsim_test_inside.csv") == 2);
  CHECK(strstr(harness_err, "obstacle 1 overlaps the arm's straight rest state by 9.05 mm (module 1)"));
  struct stat st;
  CHECK(stat("/tmp/armsim_test_inside.csv", &st) != 0);
  unlink("/tmp/armsim_test_inside.json");
}

/* simulate reports the contacts: contact_count and contact_force_J after the pressures
 * (an arm with obstacles only), every point in --contacts' file, whose force agrees with
 * the column; refused --contacts write nothing */
static void test_contact_reported(void) {
  FILE *f = fopen("/tmp/armsim_test_wall.json", "w");
  fputs("{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.05, 0, 0], \"normal\": [-1, 0, 0]}]}", f);
  fclose(f);
  unlink("/tmp/armsim_test_contacts.csv");
  CHECK(harness_run("simulate --p1 448 --p2 101.325 --params /tmp/armsim_test_wall.json --t-end 1 --dt 0.5 "
                    "--contacts /tmp/armsim_test_contacts.csv") == 0);
  CHECK(strstr(harness_out, ",p1,p2,contact_count,contact_force_1,energy,dissipated\n"));
  const char *last = strrchr(harness_out, '\n');
  while (last > harness_out && last[-1] != '\n') last--;
  double count = -1, force = -1;
  {
    char line[4096];
    const size_t len = strlen(last) < sizeof line - 1 ? strlen(last) : sizeof line - 1;
    memcpy(line, last, len);
    line[len] = '\0';
    char *c[64], *save = NULL;
    int n = 0;
    for (char *t = strtok_r(line, ",\n", &save); t && n < 64; t = strtok_r(NULL, ",\n", &save)) c[n++] = t;
    CHECK(n == 23 && !strcmp(c[0], "1"));
    count = atof(c[19]), force = atof(c[20]);
  }
  static char file[1 << 16];
  harness_slurp("/tmp/armsim_test_contacts.csv", file, sizeof file);
  static const char head[] = "t,module,obstacle,f,x,y,z,vx,vy,vz,nx,ny,nz,depth,fn,ftx,fty,ftz\n";
  CHECK(!strncmp(file, head, sizeof head - 1));
  /* the rows at t = 1 */
  int rows = 0;
  double F[3] = {0, 0, 0};
  for (char *line = strchr(file, '\n') + 1; *line; line = strchr(line, '\n') + 1) {
    double v[18];
    if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3],
               &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11], &v[12], &v[13], &v[14], &v[15], &v[16], &v[17]) != 18)
      break;
    if (v[0] != 1) continue;
    rows++;
    CHECK(v[2] == 1 && v[10] == -1 && v[13] > 0 && v[14] > 0 && fabs(v[4] + 0.01905 - 0.05) <= v[13] + 1e-9);
    for (int r = 0; r < 3; r++) F[r] += (r == 0 ? -v[14] : 0) + v[15 + r];
    if (!strchr(line, '\n')) break;
  }
  printf("  at t = 1 s: %g points, %.4g N on section 1 (the file's rows %d)\n", count, force, rows);
  CHECK(count >= 1 && rows == (int)count && fabs(sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]) - force) < 1e-9 * force + 1e-9);
  unlink("/tmp/armsim_test_contacts.csv");
  /* both files or neither */
  CHECK(harness_run("simulate --p1 448 --p2 101.325 --params /tmp/armsim_test_wall.json --t-end 0.1 "
                    "--contacts /tmp/armsim_test_contacts.csv --out /nonexistent/o.csv") == 2);
  CHECK(strstr(harness_err, "--out: cannot write '/nonexistent/o.csv'"));
  struct stat st;
  CHECK(stat("/tmp/armsim_test_contacts.csv", &st) != 0);
  CHECK(harness_run("simulate --p1 448 --p2 101.325 --params /tmp/armsim_test_wall.json --t-end 0.1 "
                    "--contacts /nonexistent/c.csv --out /tmp/armsim_test_contacts.csv") == 2);
  CHECK(strstr(harness_err, "--contacts: cannot write '/nonexistent/c.csv'"));
  CHECK(stat("/tmp/armsim_test_contacts.csv", &st) != 0);
  CHECK(harness_run("equilibrium --p1 200 --p2 150 --tip-force 1,0,0:local") == 2);
  CHECK(strstr(harness_err, "--tip-force: '1,0,0:local' expects FX,FY,FZ"));
  CHECK(harness_run("simulate --p1 448 --p2 101.325 --t-end 0.1 --contacts /tmp/armsim_test_contacts.csv") == 2);
  CHECK(strstr(harness_err, "--contacts: the arm has no obstacles or objects"));
  CHECK(stat("/tmp/armsim_test_contacts.csv", &st) != 0);
  CHECK(harness_run("simulate --p1 448 --p2 101.325 --params /tmp/armsim_test_wall.json --q0 0.13,0.13,0.13,0,0,1.2 "
                    "--t-end 0.1") == 2);
  CHECK(strstr(harness_err, "obstacle 1 overlaps --q0 by"));
  unlink("/tmp/armsim_test_wall.json");
}

const TestCase world_tests[] = {
    {"loads: generalized forces are the virtual work of F and tau", test_loads_virtual_work},
    {"loads: steady state is stationary in V - W; compliance J K^-1 J^T F", test_loads_steady_state},
    {"loads: the articulated pass carries them; taken off, nothing is left", test_loads_dynamics},
    {"loads: refused ones name the field and change nothing", test_loads_refused},
    {"loads: --tip-force, --load and the document agree", test_loads_cli},
    {"loads: scheduled like the pressures", test_loads_scheduled},
    {"contact: generalized forces are the virtual work at the points", test_contact_virtual_work},
    {"contact: energy kept undamped and frictionless, never rising with both", test_contact_energy},
    {"contact: the defaults hold a push at p_max; refused obstacles", test_contact_defaults_and_refusals},
    {"contact: simulate's columns and --contacts' points agree", test_contact_reported},
    {NULL, NULL},
};
