/* CLI tests: the real binary, its outputs, exit codes and messages. */
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "armsim/common.h"

static int lines(const char *s) {
  int n = 0;
  for (; *s; s++) n += *s == '\n';
  return n;
}

static int exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

static void test_params_prints_every_key(void) {
  CHECK(harness_run("params") == 0);
  const char *keys[] = {"\"preset\"", "\"modules\"", "\"kinematics\"", "\"actuation\"",
                        "\"rotation\"", "\"gravity\"", "\"rest_length\"", "\"rod_length\"",
                        "\"sleeve_diameter\"", "\"force_gain\"", "\"stiffness\"", "\"k0\"",
                        "\"k1\"", "\"masses\"", "\"inertias\"", "\"damping\"",
                        "\"damping_ratio\"", "\"p_atm\"", "\"p_min\"", "\"p_max\"",
                        "\"bending_damping\"", "\"bending_damping_ratio\""};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
    if (!strstr(harness_out, keys[i])) fprintf(stderr, "  missing %s\n", keys[i]);
    CHECK(strstr(harness_out, keys[i]));
  }
  /* the resolved bending dampers: 3 positive values, the first (the heaviest rotation) the largest */
  const char *bd = strstr(harness_out, "\"bending_damping\":\t[");
  double c1, c2, c3;
  CHECK(bd && sscanf(bd + 20, "%lf, %lf, %lf]", &c1, &c2, &c3) == 3 && c1 > c2 && c2 > c3 && c3 > 0);
  CHECK(harness_run("params --preset paper --gravity off --modules 4") == 0);
  CHECK(strstr(harness_out, "\"gravity\":\t0") && strstr(harness_out, "\"modules\":\t4"));
  CHECK(strstr(harness_err, "warning")); /* the paper's actuation at N != 3 */
}

/* docs/parameters.md's table is the key table, as `params --keys` prints it, and
 * `params --help` lists every key */
static void test_parameters_doc_table_is_the_key_table(void) {
  static char doc[1 << 17];
  harness_slurp("docs/parameters.md", doc, sizeof doc);
  CHECK(harness_run("params --keys") == 0 && lines(harness_out) == 2 + 33 + 14); /* the arm's keys, a section's */
  if (!strstr(doc, harness_out))
    fprintf(stderr, "  docs/parameters.md lacks `armsim params --keys`' table: paste it in\n");
  CHECK(strstr(doc, harness_out));
  static char table[1 << 14];
  memcpy(table, harness_out, sizeof table - 1);
  CHECK(harness_run("params --help") == 0);
  int keys = 0;
  for (char *row = strstr(table, "\n| `"); row; row = strstr(row + 1, "\n| `"), keys++) {
    char key[64];
    CHECK(sscanf(row, "\n| `%63[^`]`", key) == 1);
    char want[80];
    snprintf(want, sizeof want, "\n  %s ", key);
    CHECK(strstr(harness_out, want));
  }
  CHECK(keys == 33 + 14);
}

/* docs/cli.md shows each command's --help (its own part; the model options once) and
 * the command list as the binary prints them (tools/cli_doc.py refreshes the page) */
static void test_cli_doc_is_the_help(void) {
  static char doc[1 << 17];
  harness_slurp("docs/cli.md", doc, sizeof doc);
  static const char *const cmds[] = {"", "params", "simulate", "equilibrium", "validate", "calibrate", "inverse",
                                     "modes", "sweep", "track", "render", "animate", "plot", "serve"};
  for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
    char args[64];
    snprintf(args, sizeof args, "%s --help", cmds[i]);
    CHECK(harness_run(args) == 0);
    char *own = strstr(harness_out, "\nmodel options:\n");
    if (own) own[1] = '\0'; /* the page lists them once */
    if (!strstr(doc, harness_out)) fprintf(stderr, "  docs/cli.md lacks `armsim %s`: run tools/cli_doc.py\n", args);
    CHECK(strstr(doc, harness_out));
  }
}

