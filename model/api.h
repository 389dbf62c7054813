/* The C API's handles (include/armsim/), for the parts of the API above the model
 * (render/api.c): what an armsim_model and an armsim_data hold. */
#ifndef ARM_API_H
#define ARM_API_H

#include <armsim/armsim.h>

#include "model.h"

struct armsim_model {
  ArmModel *m;
  int ncol;
  char (*names)[24];          /* the trajectory's columns */
};

struct armsim_data {
  const armsim_model *am;
  ArmData *d;
};

/* the view's coordinates (ncoord finite values) into q (nq), lengths > 0 */
int arm_api_q_from_view(const ArmModel *m, const double *view, const char *field, double *q, armsim_error *err);
/* the model's np pressures (n given), each within the working range */
int arm_api_check_pressures(const ArmModel *m, const double *p, int n, armsim_error *err);

#endif
