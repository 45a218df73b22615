/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-cost: eqs. (1)-(6) against values worked out by hand. */
#include <math.h>

#include "th-check.h"
#include "th-cost.h"
#include "th-viterbi.h"

/* One sequence SIL P AA SIL, one feature group of 2 dims and one of 1. */
static ThUnitTable *
small_table (void)
{
  static const guint groups[] = { 2, 1 };
  static const ThPhoneme ph[] = { TH_PH_SIL, TH_PH_P, TH_PH_AA, TH_PH_SIL };
  static const float x[][3] = { { 0, 0, 0 }, { 3, 4, 1 }, { 0, 0, 0 }, { 1, 1, 1 } };
  ThUnitTable *t = th_unit_table_new (2, groups);
  for (int u = 0; u < 4; u++)
    ck_assert (th_unit_table_add (t, 0, u, ph[u], x[u], NULL));
  ck_assert (th_unit_table_finish (t, NULL));
  return t;
}

START_TEST (test_target_cost)
{
  g_autoptr (ThUnitTable) t = small_table ();
  ThCostParams p;
  const guint8 window[3] = { TH_PH_SIL, TH_PH_P, TH_PH_AA };

  th_cost_params_init (&p);
  p.n = 1;
  p.beta1 = logf (0.5f); /* v = (0.5, 1, 0.5) / 2 = (0.25, 0.5, 0.25) */
  /* unit 1 was recorded in exactly this context */
  ck_assert_float_eq_tol (th_target_cost (&p, window, th_unit_table_unit (t, 1)), 0.f, 1e-7f);
  /* unit 2 (context P AA SIL): .25 M(SIL,P) + .5 M(P,AA) + .25 M(AA,SIL)
   * = .25 * .098241 + .5 * .653350 + .25 * .585483 = .497606 */
  ck_assert_float_eq_tol (th_target_cost (&p, window, th_unit_table_unit (t, 2)), 0.497606f, 1e-5f);
  /* n = 0: just M of the frame's own phoneme */
  p.n = 0;
  ck_assert_float_eq_tol (th_target_cost (&p, window + 1, th_unit_table_unit (t, 2)),
                          0.653350f, 1e-5f);
  /* the context of the first unit reaches past the sequence: silence */
  ck_assert_int_eq (th_unit_table_unit (t, 0)->context[TH_MAX_CONTEXT - 1], TH_PH_SIL);
  ck_assert_int_eq (th_unit_table_unit (t, 0)->context[TH_MAX_CONTEXT + 2], TH_PH_AA);
}
END_TEST

START_TEST (test_visual_cost)
{
  g_autoptr (ThUnitTable) t = small_table ();
  ThCostParams p;

  th_cost_params_init (&p);
  p.n_groups = 2;
  p.k[0] = 0.5f;
  p.k[1] = 2.f;
  /* 0.5 * ||(3,4)|| + 2 * |1| = 4.5 */
  ck_assert_float_eq_tol (th_visual_cost (&p, t, th_unit_table_features (t, 1),
                                          th_unit_table_features (t, 0)), 4.5f, 1e-6f);
  /* 0.5 * ||(2,3)|| + 2 * 0 */
  ck_assert_float_eq_tol (th_visual_cost (&p, t, th_unit_table_features (t, 1),
                                          th_unit_table_features (t, 3)),
                          0.5f * sqrtf (13.f), 1e-6f);
}
END_TEST

START_TEST (test_skip_cost)
{
  ThCostParams p;
  ThUnit a = { .sequence = 1, .frame = 10 }, b = a;

  th_cost_params_init (&p);
  p.beta2 = 0.5f;
  p.p = 4;
#define SKIP(seq, fr) (b.sequence = (seq), b.frame = (fr), th_skip_cost (&p, &a, &b))
  ck_assert_float_eq (SKIP (1, 9), 0.f);                        /* next recorded frame */
  ck_assert_float_eq_tol (SKIP (1, 10), expf (0.5f), 1e-6f);    /* w_1: the same frame */
  ck_assert_float_eq_tol (SKIP (1, 8), expf (1.0f), 1e-6f);     /* w_2 */
  ck_assert_float_eq_tol (SKIP (1, 7), expf (1.5f), 1e-6f);     /* w_3 */
  ck_assert_float_eq_tol (SKIP (1, 6), expf (2.0f), 1e-6f);     /* w_p, jump = p */
  ck_assert_float_eq_tol (SKIP (1, 0), expf (2.0f), 1e-6f);     /* w_p, jump > p */
  ck_assert_float_eq_tol (SKIP (2, 9), expf (2.0f), 1e-6f);     /* another sequence */
  ck_assert_float_eq_tol (SKIP (1, 11), expf (1.0f), 1e-6f);    /* one back: w_2 */
  ck_assert_float_eq_tol (SKIP (1, 13), expf (1.5f), 1e-6f);    /* three back: w_3 */
#undef SKIP
}
END_TEST

