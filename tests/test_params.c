/* Parameter and input validation through the library API: every rejected input gets
 * -1 and a message naming the field. */
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "model/calibrate.h"
#include "model/params_io.h"
#include "model/report.h"
#include "model/params_io.h"
#include "model/model.h"
#include "model/schedule.h"

static ArmParams base(void) {
  ArmParams p;
  ArmError err = {0};
  arm_params_preset(&p, "consistent", &err);
  return p;
}

/* set KEY=VALUE then resolve; expect failure with `field` in the message */
static int rejects(const char *key, const char *value, const char *field) {
  ArmParams p = base();
  ArmError err = {0};
  int rc = arm_params_set(&p, key, value, &err);
  if (rc == 0) rc = arm_params_resolve(&p, &err);
  if (rc == 0) {
    fprintf(stderr, "  %s=%s was accepted\n", key, value);
    return 0;
  }
  if (strncmp(err.message, field, strlen(field)) != 0) { /* a message begins with its field */
    fprintf(stderr, "  %s=%s: message '%s' does not begin with '%s'\n", key, value, err.message, field);
    return 0;
  }
  return 1;
}

static int json_rejects(const char *doc, const char *needle) {
  ArmParams p = base();
  ArmError err = {0};
  if (arm_params_apply_json(&p, doc, 1, &err) == 0 &&
      arm_params_resolve(&p, &err) == 0) {
    fprintf(stderr, "  accepted: %s\n", doc);
    return 0;
  }
  if (!strstr(err.message, needle)) {
    fprintf(stderr, "  message '%s' lacks '%s'\n", err.message, needle);
    return 0;
  }
  return 1;
}

static void test_presets_resolve(void) {
  ArmParams p;
  ArmError err = {0};
  CHECK(arm_params_preset(&p, "paper", &err) == 0);
  CHECK(p.kinematics == ARM_KIN_PAPER && p.actuation == ARM_ACT_PAPER && p.rotation == ARM_ROT_PAPER);
  /* Table I (data/params/table1.json) under every preset */
  CHECK(p.sections[0].modules == 3 && p.sections[0].rest_length == 0.3937 && p.sections[0].sleeve_diameter == 0.0127);
  CHECK((2 * p.sections[0].actuator_radius) == 2 * p.sections[0].sleeve_diameter && p.p_atm == 101.325);
  CHECK(arm_params_resolve(&p, &err) == 0);
  CHECK(p.sections[0].masses[0] == 0.14 && fabs(p.sections[0].masses[1] - 0.08) < 1e-15 && p.sections[0].masses[2] == 0.14);
  CHECK_NEAR(p.sections[0].inertias[1], 0.08 * 0.0127 * 0.0127, 1e-18);
  /* critical damping of the module's axial mode: c = ratio sqrt(2 N k0 m) */
  CHECK_NEAR(p.sections[0].damping[0], sqrt(2 * 3 * p.k0 * 0.14), 1e-12);
  CHECK(p.sections[0].bending_damping_ratio == 1); /* critically damped, as the paper says */
  CHECK(arm_params_preset(&p, "consistent", &err) == 0);
  CHECK(p.kinematics == ARM_KIN_ARC && p.actuation == ARM_ACT_WORK && p.rotation == ARM_ROT_ABS);
  CHECK(p.sections[0].bending_damping_ratio == 1);
  CHECK(arm_params_preset(&p, "bogus", &err) != 0 && strstr(err.message, "preset"));
}

static void test_mass_rule_for_any_n(void) {
  double m[ARM_MAX_MODULES];
  for (int n = 2; n <= 200; n += 37) {
    arm_params_default_masses(n, m);
    double sum = 0;
    for (int i = 0; i < n; i++) sum += m[i];
    CHECK_NEAR(sum, 0.36, 1e-12);
    CHECK_NEAR(m[0] - m[n / 2], n > 2 ? 0.06 : 0.0, 1e-12);
  }
}

