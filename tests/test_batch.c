/* Many simulations at once: the farm (tests here on threads; tests/mpi.sh on ranks),
 * `armsim batch`'s results and refusals, and `armsim sweep`'s chunks, --threads,
 * streamed --out and --resume. */
#include "harness.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "model/analysis.h"
#include "model/params_io.h"

static char *slurp_alloc(const char *path) {
  static char buf[4 << 20];
  harness_slurp(path, buf, sizeof buf);
  return strdup(buf);
}

static void write_text(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  if (f) fputs(text, f), fclose(f);
}

/* line k (0-based) of text into out, NUL-terminated; 0 when there is none */
static int line_of(const char *text, int k, char *out, size_t sz) {
  for (; k > 0 && text; k--) text = strchr(text, '\n'), text = text ? text + 1 : NULL;
  if (!text || !*text) return 0;
  const size_t n = strcspn(text, "\n");
  snprintf(out, sz, "%.*s", (int)(n < sz ? n : sz - 1), text);
  return 1;
}

/* the output without each line's wall_s (the one field that differs between runs) */
static void drop_wall(char *s) {
  char *w;
  while ((w = strstr(s, ",\"wall_s\":"))) {
    char *end = strchr(w, '}');
    memmove(w, end, strlen(end) + 1);
  }
}

static const char *const jobs_text =
    "{\"id\": 1, \"command\": \"equilibrium\", \"p1\": 200, \"p2\": 120}\n"
    "{\"id\": \"two\", \"command\": \"simulate\", \"p1\": 300, \"p2\": 101.325, \"t_end\": 0.05, \"dt\": 0.01}\n"
    "\n"
    "not json {\n"
    "{\"id\": 4, \"command\": \"equilibrium\", \"p1\": 2000, \"p2\": 120}\n"
    "{\"id\": 5, \"command\": \"simulate\", \"p1\": 200, \"p2\": 200, \"tend\": 1}\n"
    "{\"id\": 6, \"command\": \"simulate\", \"set\": {\"force_gain\": 1000}, \"p1\": 448, \"p2\": 101.325, \"t_end\": 1}\n"
    "{\"id\": 7, \"command\": \"inverse\", \"s\": 0.4, \"theta\": 5}\n"
    "{\"id\": [8], \"command\": \"inverse\", \"s\": 0.45, \"theta\": 10}\n"
    "{\"id\": 9, \"command\": \"equilibrium\", \"arm\": \"octarm\", \"p1\": 200, \"p2\": 200}\n"
    "[1, 2]\n"
    "{\"id\": 11, \"command\": \"simulate\", \"p1\": 300, \"p2\": 101.325, \"t_end\": 0.04, \"dt\": 0.02, "
    "\"schedule\": [[0.02, 101.325, 300]]}\n"
    "{\"id\": 13, \"command\": \"inverse\", \"arm\": \"octarm\", \"s\": 0.45, \"kappa\": 0.3, \"section\": 3}\n"
    "{\"id\": 14, \"command\": \"equilibrium\", \"p1\": 200}\n"
    "{\"id\": 15, \"command\": \"equilibrium\", \"p1\": 200, \"p2\": 200, \"t_end\": 3}\n";

