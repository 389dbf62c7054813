/* armsim serve */
#include "cli.h"

#include <limits.h>
#include <signal.h>
#include <sys/resource.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "server/server.h"

/* dir (web, data/worlds) beside the binary's build directory (build/armsim -> web/),
 * else the installed copy PREFIX/share/armsim/installed (bin/armsim ->
 * share/armsim/web), the first that holds probe (index.html, or "" for the directory
 * itself); else ./dir */
static int holds(const char *path, const char *probe) {
  char test[PATH_MAX];
  return snprintf(test, sizeof test, "%s%s%s", path, *probe ? "/" : "", probe) < (int)sizeof test &&
         access(test, *probe ? R_OK : R_OK | X_OK) == 0;
}

static void beside_build(const char *dir, const char *installed, const char *probe, char *out, size_t sz) {
  char exe_dir[PATH_MAX], path[PATH_MAX], rel[PATH_MAX]; /* a path too long for them is not looked at */
  if (!cli_exe_dir(exe_dir, sizeof exe_dir) &&
      snprintf(path, sizeof path, "%s/../%s", exe_dir, dir) < (int)sizeof path && holds(path, probe) &&
      snprintf(out, sz, "%s", path) < (int)sz)
    return;
  if (snprintf(rel, sizeof rel, "share/armsim/%s", installed) < (int)sizeof rel &&
      !cli_installed_dir(rel, path, sizeof path) && holds(path, probe) && snprintf(out, sz, "%s", path) < (int)sz)
    return;
  snprintf(out, sz, "%s", dir);
}

