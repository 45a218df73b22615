/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* test-timing-vendors.c: the readers of cloud TTS timings (Azure Speech events,
 * ElevenLabs character alignment, Google Cloud TTS timepoints) on fixtures written
 * after the vendors' published examples, their auto-detection, malformed input,
 * and (with espeak-ng) word timings of each aligned inside the words to phonemes. */
#include <check.h>
#include <glib.h>
#include <string.h>

#include "th-check.h"
#include "th-timing.h"
#ifdef TH_HAVE_ALIGN
#include "th-align.h"
#include "th-tts.h"
#endif

#define MS (TH_SECOND / 1000)

static char *
fixture_path (const char *rel)
{
  const char *fixtures = g_getenv ("TH_FIXTURES");
  return g_build_filename (fixtures ? fixtures : "tests/fixtures", rel, NULL);
}

/* Every invariant a reader's result must hold. */
static void
assert_valid (const ThTiming *t)
{
  const GArray *arrays[] = { t->segments, t->words };

  for (guint a = 0; a < G_N_ELEMENTS (arrays); a++) {
    gint64 prev_end = 0;
    for (guint i = 0; i < arrays[a]->len; i++) {
      const ThSegment *seg = &g_array_index (arrays[a], ThSegment, i);
      ck_assert_int_ge (seg->start, prev_end);
      ck_assert_int_gt (seg->duration, 0);
      ck_assert (g_utf8_validate (seg->symbol, -1, NULL));
      prev_end = seg->start + seg->duration;
    }
  }
}

/* The fixture REL read with FORMAT (NULL: detected; it must detect WANT). */
static ThTiming *
read_fixture (const char *rel, const char *format, const char *want)
{
  g_autofree char *path = fixture_path (rel);
  g_autoptr (GError) error = NULL;
  g_autofree char *data = NULL;
  const ThTimingReader *const *readers = th_timing_readers ();
  const ThTimingReader *best = NULL;
  int best_score = 0;
  gsize len;
  ThTiming *t;

  ck_assert (g_file_get_contents (path, &data, &len, NULL));
  for (guint i = 0; readers[i]; i++) {
    int score = readers[i]->probe (data, len);
    if (score > best_score) {
      best = readers[i];
      best_score = score;
    }
  }
  ck_assert_msg (best && strcmp (best->name, want) == 0, "%s probes as %s", rel,
                 best ? best->name : "nothing");
  t = th_timing_read_file (path, format, &error);
  ck_assert_msg (t != NULL, "%s: %s", rel, error ? error->message : "");
  assert_valid (t);
  return t;
}

/* Segment I of ARRAY is SYMBOL from START_MS to END_MS, to the ns. */
static void
assert_seg (const GArray *array, guint i, double start_ms, double end_ms, const char *symbol)
{
  const ThSegment *seg;

  ck_assert_uint_lt (i, array->len);
  seg = &g_array_index (array, ThSegment, i);
  ck_assert_str_eq (seg->symbol, symbol);
  ck_assert_int_eq (seg->start, (gint64) (start_ms * 1e6 + 0.5));
  ck_assert_int_eq (seg->start + seg->duration, (gint64) (end_ms * 1e6 + 0.5));
}

static void
assert_fails (const char *format, const char *text, ThTimingError code)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = th_timing_read_data (text, strlen (text), format, NULL, &error);

  ck_assert_msg (t == NULL, "%s accepted: %s", format, text);
  ck_assert_msg (error->domain == TH_TIMING_ERROR && error->code == (int) code,
                 "%s: %s: error %d (%s), expected %d", format, text, error->code,
                 error->message, code);
  /* a message a user can act on: it says what and where */
  ck_assert_uint_gt (strlen (error->message), 10);
}

/* ---- Azure -------------------------------------------------------------- */

