/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* test-timing.c: timing sequences, the frame grid, and every timing-file reader on
 * real samples (../shared/formats, GRID alignments) and hand-written fixtures. */
#include <check.h>
#include <glib.h>
#include <glib/gstdio.h>
#include <fcntl.h>
#include <string.h>
#include <unistd.h>

#include "th-timing.h"

#define MS (TH_SECOND / 1000)

/* ---- helpers ------------------------------------------------------------- */

static char *
fixture_path (const char *rel)
{
  const char *fixtures = g_getenv ("TH_FIXTURES");
  const char *source = g_getenv ("TH_SOURCE_DIR");

  if (fixtures)
    return g_build_filename (fixtures, rel, NULL);
  return g_build_filename (source ? source : ".", "tests", "fixtures", rel, NULL);
}

/* The shared sample folder (TH_SHARED_DIR, else TH_SOURCE_DIR/../shared), or NULL. */
static char *
shared_path (const char *rel)
{
  const char *shared = g_getenv ("TH_SHARED_DIR");
  const char *source = g_getenv ("TH_SOURCE_DIR");
  g_autofree char *dir = shared ? g_strdup (shared)
                                : g_build_filename (source ? source : ".", "..", "shared", NULL);
  char *path = g_build_filename (dir, rel, NULL);

  if (g_file_test (path, G_FILE_TEST_EXISTS))
    return path;
  g_free (path);
  return NULL;
}

/* A real sample: from the shared folder when there, else our copy in tests/fixtures. */
static char *
sample_path (const char *rel)
{
  char *path = shared_path (rel);

  return path ? path : fixture_path (rel);
}

static char *
grid_sample_path (const char *id)
{
  g_autofree char *rel = g_strdup_printf ("grid-s1/align/%s.align", id);
  g_autofree char *copy = g_strdup_printf ("grid/%s.align", id);
  char *path = shared_path (rel);

  return path ? path : fixture_path (copy);
}

static char *
load (const char *path, gsize *len)
{
  g_autoptr (GError) error = NULL;
  char *data = NULL;

  ck_assert_msg (g_file_get_contents (path, &data, len, &error), "%s: %s", path,
                 error ? error->message : "");
  return data;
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
      ck_assert_int_le (seg->start + seg->duration, TH_TIMING_MAX_TIME);
      ck_assert_int_lt (seg->phoneme, TH_N_PHONEMES);
      ck_assert_ptr_nonnull (seg->symbol);
      ck_assert (g_utf8_validate (seg->symbol, -1, NULL));
      prev_end = seg->start + seg->duration;
    }
  }
  ck_assert_int_lt (t->alphabet, TH_N_ALPHABETS);
}

static ThTiming *
read_ok (const char *path, const char *format)
{
  g_autoptr (GError) error = NULL;
  ThTiming *t = th_timing_read_file (path, format, &error);

  ck_assert_msg (t != NULL, "%s: %s", path, error ? error->message : "");
  ck_assert_ptr_null (error);
  assert_valid (t);
  return t;
}

static ThTiming *
read_sample (const char *rel, const char *format)
{
  g_autofree char *path = sample_path (rel);
  return read_ok (path, format);
}

static ThTiming *
read_fixture (const char *rel, const char *format)
{
  g_autofree char *path = fixture_path (rel);
  return read_ok (path, format);
}

static void
assert_seg (const GArray *array, guint i, gint64 start_ms, gint64 end_ms, const char *symbol,
            ThPhoneme phoneme)
{
  const ThSegment *seg;

  ck_assert_uint_lt (i, array->len);
  seg = &g_array_index (array, ThSegment, i);
  ck_assert_int_eq (seg->start, start_ms * MS);
  ck_assert_int_eq (seg->start + seg->duration, end_ms * MS);
  ck_assert_str_eq (seg->symbol, symbol);
  ck_assert_msg (seg->phoneme == phoneme, "segment %u \"%s\": phoneme %s, expected %s", i,
                 symbol, th_phoneme_name (seg->phoneme), th_phoneme_name (phoneme));
}

static void
assert_phonemes (const ThTiming *t, const ThPhoneme *expected, guint n)
{
  ck_assert_uint_eq (t->segments->len, n);
  for (guint i = 0; i < n; i++) {
    const ThSegment *seg = th_timing_segment (t, i);
    ck_assert_msg (seg->phoneme == expected[i], "segment %u \"%s\": %s, expected %s", i,
                   seg->symbol, th_phoneme_name (seg->phoneme), th_phoneme_name (expected[i]));
  }
}

static gboolean
has_flag (const GArray *array, guint i, guint flag)
{
  return (g_array_index (array, ThSegment, i).flags & flag) != 0;
}

/* Reads LEN bytes of DATA from an allocation of exactly that size (so that ASan sees
 * any read past the end) and checks that the result is an error xor a timing. */
static ThTiming *
read_exact (const char *data, gsize len, const char *format, GError **error)
{
  g_autofree char *copy = g_malloc (MAX (len, 1));
  ThTiming *t;

  memcpy (copy, data, len);
  t = th_timing_read_data (copy, len, format, NULL, error);
  ck_assert ((t == NULL) != (*error == NULL));
  if (t)
    assert_valid (t);
  else
    ck_assert_msg ((*error)->domain == TH_TIMING_ERROR, "foreign error domain: %s",
                   (*error)->message);
  return t;
}

static void
assert_fails (const char *data, const char *format, ThTimingError code)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = read_exact (data, strlen (data), format, &error);

  ck_assert_msg (t == NULL, "%s accepted: %s", format, data);
  ck_assert_msg (error->code == (int) code, "%s: error %d (%s), expected %d", format,
                 error->code, error->message, code);
}

/* SEGMENT-by-segment equality; FLAG_MASK selects the flags that must survive. */
static void
assert_arrays_equal (const GArray *a, const GArray *b, gboolean phonemes, guint flag_mask)
{
  ck_assert_uint_eq (a->len, b->len);
  for (guint i = 0; i < a->len; i++) {
    const ThSegment *x = &g_array_index (a, ThSegment, i);
    const ThSegment *y = &g_array_index (b, ThSegment, i);
    ck_assert_int_eq (x->start, y->start);
    ck_assert_int_eq (x->duration, y->duration);
    ck_assert_str_eq (x->symbol, y->symbol);
    if (phonemes)
      ck_assert_int_eq (x->phoneme, y->phoneme);
    ck_assert_uint_eq (x->flags & flag_mask, y->flags & flag_mask);
  }
}

static void
assert_timings_equal (const ThTiming *a, const ThTiming *b)
{
  ck_assert_int_eq (a->kind, b->kind);
  ck_assert_int_eq (a->alphabet, b->alphabet);
  ck_assert_str_eq (a->text ? a->text : "(null)", b->text ? b->text : "(null)");
  ck_assert_uint_eq (a->sample_rate, b->sample_rate);
  assert_arrays_equal (a->segments, b->segments, TRUE, ~0u);
  assert_arrays_equal (a->words, b->words, TRUE, ~0u);
  ck_assert_uint_eq (a->events->len, b->events->len);
  for (guint i = 0; i < a->events->len; i++) {
    const ThTimingEvent *x = &g_array_index (a->events, ThTimingEvent, i);
    const ThTimingEvent *y = &g_array_index (b->events, ThTimingEvent, i);
    ck_assert_str_eq (x->type, y->type);
    ck_assert_int_eq (x->sample, y->sample);
    ck_assert_int_eq (x->text_position, y->text_position);
    ck_assert_str_eq (x->id ? x->id : "(null)", y->id ? y->id : "(null)");
  }
}

/* Every sample, real and hand-written, with its reader. */
typedef struct {
  const char *path;      /* under the shared folder (or fixtures), or fixtures/ */
  gboolean fixture;      /* hand-written: always in tests/fixtures */
  const char *format;
} Sample;

static const Sample samples[] = {
  { "formats/textgrid/mfa-words-and-ipa-phones.TextGrid", FALSE, "textgrid" },
  { "formats/textgrid/short-form-one-tier.TextGrid", FALSE, "textgrid" },
  { "formats/textgrid/unlabelled-gaps.TextGrid", FALSE, "textgrid" },
  { "formats/polly/mary-had-a-little-lamb.marks", FALSE, "polly" },
  { "formats/polly/ssml-break-and-mark.marks", FALSE, "polly" },
  { "grid", FALSE, "grid" },   /* bbaf2n.align */
  { "timing/hello.lab", TRUE, "htk" },
  { "timing/hello-festival.lab", TRUE, "festival" },
  { "timing/hello-mary.lab", TRUE, "festival" },
  { "timing/hello-short.TextGrid", TRUE, "textgrid" },
  { "timing/hello-utf16le.TextGrid", TRUE, "textgrid" },
  { "timing/hello-utf16be.TextGrid", TRUE, "textgrid" },
  { "timing/hello-points.TextGrid", TRUE, "textgrid" },
  { "timing/hello.json", TRUE, "json" },
};

