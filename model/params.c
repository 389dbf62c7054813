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
#define ROW_K(T, key, kind, field, given, count, names, unit, lo, lo_open, hi, lo_key, def, meaning, n, k) \
  {key, kind, offsetof(T, field), given, count, names, unit, lo, hi, lo_open, lo_key, def, meaning, SCOPE, n, k}
#define ROW(T, key, kind, field, given, count, names, unit, lo, lo_open, hi, lo_key, def, meaning, n) \
  ROW_K(T, key, kind, field, given, count, names, unit, lo, lo_open, hi, lo_key, def, meaning, n, 0)
#define NAME(key, field, names, def, meaning) ROW(BASE, key, ARM_KEY_NAME, field, 0, 0, names, "", 0, 0, 0, NULL, def, meaning, 0)
#define ENUM(key, field, names, def, meaning) ROW(BASE, key, ARM_KEY_ENUM, field, 0, 0, names, "", 0, 0, 0, NULL, def, meaning, 0)
#define INT(key, field, lo, hi, def, meaning) ROW(BASE, key, ARM_KEY_INT, field, 0, 0, NULL, "", lo, 0, hi, NULL, def, meaning, 0)
#define NUM(key, field, unit, lo, lo_open, hi, def, meaning) \
  ROW(BASE, key, ARM_KEY_NUM, field, 0, 0, NULL, unit, lo, lo_open, hi, NULL, def, meaning, 0)
#define NUM_ABOVE(key, field, unit, lo_key, hi, def, meaning) \
  ROW(BASE, key, ARM_KEY_NUM, field, 0, 0, NULL, unit, 0, 1, hi, lo_key, def, meaning, 0)
