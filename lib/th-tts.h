/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-tts.h: espeak-ng text to speech with exact phoneme timings.
 *
 * One call synthesizes a whole text into memory: 22050 Hz mono S16 samples and a
 * ThTiming of the phonemes espeak-ng spoke, timed from its events to the sample.
 * espeak-ng is a process-wide, non-reentrant library: calls are serialized here.
 */
#pragma once

#include <glib.h>

#include "th-timing.h"

G_BEGIN_DECLS

typedef struct {
  const char *voice; /* espeak voice name e.g. "en", "en-us", "en+m3"; NULL = "en" */
  int rate;          /* words per minute, 0 = default 175 */
  int pitch;         /* 0..99, -1 = default */
  int range;         /* pitch range 0..99, -1 default */
} ThTtsOptions;

#define TH_TTS_OPTIONS_INIT { NULL, 0, -1, -1 }

#define TH_TTS_ERROR (th_tts_error_quark ())
GQuark th_tts_error_quark (void);

typedef enum {
  TH_TTS_ERROR_INIT,     /* espeak-ng or its data could not be loaded */
  TH_TTS_ERROR_VOICE,    /* no such voice */
  TH_TTS_ERROR_TEXT,     /* empty, whitespace-only or not UTF-8 */
  TH_TTS_ERROR_OPTION,   /* rate, pitch or range out of range */
  TH_TTS_ERROR_SYNTH,    /* synthesis failed or produced no sound */
} ThTtsError;

/* The rate of the samples th_tts_synthesize returns (22050). */
guint th_tts_sample_rate (void);

/* Speaks TEXT (UTF-8) with OPTS (NULL = defaults). On success *SAMPLES (g_free)
 * holds *N_SAMPLES samples and *TIMING the phoneme segments (TH_TIMING_PHONEMES,
 * TH_ALPHABET_ESPEAK): each segment starts at its phoneme event's sample, pauses
 * ("_", "_:") and the lead-in before the first phoneme are TH_PH_SIL segments with
 * TH_SEGMENT_PAUSE, the first phoneme of each word carries TH_SEGMENT_WORD_START,
 * and the raw events are in timing->events (sample_rate 22050, text = TEXT).
 * Segments cover [0, *n_samples) without gaps. Thread-safe (serialized). */
gboolean th_tts_synthesize (const ThTtsOptions *opts, const char *text,
                            gint16 **samples, gsize *n_samples, ThTiming **timing,
                            GError **error);

/* Whether espeak-ng knows VOICE (a name as ThTtsOptions.voice takes): its
 * language, and the variant after a "+" (espeak-ng itself ignores an unknown one). */
gboolean th_tts_voice_exists (const char *voice, GError **error);

/* TEXT (UTF-8) cut into sentences (after . ! ? and their CJK, Devanagari and
 * Arabic forms), each stripped of surrounding space; a sentence longer than
 * MAX_BYTES (at least 16) is cut at its last space before that. Long texts are
 * spoken piece by piece, so the first is heard before the last is synthesized.
 * Linear in the text's length. Empty pieces are left out. */
GPtrArray *th_tts_split_sentences (const char *text, gsize max_bytes);

G_END_DECLS
