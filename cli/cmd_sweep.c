/* armsim sweep: the reachable workspace, its chunks on the farm (threads, or MPI ranks in
 * armsim-mpi); CSV to --out streamed into FILE.part as the chunks come back in order, so
 * that a map larger than memory is written and an interrupted one resumed. */
#include "cli.h"
#include "farm.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "model/analysis.h"
#include "model/report.h"

typedef struct Sweep {
  const ArmModel *m;
  int G, nc;
  long n, B;           /* points, points per chunk */
  long first_chunk;    /* --resume: the chunk the file stops in */
  long skip;           /* its rows already in the file */
  int text;            /* streamed: the workers write the CSV text (rank 0 only copies it out) */
  double *rows;        /* in memory: every row; else NULL */
  FILE *f;             /* streamed: FILE.part (rank 0) */
  const char *header;  /* the CSV's first line */
  const char *part;    /* FILE.part's name */
  int has_header;      /* --resume: f holds it already */
  long part_end;       /* --resume: f's whole rows end here (a torn line after): cut at the first chunk; -1: cut to 0 */
  char *verify;        /* --resume: the text of f's rows from first_chunk's start, checked by the first chunk */
  size_t verify_len;
  int started;         /* the first chunk is in f */
  int no_items;        /* rank 0 refused before the farm: nothing to hand out */
  char emit_why[256];  /* why emit stopped */
  long written;        /* rows in f */
} Sweep;

/* an item's input is its chunk's number: only rank 0 knows where a --resume starts */
static int sweep_next(void *ctx, long i, ArmBuf *in) {
  const Sweep *s = ctx;
  const long chunk = s->first_chunk + i;
  if (s->no_items || chunk * s->B >= s->n) return 0;
  return arm_buf_append(in, &chunk, sizeof chunk) ? -1 : 1;
}

typedef struct SweepWorker {
  ArmData *d;
  double *rows; /* a chunk's, for the CSV text */
} SweepWorker;

static void *sweep_worker(void *ctx) {
  const Sweep *s = ctx;
  SweepWorker *w = calloc(1, sizeof *w);
  if (!w || !(w->d = arm_data_create(s->m)) || !(w->rows = malloc(sizeof(double) * (size_t)(s->B * s->nc)))) {
    if (w) arm_data_free(w->d);
    free(w);
    return NULL;
  }
  return w;
}

static void sweep_worker_free(void *wv) {
  SweepWorker *w = wv;
  arm_data_free(w->d);
  free(w->rows);
  free(w);
}

/* item: the chunk's rows, as doubles (held in memory) or as CSV text (streamed: the
 * formatting spread over the workers, not left to rank 0, which has every row to write) */
static int sweep_work(void *ctx, void *wv, long i, const char *in, size_t in_len, ArmBuf *out) {
  const Sweep *s = ctx;
  SweepWorker *w = wv;
  (void)i;
  long chunk;
  if (in_len != sizeof chunk) return arm_buf_printf(out, "a sweep item is a chunk's number"), 1;
  memcpy(&chunk, in, sizeof chunk);
  const long first = chunk * s->B, count = first + s->B <= s->n ? s->B : s->n - first;
  const size_t bytes = sizeof(double) * (size_t)count * (size_t)s->nc;
  ArmError err = {0};
  if (!s->text && arm_buf_reserve(out, bytes)) return arm_buf_printf(out, "out of memory for a chunk"), 1;
  double *rows = s->text ? w->rows : (double *)out->p;
  if (arm_sweep_chunk(s->m, w->d, s->G, first, count, rows, &err)) {
    arm_buf_printf(out, "%s", err.message);
    return 1;
  }
  if (!s->text) {
    out->len = bytes;
    return 0;
  }
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return arm_buf_printf(out, "out of memory for a chunk"), 1;
  for (long k = 0; k < count; k++) arm_csv_write_values(f, rows + (size_t)k * s->nc, s->nc);
  const int bad = fclose(f) != 0 || arm_buf_append(out, text, len);
  free(text);
  if (bad) return out->len = 0, arm_buf_printf(out, "out of memory for a chunk"), 1;
  return 0;
}