/* n values: 0, one per module; -1, one per actuator; else exactly n (ARM_KEY_VEC) */
#define LISTN(kind, key, field, unit, lo, lo_open, hi, def, meaning, n)                              \
  ROW(BASE, key, kind, field, offsetof(BASE, field##_given), offsetof(BASE, field##_n), NULL, unit, lo, \
      lo_open, hi, NULL, def, meaning, n)
#define LIST(key, field, unit, lo, lo_open, hi, def, meaning) \
  LISTN(ARM_KEY_LIST, key, field, unit, lo, lo_open, hi, def, meaning, 0)
#define VEC(key, field, unit, lo, hi, n, def, meaning) LISTN(ARM_KEY_VEC, key, field, unit, lo, 0, hi, def, meaning, n)
/* a number whose document value is k times its field's */
#define NUM_SCALED(key, field, k, unit, lo, lo_open, hi, def, meaning) \
  ROW_K(BASE, key, ARM_KEY_NUM, field, 0, 0, NULL, unit, lo, lo_open, hi, NULL, def, meaning, 0, k)

#define BASE ArmParams
/* the planar document's keys are section 1's (one storage, two spellings) */
#define S1(f) sections[0].f
const ArmParamKey arm_param_keys[] = {
#define SCOPE ARM_SCOPE_ALL
    NAME("preset", preset, "paper|consistent|custom", "`consistent`", "which shipped set the document starts from (a label once changed)"),
    ENUM("arm", arm, "planar|section|octarm", "`planar`", "the paper's planar section, one spatial section, or Octarm VI's sections in series (`sections`)"),
#undef SCOPE
#define SCOPE ARM_SCOPE_PLANAR
    INT("modules", S1(modules), 1, ARM_MAX_MODULES, "3", "N, modules in series"),
#undef SCOPE
#define SCOPE ARM_SCOPE_ALL
    /* the paper's variants, options of every arm's chain; an arm of sections starts from
     * arc, work, abs (arm_params_set_arm) */
    ENUM("kinematics", kinematics, "paper|arc", "preset (spatial arms: `arc`)", "straight segments (eqs. 1-3) or constant-curvature arcs"),
    ENUM("actuation", actuation, "paper|work", "preset (spatial arms: `work`)", "eqs. 7-12 as printed, or the pressure work of eq. 14"),
    ENUM("rotation", rotation, "paper|abs", "preset (spatial arms: `abs`)", "eq. 4's rod rates as printed, or absolute"),
#undef SCOPE
#define SCOPE ARM_SCOPE_PLANAR
    NUM("gravity", gravity_vector[2], "m/s^2", 0, 0, 100, "9.81", "along +z (hanging); 0 when off (`--gravity off`)"),
    NUM("rest_length", S1(rest_length), "m", 0, 1, 10, "0.3937", "whole actuator (Table I, excluding terminals); each module rests at rest_length/N"),
    NUM_SCALED("rod_length", S1(actuator_radius), 2, "m", 0, 1, 1, "0.0254", "l, twice the sleeve diameter; springs at +/- l/2"),
    NUM("sleeve_diameter", S1(sleeve_diameter), "m", 0, 1, 1, "0.0127", "D in the force law F = gain pi D^2/4 (p - p_atm)"),
#undef SCOPE
#define SCOPE ARM_SCOPE_ALL
    NUM("force_gain", force_gain, "", 0, 0, 1e3, "preset (0.5435; paper 0.0304)", "scales F; fitted by `calibrate`"),
    NUM("stiffness.k0", k0, "N/m", 0, 1, 1e7, "preset (90.60; paper 35.94)", "actuator stiffness at p_atm; fitted"),
    NUM("stiffness.k1", k1, "N/m per kPa", -1e5, 0, 1e5, "preset (0.6334; paper 0.0898)", "its slope in pressure; fitted (k0 + k1 (p - p_atm) > 0 over the working range)"),
#undef SCOPE
#define SCOPE ARM_SCOPE_PLANAR
    LIST("masses", S1(masses), "kg", 0, 1, 1e3, "0.14, 0.08, 0.14", "lumped at the module tips: `(0.36 - 0.12)/N` each, +0.06 on the first and last"),
    LIST("inertias", S1(inertias), "kg m^2", 0, 1, 1e3, "`m_i (l/2)^2`", "rod inertias"),
    LIST("damping", S1(damping), "N s/m", 0, 0, 1e6, "from `damping_ratio`", "per actuator spring: `ratio * sqrt(2 N k0 m_i)`"),
    NUM("damping_ratio", S1(damping_ratio), "", 0, 0, 100, "1", "1 = critical damping of each module's axial mode at p_atm"),
    LIST("bending_damping", S1(bending_damping), "N m s/rad", 0, 0, 1e6, "from `bending_damping_ratio`", "per module, on its bend rate: `scale * M_theta_i,theta_i` at the straight rest state (`bending_damping_rule`)"),
    NUM("bending_damping_ratio", S1(bending_damping_ratio), "", 0, 0, 1, "1", "damping ratio of the straight arm's slowest bend; 1 = critical, the paper's \"critically damped\""),
    NUM("contact_radius", S1(contact_radius), "m", 0, 0, 1, "l/2 + D/2 = 0.01905", "radius of the tube around the centreline that touches obstacles (0: l/2 + D/2, the bundle's outer surface)"),
    INT("contact_points", S1(contact_points), 0, 50, "5", "points per module along its arc where it can touch (0: 5)"),
#undef SCOPE
#define SCOPE ARM_SCOPE_ALL
    NUM("p_atm", p_atm, "kPa", 0, 1, 1e4, "101.325", "atmospheric, absolute"),
    NUM("p_min", p_min, "kPa", 0, 0, 1e4, "101.325", "working range's lower end, absolute"),
    NUM_ABOVE("p_max", p_max, "kPa", "p_min", 1e4, "448.15", "working range's upper end, absolute"),
    NUM("payload_mass", payload_mass, "kg", 0, 0, 1e3, "0", "a payload rigidly fixed to the arm's tip (the last module's tip plate)"),
    VEC("payload_inertia", payload_inertia, "kg m^2", 0, 1e3, 3, "0, 0, 0", "its inertia about its centre, diagonal in the tip frame (x, y, z)"),
    NUM("payload_offset", payload_offset, "m", -10, 0, 10, "0", "its centre from the tip along the tip's axis (z); 0: at the tip"),
    NUM("contact_stiffness", contact_stiffness, "N/m", 0, 1, 1e7, "2e4", "penalty spring of each touching point of the arm's surface"),
    NUM("contact_damping", contact_damping, "N s/m", 0, 0, 1e5, "30", "its damper (faded in over the first 0.1 mm of penetration)"),
    NUM("friction", friction, "", 0, 0, 10, "0.5", "Coulomb's friction coefficient mu between the arm and what it touches"),
    NUM("friction_velocity", friction_velocity, "m/s", 0, 1, 10, "0.005", "slip speed over which friction is regularised: F_t = -mu F_n v_t / sqrt(|v_t|^2 + v_f^2)"),
    ENUM("bending_damping_rule", bending_rule, "critical|settling", "planar: `critical`; else `settling`",
         "at ratio 1, the scale that makes the straight arm's slowest bend pair critical, or the one at which its slowest bend settles fastest"),
    ENUM("supply", supply, "ideal|valve", "`ideal`", "the commanded pressures in the chambers at once, or through a proportional regulator and valve (ISO 6358) into each chamber"),
    NUM("valve_conductance", valve_conductance, "m^3/(s Pa)", 0, 1, 1e-5, "5e-9", "ISO 6358 sonic conductance C of the regulator and its line (a datasheet's dm^3/(s bar) is 1e-8 of it)"),
    NUM("valve_critical_ratio", valve_critical_ratio, "", 0, 0, 0.999, "0.4", "ISO 6358 critical pressure ratio b: choked flow below it"),
    NUM_ABOVE("supply_pressure", supply_pressure, "kPa", "p_atm", 1e4, "700", "upstream of the regulators, absolute (6 bar gauge shop air)"),
    NUM("chamber_volume_per_length", chamber_volume_per_length, "m^3/m", 0, 0, 1, "pi D^2/4 = 1.267e-4", "each chamber's volume per metre of its actuator's length (0: the bore pi D^2/4)"),
    NUM("polytropic_index", polytropic_index, "", 1, 0, 1.67, "1.2", "n of the chambers' gas law p V^n: 1 isothermal, 1.4 adiabatic"),
    NUM("regulator_gain", regulator_gain, "1/kPa", 0, 1, 1e3, "0.05", "the valve's opening per kPa of error between command and chamber (full open at 20 kPa)"),
#undef SCOPE
#define SCOPE ARM_SCOPE_SPATIAL
    VEC("gravity_vector", gravity_vector, "m/s^2", -100, 100, 3, "0, 0, 9.81", "gravity in the base frame (z along the unbent arm: hanging); 0 when off"),
#undef SCOPE
};
#undef S1
const int arm_param_nkeys = (int)(sizeof arm_param_keys / sizeof arm_param_keys[0]);
#undef BASE

/* one spatial section; lists are per module of the section, angles per actuator */
#define BASE ArmSectionParams
#define SCOPE ARM_SCOPE_SPATIAL
const ArmParamKey arm_section_keys[] = {
    INT("modules", modules, 1, ARM_MAX_SECTION_MODULES, "3", "N, modules of the section"),
    NUM("rest_length", rest_length, "m", 0, 1, 10, "0.3937", "whole actuator; each module rests at rest_length/N"),
    NUM("sleeve_diameter", sleeve_diameter, "m", 0, 1, 1, "0.0127", "D of its actuators' force law"),
    INT("actuators", actuators, 2, ARM_MAX_ACTUATORS, "3", "A, actuators around the centerline (2: the section bends in its x-z plane, by = 0)"),
    LISTN(ARM_KEY_LIST, "actuator_angles_deg", actuator_angles_deg, "deg", -360, 0, 360, "90, 210, 330 (A = 3)", "psi_a, each actuator's direction from the x axis (A = 2: 180, 0; 4: 90, 180, 270, 0)", -1),
    NUM("actuator_radius", actuator_radius, "m", 0, 1, 1, "l/2 = 0.0127", "r, the actuators' distance from the centerline (touching tubes: D/sqrt(3))"),
    LIST("masses", masses, "kg", 0, 1, 1e3, "A/2 x the planar rule", "lumped at the module tips (the planar rule for two actuators, scaled by A/2)"),
    LIST("inertias", inertias, "kg m^2", 0, 1, 1e3, "`m_i r^2 / 2`", "I of each tip plate, diag(I, I, 2I) in its frame"),
    LIST("damping", damping, "N s/m", 0, 0, 1e6, "from `damping_ratio`", "per actuator spring: `ratio * 2 sqrt(N k0 m_i / A)`"),
    NUM("damping_ratio", damping_ratio, "", 0, 0, 100, "1", "1 = critical damping of each module's axial mode at p_atm"),
    LIST("bending_damping", bending_damping, "N m s/rad", 0, 0, 1e6, "from `bending_damping_ratio`", "per module, on (bxdot, bydot): `scale * M_bx_i,bx_i` at the straight rest state"),
    NUM("bending_damping_ratio", bending_damping_ratio, "", 0, 0, 1, "1", "damping ratio of the straight arm's slowest bend (one scale for the arm: the first section's)"),
    NUM("contact_radius", contact_radius, "m", 0, 0, 1, "r + D/2", "radius of the tube around the centreline that touches obstacles (0: r + D/2, the bundle's outer surface)"),
    INT("contact_points", contact_points, 0, 50, "5", "points per module along its arc where it can touch (0: 5)"),
};
#undef SCOPE
#undef BASE
const int arm_section_nkeys = (int)(sizeof arm_section_keys / sizeof arm_section_keys[0]);

const ArmParamKey *arm_section_key(const char *key) {
  for (int i = 0; i < arm_section_nkeys; i++)
    if (strcmp(arm_section_keys[i].key, key) == 0) return &arm_section_keys[i];
  return NULL;
}

const ArmParamKey *arm_param_key(const char *key) {
  for (int i = 0; i < arm_param_nkeys; i++)
    if (strcmp(arm_param_keys[i].key, key) == 0) return &arm_param_keys[i];
  return NULL;
}

#define FIELD_AT(p, off, type) ((type *)((char *)(p) + (off)))

/* the document's value of a NUM row's field at base (scaled rows: k x the field) */
static double num_value(const ArmParamKey *k, const void *base) {
  const double v = *FIELD_AT(base, k->offset, double);
  return k->scale ? k->scale * v : v;
}

double arm_params_number(const ArmParams *p, const char *key) {
  const ArmParamKey *k = arm_param_key(key);
  return k && k->kind == ARM_KEY_NUM ? num_value(k, p) : NAN;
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
  case ARM_KEY_LIST:
  case ARM_KEY_VEC: return "a list of numbers";
  default: return "a name";
  }
}

