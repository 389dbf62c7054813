/* Errors, number parsing, files and CSV lines (util.h). */
#include "util.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int arm_fail(ArmError *e, const char *field, const char *fmt, ...) {
  if (!e) return -1;
  snprintf(e->field, sizeof e->field, "%s", field ? field : "");
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(e->message, sizeof e->message, fmt, ap);
  va_end(ap);
  return -1;
}

void arm_error_prefix(ArmError *e, const char *fmt, ...) {
  if (!e) return;
  char head[ARM_ERR_SZ];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(head, sizeof head, fmt, ap);
  va_end(ap);
  /* head, then as much of the old message as still fits */
  const size_t cap = sizeof e->message - 1, hn = strlen(head) < cap ? strlen(head) : cap;
  size_t mn = strlen(e->message);
  if (mn > cap - hn) mn = cap - hn;
  memmove(e->message + hn, e->message, mn);
  memcpy(e->message, head, hn);
  e->message[hn + mn] = '\0';
}

void arm_error_clear(ArmError *e) {
  if (e) e->field[0] = e->message[0] = '\0';
}

int arm_parse_double(const char *text, double *out) {
  if (!text || !*text) return -1;
  char *end;
  errno = 0;
  double v = strtod(text, &end);
  if (*end != '\0' || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

int arm_parse_int(const char *text, int *out) {
  if (!text || !*text) return -1;
  char *end;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (*end != '\0' || errno || v < INT_MIN || v > INT_MAX) return -1;
  *out = (int)v;
  return 0;
}

int arm_parse_list(const char *text, double *out, int max) {
  int n = 0;
  const char *c = text;
  for (;;) {
    char tok[64];
    const char *comma = strchr(c, ',');
    size_t len = comma ? (size_t)(comma - c) : strlen(c);
    if (n == max || len >= sizeof tok) return -(n + 1);
    memcpy(tok, c, len);
    tok[len] = '\0';
    if (arm_parse_double(tok, &out[n]) != 0) return -(n + 1);
    n++;
    if (!comma) return n;
    c = comma + 1;
  }
}

uint8_t *arm_read_file(const char *path, long max_bytes, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  long n = -1;
  if (fseek(f, 0, SEEK_END) == 0) n = ftell(f);
  if (n < 0 || n > max_bytes || fseek(f, 0, SEEK_SET) != 0) {
    fclose(f);
    return NULL;
  }
  uint8_t *buf = malloc((size_t)n + 1);
  size_t got = buf ? fread(buf, 1, (size_t)n, f) : 0;
  fclose(f);
  if (!buf || got != (size_t)n) {
    free(buf);
    return NULL;
  }
  buf[n] = 0;
  *len = (size_t)n;
  return buf;
}

char *arm_read_text_file(const char *what, const char *path, long max_bytes, ArmError *e) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    arm_fail(e, what, "%s: cannot open '%s'", what, path);
    return NULL;
  }
  fclose(f);
  size_t n;
  char *buf = (char *)arm_read_file(path, max_bytes, &n);
  if (!buf) {
    arm_fail(e, what, "%s: '%s' is not a readable file of at most %ld bytes", what, path, max_bytes);
    return NULL;
  }
  if (strlen(buf) != n) {
    free(buf);
    arm_fail(e, what, "%s: '%s' contains a NUL byte", what, path);
    return NULL;
  }
  return buf;
}

int arm_temp_path(const char *what, const char *path, const char *suffix, char *tmp,
                  size_t tmp_sz, ArmError *e) {
  if (snprintf(tmp, tmp_sz, "%s.tmp.%d%s", path, (int)getpid(), suffix) >= (int)tmp_sz)
    return arm_fail(e, what, "%s: path too long", what);
  return 0;
}

int arm_temp_commit(const char *what, const char *tmp, const char *path, int ok, ArmError *e) {
  if (!ok || rename(tmp, path) != 0) {
    unlink(tmp);
    return arm_fail(e, what, "%s: cannot write '%s'", what, path);
  }
  return 0;
}

int arm_write_file_atomic(const char *what, const char *path, const void *data, size_t len,
                          ArmError *e) {
  char tmp[4096];
  if (arm_temp_path(what, path, "", tmp, sizeof tmp, e)) return -1;
  FILE *f = fopen(tmp, "wb");
  if (!f) return arm_fail(e, what, "%s: cannot write '%s'", what, path);
  int ok = fwrite(data, 1, len, f) == len;
  ok &= fclose(f) == 0;
  return arm_temp_commit(what, tmp, path, ok, e);
}

static char *trim(char *s) {
  while (isspace((unsigned char)*s)) s++;
  char *end = s + strlen(s);
  while (end > s && isspace((unsigned char)end[-1])) *--end = '\0';
  return s;
}

void arm_csv_begin(ArmCsvReader *r, const char *text) {
  r->at = text;
  r->line = 0;
}