static void test_document_round_trips(void) {
  ArmParams p = base(), q = base();
  ArmError err = {0};
  CHECK(arm_params_set(&p, "modules", "5", &err) == 0);
  CHECK(arm_params_set(&p, "stiffness.k1", "2.5", &err) == 0);
  CHECK(arm_params_set(&p, "masses", "0.1,0.05,0.05,0.05,0.1", &err) == 0);
  CHECK(arm_params_resolve(&p, &err) == 0);
  char *doc = arm_params_to_json(&p);
  CHECK(arm_params_apply_json(&q, doc, 1, &err) == 0);
  free(doc);
  CHECK(arm_params_resolve(&q, &err) == 0);
  CHECK(q.sections[0].modules == 5 && q.k1 == 2.5 && q.sections[0].masses[4] == 0.1 && q.sections[0].damping[2] == p.sections[0].damping[2]);
}

/* a section of any width holds up to 200 modules (600 coordinates at three a module);
 * the arm at most 200 in all */
static void test_section_of_200_modules(void) {
  ArmParams p = base();
  ArmError err = {0};
  CHECK(arm_params_set_name(&p, "arm", "section", &err) == 0);
  arm_params_set_section_modules(&p, 200);
  CHECK(arm_params_resolve(&p, &err) == 0 && arm_params_coordinates(&p) == 600);
  CHECK(arm_params_set_name(&p, "arm", "octarm", &err) == 0);
  arm_params_set_section_modules(&p, 67);
  CHECK(arm_params_resolve(&p, &err) == -1 && !strcmp(err.field, "sections") && strstr(err.message, "201 modules"));
  arm_params_set_section_modules(&p, 66);
  CHECK(arm_params_resolve(&p, &err) == 0 && arm_params_coordinates(&p) == 594);
}

static void test_rejects_modules_out_of_range(void) {
  CHECK(rejects("modules", "0", "modules"));
  CHECK(rejects("modules", "201", "modules"));
  CHECK(rejects("modules", "2.5", "modules"));
  /* a struct filled by hand is checked by resolve too: 1 and 200 pass, 0 and 201 do not */
  static const int n[4] = {1, 200, 0, 201};
  for (int k = 0; k < 4; k++) {
    ArmParams p = base();
    ArmError err = {0};
    arm_params_set_section_modules(&p, n[k]);
    const int rc = arm_params_resolve(&p, &err);
    /* refused naming the key itself (not the arm's totals, checked after it) */
    CHECK(k < 2 ? rc == 0 : rc != 0 && !strcmp(err.field, "modules") && !strncmp(err.message, "modules: ", 9));
  }
}

static void test_rejects_nan_and_inf(void) {
  CHECK(rejects("stiffness.k0", "nan", "stiffness.k0"));
  CHECK(rejects("gravity", "inf", "gravity"));
  CHECK(rejects("masses", "0.1,nan,0.1", "masses[1]"));
  CHECK(json_rejects("{\"force_gain\": 1e999}", "force_gain"));
}

static void test_rejects_nonpositive_masses_stiffness_lengths(void) {
  CHECK(rejects("masses", "0.1,-0.1,0.1", "masses[1]"));
  CHECK(rejects("masses", "0.1,0,0.1", "masses[1]"));
  CHECK(rejects("stiffness.k0", "0", "stiffness.k0"));
  CHECK(rejects("stiffness.k0", "-3", "stiffness.k0"));
  CHECK(rejects("stiffness.k1", "-10", "stiffness.k1")); /* k_act(p_max) < 0 */
  CHECK(rejects("rest_length", "0", "rest_length"));
  CHECK(rejects("rod_length", "-0.01", "rod_length"));
  CHECK(rejects("sleeve_diameter", "0", "sleeve_diameter"));
  CHECK(rejects("inertias", "1e-5,0,1e-5", "inertias[1]"));
  CHECK(rejects("damping", "1,-1,1", "damping[1]"));
}

static void test_rejects_wrong_list_lengths(void) {
  CHECK(rejects("masses", "0.1,0.1", "masses"));
  CHECK(rejects("damping", "1,1,1,1", "damping"));
}

static void test_rejects_unknown_keys(void) {
  CHECK(rejects("stiffnes.k0", "1", "stiffnes.k0"));
  CHECK(rejects("kinematics", "spline", "kinematics"));
  CHECK(json_rejects("{\"stiffness\": {\"k2\": 1}}", "stiffness.k2"));
  CHECK(json_rejects("{\"mass\": [0.1]}", "mass"));
  CHECK(json_rejects("{\"modules\": 3, \"modules\": 4}", "duplicate"));
  CHECK(json_rejects("{\"modules\": \"3\"}", "modules"));
}

