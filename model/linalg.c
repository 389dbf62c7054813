/* Dense solves. Small systems on SUNDIALS 6.4's dense kernels (SUNDlsMat_*), which
 * address a matrix by column pointers kept on the stack; large ones on LAPACK from the
 * serial OpenBLAS, loaded at the first large solve (linalg.h says why). Nothing here
 * allocates per call. */
#include "linalg.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdlib.h>
#include <sundials/sundials_dense.h>

_Static_assert(sizeof(sunindextype) == sizeof(int64_t), "SUNDIALS built with 64-bit indices");

struct ArmLU {
  int n;
  int64_t piv[ARM_DENSE_MAX];  /* the small path's */
  int ipiv[ARM_DENSE_MAX];     /* LAPACK's */
};

/* --- LAPACK, from the serial OpenBLAS, on first use --- */

typedef void Lapack3(const char *, const int *, double *, const int *, int *);
typedef void LapackTrs(const char *, const int *, const int *, const double *, const int *,
                       double *, const int *, int *);
typedef void LapackTrsPiv(const char *, const int *, const int *, const double *, const int *,
                          const int *, double *, const int *, int *);
typedef void LapackTrf(const int *, const int *, double *, const int *, int *, int *);
typedef void LapackGeev(const char *, const char *, const int *, double *, const int *, double *, double *,
                        double *, const int *, double *, const int *, double *, const int *, int *);
static struct {
  Lapack3 *potrf;
  LapackTrs *potrs;
  LapackTrf *getrf;
  LapackTrsPiv *getrs;
  LapackGeev *geev;
} lapack;
static pthread_once_t lapack_once = PTHREAD_ONCE_INIT;

static void lapack_load(void) {
#ifdef ARM_OPENBLAS_SERIAL
  /* the serial build: OpenBLAS' threaded ones start a pool when they load */
  void *h = dlopen(ARM_OPENBLAS_SERIAL, RTLD_NOW | RTLD_LOCAL);
  if (!h) return;
  lapack.potrf = (Lapack3 *)dlsym(h, "dpotrf_");
  lapack.potrs = (LapackTrs *)dlsym(h, "dpotrs_");
  lapack.getrf = (LapackTrf *)dlsym(h, "dgetrf_");
  lapack.getrs = (LapackTrsPiv *)dlsym(h, "dgetrs_");
  lapack.geev = (LapackGeev *)dlsym(h, "dgeev_");
  if (!lapack.potrf || !lapack.potrs || !lapack.getrf || !lapack.getrs) lapack.potrf = NULL;
#endif
}

static int large(int n) {
  if (n <= ARM_SMALL_DENSE) return 0;
  pthread_once(&lapack_once, lapack_load);
  return lapack.potrf != NULL; /* without OpenBLAS, SUNDIALS' kernels at every order */
}

int arm_linalg_large_path(void) { return large(ARM_DENSE_MAX); }

static void columns(double *A, int n, double **col) {
  for (int j = 0; j < n; j++) col[j] = A + (size_t)j * n;
}

int arm_cholesky_solve(double *M, int n, double *b) {
  if (n < 1 || n > ARM_DENSE_MAX) return -1;
  if (large(n)) { /* symmetric: row major is column major */
    int info = 0, one = 1;
    lapack.potrf("L", &n, M, &n, &info);
    if (info != 0) return -1;
    lapack.potrs("L", &n, &one, M, &n, b, &n, &info);
    return info == 0 ? 0 : -1;
  }
  double *col[ARM_DENSE_MAX];
  columns(M, n, col);
  if (SUNDlsMat_densePOTRF(col, n) != 0) return -1;
  SUNDlsMat_densePOTRS(col, n, b);
  return 0;
}

ArmLU *arm_lu_create(int n) {
  if (n < 1 || n > ARM_DENSE_MAX) return NULL;
  ArmLU *lu = malloc(sizeof *lu);
  if (lu) lu->n = n;
  return lu;
}

void arm_lu_free(ArmLU *lu) { free(lu); }

int arm_lu_factor(ArmLU *lu, double *A) {
  int n = lu->n;
  if (large(n)) { /* row major A is column major A^T: factor that, solve transposed */
    int info = 0;
    lapack.getrf(&n, &n, A, &n, lu->ipiv, &info);
    return info == 0 ? 0 : -1;
  }
  double *col[ARM_DENSE_MAX];
  for (int i = 0; i < n; i++) /* row major to column major, in place */
    for (int j = i + 1; j < n; j++) {
      const double t = A[(size_t)i * n + j];
      A[(size_t)i * n + j] = A[(size_t)j * n + i];
      A[(size_t)j * n + i] = t;
    }
  columns(A, n, col);
  return SUNDlsMat_denseGETRF(col, n, n, lu->piv) == 0 ? 0 : -1;
}

int arm_lu_solve(const ArmLU *lu, const double *A, double *b) {
  int n = lu->n;
  if (large(n)) {
    int info = 0, one = 1;
    lapack.getrs("T", &n, &one, A, &n, lu->ipiv, b, &n, &info);
    return info == 0 ? 0 : -1;
  }
  double *col[ARM_DENSE_MAX];
  columns((double *)A, n, col); /* GETRS reads the factors, it does not write them */
  SUNDlsMat_denseGETRS(col, n, (int64_t *)lu->piv, b);
  return 0;
}

int arm_lapack_eigenvalues(double *A, int n, double *re, double *im) {
  if (n < ARM_EIGEN_LAPACK_MIN || n > 2 * ARM_DENSE_MAX || !large(ARM_DENSE_MAX) || !lapack.geev) return 1;
  /* the eigenvalues of A^T are A's: row major serves as column major */
  int info = 0, lwork = -1, one = 1;
  double query = 0;
  lapack.geev("N", "N", &n, A, &n, re, im, NULL, &one, NULL, &one, &query, &lwork, &info);
  if (info != 0) return -1;
  lwork = (int)query;
  double *work = malloc(sizeof(double) * (size_t)lwork);
  if (!work) return -1;
  lapack.geev("N", "N", &n, A, &n, re, im, NULL, &one, NULL, &one, work, &lwork, &info);
  free(work);
  return info == 0 ? 0 : -1;
}
