/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-units-open.c: speaker databases and unit tables by name. */
#include "th-units-open.h"

#include <string.h>

#include "th-units-random.h"

gboolean
th_db_name_parse (const char *name, ThDbName *parsed, GError **error)
{
  g_auto (GStrv) parts = NULL;
  guint64 n = 0, seed = 1;
  guint n_parts;

  g_return_val_if_fail (parsed != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  memset (parsed, 0, sizeof *parsed);
  if (name == NULL || *name == '\0') {
    g_set_error_literal (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN,
                         "No database given (a speaker database file, or random:UNITS[:SEED])");
    return FALSE;
  }
  if (!g_str_has_prefix (name, "random:"))
    return TRUE;
  parts = g_strsplit (name, ":", -1);
  n_parts = g_strv_length (parts);
  if (n_parts < 2 || n_parts > 3
      || !g_ascii_string_to_unsigned (parts[1], 10, TH_DB_NAME_MIN_RANDOM_UNITS,
                                      TH_DB_NAME_MAX_RANDOM_UNITS, &n, NULL)
      || (n_parts == 3 && !g_ascii_string_to_unsigned (parts[2], 10, 0, G_MAXUINT32, &seed, NULL))) {
    g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN,
                 "Invalid random database \"%s\": expected random:UNITS[:SEED] with %d <= UNITS "
                 "<= %d and 0 <= SEED < 2^32", name, TH_DB_NAME_MIN_RANDOM_UNITS,
                 TH_DB_NAME_MAX_RANDOM_UNITS);
    return FALSE;
  }
  parsed->random = TRUE;
  parsed->n_units = (guint) n;
  parsed->seed = (guint32) seed;
  return TRUE;
}

static ThDb *
open_random (const char *name, const ThDbName *parsed, GError **error)
{
  g_autoptr (ThDbWriter) writer = NULL;
  g_autoptr (GBytes) bytes = NULL;
  g_autoptr (GError) local = NULL;
  ThDbRandomOptions options;
  ThDb *db;

  if (parsed->n_units > TH_DB_NAME_MAX_RANDOM_DB_UNITS) {
    g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN,
                 "Random database \"%s\": at most %d units with images (only unitselect, which "
                 "needs no images, takes up to %d)", name, TH_DB_NAME_MAX_RANDOM_DB_UNITS,
                 TH_DB_NAME_MAX_RANDOM_UNITS);
    return NULL;
  }
  th_db_random_options_init (&options, parsed->n_units, parsed->seed);
  /* every unit selectable: the indices are those of th_unit_table_new_random */
  options.held_out_every = 0;
  writer = th_db_writer_new_random (&options);
  bytes = th_db_writer_to_bytes (writer, &local);
  db = bytes ? th_db_open_bytes (bytes, &local) : NULL;
  if (!db)
    g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN, "Random database \"%s\": %s", name,
                 local->message);
  return db;
}

ThDb *
th_db_open_name (const char *name, GError **error)
{
  g_autoptr (GError) local = NULL;
  ThDbName parsed;
  ThDb *db;

  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  if (!th_db_name_parse (name, &parsed, error))
    return NULL;
  if (parsed.random)
    return open_random (name, &parsed, error);
  db = th_db_open (name, &local);
  if (!db)  /* th_db_open's message names the path and the fault */
    g_set_error_literal (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN, local->message);
  return db;
}

ThUnitTable *
th_unit_table_open (const char *name, GError **error)
{
  g_autoptr (ThDb) db = NULL;
  ThDbName parsed;

  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  if (!th_db_name_parse (name, &parsed, error))
    return NULL;
  if (parsed.random)
    return th_unit_table_new_random (parsed.n_units, parsed.seed);
  db = th_db_open_name (name, error);
  return db ? th_db_unit_table (db) : NULL;
}
