/* Model tests: the paper's equations transcribed literally, the O(N) dynamics against
 * the mass matrix, energy, symmetry, equilibrium and convergence in N. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>
#include <float.h>

#include "harness.h"
#include "model/calibrate.h"
#include "model/params_io.h"
#include "model/report.h"
#include "model/linalg.h"
#include "model/joint.h"
#include "model/model.h"

#define NMAX (2 * ARM_MAX_MODULES)

static unsigned rng_state = 12345;
static double urand(double lo, double hi) { /* deterministic, so failures repeat */
  rng_state = rng_state * 1103515245u + 12345u;
  return lo + (hi - lo) * ((rng_state >> 8) & 0xffffff) / (double)0xffffff;
}

static ArmModel *make_model(const char *preset, int n, const char *kin, const char *act,
                            const char *rot, double gravity) {
  ArmParams p;
  ArmError err = {0};
  if (arm_params_preset(&p, preset, &err)) return NULL;
  arm_params_set_section_modules(&p, n);
  p.gravity_vector[2] = gravity;
  if ((kin && arm_params_set(&p, "kinematics", kin, &err)) ||
      (act && arm_params_set(&p, "actuation", act, &err)) ||
      (rot && arm_params_set(&p, "rotation", rot, &err)))
    return NULL;
  ArmModel *m = arm_model_create(&p, &err);
  if (!m) fprintf(stderr, "  model: %s\n", err.message);
  return m;
}

/* the planar arm's q in the paper's order (s1..sN, theta1..thetaN) from and to the
 * model's (s, theta per module): the view's coordinates */
static void from_paper(const ArmModel *m, const double *pq, double *q) {
  ArmError err;
  arm_q_from_view(m, pq, m->view.ncoord, "q", q, &err);
}
static void to_paper(const ArmModel *m, const double *q, double *pq) { arm_q_to_view(m, q, pq); }
/* module i's length and bend in the model's q */
#define S_OF(m, q, i) ((q)[(m)->qadr[i]])
#define TH_OF(m, q, i) ((q)[(m)->qadr[i] + 1])

/* a random state in the paper's order */
static void random_paper_state(const ArmModel *m, double *q, double *qd, double th_max) {
  for (int i = 0; i < m->n; i++) {
    q[i] = m->sec[0].s0 * urand(0.8, 1.3);
    q[m->n + i] = urand(-th_max, th_max);
    if (qd) {
      qd[i] = urand(-0.2, 0.2);
      qd[m->n + i] = urand(-2, 2);
    }
  }
}

/* the same in the model's q */
static void random_state(const ArmModel *m, double *q, double *qd, double th_max) {
  double pq[NMAX], pqd[NMAX];
  random_paper_state(m, pq, qd ? pqd : NULL, th_max);
  from_paper(m, pq, q);
  if (qd) from_paper(m, pqd, qd);
}

/* --- the paper's equations for N = 3, as printed (lever read as l/2, module 1's sign fixed) ---
 *
 * Every number below is written here, not taken from the code under test: Table I
 * (D = 0.0127 m, l = 2 D, rest length 0.3937 m, masses 0.14/0.08/0.14 kg), the paper's
 * force F = 0.1 pi D^2/4 (p - p_atm) and a linear stiffness k_act = 250 + 1.0 (p - p_atm)
 * N/m (data/params/table1.json), module springs 3 k_act, gravity 9.81 m/s^2. */
#define PAPER_D 0.0127
#define PAPER_LEVER 0.0127         /* l/2, m */
#define PAPER_S0 (0.3937 / 3)      /* m */
#define PAPER_G 9.81
static const double paper_mass[3] = {0.14, 0.08, 0.14};
static double paper_F(double p_kpa) { return 0.1 * M_PI * PAPER_D * PAPER_D / 4 * (p_kpa - 101.325) * 1e3; }
static double paper_k(double p_kpa) { return 250 + 1.0 * (p_kpa - 101.325); }
static double paper_I(int k) { return paper_mass[k] * PAPER_LEVER * PAPER_LEVER; }

/* the paper preset with the numbers above */
static ArmModel *paper_model(void) {
  ArmParams p;
  ArmError err = {0};
  if (arm_params_preset(&p, "paper", &err)) return NULL;
  p.force_gain = 0.1;
  p.k0 = 250;
  p.k1 = 1.0;
  p.gravity_vector[2] = PAPER_G;
  ArmModel *m = arm_model_create(&p, &err);
  if (!m) fprintf(stderr, "  model: %s\n", err.message);
  return m;
}

static double eq4_kinetic(const ArmModel *m, const double *q, const double *qd) {
  const double s2 = q[1], s3 = q[2], t1 = q[3], t2 = q[4];
  const double sd1 = qd[0], sd2 = qd[1], sd3 = qd[2], td1 = qd[3], td2 = qd[4], td3 = qd[5];
  (void)m;
  const double m1 = paper_mass[0], m2 = paper_mass[1], m3 = paper_mass[2];
  const double I1 = paper_I(0), I2 = paper_I(1), I3 = paper_I(2);
  const double a = sd2 * sin(t1) + s2 * cos(t1) * td1;
  const double b = sd1 + sd2 * cos(t1) - s2 * sin(t1) * td1;
  const double c = a + sd3 * sin(t1 + t2) + s3 * cos(t1 + t2) * td1 + s3 * cos(t1 + t2) * td2;
  const double e = b + sd3 * cos(t1 + t2) - s3 * sin(t1 + t2) * td1 - s3 * sin(t1 + t2) * td2;
  return 0.5 * m1 * sd1 * sd1 + 0.5 * m2 * (a * a + b * b) + 0.5 * m3 * (c * c + e * e) +
         0.5 * I1 * td1 * td1 + 0.5 * I2 * (td1 * td1 + td2 * td2) +
         0.5 * I3 * (td1 * td1 + td2 * td2 + td3 * td3);
}

static double eq5_potential(const ArmModel *m, const double *q, double p1, double p2) {
  const double s1 = q[0], s2 = q[1], s3 = q[2], t1 = q[3], t2 = q[4], t3 = q[5];
  (void)m;
  const double g = PAPER_G, L = PAPER_LEVER, s0 = PAPER_S0;
  const double k1 = 3 * paper_k(p1), k2 = 3 * paper_k(p2);
  const double m1 = paper_mass[0], m2 = paper_mass[1], m3 = paper_mass[2];
  double V = -m1 * g * s1 - m2 * g * (s1 + s2 * cos(t1)) -
             m3 * g * (s1 + s2 * cos(t1) + s3 * cos(t1 + t2));
  V += 0.5 * k1 * pow(s1 + L * t1 - s0, 2) + 0.5 * k2 * pow(s1 - L * t1 - s0, 2);
  V += 0.5 * k1 * pow(s2 + L * t2 - s0, 2) + 0.5 * k2 * pow(s2 - L * t2 - s0, 2);
  V += 0.5 * k1 * pow(s3 + L * t3 - s0, 2) + 0.5 * k2 * pow(s3 - L * t3 - s0, 2);
  return V;
}

