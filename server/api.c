/* Routes of the HTTP API. */
#include "api.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include "documents.h"
#include "model/params_io.h"
#include "worlds.h"

void arm_api_error(ArmApiResponse *res, int status, const char *field, const char *fmt, ...) {
  char msg[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  res->action = ARM_API_RESPOND;
  res->status = status;
  res->content_type = "application/json";
  res->body = arm_json_error(status, msg, field);
  res->len = res->body ? strlen(res->body) : 0;
  res->body_static = 0;
  res->no_store = 1;
}

static void json_body(ArmApiResponse *res, int status, char *doc) {
  res->action = ARM_API_RESPOND;
  res->status = status;
  res->content_type = "application/json";
  res->body = doc;
  res->len = doc ? strlen(doc) : 0;
  res->no_store = 1;
  if (!doc) arm_api_error(res, 500, NULL, "out of memory");
}

static void static_json(ArmApiResponse *res, const char *doc) {
  res->action = ARM_API_RESPOND;
  res->status = 200;
  res->content_type = "application/json";
  res->body = (char *)doc;
  res->len = strlen(doc);
  res->body_static = 1;
}

/* --- static files: only these, from the web directory --- */

static ArmStaticFile files[] = {
    {"/", "index.html", "text/html; charset=utf-8", NULL, 0},
    {"/index.html", "index.html", "text/html; charset=utf-8", NULL, 0},
    {"/app.js", "app.js", "text/javascript; charset=utf-8", NULL, 0},
    {"/style.css", "style.css", "text/css; charset=utf-8", NULL, 0},
    {"/view3d.js", "view3d.js", "text/javascript; charset=utf-8", NULL, 0},
    {"/vendor/three.module.min.js", "node_modules/three/build/three.module.min.js", "text/javascript; charset=utf-8", NULL, 0},
    {"/vendor/uPlot.iife.min.js", "node_modules/uplot/dist/uPlot.iife.min.js", "text/javascript; charset=utf-8", NULL, 0},
    {"/vendor/uPlot.min.css", "node_modules/uplot/dist/uPlot.min.css", "text/css; charset=utf-8", NULL, 0},
};

int arm_api_load_static(ArmApiServer *srv, const char *dir, char *missing, int missing_sz) {
  srv->files = files;
  srv->nfiles = (int)(sizeof files / sizeof files[0]);
  int bad = 0;
  missing[0] = '\0';
  for (int i = 0; i < srv->nfiles; i++) {
    /* "/" and "/index.html" share a file */
    int dup = 0;
    for (int j = 0; j < i; j++) dup |= !strcmp(files[j].file, files[i].file);
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, files[i].file);
    size_t len = 0;
    uint8_t *data = arm_read_file(path, ARM_API_STATIC_MAX, &len);
    if (!data) {
      if (dup) continue;
      size_t used = strlen(missing);
      snprintf(missing + used, (size_t)missing_sz - used, "%s%s", bad ? ", " : "", path);
      bad++;
      continue;
    }
    files[i].data = (char *)data;
    files[i].len = len;
  }
  return bad;
}

void arm_api_free_static(ArmApiServer *srv) {
  for (int i = 0; i < srv->nfiles; i++) {
    free(srv->files[i].data);
    srv->files[i].data = NULL;
  }
}

/* --- helpers --- */

static int is_id(const char *s, size_t n) {
  if (n != 16) return 0;
  for (size_t i = 0; i < n; i++)
    if (!((s[i] >= '0' && s[i] <= '9') || (s[i] >= 'a' && s[i] <= 'f'))) return 0;
  return 1;
}

static int method_is(const ArmApiRequest *r, const char *m) { return !strcmp(r->method, m); }

static void method_not_allowed(ArmApiResponse *res, const char *allow, const ArmApiRequest *req) {
  arm_api_error(res, 405, NULL, "%s is not allowed on %s (allowed: %s)", req->method, req->path, allow);
  res->allow = allow;
}

