/* The model built from its parameters, its data and pressures, its view (model.h). */
#include "model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "joint.h"

#define ERR(...) (arm_fail(err, "", __VA_ARGS__), NULL)

/* the names users see: the planar arm's as the paper's (p1, p2; s1..sN, theta1..thetaN;
 * s, theta_deg; the tip's x and z), every other arm's by section and module */
static void build_view(ArmModel *m) {
  ArmView *v = &m->view;
  memset(v, 0, sizeof *v);
  int c = 0, r = 0;
  if (m->arm == ARM_ARM_PLANAR) {
    const ArmSectionModel *S = &m->sec[0];
    static const char *const stem[2] = {"s", "theta"};
    v->nstem = 2;
    for (int g = 0; g < 2; g++) snprintf(v->stem[g], sizeof v->stem[g], "%s", stem[g]);
    for (int g = 0; g < 2; g++)
      for (int i = 0; i < S->n; i++, c++) {
        v->coord[c].q = m->qadr[i] + g;
        snprintf(v->coord[c].name, sizeof v->coord[c].name, "%s%u", stem[g], (unsigned)(unsigned char)(i + 1));
        snprintf(v->coord[c].rate, sizeof v->coord[c].rate, "%sdot%u", stem[g], (unsigned)(unsigned char)(i + 1));
      }
    for (int i = 0; i < 2; i++) snprintf(v->pressure[i], sizeof v->pressure[i], "p%u", (unsigned char)(i + 1));
    v->ntip = 2, v->tip_axis[0] = 0, v->tip_axis[1] = 2;
    v->read[r++] = (ArmReadout){"s", ARM_READ_S, 0, 0};
    v->read[r++] = (ArmReadout){"theta_deg", ARM_READ_BEND_DEG, 0, 0};
  } else {
    static const char *const stem[3] = {"s", "bx", "by"};
    v->nstem = 3;
    for (int g = 0; g < 3; g++) snprintf(v->stem[g], sizeof v->stem[g], "%s", stem[g]);
    for (int j = 0; j < m->nsec; j++) {
      const ArmSectionModel *S = &m->sec[j];
      for (int i = 0; i < S->n; i++)
        for (int g = 0; g < 3; g++, c++) {
          const int k = S->first + i;
          v->coord[c].q = g < m->nv[k] ? m->qadr[k] + g : -1;
          /* j < 8, i < 200: the casts tell the compiler the names fit */
          const unsigned J = (unsigned char)(j + 1), I = (unsigned char)(i + 1);
          snprintf(v->coord[c].name, sizeof v->coord[c].name, "%s_%u_%u", stem[g], J, I);
          snprintf(v->coord[c].rate, sizeof v->coord[c].rate, "%sdot_%u_%u", stem[g], J, I);
        }
      for (int a = 0; a < S->actuators; a++)
        snprintf(v->pressure[S->p0 + a], sizeof v->pressure[0], "p_%u_%u", (unsigned char)(j + 1), (unsigned char)(a + 1));
      static const char *const shape[3] = {"s", "kappa", "phi_deg"};
      static const ArmReadKind kind[3] = {ARM_READ_S, ARM_READ_KAPPA, ARM_READ_PHI_DEG};
      for (int g = 0; g < 3; g++, r++) {
        snprintf(v->read[r].name, sizeof v->read[r].name, "%s_%u", shape[g], (unsigned)(unsigned char)(j + 1));
        v->read[r].kind = kind[g];
        v->read[r].section = j;
      }
    }
    v->ntip = 3;
    for (int i = 0; i < 3; i++) v->tip_axis[i] = i;
  }
  static const char *const axis[3] = {"tip_x", "tip_y", "tip_z"};
  for (int i = 0; i < v->ntip; i++, r++) {
    snprintf(v->read[r].name, sizeof v->read[r].name, "%s", axis[v->tip_axis[i]]);
    v->read[r].kind = ARM_READ_TIP;
    v->read[r].axis = v->tip_axis[i];
  }
  v->ncoord = c;
  v->nread = r;
}

