#include "harness.h"
const TestCase params_tests[] = {{NULL, NULL}};
