/* A step response with a pressure change, through armsim's C API alone
 * (<armsim/armsim.h>): the paper's planar arm, from the straight rest state at
 * 250/150 kPa, switched to 150/250 kPa at t = 1 s; its tip (x, z in m) every 0.1 s for
 * 2 s, as CSV. `armsim simulate --schedule` of the same steps prints the same numbers
 * (tests/install.sh holds them to these digits).
 *
 * Built against an installed armsim (make install; examples/Makefile):
 *   cc -std=c11 -o step_response step_response.c $(pkg-config --cflags --libs armsim)
 */
#include <armsim/armsim.h>

#include <stdio.h>

int main(void) {
  armsim_error e = {0};
  armsim_params *p = armsim_params_create("consistent", &e);   /* the planar arm, N = 3 */
  armsim_model *m = p ? armsim_model_create(p, &e) : NULL;
  armsim_params_free(p);                                         /* the model has its copy */
  armsim_data *d = m ? armsim_data_create(m, &e) : NULL;
  const double before[2] = {250, 150}, after[2] = {150, 250};  /* p1, p2: kPa absolute */
  int rc = !d || armsim_data_set_pressures(d, before, 2, &e);
  if (!rc) printf("t,tip_x,tip_z\n");
  for (int k = 0; !rc && k <= 20; k++) {
    const double t = k * 0.1; /* s: each time from k, so no sum of steps drifts off 2.0 */
    if (k > 0) rc = armsim_integrate(d, t, &e);
    double tip[3];
    armsim_data_tip(d, tip);
    if (!rc) printf("%.1f,%.6f,%.6f\n", t, tip[0], tip[2]);
    /* the step at t = 1 s: the integrator restarts there */
    if (!rc && k == 10) rc = armsim_data_set_pressures(d, after, 2, &e);
  }
  if (rc) fprintf(stderr, "step_response: %s%s%s\n", e.field, *e.field ? ": " : "", e.message);
  armsim_data_free(d);
  armsim_model_free(m);
  return rc ? 1 : 0;
}