char *arm_csv_next(ArmCsvReader *r, const char *name, ArmError *e, int *failed) {
  *failed = 0;
  while (*r->at) {
    const char *c = r->at, *nl = strchr(c, '\n');
    const size_t len = nl ? (size_t)(nl - c) : strlen(c);
    r->at = c + len + (nl ? 1 : 0);
    r->line++;
    if (len >= sizeof r->buf) {
      *failed = 1;
      arm_fail(e, name, "%s line %d: longer than %zu characters", name, r->line, sizeof r->buf - 1);
      return NULL;
    }
    memcpy(r->buf, c, len);
    r->buf[len] = '\0';
    char *s = trim(r->buf);
    if (*s && *s != '#') return s;
  }
  return NULL;
}

int arm_csv_split(char *line, char **fields, int max) {
  int k = 0;
  char *p = line;
  for (;;) {
    char *comma = strchr(p, ',');
    if (k == max) return -1;
    if (comma) *comma = '\0';
    fields[k++] = trim(p);
    if (!comma) break;
    p = comma + 1;
  }
  return k;
}

int arm_csv_fields(char *line, char **fields, int n) { return arm_csv_split(line, fields, n) == n ? 0 : -1; }

double arm_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* --- %.Pg --- */

/* x as printf("%.Pg") prints it, P = 1..17: the P digits from one long double product
 * (exact powers of ten to 1e27; the product rounds once, by at most 2^-64 of it), the
 * rare value whose rounding that leaves unsure (within 4 of those roundings of a half)
 * or whose exponent is out of the table's reach handed to snprintf */
static int format_g(double x, int P, char *out) {
  static const long double p10[28] = {1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
                                      1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
                                      1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
  if (x == 0) return snprintf(out, 32, signbit(x) ? "-0" : "0");
  const double a = fabs(x);
  if (!(a >= 1e-16 && a < 1e16)) return snprintf(out, 32, "%.*g", P, x); /* far out, inf, nan */
  int b2;
  frexp(a, &b2); /* a in [2^(b2-1), 2^b2): its decimal exponent, perhaps one low */
  int e = (int)floor((b2 - 1) * 0.30102999566398120);
  const long double lo10 = p10[P - 1], hi10 = p10[P];
  long double v = 0;
  for (int tries = 0; tries < 2; tries++) {
    const int k = P - 1 - e; /* v = a 10^k in [10^(P-1), 10^P) */
    if (k > 27 || k < -27) return snprintf(out, 32, "%.*g", P, x);
    v = k >= 0 ? (long double)a * p10[k] : (long double)a / p10[-k];
    if (v >= hi10) e++;
    else if (v < lo10) e--;
    else break;
  }
  if (!(v >= lo10 && v < hi10)) return snprintf(out, 32, "%.*g", P, x);
  uint64_t D = (uint64_t)v; /* v > 0: its floor */
  const long double frac = v - (long double)D;
  if (fabsl(frac - 0.5L) < 4 * 0x1p-63L * v + 1e-9L) return snprintf(out, 32, "%.*g", P, x); /* a near tie */
  D += frac > 0.5L;
  if ((long double)D == hi10) D /= 10, e++;
  char dig[20];
  for (int i = P - 1; i >= 0; i--) dig[i] = (char)('0' + D % 10), D /= 10;
  int nd = P;
  while (nd > 1 && dig[nd - 1] == '0') nd--; /* %g drops trailing zeros */
  char *o = out;
  if (x < 0) *o++ = '-';
  if (e >= -4 && e < P) { /* fixed: the point after digit e + 1 */
    if (e < 0) {
      *o++ = '0';
      *o++ = '.';
      for (int i = 0; i < -e - 1; i++) *o++ = '0';
      for (int i = 0; i < nd; i++) *o++ = dig[i];
    } else {
      for (int i = 0; i <= e; i++) *o++ = i < nd ? dig[i] : '0';
      if (nd > e + 1) {
        *o++ = '.';
        for (int i = e + 1; i < nd; i++) *o++ = dig[i];
      }
    }
  } else { /* d.ddde+XX */
    *o++ = dig[0];
    if (nd > 1) {
      *o++ = '.';
      for (int i = 1; i < nd; i++) *o++ = dig[i];
    }
    *o++ = 'e';
    *o++ = e < 0 ? '-' : '+';
    const int ae = e < 0 ? -e : e;
    if (ae >= 100) *o++ = (char)('0' + ae / 100);
    *o++ = (char)('0' + ae / 10 % 10);
    *o++ = (char)('0' + ae % 10);
  }
  *o = 0;
  return (int)(o - out);
}

int arm_format_g12(double x, char *out) { return format_g(x, 12, out); }

int arm_format_json_number(double x, char *out) {
  if (!isfinite(x)) return snprintf(out, 32, "null");
  int n = format_g(x, 15, out);
  const double back = strtod(out, NULL);
  if (!(fabs(back - x) <= fmax(fabs(back), fabs(x)) * DBL_EPSILON)) n = format_g(x, 17, out);
  return n;
}

void arm_csv_write_values(FILE *f, const double *v, int n) {
  char buf[4096];
  size_t len = 0;
  for (int i = 0; i < n; i++) {
    if (len > sizeof buf - 32) {
      fwrite(buf, 1, len, f);
      len = 0;
    }
    len += (size_t)arm_format_g12(v[i], buf + len);
    buf[len++] = i + 1 < n ? ',' : '\n';
  }
  fwrite(buf, 1, len, f);
}