static void eq7_12_forces(const ArmModel *m, const double *q, double p1, double p2, double *Q) {
  (void)m;
  const double s2 = q[1], t1 = q[3], t2 = q[4], L = PAPER_LEVER;
  const double F1 = paper_F(p1), F2 = paper_F(p2); /* F_1i, F_2i, same in every module */
  Q[0] = F1 + F2 + (F1 + F2) * cos(t1) + (F1 + F2) * cos(t1 + t2);
  Q[1] = F1 + F2 + (F1 + F2) * cos(t2);
  Q[2] = F1 + F2;
  Q[3] = L * (F1 - F2) + L * (F1 - F2) + L * (F1 - F2) + s2 * sin(t2) * (F1 + F2);
  Q[4] = L * (F1 - F2) + L * (F1 - F2);
  Q[5] = L * (F1 - F2);
}

static void test_paper_forces_equal_eqs_7_12(void) {
  ArmModel *m = paper_model();
  CHECK(m);
  ArmData *d = arm_data_create(m);
  for (int trial = 0; trial < 50; trial++) {
    double pq[6], q[6], Qm[6], Q[6], Qp[6];
    random_paper_state(m, pq, NULL, 1.2);
    from_paper(m, pq, q);
    const double p1 = urand(101.325, 448.15), p2 = urand(101.325, 448.15);
    arm_forces(m, d, q, NULL, NULL, (const double[]){p1, p2}, ARM_F_PRESSURE, Qm);
    to_paper(m, Qm, Q);
    eq7_12_forces(m, pq, p1, p2, Qp);
    for (int i = 0; i < 6; i++) CHECK_NEAR(Q[i], Qp[i], 1e-12 * (1 + fabs(Qp[i])));
  }
  arm_data_free(d);
  arm_model_free(m);
}

static void test_paper_mass_matrix_is_hessian_of_eq_4(void) {
  ArmModel *m = paper_model();
  CHECK(m);
  ArmData *d = arm_data_create(m);
  double Mm[36], M[36];
  for (int trial = 0; trial < 20; trial++) {
    double pq[6], q[6];
    random_paper_state(m, pq, NULL, 1.2);
    from_paper(m, pq, q);
    arm_mass(m, d, q, Mm);
    for (int i = 0; i < 6; i++) /* in the paper's order */
      for (int j = 0; j < 6; j++) M[i * 6 + j] = Mm[m->view.coord[i].q * 6 + m->view.coord[j].q];
    /* T is quadratic in qd: the central second difference with unit steps is exact */
    for (int i = 0; i < 6; i++)
      for (int j = 0; j < 6; j++) {
        double v[6], h = 0;
        const int si[4] = {1, 1, -1, -1}, sj[4] = {1, -1, 1, -1};
        for (int c = 0; c < 4; c++) {
          memset(v, 0, sizeof v);
          v[i] += si[c];
          v[j] += sj[c];
          h += si[c] * sj[c] * eq4_kinetic(m, pq, v);
        }
        CHECK_NEAR(M[i * 6 + j], h / 4, 1e-12);
      }
  }
  arm_data_free(d);
  arm_model_free(m);
}

static void test_paper_potential_gradient_is_eq_5(void) {
  ArmModel *m = paper_model();
  CHECK(m);
  ArmData *d = arm_data_create(m);
  for (int trial = 0; trial < 20; trial++) {
    double pq[6], q[6], dVm[6], dV[6];
    random_paper_state(m, pq, NULL, 1.2);
    from_paper(m, pq, q);
    const double p1 = urand(101.325, 448.15), p2 = urand(101.325, 448.15);
    arm_potential_gradient(m, d, q, (const double[]){p1, p2}, dVm);
    to_paper(m, dVm, dV);
    CHECK_NEAR(arm_potential_energy(m, d, q, (const double[]){p1, p2}), eq5_potential(m, pq, p1, p2), 1e-12);
    for (int i = 0; i < 6; i++) {
      const double h = 1e-6;
      double qp[6], qm[6];
      memcpy(qp, pq, sizeof pq);
      memcpy(qm, pq, sizeof pq);
      qp[i] += h;
      qm[i] -= h;
      const double fd = (eq5_potential(m, qp, p1, p2) - eq5_potential(m, qm, p1, p2)) / (2 * h);
      CHECK_NEAR(dV[i], fd, 1e-6 * (1 + fabs(fd)));
    }
  }
  arm_data_free(d);
  arm_model_free(m);
}

static void test_paper_kinematics_is_eqs_1_3(void) {
  ArmModel *m = paper_model();
  CHECK(m);
  ArmData *d = arm_data_create(m);
  double pq[6], q[6], tips[9];
  random_paper_state(m, pq, NULL, 1.5);
  from_paper(m, pq, q);
  arm_frames(m, d, q, tips, NULL);
  const double s1 = pq[0], s2 = pq[1], s3 = pq[2], t1 = pq[3], t2 = pq[4];
  const double P[6] = {0, s1, s2 * sin(t1), s1 + s2 * cos(t1), s2 * sin(t1) + s3 * sin(t1 + t2),
                       s1 + s2 * cos(t1) + s3 * cos(t1 + t2)};
  for (int k = 0; k < 3; k++) { /* (x, z) in the plane, y 0 */
    CHECK_NEAR(tips[3 * k], P[2 * k], 1e-15);
    CHECK(tips[3 * k + 1] == 0);
    CHECK_NEAR(tips[3 * k + 2], P[2 * k + 1], 1e-15);
  }
  arm_data_free(d);
  arm_model_free(m);
}

/* The force and stiffness laws by the numbers: F = gain pi D^2/4 (p - p_atm) with
 * D = 0.0127 m (area 1.2667687e-4 m^2), and k_act = k0 + k1 (p - p_atm), evaluated by
 * hand for gain 1, k0 = 250 N/m, k1 = 1.0 N/m/kPa. */
static void test_force_and_stiffness_laws_by_the_numbers(void) {
  ArmParams p;
  ArmError err = {0};
  CHECK(arm_params_preset(&p, "consistent", &err) == 0);
  p.force_gain = 1.0;
  p.k0 = 250;
  p.k1 = 1.0;
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  static const double table[][3] = {/* p (kPa), F (N), k_act (N/m) */
                                    {101.325, 0.0, 250.0},
                                    {103.421, 0.26551471904708923, 252.096},
                                    {206.841, 13.366436591112892, 355.516},
                                    {344.735, 30.83441687178048, 493.41},
                                    {448.15, 43.93470535949741, 596.825}};
  for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
    /* 1e-13 relative: a few ulps of the products above */
    CHECK_NEAR(arm_law_force(&m->par, m->sec[0].area, table[i][0]), table[i][1], 1e-13 * table[i][1] + 1e-15);
    CHECK_NEAR(arm_law_stiffness(&m->par, table[i][0]), table[i][2], 1e-12);
  }
  /* the paper preset's own gain is the printed 0.1 scaled by its fit */
  ArmModel *pm = paper_model();
  CHECK(pm);
  CHECK_NEAR(arm_law_force(&pm->par, pm->sec[0].area, 206.841), 1.3366436591112891, 1e-14);
  arm_model_free(pm);
  arm_model_free(m);
}

/* Gravity off, consistent preset: each actuator's spring carries its own force, N k_act
 * (L_a - s0) = F_a in every module, so the steady shape has a closed form that does not
 * depend on N: s = rest_length + (F1/k1 + F2/k2)/2, theta = (F1/k1 - F2/k2)/(2 (l/2)).
 * The numbers are evaluated by hand from the table above (gain 1, k0 250, k1 1.0). */
