/* The room a scene keeps for a world (render/world.c fills it, scene.c allocates it):
 * private to the renderer. */
#ifndef ARM_RENDER_WORLD_H
#define ARM_RENDER_WORLD_H

#include "scene.h"

#define WORLD_SECTION_POINTS 64 /* around a sphere's or capsule's cross-section */
#define WORLD_PLANE_LINES 10    /* a patch's border and lines: 5 each way */
#define WORLD_SHAPES (ARM_MAX_OBSTACLES + ARM_MAX_OBJECTS)

/* points: the most a shape takes is a section's fill and closed outline (a plane's patch
 * and lines take 4 + 2 per line, a capsule's axis 2); two per arrow */
#define WORLD_SHAPE_POINTS (2 * WORLD_SECTION_POINTS + 1)
_Static_assert(WORLD_SHAPE_POINTS >= 4 + 2 * WORLD_PLANE_LINES, "a plane's points fit a shape's room");
#define WORLD_ROOM_POINTS (WORLD_SHAPES * WORLD_SHAPE_POINTS + 2 * ARM_SCENE_MAX_CONTACTS)
#define WORLD_ROOM_TUBES (WORLD_SHAPES * WORLD_PLANE_LINES + ARM_SCENE_MAX_CONTACTS)
#define WORLD_ROOM_SPHERES (2 * WORLD_SHAPES) /* a capsule's two ends */
#define WORLD_ROOM_CONES ARM_SCENE_MAX_CONTACTS
#define WORLD_ROOM_POLYGONS WORLD_SHAPES
#define WORLD_ROOM_FIT (4 * WORLD_SHAPES)

/* obstacles' and objects' spheres are larger than the arm's: finer (scene.c) */
#define WORLD_SPHERE_SLICES 32
#define WORLD_SPHERE_STACKS 16

/* the contact entry's label for an arrow of force_n N ("contact force on the arm, 0.1 N") */
void world_contact_label(const ArmLegendEntry *e, double force_n, char *out, size_t size);

/* the 1-2-5 step next to f > 0: above it (dir > 0) or below it */
double world_step(double f, int dir);

#endif
