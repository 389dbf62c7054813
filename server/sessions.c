/* ArmSession table and its pool of simulation threads. */
#define _GNU_SOURCE
#include "sessions.h"

#include "model/analysis.h"
#include "render/scene.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "documents.h"
#include "model/control.h"
#include "model/equilibrium.h"
#include "model/params_io.h"
#include "model/trajectory.h"

#define ERR(...) arm_fail(err, "", __VA_ARGS__)
#define DEG (180.0 / M_PI)

/* A follow in progress: its controller, the path as asked, and the error's record */
#define FOLLOW_WINDOW 1024 /* ticks of the RMS's last simulated second at most */
typedef struct Follow {
  ArmController *ctl;
  ArmFollowSpec spec;
  double t0;                 /* s, the session's time at the start */
  double next;               /* s, the session's time of the next controller tick */
  double target[3], error, tip[3];
  int saturated, done, ticked;
  long ticks;
  /* the errors of the last second of simulated time: a ring of (t, e^2) */
  double ring_t[FOLLOW_WINDOW], ring_e2[FOLLOW_WINDOW];
  int ring_head, ring_len;
} Follow;

struct ArmSession {
  char id[17];
  char client[ARM_CLIENT_SZ];  /* the address that made it */
  ArmSessionTable *table;
  ArmModel *m;
  ArmData *d;
  pthread_mutex_t lock;
  int refs;                  /* guarded by the table's lock, as are streams, last_access */
  int dead;                  /* removed from the table: streams end */
  int streams;
  double last_access;        /* s, monotonic */
  long seq;
  char *json;                /* the latest state's document, once built */
  int dirty;                 /* the state moved on since json was built */
  size_t json_len;
  ArmWaiter *waiters;
  double rtf, lag;           /* solver health */
  double last_kick;          /* s, when idle streams were last woken for a heartbeat */
  ArmScene *scene;           /* the renderer's primitives of the latest state, for the page */
  Follow *follow;            /* NULL: not following */
  long follow_gen;           /* follow requests and stops counted: a stale preparation installs nothing */
  char follow_error[ARM_ERR_SZ]; /* why the last follow stopped by itself ("" if it did not) */
  /* history ring: rows of the simulate CSV */
  double *ring;
  int ring_cap, ring_len, ring_head, row_len;
};

struct ArmSessionTable {
  ArmSessionConfig cfg;
  pthread_mutex_t lock;
  ArmSession **slots;
  int count;
  /* the pool: cfg.sim_threads tick workers (the first paces the ticks), then as many
   * job workers for the inverse statics */
  pthread_t threads[2 * ARM_SIM_THREADS_MAX];
  int nthreads;              /* started */
  int running, stop;
  pthread_mutex_t stop_lock; /* guards stop and the tick in hand below */
  pthread_cond_t stop_cond;  /* the pacer's wait for the next tick (monotonic clock) */
  pthread_cond_t tick_go;    /* a new tick is handed out, or stop */
  pthread_cond_t tick_done;  /* the last worker left the tick */
  long tick_gen;             /* ticks handed out */
  int tick_busy;             /* workers not yet done with the tick in hand */
  ArmSession **batch;        /* the tick in hand: its sessions (referenced), their count */
  int batch_n;
  double tick_now, tick_dt, tick_budget;
  atomic_int next;           /* the next index of batch to take */
  /* inverse jobs, first in first out */
  pthread_mutex_t job_lock;
  pthread_cond_t job_cond;
  ArmInverseJob *job_head, *job_tail;
  int jobs_queued, job_open, job_stop; /* open: the workers run (start to stop) */
  /* event streams per client address (under lock) */
  struct { char addr[ARM_CLIENT_SZ]; int streams; } clients[256];
};

ArmSessionTable *arm_sessions_create(const ArmSessionConfig *cfg) {
  ArmSessionTable *t = calloc(1, sizeof *t);
  if (!t) return NULL;
  t->cfg = *cfg;
  t->slots = calloc((size_t)cfg->max_sessions, sizeof *t->slots);
  if (!t->slots) {
    free(t);
    return NULL;
  }
  t->batch = calloc((size_t)cfg->max_sessions, sizeof *t->batch);
  if (!t->batch) {
    free(t->slots);
    free(t);
    return NULL;
  }
  if (t->cfg.sim_threads < 1) t->cfg.sim_threads = 1;
  if (t->cfg.sim_threads > ARM_SIM_THREADS_MAX) t->cfg.sim_threads = ARM_SIM_THREADS_MAX;
  pthread_mutex_init(&t->lock, NULL);
  pthread_mutex_init(&t->stop_lock, NULL);
  pthread_mutex_init(&t->job_lock, NULL);
  /* the tick deadline is on the monotonic clock; so must the wait be */
  pthread_condattr_t ca;
  pthread_condattr_init(&ca);
  pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
  pthread_cond_init(&t->stop_cond, &ca);
  pthread_condattr_destroy(&ca);
  pthread_cond_init(&t->tick_go, NULL);
  pthread_cond_init(&t->tick_done, NULL);
  pthread_cond_init(&t->job_cond, NULL);
  atomic_init(&t->next, 0);
  return t;
}

int arm_sessions_count(ArmSessionTable *t) {
  pthread_mutex_lock(&t->lock);
  int n = t->count;
  pthread_mutex_unlock(&t->lock);
  return n;
}

int arm_sessions_max(ArmSessionTable *t) { return t->cfg.max_sessions; }

const char *arm_session_id(const ArmSession *s) { return s->id; }

static void follow_free(Follow *f) {
  if (!f) return;
  arm_controller_free(f->ctl);
  free(f);
}

