/* Shared helpers of the server's tests (see serve_util.h). */
#include "serve_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

char serve_token[128];

size_t buf_collect(char *p, size_t sz, size_t n, void *ud) {
  Buf *b = ud;
  size_t add = sz * n;
  if (b->len + add + 1 > b->cap) {
    size_t cap = (b->len + add + 1) * 2;
    char *grown = realloc(b->data, cap);
    if (!grown) return 0;  /* libcurl then fails the transfer */
    b->data = grown;
    b->cap = cap;
  }
  memcpy(b->data + b->len, p, add);
  b->len += add;
  b->data[b->len] = '\0';
  return add;
}

int sse_take(Buf *b, char *ev, size_t cap) {
  char *at = b->data ? strstr(b->data, "\n\n") : NULL;
  if (!at) return 0;
  size_t len = (size_t)(at - b->data), used = len + 2;
  snprintf(ev, cap, "%.*s", (int)len, b->data);
  memmove(b->data, b->data + used, b->len - used + 1);
  b->len -= used;
  return 1;
}

pid_t serve_spawn(const char *armsim, const char *const *extra, char *base, size_t base_sz) {
  int fds[2];
  base[0] = '\0';
  if (pipe(fds)) return -1;
  const pid_t parent = getpid();
  pid_t pid = fork();
  if (pid == 0) {
    /* a test that fails before it stops its server (or crashes) leaves none behind: an
     * orphan would hold the runner's stdout open, and a pipe reading it would hang */
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    const char *argv[32] = {armsim, "serve", "--port", "0", "--quiet"};
    int argc = 5;
    for (int i = 0; extra && extra[i] && argc < 31; i++) argv[argc++] = extra[i];
    argv[argc] = NULL;
    dup2(fds[1], 1);
    close(fds[0]);
    execv(armsim, (char *const *)argv);
    _exit(127);
  }
  close(fds[1]);
  FILE *f = fdopen(fds[0], "r");
  char line[256] = "", url[256] = "";
  serve_token[0] = '\0';
  if (f && fgets(line, sizeof line, f) && sscanf(line, "listening on %255s", url) == 1) {
    char *tok = strstr(url, "/?token=");
    if (tok) {
      snprintf(serve_token, sizeof serve_token, "%s", tok + 8);
      *tok = '\0';
    }
    size_t n = strlen(url);
    if (n && url[n - 1] == '/') url[n - 1] = '\0';
    /* a server on every address is reached here through loopback */
    if (!strncmp(url, "http://0.0.0.0:", 15)) snprintf(base, base_sz, "http://127.0.0.1:%s", url + 15);
    else snprintf(base, base_sz, "%s", url);
  } else {
    fprintf(stderr, "  armsim serve said: '%s'\n", line);
  }
  if (f) fclose(f);
  return pid;
}

long proc_rss_kb(pid_t pid) {
  char path[64], line[256];
  snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
  FILE *f = fopen(path, "r");
  long kb = -1;
  while (f && fgets(line, sizeof line, f))
    if (sscanf(line, "VmRSS: %ld kB", &kb) == 1) break;
  if (f) fclose(f);
  return kb;
}
