/* armsim parameters: the definition of one arm section, before anything is derived.
 *
 * Usage, Box2D style: start from a preset (params_io.h), change what you need, then
 * validate.
 *
 *   ArmParams p;
 *   ArmError e;
 *   arm_params_preset(&p, "consistent", &e);
 *   arm_params_set(&p, "stiffness.k0", "300", &e);
 *   if (arm_params_resolve(&p, &e) != 0) { puts(e.message); ... }
 *
 * Every key of the parameter document is named once, in the key table of params.c
 * (arm_param_keys): its kind, its field here, its unit, its allowed range and what it
 * means. The setters, the range checks, the JSON document in and out, `armsim params
 * --help` and the README's table are derived from that table.
 *
 * Pressures are absolute, in kPa, as in the paper's tables. Lengths in m, masses in kg.
 * Every function that can fail returns 0 on success and -1 on failure with an ArmError
 * (util.h) naming the field, the value and the allowed range. */
#ifndef ARM_PARAMS_H
#define ARM_PARAMS_H

#include <stddef.h>

#include "util.h"

#define ARM_MAX_MODULES 200
/* the spatial arms: sections of (s, bx, by) modules, A actuators each */
#define ARM_MAX_SECTIONS 8
#define ARM_MAX_SECTION_MODULES 64
#define ARM_MAX_ACTUATORS 4
#define ARM_MAX_PRESSURES (ARM_MAX_SECTIONS * ARM_MAX_ACTUATORS)
/* coordinates of a spatial arm, 3 per module: the dense solvers' size (linalg.h) */
#define ARM_MAX_SPATIAL_MODULES 133
/* coordinates of any arm: 2 per planar module, 3 per spatial one */
#define ARM_MAX_Q (2 * ARM_MAX_MODULES)

typedef enum { ARM_KIN_PAPER, ARM_KIN_ARC } ArmKinematics;   /* eqs. 1-3 | constant-curvature arcs */
typedef enum { ARM_ACT_PAPER, ARM_ACT_WORK } ArmActuation;   /* eqs. 7-12 | pressure work, eq. 14 */
typedef enum { ARM_ROT_PAPER, ARM_ROT_ABS } ArmRotation;     /* eq. 4 as printed | absolute rod rate */

/* planar: the paper's section of two actuators, q = (s, theta) per module; section: one
 * spatial section; octarm: Octarm VI's sections in series (q = (s, bx, by) per module) */
typedef enum { ARM_ARM_PLANAR, ARM_ARM_SECTION, ARM_ARM_OCTARM } ArmKind;

/* one spatial section's keys (the section key table, arm_section_keys) */
typedef struct ArmSectionParams {
  int modules;                 /* N of this section, 1..ARM_MAX_SECTION_MODULES */
  double rest_length;          /* m, whole actuator */
  double sleeve_diameter;      /* D, m */
  int actuators;               /* A, 2..4 */
  double actuator_angles_deg[ARM_MAX_ACTUATORS]; /* psi_a, deg, around the centerline */
  double actuator_radius;      /* r, m, of the actuators' circle */
  double masses[ARM_MAX_SECTION_MODULES];          /* kg, at module tips */
  double inertias[ARM_MAX_SECTION_MODULES];        /* kg m^2, I of each tip plate diag(I, I, 2I) */
  double damping[ARM_MAX_SECTION_MODULES];         /* N s/m per actuator spring */
  double damping_ratio;
  double bending_damping[ARM_MAX_SECTION_MODULES]; /* N m s/rad on (bxdot, bydot) */
  double bending_damping_ratio;
  int actuator_angles_deg_given, masses_given, inertias_given, damping_given, bending_damping_given;
  int actuator_angles_deg_n, masses_n, inertias_n, damping_n, bending_damping_n;
} ArmSectionParams;

typedef struct ArmParams {
  char preset[16];             /* "paper" | "consistent" | "custom" (label only) */
  ArmKind arm;                 /* planar (the keys below) or spatial (sections[]) */
  int modules;                 /* N, 1..ARM_MAX_MODULES */
  ArmKinematics kinematics;
  ArmActuation actuation;
  ArmRotation rotation;
  double gravity;              /* m/s^2 along +z (hanging arm), 0 when off */
  double rest_length;          /* m, whole actuator; each module rests at rest_length/N */
  double rod_length;           /* l, m; the springs sit at +/- l/2 */
  double sleeve_diameter;      /* D, m; force F = gain * pi D^2/4 * (p - p_atm) */
  double force_gain;           /* 1 */
  double k0;                   /* N/m, actuator stiffness at p_atm */
  double k1;                   /* N/m per kPa; k_act(p) = k0 + k1 (p - p_atm); module spring N k_act */
  double masses[ARM_MAX_MODULES];   /* kg, lumped at module tips (N values) */
  double inertias[ARM_MAX_MODULES]; /* kg m^2, rod k (N values) */
  double damping[ARM_MAX_MODULES];  /* N s/m, per actuator spring of module k (N values) */
  double damping_ratio;        /* 1 = critical axial damping at p_atm; sets damping unless given */
  double bending_damping[ARM_MAX_MODULES]; /* N m s/rad, on module k's bend rate (N values) */
  double bending_damping_ratio; /* the straight arm's slowest bend's damping ratio; 1 = critical */
  double p_atm;                /* kPa absolute */
  double p_min, p_max;         /* kPa absolute, working range */
  double gravity_vector[3];    /* m/s^2 in the base frame, spatial arms (default 0, 0, 9.81) */
  int gravity_vector_given, gravity_vector_n;
  int nsections;               /* spatial arms: sections in series */
  ArmSectionParams sections[ARM_MAX_SECTIONS];
  /* which lists were given explicitly (the others are derived by arm_params_resolve),
   * and how many values each had */
  int masses_given, inertias_given, damping_given, bending_damping_given;
  int masses_n, inertias_n, damping_n, bending_damping_n;
  int bending_damping_derived; /* set by arm_model_create: the list holds its default */
} ArmParams;

