/* --set KEY=VALUE, as the CLI splits it. */
#include "fuzz.h"
#include "model/params.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = fuzz_text(data, size);
  char err[ARM_ERR_SZ];
  ArmParams p;
  arm_params_preset(&p, "paper", err, sizeof err);
  char *eq = strchr(text, '=');
  if (eq) {
    *eq = '\0';
    err[0] = '\0';  /* so that a refusal that says nothing is seen as one */
    int rc = arm_params_set(&p, text, eq + 1, err, sizeof err);
    if (rc == 0) {
      err[0] = '\0';
      rc = arm_params_resolve(&p, err, sizeof err);
    }
    if (rc != 0 && !err[0]) abort();  /* a refusal always says why */
  }
  free(text);
  return 0;
}
