/* Text on frames: glyphs rasterized by FreeType from a Debian font (fonts-dejavu-core),
 * cached once, alpha-blended into RGBA images. No allocation when drawing. */
#ifndef ARM_TEXT_H
#define ARM_TEXT_H

#include <stdint.h>

#include "scene.h"

#define ARM_FONT_DEFAULT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"

typedef struct ArmFont ArmFont;

/* Load the font at a pixel size (6..200). path NULL means ARM_FONT_DEFAULT. */
ArmFont *arm_font_create(const char *path, int px, ArmError *err);
void arm_font_free(ArmFont *f);

/* Draw UTF-8 text with its baseline at row y, starting at column x. Characters outside
 * printable ASCII, the degree sign and the Greek letters are skipped. Returns the
 * advance in px. */
int arm_font_draw(const ArmFont *f, uint8_t *rgba, int w, int h, int x, int y,
                  const char *utf8, ArmColor c);
int arm_font_width(const ArmFont *f, const char *utf8);
int arm_font_ascent(const ArmFont *f);   /* px above the baseline */

#endif
