/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of the synthetic speaker: ground truth against its own pixels,
 * determinism and the frame grid. */
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-coarticulation.h"
#include "th-head-render.h"
#include "th-synth-take.h"

#define SENTENCE "Bob may pop a balloon, and papa will laugh about it."

static ThSynthTake *
make_take (const char *text, guint64 seed, int fps_n, int fps_d)
{
  ThTtsOptions tts;
  g_autoptr (GError) error = NULL;
  ThSynthTake *take;
  th_synth_voice_for (seed, 0, NULL, &tts);
  take = th_synth_take_new (text, &tts, fps_n, fps_d, seed, &error);
  ck_assert_msg (take != NULL, "%s", error ? error->message : "");
  return take;
}

/* Mean luminance of the mouth region, sampled in mouth-plane cm through the
 * frame's true placement, so head motion does not count as mouth motion. */
#define PW 24
#define PH 12
static void
mouth_patch (const guint8 *bgra, guint w, guint h, const ThRenderTruth *t, float patch[PW * PH])
{
  const float *a = t->mouth_affine;
  for (int j = 0; j < PH; j++)
    for (int i = 0; i < PW; i++) {
      float x = -1.8f + 3.6f * (i + 0.5f) / PW, y = 0.4f - 1.4f * (j + 0.5f) / PH;
      int px = (int) lroundf (a[0] * x + a[1] * y + a[2]);
      int py = (int) lroundf (a[3] * x + a[4] * y + a[5]);
      const guint8 *p;
      px = CLAMP (px, 0, (int) w - 1);
      py = CLAMP (py, 0, (int) h - 1);
      p = bgra + ((gsize) py * w + px) * 4;
      patch[j * PW + i] = 0.114f * p[0] + 0.587f * p[1] + 0.299f * p[2];
    }
}

static double
correlation (const double *a, const double *b, guint n)
{
  double ma = 0, mb = 0, sab = 0, saa = 0, sbb = 0;
  for (guint i = 0; i < n; i++) {
    ma += a[i] / n;
    mb += b[i] / n;
  }
  for (guint i = 0; i < n; i++) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / sqrt (saa * sbb);
}

START_TEST (test_pixels_follow_opening)
{
  const guint w = 320, h = 240;
  /* three sentences: over one, the correlation moves by +-0.03 with the phase at
   * which the frames sample the articulation */
  g_autoptr (ThSynthTake) take = make_take (SENTENCE " The quick brown fox jumps over the lazy "
                                            "dog. Judy enjoyed a quiet lunch by the shore.",
                                            7, 25, 1);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThHeadRenderer) r = th_head_renderer_new (w, h, &error);
  g_autofree guint8 *frame = g_malloc (w * h * 4);
  g_autofree double *change = g_new0 (double, take->n_frames);
  g_autofree double *gap = g_new0 (double, take->n_frames);
  float rest[PW * PH], patch[PW * PH];
  double c;

  ck_assert_msg (r != NULL, "%s", error ? error->message : "");
  {
    /* the reference: frame 0's face and pose with the mouth at rest (frame 0 is
     * taken 20 ms in, where the first sound may already be anticipated) */
    ThFaceState st;
    ThHeadPose pose;
    ThRenderTruth truth;
    th_synth_take_frame (take, 0, &st, &pose);
    th_coarticulate_at (take->timing, -TH_SECOND, &st.art);
    th_head_renderer_draw (r, &st, &pose, frame, &truth);
    mouth_patch (frame, w, h, &truth, rest);
  }
  for (guint64 i = 0; i < take->n_frames; i++) {
    ThFaceState st;
    ThHeadPose pose;
    ThRenderTruth truth;
    th_synth_take_frame (take, i, &st, &pose);
    th_head_renderer_draw (r, &st, &pose, frame, &truth);
    mouth_patch (frame, w, h, &truth, patch);
    for (int k = 0; k < PW * PH; k++)
      change[i] += fabsf (patch[k] - rest[k]) / (PW * PH);
    gap[i] = truth.face.lip_gap;
  }
  c = correlation (change, gap, take->n_frames);
  ck_assert_msg (c >= 0.8, "correlation of mouth pixel change and lip gap %.3f", c);
}
END_TEST

START_TEST (test_truth_opening)
{
  g_autoptr (ThSynthTake) take = make_take ("Far apart, Bob bought a hot pot.", 3, 25, 1);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThHeadRenderer) r = th_head_renderer_new (64, 48, &error);
  guint8 frame[64 * 48 * 4];
  double open_sum = 0, open_art = 0, closed_max = 0, sil_max = 0;
  guint open_n = 0, closed_n = 0;

  for (guint s = 0; s < th_timing_n_segments (take->timing); s++) {
    const ThSegment *seg = th_timing_segment (take->timing, s);
    /* the frame that starts nearest the segment's middle */
    guint64 f = (guint64) llround ((double) (seg->start + seg->duration / 2) * 25 / TH_SECOND);
    ThFaceState st;
    ThHeadPose pose;
    ThRenderTruth t;
    if (f >= take->n_frames)
      continue;
    th_synth_take_frame (take, f, &st, &pose);
    th_head_renderer_draw (r, &st, &pose, frame, &t);
    switch (seg->phoneme) {
    case TH_PH_AA: case TH_PH_AE: case TH_PH_AO: case TH_PH_AH:
      open_sum += t.face.lip_gap;
      open_art += st.art.v[TH_ART_LIP_OPEN];
      open_n++;
      break;
    case TH_PH_P: case TH_PH_B: case TH_PH_M:
      closed_max = MAX (closed_max, t.face.lip_gap);
      closed_n++;
      break;
    case TH_PH_SIL:
      if (seg->duration > TH_SECOND / 4)
        sil_max = MAX (sil_max, t.face.lip_gap);
      break;
    default:
      break;
    }
  }
  ck_assert_uint_ge (open_n, 3);
  ck_assert_uint_ge (closed_n, 3);
  ck_assert_msg (open_sum / open_n > 0.6, "open vowels: mean gap %.2f cm", open_sum / open_n);
  ck_assert_msg (open_art / open_n > 0.3, "open vowels: mean opening %.2f", open_art / open_n);
  ck_assert_msg (closed_max < 0.1, "bilabials: gap up to %.2f cm", closed_max);
  ck_assert_msg (sil_max < 0.05, "silence: gap up to %.2f cm", sil_max);
}
END_TEST

