/* th-rest-unit.h: the database's mouth at rest, shown in every silence. */
#pragma once

#include <glib.h>

#include "th-db.h"

G_BEGIN_DECLS

/* The rest unit of DB, chosen deterministically (the same file gives the same
 * unit): among the selectable units labelled silence (preferring those with two
 * silence frames recorded on either side, away from speech), the closed ones
 * (opening at most the lower quartile of theirs), and of those the most typical:
 * the least squared robust z-scores (distance to the median over 1.4826 x the
 * median absolute deviation) of the lip width plus the mean one of the
 * features. Geometry tracks that are NaN are left out. Without silence units
 * the same rule runs over all selectable units (all units if none is
 * selectable). */
guint th_db_rest_unit (const ThDb *db);

G_END_DECLS
