/* armsim validate | calibrate | inverse | modes */
#include "cli.h"

#include "model/model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/farm.h"
#include "model/calibrate.h"
#include "model/params_io.h"
#include "model/report.h"

#define DEG (180.0 / M_PI)

static int load_data(const CliCommand *cmd, const CliArgs *a, ArmDataset *ds) {
  ArmError err = {0};
  const char *path = cli_get(a, "data");
  if ((path ? arm_dataset_load(path, ds, &err) : arm_dataset_paper(ds, &err))) {
    cli_error(cmd, "%s", err.message);
    return -1;
  }
  return 0;
}

/* the measurement tables give two pressures a row (p1_kpa, p2_kpa) */
static int two_pressures(const CliCommand *cmd, const ArmModel *m) {
  if (m->np == 2) return 0;
  cli_error(cmd, "--arm: %s compares steady states with measurements of two pressures (p1_kpa, "
            "p2_kpa); this arm has %d", cmd->name, m->np);
  return -1;
}

static void print_rms(FILE *f, const char *label, const ArmDataset *ds, const double *s,
                      const double *th) {
  static const char *const names[2] = {"Table III (no gravity)", "Table II (gravity)"};
  for (int g = 1; g >= 0; g--) {
    ArmTableRms r = arm_table_rms(ds, g, s, th);
    if (!r.rows) continue;
    fprintf(f, "%-24s %2d rows  %s: s %6.2f mm  theta %6.2f deg", names[g], r.rows, label,
            r.s_model_mm, r.theta_model_deg);
    if (isfinite(r.s_paper_mm))
      fprintf(f, "   paper's model: s %6.2f mm  theta %6.2f deg", r.s_paper_mm, r.theta_paper_deg);
    fputc('\n', f);
  }
}

/* --- validate --- */

static int validate_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                         ArmData *d) {
  (void)d;
  int rc = EXIT_USAGE;
  ArmDataset ds = {0};
  double *s = NULL, *th = NULL;
  ArmError err = {0};
  if (two_pressures(cmd, m) || load_data(cmd, a, &ds)) goto done;
  s = malloc(sizeof(double) * 2 * (size_t)ds.n);
  th = s + ds.n;
  if (arm_predict(&m->par, &ds, NULL, NULL, s, th, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = strstr(err.message, "no steady state") ? EXIT_SOLVER : EXIT_USAGE;
    goto done;
  }
  CliOutput out;
  FILE *f = cli_output_begin(&out, cli_get(a, "out"));
  if (!strcmp(fmt, "json")) {
    char *doc = arm_json_validation(&m->par, &ds, s, th);
    fprintf(f, "%s\n", doc);
    free(doc);
  } else {
    fprintf(f, "preset %s, %d modules; steady states by KINSOL; errors are model - measured\n\n",
            m->par.preset, m->n);
    fprintf(f, "%-7s %8s %8s | %7s %7s %7s | %7s %7s %7s | %8s %8s | %7s %7s\n", "table",
            "p1 kPa", "p2 kPa", "s meas", "paper", "ours", "th meas", "paper", "ours",
            "ds paper", "ds ours", "dth pap", "dth our");
    fprintf(f, "%-7s %8s %8s | %7s %7s %7s | %7s %7s %7s | %8s %8s | %7s %7s\n", "", "", "",
            "m", "m", "m", "deg", "deg", "deg", "mm", "mm", "deg", "deg");
    for (int i = 0; i < ds.n; i++) {
      const ArmMeasurement *w = &ds.rows[i];
      fprintf(f, "%-7s %8.3f %8.3f | %7.3f %7.3f %7.3f | %7.1f %7.1f %7.1f | %8.1f %8.1f | %7.1f %7.1f\n",
              w->gravity ? "II" : "III", w->p1, w->p2, w->s, w->s_paper, s[i], w->theta_deg,
              w->theta_paper_deg, th[i], 1e3 * (w->s_paper - w->s), 1e3 * (s[i] - w->s),
              w->theta_paper_deg - w->theta_deg, th[i] - w->theta_deg);
    }
    fprintf(f, "\nRMS against the measurements:\n");
    print_rms(f, "ours", &ds, s, th);
  }
  rc = cli_output_commit(cmd, &out) ? EXIT_USAGE : EXIT_OK;
done:
  free(s);
  arm_dataset_free(&ds);
  return rc;
}

int cmd_validate(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "text|json", validate_body);
}

