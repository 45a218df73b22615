/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-atomic-file.c: temporary file next to the target, fsync, rename. */
#include "th-atomic-file.h"

#include <errno.h>
#include <fcntl.h>
#include <glib/gstdio.h>
#include <signal.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#define TMP_SUFFIX ".tmp-"
#define TMP_RANDOM_LEN 6 /* the XXXXXX of g_mkstemp */

struct _ThAtomicFile {
  char *path;
  char *tmp_path; /* == path when written in place */
  int fd;
  int slot; /* in live_tmp, -1 if not registered */
};

/* Temporaries the signal handler removes. A handler may only read memory and call
 * async-signal-safe functions (unlink, raise): the paths are plain pointers, set and
 * cleared atomically, and a slot is cleared before its string is freed. */
#define N_SLOTS 64
static char *live_tmp[N_SLOTS];

static int
register_tmp (char *tmp_path)
{
  for (int i = 0; i < N_SLOTS; i++)
    if (g_atomic_pointer_compare_and_exchange (&live_tmp[i], NULL, tmp_path))
      return i;
  return -1; /* more than N_SLOTS at once: still atomic, only not removed on a signal */
}

static void
unregister_tmp (int slot)
{
  if (slot >= 0)
    g_atomic_pointer_set (&live_tmp[slot], NULL);
}

static void
on_fatal_signal (int sig)
{
  for (int i = 0; i < N_SLOTS; i++) {
    char *p = g_atomic_pointer_get (&live_tmp[i]);
    if (p != NULL)
      unlink (p);
  }
  /* SA_RESETHAND put the default action back, SA_NODEFER lets it through now */
  raise (sig);
}

void
th_atomic_file_cleanup_on_signals (void)
{
  static const int sigs[] = { SIGINT, SIGTERM, SIGHUP };
  for (guint i = 0; i < G_N_ELEMENTS (sigs); i++) {
    struct sigaction old, sa;
    if (sigaction (sigs[i], NULL, &old) != 0 || old.sa_handler != SIG_DFL ||
        (old.sa_flags & SA_SIGINFO))
      continue; /* someone else handles it (th-say finalizes its file on SIGINT) */
    memset (&sa, 0, sizeof sa);
    sa.sa_handler = on_fatal_signal;
    sa.sa_flags = SA_RESETHAND | SA_NODEFER;
    sigemptyset (&sa.sa_mask);
    sigaction (sigs[i], &sa, NULL);
  }
}

static gboolean
is_tmp_of (const char *entry, const char *base)
{
  gsize n = strlen (base);
  return strncmp (entry, base, n) == 0 && strncmp (entry + n, TMP_SUFFIX, strlen (TMP_SUFFIX)) == 0 &&
         strlen (entry + n + strlen (TMP_SUFFIX)) == TMP_RANDOM_LEN;
}

guint
th_atomic_file_clean_stale (const char *path)
{
  g_autofree char *dir_name = NULL, *base = NULL;
  GDir *dir;
  const char *entry;
  guint n_removed = 0;

  g_return_val_if_fail (path != NULL, 0);

  dir_name = g_path_get_dirname (path);
  base = g_path_get_basename (path);
  dir = g_dir_open (dir_name, 0, NULL);
  if (dir == NULL)
    return 0;
  while ((entry = g_dir_read_name (dir)) != NULL) {
    g_autofree char *tmp = NULL;
    GStatBuf st;
    int fd;
    if (!is_tmp_of (entry, base))
      continue;
    tmp = g_build_filename (dir_name, entry, NULL);
    if (g_lstat (tmp, &st) != 0 || !S_ISREG (st.st_mode))
      continue;
    fd = g_open (tmp, O_RDONLY | O_NOFOLLOW | O_CLOEXEC, 0);
    if (fd < 0)
      continue;
    /* a live writer holds LOCK_EX on its temporary; the lock goes with the process */
    if (flock (fd, LOCK_EX | LOCK_NB) == 0 && g_unlink (tmp) == 0)
      n_removed++;
    close (fd);
  }
  g_dir_close (dir);
  return n_removed;
}

static gboolean
set_errno_error (GError **error, int e, const char *what, const char *path)
{
  g_set_error (error, G_FILE_ERROR, g_file_error_from_errno (e), "%s “%s”: %s", what, path,
               g_strerror (e));
  return FALSE;
}

static void
atomic_file_free (ThAtomicFile *file)
{
  g_free (file->path);
  if (file->tmp_path != file->path)
    g_free (file->tmp_path);
  g_free (file);
}

