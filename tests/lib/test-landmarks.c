/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-landmarks (dlib's 68 points, lip geometry): known polygons, bad
 * model files, a face-less image, the synthetic speaker against its truth and a
 * GRID frame (TH_GRID_DIR, default $TH_SOURCE_DIR/../shared/grid-s1; that test
 * says SKIP where the clips are absent). GRID: M. Cooke, J. Barker, S. Cunningham,
 * X. Shao, J. Acoust. Soc. Am. 120(5), 2006, pp. 2421-2424, CC BY 4.0. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <glib/gstdio.h>

#include "th-check.h"
#include "th-landmarks.h"
#include "th-metrics.h"
#ifdef TH_HAVE_RENDER
#include "th-head-render.h"
#include "th-synth-take.h"
#endif
#ifdef TH_HAVE_MEDIA_VIDEO
#include <gst/gst.h>
#include "th-media-video.h"
#endif

START_TEST (test_lip_geometry)
{
  ThLandmarks lm = { 0 };
  ThLipGeometry g;
  /* inner lip: a 10 x 4 rectangle's corners and mid-edges, 60 left, 64 right */
  static const float in[8][2] = { { 0, 2 }, { 2.5f, 0 }, { 5, 0 }, { 7.5f, 0 },
                                  { 10, 2 }, { 7.5f, 4 }, { 5, 4 }, { 2.5f, 4 } };
  for (int i = 0; i < 8; i++) {
    lm.x[60 + i] = in[i][0] + 100;
    lm.y[60 + i] = in[i][1] + 50;
  }
  /* outer lip: corners 48 and 54 two pixels outside, 50-52 / 56-58 six apart */
  lm.x[48] = 98;  lm.y[48] = 52;
  lm.x[54] = 112; lm.y[54] = 52;
  for (int i = 0; i < 3; i++) {
    lm.x[50 + i] = lm.x[58 - i] = 102.5f + 2.5f * i;
    lm.y[50 + i] = 49;
    lm.y[58 - i] = 55;
  }
  th_lip_geometry (&lm, &g);
  ck_assert_float_eq_tol (g.inner_gap, 4, 1e-5);
  ck_assert_float_eq_tol (g.outer_gap, 6, 1e-5);
  ck_assert_float_eq_tol (g.width, 14, 1e-5);
  /* the octagon: the 10 x 4 box less four corner triangles of 2.5 x 2 / 2 */
  ck_assert_float_eq_tol (g.inner_area, 40 - 4 * 2.5f, 1e-4);
  ck_assert_float_eq_tol (g.center_x, 105, 1e-5);
  ck_assert_float_eq_tol (g.center_y, 52, 1e-5);
  ck_assert_float_eq_tol (g.angle, 0, 1e-6);
  /* the lip line tilted by 45 degrees */
  lm.y[54] = lm.y[48] + 14;
  th_lip_geometry (&lm, &g);
  ck_assert_float_eq_tol (g.angle, G_PI / 4, 1e-5);
}
END_TEST

START_TEST (test_model_missing)
{
  g_autoptr (GError) error = NULL;
  ThLandmarker *lm = th_landmarker_new ("/nonexistent/shape_predictor.dat", &error);
  ck_assert_ptr_null (lm);
  ck_assert_error_matches (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_MODEL);
  ck_assert_msg (strstr (error->message, "/nonexistent/shape_predictor.dat") != NULL &&
                 strstr (error->message, "apt-get install libdlib-data") != NULL, "%s",
                 error->message);
}
END_TEST

START_TEST (test_model_junk)
{
  g_autoptr (GError) error = NULL;
  g_autofree char *path = NULL;
  static const char junk[] = "not a dlib model, only some bytes of text\n";
  int fd = g_file_open_tmp ("th-landmarks-XXXXXX.dat", &path, NULL);
  ck_assert_int_ge (fd, 0);
  close (fd);
  ck_assert (g_file_set_contents (path, junk, sizeof junk, NULL));
  ck_assert_ptr_null (th_landmarker_new (path, &error));
  ck_assert_error_matches (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_MODEL);
  ck_assert_msg (strstr (error->message, path) != NULL, "%s", error->message);
  g_unlink (path);
}
END_TEST

static ThLandmarker *
landmarker (void)
{
  g_autoptr (GError) error = NULL;
  ThLandmarker *lm = th_landmarker_new (NULL, &error);
  ck_assert_msg (lm != NULL, "%s", error ? error->message : "");
  return lm;
}

START_TEST (test_no_face)
{
  g_autoptr (ThLandmarker) lm = landmarker ();
  g_autoptr (GError) error = NULL;
  const guint w = 320, h = 240;
  g_autofree guint8 *rgb = g_malloc (w * h * 3);
  ThLandmarks out;
  ThRect bad = { NAN, 0, 50, 50 };
  /* a smooth gradient: no face anywhere */
  for (guint y = 0; y < h; y++)
    for (guint x = 0; x < w * 3; x++)
      rgb[y * w * 3 + x] = (guint8) (60 + x / 12 + y / 4);
  ck_assert (!th_landmarker_detect (lm, rgb, w, h, NULL, &out, &error));
  ck_assert_error_matches (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_NO_FACE);
  g_clear_error (&error);
  ck_assert (!th_landmarker_detect (lm, rgb, w, h, &bad, &out, &error));
  ck_assert_error_matches (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID);
}
END_TEST

#ifdef TH_HAVE_RENDER
/* The synthetic speaker over one sentence: frame 0 detected, then each frame
 * hinted with the previous one's box, as the analysis runs. The inner-lip gap
 * follows the true lip gap, and the lip line's centre stays on the true one. */
START_TEST (test_synthetic)
{
  const guint w = 480, h = 360;
  g_autoptr (ThLandmarker) lm = landmarker ();
  g_autoptr (GError) error = NULL;
  ThTtsOptions tts;
  g_autoptr (ThSynthTake) take = NULL;
  g_autoptr (ThHeadRenderer) r = NULL;
  g_autofree guint8 *bgra = g_malloc (w * h * 4), *rgb = g_malloc (w * h * 3);
  g_autofree double *est = NULL, *tru = NULL;
  double centre_err = 0, width_ratio = 0;
  ThRect face;
  guint n;

  th_synth_voice_for (1, 0, NULL, &tts);
  take = th_synth_take_new ("Bob may pop a balloon, and papa will laugh.", &tts, 25, 1, 1,
                            &error);
  ck_assert_msg (take != NULL, "%s", error ? error->message : "");
  r = th_head_renderer_new (w, h, &error);
  ck_assert_msg (r != NULL, "%s", error ? error->message : "");
  n = (guint) take->n_frames;
  est = g_new (double, n);
  tru = g_new (double, n);
  for (guint i = 0; i < n; i++) {
    ThFaceState st;
    ThHeadPose pose;
    ThRenderTruth t;
    ThLandmarks out;
    ThLipGeometry g;
    th_synth_take_frame (take, i, &st, &pose);
    th_head_renderer_draw (r, &st, &pose, bgra, &t);
    for (guint k = 0; k < w * h; k++) {
      rgb[3 * k] = bgra[4 * k + 2];
      rgb[3 * k + 1] = bgra[4 * k + 1];
      rgb[3 * k + 2] = bgra[4 * k];
    }
    ck_assert_msg (th_landmarker_detect (lm, rgb, w, h, i ? &face : NULL, &out, &error),
                   "frame %u: %s", i, error ? error->message : "");
    face = out.face;
    th_lip_geometry (&out, &g);
    est[i] = g.inner_gap;
    tru[i] = t.face.lip_gap;
    /* the lip line's centre against the truth's lip box centre, rows: the
     * corners' height */
    centre_err += fabs (g.center_x - 0.5 * (t.mouth_bbox[0] + t.mouth_bbox[2])) / n;
    width_ratio += g.width / (t.mouth_bbox[2] - t.mouth_bbox[0]) / n;
  }
  {
    double c = th_pearson (est, tru, n);
    printf ("synthetic: r(inner gap, true lip gap) = %.3f, lip centre %.2f px off, width "
            "%.3f of the truth's\n", c, centre_err, width_ratio);
    ck_assert_msg (c >= 0.9, "inner-lip gap against the true lip gap: r = %.3f", c);
  }
  ck_assert_msg (centre_err < 2.0, "lip centre %.2f px off the truth", centre_err);
  ck_assert_msg (width_ratio > 0.85 && width_ratio < 1.1, "width %.2f of the truth's",
                 width_ratio);
}
END_TEST
#endif

#ifdef TH_HAVE_MEDIA_VIDEO
static char *
grid_clip (const char *name)
{
  const char *dir = g_getenv ("TH_GRID_DIR");
  g_autofree char *d = dir ? g_strdup (dir)
                           : g_build_filename (g_getenv ("TH_SOURCE_DIR") ? g_getenv ("TH_SOURCE_DIR")
                                                                          : ".",
                                               "..", "shared", "grid-s1", NULL);
  return g_build_filename (d, "video", name, NULL);
}

/* GRID s1 bbaf2n ("bin blue at f two now"): the face is found, the mouth lies
 * where the contact sheet shows it, closed at the start (the speaker opens it to
 * breathe in before "bin") and on the /b/ of "blue", open on "blue"'s vowel, and
 * the hinted tracking stays on the detected points. */
START_TEST (test_grid)
{
  g_autofree char *path = grid_clip ("bbaf2n.mpg");
  g_autoptr (ThLandmarker) lm = NULL;
  g_autoptr (ThMediaVideo) v = NULL;
  g_autoptr (GError) error = NULL;
  ThLandmarks first, prev, det;
  ThLipGeometry g;
  double closed = 0, open = 0, bilabial = G_MAXDOUBLE;

  if (!g_file_test (path, G_FILE_TEST_IS_REGULAR)) {
    printf ("SKIP: no GRID clip %s (set TH_GRID_DIR)\n", path);
    return;
  }
  gst_init (NULL, NULL);
  lm = landmarker ();
  v = th_media_video_decode (path, 0, &error);
  ck_assert_msg (v != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (v->info.width, 360);
  ck_assert_msg (th_landmarker_detect (lm, th_media_video_frame (v, 0), 360, 288, NULL, &first,
                                       &error), "%s", error ? error->message : "");
  th_lip_geometry (&first, &g);
  /* the mouth of this speaker: around (158, 213), about 40 px wide */
  ck_assert_msg (fabsf (g.center_x - 158) < 8 && fabsf (g.center_y - 213) < 8,
                 "mouth at %.1f,%.1f", g.center_x, g.center_y);
  ck_assert_msg (g.width > 30 && g.width < 55, "mouth width %.1f", g.width);
  prev = first;
  for (guint i = 1; i < v->n_frames; i++) {
    ThLandmarks out;
    ck_assert_msg (th_landmarker_detect (lm, th_media_video_frame (v, i), 360, 288, &prev.face,
                                         &out, &error), "frame %u: %s", i,
                   error ? error->message : "");
    th_lip_geometry (&out, &g);
    /* the first 0.36 s closed; /b/ of "blue" at 1.18 s (frame 29.5), its vowel
     * open by frame 36 */
    if (i < 9)
      closed = MAX (closed, g.inner_gap);
    if (i >= 29 && i <= 31)
      bilabial = MIN (bilabial, g.inner_gap);
    if (i >= 35 && i <= 37)
      open = MAX (open, g.inner_gap);
    prev = out;
  }
  printf ("GRID bbaf2n: inner-lip gap at most %.2f px at the start, %.2f px on /b/, %.2f px "
          "on the vowel\n", closed, bilabial, open);
  ck_assert_msg (closed < 2.0, "inner-lip gap %.2f px at the start", closed);
  ck_assert_msg (bilabial < 0.4 * open, "inner-lip gap %.2f px on the /b/ of \"blue\"",
                 bilabial);
  ck_assert_msg (open > closed + 4, "inner-lip gap %.2f px on \"blue\"", open);
  /* the last frame detected afresh: the hinted points have not drifted */
  ck_assert (th_landmarker_detect (lm, th_media_video_frame (v, v->n_frames - 1), 360, 288,
                                   NULL, &det, &error));
  for (int p = 27; p < 36; p++)
    ck_assert_msg (hypotf (det.x[p] - prev.x[p], det.y[p] - prev.y[p]) < 2.5,
                   "nose point %d: %.1f,%.1f tracked, %.1f,%.1f detected", p, prev.x[p],
                   prev.y[p], det.x[p], det.y[p]);
}
END_TEST
#endif

static Suite *
landmarks_suite (void)
{
  Suite *s = suite_create ("landmarks");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_lip_geometry);
  tcase_add_test (tc, test_model_missing);
  tcase_add_test (tc, test_model_junk);
  tcase_add_test (tc, test_no_face);
#ifdef TH_HAVE_RENDER
  tcase_add_test (tc, test_synthetic);
#endif
#ifdef TH_HAVE_MEDIA_VIDEO
  tcase_add_test (tc, test_grid);
#endif
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (landmarks_suite)
