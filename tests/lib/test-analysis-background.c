/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of the background track's choice (th_analysis_build_choose_background):
 * the skin detail measure, the most typical of the long runs, its frames decoded
 * again, and a recording that no longer decodes. */
#include <gio/gio.h>
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-analysis-build-private.h"

#define MW 16
#define MH 12
#define FW 8
#define FH 6
#define N_FRAMES 40

/* A mouth image: grey, with a checkerboard of AMPLITUDE in its corners (outside
 * the ellipse) or, with CENTRE, in its middle only. */
static void
mouth_image (guint8 *rgb, int amplitude, gboolean centre)
{
  for (guint y = 0; y < MH; y++)
    for (guint x = 0; x < MW; x++) {
      gboolean corner = (x < 3 || x >= MW - 3) && (y < 3 || y >= MH - 3);
      gboolean middle = x >= 5 && x < MW - 5 && y >= 4 && y < MH - 4;
      int v = 128 + (((x + y) & 1) ? amplitude : -amplitude) * ((centre ? middle : corner) ? 1 : 0);
      for (int c = 0; c < 3; c++)
        rgb[((gsize) y * MW + x) * 3 + c] = (guint8) v;
    }
}

START_TEST (test_skin_detail)
{
  guint8 rgb[MW * MH * 3];

  mouth_image (rgb, 0, FALSE);
  ck_assert_float_eq (th_analysis_skin_detail (rgb, MW, MH), 0.f);
  mouth_image (rgb, 20, TRUE); /* the lips' own texture does not count */
  ck_assert_float_eq (th_analysis_skin_detail (rgb, MW, MH), 0.f);
  mouth_image (rgb, 10, FALSE);
  {
    float d10 = th_analysis_skin_detail (rgb, MW, MH);
    mouth_image (rgb, 20, FALSE);
    ck_assert_float_gt (d10, 0.f);
    ck_assert_float_eq_tol (th_analysis_skin_detail (rgb, MW, MH) / d10, 4.f, 1e-3f);
  }
  ck_assert (isnan (th_analysis_skin_detail (rgb, 4, 4)));
}
END_TEST

/* The fake media: frame i of every clip is all (i + 1) x 5; "short" clips end
 * after 10 frames (a recording changed since its analysis). */
static gboolean
fake_frames (gpointer media, const char *path, ThAnalysisFrameFunc func, gpointer user_data,
             ThAnalysisFrameInfo *info, guint *n_frames, GError **error)
{
  ThAnalysisFrameInfo fi = { .width = FW, .height = FH, .fps_n = 25, .fps_d = 1 };
  guint8 frame[FW * FH * 3];
  guint n = g_str_has_suffix (path, "short") ? 10 : N_FRAMES;

  for (guint i = 0; i < n; i++) {
    memset (frame, (int) ((i + 1) * 5), sizeof frame);
    if (!func (&fi, i, frame, user_data, error))
      return FALSE;
  }
  if (info)
    *info = fi;
  if (n_frames)
    *n_frames = n;
  return TRUE;
}

static gboolean
fake_audio (gpointer media, const char *path, guint rate, float **samples, gsize *n_samples,
            GError **error)
{
  g_set_error_literal (error, G_IO_ERROR, G_IO_ERROR_NOT_SUPPORTED, "no audio here");
  return FALSE;
}

/* Five analysed clips; each clip's detail is the checkerboard AMPLITUDE[i]
 * around its lips and, with CHEEK, CHEEK[i] on its cheeks (as with landmarks). */
static ThAnalysisBuild *
fake_build (const int amplitude[5], const float *cheek, const char *video_suffix)
{
  static const ThAnalysisMedia media = { fake_audio, fake_frames };
  ThRecordings recs = { .items = g_ptr_array_new () };
  ThRecording items[5];
  char names[5][8], paths[5][32];
  ThAnalysisOptions opts = { 0 };
  ThAnalysisBuild *b;

  for (guint i = 0; i < 5; i++) {
    g_snprintf (names[i], sizeof names[i], "c%u", i);
    g_snprintf (paths[i], sizeof paths[i], "/nowhere/c%u%s", i, i == 1 ? video_suffix : "");
    items[i] = (ThRecording) { .id = names[i], .media = paths[i] };
    g_ptr_array_add (recs.items, &items[i]);
  }
  b = th_analysis_build_new (&opts, &media, NULL, &recs);
  g_ptr_array_unref (recs.items);
  b->mouth_w = MW;
  b->mouth_h = MH;
  for (guint i = 0; i < 5; i++) {
    ThAnalysisClip *c = &b->clips[i];
    c->ok = TRUE;
    c->n_frames = N_FRAMES;
    c->width = FW;
    c->height = FH;
    c->mouths = g_malloc ((gsize) N_FRAMES * MW * MH * 3);
    c->placements = g_new (float, 6 * N_FRAMES);
    if (cheek) {
      c->lip_cheek_ratio = g_new (float, N_FRAMES);
      for (guint f = 0; f < N_FRAMES; f++)
        c->lip_cheek_ratio[f] = f % 7 == 3 ? NAN : cheek[i]; /* landmarks fail now and then */
    }
    for (guint f = 0; f < N_FRAMES; f++) {
      mouth_image (c->mouths + (gsize) f * MW * MH * 3, amplitude[i], FALSE);
      for (guint k = 0; k < 6; k++)
        c->placements[6 * f + k] = 100.f * i + f + 0.1f * k;
    }
  }
  if (cheek)
    b->opts.shape_model = g_strdup ("the landmark model");
  return b;
}

