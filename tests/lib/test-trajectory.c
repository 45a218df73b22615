/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* test-trajectory.c: the visual-parameter predictor and the trajectory term of the
 * target cost (trajectory-guided selection). */
#include <glib/gstdio.h>
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-db.h"
#include "th-search.h"
#include "th-trajectory.h"
#include "th-units-random.h"

/* ---- a known trajectory ----------------------------------------------------- */

/* The truth of the constructed speaker: a per-phoneme level, an onset and an offset
 * effect, and a lowered onset after a bilabial, on two parameters. W points at the
 * frame, W[-2] .. W[2] readable (SIL beyond the sentence). */
static void
truth_at (const guint8 *w, float out[2])
{
  guint8 ph = w[0];
  gboolean onset = w[-1] != ph, offset = w[1] != ph;
  gboolean second = !onset && w[-2] != ph;
  out[0] = 0.05f * (ph % 17) - 0.4f + (onset ? 0.3f : 0.f) + (second ? 0.1f : 0.f)
           - (offset ? 0.25f : 0.f);
  out[1] = 0.1f * th_phoneme_viseme (ph) - 0.7f
           - (onset && th_phoneme_viseme (w[-1]) == TH_VIS_PBM ? 0.5f : 0.f);
}

/* The truth at frame I of TARGETS (N frames; I may lie outside: SIL there). */
static void
truth_window (const guint8 *targets, guint n, gint64 i, float out[2])
{
  guint8 w[5];
  for (int o = -2; o <= 2; o++) {
    gint64 f = i + o;
    w[o + 2] = f >= 0 && f < n ? targets[f] : TH_PH_SIL;
  }
  truth_at (w + 2, out);
}

/* A table of N_SEQ sentences of 75 frames of random speech, and its true
 * parameters (2 per unit), into *PARAMS. */
static ThUnitTable *
constructed_table (guint n_seq, float **params)
{
  const guint len = 75, group = 1;
  ThUnitTable *t = th_unit_table_new (1, &group);
  float zero = 0.f;

  *params = g_new (float, (gsize) n_seq * len * 2);
  for (guint s = 0; s < n_seq; s++) {
    g_autofree guint8 *ph = th_random_targets (len, 100 + s);
    for (guint f = 0; f < len; f++) {
      ck_assert (th_unit_table_add (t, s, f, ph[f], &zero, NULL));
      truth_window (ph, len, f, *params + ((gsize) s * len + f) * 2);
    }
  }
  ck_assert (th_unit_table_finish (t, NULL));
  return t;
}

START_TEST (test_recovers_known_trajectory)
{
  g_autofree float *params = NULL;
  g_autoptr (ThUnitTable) t = constructed_table (200, &params);
  g_autoptr (ThTrajectory) traj = th_trajectory_new (t, 2, params, NULL);
  const guint n = 600;
  g_autofree guint8 *targets = th_random_targets (n, 9999);
  g_autofree float *pred = g_new (float, n * 2);
  double se[2] = { 0 }, var[2] = { 0 }, mean[2] = { 0 };
  g_autofree float *truth = g_new (float, n * 2);

  ck_assert (traj != NULL);
  ck_assert_uint_eq (th_trajectory_n_params (traj), 2);
  th_trajectory_predict (traj, targets, n, pred);
  th_trajectory_denormalize (traj, pred, n);
  for (guint i = 0; i < n; i++) {
    truth_window (targets, n, i, truth + i * 2);
    for (guint k = 0; k < 2; k++)
      mean[k] += truth[i * 2 + k] / n;
  }
  for (guint i = 0; i < n; i++)
    for (guint k = 0; k < 2; k++) {
      double e = pred[i * 2 + k] - truth[i * 2 + k], d = truth[i * 2 + k] - mean[k];
      se[k] += e * e;
      var[k] += d * d;
    }
  for (guint k = 0; k < 2; k++) {
    double rmse = sqrt (se[k] / n), sd = sqrt (var[k] / n);
    /* the shrinkage towards coarser means costs a little on rare contexts */
    ck_assert_msg (rmse < 0.05 * sd, "parameter %u: RMSE %g against a spread of %g", k, rmse, sd);
  }
}
END_TEST

