/* The chain's passes over spatial vectors of D components, included by chain.c once
 * with D = 6 and once with D = 3 (an arm in its x-z plane: components 1, 3, 5 of the
 * six, omega_y, v_x, v_z; the others are 0 there): the forward kinematics and
 * Featherstone's articulated bodies. Needs chain.c's small algebra, spatial_accel,
 * velocity_force and cholesky_small. */
#ifndef D
#error "chain_aba.h: define D (3 or 6) before including it"
#endif

#define ABA_CAT2(a, b) a##_##b
#define ABA_CAT(a, b) ABA_CAT2(a, b)
#define FN(name) ABA_CAT(name, D)
/* the six-component index of component i */
#define SIX(i) (D == 6 ? (i) : 2 * (i) + 1)

/* The forward pass: frames, velocities, accelerations (qdd may be NULL: bias only) and
 * the coordinates' twists, the base accelerating at a_base. */
#if D == 6
/* one module: its frame, velocities and accelerations from its parent's (P, R, w, v, a,
 * alpha) and its nv coordinates (q, qd, qdd at the module's; qd, qdd may be NULL).
 * Inlined with nv a constant (2 or 3), so that its small loops unroll. */
ARM_ALWAYS_INLINE void FN(kinematics_body)(ArmModuleMap map, const int nv, const double *q, const double *qd,
                                            const double *qdd, const double *Pp, const double *Rp,
                                            const double *wp, const double *vp, const double *ap,
                                            const double *alp, ArmBody *b) {
  ArmJoint j;
  arm_joint_map(map, nv, q, qd, &j);
  double qdl[3] = {0, 0, 0}, qddl[3] = {0, 0, 0};
  for (int c = 0; c < nv; c++) {
    if (qd) qdl[c] = qd[c];
    if (qdd) qddl[c] = qdd[c];
  }
  double pd[3], wl[3], pdd[3], all[3];
  matvec(j.Jp, qdl, pd);
  matvec(j.Jw, qdl, wl);
  matvec(j.Jp, qddl, pdd);
  matvec(j.Jw, qddl, all);
  for (int i = 0; i < 3; i++) { pdd[i] += j.bp[i]; all[i] += j.ba[i]; }
  double rp[3], Rwl[3], Rpd[3], Rpdd[3], Rall[3], t1[3], t2[3];
  matvec(Rp, j.p, rp);
  matvec(Rp, wl, Rwl);
  matvec(Rp, pd, Rpd);
  matvec(Rp, pdd, Rpdd);
  matvec(Rp, all, Rall);
  for (int i = 0; i < 3; i++) b->P[i] = Pp[i] + rp[i];
  matmul(Rp, j.R, b->R);
  for (int i = 0; i < 3; i++) b->w[i] = wp[i] + Rwl[i];
  cross(wp, rp, t1);
  for (int i = 0; i < 3; i++) b->v[i] = vp[i] + t1[i] + Rpd[i];
  cross(wp, Rwl, t1);
  for (int i = 0; i < 3; i++) b->al[i] = alp[i] + t1[i] + Rall[i];
  /* a = a_p + alpha_p x r + w_p x (w_p x r) + 2 w_p x (R pd) + R pdd */
  cross(alp, rp, t1);
  cross(wp, rp, t2);
  double t3[3], t4[3];
  cross(wp, t2, t3);
  cross(wp, Rpd, t4);
  for (int i = 0; i < 3; i++) b->a[i] = ap[i] + t1[i] + t3[i] + 2 * t4[i] + Rpdd[i];
  b->zb[0] = Rp[2], b->zb[1] = Rp[5], b->zb[2] = Rp[8];
  /* the coordinates' twists at the origin: omega_c = R_p Jw_c, v_O,c = R_p Jp_c - omega_c x P */
  for (int c = 0; c < nv; c++) {
    double *tw = b->S[c];
    const double jw[3] = {j.Jw[c], j.Jw[3 + c], j.Jw[6 + c]};
    const double jp[3] = {j.Jp[c], j.Jp[3 + c], j.Jp[6 + c]};
    matvec(Rp, jw, tw);
    matvec(Rp, jp, tw + 3);
    cross(tw, b->P, t1);
    for (int i = 0; i < 3; i++) tw[3 + i] -= t1[i];
  }
}