static void test_gravity_free_steady_state_closed_form(void) {
  static const double cases[][4] = {/* p1, p2 (kPa), s (m), theta (rad) */
                                    {206.841, 103.421, 0.4130252571090359, 1.4387424016923802},
                                    {344.735, 137.894, 0.43302884453032814, 1.8239086741315536},
                                    {448.15, 101.325, 0.4305070249733987, 2.898190942787302},
                                    {137.894, 344.735, 0.43302884453032814, -1.8239086741315536}};
  static const int ns[] = {1, 3, 12};
  for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
    ArmParams p;
    ArmError err = {0};
    CHECK(arm_params_preset(&p, "consistent", &err) == 0);
    arm_params_set_section_modules(&p, ns[k]);
    p.gravity_vector[2] = 0;
    p.force_gain = 1.0;
    p.k0 = 250;
    p.k1 = 1.0;
    ArmModel *m = arm_model_create(&p, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
      double q[NMAX];
      ArmEquilibrium info;
      CHECK(arm_equilibrium(m, d, (const double[]){cases[c][0], cases[c][1]}, NULL, q, &info, &err) == 0);
      ArmShape sh = arm_shape(m, q);
      /* the residual is below 1e-11 N against springs of >= 250 N/m: 1e-12 m, 1e-10 rad
       * (theta's lever is 0.0127 m), with room for the sums' rounding */
      CHECK_NEAR(sh.s, cases[c][2], 1e-11);
      CHECK_NEAR(sh.theta, cases[c][3], 1e-9);
      /* and every module takes the same share */
      for (int i = 1; i < m->n; i++) CHECK_NEAR(TH_OF(m, q, i), TH_OF(m, q, 0), 1e-10);
    }
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* every combination of the three switches */
/* Both paths of the dense solves (SUNDIALS' small kernels up to order 28, LAPACK above):
 * residuals at the edge of each, and a failure reported by each. */
static void test_dense_solves_on_both_sides_of_the_small_path(void) {
  /* both sides are there to test: deps install the serial OpenBLAS the large side loads */
  CHECK(arm_linalg_large_path() == 1);
  static const int sizes[] = {1, 6, 27, 28, 29, 30, 60};
  static double A[60 * 60], S[60 * 60], F[60 * 60], b[60], x[60];
  for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
    const int n = sizes[k];
    for (int i = 0; i < n * n; i++) A[i] = urand(-1, 1);
    /* S = A A^T + I, symmetric positive definite */
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        double v = i == j;
        for (int l = 0; l < n; l++) v += A[i * n + l] * A[j * n + l];
        S[i * n + j] = v;
      }
    for (int i = 0; i < n; i++) b[i] = x[i] = urand(-1, 1);
    memcpy(F, S, sizeof(double) * (size_t)(n * n));
    CHECK(arm_cholesky_solve(F, n, x) == 0);
    for (int i = 0; i < n; i++) {
      double r = -b[i];
      for (int j = 0; j < n; j++) r += S[i * n + j] * x[j];
      CHECK_NEAR(r, 0, 1e-10);
    }
    /* LU of the nonsymmetric A + n I */
    for (int i = 0; i < n; i++) A[i * n + i] += n;
    memcpy(F, A, sizeof(double) * (size_t)(n * n));
    ArmLU *lu = arm_lu_create(n);
    CHECK(lu);
    CHECK(arm_lu_factor(lu, F) == 0);
    for (int i = 0; i < n; i++) x[i] = b[i];
    CHECK(arm_lu_solve(lu, F, x) == 0);
    for (int i = 0; i < n; i++) {
      double r = -b[i];
      for (int j = 0; j < n; j++) r += A[i * n + j] * x[j];
      CHECK_NEAR(r, 0, 1e-10);
    }
    /* an indefinite matrix and a singular one are refused */
    memcpy(F, S, sizeof(double) * (size_t)(n * n));
    F[(n - 1) * n + (n - 1)] = -1;
    CHECK(arm_cholesky_solve(F, n, x) != 0);
    memset(F, 0, sizeof(double) * (size_t)(n * n));
    CHECK(arm_lu_factor(lu, F) != 0);
    arm_lu_free(lu);
  }
}

static const char *kins[2] = {"paper", "arc"}, *acts[2] = {"paper", "work"},
                  *rots[2] = {"paper", "abs"};

static void test_dynamics_solve_mass_matrix(void) {
  const int ns[3] = {1, 3, 9};
  for (int c = 0; c < 8; c++)
    for (int ni = 0; ni < 3; ni++) {
      ArmModel *m = make_model("consistent", ns[ni], kins[c & 1], acts[(c >> 1) & 1],
                               rots[c >> 2], 9.81);
      CHECK(m);
      ArmData *d = arm_data_create(m);
      const int nq = m->nq;
      double *M = malloc(sizeof(double) * nq * nq);
      for (int trial = 0; trial < 5; trial++) {
        double q[NMAX], qd[NMAX], qdd[NMAX], f[NMAX];
        random_state(m, q, qd, 0.8);
        const double p1 = urand(101.325, 448.15), p2 = urand(101.325, 448.15);
        CHECK(arm_accel(m, d, q, qd, (const double[]){p1, p2}, qdd) == 0);
        arm_mass(m, d, q, M);
        arm_forces(m, d, q, qd, NULL, (const double[]){p1, p2}, ARM_F_ALL, f);
        double scale = 0;
        for (int i = 0; i < nq; i++) scale = fmax(scale, fabs(f[i]));
        for (int i = 0; i < nq; i++) {
          double Mq = 0;
          for (int j = 0; j < nq; j++) Mq += M[i * nq + j] * qdd[j];
          CHECK_NEAR(Mq, f[i], 1e-10 * scale);
        }
        /* the O(N) inverse dynamics (the Jacobian is differenced from it) vanish there */
        double r[NMAX];
        arm_inverse_dynamics(m, d, q, qd, qdd, (const double[]){p1, p2}, r);
        for (int i = 0; i < nq; i++) CHECK_NEAR(r[i], 0, 1e-10 * scale);
      }
      free(M);
      arm_data_free(d);
      arm_model_free(m);
    }
}

static double total_energy(const ArmModel *m, ArmData *d) {
  double q[NMAX], qd[NMAX];
  memcpy(q, d->q, sizeof(double) * m->nq);
  memcpy(qd, d->qd, sizeof(double) * m->nq);
  return arm_kinetic_energy(m, d, q, qd) + arm_potential_energy(m, d, q, d->p);
}

/* the energy scale: kinetic plus the gravity and spring parts of V, each taken positive
 * (V's gravity zero is arbitrary, so T + V itself can be near 0) */
static double energy_scale(const ArmModel *m, ArmData *d) {
  double q[NMAX], qd[NMAX];
  memcpy(q, d->q, sizeof(double) * m->nq);
  memcpy(qd, d->qd, sizeof(double) * m->nq);
  const double T = arm_kinetic_energy(m, d, q, qd);
  const double V = arm_potential_energy(m, d, q, d->p);
  ArmParams p = m->par;
  p.gravity_vector[2] = 0;
  ArmError err = {0};
  ArmModel *m0 = arm_model_create(&p, &err);
  ArmData *d0 = arm_data_create(m0);
  const double Vs = arm_potential_energy(m0, d0, q, d->p);
  arm_data_free(d0);
  arm_model_free(m0);
  return T + Vs + fabs(V - Vs);
}

