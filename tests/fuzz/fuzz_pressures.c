/* The body of POST /api/sessions/{id}/pressures, into a live session. */
#include <math.h>

#include "fuzz.h"
#include "model/json.h"
#include "server/sessions.h"

static void no_wake(void *conn) { (void)conn; }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static SessionTable *t = NULL;
  static Session *s = NULL;
  char err[ARM_ERR_SZ], field[64];
  if (!t) {
    SessionConfig cfg = {4, 1e9, 30, 1, no_wake};
    ArmParams p;
    int status;
    arm_params_preset(&p, "consistent", err, sizeof err);
    arm_params_resolve(&p, err, sizeof err);
    t = st_create(&cfg);
    s = st_create_session(t, &p, &status, err, sizeof err);
  }
  char *text = fuzz_text(data, size);
  double p1, p2;
  err[0] = field[0] = '\0';  /* so that a refusal that names nothing is seen as one */
  if (arm_json_parse_pressures(text, &p1, &p2, field, sizeof field, err, sizeof err) == 0) {
    if (!isfinite(p1) || !isfinite(p2)) abort();
    if (session_set_pressures(s, p1, p2, field, sizeof field, err, sizeof err) != 0 &&
        (!field[0] || !err[0]))
      abort();
  } else if (!field[0] || !err[0]) {
    abort();  /* every refusal names its field */
  }
  free(text);
  return 0;
}
