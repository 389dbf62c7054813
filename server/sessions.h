/* Live sessions: one simulation (own model and data) per browser tab, stepped in real
 * time by a pool of simulation threads, with the latest state kept as JSON for readers
 * and event streams. Knows nothing of HTTP: streams wait through an opaque waiter that a
 * callback wakes.
 *
 * The pool: sim_threads tick workers and as many inverse workers. Each tick, the first
 * tick worker (the pacer) gathers the live sessions and every tick worker takes them one
 * at a time (an atomic index) until none is left, so a slow session holds one worker
 * and the others step the rest; the next tick starts when the last worker is done, so a
 * session is stepped by one thread at a time, once a tick. Inverse jobs (POST .../inverse)
 * run on the inverse workers, at a lower CPU priority, and hold no lock a tick needs
 * while they solve: an inverse delays no session's ticks, its own included, whatever
 * sim_threads is (1 too); on a saturated machine the ticks come first.
 *
 * Sessions are reference counted: a lookup takes a reference (arm_sessions_get), arm_sessions_put drops it.
 * Deleting or expiring a session removes it from the table and ends its streams; the
 * memory goes when the last reference does. Every function here is thread-safe. */
#ifndef ARM_SESSIONS_H
#define ARM_SESSIONS_H

#include <stdatomic.h>
#include <stddef.h>

#include "follow.h"
#include "model/model.h"

#define ARM_CLIENT_SZ 64  /* a client address as text */

typedef struct ArmSession ArmSession;
typedef struct ArmSessionTable ArmSessionTable;

/* A stream waiting for the next state; embedded in the caller's connection data. */
typedef struct ArmWaiter {
  void *conn;            /* handed to the wake callback */
  struct ArmWaiter *next;
  int waiting;
} ArmWaiter;

typedef void (*ArmWakeFn)(void *conn);

#define ARM_SIM_THREADS_MAX 64    /* tick workers at most (--sim-threads) */
#define ARM_INVERSE_QUEUE_MAX 64  /* inverse jobs waiting at most; more are refused */

typedef struct ArmSessionConfig {
  int max_sessions;          /* 1..4096 */
  int sim_threads;           /* tick workers, 1..ARM_SIM_THREADS_MAX (and as many inverse workers) */
  double idle_timeout_s;     /* expire after this long without a request or a stream */
  double rate_hz;            /* display ticks per second */
  double history_s;          /* s of trajectory kept per session (bounded ring) */
  ArmWakeFn wake;               /* resumes a waiting stream (from a simulation worker) */
} ArmSessionConfig;

ArmSessionTable *arm_sessions_create(const ArmSessionConfig *cfg);
int arm_sessions_start(ArmSessionTable *t);        /* the pool's threads; -1 if one would not start */
void arm_sessions_stop(ArmSessionTable *t);        /* stop them, end every stream, drop every session */
void arm_sessions_free(ArmSessionTable *t);
int arm_sessions_count(ArmSessionTable *t);
int arm_sessions_max(ArmSessionTable *t);

/* A new session with resolved parameters; referenced for the caller. NULL when the table
 * is full (*status 503) or the parameters are refused (*status 400), err says why. Its
 * pressures from t = 0 are the np of `pressures` (a world's), or p_atm (NULL): refused
 * (a count or a range the arm has not) with *status 422. */
/* A new session for client (its address; NULL for none), which may hold client_max (0:
 * any) at once: NULL with *status 429 past that, 503 past --max-sessions. */
ArmSession *arm_sessions_add(ArmSessionTable *t, const ArmParams *p, const double *pressures, int np,
                             const char *client, int client_max, int *status, ArmError *err);
/* Count an event stream of client in (+1) or out (-1); -1 when it would pass max. */
int arm_sessions_client_streams(ArmSessionTable *t, const char *client, int delta, int max);
ArmSession *arm_sessions_get(ArmSessionTable *t, const char *id);   /* referenced, or NULL */
void arm_sessions_put(ArmSessionTable *t, ArmSession *s);
int arm_sessions_delete(ArmSessionTable *t, const char *id);     /* 0, or -1 if unknown */

/* --- one session (each call takes the session's lock) --- */

const char *arm_session_id(const ArmSession *s);
/* the latest state document, malloc'd (len set) */
char *arm_session_state(ArmSession *s, size_t *len);
/* pressures in kPa (np of them) from the session's current time; -1 with the range if
 * outside, and nothing changed */
int arm_session_set_pressures(ArmSession *s, const double *p, int np, ArmError *err);
/* the loads in force from now on (the whole list); refused: nothing changed */
int arm_session_set_loads(ArmSession *s, const ArmLoad *loads, int n, ArmError *err);
/* the obstacles in place from now on (the whole list, as arm_obstacles_parse_json
 * leaves it); one that overlaps the arm as it is now is refused (-1, naming it and by
 * how much) and nothing changes */
