/* Renderer: the scene without GL, PNG round trips, real OSMesa frames checked by their
 * meaning (symmetry, sides, the tip's pixel, settling; a world's obstacles, contact
 * arrows and legend entries) and against golden images. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "model/calibrate.h"
#include "model/params_io.h"
#include "model/report.h"
#include "model/analysis.h"
#include "model/equilibrium.h"
#include "model/model.h"
#include "render/png.h"
#include "render/render.h"

#define W 160
#define H 120

static ArmModel *model(const char *preset, int gravity) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, preset, &err);
  if (!gravity) p.gravity_vector[2] = 0;
  arm_params_resolve(&p, &err);
  return arm_model_create(&p, &err);
}

static void steady(const ArmModel *m, double p1, double p2, double *q) {
  ArmData *d = arm_data_create(m);
  ArmEquilibrium info;
  ArmError err = {0};
  arm_equilibrium(m, d, (const double[]){p1, p2}, NULL, q, &info, &err);
  arm_data_free(d);
}

/* one shared renderer: a GL context per test would only cost time */
static ArmRenderer *renderer(void) {
  static ArmRenderer *r = NULL;
  ArmError err = {0};
  if (!r && !(r = arm_renderer_create(ARM_MAX_MODULES, &err)))
    fprintf(stderr, "  %s\n", err.message);
  return r;
}

static const uint8_t *frame(const ArmModel *m, const double *q, double p1, double p2,
                            const ArmCamera *cam, int samples) {
  ArmRenderer *r = renderer();
  ArmError err = {0};
  ArmFrameOptions fo = {samples, 0, NAN};
  if (!r || arm_render(r, m, q, (const double[]){p1, p2}, cam, &fo, &err)) {
    fprintf(stderr, "  render: %s\n", r ? err.message : "no renderer");
    return NULL;
  }
  return r->rgba;
}

/* pixels that belong to the arm: far from the background and the grid's greys */
static int arm_pixel(const uint8_t *p) {
  int mx = p[0] > p[1] ? (p[0] > p[2] ? p[0] : p[2]) : (p[1] > p[2] ? p[1] : p[2]);
  int mn = p[0] < p[1] ? (p[0] < p[2] ? p[0] : p[2]) : (p[1] < p[2] ? p[1] : p[2]);
  return mx - mn > 40 || mx < 120;
}
/* the tip marker's red, not the gravity arrow's orange (r / g ~ 2) */
static int tip_pixel(const uint8_t *p) { return p[0] > 120 && p[0] > 3 * p[1] && p[0] > 3 * p[2]; }

/* centroid of the pixels for which `is` holds, legend excluded; returns their count */
static int centroid(const uint8_t *img, int w, int h, int (*is)(const uint8_t *), double *cx,
                    double *cy) {
  int x0, y0, x1, y1, n = 0;
  arm_legend_rect(w, h, &x0, &y0, &x1, &y1);
  double sx = 0, sy = 0;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < x0 - 4; x++)
      if (is(img + 4 * (y * w + x))) {
        sx += x + 0.5;
        sy += y + 0.5;
        n++;
      }
  *cx = n ? sx / n : NAN;
  *cy = n ? sy / n : NAN;
  return n;
}

static void test_scene_without_gl(void) {
  ArmModel *m = model("consistent", 1);
  double q[6];
  steady(m, 300, 300, q);
  ArmScene *s = arm_scene_create(3, NULL);
  CHECK(arm_scene_build(s, m, q, (const double[]){300, 300}) == 0);
  /* two actuators, three rods, the gravity arrow's shaft */
  CHECK(s->ntubes == 2 + 3 + 1 && s->tubes[0].tag == ARM_TAG_ACTUATOR1);
  const ArmTube *a = &s->tubes[0], *b = &s->tubes[1];
  CHECK(a->count == b->count && a->count == 3 * (s->opt.points_per_module - 1) + 1);
  /* equal pressures: the actuators mirror each other about x = 0, same colour */
  for (int i = 0; i < a->count; i++) {
    CHECK_NEAR(s->points[a->first + i][0], -s->points[b->first + i][0], 1e-6);
    CHECK_NEAR(s->points[a->first + i][1], s->points[b->first + i][1], 1e-6);
  }
  /* both of the sleeve's radius D/2, coloured by their pressure on the map, all channels */
  CHECK(a->radius == (float)(0.0127 / 2) && b->radius == (float)(0.0127 / 2));
  const ArmColor c300 = arm_colormap((300 - 101.325) / (448.15 - 101.325));
  CHECK(a->color.r == c300.r && a->color.g == c300.g && a->color.b == c300.b && a->color.a == 1);
  CHECK(b->color.r == c300.r && b->color.g == c300.g && b->color.b == c300.b && b->color.a == 1);
  /* the tip marker sits just past the model's tip along its axis (straight: down), by
   * its own radius, 0.6 D */
  ArmShape sh = arm_shape(m, q);
  const double rad = 0.6 * 0.0127;
  CHECK_NEAR(s->tip[0], sh.tip[0], 1e-6);
  CHECK_NEAR(s->tip[1], -sh.tip[1] - rad, 1e-6);
  CHECK_NEAR(s->spheres[s->nspheres - 1].radius, rad, 1e-7);
  /* tubes start at the clamp at +/- l/2 */
  CHECK_NEAR(s->points[a->first][0], -m->sec[0].radius, 1e-7);
  /* unequal pressures: each actuator its own colour */
  CHECK(arm_scene_build(s, m, q, (const double[]){448.15, 101.325}) == 0);
  ArmColor top = arm_colormap(1), bottom = arm_colormap(0);
  CHECK(s->tubes[0].color.r == top.r && s->tubes[0].color.g == top.g && s->tubes[0].color.b == top.b);
  CHECK(s->tubes[1].color.r == bottom.r && s->tubes[1].color.g == bottom.g && s->tubes[1].color.b == bottom.b);
  /* the gravity arrow points the way the arm hangs (model +z, world -Y): its cone's apex
   * below its base, its shaft above the cone, all on the arm's axis */
  CHECK(s->ncones == 1 && s->cones[0].tag == ARM_TAG_GRAVITY);
  const ArmCone *cone = &s->cones[0];
  CHECK(cone->apex[1] < cone->base[1] && cone->apex[0] == 0 && cone->base[0] == 0);
  const ArmTube *shaft = &s->tubes[s->ntubes - 1];
  CHECK(shaft->tag == ARM_TAG_GRAVITY && shaft->count == 2);
  CHECK(s->points[shaft->first][1] > s->points[shaft->first + 1][1] &&
        s->points[shaft->first + 1][1] >= cone->base[1] - 1e-6f);
  /* an arm in its plane: the grid behind it */
  int grid = 0;
  for (int i = 0; i < s->nboxes; i++) grid += s->boxes[i].tag == ARM_TAG_GRID;
  CHECK(grid > 10);
  /* no gravity, no arrow */
  ArmModel *m0 = model("consistent", 0);
  CHECK(arm_scene_build(s, m0, q, (const double[]){300, 300}) == 0 && s->ncones == 0);
  /* the mesh holds any scene the scene can hold */
  ArmMesh *mesh = arm_mesh_create(s);
  arm_scene_tessellate(s, mesh);
  CHECK(mesh->nv > 0 && mesh->nv % 3 == 0 && mesh->nv < mesh->cap);
  /* the colour map is viridis: matplotlib's table at 0, 1/4, 1/2, 3/4 and 1, within
   * 5/255 (the degree-6 fit's errors there are 0.0 to 4.4/255) */
  static const double viridis[5][4] = {{0.00, 0.267004, 0.004874, 0.329415},
                                       {0.25, 0.229739, 0.322361, 0.545706},
                                       {0.50, 0.127568, 0.566949, 0.550556},
                                       {0.75, 0.369214, 0.788888, 0.382914},
                                       {1.00, 0.993248, 0.906157, 0.143936}};
  for (int i = 0; i < 5; i++) {
    ArmColor c = arm_colormap(viridis[i][0]);
    CHECK_NEAR(c.r, viridis[i][1], 5.0 / 255);
    CHECK_NEAR(c.g, viridis[i][2], 5.0 / 255);
    CHECK_NEAR(c.b, viridis[i][3], 5.0 / 255);
  }
  arm_mesh_free(mesh);
  arm_scene_free(s);
  arm_model_free(m0);
  arm_model_free(m);
}

