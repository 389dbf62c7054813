/* The spatial arms (chain.h over sections of three and four actuators): the planar arm
 * as the two-actuator section, energy, symmetry, steady states as the potential's
 * minimum, convergence with N. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "model/analysis.h"
#include "model/equilibrium.h"
#include "model/linalg.h"
#include "model/params_io.h"
#include "model/model.h"
#include "model/sundials.h"

#define PA 101.325

/* a spatial arm: `sections` of `modules`, from the consistent preset */
static ArmModel *spatial(ArmKind arm, int sections, int modules, int damped, ArmError *err) {
  ArmParams p;
  arm_params_preset(&p, "consistent", err);
  arm_params_set_section_modules(&p, modules);
  if (!damped) p.sections[0].damping_ratio = p.sections[0].bending_damping_ratio = 0;
  arm_params_set_arm(&p, arm, sections, err);
  return arm_model_create(&p, err);
}

static double urand(double lo, double hi) { return lo + (hi - lo) * (rand() / (double)RAND_MAX); }

/* The planar arm's document and a section of A = 2 actuators at 180 and 0 deg, r = l/2,
 * with the same lists describe one chain: the same coordinates (s, b per module), the
 * same accelerations at random states, steady state and trajectory, seen through two
 * views (s1..sN, theta1..thetaN and p1, p2; s_1_I, bx_1_I, by_1_I = 0 and p_1_A) */
static void test_planar_from_spatial(void) {
  ArmError err = {0};
  ArmParams pp;
  arm_params_preset(&pp, "consistent", &err);
  arm_params_set_section_modules(&pp, 4);
  ArmModel *mp = arm_model_create(&pp, &err);
  CHECK(mp);
  ArmParams ps = mp->par; /* the planar lists, derived, handed to the section as given */
  const ArmSectionParams planar = mp->par.sections[0];
  arm_params_set_arm(&ps, ARM_ARM_SECTION, 1, &err);
  ArmSectionParams *sec = &ps.sections[0];
  CHECK(arm_params_set_section(&ps, 0, "actuators", "2", &err) == 0);
  CHECK(arm_params_set_section_list(&ps, 0, "inertias", planar.inertias, 4, &err) == 0);
  CHECK(arm_params_set_section_list(&ps, 0, "bending_damping", planar.bending_damping, 4, &err) == 0);
  CHECK(arm_params_set_section_list(&ps, 0, "masses", planar.masses, 4, &err) == 0);
  CHECK(arm_params_set_section_list(&ps, 0, "damping", planar.damping, 4, &err) == 0);
  ArmModel *ms = arm_model_create(&ps, &err);
  CHECK(ms && ms->nq == 8 && mp->nq == 8 && ms->np == 2 && sec->actuator_radius == mp->sec[0].radius);
  CHECK(ms->dim == 3 && mp->dim == 3);
  CHECK(mp->view.ncoord == 8 && !strcmp(mp->view.coord[4].name, "theta1") && mp->view.coord[4].q == 1);
  CHECK(ms->view.ncoord == 12 && !strcmp(ms->view.coord[2].name, "by_1_1") && ms->view.coord[2].q == -1);
  CHECK(!strcmp(mp->view.pressure[1], "p2") && !strcmp(ms->view.pressure[1], "p_1_2"));
  ArmData *dp = arm_data_create(mp), *ds = arm_data_create(ms);
  srand(7);
  double worst = 0;
  for (int trial = 0; trial < 20; trial++) {
    double q[8], qd[8], ap[8], as[8];
    const double pr[2] = {urand(PA, 448), urand(PA, 448)};
    for (int i = 0; i < 4; i++) {
      q[2 * i] = urand(0.08, 0.15);
      q[2 * i + 1] = urand(-0.8, 0.8);
      qd[2 * i] = urand(-0.5, 0.5);
      qd[2 * i + 1] = urand(-3, 3);
    }
    CHECK(arm_accel(mp, dp, q, qd, pr, ap) == 0 && arm_accel(ms, ds, q, qd, pr, as) == 0);
    for (int i = 0; i < 8; i++) worst = fmax(worst, fabs(as[i] - ap[i]) / (1 + fabs(ap[i])));
  }
  printf("  accelerations: worst relative difference %.2g\n", worst);
  CHECK(worst < 1e-12); /* one chain: the lists' derivations round alike, ~1e-16 */
  /* a steady state */
  const double pr[2] = {350, 150};
  double qe[8], qes[8];
  ArmEquilibrium info;
  CHECK(arm_equilibrium(mp, dp, pr, NULL, qe, &info, &err) == 0);
  CHECK(arm_equilibrium(ms, ds, pr, NULL, qes, &info, &err) == 0);
  for (int i = 0; i < 8; i++) CHECK_NEAR(qes[i], qe[i], 1e-12);
  /* a step response, integrated tightly enough that both solutions are within 1e-10 of
   * the exact one */
  dp->rtol = ds->rtol = 1e-11;
  dp->atol = ds->atol = 1e-13;
  arm_data_set_pressures(dp, pr[0], pr[1], &err);
  CHECK(arm_data_set_pressure_vector(ds, pr, 2, &err) == 0);
  for (int k = 1; k <= 4; k++) {
    CHECK(arm_integrate(dp, 0.25 * k) == 0 && arm_integrate(ds, 0.25 * k) == 0);
    for (int i = 0; i < 8; i++) CHECK_NEAR(ds->q[i], dp->q[i], 1e-9);
  }
  arm_data_free(dp);
  arm_data_free(ds);
  arm_model_free(mp);
  arm_model_free(ms);
}

