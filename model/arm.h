/* armsim's model and data: the types every algorithm of model/ works on, and the
 * actuators' laws, defined once here, below every file that uses them.
 *
 * An arm is a chain of sections in series (1..8), each of A actuators (2, 3 or 4) on a
 * circle of radius r around its centerline and N modules. A module is a pair of
 * strut sets (the actuators' lengths L_a) ending in a rigid plate at its tip, where its
 * mass is lumped; its map (joint.h) takes its base frame to its tip frame. The paper's
 * planar arm is one section of two actuators at 180 and 0 deg: a two-actuator section's
 * modules bend in their x-z plane only, so they have two coordinates (s, b) and the
 * spatial ones three (s, bx, by). q runs section by section, module by module, in that
 * order; qd = dq/dt. The base frame has z along the unbent arm; gravity (0, 0, 9.81)
 * hangs the arm from its clamp at the origin.
 *
 * A constant ArmModel (parameters and everything derived from them) and a mutable
 * ArmData (state, pressures, integrator memory, scratch), as in MuJoCo's mjModel/mjData:
 * one model drives many data side by side (one per server session, one per thread).
 * Nothing allocates after arm_data_create. Users see the arm through the model's view
 * (ArmView): the names of its coordinates, pressures and readouts, built with it. */
#ifndef ARM_ARM_H
#define ARM_ARM_H

#include "params.h"

/* the modules' map (joint.h): a constant-curvature arc, or the paper's straight segment
 * along the module's base axis with its bend lumped at the tip (eqs. 1-3) */
typedef enum { ARM_MAP_ARC, ARM_MAP_STRAIGHT } ArmModuleMap;

typedef struct ArmSectionModel {
  int n, first;               /* its modules, and the first one's index in the arm */
  int actuators;              /* A */
  int planar;                 /* A = 2: its modules bend in their x-z plane, (s, b) each */
  int p0;                     /* its first pressure's index in the pressure vector */
  double radius;              /* m, r */
  double s0;                  /* m, module rest length */
  double area;                /* m^2, pi D^2 / 4 */
  double cos_psi[ARM_MAX_ACTUATORS], sin_psi[ARM_MAX_ACTUATORS];
  double contact_radius;      /* m, the tube around its centreline that touches */
  int contact_points;         /* sample points per module, at fractions 1/P, 2/P, .., 1 */
} ArmSectionModel;

/* --- the view: how documents, tables and options name the arm's values --- */

/* one coordinate as users see it */
typedef struct ArmCoordName {
  int q;                      /* its index in q; -1: a two-actuator section's by, held at 0 */
  char name[16];              /* "s2", "theta2" (planar arm) | "s_1_2", "bx_1_2", "by_1_2" */
  char rate[20];              /* "sdot2", "thetadot2" | "sdot_1_2", "bxdot_1_2", ... */
} ArmCoordName;

/* a readout of the arm's shape: a column of the trajectory table after the coordinates */
typedef enum {
  ARM_READ_S,                 /* m, a section's arc length */
  ARM_READ_BEND_DEG,          /* deg, a section's bend in its x-z plane, signed (sum of bx) */
  ARM_READ_KAPPA,             /* 1/m, a section's curvature */
  ARM_READ_PHI_DEG,           /* deg, the direction of a section's bend from its x axis */
  ARM_READ_TIP                /* m, a component (axis) of the arm's tip */
} ArmReadKind;

typedef struct ArmReadout {
  char name[16];              /* "s", "theta_deg", "tip_x" | "s_1", "kappa_1", "phi_deg_1" */
  ArmReadKind kind;
  int section;                /* 0-based, for the section readouts */
  int axis;                   /* 0, 1, 2 for ARM_READ_TIP */
} ArmReadout;

#define ARM_MAX_COORD_NAMES (3 * ARM_MAX_MODULES)
#define ARM_MAX_READOUTS (4 * ARM_MAX_SECTIONS + 3)

