/* SUNDIALS 6.4: CVODE for the dynamics, KINSOL for steady states. The only file that
 * uses them (linalg.c calls SUNDIALS' dense kernels for its solves). */
#include "sundials.h"
#include "linalg.h"
#include "supply.h"

#include <cvode/cvode.h>
#include <kinsol/kinsol.h>
#include <float.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

/* The Newton systems of BDF are (I - gamma J) x = b with J = [0 I; A B] for y = [q; qd],
 * A = d qdd/dq, B = d qdd/dqd. With qdd = M^-1 f and the inverse dynamics
 * r(q, qd, qdd) = M qdd - f, A = -M^-1 R_q and B = -M^-1 R_v; eliminating
 * x_q = b_q + gamma x_v leaves one nq x nq system, a quarter of the dense 2nq one:
 *   (M + gamma R_v + gamma^2 R_q) x_v = M b_v - gamma R_q b_q.
 * R_q and R_v are forward differences of r, each column O(N). The solver is
 * "matrix-embedded": CVODE sees no matrix. */
typedef struct Reduced {
  int nq;
  int chain;                /* ARM_NEWTON_CHAIN: M + gamma C + gamma^2 K, factored in O(N) */
  void *factor;             /* its factor (chain.h) */
  double *K, *C, *B;        /* the modules' blocks, 9 each */
  double *M, *Rq, *Rv, *S;  /* nq x nq, row major; S holds its LU factors */
  double *y, *qdd0, *r0, *r, *rhs; /* scratch */
  ArmLU *lu;
  /* the free objects' block: I - gamma J_z per object (13 x 13, the arm held where it
   * is: their coupling through the contacts left to the Newton iterations, as the
   * contacts' springs are left out of the arm's matrix) */
  int nobj;
  double *Jz, *Sz, *z0, *zd0, *zd;  /* 169 per object; 13 per object x 3 */
  ArmLU *luz[ARM_MAX_OBJECTS];
  /* the chambers' pressures (supply valve), eliminated: x_p = D^-1 (b_p + gamma (P_q x_q
   * + P_v x_v)), D = I - gamma J_pp (each chamber's own rate against its pressure), and
   * P_q, P_v rank one per chamber (its rate against its actuator's length and rate, along
   * the length's gradient g_i). The arm's matrix then gains -gamma^2 F_p D^-1 diag(alpha)
   * G^T, F_p = df/dp: the gas's spring, a third of the actuators' own (under a stiff
   * regulator, 5 1/kPa, 17% fewer steps with it; at the default gain about as many). The
   * dense matrix takes it as it is, the chain's by Woodbury's identity (np solves a
   * factorization). */
  int nps;
  double Jp[ARM_MAX_PRESSURES], Dinv[ARM_MAX_PRESSURES];
  double nP[ARM_MAX_PRESSURES], beta[ARM_MAX_PRESSURES]; /* 1/s: n p v / V, (dp/dt) v / V */
  double *Fp, *G, *Z, *H;  /* np columns of nq: df/dp_i, g_i, S^-1 U_i; np x np */
  ArmLU *luh;
  double gamma;             /* gamma at the last factorization */
  long nst_jac, nst_setup;  /* step counts at the last Jacobian, the last factorization */
  long ncf;                 /* CVODE's convergence failures seen so far */
  int have_jac;
  long jac_evals, setups;
} Reduced;

/* where an integration's time goes, s (ArmData.profile) */
typedef struct Profile {
  double rhs, jacobian, factor, solve, total;
} Profile;

typedef struct Integrator {
  SUNContext ctx;
  void *cvode;
  N_Vector y;               /* [q; qd; the objects; the chambers' pressures (valve)] */
  int off_p;                /* where the pressures start in y: 2 nq + the objects' */
  N_Vector ele, ewt;        /* the last step's local errors and weights (on_step) */
  double *Kd, *Cd;          /* the modules' spring and damper blocks at the pressures in
                             * force (9 each): the dampers' power is qd_k^T C_k qd_k */
  /* the dissipated power, W, from the right-hand sides: the contacts' (p), the dampers'
   * (pd) and its rate (dpd, W/s); the last one's, and at the last step's start and end
   * (t0, t1, s: its first point, its last Newton iterate) */
  double power, p0, p1, pdamp, dpdamp, pd0, pd1, dpd0, dpd1, t0, t1;
  double D0;                /* J, d->dissipated at t0 */
  long nst_seen;            /* CVODE's step count at the last note_step */
  int fresh;                /* the next right-hand side is the (re)start's, at y0 */
  SUNLinearSolver LS;
  Reduced red;
  ArmData *d;
  double p[ARM_MAX_PRESSURES]; /* kPa, the pressures the right-hand side uses (ideal) */
  double pcmd[ARM_MAX_PRESSURES]; /* kPa, the commands the regulators follow (valve) */
  Profile prof;
  char msg[ARM_ERR_SZ];     /* the last message SUNDIALS reported */
} Integrator;

/* SUNDIALS prints its errors to stderr by default; keep them for the caller instead */
static void keep_message(int code, const char *module, const char *function, char *msg,
                         void *data) {
  (void)code;
  (void)module;
  char *dst = data;
  snprintf(dst, ARM_ERR_SZ, "%.40s: %.200s", function, msg);
}

static void note_step(Integrator *it);

/* the chambers' pressures at state y: y's own (valve), or those in force (ideal) */
static const double *pressures_at(const Integrator *it, const double *y) {
  return it->red.nps ? y + it->off_p : it->p;
}

