/* The server's JSON documents over cJSON 1.7: the live state, errors and health, and
 * the request bodies it accepts. */
#include "documents.h"

#include <cjson/cJSON.h>
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/params_io.h"
#include "model/report.h"
#include "render/render.h"
#include "worlds.h"

/* --- the state document's printer ---
 * cJSON_PrintUnformatted's text, byte for byte, at a fraction of its cost: cJSON prints
 * every number with printf("%1.15g"), reads it back with sscanf and, when that misses,
 * prints it again with "%1.17g". A state document holds some 500 numbers at every tick
 * of every watched session, and that printing was what held the server to fewer streams
 * than the ticks it could step (make bench). Here a number with at most 15 significant
 * digits that round-trips exactly (a coordinate to the micrometre, a pressure) is written
 * from its integer digits, every other one by arm_format_json_number (model/util.h). */

typedef struct { char *buf; size_t len, cap; int failed; } JsonOut;

static void out_grow(JsonOut *o, size_t more) {
  if (o->failed || o->len + more + 1 <= o->cap) return;
  size_t cap = o->cap ? o->cap : 8192;
  while (cap < o->len + more + 1) cap *= 2;
  char *grown = realloc(o->buf, cap);
  if (!grown) { o->failed = 1; return; }
  o->buf = grown;
  o->cap = cap;
}

static void out_put(JsonOut *o, const char *s, size_t n) {
  out_grow(o, n);
  if (o->failed) return;
  memcpy(o->buf + o->len, s, n);
  o->len += n;
}

/* the digits of v into end-backwards, two at a time; returns where they start */
static char *digits_back(char *end, unsigned long long v) {
  static const char pairs[] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                              "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                              "8081828384858687888990919293949596979899";
  while (v >= 100) {
    const unsigned r = (unsigned)(v % 100);
    v /= 100;
    *--end = pairs[2 * r + 1];
    *--end = pairs[2 * r];
  }
  if (v >= 10) {
    *--end = pairs[2 * v + 1];
    *--end = pairs[2 * v];
  } else {
    *--end = (char)('0' + v);
  }
  return end;
}

/* cJSON 1.7.15's print_number (as arm_format_json_number), the exact short case first */
static int number_text(double d, char *buf) {
  const double a = fabs(d);
  static const double pow10[19] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8, 1e9,
                                   1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18};
  /* %g writes [1e-4, 1e15) in fixed notation. m = a 10^k rounded to 15 digits; m / 10^k
   * (m < 1e15 exact, 10^k exact, one correctly rounded division) equal to a means the
   * decimal m 10^-k reads back as a: with 15 digits (DBL_DIG), it is what "%1.15g"
   * prints of a, its trailing zeros dropped. A product that rounds m wrong fails the
   * test and takes the long way. */
  if (a >= 1e-4 && a < 1e15) {
    int b2;
    frexp(a, &b2);
    int k = 14 - (int)floor((b2 - 1) * 0.30102999566398120); /* perhaps one too many */
    if (k > 18) k = 18;
    double scaled = a * pow10[k];
    if (scaled >= 1e15 && k > 0) scaled = a * pow10[--k];
    const double m = nearbyint(scaled);
    if (m < 1e15 && m / pow10[k] == a) {
      unsigned long long v = (unsigned long long)m;
      int dec = k;
      /* %g drops trailing zeros: eight, four, then one at a time */
      while (dec >= 8 && v % 100000000 == 0) { v /= 100000000; dec -= 8; }
      while (dec >= 4 && v % 10000 == 0) { v /= 10000; dec -= 4; }
      while (dec > 0 && v % 10 == 0) { v /= 10; dec--; }
      char tmp[40], *end = tmp + sizeof tmp, *p = digits_back(end, v);
      int nd = (int)(end - p), n = 0;
      if (d < 0) buf[n++] = '-';
      if (nd <= dec) { /* 0.000ddd */
        buf[n++] = '0';
        buf[n++] = '.';
        for (int z = 0; z < dec - nd; z++) buf[n++] = '0';
        memcpy(buf + n, p, (size_t)nd);
        n += nd;
      } else {
        memcpy(buf + n, p, (size_t)(nd - dec));
        n += nd - dec;
        if (dec) {
          buf[n++] = '.';
          memcpy(buf + n, p + nd - dec, (size_t)dec);
          n += dec;
        }
      }
      buf[n] = '\0';
      return n;
    }
  }
  return arm_format_json_number(d, buf); /* the model's: cJSON's text, without its printf */
}

/* cJSON's print_string_ptr */
static void string_text(JsonOut *o, const char *s) {
  out_put(o, "\"", 1);
  for (const unsigned char *c = (const unsigned char *)(s ? s : ""); *c; c++) {
    const unsigned char *run = c;
    while (*c && *c >= 32 && *c != '"' && *c != '\\') c++;
    out_put(o, (const char *)run, (size_t)(c - run));
    if (!*c) break;
    char esc[8];
    switch (*c) {
    case '"': out_put(o, "\\\"", 2); break;
    case '\\': out_put(o, "\\\\", 2); break;
    case '\b': out_put(o, "\\b", 2); break;
    case '\f': out_put(o, "\\f", 2); break;
    case '\n': out_put(o, "\\n", 2); break;
    case '\r': out_put(o, "\\r", 2); break;
    case '\t': out_put(o, "\\t", 2); break;
    default: out_put(o, esc, (size_t)snprintf(esc, sizeof esc, "\\u%04x", *c)); break;
    }
  }
  out_put(o, "\"", 1);
}

static void value_text(JsonOut *o, const cJSON *item) {
  switch (item->type & 0xFF) {
  case cJSON_NULL: out_put(o, "null", 4); return;
  case cJSON_False: out_put(o, "false", 5); return;
  case cJSON_True: out_put(o, "true", 4); return;
  case cJSON_Number: {
    char num[32];
    out_put(o, num, (size_t)number_text(item->valuedouble, num));
    return;
  }
  case cJSON_String: string_text(o, item->valuestring); return;
  case cJSON_Raw:
    if (!item->valuestring) { o->failed = 1; return; }
    out_put(o, item->valuestring, strlen(item->valuestring));
    return;
  case cJSON_Array:
  case cJSON_Object: {
    const int object = (item->type & 0xFF) == cJSON_Object;
    out_put(o, object ? "{" : "[", 1);
    for (const cJSON *c = item->child; c; c = c->next) {
      if (object) {
        string_text(o, c->string);
        out_put(o, ":", 1);
      }
      value_text(o, c);
      if (c->next) out_put(o, ",", 1);
    }
    out_put(o, object ? "}" : "]", 1);
    return;
  }
  default: o->failed = 1; return; /* cJSON_Invalid: cJSON prints nothing either */
  }
}

