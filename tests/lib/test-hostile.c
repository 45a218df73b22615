/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Regression tests of issue 14 (hostile input): every reproducer fails with its own
 * clear message (what, where), through auto-detection and its forced reader, never
 * a crash (run under UBSan/ASan in CI), a hang or json-glib's raw text. */
#include <string.h>

#include "th-check.h"
#include "th-phoneme.h"
#include "th-stream.h"
#include "th-timing.h"

static char *
fixture_path (const char *name)
{
  const char *fixtures = g_getenv ("TH_FIXTURES");
  return g_build_filename (fixtures ? fixtures : "tests/fixtures", "hostile", name, NULL);
}

/* The message must not be json-glib's own ("<data>:1:5: Parse error", "scanner: ..."). */
static void
assert_clear_message (const GError *error, const char *want)
{
  ck_assert_ptr_nonnull (error);
  ck_assert_msg (strstr (error->message, want) != NULL, "“%s” lacks “%s”", error->message, want);
  ck_assert_msg (strstr (error->message, "<data>") == NULL && strstr (error->message, "scanner") == NULL
                     && strstr (error->message, "Parse error") == NULL,
                 "raw json-glib message: %s", error->message);
}

static const struct {
  const char *file, *format; /* the reader a user would force */
  int code;                  /* ThTimingError */
  const char *message;
} fixtures[] = {
  { "htk-int64-min.lab", "htk", TH_TIMING_ERROR_VALUE, "Line 1, column 1: -9223372036854775807 is out of range" },
  { "grid-int64-min.align", "grid", TH_TIMING_ERROR_VALUE, "Line 1, column 1: -9223372036854775807 is out of range" },
  { "json-start-ns-int64-min.json", "json", TH_TIMING_ERROR_VALUE, "segments[0].start_ns: -9223372036854775808 ns is out of range" },
  { "json-end-ns-int64-max.json", "json", TH_TIMING_ERROR_VALUE, "segments[0].end_ns: 9223372036854775807 ns is out of range" },
  { "polly-lone-surrogate.marks", "polly", TH_TIMING_ERROR_PARSE, "Line 2, column 52: \\uD800 is half a UTF-16 surrogate pair" },
  { "json-lone-surrogate.json", "json", TH_TIMING_ERROR_PARSE, "Line 1, column 53: \\uDC00 is the second half" },
  { "json-nul-escape.json", "json", TH_TIMING_ERROR_PARSE, "Line 1, column 86: \\u0000 (NUL) is not allowed" },
  { "json-trailing-comma.json", "json", TH_TIMING_ERROR_PARSE, "Line 1, column 89: a comma before “]”" },
  { "polly-syntax.marks", "polly", TH_TIMING_ERROR_PARSE, "Line 2, column 27: expected “,” or “}”, found “\"”" },
  { "textgrid-xmax-nan.TextGrid", "textgrid", TH_TIMING_ERROR_PARSE, "Line 5, column 8: “nan” is no value" },
  { "textgrid-utf16le-no-bom.TextGrid", "textgrid", TH_TIMING_ERROR_ENCODING, "UTF-16 without a byte-order mark" },
  { "json-start-ns-only-int64-min.json", "json", TH_TIMING_ERROR_VALUE, "segments[0].start_ns: -9223372036854775808 ns is out of range" },
};

START_TEST (test_fixture)
{
  g_autofree char *path = fixture_path (fixtures[_i].file);
  g_autoptr (GError) detected = NULL, forced = NULL;
  g_autoptr (ThTiming) a = th_timing_read_file (path, NULL, &detected);
  g_autoptr (ThTiming) b = th_timing_read_file (path, fixtures[_i].format, &forced);

  ck_assert_ptr_null (a);
  ck_assert_ptr_null (b);
  ck_assert_error_matches (forced, TH_TIMING_ERROR, fixtures[_i].code);
  assert_clear_message (forced, fixtures[_i].message);
  /* detection picks the same reader, so the same message */
  ck_assert_str_eq (detected->message, forced->message);
}
END_TEST

