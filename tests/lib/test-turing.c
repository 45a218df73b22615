/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of the web Turing test's answer store (SQLite, WAL, committed answers survive a
 * kill -9) and of its table (counts, CIR with its Wilson interval, per viewer). */
#include <glib/gstdio.h>
#include <math.h>
#include <signal.h>
#include <sqlite3.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "th-check.h"
#include "th-turing-stats.h"
#include "th-turing-store.h"

static char *
temp_db (void)
{
  g_autofree char *dir = g_dir_make_tmp ("th-turing-XXXXXX", NULL);
  ck_assert_ptr_nonnull (dir);
  return g_build_filename (dir, "answers.sqlite", NULL);
}

static void
remove_db (const char *path)
{
  g_autofree char *dir = g_path_get_dirname (path);
  const char *suffix[] = { "", "-wal", "-shm" };
  for (guint i = 0; i < G_N_ELEMENTS (suffix); i++) {
    g_autofree char *p = g_strconcat (path, suffix[i], NULL);
    g_unlink (p);
  }
  g_rmdir (dir);
}

static gboolean
add (ThTuringStore *store, const char *session, const char *clip, ThTuringClass truth,
     ThTuringClass answer, gint64 t, gboolean *was_new, ThTuringClass *stored, GError **error)
{
  ThTuringAnswer a = { (char *) session, (char *) clip, truth, answer, t };
  return th_turing_store_add (store, &a, was_new, stored, error);
}

START_TEST (test_round_trip)
{
  g_autofree char *path = temp_db ();
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTuringStore) store = th_turing_store_open (path, &error);
  g_autoptr (GPtrArray) all = NULL, one = NULL;
  gboolean was_new = FALSE;
  ThTuringClass stored = TH_TURING_REAL;
  const ThTuringAnswer *a;
  ck_assert_msg (store != NULL, "%s", error ? error->message : "");
  ck_assert (add (store, "viewer-1", "c01", TH_TURING_SYNTHETIC, TH_TURING_REAL, 1000, &was_new,
                  &stored, &error));
  ck_assert (was_new);
  ck_assert_int_eq (stored, TH_TURING_REAL);
  ck_assert (add (store, "viewer-2", "c01", TH_TURING_SYNTHETIC, TH_TURING_SYNTHETIC, 2000,
                  NULL, NULL, &error));
  ck_assert (add (store, "viewer-1", "c02", TH_TURING_REAL, TH_TURING_REAL, 3000, NULL, NULL,
                  &error));
  all = th_turing_store_list (store, NULL, &error);
  ck_assert_ptr_nonnull (all);
  ck_assert_uint_eq (all->len, 3);
  a = g_ptr_array_index (all, 1);
  ck_assert_str_eq (a->session, "viewer-2");
  ck_assert_str_eq (a->clip, "c01");
  ck_assert_int_eq (a->truth, TH_TURING_SYNTHETIC);
  ck_assert_int_eq (a->answer, TH_TURING_SYNTHETIC);
  ck_assert_int_eq (a->time_us, 2000);
  one = th_turing_store_list (store, "viewer-1", &error);
  ck_assert_uint_eq (one->len, 2);
  ck_assert_str_eq (((ThTuringAnswer *) g_ptr_array_index (one, 1))->clip, "c02");
  g_clear_pointer (&store, th_turing_store_free);
  remove_db (path);
}
END_TEST

/* A viewer answers a clip once: a second answer (a retry, or a changed mind) leaves the
 * first, and the caller learns which one stands. */
