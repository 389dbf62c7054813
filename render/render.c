/* Frames: scene, tessellation, the backend's draw, then the 2D overlay (legend, labels). */
#include "render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "text.h"
#include "world.h"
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

/* the overlay's text size for a frame of height h (frame_font), and the world's legend
 * entries' rows, which follow it so that they fit the text */
static int font_px_for(int h) { return h / 30 < 9 ? 9 : h / 30; }

void arm_legend_entry_rect(int w, int h, int i, int *x0, int *y0, int *x1, int *y1) {
  const int px = font_px_for(h), lh = px * 5 / 4, pad = px / 2;
  *x1 = w - pad;
  *x0 = *x1 - (w / 5 > px ? w / 5 : px);
  *y0 = pad + i * lh;
  *y1 = *y0 + px;
}

/* the rows the entries take from the top, with a margin below them */
static int legend_entries_bottom(int h, int n) {
  const int px = font_px_for(h);
  return n ? px / 2 + n * (px * 5 / 4) + px / 2 : 0;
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

/* The world's legend entries, top right: a swatch of the obstacles' or objects' colour,
 * or for the contacts an arrow of a force the label states, as long as the contact
 * arrows draw that force at the camera's target (its 1-2-5 step chosen so that the arrow
 * is between one text height and a fifth of the frame wide); their text with labels */
static void legend_entries(ArmRenderer *r, const ArmCamera *cam, int labels) {
  const ArmScene *s = r->scene;
  const int w = r->width, h = r->height, px = font_px_for(h), pad = px / 2;
  for (int i = 0; i < s->nlegend; i++) {
    const ArmLegendEntry *e = &s->legend[i];
    int x0, y0, x1, y1;
    arm_legend_entry_rect(w, h, i, &x0, &y0, &x1, &y1);
    const char *label = e->label;
    char text[64];
    int glyph = px; /* px, the swatch's or arrow's width */
    if (e->tag == ARM_TAG_CONTACT) {
      const double px_per_m = h / (2 * cam->distance_m * tan(cam->fov_deg * M_PI / 360));
      double f = e->force_n, len = e->arrow_m * px_per_m;
      for (int k = 0; k < 40 && len > x1 - x0; k++) {
        const double g = world_step(f, -1);
        len *= g / f, f = g;
      }
      for (int k = 0; k < 40 && len < px; k++) {
        const double g = world_step(f, 1);
        len *= g / f, f = g;
      }
      glyph = (int)lround(len);
      world_contact_label(e, f, text, sizeof text);
      label = text;
      /* a shaft and a head pointing right, ending at the box's right edge */
      const int thick = px / 5 > 2 ? px / 5 : 2, head = glyph / 2 < px * 2 / 3 ? glyph / 2 : px * 2 / 3;
      const int cy = (y0 + y1) / 2;
      fill(r->rgba, w, h, x1 - glyph, cy - thick / 2, x1 - head, cy - thick / 2 + thick, e->color);
      for (int x = x1 - head; x < x1; x++) {
        const int half = (int)lround((double)(x1 - x) / head * px * 0.4);
        fill(r->rgba, w, h, x, cy - half, x + 1, cy + half + 1, e->color);
      }
    } else {
      fill(r->rgba, w, h, x1 - px, y0, x1, y1, e->color);
    }
    if (labels && r->font)
      arm_font_draw(r->font, r->rgba, w, h, x1 - glyph - pad - arm_font_width(r->font, label),
                    y1 - px / 6, label, INK);
  }
}

/* how many pixels of the frame, as drawn, in the box show the arm (its tubes, spheres,
 * clamp and gravity arrow): those far from both the background and the grid's colour */
static int covered(const ArmRenderer *r, int x0, int y0, int x1, int y1) {
  const ArmColor bg = r->scene->background, grid = arm_grid_color();
  int n = 0;
  for (int y = y0 < 0 ? 0 : y0; y < y1 && y < r->height; y++)
    for (int x = x0 < 0 ? 0 : x0; x < x1 && x < r->width; x++) {
      const uint8_t *c = r->rgba + 4 * ((size_t)y * r->width + x);
      const double v[3] = {c[0] / 255.0, c[1] / 255.0, c[2] / 255.0};
      const double dbg = fabs(v[0] - bg.r) + fabs(v[1] - bg.g) + fabs(v[2] - bg.b);
      const double dgrid = fabs(v[0] - grid.r) + fabs(v[1] - grid.g) + fabs(v[2] - grid.b);
      n += dbg > 0.25 && dgrid > 0.25;
    }
  return n;
}

/* the text: the time, each section's pressures and shape (a two-actuator section's bend
 * signed in its plane, a wider one's with its direction), the tip; and the arm. Each
 * block goes to the corner (of the free ones, the first) where it hides least of the
 * arm, so that an arm framed to its extent stays in sight */
#define MAX_LINES (2 * ARM_MAX_SECTIONS + 2)
typedef struct LabelBlock {
  char lines[MAX_LINES][192];
  int n;
  char foot[160];
  int bw, bh, lh, pad, fw; /* px: the block's size, a line's height, the margin, the footer's width */
} LabelBlock;

static void label_text(const ArmRenderer *r, const ArmModel *m, const double *q, const double *p, double t,
                       LabelBlock *L) {
  L->lh = r->font_px * 5 / 4, L->pad = r->font_px / 2;
  int n = 0;
  if (!isnan(t)) snprintf(L->lines[n++], sizeof L->lines[0], "t = %.3f s", t);
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, sh);
  for (int j = 0; j < m->nsec; j++) { /* its pressures, then its shape, indented */
    const ArmSectionModel *S = &m->sec[j];
    const size_t sz = sizeof L->lines[0];
    char *s = L->lines[n++];
    int k = snprintf(s, sz, "%d: ", j + 1);
    for (int a = 0; a < S->actuators && k < (int)sz; a++) k += snprintf(s + k, sz - (size_t)k, "%.1f ", p[S->p0 + a]);
    if (k < (int)sz) snprintf(s + k, sz - (size_t)k, "kPa");
    s = L->lines[n++];
    k = snprintf(s, sz, "    s %.4f m  \xce\xb8 %.2f\xc2\xb0", sh[j].s, sh[j].shown_bend * 180.0 / M_PI);
    if (!S->planar && k < (int)sz) snprintf(s + k, sz - (size_t)k, "  \xcf\x86 %.0f\xc2\xb0", sh[j].phi * 180.0 / M_PI);
  }
  const double *tip = sh[m->nsec - 1].tip;
  int k = snprintf(L->lines[n], sizeof L->lines[0], "tip");
  for (int i = 0; i < m->view.ntip; i++)
    k += snprintf(L->lines[n] + k, sizeof L->lines[0] - (size_t)k, "%s %.3f", i ? "," : "", tip[m->view.tip_axis[i]]);
  snprintf(L->lines[n++] + k, sizeof L->lines[0] - (size_t)k, " m");
  L->n = n;
  const double *g = m->gravity;
  snprintf(L->foot, sizeof L->foot, "%s, %d section%s, %d modules, %s%s", arm_kind_name(m->arm), m->nsec,
           m->nsec > 1 ? "s" : "", m->n, g[0] != 0 || g[1] != 0 || g[2] != 0 ? "gravity on" : "gravity off",
           m->dim == 3 && r->scene->opt.grid ? ", grid 5 cm" : "");
  L->bw = 0;
  for (int i = 0; i < n; i++) L->bw = fmax(L->bw, arm_font_width(r->font, L->lines[i]));
  L->bh = n * L->lh;
  L->fw = arm_font_width(r->font, L->foot);
}

