/* armsim uncertainty, calibrate --loo on the farm and plot --uncertainty: the bands hold
 * the calibrated model's prediction, shrink as the square root of the covariance scale,
 * the draws have the covariance asked for, a seed gives the same bytes on any number of
 * threads, bad options are refused whole. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "model/params_io.h"
#include "model/uncertainty.h"
#include "render/png.h"

/* --- a CSV of the command parsed: header names and rows of numbers --- */

#define MAX_COLS 64
#define MAX_ROWS 600
typedef struct Csv {
  char names[MAX_COLS][32];
  int ncols, nrows;
  double v[MAX_ROWS][MAX_COLS];
} Csv;

static int parse_csv(const char *text, Csv *c) {
  memset(c, 0, sizeof *c);
  const char *p = text;
  while (*p && *p != '\n') {
    const size_t n = strcspn(p, ",\n");
    if (c->ncols == MAX_COLS || n >= sizeof c->names[0]) return -1;
    memcpy(c->names[c->ncols++], p, n);
    p += n;
    if (*p == ',') p++;
  }
  while (*p == '\n') p++;
  while (*p && c->nrows < MAX_ROWS) {
    for (int j = 0; j < c->ncols; j++) {
      char *end;
      c->v[c->nrows][j] = strtod(p, &end);
      if (end == p) return -1;
      p = end + (*end == ',' || *end == '\n');
    }
    c->nrows++;
  }
  return c->nrows > 0 ? 0 : -1;
}

static int col(const Csv *c, const char *name) {
  for (int j = 0; j < c->ncols; j++)
    if (!strcmp(c->names[j], name)) return j;
  return -1;
}

static Csv csv_a, csv_b; /* big: not on the stack */

/* the readouts of the planar arm, their statistics' names as the CSV writes them */
static const char *const planar_stats[4][4] = {
    {"s_nominal", "s_p05", "s_p95", "s_mean"},
    {"theta_nominal_deg", "theta_p05_deg", "theta_p95_deg", "theta_mean_deg"},
    {"tip_nominal_x", "tip_p05_x", "tip_p95_x", "tip_mean_x"},
    {"tip_nominal_z", "tip_p05_z", "tip_p95_z", "tip_mean_z"},
};

/* the calibrated model's own prediction lies within [p05, p95] at every point (F = 1),
 * and the bands are not empty where the pressure bends the arm */
static void test_nominal_in_band(void) {
  CHECK(harness_run("uncertainty --format csv") == 0);
  CHECK(parse_csv(harness_out, &csv_a) == 0);
  CHECK(csv_a.nrows == 25 && col(&csv_a, "p1") == 0 && col(&csv_a, "p2") == 1);
  for (int r = 0; r < 4; r++) {
    const int jn = col(&csv_a, planar_stats[r][0]), j5 = col(&csv_a, planar_stats[r][1]),
              j95 = col(&csv_a, planar_stats[r][2]), jm = col(&csv_a, planar_stats[r][3]);
    CHECK(jn > 0 && j5 > 0 && j95 > 0 && jm > 0);
    for (int i = 0; i < csv_a.nrows; i++) {
      const double *v = csv_a.v[i];
      /* 1e-9: the CSV's 12 digits; at p1 = p2 = p_atm the bend is 0 in every sample */
      CHECK(v[j5] <= v[jn] + 1e-9 && v[jn] <= v[j95] + 1e-9);
      CHECK(v[j5] <= v[jm] + 1e-9 && v[jm] <= v[j95] + 1e-9);
    }
  }
  /* s's band at every point at least 1 mm wide: the fit's stiffness is +/- 18 % (1 sigma) */
  const int j5 = col(&csv_a, "s_p05"), j95 = col(&csv_a, "s_p95");
  for (int i = 0; i < csv_a.nrows; i++) CHECK(csv_a.v[i][j95] - csv_a.v[i][j5] > 1e-3);
}

/* the summed widths (p95 - p05) over the points of one readout */
static double width_sum(const Csv *c, int r) {
  const int j5 = col(c, planar_stats[r][1]), j95 = col(c, planar_stats[r][2]);
  double w = 0;
  for (int i = 0; i < c->nrows; i++) w += c->v[i][j95] - c->v[i][j5];
  return w;
}

/* The bands at F = 0.25 are half as wide as at F = 1 (the draws' spread goes as sqrt F),
 * from independent seeds. The noise: a 5 % quantile of N = 400 draws has a standard error
 * of sqrt(0.05 0.95 / N) / phi(1.645) = 0.106 sigma, so the 3.29 sigma width is known to
 * about 4.6 % and the ratio of two independent widths to 6.5 %, +/- 0.033 at 0.5; the
 * model's curvature over +/- 2 sigma moves it by a few percent more. 0.4..0.6 is three of
 * those standard errors. F = 0: no spread at all. */
