/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-build-db end to end on three GRID clips (TH_GRID_DIR, default
 * $TH_SOURCE_DIR/../shared/grid-s1; skipped with a message where absent), plus a
 * clip with a corrupt video and one without a transcript, which must be reported
 * while the others go on.
 *
 * GRID corpus: M. Cooke, J. Barker, S. Cunningham, X. Shao, "An audio-visual
 * corpus for speech perception and automatic speech recognition", J. Acoust. Soc.
 * Am. 120(5), 2006, pp. 2421-2424, CC BY 4.0.
 */
#include <glib/gstdio.h>
#include <sys/wait.h>
#include <unistd.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "th-analysis.h"
#include "th-check.h"
#include "th-db.h"
#include "th-timing.h"

static const char *const clips[] = { "bbaf2n", "bbal6n", "bbas1s" };
#define N_CLIPS G_N_ELEMENTS (clips)

static char *grid_dir;
static char *work;       /* the recordings directory the test builds */
static char *db_path;
static char *run_out;    /* stdout + stderr of th-build-db */
static int run_status;

static char *
grid_path (const char *rel)
{
  return g_build_filename (grid_dir, rel, NULL);
}

static void
link_into (const char *from, const char *to)
{
  ck_assert_msg (symlink (from, to) == 0, "symlink %s", to);
}

/* Builds the recordings directory and runs th-build-db once for all tests. */
static void
setup_once (void)
{
  g_autofree char *tsv_path = NULL, *tsv = NULL, *vdir = NULL, *adir = NULL;
  g_autoptr (GString) mine = g_string_new ("id\ttranscript\n");
  g_autoptr (GError) error = NULL;
  g_auto (GStrv) lines = NULL;
  g_autofree char *out = NULL, *err = NULL, *aligned = NULL;
  const char *exe = g_getenv ("TH_BUILD_DB");

  work = g_dir_make_tmp ("th-build-db-XXXXXX", NULL);
  ck_assert (work != NULL);
  vdir = g_build_filename (work, "video", NULL);
  adir = g_build_filename (work, "align", NULL);
  g_mkdir (vdir, 0755);
  g_mkdir (adir, 0755);

  tsv_path = grid_path ("transcripts.tsv");
  ck_assert (g_file_get_contents (tsv_path, &tsv, NULL, NULL));
  lines = g_strsplit (tsv, "\n", -1);
  for (guint c = 0; c < N_CLIPS; c++) {
    g_autofree char *rel_v = g_strdup_printf ("video/%s.mpg", clips[c]);
    g_autofree char *rel_a = g_strdup_printf ("align/%s.align", clips[c]);
    g_autofree char *src_v = grid_path (rel_v), *src_a = grid_path (rel_a);
    g_autofree char *dst_v = g_build_filename (work, rel_v, NULL);
    g_autofree char *dst_a = g_build_filename (work, rel_a, NULL);
    link_into (src_v, dst_v);
    link_into (src_a, dst_a);
    for (guint i = 0; lines[i]; i++)
      if (g_str_has_prefix (lines[i], clips[c]) && lines[i][strlen (clips[c])] == '\t')
        g_string_append_printf (mine, "%s\n", lines[i]);
  }
  /* a corrupt video (with a transcript) and a video without a transcript */
  {
    g_autofree char *bad = g_build_filename (vdir, "zcorrupt.mpg", NULL);
    g_autofree char *src = grid_path ("video/bbaf2n.mpg");
    g_autofree char *dst = g_build_filename (vdir, "znotext.mpg", NULL);
    char junk[4096];
    for (guint i = 0; i < sizeof junk; i++)
      junk[i] = (char) (i * 131 % 251);
    ck_assert (g_file_set_contents (bad, junk, sizeof junk, NULL));
    g_string_append (mine, "zcorrupt\tbin blue at f two now\n");
    link_into (src, dst);
  }
  g_free (tsv_path);
  tsv_path = g_build_filename (work, "transcripts.tsv", NULL);
  ck_assert (g_file_set_contents (tsv_path, mine->str, -1, NULL));

  db_path = g_build_filename (work, "s1.thdb", NULL);
  aligned = g_build_filename (work, "aligned", NULL);
  {
    const char *argv[] = { exe, work, "-o", db_path, "--jobs", "2", "--quiet",
                           "--write-alignments", aligned, "--held-out", "1", NULL };
    g_auto (GStrv) env = g_get_environ ();
    const char *asan = g_environ_getenv (env, "ASAN_OPTIONS");
    /* under ASan: full malloc stacks, so that tests/lsan.supp recognises GLib's
     * load-time allocations (_dl_init) that GStreamer's many quarks orphan */
    g_autofree char *asan_full =
        g_strconcat (asan ? asan : "", asan ? ":" : "", "fast_unwind_on_malloc=0", NULL);
    env = g_environ_setenv (env, "ASAN_OPTIONS", asan_full, TRUE);
    ck_assert_msg (g_spawn_sync (NULL, (char **) argv, env, G_SPAWN_DEFAULT, NULL, NULL,
                                 &out, &err, &run_status, &error),
                   "%s", error ? error->message : "");
  }
  run_out = g_strconcat (out, err, NULL);
  fprintf (stderr, "%s", run_out);
}

