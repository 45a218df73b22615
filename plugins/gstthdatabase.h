/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstthdatabase.h: one speaker database per pipeline, shared through a GstContext.
 *
 * The elements that read a speaker database (unitselect, speakersrc,
 * mouthcompositor) get it here by name (a file, or "random:UNITS[:SEED]",
 * th_db_name_parse). The first of them to open a name posts a HAVE_CONTEXT
 * message with it; the bins keep that context, and the others, asking with a
 * NEED_CONTEXT message, receive it and use the same ThDb, mapped once, as GL
 * elements share a GstGLDisplay. A context holds every database opened in the
 * pipeline, so elements on different databases each share theirs. */
#pragma once

#include <gst/gst.h>

#include "th-db.h"

G_BEGIN_DECLS

/* The GstContext type; its structure holds "n-databases" (guint) and, for each
 * I < n, "name-I" (string) and "database-I" (GST_TYPE_TH_DB). */
#define GST_TH_DATABASE_CONTEXT_TYPE "talkinghead.database"

#define GST_TYPE_TH_DB (gst_th_db_get_type ())
GType gst_th_db_get_type (void);

/* The database NAME for ELEMENT: from the pipeline's context when an element has
 * opened it already, else opened now (when CREATE) and offered to the others.
 * Returns a new reference; NULL with ERROR set when it cannot be opened, or
 * (without CREATE) with no error when no element has opened it yet. Call it
 * from the state change to PAUSED, not from a streaming thread. */
ThDb *gst_th_database_acquire (GstElement *element, const char *name, gboolean create,
                               GError **error);

/* The database NAME in CONTEXT (a new reference), or NULL. */
ThDb *gst_th_database_from_context (GstContext *context, const char *name);

G_END_DECLS
