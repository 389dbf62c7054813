/* build/armsim-mpi's farm (cli/farm.h) over MPI ranks; linked instead of cli/farm_local.c.
 *
 * Every rank runs the same command with the same arguments and calls arm_farm_run at the
 * same points with the same job. On one rank the farm is build/armsim's threads
 * (arm_farm_run_threads). On K > 1 ranks:
 *
 * Each rank has W workers (--threads W, the job's threads; default 1: one rank a core).
 *   rank 0   a reader thread calls next() into a ring of `window` slots (as the thread
 *            farm does); W local worker threads work items from the ring too; the main
 *            thread, the only one that calls MPI (MPI_THREAD_FUNNELED), hands the ring's
 *            items out in chunks of consecutive items, keeps at most W + 1 chunks in
 *            flight per rank (a rank that finishes sooner is sent more: dynamic balance),
 *            takes the results back, and emits them in item order.
 *   rank r>0 the main thread receives chunks into a queue and sends results back; W
 *            worker threads take the chunks in order and work them, so that a result
 *            travels while the next chunk is worked. Its stdout goes to /dev/null and its
 *            stderr to a file of its own (ARMSIM_MPI_STDERR=all keeps it): the command's
 *            messages are rank 0's; what rank r wrote travels to rank 0 in its BYE.
 * No rank waits inside MPI (Open MPI's blocking calls spin, and a rendezvous moves only
 * while both ends call MPI): MPI_Isend, MPI_Improbe + MPI_Imrecv, MPI_Test, and between
 * them a wait on the rank's condition (POLL_US, doubling up to POLL_MAX_US while nothing
 * comes; the local workers wake it at once), so that the workers keep the cores.
 *
 * The chunk size adapts: about CHUNK_NS of work per chunk (from the items' measured
 * times), at most window / ((W + 1) x ranks) items, so that every rank can hold its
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
 *                       r finishes the item it is in, drops the chunks queued, answers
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
enum { POLL_US = 50, POLL_MAX_US = 1000, BYE_MAX = 2048 };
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

/* the same wait on a condition that the local threads signal at once (the ranks'
 * messages are seen at the next poll); under lock */
static void nap_on(pthread_cond_t *cond, pthread_mutex_t *lock, long *us) {
  struct timespec t;
  clock_gettime(CLOCK_REALTIME, &t);
  t.tv_nsec += *us * 1000L;
  if ((*us *= 2) > POLL_MAX_US) *us = POLL_MAX_US;
  if (t.tv_nsec >= 1000000000L) t.tv_sec++, t.tv_nsec -= 1000000000L;
  pthread_cond_timedwait(cond, lock, &t);
}

static int64_t get64(const char *p, size_t k) {
  int64_t v;
  memcpy(&v, p + 8 * k, 8);
  return v;
}

static int put64(ArmBuf *b, int64_t v) { return arm_buf_append(b, &v, 8); }

/* --- messages in flight ------------------------------------------------------------
 * Neither side ever waits inside MPI for a message to travel: a large one goes by
 * rendezvous, which moves only while both ends call MPI (without single-copy, as in
 * many containers), so a rank blocked in MPI_Recv spins until the other end's next
 * poll. Sends are MPI_Isend, their buffers kept here until done; receives are a matched
 * probe (MPI_Improbe) and MPI_Imrecv, handed over when done, each peer's in the order
 * they were sent. Neither list is scanned per message beyond the receives in flight
 * (a few): 1,024 ranks keep ~2,000 sends in flight on rank 0. */

typedef struct Msg {
  MPI_Request req;
  ArmBuf buf;
  int peer, tag;
} Msg;

typedef struct MsgList {
  Msg *m;
  int n, cap;
} MsgList;

typedef struct Comm {
  MsgList sends, recvs;
  int reap_at; /* sends in flight at which the done ones are next forgotten */
  char *seen;  /* comm_next's scratch: a peer with an earlier receive still in flight */
} Comm;

static void comm_oom(void) {
  fprintf(stderr, "armsim-mpi: rank %d: out of memory for a message\n", g_rank);
  MPI_Abort(MPI_COMM_WORLD, 2);
}