ArmModel *arm_model_build(const ArmParams *p, ArmError *err) {
  ArmParams r = *p;
  if (arm_params_resolve(&r, err) != 0) return NULL;
  ArmModel *m = calloc(1, sizeof *m);
  if (!m) return ERR("model: out of memory");
  m->par = r;
  m->arm = r.arm;
  m->map = r.kinematics == ARM_KIN_PAPER ? ARM_MAP_STRAIGHT : ARM_MAP_ARC;
  m->follower = r.actuation == ARM_ACT_PAPER;
  memcpy(m->gravity, r.gravity_vector, sizeof m->gravity);
  m->pay_mass = r.payload_mass;
  m->pay_offset = r.payload_offset;
  memcpy(m->pay_inertia, r.payload_inertia, sizeof m->pay_inertia);
  m->payload = m->pay_mass != 0 || m->pay_inertia[0] != 0 || m->pay_inertia[1] != 0 || m->pay_inertia[2] != 0;
  m->contact = r.nobstacles > 0 || r.nobjects > 0;
  m->nobj = r.nobjects;
  for (int i = 0; i < m->nobj; i++) { /* solid sphere; capsule: cylinder and two hemispheres */
    const ArmObject *o = &r.objects[i];
    const double R = o->radius, L = o->length;
    if (o->type == ARM_OBJ_SPHERE) {
      m->obj_inertia[i][0] = m->obj_inertia[i][1] = m->obj_inertia[i][2] = 0.4 * o->mass * R * R;
    } else { /* by volume: the cylinder's share and the hemispheres' */
      const double vc = M_PI * R * R * L, vs = 4.0 / 3.0 * M_PI * R * R * R, mc = o->mass * vc / (vc + vs),
                   ms = o->mass - mc;
      m->obj_inertia[i][2] = 0.5 * mc * R * R + 0.4 * ms * R * R;
      m->obj_inertia[i][0] = m->obj_inertia[i][1] =
          mc * (R * R / 4 + L * L / 12) + ms * (0.4 * R * R + L * L / 4 + 3.0 * L * R / 8);
    }
  }
  /* the sections' modules one after the other; pressures section by section */
  int k = 0, np = 0, nq = 0, planar = 1;
  m->nsec = r.nsections;
  for (int j = 0; j < r.nsections; j++) {
    const ArmSectionParams *sp = &r.sections[j];
    ArmSectionModel *S = &m->sec[j];
    S->n = sp->modules;
    S->first = k;
    S->actuators = sp->actuators;
    S->planar = sp->actuators == 2;
    planar = planar && S->planar;
    S->p0 = np;
    S->radius = sp->actuator_radius;
    S->s0 = sp->rest_length / sp->modules;
    S->area = M_PI * sp->sleeve_diameter * sp->sleeve_diameter / 4;
    S->contact_radius = sp->contact_radius;
    S->contact_points = sp->contact_points;
    for (int a = 0; a < sp->actuators; a++) {
      S->cos_psi[a] = cos(sp->actuator_angles_deg[a] * M_PI / 180);
      S->sin_psi[a] = sin(sp->actuator_angles_deg[a] * M_PI / 180);
    }
    for (int i = 0; i < sp->modules; i++, k++) {
      m->section_of[k] = (unsigned char)j;
      m->qadr[k] = (short)nq;
      m->nv[k] = S->planar ? 2 : 3;
      nq += m->nv[k];
      m->mass[k] = sp->masses[i];
      m->inertia[k] = sp->inertias[i];
      m->damp[k] = sp->damping[i];
      m->bend_damp[k] = sp->bending_damping[i];
    }
    np += sp->actuators;
  }
  m->n = k;
  m->nq = nq;
  m->np = np;
  m->dim = planar ? 3 : 6;
  if (r.rotation == ARM_ROT_PAPER) { /* the rods' inertia on each bend rate alone */
    double suffix = 0;
    for (int i = m->n - 1; i >= 0; i--) {
      suffix += m->inertia[i];
      m->armature[i] = suffix;
      m->inertia[i] = 0;
    }
  }
  build_view(m);
  return m;
}

