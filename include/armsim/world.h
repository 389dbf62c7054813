/* armsim's C API: the arm in a world: loads, obstacles and free objects of one data.
 *
 * A model's loads, obstacles and objects come from its parameter document ("loads",
 * "obstacles", "objects": docs/parameters.md); a data starts with them and may replace
 * its loads and obstacles as it runs (a session's do, on the server), in the same JSON
 * shapes as the document and the HTTP API:
 *
 *   armsim_data_set_loads_json(d, "{\"loads\": [{\"module\": 3, \"force\": [0, 0, 2]}]}", &e);
 *                                                        // N, at module 3's tip, base frame
 *   armsim_data_set_obstacles_json(d, "{\"obstacles\": [{\"type\": \"plane\","
 *                                     " \"point\": [0.1, 0, 0], \"normal\": [-1, 0, 0]}]}", &e);
 */
#ifndef ARMSIM_WORLD_H
#define ARMSIM_WORLD_H

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The loads in force from now on, the whole list ({"loads": [...]}, or the bare list):
 * a step in the force, as a pressure step is. A refusal changes nothing. */
int armsim_data_set_loads_json(armsim_data *d, const char *json, armsim_error *err);
/* The obstacles from now on, the whole list ({"obstacles": [...]}, or the bare list).
 * One the arm as it is now would sit deeper inside than before is refused. */
int armsim_data_set_obstacles_json(armsim_data *d, const char *json, armsim_error *err);
/* {"loads": [...], "obstacles": [...], "objects": [...]}: the data's now (objects at
 * their current poses) */
char *armsim_data_world_json(const armsim_data *d);
/* the free objects' poses: 7 values each (x, y, z in m, then the unit quaternion qw,
 * qx, qy, qz); their count */
int armsim_data_object_poses(const armsim_data *d, double *pose);
/* energy (J): T + V - the pressures' and loads' work + the contacts' springs, as the
 * table's energy column; and what the dampers and friction took since t = 0 */
void armsim_data_energy(armsim_data *d, double *energy_j, double *dissipated_j);

#ifdef __cplusplus
}
#endif
#endif