int cmd_serve(const CliCommand *cmd, int argc, char **argv) {
  CliArgs a;
  int r = cli_parse(cmd, argc, argv, &a);
  if (r) return r > 0 ? EXIT_OK : EXIT_USAGE;
  ArmModel *m = cli_model(cmd, &a);
  if (!m) return EXIT_USAGE;
  ArmServerDef cfg;
  arm_server_default_def(&cfg);
  cfg.defaults = m->par;
  arm_model_free(m);
  double port, sessions, conns, idle, rate, threads, sim_threads, ctimeout;
  if (cli_number(cmd, &a, "port", cfg.port, 0, 65535, "", &port) ||
      cli_number(cmd, &a, "max-sessions", cfg.max_sessions, 1, 4096, "sessions", &sessions) ||
      cli_number(cmd, &a, "max-connections", cfg.max_connections, 16, 60000, "connections", &conns) ||
      cli_number(cmd, &a, "idle-timeout", cfg.idle_timeout_s, 1, 1e6, "s", &idle) ||
      cli_number(cmd, &a, "connection-timeout", cfg.connection_timeout_s, 1, 3600, "s", &ctimeout) ||
      cli_number(cmd, &a, "rate", cfg.rate_hz, 1, 120, "Hz", &rate) ||
      cli_number(cmd, &a, "render-threads", cfg.render_threads, 1, 16, "threads", &threads) ||
      cli_number(cmd, &a, "sim-threads", cfg.sim_threads, 1, 64, "threads", &sim_threads))
    return EXIT_USAGE;
  double client_sessions, client_streams;
  if (cli_number(cmd, &a, "client-max-sessions", cfg.client_max_sessions, 1, 4096, "sessions", &client_sessions) ||
      cli_number(cmd, &a, "client-max-streams", cfg.client_max_streams, 1, 4096, "streams", &client_streams))
    return EXIT_USAGE;
  /* counts are whole: --sim-threads 1.5 is no number of threads */
  const struct { const char *name; double v, lo, hi; } counts[] = {
      {"port", port, 0, 65535}, {"max-sessions", sessions, 1, 4096}, {"max-connections", conns, 16, 60000},
      {"render-threads", threads, 1, 16}, {"sim-threads", sim_threads, 1, 64},
      {"client-max-sessions", client_sessions, 1, 4096}, {"client-max-streams", client_streams, 1, 4096}};
  for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++)
    if (counts[i].v != floor(counts[i].v)) {
      cli_error(cmd, "--%s: %s is not a whole number in [%g, %g]", counts[i].name, cli_get(&a, counts[i].name),
                counts[i].lo, counts[i].hi);
      return EXIT_USAGE;
    }
  cfg.client_max_sessions = (int)client_sessions;
  cfg.client_max_streams = (int)client_streams;
  /* --allow-host may be given several times: every one counts */
  for (int i = 0; i + 1 < argc; i++)
    if (!strcmp(argv[i], "--allow-host")) {
      if (cfg.nallow == 16) {
        cli_error(cmd, "--allow-host: at most 16 names");
        return EXIT_USAGE;
      }
      cfg.allow_hosts[cfg.nallow++] = argv[++i];
    }
  cfg.token = cli_has(&a, "token") ? cli_get(&a, "token") : getenv("ARMSIM_TOKEN");
  cfg.no_token = cli_has(&a, "no-token");
  if (cfg.no_token && cli_has(&a, "token")) {
    cli_error(cmd, "--no-token: not with --token");
    return EXIT_USAGE;
  }
  if (cli_has(&a, "host")) cfg.host = cli_get(&a, "host");
  cfg.port = (int)port;
  cfg.max_sessions = (int)sessions;
  cfg.max_connections = (int)conns;
  cfg.idle_timeout_s = idle;
  cfg.connection_timeout_s = ctimeout;
  cfg.rate_hz = rate;
  cfg.render_threads = (int)threads;
  cfg.sim_threads = (int)sim_threads;
  cfg.quiet = cli_has(&a, "quiet");
  char web[PATH_MAX + 8];
  if (cli_has(&a, "web")) snprintf(web, sizeof web, "%s", cli_get(&a, "web"));
  else beside_build("web", "web", "index.html", web, sizeof web);
  cfg.web_dir = web;
  char worlds[PATH_MAX + 32];
  beside_build("data/worlds", "worlds", "", worlds, sizeof worlds);
  cfg.worlds_dir = worlds;
  if (strncmp(cfg.host, "127.", 4) && cfg.no_token)
    fprintf(stderr, "armsim serve: WARNING: --no-token on %s: ANYONE WHO CAN REACH THIS PORT CAN "
                    "DRIVE EVERY SESSION. Use it on a trusted network only.\n", cfg.host);
  /* Several renderers side by side beat one llvmpipe context with several rasterizer
   * threads on this kind of machine (make bench); the user's setting wins. */
  setenv("LP_NUM_THREADS", "1", 0);

  /* signals are taken by sigwait below, not by whichever thread they land on */
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, NULL);
  signal(SIGPIPE, SIG_IGN);

  /* one descriptor per connection: allow what --max-connections promises */
  struct rlimit rl;
  if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < (rlim_t)cfg.max_connections + 64) {
    rl.rlim_cur = rl.rlim_max < (rlim_t)cfg.max_connections + 64 ? rl.rlim_max : (rlim_t)cfg.max_connections + 64;
    setrlimit(RLIMIT_NOFILE, &rl);
  }
  ArmError err = {0};
  ArmServer *srv = arm_server_start(&cfg, &err);
  if (!srv) {
    cli_error(cmd, "%s", err.message);
    return EXIT_USAGE;
  }
  const char *token = arm_server_token(srv);
  if (*token) printf("listening on http://%s:%d/?token=%s\n", cfg.host, arm_server_port(srv), token);
  else printf("listening on http://%s:%d/\n", cfg.host, arm_server_port(srv));
  fflush(stdout);
  int sig = 0;
  sigwait(&sigs, &sig);
  if (!cfg.quiet) fprintf(stderr, "armsim serve: %s, shutting down\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  arm_server_stop(srv);
  return EXIT_OK;
}
