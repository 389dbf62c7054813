/* The measurement CSV of validate and calibrate (--data). */
#include <math.h>

#include "fuzz.h"
#include "model/validate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = fuzz_text(data, size);
  ArmError err = {0};
  ArmDataset ds;
  err.message[0] = '\0';
  if (arm_dataset_parse(text, "fuzz", &ds, &err) == 0) {
    for (int i = 0; i < ds.n; i++)
      if (!isfinite(ds.rows[i].p1) || !isfinite(ds.rows[i].s) || (ds.rows[i].gravity & ~1)) abort();
    (void)arm_table_rms(&ds, 1, NULL, NULL);
    arm_dataset_free(&ds);
  } else if (!err.message[0]) {
    abort();  /* a refusal always says why */
  }
  free(text);
  return 0;
}