static Msg *list_add(MsgList *l) {
  if (l->n == l->cap) {
    const int cap = l->cap ? 2 * l->cap : 16;
    Msg *m = realloc(l->m, sizeof *m * (size_t)cap);
    if (!m) comm_oom();
    l->m = m, l->cap = cap;
  }
  Msg *m = &l->m[l->n++];
  *m = (Msg){.req = MPI_REQUEST_NULL};
  return m;
}

/* the sends done forgotten, their buffers freed: now, or once twice as many (and 64) are
 * in flight as after the last time (rank 0 keeps W + 1 chunks in flight to each rank),
 * so that a message costs no scan of the others */
static void comm_reap(Comm *c, int now) {
  MsgList *l = &c->sends;
  if (!now && l->n < c->reap_at) return;
  int k = 0;
  for (int i = 0; i < l->n; i++) {
    int done = 0;
    MPI_Test(&l->m[i].req, &done, MPI_STATUS_IGNORE);
    if (done) arm_buf_free(&l->m[i].buf);
    else l->m[k++] = l->m[i];
  }
  l->n = k;
  c->reap_at = 2 * k + 64;
}

/* b's bytes to dest; b is taken (left empty) */
static void comm_send(Comm *c, int dest, int tag, ArmBuf *b) {
  comm_reap(c, 0);
  Msg *m = list_add(&c->sends);
  m->buf = *b, m->peer = dest, m->tag = tag;
  *b = (ArmBuf){0};
  MPI_Isend(m->buf.p, (int)m->buf.len, MPI_BYTE, dest, tag, MPI_COMM_WORLD, &m->req);
}

/* a message from src (or MPI_ANY_SOURCE) on its way in: 1, else 0 */
static int comm_probe(Comm *c, int src) {
  int flag = 0, n = 0;
  MPI_Message mm;
  MPI_Status st;
  MPI_Improbe(src, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &mm, &st);
  if (!flag) return 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  Msg *m = list_add(&c->recvs);
  m->peer = st.MPI_SOURCE, m->tag = st.MPI_TAG;
  if (arm_buf_reserve(&m->buf, (size_t)n)) comm_oom();
  m->buf.len = (size_t)n;
  m->buf.p[n] = 0;
  MPI_Imrecv(m->buf.p, n, MPI_BYTE, &mm, &m->req);
  return 1;
}

/* the first receive done (no earlier one from its peer still in flight) moved to *out:
 * 1, else 0 */
static int comm_next(Comm *c, ArmBuf *out, int *peer, int *tag) {
  if (!c->seen && !(c->seen = calloc((size_t)g_size, 1))) comm_oom();
  MsgList *l = &c->recvs;
  int got = 0, k = 0;
  for (int i = 0; i < l->n; i++) {
    Msg *m = &l->m[i];
    if (!got && !c->seen[m->peer]) {
      int done = 0;
      MPI_Test(&m->req, &done, MPI_STATUS_IGNORE);
      if (done) {
        arm_buf_free(out);
        *out = m->buf, *peer = m->peer, *tag = m->tag;
        got = 1;
        continue;
      }
      c->seen[m->peer] = 1;
    }
    l->m[k++] = *m;
  }
  l->n = k;
  for (int i = 0; i < l->n; i++) c->seen[l->m[i].peer] = 0;
  return got;
}

/* nothing in flight (the sends done forgotten first) */
static int comm_idle(Comm *c) {
  comm_reap(c, 1);
  return c->sends.n == 0 && c->recvs.n == 0;
}

static void comm_free(Comm *c) {
  for (int i = 0; i < c->sends.n; i++) arm_buf_free(&c->sends.m[i].buf);
  for (int i = 0; i < c->recvs.n; i++) arm_buf_free(&c->recvs.m[i].buf);
  free(c->sends.m);
  free(c->recvs.m);
  free(c->seen);
  *c = (Comm){0};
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
  if (arm_buf_reserve(b, (size_t)n)) comm_oom();
  MPI_Request r;
  MPI_Irecv(b->p, n, MPI_BYTE, st->MPI_SOURCE, st->MPI_TAG, MPI_COMM_WORLD, &r);
  wait_polled(&r);
  b->len = (size_t)n;
  b->p[n] = 0;
}

/* --- rank 0 ------------------------------------------------------------------------ */

enum { SLOT_FREE, SLOT_READ, SLOT_TAKEN, SLOT_DONE };

