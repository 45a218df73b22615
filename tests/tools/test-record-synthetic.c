/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* End-to-end test of th-record-synthetic: two short sentences into a temporary
 * directory, then the files and their frame counts; and the errors it gives. */
#include <glib/gstdio.h>
#include <stdio.h>
#include <json-glib/json-glib.h>
#include <string.h>

#include "th-check.h"
#include "th-timing.h"

/* the tool under test, from the environment (tests/meson.build sets it) */
static const char *
tool_path (void)
{
  const char *tool = g_getenv ("TH_RECORD_SYNTHETIC");
  ck_assert_msg (tool != NULL, "TH_RECORD_SYNTHETIC is not set");
  return tool;
}

static int
run (const char *const *args, char **out, char **err)
{
  g_autoptr (GPtrArray) argv = g_ptr_array_new ();
  g_auto (GStrv) envp = g_get_environ ();
  g_autoptr (GError) error = NULL;
  int status = -1;
  g_ptr_array_add (argv, (gpointer) tool_path ());
  for (guint i = 0; args[i]; i++)
    g_ptr_array_add (argv, (gpointer) args[i]);
  g_ptr_array_add (argv, NULL);
  {
    /* Under ASan: GStreamer keeps a one-time 16 KiB allocation that LSan cannot
     * attribute (GLib has no frame pointers), so the tool's leak check is off;
     * the library code it runs is leak-checked by the lib tests. */
    const char *asan = g_getenv ("ASAN_OPTIONS");
    if (asan) {
      g_autofree char *opts = g_strconcat (asan, ":detect_leaks=0", NULL);
      envp = g_environ_setenv (envp, "ASAN_OPTIONS", opts, TRUE);
    }
  }
  ck_assert_msg (g_spawn_sync (NULL, (char **) argv->pdata, envp, G_SPAWN_DEFAULT, NULL,
                               NULL, out, err, &status, &error),
                 "%s", error ? error->message : "");
  return g_spawn_check_wait_status (status, NULL) ? 0 : 1;
}

/* Frames and samples of a recording, decoded by the tool (so that this test
 * process needs no GStreamer). */
static void
decoded (const char *mkv, guint64 *frames, guint64 *samples)
{
  g_autofree char *out = NULL, *err = NULL;
  const char *args[] = { "--count", mkv, NULL };
  ck_assert_msg (run (args, &out, &err) == 0, "%s", err);
  ck_assert_msg (sscanf (out, "frames %" G_GUINT64_FORMAT " samples %" G_GUINT64_FORMAT,
                         frames, samples) == 2, "%s", out);
}

START_TEST (test_end_to_end)
{
  g_autofree char *dir = g_dir_make_tmp ("th-record-XXXXXX", NULL);
  g_autofree char *out = NULL, *err = NULL, *tsv = NULL;
  const char *args[] = { "--out", dir, "--width", "160", "--height", "120", "--quiet",
                         "--text", "Hello there.", "--text", "A big map.", NULL };

  ck_assert_msg (run (args, &out, &err) == 0, "failed: %s", err);
  ck_assert_ptr_nonnull (strstr (out, "recorded 2 sentences"));
  ck_assert (g_file_get_contents (g_build_filename (dir, "transcripts.tsv", NULL), &tsv, NULL, NULL));
  ck_assert_str_eq (tsv, "s001\tHello there.\ns002\tA big map.\n");
  for (int i = 1; i <= 2; i++) {
    g_autofree char *mkv = g_strdup_printf ("%s/s%03d.mkv", dir, i);
    g_autofree char *grid = g_strdup_printf ("%s/align/s%03d.TextGrid", dir, i);
    g_autofree char *json = g_strdup_printf ("%s/truth/s%03d.json", dir, i);
    g_autoptr (JsonParser) parser = json_parser_new ();
    g_autoptr (GError) error = NULL;
    g_autoptr (ThTiming) timing = th_timing_read_file (grid, "textgrid", &error);
    JsonObject *root;
    gint64 n_frames;

    ck_assert_msg (timing != NULL, "%s", error ? error->message : "");
    ck_assert_msg (json_parser_load_from_file (parser, json, &error), "%s",
                   error ? error->message : "");
    root = json_node_get_object (json_parser_get_root (parser));
    n_frames = json_object_get_int_member (root, "n_frames");
    ck_assert_int_gt (n_frames, 10);
    ck_assert_int_eq (json_array_get_length (json_object_get_array_member (root, "frames")), n_frames);
    ck_assert_int_eq (json_object_get_int_member (root, "n_samples"), n_frames * 882);
    /* the TextGrid spans the whole take */
    ck_assert_int_eq (th_timing_end (timing), th_frame_time (n_frames, 25, 1));
    {
      guint64 frames, samples;
      decoded (mkv, &frames, &samples);
      ck_assert_uint_eq (frames, n_frames);
      ck_assert_uint_eq (samples, n_frames * 882);
    }
    {
      JsonObject *f0 = json_array_get_object_element (json_object_get_array_member (root, "frames"), 0);
      ck_assert_str_eq (json_object_get_string_member (f0, "phoneme"), "SIL");
      ck_assert_int_eq (json_array_get_length (json_object_get_array_member (f0, "mouth_affine")), 6);
      ck_assert_int_eq (json_array_get_length (json_object_get_array_member (f0, "head_pose")), 6);
    }
  }
  {
    g_autofree char *cmd = g_strdup_printf ("rm -rf '%s'", dir);
    ck_assert_int_eq (system (cmd), 0);
  }
}
END_TEST

static void
expect_failure (const char *const *args, const char *message)
{
  g_autofree char *out = NULL, *err = NULL;
  ck_assert_int_ne (run (args, &out, &err), 0);
  ck_assert_msg (strstr (err, message) != NULL, "expected \"%s\" in: %s", message, err);
}

START_TEST (test_bad_arguments)
{
  g_autofree char *dir = g_dir_make_tmp ("th-record-XXXXXX", NULL);
  g_autofree char *file = g_build_filename (dir, "a-file", NULL);
  g_autofree char *below_file = g_build_filename (file, "out", NULL);
  const char *empty[] = { "--out", dir, "--text", "  ", NULL };
  const char *voice[] = { "--out", dir, "--voice", "xx-no-such-voice", "--text", "Hi.", NULL };
  const char *unwritable[] = { "--out", below_file, "--text", "Hi.", NULL };
  const char *no_out[] = { "--text", "Hi.", NULL };
  const char *fps[] = { "--out", dir, "--fps", "0", "--text", "Hi.", NULL };

  ck_assert (g_file_set_contents (file, "", 0, NULL));
  expect_failure (empty, "is empty");
  expect_failure (voice, "no voice \"xx-no-such-voice\"");
  expect_failure (unwritable, "cannot write to the output directory");
  expect_failure (no_out, "--out DIR is required");
  expect_failure (fps, "bad frame rate");
  g_unlink (file);
  g_rmdir (dir);
}
END_TEST

START_TEST (test_coverage)
{
  g_autofree char *out = NULL, *err = NULL;
  const char *args[] = { "--coverage", "--sentences", "0", NULL };
  ck_assert_msg (run (args, &out, &err) == 0, "%s", err);
  ck_assert_msg (strstr (out, "phonemes 41 of 41") != NULL, "%s", out);
}
END_TEST

static Suite *
record_suite (void)
{
  Suite *s = suite_create ("record-synthetic");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 300);
  tcase_add_test (tc, test_end_to_end);
  tcase_add_test (tc, test_bad_arguments);
  tcase_add_test (tc, test_coverage);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (record_suite)
