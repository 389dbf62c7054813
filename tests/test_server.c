/* HTTP API against a real `armsim serve` on an ephemeral port, through libcurl. */
#include <arpa/inet.h>
#include <ctype.h>
#include <curl/curl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "harness.h"
#include "model/calibrate.h"
#include "model/params_io.h"
#include "model/report.h"
#include "model/analysis.h"
#include "render/png.h"
#include "render/render.h"
#include "render/scene.h"
#include <cjson/cJSON.h>
#include "serve_util.h"

#define SESSION_MAX_STREAMS_TEST 16  /* server/sessions.h ARM_SESSION_MAX_STREAMS */

static pid_t server_pid = 0;
static char live_id[17];  /* a healthy session the last test streams from */
static char base[64];
static CURL *curl;

static Buf body, headers;
static long status;

/* one request; the answer in body/headers/status. Returns status, or -1 without one. */
/* the last exchange, printed when a check fails */
static char last_request[600];
static void print_last_exchange(void) {
  fprintf(stderr, "    last request: %s -> %ld: %.300s\n", last_request, status,
          body.data ? body.data : "");
}

/* what the next requests carry besides (set by the guard's tests, cleared after) */
static const char *extra_headers[4];
static const char *from_address; /* a loopback source address, e.g. "127.0.0.2" */

static long http(const char *method, const char *path, const char *data) {
  char url[512];
  snprintf(url, sizeof url, "%s%s", base, path);
  snprintf(last_request, sizeof last_request, "%s %s%s%.200s", method, path, data ? " " : "",
           data ? data : "");
  body.len = headers.len = 0;
  if (body.data) body.data[0] = '\0';
  if (headers.data) headers.data[0] = '\0';
  curl_easy_reset(curl);
  curl_easy_setopt(curl, CURLOPT_URL, url);
  curl_easy_setopt(curl, CURLOPT_CUSTOMREQUEST, method);
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, buf_collect);
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &body);
  curl_easy_setopt(curl, CURLOPT_HEADERFUNCTION, buf_collect);
  curl_easy_setopt(curl, CURLOPT_HEADERDATA, &headers);
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, 10000L);
  curl_easy_setopt(curl, CURLOPT_PATH_AS_IS, 1L);  /* send ../ as written */
  if (!strcmp(method, "HEAD")) curl_easy_setopt(curl, CURLOPT_NOBODY, 1L);
  struct curl_slist *h = NULL;
  int typed = 0;
  for (int i = 0; i < 4 && extra_headers[i]; i++) {
    h = curl_slist_append(h, extra_headers[i]);
    typed |= !strncasecmp(extra_headers[i], "Content-Type:", 13);
  }
  if (data) {
    if (!typed) h = curl_slist_append(h, "Content-Type: application/json");
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, data);
    curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE, (long)strlen(data));
  }
  if (h) curl_easy_setopt(curl, CURLOPT_HTTPHEADER, h);
  if (from_address) curl_easy_setopt(curl, CURLOPT_INTERFACE, from_address);
  CURLcode rc = curl_easy_perform(curl);
  curl_slist_free_all(h);
  status = -1;
  if (rc == CURLE_OK) curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
  if (!body.data) buf_collect("", 0, 0, &body);
  if (!headers.data) buf_collect("", 0, 0, &headers);
  return status;
}

/* the number after "key": in body (first occurrence), NAN if absent */
static double num(const char *text, const char *key) {
  char pat[64];
  snprintf(pat, sizeof pat, "\"%s\":", key);
  const char *at = strstr(text, pat);
  return at ? atof(at + strlen(pat)) : NAN;
}

static void id_of(char *id) {
  const char *at = strstr(body.data, "\"id\":\"");
  if (at) memcpy(id, at + 6, 16);
  id[at ? 16 : 0] = '\0';
}

static int alive(void) { return http("GET", "/api/health", NULL) == 200 && strstr(body.data, "\"status\":\"ok\""); }

/* `armsim serve` with up to two more arguments; base gets its address */
static pid_t spawn_server(const char *extra1, const char *extra2) {
  const char *const extra[] = {extra1, extra2, NULL};
  return serve_spawn(harness_armsim, extra, base, sizeof base);
}

/* The shared server, started by whichever test needs it first, so that every test can
 * run alone (`build/test_armsim NAME`); harness_cleanup stops it. */
static char shared_base[64];
static int server(void) {
  if (!curl) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    curl = curl_easy_init();
    harness_on_fail = print_last_exchange;
  }
  if (server_pid <= 0) {
    server_pid = spawn_server("--max-sessions", "64");
    snprintf(shared_base, sizeof shared_base, "%s", base);
  }
  snprintf(base, sizeof base, "%s", shared_base);
  return server_pid > 0 && base[0];
}

/* A server of a test's own (other limits, or one it stops): base points at it until
 * own_server_stop, which checks that it exits 0 on SIGTERM. */
static pid_t own_server(const char *extra1, const char *extra2) {
  if (!server()) return -1;
  return spawn_server(extra1, extra2);
}
static int own_server_stop(pid_t pid) {
  int wst = 0;
  kill(pid, SIGTERM);
  waitpid(pid, &wst, 0);
  snprintf(base, sizeof base, "%s", shared_base);
  return WIFEXITED(wst) && WEXITSTATUS(wst) == 0;
}

/* a healthy session on the shared server that tests stream from */
static int live_session(void) {
  if (!server()) return 0;
  if (live_id[0]) {
    char path[64];
    snprintf(path, sizeof path, "/api/sessions/%s", live_id);
    if (http("GET", path, NULL) == 200) return 1;
  }
  if (http("POST", "/api/sessions", NULL) != 201) return 0;
  id_of(live_id);
  return live_id[0] != 0;
}

/* the shared server's session count, -1 if health does not answer */
static int count_sessions(void) { return alive() ? (int)num(body.data, "sessions") : -1; }

/* the state of session id: its p1 and p2 (kPa), 0 if it does not answer */
static int pressures_of(const char *id, double *p1, double *p2) {
  char path[64];
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  if (http("GET", path, NULL) != 200) return 0;
  *p1 = num(body.data, "p1");
  *p2 = num(body.data, "p2");
  return 1;
}

void harness_cleanup(void) {
  if (server_pid > 0) {
    int wst;
    kill(server_pid, SIGTERM);
    waitpid(server_pid, &wst, 0);
    server_pid = 0;
  }
  if (curl) {
    curl_easy_cleanup(curl);
    curl_global_cleanup();
    curl = NULL;
  }
  free(body.data);
  free(headers.data);
  body.data = headers.data = NULL;
}

static void test_start_and_read_only_routes(void) {
  CHECK(server());
  CHECK(base[0] && !strncmp(base, "http://127.0.0.1:", 17));
  CHECK(alive());
  CHECK(http("GET", "/api/params", NULL) == 200 && strstr(body.data, "\"stiffness\"") && strstr(body.data, "\"p_max\""));
  CHECK(http("GET", "/api/validation", NULL) == 200 && strstr(body.data, "\"summary\"") && strstr(body.data, "\"rms_s_model_mm\""));
  CHECK(http("GET", "/", NULL) == 200 && strstr(headers.data, "text/html") && strstr(body.data, "data-testid=\"arm-select\"") && strstr(body.data, "data-testid=\"server-frame\""));
  CHECK(http("GET", "/app.js", NULL) == 200 && strstr(headers.data, "javascript"));
  CHECK(http("HEAD", "/api/health", NULL) == 200);
}

static void test_session_state_and_time(void) {
  char id[17], path[128];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  CHECK(strlen(id) == 16);
  static const char *const fields[] = {"\"t\":", "\"p1\":", "\"p2\":", "\"s\":", "\"theta_deg\":", "\"tip\":[",
                                       "\"modules\":[{", "\"centerline\":[[", "\"actuators\":[[[",
                                       "\"realtime_factor\":", "\"last_error\":"};
  for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++) {
    if (!strstr(body.data, fields[i])) fprintf(stderr, "  state lacks %s\n", fields[i]);
    CHECK(strstr(body.data, fields[i]));
  }
  double t0 = num(body.data, "t");
  usleep(300000);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("GET", path, NULL) == 200);
  double t1 = num(body.data, "t");
  CHECK(t1 > t0 + 0.1);  /* stepped in real time */
  CHECK(strstr(headers.data, "application/json"));
}

/* a refused request changed nothing: the session's pressures and the session count are
 * what they were, also after the simulation thread's next ticks (30 Hz: 70 ms is two),
 * which publish whatever the session's data holds */
#define UNCHANGED(id, p1_want, p2_want, count_want)                                    \
  do {                                                                                \
    double p1_, p2_;                                                                  \
    usleep(70000);                                                                    \
    CHECK(pressures_of(id, &p1_, &p2_) && p1_ == (p1_want) && p2_ == (p2_want));      \
    CHECK(count_sessions() == (count_want));                                           \
  } while (0)

static void test_pressures_and_every_error_status(void) {
  char id[17], path[128], text[128];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", "{\"modules\": 3, \"gravity\": true}") == 201);
  id_of(id);
  const int count = count_sessions();
  CHECK(count >= 1);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200 && num(body.data, "p1") == 300 && num(body.data, "p2") == 120);
  UNCHANGED(id, 300, 120, count);
  /* 422: outside the working range, the range in the message, and nothing applied */
  CHECK(http("POST", path, "{\"p1\": 900, \"p2\": 120}") == 422);
  CHECK(strstr(body.data, "\"field\":\"p1\"") && strstr(body.data, "448.15") && strstr(body.data, "\"status\":422"));
  UNCHANGED(id, 300, 120, count);
  CHECK(http("POST", path, "{\"p1\": 200, \"p2\": 50}") == 422 && strstr(body.data, "\"field\":\"p2\""));
  UNCHANGED(id, 300, 120, count);
  /* the ends of [p_min, p_max] are accepted, one ulp beyond them is not */
  const double p_min = 101.325, p_max = 448.15;
  snprintf(text, sizeof text, "{\"p1\": %.17g, \"p2\": %.17g}", p_max, p_min);
  CHECK(http("POST", path, text) == 200);
  UNCHANGED(id, p_max, p_min, count);
  snprintf(text, sizeof text, "{\"p1\": %.17g, \"p2\": 120}", nextafter(p_max, INFINITY));
  CHECK(http("POST", path, text) == 422 && strstr(body.data, "\"field\":\"p1\""));
  UNCHANGED(id, p_max, p_min, count);
  snprintf(text, sizeof text, "{\"p1\": 200, \"p2\": %.17g}", nextafter(p_min, -INFINITY));
  CHECK(http("POST", path, text) == 422 && strstr(body.data, "\"field\":\"p2\""));
  UNCHANGED(id, p_max, p_min, count);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200);
  /* 400: malformed, wrong types, non-finite, unknown or missing keys */
  static const struct { const char *body, *field; } bad[] = {
      {"{\"p1\": 200,", "body"}, {"{\"p1\": \"x\", \"p2\": 120}", "p1"}, {"{\"p1\": NaN, \"p2\": 120}", "body"},
      {"{\"p1\": 1e999, \"p2\": 120}", "p1"}, {"{\"p1\": 200, \"p2\": 120, \"p3\": 1}", "p3"},
      {"{\"p1\": 200}", "p2"}, {"[200, 120]", "body"}, {"{\"p1\": 200, \"p1\": 201, \"p2\": 1}", "p1"},
      {"{\"p1\": true, \"p2\": 120}", "p1"}, {"", "body"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    long st = http("POST", path, bad[i].body);
    char want[64];
    snprintf(want, sizeof want, "\"field\":\"%s\"", bad[i].field);
    if (st != 400 || !strstr(body.data, want)) fprintf(stderr, "  body '%s': %ld %s\n", bad[i].body, st, body.data);
    CHECK(st == 400 && strstr(body.data, want));
    UNCHANGED(id, 300, 120, count);
  }
  /* 413: ARM_API_MAX_BODY (4096) bytes are read, one more is refused before parsing */
  char *big = malloc(4098);
  for (int len = 4096; len <= 4097; len++) {
    memset(big, ' ', (size_t)len);
    big[len] = '\0';
    memcpy(big, "{\"p1\": 210, \"p2\": 130}", 22);
    long st = http("POST", path, big);
    if (len == 4096) {
      CHECK(st == 200);
      UNCHANGED(id, 210, 130, count);
    } else {
      CHECK(st == 413 && strstr(body.data, "\"status\":413") && strstr(body.data, "4096"));
      UNCHANGED(id, 210, 130, count);
    }
  }
  free(big);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200);
  /* 404: unknown routes and sessions; 405: wrong methods, with Allow */
  CHECK(http("GET", "/api/nothing", NULL) == 404 && strstr(body.data, "\"status\":404"));
  CHECK(http("GET", "/api/sessions/0123456789abcdef", NULL) == 404);
  CHECK(http("GET", "/api/sessions/not-an-id", NULL) == 404);
  CHECK(http("GET", "/api/sessions/0123456789abcdef/bogus", NULL) == 404);
  CHECK(http("PUT", "/api/health", NULL) == 405 && strstr(headers.data, "Allow: GET"));
  CHECK(http("GET", "/api/sessions", NULL) == 405 && strstr(headers.data, "Allow: POST"));
  snprintf(path, sizeof path, "/api/sessions/%s/reset", id);
  CHECK(http("GET", path, NULL) == 405);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("POST", path, "{}") == 405 && strstr(headers.data, "Allow: GET, DELETE"));
  UNCHANGED(id, 300, 120, count);
  /* bad session documents: refused, and no session made */
  static const struct { const char *doc, *field; } bad_sessions[] = {
      {"{\"modules\": 0}", "modules"}, {"{\"gravity\": 1}", "gravity"}, {"{\"preset\": \"bogus\"}", "preset"},
      {"{\"params\": {\"stiffness\": {\"k0\": -1}}}", "stiffness.k0"}, {"{\"colour\": 1}", "colour"},
  };
  for (size_t i = 0; i < sizeof bad_sessions / sizeof bad_sessions[0]; i++) {
    char want[64];
    snprintf(want, sizeof want, "\"field\":\"%s", bad_sessions[i].field);
    CHECK(http("POST", "/api/sessions", bad_sessions[i].doc) == 400 && strstr(body.data, want));
    UNCHANGED(id, 300, 120, count);
  }
  /* static files: the explicit list only */
  static const char *const escapes[] = {"/../Makefile", "/%2e%2e/Makefile", "/%2E%2E%2FMakefile", "//etc/passwd",
                                        "/web/index.html", "/node_modules/uplot/package.json", "/app.js/../../Makefile"};
  for (size_t i = 0; i < sizeof escapes / sizeof escapes[0]; i++) {
    long st = http("GET", escapes[i], NULL);
    if (st != 404) fprintf(stderr, "  %s: %ld\n", escapes[i], st);
    CHECK(st == 404 && !strstr(body.data, "armsim: a lumped"));
  }
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
  CHECK(count_sessions() == count - 1);
}

/* SSE: events whose t increases */
typedef struct {
  int events;
  double t[64];
  Buf raw;
} Stream;

static size_t on_stream(char *p, size_t sz, size_t n, void *ud) {
  Stream *s = ud;
  if (buf_collect(p, sz, n, &s->raw) != sz * n) return 0;
  static char ev[1 << 16];
  while (sse_take(&s->raw, ev, sizeof ev))
    if (!strncmp(ev, "data: ", 6) && s->events < 64) s->t[s->events++] = num(ev, "t");
  return sz * n;
}

/* read url's stream until it ends or timeout_ms passes; returns its content type's
 * being text/event-stream */
static int read_stream(const char *url, long timeout_ms, Stream *s) {
  CURL *c = curl_easy_init();
  buf_collect("", 0, 0, &s->raw);
  curl_easy_setopt(c, CURLOPT_URL, url);
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_stream);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, s);
  curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, timeout_ms);
  curl_easy_perform(c);
  char *ct = NULL;
  curl_easy_getinfo(c, CURLINFO_CONTENT_TYPE, &ct);
  int sse = ct && strstr(ct, "text/event-stream");
  curl_easy_cleanup(c);
  free(s->raw.data);
  s->raw.data = NULL;
  return sse;
}

/* The page draws the renderer's own scene: the state carries the primitives that move
 * (as arm_scene_build makes them) and the pressures' marks on the legend; .../scene the
 * rest, with the camera arm_camera_default makes for that size. */