/* Clip 0 has the longest run but a soft take, clip 1 a typical one a little
 * shorter, clip 2 a typical one too short to loop (under 0.6 of the longest):
 * clip 1's run is chosen, its frames decoded again. */
START_TEST (test_typical_run)
{
  static const int amplitude[5] = { 2, 10, 10, 10, 12 };
  g_autoptr (GError) error = NULL;
  ThAnalysisBuild *b = fake_build (amplitude, NULL, "");

  th_analysis_offer_rest_run (b, 0, 5, 30);
  th_analysis_offer_rest_run (b, 2, 0, 17);
  th_analysis_offer_rest_run (b, 1, 12, 20);
  ck_assert_msg (th_analysis_build_choose_background (b, &error), "%s",
                 error ? error->message : "");
  ck_assert_uint_eq (b->rest.clip, 1);
  ck_assert_uint_eq (b->rest.first, 12);
  ck_assert_uint_eq (b->rest.n, 20);
  ck_assert_float_eq_tol (b->rest.detail / b->rest.typical_detail, 1.f, 1e-4f);
  for (guint f = 0; f < 20; f++) {
    ck_assert_uint_eq (b->rest.frames[(gsize) f * FW * FH * 3], (12 + f + 1) * 5);
    ck_assert_float_eq (b->rest.placements[6 * f], 100.f + 12 + f);
  }
  ck_assert (b->rest.outlines == NULL);
  th_analysis_build_free (b);

  /* with landmarks the cheeks decide: clip 0's are typical there, clip 1's
   * soft, whatever the skin around the lips says */
  {
    static const float cheek[5] = { 50.f, 20.f, 50.f, 50.f, 60.f };
    b = fake_build (amplitude, cheek, "");
    th_analysis_offer_rest_run (b, 0, 5, 30);
    th_analysis_offer_rest_run (b, 1, 12, 20);
    ck_assert (th_analysis_build_choose_background (b, NULL));
    ck_assert_uint_eq (b->rest.clip, 0);
    ck_assert_float_eq (b->rest.detail, 50.f);
    ck_assert_float_eq (b->rest.typical_detail, 50.f);
    th_analysis_build_free (b);
  }

  /* within 10% of the typical detail counts as typical: the longer run wins */
  {
    static const float cheek[5] = { 53.f, 50.f, 50.f, 50.f, 60.f };
    b = fake_build (amplitude, cheek, "");
    th_analysis_offer_rest_run (b, 1, 12, 20);
    th_analysis_offer_rest_run (b, 0, 5, 30);
    ck_assert (th_analysis_build_choose_background (b, NULL));
    ck_assert_uint_eq (b->rest.clip, 0);
    th_analysis_build_free (b);
  }

  /* nothing offered: no run, and no error */
  b = fake_build (amplitude, NULL, "");
  ck_assert (th_analysis_build_choose_background (b, NULL));
  ck_assert_uint_eq (b->rest.n, 0);
  ck_assert_uint_eq (b->rest.clip, G_MAXUINT);
  th_analysis_build_free (b);
}
END_TEST

/* The chosen clip decodes to fewer frames than it had: an error that names it,
 * and no run. */
START_TEST (test_recording_changed)
{
  static const int amplitude[5] = { 2, 10, 10, 10, 12 };
  g_autoptr (GError) error = NULL;
  ThAnalysisBuild *b = fake_build (amplitude, NULL, "short");

  th_analysis_offer_rest_run (b, 1, 12, 20);
  ck_assert (!th_analysis_build_choose_background (b, &error));
  ck_assert_msg (strstr (error->message, "c1") != NULL, "%s", error->message);
  ck_assert_uint_eq (b->rest.n, 0);
  ck_assert (b->rest.frames == NULL);
  th_analysis_build_free (b);
}
END_TEST

static Suite *
background_suite (void)
{
  Suite *s = suite_create ("analysis-background");
  TCase *tc = tcase_create ("analysis-background");
  tcase_add_test (tc, test_skin_detail);
  tcase_add_test (tc, test_typical_run);
  tcase_add_test (tc, test_recording_changed);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (background_suite)
