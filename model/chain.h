/* The algorithms over the chain of modules, each once, for every arm (Pinocchio's
 * shape: one model, one data, an algorithm per quantity):
 *
 *   kinematics   frames, velocities, accelerations and the coordinates' twists, O(N)
 *   forces       the generalized force f(q, qd, qdd, p) and its parts, by RNEA, O(N)
 *   accel        forward dynamics qdd = M^-1 f, Featherstone's articulated bodies, O(N)
 *   mass         M(q) by composite inertias, O(N^2) (Newton systems, modes)
 *   energies     kinetic, potential, the pressure forces' work
 *
 * A module's body is its tip plate: its lumped mass m at the tip P and the inertia
 * diag(I, I, 2I) in the tip frame, plus an armature on each bend rate (the paper's
 * rotation, model.h). Its generalized forces of its own are the actuators' springs
 * (N k_act(p_a) on L_a - s0), their dampers (c on dL_a/dt) and the bending dampers
 * (c_b on the bend rates), with L_a = s - r (bx cos psi_a + by sin psi_a), and, under
 * actuation work, the pressure forces' work F_a dL_a; under actuation paper the pressure
 * forces act instead as loads on the bodies: sum F_a along the module's base axis at
 * its tip and the torque sum_a r F_a (sin psi_a, -cos psi_a, 0) (base frame), eqs. 7-12.
 *
 * Spatial vectors are (angular; linear) in the base frame at its origin, so no
 * transforms pass between bodies; an arm whose sections are all two-actuator ones moves
 * in its x-z plane, and the articulated-body pass then works on planar vectors
 * (rotation about y, translation in x and z), three components instead of six.
 *
 * Pressures p are the model's np values, kPa absolute. Everything runs in the data's
 * scratch: nothing allocates. */
#ifndef ARM_CHAIN_H
#define ARM_CHAIN_H

#include <stddef.h>

#include "arm.h"
#include "objects.h"

/* per-module scratch of the recursions, in the base frame */
typedef struct ArmBody {
  double P[3], R[9];         /* m, the tip; its frame, row major */
  double w[3], v[3];         /* rad/s, m/s: angular velocity, the tip's velocity */
  double al[3], a[3];        /* rad/s^2, m/s^2: their rates (at the given qdd, or 0) */
  double S[3][6];            /* the twist of each coordinate at the origin (omega; v_O) */
  double zb[3];              /* the module's base axis (its parent's z) */
  double fext[6];            /* N m, N: the loads on the body, moment about the origin and
                              * force (the pressure forces under actuation paper) */
  double c[6];               /* the articulated pass's: the body's bias acceleration
                              * relative to its parent's */
  double DU[3][6], Du[3];    /* and D^-1 U^T, D^-1 u */
  double tau[3];             /* the bodies' generalized forces (RNEA) */
  double tau_c[3];           /* the contacts' generalized force on the module's own
                              * coordinates (the part of their points' motion that is
                              * the module's bend and stretch) */
} ArmBody;


/* bytes of scratch the data needs for the model */
size_t arm_chain_scratch(const ArmModel *m);

/* Frames, velocities (qd may be NULL: at rest), accelerations at qdd (NULL: the
 * velocity-product part only) and twists, the base accelerating at a_base (m/s^2;
 * minus gravity puts gravity into the inertial forces) */
void arm_kinematics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                    const double *qdd, const double *a_base);

/* The parts of the generalized force, to combine */
enum {
  ARM_F_PRESSURE = 1,        /* Q(q, p): the pressure forces */
  ARM_F_SPRINGS = 2,         /* -dV_springs/dq at the pressures' stiffness */
  ARM_F_DAMPERS = 4,         /* -dD/dqd: struts and bending dampers */
  ARM_F_BODIES = 8,          /* G - M qdd - h: gravity and the bodies' inertia */
  ARM_F_LOADS = 16,          /* J^T (F, tau): the data's loads (ArmData.loads) */
  ARM_F_CONTACT = 32,        /* the obstacles' penalty forces (with qd: their dampers and
                              * friction; without, the springs alone) */
  ARM_F_ALL = 63
};
/* f (nq) = the chosen parts at (q, qd, qdd, p); qd and qdd may be NULL (0) */
void arm_forces(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                const double *qdd, const double *p_kpa, int parts, double *f);

/* Forward dynamics: qdd (nq) with M qdd = f(q, qd, 0, p). 0, or -1 if an articulated
 * inertia is not positive definite. */