/* What a reader accepts, both writers write so that it reads back. */
START_TEST (test_written_reads_back)
{
  g_autofree char *path = fixture_path ("grid-unit-separator.align");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = th_timing_read_file (path, NULL, &error);
  g_autofree char *json = NULL, *grid = NULL;

  ck_assert_msg (t != NULL, "%s", error ? error->message : "");
  ck_assert_ptr_nonnull (strchr (g_array_index (t->segments, ThSegment, 0).symbol, '\x1f'));
  json = th_timing_to_json (t);
  grid = th_timing_to_textgrid (t);
  {
    g_autoptr (ThTiming) a = th_timing_read_data (json, strlen (json), NULL, NULL, &error);
    ck_assert_msg (a != NULL, "JSON: %s", error ? error->message : "");
    ck_assert_str_eq (g_array_index (a->segments, ThSegment, 0).symbol,
                      g_array_index (t->segments, ThSegment, 0).symbol);
  }
  {
    g_autoptr (ThTiming) b = th_timing_read_data (grid, strlen (grid), NULL, NULL, &error);
    ck_assert_msg (b != NULL, "TextGrid: %s", error ? error->message : "");
    ck_assert_str_eq (g_array_index (b->segments, ThSegment, 0).symbol,
                      g_array_index (t->segments, ThSegment, 0).symbol);
  }
}
END_TEST

/* Nesting 74k levels deep (200 KB) overflowed the stack inside json-glib. */
START_TEST (test_deep_nesting)
{
  const gsize depth = 74000;
  GString *json = g_string_new ("{\"format\":\"talkinghead-timing\",\"version\":1,\"x\":");
  GString *polly = g_string_new ("{\"time\":0,\"type\":\"word\",\"value\":");
  g_autoptr (GError) error = NULL;

  for (gsize i = 0; i < depth; i++) {
    g_string_append_c (json, '[');
    g_string_append (polly, "{\"a\":");
  }
  ck_assert_ptr_null (th_timing_read_data (json->str, json->len, NULL, NULL, &error));
  assert_clear_message (error, "Line 1, column 111: JSON nested deeper than 64 levels");
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_data (polly->str, polly->len, NULL, NULL, &error));
  assert_clear_message (error, "Line 1, column 348: JSON nested deeper than 64 levels");
  g_clear_error (&error);
  /* 64 levels are still JSON the reader reads (and rejects for its content) */
  g_string_truncate (json, 0);
  g_string_append (json, "{\"format\":\"talkinghead-timing\",\"version\":1,\"segments\":[],\"x\":");
  for (guint i = 0; i < 62; i++)
    g_string_append_c (json, '[');
  for (guint i = 0; i < 62; i++)
    g_string_append_c (json, ']');
  g_string_append_c (json, '}');
  {
    g_autoptr (ThTiming) t = th_timing_read_data (json->str, json->len, "json", NULL, &error);
    ck_assert_msg (t != NULL, "%s", error ? error->message : "");
  }
  g_string_free (json, TRUE);
  g_string_free (polly, TRUE);
}
END_TEST

/* A label of 100k digits: the lookup stripped and rehashed one digit at a time (10 s). */
START_TEST (test_long_label)
{
  g_autofree char *digits = g_strnfill (100000, '7');
  g_autofree char *lab = g_strdup_printf ("0 1500000 sil\n1500000 2300000 HH%s\n", digits);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) t = NULL;
  ThPhoneme ph;

  ck_assert (!th_phoneme_lookup (TH_ALPHABET_ESPEAK, digits, &ph, &error));
  ck_assert_error_matches (error, TH_PHONEME_ERROR, TH_PHONEME_ERROR_UNKNOWN);
  assert_clear_message (error, "of 100000 bytes is longer than any phoneme");
  ck_assert_int_lt ((int) strlen (error->message), 200);
  g_clear_error (&error);
  /* the file reads (the label is an unknown phoneme, the neutral fallback) */
  t = th_timing_read_data (lab, strlen (lab), "htk", NULL, &error);
  ck_assert_msg (t != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (t->segments->len, 2);
}
END_TEST

/* stat says 0 bytes for /dev/zero: the size limit must hold on what is read. */
START_TEST (test_unbounded_device)
{
  g_autoptr (GError) error = NULL;

  if (!g_file_test ("/dev/zero", G_FILE_TEST_EXISTS))
    return;
  ck_assert_ptr_null (th_timing_read_file ("/dev/zero", NULL, &error));
  ck_assert_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_IO);
  assert_clear_message (error, "larger than 256 MiB");
  g_clear_error (&error);
  ck_assert_ptr_null (th_timing_read_file ("/", NULL, &error));
  assert_clear_message (error, "it is a folder");
}
END_TEST