static void arm_session_free(ArmSession *s) {
  follow_free(s->follow);
  free(s->json);
  arm_scene_free(s->scene);
  free(s->ring);
  arm_data_free(s->d);
  arm_model_free(s->m);
  pthread_mutex_destroy(&s->lock);
  free(s);
}

/* wake the streams waiting on s (lock held) */
static void wake_all(ArmSession *s) {
  for (ArmWaiter *w = s->waiters; w; w = w->next) {
    w->waiting = 0;
    s->table->cfg.wake(w->conn);
  }
  s->waiters = NULL;
}

/* A new state (lock held): count the tick and wake the streams waiting for it. A
 * session nobody watches costs no JSON: its document is built by its first reader
 * (ensure_json). One with a stream waiting has it built here, before the wake, so that
 * on a tick the documents are built by the sim workers, shared out as the sessions are,
 * rather than by whichever HTTP thread holds most of the streams (one of the two held
 * most connections: docs/measurements.md, "The server"). A tick worker publishes
 * through publish_into, which defers the wakes. */
static int ensure_json(ArmSession *s);
static void publish(ArmSession *s) {
  s->seq++;
  s->dirty = 1;
  if (s->waiters) ensure_json(s); /* a failure leaves it dirty: the reader tries again */
  wake_all(s);
}

/* --- following: the controller's ticks on the session's simulated time --- */

/* the controller's time at the session's time t: from the follow's start, within its
 * period when it repeats */
static double follow_time(const Follow *f, double t) {
  double u = t - f->t0;
  if (u < 0) u = 0;
  if (f->spec.period > 0) u = fmod(u, f->spec.period);
  return u;
}

/* the RMS of the errors of the last second of simulated time (lock held) */
static double follow_rms(const Follow *f) {
  if (!f->ring_len) return NAN;
  const double now = f->ring_t[(f->ring_head + FOLLOW_WINDOW - 1) % FOLLOW_WINDOW];
  double sum = 0;
  int n = 0;
  for (int k = 0; k < f->ring_len; k++) {
    const int i = (f->ring_head + FOLLOW_WINDOW - 1 - k) % FOLLOW_WINDOW;
    if (now - f->ring_t[i] > 1.0 + 1e-9) break;
    sum += f->ring_e2[i];
    n++;
  }
  return sqrt(sum / n);
}

/* the follow as the state says it (lock held) */
static void follow_state(const ArmSession *s, ArmFollowState *out) {
  memset(out, 0, sizeof *out);
  const Follow *f = s->follow;
  if (!f) {
    out->stopped = s->follow_error[0] ? s->follow_error : NULL;
    return;
  }
  out->active = 1;
  out->kind = f->spec.kind;
  out->t = s->d->t - f->t0;
  memcpy(out->target, f->target, sizeof out->target);
  memcpy(out->tip, f->tip, sizeof out->tip);
  out->error_m = f->ticks ? f->error : NAN;
  out->rms_error_m = follow_rms(f);
  out->saturated = f->saturated;
  out->done = f->done;
  out->ticks = f->ticks;
  out->rate_hz = f->spec.rate_hz;
  out->period = f->spec.period;
}

/* stop following (lock held): 0, or 1 when nothing was; later preparations are stale */
static int follow_stop_locked(ArmSession *s) {
  s->follow_gen++;
  if (!s->follow) return 1;
  follow_free(s->follow);
  s->follow = NULL;
  return 0;
}

/* the tip now, m in the base frame (3) */
static void tip_now(const ArmSession *s, double *tip) {
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(s->m, s->d->q, sh);
  memcpy(tip, sh[s->m->nsec - 1].tip, 3 * sizeof(double));
}

/* One controller tick at the session's time (lock held): its commands applied, clamped
 * into [p_min, p_max] (a command past them counts as saturated); the error recorded. A
 * controller that fails stops the follow, its reason kept for the state. */
static void follow_tick(ArmSession *s) {
  Follow *f = s->follow;
  ArmData *d = s->d;
  const ArmParams *par = &s->m->par;
  double p[ARM_MAX_PRESSURES], target[3];
  ArmError err = {0};
  const double u = follow_time(f, d->t);
  int bad = arm_controller_tick(f->ctl, d, u, p, target, &err);
  if (bad && !err.message[0]) arm_fail(&err, "", "the controller failed");
  int sat = 0;
  for (int i = 0; !bad && i < s->m->np; i++) {
    if (!isfinite(p[i])) {
      bad = arm_fail(&err, "", "the controller's command %s is not a number", s->m->view.pressure[i]);
      break;
    }
    sat |= p[i] >= par->p_max || p[i] < par->p_min;
    p[i] = p[i] < par->p_min ? par->p_min : p[i] > par->p_max ? par->p_max : p[i];
  }
  for (int i = 0; !bad && i < 3; i++)
    if (!isfinite(target[i])) bad = arm_fail(&err, "", "the controller's target is not a number");
  if (!bad) bad = arm_data_set_pressure_vector(d, p, s->m->np, &err);
  if (bad) {
    arm_error_prefix(&err, "follow stopped at t = %.3f s: ", d->t);
    memcpy(s->follow_error, err.message, sizeof s->follow_error);
    follow_stop_locked(s);
    return;
  }
  memcpy(f->target, target, sizeof target);
  tip_now(s, f->tip);
  const double dx = f->tip[0] - target[0], dy = f->tip[1] - target[1], dz = f->tip[2] - target[2];
  f->error = sqrt(dx * dx + dy * dy + dz * dz);
  f->saturated = sat;
  f->done = f->spec.period <= 0 && d->t - f->t0 > f->spec.rows[4 * (f->spec.nrows - 1)];
  f->ring_t[f->ring_head] = d->t;
  f->ring_e2[f->ring_head] = f->error * f->error;
  f->ring_head = (f->ring_head + 1) % FOLLOW_WINDOW;
  if (f->ring_len < FOLLOW_WINDOW) f->ring_len++;
  f->ticks++;
}

