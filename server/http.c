/* libmicrohttpd glue (the one file that uses it): an internal polling thread pool on
 * epoll; event streams, frames and inverse statics wait suspended
 * (MHD_ALLOW_SUSPEND_RESUME) and are resumed by a simulation worker or a render worker. */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <unistd.h>
#include <time.h>

#include "api.h"
#include "documents.h"
#include "model/params_io.h"
#include "model/report.h"
#include "server.h"

struct ArmServer {
  ArmServerDef cfg;
  struct MHD_Daemon *mhd;
  ArmApiServer api;
  int port;
  char worlds_dir[4096];     /* cfg's, kept: read at every GET /api/worlds */
};

/* per request */
typedef struct ArmConn {
  ArmServer *srv;
  struct MHD_Connection *mhd;
  double t0;
  char client[ARM_CLIENT_SZ];  /* the peer's address */
  int client_stream;           /* counted among its client's streams */
  int set_cookie;              /* the response sets the token's cookie */
  char method[16];
  char path[160];
  int status;
  char body[ARM_API_MAX_BODY + 1];
  size_t body_len;
  int too_large;
  /* frame.png */
  ArmFrameJob *job;
  /* POST .../inverse */
  ArmInverseJob *inverse;
  /* event stream */
  ArmSession *session;
  int streaming;
  ArmWaiter waiter;
  long seq;
  char *out;
  size_t out_len, out_off, out_cap;
  double last_send;
} ArmConn;

static void wake(void *conn) { MHD_resume_connection(conn); }
static void suspend(void *conn) { MHD_suspend_connection(conn); }

static const char *query(void *ctx, const char *key) {
  return MHD_lookup_connection_value(ctx, MHD_GET_ARGUMENT_KIND, key);
}

static enum MHD_Result send_buffer(ArmConn *c, int status, const char *type, const void *data,
                                   size_t len, enum MHD_ResponseMemoryMode mode, int no_store,
                                   const char *allow) {
  struct MHD_Response *r = MHD_create_response_from_buffer(len, (void *)data, mode);
  if (!r) return MHD_NO;
  if (type) MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, type);
  if (no_store) MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
  if (allow) MHD_add_response_header(r, MHD_HTTP_HEADER_ALLOW, allow);
  MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
  if (c->set_cookie) {
    char cookie[ARM_API_TOKEN_MAX + 80];
    arm_api_cookie(&c->srv->api, cookie, sizeof cookie);
    MHD_add_response_header(r, MHD_HTTP_HEADER_SET_COOKIE, cookie);
  }
  c->status = status;
  enum MHD_Result ok = MHD_queue_response(c->mhd, (unsigned)status, r);
  MHD_destroy_response(r);
  return ok;
}

static enum MHD_Result send_error(ArmConn *c, int status, const char *field, const char *msg) {
  char *doc = arm_json_error(status, msg, field);
  if (!doc) return MHD_NO;
  return send_buffer(c, status, "application/json", doc, strlen(doc), MHD_RESPMEM_MUST_FREE, 1, NULL);
}

/* --- event stream --- */

static int out_reserve(ArmConn *c, size_t n) {
  if (n <= c->out_cap) return 0;
  size_t cap = c->out_cap ? c->out_cap : 8192;
  while (cap < n) cap *= 2;
  char *grown = realloc(c->out, cap);
  if (!grown) return -1;
  c->out = grown;
  c->out_cap = cap;
  return 0;
}

