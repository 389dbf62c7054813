/* Render worker threads. */
#include "render_pool.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/render.h"

struct ArmRenderPool {
  pthread_mutex_t lock;
  pthread_cond_t cond;
  ArmFrameJob *head, *tail;
  int queued, queue_max, stop, nthreads;
  pthread_t threads[16];
  void (*wake)(void *conn);
  char renderer[160];
};

static void *worker(void *arg) {
  ArmRenderPool *p = arg;
  ArmError err = {0};
  ArmRenderer *r = arm_renderer_create(ARM_MAX_MODULES, &err);
  if (r) {
    pthread_mutex_lock(&p->lock);
    if (!p->renderer[0]) snprintf(p->renderer, sizeof p->renderer, "%s", arm_gl_renderer(r->gl));
    pthread_mutex_unlock(&p->lock);
  }
  for (;;) {
    pthread_mutex_lock(&p->lock);
    while (!p->stop && !p->head) pthread_cond_wait(&p->cond, &p->lock);
    if (p->stop && !p->head) {
      pthread_mutex_unlock(&p->lock);
      break;
    }
    ArmFrameJob *job = p->head;
    p->head = job->next;
    if (!p->head) p->tail = NULL;
    p->queued--;
    pthread_mutex_unlock(&p->lock);

    ArmCamera cam;
    arm_camera_for_model(&cam, &job->m, job->width, job->height);
    if (job->has_camera) { /* the caller's camera: its direction, framed; or as it is */
      cam.azimuth_deg = job->camera[0];
      cam.elevation_deg = job->camera[1];
      cam.fit_extent = job->has_camera == 2;
      if (job->has_camera > 2) cam.distance_m = job->camera[2];
      if (job->has_camera == 6) memcpy(cam.target, job->camera + 3, sizeof cam.target);
      arm_camera_update(&cam);
    }
    ArmFrameOptions fo = {4, 1, job->t, &job->world};
    if (!r) {
      /* no GL context on this worker: every job says why */
      job->error = err;
      job->failed = 1;
    } else {
      job->failed = arm_render_fit(r, &job->m, job->q, job->p, &cam, &fo, &job->error) != 0 ||
                    arm_render(r, &job->m, job->q, job->p, &cam, &fo, &job->error) != 0 ||
                    arm_png_encode(r->rgba, job->width, job->height, ARM_PNG_FAST, &job->png,
                                   &job->error) != 0;
    }
    atomic_store_explicit(&job->done, 1, memory_order_release);
    p->wake(job->conn);
  }
  arm_renderer_free(r);
  return NULL;
}

ArmRenderPool *arm_render_pool_create(int threads, int queue_max, void (*wake)(void *conn), ArmError *err) {
  if (threads < 1 || threads > 16) {
    arm_fail(err, "", "render threads: %d is outside 1..16", threads);
    return NULL;
  }
  ArmRenderPool *p = calloc(1, sizeof *p);
  if (!p) return NULL;
  pthread_mutex_init(&p->lock, NULL);
  pthread_cond_init(&p->cond, NULL);
  p->queue_max = queue_max;
  p->wake = wake;
  for (int i = 0; i < threads; i++) {
    if (pthread_create(&p->threads[i], NULL, worker, p) != 0) break;
    p->nthreads++;
  }
  if (!p->nthreads) {
    arm_fail(err, "", "render threads: cannot start");
    free(p);
    return NULL;
  }
  return p;
}

int arm_render_pool_submit(ArmRenderPool *p, ArmFrameJob *job) {
  pthread_mutex_lock(&p->lock);
  if (p->stop || p->queued >= p->queue_max) {
    pthread_mutex_unlock(&p->lock);
    return -1;
  }
  job->next = NULL;
  atomic_store_explicit(&job->done, 0, memory_order_relaxed); /* before the job is shared */
  if (p->tail) p->tail->next = job;
  else p->head = job;
  p->tail = job;
  p->queued++;
  pthread_cond_signal(&p->cond);
  pthread_mutex_unlock(&p->lock);
  return 0;
}

void arm_render_pool_free(ArmRenderPool *p) {
  if (!p) return;
  pthread_mutex_lock(&p->lock);
  p->stop = 1;
  pthread_cond_broadcast(&p->cond);
  pthread_mutex_unlock(&p->lock);
  for (int i = 0; i < p->nthreads; i++) pthread_join(p->threads[i], NULL);
  pthread_mutex_destroy(&p->lock);
  pthread_cond_destroy(&p->cond);
  free(p);
}

const char *arm_render_pool_renderer(ArmRenderPool *p) { return p->renderer; }
