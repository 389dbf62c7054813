/* The worlds a server offers: the parameter documents of a directory (data/worlds/NAME.json,
 * model/params_io.h's ArmWorld), read when asked, so that a world added to the directory
 * is offered without a restart. A world's name is its document's "name", else its
 * file's stem. Knows nothing of HTTP: the caller maps the codes below to statuses. */
#ifndef ARM_SERVER_WORLDS_H
#define ARM_SERVER_WORLDS_H

#include "model/params_io.h"

#define ARM_WORLDS_MAX 64   /* files a directory's listing reads, in name order */

/* {"worlds": [{"name", "description", "arm", "pressures": [kPa...] ([] when the world
 * names none: p_atm)}, ...]} in name order, each laid over the consistent preset to read
 * its arm; a file that does not read or resolve is listed as {"name", "error"}. dir NULL
 * or missing: an empty list. malloc'd. */
char *arm_worlds_json(const char *dir);

/* The world `name` of dir laid over p (arm_world_apply_json, the world's keys over p's)
 * into w: 0; ARM_WORLD_UNKNOWN when dir has none of that name (err lists those it has);
 * ARM_WORLD_BROKEN when its file does not read or parse (err says why). err's field is
 * "world" either way. */
enum { ARM_WORLD_UNKNOWN = 1, ARM_WORLD_BROKEN = 2 };
int arm_worlds_load(const char *dir, const char *name, ArmParams *p, ArmWorld *w, ArmError *err);

#endif
