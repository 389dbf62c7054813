/* build/armsim-mpi's farm (cli/farm.h) over MPI ranks; linked instead of cli/farm_local.c.
 *
 * Every rank runs the same command with the same arguments and calls arm_farm_run at the
 * same points with the same job. On one rank the farm is build/armsim's threads
 * (arm_farm_run_threads). On K > 1 ranks:
 *
 *   rank 0   a reader thread calls next() into a ring of `window` slots (as the thread
 *            farm does); one local worker thread works items from the ring too; the main
 *            thread, the only one that calls MPI (MPI_THREAD_FUNNELED), hands the ring's
 *            items out in chunks of consecutive items, keeps at most DEPTH chunks in flight
 *            per rank (a rank that finishes sooner is sent more: dynamic balance), takes
 *            the results back, and emits them in item order. It never blocks in MPI (Open
 *            MPI's blocking calls spin): MPI_Iprobe / MPI_Test, and between them a wait on
 *            the ring's condition (POLL_US, doubling up to POLL_MAX_US while nothing
 *            comes), so that its local worker keeps the core.
 *   rank r>0 a loop on the main thread: receive a chunk, work its items (one worker),
 *            send the results, until a stop. Its stdout goes to /dev/null and its stderr
 *            to a file of its own (ARMSIM_MPI_STDERR=all keeps it): the command's messages
 *            are rank 0's; what rank r wrote travels to rank 0 in its BYE (below).
 *
 * The chunk size adapts: about CHUNK_NS of work per chunk (from the items' measured
 * times), at most window / (DEPTH x ranks) items, so that every rank can hold DEPTH
 * chunks while the ring holds the items not yet emitted. The chunking changes no output:
 * results are emitted in item order whatever their origin.
 *
 * Messages (MPI_COMM_WORLD, MPI_BYTE; int64 fields in the host's order; every rank runs
 * the same binary):
 *   TAG_WORK    0 -> r  int64 first, n, len[n]; then the n inputs, concatenated
 *   TAG_RESULT  r -> 0  int64 first, n, ns (the chunk's work time), len[n]; the n results
 *   TAG_FAIL    r -> 0  int64 item; the one-line reason (work returned nonzero, or no
 *                       worker could be made): rank 0 stops the farm with it
 *   TAG_STOP    0 -> r  int64 status (0 done, -1 failed); the reason: the farm's end.
 *                       r drops the chunks still queued before it and answers
 *   TAG_STOPPED r -> 0  (empty) after which r sends nothing more for this farm
 *   TAG_BYE     r -> 0  what r wrote on stderr (its first 2 KB): r is in arm_farm_finalize.
 *                       During a farm this means r ended its command early (a data file
 *                       missing on its node...): rank 0 fails the farm, naming r
 *   TAG_END     0 -> r  (empty) rank 0 is in arm_farm_finalize: a farm r is still in
 *                       fails ("rank 0 ended the job"); r, finalizing, may MPI_Finalize
 * A rank that dies (a signal, a lost node) is Open MPI's to report: mpirun (or srun)
 * ends every rank and prints which one died; nothing here waits on it forever. */
#include "cli/farm.h"

#include <mpi.h>
#include <pthread.h>
#include <signal.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

enum { TAG_WORK = 101, TAG_RESULT, TAG_FAIL, TAG_STOP, TAG_STOPPED, TAG_BYE, TAG_END };
enum { DEPTH = 2, POLL_US = 50, POLL_MAX_US = 1000, BYE_MAX = 2048 };
static const double CHUNK_NS = 20e6; /* 20 ms of work per chunk */

static int g_mpi, g_rank, g_size = 1;
static int g_got_end;    /* rank > 0: rank 0's END arrived */
static char *g_bye;      /* rank 0: 1 for each rank whose BYE arrived */
static FILE *g_err_file; /* rank > 0: where its stderr went */

int arm_farm_rank(void) { return g_rank; }
int arm_farm_size(void) { return g_size; }
const char *arm_farm_kind(void) { return "mpi"; }