/* width or height of frame.png: absent (the default) or a whole number in range */
static int frame_dim(const ArmApiRequest *req, const char *key, int def, int *out, ArmApiResponse *res) {
  const char *v = req->query ? req->query(req->query_ctx, key) : NULL;
  if (!v) {
    *out = def;
    return 0;
  }
  double d;
  if (arm_parse_double(v, &d) || d != floor(d)) {
    arm_api_error(res, 400, key, "%s: '%.40s' is not a whole number of pixels", key, v);
    return -1;
  }
  if (d < 16 || d > ARM_API_FRAME_MAX) {
    arm_api_error(res, 422, key, "%s: %g px is outside [16, %d]", key, d, ARM_API_FRAME_MAX);
    return -1;
  }
  *out = (int)d;
  return 0;
}

/* ?camera=az,el[,dist[,tx,ty,tz]]: azimuth in [-360, 360] deg, elevation in [-89, 89]
 * deg, distance in [0.05, 100] m (as `render --camera`), the target in [-100, 100] m;
 * with the direction alone the server frames the arm as it is */
static int frame_camera(const ArmApiRequest *req, ArmApiResponse *res) {
  const char *v = req->query ? req->query(req->query_ctx, "camera") : NULL;
  res->has_camera = 0;
  if (!v) return 0;
  double c[6];
  const int n = arm_parse_list(v, c, 6);
  if (n != 2 && n != 3 && n != 6) {
    arm_api_error(res, 400, "camera", "camera: '%.40s' is not az,el (deg: the arm framed from there), "
                  "az,el,dist (deg, deg, m), or that and a target tx,ty,tz (m)", v);
    return -1;
  }
  if (n == 2) c[2] = 1; /* no distance given: the fit chooses it */
  if (fabs(c[0]) > 360 || fabs(c[1]) > 89 || !(c[2] >= 0.05 && c[2] <= 100)) {
    arm_api_error(res, 422, "camera", "camera: azimuth %g in [-360, 360] deg, elevation %g in [-89, 89] "
                  "deg, distance %g in [0.05, 100] m", c[0], c[1], c[2]);
    return -1;
  }
  for (int i = 3; i < n; i++)
    if (fabs(c[i]) > 100) {
      arm_api_error(res, 422, "camera", "camera: target %g is outside [-100, 100] m", c[i]);
      return -1;
    }
  res->has_camera = n;
  memcpy(res->camera, c, sizeof(double) * (size_t)n);
  return 0;
}

static void state_of(ArmApiResponse *res, ArmSession *s, int status) {
  size_t len;
  char *doc = arm_session_state(s, &len);
  json_body(res, status, doc);
}

