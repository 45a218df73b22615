/* th-units-open.c: unit tables by name. */
#include "th-units-open.h"

#include <stdlib.h>
#include <string.h>

#include "th-db.h"
#include "th-units-random.h"

static ThUnitTable *
open_random (const char *spec, GError **error)
{
  g_auto (GStrv) parts = g_strsplit (spec, ":", -1);
  guint64 n = 0, seed = 1;
  guint n_parts = g_strv_length (parts);

  if (n_parts < 2 || n_parts > 3 || !g_ascii_string_to_unsigned (parts[1], 10, 100, 10000000, &n, NULL)
      || (n_parts == 3 && !g_ascii_string_to_unsigned (parts[2], 10, 0, G_MAXUINT32, &seed, NULL))) {
    g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN,
                 "Invalid random database \"%s\": expected random:UNITS[:SEED] with 100 <= UNITS <= 10^7",
                 spec);
    return NULL;
  }
  return th_unit_table_new_random ((guint) n, (guint32) seed);
}

ThUnitTable *
th_unit_table_open (const char *spec, GError **error)
{
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  if (spec == NULL || *spec == '\0') {
    g_set_error_literal (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN, "No database given");
    return NULL;
  }
  if (g_str_has_prefix (spec, "random:"))
    return open_random (spec, error);
  {
    g_autoptr (GError) local = NULL;
    g_autoptr (ThDb) db = th_db_open (spec, &local);
    if (db == NULL) {
      /* th_db_open's message names the path and the fault */
      g_set_error_literal (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN, local->message);
      return NULL;
    }
    return th_db_unit_table (db);
  }
}
