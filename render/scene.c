/* Scene building, tessellation and the camera: plain C, no GL. */
#include "scene.h"

#include "model/model.h"
#include "world.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* viridis, as a degree-6 polynomial fit per channel (within 4.5/255 of matplotlib's table
 * at u = 0, 1/4, 1/2, 3/4, 1: a test checks it) */
ArmColor arm_colormap(double u) {
  static const double c[7][3] = {
      {0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
      {0.1050930431085774, 1.404613529898575, 1.384590162594685},
      {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
      {-4.634230498983486, -5.799100973351585, -19.33244095627987},
      {6.228269936347081, 14.17993336680509, 56.69055260068105},
      {4.776384997670288, -13.74514537774601, -65.35303263337234},
      {-5.435455855934631, 4.645852612178535, 26.3124352495832}};
  u = u < 0 ? 0 : u > 1 ? 1 : u;
  double rgb[3];
  for (int k = 0; k < 3; k++) {
    double v = c[6][k];
    for (int i = 5; i >= 0; i--) v = c[i][k] + u * v;
    rgb[k] = v < 0 ? 0 : v > 1 ? 1 : v;
  }
  return (ArmColor){(float)rgb[0], (float)rgb[1], (float)rgb[2], 1.0f};
}

void arm_scene_options_default(ArmSceneOptions *o) {
  /* enough for a 180 deg curl to read as a continuum at 640 x 480; llvmpipe's cost is
   * per triangle, so no more */
  o->points_per_module = 12;
  o->tube_sides = 12;
  o->grid = 1;
  o->gravity_arrow = 1;
}

void arm_world_from_model3(const double *xyz, float out[3]) {
  out[0] = (float)xyz[0];
  out[1] = (float)-xyz[2];
  out[2] = (float)xyz[1];
}

/* fixed layout of the backdrop and the gravity arrow (m, world) */
#define GRID_X 0.40
#define GRID_Y_LO -0.55
#define GRID_Y_HI 0.05
#define GRID_STEP 0.05
#define GRID_Z -0.04
#define GRID_LINES (2 * (int)(GRID_X / GRID_STEP + 0.5) + 1 + (int)((GRID_Y_HI - GRID_Y_LO) / GRID_STEP + 0.5) + 1)

const char *arm_tag_name(ArmTag t) {
  static const char *const names[] = {"actuator1", "actuator2", "rod", "mass", "tip", "base", "gravity", "grid",
                                      "actuator", "plate", "obstacle", "object", "contact"};
  return (unsigned)t < sizeof names / sizeof names[0] ? names[t] : "?";
}

int arm_tag_is_static(ArmTag t) { return t == ARM_TAG_BASE || t == ARM_TAG_GRAVITY || t == ARM_TAG_GRID; }

/* the page's and the PNG's background: the one place it is set */
static const ArmColor BACKGROUND = {0.965f, 0.969f, 0.976f, 1};

ArmScene *arm_scene_create(int max_modules, const ArmSceneOptions *opt) {
  ArmScene *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->background = BACKGROUND;
  if (opt) s->opt = *opt;
  else arm_scene_options_default(&s->opt);
  if (s->opt.points_per_module < 2) s->opt.points_per_module = 2;
  if (s->opt.tube_sides < 3) s->opt.tube_sides = 3;
  const int ppm = s->opt.points_per_module;
  /* room for the planar arm, or a spatial one: up to 4 actuators a section, a plate at
   * each module tip */
  s->cap_points = ARM_MAX_ACTUATORS * (max_modules * (ppm - 1) + ARM_MAX_SECTIONS) + 2 * (max_modules + 1) + 2;
  s->cap_tubes = ARM_MAX_ACTUATORS * ARM_MAX_SECTIONS + (max_modules + 1) + 1; /* actuators, rods or plates, arrow */
  s->cap_spheres = max_modules + 1;           /* masses, tip marker */
  s->cap_boxes = 1 + GRID_LINES;              /* clamp, grid */
  s->cap_cones = 1;
  /* and room for any world (world.h): its obstacles, objects and contact arrows */
  s->cap_points += WORLD_ROOM_POINTS;
  s->cap_tubes += WORLD_ROOM_TUBES;
  s->cap_spheres += WORLD_ROOM_SPHERES;
  s->cap_cones += WORLD_ROOM_CONES;
  s->cap_polygons = WORLD_ROOM_POLYGONS;
  s->cap_fit = WORLD_ROOM_FIT;
  s->points = malloc(sizeof *s->points * (size_t)s->cap_points);
  s->tubes = malloc(sizeof *s->tubes * (size_t)s->cap_tubes);
  s->spheres = malloc(sizeof *s->spheres * (size_t)s->cap_spheres);
  s->boxes = malloc(sizeof *s->boxes * (size_t)s->cap_boxes);
  s->cones = malloc(sizeof *s->cones * (size_t)s->cap_cones);
  s->polygons = malloc(sizeof *s->polygons * (size_t)s->cap_polygons);
  s->fit = malloc(sizeof *s->fit * (size_t)s->cap_fit);
  if (!s->points || !s->tubes || !s->spheres || !s->boxes || !s->cones || !s->polygons || !s->fit) {
    arm_scene_free(s);
    return NULL;
  }
  return s;
}

void arm_scene_free(ArmScene *s) {
  if (!s) return;
  free(s->points);
  free(s->tubes);
  free(s->spheres);
  free(s->boxes);
  free(s->cones);
  free(s->polygons);
  free(s->fit);
  free(s);
}

static const ArmColor ROD = {0.62f, 0.64f, 0.68f, 1}, MASS = {0.20f, 0.22f, 0.26f, 1},
                      TIP = {0.90f, 0.12f, 0.10f, 1}, CLAMP = {0.30f, 0.30f, 0.33f, 1},
                      ARROW = {0.85f, 0.45f, 0.10f, 1}, GRID = {0.80f, 0.82f, 0.86f, 1};

ArmColor arm_grid_color(void) { return GRID; }

static void add_box(ArmScene *s, float x0, float y0, float z0, float x1, float y1, float z1,
                    ArmColor c, ArmTag tag) {
  if (s->nboxes == s->cap_boxes) return;
  s->boxes[s->nboxes++] = (ArmBox){{x0, y0, z0}, {x1, y1, z1}, c, tag};
}

/* the gravity arrow above the clamp, pointing the way the arm hangs */
static void gravity_arrow(ArmScene *s) {
  ArmTube *t = &s->tubes[s->ntubes++];
  t->first = s->npoints;
  t->count = 2;
  float a[3] = {0, 0.078f, 0}, b[3] = {0, 0.048f, 0};
  memcpy(s->points[s->npoints++], a, sizeof a);
  memcpy(s->points[s->npoints++], b, sizeof b);
  t->radius = 0.0025f;
  t->color = ARROW;
  t->tag = ARM_TAG_GRAVITY;
  s->cones[s->ncones++] = (ArmCone){{0, 0.048f, 0}, {0, 0.026f, 0}, 0.007f, ARROW, ARM_TAG_GRAVITY};
}

static const ArmColor SECTION_END = {0.25f, 0.27f, 0.31f, 1};

/* a tube of two points, a to b (world) */
static void segment(ArmScene *s, const double *a, const double *b, float radius, ArmColor c, ArmTag tag) {
  ArmTube *t = &s->tubes[s->ntubes++];
  t->first = s->npoints;
  t->count = 2;
  arm_world_from_model3(a, s->points[s->npoints++]);
  arm_world_from_model3(b, s->points[s->npoints++]);
  t->radius = radius;
  t->color = c;
  t->tag = tag;
}

int arm_scene_build(ArmScene *s, const ArmModel *m, const double *q, const double *p) {
  const int ppm = s->opt.points_per_module;
  s->npoints = s->ntubes = s->nspheres = s->nboxes = s->ncones = s->npolygons = s->nfit = s->nlegend = 0;
  s->force_m_per_n = 0;
  s->p_min = m->par.p_min;
  s->p_max = m->par.p_max;
  int need = 2 * (m->n + 1) + 2;
  for (int j = 0; j < m->nsec; j++) need += m->sec[j].actuators * (m->sec[j].n * (ppm - 1) + 1);
  if (need > s->cap_points - WORLD_ROOM_POINTS || m->n + 1 > s->cap_spheres - WORLD_ROOM_SPHERES) return -1;
  /* each module's base frame, walking the chain; the actuators' tubes section by section */
  double P[3] = {0, 0, 0}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, D = 0;
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    D = 2 * sqrt(S->area / M_PI);
    for (int a = 0; a < S->actuators; a++) {
      ArmTube *t = &s->tubes[s->ntubes++];
      t->first = s->npoints;
      double Pk[3], Rk[9];
      memcpy(Pk, P, sizeof Pk);
      memcpy(Rk, R, sizeof Rk);
      for (int i = 0; i < S->n; i++) {
        const int k = S->first + i;
        for (int c = i ? 1 : 0; c < ppm; c++) {
          double x[3];
          arm_module_point(m, q, k, Pk, Rk, (double)c / (ppm - 1), S->radius * S->cos_psi[a],
                           S->radius * S->sin_psi[a], x, NULL);
          arm_world_from_model3(x, s->points[s->npoints++]);
        }
        double next[3], Rn[9];
        arm_module_point(m, q, k, Pk, Rk, 1, 0, 0, next, Rn);
        memcpy(Pk, next, sizeof Pk);
        memcpy(Rk, Rn, sizeof Rk);
      }
      t->count = s->npoints - t->first;
      t->radius = (float)(0.5 * D);
      t->color = arm_colormap((p[S->p0 + a] - s->p_min) / (s->p_max - s->p_min));
      /* the paper's two actuators keep their names */
      t->tag = S->actuators == 2 ? (a ? ARM_TAG_ACTUATOR2 : ARM_TAG_ACTUATOR1) : ARM_TAG_ACTUATOR;
    }
    /* a plate at each module tip: across the pair of a two-actuator section (a rod past
     * both actuators' axes), around the actuators of a wider one (the section ends
     * darker and wider; the arm's last is the tip marker's place); the lumped masses */
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i, end = i == S->n - 1;
      double tip[3], Rt[9];
      arm_module_point(m, q, k, P, R, 1, 0, 0, tip, Rt);
      if (S->actuators == 2) {
        const double ext = S->radius + 0.8 * D, a[3] = {tip[0] - ext * Rt[0], tip[1] - ext * Rt[3], tip[2] - ext * Rt[6]},
                     b[3] = {tip[0] + ext * Rt[0], tip[1] + ext * Rt[3], tip[2] + ext * Rt[6]};
        segment(s, a, b, (float)(0.16 * D), ROD, ARM_TAG_ROD);
      } else if (k < m->n - 1) {
        const double half = (end ? 0.6 : 0.3) * D; /* along the tip's axis */
        const double a[3] = {tip[0] - half * Rt[2], tip[1] - half * Rt[5], tip[2] - half * Rt[8]},
                     b[3] = {tip[0] + half * Rt[2], tip[1] + half * Rt[5], tip[2] + half * Rt[8]};
        segment(s, a, b, (float)(S->radius + (end ? 1.0 : 0.7) * D), end ? SECTION_END : ROD, ARM_TAG_PLATE);
      }
      ArmSphere *sp = &s->spheres[s->nspheres++];
      arm_world_from_model3(tip, sp->center);
      sp->radius = (float)fmin(0.008, fmax(0.003, 0.0045 * cbrt(m->mass[k] / 0.14)));
      sp->color = MASS;
      sp->tag = ARM_TAG_MASS;
      memcpy(P, tip, sizeof P);
      memcpy(R, Rt, sizeof R);
    }
  }
  /* the tip marker just past the arm's end, along its axis, where no actuator hides it */
  const double rad = 0.6 * D, past[3] = {P[0] + rad * R[2], P[1] + rad * R[5], P[2] + rad * R[8]};
  arm_world_from_model3(past, s->tip);
  ArmSphere *tip = &s->spheres[s->nspheres++];
  memcpy(tip->center, s->tip, sizeof s->tip);
  tip->radius = (float)rad;
  tip->color = TIP;
  tip->tag = ARM_TAG_TIP;
  /* the clamp the arm hangs from, just wider than its first section's actuators; the
   * gravity arrow when it hangs */
  const float w = (float)(m->sec[0].radius + D);
  add_box(s, -w, 0.0f, -w, w, 0.02f, w, CLAMP, ARM_TAG_BASE);
  const double *g = m->gravity;
  if (s->opt.gravity_arrow && g[0] == 0 && g[1] == 0 && g[2] > 0) gravity_arrow(s);
  /* an arm in its x-z plane: the backdrop grid, every 5 cm, behind the plane */
  if (s->opt.grid && m->dim == 3) {
    const float gw = 0.0006f, z = (float)GRID_Z;
    for (double x = -GRID_X; x <= GRID_X + 1e-9; x += GRID_STEP)
      add_box(s, (float)x - gw, (float)GRID_Y_LO, z, (float)x + gw, (float)GRID_Y_HI, z, GRID, ARM_TAG_GRID);
    for (double y = GRID_Y_LO; y <= GRID_Y_HI + 1e-9; y += GRID_STEP)
      add_box(s, (float)-GRID_X, (float)y - gw, z, (float)GRID_X, (float)y + gw, z, GRID, ARM_TAG_GRID);
  }
  return 0;
}

