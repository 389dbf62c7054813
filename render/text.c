/* FreeType glyph cache and blending (the one file that uses FreeType). */
#include "text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <stdlib.h>
#include <string.h>

#include "model/params.h"

typedef struct Glyph {
  uint32_t code;
  int w, h, left, top, advance;  /* px */
  uint8_t *bitmap;               /* w x h coverage */
} Glyph;

/* printable ASCII, then the few others the labels use */
static const uint32_t extra[] = {0x00B0 /* degree */, 0x00B1, 0x00B5, 0x03B1, 0x03B8, 0x03BA, 0x03C6, 0x03C9, 0x2212};
#define NASCII 95
#define NGLYPHS (NASCII + (int)(sizeof extra / sizeof extra[0]))

struct ArmFont {
  Glyph g[NGLYPHS];
  int ascent;
};

ArmFont *arm_font_create(const char *path, int px, ArmError *err) {
  if (px < 6 || px > 200) {
    arm_fail(err, "", "font: size %d px is outside 6..200", px);
    return NULL;
  }
  FT_Library lib;
  FT_Face face;
  if (FT_Init_FreeType(&lib)) {
    arm_fail(err, "", "font: FreeType did not initialise");
    return NULL;
  }
  if (!path) path = ARM_FONT_DEFAULT;
  if (FT_New_Face(lib, path, 0, &face)) {
    arm_fail(err, "", "font: cannot load '%s' (Debian package fonts-dejavu-core)", path);
    FT_Done_FreeType(lib);
    return NULL;
  }
  FT_Set_Pixel_Sizes(face, 0, (FT_UInt)px);
  ArmFont *f = calloc(1, sizeof *f);
  f->ascent = (int)(face->size->metrics.ascender >> 6);
  for (int i = 0; i < NGLYPHS; i++) {
    Glyph *g = &f->g[i];
    g->code = i < NASCII ? (uint32_t)(32 + i) : extra[i - NASCII];
    if (FT_Load_Char(face, g->code, FT_LOAD_RENDER)) continue;
    FT_GlyphSlot s = face->glyph;
    g->w = (int)s->bitmap.width;
    g->h = (int)s->bitmap.rows;
    g->left = s->bitmap_left;
    g->top = s->bitmap_top;
    g->advance = (int)(s->advance.x >> 6);
    if (g->w * g->h > 0) {
      g->bitmap = malloc((size_t)g->w * g->h);
      for (int r = 0; r < g->h; r++)
        memcpy(g->bitmap + r * g->w, s->bitmap.buffer + r * s->bitmap.pitch, (size_t)g->w);
    }
  }
  FT_Done_Face(face);
  FT_Done_FreeType(lib);
  return f;
}

void arm_font_free(ArmFont *f) {
  if (!f) return;
  for (int i = 0; i < NGLYPHS; i++) free(f->g[i].bitmap);
  free(f);
}

int arm_font_ascent(const ArmFont *f) { return f->ascent; }

/* next code point of UTF-8 text, advancing *s; 0 at the end, 0xFFFD on bad bytes */
static uint32_t next_code(const char **s) {
  const unsigned char *p = (const unsigned char *)*s;
  if (!*p) return 0;
  uint32_t c;
  int n;
  if (p[0] < 0x80) { c = p[0]; n = 1; }
  else if ((p[0] & 0xE0) == 0xC0) { c = p[0] & 0x1F; n = 2; }
  else if ((p[0] & 0xF0) == 0xE0) { c = p[0] & 0x0F; n = 3; }
  else if ((p[0] & 0xF8) == 0xF0) { c = p[0] & 0x07; n = 4; }
  else { *s += 1; return 0xFFFD; }
  for (int i = 1; i < n; i++) {
    if ((p[i] & 0xC0) != 0x80) { *s += i; return 0xFFFD; }
    c = (c << 6) | (p[i] & 0x3F);
  }
  *s += n;
  return c;
}

static const Glyph *find(const ArmFont *f, uint32_t c) {
  if (c >= 32 && c < 32 + NASCII) return &f->g[c - 32];
  for (int i = NASCII; i < NGLYPHS; i++)
    if (f->g[i].code == c) return &f->g[i];
  return NULL;
}

int arm_font_width(const ArmFont *f, const char *s) {
  int w = 0;
  uint32_t c;
  while ((c = next_code(&s))) {
    const Glyph *g = find(f, c);
    if (g) w += g->advance;
  }
  return w;
}

int arm_font_draw(const ArmFont *f, uint8_t *rgba, int w, int h, int x, int y, const char *s,
                  ArmColor col) {
  const int x0 = x;
  const int cr = (int)(col.r * 255 + 0.5f), cg = (int)(col.g * 255 + 0.5f), cb = (int)(col.b * 255 + 0.5f);
  uint32_t c;
  while ((c = next_code(&s))) {
    const Glyph *g = find(f, c);
    if (!g) continue;
    for (int r = 0; r < g->h; r++) {
      int py = y - g->top + r;
      if (py < 0 || py >= h) continue;
      for (int k = 0; k < g->w; k++) {
        int px = x + g->left + k;
        if (px < 0 || px >= w) continue;
        int a = g->bitmap[r * g->w + k];
        if (!a) continue;
        uint8_t *d = rgba + 4 * ((size_t)py * w + px);
        d[0] = (uint8_t)((cr * a + d[0] * (255 - a)) / 255);
        d[1] = (uint8_t)((cg * a + d[1] * (255 - a)) / 255);
        d[2] = (uint8_t)((cb * a + d[2] * (255 - a)) / 255);
      }
    }
    x += g->advance;
  }
  return x - x0;
}