/* the state document of the latest state (lock held); 0, or -1 out of memory */
static int ensure_json(ArmSession *s) {
  if (!s->dirty && s->json) return 0;
  ArmStateInfo info = {s->id, s->seq, s->d->failed ? "error" : "ok", s->d->error, s->rtf, s->lag, s->d->loads,
                       s->d->nloads, NULL, 0, 0, NULL, s->d->obstacles, s->d->nobstacles, NULL};
  ArmContact contacts[64]; /* the state document lists the first 64 */
  double force[ARM_MAX_SECTIONS], poses[7 * ARM_MAX_OBJECTS];
  arm_object_poses(s->d, poses);
  info.object_poses = poses;
  info.p_cmd = s->d->p_cmd;
  ArmFollowState fs;
  follow_state(s, &fs);
  info.follow = &fs;
  if (s->m->contact || s->d->nobstacles > 0) { /* the document's obstacles, or the session's */
    info.contact_count = arm_contact_totals(s->m, s->d, s->d->q, s->d->qd, force, contacts, 64);
    info.ncontacts = info.contact_count < 64 ? info.contact_count : 64;
    info.contacts = contacts;
    info.contact_force = force;
  }
  arm_scene_build(s->scene, s->m, s->d->q, s->d->p);
  char *doc = arm_json_state(s->m, s->d->q, s->d->t, s->d->p, &info, s->scene);
  if (!doc) return -1;
  free(s->json);
  s->json = doc;
  s->json_len = strlen(doc);
  s->dirty = 0;
  return 0;
}

static void record(ArmSession *s) {
  if (!s->ring_cap) return;
  double *row = s->ring + (size_t)s->ring_head * s->row_len;
  arm_trajectory_row(s->m, s->d, s->d->t, s->d->q, s->d->qd, s->d->p, row);
  s->ring_head = (s->ring_head + 1) % s->ring_cap;
  if (s->ring_len < s->ring_cap) s->ring_len++;
}

/* ids compared in time that does not depend on where they differ */
static int same_id(const char *a, const char *b) {
  if (strlen(b) != 16) return 0; /* the length is no secret */
  unsigned char d = 0;
  for (int i = 0; i < 16; i++) d |= (unsigned char)(a[i] ^ b[i]);
  return d == 0;
}

static void random_id(char *id) {
  unsigned char b[8];
  if (getrandom(b, sizeof b, 0) != (ssize_t)sizeof b) {
    /* never expected on Linux; a clock-derived id is still unique per process */
    unsigned long long v = (unsigned long long)(arm_now_s() * 1e9);
    memcpy(b, &v, sizeof b);
  }
  for (int i = 0; i < 8; i++) snprintf(id + 2 * i, 3, "%02x", b[i]);
}

ArmSession *arm_sessions_add(ArmSessionTable *t, const ArmParams *p, const double *pressures, int np,
                             const char *client, int client_max, int *status, ArmError *err) {
  ArmSession *s = calloc(1, sizeof *s);
  if (!s) { *status = 503; ERR("out of memory"); return NULL; }
  pthread_mutex_init(&s->lock, NULL);
  if (!(s->m = arm_model_create(p, err))) {
    *status = 400;
    arm_session_free(s);
    return NULL;
  }
  s->d = arm_data_create(s->m);
  if (s->d && arm_check_clear(s->m, s->d, s->d->q, "the arm's straight rest state", err)) {
    *status = 400;
    arm_session_free(s);
    return NULL;
  }
  if (s->d && pressures && arm_data_set_pressure_vector(s->d, pressures, np, err)) { /* from t = 0 */
    *status = 422;
    arm_session_free(s);
    return NULL;
  }
  s->scene = arm_scene_create(s->m->n, NULL);
  /* the ring holds history_s at the display rate, at most 4 MiB per session */
  s->row_len = arm_trajectory_ncols(s->m);
  long rows = (long)(t->cfg.history_s * t->cfg.rate_hz);
  long max_rows = (4L << 20) / (long)(sizeof(double) * s->row_len);
  s->ring_cap = (int)(rows < max_rows ? rows : max_rows);
  if (s->ring_cap < 2) s->ring_cap = 2;
  s->ring = malloc(sizeof(double) * (size_t)s->ring_cap * s->row_len);
  if (!s->d || !s->ring || !s->scene) {
    *status = 503;
    ERR("out of memory");
    arm_session_free(s);
    return NULL;
  }
  /* touched now (NAN: no row yet), so that a session's memory is all there from its
   * first tick; a zero fill could be folded into a calloc that touches nothing */
  for (size_t i = 0; i < (size_t)s->ring_cap * s->row_len; i++) s->ring[i] = NAN;
  random_id(s->id);
  s->table = t;
  s->rtf = 0;
  s->last_access = arm_now_s();
  record(s);
  pthread_mutex_lock(&s->lock);
  publish(s);
  pthread_mutex_unlock(&s->lock);

  snprintf(s->client, sizeof s->client, "%s", client ? client : "");
  pthread_mutex_lock(&t->lock);
  int slot = -1, mine = 0;
  for (int i = 0; i < t->cfg.max_sessions; i++) {
    if (!t->slots[i] && slot < 0) slot = i;
    mine += t->slots[i] && client && !strcmp(t->slots[i]->client, client);
  }
  if (client && client_max > 0 && mine >= client_max) {
    pthread_mutex_unlock(&t->lock);
    *status = 429;
    ERR("the client %s holds its maximum of %d sessions (--client-max-sessions); delete one",
        client, client_max);
    arm_session_free(s);
    return NULL;
  }
  if (slot < 0) {
    pthread_mutex_unlock(&t->lock);
    *status = 503;
    ERR("the server holds its maximum of %d sessions (--max-sessions); delete one or wait for "
        "idle ones to expire", t->cfg.max_sessions);
    arm_session_free(s);
    return NULL;
  }
  t->slots[slot] = s;
  t->count++;
  s->refs = 2;  /* the table's and the caller's */
  pthread_mutex_unlock(&t->lock);
  return s;
}