static void test_simulate_csv_columns_and_rows(void) {
  CHECK(harness_run("simulate --p1 206.841 --p2 103.421 --t-end 0.5 --dt 0.1 --modules 2") == 0);
  CHECK(strncmp(harness_out, "t,s1,s2,theta1,theta2,sdot1,sdot2,thetadot1,thetadot2,s,theta_deg,"
                         "tip_x,tip_z,p1,p2\n", 80) == 0);
  CHECK(lines(harness_out) == 7); /* header + t = 0, 0.1, ..., 0.5 */
  const char *last = strstr(harness_out, "\n0.5,");
  CHECK(last);
  /* p1 > p2 bends toward +x: theta and tip_x positive */
  double v[15];
  CHECK(sscanf(last + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0],
               &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11],
               &v[12], &v[13], &v[14]) == 15);
  CHECK(v[10] > 1 && v[11] > 0 && v[13] == 206.841 && v[14] == 103.421);
  CHECK_NEAR(v[9], v[1] + v[2], 1e-9);
}

/* A schedule steps the pressures at its rows: every output row carries the pressures in
 * force at its time (the step at 0.2 s from the 0.2 s row on, not a row late), and the
 * arm follows them (bent toward +x by p1 > p2, then swung back past straight). */
static void test_simulate_json_and_schedule(void) {
  FILE *f = fopen("/tmp/armsim_test_schedule.csv", "w");
  fputs("t,p1,p2\n0,300,101.325\n0.2,101.325,300\n", f);
  fclose(f);
  CHECK(harness_run("simulate --schedule /tmp/armsim_test_schedule.csv --t-end 0.4 --dt 0.1") == 0);
  CHECK(lines(harness_out) == 6);
  const char *row = strchr(harness_out, '\n') + 1;
  double prev = 0;
  for (int k = 0; k <= 4; k++, row = strchr(row, '\n') + 1) {
    /* t, s1..s3, theta1..3, sdot1..3, thetadot1..3, s, theta_deg, tip_x, tip_z, p1, p2 */
    double v[19];
    int got = 0, used = 0;
    for (const char *c = row; got < 19 && sscanf(c, "%lf%n", &v[got], &used) == 1;) {
      got++;
      c += used;
      if (*c != ',') break;
      c++;
    }
    CHECK(got == 19);
    CHECK_NEAR(v[0], 0.1 * k, 1e-12);
    const int stepped = k >= 2;
    CHECK(v[17] == (stepped ? 101.325 : 300) && v[18] == (stepped ? 300 : 101.325));
    /* theta_deg: 0 at rest, then positive; after the reversal it swings back, 5 deg a
     * row at least (measured 15 and 17), and is negative by the last row */
    if (k == 0) CHECK(v[14] == 0);
    if (k == 1 || k == 2) CHECK(v[14] > 5);
    if (k >= 3) CHECK(v[14] < prev - 5);
    if (k == 4) CHECK(v[14] < -5);
    prev = v[14];
  }
  CHECK(harness_run("simulate --schedule /tmp/armsim_test_schedule.csv --t-end 0.4 --dt 0.1 --format json") == 0);
  CHECK(strstr(harness_out, "\"columns\":[\"t\",\"s1\"") && strstr(harness_out, "\"rows\":[["));
  CHECK(strstr(harness_out, "[0.2,") && strstr(harness_out, ",101.325,300,")); /* then energy, dissipated */
  int joints = 0; /* five rows: four "],[" between them */
  for (const char *c = harness_out; (c = strstr(c, "],[")); c++) joints++;
  CHECK(joints == 4);
  unlink("/tmp/armsim_test_schedule.csv");
}

/* Schedules on output times: a row every 10 ms (a controller's rate) at exactly the
 * output times (as written, "0.35", one rounding from 35 x 0.01), a femtosecond before
 * and after them (inside the integrator's rounding window, where it moves the state by
 * qd dt) and 20 fs before and after (outside it, where CVODE restarts for the 20 fs),
 * with --dt 0.01, 0.1 and 0.007: every run completes (before the fix the first failed
 * at 0.35 s with CV_TOO_CLOSE, exit 3), and each output row carries the pressures of the
 * schedule's rows at or before its time: the new ones for a row before it, the old for
 * one after. */
