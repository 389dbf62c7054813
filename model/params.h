/* armsim parameters: the definition of one arm section, before anything is derived.
 *
 * Usage, Box2D style: start from a preset, change what you need, then validate.
 *
 *   ArmParams p;
 *   arm_params_preset(&p, "consistent", err, sizeof err);
 *   arm_params_set(&p, "stiffness.k0", "300", err, sizeof err);
 *   if (arm_params_resolve(&p, err, sizeof err) != 0) { ... }
 *
 * Pressures are absolute, in kPa, as in the paper's tables. Lengths in m, masses in kg.
 * Every function that can fail returns 0 on success and -1 on failure, with a one-line
 * message in err that names the field, the value and the allowed range. */
#ifndef ARM_PARAMS_H
#define ARM_PARAMS_H

#define ARM_MAX_MODULES 200
#define ARM_ERR_SZ 256

/* Fill err (err_sz bytes) like snprintf and return -1: `return arm_errorf(err, sz, ...)`. */
int arm_errorf(char *err, int err_sz, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

typedef enum { ARM_KIN_PAPER, ARM_KIN_ARC } ArmKinematics;   /* eqs. 1-3 | constant-curvature arcs */
typedef enum { ARM_ACT_PAPER, ARM_ACT_WORK } ArmActuation;   /* eqs. 7-12 | pressure work, eq. 14 */
typedef enum { ARM_ROT_PAPER, ARM_ROT_ABS } ArmRotation;     /* eq. 4 as printed | absolute rod rate */

typedef struct ArmParams {
  char preset[16];             /* "paper" | "consistent" | "custom" (label only) */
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
  double p_atm;                /* kPa absolute */
  double p_min, p_max;         /* kPa absolute, working range */
  /* which lists were given explicitly (the others are derived by arm_params_resolve) */
  int masses_given, inertias_given, damping_given;
  int n_masses, n_inertias, n_damping; /* lengths of the given lists */
} ArmParams;

/* Table I defaults with the preset's switches: "paper" (paper/paper/paper, N = 3) or
 * "consistent" (arc/work/abs), each overlaid with its shipped data/params/NAME.json. */
int arm_params_preset(ArmParams *p, const char *name, char *err, int err_sz);

/* Set one field from text: KEY is a document key, dotted for nested ones
 * ("stiffness.k0"); list values are comma-separated. Unknown keys are an error. */
int arm_params_set(ArmParams *p, const char *key, const char *value, char *err, int err_sz);

/* Derive the lists that were not given (masses, inertias, damping) and check every
 * field against its range. Call after the last change, before arm_model_create. */
int arm_params_resolve(ArmParams *p, char *err, int err_sz);

/* The paper's mass rule: twice one actuator's 0.18 kg, split evenly, with 0.06 kg more
 * on the first and the last module (0.14, 0.08, 0.14 for N = 3). */
void arm_params_default_masses(int n, double *masses_kg);

const char *arm_kinematics_name(ArmKinematics k);
const char *arm_actuation_name(ArmActuation a);
const char *arm_rotation_name(ArmRotation r);

/* Read a whole text file (at most max_bytes) into a malloc'd NUL-terminated buffer.
 * NULL with "WHAT: ..." in err if it cannot be opened or read, is larger, or holds a NUL
 * byte. */
char *arm_read_text_file(const char *what, const char *path, long max_bytes, char *err,
                         int err_sz);

/* Strict number parsing used by every text input: the whole string, finite. */
int arm_parse_double(const char *text, double *out);
int arm_parse_int(const char *text, int *out);
/* Comma-separated finite numbers, at most max: the count, or -(i + 1) if element i is
 * bad (or is one too many). */
int arm_parse_list(const char *text, double *out, int max);

#endif
