/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-check.h: the main() of a Check test of lib/. Every suite runs forked, and
 * the exit status is the number of failed checks; a suite that ran no check at
 * all fails too (a wrongly linked Check runs zero checks and exits 0). */
#pragma once

#include <check.h>
#include <stdlib.h>

#define TH_CHECK_MAIN(suite_fn)                                       \
  int main (void)                                                     \
  {                                                                   \
    SRunner *runner = srunner_create (suite_fn ());                   \
    int failed, run;                                                  \
    srunner_run_all (runner, CK_NORMAL);                              \
    failed = srunner_ntests_failed (runner);                          \
    run = srunner_ntests_run (runner);                                \
    srunner_free (runner);                                            \
    return run == 0 ? 77 + 22 : (failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE); \
  }

/* A GError of domain DOM and code CODE_, with its message in the failure. */
#define ck_assert_error_matches(err, dom, code_)                                \
  ck_assert_msg ((err) != NULL && (err)->domain == (dom) && (err)->code == (code_), \
                 "expected error %s:%d, got %s", g_quark_to_string (dom),       \
                 (int) (code_), (err) ? (err)->message : "no error")
