/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mp4-opus.h: the Opus header of an MP4 file, big-endian as the spec says.
 *
 * GStreamer 1.22's mp4mux writes the fields of the Opus specific box ("dOps",
 * the Opus-in-ISOBMFF spec: PreSkip, InputSampleRate, OutputGain, all
 * big-endian) little-endian. ffmpeg and browsers then read a pre-skip of 14337
 * samples instead of 312 and drop the first 0.3 s of speech; GStreamer's own
 * qtdemux ignores the pre-skip and plays either way. The repair rewrites the
 * fields in place: no box changes its size, so it works on a whole file as on
 * the moov box alone as a muxer pushes it.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* Walks the MP4 boxes in DATA (LEN bytes: a file, or one or more whole
 * top-level boxes such as a moov) down moov/trak/mdia/minf/stbl/stsd/Opus/dOps
 * and rewrites every dOps big-endian that was written little-endian (told by
 * the input sample rate, which only one byte order makes a plausible rate). A
 * box that is damaged or cut off ends the walk there. Returns how many boxes
 * were rewritten (0: no Opus, or already right). */
guint th_mp4_fix_opus (guint8 *data, gsize len);

G_END_DECLS
