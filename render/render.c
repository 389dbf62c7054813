/* Frames: scene, tessellation, the backend's draw, then the 2D overlay (legend, labels). */
#include "render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "text.h"
#include "model/model.h"

ArmRenderer *arm_renderer_create(int max_modules, ArmError *err) {
  ArmRenderer *r = calloc(1, sizeof *r);
  if (!r) { arm_fail(err, "", "render: out of memory"); return NULL; }
  r->max_modules = max_modules;
  r->scene = arm_scene_create(max_modules, NULL);
  r->mesh = r->scene ? arm_mesh_create(r->scene) : NULL;
  if (!r->mesh) {
    arm_fail(err, "", "render: out of memory");
    arm_renderer_free(r);
    return NULL;
  }
  if (!(r->gl = arm_gl_create(err))) {
    arm_renderer_free(r);
    return NULL;
  }
  return r;
}

void arm_renderer_free(ArmRenderer *r) {
  if (!r) return;
  arm_gl_free(r->gl);
  arm_mesh_free(r->mesh);
  arm_scene_free(r->scene);
  arm_font_free(r->font);
  free(r->rgba);
  free(r);
}

void arm_legend_rect(int w, int h, int *x0, int *y0, int *x1, int *y1) {
  int bw = w / 48 > 4 ? w / 48 : 4;
  *x1 = w - (w / 12 > 8 ? w / 12 : 8);
  *x0 = *x1 - bw;
  *y0 = h / 5;
  *y1 = h - h / 5;
}

static void fill(uint8_t *img, int w, int h, int x0, int y0, int x1, int y1, ArmColor c) {
  for (int y = y0 < 0 ? 0 : y0; y < y1 && y < h; y++)
    for (int x = x0 < 0 ? 0 : x0; x < x1 && x < w; x++) {
      uint8_t *d = img + 4 * ((size_t)y * w + x);
      d[0] = (uint8_t)(c.r * 255 + 0.5f);
      d[1] = (uint8_t)(c.g * 255 + 0.5f);
      d[2] = (uint8_t)(c.b * 255 + 0.5f);
    }
}

static const ArmColor INK = {0.12f, 0.13f, 0.16f, 1};

/* the colour bar of the pressure map, with every actuator's pressure marked (labelled
 * 1 and 2 on the planar arm) */
static void legend(ArmRenderer *r, const ArmModel *m, const double *press, int labels) {
  const int w = r->width, h = r->height;
  int x0, y0, x1, y1;
  arm_legend_rect(w, h, &x0, &y0, &x1, &y1);
  for (int y = y0; y < y1; y++) {
    double u = 1.0 - (double)(y - y0) / (y1 - y0 - 1);
    fill(r->rgba, w, h, x0, y, x1, y + 1, arm_colormap(u));
  }
  const double lo = m->par.p_min, hi = m->par.p_max;
  for (int a = 0; a < m->np; a++) {
    int y = y0 + (int)lround((1.0 - (press[a] - lo) / (hi - lo)) * (y1 - y0 - 1));
    fill(r->rgba, w, h, x0 - 3, y, x1 + 3, y + 1 + h / 240, INK);
    if (labels && r->font && m->np == 2) { /* the paper's two actuators, by number */
      char s[16];
      snprintf(s, sizeof s, "%d", a + 1);
      arm_font_draw(r->font, r->rgba, w, h, x1 + 5, y + arm_font_ascent(r->font) / 2, s, INK);
    }
  }
  if (labels && r->font) {
    char s[32];
    snprintf(s, sizeof s, "%.0f", hi);
    arm_font_draw(r->font, r->rgba, w, h, x0 - arm_font_width(r->font, s) / 2 + (x1 - x0) / 2,
                  y0 - 6 - arm_font_ascent(r->font) / 2, s, INK);
    snprintf(s, sizeof s, "%.0f kPa", lo);
    arm_font_draw(r->font, r->rgba, w, h, x0 - arm_font_width(r->font, s) / 2 + (x1 - x0) / 2,
                  y1 + arm_font_ascent(r->font) + 2, s, INK);
  }
}

/* the text: the time, each section's pressures and shape (a two-actuator section's bend
 * signed in its plane, a wider one's with its direction), the tip, the arm */
