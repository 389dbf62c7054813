/* The pressure schedule CSV (--schedule). */
#include "fuzz.h"
#include "model/schedule.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static ArmModel *m = NULL;
  char err[ARM_ERR_SZ];
  if (!m) {
    ArmParams p;
    arm_params_preset(&p, "consistent", err, sizeof err);
    arm_params_resolve(&p, err, sizeof err);
    m = arm_model_create(&p, err, sizeof err);
  }
  char *text = fuzz_text(data, size);
  ArmSchedule s;
  if (arm_schedule_parse(text, m, &s, err, sizeof err) == 0) {
    for (int i = 1; i < s.n; i++)
      if (!(s.steps[i].t > s.steps[i - 1].t)) abort();  /* times strictly increase */
    arm_schedule_free(&s);
  }
  free(text);
  return 0;
}
