/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-mfcc, th-dtw and th-align (TTS audio aligned to itself). */
#include <math.h>
#include <string.h>

#include "th-align.h"
#include "th-check.h"
#include "th-dtw.h"
#include "th-mfcc.h"

/* ---- MFCC ---- */

START_TEST (test_fft)
{
  float re[64], im[64];
  /* a cosine of 5 cycles: energy at bins 5 and 59 only */
  for (int i = 0; i < 64; i++) {
    re[i] = cosf (2.f * (float) G_PI * 5 * i / 64);
    im[i] = 0;
  }
  th_fft (re, im, 64);
  for (int k = 0; k < 64; k++) {
    float mag = hypotf (re[k], im[k]);
    if (k == 5 || k == 59)
      ck_assert_float_eq_tol (mag, 32.f, 1e-3f);
    else
      ck_assert_float_eq_tol (mag, 0.f, 1e-3f);
  }
  ck_assert_double_eq_tol (th_mel_to_hz (th_hz_to_mel (1234.0)), 1234.0, 1e-9);
}
END_TEST

static float *
tone (guint rate, double seconds, double f0, double f1, gsize *n)
{
  float *x;
  double phase = 0;
  *n = (gsize) (rate * seconds);
  x = g_new (float, *n);
  for (gsize i = 0; i < *n; i++) {
    double f = f0 + (f1 - f0) * i / *n;
    phase += 2 * G_PI * f / rate;
    x[i] = (float) (0.5 * sin (phase));
  }
  return x;
}

START_TEST (test_mfcc_tone)
{
  ThMfccOptions o;
  gsize n;
  g_autofree float *x = tone (16000, 0.5, 1000, 1000, &n);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThFeatures) f = NULL;

  th_mfcc_options_init (&o);
  f = th_mfcc_compute (&o, x, n, 16000, &error);
  ck_assert_msg (f != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (f->n_frames, 100); /* 0.5 s every 5 ms */
  ck_assert_uint_eq (f->dim, 26);
  ck_assert_double_eq_tol (f->hop_s, 0.005, 1e-9);
  /* a steady tone: level 0 dB in the middle, features constant, deltas 0 */
  for (guint i = 10; i < 90; i++) {
    ck_assert_float_eq_tol (f->energy_db[i], 0.f, 0.1f);
    for (guint d = 0; d < 13; d++)
      ck_assert_float_eq_tol (th_features_frame (f, i)[d], th_features_frame (f, 50)[d], 0.05f);
    for (guint d = 13; d < 26; d++)
      ck_assert_float_eq_tol (th_features_frame (f, i)[d], 0.f, 0.05f);
  }
}
END_TEST

START_TEST (test_mfcc_chirp_rates)
{
  /* the same chirp at two rates gives nearly the same features */
  ThMfccOptions o;
  gsize n1, n2;
  g_autofree float *a = tone (16000, 0.5, 300, 3000, &n1);
  g_autofree float *b = tone (22050, 0.5, 300, 3000, &n2);
  g_autoptr (ThFeatures) fa = NULL;
  g_autoptr (ThFeatures) fb = NULL;
  double diff = 0, norm = 0;

  th_mfcc_options_init (&o);
  o.hop_ms = 10;
  fa = th_mfcc_compute (&o, a, n1, 16000, NULL);
  fb = th_mfcc_compute (&o, b, n2, 22050, NULL);
  ck_assert (fa && fb);
  for (guint i = 5; i < MIN (fa->n_frames, fb->n_frames) - 5; i++)
    for (guint d = 1; d < 13; d++) {
      double x = th_features_frame (fa, i)[d], y = th_features_frame (fb, i)[d];
      diff += (x - y) * (x - y);
      norm += x * x;
    }
  ck_assert_msg (diff < 0.1 * norm, "diff %g norm %g", diff, norm);
  /* the chirp moves: features change from start to end */
  ck_assert (fabsf (th_features_frame (fa, 5)[1] - th_features_frame (fa, 40)[1]) > 0.5f);
}
END_TEST

START_TEST (test_mfcc_errors)
{
  g_autoptr (GError) error = NULL;
  float x[10] = { 0 };
  ck_assert_ptr_null (th_mfcc_compute (NULL, x, 10, 16000, &error));
  ck_assert_error_matches (error, TH_MFCC_ERROR, TH_MFCC_ERROR_SHORT);
  g_clear_error (&error);
  ck_assert_ptr_null (th_mfcc_compute (NULL, x, 10, 100, &error));
  ck_assert_error_matches (error, TH_MFCC_ERROR, TH_MFCC_ERROR_OPTION);
}
END_TEST

