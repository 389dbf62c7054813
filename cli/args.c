/* Argument parsing, model resolution and all-or-nothing output for every command. */
#include "cli.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/farm.h"
#include "model/params_io.h"

static const CliOption model_options[] = {
    {"preset", "NAME", "paper | consistent (default consistent)"},
    {"arm", "KIND", "planar | section | octarm: the paper's planar section, one spatial section of 3 actuators, Octarm VI's 3 in series (default planar)"},
    {"sections", "S", "sections in series, 1..8 with --arm octarm (default: octarm 3, the others 1)"},
    {"modules", "N", "modules of each section, 1..200 (default 3)"},
    {"gravity", "on|off", "gravity along +z, 9.81 m/s^2, or none (default on)"},
    {"world", "FILE", "a world (JSON, data/worlds/): the arm, its gravity, loads, obstacles, objects, contact keys and the pressures it is shown at, laid over the preset; the options here and --params laid over it"},
    {"params", "FILE", "parameter document (JSON) laid over the preset (and the world)"},
    {"set", "KEY=VALUE", "set one parameter, repeatable (e.g. stiffness.k0=300, masses=0.1,0.1)"},
    {"tip-force", "FX,FY,FZ", "a force on the arm's tip, N, in the base frame (the planar arm: FY = 0)"},
    {"load", "K:FX,FY,FZ[:TX,TY,TZ][:local]", "a load at module K's tip (K 1..N over the arm, or tip): force N, torque N m, in the base frame or the tip's (local); repeatable, added to the document's loads"},
    {NULL, NULL, NULL},
};

void cli_error(const CliCommand *cmd, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "armsim %s: ", cmd->name);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

static void print_options(const CliOption *o, FILE *f) {
  for (; o && o->name; o++) {
    char left[64];
    snprintf(left, sizeof left, "--%s%s%s", o->name, o->arg ? " " : "", o->arg ? o->arg : "");
    fprintf(f, "  %-24s %s\n", left, o->help);
  }
}

void cli_print_help(const CliCommand *cmd, FILE *f) {
  fprintf(f, "usage: armsim %s %s\n\n%s\n\noptions:\n", cmd->name, cmd->usage, cmd->summary);
  print_options(cmd->options, f);
  if (cmd->model_options) {
    fprintf(f, "model options:\n");
    print_options(model_options, f);
  }
  fprintf(f, "  %-24s %s\n", "--help", "this text");
  if (cmd->lists_keys) {
    static char table[8192];
    arm_params_describe(table, sizeof table, 0);
    fprintf(f, "\nparameter keys (--set KEY=VALUE, --params FILE; key, unit, allowed, meaning):\n%s", table);
  }
}

static const CliOption *find(const CliOption *o, const char *name) {
  for (; o && o->name; o++)
    if (strcmp(o->name, name) == 0) return o;
  return NULL;
}

int cli_parse(const CliCommand *cmd, int argc, char **argv, CliArgs *a) {
  memset(a, 0, sizeof *a);
  for (int i = 0; i < argc; i++) {
    const char *arg = argv[i];
    if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
      cli_print_help(cmd, stdout);
      return 1;
    }
    if (strncmp(arg, "--", 2) != 0) {
      cli_error(cmd, "unexpected argument '%s' (see armsim %s --help)", arg, cmd->name);
      return -1;
    }
    const char *name = arg + 2;
    const CliOption *o = find(cmd->options, name);
    if (!o && cmd->model_options) o = find(model_options, name);
    if (!o) {
      cli_error(cmd, "unknown option '%s' (see armsim %s --help)", arg, cmd->name);
      return -1;
    }
    const char *value = "";
    if (o->arg) {
      if (i + 1 >= argc) {
        cli_error(cmd, "--%s needs a value (%s)", name, o->arg);
        return -1;
      }
      value = argv[++i];
    }
    /* the repeatable options, every value kept in order */
    const int set = !strcmp(name, "set"), load = !strcmp(name, "load");
    if (set || load) {
      const char **list = set ? a->sets : a->loads;
      int *n = set ? &a->nsets : &a->nloads;
      const int max = set ? CLI_MAX_SETS : ARM_MAX_LOADS;
      if (*n == max) {
        cli_error(cmd, "--%s: at most %d", name, max);
        return -1;
      }
      list[(*n)++] = value;
      continue;
    }
    int slot = a->count;
    for (int k = 0; k < a->count; k++)
      if (strcmp(a->names[k], name) == 0) slot = k;
    if (slot == a->count) {
      if (a->count == 64) return -1;
      a->count++;
    }
    a->names[slot] = o->name;
    a->values[slot] = value;
  }
  return 0;
}

