/* JSON documents of model results over cJSON 1.7: equilibria, tables, validation,
 * inverse statics and modes, for the CLI and the server alike. */
#include "report.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static cJSON *number_array(const double *v, int n) { return cJSON_CreateDoubleArray(v, n); }

void arm_json_add_arm(cJSON *o, const ArmModel *m, const double *q, const double *p) {
  const ArmView *v = &m->view;
  ArmSectionShape sh[ARM_MAX_SECTIONS];
  arm_section_shapes(m, q, sh);
  double user[ARM_MAX_COORD_NAMES], tip[3], read[ARM_MAX_READOUTS];
  arm_q_to_view(m, q, user);
  arm_readouts(m, q, read);
  for (int i = 0; i < v->ntip; i++) tip[i] = sh[m->nsec - 1].tip[v->tip_axis[i]];
  cJSON_AddStringToObject(o, "arm", arm_kind_name(m->arm));
  cJSON_AddItemToObject(o, "pressures", number_array(p, m->np));
  /* each pressure and readout under its own name too, as the tables name them: p1, s,
   * theta_deg (the planar arm) | p_J_A, s_J, kappa_J, phi_deg_J; tip_x ... */
  for (int i = 0; i < m->np; i++) cJSON_AddNumberToObject(o, v->pressure[i], p[i]);
  for (int r = 0; r < v->nread; r++) cJSON_AddNumberToObject(o, v->read[r].name, read[r]);
  cJSON_AddItemToObject(o, "q", number_array(user, v->ncoord));
  cJSON_AddItemToObject(o, "tip", number_array(tip, v->ntip));
  /* each module's coordinates by their stems, its angles in degrees too */
  cJSON *mods = cJSON_AddArrayToObject(o, "modules");
  for (int k = 0; k < m->n; k++) {
    cJSON *e = cJSON_CreateObject();
    const double *qk = q + m->qadr[k];
    for (int g = 0; g < v->nstem; g++) {
      const double x = g < m->nv[k] ? qk[g] : 0; /* a two-actuator section's by: 0 */
      cJSON_AddNumberToObject(e, v->stem[g], x);
      if (g > 0) {
        char deg[16];
        snprintf(deg, sizeof deg, "%s_deg", v->stem[g]);
        cJSON_AddNumberToObject(e, deg, x * 180.0 / M_PI);
      }
    }
    cJSON_AddItemToArray(mods, e);
  }
  cJSON *secs = cJSON_AddArrayToObject(o, "sections");
  for (int j = 0; j < m->nsec; j++) {
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "s", sh[j].s);
    cJSON_AddNumberToObject(e, "kappa", sh[j].kappa);
    cJSON_AddNumberToObject(e, "phi_deg", sh[j].phi * 180.0 / M_PI);
    cJSON_AddNumberToObject(e, "theta_deg", sh[j].theta * 180.0 / M_PI);
    cJSON_AddItemToObject(e, "tip", number_array(sh[j].tip, 3));
    cJSON_AddItemToArray(secs, e);
  }
}

char *arm_json_equilibrium(const ArmModel *m, const double *q, const double *p,
                           const ArmEquilibrium *info) {
  cJSON *o = cJSON_CreateObject();
  arm_json_add_arm(o, m, q, p);
  cJSON_AddNumberToObject(o, "residual", info->residual);
  cJSON_AddNumberToObject(o, "iterations", info->iterations);
  cJSON_AddNumberToObject(o, "continuation_steps", info->continuation);
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_table_open(const char *const *columns, int ncols) {
  cJSON *names = cJSON_CreateStringArray(columns, ncols);
  char *head = names ? cJSON_PrintUnformatted(names) : NULL;
  cJSON_Delete(names);
  if (!head) return NULL;
  char *s = malloc(strlen(head) + 24);
  if (s) sprintf(s, "{\"columns\":%s,\"rows\":[", head);
  cJSON_free(head);
  return s;
}

size_t arm_json_table_row(char *out, const double *row, int ncols) {
  char *o = out;
  *o++ = '[';
  for (int c = 0; c < ncols; c++) {
    if (c) *o++ = ',';
    o += arm_format_json_number(row[c], o);
  }
  *o++ = ']';
  *o = 0;
  return (size_t)(o - out);
}

char *arm_json_table(const char *const *columns, int ncols, const double *rows, int nrows) {
  /* as cJSON_PrintUnformatted writes it, the rows without its tree (a node and a printf
   * and a scanf per number: most of a long run's time): the names by cJSON, the
   * numbers by arm_format_json_number */
  char *head = arm_json_table_open(columns, ncols);
  if (!head) return NULL;
  const size_t hl = strlen(head);
  char *s = malloc(hl + 3 + (size_t)nrows * ((size_t)ncols * 32 + 4)), *o = s;
  if (s) {
    memcpy(o, head, hl);
    o += hl;
    for (int i = 0; i < nrows; i++) {
      if (i) *o++ = ',';
      o += arm_json_table_row(o, rows + (size_t)i * ncols, ncols);
    }
    strcpy(o, "]}");
  }
  free(head);
  return s;
}

static cJSON *rms_object(ArmTableRms r) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "rows", r.rows);
  cJSON_AddNumberToObject(o, "rms_s_paper_mm", r.s_paper_mm);
  cJSON_AddNumberToObject(o, "rms_theta_paper_deg", r.theta_paper_deg);
  cJSON_AddNumberToObject(o, "rms_s_model_mm", r.s_model_mm);
  cJSON_AddNumberToObject(o, "rms_theta_model_deg", r.theta_model_deg);
  return o;
}