char *arm_json_print(const cJSON *item) {
  JsonOut o = {0};
  value_text(&o, item);
  out_put(&o, "", 0);
  if (o.failed) {
    free(o.buf);
    return NULL;
  }
  o.buf[o.len] = '\0';
  return o.buf;
}

/* The parts of the state document with most of its numbers (the outline, the scene's
 * primitives) are written as text directly, spliced into the tree as raw items: the
 * same bytes, without a node per number. */
static void out_number(JsonOut *o, double d) {
  char num[32];
  out_put(o, num, (size_t)number_text(d, num));
}

/* coordinates to the micrometre (polylines, the scene's points): shorter text, nothing a
 * canvas can show. um(v) = round(v 10^6) / 10^6 as cJSON prints it: n = v 10^6 rounded, written as n 10^-6 (with at most 15
 * digits, that is what "%1.15g" prints of n / 10^6, the nearest double to it); below
 * 1e-4 (%g's exponent form), zero (perhaps -0) and beyond, the general way */
static void out_um(JsonOut *o, double v) {
  const double n = round(v * 1e6);
  if (!(fabs(n) >= 100 && fabs(n) < 1e15)) {
    out_number(o, n / 1e6);
    return;
  }
  unsigned long long u = (unsigned long long)fabs(n);
  int dec = 6;
  while (dec > 0 && u % 10 == 0) { u /= 10; dec--; }
  char tmp[48], *end = tmp + sizeof tmp, *p = digits_back(end, u);
  const int nd = (int)(end - p);
  char buf[48];
  int len = 0;
  if (n < 0) buf[len++] = '-';
  if (nd <= dec) {
    buf[len++] = '0';
    buf[len++] = '.';
    for (int z = 0; z < dec - nd; z++) buf[len++] = '0';
    memcpy(buf + len, p, (size_t)nd);
    len += nd;
  } else {
    memcpy(buf + len, p, (size_t)(nd - dec));
    len += nd - dec;
    if (dec) {
      buf[len++] = '.';
      memcpy(buf + len, p + nd - dec, (size_t)dec);
      len += dec;
    }
  }
  out_put(o, buf, (size_t)len);
}

static void out_key(JsonOut *o, const char *key) {
  string_text(o, key);
  out_put(o, ":", 1);
}

/* the text written, as a raw item that takes the buffer over (cJSON_Delete frees it
 * through the hooks: free, outside the arena); NULL out of memory, and cJSON then leaves
 * the key out */
static cJSON *out_raw(JsonOut *o) {
  out_put(o, "", 0);
  cJSON *raw = o->failed ? NULL : cJSON_CreateRaw("");
  if (!raw) {
    free(o->buf);
    return NULL;
  }
  o->buf[o->len] = '\0';
  cJSON_free(raw->valuestring);
  raw->valuestring = o->buf;
  return raw;
}


/* the lines along the arm in its x-z plane, offset across it by side x each module's
 * radius (side 0: the centerline; -1, +1: toward the planar arm's actuators 1, 2), ppm
 * points a module, (x, z) each: centerline [[x, z]...] into o, and the actuators'
 * [[[x, z]...] x 2] into act; the module's map evaluated once for the three */
static void outline(const ArmModel *m, const double *q, int ppm, cJSON *o) {
  static const double sides[3] = {0, -1, 1};
  JsonOut line[3] = {{0}, {0}, {0}};
  for (int l = 0; l < 3; l++) out_put(&line[l], "[", 1);
  double P[3] = {0, 0, 0}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int k = 0; k < m->n; k++) {
    const double r = m->sec[m->section_of[k]].radius;
    const double ox[3] = {sides[0] * r, sides[1] * r, sides[2] * r};
    for (int i = k ? 1 : 0; i < ppm; i++) {
      double x[9];
      arm_module_points(m, q, k, P, R, (double)i / (ppm - 1), ox, 3, x);
      for (int l = 0; l < 3; l++) {
        out_put(&line[l], k || i ? ",[" : "[", k || i ? 2 : 1);
        out_um(&line[l], x[3 * l]);
        out_put(&line[l], ",", 1);
        out_um(&line[l], x[3 * l + 2]);
        out_put(&line[l], "]", 1);
      }
    }
    double tip[3], Rt[9];
    arm_module_point(m, q, k, P, R, 1, 0, 0, tip, Rt);
    memcpy(P, tip, sizeof P);
    memcpy(R, Rt, sizeof R);
  }
  for (int l = 0; l < 3; l++) out_put(&line[l], "]", 1);
  cJSON_AddItemToObject(o, "centerline", out_raw(&line[0]));
  cJSON *act = cJSON_AddArrayToObject(o, "actuators");
  cJSON_AddItemToArray(act, out_raw(&line[1]));
  cJSON_AddItemToArray(act, out_raw(&line[2]));
}

/* --- the scene, for the page: the renderer's own primitives --- */

static cJSON *color(ArmColor c) {
  char hex[8];
  snprintf(hex, sizeof hex, "#%02x%02x%02x", (int)(c.r * 255 + 0.5f), (int)(c.g * 255 + 0.5f),
           (int)(c.b * 255 + 0.5f));
  return cJSON_CreateString(hex);
}

static void out_point(JsonOut *o, const float *p) {
  out_put(o, "[", 1);
  for (int i = 0; i < 3; i++) {
    if (i) out_put(o, ",", 1);
    out_um(o, p[i]);
  }
  out_put(o, "]", 1);
}

/* {"kind": ..., "tag": ..., "color": "#rrggbb", then the caller's keys */
static void out_primitive(JsonOut *o, int first, const char *kind, ArmTag tag, ArmColor c) {
  char hex[8];
  snprintf(hex, sizeof hex, "#%02x%02x%02x", (int)(c.r * 255 + 0.5f), (int)(c.g * 255 + 0.5f),
           (int)(c.b * 255 + 0.5f));
  out_put(o, first ? "{" : ",{", first ? 1 : 2);
  out_key(o, "kind");
  string_text(o, kind);
  out_put(o, ",", 1);
  out_key(o, "tag");
  string_text(o, arm_tag_name(tag));
  out_put(o, ",", 1);
  out_key(o, "color");
  string_text(o, hex);
}