static void FN(kinematics)(const ArmModel *m, ArmBody *B, const double *q, const double *qd,
                          const double *qdd, const double *a_base) {
  static const double zero[3] = {0, 0, 0}, one[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double *Pp = zero, *Rp = one, *wp = zero, *vp = zero, *ap = a_base, *alp = zero;
  for (int k = 0; k < m->n; k++) {
    ArmBody *b = &B[k];
    const int o = m->qadr[k];
    const double *qk = q + o, *qdk = qd ? qd + o : NULL, *qddk = qdd ? qdd + o : NULL;
    if (m->nv[k] == 3) FN(kinematics_body)(m->map, 3, qk, qdk, qddk, Pp, Rp, wp, vp, ap, alp, b);
    else FN(kinematics_body)(m->map, 2, qk, qdk, qddk, Pp, Rp, wp, vp, ap, alp, b);
    Pp = b->P, Rp = b->R, wp = b->w, vp = b->v, ap = b->a, alp = b->al;
  }
}
#else
/* In the x-z plane a frame is a turn about y by an angle (cos c, sin s: local (x, z)
 * goes to (c x + s z, -s x + c z)), an angular velocity a rate about y, and w x r =
 * w (r_z, -r_x); the bodies' three-dimensional fields are filled from these for the
 * passes that read them (RNEA's, the energies') */
static void FN(kinematics)(const ArmModel *m, ArmBody *B, const double *q, const double *qd,
                          const double *qdd, const double *a_base) {
  double px = 0, pz = 0, c = 1, s = 0, w = 0, vx = 0, vz = 0, al = 0, ax = a_base[0], az = a_base[2];
  for (int k = 0; k < m->n; k++) {
    ArmBody *b = &B[k];
    const int o = m->qadr[k];
    ArmJointPlane j;
    arm_joint_plane(m->map, q + o, qd ? qd + o : NULL, &j);
    const double sd = qd ? qd[o] : 0, bd = qd ? qd[o + 1] : 0, sdd = qdd ? qdd[o] : 0, bdd = qdd ? qdd[o + 1] : 0;
    /* local: the tip (x, z), its velocity and acceleration, in the base frame */
    const double lx = j.x, lz = j.z;
    const double pdx = j.xs * sd + j.xb * bd, pdz = j.zs * sd + j.zb * bd;
    const double pddx = j.xs * sdd + j.xb * bdd + j.bx, pddz = j.zs * sdd + j.zb * bdd + j.bz;
    /* turned into the world by the parent's frame */
    const double rx = c * lx + s * lz, rz = -s * lx + c * lz;
    const double Rpdx = c * pdx + s * pdz, Rpdz = -s * pdx + c * pdz;
    const double Rpddx = c * pddx + s * pddz, Rpddz = -s * pddx + c * pddz;
    const double Px = px + rx, Pz = pz + rz;
    const double cn = c * j.c - s * j.s, sn = s * j.c + c * j.s;
    const double W = w + bd, AL = al + bdd;
    const double Vx = vx + w * rz + Rpdx, Vz = vz - w * rx + Rpdz;
    /* a = a_p + alpha_p x r - w_p^2 r + 2 w_p x (R pd) + R pdd */
    const double Ax = ax + al * rz - w * w * rx + 2 * w * Rpdz + Rpddx;
    const double Az = az - al * rx - w * w * rz - 2 * w * Rpdx + Rpddz;
    /* the twists at the origin: s moves the tip along R_p Jp_s, b turns it about y and
     * moves it along R_p Jp_b; v_O = that - omega x P */
    memset(b->S, 0, sizeof b->S[0] * 2);
    b->S[0][3] = c * j.xs + s * j.zs;
    b->S[0][5] = -s * j.xs + c * j.zs;
    b->S[1][1] = 1;
    b->S[1][3] = c * j.xb + s * j.zb - Pz;
    b->S[1][5] = -s * j.xb + c * j.zb + Px;
    b->P[0] = Px, b->P[1] = 0, b->P[2] = Pz;
    b->R[0] = cn, b->R[1] = 0, b->R[2] = sn, b->R[3] = 0, b->R[4] = 1, b->R[5] = 0;
    b->R[6] = -sn, b->R[7] = 0, b->R[8] = cn;
    b->w[0] = 0, b->w[1] = W, b->w[2] = 0;
    b->v[0] = Vx, b->v[1] = 0, b->v[2] = Vz;
    b->al[0] = 0, b->al[1] = AL, b->al[2] = 0;
    b->a[0] = Ax, b->a[1] = a_base[1], b->a[2] = Az;
    b->zb[0] = s, b->zb[1] = 0, b->zb[2] = c;
    px = Px, pz = Pz, c = cn, s = sn, w = W, vx = Vx, vz = Vz, al = AL, ax = Ax, az = Az;
  }
}
#endif

/* a body's spatial inertia at the origin (D x D, row major): mass m at P with the plate's
 * inertia J = I (1 + r3 r3^T), [[J - m [P]x^2, m [P]x], [-m [P]x, m 1]] */
static void FN(body_inertia)(double mk, double I, const double *P, const double *R, double *X) {
#if D == 6
  const double pp = P[0] * P[0] + P[1] * P[1] + P[2] * P[2];
  const double Px[9] = {0, -P[2], P[1], P[2], 0, -P[0], -P[1], P[0], 0};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      X[6 * i + j] = I * ((i == j) + R[3 * i + 2] * R[3 * j + 2]) + mk * ((i == j) * pp - P[i] * P[j]);
      X[6 * i + 3 + j] = mk * Px[3 * i + j];
      X[6 * (3 + i) + j] = -mk * Px[3 * i + j];
      X[6 * (3 + i) + 3 + j] = mk * (i == j);
    }
#else
  /* about y the plate's inertia is I (its axis r3 lies in the plane) */
  (void)R;
  const double x = P[0], z = P[2];
  X[0] = I + mk * (x * x + z * z), X[1] = mk * z, X[2] = -mk * x;
  X[3] = mk * z, X[4] = mk, X[5] = 0;
  X[6] = -mk * x, X[7] = 0, X[8] = mk;
#endif
}

