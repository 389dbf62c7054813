/* armsim's C API: parameter documents.
 *
 * A parameter set starts from a preset and is laid over, in the CLI's order, by a
 * world, a document, the arm's kind and counts, and single keys:
 *
 *   armsim_error e;
 *   armsim_params *p = armsim_params_create("consistent", &e);
 *   armsim_params_set_arm(p, "octarm", &e);          // --arm octarm
 *   armsim_params_set_modules(p, 5, &e);             // --modules 5
 *   armsim_params_set(p, "p_max", "400", &e);        // --set p_max=400 (kPa)
 *   armsim_model *m = armsim_model_create(p, &e);    // model.h
 *   armsim_params_free(p);                           // the model keeps its own copy
 *
 * The keys, their units and ranges are docs/parameters.md's (`armsim params --keys`). */
#ifndef ARMSIM_PARAMS_H
#define ARMSIM_PARAMS_H

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct armsim_params armsim_params;

/* Table I's values under a preset's switches: "paper" (the paper's equations as
 * printed, N = 3) or "consistent" (NULL: "consistent"); the planar arm. */
armsim_params *armsim_params_create(const char *preset, armsim_error *err);
armsim_params *armsim_params_copy(const armsim_params *p);
void armsim_params_free(armsim_params *p);

/* Lay a parameter document (JSON text) over p; a "preset" key in it first resets p to
 * that preset. Unknown or duplicate keys, wrong types, malformed JSON are refused. */
int armsim_params_apply_json(armsim_params *p, const char *json, armsim_error *err);
/* the same from a file (the message starts with its path) */
int armsim_params_load_file(armsim_params *p, const char *path, armsim_error *err);
/* Lay a world over p (`--world`): a file path, or the name of a shipped world
 * ("wall_octarm": data/worlds/NAME.json of the installed or the source tree). The
 * pressures it is shown at (kPa) go to pressures_kpa (room for ARMSIM_MAX_PRESSURES;
 * may be NULL) and their count to *npressures (0: it names none). */
int armsim_params_load_world(armsim_params *p, const char *world, double *pressures_kpa, int *npressures,
                             armsim_error *err);
/* One key, its value as text: `--set KEY=VALUE` ("p_max", "400"; "sections[2].radius") */
int armsim_params_set(armsim_params *p, const char *key, const char *value, armsim_error *err);
/* --arm: "planar" | "section" | "octarm" */
int armsim_params_set_arm(armsim_params *p, const char *arm, armsim_error *err);
/* --sections: sections in series, 1..8 */
int armsim_params_set_sections(armsim_params *p, int sections, armsim_error *err);
/* --modules: modules of each section, 1..200 */
int armsim_params_set_modules(armsim_params *p, int modules, armsim_error *err);
/* --gravity: 1 hanging (0, 0, 9.81 m/s^2), 0 none */
int armsim_params_set_gravity(armsim_params *p, int on, armsim_error *err);
/* Check p whole, as a model made from it would: every key within its range, the counts
 * and lists consistent (0, or -1 naming the first field at fault); p is not changed */
int armsim_params_validate(const armsim_params *p, armsim_error *err);
/* The document as `armsim params` prints it (resolved: derived values filled in) */
char *armsim_params_to_json(const armsim_params *p, armsim_error *err);

#ifdef __cplusplus
}
#endif
#endif
