/* Replays fuzz inputs through a target without libFuzzer: every file in the directories
 * given. `make test` runs it over tests/fuzz/TARGET/ (seeds and found inputs). */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"

int main(int argc, char **argv) {
  int files = 0;
  for (int a = 1; a < argc; a++) {
    DIR *d = opendir(argv[a]);
    if (!d) {
      fprintf(stderr, "replay: cannot open %s\n", argv[a]);
      return 2;
    }
    struct dirent *e;
    while ((e = readdir(d))) {
      if (e->d_name[0] == '.') continue;
      char path[4096];
      snprintf(path, sizeof path, "%s/%s", argv[a], e->d_name);
      FILE *f = fopen(path, "rb");
      if (!f) continue;
      fseek(f, 0, SEEK_END);
      long n = ftell(f);
      fseek(f, 0, SEEK_SET);
      uint8_t *buf = malloc(n > 0 ? (size_t)n : 1);
      size_t got = n > 0 ? fread(buf, 1, (size_t)n, f) : 0;
      fclose(f);
      LLVMFuzzerTestOneInput(buf, got);
      free(buf);
      files++;
    }
    closedir(d);
  }
  printf("%s: %d inputs replayed\n", argv[0], files);
  return 0;
}