START_TEST (test_azure_sdk_events)
{
  g_autoptr (ThTiming) t = read_fixture ("formats/azure/rainbow-sdk-events.json", NULL, "azure");
  const ThSegment *seg;

  ck_assert_int_eq (t->kind, TH_TIMING_VISEMES);
  ck_assert_int_eq (t->alphabet, TH_ALPHABET_AZURE_VISEME);
  /* 22 visemes; of the two at 150 ms (1 and 13) the first lasts no time; the last
   * (0) lasts 100 ms */
  ck_assert_uint_eq (t->segments->len, 21);
  assert_seg (t->segments, 0, 50, 100, "0");
  seg = &g_array_index (t->segments, ThSegment, 0);
  ck_assert_int_eq (seg->phoneme, TH_PH_SIL);
  ck_assert (seg->flags & TH_SEGMENT_PAUSE);
  assert_seg (t->segments, 1, 100, 150, "19");
  ck_assert_int_eq (g_array_index (t->segments, ThSegment, 1).phoneme, TH_PH_T);
  assert_seg (t->segments, 2, 150, 237.5, "13");
  ck_assert_int_eq (g_array_index (t->segments, ThSegment, 2).phoneme, TH_PH_R);
  ck_assert_int_eq (g_array_index (t->segments, ThSegment, 5).phoneme, TH_PH_P);
  assert_seg (t->segments, 20, 1562.5, 1662.5, "0");
  /* the words with their durations, punctuation boundaries skipped */
  ck_assert_uint_eq (t->words->len, 5);
  assert_seg (t->words, 0, 50, 150, "The");
  assert_seg (t->words, 1, 150, 550, "rainbow");
  assert_seg (t->words, 2, 550, 762.5, "has");
  assert_seg (t->words, 4, 1100, 1562.5, "colors");
  /* the first viseme in each word starts it */
  ck_assert (g_array_index (t->segments, ThSegment, 1).flags & TH_SEGMENT_WORD_START);
  ck_assert (g_array_index (t->segments, ThSegment, 2).flags & TH_SEGMENT_WORD_START);
  ck_assert (!(g_array_index (t->segments, ThSegment, 3).flags & TH_SEGMENT_WORD_START));
}
END_TEST

START_TEST (test_azure_js_lines_and_timespans)
{
  g_autoptr (ThTiming) js = read_fixture ("formats/azure/hello-js-events.jsonl", NULL, "azure");
  g_autoptr (ThTiming) words = read_fixture ("formats/azure/hello-words-timespan.json", "azure",
                                             "azure");

  ck_assert_int_eq (js->kind, TH_TIMING_VISEMES);
  ck_assert_uint_eq (js->segments->len, 10);
  assert_seg (js->segments, 1, 100, 162.5, "12");
  ck_assert_int_eq (g_array_index (js->segments, ThSegment, 1).phoneme, TH_PH_HH);
  assert_seg (js->words, 0, 50, 412.5, "Hello");
  assert_seg (js->words, 1, 462.5, 912.5, "world");
  /* word boundaries only: a word timing, as GRID's, and the sentence as text */
  ck_assert_int_eq (words->kind, TH_TIMING_WORDS);
  ck_assert_uint_eq (words->segments->len, 2);
  assert_seg (words->segments, 0, 50, 412.5, "Hello");
  assert_seg (words->segments, 1, 462.5, 912.5, "world");
  ck_assert_int_eq (g_array_index (words->segments, ThSegment, 0).phoneme, TH_PH_AX);
  ck_assert (g_array_index (words->segments, ThSegment, 0).flags & TH_SEGMENT_WORD_START);
  ck_assert_uint_eq (words->words->len, 2);
  ck_assert_str_eq (words->text, "Hello, world.");
}
END_TEST