/* the scene's static primitives (the clamp, the arrow, the grid) or the others, in the
 * order a painter draws them: flat boxes, solid boxes, tubes, spheres, cones */
static cJSON *primitives(const ArmScene *s, int want_static) {
  JsonOut o = {0};
  int first = 1;
  out_put(&o, "[", 1);
  for (int pass = 0; pass < 2; pass++)
    for (int i = 0; i < s->nboxes; i++) {
      const ArmBox *b = &s->boxes[i];
      if (arm_tag_is_static(b->tag) != want_static || (b->lo[2] == b->hi[2]) != (pass == 0)) continue;
      out_primitive(&o, first, "box", b->tag, b->color);
      first = 0;
      out_put(&o, ",", 1);
      out_key(&o, "lo");
      out_point(&o, b->lo);
      out_put(&o, ",", 1);
      out_key(&o, "hi");
      out_point(&o, b->hi);
      out_put(&o, "}", 1);
    }
  for (int i = 0; i < s->ntubes; i++) {
    const ArmTube *t = &s->tubes[i];
    if (arm_tag_is_static(t->tag) != want_static) continue;
    out_primitive(&o, first, "tube", t->tag, t->color);
    first = 0;
    out_put(&o, ",", 1);
    out_key(&o, "radius");
    out_number(&o, t->radius);
    out_put(&o, ",", 1);
    out_key(&o, "points");
    out_put(&o, "[", 1);
    for (int k = 0; k < t->count; k++) {
      if (k) out_put(&o, ",", 1);
      out_point(&o, s->points[t->first + k]);
    }
    out_put(&o, "]}", 2);
  }
  for (int i = 0; i < s->nspheres; i++) {
    const ArmSphere *sp = &s->spheres[i];
    if (arm_tag_is_static(sp->tag) != want_static) continue;
    out_primitive(&o, first, "sphere", sp->tag, sp->color);
    first = 0;
    out_put(&o, ",", 1);
    out_key(&o, "center");
    out_point(&o, sp->center);
    out_put(&o, ",", 1);
    out_key(&o, "radius");
    out_number(&o, sp->radius);
    out_put(&o, "}", 1);
  }
  for (int i = 0; i < s->ncones; i++) {
    const ArmCone *k = &s->cones[i];
    if (arm_tag_is_static(k->tag) != want_static) continue;
    out_primitive(&o, first, "cone", k->tag, k->color);
    first = 0;
    out_put(&o, ",", 1);
    out_key(&o, "base");
    out_point(&o, k->base);
    out_put(&o, ",", 1);
    out_key(&o, "apex");
    out_point(&o, k->apex);
    out_put(&o, ",", 1);
    out_key(&o, "radius");
    out_number(&o, k->radius);
    out_put(&o, "}", 1);
  }
  out_put(&o, "]", 1);
  return out_raw(&o);
}

char *arm_json_scene(const ArmScene *s, const ArmCamera *cam) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddItemToObject(o, "background", color(s->background));
  cJSON *c = cJSON_AddObjectToObject(o, "camera");
  cJSON_AddNumberToObject(c, "width", cam->width);
  cJSON_AddNumberToObject(c, "height", cam->height);
  cJSON_AddItemToObject(c, "view_proj", cJSON_CreateFloatArray(cam->view_proj, 16));
  /* the same camera as parameters, for a page that orbits it (and asks frame.png?camera=) */
  cJSON_AddNumberToObject(c, "azimuth_deg", cam->azimuth_deg);
  cJSON_AddNumberToObject(c, "elevation_deg", cam->elevation_deg);
  cJSON_AddNumberToObject(c, "distance_m", cam->distance_m);
  cJSON_AddNumberToObject(c, "fov_deg", cam->fov_deg);
  cJSON_AddItemToObject(c, "target", cJSON_CreateDoubleArray(cam->target, 3));
  int x0, y0, x1, y1;
  arm_legend_rect(cam->width, cam->height, &x0, &y0, &x1, &y1);
  cJSON *leg = cJSON_AddObjectToObject(o, "legend");
  const double rect[4] = {x0, y0, x1, y1};
  cJSON_AddItemToObject(leg, "rect", cJSON_CreateDoubleArray(rect, 4));
  cJSON_AddNumberToObject(leg, "p_min", s->p_min);
  cJSON_AddNumberToObject(leg, "p_max", s->p_max);
  /* the colour map at 33 stops: linear in between, within 0.3/255 of it */
  cJSON *stops = cJSON_AddArrayToObject(leg, "stops");
  for (int k = 0; k <= 32; k++) cJSON_AddItemToArray(stops, color(arm_colormap(k / 32.0)));
  cJSON_AddItemToObject(o, "primitives", primitives(s, 1));
  char *doc = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return doc;
}

/* --- the state document's tree, from a bump arena of its thread ---
 * Its 1500 or so nodes and keys, each a malloc and a free, cost a third of a document
 * when ticks on several threads build them at once (make bench). Between tree_begin and
 * tree_end the thread's cJSON allocations come from its arena (kept for the thread's
 * life) and their frees are nothing; past the arena's end, and on every other thread or
 * outside, they are malloc and free. The tree never leaves arm_json_state. */
typedef struct { char *base; size_t used, cap; int active; } TreeArena;
/* the thread's arena, by a key rather than _Thread_local: this file's plugin would then
 * need the dynamic loader itself (__tls_get_addr), a library the package names nowhere */
static pthread_key_t tree_key;
static pthread_once_t tree_once = PTHREAD_ONCE_INIT;
static int tree_hooked;

static TreeArena *tree_active(void) {
  TreeArena *a = pthread_getspecific(tree_key);
  return a && a->active ? a : NULL;
}

static void *tree_malloc(size_t n) {
  TreeArena *a = tree_active();
  const size_t need = (n + 15) & ~(size_t)15;
  if (a && a->cap - a->used >= need) {
    void *p = a->base + a->used;
    a->used += need;
    return p;
  }
  return malloc(n);
}

static void tree_free(void *p) {
  const TreeArena *a = tree_active();
  if (a && (char *)p >= a->base && (char *)p < a->base + a->cap) return;
  free(p);
}

static void tree_arena_free(void *arg) {
  TreeArena *a = arg;
  free(a->base);
  free(a);
}