START_TEST (test_runs_and_reports)
{
  ck_assert_msg (g_spawn_check_wait_status (run_status, NULL), "th-build-db failed:\n%s",
                 run_out);
  ck_assert_msg (strstr (run_out, "zcorrupt failed:") != NULL, "corrupt clip not reported");
  ck_assert_msg (strstr (run_out, "znotext failed: transcript missing") != NULL,
                 "missing transcript not reported");
  ck_assert_msg (strstr (run_out, "clips: 3 ok, 2 failed (of 5)") != NULL, "summary: %s",
                 run_out);
}
END_TEST

START_TEST (test_database)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = th_db_open (db_path, &error);
  guint w, h, total = 0;
  g_autofree guint8 *img = NULL;

  ck_assert_msg (db != NULL, "%s", error ? error->message : "");
  ck_assert_msg (th_db_verify (db, &error), "%s", error ? error->message : "");
  ck_assert_uint_eq (th_db_n_sequences (db), N_CLIPS);
  /* mouth images at the recording's scale: the window of 1.6 lip widths (GRID's
   * lips are about 40 px wide) mapped 1:1, a multiple of 8 wide, 3/4 as high */
  th_db_mouth_size (db, &w, &h);
  ck_assert_msg (w % 8 == 0 && w >= 48 && w <= 88 && h == 4 * (guint) lround (0.75 * w / 4),
                 "mouth images %ux%u", w, h);
  {
    const char *m = strstr (run_out, "mouth scale: ");
    double scale = 0;
    ck_assert_msg (m != NULL && sscanf (m, "mouth scale: %lf", &scale) == 1, "%s", run_out);
    ck_assert_msg (scale > 0.9 && scale < 1.1, "%.3f recording pixels per mouth pixel", scale);
  }
  img = g_malloc ((gsize) w * h * 3);

  for (guint c = 0; c < N_CLIPS; c++) {
    gint s = th_db_find_sequence (db, clips[c]);
    guint first, n;
    g_autofree char *tg = NULL, *rel = NULL, *align = NULL;
    g_autoptr (ThTiming) timing = NULL, words = NULL;
    g_autofree guint8 *ph = NULL;
    float min_open = G_MAXFLOAT, max_open = 0;
    ck_assert_int_ge (s, 0);
    th_db_sequence_units (db, (guint) s, &first, &n);
    /* one unit per video frame: GRID clips have 75 */
    ck_assert_uint_eq (n, 75);
    ck_assert_uint_eq (th_db_sequence_n_frames (db, (guint) s), 75);
    total += n;

    /* the units' phonemes are those of the alignment used, sampled at 25 fps */
    tg = g_strdup_printf ("%s/aligned/%s.TextGrid", work, clips[c]);
    timing = th_timing_read_file (tg, NULL, &error);
    ck_assert_msg (timing != NULL, "%s", error ? error->message : "");
    ph = th_timing_sample_frames (timing, 25, 1, n);
    rel = g_strdup_printf ("align/%s.align", clips[c]);
    align = grid_path (rel);
    words = th_timing_read_file (align, NULL, &error);
    ck_assert_msg (words != NULL, "%s", error ? error->message : "");

    for (guint i = 0; i < n; i++) {
      ThDbUnit u;
      float g[TH_DB_N_GEOMETRY];
      double mean = 0, var = 0;
      th_db_get_unit (db, first + i, &u);
      ck_assert_uint_eq (u.frame, i);
      ck_assert_uint_eq (u.phoneme, ph[i]);
      ck_assert_uint_eq (u.viseme, th_phoneme_viseme (u.phoneme));
      /* a speech phoneme lies inside a word of GRID's own word alignment */
      if (u.phoneme != TH_PH_SIL) {
        gint64 t = th_frame_time (i, 25, 1);
        gboolean inside = FALSE;
        for (guint k = 0; k < th_timing_n_segments (words); k++) {
          const ThSegment *seg = th_timing_segment (words, k);
          if (!th_timing_is_pause_label (seg->symbol) && t >= seg->start - TH_SECOND / 25 &&
              t < seg->start + seg->duration + TH_SECOND / 25)
            inside = TRUE;
        }
        ck_assert_msg (inside, "%s frame %u: %s outside every word", clips[c], i,
                       th_phoneme_name (u.phoneme));
      }
      /* mouth images: decoded and not flat */
      ck_assert_msg (th_db_mouth_image (db, first + i, img, &error), "%s",
                     error ? error->message : "");
      for (guint p = 0; p < w * h * 3; p++)
        mean += img[p];
      mean /= w * h * 3;
      for (guint p = 0; p < w * h * 3; p++)
        var += (img[p] - mean) * (img[p] - mean);
      var /= w * h * 3;
      ck_assert_msg (mean > 20 && mean < 235 && var > 25, "%s frame %u: flat mouth image",
                     clips[c], i);
      th_db_unit_geometry (db, first + i, g);
      for (int k = 0; k < TH_DB_N_GEOMETRY; k++)
        ck_assert (isfinite (g[k]) && g[k] >= 0);
      min_open = MIN (min_open, g[TH_DB_GEOMETRY_OPENING]);
      max_open = MAX (max_open, g[TH_DB_GEOMETRY_OPENING]);
    }
    /* the speaker opens and closes the mouth */
    ck_assert_msg (max_open > min_open + 2, "%s: opening %.1f .. %.1f", clips[c], min_open,
                   max_open);
  }
  ck_assert_uint_eq (th_db_n_units (db), total);
  /* one clip held out */
  ck_assert_uint_eq (th_db_n_selectable_units (db), total - 75);

  /* the background track: the longest silent run with the mouth closed, the mouth
   * placed where GRID's README puts it (about (158, 213)) */
  {
    const char *m = strstr (run_out, "background: ");
    char id[32];
    guint a, b, n_bg = th_db_n_background_frames (db), first, n, seq;
    float open[75], thr;
    g_autofree guint8 *ph = g_new (guint8, 75);
    ck_assert_msg (m != NULL && sscanf (m, "background: %31s frames %u-%u", id, &a, &b) == 3,
                   "%s", run_out);
    ck_assert_msg (b - a + 1 == n_bg && n_bg >= 8, "background %u-%u, %u frames", a, b, n_bg);
    ck_assert_int_ge (th_db_find_sequence (db, id), 0);
    seq = (guint) th_db_find_sequence (db, id);
    th_db_sequence_units (db, seq, &first, &n);
    for (guint i = 0; i < n; i++) {
      float g[TH_DB_N_GEOMETRY];
      ThDbUnit u;
      th_db_unit_geometry (db, first + i, g);
      th_db_get_unit (db, first + i, &u);
      open[i] = g[TH_DB_GEOMETRY_OPENING];
      ph[i] = u.phoneme;
    }
    thr = th_analysis_closed_threshold (open, n, 0.15f);
    for (guint i = a; i <= b; i++)
      ck_assert_msg (ph[i] == TH_PH_SIL && open[i] <= thr,
                     "background frame %u of %s: %s, opening %.2f (closed <= %.2f)", i, id,
                     th_phoneme_name (ph[i]), open[i], thr);
    {
      guint bw, bh;
      th_db_background_size (db, &bw, &bh);
      ck_assert_uint_eq (bw, 360);
      ck_assert_uint_eq (bh, 288);
    }
    for (guint i = 0; i < n_bg; i++) {
      float p[6], x, y;
      th_db_background_placement (db, i, p);
      x = p[0] * 0.5f * w + p[1] * 0.5f * h + p[2];
      y = p[3] * 0.5f * w + p[4] * 0.5f * h + p[5];
      ck_assert_msg (fabsf (x - 158) < 8 && fabsf (y - 213) < 8,
                     "frame %u: mouth centre at (%.1f, %.1f)", i, x, y);
    }
  }
}
END_TEST

