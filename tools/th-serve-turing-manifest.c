/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-turing-manifest.c: reading and checking DIR/manifest.json. */
#include <gio/gio.h>
#include <json-glib/json-glib.h>
#include <string.h>

#include "th-serve-http.h"
#include "th-serve-turing-manifest.h"

static void
clip_free (ThTuringClip *c)
{
  g_free (c->id);
  g_free (c->file);
  g_free (c->path);
  g_free (c->sentence);
  g_free (c->text);
  g_free (c);
}

void
th_turing_manifest_free (ThTuringManifest *m)
{
  if (!m)
    return;
  g_hash_table_unref (m->by_id);
  g_ptr_array_unref (m->clips);
  g_free (m->dir);
  g_free (m);
}

const ThTuringClip *
th_turing_manifest_find (const ThTuringManifest *m, const char *id)
{
  return id ? g_hash_table_lookup (m->by_id, id) : NULL;
}

static gboolean
bad (GError **error, const char *path, guint i, const char *what)
{
  g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA, "%s: clip %u: %s", path, i + 1, what);
  return FALSE;
}

static const char *
string_member (JsonObject *o, const char *name)
{
  JsonNode *n = json_object_get_member (o, name);
  return n && JSON_NODE_HOLDS_VALUE (n) && json_node_get_value_type (n) == G_TYPE_STRING
             ? json_node_get_string (n)
             : NULL;
}

static gboolean
read_clip (ThTuringManifest *m, JsonNode *node, guint i, const char *path, GError **error)
{
  JsonObject *o = JSON_NODE_HOLDS_OBJECT (node) ? json_node_get_object (node) : NULL;
  const char *id, *file, *truth;
  ThTuringClip *c;
  ThTuringClass cls;
  g_autofree char *request = NULL, *resolved = NULL;
  if (!o)
    return bad (error, path, i, "not an object");
  id = string_member (o, "id");
  file = string_member (o, "file");
  truth = string_member (o, "truth");
  if (!th_turing_id_valid (id))
    return bad (error, path, i, "\"id\" must be 1-64 letters, digits, '_', '-', '.'");
  if (g_hash_table_contains (m->by_id, id))
    return bad (error, path, i, "\"id\" is used twice");
  if (!truth || !th_turing_class_from_name (truth, &cls))
    return bad (error, path, i, "\"truth\" must be \"real\" or \"synthetic\"");
  if (!file || strchr (file, '/') || strchr (file, '%') || strchr (file, '?'))
    return bad (error, path, i, "\"file\" must be a file name in the set's folder (no '/')");
  /* the same rule as every static file: regular, inside the folder, no hidden name */
  request = g_strconcat ("/", file, NULL);
  resolved = th_serve_http_resolve (m->dir, request);
  if (!resolved) {
    g_autofree char *why = g_strdup_printf ("\"%s\" is missing, hidden or not a regular file "
                                            "inside %s", file, m->dir);
    return bad (error, path, i, why);
  }
  c = g_new0 (ThTuringClip, 1);
  c->id = g_strdup (id);
  c->file = g_strdup (file);
  c->path = g_steal_pointer (&resolved);
  c->truth = cls;
  c->sentence = g_strdup (string_member (o, "sentence"));
  c->text = g_strdup (string_member (o, "text"));
  g_ptr_array_add (m->clips, c);
  g_hash_table_insert (m->by_id, c->id, c);
  return TRUE;
}

ThTuringManifest *
th_turing_manifest_load (const char *dir, GError **error)
{
  g_autoptr (ThTuringManifest) m = g_new0 (ThTuringManifest, 1);
  g_autofree char *path = g_build_filename (dir, "manifest.json", NULL);
  g_autoptr (JsonParser) parser = json_parser_new ();
  JsonObject *root;
  JsonNode *clips;
  const char *format;
  m->dir = g_canonicalize_filename (dir, NULL);
  m->clips = g_ptr_array_new_with_free_func ((GDestroyNotify) clip_free);
  m->by_id = g_hash_table_new (g_str_hash, g_str_equal);
  if (!json_parser_load_from_mapped_file (parser, path, error))
    return NULL;
  root = JSON_NODE_HOLDS_OBJECT (json_parser_get_root (parser))
             ? json_node_get_object (json_parser_get_root (parser))
             : NULL;
  format = root ? string_member (root, "format") : NULL;
  if (!format || strcmp (format, "talkinghead-turing-set") != 0
      || json_object_get_int_member_with_default (root, "version", 0) != 1) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "%s: not a Turing test manifest (\"format\": \"talkinghead-turing-set\", "
                 "\"version\": 1; make one with th-serve --make-turing-set)", path);
    return NULL;
  }
  clips = json_object_get_member (root, "clips");
  if (!clips || !JSON_NODE_HOLDS_ARRAY (clips)
      || json_array_get_length (json_node_get_array (clips)) == 0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA, "%s: no \"clips\"", path);
    return NULL;
  }
  for (guint i = 0; i < json_array_get_length (json_node_get_array (clips)); i++)
    if (!read_clip (m, json_array_get_element (json_node_get_array (clips), i), i, path, error))
      return NULL;
  return g_steal_pointer (&m);
}
