/* The bending dampers' default (damping.h): the linearized bending dynamics of the
 * straight arm at rest, and a one-dimensional search over the dampers' scale. */
#include "damping.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "linalg.h"
#include "numeric.h"
#include "params_io.h"

/* the bending part of the linearization at the straight rest state:
 * M thetadd + (C0 + scale diag(mdiag)) thetad + K theta = 0, kept as M^-1 K, M^-1 C0
 * and M^-1 diag(mdiag) (N x N, row major), with scratch for the 2N x 2N first-order
 * matrix and its eigenvalues */
typedef struct Bend {
  int n;
  double *MK, *MC0, *MD, *A, *re, *im;
  double mdiag[ARM_MAX_MODULES];
} Bend;

/* the straight equilibrium at p_atm: no pressure force, each module's springs (A of
 * them, N k0 each) carry the weight below it along the axis, g_z M_i: s_i = s0 +
 * g_z M_i / (A N k0), no bend */
static void straight_rest(const ArmModel *m, double *q) {
  const double k0 = arm_law_stiffness(&m->par, m->par.p_atm);
  double below = m->pay_mass; /* the payload hangs from the last module */
  arm_rest_state(m, q);
  for (int k = m->n - 1; k >= 0; k--) {
    const ArmSectionModel *S = &m->sec[m->section_of[k]];
    below += m->mass[k];
    q[m->qadr[k]] = S->s0 + m->gravity[2] * below / (S->actuators * S->n * k0);
  }
}

/* the coordinate of module i's bend: its bx (by's block is the same by symmetry) */
static int bend_row(const ArmModel *m, int i) { return m->qadr[i] + 1; }

/* the strut dampers' part on that bend: sum_a c (dL_a/dbx)^2 */
static double strut_bend_damping(const ArmModel *m, int i) {
  const ArmSectionModel *S = &m->sec[m->section_of[i]];
  double c2 = 0;
  for (int a = 0; a < S->actuators; a++) c2 += S->cos_psi[a] * S->cos_psi[a];
  return m->damp[i] * S->radius * S->radius * c2;
}

/* the parameters with every bending damper 0 (given) */
static void without_bending(ArmParams *z) {
  for (int j = 0; j < z->nsections; j++) {
    ArmSectionParams *s = &z->sections[j];
    s->bending_damping_given = 1;
    s->bending_damping_n = s->modules;
    for (int i = 0; i < s->modules; i++) s->bending_damping[i] = 0;
  }
}