typedef struct Slot {
  ArmBuf in, out;
  int state;
} Slot;

typedef struct Remote {
  int inflight; /* chunks sent, results not back */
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
  double work_local_ns, work_remote_ns; /* the workers' time in work(), summed (the stats) */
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
    f->work_local_ns += (double)(t1 - t0);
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
    f->work_remote_ns += (double)get64(m->p, 2);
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
static void send_chunk(Farm *f, Comm *c, int r, long first, long n) {
  ArmBuf b = {0};
  int bad = put64(&b, first) || put64(&b, n);
  for (long j = 0; j < n; j++) bad = bad || put64(&b, (int64_t)f->slots[(first + j) % f->window].in.len);
  for (long j = 0; j < n; j++) {
    const ArmBuf *in = &f->slots[(first + j) % f->window].in;
    bad = bad || arm_buf_append(&b, in->p ? in->p : "", in->len);
  }
  if (bad) comm_oom();
  comm_send(c, r, TAG_WORK, &b);
}

/* a rank's workers: --threads K on every rank (default one), and chunks in flight to
 * each, one more than its workers so that a queued one waits as a result travels */
static int rank_workers(const ArmFarmJob *job) { return job->threads > 0 ? job->threads : 1; }

static int run_root(const ArmFarmJob *job, char *why, size_t why_sz) {
  const int K = g_size, W = rank_workers(job), depth = W + 1;
  long base = job->window > 0 ? job->window : 64L * W * K;
  if (base < (long)depth * K + 2) base = (long)depth * K + 2;
  Farm f = {.job = job, .window = base, .fail_at = LONG_MAX};
  f.chunk_max = base / ((long)depth * K);
  if (f.chunk_max < 1) f.chunk_max = 1;
  f.slots = calloc((size_t)f.window, sizeof *f.slots);
  Remote *rem = calloc((size_t)K, sizeof *rem);
  pthread_t *lw = calloc((size_t)W, sizeof *lw);
  if (!f.slots || !rem || !lw) {
    free(f.slots);
    free(rem);
    free(lw);
    snprintf(why, why_sz, "out of memory for a window of %ld items", f.window);
    return -1;
  }
  for (int r = 1; r < K; r++) rem[r].gone = g_bye[r];
  pthread_mutex_init(&f.lock, NULL);
  pthread_cond_init(&f.changed, NULL);
  pthread_t rd;
  int started = 0;
  const int reader_ok = pthread_create(&rd, NULL, reader, &f) == 0;
  for (; reader_ok && started < W; started++)
    if (pthread_create(&lw[started], NULL, local_worker, &f)) break;
  Comm c = {0};
  ArmBuf msg = {0};
  int peer = 0, tag = 0;
  /* ARMSIM_MPI_STATS: what the farm cost rank 0 (make bench's extrapolation reads it) */
  const int64_t wall0 = now_ns(), cpu0 = cpu_ns();
  int64_t emit_ns = 0, busy_ns = 0; /* busy: the loop's turns that moved something, emit aside */
  long chunks = 0, local_items = 0;
  long idle_us = POLL_US;
  pthread_mutex_lock(&f.lock);
  if (!reader_ok || !started) fail(&f, "could not start the farm's threads");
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
      while (!rem[r].gone && rem[r].inflight < depth && f.ntaken < takeable(&f)) {
        long n = chunk_size(&f);
        if (n > takeable(&f) - f.ntaken) n = takeable(&f) - f.ntaken;
        const long first = f.ntaken;
        for (long j = 0; j < n; j++) f.slots[(first + j) % f.window].state = SLOT_TAKEN;
        f.ntaken += n;
        rem[r].inflight++;
        chunks++;
        local_items -= n;
        pthread_mutex_unlock(&f.lock);
        send_chunk(&f, &c, r, first, n);
        pthread_mutex_lock(&f.lock);
        progress = 1;
      }
    /* what the ranks sent */
    for (;;) {
      pthread_mutex_unlock(&f.lock);
      const int probed = comm_probe(&c, MPI_ANY_SOURCE);
      const int got = comm_next(&c, &msg, &peer, &tag);
      pthread_mutex_lock(&f.lock);
      if (got) handle(&f, rem, peer, tag, &msg);
      if (!probed && !got) break;
      progress = 1;
    }
    if (progress) busy_ns += cpu_ns() - turn0 - (emit_ns - emit0);
    if (progress) idle_us = POLL_US;
    else nap_on(&f.changed, &f.lock, &idle_us); /* the local workers and the reader wake this at once */
  }
  const int rc = f.stop ? -1 : 0;
  local_items += f.ntaken;
  const long items = f.nemitted;
  char reason[sizeof f.why];
  snprintf(reason, sizeof reason, "%s", f.why);
  f.stop = 1; /* the local workers and the reader end */
  pthread_cond_broadcast(&f.changed);
  const int cancel = f.reading;
  pthread_mutex_unlock(&f.lock);

  /* the end to every rank; what each still sends, up to its STOPPED, dropped; then every
   * message in flight done */
  for (int r = 1; r < K; r++) {
    ArmBuf b = {0};
    put64(&b, rc);
    arm_buf_append(&b, reason, strlen(reason) + 1);
    comm_send(&c, r, TAG_STOP, &b);
  }
  for (long us = POLL_US;;) {
    int left = 0;
    for (int r = 1; r < K; r++) left += !rem[r].gone && !rem[r].stopped;
    if (!left && comm_idle(&c)) break;
    const int probed = left ? comm_probe(&c, MPI_ANY_SOURCE) : 0;
    const int got = comm_next(&c, &msg, &peer, &tag);
    if (got) {
      pthread_mutex_lock(&f.lock);
      handle(&f, rem, peer, tag, &msg);
      pthread_mutex_unlock(&f.lock);
    }
    if (probed || got) us = POLL_US;
    else nap(&us);
  }
  const char *stats = getenv("ARMSIM_MPI_STATS");
  if (stats && *stats && strcmp(stats, "0")) {
    const double wall = 1e-9 * (double)(now_ns() - wall0), cpu = 1e-9 * (double)(cpu_ns() - cpu0);
    const double coord = cpu - 1e-9 * (double)emit_ns, busy = 1e-9 * (double)busy_ns;
    fprintf(stderr,
            "armsim-mpi: farm: %ld items on %d ranks of %d worker%s, %ld of them by rank 0's, %ld chunks to the others; "
            "%.3f s; rank 0's main thread: emit %.3f s CPU, coordination %.3f s CPU with its polling, %.3f s without "
            "(%.1f us a chunk); the workers in work() %.1f%% of the farm's time (rank 0's %.1f%%, the others' %.1f%%)\n",
            items, K, W, W > 1 ? "s" : "", local_items, chunks, wall, 1e-9 * (double)emit_ns, coord, busy,
            chunks ? 1e6 * busy / (double)chunks : 0.0,
            100 * 1e-9 * (f.work_local_ns + f.work_remote_ns) / (wall * K * W), 100 * 1e-9 * f.work_local_ns / (wall * W),
            100 * 1e-9 * f.work_remote_ns / (wall * (K - 1) * W));
  }
  for (int i = 0; i < started; i++) pthread_join(lw[i], NULL);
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
  comm_free(&c);
  arm_buf_free(&msg);
  free(f.slots);
  free(rem);
  free(lw);
  pthread_mutex_destroy(&f.lock);
  pthread_cond_destroy(&f.changed);
  return rc;
}