static int sweep_emit(void *ctx, long i, const char *out, size_t len) {
  Sweep *s = ctx;
  if (s->rows) {
    memcpy(s->rows + (size_t)(s->first_chunk + i) * s->B * s->nc, out, len);
    return 0;
  }
  /* the CSV text, without the rows a --resume found in the file, which must be the same */
  const char *at = out, *end = out + len;
  for (long k = i == 0 ? s->skip : 0; k > 0 && at < end; k--) at = (const char *)memchr(at, '\n', (size_t)(end - at)) + 1;
  if (i == 0 && s->verify && ((size_t)(at - out) != s->verify_len || memcmp(out, s->verify, s->verify_len))) {
    snprintf(s->emit_why, sizeof s->emit_why, "--resume: the last rows of %.80s are not what this sweep computes "
             "(another model, --preset or --set?); remove it or drop --resume", s->part);
    return 1;
  }
  if (!s->started) { /* the file's rows are this sweep's: cut what follows them (a torn line) */
    if (s->part_end < 0 ? ftruncate(fileno(s->f), 0) || fseek(s->f, 0, SEEK_SET) || fputs(s->header, s->f) < 0
                        : ftruncate(fileno(s->f), s->part_end) || fseek(s->f, s->part_end, SEEK_SET)) {
      snprintf(s->emit_why, sizeof s->emit_why, "--out: cannot write '%.80s': %s", s->part, strerror(errno));
      return 1;
    }
    s->started = 1;
  }
  long rows_out = 0;
  for (const char *c = at; c < end && (c = memchr(c, '\n', (size_t)(end - c))); c++) rows_out++;
  if (fwrite(at, 1, (size_t)(end - at), s->f) != (size_t)(end - at)) return 1;
  s->written += rows_out;
  /* a chunk on disk whole: what an interruption leaves is whole rows */
  return fflush(s->f) != 0;
}

/* the grid's pressures of row k as arm_csv_write_values writes them, up to the first readout */
static int row_pressures(const Sweep *s, long k, char *buf, size_t sz) {
  double p[ARM_MAX_PRESSURES];
  for (int i = s->m->np - 1; i >= 0; i--, k /= s->G)
    p[i] = s->m->par.p_min + (s->m->par.p_max - s->m->par.p_min) * (int)(k % s->G) / (s->G - 1);
  FILE *f = fmemopen(buf, sz, "w");
  if (!f) return -1;
  arm_csv_write_values(f, p, s->m->np);
  fclose(f);
  buf[strcspn(buf, "\n")] = ',';
  return 0;
}

/* --resume: FILE.part's whole rows under this sweep's header (a torn last line is cut
 * off, but only once the first chunk has checked them), into s: where to start (the
 * chunk the rows stop in, or the last whole one, recomputed to check the file's rows
 * against), and those rows' text. 0, or -1 after printing why (FILE.part untouched). */