static void test_png_round_trip(void) {
  uint8_t img[37 * 23 * 4];
  for (int i = 0; i < 37 * 23; i++) {
    img[4 * i] = (uint8_t)(i * 7);
    img[4 * i + 1] = (uint8_t)(i * 13 + 5);
    img[4 * i + 2] = (uint8_t)(255 - i);
    img[4 * i + 3] = 255;
  }
  ArmError err = {0};
  for (int mode = 0; mode < 2; mode++) {
    ArmPngBuffer b = {0};
    CHECK(arm_png_encode(img, 37, 23, mode ? ARM_PNG_SMALL : ARM_PNG_FAST, &b, &err) == 0);
    uint8_t *out;
    int w, h;
    CHECK(arm_png_decode(b.data, b.len, &out, &w, &h, &err) == 0);
    CHECK(w == 37 && h == 23 && memcmp(out, img, sizeof img) == 0);
    free(out);
    /* truncated data is an error, not a crash */
    CHECK(arm_png_decode(b.data, b.len / 2, &out, &w, &h, &err) != 0);
    arm_png_buffer_free(&b);
  }
}

static void test_symmetric_state_renders_symmetric(void) {
  ArmModel *m = model("consistent", 1);
  double q[6];
  steady(m, 250, 250, q);
  ArmCamera cam;
  arm_camera_default(&cam, W, H);
  const uint8_t *img = frame(m, q, 250, 250, &cam, 1);
  CHECK(img);
  int x0, y0, x1, y1, off = 0, n = 0;
  arm_legend_rect(W, H, &x0, &y0, &x1, &y1);
  double sum = 0;
  const int margin = W - x0 + 4;  /* columns mirrored into the legend are left out */
  for (int y = 0; y < H; y++)
    for (int x = margin; x < W - margin; x++)
      for (int c = 0; c < 3; c++) {
        int d = abs(img[4 * (y * W + x) + c] - img[4 * (y * W + (W - 1 - x)) + c]);
        sum += d;
        off += d > 32;
        n++;
      }
  printf("  mirror: mean |diff| %.4f, %d of %d values off by > 32\n", sum / n, off, n);
  /* measured 0.003 (llvmpipe's rasterization is not exactly mirror-symmetric at pixel
   * centres): 0.03 is ten times it. Actuator 2 thicker by 30% gives 0.32. */
  CHECK(sum / n <= 0.03 && off <= 4);
  arm_model_free(m);
}

static void test_bend_side_and_tip_pixel(void) {
  ArmModel *m = model("consistent", 1);
  ArmCamera cam;
  arm_camera_default(&cam, 2 * W, 2 * H);  /* the tip marker spans a few pixels */
  double axis_x, axis_y;
  const float origin[3] = {0, -0.2f, 0};
  arm_camera_project(&cam, origin, &axis_x, &axis_y);
  CHECK_NEAR(axis_x, W, 1e-6);
  double prev_offset = 0;
  static const double cases[][2] = {{206.841, 103.421}, {344.735, 137.894}, {448.15, 101.325}};
  for (int k = 0; k < 3; k++) {
    for (int side = 0; side < 2; side++) {
      double p1 = cases[k][side], p2 = cases[k][1 - side], q[6], cx, cy, tx, ty;
      steady(m, p1, p2, q);
      const uint8_t *img = frame(m, q, p1, p2, &cam, 4);
      CHECK(img);
      CHECK(centroid(img, 2 * W, 2 * H, arm_pixel, &cx, &cy) > 50);
      if (getenv("ARMSIM_TEST_VERBOSE")) printf("  p1 %g p2 %g: arm centroid %+.2f px\n", p1, p2, cx - axis_x);
      /* p1 > p2 bends toward +x: the arm's pixels right of the axis */
      CHECK(side == 0 ? cx > axis_x + 0.5 : cx < axis_x - 0.5);
      /* the tip marker's pixels are where the camera projects the point just past the
       * model's tip along its axis (0.6 D, the marker's radius) */
      CHECK(centroid(img, 2 * W, 2 * H, tip_pixel, &tx, &ty) >= 3);
      ArmScene *s = renderer()->scene;
      double P[9], R[27], past[3], px, py;
      ArmData *d = arm_data_create(m);
      arm_frames(m, d, q, P, R);
      arm_data_free(d);
      for (int i = 0; i < 3; i++) past[i] = P[6 + i] + 0.6 * 0.0127 * R[18 + 3 * i + 2];
      float want[3];
      arm_world_from_model3(past, want);
      for (int i = 0; i < 3; i++) CHECK_NEAR(s->tip[i], want[i], 1e-6);
      arm_camera_project(&cam, want, &px, &py);
      CHECK_NEAR(tx, px, 1.0);
      CHECK_NEAR(ty, py, 1.0);
      /* a larger bend moves the tip pixel further from the axis */
      if (side == 0) {
        CHECK(tx - axis_x > prev_offset);
        prev_offset = tx - axis_x;
      }
    }
  }
  arm_model_free(m);
}

/* A spatial section: one actuator at p_max bends it away from that actuator, toward the
 * lower-pressure side. Seen from the front (image x = model x) and from the side (image
 * x = model -y), the arm's pixels lie on that side of the axis, and the tip marker's
 * pixels sit where the camera projects the model's tip */
static void test_spatial_bend_side(void) {
  ArmParams par;
  ArmError err = {0};
  arm_params_preset(&par, "consistent", &err);
  arm_params_set_arm(&par, ARM_ARM_SECTION, 1, &err);
  ArmModel *m = arm_model_create(&par, &err);
  CHECK(m && m->np == 3);
  ArmData *d = arm_data_create(m);
  for (int a = 0; a < 3; a++) {
    double p[3] = {101.325, 101.325, 101.325}, q[ARM_MAX_Q];
    p[a] = 448.15;
    ArmEquilibrium info;
    CHECK(arm_equilibrium(m, d, p, NULL, q, &info, &err) == 0);
    if (a == 0) { /* a spatial arm has no plane to put the backdrop grid behind */
      ArmScene *sc = arm_scene_create(m->n, NULL);
      CHECK(sc && arm_scene_build(sc, m, q, p) == 0);
      for (int i = 0; i < sc->nboxes; i++) CHECK(sc->boxes[i].tag != ARM_TAG_GRID);
      arm_scene_free(sc);
    }
    const double psi = m->par.sections[0].actuator_angles_deg[a] * M_PI / 180;
    /* the bend's direction in the model: away from actuator a */
    const double bx = -cos(psi), by = -sin(psi);
    for (int view = 0; view < 2; view++) {
      const double along = view ? -by : bx; /* the image's x component of the bend */
      if (fabs(along) < 0.5) continue;
      ArmCamera cam;
      arm_camera_for_model(&cam, m, 2 * W, 2 * H);
      cam.azimuth_deg = view ? 90 : 0;
      cam.elevation_deg = 0;
      arm_camera_update(&cam);
      double axis_x, axis_y, cx, cy, tx, ty, px, py;
      const float origin[3] = {0, -0.2f, 0};
      arm_camera_project(&cam, origin, &axis_x, &axis_y);
      ArmRenderer *r = renderer();
      ArmFrameOptions fo = {4, 0, NAN};
      CHECK(r && arm_render(r, m, q, p, &cam, &fo, &err) == 0);
      CHECK(centroid(r->rgba, 2 * W, 2 * H, arm_pixel, &cx, &cy) > 50);
      printf("  actuator %d at p_max, %s view: arm centroid %+.2f px (bend %+.2f)\n", a + 1,
             view ? "side" : "front", cx - axis_x, along);
      CHECK(along > 0 ? cx > axis_x + 0.5 : cx < axis_x - 0.5);
      CHECK(centroid(r->rgba, 2 * W, 2 * H, tip_pixel, &tx, &ty) >= 3);
      arm_camera_project(&cam, r->scene->tip, &px, &py);
      /* front views only: the light is fixed in the world and shades half the marker
       * seen from the side, which moves its red pixels' centroid ~3 px */
      if (!view) {
        CHECK_NEAR(tx, px, 1.0);
        CHECK_NEAR(ty, py, 1.0);
      }
      /* and the marker is the model's tip, one marker radius past it along the arm */
      ArmSectionShape sh[ARM_MAX_SECTIONS];
      arm_section_shapes(m, q, sh);
      float world[3];
      arm_world_from_model3(sh[0].tip, world);
      const ArmSphere *mk = &r->scene->spheres[r->scene->nspheres - 1];
      const double gap = hypot(hypot(r->scene->tip[0] - world[0], r->scene->tip[1] - world[1]), r->scene->tip[2] - world[2]);
      CHECK(mk->tag == ARM_TAG_TIP);
      CHECK_NEAR(gap, mk->radius, 1e-6);
    }
  }
  arm_data_free(d);
  arm_model_free(m);
}

static double frame_diff(const uint8_t *a, const uint8_t *b, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s += abs(a[i] - b[i]);
  return s / n;
}