/* adds the payload's spatial inertia to body k's X (D x D at the origin): mass m_p at
 * its centre c, inertia J about c */
static void FN(payload_inertia)(const ArmModel *m, const ArmBody *b, double *X) {
  Payload pl;
  payload_at(m, b, &pl);
  const double mp = m->pay_mass, *c = pl.c;
#if D == 6
  const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  const double Cx[9] = {0, -c[2], c[1], c[2], 0, -c[0], -c[1], c[0], 0};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      X[6 * i + j] += pl.J[3 * i + j] + mp * ((i == j) * cc - c[i] * c[j]);
      X[6 * i + 3 + j] += mp * Cx[3 * i + j];
      X[6 * (3 + i) + j] -= mp * Cx[3 * i + j];
      X[6 * (3 + i) + 3 + j] += mp * (i == j);
    }
#else
  const double x = c[0], z = c[2];
  X[0] += pl.J[4] + mp * (x * x + z * z), X[1] += mp * z, X[2] -= mp * x;
  X[3] += mp * z, X[4] += mp;
  X[6] -= mp * x, X[8] += mp;
#endif
}

/* a body's velocity-product force v x* (I v) (D components) */
static void FN(velocity_force)(const ArmModel *m, int k, const ArmBody *b, double *f) {
#if D == 6
  velocity_force(m, k, b, f);
#else
  /* h = m v, L_y = I w + (P x h)_y; v_O = v - w x P; (w x L + v_O x h, w x h) */
  const double mk = m->mass[k], w = b->w[1], hx = mk * b->v[0], hz = mk * b->v[2];
  const double vOx = b->v[0] - w * b->P[2], vOz = b->v[2] + w * b->P[0];
  f[0] = vOz * hx - vOx * hz;
  f[1] = w * hz;
  f[2] = -w * hx;
  if (has_payload(m, k)) { /* h = m_p (v + w x e), e = d r3 in the plane */
    const double ex = m->pay_offset * b->R[2], ez = m->pay_offset * b->R[8];
    const double px = m->pay_mass * (b->v[0] + w * ez), pz = m->pay_mass * (b->v[2] - w * ex);
    f[0] += vOz * px - vOx * pz;
    f[1] += w * pz;
    f[2] -= w * px;
  }
#endif
}

