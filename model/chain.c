/* The algorithms over the chain (chain.h): kinematics, RNEA, the articulated bodies,
 * composite inertias, energies. Each module's map comes from joint.h; the bodies'
 * scratch is an array of ArmBody in the data. */
#include "chain.h"

#include <math.h>
#include <string.h>

#include "contact.h"
#include "joint.h"

/* --- small vector algebra --- */
static void cross(const double *a, const double *b, double *c) {
  const double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  c[0] = x; c[1] = y; c[2] = z;
}
static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void matvec(const double *R, const double *x, double *y) {
  const double a = R[0] * x[0] + R[1] * x[1] + R[2] * x[2], b = R[3] * x[0] + R[4] * x[1] + R[5] * x[2],
               c = R[6] * x[0] + R[7] * x[1] + R[8] * x[2];
  y[0] = a; y[1] = b; y[2] = c;
}
static void matmul(const double *A, const double *B, double *C) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}
/* the plate's inertia in the base frame, R diag(I, I, 2I) R^T x */
static void plate_inertia(const double *R, double I, const double *x, double *y) {
  double b[3] = {R[0] * x[0] + R[3] * x[1] + R[6] * x[2], R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
                 R[2] * x[0] + R[5] * x[1] + R[8] * x[2]};
  b[0] *= I; b[1] *= I; b[2] *= 2 * I;
  matvec(R, b, y);
}

/* The payload on the last body (ArmModel.pay_*): its centre's offset from the tip
 * e = d r3, the centre c = P + e (m, base frame), and its inertia about c in the base
 * frame, R diag(I) R^T (row major) */
typedef struct Payload {
  double e[3], c[3], J[9];
} Payload;
static void payload_at(const ArmModel *m, const ArmBody *b, Payload *pl) {
  const double *R = b->R, d = m->pay_offset, *I = m->pay_inertia;
  for (int i = 0; i < 3; i++) {
    pl->e[i] = d * R[3 * i + 2];
    pl->c[i] = b->P[i] + pl->e[i];
    for (int j = 0; j < 3; j++)
      pl->J[3 * i + j] = R[3 * i] * I[0] * R[3 * j] + R[3 * i + 1] * I[1] * R[3 * j + 1] + R[3 * i + 2] * I[2] * R[3 * j + 2];
  }
}
/* whether body k carries the payload */
static int has_payload(const ArmModel *m, int k) { return m->payload && k == m->n - 1; }

size_t arm_chain_scratch(const ArmModel *m) { return (size_t)m->n * sizeof(ArmBody); }

static ArmBody *bodies(ArmData *d) { return d->bodies; }

/* the bodies at (q, qd) (qd NULL: at rest), the base still: what the mass matrix, the
 * energies and the frames read */
static ArmBody *bodies_at(const ArmModel *m, ArmData *d, const double *q, const double *qd) {
  static const double still[3] = {0, 0, 0};
  arm_kinematics(m, d, q, qd, NULL, still);
  return bodies(d);
}

/* the base's acceleration for the gravity-including recursions: the base accelerates
 * up, against gravity */
static void base_up(const ArmModel *m, double *a) {
  for (int i = 0; i < 3; i++) a[i] = -m->gravity[i];
}

/* a pass's per-module work, inlined into a call with its coordinate count a constant */
#define ARM_ALWAYS_INLINE static inline __attribute__((always_inline))

/* --- the passes over spatial vectors of D components: D = 6, or D = 3 for an arm in its
 * x-z plane, whose vectors' other components are 0 (planar vectors: omega_y, v_x, v_z,
 * components 1, 3, 5 of the six) --- */
static void spatial_accel(const ArmBody *b, double *A);
static void velocity_force(const ArmModel *m, int k, const ArmBody *b, double *pA);
static int cholesky_small(int n, const double *D, double *X, int nc);
/* a module's share of the factored M + B (arm_mass_factor); D components used of 6 */
typedef struct ArmFactorBody {
  double S[3][6], U[6][3], DU[3][6], Dinv[9];
} ArmFactorBody;
#define D 6
#include "chain_dim.h"
#undef D
#define D 3
#include "chain_dim.h"
#undef D

void arm_kinematics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                    const double *qdd, const double *a_base) {
  if (m->dim == 3) kinematics_3(m, bodies(d), q, qd, qdd, a_base);
  else kinematics_6(m, bodies(d), q, qd, qdd, a_base);
}

/* --- forces --- */

/* the actuators' springs, pressure work and dampers and the bending dampers, local to
 * each module and linear in its q: L_a = s - r (bx cos psi_a + by sin psi_a); adds the
 * chosen parts to f */
