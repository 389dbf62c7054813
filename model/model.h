/* armsim model: N lumped modules in series, Lagrangian dynamics.
 *
 * A constant ArmModel (parameters and everything derived from them) and a mutable
 * ArmData (state, pressures, integrator memory, scratch), as in MuJoCo's mjModel/mjData:
 * one model can drive many data side by side (one per server session, one per thread).
 *
 * Coordinates q = [s_1..s_N, theta_1..theta_N] (m, rad); qd = dq/dt. Positions are in
 * the plane (x lateral, z along the unbent arm, gravity along +z: the arm hangs from its
 * base at the origin). alpha_i = theta_1 + ... + theta_i is the direction of rod i.
 *
 * Equations of motion: M(q) qdd = Q(q, p) - h(q, qd) - dV/dq - dD/dqd, with M the mass
 * matrix, Q the actuator forces, h the velocity-product terms, V gravity plus springs and
 * D Rayleigh's dissipation. Nothing here allocates after arm_data_create. */
#ifndef ARM_MODEL_H
#define ARM_MODEL_H

#include "params.h"

/* one spatial section, derived (spatial.h) */
typedef struct ArmSectionModel {
  int n, first;               /* its modules, and the first one's index in the arm */
  int actuators;              /* A */
  int planar;                 /* A = 2: by held at 0 */
  int p0;                     /* its first pressure's index in the pressure vector */
  double radius;              /* m, r */
  double s0;                  /* m, module rest length */
  double area;                /* m^2, pi D^2 / 4 */
  double cos_psi[ARM_MAX_ACTUATORS], sin_psi[ARM_MAX_ACTUATORS];
} ArmSectionModel;

typedef struct ArmModel {
  ArmParams par;              /* resolved copy */
  ArmKind arm;                /* planar: q = (s_1..s_N, theta_1..theta_N); else spatial.h */
  int n;                      /* modules N (all sections' for a spatial arm) */
  int nq;                     /* coordinates, 2N (planar) or 3N (spatial) */
  int np;                     /* pressures: 2, or the sections' actuators */
  int nsec;                   /* spatial sections (0 for planar) */
  ArmSectionModel sec[ARM_MAX_SECTIONS];
  unsigned char section_of[ARM_MAX_MODULES]; /* spatial: the section of module k */
  double s0;                  /* m, module rest length rest_length/N */
  double lever;               /* m, l/2 */
  double area;                /* m^2, pi D^2 / 4 */
  double mass[ARM_MAX_MODULES];     /* kg */
  double inertia[ARM_MAX_MODULES];  /* kg m^2 */
  double damp[ARM_MAX_MODULES];     /* N s/m per actuator spring */
  double bend_damp[ARM_MAX_MODULES]; /* N m s/rad on module k's bend rate */
  double mass_suffix[ARM_MAX_MODULES + 1];    /* kg, sum of masses j >= i */
  double inertia_suffix[ARM_MAX_MODULES + 1]; /* kg m^2, sum of inertias j >= i */
} ArmModel;

/* Kinematics of one state, filled by arm_kinematics (per module k, 0-based). */
typedef struct ArmKin {
  double *pos;    /* m, mass point P_k (2N: x, z) */
  double *v;      /* dP/ds_k contribution of segment k (2N) */
  double *w;      /* dP/dtheta_k contribution of segment k (2N) */
  double *u;      /* dP/dtheta_j contribution of segment k for j < k (2N) */
  double *pre;    /* prefix sums S_k = u_0 + ... + u_k (2N) */
  double *bias;   /* m/s^2, velocity-product acceleration of P_k (2N) */
  double *vel;    /* m/s, velocity of P_k (2N) */
  double *axis;   /* direction of module k's base, d(alpha_{k-1}) (2N) */
  double *seg_bias; /* m/s^2, velocity-product acceleration of segment k alone (2N) */
} ArmKin;

typedef struct ArmData {
  const ArmModel *m;
  double t;                   /* s */
  double *q, *qd;             /* nq each */
  double p[ARM_MAX_PRESSURES]; /* kPa absolute, the pressures in force now (np; p1, p2
                               * for the planar arm) */
  int pressures_changed;      /* the integrator must restart at t */
  /* solver health */
  long steps;                 /* integrator steps taken since the last (re)start */
  int failed;                 /* the last integration failed; reset to clear */
  char error[ARM_ERR_SZ];     /* the last solver error, "" if none */
  void *solver;               /* integrator memory (sundials.c), NULL until first use */
  void (*release)(struct ArmData *d); /* frees `solver`; set by whoever allocates it */
  double rtol, atol;          /* integrator tolerances */
  /* scratch, allocated once */
  ArmKin kin;
  double *mass_matrix;        /* nq x nq, row major */
  double *force;              /* nq */
  double *work;               /* 8 N + 8 */
  double *spatial;            /* spatial arms' per-module scratch (spatial.h), else NULL */
  void *block;                /* the one allocation behind all arrays above */
} ArmData;