static void tree_init(void) {
  if (pthread_key_create(&tree_key, tree_arena_free) != 0) return;
  cJSON_Hooks hooks = {tree_malloc, tree_free};
  cJSON_InitHooks(&hooks);
  tree_hooked = 1;
}

void arm_json_init(void) { pthread_once(&tree_once, tree_init); }

static void tree_begin(void) {
  if (!tree_hooked) return;
  TreeArena *a = pthread_getspecific(tree_key);
  if (!a && (a = calloc(1, sizeof *a))) {
    a->cap = 256 << 10; /* a 30-module document's tree, about 150 KiB, fits */
    if (!(a->base = malloc(a->cap)) || pthread_setspecific(tree_key, a)) {
      free(a->base);
      free(a);
      a = NULL;
    }
  }
  if (a) {
    a->used = 0;
    a->active = 1;
  }
}

static void tree_end(void) {
  TreeArena *a = tree_hooked ? pthread_getspecific(tree_key) : NULL;
  if (a) a->active = 0;
}

/* --- the follow mode --- */

static void number_or_null(cJSON *o, const char *key, double v) {
  if (isfinite(v)) cJSON_AddNumberToObject(o, key, v);
  else cJSON_AddNullToObject(o, key);
}

/* "follow": {...} into o (arm_json_follow's keys); with spec, what was asked too */
static cJSON *follow_add(cJSON *o, const ArmFollowState *st, const ArmFollowSpec *spec) {
  cJSON *f = o ? cJSON_AddObjectToObject(o, "follow") : cJSON_CreateObject();
  cJSON_AddBoolToObject(f, "active", st->active);
  if (!st->active) {
    if (st->stopped) cJSON_AddStringToObject(f, "stopped", st->stopped);
    else cJSON_AddNullToObject(f, "stopped");
    return f;
  }
  cJSON_AddStringToObject(f, "kind", st->kind == ARM_FOLLOW_CIRCLE ? "circle" : "path");
  cJSON_AddNumberToObject(f, "t", st->t);
  cJSON_AddItemToObject(f, "target", cJSON_CreateDoubleArray(st->target, 3));
  cJSON_AddItemToObject(f, "tip", cJSON_CreateDoubleArray(st->tip, 3));
  number_or_null(f, "error_m", st->error_m);
  number_or_null(f, "rms_error_m", st->rms_error_m);
  cJSON_AddBoolToObject(f, "saturated", st->saturated);
  cJSON_AddBoolToObject(f, "done", st->done);
  cJSON_AddNumberToObject(f, "ticks", (double)st->ticks);
  cJSON_AddNumberToObject(f, "rate_hz", st->rate_hz);
  cJSON_AddNumberToObject(f, "period_s", st->period);
  if (spec) {
    if (spec->kind == ARM_FOLLOW_CIRCLE) {
      cJSON *c = cJSON_AddObjectToObject(f, "circle");
      cJSON_AddItemToObject(c, "center", cJSON_CreateDoubleArray(spec->center, 3));
      cJSON_AddNumberToObject(c, "radius", spec->radius);
      cJSON_AddItemToObject(c, "normal", cJSON_CreateDoubleArray(spec->normal, 3));
    } else {
      cJSON_AddBoolToObject(f, "repeat", spec->period > 0);
    }
    cJSON *rows = cJSON_AddArrayToObject(f, "path");
    for (int k = 0; k < spec->nrows; k++) cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(spec->rows + 4 * k, 4));
  }
  return f;
}

char *arm_json_follow(const ArmFollowState *st, const ArmFollowSpec *spec) {
  cJSON *f = follow_add(NULL, st, spec);
  char *s = cJSON_PrintUnformatted(f);
  cJSON_Delete(f);
  return s;
}