static void test_scene_documents_are_the_renderers(void) {
  char id[17], path[128];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", id);
  CHECK(http("POST", path, NULL) == 200);
  cJSON *st = cJSON_Parse(body.data);
  CHECK(st);
  const cJSON *sc = cJSON_GetObjectItem(st, "scene"), *marks = cJSON_GetObjectItem(sc, "legend_marks");
  const cJSON *prims = cJSON_GetObjectItem(sc, "primitives");
  const double lo = 101.325, hi = 448.15;
  /* marks at (p - p_min)/(p_max - p_min); 1e-12: the document's 17 digits */
  CHECK_NEAR(cJSON_GetArrayItem(marks, 0)->valuedouble, (300 - lo) / (hi - lo), 1e-12);
  CHECK_NEAR(cJSON_GetArrayItem(marks, 1)->valuedouble, (120 - lo) / (hi - lo), 1e-12);
  /* the same primitives the renderer builds from that state, none of the static ones */
  ArmParams p;
  ArmError err;
  arm_params_preset(&p, "consistent", &err);
  ArmModel *m = arm_model_create(&p, &err);
  const cJSON *qs = cJSON_GetObjectItem(st, "modules");
  double pq[6], q[6]; /* the paper's order (s1..s3, theta1..theta3), the model's */
  for (int i = 0; i < 3; i++) {
    pq[i] = cJSON_GetObjectItem(cJSON_GetArrayItem(qs, i), "s")->valuedouble;
    pq[3 + i] = cJSON_GetObjectItem(cJSON_GetArrayItem(qs, i), "theta")->valuedouble;
  }
  CHECK(arm_q_from_view(m, pq, 6, "q", q, &err) == 0);
  ArmScene *s = arm_scene_create(3, NULL);
  CHECK(arm_scene_build(s, m, q, (const double[]){300, 120}) == 0);
  int tubes = 0;
  for (int i = 0; i < s->ntubes; i++) tubes += !arm_tag_is_static(s->tubes[i].tag);
  CHECK(tubes == 5 && s->nspheres == 4 && cJSON_GetArraySize(prims) == tubes + s->nspheres);
  const cJSON *a1 = cJSON_GetArrayItem(prims, 0), *pts = cJSON_GetObjectItem(a1, "points");
  CHECK(!strcmp(cJSON_GetObjectItem(a1, "tag")->valuestring, "actuator1"));
  CHECK(cJSON_GetArraySize(pts) == s->tubes[0].count);
  const int last = s->tubes[0].count - 1;
  for (int k = 0; k < 3; k++) /* to the micrometre the document keeps */
    CHECK_NEAR(cJSON_GetArrayItem(cJSON_GetArrayItem(pts, last), k)->valuedouble,
               s->points[s->tubes[0].first + last][k], 1e-6);
  char hex[8];
  const ArmColor c = s->tubes[0].color;
  snprintf(hex, sizeof hex, "#%02x%02x%02x", (int)(c.r * 255 + 0.5f), (int)(c.g * 255 + 0.5f), (int)(c.b * 255 + 0.5f));
  CHECK(!strcmp(cJSON_GetObjectItem(a1, "color")->valuestring, hex));
  cJSON_Delete(st);
  /* the static part: background, camera, legend, and the grid, clamp and arrow */
  snprintf(path, sizeof path, "/api/sessions/%s/scene?width=320&height=240", id);
  CHECK(http("GET", path, NULL) == 200);
  cJSON *doc = cJSON_Parse(body.data);
  CHECK(doc);
  ArmCamera cam;
  arm_camera_default(&cam, 320, 240);
  const cJSON *vp = cJSON_GetObjectItem(cJSON_GetObjectItem(doc, "camera"), "view_proj");
  CHECK(cJSON_GetArraySize(vp) == 16);
  for (int k = 0; k < 16; k++) CHECK_NEAR(cJSON_GetArrayItem(vp, k)->valuedouble, cam.view_proj[k], 1e-6);
  snprintf(hex, sizeof hex, "#%02x%02x%02x", (int)(s->background.r * 255 + 0.5f),
           (int)(s->background.g * 255 + 0.5f), (int)(s->background.b * 255 + 0.5f));
  CHECK(!strcmp(cJSON_GetObjectItem(doc, "background")->valuestring, hex));
  const cJSON *stat = cJSON_GetObjectItem(doc, "primitives");
  int statics = 0;
  for (int i = 0; i < s->ntubes; i++) statics += arm_tag_is_static(s->tubes[i].tag);
  statics += s->nboxes + s->ncones;
  CHECK(cJSON_GetArraySize(stat) == statics);
  CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(cJSON_GetObjectItem(doc, "legend"), "stops")) == 33);
  cJSON_Delete(doc);
  snprintf(path, sizeof path, "/api/sessions/%s/scene?width=15", id);
  CHECK(http("GET", path, NULL) == 422 && strstr(body.data, "\"field\":\"width\""));
  arm_scene_free(s);
  arm_model_free(m);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
}

static void test_events_stream(void) {
  char id[17], url[256];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(url, sizeof url, "%s/api/sessions/%s/events", base, id);
  Stream s = {0};
  CHECK(read_stream(url, 700, &s));  /* ends by the timeout */
  printf("  %d events in 0.7 s\n", s.events);
  CHECK(s.events >= 10);  /* 30 Hz */
  for (int i = 1; i < s.events; i++) CHECK(s.t[i] > s.t[i - 1]);
  CHECK(alive());
  snprintf(url, sizeof url, "/api/sessions/%s", id);
  CHECK(http("DELETE", url, NULL) == 204);
}

static void test_frame_and_trajectory(void) {
  char id[17], path[160];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?width=200&height=150", id);
  CHECK(http("GET", path, NULL) == 200 && strstr(headers.data, "image/png"));
  uint8_t *img;
  int w, h;
  ArmError err = {0};
  CHECK(arm_png_decode((uint8_t *)body.data, body.len, &img, &w, &h, &err) == 0);
  CHECK(w == 200 && h == 150);
  free(img);
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png", id);
  CHECK(http("GET", path, NULL) == 200);
  CHECK(arm_png_decode((uint8_t *)body.data, body.len, &img, &w, &h, &err) == 0 && w == 640 && h == 480);
  free(img);
  /* the size limits [16, 1600] px: the ends are served, one pixel beyond is not */
  static const struct { const char *query; int w, h; } ends[] = {{"width=16&height=16", 16, 16},
                                                                 {"width=1600&height=16", 1600, 16},
                                                                 {"width=16&height=1600", 16, 1600}};
  for (size_t i = 0; i < sizeof ends / sizeof ends[0]; i++) {
    snprintf(path, sizeof path, "/api/sessions/%s/frame.png?%s", id, ends[i].query);
    CHECK(http("GET", path, NULL) == 200);
    CHECK(arm_png_decode((uint8_t *)body.data, body.len, &img, &w, &h, &err) == 0);
    free(img);
    CHECK(w == ends[i].w && h == ends[i].h);
  }
  static const struct { const char *query, *field; } beyond[] = {
      {"width=15", "width"}, {"height=15", "height"}, {"width=1601", "width"}, {"height=1601", "height"},
      {"width=10", "width"}, {"height=99999", "height"}};
  for (size_t i = 0; i < sizeof beyond / sizeof beyond[0]; i++) {
    char want[64];
    snprintf(path, sizeof path, "/api/sessions/%s/frame.png?%s", id, beyond[i].query);
    snprintf(want, sizeof want, "\"field\":\"%s\"", beyond[i].field);
    CHECK(http("GET", path, NULL) == 422 && strstr(body.data, want) && strstr(body.data, "[16, 1600]"));
  }
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?width=abc", id);
  CHECK(http("GET", path, NULL) == 400);
  usleep(200000);
  snprintf(path, sizeof path, "/api/sessions/%s/trajectory.csv", id);
  CHECK(http("GET", path, NULL) == 200 && strstr(headers.data, "text/csv"));
  CHECK(!strncmp(body.data, "t,s1,s2,s3,theta1,theta2,theta3,sdot1,", 38));
  int lines = 0;
  for (const char *c = body.data; *c; c++) lines += *c == '\n';
  CHECK(lines >= 4);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
}

static void test_sessions_independent_reset_equilibrium_delete(void) {
  char a[17], b[17], path[128];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(a);
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(b);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", a);
  CHECK(http("POST", path, "{\"p1\": 400, \"p2\": 110}") == 200);
  usleep(400000);
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("GET", path, NULL) == 200 && num(body.data, "theta_deg") > 5);
  snprintf(path, sizeof path, "/api/sessions/%s", b);
  CHECK(http("GET", path, NULL) == 200 && fabs(num(body.data, "theta_deg")) < 1e-9 && num(body.data, "p1") < 101.4);
  /* the steady state the API jumps to is KINSOL's */
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", a);
  CHECK(http("POST", path, NULL) == 200);
  double theta_api = num(body.data, "theta_deg");
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  arm_params_resolve(&p, &err);
  ArmModel *m = arm_model_create(&p, &err);
  ArmData *d = arm_data_create(m);
  double q[6];
  ArmEquilibrium info;
  CHECK(arm_equilibrium(m, d, (const double[]){400, 110}, NULL, q, &info, &err) == 0);
  CHECK_NEAR(theta_api, arm_shape(m, q).theta * 180 / M_PI, 1e-6);
  arm_data_free(d);
  arm_model_free(m);
  /* reset: straight at t = 0 */
  snprintf(path, sizeof path, "/api/sessions/%s/reset", a);
  CHECK(http("POST", path, NULL) == 200 && num(body.data, "t") < 0.05 && fabs(num(body.data, "theta_deg")) < 1e-9);
  /* delete: 204, then gone */
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
  CHECK(http("GET", path, NULL) == 404);
  CHECK(http("DELETE", path, NULL) == 404);
  snprintf(path, sizeof path, "/api/sessions/%s", b);
  CHECK(http("GET", path, NULL) == 200);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* POST .../loads: the whole list in force from then on, in the state document; its
 * steady state is the library's under the same load; a reset keeps it; refused bodies
 * (400) and loads (422) change nothing, here or in another session */
static void test_session_loads(void) {
  char a[17], b[17], path[128];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(a);
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(b);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", a);
  CHECK(http("POST", path, "{\"p1\": 250, \"p2\": 150}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/loads", a);
  CHECK(http("POST", path, "{\"loads\": [{\"module\": \"tip\", \"force\": [0.5, 0, 0]}]}") == 200);
  const char *want = "\"loads\":[{\"module\":\"tip\",\"force\":[0.5,0,0],\"torque\":[0,0,0],\"frame\":\"world\"}]";
  CHECK(strstr(body.data, want));
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", a);
  CHECK(http("POST", path, NULL) == 200);
  const double theta_api = num(body.data, "theta_deg");
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  ArmModel *m = arm_model_create(&p, &err);
  ArmData *d = arm_data_create(m);
  ArmLoad tip = {.module = 0, .force = {0.5, 0, 0}};
  CHECK(arm_data_set_loads(d, &tip, 1, &err) == 0);
  double q[6];
  ArmEquilibrium info;
  CHECK(arm_equilibrium(m, d, (const double[]){250, 150}, NULL, q, &info, &err) == 0);
  CHECK_NEAR(theta_api, arm_shape(m, q).theta * 180 / M_PI, 1e-6);
  CHECK(arm_data_set_loads(d, NULL, 0, &err) == 0);
  CHECK(arm_equilibrium(m, d, (const double[]){250, 150}, NULL, q, &info, &err) == 0);
  CHECK(fabs(theta_api - arm_shape(m, q).theta * 180 / M_PI) > 1); /* the load bends it */
  arm_data_free(d);
  arm_model_free(m);
  /* refused: nothing changed */
  snprintf(path, sizeof path, "/api/sessions/%s/loads", a);
  static const char *const bodies[][3] = {
      {"{\"loads\": [{\"module\": \"tip\", \"force\": [0, 1, 0]}]}", "422", "fy = 1 is out of the planar arm's x-z plane"},
      {"{\"loads\": [{\"module\": 9, \"force\": [1, 0, 0]}]}", "422", "module 9 is outside 1..3"},
      {"{\"loads\": [{\"module\": \"tip\", \"force\": [1e9, 0, 0]}]}", "422", "fx = 1e+09 is outside [-10000, 10000] N"},
      {"{\"loads\": 3}", "400", "loads: expects a list of load objects"},
      {"{\"load\": []}", "400", "body: expects {\\\"loads\\\""},
      {"{\"loads\": [{\"module\": \"tip\", \"force\": [1, 0, 0], \"frame\": 2}]}", "400", "loads[1].frame: expects"},
      {"{\"loads\": [", "400", "malformed JSON"},
  };
  for (size_t i = 0; i < sizeof bodies / sizeof bodies[0]; i++) {
    CHECK(http("POST", path, bodies[i][0]) == atol(bodies[i][1]));
    if (!strstr(body.data, bodies[i][2])) fprintf(stderr, "  %s: %s\n", bodies[i][0], body.data);
    CHECK(strstr(body.data, bodies[i][2]));
  }
  CHECK(http("POST", path, "") == 400);
  CHECK(http("GET", path, NULL) == 405);
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("GET", path, NULL) == 200 && strstr(body.data, want) && fabs(num(body.data, "theta_deg") - theta_api) < 1e-9);
  snprintf(path, sizeof path, "/api/sessions/%s", b);
  CHECK(http("GET", path, NULL) == 200 && strstr(body.data, "\"loads\":[]"));
  /* a reset keeps the loads, as it keeps the pressures; an empty list takes them off */
  snprintf(path, sizeof path, "/api/sessions/%s/reset", a);
  CHECK(http("POST", path, NULL) == 200 && strstr(body.data, want));
  snprintf(path, sizeof path, "/api/sessions/%s/loads", a);
  CHECK(http("POST", path, "{\"loads\": []}") == 200 && strstr(body.data, "\"loads\":[]"));
  for (int i = 0; i < 2; i++) {
    snprintf(path, sizeof path, "/api/sessions/%s", i ? b : a);
    CHECK(http("DELETE", path, NULL) == 204);
  }
}

/* A session with obstacles (its params): the state lists them and its contacts, their
 * count and each section's force; its steady state stops at the wall; a session whose
 * arm would start inside one is refused, naming it */
