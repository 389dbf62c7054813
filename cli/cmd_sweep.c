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
  double *rows;        /* in memory: every row; else NULL */
  FILE *f;             /* streamed: FILE.part */
  long written;        /* rows in f */
} Sweep;

/* an item's input is its chunk's number: only rank 0 knows where a --resume starts */
static int sweep_next(void *ctx, long i, ArmBuf *in) {
  const Sweep *s = ctx;
  const long chunk = s->first_chunk + i;
  if (chunk * s->B >= s->n) return 0;
  return arm_buf_append(in, &chunk, sizeof chunk) ? -1 : 1;
}

static void *sweep_worker(void *ctx) { return arm_data_create(((const Sweep *)ctx)->m); }
static void sweep_worker_free(void *w) { arm_data_free(w); }

static int sweep_work(void *ctx, void *w, long i, const char *in, size_t in_len, ArmBuf *out) {
  const Sweep *s = ctx;
  (void)i;
  long chunk;
  if (in_len != sizeof chunk) return arm_buf_printf(out, "a sweep item is a chunk's number"), 1;
  memcpy(&chunk, in, sizeof chunk);
  const long first = chunk * s->B, count = first + s->B <= s->n ? s->B : s->n - first;
  const size_t bytes = sizeof(double) * (size_t)count * (size_t)s->nc;
  ArmError err = {0};
  if (arm_buf_reserve(out, bytes)) return arm_buf_printf(out, "out of memory for a chunk"), 1;
  if (arm_sweep_chunk(s->m, w, s->G, first, count, (double *)out->p, &err)) {
    arm_buf_printf(out, "%s", err.message);
    return 1;
  }
  out->len = bytes;
  return 0;
}

static int sweep_emit(void *ctx, long i, const char *out, size_t len) {
  Sweep *s = ctx;
  const double *rows = (const double *)out;
  const long count = (long)(len / sizeof(double)) / s->nc, first = (s->first_chunk + i) * s->B;
  if (s->rows) {
    memcpy(s->rows + (size_t)first * s->nc, rows, len);
    return 0;
  }
  const long skip = i == 0 ? s->skip : 0;
  for (long k = skip; k < count; k++) arm_csv_write_values(s->f, rows + (size_t)k * s->nc, s->nc);
  s->written += count - skip;
  /* a chunk on disk whole: what an interruption leaves is whole rows */
  return fflush(s->f) != 0;
}

/* --resume: the rows FILE.part holds (whole lines under the expected header; a torn last
 * line cut off), the file left open for appending after them; -1 after printing why */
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

static long resume_part(const CliCommand *cmd, const Sweep *s, const char *part, const char *header, FILE **f) {
  FILE *r = fopen(part, "r+b");
  if (!r) return 0; /* nothing to resume: start */
  char *line = NULL, *last = NULL;
  size_t cap = 0;
  long rows = -1, end = 0;
  const long n = s->n;
  ssize_t len;
  while ((len = getline(&line, &cap, r)) > 0) {
    if (line[len - 1] != '\n') break; /* torn: cut off below */
    if (rows < 0 && strcmp(line, header)) {
      cli_error(cmd, "--resume: %s does not begin with this sweep's header (%.*s); remove it or drop --resume",
                part, (int)strcspn(header, "\n"), header);
      free(line);
      fclose(r);
      return -1;
    }
    rows++;
    end = ftell(r);
    if (rows > 0 && !(last = realloc(last, (size_t)len + 1))) break;
    if (rows > 0) memcpy(last, line, (size_t)len + 1);
  }
  free(line);
  /* the last row must be this grid's: another --grid has the same header */
  char want[64 * ARM_MAX_PRESSURES];
  const int other = rows > 0 && (!last || rows > n || row_pressures(s, rows - 1, want, sizeof want) ||
                                 strncmp(last, want, strlen(want)));
  free(last);
  if (other) {
    cli_error(cmd, "--resume: %s's %ld rows are not this sweep's first (another --grid or arm?); remove it or drop --resume",
              part, rows);
    fclose(r);
    return -1;
  }
  if (ftruncate(fileno(r), end) || fseek(r, end, SEEK_SET)) {
    cli_error(cmd, "--resume: cannot cut %s after its last whole row: %s", part, strerror(errno));
    fclose(r);
    return -1;
  }
  *f = r;
  return rows < 0 ? -2 : rows; /* -2: empty, the header to write */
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
  if (grid != floor(grid)) {
    cli_error(cmd, "--grid: %g is not a whole number in [2, 200]", grid);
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
  s.G = G, s.nc = arm_sweep_columns(m), s.n = (long)total, s.B = arm_sweep_chunk_points(m, G);
  /* the pressures, then the view's readouts */
  const char *cols[ARM_MAX_PRESSURES + ARM_MAX_READOUTS];
  char header[2048];
  int hl = 0;
  for (int i = 0; i < m->np; i++) cols[i] = m->view.pressure[i];
  for (int r = 0; r < m->view.nread; r++) cols[m->np + r] = m->view.read[r].name;
  for (int i = 0; i < s.nc; i++) hl += snprintf(header + hl, sizeof header - (size_t)hl, "%s%s", cols[i], i + 1 < s.nc ? "," : "\n");

  if (streamed && arm_farm_rank() == 0) { /* other ranks only work */
    if (snprintf(part, sizeof part, "%s.part", path) >= (int)sizeof part) {
      cli_error(cmd, "--out: the path is too long");
      goto done;
    }
    long have = 0;
    if (resume) {
      if ((have = resume_part(cmd, &s, part, header, &s.f)) == -1) goto done;
      if (!s.f && access(path, F_OK) == 0) {
        fprintf(stderr, "armsim sweep: --resume: %s is complete (no %s to continue)\n", path, part);
        rc = EXIT_OK;
        goto done;
      }
    }
    if (!s.f && !(s.f = fopen(part, "wb"))) {
      cli_error(cmd, "--out: cannot write '%s': %s", part, strerror(errno));
      goto done;
    }
    if (have <= 0) fputs(header, s.f), have = 0;
    s.first_chunk = have / s.B, s.skip = have % s.B, s.written = have;
  } else if (!streamed && !(s.rows = malloc(sizeof(double) * (size_t)s.nc * (size_t)s.n))) {
    cli_error(cmd, "out of memory for %ld rows", s.n);
    goto done;
  }
  ArmFarmJob job = {.ctx = &s, .next = sweep_next, .worker_create = sweep_worker, .worker_free = sweep_worker_free,
                    .work = sweep_work, .emit = sweep_emit, .threads = (int)threads};
  if (arm_farm_run(&job, why, sizeof why)) {
    if (s.f) fprintf(stderr, "armsim sweep: %s; %ld of %ld rows are in %s: --resume continues them\n", why,
                     s.written, s.n, part);
    else cli_error(cmd, "%s", why);
    rc = strstr(why, "no steady state") ? EXIT_SOLVER : EXIT_USAGE;
    goto done;
  }
  if (arm_farm_rank() > 0) {
    rc = EXIT_OK;
    goto done;
  }
  if (streamed) {
    ArmError err = {0};
    const int ok = fflush(s.f) == 0 && fsync(fileno(s.f)) == 0;
    const int closed = fclose(s.f) == 0;
    s.f = NULL;
    if (!ok || !closed || rename(part, path)) {
      cli_error(cmd, "--out: cannot write '%s': %s", path, strerror(errno));
      goto done;
    }
    (void)err;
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
  return rc;
}

int cmd_sweep(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "csv|json", sweep_body);
}
