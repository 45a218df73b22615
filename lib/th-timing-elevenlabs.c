/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-elevenlabs.c: ElevenLabs "text to speech with timestamps" character
 * alignment, the JSON response of /v1/text-to-speech/{voice_id}/with-timestamps:
 *
 *   {"audio_base64": "...",
 *    "alignment": {"characters": ["H", "i", " ", ...],
 *                  "character_start_times_seconds": [0.0, 0.07, ...],
 *                  "character_end_times_seconds": [0.07, 0.12, ...]},
 *    "normalized_alignment": { the same for the normalized text }}
 *
 * The normalized alignment is read where there is one: it is the text as spoken
 * ("twenty" for "20"). An object with the three arrays at the top (the alignment
 * saved on its own) is read too. Characters are no phonemes: runs of characters
 * between white space are words, from the start of their first letter to the end
 * of their last (punctuation around a word is not part of it). The result is a
 * word timing (kind TH_TIMING_WORDS) as GRID alignments are, aligned inside the
 * words to give phonemes; timing->text is the characters joined.
 */
#include "th-timing-vendor-json.h"

#include <string.h>

typedef struct {
  JsonArray *chars, *starts, *ends;
  guint n;
} Alignment;

static gboolean
get_array (JsonObject *obj, const char *name, JsonArray **out, GError **error)
{
  JsonNode *node = json_object_get_member (obj, name);

  if (!node || !JSON_NODE_HOLDS_ARRAY (node)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "alignment: \"%s\" is missing or not an array", name);
    return FALSE;
  }
  *out = json_node_get_array (node);
  return TRUE;
}

static gboolean
find_alignment (JsonNode *root, Alignment *a, GError **error)
{
  static const char *const names[] = { "normalized_alignment", "alignment" };
  JsonObject *obj, *al = NULL;

  if (!JSON_NODE_HOLDS_OBJECT (root)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "not a JSON object");
    return FALSE;
  }
  obj = json_node_get_object (root);
  for (guint i = 0; i < G_N_ELEMENTS (names) && !al; i++) {
    JsonNode *node = json_object_get_member (obj, names[i]);
    if (node && JSON_NODE_HOLDS_OBJECT (node))
      al = json_node_get_object (node);
  }
  if (!al && json_object_has_member (obj, "characters"))
    al = obj;
  if (!al) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "no \"alignment\" or \"normalized_alignment\" object (a "
                         "with-timestamps response)");
    return FALSE;
  }
  if (!get_array (al, "characters", &a->chars, error)
      || !get_array (al, "character_start_times_seconds", &a->starts, error)
      || !get_array (al, "character_end_times_seconds", &a->ends, error))
    return FALSE;
  a->n = json_array_get_length (a->chars);
  if (json_array_get_length (a->starts) != a->n || json_array_get_length (a->ends) != a->n) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "alignment: %u characters but %u start and %u end times", a->n,
                 json_array_get_length (a->starts), json_array_get_length (a->ends));
    return FALSE;
  }
  return TRUE;
}

/* Character I: its text and times, checked. */
static gboolean
read_char (const Alignment *a, guint i, const char **text, gint64 *start, gint64 *end,
           GError **error)
{
  double s, e;

  *text = th_vendor_json_string (json_array_get_element (a->chars, i));
  if (!*text) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Character %u is not a string", i + 1);
    return FALSE;
  }
  if (!th_vendor_json_number (json_array_get_element (a->starts, i), &s)
      || !th_vendor_json_number (json_array_get_element (a->ends, i), &e)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Character %u: a start or end time is not a number", i + 1);
    return FALSE;
  }
  if (!th_timing_seconds_to_ns (s, start, error) || !th_timing_seconds_to_ns (e, end, error)) {
    g_prefix_error (error, "Character %u: ", i + 1);
    return FALSE;
  }
  if (*start < 0 || *end < *start) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "Character %u: negative time, or it ends before it starts", i + 1);
    return FALSE;
  }
  return TRUE;
}

static gboolean
is_space (const char *text)
{
  return text[0] == '\0' || g_unichar_isspace (g_utf8_get_char (text));
}

static gboolean
is_punct (const char *text)
{
  return g_unichar_ispunct (g_utf8_get_char (text));
}

/* The word of the characters [FIRST, LAST) of A, without punctuation around it. */
static gboolean
add_word (ThTiming *timing, const Alignment *a, guint first, guint last, GError **error)
{
  g_autoptr (GString) word = g_string_new (NULL);
  gint64 start = -1, end = 0;
  guint lead = first, trail = last;

  while (lead < trail && is_punct (json_array_get_string_element (a->chars, lead)))
    lead++;
  while (trail > lead && is_punct (json_array_get_string_element (a->chars, trail - 1)))
    trail--;
  if (lead == trail)
    return TRUE;
  for (guint i = lead; i < trail; i++) {
    const char *text;
    gint64 s, e;

    if (!read_char (a, i, &text, &s, &e, error))
      return FALSE;
    g_string_append (word, text);
    if (start < 0)
      start = s;
    end = MAX (end, e);
  }
  if (end <= start)
    return TRUE;    /* a word that lasts no time */
  if (!th_timing_append (timing, start, end - start, word->str, TH_SEGMENT_WORD_START, error)
      || !th_timing_append_word (timing, start, end - start, word->str, error)) {
    g_prefix_error (error, "Character %u (\"%s\"): ", lead + 1, word->str);
    return FALSE;
  }
  return TRUE;
}

static gboolean
build_timing (ThTiming *timing, const Alignment *a, GError **error)
{
  g_autoptr (GString) text = g_string_new (NULL);
  guint word_start = 0;

  for (guint i = 0; i <= a->n; i++) {
    const char *c;
    gint64 s, e;

    if (i < a->n) {
      if (!read_char (a, i, &c, &s, &e, error))
        return FALSE;
      g_string_append (text, c);
      if (!is_space (c))
        continue;
    }
    if (!add_word (timing, a, word_start, i, error))
      return FALSE;
    word_start = i + 1;
  }
  g_strstrip (text->str);
  if (text->str[0])
    timing->text = g_strdup (text->str);
  return TRUE;
}

static ThTiming *
elevenlabs_read (const char *data, gsize len, GError **error)
{
  g_autoptr (JsonNode) root = NULL;
  g_autoptr (ThTiming) timing = NULL;
  Alignment a;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  root = th_vendor_json_parse (data, len, 1, error);
  if (!root || !find_alignment (root, &a, error))
    return NULL;
  timing = th_timing_new (TH_TIMING_WORDS, TH_ALPHABET_AUTO);
  if (!build_timing (timing, &a, error))
    return NULL;
  if (timing->segments->len == 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No words in the alignment");
    return NULL;
  }
  return g_steal_pointer (&timing);
}

/* A JSON object with character start times (after the audio, so anywhere). */
static int
elevenlabs_probe (const char *data, gsize len)
{
  if (th_vendor_json_first_char (data, len) != '{')
    return 0;
  return th_vendor_json_contains (data, len, 0, "\"character_start_times_seconds\"") ? 95 : 0;
}

const ThTimingReader th_timing_reader_elevenlabs = {
  .name = "elevenlabs",
  .description = "ElevenLabs with-timestamps character alignment (JSON response)",
  .extensions = (const char *const[]) { "json", NULL },
  .probe = elevenlabs_probe,
  .read = elevenlabs_read,
};