/* /api/sessions/{id}[/{what}] */
static void arm_session_route(ArmApiServer *srv, const ArmApiRequest *req, ArmApiResponse *res,
                          const char *rest) {
  const char *slash = strchr(rest, '/');
  size_t idlen = slash ? (size_t)(slash - rest) : strlen(rest);
  const char *what = slash ? slash + 1 : "";
  static const char *const subs[] = {"",      "pressures", "reset",     "equilibrium", "events", "frame.png",
                                     "trajectory.csv", "scene", "inverse", "loads", "obstacles", "follow"};
  int sub = -1;
  for (int i = 0; i < (int)(sizeof subs / sizeof subs[0]); i++)
    if (!strcmp(what, subs[i])) sub = i;
  if (sub < 0 || (slash && !*what)) {
    arm_api_error(res, 404, NULL, "no route %s", req->path);
    return;
  }
  /* the method first: 405 tells what the path takes whether or not the session exists */
  static const char *const allow[] = {"GET, DELETE", "POST", "POST", "POST", "GET", "GET", "GET", "GET", "POST", "POST",
                                      "POST", "GET, POST, DELETE"};
  int ok = sub == 0 ? (method_is(req, "GET") || method_is(req, "HEAD") || method_is(req, "DELETE"))
         : sub == 11 ? (method_is(req, "GET") || method_is(req, "HEAD") || method_is(req, "POST") || method_is(req, "DELETE"))
                    : !strcmp(allow[sub], "POST") ? method_is(req, "POST")
                                                  : (method_is(req, "GET") || method_is(req, "HEAD"));
  if (!ok) {
    method_not_allowed(res, allow[sub], req);
    return;
  }
  char id[17];
  if (!is_id(rest, idlen)) {
    arm_api_error(res, 404, NULL, "no session '%.*s'", (int)(idlen < 40 ? idlen : 40), rest);
    return;
  }
  memcpy(id, rest, 16);
  id[16] = '\0';
  if (sub == 0 && method_is(req, "DELETE")) {
    if (arm_sessions_delete(srv->sessions, id)) {
      arm_api_error(res, 404, NULL, "no session '%s'", id);
      return;
    }
    res->action = ARM_API_RESPOND;
    res->status = 204;
    res->body = NULL;
    res->len = 0;
    res->no_store = 1;
    return;
  }
  ArmSession *s = arm_sessions_get(srv->sessions, id);
  if (!s) {
    arm_api_error(res, 404, NULL, "no session '%s' (expired or deleted)", id);
    return;
  }
  ArmError err = {0};
  switch (sub) {
  case 0:
    state_of(res, s, 200);
    break;
  case 1: {
    double p[ARM_MAX_PRESSURES];
    const int np = arm_session_pressure_count(s);
    if (req->body_len == 0) {
      arm_api_error(res, 400, "body", np == 2 ? "body: expects {\"p1\": kPa, \"p2\": kPa}"
                                              : "body: expects {\"pressures\": [kPa, ...]}");
    } else if (arm_json_parse_pressures(req->body, np, p, &err)) {
      arm_api_error(res, 400, err.field, "%s", err.message);
    } else if (arm_session_set_pressures(s, p, np, &err)) {
      arm_api_error(res, 422, err.field, "%s", err.message);
    } else {
      state_of(res, s, 200);
    }
    break;
  }
  case 2:
    if (arm_session_reset(s, &err)) arm_api_error(res, 422, err.field, "%s", err.message);
    else state_of(res, s, 200);
    break;
  case 3:
    if (arm_session_equilibrium(s, &err)) arm_api_error(res, 422, NULL, "no steady state: %s", err.message);
    else state_of(res, s, 200);
    break;
  case 4:
    res->action = ARM_API_EVENTS;
    res->status = 200;
    res->session = s;
    return;  /* the caller keeps the reference */
  case 5: {
    int w, h;
    if (frame_dim(req, "width", 640, &w, res) || frame_dim(req, "height", 480, &h, res) ||
        frame_camera(req, res))
      break;
    res->action = ARM_API_FRAME;
    res->status = 200;
    res->session = s;
    res->width = w;
    res->height = h;
    return;
  }
  case 6: {
    size_t len;
    char *csv = arm_session_trajectory_csv(s, &len);
    res->action = ARM_API_RESPOND;
    res->status = csv ? 200 : 500;
    res->content_type = "text/csv; charset=utf-8";
    res->body = csv;
    res->len = csv ? len : 0;
    res->no_store = 1;
    break;
  }
  case 7: {
    int w, h;
    if (frame_dim(req, "width", 640, &w, res) || frame_dim(req, "height", 480, &h, res)) break;
    json_body(res, 200, arm_session_scene(s, w, h));
    break;
  }
  case 8: {
    int section;
    double target[3];
    if (req->body_len == 0) {
      arm_api_error(res, 400, "body", "body: expects {\"tip\": [x, y, z]} or {\"section\", \"s\", \"kappa\", \"phi_deg\"}");
    } else if (arm_json_parse_inverse(req->body, arm_session_sections(s), &section, target, &err)) {
      arm_api_error(res, 400, err.field, "%s", err.message);
    } else { /* solved on the simulation pool (http.c), answered by arm_api_inverse_answer */
      res->action = ARM_API_INVERSE;
      res->status = 200;
      res->session = s;
      res->section = section;
      memcpy(res->target, target, sizeof target);
      return; /* the caller keeps the reference */
    }
    break;
  }
  case 9: {
    ArmLoad loads[ARM_MAX_LOADS];
    int n = 0;
    if (req->body_len == 0) {
      arm_api_error(res, 400, "body", "body: expects {\"loads\": [{\"module\": K or \"tip\", \"force\": [fx, fy, fz], "
                    "\"torque\": [tx, ty, tz], \"frame\": \"world\" or \"local\"}, ...]}");
    } else if (arm_loads_parse_json(req->body, loads, &n, &err)) {
      arm_api_error(res, 400, err.field, "%s", err.message);
    } else if (arm_session_set_loads(s, loads, n, &err)) {
      arm_api_error(res, 422, err.field, "%s", err.message);
    } else {
      state_of(res, s, 200);
    }
    break;
  }
  case 10: {
    ArmObstacle obstacles[ARM_MAX_OBSTACLES];
    int n = 0;
    if (req->body_len == 0) {
      arm_api_error(res, 400, "body", "body: expects {\"obstacles\": [{\"type\": \"plane\", \"point\", \"normal\"} | "
                    "{\"type\": \"sphere\", \"center\", \"radius\"} | {\"type\": \"capsule\", \"a\", \"b\", \"radius\"}, ...]}");
    } else if (arm_obstacles_parse_json(req->body, obstacles, &n, &err)) {
      arm_api_error(res, 400, err.field, "%s", err.message);
    } else if (arm_session_set_obstacles(s, obstacles, n, &err)) {
      arm_api_error(res, 422, err.field, "%s", err.message);
    } else {
      state_of(res, s, 200);
    }
    break;
  }
  case 11:
    if (method_is(req, "DELETE")) { /* stopped (or nothing was following): the state */
      arm_session_follow_stop(s);
      state_of(res, s, 200);
    } else if (!method_is(req, "POST")) {
      json_body(res, 200, arm_session_follow_json(s));
    } else if (req->body_len == 0) {
      arm_api_error(res, 400, "body", "body: expects {\"circle\": {\"center\": [x, y, z], \"radius\": m, \"period\": s}} "
                    "or {\"path\": [[t, x, y, z], ...]}");
    } else {
      int status;
      if (arm_json_parse_follow(req->body, arm_session_model(s), &res->follow, &status, &err)) {
        arm_api_error(res, status, err.field, "%s", err.message);
      } else { /* the controller built on the pool (http.c), answered by arm_api_follow_answer */
        res->follow_gen = arm_session_follow_begin(s);
        res->action = ARM_API_FOLLOW;
        res->status = 200;
        res->session = s;
        return; /* the caller keeps the reference */
      }
    }
    break;
  }
  arm_sessions_put(srv->sessions, s);
}

