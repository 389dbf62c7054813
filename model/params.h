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
 * --help` and docs/parameters.md's table are derived from that table.
 *
 * Pressures are absolute, in kPa, as in the paper's tables. Lengths in m, masses in kg.
 * Every function that can fail returns 0 on success and -1 on failure with an ArmError
 * (util.h) naming the field, the value and the allowed range. */
#ifndef ARM_PARAMS_H
#define ARM_PARAMS_H

#include <stddef.h>

#include "util.h"

/* An arm is a chain of 1..ARM_MAX_SECTIONS sections in series, each of A actuators
 * (2..ARM_MAX_ACTUATORS) around its centerline and N modules. */
#define ARM_MAX_MODULES 200            /* in all, and so in one section: the dense Newton
                                        * matrices grow as the square of the coordinates */
#define ARM_MAX_SECTION_MODULES ARM_MAX_MODULES
#define ARM_MAX_SECTIONS 8
#define ARM_MAX_ACTUATORS 4
#define ARM_MAX_PRESSURES (ARM_MAX_SECTIONS * ARM_MAX_ACTUATORS)
/* coordinates of any arm, 2 a module of a two-actuator section (its bend held in its
 * plane), 3 a module of a wider one (a section of 200 such: 600): the dense solvers'
 * size (linalg.h) */
#define ARM_MAX_Q (3 * ARM_MAX_MODULES)

typedef enum { ARM_KIN_PAPER, ARM_KIN_ARC } ArmKinematics;   /* eqs. 1-3 | constant-curvature arcs */
typedef enum { ARM_ACT_PAPER, ARM_ACT_WORK } ArmActuation;   /* eqs. 7-12 | pressure work, eq. 14 */
typedef enum { ARM_ROT_PAPER, ARM_ROT_ABS } ArmRotation;     /* eq. 4 as printed | absolute rod rate */

/* the bending dampers' default scale at bending_damping_ratio 1 (damping.h): the
 * followed pair's critical point, or the scale at which the slowest bend settles fastest */
typedef enum { ARM_BEND_CRITICAL, ARM_BEND_SETTLING } ArmBendRule;

/* How the commanded pressures reach the chambers: at once, or through each actuator's
 * proportional regulator and valve (ISO 6358 flow) into a chamber whose volume follows
 * its length (model/supply.h) */
typedef enum { ARM_SUPPLY_IDEAL, ARM_SUPPLY_VALVE } ArmSupply;

/* How a document names the arm. Every arm is a chain of sections (sections[]); the
 * planar one is the paper's section, one section of two actuators at 180 and 0 deg,
 * whose document names section 1's keys without the "sections" list (modules,
 * rest_length, rod_length = 2 actuator_radius, masses, ...) and gravity along +z. */
typedef enum { ARM_ARM_PLANAR, ARM_ARM_SECTION, ARM_ARM_OCTARM } ArmKind;

/* one section's keys (the section key table, arm_section_keys) */
typedef struct ArmSectionParams {
  int modules;                 /* N of this section, 1..ARM_MAX_SECTION_MODULES */
  double rest_length;          /* m, whole actuator */
  double sleeve_diameter;      /* D, m */
  int actuators;               /* A, 2..4 */
  double actuator_angles_deg[ARM_MAX_ACTUATORS]; /* psi_a, deg, around the centerline */
  double actuator_radius;      /* r, m, of the actuators' circle (the planar arm's l/2) */
  double masses[ARM_MAX_SECTION_MODULES];          /* kg, at module tips */
  double inertias[ARM_MAX_SECTION_MODULES];        /* kg m^2, I of each tip plate diag(I, I, 2I) */
  double damping[ARM_MAX_SECTION_MODULES];         /* N s/m per actuator spring */
  double damping_ratio;
  double bending_damping[ARM_MAX_SECTION_MODULES]; /* N m s/rad on each bend rate */
  double bending_damping_ratio;
  double contact_radius;       /* m, the tube around the centreline that touches; 0: r + D/2 */
  int contact_points;          /* sample points per module along its arc (0: 5) */
  int actuator_angles_deg_given, masses_given, inertias_given, damping_given, bending_damping_given;
  int actuator_angles_deg_n, masses_n, inertias_n, damping_n, bending_damping_n;
} ArmSectionParams;

/* A load on the arm: a force and a torque at a module's tip, constant in the base frame
 * or turning with the module's tip frame (a follower load). The document's `loads`
 * entries ({"module": K | "tip", "force": [...], "torque": [...], "frame": ...}). */
#define ARM_MAX_LOADS 16
typedef struct ArmLoad {
  int module;                  /* the module at whose tip it acts, 1..N over the whole
                                * arm (sections in turn); 0: the arm's tip */
  double force[3];             /* N */
  double torque[3];            /* N m */
  int local;                   /* 1: in the tip frame (turns with it), 0: the base frame */
} ArmLoad;

/* An obstacle fixed in the world (the document's `obstacles`), m, base frame */
#define ARM_MAX_OBSTACLES 16
typedef enum { ARM_OBST_PLANE, ARM_OBST_SPHERE, ARM_OBST_CAPSULE } ArmObstacleType;
typedef struct ArmObstacle {
  ArmObstacleType type;
  double a[3];                 /* plane: a point on it; sphere: the centre; capsule: one end */
  double b[3];                 /* plane: the unit normal, into the free side; capsule: the other end */
  double radius;               /* sphere, capsule */
} ArmObstacle;

/* A free rigid object (the document's `objects`): a sphere, or a capsule (a cylinder of
 * `length` between two hemispheres, its axis the body's z), of uniform density; its
 * initial pose in the base frame. It moves in 6 DOF under gravity, touching the arm and
 * the obstacles (not the other objects). */
#define ARM_MAX_OBJECTS 8
typedef enum { ARM_OBJ_SPHERE, ARM_OBJ_CAPSULE } ArmObjectType;
typedef struct ArmObject {
  ArmObjectType type;
  double mass;                 /* kg */
  double radius;               /* m */
  double length;               /* m, a capsule's axis between its end centres; a sphere's 0 */
  double position[3];          /* m, its centre at t = 0 */
  double orientation[4];       /* (qw, qx, qy, qz) at t = 0, normalised when read */
} ArmObject;

typedef struct ArmParams {
  char preset[16];             /* "paper" | "consistent" | "custom" (label only) */
  ArmKind arm;                 /* the document's form (above) */
  ArmKinematics kinematics;    /* the modules' map, every section's */
  ArmActuation actuation;
  ArmRotation rotation;
  double force_gain;           /* 1; F = gain * pi D^2/4 * (p - p_atm) */
  double k0;                   /* N/m, actuator stiffness at p_atm */
  double k1;                   /* N/m per kPa; k_act(p) = k0 + k1 (p - p_atm); module spring N k_act */
  double p_atm;                /* kPa absolute */
  double p_min, p_max;         /* kPa absolute, working range */
  ArmBendRule bending_rule;    /* the default: critical for the planar form, else settling */
  double gravity_vector[3];    /* m/s^2 in the base frame (0, 0, 9.81: hanging); the planar
                                * document's `gravity` is its z, x and y 0 */
  int gravity_vector_given, gravity_vector_n;
  /* a payload rigidly fixed to the arm's tip (the last module's tip plate) */
  double payload_mass;         /* kg */
  double payload_inertia[3];   /* kg m^2 about its centre, diagonal in the tip frame */
  double payload_offset;       /* m, its centre from the tip along the tip's z axis */
  int payload_inertia_given, payload_inertia_n;
  ArmLoad loads[ARM_MAX_LOADS];  /* constant loads (the document's `loads`) */
  int nloads;
  ArmObstacle obstacles[ARM_MAX_OBSTACLES];
  int nobstacles;
  ArmObject objects[ARM_MAX_OBJECTS];
  int nobjects;
  double contact_stiffness;    /* N/m, the penalty spring at each touching point */
  double contact_damping;      /* N s/m, its damper */
  double friction;             /* Coulomb's mu */
  double friction_velocity;    /* m/s, the slip speed over which friction is regularised */
  /* the pressure supply (model/supply.h) */
  ArmSupply supply;
  double valve_conductance;    /* m^3/(s Pa), ISO 6358's sonic conductance C in SI units
                                * (a datasheet's dm^3/(s bar) is 1e-8 of it) */
  double valve_critical_ratio; /* ISO 6358's b, the critical pressure ratio */
  double supply_pressure;      /* kPa absolute, upstream of the regulators */
  double chamber_volume_per_length; /* m^3/m of actuator length; 0: each section's bore
                                * pi D^2/4 (resolved to it when the sections share one) */
  double polytropic_index;     /* n: 1 isothermal .. 1.4 adiabatic */
  double regulator_gain;       /* 1/kPa: the valve's opening per kPa of pressure error,
                                * clamped to +/-1 (fully open to supply / to exhaust) */
  int nsections;               /* sections in series (the planar arm: 1) */
  ArmSectionParams sections[ARM_MAX_SECTIONS];
  int bending_damping_derived; /* set by arm_model_create: the lists hold their default */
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

/* which documents name a key: every arm's, the planar one's (section 1's keys there), or
 * the others' */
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
  const char *default_text; /* for docs/parameters.md and --help */
  const char *meaning;      /* one line */
  ArmKeyScope scope;
  int count;                /* VEC: how many values; section lists: 0 (one per module) */
  double scale;             /* the document's value is scale x the field (0: 1): rod_length */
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
/* Choose the arm's form: planar (one section of two actuators), or `sections` sections
 * (section: 1, octarm: 3 by default), each made like the first in force (the
 * prototype's actuator data, its modules, its ratios) with A = 3 actuators, its lists
 * derived. */
int arm_params_set_arm(ArmParams *p, ArmKind arm, int sections, ArmError *err);
/* How many sections: 1 for the planar and the section arm, 1..ARM_MAX_SECTIONS for
 * octarm; a new count makes them anew (arm_params_set_arm). */
int arm_params_set_sections(ArmParams *p, int sections, ArmError *err);
/* every section's modules at once (the CLI's --modules, the planar document's modules) */
void arm_params_set_section_modules(ArmParams *p, int modules);
const char *arm_kind_name(ArmKind a);
/* total modules, coordinates and pressures of the arm the parameters describe */
int arm_params_modules_total(const ArmParams *p);
int arm_params_coordinates(const ArmParams *p);
int arm_params_pressure_count(const ArmParams *p);
/* the table's row for a key, NULL if there is none */
const ArmParamKey *arm_param_key(const char *key);
/* the document's value of a NUM key (for calibrate), NAN for other kinds */
double arm_params_number(const ArmParams *p, const char *key);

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

/* Loads against the arm (`field`: "loads", a CLI option "--load", or "@": each named by
 * its module): a module in
 * 1..N or 0 (the tip), finite values within 1e4 N and 1e3 N m, and for the planar arm
 * nothing out of its x-z plane (fy, tx, tz 0). The one loads check. */
int arm_loads_check(const ArmParams *p, const ArmLoad *loads, int n, const char *field, ArmError *err);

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

/* The key table as text: a Markdown table (docs/parameters.md's) or --help's lines. */
void arm_params_describe(char *out, size_t out_sz, int markdown);

#endif
