/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-mp4.h: repairs GStreamer 1.22's Opus-in-MP4 header in place.
 *
 * mp4mux 1.22 writes the fields of the Opus specific box ("dOps", ISO/IEC
 * 23003-5 / the Opus-in-ISOBMFF spec: PreSkip, InputSampleRate, OutputGain, all
 * big-endian) little-endian. ffmpeg and browsers then read a pre-skip of 14337
 * samples instead of 312 and drop the first 0.3 s of speech; GStreamer's own
 * qtdemux ignores the pre-skip and plays either way. The box walk is
 * lib/th-mp4-opus.h's, which the mp4opusfix element applies in a pipeline. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* Finds every dOps box in the MP4 file PATH and rewrites its fields big-endian
 * when they were written little-endian (told by the input sample rate, which
 * only one byte order makes a plausible rate). *FIXED (may be NULL): how many
 * boxes were rewritten. A file without Opus is left as it is. */
gboolean th_say_mp4_fix_opus (const char *path, guint *fixed, GError **error);

G_END_DECLS
