/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-av-offset: the A/V offset estimate follows known shifts, on made-up
 * syllables and on real speech (espeak-ng with the synthetic speaker's
 * articulation); pooling; bad input. */
#include <gio/gio.h>
#include <math.h>
#include <string.h>

#include "th-av-offset.h"
#include "th-check.h"
#include "th-coarticulation.h"
#include "th-tts.h"

#define RATE 16000

/* Syllables: a smooth opening bump every 150-350 ms (seeded), and noise whose
 * amplitude follows the same bumps DELAY_S later (the audio late: video early). */
static void
make_clip (guint n_frames, int fps_n, int fps_d, double delay_s, guint32 seed, float **opening,
           float **audio, gsize *n_samples)
{
  double T = (double) fps_d / fps_n, dur = n_frames * T;
  g_autoptr (GRand) rand = g_rand_new_with_seed (seed);
  g_autoptr (GArray) centres = g_array_new (FALSE, FALSE, sizeof (double));
  for (double t = 0.2; t < dur - 0.2; t += g_rand_double_range (rand, 0.15, 0.35))
    g_array_append_val (centres, t);
#define BUMPS(t, out) \
  do { \
    out = 0.0; \
    for (guint c = 0; c < centres->len; c++) { \
      double x = ((t) - g_array_index (centres, double, c)) / 0.06; \
      out += exp (-0.5 * x * x); \
    } \
  } while (0)
  *opening = g_new (float, n_frames);
  for (guint k = 0; k < n_frames; k++) {
    double v;
    BUMPS ((k + 0.5) * T, v);
    (*opening)[k] = (float) (4.0 * v + g_rand_double_range (rand, -0.2, 0.2));
  }
  *n_samples = (gsize) (dur * RATE);
  *audio = g_new (float, *n_samples);
  for (gsize i = 0; i < *n_samples; i++) {
    double v;
    BUMPS ((double) i / RATE - delay_s, v);
    (*audio)[i] = (float) ((0.01 + 0.5 * v) * g_rand_double_range (rand, -1, 1));
  }
#undef BUMPS
}

START_TEST (test_known_shift)
{
  static const double delays_ms[] = { -120, -55, -17, 0, 13, 40, 90 };
  static const int rates[][2] = { { 25, 1 }, { 30000, 1001 } };
  for (guint r = 0; r < G_N_ELEMENTS (rates); r++)
    for (guint d = 0; d < G_N_ELEMENTS (delays_ms); d++) {
      g_autofree float *opening = NULL, *audio = NULL;
      gsize n = 0;
      ThAvOffset off;
      g_autoptr (GError) error = NULL;
      make_clip (300, rates[r][0], rates[r][1], delays_ms[d] / 1000.0, 7 + d, &opening, &audio, &n);
      ck_assert (th_av_offset_estimate (opening, 300, rates[r][0], rates[r][1], audio, n, RATE,
                                        0.0, NULL, &off, &error));
      /* the audio late by D: the video leads, offset -D */
      ck_assert_msg (fabs (off.offset_s * 1000.0 + delays_ms[d]) <= 4.0,
                     "%d/%d fps, audio %+.0f ms late: offset %+.1f ms", rates[r][0], rates[r][1],
                     delays_ms[d], off.offset_s * 1000.0);
      ck_assert_double_gt (off.peak, 0.8);
      ck_assert_double_lt (off.second, off.peak);
      ck_assert_uint_eq (off.n_lags, 801);
      th_av_offset_clear (&off);
    }
}
END_TEST

/* AUDIO_START_S places the audio on the video's clock: starting it 60 ms late is
 * the same as 60 ms of silence before it. */