static ssize_t events_reader(void *cls, uint64_t pos, char *buf, size_t max) {
  (void)pos;
  ArmConn *c = cls;
  if (c->out_off == c->out_len) {
    size_t len;
    c->out_off = c->out_len = 0;
    /* no new state: wait suspended for the next tick, or after 15 s of quiet (a session
     * in its error state publishes nothing) send a heartbeat */
    const int beat_due = arm_now_s() - c->last_send >= 15;
    int got = arm_session_next_event(c->session, &c->seq, &c->out, &c->out_cap, 6, 2, &len, &c->waiter,
                                     beat_due ? NULL : suspend);
    if (got < 0) return MHD_CONTENT_READER_END_OF_STREAM;
    if (got == 0) {
      if (!beat_due) return 0;  /* suspended: MHD calls again once resumed */
      static const char beat[] = ": heartbeat\n\n";
      if (out_reserve(c, sizeof beat)) return MHD_CONTENT_READER_END_WITH_ERROR;
      memcpy(c->out, beat, sizeof beat - 1);
      c->out_len = sizeof beat - 1;
    } else { /* the document is at 6: "data: " before it, a blank line after */
      memcpy(c->out, "data: ", 6);
      memcpy(c->out + 6 + len, "\n\n", 2);
      c->out_len = len + 8;
    }
  }
  size_t n = c->out_len - c->out_off;
  if (n > max) n = max;
  memcpy(buf, c->out + c->out_off, n);
  c->out_off += n;
  c->last_send = arm_now_s();
  return (ssize_t)n;
}

static enum MHD_Result start_events(ArmConn *c, ArmSession *s) {
  const int per_client = c->srv->api.guard.client_max_streams;
  if (arm_sessions_client_streams(c->srv->api.sessions, c->client, +1, per_client)) {
    arm_sessions_put(c->srv->api.sessions, s);
    char msg[160];
    snprintf(msg, sizeof msg, "the client %s has its maximum of %d event streams (--client-max-streams)",
             c->client, per_client);
    return send_error(c, 429, NULL, msg);
  }
  c->client_stream = 1;
  if (arm_session_stream_attach(s, +1)) {
    arm_sessions_put(c->srv->api.sessions, s);
    char msg[96];
    snprintf(msg, sizeof msg, "the session already has %d event streams", ARM_SESSION_MAX_STREAMS);
    return send_error(c, 503, NULL, msg);
  }
  c->session = s;  /* the reference from api_handle, dropped when the request ends */
  c->streaming = 1;
  c->waiter.conn = c->mhd;
  c->seq = 0;
  c->last_send = arm_now_s();
  struct MHD_Response *r = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 64 * 1024,
                                                             events_reader, c, NULL);
  if (!r) return MHD_NO;
  MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, "text/event-stream");
  MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
  MHD_add_response_header(r, "X-Accel-Buffering", "no");
  c->status = 200;
  enum MHD_Result ok = MHD_queue_response(c->mhd, MHD_HTTP_OK, r);
  MHD_destroy_response(r);
  return ok;
}

/* --- frames --- */

static enum MHD_Result start_frame(ArmConn *c, ArmSession *s, const ArmApiResponse *res) {
  ArmFrameJob *job = calloc(1, sizeof *job);
  if (!job) {
    arm_sessions_put(c->srv->api.sessions, s);
    return send_error(c, 503, NULL, "out of memory");
  }
  arm_session_snapshot(s, &job->m, job->q, job->p, &job->t, &job->world);
  arm_sessions_put(c->srv->api.sessions, s);
  job->width = res->width;
  job->height = res->height;
  job->has_camera = res->has_camera;
  memcpy(job->camera, res->camera, sizeof job->camera);
  job->conn = c->mhd;
  c->job = job;
  /* suspend first: a worker may finish (and resume) before this callback returns */
  MHD_suspend_connection(c->mhd);
  if (arm_render_pool_submit(c->srv->api.renders, job) != 0) {
    job->failed = 503;
    arm_fail(&job->error, "", "the render queue is full; retry shortly");
    atomic_store_explicit(&job->done, 1, memory_order_release);
    MHD_resume_connection(c->mhd);
  }
  return MHD_YES;
}