/* Each form's document has its own keys: the planar one's section keys are section 1's,
 * which an arm of sections names sections.J.KEY; gravity_vector is not the planar arm's.
 * Each refusal names the key and leaves the parameters as they were. */
static void test_rejects_the_other_forms_keys(void) {
  ArmError err = {0};
  ArmParams p = base(), before;
  CHECK(arm_params_set(&p, "gravity_vector", "1,0,9", &err) == -1 && !strcmp(err.field, "gravity_vector") &&
        strstr(err.message, "not a key of the planar arm"));
  CHECK(arm_params_set_name(&p, "arm", "section", &err) == 0);
  before = p;
  static const char *const keys[][2] = {{"rest_length", "0.5"}, {"masses", "0.1,0.1,0.1"},
                                        {"rod_length", "0.03"}, {"sleeve_diameter", "0.01"},
                                        {"damping_ratio", "0.5"}, {"bending_damping", "1,1,1"}};
  for (int i = 0; i < 6; i++) {
    CHECK(arm_params_set(&p, keys[i][0], keys[i][1], &err) == -1 && !strcmp(err.field, keys[i][0]) &&
          strstr(err.message, "a key of the planar arm") && strstr(err.message, "sections.J."));
    CHECK(!memcmp(&p, &before, sizeof p));
  }
  CHECK(json_rejects("{\"arm\": \"octarm\", \"rest_length\": 0.5}", "rest_length: a key of the planar arm"));
  CHECK(json_rejects("{\"arm\": \"planar\", \"gravity_vector\": [0, 0, 9]}", "gravity_vector"));
  /* modules and gravity stay every arm's: every section's modules, gravity along +z */
  CHECK(arm_params_set(&p, "modules", "4", &err) == 0 && p.sections[0].modules == 4);
  CHECK(arm_params_set(&p, "gravity", "5", &err) == 0 && p.gravity_vector[2] == 5);
  CHECK(arm_params_set(&p, "sections.1.rest_length", "0.5", &err) == 0 && p.sections[0].rest_length == 0.5);
  /* a section of two actuators bends in its x-z plane: its actuators on the x axis */
  CHECK(arm_params_set(&p, "sections.1.actuators", "2", &err) == 0);
  CHECK(arm_params_set(&p, "sections.1.actuator_angles_deg", "90,270", &err) == 0);
  CHECK(arm_params_resolve(&p, &err) == -1 && !strcmp(err.field, "sections.1.actuator_angles_deg") &&
        strstr(err.message, "[0]: 90 deg is off the x axis"));
  CHECK(arm_params_set(&p, "sections.1.actuator_angles_deg", "0,-180", &err) == 0 && arm_params_resolve(&p, &err) == 0);
}

/* The paper's variants are options of every arm; an arm of sections starts from the
 * consistent ones (the paper's are of its planar section), so `--preset paper --arm
 * section` keeps the numbers it gave before they were the chain's options */
static void test_switches_follow_the_arm(void) {
  ArmParams p;
  ArmError err = {0};
  CHECK(arm_params_preset(&p, "paper", &err) == 0 && p.kinematics == ARM_KIN_PAPER);
  CHECK(arm_params_set_name(&p, "arm", "octarm", &err) == 0);
  CHECK(p.kinematics == ARM_KIN_ARC && p.actuation == ARM_ACT_WORK && p.rotation == ARM_ROT_ABS);
  CHECK(p.force_gain > 0.0304 && p.force_gain < 0.0305); /* the preset's constants stay */
  CHECK(arm_params_set(&p, "kinematics", "paper", &err) == 0 && p.kinematics == ARM_KIN_PAPER);
  CHECK(arm_params_set(&p, "rotation", "paper", &err) == 0 && p.rotation == ARM_ROT_PAPER);
  char *doc = arm_params_to_json(&p);
  CHECK(doc && strstr(doc, "\"kinematics\":\t\"paper\"") && strstr(doc, "\"actuation\":\t\"work\""));
  ArmParams q = base();
  CHECK(doc && arm_params_apply_json(&q, doc, 1, &err) == 0 && q.kinematics == ARM_KIN_PAPER &&
        q.rotation == ARM_ROT_PAPER && q.actuation == ARM_ACT_WORK && q.arm == ARM_ARM_OCTARM);
  free(doc);
  CHECK(arm_params_set_name(&p, "arm", "planar", &err) == 0); /* back to the preset's */
  CHECK(p.kinematics == ARM_KIN_PAPER && p.actuation == ARM_ACT_PAPER && p.rotation == ARM_ROT_PAPER);
}

