/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mkv-writer.h: writes BGRx video frames and S16 mono audio into Matroska
 * (FFV1, lossless, and FLAC) through a GStreamer appsrc pipeline. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct _ThMkvWriter ThMkvWriter;

/* gst_init must have run. Errors are GStreamer's (a missing encoder names its
 * package). */
ThMkvWriter *th_mkv_writer_new (const char *path, guint width, guint height, int fps_n,
                                int fps_d, guint sample_rate, GError **error);
/* Frame I (BGRx, top-down, width * 4 stride) and the audio of its duration. */
gboolean th_mkv_writer_push (ThMkvWriter *w, const guint8 *bgrx, const gint16 *samples,
                             gsize n_samples, GError **error);
/* Ends the streams, waits until the file is complete and only then gives it its name
 * (until then it is PATH.tmp-XXXXXX); frees W. */
gboolean th_mkv_writer_finish (ThMkvWriter *w, GError **error);
/* Stops without finishing: PATH is left as it was. */
void th_mkv_writer_free (ThMkvWriter *w);

/* Decodes PATH and counts its video frames and audio samples (a check that a
 * written file is whole). */
gboolean th_mkv_count (const char *path, guint64 *frames, guint64 *samples, GError **error);

G_END_DECLS
