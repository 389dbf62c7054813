/* Dense solves on SUNDIALS 6.4's dense kernels (SUNDlsMat_*), which address a matrix
 * by column pointers: those live on the stack, so nothing here allocates per call. */
#include "linalg.h"

#include <stdlib.h>
#include <sundials/sundials_dense.h>

_Static_assert(sizeof(sunindextype) == sizeof(int64_t), "SUNDIALS built with 64-bit indices");

struct ArmLU {
  int n;
  int64_t piv[ARM_DENSE_MAX];
};

static void columns(double *A, int n, double **col) {
  for (int j = 0; j < n; j++) col[j] = A + (size_t)j * n;
}

int arm_cholesky_solve(double *M, int n, double *b) {
  double *col[ARM_DENSE_MAX];
  if (n < 1 || n > ARM_DENSE_MAX) return -1;
  columns(M, n, col); /* symmetric: its rows are its columns */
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
  const int n = lu->n;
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
  double *col[ARM_DENSE_MAX];
  columns((double *)A, lu->n, col); /* GETRS reads the factors, it does not write them */
  SUNDlsMat_denseGETRS(col, lu->n, (int64_t *)lu->piv, b);
  return 0;
}
