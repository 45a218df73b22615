/* th-db-file.c: writing a database file atomically (temporary file + rename). */
#include "th-db-private.h"

#include <errno.h>
#include <fcntl.h>
#include <glib/gstdio.h>
#ifdef G_OS_UNIX
#include <unistd.h>
#endif

struct _ThDbOut {
  char *path;
  char *tmp_path;
  FILE *file;
  int error_errno; /* first write error, 0 if none */
};

ThDbOut *
th_db_out_open (const char *path, GError **error)
{
  ThDbOut *out = g_new0 (ThDbOut, 1);
  int fd;

  out->path = g_strdup (path);
  out->tmp_path = g_strconcat (path, ".tmp-XXXXXX", NULL);
  fd = g_mkstemp_full (out->tmp_path, O_RDWR | O_CREAT | O_EXCL, 0666);
  if (fd < 0) {
    int e = errno;
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "Cannot create a temporary file for “%s”: %s",
                 path, g_strerror (e));
    g_free (out->path);
    g_free (out->tmp_path);
    g_free (out);
    return NULL;
  }
  out->file = fdopen (fd, "wb");
  if (out->file == NULL) {
    int e = errno;
    g_close (fd, NULL);
    g_unlink (out->tmp_path);
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "Cannot write “%s”: %s", out->tmp_path,
                 g_strerror (e));
    g_free (out->path);
    g_free (out->tmp_path);
    g_free (out);
    return NULL;
  }
  return out;
}

void
th_db_out_write (ThDbOut *out, const void *data, gsize len)
{
  if (out->error_errno == 0 && len > 0 && fwrite (data, 1, len, out->file) != len)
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

static void
out_free (ThDbOut *out)
{
  g_free (out->path);
  g_free (out->tmp_path);
  g_free (out);
}

gboolean
th_db_out_commit (ThDbOut *out, GError **error)
{
  if (out->error_errno == 0 && fflush (out->file) != 0)
    out->error_errno = errno;
  if (out->error_errno == 0 && g_fsync (fileno (out->file)) != 0)
    out->error_errno = errno;
  if (fclose (out->file) != 0 && out->error_errno == 0)
    out->error_errno = errno;
  if (out->error_errno == 0 && g_rename (out->tmp_path, out->path) != 0)
    out->error_errno = errno;
  if (out->error_errno != 0) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "Cannot write “%s”: %s", out->path,
                 g_strerror (out->error_errno));
    g_unlink (out->tmp_path);
    out_free (out);
    return FALSE;
  }
  out_free (out);
  return TRUE;
}

void
th_db_out_abort (ThDbOut *out)
{
  fclose (out->file);
  g_unlink (out->tmp_path);
  out_free (out);
}