int arm_check_clear(const ArmModel *m, ArmData *d, const double *q, const char *what, ArmError *err) {
  const int n = arm_contacts(m, d, q, NULL, NULL, 0);
  if (n == 0) return 0;
  ArmContact *c = malloc(sizeof *c * (size_t)n);
  if (!c) return arm_fail(err, "obstacles", "obstacles: out of memory");
  arm_contacts(m, d, q, NULL, c, n);
  int worst = -1; /* the arm's deepest; an object resting on an obstacle is no overlap */
  for (int i = 0; i < n; i++)
    if (c[i].module >= 0 && (worst < 0 || c[i].depth > c[worst].depth)) worst = i;
  int rc = 0, sunk = -1; /* an object resting on an obstacle is in by its weight's m g / k:
                          * one deeper than ARM_OBJECT_SUNK_M is refused too */
  for (int i = 0; i < n; i++)
    if (c[i].module < 0 && c[i].depth > ARM_OBJECT_SUNK_M && (sunk < 0 || c[i].depth > c[sunk].depth)) sunk = i;
  if (worst >= 0) {
    const ArmContact *w = &c[worst];
    const int obj = w->object >= 0;
    rc = arm_fail(err, obj ? "objects" : "obstacles", "%s %d overlaps %s by %.3g mm (module %d); place it clear of the arm",
                  obj ? "object" : "obstacle", (obj ? w->object : w->obstacle) + 1, what, 1e3 * w->depth, w->module + 1);
  } else if (sunk >= 0) {
    rc = arm_fail(err, "objects", "object %d is %.3g mm inside obstacle %d (at most %g mm: resting on it); place it on the surface",
                  c[sunk].object + 1, 1e3 * c[sunk].depth, c[sunk].obstacle + 1, 1e3 * ARM_OBJECT_SUNK_M);
  }
  free(c);
  return rc;
}

void arm_model_free(ArmModel *m) { free(m); }

ArmData *arm_data_create(const ArmModel *m) {
  ArmData *d = calloc(1, sizeof *d);
  if (!d) return NULL;
  const size_t nq = (size_t)m->nq;
  /* one block: the bodies (doubles only), q, qd, mass matrix, force, work */
  const size_t nb = arm_chain_scratch(m) / sizeof(double);
  double *b = calloc(nb + 2 * nq + nq * nq + nq + 4 * nq + 6 * (size_t)m->nobj, sizeof *b);
  if (!b) { free(d); return NULL; }
  d->block = b;
  d->m = m;
  d->bodies = b; b += nb;
  d->q = b; b += nq;
  d->qd = b; b += nq;
  d->mass_matrix = b; b += nq * nq;
  d->force = b; b += nq;
  d->work = b; b += 4 * nq;
  d->obj_wrench = b;
  d->obj_state = d->obj;
  d->rtol = 1e-6;
  d->atol = 1e-9;
  arm_data_reset(d);
  return d;
}

void arm_data_free(ArmData *d) {
  if (!d) return;
  if (d->release) d->release(d);
  free(d->block);
  free(d);
}

void arm_rest_state(const ArmModel *m, double *q) {
  memset(q, 0, sizeof(double) * (size_t)m->nq);
  for (int k = 0; k < m->n; k++) q[m->qadr[k]] = m->sec[m->section_of[k]].s0;
}

void arm_data_reset(ArmData *d) {
  const ArmModel *m = d->m;
  arm_rest_state(m, d->q);
  memset(d->qd, 0, sizeof(double) * (size_t)m->nq);
  d->t = 0;
  for (int i = 0; i < m->np; i++) d->p[i] = d->p_cmd[i] = m->par.p_atm;
  memcpy(d->loads, m->par.loads, sizeof d->loads);
  d->nloads = m->par.nloads;
  memcpy(d->obstacles, m->par.obstacles, sizeof d->obstacles);
  d->nobstacles = m->par.nobstacles;
  arm_object_start(m, d->obj);
  d->dissipated = 0;
  d->steps = 0;
  d->failed = 0;
  d->error[0] = '\0';
  if (d->release) d->release(d); /* the integrator starts anew from this state */
}