void arm_api_follow_answer(ArmApiResponse *res, ArmSession *s, const ArmInverseJob *job) {
  memset(res, 0, sizeof *res);
  if (job->rc == -2) arm_api_error(res, 503, NULL, "%s", job->err.message);
  else if (job->rc == 1)
    arm_api_error(res, 409, "follow", "follow: stopped, or asked again, while its controller was being prepared");
  else if (job->rc < 0) arm_api_error(res, 422, job->err.field[0] ? job->err.field : "follow", "%s", job->err.message);
  else json_body(res, 200, arm_session_follow_json(s));
}

void arm_api_inverse_answer(ArmApiResponse *res, ArmSession *s, const ArmInverseJob *job) {
  memset(res, 0, sizeof *res);
  if (job->rc < 0) arm_api_error(res, job->rc == -2 ? 503 : 422, job->err.field, "%s", job->err.message);
  else json_body(res, 200, arm_json_inverse_answer(job->rc == 0, job->reached, job->p, arm_session_pressure_count(s)));
}

/* --- the guard: who may drive the server --- */

int arm_api_equal_secret(const char *a, const char *b) {
  const size_t na = strlen(a), nb = strlen(b);
  unsigned char diff = (unsigned char)(na != nb);
  for (size_t i = 0; i < na; i++) diff |= (unsigned char)(a[i] ^ b[i % (nb ? nb : 1)]);
  return diff == 0;
}

void arm_api_cookie(const ArmApiServer *srv, char *out, size_t out_sz) {
  snprintf(out, out_sz, "armsim_token=%s; HttpOnly; SameSite=Strict; Path=/", srv->guard.token);
}

/* host (a Host header's value) names this server: NAME or NAME:PORT, NAME one of the
 * loopback names or an allowed one */
