/* A small test harness: one function per behaviour, a summary line CI can read. */
#ifndef ARM_HARNESS_H
#define ARM_HARNESS_H

#include <math.h>
#include <stdio.h>

extern int harness_failed_checks;
/* set by a test file to print what it last did when a check fails (the server tests
 * print their last HTTP exchange) */
extern void (*harness_on_fail)(void);
extern const char *harness_armsim; /* path of the armsim binary under test */

#define CHECK(cond)                                                                   \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      fprintf(stderr, "  %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond);       \
      if (harness_on_fail) harness_on_fail();                                         \
      harness_failed_checks++;                                                        \
      return;                                                                         \
    }                                                                                 \
  } while (0)

/* |a - b| <= tol, printing both values when it fails */
#define CHECK_NEAR(a, b, tol)                                                         \
  do {                                                                                \
    double a_ = (a), b_ = (b), t_ = (tol);                                            \
    if (!(fabs(a_ - b_) <= t_)) {                                                     \
      fprintf(stderr, "  %s:%d: |%s - %s| = |%.12g - %.12g| = %.3g > %.3g\n", __FILE__, \
              __LINE__, #a, #b, a_, b_, fabs(a_ - b_), t_);                           \
      if (harness_on_fail) harness_on_fail();                                         \
      harness_failed_checks++;                                                        \
      return;                                                                         \
    }                                                                                 \
  } while (0)

typedef struct TestCase {
  const char *name;
  void (*fn)(void);
} TestCase;

/* each test file exports its list, NULL-terminated */
extern const TestCase model_tests[];
extern const TestCase params_tests[];
extern const TestCase cli_tests[];
extern const TestCase analysis_tests[];
extern const TestCase render_tests[];
extern const TestCase server_tests[];  /* the first that needs the server starts it */
extern const TestCase spatial_tests[];
extern const TestCase chain_tests[];   /* the algorithms against each other */
extern const TestCase world_tests[];   /* loads, obstacles, contact */
extern const TestCase objects_tests[]; /* free objects, energy columns, worlds */
extern const TestCase api_tests[];     /* the C API (include/armsim/) */
extern const TestCase batch_tests[];   /* batch, sweep on the farm */
extern const TestCase uncertainty_tests[]; /* uncertainty, calibrate --loo on the farm */
extern const TestCase control_tests[];     /* closed loops: model/control.h, armsim track */

/* Run `armsim ARGS` (a shell command line); stdout and stderr land in harness_out and
 * harness_err. Returns the exit code, -1 if it did not exit. */
int harness_run(const char *args);
extern char harness_out[1 << 20], harness_err[8192];
/* Read a file (at most cap - 1 bytes, NUL-terminated; empty if missing). */
void harness_slurp(const char *path, char *buf, size_t cap);
/* Rewrite tests/golden/ from the current renderer (test_render.c); 0 if all written. */
int harness_write_goldens(void);
/* Called once after the last test: stops what tests left running (the shared server). */
void harness_cleanup(void);

#endif