/* --- ranks > 0 ----------------------------------------------------------------------- */
/* The main thread talks to rank 0 (chunks in, results out, polled); the workers, on
 * threads of their own, take the chunks in the order they came and work them, so that
 * a result travels while the next chunk is worked. */

typedef struct Done {
  ArmBuf res;      /* a RESULT message: the chunk's items done */
  long fail_item;  /* -2: none; else a FAIL to send after it (-1: no worker) */
  char why[512];
} Done;

typedef struct RankFarm {
  const ArmFarmJob *job;
  pthread_mutex_t lock;
  pthread_cond_t changed;
  ArmBuf *inbox; /* WORK messages in order: a ring */
  int in_cap, in_head, in_n;
  Done *outbox;
  int out_cap, out_n;
  int stop, failed;
} RankFarm;

static void push_done(RankFarm *rf, Done *d) { /* under lock */
  if (rf->out_n == rf->out_cap) {
    const int cap = rf->out_cap ? 2 * rf->out_cap : 8;
    Done *o = realloc(rf->outbox, sizeof *o * (size_t)cap);
    if (!o) comm_oom();
    rf->outbox = o, rf->out_cap = cap;
  }
  rf->outbox[rf->out_n++] = *d;
  pthread_cond_broadcast(&rf->changed);
}

