/* The pressure supply (model/supply.h): a blocked chamber fills along ISO 6358's curve
 * computed here on its own, a moving one keeps its gas's energy balance, every steady
 * state is the ideal supply's, the ideal supply is today's trajectories, the columns,
 * and what is refused. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "armsim/armsim.h"
#include "harness.h"
#include "model/equilibrium.h"
#include "model/model.h"
#include "model/params_io.h"
#include "model/sundials.h"
#include "model/supply.h"

#define PA 101.325 /* kPa */

/* the test's own ISO 6358 (the 1989 form, m = 0.5): kg/s from p_up to p_dn (Pa) */
static double iso_flow(double C, double b, double p_up, double p_dn) {
  if (p_dn >= p_up) return 0;
  const double r = p_dn / p_up, x = (r - b) / (1 - b);
  return C * 1.185 * p_up * (r <= b ? 1 : sqrt(1 - x * x));
}

/* the regulator as the docs state it: u = clamp(G (p_cmd - p), -1, 1); the two ports
 * blended through the null, w = (1 + tanh(u / 0.02)) / 2 */
static double flow(double G, double C, double b, double ps, double pa, double pc, double p) {
  double u = G * (pc - p);
  u = u > 1 ? 1 : u < -1 ? -1 : u;
  const double w = 0.5 * (1 + tanh(u / 0.02));
  return u * (w * iso_flow(C, b, 1e3 * ps, 1e3 * p) + (1 - w) * iso_flow(C, b, 1e3 * p, 1e3 * pa));
}

/* the planar arm of the consistent preset under the valve supply, n as given */
static ArmModel *valve_arm(double n, ArmError *err) {
  ArmParams p;
  arm_params_preset(&p, "consistent", err);
  arm_params_set(&p, "supply", "valve", err);
  arm_params_set_number(&p, "polytropic_index", n, err);
  return arm_model_create(&p, err);
}

/* A blocked actuator (the arm held at its rest length) commanded to p_max from p_atm:
 * while the valve is fully open (error over 1/G = 20 kPa) and the flow choked (p below
 * b p_s = 280 kPa), the chamber's pressure rises at the one rate n R T0 C rho0 p_s / V;
 * after that it follows the subsonic curve, here integrated by RK4 at 10 us. */