static char *
sample_file (const Sample *s)
{
  if (strcmp (s->path, "grid") == 0)
    return grid_sample_path ("bbaf2n");
  return s->fixture ? fixture_path (s->path) : sample_path (s->path);
}

/* ---- core ----------------------------------------------------------------- */

START_TEST (test_append_checks)
{
  g_autoptr (ThTiming) t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_ARPABET);
  g_autoptr (GError) error = NULL;

  ck_assert (th_timing_append (t, 0, 100 * MS, "HH", 0, &error));
  ck_assert (!th_timing_append (t, -1, 10, "AA", 0, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
  g_clear_error (&error);
  ck_assert (!th_timing_append (t, 200 * MS, 0, "AA", 0, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
  g_clear_error (&error);
  ck_assert (!th_timing_append (t, 50 * MS, 100 * MS, "AA", 0, &error));   /* overlap */
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
  g_clear_error (&error);
  ck_assert (!th_timing_append (t, TH_TIMING_MAX_TIME - 5, 10, "AA", 0, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
  g_clear_error (&error);
  /* float round-off: an overlap below 1 us is clamped onto the previous end */
  ck_assert (th_timing_append (t, 100 * MS - 999, 50 * MS, "AA1", 0, &error));
  ck_assert_int_eq (th_timing_segment (t, 1)->start, 100 * MS);
  ck_assert_int_eq (th_timing_segment (t, 1)->duration, 50 * MS - 999);
  ck_assert_int_eq (th_timing_segment (t, 1)->phoneme, TH_PH_AA);
  ck_assert (th_timing_append (t, 200 * MS, 10 * MS, "sil", 0, &error));
  ck_assert (has_flag (t->segments, 2, TH_SEGMENT_PAUSE));
  ck_assert_int_eq (th_timing_segment (t, 2)->phoneme, TH_PH_SIL);
  ck_assert (th_timing_append (t, TH_TIMING_MAX_TIME - 10, 10, "ZH", 0, &error));
  ck_assert_uint_eq (th_timing_n_segments (t), 4);
  ck_assert_int_eq (th_timing_end (t), TH_TIMING_MAX_TIME);
  ck_assert (th_timing_append_word (t, 0, 100 * MS, "hi", &error));
  ck_assert (!th_timing_append_word (t, 50 * MS, 100 * MS, "there", &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
  ck_assert_uint_eq (t->words->len, 1);
}
END_TEST

START_TEST (test_events_and_alphabet)
{
  g_autoptr (ThTiming) t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_AUTO);
  g_autoptr (ThTiming) empty = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_AUTO);
  const char *arpa[] = { "HH", "AH0", "L", "OW1" };
  const char *sampa[] = { "h", "@", "l", "@U", "{" };

  th_timing_add_event (t, "phoneme", 1234, 3, "h");
  th_timing_add_event (t, "end", 5000, 9, NULL);
  ck_assert_uint_eq (t->events->len, 2);
  ck_assert_str_eq (g_array_index (t->events, ThTimingEvent, 0).id, "h");
  ck_assert_ptr_null (g_array_index (t->events, ThTimingEvent, 1).id);
  ck_assert_int_eq (th_timing_end (empty), 0);
  ck_assert_int_eq (th_timing_guess_alphabet (empty), TH_ALPHABET_AUTO);

  for (guint i = 0; i < G_N_ELEMENTS (arpa); i++)
    ck_assert (th_timing_append (t, i * 10, 10, arpa[i], 0, NULL));
  ck_assert_int_eq (th_timing_guess_alphabet (t), TH_ALPHABET_ARPABET);
  g_array_set_size (t->segments, 0);
  for (guint i = 0; i < G_N_ELEMENTS (sampa); i++)
    ck_assert (th_timing_append (t, i * 10, 10, sampa[i], 0, NULL));
  ck_assert_int_eq (th_timing_guess_alphabet (t), TH_ALPHABET_SAMPA);
  th_timing_set_alphabet (t, TH_ALPHABET_SAMPA);
  ck_assert_int_eq (th_timing_segment (t, 4)->phoneme, TH_PH_AE);
  ck_assert (th_timing_append (t, 100, 10, "ɚ", 0, NULL));
  ck_assert_int_eq (th_timing_guess_alphabet (t), TH_ALPHABET_IPA);
}
END_TEST

START_TEST (test_parse_seconds)
{
  static const struct {
    const char *text;
    gint64 ns;
  } good[] = {
    { "0", 0 }, { "-0", 0 }, { "0.55", 550000000 }, { "1.358685", 1358685000 },
    { "0.16250605313552421", 162506053 }, { "0.4389681605071427", 438968161 },
    { "1e-9", 1 }, { "5e-10", 1 }, { "4.9e-10", 0 }, { "-0.0000000015", -2 },
    { ".5", 500000000 }, { "5.", 5000000000 }, { "+2.5E+1", 25000000000 },
    { "3600000", TH_TIMING_MAX_TIME }, { "000000000000000000000000001.5", 1500000000 },
    { "0.000000000000000000000000001", 0 },
    { "123456789012345678901234567890e-30", 123456789 },
    { "1234.5678901234567890123456789", 1234567890123 },
  };
  static const char *const not_numbers[] = { "", "-", ".", "abc", "1e", "1.2.3", "0x10",
                                             "1 ", "e5", "--1" };
  static const char *const too_large[] = { "3600000.000000001", "1e30", "-1e30",
                                           "99999999999999999999" };
  GError *error = NULL;
  gint64 ns, v;

  for (guint i = 0; i < G_N_ELEMENTS (good); i++) {
    ck_assert_msg (th_timing_parse_seconds (good[i].text, strlen (good[i].text), &ns, &error),
                   "%s", good[i].text);
    ck_assert_msg (ns == good[i].ns, "%s: %" G_GINT64_FORMAT, good[i].text, ns);
  }
  for (guint i = 0; i < G_N_ELEMENTS (not_numbers); i++) {
    ck_assert (!th_timing_parse_seconds (not_numbers[i], strlen (not_numbers[i]), &ns, &error));
    ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE));
    g_clear_error (&error);
  }
  for (guint i = 0; i < G_N_ELEMENTS (too_large); i++) {
    ck_assert (!th_timing_parse_seconds (too_large[i], strlen (too_large[i]), &ns, &error));
    ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
    g_clear_error (&error);
  }
  /* only the first LEN bytes count */
  ck_assert (th_timing_parse_seconds ("1.25xyz", 4, &ns, NULL));
  ck_assert_int_eq (ns, 1250000000);
  ck_assert (th_timing_parse_int ("-42", 3, 100, &v, NULL));
  ck_assert_int_eq (v, -42);
  ck_assert (!th_timing_parse_int ("101", 3, 100, &v, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
  g_clear_error (&error);
  ck_assert (!th_timing_parse_int ("1.5", 3, 100, &v, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE));
  g_clear_error (&error);
  ck_assert (!th_timing_seconds_to_ns (1.0 / 0.0, &ns, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE));
  g_clear_error (&error);
  ck_assert (th_timing_seconds_to_ns (0.1, &ns, NULL));
  ck_assert_int_eq (ns, 100000000);
}
END_TEST

START_TEST (test_format_seconds)
{
  static const struct {
    gint64 ns;
    const char *text;
  } cases[] = {
    { 0, "0" }, { 550000000, "0.55" }, { 1, "0.000000001" }, { -1500000000, "-1.5" },
    { TH_TIMING_MAX_TIME, "3600000" }, { TH_TIMING_MAX_TIME - 1, "3599999.999999999" },
  };

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++) {
    g_autofree char *s = th_timing_format_seconds (cases[i].ns);
    gint64 back;
    ck_assert_str_eq (s, cases[i].text);
    ck_assert (th_timing_parse_seconds (s, strlen (s), &back, NULL));
    ck_assert_int_eq (back, cases[i].ns);
  }
}
END_TEST

/* ---- frame grid ----------------------------------------------------------- */

static gboolean
frame_time_is_exact (guint64 i, int n, int d)
{
  unsigned __int128 exact = (unsigned __int128) i * (guint64) d * (guint64) TH_SECOND;
  unsigned __int128 t = (unsigned __int128) (guint64) th_frame_time (i, n, d) * (guint64) n;
  /* floor (i * d * 1e9 / n) */
  return t <= exact && exact < t + (guint64) n;
}

START_TEST (test_frame_rate_parse)
{
  int n = 0, d = 0;
  static const char *const bad[] = { "", "0", "25/0", "-25", "25/", "/1", "25x", "1001/1",
                                     "99999999999", " 25", NULL };

  ck_assert (th_frame_rate_parse ("25", &n, &d));
  ck_assert_int_eq (n, 25);
  ck_assert_int_eq (d, 1);
  ck_assert (th_frame_rate_parse ("30000/1001", &n, &d));
  ck_assert_int_eq (n, 30000);
  ck_assert_int_eq (d, 1001);
  for (int i = 0; bad[i]; i++)
    ck_assert_msg (!th_frame_rate_parse (bad[i], &n, &d), "accepted \"%s\"", bad[i]);
}
END_TEST

START_TEST (test_frame_time_exact)
{
  static const int rates[][2] = { { 30000, 1001 }, { 25, 1 }, { 24000, 1001 }, { 60000, 1001 },
                                  { 1, 1 }, { 48000, 1 } };
  /* 10 hours at NTSC rate: (i * 1001 * 1e9) / 30000 exactly, no drift */
  guint64 ten_hours = G_GUINT64_CONSTANT (10) * 3600 * 30000 / 1001;

  for (guint64 i = ten_hours - 2000; i < ten_hours + 2000; i++)
    ck_assert_int_eq (th_frame_time (i, 30000, 1001),
                      (gint64) (i * 1001 * G_GUINT64_CONSTANT (1000000000) / 30000));
  ck_assert_int_eq (th_frame_time (30000, 30000, 1001), 1001 * TH_SECOND);
  for (guint r = 0; r < G_N_ELEMENTS (rates); r++) {
    int n = rates[r][0], d = rates[r][1];
    /* up to 1000 hours: exact, and periodic (n frames last exactly d seconds) */
    guint64 last = (guint64) (TH_TIMING_MAX_TIME / TH_SECOND) * (guint64) n / (guint64) d;
    for (guint64 i = 0; i < 3000; i++) {
      guint64 far = last - i;
      ck_assert (frame_time_is_exact (i, n, d));
      ck_assert (frame_time_is_exact (far, n, d));
      if (far >= (guint64) n)
        ck_assert_int_eq (th_frame_time (far, n, d) - th_frame_time (far - n, n, d),
                          (gint64) d * TH_SECOND);
      /* the count of frames that start before a time */
      ck_assert_uint_eq (th_frame_count (th_frame_time (far, n, d), n, d), far);
      ck_assert_uint_eq (th_frame_count (th_frame_time (far, n, d) + 1, n, d), far + 1);
    }
  }
  ck_assert_uint_eq (th_frame_count (0, 25, 1), 0);
  ck_assert_uint_eq (th_frame_count (-5, 25, 1), 0);
  ck_assert_uint_eq (th_frame_count (TH_SECOND, 25, 1), 25);
  ck_assert_uint_eq (th_frame_count (TH_SECOND + 1, 25, 1), 26);
  ck_assert_uint_eq (th_frame_count (3600 * TH_SECOND, 30000, 1001), 107893);  /* ceil */
  ck_assert_int_eq (th_frame_time (G_MAXUINT64, 1, 1000), G_MAXINT64);   /* saturates */
}
END_TEST

START_TEST (test_sample_frames)
{
  g_autoptr (ThTiming) t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_ARPABET);
  static const ThPhoneme expected[] = {
    /* frame middles 20 60 ms: P; 100 140 180: AA; 220 260: gap; 300 340: M; 380: S;
     * 420 460: past the end */
    TH_PH_P, TH_PH_P, TH_PH_AA, TH_PH_AA, TH_PH_AA, TH_PH_SIL, TH_PH_SIL, TH_PH_M,
    TH_PH_M, TH_PH_S, TH_PH_SIL, TH_PH_SIL,
  };
  g_autofree guint8 *frames = NULL;
  g_autofree guint8 *none = NULL;

  ck_assert (th_timing_append (t, 0, 100 * MS, "P", 0, NULL));
  ck_assert (th_timing_append (t, 100 * MS, 100 * MS, "AA1", 0, NULL));
  ck_assert (th_timing_append (t, 300 * MS, 50 * MS, "M", 0, NULL));
  ck_assert (th_timing_append (t, 350 * MS, 50 * MS, "S", 0, NULL));
  ck_assert_uint_eq (th_frame_count (th_timing_end (t), 25, 1), 10);
  frames = th_timing_sample_frames (t, 25, 1, G_N_ELEMENTS (expected));
  for (guint i = 0; i < G_N_ELEMENTS (expected); i++)
    ck_assert_msg (frames[i] == expected[i], "frame %u: %s, expected %s", i,
                   th_phoneme_name (frames[i]), th_phoneme_name (expected[i]));
  none = th_timing_sample_frames (t, 25, 1, 0);
  ck_assert_ptr_nonnull (none);
}
END_TEST

START_TEST (test_sample_grid_frames)
{
  g_autofree char *path = grid_sample_path ("bbaf2n");
  g_autoptr (ThTiming) t = read_ok (path, "grid");
  guint64 n = th_frame_count (th_timing_end (t), 25, 1);
  g_autofree guint8 *frames = th_timing_sample_frames (t, 25, 1, n);

  /* README: 1/25000 s divided by 1000 is the 25 fps frame; "bin" starts at 23750 */
  ck_assert_uint_eq (n, 75);
  ck_assert_int_eq (frames[23], TH_PH_SIL);
  ck_assert_int_eq (frames[24], TH_PH_AX);
  ck_assert_int_eq (frames[52], TH_PH_AX);   /* "now" ends at 53000 */
  ck_assert_int_eq (frames[53], TH_PH_SIL);
  ck_assert_int_eq (frames[74], TH_PH_SIL);
}
END_TEST

/* ---- TextGrid ------------------------------------------------------------- */

START_TEST (test_textgrid_mfa)
{
  g_autoptr (ThTiming) t = read_sample ("formats/textgrid/mfa-words-and-ipa-phones.TextGrid",
                                        "textgrid");
  static const ThPhoneme expected[] = {
    TH_PH_M, TH_PH_AA, TH_PH_N, TH_PH_T, TH_PH_R, TH_PH_IY, TH_PH_OH, TH_PH_L, TH_PH_F,
    TH_PH_OH, TH_PH_R, TH_PH_S, TH_PH_T, TH_PH_AX, TH_PH_L, TH_PH_AY, TH_PH_N, TH_PH_ER,
  };

  ck_assert_int_eq (t->kind, TH_TIMING_PHONEMES);
  ck_assert_int_eq (t->alphabet, TH_ALPHABET_IPA);
  assert_phonemes (t, expected, G_N_ELEMENTS (expected));
  assert_seg (t->segments, 0, 0, 110, "m", TH_PH_M);
  assert_seg (t->segments, 3, 230, 330, "tʲ", TH_PH_T);
  assert_seg (t->segments, 7, 490, 550, "ɫ", TH_PH_L);
  ck_assert_int_eq (th_timing_segment (t, 17)->start, 1200 * MS);
  ck_assert_int_eq (th_timing_end (t), 1358685000);
  ck_assert_str_eq (th_timing_segment (t, 17)->symbol, "ɚ");
  ck_assert_uint_eq (t->words->len, 3);
  assert_seg (t->words, 0, 0, 550, "montreal", TH_PH_AX);
  assert_seg (t->words, 1, 550, 910, "forced", TH_PH_AX);
  ck_assert_str_eq (g_array_index (t->words, ThSegment, 2).symbol, "aligner");
  for (guint i = 0; i < t->segments->len; i++)
    ck_assert_msg (has_flag (t->segments, i, TH_SEGMENT_WORD_START)
                       == (i == 0 || i == 8 || i == 13),
                   "word start at %u", i);
}
END_TEST

START_TEST (test_textgrid_short_and_gaps)
{
  g_autoptr (ThTiming) one = read_sample ("formats/textgrid/short-form-one-tier.TextGrid",
                                          "textgrid");
  g_autoptr (ThTiming) gaps = read_sample ("formats/textgrid/unlabelled-gaps.TextGrid",
                                           "textgrid");
  g_autoptr (ThTiming) hello = read_fixture ("timing/hello-short.TextGrid", "textgrid");

  /* one tier: it is the segments */
  ck_assert_uint_eq (one->segments->len, 1);
  assert_seg (one->segments, 0, 0, 4905, "HE BEGAN A CONFUSED COMPLAINT AGAINST THE WIZARD WHO "
              "HAD VANISHED BEHIND THE CURTAIN ON THE LEFT", TH_PH_AX);
  ck_assert_uint_eq (one->words->len, 0);

  /* empty labels are gaps (silence), not segments */
  ck_assert_uint_eq (gaps->segments->len, 3);
  ck_assert_str_eq (th_timing_segment (gaps, 0)->symbol, "blah");
  ck_assert_int_eq (th_timing_segment (gaps, 0)->start, 162506053);
  ck_assert_int_eq (th_timing_segment (gaps, 0)->duration, 283761363 - 162506053);
  ck_assert_str_eq (th_timing_segment (gaps, 1)->symbol, "ts");
  ck_assert_int_eq (th_timing_segment (gaps, 1)->start, 430076104);
  ck_assert_int_eq (th_timing_segment (gaps, 1)->duration, 438968161 - 430076104);
  ck_assert_str_eq (th_timing_segment (gaps, 2)->symbol, "blah2");
  ck_assert_int_eq (th_timing_end (gaps), 848002740);

  /* short form with words and ARPAbet phones */
  ck_assert_int_eq (hello->alphabet, TH_ALPHABET_ARPABET);
  ck_assert_uint_eq (hello->segments->len, 5);
  assert_seg (hello->segments, 0, 150, 230, "HH", TH_PH_HH);
  assert_seg (hello->segments, 1, 230, 310, "AH0", TH_PH_AH);
  assert_seg (hello->segments, 3, 400, 600, "OW1", TH_PH_OW);
  assert_seg (hello->segments, 4, 600, 800, "sil", TH_PH_SIL);
  ck_assert (has_flag (hello->segments, 0, TH_SEGMENT_WORD_START));
  ck_assert (!has_flag (hello->segments, 1, TH_SEGMENT_WORD_START));
  ck_assert (has_flag (hello->segments, 4, TH_SEGMENT_PAUSE));
  ck_assert_uint_eq (hello->words->len, 1);
  assert_seg (hello->words, 0, 150, 600, "hello", TH_PH_AX);
}
END_TEST

START_TEST (test_textgrid_utf16_and_points)
{
  static const char *const files[] = { "timing/hello-utf16le.TextGrid",
                                       "timing/hello-utf16be.TextGrid" };
  g_autoptr (ThTiming) points = read_fixture ("timing/hello-points.TextGrid", "textgrid");

  for (guint f = 0; f < G_N_ELEMENTS (files); f++) {
    g_autoptr (ThTiming) t = read_fixture (files[f], NULL);
    ck_assert_int_eq (t->alphabet, TH_ALPHABET_IPA);
    ck_assert_uint_eq (t->segments->len, 4);
    assert_seg (t->segments, 0, 150, 230, "h", TH_PH_HH);
    assert_seg (t->segments, 1, 230, 310, "ə", TH_PH_AX);
    assert_seg (t->segments, 3, 400, 800, "oʊ", TH_PH_OW);
    ck_assert (has_flag (t->segments, 0, TH_SEGMENT_WORD_START));
    ck_assert_uint_eq (t->words->len, 1);
    assert_seg (t->words, 0, 150, 800, "héllo", TH_PH_AX);
  }
  /* points last until the next point, the last one until the tier's end */
  ck_assert_uint_eq (points->segments->len, 3);
  assert_seg (points->segments, 0, 100, 250, "p", TH_PH_P);
  assert_seg (points->segments, 1, 500, 750, "say \"ah\"", TH_PH_AX);
  assert_seg (points->segments, 2, 750, 1000, "m", TH_PH_M);
}
END_TEST

START_TEST (test_textgrid_bom_and_writer)
{
  g_autofree char *path = sample_path ("formats/textgrid/mfa-words-and-ipa-phones.TextGrid");
  gsize len;
  g_autofree char *data = load (path, &len);
  g_autofree char *bom = g_strconcat ("\xEF\xBB\xBF", data, NULL);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) a = th_timing_read_data (data, len, "textgrid", NULL, &error);
  g_autoptr (ThTiming) b = th_timing_read_data (bom, len + 3, NULL, NULL, &error);
  g_autofree char *written = NULL;

  ck_assert_ptr_nonnull (a);
  ck_assert_ptr_nonnull (b);
  assert_timings_equal (a, b);
  written = th_timing_to_textgrid (a);
  /* as Praat writes it: long form, gaps filled, both tiers */
  ck_assert (g_str_has_prefix (written, "File type = \"ooTextFile\"\nObject class = "
                                        "\"TextGrid\"\n\nxmin = 0\nxmax = 1.358685\n"
                                        "tiers? <exists>\nsize = 2\nitem []:\n"));
  ck_assert_ptr_nonnull (strstr (written, "name = \"phones\"\n        xmin = 0\n"
                                          "        xmax = 1.358685\n"
                                          "        intervals: size = 18\n"));
  ck_assert_ptr_nonnull (strstr (written, "intervals [4]:\n            xmin = 0.23\n"
                                          "            xmax = 0.33\n            text = \"tʲ\"\n"));
  ck_assert_ptr_nonnull (strstr (written, "name = \"words\""));
}
END_TEST

/* ---- line formats --------------------------------------------------------- */

START_TEST (test_htk)
{
  g_autoptr (ThTiming) t = read_fixture ("timing/hello.lab", "htk");
  static const ThPhoneme expected[] = { TH_PH_SIL, TH_PH_HH, TH_PH_AH, TH_PH_L, TH_PH_OW,
                                        TH_PH_SIL };

  ck_assert_int_eq (t->alphabet, TH_ALPHABET_ARPABET);
  /* the level after "///" is ignored */
  assert_phonemes (t, expected, G_N_ELEMENTS (expected));
  assert_seg (t->segments, 0, 0, 150, "sil", TH_PH_SIL);
  assert_seg (t->segments, 1, 150, 230, "HH", TH_PH_HH);
  assert_seg (t->segments, 4, 400, 600, "OW1", TH_PH_OW);
  assert_seg (t->segments, 5, 600, 800, "sil", TH_PH_SIL);
  ck_assert (has_flag (t->segments, 0, TH_SEGMENT_PAUSE));
  ck_assert_uint_eq (t->words->len, 0);
}
END_TEST

START_TEST (test_festival_and_mary)
{
  g_autoptr (ThTiming) fest = read_fixture ("timing/hello-festival.lab", "festival");
  g_autoptr (ThTiming) mary = read_fixture ("timing/hello-mary.lab", "festival");
  static const ThPhoneme fest_ph[] = { TH_PH_SIL, TH_PH_HH, TH_PH_AX, TH_PH_L, TH_PH_OW,
                                       TH_PH_SIL };
  static const ThPhoneme mary_ph[] = { TH_PH_SIL, TH_PH_HH, TH_PH_AX, TH_PH_L, TH_PH_OW,
                                       TH_PH_K, TH_PH_AE, TH_PH_T, TH_PH_SIL };

  ck_assert_int_eq (fest->alphabet, TH_ALPHABET_ARPABET);
  assert_phonemes (fest, fest_ph, G_N_ELEMENTS (fest_ph));
  assert_seg (fest->segments, 0, 0, 150, "pau", TH_PH_SIL);
  assert_seg (fest->segments, 4, 400, 600, "ow", TH_PH_OW);
  assert_seg (fest->segments, 5, 600, 800, "pau", TH_PH_SIL);

  ck_assert_int_eq (mary->alphabet, TH_ALPHABET_SAMPA);
  assert_phonemes (mary, mary_ph, G_N_ELEMENTS (mary_ph));
  assert_seg (mary->segments, 0, 0, 150, "_", TH_PH_SIL);
  assert_seg (mary->segments, 6, 700, 850, "{", TH_PH_AE);
  assert_seg (mary->segments, 8, 950, 1200, "_", TH_PH_SIL);
  ck_assert (has_flag (mary->segments, 8, TH_SEGMENT_PAUSE));
}
END_TEST

START_TEST (test_grid_sample)
{
  g_autofree char *path = grid_sample_path ("bbaf2n");
  g_autoptr (ThTiming) t = read_ok (path, "grid");
  static const char *const words[] = { "bin", "blue", "at", "f", "two", "now" };

  ck_assert_int_eq (t->kind, TH_TIMING_WORDS);
  ck_assert_uint_eq (t->segments->len, 8);
  assert_seg (t->segments, 0, 0, 950, "sil", TH_PH_SIL);
  assert_seg (t->segments, 1, 950, 1180, "bin", TH_PH_AX);
  assert_seg (t->segments, 7, 2120, 2980, "sil", TH_PH_SIL);
  ck_assert (has_flag (t->segments, 0, TH_SEGMENT_PAUSE));
  ck_assert (has_flag (t->segments, 1, TH_SEGMENT_WORD_START));
  ck_assert_uint_eq (t->words->len, G_N_ELEMENTS (words));
  for (guint i = 0; i < G_N_ELEMENTS (words); i++)
    ck_assert_str_eq (g_array_index (t->words, ThSegment, i).symbol, words[i]);
  assert_seg (t->words, 5, 1890, 2120, "now", TH_PH_AX);
}
END_TEST

/* Every GRID alignment of the shared folder reads, and its words are the transcript. */
START_TEST (test_grid_all)
{
  g_autofree char *dir_path = shared_path ("grid-s1/align");
  g_autofree char *tsv_path = shared_path ("grid-s1/transcripts.tsv");
  g_autoptr (GHashTable) transcripts = g_hash_table_new_full (g_str_hash, g_str_equal, g_free,
                                                              g_free);
  g_autoptr (GDir) dir = NULL;
  const char *name;
  guint n = 0;

  if (!dir_path) {
    /* without the shared folder only our copy is there (test_grid_sample) */
    return;
  }
  if (tsv_path) {
    gsize len;
    g_autofree char *tsv = load (tsv_path, &len);
    g_auto (GStrv) lines = g_strsplit (tsv, "\n", -1);
    for (guint i = 1; lines[i]; i++) {
      g_auto (GStrv) cols = g_strsplit (lines[i], "\t", 2);
      if (cols[0] && cols[1])
        g_hash_table_insert (transcripts, g_strdup (cols[0]), g_strdup (g_strstrip (cols[1])));
    }
  }
  dir = g_dir_open (dir_path, 0, NULL);
  ck_assert_ptr_nonnull (dir);
  while ((name = g_dir_read_name (dir))) {
    g_autofree char *path = g_build_filename (dir_path, name, NULL);
    g_autofree char *id = g_strndup (name, strlen (name) - strlen (".align"));
    g_autoptr (ThTiming) t = NULL;
    g_autoptr (GString) text = g_string_new (NULL);
    const char *expected;

    if (!g_str_has_suffix (name, ".align"))
      continue;
    t = read_ok (path, NULL);   /* autodetected */
    ck_assert_int_eq (t->kind, TH_TIMING_WORDS);
    ck_assert_int_le (th_timing_end (t), 3 * TH_SECOND);
    ck_assert_str_eq (th_timing_segment (t, 0)->symbol, "sil");
    for (guint i = 0; i < t->words->len; i++)
      g_string_append_printf (text, "%s%s", i ? " " : "",
                              g_array_index (t->words, ThSegment, i).symbol);
    expected = g_hash_table_lookup (transcripts, id);
    if (expected)
      ck_assert_str_eq (text->str, expected);
    n++;
  }
  ck_assert_uint_ge (n, 1);
}
END_TEST

/* ---- Polly ---------------------------------------------------------------- */

START_TEST (test_polly)
{
  g_autoptr (ThTiming) t = read_sample ("formats/polly/mary-had-a-little-lamb.marks", "polly");
  g_autoptr (ThTiming) ssml = read_sample ("formats/polly/ssml-break-and-mark.marks", "polly");
  static const ThPhoneme expected[] = {
    TH_PH_P, TH_PH_ER, TH_PH_R, TH_PH_IY, TH_PH_K, TH_PH_AE, TH_PH_T, TH_PH_AX, TH_PH_T,
    TH_PH_IY, TH_PH_T, TH_PH_T, TH_PH_T, TH_PH_AE, TH_PH_P,
  };

  ck_assert_int_eq (t->kind, TH_TIMING_VISEMES);
  ck_assert_int_eq (t->alphabet, TH_ALPHABET_POLLY_VISEME);
  ck_assert_str_eq (t->text, "Mary had a little lamb.");
  assert_phonemes (t, expected, G_N_ELEMENTS (expected));
  assert_seg (t->segments, 0, 6, 73, "p", TH_PH_P);
  assert_seg (t->segments, 1, 73, 180, "E", TH_PH_ER);
  /* Polly gives no end: the last viseme lasts 100 ms */
  assert_seg (t->segments, 14, 1082, 1182, "p", TH_PH_P);
  ck_assert_uint_eq (t->words->len, 5);
  assert_seg (t->words, 0, 6, 373, "Mary", TH_PH_AX);
  assert_seg (t->words, 3, 643, 882, "little", TH_PH_AX);
  assert_seg (t->words, 4, 882, 1182, "lamb", TH_PH_AX);
  for (guint i = 0; i < t->segments->len; i++)
    ck_assert_msg (has_flag (t->segments, i, TH_SEGMENT_WORD_START)
                       == (i == 0 || i == 4 || i == 7 || i == 8 || i == 12),
                   "word start at %u", i);

  /* SSML: a <break> echoed as a word only ends the word before it */
  ck_assert_uint_eq (ssml->segments->len, 0);
  ck_assert_str_eq (ssml->text, "Mary had <break time=\"300ms\"/>a little <mark "
                                "name=\"animal\"/>lamb");
  ck_assert_uint_eq (ssml->words->len, 5);
  assert_seg (ssml->words, 1, 325, 897, "had", TH_PH_AX);
  assert_seg (ssml->words, 2, 1291, 1373, "a", TH_PH_AX);
  assert_seg (ssml->words, 4, 1635, 1735, "lamb", TH_PH_AX);
}
END_TEST

START_TEST (test_polly_malformed_sample)
{
  g_autofree char *path = sample_path ("formats/polly/malformed-line.marks");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = th_timing_read_file (path, NULL, &error);

  ck_assert_ptr_null (t);
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE));
  ck_assert_msg (strstr (error->message, "Line 6") != NULL, "%s", error->message);
}
END_TEST

