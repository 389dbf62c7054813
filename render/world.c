/* The arm's world in the scene: obstacles, free objects and contact forces as
 * primitives. Plain C, no GL; what is drawn and why: scene.h (arm_scene_add_world). */
#include "world.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model/model.h"

void arm_scene_world_from_data(ArmSceneWorld *w, const ArmModel *m, ArmData *d, const double *q,
                               const double *qd) {
  w->nobstacles = d->nobstacles;
  memcpy(w->obstacles, d->obstacles, sizeof *w->obstacles * (size_t)d->nobstacles);
  double pose[7 * ARM_MAX_OBJECTS];
  w->nobjects = arm_object_poses(d, pose);
  for (int i = 0; i < w->nobjects; i++) { /* the document's shape at the pose now */
    w->objects[i] = m->par.objects[i];
    memcpy(w->objects[i].position, pose + 7 * i, sizeof w->objects[i].position);
    memcpy(w->objects[i].orientation, pose + 7 * i + 3, sizeof w->objects[i].orientation);
  }
  w->contact_count = arm_contacts(m, d, q, qd, w->contacts, ARM_SCENE_MAX_CONTACTS);
  w->ncontacts = w->contact_count < ARM_SCENE_MAX_CONTACTS ? w->contact_count : ARM_SCENE_MAX_CONTACTS;
}

/* sand for what is fixed, blue for what moves freely, magenta for forces: none of them
 * on viridis, nor the tip's red or the gravity arrow's orange */
static const ArmColor OBSTACLE = {0.74f, 0.58f, 0.38f, 1}, OBSTACLE_FILL = {0.74f, 0.58f, 0.38f, 0.4f},
                      OBSTACLE_LINE = {0.50f, 0.37f, 0.22f, 1}, OBJECT = {0.22f, 0.50f, 0.88f, 1},
                      OBJECT_FILL = {0.22f, 0.50f, 0.88f, 0.45f}, OBJECT_LINE = {0.12f, 0.32f, 0.62f, 1},
                      CONTACT = {0.86f, 0.08f, 0.50f, 1};

/* sizes in units of the arm's reach L (m), so that every arm's world reads alike */
#define PATCH_HALF 0.55   /* a plane's patch: half its side (from just above the clamp
                           * to just past the arm's full extension) */
#define BAND_WIDTH 0.05   /* a plane's band in the planar view, on its solid side */
#define LINE_RADIUS 0.0025
#define NEAR_REACH 1.1    /* obstacles the fit frames: within this of the clamp */
#define ARROW_MAX 0.15    /* the largest contact arrow's length at most */
#define ARROW_RADIUS 0.0027

typedef struct World {
  ArmScene *s;
  const ArmModel *m;
  double L;               /* m, the arm's reach */
  int flat;               /* an arm in its x-z plane: cross-sections by it */
  int full;               /* a primitive found no room */
} World;

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double norm3(const double *a) { return sqrt(dot3(a, a)); }

/* a model point into the scene's points; its index, or -1 when full */
static int point(World *W, const double *x) {
  ArmScene *s = W->s;
  if (s->npoints == s->cap_points) return W->full = 1, -1;
  arm_world_from_model3(x, s->points[s->npoints]);
  return s->npoints++;
}

static void tube(World *W, const double (*x)[3], int n, double radius, ArmColor c, ArmTag tag) {
  ArmScene *s = W->s;
  if (s->ntubes == s->cap_tubes || s->npoints + n > s->cap_points) {
    W->full = 1;
    return;
  }
  ArmTube *t = &s->tubes[s->ntubes++];
  t->first = s->npoints;
  for (int i = 0; i < n; i++) point(W, x[i]);
  t->count = n;
  t->radius = (float)radius;
  t->color = c;
  t->tag = tag;
}

static void segment(World *W, const double *a, const double *b, double radius, ArmColor c, ArmTag tag) {
  const double x[2][3] = {{a[0], a[1], a[2]}, {b[0], b[1], b[2]}};
  tube(W, x, 2, radius, c, tag);
}

static void polygon(World *W, const double (*x)[3], int n, ArmColor c, ArmTag tag) {
  ArmScene *s = W->s;
  if (s->npolygons == s->cap_polygons || s->npoints + n > s->cap_points) {
    W->full = 1;
    return;
  }
  ArmPolygon *p = &s->polygons[s->npolygons++];
  p->first = s->npoints;
  for (int i = 0; i < n; i++) point(W, x[i]);
  p->count = n;
  p->color = c;
  p->tag = tag;
}