static void test_step_response_frames_settle(void) {
  ArmModel *m = model("consistent", 0);
  ArmData *d = arm_data_create(m);
  ArmError err = {0};
  ArmCamera cam;
  arm_camera_default(&cam, W, H);
  /* the slowest bend decays at 0.06 1/s: 200 s leaves 1e-5 of it */
  static const double times[] = {0, 0.3, 200, 200.5};
  uint8_t *img[4];
  arm_data_set_pressures(d, 344.735, 137.894, &err);
  for (int k = 0; k < 4; k++) {
    CHECK(arm_integrate(d, times[k]) == 0);
    const uint8_t *f = frame(m, d->q, d->p[0], d->p[1], &cam, 1);
    CHECK(f);
    img[k] = malloc(W * H * 4);
    memcpy(img[k], f, W * H * 4);
  }
  double early = frame_diff(img[0], img[1], W * H * 4), late = frame_diff(img[2], img[3], W * H * 4);
  printf("  mean |diff|: first 0.3 s %.3f, 200 -> 200.5 s %.4f\n", early, late);
  CHECK(early > 0.5);
  CHECK(late < early / 20);
  for (int k = 0; k < 4; k++) free(img[k]);
  arm_data_free(d);
  arm_model_free(m);
}

/* A frame drawn over the previous one (only the solids' rectangle is redrawn) equals
 * the same frame drawn by a fresh context. */
static void test_partial_redraw_matches_full(void) {
  ArmModel *m = model("consistent", 0);
  double qa[6], qb[6];
  steady(m, 448.15, 101.325, qa);   /* a wide curl */
  steady(m, 120, 110, qb);          /* nearly straight */
  ArmCamera cam;
  arm_camera_default(&cam, W, H);
  CHECK(frame(m, qa, 448.15, 101.325, &cam, 4));
  const uint8_t *after = frame(m, qb, 120, 110, &cam, 4);
  CHECK(after);
  uint8_t *incremental = malloc(W * H * 4);
  memcpy(incremental, after, W * H * 4);
  ArmError err = {0};
  ArmRenderer *fresh = arm_renderer_create(3, &err);
  CHECK(fresh);
  ArmFrameOptions fo = {4, 0, NAN};
  CHECK(arm_render(fresh, m, qb, (const double[]){120, 110}, &cam, &fo, &err) == 0);
  int differ = 0;
  for (int i = 0; i < W * H * 4; i++) differ += incremental[i] != fresh->rgba[i];
  if (differ) fprintf(stderr, "  %d bytes differ\n", differ);
  CHECK(differ == 0);
  free(incremental);
  arm_renderer_free(fresh);
  arm_model_free(m);
}

/* --- golden images: tests/golden/NAME.png, 160 x 120, no labels ---
 * Rewrite them after an intended change of the picture with `make golden` (which runs
 * `test_armsim --write-golden`: it writes, and checks nothing). */
typedef struct {
  const char *name, *preset;
  int gravity;
  ArmKind arm;                  /* planar: p[0], p[1]; octarm: 9 pressures */
  double p[9], az, el, dist;    /* dist 0: the model's default camera */
} Golden;

#define ATM 101.325
static const Golden goldens[] = {
    {"rest", "consistent", 1, ARM_ARM_PLANAR, {101.325, 101.325}, 0, 0, 0},
    {"bend_front", "consistent", 1, ARM_ARM_PLANAR, {344.735, 137.894}, 0, 0, 0},
    {"curl_3d", "consistent", 0, ARM_ARM_PLANAR, {448.15, 101.325}, 35, 20, 1.3},
    {"paper_preset", "paper", 1, ARM_ARM_PLANAR, {206.841, 103.421}, 0, 0, 0},
    /* Octarm VI: at rest, its first section bent, and an S of its three sections */
    {"octarm_rest", "consistent", 1, ARM_ARM_OCTARM, {ATM, ATM, ATM, ATM, ATM, ATM, ATM, ATM, ATM}, 0, 0, 0},
    {"octarm_one", "consistent", 1, ARM_ARM_OCTARM, {448.15, ATM, ATM, ATM, ATM, ATM, ATM, ATM, ATM}, 0, 0, 0},
    {"octarm_s", "consistent", 0, ARM_ARM_OCTARM, {448.15, ATM, ATM, ATM, 448.15, 448.15, 448.15, ATM, ATM}, 0, 0, 0},
};
#define NGOLDEN (sizeof goldens / sizeof goldens[0])

static ArmModel *golden_model(const Golden *gd) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, gd->preset, &err);
  if (!gd->gravity) p.gravity_vector[2] = 0;
  if (gd->arm != ARM_ARM_PLANAR) arm_params_set_arm(&p, gd->arm, 3, &err);
  return arm_model_create(&p, &err);
}

static const uint8_t *golden_frame(const Golden *gd) {
  ArmModel *m = golden_model(gd);
  ArmData *d = arm_data_create(m);
  double q[ARM_MAX_Q];
  ArmEquilibrium info;
  ArmError err = {0};
  arm_equilibrium(m, d, gd->p, NULL, q, &info, &err);
  arm_data_free(d);
  ArmCamera cam;
  arm_camera_for_model(&cam, m, W, H);
  if (gd->dist > 0) {
    cam.azimuth_deg = gd->az;
    cam.elevation_deg = gd->el;
    cam.distance_m = gd->dist;
    arm_camera_update(&cam);
  }
  ArmRenderer *r = renderer();
  ArmFrameOptions fo = {4, 0, NAN};
  const uint8_t *img = r && arm_render(r, m, q, gd->p, &cam, &fo, &err) == 0 ? r->rgba : NULL;
  if (!img) fprintf(stderr, "  render: %s\n", r ? err.message : "no renderer");
  arm_model_free(m);
  return img;
}

/* --- the worlds of data/worlds/: a golden each, drawn as `armsim render --world FILE`
 * draws it (its own pressures' steady state, the contact one; the model's default camera,
 * fitted), without labels. To add a world: one line here, then `make golden` (and look
 * at tests/golden/world_NAME.png). A test fails while a world of data/worlds/ has none. */
typedef struct {
  const char *name;             /* tests/golden/NAME.png */
  const char *file;             /* in data/worlds/ */
  const char *pressures;        /* NULL: the world's own (p_atm where it names none); else
                                 * kPa, "p1,p2,...", for a golden of another state */
} WorldGolden;

static const WorldGolden world_goldens[] = {
    {"world_wall_planar", "wall_planar.json", NULL},
    {"world_wall_planar_pressed", "wall_planar.json", "300,101.325"},
    {"world_wall_octarm", "wall_octarm.json", NULL},
    {"world_table", "table.json", NULL},
    {"world_ball_planar", "ball_planar.json", NULL},
    {"world_wrap_octarm", "wrap_octarm.json", NULL},
};
#define NWORLD_GOLDEN (sizeof world_goldens / sizeof world_goldens[0])

/* a world set up as `render --world` sets it up: its model, data, pressures, the steady
 * state, the data's world there and the model's default camera (not yet fitted) */
typedef struct {
  ArmModel *m;
  ArmData *d;
  double p[ARM_MAX_PRESSURES];
  ArmSceneWorld world;
  ArmCamera cam;
} WorldFrame;

static void world_free(WorldFrame *f) {
  if (!f) return;
  arm_data_free(f->d);
  arm_model_free(f->m);
  free(f);
}

/* NULL (having said why) when the world does not load or its steady state fails */
static WorldFrame *world_setup(const char *file, const char *pressures, int w, int h) {
  WorldFrame *f = calloc(1, sizeof *f);
  ArmParams par;
  ArmWorld wd;
  ArmError err = {0};
  char path[256];
  snprintf(path, sizeof path, "data/worlds/%s", file);
  if (!f || arm_params_preset(&par, "consistent", &err) || arm_world_load_file(&par, path, &wd, &err) ||
      !(f->m = arm_model_create(&par, &err))) {
    fprintf(stderr, "  %s: %s\n", path, err.message);
    world_free(f);
    return NULL;
  }
  f->d = arm_data_create(f->m);
  for (int i = 0; i < f->m->np; i++) f->p[i] = wd.npressures ? wd.pressures[i] : f->m->par.p_atm;
  if (pressures && arm_parse_list(pressures, f->p, ARM_MAX_PRESSURES) != f->m->np) {
    fprintf(stderr, "  %s: pressures '%s': %d wanted\n", path, pressures, f->m->np);
    world_free(f);
    return NULL;
  }
  ArmEquilibrium info;
  if (arm_data_set_pressure_vector(f->d, f->p, f->m->np, &err) ||
      arm_equilibrium(f->m, f->d, f->p, NULL, f->d->q, &info, &err)) {
    fprintf(stderr, "  %s: %s\n", path, err.message);
    world_free(f);
    return NULL;
  }
  arm_scene_world_from_data(&f->world, f->m, f->d, f->d->q, NULL);
  arm_camera_for_model(&f->cam, f->m, w, h);
  return f;
}

/* the frame of f (its camera fitted first, as `render` fits it), with or without its world */
static const uint8_t *world_frame(WorldFrame *f, int with_world, int labels) {
  ArmRenderer *r = renderer();
  ArmError err = {0};
  ArmFrameOptions fo = {4, labels, NAN, with_world ? &f->world : NULL};
  if (!r || arm_render_fit(r, f->m, f->d->q, f->p, &f->cam, &fo, &err) ||
      arm_render(r, f->m, f->d->q, f->p, &f->cam, &fo, &err)) {
    fprintf(stderr, "  render: %s\n", r ? err.message : "no renderer");
    return NULL;
  }
  return r->rgba;
}

