/* Figures with axes, through PLplot's cairo PNG driver (render/plot.c, the one PLplot
 * user). Each writes its PNG whole or not at all. PLplot keeps global state: call these
 * from one thread (the CLI), never from server workers. */
#ifndef ARM_PLOT_H
#define ARM_PLOT_H

#include "model/validate.h"

/* s (m) and theta (deg) against t (s), n samples */
int arm_plot_time(const char *path, const char *title, const double *t, const double *s,
                  const double *theta_deg, int n, ArmError *err);

/* the ideal supply's s and theta against the valve's (n samples each), and the valve's
 * chamber pressures P[i n + k] against their commands Pc (kPa, np of each, named) */
int arm_plot_supply(const char *path, const char *title, const double *t, const double *s_ideal,
                    const double *s_valve, const double *th_ideal, const double *th_valve, const double *P,
                    const double *Pc, int np, const char *const *names, int n, ArmError *err);

/* measured vs the paper's model vs ours, for each table in the data */
int arm_plot_validation(const char *path, const char *preset, const ArmDataset *ds,
                        const double *s_model, const double *theta_model_deg, ArmError *err);

/* tip positions (x, z in m) on a G x G grid of (p1, p2): tip[2 (i G + j)], p1 index i */
int arm_plot_workspace(const char *path, const char *title, const double *tip, int grid,
                       double p_min, double p_max, ArmError *err);

/* the same with each point's uncertainty band: band[4 k ..] = tip x's 5th and 95th
 * percentiles, then tip z's (m), drawn as a cross of bars under the grid's lines */
int arm_plot_workspace_band(const char *path, const char *title, const double *tip, const double *band,
                            int grid, double p_min, double p_max, ArmError *err);

#endif