void arm_pressure_name(const ArmModel *m, int i, char *out, size_t out_sz) {
  snprintf(out, out_sz, "%s", m->view.pressure[i]);
}

void arm_pressure_cmd_name(const ArmModel *m, int i, char *out, size_t out_sz) {
  const char *n = m->view.pressure[i];
  if (!strncmp(n, "p_", 2)) snprintf(out, out_sz, "p_cmd_%s", n + 2); /* p_J_A */
  else snprintf(out, out_sz, "%s_cmd", n);                           /* p1 */
}

int arm_check_pressure_vector(const ArmModel *m, const double *p, const char *prefix, ArmError *err) {
  for (int i = 0; i < m->np; i++) {
    if (p[i] >= m->par.p_min && p[i] <= m->par.p_max) continue; /* NaN falls through */
    char field[48];
    snprintf(field, sizeof field, "%s%s", prefix, m->view.pressure[i]);
    const char *names[1] = {field};
    return arm_params_check_pressures(&m->par, p + i, 1, names, err);
  }
  return 0;
}

int arm_data_set_pressure_vector(ArmData *d, const double *p, int np, ArmError *err) {
  const ArmModel *m = d->m;
  if (np != m->np)
    return arm_fail(err, "pressures", "pressures: %d values given, this arm has %d", np, m->np);
  if (arm_check_pressure_vector(m, p, "", err)) return -1;
  for (int i = 0; i < np; i++) {
    if (p[i] != d->p_cmd[i]) d->pressures_changed = 1;
    d->p_cmd[i] = p[i];
    if (m->par.supply == ARM_SUPPLY_IDEAL) d->p[i] = p[i]; /* in the chamber at once */
  }
  return 0;
}

int arm_data_set_loads(ArmData *d, const ArmLoad *loads, int n, ArmError *err) {
  if (arm_loads_check(&d->m->par, loads, n, "loads", err)) return -1;
  if (n != d->nloads || memcmp(loads, d->loads, sizeof *loads * (size_t)n)) d->pressures_changed = 1;
  memset(d->loads, 0, sizeof d->loads);
  if (n) memcpy(d->loads, loads, sizeof *loads * (size_t)n); /* loads may be NULL when n is 0 */
  d->nloads = n;
  return 0;
}

void arm_object_start(const ArmModel *m, double *obj) {
  memset(obj, 0, sizeof(double) * ARM_MAX_OBJECTS * ARM_OBJ_STATE);
  for (int i = 0; i < m->nobj; i++) { /* where the document places them, at rest */
    memcpy(obj + ARM_OBJ_STATE * i, m->par.objects[i].position, 3 * sizeof(double));
    memcpy(obj + ARM_OBJ_STATE * i + 3, m->par.objects[i].orientation, 4 * sizeof(double));
  }
}

int arm_object_poses(const ArmData *d, double *pose) {
  for (int i = 0; i < d->m->nobj; i++) memcpy(pose + 7 * i, d->obj + ARM_OBJ_STATE * i, 7 * sizeof(double));
  return d->m->nobj;
}

/* the arm's deepest overlap of each obstacle at q (m, 0 where clear), and its module;
 * and the deepest of an object into an obstacle, in *sunk (m) with the pair */
static int deepest_overlaps(const ArmModel *m, ArmData *d, const double *q, double *depth, int *module, double *sunk,
                            int *sunk_object, int *sunk_obstacle) {
  for (int b = 0; b < ARM_MAX_OBSTACLES; b++) depth[b] = 0, module[b] = 0;
  *sunk = 0, *sunk_object = *sunk_obstacle = 0;
  const int n = arm_contacts(m, d, q, NULL, NULL, 0);
  if (n == 0) return 0;
  ArmContact *c = malloc(sizeof *c * (size_t)n);
  if (!c) return -1;
  arm_contacts(m, d, q, NULL, c, n);
  for (int i = 0; i < n; i++) {
    if (c[i].module >= 0 && c[i].obstacle >= 0 && c[i].depth > depth[c[i].obstacle])
      depth[c[i].obstacle] = c[i].depth, module[c[i].obstacle] = c[i].module;
    if (c[i].module < 0 && c[i].depth > *sunk) *sunk = c[i].depth, *sunk_object = c[i].object, *sunk_obstacle = c[i].obstacle;
  }
  free(c);
  return 0;
}