static void test_schedule_on_output_times(void) {
  static const double shift[5] = {0, -1e-15, 1e-15, -2e-14, 2e-14};
  static const double dts[3] = {0.01, 0.1, 0.007};
  char cmd[256];
  for (int sh = 0; sh < 5; sh++) {
    FILE *f = fopen("/tmp/armsim_test_10ms.csv", "w");
    fputs("t,p1,p2\n", f);
    double ts[60];
    for (int k = 1; k < 60; k++) {
      ts[k] = k * 0.01 + shift[sh];
      if (sh == 0) fprintf(f, "%g,%d,%d\n", k * 0.01, 150 + 3 * k, 300 - 2 * k);
      else fprintf(f, "%.17g,%d,%d\n", ts[k], 150 + 3 * k, 300 - 2 * k);
    }
    fclose(f);
    for (int k = 1; k < 60 && sh == 0; k++) { /* as the file has them */
      char b[32];
      snprintf(b, sizeof b, "%g", k * 0.01);
      ts[k] = strtod(b, NULL);
    }
    for (int j = 0; j < 3; j++) {
      snprintf(cmd, sizeof cmd, "simulate --schedule /tmp/armsim_test_10ms.csv --p1 101.325 --p2 101.325 --t-end 0.5 --dt %g", dts[j]);
      CHECK(harness_run(cmd) == 0);
      int rows = 0;
      for (const char *row = strchr(harness_out, '\n') + 1; *row; row = strchr(row, '\n') + 1, rows++) {
        /* t first, p1 and p2 before energy and dissipated, the last two */
        const double t = strtod(row, NULL);
        const char *end = strchr(row, '\n'), *c = end;
        int commas = 0;
        while (c > row && commas < 4) if (*--c == ',') commas++;
        double p1 = 0, p2 = 0;
        CHECK(sscanf(c, ",%lf,%lf", &p1, &p2) == 2);
        int last = 0; /* the last schedule row at or before t */
        for (int k = 1; k < 60; k++) if (ts[k] <= t) last = k;
        CHECK(p1 == (last ? 150 + 3 * last : 101.325) && p2 == (last ? 300 - 2 * last : 101.325));
      }
      CHECK(rows == (int)floor(0.5 / dts[j] * (1 + 1e-12)) + 1 + (j == 2));
    }
  }
  unlink("/tmp/armsim_test_10ms.csv");
}

/* The bending dampers' default kept on disk (damping.h): a second process reads the
 * same numbers the first searched (the document byte for byte, as with no cache); a
 * file changed by hand (a digit of a value) or cut short is not read but searched
 * again and rewritten, and so is another arm's file under this arm's name; an unusable
 * directory only costs the search. */