/* --- tessellation --- */

#define SPHERE_SLICES 12
#define SPHERE_STACKS 6

ArmMesh *arm_mesh_create(const ArmScene *s) {
  const int sides = s->opt.tube_sides;
  /* a polygon's fan has fewer triangles than points; the world's spheres are finer */
  long tris = 2L * sides * s->cap_points + 2L * sides * s->cap_tubes +
              2L * SPHERE_SLICES * SPHERE_STACKS * s->cap_spheres + 12L * s->cap_boxes +
              2L * sides * s->cap_cones + s->cap_points +
              2L * (WORLD_SPHERE_SLICES * WORLD_SPHERE_STACKS - SPHERE_SLICES * SPHERE_STACKS) * WORLD_ROOM_SPHERES;
  ArmMesh *m = calloc(1, sizeof *m);
  if (!m) return NULL;
  m->cap = (int)(3 * tris);
  m->v = malloc(sizeof *m->v * (size_t)m->cap);
  if (!m->v) {
    free(m);
    return NULL;
  }
  return m;
}

void arm_mesh_free(ArmMesh *m) {
  if (!m) return;
  free(m->v);
  free(m);
}

static void vsub(const float *a, const float *b, float *o) { for (int i = 0; i < 3; i++) o[i] = a[i] - b[i]; }
static float vdot(const float *a, const float *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void vcross(const float *a, const float *b, float *o) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}
static void vnorm(float *a) {
  float l = sqrtf(vdot(a, a));
  if (l > 0) for (int i = 0; i < 3; i++) a[i] /= l;
}

