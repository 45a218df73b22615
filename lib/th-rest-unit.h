/* SPDX-License-Identifier: LGPL-2.1-or-later */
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

/* A mouth at rest that lives: the longest run of consecutively recorded silence
 * frames away from speech (th_db_rest_unit's rule for "quiet") whose lips stay
 * closed (opening at most the median of the quiet frames'), at most
 * TH_REST_RUN_MAX frames of it. A still image in a moving face is what gives a
 * pasted mouth away (camera noise, breathing, small lip movements are missing);
 * a real recording of the speaker at rest has them. Writes the run's first unit
 * into *FIRST and returns its length; where no run of TH_REST_RUN_MIN frames
 * exists, the run is th_db_rest_unit alone (length 1). Deterministic. */
#define TH_REST_RUN_MIN 4
#define TH_REST_RUN_MAX 50
guint th_db_rest_run (const ThDb *db, guint *first);

/* The unit of rest frame K of a run of N from FIRST: forth and back through it
 * (0 1 .. N-1 N-2 .. 1 0 1 ..), so it never jumps from the end to the start. */
guint th_rest_run_unit (guint first, guint n, guint64 k);

G_END_DECLS
