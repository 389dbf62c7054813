#include "harness.h"
const TestCase cli_tests[] = {{NULL, NULL}};
