/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Meant to fail (meson: should_fail): if this "passes", the runner counts nothing. */
#include "th-check.h"

START_TEST (test_must_fail)
{
  ck_assert_msg (0, "this check fails on purpose");
}
END_TEST

static Suite *
must_fail_suite (void)
{
  Suite *s = suite_create ("must-fail");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_must_fail);
  suite_add_tcase (s, tc);
  return s;
}

/* No zero-check guard here: a runner that runs nothing exits 0, and meson reports
 * this should_fail test as an unexpected pass. */
int
main (void)
{
  SRunner *runner = srunner_create (must_fail_suite ());
  int failed;
  srunner_run_all (runner, CK_NORMAL);
  failed = srunner_ntests_failed (runner);
  srunner_free (runner);
  return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
