/* What the server's tests, benchmarks and load test share: a growing buffer for libcurl
 * and `armsim serve` started on an ephemeral port. */
#ifndef ARM_SERVE_UTIL_H
#define ARM_SERVE_UTIL_H

#include <stddef.h>
#include <sys/types.h>

typedef struct Buf {
  char *data;    /* NUL-terminated */
  size_t len, cap;
} Buf;

/* a libcurl write (or header) callback appending to the Buf in ud */
size_t buf_collect(char *p, size_t sz, size_t n, void *ud);

/* Take the first complete Server-Sent Event ("...\n\n") off the front of b, into ev
 * (cap bytes, NUL-terminated, cut if longer). Returns 1, or 0 when none is complete. */
int sse_take(Buf *b, char *ev, size_t cap);

/* `ARMSIM serve --port 0 --quiet EXTRA...` (extra NULL-terminated); base receives
 * "http://127.0.0.1:PORT" (no slash, loopback also for a server on 0.0.0.0), "" if it did
 * not start; serve_token the token its first line printed ("" for none). Returns the pid. */
extern char serve_token[128];
pid_t serve_spawn(const char *armsim, const char *const *extra, char *base, size_t base_sz);

/* resident memory of a process, kB; -1 if unknown */
long proc_rss_kb(pid_t pid);

#endif
