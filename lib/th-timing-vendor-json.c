/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-vendor-json.c: JSON access for the cloud TTS timing readers. */
#include "th-timing-vendor-json.h"

#include <string.h>

JsonNode *
th_vendor_json_parse (const char *data, gsize len, guint first_line, GError **error)
{
  g_autoptr (JsonParser) parser = json_parser_new_immutable ();
  g_autoptr (GError) local = NULL;
  JsonNode *root;

  /* the strict check first: json-glib recurses per level and reports cryptically */
  if (!th_timing_check_utf8 (data, len, error) || !th_timing_check_json (data, len, first_line, error))
    return NULL;
  if (!json_parser_load_from_data (parser, data, len, &local)) {
    /* json-glib's own domain: ours says "parse" */
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "%s", local->message);
    return NULL;
  }
  root = json_parser_get_root (parser);
  if (!root) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE, "No JSON value");
    return NULL;
  }
  return json_node_copy (root);
}

/* NAME without underscores, lower case. */
static char *
fold_name (const char *name)
{
  GString *s = g_string_new (NULL);

  for (const char *p = name; *p; p++)
    if (*p != '_')
      g_string_append_c (s, g_ascii_tolower (*p));
  return g_string_free (s, FALSE);
}

JsonNode *
th_vendor_json_member (JsonObject *obj, const char *name)
{
  g_autofree char *want = fold_name (name);
  JsonObjectIter iter;
  const char *member;
  JsonNode *node;

  /* the common spelling first: no allocation per member */
  node = json_object_get_member (obj, name);
  if (!node) {
    json_object_iter_init (&iter, obj);
    while (json_object_iter_next (&iter, &member, &node)) {
      g_autofree char *have = fold_name (member);
      if (strcmp (have, want) == 0)
        break;
      node = NULL;
    }
  }
  return node && !JSON_NODE_HOLDS_NULL (node) ? node : NULL;
}

gboolean
th_vendor_json_number (JsonNode *node, double *value)
{
  GType type = node && JSON_NODE_HOLDS_VALUE (node) ? json_node_get_value_type (node) : 0;

  if (type == G_TYPE_INT64)
    *value = (double) json_node_get_int (node);
  else if (type == G_TYPE_DOUBLE)
    *value = json_node_get_double (node);
  else
    return FALSE;
  return TRUE;
}

gboolean
th_vendor_json_int (JsonNode *node, gint64 *value)
{
  if (!node || !JSON_NODE_HOLDS_VALUE (node) || json_node_get_value_type (node) != G_TYPE_INT64)
    return FALSE;
  *value = json_node_get_int (node);
  return TRUE;
}

const char *
th_vendor_json_string (JsonNode *node)
{
  if (!node || !JSON_NODE_HOLDS_VALUE (node) || json_node_get_value_type (node) != G_TYPE_STRING)
    return NULL;
  return json_node_get_string (node);
}

gboolean
th_vendor_json_contains (const char *data, gsize len, gsize limit, const char *needle)
{
  gsize n = strlen (needle), end = limit ? MIN (len, limit) : len;

  for (gsize i = 0; i + n <= end; i++)
    if (g_ascii_strncasecmp (data + i, needle, n) == 0)
      return TRUE;
  return FALSE;
}

char
th_vendor_json_first_char (const char *data, gsize len)
{
  for (gsize i = 0; i < len; i++)
    if (!g_ascii_isspace (data[i]))
      return data[i];
  return '\0';
}
