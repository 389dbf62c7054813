/* JSON documents of model results (the top of model/: it reads every layer below). The
 * strings returned are malloc'd; the caller frees them. */
#ifndef ARM_REPORT_H
#define ARM_REPORT_H

#include "analysis.h"
#include "equilibrium.h"
#include "validate.h"

/* The arm at q under pressures p into object o, for the equilibrium document and the
 * server's state alike: "arm", "pressures" (kPa), each pressure and readout under its
 * view name ("p1", "s", "theta_deg", "tip_x" | "p_J_A", "s_J", "kappa_J", ...), "q"
 * (the view's coordinates), "tip" (m; the view's axes: x, z for the planar arm, else x,
 * y, z), "modules" [{the module's coordinates by stem, its angles also in deg: s, theta,
 * theta_deg | s, bx, bx_deg, by, by_deg}], "sections" [{s (m), kappa (1/m), phi_deg,
 * theta_deg, tip [x, y, z]}], the paper's Fig. 3 parameters of each. */
struct cJSON;
void arm_json_add_arm(struct cJSON *o, const ArmModel *m, const double *q, const double *p_kpa);
/* Equilibrium result: the arm (above), then residual, iterations, continuation_steps. */
char *arm_json_equilibrium(const ArmModel *m, const double *q, const double *p_kpa,
                           const ArmEquilibrium *info);
/* A table of numbers: {"columns": [...], "rows": [[...], ...]}, unformatted, as cJSON
 * writes it. */
char *arm_json_table(const char *const *columns, int ncols, const double *rows, int nrows);
/* The same in parts, for a writer that streams the rows: the opening up to the rows'
 * "[" (malloc'd), one row "[...]" into out (at least 32 ncols + 3 bytes; its length),
 * and the close is "]}". */
char *arm_json_table_open(const char *const *columns, int ncols);
size_t arm_json_table_row(char *out, const double *row, int ncols);
/* armsim validate: {"rows": [...], "summary": {"table2": {...}, "table3": {...}}} */
char *arm_json_validation(const ArmParams *p, const ArmDataset *ds, const double *s_model,
                          const double *theta_model_deg);
/* armsim inverse: p1, p2 (kPa), the reached s (m), theta_deg, tip and reachable */
char *arm_json_inverse(double p1_kpa, double p2_kpa, const ArmShape *reached, int reachable);
/* armsim modes: {"arm", "pressures" (the planar arm's also as p1, p2), "modes":
 * [{eigenvalue, frequency_hz, damping_ratio, kind, coordinate, damper}]} */
char *arm_json_modes(const ArmModel *m, const double *p_kpa, const ArmMode *modes, int n);

#endif