int arm_data_set_obstacles(ArmData *d, const ArmObstacle *obstacles, int n, ArmError *err) {
  if (n < 0 || n > ARM_MAX_OBSTACLES)
    return arm_fail(err, "obstacles", "obstacles: %d given, at most %d", n, ARM_MAX_OBSTACLES);
  /* the arm pressing on an obstacle is inside it by its spring's depth: an obstacle is
   * refused only where the arm, as it is now, would be deeper inside it than it was in
   * the one it replaces (a new one: deeper than 0) */
  double was[ARM_MAX_OBSTACLES], now[ARM_MAX_OBSTACLES];
  int mod_was[ARM_MAX_OBSTACLES], mod_now[ARM_MAX_OBSTACLES];
  ArmObstacle keep[ARM_MAX_OBSTACLES];
  const int nkeep = d->nobstacles;
  memcpy(keep, d->obstacles, sizeof keep);
  double sunk_was, sunk_now;
  int so, sb;
  if (deepest_overlaps(d->m, d, d->q, was, mod_was, &sunk_was, &so, &sb))
    return arm_fail(err, "obstacles", "obstacles: out of memory");
  for (int b = nkeep; b < ARM_MAX_OBSTACLES; b++) was[b] = 0;
  memset(d->obstacles, 0, sizeof d->obstacles);
  if (n) memcpy(d->obstacles, obstacles, sizeof *obstacles * (size_t)n);
  d->nobstacles = n;
  int bad = deepest_overlaps(d->m, d, d->q, now, mod_now, &sunk_now, &so, &sb) ? -2 : -1;
  for (int b = 0; b < n && bad == -1; b++)
    if (now[b] > was[b] * (1 + 1e-9) + 1e-12) bad = b;
  if (bad == -1 && sunk_now > ARM_OBJECT_SUNK_M && sunk_now > sunk_was * (1 + 1e-9)) bad = -3; /* into an object */
  if (bad != -1) { /* refused: as it was */
    memcpy(d->obstacles, keep, sizeof keep);
    d->nobstacles = nkeep;
    if (bad == -2) return arm_fail(err, "obstacles", "obstacles: out of memory");
    if (bad == -3)
      return arm_fail(err, "obstacles", "obstacle %d is %.3g mm into object %d (at most %g mm: the object resting on it)",
                      sb + 1, 1e3 * sunk_now, so + 1, 1e3 * ARM_OBJECT_SUNK_M);
    return arm_fail(err, "obstacles", "obstacle %d overlaps the arm by %.3g mm (module %d); place it clear of the arm",
                    bad + 1, 1e3 * now[bad], mod_now[bad] + 1);
  }
  d->pressures_changed = 1; /* the integrator restarts with the new world */
  return 0;
}

int arm_data_set_pressures(ArmData *d, double p1, double p2, ArmError *err) {
  const double v[2] = {p1, p2};
  return arm_data_set_pressure_vector(d, v, 2, err);
}

void arm_q_to_view(const ArmModel *m, const double *q, double *view) {
  for (int u = 0; u < m->view.ncoord; u++) view[u] = m->view.coord[u].q >= 0 ? q[m->view.coord[u].q] : 0;
}

int arm_q_from_view(const ArmModel *m, const double *view, int n, const char *field, double *q,
                    ArmError *err) {
  const ArmView *v = &m->view;
  if (n != v->ncoord)
    return arm_fail(err, field, "%s: %d values given, this arm has %d (%s..%s)", field, n, v->ncoord,
                    v->coord[0].name, v->coord[v->ncoord - 1].name);
  for (int u = 0; u < n; u++) {
    if (v->coord[u].q >= 0) q[v->coord[u].q] = view[u];
    else if (view[u] != 0)
      return arm_fail(err, field, "%s: %s is %g, but a two-actuator section bends in its x-z plane (by held at 0)",
                      field, v->coord[u].name, view[u]);
  }
  return 0;
}

