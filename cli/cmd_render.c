/* armsim render | animate | plot */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "model/analysis.h"
#include "model/validate.h"
#include "model/schedule.h"
#include "model/uncertainty.h"
#include "model/model.h"
#include "render/plot.h"
#include "render/png.h"
#include "render/render.h"

#define DEG (180.0 / M_PI)

/* --width, --height (16..4096) and --camera azimuth,elevation,distance */
static int frame_setup(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, ArmCamera *cam,
                       int def_w, int def_h) {
  double w, h;
  if (cli_number(cmd, a, "width", def_w, 16, ARM_GL_MAX_SIZE, "px", &w) ||
      cli_number(cmd, a, "height", def_h, 16, ARM_GL_MAX_SIZE, "px", &h))
    return -1;
  if (w != floor(w) || h != floor(h)) {
    cli_error(cmd, "--width, --height: whole numbers of pixels in [16, %d]", ARM_GL_MAX_SIZE);
    return -1;
  }
  arm_camera_for_model(cam, m, (int)w, (int)h);
  if (cli_has(a, "camera")) {
    double v[3];
    if (cli_list(cmd, a, "camera", 3, v)) return -1;
    if (fabs(v[0]) > 360 || fabs(v[1]) > 89 || !(v[2] >= 0.05 && v[2] <= 100)) {
      cli_error(cmd, "--camera: azimuth %g in [-360, 360] deg, elevation %g in [-89, 89] deg, "
                "distance %g in [0.05, 100] m", v[0], v[1], v[2]);
      return -1;
    }
    cam->azimuth_deg = v[0];
    cam->elevation_deg = v[1];
    cam->distance_m = v[2];
    cam->fit_extent = 0; /* the camera asked for, as it is */
    arm_camera_update(cam);
  }
  return 0;
}

/* integrate d to time t, switching pressures at the schedule's steps (next: index) */
static int advance(ArmData *d, const ArmSchedule *sched, int *next, double t) {
  while (*next < sched->n && sched->steps[*next].t <= t) {
    if (arm_integrate(d, sched->steps[*next].t)) return -1;
    arm_schedule_apply(sched, *next, d);
    (*next)++;
  }
  return arm_integrate(d, t);
}

/* --p1/--p2 or --schedule, as `simulate` takes them */
static int inputs(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, ArmData *d,
                  ArmSchedule *sched) {
  ArmError err = {0};
  double p[ARM_MAX_PRESSURES];
  for (int i = 0; i < m->np; i++) p[i] = m->par.p_atm;
  if (cli_has(a, "schedule")) {
    if (arm_schedule_load(cli_get(a, "schedule"), m, sched, &err)) {
      cli_error(cmd, "%s", err.message);
      return -1;
    }
  } else if (cli_pressure_vector(cmd, a, m, p)) {
    return -1;
  }
  arm_data_set_pressure_vector(d, p, m->np, &err);
  return 0;
}

/* --- render --- */

int cmd_render(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  int r = cli_parse(cmd, argc, argv, &a), rc = EXIT_USAGE;
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  if (!cli_has(&a, "out")) {
    cli_error(cmd, "--out: required (a .png file)");
    return EXIT_USAGE;
  }
  ArmModel *m = cli_model(cmd, &a);
  if (!m) return EXIT_USAGE;
  ArmData *d = arm_data_create(m);
  ArmRenderer *ren = NULL;
  ArmPngBuffer png = {0};
  ArmCamera cam;
  ArmError err = {0};
  double p[ARM_MAX_PRESSURES], t = NAN;
  if (cli_pressure_vector(cmd, &a, m, p) || frame_setup(cmd, &a, m, &cam, 640, 480) ||
      (cli_has(&a, "t") && cli_number(cmd, &a, "t", 0, 0, 1e5, "s", &t)))
    goto done;
  arm_data_set_pressure_vector(d, p, m->np, &err);
  if (!isnan(t)) {
    if (arm_integrate(d, t)) {
      cli_error(cmd, "%s", d->error);
      rc = EXIT_SOLVER;
      goto done;
    }
  } else {
    ArmEquilibrium info;
    if (arm_equilibrium(m, d, p, NULL, d->q, &info, &err)) {
      cli_error(cmd, "%s", err.message);
      rc = EXIT_SOLVER;
      goto done;
    }
  }
  if (!(ren = arm_renderer_create(m->n, &err))) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  /* the data's world at the state drawn: a steady state's contacts at rest (springs
   * alone, as the equilibrium balances them), a step response's with its velocities */
  if (arm_render_still(ren, m, d, isnan(t) ? NULL : d->qd, p, &cam, cli_has(&a, "no-aa") ? 1 : 4,
                       !cli_has(&a, "no-labels"), t, &err) ||
      arm_png_encode(ren->rgba, cam.width, cam.height, ARM_PNG_SMALL, &png, &err) ||
      arm_write_file_atomic("--out", cli_get(&a, "out"), png.data, png.len, &err)) {
    cli_error(cmd, "%s", err.message);
    goto done;
  }
  rc = EXIT_OK;
done:
  arm_png_buffer_free(&png);
  arm_renderer_free(ren);
  arm_data_free(d);
  arm_model_free(m);
  return rc;
}

