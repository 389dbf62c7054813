/* armsim: one binary, one subcommand per job. */
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "armsim/common.h"
#include "cli.h"
#include "farm.h"
#include "model/params_io.h"
#include "model/numeric.h"
#include "model/sundials.h"

/* the pressures, as every command that takes them names them: --p1, --p2 for an arm of
 * two (the planar arm's names), --pressures for any (the view's order: each section's
 * actuators in turn, kPa absolute) */
#define PRESSURE_OPTS                                                                                 \
  {"p1", "KPA", "pressure of actuator 1, kPa absolute (an arm of two pressures)"},                   \
      {"p2", "KPA", "pressure of actuator 2, kPa absolute"},                                          \
      {"pressures", "LIST", "every actuator's pressure, kPa absolute: p1,p2 (planar) or p_1_1,...,p_S_A"}
#define SCHEDULE_OPT \
  {"schedule", "FILE", "CSV rows t,p1,p2 (or t,p_1_1,...) (s, kPa): a pressure step at each row; load columns fx_K..tz_K (K a module or tip; N, N m, base frame) after them, named by the header"}

#define THREADS_OPT {"threads", "K", "worker threads, 1..256 (default one per core; under mpirun one per rank)"}

static const CliOption params_opts[] = {
    {"format", "json", "output format (default json)"},
    {"keys", NULL, "print the key table (Markdown, as in docs/parameters.md) instead of the document"},
    {NULL, NULL, NULL},
};

static const CliOption simulate_opts[] = {
    PRESSURE_OPTS,
    {"t-end", "S", "simulated time, s (default 2)"},
    {"dt", "S", "output interval, s (default 0.01)"},
    {"q0", "LIST", "initial q as the CSV names it: s1..sN (m), theta1..thetaN (rad) (planar) or s, bx, by per module (default straight at rest)"},
    {"qd0", "LIST", "initial dq/dt, m/s and rad/s (default 0)"},
    SCHEDULE_OPT,
    {"rtol", "R", "CVODE relative tolerance (default 1e-6)"},
    {"atol", "A", "CVODE absolute tolerance (default 1e-9)"},
    {"newton", "auto|chain|dense", "Newton matrix of CVODE's steps: the chain's O(N) one, the dense exact one (the reference), auto: dense up to 8 coordinates (default auto)"},
    {"format", "csv|json", "output format (default csv)"},
    {"out", "FILE", "write here instead of stdout (whole or not at all)"},
    {"contacts", "FILE", "every touching point at each row, CSV: t, module, obstacle, f, x, y, z (m), vx, vy, vz (m/s), nx, ny, nz, depth (m), fn, ftx, fty, ftz (N), and object with objects (1-based; 0: none)"},
    {NULL, NULL, NULL},
};

static const CliOption equilibrium_opts[] = {
    PRESSURE_OPTS,
    {"format", "json|csv", "output format (default json)"},
    {"out", "FILE", "write here instead of stdout"},
    {NULL, NULL, NULL},
};

static const CliOption validate_opts[] = {
    {"data", "FILE", "measurements CSV (default: the paper's Tables II and III, data/paper_tables.csv)"},
    {"format", "text|json", "output format (default text)"},
    {"out", "FILE", "write here instead of stdout"},
    {NULL, NULL, NULL},
};

static const CliOption calibrate_opts[] = {
    {"data", "FILE", "measurements CSV (default: the paper's Tables II and III)"},
    {"fit", "KEYS", "comma-separated keys to fit (default stiffness.k0,stiffness.k1,force_gain)"},
    {"loo", NULL, "also leave-one-out cross-validation: the held-out RMS per table"},
    THREADS_OPT,
    {"out", "FILE", "write the fitted parameter document (JSON, for --params) here"},
    {NULL, NULL, NULL},
};