ThAtomicFile *
th_atomic_file_new (const char *path, GError **error)
{
  ThAtomicFile *file;
  GStatBuf st;
  gboolean exists;

  g_return_val_if_fail (path != NULL && *path != '\0', NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  exists = g_stat (path, &st) == 0;
  if (exists && S_ISDIR (st.st_mode)) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_ISDIR,
                 "Cannot write “%s”: it is a folder; give a file name", path);
    return NULL;
  }

  file = g_new0 (ThAtomicFile, 1);
  file->path = g_strdup (path);
  file->slot = -1;
  if (exists && !S_ISREG (st.st_mode)) {
    /* a device or FIFO: renaming over it would replace it */
    file->tmp_path = file->path;
    file->fd = g_open (path, O_WRONLY | O_CLOEXEC, 0);
    if (file->fd < 0) {
      set_errno_error (error, errno, "Cannot write", path);
      atomic_file_free (file);
      return NULL;
    }
    return file;
  }

  th_atomic_file_clean_stale (path);
  file->tmp_path = g_strconcat (path, TMP_SUFFIX "XXXXXX", NULL);
  file->fd = g_mkstemp_full (file->tmp_path, O_RDWR | O_CLOEXEC, 0666);
  if (file->fd < 0) {
    int e = errno;
    g_autofree char *dir_name = g_path_get_dirname (path);
    g_set_error (error, G_FILE_ERROR, g_file_error_from_errno (e),
                 "Cannot write “%s”: no temporary file in “%s”: %s", path, dir_name,
                 g_strerror (e));
    g_free (file->tmp_path);
    file->tmp_path = NULL;
    atomic_file_free (file);
    return NULL;
  }
  flock (file->fd, LOCK_EX | LOCK_NB); /* a fresh file: nobody else can hold it */
  file->slot = register_tmp (file->tmp_path);
  /* replacing a file keeps its permissions (a database made read-only by its owner) */
  if (exists)
    fchmod (file->fd, st.st_mode & 07777);
  return file;
}

const char *
th_atomic_file_get_path (const ThAtomicFile *file)
{
  g_return_val_if_fail (file != NULL, NULL);
  return file->path;
}

const char *
th_atomic_file_get_tmp_path (const ThAtomicFile *file)
{
  g_return_val_if_fail (file != NULL, NULL);
  return file->tmp_path;
}

int
th_atomic_file_get_fd (const ThAtomicFile *file)
{
  g_return_val_if_fail (file != NULL, -1);
  return file->fd;
}

gboolean
th_atomic_file_write (ThAtomicFile *file, const void *data, gsize len, GError **error)
{
  const guint8 *p = data;

  g_return_val_if_fail (file != NULL && (data != NULL || len == 0), FALSE);

  while (len > 0) {
    gssize n = write (file->fd, p, MIN (len, (gsize) G_MAXSSIZE));
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return set_errno_error (error, n < 0 ? errno : ENOSPC, "Cannot write", file->path);
    p += n;
    len -= (gsize) n;
  }
  return TRUE;
}

static void
sync_dir (const char *path)
{
  /* the rename itself is durable only once the folder is on disk */
  g_autofree char *dir_name = g_path_get_dirname (path);
  int fd = g_open (dir_name, O_RDONLY | O_DIRECTORY | O_CLOEXEC, 0);
  if (fd >= 0) {
    fsync (fd);
    close (fd);
  }
}

gboolean
th_atomic_file_commit (ThAtomicFile *file, GError **error)
{
  int e = 0;
  gboolean in_place;

  g_return_val_if_fail (file != NULL, FALSE);

  in_place = file->tmp_path == file->path;
  if (!in_place && fsync (file->fd) != 0)
    e = errno;
  /* renamed before the close: the lock keeps th_atomic_file_clean_stale off it */
  if (!in_place && e == 0 && g_rename (file->tmp_path, file->path) != 0)
    e = errno;
  if (close (file->fd) != 0 && e == 0 && errno != EINTR)
    e = errno;
  if (e != 0) {
    if (!in_place)
      g_unlink (file->tmp_path);
    unregister_tmp (file->slot);
    set_errno_error (error, e, "Cannot write", file->path);
    atomic_file_free (file);
    return FALSE;
  }
  unregister_tmp (file->slot);
  if (!in_place)
    sync_dir (file->path);
  atomic_file_free (file);
  return TRUE;
}

void
th_atomic_file_abort (ThAtomicFile *file)
{
  if (file == NULL)
    return;
  if (file->tmp_path != file->path)
    g_unlink (file->tmp_path);
  close (file->fd);
  unregister_tmp (file->slot);
  atomic_file_free (file);
}

gboolean
th_atomic_file_set_contents (const char *path, const void *data, gssize len, GError **error)
{
  ThAtomicFile *file;

  g_return_val_if_fail (path != NULL && (data != NULL || len == 0), FALSE);

  file = th_atomic_file_new (path, error);
  if (file == NULL)
    return FALSE;
  if (!th_atomic_file_write (file, data, len < 0 ? strlen (data) : (gsize) len, error)) {
    th_atomic_file_abort (file);
    return FALSE;
  }
  return th_atomic_file_commit (file, error);
}