static void test_batch_results_in_order(void) {
  const char *jobs = "/tmp/armsim_test_jobs.jsonl";
  write_text(jobs, jobs_text);
  CHECK(harness_run("batch --threads 2 --jobs /tmp/armsim_test_jobs.jsonl") == 0);
  char *out = strdup(harness_out), line[1 << 16];
  /* one line per job (the blank line is none), in input order, each with its wall time */
  int n = 0;
  while (line_of(out, n, line, sizeof line)) {
    CHECK(strstr(line, ",\"wall_s\":"));
    n++;
  }
  CHECK(n == 14);
  /* the equilibrium: the document `armsim equilibrium` prints, on one line */
  line_of(out, 0, line, sizeof line);
  CHECK(!strncmp(line, "{\"id\":1,\"ok\":true,\"arm\":\"planar\",\"pressures\":[200,120]", 53));
  CHECK(harness_run("equilibrium --p1 200 --p2 120") == 0);
  const char *s = strstr(harness_out, "\"s\":\t");
  char want[64];
  snprintf(want, sizeof want, "\"s\":%.*s", (int)strcspn(s + 5, ","), s + 5);
  CHECK(strstr(line, want)); /* the same digits */
  /* the simulation: the columns and rows `simulate --format json` prints, byte for byte */
  line_of(out, 1, line, sizeof line);
  CHECK(harness_run("simulate --p1 300 --p2 101.325 --t-end 0.05 --dt 0.01 --format json") == 0);
  harness_out[strcspn(harness_out, "\n") - 1] = 0; /* without its braces */
  CHECK(!strncmp(line, "{\"id\":\"two\",\"ok\":true,", 22) && strstr(line, harness_out + 1));
  /* each failure its own result, naming its field; the line of the malformed one */
  line_of(out, 2, line, sizeof line);
  CHECK(strstr(line, "{\"id\":null,\"ok\":false,\"error\":{\"field\":\"line\",\"message\":\"line 4: not JSON"));
  CHECK(strstr(line, "\"line\":4"));
  line_of(out, 3, line, sizeof line);
  CHECK(strstr(line, "{\"id\":4,\"ok\":false,\"error\":{\"field\":\"p1\",\"message\":\"p1: '2000' is not a number in "
                     "[101.325, 448.15] kPa\"},\"line\":5"));
  line_of(out, 4, line, sizeof line);
  CHECK(strstr(line, "\"id\":5,\"ok\":false,\"error\":{\"field\":\"tend\",\"message\":\"tend: is not a job's key"));
  line_of(out, 5, line, sizeof line); /* the solver fails: that job alone */
  CHECK(strstr(line, "\"id\":6,\"ok\":false,\"error\":{") && strstr(line, "integration failed at t =") &&
        strstr(line, "\"line\":7"));
  line_of(out, 6, line, sizeof line); /* out of reach: as `inverse` says it, with the nearest shape */
  CHECK(strstr(line, "\"id\":7,\"ok\":false,\"error\":{\"field\":\"s\",\"message\":\"s = 0.4 m, theta = 5 deg is out of reach"));
  line_of(out, 7, line, sizeof line); /* any JSON id, returned as given */
  CHECK(!strncmp(line, "{\"id\":[8],\"ok\":true,", 20) && strstr(line, "\"p1\":") && strstr(line, "\"reachable\":true"));
  line_of(out, 8, line, sizeof line);
  CHECK(strstr(line, "\"id\":9,\"ok\":false,\"error\":{\"field\":\"p1\",\"message\":\"p1: this arm has 9 pressures"));
  line_of(out, 9, line, sizeof line);
  CHECK(strstr(line, "{\"id\":null,\"ok\":false,\"error\":{\"field\":\"line\",\"message\":\"line 11: not a job"));
  line_of(out, 10, line, sizeof line); /* a schedule's rows: the step at 0.02 s */
  CHECK(strstr(line, "\"id\":11,\"ok\":true") && strstr(line, ",101.325,300,") && strstr(line, "[0.04,"));
  line_of(out, 11, line, sizeof line); /* a section's shape: that section's pressures, as `inverse --section` */
  CHECK(strstr(line, "\"id\":13,\"ok\":true,\"arm\":\"octarm\",\"pressures\":[101.325,101.325,101.325,101.325,101.325,101.325,"));
  char *cli_doc = NULL;
  CHECK(harness_run("inverse --arm octarm --s 0.45 --kappa 0.3 --section 3 --format json") == 0);
  const char *pp = strstr(harness_out, "\"pressures\":\t[");
  CHECK(pp && (cli_doc = strndup(pp + 14, strcspn(pp + 14, ","))) && strstr(line, cli_doc));
  free(cli_doc);
  line_of(out, 12, line, sizeof line); /* one of two pressures is no job, as in the CLI */
  CHECK(strstr(line, "\"id\":14,\"ok\":false,\"error\":{\"field\":\"p2\",\"message\":\"p2: is required with p1"));
  line_of(out, 13, line, sizeof line); /* another command's key is no key of this one */
  CHECK(strstr(line, "\"id\":15,\"ok\":false,\"error\":{\"field\":\"t_end\",\"message\":\"t_end: is not a key of an equilibrium job"));
  /* the same bytes (but the wall times) on one thread, and from standard input */
  drop_wall(out);
  CHECK(harness_run("batch --threads 1 --jobs /tmp/armsim_test_jobs.jsonl") == 0);
  drop_wall(harness_out);
  CHECK(!strcmp(out, harness_out));
  char cmd[512];
  snprintf(cmd, sizeof cmd, "%s batch < %s > /tmp/armsim_test_batch.out 2>/dev/null", harness_armsim, jobs);
  CHECK(system(cmd) == 0);
  char *piped = slurp_alloc("/tmp/armsim_test_batch.out");
  drop_wall(piped);
  CHECK(!strcmp(out, piped));
  free(piped);
  free(out);
  unlink("/tmp/armsim_test_batch.out");
  unlink(jobs);
}

