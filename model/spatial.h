/* The spatial arms (`arm` = section | octarm): sections of modules in series, each
 * module a constant-curvature arc without torsion with q = (s, bx, by) (m, rad, rad),
 * a plate of inertia diag(I, I, 2I) at its tip, and A actuators on a circle of radius
 * r at angles psi_a: L_a = s - r (bx cos psi_a + by sin psi_a).
 *
 * Called through model.h's functions, which dispatch on the model's arm; q is
 * section-major, then module, then (s, bx, by); pressures p are per section, then per
 * actuator (kPa absolute). A planar section (A = 2) holds its by at 0: its rows are
 * identity rows of M, with no force. Nothing here allocates. */
#ifndef ARM_SPATIAL_H
#define ARM_SPATIAL_H

#include "model.h"

/* doubles of scratch the data needs for this many modules */
int arm_spatial_scratch(int modules);

int arm_spatial_accel(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                      const double *p, double *qdd);
void arm_spatial_mass_matrix(const ArmModel *m, ArmData *d, const double *q, double *M);
void arm_spatial_inverse_dynamics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                                  const double *qdd, const double *p, double *r);
void arm_spatial_static_residual(const ArmModel *m, ArmData *d, const double *q, const double *p,
                                 double *res);
double arm_spatial_kinetic_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd);
/* gravity and springs at pressures p, J */
double arm_spatial_potential_energy(const ArmModel *m, ArmData *d, const double *q, const double *p);
/* the pressure forces' work from the rest length, sum_a F_a (L_a - s0), J */
double arm_spatial_pressure_work(const ArmModel *m, const double *q, const double *p);
/* every module's tip (3 each, m) and tip frame (9 each, row major), base frame; either
 * may be NULL */
void arm_spatial_frames(const ArmModel *m, ArmData *d, const double *q, double *P, double *R);
/* a point (m) and frame of one module's arc at fraction f in [0, 1] of it, in the
 * module's base frame (q: that module's s, bx, by) */
void arm_spatial_module_point(const double *q, double f, double *p, double *R);

/* The paper's Fig. 3 parameters of each section, from the sum of its modules' bends:
 * theta = |sum b|, phi = atan2(sum by, sum bx), kappa = theta / s, s = sum s_i (exact when
 * the section bends in one plane); and the tip of its last module (m, base frame). */
typedef struct ArmSectionShape {
  double s;          /* m */
  double theta;      /* rad */
  double phi;        /* rad, direction of the bend from the section's base x axis */
  double kappa;      /* 1/m */
  double tip[3];     /* m */
} ArmSectionShape;
/* fills one per section; the arm's tip is the last section's. Pure: no scratch. */
void arm_section_shapes(const ArmModel *m, const double *q, ArmSectionShape *out);

#endif
