/* The tip controller the follow mode runs (model/control.h, another branch's). Until
 * that header is in the tree, a stand-in with its interface: the target along the path,
 * the commands held (no control). */
#ifndef ARM_FOLLOW_CTL_H
#define ARM_FOLLOW_CTL_H

#if __has_include("model/control.h")
#include "model/control.h"
#else
#include <stdlib.h>
#include <string.h>

#include "model/model.h"

typedef struct ArmController {
  double *rows;
  int n;
} ArmController;

static inline ArmController *arm_controller_create(const ArmModel *m, const char *kind, const double *path, int nrows,
                                                   double rate_hz, ArmError *err) {
  (void)m;
  (void)kind;
  (void)rate_hz;
  ArmController *c = calloc(1, sizeof *c);
  if (!c || !(c->rows = malloc(sizeof(double) * 4 * (size_t)nrows))) {
    free(c);
    arm_fail(err, "", "out of memory");
    return NULL;
  }
  memcpy(c->rows, path, sizeof(double) * 4 * (size_t)nrows);
  c->n = nrows;
  return c;
}

static inline int arm_controller_tick(ArmController *c, ArmData *d, double t, double *p_cmd, double *target,
                                      ArmError *err) {
  (void)err;
  int k = 0;
  while (k + 1 < c->n - 1 && c->rows[4 * (k + 1)] <= t) k++;
  const double *a = c->rows + 4 * k, *b = c->rows + 4 * (k + 1 < c->n ? k + 1 : k);
  double u = b[0] > a[0] ? (t - a[0]) / (b[0] - a[0]) : 1;
  u = u < 0 ? 0 : u > 1 ? 1 : u;
  for (int i = 0; i < 3; i++) target[i] = a[1 + i] + u * (b[1 + i] - a[1 + i]);
  memcpy(p_cmd, d->p_cmd, sizeof(double) * (size_t)d->m->np);
  return 0;
}

static inline void arm_controller_free(ArmController *c) {
  if (!c) return;
  free(c->rows);
  free(c);
}
#endif

#endif