static void labels(ArmRenderer *r, const ArmModel *m, const double *q, const double *p, double t) {
  const int w = r->width, h = r->height;
  LabelBlock L;
  label_text(r, m, q, p, t, &L);
  const int lh = L.lh, pad = L.pad, bw = L.bw, bh = L.bh, fw = L.fw;
  /* the corners the block may take: top left, bottom left, top right and bottom right of
   * what the legend leaves */
  int lx0, ly0, lx1, ly1;
  arm_legend_rect(w, h, &lx0, &ly0, &lx1, &ly1);
  const int right = lx0 - 3 * pad;
  const int cx[4] = {pad, pad, right - bw, right - bw}, cy[4] = {0, h - lh - bh - pad, 0, h - lh - bh - pad};
  int best = 0, least = -1;
  for (int c = 0; c < 4; c++) {
    if (cx[c] < 0 || cy[c] < 0) continue;
    const int hidden = covered(r, cx[c] - pad, cy[c], cx[c] + bw + pad, cy[c] + bh + pad);
    if (least < 0 || hidden < least) least = hidden, best = c;
    if (!hidden) break;
  }
  for (int i = 0; i < L.n; i++) arm_font_draw(r->font, r->rgba, w, h, cx[best], cy[best] + (i + 1) * lh, L.lines[i], INK);
  /* the footer at the bottom, left or right, wherever the block is not */
  const int fy = h - r->font_px / 2, fx_right = right - fw;
  const int left_hides = covered(r, 0, fy - lh, pad + fw + pad, h);
  const int right_hides = fx_right > 0 ? covered(r, fx_right - pad, fy - lh, right, h) : left_hides;
  const int fx = (best == 1 || right_hides < left_hides) && fx_right > 0 && best != 3 ? fx_right : pad;
  arm_font_draw(r->font, r->rgba, w, h, fx, fy, L.foot, INK);
}