static void sphere(World *W, const double *c, double r, ArmColor col, ArmTag tag) {
  ArmScene *s = W->s;
  if (s->nspheres == s->cap_spheres) {
    W->full = 1;
    return;
  }
  ArmSphere *sp = &s->spheres[s->nspheres++];
  arm_world_from_model3(c, sp->center);
  sp->radius = (float)r;
  sp->color = col;
  sp->tag = tag;
}

static void fit(World *W, const double *x, double r) {
  ArmScene *s = W->s;
  if (s->nfit == s->cap_fit) {
    W->full = 1;
    return;
  }
  arm_world_from_model3(x, s->fit[s->nfit].p);
  s->fit[s->nfit++].radius = (float)r;
}

/* the distance from x to the segment a-b (a point when a = b), m */
static double segment_distance(const double *a, const double *b, const double *x) {
  double ab[3], ax[3];
  for (int i = 0; i < 3; i++) ab[i] = b[i] - a[i], ax[i] = x[i] - a[i];
  const double L2 = dot3(ab, ab), t = L2 > 0 ? fmin(1, fmax(0, dot3(ax, ab) / L2)) : 0;
  double r[3];
  for (int i = 0; i < 3; i++) r[i] = ax[i] - t * ab[i];
  return norm3(r);
}

/* The cross-section by the plane y = 0 of the points within r of the segment a-b (a
 * sphere when a = b): convex, so its boundary is sampled along n rays from a point inside
 * it, each by bisection, into out (x, 0, z). n, or 0 when the plane misses it. */
static int section(const double *a, const double *b, double r, int n, double (*out)[3]) {
  /* the segment's part within r of the plane, t in [t0, t1]; its middle's foot on the
   * plane is inside the section, and central, so that the rays sample it evenly */
  const double dy = b[1] - a[1];
  double t0 = 0, t1 = 1;
  if (fabs(dy) > 0) {
    const double ta = (-r - a[1]) / dy, tb = (r - a[1]) / dy;
    t0 = fmax(0, fmin(ta, tb)), t1 = fmin(1, fmax(ta, tb));
  }
  const double t = 0.5 * (t0 + t1);
  const double c[3] = {a[0] + t * (b[0] - a[0]), 0, a[2] + t * (b[2] - a[2])};
  if (!(t0 <= t1) || !(fabs(a[1] + t * dy) < r)) return 0;
  double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double reach = 2 * r + norm3(ab);   /* no point of the section is farther from c */
  for (int k = 0; k < n; k++) {
    const double th = 2 * M_PI * k / n, u[3] = {cos(th), 0, sin(th)};
    double lo = 0, hi = reach;
    for (int it = 0; it < 40; it++) {
      const double mid = 0.5 * (lo + hi), x[3] = {c[0] + mid * u[0], 0, c[2] + mid * u[2]};
      if (segment_distance(a, b, x) <= r) lo = mid;
      else hi = mid;
    }
    out[k][0] = c[0] + lo * u[0], out[k][1] = 0, out[k][2] = c[2] + lo * u[2];
  }
  return n;
}

/* A sphere (a = b) or capsule: a solid, or in the planar view its section, filled and
 * outlined; the fit frames it when near */
static void rounded(World *W, const double *a, const double *b, double r, int is_object) {
  const ArmTag tag = is_object ? ARM_TAG_OBJECT : ARM_TAG_OBSTACLE;
  const double clamp[3] = {0, 0, 0};
  const int near = segment_distance(a, b, clamp) - r <= NEAR_REACH * W->L;
  if (W->flat) {
    double x[WORLD_SECTION_POINTS + 1][3];
    const int n = section(a, b, r, WORLD_SECTION_POINTS, x);
    if (!n) return;
    polygon(W, x, n, is_object ? OBJECT_FILL : OBSTACLE_FILL, tag);
    memcpy(x[n], x[0], sizeof x[0]); /* closed */
    tube(W, x, n + 1, LINE_RADIUS * W->L, is_object ? OBJECT_LINE : OBSTACLE_LINE, tag);
    if (near) { /* its box's corners */
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (int k = 0; k < n; k++)
        for (int i = 0; i < 2; i++) lo[i] = fmin(lo[i], x[k][2 * i]), hi[i] = fmax(hi[i], x[k][2 * i]);
      for (int k = 0; k < 4; k++) fit(W, (const double[]){k & 1 ? hi[0] : lo[0], 0, k & 2 ? hi[1] : lo[1]}, 0);
    }
    return;
  }
  const ArmColor c = is_object ? OBJECT : OBSTACLE;
  sphere(W, a, r, c, tag);
  if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]) {
    sphere(W, b, r, c, tag);
    segment(W, a, b, r, c, tag);
  }
  if (near) {
    fit(W, a, r);
    if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]) fit(W, b, r);
  }
}