/* golden i: the arms' first, then the worlds'; its name */
static const uint8_t *golden_image(size_t i, const char **name) {
  if (i < NGOLDEN) {
    *name = goldens[i].name;
    return golden_frame(&goldens[i]);
  }
  const WorldGolden *g = &world_goldens[i - NGOLDEN];
  *name = g->name;
  WorldFrame *f = world_setup(g->file, g->pressures, W, H);
  const uint8_t *img = f ? world_frame(f, 1, 0) : NULL;
  world_free(f);
  return img;
}
#define NALL_GOLDEN (NGOLDEN + NWORLD_GOLDEN)

int harness_write_goldens(void) {
  ArmError err = {0};
  char path[256];
  for (size_t g = 0; g < NALL_GOLDEN; g++) {
    const char *name;
    const uint8_t *img = golden_image(g, &name);
    ArmPngBuffer b = {0};
    snprintf(path, sizeof path, "tests/golden/%s.png", name);
    if (!img || arm_png_encode(img, W, H, ARM_PNG_SMALL, &b, &err) ||
        arm_write_file_atomic("golden", path, b.data, b.len, &err)) {
      fprintf(stderr, "golden: %s: %s\n", path, img ? err.message : "render failed");
      arm_png_buffer_free(&b);
      return 1;
    }
    arm_png_buffer_free(&b);
    printf("golden: wrote %s\n", path);
  }
  printf("golden: %d images written, none checked; look at them, then run make test\n", (int)NALL_GOLDEN);
  return 0;
}

/* Each golden is compared in 8 x 8 tiles, channel by channel: the tile's mean must stay
 * within TILE_MEAN_TOL levels of the reference's (a colour shift), and the mean of the
 * per-pixel |difference| within TILE_ABS_TOL (a shape moved or flipped inside the tile,
 * which leaves its mean alone). Whole-image means hide what a small part of the picture
 * does (a missing gravity arrow is ~0.1% of the pixels); a tile of 64 pixels holds the
 * arrow's head, an actuator's width, a legend swatch. Antialiasing differences between
 * llvmpipe builds move edge pixels by a few levels, a few pixels a tile: measured 0 here
 * (the same build), and the limits leave 6 and 12 levels for another Mesa's rounding,
 * while a 10% colour shift of an actuator (~25 levels on its pixels), the arrow gone or
 * reversed, or a 10% change of the geometry (edges moved by a pixel or more along the
 * whole arm) exceed them. */
#define TILE 8
#define TILE_MEAN_TOL 6.0
#define TILE_ABS_TOL 12.0

static void test_golden_images(void) {
  ArmError err = {0};
  char path[256];
  for (size_t g = 0; g < NALL_GOLDEN; g++) {
    const char *name;
    const uint8_t *img = golden_image(g, &name);
    CHECK(img);
    snprintf(path, sizeof path, "tests/golden/%s.png", name);
    uint8_t *ref;
    int w, h;
    if (arm_png_read_file(path, &ref, &w, &h, &err)) {
      fprintf(stderr, "  %s (write it with `make golden`)\n", err.message);
      CHECK(0);
    }
    CHECK(w == W && h == H);
    double worst_mean = 0, worst_abs = 0, sum = 0;
    int bad = 0;
    for (int ty = 0; ty < H / TILE; ty++)
      for (int tx = 0; tx < W / TILE; tx++)
        for (int c = 0; c < 3; c++) {
          double d = 0, a = 0;
          for (int y = ty * TILE; y < (ty + 1) * TILE; y++)
            for (int x = tx * TILE; x < (tx + 1) * TILE; x++) {
              const int i = 4 * (y * W + x) + c;
              d += (double)img[i] - ref[i];
              a += abs(img[i] - ref[i]);
            }
          sum += a;
          d = fabs(d) / (TILE * TILE);
          a /= TILE * TILE;
          if (d > TILE_MEAN_TOL || a > TILE_ABS_TOL) {
            if (bad++ < 3)
              fprintf(stderr, "  %s: tile at (%d, %d) px, channel %c: mean off by %.1f, |diff| %.1f levels\n",
                      path, tx * TILE, ty * TILE, "rgb"[c], d, a);
          }
          worst_mean = fmax(worst_mean, d);
          worst_abs = fmax(worst_abs, a);
        }
    free(ref);
    if (getenv("ARMSIM_TEST_VERBOSE") || bad)
      printf("  %s: mean |diff| %.3f; worst tile: mean %.2f, |diff| %.2f levels; %d tiles over\n", path,
             sum / (3.0 * W * H), worst_mean, worst_abs, bad);
    CHECK(bad == 0);
  }
}

/* the binary: a PNG of the requested size, and sizes outside 16..4096 refused */
static void test_render_cli(void) {
  char path[64], args[256];
  snprintf(path, sizeof path, "/tmp/armsim_test_render.%d.png", (int)getpid());
  snprintf(args, sizeof args, "render --p1 206.841 --p2 103.421 --width 200 --height 150 --out %s", path);
  CHECK(harness_run(args) == 0);
  uint8_t *img;
  int w, h;
  ArmError err = {0};
  CHECK(arm_png_read_file(path, &img, &w, &h, &err) == 0);
  CHECK(w == 200 && h == 150);
  free(img);
  unlink(path);
  snprintf(args, sizeof args, "render --p1 206.841 --p2 103.421 --width 8 --out %s", path);
  CHECK(harness_run(args) == 2 && strstr(harness_err, "--width") && strstr(harness_err, "16"));
  CHECK(access(path, F_OK) != 0);
  snprintf(args, sizeof args, "render --p1 206.841 --p2 103.421 --height 5000 --out %s", path);
  CHECK(harness_run(args) == 2 && strstr(harness_err, "4096"));
  snprintf(args, sizeof args, "render --p1 206.841 --p2 103.421 --camera 0,95,1 --out %s", path);
  CHECK(harness_run(args) == 2 && strstr(harness_err, "elevation"));
  CHECK(harness_run("render --p1 206.841 --p2 103.421") == 2 && strstr(harness_err, "--out"));
  /* a step response frame at t, with labels (FreeType) */
  snprintf(args, sizeof args, "render --p1 300 --p2 120 --t 0.5 --out %s", path);
  CHECK(harness_run(args) == 0 && access(path, F_OK) == 0);
  unlink(path);
}

static void test_animate_and_plot_cli(void) {
  char dir[64], args[512], path[128];
  snprintf(dir, sizeof dir, "/tmp/armsim_test_anim.%d", (int)getpid());
  snprintf(args, sizeof args, "animate --p1 300 --p2 120 --t-end 0.2 --fps 20 --width 64 --height 48 --out %s", dir);
  CHECK(harness_run(args) == 0);
  for (int k = 0; k <= 4; k++) {
    snprintf(path, sizeof path, "%s/frame_%05d.png", dir, k);
    CHECK(access(path, F_OK) == 0);
    unlink(path);
  }
  snprintf(path, sizeof path, "%s/video.mp4", dir);
  unlink(path);
  rmdir(dir);
  static const char *plots[] = {"--p1 206.841 --p2 103.421 --t-end 2", "--validation", "--sweep --grid 4"};
  for (int k = 0; k < 3; k++) {
    snprintf(path, sizeof path, "/tmp/armsim_test_plot.%d.png", (int)getpid());
    snprintf(args, sizeof args, "plot %s --out %s", plots[k], path);
    CHECK(harness_run(args) == 0);
    uint8_t *img;
    int w, h;
    ArmError err = {0};
    CHECK(arm_png_read_file(path, &img, &w, &h, &err) == 0 && w > 400 && h > 400);
    free(img);
    unlink(path);
  }
  CHECK(harness_run("plot --validation --sweep --out /tmp/x.png") == 2);
}

/* The overlay's text keeps clear of the arm: an arm curled up into the top left corner,
 * where the text would go first, is drawn the same with its labels as without them
 * (the text moved to a corner the arm leaves free); the legend aside */
