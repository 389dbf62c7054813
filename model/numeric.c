/* GSL 2.7: nonlinear least squares (calibrate), eigenvalues (modes) and random numbers,
 * the Cholesky factor and quantiles (uncertainty), on GSL's own
 * CBLAS: these systems are a few unknowns, and a BLAS thread pool would be paid at the
 * start of every command. The one file that uses GSL. */
#include "numeric.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <gsl/gsl_version.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* GSL's default handler aborts the process; a server must report and carry on */
static void setup_once(void) {
  static int done = 0;
  if (!done) {
    gsl_set_error_handler_off();
    done = 1;
  }
}

/* --- least squares --- */

typedef struct {
  ArmResidualFn f;
  void *ctx;
  int nr;
  double *rp, *rm;   /* nr each, for the Jacobian */
} LsqCtx;

/* Steady states come from an iterative solve (KINSOL, warm-started) whose answer is
 * exact only to its tolerance; GSL's own forward differences (step sqrt(eps) |x|) land in
 * that noise. Central differences over a fixed step in x (the logarithm of a parameter,
 * so a relative 1e-5) are accurate to ~1e-10 instead. */
#define LSQ_FD_STEP 1e-5

/* A residual that cannot be evaluated (a steady state that does not converge) becomes a
 * large one, so the trust region rejects the step instead of the driver aborting. */
static int lsq_f(const gsl_vector *x, void *params, gsl_vector *r) {
  const LsqCtx *c = params;
  int bad = c->f(x->data, r->data, c->ctx);
  if (bad)
    for (int i = 0; i < c->nr; i++) r->data[i] = 1e4;
  return GSL_SUCCESS;
}

static int lsq_df(const gsl_vector *x, void *params, gsl_matrix *J) {
  const LsqCtx *c = params;
  double xs[64];
  const int nx = (int)x->size;
  for (int j = 0; j < nx; j++) xs[j] = x->data[j];
  for (int j = 0; j < nx; j++) {
    xs[j] = x->data[j] + LSQ_FD_STEP;
    int bad = c->f(xs, c->rp, c->ctx);
    xs[j] = x->data[j] - LSQ_FD_STEP;
    bad |= c->f(xs, c->rm, c->ctx);
    xs[j] = x->data[j];
    if (bad) return GSL_EDOM;
    for (int i = 0; i < c->nr; i++)
      gsl_matrix_set(J, (size_t)i, (size_t)j, (c->rp[i] - c->rm[i]) / (2 * LSQ_FD_STEP));
  }
  return GSL_SUCCESS;
}

int arm_least_squares(ArmResidualFn f, void *ctx, int nx, int nr, double *x, int max_iter,
                      double *cov, double *chi2, int *iterations, ArmError *err) {
  setup_once();
  if (nr < nx) return arm_fail(err, "", "least squares: %d residuals for %d unknowns", nr, nx);
  if (nx > 64) return arm_fail(err, "", "least squares: more than 64 unknowns");
  double *scratch = malloc(sizeof(double) * 2 * (size_t)nr);
  if (!scratch) return arm_fail(err, "", "least squares: out of memory");
  LsqCtx c = {f, ctx, nr, scratch, scratch + nr};
  gsl_multifit_nlinear_fdf fdf = {0};
  fdf.f = lsq_f;
  fdf.df = lsq_df;
  fdf.n = (size_t)nr;
  fdf.p = (size_t)nx;
  fdf.params = &c;
  gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
  par.scale = gsl_multifit_nlinear_scale_more;
  gsl_multifit_nlinear_workspace *w =
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, (size_t)nr, (size_t)nx);
  if (!w) {
    free(scratch);
    return arm_fail(err, "", "least squares: out of memory");
  }
  gsl_vector_view xv = gsl_vector_view_array(x, (size_t)nx);
  int info = 0, rc = 0;
  int status = gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
  if (status == GSL_SUCCESS)
    status = gsl_multifit_nlinear_driver((size_t)max_iter, 1e-10, 1e-12, 0.0, NULL, NULL, &info, w);
  /* no progress means no step lowers |r| any further: at the optimum, to round-off (the
   * driver reports a first iteration without progress as GSL_EMAXITER, info ENOPROG) */
  if (status == GSL_EMAXITER && info == GSL_ENOPROG) status = GSL_SUCCESS;
  if (status != GSL_SUCCESS && status != GSL_ENOPROG) {
    rc = arm_fail(err, "", "least squares: %s after %zu iterations", gsl_strerror(status),
                    gsl_multifit_nlinear_niter(w));
  }
  memcpy(x, gsl_multifit_nlinear_position(w)->data, sizeof(double) * (size_t)nx);
  gsl_vector *r = gsl_multifit_nlinear_residual(w);
  if (chi2) gsl_blas_ddot(r, r, chi2);
  if (iterations) *iterations = (int)gsl_multifit_nlinear_niter(w);
  if (cov) {
    gsl_matrix_view cv = gsl_matrix_view_array(cov, (size_t)nx, (size_t)nx);
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, &cv.matrix);
  }
  gsl_multifit_nlinear_free(w);
  free(scratch);
  return rc;
}

