/* Free objects (objects.c), the energy and dissipated columns, the base's reaction and
 * worlds (--world): a sphere resting on a plane at m g / k, energy kept without dampers
 * and friction and never rising with them, a capsule on an incline sliding or sticking
 * on the right side of tan(angle) = mu, the arm pressing an object onto a floor, the
 * columns' energy balance, what is refused. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "harness.h"
#include "model/equilibrium.h"
#include "model/model.h"
#include "model/params_io.h"

#define PA 101.325
#define G 9.81

/* the consistent preset's planar arm (or doc's arm) with doc laid over it */
static ArmModel *model_of(const char *doc, ArmError *err) {
  ArmParams p;
  if (arm_params_preset(&p, "consistent", err) || arm_params_apply_json(&p, doc, 1, err)) return NULL;
  return arm_model_create(&p, err);
}

/* the pressures all at p_atm: the arm hangs still, out of the objects' way */
static void at_rest(ArmData *d) {
  double p[ARM_MAX_PRESSURES];
  for (int i = 0; i < d->m->np; i++) p[i] = PA;
  ArmError err;
  arm_data_set_pressure_vector(d, p, d->m->np, &err);
}

/* A sphere dropped on a floor settles where its spring carries its weight: the centre at
 * the floor less the radius plus m g / k (4.905e-5 m for 0.1 kg on 2e4 N/m); a capsule
 * lying flat rests on its two ends, m g / 2k each. Held to 1e-9 m: the settled state's
 * error is the integrator's (atol 1e-9 on the position, the damped bounce gone in 0.1 s) */