static int unknown(const char *key, ArmError *err) {
  const char *name = *key ? key : "(empty key)";
  return arm_fail(err, name, "%s: unknown parameter key (see 'armsim params --help')", name);
}

/* a top-level key of this arm's document, or NULL and why: the planar document's
 * section keys are its section 1's, which an arm of sections names sections.J.KEY
 * (`modules` and `gravity` excepted: every section's, and gravity along +z) */
static const ArmParamKey *top_key(const ArmParams *p, const char *key, ArmError *err) {
  const ArmParamKey *k = arm_param_key(key);
  if (!k) {
    unknown(key, err);
    return NULL;
  }
  const int planar = p->arm == ARM_ARM_PLANAR;
  if (k->scope == ARM_SCOPE_PLANAR && !planar && strcmp(key, "modules") && strcmp(key, "gravity")) {
    if (!strcmp(key, "rod_length"))
      arm_fail(err, key, "rod_length: a key of the planar arm; this %s arm's sections give half of it "
               "(sections.J.actuator_radius)", arm_kind_name(p->arm));
    else if (arm_section_key(key))
      arm_fail(err, key, "%s: a key of the planar arm; this %s arm's sections name theirs (sections.J.%s)",
               key, arm_kind_name(p->arm), key);
    else
      arm_fail(err, key, "%s: a key of the planar arm, not of the %s arm", key, arm_kind_name(p->arm));
    return NULL;
  }
  if (k->scope == ARM_SCOPE_SPATIAL && planar) {
    arm_fail(err, key, "%s: not a key of the planar arm (its gravity is `gravity`, along +z)", key);
    return NULL;
  }
  return k;
}

