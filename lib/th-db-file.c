/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-file.c: writing a database file atomically (th-atomic-file), buffered, or
 * into memory (random databases: no temporary file). */
#include "th-db-private.h"

#include "th-atomic-file.h"

#include <errno.h>
#include <unistd.h>

struct _ThDbOut {
  GByteArray *memory;  /* in memory: everything goes here, file and stream NULL */
  ThAtomicFile *file;
  FILE *stream;    /* buffered, on a duplicate of the temporary's descriptor */
  int error_errno; /* first write error, 0 if none */
};

ThDbOut *
th_db_out_open (const char *path, GError **error)
{
  g_autoptr (GError) local = NULL;
  ThDbOut *out = g_new0 (ThDbOut, 1);
  int fd;

  out->file = th_atomic_file_new (path, &local);
  if (out->file == NULL) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "%s", local->message);
    g_free (out);
    return NULL;
  }
  fd = dup (th_atomic_file_get_fd (out->file));
  out->stream = fd < 0 ? NULL : fdopen (fd, "wb");
  if (out->stream == NULL) {
    int e = errno;
    if (fd >= 0)
      close (fd);
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "Cannot write “%s”: %s", path,
                 g_strerror (e));
    th_atomic_file_abort (out->file);
    g_free (out);
    return NULL;
  }
  return out;
}

ThDbOut *
th_db_out_new_memory (void)
{
  ThDbOut *out = g_new0 (ThDbOut, 1);

  out->memory = g_byte_array_new ();
  return out;
}

GBytes *
th_db_out_steal_bytes (ThDbOut *out)
{
  GBytes *bytes;

  g_return_val_if_fail (out->memory != NULL, NULL);
  bytes = g_byte_array_free_to_bytes (out->memory);
  g_free (out);
  return bytes;
}

void
th_db_out_write (ThDbOut *out, const void *data, gsize len)
{
  if (out->memory) {
    g_byte_array_append (out->memory, data, len);
    return;
  }
  if (out->error_errno == 0 && len > 0 && fwrite (data, 1, len, out->stream) != len)
    out->error_errno = errno ? errno : EIO;
}

void
th_db_out_zeros (ThDbOut *out, gsize len)
{
  static const guint8 zeros[64];
  while (len > 0) {
    gsize n = MIN (len, sizeof zeros);
    th_db_out_write (out, zeros, n);
    len -= n;
  }
}

gboolean
th_db_out_commit (ThDbOut *out, GError **error)
{
  g_autoptr (GError) local = NULL;
  ThAtomicFile *file = out->file;
  int e = out->error_errno;

  if (fclose (out->stream) != 0 && e == 0)
    e = errno;
  g_free (out);
  if (e != 0) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "Cannot write “%s”: %s",
                 th_atomic_file_get_path (file), g_strerror (e));
    th_atomic_file_abort (file);
    return FALSE;
  }
  if (!th_atomic_file_commit (file, &local)) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "%s", local->message);
    return FALSE;
  }
  return TRUE;
}

void
th_db_out_abort (ThDbOut *out)
{
  fclose (out->stream);
  th_atomic_file_abort (out->file);
  g_free (out);
}
