/* Replays fuzz inputs through a target without libFuzzer: every file in the directories
 * given, each in a child process of its own, so that an input that aborts or crashes is
 * counted and named, and the others still run. `make test` runs it over the committed
 * corpus tests/fuzz/TARGET/ (seeds, and inputs that runs found and were committed) and,
 * where a local `make fuzz` left one, build/fuzz/corpus/TARGET/. A directory that does
 * not exist is an error; pass `-` before one that may be missing. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fuzz.h"

static int replay_one(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  uint8_t *buf = malloc(n > 0 ? (size_t)n : 1);
  size_t got = buf && n > 0 ? fread(buf, 1, (size_t)n, f) : 0;
  fclose(f);
  fflush(stdout);
  pid_t pid = fork();
  if (pid == 0) {
    LLVMFuzzerTestOneInput(buf, got);
    _exit(0);
  }
  free(buf);
  int st = 0;
  if (pid < 0 || waitpid(pid, &st, 0) != pid) return -1;
  return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

int main(int argc, char **argv) {
  const char *name = strstr(argv[0], "fuzz_replay_") ? strstr(argv[0], "fuzz_replay_") + 12 : argv[0];
  int passed = 0, failed = 0, optional = 0;
  for (int a = 1; a < argc; a++) {
    if (!strcmp(argv[a], "-")) {
      optional = 1;
      continue;
    }
    DIR *d = opendir(argv[a]);
    if (!d) {
      if (!optional) {
        fprintf(stderr, "replay %s: cannot open %s\n", name, argv[a]);
        failed++;
      }
      optional = 0;
      continue;
    }
    optional = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
      if (e->d_name[0] == '.') continue;
      char path[4096];
      snprintf(path, sizeof path, "%s/%s", argv[a], e->d_name);
      if (replay_one(path) == 0) {
        passed++;
      } else {
        fprintf(stderr, "replay %s: FAIL %s\n", name, path);
        failed++;
      }
    }
    closedir(d);
  }
  if (passed + failed == 0) {
    fprintf(stderr, "replay %s: no inputs\n", name);
    failed++;
  }
  printf("fuzz %s: %d passed, %d failed\n", name, passed, failed);
  return failed ? 1 : 0;
}