static void test_session_contacts(void) {
  char a[17], path[128];
  CHECK(server());
  const char *world = "{\"params\": {\"obstacles\": [{\"type\": \"plane\", \"point\": [0.05, 0, 0], \"normal\": [-1, 0, 0]}]}}";
  CHECK(http("POST", "/api/sessions", world) == 201);
  id_of(a);
  CHECK(strstr(body.data, "\"obstacles\":[{\"type\":\"plane\",\"point\":[0.05,0,0],\"normal\":[-1,0,0]}]"));
  CHECK(strstr(body.data, "\"contact_count\":0,\"contact_force\":[0],\"contacts\":[]"));
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", a);
  CHECK(http("POST", path, "{\"p1\": 448, \"p2\": 101.325}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", a);
  CHECK(http("POST", path, NULL) == 200);
  CHECK(num(body.data, "contact_count") >= 1 && strstr(body.data, "\"contacts\":[{\"module\":3,\"obstacle\":1,"));
  CHECK(fabs(num(body.data, "tip_x") - (0.05 - 0.01905)) < 1e-4);
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
  const int before = count_sessions();
  CHECK(http("POST", "/api/sessions", "{\"params\": {\"obstacles\": [{\"type\": \"sphere\", \"center\": [0, 0, 0.2], \"radius\": 0.01}]}}") == 400);
  CHECK(strstr(body.data, "obstacle 1 overlaps the arm's straight rest state by 19.1 mm (module 2)"));
  CHECK(count_sessions() == before);
}

/* a session whose solver fails reports it, reset clears it, the others carry on */
static void test_solver_fault_isolated(void) {
  char bad[17], good[17], path[128];
  CHECK(server());
  /* featherweight tips (1e-30 kg): the axial period 2 pi (m/k)^1/2 is about 1e-15 s, so
   * the arm holds at rest but a pressure step leaves CVODE out of steps (CV_TOO_MUCH_WORK)
   * within 1e-12 s of it, whatever the server's chunks. (A runaway, force_gain 1000,
   * fails at a time that depends on the chunks, and now and then settles folded once
   * damped: seen surviving 10 s under ASan.) */
  CHECK(http("POST", "/api/sessions", "{\"params\": {\"masses\": [1e-30, 1e-30, 1e-30]}}") == 201);
  id_of(bad);
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(good);
  snprintf(path, sizeof path, "/api/sessions/%s", bad);
  usleep(200000);
  CHECK(http("GET", path, NULL) == 200 && strstr(body.data, "\"status\":\"ok\""));
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", bad);
  CHECK(http("POST", path, "{\"p1\": 448, \"p2\": 101.325}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s", bad);
  /* the next tick or two; 5 s leaves room for a stalled machine */
  int failed = 0;
  for (int k = 0; k < 100 && !failed; k++) {
    usleep(50000);
    CHECK(http("GET", path, NULL) == 200);
    failed = strstr(body.data, "\"status\":\"error\"") != NULL;
  }
  CHECK(failed);
  /* the error carries where it failed and SUNDIALS' own name for why */
  const char *why = strstr(body.data, "\"last_error\":\"integration failed at t = ");
  CHECK(why && strstr(why, "(CV_") && strstr(why, "\"status\":\"error\"") == NULL);
  snprintf(path, sizeof path, "/api/sessions/%s", good);
  double t0 = (http("GET", path, NULL), num(body.data, "t"));
  usleep(200000);
  CHECK(http("GET", path, NULL) == 200 && num(body.data, "t") > t0 + 0.1 && strstr(body.data, "\"status\":\"ok\""));
  snprintf(path, sizeof path, "/api/sessions/%s/reset", bad);
  CHECK(http("POST", path, NULL) == 200 && strstr(body.data, "\"status\":\"ok\"") && strstr(body.data, "\"last_error\":null"));
  CHECK(alive());
  snprintf(path, sizeof path, "/api/sessions/%s", bad);
  CHECK(http("DELETE", path, NULL) == 204);
  snprintf(path, sizeof path, "/api/sessions/%s", good);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* a server of its own with --max-sessions 3: exactly three, then 503 naming the limit,
 * and a refused creation makes none; a deleted one frees its place */
static void test_session_limit_503(void) {
  pid_t pid = own_server("--max-sessions", "3");
  CHECK(pid > 0 && base[0]);
  char ids[3][17], path[64];
  for (int k = 0; k < 3; k++) {
    CHECK(http("POST", "/api/sessions", NULL) == 201);
    id_of(ids[k]);
    CHECK(count_sessions() == k + 1);
  }
  for (int k = 0; k < 2; k++) {
    CHECK(http("POST", "/api/sessions", NULL) == 503 && strstr(body.data, "--max-sessions") &&
          strstr(body.data, "3"));
    CHECK(count_sessions() == 3 && num(body.data, "max_sessions") == 3);
  }
  snprintf(path, sizeof path, "/api/sessions/%s", ids[1]);
  CHECK(http("DELETE", path, NULL) == 204 && count_sessions() == 2);
  CHECK(http("POST", "/api/sessions", NULL) == 201 && count_sessions() == 3);
  CHECK(own_server_stop(pid));
}

/* a server of its own, with a stream open: SIGTERM ends the stream and the process
 * exits 0 */
static void test_sigterm_stops_cleanly(void) {
  pid_t pid = own_server(NULL, NULL);
  CHECK(pid > 0 && base[0]);
  char id[17], url[256];
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(url, sizeof url, "%s/api/sessions/%s/events", base, id);
  snprintf(base, sizeof base, "%s", shared_base);
  double t0 = (double)time(NULL);
  pid_t reader = fork();
  if (reader == 0) {
    Stream s = {0};
    read_stream(url, 20000, &s);
    _exit(s.events > 0 ? 0 : 1);
  }
  usleep(400000);
  kill(pid, SIGTERM);
  int wst = 0, exited = 0;
  for (int k = 0; k < 100 && !exited; k++) {
    exited = waitpid(pid, &wst, WNOHANG) == pid;
    if (!exited) usleep(50000);
  }
  if (!exited) {  /* still there: leave no stale server behind */
    fprintf(stderr, "  the server did not exit within 5 s of SIGTERM\n");
    kill(pid, SIGKILL);
    waitpid(pid, &wst, 0);
    CHECK(0);
  }
  CHECK(WIFEXITED(wst) && WEXITSTATUS(wst) == 0);
  int rst = 0;
  waitpid(reader, &rst, 0);
  CHECK(WIFEXITED(rst) && WEXITSTATUS(rst) == 0);  /* it had events, then its stream ended */
  CHECK((double)time(NULL) - t0 < 15);             /* by the shutdown, not its own timeout */
}

/* a server of its own with --idle-timeout 1: an untouched session is gone after it */
static void test_idle_sessions_expire(void) {
  pid_t pid = own_server("--idle-timeout", "1");
  CHECK(pid > 0 && base[0]);
  char id[17], path[64];
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  usleep(500000);
  CHECK(http("GET", path, NULL) == 200);  /* a request keeps it */
  usleep(2200000);
  CHECK(http("GET", path, NULL) == 404);
  CHECK(alive() && num(body.data, "sessions") == 0);
  CHECK(own_server_stop(pid));
}

/* --- raw sockets: clients that misbehave --- */

/* a connection to the server in base, from a loopback source address (NULL: the usual) */
static int tcp_connect_from(int rcvbuf, const char *from) {
  int port = atoi(strrchr(base, ':') + 1);
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (rcvbuf) setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  if (from) {
    struct sockaddr_in src = {0};
    src.sin_family = AF_INET;
    inet_pton(AF_INET, from, &src.sin_addr);
    if (bind(fd, (struct sockaddr *)&src, sizeof src) != 0) {
      close(fd);
      return -1;
    }
  }
  struct sockaddr_in a = {0};
  a.sin_family = AF_INET;
  a.sin_port = htons((uint16_t)port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

static int tcp_connect(int rcvbuf) { return tcp_connect_from(rcvbuf, NULL); }

static double wall(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* the first line of the answer on fd, within timeout_ms */
static int status_line(int fd, char *line, size_t cap, int timeout_ms) {
  size_t n = 0;
  struct pollfd p = {fd, POLLIN, 0};
  while (n + 1 < cap && poll(&p, 1, timeout_ms) == 1) {
    ssize_t got = recv(fd, line + n, 1, 0);
    if (got <= 0) break;
    if (line[n] == '\n') break;
    n += (size_t)got;
  }
  line[n] = '\0';
  return (int)n;
}

typedef struct { int fds[20]; volatile int stop; } Slowloris;

/* a byte of a request's headers to each connection every 200 ms, never the end */
static void *slowloris(void *arg) {
  Slowloris *s = arg;
  static const char req[] = "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa";
  for (size_t k = 0; k < sizeof req - 1 && !s->stop; k++) {
    for (int i = 0; i < 20; i++)
      if (s->fds[i] >= 0) send(s->fds[i], req + k, 1, MSG_NOSIGNAL);
    for (int w = 0; w < 20 && !s->stop; w++) usleep(10000);
  }
  return NULL;
}

static void test_slow_and_broken_clients(void) {
  CHECK(live_session());
  /* headers byte by byte on 20 connections: the others are still answered promptly */
  Slowloris sl = {{0}, 0};
  for (int i = 0; i < 20; i++) sl.fds[i] = tcp_connect(0);
  pthread_t th;
  pthread_create(&th, NULL, slowloris, &sl);
  double worst = 0;
  for (int k = 0; k < 20; k++) {
    double t0 = wall();
    CHECK(alive());
    if (wall() - t0 > worst) worst = wall() - t0;
    usleep(30000);
  }
  sl.stop = 1;
  pthread_join(th, NULL);
  for (int i = 0; i < 20; i++) close(sl.fds[i]);
  printf("  slowest health check beside 20 byte-by-byte clients: %.1f ms\n", 1e3 * worst);
  /* measured 0.3 ms, 2.6 to 16 ms under ASan. A server that served the slow clients in
   * turn would wait for their next byte, 200 ms away; 100 ms is half that, and six times
   * the worst seen under ASan on a loaded 2-core machine */
  CHECK(worst < 0.100);

  /* an event stream that is never read (a 4 KiB receive buffer fills at once) */
  char req[256], line[256];
  snprintf(req, sizeof req, "GET /api/sessions/%s/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", live_id);
  int stuck = tcp_connect(4096);
  CHECK(stuck >= 0 && send(stuck, req, strlen(req), MSG_NOSIGNAL) > 0);
  usleep(1500000);
  double t0 = wall();
  char path[64];
  snprintf(path, sizeof path, "/api/sessions/%s", live_id);
  CHECK(http("GET", path, NULL) == 200 && alive());
  /* two requests, neither waiting for the stuck stream, which would be forever: 100 ms,
   * as above, is room for a stall under ASan */
  CHECK(wall() - t0 < 0.100);
  close(stuck);

  /* bodies cut off mid-way, twenty times */
  for (int k = 0; k < 20; k++) {
    int fd = tcp_connect(0);
    snprintf(req, sizeof req, "POST /api/sessions/%s/pressures HTTP/1.1\r\nHost: 127.0.0.1\r\n"
             "Content-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"p1\": 2", live_id);
    send(fd, req, strlen(req), MSG_NOSIGNAL);
    close(fd);
  }
  CHECK(alive());
  /* a garbage request line gets an answer, not a hang */
  int fd = tcp_connect(0);
  send(fd, "\x01\x02 nonsense\r\n\r\n", 16, MSG_NOSIGNAL);
  status_line(fd, line, sizeof line, 2000);
  close(fd);
  CHECK(!strncmp(line, "HTTP/1.1 400", 12));
  CHECK(alive());
}

/* the 17th stream on one session is refused with 503; the first 16 are served */
static void test_stream_cap(void) {
  char id[17], req[256], line[256];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(req, sizeof req, "GET /api/sessions/%s/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", id);
  int fds[SESSION_MAX_STREAMS_TEST + 1];
  int ok = 0;
  for (int i = 0; i <= SESSION_MAX_STREAMS_TEST; i++) {
    fds[i] = tcp_connect(0);
    send(fds[i], req, strlen(req), MSG_NOSIGNAL);
    status_line(fds[i], line, sizeof line, 2000);
    if (i < SESSION_MAX_STREAMS_TEST) ok += strstr(line, " 200") != NULL;
    else CHECK(strstr(line, " 503") != NULL);
  }
  CHECK(ok == SESSION_MAX_STREAMS_TEST);
  for (int i = 0; i <= SESSION_MAX_STREAMS_TEST; i++) close(fds[i]);
  CHECK(alive());
  snprintf(req, sizeof req, "/api/sessions/%s", id);
  CHECK(http("DELETE", req, NULL) == 204);
}

/* pressures changed about every millisecond for a second, and a nearly slack spring:
 * each session copes or reports its error; the others carry on */
static void test_solver_stress(void) {
  char a[17], b[17], path[128], body_text[64];
  CHECK(live_session());
  CHECK(http("POST", "/api/sessions", "{\"params\": {\"stiffness\": {\"k0\": 1e-6, \"k1\": 1e-9}}}") == 201);
  id_of(a);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", a);
  CHECK(http("POST", path, "{\"p1\": 448, \"p2\": 101.325}") == 200);
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(b);
  unsigned seed = 7;
  double t0 = wall();
  int posts = 0;
  double p1 = 0, p2 = 0;
  while (wall() - t0 < 1.0) {
    snprintf(path, sizeof path, "/api/sessions/%s/pressures", b);
    p1 = 101.325 + rand_r(&seed) % 340;
    p2 = 101.325 + rand_r(&seed) % 340;
    snprintf(body_text, sizeof body_text, "{\"p1\": %.3f, \"p2\": %.3f}", p1, p2);
    CHECK(http("POST", path, body_text) == 200);
    posts++;
  }
  printf("  %d pressure changes in 1 s\n", posts);
  /* measured ~5,000 a second, ~1,000 under ASan (curl and the server both instrumented):
   * the name's 1 kHz is the floor, a third of it under ASan */
#if defined(__SANITIZE_ADDRESS__)
  CHECK(posts >= 330);
#else
  CHECK(posts >= 1000);
#endif
  /* the last change is the one in force, and the session kept stepping through them */
  double q1, q2;
  /* (the body carries 3 decimals of p: 1e-9 kPa is far below them) */
  CHECK(pressures_of(b, &q1, &q2) && fabs(q1 - p1) < 1e-9 && fabs(q2 - p2) < 1e-9 && strstr(body.data, "\"status\":\"ok\""));
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("GET", path, NULL) == 200);
  snprintf(path, sizeof path, "/api/sessions/%s", live_id);
  double tl = (http("GET", path, NULL), num(body.data, "t"));
  usleep(200000);
  CHECK(http("GET", path, NULL) == 200 && num(body.data, "t") > tl + 0.1 && strstr(body.data, "\"status\":\"ok\""));
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
  snprintf(path, sizeof path, "/api/sessions/%s", b);
  CHECK(http("DELETE", path, NULL) == 204);
  CHECK(alive());
}

/* --- who may drive the server --- */

/* a request with these headers (NULL-terminated list), then the others cleared */
static long http_with(const char *method, const char *path, const char *data, const char *h1,
                      const char *h2, const char *h3) {
  extra_headers[0] = h1, extra_headers[1] = h2, extra_headers[2] = h3, extra_headers[3] = NULL;
  const long st = http(method, path, data);
  extra_headers[0] = extra_headers[1] = extra_headers[2] = NULL;
  return st;
}

/* an error document of this status naming this field */
static int refused(long st, long want, const char *field) {
  char f[64];
  snprintf(f, sizeof f, "\"field\":\"%s\"", field);
  return st == want && strstr(body.data, "\"error\"") && strstr(body.data, f);
}

/* Hostile requests (a page elsewhere posting a form, or reading through DNS rebinding)
 * get their status and the error document, and change nothing */
static void test_hostile_requests_change_nothing(void) {
  char id[17], path[128], own[96];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200);
  const int count = count_sessions();
  /* the cross-site form of the issue: text/plain, another Host and Origin */
  CHECK(refused(http_with("POST", "/api/sessions", "x", "Host: evil.example", "Origin: http://evil.example",
                          "Content-Type: text/plain"), 403, "Host"));
  UNCHANGED(id, 300, 120, count);
  /* this server's Host, another page's Origin */
  CHECK(refused(http_with("POST", "/api/sessions", "{}", "Origin: http://evil.example", NULL, NULL), 403, "Origin"));
  UNCHANGED(id, 300, 120, count);
  CHECK(refused(http_with("POST", path, "{\"p1\": 400, \"p2\": 120}", "Origin: http://evil.example", NULL, NULL), 403, "Origin"));
  UNCHANGED(id, 300, 120, count);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(refused(http_with("DELETE", path, NULL, "Origin: http://evil.example", NULL, NULL), 403, "Origin"));
  UNCHANGED(id, 300, 120, count);
  snprintf(path, sizeof path, "/api/sessions/%s/events", id);
  CHECK(refused(http_with("GET", path, NULL, "Origin: http://evil.example", NULL, NULL), 403, "Origin"));
  /* no Origin, but not JSON: what a form sends */
  CHECK(refused(http_with("POST", "/api/sessions", "{\"modules\": 3}", "Content-Type: text/plain", NULL, NULL), 415, "Content-Type"));
  UNCHANGED(id, 300, 120, count);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(refused(http_with("POST", path, "p1=400&p2=120", "Content-Type: application/x-www-form-urlencoded", NULL, NULL), 415, "Content-Type"));
  UNCHANGED(id, 300, 120, count);
  /* the page's own origin is welcome */
  snprintf(own, sizeof own, "Origin: %s", base);
  CHECK(http_with("POST", path, "{\"p1\": 310, \"p2\": 120}", own, NULL, NULL) == 200);
  UNCHANGED(id, 310, 120, count);
  /* rebinding: a Host that is not this server's is refused on every route, static files
   * included; so is this address on another port */
  static const char *const routes[] = {"/", "/index.html", "/app.js", "/style.css", "/vendor/uPlot.min.css",
                                       "/api/health", "/api/params", "/api/validation", "", "/frame.png",
                                       "/events", "/trajectory.csv", "/scene", "/nothing"};
  for (size_t i = 0; i < sizeof routes / sizeof routes[0]; i++) {
    if (routes[i][0] == '/') snprintf(path, sizeof path, "%s", routes[i]);
    else snprintf(path, sizeof path, "/api/sessions/%s%s", id, routes[i]);
    if (i >= 8) snprintf(path, sizeof path, "/api/sessions/%s%s", id, routes[i]);
    const long st = http_with("GET", path, NULL, "Host: attacker.example", NULL, NULL);
    if (!refused(st, 403, "Host")) fprintf(stderr, "  %s: %ld\n", path, st);
    CHECK(refused(st, 403, "Host") && !strstr(body.data, "armsim page"));
    CHECK(refused(http_with("GET", path, NULL, "Host: 127.0.0.1:1", NULL, NULL), 403, "Host"));
  }
  CHECK(http_with("GET", "/api/health", NULL, "Host: localhost", NULL, NULL) == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/reset", id);
  CHECK(refused(http_with("POST", path, NULL, "Host: attacker.example", NULL, NULL), 403, "Host"));
  UNCHANGED(id, 310, 120, count);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* Off loopback, every API request needs the token the first line printed: in the URL,
 * as the cookie the page gets, or as a Bearer header */
static void test_token_when_exposed(void) {
  pid_t pid = own_server("--host", "0.0.0.0");
  CHECK(pid > 0 && base[0]);
  CHECK(strlen(serve_token) == 32);
  char path[256], auth[200], wrong[200], cookie[200];
  snprintf(auth, sizeof auth, "Authorization: Bearer %s", serve_token);
  snprintf(cookie, sizeof cookie, "Cookie: armsim_token=%s", serve_token);
  snprintf(wrong, sizeof wrong, "Authorization: Bearer %.31s%c", serve_token, serve_token[31] == '0' ? '1' : '0');
  static const char *const api[][2] = {{"GET", "/api/health"}, {"GET", "/api/params"}, {"GET", "/api/validation"},
                                       {"POST", "/api/sessions"}, {"GET", "/api/sessions/0123456789abcdef"},
                                       {"POST", "/api/sessions/0123456789abcdef/pressures"},
                                       {"GET", "/api/sessions/0123456789abcdef/events"}, {"GET", "/api/nothing"}};
  for (size_t i = 0; i < sizeof api / sizeof api[0]; i++) {
    CHECK(refused(http(api[i][0], api[i][1], NULL), 401, "token"));
    CHECK(refused(http_with(api[i][0], api[i][1], NULL, wrong, NULL, NULL), 401, "token"));
  }
  CHECK(http_with("GET", "/api/health", NULL, auth, NULL, NULL) == 200 && num(body.data, "sessions") == 0);
  snprintf(path, sizeof path, "/api/health?token=%s", serve_token);
  CHECK(http("GET", path, NULL) == 200);
  CHECK(http_with("GET", "/api/health", NULL, cookie, NULL, NULL) == 200);
  /* the page loads without it (its files are no secret), and its first visit with the
   * printed URL sets the cookie the page's requests then carry */
  CHECK(http("GET", "/", NULL) == 200);
  snprintf(path, sizeof path, "/?token=%s", serve_token);
  CHECK(http("GET", path, NULL) == 200 && strstr(headers.data, "armsim_token=") &&
        strstr(headers.data, "HttpOnly") && strstr(headers.data, "SameSite=Strict"));
  /* refused creations made nothing */
  CHECK(http_with("GET", "/api/health", NULL, auth, NULL, NULL) == 200 && num(body.data, "sessions") == 0);
  CHECK(http_with("POST", "/api/sessions", NULL, auth, NULL, NULL) == 201);
  CHECK(http_with("GET", "/api/health", NULL, auth, NULL, NULL) == 200 && num(body.data, "sessions") == 1);
  CHECK(own_server_stop(pid));
}

/* --- the guards' boundaries: each refusal has its status and field, and changes nothing --- */

/* a request carrying tok the way carrier says: 0 ?token=, 1 the cookie, 2 a Bearer header */
static const char *const carrier_names[] = {"?token=", "the cookie", "Authorization: Bearer"};
static long with_token(int carrier, const char *method, const char *path, const char *data, const char *tok) {
  char url[300], h[300];
  if (carrier == 0) {
    snprintf(url, sizeof url, "%s%stoken=%s", path, strchr(path, '?') ? "&" : "?", tok);
    return http(method, url, data);
  }
  snprintf(h, sizeof h, carrier == 1 ? "Cookie: armsim_token=%s" : "Authorization: Bearer %s", tok);
  return http_with(method, path, data, h, NULL, NULL);
}

/* A request written by hand, for what curl will not send (no Host, an empty one); its
 * status, the answer's body in body */
static long raw_http(const char *req) {
  snprintf(last_request, sizeof last_request, "%.*s", (int)strcspn(req, "\r"), req);
  body.len = 0;
  if (body.data) body.data[0] = '\0';
  status = -1;
  char ans[8192];
  size_t n = 0;
  int fd = tcp_connect(0);
  if (fd < 0) return -1;
  if (send(fd, req, strlen(req), MSG_NOSIGNAL) == (ssize_t)strlen(req)) {
    struct pollfd p = {fd, POLLIN, 0};
    ssize_t got = 1;
    /* the request says Connection: close; the timeout only ends a hang */
    while (n + 1 < sizeof ans && got > 0 && poll(&p, 1, 10000) == 1)
      if ((got = recv(fd, ans + n, sizeof ans - 1 - n, 0)) > 0) n += (size_t)got;
  }
  close(fd);
  ans[n] = '\0';
  char *sep = strstr(ans, "\r\n\r\n");
  if (!strncmp(ans, "HTTP/1.", 7) && sep) {
    status = atol(ans + 9);
    buf_collect(sep + 4, 1, strlen(sep + 4), &body);
  }
  if (!body.data) buf_collect("", 0, 0, &body);
  return status;
}

/* The token's boundaries, in each of its three carriers: empty, prefixes, one character
 * off at the start, middle and end, one character more (also the token's first, which a
 * comparison that wraps around would take), the token twice, another case: each 401
 * naming `token`, and neither a session made nor a pressure set. A fixed token, so that
 * it has letters of both cases. */
static void test_token_boundaries(void) {
  static const char token[] = "Xq7m-T2ka-9RpZ-4vWb";
  CHECK(server());
  const char *const extra[] = {"--host", "0.0.0.0", "--token", token, NULL};
  pid_t pid = serve_spawn(harness_armsim, extra, base, sizeof base);
  CHECK(pid > 0 && base[0] && !strcmp(serve_token, token));
  char id[17], path[128], wrong[12][64], h[160];
  const size_t n = strlen(token);
  int nw = 0;
  snprintf(wrong[nw++], sizeof wrong[0], "%s", "");
  snprintf(wrong[nw++], sizeof wrong[0], "%.1s", token);
  snprintf(wrong[nw++], sizeof wrong[0], "%.*s", (int)n - 1, token);
  const size_t off[] = {0, n / 2, n - 1};
  for (int i = 0; i < 3; i++) {
    snprintf(wrong[nw], sizeof wrong[0], "%s", token);
    wrong[nw][off[i]] = token[off[i]] == '7' ? '8' : '7'; /* a digit: no case to fold */
    nw++;
  }
  snprintf(wrong[nw++], sizeof wrong[0], "%sx", token);
  snprintf(wrong[nw++], sizeof wrong[0], "%s%c", token, token[0]);
  snprintf(wrong[nw++], sizeof wrong[0], "%s%s", token, token);
  for (int up = 0; up < 2; up++, nw++)
    for (size_t i = 0; i <= n; i++) wrong[nw][i] = (char)(up ? toupper(token[i]) : tolower(token[i]));
  CHECK(with_token(2, "POST", "/api/sessions", NULL, token) == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(with_token(2, "POST", path, "{\"p1\": 300, \"p2\": 120}", token) == 200);
  for (int w = 0; w < nw; w++)
    for (int c = 0; c < 3; c++) {
      const int ok = refused(with_token(c, "GET", "/api/health", NULL, wrong[w]), 401, "token") &&
                     refused(with_token(c, "POST", "/api/sessions", NULL, wrong[w]), 401, "token") &&
                     refused(with_token(c, "POST", path, "{\"p1\": 400, \"p2\": 120}", wrong[w]), 401, "token");
      if (!ok) fprintf(stderr, "  token '%s' in %s: %ld\n", wrong[w], carrier_names[c], status);
      CHECK(ok);
    }
  /* what each carrier accepts around the token: the cookie among others, but not another
   * cookie's name nor its value cut at a ';'; a Bearer header, not another scheme; the
   * query argument token, not one whose name only contains it */
  static const char *const around[] = {"Cookie: xarmsim_token=%s", "Cookie: ARMSIM_TOKEN=%s", "Cookie: armsim_token_=%s",
                                       "Cookie: armsim=%s", "Cookie: token=%s", "Authorization: Basic %s",
                                       "Authorization: %s", "Authorization: BearerX%s", "Authorization: Token %s"};
  for (size_t i = 0; i < sizeof around / sizeof around[0]; i++) {
    snprintf(h, sizeof h, around[i], token);
    const int ok = refused(http_with("GET", "/api/health", NULL, h, NULL, NULL), 401, "token") &&
                   refused(http_with("POST", "/api/sessions", NULL, h, NULL, NULL), 401, "token");
    if (!ok) fprintf(stderr, "  %s: %ld\n", h, status);
    CHECK(ok);
  }
  snprintf(h, sizeof h, "Cookie: armsim_token=%.*s; x=%s", (int)n - 1, token, token + n - 1);
  CHECK(refused(http_with("POST", "/api/sessions", NULL, h, NULL, NULL), 401, "token"));
  snprintf(h, sizeof h, "/api/sessions?xtoken=%s", token);
  CHECK(refused(http("POST", h, NULL), 401, "token"));
  snprintf(h, sizeof h, "/api/sessions?tokens=%s", token);
  CHECK(refused(http("POST", h, NULL), 401, "token"));
  /* nothing changed */
  CHECK(with_token(2, "GET", "/api/health", NULL, token) == 200 && num(body.data, "sessions") == 1);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(with_token(2, "GET", path, NULL, token) == 200 && num(body.data, "p1") == 300 && num(body.data, "p2") == 120);
  /* the token itself, in each carrier, and the cookie among others */
  for (int c = 0; c < 3; c++) CHECK(with_token(c, "GET", "/api/health", NULL, token) == 200);
  snprintf(h, sizeof h, "Cookie: theme=dark; armsim_token=%s; lang=en", token);
  CHECK(http_with("GET", "/api/health", NULL, h, NULL, NULL) == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http_with("POST", path, "{\"p1\": 310, \"p2\": 120}", h, NULL, NULL) == 200 && num(body.data, "p1") == 310);
  CHECK(own_server_stop(pid));
}

/* a host or origin pattern and the number it is formatted with (the port, mostly) */
typedef struct {
  const char *fmt;
  int n;
} Pattern;

/* The Host check's boundaries on the shared (loopback) server: its names in any case,
 * with its port or none, are served; a prefix of a name, a name extending or ending with
 * one, another port, a port's prefix or extension, an empty or non-numeric port, IPv6
 * forms without their bracket, an empty Host and none: each 403 naming `Host`, and
 * neither a session made nor a pressure set */
static void test_host_boundaries(void) {
  char id[17], path[128], host[128], h[160], req[512];
  CHECK(server());
  const int port = atoi(strrchr(base, ':') + 1);
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200);
  const int count = count_sessions();
  const Pattern bad[] = {
      /* prefixes of a name */
      {"localhos:%d", port}, {"l:%d", port}, {"127.0.0:%d", port}, {"127.0.0.:%d", port}, {"[::1:%d", port},
      {"[::1", 0}, {"[:", 0},
      /* names that extend, end with or contain one */
      {"localhostx:%d", port}, {"localhost.evil:%d", port}, {"localhost.evil", 0}, {"evil-localhost:%d", port},
      {"xlocalhost", 0}, {"a.localhost:%d", port}, {"127.0.0.10:%d", port}, {"127.0.0.1.evil:%d", port},
      {"1127.0.0.1:%d", port}, {"[::10]:%d", port}, {"[::1]x:%d", port}, {"x[::1]:%d", port}, {"::1:%d", port},
      /* ports: another, its digits' prefix or extension, empty, not a number, signed,
       * spaced, zero-padded, trailing text */
      {"localhost:%d", port + 1}, {"localhost:%d", port - 1}, {"localhost:%d", port / 10}, {"localhost:%d0", port},
      {"localhost:", 0}, {"localhost::%d", port}, {"localhost:abc", 0}, {"localhost:%dabc", port},
      {"localhost:%d.evil", port}, {"localhost:+%d", port}, {"localhost: %d", port}, {"localhost:0%d", port},
      {"localhost:%d ", port}, {"127.0.0.1:%d", port + 1}, {"127.0.0.1:", 0}, {"127.0.0.1:+%d", port},
      {"[::1]:", 0}, {"[::1]:%d", port + 1}, {"[::1]:%d0", port}, {"[::1]:+%d", port}, {"[::1]%d", port},
      {"[::1]::%d", port},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    snprintf(host, sizeof host, bad[i].fmt, bad[i].n);
    snprintf(h, sizeof h, "Host: %s", host);
    const int ok = refused(http_with("GET", "/api/health", NULL, h, NULL, NULL), 403, "Host") &&
                   refused(http_with("POST", "/api/sessions", NULL, h, NULL, NULL), 403, "Host") &&
                   refused(http_with("POST", path, "{\"p1\": 400, \"p2\": 120}", h, NULL, NULL), 403, "Host");
    if (!ok) fprintf(stderr, "  Host '%s': %ld\n", host, status);
    CHECK(ok);
  }
  /* an empty Host and none at all (curl drops an empty one: written by hand) */
  static const char *const raw[] = {"GET /api/health HTTP/1.1\r\nHost: \r\n", "GET /api/health HTTP/1.1\r\n",
                                    "GET /api/health HTTP/1.0\r\n", "POST /api/sessions HTTP/1.1\r\nHost: \r\n",
                                    "POST /api/sessions HTTP/1.1\r\n", "POST /api/sessions HTTP/1.0\r\n"};
  for (size_t i = 0; i < sizeof raw / sizeof raw[0]; i++) {
    snprintf(req, sizeof req, "%sContent-Length: 0\r\nConnection: close\r\n\r\n", raw[i]);
    CHECK(refused(raw_http(req), 403, "Host"));
  }
  CHECK(count_sessions() == count);
  double p1, p2;
  CHECK(pressures_of(id, &p1, &p2) && p1 == 300 && p2 == 120);
  /* its names, in any case, with this port or none, for reading and for changing */
  const Pattern good[] = {{"localhost", 0},    {"localhost:%d", port}, {"LOCALHOST:%d", port}, {"LocalHost", 0},
                          {"127.0.0.1", 0},    {"127.0.0.1:%d", port}, {"[::1]", 0},           {"[::1]:%d", port}};
  for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
    snprintf(host, sizeof host, good[i].fmt, good[i].n);
    snprintf(h, sizeof h, "Host: %s", host);
    char p[40];
    snprintf(p, sizeof p, "{\"p1\": %d, \"p2\": 120}", 301 + (int)i);
    const int ok = http_with("GET", "/api/health", NULL, h, NULL, NULL) == 200 &&
                   http_with("POST", path, p, h, NULL, NULL) == 200 && num(body.data, "p1") == 301 + (int)i;
    if (!ok) fprintf(stderr, "  Host '%s': %ld\n", host, status);
    CHECK(ok);
  }
  CHECK(count_sessions() == count);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* --allow-host NAME: the name (given in any case) is served in any case, with this port
 * or none; a prefix of it, a name extending or ending with it, another port are not,
 * nor does the name make another page's Origin welcome */
static void test_allow_host_boundaries(void) {
  char host[128], h[160], origin[160];
  CHECK(server());
  const char *const extra[] = {"--allow-host", "Armsim.Example", "--allow-host", "lab", NULL};
  pid_t pid = serve_spawn(harness_armsim, extra, base, sizeof base);
  CHECK(pid > 0 && base[0]);
  const int port = atoi(strrchr(base, ':') + 1);
  const Pattern bad[] = {{"armsim.exampl:%d", port},     {"armsim:%d", port},          {"armsim.example.evil:%d", port},
                         {"armsim.example.evil", 0},    {"armsim.examplex", 0},       {"evil-armsim.example:%d", port},
                         {"x.armsim.example:%d", port}, {"armsim.example:%d", port + 1}, {"armsim.example:", 0},
                         {"armsim.example:+%d", port},  {"armsim.example:%d0", port}, {"la:%d", port},
                         {"labs:%d", port},             {"lab.evil", 0},              {"evil-lab", 0},
                         {"l", 0},                      {"attacker.example", 0}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    snprintf(host, sizeof host, bad[i].fmt, bad[i].n);
    snprintf(h, sizeof h, "Host: %s", host);
    const int ok = refused(http_with("GET", "/api/health", NULL, h, NULL, NULL), 403, "Host") &&
                   refused(http_with("POST", "/api/sessions", NULL, h, NULL, NULL), 403, "Host");
    if (!ok) fprintf(stderr, "  Host '%s': %ld\n", host, status);
    CHECK(ok);
  }
  CHECK(alive() && num(body.data, "sessions") == 0);
  const Pattern good[] = {{"armsim.example", 0}, {"armsim.example:%d", port}, {"ARMSIM.EXAMPLE:%d", port},
                          {"Armsim.Example", 0}, {"lab:%d", port},            {"LAB", 0},
                          {"localhost:%d", port}};
  for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
    snprintf(host, sizeof host, good[i].fmt, good[i].n);
    snprintf(h, sizeof h, "Host: %s", host);
    const int ok = http_with("GET", "/api/health", NULL, h, NULL, NULL) == 200;
    if (!ok) fprintf(stderr, "  Host '%s': %ld\n", host, status);
    CHECK(ok);
  }
  /* the proxied page posts from its own origin; a page of another allowed name may not */
  snprintf(h, sizeof h, "Host: armsim.example:%d", port);
  snprintf(origin, sizeof origin, "Origin: http://localhost:%d", port);
  CHECK(refused(http_with("POST", "/api/sessions", NULL, h, origin, NULL), 403, "Origin"));
  snprintf(origin, sizeof origin, "Origin: http://lab:%d", port);
  CHECK(refused(http_with("POST", "/api/sessions", NULL, h, origin, NULL), 403, "Origin"));
  CHECK(alive() && num(body.data, "sessions") == 0);
  snprintf(origin, sizeof origin, "Origin: http://armsim.example:%d", port);
  CHECK(http_with("POST", "/api/sessions", NULL, h, origin, NULL) == 201);
  CHECK(alive() && num(body.data, "sessions") == 1);
  CHECK(own_server_stop(pid));
}

/* The Origin check's boundaries: "http://" + this request's Host, whole. Its prefixes,
 * it extended, names ending with it, another port or scheme, none, an empty or "null"
 * Origin: each 403 naming `Origin` on a creation, a pressure change, a deletion and a
 * stream, and nothing changes. Case does not count (scheme and names are
 * case-insensitive). A Host too long for any buffer is compared whole. */
static void test_origin_boundaries(void) {
  char id[17], path[128], sess[128], events[128], origin[200], h[220];
  CHECK(server());
  const int port = atoi(strrchr(base, ':') + 1); /* curl's Host: 127.0.0.1:PORT */
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  snprintf(sess, sizeof sess, "/api/sessions/%s", id);
  snprintf(events, sizeof events, "/api/sessions/%s/events", id);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200);
  const int count = count_sessions();
  const Pattern bad[] = {
      /* prefixes of http://127.0.0.1:PORT */
      {"http://127.0.0.1", 0}, {"http://127.0.0.1:", 0}, {"http://127.0.0.1:%d", port / 10}, {"http://127.0.0", 0},
      {"http://", 0}, {"http", 0}, {"", 0},
      /* it extended, or other names ending with it */
      {"http://127.0.0.1:%d0", port}, {"http://127.0.0.1:%d/", port}, {"http://127.0.0.1:%d.evil.example", port},
      {"http://127.0.0.1:%d@evil.example", port}, {"http://evil-127.0.0.1:%d", port}, {"http://x127.0.0.1:%d", port},
      {"http://http://127.0.0.1:%d", port},
      /* another port, scheme, or none */
      {"http://127.0.0.1:%d", port + 1}, {"http://127.0.0.1:%d", port - 1}, {"https://127.0.0.1:%d", port},
      {"ws://127.0.0.1:%d", port}, {"httpx://127.0.0.1:%d", port}, {"127.0.0.1:%d", port}, {"//127.0.0.1:%d", port},
      /* another of its names (not this request's Host), an opaque origin */
      {"http://localhost:%d", port}, {"http://[::1]:%d", port}, {"null", 0},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    snprintf(origin, sizeof origin, bad[i].fmt, bad[i].n);
    /* "Origin;" is how curl sends an empty header */
    snprintf(h, sizeof h, origin[0] ? "Origin: %s" : "Origin;%s", origin);
    const int ok = refused(http_with("POST", "/api/sessions", NULL, h, NULL, NULL), 403, "Origin") &&
                   refused(http_with("POST", path, "{\"p1\": 400, \"p2\": 120}", h, NULL, NULL), 403, "Origin") &&
                   refused(http_with("DELETE", sess, NULL, h, NULL, NULL), 403, "Origin") &&
                   refused(http_with("GET", events, NULL, h, NULL, NULL), 403, "Origin");
    if (!ok) fprintf(stderr, "  Origin '%s': %ld\n", origin, status);
    CHECK(ok);
  }
  double p1, p2;
  CHECK(pressures_of(id, &p1, &p2) && p1 == 300 && p2 == 120);
  CHECK(count_sessions() == count);
  /* the page's own origin, in any case, under each of the server's names */
  const struct {
    const char *host, *origin;
  } good[] = {{"127.0.0.1:%d", "http://127.0.0.1:%d"}, {"127.0.0.1:%d", "HTTP://127.0.0.1:%d"},
              {"LOCALHOST:%d", "http://localhost:%d"}, {"localhost:%d", "http://LocalHost:%d"},
              {"[::1]:%d", "http://[::1]:%d"}};
  for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
    char hh[64], hosth[80], p[40];
    snprintf(hh, sizeof hh, good[i].host, port);
    snprintf(hosth, sizeof hosth, "Host: %s", hh);
    snprintf(origin, sizeof origin, good[i].origin, port);
    snprintf(h, sizeof h, "Origin: %s", origin);
    snprintf(p, sizeof p, "{\"p1\": %d, \"p2\": 120}", 301 + (int)i);
    const int ok = http_with("POST", path, p, hosth, h, NULL) == 200 && num(body.data, "p1") == 301 + (int)i;
    if (!ok) fprintf(stderr, "  Host '%s', Origin '%s': %ld\n", hh, origin, status);
    CHECK(ok);
  }
  CHECK(count_sessions() == count);
  CHECK(http("DELETE", sess, NULL) == 204);
  /* a Host of 400 characters (off loopback nothing checks it but the token): an Origin
   * that is its first 292 (what a 300-byte copy of "http://" + Host kept) or all but its
   * last character is not its page */
  const char *const extra[] = {"--host", "0.0.0.0", "--token", "Xq7m-T2ka-9RpZ-4vWb", NULL};
  pid_t pid = serve_spawn(harness_armsim, extra, base, sizeof base);
  CHECK(pid > 0 && base[0]);
  char longhost[401], hosthdr[420], originhdr[440];
  memset(longhost, 'a', 400);
  longhost[400] = '\0';
  snprintf(hosthdr, sizeof hosthdr, "Host: %s", longhost);
  snprintf(h, sizeof h, "Authorization: Bearer %s", serve_token);
  const int cut[] = {292, 399, 401}; /* 401: the Host and one character more */
  for (int i = 0; i < 3; i++) {
    snprintf(originhdr, sizeof originhdr, "Origin: http://%.*s%s", cut[i] < 400 ? cut[i] : 400, longhost,
             cut[i] > 400 ? "a" : "");
    CHECK(refused(http_with("POST", "/api/sessions", NULL, hosthdr, originhdr, h), 403, "Origin"));
  }
  CHECK(http_with("GET", "/api/health", NULL, h, NULL, NULL) == 200 && num(body.data, "sessions") == 0);
  snprintf(originhdr, sizeof originhdr, "Origin: http://%s", longhost);
  CHECK(http_with("POST", "/api/sessions", NULL, hosthdr, originhdr, h) == 201);
  CHECK(own_server_stop(pid));
}

/* One client address cannot take every session or stream: past its cap it gets 429
 * naming the limit, while another address is still served */
static void test_client_limits(void) {
  CHECK(server());
  const char *const extra[] = {"--client-max-sessions", "2", "--client-max-streams", "2", NULL};
  pid_t pid = serve_spawn(harness_armsim, extra, base, sizeof base);
  CHECK(pid > 0 && base[0]);
  char id[17];
  from_address = "127.0.0.2";
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  CHECK(http("POST", "/api/sessions", NULL) == 429 && strstr(body.data, "--client-max-sessions") &&
        strstr(body.data, "127.0.0.2"));
  from_address = "127.0.0.3";
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  from_address = NULL;
  CHECK(count_sessions() == 3);
  /* streams: two from 127.0.0.2 are served, the third is not; 127.0.0.3 still is */
  char req[256], line[256];
  snprintf(req, sizeof req, "GET /api/sessions/%s/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", id);
  int fds[4];
  for (int i = 0; i < 4; i++) {
    fds[i] = tcp_connect_from(0, i < 3 ? "127.0.0.2" : "127.0.0.3");
    CHECK(fds[i] >= 0 && send(fds[i], req, strlen(req), MSG_NOSIGNAL) > 0);
    status_line(fds[i], line, sizeof line, 2000);
    if (i == 2) CHECK(strstr(line, " 429") != NULL);
    else CHECK(strstr(line, " 200") != NULL);
  }
  for (int i = 0; i < 4; i++) close(fds[i]);
  CHECK(own_server_stop(pid));
}

/* the "pressures" list of a state document, into p; how many */
static int pressure_list(const char *doc, double *p, int cap) {
  const char *at = strstr(doc, "\"pressures\":[");
  if (!at) return 0;
  at += strlen("\"pressures\":[");
  int n = 0;
  while (n < cap && *at && *at != ']') {
    char *end;
    p[n++] = strtod(at, &end);
    at = *end == ',' ? end + 1 : end;
  }
  return n;
}

/* An Octarm VI session: nine pressures in, each section's readouts and the 3D scene
 * out; refused bodies change nothing; frames and the scene from the spatial camera */
static void test_spatial_sessions(void) {
  char id[17], path[128];
  CHECK(server());
  const int count = count_sessions();
  CHECK(http("POST", "/api/sessions", "{\"arm\": \"octarm\", \"modules\": 2}") == 201);
  id_of(id);
  CHECK(strstr(body.data, "\"arm\":\"octarm\"") && strstr(body.data, "\"sections\":[{\"s\":"));
  CHECK(strstr(body.data, "\"model\":{\"arm\":\"octarm\",\"preset\":\"consistent\",\"modules\":6,"));
  /* each pressure and readout by its name, each module by its stems; no planar outline */
  CHECK(strstr(body.data, "\"p_3_3\":101.325") && strstr(body.data, "\"s_1\":") && strstr(body.data, "\"kappa_3\":") &&
        strstr(body.data, "\"phi_deg_2\":") && strstr(body.data, "\"tip_y\":") &&
        strstr(body.data, "\"modules\":[{\"s\":") && strstr(body.data, "\"bx_deg\":") && !strstr(body.data, "\"centerline\""));
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"pressures\": [448.15, 101.325, 101.325, 101.325, 101.325, 101.325, 101.325, "
                           "101.325, 101.325]}") == 200);
  double p[16];
  CHECK(pressure_list(body.data, p, 16) == 9 && p[0] == 448.15 && p[8] == 101.325);
  /* refused: the planar keys, a list of 8, one past p_max; nothing changes */
  CHECK(refused(http("POST", path, "{\"p1\": 300, \"p2\": 120}"), 400, "p1"));
  CHECK(strstr(body.data, "p1: unknown key (expected pressures)"));
  CHECK(refused(http("POST", path, "{\"pressures\": [300, 300, 300, 300, 300, 300, 300, 300]}"), 400, "pressures"));
  CHECK(refused(http("POST", path, "{\"pressures\": [101.325, 101.325, 101.325, 101.325, 101.325, 101.325, "
                                   "101.325, 101.325, 448.16]}"), 422, "p_3_3"));
  usleep(70000);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("GET", path, NULL) == 200 && pressure_list(body.data, p, 16) == 9 && p[0] == 448.15 && p[8] == 101.325);
  /* the first section bends away from its first actuator (at 90 deg): phi near -90 */
  usleep(500000);
  CHECK(http("GET", path, NULL) == 200);
  const char *sec = strstr(body.data, "\"sections\":[{");
  CHECK(sec && num(sec, "theta_deg") > 1 && fabs(num(sec, "phi_deg") + 90) < 30);
  CHECK(strstr(body.data, "\"legend_marks\":[1,0,0,0,0,0,0,0,0]"));
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?width=320&height=240", id);
  CHECK(http("GET", path, NULL) == 200 && body.len > 8 && !memcmp(body.data, "\x89PNG", 4));
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?camera=90,10,3", id);
  CHECK(http("GET", path, NULL) == 200 && !memcmp(body.data, "\x89PNG", 4));
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?camera=90,100,3", id);
  CHECK(refused(http("GET", path, NULL), 422, "camera"));
  snprintf(path, sizeof path, "/api/sessions/%s/scene?width=320&height=240", id);
  CHECK(http("GET", path, NULL) == 200 && strstr(body.data, "\"view_proj\":[") &&
        strstr(body.data, "\"azimuth_deg\":30,\"elevation_deg\":20,"));
  /* the inverse: a reachable tip is reached and its pressures applied; a bad section
   * changes nothing */
  snprintf(path, sizeof path, "/api/sessions/%s/inverse", id);
  CHECK(refused(http("POST", path, "{\"section\": 4, \"s\": 0.45, \"kappa\": 0.5}"), 400, "section"));
  CHECK(strstr(body.data, "section: expects a whole number in 1..3"));
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("GET", path, NULL) == 200 && pressure_list(body.data, p, 16) == 9 && p[0] == 448.15 && p[8] == 101.325);
  snprintf(path, sizeof path, "/api/sessions/%s/inverse", id);
  CHECK(http("POST", path, "{\"tip\": [0.02, 0.01, 1.33]}") == 200 && strstr(body.data, "\"reachable\":true"));
  double want[16];
  CHECK(pressure_list(body.data, want, 16) == 9);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("GET", path, NULL) == 200 && pressure_list(body.data, p, 16) == 9 && !memcmp(p, want, sizeof(double) * 9));
  /* the sections' count: 1..8 for octarm, 1 for section and planar */
  CHECK(refused(http("POST", "/api/sessions", "{\"arm\": \"section\", \"sections\": 2}"), 400, "sections"));
  CHECK(refused(http("POST", "/api/sessions", "{\"sections\": 2}"), 400, "sections"));
  CHECK(refused(http("POST", "/api/sessions", "{\"arm\": \"octopus\"}"), 400, "arm"));
  CHECK(count_sessions() == count + 1);
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  char planar[17];
  id_of(planar);
  /* the planar arm is one section of the chain: its shape is reached the same way, and
   * a tip out of its plane is not */
  snprintf(path, sizeof path, "/api/sessions/%s/inverse", planar);
  CHECK(http("POST", path, "{\"section\": 1, \"s\": 0.42, \"kappa\": 0.5, \"phi_deg\": 0}") == 200 &&
        strstr(body.data, "\"reachable\":true"));
  CHECK(pressure_list(body.data, p, 16) == 2 && p[0] > p[1]); /* bent toward +x: p1 above p2 */
  CHECK(http("POST", path, "{\"tip\": [0.05, 0.1, 0.4]}") == 200 && strstr(body.data, "\"reachable\":false"));
  snprintf(path, sizeof path, "/api/sessions/%s", planar);
  CHECK(http("DELETE", path, NULL) == 204);
  CHECK(http("POST", "/api/sessions", "{\"arm\": \"section\"}") == 201 && strstr(body.data, "\"pressures\":[101.325,101.325,101.325]"));
  char id2[17];
  id_of(id2);
  snprintf(path, sizeof path, "/api/sessions/%s", id2);
  CHECK(http("DELETE", path, NULL) == 204);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* the box (x0, y0, x1, y1) of a frame's coloured pixels left of the legend (the arm's
 * actuators: saturated colours, where the background, grid, plates and text are grey);
 * how many there are */