const char *cli_get(const CliArgs *a, const char *name) {
  for (int k = 0; k < a->count; k++)
    if (strcmp(a->names[k], name) == 0) return a->values[k];
  return NULL;
}

int cli_has(const CliArgs *a, const char *name) { return cli_get(a, name) != NULL; }

int cli_number(const CliCommand *cmd, const CliArgs *a, const char *name, double def,
               double lo, double hi, const char *unit, double *out) {
  const char *v = cli_get(a, name);
  if (!v) {
    *out = def;
    return 0;
  }
  double x;
  if (arm_parse_double(v, &x) != 0 || x < lo || x > hi) {
    if (isfinite(lo) || isfinite(hi))
      cli_error(cmd, "--%s: '%s' is not a number in [%g, %g]%s%s", name, v, lo, hi,
                *unit ? " " : "", unit);
    else
      cli_error(cmd, "--%s: '%s' is not a finite number%s%s", name, v, *unit ? " of " : "", unit);
    return -1;
  }
  *out = x;
  return 0;
}

int cli_required_number(const CliCommand *cmd, const CliArgs *a, const char *name, double lo,
                        double hi, const char *unit, double *out) {
  if (!cli_has(a, name)) {
    cli_error(cmd, "--%s is required (%s in [%g, %g])", name, unit, lo, hi);
    return -1;
  }
  return cli_number(cmd, a, name, 0, lo, hi, unit, out);
}

int cli_list(const CliCommand *cmd, const CliArgs *a, const char *name, int n, double *out) {
  double v[ARM_MAX_COORD_NAMES + 1];
  const int k = arm_parse_list(cli_get(a, name), v, ARM_MAX_COORD_NAMES + 1);
  if (k != n) {
    cli_error(cmd, "--%s: expects %d finite numbers (one per coordinate of q) separated by commas", name, n);
    return -1;
  }
  memcpy(out, v, sizeof(double) * (size_t)n);
  return 0;
}

/* "K:FX,FY,FZ[:TX,TY,TZ][:local|world]" (K 1..N or tip) into l; -1 with a message */
static int parse_load(const char *opt, const char *text, ArmLoad *l, ArmError *err) {
  memset(l, 0, sizeof *l);
  char buf[256];
  snprintf(buf, sizeof buf, "%s", text);
  char *parts[4];
  int n = 0;
  for (char *c = buf, *next; c && n < 4; c = next) {
    next = strchr(c, ':');
    if (next) *next++ = '\0';
    parts[n++] = c;
  }
  const char *usage = "expects K:FX,FY,FZ[:TX,TY,TZ][:local] (K a module 1..N or tip; N, N m)";
  if (n < 2 || strchr(text, ':') == NULL) return arm_fail(err, opt, "%s: '%s' %s", opt, text, usage);
  int k;
  if (!strcmp(parts[0], "tip")) l->module = 0;
  else if (arm_parse_int(parts[0], &k) == 0 && k >= 1 && k <= ARM_MAX_MODULES) l->module = k;
  else return arm_fail(err, opt, "%s: '%s' is not a module (1..N or tip); %s", opt, parts[0], usage);
  int i = 2;
  if (arm_parse_list(parts[1], l->force, 4) != 3) return arm_fail(err, opt, "%s: '%s': the force %s", opt, text, usage);
  if (n > 2 && strcmp(parts[2], "local") && strcmp(parts[2], "world")) {
    if (arm_parse_list(parts[2], l->torque, 4) != 3) return arm_fail(err, opt, "%s: '%s': the torque %s", opt, text, usage);
    i = 3;
  }
  if (i < n) {
    if (strcmp(parts[i], "local") && strcmp(parts[i], "world"))
      return arm_fail(err, opt, "%s: '%s': the frame is local or world", opt, parts[i]);
    l->local = !strcmp(parts[i], "local");
    i++;
  }
  if (i != n) return arm_fail(err, opt, "%s: '%s' %s", opt, text, usage);
  return 0;
}