START_TEST (test_audio_start)
{
  g_autofree float *opening = NULL, *audio = NULL, *padded = NULL;
  gsize n = 0, pad = (gsize) (0.060 * RATE);
  ThAvOffset a, b;
  make_clip (250, 25, 1, 0.0, 3, &opening, &audio, &n);
  padded = g_new0 (float, n + pad);
  memcpy (padded + pad, audio, n * sizeof (float));
  ck_assert (th_av_offset_estimate (opening, 250, 25, 1, audio, n, RATE, 0.060, NULL, &a, NULL));
  ck_assert (th_av_offset_estimate (opening, 250, 25, 1, padded, n + pad, RATE, 0.0, NULL, &b, NULL));
  ck_assert_double_eq_tol (a.offset_s, -0.060, 0.004);
  ck_assert_double_eq_tol (a.offset_s, b.offset_s, 1e-9);
  th_av_offset_clear (&a);
  th_av_offset_clear (&b);
}
END_TEST

/* Real speech in sync by construction: espeak-ng's audio and the synthetic
 * speaker's lip opening from the same phoneme timing. Whatever lag the estimator
 * has of its own, a known shift of the audio moves the estimate by that shift. */
START_TEST (test_real_speech_follows_shift)
{
  ThTtsOptions opts = TH_TTS_OPTIONS_INIT;
  g_autofree gint16 *speech = NULL;
  g_autoptr (ThTiming) timing = NULL;
  g_autoptr (GError) error = NULL;
  g_autofree ThArticulators *art = NULL;
  g_autofree float *opening = NULL, *audio = NULL;
  gsize n_speech = 0, n_audio;
  guint64 n_frames;
  double base = 0.0;
  static const double shifts_ms[] = { 0, -80, -40, 40, 80, 120 };

  opts.voice = "en-us+m3";
  ck_assert_msg (th_tts_synthesize (&opts, "Peter Piper picked a peck of pickled peppers. "
                                    "My mother made me a map of the moon, maybe by the bay.",
                                    &speech, &n_speech, &timing, &error),
                 "%s", error ? error->message : "");
  n_frames = th_frame_count (th_timing_end (timing), 25, 1);
  art = th_coarticulate_frames (timing, 25, 1, n_frames);
  opening = g_new (float, n_frames);
  for (guint64 k = 0; k < n_frames; k++)
    opening[k] = art[k].v[TH_ART_LIP_OPEN] + 0.5f * art[k].v[TH_ART_JAW];
  /* 22050 Hz to 16 kHz by linear interpolation: enough for an envelope */
  n_audio = (gsize) ((double) n_speech * RATE / th_tts_sample_rate ());
  audio = g_new (float, n_audio);
  for (gsize i = 0; i < n_audio; i++) {
    double x = (double) i * th_tts_sample_rate () / RATE;
    gsize j = MIN ((gsize) x, n_speech - 2);
    double f = x - j;
    audio[i] = (float) (((1 - f) * speech[j] + f * speech[j + 1]) / 32768.0);
  }
  for (guint s = 0; s < G_N_ELEMENTS (shifts_ms); s++) {
    ThAvOffset off;
    ck_assert (th_av_offset_estimate (opening, (guint) n_frames, 25, 1, audio, n_audio, RATE,
                                      shifts_ms[s] / 1000.0, NULL, &off, &error));
    if (s == 0) {
      base = off.offset_s;
      /* the model's lips stay open while a vowel's sound decays: its own lag is
       * 62 ms (1.5 frames); more than two frames would be a timing error */
      ck_assert_msg (base >= -0.040 && base <= 0.080, "own lag %+.0f ms", base * 1000.0);
      ck_assert_double_gt (off.peak, 0.4);
    } else {
      double moved = (off.offset_s - base) * 1000.0;
      ck_assert_msg (fabs (moved + shifts_ms[s]) <= 12.0, "audio %+.0f ms late moved it %+.1f ms",
                     shifts_ms[s], moved);
    }
    th_av_offset_clear (&off);
  }
}
END_TEST

