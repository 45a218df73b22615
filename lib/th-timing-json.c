/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-json.c: the project's own timing format (docs/timing-json.md).
 *
 * Times are written twice: "start"/"end" in seconds for people and other programs,
 * and "start_ns"/"end_ns" as integers, which the reader prefers, so that a round
 * trip is exact to the ns at any length (a double holds ns exactly only up to about
 * 100 days). The reader checks every member's type.
 */
#include "th-timing.h"

#include <json-glib/json-glib.h>
#include <math.h>
#include <string.h>

#define FORMAT_NAME "talkinghead-timing"
#define FORMAT_VERSION 1

static const char *const kind_names[] = { "phonemes", "words", "visemes" };

static const struct {
  const char *name;
  ThSegmentFlags flag;
} flag_names[] = {
  { "word-start", TH_SEGMENT_WORD_START },
  { "stress", TH_SEGMENT_STRESS },
  { "pause", TH_SEGMENT_PAUSE },
};

/* ---- reader: typed access with the member's path in the message --------- */

static gboolean
type_error (GError **error, const char *path, const char *member, const char *expected)
{
  g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "%s%s%s: expected %s", path,
               *path ? "." : "", member, expected);
  return FALSE;
}

static GType
value_type (JsonNode *node)
{
  return node && JSON_NODE_HOLDS_VALUE (node) ? json_node_get_value_type (node) : G_TYPE_INVALID;
}

/* *OUT is NULL when the member is absent (or null, where NULLABLE). */
static gboolean
get_string (JsonObject *obj, const char *path, const char *member, gboolean required,
            gboolean nullable, const char **out, GError **error)
{
  JsonNode *node = json_object_get_member (obj, member);

  *out = NULL;
  if (!node || (nullable && JSON_NODE_HOLDS_NULL (node)))
    return required ? type_error (error, path, member, "a string") : TRUE;
  if (value_type (node) != G_TYPE_STRING)
    return type_error (error, path, member, "a string");
  *out = json_node_get_string (node);
  return TRUE;
}

/* *PRESENT tells an absent member from a given one (then *OUT = 0). */
static gboolean
get_int (JsonObject *obj, const char *path, const char *member, gboolean *present,
         gint64 *out, GError **error)
{
  JsonNode *node = json_object_get_member (obj, member);

  *out = 0;
  *present = node != NULL;
  if (!node)
    return TRUE;
  if (value_type (node) != G_TYPE_INT64)
    return type_error (error, path, member, "an integer");
  *out = json_node_get_int (node);
  return TRUE;
}

static gboolean
get_number (JsonObject *obj, const char *path, const char *member, gboolean *present,
            double *out, GError **error)
{
  JsonNode *node = json_object_get_member (obj, member);
  GType type = value_type (node);

  *out = 0;
  *present = node != NULL;
  if (!node)
    return TRUE;
  if (type == G_TYPE_INT64)
    *out = (double) json_node_get_int (node);
  else if (type == G_TYPE_DOUBLE)
    *out = json_node_get_double (node);
  else
    return type_error (error, path, member, "a number");
  return TRUE;
}

/* The array MEMBER, NULL (and no error) when absent. */
static JsonArray *
get_array (JsonObject *obj, const char *member, gboolean *ok, GError **error)
{
  JsonNode *node = json_object_get_member (obj, member);

  *ok = TRUE;
  if (!node)
    return NULL;
  if (!JSON_NODE_HOLDS_ARRAY (node)) {
    *ok = type_error (error, "", member, "an array");
    return NULL;
  }
  return json_node_get_array (node);
}

/* A time: "NAME_ns" when present, else "NAME" in seconds; both must agree. */
static gboolean
get_time (JsonObject *obj, const char *path, const char *name, gint64 *ns, GError **error)
{
  g_autofree char *ns_name = g_strconcat (name, "_ns", NULL);
  gboolean has_s, has_ns;
  double seconds;
  gint64 from_s;

  if (!get_int (obj, path, ns_name, &has_ns, ns, error)
      || !get_number (obj, path, name, &has_s, &seconds, error))
    return FALSE;
  if (!has_s && !has_ns)
    return type_error (error, path, name, "a time (seconds, or integer ns in \"_ns\")");
  /* bounded here, so that differences of times (end - start) cannot overflow */
  if (has_ns && (*ns < -TH_TIMING_MAX_TIME || *ns > TH_TIMING_MAX_TIME)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "%s.%s: %" G_GINT64_FORMAT " ns is out of range (the limit is 1000 hours)",
                 path, ns_name, *ns);
    return FALSE;
  }
  if (!has_s)
    return TRUE;
  if (!th_timing_seconds_to_ns (seconds, &from_s, error)) {
    g_prefix_error (error, "%s.%s: ", path, name);
    return FALSE;
  }
  /* |from_s| is bounded, *ns is any integer: compare without overflow */
  if (has_ns && (*ns < from_s - TH_TIMING_TOLERANCE || *ns > from_s + TH_TIMING_TOLERANCE)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "%s: \"%s\" and \"%s\" disagree (edit both or remove one)", path, name,
                 ns_name);
    return FALSE;
  }
  if (!has_ns)
    *ns = from_s;
  return TRUE;
}

