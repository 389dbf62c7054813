/* armsim scene: what a frame shows, built from the model state without any GL call.
 *
 * World frame (m): X to the right of the image, Y up, Z toward the default camera. The
 * model's plane of bending is Z = 0 with model x -> X and model z (down, along gravity)
 * -> -Y, so the arm hangs from its clamp at the origin. Primitives are 3D throughout, so
 * the spatial section can add out-of-plane actuators without touching the renderer.
 *
 * Two steps, both allocation-free after creation: arm_scene_build (model state ->
 * primitives: tubes, spheres, boxes, cones), then arm_scene_add_world when the arm is in
 * a world (obstacles, free objects, contact forces -> more primitives, flat polygons and
 * legend entries), and arm_scene_tessellate (primitives -> lit triangles for any
 * backend). The camera's projection is here too, so tests can ask where a world point
 * lands on the image. */
#ifndef ARM_SCENE_H
#define ARM_SCENE_H

#include "model/model.h"

typedef struct ArmColor { float r, g, b, a; } ArmColor;

/* perceptual colour map (viridis) at u in [0, 1] */
ArmColor arm_colormap(double u);
/* the backdrop grid's colour (the overlay keeps clear of everything else) */
ArmColor arm_grid_color(void);

typedef enum { ARM_TAG_ACTUATOR1, ARM_TAG_ACTUATOR2, ARM_TAG_ROD, ARM_TAG_MASS, ARM_TAG_TIP,
               ARM_TAG_BASE, ARM_TAG_GRAVITY, ARM_TAG_GRID, ARM_TAG_ACTUATOR, ARM_TAG_PLATE,
               ARM_TAG_OBSTACLE, ARM_TAG_OBJECT, ARM_TAG_CONTACT } ArmTag;
/* "actuator1", ..., "grid", "obstacle", "object", "contact": the tag's name in the
 * scene's JSON form */
const char *arm_tag_name(ArmTag t);
/* 1 for what does not move with the state (the clamp, the gravity arrow, the grid): the
 * page receives it once per session, the rest with every state (obstacles too: a
 * session may move them) */
int arm_tag_is_static(ArmTag t);

typedef struct ArmTube {        /* a swept circle along points[first .. first + count) */
  int first, count;
  float radius;                 /* m */
  ArmColor color;
  ArmTag tag;
} ArmTube;

typedef struct ArmSphere { float center[3], radius; ArmColor color; ArmTag tag; } ArmSphere;
typedef struct ArmBox { float lo[3], hi[3]; ArmColor color; ArmTag tag; } ArmBox;
typedef struct ArmCone { float base[3], apex[3], radius; ArmColor color; ArmTag tag; } ArmCone;
/* a flat convex polygon through points[first .. first + count), seen from both sides;
 * color.a < 1 is translucent (a plane's patch: the arm behind it stays in sight) */
typedef struct ArmPolygon {
  int first, count;
  ArmColor color;
  ArmTag tag;
} ArmPolygon;
/* a point the camera's fit frames besides the arm (a near obstacle's or object's) */
typedef struct ArmFitPoint { float p[3], radius; } ArmFitPoint;   /* world, m */

/* A legend entry above the colour bar, only for what the frame shows: "contact force,
 * 0.1 N" (its swatch an arrow of the contact arrows' colour: arrow_m metres of it are a
 * force of force_n), "obstacle", "object" */
#define ARM_SCENE_MAX_LEGEND 4
typedef struct ArmLegendEntry {
  ArmTag tag;
  ArmColor color;
  char label[64];
  double force_n, arrow_m;      /* the contact entry's scale: force_n N drawn arrow_m m long */
  int shown, total;             /* the contact entry's: arrows drawn, contacts in all */
} ArmLegendEntry;

/* What the arm's world adds to a frame, a value (a caller may copy it into a job): the
 * obstacles in place now, the free objects at their poses now, and the contacts at the
 * state drawn. Model frame (m, N, base frame), as the model's. Obstacles and poses are
 * the data's, not the model's document's: a session may move them. */
#define ARM_SCENE_MAX_CONTACTS 128
typedef struct ArmSceneWorld {
  ArmObstacle obstacles[ARM_MAX_OBSTACLES];
  int nobstacles;
  ArmObject objects[ARM_MAX_OBJECTS];   /* type, radius, length; position and orientation
                                         * hold the pose now (arm_object_poses) */
  int nobjects;
  ArmContact contacts[ARM_SCENE_MAX_CONTACTS]; /* the first ones: x (m) and force (N, on
                                         * the arm) */
  int ncontacts;                        /* held, <= ARM_SCENE_MAX_CONTACTS */
  int contact_count;                    /* all of them (more than held: the first drawn) */
} ArmSceneWorld;

/* The world of data d at state q (qd NULL: at rest, a steady state's contacts: springs
 * alone) into w: d's obstacles, its objects' poses, arm_contacts. No allocation. */
void arm_scene_world_from_data(ArmSceneWorld *w, const ArmModel *m, ArmData *d, const double *q,
                               const double *qd);

typedef struct ArmSceneOptions {
  int points_per_module;        /* along each actuator per module (>= 2), default 12 */
  int tube_sides;               /* around each tube, default 12 */
  int grid;                     /* backdrop grid every 5 cm */
  int gravity_arrow;            /* drawn when the model has gravity */
} ArmSceneOptions;
void arm_scene_options_default(ArmSceneOptions *o);

