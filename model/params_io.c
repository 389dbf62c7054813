/* Parameter documents over cJSON 1.7, walked by the key table (params.h). */
#include "params_io.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the shipped parameter sets, data/params/NAME.json, linked in by model/presets.S */
extern const char arm_preset_paper_json[];
extern const char arm_preset_consistent_json[];
extern const char arm_table1_json[];

const char *arm_cjson_version(void) { return cJSON_Version(); }

static void line_col(const char *text, const char *at, int *line, int *col) {
  *line = 1;
  *col = 1;
  for (const char *c = text; c < at && *c; c++) {
    if (*c == '\n') { (*line)++; *col = 1; }
    else (*col)++;
  }
}

/* a key as an error names it: an empty key still needs a name */
static const char *key_name(const char *key) { return *key ? key : "(empty key)"; }

/* one value onto row k of a table at base (the arm's keys, or a section's), through the
 * typed setters; `name` is the key as errors spell it */
static int apply_value(ArmParams *p, int section, const char *key, const cJSON *v, ArmError *err) {
  const ArmParamKey *k = section >= 0 ? arm_section_key(key) : arm_param_key(key);
  char name[ARM_FIELD_SZ];
  if (section >= 0) snprintf(name, sizeof name, "sections.%d.%s", section + 1, key_name(key));
  else snprintf(name, sizeof name, "%s", key_name(key));
  if (!k) return arm_fail(err, name, "%s: unknown parameter key (see 'armsim params --help')", name);
  switch (k->kind) {
  case ARM_KEY_INT:
  case ARM_KEY_NUM:
    if (!cJSON_IsNumber(v)) return arm_fail(err, name, "%s: expects a number", name);
    /* cJSON turns 1e999 into inf; the setter rejects it */
    return section >= 0 ? arm_params_set_section_number(p, section, key, v->valuedouble, err)
                        : arm_params_set_number(p, key, v->valuedouble, err);
  case ARM_KEY_ENUM:
  case ARM_KEY_NAME:
    if (!cJSON_IsString(v)) return arm_fail(err, name, "%s: expects a string", name);
    return section >= 0 ? arm_params_set_section(p, section, key, v->valuestring, err)
                        : arm_params_set_name(p, key, v->valuestring, err);
  case ARM_KEY_LIST:
  case ARM_KEY_VEC: {
    if (!cJSON_IsArray(v)) return arm_fail(err, name, "%s: expects a list of numbers", name);
    double vals[ARM_MAX_MODULES];
    int n = 0;
    const cJSON *x;
    cJSON_ArrayForEach(x, v) {
      if (n == ARM_MAX_MODULES) return arm_fail(err, name, "%s: more than %d values", name, ARM_MAX_MODULES);
      if (!cJSON_IsNumber(x)) return arm_fail(err, name, "%s[%d]: expects a number", name, n);
      vals[n++] = x->valuedouble;
    }
    return section >= 0 ? arm_params_set_section_list(p, section, key, vals, n, err)
                        : arm_params_set_list(p, key, vals, n, err);
  }
  }
  return arm_fail(err, name, "%s: unknown parameter key", name);
}

/* cJSON keeps duplicate keys; a document that says a thing twice is an error */
static int check_duplicates(const cJSON *obj, const char *prefix, ArmError *err) {
  for (const cJSON *a = obj->child; a; a = a->next)
    for (const cJSON *b = a->next; b; b = b->next)
      if (a->string && b->string && strcmp(a->string, b->string) == 0) {
        char key[ARM_FIELD_SZ];
        snprintf(key, sizeof key, "%s%s", prefix, key_name(a->string));
        return arm_fail(err, key, "%s: duplicate key", key);
      }
  return 0;
}

/* 1 if some key of the table lies under this prefix ("stiffness" of "stiffness.k0") */
static int is_group(const char *key) {
  const size_t n = strlen(key);
  for (int i = 0; i < arm_param_nkeys; i++)
    if (!strncmp(arm_param_keys[i].key, key, n) && arm_param_keys[i].key[n] == '.') return 1;
  return 0;
}

