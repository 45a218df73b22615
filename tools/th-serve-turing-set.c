/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-turing-set.c: `th-serve --make-turing-set`, the clip set of the web Turing
 * test (th-serve --turing-dir).
 *
 *   th-serve --make-turing-set OUTDIR --database DB --recordings DIR [--count 8] [--sentences ID,ID]
 *
 * As in the seed paper: for each held-out sentence of DB (never offered to unit
 * selection) the real recording, and a synthesized clip of the same sentence
 * animated by th-say from the recording's own audio and timing, so that both clips
 * have the same sound. Both are encoded by the same WebM (VP8 + Opus) encoder at the
 * recording's frame size (th-turing-transcode.h). Clip files get random names and
 * the manifest (docs/turing.md) is shuffled: neither a URL nor the order tells a
 * viewer which is which. A README with the recordings' attribution goes beside them.
 */
#include <gst/gst.h>
#include <errno.h>
#include <glib/gstdio.h>
#include <json-glib/json-glib.h>
#include <stdio.h>
#include <string.h>

#include "th-db.h"
#include "th-default-speaker.h"
#include "th-recordings.h"
#include "th-serve-turing.h"
#include "th-turing-transcode.h"

typedef struct {
  char *id, *file, *truth, *sentence, *text;
} Clip;

static void
clip_free (Clip *c)
{
  g_free (c->id);
  g_free (c->file);
  g_free (c->truth);
  g_free (c->sentence);
  g_free (c->text);
  g_free (c);
}

static char *
new_clip_id (GRand *rand, GHashTable *used)
{
  for (;;) {
    char *id = g_strdup_printf ("c%08x", g_rand_int (rand));
    if (!g_hash_table_contains (used, id)) {
      g_hash_table_add (used, id);
      return g_strdup (id);
    }
    g_free (id);
  }
}

/* th-say: $TH_SAY, else the one beside this program. */
static char *
th_say_path (void)
{
  g_autofree char *self = g_file_read_link ("/proc/self/exe", NULL);
  g_autofree char *dir = self ? g_path_get_dirname (self) : g_strdup (".");
  if (g_getenv ("TH_SAY"))
    return g_strdup (g_getenv ("TH_SAY"));
  return g_build_filename (dir, "th-say", NULL);
}

/* The held-out sequences of DB that have a recording, in the database's order. */
static GPtrArray *
held_out_sentences (const char *db_path, GError **error)
{
  g_autoptr (ThDb) db = th_db_open (db_path, error);
  GPtrArray *out;
  if (!db)
    return NULL;
  out = g_ptr_array_new_with_free_func (g_free);
  for (guint s = 0; s < th_db_n_sequences (db); s++)
    if (th_db_sequence_held_out (db, s))
      g_ptr_array_add (out, g_strdup (th_db_sequence_name (db, s)));
  return out;
}

static const ThRecording *
find_recording (ThRecordings *recs, const char *id)
{
  for (guint i = 0; i < recs->items->len; i++) {
    const ThRecording *r = g_ptr_array_index (recs->items, i);
    if (strcmp (r->id, id) == 0)
      return r;
  }
  return NULL;
}

/* The synthesized clip of R: th-say animates the recording's audio (no shell: argv). */
static gboolean
synthesize (const char *th_say, const char *db, const ThRecording *r, const char *wav,
            const char *out, GError **error)
{
  g_autoptr (GPtrArray) argv = g_ptr_array_new ();
  g_autofree char *err = NULL;
  int status;
  g_ptr_array_add (argv, (char *) th_say);
  g_ptr_array_add (argv, "--database");
  g_ptr_array_add (argv, (char *) db);
  g_ptr_array_add (argv, "--audio");
  g_ptr_array_add (argv, (char *) wav);
  if (r->align) {
    g_ptr_array_add (argv, "--timing");
    g_ptr_array_add (argv, r->align);
  } else {
    g_ptr_array_add (argv, "--transcript");
    g_ptr_array_add (argv, r->transcript);
  }
  g_ptr_array_add (argv, "-o");
  g_ptr_array_add (argv, (char *) out);
  g_ptr_array_add (argv, NULL);
  if (!g_spawn_sync (NULL, (char **) argv->pdata, NULL, G_SPAWN_STDOUT_TO_DEV_NULL, NULL, NULL,
                     NULL, &err, &status, error))
    return FALSE;
  if (!g_spawn_check_wait_status (status, NULL)) {
    g_set_error (error, G_SPAWN_ERROR, G_SPAWN_ERROR_FAILED, "%s failed on %s: %s", th_say,
                 r->id, err ? g_strstrip (err) : "");
    return FALSE;
  }
  return TRUE;
}