static gboolean
get_flags (JsonObject *obj, const char *path, guint *flags, GError **error)
{
  JsonNode *node = json_object_get_member (obj, "flags");
  JsonArray *array;

  *flags = 0;
  if (!node)
    return TRUE;
  if (!JSON_NODE_HOLDS_ARRAY (node))
    return type_error (error, path, "flags", "an array of strings");
  array = json_node_get_array (node);
  for (guint i = 0; i < json_array_get_length (array); i++) {
    JsonNode *el = json_array_get_element (array, i);
    gsize k;

    if (value_type (el) != G_TYPE_STRING)
      return type_error (error, path, "flags", "an array of strings");
    for (k = 0; k < G_N_ELEMENTS (flag_names); k++)
      if (strcmp (json_node_get_string (el), flag_names[k].name) == 0)
        break;
    if (k == G_N_ELEMENTS (flag_names)) {
      g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "%s.flags: unknown flag \"%s\"",
                   path, json_node_get_string (el));
      return FALSE;
    }
    *flags |= flag_names[k].flag;
  }
  return TRUE;
}

/* Element I of the array NAME ("segments" or "words") into TIMING. The flags and a
 * given "phoneme" are taken as written, so that a written timing reads back equal. */
static gboolean
read_segment (ThTiming *timing, JsonNode *node, const char *name, guint i, GError **error)
{
  g_autofree char *path = g_strdup_printf ("%s[%u]", name, i);
  gboolean words = strcmp (name, "words") == 0;
  GArray *array = words ? timing->words : timing->segments;
  const char *symbol, *phoneme_name;
  gint64 start, end;
  guint flags;
  ThSegment *seg;
  ThPhoneme ph;

  if (!JSON_NODE_HOLDS_OBJECT (node))
    return type_error (error, name, "[]", "objects");
  if (!get_time (json_node_get_object (node), path, "start", &start, error)
      || !get_time (json_node_get_object (node), path, "end", &end, error)
      || !get_string (json_node_get_object (node), path, "symbol", TRUE, FALSE, &symbol, error)
      || !get_string (json_node_get_object (node), path, "phoneme", FALSE, TRUE, &phoneme_name,
                      error)
      || !get_flags (json_node_get_object (node), path, &flags, error))
    return FALSE;
  if (phoneme_name && !th_phoneme_lookup (TH_ALPHABET_INTERNAL, phoneme_name, &ph, NULL)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_SYMBOL,
                 "%s.phoneme: \"%s\" is no phoneme name", path, phoneme_name);
    return FALSE;
  }
  if (!(words ? th_timing_append_word_full (timing, start, end - start, symbol, flags, error)
              : th_timing_append (timing, start, end - start, symbol, flags, error))) {
    g_prefix_error (error, "%s: ", path);
    return FALSE;
  }
  seg = &g_array_index (array, ThSegment, array->len - 1);
  seg->flags = flags;
  if (phoneme_name)
    seg->phoneme = ph;
  return TRUE;
}

static gboolean
read_segments (ThTiming *timing, JsonObject *root, const char *name, gboolean required,
               GError **error)
{
  gboolean ok;
  JsonArray *array = get_array (root, name, &ok, error);

  if (!ok)
    return FALSE;
  if (!array)
    return required ? type_error (error, "", name, "an array") : TRUE;
  for (guint i = 0; i < json_array_get_length (array); i++)
    if (!read_segment (timing, json_array_get_element (array, i), name, i, error))
      return FALSE;
  return TRUE;
}

static gboolean
read_event (ThTiming *timing, JsonNode *node, guint i, GError **error)
{
  g_autofree char *path = g_strdup_printf ("events[%u]", i);
  const char *type, *id;
  gint64 sample, text_position;
  gboolean has_sample, has_pos;
  JsonObject *obj;

  if (!JSON_NODE_HOLDS_OBJECT (node))
    return type_error (error, "events", "[]", "objects");
  obj = json_node_get_object (node);
  if (!get_string (obj, path, "type", TRUE, FALSE, &type, error)
      || !get_int (obj, path, "sample", &has_sample, &sample, error)
      || !get_int (obj, path, "text_position", &has_pos, &text_position, error)
      || !get_string (obj, path, "id", FALSE, TRUE, &id, error))
    return FALSE;
  if (!has_sample)
    return type_error (error, path, "sample", "an integer");
  th_timing_add_event (timing, type, sample, text_position, id);
  return TRUE;
}

