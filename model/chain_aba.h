/* Featherstone's articulated-body pass over spatial vectors of D components, included
 * by chain.c once with D = 6 and once with D = 3 (an arm in its x-z plane: components
 * 1, 3, 5 of the six, omega_y, v_x, v_z; the others are 0 there). Needs chain.c's
 * spatial_accel, velocity_force and cholesky_small. */
#ifndef D
#error "chain_aba.h: define D (3 or 6) before including it"
#endif

#define ABA_CAT2(a, b) a##_##b
#define ABA_CAT(a, b) ABA_CAT2(a, b)
#define FN(name) ABA_CAT(name, D)
/* the six-component index of component i */
#define SIX(i) (D == 6 ? (i) : 2 * (i) + 1)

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

/* Forward dynamics after arm_kinematics at qdd = 0 (the frames, the twists S and the bias
 * accelerations, the base accelerating at a_base) and the loads: tau (nq) in, qdd (nq)
 * out, may be the same array. Per module, its nv coordinates; an armature adds to D's
 * bend diagonal. -1 when a D is not positive definite. */
static int FN(articulated)(const ArmModel *m, ArmBody *B, const double *a_base, const double *tau,
                           double *qdd) {
  double Ia[D * D] = {0}, pa[D] = {0}; /* the child's articulated inertia and bias, passed on */
  double Ak[6];                        /* this body's spatial bias acceleration, then its parent's */
  spatial_accel(&B[m->n - 1], Ak);
  for (int k = m->n - 1; k >= 0; k--) {
    ArmBody *b = &B[k];
    const int nv = m->nv[k], o = m->qadr[k];
    double IA[D * D], pA[D], f6[6];
    FN(body_inertia)(m->mass[k], m->inertia[k], b->P, b->R, IA);
    velocity_force(m, k, b, f6);
    for (int i = 0; i < D; i++) pA[i] = f6[SIX(i)] - b->fext[SIX(i)] + pa[i];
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
      u[c] = tau[o + c] - e;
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
    if (k == 0) break;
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
  }
  /* outward: a' = a_parent + c, qdd = D^-1 u - D^-1 U^T a', a = a' + S qdd */
  const double base[6] = {0, 0, 0, a_base[0], a_base[1], a_base[2]};
  double a[D];
  for (int i = 0; i < D; i++) a[i] = base[SIX(i)];
  for (int k = 0; k < m->n; k++) {
    const ArmBody *b = &B[k];
    const int nv = m->nv[k], o = m->qadr[k];
    for (int i = 0; i < D; i++) a[i] += b->c[SIX(i)];
    double x[3];
    for (int c = 0; c < nv; c++) {
      double e = b->Du[c];
      for (int j = 0; j < D; j++) e -= b->DU[c][j] * a[j];
      x[c] = e;
    }
    for (int c = 0; c < nv; c++) {
      qdd[o + c] = x[c];
      for (int i = 0; i < D; i++) a[i] += b->S[c][SIX(i)] * x[c];
    }
  }
  return 0;
}

#undef SIX
#undef FN
#undef ABA_CAT
#undef ABA_CAT2
