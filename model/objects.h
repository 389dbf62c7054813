/* The free objects (objects.c): rigid spheres and capsules moving in 6 DOF under
 * gravity, the arm's contacts and the obstacles'. A state is ARM_OBJ_STATE values each
 * (arm.h). The contact pass (chain.c) reads their state from d->obj_state (d->obj, or
 * the integrator's) and leaves the arm's reactions on them in d->obj_wrench; this file
 * adds the obstacles' and makes the rates. Below chain.c, which calls it. */
#ifndef ARM_OBJECTS_H
#define ARM_OBJECTS_H

#include "arm.h"

/* One touching point: of the arm's surface on an obstacle or an object, or of an object
 * on an obstacle (chain.h's reports list them) */
typedef struct ArmContact {
  int module;                /* 0-based; -1: an object on an obstacle */
  int obstacle, object;      /* 0-based, what it touches; -1: none (the arm on an object) */
  double x[3];               /* m, the centreline point (fraction f of its module); an
                              * object's: the point between the surfaces */
  double v[3];               /* m/s, its velocity relative to what it touches (0 at rest) */
  double f;                  /* that fraction, in (0, 1] */
  double normal[3];          /* unit, from the obstacle (object) toward the arm (object) */
  double depth;              /* m, > 0: how far the tube of contact_radius is inside */
  double fn;                 /* N, the normal force (>= 0) */
  double ft[3];              /* N, friction */
  double force[3];           /* N, all of it on the arm (on the object touching an
                              * obstacle): fn normal + ft */
} ArmContact;


/* object i at state z (its ARM_OBJ_STATE values) as an obstacle of its shape */
void arm_object_shape(const ArmModel *m, int i, const double *z, ArmObstacle *shape);
/* The objects' rates zdot (ARM_OBJ_STATE each) at their state z, after a contact pass at
 * that z left the arm's reactions in d->obj_wrench: the obstacles' contacts added, then
 * Newton-Euler with gravity. */
void arm_object_rates(const ArmModel *m, ArmData *d, const double *z, double *zdot);
/* The objects' contacts with the obstacles at state z (moving: with their dampers and
 * friction), the first max into out (may be NULL); adds their forces to d->obj_wrench,
 * and to *energy (1/2 k depth^2) and *dissip (W) when given; their count */
int arm_object_contacts(const ArmModel *m, ArmData *d, const double *z, int moving, ArmContact *out, int max,
                        double *energy, double *dissip);
/* the objects' kinetic energy and gravity's potential (0 at the base's height), J */
double arm_object_energy(const ArmModel *m, const double *z);

#endif
