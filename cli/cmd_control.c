/* armsim track: a closed loop (model/control.h) along a path file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "model/control.h"

const CliOption track_opts[] = {
    {"path", "FILE", "CSV t,x,y,z (s, m, base frame; the planar arm's y 0), or a shape path (docs/control.md), times increasing; linear between rows"},
    {"controller", "tip|shape", "the built-in law (default tip)"},
    {"control-rate", "HZ", "control ticks per second, (0, 10000] (default 100)"},
    {"sensor-noise", "M", "standard deviation of the Gaussian noise on each measured tip component, m, [0, 1] (default 0)"},
    {"sensor-delay", "S", "the controller sees the state this late, s, [0, 10] (default 0)"},
    {"seed", "N", "the noise's seed, 0..4294967295 (default 1)"},
    {"kp", "K", "proportional gain, >= 0 (default 0.2)"},
    {"ki", "K", "integral gain, 1/s, >= 0 (default 1)"},
    {"dt", "S", "--out's row interval, s (default 0.01)"},
    {"rtol", "R", "CVODE relative tolerance (default 1e-4: the errors move < 0.01 mm from 1e-6)"},
    {"atol", "A", "CVODE absolute tolerance (default 1e-7)"},
    {"out", "FILE", "the trajectory, CSV: t, target_x/y/z, tip_x/y/z (m), the commands (p1_cmd, p_cmd_J_A) and the chambers' pressures (p1, p_J_A; kPa); whole or not at all"},
    {"format", "text|json", "output format (default text)"},
    {NULL, NULL, NULL},
};

static int track_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m, ArmData *d) {
  const char *file = cli_get(a, "path"), *kind = cli_get(a, "controller");
  if (!file) {
    cli_error(cmd, "--path is required (a CSV t,x,y,z)");
    return EXIT_USAGE;
  }
  if (!kind) kind = "tip";
  if (strcmp(kind, "tip") && strcmp(kind, "shape")) {
    cli_error(cmd, "--controller: '%s' is not one of tip, shape", kind);
    return EXIT_USAGE;
  }
  double rate, noise, delay, seed, kp, ki, dt, rtol, atol;
  if (cli_number(cmd, a, "control-rate", 100, -INFINITY, INFINITY, "Hz", &rate)) return EXIT_USAGE;
  if (!(rate > 0 && rate <= ARM_CONTROL_MAX_RATE_HZ)) {
    cli_error(cmd, "--control-rate: %g Hz is outside (0, %g]", rate, ARM_CONTROL_MAX_RATE_HZ);
    return EXIT_USAGE;
  }
  if (cli_number(cmd, a, "sensor-noise", 0, 0, 1, "m", &noise) ||
      cli_number(cmd, a, "sensor-delay", 0, 0, ARM_CONTROL_MAX_DELAY_S, "s", &delay) ||
      cli_number(cmd, a, "seed", 1, 0, 4294967295.0, "", &seed) || cli_number(cmd, a, "kp", ARM_CONTROL_KP, 0, 1e6, "", &kp) ||
      cli_number(cmd, a, "ki", ARM_CONTROL_KI, 0, 1e6, "1/s", &ki) || cli_number(cmd, a, "dt", 0.01, 1e-6, 1e3, "s", &dt) ||
      cli_number(cmd, a, "rtol", 1e-4, 1e-12, 0.1, "", &rtol) || cli_number(cmd, a, "atol", 1e-7, 1e-15, 0.1, "", &atol))
    return EXIT_USAGE;
  if (seed != floor(seed)) {
    cli_error(cmd, "--seed: %g is not a whole number in [0, 4294967295]", seed);
    return EXIT_USAGE;
  }
  ArmError err = {0};
  char *text = arm_read_text_file("--path", file, 64L << 20, &err);
  if (!text) {
    cli_error(cmd, "%s", err.message);
    return EXIT_USAGE;
  }
  double *path = NULL;
  int nrows = 0, ncols = 0, shape = 0;
  const int bad = arm_control_path_parse(m, text, &path, &nrows, &ncols, &shape, &err);
  free(text);
  if (bad) {
    cli_error(cmd, "--path %s: %s", file, err.message);
    return EXIT_USAGE;
  }
  ArmController *c = arm_controller_from_path(m, kind, path, nrows, ncols, shape, rate, &err);
  free(path);
  if (!c) {
    cli_error(cmd, "%s%s", !strcmp(err.field, "path") ? "--" : "", err.message);
    return !strcmp(err.field, "") ? EXIT_SOLVER : EXIT_USAGE;
  }
  if (arm_controller_set_gains(c, kp, ki, ARM_CONTROL_LAMBDA, &err) ||
      arm_controller_set_sensor(c, noise, delay, (unsigned long)seed, &err)) {
    cli_error(cmd, "--%s", err.message);
    arm_controller_free(c);
    return EXIT_USAGE;
  }
  d->rtol = rtol;
  d->atol = atol;
  if (arm_track_start(m, d, &err)) { /* at rest at p_atm */
    cli_error(cmd, "%s", err.message);
    arm_controller_free(c);
    return EXIT_SOLVER;
  }
  const char *outpath = cli_get(a, "out");
  long nr = 0;
  double *rows = NULL;
  const int nc = arm_track_ncols(m);
  if (outpath) {
    nr = arm_track_nrows(arm_controller_t_end(c), dt, &err);
    if (nr < 0) {
      cli_error(cmd, "%s", err.message);
      arm_controller_free(c);
      return EXIT_USAGE;
    }
    rows = malloc(sizeof(double) * (size_t)nr * (size_t)nc);
    if (!rows) {
      cli_error(cmd, "out of memory for %ld rows", nr);
      arm_controller_free(c);
      return EXIT_SOLVER;
    }
  }
  ArmTrackStats st;
  const double t0 = arm_now_s();
  const int failed = arm_track(c, d, dt, rows, nr, &st, &err);
  const double wall = arm_now_s() - t0;
  const double t_end = arm_controller_t_end(c);
  const int knots = arm_controller_knots(c);
  arm_controller_free(c);
  if (failed) {
    cli_error(cmd, "%s", err.message);
    free(rows);
    return EXIT_SOLVER;
  }
  if (outpath) {
    CliOutput out;
    FILE *f = cli_output_begin(&out, outpath);
    char name[64];
    for (int i = 0; i < nc; i++) {
      arm_track_column(m, i, name, sizeof name);
      fprintf(f, "%s%s", i ? "," : "", name);
    }
    fputc('\n', f);
    for (long k = 0; k < nr; k++) arm_csv_write_values(f, rows + (size_t)k * (size_t)nc, nc);
    free(rows);
    if (cli_output_commit(cmd, &out)) return EXIT_USAGE;
  }
  if (!strcmp(fmt, "json")) {
    printf("{\"controller\": \"%s\", \"t_end_s\": %.17g, \"control_rate_hz\": %.17g, \"ticks\": %ld, \"knots\": %d, "
           "\"rms_error_m\": %.17g, \"max_error_m\": %.17g, \"final_error_m\": %.17g, \"rms_error_settled_m\": %.17g, "
           "\"wall_s\": %.6g}\n",
           kind, t_end, rate, st.ticks, knots, st.rms_error_m, st.max_error_m, st.final_error_m,
           st.rms_error_settled_m, wall);
  } else {
    printf("%s loop at %g Hz along %s (%.3g s, %d feed-forward knots): tip error RMS %.3f mm, after the first "
           "%g s %.3f mm, max %.3f mm, final %.3f mm; %.3g s of wall clock (%.1fx real time)\n",
           kind, rate, file, t_end, knots, st.rms_error_m * 1e3, ARM_TRACK_SETTLE_S, st.rms_error_settled_m * 1e3,
           st.max_error_m * 1e3, st.final_error_m * 1e3, wall, t_end / wall);
  }
  return EXIT_OK;
}

int cmd_track(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "text|json", track_body);
}
