/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-timing.c: the phoneme timing of one clip of the analysis
 * (th-analysis-build.h). */
#include "th-analysis-build.h"

#include "th-tts.h"

/* Each non-pause word of WORDS as espeak-ng speaks it, its phonemes stretched
 * onto the word's interval in the proportions of espeak's durations. */
static ThTiming *
proportional_timing (const ThTiming *words, GError **error)
{
  g_autoptr (ThTiming) out = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_ESPEAK);

  for (guint w = 0; w < words->segments->len; w++) {
    const ThSegment *ws = &g_array_index (words->segments, ThSegment, w);
    g_autofree gint16 *samples = NULL;
    g_autoptr (ThTiming) spoken = NULL;
    gsize n = 0;
    gint64 total = 0, at = ws->start, acc = 0;

    if ((ws->flags & TH_SEGMENT_PAUSE) || th_timing_is_pause_label (ws->symbol))
      continue;
    th_timing_append_word (out, ws->start, ws->duration, ws->symbol, NULL);
    if (!th_tts_synthesize (NULL, ws->symbol, &samples, &n, &spoken, error))
      return NULL;
    for (guint i = 0; i < spoken->segments->len; i++) {
      const ThSegment *p = &g_array_index (spoken->segments, ThSegment, i);
      if (!(p->flags & TH_SEGMENT_PAUSE) && p->phoneme != TH_PH_SIL)
        total += p->duration;
    }
    for (guint i = 0; i < spoken->segments->len && total > 0; i++) {
      const ThSegment *p = &g_array_index (spoken->segments, ThSegment, i);
      gint64 end;
      if ((p->flags & TH_SEGMENT_PAUSE) || p->phoneme == TH_PH_SIL)
        continue;
      acc += p->duration;
      end = ws->start + (gint64) ((double) ws->duration * acc / total);
      if (end > at && !th_timing_append (out, at, end - at, p->symbol, p->flags, error))
        return NULL;
      at = MAX (at, end);
    }
  }
  th_timing_mark_word_starts (out);
  return g_steal_pointer (&out);
}

ThTiming *
th_analysis_clip_timing (const ThAlignOptions *align, const float *samples, gsize n_samples,
                         guint rate, const char *transcript, const char *align_path,
                         gboolean *proportional, GError **error)
{
  g_autoptr (ThTiming) given = NULL;
  GError *err = NULL;
  ThTiming *t;

  g_return_val_if_fail (align != NULL, NULL);
  if (proportional != NULL)
    *proportional = FALSE;
  if (align_path != NULL) {
    given = th_timing_read_file (align_path, NULL, error);
    if (given == NULL)
      return NULL;
    if (given->kind == TH_TIMING_PHONEMES || given->kind == TH_TIMING_VISEMES)
      return g_steal_pointer (&given);
  }
  t = th_align (align, samples, n_samples, rate, transcript, given, &err);
  if (t != NULL || given == NULL || given->kind != TH_TIMING_WORDS) {
    if (t == NULL)
      g_propagate_error (error, err);
    return t;
  }
  /* th-align could not place the phonemes of a word inside its interval (GRID's
   * fast speech, a word the recording swallows): a timing in the words' bounds
   * still beats losing the clip */
  if (proportional != NULL)
    *proportional = TRUE;
  g_clear_error (&err);
  return proportional_timing (given, error);
}