/* --- calibrate --- */

static void print_fit(FILE *f, const ArmFit *fit) {
  for (int j = 0; j < fit->nkeys; j++)
    fprintf(f, "  %-16s = %-12.6g +/- %.3g\n", fit->keys[j], fit->value[j], fit->std_error[j]);
  fprintf(f, "  chi2 = %.4g (residuals scaled by %g mm and %g deg), %d iterations\n", fit->chi2,
          ARM_FIT_SCALE_S_M * 1e3, ARM_FIT_SCALE_THETA_DEG, fit->iterations);
}

/* calibrate --loo on the farm: fold i (one item) is row i predicted by a fit to all the
 * others, started from the full fit and its steady states (each fold from the same
 * start, so that no fold depends on another and any number of workers gives the same
 * bytes). Its result: [status][s (m)][theta (deg)] as raw doubles, or status 1 and the
 * one-line reason. */
typedef struct LooJob {
  const ArmParams *p;      /* the full fit */
  const char *keys;
  const ArmDataset *ds;
  const double *q_full;    /* ds->n x nq: the full fit's steady states */
  int nq;
  double *s, *th;          /* rank 0's, by emit */
  char why[400];           /* the first fold that failed (rank 0) */
} LooJob;

typedef struct LooWorker {
  double *q_cache;
  double *s, *th;
  int *use;
} LooWorker;

static int loo_next(void *ctx, long i, ArmBuf *in) {
  const LooJob *j = ctx;
  (void)in;
  return i < j->ds->n;
}

static void *loo_worker_create(void *ctx) {
  const LooJob *j = ctx;
  const size_t n = (size_t)j->ds->n;
  LooWorker *w = calloc(1, sizeof *w);
  if (!w) return NULL;
  w->q_cache = malloc(sizeof(double) * (n * (size_t)j->nq + 2 * n));
  w->use = malloc(sizeof(int) * n);
  if (!w->q_cache || !w->use) {
    free(w->q_cache);
    free(w->use);
    free(w);
    return NULL;
  }
  w->s = w->q_cache + n * (size_t)j->nq;
  w->th = w->s + n;
  return w;
}

static void loo_worker_free(void *worker) {
  LooWorker *w = worker;
  free(w->q_cache);
  free(w->use);
  free(w);
}

static int loo_work(void *ctx, void *worker, long i, const char *in, size_t in_len, ArmBuf *out) {
  const LooJob *j = ctx;
  LooWorker *w = worker;
  (void)in, (void)in_len;
  const int n = j->ds->n;
  ArmParams pi = *j->p;
  ArmFit fi;
  ArmError err = {0};
  memcpy(w->q_cache, j->q_full, sizeof(double) * (size_t)n * (size_t)j->nq);
  for (int k = 0; k < n; k++) w->use[k] = k != i;
  int bad = arm_calibrate(&pi, j->keys, j->ds, w->use, w->q_cache, &fi, &err);
  for (int k = 0; k < n; k++) w->use[k] = k == i;
  if (!bad) bad = arm_predict(&pi, j->ds, w->use, w->q_cache, w->s, w->th, &err);
  const double v[3] = {bad ? 1 : 0, w->s[i], w->th[i]};
  if (bad) {
    arm_buf_append(out, v, sizeof v[0]);
    return arm_buf_printf(out, "leave-one-out, row %d: %s", j->ds->rows[i].line, err.message) ? 1 : 0;
  }
  return arm_buf_append(out, v, sizeof v) ? 1 : 0;
}

static int loo_emit(void *ctx, long i, const char *out, size_t out_len) {
  LooJob *j = ctx;
  double v[3];
  if (out_len < sizeof v[0]) return 1;
  memcpy(v, out, sizeof v[0]);
  if (v[0] != 0) { /* the first failure ends the run, its reason kept */
    snprintf(j->why, sizeof j->why, "%.*s", (int)(out_len - sizeof v[0]), out + sizeof v[0]);
    return 1;
  }
  if (out_len != sizeof v) return 1;
  memcpy(v, out, sizeof v);
  j->s[i] = v[1];
  j->th[i] = v[2];
  return 0;
}

