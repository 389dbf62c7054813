/* The drawing backend: lit, shaded triangles into an RGBA image, off screen.
 *
 * One implementation today, gl_osmesa.c (OSMesa, GL 3.3 core, shaders, MSAA through a
 * framebuffer object). The mesh's parts in order (scene.h, ArmMesh): flat pieces seen
 * from both sides, closed solids, translucent polygons blended over them, and an overlay
 * of solids drawn over all of it. Upstream Mesa removed OSMesa in 25.1; an EGL (surfaceless)
 * backend can implement this same interface without touching the scene or the callers.
 * A backend object belongs to one thread at a time (a GL context is current per thread):
 * the server gives each render worker its own. */
#ifndef ARM_GL_H
#define ARM_GL_H

#include <stdint.h>

#include "scene.h"

typedef struct ArmGL ArmGL;

#define ARM_GL_MAX_SIZE 4096   /* px, width and height */

ArmGL *arm_gl_create(ArmError *err);
void arm_gl_free(ArmGL *g);

/* Draw the mesh as the camera sees it into rgba (cam->width x cam->height x 4 bytes,
 * rows from the top). samples: 1 (no anti-aliasing) or 4 (4x MSAA). Buffers grow on the
 * first frame of a new size and are reused after. Returns 0, or -1 with err filled. */
int arm_gl_draw(ArmGL *g, const ArmMesh *mesh, const ArmCamera *cam, int samples,
                uint8_t *rgba, ArmError *err);

/* "Mesa 22.3.6 (llvmpipe ...)": what draws. */
const char *arm_gl_renderer(ArmGL *g);

#endif
