/* --set KEY=VALUE, as the CLI splits it. */
#include "fuzz.h"
#include "model/params_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = fuzz_text(data, size);
  ArmError err = {0};
  ArmParams p;
  arm_params_preset(&p, "paper", &err);
  char *eq = strchr(text, '=');
  if (eq) {
    *eq = '\0';
    arm_error_clear(&err);  /* so that a refusal that says nothing is seen as one */
    int rc = arm_params_set(&p, text, eq + 1, &err);
    if (rc == 0) {
      arm_error_clear(&err);
      rc = arm_params_resolve(&p, &err);
    }
    if (rc != 0 && (!err.message[0] || !err.field[0])) abort();  /* a refusal says why, and of what */
  }
  free(text);
  return 0;
}