static gboolean
read_events (ThTiming *timing, JsonObject *root, GError **error)
{
  gboolean ok;
  JsonArray *array = get_array (root, "events", &ok, error);

  for (guint i = 0; ok && array && i < json_array_get_length (array); i++)
    ok = read_event (timing, json_array_get_element (array, i), i, error);
  return ok;
}

static gboolean
kind_from_name (const char *name, ThTimingKind *kind)
{
  for (guint k = 0; k < G_N_ELEMENTS (kind_names); k++) {
    if (strcmp (name, kind_names[k]) == 0) {
      *kind = k;
      return TRUE;
    }
  }
  return FALSE;
}

static gboolean
read_header (JsonObject *root, ThTimingKind *kind, ThAlphabet *alphabet, gboolean *guess,
             GError **error)
{
  const char *format, *kind_name, *alphabet_name;
  gboolean has_version;
  gint64 version;

  if (!get_string (root, "", "format", TRUE, FALSE, &format, error)
      || !get_int (root, "", "version", &has_version, &version, error)
      || !get_string (root, "", "kind", FALSE, FALSE, &kind_name, error)
      || !get_string (root, "", "alphabet", FALSE, FALSE, &alphabet_name, error))
    return FALSE;
  if (strcmp (format, FORMAT_NAME) != 0 || !has_version || version != FORMAT_VERSION) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Not %s version %d (format \"%s\", version %" G_GINT64_FORMAT ")",
                 FORMAT_NAME, FORMAT_VERSION, format, has_version ? version : 0);
    return FALSE;
  }
  *kind = TH_TIMING_PHONEMES;
  if (kind_name && !kind_from_name (kind_name, kind)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "kind: unknown kind \"%s\"",
                 kind_name);
    return FALSE;
  }
  *alphabet = TH_ALPHABET_AUTO;
  *guess = alphabet_name == NULL;
  if (alphabet_name && !th_alphabet_from_name (alphabet_name, alphabet)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "alphabet: unknown alphabet \"%s\"", alphabet_name);
    return FALSE;
  }
  return TRUE;
}

static ThTiming *
timing_from_root (JsonObject *root, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  ThTimingKind kind;
  ThAlphabet alphabet;
  gboolean guess, has_rate;
  const char *text;
  gint64 rate;

  if (!read_header (root, &kind, &alphabet, &guess, error)
      || !get_string (root, "", "text", FALSE, TRUE, &text, error)
      || !get_int (root, "", "sample_rate", &has_rate, &rate, error))
    return NULL;
  if (rate < 0 || rate > G_MAXINT32) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "sample_rate: %" G_GINT64_FORMAT " is out of range", rate);
    return NULL;
  }
  timing = th_timing_new (kind, alphabet);
  timing->text = g_strdup (text);
  timing->sample_rate = (guint) rate;
  if (!read_segments (timing, root, "segments", TRUE, error)
      || !read_segments (timing, root, "words", FALSE, error)
      || !read_events (timing, root, error))
    return NULL;
  if (guess && kind == TH_TIMING_PHONEMES)
    th_timing_set_alphabet (timing, th_timing_guess_alphabet (timing));
  return g_steal_pointer (&timing);
}

static ThTiming *
json_read (const char *data, gsize len, GError **error)
{
  g_autoptr (JsonParser) parser = json_parser_new_immutable ();
  g_autoptr (GError) local = NULL;
  JsonNode *root;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  if (!th_timing_check_utf8 (data, len, error) || !th_timing_check_json (data, len, 1, error))
    return NULL;
  if (!json_parser_load_from_data (parser, data, (gssize) len, &local)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "%s", local->message);
    return NULL;
  }
  root = json_parser_get_root (parser);
  if (!root || !JSON_NODE_HOLDS_OBJECT (root)) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "Not a JSON object");
    return NULL;
  }
  return timing_from_root (json_node_get_object (root), error);
}

static int
json_probe (const char *data, gsize len)
{
  gsize n = 0;

  while (n < len && g_ascii_isspace (data[n]))
    n++;
  if (n == len || data[n] != '{')
    return 0;
  return g_strstr_len (data, MIN (len, 4096), "\"" FORMAT_NAME "\"") ? 100 : 5;
}

/* ---- writer ------------------------------------------------------------- */

/* json-glib 1.6 writes 3e-09 as "3e-09.0", which is no JSON: step to a neighbouring
 * double, whose 17 digits keep a '.' (the exact time is in "_ns" anyway). */
static double
json_safe_double (double v)
{
  char buf[G_ASCII_DTOSTR_BUF_SIZE];

  for (;;) {
    g_ascii_dtostr (buf, sizeof buf, v);
    if (!strchr (buf, 'e') || strchr (buf, '.'))
      return v;
    v = nextafter (v, G_MAXDOUBLE);
  }
}