static gboolean
write_manifest (const char *dir, GPtrArray *clips, GError **error)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = NULL;
  g_autofree char *text = NULL, *path = g_build_filename (dir, "manifest.json", NULL);
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "format");
  json_builder_add_string_value (b, "talkinghead-turing-set");
  json_builder_set_member_name (b, "version");
  json_builder_add_int_value (b, 1);
  json_builder_set_member_name (b, "clips");
  json_builder_begin_array (b);
  for (guint i = 0; i < clips->len; i++) {
    const Clip *c = g_ptr_array_index (clips, i);
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "id");
    json_builder_add_string_value (b, c->id);
    json_builder_set_member_name (b, "file");
    json_builder_add_string_value (b, c->file);
    json_builder_set_member_name (b, "truth");
    json_builder_add_string_value (b, c->truth);
    json_builder_set_member_name (b, "sentence");
    json_builder_add_string_value (b, c->sentence);
    if (c->text) {
      json_builder_set_member_name (b, "text");
      json_builder_add_string_value (b, c->text);
    }
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  json_builder_end_object (b);
  root = json_builder_get_root (b);
  json_generator_set_root (gen, root);
  json_generator_set_pretty (gen, TRUE);
  text = json_generator_to_data (gen, NULL);
  return g_file_set_contents (path, text, -1, error);
}

static gboolean
write_readme (const char *dir, const char *recordings, const char *db, GPtrArray *clips,
              GError **error)
{
  g_autofree char *src_readme = g_build_filename (recordings, "README.md", NULL);
  g_autofree char *src = NULL, *path = g_build_filename (dir, "README.md", NULL);
  g_autoptr (GString) s = g_string_new (NULL);
  g_string_append_printf (s,
      "# A clip set of the talking head's web Turing test\n\n"
      "%u clips: each sentence once as its real recording and once synthesized by\n"
      "th-say from the same audio (database `%s`). `manifest.json` says which is\n"
      "which (docs/turing.md); serve it with `th-serve --turing-dir` and open /turing.\n\n"
      "The real clips are recordings of `%s`, re-encoded; their licence and attribution\n"
      "apply to this set as well:\n\n",
      clips->len, db, recordings);
  if (g_file_get_contents (src_readme, &src, NULL, NULL))
    g_string_append_printf (s, "---\n\n%s\n", src);
  else
    g_string_append (s, "(the recordings folder has no README.md: add their attribution here)\n");
  if (!strstr (s->str, "CC BY"))
    g_string_append (s, "\nGRID recordings, if these are any: M. Cooke, J. Barker, S. Cunningham, "
                        "X. Shao, \"An audio-visual corpus for speech perception and automatic "
                        "speech recognition\", JASA 120(5), 2006, CC BY 4.0.\n");
  return g_file_set_contents (path, s->str, -1, error);
}

static gboolean
dir_is_empty_or_absent (const char *dir)
{
  GDir *d = g_dir_open (dir, 0, NULL);
  gboolean empty;
  if (!d)
    return !g_file_test (dir, G_FILE_TEST_EXISTS);
  empty = g_dir_read_name (d) == NULL;
  g_dir_close (d);
  return empty;
}

