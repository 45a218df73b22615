/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-google.c: Google Cloud Text-to-Speech timepoints, the JSON response of
 * text:synthesize (v1beta1) with enableTimePointing ["SSML_MARK"]:
 *
 *   {"audioContent": "...", "timepoints": [{"markName": "Hello", "timeSeconds": 0.05},
 *    {"markName": "world", "timeSeconds": 0.42}], "audioConfig": {...}}
 *
 * Google reports only the <mark> tags of the SSML: where each mark was reached.
 * With a mark before every word (named after it) the marks are word starts, and
 * each word lasts until the next mark; the last one lasts
 * TH_TIMING_LAST_MARK_DURATION unless a closing mark ends it. Marks named as pauses
 * ("sil", "_", "") are no words but end the word before them. The result is a word
 * timing (kind TH_TIMING_WORDS) as GRID alignments are: aligned inside the words
 * to give phonemes. Proto3 JSON leaves out default values, so a missing timeSeconds
 * is 0 and a missing markName "". snake_case names (mark_name) are read too.
 */
#include "th-timing-vendor-json.h"

typedef struct {
  gint64 time;          /* ns */
  const char *name;     /* owned by the JSON tree */
} Mark;

static gboolean
read_mark (JsonNode *node, Mark *mark, GError **error)
{
  JsonObject *obj;
  JsonNode *time, *name;
  double seconds = 0;

  if (!JSON_NODE_HOLDS_OBJECT (node)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "a timepoint must be a JSON object");
    return FALSE;
  }
  obj = json_node_get_object (node);
  time = th_vendor_json_member (obj, "timeSeconds");
  name = th_vendor_json_member (obj, "markName");
  if (time && !th_vendor_json_number (time, &seconds)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "\"timeSeconds\" is not a number");
    return FALSE;
  }
  if (name && !th_vendor_json_string (name)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "\"markName\" is not a string");
    return FALSE;
  }
  if (!th_timing_seconds_to_ns (seconds, &mark->time, error))
    return FALSE;
  if (mark->time < 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                         "\"timeSeconds\" is negative");
    return FALSE;
  }
  mark->name = name ? th_vendor_json_string (name) : "";
  return TRUE;
}

static gboolean
build_timing (ThTiming *timing, const Mark *marks, guint n, GError **error)
{
  for (guint i = 0; i < n; i++) {
    gint64 end = i + 1 < n ? marks[i + 1].time : marks[i].time + TH_TIMING_LAST_MARK_DURATION;

    if (end == marks[i].time || th_timing_is_pause_label (marks[i].name))
      continue;
    if (!th_timing_append (timing, marks[i].time, end - marks[i].time, marks[i].name,
                           TH_SEGMENT_WORD_START, error)
        || !th_timing_append_word (timing, marks[i].time, end - marks[i].time, marks[i].name,
                                   error)) {
      g_prefix_error (error, "Timepoint %u: ", i + 1);
      return FALSE;
    }
  }
  return TRUE;
}

static ThTiming *
google_read (const char *data, gsize len, GError **error)
{
  g_autoptr (JsonNode) root = NULL;
  g_autoptr (ThTiming) timing = NULL;
  g_autofree Mark *marks = NULL;
  JsonNode *points;
  JsonArray *array;
  guint n;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  root = th_vendor_json_parse (data, len, 1, error);
  if (!root)
    return NULL;
  points = JSON_NODE_HOLDS_OBJECT (root)
               ? th_vendor_json_member (json_node_get_object (root), "timepoints") : NULL;
  if (!points || !JSON_NODE_HOLDS_ARRAY (points)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "no \"timepoints\" array (a synthesize response object with it)");
    return NULL;
  }
  array = json_node_get_array (points);
  n = json_array_get_length (array);
  if (n == 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No timepoints: synthesize SSML with <mark> tags and "
                         "enableTimePointing [\"SSML_MARK\"]");
    return NULL;
  }
  marks = g_new0 (Mark, n);
  for (guint i = 0; i < n; i++) {
    if (!read_mark (json_array_get_element (array, i), &marks[i], error)) {
      g_prefix_error (error, "Timepoint %u: ", i + 1);
      return NULL;
    }
    if (i > 0 && marks[i].time < marks[i - 1].time) {
      g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                   "Timepoint %u: timeSeconds goes back before the previous timepoint", i + 1);
      return NULL;
    }
  }
  timing = th_timing_new (TH_TIMING_WORDS, TH_ALPHABET_AUTO);
  if (!build_timing (timing, marks, n, error))
    return NULL;
  if (timing->segments->len == 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No words: every timepoint is a pause mark or lasts no time");
    return NULL;
  }
  return g_steal_pointer (&timing);
}

/* A JSON object with a "timepoints" member (after the audio, so anywhere). */
static int
google_probe (const char *data, gsize len)
{
  if (th_vendor_json_first_char (data, len) != '{')
    return 0;
  return th_vendor_json_contains (data, len, 0, "\"timepoints\"") ? 90 : 0;
}

const ThTimingReader th_timing_reader_google = {
  .name = "google",
  .description = "Google Cloud Text-to-Speech timepoints of SSML marks (synthesize response)",
  .extensions = (const char *const[]) { "json", NULL },
  .probe = google_probe,
  .read = google_read,
};