static int calibrate_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                          ArmData *d) {
  (void)d;
  (void)fmt;
  int rc = EXIT_USAGE;
  ArmDataset ds = {0};
  double *buf = NULL, threads = 0;
  ArmError err = {0};
  CliOutput out = {0};
  const char *keys = cli_has(a, "fit") ? cli_get(a, "fit") : "stiffness.k0,stiffness.k1,force_gain";
  if (cli_number(cmd, a, "threads", 0, 1, 256, "threads", &threads)) goto done;
  if (threads != floor(threads)) {
    cli_error(cmd, "--threads: %s is not a whole number in [1, 256]", cli_get(a, "threads"));
    goto done;
  }
  if (two_pressures(cmd, m) || load_data(cmd, a, &ds)) goto done;
  const int nq = m->nq, n = ds.n;
  buf = calloc((size_t)n * (nq + 4), sizeof(double));
  double *q_cache = buf, *s = buf + (size_t)n * nq, *th = s + n, *s_loo = th + n, *th_loo = s_loo + n;
  ArmParams p = m->par;
  ArmFit fit;
  /* every rank fits alike (under MPI the folds' job must be the same everywhere) */
  if (arm_calibrate(&p, keys, &ds, NULL, q_cache, &fit, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = strncmp(err.message, "fit:", 4) ? EXIT_SOLVER : EXIT_USAGE;
    goto done;
  }
  arm_predict(&p, &ds, NULL, q_cache, s, th, &err);

  if (cli_has(a, "loo")) {
    /* each row predicted by a fit to all the others, started from the full fit */
    LooJob job = {.p = &p, .keys = keys, .ds = &ds, .q_full = q_cache, .nq = nq, .s = s_loo, .th = th_loo};
    ArmFarmJob fj = {.ctx = &job, .next = loo_next, .worker_create = loo_worker_create,
                     .worker_free = loo_worker_free, .work = loo_work, .emit = loo_emit,
                     .threads = (int)threads};
    char why[256];
    if (arm_farm_run(&fj, why, sizeof why)) {
      cli_error(cmd, "%s", job.why[0] ? job.why : why);
      rc = EXIT_SOLVER;
      goto done;
    }
  }

  /* the output, after the farm: rank 0's alone (the others hold no folds' results) */
  if (arm_farm_rank() != 0) {
    rc = EXIT_OK;
    goto done;
  }
  printf("calibrated %s (%d modules) to %d rows of %s\n", m->par.preset, m->n, n,
         cli_has(a, "data") ? cli_get(a, "data") : "the paper's Tables II and III");
  print_fit(stdout, &fit);
  printf("\nRMS in the fit (rows seen):\n");
  print_rms(stdout, "fitted", &ds, s, th);
  if (cli_has(a, "loo")) {
    printf("\nRMS held out (leave-one-out: each row predicted by a fit without it):\n");
    print_rms(stdout, "held out", &ds, s_loo, th_loo);
  }

  if (cli_has(a, "out")) {
    FILE *f = cli_output_begin(&out, cli_get(a, "out"));
    char *doc = arm_params_to_json_ex(&p, 0);
    fprintf(f, "%s\n", doc);
    free(doc);
    if (cli_output_commit(cmd, &out)) goto done;
    printf("\nwrote %s\n", cli_get(a, "out"));
  }
  rc = EXIT_OK;
done:
  free(buf);
  arm_dataset_free(&ds);
  return rc;
}

int cmd_calibrate(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, NULL, calibrate_body);
}

/* --- inverse --- */

/* the pressures named, "p1 = 1.234, p2 = ..." */
static void pressure_list(const ArmModel *m, const double *p, int digits, char *out, size_t out_sz) {
  size_t n = 0;
  out[0] = '\0';
  for (int i = 0; i < m->np && n < out_sz; i++)
    n += (size_t)snprintf(out + n, out_sz - n, "%s%s = %.*f", i ? ", " : "", m->view.pressure[i], digits, p[i]);
}

