/* Live sessions: one simulation (own model and data) per browser tab, stepped in real
 * time by one simulation thread, with the latest state kept as JSON for readers and
 * event streams. Knows nothing of HTTP: streams wait through an opaque waiter that a
 * callback wakes.
 *
 * Sessions are reference counted: a lookup takes a reference (st_get), st_put drops it.
 * Deleting or expiring a session removes it from the table and ends its streams; the
 * memory goes when the last reference does. Every function here is thread-safe. */
#ifndef ARM_SESSIONS_H
#define ARM_SESSIONS_H

#include <stddef.h>

#include "model/model.h"

typedef struct Session Session;
typedef struct SessionTable SessionTable;

/* A stream waiting for the next state; embedded in the caller's connection data. */
typedef struct Waiter {
  void *conn;            /* handed to the wake callback */
  struct Waiter *next;
  int waiting;
} Waiter;

typedef void (*WakeFn)(void *conn);

typedef struct SessionConfig {
  int max_sessions;          /* 1..4096 */
  double idle_timeout_s;     /* expire after this long without a request or a stream */
  double rate_hz;            /* display ticks per second */
  double history_s;          /* s of trajectory kept per session (bounded ring) */
  WakeFn wake;               /* resumes a waiting stream (from the simulation thread) */
} SessionConfig;

SessionTable *st_create(const SessionConfig *cfg);
int st_start(SessionTable *t);        /* the simulation thread */
void st_stop(SessionTable *t);        /* stop it, end every stream, drop every session */
void st_free(SessionTable *t);
int st_count(SessionTable *t);
int st_max(SessionTable *t);

/* A new session with resolved parameters; referenced for the caller. NULL when the table
 * is full (*status 503) or the parameters are refused (*status 400), err says why. */
Session *st_create_session(SessionTable *t, const ArmParams *p, int *status, ArmError *err);
Session *st_get(SessionTable *t, const char *id);   /* referenced, or NULL */
void st_put(SessionTable *t, Session *s);
int st_delete(SessionTable *t, const char *id);     /* 0, or -1 if unknown */

/* --- one session (each call takes the session's lock) --- */

const char *session_id(const Session *s);
/* the latest state document, malloc'd (len set) */
char *session_state(Session *s, size_t *len);
/* pressures in kPa from the session's current time; -1 with the range if outside */
int session_set_pressures(Session *s, double p1, double p2, ArmError *err);
void session_reset(Session *s);
int session_equilibrium(Session *s, ArmError *err);
/* the recorded history as the `simulate` CSV, malloc'd */
char *session_trajectory_csv(Session *s, size_t *len);
/* what a frame needs: a copy of the model, the state and the pressures now */
void session_snapshot(Session *s, ArmModel *m, double *q, double *p1, double *p2, double *t);

/* Streams. session_next_event copies the next state after *seq (returns 1), or reports
 * the end (returns -1 when the session is gone), or registers w and calls suspend(conn)
 * under the session's lock so that no tick can slip between (returns 0; with suspend
 * NULL nothing is registered). */
int session_next_event(Session *s, long *seq, char **json, size_t *len, Waiter *w,
                       void (*suspend)(void *conn));
/* +1 / -1: streams keep a session alive. Attaching beyond SESSION_MAX_STREAMS returns -1
 * (the caller answers 503) and attaches nothing. */
#define SESSION_MAX_STREAMS 16
int session_stream_attach(Session *s, int delta);
void session_unwait(Session *s, Waiter *w);

#endif
