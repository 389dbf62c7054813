/* Parameters: Table I defaults, presets, the document's keys, validation. */
#include "params.h"
#include "json.h"

#include <errno.h>
#include <stdarg.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the shipped parameter sets, data/params/NAME.json, linked in by model/presets.S */
extern const char arm_preset_paper_json[];
extern const char arm_preset_consistent_json[];
extern const char arm_table1_json[];

#define ERR(...) arm_errorf(err, err_sz, __VA_ARGS__)

int arm_errorf(char *err, int err_sz, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  if (err && err_sz > 0) vsnprintf(err, (size_t)err_sz, fmt, ap);
  va_end(ap);
  return -1;
}

const char *arm_kinematics_name(ArmKinematics k) { return k == ARM_KIN_PAPER ? "paper" : "arc"; }
const char *arm_actuation_name(ArmActuation a) { return a == ARM_ACT_PAPER ? "paper" : "work"; }
const char *arm_rotation_name(ArmRotation r) { return r == ARM_ROT_PAPER ? "paper" : "abs"; }

char *arm_read_text_file(const char *what, const char *path, long max_bytes, char *err,
                         int err_sz) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    ERR("%s: cannot open '%s'", what, path);
    return NULL;
  }
  long n = -1;
  if (fseek(f, 0, SEEK_END) == 0) n = ftell(f);
  if (n < 0 || n > max_bytes || fseek(f, 0, SEEK_SET) != 0) {
    fclose(f);
    ERR("%s: '%s' is not a readable file of at most %ld bytes", what, path, max_bytes);
    return NULL;
  }
  char *buf = malloc((size_t)n + 1);
  size_t got = buf ? fread(buf, 1, (size_t)n, f) : 0;
  fclose(f);
  if (!buf || got != (size_t)n) {
    free(buf);
    ERR("%s: cannot read '%s'", what, path);
    return NULL;
  }
  buf[n] = '\0';
  if (strlen(buf) != (size_t)n) {
    free(buf);
    ERR("%s: '%s' contains a NUL byte", what, path);
    return NULL;
  }
  return buf;
}