char *arm_json_state(const ArmModel *m, const double *q, double t, const double *p,
                     const ArmStateInfo *info, const ArmScene *scene) {
  tree_begin();
  cJSON *o = cJSON_CreateObject();
  if (info->id) cJSON_AddStringToObject(o, "id", info->id);
  cJSON_AddNumberToObject(o, "seq", (double)info->seq);
  cJSON_AddNumberToObject(o, "t", t);
  arm_json_add_arm(o, m, q, p);
  /* the commands beside the chambers' pressures (under supply ideal the same) */
  cJSON_AddItemToObject(o, "pressures_cmd", cJSON_CreateDoubleArray(info->p_cmd ? info->p_cmd : p, m->np));
  if (m->dim == 3) { /* an arm in its x-z plane: its centerline and its two sides' actuators */
    /* enough points that arcs look smooth on a canvas, about 100 per polyline at most */
    int ppm = 96 / m->n + 1;
    if (ppm > 16) ppm = 16;
    if (ppm < 2) ppm = 2;
    outline(m, q, ppm, o);
  }
  cJSON *model = cJSON_AddObjectToObject(o, "model");
  cJSON_AddStringToObject(model, "arm", arm_kind_name(m->arm));
  cJSON_AddStringToObject(model, "preset", m->par.preset);
  cJSON_AddNumberToObject(model, "modules", m->n);
  const double *g = m->gravity;
  cJSON_AddBoolToObject(model, "gravity", g[0] != 0 || g[1] != 0 || g[2] != 0);
  /* the pressures' names, in the order of "pressures": p1, p2 or p_J_A */
  const char *names[ARM_MAX_PRESSURES];
  for (int i = 0; i < m->np; i++) names[i] = m->view.pressure[i];
  cJSON_AddItemToObject(model, "pressure_names", cJSON_CreateStringArray(names, m->np));
  cJSON *ms = cJSON_AddArrayToObject(model, "sections");
  for (int j = 0; j < m->nsec; j++) {
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "modules", m->sec[j].n);
    cJSON_AddNumberToObject(e, "actuators", m->sec[j].actuators);
    cJSON_AddItemToObject(e, "actuator_angles_deg",
                          cJSON_CreateDoubleArray(m->par.sections[j].actuator_angles_deg, m->sec[j].actuators));
    cJSON_AddNumberToObject(e, "actuator_radius", m->sec[j].radius);
    cJSON_AddNumberToObject(e, "sleeve_diameter", m->par.sections[j].sleeve_diameter);
    cJSON_AddItemToArray(ms, e);
  }
  /* the first section's under the planar document's names (l = 2 r, D) */
  cJSON_AddNumberToObject(model, "rod_length", 2 * m->sec[0].radius);
  cJSON_AddNumberToObject(model, "sleeve_diameter", m->par.sections[0].sleeve_diameter);
  cJSON_AddItemToObject(o, "loads", arm_loads_json(info->loads, info->nloads));
  /* the world as it is now: the obstacles in place (a session's moved ones), the free
   * objects where they are (the document's form, at their poses now) */
  cJSON_AddItemToObject(o, "obstacles", arm_obstacles_json(info->obstacles, info->obstacles ? info->nobstacles : 0));
  ArmObject objs[ARM_MAX_OBJECTS];
  const int nobj = info->object_poses ? m->nobj : 0;
  for (int i = 0; i < nobj; i++) {
    objs[i] = m->par.objects[i];
    memcpy(objs[i].position, info->object_poses + 7 * i, 3 * sizeof(double));
    memcpy(objs[i].orientation, info->object_poses + 7 * i + 3, 4 * sizeof(double));
  }
  cJSON_AddItemToObject(o, "objects", arm_objects_json(objs, nobj));
  if (info->contact_force) {
    cJSON_AddNumberToObject(o, "contact_count", info->contact_count);
    cJSON_AddItemToObject(o, "contact_force", cJSON_CreateDoubleArray(info->contact_force, m->nsec));
    cJSON *cs = cJSON_AddArrayToObject(o, "contacts");
    for (int i = 0; i < info->ncontacts; i++) {
      const ArmContact *c = &info->contacts[i];
      cJSON *e = cJSON_CreateObject();
      cJSON_AddNumberToObject(e, "module", c->module + 1);
      cJSON_AddNumberToObject(e, "obstacle", c->obstacle + 1);
      cJSON_AddItemToObject(e, "point", cJSON_CreateDoubleArray(c->x, 3));
      cJSON_AddItemToObject(e, "normal", cJSON_CreateDoubleArray(c->normal, 3));
      cJSON_AddNumberToObject(e, "depth", c->depth);
      cJSON_AddNumberToObject(e, "fn", c->fn);
      cJSON_AddItemToObject(e, "ft", cJSON_CreateDoubleArray(c->ft, 3));
      cJSON_AddItemToArray(cs, e);
    }
  }
  cJSON_AddItemToObject(model, "obstacles", arm_obstacles_json(m->par.obstacles, m->par.nobstacles));
  cJSON *lim = cJSON_AddObjectToObject(o, "limits");
  cJSON_AddNumberToObject(lim, "p_min", m->par.p_min);
  cJSON_AddNumberToObject(lim, "p_max", m->par.p_max);
  cJSON_AddNumberToObject(lim, "p_atm", m->par.p_atm);
  if (scene) { /* what moves, as the renderer draws it; the rest is in .../scene */
    cJSON *sc = cJSON_AddObjectToObject(o, "scene");
    cJSON_AddItemToObject(sc, "primitives", primitives(scene, 0));
    double marks[ARM_MAX_PRESSURES];
    for (int i = 0; i < m->np; i++) marks[i] = (p[i] - scene->p_min) / (scene->p_max - scene->p_min);
    cJSON_AddItemToObject(sc, "legend_marks", cJSON_CreateDoubleArray(marks, m->np));
  }
  cJSON *h = cJSON_AddObjectToObject(o, "solver");
  cJSON_AddStringToObject(h, "status", info->status ? info->status : "ok");
  cJSON_AddNumberToObject(h, "realtime_factor", info->realtime_factor);
  cJSON_AddNumberToObject(h, "lag_s", info->lag_s);
  if (info->error && *info->error) cJSON_AddStringToObject(h, "last_error", info->error);
  else cJSON_AddNullToObject(h, "last_error");
  if (info->follow) follow_add(o, info->follow, NULL);
  char *s = arm_json_print(o);
  cJSON_Delete(o);
  tree_end();
  return s;
}

char *arm_json_error(int status, const char *message, const char *field) {
  cJSON *o = cJSON_CreateObject();
  cJSON *e = cJSON_AddObjectToObject(o, "error");
  cJSON_AddNumberToObject(e, "status", status);
  cJSON_AddStringToObject(e, "message", message);
  if (field && *field) cJSON_AddStringToObject(e, "field", field);
  char *s = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_health(int sessions, int max_sessions, double uptime_s, const char *renderer) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "status", "ok");
  cJSON_AddNumberToObject(o, "sessions", sessions);
  cJSON_AddNumberToObject(o, "max_sessions", max_sessions);
  cJSON_AddNumberToObject(o, "uptime_s", uptime_s);
  cJSON_AddStringToObject(o, "renderer", renderer ? renderer : "");
  char *s = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return s;
}

/* an empty key still needs a name in an error's field */
static const char *key_name(const char *key) { return *key ? key : "(empty key)"; }

static void line_col(const char *text, const char *at, int *line, int *col) {
  *line = 1;
  *col = 1;
  for (const char *c = text; c < at && *c; c++) {
    if (*c == '\n') { (*line)++; *col = 1; }
    else (*col)++;
  }
}

/* an object, no duplicate keys; NULL with the reason (field "body", or the key said
 * twice) otherwise */
static cJSON *parse_body(const char *body, ArmError *err) {
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithOpts(body, &end, 1);
  if (!root) {
    int line, col;
    line_col(body, end ? end : body, &line, &col);
    arm_fail(err, "body", "malformed JSON at line %d, column %d", line, col);
    return NULL;
  }
  if (!cJSON_IsObject(root)) {
    arm_fail(err, "body", "the body must be a JSON object");
    cJSON_Delete(root);
    return NULL;
  }
  for (const cJSON *a = root->child; a; a = a->next)
    for (const cJSON *b = a->next; b; b = b->next)
      if (strcmp(a->string, b->string) == 0) {
        arm_fail(err, key_name(a->string), "%s: duplicate key", key_name(a->string));
        cJSON_Delete(root);
        return NULL;
      }
  return root;
}

