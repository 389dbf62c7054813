/* Test runner: runs every test (or those whose name contains argv's filter) and prints
 * "N passed, N failed" last. */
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

int main(int argc, char **argv) {
  const char *filter = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--armsim") && i + 1 < argc) harness_armsim = argv[++i];
    else filter = argv[i];
  }
  const TestCase *suites[] = {params_tests, model_tests, cli_tests, analysis_tests, render_tests,
                                server_tests};
  int passed = 0, failed = 0;
  for (size_t s = 0; s < sizeof suites / sizeof suites[0]; s++)
    for (const TestCase *t = suites[s]; t->name; t++) {
      if (filter && !strstr(t->name, filter)) continue;
      int before = harness_failed_checks;
      clock_t c0 = clock();
      t->fn();
      double ms = 1e3 * (double)(clock() - c0) / CLOCKS_PER_SEC;
      int ok = harness_failed_checks == before;
      printf("%s %-60s %8.1f ms\n", ok ? "PASS" : "FAIL", t->name, ms);
      fflush(stdout);
      if (ok) passed++;
      else failed++;
    }
  printf("%d passed, %d failed\n", passed, failed);
  return failed ? 1 : 0;
}