static void module_forces(const ArmModel *m, const double *q, const double *qd, const double *p,
                          int parts, double *f) {
  const int pressure = (parts & ARM_F_PRESSURE) && !m->follower;
  const int springs = parts & ARM_F_SPRINGS, dampers = (parts & ARM_F_DAMPERS) && qd;
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    double kk[ARM_MAX_ACTUATORS], F[ARM_MAX_ACTUATORS];
    for (int a = 0; a < S->actuators; a++) {
      kk[a] = S->n * arm_law_stiffness(&m->par, p[S->p0 + a]);
      F[a] = arm_law_force(&m->par, S->area, p[S->p0 + a]);
    }
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i, o = m->qadr[k], nv = m->nv[k];
      const double *qk = q + o, *qdk = qd ? qd + o : NULL;
      const double c = m->damp[k], by = nv > 2 ? qk[2] : 0, byd = nv > 2 && qd ? qdk[2] : 0;
      double f0 = 0, f1 = 0, f2 = 0;
      for (int a = 0; a < S->actuators; a++) {
        const double gx = -S->radius * S->cos_psi[a], gy = -S->radius * S->sin_psi[a];
        double t = pressure ? F[a] : 0;
        if (springs) t -= kk[a] * (qk[0] + gx * qk[1] + gy * by - S->s0);
        if (dampers) t -= c * (qdk[0] + gx * qdk[1] + gy * byd);
        f0 += t;
        f1 += t * gx;
        f2 += t * gy;
      }
      if (dampers) {
        f1 -= m->bend_damp[k] * qdk[1];
        f2 -= m->bend_damp[k] * byd;
      }
      f[o] += f0;
      f[o + 1] += f1;
      if (nv > 2) f[o + 2] += f2;
    }
  }
}

/* actuation paper: each module's pressure forces as a load on its body (after the
 * kinematics): sum_a F_a along its base axis at its tip, and the torque of each force
 * about the centerline, sum_a r F_a (sin psi_a, -cos psi_a, 0) in the base frame */
static void follower_loads(const ArmModel *m, ArmBody *B, const double *p) {
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    double Ft = 0, tl[3] = {0, 0, 0};
    for (int a = 0; a < S->actuators; a++) {
      const double F = arm_law_force(&m->par, S->area, p[S->p0 + a]);
      Ft += F;
      tl[0] += S->radius * F * S->sin_psi[a];
      tl[1] -= S->radius * F * S->cos_psi[a];
    }
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i;
      ArmBody *b = &B[k];
      static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      const double *Rb = k ? B[k - 1].R : I3; /* the module's base frame */
      double f[3] = {Ft * b->zb[0], Ft * b->zb[1], Ft * b->zb[2]}, tau[3], pf[3];
      matvec(Rb, tl, tau);
      cross(b->P, f, pf);
      for (int c = 0; c < 3; c++) {
        b->fext[c] = pf[c] + tau[c];
        b->fext[3 + c] = f[c];
      }
    }
  }
}

/* the data's loads onto their bodies (after the kinematics): each a force at its
 * module's tip and a torque, in the base frame or turned by the tip's frame (local), as
 * a moment about the origin and a force */
static void external_loads(const ArmModel *m, const ArmData *d, ArmBody *B) {
  for (int i = 0; i < d->nloads; i++) {
    const ArmLoad *l = &d->loads[i];
    ArmBody *b = &B[l->module ? l->module - 1 : m->n - 1];
    double f[3], tau[3], pf[3];
    if (l->local) {
      matvec(b->R, l->force, f);
      matvec(b->R, l->torque, tau);
    } else {
      memcpy(f, l->force, sizeof f);
      memcpy(tau, l->torque, sizeof tau);
    }
    cross(b->P, f, pf);
    for (int c = 0; c < 3; c++) {
      b->fext[c] += pf[c] + tau[c];
      b->fext[3 + c] += f[c];
    }
  }
}

/* --- contact --- */

/* the data's obstacles (a session may move them) or objects are placed: the pass runs */
static int has_contact(const ArmData *d) { return d->nobstacles > 0 || d->m->nobj > 0; }

/* what a contact pass reports, each part optional (NULL) */
typedef struct ContactSink {
  ArmContact *out;           /* the first max contacts */
  int max;
  double *energy;            /* += 1/2 k depth^2, J */
  double *section_force;     /* += the force on each section, N (3 per section) */
  double *first;             /* += the wrench of the forces on the first module's points
                              * (moment about the origin, N m; force, N): on no body */
} ContactSink;

/* The free objects as the arm's points see them: each one's shape as an obstacle where
 * it is now (objects.c), from the data's object state */
static int object_shapes(const ArmModel *m, const ArmData *d, ArmObstacle *shape) {
  for (int i = 0; i < m->nobj; i++) arm_object_shape(m, i, d->obj_state + ARM_OBJ_STATE * i, &shape[i]);
  return m->nobj;
}

/* The contact pass after the kinematics: every sample point x of every module's
 * centreline against every obstacle and object; where the tube of contact_radius is
 * inside by depth > 0, contact.h's law gives the force F on the arm (qd NULL: the
 * springs alone). x = P_{k-1} + R_{k-1} p(f q_k) moves with its parent's frame and with
 * q_k, so F is a load on body k-1 at x (none on the fixed base) plus f Jp(f q_k)^T
 * R_{k-1}^T F on q_k (tau_c). An object takes -F at the point between the surfaces (the
 * data's obj_wrench, force and moment about its centre). Adds to the bodies' fext, sets
 * their tau_c; returns the contacts' count. */