/* OUT with a newline, and U+001F escaped: json-glib 1.6 escapes the control
 * characters below U+001F but writes that one raw, which is no JSON (the fuzzer
 * found it in a label). The byte 0x1F is no part of any other UTF-8 character and
 * outside strings the generator writes none, so every one is a string's. */
static char *
escape_unit_separator (const char *out)
{
  GString *text = g_string_sized_new (strlen (out) + 2);
  for (const char *p = out; *p; p++) {
    if (*p == '\x1f')
      g_string_append (text, "\\u001f");
    else
      g_string_append_c (text, *p);
  }
  g_string_append_c (text, '\n');
  return g_string_free (text, FALSE);
}

static void
add_time (JsonBuilder *b, const char *name, gint64 ns)
{
  g_autofree char *ns_name = g_strconcat (name, "_ns", NULL);

  json_builder_set_member_name (b, name);
  json_builder_add_double_value (b, json_safe_double ((double) ns / 1e9));
  json_builder_set_member_name (b, ns_name);
  json_builder_add_int_value (b, ns);
}

static void
add_segments (JsonBuilder *b, const char *name, const GArray *segments)
{
  json_builder_set_member_name (b, name);
  json_builder_begin_array (b);
  for (guint i = 0; i < segments->len; i++) {
    const ThSegment *seg = &g_array_index (segments, ThSegment, i);

    json_builder_begin_object (b);
    add_time (b, "start", seg->start);
    add_time (b, "end", seg->start + seg->duration);
    json_builder_set_member_name (b, "symbol");
    json_builder_add_string_value (b, seg->symbol);
    json_builder_set_member_name (b, "phoneme");
    json_builder_add_string_value (b, th_phoneme_name (seg->phoneme));
    if (seg->flags) {
      json_builder_set_member_name (b, "flags");
      json_builder_begin_array (b);
      for (gsize k = 0; k < G_N_ELEMENTS (flag_names); k++)
        if (seg->flags & flag_names[k].flag)
          json_builder_add_string_value (b, flag_names[k].name);
      json_builder_end_array (b);
    }
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
}

static void
add_events (JsonBuilder *b, const GArray *events)
{
  json_builder_set_member_name (b, "events");
  json_builder_begin_array (b);
  for (guint i = 0; i < events->len; i++) {
    const ThTimingEvent *ev = &g_array_index (events, ThTimingEvent, i);

    json_builder_begin_object (b);
    json_builder_set_member_name (b, "type");
    json_builder_add_string_value (b, ev->type);
    json_builder_set_member_name (b, "sample");
    json_builder_add_int_value (b, ev->sample);
    json_builder_set_member_name (b, "text_position");
    json_builder_add_int_value (b, ev->text_position);
    if (ev->id) {
      json_builder_set_member_name (b, "id");
      json_builder_add_string_value (b, ev->id);
    }
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
}

char *
th_timing_to_json (const ThTiming *timing)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = NULL;
  char *out, *text;

  g_return_val_if_fail (timing != NULL, NULL);
  g_return_val_if_fail ((guint) timing->kind < G_N_ELEMENTS (kind_names), NULL);

  json_builder_begin_object (b);
  json_builder_set_member_name (b, "format");
  json_builder_add_string_value (b, FORMAT_NAME);
  json_builder_set_member_name (b, "version");
  json_builder_add_int_value (b, FORMAT_VERSION);
  json_builder_set_member_name (b, "kind");
  json_builder_add_string_value (b, kind_names[timing->kind]);
  json_builder_set_member_name (b, "alphabet");
  json_builder_add_string_value (b, th_alphabet_name (timing->alphabet));
  if (timing->text) {
    json_builder_set_member_name (b, "text");
    json_builder_add_string_value (b, timing->text);
  }
  json_builder_set_member_name (b, "sample_rate");
  json_builder_add_int_value (b, timing->sample_rate);
  add_segments (b, "segments", timing->segments);
  add_segments (b, "words", timing->words);
  add_events (b, timing->events);
  json_builder_end_object (b);

  root = json_builder_get_root (b);
  json_generator_set_root (gen, root);
  json_generator_set_pretty (gen, TRUE);
  json_generator_set_indent (gen, 2);
  out = json_generator_to_data (gen, NULL);
  /* end with a newline, as text files do */
  text = escape_unit_separator (out);
  g_free (out);
  return text;
}

const ThTimingReader th_timing_reader_json = {
  .name = "json",
  .description = "talkinghead timing JSON (docs/timing-json.md)",
  .extensions = (const char *const[]) { "json", NULL },
  .probe = json_probe,
  .read = json_read,
};
