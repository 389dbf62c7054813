/* armsim renderer: a frame of the arm from a model state, as an RGBA image.
 *
 *   ArmRenderer *r = arm_renderer_create(m->n, &err);
 *   ArmCamera cam;  arm_camera_default(&cam, 640, 480);
 *   ArmFrameOptions fo = {.samples = 4, .labels = 1, .t = NAN};
 *   arm_render(r, m, q, p, &cam, &fo, &err);   // r->rgba; p: the model's np pressures
 *
 * An arm in a world: fill an ArmSceneWorld (arm_scene_world_from_data) and point
 * fo.world at it; its obstacles, objects and contact arrows are drawn, with their legend
 * entries, and a fitted camera frames them (scene.h, arm_scene_add_world).
 *
 * A renderer owns one backend context (gl.h), so it belongs to one thread at a time.
 * After the first frame of a size nothing is allocated. */
#ifndef ARM_RENDER_H
#define ARM_RENDER_H

#include <stdint.h>

#include "gl.h"
#include "scene.h"

typedef struct ArmFont ArmFont;

typedef struct ArmFrameOptions {
  int samples;      /* 1 = no anti-aliasing, 4 = 4x MSAA */
  int labels;       /* text: t, p1, p2, s, theta and the legend's numbers */
  double t;         /* s, shown when labels are on and t is not NAN */
  const ArmSceneWorld *world; /* NULL: the arm alone; else its world, read during the call */
} ArmFrameOptions;

typedef struct ArmRenderer {
  ArmGL *gl;
  ArmScene *scene;
  ArmMesh *mesh;
  ArmFont *font;    /* NULL until a labelled frame needs it; sized to the frame */
  int font_px;
  uint8_t *rgba;    /* the last frame, width x height x 4 */
  long rgba_bytes;
  int width, height;
  int max_modules;
} ArmRenderer;

ArmRenderer *arm_renderer_create(int max_modules, ArmError *err);
void arm_renderer_free(ArmRenderer *r);

/* Render state q at pressures p (kPa, the model's np) into r->rgba. */
int arm_render(ArmRenderer *r, const ArmModel *m, const double *q, const double *p_kpa,
               const ArmCamera *cam, const ArmFrameOptions *fo, ArmError *err);

/* When cam->fit_extent is set, aim cam at the arm at state q, in the part of the frame
 * fo's overlay leaves (arm_camera_fit_box, through the renderer's own scene): a still's
 * default framing. 0, or -1 when the scene has no room for the arm. */
int arm_render_fit(ArmRenderer *r, const ArmModel *m, const double *q, const double *p_kpa,
                   ArmCamera *cam, const ArmFrameOptions *fo, ArmError *err);

/* The still `armsim render` draws: data d's arm at its state q, with its world (qd NULL:
 * at rest, a steady state's contacts), framed by arm_render_fit when cam->fit_extent is
 * set, into r->rgba. samples, labels and t as ArmFrameOptions'. */
int arm_render_still(ArmRenderer *r, const ArmModel *m, ArmData *d, const double *qd, const double *p_kpa,
                     ArmCamera *cam, int samples, int labels, double t, ArmError *err);

/* Where the legend's colour bar sits (px): the semantic checks leave it out. */
void arm_legend_rect(int width, int height, int *x0, int *y0, int *x1, int *y1);
/* Where the world's legend entry i sits (px, rows from the frame's top right, above the
 * colour bar): its swatch is the square at the right end of this box, the contact
 * entry's arrow runs across it to that end, the text (with labels) ends left of them. */
void arm_legend_entry_rect(int width, int height, int i, int *x0, int *y0, int *x1, int *y1);

#endif