/* total energy T + V - W: the pressures' work is conservative while they stay */
static double energy(const ArmModel *m, ArmData *d, const double *p) {
  return arm_kinetic_energy(m, d, d->q, d->qd) + arm_potential_energy(m, d, d->q, p) -
         arm_pressure_work(m, d->q, p);
}

/* Without damping the energy stays within 1e-6 of its scale over 2 s, from random
 * states (section and octarm); with damping it never rises */
static void test_spatial_energy(void) {
  ArmError err = {0};
  srand(11);
  for (int damped = 0; damped < 2; damped++)
    for (int arm = ARM_ARM_SECTION; arm <= ARM_ARM_OCTARM; arm++) {
      ArmModel *m = spatial((ArmKind)arm, arm == ARM_ARM_OCTARM ? 3 : 1, 3, damped, &err);
      CHECK(m);
      ArmData *d = arm_data_create(m);
      double p[ARM_MAX_PRESSURES];
      for (int i = 0; i < m->np; i++) p[i] = urand(PA, 448);
      for (int k = 0; k < m->n; k++) {
        double *qk = d->q + m->qadr[k], *qdk = d->qd + m->qadr[k];
        qk[0] *= urand(0.9, 1.1);
        for (int c = 1; c < m->nv[k]; c++) qk[c] = urand(-0.3, 0.3);
        for (int c = 0; c < m->nv[k]; c++) qdk[c] = urand(-0.5, 0.5);
      }
      CHECK(arm_data_set_pressure_vector(d, p, m->np, &err) == 0);
      d->rtol = 1e-10;
      d->atol = 1e-12;
      const double E0 = energy(m, d, p);
      /* the scale: the largest of T, the springs' and gravity's energy at the start */
      const double scale = fmax(fabs(arm_kinetic_energy(m, d, d->q, d->qd)), fabs(arm_potential_energy(m, d, d->q, p)));
      double drift = 0, last = E0, rise = 0;
      for (int k = 1; k <= 40; k++) {
        CHECK(arm_integrate(d, 0.05 * k) == 0);
        const double E = energy(m, d, p);
        drift = fmax(drift, fabs(E - E0));
        rise = fmax(rise, E - last);
        last = E;
      }
      printf("  %s, %s: energy %s %.2g of %.3g J\n", arm_kind_name(m->arm), damped ? "damped" : "undamped",
             damped ? "rose at most" : "drifted", damped ? rise : drift, scale);
      if (damped) CHECK(rise <= 1e-9 * scale && last < E0); /* the integrator's noise, 1e-10 */
      else CHECK(drift <= 1e-6 * scale);
      arm_data_free(d);
      arm_model_free(m);
    }
}

static ArmSectionShape steady_shape(const ArmModel *m, ArmData *d, const double *p, double *q) {
  ArmEquilibrium info;
  ArmError err = {0};
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  memset(sh, 0, sizeof sh);
  if (arm_equilibrium(m, d, p, NULL, q, &info, &err) != 0) {
    fprintf(stderr, "  %s\n", err.message);
    sh[0].s = NAN;
    return sh[0];
  }
  arm_section_shapes(m, q, sh);
  return sh[m->nsec - 1];
}

/* Equal pressures give no bend; the pressure pattern turned by one actuator turns phi
 * by 120 deg and keeps theta and s */