char *arm_json_validation(const ArmParams *p, const ArmDataset *ds, const double *s_model,
                          const double *theta_model_deg) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "preset", p->preset);
  cJSON_AddNumberToObject(o, "modules", p->sections[0].modules);
  cJSON *rows = cJSON_AddArrayToObject(o, "rows");
  for (int i = 0; i < ds->n; i++) {
    const ArmMeasurement *r = &ds->rows[i];
    cJSON *row = cJSON_CreateObject();
    cJSON_AddNumberToObject(row, "p1", r->p1);
    cJSON_AddNumberToObject(row, "p2", r->p2);
    cJSON_AddNumberToObject(row, "gravity", r->gravity);
    cJSON_AddNumberToObject(row, "s_measured", r->s);
    cJSON_AddNumberToObject(row, "theta_measured", r->theta_deg);
    cJSON_AddNumberToObject(row, "s_paper", r->s_paper);   /* NaN prints as null */
    cJSON_AddNumberToObject(row, "theta_paper", r->theta_paper_deg);
    cJSON_AddNumberToObject(row, "s_model", s_model[i]);
    cJSON_AddNumberToObject(row, "theta_model", theta_model_deg[i]);
    cJSON_AddItemToArray(rows, row);
  }
  cJSON *sum = cJSON_AddObjectToObject(o, "summary");
  cJSON_AddItemToObject(sum, "table2", rms_object(arm_table_rms(ds, 1, s_model, theta_model_deg)));
  cJSON_AddItemToObject(sum, "table3", rms_object(arm_table_rms(ds, 0, s_model, theta_model_deg)));
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_inverse(double p1_kpa, double p2_kpa, const ArmShape *reached, int reachable) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "p1", p1_kpa);
  cJSON_AddNumberToObject(o, "p2", p2_kpa);
  cJSON_AddNumberToObject(o, "s", reached->s);
  cJSON_AddNumberToObject(o, "theta_deg", reached->theta * 180.0 / M_PI);
  cJSON_AddItemToObject(o, "tip", number_array(reached->tip, 2));
  cJSON_AddBoolToObject(o, "reachable", reachable);
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

char *arm_json_modes(const ArmModel *m, const double *p, const ArmMode *modes, int n) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "arm", arm_kind_name(m->arm));
  cJSON_AddItemToObject(o, "pressures", number_array(p, m->np));
  for (int i = 0; i < m->np; i++) cJSON_AddNumberToObject(o, m->view.pressure[i], p[i]); /* by name too */
  cJSON *list = cJSON_AddArrayToObject(o, "modes");
  for (int k = 0; k < n; k++) {
    cJSON *e = cJSON_CreateObject();
    double ev[2] = {modes[k].re, modes[k].im};
    char name[16];
    cJSON_AddItemToObject(e, "eigenvalue", number_array(ev, 2));
    cJSON_AddNumberToObject(e, "frequency_hz", modes[k].frequency_hz);
    cJSON_AddNumberToObject(e, "damping_ratio", modes[k].damping_ratio);
    /* a real eigenvalue is half of an overdamped pair, not an oscillation */
    cJSON_AddStringToObject(e, "kind", modes[k].im > 0 ? "oscillatory" : "real");
    cJSON_AddStringToObject(e, "coordinate", arm_coordinate_name(m, modes[k].coordinate, name, sizeof name));
    cJSON_AddStringToObject(e, "damper", arm_damper_name(modes[k].damper));
    cJSON_AddItemToArray(list, e);
  }
  char *s = cJSON_Print(o);
  cJSON_Delete(o);
  return s;
}

