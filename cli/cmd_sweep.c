/* armsim sweep: the reachable workspace */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/analysis.h"
#include "model/report.h"

static int sweep_body(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                      ArmData *d) {
  int rc = EXIT_USAGE;
  double grid, *rows = NULL;
  ArmError err = {0};
  CliOutput out = {0};
  /* a fine map of two pressures, a coarse one of more */
  if (cli_number(cmd, a, "grid", m->np <= 2 ? 11 : 3, 2, 200, "points per pressure", &grid)) goto done;
  if (grid != floor(grid)) {
    cli_error(cmd, "--grid: %g is not a whole number in [2, 200]", grid);
    goto done;
  }
  const int G = (int)grid;
  const double total = pow(G, m->np);
  if (total > ARM_SWEEP_MAX_POINTS) {
    cli_error(cmd, "--grid: %d^%d = %.0f steady states, more than one machine's %d (about a "
              "millisecond each); lower --grid", G, m->np, total, ARM_SWEEP_MAX_POINTS);
    goto done;
  }
  /* the pressures, then the view's readouts */
  const int nc = arm_sweep_columns(m), n = (int)total;
  const char *cols[ARM_MAX_PRESSURES + ARM_MAX_READOUTS];
  for (int i = 0; i < m->np; i++) cols[i] = m->view.pressure[i];
  for (int r = 0; r < m->view.nread; r++) cols[m->np + r] = m->view.read[r].name;
  rows = malloc(sizeof(double) * (size_t)nc * (size_t)n);
  if (!rows) {
    cli_error(cmd, "out of memory for %d rows", n);
    goto done;
  }
  if (arm_sweep(m, d, G, rows, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  FILE *f = cli_output_begin(&out, cli_get(a, "out"));
  if (!strcmp(fmt, "json")) {
    char *doc = arm_json_table(cols, nc, rows, n);
    fprintf(f, "%s\n", doc);
    free(doc);
  } else {
    for (int i = 0; i < nc; i++) fprintf(f, "%s%s", cols[i], i + 1 < nc ? "," : "\n");
    for (int k = 0; k < n; k++) arm_csv_write_values(f, rows + (size_t)k * nc, nc);
  }
  rc = cli_output_commit(cmd, &out) ? EXIT_USAGE : EXIT_OK;
done:
  free(rows);
  return rc;
}

int cmd_sweep(const CliCommand *cmd, int argc, char **argv) {
  return cli_run_model(cmd, argc, argv, "csv|json", sweep_body);
}