static enum MHD_Result finish_frame(ArmConn *c) {
  ArmFrameJob *job = c->job;
  if (!atomic_load_explicit(&job->done, memory_order_acquire)) {  /* a spurious resume */
    MHD_suspend_connection(c->mhd);
    return MHD_YES;
  }
  if (job->failed) return send_error(c, job->failed == 503 ? 503 : 500, NULL, job->error.message);
  return send_buffer(c, 200, "image/png", job->png.data, job->png.len, MHD_RESPMEM_MUST_COPY, 1, NULL);
}

/* --- inverse statics ---
 * The solve runs on the simulation pool's inverse workers while the connection waits
 * suspended, as frames do: blocking here would hold one of the two HTTP threads, and
 * every stream and request it serves, for the whole solve (an Octarm VI inverse takes
 * up to seconds). */

/* the job to the pool's inverse workers, the connection suspended until it is done */
static enum MHD_Result submit_job(ArmConn *c, ArmInverseJob *job) {
  c->inverse = job;
  /* suspend first: a worker may finish (and resume) before this callback returns */
  MHD_suspend_connection(c->mhd);
  if (arm_sessions_inverse_submit(c->srv->api.sessions, job) != 0) {
    job->rc = -3;
    atomic_store_explicit(&job->done, 1, memory_order_release);
    MHD_resume_connection(c->mhd);
  }
  return MHD_YES;
}

static enum MHD_Result start_inverse(ArmConn *c, ArmSession *s, const ArmApiResponse *res) {
  ArmInverseJob *job = calloc(1, sizeof *job);
  if (!job) {
    arm_sessions_put(c->srv->api.sessions, s);
    return send_error(c, 503, NULL, "out of memory");
  }
  c->session = s; /* the reference from api_handle, dropped when the request ends */
  job->session = s;
  job->section = res->section;
  memcpy(job->target, res->target, sizeof job->target);
  job->conn = c->mhd;
  return submit_job(c, job);
}

/* POST .../follow: its controller (a feed-forward precomputed over the path: slow) is
 * built on the same workers, the connection waiting suspended */
static enum MHD_Result start_follow(ArmConn *c, ArmSession *s, const ArmApiResponse *res) {
  ArmInverseJob *job = calloc(1, sizeof *job);
  ArmFollowSpec *spec = malloc(sizeof *spec);
  if (!job || !spec) {
    free(job);
    free(spec);
    arm_sessions_put(c->srv->api.sessions, s);
    return send_error(c, 503, NULL, "out of memory");
  }
  *spec = res->follow;
  c->session = s; /* the reference from api_handle, dropped when the request ends */
  job->session = s;
  job->follow = spec;
  job->follow_gen = res->follow_gen;
  job->conn = c->mhd;
  return submit_job(c, job);
}

static enum MHD_Result finish_inverse(ArmConn *c) {
  ArmInverseJob *job = c->inverse;
  if (!atomic_load_explicit(&job->done, memory_order_acquire)) { /* a spurious resume */
    MHD_suspend_connection(c->mhd);
    return MHD_YES;
  }
  ArmApiResponse res;
  if (job->rc == -3) arm_api_error(&res, 503, NULL, "the inverse queue is full; retry shortly");
  else if (job->follow) arm_api_follow_answer(&res, c->session, job);
  else arm_api_inverse_answer(&res, c->session, job);
  return send_buffer(c, res.status, res.content_type, res.body ? res.body : "", res.len,
                     res.body ? MHD_RESPMEM_MUST_FREE : MHD_RESPMEM_PERSISTENT, res.no_store, NULL);
}

/* --- requests --- */

