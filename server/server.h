/* armsim serve: the live visualiser's HTTP server (libmicrohttpd, server/http.c). */
#ifndef ARM_SERVER_H
#define ARM_SERVER_H

#include "model/params.h"

/* What a server is made from, Box2D style: arm_server_default_def, then change what
 * differs. The CLI's defaults are these. */
typedef struct ArmServerDef {
  const char *host;          /* numeric IPv4, default 127.0.0.1 */
  int port;                  /* default 8080; 0 picks a free one */
  int max_sessions;          /* default 64 */
  int max_connections;       /* default 1000 */
  double idle_timeout_s;     /* sessions, default 600 s */
  double connection_timeout_s; /* default 30 s */
  double rate_hz;            /* display ticks (events) per second, 1..120, default 30 */
  int render_threads;        /* default 2 */
  int sim_threads;           /* tick workers (and as many inverse workers), 1..64;
                              * default one per online core */
  int quiet;                 /* no access log */
  const char *web_dir;       /* default "web" */
  const char *worlds_dir;    /* the worlds offered (worlds.h), default "data/worlds" */
  ArmParams defaults;        /* resolved; the consistent preset by default */
  /* who may drive it (docs/http-api.md, "Who can drive the server") */
  const char *allow_hosts[16]; /* --allow-host names, besides the loopback ones */
  int nallow;
  const char *token;         /* NULL: a random one when the bind is not loopback */
  int no_token;              /* --no-token: none even then (a trusted network) */
  int client_max_sessions;   /* per client address, default 8 */
  int client_max_streams;    /* per client address, default 32 */
} ArmServerDef;

/* The defaults above (0 on success; -1 if the shipped preset would not load). */
int arm_server_default_def(ArmServerDef *def);

typedef struct ArmServer ArmServer;

/* Start listening, the simulation pool and the render threads. NULL with err filled
 * (a setting out of range among them). */
ArmServer *arm_server_start(const ArmServerDef *cfg, ArmError *err);
int arm_server_port(const ArmServer *s);
/* The token every API request must carry, "" when there is none. */
const char *arm_server_token(const ArmServer *s);
/* End every stream, stop the threads, free every session. */
void arm_server_stop(ArmServer *s);
/* the libmicrohttpd version this build runs on, e.g. "0.9.76" */
const char *arm_mhd_version(void);

#endif
