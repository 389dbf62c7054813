/* armsim's C API: the constant model and the mutable data of one run.
 *
 * As in MuJoCo's mjModel/mjData: one armsim_model (made from parameters, never changed
 * after) drives any number of armsim_data, each one run's state, pressures, loads,
 * obstacles and integrator memory. Give each thread its own data.
 *
 * The state as users see it is the view's coordinates (armsim_model_coordinate): the
 * planar arm's s1..sN (m), theta1..thetaN (rad), the others' s_J_I (m), bx_J_I, by_J_I
 * (rad), and their rates (m/s, rad/s). */
#ifndef ARMSIM_MODEL_H
#define ARMSIM_MODEL_H

#include "params.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct armsim_model armsim_model;
typedef struct armsim_data armsim_data;

/* --- the model --- */

/* Resolve p and build the model (the bending dampers' default searched when p gives
 * none, as the CLI does). p is copied: free it when you like. */
armsim_model *armsim_model_create(const armsim_params *p, armsim_error *err);
void armsim_model_free(armsim_model *m);
/* the resolved parameter document (`armsim params`) */
char *armsim_model_params_json(const armsim_model *m);

int armsim_model_npressures(const armsim_model *m);
int armsim_model_ncoords(const armsim_model *m);   /* coordinates (and rates) */
int armsim_model_nmodules(const armsim_model *m);
int armsim_model_nsections(const armsim_model *m);
/* the tip's components shown (2: x, z for the planar arm; 3: x, y, z) */
int armsim_model_ntip(const armsim_model *m);
/* names: "p1" | "p_1_2"; "s1", "theta1" | "s_1_1", "bx_1_1"; "sdot1" | "bxdot_1_1";
 * NULL when i is out of range */
const char *armsim_model_pressure_name(const armsim_model *m, int i);
const char *armsim_model_coordinate_name(const armsim_model *m, int i);
const char *armsim_model_rate_name(const armsim_model *m, int i);
/* the working range of every pressure and the atmosphere's, kPa absolute */
void armsim_model_pressure_range(const armsim_model *m, double *p_min_kpa, double *p_max_kpa,
                                 double *p_atm_kpa);
/* 1 when the model has obstacles or free objects (contacts to resolve) */
int armsim_model_has_contact(const armsim_model *m);

/* The trajectory table's columns, as `armsim simulate` prints them: t, the
 * coordinates, their rates, the readouts, the pressures, (contacts, objects), energy,
 * dissipated. */
int armsim_model_ncolumns(const armsim_model *m);
const char *armsim_model_column(const armsim_model *m, int i);

/* The straight rest state (q: ncoords values). */
void armsim_model_rest_state(const armsim_model *m, double *q);
/* The arm's tip (m, x, y, z; y = 0 for the planar arm) at coordinates q. */
int armsim_model_tip(const armsim_model *m, const double *q, double tip_m[3], armsim_error *err);

/* --- the data --- */

/* Straight at rest length, at rest, every pressure p_atm, t = 0, the model's loads and
 * obstacles. The data reads m: keep m alive as long as it. */
armsim_data *armsim_data_create(const armsim_model *m, armsim_error *err);
void armsim_data_free(armsim_data *d);
/* back to the state armsim_data_create gives (the loads and obstacles too); the
 * tolerances set stay */
void armsim_data_reset(armsim_data *d);
const armsim_model *armsim_data_model(const armsim_data *d);

/* the commanded pressures from now on (kPa absolute, npressures of them), each within
 * [p_min, p_max]; a refusal changes nothing. Under the parameter `supply: "ideal"` (the
 * default) they are in the chambers at once; under "valve" the regulators fill the
 * chambers toward them (docs/model.md, the supply). */
int armsim_data_set_pressures(armsim_data *d, const double *p_kpa, int n, armsim_error *err);
/* the pressures in the chambers now, and the commanded ones (kPa, npressures each): the
 * same under the ideal supply */
void armsim_data_pressures(const armsim_data *d, double *p_kpa);
void armsim_data_pressures_cmd(const armsim_data *d, double *p_cmd_kpa);
/* The state (ncoords values each; NULL keeps that part). Lengths must be > 0 and the
 * arm clear of obstacles; the integrator restarts from it. */
int armsim_data_set_state(armsim_data *d, const double *q, const double *qd, armsim_error *err);
void armsim_data_state(const armsim_data *d, double *q, double *qd);
double armsim_data_time(const armsim_data *d);
void armsim_data_tip(const armsim_data *d, double tip_m[3]);
/* CVODE's tolerances (defaults 1e-6, 1e-9, as `simulate --rtol --atol`) */
int armsim_data_set_tolerances(armsim_data *d, double rtol, double atol, armsim_error *err);
/* the state as one row of the trajectory table (ncolumns values) */
void armsim_data_row(armsim_data *d, double *row);
/* integrator counters since its last restart: steps, right-hand sides, Newton matrices */
void armsim_data_stats(const armsim_data *d, long *steps, long *rhs_evals, long *jac_evals);

#ifdef __cplusplus
}
#endif
#endif