static void test_band_shrinks(void) {
  CHECK(harness_run("uncertainty --format csv --samples 400 --seed 11") == 0);
  CHECK(parse_csv(harness_out, &csv_a) == 0);
  CHECK(harness_run("uncertainty --format csv --samples 400 --seed 12 --covariance-scale 0.25") == 0);
  CHECK(parse_csv(harness_out, &csv_b) == 0);
  CHECK(csv_a.nrows == 25 && csv_b.nrows == 25);
  for (int r = 0; r < 4; r++) {
    const double ratio = width_sum(&csv_b, r) / width_sum(&csv_a, r);
    printf("  %s: width ratio at F = 0.25 / F = 1: %.3f\n", planar_stats[r][0], ratio);
    CHECK(ratio > 0.4 && ratio < 0.6);
  }
  CHECK(harness_run("uncertainty --format csv --samples 10 --covariance-scale 0") == 0);
  CHECK(parse_csv(harness_out, &csv_b) == 0);
  for (int r = 0; r < 4; r++) {
    const int jn = col(&csv_b, planar_stats[r][0]), j5 = col(&csv_b, planar_stats[r][1]),
              j95 = col(&csv_b, planar_stats[r][2]);
    for (int i = 0; i < csv_b.nrows; i++) {
      CHECK(csv_b.v[i][j5] == csv_b.v[i][j95]);
      CHECK_NEAR(csv_b.v[i][j5], csv_b.v[i][jn], 1e-11);
    }
  }
}

/* the same seed, the same bytes (on 1 or 2 threads, stdout or --out); another seed,
 * others */
static char first[1 << 20];
static void test_seed_reproducible(void) {
  CHECK(harness_run("uncertainty --samples 60 --seed 7 --threads 1") == 0);
  snprintf(first, sizeof first, "%s", harness_out);
  CHECK(strstr(first, "\"points\":[") && strstr(first, "\"failed_samples\":0"));
  CHECK(harness_run("uncertainty --samples 60 --seed 7 --threads 2") == 0);
  CHECK(!strcmp(first, harness_out));
  char path[64], cmd[160];
  snprintf(path, sizeof path, "/tmp/armsim_unc_%d.json", (int)getpid());
  snprintf(cmd, sizeof cmd, "uncertainty --samples 60 --seed 7 --out %s", path);
  CHECK(harness_run(cmd) == 0 && harness_out[0] == 0);
  static char file[1 << 20];
  harness_slurp(path, file, sizeof file);
  unlink(path);
  CHECK(!strcmp(first, file));
  CHECK(harness_run("uncertainty --samples 60 --seed 8 --threads 2") == 0);
  CHECK(strcmp(first, harness_out) != 0);
}

/* a spatial arm: fitted as its planar arm, its points with the tip's arrays and each
 * section's s, kappa, phi_deg; --threads 1 and 2 alike */
static void test_spatial(void) {
  const char *args = "uncertainty --arm octarm --sections 1 --samples 24 --seed 3";
  char cmd[200];
  snprintf(cmd, sizeof cmd, "%s --threads 1", args);
  CHECK(harness_run(cmd) == 0);
  snprintf(first, sizeof first, "%s", harness_out);
  snprintf(cmd, sizeof cmd, "%s --threads 2", args);
  CHECK(harness_run(cmd) == 0);
  CHECK(!strcmp(first, harness_out));
  CHECK(strstr(first, "\"pressures\":[") && strstr(first, "\"tip_p05\":[") && strstr(first, "\"sections\":[{"));
  CHECK(strstr(first, "\"kappa_p95\":") && strstr(first, "\"phi_mean_deg\":") && strstr(first, "\"s_nominal\":"));
  /* 3 pressures, grid 2: 8 points, each the tip's z nominal within its band */
  snprintf(cmd, sizeof cmd, "%s --format csv", args);
  CHECK(harness_run(cmd) == 0);
  CHECK(parse_csv(harness_out, &csv_a) == 0 && csv_a.nrows == 8);
  const int jn = col(&csv_a, "tip_nominal_z"), j5 = col(&csv_a, "tip_p05_z"), j95 = col(&csv_a, "tip_p95_z");
  CHECK(jn > 0 && j5 > 0 && j95 > 0 && col(&csv_a, "phi_mean_deg_1") > 0);
  for (int i = 0; i < csv_a.nrows; i++) CHECK(csv_a.v[i][j5] <= csv_a.v[i][jn] && csv_a.v[i][jn] <= csv_a.v[i][j95]);
  /* the planar arm's geometry is per section there */
  CHECK(harness_run("uncertainty --arm octarm --fit stiffness.k0,rod_length") == 2);
  CHECK(strstr(harness_err, "rod_length is the planar arm's section geometry"));
}

