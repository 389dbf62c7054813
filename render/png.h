/* PNG encoding and decoding through libpng: to memory (the server's frames) or to a file
 * (written whole or not at all). */
#ifndef ARM_PNG_H
#define ARM_PNG_H

#include <stddef.h>
#include <stdint.h>

#include "model/util.h"

typedef struct ArmPngBuffer {
  uint8_t *data;               /* grows as needed, reused across frames */
  size_t len, cap;
} ArmPngBuffer;

/* Speed for streaming (zlib level 1, no row filters) or size for figures (level 6,
 * adaptive filters). */
typedef enum { ARM_PNG_FAST, ARM_PNG_SMALL } ArmPngMode;

/* Encode an RGBA image (rows from the top) as an 8-bit RGB PNG into out (len set). */
int arm_png_encode(const uint8_t *rgba, int w, int h, ArmPngMode mode, ArmPngBuffer *out,
                   ArmError *err);
void arm_png_buffer_free(ArmPngBuffer *b);


/* Decode a PNG into RGBA (malloc'd, rows from the top). */
int arm_png_decode(const uint8_t *data, size_t len, uint8_t **rgba, int *w, int *h, ArmError *err);
/* the libpng version this build runs on, e.g. "1.6.39" */
const char *arm_png_version(void);

int arm_png_read_file(const char *path, uint8_t **rgba, int *w, int *h, ArmError *err);

#endif