/* y' = [qd; M(q)^-1 (Q - h - dV/dq - dD/dqd)]; no allocation */
static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
  ArmData *d = user;
  const ArmModel *m = d->m;
  Integrator *it = d->solver;
  const double *yv = N_VGetArrayPointer(y);
  double *yd = N_VGetArrayPointer(ydot);
  const int nq = m->nq, nz = ARM_OBJ_STATE * m->nobj;
  for (int i = 0; i < it->off_p + it->red.nps; i++)
    if (!isfinite(yv[i])) return 1; /* recoverable: CVODE retries with a smaller step */
  memcpy(yd, yv + nq, sizeof(double) * (size_t)nq);
  const double t0 = d->profile ? arm_now_s() : 0;
  note_step(it); /* the step before this evaluation, if one completed: its end's values */
  d->obj_state = yv + 2 * nq; /* the objects where this state has them */
  double power = 0;
  d->contact_power = &power;  /* the contact passes add their dampers' and friction's */
  const double *P = pressures_at(it, yv);
  const int bad = arm_accel(m, d, yv, yv + nq, P, yd + nq) != 0;
  if (it->red.nps) arm_supply_rates(m, yv, yv + nq, P, it->pcmd, yd + it->off_p);
  if (d->hold_arm) memset(yd, 0, sizeof(double) * 2 * (size_t)nq); /* blocked: the chambers alone */
  if (m->nobj && d->hold_objects) memset(yd + 2 * nq, 0, sizeof(double) * (size_t)nz);
  else if (m->nobj) arm_object_rates(m, d, yv + 2 * nq, yd + 2 * nq); /* after the arm's pass */
  d->obj_state = d->obj;
  d->contact_power = NULL;
  it->power = power;
  /* the dampers' power qd^T C qd (C's blocks constant: the dampers are linear) and its
   * rate 2 qd^T C qdd */
  double pd = 0, dpd = 0;
  for (int k = 0; k < m->n; k++) {
    const int o = m->qadr[k], nv = m->nv[k];
    const double *C = it->Cd + 9 * k, *qd = yv + nq + o, *qdd = yd + nq + o;
    for (int i = 0; i < nv; i++)
      for (int j = 0; j < nv; j++) pd += qd[i] * C[3 * i + j] * qd[j], dpd += 2 * qd[i] * C[3 * i + j] * qdd[j];
  }
  it->pdamp = pd, it->dpdamp = dpd;
  if (it->fresh) {
    it->p0 = it->p1 = power, it->pd0 = it->pd1 = pd, it->dpd0 = it->dpd1 = dpd;
    it->t0 = it->t1 = t, it->fresh = 0;
  }
  if (d->profile) it->prof.rhs += arm_now_s() - t0;
  return bad;
}

/* M, R_q and R_v at y by forward differences of the inverse dynamics */
static int reduced_jacobian(Integrator *it, const double *y) {
  Reduced *r = &it->red;
  ArmData *d = it->d;
  const ArmModel *m = d->m;
  const int nq = r->nq;
  memcpy(r->y, y, sizeof(double) * 2 * (size_t)nq);
  double *q = r->y, *qd = r->y + nq;
  d->obj_state = y + 2 * nq;
  const double *P = pressures_at(it, y);
  const int bad = arm_accel(m, d, q, qd, P, r->qdd0) != 0;
  d->obj_state = d->obj;
  if (bad) return 1;
  arm_mass(m, d, q, r->M);
  arm_inverse_dynamics(m, d, q, qd, r->qdd0, P, r->r0);
  for (int j = 0; j < 2 * nq; j++) {
    const double keep = r->y[j];
    r->y[j] = keep + 1.5e-8 * fmax(fabs(keep), 1e-2);
    const double h = r->y[j] - keep; /* the step actually taken */
    arm_inverse_dynamics(m, d, q, qd, r->qdd0, P, r->r);
    r->y[j] = keep;
    double *R = j < nq ? r->Rq : r->Rv;
    const int c = j < nq ? j : j - nq;
    for (int i = 0; i < nq; i++) R[(size_t)i * nq + c] = (r->r[i] - r->r0[i]) / h;
  }
  d->obj_state = d->obj;
  r->jac_evals++;
  return 0;
}

/* The objects' block at the predicted state y: J_z by forward differences of their rates
 * (new_jac), component j of every object at once (no object's rates depend on
 * another's state), then I - gamma J_z factored */
static int objects_refresh(Integrator *it, const double *y, double gamma, int new_jac) {
  Reduced *r = &it->red;
  ArmData *d = it->d;
  const ArmModel *m = d->m;
  const int nq = r->nq, nz = ARM_OBJ_STATE * r->nobj;
  if (new_jac && d->hold_objects) {
    memset(r->Jz, 0, sizeof(double) * 169 * (size_t)r->nobj);
  } else if (new_jac) {
    memcpy(r->z0, y + 2 * nq, sizeof(double) * (size_t)nz);
    arm_objects_derivative(m, d, y, y + nq, r->z0, r->zd0);
    for (int j = 0; j < ARM_OBJ_STATE; j++) {
      double h[ARM_MAX_OBJECTS];
      for (int i = 0; i < r->nobj; i++) {
        const double keep = r->z0[ARM_OBJ_STATE * i + j];
        r->z0[ARM_OBJ_STATE * i + j] = keep + 1.5e-8 * fmax(fabs(keep), 1e-2);
        h[i] = r->z0[ARM_OBJ_STATE * i + j] - keep;
      }
      arm_objects_derivative(m, d, y, y + nq, r->z0, r->zd);
      for (int i = 0; i < r->nobj; i++) {
        r->z0[ARM_OBJ_STATE * i + j] = y[2 * nq + ARM_OBJ_STATE * i + j];
        for (int a = 0; a < ARM_OBJ_STATE; a++)
          r->Jz[169 * i + ARM_OBJ_STATE * a + j] = (r->zd[ARM_OBJ_STATE * i + a] - r->zd0[ARM_OBJ_STATE * i + a]) / h[i];
      }
    }
  }
  for (int i = 0; i < r->nobj; i++) {
    double *S = r->Sz + 169 * i;
    for (int a = 0; a < 169; a++) S[a] = -gamma * r->Jz[169 * i + a] + (a % 14 == 0 ? 1 : 0);
    if (arm_lu_factor(r->luz[i], S) != 0) return 1;
  }
  return 0;
}