/* --- animate --- */

static void progress(int done, int total) {
  static int last = -1;
  const int width = 40, filled = (int)((long)width * done / total), pct = (int)(100L * done / total);
  if (isatty(2)) {
    fprintf(stderr, "\r[%.*s%*s] %3d%% frame %d/%d", filled,
            "########################################", width - filled, "", pct, done, total);
    if (done == total) fputc('\n', stderr);
  } else if (pct / 10 != last / 10 || done == total) {
    fprintf(stderr, "animate: %d%% (%d/%d frames)\n", pct, done, total);
  }
  last = pct;
}

int cmd_animate(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  int r = cli_parse(cmd, argc, argv, &a), rc = EXIT_USAGE;
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  const char *dir = cli_get(&a, "out");
  if (!dir) {
    cli_error(cmd, "--out: required (a directory for the frames)");
    return EXIT_USAGE;
  }
  ArmModel *m = cli_model(cmd, &a);
  if (!m) return EXIT_USAGE;
  ArmData *d = arm_data_create(m);
  ArmSchedule sched = {NULL, 0};
  ArmRenderer *ren = NULL;
  ArmPngBuffer png = {0};
  ArmCamera cam;
  ArmError err = {0};
  ArmSceneWorld *world = NULL; /* refilled each frame: allocated once, here */
  char path[4096];
  double t_end, fps;
  if (inputs(cmd, &a, m, d, &sched) ||
      cli_required_number(cmd, &a, "t-end", 1e-3, 1e4, "s", &t_end) ||
      cli_number(cmd, &a, "fps", 30, 1, 240, "frames/s", &fps) ||
      frame_setup(cmd, &a, m, &cam, 640, 480))
    goto done;
  cam.fit_extent = 0; /* an animation's camera holds still: the arm's reach, not each frame's extent */
  const long frames = (long)floor(t_end * fps + 1e-9) + 1;
  if (frames > 100000) {
    cli_error(cmd, "--t-end, --fps: %ld frames; at most 100000", frames);
    goto done;
  }
  if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
    cli_error(cmd, "--out: cannot create directory '%s'", dir);
    goto done;
  }
  if (!(ren = arm_renderer_create(m->n, &err)) || !(world = malloc(sizeof *world))) {
    cli_error(cmd, "%s", ren ? "animate: out of memory" : err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  ArmFrameOptions fo = {cli_has(&a, "no-aa") ? 1 : 4, !cli_has(&a, "no-labels"), 0, world};
  int next = 0;
  const int show = frames >= 30;
  for (long k = 0; k < frames; k++) {
    fo.t = k / fps;
    if (advance(d, &sched, &next, fo.t)) {
      if (show) fputc('\n', stderr);
      cli_error(cmd, "%s", d->error);
      rc = EXIT_SOLVER;
      goto done;
    }
    snprintf(path, sizeof path, "%s/frame_%05ld.png", dir, k);
    arm_scene_world_from_data(world, m, d, d->q, d->qd);
    if (arm_render(ren, m, d->q, d->p, &cam, &fo, &err) ||
        arm_png_encode(ren->rgba, cam.width, cam.height, ARM_PNG_SMALL, &png, &err) ||
        arm_write_file_atomic("--out", path, png.data, png.len, &err)) {
      cli_error(cmd, "%s", err.message);
      goto done;
    }
    if (show) progress((int)k + 1, (int)frames);
  }
  /* a video when ffmpeg is there (found at run time; it is optional) */
  if (system("command -v ffmpeg >/dev/null 2>&1") == 0) {
    char cmdline[8400];
    snprintf(cmdline, sizeof cmdline,
             "ffmpeg -y -loglevel error -framerate %g -i '%s/frame_%%05d.png' "
             "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -pix_fmt yuv420p '%s/video.mp4' </dev/null",
             fps, dir, dir);
    if (strchr(dir, '\'') || system(cmdline) != 0)
      fprintf(stderr, "armsim animate: ffmpeg did not make %s/video.mp4; the frames are there\n", dir);
    else
      fprintf(stderr, "armsim animate: %ld frames and %s/video.mp4\n", frames, dir);
  } else {
    fprintf(stderr, "armsim animate: %ld frames in %s/ (install ffmpeg for %s/video.mp4)\n",
            frames, dir, dir);
  }
  rc = EXIT_OK;
done:
  free(world);
  arm_png_buffer_free(&png);
  arm_renderer_free(ren);
  arm_schedule_free(&sched);
  arm_data_free(d);
  arm_model_free(m);
  return rc;
}

/* --- plot --- */

/* One run of the time plot's inputs on m: n samples to t_end of the arm's length s (m),
 * section 1's bend (deg: signed in the plane of a two-actuator section, its size for a
 * wider one) and, when P is given, each chamber's pressure (kPa, P[i n + k]) */
static int time_run(const CliCommand *cmd, const CliArgs *a, ArmModel *m, double t_end, int n, double *t,
                    double *s, double *th, double *P, ArmData **keep) {
  ArmData *d = arm_data_create(m);
  ArmSchedule sched = {NULL, 0};
  int rc = EXIT_USAGE, next = 0;
  if (inputs(cmd, a, m, d, &sched)) goto done;
  for (int k = 0; k < n; k++) {
    t[k] = t_end * k / (n - 1);
    if (advance(d, &sched, &next, t[k])) {
      cli_error(cmd, "%s", d->error);
      rc = EXIT_SOLVER;
      goto done;
    }
    ArmSectionShape sh[ARM_MAX_SECTIONS];
    arm_section_shapes(m, d->q, sh);
    s[k] = 0;
    for (int j = 0; j < m->nsec; j++) s[k] += sh[j].s;
    th[k] = sh[0].shown_bend * DEG;
    for (int i = 0; P && i < m->np; i++) P[(size_t)i * n + k] = d->p[i];
  }
  rc = EXIT_OK;
done:
  arm_schedule_free(&sched);
  if (keep && rc == EXIT_OK) *keep = d;
  else arm_data_free(d);
  return rc;
}

static void time_title(const CliArgs *a, const ArmModel *m, const ArmData *d, const char *what, char *title,
                       size_t sz) {
  char step[96] = "a pressure step";
  if (cli_has(a, "schedule")) snprintf(step, sizeof step, "schedule %s", cli_get(a, "schedule"));
  else if (m->np == 2)
    snprintf(step, sizeof step, "step to %s = %.1f, %s = %.1f kPa", m->view.pressure[0], d->p_cmd[0],
             m->view.pressure[1], d->p_cmd[1]);
  if (m->nsec > 1) snprintf(title, sz, "%s, %d sections of %d modules, %s%s (theta: section 1)",
                            arm_kind_name(m->arm), m->nsec, m->sec[0].n, step, what);
  else snprintf(title, sz, "%s, %d modules, %s%s", m->par.preset, m->n, step, what);
}

static int plot_time(const CliCommand *cmd, const CliArgs *a, ArmModel *m, const char *out) {
  double t_end;
  ArmError err = {0};
  if (cli_required_number(cmd, a, "t-end", 1e-3, 1e5, "s", &t_end)) return EXIT_USAGE;
  const int n = 1001;
  double *buf = malloc(sizeof(double) * 3 * n);
  if (!buf) return EXIT_SOLVER;
  double *t = buf, *s = buf + n, *th = buf + 2 * n;
  ArmData *d = NULL;
  int rc = time_run(cmd, a, m, t_end, n, t, s, th, NULL, &d);
  if (rc == EXIT_OK) {
    char title[200];
    time_title(a, m, d, "", title, sizeof title);
    if (arm_plot_time(out, title, t, s, th, n, &err)) {
      cli_error(cmd, "%s", err.message);
      rc = EXIT_USAGE;
    }
  }
  arm_data_free(d);
  free(buf);
  return rc;
}

/* --compare-supply: the same inputs under the ideal supply and the valve's (the model's
 * other supply parameters as given), s and theta of both, and the valve's chambers
 * against their commands */
static int plot_supply(const CliCommand *cmd, const CliArgs *a, ArmModel *m, const char *out) {
  double t_end;
  ArmError err = {0};
  if (cli_required_number(cmd, a, "t-end", 1e-3, 1e5, "s", &t_end)) return EXIT_USAGE;
  ArmParams p = m->par;
  p.supply = ARM_SUPPLY_IDEAL;
  ArmModel *mi = arm_model_create(&p, &err);
  p.supply = ARM_SUPPLY_VALVE;
  ArmModel *mv = mi ? arm_model_create(&p, &err) : NULL;
  const int n = 1001;
  double *buf = malloc(sizeof(double) * (size_t)(5 + 2 * m->np) * n);
  ArmData *di = NULL, *dv = NULL;
  int rc = EXIT_USAGE;
  if (!mv || !buf) {
    cli_error(cmd, "%s", err.message[0] ? err.message : "out of memory");
    goto done;
  }
  double *t = buf, *si = t + n, *thi = si + n, *sv = thi + n, *thv = sv + n, *P = thv + n, *Pc = P + (size_t)m->np * n;
  if ((rc = time_run(cmd, a, mi, t_end, n, t, si, thi, NULL, &di)) != EXIT_OK ||
      (rc = time_run(cmd, a, mv, t_end, n, t, sv, thv, P, &dv)) != EXIT_OK)
    goto done;
  /* the commands as the schedule set them: the ideal run's chambers */
  ArmData *dc = NULL;
  double *skip = malloc(sizeof(double) * 2 * n);
  if (!skip || (rc = time_run(cmd, a, mi, t_end, n, t, skip, skip + n, Pc, &dc)) != EXIT_OK) {
    free(skip);
    arm_data_free(dc);
    goto done;
  }
  free(skip);
  arm_data_free(dc);
  const char *names[ARM_MAX_PRESSURES];
  for (int i = 0; i < m->np; i++) names[i] = m->view.pressure[i];
  char title[200];
  time_title(a, m, di, ": ideal and valve supply", title, sizeof title);
  if (arm_plot_supply(out, title, t, si, sv, thi, thv, P, Pc, m->np, names, n, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_USAGE;
  }
done:
  arm_data_free(di);
  arm_data_free(dv);
  arm_model_free(mi);
  arm_model_free(mv);
  free(buf);
  return rc;
}

static int plot_validation(const CliCommand *cmd, const CliArgs *a, ArmModel *m, const char *out) {
  ArmDataset ds = {0};
  ArmError err = {0};
  int rc = EXIT_USAGE;
  double *s = NULL;
  if (cli_has(a, "data") ? arm_dataset_load(cli_get(a, "data"), &ds, &err)
                         : arm_dataset_paper(&ds, &err)) {
    cli_error(cmd, "%s", err.message);
    return EXIT_USAGE;
  }
  s = malloc(sizeof(double) * 2 * (size_t)ds.n);
  if (arm_predict(&m->par, &ds, NULL, NULL, s, s + ds.n, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_SOLVER;
  } else if (arm_plot_validation(out, m->par.preset, &ds, s, s + ds.n, &err)) {
    cli_error(cmd, "%s", err.message);
  } else {
    rc = EXIT_OK;
  }
  free(s);
  arm_dataset_free(&ds);
  return rc;
}

static int plot_sweep(const CliCommand *cmd, const CliArgs *a, ArmModel *m, const char *out) {
  double grid;
  ArmError err = {0};
  if (cli_number(cmd, a, "grid", 11, 2, 100, "points per pressure", &grid)) return EXIT_USAGE;
  if (grid != floor(grid)) {
    cli_error(cmd, "--grid: %g is not a whole number in [2, 100]", grid);
    return EXIT_USAGE;
  }
  const int G = (int)grid, nc = arm_sweep_columns(m);
  ArmData *d = arm_data_create(m);
  double *rows = malloc(sizeof(double) * (size_t)nc * (size_t)G * G);
  double *tip = malloc(sizeof(double) * 2 * (size_t)G * G);
  int rc = EXIT_OK;
  const ArmParams *p = &m->par;
  /* the tip's x and z among the readouts */
  int cx = 0, cz = 0;
  for (int r = 0; r < m->view.nread; r++)
    if (m->view.read[r].kind == ARM_READ_TIP) {
      if (m->view.read[r].axis == 0) cx = m->np + r;
      if (m->view.read[r].axis == 2) cz = m->np + r;
    }
  if (arm_sweep(m, d, G, rows, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_SOLVER;
  } else {
    for (int k = 0; k < G * G; k++) {
      tip[2 * k] = rows[(size_t)nc * k + cx];
      tip[2 * k + 1] = rows[(size_t)nc * k + cz];
    }
    char title[128];
    snprintf(title, sizeof title, "reachable tip positions, %s, %d modules, gravity %s",
             p->preset, m->n, m->gravity[2] > 0 ? "on" : "off");
    if (arm_plot_workspace(out, title, tip, G, p->p_min, p->p_max, &err)) {
      cli_error(cmd, "%s", err.message);
      rc = EXIT_USAGE;
    }
  }
  free(tip);
  free(rows);
  arm_data_free(d);
  return rc;
}

/* --uncertainty: the nominal calibrated workspace with each point's 5-95 % band of the
 * tip, from the Monte Carlo of `armsim uncertainty` (the same draws for the same seed),
 * its samples run here one after another: the planar grid is a few ms a sample */
static int plot_uncertainty(const CliCommand *cmd, const CliArgs *a, ArmModel *m, const char *out) {
  double grid, samples, scale, seed;
  ArmError err = {0};
  ArmDataset ds = {0};
  ArmUncertainty *u = NULL;
  double *rows = NULL, *read = NULL, *tips = NULL, *tip = NULL, *band = NULL;
  int rc = EXIT_USAGE;
  if (cli_number(cmd, a, "grid", 5, 2, 50, "points per pressure", &grid) ||
      cli_number(cmd, a, "samples", 200, 2, 100000, "parameter sets", &samples) ||
      cli_number(cmd, a, "covariance-scale", 1, 0, 1e6, "", &scale) ||
      cli_number(cmd, a, "seed", 1, 0, 4294967295.0, "", &seed))
    return EXIT_USAGE;
  const char *whole = grid != floor(grid) ? "grid" : samples != floor(samples) ? "samples"
                      : seed != floor(seed) ? "seed" : NULL;
  if (whole) {
    cli_error(cmd, "--%s: %s is not a whole number in [%s]", whole, cli_get(a, whole),
              whole[0] == 'g' ? "2, 50" : whole[1] == 'a' ? "2, 100000" : "0, 4294967295");
    return EXIT_USAGE;
  }
  const int G = (int)grid, K = (int)samples, n = G * G;
  if ((double)n * K > ARM_UNC_MAX_STATES) {
    cli_error(cmd, "--samples: %d samples x %d points, more than %d steady states; lower --samples or --grid",
              K, n, ARM_UNC_MAX_STATES);
    return EXIT_USAGE;
  }
  if (cli_has(a, "data") ? arm_dataset_load(cli_get(a, "data"), &ds, &err) : arm_dataset_paper(&ds, &err)) {
    cli_error(cmd, "%s", err.message);
    return EXIT_USAGE;
  }
  u = malloc(sizeof *u);
  if (!u) goto oom;
  if (arm_uncertainty_init(u, &m->par, "stiffness.k0,stiffness.k1,force_gain", &ds, scale,
                           (unsigned long)seed, G, &err)) {
    cli_error(cmd, "%s", err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  const int nr = u->nread, nc = u->np + nr;
  int cx = 0, cz = 0; /* the tip's x and z among the readouts */
  for (int r = 0; r < nr; r++)
    if (m->view.read[r].kind == ARM_READ_TIP) {
      if (m->view.read[r].axis == 0) cx = r;
      if (m->view.read[r].axis == 2) cz = r;
    }
  rows = malloc(sizeof(double) * (size_t)n * (size_t)nc);
  read = malloc(sizeof(double) * (size_t)n * (size_t)nr);
  tips = malloc(sizeof(double) * (size_t)n * 2 * (size_t)K);
  tip = malloc(sizeof(double) * 2 * (size_t)n);
  band = malloc(sizeof(double) * 4 * (size_t)n);
  if (!rows || !read || !tips || !tip || !band) goto oom;
  if (arm_uncertainty_sweep(&u->arm, G, rows, &err)) {
    cli_error(cmd, "the calibrated model: %s", err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  for (int k = 0; k < n; k++) {
    tip[2 * k] = rows[(size_t)k * nc + u->np + cx];
    tip[2 * k + 1] = rows[(size_t)k * nc + u->np + cz];
  }
  /* tips[(c n + k) K + sample]: component c of point k */
  int ok = 0, failed = 0;
  for (int j = 0; j < K; j++) {
    if (arm_uncertainty_sample(u, j, read, &err)) {
      failed++;
      continue;
    }
    for (int k = 0; k < n; k++) {
      tips[(size_t)k * K + ok] = read[(size_t)k * nr + cx];
      tips[((size_t)n + k) * K + ok] = read[(size_t)k * nr + cz];
    }
    ok++;
  }
  if (ok < 2) {
    cli_error(cmd, "%d of %d samples failed (%s)", failed, K, err.message);
    rc = EXIT_SOLVER;
    goto done;
  }
  if (failed) fprintf(stderr, "armsim %s: note: %d of %d samples skipped, their steady states not all found\n",
                      cmd->name, failed, K);
  for (int k = 0; k < n; k++) {
    const ArmBand bx = arm_band(tips + (size_t)k * K, ok, 0), bz = arm_band(tips + ((size_t)n + k) * K, ok, 0);
    band[4 * k] = bx.p05, band[4 * k + 1] = bx.p95, band[4 * k + 2] = bz.p05, band[4 * k + 3] = bz.p95;
  }
  char title[160];
  snprintf(title, sizeof title, "calibrated tip positions, %s, %d samples, covariance x %g", m->par.preset, K, scale);
  if (arm_plot_workspace_band(out, title, tip, band, G, m->par.p_min, m->par.p_max, &err)) {
    cli_error(cmd, "%s", err.message);
    goto done;
  }
  rc = EXIT_OK;
  goto done;
oom:
  cli_error(cmd, "out of memory");
done:
  free(band);
  free(tip);
  free(tips);
  free(read);
  free(rows);
  free(u);
  arm_dataset_free(&ds);
  return rc;
}

int cmd_plot(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  int r = cli_parse(cmd, argc, argv, &a);
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  const char *out = cli_get(&a, "out");
  if (!out) {
    cli_error(cmd, "--out: required (a .png file)");
    return EXIT_USAGE;
  }
  if (cli_has(&a, "validation") + cli_has(&a, "sweep") + cli_has(&a, "uncertainty") + cli_has(&a, "compare-supply") > 1) {
    cli_error(cmd, "--validation, --sweep, --uncertainty and --compare-supply: one plot at a time");
    return EXIT_USAGE;
  }
  ArmModel *m = cli_model(cmd, &a);
  if (!m) return EXIT_USAGE;
  if (m->np != 2 && (cli_has(&a, "validation") || cli_has(&a, "sweep") || cli_has(&a, "uncertainty"))) {
    cli_error(cmd, "--%s: an arm of two pressures (the paper's tables, their p1 x p2 grid); this arm has %d "
              "and plots s(t) and theta(t)", cli_has(&a, "validation") ? "validation" : cli_has(&a, "sweep") ? "sweep" : "uncertainty", m->np);
    arm_model_free(m);
    return EXIT_USAGE;
  }
  int rc = cli_has(&a, "validation")    ? plot_validation(cmd, &a, m, out)
           : cli_has(&a, "sweep")       ? plot_sweep(cmd, &a, m, out)
           : cli_has(&a, "uncertainty") ? plot_uncertainty(cmd, &a, m, out)
           : cli_has(&a, "compare-supply") ? plot_supply(cmd, &a, m, out)
                                        : plot_time(cmd, &a, m, out);
  arm_model_free(m);
  return rc;
}
