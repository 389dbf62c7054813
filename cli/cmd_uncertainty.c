/* armsim uncertainty: the calibration's parameter uncertainty carried to the steady
 * shape over the pressure range by Monte Carlo (model/uncertainty.h), on the farm.
 *
 * Each sample is one farm item: its draw comes from a generator seeded by (seed, sample
 * index) alone, its result is [status][the readouts at every grid point as raw doubles]
 * (status 1: the sample failed, a one-line reason follows), and rank 0 collects them in
 * sample order before computing any statistic: the same seed gives the same bytes on any
 * number of threads or ranks. Every rank fits the calibration itself (deterministic: the
 * same argv, the same fit) so that the job is the same everywhere. */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/farm.h"
#include "model/analysis.h"
#include "model/uncertainty.h"

typedef struct UncJob {
  const ArmUncertainty *u;
  long samples;
  /* rank 0's, filled by emit in sample order */
  double *read;   /* samples x npoints x nread */
  char *ok;       /* samples */
  long failed;
  char first_why[300];
} UncJob;

static int unc_next(void *ctx, long i, ArmBuf *in) {
  const UncJob *j = ctx;
  (void)in;
  return i < j->samples;
}

static int unc_work(void *ctx, void *worker, long i, const char *in, size_t in_len, ArmBuf *out) {
  const UncJob *j = ctx;
  (void)worker, (void)in, (void)in_len;
  const size_t n = (size_t)j->u->npoints * (size_t)j->u->nread;
  if (arm_buf_reserve(out, sizeof(double) * (n + 1))) {
    arm_buf_printf(out, "out of memory for sample %ld", i);
    return 1;
  }
  ArmError err = {0};
  double *read = malloc(sizeof(double) * n);
  const double status = !read || arm_uncertainty_sample(j->u, i, read, &err) ? 1 : 0;
  arm_buf_append(out, &status, sizeof status);
  if (status == 0) arm_buf_append(out, read, sizeof(double) * n);
  else arm_buf_printf(out, "sample %ld: %s", i, read ? err.message : "out of memory");
  free(read);
  return 0;
}

static int unc_emit(void *ctx, long i, const char *out, size_t out_len) {
  UncJob *j = ctx;
  const size_t n = (size_t)j->u->npoints * (size_t)j->u->nread;
  double status;
  if (out_len < sizeof status || !j->read || !j->ok) return 1;
  memcpy(&status, out, sizeof status);
  if (status == 0 && out_len == sizeof(double) * (n + 1)) {
    memcpy(j->read + (size_t)i * n, out + sizeof status, sizeof(double) * n);
    j->ok[i] = 1;
  } else {
    if (!j->failed++)
      snprintf(j->first_why, sizeof j->first_why, "%.*s", (int)(out_len - sizeof status), out + sizeof status);
  }
  return 0;
}

/* A readout's name split for the output's names: "phi_deg_2" is base phi, unit _deg,
 * section 2; "tip_x" base tip, component x; a statistic goes after the base
 * (phi_mean_deg_2, tip_mean_x, theta_p05_deg) */
typedef struct ReadName {
  char base[16], rest[24]; /* rest: all after the base, "_deg_2" */
  char unit[24];           /* rest without the section: "_deg" */
  int section;             /* 1-based, 0: none */
} ReadName;

static void split_name(const char *name, ReadName *r) {
  memset(r, 0, sizeof *r);
  const char *us = strchr(name, '_');
  const size_t nb = us ? (size_t)(us - name) : strlen(name);
  snprintf(r->base, sizeof r->base, "%.*s", (int)nb, name);
  snprintf(r->rest, sizeof r->rest, "%s", name + nb);
  snprintf(r->unit, sizeof r->unit, "%s", r->rest);
  char *last = strrchr(r->unit, '_');
  if (last && last[1] && strspn(last + 1, "0123456789") == strlen(last + 1)) {
    r->section = atoi(last + 1);
    *last = '\0';
  }
}

static const char *const stat_names[4] = {"mean", "p05", "p95", "nominal"};