static void test_blocked_chamber_fills_along_iso6358(void) {
  ArmError err = {0};
  ArmModel *m = valve_arm(1.2, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  d->hold_arm = 1;
  d->rtol = 1e-10, d->atol = 1e-12;
  const double cmd[2] = {448, 448};
  CHECK(arm_data_set_pressure_vector(d, cmd, 2, &err) == 0);
  CHECK(d->p[0] == PA && d->p[1] == PA); /* the chambers start at p_atm */
  /* V = pi D^2/4 x the actuator's rest length 0.3937 m, D = 0.0127 m */
  const double V = M_PI * 0.0127 * 0.0127 / 4 * 0.3937, n = 1.2, RT = 287.05 * 293.15;
  const double C = 5e-9, b = 0.4, ps = 700, G = 0.05;
  const double choked = n * RT * C * 1.185 * ps * 1e3 / V * 1e-3; /* kPa/s */
  /* 1.2 x 84149.7 J/kg x 5e-9 m^3/(s Pa) x 1.185 kg/m^3 x 7e5 Pa / 4.98727e-5 m^3, by hand */
  CHECK_NEAR(choked, 8397.5, 0.1);
  double p = PA, t = 0, worst = 0;
  for (int k = 1; k <= 400; k++) { /* 0.5 ms rows to 0.2 s */
    const double t1 = 0.0005 * k;
    CHECK(arm_integrate(d, t1) == 0);
    while (t < t1 - 1e-12) { /* RK4 of dp/dt = n R T0 qm / V (kPa/s) */
      const double h = fmin(1e-5, t1 - t);
      double k1 = n * RT * flow(G, C, b, ps, PA, 448, p) / V * 1e-3;
      double k2 = n * RT * flow(G, C, b, ps, PA, 448, p + h / 2 * k1) / V * 1e-3;
      double k3 = n * RT * flow(G, C, b, ps, PA, 448, p + h / 2 * k2) / V * 1e-3;
      double k4 = n * RT * flow(G, C, b, ps, PA, 448, p + h * k3) / V * 1e-3;
      p += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
    }
    if (p < 0.4 * ps && 448 - p > 20) /* choked and open: the straight line */
      CHECK_NEAR(d->p[0], PA + choked * t1, 1e-6 * choked * t1);
    worst = fmax(worst, fabs(d->p[0] - p));
    CHECK(d->p[1] == d->p[0]);
    CHECK(d->q[0] == m->sec[0].s0); /* held */
  }
  /* CVODE at rtol 1e-10 against RK4: both far below 1e-4 kPa of a 350 kPa rise */
  CHECK(worst < 1e-4);
  CHECK_NEAR(d->p[0], 448, 1e-3); /* settled on the command: no droop */
  arm_data_free(d);
  arm_model_free(m);
}

/* A free arm's chambers: the gas's energy balance d(pV)/dt = n R T0 qm - (n - 1) p dV/dt
 * holds along the trajectory, its terms computed here from the rows (V from the
 * actuators' lengths, qm from the law above); with n = 1 it is the mass balance. As the
 * actuator extends its chamber grows, and its pressure lags the blocked one's. */
static void energy_balance(double n) {
  ArmError err = {0};
  ArmModel *m = valve_arm(n, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m), *blocked = arm_data_create(m);
  blocked->hold_arm = 1;
  d->rtol = blocked->rtol = 1e-10, d->atol = blocked->atol = 1e-12;
  const double cmd[2] = {400, 200};
  CHECK(arm_data_set_pressure_vector(d, cmd, 2, &err) == 0);
  CHECK(arm_data_set_pressure_vector(blocked, cmd, 2, &err) == 0);
  const double RT = 287.05 * 293.15, A = M_PI * 0.0127 * 0.0127 / 4, r = 0.0127;
  const int N = 3;
  enum { K = 4000 };                                 /* rows of 50 us: to 0.2 s */
  static double pv[K + 1][2], hin[K + 1][2], pa[K + 1][2], va[K + 1][2], pbl[K + 1];
  double lag = 0;
  for (int k = 0; k <= K; k++) {
    const double t = 5e-5 * k;
    CHECK(arm_integrate(d, t) == 0 && arm_integrate(blocked, t) == 0);
    /* the planar arm's actuators: at 180 deg L = sum s + r sum theta, at 0 deg minus */
    double s = 0, th = 0;
    for (int i = 0; i < N; i++) s += d->q[2 * i], th += d->q[2 * i + 1];
    const double V[2] = {A * (s + r * th), A * (s - r * th)};
    for (int a = 0; a < 2; a++) {
      pv[k][a] = 1e3 * d->p[a] * V[a];
      hin[k][a] = n * RT * flow(0.05, 5e-9, 0.4, 700, PA, cmd[a], d->p[a]);
      pa[k][a] = 1e3 * d->p[a], va[k][a] = V[a];
    }
    pbl[k] = blocked->p[0];
    if (t <= 0.03) lag = fmax(lag, pbl[k] - d->p[0]);
  }
  for (int a = 0; a < 2; a++) {
    /* the enthalpy in and the work (n - 1) p dV by trapezoids over the 50 us rows */
    double in = 0, w = 0, worst = 0, rise = 0;
    for (int k = 1; k <= K; k++) {
      in += 0.5 * 5e-5 * (hin[k][a] + hin[k - 1][a]);
      w += (n - 1) * 0.5 * (pa[k][a] + pa[k - 1][a]) * (va[k][a] - va[k - 1][a]);
      const double bal = pv[k][a] - pv[0][a] - (in - w);
      worst = fmax(worst, fabs(bal));
      rise = fmax(rise, fabs(pv[k][a] - pv[0][a]));
    }
    CHECK(rise > 1);
    /* the sums' own error, at the kinks where the valve leaves full opening: 3.4e-5 J
     * on rises of 7 and 19 J (5e-6 of them); held to 2e-5 */
    CHECK(worst < 2e-5 * rise);
  }
  /* the extending actuator's chamber grows: its pressure lags the blocked one's by kPa */
  CHECK(lag > 1);
  /* and later swings about its command as the arm rings, settling on it */
  CHECK_NEAR(d->p[0], 400, 2);
  arm_data_free(d);
  arm_data_free(blocked);
  arm_model_free(m);
}
static void test_free_chamber_energy_balance_polytropic(void) { energy_balance(1.2); }
static void test_free_chamber_mass_balance_isothermal(void) { energy_balance(1.0); }

/* Settled, the valve supply's arm is the ideal one's steady state: the regulator has no
 * droop. Octarm VI, 9 chambers, after 4 s. */
static void test_valve_settles_on_the_ideal_steady_state(void) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
  CHECK(arm_params_set(&p, "supply", "valve", &err) == 0);
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  const double cmd[9] = {300, 150, 200, 250, 120, 330, PA, 400, 200};
  CHECK(arm_data_set_pressure_vector(d, cmd, 9, &err) == 0);
  CHECK(arm_integrate(d, 40) == 0);
  double q[ARM_MAX_Q];
  ArmEquilibrium info;
  CHECK(arm_equilibrium(m, d, cmd, NULL, q, &info, &err) == 0);
  double dq = 0;
  for (int i = 0; i < m->nq; i++) dq = fmax(dq, fabs(q[i] - d->q[i]));
  for (int i = 0; i < 9; i++) CHECK_NEAR(d->p[i], cmd[i], 1e-3); /* the slowest mode's tail */
  CHECK(dq < 1e-6); /* m or rad: the slowest bend's tail at 40 s (the ideal supply's: 3e-8) */
  arm_data_free(d);
  arm_model_free(m);
}