static void emit(ArmMesh *m, const float *p, const float *nrm, ArmColor c) {
  if (m->nv >= m->cap) return;
  ArmVertex *v = &m->v[m->nv++];
  memcpy(v->pos, p, sizeof v->pos);
  memcpy(v->normal, nrm, sizeof v->normal);
  v->color[0] = c.r, v->color[1] = c.g, v->color[2] = c.b, v->color[3] = c.a;
}

static void emit_tri(ArmMesh *m, const float *a, const float *na, const float *b,
                     const float *nb, const float *c, const float *nc, ArmColor col) {
  emit(m, a, na, col);
  emit(m, b, nb, col);
  emit(m, c, nc, col);
}

/* a circle of `sides` points around p in the plane spanned by u, w */
static void ring(const float *p, const float *u, const float *w, float r, int sides, int j,
                 float *pos, float *nrm) {
  float a = 2.0f * (float)M_PI * (float)j / (float)sides, ca = cosf(a), sa = sinf(a);
  for (int i = 0; i < 3; i++) {
    nrm[i] = ca * u[i] + sa * w[i];
    pos[i] = p[i] + r * nrm[i];
  }
}

/* a flat disc closing a tube or cone, facing `out` */
static void disc(ArmMesh *m, const float *c, const float *u, const float *w, const float *out,
                 float r, int sides, ArmColor col) {
  float uw[3];
  vcross(u, w, uw);
  const int ccw = vdot(uw, out) > 0;  /* counter-clockwise seen from outside */
  for (int j = 0; j < sides; j++) {
    float a[3], b[3], na[3];
    ring(c, u, w, r, sides, j, a, na);
    ring(c, u, w, r, sides, j + 1, b, na);
    if (ccw) emit_tri(m, c, out, a, out, b, out, col);
    else emit_tri(m, c, out, b, out, a, out, col);
  }
}

