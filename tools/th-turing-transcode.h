/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-turing-transcode.h: one clip of the Turing test's set, WebM (VP8 + Opus) as
 * Chromium plays it: the video of one file and the audio of another (or the same).
 *
 * Real and synthetic clips go through this one encoder with the same settings and
 * the synthetic ones take their audio from the recording, so neither the codec, the
 * bit rate, the frame size nor the sound tells them apart.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* Writes OUT from the first video stream of VIDEO and the first audio stream of
 * AUDIO, at 25 fps, scaled to WIDTH x HEIGHT (0: the video's own size). *OUT_WIDTH /
 * *OUT_HEIGHT (may be NULL) receive the size written. */
gboolean th_turing_transcode (const char *video, const char *audio, const char *out, int width,
                              int height, int *out_width, int *out_height, GError **error);

G_END_DECLS

G_BEGIN_DECLS
/* The first audio stream of MEDIA as a 16-bit mono 48 kHz WAV (th-say --audio reads
 * WAV reliably; some decoders of recordings give planar audio it refuses). */
gboolean th_turing_extract_wav (const char *media, const char *wav, GError **error);
G_END_DECLS
