/* build/farm-mpi-test: the MPI farm (mpi/farm_mpi.c) on its own, for tests/mpi.sh: items
 * of uneven cost (so that the balance and the reordering are exercised), and faults on
 * demand. Its output does not depend on the number of ranks or on the farm.
 *
 * Usage: farm-mpi-test [--items N] [--stdin] [--runs R] [--fail I] [--fail-rank0 I] [--die I] [--leave R]
 *   --items N  items 0 .. N-1 (default 200); --stdin: one item a line from stdin instead
 *   --runs R   the farm run R times in a row (default 1), each's results printed
 *   --fail I   item I's work fails (the farm's fatal error)
 *   --fail-rank0 I  the first item >= I that rank 0's own workers take fails
 *   --die I    a rank > 0 kills itself (SIGKILL) on the first item >= I it works
 *   --leave R  rank R ends before the farm, exit 2, "rank R: no data here" on stderr */
#include "cli/farm.h"

#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct Ctx {
  long items, fail, die, fail0;
  int from_stdin;
} Ctx;

static int next(void *vctx, long i, ArmBuf *in) {
  const Ctx *c = vctx;
  if (c->from_stdin) {
    char line[256];
    if (!fgets(line, sizeof line, stdin)) return 0;
    line[strcspn(line, "\n")] = 0;
    return arm_buf_append(in, line, strlen(line)) ? -1 : 1;
  }
  if (i >= c->items) return 0;
  return arm_buf_printf(in, "%ld", i) ? -1 : 1;
}

static int work(void *vctx, void *w, long i, const char *in, size_t in_len, ArmBuf *out) {
  const Ctx *c = vctx;
  (void)w, (void)in_len;
  if (i == c->fail || (c->fail0 >= 0 && i >= c->fail0 && arm_farm_rank() == 0)) {
    arm_buf_printf(out, "item %ld failed on purpose", i);
    return 1;
  }
  if (c->die >= 0 && i >= c->die && arm_farm_rank() > 0) raise(SIGKILL);
  /* uneven: some items cost 30x others */
  uint64_t h = 1469598103934665603ull;
  for (const char *p = in; *p; p++) h = (h ^ (unsigned char)*p) * 1099511628211ull;
  const long reps = 2000L * (1 + (long)(h % 30));
  for (long k = 0; k < reps; k++) h = (h ^ (uint64_t)k) * 1099511628211ull;
  return arm_buf_printf(out, "%ld %s %016llx\n", i, in, (unsigned long long)h);
}

static int emit(void *vctx, long i, const char *out, size_t len) {
  (void)vctx, (void)i;
  return fwrite(out, 1, len, stdout) == len ? 0 : -1;
}

int main(int argc, char **argv) {
  if (arm_farm_init(&argc, &argv)) return 2;
  Ctx c = {.items = 200, .fail = -1, .die = -1, .fail0 = -1};
  int runs = 1, leave = -1;
  for (int a = 1; a < argc; a++) {
    if (!strcmp(argv[a], "--stdin")) c.from_stdin = 1;
    else if (a + 1 < argc && !strcmp(argv[a], "--items")) c.items = atol(argv[++a]);
    else if (a + 1 < argc && !strcmp(argv[a], "--runs")) runs = atoi(argv[++a]);
    else if (a + 1 < argc && !strcmp(argv[a], "--fail")) c.fail = atol(argv[++a]);
    else if (a + 1 < argc && !strcmp(argv[a], "--die")) c.die = atol(argv[++a]);
    else if (a + 1 < argc && !strcmp(argv[a], "--fail-rank0")) c.fail0 = atol(argv[++a]);
    else if (a + 1 < argc && !strcmp(argv[a], "--leave")) leave = atoi(argv[++a]);
    else {
      fprintf(stderr, "farm-mpi-test: unknown argument '%s'\n", argv[a]);
      arm_farm_finalize();
      return 2;
    }
  }
  int rc = 0;
  if (arm_farm_rank() == leave) {
    fprintf(stderr, "rank %d: no data here\n", leave);
    rc = 2;
  }
  ArmFarmJob job = {.ctx = &c, .next = next, .work = work, .emit = emit, .threads = 2};
  for (int r = 0; r < runs && !rc; r++) {
    char why[512];
    if (arm_farm_run(&job, why, sizeof why)) {
      fprintf(stderr, "farm-mpi-test: %s\n", why);
      rc = 2;
    }
    fflush(stdout);
  }
  arm_farm_finalize();
  return rc;
}
