/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-atomic-file: complete or absent, stale temporaries removed (and live
 * ones kept), signals leave no temporary, folders and devices handled. */
#include <errno.h>
#include <fcntl.h>
#include <glib/gstdio.h>
#include <signal.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "th-atomic-file.h"
#include "th-check.h"

/* The number of NAME.tmp-* entries in DIR. */
static guint
count_tmp (const char *dir_name, const char *name)
{
  g_autofree char *prefix = g_strconcat (name, ".tmp-", NULL);
  GDir *dir = g_dir_open (dir_name, 0, NULL);
  const char *entry;
  guint n = 0;
  ck_assert_ptr_nonnull (dir);
  while ((entry = g_dir_read_name (dir)) != NULL)
    n += g_str_has_prefix (entry, prefix);
  g_dir_close (dir);
  return n;
}

static char *
read_text (const char *path)
{
  char *text = NULL;
  if (!g_file_get_contents (path, &text, NULL, NULL))
    return NULL;
  return text;
}

static void
remove_dir (char *dir)
{
  GDir *d = g_dir_open (dir, 0, NULL);
  const char *entry;
  while (d != NULL && (entry = g_dir_read_name (d)) != NULL) {
    g_autofree char *p = g_build_filename (dir, entry, NULL);
    g_unlink (p);
  }
  if (d != NULL)
    g_dir_close (d);
  g_rmdir (dir);
  g_free (dir);
}

