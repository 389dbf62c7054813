/* Renderer: the scene without GL, PNG round trips, real OSMesa frames checked by their
 * meaning (symmetry, sides, the tip's pixel, settling) and against golden images. */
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

int harness_write_goldens(void) {
  ArmError err = {0};
  char path[256];
  for (size_t g = 0; g < NGOLDEN; g++) {
    const uint8_t *img = golden_frame(&goldens[g]);
    ArmPngBuffer b = {0};
    snprintf(path, sizeof path, "tests/golden/%s.png", goldens[g].name);
    if (!img || arm_png_encode(img, W, H, ARM_PNG_SMALL, &b, &err) ||
        arm_write_file_atomic("golden", path, b.data, b.len, &err)) {
      fprintf(stderr, "golden: %s: %s\n", path, img ? err.message : "render failed");
      arm_png_buffer_free(&b);
      return 1;
    }
    arm_png_buffer_free(&b);
    printf("golden: wrote %s\n", path);
  }
  printf("golden: %d images written, none checked; look at them, then run make test\n", (int)NGOLDEN);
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
  for (size_t g = 0; g < NGOLDEN; g++) {
    const Golden *gd = &goldens[g];
    const uint8_t *img = golden_frame(gd);
    CHECK(img);
    snprintf(path, sizeof path, "tests/golden/%s.png", gd->name);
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
    {"render: render CLI sizes and errors", test_render_cli},
    {"render: animate frames and PLplot figures", test_animate_and_plot_cli},
    {NULL, NULL},
};
