/* JSON layer over cJSON 1.7: parameter documents and result documents. */
#include "json.h"
#include "analysis.h"
#include "model.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ERR(...) arm_errorf(err, err_sz, __VA_ARGS__)

static void line_col(const char *text, const char *at, int *line, int *col) {
  *line = 1;
  *col = 1;
  for (const char *c = text; c < at && *c; c++) {
    if (*c == '\n') { (*line)++; *col = 1; }
    else (*col)++;
  }
}

static int apply_value(ArmParams *p, const char *key, const cJSON *v, char *err, int err_sz) {
  int kind = arm_params_key_kind(key);
  if (kind < 0) return ERR("%s: unknown parameter key", key);
  switch (kind) {
  case ARM_KEY_INT:
  case ARM_KEY_NUM:
    if (!cJSON_IsNumber(v)) return ERR("%s: expects a number", key);
    /* cJSON turns 1e999 into inf; the setter rejects it */
    return arm_params_set_number(p, key, v->valuedouble, err, err_sz);
  case ARM_KEY_ENUM:
  case ARM_KEY_STR:
    if (!cJSON_IsString(v)) return ERR("%s: expects a string", key);
    return arm_params_set_name(p, key, v->valuestring, err, err_sz);
  case ARM_KEY_LIST: {
    if (!cJSON_IsArray(v)) return ERR("%s: expects a list of numbers", key);
    double vals[ARM_MAX_MODULES];
    int n = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, v) {
      if (n == ARM_MAX_MODULES) return ERR("%s: more than %d values", key, ARM_MAX_MODULES);
      if (!cJSON_IsNumber(e)) return ERR("%s[%d]: expects a number", key, n);
      vals[n++] = e->valuedouble;
    }
    return arm_params_set_list(p, key, vals, n, err, err_sz);
  }
  }
  return ERR("%s: unknown parameter key", key);
}

/* cJSON keeps duplicate keys; a document that says a thing twice is an error */
static int check_duplicates(const cJSON *obj, const char *prefix, char *err, int err_sz) {
  for (const cJSON *a = obj->child; a; a = a->next)
    for (const cJSON *b = a->next; b; b = b->next)
      if (a->string && b->string && strcmp(a->string, b->string) == 0)
        return ERR("%s%s: duplicate key", prefix, a->string);
  return 0;
}

int arm_params_apply_json(ArmParams *p, const char *text, int rebase, char *err, int err_sz) {
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithOpts(text, &end, 1);
  int rc = -1;
  if (!root) {
    int line, col;
    line_col(text, end ? end : text, &line, &col);
    return ERR("params: malformed JSON at line %d, column %d", line, col);
  }
  if (!cJSON_IsObject(root)) { ERR("params: the document must be a JSON object"); goto done; }
  if (check_duplicates(root, "", err, err_sz)) goto done;

  const cJSON *preset = cJSON_GetObjectItemCaseSensitive(root, "preset");
  if (preset) {
    if (!cJSON_IsString(preset)) { ERR("preset: expects a string"); goto done; }
    if (rebase && strcmp(preset->valuestring, "custom") != 0) {
      if (arm_params_preset(p, preset->valuestring, err, err_sz)) goto done;
    } else if (arm_params_set_name(p, "preset", preset->valuestring, err, err_sz)) {
      goto done;
    }
  }
  for (const cJSON *it = root->child; it; it = it->next) {
    if (strcmp(it->string, "preset") == 0) continue;
    if (strcmp(it->string, "stiffness") == 0) {
      if (!cJSON_IsObject(it)) { ERR("stiffness: expects an object {k0, k1}"); goto done; }
      if (check_duplicates(it, "stiffness.", err, err_sz)) goto done;
      for (const cJSON *s = it->child; s; s = s->next) {
        char key[64];
        snprintf(key, sizeof key, "stiffness.%s", s->string);
        if (apply_value(p, key, s, err, err_sz)) goto done;
      }
      continue;
    }
    if (strchr(it->string, '.') || apply_value(p, it->string, it, err, err_sz)) {
      if (strchr(it->string, '.')) ERR("%s: unknown parameter key", it->string);
      goto done;
    }
  }
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}