int arm_session_set_obstacles(ArmSession *s, const ArmObstacle *obstacles, int n, ArmError *err);
/* the session's model's pressure count */
int arm_session_pressure_count(ArmSession *s);
/* straight at rest at t = 0, the pressures, loads and obstacles kept; -1 with nothing
 * changed when an obstacle would overlap the straight arm (err names it) */
int arm_session_reset(ArmSession *s, ArmError *err);
/* The inverse statics (arm_inverse_reach: the tip, or a section's shape) from the
 * session's pressures, solved on a copy outside the session's lock (so the simulation
 * keeps stepping), then applied: 0 reached, 1 the nearest applied, -1 with err (a
 * solver failure: nothing changed). p (np) and reached (3) receive the answer. */
int arm_session_inverse(ArmSession *s, int section, const double *target, double *p, double *reached,
                        ArmError *err);
/* An inverse statics job for the pool's inverse workers: arm_session_inverse on session
 * with section and target, its answer in rc (its return; -2: not solved, the server
 * stopping), p, reached, err. Submitted, the job belongs to the pool until done is set
 * (release; read it with acquire), then wake(conn) is called once; the caller keeps its
 * reference to session until then and frees the job after. */
typedef struct ArmInverseJob {
  ArmSession *session;
  /* NULL: an inverse (section, target below); else a follow to prepare (the controller
   * built on the worker, then installed: arm_session_follow_prepare), owned by the job */
  ArmFollowSpec *follow;
  long follow_gen;           /* the session's follow generation when it was asked */
  int section;
  double target[3];
  int rc;
  double p[ARM_MAX_PRESSURES], reached[3];
  ArmError err;
  atomic_int done;
  void *conn;
  struct ArmInverseJob *next;
} ArmInverseJob;
/* Follow (POST .../follow): arm_session_follow_begin counts a request in (the
 * generation its job carries: anything that stops following meanwhile, a later request
 * among them, makes it stale); arm_session_follow_prepare builds the controller (slow:
 * an inverse worker runs it, outside the session's lock) and installs it, the follow
 * then starting at the session's time: 0, 1 stale (nothing installed), -1 with err (the
 * controller refused). Ticks then run the controller every 1/rate of simulated time and
 * apply its commands. arm_session_follow_stop stops it (0; 1 when nothing was
 * following); a pressure request, an inverse, reset and equilibrium stop it too.
 * arm_session_follow_json: {"active": false} or the follow as started, its rows
 * included (GET .../follow), malloc'd. */
long arm_session_follow_begin(ArmSession *s);
int arm_session_follow_prepare(ArmSession *s, const ArmFollowSpec *spec, long gen, ArmError *err);
int arm_session_follow_stop(ArmSession *s);
char *arm_session_follow_json(ArmSession *s);
/* the session's model (constant for its life: read it without a lock) */
const ArmModel *arm_session_model(const ArmSession *s);

/* 0 queued; -1 when ARM_INVERSE_QUEUE_MAX wait already, or the pool is not running */
int arm_sessions_inverse_submit(ArmSessionTable *t, ArmInverseJob *job);
/* the session's arm's sections (the planar arm: 1) */
int arm_session_sections(ArmSession *s);
int arm_session_equilibrium(ArmSession *s, ArmError *err);
/* the recorded history as the `simulate` CSV, malloc'd */
char *arm_session_trajectory_csv(ArmSession *s, size_t *len);
/* The scene's static part for a canvas of width x height px (arm_json_scene), malloc'd */
char *arm_session_scene(ArmSession *s, int width, int height);
/* what a frame needs: a copy of the model (its parameters' obstacles and objects those
 * of the session now), the state and the pressures now, and (world not NULL) the world
 * the renderer draws: the session's obstacles, the objects' poses, the contacts */
struct ArmSceneWorld;
void arm_session_snapshot(ArmSession *s, ArmModel *m, double *q, double *p, double *t, struct ArmSceneWorld *world);

/* Streams. session_next_event copies the next state after *seq into *buf at offset head
 * (the caller's buffer of *cap bytes, grown with realloc to hold head + len + tail;
 * *len set; returns 1), or reports the end (returns -1 when the session is gone, or out
 * of memory), or registers w and calls suspend(conn) under the session's lock so that no
 * tick can slip between (returns 0; with suspend NULL nothing is registered). */
int arm_session_next_event(ArmSession *s, long *seq, char **buf, size_t *cap, size_t head, size_t tail,
                           size_t *len, ArmWaiter *w, void (*suspend)(void *conn));
/* +1 / -1: streams keep a session alive. Attaching beyond ARM_SESSION_MAX_STREAMS returns -1
 * (the caller answers 503) and attaches nothing. */
#define ARM_SESSION_MAX_STREAMS 16
int arm_session_stream_attach(ArmSession *s, int delta);
void arm_session_unwait(ArmSession *s, ArmWaiter *w);

#endif
