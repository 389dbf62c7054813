/* The pressure supply: how a commanded pressure reaches an actuator's chamber.
 *
 * supply ideal: the chamber holds the command the instant it is set (the paper's model,
 * armsim's until now). supply valve: each actuator's chamber pressure p is a state. A
 * proportional regulator opens its valve by
 *
 *   u = clamp(G (p_cmd - p), -1, 1)                    G: regulator_gain, 1/kPa
 *
 * toward the supply (u > 0) or the exhaust (u < 0); the valve passes ISO 6358's mass flow
 *
 *   qm = |u| C rho0 p_up psi(p_dn / p_up),  psi = 1 (r <= b), sqrt(1 - ((r - b)/(1 - b))^2)
 *
 * (C: valve_conductance, m^3/(s Pa); b: valve_critical_ratio; rho0 = 1.185 kg/m^3 at
 * ISO 8778's reference 100 kPa, 20 C; the gas upstream at that temperature), from
 * supply_pressure into the chamber or from the chamber to p_atm. Through the valve's
 * null the two ports blend, qm = u (w qm_supply + (1 - w) qm_exhaust), w = (1 + tanh(u /
 * 0.02)) / 2, as a spool's underlap does: the flow's slope is then smooth where every
 * steady state sits (an exact switch there is a kink the integrator pays for: make
 * bench, Octarm VI, 2.3 x the steps); beyond 10% of the stroke it is ISO 6358's to 1e-4.
 * The chamber's volume
 * follows its actuator's length, V = v L (v: chamber_volume_per_length, L the sum of
 * the actuator's module lengths), and its gas is polytropic (n: polytropic_index):
 *
 *   dp/dt = n / V (R T0 qm - p dV/dt)                  R T0 = 287.05 x 293.15 J/kg
 *
 * so that with n = 1 the gas's pV grows by R T0 times the mass let in, and with n = 1.4
 * (adiabatic) the chamber's internal energy by the enthalpy let in less the work p dV
 * done on the actuator. A regulator of this kind has no droop: at rest (no flow) p is
 * the command, so every steady state is the ideal supply's.
 *
 * Why a gain and not a time constant: a proportional regulator's datasheet gives its
 * flow (C, b) and the pressure error at which it opens fully (1/G); the time constant of
 * a fill is not the regulator's but the regulator's, the line's and the chamber's
 * together, and changes with the chamber's volume as the actuator extends. */
#ifndef ARM_SUPPLY_H
#define ARM_SUPPLY_H

#include "arm.h"

#define ARM_RHO0_KG_M3 1.185   /* ISO 8778's reference density (100 kPa, 20 C, 65% RH) */
#define ARM_R_AIR 287.05       /* J/(kg K) */
#define ARM_T0_K 293.15        /* K, the reference temperature, taken as the supply's */
#define ARM_VALVE_NULL_BAND 0.02 /* the opening over which the ports blend (above) */

/* how many states the supply adds to the integrator: np (valve), 0 (ideal) */
static inline int arm_supply_states(const ArmModel *m) { return m->par.supply == ARM_SUPPLY_VALVE ? m->np : 0; }

/* ISO 6358's mass flow (kg/s) through conductance C (m^3/(s Pa)) with critical ratio b
 * from p_up to p_dn (Pa absolute); 0 when p_dn >= p_up */
double arm_iso6358_flow(double C, double b, double p_up_pa, double p_dn_pa);

/* the regulator's valve opening u in [-1, 1] for a command and a chamber pressure, kPa */
double arm_regulator_opening(const ArmParams *par, double p_cmd_kpa, double p_kpa);

/* The mass flow into chamber i (kg/s; negative: out to the exhaust) at chamber pressure
 * p and command p_cmd (kPa) */
double arm_chamber_flow(const ArmParams *par, double p_cmd_kpa, double p_kpa);

/* Each actuator's chamber volume V (m^3) and its rate (m^3/s) at (q, qd) (qd may be
 * NULL: Vdot not written); V and Vdot hold np values */
void arm_chamber_volumes(const ArmModel *m, const double *q, const double *qd, double *V, double *Vdot);

/* m^3 per m of actuator length of pressure i's chamber */
double arm_chamber_per_length(const ArmModel *m, int i);
/* each chamber's length gradient dL_i/dq (np rows of nq: 1 on its modules' s, -r cos psi
 * on their bx, -r sin psi on their by): V_i = v L_i */
void arm_chamber_gradients(const ArmModel *m, double *G);

/* The chambers' pressure rates dp/dt (kPa/s, np values) at (q, qd), chamber pressures p
 * and commands p_cmd (kPa). No allocation. */
void arm_supply_rates(const ArmModel *m, const double *q, const double *qd, const double *p_kpa,
                      const double *p_cmd_kpa, double *pdot_kpa_s);

/* d(dp_i/dt)/dp_i (1/s), each chamber's rate against its own pressure, at the same point:
 * the diagonal the integrator's Newton matrix keeps of the chambers' block */
void arm_supply_diagonal(const ArmModel *m, const double *q, const double *qd, const double *p_kpa,
                         const double *p_cmd_kpa, double *dpdot_dp);

#endif