int arm_params_load_file(ArmParams *p, const char *path, char *err, int err_sz) {
  char *buf = arm_read_text_file("params", path, 1 << 20, err, err_sz);
  if (!buf) return -1;
  char inner[ARM_ERR_SZ];
  int rc = arm_params_apply_json(p, buf, 1, inner, sizeof inner);
  if (rc) snprintf(err, (size_t)err_sz, "%s: %s", path, inner);
  free(buf);
  return rc;
}

static cJSON *number_array(const double *v, int n) {
  return cJSON_CreateDoubleArray(v, n);
}

char *arm_params_to_json(const ArmParams *p) { return arm_params_to_json_ex(p, 1); }

char *arm_params_to_json_ex(const ArmParams *p, int derived_lists) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "preset", p->preset);
  cJSON_AddNumberToObject(o, "modules", p->modules);
  cJSON_AddStringToObject(o, "kinematics", arm_kinematics_name(p->kinematics));
  cJSON_AddStringToObject(o, "actuation", arm_actuation_name(p->actuation));
  cJSON_AddStringToObject(o, "rotation", arm_rotation_name(p->rotation));
  cJSON_AddNumberToObject(o, "gravity", p->gravity);
  cJSON_AddNumberToObject(o, "rest_length", p->rest_length);
  cJSON_AddNumberToObject(o, "rod_length", p->rod_length);
  cJSON_AddNumberToObject(o, "sleeve_diameter", p->sleeve_diameter);
  cJSON_AddNumberToObject(o, "force_gain", p->force_gain);
  cJSON *st = cJSON_AddObjectToObject(o, "stiffness");
  cJSON_AddNumberToObject(st, "k0", p->k0);
  cJSON_AddNumberToObject(st, "k1", p->k1);
  if (derived_lists || p->masses_given)
    cJSON_AddItemToObject(o, "masses", number_array(p->masses, p->modules));
  if (derived_lists || p->inertias_given)
    cJSON_AddItemToObject(o, "inertias", number_array(p->inertias, p->modules));
  if (derived_lists || p->damping_given)
    cJSON_AddItemToObject(o, "damping", number_array(p->damping, p->modules));
  cJSON_AddNumberToObject(o, "damping_ratio", p->damping_ratio);
  cJSON_AddNumberToObject(o, "p_atm", p->p_atm);
  cJSON_AddNumberToObject(o, "p_min", p->p_min);
  cJSON_AddNumberToObject(o, "p_max", p->p_max);
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_equilibrium(const ArmModel *m, const double *q, double p1_kpa, double p2_kpa,
                           const ArmEquilibrium *info) {
  ArmShape sh = arm_shape(m, q);
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "p1", p1_kpa);
  cJSON_AddNumberToObject(o, "p2", p2_kpa);
  cJSON_AddItemToObject(o, "q", number_array(q, m->nq));
  cJSON_AddNumberToObject(o, "s", sh.s);
  cJSON_AddNumberToObject(o, "theta_deg", sh.theta * 180.0 / M_PI);
  cJSON_AddItemToObject(o, "tip", number_array(sh.tip, 2));
  cJSON_AddNumberToObject(o, "residual", info->residual);
  cJSON_AddNumberToObject(o, "iterations", info->iterations);
  cJSON_AddNumberToObject(o, "continuation_steps", info->continuation);
  cJSON *mods = cJSON_AddArrayToObject(o, "modules");
  for (int i = 0; i < m->n; i++) {
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "s", q[i]);
    cJSON_AddNumberToObject(e, "theta", q[m->n + i]);
    cJSON_AddNumberToObject(e, "theta_deg", q[m->n + i] * 180.0 / M_PI);
    cJSON_AddItemToArray(mods, e);
  }
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_table(const char *const *columns, int ncols, const double *rows, int nrows) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddItemToObject(o, "columns", cJSON_CreateStringArray(columns, ncols));
  cJSON *r = cJSON_AddArrayToObject(o, "rows");
  for (int i = 0; i < nrows; i++)
    cJSON_AddItemToArray(r, number_array(rows + (size_t)i * ncols, ncols));
  char *s = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return s;
}

static cJSON *rms_object(ArmTableRms r) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "rows", r.rows);
  cJSON_AddNumberToObject(o, "rms_s_paper_mm", r.s_paper_mm);
  cJSON_AddNumberToObject(o, "rms_theta_paper_deg", r.theta_paper_deg);
  cJSON_AddNumberToObject(o, "rms_s_model_mm", r.s_model_mm);
  cJSON_AddNumberToObject(o, "rms_theta_model_deg", r.theta_model_deg);
  return o;
}