static int bend_setup(const ArmParams *r, Bend *b, ArmError *err) {
  ArmParams z = *r; /* the strut dampers only */
  without_bending(&z);
  ArmModel *m = arm_model_build(&z, err);
  if (!m) return -1;
  const int n = m->n, nq = m->nq;
  memset(b, 0, sizeof *b);
  b->n = n;
  ArmData *d = arm_data_create(m);
  /* one block: MK, MC0, MD, M, K, Minv (N x N each), A (2N x 2N), Mfull (nq x nq),
   * re, im (2N each), q, gp, gm (nq each), x (N) */
  const size_t nn = (size_t)n * n;
  double *blk = malloc(sizeof(double) * (6 * nn + 4 * nn + (size_t)nq * nq + 4 * (size_t)n + 3 * (size_t)nq + n));
  if (!d || !blk) {
    free(blk);
    arm_data_free(d);
    arm_model_free(m);
    return arm_fail(err, "bending_damping", "bending_damping: out of memory");
  }
  b->MK = blk;
  b->MC0 = b->MK + nn;
  b->MD = b->MC0 + nn;
  b->A = b->MD + nn;                 /* 4 nn */
  b->re = b->A + 4 * nn;             /* 2 n */
  b->im = b->re + 2 * n;             /* 2 n */
  double *M = b->im + 2 * n, *K = M + nn, *Minv = K + nn, *Mfull = Minv + nn;
  double *q = Mfull + (size_t)nq * nq, *gp = q + nq, *gm = gp + nq, *x = gm + nq;
  double pa[ARM_MAX_PRESSURES];
  for (int i = 0; i < m->np; i++) pa[i] = m->par.p_atm;
  straight_rest(m, q);
  arm_mass(m, d, q, Mfull);
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) M[i * n + j] = Mfull[(size_t)bend_row(m, i) * nq + bend_row(m, j)];
  for (int i = 0; i < n; i++) b->mdiag[i] = M[i * n + i];
  /* K = d(dV/dtheta)/dtheta by central differences: V is smooth, so the step's error
   * (h^2) and rounding (eps/h) both sit near 1e-10 of K */
  const double h = 1e-5;
  for (int j = 0; j < n; j++) {
    const int c = bend_row(m, j);
    const double t = q[c];
    q[c] = t + h;
    arm_potential_gradient(m, d, q, pa, gp);
    q[c] = t - h;
    arm_potential_gradient(m, d, q, pa, gm);
    q[c] = t;
    for (int i = 0; i < n; i++) K[i * n + j] = (gp[bend_row(m, i)] - gm[bend_row(m, i)]) / (2 * h);
  }
  /* M^-1, column by column (M is symmetric: Minv's rows are its columns) */
  int rc = 0;
  for (int j = 0; j < n && rc == 0; j++) {
    double *F = b->A; /* scratch for the factor */
    memcpy(F, M, sizeof(double) * nn);
    for (int i = 0; i < n; i++) x[i] = i == j;
    rc = arm_cholesky_solve(F, n, x);
    for (int i = 0; i < n; i++) Minv[j * n + i] = x[i];
  }
  for (int i = 0; i < n && rc == 0; i++)
    for (int j = 0; j < n; j++) {
      double s = 0;
      for (int k = 0; k < n; k++) s += Minv[i * n + k] * K[k * n + j];
      b->MK[i * n + j] = s;
      b->MC0[i * n + j] = Minv[i * n + j] * strut_bend_damping(m, j);
      b->MD[i * n + j] = Minv[i * n + j] * b->mdiag[j];
    }
  arm_data_free(d);
  arm_model_free(m);
  if (rc) {
    free(blk);
    b->MK = NULL;
    return arm_fail(err, "bending_damping", "bending_damping: the mass matrix at rest is not positive definite");
  }
  return 0;
}

static void bend_free(Bend *b) { free(b->MK); }

/* the first-order bending system's eigenvalues at `scale`, into b->re, b->im */
static int bend_eigenvalues(Bend *b, double scale) {
  const int n = b->n, n2 = 2 * n;
  memset(b->A, 0, sizeof(double) * (size_t)n2 * n2);
  for (int i = 0; i < n; i++) b->A[(size_t)i * n2 + n + i] = 1;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      b->A[(size_t)(n + i) * n2 + j] = -b->MK[i * n + j];
      b->A[(size_t)(n + i) * n2 + n + j] = -(b->MC0[i * n + j] + scale * b->MD[i * n + j]);
    }
  const int rc = arm_lapack_eigenvalues(b->A, n2, b->re, b->im); /* large: LAPACK's, faster */
  return rc == 1 ? arm_eigenvalues(b->A, n2, b->re, b->im) : rc;
}

/* the slowest decay rate (1/s) of all bends at `scale`: min over eigenvalues of -re */
static int slowest_rate(Bend *b, double scale, double *rate) {
  if (bend_eigenvalues(b, scale)) return -1;
  *rate = INFINITY;
  for (int k = 0; k < 2 * b->n; k++) *rate = fmin(*rate, -b->re[k]);
  return 0;
}

/* the eigenvalue at `scale` nearest to *w (im >= 0), into *w; *real when it is real */
static int follow(Bend *b, double scale, double *wre, double *wim, int *real) {
  const int n2 = 2 * b->n;
  if (bend_eigenvalues(b, scale)) return -1;
  int best = -1;
  double dist = INFINITY;
  for (int k = 0; k < n2; k++) {
    if (b->im[k] < 0) continue;
    const double dk = hypot(b->re[k] - *wre, b->im[k] - *wim);
    if (dk < dist) dist = dk, best = k;
  }
  if (best < 0) return -1;
  *wre = b->re[best];
  *wim = b->im[best];
  *real = !(*wim > 1e-9 * hypot(*wre, *wim));
  return 0;
}

