/* The HTTP API as a pure function of the request: routing, validation, the JSON bodies
 * and the error documents. http.c (libmicrohttpd) feeds it; the fuzz target calls it
 * the same way without a socket. */
#ifndef ARM_API_H
#define ARM_API_H

#include <stddef.h>

#include "model/params.h"
#include "render_pool.h"
#include "sessions.h"

#define ARM_API_MAX_BODY 4096          /* bytes; larger bodies get 413 */
#define ARM_API_FRAME_MAX 1600         /* px, width and height of frame.png */
#define ARM_API_STATIC_MAX (8L << 20)  /* bytes, the largest static file served */

typedef struct ArmStaticFile {
  const char *url, *file, *type;   /* url path, path under the web dir, content type */
  char *data;
  size_t len;
} ArmStaticFile;

#define ARM_API_MAX_HOSTS 16
#define ARM_API_TOKEN_MAX 128

/* Who may drive the server (docs/http-api.md, "Who can drive the server"): on a loopback bind only
 * requests addressed to localhost, 127.0.0.1, [::1] or an allowed name; anywhere, state
 * changes and streams only from the page's own origin, JSON bodies only; and, when a
 * token is set, every API request carrying it. */
typedef struct ArmApiGuard {
  int loopback;                    /* bound to a loopback address: the Host check applies */
  int port;                        /* the server's, for Host and Origin */
  const char *allow_hosts[ARM_API_MAX_HOSTS]; /* --allow-host names */
  int nallow;
  char token[ARM_API_TOKEN_MAX];   /* "" for none */
  int client_max_sessions, client_max_streams; /* per client address */
} ArmApiGuard;

typedef struct ArmApiServer {
  ArmApiGuard guard;
  ArmSessionTable *sessions;
  ArmRenderPool *renders;
  ArmParams defaults;              /* resolved: what sessions start from */
  const char *worlds_dir;          /* GET /api/worlds, {"world": NAME}: its *.json (NULL: none) */
  char *params_json;               /* GET /api/params */
  char *validation_json;           /* GET /api/validation, computed at start */
  ArmError validation_error;       /* why validation_json is NULL */
  ArmStaticFile *files;
  int nfiles;
  double started;                  /* s, monotonic */
} ArmApiServer;

typedef struct ArmApiRequest {
  const char *method;
  const char *path;                /* decoded, without the query string */
  const char *(*query)(void *ctx, const char *key);  /* a query argument, or NULL */
  void *query_ctx;
  const char *body;                /* NUL-terminated copy */
  size_t body_len;
  int body_too_large;
  /* what the guard reads (NULL when absent) */
  const char *host, *origin, *content_type, *authorization, *cookie;
  const char *client;              /* the peer's address, e.g. "127.0.0.2" */
} ArmApiRequest;

typedef enum { ARM_API_RESPOND, ARM_API_FRAME, ARM_API_EVENTS, ARM_API_INVERSE, ARM_API_FOLLOW } ArmApiAction;

typedef struct ArmApiResponse {
  ArmApiAction action;
  int status;
  const char *content_type;
  char *body;                      /* malloc'd unless body_static */
  size_t len;
  int body_static;
  const char *allow;               /* for 405 */
  int no_store;                    /* Cache-Control: no-store */
  int set_cookie;                  /* Set-Cookie: the token (a first visit with ?token=) */
  /* ARM_API_FRAME, ARM_API_EVENTS, ARM_API_INVERSE and ARM_API_FOLLOW: the session,
   * referenced for the caller */
  ArmSession *session;
  int section;                     /* ARM_API_INVERSE: the body's, as arm_session_inverse takes it */
  double target[3];
  int width, height;
  /* ARM_API_FOLLOW: the follow asked (its controller to be built on the pool: an
   * ArmInverseJob with follow = &follow and follow_gen) */
  ArmFollowSpec follow;
  long follow_gen;
  int has_camera;                  /* frame.png?camera=az,el[,dist[,tx,ty,tz]]: 2 (framed), 3 or 6 values */
  double camera[6];                /* deg, deg, m, and the target (m, world frame) */
} ArmApiResponse;

void arm_api_handle(ArmApiServer *srv, const ArmApiRequest *req, ArmApiResponse *res);
/* The answer to POST .../inverse once its job (ARM_API_INVERSE's section and target, on
 * session s) is done: 200 {"reachable", "reached", "pressures"}, or 422 naming why. */
void arm_api_inverse_answer(ArmApiResponse *res, ArmSession *s, const ArmInverseJob *job);
/* The answer to POST .../follow once its job is done: 200 with the follow document
 * (arm_session_follow_json, its rows included), 409 when a stop or another follow came
 * first, 422 naming why the controller was refused. */
void arm_api_follow_answer(ArmApiResponse *res, ArmSession *s, const ArmInverseJob *job);
/* The cookie that carries the token: "armsim_token=TOKEN; HttpOnly; SameSite=Strict; Path=/" */
void arm_api_cookie(const ArmApiServer *srv, char *out, size_t out_sz);
/* Equal in time that does not depend on where they differ (tokens, session ids). */
int arm_api_equal_secret(const char *a, const char *b);
/* Fill res with {"error": ...}. */
void arm_api_error(ArmApiResponse *res, int status, const char *field, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Load the listed static files from dir (missing ones are reported, not fatal). */
int arm_api_load_static(ArmApiServer *srv, const char *dir, char *missing, int missing_sz);
void arm_api_free_static(ArmApiServer *srv);

#endif