char *arm_json_validation(const ArmParams *p, const ArmDataset *ds, const double *s_model,
                          const double *theta_model_deg) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "preset", p->preset);
  cJSON_AddNumberToObject(o, "modules", p->modules);
  cJSON *rows = cJSON_AddArrayToObject(o, "rows");
  for (int i = 0; i < ds->n; i++) {
    const ArmMeasurement *r = &ds->rows[i];
    cJSON *row = cJSON_CreateObject();
    cJSON_AddNumberToObject(row, "p1", r->p1);
    cJSON_AddNumberToObject(row, "p2", r->p2);
    cJSON_AddNumberToObject(row, "gravity", r->gravity);
    cJSON_AddNumberToObject(row, "s_measured", r->s);
    cJSON_AddNumberToObject(row, "theta_measured", r->theta_deg);
    cJSON_AddNumberToObject(row, "s_paper", r->s_paper);   /* NaN prints as null */
    cJSON_AddNumberToObject(row, "theta_paper", r->theta_paper_deg);
    cJSON_AddNumberToObject(row, "s_model", s_model[i]);
    cJSON_AddNumberToObject(row, "theta_model", theta_model_deg[i]);
    cJSON_AddItemToArray(rows, row);
  }
  cJSON *sum = cJSON_AddObjectToObject(o, "summary");
  cJSON_AddItemToObject(sum, "table2", rms_object(arm_table_rms(ds, 1, s_model, theta_model_deg)));
  cJSON_AddItemToObject(sum, "table3", rms_object(arm_table_rms(ds, 0, s_model, theta_model_deg)));
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_inverse(double p1_kpa, double p2_kpa, const ArmShape *reached, int reachable) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "p1", p1_kpa);
  cJSON_AddNumberToObject(o, "p2", p2_kpa);
  cJSON_AddNumberToObject(o, "s", reached->s);
  cJSON_AddNumberToObject(o, "theta_deg", reached->theta * 180.0 / M_PI);
  cJSON_AddItemToObject(o, "tip", number_array(reached->tip, 2));
  cJSON_AddBoolToObject(o, "reachable", reachable);
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_modes(const ArmModel *m, double p1_kpa, double p2_kpa, const ArmMode *modes,
                     int n) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "p1", p1_kpa);
  cJSON_AddNumberToObject(o, "p2", p2_kpa);
  cJSON *list = cJSON_AddArrayToObject(o, "modes");
  for (int k = 0; k < n; k++) {
    cJSON *e = cJSON_CreateObject();
    double ev[2] = {modes[k].re, modes[k].im};
    char name[16];
    cJSON_AddItemToObject(e, "eigenvalue", number_array(ev, 2));
    cJSON_AddNumberToObject(e, "frequency_hz", modes[k].frequency_hz);
    cJSON_AddNumberToObject(e, "damping_ratio", modes[k].damping_ratio);
    /* a real eigenvalue is half of an overdamped pair, not an oscillation */
    cJSON_AddStringToObject(e, "kind", modes[k].im > 0 ? "oscillatory" : "real");
    cJSON_AddStringToObject(e, "coordinate", arm_coordinate_name(m, modes[k].coordinate, name, sizeof name));
    cJSON_AddItemToArray(list, e);
  }
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

/* --- the live state and the requests of the server --- */

/* polyline coordinates to the micrometre: shorter text, nothing a canvas can show */
static double um(double v) { return round(v * 1e6) / 1e6; }

static cJSON *polyline(const ArmModel *m, const double *q, double offset, int ppm) {
  cJSON *a = cJSON_CreateArray();
  double xz[2 * 64];
  for (int k = 0; k < m->n; k++) {
    arm_module_polyline(m, q, k, offset, ppm, xz);
    for (int i = k ? 1 : 0; i < ppm; i++) {
      double pt[2] = {um(xz[2 * i]), um(xz[2 * i + 1])};
      cJSON_AddItemToArray(a, cJSON_CreateDoubleArray(pt, 2));
    }
  }
  return a;
}