/* "sections": [{...}, ...], one object of section keys each; their count sets the arm's */
static int apply_sections(ArmParams *p, const cJSON *arr, ArmError *err) {
  if (p->arm == ARM_ARM_PLANAR)
    return arm_fail(err, "sections", "sections: the planar arm has none (set \"arm\": \"section\" or \"octarm\")");
  const int n = cJSON_GetArraySize(arr);
  if (!cJSON_IsArray(arr) || n < 1 || n > ARM_MAX_SECTIONS)
    return arm_fail(err, "sections", "sections: expects a list of 1..%d section objects", ARM_MAX_SECTIONS);
  if (p->arm == ARM_ARM_SECTION && n != 1)
    return arm_fail(err, "sections", "sections: the section arm has one (%d given; use octarm)", n);
  if (n != p->nsections) { /* more sections: each new one as the first was made */
    for (int j = p->nsections; j < n; j++) p->sections[j] = p->sections[0];
    p->nsections = n;
  }
  int j = 0;
  for (const cJSON *sec = arr->child; sec; sec = sec->next, j++) {
    char prefix[24];
    snprintf(prefix, sizeof prefix, "sections.%d.", j + 1);
    if (!cJSON_IsObject(sec)) return arm_fail(err, prefix, "sections.%d: expects an object of section keys", j + 1);
    if (check_duplicates(sec, prefix, err)) return -1;
    /* modules first: the lists are counted against it */
    const cJSON *mods = cJSON_GetObjectItemCaseSensitive(sec, "modules");
    if (mods && apply_value(p, j, "modules", mods, err)) return -1;
    for (const cJSON *it = sec->child; it; it = it->next)
      if (strcmp(it->string, "modules") && apply_value(p, j, it->string, it, err)) return -1;
  }
  return 0;
}

/* three finite numbers of a load's vector */
static int load_vector(const cJSON *v, const char *field, double *out, ArmError *err) {
  if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 3)
    return arm_fail(err, field, "%s: expects a list of 3 numbers (x, y, z)", field);
  int c = 0;
  for (const cJSON *e = v->child; e; e = e->next, c++) {
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
      return arm_fail(err, field, "%s[%d]: not a finite number", field, c);
    out[c] = e->valuedouble;
  }
  return 0;
}

/* "loads": [{"module": K | "tip", "force": [...], "torque": [...], "frame": "world" |
 * "local"}], the whole list (force and torque 0 and the frame world unless given); the
 * ranges are checked when the parameters are resolved (arm_loads_check) */
static int parse_loads(const cJSON *arr, ArmLoad *l, int *count, ArmError *err) {
  if (!cJSON_IsArray(arr))
    return arm_fail(err, "loads", "loads: expects a list of load objects ({\"module\": K or \"tip\", \"force\": "
                    "[fx, fy, fz], \"torque\": [tx, ty, tz], \"frame\": \"world\" or \"local\"})");
  const int n = cJSON_GetArraySize(arr);
  if (n > ARM_MAX_LOADS) return arm_fail(err, "loads", "loads: %d given, at most %d", n, ARM_MAX_LOADS);
  memset(l, 0, sizeof *l * ARM_MAX_LOADS);
  int i = 0;
  for (const cJSON *o = arr->child; o; o = o->next, i++) {
    char f[48], prefix[24];
    snprintf(prefix, sizeof prefix, "loads[%d].", i + 1);
    if (!cJSON_IsObject(o)) return arm_fail(err, "loads", "loads[%d]: expects an object", i + 1);
    if (check_duplicates(o, prefix, err)) return -1;
    if (!cJSON_GetObjectItemCaseSensitive(o, "module"))
      return arm_fail(err, "loads", "loads[%d].module: missing (a module 1..N over the arm, or \"tip\")", i + 1);
    for (const cJSON *it = o->child; it; it = it->next) {
      snprintf(f, sizeof f, "%s%s", prefix, key_name(it->string));
      if (!strcmp(it->string, "module")) {
        if (cJSON_IsString(it) && !strcmp(it->valuestring, "tip")) {
          l[i].module = 0;
        } else if (cJSON_IsNumber(it) && it->valuedouble == floor(it->valuedouble) && it->valuedouble >= 1 &&
                   it->valuedouble <= ARM_MAX_MODULES) {
          l[i].module = (int)it->valuedouble;
        } else {
          return arm_fail(err, "loads", "%s: expects a module 1..N over the arm, or \"tip\"", f);
        }
      } else if (!strcmp(it->string, "force") || !strcmp(it->string, "torque")) {
        if (load_vector(it, f, it->string[0] == 'f' ? l[i].force : l[i].torque, err)) return -1;
      } else if (!strcmp(it->string, "frame")) {
        if (!cJSON_IsString(it) || (strcmp(it->valuestring, "world") && strcmp(it->valuestring, "local")))
          return arm_fail(err, "loads", "%s: expects \"world\" (the base frame) or \"local\" (the tip's)", f);
        l[i].local = !strcmp(it->valuestring, "local");
      } else {
        return arm_fail(err, "loads", "%s: unknown key (module, force, torque, frame)", f);
      }
    }
  }
  *count = n;
  return 0;
}

/* "obstacles": [{"type": "plane", "point", "normal"} | {"type": "sphere", "center",
 * "radius"} | {"type": "capsule", "a", "b", "radius"}], the whole list; m, base frame; a
 * plane's normal is normalised (0 refused), radii must be positive */