static void test_batch_refusals(void) {
  CHECK(harness_run("batch --jobs /nonexistent/jobs.jsonl") == 2);
  CHECK(strstr(harness_err, "--jobs: cannot open '/nonexistent/jobs.jsonl'") && !harness_out[0]);
  CHECK(harness_run("batch --threads 0 --jobs /dev/null") == 2 && strstr(harness_err, "--threads") && !harness_out[0]);
  CHECK(harness_run("batch --threads 1.5 --jobs /dev/null") == 2 && strstr(harness_err, "--threads: 1.5 is not a whole number"));
  CHECK(harness_run("batch --threads 2 --jobs /dev/null") == 0 && !harness_out[0]); /* no jobs, no results */
}

/* a scene's pressures are its jobs' default, from the worker's kept model as from a new one */
static void test_batch_scene_defaults(void) {
  write_text("/tmp/armsim_test_scene.jsonl",
             "{\"id\": 1, \"command\": \"equilibrium\", \"scene\": \"wall_octarm\"}\n"
             "{\"id\": 1, \"command\": \"equilibrium\", \"scene\": \"wall_octarm\"}\n");
  CHECK(harness_run("batch --threads 1 --jobs /tmp/armsim_test_scene.jsonl") == 0);
  unlink("/tmp/armsim_test_scene.jsonl");
  drop_wall(harness_out);
  char a[1 << 14], b[1 << 14];
  CHECK(line_of(harness_out, 0, a, sizeof a) && line_of(harness_out, 1, b, sizeof b) && !strcmp(a, b));
  CHECK(!strncmp(a, "{\"id\":1,\"ok\":true,\"arm\":\"octarm\"", 32));
  CHECK(harness_run("equilibrium --world data/worlds/wall_octarm.json --format json") == 0);
  const char *s = strstr(harness_out, "\"pressures\":\t[");
  CHECK(s);
  char want[256];
  snprintf(want, sizeof want, "\"pressures\":[%.*s]", (int)strcspn(s + 14, "]"), s + 14);
  for (char *c = want; *c; c++)
    if (*c == ' ') memmove(c, c + 1, strlen(c)); /* cJSON's spaces after commas */
  CHECK(strstr(a, want));
}