/* Means regress towards the mean: on a noisy speaker the raw prediction spreads less
 * than the parameters; the variance compensation restores the spread. */
START_TEST (test_variance_compensation)
{
  g_autofree float *params = NULL;
  const guint n_seq = 120, len = 75;
  g_autoptr (ThUnitTable) t = constructed_table (n_seq, &params);
  g_autoptr (ThTrajectory) traj = NULL;
  g_autofree float *pred = g_new (float, len * 2);
  GRand *r = g_rand_new_with_seed (3);
  double s2 = 0.0;

  /* noise as large as the signal on parameter 0 */
  for (guint u = 0; u < n_seq * len; u++)
    params[u * 2] += (float) g_rand_double_range (r, -0.4, 0.4);
  g_rand_free (r);
  traj = th_trajectory_new (t, 2, params, NULL);
  ck_assert_float_gt (th_trajectory_variance_gain (traj, 0), 1.2f);
  for (guint s = 0; s < n_seq; s++) {
    guint8 ph[75];
    for (guint f = 0; f < len; f++)
      ph[f] = th_unit_table_unit (t, s * len + f)->phoneme;
    th_trajectory_predict (traj, ph, len, pred);
    for (guint f = 0; f < len; f++)
      s2 += (double) pred[f * 2] * pred[f * 2];
  }
  /* normalised: the units spread 1 */
  ck_assert_double_eq_tol (sqrt (s2 / (n_seq * len)), 1.0, 0.03);
}
END_TEST

START_TEST (test_bad_parameters)
{
  g_autofree float *params = NULL;
  g_autoptr (ThUnitTable) t = constructed_table (2, &params);
  g_autoptr (GError) e = NULL;

  params[7] = NAN;
  ck_assert (th_trajectory_new (t, 2, params, &e) == NULL);
  ck_assert_error_matches (e, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS);
  g_clear_error (&e);
  ck_assert (th_trajectory_new (t, 0, params, &e) == NULL);
  ck_assert_error_matches (e, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS);
  g_clear_error (&e);
  ck_assert (th_trajectory_new (t, TH_TRAJECTORY_MAX_PARAMS + 1, params, &e) == NULL);
  ck_assert_error_matches (e, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS);
}
END_TEST

/* ---- the cost term ---------------------------------------------------------- */

/* Eleven recordings of SIL x3, AA x5, SIL x3 with the same (zero) features: every
 * one is an equally good path by the paper's costs. The first opens its mouth to
 * 0.2 on AA, the others to 1.0: the predictor expects about 0.93. */
static ThUnitTable *
aa_table (void)
{
  const guint group = 1;
  ThUnitTable *t = th_unit_table_new (1, &group);
  g_autofree float *params = g_new (float, 11 * 11);
  g_autoptr (ThTrajectory) traj = NULL;
  float zero = 0.f;

  for (guint s = 0; s < 11; s++)
    for (guint f = 0; f < 11; f++) {
      gboolean aa = f >= 3 && f < 8;
      ck_assert (th_unit_table_add (t, s, f, aa ? TH_PH_AA : TH_PH_SIL, &zero, NULL));
      params[s * 11 + f] = aa ? (s == 0 ? 0.2f : 1.0f) : 0.f;
    }
  ck_assert (th_unit_table_finish (t, NULL));
  traj = th_trajectory_new (t, 1, params, NULL);
  th_unit_table_set_trajectory (t, traj);
  return t;
}