/* ---- DTW ---- */

typedef struct { const double *a, *b; } Seq;

static double
seq_dist (guint i, guint j, gpointer data)
{
  const Seq *s = data;
  return fabs (s->a[i] - s->b[j]);
}

/* Brute force: the cheapest path under the step pattern, by recursion. */
static double
brute (const Seq *s, ThDtwStep step, gint i, gint j)
{
  static const int sym[][2] = { { 1, 1 }, { 1, 0 }, { 0, 1 } };
  static const int p1[][2] = { { 1, 1 }, { 1, 2 }, { 2, 1 } };
  const int (*st)[2] = step == TH_DTW_STEP_SYMMETRIC ? sym : p1;
  double best = INFINITY;

  if (i == 0 && j == 0)
    return 2 * seq_dist (0, 0, (gpointer) s);
  for (int k = 0; k < 3; k++) {
    gint oi = i - st[k][0], oj = j - st[k][1];
    double v;
    if (oi < 0 || oj < 0)
      continue;
    v = brute (s, step, oi, oj);
    if (step == TH_DTW_STEP_SYMMETRIC)
      v += (k == 0 ? 2 : 1) * seq_dist (i, j, (gpointer) s);
    else if (k == 0)
      v += 2 * seq_dist (i, j, (gpointer) s);
    else if (k == 1)
      v += 2 * seq_dist (i, j - 1, (gpointer) s) + seq_dist (i, j, (gpointer) s);
    else
      v += 2 * seq_dist (i - 1, j, (gpointer) s) + seq_dist (i, j, (gpointer) s);
    best = MIN (best, v);
  }
  return best;
}

START_TEST (test_dtw_brute)
{
  GRand *r = g_rand_new_with_seed (7);
  for (int round = 0; round < 30; round++) {
    guint n = g_rand_int_range (r, 2, 8), m = g_rand_int_range (r, 2, 8);
    double a[8], b[8];
    Seq s = { a, b };
    for (guint i = 0; i < n; i++) a[i] = g_rand_double (r);
    for (guint j = 0; j < m; j++) b[j] = g_rand_double (r);
    for (int step = 0; step < 2; step++) {
      ThDtwOptions o;
      ThDtwStep st = step == 0 ? TH_DTW_STEP_SYMMETRIC : TH_DTW_STEP_P1;
      g_autoptr (ThDtwPath) p = NULL;
      g_autoptr (GError) error = NULL;
      double want = brute (&s, st, n - 1, m - 1);
      th_dtw_options_init (&o);
      o.step = st;
      p = th_dtw (&o, n, m, seq_dist, &s, &error);
      if (!isfinite (want)) {
        ck_assert_ptr_null (p);
        ck_assert_error_matches (error, TH_DTW_ERROR, TH_DTW_ERROR_NO_PATH);
        continue;
      }
      ck_assert_msg (p != NULL, "%s", error ? error->message : "");
      ck_assert_double_eq_tol (p->cost, want, 1e-5); /* local distances are kept as float */
      /* the path is connected and spans the corners */
      ck_assert_uint_eq (p->i[0], 0);
      ck_assert_uint_eq (p->j[0], 0);
      ck_assert_uint_eq (p->i[p->len - 1], n - 1);
      ck_assert_uint_eq (p->j[p->len - 1], m - 1);
      for (guint k = 1; k < p->len; k++) {
        ck_assert_uint_le (p->i[k] - p->i[k - 1], 1);
        ck_assert_uint_le (p->j[k] - p->j[k - 1], 1);
        ck_assert (p->i[k] + p->j[k] > p->i[k - 1] + p->j[k - 1]);
      }
    }
  }
  g_rand_free (r);
}
END_TEST