/* how far the followed pair is from its target at `scale`, continuous through the
 * target: for ratio < 1, zeta - ratio; for ratio 1, the discriminant of the pair, -im^2
 * while complex and ((r1 - r2)/2)^2 once split into r1 (the one followed) and r2 (the
 * real one nearest it); *w, *real as follow's */
static int distance(Bend *b, double scale, double ratio, double *wre, double *wim, int *real,
                    double *g) {
  if (follow(b, scale, wre, wim, real)) return -1;
  if (ratio < 1) {
    *g = (*real ? 1 : -*wre / hypot(*wre, *wim)) - ratio;
  } else if (!*real) {
    *g = -*wim * *wim;
  } else {
    double partner = NAN, best = INFINITY;
    for (int k = 0; k < 2 * b->n; k++) {
      const double dk = fabs(b->re[k] - *wre);
      if (b->im[k] == 0 && dk > 0 && dk < best) best = dk, partner = b->re[k];
    }
    *g = isfinite(partner) ? 0.25 * (*wre - partner) * (*wre - partner) : 0;
  }
  return 0;
}

static void report(double scale, double re, double im, int real, const Bend *b, ArmBend *out) {
  out->scale = scale;
  out->re = re;
  out->im = real ? 0 : im;
  out->real = real;
  out->zeta = real ? 1 : -re / hypot(re, im);
  memcpy(out->mdiag, b->mdiag, sizeof(double) * (size_t)b->n);
}

/* the slowest complex pair with the struts alone; 0 if there is none */
static int slowest_pair(Bend *b, double *wre, double *wim) {
  double re = 0, im = 0;
  int real;
  if (follow(b, 0, &re, &im, &real)) return -1;  /* fills b->re, b->im */
  double best = INFINITY;
  *wre = *wim = 0;
  for (int k = 0; k < 2 * b->n; k++)
    if (b->im[k] > 1e-9 * hypot(b->re[k], b->im[k]) && hypot(b->re[k], b->im[k]) < best) {
      best = hypot(b->re[k], b->im[k]);
      *wre = b->re[k];
      *wim = b->im[k];
    }
  return best < INFINITY;
}

int arm_bend_followed(const ArmParams *r, double scale, ArmBend *out, ArmError *err) {
  Bend b;
  if (bend_setup(r, &b, err)) return -1;
  double re, im;
  int real = 1, rc = slowest_pair(&b, &re, &im);
  if (rc > 0) /* continuation from 0, in steps small against the pair's motion */
    for (int k = 1; k <= 64 && rc >= 0; k++) rc = follow(&b, scale * k / 64, &re, &im, &real);
  if (rc < 0) {
    bend_free(&b);
    return arm_fail(err, "bending_damping", "bending_damping: the eigenvalues did not converge");
  }
  report(scale, re, im, real, &b, out);
  bend_free(&b);
  return 0;
}

