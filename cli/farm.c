/* The thread farm: a reader thread takes items from next(), K workers take them in input
 * order as each comes free (dynamic balance: one slow item holds one worker), and the
 * calling thread emits the results in order. A ring of `window` slots bounds the items in
 * flight, so a stream of jobs larger than memory flows through. The reader has a thread
 * of its own so that a result is written while the next line of input is awaited (a
 * script that sends a job and waits for its answer is served at once). */
#include "farm.h"

#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int arm_buf_reserve(ArmBuf *b, size_t more) {
  if (b->len + more + 1 <= b->cap) return 0;
  size_t cap = b->cap ? b->cap : 256;
  while (cap < b->len + more + 1) cap *= 2;
  char *p = realloc(b->p, cap);
  if (!p) return -1;
  b->p = p, b->cap = cap;
  return 0;
}

int arm_buf_append(ArmBuf *b, const void *p, size_t n) {
  if (arm_buf_reserve(b, n)) return -1;
  memcpy(b->p + b->len, p, n);
  b->len += n;
  b->p[b->len] = 0;
  return 0;
}

int arm_buf_printf(ArmBuf *b, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  char small[256];
  const int n = vsnprintf(small, sizeof small, fmt, ap);
  va_end(ap);
  if (n < 0) return -1;
  if ((size_t)n < sizeof small) return arm_buf_append(b, small, (size_t)n);
  if (arm_buf_reserve(b, (size_t)n)) return -1;
  va_start(ap, fmt);
  vsnprintf(b->p + b->len, (size_t)n + 1, fmt, ap);
  va_end(ap);
  b->len += (size_t)n;
  return 0;
}

void arm_buf_free(ArmBuf *b) {
  free(b->p);
  *b = (ArmBuf){0};
}

int arm_farm_cores(void) {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (int)n : 1;
}

enum { SLOT_FREE, SLOT_READ, SLOT_TAKEN, SLOT_DONE };

typedef struct Slot {
  ArmBuf in, out;
  int state;
} Slot;

typedef struct Farm {
  const ArmFarmJob *job;
  pthread_mutex_t lock;
  pthread_cond_t changed; /* any slot's state, eof or stop */
  Slot *slots;
  long window;
  long nread, ntaken, nemitted;
  long failed_at;  /* the first item whose work failed (LONG_MAX: none): those before it are emitted */
  int eof, stop;
  int reading; /* the reader is in next() */
  char why[256];
} Farm;

static void fail(Farm *f, const char *why) { /* under lock */
  if (!f->stop) snprintf(f->why, sizeof f->why, "%s", why);
  f->stop = 1;
  pthread_cond_broadcast(&f->changed);
}

static void *reader(void *arg) {
  Farm *f = arg;
  /* cancellable only inside next() (see arm_farm_run_threads' end) */
  pthread_setcancelstate(PTHREAD_CANCEL_DISABLE, NULL);
  for (long i = 0;; i++) {
    pthread_mutex_lock(&f->lock);
    while (i - f->nemitted >= f->window && !f->stop && f->failed_at == LONG_MAX) pthread_cond_wait(&f->changed, &f->lock);
    if (f->stop || f->failed_at != LONG_MAX) {
      pthread_mutex_unlock(&f->lock);
      return NULL;
    }
    Slot *s = &f->slots[i % f->window]; /* free: every item before i - window is emitted */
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
      pthread_cond_broadcast(&f->changed);
    } else {
      if (r < 0) fail(f, s->in.len ? s->in.p : "the input could not be read");
      f->eof = 1;
      pthread_cond_broadcast(&f->changed);
      pthread_mutex_unlock(&f->lock);
      return NULL;
    }
    pthread_mutex_unlock(&f->lock);
  }
}