int arm_json_parse_pressures(const char *body, int np, double *p, ArmError *err) {
  cJSON *root = parse_body(body, err);
  if (!root) return -1;
  int rc = -1, have[2] = {0, 0}, vector = 0;
  for (const cJSON *it = root->child; it; it = it->next) {
    const char *key = key_name(it->string);
    if (!strcmp(it->string, "pressures")) {
      if (!cJSON_IsArray(it) || cJSON_GetArraySize(it) != np) {
        arm_fail(err, key, "pressures: expects a list of %d numbers of kPa", np);
        goto done;
      }
      int i = 0;
      for (const cJSON *x = it->child; x; x = x->next, i++) {
        if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble)) {
          arm_fail(err, key, "pressures[%d]: expects a finite number of kPa", i);
          goto done;
        }
        p[i] = x->valuedouble;
      }
      vector = 1;
      continue;
    }
    int k = np != 2 ? -1 : !strcmp(it->string, "p1") ? 0 : !strcmp(it->string, "p2") ? 1 : -1;
    if (k < 0 && np != 2) { arm_fail(err, key, "%s: unknown key (expected pressures)", key); goto done; }
    if (k < 0) { arm_fail(err, key, "%s: unknown key (expected p1, p2)", key); goto done; }
    if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble)) {
      arm_fail(err, key, "%s: expects a finite number of kPa", key);
      goto done;
    }
    p[k] = it->valuedouble;
    have[k] = 1;
  }
  if (vector && (have[0] || have[1])) {
    arm_fail(err, "pressures", "pressures: give either p1, p2 or pressures");
    goto done;
  }
  if (!vector && (!have[0] || !have[1])) {
    const char *missing = np != 2 ? "pressures" : have[0] ? "p2" : "p1";
    arm_fail(err, missing, "%s: required (kPa absolute)", missing);
    goto done;
  }
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}

int arm_json_parse_inverse(const char *body, int nsec, int *section, double *target, ArmError *err) {
  cJSON *root = parse_body(body, err);
  if (!root) return -1;
  int rc = -1, have = 0, shape = 0;
  double s = NAN, kappa = NAN, phi = 0;
  *section = -1;
  for (const cJSON *it = root->child; it; it = it->next) {
    const char *key = key_name(it->string);
    if (!strcmp(it->string, "tip")) {
      if (!cJSON_IsArray(it) || cJSON_GetArraySize(it) != 3) {
        arm_fail(err, key, "tip: expects [x, y, z] in m");
        goto done;
      }
      int i = 0;
      for (const cJSON *x = it->child; x; x = x->next, i++) {
        if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble) || fabs(x->valuedouble) > 100) {
          arm_fail(err, key, "tip[%d]: expects a finite number of m in [-100, 100]", i);
          goto done;
        }
        target[i] = x->valuedouble;
      }
      have = 1;
      continue;
    }
    double *dst = !strcmp(it->string, "s") ? &s : !strcmp(it->string, "kappa") ? &kappa
                : !strcmp(it->string, "phi_deg") ? &phi : NULL;
    const int is_section = !strcmp(it->string, "section");
    if (!dst && !is_section) {
      arm_fail(err, key, "%s: unknown key (expected tip, or section, s, kappa, phi_deg)", key);
      goto done;
    }
    if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble)) {
      arm_fail(err, key, "%s: expects a finite number", key);
      goto done;
    }
    if (is_section) {
      if (it->valuedouble != floor(it->valuedouble) || it->valuedouble < 1 || it->valuedouble > nsec) {
        arm_fail(err, key, "section: expects a whole number in 1..%d", nsec);
        goto done;
      }
      *section = (int)it->valuedouble - 1;
    } else {
      *dst = it->valuedouble;
    }
    shape = 1;
  }
  if (have == shape) {
    arm_fail(err, "tip", "tip: give either tip, or section with s and kappa");
    goto done;
  }
  if (shape) {
    if (*section < 0) { arm_fail(err, "section", "section: required (1..%d)", nsec); goto done; }
    if (!(s > 1e-3 && s <= 10)) { arm_fail(err, "s", "s: required, m in (0.001, 10]"); goto done; }
    if (!(kappa >= 0 && kappa <= 1000)) { arm_fail(err, "kappa", "kappa: required, 1/m in [0, 1000]"); goto done; }
    target[0] = s;
    target[1] = kappa * s * cos(phi * M_PI / 180);
    target[2] = kappa * s * sin(phi * M_PI / 180);
  }
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}

char *arm_json_inverse_answer(int reachable, const double *reached, const double *p, int np) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddBoolToObject(o, "reachable", reachable);
  cJSON_AddItemToObject(o, "reached", cJSON_CreateDoubleArray(reached, 3));
  cJSON_AddItemToObject(o, "pressures", cJSON_CreateDoubleArray(p, np));
  char *s = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return s;
}

