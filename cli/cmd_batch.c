/* armsim batch: being written (issue 23) */
#include "cli.h"

int cmd_batch(const CliCommand *cmd, int argc, char **argv) {
  (void)argc, (void)argv;
  fprintf(stderr, "armsim %s: not built yet\n", cmd->name);
  return EXIT_USAGE;
}