static SUNLinearSolver_Type reduced_type(SUNLinearSolver LS) {
  (void)LS;
  return SUNLINEARSOLVER_MATRIX_EMBEDDED;
}

/* The chambers' block at the predicted state y for gamma: J_pp, D^-1, the rates against
 * the lengths (nP, beta) and F_p by differences (the forces are linear in p: exact to
 * rounding); U_i = gamma^2 D_i^-1 alpha_i F_p,i into Z (the chain's solve makes it
 * S^-1 U_i once the arm's matrix is factored) */
static void chambers_refresh(Integrator *it, const double *y, double gamma) {
  Reduced *r = &it->red;
  ArmData *d = it->d;
  const ArmModel *m = d->m;
  const int nq = r->nq, np = r->nps;
  const double *P = y + it->off_p;
  double V[ARM_MAX_PRESSURES], Vd[ARM_MAX_PRESSURES], pdot[ARM_MAX_PRESSURES], pp[ARM_MAX_PRESSURES];
  arm_supply_diagonal(m, y, y + nq, P, it->pcmd, r->Jp);
  arm_supply_rates(m, y, y + nq, P, it->pcmd, pdot);
  arm_chamber_volumes(m, y, y + nq, V, Vd);
  const int parts = ARM_F_PRESSURE | ARM_F_SPRINGS;
  memcpy(pp, P, sizeof(double) * (size_t)np);
  d->obj_state = y + 2 * nq;
  arm_forces(m, d, y, NULL, NULL, pp, parts, r->r0);
  for (int i = 0; i < np; i++) {
    const double v = arm_chamber_per_length(m, i);
    r->Dinv[i] = 1 / (1 - gamma * r->Jp[i]);
    r->nP[i] = m->par.polytropic_index * P[i] * v / V[i];
    r->beta[i] = pdot[i] * v / V[i];
    pp[i] = P[i] + 1; /* kPa */
    double *F = r->Fp + (size_t)i * nq, *U = r->Z + (size_t)i * nq;
    arm_forces(m, d, y, NULL, NULL, pp, parts, F);
    pp[i] = P[i];
    const double alpha = -(r->nP[i] + gamma * r->beta[i]);
    for (int k = 0; k < nq; k++) {
      F[k] -= r->r0[k];
      U[k] = gamma * gamma * r->Dinv[i] * alpha * F[k];
    }
  }
  d->obj_state = d->obj;
}

static double dotn(const double *a, const double *b, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s += a[i] * b[i];
  return s;
}

/* CVODE makes no setup calls to a matrix-embedded solver, so refresh here with CVODE's
 * own rules for matrix-based ones: refactor when gamma moved by more than 30% or after
 * 20 steps; a fresh Jacobian after 50 steps, a restart, or a convergence failure. */
static int reduced_refresh(Integrator *it) {
  Reduced *r = &it->red;
  const int nq = r->nq;
  double tcur, gamma, rl1;
  N_Vector ypred, yn, fn, zn1;
  void *user;
  long nst = 0, ncf = 0;
  CVodeGetNonlinearSystemData(it->cvode, &tcur, &ypred, &yn, &fn, &gamma, &rl1, &zn1, &user);
  CVodeGetNumSteps(it->cvode, &nst);
  CVodeGetNumNonlinSolvConvFails(it->cvode, &ncf);
  const int new_jac = !r->have_jac || nst < r->nst_jac || nst >= r->nst_jac + 50 || ncf > r->ncf;
  const int refactor = new_jac || nst < r->nst_setup || nst >= r->nst_setup + 20 ||
                       fabs(gamma / r->gamma - 1) > 0.3;
  r->ncf = ncf;
  if (!refactor) return 0;
  const int prof = it->d->profile;
  double t0 = prof ? arm_now_s() : 0;
  if (r->nps) chambers_refresh(it, N_VGetArrayPointer(ypred), gamma);
  if (r->chain) { /* O(N): the blocks at the pressures in force, M at the predicted q */
    const ArmModel *m = it->d->m;
    arm_module_stiffness(m, pressures_at(it, N_VGetArrayPointer(ypred)), r->K, r->C);
    for (int i = 0; i < 9 * m->n; i++) r->B[i] = gamma * r->C[i] + gamma * gamma * r->K[i];
    int bad = arm_mass_factor(m, it->d, N_VGetArrayPointer(ypred), r->B, r->factor) != 0 ||
              (r->nobj && objects_refresh(it, N_VGetArrayPointer(ypred), gamma, new_jac));
    if (!bad && r->nps && !it->d->hold_arm) { /* Woodbury: H = I - G^T S^-1 U */
      const int np = r->nps;
      for (int i = 0; i < np; i++) arm_mass_solve(m, r->factor, r->Z + (size_t)i * nq);
      for (int a = 0; a < np; a++)
        for (int b = 0; b < np; b++)
          r->H[a * np + b] = (a == b) - dotn(r->G + (size_t)a * nq, r->Z + (size_t)b * nq, nq);
      bad = arm_lu_factor(r->luh, r->H) != 0;
    }
    r->have_jac = 1;
    r->nst_jac = r->nst_setup = nst;
    r->gamma = gamma;
    r->setups++;
    r->jac_evals++;
    if (prof) it->prof.factor += arm_now_s() - t0;
    return bad;
  }
  if (new_jac) {
    if (reduced_jacobian(it, N_VGetArrayPointer(ypred)) != 0) return 1;
    r->have_jac = 1;
    r->nst_jac = nst;
    if (prof) {
      const double t1 = arm_now_s();
      it->prof.jacobian += t1 - t0;
      t0 = t1;
    }
  }
  r->nst_setup = nst;
  r->gamma = gamma;
  r->setups++;
  const size_t nn = (size_t)nq * nq;
  for (size_t i = 0; i < nn; i++) r->S[i] = r->M[i] + gamma * r->Rv[i] + gamma * gamma * r->Rq[i];
  for (int c = 0; c < r->nps && !it->d->hold_arm; c++) { /* the gas's spring: S -= U_c g_c^T */
    const double *U = r->Z + (size_t)c * nq, *g = r->G + (size_t)c * nq;
    for (int i = 0; i < nq; i++)
      for (int j = 0; j < nq; j++) r->S[(size_t)i * nq + j] -= U[i] * g[j];
  }
  const int bad = arm_lu_factor(r->lu, r->S) != 0 ||
                  (r->nobj && objects_refresh(it, N_VGetArrayPointer(ypred), gamma, new_jac));
  if (prof) it->prof.factor += arm_now_s() - t0;
  return bad;
}