/* --- eigenvalues --- */

int arm_eigen_nonsymm(double *A, int n, double *re, double *im, double *vre, double *vim) {
  setup_once();
  gsl_matrix_view a = gsl_matrix_view_array(A, (size_t)n, (size_t)n);
  gsl_vector_complex *ev = gsl_vector_complex_alloc((size_t)n);
  gsl_matrix_complex *V = gsl_matrix_complex_alloc((size_t)n, (size_t)n);
  gsl_eigen_nonsymmv_workspace *w = gsl_eigen_nonsymmv_alloc((size_t)n);
  int rc = -1;
  if (ev && V && w && gsl_eigen_nonsymmv(&a.matrix, ev, V, w) == GSL_SUCCESS) {
    for (int k = 0; k < n; k++) {
      gsl_complex z = gsl_vector_complex_get(ev, (size_t)k);
      re[k] = GSL_REAL(z);
      im[k] = GSL_IMAG(z);
      for (int j = 0; j < n; j++) {
        gsl_complex v = gsl_matrix_complex_get(V, (size_t)j, (size_t)k);
        vre[j * n + k] = GSL_REAL(v);
        vim[j * n + k] = GSL_IMAG(v);
      }
    }
    rc = 0;
  }
  gsl_eigen_nonsymmv_free(w);
  gsl_matrix_complex_free(V);
  gsl_vector_complex_free(ev);
  return rc;
}

int arm_eigenvalues(double *A, int n, double *re, double *im) {
  setup_once();
  gsl_matrix_view a = gsl_matrix_view_array(A, (size_t)n, (size_t)n);
  gsl_vector_complex *ev = gsl_vector_complex_alloc((size_t)n);
  gsl_eigen_nonsymm_workspace *w = gsl_eigen_nonsymm_alloc((size_t)n);
  int rc = -1;
  if (ev && w && gsl_eigen_nonsymm(&a.matrix, ev, w) == GSL_SUCCESS) {
    for (int k = 0; k < n; k++) {
      gsl_complex z = gsl_vector_complex_get(ev, (size_t)k);
      re[k] = GSL_REAL(z);
      im[k] = GSL_IMAG(z);
    }
    rc = 0;
  }
  gsl_eigen_nonsymm_free(w);
  gsl_vector_complex_free(ev);
  return rc;
}

/* --- random numbers and statistics (uncertainty) --- */

int arm_cholesky(double *A, int n) {
  setup_once();
  gsl_matrix_view a = gsl_matrix_view_array(A, (size_t)n, (size_t)n);
  if (gsl_linalg_cholesky_decomp1(&a.matrix) != GSL_SUCCESS) return -1;
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) A[i * n + j] = 0; /* GSL leaves L^T above */
  return 0;
}

int arm_gaussians(unsigned long seed, double *z, int n) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  if (!r) return -1;
  gsl_rng_set(r, seed);
  for (int i = 0; i < n; i++) z[i] = gsl_ran_gaussian(r, 1.0);
  gsl_rng_free(r);
  return 0;
}

ArmRng *arm_rng_create(unsigned long seed) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  if (r) gsl_rng_set(r, seed);
  return (ArmRng *)r;
}
void arm_rng_seed(ArmRng *r, unsigned long seed) { gsl_rng_set((gsl_rng *)r, seed); }
double arm_rng_gaussian(ArmRng *r) { return gsl_ran_gaussian((gsl_rng *)r, 1.0); }
void arm_rng_free(ArmRng *r) {
  if (r) gsl_rng_free((gsl_rng *)r);
}

void arm_sort(double *v, size_t n) { gsl_sort(v, 1, n); }

double arm_quantile_sorted(const double *sorted, size_t n, double f) {
  return gsl_stats_quantile_from_sorted_data(sorted, 1, n, f);
}

double arm_mean(const double *v, size_t n) { return gsl_stats_mean(v, 1, n); }

const char *arm_gsl_version(void) { return gsl_version; }