START_TEST (test_term_changes_path)
{
  g_autoptr (ThUnitTable) t = aa_table ();
  const guint8 targets[11] = { 0, 0, 0, TH_PH_AA, TH_PH_AA, TH_PH_AA, TH_PH_AA, TH_PH_AA, 0, 0, 0 };
  const guint ks[2] = { 0, 3 };
  ThCostParams p;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  for (guint c = 0; c < G_N_ELEMENTS (ks); c++) {
    g_autoptr (ThPath) off = NULL;
    g_autoptr (ThPath) on = NULL;
    g_autoptr (ThPath) live = NULL;
    p.wtraj = 0.f;
    off = th_viterbi_search (t, &p, targets, 11, ks[c], NULL);
    /* the tie goes to the first recording, the one with the small opening */
    ck_assert_uint_eq (th_unit_table_unit (t, off->units[5])->sequence, 0);
    p.wtraj = 5.f;
    on = th_viterbi_search (t, &p, targets, 11, ks[c], NULL);
    live = th_search_run (t, &p, targets, 11, ks[c], 20, NULL);
    for (guint i = 3; i < 8; i++) {
      ck_assert_uint_ne (th_unit_table_unit (t, on->units[i])->sequence, 0);
      ck_assert_uint_eq (live->units[i], on->units[i]);
    }
    /* the term is measured and priced: TJ is smaller on the chosen path */
    ck_assert (on->c4 < off->c4);
    ck_assert_double_eq_tol (on->pc, p.wtc * on->c1 + p.wcc * p.wccf * on->c2
                                         + p.wcc * p.wccg * on->c3 + p.wtraj * on->c4, 1e-4);
  }
}
END_TEST

/* A copy of TABLE without its predictor. */
static ThUnitTable *
without_trajectory (const ThUnitTable *table)
{
  guint sizes[TH_MAX_FEATURE_GROUPS];
  ThUnitTable *c;

  for (guint g = 0; g < th_unit_table_n_groups (table); g++)
    sizes[g] = th_unit_table_group_size (table, g);
  c = th_unit_table_new (th_unit_table_n_groups (table), sizes);
  for (guint u = 0; u < th_unit_table_size (table); u++) {
    const ThUnit *unit = th_unit_table_unit (table, u);
    ck_assert (th_unit_table_add (c, unit->sequence, unit->frame, unit->phoneme,
                                  th_unit_table_features (table, u), NULL));
  }
  ck_assert (th_unit_table_finish (c, NULL));
  return c;
}

START_TEST (test_weight_zero_is_the_paper)
{
  g_autoptr (ThUnitTable) with = th_unit_table_new_random (3000, 4);
  g_autoptr (ThUnitTable) plain = without_trajectory (with);
  gboolean some_differ = FALSE;
  ThCostParams p;

  ck_assert (th_unit_table_trajectory (with) != NULL);
  ck_assert (th_unit_table_trajectory (plain) == NULL);
  th_cost_params_init (&p);
  ck_assert_float_eq (p.wtraj, 0.f);
  th_cost_params_resolve (&p, with);
  for (guint32 seed = 1; seed <= 4; seed++) {
    g_autofree guint8 *targets = th_random_targets (150, seed);
    g_autoptr (ThPath) a = th_viterbi_search (with, &p, targets, 150, 40, NULL);
    g_autoptr (ThPath) b = th_viterbi_search (plain, &p, targets, 150, 40, NULL);
    g_autoptr (ThPath) la = th_search_run (with, &p, targets, 150, 40, 6, NULL);
    g_autoptr (ThPath) lb = th_search_run (plain, &p, targets, 150, 40, 6, NULL);
    g_autoptr (ThPath) on = NULL;
    ck_assert_mem_eq (a->units, b->units, 150 * sizeof (guint32));
    ck_assert_mem_eq (la->units, lb->units, 150 * sizeof (guint32));
    ck_assert (a->pc == b->pc && a->c1 == b->c1 && a->c2 == b->c2 && a->c3 == b->c3);
    /* measured all the same where there is a predictor */
    ck_assert (a->c4 > 0 && b->c4 == 0);
    p.wtraj = 10.f;
    on = th_viterbi_search (with, &p, targets, 150, 40, NULL);
    some_differ = some_differ || memcmp (on->units, a->units, 150 * sizeof (guint32)) != 0;
    p.wtraj = 0.f;
  }
  ck_assert_msg (some_differ, "the trajectory term never changed a path");
}
END_TEST

