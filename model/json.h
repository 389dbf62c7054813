/* JSON layer: the one place cJSON is used. Parameter documents in and out, and the JSON
 * forms of model results. Strings returned are malloc'd; the caller frees them. */
#ifndef ARM_JSON_H
#define ARM_JSON_H

#include "params.h"

struct ArmModel;
struct ArmEquilibrium;
struct ArmDataset;
struct ArmShape;
struct ArmMode;

/* Typed setters behind arm_params_set (params.c); the JSON loader uses them directly. */
int arm_params_set_number(ArmParams *p, const char *key, double v, char *err, int err_sz);
int arm_params_set_list(ArmParams *p, const char *key, const double *v, int n, char *err,
                        int err_sz);
int arm_params_set_name(ArmParams *p, const char *key, const char *v, char *err, int err_sz);
/* The field behind a scalar number key ("stiffness.k0" -> &p->k0), NULL for others. */
double *arm_params_number_field(ArmParams *p, const char *key);
/* The kind of a key's value; arm_params_key_kind gives -1 for an unknown key. */
typedef enum { ARM_KEY_INT, ARM_KEY_NUM, ARM_KEY_LIST, ARM_KEY_ENUM, ARM_KEY_STR } ArmKeyKind;
int arm_params_key_kind(const char *key);

/* Overlay a parameter document (text, NUL-terminated) onto p. With rebase = 1 a
 * "preset" key first resets p to that preset. Rejects malformed JSON (with line and
 * column), unknown or duplicate keys, wrong types and non-finite numbers. */
int arm_params_apply_json(ArmParams *p, const char *text, int rebase, char *err, int err_sz);
/* Read a file and overlay it (rebase = 1). */
int arm_params_load_file(ArmParams *p, const char *path, char *err, int err_sz);
/* The resolved document, pretty-printed. */
char *arm_params_to_json(const ArmParams *p);
/* The same, with the derived lists (masses, inertias, damping) left out unless they were
 * given: the form of the shipped presets, which hold for any module count. */
char *arm_params_to_json_ex(const ArmParams *p, int derived_lists);

/* Equilibrium result: q, s, theta_deg, tip, residual, modules [{s, theta, theta_deg}]. */
char *arm_json_equilibrium(const struct ArmModel *m, const double *q, double p1_kpa,
                           double p2_kpa, const struct ArmEquilibrium *info);
/* A table of numbers: {"columns": [...], "rows": [[...], ...]}. */
char *arm_json_table(const char *const *columns, int ncols, const double *rows, int nrows);

/* armsim validate: {"rows": [...], "summary": {"table2": {...}, "table3": {...}}} */
char *arm_json_validation(const ArmParams *p, const struct ArmDataset *ds, const double *s_model,
                          const double *theta_model_deg);
/* armsim inverse: p1, p2 (kPa), the reached s (m), theta_deg, tip and reachable */
char *arm_json_inverse(double p1_kpa, double p2_kpa, const struct ArmShape *reached,
                       int reachable);
/* armsim modes: {"modes": [{eigenvalue, frequency_hz, damping_ratio, coordinate}]} */
char *arm_json_modes(const struct ArmModel *m, double p1_kpa, double p2_kpa,
                     const struct ArmMode *modes, int n);

/* --- the server's documents --- */

/* What the state document says beyond the model: the session and its solver's health. */
typedef struct ArmStateInfo {
  const char *id;            /* session id, or NULL */
  long seq;                  /* display tick counter */
  const char *status;        /* "ok" | "error" */
  const char *error;         /* the last solver error, "" if none */
  double realtime_factor;    /* simulated s per wall s of computing */
  double lag_s;              /* s, how far simulated time trails the wall clock */
} ArmStateInfo;

/* {id, seq, t, p1, p2, s, theta_deg, tip, modules [{s, theta}], centerline [[x, z]...],
 *  actuators [[[x, z]...], [[x, z]...]], limits, model, solver}, unformatted */
char *arm_json_state(const struct ArmModel *m, const double *q, double t, double p1_kpa,
                     double p2_kpa, const ArmStateInfo *info);
/* {"error": {"status", "message", "field"}} */
char *arm_json_error(int status, const char *message, const char *field);
char *arm_json_health(int sessions, int max_sessions, double uptime_s, const char *renderer);

/* Request bodies. Each returns 0, or -1 with the offending key in field ("body" for
 * malformed JSON) and a one-line reason in err. Unknown keys, duplicates, wrong types,
 * NaN and infinities are refused. */
/* the cJSON version this build runs on, e.g. "1.7.15" */
const char *arm_cjson_version(void);

int arm_json_parse_pressures(const char *body, double *p1_kpa, double *p2_kpa, char *field,
                             int field_sz, char *err, int err_sz);
/* {"preset", "modules", "gravity": bool, "params": {document}} over defaults; resolved */
int arm_json_parse_session(const char *body, const ArmParams *defaults, ArmParams *out,
                           char *field, int field_sz, char *err, int err_sz);

#endif