ArmSession *arm_sessions_get(ArmSessionTable *t, const char *id) {
  ArmSession *found = NULL;
  pthread_mutex_lock(&t->lock);
  for (int i = 0; i < t->cfg.max_sessions; i++)
    if (t->slots[i] && same_id(t->slots[i]->id, id)) {
      found = t->slots[i];
      found->refs++;
      found->last_access = arm_now_s();
      break;
    }
  pthread_mutex_unlock(&t->lock);
  return found;
}

void arm_sessions_put(ArmSessionTable *t, ArmSession *s) {
  if (!s) return;
  pthread_mutex_lock(&t->lock);
  int last = --s->refs == 0;
  pthread_mutex_unlock(&t->lock);
  if (last) arm_session_free(s);
}

/* out of the table (table lock held): no new lookups, streams end */
static ArmSession *unlink_slot(ArmSessionTable *t, int i) {
  ArmSession *s = t->slots[i];
  t->slots[i] = NULL;
  t->count--;
  pthread_mutex_lock(&s->lock);
  s->dead = 1;
  for (ArmWaiter *w = s->waiters; w; w = w->next) {
    w->waiting = 0;
    t->cfg.wake(w->conn);
  }
  s->waiters = NULL;
  pthread_mutex_unlock(&s->lock);
  return s;
}

int arm_sessions_delete(ArmSessionTable *t, const char *id) {
  ArmSession *s = NULL;
  pthread_mutex_lock(&t->lock);
  for (int i = 0; i < t->cfg.max_sessions; i++)
    if (t->slots[i] && same_id(t->slots[i]->id, id)) {
      s = unlink_slot(t, i);
      break;
    }
  pthread_mutex_unlock(&t->lock);
  if (!s) return -1;
  arm_sessions_put(t, s);  /* the table's reference */
  return 0;
}

/* --- stepping --- */

/* Advance one session by dt wall seconds, within a compute budget so that a session
 * that cannot keep up (many modules, a stiff state) falls behind alone. */
static void step(ArmSession *s, double dt, double budget) {
  ArmData *d = s->d;
  const double target = d->t + dt, t0 = d->t, w0 = arm_now_s();
  const double chunk = dt / 4;
  while (d->t < target - 1e-12) {
    Follow *f = s->follow; /* its ticks at every 1/rate of simulated time, between the steps */
    if (f && d->t >= f->next - 1e-9) {
      const double every = 1.0 / f->spec.rate_hz;
      follow_tick(s);
      if (s->follow) f->next = f->next + every > d->t ? f->next + every : d->t + every;
      continue;
    }
    double next = d->t + chunk < target ? d->t + chunk : target;
    if (f && f->next < next) next = f->next;
    if (arm_integrate(d, next)) break;
    if (arm_now_s() - w0 > budget) break;
  }
  double spent = arm_now_s() - w0, advanced = d->t - t0;
  s->lag += dt - advanced;
  if (s->lag < 1e-9) s->lag = 0;
  if (spent > 0) {
    double rtf = advanced / spent;
    s->rtf = s->rtf > 0 ? 0.9 * s->rtf + 0.1 * rtf : rtf;
  }
}

/* Streams woken by a worker's ticks, resumed a few sessions at a time after their
 * sessions' locks are released: an HTTP thread then wakes once for several streams
 * rather than once for each. A waiter taken off its session's list is suspended until
 * resumed here, so its connection cannot end in between. */
#define WAKE_EVERY 8 /* sessions */
typedef struct {
  void *conn[WAKE_EVERY * ARM_SESSION_MAX_STREAMS];
  int n, sessions;
} WakeBatch;

static void wake_flush(ArmSessionTable *t, WakeBatch *b) {
  for (int i = 0; i < b->n; i++) t->cfg.wake(b->conn[i]);
  b->n = b->sessions = 0;
}

/* publish (lock held), the streams' wakes into b */
static void publish_into(ArmSession *s, WakeBatch *b) {
  s->seq++;
  s->dirty = 1;
  if (s->waiters) ensure_json(s); /* as publish */
  for (ArmWaiter *w = s->waiters; w; w = w->next) {
    w->waiting = 0;
    b->conn[b->n++] = w->conn;
  }
  s->waiters = NULL;
}

/* one session's tick (taken by one worker only: its index in the batch) */
static void tick_one(ArmSessionTable *t, ArmSession *s, WakeBatch *b) {
  pthread_mutex_lock(&s->lock);
  if (!s->d->failed) {
    step(s, t->tick_dt, t->tick_budget);
    record(s);
    publish_into(s, b);  /* a failure in this step is published once, then the stream idles */
  } else if (t->tick_now - s->last_kick >= 10) {
    wake_all(s);  /* idle streams send a heartbeat */
    s->last_kick = t->tick_now;
  }
  pthread_mutex_unlock(&s->lock);
  arm_sessions_put(t, s);
}

/* Take the tick's sessions one at a time until none is left: a slow one holds only the
 * worker stepping it, the others take the rest. The batch is read after the hand-out
 * under stop_lock, so every worker sees it whole. */
static void tick_share(ArmSessionTable *t) {
  WakeBatch b;
  b.n = b.sessions = 0;
  for (int k; (k = atomic_fetch_add_explicit(&t->next, 1, memory_order_relaxed)) < t->batch_n;) {
    tick_one(t, t->batch[k], &b);
    if (++b.sessions == WAKE_EVERY) wake_flush(t, &b);
  }
  wake_flush(t, &b);
}

