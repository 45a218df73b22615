/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-azure.c: Azure Speech viseme and word-boundary events, as the Speech
 * SDK reports them (VisemeReceived, WordBoundary) and programs save them: a JSON
 * array of event objects, or JSON lines (one event a line).
 *
 *   {"AudioOffset": 500000, "VisemeId": 21}
 *   {"AudioOffset": 500000, "Duration": 3125000, "Text": "Mary",
 *    "BoundaryType": "WordBoundary"}
 *
 * AudioOffset is in ticks of 100 ns. Member names are matched ignoring case and
 * underscores (C#/C++ "AudioOffset", JavaScript "audioOffset", Python
 * "audio_offset"). An event with a VisemeId is a viseme, one with a Text a boundary.
 *
 * Visemes become the segments (kind TH_TIMING_VISEMES, alphabet
 * TH_ALPHABET_AZURE_VISEME, ID 0 silence), each lasting until the next one; the last
 * lasts TH_TIMING_LAST_MARK_DURATION (Azure ends with a viseme 0 anyway). Word
 * boundaries fill timing->words with their Duration (ticks, or a .NET TimeSpan
 * "hh:mm:ss.fffffff"), cut at the next word's start; without a Duration a word lasts
 * until the next one. Punctuation boundaries are skipped, sentence boundaries give
 * timing->text. Word boundaries without visemes give a word timing (kind
 * TH_TIMING_WORDS) as GRID alignments do: aligned inside the words to give phonemes.
 */
#include "th-timing-vendor-json.h"

#include <string.h>

#define TICK G_GINT64_CONSTANT (100)   /* ns */

typedef struct {
  gint64 start, duration;   /* ns; duration 0 = until the next one */
  char *value;              /* viseme ID as a string, or the word */
  char *where;              /* "Event 3" or "Line 3", for messages */
} Event;

static void
event_clear (gpointer data)
{
  Event *e = data;
  g_free (e->value);
  g_free (e->where);
}

typedef struct {
  GArray *visemes, *words;  /* of Event */
  GString *text;            /* the sentences */
} Events;

static gboolean
ticks_to_ns (gint64 ticks, gint64 *ns, const char *what, GError **error)
{
  if (ticks < 0 || ticks > TH_TIMING_MAX_TIME / TICK) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "%s %" G_GINT64_FORMAT " ticks is negative or past 1000 hours", what, ticks);
    return FALSE;
  }
  *ns = ticks * TICK;
  return TRUE;
}

/* A .NET TimeSpan as System.Text.Json writes it: "[d.]hh:mm:ss[.fffffff]". */
static gboolean
parse_timespan (const char *text, gint64 *ns, GError **error)
{
  g_auto (GStrv) parts = g_strsplit (text, ":", -1);
  gint64 days = 0, hours, minutes, sec_ns;
  const char *h = parts[0], *dot;

  if (g_strv_length (parts) != 3)
    goto bad;
  dot = strchr (h, '.');
  if (dot) {
    if (!th_timing_parse_int (h, dot - h, 10000, &days, NULL))
      goto bad;
    h = dot + 1;
  }
  if (!th_timing_parse_int (h, strlen (h), 23, &hours, NULL) || hours < 0
      || !th_timing_parse_int (parts[1], strlen (parts[1]), 59, &minutes, NULL) || minutes < 0
      || !th_timing_parse_seconds (parts[2], strlen (parts[2]), &sec_ns, NULL) || sec_ns < 0
      || sec_ns >= 60 * TH_SECOND || days < 0)
    goto bad;
  *ns = ((days * 24 + hours) * 60 + minutes) * 60 * TH_SECOND + sec_ns;
  if (*ns > TH_TIMING_MAX_TIME) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "Duration \"%s\" is past 1000 hours", text);
    return FALSE;
  }
  return TRUE;
bad:
  g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
               "Duration \"%s\" is not a TimeSpan (hh:mm:ss.fffffff)", text);
  return FALSE;
}

static gboolean
read_duration (JsonObject *obj, gint64 *ns, GError **error)
{
  JsonNode *node = th_vendor_json_member (obj, "Duration");
  const char *text = th_vendor_json_string (node);
  gint64 ticks;

  *ns = 0;
  if (!node)
    return TRUE;
  if (text)
    return parse_timespan (text, ns, error);
  if (!th_vendor_json_int (node, &ticks)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "\"Duration\" is neither ticks (an integer) nor a TimeSpan string");
    return FALSE;
  }
  return ticks_to_ns (ticks, ns, "Duration", error);
}

