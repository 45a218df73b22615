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

/* At the fastest rate espeak-ng marks some phonemes before the end of the one they
 * follow: the segments must still follow one another ("Segment ... overlaps the
 * previous one" was the error of every "Good morning, everyone." at 450 wpm). */
START_TEST (test_fastest_rate)
{
  ThTtsOptions fastest = { "en", 450, -1, -1 };
  g_autofree gint16 *samples = NULL;
  g_autoptr (ThTiming) timing = NULL;
  g_autoptr (GError) error = NULL;
  gsize n;

  ck_assert_msg (th_tts_synthesize (&fastest, "Good morning, everyone.", &samples, &n, &timing,
                                    &error), "%s", error ? error->message : "");
  ck_assert_uint_gt (th_timing_n_segments (timing), 5);
  for (guint i = 1; i < th_timing_n_segments (timing); i++) {
    const ThSegment *a = th_timing_segment (timing, i - 1), *b = th_timing_segment (timing, i);
    ck_assert_int_ge (b->start, a->start + a->duration);
  }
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


/* A pangram per language (tests/fixtures/text/pangrams.tsv): every phoneme
 * espeak-ng speaks maps to the internal set, no language switch "(en)" is a
 * phoneme, and the mouth moves (the frames show several visemes, mostly not
 * the closed rest). */
START_TEST (test_languages)
{
  g_autofree char *path = g_build_filename (g_getenv ("TH_FIXTURES"), "text", "pangrams.tsv", NULL);
  g_autofree char *data = NULL;
  g_auto (GStrv) lines = NULL;
  guint languages = 0;

  ck_assert (g_file_get_contents (path, &data, NULL, NULL));
  lines = g_strsplit (data, "\n", -1);
  for (guint l = 0; lines[l]; l++) {
    g_auto (GStrv) f = g_strsplit (lines[l], "\t", 2);
    ThTtsOptions o = TH_TTS_OPTIONS_INIT;
    g_autoptr (GError) error = NULL;
    g_autoptr (ThTiming) t = NULL;
    g_autofree gint16 *samples = NULL;
    g_autofree guint8 *frames = NULL;
    gboolean seen[TH_N_VISEMES] = { FALSE };
    guint n_visemes = 0, speaking = 0;
    guint64 n_frames;
    gsize n;

    if (lines[l][0] == '#' || !f[0] || !f[1])
      continue;
    o.voice = f[0];
    ck_assert_msg (th_tts_synthesize (&o, f[1], &samples, &n, &t, &error), "%s: %s", f[0],
                   error ? error->message : "");
    for (guint i = 0; i < th_timing_n_segments (t); i++) {
      const ThSegment *seg = th_timing_segment (t, i);
      ThPhoneme ph;
      g_autoptr (GError) e = NULL;
      ck_assert_msg (seg->symbol[0] != '(', "%s: the language switch %s is a phoneme", f[0],
                     seg->symbol);
      ck_assert_msg (th_phoneme_lookup (TH_ALPHABET_ESPEAK, seg->symbol, &ph, &e),
                     "%s: %s", f[0], e->message);
    }
    n_frames = th_frame_count (th_timing_end (t), 25, 1);
    frames = th_timing_sample_frames (t, 25, 1, n_frames);
    for (guint64 i = 0; i < n_frames; i++) {
      ThViseme v = th_phoneme_viseme (frames[i]);
      n_visemes += !seen[v];
      seen[v] = TRUE;
      speaking += frames[i] != TH_PH_SIL;
    }
    ck_assert_msg (n_visemes >= 6, "%s: only %u visemes", f[0], n_visemes);
    ck_assert_msg (speaking * 2 > n_frames, "%s: the mouth rests in %u of %u frames", f[0],
                   (guint) (n_frames - speaking), (guint) n_frames);
    languages++;
  }
  ck_assert_uint_eq (languages, 13);
}
END_TEST

/* espeak-ng takes "en+nonsense" and a bare variant without a word: both are
 * errors here, real variants and languages are not. */
START_TEST (test_voices)
{
  g_autoptr (GError) error = NULL;
  ck_assert (th_tts_voice_exists ("de", NULL));
  ck_assert (th_tts_voice_exists ("en-us+f2", NULL));
  ck_assert (th_tts_voice_exists ("cmn", NULL));
  ck_assert (!th_tts_voice_exists ("en+nonsense", &error));
  ck_assert_msg (strstr (error->message, "variant \"nonsense\""), "%s", error->message);
  g_clear_error (&error);
  ck_assert (!th_tts_voice_exists ("m1", &error));
  g_clear_error (&error);
  ck_assert (!th_tts_voice_exists ("zz", &error));
  ck_assert (!th_tts_voice_exists ("en\" text=\"other", NULL));
  ck_assert (!th_tts_voice_exists ("en+../../x", NULL));
}
END_TEST

START_TEST (test_split_sentences)
{
  g_autoptr (GPtrArray) a = th_tts_split_sentences ("Hello there. How are you? Fine!  ", 1000);
  g_autoptr (GPtrArray) b = th_tts_split_sentences ("天地玄黄。宇宙洪荒。", 1000);
  g_autoptr (GPtrArray) c = th_tts_split_sentences ("one two three four five six seven", 16);
  g_autoptr (GPtrArray) d = th_tts_split_sentences ("3.14 is pi. e.g. this", 1000);

  ck_assert_uint_eq (a->len, 3);
  ck_assert_str_eq (g_ptr_array_index (a, 1), "How are you?");
  ck_assert_uint_eq (b->len, 2);
  ck_assert_str_eq (g_ptr_array_index (b, 1), "宇宙洪荒。");
  /* cut at spaces, nothing lost */
  ck_assert_uint_ge (c->len, 2);
  for (guint i = 0; i < c->len; i++)
    ck_assert_uint_le (strlen (g_ptr_array_index (c, i)), 16);
  ck_assert_str_eq (g_ptr_array_index (c, c->len - 1), "seven");
  /* no cut inside a number */
  ck_assert_str_eq (g_ptr_array_index (d, 0), "3.14 is pi.");
}
END_TEST

/* 200 KB of text in pieces is linear: word texts are found through an index
 * of the characters (a search from the start per word took minutes). One
 * long piece of 20 KB synthesizes with every word's text right. */
START_TEST (test_long_text)
{
  GString *text = g_string_new (NULL);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = NULL;
  g_autofree gint16 *samples = NULL;
  g_autoptr (GPtrArray) pieces = NULL;
  gsize n, total = 0;
  gint64 t0;

  while (text->len < 20000)
    g_string_append (text, "Café au lait, s'il vous plaît. ");
  t0 = g_get_monotonic_time ();
  ck_assert_msg (th_tts_synthesize (NULL, text->str, &samples, &n, &t, &error), "%s",
                 error ? error->message : "");
  ck_assert_uint_gt (t->words->len, 2000);
  ck_assert_str_eq (g_array_index (t->words, ThSegment, 0).symbol, "Café");
  ck_assert_str_eq (g_array_index (t->words, ThSegment, t->words->len - 1).symbol, "plaît");
  g_printerr ("20 KB spoken in %.1f s\n", (g_get_monotonic_time () - t0) / 1e6);
  while (text->len < 200000)
    g_string_append (text, text->str);
  pieces = th_tts_split_sentences (text->str, 2000);
  for (guint i = 0; i < pieces->len; i++)
    total += strlen (g_ptr_array_index (pieces, i)) + 1;
  ck_assert_uint_eq (total, text->len);
  g_string_free (text, TRUE);
}
END_TEST

static Suite *
tts_suite (void)
{
  Suite *s = suite_create ("tts");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_timing_matches_events);
  tcase_add_test (tc, test_options);
  tcase_add_test (tc, test_fastest_rate);
  tcase_add_test (tc, test_errors);
  tcase_add_test (tc, test_threads);
  tcase_add_test (tc, test_languages);
  tcase_add_test (tc, test_voices);
  tcase_add_test (tc, test_split_sentences);
  tcase_add_test (tc, test_long_text);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (tts_suite)