START_TEST (test_repeat_keeps_first)
{
  g_autofree char *path = temp_db ();
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTuringStore) store = th_turing_store_open (path, &error);
  g_autoptr (GPtrArray) all = NULL;
  gboolean was_new = TRUE;
  ThTuringClass stored = TH_TURING_SYNTHETIC;
  ck_assert (add (store, "v", "c01", TH_TURING_REAL, TH_TURING_REAL, 1, NULL, NULL, &error));
  ck_assert (add (store, "v", "c01", TH_TURING_REAL, TH_TURING_SYNTHETIC, 2, &was_new, &stored,
                  &error));
  ck_assert (!was_new);
  ck_assert_int_eq (stored, TH_TURING_REAL);
  all = th_turing_store_list (store, NULL, &error);
  ck_assert_uint_eq (all->len, 1);
  ck_assert_int_eq (((ThTuringAnswer *) g_ptr_array_index (all, 0))->answer, TH_TURING_REAL);
  g_clear_pointer (&store, th_turing_store_free);
  remove_db (path);
}
END_TEST

START_TEST (test_bad_ids)
{
  g_autofree char *path = temp_db ();
  g_autoptr (ThTuringStore) store = th_turing_store_open (path, NULL);
  g_autofree char *long_id = g_strnfill (65, 'a');
  const char *bad[] = { "", "../c01", "a/b", ".hidden", "a b", "é", long_id };
  g_autoptr (GPtrArray) all = NULL;
  for (guint i = 0; i < G_N_ELEMENTS (bad); i++) {
    g_autoptr (GError) error = NULL;
    ck_assert (!add (store, bad[i], "c01", TH_TURING_REAL, TH_TURING_REAL, 1, NULL, NULL, &error));
    ck_assert_error_matches (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_INVALID);
    g_clear_error (&error);
    ck_assert (!add (store, "v", bad[i], TH_TURING_REAL, TH_TURING_REAL, 1, NULL, NULL, &error));
    ck_assert_error_matches (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_INVALID);
  }
  ck_assert (th_turing_id_valid ("0123456789abcdef0123456789abcdef"));
  all = th_turing_store_list (store, NULL, NULL);
  ck_assert_uint_eq (all->len, 0);
  g_clear_pointer (&store, th_turing_store_free);
  remove_db (path);
}
END_TEST

/* A child stores answers and reports each one after th_turing_store_add returned (as the
 * server acknowledges it), then dies by SIGKILL without closing: every reported answer is
 * in the file when it is opened again, and the file is in WAL mode. */
