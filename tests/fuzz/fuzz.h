/* libFuzzer targets, one per untrusted input. Each file defines LLVMFuzzerTestOneInput;
 * `make fuzz` links them with libFuzzer (clang) and keeps what it finds in
 * build/fuzz/corpus/TARGET; `make test` replays the committed tests/fuzz/TARGET/ and,
 * when present, that local corpus, through replay.c with the normal build. */
#ifndef ARM_FUZZ_H
#define ARM_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* the input as a NUL-terminated string (inputs with a NUL are cut there, as a C string
 * reader would see them) */
static inline char *fuzz_text(const uint8_t *data, size_t size) {
  char *s = malloc(size + 1);
  if (!s) abort();
  memcpy(s, data, size);
  s[size] = '\0';
  return s;
}

#endif