int arm_parse_double(const char *text, double *out) {
  if (!text || !*text) return -1;
  char *end;
  errno = 0;
  double v = strtod(text, &end);
  if (*end != '\0' || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

int arm_parse_int(const char *text, int *out) {
  if (!text || !*text) return -1;
  char *end;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (*end != '\0' || errno || v < INT_MIN || v > INT_MAX) return -1;
  *out = (int)v;
  return 0;
}

int arm_parse_list(const char *text, double *out, int max) {
  int n = 0;
  const char *c = text;
  for (;;) {
    char tok[64];
    const char *comma = strchr(c, ',');
    size_t len = comma ? (size_t)(comma - c) : strlen(c);
    if (n == max || len >= sizeof tok) return -(n + 1);
    memcpy(tok, c, len);
    tok[len] = '\0';
    if (arm_parse_double(tok, &out[n]) != 0) return -(n + 1);
    n++;
    if (!comma) return n;
    c = comma + 1;
  }
}

void arm_params_default_masses(int n, double *masses_kg) {
  /* 2 x 0.18 kg of actuator; the brass terminals put 0.06 kg more on each end module */
  const double total = 0.36, extra = 0.06;
  if (n == 1) { masses_kg[0] = total; return; }
  for (int i = 0; i < n; i++) masses_kg[i] = (total - 2 * extra) / n;
  masses_kg[0] += extra;
  masses_kg[n - 1] += extra;
}

/* Table I and the paper's text (data/params/table1.json): muscle length excluding the
 * terminals, the sleeve's diameter D, l = 2 D, atmospheric to 448 kPa, critical damping.
 * Table I gives no stiffness or force gain: its k0, k1 and gain are only where
 * `armsim calibrate` starts; the presets carry the fitted ones. */
static int table_one(ArmParams *p, char *err, int err_sz) {
  memset(p, 0, sizeof *p);
  return arm_params_apply_json(p, arm_table1_json, 0, err, err_sz);
}

int arm_params_preset(ArmParams *p, const char *name, char *err, int err_sz) {
  const char *doc;
  if (table_one(p, err, err_sz)) return -1;
  if (strcmp(name, "paper") == 0) {
    p->kinematics = ARM_KIN_PAPER;
    p->actuation = ARM_ACT_PAPER;
    p->rotation = ARM_ROT_PAPER;
    doc = arm_preset_paper_json;
  } else if (strcmp(name, "consistent") == 0) {
    doc = arm_preset_consistent_json;
  } else {
    return ERR("preset: '%s' is not one of paper, consistent", name);
  }
  snprintf(p->preset, sizeof p->preset, "%s", name);
  /* the shipped document names its preset; apply only its other keys */
  return arm_params_apply_json(p, doc, 0, err, err_sz);
}

/* --- the document's keys --- */

typedef struct {
  const char *key;
  ArmKeyKind kind;
  const char *unit;
} KeyInfo;

static const KeyInfo keys[] = {
    {"preset", ARM_KEY_STR, ""},
    {"modules", ARM_KEY_INT, ""},
    {"kinematics", ARM_KEY_ENUM, ""},
    {"actuation", ARM_KEY_ENUM, ""},
    {"rotation", ARM_KEY_ENUM, ""},
    {"gravity", ARM_KEY_NUM, "m/s^2"},
    {"rest_length", ARM_KEY_NUM, "m"},
    {"rod_length", ARM_KEY_NUM, "m"},
    {"sleeve_diameter", ARM_KEY_NUM, "m"},
    {"force_gain", ARM_KEY_NUM, ""},
    {"stiffness.k0", ARM_KEY_NUM, "N/m"},
    {"stiffness.k1", ARM_KEY_NUM, "N/m per kPa"},
    {"masses", ARM_KEY_LIST, "kg"},
    {"inertias", ARM_KEY_LIST, "kg m^2"},
    {"damping", ARM_KEY_LIST, "N s/m"},
    {"damping_ratio", ARM_KEY_NUM, ""},
    {"p_atm", ARM_KEY_NUM, "kPa"},
    {"p_min", ARM_KEY_NUM, "kPa"},
    {"p_max", ARM_KEY_NUM, "kPa"},
};

static const KeyInfo *find_key(const char *key) {
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
    if (strcmp(keys[i].key, key) == 0) return &keys[i];
  return NULL;
}

double *arm_params_number_field(ArmParams *p, const char *key) {
  if (!strcmp(key, "gravity")) return &p->gravity;
  if (!strcmp(key, "rest_length")) return &p->rest_length;
  if (!strcmp(key, "rod_length")) return &p->rod_length;
  if (!strcmp(key, "sleeve_diameter")) return &p->sleeve_diameter;
  if (!strcmp(key, "force_gain")) return &p->force_gain;
  if (!strcmp(key, "stiffness.k0")) return &p->k0;
  if (!strcmp(key, "stiffness.k1")) return &p->k1;
  if (!strcmp(key, "damping_ratio")) return &p->damping_ratio;
  if (!strcmp(key, "p_atm")) return &p->p_atm;
  if (!strcmp(key, "p_min")) return &p->p_min;
  if (!strcmp(key, "p_max")) return &p->p_max;
  return NULL;
}

int arm_params_key_kind(const char *key) {
  const KeyInfo *k = find_key(key);
  return k ? (int)k->kind : -1;
}

int arm_params_set_number(ArmParams *p, const char *key, double v, char *err, int err_sz) {
  if (!isfinite(v)) return ERR("%s: value is not a finite number", key);
  if (!strcmp(key, "modules")) {
    if (v != floor(v) || v < 1 || v > ARM_MAX_MODULES)
      return ERR("modules: %g is outside 1..%d (a whole number)", v, ARM_MAX_MODULES);
    p->modules = (int)v;
    return 0;
  }
  double *f = arm_params_number_field(p, key);
  if (!f) {
    const KeyInfo *k = find_key(key);
    if (k) return ERR("%s: expects %s, not a number", key, k->kind == ARM_KEY_LIST ? "a list" : "a name");
    return ERR("%s: unknown parameter key", key);
  }
  *f = v;
  return 0;
}

int arm_params_set_list(ArmParams *p, const char *key, const double *v, int n, char *err,
                        int err_sz) {
  double *dst;
  int *given, *count;
  if (!strcmp(key, "masses")) { dst = p->masses; given = &p->masses_given; count = &p->n_masses; }
  else if (!strcmp(key, "inertias")) { dst = p->inertias; given = &p->inertias_given; count = &p->n_inertias; }
  else if (!strcmp(key, "damping")) { dst = p->damping; given = &p->damping_given; count = &p->n_damping; }
  else return find_key(key) ? ERR("%s: expects a single value, not a list", key)
                            : ERR("%s: unknown parameter key", key);
  if (n < 1 || n > ARM_MAX_MODULES)
    return ERR("%s: %d values given, allowed 1..%d", key, n, ARM_MAX_MODULES);
  for (int i = 0; i < n; i++) {
    if (!isfinite(v[i])) return ERR("%s[%d]: value is not a finite number", key, i);
    dst[i] = v[i];
  }
  *given = 1;
  *count = n;
  return 0;
}

int arm_params_set_name(ArmParams *p, const char *key, const char *v, char *err, int err_sz) {
  if (!strcmp(key, "kinematics")) {
    if (!strcmp(v, "paper")) p->kinematics = ARM_KIN_PAPER;
    else if (!strcmp(v, "arc")) p->kinematics = ARM_KIN_ARC;
    else return ERR("kinematics: '%s' is not one of paper, arc", v);
  } else if (!strcmp(key, "actuation")) {
    if (!strcmp(v, "paper")) p->actuation = ARM_ACT_PAPER;
    else if (!strcmp(v, "work")) p->actuation = ARM_ACT_WORK;
    else return ERR("actuation: '%s' is not one of paper, work", v);
  } else if (!strcmp(key, "rotation")) {
    if (!strcmp(v, "paper")) p->rotation = ARM_ROT_PAPER;
    else if (!strcmp(v, "abs")) p->rotation = ARM_ROT_ABS;
    else return ERR("rotation: '%s' is not one of paper, abs", v);
  } else if (!strcmp(key, "preset")) {
    if (strcmp(v, "paper") && strcmp(v, "consistent") && strcmp(v, "custom"))
      return ERR("preset: '%s' is not one of paper, consistent, custom", v);
    snprintf(p->preset, sizeof p->preset, "%s", v);
  } else {
    return find_key(key) ? ERR("%s: expects a number, not a name", key)
                         : ERR("%s: unknown parameter key", key);
  }
  return 0;
}

int arm_params_set(ArmParams *p, const char *key, const char *value, char *err, int err_sz) {
  const KeyInfo *k = find_key(key);
  if (!k) return ERR("%s: unknown parameter key (see 'armsim params')", key);
  switch (k->kind) {
  case ARM_KEY_STR:
  case ARM_KEY_ENUM:
    return arm_params_set_name(p, key, value, err, err_sz);
  case ARM_KEY_INT:
  case ARM_KEY_NUM: {
    double v;
    if (arm_parse_double(value, &v) != 0)
      return ERR("%s: '%s' is not a finite number", key, value);
    return arm_params_set_number(p, key, v, err, err_sz);
  }
  case ARM_KEY_LIST: {
    double v[ARM_MAX_MODULES];
    int n = arm_parse_list(value, v, ARM_MAX_MODULES);
    if (n < 0) return ERR("%s[%d]: not a finite number (at most %d, separated by commas)", key,
                          -n - 1, ARM_MAX_MODULES);
    return arm_params_set_list(p, key, v, n, err, err_sz);
  }
  }
  return ERR("%s: unknown parameter key", key);
}

/* --- validation --- */

static int check_range(const char *key, double v, double lo, int lo_open, double hi,
                       const char *unit, char *err, int err_sz) {
  if (!isfinite(v) || (lo_open ? v <= lo : v < lo) || v > hi)
    return ERR("%s: %g is outside %c%g, %g] %s", key, v, lo_open ? '(' : '[', lo, hi, unit);
  return 0;
}

static int check_list(const char *key, int given, int count, const double *v, int n,
                      double lo, int lo_open, double hi, const char *unit, char *err,
                      int err_sz) {
  if (given && count != n)
    return ERR("%s: %d values given, modules = %d needs %d", key, count, n, n);
  for (int i = 0; i < n; i++) {
    char name[32];
    snprintf(name, sizeof name, "%s[%d]", key, i);
    if (check_range(name, v[i], lo, lo_open, hi, unit, err, err_sz)) return -1;
  }
  return 0;
}

int arm_params_resolve(ArmParams *p, char *err, int err_sz) {
  if (p->modules < 1 || p->modules > ARM_MAX_MODULES)
    return ERR("modules: %d is outside 1..%d", p->modules, ARM_MAX_MODULES);
  if (check_range("gravity", p->gravity, 0, 0, 100, "m/s^2", err, err_sz) ||
      check_range("rest_length", p->rest_length, 0, 1, 10, "m", err, err_sz) ||
      check_range("rod_length", p->rod_length, 0, 1, 1, "m", err, err_sz) ||
      check_range("sleeve_diameter", p->sleeve_diameter, 0, 1, 1, "m", err, err_sz) ||
      check_range("force_gain", p->force_gain, 0, 0, 1e3, "", err, err_sz) ||
      check_range("stiffness.k0", p->k0, 0, 1, 1e7, "N/m", err, err_sz) ||
      check_range("stiffness.k1", p->k1, -1e5, 0, 1e5, "N/m per kPa", err, err_sz) ||
      check_range("damping_ratio", p->damping_ratio, 0, 0, 100, "", err, err_sz) ||
      check_range("p_atm", p->p_atm, 0, 1, 1e4, "kPa", err, err_sz) ||
      check_range("p_min", p->p_min, 0, 0, 1e4, "kPa", err, err_sz) ||
      check_range("p_max", p->p_max, p->p_min, 1, 1e4, "kPa", err, err_sz))
    return -1;
  /* the spring must stay a spring over the whole working range */
  double k_lo = p->k0 + p->k1 * (p->p_min - p->p_atm);
  double k_hi = p->k0 + p->k1 * (p->p_max - p->p_atm);
  if (k_lo <= 0 || k_hi <= 0)
    return ERR("stiffness.k1: %g makes the actuator stiffness k0 + k1 (p - p_atm) <= 0 "
               "inside [%g, %g] kPa", p->k1, p->p_min, p->p_max);

  int n = p->modules;
  if (!p->masses_given) arm_params_default_masses(n, p->masses);
  if (check_list("masses", p->masses_given, p->n_masses, p->masses, n, 0, 1, 1e3, "kg", err,
                 err_sz))
    return -1;
  const double lever = p->rod_length / 2;
  if (!p->inertias_given)
    for (int i = 0; i < n; i++) p->inertias[i] = p->masses[i] * lever * lever;
  if (check_list("inertias", p->inertias_given, p->n_inertias, p->inertias, n, 0, 1, 1e3,
                 "kg m^2", err, err_sz))
    return -1;
  /* critical damping of each module's axial mode at p_atm: m x'' + 2c x' + 2 k x = 0 */
  if (!p->damping_given)
    for (int i = 0; i < n; i++)
      p->damping[i] = p->damping_ratio * sqrt(2.0 * n * p->k0 * p->masses[i]);
  if (check_list("damping", p->damping_given, p->n_damping, p->damping, n, 0, 0, 1e6,
                 "N s/m", err, err_sz))
    return -1;
  return 0;
}
