/* The server's JSON documents: the live state, the error document, health, and the
 * request bodies (each refusal an ArmError whose field is the key at fault, "body" for
 * malformed JSON). Strings returned are malloc'd; the caller frees them. */
#ifndef ARM_SERVER_DOCUMENTS_H
#define ARM_SERVER_DOCUMENTS_H

#include "follow.h"
#include "model/model.h"
#include "model/params_io.h"
#include "render/scene.h"

/* What the state document says beyond the model: the session and its solver's health. */
typedef struct ArmStateInfo {
  const char *id;            /* session id, or NULL */
  long seq;                  /* display tick counter */
  const char *status;        /* "ok" | "error" */
  const char *error;         /* the last solver error, "" if none */
  double realtime_factor;    /* simulated s per wall s of computing */
  double lag_s;              /* s, how far simulated time trails the wall clock */
  const ArmLoad *loads;      /* the loads in force (the document's list), nloads of them */
  int nloads;
  /* an arm with obstacles: its touching points (the first ncontacts of contact_count),
   * the contacts' total force on each section (N, magnitudes) */
  const ArmContact *contacts;
  int ncontacts, contact_count;
  const double *contact_force;  /* NULL: no contact keys (an arm that has no obstacles) */
  /* the obstacles in place now (the data's: moved by POST .../obstacles), and the free
   * objects' poses now (7 each: x, y, z, qw, qx, qy, qz; the model's m->nobj of them) */
  const ArmObstacle *obstacles;
  int nobstacles;
  const double *object_poses;
  /* the commanded pressures (np, kPa; NULL: the document's "pressures", the chambers',
   * stand for them too) and the follow mode's state (NULL: no "follow" key) */
  const double *p_cmd;
  const ArmFollowState *follow;
} ArmStateInfo;

/* One document for every arm, unformatted: {id, seq, t, then the arm as
 * arm_json_add_arm gives it (arm, pressures [np] (the chambers') and each by name, then
 * pressures_cmd [np] (the commands), the readouts by name,
 * q, tip, modules, sections [{s, kappa, phi_deg, theta_deg, tip}]), limits, model {arm,
 * preset, modules, gravity, pressure_names, sections [{modules, actuators,
 * actuator_angles_deg, actuator_radius, sleeve_diameter}], rod_length and
 * sleeve_diameter (the first section's), obstacles (the model's document's)}, loads,
 * obstacles (info's: in place now), objects (the model's, at info's poses), with
 * info->contact_force the contacts (contact_count, contact_force, contacts), scene,
 * solver, follow (info's, when given: arm_json_follow's without its rows)}; an arm in
 * its x-z plane adds
 * its outline for a canvas: centerline [[x, z]...], actuators [[[x, z]...] x 2] (at -r
 * and +r of each module's axis).
 * scene (when given, built from the same state) holds the primitives that move:
 * {primitives: [...], legend_marks: [u per pressure]} */
char *arm_json_state(const ArmModel *m, const double *q, double t, const double *p_kpa,
                     const ArmStateInfo *info, const ArmScene *scene);
/* The scene's part that does not move, for a canvas of cam's size: {background,
 * camera {width, height, view_proj (16, column major, world to clip)}, legend {rect
 * [x0, y0, x1, y1] px, p_min, p_max, stops [33 colours, u = 0..1]}, primitives [...]}.
 * A primitive: {kind: box|tube|sphere|cone, tag, color "#rrggbb", and lo, hi | radius,
 * points | center, radius | base, apex, radius}, world coordinates in m. */
char *arm_json_scene(const ArmScene *s, const ArmCamera *cam);
/* Once, before the server's threads start: the state document's tree then comes from
 * a bump arena of the thread building it (cJSON's hooks; every other use of cJSON still
 * gets malloc and free). Without it, arm_json_state works as well, on malloc. */
void arm_json_init(void);
/* cJSON_PrintUnformatted's text of item, byte for byte, faster on numbers (the state
 * document's printer); malloc'd, NULL out of memory */
struct cJSON;
char *arm_json_print(const struct cJSON *item);
/* The follow document: {"active": false, "stopped": null | why} or {"active": true,
 * "kind": "circle" | "path", "t", "target" [3], "tip" [3], "error_m", "rms_error_m",
 * "saturated", "done", "ticks", "rate_hz", "period_s"}, and with spec (GET and POST
 * .../follow) what was asked: "circle" {center, radius, normal} or "repeat", and "path"
 * [[t, x, y, z], ...] (the rows the controller follows) */
char *arm_json_follow(const ArmFollowState *st, const ArmFollowSpec *spec);
/* {"error": {"status", "message", "field"}} */
char *arm_json_error(int status, const char *message, const char *field);
char *arm_json_health(int sessions, int max_sessions, double uptime_s, const char *renderer);

/* Request bodies: 0, or -1 with err (unknown keys, duplicates, wrong types, NaN and
 * infinities are refused). */
/* {"p1": kPa, "p2": kPa} (np = 2), or {"pressures": [np values]} for any arm */
int arm_json_parse_pressures(const char *body, int np, double *p_kpa, ArmError *err);
/* POST .../inverse: {"tip": [x, y, z]} (m, the arm's base frame: *section = -1), or
 * {"section": J (1..nsec), "s": m, "kappa": 1/m, "phi_deg": deg} (*section = J - 1;
 * target = s, theta cos phi, theta sin phi as arm_inverse_spatial takes it) */
int arm_json_parse_inverse(const char *body, int nsec, int *section, double *target, ArmError *err);
/* POST .../follow: {"circle": {"center": [x, y, z], "radius": m, "period": s, "normal":
 * [nx, ny, nz]}} or {"path": [[t, x, y, z], ...], "repeat": bool}, and "rate_hz"
 * (docs/http-api.md has the ranges), for arm m (the planar arm's circles and paths lie
 * in its x-z plane) into spec; -1 with err and *status 400 (the body's form) or 422 (a
 * value out of its range) */
int arm_json_parse_follow(const char *body, const ArmModel *m, ArmFollowSpec *spec, int *status, ArmError *err);
/* its answer: {"reachable", "reached": [3], "pressures": [np]} */
char *arm_json_inverse_answer(int reachable, const double *reached, const double *p, int np);
/* {"preset", "world": NAME, "arm": planar|section|octarm, "sections": S, "modules" (per
 * section on a spatial arm), "gravity": bool, "params": {document}}, resolved. Without a
 * world over defaults; with one, the world of worlds_dir (worlds.h) over the preset (the
 * body's, else consistent), into world (its pressures; world->name "" without one), the
 * other keys over it. -1 with err and *status: 400 (the body), 404 (no such world), 500
 * (its file does not read). */
int arm_json_parse_session(const char *body, const ArmParams *defaults, const char *worlds_dir, ArmParams *out,
                           ArmWorld *world, int *status, ArmError *err);

#endif