START_TEST (test_azure_malformed)
{
  static const struct {
    const char *text;
    ThTimingError code;
  } cases[] = {
    { "[{\"AudioOffset\": \"abc\", \"VisemeId\": 1}]", TH_TIMING_ERROR_PARSE },
    { "[{\"VisemeId\": 1}]", TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 1.5, \"VisemeId\": 1}]", TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": -10, \"VisemeId\": 1}]", TH_TIMING_ERROR_VALUE },
    { "[{\"AudioOffset\": 99999999999999999, \"VisemeId\": 1}]", TH_TIMING_ERROR_VALUE },
    { "[{\"AudioOffset\": 0, \"VisemeId\": 22}]", TH_TIMING_ERROR_VALUE },
    { "[{\"AudioOffset\": 0, \"VisemeId\": \"p\"}]", TH_TIMING_ERROR_VALUE },
    { "[{\"AudioOffset\": 5000, \"VisemeId\": 1}, {\"AudioOffset\": 100, \"VisemeId\": 2}]",
      TH_TIMING_ERROR_VALUE },
    { "[{\"AudioOffset\": 0}]", TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 0, \"Text\": 5}]", TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 0, \"Text\": \"a\", \"Duration\": \"soon\"}]", TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 0, \"Text\": \"a\", \"Duration\": \"00:61:00\"}]",
      TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 0, \"Text\": \"a\", \"Duration\": [1]}]", TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 0, \"Text\": \"a\", \"BoundaryType\": \"Paragraph\"}]",
      TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 0, \"Text\": \"\xff\"}]", TH_TIMING_ERROR_ENCODING },
    { "[5]", TH_TIMING_ERROR_PARSE },
    { "[{\"AudioOffset\": 0, \"VisemeId\": 1}", TH_TIMING_ERROR_PARSE },
    { "{\"AudioOffset\": 0, \"VisemeId\": 1}\n{\"AudioOffset\": 1", TH_TIMING_ERROR_PARSE },
    { "[]", TH_TIMING_ERROR_PARSE },
    { "", TH_TIMING_ERROR_PARSE },
  };
  const char *bad = "[{\"AudioOffset\": 0, \"VisemeId\": 1},\n"
                    " {\"AudioOffset\": 10, \"VisemeId\": 40}]";
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = NULL;

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++)
    assert_fails ("azure", cases[i].text, cases[i].code);
  /* the message names the event */
  t = th_timing_read_data (bad, strlen (bad), "azure", NULL, &error);
  ck_assert_ptr_null (t);
  ck_assert_msg (strstr (error->message, "Event 2") && strstr (error->message, "VisemeId"),
                 "%s", error->message);
}
END_TEST

/* ---- ElevenLabs --------------------------------------------------------- */

START_TEST (test_elevenlabs_alignment)
{
  g_autoptr (ThTiming) t = read_fixture ("formats/elevenlabs/hello-world-with-timestamps.json",
                                         NULL, "elevenlabs");
  g_autoptr (ThTiming) cats = read_fixture ("formats/elevenlabs/two-cats-normalized.json",
                                            "elevenlabs", "elevenlabs");

  ck_assert_int_eq (t->kind, TH_TIMING_WORDS);
  /* the normalized alignment, punctuation not part of the words */
  ck_assert_uint_eq (t->segments->len, 2);
  assert_seg (t->segments, 0, 23, 313, "Hello");
  assert_seg (t->segments, 1, 418, 708, "world");
  ck_assert_int_eq (g_array_index (t->segments, ThSegment, 0).phoneme, TH_PH_AX);
  ck_assert (g_array_index (t->segments, ThSegment, 1).flags & TH_SEGMENT_WORD_START);
  ck_assert_uint_eq (t->words->len, 2);
  ck_assert_str_eq (t->text, "Hello, world.");
  /* "2" is spoken "two": the normalized text is what the words are */
  ck_assert_uint_eq (cats->segments->len, 4);
  assert_seg (cats->segments, 2, 410, 740, "two");
  assert_seg (cats->segments, 3, 790, 1090, "cats");
  ck_assert_str_eq (cats->text, "I have two cats");
}
END_TEST

START_TEST (test_elevenlabs_malformed)
{
  static const struct {
    const char *text;
    ThTimingError code;
  } cases[] = {
    { "{\"audio_base64\": \"\"}", TH_TIMING_ERROR_PARSE },
    { "{\"alignment\": {\"characters\": [\"a\"], \"character_start_times_seconds\": [0]}}",
      TH_TIMING_ERROR_PARSE },
    { "{\"alignment\": {\"characters\": [\"a\", \"b\"], \"character_start_times_seconds\": [0],"
      " \"character_end_times_seconds\": [0.1]}}", TH_TIMING_ERROR_PARSE },
    { "{\"alignment\": {\"characters\": [\"a\"], \"character_start_times_seconds\": [\"x\"],"
      " \"character_end_times_seconds\": [0.1]}}", TH_TIMING_ERROR_PARSE },
    { "{\"alignment\": {\"characters\": [7], \"character_start_times_seconds\": [0],"
      " \"character_end_times_seconds\": [0.1]}}", TH_TIMING_ERROR_PARSE },
    { "{\"alignment\": {\"characters\": [\"a\"], \"character_start_times_seconds\": [0.5],"
      " \"character_end_times_seconds\": [0.1]}}", TH_TIMING_ERROR_VALUE },
    { "{\"alignment\": {\"characters\": [\"a\"], \"character_start_times_seconds\": [-1],"
      " \"character_end_times_seconds\": [0.1]}}", TH_TIMING_ERROR_VALUE },
    { "{\"alignment\": {\"characters\": [\"a\"], \"character_start_times_seconds\": [0],"
      " \"character_end_times_seconds\": [1e300]}}", TH_TIMING_ERROR_VALUE },
    { "{\"alignment\": {\"characters\": [\"a\", \" \", \"b\"],"
      " \"character_start_times_seconds\": [0.5, 0.6, 0.1],"
      " \"character_end_times_seconds\": [0.6, 0.7, 0.2]}}", TH_TIMING_ERROR_VALUE },
    { "{\"alignment\": {\"characters\": [\" \", \".\"], \"character_start_times_seconds\": [0, 1],"
      " \"character_end_times_seconds\": [1, 2]}}", TH_TIMING_ERROR_PARSE },
    { "{\"alignment\": {\"characters\": [\"\xc3\"], \"character_start_times_seconds\": [0],"
      " \"character_end_times_seconds\": [1]}}", TH_TIMING_ERROR_ENCODING },
    { "{\"alignment\": {\"characters\": [\"a\"]", TH_TIMING_ERROR_PARSE },
    { "[1, 2]", TH_TIMING_ERROR_PARSE },
    { "", TH_TIMING_ERROR_PARSE },
  };

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++)
    assert_fails ("elevenlabs", cases[i].text, cases[i].code);
}
END_TEST