/* Runs th-build-db on the test's recordings with ARGS (after the directory and -o),
 * ENV_SET ("NAME=value" or NULL) added; returns the exit status, *OUT the output. */
static int
run_build_db (const char *const *args, const char *env_set, const char *db, char **out)
{
  g_autoptr (GPtrArray) argv = g_ptr_array_new ();
  g_auto (GStrv) env = g_get_environ ();
  g_autofree char *o = NULL, *e = NULL;
  g_autoptr (GError) error = NULL;
  int status = -1;

  g_ptr_array_add (argv, (gpointer) g_getenv ("TH_BUILD_DB"));
  g_ptr_array_add (argv, work);
  g_ptr_array_add (argv, "-o");
  g_ptr_array_add (argv, (gpointer) db);
  for (guint i = 0; args[i]; i++)
    g_ptr_array_add (argv, (gpointer) args[i]);
  g_ptr_array_add (argv, NULL);
  if (env_set != NULL) {
    g_auto (GStrv) kv = g_strsplit (env_set, "=", 2);
    env = g_environ_setenv (env, kv[0], kv[1], TRUE);
  }
  ck_assert_msg (g_spawn_sync (NULL, (char **) argv->pdata, env, G_SPAWN_DEFAULT, NULL, NULL,
                               &o, &e, &status, &error), "%s", error ? error->message : "");
  *out = g_strconcat (o, e, NULL);
  return status;
}