static void test_object_rests(void) {
  ArmError err = {0};
  for (int capsule = 0; capsule < 2; capsule++) {
    char doc[512];
    snprintf(doc, sizeof doc,
             "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0.6], \"normal\": [0, 0, -1]}], "
             "\"objects\": [{\"type\": \"%s\", \"mass\": 0.1, \"radius\": 0.03, \"length\": %s, \"position\": [0.3, 0, 0.55], "
             "\"orientation\": [0.7071067811865476, 0.7071067811865476, 0, 0]}]}",
             capsule ? "capsule" : "sphere", capsule ? "0.1" : "0");
    ArmModel *m = model_of(doc, &err);
    CHECK(m);
    CHECK(m->nobj == 1);
    ArmData *d = arm_data_create(m);
    at_rest(d);
    CHECK(arm_integrate(d, 3.0) == 0);
    const double *z = d->obj;
    const double depth = (capsule ? 0.5 : 1.0) * 0.1 * G / m->par.contact_stiffness;
    printf("  a %s at rest %.4g mm into the floor (m g / %sk = %.4g mm), still at %.2g m/s\n", capsule ? "capsule" : "sphere",
           1e3 * (z[2] - 0.57), capsule ? "2" : "", 1e3 * depth, fabs(z[9]));
    CHECK_NEAR(z[2], 0.6 - 0.03 + depth, 1e-9);
    CHECK_NEAR(z[0], 0.3, 1e-9);
    CHECK(fabs(z[7]) + fabs(z[8]) + fabs(z[9]) < 1e-7);
    ArmContact c[8];
    const int n = arm_contacts(m, d, d->q, d->qd, c, 8);
    CHECK(n == (capsule ? 2 : 1) && c[0].module == -1 && c[0].object == 0 && c[0].obstacle == 0);
    double fn = 0;
    for (int i = 0; i < n; i++) fn += c[i].fn;
    CHECK_NEAR(fn, 0.1 * G, 1e-6); /* the floor carries the weight */
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* A capsule's principal moments (model.c's closed form: the cylinder and its two
 * hemispheres by volume, each hemisphere's centre of mass 3R/8 from its face) against
 * the solid integrated on a 240^3 grid of its bounding box (midpoint cells: 1e-4 of the
 * moment measured, held to 3e-3), seen through the kinetic energy of a spin about each
 * body axis; its orientation read normalised; spinning free, Euler's equations keep
 * its angular momentum */
static void test_object_inertia(void) {
  ArmError err = {0};
  const double mass = 0.2, R = 0.02, L = 0.08;
  ArmModel *m = model_of("{\"gravity\": 0, \"objects\": [{\"type\": \"capsule\", \"mass\": 0.2, "
                         "\"radius\": 0.02, \"length\": 0.08, \"position\": [1, 0, 0], \"orientation\": [2, 0, 0, 0]}]}",
                         &err);
  CHECK(m);
  CHECK(m->par.objects[0].orientation[0] == 1); /* normalised */
  const int n = 240;
  const double hx = 2 * R / n, hz = (L + 2 * R) / n;
  double vol = 0, ixx = 0, izz = 0;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      for (int k = 0; k < n; k++) {
        const double x = -R + (i + 0.5) * hx, y = -R + (j + 0.5) * hx, z = -L / 2 - R + (k + 0.5) * hz;
        const double zc = fmax(0, fabs(z) - L / 2); /* beyond the cylinder: the cap's sphere */
        if (x * x + y * y + zc * zc > R * R) continue;
        vol += 1, ixx += y * y + z * z, izz += x * x + y * y;
      }
  ixx *= mass / vol, izz *= mass / vol;
  ArmData *d = arm_data_create(m);
  double I[3];
  for (int a = 0; a < 3; a++) {
    memset(d->obj + 7, 0, 6 * sizeof(double));
    d->obj[10 + a] = 3.0; /* rad/s about body axis a (the orientation is the identity) */
    I[a] = 2 * arm_object_energy(m, d->obj) / 9.0;
  }
  printf("  a capsule's moments %.5g, %.5g, %.5g kg m^2; the grid's %.5g, %.5g\n", I[0], I[1], I[2], ixx, izz);
  CHECK(fabs(I[0] - ixx) < 3e-3 * ixx && fabs(I[1] - ixx) < 3e-3 * ixx && fabs(I[2] - izz) < 3e-3 * izz);
  /* free of torque (no gravity, nothing touched) its angular momentum R I R^T w is kept
   * while w precesses about it: 1 s of a spin off its axis, rtol 1e-10 (measured 8e-9 of
   * |L|, held to 1e-7) */
  memset(d->obj + 7, 0, 6 * sizeof(double));
  d->obj[10] = 2.0, d->obj[12] = 5.0; /* rad/s, the orientation the identity */
  d->rtol = 1e-10;
  d->atol = 1e-12;
  double L0[3] = {I[0] * 2.0, 0, I[2] * 5.0}, Lw[3], drift = 0;
  for (int k = 1; k <= 10; k++) {
    CHECK(arm_integrate(d, 0.1 * k) == 0);
    const double *q = d->obj + 3, *w = d->obj + 10, qn = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double qw = q[0] / qn, qx = q[1] / qn, qy = q[2] / qn, qz = q[3] / qn;
    const double Rb[9] = {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy),
                         2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx),
                         2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)};
    double wb[3];
    for (int a = 0; a < 3; a++) wb[a] = Rb[a] * w[0] + Rb[3 + a] * w[1] + Rb[6 + a] * w[2];
    for (int a = 0; a < 3; a++) Lw[a] = Rb[3 * a] * I[0] * wb[0] + Rb[3 * a + 1] * I[1] * wb[1] + Rb[3 * a + 2] * I[2] * wb[2];
    for (int a = 0; a < 3; a++) drift = fmax(drift, fabs(Lw[a] - L0[a]));
  }
  const double Ln = sqrt(L0[0] * L0[0] + L0[2] * L0[2]);
  printf("  spinning off its axis for 1 s its angular momentum kept to %.2g of %.3g kg m^2/s (w now %.3f, %.3f, %.3f)\n",
         drift / Ln, Ln, d->obj[10], d->obj[11], d->obj[12]);
  CHECK(drift < 1e-7 * Ln && fabs(d->obj[11]) > 0.1); /* kept, while w itself turned */
  arm_data_free(d);
  arm_model_free(m);
}