static int wrong_kind(const ArmParamKey *k, const char *name, ArmError *err) {
  return arm_fail(err, name, "%s: expects %s", name, kind_text(k->kind));
}

/* the setters on a row k of a table whose fields live at base; `name` is the key as
 * the caller spells it (sections.2.masses) */
static int set_number(const ArmParamKey *k, void *base, const char *name, double v, ArmError *err) {
  if (k->kind != ARM_KEY_INT && k->kind != ARM_KEY_NUM) return wrong_kind(k, name, err);
  if (!isfinite(v)) return arm_fail(err, name, "%s: value is not a finite number", name);
  if (k->kind == ARM_KEY_INT) {
    if (v != floor(v) || v < k->lo || v > k->hi)
      return arm_fail(err, name, "%s: %g is outside %g..%g (a whole number)", name, v, k->lo, k->hi);
    *FIELD_AT(base, k->offset, int) = (int)v;
  } else {
    *FIELD_AT(base, k->offset, double) = k->scale ? v / k->scale : v;
  }
  if (k->given_offset) *FIELD_AT(base, k->given_offset, int) = 1;
  return 0;
}

static int set_list(const ArmParamKey *k, void *base, const char *name, const double *v, int n,
                    ArmError *err) {
  if (k->kind != ARM_KEY_LIST && k->kind != ARM_KEY_VEC) return wrong_kind(k, name, err);
  const int cap = k->kind == ARM_KEY_VEC           ? k->count
                  : k->count < 0                  ? ARM_MAX_ACTUATORS
                  : k->scope == ARM_SCOPE_SPATIAL ? ARM_MAX_SECTION_MODULES
                                                  : ARM_MAX_MODULES;
  if (k->kind == ARM_KEY_VEC ? n != cap : n < 1 || n > cap)
    return k->kind == ARM_KEY_VEC
               ? arm_fail(err, name, "%s: %d values given, expects %d", name, n, cap)
               : arm_fail(err, name, "%s: %d values given, allowed 1..%d", name, n, cap);
  double *dst = FIELD_AT(base, k->offset, double);
  for (int i = 0; i < n; i++) {
    if (!isfinite(v[i])) return arm_fail(err, name, "%s[%d]: value is not a finite number", name, i);
    dst[i] = v[i];
  }
  *FIELD_AT(base, k->given_offset, int) = 1;
  *FIELD_AT(base, k->count_offset, int) = n;
  return 0;
}

static int set_text(const ArmParamKey *k, void *base, const char *name, const char *value,
                    ArmError *err) {
  switch (k->kind) {
  case ARM_KEY_ENUM:
  case ARM_KEY_NAME: {
    const int i = name_index(k, value);
    if (i < 0) {
      char names[128];
      names_list(k, names, sizeof names);
      return arm_fail(err, name, "%s: '%s' is not one of %s", name, value, names);
    }
    if (k->kind == ARM_KEY_ENUM) *FIELD_AT(base, k->offset, int) = i;
    else snprintf(FIELD_AT(base, k->offset, char), sizeof ((ArmParams *)0)->preset, "%s", value);
    return 0;
  }
  case ARM_KEY_INT:
  case ARM_KEY_NUM: {
    double v;
    if (arm_parse_double(value, &v) != 0)
      return arm_fail(err, name, "%s: '%s' is not a finite number", name, value);
    return set_number(k, base, name, v, err);
  }
  case ARM_KEY_LIST:
  case ARM_KEY_VEC: {
    double v[ARM_MAX_MODULES];
    int n = arm_parse_list(value, v, ARM_MAX_MODULES);
    if (n < 0)
      return arm_fail(err, name, "%s[%d]: not a finite number (at most %d, separated by commas)", name,
                      -n - 1, ARM_MAX_MODULES);
    return set_list(k, base, name, v, n, err);
  }
  }
  return unknown(name, err);
}

/* after a top-level key changed: `modules` on a spatial arm is every section's (the
 * planar document's is section 1's, its lists still counted against it) */
static int after_set(ArmParams *p, const char *key) {
  if (!strcmp(key, "modules") && p->arm != ARM_ARM_PLANAR) arm_params_set_section_modules(p, p->sections[0].modules);
  return 0;
}