typedef struct ArmScene {
  ArmSceneOptions opt;
  float (*points)[3];
  int npoints, cap_points;
  ArmTube *tubes;
  int ntubes, cap_tubes;
  ArmSphere *spheres;
  int nspheres, cap_spheres;
  ArmBox *boxes;
  int nboxes, cap_boxes;
  ArmCone *cones;
  int ncones, cap_cones;
  ArmPolygon *polygons;
  int npolygons, cap_polygons;
  ArmFitPoint *fit;             /* the world's points the fit frames (near obstacles, objects) */
  int nfit, cap_fit;
  ArmLegendEntry legend[ARM_SCENE_MAX_LEGEND]; /* the world's entries, none without one */
  int nlegend;
  double force_m_per_n;         /* m of contact arrow per N of force; 0: no contacts drawn */
  float tip[3];                 /* world position of the tip marker (in front of the planar
                                 * arm's tip; a spatial arm's: past it along its axis) */
  double p_min, p_max;          /* kPa, the colour map's range */
  ArmColor background;          /* what every backend clears to */
} ArmScene;

/* A scene with room for models of up to max_modules modules. */
ArmScene *arm_scene_create(int max_modules, const ArmSceneOptions *opt);
void arm_scene_free(ArmScene *s);

/* Fill the scene from state q at pressures (kPa, the model's np). -1 if the model has
 * more modules than the scene was made for. A spatial arm: each actuator of each
 * section as a tube along its own arc, coloured by its pressure, a plate at every
 * module tip (the section ends darker and wider), the clamp and the gravity arrow. */
int arm_scene_build(ArmScene *s, const ArmModel *m, const double *q, const double *p_kpa);

/* Add the world w to a scene arm_scene_build has filled (w NULL: nothing). Obstacles in a
 * sand colour, objects in blue. A plane is infinite: a square patch of it is drawn, 1.1 L
 * a side (L the arm's reach, 1.25 x its rest length), centred at the foot on the plane of
 * the middle of the hanging arm's reach, translucent and lined; spheres and capsules as
 * solids. An arm in its x-z plane (what its front view shows) gets their cross-sections
 * by that plane instead: a plane as a band 0.05 L wide on its solid side with its surface
 * as a line, spheres and capsules as their sections, each filled translucent and
 * outlined. Each contact as a magenta arrow of the force on the arm, its head on the
 * obstacle's surface where it pushes (tagged contact: the tessellation draws it over
 * everything), scaled so that the largest is at most 0.15 L long (force_m_per_n: 0.15 L
 * per the 1-2-5 step at or above the largest force), with a legend entry; obstacles and
 * objects get theirs. The fit frames the obstacles and objects within 1.1 L of the clamp
 * (a plane by its patch) and the arrows. -1 when the scene has no room (not for a world
 * within ArmSceneWorld's bounds). */
int arm_scene_add_world(ArmScene *s, const ArmModel *m, const ArmSceneWorld *w);

/* world point of a model point (x, y, z), m: (x, -z, y) */
void arm_world_from_model3(const double *xyz, float out[3]);

/* --- triangles --- */

typedef struct ArmVertex { float pos[3], normal[3], color[4]; } ArmVertex;

typedef struct ArmMesh {
  ArmVertex *v;                 /* 3 per triangle, counter-clockwise seen from outside */
  int nv, cap;
  int n_two_sided;              /* the first vertices are flat (grid): no back-face culling */
  int n_opaque;                 /* the vertices from here to n_overlay are the polygons:
                                 * two-sided, blended by their alpha over the solids */
  int n_overlay;                /* and from here on closed solids drawn over everything (the
                                 * contact arrows: nothing hides them) */
  ArmColor background;          /* the scene's */
} ArmMesh;

/* A mesh big enough for any scene of s (its capacities), allocated once. */
ArmMesh *arm_mesh_create(const ArmScene *s);
void arm_mesh_free(ArmMesh *m);
void arm_scene_tessellate(const ArmScene *s, ArmMesh *mesh);

/* --- camera --- */

typedef struct ArmCamera {
  double azimuth_deg;           /* about the world Y axis; 0 = front view of the plane */
  double elevation_deg;         /* above the plane's horizon */
  double distance_m;            /* from the target */
  double target[3];             /* m, world point at the image centre */
  double fov_deg;               /* vertical field of view */
  int width, height;            /* px */
  int fit_extent;               /* 1: a still frames the arm's current extent (arm_camera_fit,
                                 * its azimuth and elevation kept); the default of an arm
                                 * out of its plane */
  double eye[3];                /* derived */
  float view_proj[16];          /* derived, column major (GL) */
} ArmCamera;

/* Front view of the plane of bending with the whole working range in frame. */
void arm_camera_default(ArmCamera *c, int width, int height);
/* The default for model m: the planar view above, or for a spatial arm an oblique view
 * (azimuth 30, elevation 20 deg) framing the sphere it can reach, with fit_extent set
 * (a still frames the arm as it is: arm_render_fit) */
void arm_camera_for_model(ArmCamera *c, const ArmModel *m, int width, int height);
/* Aim c at the arm scene s shows (what moves: the actuators, plates and tip, not the
 * clamp, grid or gravity arrow; with a world, its contact arrows and fit points too): its target and distance chosen so that all of it lies
 * within 80% of the view's half-size, centred, at c's azimuth, elevation and field, as
 * the page's 3D view fits its camera (web/view3d.js). No allocation. */
void arm_camera_fit(ArmCamera *c, const ArmScene *s);
/* The same within box = {x0, y0, x1, y1} px of the frame (from its top left): the arm
 * centred there, within 80% of the box's half-size (what an overlay leaves free). */
void arm_camera_fit_box(ArmCamera *c, const ArmScene *s, const double *box);
/* Recompute eye and view_proj after changing the fields. */
void arm_camera_update(ArmCamera *c);
/* Pixel (column x from the left, row y from the top, continuous) where a world point
 * lands; returns 0, or -1 behind the camera. */
int arm_camera_project(const ArmCamera *c, const float world[3], double *px, double *py);

#endif