/* A plane: a lined translucent patch, or in the planar view a band on its solid side */
static void plane(World *W, const ArmObstacle *o) {
  const double *n = o->b, L = W->L, hs = PATCH_HALF * L, lw = LINE_RADIUS * L;
  const double c[3] = {0, 0, 0.5 * L}; /* the middle of the hanging arm's reach */
  const int near = fabs(dot3(o->a, n)) <= NEAR_REACH * L; /* the clamp's distance from it */
  if (W->flat) {
    const double n2 = hypot(n[0], n[2]);
    if (n2 < 1e-9) return; /* parallel to the arm's plane: it crosses no view of it */
    /* its line in y = 0: e . x = d0, e the in-plane normal; the foot of c on it */
    const double e[3] = {n[0] / n2, 0, n[2] / n2}, d0 = dot3(n, o->a) / n2, h = dot3(e, c) - d0;
    const double F[3] = {c[0] - h * e[0], 0, c[2] - h * e[2]}, t[3] = {-e[2], 0, e[0]};
    double x[4][3];
    for (int k = 0; k < 4; k++) {
      const double along = (k == 1 || k == 2) ? hs : -hs, in = k >= 2 ? BAND_WIDTH * L : 0;
      for (int i = 0; i < 3; i++) x[k][i] = F[i] + along * t[i] - in * e[i];
    }
    polygon(W, x, 4, OBSTACLE_FILL, ARM_TAG_OBSTACLE);
    segment(W, x[0], x[1], lw, OBSTACLE_LINE, ARM_TAG_OBSTACLE); /* its surface */
    if (near)
      for (int k = 0; k < 4; k++) fit(W, x[k], 0);
    return;
  }
  /* its axes: u along the hanging arm (model z) where the plane allows, else along x */
  const double h = dot3(c, n) - dot3(o->a, n), F[3] = {c[0] - h * n[0], c[1] - h * n[1], c[2] - h * n[2]};
  double u[3] = {-n[2] * n[0], -n[2] * n[1], 1 - n[2] * n[2]};
  if (norm3(u) < 0.3) u[0] = 1 - n[0] * n[0], u[1] = -n[0] * n[1], u[2] = -n[0] * n[2];
  const double lu = norm3(u);
  for (int i = 0; i < 3; i++) u[i] /= lu;
  const double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  double x[4][3];
  for (int k = 0; k < 4; k++) {
    const double su = (k == 1 || k == 2) ? hs : -hs, sv = k >= 2 ? hs : -hs;
    for (int i = 0; i < 3; i++) x[k][i] = F[i] + su * u[i] + sv * v[i];
  }
  polygon(W, x, 4, OBSTACLE_FILL, ARM_TAG_OBSTACLE);
  /* lines every quarter of it, both ways: the border, and where the plane lies */
  for (int k = -2; k <= 2; k++) {
    double p0[3], p1[3], q0[3], q1[3];
    const double off = 0.5 * k * hs;
    for (int i = 0; i < 3; i++) {
      p0[i] = F[i] + off * u[i] - hs * v[i], p1[i] = F[i] + off * u[i] + hs * v[i];
      q0[i] = F[i] + off * v[i] - hs * u[i], q1[i] = F[i] + off * v[i] + hs * u[i];
    }
    segment(W, p0, p1, lw, OBSTACLE_LINE, ARM_TAG_OBSTACLE);
    segment(W, q0, q1, lw, OBSTACLE_LINE, ARM_TAG_OBSTACLE);
  }
  if (near)
    for (int k = 0; k < 4; k++) fit(W, x[k], 0);
}

/* the 1-2-5 step at or above f > 0 */
static double step_at_or_above(double f) {
  const double base = pow(10, floor(log10(f)));
  static const double steps[] = {1, 2, 5, 10};
  for (int i = 0; i < 4; i++)
    if (steps[i] * base >= f * (1 - 1e-12)) return steps[i] * base;
  return 10 * base;
}

double world_step(double f, int dir) {
  const double at = step_at_or_above(f);
  if (dir > 0) return step_at_or_above(at * 1.01); /* the next one up */
  const double base = pow(10, floor(log10(at) + 1e-9)), mant = at / base;
  return mant > 4 ? 2 * base : mant > 1.5 ? base : 0.5 * base;
}

/* each contact as an arrow of the force on the arm pushing it, its head on the
 * obstacle's surface (the contact tube's point less its depth): it lies on the
 * obstacle's side, so that the arm's look is left alone (the tessellation draws it over
 * the obstacle) */