START_TEST (test_incremental_matches_batch)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (3000, 8);
  g_autofree guint8 *targets = th_random_targets (120, 3);
  g_autoptr (ThPath) batch = NULL;
  g_autoptr (ThPath) live = NULL;
  g_autoptr (ThSearch) s = NULL;
  ThCostParams p;

  th_cost_params_init (&p);
  p.wtraj = 8.f;
  th_cost_params_resolve (&p, t);
  batch = th_viterbi_search (t, &p, targets, 120, 50, NULL);
  live = th_search_run (t, &p, targets, 120, 50, 200, NULL);
  ck_assert_mem_eq (batch->units, live->units, 120 * sizeof (guint32));
  ck_assert (batch->pc == live->pc);
  /* the prediction reads 2 frames ahead, more than n = 1 */
  p.n = 1;
  s = th_search_new (t, &p, 50, 5, NULL);
  ck_assert_uint_eq (th_search_latency_frames (s), 5 + TH_TRAJECTORY_REACH);
  th_search_free (g_steal_pointer (&s));
  p.wtraj = 0.f;
  s = th_search_new (t, &p, 50, 5, NULL);
  ck_assert_uint_eq (th_search_latency_frames (s), 5 + 1);
}
END_TEST

START_TEST (test_weight_checked)
{
  g_autoptr (ThUnitTable) with = th_unit_table_new_random (500, 1);
  g_autoptr (ThUnitTable) plain = without_trajectory (with);
  g_autoptr (GError) e = NULL;
  const guint8 targets[4] = { 0, TH_PH_AA, TH_PH_AA, 0 };
  ThCostParams p;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, plain);
  p.wtraj = 1.f;
  ck_assert (th_viterbi_search (plain, &p, targets, 4, 10, &e) == NULL);
  ck_assert_error_matches (e, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS);
  ck_assert (strstr (e->message, "wtraj") != NULL);
  g_clear_error (&e);
  p.wtraj = -1.f;
  ck_assert (th_search_new (with, &p, 10, 4, &e) == NULL);
  ck_assert_error_matches (e, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS);
  g_clear_error (&e);
  p.wtraj = NAN;
  ck_assert (!th_cost_params_validate (&p, with, &e));
}
END_TEST

/* ---- the database ----------------------------------------------------------- */

static char *
fixture (const char *name)
{
  const char *dir = g_getenv ("TH_FIXTURES");
  ck_assert_msg (dir != NULL, "TH_FIXTURES is not set");
  return g_build_filename (dir, "db", name, NULL);
}

static char *
copy_to_temp (const char *path, char **dir)
{
  g_autofree char *bytes = NULL;
  gsize len;
  char *out;
  *dir = g_dir_make_tmp ("test-trajectory-XXXXXX", NULL);
  out = g_build_filename (*dir, "copy.thdb", NULL);
  ck_assert (g_file_get_contents (path, &bytes, &len, NULL));
  ck_assert (g_file_set_contents (out, bytes, len, NULL));
  return out;
}

START_TEST (test_old_files_open)
{
  g_autofree char *plain_path = fixture ("format1.thdb");
  g_autofree char *trained_path = fixture ("format1-weights.thdb");
  g_autoptr (ThDb) plain = th_db_open (plain_path, NULL);
  g_autoptr (ThDb) trained = th_db_open (trained_path, NULL);
  g_autoptr (ThUnitTable) table = NULL;
  ThCostParams p;

  ck_assert (plain != NULL && trained != NULL);
  ck_assert (th_db_verify (plain, NULL) && th_db_verify (trained, NULL));
  ck_assert (!th_db_get_weights (plain, &p));
  ck_assert_float_eq (p.wtraj, 0.f);
  ck_assert (th_db_get_weights (trained, &p));
  ck_assert_float_eq (p.wtc, 12.f);
  ck_assert_float_eq (p.wccg, 2.f);
  ck_assert_float_eq (p.wtraj, 0.f);
  /* the predictor is learned on load: old files get trajectory guidance too */
  table = th_db_unit_table (trained);
  ck_assert (th_unit_table_trajectory (table) != NULL);
  ck_assert_uint_eq (th_trajectory_n_params (th_unit_table_trajectory (table)), 5);
}
END_TEST