static int parse_obstacles(const cJSON *arr, ArmObstacle *out, int *count, ArmError *err) {
  static const char *const usage = "obstacles: expects a list of {\"type\": \"plane\", \"point\", \"normal\"}, "
                                   "{\"type\": \"sphere\", \"center\", \"radius\"} or {\"type\": \"capsule\", \"a\", \"b\", \"radius\"}";
  if (!cJSON_IsArray(arr)) return arm_fail(err, "obstacles", "%s", usage);
  const int n = cJSON_GetArraySize(arr);
  if (n > ARM_MAX_OBSTACLES) return arm_fail(err, "obstacles", "obstacles: %d given, at most %d", n, ARM_MAX_OBSTACLES);
  ArmObstacle o[ARM_MAX_OBSTACLES];
  memset(o, 0, sizeof o);
  int i = 0;
  for (const cJSON *it = arr->child; it; it = it->next, i++) {
    char f[64], prefix[32];
    snprintf(prefix, sizeof prefix, "obstacles[%d].", i + 1);
    if (!cJSON_IsObject(it)) return arm_fail(err, "obstacles", "obstacles[%d]: expects an object; %s", i + 1, usage);
    if (check_duplicates(it, prefix, err)) return -1;
    const cJSON *type = cJSON_GetObjectItemCaseSensitive(it, "type");
    static const char *const types[3] = {"plane", "sphere", "capsule"};
    static const char *const keys[3][3] = {{"point", "normal", NULL}, {"center", "radius", NULL}, {"a", "b", "radius"}};
    int t = -1;
    for (int k = 0; k < 3 && cJSON_IsString(type); k++)
      if (!strcmp(type->valuestring, types[k])) t = k;
    if (t < 0) return arm_fail(err, "obstacles", "obstacles[%d].type: expects \"plane\", \"sphere\" or \"capsule\"", i + 1);
    o[i].type = (ArmObstacleType)t;
    int have = 0;
    for (const cJSON *e = it->child; e; e = e->next) {
      if (!strcmp(e->string, "type")) continue;
      snprintf(f, sizeof f, "%s%s", prefix, key_name(e->string));
      int k = 0;
      while (k < 3 && !(keys[t][k] && !strcmp(keys[t][k], e->string))) k++;
      if (k == 3)
        return arm_fail(err, "obstacles", "%s: not a key of a %s (%s, %s%s%s)", f, types[t], keys[t][0], keys[t][1],
                        keys[t][2] ? ", " : "", keys[t][2] ? keys[t][2] : "");
      have |= 1 << k;
      if (!strcmp(e->string, "radius")) {
        if (!cJSON_IsNumber(e) || !(e->valuedouble > 0) || !(e->valuedouble <= 100))
          return arm_fail(err, "obstacles", "%s: expects a radius in (0, 100] m", f);
        o[i].radius = e->valuedouble;
      } else if (load_vector(e, f, k == 0 ? o[i].a : o[i].b, err)) {
        return -1;
      }
    }
    for (int k = 0; k < 3; k++)
      if (keys[t][k] && !(have & (1 << k)))
        return arm_fail(err, "obstacles", "obstacles[%d].%s: missing (a %s has %s, %s%s%s)", i + 1, keys[t][k], types[t],
                        keys[t][0], keys[t][1], keys[t][2] ? ", " : "", keys[t][2] ? keys[t][2] : "");
    for (int c = 0; c < 3; c++)
      if (!(fabs(o[i].a[c]) <= 1e3) || !(fabs(o[i].b[c]) <= 1e3))
        return arm_fail(err, "obstacles", "obstacles[%d]: a coordinate is outside [-1000, 1000] m", i + 1);
    if (t == ARM_OBST_CAPSULE && o[i].a[0] == o[i].b[0] && o[i].a[1] == o[i].b[1] && o[i].a[2] == o[i].b[2])
      return arm_fail(err, "obstacles", "obstacles[%d]: a capsule's a and b coincide (a ball is a sphere)", i + 1);
    if (t == ARM_OBST_PLANE) { /* the normal, normalised */
      const double len = sqrt(o[i].b[0] * o[i].b[0] + o[i].b[1] * o[i].b[1] + o[i].b[2] * o[i].b[2]);
      if (!(len > 1e-9)) return arm_fail(err, "obstacles", "obstacles[%d].normal: is zero (a direction out of the plane)", i + 1);
      for (int c = 0; c < 3; c++) o[i].b[c] /= len;
    }
  }
  memcpy(out, o, sizeof o);
  *count = n;
  return 0;
}