/* --tip-force and every --load, checked against the arm, after the document's loads */
static int cli_loads(const CliArgs *a, ArmParams *p, ArmError *err) {
  ArmLoad l[ARM_MAX_LOADS + 1];
  int n = 0;
  const char *tip = cli_get(a, "tip-force");
  if (tip && strchr(tip, ':'))
    return arm_fail(err, "--tip-force", "--tip-force: '%s' expects FX,FY,FZ (N, the base frame); --load takes torques and frames", tip);
  if (tip) {
    char spec[256];
    snprintf(spec, sizeof spec, "tip:%s", tip);
    if (parse_load("--tip-force", spec, &l[n], err)) {
      arm_fail(err, "--tip-force", "--tip-force: '%s' expects FX,FY,FZ (N, the base frame)", tip);
      return -1;
    }
    n++;
  }
  for (int i = 0; i < a->nloads; i++)
    if (parse_load("--load", a->loads[i], &l[n++], err)) return -1;
  if (!n) return 0;
  if (p->nloads + n > ARM_MAX_LOADS)
    return arm_fail(err, "--load", "--load: %d loads with the document's, at most %d", p->nloads + n, ARM_MAX_LOADS);
  if ((tip && arm_loads_check(p, l, 1, "--tip-force", err)) || arm_loads_check(p, l + !!tip, n - !!tip, "--load", err))
    return -1;
  memcpy(p->loads + p->nloads, l, sizeof *l * (size_t)n);
  p->nloads += n;
  return 0;
}

ArmModel *cli_model(const CliCommand *cmd, const CliArgs *a) {
  ArmParams p;
  ArmError err = {0};
  const char *preset = cli_get(a, "preset");
  if (arm_params_preset(&p, preset ? preset : "consistent", &err) != 0) goto bad;
  const char *world = cli_get(a, "world");
  ArmWorld w;
  if (world && arm_world_load_file(&p, world, &w, &err) != 0) goto bad;
  const char *file = cli_get(a, "params");
  if (file && arm_params_load_file(&p, file, &err) != 0) goto bad;
  const char *arm = cli_get(a, "arm"), *secs = cli_get(a, "sections"), *mods = cli_get(a, "modules");
  if (arm && arm_params_set_name(&p, "arm", arm, &err)) { /* the key table's names */
    arm_error_prefix(&err, "--");
    goto bad;
  }
  int n;
  if (secs && (arm_parse_int(secs, &n) != 0 || arm_params_set_sections(&p, n, &err))) {
    if (!err.message[0]) arm_fail(&err, "sections", "sections: '%s' is not a whole number", secs);
    arm_error_prefix(&err, "--");
    goto bad;
  }
  if (mods) {
    if (arm_parse_int(mods, &n) != 0 || n < 1 || n > ARM_MAX_SECTION_MODULES) {
      arm_fail(&err, "--modules", "--modules: '%s' is outside 1..%d (modules of each section)", mods,
               ARM_MAX_SECTION_MODULES);
      goto bad;
    }
    arm_params_set_section_modules(&p, n);
  }
  const char *grav = cli_get(a, "gravity");
  if (grav) { /* hanging, or none */
    if (strcmp(grav, "on") && strcmp(grav, "off")) {
      arm_fail(&err, "--gravity", "--gravity: '%s' is not one of on, off", grav);
      goto bad;
    }
    p.gravity_vector[0] = p.gravity_vector[1] = 0;
    p.gravity_vector[2] = strcmp(grav, "on") ? 0 : 9.81;
  }
  for (int i = 0; i < a->nsets; i++) {
    const char *eq = strchr(a->sets[i], '=');
    char key[64];
    if (!eq || eq == a->sets[i] || (size_t)(eq - a->sets[i]) >= sizeof key) {
      arm_fail(&err, "--set", "--set: '%s' is not KEY=VALUE", a->sets[i]);
      goto bad;
    }
    memcpy(key, a->sets[i], (size_t)(eq - a->sets[i]));
    key[eq - a->sets[i]] = '\0';
    if (arm_params_set(&p, key, eq + 1, &err) != 0) goto bad;
  }
  if (cli_loads(a, &p, &err)) goto bad;
  if (strcmp(p.preset, "paper") == 0 && p.actuation == ARM_ACT_PAPER && p.sections[0].modules != 3)
    fprintf(stderr, "armsim %s: warning: the paper's actuation (eqs. 7-12) is not consistent "
                    "across N; its force scaling was made for 3 modules\n", cmd->name);
  ArmModel *m = arm_model_create(&p, &err);
  if (m && m->contact && !cli_has(a, "q0")) { /* the start: the straight rest state (simulate checks --q0) */
    ArmData *d = arm_data_create(m);
    const int rc = !d || arm_check_clear(m, d, d->q, "the arm's straight rest state", &err);
    arm_data_free(d);
    if (rc) {
      arm_model_free(m);
      m = NULL;
    }
  }
  if (m) return m;
bad:
  cli_error(cmd, "%s", err.message);
  return NULL;
}