/* a worker is done with the tick in hand (stop_lock held) */
static void tick_leave(ArmSessionTable *t) {
  if (--t->tick_busy == 0) pthread_cond_signal(&t->tick_done);
}

/* Tick workers 1..K-1: each tick the pacer hands out, until stop. */
static void *tick_worker(void *arg) {
  ArmSessionTable *t = arg;
  long seen = 0;
  pthread_mutex_lock(&t->stop_lock);
  for (;;) {
    while (!t->stop && t->tick_gen == seen) pthread_cond_wait(&t->tick_go, &t->stop_lock);
    if (t->tick_gen == seen) break; /* stopping, and no tick in hand: one handed out
                                     * counts on this worker, stopping or not */
    seen = t->tick_gen;
    pthread_mutex_unlock(&t->stop_lock);
    tick_share(t);
    pthread_mutex_lock(&t->stop_lock);
    tick_leave(t);
  }
  pthread_mutex_unlock(&t->stop_lock);
  return NULL;
}

/* Tick worker 0, the pacer: waits for the next tick on the real-time schedule, gathers
 * the live sessions (and expires idle ones), hands the tick out to every worker, takes
 * its share, and waits for the last worker before the next: so a session is stepped by
 * one thread at a time and once a tick, with dt the wall time since the last tick. */
static void *tick_pacer(void *arg) {
  ArmSessionTable *t = arg;
  const double period = 1.0 / t->cfg.rate_hz;
  const int workers = t->cfg.sim_threads;
  double last = arm_now_s(), next = last + period;
  for (;;) {
    pthread_mutex_lock(&t->stop_lock);
    struct timespec until;
    double secs = next - arm_now_s();
    clock_gettime(CLOCK_MONOTONIC, &until);
    if (secs > 0) {
      long ns = until.tv_nsec + (long)(secs * 1e9);
      until.tv_sec += ns / 1000000000L;
      until.tv_nsec = ns % 1000000000L;
      while (!t->stop && pthread_cond_timedwait(&t->stop_cond, &t->stop_lock, &until) == 0) {}
    }
    int stop = t->stop;
    pthread_mutex_unlock(&t->stop_lock);
    if (stop) break;
    double now = arm_now_s(), dt = now - last;
    last = now;
    next += period;
    if (next < now) next = now + period;  /* fell behind: skip, do not burst */
    if (dt > 0.1) dt = 0.1;               /* after a stall, do not catch up for seconds */

    /* the live sessions, referenced; idle ones expire */
    int n = 0;
    ArmSession *expired[64];
    int nexp = 0;
    pthread_mutex_lock(&t->lock);
    for (int i = 0; i < t->cfg.max_sessions; i++) {
      ArmSession *s = t->slots[i];
      if (!s) continue;
      if (!s->streams && now - s->last_access > t->cfg.idle_timeout_s && nexp < 64) {
        expired[nexp++] = unlink_slot(t, i);
        continue;
      }
      s->refs++;
      t->batch[n++] = s;
    }
    pthread_mutex_unlock(&t->lock);
    for (int k = 0; k < nexp; k++) arm_sessions_put(t, expired[k]);

    /* hand the tick out; each session's compute budget is its share of half a period
     * of every worker */
    pthread_mutex_lock(&t->stop_lock);
    t->batch_n = n;
    t->tick_now = now;
    t->tick_dt = dt;
    t->tick_budget = 0.5 * period * workers / (n > 0 ? n : 1) + 0.002;
    atomic_store_explicit(&t->next, 0, memory_order_relaxed);
    t->tick_busy = workers;
    t->tick_gen++;
    pthread_cond_broadcast(&t->tick_go);
    pthread_mutex_unlock(&t->stop_lock);
    tick_share(t);
    pthread_mutex_lock(&t->stop_lock);
    tick_leave(t);
    while (t->tick_busy > 0) pthread_cond_wait(&t->tick_done, &t->stop_lock);
    pthread_mutex_unlock(&t->stop_lock);
  }
  /* the helpers leave when they see stop */
  pthread_mutex_lock(&t->stop_lock);
  pthread_cond_broadcast(&t->tick_go);
  pthread_mutex_unlock(&t->stop_lock);
  return NULL;
}

/* --- inverse jobs ---
 * Their own workers, as many as the tick workers, so that a solve (an Octarm VI inverse
 * takes up to seconds) never stands in a tick's way: it holds no table lock, and the
 * session's lock only to copy its inputs and to apply the answer. The workers run at a
 * lower CPU priority (nice +10) than the ticks: on a busy machine the ticks come first,
 * and an inverse takes what is left. */
static void *job_worker(void *arg) {
  ArmSessionTable *t = arg;
  const int tid = (int)syscall(SYS_gettid);
  errno = 0;
  const int nice_now = getpriority(PRIO_PROCESS, (id_t)tid);
  if (errno == 0) setpriority(PRIO_PROCESS, (id_t)tid, nice_now + 10 < 19 ? nice_now + 10 : 19);
  pthread_mutex_lock(&t->job_lock);
  for (;;) {
    while (!t->job_stop && !t->job_head) pthread_cond_wait(&t->job_cond, &t->job_lock);
    if (!t->job_head) break; /* stopping, nothing left */
    ArmInverseJob *job = t->job_head;
    t->job_head = job->next;
    if (!t->job_head) t->job_tail = NULL;
    t->jobs_queued--;
    const int stopping = t->job_stop;
    pthread_mutex_unlock(&t->job_lock);
    if (stopping) { /* queued at shutdown: answered, not solved */
      job->rc = -2;
      arm_fail(&job->err, "", "the server is stopping");
    } else if (job->follow) {
      job->rc = arm_session_follow_prepare(job->session, job->follow, job->follow_gen, &job->err);
    } else {
      job->rc = arm_session_inverse(job->session, job->section, job->target, job->p, job->reached, &job->err);
    }
    void *conn = job->conn;
    atomic_store_explicit(&job->done, 1, memory_order_release);
    t->cfg.wake(conn); /* the job may be gone once its connection resumes */
    pthread_mutex_lock(&t->job_lock);
  }
  pthread_mutex_unlock(&t->job_lock);
  return NULL;
}

