/* What every layer of armsim shares, below the parameters: the structured error, strict
 * number parsing, whole-file reading and writing, and CSV lines. No third-party library.
 *
 * Errors. Every function that can fail returns 0 on success and -1 on failure, filling
 * an ArmError: the offending field (a parameter key, an option, a column; "" where no
 * single field is at fault) and a one-line message that begins with it and names the
 * value and the allowed range. The CLI prints the message; the HTTP API puts both in
 * its error document. Nothing parses the message to recover the field. */
#ifndef ARM_UTIL_H
#define ARM_UTIL_H

#include <stddef.h>
#include <stdio.h>
#include <stdint.h>

#define ARM_ERR_SZ 256
#define ARM_FIELD_SZ 64

typedef struct ArmError {
  char field[ARM_FIELD_SZ];    /* "" when no one field is at fault */
  char message[ARM_ERR_SZ];    /* one line, no newline */
} ArmError;

/* Fill e (which may be NULL) and return -1: `return arm_fail(e, "p1", "p1: ...", ...)`. */
int arm_fail(ArmError *e, const char *field, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Put "WHAT: " before e's message (a file name, a line), keeping its field. */
void arm_error_prefix(ArmError *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Clear e to "no error". */
void arm_error_clear(ArmError *e);

/* Strict number parsing used by every text input: the whole string, finite. */
int arm_parse_double(const char *text, double *out);
int arm_parse_int(const char *text, int *out);
/* Comma-separated finite numbers, at most max: the count, or -(i + 1) if element i is
 * bad (or is one too many). */
int arm_parse_list(const char *text, double *out, int max);

/* Read a whole text file (at most max_bytes) into a malloc'd NUL-terminated buffer.
 * NULL with "WHAT: ..." in e (field WHAT) if it cannot be opened or read, is larger,
 * or holds a NUL byte. */
char *arm_read_text_file(const char *what, const char *path, long max_bytes, ArmError *e);
/* Read a whole file of any bytes (at most max_bytes); *len gets its size. */
uint8_t *arm_read_file(const char *path, long max_bytes, size_t *len);

/* Write data to path whole or not at all: a temporary beside it, renamed over it, so
 * that readers never see half a file. -1 with "WHAT: cannot write 'PATH'" in e. */
int arm_write_file_atomic(const char *what, const char *path, const void *data, size_t len,
                          ArmError *e);
/* The same in two steps, for a writer that opens the file itself (PLplot): the
 * temporary's name beside path (ending in `suffix`), then its rename over path (or its
 * removal when ok is 0). */
int arm_temp_path(const char *what, const char *path, const char *suffix, char *tmp,
                  size_t tmp_sz, ArmError *e);
int arm_temp_commit(const char *what, const char *tmp, const char *path, int ok, ArmError *e);

/* x as printf("%.12g") prints it, the same characters, into out (at least 32 bytes);
 * returns the length. Tables of thousands of rows spend more time in printf than in the
 * simulation: this computes the 12 digits in one long double product (exact powers of
 * ten to 1e27, one rounding of 2^-64), and hands the rare value it cannot round surely
 * (within 1e-6 of a half) and those far out of range to snprintf. */
int arm_format_g12(double x, char *out);
/* x as cJSON prints a number (out at least 32 bytes; the length): "%1.15g" when that
 * reads back to x within an epsilon of the larger, else "%1.17g"; "null" for inf and
 * nan. For JSON tables written without building cJSON's tree. */
int arm_format_json_number(double x, char *out);
/* n values as one CSV line, each %.12g (arm_format_g12), ending in a newline */
void arm_csv_write_values(FILE *f, const double *v, int n);

/* CSV text line by line: the next line that holds something (blank lines and '#'
 * comments are skipped), trimmed, in the reader's buffer; NULL at the end, or with
 * *failed = 1 and "NAME line L: longer than ..." in e for a line too long. `line` is
 * the line number of the last line returned. */
typedef struct ArmCsvReader {
  const char *at;
  int line;
  char buf[1024];
} ArmCsvReader;
void arm_csv_begin(ArmCsvReader *r, const char *text);
char *arm_csv_next(ArmCsvReader *r, const char *name, ArmError *e, int *failed);
/* Split a CSV line in place into trimmed fields: their count, -1 past max. */
int arm_csv_split(char *line, char **fields, int max);
/* The same, exactly n fields; -1 on another count. */
int arm_csv_fields(char *line, char **fields, int n);

/* Seconds on the monotonic clock. */
double arm_now_s(void);

#endif
