/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-polly.c: Amazon Polly speech marks (JSON lines).
 *
 *   {"time":6,"type":"word","start":0,"end":4,"value":"Mary"}
 *   {"time":6,"type":"viseme","value":"p"}
 *
 * "time" is in ms. Viseme marks become the segments (kind TH_TIMING_VISEMES, alphabet
 * TH_ALPHABET_POLLY_VISEME, "sil" a pause), each lasting until the next viseme mark.
 * Polly gives no end time, so the last viseme lasts TH_TIMING_LAST_MARK_DURATION
 * (100 ms). Word marks fill timing->words the same way (the last word ends with the
 * last viseme, or after 100 ms); words that are SSML tags Polly echoes ("<break
 * time=...>") only end the word before them. Sentence marks give timing->text
 * (several are joined with a space); "ssml" and unknown marks are ignored. Marks at
 * the same time as the next one of their type last no time and are dropped.
 */
#include "th-timing.h"

#include <json-glib/json-glib.h>
#include <string.h>

typedef struct {
  gint64 time;    /* ns */
  char *value;
  guint line;
} Mark;

static void
mark_clear (gpointer data)
{
  g_free (((Mark *) data)->value);
}

typedef struct {
  GArray *visemes, *words;   /* of Mark */
  GString *text;
} Marks;

static gboolean
mark_time (JsonObject *obj, gint64 *ns, GError **error)
{
  JsonNode *node = json_object_get_member (obj, "time");
  GType type = node && JSON_NODE_HOLDS_VALUE (node) ? json_node_get_value_type (node) : 0;

  if (type == G_TYPE_INT64) {
    gint64 ms = json_node_get_int (node);
    if (ms < 0 || ms > TH_TIMING_MAX_TIME / 1000000) {
      g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                   "time %" G_GINT64_FORMAT " ms is negative or past 1000 hours", ms);
      return FALSE;
    }
    *ns = ms * 1000000;
    return TRUE;
  }
  if (type == G_TYPE_DOUBLE) {
    if (!th_timing_seconds_to_ns (json_node_get_double (node) / 1000., ns, error))
      return FALSE;
    if (*ns < 0) {
      g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE, "negative time");
      return FALSE;
    }
    return TRUE;
  }
  g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                       "\"time\" is missing or not a number");
  return FALSE;
}

static const char *
string_member (JsonObject *obj, const char *name)
{
  JsonNode *node = json_object_get_member (obj, name);
  if (!node || !JSON_NODE_HOLDS_VALUE (node) || json_node_get_value_type (node) != G_TYPE_STRING)
    return NULL;
  return json_node_get_string (node);
}

/* Adds MARK to LIST, whose times must not go backwards. */
static gboolean
add_mark (GArray *list, gint64 time, const char *value, guint line, GError **error)
{
  Mark mark = { time, g_strdup (value), line };

  if (list->len > 0 && time < g_array_index (list, Mark, list->len - 1).time) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                         "time goes back before the previous mark of its type");
    g_free (mark.value);
    return FALSE;
  }
  g_array_append_val (list, mark);
  return TRUE;
}

static gboolean
read_mark (Marks *marks, JsonParser *parser, const char *line, guint lineno, GError **error)
{
  JsonNode *root;
  JsonObject *obj;
  const char *type, *value;
  gint64 time;

  if (!th_timing_check_json (line, strlen (line), lineno, error)
      || !json_parser_load_from_data (parser, line, -1, error))
    return FALSE;
  root = json_parser_get_root (parser);
  if (!root || !JSON_NODE_HOLDS_OBJECT (root)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "not a JSON object");
    return FALSE;
  }
  obj = json_node_get_object (root);
  if (!mark_time (obj, &time, error))
    return FALSE;
  type = string_member (obj, "type");
  value = string_member (obj, "value");
  if (!type) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "\"type\" is missing or not a string");
    return FALSE;
  }
  if (!value && (strcmp (type, "viseme") == 0 || strcmp (type, "word") == 0
                 || strcmp (type, "sentence") == 0)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "%s mark without a string \"value\"", type);
    return FALSE;
  }
  if (strcmp (type, "viseme") == 0)
    return add_mark (marks->visemes, time, value, lineno, error);
  if (strcmp (type, "word") == 0)
    return add_mark (marks->words, time, value, lineno, error);
  if (strcmp (type, "sentence") == 0) {
    if (marks->text->len > 0)
      g_string_append_c (marks->text, ' ');
    g_string_append (marks->text, value);
  }
  return TRUE;
}