/* ---- Google ------------------------------------------------------------- */

START_TEST (test_google_timepoints)
{
  g_autoptr (ThTiming) doc = read_fixture ("formats/google/timepoint-marks.json", NULL, "google");
  g_autoptr (ThTiming) t = read_fixture ("formats/google/word-marks.json", NULL, "google");

  ck_assert_int_eq (doc->kind, TH_TIMING_WORDS);
  ck_assert_uint_eq (doc->segments->len, 2);
  assert_seg (doc->segments, 0, 561.5, 1430.2, "timepoint_1");
  /* the last mark lasts 100 ms */
  ck_assert_int_eq (g_array_index (doc->segments, ThSegment, 1).duration, 100 * MS);
  /* a mark at 0 has no timeSeconds (proto3 JSON); "sil" closes the last word */
  ck_assert_uint_eq (t->segments->len, 4);
  assert_seg (t->segments, 0, 0, 412.5, "Hello");
  assert_seg (t->segments, 3, 737.5, 1050, "you");
  ck_assert_uint_eq (t->words->len, 4);
  ck_assert (g_array_index (t->segments, ThSegment, 2).flags & TH_SEGMENT_WORD_START);
}
END_TEST

START_TEST (test_google_malformed)
{
  static const struct {
    const char *text;
    ThTimingError code;
  } cases[] = {
    { "{\"audioContent\": \"\"}", TH_TIMING_ERROR_PARSE },
    { "{\"timepoints\": []}", TH_TIMING_ERROR_PARSE },
    { "{\"timepoints\": {}}", TH_TIMING_ERROR_PARSE },
    { "{\"timepoints\": [5]}", TH_TIMING_ERROR_PARSE },
    { "{\"timepoints\": [{\"markName\": \"a\", \"timeSeconds\": \"1\"}]}", TH_TIMING_ERROR_PARSE },
    { "{\"timepoints\": [{\"markName\": 3, \"timeSeconds\": 1}]}", TH_TIMING_ERROR_PARSE },
    { "{\"timepoints\": [{\"markName\": \"a\", \"timeSeconds\": -1}]}", TH_TIMING_ERROR_VALUE },
    { "{\"timepoints\": [{\"markName\": \"a\", \"timeSeconds\": 1e300}]}", TH_TIMING_ERROR_VALUE },
    { "{\"timepoints\": [{\"markName\": \"a\", \"timeSeconds\": 2},"
      " {\"markName\": \"b\", \"timeSeconds\": 1}]}", TH_TIMING_ERROR_VALUE },
    { "{\"timepoints\": [{\"markName\": \"sil\", \"timeSeconds\": 1}]}", TH_TIMING_ERROR_PARSE },
    { "{\"timepoints\": [{\"markName\": \"\xff\", \"timeSeconds\": 1}]}",
      TH_TIMING_ERROR_ENCODING },
    { "{\"timepoints\": [{\"markName\": \"a\", \"timeSeconds\": 1}", TH_TIMING_ERROR_PARSE },
    { "[]", TH_TIMING_ERROR_PARSE },
    { "", TH_TIMING_ERROR_PARSE },
  };

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++)
    assert_fails ("google", cases[i].text, cases[i].code);
}
END_TEST