int arm_bend_scale(const ArmParams *r, double ratio, ArmBend *out, ArmError *err) {
  Bend b;
  if (bend_setup(r, &b, err)) return -1;
  double lre, lim;
  int real = 1, rc = slowest_pair(&b, &lre, &lim);
  if (rc <= 0 || -lre / hypot(lre, lim) >= ratio) { /* damped enough by the struts */
    report(0, lre, lim, rc <= 0, &b, out);
    bend_free(&b);
    return rc < 0 ? arm_fail(err, "bending_damping", "bending_damping: the eigenvalues did not converge") : 0;
  }
  /* march the scale up, each step aimed (by the slope of zeta so far) a little past the
   * target and at most 4 times the last, until the followed pair is damped enough (real,
   * for ratio 1); then bisect the last step. One degree of freedom would need 2 omega
   * (ratio - zeta0): the first step is a quarter of that. */
  const double zeta0 = -lre / hypot(lre, lim), omega = hypot(lre, lim);
  double lo = 0, hi = 0, zlo = zeta0, step = 0.5 * omega * (ratio - zeta0), re = lre, im = lim;
  int found = 0;
  for (int k = 0; k < 200 && !found && rc >= 0; k++) {
    hi = lo + step;
    re = lre, im = lim;
    rc = follow(&b, hi, &re, &im, &real);
    const double z = real ? 1 : -re / hypot(re, im);
    found = real || (ratio < 1 && z >= ratio);
    if (found) break;
    const double slope = (z - zlo) / (hi - lo);
    const double aim = slope > 0 ? 1.1 * (ratio - z) / slope + 1e-3 * hi : 4 * step;
    step = fmin(fmax(aim, 0.1 * step), 4 * (hi - lo));
    lo = hi, zlo = z, lre = re, lim = im;
  }
  /* then regula falsi (Illinois) on that distance, which is close to linear in the
   * scale near the target (the discriminant at a split), between the last two points */
  double glo = 0, ghi = 0;
  int side = 0;
  if (found && rc >= 0) {
    double r0 = lre, i0 = lim;
    rc = distance(&b, lo, ratio, &r0, &i0, &real, &glo);
    r0 = lre, i0 = lim;
    if (rc >= 0) rc = distance(&b, hi, ratio, &r0, &i0, &real, &ghi);
  }
  for (int k = 0; k < 60 && found && rc >= 0 && hi - lo > 1e-9 * hi; k++) {
    double s = ghi > glo ? hi - ghi * (hi - lo) / (ghi - glo) : 0.5 * (lo + hi);
    if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
    double g;
    re = lre, im = lim;
    rc = distance(&b, s, ratio, &re, &im, &real, &g);
    if (g >= 0) {
      hi = s, ghi = g;
      if (side == 1) glo *= 0.5;
      side = 1;
    } else {
      lo = s, glo = g, lre = re, lim = im;
      if (side == -1) ghi *= 0.5;
      side = -1;
    }
  }
  if (rc < 0 || !found) {
    bend_free(&b);
    return arm_fail(err, "bending_damping_ratio",
                    "bending_damping_ratio: no scale of the bending dampers reaches %g", ratio);
  }
  /* ratio 1: the smallest scale at which the pair is real, so the real side */
  const double scale = ratio >= 1 ? hi : 0.5 * (lo + hi);
  re = lre, im = lim;
  follow(&b, scale, &re, &im, &real);
  report(scale, re, im, real, &b, out);
  bend_free(&b);
  return 0;
}

int arm_bend_scale_settling(const ArmParams *r, ArmBend *out, ArmError *err) {
  /* the followed pair's critical scale first: the search's range */
  if (arm_bend_scale(r, 1, out, err)) return -1;
  const double sc = out->scale;
  if (!(sc > 0)) return 0;
  Bend b;
  if (bend_setup(r, &b, err)) return -1;
  /* a scan in log scale from 1e-3 to 3 times it, then golden sections around the best */
  enum { SCAN = 36 };
  double best = -INFINITY, at = 0, rate;
  int kbest = 0, rc = 0;
  for (int k = 0; k <= SCAN && rc == 0; k++) {
    const double x = -3 + 3.5 * k / SCAN;
    rc = slowest_rate(&b, sc * pow(10, x), &rate);
    if (rc == 0 && rate > best) best = rate, at = x, kbest = k;
  }
  double lo = -3 + 3.5 * (kbest - 1) / SCAN, hi = -3 + 3.5 * (kbest + 1) / SCAN;
  const double g = 0.5 * (sqrt(5.0) - 1);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1, f2;
  if (rc == 0) rc = slowest_rate(&b, sc * pow(10, x1), &f1);
  if (rc == 0) rc = slowest_rate(&b, sc * pow(10, x2), &f2);
  for (int it = 0; it < 40 && rc == 0 && hi - lo > 1e-7; it++) {
    if (f1 > f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo);
      rc = slowest_rate(&b, sc * pow(10, x1), &f1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo);
      rc = slowest_rate(&b, sc * pow(10, x2), &f2);
    }
  }
  if (rc == 0 && fmax(f1, f2) > best) at = f1 > f2 ? x1 : x2, best = fmax(f1, f2);
  const double scale = sc * pow(10, at);
  if (rc == 0) rc = slowest_rate(&b, scale, &rate);
  if (rc) {
    bend_free(&b);
    return arm_fail(err, "bending_damping", "bending_damping: the eigenvalues did not converge");
  }
  report(scale, -rate, 0, 1, &b, out);
  out->zeta = 1;
  bend_free(&b);
  return 0;
}

