/* PLplot, cairo PNG driver. */
#include "plot.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { C_BG, C_INK, C_MEAS, C_PAPER, C_OURS, C_GRID, C_P1, C_P2 };

static int begin(const char *path, char *tmp, int tmp_sz, const char *geometry, int nx, int ny,
                 ArmError *err) {
  if (arm_temp_path("--out", path, ".png", tmp, (size_t)tmp_sz, err)) return -1;
  FILE *probe = fopen(tmp, "wb");
  if (!probe) return arm_fail(err, "--out", "--out: cannot write '%s'", path);
  fclose(probe);
  plsdev("pngcairo");
  plsfnam(tmp);
  plsetopt("geometry", geometry);
  plscol0(C_BG, 255, 255, 255);
  plscol0(C_INK, 30, 32, 38);
  plscol0(C_MEAS, 30, 32, 38);
  plscol0(C_PAPER, 214, 96, 77);
  plscol0(C_OURS, 33, 145, 140);   /* viridis' middle */
  plscol0(C_GRID, 205, 208, 214);
  plscol0(C_P1, 68, 1, 84);
  plscol0(C_P2, 253, 231, 37);
  plssub(nx, ny);
  plinit();
  plfontld(1);
  return 0;
}

static int finish(const char *path, const char *tmp, ArmError *err) {
  plend();
  return arm_temp_commit("--out", tmp, path, 1, err);
}

static void range(const double *v, int n, double *lo, double *hi) {
  *lo = INFINITY;
  *hi = -INFINITY;
  for (int i = 0; i < n; i++)
    if (isfinite(v[i])) {
      if (v[i] < *lo) *lo = v[i];
      if (v[i] > *hi) *hi = v[i];
    }
  if (!(*hi > *lo)) {
    double c = isfinite(*lo) ? *lo : 0;
    *lo = c - 1;
    *hi = c + 1;
  }
  double pad = 0.06 * (*hi - *lo);
  *lo -= pad;
  *hi += pad;
}

static void panel(double x0, double x1, double y0, double y1, const char *xl, const char *yl,
                  const char *title) {
  pladv(0);
  plvsta();
  plwind(x0, x1, y0, y1);
  plcol0(C_GRID);
  plbox("g", 0, 0, "g", 0, 0);
  plcol0(C_INK);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab(xl, yl, title);
}

int arm_plot_time(const char *path, const char *title, const double *t, const double *s,
                  const double *th, int n, ArmError *err) {
  char tmp[4200];
  if (begin(path, tmp, sizeof tmp, "900x700", 1, 2, err)) return -1;
  double lo, hi;
  range(s, n, &lo, &hi);
  panel(t[0], t[n - 1], lo, hi, "t (s)", "s (m)", title);
  plcol0(C_OURS);
  plwidth(2);
  plline(n, t, s);
  plwidth(1);
  range(th, n, &lo, &hi);
  panel(t[0], t[n - 1], lo, hi, "t (s)", "#gh (deg)", "");
  plcol0(C_OURS);
  plwidth(2);
  plline(n, t, th);
  plwidth(1);
  return finish(path, tmp, err);
}