START_TEST (test_pool)
{
  ThAvOffset pooled = { 0 }, other_rate;
  g_autoptr (GError) error = NULL;
  for (guint c = 0; c < 3; c++) {
    g_autofree float *opening = NULL, *audio = NULL;
    gsize n = 0;
    ThAvOffset off;
    /* 3 s clips: each alone may be off, together they show the 30 ms */
    make_clip (75, 25, 1, -0.030, 100 + c, &opening, &audio, &n);
    ck_assert (th_av_offset_estimate (opening, 75, 25, 1, audio, n, RATE, 0.0, NULL, &off, NULL));
    ck_assert (th_av_offset_pool (&pooled, &off, &error));
    th_av_offset_clear (&off);
  }
  ck_assert_uint_eq (pooled.n_clips, 3);
  ck_assert_double_eq_tol (pooled.offset_s, 0.030, 0.005);
  {
    g_autofree float *opening = NULL, *audio = NULL;
    gsize n = 0;
    make_clip (90, 30, 1, 0.0, 5, &opening, &audio, &n);
    ck_assert (th_av_offset_estimate (opening, 90, 30, 1, audio, n, RATE, 0.0, NULL, &other_rate,
                                      NULL));
  }
  ck_assert (!th_av_offset_pool (&pooled, &other_rate, &error));
  ck_assert (g_error_matches (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA));
  ck_assert_uint_eq (pooled.n_clips, 3);
  th_av_offset_clear (&other_rate);
  th_av_offset_clear (&pooled);
}
END_TEST

START_TEST (test_bad_input)
{
  g_autofree float *opening = NULL, *audio = NULL;
  float flat[200], silent[RATE];
  gsize n = 0;
  ThAvOffset off;
  ThAvOffsetParams params;
  GError *error = NULL;

  make_clip (200, 25, 1, 0.0, 9, &opening, &audio, &n);
  /* too short for the lag range: 7 frames, or 16 frames against +-0.4 s */
  ck_assert (!th_av_offset_estimate (opening, 7, 25, 1, audio, n, RATE, 0, NULL, &off, &error));
  ck_assert (g_error_matches (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA));
  g_clear_error (&error);
  ck_assert (!th_av_offset_estimate (opening, 16, 25, 1, audio, n, RATE, 0, NULL, &off, &error));
  g_clear_error (&error);
  /* a mouth that does not move, audio that is silent */
  for (int i = 0; i < 200; i++)
    flat[i] = 2.0f;
  memset (silent, 0, sizeof silent);
  ck_assert (!th_av_offset_estimate (flat, 200, 25, 1, audio, n, RATE, 0, NULL, &off, &error));
  ck_assert_ptr_nonnull (strstr (error->message, "does not change"));
  g_clear_error (&error);
  ck_assert (!th_av_offset_estimate (opening, 200, 25, 1, silent, RATE, RATE, 0, NULL, &off, &error));
  ck_assert_ptr_nonnull (strstr (error->message, "silent"));
  g_clear_error (&error);
  /* bad rates and lags */
  ck_assert (!th_av_offset_estimate (opening, 200, 0, 1, audio, n, RATE, 0, NULL, &off, &error));
  ck_assert (g_error_matches (error, G_IO_ERROR, G_IO_ERROR_INVALID_ARGUMENT));
  g_clear_error (&error);
  th_av_offset_params_init (&params);
  params.step_s = 0;
  ck_assert (!th_av_offset_estimate (opening, 200, 25, 1, audio, n, RATE, 0, &params, &off, &error));
  g_clear_error (&error);
  ck_assert_ptr_null (off.curve);
}
END_TEST

static Suite *
av_offset_suite (void)
{
  Suite *s = suite_create ("av-offset");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_known_shift);
  tcase_add_test (tc, test_audio_start);
  tcase_add_test (tc, test_real_speech_follows_shift);
  tcase_add_test (tc, test_pool);
  tcase_add_test (tc, test_bad_input);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (av_offset_suite)