static void any_perpendicular(const float *t, float *n) {
  const float z[3] = {0, 0, 1}, x[3] = {1, 0, 0};
  vcross(fabsf(t[2]) < 0.9f ? z : x, t, n);
  vnorm(n);
}

static void tube(ArmMesh *m, const ArmScene *s, const ArmTube *t) {
  const int sides = s->opt.tube_sides, c = t->count;
  if (c < 2) return;
  float (*P)[3] = s->points + t->first;
  float nrm[3], bin[3], prev_n[3], prev_b[3];
  /* rotation-minimising frames: carry the normal along, projected off each tangent */
  for (int i = 0; i < c; i++) {
    float tg[3];
    vsub(P[i < c - 1 ? i + 1 : i], P[i > 0 ? i - 1 : i], tg);
    vnorm(tg);
    if (i == 0) {
      any_perpendicular(tg, nrm);
    } else {
      float d = vdot(prev_n, tg);
      for (int k = 0; k < 3; k++) nrm[k] = prev_n[k] - d * tg[k];
      vnorm(nrm);
    }
    vcross(tg, nrm, bin);
    if (i > 0)
      for (int j = 0; j < sides; j++) {
        float a0[3], a1[3], b0[3], b1[3], na0[3], na1[3], nb0[3], nb1[3];
        ring(P[i - 1], prev_n, prev_b, t->radius, sides, j, a0, na0);
        ring(P[i - 1], prev_n, prev_b, t->radius, sides, j + 1, a1, na1);
        ring(P[i], nrm, bin, t->radius, sides, j, b0, nb0);
        ring(P[i], nrm, bin, t->radius, sides, j + 1, b1, nb1);
        emit_tri(m, a0, na0, b1, nb1, b0, nb0, t->color);
        emit_tri(m, a0, na0, a1, na1, b1, nb1, t->color);
      }
    if (i == 0) {
      float out[3] = {-tg[0], -tg[1], -tg[2]};
      disc(m, P[0], nrm, bin, out, t->radius, sides, t->color);
    }
    if (i == c - 1) disc(m, P[i], nrm, bin, tg, t->radius, sides, t->color);
    memcpy(prev_n, nrm, sizeof nrm);
    memcpy(prev_b, bin, sizeof bin);
  }
}

