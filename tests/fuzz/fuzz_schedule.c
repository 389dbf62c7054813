/* The pressure schedule CSV (--schedule). */
#include "fuzz.h"
#include "model/params_io.h"
#include "model/damping.h"
#include "model/schedule.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static ArmModel *m = NULL;
  ArmError err = {0};
  if (!m) {
    ArmParams p;
    arm_params_preset(&p, "consistent", &err);
    arm_params_resolve(&p, &err);
    m = arm_model_create(&p, &err);
  }
  char *text = fuzz_text(data, size);
  ArmSchedule s;
  err.message[0] = '\0';
  if (arm_schedule_parse(text, m, &s, &err) == 0) {
    for (int i = 1; i < s.n; i++)
      if (!(s.steps[i].t > s.steps[i - 1].t)) abort();  /* times strictly increase */
    for (int i = 0; i < s.n; i++)                        /* within the working range */
      if (!(s.steps[i].p[0] >= m->par.p_min && s.steps[i].p[0] <= m->par.p_max &&
            s.steps[i].p[1] >= m->par.p_min && s.steps[i].p[1] <= m->par.p_max))
        abort();
    arm_schedule_free(&s);
  } else if (!err.message[0]) {
    abort();  /* a refusal always says why */
  }
  free(text);
  return 0;
}
