/* The body of POST /api/sessions/{id}/pressures, into a live session. */
#include <math.h>

#include "fuzz.h"
#include "model/params_io.h"
#include "server/documents.h"
#include "server/sessions.h"

static void no_wake(void *conn) { (void)conn; }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static ArmSessionTable *t = NULL;
  static ArmSession *s = NULL;
  ArmError err = {0};
  if (!t) {
    const ArmSessionConfig cfg = {.max_sessions = 4, .idle_timeout_s = 1e9, .rate_hz = 30, .history_s = 1, .wake = no_wake};
    ArmParams p;
    int status;
    arm_params_preset(&p, "consistent", &err);
    arm_params_resolve(&p, &err);
    t = arm_sessions_create(&cfg);
    s = arm_sessions_add(t, &p, NULL, 0, NULL, 0, &status, &err);
  }
  char *text = fuzz_text(data, size);
  double p[2];
  arm_error_clear(&err);  /* so that a refusal that names nothing is seen as one */
  if (arm_json_parse_pressures(text, 2, p, &err) == 0) {
    if (!isfinite(p[0]) || !isfinite(p[1])) abort();
    if (arm_session_set_pressures(s, p, 2, &err) != 0 &&
        (!err.field[0] || !err.message[0]))
      abort();
  } else if (!err.field[0] || !err.message[0]) {
    abort();  /* every refusal names its field */
  }
  free(text);
  return 0;
}