static void matvec(const double *R, const double *x, double *y) {
  for (int i = 0; i < 3; i++) y[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2];
}
static void matmul(const double *A, const double *B, double *C) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

void arm_module_point(const ArmModel *m, const double *q, int k, const double *base_P,
                      const double *base_R, double f, double ox, double oy, double *out,
                      double *R_out) {
  double lp[3], lR[9];
  arm_joint_point(m->map, m->nv[k], q + m->qadr[k], f, lp, lR);
  const double local[3] = {lp[0] + lR[0] * ox + lR[1] * oy, lp[1] + lR[3] * ox + lR[4] * oy,
                           lp[2] + lR[6] * ox + lR[7] * oy};
  double w[3];
  matvec(base_R, local, w);
  for (int i = 0; i < 3; i++) out[i] = base_P[i] + w[i];
  if (R_out) matmul(base_R, lR, R_out);
}

void arm_module_points(const ArmModel *m, const double *q, int k, const double *base_P,
                       const double *base_R, double f, const double *ox, int n, double *out) {
  double lp[3], lR[9];
  arm_joint_point(m->map, m->nv[k], q + m->qadr[k], f, lp, lR);
  for (int j = 0; j < n; j++) { /* arm_module_point's arithmetic, oy = 0 */
    const double oy = 0;
    const double local[3] = {lp[0] + lR[0] * ox[j] + lR[1] * oy, lp[1] + lR[3] * ox[j] + lR[4] * oy,
                             lp[2] + lR[6] * ox[j] + lR[7] * oy};
    double w[3];
    matvec(base_R, local, w);
    for (int i = 0; i < 3; i++) out[3 * j + i] = base_P[i] + w[i];
  }
}

void arm_section_shapes(const ArmModel *m, const double *q, ArmSectionShape *out) {
  double P[3] = {0, 0, 0}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    double s = 0, bx = 0, by = 0;
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i;
      const double *qk = q + m->qadr[k];
      double tip[3], Rt[9];
      arm_module_point(m, q, k, P, R, 1, 0, 0, tip, Rt);
      memcpy(P, tip, sizeof P);
      memcpy(R, Rt, sizeof R);
      s += qk[0];
      bx += qk[1];
      by += m->nv[k] > 2 ? qk[2] : 0;
    }
    ArmSectionShape *o = &out[j];
    o->s = s;
    o->theta = hypot(bx, by);
    o->phi = atan2(by, bx);
    o->kappa = o->theta / s;
    o->bend = bx;
    o->shown_bend = S->planar ? bx : o->theta;
    memcpy(o->tip, P, sizeof P);
  }
}

ArmShape arm_shape(const ArmModel *m, const double *q) {
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, sh);
  ArmShape a = {0, 0, {sh[m->nsec - 1].tip[0], sh[m->nsec - 1].tip[2]}};
  for (int j = 0; j < m->nsec; j++) {
    a.s += sh[j].s;
    a.theta += sh[j].bend;
  }
  return a;
}

void arm_readouts(const ArmModel *m, const double *q, double *out) {
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, sh);
  for (int r = 0; r < m->view.nread; r++) {
    const ArmReadout *rd = &m->view.read[r];
    const ArmSectionShape *s = &sh[rd->section];
    switch (rd->kind) {
    case ARM_READ_S: out[r] = s->s; break;
    case ARM_READ_BEND_DEG: out[r] = s->bend * 180.0 / M_PI; break;
    case ARM_READ_KAPPA: out[r] = s->kappa; break;
    case ARM_READ_PHI_DEG: out[r] = s->phi * 180.0 / M_PI; break;
    case ARM_READ_TIP: out[r] = sh[m->nsec - 1].tip[rd->axis]; break;
    }
  }
}