void *arm_obstacles_json(const ArmObstacle *obst, int n) {
  cJSON *arr = cJSON_CreateArray();
  for (int i = 0; arr && i < n; i++) {
    const ArmObstacle *o = &obst[i];
    cJSON *e = cJSON_CreateObject();
    static const char *const types[3] = {"plane", "sphere", "capsule"};
    cJSON_AddStringToObject(e, "type", types[o->type]);
    if (o->type == ARM_OBST_PLANE) {
      cJSON_AddItemToObject(e, "point", cJSON_CreateDoubleArray(o->a, 3));
      cJSON_AddItemToObject(e, "normal", cJSON_CreateDoubleArray(o->b, 3));
    } else if (o->type == ARM_OBST_SPHERE) {
      cJSON_AddItemToObject(e, "center", cJSON_CreateDoubleArray(o->a, 3));
      cJSON_AddNumberToObject(e, "radius", o->radius);
    } else {
      cJSON_AddItemToObject(e, "a", cJSON_CreateDoubleArray(o->a, 3));
      cJSON_AddItemToObject(e, "b", cJSON_CreateDoubleArray(o->b, 3));
      cJSON_AddNumberToObject(e, "radius", o->radius);
    }
    cJSON_AddItemToArray(arr, e);
  }
  return arr;
}

/* "objects": [{"type": "sphere" | "capsule", "mass", "radius", "length", "position",
 * "orientation"}], the whole list; kg, m, base frame; the orientation a quaternion
 * (qw, qx, qy, qz), normalised (0 refused); a sphere's length absent or 0 */
static int apply_objects(ArmParams *p, const cJSON *arr, ArmError *err) {
  static const char *const usage = "objects: expects a list of {\"type\": \"sphere\" or \"capsule\", \"mass\", "
                                   "\"radius\", \"length\", \"position\": [x, y, z], \"orientation\": [qw, qx, qy, qz]}";
  if (!cJSON_IsArray(arr)) return arm_fail(err, "objects", "%s", usage);
  const int n = cJSON_GetArraySize(arr);
  if (n > ARM_MAX_OBJECTS) return arm_fail(err, "objects", "objects: %d given, at most %d", n, ARM_MAX_OBJECTS);
  ArmObject o[ARM_MAX_OBJECTS];
  memset(o, 0, sizeof o);
  int i = 0;
  for (const cJSON *it = arr->child; it; it = it->next, i++) {
    char f[64], prefix[32];
    snprintf(prefix, sizeof prefix, "objects[%d].", i + 1);
    if (!cJSON_IsObject(it)) return arm_fail(err, "objects", "objects[%d]: expects an object; %s", i + 1, usage);
    if (check_duplicates(it, prefix, err)) return -1;
    o[i].orientation[0] = 1; /* upright unless given */
    int have_mass = 0, have_radius = 0, have_position = 0, have_type = 0;
    for (const cJSON *e = it->child; e; e = e->next) {
      snprintf(f, sizeof f, "%s%s", prefix, key_name(e->string));
      if (!strcmp(e->string, "type")) {
        if (!cJSON_IsString(e) || (strcmp(e->valuestring, "sphere") && strcmp(e->valuestring, "capsule")))
          return arm_fail(err, "objects", "%s: expects \"sphere\" or \"capsule\"", f);
        o[i].type = strcmp(e->valuestring, "sphere") ? ARM_OBJ_CAPSULE : ARM_OBJ_SPHERE;
        have_type = 1;
      } else if (!strcmp(e->string, "mass")) {
        if (!cJSON_IsNumber(e) || !(e->valuedouble > 0) || !(e->valuedouble <= 1e3))
          return arm_fail(err, "objects", "%s: expects a mass in (0, 1000] kg", f);
        o[i].mass = e->valuedouble;
        have_mass = 1;
      } else if (!strcmp(e->string, "radius")) {
        if (!cJSON_IsNumber(e) || !(e->valuedouble > 0) || !(e->valuedouble <= 10))
          return arm_fail(err, "objects", "%s: expects a radius in (0, 10] m", f);
        o[i].radius = e->valuedouble;
        have_radius = 1;
      } else if (!strcmp(e->string, "length")) {
        if (!cJSON_IsNumber(e) || !(e->valuedouble >= 0) || !(e->valuedouble <= 10))
          return arm_fail(err, "objects", "%s: expects a length in [0, 10] m (a capsule's > 0)", f);
        o[i].length = e->valuedouble;
      } else if (!strcmp(e->string, "position")) {
        if (load_vector(e, f, o[i].position, err)) return -1;
        for (int c = 0; c < 3; c++)
          if (!(fabs(o[i].position[c]) <= 1e3))
            return arm_fail(err, "objects", "%s: a coordinate is outside [-1000, 1000] m", f);
        have_position = 1;
      } else if (!strcmp(e->string, "orientation")) {
        double len = 0;
        int c = 0;
        if (!cJSON_IsArray(e) || cJSON_GetArraySize(e) != 4)
          return arm_fail(err, "objects", "%s: expects a quaternion [qw, qx, qy, qz]", f);
        for (const cJSON *x = e->child; x; x = x->next, c++) {
          if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble))
            return arm_fail(err, "objects", "%s[%d]: not a finite number", f, c);
          o[i].orientation[c] = x->valuedouble;
          len += x->valuedouble * x->valuedouble;
        }
        len = sqrt(len);
        if (!(len > 1e-9) || !(len < 1e150))
          return arm_fail(err, "objects", "%s: is zero (a rotation, normalised when read)", f);
        for (c = 0; c < 4; c++) o[i].orientation[c] /= len;
      } else {
        return arm_fail(err, "objects", "%s: not a key of an object (type, mass, radius, length, position, orientation)", f);
      }
    }
    const char *missing = !have_type ? "type" : !have_mass ? "mass" : !have_radius ? "radius" : !have_position ? "position" : NULL;
    if (missing) return arm_fail(err, "objects", "objects[%d].%s: missing (an object has type, mass, radius, position)", i + 1, missing);
    if (o[i].type == ARM_OBJ_CAPSULE && !(o[i].length > 0))
      return arm_fail(err, "objects", "objects[%d].length: a capsule's must be in (0, 10] m", i + 1);
    if (o[i].type == ARM_OBJ_SPHERE && o[i].length != 0)
      return arm_fail(err, "objects", "objects[%d].length: a sphere has none (0)", i + 1);
  }
  memcpy(p->objects, o, sizeof o);
  p->nobjects = n;
  return 0;
}