START_TEST (test_polly_pause)
{
  const char *marks = "{\"time\":0,\"type\":\"viseme\",\"value\":\"sil\"}\n"
                      "{\"time\":50,\"type\":\"viseme\",\"value\":\"k\"}\n"
                      "{\"time\":50.5,\"type\":\"viseme\",\"value\":\"a\"}\r\n\n"
                      "{\"time\":90,\"type\":\"ssml\",\"value\":\"x\"}\n";
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = read_exact (marks, strlen (marks), "polly", &error);

  ck_assert_ptr_nonnull (t);
  ck_assert_uint_eq (t->segments->len, 3);
  assert_seg (t->segments, 0, 0, 50, "sil", TH_PH_SIL);
  ck_assert (has_flag (t->segments, 0, TH_SEGMENT_PAUSE));
  ck_assert_int_eq (th_timing_segment (t, 1)->duration, 500000);
  ck_assert_int_eq (th_timing_segment (t, 2)->start, 50500000);
  ck_assert_ptr_null (t->text);
}
END_TEST

/* ---- JSON ----------------------------------------------------------------- */

START_TEST (test_json)
{
  g_autoptr (ThTiming) t = read_fixture ("timing/hello.json", "json");
  const ThTimingEvent *ev;

  ck_assert_int_eq (t->kind, TH_TIMING_PHONEMES);
  ck_assert_int_eq (t->alphabet, TH_ALPHABET_ESPEAK);
  ck_assert_str_eq (t->text, "hello");
  ck_assert_uint_eq (t->sample_rate, 22050);
  ck_assert_uint_eq (t->segments->len, 5);
  assert_seg (t->segments, 0, 150, 230, "h", TH_PH_HH);
  assert_seg (t->segments, 1, 230, 310, "@", TH_PH_AX);
  assert_seg (t->segments, 3, 400, 600, "oU", TH_PH_OW);
  assert_seg (t->segments, 4, 600, 800, "_", TH_PH_SIL);
  ck_assert_uint_eq (g_array_index (t->segments, ThSegment, 0).flags, TH_SEGMENT_WORD_START);
  ck_assert_uint_eq (g_array_index (t->segments, ThSegment, 1).flags, 0);
  ck_assert_uint_eq (g_array_index (t->segments, ThSegment, 3).flags, TH_SEGMENT_STRESS);
  ck_assert_uint_eq (g_array_index (t->segments, ThSegment, 4).flags, TH_SEGMENT_PAUSE);
  ck_assert_uint_eq (t->words->len, 1);
  assert_seg (t->words, 0, 150, 600, "hello", TH_PH_AX);
  ck_assert_uint_eq (t->events->len, 4);
  ev = &g_array_index (t->events, ThTimingEvent, 2);
  ck_assert_str_eq (ev->type, "phoneme");
  ck_assert_int_eq (ev->sample, 3307);
  ck_assert_int_eq (ev->text_position, 1);
  ck_assert_str_eq (ev->id, "h");
  ck_assert_ptr_null (g_array_index (t->events, ThTimingEvent, 3).id);
}
END_TEST