static const CliOption inverse_opts[] = {
    {"s", "M", "wanted arc length, m: the arm's with --theta, the section's with --kappa"},
    {"theta", "DEG", "with --s: the arm's total bend in its x-z plane, deg (> 0 bends toward +x, p1 > p2; two pressures)"},
    {"kappa", "K", "with --s: a section's wanted curvature, 1/m"},
    {"phi", "DEG", "with --kappa: the section's wanted bend direction from its x axis, deg (default 0)"},
    {"section", "J", "the section --kappa and --phi shape, 1..sections (default 1; the others' pressures stay p_atm)"},
    {"tip", "X,Y,Z", "wanted tip position, m (of the pressures that reach it, the least sum of (p - p_atm)^2)"},
    {"format", "text|json", "output format (default text)"},
    {NULL, NULL, NULL},
};

static const CliOption modes_opts[] = {
    PRESSURE_OPTS,
    {"format", "text|json", "output format (default text)"},
    {NULL, NULL, NULL},
};

static const CliOption sweep_opts[] = {
    {"grid", "N", "points per pressure across [p_min, p_max], 2..200 (default 11; spatial arms 3): at most 200000 points to stdout or JSON, more to a streamed --out FILE.csv"},
    {"format", "csv|json", "output format (default csv)"},
    {"out", "FILE", "write here instead of stdout; CSV rows stream into FILE.part as they are done, renamed FILE when all are"},
    {"resume", NULL, "with --out FILE.csv: continue FILE.csv.part, an interrupted run's rows, instead of starting again"},
    THREADS_OPT,
    {NULL, NULL, NULL},
};

static const CliOption batch_opts[] = {
    {"jobs", "FILE", "JSON lines, one job each (default: standard input)"},
    THREADS_OPT,
    {NULL, NULL, NULL},
};

static const CliOption uncertainty_opts[] = {
    {"data", "FILE", "measurements CSV the calibration is fitted to (default: the paper's Tables II and III)"},
    {"fit", "KEYS", "comma-separated keys to fit and perturb (default stiffness.k0,stiffness.k1,force_gain; a spatial arm takes these three alone)"},
    {"samples", "K", "Monte Carlo parameter sets, 2..100000, at most 2000000 steady states with the grid (default 200)"},
    {"grid", "N", "points per pressure across [p_min, p_max], 2..50 (default 5; spatial arms 2: 2^9 = 512 points for octarm)"},
    {"covariance-scale", "F", "the fit's covariance (of the keys' logarithms) times F, 0..1e6 (default 1; the bands go as sqrt F)"},
    {"seed", "S", "random seed, 0..2^32-1 (default 1): the same seed, the same points on any number of ranks or threads"},
    {"format", "json|csv", "output format (default json)"},
    {"out", "FILE", "write here instead of stdout"},
    THREADS_OPT,
    {NULL, NULL, NULL},
};

#define FRAME_OPTS                                                                          \
  {"width", "W", "image width, px, 16..4096 (default 640)"},                                \
      {"height", "H", "image height, px, 16..4096 (default 480)"},                          \
      {"camera", "AZ,EL,DIST", "azimuth (deg), elevation (deg), distance (m) (default: an arm in its x-z plane from the front; any other at 30,20, render framing it as it is, animate its reach)"}, \
      {"no-labels", NULL, "no text on the frame"},                                          \
      {"no-aa", NULL, "no anti-aliasing (default 4x MSAA)"}

static const CliOption render_opts[] = {
    PRESSURE_OPTS,
    {"t", "S", "the state at t s of the step response from rest (default: the steady state)"},
    FRAME_OPTS,
    {"out", "FILE.png", "the image (required)"},
    {NULL, NULL, NULL},
};

static const CliOption animate_opts[] = {
    PRESSURE_OPTS,
    SCHEDULE_OPT,
    {"t-end", "S", "simulated time, s (required)"},
    {"fps", "F", "frames per simulated second, 1..240 (default 30)"},
    FRAME_OPTS,
    {"out", "DIR", "directory for frame_00000.png... and video.mp4 (with ffmpeg) (required)"},
    {NULL, NULL, NULL},
};