int arm_params_set_number(ArmParams *p, const char *key, double v, ArmError *err) {
  const ArmParamKey *k = top_key(p, key, err);
  if (!k) return -1;
  return set_number(k, p, key, v, err) ? -1 : after_set(p, key);
}

int arm_params_set_list(ArmParams *p, const char *key, const double *v, int n, ArmError *err) {
  const ArmParamKey *k = top_key(p, key, err);
  return k ? set_list(k, p, key, v, n, err) : -1;
}

int arm_params_set_name(ArmParams *p, const char *key, const char *v, ArmError *err) {
  const ArmParamKey *k = top_key(p, key, err);
  if (!k) return -1;
  if (k->kind != ARM_KEY_ENUM && k->kind != ARM_KEY_NAME) return wrong_kind(k, key, err);
  if (!strcmp(key, "arm")) { /* the arm fills its sections from the keys in force */
    const int i = name_index(k, v);
    if (i < 0) return set_text(k, p, key, v, err);
    return (ArmKind)i == p->arm ? 0 : arm_params_set_arm(p, (ArmKind)i, i == ARM_ARM_OCTARM ? 3 : 1, err);
  }
  return set_text(k, p, key, v, err);
}

/* sections.J.KEY, J 1-based: the section's index (0-based) and its key, -1 if not one */
static int section_path(const char *key, const char **leaf) {
  if (strncmp(key, "sections.", 9) != 0) return -1;
  char *end;
  long j = strtol(key + 9, &end, 10);
  if (end == key + 9 || *end != '.' || j < 1 || j > ARM_MAX_SECTIONS) return -1;
  *leaf = end + 1;
  return (int)j - 1;
}

static int section_target(ArmParams *p, int j, const char *key, char *name, size_t name_sz,
                          const ArmParamKey **k, ArmError *err) {
  snprintf(name, name_sz, "sections.%d.%s", j + 1, key);
  if (p->arm == ARM_ARM_PLANAR)
    return arm_fail(err, name, "%s: the planar arm has no sections (set arm first)", name);
  if (j < 0 || j >= p->nsections)
    return arm_fail(err, name, "%s: section %d of %d (1..%d)", name, j + 1, p->nsections, p->nsections);
  *k = arm_section_key(key);
  return *k ? 0 : unknown(name, err);
}

int arm_params_set_section(ArmParams *p, int j, const char *key, const char *value, ArmError *err) {
  char name[ARM_FIELD_SZ];
  const ArmParamKey *k;
  if (section_target(p, j, key, name, sizeof name, &k, err)) return -1;
  return set_text(k, &p->sections[j], name, value, err);
}

int arm_params_set_section_number(ArmParams *p, int j, const char *key, double v, ArmError *err) {
  char name[ARM_FIELD_SZ];
  const ArmParamKey *k;
  if (section_target(p, j, key, name, sizeof name, &k, err)) return -1;
  return set_number(k, &p->sections[j], name, v, err);
}

int arm_params_set_section_list(ArmParams *p, int j, const char *key, const double *v, int n,
                                ArmError *err) {
  char name[ARM_FIELD_SZ];
  const ArmParamKey *k;
  if (section_target(p, j, key, name, sizeof name, &k, err)) return -1;
  return set_list(k, &p->sections[j], name, v, n, err);
}

int arm_params_set(ArmParams *p, const char *key, const char *value, ArmError *err) {
  const char *leaf;
  const int j = section_path(key, &leaf);
  if (j >= 0) return arm_params_set_section(p, j, leaf, value, err);
  const ArmParamKey *k = top_key(p, key, err);
  if (!k) return -1;
  if (k->kind == ARM_KEY_ENUM || k->kind == ARM_KEY_NAME) return arm_params_set_name(p, key, value, err);
  return set_text(k, p, key, value, err) ? -1 : after_set(p, key);
}

const char *arm_kind_name(ArmKind a) {
  return a == ARM_ARM_PLANAR ? "planar" : a == ARM_ARM_SECTION ? "section" : "octarm";
}

void arm_section_default_angles(int actuators, double *deg) {
  static const double a2[] = {180, 0}, a3[] = {90, 210, 330}, a4[] = {90, 180, 270, 0};
  const double *src = actuators == 2 ? a2 : actuators == 4 ? a4 : a3;
  for (int i = 0; i < actuators; i++) deg[i] = src[i];
}

void arm_params_set_section_modules(ArmParams *p, int modules) {
  if (p->arm == ARM_ARM_PLANAR) { /* the planar document's modules: its lists counted against it */
    p->sections[0].modules = modules;
    return;
  }
  for (int j = 0; j < p->nsections; j++) {
    ArmSectionParams *s = &p->sections[j];
    s->modules = modules;
    /* per-module lists given for another count no longer fit: derive them again */
    s->masses_given = s->inertias_given = s->damping_given = s->bending_damping_given = 0;
  }
}