/* ---- malformed input ------------------------------------------------------ */

START_TEST (test_malformed_textgrid)
{
  const char *head = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\nxmin = 0\n"
                     "xmax = 1\ntiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n"
                     "        class = \"IntervalTier\"\n        name = \"phones\"\n"
                     "        xmin = 0\n        xmax = 1\n";
#define TG(rest) g_strconcat (head, rest, NULL)
  struct {
    char *text;
    ThTimingError code;
  } cases[] = {
    { TG ("intervals: size = 1\nintervals [1]:\nxmin = abc\nxmax = 1\ntext = \"a\"\n"),
      TH_TIMING_ERROR_PARSE },
    { TG ("intervals: size = 1\nintervals [1]:\nxmin = 0\nxmax = 1.2.3\ntext = \"a\"\n"),
      TH_TIMING_ERROR_PARSE },
    { TG ("intervals: size = 1\nintervals [1]:\nxmin = -0.5\nxmax = 1\ntext = \"a\"\n"),
      TH_TIMING_ERROR_VALUE },
    { TG ("intervals: size = 2\nintervals [1]:\nxmin = 0\nxmax = 0.5\ntext = \"a\"\n"
          "intervals [2]:\nxmin = 0.3\nxmax = 0.8\ntext = \"b\"\n"), TH_TIMING_ERROR_VALUE },
    { TG ("intervals: size = 1\nintervals [1]:\nxmin = 0.5\nxmax = 0.5\ntext = \"a\"\n"),
      TH_TIMING_ERROR_VALUE },
    { TG ("intervals: size = 1\nintervals [1]:\nxmin = 0\nxmax = 1\ntext = \"\xff\"\n"),
      TH_TIMING_ERROR_ENCODING },
    { TG ("intervals: size = 1\nintervals [1]:\nxmin = 0\nxmax = 1e30\ntext = \"a\"\n"),
      TH_TIMING_ERROR_VALUE },
    { TG ("intervals: size = 2000000000\n"), TH_TIMING_ERROR_PARSE },
    { TG ("intervals: size = 999999999\nintervals [1]:\nxmin = 0\n"), TH_TIMING_ERROR_PARSE },
    { TG ("intervals: size = 99999999999\n"), TH_TIMING_ERROR_PARSE },
    { TG ("intervals: size = -1\n"), TH_TIMING_ERROR_PARSE },
    { TG ("intervals: size = 1\nintervals [1]:\nxmin = 0\nxmax = 1\ntext = \"a\n"),
      TH_TIMING_ERROR_PARSE },
    { g_strdup ("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<exists>\n"
                "2000000000\n"), TH_TIMING_ERROR_PARSE },
    { g_strdup ("File type = \"ooTextFile\"\nObject class = \"Pitch 1\"\n0\n1\n"),
      TH_TIMING_ERROR_PARSE },
    { g_strdup ("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<maybe>\n"),
      TH_TIMING_ERROR_PARSE },
    { g_strdup ("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<exists>\n1\n"
                "\"PitchTier\"\n"), TH_TIMING_ERROR_PARSE },
    { g_strdup (""), TH_TIMING_ERROR_PARSE },
  };
#undef TG
  static const char odd_utf16[] = "\xff\xfe" "F\0i\0l";   /* 7 bytes: half a character */
  g_autoptr (GError) error = NULL;

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++) {
    assert_fails (cases[i].text, "textgrid", cases[i].code);
    g_free (cases[i].text);
  }
  ck_assert_ptr_null (th_timing_read_data (odd_utf16, sizeof odd_utf16 - 1, "textgrid", NULL,
                                           &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING));
}
END_TEST

