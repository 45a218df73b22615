/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-recordings.c: the recordings folder reader (th-recordings.h). */
#include "th-recordings.h"

#include <string.h>

static const char *const media_exts[] = { "mkv", "mpg", "mpeg", "mp4", "avi", "webm", "mov",
                                          "ogv", "ogg", "wav", "flac", "mp3", "opus", "oga",
                                          "m4a", NULL };
/* a phoneme alignment before word timings of the same clip */
static const char *const align_exts[] = { "TextGrid", "textgrid", "lab", "json", "align",
                                          "marks", "seg", NULL };

GHashTable *
th_recordings_read_transcripts (const char *path, GPtrArray *order, GError **error)
{
  g_autofree char *data = NULL;
  g_auto (GStrv) lines = NULL;
  GHashTable *t;

  g_return_val_if_fail (path != NULL, NULL);
  if (!g_file_get_contents (path, &data, NULL, error))
    return NULL;
  t = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, g_free);
  lines = g_strsplit (data, "\n", -1);
  for (guint i = 0; lines[i]; i++) {
    char *line = lines[i];
    char *tab = strchr (line, '\t');
    if (tab == NULL || *g_strchug (line) == '#')
      continue;
    tab = strchr (line, '\t');
    if (tab == NULL)
      continue;
    *tab = '\0';
    g_strstrip (line);
    if (i == 0 && g_strcmp0 (line, "id") == 0)
      continue;
    if (*line == '\0')
      continue;
    if (order != NULL && !g_hash_table_contains (t, line))
      g_ptr_array_add (order, g_strdup (line));
    g_hash_table_replace (t, g_strdup (line), g_strdup (g_strstrip (tab + 1)));
  }
  return t;
}

gboolean
th_recordings_is_media (const char *name)
{
  const char *dot = name ? strrchr (name, '.') : NULL;
  if (dot == NULL || dot == name || name[0] == '.')
    return FALSE;
  for (guint i = 0; media_exts[i]; i++)
    if (g_ascii_strcasecmp (dot + 1, media_exts[i]) == 0)
      return TRUE;
  return FALSE;
}

static char *
find_with_ext (const char *dir, const char *id, const char *const *exts)
{
  for (guint i = 0; exts[i]; i++) {
    char *p = g_strdup_printf ("%s/%s.%s", dir, id, exts[i]);
    if (g_file_test (p, G_FILE_TEST_IS_REGULAR))
      return p;
    g_free (p);
  }
  return NULL;
}

static void
recording_free (gpointer p)
{
  ThRecording *r = p;
  g_free (r->id);
  g_free (r->media);
  g_free (r->align);
  g_free (r->truth);
  g_free (r->transcript);
  g_free (r);
}

static gint
cmp_recording (gconstpointer a, gconstpointer b)
{
  return strcmp ((*(ThRecording *const *) a)->id, (*(ThRecording *const *) b)->id);
}

ThRecordings *
th_recordings_open (const char *dir, GError **error)
{
  g_autoptr (GHashTable) media = NULL, texts = NULL;
  g_autofree char *tsv = NULL, *adir = NULL, *tdir = NULL;
  GError *terr = NULL;
  const char *subs[] = { "", "/video" };
  ThRecordings *r;
  GHashTableIter it;
  gpointer key, value;

  g_return_val_if_fail (dir != NULL, NULL);
  if (!g_file_test (dir, G_FILE_TEST_IS_DIR)) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_NOTDIR, "%s is not a directory", dir);
    return NULL;
  }
  r = g_new0 (ThRecordings, 1);
  r->dir = g_strdup (dir);
  r->items = g_ptr_array_new_with_free_func (recording_free);
  tsv = g_build_filename (dir, "transcripts.tsv", NULL);
  texts = th_recordings_read_transcripts (tsv, NULL, &terr);
  if (texts == NULL) {
    r->transcripts_error = g_strdup (terr->message);
    g_error_free (terr);
  }
  /* id -> media path: DIR first, then DIR/video; the first name wins */
  media = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, g_free);
  for (guint s = 0; s < G_N_ELEMENTS (subs); s++) {
    g_autofree char *d = g_strconcat (dir, subs[s], NULL);
    g_autoptr (GDir) gd = g_dir_open (d, 0, NULL);
    const char *name;
    if (gd == NULL)
      continue;
    while ((name = g_dir_read_name (gd)) != NULL) {
      g_autofree char *path = g_build_filename (d, name, NULL);
      char *id;
      if (!th_recordings_is_media (name) || !g_file_test (path, G_FILE_TEST_IS_REGULAR))
        continue;
      id = g_strndup (name, strrchr (name, '.') - name);
      if (g_hash_table_contains (media, id))
        g_free (id);
      else
        g_hash_table_insert (media, id, g_steal_pointer (&path));
    }
  }
  adir = g_build_filename (dir, "align", NULL);
  tdir = g_build_filename (dir, "truth", NULL);
  g_hash_table_iter_init (&it, media);
  while (g_hash_table_iter_next (&it, &key, &value)) {
    ThRecording *rec = g_new0 (ThRecording, 1);
    rec->id = g_strdup (key);
    rec->media = g_strdup (value);
    g_ptr_array_add (r->items, rec);
  }
  if (texts != NULL) {
    g_hash_table_iter_init (&it, texts);
    while (g_hash_table_iter_next (&it, &key, NULL))
      if (!g_hash_table_contains (media, key)) {
        ThRecording *rec = g_new0 (ThRecording, 1);
        rec->id = g_strdup (key);
        g_ptr_array_add (r->items, rec);
      }
  }
  g_ptr_array_sort (r->items, cmp_recording);
  for (guint i = 0; i < r->items->len; i++) {
    ThRecording *rec = r->items->pdata[i];
    g_autofree char *truth = g_strdup_printf ("%s/%s.json", tdir, rec->id);
    rec->align = find_with_ext (adir, rec->id, align_exts);
    if (g_file_test (truth, G_FILE_TEST_IS_REGULAR))
      rec->truth = g_steal_pointer (&truth);
    if (texts != NULL)
      rec->transcript = g_strdup (g_hash_table_lookup (texts, rec->id));
  }
  return r;
}

void
th_recordings_free (ThRecordings *r)
{
  if (r == NULL)
    return;
  g_free (r->dir);
  g_ptr_array_unref (r->items);
  g_free (r->transcripts_error);
  g_free (r);
}