typedef struct ArmView {
  /* The names are made with the model (the one place that asks which form the document
   * has): the paper's planar section as the paper names it (pressures p1, p2,
   * coordinates s1..sN then theta1..thetaN, readouts s and theta_deg, the tip in its x-z
   * plane), every other arm by section and module. Everything that shows the arm reads
   * them, and never asks the arm's kind. */
  char stem[3][8];            /* a module's coordinates without their index: s, theta | s, bx, by */
  int nstem;
  int ncoord;
  ArmCoordName coord[ARM_MAX_COORD_NAMES];
  char pressure[ARM_MAX_PRESSURES][12]; /* "p1" | "p_J_A", J section, A actuator, 1-based */
  int ntip, tip_axis[3];               /* the tip's components shown: x, z | x, y, z */
  int nread;
  ArmReadout read[ARM_MAX_READOUTS];
} ArmView;

typedef struct ArmModel {
  ArmParams par;              /* resolved copy */
  ArmKind arm;                /* the form its document takes (the view's names follow it) */
  int n;                      /* modules, all sections' */
  int nq;                     /* coordinates */
  int np;                     /* pressures, the sections' actuators */
  int nsec;                   /* sections */
  int dim;                    /* 3: every section planar, so the arm moves in its x-z
                               * plane and the algorithms use planar vectors; else 6 */
  ArmModuleMap map;           /* kinematics: arc | paper (straight) */
  int follower;               /* actuation paper: the pressure forces act as loads on the
                               * bodies (eqs. 7-12); else through the actuators' lengths */
  ArmSectionModel sec[ARM_MAX_SECTIONS];
  unsigned char section_of[ARM_MAX_MODULES]; /* the section of module k */
  short qadr[ARM_MAX_MODULES];               /* module k's first coordinate in q */
  unsigned char nv[ARM_MAX_MODULES];         /* and its count: 2 (s, b) or 3 (s, bx, by) */
  double mass[ARM_MAX_MODULES];     /* kg, at module k's tip */
  double inertia[ARM_MAX_MODULES];  /* kg m^2, I of its tip plate diag(I, I, 2I); 0 under
                                     * rotation paper, whose rods are the armature below */
  double armature[ARM_MAX_MODULES]; /* kg m^2 on each bend rate of module k (rotation
                                     * paper: eq. 4's 1/2 I_k sum_{j<=k} thetadot_j^2 is
                                     * sum_{k>=j} I_k on thetadot_j^2); else 0 */
  double damp[ARM_MAX_MODULES];     /* N s/m per actuator strut */
  double bend_damp[ARM_MAX_MODULES]; /* N m s/rad on module k's bend rates */
  double gravity[3];          /* m/s^2 in the base frame */
  /* a payload rigidly fixed to the last module's tip: its mass, its centre at the tip
   * plus offset along the tip frame's z, its inertia about that centre diagonal in the
   * tip frame; payload: any of them nonzero (chain.c adds it to the last body) */
  double pay_mass, pay_offset, pay_inertia[3];
  int payload;
  int nobj;                   /* free objects (par.objects) */
  double obj_inertia[ARM_MAX_OBJECTS][3]; /* kg m^2, each one's principal moments about its
                               * centre, in its body frame (a capsule's axis its z) */
  int contact;                /* obstacles placed by the document: the tables have the
                               * contacts' columns (a data's own obstacles, if moved or
                               * placed later, are what the contact pass reads) */
  ArmView view;
} ArmModel;

/* the Newton matrix of the integrator's implicit steps: the chain's O(N) one (M plus
 * the modules' own spring and damper blocks, chain.h), or the dense reduced one with
 * every term by differences, O(N^3), exact, the reference; auto: dense up to
 * ARM_NEWTON_DENSE_MAX_Q coordinates (make bench: the two take the same steps at planar
 * N = 3 and 4; dense there keeps the small arms' trajectories what they were; from
 * N = 5 on the chain's is the faster) */
typedef enum { ARM_NEWTON_AUTO = 0, ARM_NEWTON_CHAIN = 1, ARM_NEWTON_DENSE = 2 } ArmNewton;
#define ARM_NEWTON_DENSE_MAX_Q 8