void *arm_objects_json(const ArmObject *obj, int n) {
  cJSON *arr = cJSON_CreateArray();
  for (int i = 0; arr && i < n; i++) {
    const ArmObject *o = &obj[i];
    cJSON *e = cJSON_CreateObject();
    cJSON_AddStringToObject(e, "type", o->type == ARM_OBJ_SPHERE ? "sphere" : "capsule");
    cJSON_AddNumberToObject(e, "mass", o->mass);
    cJSON_AddNumberToObject(e, "radius", o->radius);
    cJSON_AddNumberToObject(e, "length", o->length);
    cJSON_AddItemToObject(e, "position", cJSON_CreateDoubleArray(o->position, 3));
    cJSON_AddItemToObject(e, "orientation", cJSON_CreateDoubleArray(o->orientation, 4));
    cJSON_AddItemToArray(arr, e);
  }
  return arr;
}

char *arm_world_state_json(const ArmLoad *loads, int nloads, const ArmObstacle *obstacles, int nobstacles,
                           const ArmObject *objects, int nobjects) {
  cJSON *o = cJSON_CreateObject();
  if (!o) return NULL;
  cJSON_AddItemToObject(o, "loads", arm_loads_json(loads, nloads));
  cJSON_AddItemToObject(o, "obstacles", arm_obstacles_json(obstacles, nobstacles));
  cJSON_AddItemToObject(o, "objects", arm_objects_json(objects, nobjects));
  char *text = cJSON_PrintUnformatted(o);
  cJSON_Delete(o);
  return text;
}

static int apply_loads(ArmParams *p, const cJSON *arr, ArmError *err) {
  ArmLoad l[ARM_MAX_LOADS];
  int n = 0;
  if (parse_loads(arr, l, &n, err)) return -1;
  memcpy(p->loads, l, sizeof l);
  p->nloads = n;
  return 0;
}

/* text parsed whole; NULL with "FIELD: malformed JSON at line L, column C" */
static cJSON *parse_text(const char *text, const char *field, ArmError *err) {
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithOpts(text, &end, 1);
  if (!root) {
    int line, col;
    line_col(text, end ? end : text, &line, &col);
    arm_fail(err, field, "%s: malformed JSON at line %d, column %d", field, line, col);
  }
  return root;
}

int arm_loads_parse_json(const char *text, ArmLoad *loads, int *n, ArmError *err) {
  cJSON *root = parse_text(text, "body", err);
  int rc = -1;
  if (!root) return -1;
  const cJSON *arr = cJSON_GetObjectItemCaseSensitive(root, "loads");
  if (!cJSON_IsObject(root) || !arr || cJSON_GetArraySize(root) != 1)
    arm_fail(err, "body", "body: expects {\"loads\": [{\"module\": K or \"tip\", \"force\": [fx, fy, fz], "
             "\"torque\": [tx, ty, tz], \"frame\": \"world\" or \"local\"}, ...]}");
  else
    rc = parse_loads(arr, loads, n, err);
  cJSON_Delete(root);
  return rc;
}

void *arm_loads_json(const ArmLoad *loads, int n) {
  cJSON *arr = cJSON_CreateArray();
  for (int i = 0; arr && i < n; i++) {
    const ArmLoad *l = &loads[i];
    cJSON *o = cJSON_CreateObject();
    if (l->module) cJSON_AddNumberToObject(o, "module", l->module);
    else cJSON_AddStringToObject(o, "module", "tip");
    cJSON_AddItemToObject(o, "force", cJSON_CreateDoubleArray(l->force, 3));
    cJSON_AddItemToObject(o, "torque", cJSON_CreateDoubleArray(l->torque, 3));
    cJSON_AddStringToObject(o, "frame", l->local ? "local" : "world");
    cJSON_AddItemToArray(arr, o);
  }
  return arr;
}