START_TEST (test_concat_and_path_cost)
{
  g_autoptr (ThUnitTable) t = small_table ();
  g_autoptr (ThPath) path = th_path_new (3);
  const guint8 targets[3] = { TH_PH_P, TH_PH_AA, TH_PH_SIL };
  ThCostParams p;
  double pc = 0.0;

  th_cost_params_init (&p);
  p.n_groups = 2;
  p.k[0] = 0.5f;
  p.k[1] = 2.f;
  p.wtc = 1.5f;
  p.wcc = 0.5f;
  p.wccf = 2.f;
  p.wccg = 3.f;
  p.beta2 = 0.3f;
  /* eq. (2): unit 1 follows unit 0 as recorded: it is unit 0's continuation
   * itself, so 2 * 0 + 3 * 0 (the paper's f (1, 0) would be 4.5) */
  ck_assert_float_eq_tol (th_concat_cost (&p, t, 1, 0), 0.f, 1e-6f);
  /* unit 3 after unit 1 is a jump of 2, measured against unit 1's continuation
   * unit 2 (0, 0, 0): 2 * (0.5 * ||(1,1)|| + 2 * 1) + 3 * exp (2 * 0.3) */
  ck_assert_float_eq_tol (th_concat_cost (&p, t, 3, 1),
                          2.f * (0.5f * sqrtf (2.f) + 2.f) + 3.f * expf (0.6f), 1e-5f);
  /* unit 2 after unit 3, the end of its recording: against unit 3 itself,
   * 2 * (0.5 * ||(1,1)|| + 2 * 1) + 3 * exp (2 * 0.3) (one back: w_2) */
  ck_assert_float_eq_tol (th_concat_cost (&p, t, 2, 3),
                          2.f * (0.5f * sqrtf (2.f) + 2.f) + 3.f * expf (0.6f), 1e-5f);
  ck_assert_ptr_eq (th_unit_table_join_features (t, 1), th_unit_table_features (t, 2));
  ck_assert_ptr_eq (th_unit_table_join_features (t, 3), th_unit_table_features (t, 3));

  /* eq. (5) frame by frame equals eq. (6) from C1, C2, C3 */
  path->units[0] = 1;
  path->units[1] = 2;
  path->units[2] = 0;
  th_path_score (path, t, &p, targets);
  for (int i = 0; i < 3; i++)
    pc += p.wtc * path->tc[i] + (i ? p.wcc * th_concat_cost (&p, t, path->units[i],
                                                              path->units[i - 1]) : 0.0);
  ck_assert_double_eq_tol (path->pc, pc, 1e-4);
  ck_assert_double_eq_tol (path->pc, p.wtc * path->c1 + p.wcc * p.wccf * path->c2
                                      + p.wcc * p.wccg * path->c3, 1e-9);
  /* unit 2 follows unit 1 as recorded, unit 0 after unit 2 is two back: w_2 */
  ck_assert_float_eq (path->sc[1], 0.f);
  ck_assert_float_eq_tol (path->sc[2], expf (2 * p.beta2), 1e-6f);
  ck_assert_double_eq_tol (path->c3, expf (2 * p.beta2), 1e-6);
  ck_assert_float_eq (path->vc[0], 0.f);
}
END_TEST

