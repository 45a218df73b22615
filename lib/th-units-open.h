/* th-units-open.h: opening a unit table by name, for elements and tools.
 *
 * "random:UNITS[:SEED]" gives a random speech-like table (th-units-random.h), for
 * fake-source pipelines and tests. Other names are speaker database files. */
#pragma once

#include "th-units.h"

G_BEGIN_DECLS

ThUnitTable *th_unit_table_open (const char *spec, GError **error);

G_END_DECLS
