/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-eval on small random databases: the precomputed search is exactly
 * th_viterbi_search, the split, the measures' ranges, and bad input. */
#include <glib/gstdio.h>
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-eval.h"

static char *dir;
static char *db_path;       /* 4000 units: 53 sequences, every 10th held out */
static char *plain_path;    /* no held-out sequences */

static void
setup (void)
{
  ThDbRandomOptions o;
  g_autoptr (ThDbWriter) w = NULL;
  dir = g_dir_make_tmp ("test-eval-XXXXXX", NULL);
  db_path = g_build_filename (dir, "random.thdb", NULL);
  plain_path = g_build_filename (dir, "plain.thdb", NULL);
  ck_assert (th_db_write_random (db_path, 4000, 17, NULL));
  th_db_random_options_init (&o, 600, 18);
  o.held_out_every = 0;
  w = th_db_writer_new_random (&o);
  ck_assert (th_db_writer_write (w, plain_path, NULL));
}

static void
teardown (void)
{
  g_unlink (db_path);
  g_unlink (plain_path);
  g_rmdir (dir);
  g_clear_pointer (&db_path, g_free);
  g_clear_pointer (&plain_path, g_free);
  g_clear_pointer (&dir, g_free);
}

static ThEvaluator *
open_eval (ThEvalSet set, guint k)
{
  g_autoptr (ThDb) db = th_db_open (db_path, NULL);
  g_autoptr (GError) e = NULL;
  ThEvalOptions o;
  ThEvaluator *ev;
  ck_assert (db != NULL);
  th_eval_options_init (&o);
  o.set = set;
  o.k = k;
  ev = th_evaluator_new (db, &o, &e);
  ck_assert_msg (ev != NULL, "%s", e ? e->message : "");
  return ev;
}

START_TEST (test_split)
{
  g_autoptr (ThEvaluator) all = open_eval (TH_EVAL_SET_HELD_OUT, 50);
  g_autoptr (ThEvaluator) train = open_eval (TH_EVAL_SET_TRAINING, 50);
  g_autoptr (ThEvaluator) val = open_eval (TH_EVAL_SET_VALIDATION, 50);
  guint n = th_evaluator_n_sentences (all);

  ck_assert_uint_ge (n, 4);
  ck_assert_uint_eq (th_evaluator_n_sentences (train) + th_evaluator_n_sentences (val), n);
  /* every 4th held-out sentence (3, 7, ...) is for validation */
  ck_assert_uint_eq (th_evaluator_n_sentences (val), n / 4);
  ck_assert_str_eq (th_evaluator_sentence_name (val, 0), th_evaluator_sentence_name (all, 3));
  ck_assert_str_eq (th_evaluator_sentence_name (train, 3), th_evaluator_sentence_name (all, 4));
  for (guint i = 0; i < n; i++)
    ck_assert (th_db_sequence_held_out (th_evaluator_db (all), th_evaluator_sentence_sequence (all, i)));
  ck_assert_int_eq (th_eval_set_from_name ("validation"), TH_EVAL_SET_VALIDATION);
  ck_assert_int_eq (th_eval_set_from_name ("nope"), -1);
}
END_TEST