static void test_energy_conserved_without_damping(void) {
  for (int c = 0; c < 8; c++) {
    ArmModel *m = make_model("consistent", 3, kins[c & 1], acts[(c >> 1) & 1], rots[c >> 2], 9.81);
    CHECK(m);
    ArmParams p = m->par;
    ArmError err = {0};
    p.sections[0].damping_given = p.sections[0].bending_damping_given = 1;
    p.sections[0].damping_n = p.sections[0].bending_damping_n = p.sections[0].modules;
    for (int i = 0; i < p.sections[0].modules; i++) p.sections[0].damping[i] = p.sections[0].bending_damping[i] = 0;
    arm_model_free(m);
    m = arm_model_create(&p, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    d->rtol = 1e-11;
    d->atol = 1e-13;
    random_state(m, d->q, d->qd, 0.5);
    const double E0 = total_energy(m, d), scale = energy_scale(m, d);
    double worst = 0;
    for (int k = 1; k <= 20; k++) {
      CHECK(arm_integrate(d, 0.1 * k) == 0);
      worst = fmax(worst, fabs(total_energy(m, d) - E0));
    }
    /* measured 1e-9 to 8.9e-9 of the scale over the 8 switch sets in 2 s: BDF is not
     * symplectic, and at rtol 1e-11 its error accumulates by that much. 5e-8 is 5 times
     * the largest; gravity 1e-4 off in the dynamics alone drifts by ~1e-5 */
    if (!(worst <= 5e-8 * scale) || getenv("ARMSIM_TEST_VERBOSE"))
      fprintf(stderr, "  switches %s/%s/%s: drift %.3g of %.3g J\n", kins[c & 1],
              acts[(c >> 1) & 1], rots[c >> 2], worst, scale);
    CHECK(worst <= 5e-8 * scale);
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* power the dampers take out, W: eq. 6's struts, c (sdot +/- (l/2) thetadot)^2 each,
 * and the bending dampers, c_b thetadot^2 */
static double dissipation_power(const ArmModel *m, const double *qd) {
  double P = 0;
  for (int i = 0; i < m->n; i++) {
    const double sd = S_OF(m, qd, i), td = TH_OF(m, qd, i), L = m->sec[0].radius;
    const double a = sd + L * td, b = sd - L * td;
    P += m->damp[i] * (a * a + b * b) + m->bend_damp[i] * td * td;
  }
  return P;
}

/* With damping, energy never increases, and what it loses is what the dampers took:
 * E(t) + integral of the dissipation power = E(0), the integral by Simpson's rule on
 * CVODE's states, on steps that grow with the slowest axial transient's decay (the
 * overdamped axial modes decay at ~1800 1/s, so the first 20 ms are taken at 10 us). */
static void test_energy_balance_with_damping(void) {
  for (int c = 0; c < 8; c++) {
    ArmModel *m = make_model("consistent", 4, kins[c & 1], acts[(c >> 1) & 1], rots[c >> 2], 9.81);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    d->rtol = 1e-11;
    d->atol = 1e-13;
    random_state(m, d->q, d->qd, 0.5);
    const double E0 = total_energy(m, d), scale = energy_scale(m, d);
    double E = E0, lost = 0, P0 = dissipation_power(m, d->qd), worst = 0, t = 0;
    while (t < 1.0 - 1e-12) {
      const double h = t < 0.02 ? 1e-5 : t < 0.2 ? 1e-4 : 5e-4;
      CHECK(arm_integrate(d, t + h) == 0);
      const double P1 = dissipation_power(m, d->qd);
      CHECK(arm_integrate(d, t + 2 * h) == 0);
      const double P2 = dissipation_power(m, d->qd), En = total_energy(m, d);
      lost += h / 3 * (P0 + 4 * P1 + P2);
      P0 = P2;
      t += 2 * h;
      CHECK(En <= E + 1e-12 * scale); /* never up, to rounding */
      E = En;
      worst = fmax(worst, fabs(En + lost - E0));
    }
    if (getenv("ARMSIM_TEST_VERBOSE"))
      printf("  %s/%s/%s: balance %.3g of %.3g J, lost %.3g J\n", kins[c & 1], acts[(c >> 1) & 1],
             rots[c >> 2], worst, scale, lost);
    CHECK(lost > 1e-3 * scale); /* the dampers did take energy */
    /* measured at most 1.2e-8 of the scale over the 8 switch sets, as the suite runs
     * (arc kinematics, absolute rotation; the others 3e-10 and below). It is neither the
     * quadrature nor CVODE: 4 times finer steps and rtol 1e-12 leave it as it is, so the
     * arc's energy and its dynamics agree to ~1e-8 over these states (noted in docs/tests.md).
     * 5e-8 is 4 times it; gravity 1e-4 off in the dynamics alone breaks it by 4e-6. */
    CHECK(worst <= 5e-8 * scale);
    arm_data_free(d);
    arm_model_free(m);
  }
}

static void test_equal_pressures_never_bend(void) {
  const char *presets[2] = {"paper", "consistent"};
  for (int pi = 0; pi < 2; pi++) {
    ArmModel *m = make_model(presets[pi], 3, NULL, NULL, NULL, 9.81);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    ArmError err = {0};
    CHECK(arm_data_set_pressures(d, 310.261, 310.261, &err) == 0);
    for (int k = 1; k <= 50; k++) {
      CHECK(arm_integrate(d, 0.05 * k) == 0);
      for (int i = 0; i < m->n; i++) CHECK(fabs(TH_OF(m, d->q, i)) < 1e-12);
    }
    arm_data_free(d);
    arm_model_free(m);
  }
}

static void test_swapping_pressures_mirrors_the_arm(void) {
  const char *presets[2] = {"paper", "consistent"};
  for (int pi = 0; pi < 2; pi++) {
    ArmModel *m = make_model(presets[pi], 3, NULL, NULL, NULL, 9.81);
    CHECK(m);
    ArmData *a = arm_data_create(m), *b = arm_data_create(m);
    ArmError err = {0};
    a->rtol = b->rtol = 1e-10;
    a->atol = b->atol = 1e-12;
    CHECK(arm_data_set_pressures(a, 344.735, 137.894, &err) == 0);
    CHECK(arm_data_set_pressures(b, 137.894, 344.735, &err) == 0);
    for (int k = 1; k <= 20; k++) {
      CHECK(arm_integrate(a, 0.1 * k) == 0 && arm_integrate(b, 0.1 * k) == 0);
      for (int i = 0; i < m->n; i++) {
        CHECK_NEAR(S_OF(m, a->q, i), S_OF(m, b->q, i), 1e-9);
        CHECK_NEAR(TH_OF(m, a->q, i), -TH_OF(m, b->q, i), 1e-8);
      }
    }
    CHECK(fabs(TH_OF(m, a->q, 0)) > 1e-3); /* it did bend */
    arm_data_free(a);
    arm_data_free(b);
    arm_model_free(m);
  }
}

static void test_long_simulation_ends_at_equilibrium(void) {
  /* the bending mode under gravity decays slowly (consistent: tens of s, the paper's
   * model: over a hundred): long enough for it to die out to 1e-6 */
  const char *presets[2] = {"consistent", "paper"};
  const double t_end[2] = {400, 1000};
  for (int pi = 0; pi < 2; pi++) {
    ArmModel *m = make_model(presets[pi], 3, NULL, NULL, NULL, 9.81);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    ArmError err = {0};
    double q[NMAX];
    ArmEquilibrium info;
    CHECK(arm_equilibrium(m, d, (const double[]){206.841, 103.421}, NULL, q, &info, &err) == 0);
    CHECK(info.residual < 1e-9);
    d->rtol = 1e-9;
    d->atol = 1e-12;
    CHECK(arm_data_set_pressures(d, 206.841, 103.421, &err) == 0);
    CHECK(arm_integrate(d, t_end[pi]) == 0);
    for (int i = 0; i < m->nq; i++) CHECK_NEAR(d->q[i], q[i], 1e-6);
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* Under gravity the steady shape depends on N (the masses are lumped at N points) and
 * must converge as N grows, at first order in 1/N: each difference between successive
 * N (3, 6, 12, 24, 48) is 0.35 to 0.6 of the one before (measured 0.44 to 0.50; a
 * halving per doubling of N is first order, 0.25 would be second). Equal pressures keep theta exactly 0 for every N. (Gravity off, the
 * shape does not depend on N at all: the closed-form test checks that.) */
static void test_consistent_equilibrium_converges_in_n(void) {
  const int ns[5] = {3, 6, 12, 24, 48};
  const double P[3][2] = {{206.841, 103.421}, {344.735, 137.894}, {310.261, 310.261}};
  for (int pc = 0; pc < 3; pc++) {
    double s[5], th[5];
    for (int k = 0; k < 5; k++) {
      ArmModel *m = make_model("consistent", ns[k], NULL, NULL, NULL, 9.81);
      CHECK(m);
      ArmData *d = arm_data_create(m);
      ArmError err = {0};
      double q[NMAX];
      ArmEquilibrium info;
      CHECK(arm_equilibrium(m, d, (const double[]){P[pc][0], P[pc][1]}, NULL, q, &info, &err) == 0);
      ArmShape sh = arm_shape(m, q);
      s[k] = sh.s;
      th[k] = sh.theta;
      arm_data_free(d);
      arm_model_free(m);
    }
    const int bends = P[pc][0] != P[pc][1];
    for (int k = 2; k < 5; k++) {
      const double ds = fabs(s[k] - s[k - 1]), ds0 = fabs(s[k - 1] - s[k - 2]);
      const double dt = fabs(th[k] - th[k - 1]), dt0 = fabs(th[k - 1] - th[k - 2]);
      if (getenv("ARMSIM_TEST_VERBOSE"))
        printf("  p %g/%g N %d: ds %.3g (ratio %.3f) dtheta %.3g (ratio %.3f)\n", P[pc][0], P[pc][1],
               ns[k], ds, ds / ds0, dt, dt / dt0);
      /* nonzero: well above the equilibrium's 1e-11 N residual over >= 100 N/m springs */
      CHECK(ds > 1e-10 && ds >= 0.35 * ds0 && ds <= 0.6 * ds0);
      if (bends) CHECK(dt > 1e-9 && dt >= 0.35 * dt0 && dt <= 0.6 * dt0);
      else CHECK(th[k] == 0);
    }
  }
}

static void test_arc_kinematics_smooth_at_zero_bend(void) {
  ArmModel *m = make_model("consistent", 2, NULL, NULL, NULL, 9.81);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  /* across the series/closed-form switch (theta = 1, u = theta^2 = 1) and through zero,
   * positions, Jacobians and the velocity-product terms are smooth */
  const double th[] = {0, 1e-9, -1e-9, 0.999999, 1.0, 1.000001, 1e-4};
  double ref_pos[6] = {0}, below_pos[6] = {0};
  for (size_t t = 0; t < sizeof th / sizeof th[0]; t++) {
    const double pq[4] = {0.2, 0.2, th[t], th[t]}, pqd[4] = {0.1, 0.1, 1, 1};
    double q[4], qd[4], pos[6];
    from_paper(m, pq, q);
    from_paper(m, pqd, qd);
    arm_frames(m, d, q, pos, NULL);
    ArmJoint j;
    arm_joint_map(ARM_MAP_ARC, 2, q, qd, &j);
    for (int i = 0; i < 3; i++) CHECK(isfinite(pos[i]) && isfinite(j.bp[i]) && isfinite(j.Jp[3 * i + 1]));
    if (t == 0) {
      memcpy(ref_pos, pos, sizeof ref_pos);
      /* straight: the tip at 0.4 m along z, a bend moves it sideways by s/2 per rad */
      CHECK_NEAR(ref_pos[5], 0.4, 1e-15);
      CHECK_NEAR(j.Jp[1], 0.1, 1e-15);
    } else if (t < 3) {
      for (int i = 0; i < 6; i++) CHECK_NEAR(pos[i], ref_pos[i], 1e-9);
    }
    if (t == 3) memcpy(below_pos, pos, sizeof below_pos);
    if (t == 4 || t == 5) /* against the neighbouring point below the switch */
      for (int i = 0; i < 6; i++) CHECK_NEAR(pos[i], below_pos[i], 1e-6);
  }
  /* and the arc's exact geometry, series and closed form alike: the tip of an arc of
   * length s and bend theta is s ((1 - cos theta)/theta, sin theta/theta), and its
   * theta-derivative s ((theta sin theta - 1 + cos theta), (theta cos theta - sin theta))
   * / theta^2. Evaluated here in closed form, whose cancellation costs ~1e-16/theta^2:
   * 4e-14 at 0.05 rad, so 1e-13 m */
  static const double bends[] = {0.05, 0.1, 0.2, 0.3, 0.399, 0.41, 0.999, 1.0, 1.001, 2.0, -0.25};
  for (size_t b = 0; b < sizeof bends / sizeof bends[0]; b++) {
    const double s = 0.3, t = bends[b], q[2] = {s, t};
    ArmJoint j;
    arm_joint_map(ARM_MAP_ARC, 2, q, NULL, &j);
    CHECK_NEAR(j.p[0], s * (1 - cos(t)) / t, 1e-13);
    CHECK_NEAR(j.p[2], s * sin(t) / t, 1e-13);
    CHECK_NEAR(j.Jp[1], s * (t * sin(t) - 1 + cos(t)) / (t * t), 1e-13);
    CHECK_NEAR(j.Jp[7], s * (t * cos(t) - sin(t)) / (t * t), 1e-13);
  }
  arm_data_free(d);
  arm_model_free(m);
}

static void test_integrator_stops_exactly_and_restarts_at_steps(void) {
  ArmModel *m = make_model("consistent", 3, NULL, NULL, NULL, 9.81);
  CHECK(m);
  ArmData *a = arm_data_create(m), *b = arm_data_create(m);
  ArmError err = {0};
  /* the same step response integrated in one call or in many must agree */
  CHECK(arm_data_set_pressures(a, 206.841, 103.421, &err) == 0);
  CHECK(arm_data_set_pressures(b, 206.841, 103.421, &err) == 0);
  CHECK(arm_integrate(a, 1.0) == 0);
  for (int k = 1; k <= 100; k++) CHECK(arm_integrate(b, 0.01 * k) == 0);
  CHECK(a->t == 1.0 && b->t == 1.0);
  for (int i = 0; i < m->nq; i++) CHECK_NEAR(a->q[i], b->q[i], 1e-6);
  /* a pressure step mid-run acts from exactly that time: the state is continuous there,
   * and equal pressures then unbend the arm */
  double q1[NMAX];
  memcpy(q1, a->q, sizeof(double) * m->nq);
  const double bend = arm_shape(m, a->q).theta;
  CHECK(arm_data_set_pressures(a, 310.261, 310.261, &err) == 0);
  CHECK(arm_integrate(a, 1.0 + 1e-6) == 0);
  for (int i = 0; i < m->nq; i++) CHECK_NEAR(a->q[i], q1[i], 1e-5);
  CHECK(arm_integrate(a, 200.0) == 0);
  CHECK(fabs(arm_shape(m, a->q).theta) < 1e-3 * fabs(bend));
  arm_data_free(a);
  arm_data_free(b);
  arm_model_free(m);
}

static void test_reset_restores_rest_state(void) {
  ArmModel *m = make_model("consistent", 3, NULL, NULL, NULL, 9.81);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  ArmError err = {0};
  CHECK(arm_data_set_pressures(d, 448.15, 101.325, &err) == 0);
  CHECK(arm_integrate(d, 0.5) == 0);
  arm_data_reset(d);
  CHECK(d->t == 0 && d->p[0] == m->par.p_atm && !d->failed);
  for (int i = 0; i < m->n; i++) CHECK(S_OF(m, d->q, i) == m->sec[0].s0 && TH_OF(m, d->q, i) == 0);
  arm_data_free(d);
  arm_model_free(m);
}

/* --- the bending dampers (damping.h) --- */

static ArmParams params_for(const char *preset, int n, double gravity, double ratio) {
  ArmParams p;
  ArmError err;
  arm_params_preset(&p, preset, &err);
  arm_params_set_section_modules(&p, n);
  p.gravity_vector[2] = gravity;
  p.sections[0].bending_damping_ratio = ratio;
  arm_params_resolve(&p, &err);
  return p;
}

/* The default (ratio 1) is the smallest scale at which the straight arm's slowest bend
 * turns real: real at it, complex just below it; followed by continuation from 0
 * (arm_bend_followed), independently of the search that found it. */
static void test_bending_default_is_critical(void) {
  static const int ns[3] = {3, 6, 12};
  for (int k = 0; k < 3; k++)
    for (int g = 0; g < 2; g++) {
      ArmParams p = params_for("consistent", ns[k], g ? 9.81 : 0, 1);
      ArmError err;
      ArmBend b, at, below;
      CHECK(arm_bend_scale(&p, 1, &b, &err) == 0 && b.scale > 0);
      CHECK(arm_bend_followed(&p, b.scale, &at, &err) == 0);
      CHECK(arm_bend_followed(&p, b.scale * (1 - 1e-5), &below, &err) == 0);
      if (getenv("ARMSIM_TEST_VERBOSE"))
        printf("  N %d gravity %d: scale %.6g 1/s, at it %g%+gi, just below %g%+gi\n", ns[k], g,
               b.scale, at.re, at.im, below.re, below.im);
      CHECK(at.real && !below.real && below.zeta > 0.99);
      /* and the model made by default carries c_b = scale x M_theta,theta at the straight
       * rest state, here KINSOL's steady state at p_atm (the search uses a closed form);
       * 1e-9: KINSOL's 1e-11 N residual moves s by ~1e-13 m */
      ArmModel *m = arm_model_create(&p, &err);
      CHECK(m);
      ArmData *d = arm_data_create(m);
      double q[NMAX], M[NMAX * NMAX];
      ArmEquilibrium info;
      CHECK(arm_equilibrium(m, d, (const double[]){p.p_atm, p.p_atm}, NULL, q, &info, &err) == 0);
      arm_mass(m, d, q, M);
      for (int i = 0; i < ns[k]; i++) {
        const int b_i = m->qadr[i] + 1; /* module i's bend */
        const double mii = M[(size_t)b_i * m->nq + b_i];
        CHECK_NEAR(b.mdiag[i], mii, 1e-9 * mii);
        CHECK_NEAR(m->bend_damp[i], b.scale * mii, 1e-9 * m->bend_damp[i]);
      }
      arm_data_free(d);
      arm_model_free(m);
    }
}

/* A ratio below 1 is that bend's damping ratio, not a loose scale (5e-3, the issue's) */
static void test_bending_ratio_is_the_damping_ratio(void) {
  static const double ratios[3] = {0.3, 0.5, 0.8};
  for (int k = 0; k < 3; k++) {
    ArmParams p = params_for("consistent", 3, 9.81, ratios[k]);
    ArmError err;
    ArmBend b, f;
    CHECK(arm_bend_scale(&p, ratios[k], &b, &err) == 0);
    CHECK(arm_bend_followed(&p, b.scale, &f, &err) == 0);
    CHECK(!f.real);
    CHECK_NEAR(f.zeta, ratios[k], 5e-3);
  }
  /* the struts alone: 0.009, the lightly damped pendulum the paper did not mean */
  ArmParams p = params_for("consistent", 3, 9.81, 0);
  ArmError err;
  ArmBend f;
  CHECK(arm_bend_followed(&p, 0, &f, &err) == 0 && f.zeta < 0.02 && !f.real);
}

/* ratio 0 gives back the dynamics from before the bending dampers, exactly: the
 * accelerations at these states were computed by that code (git 6f77028) and written
 * here with 17 digits */
static const struct {
  const char *preset;
  double q[6], qd[6], p1, p2, qdd[6];
} before_bending[] = {
{"consistent", {0.14316093176012823, 0.12705790700363559, 0.12507998233079806, 0.090870636157431406, 0.34640119948394288, 0.44043087008183412}, {0.057262650565066964, -0.069492403834605448, -0.035204233837380056, -0.87324374158643137, 0.83642833450009446, -1.7962624905265863}, 336.67517105789011, 421.67706201535833, {-185.26219815610349, 209.65010478248846, 470.17723492536805, -1209.8462272835054, -324.47022185611388, 6155.9963695324532}},
{"consistent", {0.13289156887957868, 0.13392390055083636, 0.1531158619764961, -0.46078948144850024, -0.011317384917580275, -0.19557456943837226}, {0.078656046310427552, 0.010140884527020722, 0.087301891285293809, -1.8667101780599462, 0.11532247753873337, 0.69408575857196819}, 139.43777855859867, 271.24004073381667, {-0.65827811581991214, 266.05021594999079, -317.05038243666309, 562.82415915535523, -1893.4858965207493, 2550.1959256699424}},
{"paper", {0.14356312857348494, 0.12428399200403643, 0.13061762793407608, 0.10896238738074226, -0.30323172230909595, -0.056009713173491571}, {-0.078821508814186383, 0.12308783072756713, -0.026028074385409022, 1.2973465500680534, 0.63434115852958906, 0.51878300421136636}, 129.5664065817837, 361.0273719446285, {-6.9058073887053952, 35.711505554218554, -6.3158650169311903, -9.5313909410486097, -45.296202806595872, -446.35163032088127}},
{"paper", {0.13665726804418971, 0.13008078355078601, 0.15693257229283883, -0.21361010155738008, 0.12667119065947474, -0.086184852491906438}, {-0.098529451997843506, 0.012952984151422015, 0.15526523323447905, 1.4699880760901021, 1.5562009546876521, 0.41749038800539884}, 319.88513886243936, 289.44751855418195, {14.433764511436017, 143.18008953699405, -207.54222238228658, 120.45584731823459, -113.7159820889249, 114.80548393980824}}
};

static void test_bending_ratio_zero_is_the_old_dynamics(void) {
  for (size_t c = 0; c < sizeof before_bending / sizeof before_bending[0]; c++) {
    ArmParams p;
    ArmError err;
    arm_params_preset(&p, before_bending[c].preset, &err);
    p.sections[0].bending_damping_ratio = 0;
    ArmModel *m = arm_model_create(&p, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    double q[6], qd[6], qddm[6], qdd[6], big = 0;
    from_paper(m, before_bending[c].q, q);
    from_paper(m, before_bending[c].qd, qd);
    CHECK(arm_accel(m, d, q, qd, (const double[]){before_bending[c].p1, before_bending[c].p2}, qddm) == 0);
    to_paper(m, qddm, qdd);
    for (int i = 0; i < 6; i++) big = fmax(big, fabs(before_bending[c].qdd[i]));
    /* that code solved M qdd = f by Cholesky, this one by the articulated bodies: the
     * same to 1e-10 of the largest acceleration (measured: below 1e-12) */
    for (int i = 0; i < 6; i++) CHECK_NEAR(qdd[i], before_bending[c].qdd[i], 1e-10 * big);
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* A step from rest to 206.841/103.421 kPa (N = 3, gravity on), as `simulate` runs it:
 * no more than 2% overshoot of the final bend, within 1% of it after 3 s (the struts
 * alone: 28% overshoot, +/-6% after 30 s) */
static void test_bending_step_response_settles(void) {
  ArmParams p;
  ArmError err;
  arm_params_preset(&p, "consistent", &err);
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  double q[NMAX];
  ArmEquilibrium info;
  CHECK(arm_equilibrium(m, d, (const double[]){206.841, 103.421}, NULL, q, &info, &err) == 0);
  const double final = arm_shape(m, q).theta;
  CHECK(arm_data_set_pressures(d, 206.841, 103.421, &err) == 0);
  double peak = 0, after3 = 0;
  for (int k = 1; k <= 1000; k++) {
    CHECK(arm_integrate(d, 0.01 * k) == 0);
    const double th = arm_shape(m, d->q).theta;
    peak = fmax(peak, th);
    if (k >= 300) after3 = fmax(after3, fabs(th - final));
  }
  if (getenv("ARMSIM_TEST_VERBOSE"))
    printf("  final %.4f deg, peak %.4f deg, worst after 3 s %.4f deg\n", final * 180 / M_PI,
           peak * 180 / M_PI, after3 * 180 / M_PI);
  CHECK(peak <= 1.02 * final);
  CHECK(after3 <= 0.01 * final);
  arm_data_free(d);
  arm_model_free(m);
}

/* Damping does not enter statics: the steady states (and so the validation tables and
 * the calibration) are the same to the last bit with any bending damping */
static void test_bending_leaves_statics_alone(void) {
  static const double P[3][2] = {{206.841, 103.421}, {344.735, 137.894}, {448.15, 101.325}};
  for (int g = 0; g < 2; g++) {
    ArmParams a = params_for("consistent", 3, g ? 9.81 : 0, 1), b = params_for("consistent", 3, g ? 9.81 : 0, 0);
    ArmError err;
    ArmModel *ma = arm_model_create(&a, &err), *mb = arm_model_create(&b, &err);
    CHECK(ma && mb && ma->bend_damp[0] > 0 && mb->bend_damp[0] == 0);
    ArmData *da = arm_data_create(ma), *db = arm_data_create(mb);
    for (int c = 0; c < 3; c++) {
      double qa[NMAX], qb[NMAX];
      ArmEquilibrium ia, ib;
      CHECK(arm_equilibrium(ma, da, (const double[]){P[c][0], P[c][1]}, NULL, qa, &ia, &err) == 0);
      CHECK(arm_equilibrium(mb, db, (const double[]){P[c][0], P[c][1]}, NULL, qb, &ib, &err) == 0);
      CHECK(memcmp(qa, qb, sizeof(double) * 6) == 0);
    }
    arm_data_free(da);
    arm_data_free(db);
    arm_model_free(ma);
    arm_model_free(mb);
  }
}

/* What labels and plots show of a section's bend: a two-actuator section's signed in its
 * plane (the planar arm bent toward -x by p2 > p1 reads negative, as theta_deg does), a
 * wider one's theta (never negative) */
static void test_shown_bend(void) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  ArmModel *m = arm_model_create(&p, &err);
  ArmData *d = m ? arm_data_create(m) : NULL;
  CHECK(d);
  if (!d) return;
  double q[NMAX];
  ArmEquilibrium info;
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  CHECK(arm_equilibrium(m, d, (const double[]){103.421, 206.841}, NULL, q, &info, &err) == 0);
  arm_section_shapes(m, q, sh);
  CHECK(sh[0].shown_bend < -0.1 && sh[0].shown_bend == sh[0].bend && sh[0].theta == -sh[0].bend);
  CHECK(fabs(sh[0].shown_bend - arm_shape(m, q).theta) < 1e-15);
  arm_data_free(d);
  arm_model_free(m);
  arm_params_preset(&p, "consistent", &err);
  CHECK(arm_params_set_name(&p, "arm", "section", &err) == 0);
  m = arm_model_create(&p, &err);
  d = m ? arm_data_create(m) : NULL;
  CHECK(d);
  if (!d) return;
  CHECK(arm_equilibrium(m, d, (const double[]){101.325, 300, 101.325}, NULL, q, &info, &err) == 0);
  arm_section_shapes(m, q, sh);
  CHECK(sh[0].theta > 0.1 && sh[0].shown_bend == sh[0].theta);
  arm_data_free(d);
  arm_model_free(m);
}

/* arm_format_g12 prints what printf("%.12g") prints, character for character: values
 * of every kind a table holds (random bit patterns, decimals of every exponent, a
 * table's smooth values, dyadic fractions, and the edges: zeros, powers of ten and the
 * values that round up to them, %g's switch to exponents at 1e-4 and 1e12, halves,
 * subnormals, inf, nan); and each string reads back (strtod) to a value within 12
 * digits' rounding (half a unit of the 12th digit, at most 5e-12 of it). */
static void test_format_g12(void) {
  static const double edge[] = {0.0, -0.0, 1, -1, 0.5, 1.5, 2.5, 1e-4, 9.99999999999949e-5, 9.9999999999995e-5,
                                1e12, 999999999999.4, 999999999999.5, 1e-300, 4.9e-324, 1e300, 1.7976931348623157e308,
                                123456789012.5, 0.1, 0.3, 1.0 / 3, 2.0 / 3, 1e15, 1e16, 1e17, 1e-16, 1e-17,
                                0.000123456789012345, -5e-5, 101.325, 448.15, 206.841};
  uint64_t s = 88172645463325252ull;
  long bad = 0, n = 0;
  char a[64], b[64];
  for (long i = 0; i < 2000000 + (long)(sizeof edge / sizeof *edge); i++) {
    double x;
    if (i < (long)(sizeof edge / sizeof *edge)) {
      x = edge[i];
    } else {
      s ^= s << 13, s ^= s >> 7, s ^= s << 17;
      const uint64_t r = s;
      switch (i % 4) {
        case 0: memcpy(&x, &r, sizeof x); break;                                            /* any double */
        case 1: x = (double)((int64_t)(r % 2000001) - 1000000) * pow(10, (int)(r >> 40) % 40 - 20); break;
        case 2: x = sin(1e-3 * (double)i) * 0.4 + 1e-9 * (double)(r % 1000); break;         /* a smooth column */
        default: x = ldexp((double)(r >> 11), -(int)(r % 80)); break;                       /* dyadic */
      }
    }
    const int len = arm_format_g12(x, a);
    snprintf(b, sizeof b, "%.12g", x);
    n++;
    if (strcmp(a, b) || len != (int)strlen(a)) {
      if (bad++ < 5) printf("  %.17g: %s, printf %s\n", x, a, b);
    } else if (isfinite(x) && fabs(strtod(a, NULL) - x) > 5e-12 * fabs(x)) {
      bad++;
    }
  }
  CHECK(n > 2000000 && bad == 0);
  double inf = INFINITY, nan_ = NAN;
  CHECK(arm_format_g12(inf, a) == 3 && !strcmp(a, "inf"));
  arm_format_g12(-inf, a);
  CHECK(!strcmp(a, "-inf"));
  arm_format_g12(nan_, a);
  snprintf(b, sizeof b, "%.12g", nan_);
  CHECK(!strcmp(a, b));
}

/* arm_json_table writes what cJSON_PrintUnformatted writes for the same table built as
 * cJSON's tree (the old writer, here the reference): tables of values of every kind,
 * integers, 15- and 17-digit ones, huge and tiny, and inf and nan (null), byte for
 * byte; and the document parses back to the same numbers (within the 15 digits cJSON
 * keeps where they read back within an epsilon) */
static void test_json_table(void) {
  uint64_t s = 1234567;
  const char *cols[7] = {"t", "a", "b\"q", "c", "d", "e", "f"};
  static double rows[500 * 7];
  for (int i = 0; i < 500 * 7; i++) {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    double x;
    switch (i % 7) {
      case 0: x = 0.01 * (i / 7); break;                                     /* a time column */
      case 1: memcpy(&x, &s, sizeof x); if (!isfinite(x)) x = 1; break;      /* any bits */
      case 2: x = (double)(int)(s % 200001) - 100000; break;                 /* integers */
      case 3: x = sin(0.001 * i) * 1e-3; break;                              /* smooth and small */
      case 4: x = (double)(s >> 11) * 0x1p-53 * 448.15; break;               /* 17 digits to read back */
      case 5: x = ldexp(1.0, (int)(s % 120) - 60); break;
      default: x = i % 70 == 6 ? NAN : i % 70 == 13 ? -INFINITY : 206.841; break;
    }
    rows[i] = x;
  }
  cJSON *o = cJSON_CreateObject();
  cJSON_AddItemToObject(o, "columns", cJSON_CreateStringArray(cols, 7));
  cJSON *r = cJSON_AddArrayToObject(o, "rows");
  for (int i = 0; i < 500; i++) cJSON_AddItemToArray(r, cJSON_CreateDoubleArray(rows + 7 * i, 7));
  char *want = cJSON_PrintUnformatted(o), *got = arm_json_table(cols, 7, rows, 500);
  CHECK(want && got && !strcmp(want, got));
  char *empty = arm_json_table(cols, 7, rows, 0);
  CHECK(empty && !strcmp(empty, "{\"columns\":[\"t\",\"a\",\"b\\\"q\",\"c\",\"d\",\"e\",\"f\"],\"rows\":[]}"));
  cJSON *back = cJSON_Parse(got);
  const cJSON *br = cJSON_GetObjectItem(back, "rows");
  int same = cJSON_GetArraySize(br) == 500;
  for (int i = 0; same && i < 500; i++)
    for (int c = 0; c < 7; c++) {
      const double x = rows[7 * i + c], y = cJSON_GetArrayItem(cJSON_GetArrayItem(br, i), c)->valuedouble;
      if (isfinite(x) && !(fabs(x - y) <= fabs(x) * 4 * DBL_EPSILON)) same = 0;
    }
  CHECK(same);
  cJSON_Delete(back);
  cJSON_Delete(o);
  cJSON_free(want);
  free(got);
  free(empty);
}

const TestCase model_tests[] = {
    {"model: the bend labels and plots show, signed in a plane", test_shown_bend},
    {"model: %.12g formatted as printf does, value for value", test_format_g12},
    {"model: JSON tables written as cJSON writes them", test_json_table},
    {"model: paper forces equal eqs. 7-12", test_paper_forces_equal_eqs_7_12},
    {"model: paper mass matrix is the Hessian of eq. 4", test_paper_mass_matrix_is_hessian_of_eq_4},
    {"model: paper dV/dq is eq. 5 (sign fixed)", test_paper_potential_gradient_is_eq_5},
    {"model: paper kinematics is eqs. 1-3", test_paper_kinematics_is_eqs_1_3},
    {"model: force and stiffness laws by the numbers", test_force_and_stiffness_laws_by_the_numbers},
    {"model: gravity-free steady state is the closed form for any N", test_gravity_free_steady_state_closed_form},
    {"model: M qdd = f and inverse dynamics vanish (8 switch sets)", test_dynamics_solve_mass_matrix},
    {"model: energy conserved without damping (8 switch sets)", test_energy_conserved_without_damping},
    {"model: damped energy never increases, its loss is the dissipation", test_energy_balance_with_damping},
    {"model: equal pressures never bend", test_equal_pressures_never_bend},
    {"model: swapped pressures mirror the arm", test_swapping_pressures_mirrors_the_arm},
    {"model: long simulation ends at the KINSOL equilibrium", test_long_simulation_ends_at_equilibrium},
    {"model: consistent equilibrium converges in N", test_consistent_equilibrium_converges_in_n},
    {"model: arc kinematics smooth at zero bend", test_arc_kinematics_smooth_at_zero_bend},
    {"model: integrator stops exactly, restarts at steps", test_integrator_stops_exactly_and_restarts_at_steps},
    {"model: reset restores the rest state", test_reset_restores_rest_state},
    {"model: dense solves on both sides of the small path", test_dense_solves_on_both_sides_of_the_small_path},
    {"model: bending dampers: the default is critical (N = 3, 6, 12)", test_bending_default_is_critical},
    {"model: bending dampers: a ratio is that bend's damping ratio", test_bending_ratio_is_the_damping_ratio},
    {"model: bending dampers: ratio 0 is the old dynamics, exactly", test_bending_ratio_zero_is_the_old_dynamics},
    {"model: bending dampers: a step response settles", test_bending_step_response_settles},
    {"model: bending dampers leave the statics alone", test_bending_leaves_statics_alone},
    {NULL, NULL},
};
