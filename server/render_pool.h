/* Render workers: each thread owns one renderer (and so one GL context) and turns frame
 * jobs into PNGs; the submitter is woken through a callback when its job is done. */
#ifndef ARM_RENDER_POOL_H
#define ARM_RENDER_POOL_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "model/model.h"
#include "render/png.h"
#include "render/scene.h"

typedef struct ArmFrameJob {
  ArmModel m;               /* a copy: the session may go while the frame renders */
  double q[ARM_MAX_Q];
  double p[ARM_MAX_PRESSURES], t; /* kPa (the model's np), s */
  int width, height;
  int has_camera;           /* the caller's azimuth and elevation (deg), the arm framed: 2;
                             * and its distance (m): 3; and its target (m, world frame): 6 */
  double camera[6];
  ArmSceneWorld world;      /* the session's world as it is (arm_session_snapshot) */
  /* filled by the worker */
  ArmPngBuffer png;
  int failed;
  ArmError error;                /* why it failed */
  atomic_int done;               /* set by the worker (release), read by the submitter (acquire) */
  void *conn;               /* handed to the wake callback */
  struct ArmFrameJob *next;
} ArmFrameJob;

typedef struct ArmRenderPool ArmRenderPool;

/* threads workers, at most queue_max jobs waiting. wake(conn) runs on a worker thread. */
ArmRenderPool *arm_render_pool_create(int threads, int queue_max, void (*wake)(void *conn), ArmError *err);
/* 0 queued, -1 when the queue is full (the caller answers 503) */
int arm_render_pool_submit(ArmRenderPool *p, ArmFrameJob *job);
void arm_render_pool_free(ArmRenderPool *p);
/* "Mesa ... llvmpipe", once a worker has made its context ("" before) */
const char *arm_render_pool_renderer(ArmRenderPool *p);

#endif