static int coloured_box(const uint8_t *img, int w, int h, int *box) {
  int lx0, ly0, lx1, ly1, n = 0;
  arm_legend_rect(w, h, &lx0, &ly0, &lx1, &ly1);
  box[0] = w, box[1] = h, box[2] = box[3] = -1;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < lx0 - 8; x++) {
      const uint8_t *c = img + 4 * ((size_t)y * w + x);
      const int hi = c[0] > c[1] ? (c[0] > c[2] ? c[0] : c[2]) : (c[1] > c[2] ? c[1] : c[2]);
      const int lo = c[0] < c[1] ? (c[0] < c[2] ? c[0] : c[2]) : (c[1] < c[2] ? c[1] : c[2]);
      if (hi - lo <= 30) continue;
      n++;
      if (x < box[0]) box[0] = x;
      if (y < box[1]) box[1] = y;
      if (x > box[2]) box[2] = x;
      if (y > box[3]) box[3] = y;
    }
  return n;
}

/* frame.png without a camera frames an arm out of its plane as it is: Octarm VI coiled
 * (gravity off, the first actuator of each section at p_max) fills the frame, clear of
 * the text block in the top left; with the reach camera it would be a squiggle in the
 * top quarter */
static void test_frame_fits_the_arm(void) {
  char id[17], path[128];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", "{\"arm\": \"octarm\", \"gravity\": false}") == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"pressures\": [448.15, 101.325, 101.325, 448.15, 101.325, 101.325, 448.15, "
                           "101.325, 101.325]}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", id);
  CHECK(http("POST", path, NULL) == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png", id);
  CHECK(http("GET", path, NULL) == 200);
  uint8_t *img = NULL;
  int w = 0, h = 0, box[4];
  ArmError err = {0};
  CHECK(arm_png_decode((uint8_t *)body.data, body.len, &img, &w, &h, &err) == 0 && w == 640 && h == 480);
  const int n = img ? coloured_box(img, w, h, box) : 0;
  if (getenv("ARMSIM_TEST_VERBOSE")) printf("  fitted: %d px, box %d %d %d %d\n", n, box[0], box[1], box[2], box[3]);
  /* the arm spans most of the height (the fit holds it within 80% of the free part's) */
  CHECK(n > 2000 && box[3] - box[1] > 0.55 * h && box[1] > 0 && box[3] < h - 1);
  /* clear of the text block (7 lines, 265 px wide at this size) in the top left */
  int under_text = 0;
  for (int y = 0; img && y < h / 4; y++)
    for (int x = 0; x < 2 * w / 5; x++) {
      const uint8_t *c = img + 4 * ((size_t)y * w + x);
      under_text += abs(c[0] - c[2]) > 30 || abs(c[1] - c[2]) > 30;
    }
  CHECK(under_text == 0);
  free(img);
  /* a direction alone: the arm framed from there, as clear of the text */
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?camera=-60,10", id);
  CHECK(http("GET", path, NULL) == 200);
  img = NULL;
  CHECK(arm_png_decode((uint8_t *)body.data, body.len, &img, &w, &h, &err) == 0);
  const int n1 = img ? coloured_box(img, w, h, box) : 0;
  /* face on, the round coil is held by the free part's width (beside the text) */
  CHECK(n1 > 2000 && box[3] - box[1] > 0.45 * h && box[1] > 0 && box[3] < h - 1 && box[0] > 2 * w / 5);
  free(img);
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?camera=-60", id);
  CHECK(refused(http("GET", path, NULL), 400, "camera"));
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?camera=-60,10,3,0", id);
  CHECK(refused(http("GET", path, NULL), 400, "camera"));
  /* a camera given is the camera used: the reach camera shows the coil small */
  snprintf(path, sizeof path, "/api/sessions/%s/frame.png?camera=30,20,4.3", id);
  CHECK(http("GET", path, NULL) == 200);
  img = NULL;
  CHECK(arm_png_decode((uint8_t *)body.data, body.len, &img, &w, &h, &err) == 0);
  const int n2 = img ? coloured_box(img, w, h, box) : 0;
  CHECK(n2 > 0 && n2 < n / 4 && box[3] - box[1] < 0.3 * h);
  free(img);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* A server whose own arm is Octarm VI: its sessions start as that arm, and the paper's
 * validation (two pressures a row) is refused with 409 naming why, not a bare 500 */
/* --- worlds, and a session's obstacles --- */

/* The part of a state document that a refused request must leave as it was: the
 * session's inputs and its world (what moves with time, t, q and the contacts, left out),
 * malloc'd; NULL if the body is no state */
static char *inputs_of(const char *doc) {
  cJSON *st = cJSON_Parse(doc), *keep = cJSON_CreateObject();
  static const char *const keys[] = {"id", "arm", "pressures", "loads", "obstacles", "objects", "model", "limits"};
  int ok = st != NULL;
  for (size_t i = 0; ok && i < sizeof keys / sizeof keys[0]; i++) {
    cJSON *v = cJSON_GetObjectItemCaseSensitive(st, keys[i]);
    ok = v != NULL;
    if (ok) cJSON_AddItemToObject(keep, keys[i], cJSON_Duplicate(v, 1));
  }
  char *out = ok ? cJSON_PrintUnformatted(keep) : NULL;
  cJSON_Delete(st);
  cJSON_Delete(keep);
  return out;
}

/* session id's inputs now (GET), malloc'd, NULL if it does not answer */
static char *inputs_now(const char *id) {
  char path[64];
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  return http("GET", path, NULL) == 200 ? inputs_of(body.data) : NULL;
}

/* the state's key as its JSON text, into out ("" if absent) */
static void key_json(const char *doc, const char *key, char *out, size_t cap) {
  cJSON *st = cJSON_Parse(doc);
  char *v = st && cJSON_GetObjectItemCaseSensitive(st, key) ? cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(st, key)) : NULL;
  snprintf(out, cap, "%s", v ? v : "");
  free(v);
  cJSON_Delete(st);
}