/* a script that sends a job and waits for its answer gets it while stdin stays open */
static void test_batch_answers_before_the_input_ends(void) {
  int to[2], from[2];
  CHECK(pipe(to) == 0 && pipe(from) == 0);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(to[0], 0);
    dup2(from[1], 1);
    close(to[1]);
    close(from[0]);
    execl(harness_armsim, harness_armsim, "batch", "--threads", "2", NULL);
    _exit(127);
  }
  close(to[0]);
  close(from[1]);
  const char *job = "{\"id\": 1, \"command\": \"equilibrium\", \"p1\": 200, \"p2\": 120}\n";
  CHECK(write(to[1], job, strlen(job)) == (ssize_t)strlen(job));
  /* the answer with stdin still open: 30 s is for a machine under load (it takes ms) */
  struct pollfd pf = {from[0], POLLIN, 0};
  const int ready = poll(&pf, 1, 30000);
  char buf[256] = "";
  const ssize_t n = ready > 0 ? read(from[0], buf, sizeof buf - 1) : -1;
  close(to[1]); /* then the end of the input ends it */
  int st = 0;
  waitpid(pid, &st, 0);
  close(from[0]);
  CHECK(ready == 1 && n > 20 && !strncmp(buf, "{\"id\":1,\"ok\":true,", 18));
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

/* a chunk solved alone (from rest) gives the rows of the whole sweep, whatever came before it */
static void test_sweep_chunks_stand_alone(void) {
  ArmParams p;
  ArmError err = {0};
  CHECK(arm_params_preset(&p, "consistent", &err) == 0);
  ArmModel *m = arm_model_create(&p, &err);
  ArmData *d = arm_data_create(m);
  const int G = 9, nc = arm_sweep_columns(m);
  const long B = arm_sweep_chunk_points(m, G);
  CHECK(B % G == 0 && B < G * G); /* whole lines, more than one chunk */
  static double all[81 * 8], part[81 * 8];
  CHECK(arm_sweep(m, d, G, all, &err) == 0);
  ArmData *fresh = arm_data_create(m);
  CHECK(arm_sweep_chunk(m, fresh, G, B, G * G - B, part, &err) == 0); /* the last chunk */
  CHECK(memcmp(part, all + B * nc, sizeof(double) * (size_t)((G * G - B) * nc)) == 0);
  CHECK(arm_sweep_chunk(m, fresh, G, 1, G, part, &err) == -1 && strstr(err.message, "whole lines"));
  arm_data_free(fresh);
  arm_data_free(d);
  arm_model_free(m);
}

/* FILE.part holding the first `rows` rows of the whole output (and `torn` bytes more) */
static void write_part(const char *part, const char *whole, int rows, int torn) {
  const char *cut = whole;
  for (int k = 0; k <= rows; k++) cut = strchr(cut, '\n') + 1; /* the header, then the rows */
  FILE *f = fopen(part, "w");
  if (f) fwrite(whole, 1, (size_t)(cut - whole) + (size_t)torn, f), fclose(f);
}

