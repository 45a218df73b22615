/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-media-audio.h: the audio track of a recording, decoded by GStreamer.
 *
 * Any file or URI GStreamer can read (uridecodebin): the first audio stream,
 * converted to mono and resampled to the rate asked for, into memory. For the
 * th-* tools (th-align, th-build-db); lib/ never links GStreamer.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_MEDIA_AUDIO_ERROR (th_media_audio_error_quark ())
GQuark th_media_audio_error_quark (void);

typedef enum {
  TH_MEDIA_AUDIO_ERROR_NOT_FOUND,  /* no such file */
  TH_MEDIA_AUDIO_ERROR_NO_AUDIO,   /* the recording has no audio stream */
  TH_MEDIA_AUDIO_ERROR_DECODE,     /* GStreamer could not read or decode it */
  TH_MEDIA_AUDIO_ERROR_INIT,       /* GStreamer or a needed element is missing */
} ThMediaAudioError;

typedef enum {
  TH_MEDIA_AUDIO_F32,  /* float in [-1, 1] */
  TH_MEDIA_AUDIO_S16,  /* gint16 */
} ThMediaAudioFormat;

/* Initializes GStreamer if it is not yet (the decoders do it too). */
gboolean th_media_audio_init (GError **error);

/* Decodes the audio of LOCATION (a path or a URI) to mono FORMAT samples at RATE
 * Hz: *SAMPLES (g_free) holds *N_SAMPLES of them. Calls gst_init_check() when
 * GStreamer is not initialized yet. Thread-safe (one pipeline per call). */
gboolean th_media_audio_decode (const char *location, guint rate, ThMediaAudioFormat format,
                                gpointer *samples, gsize *n_samples, GError **error);

/* The same, and *FIRST_TIME (may be NULL): the stream time (ns) of the first
 * sample, -1 when the stream had no timestamps. A recording whose audio starts
 * after its video says so here. */
gboolean th_media_audio_decode_timed (const char *location, guint rate, ThMediaAudioFormat format,
                                      gpointer *samples, gsize *n_samples, gint64 *first_time,
                                      GError **error);

/* The same, float. */
gboolean th_media_audio_decode_float (const char *location, guint rate, float **samples,
                                      gsize *n_samples, GError **error);

G_END_DECLS