/* The last few solved parameter sets: a server makes many sessions of one set, and the
 * search costs 0.10 s at N = 100 and 0.5 s at N = 200 (its 2N x 2N eigenvalue problems
 * grow as N^3). Keyed by the resolved parameters' document, whose bending dampers are
 * still 0 there; kept on disk too (below), for the next process. */
#define CACHE_SIZE 8
static struct {
  char *key;
  double bending[ARM_MAX_MODULES];
} cache[CACHE_SIZE];
static int cache_next;
static pthread_mutex_t cache_lock = PTHREAD_MUTEX_INITIALIZER;

/* --- the same, kept on disk between processes (damping.h) --- */

#define DISK_TAG "armsim bending dampers 2" /* bump when the search's results change */

static uint64_t fnv1a(const char *s, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; i++) h = (h ^ (unsigned char)s[i]) * 1099511628211ull;
  return h;
}

/* the cache's directory: $ARMSIM_CACHE ("off" or empty: none), else
 * $XDG_CACHE_HOME/armsim, else $HOME/.cache/armsim; made if missing. 0 or -1. */
static int disk_dir(char *dir, size_t sz) {
  const char *env = getenv("ARMSIM_CACHE"), *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
  int n;
  if (env) {
    if (!env[0] || !strcmp(env, "off")) return -1;
    n = snprintf(dir, sz, "%s", env);
  } else if (xdg && xdg[0]) {
    n = snprintf(dir, sz, "%s/armsim", xdg);
  } else if (home && home[0]) {
    n = snprintf(dir, sz, "%s/.cache", home);
    if (n > 0 && (size_t)n < sz && mkdir(dir, 0755) != 0 && errno != EEXIST) return -1;
    n = snprintf(dir, sz, "%s/.cache/armsim", home);
  } else {
    return -1;
  }
  if (n <= 0 || (size_t)n >= sz) return -1;
  if (mkdir(dir, 0755) != 0 && errno != EEXIST) return -1;
  return 0;
}

static int disk_path(const char *key, char *path, size_t sz) {
  char dir[4096];
  if (disk_dir(dir, sizeof dir)) return -1;
  const int n = snprintf(path, sz, "%s/bend-%016llx", dir, (unsigned long long)fnv1a(key, strlen(key)));
  return n > 0 && (size_t)n < sz ? 0 : -1;
}

/* the rest of the file is the key, whole: the hash in its name may collide */
static int same_key(const char *at, size_t left, const char *key, size_t klen) {
  return left == klen && !memcmp(at, key, klen);
}

/* The file: the tag and n, the n values (%.17g: they read back to the same doubles), a
 * checksum of those lines, then the key (the parameters' document) to the end. Read
 * only when all of it matches; anything else is a miss. */
static int disk_load(const char *key, int n, double *bending) {
  char path[4200];
  if (disk_path(key, path, sizeof path)) return -1;
  const size_t klen = strlen(key);
  size_t len = 0;
  char *buf = (char *)arm_read_file(path, (long)(klen + 64 * (size_t)n + 256), &len); /* NUL-terminated */
  if (!buf) return -1;
  int rc = -1, nn = 0, used = 0;
  char *c = buf;
  if (sscanf(c, DISK_TAG " %d\n%n", &nn, &used) == 1 && used > 0 && nn == n) {
    c += used;
    const char *values = c;
    int ok = 1;
    for (int i = 0; i < n && ok; i++) {
      char *end;
      bending[i] = strtod(c, &end);
      ok = end != c && *end == '\n' && isfinite(bending[i]);
      c = end + 1;
    }
    unsigned long long sum = 0;
    if (ok && sscanf(c, "sum %llx\n%n", &sum, &used) == 1 && used > 0 &&
        sum == fnv1a(values, (size_t)(c - values)) && same_key(c + used, len - (size_t)(c + used - buf), key, klen))
      rc = 0;
  }
  free(buf);
  return rc;
}

/* written whole beside its name, then renamed over it (arm_write_file_atomic): a reader
 * sees all or none; a failure only costs the next process the search */
