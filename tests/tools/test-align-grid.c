/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-align on real speech: a few GRID clips (speaker s1; M. Cooke, J. Barker,
 * S. Cunningham, X. Shao, J. Acoust. Soc. Am. 120(5), 2006, CC BY 4.0), aligned
 * from the transcript alone, word boundaries against the .align files; and the
 * decoder's errors. TH_GRID_DIR overrides ../shared/grid-s1 of the source tree. */
#include <glib/gstdio.h>
#include <string.h>
#include <unistd.h>

#include "th-align.h"
#include "th-check.h"
#include "th-media-audio.h"

#ifdef __SANITIZE_ADDRESS__
/* GLib's first quark block, allocated in its library constructor, is dropped on
 * purpose when GStreamer's quarks outgrow it (lock-free readers may still hold it).
 * Shown without symbols (GLib has no frame pointers), so matched on the constructor. */
const char *__lsan_default_suppressions (void);
const char *__asan_default_options (void);
const char *
__lsan_default_suppressions (void)
{
  return "leak:_dl_init\n";
}
/* the full stack, so that the suppression above can see the constructor */
const char *
__asan_default_options (void)
{
  return "fast_unwind_on_malloc=0";
}
#endif

static const char *const clips[][2] = {
  { "bbaf2n", "bin blue at f two now" },
  { "bbal6n", "bin blue at l six now" },
  { "bbas1s", "bin blue at s one soon" },
};

static char *
grid_dir (void)
{
  const char *env = g_getenv ("TH_GRID_DIR");
  const char *src = g_getenv ("TH_SOURCE_DIR");
  if (env && *env)
    return g_strdup (env);
  return g_build_filename (src ? src : ".", "..", "shared", "grid-s1", NULL);
}

START_TEST (test_grid_words)
{
  g_autofree char *dir = grid_dir ();
  g_autoptr (GArray) err = g_array_new (FALSE, FALSE, sizeof (double));
  double med;

  if (!g_file_test (dir, G_FILE_TEST_IS_DIR)) {
    fprintf (stderr, "SKIP: no GRID clips at %s (set TH_GRID_DIR)\n", dir);
    return;
  }
  for (guint c = 0; c < G_N_ELEMENTS (clips); c++) {
    g_autofree char *name = g_strconcat (clips[c][0], ".mpg", NULL);
    g_autofree char *aname = g_strconcat (clips[c][0], ".align", NULL);
    g_autofree char *video = g_build_filename (dir, "video", name, NULL);
    g_autofree char *align = g_build_filename (dir, "align", aname, NULL);
    g_autofree float *x = NULL;
    gsize n;
    g_autoptr (GError) error = NULL;
    g_autoptr (ThTiming) truth = NULL;
    g_autoptr (ThTiming) hyp = NULL;

    ck_assert_msg (th_media_audio_decode_float (video, 16000, &x, &n, &error), "%s",
                   error ? error->message : "");
    ck_assert_uint_gt (n, 16000 * 2.9);
    truth = th_timing_read_file (align, NULL, &error);
    ck_assert_msg (truth != NULL, "%s", error ? error->message : "");
    hyp = th_align (NULL, x, n, 16000, clips[c][1], NULL, &error);
    ck_assert_msg (hyp != NULL, "%s", error ? error->message : "");
    ck_assert_uint_eq (th_align_word_errors (hyp, truth, err) % 12, 0);
  }
  med = th_align_quantile ((double *) err->data, err->len, 0.5);
  fprintf (stderr, "GRID: %u word boundaries, median error %.1f ms\n", err->len, med);
  ck_assert_msg (med <= 40.0, "median word boundary error %.1f ms > 40 ms", med);
}
END_TEST

START_TEST (test_decode_errors)
{
  g_autoptr (GError) error = NULL;
  g_autofree float *x = NULL;
  gsize n;
  g_autofree char *tmp = NULL;
  int fd;

  ck_assert (!th_media_audio_decode_float ("/nonexistent/clip.mpg", 16000, &x, &n, &error));
  ck_assert_error_matches (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_NOT_FOUND);
  ck_assert (strstr (error->message, "/nonexistent/clip.mpg") != NULL);
  g_clear_error (&error);
  /* not media at all */
  fd = g_file_open_tmp ("th-align-XXXXXX.txt", &tmp, NULL);
  ck_assert_int_ge (fd, 0);
  ck_assert_int_eq (write (fd, "just some text, no audio here\n", 30), 30);
  close (fd);
  ck_assert (!th_media_audio_decode_float (tmp, 16000, &x, &n, &error));
  ck_assert (error != NULL && error->domain == TH_MEDIA_AUDIO_ERROR);
  g_unlink (tmp);
}
END_TEST

static Suite *
grid_suite (void)
{
  Suite *s = suite_create ("align-grid");
  TCase *t = tcase_create ("grid");
  tcase_set_timeout (t, 300);
  tcase_add_test (t, test_grid_words);
  tcase_add_test (t, test_decode_errors);
  suite_add_tcase (s, t);
  return s;
}

TH_CHECK_MAIN (grid_suite)