int cli_world_pressures(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, double *p) {
  const char *file = cli_get(a, "world");
  if (!file) return 0;
  ArmParams scratch; /* the world read again for its pressures: cli_model built the model */
  ArmWorld w;
  ArmError err;
  if (arm_params_preset(&scratch, "consistent", &err) || arm_world_load_file(&scratch, file, &w, &err)) {
    cli_error(cmd, "%s", err.message);
    return -1;
  }
  if (w.npressures == 0) return 0;
  if (w.npressures != m->np) {
    cli_error(cmd, "--world: %s: pressures: %d given, this arm has %d", file, w.npressures, m->np);
    return -1;
  }
  if (arm_check_pressure_vector(m, w.pressures, "--world pressures ", &err)) {
    cli_error(cmd, "%s", err.message);
    return -1;
  }
  memcpy(p, w.pressures, sizeof(double) * (size_t)m->np);
  return 1;
}

int cli_pressure_vector(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, double *p) {
  const ArmView *v = &m->view;
  char names[64];
  snprintf(names, sizeof names, m->np == 2 ? "%s,%s" : "%s,...,%s: each section's actuators in turn",
           v->pressure[0], v->pressure[m->np - 1]);
  if (cli_has(a, "world") && !cli_has(a, "pressures") && !cli_has(a, "p1") && !cli_has(a, "p2")) {
    /* a world's own; one that names none is at p_atm (its arm at rest) */
    for (int i = 0; i < m->np; i++) p[i] = m->par.p_atm;
    return cli_world_pressures(cmd, a, m, p) < 0 ? -1 : 0;
  }
  if (!cli_has(a, "pressures")) {
    if (m->np == 2) return cli_pressures(cmd, a, m, &p[0], &p[1]);
    cli_error(cmd, "--pressures is required (%d values %s, kPa absolute in [%g, %g])", m->np, names,
              m->par.p_min, m->par.p_max);
    return -1;
  }
  double x[ARM_MAX_PRESSURES + 1];
  const int k = arm_parse_list(cli_get(a, "pressures"), x, ARM_MAX_PRESSURES + 1);
  if (k != m->np) {
    cli_error(cmd, "--pressures: expects %d finite numbers (kPa, %s), separated by commas", m->np, names);
    return -1;
  }
  ArmError err;
  if (arm_check_pressure_vector(m, x, "--pressures ", &err)) {
    cli_error(cmd, "%s", err.message);
    return -1;
  }
  memcpy(p, x, sizeof(double) * (size_t)k);
  return 0;
}

int cli_pressures(const CliCommand *cmd, const CliArgs *a, const ArmModel *m, double *p1,
                  double *p2) {
  static const char *const names[2] = {"--p1", "--p2"};
  double v[2];
  for (int i = 0; i < 2; i++) {
    if (!cli_has(a, names[i] + 2)) {
      cli_error(cmd, "%s is required (kPa absolute in [%g, %g])", names[i], m->par.p_min, m->par.p_max);
      return -1;
    }
    if (cli_number(cmd, a, names[i] + 2, 0, -INFINITY, INFINITY, "kPa", &v[i])) return -1;
  }
  ArmError err;
  if (arm_params_check_pressures(&m->par, v, 2, names, &err)) {  /* the model's own check */
    cli_error(cmd, "%s", err.message);
    return -1;
  }
  *p1 = v[0];
  *p2 = v[1];
  return 0;
}

/* under armsim-mpi the output is rank 0's: the other ranks write theirs to /dev/null and
 * commit nothing (mpi/farm_mpi.c) */
FILE *cli_output_begin(CliOutput *o, const char *path) {
  memset(o, 0, sizeof *o);
  o->path = path;
  o->mem = arm_farm_rank() > 0 ? fopen("/dev/null", "w") : open_memstream(&o->buf, &o->len);
  return o->mem;
}

void cli_output_abort(CliOutput *o) {
  if (o->mem) fclose(o->mem);
  free(o->buf);
  memset(o, 0, sizeof *o);
}