/* Strict JSON in both JSON readers: what json-glib let through. */
START_TEST (test_json_syntax)
{
  static const struct {
    const char *text, *message;
  } cases[] = {
    { "{\"time\":01,\"type\":\"viseme\",\"value\":\"p\"}", "column 10: a number with a leading zero" },
    { "{\"time\":0,\"type\":\"vis\\x\",\"value\":\"p\"}", "column 22: \\ followed by “x” is no JSON escape" },
    { "{\"time\":0,\"type\":\"viseme\",\"value\":\"p\"} x", "column 40: “x” after the end" },
    { "{\"time\":0,\"type\":\"viseme\",\"value\":\"p", "column 37: expected the closing “\"”" },
    { "{\"time\":0,\"type\":\"viseme\",\"value\":tru}", "column 35: expected a value" },
    { "{\"time\":-,\"type\":\"viseme\",\"value\":\"p\"}", "column 10: expected a digit, found “,”" },
    { "{\"time\":1.,\"type\":\"viseme\",\"value\":\"p\"}", "column 11: expected a digit after the decimal point" },
    { "{\"time\":0,\"type\":\"viseme\",\"value\":\"\\ud83d\\ude00\"}", NULL }, /* a pair is fine */
  };
  for (guint i = 0; i < G_N_ELEMENTS (cases); i++) {
    g_autoptr (GError) error = NULL;
    g_autoptr (ThTiming) t = th_timing_read_data (cases[i].text, strlen (cases[i].text), "polly",
                                                  NULL, &error);
    if (cases[i].message == NULL) {
      ck_assert_msg (t != NULL, "%s: %s", cases[i].text, error ? error->message : "");
      ck_assert (g_utf8_validate (g_array_index (t->segments, ThSegment, 0).symbol, -1, NULL));
      continue;
    }
    ck_assert_msg (t == NULL, "%s was read", cases[i].text);
    assert_clear_message (error, cases[i].message);
    ck_assert (g_str_has_prefix (error->message, "Line 1, "));
  }
}
END_TEST

/* The element streams' payloads: what unitselect and mouthcompositor refuse, and why. */
START_TEST (test_stream_records)
{
  ThPhonemeRecord p, in = { .flags = 0 };
  ThMouthUnitRecord u, unit = { .unit = 5, .phoneme = 3 };
  g_autoptr (GError) error = NULL;

  g_strlcpy (in.symbol, "tʃ", sizeof in.symbol);
  ck_assert (th_phoneme_record_read (&in, sizeof in, &p, &error));
  ck_assert_str_eq (p.symbol, "tʃ");
  ck_assert (!th_phoneme_record_read (&in, sizeof in - 1, &p, &error));
  assert_clear_message (error, "A phoneme record is 32 bytes, this one 31");
  g_clear_error (&error);
  memset (in.symbol, 'a', sizeof in.symbol);
  ck_assert (!th_phoneme_record_read (&in, sizeof in, &p, &error));
  assert_clear_message (error, "not NUL-terminated");
  g_clear_error (&error);
  memcpy (in.symbol, "\xc3(", 3);
  ck_assert (!th_phoneme_record_read (&in, sizeof in, &p, &error));
  assert_clear_message (error, "not UTF-8");
  g_clear_error (&error);

  ck_assert (th_mouth_unit_record_read (&unit, sizeof unit, 6, &u, &error));
  ck_assert_uint_eq (u.unit, 5);
  ck_assert (!th_mouth_unit_record_read (&unit, sizeof unit, 5, &u, &error));
  assert_clear_message (error, "Unit 5 is not in the speaker database (5 units)");
  g_clear_error (&error);
  unit.unit = TH_UNIT_REST;
  unit.phoneme = TH_N_PHONEMES;
  ck_assert (!th_mouth_unit_record_read (&unit, sizeof unit, 5, &u, &error));
  assert_clear_message (error, "is not in the phoneme set");
}
END_TEST

static Suite *
hostile_suite (void)
{
  Suite *s = suite_create ("hostile");
  TCase *tc = tcase_create ("timing");
  tcase_add_loop_test (tc, test_fixture, 0, G_N_ELEMENTS (fixtures));
  tcase_add_test (tc, test_written_reads_back);
  tcase_add_test (tc, test_deep_nesting);
  tcase_add_test (tc, test_long_label);
  tcase_add_test (tc, test_unbounded_device);
  tcase_add_test (tc, test_json_syntax);
  tcase_add_test (tc, test_stream_records);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (hostile_suite)