/* The constant model from parameters as they are: resolved here (arm_params_resolve),
 * with the bending dampers as p gives them (0 where not given). arm_model_create
 * (damping.h) is the usual entry point: it derives their default first. NULL with err
 * filled on bad parameters. Free with arm_model_free. */
ArmModel *arm_model_build(const ArmParams *p, ArmError *err);
void arm_model_free(ArmModel *m);

/* Data for one run: straight at rest length, at rest, both pressures p_atm. Freeing or
 * resetting it calls its release hook, so that the integrator above this file frees its
 * memory without model.c knowing it. */
ArmData *arm_data_create(const ArmModel *m);
void arm_data_free(ArmData *d);
void arm_data_reset(ArmData *d);   /* back to the straight rest state at t = 0 */
/* the straight arm at its rest lengths, q (nq) */
void arm_rest_state(const ArmModel *m, double *q);

/* Set the pressures (kPa absolute); they act from the data's current time on. Returns
 * -1 with a message naming the field and the range if outside [p_min, p_max], and
 * changes nothing then. The vector form takes the model's np values (names: p_J_A). */
int arm_data_set_pressures(ArmData *d, double p1_kpa, double p2_kpa, ArmError *err);
int arm_data_set_pressure_vector(ArmData *d, const double *p_kpa, int np, ArmError *err);
/* the name of pressure i: "p1", "p2" (planar) or "p_J_A" (1-based section, actuator) */
void arm_pressure_name(const ArmModel *m, int i, char *out, size_t out_sz);
/* The model's np pressures (kPa) against the working range: arm_params_check_pressures
 * with each named as above after `prefix` ("--pressures "), the name made only for the
 * one refused. */
int arm_check_pressure_vector(const ArmModel *m, const double *p, const char *prefix, ArmError *err);

/* --- physics, pure functions of (model, state, pressures); scratch lives in d --- */

/* Actuator force, N, for an absolute pressure in kPa. */
double arm_force(const ArmModel *m, double p_kpa);
/* Actuator stiffness k_act(p), N/m; each module spring is N times it. */
double arm_actuator_stiffness(const ArmModel *m, double p_kpa);

/* Positions, Jacobian pieces, velocities and velocity-product accelerations. */
void arm_kinematics(const ArmModel *m, const double *q, const double *qd, ArmKin *k);
/* Mass matrix M(q), nq x nq row major (after arm_kinematics). */
void arm_mass_matrix(const ArmModel *m, const ArmKin *k, double *M);
/* The pressures p_kpa below are the model's np values, kPa absolute (planar: p1, p2). */

/* Planar: generalized force Q - h - dV/dq - dD/dqd at (q, qd, p), into f (nq). */
void arm_generalized_force(const ArmModel *m, const ArmKin *k, const double *q,
                           const double *qd, const double *p_kpa, double *f, double *work);
/* Planar: actuator generalized forces Q(q, p) alone (nq), after arm_kinematics; work: 2N. */
void arm_actuation_force(const ArmModel *m, const ArmKin *k, const double *p_kpa, double *Q,
                         double *work);

/* Any arm from here on. dV/dq (nq): gravity and springs at the given pressures. */
void arm_potential_gradient(const ArmModel *m, ArmData *d, const double *q, const double *p_kpa,
                            double *dV);
/* The mass matrix M(q), nq x nq row major. */
void arm_mass(const ArmModel *m, ArmData *d, const double *q, double *M);
/* Accelerations qdd (nq) at (q, qd): M qdd = f by Cholesky. Returns 0, or -1 if M is
 * not positive definite. */
int arm_accel(const ArmModel *m, ArmData *d, const double *q, const double *qd,
              const double *p_kpa, double *qdd);
/* Inverse dynamics r = M(q) qdd - f(q, qd) (nq) in O(N): zero on a trajectory. */
void arm_inverse_dynamics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                          const double *qdd, const double *p_kpa, double *r);
/* Static residual Q(q, p) - dV/dq at rest (N for s rows, N m for bend rows). */
void arm_static_residual(const ArmModel *m, ArmData *d, const double *q, const double *p_kpa,
                         double *res);

/* Kinetic energy T and potential V (gravity + springs at the current pressures), J. */
double arm_kinetic_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd);
double arm_potential_energy(const ArmModel *m, ArmData *d, const double *q, const double *p_kpa);

/* Summary of a state: total arc length s (m), total bend (rad), tip position (m). */
typedef struct ArmShape {
  double s;         /* m, sum of s_i */
  double theta;     /* rad, sum of theta_i */
  double tip[2];    /* m, (x, z) of the last module's tip */
} ArmShape;
ArmShape arm_shape(const ArmModel *m, const double *q);

/* Tip position of module k (0-based) and points along its centerline for drawing:
 * fills npts points (x, z) from its base to its tip, offset sideways by `offset` m
 * toward +x of the unbent arm (0 = centerline, -l/2 = actuator 1, +l/2 = actuator 2). Follows the model's kinematics. */
int arm_module_polyline(const ArmModel *m, const double *q, int k, double offset,
                        int npts, double *xz);

#endif