static void disk_store(const char *key, int n, const double *bending) {
  char path[4200];
  if (disk_path(key, path, sizeof path)) return;
  const size_t klen = strlen(key);
  char *doc = malloc(64 + 32 * (size_t)n + 32 + klen + 1);
  if (!doc) return;
  size_t len = (size_t)sprintf(doc, DISK_TAG " %d\n", n);
  const char *values = doc + len;
  for (int i = 0; i < n; i++) len += (size_t)sprintf(doc + len, "%.17g\n", bending[i]);
  len += (size_t)sprintf(doc + len, "sum %016llx\n", (unsigned long long)fnv1a(values, (size_t)(doc + len - values)));
  memcpy(doc + len, key, klen);
  len += klen;
  ArmError err;
  arm_write_file_atomic("cache", path, doc, len, &err);
  free(doc);
}

/* The key: what the result depends on, whole: the resolved parameters' document, and
 * the code and the eigenvalue library that searched it (this build's time; GSL's
 * version, or LAPACK's for the large arms), so that a rebuilt or upgraded armsim does
 * not read an older search */
static char *cache_key(const ArmParams *r) {
  char *doc = arm_params_to_json(r);
  if (!doc) return NULL;
  char stamp[160];
  const int lapack = 2 * arm_params_modules_total(r) >= ARM_EIGEN_LAPACK_MIN && arm_linalg_large_path();
  const int n = snprintf(stamp, sizeof stamp, "%s, built %s %s, eigenvalues by %s %s\n", DISK_TAG, __DATE__,
                         __TIME__, lapack ? "LAPACK" : "GSL", lapack ? "(OpenBLAS)" : arm_gsl_version());
  char *key = malloc((size_t)n + strlen(doc) + 1);
  if (key) {
    memcpy(key, stamp, (size_t)n);
    strcpy(key + n, doc);
  }
  free(doc);
  return key;
}

ArmModel *arm_model_create(const ArmParams *p, ArmError *err) {
  ArmParams r = *p;
  if (arm_params_resolve(&r, err)) return NULL;
  /* one scale for the whole arm: the first section's ratio, unless lists are given */
  const int given = r.sections[0].bending_damping_given;
  const double ratio = r.sections[0].bending_damping_ratio;
  if (!given && ratio > 0) {
    char *key = cache_key(&r);
    int hit = 0;
    double bending[ARM_MAX_MODULES];
    pthread_mutex_lock(&cache_lock);
    for (int c = 0; c < CACHE_SIZE && !hit && key; c++)
      if (cache[c].key && !strcmp(cache[c].key, key)) {
        memcpy(bending, cache[c].bending, sizeof bending);
        hit = 1;
      }
    pthread_mutex_unlock(&cache_lock);
    const int n = arm_params_modules_total(&r);
    int disk_hit = 0;
    if (!hit && key && disk_load(key, n, bending) == 0) hit = disk_hit = 1;
    if (!hit) {
      ArmBend b;
      /* the rule's scale: settling (at ratio 1), the one at which the slowest bend
       * decays fastest; else the one that gives the followed pair the ratio */
      if (ratio >= 1 && r.bending_rule == ARM_BEND_SETTLING ? arm_bend_scale_settling(&r, &b, err)
                                                            : arm_bend_scale(&r, ratio, &b, err)) {
        free(key);
        return NULL;
      }
      for (int i = 0; i < n; i++) bending[i] = b.scale * b.mdiag[i];
      if (key) disk_store(key, n, bending);
    }
    if (key && (!hit || disk_hit)) { /* into the process's own */
      pthread_mutex_lock(&cache_lock);
      free(cache[cache_next].key);
      cache[cache_next].key = key;
      key = NULL;
      memcpy(cache[cache_next].bending, bending, sizeof bending);
      cache_next = (cache_next + 1) % CACHE_SIZE;
      pthread_mutex_unlock(&cache_lock);
    }
    free(key);
    r.bending_damping_derived = 1;
    /* the arm's list, module by module, into its sections' */
    for (int j = 0, k = 0; j < r.nsections; j++)
      for (int i = 0; i < r.sections[j].modules; i++, k++) r.sections[j].bending_damping[i] = bending[k];
  }
  return arm_model_build(&r, err);
}
