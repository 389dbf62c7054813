/* armsim's C API: the version, errors and memory rules every part shares.
 *
 * Conventions of the whole API
 *   Errors    a function that can fail returns 0 (or a pointer) on success and -1 (or
 *             NULL) on failure, filling the armsim_error it is given (NULL: none wanted)
 *             with the field at fault and a one-line message naming the allowed range,
 *             worded as the CLI words it. A refused call changes nothing.
 *   Memory    what a function returns as char * is malloc'd: free it with armsim_free.
 *             Every object has a _create and a _free; _free(NULL) does nothing.
 *   Threads   an armsim_model is constant once made: any number of threads may read it
 *             and make data from it at once. An armsim_data, an armsim_params and an
 *             armsim_renderer belong to one thread at a time. Functions taking only a
 *             model (equilibrium, inverse, modes) make their own scratch and may run on
 *             several threads over one model.
 *   Units     SI, except pressures: kPa absolute (p_atm = 101.325 by default). Angles
 *             in rad in the coordinates, in deg where a name ends in _deg.
 *   Names     coordinates, pressures and table columns are named as the CLI's tables
 *             name them: the planar arm's s1..sN, theta1..thetaN, p1, p2; other arms'
 *             s_J_I, bx_J_I, by_J_I, p_J_A (section J, module I, actuator A, 1-based). */
#ifndef ARMSIM_COMMON_H
#define ARMSIM_COMMON_H

#ifdef __cplusplus
extern "C" {
#endif

#define ARMSIM_VERSION_MAJOR 1
#define ARMSIM_VERSION_MINOR 0
#define ARMSIM_VERSION_PATCH 0
#define ARMSIM_VERSION_STRING "1.0.0"

/* room enough for any model's values: pressures, coordinates (as the view names them),
 * trajectory columns */
#define ARMSIM_MAX_PRESSURES 32
#define ARMSIM_MAX_COORDS 600
#define ARMSIM_MAX_COLUMNS 1400

typedef struct armsim_error {
  char field[64];     /* the option or key at fault ("p1", "--modules", "modules"); "" if none */
  char message[256];  /* one line, no newline */
} armsim_error;

/* the library's version, "1.0.0", as the headers it was built with name it */
const char *armsim_version(void);
/* the library and what its model runs on, one per line: armsim, SUNDIALS, GSL, cJSON */
const char *armsim_build_info(void);
/* free what the API returned as char * */
void armsim_free(void *p);

#ifdef __cplusplus
}
#endif
#endif