/* Each vendor's file is told from the others and from the project's JSON. */
START_TEST (test_detection_is_exclusive)
{
  static const struct {
    const char *text, *reader;
  } cases[] = {
    { "{\"audio_base64\":\"x\",\"alignment\":{\"characters\":[\"a\"],"
      "\"character_start_times_seconds\":[0],\"character_end_times_seconds\":[1]}}", "elevenlabs" },
    { "{\"timepoints\":[{\"markName\":\"a\",\"timeSeconds\":0.1}]}", "google" },
    { "[{\"AudioOffset\":0,\"VisemeId\":1}]", "azure" },
    { "{\"audio_offset\":0,\"viseme_id\":1}\n", "azure" },
    { "{\"time\":6,\"type\":\"viseme\",\"value\":\"p\"}\n", "polly" },
  };

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++) {
    g_autoptr (GError) error = NULL;
    g_autoptr (ThTiming) t = th_timing_read_data (cases[i].text, strlen (cases[i].text), NULL,
                                                  NULL, &error);
    const ThTimingReader *r = th_timing_reader_by_name (cases[i].reader);
    const ThTimingReader *const *all = th_timing_readers ();

    ck_assert_msg (t != NULL, "%s: %s", cases[i].reader, error ? error->message : "");
    for (guint k = 0; all[k]; k++)
      if (all[k] != r)
        ck_assert_int_lt (all[k]->probe (cases[i].text, strlen (cases[i].text)),
                          r->probe (cases[i].text, strlen (cases[i].text)));
  }
}
END_TEST

/* JSON nested 100000 deep would overflow json-glib's recursion: a parse error. */
START_TEST (test_deep_nesting)
{
  static const char *const heads[] = { "[", "{\"timepoints\":", "{\"alignment\":" };
  static const char *const readers[] = { "azure", "google", "elevenlabs" };

  for (guint r = 0; r < G_N_ELEMENTS (readers); r++) {
    g_autoptr (GString) text = g_string_new (heads[r]);
    g_autoptr (GError) error = NULL;
    g_autoptr (ThTiming) t = NULL;

    for (guint i = 0; i < 100000; i++)
      g_string_append (text, "[");
    t = th_timing_read_data (text->str, text->len, readers[r], NULL, &error);
    ck_assert_ptr_null (t);
    ck_assert_msg (error && error->code == TH_TIMING_ERROR_PARSE, "%s: %s", readers[r],
                   error ? error->message : "accepted");
  }
}
END_TEST

#ifdef TH_HAVE_ALIGN
/* ---- word timings become phonemes aligned inside the words --------------- */

static char *
elevenlabs_json (const ThTiming *truth)
{
  g_autoptr (GString) c = g_string_new (NULL), s = g_string_new (NULL), e = g_string_new (NULL);

  for (guint w = 0; w < truth->words->len; w++) {
    const ThSegment *ws = &g_array_index (truth->words, ThSegment, w);
    glong n = g_utf8_strlen (ws->symbol, -1);
    const char *p = ws->symbol;

    for (glong k = 0; k < n; k++, p = g_utf8_next_char (p)) {
      double t0 = (ws->start + ws->duration * k / n) / 1e9;
      double t1 = (ws->start + ws->duration * (k + 1) / n) / 1e9;
      g_string_append_printf (c, "%s\"%.*s\"", c->len ? "," : "",
                              (int) (g_utf8_next_char (p) - p), p);
      g_string_append_printf (s, "%s%.9f", s->len ? "," : "", t0);
      g_string_append_printf (e, "%s%.9f", e->len ? "," : "", t1);
    }
    g_string_append (c, ",\" \"");
    g_string_append_printf (s, ",%.9f", (ws->start + ws->duration) / 1e9);
    g_string_append_printf (e, ",%.9f", (ws->start + ws->duration) / 1e9);
  }
  return g_strdup_printf ("{\"audio_base64\":\"\",\"alignment\":{\"characters\":[%s],"
                          "\"character_start_times_seconds\":[%s],"
                          "\"character_end_times_seconds\":[%s]}}", c->str, s->str, e->str);
}