/* GET /api/worlds: the *.json of data/worlds, in name order, each with its description, arm and
 * pressures; a name is the document's, else the file's stem */
static void test_worlds_list(void) {
  CHECK(server());
  CHECK(http("GET", "/api/worlds", NULL) == 200 && strstr(headers.data, "application/json"));
  cJSON *doc = cJSON_Parse(body.data);
  const cJSON *list = cJSON_GetObjectItemCaseSensitive(doc, "worlds");
  int seen_octarm = 0, seen_planar = 0, sorted = 1, whole = 1;
  const char *prev = "";
  for (const cJSON *w = list ? list->child : NULL; w; w = w->next) {
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(w, "name"), *arm = cJSON_GetObjectItemCaseSensitive(w, "arm");
    const cJSON *desc = cJSON_GetObjectItemCaseSensitive(w, "description"), *pr = cJSON_GetObjectItemCaseSensitive(w, "pressures");
    whole &= cJSON_IsString(name) && cJSON_IsString(arm) && cJSON_IsString(desc) && cJSON_IsArray(pr) &&
             !cJSON_GetObjectItemCaseSensitive(w, "error");
    if (!cJSON_IsString(name)) continue;
    sorted &= strcmp(prev, name->valuestring) <= 0;
    prev = name->valuestring;
    if (!strcmp(name->valuestring, "wall_octarm"))
      seen_octarm = cJSON_IsString(arm) && !strcmp(arm->valuestring, "octarm") && cJSON_GetArraySize(pr) == 9 &&
                    strstr(desc->valuestring, "wall at x = 0.03 m") != NULL;
    if (!strcmp(name->valuestring, "wall_planar")) /* no name key: the file's stem */
      seen_planar = cJSON_IsString(arm) && !strcmp(arm->valuestring, "planar") && cJSON_GetArraySize(pr) == 0;
  }
  cJSON_Delete(doc);
  CHECK(list && seen_octarm && seen_planar && sorted && whole);
  CHECK(http("HEAD", "/api/worlds", NULL) == 200);
  CHECK(http("POST", "/api/worlds", "{}") == 405 && strstr(headers.data, "Allow: GET"));
}