static int reduced_solve(SUNLinearSolver LS, SUNMatrix unused, N_Vector x, N_Vector b,
                         sunrealtype tol) {
  (void)unused;
  (void)tol;
  Integrator *it = LS->content;
  Reduced *r = &it->red;
  const int nq = r->nq;
  if (reduced_refresh(it) != 0) return 1; /* recoverable: CVODE cuts the step */
  const double t0 = it->d->profile ? arm_now_s() : 0;
  const double *bv = N_VGetArrayPointer(b);
  double *xv = N_VGetArrayPointer(x), *rhs = r->rhs;
  const double g = r->gamma;
  if (r->chain) {
    /* x_v = b_v - S^-1 [g C b_v + g K (g b_v + b_q)], S = M + g C + g^2 K: S x_v is then
     * M b_v - g K b_q, the reduced system with R_v = C, R_q = K */
    const ArmModel *m = it->d->m;
    for (int k = 0; k < m->n; k++) {
      const int o = m->qadr[k], nv = m->nv[k];
      const double *Kk = r->K + 9 * k, *Ck = r->C + 9 * k;
      for (int i = 0; i < nv; i++) {
        double e = 0;
        for (int j = 0; j < nv; j++)
          e += g * Ck[3 * i + j] * bv[nq + o + j] + g * Kk[3 * i + j] * (g * bv[nq + o + j] + bv[o + j]);
        rhs[o + i] = e;
      }
    }
    if (r->nps && !it->d->hold_arm) { /* the chambers' terms, then Woodbury's correction */
      const int np = r->nps;
      const double *bp = bv + it->off_p;
      for (int c = 0; c < np; c++) {
        const double *gc = r->G + (size_t)c * nq, *F = r->Fp + (size_t)c * nq, *U = r->Z + (size_t)c * nq;
        (void)U;
        const double alpha = -(r->nP[c] + g * r->beta[c]);
        const double e = -g * g * r->Dinv[c] * alpha * dotn(gc, bv + nq, nq) -
                         g * r->Dinv[c] * (bp[c] - g * r->beta[c] * dotn(gc, bv, nq));
        for (int i = 0; i < nq; i++) rhs[i] += e * F[i];
      }
      arm_mass_solve(m, r->factor, rhs);
      double w[ARM_MAX_PRESSURES];
      for (int c = 0; c < np; c++) w[c] = dotn(r->G + (size_t)c * nq, rhs, nq);
      if (arm_lu_solve(r->luh, r->H, w) != 0) return 1;
      for (int c = 0; c < np; c++)
        for (int i = 0; i < nq; i++) rhs[i] += r->Z[(size_t)c * nq + i] * w[c];
    } else {
      arm_mass_solve(m, r->factor, rhs);
    }
    for (int i = 0; i < nq; i++) rhs[i] = bv[nq + i] - rhs[i];
  } else {
  for (int i = 0; i < nq; i++) {
    const double *Mi = r->M + (size_t)i * nq, *Ri = r->Rq + (size_t)i * nq;
    double s = 0;
    for (int j = 0; j < nq; j++) s += Mi[j] * bv[nq + j] - g * Ri[j] * bv[j];
    rhs[i] = s;
  }
  for (int c = 0; c < r->nps && !it->d->hold_arm; c++) { /* + gamma F_p D^-1 (b_p + gamma P_q b_q) */
    const double e = g * r->Dinv[c] * (bv[it->off_p + c] - g * r->beta[c] * dotn(r->G + (size_t)c * nq, bv, nq));
    for (int i = 0; i < nq; i++) rhs[i] += e * r->Fp[(size_t)c * nq + i];
  }
  if (arm_lu_solve(r->lu, r->S, rhs) != 0) return 1;
  }
  /* the matrix was factored for gamma at setup: scale as CVODE does for matrix-based
   * BDF solvers (it leaves embedded ones to themselves) */
  double gamma;
  CVodeGetCurrentGamma(it->cvode, &gamma);
  const double scale = 2.0 / (1.0 + gamma / g);
  for (int i = 0; i < nq; i++) {
    xv[nq + i] = scale * rhs[i];
    xv[i] = scale * (bv[i] + g * rhs[i]);
  }
  const int held = it->d->hold_arm;
  if (held) memcpy(xv, bv, sizeof(double) * 2 * (size_t)nq); /* its block is I */
  for (int c = 0; c < r->nps; c++) { /* each chamber's, from the arm's x_q = b_q + g x_v, x_v */
    const int o = it->off_p + c;
    double e = bv[o];
    if (!held) {
      const double *gc = r->G + (size_t)c * nq;
      double gq = 0, gv = 0;
      for (int i = 0; i < nq; i++) gq += gc[i] * (bv[i] + g * rhs[i]), gv += gc[i] * rhs[i];
      e -= g * (r->beta[c] * gq + r->nP[c] * gv);
    }
    xv[o] = scale * r->Dinv[c] * e;
  }
  for (int i = 0; i < r->nobj; i++) { /* each object's block */
    double *xz = xv + 2 * nq + ARM_OBJ_STATE * i;
    memcpy(xz, bv + 2 * nq + ARM_OBJ_STATE * i, sizeof(double) * ARM_OBJ_STATE);
    if (arm_lu_solve(r->luz[i], r->Sz + 169 * i, xz) != 0) return 1;
    for (int a = 0; a < ARM_OBJ_STATE; a++) xz[a] *= scale;
  }
  if (it->d->profile) it->prof.solve += arm_now_s() - t0;
  return 0;
}
static int reduced_free(SUNLinearSolver LS) {
  Integrator *it = LS->content;
  arm_lu_free(it->red.lu);
  arm_lu_free(it->red.luh);
  for (int i = 0; i < it->red.nobj; i++) arm_lu_free(it->red.luz[i]);
  free(it->red.M);
  free(it->red.factor);
  LS->content = NULL;
  SUNLinSolFreeEmpty(LS);
  return 0;
}