/* the lips measured on GRID's small mouths: /p b m/ closed (74% over 30 clips; the
 * landmarks' inner-lip gap 10%) */
START_TEST (test_bilabials_closed)
{
  const char *m = strstr (run_out, "/p b m/ closed on ");
  guint closed = 0, frames = 0;
  ck_assert_msg (m != NULL && sscanf (m, "/p b m/ closed on %u of %u", &closed, &frames) == 2,
                 "%s", run_out);
  ck_assert_msg (strstr (run_out, "lips: width from the 68-point landmarks") != NULL, "%s",
                 run_out);
  ck_assert_uint_ge (frames, 6);
  ck_assert_msg (closed >= 0.5 * frames, "/p b m/ closed on %u of %u frames", closed, frames);
}
END_TEST

/* a missing landmark model: which file, and how to install it */
START_TEST (test_missing_model)
{
  g_autofree char *out = NULL, *db = g_build_filename (work, "none.thdb", NULL);
  const char *args[] = { "--quiet", NULL };
  int status = run_build_db (args, "TH_DLIB_SHAPE_MODEL=/nonexistent/sp68.dat", db, &out);
  ck_assert_msg (WIFEXITED (status) && WEXITSTATUS (status) == 1, "status %d: %s", status, out);
  ck_assert_msg (strstr (out, "/nonexistent/sp68.dat") != NULL &&
                 strstr (out, "apt-get install libdlib-data") != NULL, "%s", out);
  ck_assert (!g_file_test (db, G_FILE_TEST_EXISTS));
}
END_TEST

/* --background still chooses the track: all frames of the named clip */
START_TEST (test_background_override)
{
  g_autofree char *out = NULL, *db = g_build_filename (work, "bg.thdb", NULL);
  const char *args[] = { "--quiet", "--max-clips", "1", "--background", "bbaf2n", NULL };
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) d = NULL;
  int status = run_build_db (args, NULL, db, &out);
  ck_assert_msg (g_spawn_check_wait_status (status, NULL), "%s", out);
  d = th_db_open (db, &error);
  ck_assert_msg (d != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (th_db_n_background_frames (d), 75);
  ck_assert_msg (strstr (out, "background: ") == NULL, "%s", out);
}
END_TEST

static Suite *
build_db_suite (void)
{
  Suite *s = suite_create ("build-db");
  TCase *tc = tcase_create ("grid");
  tcase_set_timeout (tc, 600);
  tcase_add_unchecked_fixture (tc, setup_once, NULL);
  tcase_add_test (tc, test_runs_and_reports);
  tcase_add_test (tc, test_database);
  tcase_add_test (tc, test_bilabials_closed);
  tcase_add_test (tc, test_missing_model);
  tcase_add_test (tc, test_background_override);
  suite_add_tcase (s, tc);
  return s;
}

int
main (void)
{
  const char *dir = g_getenv ("TH_GRID_DIR");
  g_autofree char *probe = NULL;
  SRunner *runner;
  int failed, run;

  grid_dir = dir ? g_strdup (dir)
                 : g_build_filename (g_getenv ("TH_SOURCE_DIR") ? g_getenv ("TH_SOURCE_DIR") : ".",
                                     "..", "shared", "grid-s1", NULL);
  probe = g_build_filename (grid_dir, "video", "bbaf2n.mpg", NULL);
  if (!g_file_test (probe, G_FILE_TEST_IS_REGULAR)) {
    printf ("SKIP: no GRID clips in %s (set TH_GRID_DIR)\n", grid_dir);
    return 77;
  }
  runner = srunner_create (build_db_suite ());
  /* the fixture runs th-build-db once; the tests share its results */
  srunner_set_fork_status (runner, CK_NOFORK);
  srunner_run_all (runner, CK_NORMAL);
  failed = srunner_ntests_failed (runner);
  run = srunner_ntests_run (runner);
  srunner_free (runner);
  if (work != NULL) {
    g_autofree char *cmd = g_strdup_printf ("rm -rf '%s'", work);
    if (system (cmd) != 0)
      fprintf (stderr, "cannot remove %s\n", work);
  }
  g_free (work);
  g_free (db_path);
  g_free (run_out);
  g_free (grid_dir);
  return run == 0 ? 99 : (failed == 0 ? 0 : 1);
}
