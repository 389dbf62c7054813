/* JSON layer over cJSON 1.7: parameter documents and result documents. */
#include "json.h"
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
  FILE *f = fopen(path, "rb");
  if (!f) return ERR("params: cannot open '%s'", path);
  char *buf = NULL;
  long n = -1;
  if (fseek(f, 0, SEEK_END) == 0) n = ftell(f);
  if (n < 0 || n > (1 << 20) || fseek(f, 0, SEEK_SET) != 0) {
    fclose(f);
    return ERR("params: '%s' is not a readable file under 1 MiB", path);
  }
  buf = malloc((size_t)n + 1);
  size_t got = buf ? fread(buf, 1, (size_t)n, f) : 0;
  fclose(f);
  if (!buf || got != (size_t)n) { free(buf); return ERR("params: cannot read '%s'", path); }
  buf[n] = '\0';
  if (strlen(buf) != (size_t)n) { free(buf); return ERR("params: '%s' contains a NUL byte", path); }
  char inner[ARM_ERR_SZ];
  int rc = arm_params_apply_json(p, buf, 1, inner, sizeof inner);
  if (rc) snprintf(err, (size_t)err_sz, "%s: %s", path, inner);
  free(buf);
  return rc;
}

static cJSON *number_array(const double *v, int n) {
  return cJSON_CreateDoubleArray(v, n);
}

char *arm_params_to_json(const ArmParams *p) {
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
  cJSON_AddItemToObject(o, "masses", number_array(p->masses, p->modules));
  cJSON_AddItemToObject(o, "inertias", number_array(p->inertias, p->modules));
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