#define ARM_OBJ_STATE 13

typedef struct ArmData {
  const ArmModel *m;
  double t;                   /* s */
  double *q, *qd;             /* nq each */
  double p[ARM_MAX_PRESSURES]; /* kPa absolute, the pressures in the chambers now (np):
                               * what the forces use; under supply ideal the commanded */
  double p_cmd[ARM_MAX_PRESSURES]; /* kPa absolute, the commanded pressures (np): what
                               * arm_data_set_pressure_vector sets; under supply valve the
                               * regulators drive p toward them */
  ArmLoad loads[ARM_MAX_LOADS]; /* the loads in force now (the model's document's, or
                               * arm_data_set_loads'); module 0 is the tip */
  int nloads;
  /* the free objects' state, ARM_OBJ_STATE values each: centre x, y, z (m), orientation
   * qw, qx, qy, qz (body to base frame), velocity (m/s) and angular velocity (rad/s),
   * both in the base frame */
  double obj[ARM_MAX_OBJECTS * ARM_OBJ_STATE];
  const double *obj_state;    /* the state the contact pass reads: obj, or the integrator's */
  int hold_objects;           /* 1: the objects stay where they are (a steady state's) */
  int hold_arm;               /* 1: the arm stays where it is and only the chambers fill
                               * (supply valve): a blocked actuator */
  double *obj_wrench;         /* scratch: the contacts' force and moment about each
                               * object's centre (N, N m, base frame; 6 each) */
  double *contact_power;      /* when set (the integrator's right-hand side), the contact
                               * passes add the power their dampers and friction take, W */
  double dissipated;          /* J, the energy every damper, the contacts' dampers and
                               * friction have taken since t = 0 (the integrator's sum) */
  ArmObstacle obstacles[ARM_MAX_OBSTACLES]; /* the obstacles in place now (the model's
                               * document's, or arm_data_set_obstacles') */
  int nobstacles;
  int pressures_changed;      /* the pressures or loads stepped: the integrator must
                               * restart at t */
  /* solver health */
  long steps;                 /* integrator steps taken since the last (re)start */
  int failed;                 /* the last integration failed; reset to clear */
  char error[ARM_ERR_SZ];     /* the last solver error, "" if none */
  void *solver;               /* integrator memory (sundials.c), NULL until first use */
  void (*release)(struct ArmData *d); /* frees `solver`; set by whoever allocates it */
  double rtol, atol;          /* integrator tolerances */
  ArmNewton newton;           /* the implicit steps' Newton matrix (default auto) */
  int profile;                /* 1: the integrator times its parts (arm_integrator_stats);
                               * two clock reads a call, for benchmarks */
  /* when set, called after each of the integrator's steps with its time (s), size (s)
   * and the local error estimate of each state component (2 nq: q then qd) in units of
   * its error weight (1 = the tolerance): where the steps go (make bench) */
  void (*on_step)(const struct ArmData *d, double t, double h, const double *werr, void *ctx);
  void *on_step_ctx;
  /* scratch, allocated once */
  double *mass_matrix;        /* nq x nq, row major */
  double *force;              /* nq */
  double *work;               /* 4 nq */
  void *bodies;               /* the chain's per-module scratch (chain.h) */
  void *block;                /* the one allocation behind all arrays above */
} ArmData;

/* --- the actuators' laws --- */

/* F = gain pi D^2/4 (p - p_atm), N, for an absolute pressure in kPa and the sleeve's
 * cross-section (m^2) */
static inline double arm_law_force(const ArmParams *par, double area_m2, double p_kpa) {
  return par->force_gain * area_m2 * (p_kpa - par->p_atm) * 1e3; /* kPa -> Pa */
}

/* k_act(p) = k0 + k1 (p - p_atm), N/m; a module of a section of N modules has a spring
 * of N k_act per actuator */
static inline double arm_law_stiffness(const ArmParams *par, double p_kpa) {
  return par->k0 + par->k1 * (p_kpa - par->p_atm);
}

#endif
