/* armsim serve: the live visualiser's HTTP server (libmicrohttpd, server/http.c). */
#ifndef ARM_SERVER_H
#define ARM_SERVER_H

#include "model/params.h"

typedef struct ArmServerConfig {
  const char *host;          /* numeric IPv4, default 127.0.0.1 */
  int port;                  /* 0 picks a free one */
  int max_sessions;
  int max_connections;
  double idle_timeout_s;     /* sessions */
  double connection_timeout_s;
  double rate_hz;            /* display ticks (events) per second, 1..120 */
  int render_threads;
  int quiet;                 /* no access log */
  const char *web_dir;
  ArmParams defaults;        /* resolved */
} ArmServerConfig;

typedef struct ArmServer ArmServer;

/* Start listening and the simulation and render threads. NULL with err filled. */
ArmServer *arm_server_start(const ArmServerConfig *cfg, ArmError *err);
int arm_server_port(const ArmServer *s);
/* End every stream, stop the threads, free every session. */
void arm_server_stop(ArmServer *s);
/* the libmicrohttpd version this build runs on, e.g. "0.9.76" */
const char *arm_mhd_version(void);

#endif