static void arrows(World *W, const ArmSceneWorld *w, double m_per_n) {
  ArmScene *s = W->s;
  const double rs = ARROW_RADIUS * W->L;
  for (int i = 0; i < w->ncontacts; i++) {
    const ArmContact *c = &w->contacts[i];
    const double F = norm3(c->force), len = F * m_per_n;
    if (!(len > 0)) continue;
    /* the arm's point is its centreline's, the tube's radius out; an object's on an
     * obstacle lies half the depth out of the obstacle's surface */
    const double rc = c->module >= 0 ? W->m->sec[W->m->section_of[c->module]].contact_radius - c->depth : 0.5 * c->depth;
    double p0[3], tip[3], neck[3];
    const double head = fmin(0.45 * len, 7 * rs);
    for (int k = 0; k < 3; k++) {
      tip[k] = c->x[k] - rc * c->normal[k];
      p0[k] = tip[k] - len * c->force[k] / F;
      neck[k] = tip[k] - head * c->force[k] / F;
    }
    if (len > head) segment(W, p0, neck, rs, CONTACT, ARM_TAG_CONTACT);
    if (s->ncones == s->cap_cones) {
      W->full = 1;
      continue;
    }
    ArmCone *k = &s->cones[s->ncones++];
    arm_world_from_model3(neck, k->base);
    arm_world_from_model3(tip, k->apex);
    k->radius = (float)(2.5 * rs);
    k->color = CONTACT;
    k->tag = ARM_TAG_CONTACT;
  }
}

void world_contact_label(const ArmLegendEntry *e, double force_n, char *out, size_t size) {
  if (e->total > e->shown) /* more points than the world held: say so */
    snprintf(out, size, "contact force, %g N (%d of %d)", force_n, e->shown, e->total);
  else
    snprintf(out, size, "contact force, %g N", force_n);
}

static void legend_entry(ArmScene *s, ArmTag tag, ArmColor c, const char *label) {
  if (s->nlegend == ARM_SCENE_MAX_LEGEND) return;
  ArmLegendEntry *e = &s->legend[s->nlegend++];
  memset(e, 0, sizeof *e);
  e->tag = tag;
  e->color = c;
  snprintf(e->label, sizeof e->label, "%s", label);
}

int arm_scene_add_world(ArmScene *s, const ArmModel *m, const ArmSceneWorld *w) {
  s->nlegend = 0;
  s->force_m_per_n = 0;
  if (!w) return 0;
  World W = {s, m, 0, m->dim == 3, 0};
  for (int j = 0; j < m->nsec; j++) W.L += 1.25 * m->sec[j].s0 * m->sec[j].n;
  for (int i = 0; i < w->nobstacles; i++) {
    const ArmObstacle *o = &w->obstacles[i];
    if (o->type == ARM_OBST_PLANE) plane(&W, o);
    else rounded(&W, o->a, o->type == ARM_OBST_CAPSULE ? o->b : o->a, o->radius, 0);
  }
  for (int i = 0; i < w->nobjects; i++) {
    const ArmObject *ob = &w->objects[i];
    const double *c = ob->position, *q = ob->orientation;
    /* a capsule's axis is its body's z: the rotation's third column */
    const double qn = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double qw = q[0] / qn, qx = q[1] / qn, qy = q[2] / qn, qz = q[3] / qn;
    const double z[3] = {2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy)};
    const double half = ob->type == ARM_OBJ_CAPSULE ? 0.5 * ob->length : 0;
    const double a[3] = {c[0] - half * z[0], c[1] - half * z[1], c[2] - half * z[2]};
    const double b[3] = {c[0] + half * z[0], c[1] + half * z[1], c[2] + half * z[2]};
    rounded(&W, a, b, ob->radius, 1);
  }
  /* the contact entry first: the widest (its arrow), it takes the top row, clear of the
   * colour bar below */
  double largest = 0;
  for (int i = 0; i < w->ncontacts; i++) largest = fmax(largest, norm3(w->contacts[i].force));
  if (largest > 0) {
    /* the scale steps 1-2-5 with the largest force, so that arrows grow with the forces
     * between steps instead of the largest always the same length */
    const double ref = step_at_or_above(largest);
    s->force_m_per_n = ARROW_MAX * W.L / ref;
    arrows(&W, w, s->force_m_per_n);
    legend_entry(s, ARM_TAG_CONTACT, CONTACT, "");
    ArmLegendEntry *e = &s->legend[s->nlegend - 1];
    e->force_n = ref;
    e->arrow_m = ARROW_MAX * W.L;
    e->shown = w->ncontacts;
    e->total = w->contact_count;
    world_contact_label(e, ref, e->label, sizeof e->label);
  }
  if (w->nobstacles) legend_entry(s, ARM_TAG_OBSTACLE, OBSTACLE, w->nobstacles > 1 ? "obstacles" : "obstacle");
  if (w->nobjects) legend_entry(s, ARM_TAG_OBJECT, OBJECT, w->nobjects > 1 ? "objects" : "object");
  return W.full ? -1 : 0;
}