/* POST /api/sessions {"world": NAME}: the world's arm and obstacles at its pressures
 * from t = 0, the body's other keys over it; an unknown world 404, a wrong value 400,
 * pressures the arm cannot take 422, each naming `world`, and no session made */
static void test_session_from_world(void) {
  char a[17], path[128], got[1024];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", "{\"world\": \"wall_octarm\"}") == 201);
  id_of(a);
  CHECK(strstr(body.data, "\"arm\":\"octarm\"") && num(body.data, "t") < 0.2);
  key_json(body.data, "pressures", got, sizeof got);
  CHECK(!strcmp(got, "[101.325,101.325,101.325,101.325,101.325,101.325,274.7375,448.15,101.325]"));
  const char *wall = "[{\"type\":\"plane\",\"point\":[0.03,0,0],\"normal\":[-1,0,0]}]";
  key_json(body.data, "obstacles", got, sizeof got);
  CHECK(!strcmp(got, wall));
  CHECK(strstr(body.data, "\"objects\":[]") && strstr(body.data, "\"contact_count\":"));
  /* its steady state: the tip at the wall, less the tube's radius (0.01905 m) */
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", a);
  CHECK(http("POST", path, NULL) == 200);
  CHECK(num(body.data, "contact_count") >= 1 && fabs(num(body.data, "tip_x") - (0.03 - 0.01905)) < 5e-4);
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
  /* a world without pressures starts at p_atm; the body's keys over the world */
  CHECK(http("POST", "/api/sessions", "{\"world\": \"wall_planar\", \"modules\": 4, \"gravity\": false}") == 201);
  id_of(a);
  CHECK(strstr(body.data, "\"arm\":\"planar\"") && strstr(body.data, "\"pressures\":[101.325,101.325]") &&
        strstr(body.data, "\"modules\":4") && strstr(body.data, "\"gravity\":false"));
  key_json(body.data, "obstacles", got, sizeof got);
  CHECK(!strcmp(got, "[{\"type\":\"plane\",\"point\":[0.05,0,0],\"normal\":[-1,0,0]}]"));
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
  CHECK(http("POST", "/api/sessions", "{\"world\": \"wall_planar\", \"params\": {\"obstacles\": []}}") == 201);
  id_of(a);
  CHECK(strstr(body.data, "\"obstacles\":[]"));
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
  /* refused: no session made */
  const int before = count_sessions();
  static const char *const bodies[][3] = {
      {"{\"world\": \"no_such_world\"}", "404", "world: 'no_such_world' is not one of this server's worlds (ball_planar, table, wall_octarm, wall_planar, wrap_octarm)"},
      {"{\"world\": \"../params/consistent\"}", "404", "is not one of this server's worlds"},
      {"{\"world\": 3}", "400", "world: expects a world's name"},
      {"{\"world\": \"\"}", "400", "world: expects a world's name"},
      {"{\"world\": \"wall_octarm\", \"arm\": \"planar\"}", "422", "world: wall_octarm's pressures do not fit the arm: pressures: 9 values given, this arm has 2"},
      {"{\"world\": \"wall_octarm\", \"params\": {\"p_max\": 400}}", "422", "world: wall_octarm's pressures do not fit the arm: p_3_2"},
      {"{\"world\": \"wall_planar\", \"params\": {\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0], \"normal\": [-1, 0, 0]}]}}", "400", "obstacle 1 overlaps the arm's straight rest state by 19 mm (module 1)"},
  };
  for (size_t i = 0; i < sizeof bodies / sizeof bodies[0]; i++) {
    const long want = atol(bodies[i][1]);
    const long st = http("POST", "/api/sessions", bodies[i][0]);
    if (st != want || !strstr(body.data, bodies[i][2])) fprintf(stderr, "  %s: %ld %s\n", bodies[i][0], st, body.data);
    CHECK(st == want && strstr(body.data, bodies[i][2]));
    CHECK(want == 400 && i == 6 ? refused(st, want, "obstacles") : refused(st, want, "world"));
    CHECK(count_sessions() == before);
  }
}

/* POST .../obstacles: the whole list in place from then on, in the state (`obstacles`;
 * `model.obstacles` stays the document's); the arm stops at the moved wall; refused
 * bodies (400) and obstacles over the arm (422, naming the obstacle and the depth)
 * change nothing */