int arm_json_parse_session(const char *body, const ArmParams *defaults, const char *worlds_dir, ArmParams *out,
                           ArmWorld *world, int *status, ArmError *err) {
  *out = *defaults;
  memset(world, 0, sizeof *world);
  *status = 400;
  if (!body || !*body) return 0;
  cJSON *root = parse_body(body, err);
  if (!root) return -1;
  int rc = -1;
  const cJSON *preset = cJSON_GetObjectItemCaseSensitive(root, "preset");
  if (preset) {
    if (!cJSON_IsString(preset)) {
      arm_fail(err, "preset", "preset: expects a string (paper, consistent)");
      goto done;
    }
    if (arm_params_preset(out, preset->valuestring, err)) goto done;
  }
  /* a world over the preset (the body's, else consistent), as `--world` over `--preset`:
   * the server's own parameters are not its base, so that a world is the same world on
   * every server; the body's other keys are laid over it */
  const cJSON *wj = cJSON_GetObjectItemCaseSensitive(root, "world");
  if (wj) {
    if (!cJSON_IsString(wj) || !wj->valuestring[0] || strlen(wj->valuestring) >= sizeof world->name) {
      arm_fail(err, "world", "world: expects a world's name, 1..%d characters (GET /api/worlds lists them)",
               (int)sizeof world->name - 1);
      goto done;
    }
    if (!preset && arm_params_preset(out, "consistent", err)) goto done;
    const int got = arm_worlds_load(worlds_dir, wj->valuestring, out, world, err);
    if (got) {
      *status = got == ARM_WORLD_UNKNOWN ? 404 : 500;
      goto done;
    }
    snprintf(world->name, sizeof world->name, "%s", wj->valuestring);
  }
  /* the arm and its sections next: the modules and the parameters are laid over them */
  const cJSON *arm = cJSON_GetObjectItemCaseSensitive(root, "arm");
  if (arm) {
    if (!cJSON_IsString(arm)) {
      arm_fail(err, "arm", "arm: expects a string (planar, section, octarm)");
      goto done;
    }
    if (arm_params_set_name(out, "arm", arm->valuestring, err)) goto done;
  }
  const cJSON *secs = cJSON_GetObjectItemCaseSensitive(root, "sections");
  if (secs) {
    if (!cJSON_IsNumber(secs) || secs->valuedouble != floor(secs->valuedouble) || fabs(secs->valuedouble) > 1e6) {
      arm_fail(err, "sections", "sections: expects a whole number (1..%d with arm octarm)", ARM_MAX_SECTIONS);
      goto done;
    }
    if (arm_params_set_sections(out, (int)secs->valuedouble, err)) goto done;
  }
  for (const cJSON *it = root->child; it; it = it->next) {
    const char *key = key_name(it->string);
    if (!strcmp(key, "preset") || !strcmp(key, "world") || !strcmp(key, "arm") || !strcmp(key, "sections")) continue;
    if (!strcmp(key, "modules")) {
      if (!cJSON_IsNumber(it) || it->valuedouble != floor(it->valuedouble) ||
          it->valuedouble < 1 || it->valuedouble > ARM_MAX_SECTION_MODULES) {
        arm_fail(err, key, "modules: expects a whole number in 1..%d (of each section)", ARM_MAX_SECTION_MODULES);
        goto done;
      }
      arm_params_set_section_modules(out, (int)it->valuedouble);
    } else if (!strcmp(key, "gravity")) { /* hanging (the defaults' own, when they hang), or none */
      if (!cJSON_IsBool(it)) { arm_fail(err, key, "gravity: expects true or false"); goto done; }
      const double g = defaults->gravity_vector[2];
      out->gravity_vector[0] = out->gravity_vector[1] = 0;
      out->gravity_vector[2] = cJSON_IsTrue(it) ? (g > 0 ? g : 9.81) : 0;
    } else if (!strcmp(key, "params")) {
      if (!cJSON_IsObject(it)) {
        arm_fail(err, key, "params: expects an object (a parameter document)");
        goto done;
      }
      char *doc = cJSON_PrintUnformatted(it);
      int bad = arm_params_apply_json(out, doc, 0, err);
      free(doc);
      if (bad) {
        /* the key inside the document, as the request names it: params.stiffness.k0 */
        char field[ARM_FIELD_SZ] = "params";
        if (err->field[0]) {
          strncat(field, ".", sizeof field - strlen(field) - 1);
          strncat(field, err->field, sizeof field - strlen(field) - 1);
        }
        memcpy(err->field, field, sizeof field);
        arm_error_prefix(err, "params: ");
        goto done;
      }
    } else {
      arm_fail(err, key, "%s: unknown key (expected preset, world, arm, sections, modules, gravity, params)", key);
      goto done;
    }
  }
  if (arm_params_resolve(out, err)) goto done;  /* the field is the key at fault */
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}

/* a list of n finite numbers within [-lim, lim] at it, into v; -1 with err (400 for
 * its form, 422 for a value) naming field */
static int number_list(const cJSON *it, int n, double lim, const char *field, const char *what, double *v,
                       int *status, ArmError *err) {
  if (!cJSON_IsArray(it) || cJSON_GetArraySize(it) != n) {
    *status = 400;
    return arm_fail(err, field, "%s: expects %s", field, what);
  }
  int i = 0;
  for (const cJSON *x = it->child; x; x = x->next, i++) {
    if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble)) {
      *status = 400;
      return arm_fail(err, field, "%s[%d]: expects a finite number (%s)", field, i, what);
    }
    if (fabs(x->valuedouble) > lim) {
      *status = 422;
      return arm_fail(err, field, "%s[%d]: %g is outside [-%g, %g]", field, i, x->valuedouble, lim, lim);
    }
    v[i] = x->valuedouble;
  }
  return 0;
}

#define FOLLOW_COORD_MAX 10.0   /* m, a target's coordinates */
#define FOLLOW_T_MAX 3600.0     /* s, a path's last time, a circle's period */
#define FOLLOW_PERIOD_MIN 0.5   /* s, a circle's period */
#define FOLLOW_RADIUS_MAX 2.0   /* m */
#define FOLLOW_RATE_MIN 10.0    /* Hz, the controller's ticks */
#define FOLLOW_RATE_MAX 1000.0
#define FOLLOW_RATE_DEFAULT 50.0

static int follow_circle(const cJSON *c, int planar, ArmFollowSpec *spec, int *status, ArmError *err) {
  if (!cJSON_IsObject(c)) {
    *status = 400;
    return arm_fail(err, "circle", "circle: expects {\"center\": [x, y, z], \"radius\": m, \"period\": s, \"normal\": [nx, ny, nz]}");
  }
  int have_center = 0, have_radius = 0, have_period = 0, have_normal = 0;
  double n[3] = {0, 0, 1};
  if (planar) n[1] = 1, n[2] = 0; /* the planar arm's x-z plane */
  for (const cJSON *it = c->child; it; it = it->next) {
    const char *key = key_name(it->string);
    for (const cJSON *b = it->next; b; b = b->next)
      if (!strcmp(it->string, b->string)) {
        *status = 400;
        return arm_fail(err, "circle", "circle.%s: duplicate key", key);
      }
    if (!strcmp(key, "center")) {
      if (number_list(it, 3, FOLLOW_COORD_MAX, "circle.center", "[x, y, z] in m", spec->center, status, err)) return -1;
      have_center = 1;
    } else if (!strcmp(key, "normal")) {
      if (number_list(it, 3, 1e6, "circle.normal", "[nx, ny, nz], not all zero", n, status, err)) return -1;
      have_normal = 1;
    } else if (!strcmp(key, "radius") || !strcmp(key, "period")) {
      char field[32];
      snprintf(field, sizeof field, "circle.%s", key);
      if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble)) {
        *status = 400;
        return arm_fail(err, field, "%s: expects a finite number of %s", field, key[0] == 'r' ? "m" : "s");
      }
      const double v = it->valuedouble;
      if (key[0] == 'r' && !(v > 0 && v <= FOLLOW_RADIUS_MAX)) {
        *status = 422;
        return arm_fail(err, field, "%s: %g m is outside (0, %g] m", field, v, FOLLOW_RADIUS_MAX);
      }
      if (key[0] == 'p' && !(v >= FOLLOW_PERIOD_MIN && v <= FOLLOW_T_MAX)) {
        *status = 422;
        return arm_fail(err, field, "%s: %g s is outside [%g, %g] s", field, v, FOLLOW_PERIOD_MIN, FOLLOW_T_MAX);
      }
      if (key[0] == 'r') spec->radius = v, have_radius = 1;
      else spec->period = v, have_period = 1;
    } else {
      *status = 400;
      return arm_fail(err, "circle", "circle.%s: unknown key (expected center, radius, period, normal)", key);
    }
  }
  const char *missing = !have_center ? "circle.center" : !have_radius ? "circle.radius" : !have_period ? "circle.period" : NULL;
  if (missing) {
    *status = 400;
    return arm_fail(err, missing, "%s: required", missing);
  }
  const double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(nn > 1e-9)) {
    *status = 422;
    return arm_fail(err, "circle.normal", "circle.normal: a zero vector has no direction");
  }
  for (int i = 0; i < 3; i++) n[i] /= nn;
  if (planar && (fabs(n[0]) > 1e-9 || fabs(n[2]) > 1e-9)) {
    *status = 422;
    return arm_fail(err, "circle.normal", "circle.normal: the planar arm's tip moves in its x-z plane: the normal is "
                    "[0, 1, 0] (or [0, -1, 0])");
  }
  if (planar && spec->center[1] != 0) {
    *status = 422;
    return arm_fail(err, "circle.center", "circle.center[1]: the planar arm's tip moves in its x-z plane: y is 0, not %g",
                    spec->center[1]);
  }
  (void)have_normal;
  memcpy(spec->normal, n, sizeof n);
  /* u, v: the circle's plane, u the axis least along n made square to it, v = n x u */
  double e[3] = {1, 0, 0};
  if (fabs(n[0]) > 0.9) e[0] = 0, e[1] = 1;
  const double en = e[0] * n[0] + e[1] * n[1] + e[2] * n[2];
  double u[3] = {e[0] - en * n[0], e[1] - en * n[1], e[2] - en * n[2]};
  const double un = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (int i = 0; i < 3; i++) u[i] /= un;
  const double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  const int K = ARM_FOLLOW_CIRCLE_ROWS - 1;
  for (int k = 0; k <= K; k++) {
    const double a = 2 * M_PI * k / K, ca = cos(a), sa = sin(a);
    double *row = spec->rows + 4 * k;
    row[0] = spec->period * k / K;
    for (int i = 0; i < 3; i++) row[1 + i] = spec->center[i] + spec->radius * (ca * u[i] + sa * v[i]);
    if (planar) row[2] = 0; /* exactly in the plane */
  }
  spec->nrows = K + 1;
  spec->kind = ARM_FOLLOW_CIRCLE;
  return 0;
}