static const CliOption plot_opts[] = {
    PRESSURE_OPTS,
    SCHEDULE_OPT,
    {"t-end", "S", "simulated time, s (time plot)"},
    {"validation", NULL, "measured vs the paper's model vs ours, Tables II and III"},
    {"data", "FILE", "measurements CSV for --validation, and --uncertainty's fit (default: the paper's tables)"},
    {"sweep", NULL, "the reachable workspace of tip positions"},
    {"grid", "N", "points per pressure for --sweep, 2..100 (default 11); for --uncertainty as uncertainty's"},
    {"uncertainty", NULL, "the workspace with the Monte Carlo bands of `armsim uncertainty` (two pressures)"},
    {"samples", "K", "with --uncertainty: as uncertainty's --samples"},
    {"covariance-scale", "F", "with --uncertainty: as uncertainty's"},
    {"seed", "S", "with --uncertainty: as uncertainty's"},
    {"out", "FILE.png", "the figure (required)"},
    {NULL, NULL, NULL},
};

static const CliOption serve_opts[] = {
    {"host", "ADDR", "numeric IPv4 address to listen on (default 127.0.0.1; any other needs the token)"},
    {"allow-host", "NAME", "a Host name to answer besides localhost, 127.0.0.1, [::1] (repeatable)"},
    {"token", "TOKEN", "require it on every API request (default: $ARMSIM_TOKEN, or random off loopback)"},
    {"no-token", NULL, "no token even off loopback: anyone who reaches the port drives the server"},
    {"client-max-sessions", "N", "sessions one client address may hold (default 8); more get 429"},
    {"client-max-streams", "N", "event streams one client address may hold (default 32); more get 429"},
    {"port", "N", "TCP port, 0 picks a free one (default 8080)"},
    {"max-sessions", "N", "live simulations at most, 1..4096 (default 64); more get 503"},
    {"max-connections", "N", "open connections at most (default 1000)"},
    {"idle-timeout", "S", "a session without requests or streams expires after S s (default 600)"},
    {"connection-timeout", "S", "an idle connection closes after S s (default 30)"},
    {"rate", "HZ", "display ticks per second: state events on each stream, 1..120 (default 30)"},
    {"render-threads", "N", "frame.png workers, each with its own OSMesa context (default 2)"},
    {"sim-threads", "N", "simulation workers stepping the sessions, and as many for POST .../inverse, 1..64 (default: one per online core)"},
    {"web", "DIR", "the page's files (default: web/ beside the build directory, else PREFIX/share/armsim/web beside an installed bin/armsim)"},
    {"quiet", NULL, "no access log on stderr"},
    {NULL, NULL, NULL},
};