int arm_plot_supply(const char *path, const char *title, const double *t, const double *si, const double *sv,
                    const double *thi, const double *thv, const double *P, const double *Pc, int np,
                    const char *const *names, int n, ArmError *err) {
  char tmp[4200];
  if (begin(path, tmp, sizeof tmp, "900x1000", 1, 3, err)) return -1;
  const double *pair[2][2] = {{si, sv}, {thi, thv}};
  const char *ylab[2] = {"s (m)", "#gh (deg)"};
  for (int c = 0; c < 2; c++) {
    double lo, hi, lo2, hi2;
    range(pair[c][0], n, &lo, &hi);
    range(pair[c][1], n, &lo2, &hi2);
    panel(t[0], t[n - 1], fmin(lo, lo2), fmax(hi, hi2), "t (s)", ylab[c], c ? "" : title);
    plwidth(2);
    plcol0(C_PAPER);
    plline(n, t, pair[c][0]);
    plcol0(C_OURS);
    plline(n, t, pair[c][1]);
    plwidth(1);
    plcol0(C_INK);
    if (!c) plmtex("t", -1.5, 0.98, 1, "red: ideal supply, teal: valve supply");
  }
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < np; i++) {
    double a, b;
    range(P + (size_t)i * n, n, &a, &b);
    lo = fmin(lo, a), hi = fmax(hi, b);
    range(Pc + (size_t)i * n, n, &a, &b);
    lo = fmin(lo, a), hi = fmax(hi, b);
  }
  panel(t[0], t[n - 1], lo, hi, "t (s)", "p (kPa)", "the valve's chambers (solid) and their commands (dashed)");
  for (int i = 0; i < np; i++) {
    plcol0(i % 2 ? C_OURS : C_P1);
    plwidth(2);
    pllsty(1);
    plline(n, t, P + (size_t)i * n);
    pllsty(2);
    plwidth(1);
    plline(n, t, Pc + (size_t)i * n);
    pllsty(1);
    plptex(t[n - 1] - 0.02 * (t[n - 1] - t[0]), P[(size_t)i * n + n - 1] + 0.02 * (hi - lo), 1, 0, 1, names[i]);
  }
  return finish(path, tmp, err);
}

/* one table's column (s or theta) of measured, paper and ours against the row number */
static void validation_panel(const ArmDataset *ds, int gravity, int which, const double *sm,
                             const double *tm, const char *title) {
  double x[ARM_DATASET_MAX_ROWS > 512 ? 512 : ARM_DATASET_MAX_ROWS], y[3][512];
  int k = 0;
  for (int i = 0; i < ds->n && k < 512; i++) {
    const ArmMeasurement *r = &ds->rows[i];
    if (r->gravity != gravity) continue;
    x[k] = k + 1;
    y[0][k] = which ? r->theta_deg : r->s;
    y[1][k] = which ? r->theta_paper_deg : r->s_paper;
    y[2][k] = which ? tm[i] : sm[i];
    k++;
  }
  if (!k) return;
  double all[3 * 512], lo, hi;
  for (int c = 0; c < 3; c++) memcpy(all + c * k, y[c], sizeof(double) * (size_t)k);
  range(all, 3 * k, &lo, &hi);
  panel(0.5, k + 0.5, lo, hi, "row", which ? "#gh (deg)" : "s (m)", title);
  static const int col[3] = {C_MEAS, C_PAPER, C_OURS}, sym[3] = {4, 6, 7};
  for (int c = 0; c < 3; c++) {
    double px[512], py[512];
    int m = 0;
    for (int i = 0; i < k; i++)
      if (isfinite(y[c][i])) {
        px[m] = x[i];
        py[m] = y[c][i];
        m++;
      }
    plcol0(col[c]);
    plssym(0, 1.4);
    plpoin(m, px, py, sym[c]);
  }
  /* legend: each series' symbol and name, top left inside the frame */
  static const char *const names[3] = {"measured", "paper's model", "ours"};
  for (int c = 0; c < 3; c++) {
    double lx = 0.5 + 0.06 * k, ly = hi - (0.08 + 0.08 * c) * (hi - lo);
    plcol0(col[c]);
    plpoin(1, &lx, &ly, sym[c]);
    plptex(lx + 0.05 * k, ly, 1, 0, 0, names[c]);
  }
}

int arm_plot_validation(const char *path, const char *preset, const ArmDataset *ds,
                        const double *sm, const double *tm, ArmError *err) {
  char tmp[4200], t[4][96];
  if (begin(path, tmp, sizeof tmp, "1100x800", 2, 2, err)) return -1;
  snprintf(t[0], sizeof t[0], "Table II (gravity): s, %s", preset);
  snprintf(t[1], sizeof t[1], "Table II (gravity): #gh, %s", preset);
  snprintf(t[2], sizeof t[2], "Table III (no gravity): s, %s", preset);
  snprintf(t[3], sizeof t[3], "Table III (no gravity): #gh, %s", preset);
  validation_panel(ds, 1, 0, sm, tm, t[0]);
  validation_panel(ds, 1, 1, sm, tm, t[1]);
  validation_panel(ds, 0, 0, sm, tm, t[2]);
  validation_panel(ds, 0, 1, sm, tm, t[3]);
  return finish(path, tmp, err);
}