static void test_overlay_clear_of_the_arm(void) {
  ArmParams pp;
  ArmError perr = {0};
  arm_params_preset(&pp, "consistent", &perr);
  pp.gravity_vector[2] = 0;
  pp.k0 = 50; /* soft: curled 200 deg toward -x, its tip over the clamp's left */
  ArmModel *m = arm_model_create(&pp, &perr);
  CHECK(m);
  double q[6];
  steady(m, 101.325, 448.15, q);
  ArmRenderer *r = renderer();
  CHECK(r);
  ArmCamera cam;
  arm_camera_for_model(&cam, m, 640, 480);
  ArmError err = {0};
  const double p[2] = {101.325, 448.15};
  ArmFrameOptions bare = {1, 0, NAN}, text = {1, 1, NAN};
  static uint8_t without[640 * 480 * 4];
  CHECK(arm_render(r, m, q, p, &cam, &bare, &err) == 0);
  memcpy(without, r->rgba, sizeof without);
  CHECK(arm_render(r, m, q, p, &cam, &text, &err) == 0);
  int lx0, ly0, lx1, ly1, arm = 0, hidden = 0, top_left = 0;
  arm_legend_rect(640, 480, &lx0, &ly0, &lx1, &ly1);
  for (int y = 0; y < 480; y++)
    for (int x = 0; x < lx0 - 40; x++) {
      const uint8_t *a = without + 4 * (y * 640 + x), *b = r->rgba + 4 * (y * 640 + x);
      if (!arm_pixel(a)) continue;
      arm++;
      hidden += memcmp(a, b, 3) != 0;
      top_left += x < 200 && y < 100;
    }
  printf("  %d arm pixels, %d of them in the top left, %d under the text\n", arm, top_left, hidden);
  CHECK(top_left > 50); /* the case is the one it means to be: the arm is where text went */
  CHECK(hidden == 0);
  arm_model_free(m);
}


/* --- the arm in a world --- */

/* a plane's translucent sand over the background or the grid: light, warm, unsaturated
 * (not viridis' yellow end, whose red exceeds its blue by ~200) */
static int sand_pixel(const uint8_t *p) {
  return p[0] >= 170 && p[0] - p[2] >= 18 && p[0] - p[2] <= 70 && p[1] < p[0] && p[1] > p[2];
}
/* the contact arrows' magenta: not the tip's red (blue low, also at its anti-aliased
 * edge), nor the gravity arrow's orange (green high), nor viridis' dark purple end */
static int contact_pixel(const uint8_t *p) {
  return p[0] > 150 && p[1] < 90 && p[2] > 90 && p[2] > p[1] + 30 && p[2] < p[0] - 40;
}

/* how many pixels of img (w x h) in the box satisfy is */
static int count_in(const uint8_t *img, int w, int h, int x0, int y0, int x1, int y1, int (*is)(const uint8_t *)) {
  int n = 0;
  for (int y = y0 < 0 ? 0 : y0; y < y1 && y < h; y++)
    for (int x = x0 < 0 ? 0 : x0; x < x1 && x < w; x++) n += is(img + 4 * (y * w + x));
  return n;
}

static double dist3f(const float *a, const float *b) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* the arm's reach, as the world's drawing sizes things (1.25 x the rest length) */
static double reach(const ArmModel *m) {
  double L = 0;
  for (int j = 0; j < m->nsec; j++) L += 1.25 * m->sec[j].s0 * m->sec[j].n;
  return L;
}

/* The planar wall's scene, no GL: nothing of a world without one; with the wall pressed,
 * a band on its solid side with its surface at x = 0.05 m, every contact an arrow whose
 * head is on that surface and whose tail lies on the wall's side, as long as the force
 * at the scale, the largest within one 1-2-5 step, and the legend's entries (the
 * contact's only with contacts) */
static void test_world_scene_wall(void) {
  WorldFrame *f = world_setup("wall_planar.json", "300,101.325", W, H);
  CHECK(f && f->world.nobstacles == 1 && f->world.ncontacts > 0);
  ArmScene *s = arm_scene_create(f->m->n, NULL);
  CHECK(s && arm_scene_build(s, f->m, f->d->q, f->p) == 0 && arm_scene_add_world(s, f->m, NULL) == 0);
  CHECK(s->nlegend == 0 && s->npolygons == 0 && s->nfit == 0 && s->force_m_per_n == 0);
  const int arm_tubes = s->ntubes, arm_cones = s->ncones;
  CHECK(arm_scene_add_world(s, f->m, &f->world) == 0);
  const double L = reach(f->m), wall = 0.05;
  /* the band: in the arm's plane (world Z = 0), between the surface and 0.05 L inside */
  CHECK(s->npolygons == 1 && s->polygons[0].tag == ARM_TAG_OBSTACLE && s->polygons[0].color.a < 1);
  double xmin = INFINITY, xmax = -INFINITY;
  for (int k = 0; k < s->polygons[0].count; k++) {
    const float *x = s->points[s->polygons[0].first + k];
    CHECK(x[2] == 0);
    xmin = fmin(xmin, x[0]), xmax = fmax(xmax, x[0]);
  }
  CHECK_NEAR(xmin, wall, 1e-6);
  CHECK_NEAR(xmax, wall + 0.05 * L, 1e-6);
  /* the arrows: past the arm's own primitives, each a cone with or without a shaft */
  double largest = 0;
  for (int i = 0; i < f->world.ncontacts; i++) {
    const ArmContact *c = &f->world.contacts[i];
    largest = fmax(largest, sqrt(c->force[0] * c->force[0] + c->force[1] * c->force[1] + c->force[2] * c->force[2]));
  }
  CHECK(s->ncones - arm_cones == f->world.ncontacts);
  CHECK(s->force_m_per_n > 0);
  for (int i = 0; i < f->world.ncontacts; i++) {
    const ArmCone *k = &s->cones[arm_cones + i];
    const ArmContact *c = &f->world.contacts[i];
    CHECK(k->tag == ARM_TAG_CONTACT);
    CHECK_NEAR(k->apex[0], wall, 1e-5);          /* its head on the wall */
    CHECK(k->base[0] > k->apex[0]);               /* pushing the arm toward -x */
    const double F = sqrt(c->force[0] * c->force[0] + c->force[1] * c->force[1] + c->force[2] * c->force[2]);
    /* the whole arrow, tail (a shaft's first point) to head, is F at the scale */
    const ArmTube *shaft = NULL;
    for (int t = arm_tubes; t < s->ntubes; t++)
      if (s->tubes[t].tag == ARM_TAG_CONTACT && dist3f(s->points[s->tubes[t].first + 1], k->base) < 1e-6) shaft = &s->tubes[t];
    CHECK(shaft);
    CHECK_NEAR(dist3f(s->points[shaft->first], k->apex), F * s->force_m_per_n, 1e-6);
  }
  /* the scale: the largest arrow at most 0.15 L, more than 0.15 L / 2.5 */
  CHECK(largest * s->force_m_per_n <= 0.15 * L * (1 + 1e-9) && largest * s->force_m_per_n > 0.15 * L / 2.5);
  /* the legend: the contact entry first (its force the scale's step), then the obstacle */
  CHECK(s->nlegend == 2 && s->legend[0].tag == ARM_TAG_CONTACT && s->legend[1].tag == ARM_TAG_OBSTACLE);
  CHECK_NEAR(s->legend[0].force_n * s->force_m_per_n, s->legend[0].arrow_m, 1e-12);
  CHECK(strstr(s->legend[0].label, "contact force") && strstr(s->legend[0].label, " N"));
  /* the wall is near: the fit frames the band */
  CHECK(s->nfit == 4);
  /* clear of the wall (at rest): the obstacle's entry, no arrow, no contact entry */
  WorldFrame *clear = world_setup("wall_planar.json", NULL, W, H);
  CHECK(clear && clear->world.ncontacts == 0);
  CHECK(arm_scene_build(s, clear->m, clear->d->q, clear->p) == 0 && arm_scene_add_world(s, clear->m, &clear->world) == 0);
  CHECK(s->nlegend == 1 && s->legend[0].tag == ARM_TAG_OBSTACLE && s->force_m_per_n == 0);
  for (int i = 0; i < s->ncones; i++) CHECK(s->cones[i].tag != ARM_TAG_CONTACT);
  for (int i = 0; i < s->ntubes; i++) CHECK(s->tubes[i].tag != ARM_TAG_CONTACT);
  world_free(clear);
  arm_scene_free(s);
  world_free(f);
}

/* Spheres, capsules and planes, placed and free, no GL: a spatial arm gets solids where
 * they are (a capsule a tube between two spheres; a free capsule along its body's z at
 * its pose) and a plane's square patch on the plane, centred at the foot of the middle of
 * the arm's reach; the planar arm gets their sections by its plane (a sphere's of radius
 * sqrt(r^2 - y^2), a capsule's boundary r from its axis). What is far is drawn, not
 * framed. And the largest world the scene promises room for fits, mesh and all. */
