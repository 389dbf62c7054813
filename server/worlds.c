/* The worlds of a directory (worlds.h). */
#include "worlds.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define WORLD_FILE_MAX (1L << 20) /* bytes, as arm_world_load_file */

typedef struct WorldFile { char stem[64]; } WorldFile;

static int by_stem(const void *a, const void *b) {
  return strcmp(((const WorldFile *)a)->stem, ((const WorldFile *)b)->stem);
}

/* the *.json regular files of dir, their stems in name order; their count */
static int world_files(const char *dir, WorldFile *out, int max) {
  DIR *d = dir ? opendir(dir) : NULL;
  if (!d) return 0;
  int n = 0;
  for (struct dirent *e; (e = readdir(d)) && n < max;) {
    const size_t len = strlen(e->d_name);
    if (len <= 5 || len - 5 >= sizeof out->stem || strcmp(e->d_name + len - 5, ".json") || e->d_name[0] == '.')
      continue;
    char path[4096];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    if (stat(path, &st) || !S_ISREG(st.st_mode)) continue;
    memcpy(out[n].stem, e->d_name, len - 5);
    out[n].stem[len - 5] = '\0';
    n++;
  }
  closedir(d);
  qsort(out, (size_t)n, sizeof *out, by_stem);
  return n;
}

/* file stem of dir laid over p into w; 0, or -1 with err. Its name (the document's, else
 * the stem) into name either way (the stem when the file does not read). */
static int read_world(const char *dir, const char *stem, ArmParams *p, ArmWorld *w, char *name, size_t name_sz,
                      ArmError *err) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s.json", dir, stem);
  snprintf(name, name_sz, "%s", stem);
  memset(w, 0, sizeof *w);
  char *text = arm_read_text_file("world", path, WORLD_FILE_MAX, err);
  if (!text) return -1;
  const int rc = arm_world_apply_json(p, text, w, err);
  free(text);
  if (w->name[0]) snprintf(name, name_sz, "%s", w->name);
  return rc;
}

char *arm_worlds_json(const char *dir) {
  WorldFile *f = malloc(sizeof(WorldFile) * ARM_WORLDS_MAX);
  cJSON *root = cJSON_CreateObject();
  cJSON *list = cJSON_AddArrayToObject(root, "worlds");
  const int n = f ? world_files(dir, f, ARM_WORLDS_MAX) : 0;
  for (int i = 0; i < n; i++) {
    ArmParams p;
    ArmWorld w;
    ArmError err = {0};
    char name[64];
    int rc = arm_params_preset(&p, "consistent", &err);
    if (rc == 0) rc = read_world(dir, f[i].stem, &p, &w, name, sizeof name, &err);
    else snprintf(name, sizeof name, "%s", f[i].stem);
    if (rc == 0) rc = arm_params_resolve(&p, &err);
    cJSON *e = cJSON_CreateObject();
    cJSON_AddStringToObject(e, "name", name);
    if (rc) {
      cJSON_AddStringToObject(e, "error", err.message);
    } else {
      cJSON_AddStringToObject(e, "description", w.description);
      cJSON_AddStringToObject(e, "arm", arm_kind_name(p.arm));
      cJSON_AddItemToObject(e, "pressures", cJSON_CreateDoubleArray(w.pressures, w.npressures));
    }
    cJSON_AddItemToArray(list, e);
  }
  free(f);
  char *doc = cJSON_PrintUnformatted(root);
  cJSON_Delete(root);
  return doc;
}

int arm_worlds_load(const char *dir, const char *name, ArmParams *p, ArmWorld *w, ArmError *err) {
  WorldFile *f = malloc(sizeof(WorldFile) * ARM_WORLDS_MAX);
  if (!f) {
    arm_fail(err, "world", "world: out of memory");
    return ARM_WORLD_BROKEN;
  }
  const int n = world_files(dir, f, ARM_WORLDS_MAX);
  char known[512] = "";
  int rc = ARM_WORLD_UNKNOWN;
  for (int i = 0; i < n && rc == ARM_WORLD_UNKNOWN; i++) {
    ArmParams scratch;
    ArmWorld sw;
    ArmError why = {0};
    char wname[64];
    /* its name first (on a copy): only the world asked for is laid over p */
    scratch = *p;
    const int bad = read_world(dir, f[i].stem, &scratch, &sw, wname, sizeof wname, &why);
    if (strcmp(wname, name)) {
      const size_t used = strlen(known);
      snprintf(known + used, sizeof known - used, "%s%s", used ? ", " : "", wname);
      continue;
    }
    if (bad) {
      arm_fail(err, "world", "world: '%s' does not read: %s", name, why.message);
      rc = ARM_WORLD_BROKEN;
    } else {
      *p = scratch;
      *w = sw;
      rc = 0;
    }
  }
  free(f);
  if (rc == ARM_WORLD_UNKNOWN)
    arm_fail(err, "world", "world: '%.64s' is not one of this server's worlds (%s)", name, known[0] ? known : "it has none");
  return rc;
}