int arm_sessions_inverse_submit(ArmSessionTable *t, ArmInverseJob *job) {
  pthread_mutex_lock(&t->job_lock);
  const int ok = t->job_open && !t->job_stop && t->jobs_queued < ARM_INVERSE_QUEUE_MAX;
  if (ok) {
    job->next = NULL;
    if (t->job_tail) t->job_tail->next = job;
    else t->job_head = job;
    t->job_tail = job;
    t->jobs_queued++;
    pthread_cond_signal(&t->job_cond);
  }
  pthread_mutex_unlock(&t->job_lock);
  return ok ? 0 : -1;
}

int arm_sessions_start(ArmSessionTable *t) {
  const int k = t->cfg.sim_threads;
  /* the pacer last: no tick is handed out before every worker that counts on it runs */
  t->running = 1;
  pthread_mutex_lock(&t->job_lock);
  t->job_open = 1;
  pthread_mutex_unlock(&t->job_lock);
  for (int i = 2 * k - 1; i >= 0; i--) {
    void *(*fn)(void *) = i == 0 ? tick_pacer : i < k ? tick_worker : job_worker;
    if (pthread_create(&t->threads[t->nthreads], NULL, fn, t) != 0) {
      arm_sessions_stop(t);
      return -1;
    }
    t->nthreads++;
  }
  return 0;
}

void arm_sessions_stop(ArmSessionTable *t) {
  if (t->running) {
    pthread_mutex_lock(&t->stop_lock);
    t->stop = 1;
    pthread_cond_signal(&t->stop_cond);
    pthread_cond_broadcast(&t->tick_go);
    pthread_mutex_unlock(&t->stop_lock);
    pthread_mutex_lock(&t->job_lock);
    t->job_stop = 1;
    pthread_cond_broadcast(&t->job_cond);
    pthread_mutex_unlock(&t->job_lock);
    for (int i = 0; i < t->nthreads; i++) pthread_join(t->threads[i], NULL);
    t->nthreads = 0;
    t->running = 0;
  }
  ArmSession *all[4096];
  int n = 0;
  pthread_mutex_lock(&t->lock);
  for (int i = 0; i < t->cfg.max_sessions; i++)
    if (t->slots[i] && n < 4096) all[n++] = unlink_slot(t, i);
  pthread_mutex_unlock(&t->lock);
  for (int k = 0; k < n; k++) arm_sessions_put(t, all[k]);
}

void arm_sessions_free(ArmSessionTable *t) {
  if (!t) return;
  arm_sessions_stop(t);
  free(t->slots);
  free(t->batch);
  pthread_mutex_destroy(&t->lock);
  pthread_mutex_destroy(&t->stop_lock);
  pthread_mutex_destroy(&t->job_lock);
  pthread_cond_destroy(&t->stop_cond);
  pthread_cond_destroy(&t->tick_go);
  pthread_cond_destroy(&t->tick_done);
  pthread_cond_destroy(&t->job_cond);
  free(t);
}

/* --- one session --- */

char *arm_session_state(ArmSession *s, size_t *len) {
  pthread_mutex_lock(&s->lock);
  char *copy = ensure_json(s) == 0 ? malloc(s->json_len + 1) : NULL;
  if (copy) {
    memcpy(copy, s->json, s->json_len + 1);
    *len = s->json_len;
  }
  pthread_mutex_unlock(&s->lock);
  return copy;
}

int arm_session_pressure_count(ArmSession *s) { return s->m->np; }

int arm_session_set_pressures(ArmSession *s, const double *p, int np, ArmError *err) {
  pthread_mutex_lock(&s->lock);
  const int rc = arm_data_set_pressure_vector(s->d, p, np, err); /* refused: nothing changed */
  if (rc == 0) {
    follow_stop_locked(s); /* the user's pressures (or an inverse's) take over */
    s->follow_error[0] = '\0';
    publish(s);
  }
  pthread_mutex_unlock(&s->lock);
  return rc;
}

int arm_session_set_loads(ArmSession *s, const ArmLoad *loads, int n, ArmError *err) {
  pthread_mutex_lock(&s->lock);
  const int rc = arm_data_set_loads(s->d, loads, n, err); /* refused: nothing changed */
  if (rc == 0) publish(s);
  pthread_mutex_unlock(&s->lock);
  return rc;
}

int arm_session_set_obstacles(ArmSession *s, const ArmObstacle *obstacles, int n, ArmError *err) {
  pthread_mutex_lock(&s->lock);
  const int rc = arm_data_set_obstacles(s->d, obstacles, n, err); /* refused: nothing changed */
  if (rc == 0) publish(s);
  pthread_mutex_unlock(&s->lock);
  return rc;
}

int arm_session_sections(ArmSession *s) { return s->m->nsec; }

const ArmModel *arm_session_model(const ArmSession *s) { return s->m; }

long arm_session_follow_begin(ArmSession *s) {
  pthread_mutex_lock(&s->lock);
  const long gen = ++s->follow_gen;
  pthread_mutex_unlock(&s->lock);
  return gen;
}