/* The Newton matrix with the gas's spring: under a stiff regulator (5 1/kPa: fully open
 * at 0.2 kPa) Octarm VI's 10 s after a step of all nine commands take about as many
 * steps on the chain's O(N) matrix (the spring added by Woodbury's identity) as on the
 * dense one, and the two agree */
static void test_valve_newton_has_the_gas_spring(void) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_set_arm(&p, ARM_ARM_OCTARM, 3, &err);
  CHECK(arm_params_set(&p, "supply", "valve", &err) == 0 && arm_params_set(&p, "regulator_gain", "5", &err) == 0);
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  const double cmd[9] = {400, 150, 200, 250, 120, 330, PA, 400, 200};
  double tip[2][3];
  long steps[2];
  for (int k = 0; k < 2; k++) {
    ArmData *d = arm_data_create(m);
    d->newton = k ? ARM_NEWTON_DENSE : ARM_NEWTON_CHAIN;
    CHECK(arm_data_set_pressure_vector(d, cmd, 9, &err) == 0);
    CHECK(arm_integrate(d, 10) == 0);
    ArmSolverStats st;
    arm_integrator_stats(d, &st);
    steps[k] = st.steps;
    ArmSectionShape sh[ARM_MAX_SECTIONS];
    arm_section_shapes(m, d->q, sh);
    memcpy(tip[k], sh[2].tip, sizeof tip[k]);
    arm_data_free(d);
  }
  /* measured 4,719 and 3,772 (the chain's leaves out gravity's and the velocity terms);
   * with Woodbury's correction of the wrong sign, 5,702 */
  CHECK(steps[0] < 1.35 * steps[1]);
  for (int c = 0; c < 3; c++) CHECK_NEAR(tip[0][c], tip[1][c], 1e-6); /* m: both at rtol 1e-6 */
  arm_model_free(m);
}

/* The CLI: under the valve the commands sit beside the chambers' pressures, which start
 * at p_atm; under the ideal supply (the default, or named) the table is today's byte for
 * byte, and no _cmd column appears */
static void test_columns_and_the_ideal_supply(void) {
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.2 --dt 0.1 --set supply=valve") == 0);
  CHECK(strstr(harness_out, "tip_z,p1,p2,p1_cmd,p2_cmd,energy,"));
  CHECK(strstr(harness_out, ",101.325,101.325,300,150,")); /* row 0: the chambers at p_atm */
  static char plain[sizeof harness_out];
  CHECK(harness_run("simulate --schedule tests/reference/schedule_planar.csv --t-end 3 --dt 0.05") == 0);
  memcpy(plain, harness_out, sizeof plain);
  CHECK(!strstr(plain, "_cmd"));
  CHECK(harness_run("simulate --schedule tests/reference/schedule_planar.csv --t-end 3 --dt 0.05 --set supply=ideal") == 0);
  CHECK(strcmp(plain, harness_out) == 0);
  /* and today's bytes: tests/reference/ideal_*.csv were written by the build before the
   * supply existed (commit 81bfbc5); a change to the model's rounding must write them anew */
  static char today[sizeof harness_out];
  harness_slurp("tests/reference/ideal_planar.csv", today, sizeof today);
  CHECK(today[0] && strcmp(plain, today) == 0);
  CHECK(harness_run("simulate --arm octarm --schedule tests/reference/schedule_octarm.csv --t-end 2 --dt 0.1") == 0);
  harness_slurp("tests/reference/ideal_octarm.csv", today, sizeof today);
  CHECK(today[0] && strcmp(harness_out, today) == 0);
  CHECK(harness_run("simulate --arm octarm --pressures 300,150,150,150,300,150,150,150,300 --t-end 0.1 --dt 0.1 "
                    "--set supply=valve --format json") == 0);
  CHECK(strstr(harness_out, "\"p_3_3\", \"p_cmd_1_1\"") || strstr(harness_out, "\"p_3_3\",\"p_cmd_1_1\""));
  CHECK(harness_run("params --set supply=valve") == 0 && strstr(harness_out, "\"chamber_volume_per_length\":\t0.000126676"));
}

