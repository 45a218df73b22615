/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* standalone-main.c: replays files (and the files of folders) through a fuzz target,
 * where there is no libFuzzer (gcc). Exit 0 when every input passed; a finding aborts. */
#include <glib/gstdio.h>
#include <stdlib.h>

#include "th-fuzz.h"

static guint n_inputs;

static void
replay (const char *path)
{
  if (g_file_test (path, G_FILE_TEST_IS_DIR)) {
    GDir *dir = g_dir_open (path, 0, NULL);
    const char *entry;
    while (dir != NULL && (entry = g_dir_read_name (dir)) != NULL) {
      g_autofree char *child = g_build_filename (path, entry, NULL);
      replay (child);
    }
    if (dir != NULL)
      g_dir_close (dir);
    return;
  }
  {
    g_autofree char *data = NULL;
    gsize len;
    g_autoptr (GError) error = NULL;
    if (!g_file_get_contents (path, &data, &len, &error)) {
      fprintf (stderr, "%s\n", error->message);
      exit (2);
    }
    LLVMFuzzerTestOneInput ((const uint8_t *) data, len);
    n_inputs++;
  }
}

int
main (int argc, char **argv)
{
  for (int i = 1; i < argc; i++)
    if (argv[i][0] != '-') /* libFuzzer's options (-runs=0 ...) are ignored */
      replay (argv[i]);
  printf ("%s: %u inputs replayed, no finding\n", argv[0], n_inputs);
  return 0;
}