static char *
google_json (const ThTiming *truth)
{
  g_autoptr (GString) j = g_string_new ("{\"timepoints\":[");

  for (guint w = 0; w < truth->words->len; w++) {
    const ThSegment *ws = &g_array_index (truth->words, ThSegment, w);
    g_string_append_printf (j, "{\"markName\":\"%s\",\"timeSeconds\":%.9f},", ws->symbol,
                            ws->start / 1e9);
    /* a closing mark where the word ends and a pause follows */
    if (w + 1 == truth->words->len
        || g_array_index (truth->words, ThSegment, w + 1).start > ws->start + ws->duration)
      g_string_append_printf (j, "{\"markName\":\"sil\",\"timeSeconds\":%.9f},",
                              (ws->start + ws->duration) / 1e9);
  }
  j->str[j->len - 1] = ']';
  g_string_append_c (j, '}');
  return g_strdup (j->str);
}

static char *
azure_json (const ThTiming *truth)
{
  g_autoptr (GString) j = g_string_new ("[");

  for (guint w = 0; w < truth->words->len; w++) {
    const ThSegment *ws = &g_array_index (truth->words, ThSegment, w);
    g_string_append_printf (j, "%s{\"AudioOffset\":%" G_GINT64_FORMAT ",\"Duration\":%"
                            G_GINT64_FORMAT ",\"Text\":\"%s\",\"BoundaryType\":\"WordBoundary\"}",
                            w ? "," : "", ws->start / 100, ws->duration / 100, ws->symbol);
  }
  g_string_append_c (j, ']');
  return g_strdup (j->str);
}

START_TEST (test_words_aligned_to_phonemes)
{
  const char *text = "bin blue at f two now";
  char *(*const writers[]) (const ThTiming *) = { elevenlabs_json, google_json, azure_json };
  ThTtsOptions opts = TH_TTS_OPTIONS_INIT;
  g_autofree gint16 *s = NULL;
  g_autofree float *x = NULL;
  g_autoptr (ThTiming) truth = NULL;
  g_autoptr (GError) error = NULL;
  gsize n;

  opts.rate = 130;
  ck_assert (th_tts_synthesize (&opts, text, &s, &n, &truth, &error));
  x = g_new (float, n);
  for (gsize i = 0; i < n; i++)
    x[i] = s[i] / 32768.f;
  for (guint v = 0; v < G_N_ELEMENTS (writers); v++) {
    g_autofree char *json = writers[v] (truth);
    g_autoptr (ThTiming) words = th_timing_read_data (json, strlen (json), NULL, NULL, &error);
    g_autoptr (ThTiming) hyp = NULL;
    g_autoptr (GArray) pe = g_array_new (FALSE, FALSE, sizeof (double));
    double med;

    ck_assert_msg (words != NULL, "%s: %s", json, error ? error->message : "");
    ck_assert_int_eq (words->kind, TH_TIMING_WORDS);
    ck_assert_uint_eq (words->words->len, truth->words->len);
    hyp = th_align (NULL, x, n, th_tts_sample_rate (), NULL, words, &error);
    ck_assert_msg (hyp != NULL, "%s", error ? error->message : "");
    ck_assert_int_eq (hyp->kind, TH_TIMING_PHONEMES);
    ck_assert_uint_gt (th_align_phoneme_errors (hyp, truth, pe), 10);
    med = th_align_quantile ((double *) pe->data, pe->len, 0.5);
    ck_assert_msg (med <= 25, "writer %u: median phoneme boundary error %.1f ms", v, med);
  }
}
END_TEST
#endif

static Suite *
vendors_suite (void)
{
  Suite *s = suite_create ("timing-vendors");
  TCase *t = tcase_create ("general");

  tcase_add_test (t, test_azure_sdk_events);
  tcase_add_test (t, test_azure_js_lines_and_timespans);
  tcase_add_test (t, test_azure_malformed);
  tcase_add_test (t, test_elevenlabs_alignment);
  tcase_add_test (t, test_elevenlabs_malformed);
  tcase_add_test (t, test_google_timepoints);
  tcase_add_test (t, test_google_malformed);
  tcase_add_test (t, test_detection_is_exclusive);
  tcase_add_test (t, test_deep_nesting);
#ifdef TH_HAVE_ALIGN
  tcase_add_test (t, test_words_aligned_to_phonemes);
#endif
  suite_add_tcase (s, t);
  return s;
}

TH_CHECK_MAIN (vendors_suite)