/* Refused: each names its key and range, and the command writes nothing */
static void test_supply_refusals(void) {
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.1 --set supply=pump") != 0 && !harness_out[0]);
  CHECK(strstr(harness_err, "supply") && strstr(harness_err, "ideal") && strstr(harness_err, "valve"));
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.1 --set valve_critical_ratio=1") != 0 && !harness_out[0]);
  CHECK(strstr(harness_err, "valve_critical_ratio") && strstr(harness_err, "0.999"));
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.1 --set supply_pressure=90") != 0 && !harness_out[0]);
  CHECK(strstr(harness_err, "supply_pressure") && strstr(harness_err, "(101.325, 10000] kPa"));
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.1 --set supply=valve --set supply_pressure=400") != 0 &&
        !harness_out[0]);
  CHECK(strstr(harness_err, "supply_pressure: 400 kPa is below p_max 448.15 kPa"));
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.1 --set supply_pressure=400") == 0); /* ideal: unused */
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.1 --set polytropic_index=0.5") != 0 && !harness_out[0]);
  CHECK(strstr(harness_err, "polytropic_index") && strstr(harness_err, "1.67"));
  CHECK(harness_run("simulate --p1 300 --p2 150 --t-end 0.1 --set regulator_gain=0") != 0 && !harness_out[0]);
  CHECK(strstr(harness_err, "regulator_gain"));
}

/* The C API: the command set, the chambers filling toward it; ideal: the same at once */
static void test_api_commands_and_chambers(void) {
  armsim_error e;
  armsim_params *p = armsim_params_create("consistent", &e);
  CHECK(p && armsim_params_set(p, "supply", "valve", &e) == 0);
  armsim_model *m = armsim_model_create(p, &e);
  armsim_params_free(p);
  CHECK(m);
  armsim_data *d = armsim_data_create(m, &e);
  const double cmd[2] = {300, 150};
  double pc[2], pch[2];
  CHECK(armsim_data_set_pressures(d, cmd, 2, &e) == 0);
  armsim_data_pressures_cmd(d, pc);
  armsim_data_pressures(d, pch);
  CHECK(pc[0] == 300 && pc[1] == 150 && pch[0] == PA && pch[1] == PA);
  CHECK(armsim_step(d, 0.005, &e) == 0); /* 5 ms: on the way (choked: ~8,400 kPa/s) */
  armsim_data_pressures(d, pch);
  CHECK(pch[0] > 130 && pch[0] < 200 && pch[1] > PA && pch[1] < 150);
  CHECK(armsim_step(d, 1.0, &e) == 0);
  armsim_data_pressures(d, pch);
  CHECK_NEAR(pch[0], 300, 0.05); /* the last of the ringing at 1 s */
  CHECK_NEAR(pch[1], 150, 0.05);
  const double bad[2] = {999, 150};
  CHECK(armsim_data_set_pressures(d, bad, 2, &e) == -1);
  armsim_data_pressures_cmd(d, pc);
  CHECK(pc[0] == 300 && pc[1] == 150); /* refused: the command stays */
  armsim_data_free(d);
  armsim_model_free(m);
}

/* plot --compare-supply: a 900 x 1000 PNG, written whole; refused beside another plot */
static void test_plot_compare_supply(void) {
  const char *out = "/tmp/armsim_test_supply.png";
  unlink(out);
  CHECK(harness_run("plot --p1 300 --p2 150 --t-end 0.3 --compare-supply --out /tmp/armsim_test_supply.png") == 0);
  FILE *f = fopen(out, "rb");
  CHECK(f);
  unsigned char h[24];
  const size_t got = fread(h, 1, sizeof h, f);
  fclose(f);
  CHECK(got == 24 && !memcmp(h + 1, "PNG", 3));
  const unsigned w = (unsigned)h[16] << 24 | h[17] << 16 | h[18] << 8 | h[19];
  const unsigned hh = (unsigned)h[20] << 24 | h[21] << 16 | h[22] << 8 | h[23];
  CHECK(w == 900 && hh == 1000);
  unlink(out);
  CHECK(harness_run("plot --p1 300 --p2 150 --t-end 0.3 --compare-supply --sweep --out /tmp/armsim_test_supply.png") != 0);
  CHECK(strstr(harness_err, "--compare-supply") && access(out, F_OK) != 0);
}

const TestCase supply_tests[] = {
    {"supply: plot --compare-supply", test_plot_compare_supply},
    {"supply: the C API's commands and chambers", test_api_commands_and_chambers},
    {"supply: the Newton matrix has the gas's spring", test_valve_newton_has_the_gas_spring},
    {"supply: a blocked chamber fills along ISO 6358's curve", test_blocked_chamber_fills_along_iso6358},
    {"supply: a moving chamber keeps its energy balance (n = 1.2)", test_free_chamber_energy_balance_polytropic},
    {"supply: a moving chamber keeps its mass (n = 1)", test_free_chamber_mass_balance_isothermal},
    {"supply: the valve settles on the ideal steady state", test_valve_settles_on_the_ideal_steady_state},
    {"supply: the columns, and the ideal supply is today's", test_columns_and_the_ideal_supply},
    {"supply: refusals name the key and range", test_supply_refusals},
    {NULL, NULL},
};
