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

typedef struct ArmApiServer {
  ArmSessionTable *sessions;
  ArmRenderPool *renders;
  ArmParams defaults;              /* resolved: what sessions start from */
  char *params_json;               /* GET /api/params */
  char *validation_json;           /* GET /api/validation, computed at start */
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
} ArmApiRequest;

typedef enum { ARM_API_RESPOND, ARM_API_FRAME, ARM_API_EVENTS } ArmApiAction;

typedef struct ArmApiResponse {
  ArmApiAction action;
  int status;
  const char *content_type;
  char *body;                      /* malloc'd unless body_static */
  size_t len;
  int body_static;
  const char *allow;               /* for 405 */
  int no_store;                    /* Cache-Control: no-store */
  /* ARM_API_FRAME and ARM_API_EVENTS: the session, referenced for the caller */
  ArmSession *session;
  int width, height;
} ArmApiResponse;

void arm_api_handle(ArmApiServer *srv, const ArmApiRequest *req, ArmApiResponse *res);
/* Fill res with {"error": ...}. */
void arm_api_error(ArmApiResponse *res, int status, const char *field, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Load the listed static files from dir (missing ones are reported, not fatal). */
int arm_api_load_static(ArmApiServer *srv, const char *dir, char *missing, int missing_sz);
void arm_api_free_static(ArmApiServer *srv);

#endif