int
th_serve_turing_make_set_main (int argc, char **argv)
{
  g_autofree char *outdir = NULL, *database = NULL, *recordings = NULL, *sentences = NULL;
  gint count = 8, seed = -1;
  gboolean quiet = FALSE;
  GOptionEntry entries[] = {
    { "make-turing-set", 0, 0, G_OPTION_ARG_FILENAME, &outdir,
      "Make the clip set in OUTDIR (a new or empty folder)", "OUTDIR" },
    { "database", 'd', 0, G_OPTION_ARG_FILENAME, &database,
      "Speaker database whose held-out sentences are synthesized (default: the default speaker)",
      "DB" },
    { "recordings", 'r', 0, G_OPTION_ARG_FILENAME, &recordings,
      "Recordings folder with the real clips (ID.<video>, transcripts.tsv, align/)", "DIR" },
    { "count", 'n', 0, G_OPTION_ARG_INT, &count, "Sentences (each gives 2 clips; default 8)", "N" },
    { "sentences", 0, 0, G_OPTION_ARG_STRING, &sentences,
      "These recording ids instead of the database's held-out sentences", "ID,ID,..." },
    { "seed", 0, 0, G_OPTION_ARG_INT, &seed, "Seed of clip names and order (default: random)",
      "S" },
    { "quiet", 'q', 0, G_OPTION_ARG_NONE, &quiet, "No progress lines", NULL },
    { NULL }
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("--make-turing-set OUTDIR - make the clip set of the web Turing test");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThRecordings) recs = NULL;
  g_autoptr (GPtrArray) ids = NULL;
  g_autoptr (GPtrArray) clips = g_ptr_array_new_with_free_func ((GDestroyNotify) clip_free);
  g_autoptr (GHashTable) used = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, NULL);
  g_autofree char *th_say = th_say_path (), *work = NULL;
  g_autoptr (GRand) rand = NULL;
  int width = 0, height = 0;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    g_printerr ("th-serve: %s\n", error->message);
    return 2;
  }
  if (argc != 1 || !outdir || !recordings || count < 1 || count > 1000) {
    g_printerr ("th-serve: --make-turing-set OUTDIR needs --recordings DIR (--count 1..1000); "
                "see th-serve --make-turing-set x --help\n");
    return 2;
  }
  if (!database)
    database = th_default_speaker_path ();
  if (!dir_is_empty_or_absent (outdir)) {
    g_printerr ("th-serve: %s is not empty: give a new folder for the set\n", outdir);
    return 2;
  }
  recs = th_recordings_open (recordings, &error);
  if (!recs) {
    g_printerr ("th-serve: %s\n", error->message);
    return 1;
  }
  if (sentences) {
    g_auto (GStrv) list = g_strsplit (sentences, ",", -1);
    ids = g_ptr_array_new_with_free_func (g_free);
    for (guint i = 0; list[i]; i++)
      if (*g_strstrip (list[i]))
        g_ptr_array_add (ids, g_strdup (list[i]));
  } else if (!(ids = held_out_sentences (database, &error))) {
    g_printerr ("th-serve: %s\n", error->message);
    return 1;
  }
  if (ids->len == 0) {
    g_printerr ("th-serve: %s has no held-out sentences: build it with th-build-db "
                "--held-out N, or name recordings with --sentences\n", database);
    return 1;
  }
  if (ids->len > (guint) count)
    g_ptr_array_set_size (ids, count);
  for (guint i = 0; i < ids->len; i++) {
    const ThRecording *r = find_recording (recs, g_ptr_array_index (ids, i));
    if (!r || !r->media) {
      g_printerr ("th-serve: no recording %s in %s\n", (char *) g_ptr_array_index (ids, i),
                  recordings);
      return 1;
    }
    if (!r->align && !r->transcript) {
      g_printerr ("th-serve: %s has neither align/%s.* nor a line in transcripts.tsv\n",
                  r->media, r->id);
      return 1;
    }
  }
  gst_init (NULL, NULL);
  if (g_mkdir_with_parents (outdir, 0755) != 0) {
    g_printerr ("th-serve: cannot create %s: %s\n", outdir, g_strerror (errno));
    return 1;
  }
  work = g_build_filename (outdir, ".work", NULL);
  g_mkdir_with_parents (work, 0755);
  rand = seed >= 0 ? g_rand_new_with_seed (seed) : g_rand_new ();

  for (guint i = 0; i < ids->len; i++) {
    const ThRecording *r = find_recording (recs, g_ptr_array_index (ids, i));
    g_autofree char *tmp = g_strdup_printf ("%s/%s-synth.mkv", work, r->id);
    g_autofree char *wav = g_strdup_printf ("%s/%s.wav", work, r->id);
    for (guint k = 0; k < 2; k++) {
      gboolean real = k == 0;
      Clip *c = g_new0 (Clip, 1);
      g_autofree char *path = NULL;
      c->id = new_clip_id (rand, used);
      c->file = g_strconcat (c->id, ".webm", NULL);
      c->truth = g_strdup (real ? "real" : "synthetic");
      c->sentence = g_strdup (r->id);
      c->text = g_strdup (r->transcript);
      g_ptr_array_add (clips, c);
      path = g_build_filename (outdir, c->file, NULL);
      if (!real && (!th_turing_extract_wav (r->media, wav, &error)
                    || !synthesize (th_say, database, r, wav, tmp, &error)))
        goto fail;
      /* the synthetic clip: th-say's video with the recording's own audio, at its size */
      if (!th_turing_transcode (real ? r->media : tmp, r->media, path, real ? 0 : width,
                                real ? 0 : height, real ? &width : NULL, real ? &height : NULL,
                                &error))
        goto fail;
      if (!quiet)
        g_print ("%s  %-9s %s\n", c->file, c->truth, r->id);
    }
    g_unlink (tmp);
    g_unlink (wav);
  }
  /* shuffled: the manifest's order is no hint either */
  for (guint i = clips->len; i > 1; i--) {
    guint j = g_rand_int_range (rand, 0, i);
    gpointer t = clips->pdata[i - 1];
    clips->pdata[i - 1] = clips->pdata[j];
    clips->pdata[j] = t;
  }
  g_rmdir (work);
  if (!write_manifest (outdir, clips, &error)
      || !write_readme (outdir, recordings, database, clips, &error))
    goto fail;
  if (!quiet)
    g_print ("%u clips and manifest.json in %s: th-serve --turing-dir %s\n", clips->len, outdir,
             outdir);
  return 0;
fail:
  g_printerr ("th-serve: %s\n", error->message);
  return 1;
}