/* The evaluator's search over precomputed candidates picks th_viterbi_search's path. */
START_TEST (test_same_as_viterbi)
{
  static const double weights[][4] = {
    { 10, 1, 1, 1 }, { 10, 1, 0.05, 2 }, { 10, 1, 20, 0.1 }, { 1, 3, 1, 0.2 }, { 10, 1, 0, 1 },
  };
  static const guint ks[] = { 20, 0 };
  for (guint kk = 0; kk < G_N_ELEMENTS (ks); kk++) {
    g_autoptr (ThEvaluator) ev = open_eval (TH_EVAL_SET_HELD_OUT, ks[kk] ? ks[kk] : 100000);
    g_autoptr (ThUnitTable) table = th_db_unit_table (th_evaluator_db (ev));
    for (guint c = 0; c < G_N_ELEMENTS (weights); c++) {
      ThCostParams p;
      th_evaluator_params_with_weights (ev, weights[c][0], weights[c][1], weights[c][2],
                                        weights[c][3], &p);
      th_cost_params_resolve (&p, table);
      for (guint i = 0; i < th_evaluator_n_sentences (ev); i++) {
        g_autoptr (ThPath) want = th_viterbi_search (table, &p, th_evaluator_sentence_targets (ev, i),
                                                     th_evaluator_sentence_frames (ev, i),
                                                     th_evaluator_k (ev), NULL);
        g_autoptr (ThPath) got = NULL;
        ThEvalResult r;
        ck_assert (th_evaluator_run_sentence (ev, i, &p, &r, &got, NULL, NULL));
        ck_assert_uint_eq (got->n_frames, want->n_frames);
        ck_assert_mem_eq (got->units, want->units, want->n_frames * sizeof (guint32));
        ck_assert_double_eq_tol (r.tc_avg, want->c1 / want->n_frames, 1e-9);
        ck_assert_double_eq_tol (r.vc_avg, want->c2 / want->n_frames, 1e-9);
      }
    }
  }
}
END_TEST

START_TEST (test_measures)
{
  g_autoptr (ThEvaluator) ev = open_eval (TH_EVAL_SET_HELD_OUT, 50);
  guint n = th_evaluator_n_sentences (ev);
  g_autofree ThEvalResult *rs = g_new (ThEvalResult, n);
  ThEvalResult mean, r2;
  ThCostParams p;
  double lo, hi, thr;
  double sim = 0;

  th_evaluator_base_params (ev, &p);
  ck_assert (th_evaluator_run (ev, &p, rs, &mean, NULL));
  for (guint i = 0; i < n; i++) {
    g_autofree float *anim = g_new (float, rs[i].n_frames);
    ck_assert_uint_eq (rs[i].n_frames, th_evaluator_sentence_frames (ev, i));
    ck_assert (rs[i].similarity >= -1 && rs[i].similarity <= 1);
    ck_assert (rs[i].sl_avg >= 1 && rs[i].sl_avg <= rs[i].n_frames);
    ck_assert (rs[i].tc_avg >= 0 && rs[i].vc_avg >= 0 && rs[i].opening_rmse >= 0);
    ck_assert_int_le (ABS (rs[i].lag), TH_EVAL_MAX_LAG);
    if (rs[i].n_closure_frames)
      ck_assert (rs[i].closed_share >= 0 && rs[i].closed_share <= 1);
    else
      ck_assert (isnan (rs[i].closed_share));
    sim += rs[i].similarity;
    /* the same again, with the animated opening */
    ck_assert (th_evaluator_run_sentence (ev, i, &p, &r2, NULL, anim, NULL));
    ck_assert_double_eq (r2.similarity, rs[i].similarity);
    for (guint f = 0; f < r2.n_frames; f++)
      ck_assert (isfinite (anim[f]) && anim[f] >= 0);
  }
  ck_assert_double_eq_tol (mean.similarity, sim / n, 1e-12);
  /* random units follow their phonemes: the animation correlates with the recording */
  ck_assert_msg (mean.similarity > 0.2, "similarity %g", mean.similarity);
  thr = th_evaluator_closed_threshold (ev, &lo, &hi);
  ck_assert (lo <= thr && thr <= hi);

  /* another n takes the plain search: still valid results */
  p.n = 1;
  ck_assert (th_evaluator_run_sentence (ev, 0, &p, &r2, NULL, NULL, NULL));
  ck_assert (r2.similarity >= -1 && r2.similarity <= 1);
}
END_TEST