/* chunk m's items worked into d (its RESULT; on a failure the items before it, and why) */
static void work_chunk(const ArmFarmJob *job, void *w, const ArmBuf *m, Done *d) {
  ArmBuf *res = &d->res, item = {0};
  d->fail_item = -2;
  if (m->len < 16) return;
  const long first = (long)get64(m->p, 0), n = (long)get64(m->p, 1);
  put64(res, first), put64(res, n), put64(res, 0);
  for (long k = 0; k < n; k++) put64(res, 0);
  size_t off = 8 * (size_t)(2 + n);
  const int64_t t0 = now_ns();
  long done = 0;
  for (long k = 0; k < n; k++) {
    const size_t len = (size_t)get64(m->p, (size_t)(2 + k));
    item.len = 0;
    /* a copy, NUL-terminated as the thread farm's inputs are */
    if (arm_buf_append(&item, m->p + off, len)) comm_oom();
    off += len;
    const size_t at = res->len;
    ArmBuf out = {0};
    const int r = job->work(job->ctx, w, first + k, item.p, item.len, &out);
    if (r) {
      d->fail_item = first + k;
      snprintf(d->why, sizeof d->why, "%s", out.len ? out.p : "a work item failed");
      arm_buf_free(&out);
      break;
    }
    if (arm_buf_append(res, out.p ? out.p : "", out.len)) comm_oom();
    const int64_t l = (int64_t)(res->len - at);
    memcpy(res->p + 8 * (size_t)(3 + k), &l, 8);
    done++;
    arm_buf_free(&out);
  }
  arm_buf_free(&item);
  /* the items done (all, or those before a failed one) */
  const int64_t ns = now_ns() - t0, nd = done;
  memcpy(res->p + 8, &nd, 8);
  memcpy(res->p + 16, &ns, 8);
  if (done < n) { /* the lengths of the items not done dropped */
    memmove(res->p + 8 * (size_t)(3 + done), res->p + 8 * (size_t)(3 + n), res->len - 8 * (size_t)(3 + n));
    res->len -= 8 * (size_t)(n - done);
  }
}

static void *rank_worker(void *arg) {
  RankFarm *rf = arg;
  const ArmFarmJob *job = rf->job;
  void *w = job->worker_create ? job->worker_create(job->ctx) : NULL;
  pthread_mutex_lock(&rf->lock);
  if (job->worker_create && !w) {
    Done d = {.fail_item = -1};
    snprintf(d.why, sizeof d.why, "out of memory for a worker (rank %d)", g_rank);
    rf->failed = 1;
    push_done(rf, &d);
  }
  for (;;) {
    while (!rf->stop && !rf->failed && !rf->in_n) pthread_cond_wait(&rf->changed, &rf->lock);
    if (rf->stop || rf->failed) break;
    ArmBuf m = rf->inbox[rf->in_head];
    rf->inbox[rf->in_head] = (ArmBuf){0};
    rf->in_head = (rf->in_head + 1) % rf->in_cap, rf->in_n--;
    pthread_mutex_unlock(&rf->lock);
    Done d = {0};
    work_chunk(job, w, &m, &d);
    arm_buf_free(&m);
    pthread_mutex_lock(&rf->lock);
    if (d.fail_item != -2) rf->failed = 1; /* the chunks after it are not worked */
    push_done(rf, &d);
  }
  pthread_mutex_unlock(&rf->lock);
  if (w && job->worker_free) job->worker_free(w);
  return NULL;
}

