/* Built from the parameter, kinematics and dynamics objects alone (util, params,
 * params_io, presets, chain, model, linalg) with only libm, cJSON and SUNDIALS' CVODE
 * library (for its dense kernels): a call from these files up into the integrator, the
 * analyses, the renderer or the server is an undefined symbol, and the build breaks.
 * It then runs one right-hand side and checks it against gravity. */
#include <math.h>
#include <stdio.h>

#include "model/model.h"
#include "model/params_io.h"

int main(void) {
  ArmParams p;
  ArmError err;
  int failed = 0;
  if (arm_params_preset(&p, "consistent", &err)) {
    fprintf(stderr, "layering: %s\n", err.message);
    return 1;
  }
  ArmModel *m = arm_model_build(&p, &err);
  ArmData *d = m ? arm_data_create(m) : NULL;
  double qdd[6];
  /* straight at rest length, pressures p_atm: the springs are slack, so the one force is
   * gravity along +z and every mass falls freely at first: sdot'_1 = g, the others 0,
   * and no bend */
  if (!d || arm_accel(m, d, d->q, d->qd, (const double[]){p.p_atm, p.p_atm}, qdd) != 0) {
    fprintf(stderr, "layering: no right-hand side\n");
    failed = 1;
  } else {
    failed = !(fabs(qdd[0] - 9.81) < 1e-12 && fabs(qdd[1]) < 1e-12 && fabs(qdd[2]) < 1e-12);
    for (int i = 3; i < 6; i++) failed |= !(fabs(qdd[i]) < 1e-12);
    if (failed)
      fprintf(stderr, "layering: qdd = %g %g %g %g %g %g\n", qdd[0], qdd[1], qdd[2], qdd[3], qdd[4], qdd[5]);
  }
  arm_data_free(d);
  arm_model_free(m);
  printf("layering: %d passed, %d failed\n", !failed, failed);
  return failed;
}