/* the members of obj, nested objects walked with their dotted prefix ("stiffness.") */
static int apply_object(ArmParams *p, const cJSON *obj, const char *prefix, ArmError *err) {
  if (check_duplicates(obj, prefix, err)) return -1;
  for (const cJSON *it = obj->child; it; it = it->next) {
    char key[ARM_FIELD_SZ];
    snprintf(key, sizeof key, "%s%s", prefix, it->string);
    if (!*prefix && (!strcmp(key, "preset") || !strcmp(key, "arm"))) continue; /* applied first */
    if (!*prefix && !strcmp(key, "sections")) {
      if (apply_sections(p, it, err)) return -1;
    } else if (!*prefix && !strcmp(key, "loads")) {
      if (apply_loads(p, it, err)) return -1;
    } else if (!*prefix && !strcmp(key, "obstacles")) {
      if (parse_obstacles(it, p->obstacles, &p->nobstacles, err)) return -1;
    } else if (!*prefix && !strcmp(key, "objects")) {
      if (apply_objects(p, it, err)) return -1;
    } else if (!strchr(it->string, '.') && is_group(key)) {
      if (!cJSON_IsObject(it)) return arm_fail(err, key, "%s: expects an object of its keys", key);
      char nested[ARM_FIELD_SZ + 1]; /* key and its dot */
      snprintf(nested, sizeof nested, "%s.", key);
      if (apply_object(p, it, nested, err)) return -1;
    } else if (strchr(it->string, '.') || apply_value(p, -1, key, it, err)) {
      if (strchr(it->string, '.'))
        arm_fail(err, key, "%s: unknown parameter key (nest it: {\"a\": {\"b\": ...}})", key);
      return -1;
    }
  }
  return 0;
}

/* a parsed document onto p (arm_params_apply_json's rules) */
static int apply_root(ArmParams *p, const cJSON *root, int rebase, ArmError *err) {
  int rc = -1;
  if (!cJSON_IsObject(root)) {
    arm_fail(err, "params", "params: the document must be a JSON object");
    goto done;
  }
  if (check_duplicates(root, "", err)) goto done;
  const cJSON *preset = cJSON_GetObjectItemCaseSensitive(root, "preset");
  if (preset) {
    if (!cJSON_IsString(preset)) { arm_fail(err, "preset", "preset: expects a string"); goto done; }
    if (rebase && strcmp(preset->valuestring, "custom") != 0) {
      if (arm_params_preset(p, preset->valuestring, err)) goto done;
    } else if (arm_params_set_name(p, "preset", preset->valuestring, err)) {
      goto done;
    }
  }
  const cJSON *arm = cJSON_GetObjectItemCaseSensitive(root, "arm");
  if (arm) {
    if (!cJSON_IsString(arm)) { arm_fail(err, "arm", "arm: expects a string (planar, section, octarm)"); goto done; }
    /* the sections' count, if given, follows from "sections" (apply_sections) */
    if (arm_params_set_name(p, "arm", arm->valuestring, err)) goto done;
  }
  rc = apply_object(p, root, "", err);
done:
  return rc;
}

int arm_params_apply_json(ArmParams *p, const char *text, int rebase, ArmError *err) {
  cJSON *root = parse_text(text, "params", err);
  if (!root) return -1;
  const int rc = apply_root(p, root, rebase, err);
  cJSON_Delete(root);
  return rc;
}

