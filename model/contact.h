/* The contact law and the shapes' geometry, one definition for the arm's points
 * (chain.c) and the free objects (objects.c).
 *
 * A touching point at depth > 0 with unit normal n (toward the body the force acts on)
 * and relative velocity v (that body's point less the other's) takes
 *   fn = max(0, k depth + c s (-v.n)),  s = depth / (depth + CONTACT_FADE)
 *   ft = -mu fn v_t / sqrt(|v_t|^2 + v_f^2),  v_t = v - (v.n) n
 * a penalty spring with a damper that fades in (the force continuous as a point
 * touches) and Coulomb friction regularised over v_f: smooth, so that the implicit
 * integrator keeps its large steps, at the price of a creep of about v_f |F_t| /
 * (mu fn) where Coulomb's law would stick. */
#ifndef ARM_CONTACT_H
#define ARM_CONTACT_H

#include <math.h>
#include <string.h>

#include "params.h"

/* the penalty damper fades in over this much penetration, m */
#define CONTACT_FADE 1e-4

static inline double contact_dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* the point of segment [a, b] nearest to x, as its parameter in [0, 1] */
static inline double contact_segment_t(const double *a, const double *b, const double *x) {
  double ab[3], ax[3];
  for (int i = 0; i < 3; i++) ab[i] = b[i] - a[i], ax[i] = x[i] - a[i];
  const double L2 = contact_dot(ab, ab);
  return L2 > 0 ? fmin(1, fmax(0, contact_dot(ax, ab) / L2)) : 0;
}

/* The distance from point x to obstacle o's surface and the unit normal there (from the
 * obstacle toward x); c (may be NULL) the nearest point of its core (a plane's foot, a
 * sphere's centre, a capsule's axis) */
static inline double contact_obstacle_distance(const ArmObstacle *o, const double *x, double *n, double *core) {
  double c[3];
  if (o->type == ARM_OBST_PLANE) {
    const double d = (x[0] - o->a[0]) * o->b[0] + (x[1] - o->a[1]) * o->b[1] + (x[2] - o->a[2]) * o->b[2];
    memcpy(n, o->b, 3 * sizeof *n);
    if (core)
      for (int i = 0; i < 3; i++) core[i] = x[i] - d * n[i];
    return d;
  }
  if (o->type == ARM_OBST_SPHERE) {
    memcpy(c, o->a, sizeof c);
  } else {
    const double t = contact_segment_t(o->a, o->b, x);
    for (int i = 0; i < 3; i++) c[i] = o->a[i] + t * (o->b[i] - o->a[i]);
  }
  if (core) memcpy(core, c, sizeof c);
  double r[3];
  for (int i = 0; i < 3; i++) r[i] = x[i] - c[i];
  const double len = sqrt(contact_dot(r, r));
  if (len > 0)
    for (int i = 0; i < 3; i++) n[i] = r[i] / len;
  else
    n[0] = n[1] = 0, n[2] = 1; /* on the core itself: any direction, up */
  return len - o->radius;
}

/* The law above at one point: the force F (3) on the body, its friction ft (3), and
 * fn returned; v NULL: at rest (the spring alone). *dissip (may be NULL) += the power
 * the damper and the friction take from the motion, W (>= 0). */
static inline double contact_law(const ArmParams *par, double depth, const double *n, const double *v, double *F,
                                 double *ft, double *dissip) {
  double fn = par->contact_stiffness * depth;
  ft[0] = ft[1] = ft[2] = 0;
  if (v) {
    const double vn = contact_dot(v, n); /* separating speed; the depth grows at -vn */
    fn += par->contact_damping * (-vn) * depth / (depth + CONTACT_FADE);
    if (fn < 0) fn = 0;
    double vt[3];
    for (int c = 0; c < 3; c++) vt[c] = v[c] - vn * n[c];
    const double g = par->friction * fn / sqrt(contact_dot(vt, vt) + par->friction_velocity * par->friction_velocity);
    for (int c = 0; c < 3; c++) ft[c] = -g * vt[c] + 0.0; /* + 0: no -0 in the tables */
    if (dissip) /* the forces beyond the spring, against the motion */
      *dissip -= (fn - par->contact_stiffness * depth) * vn + contact_dot(ft, vt);
  }
  for (int c = 0; c < 3; c++) F[c] = fn * n[c] + ft[c];
  return fn;
}

#endif
