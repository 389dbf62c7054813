/* libpng (the one file that uses it). Errors longjmp back here and become messages. */
#include "png.h"

#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "model/params.h"

typedef struct {
  ArmPngBuffer *out;
  int failed;
} Sink;

static void sink_write(png_structp png, png_bytep data, png_size_t n) {
  Sink *s = png_get_io_ptr(png);
  ArmPngBuffer *b = s->out;
  if (b->len + n > b->cap) {
    size_t cap = b->cap ? b->cap : 65536;
    while (cap < b->len + n) cap *= 2;
    uint8_t *grown = realloc(b->data, cap);
    if (!grown) {
      s->failed = 1;
      png_error(png, "out of memory");
    }
    b->data = grown;
    b->cap = cap;
  }
  memcpy(b->data + b->len, data, n);
  b->len += n;
}

static void sink_flush(png_structp png) { (void)png; }

/* libpng prints errors and warnings to stderr by default; the caller reports instead */
static void quiet_warning(png_structp png, png_const_charp msg) {
  (void)png;
  (void)msg;
}
static void quiet_error(png_structp png, png_const_charp msg) {
  (void)msg;
  png_longjmp(png, 1);
}

int arm_png_encode(const uint8_t *rgba, int w, int h, ArmPngMode mode, ArmPngBuffer *out,
                   ArmError *err) {
  if (w < 1 || h < 1) return arm_fail(err, "", "png: size %dx%d", w, h);
  out->len = 0;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, quiet_error, quiet_warning);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  if (!info) {
    png_destroy_write_struct(&png, NULL);
    return arm_fail(err, "", "png: out of memory");
  }
  Sink sink = {out, 0};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    out->len = 0;
    return arm_fail(err, "", "png: encoding failed%s", sink.failed ? " (out of memory)" : "");
  }
  png_set_write_fn(png, &sink, sink_write, sink_flush);
  png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (mode == ARM_PNG_FAST) {
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  } else {
    png_set_compression_level(png, 6);
  }
  png_write_info(png, info);
  png_set_filler(png, 0, PNG_FILLER_AFTER);  /* the input rows carry an alpha byte */
  for (int y = 0; y < h; y++) png_write_row(png, (png_const_bytep)(rgba + 4 * (size_t)w * y));
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  return 0;
}

void arm_png_buffer_free(ArmPngBuffer *b) {
  free(b->data);
  memset(b, 0, sizeof *b);
}

typedef struct {
  const uint8_t *data;
  size_t len, pos;
} Source;

static void source_read(png_structp png, png_bytep out, png_size_t n) {
  Source *s = png_get_io_ptr(png);
  if (s->pos + n > s->len) png_error(png, "truncated");
  memcpy(out, s->data + s->pos, n);
  s->pos += n;
}

int arm_png_decode(const uint8_t *data, size_t len, uint8_t **rgba, int *w, int *h, ArmError *err) {
  *rgba = NULL;
  if (len < 8 || png_sig_cmp(data, 0, 8)) return arm_fail(err, "", "png: not a PNG");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, quiet_error, quiet_warning);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  if (!info) {
    png_destroy_read_struct(&png, NULL, NULL);
    return arm_fail(err, "", "png: out of memory");
  }
  Source src = {data, len, 0};
  uint8_t *volatile img = NULL;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, NULL);
    free(img);
    return arm_fail(err, "", "png: corrupt or truncated");
  }
  png_set_read_fn(png, &src, source_read);
  png_read_info(png, info);
  png_uint_32 pw = png_get_image_width(png, info), ph = png_get_image_height(png, info);
  if (pw > 16384 || ph > 16384) png_error(png, "too large");
  /* whatever it holds, read 8-bit RGBA */
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xFF, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  img = malloc(4 * (size_t)pw * ph);
  if (!img) png_error(png, "out of memory");
  for (png_uint_32 y = 0; y < ph; y++) png_read_row(png, img + 4 * (size_t)pw * y, NULL);
  png_read_end(png, NULL);
  png_destroy_read_struct(&png, &info, NULL);
  *rgba = img;
  *w = (int)pw;
  *h = (int)ph;
  return 0;
}

int arm_png_read_file(const char *path, uint8_t **rgba, int *w, int *h, ArmError *err) {
  FILE *f = fopen(path, "rb");
  if (!f) return arm_fail(err, "", "png: cannot open '%s'", path);
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  uint8_t *buf = n > 0 ? malloc((size_t)n) : NULL;
  int ok = buf && fread(buf, 1, (size_t)n, f) == (size_t)n;
  fclose(f);
  int rc = ok ? arm_png_decode(buf, (size_t)n, rgba, w, h, err)
              : arm_fail(err, "", "png: cannot read '%s'", path);
  free(buf);
  return rc;
}

const char *arm_png_version(void) { return png_get_libpng_ver(NULL); }