static void sphere(ArmMesh *m, const ArmSphere *sp) {
  /* an obstacle or object is drawn large: finer, so that its outline stays round */
  const int world = sp->tag == ARM_TAG_OBSTACLE || sp->tag == ARM_TAG_OBJECT;
  const int stacks = world ? WORLD_SPHERE_STACKS : SPHERE_STACKS, slices = world ? WORLD_SPHERE_SLICES : SPHERE_SLICES;
  for (int i = 0; i < stacks; i++)
    for (int j = 0; j < slices; j++) {
      float p[4][3], n[4][3];
      for (int k = 0; k < 4; k++) {
        int ii = i + (k == 2 || k == 3), jj = j + (k == 1 || k == 2);
        float th = (float)M_PI * (float)ii / (float)stacks, ph = 2 * (float)M_PI * (float)jj / (float)slices;
        n[k][0] = sinf(th) * cosf(ph);
        n[k][1] = cosf(th);
        n[k][2] = sinf(th) * sinf(ph);
        for (int d = 0; d < 3; d++) p[k][d] = sp->center[d] + sp->radius * n[k][d];
      }
      emit_tri(m, p[0], n[0], p[1], n[1], p[2], n[2], sp->color);
      emit_tri(m, p[0], n[0], p[2], n[2], p[3], n[3], sp->color);
    }
}

/* a box; a box flat along one axis (a grid line) is one quad facing +axis */
static void box(ArmMesh *m, const ArmBox *b) {
  for (int axis = 0; axis < 3; axis++) {
    int u = (axis + 1) % 3, w = (axis + 2) % 3;
    if (b->hi[u] == b->lo[u] || b->hi[w] == b->lo[w]) continue;  /* no area */
    for (int side = 0; side < 2; side++) {
      if (b->hi[axis] == b->lo[axis] && side == 0) continue;       /* flat: one face */
      float n[3] = {0, 0, 0}, c[4][3];
      n[axis] = side ? 1.0f : -1.0f;
      for (int k = 0; k < 4; k++) {
        c[k][axis] = side ? b->hi[axis] : b->lo[axis];
        c[k][u] = (k == 1 || k == 2) ? b->hi[u] : b->lo[u];
        c[k][w] = (k >= 2) ? b->hi[w] : b->lo[w];
      }
      /* counter-clockwise seen from outside */
      if (side) {
        emit_tri(m, c[0], n, c[1], n, c[2], n, b->color);
        emit_tri(m, c[0], n, c[2], n, c[3], n, b->color);
      } else {
        emit_tri(m, c[0], n, c[2], n, c[1], n, b->color);
        emit_tri(m, c[0], n, c[3], n, c[2], n, b->color);
      }
    }
  }
}

static void cone(ArmMesh *m, const ArmScene *s, const ArmCone *k) {
  const int sides = s->opt.tube_sides;
  float ax[3], u[3], w[3];
  vsub(k->apex, k->base, ax);
  float h = sqrtf(vdot(ax, ax));
  vnorm(ax);
  any_perpendicular(ax, u);
  vcross(ax, u, w);
  for (int j = 0; j < sides; j++) {
    float a[3], b[3], na[3], nb[3];
    ring(k->base, u, w, k->radius, sides, j, a, na);
    ring(k->base, u, w, k->radius, sides, j + 1, b, nb);
    /* side normals lean toward the apex by the cone's slope */
    for (int d = 0; d < 3; d++) {
      na[d] = na[d] * h + ax[d] * k->radius;
      nb[d] = nb[d] * h + ax[d] * k->radius;
    }
    vnorm(na);
    vnorm(nb);
    emit_tri(m, a, na, b, nb, k->apex, na, k->color);
  }
  float out[3] = {-ax[0], -ax[1], -ax[2]};
  disc(m, k->base, u, w, out, k->radius, sides, k->color);
}

/* a flat convex polygon as a fan, its normal by Newell's rule (the backend lights it
 * from whichever side faces the eye) */