static double energy(ArmData *d) { return arm_energy(d->m, d, d->q, d->qd, d->p); }

/* A sphere and a tumbling capsule dropped onto a floor and a sphere obstacle, the arm
 * still: undamped and frictionless the energy (the objects' kinetic and gravity's, the
 * contacts' springs) is kept to the integrator's tolerance (rtol 1e-10; measured about
 * 1e-8 of the energy, held to 1e-6: each impact's onset is a kink the steps must find);
 * with the dampers and friction it never rises (1e-9 of it: rounding) and energy +
 * dissipated stays what it was (the contacts' power summed by the trapezoid on each
 * step: measured 5e-4 of the energy taken at impacts, held to 1e-3) */
static void test_object_energy(void) {
  ArmError err = {0};
  for (int undamped = 1; undamped >= 0; undamped--) {
    char doc[1024];
    snprintf(doc, sizeof doc,
             "{\"contact_damping\": %s, \"friction\": %s, \"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0.6], "
             "\"normal\": [0.1, 0.05, -1]}, {\"type\": \"sphere\", \"center\": [0.42, 0.03, 0.6], \"radius\": 0.05}], "
             "\"objects\": [{\"type\": \"sphere\", \"mass\": 0.1, \"radius\": 0.03, \"position\": [0.3, 0, 0.45]}, "
             "{\"type\": \"capsule\", \"mass\": 0.2, \"radius\": 0.02, \"length\": 0.08, \"position\": [0.45, 0.0, 0.4], "
             "\"orientation\": [0.9, 0.3, 0.2, 0.1]}]}",
             undamped ? "0" : "30", undamped ? "0" : "0.5");
    ArmModel *m = model_of(doc, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    at_rest(d);
    ArmEquilibrium info; /* the arm hanging still at its steady state: its dampers idle */
    CHECK(arm_equilibrium(m, d, d->p, NULL, d->q, &info, &err) == 0);
    d->rtol = 1e-10;
    d->atol = 1e-12;
    const double E0 = energy(d);
    double scale = 0, drift = 0, rise = 0, last = E0, balance = 0, touched = 0;
    for (int k = 1; k <= 60; k++) {
      if (arm_integrate(d, 0.025 * k)) { fprintf(stderr, "  %s\n", d->error); break; }
      const double E = energy(d);
      for (int i = 0; i < m->nobj; i++) { /* the scale: the objects' largest kinetic energy */
        const double *v = d->obj + ARM_OBJ_STATE * i + 7;
        scale = fmax(scale, 0.5 * m->par.objects[i].mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
      }
      drift = fmax(drift, fabs(E - E0));
      rise = fmax(rise, E - last);
      balance = fmax(balance, fabs(E + d->dissipated - E0));
      last = E;
      touched = fmax(touched, arm_contacts(m, d, d->q, d->qd, NULL, 0));
    }
    CHECK(d->t > 1.49);
    printf("  %s: energy %s %.2g J, energy + dissipated within %.2g J (%.3g J dissipated)\n",
           undamped ? "undamped, frictionless" : "damped, friction", undamped ? "drifted" : "rose at most",
           undamped ? drift : rise, balance, d->dissipated);
    CHECK(touched >= 1);
    if (undamped) {
      CHECK(drift < 1e-6 * scale);
      CHECK(d->dissipated < 1e-9); /* the arm still: its dampers take nothing */
    } else {
      CHECK(rise <= 1e-9 * scale);
      CHECK(d->dissipated > 0.1 * scale);
      CHECK(balance < 1e-3 * d->dissipated);
    }
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* A capsule lying along the fall line of an incline slides when tan(angle) > mu, at
 * g (sin - mu cos) (within 1% after 1 s: friction's regularisation is spent in the first
 * milliseconds), and sticks when tan(angle) < mu: it creeps at the regularised law's
 * speed v_f t / sqrt(1 - t^2), t = tan / mu (5.3 mm/s at 20 deg and mu 0.5), no faster */
static void test_object_incline(void) {
  ArmError err = {0};
  const double angles[2] = {20, 35}, mu = 0.5, vf = 0.005;
  for (int k = 0; k < 2; k++) {
    const double a = angles[k] * M_PI / 180, R = 0.02;
    /* the plane through (0.5, 0, 0.6), its normal up the slope's side; downhill along u */
    const double n[3] = {sin(a), 0, -cos(a)}, u[3] = {cos(a), 0, sin(a)}, b = M_PI / 2 - a;
    char doc[1024];
    snprintf(doc, sizeof doc,
             "{\"friction\": %g, \"friction_velocity\": %g, \"obstacles\": [{\"type\": \"plane\", \"point\": [0.5, 0, 0.6], "
             "\"normal\": [%.17g, 0, %.17g]}], \"objects\": [{\"type\": \"capsule\", \"mass\": 0.1, \"radius\": %g, \"length\": 0.1, "
             "\"position\": [%.17g, 0, %.17g], \"orientation\": [%.17g, 0, %.17g, 0]}]}",
             mu, vf, n[0], n[2], R, 0.5 + (R - 1e-5) * n[0], 0.6 + (R - 1e-5) * n[2], cos(b / 2), sin(b / 2));
    ArmModel *m = model_of(doc, &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    at_rest(d);
    CHECK(arm_integrate(d, 1.0) == 0);
    const double *z = d->obj;
    const double v = z[7] * u[0] + z[8] * u[1] + z[9] * u[2];
    const double t = tan(a) / mu;
    if (t > 1) {
      const double expect = G * (sin(a) - mu * cos(a));
      printf("  at %g deg (tan %.3f > mu %.2f) it slides at %.4g m/s after 1 s (g (sin - mu cos) t = %.4g)\n", angles[k],
             tan(a), mu, v, expect);
      CHECK(fabs(v - expect) < 0.01 * expect);
    } else {
      const double creep = vf * t / sqrt(1 - t * t);
      printf("  at %g deg (tan %.3f < mu %.2f) it creeps at %.3g mm/s (the regularisation's %.3g mm/s)\n", angles[k], tan(a), mu,
             1e3 * v, 1e3 * creep);
      CHECK(v > 0 && v < 1.02 * creep && v > 0.9 * creep);
    }
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* The arm stretched at p_max presses a sphere onto a floor below its tip: once settled,
 * the sphere is held by the floor and the arm: their forces and its weight sum to zero
 * within 1e-4 N (the remnant is the springs' k times the positions' tolerance, 2e4 N/m x
 * 1e-9 m, measured 2e-7 to 3e-5 N over 10-30 s), the arm pressing it with the force
 * the floor returns */
static void test_object_pressed(void) {
  ArmError err = {0};
  ArmModel *m = model_of("{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0.52], \"normal\": [0, 0, -1]}], "
                         "\"objects\": [{\"type\": \"sphere\", \"mass\": 0.05, \"radius\": 0.03, \"position\": [0, 0, 0.49]}]}",
                         &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  CHECK(arm_data_set_pressures(d, 448, 448, &err) == 0);
  CHECK(arm_integrate(d, 15.0) == 0);
  ArmContact c[64];
  const int n = arm_contacts(m, d, d->q, d->qd, c, 64);
  double on_arm[3] = {0, 0, 0}, on_sphere[3] = {0, 0, 0.05 * G};
  int arm_points = 0;
  for (int i = 0; i < n; i++)
    for (int a = 0; a < 3; a++) {
      if (c[i].module >= 0 && c[i].object == 0) on_arm[a] += c[i].force[a], on_sphere[a] -= c[i].force[a], arm_points += !a;
      if (c[i].module < 0) on_sphere[a] += c[i].force[a];
    }
  const ArmShape sh = arm_shape(m, d->q);
  printf("  the arm presses a sphere with %.4g N at %d points, the sphere's net force %.2g N, the tip at z %.4f m\n",
         -on_arm[2], arm_points, fabs(on_sphere[0]) + fabs(on_sphere[1]) + fabs(on_sphere[2]), sh.tip[1]);
  CHECK(arm_points >= 1 && on_arm[2] < -0.5); /* pressed: the sphere pushes the arm back (-z) */
  for (int a = 0; a < 3; a++) CHECK(fabs(on_sphere[a]) < 1e-4);
  /* in by the push and its weight over the floor's spring */
  CHECK_NEAR(d->obj[2], 0.49 + (-on_arm[2] + 0.05 * G) / m->par.contact_stiffness, 1e-8);
  arm_data_free(d);
  arm_model_free(m);
}

/* At a steady state pressed onto a plane (and, for the planar arm, its first module
 * against a sphere: points that load no body) the base's reaction (the chain's root
 * wrench, RNEA's backward pass) is minus gravity on every body and the contacts' forces
 * as reported, force and moment about the origin: nothing else acts on the arm. The
 * steady state's residual is checked first (1e-8 N: KINSOL's). Held to 1e-9 of the
 * weight (and of the weight times the arm's length): rounding */
static void test_base_reaction(void) {
  ArmError err = {0};
  for (int octarm = 0; octarm < 2; octarm++) {
    ArmModel *m = model_of(octarm ? "{\"arm\": \"octarm\", \"gravity_vector\": [9.81, 0, 0], \"payload_mass\": 0.2, "
                                    "\"obstacles\": [{\"type\": \"plane\", \"point\": [0.02, 0, 0], "
                                    "\"normal\": [-1, 0, 0]}]}"
                                  : "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0.44], \"normal\": [0, 0, -1]}, "
                                    "{\"type\": \"sphere\", \"center\": [0.03, 0, 0.07], \"radius\": 0.0135}]}",
                           &err);
    CHECK(m);
    ArmData *d = arm_data_create(m);
    double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q], zero[ARM_MAX_Q] = {0}, res[ARM_MAX_Q];
    for (int i = 0; i < m->np; i++) p[i] = octarm ? PA : m->par.p_max;
    ArmEquilibrium info;
    CHECK(arm_equilibrium(m, d, p, NULL, q, &info, &err) == 0);
    arm_static_residual(m, d, q, p, res);
    double worst_res = 0;
    for (int i = 0; i < m->nq; i++) worst_res = fmax(worst_res, fabs(res[i]));
    CHECK(worst_res < 1e-8);
    double root[6];
    arm_base_wrench(m, d, q, zero, zero, p, root);
    double P[3 * ARM_MAX_MODULES], R[9 * ARM_MAX_MODULES], F[3], M[3] = {0, 0, 0}, mass = m->pay_mass;
    arm_frames(m, d, q, P, R);
    for (int k = 0; k < m->n; k++) mass += m->mass[k];
    for (int a = 0; a < 3; a++) F[a] = mass * m->gravity[a];
    for (int k = 0; k <= m->n; k++) { /* gravity's moments: each body, then the payload's centre */
      const double mk = k < m->n ? m->mass[k] : m->pay_mass;
      double x[3];
      for (int a = 0; a < 3; a++) x[a] = k < m->n ? P[3 * k + a] : P[3 * (m->n - 1) + a] + m->pay_offset * R[9 * (m->n - 1) + 3 * a + 2];
      M[0] += mk * (x[1] * m->gravity[2] - x[2] * m->gravity[1]);
      M[1] += mk * (x[2] * m->gravity[0] - x[0] * m->gravity[2]);
      M[2] += mk * (x[0] * m->gravity[1] - x[1] * m->gravity[0]);
    }
    ArmContact c[256];
    const int n = arm_contacts(m, d, q, NULL, c, 256);
    int first = 0;
    CHECK(n >= 1 && n <= 256);
    for (int i = 0; i < n; i++) {
      first += c[i].module == 0;
      const double *x = c[i].x, *f = c[i].force;
      for (int a = 0; a < 3; a++) F[a] += f[a];
      M[0] += x[1] * f[2] - x[2] * f[1], M[1] += x[2] * f[0] - x[0] * f[2], M[2] += x[0] * f[1] - x[1] * f[0];
    }
    double worst_f = 0, worst_m = 0;
    for (int a = 0; a < 3; a++) worst_f = fmax(worst_f, fabs(root[3 + a] + F[a])), worst_m = fmax(worst_m, fabs(root[a] + M[a]));
    printf("  %s pressed: %d contacts (%d on the first module), the base's reaction (%.4g, %.4g, %.4g) N within %.2g N "
           "and %.2g N m of -(gravity + contacts)\n", octarm ? "Octarm VI" : "planar N = 3", n, first, root[3], root[4], root[5],
           worst_f, worst_m);
    CHECK(octarm || first >= 1); /* the planar arm against the sphere */
    CHECK(worst_f < 1e-9 * mass * G && worst_m < 1e-9 * mass * G * 1.5);
    arm_data_free(d);
    arm_model_free(m);
  }
}

/* simulate's energy and dissipated columns, every arm (and with a world force on the
 * tip, its potential -F . (P - P_rest) in the energy): dissipated starts at 0 and never
 * falls; energy + dissipated is what it was after a pressure step (the dampers' power
 * summed by the cubic through each step's ends: measured 1e-7 J, held to 1e-5 of the
 * energy dissipated) */
static void test_energy_columns(void) {
  static const char *const cmds[] = {"simulate --p1 300 --p2 101.325 --t-end 3 --dt 0.01",
                                     "simulate --p1 300 --p2 101.325 --tip-force 1,0,0.5 --t-end 3 --dt 0.01",
                                     "simulate --arm octarm --pressures 101.325,448,101.325,101.325,300,101.325,200,101.325,448 "
                                     "--t-end 3 --dt 0.01"};
  for (int c = 0; c < 3; c++) {
    CHECK(harness_run(cmds[c]) == 0);
    const char *head = harness_out, *nl = strchr(head, '\n');
    CHECK(nl && nl - head > 20 && !strncmp(nl - 18, ",energy,dissipated", 18));
    double E0 = 0, D = 0, worst = 0, lastD = 0;
    int rows = 0, falls = 0;
    for (const char *line = nl + 1; *line; rows++) {
      const char *end = strchr(line, '\n');
      if (!end) break;
      const char *c2 = end;
      while (c2 > line && c2[-1] != ',') c2--; /* the last two fields */
      const char *c1 = c2 - 1;
      while (c1 > line && c1[-1] != ',') c1--;
      const double E = atof(c1);
      D = atof(c2);
      if (rows == 0) CHECK(D == 0);
      if (rows == 1) E0 = E + D;
      if (rows >= 1) worst = fmax(worst, fabs(E + D - E0));
      falls += D < lastD;
      lastD = D;
      line = end + 1;
    }
    printf("  %s: %d rows, energy + dissipated within %.2g J, %.4g J dissipated\n",
           c == 2 ? "Octarm VI" : c ? "planar N = 3 with a tip force (its potential in)" : "planar N = 3", rows, worst, D);
    CHECK(rows == 301 && falls == 0 && D > 0.1 && worst < 1e-5 * D);
  }
}

/* Refused objects name the field and the range; an object overlapping the arm's
 * start names itself and the depth (exit 2) and nothing is written */
static void test_objects_refused(void) {
  static const struct { const char *obj, *says; } bad[] = {
      {"{\"type\": \"sphere\", \"mass\": 0, \"radius\": 0.03, \"position\": [1, 0, 0]}", "objects[1].mass: expects a mass in (0, 1000] kg"},
      {"{\"type\": \"sphere\", \"mass\": 1, \"radius\": -0.03, \"position\": [1, 0, 0]}", "objects[1].radius: expects a radius in (0, 10] m"},
      {"{\"type\": \"capsule\", \"mass\": 1, \"radius\": 0.03, \"position\": [1, 0, 0]}", "objects[1].length: a capsule's must be in (0, 10] m"},
      {"{\"type\": \"sphere\", \"mass\": 1, \"radius\": 0.03, \"length\": 0.1, \"position\": [1, 0, 0]}", "objects[1].length: a sphere has none"},
      {"{\"type\": \"sphere\", \"mass\": 1, \"radius\": 0.03, \"position\": [1, 0, 0], \"orientation\": [0, 0, 0, 0]}", "objects[1].orientation: is zero"},
      {"{\"type\": \"cube\", \"mass\": 1, \"radius\": 0.03, \"position\": [1, 0, 0]}", "objects[1].type: expects \"sphere\" or \"capsule\""},
      {"{\"type\": \"sphere\", \"mass\": 1, \"radius\": 0.03}", "objects[1].position: missing"},
      {"{\"type\": \"sphere\", \"mass\": 1, \"radius\": 0.03, \"position\": [1, 0, 1e999]}", "objects[1].position[2]: not a finite number"},
      {"{\"type\": \"sphere\", \"mass\": 1, \"radius\": 0.03, \"position\": [1, 0, 0], \"colour\": 1}", "objects[1].colour: not a key of an object"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    ArmParams p, before;
    ArmError err = {0};
    arm_params_preset(&p, "consistent", &err);
    memcpy(&before, &p, sizeof p);
    char doc[512];
    snprintf(doc, sizeof doc, "{\"objects\": [%s]}", bad[i].obj);
    CHECK(arm_params_apply_json(&p, doc, 1, &err) != 0);
    if (!strstr(err.message, bad[i].says)) fprintf(stderr, "  got: %s\n", err.message);
    CHECK(strstr(err.message, bad[i].says));
    if (strncmp(err.field, "objects", 7)) fprintf(stderr, "  field: %s\n", err.field);
    CHECK(!strncmp(err.field, "objects", 7));
    CHECK(memcmp(&p, &before, sizeof p) == 0); /* nothing taken */
  }
  { /* and two of the obstacles' and the law's: a capsule of no length, a spring of none */
    ArmParams p, before;
    ArmError err = {0};
    arm_params_preset(&p, "consistent", &err);
    memcpy(&before, &p, sizeof p);
    CHECK(arm_params_apply_json(&p, "{\"obstacles\": [{\"type\": \"capsule\", \"a\": [1, 0, 0], \"b\": [1, 0, 0], "
                                    "\"radius\": 0.1}]}", 1, &err) != 0);
    CHECK(strstr(err.message, "obstacles[1]: a capsule's a and b coincide"));
    CHECK(memcmp(&p, &before, sizeof p) == 0);
    CHECK(arm_params_apply_json(&p, "{\"contact_stiffness\": 0}", 1, &err) == 0); /* ranges: the model's to check */
    CHECK(arm_model_create(&p, &err) == NULL);
    CHECK(strstr(err.message, "contact_stiffness: 0 is outside (0, 1e+07] N/m"));
  }
  FILE *f = fopen("/tmp/armsim_test_objects.json", "w");
  CHECK(f);
  fputs("{\"objects\": [{\"type\": \"sphere\", \"mass\": 0.1, \"radius\": 0.03, \"position\": [1, 0, 0]}, "
        "{\"type\": \"sphere\", \"mass\": 0.1, \"radius\": 0.03, \"position\": [0.02, 0, 0.2]}]}", f);
  fclose(f);
  unlink("/tmp/armsim_test_objects.csv");
  CHECK(harness_run("simulate --world /tmp/armsim_test_objects.json --p1 200 --p2 101.325 --out /tmp/armsim_test_objects.csv") == 2);
  CHECK(strstr(harness_err, "object 2 overlaps the arm's straight rest state by 26.7 mm (module 2)"));
  struct stat st;
  CHECK(stat("/tmp/armsim_test_objects.csv", &st) != 0);
  f = fopen("/tmp/armsim_test_objects.json", "w"); /* an object sunk into a floor: launched, were it taken */
  CHECK(f);
  fputs("{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0.6], \"normal\": [0, 0, -1]}], \"objects\": [{\"type\": "
        "\"sphere\", \"mass\": 0.05, \"radius\": 0.03, \"position\": [0.3, 0, 0.62]}]}", f);
  fclose(f);
  CHECK(harness_run("simulate --world /tmp/armsim_test_objects.json --p1 200 --p2 101.325 --out /tmp/armsim_test_objects.csv") == 2);
  CHECK(strstr(harness_err, "object 1 is 50 mm inside obstacle 1 (at most 1 mm: resting on it)"));
  CHECK(stat("/tmp/armsim_test_objects.csv", &st) != 0);
  unlink("/tmp/armsim_test_objects.json");
}

/* --world: a shipped world at its own pressures, with nothing else given; options and
 * --params laid over it; a world's refused pressures and keys named */
static void test_worlds(void) {
  CHECK(harness_run("equilibrium --world data/worlds/wall_octarm.json --format json") == 0);
  const char *tip = strstr(harness_out, "\"tip_x\":");
  CHECK(tip);
  const double x = atof(tip + 8); /* the wall at x = 0.03 stops the tube of 0.01905 m */
  printf("  wall_octarm: the steady tip at x = %.5f m against the wall's 0.03 - 0.01905\n", x);
  CHECK(x > 0.03 - 0.01905 - 1e-3 && x < 0.03 - 0.01905 + 1e-3);
  CHECK(strstr(harness_out, "\"p_3_2\":\t448.15") || strstr(harness_out, "\"p_3_2\": 448.15"));
  CHECK(harness_run("equilibrium --world data/worlds/wall_octarm.json --pressures 101.325,101.325,101.325,101.325,"
                    "101.325,101.325,101.325,101.325,101.325 --format json") == 0);
  CHECK(strstr(harness_out, "\"tip_x\":") && fabs(atof(strstr(harness_out, "\"tip_x\":") + 8)) < 1e-9);
  FILE *f = fopen("/tmp/armsim_test_world.json", "w");
  CHECK(f);
  fputs("{\"name\": \"w\", \"arm\": \"octarm\", \"pressures\": [200, 200]}", f);
  fclose(f);
  CHECK(harness_run("equilibrium --world /tmp/armsim_test_world.json") == 2);
  CHECK(strstr(harness_err, "--world: /tmp/armsim_test_world.json: pressures: 2 given, this arm has 9"));
  f = fopen("/tmp/armsim_test_world.json", "w");
  CHECK(f);
  fputs("{\"name\": \"w\", \"p1\": 200, \"p2\": 600}", f);
  fclose(f);
  CHECK(harness_run("equilibrium --world /tmp/armsim_test_world.json") == 2);
  CHECK(strstr(harness_err, "p2") && strstr(harness_err, "448.15"));
  f = fopen("/tmp/armsim_test_world.json", "w");
  CHECK(f);
  fputs("{\"name\": \"w\", \"weather\": 1}", f);
  fclose(f);
  CHECK(harness_run("params --world /tmp/armsim_test_world.json") == 2);
  CHECK(strstr(harness_err, "/tmp/armsim_test_world.json: weather: unknown parameter key"));
  unlink("/tmp/armsim_test_world.json");
}

const TestCase objects_tests[] = {
    {"objects: a sphere and a capsule rest on a plane at m g / k", test_object_rests},
    {"objects: energy kept undamped, never rising with dampers and friction", test_object_energy},
    {"objects: a capsule's inertia is the solid's; spinning free it keeps its momentum", test_object_inertia},
    {"objects: a capsule on an incline slides or sticks against mu", test_object_incline},
    {"objects: the arm presses one onto a floor; the forces balance", test_object_pressed},
    {"world: the base's reaction is minus gravity and the contacts", test_base_reaction},
    {"world: simulate's energy and dissipated columns balance", test_energy_columns},
    {"objects: refused ones name the field; an overlap names the object", test_objects_refused},
    {"world: --world at its own pressures; refused worlds", test_worlds},
    {NULL, NULL},
};