static void test_world_scene_shapes(void) {
  ArmError err = {0};
  ArmSceneWorld *w = calloc(1, sizeof *w);
  CHECK(w);
  w->nobstacles = 4;
  w->obstacles[0] = (ArmObstacle){ARM_OBST_SPHERE, {0.2, 0.03, 0.3}, {0, 0, 0}, 0.05};
  w->obstacles[1] = (ArmObstacle){ARM_OBST_CAPSULE, {-0.2, 0, 0.2}, {-0.1, 0, 0.4}, 0.03};
  w->obstacles[2] = (ArmObstacle){ARM_OBST_PLANE, {0, 0, 0.5}, {0, 0, -1}, 0};
  w->obstacles[3] = (ArmObstacle){ARM_OBST_SPHERE, {20, 0, 0}, {0, 0, 0}, 0.5}; /* far */
  w->nobjects = 1;
  const double c = cos(M_PI / 8), sn = sin(M_PI / 8); /* 45 deg about model y */
  w->objects[0] = (ArmObject){ARM_OBJ_CAPSULE, 0.1, 0.02, 0.1, {0.1, 0, 0.1}, {c, 0, sn, 0}};
  /* a spatial section */
  ArmParams par;
  arm_params_preset(&par, "consistent", &err);
  arm_params_set_arm(&par, ARM_ARM_SECTION, 1, &err);
  ArmModel *m = arm_model_create(&par, &err);
  CHECK(m);
  double q[ARM_MAX_Q] = {0}, p[3] = {101.325, 101.325, 101.325};
  for (int k = 0; k < m->n; k++) q[m->qadr[k]] = m->sec[0].s0;
  ArmScene *s = arm_scene_create(m->n, NULL);
  CHECK(arm_scene_build(s, m, q, p) == 0);
  const int ns = s->nspheres;
  CHECK(arm_scene_add_world(s, m, w) == 0);
  float want[3];
  /* the sphere, the capsule's two ends, the far sphere, the object's two ends */
  CHECK(s->nspheres - ns == 1 + 2 + 1 + 2);
  arm_world_from_model3(w->obstacles[0].a, want);
  CHECK(dist3f(s->spheres[ns].center, want) < 1e-6 && s->spheres[ns].radius == 0.05f && s->spheres[ns].tag == ARM_TAG_OBSTACLE);
  arm_world_from_model3(w->obstacles[1].b, want);
  CHECK(dist3f(s->spheres[ns + 2].center, want) < 1e-6);
  const ArmSphere *o0 = &s->spheres[ns + 4], *o1 = &s->spheres[ns + 5];
  CHECK(o0->tag == ARM_TAG_OBJECT && o1->tag == ARM_TAG_OBJECT);
  /* the free capsule's ends: 5 cm either side of its centre along (sin 45, 0, cos 45) */
  arm_world_from_model3((const double[]){0.1 + 0.05 * M_SQRT1_2, 0, 0.1 + 0.05 * M_SQRT1_2}, want);
  CHECK(dist3f(o1->center, want) < 1e-6);
  /* the plane's patch: 4 corners on it (model z = 0.5, world Y = -0.5), 1.1 L a side,
   * centred below the middle of the reach (world X = Z = 0) */
  CHECK(s->npolygons == 1 && s->polygons[0].count == 4);
  const double L = reach(m);
  float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  for (int k = 0; k < 4; k++) {
    const float *x = s->points[s->polygons[0].first + k];
    CHECK_NEAR(x[1], -0.5, 1e-6);
    for (int i = 0; i < 3; i++) lo[i] = fminf(lo[i], x[i]), hi[i] = fmaxf(hi[i], x[i]);
  }
  CHECK_NEAR(hi[0] - lo[0], 1.1 * L, 1e-5);
  CHECK_NEAR(hi[2] - lo[2], 1.1 * L, 1e-5);
  CHECK_NEAR(hi[0] + lo[0], 0, 1e-5);
  CHECK_NEAR(hi[2] + lo[2], 0, 1e-5);
  /* framed: the sphere (1), the capsule's ends (2), the patch (4), the object (2); not the far sphere */
  CHECK(s->nfit == 1 + 2 + 4 + 2);
  for (int i = 0; i < s->nfit; i++) CHECK(s->fit[i].p[0] < 10);
  CHECK(s->nlegend == 2 && s->legend[0].tag == ARM_TAG_OBSTACLE && s->legend[1].tag == ARM_TAG_OBJECT);
  arm_scene_free(s);
  arm_model_free(m);
  /* the planar arm: sections in its plane */
  m = model("consistent", 1);
  s = arm_scene_create(m->n, NULL);
  double qp[6] = {0};
  for (int k = 0; k < m->n; k++) qp[m->qadr[k]] = m->sec[0].s0;
  CHECK(arm_scene_build(s, m, qp, (const double[]){101.325, 101.325}) == 0 && arm_scene_add_world(s, m, w) == 0);
  /* the sphere's, the capsule's, the plane's band, the object's (the far sphere misses
   * nothing: it is cut too, and drawn) */
  CHECK(s->npolygons == 5);
  const ArmPolygon *sph = &s->polygons[0], *cap = &s->polygons[1];
  const double rr = sqrt(0.05 * 0.05 - 0.03 * 0.03);
  for (int k = 0; k < sph->count; k++) {
    const float *x = s->points[sph->first + k];
    CHECK(x[2] == 0);
    CHECK_NEAR(hypot(x[0] - 0.2, -x[1] - 0.3), rr, 1e-6);
  }
  for (int k = 0; k < cap->count; k++) {
    const float *x = s->points[cap->first + k];
    /* the distance from the axis segment (model x, z) */
    const double ax = -0.2, az = 0.2, bx = -0.1, bz = 0.4, px = x[0], pz = -x[1];
    const double t = fmin(1, fmax(0, ((px - ax) * (bx - ax) + (pz - az) * (bz - az)) / ((bx - ax) * (bx - ax) + (bz - az) * (bz - az))));
    CHECK_NEAR(hypot(px - ax - t * (bx - ax), pz - az - t * (bz - az)), 0.03, 1e-6);
  }
  /* the plane z = 0.5 (solid below): a band from world Y = -0.5 down to -0.5 - 0.05 L */
  const ArmPolygon *band = &s->polygons[2];
  for (int k = 0; k < band->count; k++) {
    const float y = s->points[band->first + k][1];
    CHECK(fabs(y + 0.5) < 1e-6 || fabs(y + 0.5 + 0.05 * reach(m)) < 1e-6);
  }
  arm_scene_free(s);
  /* the largest world: every obstacle and object a capsule crossing the arm's plane, and
   * ARM_SCENE_MAX_CONTACTS contacts: room for all of it, in the scene and in the mesh */
  s = arm_scene_create(ARM_MAX_MODULES, NULL);
  w->nobstacles = ARM_MAX_OBSTACLES;
  w->nobjects = ARM_MAX_OBJECTS;
  for (int i = 0; i < ARM_MAX_OBSTACLES; i++)
    w->obstacles[i] = (ArmObstacle){i % 2 ? ARM_OBST_CAPSULE : ARM_OBST_PLANE, {0.1 * i, 0, 0.3}, {0.1 * i + 0.05, 0.01, 0.5}, 0.02};
  for (int i = 0; i < ARM_MAX_OBJECTS; i++) w->objects[i] = (ArmObject){ARM_OBJ_CAPSULE, 0.1, 0.02, 0.1, {0.1 * i, 0, 0.1}, {1, 0, 0, 0}};
  w->ncontacts = w->contact_count = ARM_SCENE_MAX_CONTACTS;
  for (int i = 0; i < ARM_SCENE_MAX_CONTACTS; i++)
    w->contacts[i] = (ArmContact){.module = 0, .x = {0.01, 0, 0.05}, .normal = {1, 0, 0}, .force = {1.0 + i, 0, 0}};
  for (int pass = 0; pass < 2; pass++) { /* the planar arm, then a spatial one */
    ArmModel *mm = m;
    if (pass) {
      arm_params_preset(&par, "consistent", &err);
      arm_params_set_arm(&par, ARM_ARM_OCTARM, 3, &err);
      mm = arm_model_create(&par, &err);
    }
    double qq[ARM_MAX_Q] = {0}, pp[ARM_MAX_PRESSURES];
    for (int k = 0; k < mm->n; k++) qq[mm->qadr[k]] = mm->sec[mm->section_of[k]].s0;
    for (int i = 0; i < mm->np; i++) pp[i] = 101.325;
    CHECK(arm_scene_build(s, mm, qq, pp) == 0 && arm_scene_add_world(s, mm, w) == 0);
    ArmMesh *mesh = arm_mesh_create(s);
    arm_scene_tessellate(s, mesh);
    CHECK(mesh->nv < mesh->cap && mesh->n_two_sided <= mesh->n_opaque && mesh->n_opaque <= mesh->n_overlay);
    CHECK(mesh->nv > mesh->n_overlay); /* the arrows */
    arm_mesh_free(mesh);
    if (pass) arm_model_free(mm);
  }
  arm_scene_free(s);
  arm_model_free(m);
  free(w);
}

/* The planar wall in pixels: its sand band lies between the wall's surface and 0.05 L
 * inside it, and nowhere else (but where the arm alone has such pixels: the gravity
 * arrow's and tip's anti-aliased edges); pressed, a magenta arrow on the wall's side of the tip,
 * ending at the wall, and the contact entry's arrow in the legend; clear, no magenta
 * anywhere; the obstacle's swatch only with the world */