static int run_rank(const ArmFarmJob *job, char *why, size_t why_sz) {
  if (why_sz) why[0] = 0;
  if (g_got_end) {
    snprintf(why, why_sz, "rank 0 ended the job");
    return -1;
  }
  const int W = rank_workers(job);
  RankFarm rf = {.job = job, .in_cap = W + 2};
  rf.inbox = calloc((size_t)rf.in_cap, sizeof *rf.inbox);
  pthread_t *th = calloc((size_t)W, sizeof *th);
  if (!rf.inbox || !th) comm_oom();
  pthread_mutex_init(&rf.lock, NULL);
  pthread_cond_init(&rf.changed, NULL);
  int started = 0;
  for (; started < W; started++)
    if (pthread_create(&th[started], NULL, rank_worker, &rf)) break;
  if (!started) {
    Done d = {.fail_item = -1};
    snprintf(d.why, sizeof d.why, "could not start a worker thread (rank %d)", g_rank);
    rf.failed = 1;
    push_done(&rf, &d);
  }
  Comm c = {0};
  ArmBuf msg = {0};
  int peer = 0, tag = 0, rc = 0, end = 0;
  long us = POLL_US;
  pthread_mutex_lock(&rf.lock);
  while (!end) {
    int progress = 0;
    /* results out, each chunk's then its failure */
    while (rf.out_n) {
      Done d = rf.outbox[0];
      memmove(rf.outbox, rf.outbox + 1, sizeof *rf.outbox * (size_t)--rf.out_n);
      pthread_mutex_unlock(&rf.lock);
      if (d.res.len) comm_send(&c, 0, TAG_RESULT, &d.res);
      if (d.fail_item != -2) {
        ArmBuf b = {0};
        put64(&b, d.fail_item);
        arm_buf_append(&b, d.why, strlen(d.why) + 1);
        comm_send(&c, 0, TAG_FAIL, &b);
      }
      arm_buf_free(&d.res);
      pthread_mutex_lock(&rf.lock);
      progress = 1;
    }
    /* rank 0's chunks, and its end */
    for (;;) {
      pthread_mutex_unlock(&rf.lock);
      const int probed = comm_probe(&c, 0);
      const int got = comm_next(&c, &msg, &peer, &tag);
      pthread_mutex_lock(&rf.lock);
      if (got && tag == TAG_WORK && !rf.failed) {
        if (rf.in_n == rf.in_cap) { /* rank 0 keeps W + 1 in flight: room for them */
          ArmBuf *in = calloc((size_t)rf.in_cap * 2, sizeof *in);
          if (!in) comm_oom();
          for (int k = 0; k < rf.in_n; k++) in[k] = rf.inbox[(rf.in_head + k) % rf.in_cap];
          free(rf.inbox);
          rf.inbox = in, rf.in_head = 0, rf.in_cap *= 2;
        }
        rf.inbox[(rf.in_head + rf.in_n++) % rf.in_cap] = msg;
        msg = (ArmBuf){0};
        pthread_cond_broadcast(&rf.changed);
      } else if (got && tag == TAG_STOP) {
        rc = msg.len >= 8 && get64(msg.p, 0) ? -1 : 0;
        if (rc) snprintf(why, why_sz, "%s", msg.len > 8 ? msg.p + 8 : "the farm failed");
        end = 1;
      } else if (got && tag == TAG_END) {
        g_got_end = 1;
        snprintf(why, why_sz, "rank 0 ended the job");
        rc = -1;
        end = 2;
      }
      if (end || (!probed && !got)) break;
      progress = 1;
    }
    if (end) break;
    if (progress) us = POLL_US;
    else nap_on(&rf.changed, &rf.lock, &us); /* the workers wake this at once */
  }
  /* the end: the workers finish the item they are in, the chunks left are dropped */
  rf.stop = 1;
  pthread_cond_broadcast(&rf.changed);
  pthread_mutex_unlock(&rf.lock);
  for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
  if (end == 1) {
    ArmBuf b = {0};
    comm_send(&c, 0, TAG_STOPPED, &b);
  }
  for (long u = POLL_US; !comm_idle(&c);) /* every send delivered, every receive in */
    if (!comm_next(&c, &msg, &peer, &tag)) nap(&u);
  for (int k = 0; k < rf.in_n; k++) arm_buf_free(&rf.inbox[(rf.in_head + k) % rf.in_cap]);
  for (int k = 0; k < rf.out_n; k++) arm_buf_free(&rf.outbox[k].res);
  free(rf.inbox);
  free(rf.outbox);
  free(th);
  comm_free(&c);
  arm_buf_free(&msg);
  pthread_mutex_destroy(&rf.lock);
  pthread_cond_destroy(&rf.changed);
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