static void test_damper_cache(void) {
  static char want[1 << 20], file[1 << 16], now[1 << 16];
  char dir[] = "/tmp/armsim_test_cache.XXXXXX", path[512];
  CHECK(mkdtemp(dir));
  CHECK(harness_run("params --modules 40") == 0); /* ARMSIM_CACHE=off: searched */
  memcpy(want, harness_out, sizeof want);
  setenv("ARMSIM_CACHE", dir, 1);
  CHECK(harness_run("params --modules 40") == 0 && !strcmp(harness_out, want));
  DIR *dd = opendir(dir);
  int files = 0;
  for (struct dirent *e; dd && (e = readdir(dd));)
    if (e->d_name[0] != '.') {
      files++;
      snprintf(path, sizeof path, "%s/%.255s", dir, e->d_name);
    }
  if (dd) closedir(dd);
  CHECK(files == 1);
  harness_slurp(path, file, sizeof file);
  CHECK(harness_run("params --modules 40") == 0 && !strcmp(harness_out, want)); /* read */
  /* a value changed by hand: the second digit of the first value */
  char *v = strchr(file, '\n') + 2;
  *v = *v == '9' ? '1' : *v + 1;
  FILE *f = fopen(path, "w");
  fputs(file, f);
  fclose(f);
  CHECK(harness_run("params --modules 40") == 0 && !strcmp(harness_out, want));
  harness_slurp(path, now, sizeof now);
  *v = *v == '1' ? '9' : *v - 1;
  CHECK(!strcmp(now, file)); /* rewritten as it was */
  /* cut short */
  CHECK(truncate(path, (off_t)(strlen(file) - 10)) == 0);
  CHECK(harness_run("params --modules 40") == 0 && !strcmp(harness_out, want));
  harness_slurp(path, now, sizeof now);
  CHECK(!strcmp(now, file));
  /* a file edited whole, its checksum made anew (FNV-1a over the value lines): its first
   * value is what the arm gets, so the file is read and used, not searched again */
  {
    char *values = strchr(file, '\n') + 1, *sum = strstr(values, "sum "), edited[1 << 16];
    CHECK(sum != NULL);
    const size_t head = (size_t)(values - file);
    int len = snprintf(edited, sizeof edited, "%.*s0.5\n%.*s", (int)head, file, (int)(sum - strchr(values, '\n') - 1),
                       strchr(values, '\n') + 1);
    unsigned long long h = 1469598103934665603ull;
    for (const char *c = edited + head; c < edited + len; c++) h = (h ^ (unsigned char)*c) * 1099511628211ull;
    len += snprintf(edited + len, sizeof edited - (size_t)len, "sum %016llx\n%s", h, strchr(sum, '\n') + 1);
    f = fopen(path, "w");
    fputs(edited, f);
    fclose(f);
    CHECK(harness_run("params --modules 40") == 0 && strstr(harness_out, "\"bending_damping\":\t[0.5, "));
    f = fopen(path, "w"); /* as it was */
    fputs(file, f);
    fclose(f);
  }
  /* another arm's file under this arm's name (keys of one length: k0 301 and 302 N/m) */
  unlink(path);
  static char other[1 << 20];
  setenv("ARMSIM_CACHE", "off", 1);
  CHECK(harness_run("params --modules 40 --set stiffness.k0=302") == 0);
  memcpy(other, harness_out, sizeof other);
  setenv("ARMSIM_CACHE", dir, 1);
  char p301[512] = "", p302[512] = "";
  for (int k = 301; k <= 302; k++) {
    char args[96];
    snprintf(args, sizeof args, "params --modules 40 --set stiffness.k0=%d", k);
    CHECK(harness_run(args) == 0);
    dd = opendir(dir);
    for (struct dirent *e; dd && (e = readdir(dd));) {
      char pp[512];
      snprintf(pp, sizeof pp, "%s/%.255s", dir, e->d_name);
      if (e->d_name[0] != '.' && strcmp(pp, p301)) snprintf(k == 301 ? p301 : p302, 512, "%s", pp);
    }
    if (dd) closedir(dd);
  }
  CHECK(p301[0] && p302[0] && strcmp(p301, p302));
  CHECK(rename(p301, p302) == 0);
  CHECK(harness_run("params --modules 40 --set stiffness.k0=302") == 0 && !strcmp(harness_out, other));
  setenv("ARMSIM_CACHE", "/proc/armsim-no-such-dir", 1);
  CHECK(harness_run("params --modules 40") == 0 && !strcmp(harness_out, want));
  setenv("ARMSIM_CACHE", "off", 1);
  unlink(p302);
  rmdir(dir);
}

static void test_equilibrium_json(void) {
  CHECK(harness_run("equilibrium --p1 310.261 --p2 310.261") == 0);
  const char *keys[] = {"\"q\"", "\"s\"", "\"theta_deg\"", "\"tip\"", "\"residual\"", "\"modules\""};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) CHECK(strstr(harness_out, keys[i]));
  CHECK(strstr(harness_out, "\"theta_deg\":\t0,"));
  CHECK(harness_run("equilibrium --p1 206.841 --p2 103.421 --format csv --out /tmp/armsim_test_eq.csv") == 0);
  harness_slurp("/tmp/armsim_test_eq.csv", harness_out, sizeof harness_out);
  CHECK(strncmp(harness_out, "p1,p2,s,theta_deg,tip_x,tip_z,residual,s1", 41) == 0);
  unlink("/tmp/armsim_test_eq.csv");
}

/* exit 2, one line on stderr that contains `field`, and no output file */
static int usage_error(const char *args, const char *field) {
  char full[2048];
  unlink("/tmp/armsim_test_partial.csv");
  snprintf(full, sizeof full, "%s --out /tmp/armsim_test_partial.csv", args);
  int rc = harness_run(full);
  int ok = rc == 2 && lines(harness_err) == 1 && strstr(harness_err, field) &&
           !exists("/tmp/armsim_test_partial.csv");
  if (!ok) fprintf(stderr, "  '%s': exit %d, stderr: %s", args, rc, harness_err);
  return ok;
}