char *arm_json_state(const ArmModel *m, const double *q, double t, double p1, double p2,
                     const ArmStateInfo *info) {
  cJSON *o = cJSON_CreateObject();
  if (info->id) cJSON_AddStringToObject(o, "id", info->id);
  cJSON_AddNumberToObject(o, "seq", (double)info->seq);
  cJSON_AddNumberToObject(o, "t", t);
  cJSON_AddNumberToObject(o, "p1", p1);
  cJSON_AddNumberToObject(o, "p2", p2);
  ArmShape sh = arm_shape(m, q);
  cJSON_AddNumberToObject(o, "s", sh.s);
  cJSON_AddNumberToObject(o, "theta_deg", sh.theta * 180.0 / M_PI);
  double tip[2] = {sh.tip[0], sh.tip[1]};
  cJSON_AddItemToObject(o, "tip", cJSON_CreateDoubleArray(tip, 2));
  cJSON *mods = cJSON_AddArrayToObject(o, "modules");
  for (int i = 0; i < m->n; i++) {
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "s", q[i]);
    cJSON_AddNumberToObject(e, "theta", q[m->n + i]);
    cJSON_AddItemToArray(mods, e);
  }
  /* enough points that arcs look smooth on a canvas, about 100 per polyline at most */
  int ppm = 96 / m->n + 1;
  if (ppm > 16) ppm = 16;
  if (ppm < 2) ppm = 2;
  cJSON_AddItemToObject(o, "centerline", polyline(m, q, 0, ppm));
  cJSON *act = cJSON_AddArrayToObject(o, "actuators");
  cJSON_AddItemToArray(act, polyline(m, q, -m->lever, ppm));
  cJSON_AddItemToArray(act, polyline(m, q, m->lever, ppm));
  cJSON *lim = cJSON_AddObjectToObject(o, "limits");
  cJSON_AddNumberToObject(lim, "p_min", m->par.p_min);
  cJSON_AddNumberToObject(lim, "p_max", m->par.p_max);
  cJSON_AddNumberToObject(lim, "p_atm", m->par.p_atm);
  cJSON *model = cJSON_AddObjectToObject(o, "model");
  cJSON_AddStringToObject(model, "preset", m->par.preset);
  cJSON_AddNumberToObject(model, "modules", m->n);
  cJSON_AddBoolToObject(model, "gravity", m->par.gravity > 0);
  cJSON_AddNumberToObject(model, "rod_length", m->par.rod_length);
  cJSON_AddNumberToObject(model, "sleeve_diameter", m->par.sleeve_diameter);
  cJSON *h = cJSON_AddObjectToObject(o, "solver");
  cJSON_AddStringToObject(h, "status", info->status ? info->status : "ok");
  cJSON_AddNumberToObject(h, "realtime_factor", info->realtime_factor);
  cJSON_AddNumberToObject(h, "lag_s", info->lag_s);
  if (info->error && *info->error) cJSON_AddStringToObject(h, "last_error", info->error);
  else cJSON_AddNullToObject(h, "last_error");
  char *s = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_error(int status, const char *message, const char *field) {
  cJSON *o = cJSON_CreateObject();
  cJSON *e = cJSON_AddObjectToObject(o, "error");
  cJSON_AddNumberToObject(e, "status", status);
  cJSON_AddStringToObject(e, "message", message);
  if (field && *field) cJSON_AddStringToObject(e, "field", field);
  char *s = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_health(int sessions, int max_sessions, double uptime_s, const char *renderer) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "status", "ok");
  cJSON_AddNumberToObject(o, "sessions", sessions);
  cJSON_AddNumberToObject(o, "max_sessions", max_sessions);
  cJSON_AddNumberToObject(o, "uptime_s", uptime_s);
  cJSON_AddStringToObject(o, "renderer", renderer ? renderer : "");
  char *s = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return s;
}

/* the offending key, for the error's "field"; an empty key still needs a name */
#define FIELD(f) snprintf(field, (size_t)field_sz, "%s", *(f) ? (f) : "(empty key)")

