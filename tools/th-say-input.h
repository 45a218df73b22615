/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-input.h: what th-say is told, checked before a pipeline starts.
 *
 * Exit statuses of th-say (documented in --help and the README): 2 when the
 * command line is wrong (an unknown option, language, voice or format, a rate out
 * of range, no text), 1 when the run fails (a missing or damaged database or audio
 * file, no display, a pipeline error). */
#pragma once

#include <glib.h>

#include "th-timing.h"

G_BEGIN_DECLS

/* The espeak-ng voice for --language LANGUAGE and --voice VOICE (either may be
 * NULL): VOICE is a variant (m3, f2, croak ...) spoken as LANGUAGE+VOICE, or a
 * full voice name (en-us, de, en-us+f2) that stands for the language itself.
 * NULL with an error naming what is unknown. */
char *th_say_resolve_voice (const char *language, const char *voice, GError **error);

/* Whether RATE (words per minute, 0: the default) is one espeak-ng speaks. */
gboolean th_say_check_rate (int rate, GError **error);

/* Why the speaker database PATH cannot be used ("truncated: 63472 of 2368606
 * bytes" ...), or TRUE; "random:N" names are left to the elements. */
gboolean th_say_check_database (const char *path, GError **error);

/* The phoneme timing of the speech in AUDIO: TIMING_PATH read as it is (any
 * supported format) when it has phonemes or visemes; aligned in process when it
 * has only words (each word's phonemes inside the word) or when only TRANSCRIPT
 * is given. *DURATION: the audio's length in ns. VOICE: the espeak-ng voice of
 * the reference speech (NULL: en). */
ThTiming *th_say_speech_timing (const char *audio, const char *timing_path,
                                const char *transcript, const char *voice,
                                gint64 *duration, GError **error);

G_END_DECLS