static const CliCommand commands[] = {
    {"params", "Print the resolved parameter document (keys and units in docs/parameters.md).", "[model options]",
     params_opts, 1, cmd_params, 1},
    {"simulate",
     "Step response from the straight rest state (or --q0), integrated by SUNDIALS CVODE\n"
     "(BDF, its Newton systems O(N) on the chain). CSV columns: t, the coordinates, their\n"
     "rates, the readouts, the pressures: the planar arm's t, s1..sN, theta1..thetaN (rad),\n"
     "sdot1.., thetadot1.., s (m), theta_deg, tip_x, tip_z (m), p1, p2 (kPa); the others'\n"
     "s_J_I, bx_J_I, by_J_I, ..., s_J, kappa_J, phi_deg_J, tip_x, tip_y, tip_z, p_J_A; an arm\n"
     "with obstacles or objects then contact_count and contact_force_J (N, on section J); with\n"
     "objects each one's pose object_K_x, _y, _z (m), object_K_qw, _qx, _qy, _qz; every arm\n"
     "then energy (T + V - W, the contacts' springs in) and dissipated (J since t = 0).",
     "(--p1 KPA --p2 KPA | --pressures LIST | --schedule FILE) [options]", simulate_opts, 1, cmd_simulate},
    {"equilibrium",
     "Steady state for constant pressures by SUNDIALS KINSOL (Newton, line search, pressure\n"
     "continuation when needed), from the straight rest state.",
     "(--p1 KPA --p2 KPA | --pressures LIST) [options]", equilibrium_opts, 1, cmd_equilibrium},
    {"validate",
     "Steady states for every row of a measurement table (default: the paper's Tables II\n"
     "and III) beside the measurements and the paper's own simulation; RMS per table.",
     "[model options] [--data FILE] [--format text|json]", validate_opts, 1, cmd_validate},
    {"calibrate",
     "Fit parameters to measured steady states: GSL nonlinear least squares (trust region),\n"
     "residuals scaled by 5 mm and 5 deg, fitted keys kept positive (fitted as logarithms).\n"
     "Prints each value with its standard error and the RMS per table.",
     "[model options] [--data FILE] [--fit KEYS] [--loo] [--out FILE.json]", calibrate_opts, 1,
     cmd_calibrate},
    {"inverse",
     "Pressures within [p_min, p_max] whose steady state reaches a target: the arm's arc\n"
     "length and bend (--s --theta), a section's shape (--s --kappa --phi), or the tip (--tip).\n"
     "Exit 2 with the nearest reachable shape when the target is out of reach.",
     "[model options] (--s M --theta DEG | --s M --kappa K [--phi DEG] | --tip X,Y,Z) [--format text|json]",
     inverse_opts, 1, cmd_inverse},
    {"track",
     "A closed loop around the simulation along a path: at --control-rate it reads the\n"
     "measured tip (with --sensor-noise, --sensor-delay) and sets the commanded pressures:\n"
     "feed-forward from the inverse statics plus a PI correction (docs/control.md). Reports\n"
     "the tracking error; --out writes the trajectory beside the target.",
     "[model options] --path FILE.csv [--controller tip|shape] [--control-rate HZ] [--out FILE.csv] [--format text|json]",
     track_opts, 1, cmd_track},
    {"modes",
     "Linearized dynamics at the steady state: every mode's eigenvalue, natural frequency,\n"
     "damping ratio and dominant coordinate, sorted by frequency (GSL nonsymmetric eigensolver).",
     "[model options] (--p1 KPA --p2 KPA | --pressures LIST) [--format text|json]", modes_opts, 1, cmd_modes},
    {"sweep",
     "Steady states over a grid of every pressure across the working range (G^np of them):\n"
     "the reachable workspace. Columns: the pressures (kPa), then the readouts (planar:\n"
     "s (m), theta_deg, tip_x, tip_z (m); else s_J, kappa_J, phi_deg_J, tip_x, tip_y, tip_z).",
     "[model options] [--grid N] [--format csv|json] [--out FILE [--resume]] [--threads K]", sweep_opts, 1, cmd_sweep},
    {"uncertainty",
     "The steady shape's spread over the pressure range from the calibration's parameter\n"
     "uncertainty: parameter sets drawn from the fit's covariance (times --covariance-scale),\n"
     "each swept over the grid; per point the mean, the 5th and 95th percentiles and the\n"
     "calibrated model's own value (docs/uncertainty.md). The fit is of the planar arm.",
     "[model options] [--data FILE] [--fit KEYS] [--samples K] [--grid N] [--covariance-scale F] [--seed S]\n"
     "       [--format json|csv] [--out FILE] [--threads K]",
     uncertainty_opts, 1, cmd_uncertainty},
    {"batch",
     "Many jobs on every core: JSON lines in (simulate, equilibrium or inverse, with the CLI's\n"
     "names and defaults), one JSON line out per job, in input order (docs/batch.md).",
     "[--jobs FILE] [--threads K] < jobs.jsonl", batch_opts, 0, cmd_batch},
    {"render",
     "One frame of the arm, headless (OSMesa, llvmpipe): the steady state, or the state at\n"
     "--t of the step response from rest. An arm that bends in its x-z plane (every section\n"
     "of two actuators) from the front of that plane by default, any other obliquely. In a\n"
     "--world: its obstacles, objects and contact forces, at its own pressures by default.",
     "[model options] (--p1 KPA --p2 KPA | --pressures LIST | --world FILE) [--t S] [--width W] [--height H] [--camera AZ,EL,DIST] --out FILE.png",
     render_opts, 1, cli_run_plugin, 0, "render", "cmd_render"},
    {"animate",
     "Numbered PNG frames of one simulation at --fps, and DIR/video.mp4 when ffmpeg is\n"
     "installed. A progress bar on stderr for long runs.",
     "[model options] (--p1 KPA --p2 KPA | --pressures LIST | --schedule FILE.csv) --t-end S [--fps F] --out DIR",
     animate_opts, 1, cli_run_plugin, 0, "render", "cmd_animate"},
    {"plot",
     "Figures with PLplot: s(t) and theta(t) of one simulation; --validation: measured vs\n"
     "the paper's model vs ours; --sweep: the reachable workspace; --uncertainty: the\n"
     "calibrated workspace with each point's 5-95 % band of the tip (armsim uncertainty).",
     "[model options] (--p1 KPA --p2 KPA | --pressures LIST | --schedule FILE) --t-end S --out FILE.png\n"
     "       armsim plot [model options] --validation --out FILE.png\n"
     "       armsim plot [model options] --sweep [--grid N] --out FILE.png\n"
     "       armsim plot [model options] --uncertainty [--grid N] [--samples K] [--covariance-scale F] [--seed S] --out FILE.png",
     plot_opts, 1, cli_run_plugin, 0, "render", "cmd_plot"},
    {"serve",
     "The live visualiser: a web page whose sliders set the pressures while the server steps\n"
     "each tab's simulation in real time and streams its states (HTTP API in docs/http-api.md).\n"
     "The first line on stdout is `listening on http://HOST:PORT/`; SIGINT or SIGTERM stop it.",
     "[model options] [--host ADDR] [--port N] [--token T | --no-token] [--allow-host NAME]... [--quiet]",
     serve_opts, 1, cli_run_plugin, 0, "serve", "cmd_serve"},
};

