/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-stream.h: the payloads of the project's own GStreamer streams, as plain C so
 * that tools and tests read them without GStreamer. Host byte order: the streams
 * do not leave a process (serialise them through the timing formats instead).
 *
 * application/x-th-phonemes: one buffer per phoneme (PTS = start, DURATION =
 * length), payload one ThPhonemeRecord. Caps name the symbols' alphabet
 * (alphabet=ipa|espeak|arpabet|sampa|polly|internal).
 *
 * Caps field utterances=whole: the source knows each utterance's phonemes all at
 * once and sends them ahead of their time (phonemesrc from text or a timing file),
 * each utterance closed by a serialized custom downstream event of structure name
 * TH_UTTERANCE_COMPLETE_EVENT (field "end", guint64: the utterance's end in stream
 * time, ns). Without the field the phonemes stream in and may come just in time.
 *
 * application/x-th-mouth-units, framerate=N/D: one buffer per video frame, payload
 * one ThMouthUnitRecord.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_PHONEMES_CAPS_NAME "application/x-th-phonemes"
#define TH_MOUTH_UNITS_CAPS_NAME "application/x-th-mouth-units"
#define TH_PHONEMES_UTTERANCES_FIELD "utterances"
#define TH_PHONEMES_UTTERANCES_WHOLE "whole"
#define TH_UTTERANCE_COMPLETE_EVENT "th-utterance-complete"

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

/* ---- reading payloads that came from elsewhere (the elements, th-fuzz) ---- */

#define TH_STREAM_ERROR (th_stream_error_quark ())
GQuark th_stream_error_quark (void);

typedef enum {
  TH_STREAM_ERROR_MALFORMED, /* wrong size, unterminated or non-UTF-8 symbol, bad index */
} ThStreamError;

/* The SIZE bytes at DATA as a phoneme record: exactly sizeof (ThPhonemeRecord), a
 * symbol NUL-terminated in its field and UTF-8. */
gboolean th_phoneme_record_read (const void *data, gsize size, ThPhonemeRecord *rec,
                                 GError **error);
/* The SIZE bytes at DATA as a mouth-unit record of a database of N_UNITS units: exactly
 * sizeof (ThMouthUnitRecord), unit < N_UNITS or TH_UNIT_REST, a phoneme of the set. */
gboolean th_mouth_unit_record_read (const void *data, gsize size, guint n_units,
                                    ThMouthUnitRecord *rec, GError **error);

G_END_DECLS