/* refused options: exit 2, one line naming the option and its range, no file */
static void test_refusals(void) {
  static const char *const bad[][2] = {
      {"--samples 1", "--samples: '1' is not a number in [2, 100000]"},
      {"--covariance-scale -1", "--covariance-scale: '-1' is not a number in [0, 1e+06]"},
      {"--grid 1", "--grid: '1' is not a number in [2, 50]"},
      {"--seed 1.5", "--seed: 1.5 is not a whole number in [0, 4294967295]"},
      {"--samples 100000 --grid 50", "more than 2000000"},
      {"--threads 0", "--threads: '0' is not a number in [1, 256]"},
  };
  char path[64], cmd[200];
  snprintf(path, sizeof path, "/tmp/armsim_unc_bad_%d.json", (int)getpid());
  unlink(path);
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    snprintf(cmd, sizeof cmd, "uncertainty %s --out %s", bad[i][0], path);
    CHECK(harness_run(cmd) == 2);
    if (!strstr(harness_err, bad[i][1])) fprintf(stderr, "  got: %s", harness_err);
    CHECK(strstr(harness_err, bad[i][1]) != NULL);
    CHECK(strchr(harness_err, '\n') == harness_err + strlen(harness_err) - 1); /* one line */
    CHECK(access(path, F_OK) != 0);
  }
}

/* calibrate --loo's folds on the farm: the same bytes on 1 and 2 threads as before the
 * farm (main's binary printed these held-out lines) */
static void test_calibrate_loo_threads(void) {
  CHECK(harness_run("calibrate --loo --threads 1") == 0);
  snprintf(first, sizeof first, "%s", harness_out);
  CHECK(harness_run("calibrate --loo --threads 2") == 0);
  CHECK(!strcmp(first, harness_out));
  CHECK(strstr(first, "  stiffness.k0     = 90.5951      +/- 16.7\n"));
  CHECK(strstr(first, "RMS held out (leave-one-out: each row predicted by a fit without it):\n"
                      "Table II (gravity)        7 rows  held out: s   4.67 mm  theta   1.76 deg   "
                      "paper's model: s   7.36 mm  theta   1.87 deg\n"
                      "Table III (no gravity)    7 rows  held out: s   7.38 mm  theta  11.09 deg   "
                      "paper's model: s  27.31 mm  theta  44.42 deg\n"));
  CHECK(harness_run("calibrate --loo --threads 300") == 2);
}

/* the draws: their log values' sample covariance is F times the fit's (4000 draws: a
 * variance's standard error is sqrt(2 / 4000) = 2.2 %, a covariance's about as much of
 * sqrt(var_a var_b); 10 % is 4.5 of them); the per-sample seeds distinct; the band's
 * statistics, linear and circular */
static void test_draws_and_bands(void) {
  ArmParams p;
  ArmDataset ds = {0};
  ArmError err = {0};
  static ArmUncertainty u;
  CHECK(arm_params_preset(&p, "consistent", &err) == 0 && arm_dataset_paper(&ds, &err) == 0);
  const double F = 0.5;
  const int rc = arm_uncertainty_init(&u, &p, "stiffness.k0,stiffness.k1,force_gain", &ds, F, 5, 3, &err);
  arm_dataset_free(&ds);
  CHECK(rc == 0 && u.fit.nkeys == 3 && u.npoints == 9 && u.nread == 4);
  /* std_error is the covariance's diagonal, in the value's units */
  for (int j = 0; j < 3; j++) CHECK_NEAR(u.fit.std_error[j], u.fit.value[j] * sqrt(u.fit.cov[j * 3 + j]), 1e-12);
  enum { N = 4000 };
  static double x[N][3];
  double mean[3] = {0};
  for (int k = 0; k < N; k++) {
    double v[3];
    CHECK(arm_uncertainty_draw(&u, k, v) == 0);
    for (int j = 0; j < 3; j++) mean[j] += (x[k][j] = log(v[j])) / N;
  }
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double c = 0;
      for (int k = 0; k < N; k++) c += (x[k][a] - mean[a]) * (x[k][b] - mean[b]) / (N - 1);
      const double want = F * u.fit.cov[a * 3 + b];
      CHECK_NEAR(c, want, 0.1 * F * sqrt(u.fit.cov[a * 3 + a] * u.fit.cov[b * 3 + b]));
    }
  /* the same (seed, k), the same draw */
  double v1[3], v2[3];
  CHECK(arm_uncertainty_draw(&u, 17, v1) == 0 && arm_uncertainty_draw(&u, 17, v2) == 0);
  CHECK(!memcmp(v1, v2, sizeof v1));
  /* 10000 samples of one seed: 10000 generator seeds */
  static unsigned long seeds[10000];
  for (int k = 0; k < 10000; k++) seeds[k] = arm_uncertainty_sample_seed(5, k);
  for (int k = 0; k < 10000; k++)
    for (int l = k + 1; l < 10000; l += 97) CHECK(seeds[k] != seeds[l]);
  /* 1..100: mean 50.5, quantiles interpolated at 0.05 * 99 and 0.95 * 99 */
  double v[100];
  for (int i = 0; i < 100; i++) v[i] = 100 - i;
  ArmBand b = arm_band(v, 100, 0);
  CHECK_NEAR(b.mean, 50.5, 1e-12);
  CHECK_NEAR(b.p05, 5.95, 1e-12);
  CHECK_NEAR(b.p95, 95.05, 1e-12);
  /* angles across +/-180: the circular mean 180, the band about it, not about 0 */
  double ang[6] = {170, -170, 175, -175, 180, -180};
  b = arm_band(ang, 6, 1);
  CHECK_NEAR(b.mean, 180, 1e-9);
  CHECK(b.p05 > 169 && b.p05 < 172 && b.p95 > 188 && b.p95 < 191);
}