static void test_world_wall_pixels(void) {
  const int w = 2 * W, h = 2 * H;
  static uint8_t pressed[2 * W * 2 * H * 4], alone[2 * W * 2 * H * 4];
  WorldFrame *f = world_setup("wall_planar.json", "300,101.325", w, h);
  CHECK(f);
  const uint8_t *img = world_frame(f, 0, 0);
  CHECK(img);
  memcpy(alone, img, sizeof alone);
  img = world_frame(f, 1, 0);
  CHECK(img);
  memcpy(pressed, img, sizeof pressed);
  const ArmScene *s = renderer()->scene;
  int lx0, ly0, lx1, ly1;
  arm_legend_rect(w, h, &lx0, &ly0, &lx1, &ly1);
  double wx, wy, bx, by;
  const double L = reach(f->m);
  arm_camera_project(&f->cam, (const float[]){0.05f, -0.2f, 0}, &wx, &wy);
  arm_camera_project(&f->cam, (const float[]){(float)(0.05 + 0.05 * L), -0.2f, 0}, &bx, &by);
  /* the band: sand within its columns (1 px of anti-aliasing either side), most of them */
  int in = 0, out = 0;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < lx0 - 4; x++) {
      if (!sand_pixel(pressed + 4 * (y * w + x))) continue;
      if (x + 0.5 >= wx - 1 && x + 0.5 <= bx + 1) in++;
      else out += !sand_pixel(alone + 4 * (y * w + x)); /* not the arm's own edges */
    }
  const int band_px = (int)((bx - wx) * h * 0.6); /* the band spans the frame's height and more */
  printf("  band %.1f..%.1f px: %d sand pixels in it (at least %d wanted), %d outside\n", wx, bx, in, band_px, out);
  CHECK(in > band_px && out == 0);
  /* the arrow: magenta between the wall and past it, at the contact's height */
  double cx = 0, cy = 0, ax, ay, tx, ty;
  int n = 0;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < lx0 - 4; x++)
      if (contact_pixel(pressed + 4 * (y * w + x))) cx += x + 0.5, cy += y + 0.5, n++;
  CHECK(n >= 8);
  cx /= n, cy /= n;
  const ArmCone *head = NULL;
  for (int i = 0; i < s->ncones; i++)
    if (s->cones[i].tag == ARM_TAG_CONTACT) head = &s->cones[i];
  CHECK(head);
  arm_camera_project(&f->cam, head->apex, &ax, &ay);
  arm_camera_project(&f->cam, s->tip, &tx, &ty);
  printf("  %d arrow pixels about (%.1f, %.1f) px; its head at (%.1f, %.1f), the wall at x %.1f, the tip at y %.1f\n", n, cx, cy, ax, ay, wx, ty);
  CHECK(cx > wx && fabs(cy - ay) < 3 && fabs(ay - ty) < 6);
  /* the legend: the contact's arrow in entry 0, the obstacle's swatch in entry 1 */
  int ex0, ey0, ex1, ey1;
  arm_legend_entry_rect(w, h, 0, &ex0, &ey0, &ex1, &ey1);
  CHECK(count_in(pressed, w, h, ex0, ey0, ex1, ey1, contact_pixel) >= 10);
  arm_legend_entry_rect(w, h, 1, &ex0, &ey0, &ex1, &ey1);
  const uint8_t *sw = pressed + 4 * ((ey0 + ey1) / 2 * w + ex1 - 2);
  const ArmColor sand = s->legend[1].color;
  CHECK(s->legend[1].tag == ARM_TAG_OBSTACLE && abs(sw[0] - (int)(sand.r * 255 + 0.5f)) <= 1 &&
        abs(sw[1] - (int)(sand.g * 255 + 0.5f)) <= 1 && abs(sw[2] - (int)(sand.b * 255 + 0.5f)) <= 1);
  world_free(f);
  /* clear of it: no magenta anywhere, the obstacle's swatch in entry 0 now */
  f = world_setup("wall_planar.json", NULL, w, h);
  CHECK(f && f->world.ncontacts == 0);
  img = world_frame(f, 1, 0);
  CHECK(img);
  CHECK(count_in(img, w, h, 0, 0, w, h, contact_pixel) == 0);
  arm_legend_entry_rect(w, h, 0, &ex0, &ey0, &ex1, &ey1);
  sw = img + 4 * ((ey0 + ey1) / 2 * w + ex1 - 2);
  CHECK(abs(sw[0] - (int)(sand.r * 255 + 0.5f)) <= 1 && abs(sw[2] - (int)(sand.b * 255 + 0.5f)) <= 1);
  /* no world: no sand where the band was, and no swatch */
  img = world_frame(f, 0, 0);
  CHECK(img);
  CHECK(count_in(img, w, h, (int)wx - 1, 0, (int)bx + 2, h, sand_pixel) == 0);
  sw = img + 4 * ((ey0 + ey1) / 2 * w + ex1 - 2);
  CHECK(abs(sw[0] - sw[2]) < 6); /* the background's grey */
  world_free(f);
}

/* Octarm's wall: `render`'s default camera (fitted) frames the wall's patch and the arm
 * (every corner of the patch and the tip inside the frame, left of the legend and below
 * its entries), farther than the arm alone; the camera looks from the wall's solid side,
 * so the arm is behind the patch, and stays in sight through it: the arm bent and
 * straight differ in many pixels inside the patch */
static void test_world_wall_octarm_framed(void) {
  const int w = 2 * W, h = 2 * H;
  WorldFrame *f = world_setup("wall_octarm.json", NULL, w, h);
  CHECK(f && f->world.ncontacts > 0);
  ArmCamera alone = f->cam;
  ArmRenderer *r = renderer();
  ArmError err = {0};
  ArmFrameOptions bare = {4, 0, NAN, NULL};
  CHECK(arm_render_fit(r, f->m, f->d->q, f->p, &alone, &bare, &err) == 0);
  static uint8_t bent[2 * W * 2 * H * 4];
  const uint8_t *img = world_frame(f, 1, 0);
  CHECK(img);
  memcpy(bent, img, sizeof bent);
  const ArmScene *s = r->scene;
  printf("  the camera at %.3f m (the arm alone: %.3f m)\n", f->cam.distance_m, alone.distance_m);
  CHECK(f->cam.distance_m > alone.distance_m * 1.1);
  int lx0, ly0, lx1, ly1, ex0, ey0, ex1, ey1;
  arm_legend_rect(w, h, &lx0, &ly0, &lx1, &ly1);
  arm_legend_entry_rect(w, h, s->nlegend - 1, &ex0, &ey0, &ex1, &ey1);
  CHECK(s->npolygons == 1);
  double pxs[4], pys[4];
  for (int k = 0; k < 5; k++) {
    const float *x = k < 4 ? s->points[s->polygons[0].first + k] : s->tip;
    double px, py;
    CHECK(arm_camera_project(&f->cam, x, &px, &py) == 0);
    CHECK(px >= 0 && px <= lx0 && py >= ey1 && py <= h);
    if (k < 4) pxs[k] = px, pys[k] = py;
  }
  /* the arm straight, the same camera: what changes inside the patch is the arm seen
   * through it */
  WorldFrame *g = world_setup("wall_octarm.json", "101.325,101.325,101.325,101.325,101.325,101.325,101.325,101.325,101.325", w, h);
  CHECK(g);
  g->cam = f->cam;
  g->cam.fit_extent = 0;
  img = world_frame(g, 1, 0);
  CHECK(img);
  int differ = 0;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < lx0; x++) {
      /* inside the patch's quad: the same side of its four edges */
      int pos = 0, neg = 0;
      for (int k = 0; k < 4; k++) {
        const double cr = (pxs[(k + 1) % 4] - pxs[k]) * (y + 0.5 - pys[k]) - (pys[(k + 1) % 4] - pys[k]) * (x + 0.5 - pxs[k]);
        pos += cr > 0, neg += cr < 0;
      }
      if (pos && neg) continue;
      const uint8_t *a = bent + 4 * (y * w + x), *b = img + 4 * (y * w + x);
      differ += abs(a[0] - b[0]) + abs(a[1] - b[1]) + abs(a[2] - b[2]) > 60;
    }
  printf("  %d pixels inside the patch differ between the arm bent and straight\n", differ);
  CHECK(differ > 40);
  world_free(g);
  world_free(f);
}

/* A contact arrow lies on the obstacle's side, inside a sphere it presses: drawn over
 * everything, it is in sight all the same (a spatial section against a solid sphere, seen
 * from the front), its head where the camera projects the sphere's surface point */
