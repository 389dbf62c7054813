/* Parameter documents (JSON, through cJSON): the shipped presets, documents in and out.
 * Derived from the key table of params.h: a key added there is read and written here
 * without a change. Strings returned are malloc'd; the caller frees them. */
#ifndef ARM_PARAMS_IO_H
#define ARM_PARAMS_IO_H

#include "params.h"

/* Table I defaults with the preset's switches: "paper" (paper/paper/paper, N = 3) or
 * "consistent" (arc/work/abs), each overlaid with its shipped data/params/NAME.json. */
int arm_params_preset(ArmParams *p, const char *name, ArmError *err);

/* Overlay a parameter document (text, NUL-terminated) onto p. With rebase = 1 a
 * "preset" key first resets p to that preset. Rejects malformed JSON (with line and
 * column), unknown or duplicate keys, wrong types and non-finite numbers. */
int arm_params_apply_json(ArmParams *p, const char *text, int rebase, ArmError *err);
/* Read a file and overlay it (rebase = 1); the message starts with the path. */
int arm_params_load_file(ArmParams *p, const char *path, ArmError *err);

/* The resolved document, pretty-printed, every number as it reads back (%.17g). */
char *arm_params_to_json(const ArmParams *p);
/* The same, with the derived lists (masses, inertias, damping) left out unless they were
 * given: the form of the shipped presets, which hold for any module count. */
char *arm_params_to_json_ex(const ArmParams *p, int derived_lists);

/* A body {"loads": [...]} (the document's form of each load) into loads (at most
 * ARM_MAX_LOADS) and *n; the ranges are arm_loads_check's. -1 with the field named. */
int arm_loads_parse_json(const char *text, ArmLoad *loads, int *n, ArmError *err);
/* The loads as the document's list: a cJSON array (cJSON *), for a document being built */
void *arm_loads_json(const ArmLoad *loads, int n);

/* The obstacles as the document's list: a cJSON array (cJSON *) */
void *arm_obstacles_json(const ArmObstacle *obstacles, int n);

/* The objects as the document's list: a cJSON array (cJSON *) */
void *arm_objects_json(const ArmObject *objects, int n);
/* {"loads": [...], "obstacles": [...], "objects": [...]}, the document's lists (malloc'd) */
char *arm_world_state_json(const ArmLoad *loads, int nloads, const ArmObstacle *obstacles, int nobstacles,
                           const ArmObject *objects, int nobjects);
/* A body {"obstacles": [...]} (the document's form) into obstacles (at most
 * ARM_MAX_OBSTACLES) and *n: a session's obstacles moved. -1 with the field named. */
int arm_obstacles_parse_json(const char *text, ArmObstacle *obstacles, int *n, ArmError *err);

/* A world (data/worlds/NAME.json): a parameter document (its arm, sections, gravity,
 * loads, obstacles, objects and contact keys) with a name, a description and the
 * pressures it is shown at ("pressures": [kPa...], or "p1", "p2" for the planar arm).
 * Overlaid onto p as a document is (rebase = 1); the pressures are counted against the
 * model by whoever uses them (arm_check_pressure_vector). */
typedef struct ArmWorld {
  char name[64];
  char description[512];
  double pressures[ARM_MAX_PRESSURES]; /* kPa absolute */
  int npressures;                      /* 0: none given (p_atm) */
} ArmWorld;
int arm_world_apply_json(ArmParams *p, const char *text, ArmWorld *w, ArmError *err);
/* Read a file and overlay it; the message starts with the path. */
int arm_world_load_file(ArmParams *p, const char *path, ArmWorld *w, ArmError *err);

/* the cJSON version this build runs on, e.g. "1.7.15" */
const char *arm_cjson_version(void);

#endif
