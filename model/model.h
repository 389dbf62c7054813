/* armsim's model: built from parameters, its data, its pressures and how users see it.
 *
 * The types are arm.h's and the algorithms over the chain chain.h's (included here):
 * arm_accel, arm_inverse_dynamics, arm_static_residual, arm_mass, the energies. This
 * file turns resolved parameters into the chain (sections of modules, their bodies,
 * the paper's switches as options of the chain: the straight module map, the rods'
 * armature, the pressure forces as loads) and builds the view: the names of the arm's
 * coordinates, pressures and readouts that every document, table and option uses.
 *
 * The paper's switches on the chain:
 *   kinematics paper  each module a straight segment along its base axis, its bend
 *                     lumped at the tip (joint.h's straight map)
 *   rotation paper    eq. 4's rod term 1/2 I_k sum_{j<=k} thetadot_j^2 as printed: no
 *                     plate inertia, an armature of sum_{k>=j} I_k on bend rate j
 *   actuation paper   eqs. 7-12: the pressure forces as loads on the bodies (chain.h)
 *
 * Nothing here allocates after arm_data_create. */
#ifndef ARM_MODEL_H
#define ARM_MODEL_H

#include "chain.h"

/* The constant model from parameters as they are: resolved here (arm_params_resolve),
 * with the bending dampers as p gives them (0 where not given). arm_model_create
 * (damping.h) is the usual entry point: it derives their default first. NULL with err
 * filled on bad parameters. Free with arm_model_free. */
ArmModel *arm_model_build(const ArmParams *p, ArmError *err);
void arm_model_free(ArmModel *m);

/* Data for one run: straight at rest length, at rest, every pressure p_atm. Freeing or
 * resetting it calls its release hook, so that the integrator above this file frees its
 * memory without model.c knowing it. */
ArmData *arm_data_create(const ArmModel *m);
void arm_data_free(ArmData *d);
void arm_data_reset(ArmData *d);   /* back to the straight rest state at t = 0 */
/* the straight arm at its rest lengths, q (nq) */
void arm_rest_state(const ArmModel *m, double *q);

/* Set the pressures (kPa absolute, the model's np values, named as the view names
 * them); they act from the data's current time on. Returns -1 with a message naming
 * the field and the range if outside [p_min, p_max], and changes nothing then. The
 * two-value form is for two pressures (the planar arm's p1, p2). */
int arm_data_set_pressures(ArmData *d, double p1_kpa, double p2_kpa, ArmError *err);
int arm_data_set_pressure_vector(ArmData *d, const double *p_kpa, int np, ArmError *err);
/* The loads in force from now on (n of them, the whole list; arm_loads_check's rules):
 * a step in the force, as a pressure step is. 0, or -1 with nothing changed. */
int arm_data_set_loads(ArmData *d, const ArmLoad *loads, int n, ArmError *err);
/* The obstacles in place from now on (the whole list, n <= ARM_MAX_OBSTACLES, each as
 * the document's parser leaves it: normals unit, radii > 0): a session's obstacle
 * moved. One the arm as it is now would be deeper inside than it was in the obstacle
 * it replaces (the same place in the list; a new one: inside at all) is refused (-1,
 * "obstacle K overlaps the arm by D mm (module M)") and nothing changes: an arm
 * pressing on a wall keeps the wall, and the wall may move away. */
int arm_data_set_obstacles(ArmData *d, const ArmObstacle *obstacles, int n, ArmError *err);
/* an object may start this far inside an obstacle (m): resting on it, its weight's
 * m g / k is far less; deeper is refused (arm_check_clear) */
#define ARM_OBJECT_SUNK_M 1e-3
/* The free objects' state at the start (ArmData.obj's layout, ARM_MAX_OBJECTS of room):
 * where the document places them, at rest */
void arm_object_start(const ArmModel *m, double *obj);
/* The free objects' poses now, 7 values each (centre x, y, z in m, base frame; the
 * orientation qw, qx, qy, qz, body to base) into pose; returns their count (m->nobj) */