int arm_params_set_arm(ArmParams *p, ArmKind arm, int sections, ArmError *err) {
  if (arm != ARM_ARM_PLANAR && (sections < 1 || sections > ARM_MAX_SECTIONS))
    return arm_fail(err, "sections", "sections: %d is outside 1..%d", sections, ARM_MAX_SECTIONS);
  /* each section made like the first in force: the prototype's actuators */
  const ArmSectionParams first = p->sections[0];
  p->arm = arm;
  p->nsections = arm == ARM_ARM_PLANAR ? 1 : sections;
  for (int j = 0; j < p->nsections; j++) {
    ArmSectionParams *s = &p->sections[j];
    memset(s, 0, sizeof *s);
    s->modules = first.modules;
    s->rest_length = first.rest_length;
    s->sleeve_diameter = first.sleeve_diameter;
    s->actuators = arm == ARM_ARM_PLANAR ? 2 : 3;
    s->actuator_radius = first.actuator_radius; /* the validated prototype's lever */
    s->damping_ratio = first.damping_ratio;
    s->bending_damping_ratio = first.bending_damping_ratio;
    s->contact_points = first.contact_points;
  }
  if (arm == ARM_ARM_PLANAR) { /* the planar document's gravity is along +z */
    p->gravity_vector[0] = p->gravity_vector[1] = 0;
    p->gravity_vector_given = 0;
  }
  /* a spatial arm's coupled bends split into slow creeps at the pair's critical point */
  p->bending_rule = arm == ARM_ARM_PLANAR ? ARM_BEND_CRITICAL : ARM_BEND_SETTLING;
  /* The paper's variants are of its planar section: an arm of sections starts from the
   * consistent ones, the planar arm from its preset's (keys set after this choose). */
  const int paper = arm == ARM_ARM_PLANAR && !strcmp(p->preset, "paper");
  p->kinematics = paper ? ARM_KIN_PAPER : ARM_KIN_ARC;
  p->actuation = paper ? ARM_ACT_PAPER : ARM_ACT_WORK;
  p->rotation = paper ? ARM_ROT_PAPER : ARM_ROT_ABS;
  return 0;
}

int arm_params_set_sections(ArmParams *p, int sections, ArmError *err) {
  const int hi = p->arm == ARM_ARM_OCTARM ? ARM_MAX_SECTIONS : 1;
  if (sections < 1 || sections > hi)
    return arm_fail(err, "sections", "sections: %d is outside 1..%d (%s)", sections, hi,
                    p->arm == ARM_ARM_OCTARM ? "sections in series" : "one section; arm octarm for more");
  return sections == p->nsections ? 0 : arm_params_set_arm(p, p->arm, sections, err);
}

int arm_params_modules_total(const ArmParams *p) {
  int n = 0;
  for (int j = 0; j < p->nsections; j++) n += p->sections[j].modules;
  return n;
}

int arm_params_coordinates(const ArmParams *p) {
  int n = 0;
  for (int j = 0; j < p->nsections; j++) n += p->sections[j].modules * (p->sections[j].actuators == 2 ? 2 : 3);
  return n;
}

int arm_params_pressure_count(const ArmParams *p) {
  int n = 0;
  for (int j = 0; j < p->nsections; j++) n += p->sections[j].actuators;
  return n;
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
    return arm_fail(err, name, "%s: %g is outside %c%g, %g]%s%s", name, v, k->lo_open ? '(' : '[', lo,
                    k->hi, k->unit[0] ? " " : "", k->unit);
  return 0;
}

/* row k of a table at base; prefix names the section ("sections.2."), n the values a
 * list must have (its modules, or its actuators) */
static int check_row(const ArmParams *p, const ArmParamKey *k, const void *base, const char *prefix,
                     int n, ArmError *err) {
  const double lo = k->lo_key ? *FIELD_AT(p, arm_param_key(k->lo_key)->offset, double) : k->lo;
  char key[ARM_FIELD_SZ];
  snprintf(key, sizeof key, "%s%s", prefix, k->key);
  switch (k->kind) {
  case ARM_KEY_INT: {
    const int v = *FIELD_AT(base, k->offset, int);
    if (v < k->lo || v > k->hi) return arm_fail(err, key, "%s: %d is outside %g..%g", key, v, k->lo, k->hi);
    return 0;
  }
  case ARM_KEY_NUM:
    return check_value(k, key, num_value(k, base), lo, err);
  case ARM_KEY_LIST:
  case ARM_KEY_VEC: {
    const int given = *FIELD_AT(base, k->given_offset, int), count = *FIELD_AT(base, k->count_offset, int);
    if (k->kind == ARM_KEY_VEC) n = k->count;
    if (given && count != n)
      return arm_fail(err, key, "%s: %d values given, %s = %d needs %d", key, count,
                      k->count < 0 ? "actuators" : "modules", n, n);
    for (int i = 0; i < n; i++) {
      char name[ARM_FIELD_SZ + 16];
      snprintf(name, sizeof name, "%s[%d]", key, i);
      if (check_value(k, name, FIELD_AT(base, k->offset, double)[i], lo, err)) return -1;
    }
    return 0;
  }
  case ARM_KEY_ENUM: {
    const int v = *FIELD_AT(base, k->offset, int);
    return v >= 0 && v < name_count(k) ? 0 : arm_fail(err, key, "%s: value %d is not one of its names", key, v);
  }
  case ARM_KEY_NAME:
    return name_index(k, FIELD_AT(base, k->offset, char)) >= 0
               ? 0 : arm_fail(err, key, "%s: '%s' is not one of its names", key, FIELD_AT(base, k->offset, char));
  }
  return 0;
}