int cli_output_commit_pair(const CliCommand *cmd, CliOutput *a, const char *a_opt, CliOutput *b, const char *b_opt) {
  /* both files written beside their names first, then both renamed: a failure in either
   * leaves neither (stdout, if one is, written last) */
  CliOutput *o[2] = {a, b};
  const char *opt[2] = {a_opt, b_opt};
  char tmp[2][4096] = {"", ""};
  ArmError err = {0};
  int ok = 1;
  for (int i = 0; i < 2; i++) {
    fclose(o[i]->mem);
    o[i]->mem = NULL;
  }
  if (arm_farm_rank() > 0) return 0;
  for (int i = 0; i < 2 && ok; i++) {
    if (!o[i]->path || !strcmp(o[i]->path, "-")) continue;
    if (arm_temp_path(opt[i], o[i]->path, "", tmp[i], sizeof tmp[i], &err)) { ok = 0; break; }
    FILE *f = fopen(tmp[i], "wb");
    if (!f) {
      arm_fail(&err, opt[i], "%s: cannot write '%s'", opt[i], o[i]->path);
      tmp[i][0] = '\0';
      ok = 0;
      break;
    }
    ok = fwrite(o[i]->buf, 1, o[i]->len, f) == o[i]->len;
    ok &= fclose(f) == 0;
    if (!ok) arm_fail(&err, opt[i], "%s: cannot write '%s'", opt[i], o[i]->path);
  }
  for (int i = 0; i < 2; i++) {
    if (!tmp[i][0]) continue;
    if (!ok) remove(tmp[i]);
    else if (arm_temp_commit(opt[i], tmp[i], o[i]->path, 1, &err)) ok = 0;
  }
  for (int i = 0; i < 2 && ok; i++)
    if ((!o[i]->path || !strcmp(o[i]->path, "-")) && (fwrite(o[i]->buf, 1, o[i]->len, stdout) != o[i]->len || fflush(stdout)))
      ok = 0;
  if (!ok && err.message[0]) cli_error(cmd, "%s", err.message);
  for (int i = 0; i < 2; i++) {
    free(o[i]->buf);
    o[i]->buf = NULL;
  }
  return ok ? 0 : -1;
}

int cli_output_commit(const CliCommand *cmd, CliOutput *o) {
  fclose(o->mem);
  o->mem = NULL;
  if (arm_farm_rank() > 0) return 0;
  int rc = 0;
  if (!o->path || strcmp(o->path, "-") == 0) {
    if (fwrite(o->buf, 1, o->len, stdout) != o->len || fflush(stdout) != 0) rc = -1;
  } else {
    ArmError err;
    if (arm_write_file_atomic("--out", o->path, o->buf, o->len, &err)) {
      cli_error(cmd, "%s", err.message);
      rc = -1;
    }
  }
  free(o->buf);
  o->buf = NULL;
  return rc;
}

ArmModel *cli_start(const CliCommand *cmd, int argc, char **argv, CliArgs *a,
                    const char *formats, const char **fmt, int *rc) {
  int r = cli_parse(cmd, argc, argv, a);
  *rc = r > 0 ? EXIT_OK : EXIT_USAGE;
  if (r) return NULL;
  if (formats) {
    const char *f = cli_get(a, "format");
    size_t def_len = strcspn(formats, "|");
    int ok = !f;
    for (const char *c = formats; f && *c;) {
      size_t len = strcspn(c, "|");
      if (len == strlen(f) && !strncmp(c, f, len)) ok = 1;
      c += len + (c[len] == '|');
    }
    if (!ok) {
      cli_error(cmd, "--format: '%s' is not one of %s", f, formats);
      return NULL;
    }
    /* the default, the first name in the list, as a string of its own */
    static const char *const names[] = {"text", "json", "csv"};
    const char *def = names[0];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
      if (strlen(names[i]) == def_len && !strncmp(formats, names[i], def_len)) def = names[i];
    *fmt = f ? f : def;
  }
  return cli_model(cmd, a);
}

int cli_run_model(const CliCommand *cmd, int argc, char **argv, const char *formats, CliModelBody body) {
  CliArgs a;
  const char *fmt = NULL;
  int rc;
  ArmModel *m = cli_start(cmd, argc, argv, &a, formats, &fmt, &rc);
  if (!m) return rc;
  ArmData *d = arm_data_create(m);
  rc = d ? body(cmd, &a, fmt, m, d) : EXIT_SOLVER;
  if (!d) cli_error(cmd, "out of memory for the model's data");
  arm_data_free(d);
  arm_model_free(m);
  return rc;
}