static void test_sweep_threads_stream_and_resume(void) {
  const char *out = "/tmp/armsim_test_sweep.csv", *part = "/tmp/armsim_test_sweep.csv.part";
  const char *args = "sweep --arm section --grid 6 --out /tmp/armsim_test_sweep.csv";
  char cmd[512];
  unlink(out);
  unlink(part);
  /* 216 points: 4 chunks of whole lines (60, 60, 60, 36) */
  CHECK(harness_run("sweep --arm section --grid 6 --threads 1") == 0);
  char *one = strdup(harness_out);
  CHECK(harness_run("sweep --arm section --grid 6 --threads 2") == 0);
  CHECK(!strcmp(one, harness_out)); /* any number of workers, the same bytes */
  snprintf(cmd, sizeof cmd, "%s --threads 2", args);
  CHECK(harness_run(cmd) == 0);
  char *file = slurp_alloc(out);
  CHECK(!strcmp(one, file) && access(part, F_OK) != 0); /* streamed, then renamed whole */
  free(file);
  /* interrupted runs: inside the third chunk with a torn line after; at a chunk's end;
   * before the first row (the header alone); with every row but not renamed */
  static const int cuts[][2] = {{130, 7}, {120, 0}, {0, 0}, {216, 0}, {0, -1}};
  snprintf(cmd, sizeof cmd, "%s --resume", args);
  for (size_t c = 0; c < sizeof cuts / sizeof cuts[0]; c++) {
    unlink(out);
    if (cuts[c][1] < 0) write_text(part, ""); /* made, nothing written */
    else write_part(part, one, cuts[c][0], cuts[c][1]);
    CHECK(harness_run(cmd) == 0);
    file = slurp_alloc(out);
    CHECK(!strcmp(one, file) && access(part, F_OK) != 0);
    free(file);
  }
  /* complete: nothing to do */
  CHECK(harness_run(cmd) == 0 && strstr(harness_err, "is complete"));
  /* another model's rows (the same grid, header and pressures) are refused, and left as they are */
  unlink(out);
  CHECK(harness_run("sweep --arm section --grid 6 --set force_gain=0.9") == 0);
  write_part(part, harness_out, 130, 7);
  char *before = slurp_alloc(part);
  CHECK(harness_run(cmd) == 2 && strstr(harness_err, "--resume: the last rows of /tmp/armsim_test_sweep.csv.part are "
                                                     "not what this sweep computes"));
  file = slurp_alloc(part);
  CHECK(!strcmp(before, file) && access(out, F_OK) != 0);
  free(file);
  free(before);
  /* another grid's */
  write_text(part, "p_1_1,p_1_2,p_1_3,s_1,kappa_1,phi_deg_1,tip_x,tip_y,tip_z\n101.325,101.325,101.325,0.4,0,0,0,0,0.4\n"
                   "101.325,101.325,200,0.4,0,0,0,0,0.4\n");
  CHECK(harness_run(cmd) == 2);
  CHECK(strstr(harness_err, "--resume: /tmp/armsim_test_sweep.csv.part's 2 rows are not this sweep's"));
  file = slurp_alloc(part);
  CHECK(strstr(file, "\n101.325,101.325,200,") && access(out, F_OK) != 0);
  free(file);
  write_text(part, "p1,p2,s,theta_deg,tip_x,tip_z\n");
  CHECK(harness_run(cmd) == 2);
  CHECK(strstr(harness_err, "does not begin with this sweep's header") && access(out, F_OK) != 0);
  unlink(part);
  write_text(out, "p1,p2,s,theta_deg,tip_x,tip_z\n"); /* a FILE that is not this sweep's */
  CHECK(harness_run(cmd) == 2 && strstr(harness_err, "is not this sweep's (another header)"));
  unlink(out);
  CHECK(harness_run("sweep --grid 4 --resume") == 2 && strstr(harness_err, "--resume: continues a CSV --out"));
  CHECK(harness_run("sweep --grid 4 --format json --out /tmp/armsim_test_sweep.csv --resume") == 2);
  CHECK(harness_run("sweep --grid 4 --threads 300") == 2 && strstr(harness_err, "--threads"));
  CHECK(harness_run("sweep --grid 4 --threads 1.5") == 2 && strstr(harness_err, "--threads: 1.5 is not a whole number"));
  /* memory holds 200000 rows; a file streams more */
  CHECK(harness_run("sweep --arm octarm --grid 5 --format json --out /tmp/armsim_test_sweep.csv") == 2);
  CHECK(strstr(harness_err, "more than the 200000 held in memory; lower --grid, or stream them to --out FILE.csv"));
  CHECK(access(out, F_OK) != 0 && access(part, F_OK) != 0);
  free(one);
}

const TestCase batch_tests[] = {
    {"batch: results in input order, each failure its own", test_batch_results_in_order},
    {"batch: refused options, nothing written", test_batch_refusals},
    {"batch: a scene's pressures by default, the model kept", test_batch_scene_defaults},
    {"batch: an answer before the input ends", test_batch_answers_before_the_input_ends},
    {"sweep: a chunk alone gives the whole sweep's rows", test_sweep_chunks_stand_alone},
    {"sweep: threads, streamed --out, --resume", test_sweep_threads_stream_and_resume},
    {NULL, NULL},
};