/* a section's lists: the planar rules (two actuators) with A actuators at radius r; the
 * planar document's (planar = 1) names them as its own keys, and gives its rods the
 * inertia of two masses at +/- r about the bending axis */
static int resolve_section(ArmParams *p, int j, int planar, ArmError *err) {
  ArmSectionParams *s = &p->sections[j];
  char prefix[24];
  snprintf(prefix, sizeof prefix, "sections.%d.", j + 1);
  if (!planar)
    for (int i = 0; i < arm_section_nkeys; i++) {
      const ArmParamKey *k = &arm_section_keys[i];
      if (k->kind != ARM_KEY_LIST && check_row(p, k, s, prefix, 0, err)) return -1;
    }
  const int n = s->modules, a = s->actuators;
  if (!(s->contact_radius > 0)) s->contact_radius = s->actuator_radius + s->sleeve_diameter / 2;
  if (s->contact_points == 0) s->contact_points = 5;
#define CHECK_LIST(key, count) \
  (planar ? check_row(p, arm_param_key(key), p, "", count, err) : check_row(p, arm_section_key(key), s, prefix, count, err))
  if (!s->actuator_angles_deg_given) arm_section_default_angles(a, s->actuator_angles_deg);
  if (!planar && CHECK_LIST("actuator_angles_deg", a)) return -1;
  /* two actuators bend the section in its x-z plane only (by is held): they must lie on
   * the x axis, or the part of their pull along y would be lost */
  for (int i = 0; a == 2 && i < 2; i++)
    if (fmod(fabs(s->actuator_angles_deg[i]), 180) != 0) {
      char field[ARM_FIELD_SZ];
      snprintf(field, sizeof field, "%sactuator_angles_deg", prefix);
      return arm_fail(err, field, "%s[%d]: %g deg is off the x axis; a section of 2 actuators bends in its "
                      "x-z plane (by held): 0 or 180 deg (3 or 4 actuators for other directions)", field, i,
                      s->actuator_angles_deg[i]);
    }
  /* the planar rule is for two actuators (0.18 kg each) */
  if (!s->masses_given) {
    arm_params_default_masses(n, s->masses);
    for (int i = 0; i < n; i++) s->masses[i] *= a / 2.0;
  }
  if (CHECK_LIST("masses", n)) return -1;
  const double r = s->actuator_radius;
  if (!s->inertias_given)
    for (int i = 0; i < n; i++) s->inertias[i] = planar ? s->masses[i] * r * r : s->masses[i] * r * r / 2;
  if (CHECK_LIST("inertias", n)) return -1;
  /* critical damping of the axial mode: m x'' + A c x' + A N k0 x = 0 (A = 2: c =
   * sqrt(2 N k0 m), the planar form's) */
  if (!s->damping_given)
    for (int i = 0; i < n; i++)
      s->damping[i] = planar ? s->damping_ratio * sqrt(2.0 * n * p->k0 * s->masses[i])
                             : s->damping_ratio * 2 * sqrt(n * p->k0 * s->masses[i] / a);
  if (CHECK_LIST("damping", n)) return -1;
  /* the bending dampers' default needs the dynamics (damping.c, through
   * arm_model_create); until then they are 0. The range is for values given: a derived
   * default is what the dynamics need (a nearly slack arm needs huge ones) */
  if (!s->bending_damping_given && !p->bending_damping_derived)
    for (int i = 0; i < n; i++) s->bending_damping[i] = 0;
  return s->bending_damping_given ? CHECK_LIST("bending_damping", n) : 0;
#undef CHECK_LIST
}