static void test_session_obstacles(void) {
  char a[17], path[128], got[2048];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", "{\"world\": \"wall_planar\"}") == 201);
  id_of(a);
  snprintf(path, sizeof path, "/api/sessions/%s/obstacles", a);
  CHECK(http("POST", path, "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.04, 0, 0], \"normal\": [-2, 0, 0]}]}") == 200);
  key_json(body.data, "obstacles", got, sizeof got); /* the normal normalised */
  CHECK(!strcmp(got, "[{\"type\":\"plane\",\"point\":[0.04,0,0],\"normal\":[-1,0,0]}]"));
  CHECK(strstr(body.data, "\"obstacles\":[{\"type\":\"plane\",\"point\":[0.05,0,0],\"normal\":[-1,0,0]}]}")); /* model's */
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", a);
  CHECK(http("POST", path, "{\"p1\": 448, \"p2\": 101.325}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", a);
  CHECK(http("POST", path, NULL) == 200);
  CHECK(num(body.data, "contact_count") >= 1 && fabs(num(body.data, "tip_x") - (0.04 - 0.01905)) < 5e-4);
  /* refused: nothing changed */
  char *before = inputs_now(a);
  CHECK(before && strstr(before, "0.04"));
  snprintf(path, sizeof path, "/api/sessions/%s/obstacles", a);
  char many[4096] = "{\"obstacles\": [";
  for (int i = 0; i < 17; i++)
    snprintf(many + strlen(many), sizeof many - strlen(many), "%s{\"type\": \"sphere\", \"center\": [1, %d, 0], \"radius\": 0.1}",
             i ? ", " : "", i);
  strncat(many, "]}", sizeof many - strlen(many) - 1);
  static const char *const plane = "{\"type\": \"plane\", \"point\": [0.04, 0, 0], \"normal\": [-1, 0, 0]}";
  char over2[512], wrong[][160] = {
      "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0, 0, 0], \"normal\": [-1, 0, 0]}]}",
      "{\"obstacles\": [{\"type\": \"sphere\", \"center\": [0.2, 0, 0.3], \"radius\": 0}]}",
      "{\"obstacles\": [{\"type\": \"capsule\", \"a\": [0.2, 0, 0.3], \"b\": [0.2, 0.1, 0.3], \"radius\": -0.01}]}",
      "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.2, 0, 0], \"normal\": [0, 0, 0]}]}",
      "{\"obstacles\": [{\"type\": \"sphere\", \"center\": [0.2, 0, 1e999], \"radius\": 0.01}]}",
      "{\"obstacles\": [{\"type\": \"sphere\", \"center\": [0.2, 0, 0.3]}]}",
      "{\"obstacles\": [{\"type\": \"cube\", \"center\": [0.2, 0, 0.3], \"radius\": 1}]}",
      "{\"obstacles\": 3}",
      "{\"obstacle\": []}",
      "{\"obstacles\": [",
  };
  snprintf(over2, sizeof over2, "{\"obstacles\": [%s, {\"type\": \"sphere\", \"center\": [0, 0, 0.1], \"radius\": 0.01}]}", plane);
  const struct { const char *body; long status; const char *field, *says; } cases[] = {
      {wrong[0], 422, "obstacles", "obstacle 1 overlaps the arm by "}, /* by D mm (module K): the depth */
      {over2, 422, "obstacles", "obstacle 2 overlaps the arm by "},
      {wrong[1], 400, "obstacles", "obstacles[1].radius: expects a radius in (0, 100] m"},
      {wrong[2], 400, "obstacles", "obstacles[1].radius: expects a radius in (0, 100] m"},
      {wrong[3], 400, "obstacles", "obstacles[1].normal: is zero"},
      {wrong[4], 400, "obstacles[1].center", "obstacles[1].center[2]: not a finite number"},
      {wrong[5], 400, "obstacles", "obstacles[1].radius: missing"},
      {wrong[6], 400, "obstacles", "obstacles[1].type: expects \\\"plane\\\", \\\"sphere\\\" or \\\"capsule\\\""},
      {many, 400, "obstacles", "obstacles: 17 given, at most 16"},
      {wrong[7], 400, "obstacles", "obstacles: expects a list of"},
      {wrong[8], 400, "body", "body: expects {\\\"obstacles\\\""},
      {wrong[9], 400, "body", "malformed JSON"},
      {"", 400, "body", "body: expects {\\\"obstacles\\\""},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    const long st = http("POST", path, cases[i].body);
    if (!refused(st, cases[i].status, cases[i].field) || !strstr(body.data, cases[i].says))
      fprintf(stderr, "  %.80s: %ld %s\n", cases[i].body, st, body.data);
    CHECK(refused(st, cases[i].status, cases[i].field) && strstr(body.data, cases[i].says));
    CHECK(cases[i].status != 422 || (strstr(body.data, " mm (module ") && atof(strstr(body.data, " by ") + 4) > 0));
    char *after = inputs_now(a);
    const int same = after && !strcmp(before, after);
    if (!same) fprintf(stderr, "  %.80s changed the session:\n  before %s\n  after  %s\n", cases[i].body, before, after);
    free(after);
    CHECK(same);
  }
  free(before);
  CHECK(http("GET", path, NULL) == 405);
  CHECK(http("POST", "/api/sessions/0123456789abcdef/obstacles", "{\"obstacles\": []}") == 404);
  /* [] takes them away: the contacts' keys stay (the arm's document has obstacles), none touch */
  CHECK(http("POST", path, "{\"obstacles\": []}") == 200 && strstr(body.data, "\"obstacles\":[],") &&
        strstr(body.data, "\"contact_count\":0,"));
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
  /* a session of no world given obstacles: its contacts in the state, the arm stopped */
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(a);
  CHECK(!strstr(body.data, "\"contact_count\"") && strstr(body.data, "\"obstacles\":[],"));
  snprintf(path, sizeof path, "/api/sessions/%s/obstacles", a);
  CHECK(http("POST", path, "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.05, 0, 0], \"normal\": [-1, 0, 0]}]}") == 200);
  CHECK(strstr(body.data, "\"contact_count\":0,") && strstr(body.data, "\"model\":") && strstr(body.data, "\"obstacles\":[]}"));
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", a);
  CHECK(http("POST", path, "{\"p1\": 448, \"p2\": 101.325}") == 200);
  double tip_x = 0;
  int touching = 0;
  for (int k = 0; k < 60 && !touching; k++) { /* live, in real time: up to 6 s */
    struct timespec ts = {0, 100000000L};
    nanosleep(&ts, NULL);
    snprintf(path, sizeof path, "/api/sessions/%s", a);
    CHECK(http("GET", path, NULL) == 200);
    touching = num(body.data, "contact_count") >= 1;
    tip_x = num(body.data, "tip_x");
  }
  CHECK(touching && tip_x < 0.05 - 0.01905 + 2e-3);
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* reset keeps the session's obstacles (as it keeps its pressures and loads), and is
 * refused (422, nothing changed) when the straight arm would overlap one */
static void test_reset_keeps_obstacles(void) {
  char a[17], path[128], got[1024];
  CHECK(server());
  CHECK(http("POST", "/api/sessions", "{\"world\": \"wall_planar\"}") == 201);
  id_of(a);
  snprintf(path, sizeof path, "/api/sessions/%s/obstacles", a);
  const char *moved = "[{\"type\":\"plane\",\"point\":[0.04,0,0],\"normal\":[-1,0,0]}]";
  CHECK(http("POST", path, "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.04, 0, 0], \"normal\": [-1, 0, 0]}]}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", a);
  CHECK(http("POST", path, "{\"p1\": 101.325, \"p2\": 448}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", a);
  CHECK(http("POST", path, NULL) == 200 && num(body.data, "tip_x") < -0.05);
  snprintf(path, sizeof path, "/api/sessions/%s/reset", a);
  CHECK(http("POST", path, NULL) == 200 && num(body.data, "t") < 0.2);
  key_json(body.data, "obstacles", got, sizeof got);
  CHECK(!strcmp(got, moved) && strstr(body.data, "\"p2\":448"));
  /* bent away (toward -x), a sphere where the straight arm would be: accepted now, and
   * reset is refused while it is there */
  snprintf(path, sizeof path, "/api/sessions/%s/equilibrium", a);
  CHECK(http("POST", path, NULL) == 200 && num(body.data, "tip_x") < -0.05);
  snprintf(path, sizeof path, "/api/sessions/%s/obstacles", a);
  CHECK(http("POST", path, "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.04, 0, 0], \"normal\": [-1, 0, 0]}, "
                           "{\"type\": \"sphere\", \"center\": [0.03, 0, 0.3], \"radius\": 0.02}]}") == 200);
  char *before = inputs_now(a);
  const double t_before = num(body.data, "t");
  snprintf(path, sizeof path, "/api/sessions/%s/reset", a);
  CHECK(refused(http("POST", path, NULL), 422, "obstacles") &&
        strstr(body.data, "reset: obstacle 2 overlaps the arm's straight rest state by"));
  char *after = inputs_now(a);
  CHECK(before && after && !strcmp(before, after) && num(body.data, "t") >= t_before);
  free(before);
  free(after);
  /* moved away, reset goes */
  snprintf(path, sizeof path, "/api/sessions/%s/obstacles", a);
  CHECK(http("POST", path, "{\"obstacles\": [{\"type\": \"plane\", \"point\": [0.04, 0, 0], \"normal\": [-1, 0, 0]}]}") == 200);
  snprintf(path, sizeof path, "/api/sessions/%s/reset", a);
  CHECK(http("POST", path, NULL) == 200 && num(body.data, "t") < 0.2);
  key_json(body.data, "obstacles", got, sizeof got);
  CHECK(!strcmp(got, moved));
  snprintf(path, sizeof path, "/api/sessions/%s", a);
  CHECK(http("DELETE", path, NULL) == 204);
}

static void test_spatial_server(void) {
  pid_t pid = own_server("--arm", "octarm");
  CHECK(pid > 0 && base[0]);
  CHECK(refused(http("GET", "/api/validation", NULL), 409, "arm"));
  CHECK(strstr(body.data, "two pressures") && strstr(body.data, "has 9"));
  CHECK(alive());
  CHECK(http("GET", "/api/params", NULL) == 200 && strstr(body.data, "\"arm\":\t\"octarm\""));
  CHECK(http("POST", "/api/sessions", NULL) == 201 && strstr(body.data, "\"arm\":\"octarm\"") &&
        strstr(body.data, "\"pressures\":[101.325,101.325,101.325,101.325,101.325,101.325,101.325,101.325,101.325]"));
  CHECK(own_server_stop(pid));
}

/* The state document is printed by the server's own printer (documents.c), not cJSON's:
 * its text is cJSON_PrintUnformatted's of the same tree, byte for byte (a parse and a
 * print of it give it back), for every kind of arm, bent, among obstacles */
static void test_state_document_is_cjsons_text(void) {
  CHECK(server());
  static const char *const bodies[] = {NULL, "{\"arm\": \"octarm\"}", "{\"arm\": \"section\"}", "{\"world\": \"wall_octarm\"}", "{\"world\": \"ball_planar\"}"};
  static const char *const pressures[] = {"{\"p1\": 300, \"p2\": 120}",
                                          "{\"pressures\": [448.15, 101.325, 101.325, 200, 101.325, 101.325, 101.325, 300, 101.325]}",
                                          NULL, NULL, NULL};
  for (int i = 0; i < 5; i++) {
    char id[17], path[96];
    CHECK(http("POST", "/api/sessions", bodies[i]) == 201);
    id_of(id);
    if (pressures[i]) {
      snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
      CHECK(http("POST", path, pressures[i]) == 200);
    }
    usleep(300000);
    snprintf(path, sizeof path, "/api/sessions/%s", id);
    for (int k = 0; k < 3; k++, usleep(50000)) {
      CHECK(http("GET", path, NULL) == 200);
      cJSON *tree = cJSON_Parse(body.data);
      char *again = tree ? cJSON_PrintUnformatted(tree) : NULL;
      if (!again || strcmp(again, body.data))
        fprintf(stderr, "  %s: the server's %.200s\n  cJSON's %.200s\n", bodies[i] ? bodies[i] : "planar", body.data,
                again ? again : "(none)");
      CHECK(again && !strcmp(again, body.data));
      cJSON_free(again);
      cJSON_Delete(tree);
    }
    CHECK(http("DELETE", path, NULL) == 204);
  }
}

/* --- the simulation pool (--sim-threads) --- */

/* `armsim serve --port 0 --quiet ARG VALUE` that must refuse to start: its exit code
 * (-1 if it was still running after 5 s, then killed), stdout and stderr in out */
static int serve_refused(const char *arg, const char *value, char *out, size_t out_sz) {
  int fds[2];
  if (pipe(fds)) return -1;
  pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    dup2(fds[1], 2);
    close(fds[0]);
    execl(harness_armsim, harness_armsim, "serve", "--port", "0", "--quiet", arg, value, (char *)NULL);
    _exit(127);
  }
  close(fds[1]);
  int wst = 0, exited = 0;
  for (int k = 0; k < 100 && !exited; k++) {
    exited = waitpid(pid, &wst, WNOHANG) == pid;
    if (!exited) usleep(50000);
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, &wst, 0);
  }
  ssize_t n = read(fds[0], out, out_sz - 1);
  out[n > 0 ? n : 0] = '\0';
  close(fds[0]);
  return exited && WIFEXITED(wst) ? WEXITSTATUS(wst) : -1;
}

/* --sim-threads outside 1..64 (or not a number) is refused in one line naming the
 * option and its range, and nothing listens */
static void test_sim_threads_refused(void) {
  static const char *const bad[] = {"0", "65", "-1", "two", ""};
  char out[1024];
  for (int i = 0; i < 5; i++) {
    char want[96];
    snprintf(want, sizeof want, "armsim serve: --sim-threads: '%s' is not a number in [1, 64] threads\n", bad[i]);
    CHECK(serve_refused("--sim-threads", bad[i], out, sizeof out) == 2);
    if (strcmp(out, want)) fprintf(stderr, "  --sim-threads %s said: '%s'\n", bad[i], out);
    CHECK(!strcmp(out, want)); /* that line only: no "listening on" */
  }
  CHECK(serve_refused("--sim-threads", "1.5", out, sizeof out) == 2);
  CHECK(!strcmp(out, "armsim serve: --sim-threads: 1.5 is not a whole number in [1, 64]\n"));
}

/* the seq of session id on the server in base, -1 without an answer */
static long seq_of(const char *id) {
  char path[64];
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  return http("GET", path, NULL) == 200 ? (long)num(body.data, "seq") : -1;
}

/* with two tick workers every session ticks, each at the display rate */
static void test_sim_threads_all_tick(void) {
  pid_t pid = own_server("--sim-threads", "2");
  CHECK(pid > 0 && base[0]);
  enum { N = 6 };
  char ids[N][17];
  long before[N];
  for (int k = 0; k < N; k++) {
    CHECK(http("POST", "/api/sessions", k % 2 ? "{\"arm\": \"octarm\"}" : NULL) == 201);
    id_of(ids[k]);
  }
  for (int k = 0; k < N; k++) CHECK((before[k] = seq_of(ids[k])) > 0);
  usleep(700000);
  for (int k = 0; k < N; k++) {
    const long moved = seq_of(ids[k]) - before[k];
    if (moved < 5) fprintf(stderr, "  session %d: %ld ticks in 0.7 s\n", k, moved);
    CHECK(moved >= 5); /* 21 at 30 Hz; 5 on a machine busy elsewhere */
  }
  CHECK(own_server_stop(pid));
}

/* POST .../inverse on its own connection, from a thread */
typedef struct {
  char url[256];
  const char *body;
  long status;
  Buf answer;
  volatile int done;
  double seconds;
} InverseCall;

static void *inverse_call(void *arg) {
  InverseCall *c = arg;
  CURL *h = curl_easy_init();
  struct curl_slist *json = curl_slist_append(NULL, "Content-Type: application/json");
  curl_easy_setopt(h, CURLOPT_URL, c->url);
  curl_easy_setopt(h, CURLOPT_POSTFIELDS, c->body);
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, json);
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, buf_collect);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &c->answer);
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, 60000L);
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  c->status = curl_easy_perform(h) == CURLE_OK ? 0 : -1;
  clock_gettime(CLOCK_MONOTONIC, &t1);
  c->seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
  if (c->status == 0) curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &c->status);
  curl_slist_free_all(json);
  curl_easy_cleanup(h);
  c->done = 1;
  return NULL;
}

/* A slow inverse in session A (Octarm VI of 5 modules a section, a tip out of reach:
 * about a second and a half here) leaves session B ticking meanwhile, with one tick worker as
 * with two: the inverse runs on a worker of its own, holding nothing a tick needs. The
 * check is that B kept ticking (a few ticks while A solved), not its rate: it holds
 * with the other core busy. */
static void test_inverse_leaves_other_sessions_ticking(void) {
  static const char *const threads[] = {"1", "2"};
  for (int r = 0; r < 2; r++) {
    pid_t pid = own_server("--sim-threads", threads[r]);
    CHECK(pid > 0 && base[0]);
    char a[17], b[17];
    CHECK(http("POST", "/api/sessions", "{\"arm\": \"octarm\", \"modules\": 5}") == 201);
    id_of(a);
    CHECK(http("POST", "/api/sessions", NULL) == 201);
    id_of(b);
    InverseCall call = {.body = "{\"tip\": [0.3, -0.2, 0.9]}"};
    snprintf(call.url, sizeof call.url, "%s/api/sessions/%s/inverse", base, a);
    pthread_t th;
    CHECK(pthread_create(&th, NULL, inverse_call, &call) == 0);
    usleep(100000); /* the inverse under way */
    const long first = seq_of(b);
    long last = first;
    int polls = 0;
    double slowest = 0; /* s, the longest poll: an inverse on an HTTP thread holds the polls that thread takes */
    while (!call.done) {
      usleep(100000);
      struct timespec t0, t1;
      clock_gettime(CLOCK_MONOTONIC, &t0);
      const long now = seq_of(b);
      clock_gettime(CLOCK_MONOTONIC, &t1);
      if (!call.done) { /* a poll answered while A still solved */
        last = now;
        polls++;
        const double took = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
        if (took > slowest) slowest = took;
      }
    }
    pthread_join(th, NULL);
    printf("  --sim-threads %s: the inverse took %.2f s; session B ticked %ld times over %d polls during it\n",
           threads[r], call.seconds, last - first, polls);
    CHECK(call.status == 200 && call.answer.data && strstr(call.answer.data, "\"reachable\":"));
    CHECK(call.seconds > 0.3 && polls >= 2); /* slow enough to say something */
    CHECK(first > 0 && last - first >= 3);
    /* every poll answered at once, not after the solve: half the solve's time is for a
     * loaded machine (a poll takes a millisecond) */
    CHECK(slowest < 0.5 * call.seconds);
    free(call.answer.data);
    /* and then the other session's own inverse answers too */
    char path[64];
    snprintf(path, sizeof path, "/api/sessions/%s/inverse", b);
    CHECK(http("POST", path, "{\"tip\": [0.05, 0.1, 0.4]}") == 200 && strstr(body.data, "\"reachable\":false"));
    CHECK(own_server_stop(pid));
  }
}


/* the stream's events that carry both pressure lists, and of them those following */
typedef struct { Buf raw; int events, both, following; } CmdStream;
static size_t on_cmd_stream(char *p, size_t sz, size_t n, void *ud) {
  CmdStream *s = ud;
  if (buf_collect(p, sz, n, &s->raw) != sz * n) return 0;
  static char ev[1 << 16];
  while (sse_take(&s->raw, ev, sizeof ev)) {
    if (strncmp(ev, "data: ", 6)) continue;
    s->events++;
    s->both += strstr(ev, "\"pressures\":[") && strstr(ev, "\"pressures_cmd\":[") != NULL;
    s->following += strstr(ev, "\"follow\":{\"active\":true") != NULL;
  }
  return sz * n;
}

/* "pressures" (the chambers') and "pressures_cmd" (the commands) in the state wherever
 * it is written: GET, the answers of POSTs, the event stream (following, too). Under the
 * ideal supply the two are equal; under supply valve the command is what was posted and
 * the chambers are within [p_min, p_max], not above the command while they fill (at
 * p_atm where this build has no valve model) */
static void test_state_pressures_and_commands(void) {
  CHECK(server());
  char id[17], path[128], a[256], b[256];
  CHECK(http("POST", "/api/sessions", NULL) == 201);
  id_of(id);
  key_json(body.data, "pressures", a, sizeof a);
  key_json(body.data, "pressures_cmd", b, sizeof b);
  CHECK(!strcmp(a, "[101.325,101.325]") && !strcmp(b, a));
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"p1\": 300, \"p2\": 120}") == 200);
  key_json(body.data, "pressures", a, sizeof a);
  key_json(body.data, "pressures_cmd", b, sizeof b);
  CHECK(!strcmp(a, "[300,120]") && !strcmp(b, "[300,120]"));
  snprintf(path, sizeof path, "/api/sessions/%s/follow", id);
  CHECK(http("POST", path, "{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.015, \"period\": 6}}") == 200);
  char url[256];
  snprintf(url, sizeof url, "%s/api/sessions/%s/events", base, id);
  CmdStream cs = {0};
  CURL *c = curl_easy_init();
  buf_collect("", 0, 0, &cs.raw);
  curl_easy_setopt(c, CURLOPT_URL, url);
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_cmd_stream);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &cs);
  curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, 700L);
  curl_easy_perform(c);
  curl_easy_cleanup(c);
  free(cs.raw.data);
  printf("  the stream: %d events, %d with both lists, %d following\n", cs.events, cs.both, cs.following);
  CHECK(cs.events >= 5 && cs.both == cs.events && cs.following == cs.events);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
  /* supply valve */
  CHECK(http("POST", "/api/sessions", "{\"params\": {\"supply\": \"valve\"}}") == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", path, "{\"p1\": 400, \"p2\": 101.325}") == 200);
  usleep(300000);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("GET", path, NULL) == 200);
  key_json(body.data, "pressures_cmd", b, sizeof b);
  double pc[2] = {0}, pch[2] = {0};
  CHECK(!strcmp(b, "[400,101.325]") && pressure_list(body.data, pch, 2) == 2);
  printf("  supply valve: the command [400, 101.325] kPa, the chambers [%.2f, %.2f] kPa after 0.3 s\n", pch[0], pch[1]);
  pc[0] = 400, pc[1] = 101.325;
  for (int i = 0; i < 2; i++) CHECK(pch[i] >= 101.325 - 1e-9 && pch[i] <= pc[i] + 1.0);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* --- follow: the tip along a circle or a path --- */

/* session id's state, parsed (NULL if it does not answer) */
static cJSON *state_json(const char *id) {
  char path[64];
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  return http("GET", path, NULL) == 200 ? cJSON_Parse(body.data) : NULL;
}

static double jnum(const cJSON *o, const char *key) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
  return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static int jvec(const cJSON *o, const char *key, double *v, int n) {
  const cJSON *a = cJSON_GetObjectItemCaseSensitive(o, key);
  if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != n) return 0;
  int i = 0;
  for (const cJSON *x = a->child; x; x = x->next) v[i++] = x->valuedouble;
  return 1;
}

/* Follow a circle on an arm for want_s simulated seconds, polled every 100 ms of wall
 * time: each target on the circle, where its time puts it; then the RMS error of the
 * last second below bound_m; other sessions untouched; DELETE stops it. */