/* plot --uncertainty: the workspace with red bars; their pixels many at F = 1, few at
 * F = 0.01 (a tenth the spread: the bars a tenth as long) */
static int band_pixel(const uint8_t *p) { /* C_PAPER, 214, 96, 77, and its antialiased edges */
  return p[0] > 170 && p[1] > 60 && p[1] < 130 && p[2] > 45 && p[2] < 110 && p[0] > p[1] + 60;
}

static long count_band(const char *path) {
  uint8_t *img = NULL;
  int w, h;
  ArmError err = {0};
  if (arm_png_read_file(path, &img, &w, &h, &err)) return -1;
  long n = 0;
  for (long i = 0; i < (long)w * h; i++) n += band_pixel(img + 4 * i);
  free(img);
  return n;
}

static void test_plot_uncertainty(void) {
  char path[64], cmd[200];
  snprintf(path, sizeof path, "/tmp/armsim_unc_plot_%d.png", (int)getpid());
  snprintf(cmd, sizeof cmd, "plot --uncertainty --samples 80 --out %s", path);
  CHECK(harness_run(cmd) == 0);
  const long wide = count_band(path);
  snprintf(cmd, sizeof cmd, "plot --uncertainty --samples 80 --covariance-scale 0.01 --out %s", path);
  CHECK(harness_run(cmd) == 0);
  const long narrow = count_band(path);
  unlink(path);
  printf("  band pixels: %ld at F = 1, %ld at F = 0.01\n", wide, narrow);
  CHECK(wide > 2000 && narrow >= 0 && wide > 4 * narrow);
  snprintf(cmd, sizeof cmd, "plot --uncertainty --arm octarm --out %s", path);
  CHECK(harness_run(cmd) == 2 && access(path, F_OK) != 0);
  snprintf(cmd, sizeof cmd, "plot --uncertainty --samples 1 --out %s", path);
  CHECK(harness_run(cmd) == 2 && access(path, F_OK) != 0);
}

/* docs/cli.md shows uncertainty's --help (test_cli.c's list has the older commands) */
static void test_cli_doc(void) {
  static char doc[1 << 17];
  harness_slurp("docs/cli.md", doc, sizeof doc);
  CHECK(harness_run("uncertainty --help") == 0);
  char *own = strstr(harness_out, "\nmodel options:\n");
  CHECK(own);
  own[1] = '\0';
  CHECK(strstr(doc, harness_out));
}

const TestCase uncertainty_tests[] = {
    {"uncertainty: the calibrated model lies in every point's band", test_nominal_in_band},
    {"uncertainty: bands shrink as sqrt(covariance scale)", test_band_shrinks},
    {"uncertainty: a seed gives the same bytes on 1 or 2 threads", test_seed_reproducible},
    {"uncertainty: a spatial arm, fitted as its planar arm", test_spatial},
    {"uncertainty: refused options write nothing", test_refusals},
    {"uncertainty: calibrate --loo the same on 1 and 2 threads", test_calibrate_loo_threads},
    {"uncertainty: draws have F Cov; band statistics", test_draws_and_bands},
    {"uncertainty: plot --uncertainty draws the bands", test_plot_uncertainty},
    {"uncertainty: docs/cli.md shows its --help", test_cli_doc},
    {NULL, NULL},
};