/* A world: a parameter document with its name, description and pressures beside */
static int world_take(cJSON *root, ArmWorld *w, ArmError *err) {
  cJSON *e;
  if ((e = cJSON_DetachItemFromObjectCaseSensitive(root, "name"))) {
    const int ok = cJSON_IsString(e) && strlen(e->valuestring) < sizeof w->name;
    if (ok) snprintf(w->name, sizeof w->name, "%s", e->valuestring);
    cJSON_Delete(e);
    if (!ok) return arm_fail(err, "name", "name: expects a string of at most %d characters", (int)sizeof w->name - 1);
  }
  if ((e = cJSON_DetachItemFromObjectCaseSensitive(root, "description"))) {
    const int ok = cJSON_IsString(e);
    if (ok) snprintf(w->description, sizeof w->description, "%s", e->valuestring);
    cJSON_Delete(e);
    if (!ok) return arm_fail(err, "description", "description: expects a string");
  }
  cJSON *pr = cJSON_DetachItemFromObjectCaseSensitive(root, "pressures");
  cJSON *p1 = cJSON_DetachItemFromObjectCaseSensitive(root, "p1");
  cJSON *p2 = cJSON_DetachItemFromObjectCaseSensitive(root, "p2");
  int rc = 0;
  if (pr && (p1 || p2)) {
    rc = arm_fail(err, "pressures", "pressures: give either pressures or p1 and p2, not both");
  } else if (pr) {
    const int n = cJSON_GetArraySize(pr);
    if (!cJSON_IsArray(pr) || n < 1 || n > ARM_MAX_PRESSURES) {
      rc = arm_fail(err, "pressures", "pressures: expects a list of 1..%d numbers (kPa absolute)", ARM_MAX_PRESSURES);
    } else {
      int i = 0;
      for (const cJSON *x = pr->child; x && !rc; x = x->next, i++) {
        if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble))
          rc = arm_fail(err, "pressures", "pressures[%d]: not a finite number (kPa absolute)", i + 1);
        else
          w->pressures[i] = x->valuedouble;
      }
      w->npressures = n;
    }
  } else if (p1 || p2) {
    if (!p1 || !p2 || !cJSON_IsNumber(p1) || !cJSON_IsNumber(p2) || !isfinite(p1->valuedouble) ||
        !isfinite(p2->valuedouble))
      rc = arm_fail(err, p1 ? "p2" : "p1", "%s: expects a number (kPa absolute) beside %s", p1 ? "p2" : "p1", p1 ? "p1" : "p2");
    else {
      w->pressures[0] = p1->valuedouble;
      w->pressures[1] = p2->valuedouble;
      w->npressures = 2;
    }
  }
  cJSON_Delete(pr);
  cJSON_Delete(p1);
  cJSON_Delete(p2);
  return rc;
}

int arm_world_apply_json(ArmParams *p, const char *text, ArmWorld *w, ArmError *err) {
  memset(w, 0, sizeof *w);
  cJSON *root = parse_text(text, "world", err);
  if (!root) return -1;
  int rc = -1;
  if (!cJSON_IsObject(root))
    arm_fail(err, "world", "world: the document must be a JSON object");
  else if (!check_duplicates(root, "", err) && !world_take(root, w, err))
    rc = apply_root(p, root, 1, err);
  cJSON_Delete(root);
  return rc;
}

int arm_world_load_file(ArmParams *p, const char *path, ArmWorld *w, ArmError *err) {
  char *buf = arm_read_text_file("world", path, 1 << 20, err);
  if (!buf) return -1;
  int rc = arm_world_apply_json(p, buf, w, err);
  if (rc) arm_error_prefix(err, "%s: ", path);
  free(buf);
  return rc;
}

int arm_obstacles_parse_json(const char *text, ArmObstacle *obstacles, int *n, ArmError *err) {
  cJSON *root = parse_text(text, "body", err);
  if (!root) return -1;
  int rc = -1;
  const cJSON *arr = cJSON_GetObjectItemCaseSensitive(root, "obstacles");
  if (!cJSON_IsObject(root) || !arr || cJSON_GetArraySize(root) != 1) {
    arm_fail(err, "body", "body: expects {\"obstacles\": [{\"type\": \"plane\", \"point\", \"normal\"} | "
             "{\"type\": \"sphere\", \"center\", \"radius\"} | {\"type\": \"capsule\", \"a\", \"b\", \"radius\"}, ...]}");
  } else {
    rc = parse_obstacles(arr, obstacles, n, err);
  }
  cJSON_Delete(root);
  return rc;
}

int arm_params_load_file(ArmParams *p, const char *path, ArmError *err) {
  char *buf = arm_read_text_file("params", path, 1 << 20, err);
  if (!buf) return -1;
  int rc = arm_params_apply_json(p, buf, 1, err);
  if (rc) arm_error_prefix(err, "%s: ", path);
  free(buf);
  return rc;
}

/* Table I and the paper's text (data/params/table1.json): muscle length excluding the
 * terminals, the sleeve's diameter D, l = 2 D, atmospheric to 448 kPa, critical damping.
 * Table I gives no stiffness or force gain: its k0, k1 and gain are only where
 * `armsim calibrate` starts; the presets carry the fitted ones. */