START_TEST (test_dtw_known_warp)
{
  /* B is A played at 1.5x the length: the path must follow j = 1.5 i */
  double a[100], b[150];
  Seq s = { a, b };
  ThDtwOptions o;
  g_autoptr (ThDtwPath) p = NULL;
  guint first[100], last[100];

  for (int i = 0; i < 100; i++)
    a[i] = sin (i * 0.15) + 0.3 * sin (i * 0.41);
  for (int j = 0; j < 150; j++)
    b[j] = sin (j / 1.5 * 0.15) + 0.3 * sin (j / 1.5 * 0.41);
  for (int step = 0; step < 3; step++) {
    th_dtw_options_init (&o);
    o.step = (ThDtwStep) step;
    o.band = 0.1;
    o.band_min = 3;
    p = th_dtw (&o, 100, 150, seq_dist, &s, NULL);
    ck_assert (p != NULL);
    th_dtw_path_ranges (p, 100, first, last);
    for (int i = 0; i < 100; i++)
      ck_assert_msg (fabs ((first[i] + last[i]) / 2.0 - 1.5 * i) <= 2.0, "step %d i %d -> %u..%u",
                     step, i, first[i], last[i]);
    g_clear_pointer (&p, th_dtw_path_free);
  }
  /* open begin/end: A inside a longer B */
  {
    double c[200];
    Seq s2 = { a, c };
    for (int j = 0; j < 200; j++)
      c[j] = j >= 40 && j < 140 ? a[j - 40] : 3.0;
    th_dtw_options_init (&o);
    o.open_begin = o.open_end = TRUE;
    p = th_dtw (&o, 100, 200, seq_dist, &s2, NULL);
    ck_assert (p != NULL);
    ck_assert_uint_eq (p->j[0], 40);
    ck_assert_uint_eq (p->j[p->len - 1], 139);
    ck_assert_double_eq_tol (p->cost, 0.0, 1e-9);
  }
  /* no path: slope 1/2..2 cannot warp 10 onto 30 */
  {
    g_autoptr (GError) error = NULL;
    th_dtw_options_init (&o);
    o.step = TH_DTW_STEP_P1;
    ck_assert_ptr_null (th_dtw (&o, 10, 30, seq_dist, &s, &error));
    ck_assert_error_matches (error, TH_DTW_ERROR, TH_DTW_ERROR_NO_PATH);
  }
}
END_TEST

/* ---- alignment ---- */

static float *
to_float (const gint16 *s, gsize n)
{
  float *x = g_new (float, n);
  for (gsize i = 0; i < n; i++)
    x[i] = s[i] / 32768.f;
  return x;
}

START_TEST (test_align_tts_rates)
{
  const char *text = "The quick brown fox jumps over the lazy dog near the river bank.";
  ThTtsOptions slow = TH_TTS_OPTIONS_INIT;
  ThAlignOptions o;
  g_autofree gint16 *s = NULL;
  g_autofree float *x = NULL;
  gsize n;
  g_autoptr (ThTiming) truth = NULL;
  g_autoptr (ThTiming) hyp = NULL;
  g_autoptr (GError) error = NULL;
  g_autoptr (GArray) pe = g_array_new (FALSE, FALSE, sizeof (double));
  g_autoptr (GArray) we = g_array_new (FALSE, FALSE, sizeof (double));
  double med, p90;
  g_autofree char *json = NULL;

  slow.rate = 140;
  slow.pitch = 35;
  ck_assert (th_tts_synthesize (&slow, text, &s, &n, &truth, &error));
  x = to_float (s, n);
  th_align_options_init (&o);
  o.tts.rate = 200;
  hyp = th_align (&o, x, n, th_tts_sample_rate (), text, NULL, &error);
  ck_assert_msg (hyp != NULL, "%s", error ? error->message : "");
  ck_assert_int_eq (hyp->kind, TH_TIMING_PHONEMES);
  ck_assert_int_eq (hyp->alphabet, TH_ALPHABET_ESPEAK);
  ck_assert_uint_eq (hyp->words->len, 13);
  /* covers the recording */
  ck_assert_int_eq (th_timing_segment (hyp, 0)->start, 0);
  ck_assert_int_le (llabs (th_timing_end (hyp) - (gint64) n * TH_SECOND / 22050), TH_SECOND / 1000);
  ck_assert_uint_gt (th_align_phoneme_errors (hyp, truth, pe), 40);
  ck_assert_uint_eq (th_align_word_errors (hyp, truth, we), 26);
  med = th_align_quantile ((double *) pe->data, pe->len, 0.5);
  p90 = th_align_quantile ((double *) pe->data, pe->len, 0.9);
  ck_assert_msg (med <= 20 && p90 <= 50, "phoneme boundaries: median %.1f ms, p90 %.1f ms", med, p90);
  /* writable */
  json = th_timing_to_json (hyp);
  ck_assert (json && strstr (json, "quick"));
}
END_TEST