static void test_rejects_malformed_json_with_position(void) {
  CHECK(json_rejects("{\n  \"modules\": 3,\n  \"gravity\": ,\n}", "line 3"));
  CHECK(json_rejects("[1, 2]", "object"));
}

static void test_rejects_pressure_outside_range(void) {
  ArmParams p = base();
  ArmError err = {0};
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  ArmData *d = arm_data_create(m);
  CHECK(arm_data_set_pressures(d, 500, 200, &err) != 0);
  CHECK(strstr(err.message, "p1") && strstr(err.message, "448.15"));
  CHECK(arm_data_set_pressures(d, 200, 90, &err) != 0 && strstr(err.message, "p2"));
  CHECK(arm_data_set_pressures(d, NAN, 200, &err) != 0 && strstr(err.message, "p1"));
  CHECK(d->p[0] == p.p_atm && d->p[1] == p.p_atm && !d->pressures_changed); /* nothing changed */
  /* the ends of [p_min, p_max] are in, one ulp beyond either is out */
  const double lo = 101.325, hi = 448.15;
  CHECK(arm_data_set_pressures(d, nextafter(hi, INFINITY), 200, &err) != 0 && strstr(err.message, "p1"));
  CHECK(arm_data_set_pressures(d, 200, nextafter(lo, -INFINITY), &err) != 0 && strstr(err.message, "p2"));
  CHECK(d->p[0] == p.p_atm && d->p[1] == p.p_atm);
  CHECK(arm_data_set_pressures(d, hi, lo, &err) == 0 && d->p[0] == hi && d->p[1] == lo);
  arm_data_free(d);
  arm_model_free(m);
}

static void test_rejects_malformed_schedule_rows(void) {
  ArmParams p = base();
  ArmError err = {0};
  ArmModel *m = arm_model_create(&p, &err);
  CHECK(m);
  ArmSchedule s;
  CHECK(arm_schedule_parse("# steps\nt,p1,p2\n0,200,110\n1.5,101.325,300\n", m, &s, &err) == 0);
  CHECK(s.n == 2 && s.steps[1].t == 1.5 && s.steps[1].p[1] == 300);
  arm_schedule_free(&s);
  const char *bad[][2] = {
      {"0,200\n", "line 1"},                 /* field count */
      {"0,200,110\n1,abc,110\n", "line 2"},  /* not a number */
      {"0,200,110\n0,200,110\n", "line 2"},  /* time not increasing */
      {"0,500,110\n", "p1"},                 /* outside the range */
      {"-1,200,110\n", "line 1"},            /* negative time */
      {"# nothing\n", "no rows"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    CHECK(arm_schedule_parse(bad[i][0], m, &s, &err) != 0);
    if (!strstr(err.message, bad[i][1])) fprintf(stderr, "  '%s' for %s\n", err.message, bad[i][0]);
    CHECK(strstr(err.message, bad[i][1]));
  }
  arm_model_free(m);
}

const TestCase params_tests[] = {
    {"params: presets resolve to Table I and the paper's rules", test_presets_resolve},
    {"params: mass rule for any N", test_mass_rule_for_any_n},
    {"params: document round-trips", test_document_round_trips},
    {"params: rejects modules out of range", test_rejects_modules_out_of_range},
    {"params: a section of 200 modules, 200 in all", test_section_of_200_modules},
    {"params: rejects NaN and inf", test_rejects_nan_and_inf},
    {"params: rejects non-positive masses, stiffness, lengths", test_rejects_nonpositive_masses_stiffness_lengths},
    {"params: rejects wrong list lengths", test_rejects_wrong_list_lengths},
    {"params: rejects unknown keys and wrong types", test_rejects_unknown_keys},
    {"params: rejects the other form's keys, changing nothing", test_rejects_the_other_forms_keys},
    {"params: the paper's variants follow the arm", test_switches_follow_the_arm},
    {"params: rejects malformed JSON with its line", test_rejects_malformed_json_with_position},
    {"params: rejects pressures outside the range", test_rejects_pressure_outside_range},
    {"params: rejects malformed schedule rows", test_rejects_malformed_schedule_rows},
    {NULL, NULL},
};