static void json_num(FILE *f, double x) {
  char b[40];
  arm_format_json_number(x, b);
  fputs(b, f);
}

/* one point: band[r] of each readout, nominal[r] the calibrated model's */
static void json_point(FILE *f, const ArmModel *m, const double *p, const ArmBand *band,
                       const double *nominal, int spatial) {
  const int nr = m->view.nread;
  fputc('{', f);
  if (m->np == 2 && !strcmp(m->view.pressure[0], "p1") && !strcmp(m->view.pressure[1], "p2")) {
    fputs("\"p1\":", f), json_num(f, p[0]);
    fputs(",\"p2\":", f), json_num(f, p[1]);
  } else {
    fputs("\"pressures\":[", f);
    for (int i = 0; i < m->np; i++) fputs(i ? "," : "", f), json_num(f, p[i]);
    fputc(']', f);
  }
  if (!spatial) { /* flat: s_mean, theta_p05_deg, tip_mean_x, ... */
    for (int r = 0; r < nr; r++) {
      ReadName rn;
      split_name(m->view.read[r].name, &rn);
      const double v[4] = {band[r].mean, band[r].p05, band[r].p95, nominal[r]};
      for (int s = 0; s < 4; s++) fprintf(f, ",\"%s_%s%s\":", rn.base, stat_names[s], rn.rest), json_num(f, v[s]);
    }
    fputc('}', f);
    return;
  }
  /* the tip as arrays, then per section its s, kappa, phi_deg */
  for (int s = 0; s < 4; s++) {
    fprintf(f, ",\"tip_%s\":[", stat_names[s]);
    int first = 1;
    for (int r = 0; r < nr; r++) {
      ReadName rn;
      split_name(m->view.read[r].name, &rn);
      if (strcmp(rn.base, "tip") || rn.section) continue;
      const double v[4] = {band[r].mean, band[r].p05, band[r].p95, nominal[r]};
      fputs(first ? "" : ",", f), json_num(f, v[s]);
      first = 0;
    }
    fputc(']', f);
  }
  fputs(",\"sections\":[", f);
  for (int j = 1; j <= m->nsec; j++) {
    fputs(j > 1 ? ",{" : "{", f);
    int first = 1;
    for (int r = 0; r < nr; r++) {
      ReadName rn;
      split_name(m->view.read[r].name, &rn);
      if (rn.section != j) continue;
      const double v[4] = {band[r].mean, band[r].p05, band[r].p95, nominal[r]};
      for (int s = 0; s < 4; s++) {
        fprintf(f, "%s\"%s_%s%s\":", first ? "" : ",", rn.base, stat_names[s], rn.unit), json_num(f, v[s]);
        first = 0;
      }
    }
    fputc('}', f);
  }
  fputs("]}", f);
}

static int whole(const CliCommand *cmd, const CliArgs *a, const char *name, double def, double lo,
                 double hi, const char *unit, double *out) {
  if (cli_number(cmd, a, name, def, lo, hi, unit, out)) return -1;
  if (*out != floor(*out)) {
    cli_error(cmd, "--%s: %s is not a whole number in [%.0f, %.0f]", name, cli_get(a, name), lo, hi);
    return -1;
  }
  return 0;
}