typedef enum { BOUNDARY_WORD, BOUNDARY_PUNCTUATION, BOUNDARY_SENTENCE } Boundary;

/* BoundaryType as a name ("WordBoundary", "Word") or the SDK enum's number. */
static gboolean
read_boundary_type (JsonObject *obj, Boundary *type, GError **error)
{
  static const char *const names[] = { "word", "punctuation", "sentence" };
  JsonNode *node = th_vendor_json_member (obj, "BoundaryType");
  const char *text = th_vendor_json_string (node);
  gint64 number;

  *type = BOUNDARY_WORD;
  if (!node)
    return TRUE;
  if (th_vendor_json_int (node, &number) && number >= 0 && number < 3) {
    *type = number;
    return TRUE;
  }
  for (guint i = 0; text && i < G_N_ELEMENTS (names); i++) {
    gsize n = strlen (names[i]);
    if (g_ascii_strncasecmp (text, names[i], n) == 0
        && (text[n] == '\0' || g_ascii_strcasecmp (text + n, "boundary") == 0)) {
      *type = i;
      return TRUE;
    }
  }
  g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                       "\"BoundaryType\" is not WordBoundary, PunctuationBoundary or "
                       "SentenceBoundary (or 0, 1, 2)");
  return FALSE;
}

/* Appends to LIST, whose starts must not go backwards. */
static gboolean
add_event (GArray *list, gint64 start, gint64 duration, char *value, const char *where,
           GError **error)
{
  Event e = { start, duration, value, g_strdup (where) };

  if (list->len > 0 && start < g_array_index (list, Event, list->len - 1).start) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                         "AudioOffset goes back before the previous event of its kind");
    event_clear (&e);
    return FALSE;
  }
  g_array_append_val (list, e);
  return TRUE;
}

static gboolean
read_event (Events *events, JsonNode *node, const char *where, GError **error)
{
  JsonObject *obj;
  JsonNode *viseme, *text_node;
  const char *text;
  gint64 ticks, start, id, duration;
  Boundary type;

  if (!JSON_NODE_HOLDS_OBJECT (node)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "an event must be a JSON object");
    return FALSE;
  }
  obj = json_node_get_object (node);
  if (!th_vendor_json_int (th_vendor_json_member (obj, "AudioOffset"), &ticks)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "\"AudioOffset\" (ticks of 100 ns) is missing or not an integer");
    return FALSE;
  }
  if (!ticks_to_ns (ticks, &start, "AudioOffset", error))
    return FALSE;
  viseme = th_vendor_json_member (obj, "VisemeId");
  text_node = th_vendor_json_member (obj, "Text");
  if (viseme) {
    if (!th_vendor_json_int (viseme, &id) || id < 0 || id > 21) {
      g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                           "\"VisemeId\" is not an Azure viseme ID (an integer 0 .. 21)");
      return FALSE;
    }
    return add_event (events->visemes, start, 0,
                      g_strdup_printf ("%" G_GINT64_FORMAT, id), where, error);
  }
  text = th_vendor_json_string (text_node);
  if (!text_node || !text) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         text_node ? "\"Text\" is not a string"
                                   : "neither a viseme (VisemeId) nor a boundary (Text)");
    return FALSE;
  }
  if (!read_boundary_type (obj, &type, error) || !read_duration (obj, &duration, error))
    return FALSE;
  if (type == BOUNDARY_SENTENCE) {
    if (events->text->len > 0)
      g_string_append_c (events->text, ' ');
    g_string_append (events->text, text);
    return TRUE;
  }
  if (type == BOUNDARY_PUNCTUATION || text[0] == '\0')
    return TRUE;
  return add_event (events->words, start, duration, g_strdup (text), where, error);
}

/* EVENTS in one of the two layouts: a JSON array, or one object a line. */
static gboolean
read_events (Events *events, const char *data, gsize len, GError **error)
{
  if (th_vendor_json_first_char (data, len) == '[') {
    g_autoptr (JsonNode) root = th_vendor_json_parse (data, len, 1, error);
    JsonArray *array;

    if (!root)
      return FALSE;
    if (!JSON_NODE_HOLDS_ARRAY (root)) {
      g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                           "not a JSON array of events");
      return FALSE;
    }
    array = json_node_get_array (root);
    for (guint i = 0; i < json_array_get_length (array); i++) {
      g_autofree char *where = g_strdup_printf ("Event %u", i + 1);
      if (!read_event (events, json_array_get_element (array, i), where, error)) {
        g_prefix_error (error, "%s: ", where);
        return FALSE;
      }
    }
    return TRUE;
  } else {
    g_autofree char *text = g_strndup (data, len);
    g_auto (GStrv) lines = g_strsplit (text, "\n", -1);

    for (guint i = 0; lines[i]; i++) {
      g_autofree char *where = g_strdup_printf ("Line %u", i + 1);
      g_autoptr (JsonNode) node = NULL;

      g_strstrip (lines[i]);
      if (lines[i][0] == '\0')
        continue;
      node = th_vendor_json_parse (lines[i], strlen (lines[i]), i + 1, error);
      if (!node)
        return FALSE;   /* the message names the line */
      if (!read_event (events, node, where, error)) {
        g_prefix_error (error, "%s: ", where);
        return FALSE;
      }
    }
    return TRUE;
  }
}