static enum MHD_Result on_request(void *cls, struct MHD_Connection *mc, const char *url,
                                  const char *method, const char *version,
                                  const char *upload, size_t *upload_size, void **con_cls) {
  (void)version;
  ArmServer *srv = cls;
  ArmConn *c = *con_cls;
  if (!c) {
    c = calloc(1, sizeof *c);
    if (!c) return MHD_NO;
    c->srv = srv;
    c->mhd = mc;
    c->t0 = arm_now_s();
    snprintf(c->method, sizeof c->method, "%s", method);
    snprintf(c->path, sizeof c->path, "%s", url);
    const union MHD_ConnectionInfo *ci = MHD_get_connection_info(mc, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    if (ci && ci->client_addr && ci->client_addr->sa_family == AF_INET)
      inet_ntop(AF_INET, &((const struct sockaddr_in *)ci->client_addr)->sin_addr, c->client, sizeof c->client);
    *con_cls = c;
    const char *cl = MHD_lookup_connection_value(mc, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
    if (cl && strtoull(cl, NULL, 10) > ARM_API_MAX_BODY) {
      /* refuse before reading it; MHD closes the connection after this answer */
      char msg[64];
      snprintf(msg, sizeof msg, "body: larger than %d bytes", ARM_API_MAX_BODY);
      return send_error(c, 413, "body", msg);
    }
    return MHD_YES;
  }
  if (*upload_size) {
    if (c->body_len + *upload_size > ARM_API_MAX_BODY) c->too_large = 1;
    else {
      memcpy(c->body + c->body_len, upload, *upload_size);
      c->body_len += *upload_size;
    }
    *upload_size = 0;
    return MHD_YES;
  }
  if (c->job) return finish_frame(c);
  if (c->inverse) return finish_inverse(c);
  c->body[c->body_len] = '\0';
  ArmApiRequest req = {method, url, query, mc, c->body, c->body_len, c->too_large,
                       MHD_lookup_connection_value(mc, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST),
                       MHD_lookup_connection_value(mc, MHD_HEADER_KIND, "Origin"),
                       MHD_lookup_connection_value(mc, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_TYPE),
                       MHD_lookup_connection_value(mc, MHD_HEADER_KIND, MHD_HTTP_HEADER_AUTHORIZATION),
                       MHD_lookup_connection_value(mc, MHD_HEADER_KIND, MHD_HTTP_HEADER_COOKIE),
                       c->client[0] ? c->client : NULL};
  ArmApiResponse res;
  arm_api_handle(&srv->api, &req, &res);
  c->set_cookie = res.set_cookie;
  switch (res.action) {
  case ARM_API_EVENTS:
    return start_events(c, res.session);
  case ARM_API_FRAME:
    return start_frame(c, res.session, &res);
  case ARM_API_INVERSE:
    return start_inverse(c, res.session, &res);
  case ARM_API_FOLLOW:
    return start_follow(c, res.session, &res);
  case ARM_API_RESPOND:
    break;
  }
  return send_buffer(c, res.status, res.content_type, res.body ? res.body : "", res.len,
                     res.body_static || !res.body ? MHD_RESPMEM_PERSISTENT : MHD_RESPMEM_MUST_FREE,
                     res.no_store, res.allow);
}

static void on_completed(void *cls, struct MHD_Connection *mc, void **con_cls,
                         enum MHD_RequestTerminationCode why) {
  (void)mc;
  (void)why;
  ArmServer *srv = cls;
  ArmConn *c = *con_cls;
  if (!c) return;
  if (!srv->cfg.quiet)
    fprintf(stderr, "%s %s %d %.1f ms\n", c->method, c->path, c->status ? c->status : 499,
            1e3 * (arm_now_s() - c->t0));
  if (c->client_stream) arm_sessions_client_streams(srv->api.sessions, c->client, -1, 0);
  if (c->session) {
    arm_session_unwait(c->session, &c->waiter);
    if (c->streaming) arm_session_stream_attach(c->session, -1);
    arm_sessions_put(srv->api.sessions, c->session);
  }
  if (c->job) {
    arm_png_buffer_free(&c->job->png);
    free(c->job);
  }
  if (c->inverse) free(c->inverse->follow);
  free(c->inverse); /* done: a connection ends only once resumed, and a job resumes it last */
  free(c->out);
  free(c);
  *con_cls = NULL;
}

static void mhd_log(void *cls, const char *fmt, va_list ap) {
  const ArmServer *srv = cls;
  if (srv->cfg.quiet) return;
  fputs("libmicrohttpd: ", stderr);
  vfprintf(stderr, fmt, ap);
}

/* --- start and stop --- */

int arm_server_default_def(ArmServerDef *def) {
  memset(def, 0, sizeof *def);
  def->host = "127.0.0.1";
  def->port = 8080;
  def->max_sessions = 64;
  def->max_connections = 1000;
  def->idle_timeout_s = 600;
  def->connection_timeout_s = 30;
  def->rate_hz = 30;
  def->render_threads = 2;
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  def->sim_threads = cores < 1 ? 1 : cores > ARM_SIM_THREADS_MAX ? ARM_SIM_THREADS_MAX : (int)cores;
  def->web_dir = "web";
  def->worlds_dir = "data/worlds";
  def->client_max_sessions = 8;
  def->client_max_streams = 32;
  ArmError err;
  return arm_params_preset(&def->defaults, "consistent", &err) || arm_params_resolve(&def->defaults, &err);
}

ArmServer *arm_server_start(const ArmServerDef *cfg, ArmError *err) {
  if (cfg->sim_threads < 1 || cfg->sim_threads > ARM_SIM_THREADS_MAX) { /* the CLI's range, for other callers */
    arm_fail(err, "--sim-threads", "--sim-threads: %d is outside [1, %d] threads", cfg->sim_threads,
             ARM_SIM_THREADS_MAX);
    return NULL;
  }
  ArmServer *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->cfg = *cfg;
  ArmApiServer *a = &s->api;
  a->defaults = cfg->defaults;
  if (cfg->worlds_dir) {
    snprintf(s->worlds_dir, sizeof s->worlds_dir, "%s", cfg->worlds_dir);
    a->worlds_dir = s->worlds_dir;
  }
  a->started = arm_now_s();
  /* the guard: the Host check on loopback; a token off it, unless --no-token */
  ArmApiGuard *g = &a->guard;
  g->loopback = !strncmp(cfg->host, "127.", 4);
  for (int i = 0; i < cfg->nallow && i < ARM_API_MAX_HOSTS; i++) g->allow_hosts[g->nallow++] = cfg->allow_hosts[i];
  g->client_max_sessions = cfg->client_max_sessions;
  g->client_max_streams = cfg->client_max_streams;
  if (cfg->token && *cfg->token) {
    if (strlen(cfg->token) >= sizeof g->token) {
      arm_fail(err, "--token", "--token: longer than %d characters", (int)sizeof g->token - 1);
      free(s);
      return NULL;
    }
    snprintf(g->token, sizeof g->token, "%s", cfg->token);
  } else if (!g->loopback && !cfg->no_token) {
    unsigned char b[16]; /* 128 bits from the OS */
    if (getrandom(b, sizeof b, 0) != (ssize_t)sizeof b) {
      arm_fail(err, "--token", "--token: the OS gave no random bytes for one");
      free(s);
      return NULL;
    }
    for (int i = 0; i < 16; i++) snprintf(g->token + 2 * i, 3, "%02x", b[i]);
  }
  a->params_json = arm_params_to_json(&cfg->defaults);
  /* the validate document, once: the paper's tables under the server's parameters */
  ArmDataset ds;
  ArmError *verr = &a->validation_error;
  const int np = arm_params_pressure_count(&cfg->defaults);
  if (np != 2) /* as `armsim validate`: the tables give two pressures a row */
    arm_fail(verr, "arm", "arm: validation compares steady states with measurements of two pressures "
             "(p1_kpa, p2_kpa); this server's arm has %d", np);
  else if (arm_dataset_paper(&ds, verr) == 0) {
    double *sm = malloc(sizeof(double) * 2 * (size_t)ds.n);
    if (sm && arm_predict(&cfg->defaults, &ds, NULL, NULL, sm, sm + ds.n, verr) == 0)
      a->validation_json = arm_json_validation(&cfg->defaults, &ds, sm, sm + ds.n);
    free(sm);
    arm_dataset_free(&ds);
  }
  char missing[1024];
  if (arm_api_load_static(a, cfg->web_dir, missing, sizeof missing))
    fprintf(stderr, "armsim serve: warning: missing %s (`make deps` in the source tree refreshes web/node_modules); the API still works\n", missing);
  const ArmSessionConfig sc = {.max_sessions = cfg->max_sessions,
                               .sim_threads = cfg->sim_threads,
                               .idle_timeout_s = cfg->idle_timeout_s,
                               .rate_hz = cfg->rate_hz,
                               .history_s = 30.0,
                               .wake = wake};
  arm_json_init();
  a->sessions = arm_sessions_create(&sc);
  a->renders = arm_render_pool_create(cfg->render_threads, 64, wake, err);
  if (!a->sessions || !a->renders || arm_sessions_start(a->sessions)) {
    if (a->renders) arm_fail(err, "", "cannot start the simulation threads");
    arm_server_stop(s);
    return NULL;
  }
  struct sockaddr_in addr;
  memset(&addr, 0, sizeof addr);
  addr.sin_family = AF_INET;
  addr.sin_port = htons((uint16_t)cfg->port);
  if (inet_pton(AF_INET, cfg->host, &addr.sin_addr) != 1) {
    arm_fail(err, "", "--host: '%s' is not a numeric IPv4 address", cfg->host);
    arm_server_stop(s);
    return NULL;
  }
  s->mhd = MHD_start_daemon(
      MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_EPOLL | MHD_ALLOW_SUSPEND_RESUME | MHD_USE_ERROR_LOG,
      0, NULL, NULL, on_request, s,
      MHD_OPTION_EXTERNAL_LOGGER, mhd_log, s,  /* first, so that every message comes here */
      MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&addr,
      MHD_OPTION_THREAD_POOL_SIZE, (unsigned int)2,
      MHD_OPTION_CONNECTION_LIMIT, (unsigned int)cfg->max_connections,
      MHD_OPTION_CONNECTION_TIMEOUT, (unsigned int)cfg->connection_timeout_s,
      MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)(64 * 1024),
      MHD_OPTION_LISTEN_BACKLOG_SIZE, (unsigned int)1024,
      MHD_OPTION_NOTIFY_COMPLETED, on_completed, s,
      MHD_OPTION_END);
  if (!s->mhd) {
    arm_fail(err, "", "cannot listen on %s:%d (in use, or not an address of this machine)",
               cfg->host, cfg->port);
    arm_server_stop(s);
    return NULL;
  }
  const union MHD_DaemonInfo *info = MHD_get_daemon_info(s->mhd, MHD_DAEMON_INFO_BIND_PORT);
  s->port = info ? info->port : cfg->port;
  a->guard.port = s->port;
  return s;
}

int arm_server_port(const ArmServer *s) { return s->port; }

const char *arm_server_token(const ArmServer *s) { return s->api.guard.token; }

void arm_server_stop(ArmServer *s) {
  if (!s) return;
  ArmApiServer *a = &s->api;
  /* streams end first (each resumed to read its end), then frames drain, then the
   * daemon closes what is left */
  if (a->sessions) arm_sessions_stop(a->sessions);
  arm_render_pool_free(a->renders);
  a->renders = NULL;
  if (s->mhd) MHD_stop_daemon(s->mhd);
  arm_sessions_free(a->sessions);
  arm_api_free_static(a);
  free(a->params_json);
  free(a->validation_json);
  free(s);
}

const char *arm_mhd_version(void) { return MHD_get_version(); }