static void *worker(void *arg) {
  Farm *f = arg;
  const ArmFarmJob *job = f->job;
  void *w = job->worker_create ? job->worker_create(job->ctx) : NULL;
  pthread_mutex_lock(&f->lock);
  if (job->worker_create && !w) fail(f, "out of memory for a worker");
  for (;;) {
    while (f->ntaken == f->nread && !f->eof && !f->stop) pthread_cond_wait(&f->changed, &f->lock);
    if (f->stop || f->ntaken == f->nread || f->ntaken > f->failed_at) break;
    const long i = f->ntaken++;
    Slot *s = &f->slots[i % f->window];
    s->state = SLOT_TAKEN;
    s->out.len = 0;
    pthread_mutex_unlock(&f->lock);
    const int rc = job->work(job->ctx, w, i, s->in.p ? s->in.p : "", s->in.len, &s->out);
    pthread_mutex_lock(&f->lock);
    s->state = SLOT_DONE;
    if (rc && i < f->failed_at) { /* the earliest failure is the one reported */
      f->failed_at = i;
      snprintf(f->why, sizeof f->why, "%s", s->out.len ? s->out.p : "a work item failed");
    }
    pthread_cond_broadcast(&f->changed);
  }
  pthread_mutex_unlock(&f->lock);
  if (w && job->worker_free) job->worker_free(w);
  return NULL;
}

int arm_farm_run_threads(const ArmFarmJob *job, char *why, size_t why_sz) {
  const int k = job->threads > 0 ? job->threads : arm_farm_cores();
  Farm f = {.job = job, .window = job->window > 0 ? job->window : 8L * k, .failed_at = LONG_MAX};
  if (why_sz) why[0] = 0;
  f.slots = calloc((size_t)f.window, sizeof *f.slots);
  pthread_t *th = calloc((size_t)k, sizeof *th);
  if (!f.slots || !th) {
    free(f.slots);
    free(th);
    snprintf(why, why_sz, "out of memory for %d workers", k);
    return -1;
  }
  pthread_mutex_init(&f.lock, NULL);
  pthread_cond_init(&f.changed, NULL);
  pthread_t rd;
  int started = 0;
  const int reader_ok = pthread_create(&rd, NULL, reader, &f) == 0;
  for (; reader_ok && started < k; started++)
    if (pthread_create(&th[started], NULL, worker, &f)) break;
  pthread_mutex_lock(&f.lock);
  if (!reader_ok || !started) fail(&f, "could not start the farm's threads");
  for (;;) {
    Slot *s = &f.slots[f.nemitted % f.window];
    while (!f.stop && f.nemitted != f.failed_at && !(f.nemitted < f.nread && s->state == SLOT_DONE) &&
           !(f.eof && f.nemitted == f.nread))
      pthread_cond_wait(&f.changed, &f.lock);
    if (f.nemitted == f.failed_at) { /* every item before the failure is out: stop */
      f.stop = 1;
      pthread_cond_broadcast(&f.changed);
      break;
    }
    if (f.stop || f.nemitted == f.nread) break;
    pthread_mutex_unlock(&f.lock);
    const int rc = job->emit(job->ctx, f.nemitted, s->out.p ? s->out.p : "", s->out.len);
    pthread_mutex_lock(&f.lock);
    s->state = SLOT_FREE;
    f.nemitted++;
    if (rc) fail(&f, "the results could not be written");
    pthread_cond_broadcast(&f.changed);
  }
  /* a reader waiting on input that will not come (a stop while stdin is open) is
   * cancelled: read() is a cancellation point, and it holds none of the farm's locks */
  const int cancel = f.reading && f.stop;
  pthread_mutex_unlock(&f.lock);
  for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
  if (reader_ok) {
    if (cancel) pthread_cancel(rd);
    pthread_join(rd, NULL);
  }
  const int rc = f.stop ? -1 : 0;
  if (rc) snprintf(why, why_sz, "%s", f.why);
  for (long i = 0; i < f.window; i++) {
    arm_buf_free(&f.slots[i].in);
    arm_buf_free(&f.slots[i].out);
  }
  free(f.slots);
  free(th);
  pthread_mutex_destroy(&f.lock);
  pthread_cond_destroy(&f.changed);
  return rc;
}