/* --- the key table --- */

typedef enum {
  ARM_KEY_INT,     /* a whole number (modules) */
  ARM_KEY_NUM,     /* a finite number */
  ARM_KEY_LIST,    /* N finite numbers, one per module */
  ARM_KEY_ENUM,    /* one of `names`, stored as its index */
  ARM_KEY_NAME,    /* one of `names`, stored as the text (preset) */
  ARM_KEY_VEC      /* a fixed count of finite numbers (hi of count_offset's row: `count`) */
} ArmKeyKind;

/* which arms a key belongs to: the planar document's, the spatial's, or both */
typedef enum { ARM_SCOPE_ALL, ARM_SCOPE_PLANAR, ARM_SCOPE_SPATIAL } ArmKeyScope;

typedef struct ArmParamKey {
  const char *key;          /* document key, dotted when nested ("stiffness.k0") */
  ArmKeyKind kind;
  size_t offset;            /* of the value in ArmParams */
  size_t given_offset;      /* lists: the int saying it was given */
  size_t count_offset;      /* lists: the int holding how many values were given */
  const char *names;        /* enums and names: the allowed values, "paper|arc" */
  const char *unit;         /* "" when dimensionless */
  double lo, hi;            /* allowed range of the value (or of each list element) */
  int lo_open;              /* 1: lo itself is outside */
  const char *lo_key;       /* the lower bound is that key's value instead of lo */
  const char *default_text; /* for the README and --help */
  const char *meaning;      /* one line */
  ArmKeyScope scope;
  int count;                /* VEC: how many values; section lists: 0 (one per module) */
} ArmParamKey;

extern const ArmParamKey arm_param_keys[];
extern const int arm_param_nkeys;
/* the keys of one section object ("sections": [{...}, ...]), fields of ArmSectionParams;
 * `armsim --set` names them sections.J.KEY (J 1-based) */
extern const ArmParamKey arm_section_keys[];
extern const int arm_section_nkeys;
const ArmParamKey *arm_section_key(const char *key);
/* a section key's setter, as arm_params_set; j is 0-based */
int arm_params_set_section(ArmParams *p, int j, const char *key, const char *value, ArmError *err);
int arm_params_set_section_number(ArmParams *p, int j, const char *key, double v, ArmError *err);
int arm_params_set_section_list(ArmParams *p, int j, const char *key, const double *v, int n,
                                ArmError *err);
/* Choose the arm: planar, or `sections` spatial sections (section: 1, octarm: 3 by
 * default), each filled from the planar keys in force (the prototype's actuator data)
 * with `modules` modules and A = 3 actuators, its lists derived. */
int arm_params_set_arm(ArmParams *p, ArmKind arm, int sections, ArmError *err);
/* every section's modules at once (the CLI's --modules on a spatial arm) */
void arm_params_set_section_modules(ArmParams *p, int modules);
const char *arm_kind_name(ArmKind a);
/* total modules and pressures of the arm the parameters describe */
int arm_params_modules_total(const ArmParams *p);
int arm_params_pressure_count(const ArmParams *p);
/* the table's row for a key, NULL if there is none */
const ArmParamKey *arm_param_key(const char *key);
/* the number behind a NUM key (for calibrate), NULL for other kinds */
double *arm_params_number_field(ArmParams *p, const char *key);

/* Set one field from text: KEY is a document key, dotted for nested ones
 * ("stiffness.k0"); list values are comma-separated. Unknown keys are an error. */
int arm_params_set(ArmParams *p, const char *key, const char *value, ArmError *err);
/* Typed setters (the JSON loader's): a number (INT, NUM), a list, a name (ENUM, NAME). */
int arm_params_set_number(ArmParams *p, const char *key, double v, ArmError *err);
int arm_params_set_list(ArmParams *p, const char *key, const double *v, int n, ArmError *err);
int arm_params_set_name(ArmParams *p, const char *key, const char *v, ArmError *err);

/* Derive the lists that were not given (masses, inertias, damping) and check every
 * field against its range. Call after the last change, before arm_model_create. */
int arm_params_resolve(ArmParams *p, ArmError *err);

/* Pressures (kPa absolute) against the working range [p_min, p_max]; `names` are the
 * fields to name in the error ("p1", "p2" or "--p1", ...). The one pressure check. */
int arm_params_check_pressures(const ArmParams *p, const double *kpa, int n,
                               const char *const *names, ArmError *err);

/* The paper's mass rule: twice one actuator's 0.18 kg, split evenly, with 0.06 kg more
 * on the first and the last module (0.14, 0.08, 0.14 for N = 3). */
void arm_params_default_masses(int n, double *masses_kg);

const char *arm_kinematics_name(ArmKinematics k);
const char *arm_actuation_name(ArmActuation a);
const char *arm_rotation_name(ArmRotation r);
/* The section's default angles (deg): A = 2: 180, 0; 3: 90, 210, 330; 4: 90, 180, 270, 0 */
void arm_section_default_angles(int actuators, double *deg);

/* The key table as text: a Markdown table (README's) or --help's lines. */
void arm_params_describe(char *out, size_t out_sz, int markdown);

#endif