START_TEST (test_align_words_given)
{
  /* the word level of the slow synthesis given: each word inside its own interval */
  const char *text = "bin blue at f two now";
  ThTtsOptions slow = TH_TTS_OPTIONS_INIT;
  g_autofree gint16 *s = NULL;
  g_autofree float *x = NULL;
  gsize n;
  g_autoptr (ThTiming) truth = NULL;
  g_autoptr (ThTiming) words = th_timing_new (TH_TIMING_WORDS, TH_ALPHABET_INTERNAL);
  g_autoptr (ThTiming) hyp = NULL;
  g_autoptr (GError) error = NULL;
  g_autoptr (GArray) we = g_array_new (FALSE, FALSE, sizeof (double));

  slow.rate = 130;
  ck_assert (th_tts_synthesize (&slow, text, &s, &n, &truth, &error));
  x = to_float (s, n);
  for (guint w = 0; w < truth->words->len; w++) {
    const ThSegment *ws = &g_array_index (truth->words, ThSegment, w);
    ck_assert (th_timing_append (words, ws->start, ws->duration, ws->symbol, 0, NULL));
  }
  hyp = th_align (NULL, x, n, th_tts_sample_rate (), NULL, words, &error);
  ck_assert_msg (hyp != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (th_align_word_errors (hyp, truth, we), 12);
  for (guint k = 0; k < we->len; k++)
    ck_assert_double_le (g_array_index (we, double, k), 1.0); /* exactly the given words */
}
END_TEST

START_TEST (test_align_phonemes_given)
{
  g_autoptr (ThTiming) ph = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_ARPABET);
  g_autoptr (ThTiming) hyp = NULL;
  float x[1600] = { 0 };

  ck_assert (th_timing_append (ph, 0, TH_SECOND / 20, "sil", TH_SEGMENT_PAUSE, NULL));
  ck_assert (th_timing_append (ph, TH_SECOND / 20, TH_SECOND / 20, "AA1", 0, NULL));
  hyp = th_align (NULL, x, 1600, 16000, NULL, ph, NULL);
  ck_assert (hyp != NULL);
  ck_assert_uint_eq (th_timing_n_segments (hyp), 2);
  ck_assert_str_eq (th_timing_segment (hyp, 1)->symbol, "AA1");
  ck_assert_int_eq (th_timing_segment (hyp, 1)->phoneme, TH_PH_AA);
}
END_TEST

START_TEST (test_align_errors)
{
  g_autoptr (GError) error = NULL;
  g_autofree gint16 *s = NULL;
  g_autofree float *x = NULL;
  gsize n;
  float silence[16000] = { 0 };

  ck_assert (th_tts_synthesize (NULL, "hello", &s, &n, NULL, NULL));
  x = to_float (s, n);
  /* empty transcript */
  ck_assert_ptr_null (th_align (NULL, x, n, 22050, "  ", NULL, &error));
  ck_assert_error_matches (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TRANSCRIPT);
  g_clear_error (&error);
  ck_assert_ptr_null (th_align (NULL, x, n, 22050, NULL, NULL, &error));
  ck_assert_error_matches (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TRANSCRIPT);
  g_clear_error (&error);
  /* no audio */
  ck_assert_ptr_null (th_align (NULL, x, 10, 22050, "hello", NULL, &error));
  ck_assert_error_matches (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_AUDIO);
  g_clear_error (&error);
  /* silence only */
  ck_assert_ptr_null (th_align (NULL, silence, 16000, 16000, "hello", NULL, &error));
  ck_assert_error_matches (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_AUDIO);
  g_clear_error (&error);
  /* the audio of "hello" cannot hold a long sentence */
  ck_assert_ptr_null (th_align (NULL, x, n, 22050,
                                "this sentence is very much longer than one short word of "
                                "greeting could ever be, even spoken very fast", NULL, &error));
  ck_assert_error_matches (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TOO_SHORT);
  ck_assert (strstr (error->message, "too short") != NULL);
}
END_TEST

/* Words without a recording: each word's phonemes inside its interval, the
 * words' starts kept; a word stretched at most TH_ALIGN_MAX_STRETCH times, the
 * rest of a long interval (a word mark lasting up to the next one) a pause. */
