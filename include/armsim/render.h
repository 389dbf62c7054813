/* armsim's C API: frames of the arm rendered to memory (OSMesa, no screen).
 *
 *   armsim_renderer *r = armsim_renderer_create(&e);
 *   unsigned char *rgb = malloc(640 * 480 * 3);
 *   armsim_render(r, m, NULL, p, 640, 480, NULL, 1, rgb, &e);   // as `armsim render` draws it
 *
 * A renderer holds one OpenGL context: it belongs to one thread at a time (make one
 * per thread). The frame is the one `armsim render --width W --height H` writes to its
 * PNG, pixel for pixel, rows from the top, 3 bytes (R, G, B) a pixel. */
#ifndef ARMSIM_RENDER_H
#define ARMSIM_RENDER_H

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct armsim_renderer armsim_renderer;

armsim_renderer *armsim_renderer_create(armsim_error *err);
void armsim_renderer_free(armsim_renderer *r);

/* The arm at coordinates q (ncoords; NULL: the steady state of p) under pressures p
 * (kPa, npressures; NULL: p_atm each), width x height px (16..4096), into rgb (width x
 * height x 3 bytes). camera: NULL for `render`'s default framing, else
 * {azimuth (deg, [-360, 360]), elevation (deg, [-89, 89]), distance (m, [0.05, 100])},
 * as `render --camera`. labels: the text
 * overlay (time, pressures, shape, legend numbers). The model's obstacles and objects
 * are drawn where the document puts them. */
int armsim_render(armsim_renderer *r, const armsim_model *m, const double *q, const double *p_kpa, int width,
                  int height, const double *camera, int labels, unsigned char *rgb, armsim_error *err);

/* Data d's arm as it is now: its state, time (in the labels), pressures, obstacles and
 * free objects where they are, its contacts' forces, as `render --t` draws a run. */
int armsim_render_data(armsim_renderer *r, armsim_data *d, int width, int height, const double *camera, int labels,
                       unsigned char *rgb, armsim_error *err);

#ifdef __cplusplus
}
#endif
#endif