int arm_params_resolve(ArmParams *p, ArmError *err) {
  const int planar = p->arm == ARM_ARM_PLANAR;
  if (planar) { /* the paper's section: two actuators at 180 and 0 deg, gravity along +z */
    p->nsections = 1;
    p->sections[0].actuators = 2;
    p->sections[0].actuator_angles_deg_given = 0;
    p->gravity_vector[0] = p->gravity_vector[1] = 0;
  }
  /* the scalars of the document's form first: the lists' defaults are derived from them */
  for (int i = 0; i < arm_param_nkeys; i++) {
    const ArmParamKey *k = &arm_param_keys[i];
    if (k->scope != ARM_SCOPE_ALL && (k->scope == ARM_SCOPE_PLANAR) != planar) continue;
    if (k->kind != ARM_KEY_LIST && check_row(p, k, p, "", p->sections[0].modules, err)) return -1;
  }
  /* the spring must stay a spring over the whole working range */
  const double k_lo = p->k0 + p->k1 * (p->p_min - p->p_atm);
  const double k_hi = p->k0 + p->k1 * (p->p_max - p->p_atm);
  if (k_lo <= 0 || k_hi <= 0)
    return arm_fail(err, "stiffness.k1",
                    "stiffness.k1: %g makes the actuator stiffness k0 + k1 (p - p_atm) <= 0 "
                    "inside [%g, %g] kPa", p->k1, p->p_min, p->p_max);
  /* a steady state is the command's only if the supply can reach every command */
  if (p->supply == ARM_SUPPLY_VALVE && p->supply_pressure < p->p_max)
    return arm_fail(err, "supply_pressure",
                    "supply_pressure: %g kPa is below p_max %g kPa: under supply valve the regulators "
                    "could not fill a chamber to the working range's top", p->supply_pressure, p->p_max);
  if (p->nsections < 1 || p->nsections > ARM_MAX_SECTIONS)
    return arm_fail(err, "sections", "sections: %d is outside 1..%d", p->nsections, ARM_MAX_SECTIONS);
  for (int j = 0; j < p->nsections; j++)
    if (resolve_section(p, j, planar, err)) return -1;
  /* the chambers' volume per length from the bore when not given, if the sections share
   * one (else 0 stays: each section's own, model/supply.c) */
  if (!(p->chamber_volume_per_length > 0)) {
    int same = 1;
    for (int j = 1; j < p->nsections; j++) same &= p->sections[j].sleeve_diameter == p->sections[0].sleeve_diameter;
    const double D = p->sections[0].sleeve_diameter;
    p->chamber_volume_per_length = same ? M_PI * D * D / 4 : 0;
  }
  const int total = arm_params_modules_total(p), nq = arm_params_coordinates(p);
  if (total > ARM_MAX_MODULES || nq > ARM_MAX_Q)
    return arm_fail(err, "sections", "sections: %d modules, %d coordinates in all, at most %d and %d",
                    total, nq, ARM_MAX_MODULES, ARM_MAX_Q);
  return arm_loads_check(p, p->loads, p->nloads, "loads", err);
}

int arm_loads_check(const ArmParams *p, const ArmLoad *loads, int n, const char *field, ArmError *err) {
  if (n < 0 || n > ARM_MAX_LOADS)
    return arm_fail(err, field, "%s: %d given, at most %d", field, n, ARM_MAX_LOADS);
  const int total = arm_params_modules_total(p);
  static const char *const comp[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  for (int i = 0; i < n; i++) {
    const ArmLoad *l = &loads[i];
    char at[48]; /* the document's loads[i], a CLI option's own name, or by its module */
    if (field[0] == '-') snprintf(at, sizeof at, "%s", field);
    else if (field[0] == '@' && l->module) snprintf(at, sizeof at, "the load at module %d", l->module);
    else if (field[0] == '@') snprintf(at, sizeof at, "the load at the tip");
    else snprintf(at, sizeof at, "%s[%d]", field, i + 1);
    if (l->module < 0 || l->module > total)
      return arm_fail(err, field, "%s: module %d is outside 1..%d (or tip)", at, l->module, total);
    for (int c = 0; c < 6; c++) {
      const double v = c < 3 ? l->force[c] : l->torque[c - 3], lim = c < 3 ? 1e4 : 1e3;
      if (!(fabs(v) <= lim))
        return arm_fail(err, field, "%s: %s = %g is outside [-%g, %g] %s", at, comp[c], v, lim, lim, c < 3 ? "N" : "N m");
      /* the planar arm moves in its x-z plane: a force along y or a torque about x or z
       * would move it out of the plane the model holds it in */
      if (p->arm == ARM_ARM_PLANAR && v != 0 && (c == 1 || c == 3 || c == 5))
        return arm_fail(err, field, "%s: %s = %g is out of the planar arm's x-z plane (it must be 0; "
                        "a spatial arm, --arm section, takes it)", at, comp[c], v);
    }
  }
  return 0;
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
                  k->kind == ARM_KEY_VEC ? " each, 3 values"
                  : k->kind != ARM_KEY_LIST ? ""
                  : k->count < 0 ? " each, A values" : " each, N values");
  }
}

static size_t describe_rows(const ArmParamKey *keys, int nkeys, const char *prefix, char *out,
                            size_t out_sz, int markdown) {
  size_t n = 0;
  for (int i = 0; i < nkeys && n < out_sz; i++) {
    const ArmParamKey *k = &keys[i];
    char range[160], key[64];
    range_text(k, range, sizeof range);
    snprintf(key, sizeof key, "%s%s", prefix, k->key);
    if (markdown)
      n += (size_t)snprintf(out + n, out_sz - n, "| `%s` | %s | %s | %s | %s |\n", key, k->unit,
                            range, k->default_text, k->meaning);
    else
      n += (size_t)snprintf(out + n, out_sz - n, "  %-16s %-12s %-26s %s\n", key, k->unit, range,
                            k->meaning);
  }
  return n < out_sz ? n : out_sz;
}

void arm_params_describe(char *out, size_t out_sz, int markdown) {
  size_t n = 0;
  if (markdown)
    n += (size_t)snprintf(out + n, out_sz - n, "| key | unit | allowed | default | meaning |\n"
                                               "|---|---|---|---|---|\n");
  n += describe_rows(arm_param_keys, arm_param_nkeys, "", out + n, out_sz - n, markdown);
  if (n < out_sz)
    describe_rows(arm_section_keys, arm_section_nkeys, "sections[].", out + n, out_sz - n, markdown);
}
