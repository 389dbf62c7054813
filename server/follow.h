/* The follow mode's documents (server/documents.c) and its sessions' state
 * (server/sessions.c): what a request asks, what a state says. */
#ifndef ARM_SERVER_FOLLOW_H
#define ARM_SERVER_FOLLOW_H

/* What POST .../follow asks (arm_json_parse_follow): the tip along rows (t, x, y, z: s
 * from the start, m in the arm's base frame), repeated every period s (> 0: a circle, a
 * path with repeat) or once (0: the target then holds at the last row), the controller
 * ticking rate_hz times a simulated second. */
#define ARM_FOLLOW_MAX_ROWS 512
#define ARM_FOLLOW_CIRCLE_ROWS 97  /* a circle's rows: 96 arcs of a period, closed */
typedef enum { ARM_FOLLOW_CIRCLE = 1, ARM_FOLLOW_PATH = 2 } ArmFollowKind;
typedef struct ArmFollowSpec {
  ArmFollowKind kind;
  double rows[4 * ARM_FOLLOW_MAX_ROWS];
  int nrows;
  double period;             /* s; 0: once */
  double rate_hz;
  double center[3], radius, normal[3]; /* a circle's, as asked (normal unit) */
} ArmFollowSpec;

/* A follow as the state document tells it (arm_json_state's "follow") */
typedef struct ArmFollowState {
  int active;
  ArmFollowKind kind;
  double t;                  /* s since the start */
  double target[3], tip[3];  /* m, the arm's base frame, at the last controller tick */
  double error_m, rms_error_m; /* |tip - target| then; its RMS over the last second */
  int saturated;             /* a command at the last tick at p_max, or past a limit */
  int done;                  /* a path followed once, past its last row: the target holds */
  long ticks;                /* the controller's ticks so far */
  double rate_hz, period;
  const char *stopped;       /* not active: why the last one stopped by itself, or NULL */
} ArmFollowState;

#endif