START_TEST (test_spread_words)
{
  g_autoptr (ThTiming) marks = th_timing_new (TH_TIMING_VISEMES, TH_ALPHABET_AUTO);
  g_autoptr (ThTiming) empty = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_AUTO);
  g_autoptr (ThTiming) words = NULL, ph = NULL, spoken = NULL;
  g_autoptr (GError) error = NULL;
  g_autofree gint16 *s = NULL;
  gint64 s0 = -1, e0 = 0, end_hello = 0, end_world = 0;
  ThAlignOptions bad;
  gsize n;

  /* Polly-like word marks: a word level, no segments */
  ck_assert (th_timing_append_word (marks, TH_SECOND / 2, TH_SECOND / 2, "hello", NULL));
  ck_assert (th_timing_append_word (marks, 2 * TH_SECOND, 3 * TH_SECOND, "world", NULL));
  ck_assert_ptr_null (th_align_given_words (empty, &error));
  ck_assert_ptr_null (error);
  words = th_align_given_words (marks, &error);
  ck_assert_ptr_nonnull (words);
  ck_assert_int_eq (words->kind, TH_TIMING_WORDS);
  ck_assert_uint_eq (th_timing_n_segments (words), 2);
  ph = th_align_spread_words (NULL, words, &error);
  ck_assert_msg (ph != NULL, "%s", error ? error->message : "");
  ck_assert_int_eq (ph->alphabet, TH_ALPHABET_ESPEAK);
  ck_assert_int_eq (th_timing_end (ph), 5 * TH_SECOND);
  ck_assert_uint_eq (ph->words->len, 2);
  ck_assert_int_eq (g_array_index (ph->words, ThSegment, 0).start, TH_SECOND / 2);
  ck_assert_int_eq (g_array_index (ph->words, ThSegment, 1).start, 2 * TH_SECOND);
  for (guint i = 0; i < th_timing_n_segments (ph); i++) {
    const ThSegment *seg = th_timing_segment (ph, i);
    gint64 e = seg->start + seg->duration;
    if (seg->flags & TH_SEGMENT_PAUSE)
      continue;
    ck_assert_msg ((seg->start >= TH_SECOND / 2 && e <= TH_SECOND)
                   || (seg->start >= 2 * TH_SECOND && e <= 5 * TH_SECOND),
                   "\"%s\" at %.3f s is outside the words", seg->symbol, seg->start / 1e9);
    if (seg->start < TH_SECOND)
      end_hello = MAX (end_hello, e);
    else
      end_world = MAX (end_world, e);
  }
  /* "hello" fills its half second; "world" lasts at most twice as long as spoken */
  ck_assert_int_eq (end_hello, TH_SECOND);
  ck_assert (th_tts_synthesize (NULL, "world", &s, &n, &spoken, NULL));
  for (guint i = 0; i < th_timing_n_segments (spoken); i++) {
    const ThSegment *seg = th_timing_segment (spoken, i);
    if (seg->flags & TH_SEGMENT_PAUSE)
      continue;
    if (s0 < 0)
      s0 = seg->start;
    e0 = seg->start + seg->duration;
  }
  ck_assert_msg (end_world > 2 * TH_SECOND + (e0 - s0)
                 && end_world <= 2 * TH_SECOND + TH_ALIGN_MAX_STRETCH * (e0 - s0) + TH_SECOND / 100,
                 "world ends at %.3f s (spoken in %.3f s)", end_world / 1e9, (e0 - s0) / 1e9);
  /* a voice espeak-ng does not have: the error, with the word */
  th_align_options_init (&bad);
  bad.tts.voice = "no-such-voice";
  g_clear_pointer (&ph, th_timing_free);
  ph = th_align_spread_words (&bad, words, &error);
  ck_assert_ptr_null (ph);
  ck_assert_error_matches (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_FAILED);
  ck_assert (strstr (error->message, "hello") != NULL);
}
END_TEST

static Suite *
align_suite (void)
{
  Suite *s = suite_create ("align");
  TCase *t = tcase_create ("mfcc");
  tcase_add_test (t, test_fft);
  tcase_add_test (t, test_mfcc_tone);
  tcase_add_test (t, test_mfcc_chirp_rates);
  tcase_add_test (t, test_mfcc_errors);
  suite_add_tcase (s, t);
  t = tcase_create ("dtw");
  tcase_add_test (t, test_dtw_brute);
  tcase_add_test (t, test_dtw_known_warp);
  suite_add_tcase (s, t);
  t = tcase_create ("align");
  tcase_add_test (t, test_align_tts_rates);
  tcase_add_test (t, test_align_words_given);
  tcase_add_test (t, test_align_phonemes_given);
  tcase_add_test (t, test_align_errors);
  tcase_add_test (t, test_spread_words);
  suite_add_tcase (s, t);
  return s;
}

TH_CHECK_MAIN (align_suite)
