/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-readers.c: the table of timing readers, format detection, file I/O.
 *
 * Each reader is a const descriptor in its own file (th-timing-<format>.c), as
 * FFmpeg's filters are; this table is the only place that lists them all.
 */
#include "th-timing.h"
#include "th-atomic-file.h"

#include <errno.h>
#include <fcntl.h>
#include <glib/gstdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Larger timing files are no timing files: refuse before reading them whole. */
#define MAX_FILE_SIZE (G_GINT64_CONSTANT (256) * 1024 * 1024)

static const ThTimingReader *const readers[] = {
  /* the order breaks ties that the file name does not */
  &th_timing_reader_textgrid,
  &th_timing_reader_json,
  &th_timing_reader_polly,
  &th_timing_reader_azure,
  &th_timing_reader_elevenlabs,
  &th_timing_reader_google,
  &th_timing_reader_festival,
  &th_timing_reader_htk,
  &th_timing_reader_grid,
  NULL,
};

const ThTimingReader *const *
th_timing_readers (void)
{
  return readers;
}

const ThTimingReader *
th_timing_reader_by_name (const char *name)
{
  g_return_val_if_fail (name != NULL, NULL);

  for (guint i = 0; readers[i]; i++)
    if (g_ascii_strcasecmp (readers[i]->name, name) == 0)
      return readers[i];
  return NULL;
}

static gboolean
has_utf16_bom (const char *data, gsize len)
{
  const guchar *u = (const guchar *) data;
  return len >= 2 && ((u[0] == 0xFF && u[1] == 0xFE) || (u[0] == 0xFE && u[1] == 0xFF));
}

/* FILENAME's extension (after the last dot of the base name), or NULL. */
static const char *
extension_of (const char *filename)
{
  const char *base, *dot;

  if (!filename)
    return NULL;
  base = strrchr (filename, G_DIR_SEPARATOR);
  base = base ? base + 1 : filename;
  dot = strrchr (base, '.');
  return dot && dot != base ? dot + 1 : NULL;
}

static gboolean
reader_has_extension (const ThTimingReader *reader, const char *ext)
{
  for (guint i = 0; ext && reader->extensions && reader->extensions[i]; i++)
    if (g_ascii_strcasecmp (reader->extensions[i], ext) == 0)
      return TRUE;
  return FALSE;
}

/* The reader that probes best; among equals the one FILENAME's extension names. */
static const ThTimingReader *
detect (const char *data, gsize len, const char *filename, GError **error)
{
  const char *ext = extension_of (filename);
  const ThTimingReader *best = NULL;
  int best_score = 0;

  for (guint i = 0; readers[i]; i++) {
    int score = readers[i]->probe (data, len);
    if (score > best_score
        || (score == best_score && score > 0 && !reader_has_extension (best, ext)
            && reader_has_extension (readers[i], ext))) {
      best = readers[i];
      best_score = score;
    }
  }
  if (!best)
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT,
                         "Not a timing file of a known format (TextGrid, HTK .lab, Polly "
                         "speech marks, Azure Speech events, ElevenLabs alignment, Google "
                         "timepoints, Festival/MaryTTS segments, GRID .align, JSON)");
  return best;
}

ThTiming *
th_timing_read_data (const char *data, gsize len, const char *format, const char *filename,
                     GError **error)
{
  const ThTimingReader *reader;
  gboolean utf16;

  g_return_val_if_fail (data != NULL || len == 0, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  /* only Praat writes UTF-16 (with a BOM); everything else must be UTF-8 */
  utf16 = has_utf16_bom (data, len);
  if (!utf16 && !th_timing_check_utf8 (data, len, error))
    return NULL;
  if (format && g_ascii_strcasecmp (format, "auto") != 0) {
    reader = th_timing_reader_by_name (format);
    if (!reader) {
      g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT,
                   "Unknown timing format \"%s\"", format);
      return NULL;
    }
  } else {
    reader = detect (data, len, filename, error);
    if (!reader)
      return NULL;
  }
  if (utf16 && reader != &th_timing_reader_textgrid) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING,
                 "UTF-16 is only read in TextGrids, not in %s files", reader->name);
    return NULL;
  }
  return reader->read (data, len, error);
}

static gboolean
set_io_error (GError **error, const char *path, const char *what, const char *message)
{
  g_autofree char *name = g_filename_display_name (path);
  g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_IO, "Cannot %s %s: %s", what, name,
               message);
  return FALSE;
}

/* PATH's bytes, at most MAX_FILE_SIZE of them. The size is counted as it is read:
 * stat says 0 for /dev/zero and /proc files, and a file may grow meanwhile. */
static char *
read_bounded (const char *path, gsize *len, GError **error)
{
  g_autoptr (GByteArray) buf = g_byte_array_new ();
  int fd = g_open (path, O_RDONLY | O_CLOEXEC, 0);

  if (fd < 0) {
    int e = errno;
    set_io_error (error, path, "read", g_strerror (e));
    return NULL;
  }
  for (;;) {
    guint8 chunk[65536];
    gssize n = read (fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0) {
      int e = errno;
      close (fd);
      set_io_error (error, path, "read", g_strerror (e));
      return NULL;
    }
    if (n == 0)
      break;
    if (buf->len + (gsize) n > MAX_FILE_SIZE) {
      close (fd);
      set_io_error (error, path, "read",
                    "larger than 256 MiB, which no timing file is (is it the right file?)");
      return NULL;
    }
    g_byte_array_append (buf, chunk, (guint) n);
  }
  close (fd);
  *len = buf->len;
  g_byte_array_append (buf, (const guint8 *) "", 1); /* NUL-terminated, as readers like */
  return (char *) g_byte_array_free (g_steal_pointer (&buf), FALSE);
}

ThTiming *
th_timing_read_file (const char *path, const char *format, GError **error)
{
  g_autofree char *data = NULL;
  ThTiming *timing;
  GStatBuf st;
  gsize len = 0;

  g_return_val_if_fail (path != NULL, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  if (g_stat (path, &st) == 0 && S_ISDIR (st.st_mode)) {
    set_io_error (error, path, "read", "it is a folder, not a timing file");
    return NULL;
  }
  data = read_bounded (path, &len, error);
  if (data == NULL)
    return NULL;
  timing = th_timing_read_data (data, len, format, path, error);
  if (!timing) {
    g_autofree char *name = g_filename_display_name (path);
    g_prefix_error (error, "%s: ", name);
  }
  return timing;
}

gboolean
th_timing_write_file (const ThTiming *timing, const char *path, const char *format,
                      GError **error)
{
  g_autoptr (GError) local = NULL;
  g_autofree char *text = NULL;
  const char *name = format;

  g_return_val_if_fail (timing != NULL, FALSE);
  g_return_val_if_fail (path != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if (!name || g_ascii_strcasecmp (name, "auto") == 0)
    name = extension_of (path);
  if (name && g_ascii_strcasecmp (name, "textgrid") == 0) {
    text = th_timing_to_textgrid (timing);
  } else if (name && g_ascii_strcasecmp (name, "json") == 0) {
    text = th_timing_to_json (timing);
  } else {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT,
                 "Cannot write timing format \"%s\" (only textgrid and json)",
                 name ? name : "(no extension)");
    return FALSE;
  }
  if (!th_atomic_file_set_contents (path, text, -1, &local))
    return set_io_error (error, path, "write", local->message);
  return TRUE;
}
