/* build/armsim's farm: threads in this process (armsim-mpi links mpi/farm_mpi.c instead). */
#include "farm.h"

int arm_farm_run(const ArmFarmJob *job, char *why, size_t why_sz) { return arm_farm_run_threads(job, why, why_sz); }

int arm_farm_init(int *argc, char ***argv) {
  (void)argc, (void)argv;
  return 0;
}

void arm_farm_finalize(void) {}
int arm_farm_rank(void) { return 0; }
int arm_farm_size(void) { return 1; }
const char *arm_farm_kind(void) { return "threads"; }
