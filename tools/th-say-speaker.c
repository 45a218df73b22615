/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-speaker.c: the default speaker's database in the cache. */
#include "th-say-speaker.h"
#include "th-synth-version.h"

#include <gio/gio.h>
#include <glib/gstdio.h>
#include <stdio.h>
#include <string.h>

char *
th_say_cache_dir (void)
{
  const char *dir = g_getenv ("TH_CACHE_DIR");
  if (dir && *dir)
    return g_strdup (dir);
  return g_build_filename (g_get_user_cache_dir (), "talkinghead", NULL);
}

/* A tool of this project: beside our own executable (the build or install
 * folder), else in PATH. */
static char *
find_tool (const char *name)
{
  g_autofree char *self = g_file_read_link ("/proc/self/exe", NULL);
  if (self) {
    g_autofree char *dir = g_path_get_dirname (self);
    char *path = g_build_filename (dir, name, NULL);
    if (g_file_test (path, G_FILE_TEST_IS_EXECUTABLE))
      return path;
    g_free (path);
  }
  return g_find_program_in_path (name);
}

/* Runs ARGV with stderr passed through; the last line of stdout goes to *OUT. */
static gboolean
run_tool (char **argv, char **out, GError **error)
{
  g_autofree char *stdout_text = NULL;
  int status;

  if (!g_spawn_sync (NULL, argv, NULL, G_SPAWN_CHILD_INHERITS_STDIN,
                     NULL, NULL, &stdout_text, NULL, &status, error))
    return FALSE;
  if (!g_spawn_check_wait_status (status, error)) {
    g_prefix_error (error, "%s failed: ", argv[0]);
    return FALSE;
  }
  if (out) {
    char *text = g_strstrip (stdout_text);
    char *nl = strrchr (text, '\n');
    *out = g_strdup (nl ? nl + 1 : text);
  }
  return TRUE;
}

/* The default speakers of older model versions in CACHE: each is 16 MB. */
static void
remove_older_speakers (const char *cache, const char *current)
{
  g_autoptr (GDir) dir = g_dir_open (cache, 0, NULL);
  const char *name;
  while (dir && (name = g_dir_read_name (dir)) != NULL)
    if (g_str_has_prefix (name, "default-speaker") && g_str_has_suffix (name, ".thdb") &&
        !g_str_equal (name, current)) {
      g_autofree char *path = g_build_filename (cache, name, NULL);
      g_unlink (path);
    }
}

char *
th_say_default_speaker (GError **error)
{
  g_autofree char *cache = th_say_cache_dir ();
  /* named by the model version: a newer renderer makes its own speaker */
  g_autofree char *name = g_strdup_printf ("default-speaker-%d.thdb", TH_SYNTH_MODEL_VERSION);
  g_autofree char *db = g_build_filename (cache, name, NULL);
  g_autofree char *recorder = NULL, *builder = NULL, *recordings = NULL;

  if (g_file_test (db, G_FILE_TEST_IS_REGULAR))
    return g_steal_pointer (&db);

  recorder = find_tool ("th-record-synthetic");
  builder = find_tool ("th-build-db");
  if (!recorder || !builder) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND,
                 "%s is not built (needs the osmesa, espeak and opencv parts: run scripts/setup.sh)",
                 !recorder ? "th-record-synthetic" : "th-build-db");
    return NULL;
  }
  if (g_mkdir_with_parents (cache, 0755) != 0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_FAILED, "Cannot create the cache folder %s", cache);
    return NULL;
  }
  fprintf (stderr, "th-say: making the default speaker (once; cached in %s)\n", cache);
  {
    char *argv[] = { recorder, "--default-speaker", NULL };
    if (!run_tool (argv, &recordings, error))
      return NULL;
  }
  if (!recordings || !g_file_test (recordings, G_FILE_TEST_IS_DIR)) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_FAILED,
                 "th-record-synthetic did not name its recordings folder");
    return NULL;
  }
  {
    char *argv[] = { builder, recordings, "-o", db, NULL };
    if (!run_tool (argv, NULL, error))
      return NULL;
  }
  remove_older_speakers (cache, name);
  return g_steal_pointer (&db);
}
