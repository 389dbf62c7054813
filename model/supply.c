/* The valve supply's laws (supply.h). */
#include "supply.h"

#include <math.h>
#include <string.h>

double arm_iso6358_flow(double C, double b, double p_up, double p_dn) {
  if (!(p_dn < p_up) || !(p_up > 0)) return 0;
  const double r = p_dn / p_up;
  double psi = 1; /* choked: the flow no longer grows as the downstream pressure falls */
  if (r > b) {
    const double x = (r - b) / (1 - b);
    psi = sqrt(fmax(0, 1 - x * x));
  }
  return C * ARM_RHO0_KG_M3 * p_up * psi;
}

double arm_regulator_opening(const ArmParams *par, double p_cmd, double p) {
  const double u = par->regulator_gain * (p_cmd - p);
  return u > 1 ? 1 : u < -1 ? -1 : u;
}

double arm_chamber_flow(const ArmParams *par, double p_cmd, double p) {
  const double u = arm_regulator_opening(par, p_cmd, p);
  const double C = par->valve_conductance, b = par->valve_critical_ratio;
  const double in = arm_iso6358_flow(C, b, 1e3 * par->supply_pressure, 1e3 * p);
  const double out = arm_iso6358_flow(C, b, 1e3 * p, 1e3 * par->p_atm);
  const double w = 0.5 * (1 + tanh(u / ARM_VALVE_NULL_BAND)); /* the supply port's share */
  return u * (w * in + (1 - w) * out);
}

/* m^3 per m of actuator length of section S's chambers */
static double chamber_per_length(const ArmModel *m, const ArmSectionModel *S) {
  return m->par.chamber_volume_per_length > 0 ? m->par.chamber_volume_per_length : S->area;
}

double arm_chamber_per_length(const ArmModel *m, int i) {
  for (int j = 0; j < m->nsec; j++)
    if (i < m->sec[j].p0 + m->sec[j].actuators) return chamber_per_length(m, &m->sec[j]);
  return 0;
}

void arm_chamber_gradients(const ArmModel *m, double *G) {
  memset(G, 0, sizeof(double) * (size_t)m->np * (size_t)m->nq);
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    for (int a = 0; a < S->actuators; a++) {
      double *g = G + (size_t)(S->p0 + a) * (size_t)m->nq;
      for (int i = 0; i < S->n; i++) {
        const int k = S->first + i, o = m->qadr[k];
        g[o] = 1;
        g[o + 1] = -S->radius * S->cos_psi[a];
        if (m->nv[k] > 2) g[o + 2] = -S->radius * S->sin_psi[a];
      }
    }
  }
}

void arm_chamber_volumes(const ArmModel *m, const double *q, const double *qd, double *V, double *Vdot) {
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    const double v = chamber_per_length(m, S);
    for (int a = 0; a < S->actuators; a++) {
      /* L_a = sum over the modules of s - r (bx cos psi_a + by sin psi_a): linear in q */
      double L = 0, Ld = 0;
      for (int i = 0; i < S->n; i++) {
        const int k = S->first + i, o = m->qadr[k];
        const double cb = S->radius * S->cos_psi[a], sb = S->radius * S->sin_psi[a];
        L += q[o] - cb * q[o + 1] - (m->nv[k] > 2 ? sb * q[o + 2] : 0);
        if (qd) Ld += qd[o] - cb * qd[o + 1] - (m->nv[k] > 2 ? sb * qd[o + 2] : 0);
      }
      V[S->p0 + a] = v * L;
      if (qd) Vdot[S->p0 + a] = v * Ld;
    }
  }
}

static double rate(const ArmParams *par, double V, double Vdot, double p_cmd, double p) {
  const double RT = ARM_R_AIR * ARM_T0_K;
  const double dp_pa = par->polytropic_index / V * (RT * arm_chamber_flow(par, p_cmd, p) - 1e3 * p * Vdot);
  return 1e-3 * dp_pa;
}

void arm_supply_rates(const ArmModel *m, const double *q, const double *qd, const double *p,
                      const double *p_cmd, double *pdot) {
  double V[ARM_MAX_PRESSURES], Vdot[ARM_MAX_PRESSURES];
  arm_chamber_volumes(m, q, qd, V, Vdot);
  for (int i = 0; i < m->np; i++) pdot[i] = rate(&m->par, V[i], Vdot[i], p_cmd[i], p[i]);
}

void arm_supply_diagonal(const ArmModel *m, const double *q, const double *qd, const double *p,
                         const double *p_cmd, double *J) {
  double V[ARM_MAX_PRESSURES], Vdot[ARM_MAX_PRESSURES];
  arm_chamber_volumes(m, q, qd, V, Vdot);
  for (int i = 0; i < m->np; i++) { /* central differences: the flow has kinks at u = 0, +/-1 */
    const double h = 1e-4 * fmax(1, fabs(p[i]));
    J[i] = (rate(&m->par, V[i], Vdot[i], p_cmd[i], p[i] + h) - rate(&m->par, V[i], Vdot[i], p_cmd[i], p[i] - h)) /
           (2 * h);
  }
}