static int resume_part(const CliCommand *cmd, Sweep *s, const char *part, const char *header) {
  FILE *r = fopen(part, "r+b");
  if (!r) return 0; /* nothing to resume: start */
  char *line = NULL, *last = NULL;
  size_t cap = 0;
  long rows = -1, end = 0;
  ssize_t len;
  int rc = -1;
  while ((len = getline(&line, &cap, r)) > 0) {
    if (line[len - 1] != '\n') break; /* torn */
    if (rows < 0 && strcmp(line, header)) {
      cli_error(cmd, "--resume: %s does not begin with this sweep's header (%.*s); remove it or drop --resume",
                part, (int)strcspn(header, "\n"), header);
      goto done;
    }
    rows++;
    end = ftell(r);
    if (rows > 0 && !(last = realloc(last, (size_t)len + 1))) goto done;
    if (rows > 0) memcpy(last, line, (size_t)len + 1);
  }
  /* the last row must be this grid's: another --grid has the same header */
  char want[64 * ARM_MAX_PRESSURES];
  if (rows > 0 && (rows > s->n || row_pressures(s, rows - 1, want, sizeof want) || strncmp(last, want, strlen(want)))) {
    cli_error(cmd, "--resume: %s's %ld rows are not this sweep's first (another --grid or arm?); remove it or drop --resume",
              part, rows);
    goto done;
  }
  s->f = r, s->part_end = end, s->has_header = rows >= 0;
  if (rows <= 0) {
    rc = 0;
    goto done;
  }
  s->first_chunk = rows / s->B, s->skip = rows % s->B;
  if (!s->skip) s->first_chunk--, s->skip = s->B; /* the last whole chunk, to check against */
  /* the text of the rows from that chunk's start, for the check */
  rewind(r);
  long row = -1, from = 0;
  while (row < s->first_chunk * s->B && getline(&line, &cap, r) > 0) row++, from = ftell(r);
  s->verify_len = (size_t)(end - from);
  if (!(s->verify = malloc(s->verify_len + 1)) || fseek(r, from, SEEK_SET) ||
      fread(s->verify, 1, s->verify_len, r) != s->verify_len) {
    cli_error(cmd, "--resume: cannot read %s: %s", part, strerror(errno));
    s->f = NULL;
    goto done;
  }
  s->written = rows;
  rc = 0;
done:
  free(line);
  free(last);
  if (rc && r) fclose(r);
  return rc;
}

/* FILE's first line is this sweep's header (a complete FILE that --resume leaves) */
static int same_header(const char *path, const char *header) {
  FILE *f = fopen(path, "rb");
  char *line = NULL;
  size_t cap = 0;
  const int same = f && getline(&line, &cap, f) > 0 && !strcmp(line, header);
  free(line);
  if (f) fclose(f);
  return same;
}

