/* gstthdatabase.h: opening the speaker database of an element by name.
 *
 * NAME is a database file, or "random:UNITS[:SEED]": a random database of
 * th_db_writer_new_random (UNITS >= 1, no held-out sequences), whose units are
 * exactly those of unitselect's "random:UNITS[:SEED]" unit table, so that a
 * fake-source pipeline needs no database file. */
#pragma once

#include <glib.h>

#include "th-db.h"

G_BEGIN_DECLS

ThDb *gst_th_database_open (const char *name, GError **error);

G_END_DECLS