/* an object, no duplicate keys; -1 with the reason (field "body") otherwise */
static cJSON *parse_body(const char *body, char *field, int field_sz, char *err, int err_sz) {
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithOpts(body, &end, 1);
  FIELD("body");
  if (!root) {
    int line, col;
    line_col(body, end ? end : body, &line, &col);
    ERR("malformed JSON at line %d, column %d", line, col);
    return NULL;
  }
  if (!cJSON_IsObject(root)) {
    ERR("the body must be a JSON object");
    cJSON_Delete(root);
    return NULL;
  }
  if (check_duplicates(root, "", err, err_sz)) {
    /* the message is "KEY: duplicate key"; the field is the KEY */
    snprintf(field, (size_t)field_sz, "%.*s", (int)strcspn(err, ":"), err);
    if (!field[0]) FIELD("");
    cJSON_Delete(root);
    return NULL;
  }
  field[0] = '\0';
  return root;
}

int arm_json_parse_pressures(const char *body, double *p1, double *p2, char *field,
                             int field_sz, char *err, int err_sz) {
  cJSON *root = parse_body(body, field, field_sz, err, err_sz);
  if (!root) return -1;
  int rc = -1, have[2] = {0, 0};
  for (const cJSON *it = root->child; it; it = it->next) {
    int k = !strcmp(it->string, "p1") ? 0 : !strcmp(it->string, "p2") ? 1 : -1;
    if (k < 0) { FIELD(it->string); ERR("%s: unknown key (expected p1, p2)", it->string); goto done; }
    if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble)) {
      FIELD(it->string);
      ERR("%s: expects a finite number of kPa", it->string);
      goto done;
    }
    *(k ? p2 : p1) = it->valuedouble;
    have[k] = 1;
  }
  if (!have[0] || !have[1]) {
    FIELD(have[0] ? "p2" : "p1");
    ERR("%s: required (kPa absolute)", field);
    goto done;
  }
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}

int arm_json_parse_session(const char *body, const ArmParams *defaults, ArmParams *out,
                           char *field, int field_sz, char *err, int err_sz) {
  *out = *defaults;
  if (!body || !*body) return 0;
  cJSON *root = parse_body(body, field, field_sz, err, err_sz);
  if (!root) return -1;
  int rc = -1;
  const cJSON *preset = cJSON_GetObjectItemCaseSensitive(root, "preset");
  if (preset) {
    FIELD("preset");
    if (!cJSON_IsString(preset)) { ERR("preset: expects a string (paper, consistent)"); goto done; }
    if (arm_params_preset(out, preset->valuestring, err, err_sz)) goto done;
  }
  for (const cJSON *it = root->child; it; it = it->next) {
    FIELD(it->string);
    if (!strcmp(it->string, "preset")) continue;
    if (!strcmp(it->string, "modules")) {
      if (!cJSON_IsNumber(it) || it->valuedouble != floor(it->valuedouble) ||
          it->valuedouble < 1 || it->valuedouble > ARM_MAX_MODULES) {
        ERR("modules: expects a whole number in 1..%d", ARM_MAX_MODULES);
        goto done;
      }
      out->modules = (int)it->valuedouble;
    } else if (!strcmp(it->string, "gravity")) {
      if (!cJSON_IsBool(it)) { ERR("gravity: expects true or false"); goto done; }
      out->gravity = cJSON_IsTrue(it) ? (defaults->gravity > 0 ? defaults->gravity : 9.81) : 0;
    } else if (!strcmp(it->string, "params")) {
      if (!cJSON_IsObject(it)) { ERR("params: expects an object (a parameter document)"); goto done; }
      char *doc = cJSON_PrintUnformatted(it);
      char inner[ARM_ERR_SZ];
      int bad = arm_params_apply_json(out, doc, 0, inner, sizeof inner);
      free(doc);
      if (bad) {
        /* the key the document's message names, e.g. "stiffness.k0: ..." */
        const char *colon = strchr(inner, ':');
        if (colon && !memchr(inner, ' ', (size_t)(colon - inner)))
          snprintf(field, (size_t)field_sz, "params.%.*s", (int)(colon - inner), inner);
        ERR("params: %s", inner);
        goto done;
      }
    } else {
      ERR("%s: unknown key (expected preset, modules, gravity, params)", it->string);
      goto done;
    }
  }
  field[0] = '\0';
  FIELD("params");
  if (arm_params_resolve(out, err, err_sz)) {
    const char *colon = strchr(err, ':');
    if (colon) snprintf(field, (size_t)field_sz, "%.*s", (int)(colon - err), err);
    goto done;
  }
  field[0] = '\0';
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}

const char *arm_cjson_version(void) { return cJSON_Version(); }