static int sweep_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                      ArmData *d) {
  (void)d;
  int rc = EXIT_USAGE;
  double grid, threads;
  Sweep s = {.m = m};
  char part[4096] = "", why[256];
  CliOutput out = {0};
  const char *path = cli_get(a, "out");
  const int streamed = path && strcmp(path, "-") && !strcmp(fmt, "csv"), resume = cli_has(a, "resume");
  /* a fine map of two pressures, a coarse one of more */
  if (cli_number(cmd, a, "grid", m->np <= 2 ? 11 : 3, 2, 200, "points per pressure", &grid) ||
      cli_number(cmd, a, "threads", 0, 1, 256, "threads", &threads))
    goto done;
  if (grid != floor(grid) || threads != floor(threads)) {
    if (grid != floor(grid)) cli_error(cmd, "--grid: %g is not a whole number in [2, 200]", grid);
    else cli_error(cmd, "--threads: %g is not a whole number in [1, 256]", threads);
    goto done;
  }
  if (resume && !streamed) {
    cli_error(cmd, "--resume: continues a CSV --out FILE's rows; give --out FILE.csv");
    goto done;
  }
  const int G = (int)grid;
  const double total = pow(G, m->np);
  if (!streamed && total > ARM_SWEEP_MAX_POINTS) {
    cli_error(cmd, "--grid: %d^%d = %.0f steady states, more than the %d held in memory; lower --grid, or "
              "stream them to --out FILE.csv", G, m->np, total, ARM_SWEEP_MAX_POINTS);
    goto done;
  }
  if (total > ARM_SWEEP_MAX_GRID) {
    cli_error(cmd, "--grid: %d^%d = %.3g steady states, more than %.0e", G, m->np, total, ARM_SWEEP_MAX_GRID);
    goto done;
  }
  s.G = G, s.nc = arm_sweep_columns(m), s.n = (long)total, s.B = arm_sweep_chunk_points(m, G), s.text = streamed;
  /* the pressures, then the view's readouts */
  const char *cols[ARM_MAX_PRESSURES + ARM_MAX_READOUTS];
  char header[2048];
  int hl = 0;
  for (int i = 0; i < m->np; i++) cols[i] = m->view.pressure[i];
  for (int r = 0; r < m->view.nread; r++) cols[m->np + r] = m->view.read[r].name;
  for (int i = 0; i < s.nc; i++) hl += snprintf(header + hl, sizeof header - (size_t)hl, "%s%s", cols[i], i + 1 < s.nc ? "," : "\n");

  /* rank 0's own refusals still take it through the farm (with nothing to hand out),
   * so that no other rank waits in it: rc_before is then the command's exit */
  int rc_before = -1;
  if (streamed && arm_farm_rank() == 0) { /* other ranks only work */
    if (snprintf(part, sizeof part, "%s.part", path) >= (int)sizeof part) {
      cli_error(cmd, "--out: the path is too long");
      rc_before = EXIT_USAGE;
    } else if (resume && resume_part(cmd, &s, part, header)) {
      rc_before = EXIT_USAGE;
    } else if (resume && !s.f && access(path, F_OK) == 0) {
      if (same_header(path, header)) {
        fprintf(stderr, "armsim sweep: --resume: %s is complete (no %s to continue)\n", path, part);
        rc_before = EXIT_OK;
      } else {
        cli_error(cmd, "--resume: %s is not this sweep's (another header) and there is no %s to continue", path, part);
        rc_before = EXIT_USAGE;
      }
    } else if (!s.f && !(s.f = fopen(part, "wb"))) {
      cli_error(cmd, "--out: cannot write '%s': %s", part, strerror(errno));
      rc_before = EXIT_USAGE;
    } else if (!s.has_header) {
      s.part_end = -1; /* a new or emptied file: cut to nothing and the header written at the first chunk */
    }
  } else if (!streamed && arm_farm_rank() == 0 && !(s.rows = malloc(sizeof(double) * (size_t)s.nc * (size_t)s.n))) {
    cli_error(cmd, "out of memory for %ld rows", s.n);
    rc_before = EXIT_USAGE;
  }
  s.header = header, s.part = part;
  s.no_items = rc_before >= 0;
  ArmFarmJob job = {.ctx = &s, .next = sweep_next, .worker_create = sweep_worker, .worker_free = sweep_worker_free,
                    .work = sweep_work, .emit = sweep_emit, .threads = (int)threads};
  if (arm_farm_run(&job, why, sizeof why)) {
    const char *reason = s.emit_why[0] ? s.emit_why : why;
    if (s.f && !s.emit_why[0] && s.started)
      fprintf(stderr, "armsim sweep: %s; %ld of %ld rows are in %s: --resume continues them\n", reason, s.written,
              s.n, part);
    else cli_error(cmd, "%s", reason);
    rc = strstr(why, "no steady state") ? EXIT_SOLVER : EXIT_USAGE;
    goto done;
  }
  if (rc_before >= 0 || arm_farm_rank() > 0) {
    rc = rc_before >= 0 ? rc_before : EXIT_OK;
    goto done;
  }
  if (streamed) {
    const int ok = s.started && fflush(s.f) == 0 && fsync(fileno(s.f)) == 0;
    const int closed = fclose(s.f) == 0;
    s.f = NULL;
    if (!ok || !closed || rename(part, path)) {
      cli_error(cmd, "--out: cannot write '%s': %s", path, strerror(errno));
      goto done;
    }
    rc = EXIT_OK;
    goto done;
  }
  FILE *f = cli_output_begin(&out, path);
  if (!strcmp(fmt, "json")) {
    char *doc = arm_json_table(cols, s.nc, s.rows, (int)s.n);
    fprintf(f, "%s\n", doc);
    free(doc);
  } else {
    fputs(header, f);
    for (long k = 0; k < s.n; k++) arm_csv_write_values(f, s.rows + (size_t)k * s.nc, s.nc);
  }
  rc = cli_output_commit(cmd, &out) ? EXIT_USAGE : EXIT_OK;
done:
  if (s.f) fclose(s.f);
  free(s.rows);
  free(s.verify);
  return rc;
}

int cmd_sweep(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "csv|json", sweep_body);
}