static void usage(FILE *f) {
  fprintf(f, "usage: armsim COMMAND [options]   (armsim COMMAND --help for its options)\n\n"
             "commands:\n");
  /* each command's first sentence, its line breaks rejoined and wrapped under it */
  for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++) {
    const char *c = commands[i].summary;
    fprintf(f, "  %-12s", commands[i].name);
    int col = 14;
    while (*c) {
      const char *w = c;
      while (*w && *w != ' ' && *w != '\n') w++;
      const int len = (int)(w - c);
      if (col + 1 + len > 92) {
        fprintf(f, "\n%15s", "");
        col = 15;
      } else {
        fputc(' ', f);
        col++;
      }
      fprintf(f, "%.*s", len, c);
      col += len;
      if (len && c[len - 1] == '.') break; /* the sentence's end */
      c = *w ? w + 1 : w;
    }
    fputc('\n', f);
  }
  fprintf(f, "\nexit codes: 0 success, 2 bad usage or input, 3 solver failure\n"
             "armsim --version prints its version, then the libraries it runs on\n");
}

/* the version (the C API's, include/armsim/common.h), then the libraries behind the
 * figures, where a bug report or a golden-image difference starts (GET /api/health and
 * make bench name the OpenGL renderer); help2man reads the first line */
static void version(void) {
  char sundials[128], why[3 * PATH_MAX + 256];
  arm_sundials_build(sundials, (int)sizeof sundials);
  printf("armsim %s\n%s\nGSL %s\ncJSON %s\n", ARMSIM_VERSION_STRING, sundials, arm_gsl_version(),
         arm_cjson_version());
  /* the plugins' libraries, asked of the plugins */
  static const char *const libs[2][3] = {{"render", "arm_png_version", "libpng"},
                                         {"serve", "arm_mhd_version", "libmicrohttpd"}};
  for (int i = 0; i < 2; i++) {
    const char *(*v)(void) = (const char *(*)(void))cli_plugin_symbol(libs[i][0], libs[i][1], why, sizeof why);
    printf("%s %s\n", libs[i][2], v ? v() : why);
  }
}

static int run(int argc, char **argv) {
  if (argc < 2) {
    usage(stderr);
    return EXIT_USAGE;
  }
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
    usage(stdout);
    return EXIT_OK;
  }
  if (!strcmp(argv[1], "--version")) {
    version();
    return EXIT_OK;
  }
  for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
    if (!strcmp(argv[1], commands[i].name))
      return commands[i].run(&commands[i], argc - 2, argv + 2);
  fprintf(stderr, "armsim: unknown command '%s' (see armsim --help)\n", argv[1]);
  return EXIT_USAGE;
}

int main(int argc, char **argv) {
  if (arm_farm_init(&argc, &argv)) return EXIT_USAGE;
  const int rc = run(argc, argv);
  arm_farm_finalize();
  return rc;
}