static int uncertainty_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                            ArmData *d) {
  (void)d;
  int rc = EXIT_USAGE;
  ArmDataset ds = {0};
  ArmError err = {0};
  ArmUncertainty *u = NULL;
  double *nominal = NULL, *scratch = NULL;
  ArmBand *band = NULL;
  UncJob job = {0};
  CliOutput out = {0};
  double samples, grid, scale, seed, threads;
  /* the options: a coarse grid of many pressures (2^9 = 512 points for Octarm VI) */
  if (whole(cmd, a, "samples", 200, 2, 100000, "parameter sets", &samples) ||
      whole(cmd, a, "grid", m->np <= 2 ? 5 : 2, 2, 50, "points per pressure", &grid) ||
      cli_number(cmd, a, "covariance-scale", 1, 0, 1e6, "", &scale) ||
      whole(cmd, a, "seed", 1, 0, 4294967295.0, "", &seed) ||
      (cli_has(a, "threads") && whole(cmd, a, "threads", 0, 1, 256, "threads", &threads)))
    goto done;
  const int G = (int)grid;
  const double points = pow(G, m->np);
  if (points > ARM_SWEEP_MAX_POINTS) {
    cli_error(cmd, "--grid: %d^%d = %.0f points, more than %d; lower --grid", G, m->np, points,
              ARM_SWEEP_MAX_POINTS);
    goto done;
  }
  if (points * samples > ARM_UNC_MAX_STATES) {
    cli_error(cmd, "--samples: %.0f samples x %.0f points = %.0f steady states, more than %d; lower "
              "--samples or --grid", samples, points, points * samples, ARM_UNC_MAX_STATES);
    goto done;
  }
  const char *path = cli_get(a, "data");
  if ((path ? arm_dataset_load(path, &ds, &err) : arm_dataset_paper(&ds, &err))) {
    cli_error(cmd, "%s", err.message);
    goto done;
  }
  /* the fit, on every rank alike */
  const char *keys = cli_has(a, "fit") ? cli_get(a, "fit") : "stiffness.k0,stiffness.k1,force_gain";
  u = malloc(sizeof *u);
  if (!u) {
    cli_error(cmd, "out of memory");
    goto done;
  }
  if (arm_uncertainty_init(u, &m->par, keys, &ds, scale, (unsigned long)seed, G, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = strncmp(err.message, "fit:", 4) ? EXIT_SOLVER : EXIT_USAGE;
    goto done;
  }
  /* the calibrated model's own prediction at every point */
  const int np = u->np, nr = u->nread, npts = u->npoints, nc = np + nr;
  nominal = malloc(sizeof(double) * (size_t)npts * (size_t)nc);
  if (!nominal || arm_uncertainty_sweep(&u->arm, G, nominal, &err)) {
    cli_error(cmd, "the calibrated model: %s", nominal ? err.message : "out of memory");
    rc = nominal ? EXIT_SOLVER : EXIT_USAGE;
    goto done;
  }
  /* the samples on the farm */
  job.u = u;
  job.samples = (long)samples;
  const int root = arm_farm_rank() == 0; /* the one that collects (emit) */
  job.read = root ? malloc(sizeof(double) * (size_t)job.samples * (size_t)npts * (size_t)nr) : NULL;
  job.ok = root ? calloc((size_t)job.samples, 1) : NULL;
  /* (rank 0 short of memory still joins the farm, whose first emit then stops it: the
   * other ranks must not be left waiting in it) */
  ArmFarmJob fj = {.ctx = &job, .next = unc_next, .work = unc_work, .emit = unc_emit,
                   .threads = cli_has(a, "threads") ? (int)threads : 0};
  char why[256];
  if (arm_farm_run(&fj, why, sizeof why) || (root && (!job.read || !job.ok))) {
    if (root && (!job.read || !job.ok)) snprintf(why, sizeof why, "out of memory for %ld samples of %d points", job.samples, npts);
    cli_error(cmd, "%s", why);
    rc = EXIT_SOLVER;
    goto done;
  }
  /* rank 0 from here: the statistics of the samples that converged (the other ranks
   * hold no results and write nothing) */
  if (!root) {
    rc = EXIT_OK;
    goto done;
  }
  long nok = 0;
  for (long k = 0; k < job.samples; k++) nok += job.ok[k];
  if (nok < 2) {
    cli_error(cmd, "%ld of %ld samples failed (%s)", job.failed, job.samples, job.first_why);
    rc = EXIT_SOLVER;
    goto done;
  }
  if (job.failed)
    fprintf(stderr, "armsim %s: note: %ld of %ld samples skipped, their steady states not all found "
            "(the first: %s)\n", cmd->name, job.failed, job.samples, job.first_why);
  scratch = malloc(sizeof(double) * (size_t)nok);
  band = malloc(sizeof *band * (size_t)npts * (size_t)nr);
  if (!scratch || !band) {
    cli_error(cmd, "out of memory");
    goto done;
  }
  int spatial = 0, angle[ARM_MAX_READOUTS];
  for (int r = 0; r < nr; r++) {
    ReadName rn;
    split_name(m->view.read[r].name, &rn);
    spatial |= rn.section > 0;
    angle[r] = !strcmp(rn.base, "phi");
  }
  for (int i = 0; i < npts; i++)
    for (int r = 0; r < nr; r++) {
      long n = 0;
      for (long k = 0; k < job.samples; k++)
        if (job.ok[k]) scratch[n++] = job.read[((size_t)k * npts + i) * nr + r];
      band[(size_t)i * nr + r] = arm_band(scratch, (int)n, angle[r]);
    }

  FILE *f = cli_output_begin(&out, cli_get(a, "out"));
  if (!strcmp(fmt, "json")) {
    const ArmFit *fit = &u->fit;
    fprintf(f, "{\"samples\":%ld,\"failed_samples\":%ld,\"grid\":%d,\"covariance_scale\":", job.samples,
            job.failed, G);
    json_num(f, scale);
    fprintf(f, ",\"seed\":%.0f,\"fit\":{\"keys\":[", seed);
    for (int j = 0; j < fit->nkeys; j++) fprintf(f, "%s\"%s\"", j ? "," : "", fit->keys[j]);
    fputs("],\"values\":[", f);
    for (int j = 0; j < fit->nkeys; j++) fputs(j ? "," : "", f), json_num(f, fit->value[j]);
    fputs("],\"std_errors\":[", f);
    for (int j = 0; j < fit->nkeys; j++) fputs(j ? "," : "", f), json_num(f, fit->std_error[j]);
    fputs("],\"log_covariance\":[", f);
    for (int j = 0; j < fit->nkeys; j++) {
      fputs(j ? ",[" : "[", f);
      for (int l = 0; l < fit->nkeys; l++) fputs(l ? "," : "", f), json_num(f, fit->cov[j * fit->nkeys + l]);
      fputc(']', f);
    }
    fputs("]},\"points\":[", f);
    for (int i = 0; i < npts; i++) {
      if (i) fputc(',', f);
      const double *row = nominal + (size_t)i * nc;
      json_point(f, m, row, band + (size_t)i * nr, row + np, spatial);
    }
    fputs("]}\n", f);
  } else {
    /* the pressures, then per readout its mean, p05, p95 and the nominal model's */
    for (int i = 0; i < np; i++) fprintf(f, "%s,", m->view.pressure[i]);
    for (int r = 0; r < nr; r++) {
      ReadName rn;
      split_name(m->view.read[r].name, &rn);
      for (int s = 0; s < 4; s++)
        fprintf(f, "%s_%s%s%s", rn.base, stat_names[s], rn.rest, r + 1 < nr || s < 3 ? "," : "\n");
    }
    double *line = malloc(sizeof(double) * (size_t)(np + 4 * nr));
    for (int i = 0; line && i < npts; i++) {
      const double *row = nominal + (size_t)i * nc;
      const ArmBand *b = band + (size_t)i * nr;
      memcpy(line, row, sizeof(double) * (size_t)np);
      for (int r = 0; r < nr; r++) {
        line[np + 4 * r] = b[r].mean;
        line[np + 4 * r + 1] = b[r].p05;
        line[np + 4 * r + 2] = b[r].p95;
        line[np + 4 * r + 3] = row[np + r];
      }
      arm_csv_write_values(f, line, np + 4 * nr);
    }
    if (!line) {
      cli_output_abort(&out);
      cli_error(cmd, "out of memory");
      goto done;
    }
    free(line);
  }
  rc = cli_output_commit(cmd, &out) ? EXIT_USAGE : EXIT_OK;
done:
  free(band);
  free(scratch);
  free(job.read);
  free(job.ok);
  free(nominal);
  free(u);
  arm_dataset_free(&ds);
  return rc;
}

int cmd_uncertainty(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "json|csv", uncertainty_body);
}