static int host_allowed(const ArmApiGuard *g, const char *host, int loopback_names) {
  char name[256], port[16];
  const char *colon = host[0] == '[' ? strstr(host, "]:") : strrchr(host, ':');
  size_t len = colon ? (size_t)(colon - host) + (host[0] == '[') : strlen(host);
  if (len >= sizeof name) return 0;
  memcpy(name, host, len);
  name[len] = '\0';
  /* the port as written, this one: strtol would also take "+8080", " 8080", "08080" */
  snprintf(port, sizeof port, "%d", g->port);
  if (colon && strcmp(colon + 1 + (host[0] == '['), port)) return 0;
  static const char *const loopback[] = {"localhost", "127.0.0.1", "[::1]"};
  for (int i = 0; loopback_names && i < 3; i++)
    if (!strcasecmp(name, loopback[i])) return 1;
  for (int i = 0; i < g->nallow; i++)
    if (!strcasecmp(name, g->allow_hosts[i])) return 1;
  return 0;
}

/* the token the request carries: ?token=, the cookie, or Authorization: Bearer */
static const char *token_of(const ArmApiRequest *req, char *buf, size_t buf_sz) {
  const char *q = req->query ? req->query(req->query_ctx, "token") : NULL;
  if (q) return q;
  if (req->authorization && !strncmp(req->authorization, "Bearer ", 7)) return req->authorization + 7;
  for (const char *c = req->cookie; c && *c;) {
    while (*c == ' ' || *c == ';') c++;
    const char *end = strchr(c, ';');
    const size_t len = end ? (size_t)(end - c) : strlen(c);
    if (len > 13 && !strncmp(c, "armsim_token=", 13) && len - 13 < buf_sz) {
      memcpy(buf, c + 13, len - 13);
      buf[len - 13] = '\0';
      return buf;
    }
    c += len;
  }
  return NULL;
}

/* 0 when the request may go on; otherwise res holds the refusal */
static int guard(ArmApiServer *srv, const ArmApiRequest *req, ArmApiResponse *res) {
  const ArmApiGuard *g = &srv->guard;
  const int api = !strncmp(req->path, "/api/", 5);
  /* the Host check: on loopback, a page of another name (DNS rebinding) reaches nothing */
  if (g->loopback || g->nallow) {
    if (!req->host || !host_allowed(g, req->host, g->loopback)) {
      arm_api_error(res, 403, "Host", "Host: '%.80s' is not this server (localhost, 127.0.0.1, [::1]%s)",
                    req->host ? req->host : "", g->nallow ? " or an --allow-host name" : "");
      return -1;
    }
  }
  /* state changes and streams from a browser come from the page's own origin */
  const int changes = !strcmp(req->method, "POST") || !strcmp(req->method, "DELETE") ||
                      !strcmp(req->method, "PUT") || !strcmp(req->method, "PATCH");
  const size_t plen = strlen(req->path);
  const int stream = plen >= 7 && !strcmp(req->path + plen - 7, "/events");
  if ((changes || stream) && req->origin) {
    /* "http://" + Host, compared whole: a copy into a buffer would cut a long Host short
     * and let a prefix of it through */
    if (!req->host || strncasecmp(req->origin, "http://", 7) || strcasecmp(req->origin + 7, req->host)) {
      arm_api_error(res, 403, "Origin", "Origin: '%.80s' is not this server's page (http://%.80s)", req->origin,
                    req->host ? req->host : "");
      return -1;
    }
  }
  /* bodies are JSON: a cross-site form (text/plain, form-urlencoded) cannot post */
  if (changes && api && req->content_type) {
    const char *ct = req->content_type;
    if (strncasecmp(ct, "application/json", 16) || (ct[16] && ct[16] != ';' && ct[16] != ' ')) {
      arm_api_error(res, 415, "Content-Type", "Content-Type: '%.60s' is not application/json", ct);
      return -1;
    }
  }
  /* the token, when the server has one */
  if (g->token[0]) {
    char buf[ARM_API_TOKEN_MAX];
    const char *t = token_of(req, buf, sizeof buf);
    const int ok = t && arm_api_equal_secret(t, g->token);
    if (api && !ok) {
      arm_api_error(res, 401, "token", "token: missing or wrong (the URL armsim serve printed, "
                                       "the cookie it set, or Authorization: Bearer TOKEN)");
      return -1;
    }
    if (ok && req->query && req->query(req->query_ctx, "token")) res->set_cookie = 1;
  }
  return 0;
}