static SUNLinearSolver reduced_create(Integrator *it, int nq) {
  Reduced *r = &it->red;
  const ArmModel *m = it->d->m;
  /* auto: the chain's above 8 coordinates, obstacles or not: the contacts' springs are
   * not in its matrix, yet it takes the steps the dense one does at a third of the cost
   * (Octarm VI against two walls, 60 s: 22,400 steps either way, 0.19 s against 0.27 s;
   * their springs added to each module's own block took twice the steps) */
  r->chain = it->d->newton == ARM_NEWTON_CHAIN || (it->d->newton == ARM_NEWTON_AUTO && nq > ARM_NEWTON_DENSE_MAX_Q);
  const size_t nn = r->chain ? 0 : (size_t)nq * nq; /* the chain's needs no dense matrices */
  r->nq = nq;
  r->nps = arm_supply_states(m);
  /* one block: M, Rq, Rv, S, then y (2nq), qdd0, r0, r, rhs, then K, C, B, then the
   * objects' Jz, Sz, z0, zd0, zd */
  r->nobj = m->nobj;
  const size_t nzb = (2 * 169 + 3 * ARM_OBJ_STATE) * (size_t)m->nobj;
  const size_t npb = 3 * (size_t)r->nps * nq + (size_t)r->nps * r->nps;
  r->M = calloc(4 * nn + 6 * (size_t)nq + 27 * (size_t)m->n + nzb + npb, sizeof(double));
  r->luh = r->nps ? arm_lu_create(r->nps) : NULL;
  int lu_ok = 1;
  for (int i = 0; i < r->nobj; i++) lu_ok = (r->luz[i] = arm_lu_create(ARM_OBJ_STATE)) != NULL && lu_ok;
  r->lu = r->chain ? NULL : arm_lu_create(nq);
  r->factor = r->chain ? malloc(arm_mass_factor_size(m)) : NULL;
  SUNLinearSolver LS = SUNLinSolNewEmpty(it->ctx);
  if (!r->M || (r->chain ? !r->factor : !r->lu) || !LS || !lu_ok || (r->nps && !r->luh)) {
    arm_lu_free(r->luh);
    free(r->M);
    free(r->factor);
    arm_lu_free(r->lu);
    for (int i = 0; i < r->nobj; i++) arm_lu_free(r->luz[i]);
    if (LS) SUNLinSolFreeEmpty(LS);
    return NULL;
  }
  r->Rq = r->M + nn;
  r->Rv = r->Rq + nn;
  r->S = r->Rv + nn;
  r->y = r->S + nn;
  r->qdd0 = r->y + 2 * nq;
  r->r0 = r->qdd0 + nq;
  r->r = r->r0 + nq;
  r->rhs = r->r + nq;
  r->K = r->rhs + nq;
  r->C = r->K + 9 * (size_t)m->n;
  r->B = r->C + 9 * (size_t)m->n;
  r->Jz = r->B + 9 * (size_t)m->n;
  r->Sz = r->Jz + 169 * (size_t)m->nobj;
  r->z0 = r->Sz + 169 * (size_t)m->nobj;
  r->zd0 = r->z0 + ARM_OBJ_STATE * (size_t)m->nobj;
  r->zd = r->zd0 + ARM_OBJ_STATE * (size_t)m->nobj;
  r->Fp = r->zd + ARM_OBJ_STATE * (size_t)m->nobj;
  r->G = r->Fp + (size_t)r->nps * nq;
  r->Z = r->G + (size_t)r->nps * nq;
  r->H = r->Z + (size_t)r->nps * nq;
  if (r->nps) arm_chamber_gradients(m, r->G);
  LS->content = it;
  LS->ops->gettype = reduced_type;
  LS->ops->solve = reduced_solve;
  LS->ops->free = reduced_free;
  return LS;
}

void arm_integrator_restart(ArmData *d) {
  Integrator *it = d->solver;
  if (!it) return;
  d->release = NULL;
  CVodeFree(&it->cvode);
  if (it->LS) SUNLinSolFree(it->LS);
  N_VDestroy(it->y);
  if (it->ele) N_VDestroy(it->ele);
  if (it->ewt) N_VDestroy(it->ewt);
  free(it->Kd);
  SUNContext_Free(&it->ctx);
  free(it);
  d->solver = NULL;
}

