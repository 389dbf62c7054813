/* The free objects (chain.h): rigid spheres and capsules of uniform density moving in 6
 * DOF under gravity, the arm's contacts (chain.c's pass leaves its reactions in
 * d->obj_wrench) and the obstacles' (here), contact.h's law at every touching point.
 *
 * A state is ARM_OBJ_STATE values: the centre c (m), the orientation quaternion
 * (qw, qx, qy, qz) from body to base, the velocity v (m/s) and the angular velocity w
 * (rad/s), both in the base frame. Newton-Euler about the centre:
 *   c' = v,  q' = 1/2 (0, w) q,  m v' = m g + F,  I w' = tau - w x I w,  I = R I_body R^T
 * The quaternion is normalised where it is read, so that its drift (the integrator
 * keeps |q| to its tolerance) never scales the body. No object touches another. */
#include "objects.h"

#include <math.h>
#include <string.h>

#include "contact.h"

static void cross3(const double *a, const double *b, double *c) {
  const double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  c[0] = x, c[1] = y, c[2] = z;
}

/* the rotation (row major, body to base) of the quaternion at q, normalised */
static void rotation(const double *q, double *R) {
  const double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - w * z), R[2] = 2 * (x * z + w * y);
  R[3] = 2 * (x * y + w * z), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - w * x);
  R[6] = 2 * (x * z - w * y), R[7] = 2 * (y * z + w * x), R[8] = 1 - 2 * (x * x + y * y);
}

void arm_object_shape(const ArmModel *m, int i, const double *z, ArmObstacle *shape) {
  const ArmObject *o = &m->par.objects[i];
  memset(shape, 0, sizeof *shape);
  shape->radius = o->radius;
  if (o->type == ARM_OBJ_SPHERE) {
    shape->type = ARM_OBST_SPHERE;
    memcpy(shape->a, z, 3 * sizeof(double));
    return;
  }
  double R[9];
  rotation(z + 3, R);
  shape->type = ARM_OBST_CAPSULE;
  for (int c = 0; c < 3; c++) { /* the axis is the body's z: R's third column */
    shape->a[c] = z[c] - 0.5 * o->length * R[3 * c + 2];
    shape->b[c] = z[c] + 0.5 * o->length * R[3 * c + 2];
  }
}

/* The points of segment [a, b] and segment [p, r] nearest each other (the parameters s on
 * the first, t on the second): the clamped closed form (Ericson, Real-Time Collision
 * Detection 5.1.9); parallel segments give one of the nearest pairs. */
static void segments_nearest(const double *a, const double *b, const double *p, const double *r, double *s_out,
                             double *t_out) {
  double d1[3], d2[3], w[3];
  for (int c = 0; c < 3; c++) d1[c] = b[c] - a[c], d2[c] = r[c] - p[c], w[c] = a[c] - p[c];
  const double A = contact_dot(d1, d1), E = contact_dot(d2, d2), F = contact_dot(d2, w);
  double s = 0, t = 0;
  if (A <= 1e-300 && E <= 1e-300) {
    s = t = 0;
  } else if (A <= 1e-300) {
    t = fmin(1, fmax(0, F / E));
  } else {
    const double C = contact_dot(d1, w);
    if (E <= 1e-300) {
      s = fmin(1, fmax(0, -C / A));
    } else {
      const double B = contact_dot(d1, d2), den = A * E - B * B;
      s = den > 1e-14 * A * E ? fmin(1, fmax(0, (B * F - C * E) / den)) : 0;
      t = (B * s + F) / E;
      if (t < 0) t = 0, s = fmin(1, fmax(0, -C / A));
      else if (t > 1) t = 1, s = fmin(1, fmax(0, (B - C) / A));
    }
  }
  *s_out = s;
  *t_out = t;
}

/* The points of object i's core (its centre; a capsule's axis) that may touch obstacle
 * ob: a plane the axis's two ends (its deepest points), a sphere or capsule the axis's
 * point nearest their core. Their count (1 or 2) into pts. */
static int core_points(const ArmObject *o, const ArmObstacle *shape, const ArmObstacle *ob, double pts[2][3]) {
  if (o->type == ARM_OBJ_SPHERE) {
    memcpy(pts[0], shape->a, sizeof pts[0]);
    return 1;
  }
  if (ob->type == ARM_OBST_PLANE) {
    memcpy(pts[0], shape->a, sizeof pts[0]);
    memcpy(pts[1], shape->b, sizeof pts[1]);
    return 2;
  }
  double s = 0, t = 0;
  if (ob->type == ARM_OBST_SPHERE) s = contact_segment_t(shape->a, shape->b, ob->a);
  else segments_nearest(shape->a, shape->b, ob->a, ob->b, &s, &t);
  for (int c = 0; c < 3; c++) pts[0][c] = shape->a[c] + s * (shape->b[c] - shape->a[c]);
  return 1;
}