static guint64
video_hash (const ThSynthTake *take, gboolean other_motion)
{
  g_autoptr (ThHeadRenderer) r = th_head_renderer_new (96, 72, NULL);
  g_autoptr (ThHeadMotion) motion = th_head_motion_new (take->seed + 1, 10 * TH_SECOND);
  guint8 frame[96 * 72 * 4];
  guint64 h = TH_SYNTH_HASH_INIT;

  for (guint64 i = 0; i < take->n_frames; i++) {
    ThFaceState st;
    ThHeadPose pose;
    th_synth_take_frame (take, i, &st, &pose);
    if (other_motion)
      th_head_motion_at (motion, th_frame_time (i, 25, 1), &pose, &st.blink, &st.brow);
    th_head_renderer_draw (r, &st, &pose, frame, NULL);
    h = th_synth_hash (h, frame, sizeof frame);
  }
  return h;
}

/* Frames are a function of the take and the seed (audio determinism across
 * runs is the tool test's: espeak-ng keeps state within a process). */
START_TEST (test_determinism)
{
  g_autoptr (ThSynthTake) take = make_take ("Good morning, Jim.", 42, 25, 1);
  guint64 a = video_hash (take, FALSE), b = video_hash (take, FALSE);
  ThHeadPose p1, p2;
  float b1, b2, w1, w2;
  g_autoptr (ThHeadMotion) m1 = th_head_motion_new (5, 4 * TH_SECOND);
  g_autoptr (ThHeadMotion) m2 = th_head_motion_new (5, 4 * TH_SECOND);

  ck_assert_uint_eq (a, b);
  /* another seed's head motion gives other frames */
  ck_assert (video_hash (take, TRUE) != a);
  th_head_motion_at (m1, TH_SECOND, &p1, &b1, &w1);
  th_head_motion_at (m2, TH_SECOND, &p2, &b2, &w2);
  ck_assert (memcmp (&p1, &p2, sizeof p1) == 0 && b1 == b2);
  ck_assert (fabsf (p1.yaw) < 5 && fabsf (p1.pitch) < 5 && fabsf (p1.roll) < 5);
}
END_TEST

START_TEST (test_frame_count)
{
  static const int rates[][2] = { { 25, 1 }, { 30, 1 }, { 24, 1 }, { 30000, 1001 } };
  for (guint k = 0; k < G_N_ELEMENTS (rates); k++) {
    g_autoptr (ThSynthTake) take = make_take ("One, two, three.", 1, rates[k][0], rates[k][1]);
    gint64 audio = (gint64) take->n_samples * TH_SECOND / 22050;
    gint64 video = th_frame_time (take->n_frames, rates[k][0], rates[k][1]);
    /* the audio lasts the frames, to half a sample */
    ck_assert_int_le (llabs (audio - video), TH_SECOND / 22050);
    ck_assert_int_eq (llround ((double) take->n_samples / 22050 * rates[k][0] / rates[k][1]),
                      take->n_frames);
    ck_assert_int_eq (th_timing_end (take->timing), video);
    if (rates[k][0] == 25)
      ck_assert_uint_eq (take->n_samples, take->n_frames * 882);
  }
}
END_TEST

START_TEST (test_bad_input)
{
  ThTtsOptions tts = { "xx-no-such-voice", 0, -1, -1 };
  GError *error = NULL;
  ck_assert_ptr_null (th_synth_take_new ("Hello.", &tts, 25, 1, 1, &error));
  ck_assert_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_VOICE);
  g_clear_error (&error);
  tts.voice = NULL;
  ck_assert_ptr_null (th_synth_take_new (" ", &tts, 25, 1, 1, &error));
  ck_assert_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_TEXT);
  g_clear_error (&error);
  ck_assert_ptr_null (th_head_renderer_new (8, 8, &error));
  ck_assert_error_matches (error, TH_RENDER_ERROR, TH_RENDER_ERROR_SIZE);
  g_clear_error (&error);
}
END_TEST

static Suite *
synth_suite (void)
{
  Suite *s = suite_create ("synth");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 300);
  tcase_add_test (tc, test_pixels_follow_opening);
  tcase_add_test (tc, test_truth_opening);
  tcase_add_test (tc, test_determinism);
  tcase_add_test (tc, test_frame_count);
  tcase_add_test (tc, test_bad_input);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (synth_suite)