/* the workspace: the nominal tips' grid lines, under them (band given) each point's
 * 5-95 % ranges of tip x and of tip z as a cross of bars */
static int workspace(const char *path, const char *title, const double *tip, const double *band, int G,
                     double p_min, double p_max, const char *extra, ArmError *err) {
  char tmp[4200];
  if (G < 2 || G > 100) return arm_fail(err, "--grid", "--grid: %d is outside 2..100", G);
  if (begin(path, tmp, sizeof tmp, "800x800", 1, 1, err)) return -1;
  static double xs[3 * 100 * 100], zs[3 * 100 * 100];
  double lo_x, hi_x, lo_z, hi_z;
  int n = 0;
  for (int k = 0; k < G * G; k++) {
    xs[n] = tip[2 * k];
    zs[n++] = tip[2 * k + 1];
    if (band) { /* the bands inside the frame too */
      xs[n] = band[4 * k], zs[n++] = band[4 * k + 2];
      xs[n] = band[4 * k + 1], zs[n++] = band[4 * k + 3];
    }
  }
  range(xs, n, &lo_x, &hi_x);
  range(zs, n, &lo_z, &hi_z);
  for (int k = 0; k < G * G; k++) {
    xs[k] = tip[2 * k];
    zs[k] = tip[2 * k + 1];
  }
  /* equal scales, z increasing downward as the arm hangs */
  double span = fmax(hi_x - lo_x, hi_z - lo_z) / 2, cx = (lo_x + hi_x) / 2, cz = (lo_z + hi_z) / 2;
  pladv(0);
  plvpas(0.12, 0.92, 0.1, 0.9, 1.0);
  plwind(cx - span, cx + span, cz + span, cz - span);
  plcol0(C_GRID);
  plbox("g", 0, 0, "g", 0, 0);
  plcol0(C_INK);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab("tip x (m)", "tip z (m, down)", title);
  if (band) {
    plcol0(C_PAPER);
    plwidth(3);
    for (int k = 0; k < G * G; k++) {
      const double bx[2] = {band[4 * k], band[4 * k + 1]}, bz[2] = {zs[k], zs[k]};
      const double vx[2] = {xs[k], xs[k]}, vz[2] = {band[4 * k + 2], band[4 * k + 3]};
      if (bx[1] > bx[0]) plline(2, bx, bz);
      if (vz[1] > vz[0]) plline(2, vx, vz);
    }
    plwidth(1);
  }
  double lx[100], lz[100];
  for (int i = 0; i < G; i++) {  /* constant p1 */
    for (int j = 0; j < G; j++) { lx[j] = xs[i * G + j]; lz[j] = zs[i * G + j]; }
    plcol0(C_P1);
    plline(G, lx, lz);
  }
  for (int j = 0; j < G; j++) {  /* constant p2 */
    for (int i = 0; i < G; i++) { lx[i] = xs[i * G + j]; lz[i] = zs[i * G + j]; }
    plcol0(C_OURS);
    plline(G, lx, lz);
  }
  plcol0(C_INK);
  plssym(0, 0.8);
  plpoin(G * G, xs, zs, 17);
  char note[256];
  snprintf(note, sizeof note, "%d x %d pressures in [%.0f, %.0f] kPa; purple: constant p1, teal: constant p2%s",
           G, G, p_min, p_max, extra ? extra : "");
  plschr(0, 0.7);
  plmtex("b", 6.0, 0.5, 0.5, note);
  return finish(path, tmp, err);
}

int arm_plot_workspace(const char *path, const char *title, const double *tip, int G,
                       double p_min, double p_max, ArmError *err) {
  return workspace(path, title, tip, NULL, G, p_min, p_max, NULL, err);
}

int arm_plot_workspace_band(const char *path, const char *title, const double *tip, const double *band,
                            int G, double p_min, double p_max, ArmError *err) {
  return workspace(path, title, tip, band, G, p_min, p_max, "; red: the tip's 5-95 %", err);
}