/* --tip X,Y,Z: the arm's tip; --s, --kappa, --phi [--section J]: a section's shape; */
static int inverse_reach(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, ArmData *d,
                         const char *fmt) {
  const int tip = cli_has(a, "tip");
  double target[3], p[ARM_MAX_PRESSURES], q[ARM_MAX_Q], got[3], sec = 1;
  ArmError err = {0};
  if (tip) {
    if (cli_list(cmd, a, "tip", 3, target)) return EXIT_USAGE;
  } else {
    double s_t, kappa, phi;
    if (cli_required_number(cmd, a, "s", 1e-3, 10, "m", &s_t) ||
        cli_required_number(cmd, a, "kappa", 0, 1000, "1/m", &kappa) ||
        cli_number(cmd, a, "phi", 0, -360, 360, "deg", &phi) ||
        cli_number(cmd, a, "section", 1, 1, m->nsec, "", &sec))
      return EXIT_USAGE;
    if (sec != floor(sec)) {
      cli_error(cmd, "--section: %g is not a whole number in [1, %d]", sec, m->nsec);
      return EXIT_USAGE;
    }
    target[0] = s_t;
    target[1] = kappa * s_t * cos(phi / DEG);
    target[2] = kappa * s_t * sin(phi / DEG);
  }
  for (int i = 0; i < m->np; i++) p[i] = m->par.p_atm; /* the held ones (section: the others') */
  const int got_rc = arm_inverse_reach(m, d, tip ? -1 : (int)sec - 1, target, p, q, got, &err);
  if (got_rc < 0) {
    cli_error(cmd, "%s", err.message);
    return EXIT_SOLVER;
  }
  char names[512];
  pressure_list(m, p, 3, names, sizeof names);
  const double th = hypot(got[1], got[2]);
  if (got_rc == 1) {
    if (tip)
      cli_error(cmd, "tip (%g, %g, %g) m is out of reach within [%g, %g] kPa; nearest: (%.4f, %.4f, "
                "%.4f) m at %s kPa", target[0], target[1], target[2], m->par.p_min, m->par.p_max, got[0],
                got[1], got[2], names);
    else
      cli_error(cmd, "s = %g m, kappa = %g 1/m, phi = %g deg is out of reach within [%g, %g] kPa; nearest: "
                "s = %.4f m, kappa = %.4f 1/m, phi = %.2f deg at %s kPa", target[0],
                hypot(target[1], target[2]) / target[0], atan2(target[2], target[1]) * DEG, m->par.p_min,
                m->par.p_max, got[0], th / got[0], atan2(got[2], got[1]) * DEG, names);
    return EXIT_USAGE;
  }
  if (!strcmp(fmt, "json")) {
    ArmEquilibrium info = {0};
    char *doc = arm_json_equilibrium(m, q, p, &info);
    printf("%s\n", doc);
    free(doc);
  } else {
    printf("%s kPa%s\n", names, tip && m->np > 3 ? "  (of the pressures that reach it, the least "
                                                     "sum of (p - p_atm)^2)" : "");
    if (tip) printf("  ->  tip = (%.5f, %.5f, %.5f) m\n", got[0], got[1], got[2]);
    else printf("  ->  s = %.6f m, kappa = %.5f 1/m, phi = %.3f deg\n", got[0], th / got[0],
                atan2(got[2], got[1]) * DEG);
  }
  return EXIT_OK;
}

