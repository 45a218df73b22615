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

/* The mouth flags of the selectable units (th_unit_table_set_mouth_flags), one byte
 * per unit into FLAGS (th_db_n_selectable_units values):
 *  - TH_UNIT_AT_REST, what a silence away from speech may show: recorded in a quiet
 *    silence (th_db_rest_unit's rule), lips closed (opening at most the median of
 *    the quiet frames') and of a typical width (within TH_REST_WIDTH_SPREAD robust
 *    deviations, at least 5% of it, of the quiet frames' median). Without them a
 *    silence shows whatever silence the search finds cheapest: on GRID s1 now and
 *    then a breath, a lip smack or the narrow mouth that ends "now".
 *  - TH_UNIT_CLOSED, what a /p b m/ shows: an opening at most TH_CLOSED_FRACTION of
 *    the way from the 5th to the 95th percentile of the selectable units' (the
 *    rule th-eval's parameter-level closure uses).
 * Returns how many units have a flag. Deterministic. */
#define TH_REST_WIDTH_SPREAD 2.f
#define TH_CLOSED_FRACTION 0.2f
guint th_db_mouth_flags (const ThDb *db, guint8 *flags);

/* The unit of rest frame K of a run of N from FIRST: forth and back through it
 * (0 1 .. N-1 N-2 .. 1 0 1 ..), so it never jumps from the end to the start. */
guint th_rest_run_unit (guint first, guint n, guint64 k);

G_END_DECLS