void arm_api_handle(ArmApiServer *srv, const ArmApiRequest *req, ArmApiResponse *res) {
  memset(res, 0, sizeof *res);
  if (guard(srv, req, res)) return;
  if (req->body_too_large) {
    arm_api_error(res, 413, "body", "body: larger than %d bytes", ARM_API_MAX_BODY);
    return;
  }
  if (req->body_len && strlen(req->body) != req->body_len) {
    arm_api_error(res, 400, "body", "body: contains a NUL byte");
    return;
  }
  const char *path = req->path;
  const int get = method_is(req, "GET") || method_is(req, "HEAD");
  if (!strncmp(path, "/api/", 5)) {
    const char *r = path + 5;
    if (!strcmp(r, "health")) {
      if (!get) { method_not_allowed(res, "GET", req); return; }
      json_body(res, 200, arm_json_health(arm_sessions_count(srv->sessions), arm_sessions_max(srv->sessions),
                                          arm_now_s() - srv->started,
                                          srv->renders ? arm_render_pool_renderer(srv->renders) : ""));
      return;
    }
    if (!strcmp(r, "params")) {
      if (!get) { method_not_allowed(res, "GET", req); return; }
      static_json(res, srv->params_json);
      return;
    }
    if (!strcmp(r, "validation")) {
      if (!get) { method_not_allowed(res, "GET", req); return; }
      if (!srv->validation_json) {
        const ArmError *e = &srv->validation_error;
        if (!strcmp(e->field, "arm")) arm_api_error(res, 409, "arm", "%s", e->message);
        else arm_api_error(res, 500, NULL, "validation is not available: %s", e->message[0] ? e->message : "no memory");
        return;
      }
      static_json(res, srv->validation_json);
      return;
    }
    if (!strcmp(r, "worlds")) {
      if (!get) { method_not_allowed(res, "GET", req); return; }
      json_body(res, 200, arm_worlds_json(srv->worlds_dir));
      return;
    }
    if (!strcmp(r, "sessions")) {
      if (!method_is(req, "POST")) { method_not_allowed(res, "POST", req); return; }
      ArmParams p;
      ArmWorld world;
      ArmError err = {0};
      int status;
      if (arm_json_parse_session(req->body_len ? req->body : NULL, &srv->defaults, srv->worlds_dir, &p, &world,
                                 &status, &err)) {
        arm_api_error(res, status, err.field, "%s", err.message);
        return;
      }
      /* a world starts at its own pressures */
      ArmSession *s = arm_sessions_add(srv->sessions, &p, world.npressures ? world.pressures : NULL, world.npressures,
                                       req->client, srv->guard.client_max_sessions, &status, &err);
      if (!s && status == 422) { /* the world's pressures do not fit the arm the body made of it */
        arm_error_prefix(&err, "world: %s's pressures do not fit the arm: ", world.name);
        arm_api_error(res, 422, "world", "%s", err.message);
        return;
      }
      if (!s) {
        arm_api_error(res, status, status >= 429 ? NULL : err.field[0] ? err.field : "params", "%s", err.message);
        return;
      }
      state_of(res, s, 201);
      arm_sessions_put(srv->sessions, s);
      return;
    }
    if (!strncmp(r, "sessions/", 9)) { arm_session_route(srv, req, res, r + 9); return; }
    arm_api_error(res, 404, NULL, "no route %s", path);
    return;
  }
  for (int i = 0; i < srv->nfiles; i++)
    if (!strcmp(path, srv->files[i].url)) {
      if (!get) { method_not_allowed(res, "GET", req); return; }
      if (!srv->files[i].data) { arm_api_error(res, 404, NULL, "%s is not installed (in the source tree: make deps)", path); return; }
      res->action = ARM_API_RESPOND;
      res->status = 200;
      res->content_type = srv->files[i].type;
      res->body = srv->files[i].data;
      res->len = srv->files[i].len;
      res->body_static = 1;
      return;
    }
  arm_api_error(res, 404, NULL, "no such file or route");
}
