/* make load: a bounded load test of `armsim serve` over loopback.
 *
 * 100 sessions each streaming events, while 50 clients post random pressures (valid
 * and invalid mixed), read states and fetch frames, for LOAD_SECONDS (default 60).
 * Every answer must carry its documented status and a well-formed body, no valid
 * request may fail, no stream may end, and the server's resident memory at the end must
 * be within 10% of its value after warm-up. Prints requests served, answers by status,
 * p50/p99 latency. Exit 1 on any violation.
 *
 * Usage: build/load [build/armsim] [seconds] [clients, default 50] */
#include <curl/curl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "serve_util.h"

enum { STREAMS = 100, MAX_CLIENTS = 50, WARMUP_S = 10 };
static int CLIENTS = MAX_CLIENTS;

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* --- streams --- */

typedef struct {
  CURL *h;
  Buf buf;
  long events, malformed;
  int ended;
} Stream;

static size_t on_stream(char *p, size_t sz, size_t n, void *ud) {
  Stream *s = ud;
  if (buf_collect(p, sz, n, &s->buf) != sz * n) return 0;
  static char ev[1 << 16];
  while (sse_take(&s->buf, ev, sizeof ev)) {
    if (!strncmp(ev, "data: {", 7)) {
      size_t len = strlen(ev);
      if (ev[len - 1] != '}' || !strstr(ev, "\"seq\":")) s->malformed++;
      else s->events++;
    } else if (ev[0] != ':') {
      s->malformed++;
    }
  }
  return sz * n;
}

/* --- clients --- */

typedef enum { R_VALID, R_RANGE, R_MALFORMED, R_TYPE, R_STATE, R_FRAME, NKINDS } Kind;
static const char *const kind_names[NKINDS] = {"pressures (valid)", "pressures (out of range)",
                                               "pressures (malformed)", "pressures (wrong type)",
                                               "GET state", "GET frame.png"};
static const long expected[NKINDS] = {200, 422, 400, 400, 200, 200};

typedef struct {
  CURL *h;
  struct curl_slist *hdr;
  Buf body;
  Kind kind;
  char url[512], post[128];
  double t0;
} Client;

static char ids[STREAMS][17];
static double *lat;
static long nlat, cap_lat;
static long served, by_status[600], wrong[NKINDS], by_kind[NKINDS];
static unsigned seed = 12345;

static void start_request(Client *c, const char *base) {
  int r = rand_r(&seed) % 100;
  const char *id = ids[rand_r(&seed) % STREAMS];
  c->kind = r < 45 ? R_VALID : r < 52 ? R_RANGE : r < 57 ? R_MALFORMED : r < 60 ? R_TYPE : r < 90 ? R_STATE : R_FRAME;
  c->body.len = 0;
  curl_easy_reset(c->h);
  curl_easy_setopt(c->h, CURLOPT_WRITEFUNCTION, buf_collect);
  curl_easy_setopt(c->h, CURLOPT_WRITEDATA, &c->body);
  curl_easy_setopt(c->h, CURLOPT_TIMEOUT_MS, 10000L);
  if (c->kind <= R_TYPE) {
    snprintf(c->url, sizeof c->url, "%s/api/sessions/%.16s/pressures", base, id);
    double p1 = 101.325 + (rand_r(&seed) % 34600) / 100.0, p2 = 101.325 + (rand_r(&seed) % 34600) / 100.0;
    if (c->kind == R_VALID) snprintf(c->post, sizeof c->post, "{\"p1\": %.2f, \"p2\": %.2f}", p1, p2);
    else if (c->kind == R_RANGE) snprintf(c->post, sizeof c->post, "{\"p1\": %.2f, \"p2\": %.2f}", p1 + 500, p2);
    else if (c->kind == R_MALFORMED) snprintf(c->post, sizeof c->post, "{\"p1\": %.2f, ", p1);
    else snprintf(c->post, sizeof c->post, "{\"p1\": \"high\", \"p2\": %.2f}", p2);
    curl_easy_setopt(c->h, CURLOPT_POSTFIELDS, c->post);
    curl_easy_setopt(c->h, CURLOPT_HTTPHEADER, c->hdr);
  } else if (c->kind == R_STATE) {
    snprintf(c->url, sizeof c->url, "%s/api/sessions/%.16s", base, id);
  } else {
    snprintf(c->url, sizeof c->url, "%s/api/sessions/%.16s/frame.png?width=320&height=240", base, id);
  }
  curl_easy_setopt(c->h, CURLOPT_URL, c->url);
  c->t0 = now_s();
}

