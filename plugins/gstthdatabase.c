/* gstthdatabase.c: opening a speaker database by name (file or random:). */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstthdatabase.h"

#include <glib/gstdio.h>

static ThDb *
open_random (const char *name, GError **error)
{
  g_auto (GStrv) parts = g_strsplit (name, ":", -1);
  guint n_parts = g_strv_length (parts);
  guint64 n = 0, seed = 1;
  ThDbRandomOptions options;
  g_autoptr (ThDbWriter) writer = NULL;
  g_autofree char *path = NULL;
  ThDb *db;
  int fd;

  if (n_parts < 2 || n_parts > 3
      || !g_ascii_string_to_unsigned (parts[1], 10, 1, 10000000, &n, NULL)
      || (n_parts == 3 && !g_ascii_string_to_unsigned (parts[2], 10, 0, G_MAXUINT32, &seed, NULL))) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID,
                 "Invalid random database \"%s\": expected random:UNITS[:SEED]", name);
    return NULL;
  }
  th_db_random_options_init (&options, (guint) n, (guint32) seed);
  /* every unit selectable: the indices are those of th_unit_table_new_random */
  options.held_out_every = 0;
  writer = th_db_writer_new_random (&options);
  fd = g_file_open_tmp ("th-random-XXXXXX.thdb", &path, error);
  if (fd < 0)
    return NULL;
  g_close (fd, NULL);
  db = th_db_writer_write (writer, path, error) ? th_db_open (path, error) : NULL;
  /* the mapping stays valid without its name */
  g_unlink (path);
  return db;
}

ThDb *
gst_th_database_open (const char *name, GError **error)
{
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  if (name == NULL || *name == '\0') {
    g_set_error_literal (error, TH_DB_ERROR, TH_DB_ERROR_IO,
                         "No database given (set the database property)");
    return NULL;
  }
  if (g_str_has_prefix (name, "random:"))
    return open_random (name, error);
  return th_db_open (name, error);
}