/* One body of the articulated pass inward (nv a constant, inlined): its articulated
 * inertia IA and bias pA from its own and the child's passed on (Ia, pa, updated in place
 * for its parent); U D^-1, D^-1 u and c kept in the body for the pass outward. Ak is the
 * body's spatial bias acceleration in, its parent's out. -1 when D is not positive
 * definite. */
ARM_ALWAYS_INLINE int FN(articulated_body)(const ArmModel *m, ArmBody *b, int k, const int nv,
                                            const double *a_base, const double *tau, int loads, double *Ia,
                                            double *pa, double *Ak) {
  double IA[D * D], pA[D], fv[D];
  FN(body_inertia)(m->mass[k], m->inertia[k], b->P, b->R, IA);
  if (has_payload(m, k)) FN(payload_inertia)(m, b, IA);
  FN(velocity_force)(m, k, b, fv);
  for (int i = 0; i < D; i++) pA[i] = fv[i] - (loads ? b->fext[SIX(i)] : 0) + pa[i];
  for (int i = 0; i < D * D; i++) IA[i] += Ia[i];
  /* U = IA S (D x nv), D = S^T U, u = tau - S^T pA */
  double U[D * 3], Dm[9], u[3]; /* Dm: 3 x 3 row major, nv x nv used */
  for (int i = 0; i < D; i++)
    for (int c = 0; c < nv; c++) {
      double e = 0;
      for (int j = 0; j < D; j++) e += IA[D * i + j] * b->S[c][SIX(j)];
      U[3 * i + c] = e;
    }
  for (int c = 0; c < nv; c++) {
    double e = 0;
    for (int j = 0; j < D; j++) e += b->S[c][SIX(j)] * pA[j];
    u[c] = tau[c] - e;
    for (int l = c; l < nv; l++) {
      double f = 0;
      for (int j = 0; j < D; j++) f += b->S[c][SIX(j)] * U[3 * j + l];
      Dm[3 * c + l] = Dm[3 * l + c] = f;
    }
    if (c > 0) Dm[4 * c] += m->armature[k];
  }
  /* D^-1 [U^T u] by its Cholesky factor */
  double X[3 * (D + 1)];
  for (int c = 0; c < nv; c++) {
    for (int j = 0; j < D; j++) X[(D + 1) * c + j] = U[3 * j + c];
    X[(D + 1) * c + D] = u[c];
  }
  if (cholesky_small(nv, Dm, X, D + 1) != 0) return -1;
  for (int c = 0; c < nv; c++) {
    for (int j = 0; j < D; j++) b->DU[c][j] = X[(D + 1) * c + j];
    b->Du[c] = X[(D + 1) * c + D];
  }
  /* c = A_k - A_{k-1} at qdd = 0 */
  double Ap[6] = {0, 0, 0, a_base[0], a_base[1], a_base[2]};
  if (k > 0) spatial_accel(b - 1, Ap);
  for (int i = 0; i < 6; i++) b->c[i] = Ak[i] - Ap[i], Ak[i] = Ap[i];
  if (k == 0) return 0;
  /* passed on: Ia = IA - U D^-1 U^T, pa = pA + Ia c + U D^-1 u */
  for (int i = 0; i < D; i++) /* symmetric: the upper triangle, mirrored */
    for (int j = i; j < D; j++) {
      double e = IA[D * i + j];
      for (int c = 0; c < nv; c++) e -= U[3 * i + c] * b->DU[c][j];
      Ia[D * i + j] = Ia[D * j + i] = e;
    }
  for (int i = 0; i < D; i++) {
    double e = pA[i];
    for (int c = 0; c < nv; c++) e += U[3 * i + c] * b->Du[c];
    for (int j = 0; j < D; j++) e += Ia[D * i + j] * b->c[SIX(j)];
    pa[i] = e;
  }
  return 0;
}