static int fail(ArmData *d, double t, const char *what, int flag) {
  Integrator *it = d->solver;
  char *name = CVodeGetReturnFlagName(flag); /* malloc'd by SUNDIALS */
  snprintf(d->error, sizeof d->error, "integration failed at t = %.6g s: %s (%s)%s%.120s", t, what,
           name ? name : "?", it && it->msg[0] ? ": " : "", it ? it->msg : "");
  free(name);
  d->failed = 1;
  arm_integrator_restart(d);
  return -1;
}

static int start(ArmData *d) {
  const int nq = d->m->nq;
  Integrator *it = calloc(1, sizeof *it);
  if (!it) return fail(d, d->t, "out of memory", CV_MEM_FAIL);
  d->solver = it;
  d->release = arm_integrator_restart; /* arm_data_free and _reset call it */
  if (SUNContext_Create(NULL, &it->ctx) != 0) return fail(d, d->t, "SUNContext_Create", CV_MEM_FAIL);
  it->d = d;
  it->off_p = 2 * nq + ARM_OBJ_STATE * d->m->nobj;
  it->y = N_VNew_Serial(it->off_p + arm_supply_states(d->m), it->ctx); /* q, qd, the objects, the chambers */
  it->LS = reduced_create(it, nq);
  it->D0 = d->dissipated, it->nst_seen = 0;
  it->fresh = 1;
  it->Kd = malloc(18 * sizeof(double) * (size_t)d->m->n);
  it->Cd = it->Kd ? it->Kd + 9 * d->m->n : NULL;
  it->cvode = CVodeCreate(CV_BDF, it->ctx); /* stiff: axial modes near -1e3 1/s */
  if (!it->y || !it->LS || !it->cvode || !it->Kd) return fail(d, d->t, "out of memory", CV_MEM_FAIL);
  double *y = N_VGetArrayPointer(it->y);
  memcpy(y, d->q, sizeof(double) * (size_t)nq);
  memcpy(y + nq, d->qd, sizeof(double) * (size_t)nq);
  memcpy(y + 2 * nq, d->obj, sizeof(double) * ARM_OBJ_STATE * (size_t)d->m->nobj);
  memcpy(y + it->off_p, d->p, sizeof(double) * (size_t)arm_supply_states(d->m));
  int flag;
  if ((flag = CVodeInit(it->cvode, rhs, d->t, it->y)) != CV_SUCCESS ||
      (flag = CVodeSetErrHandlerFn(it->cvode, keep_message, it->msg)) != CV_SUCCESS ||
      (flag = CVodeSetUserData(it->cvode, d)) != CV_SUCCESS ||
      (flag = CVodeSStolerances(it->cvode, d->rtol, d->atol)) != CV_SUCCESS ||
      (flag = CVodeSetLinearSolver(it->cvode, it->LS, NULL)) != CV_SUCCESS ||
      (flag = CVodeSetMaxNumSteps(it->cvode, 200000)) != CV_SUCCESS ||
      /* BDF of orders 3 to 5 is unstable near the imaginary axis, where the arm's
       * lightly damped modes sit: CVODE's stability limit detection lowers the order
       * when they grow (make bench: 17% fewer steps at planar N = 100, 15% for Octarm
       * VI 3 x 20, the same at N = 3 and Octarm 3 x 3, the accuracy the same) */
      (flag = CVodeSetStabLimDet(it->cvode, SUNTRUE)) != CV_SUCCESS)
    return fail(d, d->t, "setup", flag);
  memcpy(it->p, d->p, sizeof it->p);
  memcpy(it->pcmd, d->p_cmd, sizeof it->pcmd);
  arm_module_stiffness(d->m, it->p, it->Kd, it->Cd);
  d->pressures_changed = 0;
  return 0;
}

/* the integral over [ua, ub] (fractions of a step of h s) of the cubic through values
 * v0, v1 with slopes s0, s1 (per s) at the step's ends (Hermite's) */
static double hermite_integral(double ua, double ub, double h, double v0, double s0, double v1, double s1) {
  double w[4]; /* the antiderivatives of h00, h10, h01, h11 at ub less at ua */
  const double u[2] = {ua, ub};
  for (int c = 0; c < 4; c++) w[c] = 0;
  for (int e = 0; e < 2; e++) {
    const double x = u[e], x2 = x * x, x3 = x2 * x, x4 = x3 * x, sg = e ? 1 : -1;
    w[0] += sg * (x4 / 2 - x3 + x), w[1] += sg * (x4 / 4 - 2 * x3 / 3 + x2 / 2);
    w[2] += sg * (-x4 / 2 + x3), w[3] += sg * (x4 / 4 - x3 / 3);
  }
  return h * (w[0] * v0 + w[1] * h * s0 + w[2] * v1 + w[3] * h * s1);
}

/* The energy the dampers, the contacts' dampers and friction take over the last step
 * [t0, t1] from t0 to t (s), from the right-hand sides at the step's ends (its first
 * point, its last Newton iterate): the dampers' power qd^T C qd by the cubic through
 * its values and rates (2 qd^T C qdd) there, exact to degree 3 as two-point Gauss is,
 * the contacts' by the trapezoid. No evaluation of its own: the trajectory and its
 * cost stay what they were (make test: E + dissipated holds to the tolerance) */
static double step_dissipation(const Integrator *it, double t) {
  const double h = it->t1 - it->t0;
  if (!(h > 0) || !(t > it->t0)) return 0;
  const double u = (t - it->t0) / h;
  return hermite_integral(0, u, h, it->pd0, it->dpd0, it->pd1, it->dpd1) +
         h * u * (it->p0 + 0.5 * u * (it->p1 - it->p0)); /* linear in between */
}

