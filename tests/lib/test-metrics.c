/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-metrics: eqs. (7)-(9) and the cross-correlation. */
#include <math.h>

#include "th-check.h"
#include "th-metrics.h"

START_TEST (test_sl_avg_figure_3)
{
  /* the paper's Fig. 3: segments of 6, 3, 2, 11 and 3 frames, SL_avg = 25 / 5 = 5 */
  static const guint groups[] = { 1 };
  static const guint lengths[] = { 6, 3, 2, 11, 3 };
  g_autoptr (ThUnitTable) t = th_unit_table_new (1, groups);
  guint32 path[25];
  guint got[25], n = 0, base = 0;
  float x = 0.f;

  /* five recorded sentences of 20 frames; segment s plays sentence s from frame 2 */
  for (guint s = 0; s < 5; s++)
    for (guint f = 0; f < 20; f++)
      ck_assert (th_unit_table_add (t, s, f, TH_PH_AA, &x, NULL));
  ck_assert (th_unit_table_finish (t, NULL));
  for (guint s = 0; s < 5; s++) {
    for (guint f = 0; f < lengths[s]; f++)
      path[n++] = base + 2 + f;
    base += 20;
  }
  ck_assert_double_eq_tol (th_metric_sl_avg (t, path, n), 5.0, 1e-12);
  ck_assert_uint_eq (th_metric_segments (t, path, n, got), 5);
  for (guint s = 0; s < 5; s++)
    ck_assert_uint_eq (got[s], lengths[s]);
  /* a repeated frame breaks a segment twice: 6 = (1) (1) (4) */
  path[1] = path[0];
  ck_assert_uint_eq (th_metric_segments (t, path, n, NULL), 7);
  ck_assert_double_eq (th_metric_sl_avg (t, path, 0), 0.0);
}
END_TEST

START_TEST (test_tc_vc_avg)
{
  g_autoptr (ThPath) path = th_path_new (4);
  path->c1 = 2.0;
  path->c2 = 1.0;
  ck_assert_double_eq_tol (th_metric_tc_avg (path), 0.5, 1e-12);
  ck_assert_double_eq_tol (th_metric_vc_avg (path), 0.25, 1e-12);
}
END_TEST

START_TEST (test_ncc)
{
  float a[100], b[100], c[100], flat[100];
  int lag = 99;

  for (int i = 0; i < 100; i++) {
    a[i] = sinf (i * 0.3f);
    b[i] = 2.f * sinf ((i - 3) * 0.3f) + 1.f;   /* a delayed by 3, scaled and offset */
    c[i] = -a[i];
    flat[i] = 4.f;
  }
  ck_assert_double_eq_tol (th_ncc (a, a, 100, 5, &lag), 1.0, 1e-6);
  ck_assert_int_eq (lag, 0);
  ck_assert_double_eq_tol (th_ncc (a, b, 100, 5, &lag), 1.0, 1e-5);
  ck_assert_int_eq (lag, 3);
  /* without a lag range the delay costs correlation */
  ck_assert (th_ncc (a, b, 100, 0, &lag) < 0.96);
  ck_assert_double_eq_tol (th_ncc (a, c, 100, 0, NULL), -1.0, 1e-6);
  ck_assert_double_eq (th_ncc (a, flat, 100, 3, NULL), 0.0);
  ck_assert_double_eq (th_ncc (a, a, 1, 3, NULL), 0.0);
}
END_TEST

START_TEST (test_pearson)
{
  const double a[] = { 1, 2, 3, 4 }, b[] = { 2, 4, 6, 8.5 }, c[] = { 4, 3, 2, 1 };
  const double flat[] = { 5, 5, 5, 5 };
  ck_assert_double_gt (th_pearson (a, b, 4), 0.99);
  ck_assert_double_eq_tol (th_pearson (a, c, 4), -1.0, 1e-12);
  ck_assert_double_eq (th_pearson (a, flat, 4), 0.0);
  ck_assert_double_eq (th_pearson (a, b, 0), 0.0);
}
END_TEST

START_TEST (test_ncc_multi)
{
  float a[50 * 2], b[50 * 2];
  int lag;

  for (int i = 0; i < 50; i++) {
    a[i * 2] = sinf (i * 0.4f);
    a[i * 2 + 1] = cosf (i * 0.25f);
    b[i * 2] = a[i * 2];
    b[i * 2 + 1] = -a[i * 2 + 1];
  }
  /* one parameter agrees, the other is inverted: the mean is 0 at lag 0 */
  ck_assert_double_eq_tol (th_ncc_multi (a, b, 50, 2, 0, &lag), 0.0, 1e-6);
  ck_assert_double_eq_tol (th_ncc_multi (a, a, 50, 2, 4, &lag), 1.0, 1e-6);
  ck_assert_int_eq (lag, 0);
}
END_TEST

static Suite *
metrics_suite (void)
{
  Suite *s = suite_create ("metrics");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_sl_avg_figure_3);
  tcase_add_test (tc, test_tc_vc_avg);
  tcase_add_test (tc, test_ncc);
  tcase_add_test (tc, test_ncc_multi);
  tcase_add_test (tc, test_pearson);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (metrics_suite)