START_TEST (test_malformed_lines)
{
  static const struct {
    const char *format, *text;
    ThTimingError code;
  } cases[] = {
    { "htk", "abc 100 sil\n", TH_TIMING_ERROR_PARSE },
    { "htk", "0 1.5 sil\n", TH_TIMING_ERROR_PARSE },
    { "htk", "0 100\n", TH_TIMING_ERROR_PARSE },
    { "htk", "-100 200 sil\n", TH_TIMING_ERROR_VALUE },
    { "htk", "0 200 a\n100 300 b\n", TH_TIMING_ERROR_VALUE },
    { "htk", "200 100 a\n", TH_TIMING_ERROR_VALUE },
    { "htk", "0 100 \xc3\n", TH_TIMING_ERROR_ENCODING },
    { "htk", "0 99999999999999999999 sil\n", TH_TIMING_ERROR_VALUE },
    { "htk", "0 36000000000000001 sil\n", TH_TIMING_ERROR_VALUE },
    { "htk", "", TH_TIMING_ERROR_PARSE },
    { "htk", "\n\n///\n0 100 a\n", TH_TIMING_ERROR_PARSE },
    { "grid", "abc 100 sil\n", TH_TIMING_ERROR_PARSE },
    { "grid", "0 100 sil extra\n", TH_TIMING_ERROR_PARSE },
    { "grid", "-100 200 sil\n", TH_TIMING_ERROR_VALUE },
    { "grid", "0 200 bin\n100 300 blue\n", TH_TIMING_ERROR_VALUE },
    { "grid", "0 100 \xff\n", TH_TIMING_ERROR_ENCODING },
    { "grid", "0 99999999999999 sil\n", TH_TIMING_ERROR_VALUE },
    { "grid", "", TH_TIMING_ERROR_PARSE },
    { "festival", "#\nabc 125 pau\n", TH_TIMING_ERROR_PARSE },
    { "festival", "#\n0.5 x pau\n", TH_TIMING_ERROR_PARSE },
    { "festival", "#\n0.5 125\n", TH_TIMING_ERROR_PARSE },
    { "festival", "#\n-0.5 125 pau\n", TH_TIMING_ERROR_VALUE },
    { "festival", "#\n0.5 125 a\n0.3 125 b\n", TH_TIMING_ERROR_VALUE },
    { "festival", "#\n0.5 125 \xff\n", TH_TIMING_ERROR_ENCODING },
    { "festival", "#\n1e20 125 pau\n", TH_TIMING_ERROR_VALUE },
    { "festival", "separator ;\n0.5 125 pau\n", TH_TIMING_ERROR_PARSE },
    { "festival", "", TH_TIMING_ERROR_PARSE },
    { "polly", "{\"time\":\"abc\",\"type\":\"viseme\",\"value\":\"p\"}\n", TH_TIMING_ERROR_PARSE },
    { "polly", "{\"type\":\"viseme\",\"value\":\"p\"}\n", TH_TIMING_ERROR_PARSE },
    { "polly", "{\"time\":5,\"value\":\"p\"}\n", TH_TIMING_ERROR_PARSE },
    { "polly", "{\"time\":5,\"type\":\"viseme\"}\n", TH_TIMING_ERROR_PARSE },
    { "polly", "[1, 2]\n", TH_TIMING_ERROR_PARSE },
    { "polly", "{\"time\":-5,\"type\":\"viseme\",\"value\":\"p\"}\n", TH_TIMING_ERROR_VALUE },
    { "polly", "{\"time\":100,\"type\":\"viseme\",\"value\":\"p\"}\n"
               "{\"time\":50,\"type\":\"viseme\",\"value\":\"t\"}\n", TH_TIMING_ERROR_VALUE },
    { "polly", "{\"time\":0,\"type\":\"viseme\",\"value\":\"\xff\"}\n", TH_TIMING_ERROR_ENCODING },
    { "polly", "{\"time\":1e30,\"type\":\"viseme\",\"value\":\"p\"}\n", TH_TIMING_ERROR_VALUE },
    { "polly", "{\"time\":99999999999999,\"type\":\"viseme\",\"value\":\"p\"}\n",
      TH_TIMING_ERROR_VALUE },
    { "polly", "", TH_TIMING_ERROR_PARSE },
    { "polly", "\n \n", TH_TIMING_ERROR_PARSE },
  };

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++)
    assert_fails (cases[i].text, cases[i].format, cases[i].code);
}
END_TEST

