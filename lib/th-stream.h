/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-stream.h: the payloads of the project's own GStreamer streams, as plain C so
 * that tools and tests read them without GStreamer. Host byte order: the streams
 * do not leave a process (serialise them through the timing formats instead).
 *
 * application/x-th-phonemes: one buffer per phoneme (PTS = start, DURATION =
 * length), payload one ThPhonemeRecord. Caps name the symbols' alphabet
 * (alphabet=ipa|espeak|arpabet|sampa|polly|internal).
 *
 * application/x-th-mouth-units, framerate=N/D: one buffer per video frame, payload
 * one ThMouthUnitRecord.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_PHONEMES_CAPS_NAME "application/x-th-phonemes"
#define TH_MOUTH_UNITS_CAPS_NAME "application/x-th-mouth-units"

#define TH_PHONEME_SYMBOL_MAX 27

typedef struct {
  guint32 flags;                           /* ThSegmentFlags */
  char symbol[TH_PHONEME_SYMBOL_MAX + 1];  /* UTF-8, NUL-terminated */
} ThPhonemeRecord;

G_STATIC_ASSERT (sizeof (ThPhonemeRecord) == 32);

/* The unit of a frame of silence or a gap: the database's rest mouth (closed,
 * neutral). */
#define TH_UNIT_REST G_MAXUINT32

typedef enum {
  TH_MOUTH_UNIT_REST = 1 << 0,     /* silence or gap: no search ran for this frame */
  TH_MOUTH_UNIT_UTTERANCE_START = 1 << 1,
} ThMouthUnitFlags;

typedef struct {
  guint32 unit;          /* index in the database's unit table, or TH_UNIT_REST */
  guint32 sequence;      /* recorded sentence of the unit */
  guint32 frame;         /* frame of the unit within its sentence */
  guint32 phoneme;       /* ThPhoneme targeted at this frame */
  float target_cost;     /* eq. (1) */
  float concat_cost;     /* eq. (2) against the previous frame's unit */
  guint32 flags;         /* ThMouthUnitFlags */
  guint32 reserved;
} ThMouthUnitRecord;

G_STATIC_ASSERT (sizeof (ThMouthUnitRecord) == 32);

G_END_DECLS
