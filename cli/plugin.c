/* The renderer and the server as plugins: shared objects beside the binary
 * (armsim-render.so, armsim-serve.so), or in $ARMSIM_PLUGIN_DIR, loaded on first use. */
#include "cli.h"

#include <dlfcn.h>
#include <libgen.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void *cli_plugin_symbol(const char *plugin, const char *symbol, char *why, size_t why_sz) {
  char dir[PATH_MAX] = ".", path[PATH_MAX + 64];
  const char *env = getenv("ARMSIM_PLUGIN_DIR");
  if (env && *env) {
    snprintf(dir, sizeof dir, "%s", env);
  } else {
    char exe[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
      exe[n] = '\0';
      snprintf(dir, sizeof dir, "%s", dirname(exe));
    }
  }
  snprintf(path, sizeof path, "%s/armsim-%s.so", dir, plugin);
  /* RTLD_GLOBAL: the server plugin's renderer is the render plugin, loaded once */
  void *h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
  void *sym = h ? dlsym(h, symbol) : NULL;
  if (!sym)
    snprintf(why, why_sz, "cannot load %s (%s); `make` builds it beside build/armsim", path,
             dlerror());
  return sym;
}

int cli_run_plugin(const CliCommand *cmd, int argc, char **argv) {
  char why[PATH_MAX + 256];
  int (*run)(const CliCommand *, int, char **) =
      (int (*)(const CliCommand *, int, char **))cli_plugin_symbol(cmd->plugin, cmd->entry, why,
                                                                    sizeof why);
  if (!run) {
    fprintf(stderr, "armsim %s: %s\n", cmd->name, why);
    return EXIT_USAGE;
  }
  return run(cmd, argc, argv);
}