static void finish_request(Client *c, CURLcode rc) {
  long st = 0;
  if (rc == CURLE_OK) curl_easy_getinfo(c->h, CURLINFO_RESPONSE_CODE, &st);
  served++;
  by_kind[c->kind]++;
  if (st >= 0 && st < 600) by_status[st]++;
  int ok = st == expected[c->kind];
  if (ok && c->kind == R_FRAME) ok = c->body.len > 8 && !memcmp(c->body.data, "\x89PNG", 4);
  else if (ok) ok = c->body.len > 2 && c->body.data[0] == '{';
  if (ok && st >= 400) ok = strstr(c->body.data, "\"error\"") && strstr(c->body.data, "\"field\"");
  if (!ok) {
    if (wrong[c->kind]++ < 3)
      fprintf(stderr, "load: %s -> %ld (curl %d): %.200s\n", kind_names[c->kind], st, (int)rc,
              c->body.data ? c->body.data : "");
  }
  if (nlat == cap_lat) {
    cap_lat = cap_lat ? 2 * cap_lat : 65536;
    lat = realloc(lat, sizeof *lat * (size_t)cap_lat);
  }
  lat[nlat++] = now_s() - c->t0;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(int argc, char **argv) {
  const char *armsim = argc > 1 ? argv[1] : "build/armsim";
  const double seconds = argc > 2 ? atof(argv[2]) : 60;
  if (argc > 3) CLIENTS = atoi(argv[3]) < MAX_CLIENTS ? atoi(argv[3]) : MAX_CLIENTS;
  struct rlimit rl;
  if (getrlimit(RLIMIT_NOFILE, &rl) == 0) {
    rl.rlim_cur = rl.rlim_max;
    setrlimit(RLIMIT_NOFILE, &rl);
  }
  curl_global_init(CURL_GLOBAL_DEFAULT);
  char base[256];
  /* every simulated client comes from 127.0.0.1: no per-client caps */
  const char *const extra[] = {"--max-sessions", "200", "--client-max-sessions", "4096",
                               "--client-max-streams", "4096", NULL};
  pid_t pid = serve_spawn(armsim, extra, base, sizeof base);
  if (pid < 0 || !base[0]) {
    fprintf(stderr, "load: the server did not start\n");
    return 1;
  }
  CURLM *multi = curl_multi_init();
  static Stream streams[STREAMS];
  for (int i = 0; i < STREAMS; i++) {
    CURL *h = curl_easy_init();
    Buf b = {0};
    char url[512];
    snprintf(url, sizeof url, "%s/api/sessions", base);
    curl_easy_setopt(h, CURLOPT_URL, url);
    curl_easy_setopt(h, CURLOPT_POSTFIELDS, "");
    /* curl would call an empty body a form, which the server refuses (415) */
    struct curl_slist *json = curl_slist_append(NULL, "Content-Type: application/json");
    curl_easy_setopt(h, CURLOPT_HTTPHEADER, json);
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, buf_collect);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, &b);
    const char *at;
    if (curl_easy_perform(h) != CURLE_OK || !b.data || !(at = strstr(b.data, "\"id\":\""))) {
      fprintf(stderr, "load: session %d not created\n", i);
      return 1;
    }
    memcpy(ids[i], at + 6, 16);
    free(b.data);
    curl_easy_cleanup(h);
    curl_slist_free_all(json);
    streams[i].h = curl_easy_init();
    snprintf(url, sizeof url, "%s/api/sessions/%.16s/events", base, ids[i]);
    curl_easy_setopt(streams[i].h, CURLOPT_URL, url);
    curl_easy_setopt(streams[i].h, CURLOPT_WRITEFUNCTION, on_stream);
    curl_easy_setopt(streams[i].h, CURLOPT_WRITEDATA, &streams[i]);
    curl_easy_setopt(streams[i].h, CURLOPT_PRIVATE, &streams[i]);
    curl_multi_add_handle(multi, streams[i].h);
  }
  static Client clients[MAX_CLIENTS];
  for (int i = 0; i < CLIENTS; i++) {
    clients[i].h = curl_easy_init();
    clients[i].hdr = curl_slist_append(NULL, "Content-Type: application/json");
    start_request(&clients[i], base);
    curl_easy_setopt(clients[i].h, CURLOPT_PRIVATE, &clients[i]);
    curl_multi_add_handle(multi, clients[i].h);
  }
  const double t0 = now_s();
  long rss_warm = -1, served_warm = 0;
  double next_sample = 10;
  int running;
  while (now_s() - t0 < seconds) {
    curl_multi_perform(multi, &running);
    CURLMsg *msg;
    int left;
    while ((msg = curl_multi_info_read(multi, &left))) {
      if (msg->msg != CURLMSG_DONE) continue;
      void *priv;
      curl_easy_getinfo(msg->easy_handle, CURLINFO_PRIVATE, &priv);
      curl_multi_remove_handle(multi, msg->easy_handle);
      if (priv >= (void *)streams && priv < (void *)(streams + STREAMS)) {
        ((Stream *)priv)->ended = 1;
        continue;
      }
      Client *c = priv;
      finish_request(c, msg->data.result);
      start_request(c, base);
      curl_easy_setopt(c->h, CURLOPT_PRIVATE, c);
      curl_multi_add_handle(multi, c->h);
    }
    if (rss_warm < 0 && now_s() - t0 >= WARMUP_S) {
      rss_warm = proc_rss_kb(pid);
      served_warm = served;
    }
    if (now_s() - t0 >= next_sample) {  /* the RSS as it goes, for a soak's trend */
      printf("  t = %3.0f s: server RSS %ld kB, %ld requests\n", now_s() - t0, proc_rss_kb(pid), served);
      fflush(stdout);
      next_sample += 10;
    }
    curl_multi_poll(multi, NULL, 0, 20, NULL);
  }
  const double span = now_s() - t0;
  long rss_end = proc_rss_kb(pid);
  long events = 0, malformed = 0, ended = 0, bad = 0;
  for (int i = 0; i < STREAMS; i++) {
    events += streams[i].events;
    malformed += streams[i].malformed;
    ended += streams[i].ended;
  }
  for (int k = 0; k < NKINDS; k++) bad += wrong[k];
  qsort(lat, (size_t)nlat, sizeof *lat, cmp);
  printf("load: %.0f s, %d streams, %d clients against %s\n", span, STREAMS, CLIENTS, base);
  printf("  requests served %ld (%.0f/s), events streamed %ld (%.1f per stream per s)\n", served,
         served / span, events, events / (double)STREAMS / span);
  printf("  answers by status:");
  for (int st = 0; st < 600; st++)
    if (by_status[st]) printf(" %d: %ld", st, by_status[st]);
  printf("\n  by kind:");
  for (int k = 0; k < NKINDS; k++) printf(" %s %ld%s", kind_names[k], by_kind[k], k + 1 < NKINDS ? "," : "\n");
  printf("  latency p50 %.1f ms, p99 %.1f ms, max %.1f ms\n", nlat ? 1e3 * lat[nlat / 2] : 0,
         nlat ? 1e3 * lat[(long)(nlat * 0.99)] : 0, nlat ? 1e3 * lat[nlat - 1] : 0);
  printf("  server RSS %ld kB after %d s warm-up (%ld requests), %ld kB at the end (%+.1f%%)\n",
         rss_warm, WARMUP_S, served_warm, rss_end, 100.0 * (rss_end - rss_warm) / rss_warm);
  printf("  wrong answers %ld, malformed events %ld, streams ended early %ld\n", bad, malformed, ended);
  int fail = bad || malformed || ended || rss_end > 1.10 * rss_warm || rss_warm <= 0;
  kill(pid, SIGTERM);
  int wst;
  waitpid(pid, &wst, 0);
  if (!WIFEXITED(wst) || WEXITSTATUS(wst) != 0) {
    printf("  the server did not exit cleanly\n");
    fail = 1;
  }
  printf("load: %s\n", fail ? "FAILED" : "passed");
  return fail;
}