int arm_params_preset(ArmParams *p, const char *name, ArmError *err) {
  memset(p, 0, sizeof *p);
  p->nsections = 1; /* the planar arm: one section of two actuators */
  p->sections[0].actuators = 2;
  /* the contact law's defaults (no obstacle is placed by default): penetration under
   * 1 mm for the arm's own weight spread over its points, a few mm for a push at p_max */
  p->contact_stiffness = 2e4;
  p->contact_damping = 30;
  p->friction = 0.5;
  p->friction_velocity = 0.005;
  /* the valve supply's (model/supply.h says what they represent) */
  p->supply = ARM_SUPPLY_IDEAL;
  p->valve_conductance = 5e-9;
  p->valve_critical_ratio = 0.4;
  p->supply_pressure = 700;
  p->polytropic_index = 1.2;
  p->regulator_gain = 0.05;
  if (arm_params_apply_json(p, arm_table1_json, 0, err)) return -1;
  const char *doc;
  if (strcmp(name, "paper") == 0) {
    p->kinematics = ARM_KIN_PAPER;
    p->actuation = ARM_ACT_PAPER;
    p->rotation = ARM_ROT_PAPER;
    doc = arm_preset_paper_json;
  } else if (strcmp(name, "consistent") == 0) {
    doc = arm_preset_consistent_json;
  } else {
    return arm_fail(err, "preset", "preset: '%s' is not one of paper, consistent", name);
  }
  snprintf(p->preset, sizeof p->preset, "%s", name);
  /* the shipped document names its preset; apply only its other keys */
  return arm_params_apply_json(p, doc, 0, err);
}

/* the object that holds a dotted key's last part, made on the way ("stiffness") */
static cJSON *parent_of(cJSON *root, const char *key, const char **leaf) {
  cJSON *o = root;
  const char *c = key, *dot;
  while ((dot = strchr(c, '.'))) {
    char part[ARM_FIELD_SZ];
    snprintf(part, sizeof part, "%.*s", (int)(dot - c), c);
    cJSON *next = cJSON_GetObjectItemCaseSensitive(o, part);
    o = next ? next : cJSON_AddObjectToObject(o, part);
    c = dot + 1;
  }
  *leaf = c;
  return o;
}

char *arm_params_to_json(const ArmParams *p) { return arm_params_to_json_ex(p, 1); }

/* one row's value into o under `leaf` (lists: `count` values, when given or derived_lists) */
static void add_value(cJSON *o, const char *leaf, const ArmParamKey *k, const void *base, int count,
                      int derived_lists) {
  const char *at = (const char *)base + k->offset;
  switch (k->kind) {
  case ARM_KEY_INT: cJSON_AddNumberToObject(o, leaf, *(const int *)at); break;
  case ARM_KEY_NUM: cJSON_AddNumberToObject(o, leaf, k->scale ? k->scale * *(const double *)at : *(const double *)at); break;
  case ARM_KEY_NAME: cJSON_AddStringToObject(o, leaf, at); break;
  case ARM_KEY_ENUM: {
    /* the index's name among "a|b|c" */
    const char *c = k->names;
    for (int n = *(const int *)at; n > 0 && strchr(c, '|'); n--) c = strchr(c, '|') + 1;
    char name[32];
    snprintf(name, sizeof name, "%.*s", (int)(strchr(c, '|') ? (size_t)(strchr(c, '|') - c) : strlen(c)), c);
    cJSON_AddStringToObject(o, leaf, name);
    break;
  }
  case ARM_KEY_LIST:
  case ARM_KEY_VEC:
    if (derived_lists || *(const int *)((const char *)base + k->given_offset))
      cJSON_AddItemToObject(o, leaf, cJSON_CreateDoubleArray((const double *)at, count));
    break;
  }
}

char *arm_params_to_json_ex(const ArmParams *p, int derived_lists) {
  cJSON *root = cJSON_CreateObject();
  const int spatial = p->arm != ARM_ARM_PLANAR;
  for (int i = 0; i < arm_param_nkeys; i++) {
    const ArmParamKey *k = &arm_param_keys[i];
    if (k->scope != ARM_SCOPE_ALL && (k->scope == ARM_SCOPE_SPATIAL) != spatial) continue;
    const char *leaf;
    cJSON *o = parent_of(root, k->key, &leaf);
    add_value(o, leaf, k, p, k->kind == ARM_KEY_VEC ? k->count : p->sections[0].modules,
              derived_lists || k->kind == ARM_KEY_VEC);
    if (spatial && !strcmp(k->key, "arm")) {
      cJSON *secs = cJSON_AddArrayToObject(root, "sections");
      for (int j = 0; j < p->nsections; j++) {
        const ArmSectionParams *sec = &p->sections[j];
        cJSON *so = cJSON_CreateObject();
        for (int r = 0; r < arm_section_nkeys; r++) {
          const ArmParamKey *sk = &arm_section_keys[r];
          add_value(so, sk->key, sk, sec, sk->count < 0 ? sec->actuators : sec->modules,
                    derived_lists || sk->count < 0);
        }
        cJSON_AddItemToArray(secs, so);
      }
    }
  }
  cJSON_AddItemToObject(root, "loads", arm_loads_json(p->loads, p->nloads));
  cJSON_AddItemToObject(root, "obstacles", arm_obstacles_json(p->obstacles, p->nobstacles));
  cJSON_AddItemToObject(root, "objects", arm_objects_json(p->objects, p->nobjects));
  char *s = cJSON_Print(root);
  cJSON_Delete(root);
  return s;
}