static void polygon(ArmMesh *m, const ArmScene *s, const ArmPolygon *p) {
  const float (*P)[3] = (const float (*)[3])(s->points + p->first);
  float n[3] = {0, 0, 0};
  for (int i = 0; i < p->count; i++) {
    const float *a = P[i], *b = P[(i + 1) % p->count];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  vnorm(n);
  for (int i = 1; i + 1 < p->count; i++) emit_tri(m, P[0], n, P[i], n, P[i + 1], n, p->color);
}

void arm_scene_tessellate(const ArmScene *s, ArmMesh *mesh) {
  mesh->nv = 0;
  mesh->background = s->background;
  /* flat pieces first (grid lines: seen from either side), then the closed solids, then
   * the polygons, blended over both (a plane's patch over the arm behind it), then the
   * overlay */
  for (int i = 0; i < s->nboxes; i++)
    if (s->boxes[i].lo[2] == s->boxes[i].hi[2]) box(mesh, &s->boxes[i]);
  mesh->n_two_sided = mesh->nv;
  for (int i = 0; i < s->nboxes; i++)
    if (s->boxes[i].lo[2] != s->boxes[i].hi[2]) box(mesh, &s->boxes[i]);
  for (int i = 0; i < s->ntubes; i++)
    if (s->tubes[i].tag != ARM_TAG_CONTACT) tube(mesh, s, &s->tubes[i]);
  for (int i = 0; i < s->nspheres; i++) sphere(mesh, &s->spheres[i]);
  for (int i = 0; i < s->ncones; i++)
    if (s->cones[i].tag != ARM_TAG_CONTACT) cone(mesh, s, &s->cones[i]);
  mesh->n_opaque = mesh->nv;
  for (int i = 0; i < s->npolygons; i++) polygon(mesh, s, &s->polygons[i]);
  /* the contact arrows over everything: neither the arm nor an obstacle hides them */
  mesh->n_overlay = mesh->nv;
  for (int i = 0; i < s->ntubes; i++)
    if (s->tubes[i].tag == ARM_TAG_CONTACT) tube(mesh, s, &s->tubes[i]);
  for (int i = 0; i < s->ncones; i++)
    if (s->cones[i].tag == ARM_TAG_CONTACT) cone(mesh, s, &s->cones[i]);
}

/* --- camera --- */

void arm_camera_default(ArmCamera *c, int width, int height) {
  memset(c, 0, sizeof *c);
  c->azimuth_deg = 0;
  c->elevation_deg = 0;
  c->fov_deg = 30;
  c->width = width;
  c->height = height;
  /* the working range hangs from 0 to about 0.5 m and bends to about +/- 0.4 m */
  c->target[1] = -0.22;
  double half_h = 0.31, aspect = (double)width / height;
  if (aspect < 0.83 / 0.62) half_h = 0.415 / aspect;  /* narrow images: fit the width */
  c->distance_m = half_h / tan(c->fov_deg * M_PI / 360);
  arm_camera_update(c);
}

void arm_camera_for_model(ArmCamera *c, const ArmModel *m, int width, int height) {
  arm_camera_default(c, width, height);
  if (m->dim == 3) return; /* an arm in its x-z plane: the front view of that plane */
  /* the reachable region: within the arm's length at full extension (about 1.25 x rest,
   * the prototype's) of the clamp, hanging below it */
  double L = 0;
  for (int j = 0; j < m->nsec; j++) L += 1.25 * m->sec[j].s0 * m->sec[j].n;
  c->azimuth_deg = 30;
  c->elevation_deg = 20;
  c->target[1] = -0.5 * L;
  double half_h = 0.62 * L, aspect = (double)width / height;
  if (aspect < 1) half_h /= aspect;
  c->distance_m = half_h / tan(c->fov_deg * M_PI / 360) + 0.5 * L;
  /* a still of an arm out of its plane frames the arm as it is (a coil is small in the
   * sphere it can reach) */
  c->fit_extent = 1;
  arm_camera_update(c);
}

/* the camera's axes as arm_camera_update makes them: f from the eye to the target, r =
 * f x up, u = r x f */
static void camera_axes(const ArmCamera *c, double *f, double *r, double *u) {
  const double el = fmax(-89.0, fmin(89.0, c->elevation_deg)) * M_PI / 180, az = c->azimuth_deg * M_PI / 180;
  f[0] = -sin(az) * cos(el), f[1] = -sin(el), f[2] = -cos(az) * cos(el);
  const double rl = hypot(f[2], f[0]);
  r[0] = -f[2] / rl, r[1] = 0, r[2] = f[0] / rl;
  u[0] = r[1] * f[2] - r[2] * f[1];
  u[1] = r[2] * f[0] - r[0] * f[2];
  u[2] = r[0] * f[1] - r[1] * f[0];
}

/* what the fit frames of the primitives: what moves with the arm (its contact arrows
 * too), not the clamp, grid or gravity arrow; obstacles and objects by their fit points */
static int framed(ArmTag t) { return !arm_tag_is_static(t) && t != ARM_TAG_OBSTACLE && t != ARM_TAG_OBJECT; }

/* The framed primitives' points with their radii (tubes' points, spheres' centres,
 * cones' bases and apexes; boxes' corners) and the world's fit points, in camera-axis
 * coordinates (along r, u, f), one at a time to fn. */
typedef void (*ExtentFn)(void *ctx, const double *p, double rad);
static void scene_extent(const ArmScene *s, const double *f, const double *r, const double *u,
                         ExtentFn fn, void *ctx) {
#define EXTENT_POINT(w, rad)                                                              \
  do {                                                                                    \
    const double P_[3] = {r[0] * (w)[0] + r[1] * (w)[1] + r[2] * (w)[2],                  \
                          u[0] * (w)[0] + u[1] * (w)[1] + u[2] * (w)[2],                  \
                          f[0] * (w)[0] + f[1] * (w)[1] + f[2] * (w)[2]};                 \
    fn(ctx, P_, rad);                                                                     \
  } while (0)
  for (int i = 0; i < s->ntubes; i++) {
    const ArmTube *t = &s->tubes[i];
    if (!framed(t->tag)) continue;
    for (int k = 0; k < t->count; k++) EXTENT_POINT(s->points[t->first + k], t->radius);
  }
  for (int i = 0; i < s->nspheres; i++)
    if (framed(s->spheres[i].tag)) EXTENT_POINT(s->spheres[i].center, s->spheres[i].radius);
  for (int i = 0; i < s->ncones; i++)
    if (framed(s->cones[i].tag)) {
      EXTENT_POINT(s->cones[i].base, s->cones[i].radius);
      EXTENT_POINT(s->cones[i].apex, 0.0);
    }
  for (int i = 0; i < s->nfit; i++) EXTENT_POINT(s->fit[i].p, s->fit[i].radius);
  for (int i = 0; i < s->nboxes; i++) {
    const ArmBox *b = &s->boxes[i];
    if (!framed(b->tag)) continue;
    for (int k = 0; k < 8; k++) {
      const float w[3] = {(k & 1 ? b->hi : b->lo)[0], (k & 2 ? b->hi : b->lo)[1], (k & 4 ? b->hi : b->lo)[2]};
      EXTENT_POINT(w, 0.0);
    }
  }
#undef EXTENT_POINT
}

enum { FIT_BOX, FIT_REACH, FIT_SPAN };
typedef struct FitPass {
  int what;
  double c[3], tv, th, d;    /* the target (camera axes), tan of the half fields, the distance */
  double lo[3], hi[3];       /* FIT_BOX: the points' box */
  double x0, x1, y0, y1;     /* FIT_SPAN: the projected extent, in half-sizes of the view */
  int n;
} FitPass;

/* the share of the view's half-size the arm may fill, as the page's 3D view (FILL) */
#define FIT_FILL 0.8

static void fit_point(void *ctx, const double *P, double rad) {
  FitPass *a = ctx;
  a->n++;
  const double depth = P[2] - a->c[2];
  switch (a->what) {
  case FIT_BOX:
    for (int i = 0; i < 3; i++) a->lo[i] = fmin(a->lo[i], P[i] - rad), a->hi[i] = fmax(a->hi[i], P[i] + rad);
    break;
  case FIT_REACH: /* the least distance holding it within FILL, in front of the near plane */
    a->d = fmax(a->d, fmax(fmax((fabs(P[0] - a->c[0]) + rad) / (FIT_FILL * a->th) - depth,
                                (fabs(P[1] - a->c[1]) + rad) / (FIT_FILL * a->tv) - depth),
                           (rad - depth) / 0.9));
    break;
  case FIT_SPAN: {
    const double w = a->d + depth;
    a->x0 = fmin(a->x0, (P[0] - rad - a->c[0]) / (w * a->th));
    a->x1 = fmax(a->x1, (P[0] + rad - a->c[0]) / (w * a->th));
    a->y0 = fmin(a->y0, (P[1] - rad - a->c[1]) / (w * a->tv));
    a->y1 = fmax(a->y1, (P[1] + rad - a->c[1]) / (w * a->tv));
    break;
  }
  }
}

void arm_camera_fit_box(ArmCamera *c, const ArmScene *s, const double *box) {
  double f[3], r[3], u[3];
  camera_axes(c, f, r, u);
  /* the box in the view's units (x right, y up, -1..1), its centre and half-sizes */
  const double X0 = 2 * box[0] / c->width - 1, X1 = 2 * box[2] / c->width - 1;
  const double Y0 = 1 - 2 * box[3] / c->height, Y1 = 1 - 2 * box[1] / c->height;
  const double Xc = 0.5 * (X0 + X1), Yc = 0.5 * (Y0 + Y1);
  FitPass a = {.what = FIT_BOX, .lo = {INFINITY, INFINITY, INFINITY}, .hi = {-INFINITY, -INFINITY, -INFINITY}};
  const double tv = tan(c->fov_deg * M_PI / 360), th = tv * c->width / c->height;
  a.th = th * 0.5 * (X1 - X0); /* the arm is framed as in a view the box's size, about c */
  a.tv = tv * 0.5 * (Y1 - Y0);
  scene_extent(s, f, r, u, fit_point, &a);
  if (!a.n || !(a.th > 0) || !(a.tv > 0)) return; /* nothing moves, or no room: as it is */
  for (int i = 0; i < 3; i++) a.c[i] = 0.5 * (a.lo[i] + a.hi[i]);
  /* the distance that holds the points, then the projected extent centred; a few rounds,
   * since the perspective moves the centre */
  for (int round = 0; round < 4; round++) {
    a.what = FIT_REACH;
    a.d = 1e-3;
    scene_extent(s, f, r, u, fit_point, &a);
    a.what = FIT_SPAN;
    a.x0 = a.y0 = INFINITY;
    a.x1 = a.y1 = -INFINITY;
    scene_extent(s, f, r, u, fit_point, &a);
    a.c[0] += 0.5 * (a.x0 + a.x1) * a.d * a.th;
    a.c[1] += 0.5 * (a.y0 + a.y1) * a.d * a.tv;
  }
  /* the target off the arm's centre, so that the centre lands on the box's */
  const double t[3] = {a.c[0] - Xc * a.d * th, a.c[1] - Yc * a.d * tv, a.c[2]};
  for (int i = 0; i < 3; i++) c->target[i] = t[0] * r[i] + t[1] * u[i] + t[2] * f[i];
  c->distance_m = fmax(0.05, fmin(100, a.d));
  arm_camera_update(c);
}

void arm_camera_fit(ArmCamera *c, const ArmScene *s) {
  const double whole[4] = {0, 0, c->width, c->height};
  arm_camera_fit_box(c, s, whole);
}

void arm_camera_update(ArmCamera *c) {
  double el = fmax(-89.0, fmin(89.0, c->elevation_deg)) * M_PI / 180, az = c->azimuth_deg * M_PI / 180;
  double f[3] = {-sin(az) * cos(el), -sin(el), -cos(az) * cos(el)};  /* eye -> target */
  for (int i = 0; i < 3; i++) c->eye[i] = c->target[i] - c->distance_m * f[i];
  double up[3] = {0, 1, 0}, r[3], u[3];
  r[0] = f[1] * up[2] - f[2] * up[1];
  r[1] = f[2] * up[0] - f[0] * up[2];
  r[2] = f[0] * up[1] - f[1] * up[0];
  double rl = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  for (int i = 0; i < 3; i++) r[i] /= rl;
  u[0] = r[1] * f[2] - r[2] * f[1];
  u[1] = r[2] * f[0] - r[0] * f[2];
  u[2] = r[0] * f[1] - r[1] * f[0];
  double V[16] = {0};  /* column major: V[col * 4 + row] */
  for (int i = 0; i < 3; i++) {
    V[i * 4 + 0] = r[i];
    V[i * 4 + 1] = u[i];
    V[i * 4 + 2] = -f[i];
  }
  V[12] = -(r[0] * c->eye[0] + r[1] * c->eye[1] + r[2] * c->eye[2]);
  V[13] = -(u[0] * c->eye[0] + u[1] * c->eye[1] + u[2] * c->eye[2]);
  V[14] = (f[0] * c->eye[0] + f[1] * c->eye[1] + f[2] * c->eye[2]);
  V[15] = 1;
  double near = fmax(0.01, c->distance_m * 0.05), far = c->distance_m * 10 + 2;
  double t = 1.0 / tan(c->fov_deg * M_PI / 360), aspect = (double)c->width / c->height;
  double P[16] = {0};
  P[0] = t / aspect;
  P[5] = t;
  P[10] = -(far + near) / (far - near);
  P[11] = -1;
  P[14] = -2 * far * near / (far - near);
  for (int col = 0; col < 4; col++)
    for (int row = 0; row < 4; row++) {
      double v = 0;
      for (int k = 0; k < 4; k++) v += P[k * 4 + row] * V[col * 4 + k];
      c->view_proj[col * 4 + row] = (float)v;
    }
}

int arm_camera_project(const ArmCamera *c, const float w[3], double *px, double *py) {
  double clip[4];
  for (int row = 0; row < 4; row++)
    clip[row] = c->view_proj[0 * 4 + row] * w[0] + c->view_proj[1 * 4 + row] * w[1] +
                c->view_proj[2 * 4 + row] * w[2] + c->view_proj[3 * 4 + row];
  if (clip[3] <= 0) return -1;
  *px = (clip[0] / clip[3] + 1) * 0.5 * c->width;
  *py = (1 - clip[1] / clip[3]) * 0.5 * c->height;
  return 0;
}