START_TEST (test_set_contents_replaces)
{
  char *dir = g_dir_make_tmp ("th-atomic-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "out.txt", NULL);
  g_autofree char *text = NULL;
  GError *error = NULL;

  ck_assert (th_atomic_file_set_contents (path, "first", -1, &error));
  ck_assert (th_atomic_file_set_contents (path, "second", -1, &error));
  text = read_text (path);
  ck_assert_str_eq (text, "second");
  ck_assert_uint_eq (count_tmp (dir, "out.txt"), 0);
  remove_dir (dir);
}
END_TEST

START_TEST (test_abort_keeps_old)
{
  char *dir = g_dir_make_tmp ("th-atomic-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "out.txt", NULL);
  g_autofree char *text = NULL;
  ThAtomicFile *file;
  GError *error = NULL;

  ck_assert (th_atomic_file_set_contents (path, "old", -1, &error));
  file = th_atomic_file_new (path, &error);
  ck_assert_ptr_nonnull (file);
  ck_assert_str_eq (th_atomic_file_get_path (file), path);
  ck_assert (g_str_has_prefix (th_atomic_file_get_tmp_path (file), path));
  ck_assert (th_atomic_file_write (file, "half a new fi", 13, &error));
  /* while the write is under way the target is the old file, whole */
  text = read_text (path);
  ck_assert_str_eq (text, "old");
  ck_assert_uint_eq (count_tmp (dir, "out.txt"), 1);
  th_atomic_file_abort (file);
  g_free (text);
  text = read_text (path);
  ck_assert_str_eq (text, "old");
  ck_assert_uint_eq (count_tmp (dir, "out.txt"), 0);
  remove_dir (dir);
}
END_TEST

START_TEST (test_keeps_permissions)
{
  char *dir = g_dir_make_tmp ("th-atomic-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "db.thdb", NULL);
  GStatBuf st;

  ck_assert (th_atomic_file_set_contents (path, "1", -1, NULL));
  ck_assert_int_eq (g_chmod (path, 0640), 0);
  ck_assert (th_atomic_file_set_contents (path, "2", -1, NULL));
  ck_assert_int_eq (g_stat (path, &st), 0);
  ck_assert_int_eq (st.st_mode & 07777, 0640);
  remove_dir (dir);
}
END_TEST

/* A temporary nobody holds is stale; one a live writer holds is not. */
START_TEST (test_stale_removed_live_kept)
{
  char *dir = g_dir_make_tmp ("th-atomic-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "out.mp4", NULL);
  g_autofree char *stale = g_strconcat (path, ".tmp-Ab3dEf", NULL);
  g_autofree char *other = g_build_filename (dir, "out.mp4.tmp-toolongname", NULL);
  g_autofree char *text = NULL;
  ThAtomicFile *live;

  ck_assert (g_file_set_contents (stale, "killed mid-write", -1, NULL));
  ck_assert (g_file_set_contents (other, "not ours", -1, NULL));
  live = th_atomic_file_new (path, NULL); /* removes the stale one */
  ck_assert_ptr_nonnull (live);
  ck_assert (!g_file_test (stale, G_FILE_TEST_EXISTS));
  ck_assert (g_file_test (other, G_FILE_TEST_EXISTS));
  /* a second writer of the same target leaves the first one's temporary alone */
  ck_assert_uint_eq (th_atomic_file_clean_stale (path), 0);
  ck_assert (g_file_test (th_atomic_file_get_tmp_path (live), G_FILE_TEST_EXISTS));
  ck_assert (th_atomic_file_write (live, "done", 4, NULL));
  ck_assert (th_atomic_file_commit (live, NULL));
  text = read_text (path);
  ck_assert_str_eq (text, "done");
  ck_assert (g_file_set_contents (stale, "again", -1, NULL));
  ck_assert_uint_eq (th_atomic_file_clean_stale (path), 1);
  remove_dir (dir);
}
END_TEST

/* A writer killed by SIGTERM or SIGINT leaves neither a temporary nor a target. */
static void
check_signal (int sig)
{
  char *dir = g_dir_make_tmp ("th-atomic-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "out.bin", NULL);
  int status;
  pid_t pid = fork ();

  ck_assert_int_ge (pid, 0);
  if (pid == 0) {
    ThAtomicFile *file;
    /* as in a fresh process (Check's runner handles these signals in its forks) */
    signal (SIGINT, SIG_DFL);
    signal (SIGTERM, SIG_DFL);
    th_atomic_file_cleanup_on_signals ();
    file = th_atomic_file_new (path, NULL);
    if (file == NULL || !th_atomic_file_write (file, "partial", 7, NULL))
      _exit (3);
    raise (sig);
    _exit (4); /* not reached */
  }
  ck_assert_int_eq (waitpid (pid, &status, 0), pid);
  ck_assert_msg (WIFSIGNALED (status) && WTERMSIG (status) == sig, "status 0x%x", status);
  ck_assert_uint_eq (count_tmp (dir, "out.bin"), 0);
  ck_assert (!g_file_test (path, G_FILE_TEST_EXISTS));
  remove_dir (dir);
}

START_TEST (test_signal_removes_tmp)
{
  check_signal (SIGTERM);
  check_signal (SIGINT);
}
END_TEST

START_TEST (test_bad_targets)
{
  char *dir = g_dir_make_tmp ("th-atomic-XXXXXX", NULL);
  g_autofree char *missing = g_build_filename (dir, "no-such-folder", "out.txt", NULL);
  GError *error = NULL;

  ck_assert (!th_atomic_file_set_contents (dir, "x", -1, &error));
  ck_assert_error_matches (error, G_FILE_ERROR, G_FILE_ERROR_ISDIR);
  ck_assert_ptr_nonnull (strstr (error->message, "folder"));
  g_clear_error (&error);
  ck_assert (!th_atomic_file_set_contents (missing, "x", -1, &error));
  ck_assert_error_matches (error, G_FILE_ERROR, G_FILE_ERROR_NOENT);
  ck_assert_ptr_nonnull (strstr (error->message, "no-such-folder"));
  g_clear_error (&error);
  /* a device is written in place, never renamed over */
  ck_assert (th_atomic_file_set_contents ("/dev/null", "x", -1, &error));
  ck_assert (g_file_test ("/dev/null", G_FILE_TEST_EXISTS) &&
             !g_file_test ("/dev/null", G_FILE_TEST_IS_REGULAR));
  remove_dir (dir);
}
END_TEST

static Suite *
atomic_file_suite (void)
{
  Suite *s = suite_create ("atomic-file");
  TCase *tc = tcase_create ("core");
  tcase_add_test (tc, test_set_contents_replaces);
  tcase_add_test (tc, test_abort_keeps_old);
  tcase_add_test (tc, test_keeps_permissions);
  tcase_add_test (tc, test_stale_removed_live_kept);
  tcase_add_test (tc, test_signal_removes_tmp);
  tcase_add_test (tc, test_bad_targets);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (atomic_file_suite)