/* outward, one body: a' = a_parent + c, qdd = D^-1 u - D^-1 U^T a', a = a' + S qdd */
ARM_ALWAYS_INLINE void FN(articulated_out)(const ArmBody *b, const int nv, double *a, double *qdd) {
  for (int i = 0; i < D; i++) a[i] += b->c[SIX(i)];
  double x[3];
  for (int c = 0; c < nv; c++) {
    double e = b->Du[c];
    for (int j = 0; j < D; j++) e -= b->DU[c][j] * a[j];
    x[c] = e;
  }
  for (int c = 0; c < nv; c++) {
    qdd[c] = x[c];
    for (int i = 0; i < D; i++) a[i] += b->S[c][SIX(i)] * x[c];
  }
}

/* Forward dynamics after arm_kinematics at qdd = 0 (the frames, the twists S and the bias
 * accelerations, the base accelerating at a_base) and the loads: tau (nq) in, qdd (nq)
 * out, may be the same array; the bodies' loads (fext) read when `loads`. Per module, its
 * nv coordinates (2 in the plane); an armature adds to D's bend diagonal. -1 when a D is
 * not positive definite. */
static int FN(articulated)(const ArmModel *m, ArmBody *B, const double *a_base, const double *tau,
                           int loads, double *qdd) {
  double Ia[D * D] = {0}, pa[D] = {0}; /* the child's articulated inertia and bias, passed on */
  double Ak[6];                        /* this body's spatial bias acceleration, then its parent's */
  spatial_accel(&B[m->n - 1], Ak);
  for (int k = m->n - 1; k >= 0; k--) {
    const int o = m->qadr[k];
    const int rc = D == 6 && m->nv[k] == 3
                       ? FN(articulated_body)(m, &B[k], k, 3, a_base, tau + o, loads, Ia, pa, Ak)
                       : FN(articulated_body)(m, &B[k], k, 2, a_base, tau + o, loads, Ia, pa, Ak);
    if (rc) return -1;
  }
  const double base[6] = {0, 0, 0, a_base[0], a_base[1], a_base[2]};
  double a[D];
  for (int i = 0; i < D; i++) a[i] = base[SIX(i)];
  for (int k = 0; k < m->n; k++) {
    const int o = m->qadr[k];
    if (D == 6 && m->nv[k] == 3) FN(articulated_out)(&B[k], 3, a, qdd + o);
    else FN(articulated_out)(&B[k], 2, a, qdd + o);
  }
  return 0;
}

/* M(q) + B factored by the articulated pass at rest (no bias, no loads): per module,
 * its twists S, U = IA S, D = S^T U + armature + B_k, D^-1 and D^-1 U^T, the articulated
 * inertia passed on IA - U D^-1 U^T. After arm_kinematics at q (at rest). -1 when a D
 * is not positive definite. */