static int64_t cpu_ns(void) { /* this thread's */
  struct timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static int64_t now_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* a wait between polls: POLL_US, doubling while nothing comes, up to POLL_MAX_US (a
 * chunk is ~20 ms of work and the next is already queued: a late poll costs nothing) */
static void nap(long *us) {
  const struct timespec t = {0, *us * 1000L};
  nanosleep(&t, NULL);
  if ((*us *= 2) > POLL_MAX_US) *us = POLL_MAX_US;
}

static int64_t get64(const char *p, size_t k) {
  int64_t v;
  memcpy(&v, p + 8 * k, 8);
  return v;
}

static int put64(ArmBuf *b, int64_t v) { return arm_buf_append(b, &v, 8); }

/* the next message from src (MPI_ANY_SOURCE) with tag (MPI_ANY_TAG), polled; its bytes in b */
static void recv_polled(int src, int tag, ArmBuf *b, MPI_Status *st) {
  for (long us = POLL_US;;) {
    int flag = 0;
    MPI_Iprobe(src, tag, MPI_COMM_WORLD, &flag, st);
    if (flag) break;
    nap(&us);
  }
  int n = 0;
  MPI_Get_count(st, MPI_BYTE, &n);
  b->len = 0;
  if (arm_buf_reserve(b, (size_t)n)) {
    fprintf(stderr, "armsim-mpi: rank %d: out of memory for a %d-byte message\n", g_rank, n);
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Recv(b->p, n, MPI_BYTE, st->MPI_SOURCE, st->MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  b->len = (size_t)n;
  b->p[n] = 0;
}

static void wait_polled(MPI_Request *r) {
  for (long us = POLL_US;;) {
    int done = 0;
    MPI_Test(r, &done, MPI_STATUS_IGNORE);
    if (done) return;
    nap(&us);
  }
}

static void send_polled(const void *p, size_t n, int dest, int tag) {
  MPI_Request r;
  MPI_Isend(p, (int)n, MPI_BYTE, dest, tag, MPI_COMM_WORLD, &r);
  wait_polled(&r);
}

/* --- rank 0 ------------------------------------------------------------------------ */

enum { SLOT_FREE, SLOT_READ, SLOT_TAKEN, SLOT_DONE };

typedef struct Slot {
  ArmBuf in, out;
  int state;
} Slot;

typedef struct Remote {
  int inflight;                /* chunks sent, results not back */
  long seq;                    /* chunks sent: send slot seq % DEPTH */
  MPI_Request req[DEPTH + 1];  /* the WORK sends; [DEPTH] the STOP */
  ArmBuf buf[DEPTH + 1];
  int gone, stopped;
} Remote;

typedef struct Farm {
  const ArmFarmJob *job;
  pthread_mutex_t lock;
  pthread_cond_t changed;
  Slot *slots;
  long window, chunk_max;
  long nread, ntaken, nemitted;
  int eof, stop, reading;
  long fail_at;   /* the first item whose work failed (LONG_MAX: none): the farm stops once
                   * every item before it is emitted, as the contract asks */
  char fail_why[512];
  double item_ns; /* a running mean of an item's work time; 0 before the first */
  char why[512];
} Farm;

static void fail(Farm *f, const char *why) { /* under lock */
  if (!f->stop) snprintf(f->why, sizeof f->why, "%.*s", (int)sizeof f->why - 1, why);
  f->stop = 1;
  pthread_cond_broadcast(&f->changed);
}

/* item i's work failed, under lock: the items before it are still worked and emitted */
static void fail_item(Farm *f, long i, const char *why) {
  if (i < 0) {
    fail(f, why);
  } else if (i < f->fail_at) {
    f->fail_at = i;
    snprintf(f->fail_why, sizeof f->fail_why, "%.*s", (int)sizeof f->fail_why - 1, why);
  }
  pthread_cond_broadcast(&f->changed);
}

/* items that may still be handed out: those read, before a failed one */
static long takeable(const Farm *f) { return f->nread < f->fail_at ? f->nread : f->fail_at; }

static void note_time(Farm *f, double ns, long n) { /* under lock */
  if (n <= 0) return;
  const double per = ns / (double)n;
  f->item_ns = f->item_ns > 0 ? 0.8 * f->item_ns + 0.2 * per : per;
}

static long chunk_size(const Farm *f) {
  long c = f->item_ns > 0 ? (long)(CHUNK_NS / f->item_ns) : 1;
  if (c < 1) c = 1;
  return c > f->chunk_max ? f->chunk_max : c;
}

static void *reader(void *arg) {
  Farm *f = arg;
  pthread_setcancelstate(PTHREAD_CANCEL_DISABLE, NULL);
  for (long i = 0;; i++) {
    pthread_mutex_lock(&f->lock);
    while (i - f->nemitted >= f->window && !f->stop) pthread_cond_wait(&f->changed, &f->lock);
    if (f->stop) {
      pthread_mutex_unlock(&f->lock);
      return NULL;
    }
    Slot *s = &f->slots[i % f->window];
    s->in.len = 0;
    f->reading = 1;
    pthread_mutex_unlock(&f->lock);
    pthread_setcancelstate(PTHREAD_CANCEL_ENABLE, NULL);
    const int r = f->job->next(f->job->ctx, i, &s->in);
    pthread_setcancelstate(PTHREAD_CANCEL_DISABLE, NULL);
    pthread_mutex_lock(&f->lock);
    f->reading = 0;
    if (r == 1) {
      s->state = SLOT_READ;
      f->nread = i + 1;
    } else {
      if (r < 0) fail(f, s->in.len ? s->in.p : "the input could not be read");
      f->eof = 1;
    }
    pthread_cond_broadcast(&f->changed);
    pthread_mutex_unlock(&f->lock);
    if (r != 1) return NULL;
  }
}

static void *local_worker(void *arg) {
  Farm *f = arg;
  const ArmFarmJob *job = f->job;
  void *w = job->worker_create ? job->worker_create(job->ctx) : NULL;
  pthread_mutex_lock(&f->lock);
  if (job->worker_create && !w) fail(f, "out of memory for a worker");
  for (;;) {
    while (f->ntaken >= takeable(f) && !f->eof && f->fail_at == LONG_MAX && !f->stop)
      pthread_cond_wait(&f->changed, &f->lock);
    if (f->stop || f->ntaken >= takeable(f)) break;
    const long i = f->ntaken++;
    Slot *s = &f->slots[i % f->window];
    s->state = SLOT_TAKEN;
    s->out.len = 0;
    pthread_mutex_unlock(&f->lock);
    const int64_t t0 = now_ns();
    const int rc = job->work(job->ctx, w, i, s->in.p ? s->in.p : "", s->in.len, &s->out);
    const int64_t t1 = now_ns();
    pthread_mutex_lock(&f->lock);
    s->state = SLOT_DONE;
    note_time(f, (double)(t1 - t0), 1);
    if (rc) fail_item(f, i, s->out.len ? s->out.p : "a work item failed");
    pthread_cond_broadcast(&f->changed);
  }
  pthread_mutex_unlock(&f->lock);
  if (w && job->worker_free) job->worker_free(w);
  return NULL;
}

/* the message m from rank r, under lock: 1 when it was a STOPPED */
static int handle(Farm *f, Remote *rem, int r, int tag, const ArmBuf *m) {
  char why[600];
  switch (tag) {
  case TAG_RESULT: {
    rem[r].inflight--;
    if (f->stop || m->len < 24) return 0; /* the farm is over: results dropped */
    const long first = (long)get64(m->p, 0), n = (long)get64(m->p, 1);
    note_time(f, (double)get64(m->p, 2), n);
    size_t off = 8 * (size_t)(3 + n);
    for (long k = 0; k < n; k++) {
      Slot *s = &f->slots[(first + k) % f->window];
      const size_t len = (size_t)get64(m->p, (size_t)(3 + k));
      s->out.len = 0;
      if (arm_buf_append(&s->out, m->p + off, len)) {
        fail(f, "out of memory for a result");
        return 0;
      }
      off += len;
      s->state = SLOT_DONE;
    }
    return 0;
  }
  case TAG_FAIL:
    fail_item(f, m->len >= 8 ? (long)get64(m->p, 0) : -1, m->len > 8 && m->p[8] ? m->p + 8 : "a work item failed");
    return 0;
  case TAG_BYE:
    g_bye[r] = 1;
    rem[r].gone = 1;
    snprintf(why, sizeof why, "rank %d ended its command before its share of the work%s%.*s", r,
             m->len ? ": " : "", (int)strcspn(m->p ? m->p : "", "\n"), m->p ? m->p : "");
    fail(f, why);
    return 0;
  case TAG_STOPPED:
    rem[r].stopped = 1;
    return 1;
  default:
    return 0;
  }
}

/* items [first, first + n) to rank r (unlocked: the slots are TAKEN, no one else's) */
static void send_chunk(Farm *f, Remote *rm, int r, long first, long n) {
  const int k = (int)(rm->seq++ % DEPTH);
  if (rm->seq > DEPTH) wait_polled(&rm->req[k]); /* its chunk's result is back: sent long ago */
  ArmBuf *b = &rm->buf[k];
  b->len = 0;
  int bad = put64(b, first) || put64(b, n);
  for (long j = 0; j < n; j++) bad = bad || put64(b, (int64_t)f->slots[(first + j) % f->window].in.len);
  for (long j = 0; j < n; j++) {
    const ArmBuf *in = &f->slots[(first + j) % f->window].in;
    bad = bad || arm_buf_append(b, in->p ? in->p : "", in->len);
  }
  if (bad) {
    fprintf(stderr, "armsim-mpi: out of memory for a chunk of %ld items\n", n);
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Isend(b->p, (int)b->len, MPI_BYTE, r, TAG_WORK, MPI_COMM_WORLD, &rm->req[k]);
}

static int run_root(const ArmFarmJob *job, char *why, size_t why_sz) {
  const int K = g_size;
  long base = job->window > 0 ? job->window : 64L * K;
  if (base < (long)DEPTH * K + 2) base = (long)DEPTH * K + 2;
  Farm f = {.job = job, .window = base, .fail_at = LONG_MAX};
  f.chunk_max = base / ((long)DEPTH * K);
  if (f.chunk_max < 1) f.chunk_max = 1;
  f.slots = calloc((size_t)f.window, sizeof *f.slots);
  Remote *rem = calloc((size_t)K, sizeof *rem);
  if (!f.slots || !rem) {
    free(f.slots);
    free(rem);
    snprintf(why, why_sz, "out of memory for a window of %ld items", f.window);
    return -1;
  }
  for (int r = 1; r < K; r++) {
    rem[r].gone = g_bye[r];
    for (int k = 0; k <= DEPTH; k++) rem[r].req[k] = MPI_REQUEST_NULL;
  }
  pthread_mutex_init(&f.lock, NULL);
  pthread_cond_init(&f.changed, NULL);
  pthread_t rd, lw;
  const int reader_ok = pthread_create(&rd, NULL, reader, &f) == 0;
  const int local_ok = reader_ok && pthread_create(&lw, NULL, local_worker, &f) == 0;
  ArmBuf msg = {0};
  /* ARMSIM_MPI_STATS: what the farm cost rank 0 (make bench's extrapolation reads it) */
  const int64_t wall0 = now_ns(), cpu0 = cpu_ns();
  int64_t emit_ns = 0, busy_ns = 0; /* busy: the loop's turns that moved something, emit aside */
  long chunks = 0, local_items = 0;
  long idle_us = POLL_US;
  pthread_mutex_lock(&f.lock);
  if (!reader_ok || !local_ok) fail(&f, "could not start the farm's threads");
  for (int r = 1; r < K; r++)
    if (rem[r].gone) {
      char w[128];
      snprintf(w, sizeof w, "rank %d ended its command before this farm", r);
      fail(&f, w);
    }
  while (!f.stop && !(f.eof && f.nemitted == f.nread)) {
    int progress = 0;
    const int64_t turn0 = cpu_ns(), emit0 = emit_ns;
    if (f.nemitted >= f.fail_at) { /* every item before the failed one is out */
      fail(&f, f.fail_why);
      break;
    }
    /* the results in order */
    while (!f.stop && f.nemitted < takeable(&f) && f.slots[f.nemitted % f.window].state == SLOT_DONE) {
      Slot *s = &f.slots[f.nemitted % f.window];
      pthread_mutex_unlock(&f.lock);
      const int64_t e0 = cpu_ns();
      const int rc = job->emit(job->ctx, f.nemitted, s->out.p ? s->out.p : "", s->out.len);
      emit_ns += cpu_ns() - e0;
      pthread_mutex_lock(&f.lock);
      s->state = SLOT_FREE;
      f.nemitted++;
      progress = 1;
      if (rc) fail(&f, "the results could not be written");
      pthread_cond_broadcast(&f.changed);
    }
    /* chunks to the ranks with room */
    for (int r = 1; r < K && !f.stop; r++)
      while (!rem[r].gone && rem[r].inflight < DEPTH && f.ntaken < takeable(&f)) {
        long n = chunk_size(&f);
        if (n > takeable(&f) - f.ntaken) n = takeable(&f) - f.ntaken;
        const long first = f.ntaken;
        for (long j = 0; j < n; j++) f.slots[(first + j) % f.window].state = SLOT_TAKEN;
        f.ntaken += n;
        rem[r].inflight++;
        chunks++;
        local_items -= n;
        pthread_mutex_unlock(&f.lock);
        send_chunk(&f, &rem[r], r, first, n);
        pthread_mutex_lock(&f.lock);
        progress = 1;
      }
    /* what the ranks sent */
    for (;;) {
      int flag = 0;
      MPI_Status st;
      pthread_mutex_unlock(&f.lock);
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        int n = 0;
        MPI_Get_count(&st, MPI_BYTE, &n);
        msg.len = 0;
        if (arm_buf_reserve(&msg, (size_t)n)) MPI_Abort(MPI_COMM_WORLD, 2);
        MPI_Recv(msg.p, n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        msg.len = (size_t)n;
        msg.p[n] = 0;
      }
      pthread_mutex_lock(&f.lock);
      if (!flag) break;
      handle(&f, rem, st.MPI_SOURCE, st.MPI_TAG, &msg);
      progress = 1;
    }
    if (progress) busy_ns += cpu_ns() - turn0 - (emit_ns - emit0);
    if (progress) idle_us = POLL_US;
    else { /* the local worker and the reader wake this at once; the ranks' messages at the next poll */
      struct timespec t;
      clock_gettime(CLOCK_REALTIME, &t);
      t.tv_nsec += idle_us * 1000L;
      if ((idle_us *= 2) > POLL_MAX_US) idle_us = POLL_MAX_US;
      if (t.tv_nsec >= 1000000000L) t.tv_sec++, t.tv_nsec -= 1000000000L;
      pthread_cond_timedwait(&f.changed, &f.lock, &t);
    }
  }
  const int rc = f.stop ? -1 : 0;
  local_items += f.ntaken;
  const long items = f.nemitted;
  char reason[sizeof f.why];
  snprintf(reason, sizeof reason, "%s", f.why);
  f.stop = 1; /* the local worker and the reader end */
  pthread_cond_broadcast(&f.changed);
  const int cancel = f.reading;
  pthread_mutex_unlock(&f.lock);

  /* the end to every rank; what each still sends, up to its STOPPED, dropped */
  for (int r = 1; r < K; r++) {
    ArmBuf *b = &rem[r].buf[DEPTH];
    b->len = 0;
    put64(b, rc);
    arm_buf_append(b, reason, strlen(reason) + 1);
    MPI_Isend(b->p, (int)b->len, MPI_BYTE, r, TAG_STOP, MPI_COMM_WORLD, &rem[r].req[DEPTH]);
  }
  for (;;) {
    int left = 0;
    for (int r = 1; r < K; r++) left += !rem[r].gone && !rem[r].stopped;
    if (!left) break;
    MPI_Status st;
    recv_polled(MPI_ANY_SOURCE, MPI_ANY_TAG, &msg, &st);
    pthread_mutex_lock(&f.lock);
    handle(&f, rem, st.MPI_SOURCE, st.MPI_TAG, &msg);
    pthread_mutex_unlock(&f.lock);
  }
  for (int r = 1; r < K; r++)
    for (int k = 0; k <= DEPTH; k++)
      if (rem[r].req[k] != MPI_REQUEST_NULL) wait_polled(&rem[r].req[k]);

  const char *stats = getenv("ARMSIM_MPI_STATS");
  if (stats && *stats && strcmp(stats, "0")) {
    const double wall = 1e-9 * (double)(now_ns() - wall0), cpu = 1e-9 * (double)(cpu_ns() - cpu0);
    const double coord = cpu - 1e-9 * (double)emit_ns, busy = 1e-9 * (double)busy_ns;
    fprintf(stderr,
            "armsim-mpi: farm: %ld items on %d ranks, %ld of them by rank 0's worker, %ld chunks to the others; "
            "%.3f s; rank 0's main thread: emit %.3f s CPU, coordination %.3f s CPU with its polling, %.3f s without "
            "(%.1f us a chunk)\n",
            items, K, local_items, chunks, wall, 1e-9 * (double)emit_ns, coord, busy,
            chunks ? 1e6 * busy / (double)chunks : 0.0);
  }
  if (local_ok) pthread_join(lw, NULL);
  if (reader_ok) {
    if (cancel) pthread_cancel(rd);
    pthread_join(rd, NULL);
  }
  if (rc) snprintf(why, why_sz, "%s", reason);
  else if (why_sz) why[0] = 0;
  for (long i = 0; i < f.window; i++) {
    arm_buf_free(&f.slots[i].in);
    arm_buf_free(&f.slots[i].out);
  }
  for (int r = 1; r < K; r++)
    for (int k = 0; k <= DEPTH; k++) arm_buf_free(&rem[r].buf[k]);
  arm_buf_free(&msg);
  free(f.slots);
  free(rem);
  pthread_mutex_destroy(&f.lock);
  pthread_cond_destroy(&f.changed);
  return rc;
}

/* --- ranks > 0 ----------------------------------------------------------------------- */

static int stop_queued(void) {
  int a = 0, b = 0;
  MPI_Iprobe(0, TAG_STOP, MPI_COMM_WORLD, &a, MPI_STATUS_IGNORE);
  MPI_Iprobe(0, TAG_END, MPI_COMM_WORLD, &b, MPI_STATUS_IGNORE);
  return a || b;
}

static void send_fail(long item, const char *reason) {
  ArmBuf b = {0};
  put64(&b, item);
  arm_buf_append(&b, reason, strlen(reason) + 1);
  send_polled(b.p, b.len, 0, TAG_FAIL);
  arm_buf_free(&b);
}

static int run_rank(const ArmFarmJob *job, char *why, size_t why_sz) {
  if (why_sz) why[0] = 0;
  if (g_got_end) {
    snprintf(why, why_sz, "rank 0 ended the job");
    return -1;
  }
  void *w = job->worker_create ? job->worker_create(job->ctx) : NULL;
  int failed = 0;
  if (job->worker_create && !w) {
    char m[96];
    snprintf(m, sizeof m, "out of memory for a worker (rank %d)", g_rank);
    send_fail(-1, m);
    failed = 1;
  }
  ArmBuf msg = {0}, res = {0}, item = {0};
  int rc = 0;
  for (;;) {
    MPI_Status st;
    recv_polled(0, MPI_ANY_TAG, &msg, &st);
    if (st.MPI_TAG == TAG_STOP) {
      rc = msg.len >= 8 && get64(msg.p, 0) ? -1 : 0;
      if (rc) snprintf(why, why_sz, "%s", msg.len > 8 ? msg.p + 8 : "the farm failed");
      send_polled(NULL, 0, 0, TAG_STOPPED);
      break;
    }
    if (st.MPI_TAG == TAG_END) {
      g_got_end = 1;
      snprintf(why, why_sz, "rank 0 ended the job");
      rc = -1;
      break;
    }
    if (st.MPI_TAG != TAG_WORK || failed || msg.len < 16 || stop_queued()) continue;
    const long first = (long)get64(msg.p, 0), n = (long)get64(msg.p, 1);
    res.len = 0;
    put64(&res, first), put64(&res, n), put64(&res, 0);
    for (long k = 0; k < n; k++) put64(&res, 0);
    size_t off = 8 * (size_t)(2 + n);
    const int64_t t0 = now_ns();
    long done = 0;
    ArmBuf reason = {0};
    for (long k = 0; k < n && !failed; k++) {
      const size_t len = (size_t)get64(msg.p, (size_t)(2 + k));
      item.len = 0;
      /* a copy, NUL-terminated as the thread farm's inputs are */
      if (arm_buf_append(&item, msg.p + off, len)) MPI_Abort(MPI_COMM_WORLD, 2);
      off += len;
      const size_t at = res.len;
      ArmBuf out = {0};
      const int r = job->work(job->ctx, w, first + k, item.p, item.len, &out);
      if (r) {
        failed = 1;
        arm_buf_append(&reason, out.len ? out.p : "a work item failed", out.len ? out.len : 18);
      } else if (arm_buf_append(&res, out.p ? out.p : "", out.len)) {
        MPI_Abort(MPI_COMM_WORLD, 2);
      } else {
        const int64_t l = (int64_t)(res.len - at);
        memcpy(res.p + 8 * (size_t)(3 + k), &l, 8);
        done++;
      }
      arm_buf_free(&out);
    }
    /* the items done (all, or those before a failed one), then the failure */
    const int64_t ns = now_ns() - t0, nd = done;
    memcpy(res.p + 8, &nd, 8);
    memcpy(res.p + 16, &ns, 8);
    if (done < n) /* the lengths of the items not done dropped */
      memmove(res.p + 8 * (size_t)(3 + done), res.p + 8 * (size_t)(3 + n), res.len - 8 * (size_t)(3 + n)),
          res.len -= 8 * (size_t)(n - done);
    send_polled(res.p, res.len, 0, TAG_RESULT);
    if (failed) send_fail(first + done, reason.p ? reason.p : "a work item failed");
    arm_buf_free(&reason);
  }
  if (w && job->worker_free) job->worker_free(w);
  arm_buf_free(&msg);
  arm_buf_free(&res);
  arm_buf_free(&item);
  return rc;
}

/* --- the farm's entry points ----------------------------------------------------------- */

int arm_farm_run(const ArmFarmJob *job, char *why, size_t why_sz) {
  if (g_size <= 1) return arm_farm_run_threads(job, why, why_sz);
  return g_rank == 0 ? run_root(job, why, why_sz) : run_rank(job, why, why_sz);
}

/* rank 0 ended by mpirun (or srun) because another rank died, or the job cancelled: a
 * line of its own beside the launcher's, which names the rank that died */
static void on_term(int sig) {
  static const char msg[] =
      "armsim-mpi: rank 0 ended by a signal: another rank died (the launcher's message names it) or the job "
      "was cancelled; a sweep --out FILE.csv keeps its rows in FILE.csv.part, and --resume continues it\n";
  ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
  (void)n;
  _exit(128 + sig);
}

int arm_farm_init(int *argc, char ***argv) {
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    fprintf(stderr, "armsim-mpi: MPI could not start (MPI_Init_thread)\n");
    return -1;
  }
  g_mpi = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  if (provided < MPI_THREAD_FUNNELED && g_size > 1 && g_rank == 0)
    fprintf(stderr, "armsim-mpi: warning: MPI gives no MPI_THREAD_FUNNELED (only %d)\n", provided);
  if (g_rank == 0) {
    if (g_size > 1) {
      struct sigaction sa = {0};
      sa.sa_handler = on_term;
      sigemptyset(&sa.sa_mask);
      sigaction(SIGTERM, &sa, NULL);
    }
    g_bye = calloc((size_t)g_size, 1);
    if (!g_bye) {
      fprintf(stderr, "armsim-mpi: out of memory for %d ranks\n", g_size);
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
    return 0;
  }
  /* ranks > 0 write nothing: the output is rank 0's; stderr kept aside for its BYE */
  if (!freopen("/dev/null", "w", stdout)) {
    fprintf(stderr, "armsim-mpi: rank %d: cannot open /dev/null\n", g_rank);
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  const char *keep = getenv("ARMSIM_MPI_STDERR");
  if (!keep || strcmp(keep, "all")) {
    fflush(stderr);
    g_err_file = tmpfile();
    if (g_err_file) dup2(fileno(g_err_file), STDERR_FILENO);
  }
  return 0;
}

void arm_farm_finalize(void) {
  if (!g_mpi) return;
  ArmBuf msg = {0};
  if (g_rank > 0) {
    /* what this rank wrote on stderr, for rank 0 should it be in a farm still */
    char text[BYE_MAX] = "";
    ssize_t n = 0;
    fflush(stderr);
    if (g_err_file) {
      n = pread(fileno(g_err_file), text, sizeof text - 1, 0);
      if (n < 0) n = 0;
    }
    text[n] = 0;
    send_polled(text, (size_t)n + 1, 0, TAG_BYE);
    while (!g_got_end) {
      MPI_Status st;
      recv_polled(0, MPI_ANY_TAG, &msg, &st);
      if (st.MPI_TAG == TAG_END) g_got_end = 1;
    }
  } else {
    MPI_Request *req = calloc((size_t)g_size, sizeof *req);
    if (!req) MPI_Abort(MPI_COMM_WORLD, 2);
    for (int r = 1; r < g_size; r++) MPI_Isend(NULL, 0, MPI_BYTE, r, TAG_END, MPI_COMM_WORLD, &req[r]);
    for (;;) {
      int left = 0;
      for (int r = 1; r < g_size; r++) left += !g_bye[r];
      if (!left) break;
      MPI_Status st;
      recv_polled(MPI_ANY_SOURCE, MPI_ANY_TAG, &msg, &st);
      if (st.MPI_TAG == TAG_BYE) g_bye[st.MPI_SOURCE] = 1;
    }
    for (int r = 1; r < g_size; r++) wait_polled(&req[r]);
    free(req);
    free(g_bye);
    g_bye = NULL;
  }
  arm_buf_free(&msg);
  fflush(stdout);
  MPI_Finalize();
  g_mpi = 0;
}