static int follow_path(const cJSON *it, int planar, ArmFollowSpec *spec, int *status, ArmError *err) {
  const int n = cJSON_IsArray(it) ? cJSON_GetArraySize(it) : -1;
  if (n < 2 || n > ARM_FOLLOW_MAX_ROWS) {
    *status = 400;
    return arm_fail(err, "path", "path: expects a list of 2..%d rows [t (s), x, y, z (m)]", ARM_FOLLOW_MAX_ROWS);
  }
  int k = 0;
  for (const cJSON *r = it->child; r; r = r->next, k++) {
    char field[32];
    snprintf(field, sizeof field, "path[%d]", k);
    double *row = spec->rows + 4 * k;
    if (number_list(r, 4, FOLLOW_T_MAX, field, "[t (s), x, y, z (m)]", row, status, err)) return -1;
    for (int i = 1; i < 4; i++)
      if (fabs(row[i]) > FOLLOW_COORD_MAX) {
        *status = 422;
        return arm_fail(err, field, "%s[%d]: %g m is outside [-%g, %g] m", field, i, row[i], FOLLOW_COORD_MAX, FOLLOW_COORD_MAX);
      }
    if (row[0] < 0 || (k > 0 && !(row[0] > row[-4]))) {
      *status = 422;
      return arm_fail(err, field, k ? "%s[0]: t = %g s, not after the row before's %g s (the times increase)"
                                    : "%s[0]: t = %g s is before 0 s", field, row[0], k ? row[-4] : 0.0);
    }
    if (planar && row[2] != 0) {
      *status = 422;
      return arm_fail(err, field, "%s[2]: the planar arm's tip moves in its x-z plane: y is 0, not %g", field, row[2]);
    }
  }
  spec->nrows = n;
  spec->kind = ARM_FOLLOW_PATH;
  return 0;
}

int arm_json_parse_follow(const char *body, const ArmModel *m, ArmFollowSpec *spec, int *status, ArmError *err) {
  memset(spec, 0, sizeof *spec);
  *status = 400;
  cJSON *root = parse_body(body, err);
  if (!root) return -1;
  const int planar = m->dim == 3;
  int rc = -1, repeat = 0, have_repeat = 0;
  const cJSON *circle = NULL, *path = NULL;
  spec->rate_hz = FOLLOW_RATE_DEFAULT;
  for (const cJSON *it = root->child; it; it = it->next) {
    const char *key = key_name(it->string);
    if (!strcmp(key, "circle")) circle = it;
    else if (!strcmp(key, "path")) path = it;
    else if (!strcmp(key, "repeat")) {
      if (!cJSON_IsBool(it)) { arm_fail(err, key, "repeat: expects true or false"); goto done; }
      repeat = cJSON_IsTrue(it);
      have_repeat = 1;
    } else if (!strcmp(key, "rate_hz")) {
      if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble)) { arm_fail(err, key, "rate_hz: expects a finite number of Hz"); goto done; }
      if (!(it->valuedouble >= FOLLOW_RATE_MIN && it->valuedouble <= FOLLOW_RATE_MAX)) {
        *status = 422;
        arm_fail(err, key, "rate_hz: %g Hz is outside [%g, %g] Hz", it->valuedouble, FOLLOW_RATE_MIN, FOLLOW_RATE_MAX);
        goto done;
      }
      spec->rate_hz = it->valuedouble;
    } else {
      arm_fail(err, key, "%s: unknown key (expected circle, or path and repeat; rate_hz)", key);
      goto done;
    }
  }
  if (!circle == !path) {
    arm_fail(err, circle ? "circle" : "path", "%s: give either circle {center, radius, period} or path [[t, x, y, z], ...]",
             circle ? "circle" : "path");
    goto done;
  }
  if (circle && have_repeat) { arm_fail(err, "repeat", "repeat: a circle repeats; repeat goes with a path"); goto done; }
  if (circle ? follow_circle(circle, planar, spec, status, err) : follow_path(path, planar, spec, status, err)) goto done;
  if (path) spec->period = repeat ? spec->rows[4 * (spec->nrows - 1)] : 0;
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}