/* A step completed since the last note (CVODE's count moved): the one before it summed
 * into D0, its ends' values (the last right-hand side's, its last Newton iterate) kept.
 * Called at each right-hand side, before it evaluates, and after CVode returns: no
 * two steps complete between them. */
static void note_step(Integrator *it) {
  long nst = 0;
  CVodeGetNumSteps(it->cvode, &nst);
  if (nst == it->nst_seen) return;
  it->nst_seen = nst;
  double tn = 0, hu = 0;
  CVodeGetCurrentTime(it->cvode, &tn);
  CVodeGetLastStep(it->cvode, &hu);
  it->D0 += step_dissipation(it, it->t1);
  it->p0 = it->p1, it->p1 = it->power, it->t0 = tn - hu, it->t1 = tn;
  it->pd0 = it->pd1, it->pd1 = it->pdamp, it->dpd0 = it->dpd1, it->dpd1 = it->dpdamp;
}

int arm_integrate(ArmData *d, double t_end) {
  const int nq = d->m->nq;
  if (d->failed) return -1; /* d->error still says why; arm_data_reset clears it */
  if (!(t_end > d->t)) return 0;
  Integrator *it = d->solver;
  /* A start (or a restart at a pressure step) needs room for CVODE's first step: from
   * a time a rounding away from t_end (a schedule's row at 0.35 s and an output time
   * 35 x 0.01 s) it refuses with CV_TOO_CLOSE. Over such a gap the state moves by qd
   * dt, below its own rounding: take it as that and start at t_end. */
  if ((!it || d->pressures_changed) && t_end - d->t <= 64 * DBL_EPSILON * fmax(fabs(t_end), 1e-3)) {
    for (int i = 0; i < nq; i++) d->q[i] += (t_end - d->t) * d->qd[i];
    for (int i = 0; i < d->m->nobj; i++)
      for (int c = 0; c < 3; c++) d->obj[ARM_OBJ_STATE * i + c] += (t_end - d->t) * d->obj[ARM_OBJ_STATE * i + 7 + c];
    d->t = t_end;
    return 0;
  }
  if (!it) {
    if (start(d) != 0) return -1;
    it = d->solver;
  } else if (d->pressures_changed) {
    /* a step in the input: restart the multistep history exactly at the jump */
    double *y = N_VGetArrayPointer(it->y);
    memcpy(y, d->q, sizeof(double) * (size_t)nq);
    memcpy(y + nq, d->qd, sizeof(double) * (size_t)nq);
    memcpy(y + 2 * nq, d->obj, sizeof(double) * ARM_OBJ_STATE * (size_t)d->m->nobj);
    memcpy(y + it->off_p, d->p, sizeof(double) * (size_t)it->red.nps);
    int flag = CVodeReInit(it->cvode, d->t, it->y);
    if (flag != CV_SUCCESS) return fail(d, d->t, "reinit", flag);
    memcpy(it->p, d->p, sizeof it->p);
    memcpy(it->pcmd, d->p_cmd, sizeof it->pcmd);
    arm_module_stiffness(d->m, it->p, it->Kd, it->Cd);
    it->D0 = d->dissipated, it->nst_seen = 0;
    it->fresh = 1;
    d->pressures_changed = 0;
  }
  const double t0 = d->profile ? arm_now_s() : 0;
  /* No stop time: CVODE steps as its error test lets it, past t_end where a step
   * ends beyond it, and returns its interpolant there (of the method's order, as
   * accurate as a step's end). A table's rows then cost no steps of their own; the
   * next call goes on from CVODE's own state, and a pressure step at t_end restarts
   * from the state at t_end, the one force in force up to there. */
  int flag;
  if (!d->on_step) {
    double tret = d->t;
    flag = CVode(it->cvode, t_end, it->y, &tret, CV_NORMAL);
    if (flag < 0) return fail(d, tret, "CVode", flag);
  } else { /* step by step, each reported, then the interpolant at t_end */
    if (!it->ele) it->ele = N_VClone(it->y), it->ewt = N_VClone(it->y);
    if (!it->ele || !it->ewt) return fail(d, d->t, "out of memory", CV_MEM_FAIL);
    double tn = d->t;
    CVodeGetCurrentTime(it->cvode, &tn);
    while (tn < t_end) {
      flag = CVode(it->cvode, t_end, it->y, &tn, CV_ONE_STEP);
      if (flag < 0) return fail(d, tn, "CVode", flag);
      double h = 0;
      CVodeGetLastStep(it->cvode, &h);
      CVodeGetEstLocalErrors(it->cvode, it->ele);
      CVodeGetErrWeights(it->cvode, it->ewt);
      N_VProd(it->ele, it->ewt, it->ele);
      d->on_step(d, tn, h, N_VGetArrayPointer(it->ele), d->on_step_ctx);
    }
    flag = CVodeGetDky(it->cvode, t_end, 0, it->y);
    if (flag < 0) return fail(d, t_end, "CVodeGetDky", flag);
  }
  note_step(it); /* the last step taken, whose end no right-hand side has seen yet */
  d->dissipated = it->D0 + step_dissipation(it, t_end);
  if (d->profile) it->prof.total += arm_now_s() - t0;
  long steps = 0;
  CVodeGetNumSteps(it->cvode, &steps);
  d->steps = steps;
  const double *y = N_VGetArrayPointer(it->y);
  memcpy(d->q, y, sizeof(double) * (size_t)nq);
  memcpy(d->qd, y + nq, sizeof(double) * (size_t)nq);
  memcpy(d->obj, y + 2 * nq, sizeof(double) * ARM_OBJ_STATE * (size_t)d->m->nobj);
  memcpy(d->p, y + it->off_p, sizeof(double) * (size_t)it->red.nps);
  d->t = t_end;
  return 0;
}