START_TEST (test_no_held_out)
{
  g_autoptr (ThDb) db = th_db_open (plain_path, NULL);
  g_autoptr (GError) e = NULL;
  ck_assert (db != NULL);
  ck_assert (th_evaluator_new (db, NULL, &e) == NULL);
  ck_assert_error_matches (e, TH_EVAL_ERROR, TH_EVAL_ERROR_NO_SENTENCES);
  ck_assert (strstr (e->message, "no held-out sentences") != NULL);
}
END_TEST

START_TEST (test_empty_set)
{
  g_autoptr (ThDb) db = th_db_open (db_path, NULL);
  g_autoptr (GError) e = NULL;
  ThEvalOptions o;
  th_eval_options_init (&o);
  o.set = TH_EVAL_SET_VALIDATION;
  o.validation_every = 100; /* more than there are held-out sentences */
  ck_assert (th_evaluator_new (db, &o, &e) == NULL);
  ck_assert_error_matches (e, TH_EVAL_ERROR, TH_EVAL_ERROR_NO_SENTENCES);
  g_clear_error (&e);
  o.validation_every = 1;
  ck_assert (th_evaluator_new (db, &o, &e) == NULL);
  ck_assert_error_matches (e, TH_EVAL_ERROR, TH_EVAL_ERROR_INVALID);
}
END_TEST

START_TEST (test_fps_mismatch)
{
  g_autoptr (ThDb) db = th_db_open (db_path, NULL);
  g_autoptr (GError) e = NULL;
  g_autoptr (ThEvaluator) ok = NULL;
  ThEvalOptions o;
  th_eval_options_init (&o);
  o.fps_n = 30;
  o.fps_d = 1;
  ck_assert (th_evaluator_new (db, &o, &e) == NULL);
  ck_assert_error_matches (e, TH_EVAL_ERROR, TH_EVAL_ERROR_FPS);
  ck_assert (strstr (e->message, "25/1") != NULL);
  g_clear_error (&e);
  /* 50/2 is the same rate */
  o.fps_n = 50;
  o.fps_d = 2;
  ok = th_evaluator_new (db, &o, &e);
  ck_assert_msg (ok != NULL, "%s", e ? e->message : "");
}
END_TEST

START_TEST (test_bad_weights)
{
  g_autoptr (ThEvaluator) ev = open_eval (TH_EVAL_SET_HELD_OUT, 50);
  static const double bad[][4] = {
    { -1, 1, 1, 1 }, { 10, 1, NAN, 1 }, { 10, INFINITY, 1, 1 }, { 0, 1, 1, 1 },
    { 10, 0, 1, 1 }, { 10, 1, 0, 0 }, { 10, 1, 1, 1e9 },
  };
  for (guint c = 0; c < G_N_ELEMENTS (bad); c++) {
    g_autoptr (GError) e = NULL;
    ThCostParams p;
    ThEvalResult r;
    th_evaluator_params_with_weights (ev, bad[c][0], bad[c][1], bad[c][2], bad[c][3], &p);
    ck_assert (!th_evaluator_run_sentence (ev, 0, &p, &r, NULL, NULL, &e));
    ck_assert_error_matches (e, TH_EVAL_ERROR, TH_EVAL_ERROR_PARAMS);
    ck_assert (!th_evaluator_run (ev, &p, NULL, &r, NULL));
  }
}
END_TEST

static Suite *
eval_suite (void)
{
  Suite *s = suite_create ("eval");
  TCase *tc = tcase_create ("core");
  /* once for the whole case: writing the random databases takes a while */
  tcase_add_unchecked_fixture (tc, setup, teardown);
  tcase_set_timeout (tc, 120);
  tcase_add_test (tc, test_split);
  tcase_add_test (tc, test_same_as_viterbi);
  tcase_add_test (tc, test_measures);
  tcase_add_test (tc, test_no_held_out);
  tcase_add_test (tc, test_empty_set);
  tcase_add_test (tc, test_fps_mismatch);
  tcase_add_test (tc, test_bad_weights);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (eval_suite)