START_TEST (test_malformed_json)
{
  const char *head = "{\"format\":\"talkinghead-timing\",\"version\":1,";
#define J(rest) g_strconcat (head, rest, NULL)
  struct {
    char *text;
    ThTimingError code;
  } cases[] = {
    { J ("\"segments\":[{\"start\":\"abc\",\"end\":1,\"symbol\":\"a\"}]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[{\"start\":-1,\"end\":1,\"symbol\":\"a\"}]}"), TH_TIMING_ERROR_VALUE },
    { J ("\"segments\":[{\"start\":0,\"end\":0.5,\"symbol\":\"a\"},"
         "{\"start\":0.4,\"end\":1,\"symbol\":\"b\"}]}"), TH_TIMING_ERROR_VALUE },
    { J ("\"segments\":[{\"start\":0,\"end\":1,\"symbol\":\"\xff\"}]}"), TH_TIMING_ERROR_ENCODING },
    { J ("\"segments\":[{\"start\":0,\"end\":1e300,\"symbol\":\"a\"}]}"), TH_TIMING_ERROR_VALUE },
    { J ("\"segments\":[{\"start\":0,\"end\":1e999,\"symbol\":\"a\"}]}"), TH_TIMING_ERROR_VALUE },
    { J ("\"segments\":[{\"start_ns\":0,\"end_ns\":1.5,\"symbol\":\"a\"}]}"),
      TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[{\"start\":0,\"end\":1,\"end_ns\":2000000000,\"symbol\":\"a\"}]}"),
      TH_TIMING_ERROR_VALUE },
    { J ("\"segments\":[{\"start\":0,\"end\":1}]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[{\"end\":1,\"symbol\":\"a\"}]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[{\"start\":0,\"end\":1,\"symbol\":5}]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[{\"start\":0,\"end\":1,\"symbol\":\"a\",\"flags\":[\"loud\"]}]}"),
      TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[{\"start\":0,\"end\":1,\"symbol\":\"a\",\"flags\":\"pause\"}]}"),
      TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[{\"start\":0,\"end\":1,\"symbol\":\"a\",\"phoneme\":\"XX\"}]}"),
      TH_TIMING_ERROR_SYMBOL },
    { J ("\"segments\":[5]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":{}}"), TH_TIMING_ERROR_PARSE },
    { J ("\"kind\":\"sounds\",\"segments\":[]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"alphabet\":\"klingon\",\"segments\":[]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"sample_rate\":-1,\"segments\":[]}"), TH_TIMING_ERROR_VALUE },
    { J ("\"sample_rate\":44.1,\"segments\":[]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"text\":7,\"segments\":[]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[],\"events\":[{\"type\":\"end\"}]}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[],\"events\":[{\"type\":\"end\",\"sample\":\"x\"}]}"),
      TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[],\"words\":[{\"start\":1,\"end\":0.5,\"symbol\":\"a\"}]}"),
      TH_TIMING_ERROR_VALUE },
    { J ("}"), TH_TIMING_ERROR_PARSE },
    { J ("\"segments\":[]"), TH_TIMING_ERROR_PARSE },
    { g_strdup ("{\"format\":\"talkinghead-timing\",\"version\":2,\"segments\":[]}"),
      TH_TIMING_ERROR_PARSE },
    { g_strdup ("{\"format\":\"other\",\"version\":1,\"segments\":[]}"), TH_TIMING_ERROR_PARSE },
    { g_strdup ("{\"version\":1,\"segments\":[]}"), TH_TIMING_ERROR_PARSE },
    { g_strdup ("[]"), TH_TIMING_ERROR_PARSE },
    { g_strdup (""), TH_TIMING_ERROR_PARSE },
  };
#undef J

  for (guint i = 0; i < G_N_ELEMENTS (cases); i++) {
    assert_fails (cases[i].text, "json", cases[i].code);
    g_free (cases[i].text);
  }
}
END_TEST

START_TEST (test_read_data_errors)
{
  g_autoptr (GError) error = NULL;

  ck_assert_ptr_null (th_timing_read_data ("", 0, NULL, NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT));
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_data ("hello world\n", 12, NULL, "a.txt", &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT));
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_data ("0 1 \xff\n", 6, NULL, NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING));
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_data ("0 1\0 a\n", 7, "htk", NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING));
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_data ("\xff\xfe" "0\0 \0", 6, "htk", NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING));
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_data ("0 1 a\n", 6, "mp3", NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT));
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_file ("/nonexistent/x.lab", NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_IO));
}
END_TEST