void arm_integrator_stats(const ArmData *d, ArmSolverStats *st) {
  memset(st, 0, sizeof *st);
  const Integrator *it = d->solver;
  if (!it) return;
  CVodeGetNumSteps(it->cvode, &st->steps);
  CVodeGetNumRhsEvals(it->cvode, &st->rhs_evals);
  st->jac_evals = it->red.jac_evals;
  if (!it->red.chain) st->rhs_evals += it->red.jac_evals * (2 * it->red.nq + 1); /* difference columns */
  st->lin_setups = it->red.setups;
  CVodeGetNumNonlinSolvIters(it->cvode, &st->newton_iters);
  CVodeGetNumErrTestFails(it->cvode, &st->error_test_fails);
  CVodeGetNumNonlinSolvConvFails(it->cvode, &st->conv_fails);
  const Profile *pr = &it->prof;
  st->time_rhs_s = pr->rhs;
  st->time_jacobian_s = pr->jacobian;
  st->time_factor_s = pr->factor;
  st->time_solve_s = pr->solve;
  st->time_total_s = pr->total;
}

void arm_sundials_build(char *text, int text_sz) {
  char version[32] = "?";
  SUNDIALSGetVersion(version, (int)sizeof version);
#if ARM_SUNDIALS_OPTIMIZED
  snprintf(text, (size_t)text_sz, "SUNDIALS %s, built -O2 from source (tools/sundials.sh)", version);
#else
  snprintf(text, (size_t)text_sz, "SUNDIALS %s, Debian's binary package (unoptimized)", version);
#endif
}

/* --- KINSOL --- */

typedef struct {
  const ArmModel *m;
  ArmData *d;
  const double *p;
} StaticProblem;

static int static_residual(N_Vector u, N_Vector f, void *user) {
  StaticProblem *sp = user;
  const double *q = N_VGetArrayPointer(u);
  for (int i = 0; i < sp->m->nq; i++)
    if (!isfinite(q[i])) return 1;
  arm_static_residual(sp->m, sp->d, q, sp->p, N_VGetArrayPointer(f));
  return 0;
}

int arm_kinsol_solve(const ArmModel *m, ArmData *d, const double *p, double *q,
                     double *residual, int *iterations, ArmError *err) {
  const int nq = m->nq;
  StaticProblem sp = {m, d, p};
  SUNContext ctx = NULL;
  void *kin = NULL;
  N_Vector u = NULL, scale = NULL;
  SUNMatrix A = NULL;
  SUNLinearSolver LS = NULL;
  char msg[ARM_ERR_SZ] = "";
  int rc = -1, flag = 0;
  if (SUNContext_Create(NULL, &ctx) != 0) {
    arm_fail(err, "", "equilibrium: SUNContext_Create failed");
    return -1;
  }
  u = N_VNew_Serial(nq, ctx);
  scale = N_VNew_Serial(nq, ctx);
  A = SUNDenseMatrix(nq, nq, ctx);
  LS = SUNLinSol_Dense(u, A, ctx);
  kin = KINCreate(ctx);
  if (!u || !scale || !A || !LS || !kin) {
    arm_fail(err, "", "equilibrium: out of memory");
    goto done;
  }
  memcpy(N_VGetArrayPointer(u), q, sizeof(double) * (size_t)nq);
  N_VConst(1.0, scale);
  if ((flag = KINInit(kin, static_residual, u)) != KIN_SUCCESS ||
      (flag = KINSetErrHandlerFn(kin, keep_message, msg)) != KIN_SUCCESS ||
      (flag = KINSetUserData(kin, &sp)) != KIN_SUCCESS ||
      (flag = KINSetLinearSolver(kin, LS, A)) != KIN_SUCCESS ||
      (flag = KINSetFuncNormTol(kin, 1e-11)) != KIN_SUCCESS ||  /* N, N m */
      (flag = KINSetScaledStepTol(kin, 1e-15)) != KIN_SUCCESS ||
      (flag = KINSetNumMaxIters(kin, 200)) != KIN_SUCCESS ||
      (flag = KINSetMaxSetupCalls(kin, 1)) != KIN_SUCCESS) {   /* exact Newton */
    char *name = KINGetReturnFlagName(flag); /* malloc'd by SUNDIALS */
    arm_fail(err, "", "equilibrium: KINSOL setup (%s)", name ? name : "?");
    free(name);
    goto done;
  }
  flag = KINSol(kin, u, KIN_LINESEARCH, scale, scale);
  long nni = 0;
  KINGetNumNonlinSolvIters(kin, &nni);
  *iterations = (int)nni;
  /* measure the residual ourselves: KIN_STEP_LT_STPTOL can stop short of a root */
  double *qs = N_VGetArrayPointer(u), *res = d->force, r = 0;
  arm_static_residual(m, d, qs, p, res);
  for (int i = 0; i < nq; i++) r = fmax(r, fabs(res[i]));
  *residual = r;
  if (flag < 0 || !(r < 1e-8)) {
    char *name = KINGetReturnFlagName(flag); /* malloc'd by SUNDIALS */
    arm_fail(err, "", "equilibrium: KINSOL did not converge (%s, residual %.3g)%s%.120s",
             name ? name : "?", r, msg[0] ? ": " : "", msg);
    free(name);
    goto done;
  }
  memcpy(q, qs, sizeof(double) * (size_t)nq);
  rc = 0;
done:
  KINFree(&kin);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(u);
  N_VDestroy(scale);
  SUNContext_Free(&ctx);
  return rc;
}
