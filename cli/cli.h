/* armsim command line: shared argument handling and the subcommands. */
#ifndef ARM_CLI_H
#define ARM_CLI_H

#include <stdio.h>

#include "model/damping.h"

enum { EXIT_OK = 0, EXIT_USAGE = 2, EXIT_SOLVER = 3 };

#define CLI_MAX_SETS 64

typedef struct CliOption {
  const char *name;   /* without the leading "--" */
  const char *arg;    /* metavariable, NULL for a flag */
  const char *help;   /* with unit and default */
} CliOption;

typedef struct CliCommand {
  const char *name;
  const char *summary;
  const char *usage;
  const CliOption *options;   /* NULL-terminated, the command's own */
  int model_options;          /* takes --preset, --arm, --sections, --modules, --gravity,
                               * --params, --set */
  int (*run)(const struct CliCommand *cmd, int argc, char **argv);
  int lists_keys;             /* its --help lists the parameter keys (the key table) */
  const char *plugin;         /* run lives in armsim-PLUGIN.so, as the function `entry` */
  const char *entry;
} CliCommand;

/* A symbol of plugin armsim-NAME.so ($ARMSIM_PLUGIN_DIR, else beside the binary, else
 * PREFIX/lib/armsim), loaded on first use; NULL with a one-line reason in why. */
void *cli_plugin_symbol(const char *plugin, const char *symbol, char *why, size_t why_sz);
/* The `run` of a command that lives in a plugin. */
int cli_run_plugin(const CliCommand *cmd, int argc, char **argv);
/* The running binary's directory; and PREFIX/rel for an installed PREFIX/bin/armsim
 * (whether or not it exists). 0, or -1 when the path cannot be had or is too long. */
int cli_exe_dir(char *out, size_t sz);
int cli_installed_dir(const char *rel, char *out, size_t sz);

/* Parsed options: the last value of each, and every --set in order. */
typedef struct CliArgs {
  const char *names[64];
  const char *values[64];
  int count;
  const char *sets[CLI_MAX_SETS];
  int nsets;
  const char *loads[ARM_MAX_LOADS]; /* every --load, in order */
  int nloads;
} CliArgs;

/* Parse argv against the command's options (and the model options). Prints the help
 * and returns 1 for --help; prints a one-line error and returns -1 on bad usage. */
int cli_parse(const CliCommand *cmd, int argc, char **argv, CliArgs *a);
const char *cli_get(const CliArgs *a, const char *name);
int cli_has(const CliArgs *a, const char *name);

/* Typed getters: 0 and the value (or the default when absent), -1 after printing
 * "CMD: --NAME: ..." with the allowed range. */
int cli_number(const CliCommand *cmd, const CliArgs *a, const char *name, double def,
               double lo, double hi, const char *unit, double *out);
int cli_required_number(const CliCommand *cmd, const CliArgs *a, const char *name, double lo,
                        double hi, const char *unit, double *out);
int cli_list(const CliCommand *cmd, const CliArgs *a, const char *name, int n, double *out);

/* The pressures --world's file names (kPa, m->np of them) into p: 1 when it names them,
 * 0 without --world or pressures in it, -1 after printing why they do not fit the model */
int cli_world_pressures(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, double *p);

/* Resolve --preset, --world, --params, --modules, --gravity and --set (in that order) into a
 * model. Returns NULL after printing the reason. */
ArmModel *cli_model(const CliCommand *cmd, const CliArgs *a);

/* The start of most commands: parse argv, check --format against `formats` ("a|b", the
 * first is the default; NULL for commands without one) and resolve the model. Returns
 * the model, or NULL with *rc the exit code (EXIT_OK after --help). */
ArmModel *cli_start(const CliCommand *cmd, int argc, char **argv, CliArgs *a,
                    const char *formats, const char **fmt, int *rc);

/* A command on a model: cli_start, a data for the model, then body (its exit code),
 * the model and data freed whatever it returns. fmt is NULL without formats. */
typedef int (*CliModelBody)(const CliCommand *cmd, const CliArgs *a, const char *fmt, const ArmModel *m,
                            ArmData *d);
int cli_run_model(const CliCommand *cmd, int argc, char **argv, const char *formats, CliModelBody body);

/* Output that appears whole or not at all: stdout, or FILE written to a temporary
 * name and renamed on success. */
typedef struct CliOutput {
  char *buf;
  size_t len;
  FILE *mem;
  const char *path;   /* NULL for stdout */
} CliOutput;
FILE *cli_output_begin(CliOutput *o, const char *path);
int cli_output_commit(const CliCommand *cmd, CliOutput *o); /* 0, or -1 after printing */
void cli_output_abort(CliOutput *o);
/* two outputs, both or neither (each file's option named in its error) */
int cli_output_commit_pair(const CliCommand *cmd, CliOutput *a, const char *a_opt, CliOutput *b, const char *b_opt);

void cli_error(const CliCommand *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void cli_print_help(const CliCommand *cmd, FILE *f);

/* pressures against the model's working range */
/* The pressure vector (m->np values, kPa): --pressures, or --p1/--p2 for the planar
 * arm; checked against the working range. Returns -1 after printing. */
int cli_pressure_vector(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, double *p);
int cli_pressures(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, double *p1,
                  double *p2);

int cmd_params(const CliCommand *cmd, int argc, char **argv);
int cmd_simulate(const CliCommand *cmd, int argc, char **argv);
int cmd_equilibrium(const CliCommand *cmd, int argc, char **argv);
int cmd_validate(const CliCommand *cmd, int argc, char **argv);
int cmd_calibrate(const CliCommand *cmd, int argc, char **argv);
int cmd_inverse(const CliCommand *cmd, int argc, char **argv);
int cmd_modes(const CliCommand *cmd, int argc, char **argv);
int cmd_sweep(const CliCommand *cmd, int argc, char **argv);
int cmd_uncertainty(const CliCommand *cmd, int argc, char **argv);
int cmd_batch(const CliCommand *cmd, int argc, char **argv);
int cmd_render(const CliCommand *cmd, int argc, char **argv);
int cmd_animate(const CliCommand *cmd, int argc, char **argv);
int cmd_plot(const CliCommand *cmd, int argc, char **argv);
int cmd_serve(const CliCommand *cmd, int argc, char **argv);
int cmd_track(const CliCommand *cmd, int argc, char **argv);
extern const CliOption track_opts[];

#endif
