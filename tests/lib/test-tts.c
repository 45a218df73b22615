/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-tts: the timings are espeak-ng's events to the sample. */
#include <string.h>

#include "th-check.h"
#include "th-tts.h"

static gint64
sample_ns (gint64 sample)
{
  return (sample * TH_SECOND + 22050 / 2) / 22050;
}

START_TEST (test_timing_matches_events)
{
  const char *text = "Hello world, the cat sat on a mat.";
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = NULL;
  g_autofree gint16 *samples = NULL;
  gsize n = 0;
  guint words = 0, starts = 0, matched = 0, phonemes = 0;

  ck_assert_msg (th_tts_synthesize (NULL, text, &samples, &n, &t, &error), "%s",
                 error ? error->message : "");
  ck_assert_uint_eq (th_tts_sample_rate (), 22050);
  ck_assert_uint_eq (t->sample_rate, 22050);
  ck_assert_str_eq (t->text, text);
  ck_assert_int_eq (t->kind, TH_TIMING_PHONEMES);
  ck_assert_int_eq (t->alphabet, TH_ALPHABET_ESPEAK);
  ck_assert_uint_gt (n, 22050);

  /* the segments tile [0, n) exactly */
  ck_assert_int_eq (th_timing_segment (t, 0)->start, 0);
  for (guint i = 0; i + 1 < th_timing_n_segments (t); i++) {
    const ThSegment *a = th_timing_segment (t, i), *b = th_timing_segment (t, i + 1);
    ck_assert_int_eq (a->start + a->duration, b->start);
  }
  ck_assert_int_eq (th_timing_end (t), sample_ns (n));

  /* every phoneme event that lasts starts a segment with its symbol, to the sample */
  for (guint e = 0; e < t->events->len; e++) {
    const ThTimingEvent *ev = &g_array_index (t->events, ThTimingEvent, e);
    if (g_str_equal (ev->type, "word"))
      words++;
    if (!g_str_equal (ev->type, "phoneme") || ev->sample >= (gint64) n)
      continue;
    phonemes++;
    for (guint i = 0; i < th_timing_n_segments (t); i++) {
      const ThSegment *s = th_timing_segment (t, i);
      if (s->start == sample_ns (ev->sample) && g_str_equal (s->symbol, ev->id)) {
        matched++;
        break;
      }
    }
  }
  ck_assert_uint_gt (phonemes, 20);
  ck_assert_uint_ge (matched, phonemes - 2);  /* zero-length events merge */
  for (guint i = 0; i < th_timing_n_segments (t); i++) {
    const ThSegment *s = th_timing_segment (t, i);
    starts += (s->flags & TH_SEGMENT_WORD_START) != 0;
    if (s->symbol[0] == '_')
      ck_assert (s->flags & TH_SEGMENT_PAUSE && s->phoneme == TH_PH_SIL);
  }
  ck_assert_uint_eq (words, 8);
  ck_assert_uint_eq (starts, 8);
  ck_assert_uint_eq (t->words->len, 8);
  ck_assert_str_eq (g_array_index (t->words, ThSegment, 1).symbol, "world");
  /* the first phoneme of "Hello" is h */
  for (guint i = 0; i < th_timing_n_segments (t); i++)
    if (th_timing_segment (t, i)->flags & TH_SEGMENT_WORD_START) {
      ck_assert_int_eq (th_timing_segment (t, i)->phoneme, TH_PH_HH);
      break;
    }
}
END_TEST

START_TEST (test_options)
{
  ThTtsOptions slow = { "en-us+m3", 120, 30, 40 }, fast = { "en-us+m3", 260, 70, 60 };
  g_autofree gint16 *a = NULL, *b = NULL;
  gsize na, nb;
  g_autoptr (GError) error = NULL;

  ck_assert (th_tts_synthesize (&slow, "A quick test of the speech rate.", &a, &na, NULL, &error));
  ck_assert (th_tts_synthesize (&fast, "A quick test of the speech rate.", &b, &nb, NULL, &error));
  ck_assert_uint_gt (na, nb * 3 / 2);
  ck_assert (th_tts_voice_exists ("en", NULL));
}
END_TEST

START_TEST (test_errors)
{
  ThTtsOptions bad_voice = { "xx-no-such-voice", 0, -1, -1 };
  ThTtsOptions bad_rate = { NULL, 5, -1, -1 };
  gint16 *samples = NULL;
  gsize n;
  GError *error = NULL;

  ck_assert (!th_tts_synthesize (&bad_voice, "hello", &samples, &n, NULL, &error));
  ck_assert_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_VOICE);
  ck_assert_ptr_nonnull (strstr (error->message, "xx-no-such-voice"));
  g_clear_error (&error);
  ck_assert (!th_tts_synthesize (NULL, "", &samples, &n, NULL, &error));
  ck_assert_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_TEXT);
  g_clear_error (&error);
  ck_assert (!th_tts_synthesize (NULL, "  \t\n ", &samples, &n, NULL, &error));
  ck_assert_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_TEXT);
  g_clear_error (&error);
  ck_assert (!th_tts_synthesize (&bad_rate, "hello", &samples, &n, NULL, &error));
  ck_assert_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_OPTION);
  g_clear_error (&error);
  ck_assert (!th_tts_voice_exists ("xx-no-such-voice", &error));
  ck_assert_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_VOICE);
  g_clear_error (&error);
  ck_assert_ptr_null (samples);
}
END_TEST

static gpointer
speak_thread (gpointer data)
{
  g_autofree gint16 *s = NULL;
  gsize n;
  return GINT_TO_POINTER (th_tts_synthesize (NULL, data, &s, &n, NULL, NULL));
}

START_TEST (test_threads)
{
  GThread *a = g_thread_new ("a", speak_thread, "The first thread speaks.");
  GThread *b = g_thread_new ("b", speak_thread, "And the second one too.");
  ck_assert (GPOINTER_TO_INT (g_thread_join (a)));
  ck_assert (GPOINTER_TO_INT (g_thread_join (b)));
}
END_TEST

static Suite *
tts_suite (void)
{
  Suite *s = suite_create ("tts");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_timing_matches_events);
  tcase_add_test (tc, test_options);
  tcase_add_test (tc, test_errors);
  tcase_add_test (tc, test_threads);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (tts_suite)