static void labels(ArmRenderer *r, const ArmModel *m, const double *q, const double *p, double t) {
  const int w = r->width, h = r->height, lh = r->font_px * 5 / 4, x = r->font_px / 2;
  int y = lh;
  char s[192];
  if (!isnan(t)) {
    snprintf(s, sizeof s, "t = %.3f s", t);
    arm_font_draw(r->font, r->rgba, w, h, x, y, s, INK);
    y += lh;
  }
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, sh);
  for (int j = 0; j < m->nsec; j++) {
    const ArmSectionModel *S = &m->sec[j];
    int n = snprintf(s, sizeof s, "%d: ", j + 1);
    for (int a = 0; a < S->actuators && n < (int)sizeof s; a++)
      n += snprintf(s + n, sizeof s - (size_t)n, "%.1f ", p[S->p0 + a]);
    if (n < (int)sizeof s)
      n += snprintf(s + n, sizeof s - (size_t)n, "kPa   s = %.4f m   \xce\xb8 = %.2f\xc2\xb0", sh[j].s,
                    (S->planar ? sh[j].bend : sh[j].theta) * 180.0 / M_PI);
    if (!S->planar && n < (int)sizeof s)
      snprintf(s + n, sizeof s - (size_t)n, "   \xcf\x86 = %.0f\xc2\xb0", sh[j].phi * 180.0 / M_PI);
    arm_font_draw(r->font, r->rgba, w, h, x, y, s, INK);
    y += lh;
  }
  const double *tip = sh[m->nsec - 1].tip;
  int n = snprintf(s, sizeof s, "tip");
  for (int i = 0; i < m->view.ntip; i++)
    n += snprintf(s + n, sizeof s - (size_t)n, "%s %.3f", i ? "," : "", tip[m->view.tip_axis[i]]);
  snprintf(s + n, sizeof s - (size_t)n, " m");
  arm_font_draw(r->font, r->rgba, w, h, x, y, s, INK);
  const double *g = m->gravity;
  snprintf(s, sizeof s, "%s, %d section%s, %d modules, %s%s", arm_kind_name(m->arm), m->nsec,
           m->nsec > 1 ? "s" : "", m->n, g[0] != 0 || g[1] != 0 || g[2] != 0 ? "gravity on" : "gravity off",
           m->dim == 3 ? ", grid 5 cm" : "");
  arm_font_draw(r->font, r->rgba, w, h, x, h - r->font_px / 2, s, INK);
}

int arm_render(ArmRenderer *r, const ArmModel *m, const double *q, const double *p,
               const ArmCamera *cam, const ArmFrameOptions *fo, ArmError *err) {
  if (m->n > r->max_modules)
    return arm_fail(err, "", "render: %d modules, the renderer was made for %d", m->n, r->max_modules);
  const int w = cam->width, h = cam->height;
  if (w < 1 || h < 1 || w > ARM_GL_MAX_SIZE || h > ARM_GL_MAX_SIZE)
    return arm_fail(err, "", "render: size %dx%d is outside 1..%d", w, h, ARM_GL_MAX_SIZE);
  long bytes = 4L * w * h;
  if (bytes > r->rgba_bytes) {
    uint8_t *grown = realloc(r->rgba, (size_t)bytes);
    if (!grown) return arm_fail(err, "", "render: out of memory for %dx%d", w, h);
    r->rgba = grown;
    r->rgba_bytes = bytes;
  }
  r->width = w;
  r->height = h;
  if (arm_scene_build(r->scene, m, q, p))
    return arm_fail(err, "", "render: the scene has no room for this arm");
  arm_scene_tessellate(r->scene, r->mesh);
  if (arm_gl_draw(r->gl, r->mesh, cam, fo->samples, r->rgba, err)) return -1;
  /* text scales with the frame; the font is (re)made only when that size changes */
  int want_px = h / 30 < 9 ? 9 : h / 30;
  if (fo->labels && (!r->font || r->font_px != want_px)) {
    arm_font_free(r->font);
    r->font = arm_font_create(NULL, want_px, err);
    r->font_px = want_px;
    if (!r->font) return -1;
  }
  legend(r, m, p, fo->labels);
  if (fo->labels) labels(r, m, q, p, fo->t);
  return 0;
}