static void test_spatial_symmetry(void) {
  ArmError err = {0};
  ArmModel *m = spatial(ARM_ARM_SECTION, 1, 3, 1, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  double q[ARM_MAX_Q];
  const double eq[3] = {300, 300, 300};
  ArmSectionShape a = steady_shape(m, d, eq, q);
  CHECK(a.s > 0.3937 && a.theta < 1e-12);
  const double p0[3] = {350, 200, PA}, p1[3] = {PA, 350, 200}, p2[3] = {200, PA, 350};
  a = steady_shape(m, d, p0, q);
  ArmSectionShape b = steady_shape(m, d, p1, q), c = steady_shape(m, d, p2, q);
  printf("  theta %.4f deg, phi %.4f, %.4f, %.4f deg\n", a.theta * 180 / M_PI, a.phi * 180 / M_PI,
         b.phi * 180 / M_PI, c.phi * 180 / M_PI);
  CHECK(a.theta > 0.1);
  /* the bend points away from the highest pressure (actuator 1 at 90 deg): near -90 */
  CHECK(cos(a.phi - (-M_PI / 2)) > 0.8);
  CHECK_NEAR(b.theta, a.theta, 1e-9);
  CHECK_NEAR(c.theta, a.theta, 1e-9);
  CHECK_NEAR(b.s, a.s, 1e-11);
  CHECK_NEAR(remainder(b.phi - a.phi - 2 * M_PI / 3, 2 * M_PI), 0, 1e-9);
  CHECK_NEAR(remainder(c.phi - a.phi + 2 * M_PI / 3, 2 * M_PI), 0, 1e-9);
  arm_data_free(d);
  arm_model_free(m);
}

/* total potential U = springs + gravity - pressure work, from positions alone */
static double potential(const ArmModel *m, ArmData *d, const double *q, const double *p) {
  return arm_potential_energy(m, d, q, p) - arm_pressure_work(m, q, p);
}

/* The steady state (KINSOL on the generalized forces) is where an independent Newton
 * minimization of U, on its finite-difference gradient and Hessian, lands; the Hessian
 * there is positive definite (a minimum) */
static void test_equilibrium_minimizes_potential(void) {
  ArmError err = {0};
  ArmModel *m = spatial(ARM_ARM_OCTARM, 2, 2, 1, &err);
  CHECK(m && m->nq == 12);
  ArmData *d = arm_data_create(m);
  const double p[6] = {330, 120, 200, PA, 400, 250};
  double qk[ARM_MAX_Q], x[12], g[12], H[144];
  ArmEquilibrium info;
  CHECK(arm_equilibrium(m, d, p, NULL, qk, &info, &err) == 0);
  arm_rest_state(m, x);
  const int n = 12;
  int chol = -1;
  for (int it = 0; it < 30; it++) {
    const double h = 1e-4; /* U is smooth: central differences err by h^2 U''' ~ 1e-8 */
    for (int i = 0; i < n; i++) {
      double xp[12], xm[12];
      memcpy(xp, x, sizeof xp);
      memcpy(xm, x, sizeof xm);
      xp[i] += h, xm[i] -= h;
      g[i] = (potential(m, d, xp, p) - potential(m, d, xm, p)) / (2 * h);
      for (int j = 0; j <= i; j++) {
        double a[12], b[12], c[12], e[12];
        memcpy(a, x, sizeof a), memcpy(b, x, sizeof b), memcpy(c, x, sizeof c), memcpy(e, x, sizeof e);
        a[i] += h, a[j] += h;
        b[i] += h, b[j] -= h;
        c[i] -= h, c[j] += h;
        e[i] -= h, e[j] -= h;
        H[i * n + j] = H[j * n + i] = (potential(m, d, a, p) - potential(m, d, b, p) -
                                       potential(m, d, c, p) + potential(m, d, e, p)) / (4 * h * h);
      }
    }
    for (int i = 0; i < n; i++) g[i] = -g[i];
    chol = arm_cholesky_solve(H, n, g);
    if (chol) break;
    double step = 0;
    for (int i = 0; i < n; i++) x[i] += g[i], step = fmax(step, fabs(g[i]));
    if (step < 1e-12) break;
  }
  CHECK(chol == 0); /* positive definite all the way: a minimum */
  double worst = 0;
  for (int i = 0; i < n; i++) worst = fmax(worst, fabs(x[i] - qk[i]));
  printf("  KINSOL vs Newton on U: %.2g (m, rad)\n", worst);
  /* the difference gradient's error (h^2 U''' / 6 ~ 1e-9 N) over the stiffness (~10 N m) */
  CHECK(worst < 1e-7);
  arm_data_free(d);
  arm_model_free(m);
}

/* The steady tip converges with the modules per section: 3, 6, 12, 24 */
static void test_spatial_convergence(void) {
  ArmError err = {0};
  const double p[3] = {330, 200, PA};
  double tip[4][3];
  const int ns[4] = {3, 6, 12, 24};
  for (int k = 0; k < 4; k++) {
    ArmModel *m = spatial(ARM_ARM_SECTION, 1, ns[k], 1, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    double q[ARM_MAX_Q];
    ArmSectionShape sh = steady_shape(m, d, p, q);
    CHECK(isfinite(sh.s));
    memcpy(tip[k], sh.tip, sizeof tip[k]);
    arm_data_free(d);
    arm_model_free(m);
  }
  double diff[3];
  for (int k = 0; k < 3; k++)
    diff[k] = hypot(hypot(tip[k + 1][0] - tip[k][0], tip[k + 1][1] - tip[k][1]), tip[k + 1][2] - tip[k][2]);
  printf("  tip changes 3->6->12->24: %.3g, %.3g, %.3g m (ratios %.3f, %.3f)\n", diff[0], diff[1],
         diff[2], diff[1] / diff[0], diff[2] / diff[1]);
  /* first order in 1/N: each change about half the one before */
  CHECK(diff[0] > 1e-5);
  CHECK(diff[1] / diff[0] > 0.35 && diff[1] / diff[0] < 0.6);
  CHECK(diff[2] / diff[1] > 0.35 && diff[2] / diff[1] < 0.6);
}

/* the document: params --arm octarm reads back unchanged; errors name sections.J.KEY */
static void test_spatial_document(void) {
  static char first[1 << 16];
  char path[64], cmd[256];
  snprintf(path, sizeof path, "/tmp/armsim_octarm.%d.json", (int)getpid());
  CHECK(harness_run("params --arm octarm") == 0);
  memcpy(first, harness_out, sizeof first - 1);
  first[sizeof first - 1] = 0;
  FILE *f = fopen(path, "w");
  CHECK(f && fputs(first, f) >= 0 && fclose(f) == 0);
  snprintf(cmd, sizeof cmd, "params --params %s", path);
  const int rc = harness_run(cmd);
  unlink(path);
  CHECK(rc == 0 && strcmp(first, harness_out) == 0);
  CHECK(strstr(first, "\"arm\":\t\"octarm\"") && strstr(first, "\"gravity_vector\""));
  CHECK(harness_run("params --arm octarm --set sections.2.actuator_radius=2") == 2);
  CHECK(strstr(harness_err, "sections.2.actuator_radius: 2 is outside (0, 1] m"));
  CHECK(harness_run("params --arm octarm --set sections.4.modules=2") == 2);
  CHECK(strstr(harness_err, "sections.4.modules: section 4 of 3"));
  CHECK(harness_run("equilibrium --arm octarm --pressures 300,101.325") == 2);
  CHECK(strstr(harness_err, "--pressures: expects 9 finite numbers"));
  CHECK(harness_run("equilibrium --arm section --pressures 300,101.325,500") == 2);
  CHECK(strstr(harness_err, "--pressures p_1_3: 500 kPa is outside the working range [101.325, 448.15] kPa"));
  /* plot: s(t) and section 1's theta(t) of a spatial arm; the tables' plots refused */
  snprintf(cmd, sizeof cmd, "plot --arm section --pressures 300,101.325,101.325 --t-end 1 --out %s.png", path);
  CHECK(harness_run(cmd) == 0);
  char png_path[80];
  snprintf(png_path, sizeof png_path, "%s.png", path);
  static char png[1 << 16];
  harness_slurp(png_path, png, sizeof png);
  unlink(png_path);
  CHECK(!memcmp(png, "\x89PNG", 4));
  CHECK(harness_run("plot --arm octarm --validation --out /tmp/armsim_never.png") == 2);
  CHECK(strstr(harness_err, "--validation: an arm of two pressures"));
  CHECK(harness_run("calibrate --arm octarm") == 2);
  CHECK(strstr(harness_err, "--arm: calibrate compares steady states with measurements of two pressures"));
  /* sweep: 3^3 rows in lexicographic order; equal pressures do not bend, and turning a
   * pattern by one actuator keeps kappa (rows 1 = (0,0,1) and 3 = (0,1,0) of the grid) */
  CHECK(harness_run("sweep --arm section --grid 3") == 0);
  CHECK(!strncmp(harness_out, "p_1_1,p_1_2,p_1_3,s_1,kappa_1,phi_deg_1,tip_x,tip_y,tip_z\n", 57));
  double row[27][9];
  const char *line = strchr(harness_out, '\n') + 1;
  int rows = 0;
  for (; rows < 27 && *line; rows++) {
    for (int c = 0; c < 9; c++) {
      char *end;
      row[rows][c] = strtod(line, &end);
      line = end + 1;
    }
  }
  CHECK(rows == 27 && *line == 0);
  CHECK(row[13][1] == row[13][0] && fabs(row[13][4]) < 1e-9); /* the middle point, all equal */
  CHECK_NEAR(row[1][4], row[3][4], 1e-9);
  CHECK_NEAR(remainder(row[3][5] - row[1][5] + 120, 360), 0, 1e-6);
  CHECK(harness_run("sweep --arm octarm --grid 5 --format json --out /tmp/armsim_never.csv") == 2);
  CHECK(strstr(harness_err, "--grid: 5^9 = 1953125 steady states, more than the 200000 held in memory"));
  CHECK(access("/tmp/armsim_never.csv", F_OK) != 0);
  CHECK(harness_run("render --arm octarm --out /tmp/armsim_never.png") == 2);
  CHECK(strstr(harness_err, "--pressures is required (9 values"));
  CHECK(access("/tmp/armsim_never.png", F_OK) != 0); /* refused: nothing written */
  /* simulate's columns, in the names */
  CHECK(harness_run("simulate --arm octarm --modules 2 --pressures 300,101.325,101.325,101.325,101.325,101.325,"
                    "101.325,101.325,101.325 --t-end 0.1 --dt 0.05") == 0);
  CHECK(!strncmp(harness_out, "t,s_1_1,bx_1_1,by_1_1,s_1_2,", 28));
  CHECK(strstr(harness_out, ",by_3_2,sdot_1_1,bxdot_1_1,bydot_1_1,"));
  CHECK(strstr(harness_out, ",bydot_3_2,s_1,kappa_1,phi_deg_1,s_2,kappa_2,phi_deg_2,s_3,kappa_3,phi_deg_3,"
                            "tip_x,tip_y,tip_z,p_1_1,p_1_2,p_1_3,p_2_1,"));
  CHECK(strstr(harness_out, ",p_3_3,energy,dissipated\n"));
}

/* slowest decay rate (1/s) of the full linearized dynamics at the steady state of p */
static double slowest_decay(const ArmModel *m, const double *p) {
  ArmData *d = arm_data_create(m);
  double q[ARM_MAX_Q];
  ArmEquilibrium info;
  ArmError err = {0};
  ArmMode *modes = malloc(sizeof *modes * 2 * (size_t)m->nq);
  double rate = NAN;
  int n;
  if (arm_equilibrium(m, d, p, NULL, q, &info, &err) == 0 && (n = arm_modes(m, d, q, p, modes, &err)) > 0) {
    rate = INFINITY;
    for (int k = 0; k < n; k++) rate = fmin(rate, -modes[k].re);
  }
  free(modes);
  arm_data_free(d);
  return rate;
}

/* The bending dampers' default on Octarm VI: the scale at which its slowest motion
 * decays fastest (0.8 and 1.25 times it are both slower, by the full dynamics' modes,
 * independently of the search's reduced bending system), and a step settles: the
 * section's curvature within 1% of its steady value after 15 s */
static void test_octarm_damping_default(void) {
  ArmError err = {0};
  ArmModel *m = spatial(ARM_ARM_OCTARM, 3, 3, 1, &err);
  CHECK(m);
  double p[9];
  for (int i = 0; i < 9; i++) p[i] = PA;
  const double best = slowest_decay(m, p);
  double other[2];
  for (int side = 0; side < 2; side++) {
    ArmParams q = m->par;
    for (int j = 0; j < 3; j++) {
      double c[ARM_MAX_SECTION_MODULES];
      for (int i = 0; i < 3; i++) c[i] = q.sections[j].bending_damping[i] * (side ? 1.25 : 0.8);
      CHECK(arm_params_set_section_list(&q, j, "bending_damping", c, 3, &err) == 0);
    }
    ArmModel *mm = arm_model_create(&q, &err);
    CHECK(mm);
    other[side] = slowest_decay(mm, p);
    arm_model_free(mm);
  }
  printf("  slowest decay: %.4f 1/s at the default, %.4f at 0.8x, %.4f at 1.25x\n", best, other[0], other[1]);
  CHECK(best > other[0] && best > other[1]);
  CHECK(best > 0.1); /* settles in seconds, not the minutes of an overdamped creep */
  /* a step on the first section's first actuator */
  p[0] = 300;
  ArmData *d = arm_data_create(m);
  double qe[ARM_MAX_Q];
  ArmSectionShape now[ARM_MAX_SECTIONS], want[ARM_MAX_SECTIONS];
  steady_shape(m, d, p, qe);
  arm_section_shapes(m, qe, want);
  arm_data_reset(d);
  CHECK(arm_data_set_pressure_vector(d, p, 9, &err) == 0);
  if (arm_integrate(d, 15)) fprintf(stderr, "  %s\n", d->error);
  CHECK(!d->failed);
  arm_section_shapes(m, d->q, now);
  printf("  kappa_1 after 15 s: %.5f of %.5f 1/m\n", now[0].kappa, want[0].kappa);
  CHECK(fabs(now[0].kappa - want[0].kappa) < 0.01 * want[0].kappa);
  arm_data_free(d);
  arm_model_free(m);
}

/* The inverse: a section's shape gives back the pressures that made it (3 for 3, so
 * unique); Octarm's tip is reached within 0.1 mm with no more sum of (p - p_atm)^2 than
 * the pressures that made it; a point out of reach exits 2 with the nearest */
static void test_spatial_inverse(void) {
  ArmError err = {0};
  ArmModel *m = spatial(ARM_ARM_SECTION, 1, 3, 1, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  const double made[3] = {320, 140, 210};
  double q[ARM_MAX_Q], p[ARM_MAX_PRESSURES], got[3];
  ArmSectionShape sh = steady_shape(m, d, made, q);
  const double target[3] = {sh.s, sh.theta * cos(sh.phi), sh.theta * sin(sh.phi)};
  for (int i = 0; i < 3; i++) p[i] = PA;
  CHECK(arm_inverse_reach(m, d, 0, target, p, q, got, &err) == 0);
  /* KINSOL's 1e-11 N residual and the least squares' tolerance: 1e-6 kPa measured */
  for (int a = 0; a < 3; a++) CHECK_NEAR(p[a], made[a], 1e-3);
  arm_data_free(d);
  arm_model_free(m);

  m = spatial(ARM_ARM_OCTARM, 3, 3, 1, &err);
  CHECK(m);
  d = arm_data_create(m);
  const double made9[9] = {101.325, 300, 101.325, 101.325, 300, 101.325, 101.325, 300, 101.325};
  sh = steady_shape(m, d, made9, q);
  for (int i = 0; i < 9; i++) p[i] = PA;
  CHECK(arm_inverse_reach(m, d, -1, sh.tip, p, q, got, &err) == 0);
  double norm_made = 0, norm_got = 0, dist = 0;
  for (int i = 0; i < 9; i++) {
    norm_made += (made9[i] - PA) * (made9[i] - PA);
    norm_got += (p[i] - PA) * (p[i] - PA);
  }
  for (int k = 0; k < 3; k++) dist = fmax(dist, fabs(got[k] - sh.tip[k]));
  printf("  octarm tip within %.2g m; sum (p - p_atm)^2 %.0f kPa^2, the pressures that made it %.0f\n", dist,
         norm_got, norm_made);
  CHECK(dist < 1e-4);
  CHECK(norm_got < norm_made);
  arm_data_free(d);
  arm_model_free(m);
  /* the CLI's names, out of reach */
  CHECK(harness_run("inverse --arm octarm --tip 0,0,3") == 2);
  CHECK(strstr(harness_err, "tip (0, 0, 3) m is out of reach within [101.325, 448.15] kPa; nearest: ("));
  CHECK(harness_run("inverse --arm section --s 0.45 --kappa 1 --phi 30") == 0);
  CHECK(strstr(harness_out, "s = 0.450000 m, kappa = 1.00000 1/m, phi = 30.000 deg"));
}

/* The articulated-body forward dynamics against the composite-inertia mass matrix: at
 * random states of Octarm (A = 3), a four-actuator and a planar (A = 2) section
 * under a tilted gravity, qdd = M^-1 (Q - h - G - dV/dq - dD/dqd) as a dense Cholesky
 * solve gives it, and r(q, qd, qdd) = 0 for the inverse dynamics (RNEA) */
/* a random state of m moving, and random pressures in the working range */
static void random_moving_state(const ArmModel *m, double *q, double *qd, double *pr) {
  for (int i = 0; i < m->np; i++) pr[i] = urand(PA, 448);
  for (int k = 0; k < m->n; k++) {
    double *qk = q + m->qadr[k], *qdk = qd + m->qadr[k];
    qk[0] = urand(0.08, 0.15);
    qdk[0] = urand(-0.5, 0.5);
    for (int c = 1; c < m->nv[k]; c++) qk[c] = urand(-0.9, 0.9), qdk[c] = urand(-3, 3);
  }
}

/* the planar arm (N = 3) or Octarm VI (3 x 3) of the consistent preset, with a payload */
static ArmModel *with_payload(int octarm, double mass, double offset, const double *inertia, int damped,
                              ArmError *err) {
  ArmParams p;
  arm_params_preset(&p, "consistent", err);
  if (!damped) p.sections[0].damping_ratio = p.sections[0].bending_damping_ratio = 0;
  if (octarm) {
    arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, err);
    p.gravity_vector[0] = 3.0, p.gravity_vector[1] = -2.0, p.gravity_vector[2] = 9.0; /* m/s^2, tilted */
  }
  char v[96];
  snprintf(v, sizeof v, "%.17g", mass);
  if (arm_params_set(&p, "payload_mass", v, err)) return NULL;
  snprintf(v, sizeof v, "%.17g", offset);
  if (arm_params_set(&p, "payload_offset", v, err)) return NULL;
  snprintf(v, sizeof v, "%.17g,%.17g,%.17g", inertia[0], inertia[1], inertia[2]);
  if (arm_params_set(&p, "payload_inertia", v, err)) return NULL;
  return arm_model_create(&p, err);
}

/* A payload. A point one (no inertia, no offset) is the same mass added to the last
 * module's: the same steady state and trajectory to 1e-9 (the lists derived from the
 * masses given alike to both). One with an offset and an inertia is carried alike by
 * every algorithm: the articulated pass against M^-1 f (composite inertias and RNEA),
 * T = qd^T M qd / 2, dV/dq against differences of V; undamped, it conserves energy. */
static void test_payload(void) {
  ArmError err = {0};
  srand(31);
  const double none[3] = {0, 0, 0}, J[3] = {2e-3, 3e-3, 1e-3}; /* kg m^2 */
  for (int octarm = 0; octarm < 2; octarm++) {
    ArmModel *mp = with_payload(octarm, 0.3, 0, none, 1, &err);
    CHECK(mp && mp->payload);
    /* the same arm with 0.3 kg more on its last module, every derived list given */
    ArmParams p = mp->par;
    CHECK(arm_params_set(&p, "payload_mass", "0", &err) == 0);
    for (int j = 0; j < p.nsections; j++) {
      ArmSectionParams *S = &p.sections[j];
      const int n = S->modules;
      double masses[ARM_MAX_SECTION_MODULES];
      memcpy(masses, S->masses, sizeof masses);
      if (j == p.nsections - 1) masses[n - 1] += 0.3;
      const char *keys[4] = {"inertias", "damping", "bending_damping", "masses"};
      const double *lists[4] = {S->inertias, S->damping, S->bending_damping, masses};
      for (int l = 0; l < 4; l++) { /* the planar document's keys, or section J's; the
                                      * bending dampers' default last (below) */
        if (l == 2) continue;
        char key[64], v[ARM_MAX_SECTION_MODULES * 26] = "";
        if (octarm) snprintf(key, sizeof key, "sections.%d.%s", j + 1, keys[l]);
        else snprintf(key, sizeof key, "%s", keys[l]);
        for (int i = 0; i < n; i++) snprintf(v + strlen(v), sizeof v - strlen(v), "%s%.17g", i ? "," : "", lists[l][i]);
        CHECK(arm_params_set(&p, key, v, &err) == 0);
      }
    }
    ArmModel *mm = arm_model_create(&p, &err);
    CHECK(mm && !mm->payload && mm->nq == mp->nq);
    /* the dampers' default, derived for each: the payload hangs as tip mass there too */
    double worst_b = 0;
    for (int k = 0; k < mp->n; k++) worst_b = fmax(worst_b, fabs(mm->bend_damp[k] / mp->bend_damp[k] - 1));
    printf("  the bending dampers' default alike within %.2g\n", worst_b);
    /* the searches stop within 1e-9 (critical) and 1e-7 (settling) of the scale; the
     * two follow one path up to rounding (1e-11 here) */
    CHECK(worst_b < 1e-6);
    for (int j = 0; j < p.nsections; j++) { /* and given alike from here on */
      char key[64], v[ARM_MAX_SECTION_MODULES * 26] = "";
      const ArmSectionParams *S = &mp->par.sections[j];
      if (octarm) snprintf(key, sizeof key, "sections.%d.bending_damping", j + 1);
      else snprintf(key, sizeof key, "bending_damping");
      for (int i = 0; i < S->modules; i++) snprintf(v + strlen(v), sizeof v - strlen(v), "%s%.17g", i ? "," : "", S->bending_damping[i]);
      CHECK(arm_params_set(&p, key, v, &err) == 0);
    }
    arm_model_free(mm);
    mm = arm_model_create(&p, &err);
    CHECK(mm);
    ArmData *dp = arm_data_create(mp), *dm = arm_data_create(mm);
    double pr[ARM_MAX_PRESSURES], qp[ARM_MAX_Q], qm[ARM_MAX_Q];
    for (int i = 0; i < mp->np; i++) pr[i] = urand(150, 400);
    ArmEquilibrium info;
    CHECK(arm_equilibrium(mp, dp, pr, NULL, qp, &info, &err) == 0);
    CHECK(arm_equilibrium(mm, dm, pr, NULL, qm, &info, &err) == 0);
    double worst = 0;
    for (int i = 0; i < mp->nq; i++) worst = fmax(worst, fabs(qp[i] - qm[i]));
    CHECK(arm_data_set_pressure_vector(dp, pr, mp->np, &err) == 0);
    CHECK(arm_data_set_pressure_vector(dm, pr, mm->np, &err) == 0);
    dp->rtol = dm->rtol = 1e-10;
    dp->atol = dm->atol = 1e-12;
    CHECK(arm_integrate(dp, 1.0) == 0 && arm_integrate(dm, 1.0) == 0);
    double worst_t = 0;
    for (int i = 0; i < mp->nq; i++) worst_t = fmax(worst_t, fabs(dp->q[i] - dm->q[i]));
    printf("  %s: a 0.3 kg point payload against 0.3 kg more on the last module: steady q within %.2g, "
           "q at 1 s within %.2g\n", octarm ? "Octarm VI 3 x 3" : "planar N = 3", worst, worst_t);
    CHECK(worst < 1e-9 && worst_t < 1e-9); /* the same sums in another order: ~1e-15 */
    arm_data_free(dp);
    arm_data_free(dm);
    arm_model_free(mp);
    arm_model_free(mm);

    /* an offset payload with inertia, at random states */
    ArmModel *m = with_payload(octarm, 0.3, 0.05, J, 1, &err);
    CHECK(m && m->payload);
    ArmData *d = arm_data_create(m);
    const int nq = m->nq;
    double *M = malloc(sizeof(double) * (size_t)nq * nq), q[ARM_MAX_Q], qd[ARM_MAX_Q], aba[ARM_MAX_Q],
           f[ARM_MAX_Q], r[ARM_MAX_Q], zero[ARM_MAX_Q] = {0}, dV[ARM_MAX_Q];
    double w_aba = 0, w_r = 0, w_T = 0, w_V = 0;
    for (int trial = 0; trial < 10; trial++) {
      random_moving_state(m, q, qd, pr);
      CHECK(arm_accel(m, d, q, qd, pr, aba) == 0);
      arm_inverse_dynamics(m, d, q, qd, zero, pr, f);
      double fm = 0, am = 0;
      for (int i = 0; i < nq; i++) f[i] = -f[i], fm = fmax(fm, fabs(f[i]));
      arm_mass(m, d, q, M);
      double T2 = 0; /* qd^T M qd */
      for (int i = 0; i < nq; i++)
        for (int j = 0; j < nq; j++) T2 += qd[i] * M[(size_t)i * nq + j] * qd[j];
      w_T = fmax(w_T, fabs(arm_kinetic_energy(m, d, q, qd) - 0.5 * T2) / (0.5 * T2));
      CHECK(arm_cholesky_solve(M, nq, f) == 0);
      arm_inverse_dynamics(m, d, q, qd, aba, pr, r);
      for (int i = 0; i < nq; i++) am = fmax(am, fabs(f[i]));
      for (int i = 0; i < nq; i++) w_aba = fmax(w_aba, fabs(aba[i] - f[i]) / am), w_r = fmax(w_r, fabs(r[i]) / fm);
      /* dV/dq against central differences of V (h = 1e-6: truncation ~1e-12, rounding
       * ~1e-16 V / h ~1e-10 of the gradient) */
      arm_potential_gradient(m, d, q, pr, dV);
      double gm = 0;
      for (int i = 0; i < nq; i++) gm = fmax(gm, fabs(dV[i]));
      for (int i = 0; i < nq; i++) {
        const double keep = q[i], h = 1e-6;
        q[i] = keep + h;
        const double Vp = arm_potential_energy(m, d, q, pr);
        q[i] = keep - h;
        const double Vm = arm_potential_energy(m, d, q, pr);
        q[i] = keep;
        w_V = fmax(w_V, fabs((Vp - Vm) / (2 * h) - dV[i]) / gm);
      }
    }
    printf("  offset 0.05 m, inertia (2, 3, 1) g m^2: qdd within %.2g of M^-1 f, RNEA residual %.2g, "
           "T within %.2g of qd^T M qd / 2, dV/dq within %.2g of differences\n", w_aba, w_r, w_T, w_V);
    /* rounding, as in the articulated-body test; T: sums of ~1e-16 each; dV: above */
    CHECK(w_aba < 1e-9 && w_r < 1e-10 && w_T < 1e-12 && w_V < 1e-7);
    free(M);
    arm_data_free(d);
    arm_model_free(m);

    /* undamped, from a random state: the energy stays within 1e-6 of its scale over 2 s */
    m = with_payload(octarm, 0.3, 0.05, J, 0, &err);
    CHECK(m);
    d = arm_data_create(m);
    for (int i = 0; i < m->np; i++) pr[i] = urand(PA, 448);
    for (int k = 0; k < m->n; k++) {
      double *qk = d->q + m->qadr[k], *qdk = d->qd + m->qadr[k];
      for (int c = 1; c < m->nv[k]; c++) qk[c] = urand(-0.3, 0.3);
      for (int c = 0; c < m->nv[k]; c++) qdk[c] = urand(-0.5, 0.5);
    }
    CHECK(arm_data_set_pressure_vector(d, pr, m->np, &err) == 0);
    d->rtol = 1e-10;
    d->atol = 1e-12;
    const double E0 = energy(m, d, pr);
    const double scale = fmax(fabs(arm_kinetic_energy(m, d, d->q, d->qd)), fabs(arm_potential_energy(m, d, d->q, pr)));
    double drift = 0;
    for (int k = 1; k <= 40; k++) {
      CHECK(arm_integrate(d, 0.05 * k) == 0);
      drift = fmax(drift, fabs(energy(m, d, pr) - E0));
    }
    printf("  undamped: energy drifted %.2g of %.3g J over 2 s\n", drift, scale);
    CHECK(drift <= 1e-6 * scale); /* rtol 1e-10 over 2 s: ~1e-8 */
    arm_data_free(d);
    arm_model_free(m);
  }
}

static void test_articulated_body(void) {
  ArmError err = {0};
  srand(23);
  for (int kind = 0; kind < 3; kind++) {
    ArmParams p;
    arm_params_preset(&p, "consistent", &err);
    arm_params_set_section_modules(&p, 4);
    p.gravity_vector[0] = 3.0, p.gravity_vector[1] = -2.0, p.gravity_vector[2] = 9.0; /* m/s^2 */
    arm_params_set_arm(&p, kind == 0 ? ARM_ARM_OCTARM : ARM_ARM_SECTION, kind == 0 ? 3 : 1, &err);
    if (kind == 1) CHECK(arm_params_set_section(&p, 0, "actuators", "4", &err) == 0);
    if (kind == 2) CHECK(arm_params_set_section(&p, 0, "actuators", "2", &err) == 0);
    ArmModel *m = arm_model_create(&p, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    const int nq = m->nq;
    double *M = malloc(sizeof(double) * (size_t)nq * nq), q[ARM_MAX_Q], qd[ARM_MAX_Q], aba[ARM_MAX_Q],
           f[ARM_MAX_Q], r[ARM_MAX_Q], zero[ARM_MAX_Q] = {0}, pr[ARM_MAX_PRESSURES];
    double worst = 0, worst_r = 0;
    for (int trial = 0; trial < 10; trial++) {
      random_moving_state(m, q, qd, pr);
      CHECK(arm_accel(m, d, q, qd, pr, aba) == 0);
      arm_inverse_dynamics(m, d, q, qd, zero, pr, f); /* M 0 - f */
      double fmax_ = 0;
      for (int i = 0; i < nq; i++) f[i] = -f[i], fmax_ = fmax(fmax_, fabs(f[i]));
      arm_mass(m, d, q, M);
      CHECK(arm_cholesky_solve(M, nq, f) == 0);
      arm_inverse_dynamics(m, d, q, qd, aba, pr, r);
      double qmax = 0;
      for (int i = 0; i < nq; i++) qmax = fmax(qmax, fabs(f[i]));
      for (int i = 0; i < nq; i++) {
        worst = fmax(worst, fabs(aba[i] - f[i]) / qmax);
        worst_r = fmax(worst_r, fabs(r[i]) / fmax_);
      }
    }
    printf("  %s, %d actuators: qdd within %.2g of M^-1 f (of its largest), residual %.2g of the "
           "largest force\n", arm_kind_name(m->arm), m->sec[0].actuators, worst, worst_r);
    /* both are rounding: the two solutions' residuals are ~1e-13 of the forces, and M
     * (axial against bending inertias) amplifies them by its conditioning, ~1e3 */
    CHECK(worst < 1e-9 && worst_r < 1e-10);
    free(M);
    arm_data_free(d);
    arm_model_free(m);
  }
}

const TestCase spatial_tests[] = {
    {"spatial: articulated-body dynamics solve M qdd = f", test_articulated_body},
    {"payload: a point one is tip mass; every algorithm carries an offset one", test_payload},
    {"spatial: the planar model is its A = 2 section", test_planar_from_spatial},
    {"spatial: energy without damping, dissipation with", test_spatial_energy},
    {"spatial: equal pressures, turned patterns", test_spatial_symmetry},
    {"spatial: steady state is the potential's minimum", test_equilibrium_minimizes_potential},
    {"spatial: steady tip converges with N", test_spatial_convergence},
    {"spatial: Octarm's bends settle fastest at the default dampers", test_octarm_damping_default},
    {"spatial: inverse statics, a section's shape and Octarm's tip", test_spatial_inverse},
    {"spatial: the document, the CLI's names and errors", test_spatial_document},
    {NULL, NULL},
};