START_TEST (test_store_adds_the_section)
{
  g_autofree char *src = fixture ("format1-weights.thdb");
  g_autofree char *dir = NULL;
  g_autofree char *path = copy_to_temp (src, &dir);
  g_autoptr (ThDb) before = th_db_open (path, NULL);
  ThCostParams p, q;
  guint64 size;

  ck_assert (before != NULL);
  th_db_get_weights (before, &p);
  p.wtraj = 3.5f;
  ck_assert (th_db_store_weights (path, &p, NULL));
  {
    g_autoptr (ThDb) after = th_db_open (path, NULL);
    ck_assert (after != NULL);
    ck_assert (th_db_verify (after, NULL));
    ck_assert (th_db_get_weights (after, &q));
    ck_assert_float_eq (q.wtraj, 3.5f);
    ck_assert_float_eq (q.wtc, 12.f);
    ck_assert_uint_eq (th_db_n_units (after), th_db_n_units (before));
    for (guint u = 0; u < th_db_n_units (after); u += 7) {
      guint8 a[8 * 6 * 3], b[8 * 6 * 3];
      ck_assert (th_db_mouth_image (before, u, a, NULL) && th_db_mouth_image (after, u, b, NULL));
      ck_assert_mem_eq (a, b, sizeof a);
    }
    size = th_db_file_size (after);
    ck_assert_uint_gt (size, th_db_file_size (before));
  }
  /* now in place: the same size, the new weight */
  p.wtraj = 0.f;
  ck_assert (th_db_store_weights (path, &p, NULL));
  {
    g_autoptr (ThDb) again = th_db_open (path, NULL);
    ck_assert (again != NULL);
    ck_assert (th_db_get_weights (again, &q));
    ck_assert_float_eq (q.wtraj, 0.f);
    ck_assert_uint_eq (th_db_file_size (again), size);
  }
  /* an invalid weight is refused */
  {
    g_autoptr (GError) e = NULL;
    p.wtraj = -2.f;
    ck_assert (!th_db_store_weights (path, &p, &e));
    ck_assert_error_matches (e, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  }
  g_unlink (path);
  g_rmdir (dir);
}
END_TEST

START_TEST (test_writer_round_trip)
{
  g_autofree char *dir = g_dir_make_tmp ("test-trajectory-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "w.thdb", NULL);
  g_autoptr (ThDbWriter) w = NULL;
  g_autoptr (ThDb) db = NULL;
  ThDbRandomOptions o;
  ThCostParams p, q;

  th_db_random_options_init (&o, 100, 3);
  o.mouth_width = 8;
  o.mouth_height = 6;
  o.n_background = 0;
  w = th_db_writer_new_random (&o);
  th_cost_params_init (&p);
  p.wtraj = 7.25f;
  th_db_writer_set_weights (w, &p);
  ck_assert (th_db_writer_write (w, path, NULL));
  db = th_db_open (path, NULL);
  ck_assert (db != NULL);
  ck_assert (th_db_get_weights (db, &q));
  ck_assert_float_eq (q.wtraj, 7.25f);
  g_unlink (path);
  g_rmdir (dir);
}
END_TEST

static Suite *
trajectory_suite (void)
{
  Suite *s = suite_create ("trajectory");
  TCase *tc = tcase_create ("core");
  tcase_set_timeout (tc, 120);
  tcase_add_test (tc, test_recovers_known_trajectory);
  tcase_add_test (tc, test_variance_compensation);
  tcase_add_test (tc, test_bad_parameters);
  tcase_add_test (tc, test_term_changes_path);
  tcase_add_test (tc, test_weight_zero_is_the_paper);
  tcase_add_test (tc, test_incremental_matches_batch);
  tcase_add_test (tc, test_weight_checked);
  tcase_add_test (tc, test_old_files_open);
  tcase_add_test (tc, test_store_adds_the_section);
  tcase_add_test (tc, test_writer_round_trip);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (trajectory_suite)