/* Every sample cut at every byte: an error or a valid (shorter) timing, never a crash. */
START_TEST (test_truncated)
{
  const Sample *s = &samples[_i];
  g_autofree char *path = sample_file (s);
  const ThTimingReader *reader = th_timing_reader_by_name (s->format);
  gsize len;
  g_autofree char *data = load (path, &len);

  ck_assert_ptr_nonnull (reader);
  for (gsize cut = 0; cut <= len; cut++) {
    g_autoptr (GError) e1 = NULL;
    g_autoptr (GError) e2 = NULL;
    g_autoptr (ThTiming) t1 = read_exact (data, cut, s->format, &e1);
    g_autoptr (ThTiming) t2 = read_exact (data, cut, NULL, &e2);
    g_autofree char *copy = g_memdup2 (data, MAX (cut, 1));
    g_autoptr (GError) e3 = NULL;
    g_autoptr (ThTiming) t3 = NULL;

    /* the probe and the reader on their own too, as a caller of the table would */
    ck_assert_int_ge (reader->probe (copy, cut), 0);
    t3 = reader->read (copy, cut, &e3);
    ck_assert ((t3 == NULL) != (e3 == NULL));
    if (t3)
      assert_valid (t3);
  }
}
END_TEST

/* ---- detection and round trips -------------------------------------------- */

START_TEST (test_autodetect)
{
  const Sample *s = &samples[_i];
  g_autofree char *path = sample_file (s);
  gsize len;
  g_autofree char *data = load (path, &len);
  g_autoptr (ThTiming) by_name = read_ok (path, s->format);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) blind = th_timing_read_data (data, len, NULL, NULL, &error);
  const ThTimingReader *const *readers = th_timing_readers ();
  const ThTimingReader *mine = th_timing_reader_by_name (s->format);
  int my_score = mine->probe (data, len);

  /* the content alone decides, without the file name */
  ck_assert_msg (blind != NULL, "%s: %s", path, error ? error->message : "");
  assert_timings_equal (by_name, blind);
  for (guint i = 0; readers[i]; i++)
    if (readers[i] != mine)
      ck_assert_msg (readers[i]->probe (data, len) < my_score, "%s: %s probes %d >= %s %d",
                     path, readers[i]->name, readers[i]->probe (data, len), s->format,
                     my_score);
}
END_TEST

START_TEST (test_autodetect_extension)
{
  /* HTK and GRID share a syntax: implausible lengths for both leave it to the name */
  const char *lines = "0 10 a\n10 20 b\n";
  gsize len = strlen (lines);
  g_autoptr (ThTiming) as_grid = th_timing_read_data (lines, len, NULL, "x.align", NULL);
  g_autoptr (ThTiming) as_htk = th_timing_read_data (lines, len, NULL, "dir.x/x.lab", NULL);
  g_autoptr (ThTiming) neither = th_timing_read_data (lines, len, "auto", NULL, NULL);
  const char *htk = "0 1500000 sil\n1500000 2300000 HH\n";
  g_autoptr (ThTiming) plausible = th_timing_read_data (htk, strlen (htk), NULL, "x.align", NULL);

  ck_assert_ptr_nonnull (as_grid);
  ck_assert_int_eq (as_grid->kind, TH_TIMING_WORDS);
  ck_assert_int_eq (th_timing_end (as_grid), 20 * 40000);
  ck_assert_int_eq (as_htk->kind, TH_TIMING_PHONEMES);
  ck_assert_int_eq (th_timing_end (as_htk), 20 * 100);
  ck_assert_int_eq (neither->kind, TH_TIMING_PHONEMES);
  /* content beats the name where the lengths tell */
  ck_assert_int_eq (plausible->kind, TH_TIMING_PHONEMES);
  ck_assert_ptr_nonnull (th_timing_reader_by_name ("TextGrid"));
  ck_assert_ptr_null (th_timing_reader_by_name ("wav"));
}
END_TEST