static int contact_pass(const ArmModel *m, const ArmData *d, ArmBody *B, const double *q, const double *qd,
                        const ContactSink *sink) {
  static const double zero[3] = {0, 0, 0}, one[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const ArmParams *par = &m->par;
  ArmObstacle shape[ARM_MAX_OBSTACLES + ARM_MAX_OBJECTS]; /* the obstacles, then the objects */
  const int nobst = d->nobstacles;
  memcpy(shape, d->obstacles, sizeof *shape * (size_t)nobst);
  const int nshape = nobst + object_shapes(m, d, shape + nobst);
  int count = 0;
  for (int k = 0; k < m->n; k++) memset(B[k].tau_c, 0, sizeof B[k].tau_c);
  if (m->nobj) memset(d->obj_wrench, 0, sizeof(double) * 6 * (size_t)m->nobj);
  for (int k = 0; k < m->n; k++) {
    const ArmSectionModel *S = &m->sec[m->section_of[k]];
    const int nv = m->nv[k], o = m->qadr[k];
    const double *P0 = k ? B[k - 1].P : zero, *R0 = k ? B[k - 1].R : one;
    const double *w0 = k ? B[k - 1].w : zero, *v0 = k ? B[k - 1].v : zero;
    /* A quick bound first: the module's points lie on an arc from P0 to P1 (straight: a
     * segment along the base axis) within sag = s theta / 8 of its chord, so a plane is no
     * nearer than the nearer end less sag, anything else than the chord's midpoint less
     * half the chord and sag; a module farther than contact_radius from every shape by
     * these is skipped */
    double P1[3], mid[3];
    const double s = fabs(q[o]), th = nv > 2 ? hypot(q[o + 1], q[o + 2]) : fabs(q[o + 1]);
    const double sag = m->map == ARM_MAP_STRAIGHT ? 0 : th <= M_PI ? s * th / 8 : s;
    for (int c = 0; c < 3; c++)
      P1[c] = m->map == ARM_MAP_STRAIGHT ? P0[c] + s * R0[3 * c + 2] : B[k].P[c], mid[c] = 0.5 * (P0[c] + P1[c]);
    const double half = 0.5 * sqrt((P1[0] - P0[0]) * (P1[0] - P0[0]) + (P1[1] - P0[1]) * (P1[1] - P0[1]) +
                                   (P1[2] - P0[2]) * (P1[2] - P0[2]));
    int near = 0;
    for (int b = 0; b < nshape && !near; b++) {
      const ArmObstacle *ob = &shape[b];
      double n[3];
      const double lower = ob->type == ARM_OBST_PLANE
                               ? fmin(contact_obstacle_distance(ob, P0, n, NULL), contact_obstacle_distance(ob, P1, n, NULL)) - sag
                               : contact_obstacle_distance(ob, mid, n, NULL) - half - sag;
      near = lower < S->contact_radius;
    }
    if (!near) continue;
    for (int i = 1; i <= S->contact_points; i++) {
      const double f = (double)i / S->contact_points;
      double qf[3] = {0, 0, 0}, x[3], r[3], v[3] = {0, 0, 0}, dpl[3] = {0, 0, 0}, t1[3];
      for (int c = 0; c < nv; c++) qf[c] = f * q[o + c];
      double Jp[9], pl[3];
      arm_joint_position(m->map, nv, qf, pl, Jp);
      matvec(R0, pl, r);
      for (int c = 0; c < 3; c++) x[c] = P0[c] + r[c];
      if (qd) { /* v = v_{k-1} + w_{k-1} x r + R_{k-1} f Jp qd_k */
        for (int a = 0; a < 3; a++)
          for (int c = 0; c < nv; c++) dpl[a] += f * Jp[3 * a + c] * qd[o + c];
        matvec(R0, dpl, v);
        cross(w0, r, t1);
        for (int c = 0; c < 3; c++) v[c] += v0[c] + t1[c];
      }
      for (int b = 0; b < nshape; b++) {
        double n[3];
        const double depth = S->contact_radius - contact_obstacle_distance(&shape[b], x, n, NULL);
        if (!(depth > 0)) continue;
        const int obj = b - nobst; /* >= 0: an object */
        double vrel[3], pc[3], ro[3] = {0, 0, 0}, F[3], ft[3], Fl[3], xF[3];
        memcpy(vrel, v, sizeof vrel);
        if (obj >= 0) { /* less the object's point between the surfaces: v_o + w_o x (pc - c_o) */
          const double *z = d->obj_state + ARM_OBJ_STATE * obj;
          for (int c = 0; c < 3; c++) pc[c] = x[c] - n[c] * (S->contact_radius - 0.5 * depth), ro[c] = pc[c] - z[c];
          cross(z + 10, ro, t1);
          if (qd)
            for (int c = 0; c < 3; c++) vrel[c] -= z[7 + c] + t1[c];
        }
        const double fn = contact_law(par, depth, n, qd ? vrel : NULL, F, ft, d->contact_power); /* the integrator's, or NULL */
        if (sink && sink->energy) *sink->energy += 0.5 * par->contact_stiffness * depth * depth;
        if (obj >= 0) { /* the reaction on the object */
          double *w = d->obj_wrench + 6 * obj;
          cross(ro, F, t1);
          for (int c = 0; c < 3; c++) w[c] -= F[c], w[3 + c] -= t1[c];
        }
        cross(x, F, xF);
        if (k > 0)
          for (int c = 0; c < 3; c++) B[k - 1].fext[c] += xF[c], B[k - 1].fext[3 + c] += F[c];
        else if (sink && sink->first)
          for (int c = 0; c < 3; c++) sink->first[c] += xF[c], sink->first[3 + c] += F[c];
        /* R_{k-1}^T F, then f Jp^T of it */
        Fl[0] = R0[0] * F[0] + R0[3] * F[1] + R0[6] * F[2];
        Fl[1] = R0[1] * F[0] + R0[4] * F[1] + R0[7] * F[2];
        Fl[2] = R0[2] * F[0] + R0[5] * F[1] + R0[8] * F[2];
        for (int c = 0; c < nv; c++) B[k].tau_c[c] += f * (Jp[c] * Fl[0] + Jp[3 + c] * Fl[1] + Jp[6 + c] * Fl[2]);
        if (sink && sink->section_force)
          for (int c = 0; c < 3; c++) sink->section_force[3 * m->section_of[k] + c] += F[c];
        if (sink && sink->out && count < sink->max) {
          ArmContact *e = &sink->out[count];
          e->module = k, e->obstacle = obj >= 0 ? -1 : b, e->object = obj >= 0 ? obj : -1;
          e->f = f, e->depth = depth, e->fn = fn;
          memcpy(e->x, x, sizeof e->x);
          memcpy(e->v, vrel, sizeof e->v);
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

/* the bodies' loads for these parts: the pressure forces under actuation paper, the
 * data's loads, the contacts (their own-coordinate part in tau_c; qd for their dampers
 * and friction); 1 when there are any */
static int body_loads(const ArmModel *m, const ArmData *d, ArmBody *B, const double *q, const double *qd,
                      const double *p, int parts) {
  const int follower = m->follower && (parts & ARM_F_PRESSURE), ext = (parts & ARM_F_LOADS) && d->nloads > 0;
  const int contact = (parts & ARM_F_CONTACT) && has_contact(d);
  if (follower) follower_loads(m, B, p);
  else if (ext || contact)
    for (int k = 0; k < m->n; k++) memset(B[k].fext, 0, sizeof B[k].fext);
  if (ext) external_loads(m, d, B);
  if (contact) contact_pass(m, d, B, q, qd, NULL);
  return follower || ext || contact;
}

/* RNEA's backward pass after the kinematics: the generalized forces of the bodies'
 * inertial forces m a and moments J alpha + w x J w (bodies = 1) less their loads
 * (loads = 1), into each body's tau */
static void backward(const ArmModel *m, ArmBody *B, int inertia, int loads, double *root) {
  double F[3] = {0, 0, 0}, N[3] = {0, 0, 0};
  for (int k = m->n - 1; k >= 0; k--) {
    ArmBody *b = &B[k];
    if (inertia) {
      const double mk = m->mass[k], Ik = m->inertia[k];
      double f[3], Iw[3], Ia[3], t[3], pf[3];
      for (int i = 0; i < 3; i++) f[i] = mk * b->a[i];
      plate_inertia(b->R, Ik, b->w, Iw);
      plate_inertia(b->R, Ik, b->al, Ia);
      cross(b->w, Iw, t);
      cross(b->P, f, pf);
      for (int i = 0; i < 3; i++) {
        F[i] += f[i];
        N[i] += pf[i] + Ia[i] + t[i];
      }
      if (has_payload(m, k)) { /* its centre's acceleration a + alpha x e + w x (w x e) */
        Payload pl;
        payload_at(m, b, &pl);
        double ac[3], we[3], t1[3];
        cross(b->al, pl.e, t1);
        cross(b->w, pl.e, we);
        cross(b->w, we, ac);
        for (int i = 0; i < 3; i++) f[i] = m->pay_mass * (b->a[i] + t1[i] + ac[i]);
        matvec(pl.J, b->al, Ia);
        matvec(pl.J, b->w, Iw);
        cross(b->w, Iw, t);
        cross(pl.c, f, pf);
        for (int i = 0; i < 3; i++) {
          F[i] += f[i];
          N[i] += pf[i] + Ia[i] + t[i];
        }
      }
    }
    if (loads)
      for (int i = 0; i < 3; i++) {
        N[i] -= b->fext[i];
        F[i] -= b->fext[3 + i];
      }
    for (int c = 0; c < m->nv[k]; c++) b->tau[c] = dot(b->S[c] + 3, F) + dot(b->S[c], N);
  }
  if (root)
    for (int i = 0; i < 3; i++) root[i] = N[i], root[3 + i] = F[i];
}

void arm_forces(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                const double *qdd, const double *p, int parts, double *f) {
  ArmBody *B = bodies(d);
  const int inertia = parts & ARM_F_BODIES, contact = (parts & ARM_F_CONTACT) && has_contact(d);
  const int loads = (m->follower && (parts & ARM_F_PRESSURE)) || ((parts & ARM_F_LOADS) && d->nloads > 0) || contact;
  memset(f, 0, sizeof(double) * (size_t)m->nq);
  if (inertia || loads) {
    double g[3] = {0, 0, 0};
    if (inertia) base_up(m, g);
    arm_kinematics(m, d, q, inertia || contact ? qd : NULL, inertia ? qdd : NULL, g);
    body_loads(m, d, B, q, qd, p, parts);
    backward(m, B, inertia, loads, NULL);
    for (int k = 0; k < m->n; k++)
      for (int c = 0; c < m->nv[k]; c++) f[m->qadr[k] + c] = -B[k].tau[c] + (contact ? B[k].tau_c[c] : 0);
    if (inertia && qdd) /* the armature's share of M qdd */
      for (int k = 0; k < m->n; k++)
        for (int c = 1; c < m->nv[k]; c++) f[m->qadr[k] + c] -= m->armature[k] * qdd[m->qadr[k] + c];
  }
  module_forces(m, q, qd, p, parts, f);
}

void arm_inverse_dynamics(const ArmModel *m, ArmData *d, const double *q, const double *qd,
                          const double *qdd, const double *p, double *r) {
  arm_forces(m, d, q, qd, qdd, p, ARM_F_ALL, r);
  for (int i = 0; i < m->nq; i++) r[i] = -r[i];
}

void arm_static_residual(const ArmModel *m, ArmData *d, const double *q, const double *p,
                         double *res) {
  arm_forces(m, d, q, NULL, NULL, p, ARM_F_PRESSURE | ARM_F_SPRINGS | ARM_F_BODIES | ARM_F_LOADS | ARM_F_CONTACT, res);
}

void arm_potential_gradient(const ArmModel *m, ArmData *d, const double *q, const double *p,
                            double *dV) {
  arm_forces(m, d, q, NULL, NULL, p, ARM_F_SPRINGS | ARM_F_BODIES, dV);
  for (int i = 0; i < m->nq; i++) dV[i] = -dV[i];
}

/* --- the articulated bodies --- */

/* a body's spatial acceleration (alpha, a_O) from its tip acceleration a, alpha, velocity
 * v and omega: a_O = d/dt (v - omega x P) = a - alpha x P - omega x v */
static void spatial_accel(const ArmBody *b, double *A) {
  double t1[3], t2[3];
  cross(b->al, b->P, t1);
  cross(b->w, b->v, t2);
  for (int i = 0; i < 3; i++) {
    A[i] = b->al[i];
    A[3 + i] = b->a[i] - t1[i] - t2[i];
  }
}

/* the velocity-product force v x* (I v) of a body: with h = m v_tip, L = J w + P x h,
 * v x* (L, h) = (w x L + v_O x h, w x h) */
static void velocity_force(const ArmModel *m, int k, const ArmBody *b, double *pA) {
  const double mk = m->mass[k], *P = b->P, *w = b->w;
  double h[3], L[3], vO[3], t1[3], t2[3];
  for (int i = 0; i < 3; i++) h[i] = mk * b->v[i];
  plate_inertia(b->R, m->inertia[k], w, L);
  cross(P, h, t1);
  for (int i = 0; i < 3; i++) L[i] += t1[i];
  cross(w, P, t1);
  for (int i = 0; i < 3; i++) vO[i] = b->v[i] - t1[i];
  cross(w, L, t1);
  cross(vO, h, t2);
  for (int i = 0; i < 3; i++) pA[i] = t1[i] + t2[i];
  cross(w, h, t1);
  for (int i = 0; i < 3; i++) pA[3 + i] = t1[i];
  if (!has_payload(m, k)) return;
  /* the payload's: h = m_p v_c, v_c = v + w x e, L = J w + c x h; the same v_O */
  Payload pl;
  payload_at(m, b, &pl);
  cross(w, pl.e, t1);
  for (int i = 0; i < 3; i++) h[i] = m->pay_mass * (b->v[i] + t1[i]);
  matvec(pl.J, w, L);
  cross(pl.c, h, t1);
  for (int i = 0; i < 3; i++) L[i] += t1[i];
  double vh[3];
  cross(w, L, t1);
  cross(vO, h, vh);
  for (int i = 0; i < 3; i++) pA[i] += t1[i] + vh[i];
  cross(w, h, t1);
  for (int i = 0; i < 3; i++) pA[3 + i] += t1[i];
}

/* X (n rows of nc) := D^-1 X for a symmetric positive definite n x n D (row major, 3
 * columns), n = 2 or 3; -1 when it is not. It runs once per module per right-hand side,
 * so with one division per pivot, not per entry: n = 2 by the adjugate over the
 * determinant (D's leading entry and determinant positive: positive definite), n = 3
 * by its Cholesky factor's reciprocal pivots. */
static int cholesky_small(int n, const double *D, double *X, int nc) {
  if (n == 2) {
    const double d00 = D[0], d01 = D[1], d11 = D[4], det = d00 * d11 - d01 * d01;
    if (!(d00 > 0) || !(det > 0)) return -1;
    const double inv = 1 / det;
    for (int j = 0; j < nc; j++) {
      const double x0 = X[j], x1 = X[nc + j];
      X[j] = (d11 * x0 - d01 * x1) * inv;
      X[nc + j] = (d00 * x1 - d01 * x0) * inv;
    }
    return 0;
  }
  const double l00 = D[0];
  if (!(l00 > 0)) return -1;
  const double a = sqrt(l00), ia = 1 / a, b = D[3] * ia;
  const double d2 = D[4] - b * b;
  if (!(d2 > 0)) return -1;
  const double d = sqrt(d2), id = 1 / d;
  const double c = D[6] * ia, e = (D[7] - c * b) * id;
  const double f2 = D[8] - c * c - e * e;
  if (!(f2 > 0)) return -1;
  const double iff = 1 / sqrt(f2);
  for (int j = 0; j < nc; j++) { /* L y = x, then L^T z = y */
    const double y0 = X[j] * ia, y1 = (X[nc + j] - b * y0) * id, y2 = (X[2 * nc + j] - c * y0 - e * y1) * iff;
    const double z2 = y2 * iff, z1 = (y1 - e * z2) * id, z0 = (y0 - b * z1 - c * z2) * ia;
    X[j] = z0;
    X[nc + j] = z1;
    X[2 * nc + j] = z2;
  }
  return 0;
}


int arm_accel(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *p,
              double *qdd) {
  ArmBody *B = bodies(d);
  double g[3];
  base_up(m, g);
  arm_kinematics(m, d, q, qd, NULL, g);
  const int loads = body_loads(m, d, B, q, qd, p, ARM_F_PRESSURE | ARM_F_LOADS | ARM_F_CONTACT);
  memset(qdd, 0, sizeof(double) * (size_t)m->nq);
  module_forces(m, q, qd, p, ARM_F_PRESSURE | ARM_F_SPRINGS | ARM_F_DAMPERS, qdd);
  if (has_contact(d))
    for (int k = 0; k < m->n; k++)
      for (int c = 0; c < m->nv[k]; c++) qdd[m->qadr[k] + c] += B[k].tau_c[c];
  return m->dim == 3 ? articulated_3(m, B, g, qdd, loads, qdd) : articulated_6(m, B, g, qdd, loads, qdd);
}

/* --- composite inertias --- */

/* M(q) at the origin: for coordinates j, l with l in the later (or same) module c,
 * M_jl = v_j . L_l + omega_j . N_l, where (L_l, N_l) is the momentum of the bodies from c
 * on moving with l's twist; plus the armature on the bend rates' diagonal */
void arm_mass(const ArmModel *m, ArmData *d, const double *q, double *M) {
  ArmBody *B = bodies_at(m, d, q, NULL);
  const int nq = m->nq;
  double mc = 0, H[3] = {0, 0, 0}, J[9] = {0};
  for (int c = m->n - 1; c >= 0; c--) {
    const ArmBody *b = &B[c];
    const double mk = m->mass[c], *P = b->P, *R = b->R, I = m->inertia[c];
    mc += mk;
    const double pp = dot(P, P);
    for (int i = 0; i < 3; i++) {
      H[i] += mk * P[i];
      for (int j = 0; j < 3; j++) {
        /* R diag(I, I, 2I) R^T = I (1 + r3 r3^T) with r3 the frame's third column */
        J[3 * i + j] += I * ((i == j) + R[3 * i + 2] * R[3 * j + 2]) + mk * ((i == j) * pp - P[i] * P[j]);
      }
    }
    if (has_payload(m, c)) {
      Payload pl;
      payload_at(m, b, &pl);
      const double mp = m->pay_mass, cc = dot(pl.c, pl.c);
      mc += mp;
      for (int i = 0; i < 3; i++) {
        H[i] += mp * pl.c[i];
        for (int j = 0; j < 3; j++) J[3 * i + j] += pl.J[3 * i + j] + mp * ((i == j) * cc - pl.c[i] * pl.c[j]);
      }
    }
    for (int cl = 0; cl < m->nv[c]; cl++) {
      const int l = m->qadr[c] + cl;
      const double *w = b->S[cl], *v = b->S[cl] + 3;
      double L[3], N[3], t[3];
      cross(w, H, t);
      for (int i = 0; i < 3; i++) L[i] = mc * v[i] + t[i];
      cross(H, v, t);
      matvec(J, w, N);
      for (int i = 0; i < 3; i++) N[i] += t[i];
      for (int kk = 0; kk <= c; kk++)
        for (int cj = 0; cj < m->nv[kk]; cj++) {
          const int jj = m->qadr[kk] + cj;
          if (jj > l) break;
          const double *tw = B[kk].S[cj];
          const double e = dot(tw + 3, L) + dot(tw, N);
          M[(size_t)jj * nq + l] = M[(size_t)l * nq + jj] = e;
        }
      if (cl > 0) M[(size_t)l * nq + l] += m->armature[c];
    }
  }
}

/* --- energies and frames --- */

/* T of the bodies B (their velocities at qd) */
static double kinetic(const ArmModel *m, const ArmBody *B, const double *qd) {
  double T = 0;
  for (int k = 0; k < m->n; k++) {
    const ArmBody *b = &B[k];
    double Iw[3];
    plate_inertia(b->R, m->inertia[k], b->w, Iw);
    T += 0.5 * m->mass[k] * dot(b->v, b->v) + 0.5 * dot(b->w, Iw);
    if (has_payload(m, k)) {
      Payload pl;
      payload_at(m, b, &pl);
      double vc[3];
      cross(b->w, pl.e, vc);
      for (int i = 0; i < 3; i++) vc[i] += b->v[i];
      matvec(pl.J, b->w, Iw);
      T += 0.5 * m->pay_mass * dot(vc, vc) + 0.5 * dot(b->w, Iw);
    }
    for (int c = 1; c < m->nv[k]; c++) T += 0.5 * m->armature[k] * qd[m->qadr[k] + c] * qd[m->qadr[k] + c];
  }
  return T;
}

double arm_kinetic_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd) {
  return kinetic(m, bodies_at(m, d, q, qd), qd);
}

/* the length of actuator a of module k from its rest length, L_a - s0, m */
static double stretch(const ArmModel *m, const ArmSectionModel *S, int k, int a, const double *q) {
  const double *qk = q + m->qadr[k];
  const double by = m->nv[k] > 2 ? qk[2] : 0;
  return qk[0] - S->radius * (S->cos_psi[a] * qk[1] + S->sin_psi[a] * by) - S->s0;
}

/* V of the bodies B at q */
static double potential(const ArmModel *m, const ArmBody *B, const double *q, const double *p) {
  double V = 0;
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i;
      V -= m->mass[k] * dot(m->gravity, B[k].P);
      if (has_payload(m, k)) {
        Payload pl;
        payload_at(m, &B[k], &pl);
        V -= m->pay_mass * dot(m->gravity, pl.c);
      }
      for (int a = 0; a < S->actuators; a++) {
        const double kk = S->n * arm_law_stiffness(&m->par, p[S->p0 + a]), e = stretch(m, S, k, a, q);
        V += 0.5 * kk * e * e;
      }
    }
  }
  return V;
}

double arm_potential_energy(const ArmModel *m, ArmData *d, const double *q, const double *p) {
  return potential(m, bodies_at(m, d, q, NULL), q, p);
}

double arm_pressure_work(const ArmModel *m, const double *q, const double *p) {
  double W = 0;
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    for (int i = 0; i < S->n; i++)
      for (int a = 0; a < S->actuators; a++)
        W += arm_law_force(&m->par, S->area, p[S->p0 + a]) * stretch(m, S, S->first + i, a, q);
  }
  return W;
}

void arm_frames(const ArmModel *m, ArmData *d, const double *q, double *P, double *R) {
  const ArmBody *B = bodies_at(m, d, q, NULL);
  for (int k = 0; k < m->n; k++) {
    if (P) memcpy(P + 3 * k, B[k].P, 3 * sizeof *P);
    if (R) memcpy(R + 9 * k, B[k].R, 9 * sizeof *R);
  }
}

/* --- the Newton matrix of an implicit step --- */

void arm_module_stiffness(const ArmModel *m, const double *p, double *K, double *C) {
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    for (int i = 0; i < S->n; i++) {
      const int k = S->first + i, nv = m->nv[k];
      double *Kk = K + 9 * k, *Ck = C + 9 * k;
      memset(Kk, 0, 9 * sizeof *Kk);
      memset(Ck, 0, 9 * sizeof *Ck);
      for (int a = 0; a < S->actuators; a++) {
        /* dL_a/dq = (1, -r cos psi_a, -r sin psi_a) */
        const double g[3] = {1, -S->radius * S->cos_psi[a], -S->radius * S->sin_psi[a]};
        const double ka = S->n * arm_law_stiffness(&m->par, p[S->p0 + a]);
        for (int r = 0; r < nv; r++)
          for (int c = 0; c < nv; c++) {
            Kk[3 * r + c] += ka * g[r] * g[c];
            Ck[3 * r + c] += m->damp[k] * g[r] * g[c];
          }
      }
      for (int c = 1; c < nv; c++) Ck[4 * c] += m->bend_damp[k];
    }
  }
}

size_t arm_mass_factor_size(const ArmModel *m) { return (size_t)m->n * sizeof(ArmFactorBody); }

int arm_mass_factor(const ArmModel *m, ArmData *d, const double *q, const double *B, void *F) {
  const ArmBody *bo = bodies_at(m, d, q, NULL);
  return m->dim == 3 ? mass_factor_3(m, bo, B, F) : mass_factor_6(m, bo, B, F);
}

void arm_mass_solve(const ArmModel *m, const void *F, double *x) {
  if (m->dim == 3) mass_solve_3(m, F, x);
  else mass_solve_6(m, F, x);
}

/* --- the contacts, reported --- */

/* the arm's contacts and then the objects' with the obstacles (objects.c), the first max
 * into out; their count */
static int all_contacts(const ArmModel *m, ArmData *d, const double *q, const double *qd, const ContactSink *sink) {
  ArmBody *B = bodies_at(m, d, q, qd);
  int n = contact_pass(m, d, B, q, qd, sink);
  if (m->nobj) {
    ArmContact *rest = sink->out && n < sink->max ? sink->out + n : NULL;
    n += arm_object_contacts(m, d, d->obj_state, qd != NULL, rest, rest ? sink->max - n : 0, sink->energy, NULL);
  }
  return n;
}

int arm_contacts(const ArmModel *m, ArmData *d, const double *q, const double *qd, ArmContact *out, int max) {
  if (!has_contact(d)) return 0;
  const ContactSink sink = {out, max, NULL, NULL, NULL};
  return all_contacts(m, d, q, qd, &sink);
}

int arm_contact_totals(const ArmModel *m, ArmData *d, const double *q, const double *qd, double *force,
                       ArmContact *out, int max) {
  double F[3 * ARM_MAX_SECTIONS] = {0};
  const ContactSink sink = {out, max, NULL, F, NULL};
  const int n = has_contact(d) ? all_contacts(m, d, q, qd, &sink) : 0;
  for (int j = 0; j < m->nsec; j++) force[j] = sqrt(F[3 * j] * F[3 * j] + F[3 * j + 1] * F[3 * j + 1] + F[3 * j + 2] * F[3 * j + 2]);
  return n;
}

double arm_contact_energy(const ArmModel *m, ArmData *d, const double *q) {
  if (!has_contact(d)) return 0;
  double E = 0;
  const ContactSink sink = {NULL, 0, &E, NULL, NULL};
  all_contacts(m, d, q, NULL, &sink);
  return E;
}

void arm_objects_derivative(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *z,
                            double *zdot) {
  const double *keep = d->obj_state;
  d->obj_state = z;
  contact_pass(m, d, bodies_at(m, d, q, qd), q, qd, NULL); /* the arm's reactions */
  arm_object_rates(m, d, z, zdot);
  d->obj_state = keep;
}

/* the loads' potential -W: minus the work of the world-frame forces from the straight
 * rest state, where module k's tip is (0, 0, s0 of the modules up to k) */
static double load_potential(const ArmModel *m, const ArmData *d, const ArmBody *B) {
  double U = 0;
  for (int i = 0; i < d->nloads; i++) {
    const ArmLoad *l = &d->loads[i];
    if (l->local) continue;
    const int k = l->module ? l->module - 1 : m->n - 1;
    double z0 = 0;
    for (int j = 0; j <= k; j++) z0 += m->sec[m->section_of[j]].s0;
    const double x0[3] = {0, 0, z0};
    for (int c = 0; c < 3; c++) U -= l->force[c] * (B[k].P[c] - x0[c]);
  }
  return U;
}

double arm_energy(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *p) {
  ArmBody *B = bodies_at(m, d, q, qd); /* one pass for every part: a table's row each */
  double E = kinetic(m, B, qd) + potential(m, B, q, p) - arm_pressure_work(m, q, p) + load_potential(m, d, B);
  if (has_contact(d)) { /* the springs at the depths (the pass without qd: no dampers) */
    const ContactSink springs = {NULL, 0, &E, NULL, NULL};
    contact_pass(m, d, B, q, NULL, &springs);
    if (m->nobj) arm_object_contacts(m, d, d->obj_state, 0, NULL, 0, &E, NULL);
  }
  return E + arm_object_energy(m, d->obj_state);
}

void arm_base_wrench(const ArmModel *m, ArmData *d, const double *q, const double *qd, const double *qdd,
                     const double *p, double *out) {
  ArmBody *B = bodies(d);
  double g[3];
  base_up(m, g);
  arm_kinematics(m, d, q, qd, qdd, g);
  const int loads = body_loads(m, d, B, q, qd, p, ARM_F_ALL);
  backward(m, B, 1, loads, out);
  if (has_contact(d)) { /* the first module's points load no body: the base takes them */
    double first[6] = {0, 0, 0, 0, 0, 0};
    const ContactSink sink = {NULL, 0, NULL, NULL, first};
    contact_pass(m, d, B, q, qd, &sink);
    for (int c = 0; c < 6; c++) out[c] -= first[c];
  }
}