/* the font for a frame of height h, (re)made only when that size changes */
static int frame_font(ArmRenderer *r, int h, ArmError *err) {
  const int want_px = font_px_for(h);
  if (r->font && r->font_px == want_px) return 0;
  arm_font_free(r->font);
  r->font = arm_font_create(NULL, want_px, err);
  r->font_px = want_px;
  return r->font ? 0 : -1;
}

int arm_render_still(ArmRenderer *r, const ArmModel *m, ArmData *d, const double *qd, const double *p_kpa,
                     ArmCamera *cam, int samples, int labels, double t, ArmError *err) {
  ArmSceneWorld *world = malloc(sizeof *world); /* obstacles, objects, contact arrows: large */
  if (!world) return arm_fail(err, "", "render: out of memory");
  arm_scene_world_from_data(world, m, d, d->q, qd);
  const ArmFrameOptions fo = {samples, labels, t, world};
  const int rc = arm_render_fit(r, m, d->q, p_kpa, cam, &fo, err) || arm_render(r, m, d->q, p_kpa, cam, &fo, err);
  free(world);
  return rc ? -1 : 0;
}

int arm_render_fit(ArmRenderer *r, const ArmModel *m, const double *q, const double *p, ArmCamera *cam,
                   const ArmFrameOptions *fo, ArmError *err) {
  if (!cam->fit_extent) return 0;
  if (m->n > r->max_modules || arm_scene_build(r->scene, m, q, p) || arm_scene_add_world(r->scene, m, fo->world))
    return arm_fail(err, "", "render: the scene has no room for this arm");
  /* the part of the frame the overlay leaves: left of the legend, above the footer, and
   * beside or below the text block in its first corner (whichever holds the arm larger) */
  const int w = cam->width, h = cam->height;
  int lx0, ly0, lx1, ly1;
  arm_legend_rect(w, h, &lx0, &ly0, &lx1, &ly1);
  double box[2][4] = {{0, 0, lx0, h}, {0, 0, lx0, h}};
  int nbox = 1;
  if (fo->labels) {
    if (frame_font(r, h, err)) return -1;
    LabelBlock L;
    label_text(r, m, q, p, fo->t, &L);
    const double right = lx0 - 3 * L.pad, bottom = h - L.lh - L.pad;
    const double bx = L.pad + L.bw + L.pad, by = L.bh + L.pad;
    box[0][0] = bx, box[0][2] = right, box[0][3] = bottom;   /* beside the block */
    box[1][1] = by, box[1][2] = right, box[1][3] = bottom;   /* below it */
    nbox = 2;
  }
  /* and below the world's legend entries */
  const int top = legend_entries_bottom(h, r->scene->nlegend);
  for (int b = 0; b < nbox; b++) box[b][1] = fmax(box[b][1], top);
  ArmCamera best = *cam;
  double best_d = INFINITY;
  for (int b = 0; b < nbox; b++) {
    if (box[b][2] - box[b][0] < 0.2 * w || box[b][3] - box[b][1] < 0.2 * h) continue;
    ArmCamera c = *cam;
    arm_camera_fit_box(&c, r->scene, box[b]);
    if (c.distance_m < best_d) best_d = c.distance_m, best = c;
  }
  *cam = best;
  return 0;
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
  if (arm_scene_build(r->scene, m, q, p) || arm_scene_add_world(r->scene, m, fo->world))
    return arm_fail(err, "", "render: the scene has no room for this arm");
  arm_scene_tessellate(r->scene, r->mesh);
  if (arm_gl_draw(r->gl, r->mesh, cam, fo->samples, r->rgba, err)) return -1;
  /* text scales with the frame */
  if (fo->labels && frame_font(r, h, err)) return -1;
  legend(r, m, p, fo->labels);
  legend_entries(r, cam, fo->labels); /* before the text, which keeps clear of them */
  if (fo->labels) labels(r, m, q, p, fo->t);
  return 0;
}
