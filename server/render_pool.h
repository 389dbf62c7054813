/* Render workers: each thread owns one renderer (and so one GL context) and turns frame
 * jobs into PNGs; the submitter is woken through a callback when its job is done. */
#ifndef ARM_RENDER_POOL_H
#define ARM_RENDER_POOL_H

#include <stddef.h>
#include <stdint.h>

#include "model/model.h"
#include "render/png.h"

typedef struct FrameJob {
  ArmModel m;               /* a copy: the session may go while the frame renders */
  double q[2 * ARM_MAX_MODULES];
  double p1, p2, t;
  int width, height;
  /* filled by the worker */
  ArmPngBuffer png;
  int failed;
  ArmError error;                /* why it failed */
  volatile int done;
  void *conn;               /* handed to the wake callback */
  struct FrameJob *next;
} FrameJob;

typedef struct RenderPool RenderPool;

/* threads workers, at most queue_max jobs waiting. wake(conn) runs on a worker thread. */
RenderPool *render_pool_create(int threads, int queue_max, void (*wake)(void *conn), ArmError *err);
/* 0 queued, -1 when the queue is full (the caller answers 503) */
int render_pool_submit(RenderPool *p, FrameJob *job);
void render_pool_free(RenderPool *p);
/* "Mesa ... llvmpipe", once a worker has made its context ("" before) */
const char *render_pool_renderer(RenderPool *p);

#endif