START_TEST (test_survives_kill)
{
  g_autofree char *path = temp_db ();
  int fds[2];
  pid_t pid;
  guint acked = 0;
  char c;
  int status;
  ck_assert_int_eq (pipe (fds), 0);
  pid = fork ();
  ck_assert_int_ge (pid, 0);
  if (pid == 0) {
    ThTuringStore *store = th_turing_store_open (path, NULL);
    close (fds[0]);
    for (guint i = 0; store && i < 25; i++) {
      g_autofree char *clip = g_strdup_printf ("c%02u", i);
      if (!add (store, "killed", clip, i % 2, (i / 2) % 2, i, NULL, NULL, NULL))
        break;
      if (write (fds[1], "a", 1) != 1)
        break;
    }
    kill (getpid (), SIGKILL);
    _exit (3);
  }
  close (fds[1]);
  while (read (fds[0], &c, 1) == 1)
    acked++;
  close (fds[0]);
  ck_assert_int_eq (waitpid (pid, &status, 0), pid);
  ck_assert (WIFSIGNALED (status) && WTERMSIG (status) == SIGKILL);
  ck_assert_uint_eq (acked, 25);
  {
    g_autoptr (GError) error = NULL;
    g_autoptr (ThTuringStore) store = th_turing_store_open (path, &error);
    g_autoptr (GPtrArray) all = NULL;
    sqlite3 *db = NULL;
    sqlite3_stmt *st = NULL;
    ck_assert_msg (store != NULL, "%s", error ? error->message : "");
    all = th_turing_store_list (store, "killed", &error);
    ck_assert_uint_eq (all->len, acked);
    for (guint i = 0; i < all->len; i++) {
      const ThTuringAnswer *a = g_ptr_array_index (all, i);
      g_autofree char *clip = g_strdup_printf ("c%02u", i);
      ck_assert_str_eq (a->clip, clip);
      ck_assert_int_eq (a->truth, (ThTuringClass) (i % 2));
      ck_assert_int_eq (a->answer, (ThTuringClass) ((i / 2) % 2));
    }
    ck_assert_int_eq (sqlite3_open_v2 (path, &db, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
    ck_assert_int_eq (sqlite3_prepare_v2 (db, "PRAGMA journal_mode", -1, &st, NULL), SQLITE_OK);
    ck_assert_int_eq (sqlite3_step (st), SQLITE_ROW);
    ck_assert_str_eq ((const char *) sqlite3_column_text (st, 0), "wal");
    sqlite3_finalize (st);
    sqlite3_close (db);
    g_clear_pointer (&store, th_turing_store_free);
  }
  remove_db (path);
}
END_TEST

/* Not our file: a clear error, and the file is left as it was. */
START_TEST (test_foreign_files)
{
  g_autofree char *path = temp_db ();
  g_autoptr (GError) error = NULL;
  g_autofree char *text = NULL, *dir = g_path_get_dirname (path);
  ThTuringStore *store;
  sqlite3 *db = NULL;
  ck_assert (g_file_set_contents (path, "a text file, not SQLite, long enough for a header "
                                  "of one hundred bytes .........................", -1, NULL));
  store = th_turing_store_open (path, &error);
  ck_assert_ptr_null (store);
  ck_assert_error_matches (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN);
  ck_assert (strstr (error->message, path) != NULL);
  ck_assert (g_file_get_contents (path, &text, NULL, NULL));
  ck_assert (g_str_has_prefix (text, "a text file"));
  g_clear_error (&error);
  g_unlink (path);

  /* somebody else's SQLite database */
  ck_assert_int_eq (sqlite3_open (path, &db), SQLITE_OK);
  ck_assert_int_eq (sqlite3_exec (db, "CREATE TABLE orders (id INTEGER)", NULL, NULL, NULL),
                    SQLITE_OK);
  sqlite3_close (db);
  store = th_turing_store_open (path, &error);
  ck_assert_ptr_null (store);
  ck_assert_error_matches (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN);
  g_clear_error (&error);

  /* a folder */
  store = th_turing_store_open (dir, &error);
  ck_assert_ptr_null (store);
  ck_assert_error_matches (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN);
  remove_db (path);
}
END_TEST

/* Two viewers, 4 synthetic and 2 real clips each, answers chosen so that every figure
 * is known by hand. */
START_TEST (test_stats)
{
  static const struct {
    const char *session, *clip;
    ThTuringClass truth, answer;
  } rows[] = {
    { "a", "s1", TH_TURING_SYNTHETIC, TH_TURING_SYNTHETIC },
    { "a", "s2", TH_TURING_SYNTHETIC, TH_TURING_SYNTHETIC },
    { "a", "s3", TH_TURING_SYNTHETIC, TH_TURING_SYNTHETIC },
    { "a", "s4", TH_TURING_SYNTHETIC, TH_TURING_REAL },
    { "a", "r1", TH_TURING_REAL, TH_TURING_REAL },
    { "a", "r2", TH_TURING_REAL, TH_TURING_REAL },
    { "b", "s1", TH_TURING_SYNTHETIC, TH_TURING_REAL },
    { "b", "s2", TH_TURING_SYNTHETIC, TH_TURING_REAL },
    { "b", "s3", TH_TURING_SYNTHETIC, TH_TURING_REAL },
    { "b", "s4", TH_TURING_SYNTHETIC, TH_TURING_SYNTHETIC },
    { "b", "r1", TH_TURING_REAL, TH_TURING_SYNTHETIC },
    { "b", "r2", TH_TURING_REAL, TH_TURING_REAL },
  };
  ThTuringAnswer answers[G_N_ELEMENTS (rows)];
  ThTuringAnswer *ptrs[G_N_ELEMENTS (rows)];
  g_autoptr (ThTuringStats) s = NULL;
  const ThTuringClassStats *syn, *real;
  const ThTuringViewer *b;
  for (guint i = 0; i < G_N_ELEMENTS (rows); i++) {
    answers[i] = (ThTuringAnswer) { (char *) rows[i].session, (char *) rows[i].clip,
                                    rows[i].truth, rows[i].answer, 100 + i };
    ptrs[i] = &answers[i];
  }
  s = th_turing_stats_compute (ptrs, G_N_ELEMENTS (rows));
  syn = &s->cls[TH_TURING_SYNTHETIC];
  real = &s->cls[TH_TURING_REAL];
  ck_assert_uint_eq (s->n_answers, 12);
  ck_assert_uint_eq (syn->shown, 8);
  ck_assert_uint_eq (syn->judged_real, 4);
  ck_assert_uint_eq (syn->correct, 4);
  ck_assert_double_eq_tol (syn->cir, 0.5, 1e-12);
  ck_assert_uint_eq (real->shown, 4);
  ck_assert_uint_eq (real->judged_real, 3);
  ck_assert_uint_eq (real->correct, 3);
  ck_assert_double_eq_tol (real->cir, 0.75, 1e-12);
  /* Wilson 95% of 3/4: 0.3006..0.9544; of 4/8: 0.2152..0.7848 */
  ck_assert_double_eq_tol (real->cir_lo, 0.3006, 1e-4);
  ck_assert_double_eq_tol (real->cir_hi, 0.9544, 1e-4);
  ck_assert_double_eq_tol (syn->cir_lo, 0.2152, 1e-4);
  ck_assert_double_eq_tol (syn->cir_hi, 0.7848, 1e-4);
  /* per viewer correct on synthetic: a 3, b 1: mean 2, sd sqrt(2); on real: 2 and 1 */
  ck_assert_uint_eq (syn->viewers, 2);
  ck_assert_double_eq_tol (syn->mean_correct, 2.0, 1e-12);
  ck_assert_double_eq_tol (syn->sd_correct, sqrt (2.0), 1e-12);
  ck_assert_double_eq_tol (real->mean_correct, 1.5, 1e-12);
  ck_assert_double_eq_tol (real->sd_correct, sqrt (0.5), 1e-12);
  ck_assert_uint_eq (s->viewers->len, 2);
  b = g_ptr_array_index (s->viewers, 1);
  ck_assert_str_eq (b->session, "b");
  ck_assert_uint_eq (b->shown[TH_TURING_SYNTHETIC], 4);
  ck_assert_uint_eq (b->judged_real[TH_TURING_SYNTHETIC], 3);
  ck_assert_uint_eq (b->correct[TH_TURING_SYNTHETIC], 1);
  ck_assert_uint_eq (b->correct[TH_TURING_REAL], 1);
  ck_assert_int_eq (b->first_us, 106);
  ck_assert_int_eq (b->last_us, 111);
}
END_TEST

START_TEST (test_stats_empty)
{
  g_autoptr (ThTuringStats) s = th_turing_stats_compute (NULL, 0);
  ck_assert_uint_eq (s->cls[0].shown, 0);
  ck_assert (isnan (s->cls[0].cir));
  ck_assert (isnan (s->cls[1].mean_correct));
  ck_assert_double_eq (s->cls[1].cir_lo, 0);
  ck_assert_double_eq (s->cls[1].cir_hi, 1);
  ck_assert_uint_eq (s->viewers->len, 0);
}
END_TEST

static Suite *
turing_suite (void)
{
  Suite *s = suite_create ("turing");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_round_trip);
  tcase_add_test (tc, test_repeat_keeps_first);
  tcase_add_test (tc, test_bad_ids);
  tcase_add_test (tc, test_survives_kill);
  tcase_add_test (tc, test_foreign_files);
  tcase_add_test (tc, test_stats);
  tcase_add_test (tc, test_stats_empty);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (turing_suite)