int arm_object_poses(const ArmData *d, double *pose);
/* 0 when the arm at q touches no obstacle; else -1 naming the deepest ("obstacle 2
 * overlaps <what> by 3.1 mm (module 4)"): an initial state must be clear (the CLI's
 * commands check the straight rest state, or simulate's --q0; the server a session's) */
int arm_check_clear(const ArmModel *m, ArmData *d, const double *q, const char *what, ArmError *err);
/* the name of pressure i: "p1", "p2" (planar arm) or "p_J_A" (1-based section, actuator) */
void arm_pressure_name(const ArmModel *m, int i, char *out, size_t out_sz);
/* the name of command i: "p1_cmd", "p2_cmd" (planar arm) or "p_cmd_J_A" */
void arm_pressure_cmd_name(const ArmModel *m, int i, char *out, size_t out_sz);
/* The model's np pressures (kPa) against the working range: arm_params_check_pressures
 * with each named as above after `prefix` ("--pressures "), the name made only for the
 * one refused. */
int arm_check_pressure_vector(const ArmModel *m, const double *p, const char *prefix, ArmError *err);

/* --- the view: q as users see it (m->view.coord, m->view.ncoord values) --- */

/* q (nq) to the view's coordinates, a held one 0 */
void arm_q_to_view(const ArmModel *m, const double *q, double *view);
/* the view's coordinates (n values) to q; -1 naming `field` when n is not
 * m->view.ncoord or a held coordinate is not 0 */
int arm_q_from_view(const ArmModel *m, const double *view, int n, const char *field, double *q,
                    ArmError *err);

/* --- shapes and readouts: pure functions of (model, q) --- */

/* The paper's Fig. 3 parameters of each section, from the sum of its modules' bends:
 * theta = |sum b|, phi = atan2(sum by, sum bx), kappa = theta / s, s = sum s_i (exact when
 * the section bends in one plane); and the tip of its last module (m, base frame). */
typedef struct ArmSectionShape {
  double s;          /* m */
  double theta;      /* rad */
  double phi;        /* rad, direction of the bend from the section's base x axis */
  double kappa;      /* 1/m */
  double bend;       /* rad, sum bx: the bend in the section's x-z plane, signed */
  double shown_bend; /* rad, what labels and plots show: a two-actuator section's signed
                      * bend in its plane, a wider one's theta */
  double tip[3];     /* m */
} ArmSectionShape;
/* fills one per section; the arm's tip is the last section's */
void arm_section_shapes(const ArmModel *m, const double *q, ArmSectionShape *out);

/* The arm in its x-z plane (the planar arm's readouts): total arc length s (m), the sum
 * of the modules' bends in their x-z planes (rad), the tip's x and z (m). */
typedef struct ArmShape {
  double s;          /* m, sum of s_i */
  double theta;      /* rad, sum of bx_i */
  double tip[2];     /* m, (x, z) of the last module's tip */
} ArmShape;
ArmShape arm_shape(const ArmModel *m, const double *q);

/* the view's readouts (m->view.nread values, in the units their names say) */
void arm_readouts(const ArmModel *m, const double *q, double *out);

/* A point of module k (0-based) at fraction f in [0, 1] from its base, offset by (ox, oy)
 * m in its cross-section (the frame of the module at that point: actuator a sits at r
 * (cos psi_a, sin psi_a)), in the base frame: for drawing. base_P, base_R: the module's
 * base frame (arm_frames of module k - 1, or the origin). */
void arm_module_point(const ArmModel *m, const double *q, int k, const double *base_P,
                      const double *base_R, double f, double ox, double oy, double *out,
                      double *R_out);
/* The same at n offsets (ox[i], 0) of one cross-section, the module's map evaluated once:
 * out (3 n) holds what arm_module_point gives for each, bit for bit. */
void arm_module_points(const ArmModel *m, const double *q, int k, const double *base_P,
                       const double *base_R, double f, const double *ox, int n, double *out);

#endif