int arm_session_follow_prepare(ArmSession *s, const ArmFollowSpec *spec, long gen, ArmError *err) {
  /* the model is constant for the session's life: built outside its lock, the ticks go on */
  ArmController *c = arm_controller_create(s->m, "tip", spec->rows, spec->nrows, spec->rate_hz, err);
  if (!c) {
    if (!err->message[0]) arm_fail(err, "", "follow: the controller could not be built");
    return -1;
  }
  Follow *f = calloc(1, sizeof *f);
  if (!f) {
    arm_controller_free(c);
    return arm_fail(err, "", "follow: out of memory");
  }
  f->ctl = c;
  f->spec = *spec;
  f->error = NAN;
  pthread_mutex_lock(&s->lock);
  if (s->follow_gen != gen) { /* stopped, or asked again, meanwhile */
    pthread_mutex_unlock(&s->lock);
    follow_free(f);
    return 1;
  }
  f->t0 = f->next = s->d->t;
  memcpy(f->target, spec->rows + 1, sizeof f->target);
  tip_now(s, f->tip);
  follow_free(s->follow);
  s->follow = f;
  s->follow_error[0] = '\0';
  publish(s);
  pthread_mutex_unlock(&s->lock);
  return 0;
}

int arm_session_follow_stop(ArmSession *s) {
  pthread_mutex_lock(&s->lock);
  const int rc = follow_stop_locked(s);
  s->follow_error[0] = '\0';
  publish(s);
  pthread_mutex_unlock(&s->lock);
  return rc;
}

char *arm_session_follow_json(ArmSession *s) {
  pthread_mutex_lock(&s->lock);
  ArmFollowState st;
  follow_state(s, &st);
  char *doc = arm_json_follow(&st, s->follow ? &s->follow->spec : NULL);
  pthread_mutex_unlock(&s->lock);
  return doc;
}

int arm_session_inverse(ArmSession *s, int section, const double *target, double *p, double *reached,
                        ArmError *err) {
  const ArmModel *m = s->m; /* constant for the session's life */
  ArmData *d = arm_data_create(m);
  if (!d) return arm_fail(err, "", "inverse: out of memory");
  double q[ARM_MAX_Q];
  pthread_mutex_lock(&s->lock);
  memcpy(p, s->d->p_cmd, sizeof(double) * (size_t)m->np);
  memcpy(d->loads, s->d->loads, sizeof d->loads); /* the session's loads and obstacles, as they stand */
  d->nloads = s->d->nloads;
  memcpy(d->obstacles, s->d->obstacles, sizeof d->obstacles);
  d->nobstacles = s->d->nobstacles;
  pthread_mutex_unlock(&s->lock);
  int rc = arm_inverse_reach(m, d, section, target, p, q, reached, err);
  arm_data_free(d);
  if (rc < 0) return -1;
  ArmError why = {0};
  if (arm_session_set_pressures(s, p, m->np, &why)) return arm_fail(err, why.field, "%s", why.message);
  return rc;
}

int arm_session_reset(ArmSession *s, ArmError *err) {
  pthread_mutex_lock(&s->lock);
  /* the session's obstacles stay where they are: the straight arm must be clear of them */
  double rest[ARM_MAX_Q], objects_now[ARM_MAX_OBJECTS * ARM_OBJ_STATE];
  arm_rest_state(s->m, rest);
  /* checked with the objects where reset puts them: their starting poses */
  memcpy(objects_now, s->d->obj, sizeof objects_now);
  arm_object_start(s->m, s->d->obj);
  const int clash = arm_check_clear(s->m, s->d, rest, "the arm's straight rest state", err);
  memcpy(s->d->obj, objects_now, sizeof objects_now); /* as they are until the reset */
  if (clash) {
    pthread_mutex_unlock(&s->lock);
    arm_error_prefix(err, "reset: ");
    return -1;
  }
  double p[ARM_MAX_PRESSURES];
  ArmLoad loads[ARM_MAX_LOADS];
  ArmObstacle obstacles[ARM_MAX_OBSTACLES];
  const int nloads = s->d->nloads, nobstacles = s->d->nobstacles;
  memcpy(p, s->d->p_cmd, sizeof p); /* the commands kept (under supply valve the chambers start at p_atm) */
  memcpy(loads, s->d->loads, sizeof loads);
  memcpy(obstacles, s->d->obstacles, sizeof obstacles);
  ArmError why = {0};
  arm_data_reset(s->d);  /* straight at rest, t = 0, errors cleared; the inputs kept */
  arm_data_set_pressure_vector(s->d, p, s->m->np, &why);
  arm_data_set_loads(s->d, loads, nloads, &why);
  arm_data_set_obstacles(s->d, obstacles, nobstacles, &why); /* clear: checked above */
  s->lag = 0;
  s->ring_len = s->ring_head = 0;
  follow_stop_locked(s);
  s->follow_error[0] = '\0';
  record(s);
  publish(s);
  pthread_mutex_unlock(&s->lock);
  return 0;
}

int arm_session_equilibrium(ArmSession *s, ArmError *err) {
  pthread_mutex_lock(&s->lock);
  ArmEquilibrium info;
  double q[ARM_MAX_Q];
  /* where the commands settle: the chambers filled to them (under supply ideal they are) */
  int rc = arm_equilibrium(s->m, s->d, s->d->p_cmd, s->d->q, q, &info, err);
  if (rc == 0) {
    memcpy(s->d->p, s->d->p_cmd, sizeof(double) * (size_t)s->m->np);
    follow_stop_locked(s);
    s->follow_error[0] = '\0';
    memcpy(s->d->q, q, sizeof(double) * (size_t)s->m->nq);
    memset(s->d->qd, 0, sizeof(double) * (size_t)s->m->nq);
    s->d->failed = 0;
    s->d->error[0] = '\0';
    arm_integrator_restart(s->d);
    record(s);
    publish(s);
  }
  pthread_mutex_unlock(&s->lock);
  return rc;
}

