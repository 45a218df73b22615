/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-align.h: aligning a transcript's phonemes to recorded speech.
 *
 * The transcript is spoken by espeak-ng (th-tts), whose phoneme timing is exact;
 * MFCC features of the synthetic and of the recorded speech are warped onto each
 * other by DTW (slope 1/3..3, between the recording's detected speech and the
 * synthetic speech, both with a little silence around), and every synthetic
 * phoneme boundary is carried
 * through the warping path onto the recording; a local search then moves each
 * boundary to the strongest spectral change nearby. Given word boundaries (e.g. a
 * GRID .align), every word is aligned inside its own interval, so an error cannot
 * spread across words. A given phoneme alignment is taken as it is.
 *
 * The result is a ThTiming of phonemes in espeak's alphabet, covering the whole
 * recording (silences as "_" pauses), with the word level filled.
 */
#pragma once

#include <glib.h>

#include "th-timing.h"
#include "th-tts.h"

G_BEGIN_DECLS

typedef struct {
  ThTtsOptions tts;     /* the reference voice; default espeak "en" at 175 wpm */
  double hop_ms;        /* feature frame step, default 5 */
  gboolean refine;      /* local boundary search after the DTW, default TRUE */
  double refine_ms;     /* how far a boundary may move in the search, default 20 */
  double speech_db;     /* frames within this many dB of the loudest are speech, 25 */
} ThAlignOptions;

void th_align_options_init (ThAlignOptions *opts);

#define TH_ALIGN_ERROR (th_align_error_quark ())
GQuark th_align_error_quark (void);

typedef enum {
  TH_ALIGN_ERROR_TRANSCRIPT,  /* empty or not UTF-8, or espeak speaks nothing of it */
  TH_ALIGN_ERROR_AUDIO,       /* no samples, a bad rate, or silence only */
  TH_ALIGN_ERROR_TOO_SHORT,   /* the recording is too short for the transcript */
  TH_ALIGN_ERROR_WORDS,       /* the given word timing does not fit the recording */
  TH_ALIGN_ERROR_FAILED,      /* synthesis or warping failed (message says why) */
} ThAlignError;

/* Aligns TRANSCRIPT (UTF-8; may be NULL when GIVEN has words or phonemes) to the
 * N_SAMPLES mono SAMPLES at RATE Hz. GIVEN (may be NULL): a timing of the same
 * recording; with phonemes it is returned as it is (a copy), with words each word
 * is aligned inside its interval (the words' text is what is spoken; pauses such
 * as "sil" and "sp" become silence). */
ThTiming *th_align (const ThAlignOptions *opts, const float *samples, gsize n_samples,
                    guint rate, const char *transcript, const ThTiming *given,
                    GError **error);

/* The words of TIMING as a timing of kind TH_TIMING_WORDS (pauses such as "sil"
 * kept): its segments when it is of that kind (a GRID .align), else its word
 * level (Polly word marks, Azure word boundaries: no phoneme segments). NULL when
 * it has no words (and no error set), or with ERROR set when one is invalid. */
ThTiming *th_align_given_words (const ThTiming *timing, GError **error);

/* Phonemes inside the given words without the recording (a timing file alone):
 * each word of WORDS (as th_align_given_words gives) is spoken by espeak-ng
 * (OPTS->tts; NULL: defaults) and its phonemes are spread over the word's
 * interval in proportion to their synthetic durations, stretched at most
 * TH_ALIGN_MAX_STRETCH times (word marks that only give starts make a word last
 * up to the next one: the rest is the pause after it). Pauses and gaps are "_".
 * The result has the shape of th_align's (espeak's alphabet, the word level
 * filled), covering WORDS up to its end. */
#define TH_ALIGN_MAX_STRETCH 2.0
ThTiming *th_align_spread_words (const ThAlignOptions *opts, const ThTiming *words,
                                 GError **error);

/* A deep copy of TIMING (segments, words, events, text). */
ThTiming *th_timing_copy_for_align (const ThTiming *timing);

/* Accuracy of HYP against TRUTH, both timings of the same recording.
 * Word level: for every non-pause word of TRUTH's word level (or its segments when
 * TRUTH is of kind words), matched in order to HYP's words (by text where the
 * counts differ), |start - start'| and |end - end'| in ms are appended to ERRORS_MS.
 * Phoneme level: the non-pause phonemes of both, matched by an edit-distance
 * alignment of their internal phonemes; the start of every matched phoneme and
 * the end of every one followed by a pause (or last) give an error each.
 * Returns the number of errors appended. */
guint th_align_word_errors (const ThTiming *hyp, const ThTiming *truth, GArray *errors_ms);
guint th_align_phoneme_errors (const ThTiming *hyp, const ThTiming *truth, GArray *errors_ms);

/* The Q-quantile (0..1) of N doubles (sorted in place, linear interpolation). */
double th_align_quantile (double *values, guint n, double q);

G_END_DECLS
