/* Parameters: the key table, the setters and the range checks derived from it, the
 * paper's rules for the lists that are not given. No JSON here (params_io.c). */
#include "params.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* --- the key table: the only place a parameter key is named ---
 *
 * NUM(key, field, unit, lo, lo_open, hi, default, meaning) and friends expand to one
 * row each, with offsetof for the fields (MuJoCo's mjxmacro.h pattern). To add a key:
 * one line here, a field in ArmParams, and its physics. */
#define ROW(key, kind, field, given, count, names, unit, lo, lo_open, hi, lo_key, def, meaning) \
  {key, kind, offsetof(ArmParams, field), given, count, names, unit, lo, hi, lo_open, lo_key, def, meaning}
#define NAME(key, field, names, def, meaning) ROW(key, ARM_KEY_NAME, field, 0, 0, names, "", 0, 0, 0, NULL, def, meaning)
#define ENUM(key, field, names, def, meaning) ROW(key, ARM_KEY_ENUM, field, 0, 0, names, "", 0, 0, 0, NULL, def, meaning)
#define INT(key, field, lo, hi, def, meaning) ROW(key, ARM_KEY_INT, field, 0, 0, NULL, "", lo, 0, hi, NULL, def, meaning)
#define NUM(key, field, unit, lo, lo_open, hi, def, meaning) \
  ROW(key, ARM_KEY_NUM, field, 0, 0, NULL, unit, lo, lo_open, hi, NULL, def, meaning)
#define NUM_ABOVE(key, field, unit, lo_key, hi, def, meaning) \
  ROW(key, ARM_KEY_NUM, field, 0, 0, NULL, unit, 0, 1, hi, lo_key, def, meaning)
#define LIST(key, field, unit, lo, lo_open, hi, def, meaning)                                    \
  ROW(key, ARM_KEY_LIST, field, offsetof(ArmParams, field##_given), offsetof(ArmParams, field##_n), \
      NULL, unit, lo, lo_open, hi, NULL, def, meaning)

const ArmParamKey arm_param_keys[] = {
    NAME("preset", preset, "paper|consistent|custom", "`consistent`", "which shipped set the document starts from (a label once changed)"),
    INT("modules", modules, 1, ARM_MAX_MODULES, "3", "N, modules in series"),
    ENUM("kinematics", kinematics, "paper|arc", "preset", "straight segments (eqs. 1-3) or constant-curvature arcs"),
    ENUM("actuation", actuation, "paper|work", "preset", "eqs. 7-12 as printed, or the pressure work of eq. 14"),
    ENUM("rotation", rotation, "paper|abs", "preset", "eq. 4's rod rates as printed, or absolute"),
    NUM("gravity", gravity, "m/s^2", 0, 0, 100, "9.81", "along +z (hanging); 0 when off (`--gravity off`)"),
    NUM("rest_length", rest_length, "m", 0, 1, 10, "0.3937", "whole actuator (Table I, excluding terminals); each module rests at rest_length/N"),
    NUM("rod_length", rod_length, "m", 0, 1, 1, "0.0254", "l, twice the sleeve diameter; springs at +/- l/2"),
    NUM("sleeve_diameter", sleeve_diameter, "m", 0, 1, 1, "0.0127", "D in the force law F = gain pi D^2/4 (p - p_atm)"),
    NUM("force_gain", force_gain, "", 0, 0, 1e3, "preset (0.5435; paper 0.0304)", "scales F; fitted by `calibrate`"),
    NUM("stiffness.k0", k0, "N/m", 0, 1, 1e7, "preset (90.60; paper 35.94)", "actuator stiffness at p_atm; fitted"),
    NUM("stiffness.k1", k1, "N/m per kPa", -1e5, 0, 1e5, "preset (0.6334; paper 0.0898)", "its slope in pressure; fitted (k0 + k1 (p - p_atm) > 0 over the working range)"),
    LIST("masses", masses, "kg", 0, 1, 1e3, "0.14, 0.08, 0.14", "lumped at the module tips: `(0.36 - 0.12)/N` each, +0.06 on the first and last"),
    LIST("inertias", inertias, "kg m^2", 0, 1, 1e3, "`m_i (l/2)^2`", "rod inertias"),
    LIST("damping", damping, "N s/m", 0, 0, 1e6, "from `damping_ratio`", "per actuator spring: `ratio * sqrt(2 N k0 m_i)`"),
    NUM("damping_ratio", damping_ratio, "", 0, 0, 100, "1", "1 = critical damping of each module's axial mode at p_atm"),
    LIST("bending_damping", bending_damping, "N m s/rad", 0, 0, 1e6, "from `bending_damping_ratio`", "per module, on its bend rate: `scale * M_theta_i,theta_i` at the straight rest state"),
    NUM("bending_damping_ratio", bending_damping_ratio, "", 0, 0, 1, "1", "damping ratio of the straight arm's slowest bend; 1 = critical, the paper's \"critically damped\""),
    NUM("p_atm", p_atm, "kPa", 0, 1, 1e4, "101.325", "atmospheric, absolute"),
    NUM("p_min", p_min, "kPa", 0, 0, 1e4, "101.325", "working range's lower end, absolute"),
    NUM_ABOVE("p_max", p_max, "kPa", "p_min", 1e4, "448.15", "working range's upper end, absolute"),
};
const int arm_param_nkeys = (int)(sizeof arm_param_keys / sizeof arm_param_keys[0]);

const ArmParamKey *arm_param_key(const char *key) {
  for (int i = 0; i < arm_param_nkeys; i++)
    if (strcmp(arm_param_keys[i].key, key) == 0) return &arm_param_keys[i];
  return NULL;
}

#define FIELD_AT(p, off, type) ((type *)((char *)(p) + (off)))

double *arm_params_number_field(ArmParams *p, const char *key) {
  const ArmParamKey *k = arm_param_key(key);
  return k && k->kind == ARM_KEY_NUM ? FIELD_AT(p, k->offset, double) : NULL;
}

/* how many names k has ("a|b|c": 3) */
static int name_count(const ArmParamKey *k) {
  int count = 1;
  for (const char *c = k->names; *c; c++) count += *c == '|';
  return count;
}

/* the index of v among k's names ("a|b|c"), -1 if it is not one */
static int name_index(const ArmParamKey *k, const char *v) {
  const char *c = k->names;
  for (int i = 0;; i++) {
    const char *bar = strchr(c, '|');
    size_t len = bar ? (size_t)(bar - c) : strlen(c);
    if (strlen(v) == len && strncmp(c, v, len) == 0) return i;
    if (!bar) return -1;
    c = bar + 1;
  }
}

/* "a, b, c" from "a|b|c" */
static void names_list(const ArmParamKey *k, char *out, size_t out_sz) {
  size_t n = 0;
  for (const char *c = k->names; *c && n + 3 < out_sz; c++) {
    if (*c == '|') {
      out[n++] = ',';
      out[n++] = ' ';
    } else {
      out[n++] = *c;
    }
  }
  out[n] = '\0';
}

static const char *kind_text(ArmKeyKind kind) {
  switch (kind) {
  case ARM_KEY_INT: return "a whole number";
  case ARM_KEY_NUM: return "a number";
  case ARM_KEY_LIST: return "a list of numbers";
  default: return "a name";
  }
}

static int unknown(const char *key, ArmError *err) {
  const char *name = *key ? key : "(empty key)";
  return arm_fail(err, name, "%s: unknown parameter key (see 'armsim params --help')", name);
}

static int wrong_kind(const ArmParamKey *k, ArmError *err) {
  return arm_fail(err, k->key, "%s: expects %s", k->key, kind_text(k->kind));
}

int arm_params_set_number(ArmParams *p, const char *key, double v, ArmError *err) {
  const ArmParamKey *k = arm_param_key(key);
  if (!k) return unknown(key, err);
  if (k->kind != ARM_KEY_INT && k->kind != ARM_KEY_NUM) return wrong_kind(k, err);
  if (!isfinite(v)) return arm_fail(err, key, "%s: value is not a finite number", key);
  if (k->kind == ARM_KEY_INT) {
    if (v != floor(v) || v < k->lo || v > k->hi)
      return arm_fail(err, key, "%s: %g is outside %g..%g (a whole number)", key, v, k->lo, k->hi);
    *FIELD_AT(p, k->offset, int) = (int)v;
  } else {
    *FIELD_AT(p, k->offset, double) = v;
  }
  return 0;
}

int arm_params_set_list(ArmParams *p, const char *key, const double *v, int n, ArmError *err) {
  const ArmParamKey *k = arm_param_key(key);
  if (!k) return unknown(key, err);
  if (k->kind != ARM_KEY_LIST) return wrong_kind(k, err);
  if (n < 1 || n > ARM_MAX_MODULES)
    return arm_fail(err, key, "%s: %d values given, allowed 1..%d", key, n, ARM_MAX_MODULES);
  double *dst = FIELD_AT(p, k->offset, double);
  for (int i = 0; i < n; i++) {
    if (!isfinite(v[i])) return arm_fail(err, key, "%s[%d]: value is not a finite number", key, i);
    dst[i] = v[i];
  }
  *FIELD_AT(p, k->given_offset, int) = 1;
  *FIELD_AT(p, k->count_offset, int) = n;
  return 0;
}

int arm_params_set_name(ArmParams *p, const char *key, const char *v, ArmError *err) {
  const ArmParamKey *k = arm_param_key(key);
  if (!k) return unknown(key, err);
  if (k->kind != ARM_KEY_ENUM && k->kind != ARM_KEY_NAME) return wrong_kind(k, err);
  const int i = name_index(k, v);
  if (i < 0) {
    char names[128];
    names_list(k, names, sizeof names);
    return arm_fail(err, key, "%s: '%s' is not one of %s", key, v, names);
  }
  if (k->kind == ARM_KEY_ENUM) *FIELD_AT(p, k->offset, int) = i;
  else snprintf(FIELD_AT(p, k->offset, char), sizeof p->preset, "%s", v);
  return 0;
}

int arm_params_set(ArmParams *p, const char *key, const char *value, ArmError *err) {
  const ArmParamKey *k = arm_param_key(key);
  if (!k) return unknown(key, err);
  switch (k->kind) {
  case ARM_KEY_ENUM:
  case ARM_KEY_NAME:
    return arm_params_set_name(p, key, value, err);
  case ARM_KEY_INT:
  case ARM_KEY_NUM: {
    double v;
    if (arm_parse_double(value, &v) != 0)
      return arm_fail(err, key, "%s: '%s' is not a finite number", key, value);
    return arm_params_set_number(p, key, v, err);
  }
  case ARM_KEY_LIST: {
    double v[ARM_MAX_MODULES];
    int n = arm_parse_list(value, v, ARM_MAX_MODULES);
    if (n < 0)
      return arm_fail(err, key, "%s[%d]: not a finite number (at most %d, separated by commas)", key,
                      -n - 1, ARM_MAX_MODULES);
    return arm_params_set_list(p, key, v, n, err);
  }
  }
  return unknown(key, err);
}

const char *arm_kinematics_name(ArmKinematics k) { return k == ARM_KIN_PAPER ? "paper" : "arc"; }
const char *arm_actuation_name(ArmActuation a) { return a == ARM_ACT_PAPER ? "paper" : "work"; }
const char *arm_rotation_name(ArmRotation r) { return r == ARM_ROT_PAPER ? "paper" : "abs"; }

void arm_params_default_masses(int n, double *masses_kg) {
  /* 2 x 0.18 kg of actuator; the brass terminals put 0.06 kg more on each end module */
  const double total = 0.36, extra = 0.06;
  if (n == 1) { masses_kg[0] = total; return; }
  for (int i = 0; i < n; i++) masses_kg[i] = (total - 2 * extra) / n;
  masses_kg[0] += extra;
  masses_kg[n - 1] += extra;
}

/* --- validation: every row's range --- */

static int check_value(const ArmParamKey *k, const char *name, double v, double lo, ArmError *err) {
  if (!isfinite(v) || (k->lo_open ? v <= lo : v < lo) || v > k->hi)
    return arm_fail(err, k->key, "%s: %g is outside %c%g, %g]%s%s", name, v, k->lo_open ? '(' : '[', lo,
                    k->hi, k->unit[0] ? " " : "", k->unit);
  return 0;
}

static int check_row(const ArmParams *p, const ArmParamKey *k, ArmError *err) {
  const double lo = k->lo_key ? *FIELD_AT(p, arm_param_key(k->lo_key)->offset, double) : k->lo;
  switch (k->kind) {
  case ARM_KEY_INT: {
    const int v = *FIELD_AT(p, k->offset, int);
    if (v < k->lo || v > k->hi)
      return arm_fail(err, k->key, "%s: %d is outside %g..%g", k->key, v, k->lo, k->hi);
    return 0;
  }
  case ARM_KEY_NUM:
    return check_value(k, k->key, *FIELD_AT(p, k->offset, double), lo, err);
  case ARM_KEY_LIST: {
    const int given = *FIELD_AT(p, k->given_offset, int), count = *FIELD_AT(p, k->count_offset, int);
    if (given && count != p->modules)
      return arm_fail(err, k->key, "%s: %d values given, modules = %d needs %d", k->key, count,
                      p->modules, p->modules);
    for (int i = 0; i < p->modules; i++) {
      char name[48];
      snprintf(name, sizeof name, "%s[%d]", k->key, i);
      if (check_value(k, name, FIELD_AT(p, k->offset, double)[i], lo, err)) return -1;
    }
    return 0;
  }
  case ARM_KEY_ENUM: {
    const int v = *FIELD_AT(p, k->offset, int);
    return v >= 0 && v < name_count(k) ? 0 : arm_fail(err, k->key, "%s: value %d is not one of its names", k->key, v);
  }
  case ARM_KEY_NAME:
    return name_index(k, FIELD_AT(p, k->offset, char)) >= 0
               ? 0 : arm_fail(err, k->key, "%s: '%s' is not one of its names", k->key,
                              FIELD_AT(p, k->offset, char));
  }
  return 0;
}

static const ArmParamKey *row_of(const char *key) { return arm_param_key(key); }

int arm_params_resolve(ArmParams *p, ArmError *err) {
  /* the scalars first: the lists' defaults are derived from them */
  for (int i = 0; i < arm_param_nkeys; i++)
    if (arm_param_keys[i].kind != ARM_KEY_LIST && check_row(p, &arm_param_keys[i], err)) return -1;
  /* the spring must stay a spring over the whole working range */
  const double k_lo = p->k0 + p->k1 * (p->p_min - p->p_atm);
  const double k_hi = p->k0 + p->k1 * (p->p_max - p->p_atm);
  if (k_lo <= 0 || k_hi <= 0)
    return arm_fail(err, "stiffness.k1",
                    "stiffness.k1: %g makes the actuator stiffness k0 + k1 (p - p_atm) <= 0 "
                    "inside [%g, %g] kPa", p->k1, p->p_min, p->p_max);
  const int n = p->modules;
  if (!p->masses_given) arm_params_default_masses(n, p->masses);
  if (check_row(p, row_of("masses"), err)) return -1;
  const double lever = p->rod_length / 2;
  if (!p->inertias_given)
    for (int i = 0; i < n; i++) p->inertias[i] = p->masses[i] * lever * lever;
  if (check_row(p, row_of("inertias"), err)) return -1;
  /* critical damping of each module's axial mode at p_atm: m x'' + 2c x' + 2 k x = 0 */
  if (!p->damping_given)
    for (int i = 0; i < n; i++)
      p->damping[i] = p->damping_ratio * sqrt(2.0 * n * p->k0 * p->masses[i]);
  if (check_row(p, row_of("damping"), err)) return -1;
  /* the bending dampers' default needs the dynamics (damping.c, through arm_model_create);
   * until then they are 0 */
  if (!p->bending_damping_given && !p->bending_damping_derived)
    for (int i = 0; i < n; i++) p->bending_damping[i] = 0;
  /* the range is for values given; a derived default is what the dynamics need (a
   * nearly slack arm needs huge ones) */
  return p->bending_damping_given ? check_row(p, row_of("bending_damping"), err) : 0;
}

int arm_params_check_pressures(const ArmParams *p, const double *kpa, int n,
                               const char *const *names, ArmError *err) {
  for (int i = 0; i < n; i++)
    if (!isfinite(kpa[i]) || kpa[i] < p->p_min || kpa[i] > p->p_max)
      return arm_fail(err, names[i], "%s: %g kPa is outside the working range [%g, %g] kPa", names[i],
                      kpa[i], p->p_min, p->p_max);
  return 0;
}

/* --- the table as text --- */

static void range_text(const ArmParamKey *k, char *out, size_t out_sz) {
  char names[128];
  switch (k->kind) {
  case ARM_KEY_INT: snprintf(out, out_sz, "%g..%g", k->lo, k->hi); break;
  case ARM_KEY_ENUM:
  case ARM_KEY_NAME:
    names_list(k, names, sizeof names);
    snprintf(out, out_sz, "%s", names);
    break;
  default:
    if (k->lo_key) snprintf(out, out_sz, "(%s, %g]", k->lo_key, k->hi);
    else snprintf(out, out_sz, "%c%g, %g]%s", k->lo_open ? '(' : '[', k->lo, k->hi,
                  k->kind == ARM_KEY_LIST ? " each, N values" : "");
  }
}

void arm_params_describe(char *out, size_t out_sz, int markdown) {
  size_t n = 0;
  if (markdown)
    n += (size_t)snprintf(out + n, out_sz - n, "| key | unit | allowed | default | meaning |\n"
                                               "|---|---|---|---|---|\n");
  for (int i = 0; i < arm_param_nkeys && n < out_sz; i++) {
    const ArmParamKey *k = &arm_param_keys[i];
    char range[160];
    range_text(k, range, sizeof range);
    if (markdown)
      n += (size_t)snprintf(out + n, out_sz - n, "| `%s` | %s | %s | %s | %s |\n", k->key, k->unit,
                            range, k->default_text, k->meaning);
    else
      n += (size_t)snprintf(out + n, out_sz - n, "  %-16s %-12s %-26s %s\n", k->key, k->unit, range,
                            k->meaning);
  }
}