START_TEST (test_params_validation)
{
  g_autoptr (ThUnitTable) t = small_table ();
  ThCostParams p;
  GError *error = NULL;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  ck_assert (th_cost_params_validate (&p, t, &error));
  ck_assert_int_eq (p.n_groups, 2);
  p.n = TH_MAX_CONTEXT + 1;
  ck_assert (!th_cost_params_validate (&p, t, &error));
  ck_assert_error_matches (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS);
  g_clear_error (&error);
  p.n = 2;
  p.beta1 = 0.3f;
  ck_assert (!th_cost_params_validate (&p, t, &error));
  g_clear_error (&error);
  p.beta1 = -0.3f;
  p.wccg = -1.f;
  ck_assert (!th_cost_params_validate (&p, t, &error));
  g_clear_error (&error);
  p.wccg = NAN;
  ck_assert (!th_cost_params_validate (&p, t, &error));
  g_clear_error (&error);
  p.wccg = 1.f;
  p.k[1] = -2.f;
  ck_assert (!th_cost_params_validate (&p, t, &error));
  g_clear_error (&error);
}
END_TEST

START_TEST (test_discrimination_weights)
{
  /* group 0 (2 dims) tells visemes apart; group 1 (2 dims) is the same noise everywhere */
  static const guint groups[] = { 2, 2 };
  g_autoptr (ThUnitTable) t = th_unit_table_new (2, groups);
  GRand *rand = g_rand_new_with_seed (7);
  float k[2];

  for (guint u = 0; u < 400; u++) {
    ThPhoneme ph = u % 2 ? TH_PH_AA : TH_PH_P;
    float x[4] = { (ph == TH_PH_AA ? 5.f : -5.f) + g_rand_double_range (rand, -1, 1),
                   g_rand_double_range (rand, -1, 1),
                   g_rand_double_range (rand, -5, 5), g_rand_double_range (rand, -5, 5) };
    ck_assert (th_unit_table_add (t, 0, u, ph, x, NULL));
  }
  g_rand_free (rand);
  ck_assert (th_unit_table_finish (t, NULL));
  th_unit_table_discrimination_weights (t, k);
  ck_assert (k[0] > 0.f && k[1] >= 0.f);
  ck_assert_msg (k[0] > 20.f * k[1], "k = %g, %g", k[0], k[1]);
}
END_TEST

START_TEST (test_table_order)
{
  static const guint groups[] = { 1 };
  g_autoptr (ThUnitTable) t = th_unit_table_new (1, groups);
  GError *error = NULL;
  float x = 0.f, bad = NAN;

  ck_assert (th_unit_table_add (t, 1, 5, TH_PH_AA, &x, NULL));
  ck_assert (!th_unit_table_add (t, 1, 5, TH_PH_AA, &x, &error));
  ck_assert_error_matches (error, TH_UNITS_ERROR, TH_UNITS_ERROR_INVALID);
  g_clear_error (&error);
  ck_assert (!th_unit_table_add (t, 0, 9, TH_PH_AA, &x, &error));
  g_clear_error (&error);
  ck_assert (!th_unit_table_add (t, 2, 0, TH_N_PHONEMES, &x, &error));
  g_clear_error (&error);
  ck_assert (!th_unit_table_add (t, 2, 0, TH_PH_P, &bad, &error));
  g_clear_error (&error);
  ck_assert (th_unit_table_add (t, 1, 6, TH_PH_M, &x, NULL));
  ck_assert (th_unit_table_finish (t, NULL));
  ck_assert_int_eq (th_unit_table_successor (t, 0), 1);
  ck_assert_int_eq (th_unit_table_successor (t, 1), -1);
}
END_TEST

START_TEST (test_empty_table)
{
  static const guint groups[] = { 1 };
  g_autoptr (ThUnitTable) t = th_unit_table_new (1, groups);
  GError *error = NULL;
  ck_assert (!th_unit_table_finish (t, &error));
  ck_assert_error_matches (error, TH_UNITS_ERROR, TH_UNITS_ERROR_EMPTY);
  g_clear_error (&error);
}
END_TEST

static Suite *
cost_suite (void)
{
  Suite *s = suite_create ("cost");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_target_cost);
  tcase_add_test (tc, test_visual_cost);
  tcase_add_test (tc, test_skip_cost);
  tcase_add_test (tc, test_concat_and_path_cost);
  tcase_add_test (tc, test_params_validation);
  tcase_add_test (tc, test_discrimination_weights);
  tcase_add_test (tc, test_table_order);
  tcase_add_test (tc, test_empty_table);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (cost_suite)
