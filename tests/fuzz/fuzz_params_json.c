/* The parameter document loader (--params, the "params" of POST /api/sessions). */
#include "fuzz.h"
#include "model/params_io.h"
#include "model/damping.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = fuzz_text(data, size);
  ArmError err = {0};
  ArmParams p;
  arm_params_preset(&p, "consistent", &err);
  arm_error_clear(&err);  /* so that a refusal that says nothing is seen as one */
  if (arm_params_apply_json(&p, text, 1, &err) == 0 &&
      arm_params_resolve(&p, &err) == 0) {
    /* an accepted document makes a model and prints back */
    ArmModel *m = arm_model_create(&p, &err);
    arm_model_free(m);
    free(arm_params_to_json(&p));
  } else if (!err.message[0] || !err.field[0]) {
    abort();  /* a refusal always says why */
  }
  free(text);
  return 0;
}
