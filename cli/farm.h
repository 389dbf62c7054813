/* A farm: independent work items computed out of order by many workers, their results
 * handed back in input order, so that a command's output is the same whatever the number
 * of workers. batch, sweep, calibrate --loo and uncertainty are written once against it.
 *
 * build/armsim's farm is threads in one process (cli/farm.c, cli/farm_local.c);
 * build/armsim-mpi's is MPI ranks (mpi/farm_mpi.c), on one rank the same threads. Under
 * MPI every rank runs the same command with the same arguments and calls arm_farm_run at
 * the same points with the same job; rank 0 alone reads input (next) and writes results
 * (emit), the others only work. */
#ifndef ARM_FARM_H
#define ARM_FARM_H

#include <stddef.h>

/* A growing byte buffer: an item's input or result. */
typedef struct ArmBuf {
  char *p;
  size_t len, cap;
} ArmBuf;
int arm_buf_reserve(ArmBuf *b, size_t more);                  /* 0, or -1 out of memory */
int arm_buf_append(ArmBuf *b, const void *p, size_t n);
int arm_buf_printf(ArmBuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void arm_buf_free(ArmBuf *b);

typedef struct ArmFarmJob {
  void *ctx; /* the command's: read-only once the farm runs (workers share it) */
  /* Rank 0, on a thread of its own, in order i = 0, 1, ...: item i's input into in
   * (empty on entry). 1: an item, 0: no more, -1: stop (why in in). May block (stdin). */
  int (*next)(void *ctx, long i, ArmBuf *in);
  /* Every worker: its own scratch (an ArmData, a model), made on the worker's thread;
   * NULL fails the farm. worker_free may be NULL. */
  void *(*worker_create)(void *ctx);
  void (*worker_free)(void *worker);
  /* Item i's result from its input. 0, or nonzero to end the farm: out then holds the
   * one-line reason (the items' own failures belong in their results). */
  int (*work)(void *ctx, void *worker, long i, const char *in, size_t in_len, ArmBuf *out);
  /* Rank 0, on the calling thread, in order: 0 to go on, nonzero to stop. */
  int (*emit)(void *ctx, long i, const char *out, size_t out_len);
  int threads;  /* workers in one process: 0 = one per online core */
  long window;  /* items read but not yet emitted, at most (memory): 0 = 8 per worker */
} ArmFarmJob;

/* Run the job to the end of its input. 0; or -1 with a one-line reason in why (a worker's
 * fatal error, a rank that died, emit's or next's stop). Items after a failure are not
 * emitted; those before it all are. */
int arm_farm_run(const ArmFarmJob *job, char *why, size_t why_sz);

/* The thread farm itself (arm_farm_run of build/armsim; of armsim-mpi on one rank). */
int arm_farm_run_threads(const ArmFarmJob *job, char *why, size_t why_sz);
int arm_farm_cores(void); /* online cores, at least 1 */

/* The process's farm, started before any command runs and ended after: MPI_Init and
 * MPI_Finalize under armsim-mpi (ranks > 0 then write nothing to stdout or files),
 * nothing in build/armsim. */
int arm_farm_init(int *argc, char ***argv);
void arm_farm_finalize(void);
int arm_farm_rank(void); /* 0 in build/armsim */
int arm_farm_size(void); /* 1 in build/armsim */
const char *arm_farm_kind(void); /* "threads" or "mpi" */

#endif
