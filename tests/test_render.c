/* Renderer: the scene without GL, PNG round trips, real OSMesa frames checked by their
 * meaning (symmetry, sides, the tip's pixel, settling) and against golden images. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "model/analysis.h"
#include "render/png.h"
#include "render/render.h"

#define W 160
#define H 120

static ArmModel *model(const char *preset, int gravity) {
  ArmParams p;
  char err[ARM_ERR_SZ];
  arm_params_preset(&p, preset, err, sizeof err);
  if (!gravity) p.gravity = 0;
  arm_params_resolve(&p, err, sizeof err);
  return arm_model_create(&p, err, sizeof err);
}

static void steady(const ArmModel *m, double p1, double p2, double *q) {
  ArmData *d = arm_data_create(m);
  ArmEquilibrium info;
  char err[ARM_ERR_SZ];
  arm_equilibrium(m, d, p1, p2, NULL, q, &info, err, sizeof err);
  arm_data_free(d);
}

/* one shared renderer: a GL context per test would only cost time */
static ArmRenderer *renderer(void) {
  static ArmRenderer *r = NULL;
  char err[ARM_ERR_SZ];
  if (!r && !(r = arm_renderer_create(ARM_MAX_MODULES, err, sizeof err)))
    fprintf(stderr, "  %s\n", err);
  return r;
}