/* --s, --theta: the arm's arc length and its bend in its x-z plane, from two pressures */
static int inverse_bend(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, ArmData *d,
                        const char *fmt) {
  double s_t, th_t, p1, p2, q[ARM_MAX_Q];
  ArmError err = {0};
  ArmShape sh;
  if (m->np != 2) {
    cli_error(cmd, "--theta: the bend of an arm of two pressures; this arm has %d (--s --kappa --phi "
              "for a section's shape, --tip for the tip)", m->np);
    return EXIT_USAGE;
  }
  if (cli_required_number(cmd, a, "s", 1e-3, 10, "m", &s_t) ||
      cli_required_number(cmd, a, "theta", -720, 720, "deg", &th_t))
    return EXIT_USAGE;
  int got = arm_inverse(m, d, s_t, th_t / DEG, &p1, &p2, q, &sh, &err);
  if (got < 0) {
    cli_error(cmd, "%s", err.message);
    return EXIT_SOLVER;
  }
  if (got == 1) {
    cli_error(cmd, "s = %g m, theta = %g deg is out of reach within [%g, %g] kPa; nearest: "
              "s = %.4f m, theta = %.2f deg at %s = %.3f, %s = %.3f kPa", s_t, th_t, m->par.p_min,
              m->par.p_max, sh.s, sh.theta * DEG, m->view.pressure[0], p1, m->view.pressure[1], p2);
    return EXIT_USAGE;
  }
  if (!strcmp(fmt, "json")) {
    char *doc = arm_json_inverse(p1, p2, &sh, 1);
    printf("%s\n", doc);
    free(doc);
  } else {
    printf("%s = %.4f kPa, %s = %.4f kPa  ->  s = %.6f m, theta = %.4f deg, tip = (%.4f, %.4f) m\n",
           m->view.pressure[0], p1, m->view.pressure[1], p2, sh.s, sh.theta * DEG, sh.tip[0], sh.tip[1]);
  }
  return EXIT_OK;
}

static int inverse_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                        ArmData *d) {
  int rc;
  /* the target the options name: the tip, a section's shape, or the bend of two pressures */
  if (cli_has(a, "tip") || cli_has(a, "kappa")) rc = inverse_reach(cmd, a, m, d, fmt);
  else if (cli_has(a, "theta")) rc = inverse_bend(cmd, a, m, d, fmt);
  else {
    cli_error(cmd, "a target is required: --tip X,Y,Z (m), --s M --kappa K [--phi DEG] [--section J], "
              "or --s M --theta DEG (an arm of two pressures)");
    rc = EXIT_USAGE;
  }
  return rc;
}

int cmd_inverse(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "text|json", inverse_body);
}

/* --- modes --- */

static int modes_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                      ArmData *d) {
  int rc = EXIT_USAGE;
  ArmMode *modes = malloc(sizeof *modes * 2 * (size_t)m->nq);
  double p[ARM_MAX_PRESSURES], q[ARM_MAX_Q];
  ArmError err = {0};
  char name[16];
  ArmEquilibrium info;
  if (cli_pressure_vector(cmd, a, m, p)) goto done;
  int n;
  if (arm_equilibrium(m, d, p, NULL, q, &info, &err) || (n = arm_modes(m, d, q, p, modes, &err)) < 0) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  if (!strcmp(fmt, "json")) {
    char *doc = arm_json_modes(m, p, modes, n);
    printf("%s\n", doc);
    free(doc);
  } else {
    /* where: the pressures and the view's readouts */
    char names[512];
    double read[ARM_MAX_READOUTS];
    pressure_list(m, p, 3, names, sizeof names);
    arm_readouts(m, q, read);
    printf("linearized at the steady state of %s kPa:\n ", names);
    for (int r = 0; r < m->view.nread; r++) printf(" %s = %.4g", m->view.read[r].name, read[r]);
    printf("\n\n");
    printf("%4s %12s %12s %14s %14s  %-9s %-8s %s\n", "mode", "Re 1/s", "Im 1/s", "frequency Hz",
           "damping ratio", "dominant", "damper", "kind");
    for (int k = 0; k < n; k++)
      printf("%4d %12.5g %12.5g %14.5g %14.4f  %-9s %-8s %s\n", k + 1, modes[k].re, modes[k].im,
             modes[k].frequency_hz, modes[k].damping_ratio,
             arm_coordinate_name(m, modes[k].coordinate, name, sizeof name),
             arm_damper_name(modes[k].damper),
             modes[k].im > 0 ? "oscillatory" : "real (overdamped)");
  }
  rc = EXIT_OK;
done:
  free(modes);
  return rc;
}

int cmd_modes(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "text|json", modes_body);
}