int arm_accel(const ArmModel *m, ArmData *d, const double *q, const double *qd,
              const double *p_kpa, double *qdd);
/* Inverse dynamics r = M(q) qdd - f(q, qd, 0, p) (nq): zero on a trajectory. */
void arm_inverse_dynamics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                          const double *qdd, const double *p_kpa, double *r);
/* Static residual Q(q, p) + J^T (F, tau) - dV/dq at rest, the data's loads and the
 * contacts' springs included (N for length rows, N m for bend rows). */
void arm_static_residual(const ArmModel *m, ArmData *d, const double *q, const double *p_kpa,
                         double *res);
/* dV/dq (nq): gravity and the springs, at the pressures' stiffness; the pressure forces
 * are arm_forces(..., ARM_F_PRESSURE, ...) */
void arm_potential_gradient(const ArmModel *m, ArmData *d, const double *q, const double *p_kpa,
                            double *dV);
/* The wrench the base applies to the arm at (q, qd, qdd) (RNEA's root: moment about the
 * origin N m, then force N, base frame): at rest, minus gravity on every body and the
 * loads' and contacts' forces */
void arm_base_wrench(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *qdd,
                     const double *p_kpa, double *out);
/* The mass matrix M(q), nq x nq row major. */
void arm_mass(const ArmModel *m, ArmData *d, const double *q, double *M);

/* Kinetic energy T, potential V (gravity + springs at the pressures' stiffness) and the
 * pressure forces' work from the rest lengths sum_a F_a (L_a - s0) (actuation work), J */
double arm_kinetic_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd);
double arm_potential_energy(const ArmModel *m, ArmData *d, const double *q, const double *p_kpa);
double arm_pressure_work(const ArmModel *m, const double *q, const double *p_kpa);

/* --- the Newton matrix of an implicit step, in O(N) ---
 * An implicit step's matrix M + gamma R_v + gamma^2 R_q is dense, but its stiff part is
 * each module's own springs and dampers, block diagonal; the rest (gravity, the
 * bodies' velocity terms, follower loads) moves slowly. M + B with B block diagonal is
 * what the articulated pass inverts (as it does the armature), so it factors in O(N)
 * and solves in O(N). */

/* Each module's springs and dampers: K = -df/dq and C = -df/dqd of their forces at the
 * pressures p (kPa), constant in q (L_a is linear in q); module k's nv x nv blocks at
 * K + 9k, C + 9k (3 x 3 row major, nv x nv used) */
void arm_module_stiffness(const ArmModel *m, const double *p_kpa, double *K, double *C);

/* bytes of a factor of M(q) + B */
size_t arm_mass_factor_size(const ArmModel *m);
/* M(q) + B into F (arm_mass_factor_size bytes), B block diagonal as above (9 per
 * module); 0, or -1 if not positive definite. Uses the data's scratch. */
int arm_mass_factor(const ArmModel *m, ArmData *d, const double *q, const double *B, void *F);
/* x (nq) := (M + B)^-1 x */
void arm_mass_solve(const ArmModel *m, const void *F, double *x);

/* every module's tip (3 each, m) and tip frame (9 each, row major), base frame; either
 * may be NULL */
void arm_frames(const ArmModel *m, ArmData *d, const double *q, double *P, double *R);

/* The contacts at (q, qd) (qd NULL: at rest: the springs alone, no damper, no
 * friction): their count, the first max of them into out (out may be NULL) */
int arm_contacts(const ArmModel *m, ArmData *d, const double *q, const double *qd, ArmContact *out, int max);
/* The contacts' count, and the magnitude of their total force on each section (N) into
 * force (nsec values), every point counted; the first max points into out (may be NULL) */
int arm_contact_totals(const ArmModel *m, ArmData *d, const double *q, const double *qd, double *force,
                       ArmContact *out, int max);
/* The contacts' spring energy sum 1/2 k depth^2, J */
double arm_contact_energy(const ArmModel *m, ArmData *d, const double *q);
/* The energy T + V - W_p - W + the contacts' springs + the objects' (kinetic and
 * gravity's), J, at (q, qd, p) with the data's loads and objects: W the work of the
 * world-frame forces from the straight rest state (torques and follower loads have no
 * potential: their work is in neither) */
double arm_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *p_kpa);
/* the same from scratch: the arm at (q, qd), its contact pass, then the rates */
void arm_objects_derivative(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *z,
                            double *zdot);


#endif