static void test_bad_input_exits_2_naming_the_field(void) {
  CHECK(usage_error("simulate --p1 500 --p2 200", "--p1"));
  /* the range's ends are in, one ulp beyond is out (448.15 and 101.325 kPa) */
  CHECK(harness_run("simulate --p1 448.15 --p2 101.325 --t-end 0.01") == 0);
  CHECK(usage_error("simulate --p1 448.15000000000003 --p2 200", "--p1"));
  CHECK(usage_error("simulate --p1 200 --p2 101.32499999999999", "--p2"));
  CHECK(usage_error("simulate --p1 200 --p2 nan", "--p2"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --modules 0", "--modules"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --modules 201", "--modules"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --set stiffness.k0=-1", "stiffness.k0"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --set masses=0.1,0.1", "masses"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --set bogus=1", "bogus"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --q0 0.1,0.1", "--q0"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --dt 0", "--dt"));
  CHECK(usage_error("simulate --p1 200 --p2 200 --frobnicate", "--frobnicate"));
  CHECK(usage_error("equilibrium --p1 200", "--p2"));
  CHECK(usage_error("equilibrium --p1 200 --p2 200 --gravity sideways", "--gravity"));
  FILE *f = fopen("/tmp/armsim_test_bad.json", "w");
  fputs("{\n  \"modules\": 3,\n  \"stiffness\": {\"k0\": }\n}\n", f);
  fclose(f);
  CHECK(usage_error("equilibrium --p1 200 --p2 200 --params /tmp/armsim_test_bad.json", "line 3"));
  f = fopen("/tmp/armsim_test_bad.json", "w");
  fputs("{\"modules\": 3, \"stifness\": {\"k0\": 1}}\n", f);
  fclose(f);
  CHECK(usage_error("equilibrium --p1 200 --p2 200 --params /tmp/armsim_test_bad.json", "stifness"));
  unlink("/tmp/armsim_test_bad.json");
  f = fopen("/tmp/armsim_test_bad.csv", "w");
  fputs("t,p1,p2\n0,200,200\n0.5,200\n", f);
  fclose(f);
  CHECK(usage_error("simulate --schedule /tmp/armsim_test_bad.csv", "line 3"));
  unlink("/tmp/armsim_test_bad.csv");
}

/* --q0 and --qd0 name the view's coordinates (the CSV's): the planar arm's s1..sN,
 * theta1..thetaN; a section's s, bx, by per module, a two-actuator section's by held at
 * 0 (refused otherwise, naming it); the first row of the table is what was given */
static void test_initial_state_in_the_views_names(void) {
  CHECK(harness_run("simulate --p1 200 --p2 200 --modules 2 --q0 0.2,0.19,0.1,-0.05 --t-end 0.01 --dt 0.01") == 0);
  CHECK(strstr(harness_out, "\n0,0.2,0.19,0.1,-0.05,"));
  CHECK(harness_run("simulate --arm section --set sections.1.actuators=2 --modules 2 --pressures 200,200 "
                    "--q0 0.2,0.1,0,0.19,-0.05,0 --t-end 0.01 --dt 0.01") == 0);
  CHECK(strstr(harness_out, "\n0,0.2,0.1,0,0.19,-0.05,0,"));
  CHECK(usage_error("simulate --arm section --set sections.1.actuators=2 --modules 2 --pressures 200,200 "
                    "--q0 0.2,0.1,0.3,0.19,-0.05,0 --out /tmp/armsim_never.csv", "--q0"));
  CHECK(strstr(harness_err, "by_1_1 is 0.3, but a two-actuator section bends in its x-z plane"));
  CHECK(access("/tmp/armsim_never.csv", F_OK) != 0);
  CHECK(usage_error("simulate --arm section --modules 2 --pressures 200,200,200 --qd0 0,1,2", "--qd0"));
}

static void test_solver_failure_exits_3_with_reason(void) {
  unlink("/tmp/armsim_test_partial.csv");
  int rc = harness_run("simulate --set force_gain=1000 --p1 448 --p2 101.325 --t-end 1 "
               "--out /tmp/armsim_test_partial.csv");
  CHECK(rc == 3);
  CHECK(strstr(harness_err, "integration failed at t =") && strstr(harness_err, "CV_"));
  CHECK(!exists("/tmp/armsim_test_partial.csv"));
}

static void test_help_lists_options_with_units(void) {
  CHECK(harness_run("--help") == 0 && strstr(harness_out, "simulate") && strstr(harness_out, "equilibrium"));
  CHECK(harness_run("simulate --help") == 0 && strstr(harness_out, "--t-end") && strstr(harness_out, "kPa") &&
        strstr(harness_out, "--set"));
  CHECK(harness_run("nosuchcommand") == 2 && strstr(harness_err, "nosuchcommand"));
}

/* the renderer and the server are plugins: without them, rendering commands say which
 * file is missing in one line, exit 2 and write nothing; the model's commands run on */
static void test_missing_plugin_is_one_clear_line(void) {
  setenv("ARMSIM_PLUGIN_DIR", "/nonexistent", 1);
  unlink("/tmp/armsim_test_plugin.png");
  const int rc = harness_run("render --p1 200 --p2 150 --out /tmp/armsim_test_plugin.png");
  const int serve = harness_run("serve --port 0");
  const int params = harness_run("params");
  unsetenv("ARMSIM_PLUGIN_DIR");
  CHECK(rc == 2 && serve == 2 && params == 0);
  CHECK(!exists("/tmp/armsim_test_plugin.png"));
  CHECK(harness_run("render --p1 200 --p2 150 --out /dev/null --width 16 --height 16") == 0);
  setenv("ARMSIM_PLUGIN_DIR", "/nonexistent", 1);
  harness_run("plot --validation --out /tmp/armsim_test_plugin.png");
  unsetenv("ARMSIM_PLUGIN_DIR");
  CHECK(lines(harness_err) == 1 && strstr(harness_err, "armsim plot: cannot load /nonexistent/armsim-render.so"));
}

static void test_version_names_the_libraries(void) {
  CHECK(harness_run("--version") == 0);
  /* the first line names the version, as help2man and the package read it */
  CHECK(!strncmp(harness_out, "armsim " ARMSIM_VERSION_STRING "\n", strlen("armsim " ARMSIM_VERSION_STRING "\n")));
  /* the SUNDIALS the headers promised is the one linked, and the build says how */
  CHECK(strstr(harness_out, "SUNDIALS 6.4.") && (strstr(harness_out, "built -O2 from source") ||
                                                 strstr(harness_out, "unoptimized")));
  CHECK(strstr(harness_out, "GSL 2.") && strstr(harness_out, "cJSON 1.") &&
        strstr(harness_out, "libpng 1.") && strstr(harness_out, "libmicrohttpd 0."));
}

const TestCase cli_tests[] = {
    {"cli: params prints every key", test_params_prints_every_key},
    {"cli: docs/parameters.md's table is the key table", test_parameters_doc_table_is_the_key_table},
    {"cli: docs/cli.md shows every --help", test_cli_doc_is_the_help},
    {"cli: simulate CSV columns and rows", test_simulate_csv_columns_and_rows},
    {"cli: simulate JSON and schedules", test_simulate_json_and_schedule},
    {"cli: schedule rows on, just before and just after output times", test_schedule_on_output_times},
    {"cli: the bending dampers' default kept on disk", test_damper_cache},
    {"cli: equilibrium JSON and CSV", test_equilibrium_json},
    {"cli: bad input exits 2 naming the field, no file", test_bad_input_exits_2_naming_the_field},
    {"cli: --q0 and --qd0 in the view's coordinates", test_initial_state_in_the_views_names},
    {"cli: solver failure exits 3 with SUNDIALS' reason", test_solver_failure_exits_3_with_reason},
    {"cli: help lists options with units", test_help_lists_options_with_units},
    {"cli: --version names the version and the libraries", test_version_names_the_libraries},
    {"cli: a missing plugin is one clear line", test_missing_plugin_is_one_clear_line},
    {NULL, NULL},
};
