/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-mp4.c: the Opus header of an MP4 file repaired in place (lib/th-mp4-opus). */
#include "th-say-mp4.h"

#include <errno.h>
#include <gio/gio.h>
#include <stdio.h>
#include <string.h>

#include "th-mp4-opus.h"

gboolean
th_say_mp4_fix_opus (const char *path, guint *fixed, GError **error)
{
  g_autofree char *data = NULL, *original = NULL;
  gsize len;
  guint n;
  FILE *f;
  gboolean ok = TRUE;

  if (fixed)
    *fixed = 0;
  if (!g_file_get_contents (path, &data, &len, error))
    return FALSE;
  original = g_memdup2 (data, len);
  n = th_mp4_fix_opus ((guint8 *) data, len);
  if (fixed)
    *fixed = n;
  if (n == 0)
    return TRUE;
  /* in place, only the bytes that changed: the file stays the same file (the
   * caller's temporary, renamed into place afterwards) */
  f = fopen (path, "r+b");
  if (!f) {
    int e = errno;
    g_set_error (error, G_FILE_ERROR, g_file_error_from_errno (e), "cannot rewrite %s: %s",
                 path, g_strerror (e));
    return FALSE;
  }
  for (gsize i = 0; i < len && ok; i++)
    if (data[i] != original[i]) {
      gsize j = i;
      while (j < len && data[j] != original[j])
        j++;
      ok = fseek (f, (long) i, SEEK_SET) == 0 && fwrite (data + i, 1, j - i, f) == j - i;
      i = j;
    }
  if (fclose (f) != 0 || !ok) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_IO, "cannot rewrite %s", path);
    return FALSE;
  }
  return TRUE;
}