char *arm_session_scene(ArmSession *s, int width, int height) {
  ArmCamera cam;
  arm_camera_for_model(&cam, s->m, width, height);
  pthread_mutex_lock(&s->lock);
  arm_scene_build(s->scene, s->m, s->d->q, s->d->p);
  char *doc = arm_json_scene(s->scene, &cam);
  pthread_mutex_unlock(&s->lock);
  return doc;
}

char *arm_session_trajectory_csv(ArmSession *s, size_t *len) {
  char *buf = NULL;
  *len = 0;
  FILE *f = open_memstream(&buf, len);
  if (!f) return NULL;
  pthread_mutex_lock(&s->lock);
  /* the ring in time order: its older part (from the head) first */
  const int first = (s->ring_head - s->ring_len + s->ring_cap) % s->ring_cap;
  const int older = s->ring_len < s->ring_cap - first ? s->ring_len : s->ring_cap - first;
  arm_trajectory_write_csv(f, s->m, s->ring + (size_t)first * s->row_len, older);
  for (int k = 0; k < s->ring_len - older; k++)
    arm_trajectory_write_row(f, s->m, s->ring + (size_t)k * s->row_len);
  pthread_mutex_unlock(&s->lock);
  fclose(f);
  return buf;
}

void arm_session_snapshot(ArmSession *s, ArmModel *m, double *q, double *p, double *t, ArmSceneWorld *world) {
  pthread_mutex_lock(&s->lock);
  *m = *s->m;
  /* the world as it is now, in the copy's parameters (what a drawing reads): the
   * session's obstacles, the objects where they are */
  memcpy(m->par.obstacles, s->d->obstacles, sizeof m->par.obstacles);
  m->par.nobstacles = s->d->nobstacles;
  double poses[7 * ARM_MAX_OBJECTS];
  for (int i = 0, n = arm_object_poses(s->d, poses); i < n; i++) {
    memcpy(m->par.objects[i].position, poses + 7 * i, 3 * sizeof(double));
    memcpy(m->par.objects[i].orientation, poses + 7 * i + 3, 4 * sizeof(double));
  }
  memcpy(q, s->d->q, sizeof(double) * (size_t)s->m->nq);
  memcpy(p, s->d->p, sizeof(double) * (size_t)s->m->np);
  *t = s->d->t;
  if (world) arm_scene_world_from_data(world, s->m, s->d, s->d->q, s->d->qd);
  pthread_mutex_unlock(&s->lock);
}

/* *buf holds at least need bytes (0), or -1 out of memory with *buf as it was */
static int reserve(char **buf, size_t *cap, size_t need) {
  if (need <= *cap) return 0;
  size_t grown = *cap ? *cap : 8192;
  while (grown < need) grown *= 2;
  char *p = realloc(*buf, grown);
  if (!p) return -1;
  *buf = p;
  *cap = grown;
  return 0;
}

int arm_session_next_event(ArmSession *s, long *seq, char **buf, size_t *cap, size_t head, size_t tail,
                           size_t *len, ArmWaiter *w, void (*suspend)(void *conn)) {
  int rc;
  pthread_mutex_lock(&s->lock);
  if (s->dead) {
    rc = -1;
  } else if (s->seq > *seq) {
    /* straight into the stream's buffer: no copy of its own */
    if (ensure_json(s) == 0 && reserve(buf, cap, head + s->json_len + tail) == 0) {
      memcpy(*buf + head, s->json, s->json_len);
      *len = s->json_len;
      *seq = s->seq;
      rc = 1;
    } else {
      rc = -1;
    }
  } else {
    if (suspend) {
      if (!w->waiting) {
        w->waiting = 1;
        w->next = s->waiters;
        s->waiters = w;
      }
      suspend(w->conn);
    }
    rc = 0;
  }
  pthread_mutex_unlock(&s->lock);
  return rc;
}

int arm_sessions_client_streams(ArmSessionTable *t, const char *client, int delta, int max) {
  if (!client || !*client) return 0;
  pthread_mutex_lock(&t->lock);
  int slot = -1, free_slot = -1;
  for (int i = 0; i < 256 && slot < 0; i++) {
    if (t->clients[i].streams && !strcmp(t->clients[i].addr, client)) slot = i;
    else if (!t->clients[i].streams && free_slot < 0) free_slot = i;
  }
  int ok = 1;
  if (slot < 0 && delta > 0) {
    slot = free_slot;
    if (slot >= 0) snprintf(t->clients[slot].addr, sizeof t->clients[slot].addr, "%s", client);
  }
  if (slot < 0) ok = delta < 0; /* 256 clients streaming: refuse a 257th */
  else if (delta > 0 && max > 0 && t->clients[slot].streams >= max) ok = 0;
  else t->clients[slot].streams += delta;
  pthread_mutex_unlock(&t->lock);
  return ok ? 0 : -1;
}

int arm_session_stream_attach(ArmSession *s, int delta) {
  pthread_mutex_lock(&s->table->lock);
  int ok = !(delta > 0 && s->streams >= ARM_SESSION_MAX_STREAMS);
  if (ok) s->streams += delta;
  s->last_access = arm_now_s();  /* idle from when the last stream ends */
  pthread_mutex_unlock(&s->table->lock);
  return ok ? 0 : -1;
}

void arm_session_unwait(ArmSession *s, ArmWaiter *w) {
  pthread_mutex_lock(&s->lock);
  if (w->waiting) {
    for (ArmWaiter **p = &s->waiters; *p; p = &(*p)->next)
      if (*p == w) {
        *p = w->next;
        break;
      }
    w->waiting = 0;
  }
  pthread_mutex_unlock(&s->lock);
}