int arm_object_contacts(const ArmModel *m, ArmData *d, const double *z, int moving, ArmContact *out, int max,
                        double *energy, double *dissip) {
  const ArmParams *par = &m->par;
  int count = 0;
  for (int i = 0; i < m->nobj; i++) {
    const ArmObject *o = &par->objects[i];
    const double *zi = z + ARM_OBJ_STATE * i;
    ArmObstacle shape;
    arm_object_shape(m, i, zi, &shape);
    for (int b = 0; b < d->nobstacles; b++) {
      const ArmObstacle *ob = &d->obstacles[b];
      double pts[2][3];
      const int np = core_points(o, &shape, ob, pts);
      for (int k = 0; k < np; k++) {
        double n[3];
        const double depth = o->radius - contact_obstacle_distance(ob, pts[k], n, NULL);
        if (!(depth > 0)) continue;
        double pc[3], r[3], v[3], t1[3], F[3], ft[3];
        for (int c = 0; c < 3; c++) pc[c] = pts[k][c] - n[c] * (o->radius - 0.5 * depth), r[c] = pc[c] - zi[c];
        cross3(zi + 10, r, t1);
        for (int c = 0; c < 3; c++) v[c] = zi[7 + c] + t1[c];
        const double fn = contact_law(par, depth, n, moving ? v : NULL, F, ft, dissip);
        if (energy) *energy += 0.5 * par->contact_stiffness * depth * depth;
        double *w = d->obj_wrench + 6 * i;
        cross3(r, F, t1);
        for (int c = 0; c < 3; c++) w[c] += F[c], w[3 + c] += t1[c];
        if (out && count < max) {
          ArmContact *e = &out[count];
          memset(e, 0, sizeof *e);
          e->module = -1, e->obstacle = b, e->object = i, e->depth = depth, e->fn = fn;
          memcpy(e->x, pc, sizeof e->x);
          if (moving) memcpy(e->v, v, sizeof e->v);
          memcpy(e->normal, n, sizeof e->normal);
          memcpy(e->ft, ft, sizeof e->ft);
          memcpy(e->force, F, sizeof e->force);
        }
        count++;
      }
    }
  }
  return count;
}

void arm_object_rates(const ArmModel *m, ArmData *d, const double *z, double *zdot) {
  arm_object_contacts(m, d, z, 1, NULL, 0, NULL, d->contact_power);
  for (int i = 0; i < m->nobj; i++) {
    const double *zi = z + ARM_OBJ_STATE * i, *q = zi + 3, *v = zi + 7, *w = zi + 10;
    const double *W = d->obj_wrench + 6 * i, *Ib = m->obj_inertia[i], mass = m->par.objects[i].mass;
    double *o = zdot + ARM_OBJ_STATE * i;
    memcpy(o, v, 3 * sizeof(double));
    /* q' = 1/2 (0, w) q */
    o[3] = 0.5 * (-w[0] * q[1] - w[1] * q[2] - w[2] * q[3]);
    o[4] = 0.5 * (w[0] * q[0] + w[1] * q[3] - w[2] * q[2]);
    o[5] = 0.5 * (-w[0] * q[3] + w[1] * q[0] + w[2] * q[1]);
    o[6] = 0.5 * (w[0] * q[2] - w[1] * q[1] + w[2] * q[0]);
    for (int c = 0; c < 3; c++) o[7 + c] = m->gravity[c] + W[c] / mass;
    /* w' = I^-1 (tau - w x I w) with I = R diag(Ib) R^T: in the body frame */
    double R[9], wb[3], tb[3], Iw[3], g[3];
    rotation(q, R);
    for (int a = 0; a < 3; a++) {
      wb[a] = R[a] * w[0] + R[3 + a] * w[1] + R[6 + a] * w[2];
      tb[a] = R[a] * W[3] + R[3 + a] * W[4] + R[6 + a] * W[5];
    }
    for (int a = 0; a < 3; a++) Iw[a] = Ib[a] * wb[a];
    cross3(wb, Iw, g);
    double ab[3];
    for (int a = 0; a < 3; a++) ab[a] = (tb[a] - g[a]) / Ib[a];
    for (int a = 0; a < 3; a++) o[10 + a] = R[3 * a] * ab[0] + R[3 * a + 1] * ab[1] + R[3 * a + 2] * ab[2];
  }
}

double arm_object_energy(const ArmModel *m, const double *z) {
  double E = 0;
  for (int i = 0; i < m->nobj; i++) {
    const double *zi = z + ARM_OBJ_STATE * i, *v = zi + 7, *w = zi + 10, *Ib = m->obj_inertia[i];
    const double mass = m->par.objects[i].mass;
    double R[9];
    rotation(zi + 3, R);
    E += 0.5 * mass * contact_dot(v, v) - mass * contact_dot(m->gravity, zi);
    for (int a = 0; a < 3; a++) {
      const double wa = R[a] * w[0] + R[3 + a] * w[1] + R[6 + a] * w[2];
      E += 0.5 * Ib[a] * wa * wa;
    }
  }
  return E;
}