static gboolean
build_timing (ThTiming *timing, const Events *ev, GError **error)
{
  gboolean words_only = ev->visemes->len == 0;
  gint64 vis_end;

  for (guint i = 0; i < ev->visemes->len; i++) {
    const Event *e = &g_array_index (ev->visemes, Event, i);
    gint64 end = i + 1 < ev->visemes->len ? g_array_index (ev->visemes, Event, i + 1).start
                                           : e->start + TH_TIMING_LAST_MARK_DURATION;

    if (end > e->start && !th_timing_append (timing, e->start, end - e->start, e->value, 0,
                                             error)) {
      g_prefix_error (error, "%s: ", e->where);
      return FALSE;
    }
  }
  vis_end = th_timing_end (timing);
  for (guint i = 0; i < ev->words->len; i++) {
    const Event *e = &g_array_index (ev->words, Event, i);
    gint64 next = i + 1 < ev->words->len ? g_array_index (ev->words, Event, i + 1).start : -1;
    gint64 end;

    if (e->duration > 0)
      end = e->start + e->duration;
    else if (next >= 0)
      end = next;
    else
      end = vis_end > e->start ? vis_end : e->start + TH_TIMING_LAST_MARK_DURATION;
    /* a word may be reported to last past the next word's start: cut it there */
    if (next >= 0 && end > next)
      end = next;
    if (end <= e->start)
      continue;
    if ((words_only && !th_timing_append (timing, e->start, end - e->start, e->value,
                                          TH_SEGMENT_WORD_START, error))
        || !th_timing_append_word (timing, e->start, end - e->start, e->value, error)) {
      g_prefix_error (error, "%s: ", e->where);
      return FALSE;
    }
  }
  if (!words_only)
    th_timing_mark_word_starts (timing);
  return TRUE;
}

static ThTiming *
azure_read (const char *data, gsize len, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  Events ev;
  gboolean ok;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  if (!th_timing_check_utf8 (data, len, error))
    return NULL;
  ev.visemes = g_array_new (FALSE, TRUE, sizeof (Event));
  ev.words = g_array_new (FALSE, TRUE, sizeof (Event));
  g_array_set_clear_func (ev.visemes, event_clear);
  g_array_set_clear_func (ev.words, event_clear);
  ev.text = g_string_new (NULL);

  ok = read_events (&ev, data, len, error);
  if (ok && ev.visemes->len + ev.words->len == 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No viseme or word boundary events (subscribe to VisemeReceived "
                         "and WordBoundary)");
    ok = FALSE;
  }
  if (ok) {
    if (ev.visemes->len > 0)
      timing = th_timing_new (TH_TIMING_VISEMES, TH_ALPHABET_AZURE_VISEME);
    else
      timing = th_timing_new (TH_TIMING_WORDS, TH_ALPHABET_AUTO);
    ok = build_timing (timing, &ev, error);
  }
  if (ok && ev.text->len > 0)
    timing->text = g_strdup (ev.text->str);
  g_array_unref (ev.visemes);
  g_array_unref (ev.words);
  g_string_free (ev.text, TRUE);
  return ok ? g_steal_pointer (&timing) : NULL;
}

/* A JSON array or object that names AudioOffset early on. */
static int
azure_probe (const char *data, gsize len)
{
  char c = th_vendor_json_first_char (data, len);

  if (c != '[' && c != '{')
    return 0;
  if (th_vendor_json_contains (data, len, 4096, "\"audiooffset\"")
      || th_vendor_json_contains (data, len, 4096, "\"audio_offset\""))
    return 90;
  return 0;
}

const ThTimingReader th_timing_reader_azure = {
  .name = "azure",
  .description = "Azure Speech SDK viseme and word-boundary events (JSON array or lines)",
  .extensions = (const char *const[]) { "json", "jsonl", NULL },
  .probe = azure_probe,
  .read = azure_read,
};