/* Where mark I of LIST ends: at the next mark, the last one at LAST_END. */
static gint64
mark_end (const GArray *list, guint i, gint64 last_end)
{
  if (i + 1 < list->len)
    return g_array_index (list, Mark, i + 1).time;
  return last_end;
}

static gboolean
build_timing (ThTiming *timing, const Marks *marks, GError **error)
{
  gint64 vis_end = 0;

  for (guint i = 0; i < marks->visemes->len; i++) {
    const Mark *m = &g_array_index (marks->visemes, Mark, i);
    gint64 end = mark_end (marks->visemes, i, m->time + TH_TIMING_LAST_MARK_DURATION);

    if (end > m->time && !th_timing_append (timing, m->time, end - m->time, m->value, 0, error)) {
      g_prefix_error (error, "Line %u: ", m->line);
      return FALSE;
    }
  }
  vis_end = th_timing_end (timing);
  for (guint i = 0; i < marks->words->len; i++) {
    const Mark *m = &g_array_index (marks->words, Mark, i);
    gint64 end = mark_end (marks->words, i,
                           vis_end > m->time ? vis_end : m->time + TH_TIMING_LAST_MARK_DURATION);

    if (end == m->time || m->value[0] == '<' || th_timing_is_pause_label (m->value))
      continue;
    if (!th_timing_append_word (timing, m->time, end - m->time, m->value, error)) {
      g_prefix_error (error, "Line %u: ", m->line);
      return FALSE;
    }
  }
  th_timing_mark_word_starts (timing);
  return TRUE;
}

static gboolean
read_lines (Marks *marks, char **lines, GError **error)
{
  g_autoptr (JsonParser) parser = json_parser_new_immutable ();

  for (guint i = 0; lines[i]; i++) {
    g_strstrip (lines[i]);
    if (lines[i][0] == '\0')
      continue;
    if (!read_mark (marks, parser, lines[i], i + 1, error)) {
      /* json-glib's own errors have another domain: ours says "parse" */
      if (*error && (*error)->domain != TH_TIMING_ERROR) {
        GError *e = g_error_new (TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "%s",
                                 (*error)->message);
        g_clear_error (error);
        g_propagate_error (error, e);
      }
      /* th_timing_check_json's messages name the line (and column) already */
      if (!g_str_has_prefix ((*error)->message, "Line "))
        g_prefix_error (error, "Line %u: ", i + 1);
      return FALSE;
    }
  }
  return TRUE;
}

static ThTiming *
polly_read (const char *data, gsize len, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  g_auto (GStrv) lines = NULL;
  g_autofree char *text = NULL;
  Marks marks;
  gboolean ok;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  if (!th_timing_check_utf8 (data, len, error))
    return NULL;
  text = g_strndup (data, len);
  lines = g_strsplit (text, "\n", -1);
  marks.visemes = g_array_new (FALSE, TRUE, sizeof (Mark));
  marks.words = g_array_new (FALSE, TRUE, sizeof (Mark));
  g_array_set_clear_func (marks.visemes, mark_clear);
  g_array_set_clear_func (marks.words, mark_clear);
  marks.text = g_string_new (NULL);

  timing = th_timing_new (TH_TIMING_VISEMES, TH_ALPHABET_POLLY_VISEME);
  ok = read_lines (&marks, lines, error);
  if (ok && marks.visemes->len + marks.words->len == 0 && marks.text->len == 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No speech marks");
    ok = FALSE;
  }
  ok = ok && build_timing (timing, &marks, error);
  if (ok && marks.text->len > 0)
    timing->text = g_strdup (marks.text->str);
  g_array_unref (marks.visemes);
  g_array_unref (marks.words);
  g_string_free (marks.text, TRUE);
  return ok ? g_steal_pointer (&timing) : NULL;
}

/* A first line like {"time":0,"type":"sentence",...}. */
static int
polly_probe (const char *data, gsize len)
{
  gsize n = 0;
  g_autofree char *line = NULL;

  while (n < len && g_ascii_isspace (data[n]))
    n++;
  data += n;
  len -= n;
  for (n = 0; n < len && n < 4096 && data[n] != '\n'; n++)
    ;
  line = g_strndup (data, n);
  if (line[0] != '{' || !strstr (line, "\"time\"") || !strstr (line, "\"type\""))
    return 0;
  return 90;
}

const ThTimingReader th_timing_reader_polly = {
  .name = "polly",
  .description = "Amazon Polly speech marks (JSON lines; viseme, word and sentence marks)",
  .extensions = (const char *const[]) { "marks", "jsonl", NULL },
  .probe = polly_probe,
  .read = polly_read,
};