static const uint8_t *frame(const ArmModel *m, const double *q, double p1, double p2,
                            const ArmCamera *cam, int samples) {
  ArmRenderer *r = renderer();
  char err[ARM_ERR_SZ];
  ArmFrameOptions fo = {samples, 0, NAN};
  if (!r || arm_render(r, m, q, p1, p2, cam, &fo, err, sizeof err)) {
    fprintf(stderr, "  render: %s\n", r ? err : "no renderer");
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
  CHECK(arm_scene_build(s, m, q, 300, 300) == 0);
  /* two actuators, three rods, the gravity arrow's shaft */
  CHECK(s->ntubes == 2 + 3 + 1 && s->tubes[0].tag == ARM_TAG_ACTUATOR1);
  const ArmTube *a = &s->tubes[0], *b = &s->tubes[1];
  CHECK(a->count == b->count && a->count == 3 * (s->opt.points_per_module - 1) + 1);
  /* equal pressures: the actuators mirror each other about x = 0, same colour */
  for (int i = 0; i < a->count; i++) {
    CHECK_NEAR(s->points[a->first + i][0], -s->points[b->first + i][0], 1e-6);
    CHECK_NEAR(s->points[a->first + i][1], s->points[b->first + i][1], 1e-6);
  }
  CHECK(a->color.r == b->color.r && a->color.g == b->color.g);
  /* the tip marker sits on the model's tip */
  ArmShape sh = arm_shape(m, q);
  CHECK_NEAR(s->tip[0], sh.tip[0], 1e-6);
  CHECK_NEAR(s->tip[1], -sh.tip[1], 1e-6);
  /* tubes start at the clamp at +/- l/2 */
  CHECK_NEAR(s->points[a->first][0], -m->lever, 1e-7);
  /* no gravity, no arrow */
  ArmModel *m0 = model("consistent", 0);
  CHECK(arm_scene_build(s, m0, q, 300, 300) == 0 && s->ncones == 0);
  /* the mesh holds any scene the scene can hold */
  ArmMesh *mesh = arm_mesh_create(s);
  arm_scene_tessellate(s, mesh);
  CHECK(mesh->nv > 0 && mesh->nv % 3 == 0 && mesh->nv < mesh->cap);
  /* colour map ends: viridis dark purple to yellow */
  ArmColor lo = arm_colormap(0), hi = arm_colormap(1);
  CHECK(lo.b > lo.g && hi.r > 0.9 && hi.g > 0.85 && hi.b < 0.2);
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
  char err[ARM_ERR_SZ];
  for (int mode = 0; mode < 2; mode++) {
    ArmPngBuffer b = {0};
    CHECK(arm_png_encode(img, 37, 23, mode ? ARM_PNG_SMALL : ARM_PNG_FAST, &b, err, sizeof err) == 0);
    uint8_t *out;
    int w, h;
    CHECK(arm_png_decode(b.data, b.len, &out, &w, &h, err, sizeof err) == 0);
    CHECK(w == 37 && h == 23 && memcmp(out, img, sizeof img) == 0);
    free(out);
    /* truncated data is an error, not a crash */
    CHECK(arm_png_decode(b.data, b.len / 2, &out, &w, &h, err, sizeof err) != 0);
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
  printf("  mirror: mean |diff| %.3f, %d of %d values off by > 32\n", sum / n, off, n);
  CHECK(sum / n <= 1.0 && off <= n / 500);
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
      /* the tip marker's pixels are where the camera projects the model's tip */
      CHECK(centroid(img, 2 * W, 2 * H, tip_pixel, &tx, &ty) >= 3);
      ArmScene *s = renderer()->scene;
      double px, py;
      arm_camera_project(&cam, s->tip, &px, &py);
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

static double frame_diff(const uint8_t *a, const uint8_t *b, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s += abs(a[i] - b[i]);
  return s / n;
}

static void test_step_response_frames_settle(void) {
  ArmModel *m = model("consistent", 0);
  ArmData *d = arm_data_create(m);
  char err[ARM_ERR_SZ];
  ArmCamera cam;
  arm_camera_default(&cam, W, H);
  /* the slowest bend decays at 0.06 1/s: 200 s leaves 1e-5 of it */
  static const double times[] = {0, 0.3, 200, 200.5};
  uint8_t *img[4];
  arm_data_set_pressures(d, 344.735, 137.894, err, sizeof err);
  for (int k = 0; k < 4; k++) {
    CHECK(arm_integrate(d, times[k]) == 0);
    const uint8_t *f = frame(m, d->q, d->p1, d->p2, &cam, 1);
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
  char err[ARM_ERR_SZ];
  ArmRenderer *fresh = arm_renderer_create(3, err, sizeof err);
  CHECK(fresh);
  ArmFrameOptions fo = {4, 0, NAN};
  CHECK(arm_render(fresh, m, qb, 120, 110, &cam, &fo, err, sizeof err) == 0);
  int differ = 0;
  for (int i = 0; i < W * H * 4; i++) differ += incremental[i] != fresh->rgba[i];
  if (differ) fprintf(stderr, "  %d bytes differ\n", differ);
  CHECK(differ == 0);
  free(incremental);
  arm_renderer_free(fresh);
  arm_model_free(m);
}

/* --- golden images: tests/golden/NAME.png, 160 x 120, no labels ---
 * Regenerate after an intended change of the picture with `make golden`. */
typedef struct {
  const char *name, *preset;
  int gravity;
  double p1, p2, az, el, dist;  /* dist 0: the default camera */
} Golden;

static const Golden goldens[] = {
    {"rest", "consistent", 1, 101.325, 101.325, 0, 0, 0},
    {"bend_front", "consistent", 1, 344.735, 137.894, 0, 0, 0},
    {"curl_3d", "consistent", 0, 448.15, 101.325, 35, 20, 1.3},
    {"paper_preset", "paper", 1, 206.841, 103.421, 0, 0, 0},
};

static void test_golden_images(void) {
  const int regen = getenv("ARMSIM_REGEN_GOLDEN") != NULL;
  char err[ARM_ERR_SZ], path[256];
  for (size_t g = 0; g < sizeof goldens / sizeof goldens[0]; g++) {
    const Golden *gd = &goldens[g];
    ArmModel *m = model(gd->preset, gd->gravity);
    double q[6];
    steady(m, gd->p1, gd->p2, q);
    ArmCamera cam;
    arm_camera_default(&cam, W, H);
    if (gd->dist > 0) {
      cam.azimuth_deg = gd->az;
      cam.elevation_deg = gd->el;
      cam.distance_m = gd->dist;
      arm_camera_update(&cam);
    }
    const uint8_t *img = frame(m, q, gd->p1, gd->p2, &cam, 4);
    arm_model_free(m);
    CHECK(img);
    snprintf(path, sizeof path, "tests/golden/%s.png", gd->name);
    if (regen) {
      ArmPngBuffer b = {0};
      CHECK(arm_png_encode(img, W, H, ARM_PNG_SMALL, &b, err, sizeof err) == 0);
      CHECK(arm_write_file_atomic(path, b.data, b.len, err, sizeof err) == 0);
      arm_png_buffer_free(&b);
      printf("  wrote %s\n", path);
      continue;
    }
    uint8_t *ref;
    int w, h;
    if (arm_png_read_file(path, &ref, &w, &h, err, sizeof err)) {
      fprintf(stderr, "  %s (regenerate with `make golden`)\n", err);
      CHECK(0);
    }
    CHECK(w == W && h == H);
    double sum = 0;
    int off = 0;
    for (int i = 0; i < W * H; i++) {
      int worst = 0;
      for (int c = 0; c < 3; c++) {
        int d = abs(img[4 * i + c] - ref[4 * i + c]);
        sum += d;
        if (d > worst) worst = d;
      }
      off += worst > 32;
    }
    free(ref);
    double mean = sum / (3.0 * W * H);
    if (!(mean <= 2.0 && off <= W * H / 200)) {
      fprintf(stderr, "  %s: mean |diff| %.3f per channel, %d pixels off by > 32\n", path, mean, off);
      CHECK(0);
    }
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
  char err[ARM_ERR_SZ];
  CHECK(arm_png_read_file(path, &img, &w, &h, err, sizeof err) == 0);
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
    char err[ARM_ERR_SZ];
    CHECK(arm_png_read_file(path, &img, &w, &h, err, sizeof err) == 0 && w > 400 && h > 400);
    free(img);
    unlink(path);
  }
  CHECK(harness_run("plot --validation --sweep --out /tmp/x.png") == 2);
}

const TestCase render_tests[] = {
    {"render: scene built without GL", test_scene_without_gl},
    {"render: PNG round-trips through libpng", test_png_round_trip},
    {"render: p1 = p2 renders mirror-symmetric", test_symmetric_state_renders_symmetric},
    {"render: bend side, tip pixel where the camera projects it", test_bend_side_and_tip_pixel},
    {"render: step response frames change, then settle", test_step_response_frames_settle},
    {"render: partial redraw matches a full one", test_partial_redraw_matches_full},
    {"render: golden images (make golden regenerates)", test_golden_images},
    {"render: render CLI sizes and errors", test_render_cli},
    {"render: animate frames and PLplot figures", test_animate_and_plot_cli},
    {NULL, NULL},
};
