/* The renderer and the server as plugins (armsim-render.so, armsim-serve.so), loaded on
 * first use from $ARMSIM_PLUGIN_DIR, else beside the binary (the build tree:
 * build/armsim), else PREFIX/lib/armsim (an installed bin/armsim). */
#include "cli.h"

#include <dlfcn.h>
#include <libgen.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int cli_exe_dir(char *out, size_t sz) {
  char exe[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return -1;
  exe[n] = '\0';
  return snprintf(out, sz, "%s", dirname(exe)) < (int)sz ? 0 : -1;
}

int cli_installed_dir(const char *rel, char *out, size_t sz) {
  char dir[PATH_MAX];
  if (cli_exe_dir(dir, sizeof dir)) return -1;
  /* PREFIX/bin/armsim -> PREFIX/rel (dirname of "/bin" is "/": no doubled slash) */
  const char *prefix = dirname(dir);
  return snprintf(out, sz, "%s/%s", strcmp(prefix, "/") ? prefix : "", rel) < (int)sz ? 0 : -1;
}

void *cli_plugin_symbol(const char *plugin, const char *symbol, char *why, size_t why_sz) {
  char beside[PATH_MAX] = ".", installed[PATH_MAX] = "", path[PATH_MAX + 64];
  const char *env = getenv("ARMSIM_PLUGIN_DIR");
  if (env && *env) {
    snprintf(path, sizeof path, "%s/armsim-%s.so", env, plugin);
  } else {
    cli_exe_dir(beside, sizeof beside);
    snprintf(path, sizeof path, "%s/armsim-%s.so", beside, plugin);
    /* not in the build tree: the installed place, when the plugin is there */
    char alt[PATH_MAX + 64];
    if (access(path, F_OK) && !cli_installed_dir("lib/armsim", installed, sizeof installed) &&
        snprintf(alt, sizeof alt, "%s/armsim-%s.so", installed, plugin) < (int)sizeof alt &&
        access(alt, F_OK) == 0)
      snprintf(path, sizeof path, "%s", alt);
  }
  /* RTLD_GLOBAL: the server plugin's renderer is the render plugin, loaded once */
  void *h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
  void *sym = h ? dlsym(h, symbol) : NULL;
  if (!sym) {
    if (env && *env)
      snprintf(why, why_sz, "cannot load %s (%s); $ARMSIM_PLUGIN_DIR names where the plugins are", path,
               dlerror());
    else if (*installed)
      snprintf(why, why_sz, "cannot load %s (%s); it is neither beside the binary nor in %s: `make` builds it "
               "beside build/armsim, `make install` puts it in PREFIX/lib/armsim", path, dlerror(), installed);
    else
      snprintf(why, why_sz, "cannot load %s (%s); `make` builds it beside build/armsim", path, dlerror());
  }
  return sym;
}

int cli_run_plugin(const CliCommand *cmd, int argc, char **argv) {
  char why[3 * PATH_MAX + 256];
  int (*run)(const CliCommand *, int, char **) =
      (int (*)(const CliCommand *, int, char **))cli_plugin_symbol(cmd->plugin, cmd->entry, why,
                                                                    sizeof why);
  if (!run) {
    fprintf(stderr, "armsim %s: %s\n", cmd->name, why);
    return EXIT_USAGE;
  }
  return run(cmd, argc, argv);
}