static void follow_circle_on(const char *session_body, const double *c, double r, double period, const double *n,
                             double want_s, double settle_s, double bound_m) {
  char id[17], other[17], path[96], req[320];
  CHECK(http("POST", "/api/sessions", session_body) == 201);
  id_of(id);
  CHECK(http("POST", "/api/sessions", session_body) == 201);
  id_of(other);
  char *other_before = inputs_now(other);
  CHECK(other_before != NULL);
  snprintf(req, sizeof req, "{\"circle\": {\"center\": [%g, %g, %g], \"radius\": %g, \"period\": %g, \"normal\": [%g, %g, %g]}}",
           c[0], c[1], c[2], r, period, n[0], n[1], n[2]);
  snprintf(path, sizeof path, "/api/sessions/%s/follow", id);
  CHECK(http("POST", path, req) == 200 && strstr(body.data, "\"active\":true") && strstr(body.data, "\"kind\":\"circle\""));
  cJSON *answer = cJSON_Parse(body.data);
  const cJSON *rows = cJSON_GetObjectItemCaseSensitive(answer, "path");
  CHECK(cJSON_GetArraySize(rows) == 97);
  /* u: the direction of the circle's first point (t = 0) from its centre */
  double u[3] = {0}, row0[4] = {0};
  for (int i = 0; rows && i < 4; i++) row0[i] = cJSON_GetArrayItem(rows->child, i)->valuedouble;
  for (int i = 0; i < 3; i++) u[i] = (row0[1 + i] - c[i]) / r;
  CHECK(row0[0] == 0 && fabs(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] - 1) < 1e-9);
  cJSON_Delete(answer);
  CHECK(http("GET", path, NULL) == 200 && strstr(body.data, "\"path\":[[0,"));
  double ft = 0, rms = NAN, err = NAN, angle_off = 0, radius_off = 0, plane_off = 0;
  int polls = 0, moved = 0;
  double first_target[3] = {NAN, NAN, NAN};
  const double t_wall0 = wall();
  while (ft < want_s && wall() - t_wall0 < 120) {
    usleep(100000);
    cJSON *st = state_json(id);
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(st, "follow");
    double target[3];
    if (!st || !cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(f, "active")) || !jvec(f, "target", target, 3)) {
      cJSON_Delete(st);
      CHECK(!"the follow is active, with a target");
      break;
    }
    ft = jnum(f, "t");
    rms = jnum(f, "rms_error_m");
    err = jnum(f, "error_m");
    const double ticks = jnum(f, "ticks");
    double d[3] = {target[0] - c[0], target[1] - c[1], target[2] - c[2]};
    const double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (ticks > 0) {
      if (isnan(first_target[0])) memcpy(first_target, target, sizeof target);
      moved |= fabs(target[0] - first_target[0]) + fabs(target[1] - first_target[1]) + fabs(target[2] - first_target[2]) > 0.5 * r;
      /* on the circle (the knots' chords: 0.1 s of path apart), in its plane */
      if (fabs(dist - r) > radius_off) radius_off = fabs(dist - r);
      const double dn = fabs(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (dn > plane_off) plane_off = dn;
      /* at its time's angle: the target is the last tick's (1/50 s at most before t) */
      const double cosang = (d[0] * u[0] + d[1] * u[1] + d[2] * u[2]) / dist;
      const double want = fmod(2 * M_PI * ft / period, 2 * M_PI);
      const double got = acos(fmax(-1, fmin(1, cosang)));
      const double w = want > M_PI ? 2 * M_PI - want : want; /* the angle from u, unsigned */
      if (fabs(got - w) > angle_off) angle_off = fabs(got - w);
    }
    polls++;
    cJSON_Delete(st);
  }
  printf("  %s: after %.2f s of following, error %.2f mm, RMS of the last second %.2f mm (bound %.1f mm); targets "
         "off the circle by %.3f mm at most, off its plane %.3f mm, off their time's angle %.3f rad (%d polls)\n",
         session_body, ft, 1e3 * err, 1e3 * rms, 1e3 * bound_m, 1e3 * radius_off, 1e3 * plane_off, angle_off, polls);
  CHECK(ft >= want_s && ft >= settle_s);
  CHECK(moved && radius_off < 0.01 * r && plane_off < 1e-9 && angle_off < 0.06);
  CHECK(rms < bound_m && err < 2 * bound_m);
  /* the other session: its inputs as they were, not following */
  char *other_after = inputs_now(other);
  CHECK(other_after && !strcmp(other_before, other_after) && strstr(body.data, "\"follow\":{\"active\":false"));
  free(other_before);
  free(other_after);
  /* DELETE stops it: inactive, and the commands then stay where the last tick put them */
  CHECK(http("DELETE", path, NULL) == 200 && strstr(body.data, "\"follow\":{\"active\":false,\"stopped\":null}"));
  double p0[ARM_MAX_PRESSURES], p1[ARM_MAX_PRESSURES];
  cJSON *st = cJSON_Parse(body.data);
  const int np = cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(st, "pressures_cmd"));
  CHECK(np >= 2 && jvec(st, "pressures_cmd", p0, np));
  cJSON_Delete(st);
  usleep(400000);
  st = state_json(id);
  CHECK(st && jvec(st, "pressures_cmd", p1, np) && !memcmp(p0, p1, sizeof(double) * (size_t)np));
  cJSON_Delete(st);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
  snprintf(path, sizeof path, "/api/sessions/%s", other);
  CHECK(http("DELETE", path, NULL) == 204);
}

/* The bounds: the controller's RMS error over the last second, measured on a quiet
 * machine and on one with both cores busy (the follow runs on simulated time, so the
 * load changes the wall time, not the error). The planar arm's circle of 15 mm in its
 * reach (the tip's crescent from z 0.407 m straight at p_atm to 0.474 m at p_max, |x| up
 * to 74 mm): 0.8 to 2.6 mm from 2 s on; 6 mm is twice the worst, where an arm that did
 * not follow stays 36 to 51 mm off. Octarm VI's circle of 25 mm 13 cm below its hanging
 * tip: 2.9 mm at 3.3 s, 0.4 to 1.3 mm from 4 s on; 5 mm, where one that did not follow
 * stays 13 cm off. */
static void test_follow_circle(void) {
  CHECK(server());
  const double c2[3] = {0, 0, 0.445}, n2[3] = {0, 1, 0};
  follow_circle_on("{\"arm\": \"planar\"}", c2, 0.015, 6, n2, 5, 3, 0.006);
  const double c3[3] = {0, 0, 1.36}, n3[3] = {0, 0, 1};
  follow_circle_on("{\"arm\": \"octarm\"}", c3, 0.025, 10, n3, 6, 5, 0.005);
}

/* Refused follow requests: the status, the field, and nothing changed (the inputs, the
 * commands, the follow); a pressure request stops following; a circle out of reach
 * saturates the commands, the error shown large, nothing failing */
static void test_follow_refused(void) {
  CHECK(server());
  char id[17], path[96];
  CHECK(http("POST", "/api/sessions", "{\"arm\": \"planar\"}") == 201);
  id_of(id);
  snprintf(path, sizeof path, "/api/sessions/%s/follow", id);
  static const struct { const char *body; long status; const char *field; } bad[] = {
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0, \"period\": 6}}", 422, "circle.radius"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": -0.01, \"period\": 6}}", 422, "circle.radius"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 3, \"period\": 6}}", 422, "circle.radius"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": 0}}", 422, "circle.period"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": -2}}", 422, "circle.period"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": 1e9}}", 422, "circle.period"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": \"6\"}}", 400, "circle.period"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01}}", 400, "circle.period"},
      {"{\"circle\": {\"center\": [0, 0], \"radius\": 0.01, \"period\": 6}}", 400, "circle.center"},
      {"{\"circle\": {\"center\": [0, 0.1, 0.445], \"radius\": 0.01, \"period\": 6}}", 422, "circle.center"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": 6, \"normal\": [1, 0, 0]}}", 422, "circle.normal"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": 6, \"normal\": [0, 0, 0]}}", 422, "circle.normal"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": 6, \"spin\": 1}}", 400, "circle"},
      {"{\"path\": [[0, 0, 0, 0.44]]}", 400, "path"},
      {"{\"path\": \"circle\"}", 400, "path"},
      {"{\"path\": [[0, 0, 0, 0.44], [1, 0.01, 0, 0.44, 5]]}", 400, "path[1]"},
      {"{\"path\": [[0, 0, 0, 0.44], [1, 0.01, 0, null]]}", 400, "path[1]"},
      {"{\"path\": [[0, 0, 0, 0.44], [0, 0.01, 0, 0.44]]}", 422, "path[1]"},
      {"{\"path\": [[-1, 0, 0, 0.44], [1, 0.01, 0, 0.44]]}", 422, "path[0]"},
      {"{\"path\": [[0, 0, 0.01, 0.44], [1, 0.01, 0, 0.44]]}", 422, "path[0]"},
      {"{\"path\": [[0, 0, 0, 0.44], [1, 20, 0, 0.44]]}", 422, "path[1]"},
      {"{\"path\": [[0, 0, 0, 0.44], [1, 0.01, 0, 0.44]], \"rate_hz\": 5}", 422, "rate_hz"},
      {"{\"path\": [[0, 0, 0, 0.44], [1, 0.01, 0, 0.44]], \"repeat\": 1}", 400, "repeat"},
      {"{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": 6}, \"path\": [[0, 0, 0, 0.44], [1, 0, 0, 0.44]]}", 400, "circle"},
      {"{\"line\": [0, 1]}", 400, "line"},
      {"{}", 400, "path"},
      {"{\"circle\": ", 400, "body"},
  };
  /* twice: not following, and following a circle (which the refusals leave running) */
  for (int pass = 0; pass < 2; pass++) {
    if (pass == 1)
      CHECK(http("POST", path, "{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.015, \"period\": 6}}") == 200);
    usleep(200000);
    char *before = inputs_now(id), fbefore[256];
    key_json(body.data, "follow", fbefore, sizeof fbefore);
    const double period_before = num(strstr(body.data, "\"follow\":"), "period_s");
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
      const long st = http("POST", path, bad[i].body);
      CHECK(refused(st, bad[i].status, bad[i].field) && !strchr(body.data, '\n'));
    }
    char *after = inputs_now(id), fafter[256];
    key_json(body.data, "follow", fafter, sizeof fafter);
    const double period_after = num(strstr(body.data, "\"follow\":"), "period_s");
    /* the inputs (the commands among them when not following) unchanged; the follow the same one */
    CHECK(before && after && (pass == 1 || !strcmp(before, after)));
    CHECK(pass == 0 ? !strcmp(fbefore, "{\"active\":false,\"stopped\":null}")
                    : strstr(fafter, "\"active\":true") && period_before == 6 && period_after == 6);
    if (pass == 0) {
      char pc[256];
      key_json(body.data, "pressures_cmd", pc, sizeof pc);
      CHECK(!strcmp(pc, "[101.325,101.325]"));
    }
    free(before);
    free(after);
  }
  CHECK(http("PUT", path, "{}") == 405 && strstr(headers.data, "GET, POST, DELETE"));
  CHECK(http("POST", "/api/sessions/0123456789abcdef/follow", "{\"circle\": {\"center\": [0, 0, 0.445], \"radius\": 0.01, \"period\": 6}}") == 404 &&
        strstr(body.data, "\"error\"") && strstr(body.data, "no session"));
  /* a slider move (a pressure request) stops following, its pressures the commands */
  char ppath[96];
  snprintf(ppath, sizeof ppath, "/api/sessions/%s/pressures", id);
  CHECK(http("POST", ppath, "{\"p1\": 200, \"p2\": 150}") == 200 && strstr(body.data, "\"follow\":{\"active\":false") &&
        strstr(body.data, "\"pressures_cmd\":[200,150]"));
  /* out of reach (below the tip at p_max): commands at p_max, the error large, no failure */
  CHECK(http("POST", path, "{\"circle\": {\"center\": [0, 0, 0.56], \"radius\": 0.02, \"period\": 4}}") == 200);
  double ft = 0, err = 0;
  int sat = 0;
  const double w0 = wall();
  while (ft < 2 && wall() - w0 < 60) {
    usleep(100000);
    cJSON *st = state_json(id);
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(st, "follow");
    ft = jnum(f, "t");
    err = jnum(f, "error_m");
    sat = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(f, "saturated"));
    CHECK(st && strstr(body.data, "\"status\":\"ok\""));
    cJSON_Delete(st);
    if (!st) break;
  }
  printf("  out of reach: after %.2f s the error is %.1f mm, saturated %d\n", ft, 1e3 * err, sat);
  CHECK(ft >= 2 && err > 0.05 && sat);
  /* a path, once: done past its end, the target held at its last row */
  CHECK(http("POST", path, "{\"path\": [[0, 0, 0, 0.44], [0.5, 0.01, 0, 0.445], [1, 0.02, 0, 0.45]]}") == 200 &&
        strstr(body.data, "\"repeat\":false") && strstr(body.data, "\"period_s\":0"));
  int done = 0;
  const double w1 = wall();
  while (!done && wall() - w1 < 60) {
    usleep(100000);
    cJSON *st = state_json(id);
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(st, "follow");
    double target[3] = {0};
    done = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(f, "done")) && jvec(f, "target", target, 3) &&
           fabs(target[0] - 0.02) < 1e-9 && fabs(target[2] - 0.45) < 1e-9;
    cJSON_Delete(st);
  }
  CHECK(done);
  snprintf(path, sizeof path, "/api/sessions/%s", id);
  CHECK(http("DELETE", path, NULL) == 204);
}

const TestCase server_tests[] = {
    {"server: starts on an ephemeral port, read-only routes", test_start_and_read_only_routes},
    {"server: session state advances in real time", test_session_state_and_time},
    {"server: pressures, and every error status", test_pressures_and_every_error_status},
    {"server: Octarm VI sessions: nine pressures, sections, frames", test_spatial_sessions},
    {"server: the scene documents are the renderer's", test_scene_documents_are_the_renderers},
    {"server: event stream delivers increasing t", test_events_stream},
    {"server: frame.png sizes, trajectory.csv", test_frame_and_trajectory},
    {"server: independent sessions, reset, equilibrium, delete", test_sessions_independent_reset_equilibrium_delete},
    {"server: a failing solver stays in its session", test_solver_fault_isolated},
    {"server: loads: set, in the state, kept by reset, refused ones change nothing", test_session_loads},
    {"server: a session among obstacles: its contacts in the state", test_session_contacts},
    {"server: worlds: GET /api/worlds lists data/worlds", test_worlds_list},
    {"server: a session of a world: its arm, obstacles and pressures; refused worlds make none", test_session_from_world},
    {"server: obstacles moved: in the state, the arm stops there, refused ones change nothing", test_session_obstacles},
    {"server: reset keeps the obstacles, refused while the straight arm would overlap one", test_reset_keeps_obstacles},
    {"server: slow, stuck and broken clients block no one", test_slow_and_broken_clients},
    {"server: solver stress: 1 kHz pressure changes, slack springs", test_solver_stress},
    {"server: the 17th stream on a session gets 503", test_stream_cap},
    {"server: 503 past --max-sessions", test_session_limit_503},
    {"server: SIGTERM shuts down cleanly", test_sigterm_stops_cleanly},
    {"server: idle sessions expire", test_idle_sessions_expire},
    {"server: hostile requests are refused and change nothing", test_hostile_requests_change_nothing},
    {"server: off loopback every API request needs the token", test_token_when_exposed},
    {"server: token boundaries: empty, prefix, one off, longer, case, each carrier", test_token_boundaries},
    {"server: Host boundaries: prefix, suffix, case, ports, IPv6, none", test_host_boundaries},
    {"server: --allow-host boundaries: the name in any case, this port", test_allow_host_boundaries},
    {"server: Origin boundaries: prefix, suffix, port, scheme, long Host", test_origin_boundaries},
    {"server: per-client limits leave room for others", test_client_limits},
    {"server: a server of Octarm VI: its sessions, validation refused", test_spatial_server},
    {"server: frame.png frames an arm out of its plane as it is", test_frame_fits_the_arm},
    {"server: the state document is cJSON's text of it, byte for byte", test_state_document_is_cjsons_text},
    {"server: --sim-threads outside 1..64 is refused, nothing started", test_sim_threads_refused},
    {"server: --sim-threads 2: every session ticks", test_sim_threads_all_tick},
    {"server: an inverse in one session leaves another ticking (--sim-threads 1 and 2)", test_inverse_leaves_other_sessions_ticking},
    {"server: the chambers' pressures and the commands in every state document (GET, answers, the stream; supply valve)", test_state_pressures_and_commands},
    {"server: follow a circle: the planar arm and Octarm VI, the error converges, the target on the circle", test_follow_circle},
    {"server: follow: refused requests change nothing, a pressure request stops it, out of reach saturates", test_follow_refused},
    {NULL, NULL},
};
