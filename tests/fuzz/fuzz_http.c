/* An HTTP request through api_handle, the function the server calls for every request
 * once libmicrohttpd has parsed it. Input: "METHOD PATH[?QUERY]\n", then header lines
 * "Name: value\n" (Host, Origin, Content-Type, Authorization, Cookie, X-Client for the
 * peer's address) while they look like one, then the body. The guard's server has a
 * token, on loopback, with per-client limits. */
#include <stdio.h>
#include <strings.h>

#include "fuzz.h"
#include "model/params_io.h"
#include "server/api.h"

static void no_wake(void *conn) { (void)conn; }

/* key=value pairs of the query, as the server's query callback gives them */
static const char *query(void *ctx, const char *key) {
  static char value[256];
  const char *q = ctx;
  size_t klen = strlen(key);
  while (q && *q) {
    const char *amp = strchr(q, '&');
    size_t len = amp ? (size_t)(amp - q) : strlen(q);
    if (len > klen && !strncmp(q, key, klen) && q[klen] == '=') {
      size_t vlen = len - klen - 1 < sizeof value - 1 ? len - klen - 1 : sizeof value - 1;
      memcpy(value, q + klen + 1, vlen);
      value[vlen] = '\0';
      return value;
    }
    q = amp ? amp + 1 : NULL;
  }
  return NULL;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static ArmApiServer srv;
  static int ready = 0;
  ArmError err = {0};
  if (!ready) {
    const ArmSessionConfig cfg = {.max_sessions = 8, .idle_timeout_s = 1e9, .rate_hz = 30, .history_s = 1, .wake = no_wake};
    arm_params_preset(&srv.defaults, "consistent", &err);
    arm_params_resolve(&srv.defaults, &err);
    srv.sessions = arm_sessions_create(&cfg);
    srv.params_json = arm_params_to_json(&srv.defaults);
    srv.validation_json = "{}";
    char missing[512];
    arm_api_load_static(&srv, "web", missing, sizeof missing);
    /* loopback with a token and per-client limits: every check of the guard runs */
    srv.guard.loopback = 1;
    srv.guard.port = 8080;
    snprintf(srv.guard.token, sizeof srv.guard.token, "0123456789abcdef0123456789abcdef");
    srv.guard.client_max_sessions = 4;
    srv.guard.client_max_streams = 4;
    ready = 1;
  }
  char *text = fuzz_text(data, size);
  char *nl = strchr(text, '\n');
  char *body = nl ? nl + 1 : text + strlen(text);
  if (nl) *nl = '\0';
  /* header lines: a name of letters and dashes, ": ", a value */
  const char *hv[6] = {NULL};
  static const char *const names[6] = {"Host", "Origin", "Content-Type", "Authorization", "Cookie", "X-Client"};
  for (;;) {
    char *colon = strstr(body, ": "), *end = strchr(body, '\n');
    if (!colon || !end || colon > end || colon == body) break;
    int name_ok = 1;
    for (const char *c = body; c < colon; c++) name_ok &= (*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') || *c == '-';
    if (!name_ok) break;
    *colon = *end = '\0';
    for (int i = 0; i < 6; i++)
      if (!strcasecmp(body, names[i])) hv[i] = colon + 2;
    body = end + 1;
  }
  char *sp = strchr(text, ' ');
  const char *method = text, *path = "/";
  if (sp) {
    *sp = '\0';
    path = sp + 1;
  }
  char *path_copy = strdup(path), *qs = strchr(path_copy, '?');
  if (qs) *qs++ = '\0';
  size_t blen = strlen(body);
  ArmApiRequest req = {method, path_copy, query, qs, body, blen, blen > ARM_API_MAX_BODY,
                       hv[0], hv[1], hv[2], hv[3], hv[4], hv[5]};
  ArmApiResponse res;
  arm_api_handle(&srv, &req, &res);
  if (res.status < 200 || res.status > 599) abort();
  if (res.action == ARM_API_RESPOND && res.status >= 400 && (!res.body || !strstr(res.body, "\"error\"")))
    abort();  /* every error is the documented document */
  if (res.action == ARM_API_INVERSE) { /* what the pool's inverse worker does with it */
    ArmInverseJob job = {.session = res.session, .section = res.section};
    memcpy(job.target, res.target, sizeof job.target);
    job.rc = arm_session_inverse(res.session, job.section, job.target, job.p, job.reached, &job.err);
    ArmApiResponse answer;
    arm_api_inverse_answer(&answer, res.session, &job);
    if (answer.status >= 400 && (!answer.body || !strstr(answer.body, "\"error\""))) abort();
    free(answer.body);
  }
  if (res.action != ARM_API_RESPOND) arm_sessions_put(srv.sessions, res.session);
  else if (!res.body_static) free(res.body);
  free(path_copy);
  free(text);
  return 0;
}