static int FN(mass_factor)(const ArmModel *m, const ArmBody *B, const double *Bl, ArmFactorBody *F) {
  double Ia[D * D] = {0};
  for (int k = m->n - 1; k >= 0; k--) {
    const int nv = m->nv[k];
    const ArmBody *b = &B[k];
    ArmFactorBody *f = &F[k];
    double IA[D * D], Dm[9], X[3 * (D + 3)];
    FN(body_inertia)(m->mass[k], m->inertia[k], b->P, b->R, IA);
    if (has_payload(m, k)) FN(payload_inertia)(m, b, IA);
    for (int i = 0; i < D * D; i++) IA[i] += Ia[i];
    for (int c = 0; c < nv; c++)
      for (int i = 0; i < D; i++) f->S[c][i] = b->S[c][SIX(i)];
    for (int i = 0; i < D; i++)
      for (int c = 0; c < nv; c++) {
        double e = 0;
        for (int j = 0; j < D; j++) e += IA[D * i + j] * f->S[c][j];
        f->U[i][c] = e;
      }
    const int nc = D + nv;
    for (int c = 0; c < nv; c++) {
      for (int l = 0; l < nv; l++) {
        double e = Bl[9 * k + 3 * c + l];
        for (int j = 0; j < D; j++) e += f->S[c][j] * f->U[j][l];
        Dm[3 * c + l] = e;
        X[nc * c + D + l] = c == l;
      }
      Dm[4 * c] += c > 0 ? m->armature[k] : 0; /* the rods' armature, as in the pass above */
      for (int j = 0; j < D; j++) X[nc * c + j] = f->U[j][c];
    }
    if (cholesky_small(nv, Dm, X, nc) != 0) return -1;
    for (int c = 0; c < nv; c++) {
      for (int j = 0; j < D; j++) f->DU[c][j] = X[nc * c + j];
      for (int l = 0; l < nv; l++) f->Dinv[3 * c + l] = X[nc * c + D + l];
    }
    if (k == 0) break;
    for (int i = 0; i < D; i++)
      for (int j = i; j < D; j++) {
        double e = IA[D * i + j];
        for (int c = 0; c < nv; c++) e -= f->U[i][c] * f->DU[c][j];
        Ia[D * i + j] = Ia[D * j + i] = e;
      }
  }
  return 0;
}

/* x := (M + B)^-1 x by the factor: inward u = x - S^T pa, D^-1 u, pa += U D^-1 u;
 * outward x = D^-1 u - D^-1 U^T a, a += S x */
static void FN(mass_solve)(const ArmModel *m, const ArmFactorBody *F, double *x) {
  double pa[D] = {0}, a[D] = {0};
  for (int k = m->n - 1; k >= 0; k--) {
    const ArmFactorBody *f = &F[k];
    const int nv = m->nv[k];
    double *xk = x + m->qadr[k], u[3];
    for (int c = 0; c < nv; c++) {
      double e = xk[c];
      for (int i = 0; i < D; i++) e -= f->S[c][i] * pa[i];
      u[c] = e;
    }
    for (int c = 0; c < nv; c++) {
      double e = 0;
      for (int l = 0; l < nv; l++) e += f->Dinv[3 * c + l] * u[l];
      xk[c] = e;
    }
    for (int i = 0; i < D; i++)
      for (int c = 0; c < nv; c++) pa[i] += f->U[i][c] * xk[c];
  }
  for (int k = 0; k < m->n; k++) {
    const ArmFactorBody *f = &F[k];
    const int nv = m->nv[k];
    double *xk = x + m->qadr[k];
    for (int c = 0; c < nv; c++) {
      double e = xk[c];
      for (int j = 0; j < D; j++) e -= f->DU[c][j] * a[j];
      xk[c] = e;
    }
    for (int c = 0; c < nv; c++)
      for (int i = 0; i < D; i++) a[i] += f->S[c][i] * xk[c];
  }
}

#undef SIX
#undef FN
#undef ABA_CAT
#undef ABA_CAT2