START_TEST (test_roundtrip)
{
  const Sample *s = &samples[_i];
  g_autofree char *path = sample_file (s);
  g_autoptr (ThTiming) t = read_ok (path, s->format);
  g_autofree char *json = th_timing_to_json (t);
  g_autofree char *grid = th_timing_to_textgrid (t);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) from_json = th_timing_read_data (json, strlen (json), NULL, NULL, &error);
  g_autoptr (ThTiming) from_grid = th_timing_read_data (grid, strlen (grid), NULL, NULL, &error);
  /* TextGrid has no stress marks, and Polly's visemes come back as phone labels */
  gboolean same_alphabet = t->kind != TH_TIMING_VISEMES;

  ck_assert_msg (from_json != NULL, "%s", error ? error->message : "");
  ck_assert_msg (from_grid != NULL, "%s", error ? error->message : "");
  assert_timings_equal (t, from_json);
  assert_arrays_equal (t->segments, from_grid->segments, same_alphabet,
                       same_alphabet ? ~(guint) TH_SEGMENT_STRESS : 0);
  assert_arrays_equal (t->words, from_grid->words, TRUE, ~(guint) TH_SEGMENT_STRESS);
  if (same_alphabet) {
    ck_assert_int_eq (from_grid->kind, t->kind);
    /* a TextGrid names no alphabet: espeak's symbols are guessed as espeak or
     * as SAMPA, whichever knows more of them (the phonemes compare equal above) */
    if (t->alphabet == TH_ALPHABET_ESPEAK)
      ck_assert (from_grid->alphabet == TH_ALPHABET_ESPEAK
                 || from_grid->alphabet == TH_ALPHABET_SAMPA);
    else
      ck_assert_int_eq (from_grid->alphabet, t->alphabet);
  }
}
END_TEST

/* Odd ns times near the 1000-hour limit survive both writers exactly. */
START_TEST (test_roundtrip_long)
{
  g_autoptr (ThTiming) t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_IPA);
  g_autofree char *json = NULL, *grid = NULL;
  g_autoptr (ThTiming) a = NULL;
  g_autoptr (ThTiming) b = NULL;
  g_autoptr (GError) error = NULL;
  gint64 start = TH_TIMING_MAX_TIME - 1000 * TH_SECOND;

  t->text = g_strdup ("quote \" and \\ back");
  t->sample_rate = 16000;
  ck_assert (th_timing_append (t, 1, 2, "a", TH_SEGMENT_STRESS, NULL));
  for (guint i = 0; i < 50; i++) {
    ck_assert (th_timing_append (t, start, 333333333 + i, i % 2 ? "ɑ" : "say \"x\"", 0, NULL));
    start += 333333333 + i + 7;
  }
  th_timing_add_event (t, "end", G_MAXINT64, -1, NULL);
  json = th_timing_to_json (t);
  grid = th_timing_to_textgrid (t);
  a = th_timing_read_data (json, strlen (json), "json", NULL, &error);
  ck_assert_msg (a != NULL, "%s", error->message);
  b = th_timing_read_data (grid, strlen (grid), "textgrid", NULL, &error);
  ck_assert_msg (b != NULL, "%s", error->message);
  assert_timings_equal (t, a);
  assert_arrays_equal (t->segments, b->segments, TRUE, ~(guint) TH_SEGMENT_STRESS);
}
END_TEST

START_TEST (test_files)
{
  g_autoptr (GError) error = NULL;
  g_autofree char *dir = g_dir_make_tmp ("test-timing-XXXXXX", &error);
  g_autofree char *tg = g_build_filename (dir, "out.TextGrid", NULL);
  g_autofree char *js = g_build_filename (dir, "out.json", NULL);
  g_autofree char *txt = g_build_filename (dir, "out.txt", NULL);
  g_autofree char *big = g_build_filename (dir, "big.lab", NULL);
  g_autoptr (ThTiming) t = read_sample ("formats/textgrid/mfa-words-and-ipa-phones.TextGrid",
                                        NULL);
  g_autoptr (ThTiming) a = NULL;
  g_autoptr (ThTiming) b = NULL;
  int fd;

  ck_assert_ptr_nonnull (dir);
  ck_assert (th_timing_write_file (t, tg, NULL, &error));
  ck_assert (th_timing_write_file (t, js, "auto", &error));
  ck_assert (th_timing_write_file (t, txt, "json", &error));
  a = read_ok (tg, NULL);
  b = read_ok (js, NULL);
  assert_timings_equal (t, a);
  assert_timings_equal (t, b);
  ck_assert (!th_timing_write_file (t, txt, NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT));
  g_clear_error (&error);
  ck_assert (!th_timing_write_file (t, "/nonexistent/dir/x.json", NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_IO));
  g_clear_error (&error);
  /* a (sparse) file past 256 MiB is refused before it is read */
  fd = g_open (big, O_WRONLY | O_CREAT, 0644);
  ck_assert_int_ge (fd, 0);
  ck_assert_int_eq (ftruncate (fd, (off_t) 257 * 1024 * 1024), 0);
  close (fd);
  ck_assert_ptr_null (th_timing_read_file (big, NULL, &error));
  ck_assert (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_IO));
  g_unlink (big);
  g_unlink (tg);
  g_unlink (js);
  g_unlink (txt);
  g_rmdir (dir);
}
END_TEST

static Suite *
timing_suite (void)
{
  Suite *s = suite_create ("timing");
  TCase *core = tcase_create ("core");
  TCase *frames = tcase_create ("frames");
  TCase *readers = tcase_create ("readers");
  TCase *malformed = tcase_create ("malformed");
  TCase *io = tcase_create ("detection-and-round-trips");
  int n = (int) G_N_ELEMENTS (samples);

  tcase_add_test (core, test_append_checks);
  tcase_add_test (core, test_frame_rate_parse);
  tcase_add_test (core, test_events_and_alphabet);
  tcase_add_test (core, test_parse_seconds);
  tcase_add_test (core, test_format_seconds);
  suite_add_tcase (s, core);

  tcase_add_test (frames, test_frame_time_exact);
  tcase_add_test (frames, test_sample_frames);
  tcase_add_test (frames, test_sample_grid_frames);
  suite_add_tcase (s, frames);

  tcase_set_timeout (readers, 120);
  tcase_add_test (readers, test_textgrid_mfa);
  tcase_add_test (readers, test_textgrid_short_and_gaps);
  tcase_add_test (readers, test_textgrid_utf16_and_points);
  tcase_add_test (readers, test_textgrid_bom_and_writer);
  tcase_add_test (readers, test_htk);
  tcase_add_test (readers, test_festival_and_mary);
  tcase_add_test (readers, test_grid_sample);
  tcase_add_test (readers, test_grid_all);
  tcase_add_test (readers, test_polly);
  tcase_add_test (readers, test_polly_malformed_sample);
  tcase_add_test (readers, test_polly_pause);
  tcase_add_test (readers, test_json);
  suite_add_tcase (s, readers);

  tcase_set_timeout (malformed, 300);
  tcase_add_test (malformed, test_malformed_textgrid);
  tcase_add_test (malformed, test_malformed_lines);
  tcase_add_test (malformed, test_malformed_json);
  tcase_add_test (malformed, test_read_data_errors);
  tcase_add_loop_test (malformed, test_truncated, 0, n);
  suite_add_tcase (s, malformed);

  tcase_set_timeout (io, 120);
  tcase_add_loop_test (io, test_autodetect, 0, n);
  tcase_add_test (io, test_autodetect_extension);
  tcase_add_loop_test (io, test_roundtrip, 0, n);
  tcase_add_test (io, test_roundtrip_long);
  tcase_add_test (io, test_files);
  suite_add_tcase (s, io);
  return s;
}

int
main (void)
{
  SRunner *runner = srunner_create (timing_suite ());
  int failed;

  srunner_run_all (runner, CK_NORMAL);
  failed = srunner_ntests_failed (runner);
  srunner_free (runner);
  return failed == 0 ? 0 : 1;
}