static void test_world_arrow_over_solids(void) {
  ArmParams par;
  ArmError err = {0};
  arm_params_preset(&par, "consistent", &err);
  arm_params_set_arm(&par, ARM_ARM_SECTION, 1, &err);
  ArmModel *m = arm_model_create(&par, &err);
  CHECK(m);
  double q[ARM_MAX_Q] = {0}, p[3] = {101.325, 101.325, 101.325};
  for (int k = 0; k < m->n; k++) q[m->qadr[k]] = m->sec[0].s0;
  static ArmSceneWorld w;
  const double rc = m->sec[0].contact_radius;
  w.nobstacles = 1;
  w.obstacles[0] = (ArmObstacle){ARM_OBST_SPHERE, {rc + 0.05, 0, 0.3}, {0, 0, 0}, 0.05};
  w.ncontacts = w.contact_count = 1;
  w.contacts[0] = (ArmContact){.module = 1, .x = {0, 0, 0.3}, .normal = {-1, 0, 0}, .force = {-2, 0, 0}, .fn = 2};
  ArmCamera cam;
  arm_camera_for_model(&cam, m, 2 * W, 2 * H);
  cam.azimuth_deg = cam.elevation_deg = 0;
  cam.fit_extent = 0;
  arm_camera_update(&cam);
  ArmRenderer *r = renderer();
  ArmFrameOptions fo = {4, 0, NAN, &w};
  CHECK(r && arm_render(r, m, q, p, &cam, &fo, &err) == 0);
  int lx0, ly0, lx1, ly1;
  arm_legend_rect(2 * W, 2 * H, &lx0, &ly0, &lx1, &ly1);
  double hx, hy, cx, cy;
  arm_camera_project(&cam, (const float[]){(float)rc, -0.3f, 0}, &hx, &hy);
  const int n = count_in(r->rgba, 2 * W, 2 * H, 0, 0, lx0 - 4, 2 * H, contact_pixel);
  centroid(r->rgba, 2 * W, 2 * H, contact_pixel, &cx, &cy);
  printf("  %d arrow pixels about (%.1f, %.1f) px, its head at (%.1f, %.1f)\n", n, cx, cy, hx, hy);
  CHECK(n > 15 && cx > hx && fabs(cy - hy) < 2);
  arm_model_free(m);
}

/* In a world too, a frame drawn over the previous one (the polygons blended, the arrows
 * over everything, only the solids' rectangle redrawn) equals the same frame drawn by a
 * fresh context: the wall pressed, then clear */
static void test_world_partial_redraw(void) {
  WorldFrame *a = world_setup("wall_planar.json", "448.15,101.325", W, H);
  WorldFrame *b = world_setup("wall_planar.json", "150,101.325", W, H);
  CHECK(a && b && a->world.ncontacts > 0);
  CHECK(world_frame(a, 1, 0));
  const uint8_t *after = world_frame(b, 1, 0);
  CHECK(after);
  uint8_t *incremental = malloc(W * H * 4);
  memcpy(incremental, after, W * H * 4);
  ArmError err = {0};
  ArmRenderer *fresh = arm_renderer_create(3, &err);
  CHECK(fresh);
  ArmFrameOptions fo = {4, 0, NAN, &b->world};
  CHECK(arm_render(fresh, b->m, b->d->q, b->p, &b->cam, &fo, &err) == 0);
  int differ = 0;
  for (int i = 0; i < W * H * 4; i++) differ += incremental[i] != fresh->rgba[i];
  if (differ) fprintf(stderr, "  %d bytes differ\n", differ);
  CHECK(differ == 0);
  free(incremental);
  arm_renderer_free(fresh);
  world_free(a);
  world_free(b);
}

/* `render --world FILE` alone: the world at its own pressures (Octarm's wall: the patch's
 * sand and the contact's magenta in the PNG), or at rest when it names none (the planar
 * wall); with pressures, the steady state is the contact one (pressed at 448 kPa the tip
 * stays left of the wall, magenta beside it); a step response's frame (--t) and
 * `animate` draw the world too */
static void test_world_cli(void) {
  char path[128], args[512], dir[64];
  snprintf(path, sizeof path, "/tmp/armsim_test_world.%d.png", (int)getpid());
  snprintf(args, sizeof args, "render --world data/worlds/wall_octarm.json --out %s", path);
  CHECK(harness_run(args) == 0);
  uint8_t *img;
  int w, h;
  ArmError err = {0};
  CHECK(arm_png_read_file(path, &img, &w, &h, &err) == 0);
  const int sand = count_in(img, w, h, 0, 0, w, h, sand_pixel), magenta = count_in(img, w, h, 0, 0, w, h, contact_pixel);
  free(img);
  printf("  wall_octarm.json: %dx%d, %d sand pixels, %d magenta\n", w, h, sand, magenta);
  CHECK(w == 640 && h == 480 && sand > 10000 && magenta > 30);
  snprintf(args, sizeof args, "render --world data/worlds/wall_planar.json --out %s", path);
  CHECK(harness_run(args) == 0 && access(path, F_OK) == 0);
  snprintf(args, sizeof args, "render --world data/worlds/wall_planar.json --p1 448.15 --p2 101.325 --no-labels --out %s", path);
  CHECK(harness_run(args) == 0);
  CHECK(arm_png_read_file(path, &img, &w, &h, &err) == 0);
  ArmCamera cam;
  arm_camera_default(&cam, w, h);
  double wx, wy, tx, ty;
  arm_camera_project(&cam, (const float[]){0.05f, -0.2f, 0}, &wx, &wy);
  CHECK(centroid(img, w, h, tip_pixel, &tx, &ty) >= 3);
  const int near_tip = count_in(img, w, h, (int)tx, (int)ty - 12, (int)wx + 80, (int)ty + 12, contact_pixel);
  free(img);
  printf("  pressed at 448 kPa: the tip marker at x %.1f px, the wall at %.1f; %d magenta pixels beside it\n", tx, wx, near_tip);
  CHECK(tx < wx && near_tip > 20);
  snprintf(args, sizeof args, "render --world data/worlds/wall_planar.json --p1 300 --p2 101.325 --t 0.5 --out %s", path);
  CHECK(harness_run(args) == 0);
  unlink(path);
  snprintf(dir, sizeof dir, "/tmp/armsim_test_world_anim.%d", (int)getpid());
  snprintf(args, sizeof args, "animate --world data/worlds/wall_planar.json --p1 300 --p2 101.325 --t-end 0.1 --fps 10 "
           "--width 64 --height 48 --out %s", dir);
  CHECK(harness_run(args) == 0);
  for (int k = 0; k <= 1; k++) {
    snprintf(path, sizeof path, "%s/frame_%05d.png", dir, k);
    CHECK(access(path, F_OK) == 0);
    unlink(path);
  }
  snprintf(path, sizeof path, "%s/video.mp4", dir);
  unlink(path);
  rmdir(dir);
}

/* Every world of data/worlds/ has its golden (a line in world_goldens) */
static void test_every_world_has_a_golden(void) {
  DIR *dir = opendir("data/worlds");
  CHECK(dir);
  int worlds = 0, missing = 0;
  for (struct dirent *e; (e = readdir(dir));) {
    const size_t n = strlen(e->d_name);
    if (n < 6 || strcmp(e->d_name + n - 5, ".json")) continue;
    worlds++;
    int found = 0;
    for (size_t g = 0; g < NWORLD_GOLDEN; g++) found |= !strcmp(world_goldens[g].file, e->d_name);
    if (!found) {
      fprintf(stderr, "  data/worlds/%s has no golden: add a line to world_goldens (tests/test_render.c), then `make golden`\n", e->d_name);
      missing++;
    }
  }
  closedir(dir);
  CHECK(worlds >= 2 && missing == 0);
}

const TestCase render_tests[] = {
    {"render: scene built without GL", test_scene_without_gl},
    {"render: PNG round-trips through libpng", test_png_round_trip},
    {"render: p1 = p2 renders mirror-symmetric", test_symmetric_state_renders_symmetric},
    {"render: bend side, tip pixel where the camera projects it", test_bend_side_and_tip_pixel},
    {"render: a spatial section bends away from its pressed actuator", test_spatial_bend_side},
    {"render: step response frames change, then settle", test_step_response_frames_settle},
    {"render: partial redraw matches a full one", test_partial_redraw_matches_full},
    {"render: golden images, tile by tile", test_golden_images},
    {"render: the overlay keeps clear of the arm", test_overlay_clear_of_the_arm},
    {"render: a wall's scene: its band, contact arrows, legend entries", test_world_scene_wall},
    {"render: spheres, capsules, planes, objects in 3D and in the plane", test_world_scene_shapes},
    {"render: the wall's band, its arrow and legend entries in pixels", test_world_wall_pixels},
    {"render: Octarm's wall framed, the arm seen through the patch", test_world_wall_octarm_framed},
    {"render: a contact arrow inside a solid obstacle stays in sight", test_world_arrow_over_solids},
    {"render: partial redraw matches a full one, in a world", test_world_partial_redraw},
    {"render: render --world alone, its pressures, its contacts", test_world_cli},
    {"render: every world of data/worlds/ has a golden", test_every_world_has_a_golden},
    {"render: render CLI sizes and errors", test_render_cli},
    {"render: animate frames and PLplot figures", test_animate_and_plot_cli},
    {NULL, NULL},
};
