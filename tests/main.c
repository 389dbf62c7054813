/* Test runner: runs every test, or those whose name contains one of the filters given,
 * and prints "c: N passed, N failed" last. A filter that matches no test is a failure
 * (a mistyped name must not pass with zero tests). `--list` prints the names;
 * `--write-golden` rewrites the golden images and runs no test. */
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "harness.h"

int harness_failed_checks = 0;
void (*harness_on_fail)(void) = NULL;
const char *harness_armsim = "build/armsim";
char harness_out[1 << 20], harness_err[8192];

void harness_slurp(const char *path, char *buf, size_t cap) {
  FILE *f = fopen(path, "rb");
  size_t n = f ? fread(buf, 1, cap - 1, f) : 0;
  buf[n] = '\0';
  if (f) fclose(f);
}

int harness_run(const char *args) {
  char cmd[4096], out[64], err[64];
  snprintf(out, sizeof out, "/tmp/armsim_test_out.%d", (int)getpid());
  snprintf(err, sizeof err, "/tmp/armsim_test_err.%d", (int)getpid());
  snprintf(cmd, sizeof cmd, "%s %s >%s 2>%s </dev/null", harness_armsim, args, out, err);
  int status = system(cmd);
  harness_slurp(out, harness_out, sizeof harness_out);
  harness_slurp(err, harness_err, sizeof harness_err);
  unlink(out);
  unlink(err);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static double wall_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

#define MAX_FILTERS 64

int main(int argc, char **argv) {
  const char *filters[MAX_FILTERS];
  int nfilters = 0, list = 0;
  /* the bending dampers' default is searched, not read from a cache a change (or a
   * mutation) would not see; the cache's own test sets its directory */
  setenv("ARMSIM_CACHE", "off", 1);
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--armsim") && i + 1 < argc) harness_armsim = argv[++i];
    else if (!strcmp(argv[i], "--list")) list = 1;
    else if (!strcmp(argv[i], "--write-golden")) return harness_write_goldens(); /* no test */
    else if (argv[i][0] == '-') {
      fprintf(stderr, "test_armsim: unknown option %s (--armsim PATH, --list, FILTER...)\n", argv[i]);
      return 2;
    } else if (nfilters < MAX_FILTERS) filters[nfilters++] = argv[i];
  }
  const TestCase *suites[] = {params_tests, model_tests, chain_tests, spatial_tests, world_tests, objects_tests, api_tests, batch_tests, uncertainty_tests, control_tests, cli_tests, analysis_tests, render_tests,
                                server_tests};
  int passed = 0, failed = 0, matched[MAX_FILTERS] = {0};
  for (size_t s = 0; s < sizeof suites / sizeof suites[0]; s++)
    for (const TestCase *t = suites[s]; t->name; t++) {
      int hit = nfilters == 0;
      for (int f = 0; f < nfilters; f++)
        if (strstr(t->name, filters[f])) hit = matched[f] = 1;
      if (!hit) continue;
      if (list) {
        printf("%s\n", t->name);
        continue;
      }
      int before = harness_failed_checks;
      double t0 = wall_ms();
      t->fn();
      int ok = harness_failed_checks == before;
      printf("%s %-62s %8.1f ms\n", ok ? "PASS" : "FAIL", t->name, wall_ms() - t0);
      fflush(stdout);
      if (ok) passed++;
      else failed++;
    }
  harness_cleanup();
  for (int f = 0; f < nfilters; f++)
    if (!matched[f]) {
      fprintf(stderr, "test_armsim: no test name contains '%s'\n", filters[f]);
      failed++;
    }
  if (list) return failed ? 1 : 0;
  printf("c: %d passed, %d failed\n", passed, failed);
  return failed ? 1 : 0;
}
