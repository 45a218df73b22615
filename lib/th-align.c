/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-align.c: phoneme alignment by TTS + MFCC + DTW, refined on spectral change. */
#include "th-align.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "th-dtw.h"
#include "th-mfcc.h"

G_DEFINE_QUARK (th-align-error-quark, th_align_error)

/* silence put around the synthetic speech, to meet the silence around the
 * detected speech of the recording (ms) */
#define TTS_PAD_MS 100.0
/* how far past the detected speech the recording's part to warp onto reaches (ms) */
#define REC_MARGIN_MS 150.0
/* a recording shorter than this fraction of the synthetic speech cannot be it */
#define MIN_RATE_RATIO (1.0 / 3.0)
/* shortest phoneme the result keeps (ns) */
#define MIN_SEGMENT_NS (TH_SECOND / 1000)
/* Seg flag: the segment's start is given (a word edge), refinement leaves it */
#define SEG_FIXED_START (1u << 16)

void
th_align_options_init (ThAlignOptions *o)
{
  static const ThTtsOptions tts = TH_TTS_OPTIONS_INIT;

  g_return_if_fail (o != NULL);
  o->tts = tts;
  o->hop_ms = 5.0;
  o->refine = TRUE;
  o->refine_ms = 20.0;
  o->speech_db = 25.0;
}

/* ---- helpers ------------------------------------------------------------- */

typedef struct {
  gint64 start, end;   /* ns, recording time */
  char *symbol;        /* owned */
  guint flags;
} Seg;

static void
seg_clear (gpointer p)
{
  g_free (((Seg *) p)->symbol);
}

static GArray *
seg_array_new (void)
{
  GArray *a = g_array_new (FALSE, TRUE, sizeof (Seg));
  g_array_set_clear_func (a, seg_clear);
  return a;
}

static void
seg_add (GArray *a, gint64 start, gint64 end, const char *symbol, guint flags)
{
  Seg s = { start, end, g_strdup (symbol), flags };
  g_array_append_val (a, s);
}

static gboolean
is_pause (const ThSegment *s)
{
  return (s->flags & TH_SEGMENT_PAUSE) || th_timing_is_pause_label (s->symbol);
}

static void
mfcc_options (const ThAlignOptions *o, ThMfccOptions *m)
{
  th_mfcc_options_init (m);
  m->hop_ms = o->hop_ms;
  m->cvn = TRUE;
  m->speech_db = 30.0;
  m->floor_db = 50.0;
}

/* Feature-dimension weights for the DTW distance: c0 (level) and its delta count
 * double, the higher cepstra and deltas less. */
static float *
distance_weights (guint dim)
{
  float *w = g_new (float, dim);
  guint n_ceps = dim / 2;

  for (guint d = 0; d < dim; d++) {
    guint c = d % n_ceps;
    w[d] = c == 0 ? 4.f : 1.f;
    if (d >= n_ceps)
      w[d] *= 0.5f;
  }
  return w;
}

/* The speech part of a recording: the first and last frame (inclusive) where the
 * level, smoothed over 25 ms, is within SPEECH_DB of the loudest; FALSE if none.
 * Clicks (runs shorter than 40 ms) do not count. */
static gboolean
speech_frames (const ThFeatures *f, double speech_db, guint *first, guint *last)
{
  guint n = f->n_frames;
  guint win = MAX (1, (guint) lround (0.025 / f->hop_s));
  guint min_run = MAX (2, (guint) lround (0.040 / f->hop_s));
  g_autofree gboolean *on = g_new0 (gboolean, n);
  guint a = G_MAXUINT, b = 0, run = 0;

  for (guint i = 0; i < n; i++) {
    double acc = 0;
    guint lo = i >= win / 2 ? i - win / 2 : 0, hi = MIN (n, lo + win), k;
    for (k = lo; k < hi; k++)
      acc += pow (10.0, f->energy_db[k] / 10.0);
    on[i] = 10.0 * log10 (MAX (acc / (hi - lo), 1e-30)) > -speech_db;
  }
  for (guint i = 0; i < n; i++) {
    run = on[i] ? run + 1 : 0;
    if (run >= min_run) {
      if (a == G_MAXUINT)
        a = i + 1 - run;
      b = i;
    }
  }
  if (a == G_MAXUINT)
    return FALSE;
  *first = a;
  *last = b;
  return TRUE;
}

/* ---- one utterance onto a stretch of the recording ------------------------ */

typedef struct {
  const ThAlignOptions *opts;
  ThMfccOptions mfcc;
  const ThFeatures *rec;     /* features of the whole recording */
  gint64 rec_end;            /* ns */
  float *weights;
} Ctx;

/* Boundary position (in recording frames, fractional) of TTS frame boundary F. */
static double
boundary_at (const guint *first_j, const guint *last_j, guint n, double ff)
{
  double f0 = floor (ff), frac = ff - f0;
  double b[2];

  for (int k = 0; k < 2; k++) {
    gint64 f = (gint64) f0 + k;
    if (f <= 0)
      b[k] = first_j[0];
    else if (f >= n)
      b[k] = last_j[n - 1] + 1.0;
    else
      b[k] = (last_j[f - 1] + 1.0 + first_j[f]) / 2.0;
  }
  return b[0] * (1.0 - frac) + b[1] * frac;
}

/* Aligns the synthesized utterance (SAMPLES, TIMING) to recording frames
 * [R0, R1): its speech, with OPEN padded with TTS_PAD_MS of silence each side
 * (the range then reaches past the detected speech), onto the whole range.
 * Appends the mapped phonemes (pauses inside the utterance included) to OUT and
 * its words to WORDS. */
static gboolean
align_utterance (const Ctx *c, const gint16 *samples, gsize n_samples, const ThTiming *timing,
                 guint r0, guint r1, gboolean open, GArray *out, GArray *words,
                 GError **error)
{
  const guint rate = th_tts_sample_rate ();
  gint64 s0 = -1, e0 = -1, pad, offset;
  gsize first_sample, n_buf;
  g_autofree float *buf = NULL;
  g_autofree guint *first_j = NULL, *last_j = NULL;
  g_autoptr (ThFeatures) tf = NULL;
  g_autoptr (ThDtwPath) path = NULL;
  ThDtwOptions dopt;
  GError *local = NULL;
  double hop_tts_ns, hop_rec_ns;
  guint n, m;

  for (guint i = 0; i < th_timing_n_segments (timing); i++) {
    const ThSegment *s = th_timing_segment (timing, i);
    if (is_pause (s))
      continue;
    if (s0 < 0)
      s0 = s->start;
    e0 = s->start + s->duration;
  }
  if (s0 < 0) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TRANSCRIPT,
                 "espeak-ng spoke no phoneme of \"%s\"", timing->text ? timing->text : "");
    return FALSE;
  }

  /* the synthetic speech, trimmed of its trailing silence, padded with zeros */
  {
    gsize a = (gsize) (s0 * rate / TH_SECOND), b = MIN ((gsize) (e0 * rate / TH_SECOND), n_samples);
    gsize last_loud = a;
    gint16 peak = 0;
    for (gsize k = a; k < b; k++)
      peak = MAX (peak, ABS (samples[k]));
    for (gsize k = a; k < b; k++)
      if (ABS (samples[k]) * 100 > peak)
        last_loud = k;
    if (last_loud + rate / 100 < b)
      b = last_loud + rate / 100;
    e0 = MAX ((gint64) b * TH_SECOND / rate, s0 + TH_SECOND / 100);
    pad = open ? (gint64) (TTS_PAD_MS * rate / 1000) : 0;
    first_sample = a;
    n_buf = (b - a) + 2 * pad;
    buf = g_new0 (float, MAX (n_buf, 1));
    for (gsize k = a; k < b; k++)
      buf[pad + (k - a)] = samples[k] / 32768.f;
    offset = (gint64) first_sample - pad; /* sample of buf[0] in the TTS audio */
  }
  tf = th_mfcc_compute (&c->mfcc, buf, n_buf, rate, &local);
  if (tf == NULL) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_FAILED, "synthetic speech: %s",
                 local->message);
    g_error_free (local);
    return FALSE;
  }

  n = tf->n_frames;
  m = r1 - r0;
  /* (a given word's interval is taken as it is: any slope then) */
  if (m < 2 || (open && m < n * MIN_RATE_RATIO)) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TOO_SHORT,
                 "%.2f s of recording is too short for \"%s\" (about %.2f s of speech)",
                 m * c->rec->hop_s, timing->text ? timing->text : "",
                 (double) (e0 - s0) / TH_SECOND);
    return FALSE;
  }

  th_dtw_options_init (&dopt);
  dopt.step = TH_DTW_STEP_P05;
  /* fixed ends: open ends let the path stop early on cross-speaker features
   * (measured on GRID: median 75 ms open, 35 ms fixed) */
  dopt.open_begin = FALSE;
  dopt.open_end = FALSE;
  path = th_dtw_vectors (&dopt, tf->data, n, th_features_frame (c->rec, r0), m, tf->dim,
                         c->weights, &local);
  if (path == NULL && g_error_matches (local, TH_DTW_ERROR, TH_DTW_ERROR_NO_PATH)) {
    /* rates further apart than 3:1: let any slope through */
    g_clear_error (&local);
    dopt.step = TH_DTW_STEP_SYMMETRIC;
    path = th_dtw_vectors (&dopt, tf->data, n, th_features_frame (c->rec, r0), m, tf->dim,
                           c->weights, &local);
  }
  if (path == NULL) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_FAILED, "warping: %s", local->message);
    g_error_free (local);
    return FALSE;
  }
  first_j = g_new (guint, n);
  last_j = g_new (guint, n);
  th_dtw_path_ranges (path, n, first_j, last_j);
  if (g_getenv ("TH_ALIGN_DEBUG"))
    g_printerr ("align: tts %u frames (speech %.3f..%.3f s of %.3f), rec %u..%u, path %u..%u "
                "cost %.3f\n", n, s0 / 1e9, e0 / 1e9, (double) n_samples / rate, r0, r1,
                path->j[0] + r0, path->j[path->len - 1] + r0, path->normalized);

  hop_tts_ns = tf->hop_s * TH_SECOND;
  hop_rec_ns = c->rec->hop_s * TH_SECOND;
#define MAP(t) ((gint64) llround ((r0 + boundary_at (first_j, last_j, n, \
          CLAMP ((double) ((t) - offset * TH_SECOND / rate) / hop_tts_ns, 0.0, (double) n))) \
          * hop_rec_ns))

  for (guint i = 0; i < th_timing_n_segments (timing); i++) {
    const ThSegment *s = th_timing_segment (timing, i);
    gint64 a = MAX (s->start, s0), b = MIN (s->start + s->duration, e0);
    if (b <= a)
      continue;
    seg_add (out, MAP (a), MAP (b), s->symbol, s->flags);
  }
  if (!open && out->len > 0) {
    /* fixed ends: exactly the stretch given */
    g_array_index (out, Seg, out->len - 1).end = llround (r1 * hop_rec_ns);
  }
  if (words && timing->words) {
    for (guint w = 0; w < timing->words->len; w++) {
      const ThSegment *s = &g_array_index (timing->words, ThSegment, w);
      gint64 a = MAX (s->start, s0), b = MIN (s->start + s->duration, e0);
      if (b <= a)
        continue;
      seg_add (words, MAP (a), MAP (b), s->symbol, s->flags);
    }
  }
#undef MAP
  return TRUE;
}

/* ---- refinement ----------------------------------------------------------- */

/* Spectral change at frame boundary B (between frames b - 1 and b): distance of
 * the mean features of the K frames after and the K frames before. */
static double
spectral_change (const ThFeatures *f, const float *w, guint b, guint k)
{
  guint dim = f->dim / 2; /* static coefficients only */
  double s = 0;

  if (b < k || b + k > f->n_frames)
    return 0;
  for (guint d = 0; d < dim; d++) {
    double before = 0, after = 0;
    for (guint q = 0; q < k; q++) {
      before += th_features_frame (f, b - 1 - q)[d];
      after += th_features_frame (f, b + q)[d];
    }
    s += w[d] * (after - before) * (after - before) / ((double) k * k);
  }
  return sqrt (s);
}

/* Moves each boundary between two segments of OUT to the strongest spectral
 * change within +-refine_ms, with a gentle pull towards where the DTW put it. */
static void
refine_boundaries (const Ctx *c, GArray *out)
{
  const ThFeatures *f = c->rec;
  double hop_ns = f->hop_s * TH_SECOND;
  gint R = MAX (1, (gint) lround (c->opts->refine_ms / (f->hop_s * 1000.0)));
  guint k = MAX (2, (guint) lround (0.010 / f->hop_s));

  for (guint s = 1; s < out->len; s++) {
    Seg *prev = &g_array_index (out, Seg, s - 1), *cur = &g_array_index (out, Seg, s);
    gint64 b0 = cur->start;
    gint center, lo, hi, best;
    double best_score = -1;

    if (prev->end != cur->start || (cur->flags & SEG_FIXED_START))
      continue;
    center = (gint) lround (b0 / hop_ns);
    /* keep at least two frames of each neighbour */
    lo = MAX (center - R, (gint) ceil (prev->start / hop_ns) + 2);
    hi = MIN (center + R, (gint) floor (cur->end / hop_ns) - 2);
    if (lo > hi)
      continue;
    best = center;
    for (gint b = lo; b <= hi; b++) {
      double d = (double) (b - center) / (R + 1);
      double score = spectral_change (f, c->weights, (guint) MAX (b, 0), k) * (1.0 - 0.5 * d * d);
      if (score > best_score) {
        best_score = score;
        best = b;
      }
    }
    if (best_score > 0) {
      gint64 t = llround (best * hop_ns);
      prev->end = t;
      cur->start = t;
    }
  }
}

/* ---- building the result -------------------------------------------------- */

/* Makes OUT a monotone cover of [0, end) with "_" in the gaps. */
static GArray *
cover (GArray *out, gint64 end)
{
  GArray *r = seg_array_new ();
  gint64 t = 0;

  for (guint i = 0; i < out->len; i++) {
    Seg *s = &g_array_index (out, Seg, i);
    gint64 a = MAX (s->start, t), b = MIN (s->end, end);
    if (a > t + MIN_SEGMENT_NS || (a > t && i == 0))
      seg_add (r, t, a, "_", TH_SEGMENT_PAUSE);
    else
      a = t; /* a sliver of a gap goes to the phoneme */
    if (b < a + MIN_SEGMENT_NS)
      b = MIN (a + MIN_SEGMENT_NS, end);
    if (b <= a)
      continue;
    if ((s->flags & TH_SEGMENT_PAUSE) && r->len > 0 &&
        (g_array_index (r, Seg, r->len - 1).flags & TH_SEGMENT_PAUSE)) {
      g_array_index (r, Seg, r->len - 1).end = b; /* merge pauses */
    } else {
      seg_add (r, a, b, s->symbol, s->flags);
    }
    t = b;
  }
  if (t < end) {
    if (r->len > 0 && (g_array_index (r, Seg, r->len - 1).flags & TH_SEGMENT_PAUSE))
      g_array_index (r, Seg, r->len - 1).end = end;
    else
      seg_add (r, t, end, "_", TH_SEGMENT_PAUSE);
  }
  return r;
}

static ThTiming *
build_result (GArray *segs, GArray *words, gint64 end, const char *text, GError **error)
{
  g_autoptr (ThTiming) t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_ESPEAK);
  g_autoptr (GArray) cov = cover (segs, end);

  t->text = g_strdup (text);
  for (guint i = 0; i < cov->len; i++) {
    const Seg *s = &g_array_index (cov, Seg, i);
    if (!th_timing_append (t, s->start, s->end - s->start, s->symbol,
                           s->flags & (TH_SEGMENT_PAUSE | TH_SEGMENT_STRESS), error))
      return NULL;
  }
  /* words: from the first to the last phoneme inside their mapped interval,
   * snapped to the phoneme boundaries */
  for (guint w = 0; w < words->len; w++) {
    const Seg *ws = &g_array_index (words, Seg, w);
    gint64 a = -1, b = -1, prev_end = 0;
    if (t->words->len > 0) {
      const ThSegment *pw = &g_array_index (t->words, ThSegment, t->words->len - 1);
      prev_end = pw->start + pw->duration;
    }
    for (guint i = 0; i < th_timing_n_segments (t); i++) {
      const ThSegment *s = th_timing_segment (t, i);
      gint64 mid = s->start + s->duration / 2;
      if (is_pause (s) || mid < ws->start || mid >= ws->end || s->start < prev_end)
        continue;
      if (a < 0)
        a = s->start;
      b = s->start + s->duration;
    }
    if (a < 0)
      continue;
    if (!th_timing_append_word (t, a, b - a, ws->symbol, error))
      return NULL;
  }
  th_timing_mark_word_starts (t);
  return g_steal_pointer (&t);
}

ThTiming *
th_timing_copy_for_align (const ThTiming *src)
{
  ThTiming *t;

  g_return_val_if_fail (src != NULL, NULL);
  t = th_timing_new (src->kind, src->alphabet);
  for (guint i = 0; i < src->segments->len; i++) {
    const ThSegment *s = &g_array_index (src->segments, ThSegment, i);
    ThSegment *d;
    if (!th_timing_append (t, s->start, s->duration, s->symbol, s->flags, NULL))
      continue;
    d = &g_array_index (t->segments, ThSegment, t->segments->len - 1);
    d->phoneme = s->phoneme;
  }
  for (guint i = 0; src->words && i < src->words->len; i++) {
    const ThSegment *s = &g_array_index (src->words, ThSegment, i);
    th_timing_append_word_full (t, s->start, s->duration, s->symbol, s->flags, NULL);
  }
  for (guint i = 0; src->events && i < src->events->len; i++) {
    const ThTimingEvent *e = &g_array_index (src->events, ThTimingEvent, i);
    th_timing_add_event (t, e->type, e->sample, e->text_position, e->id);
  }
  t->sample_rate = src->sample_rate;
  t->text = g_strdup (src->text);
  return t;
}

static gboolean
synthesize (const ThAlignOptions *o, const char *text, gint16 **samples, gsize *n,
            ThTiming **timing, GError **error)
{
  GError *local = NULL;

  if (th_tts_synthesize (&o->tts, text, samples, n, timing, &local))
    return TRUE;
  g_set_error (error, TH_ALIGN_ERROR,
               g_error_matches (local, TH_TTS_ERROR, TH_TTS_ERROR_TEXT)
               ? TH_ALIGN_ERROR_TRANSCRIPT : TH_ALIGN_ERROR_FAILED,
               "cannot speak the transcript: %s", local->message);
  g_error_free (local);
  return FALSE;
}

static gboolean
transcript_empty (const char *text)
{
  if (text == NULL)
    return TRUE;
  for (const char *p = text; *p; p = g_utf8_next_char (p))
    if (!g_unichar_isspace (g_utf8_get_char (p)))
      return FALSE;
  return TRUE;
}

ThTiming *
th_align (const ThAlignOptions *opts, const float *samples, gsize n_samples, guint rate,
          const char *transcript, const ThTiming *given, GError **error)
{
  ThAlignOptions defaults;
  Ctx c = { 0 };
  g_autoptr (ThFeatures) rec = NULL;
  g_autoptr (GArray) segs = seg_array_new ();
  g_autoptr (GArray) words = seg_array_new ();
  g_autofree float *weights = NULL;
  GError *local = NULL;
  gint64 rec_end;
  ThTiming *result = NULL;
  gboolean word_mode;

  g_return_val_if_fail (samples != NULL || n_samples == 0, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);
  if (opts == NULL) {
    th_align_options_init (&defaults);
    opts = &defaults;
  }

  if (given && given->kind == TH_TIMING_PHONEMES && th_timing_n_segments (given) > 0)
    return th_timing_copy_for_align (given);
  word_mode = given && given->kind == TH_TIMING_WORDS && th_timing_n_segments (given) > 0;

  if (!word_mode) {
    if (transcript != NULL && !g_utf8_validate (transcript, -1, NULL)) {
      g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TRANSCRIPT,
                   "the transcript is not UTF-8");
      return NULL;
    }
    if (transcript_empty (transcript)) {
      g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TRANSCRIPT,
                   "the transcript is empty: there is nothing to align");
      return NULL;
    }
  }
  if (rate < 4000 || rate > 384000) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_AUDIO,
                 "a sample rate of %u Hz is not audio to align", rate);
    return NULL;
  }
  if (n_samples < rate / 20) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_AUDIO,
                 "the recording has %" G_GSIZE_FORMAT " samples (%.3f s): too short to "
                 "hold speech", n_samples, (double) n_samples / rate);
    return NULL;
  }
  rec_end = (gint64) n_samples * TH_SECOND / rate;

  c.opts = opts;
  mfcc_options (opts, &c.mfcc);
  rec = th_mfcc_compute (&c.mfcc, samples, n_samples, rate, &local);
  if (rec == NULL) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_AUDIO, "recording: %s", local->message);
    g_error_free (local);
    return NULL;
  }
  c.rec = rec;
  c.rec_end = rec_end;
  weights = distance_weights (rec->dim);
  c.weights = weights;

  if (!word_mode) {
    g_autofree gint16 *tts = NULL;
    g_autoptr (ThTiming) tt = NULL;
    gsize n_tts;
    guint first, last, r0, r1, margin;

    if (!speech_frames (rec, opts->speech_db, &first, &last)) {
      g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_AUDIO,
                   "the recording is silent: no speech to align");
      return NULL;
    }
    if (!synthesize (opts, transcript, &tts, &n_tts, &tt, error))
      return NULL;
    margin = (guint) lround (REC_MARGIN_MS / (rec->hop_s * 1000.0));
    r0 = first > margin ? first - margin : 0;
    r1 = MIN (rec->n_frames, last + 1 + margin);
    if (!align_utterance (&c, tts, n_tts, tt, r0, r1, TRUE, segs, words, error))
      return NULL;
  } else {
    const GArray *ws = given->segments;
    for (guint w = 0; w < ws->len; w++) {
      const ThSegment *s = &g_array_index (ws, ThSegment, w);
      g_autofree gint16 *tts = NULL;
      g_autoptr (ThTiming) tt = NULL;
      gsize n_tts;
      guint r0, r1;
      guint before = segs->len;

      if (is_pause (s))
        continue;
      if (s->start >= rec_end) {
        g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_WORDS,
                     "the word \"%s\" at %.3f s starts after the end of the recording "
                     "(%.3f s)", s->symbol, (double) s->start / TH_SECOND,
                     (double) rec_end / TH_SECOND);
        return NULL;
      }
      r0 = (guint) llround (s->start / (rec->hop_s * TH_SECOND));
      r1 = MIN (rec->n_frames,
                (guint) llround ((s->start + s->duration) / (rec->hop_s * TH_SECOND)));
      if (!synthesize (opts, s->symbol, &tts, &n_tts, &tt, error))
        return NULL;
      if (r1 < r0 + 2) {
        g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_WORDS,
                     "the word \"%s\" at %.3f s is too short to align", s->symbol,
                     (double) s->start / TH_SECOND);
        return NULL;
      }
      if (!align_utterance (&c, tts, n_tts, tt, r0, r1, FALSE, segs, NULL, error)) {
        g_prefix_error (error, "word \"%s\" at %.3f s: ", s->symbol,
                        (double) s->start / TH_SECOND);
        return NULL;
      }
      /* the word is the interval given */
      if (segs->len > before) {
        g_array_index (segs, Seg, before).start = s->start;
        g_array_index (segs, Seg, before).flags |= SEG_FIXED_START;
        g_array_index (segs, Seg, segs->len - 1).end = MIN (s->start + s->duration, rec_end);
      }
      seg_add (words, s->start, MIN (s->start + s->duration, rec_end), s->symbol, 0);
    }
  }

  if (opts->refine)
    refine_boundaries (&c, segs);
  result = build_result (segs, words, rec_end,
                         word_mode ? (given->text ? given->text : transcript) : transcript,
                         error);
  return result;
}

/* ---- words without a recording ------------------------------------------- */

ThTiming *
th_align_given_words (const ThTiming *timing, GError **error)
{
  g_autoptr (ThTiming) words = NULL;

  g_return_val_if_fail (timing != NULL, NULL);
  if (timing->kind == TH_TIMING_WORDS && th_timing_n_segments (timing) > 0)
    return th_timing_copy_for_align (timing);
  if (!timing->words || timing->words->len == 0)
    return NULL;
  words = th_timing_new (TH_TIMING_WORDS, TH_ALPHABET_AUTO);
  for (guint i = 0; i < timing->words->len; i++) {
    const ThSegment *w = &g_array_index (timing->words, ThSegment, i);
    if (!th_timing_append (words, w->start, w->duration, w->symbol, w->flags, error))
      return NULL;
  }
  words->text = g_strdup (timing->text);
  return g_steal_pointer (&words);
}

/* Appends the phonemes of the synthetic WORD (timing TT) to OUT, spread over
 * [START, END). FALSE when espeak spoke no phoneme of it. */
static gboolean
spread_word (const ThTiming *tt, gint64 start, gint64 end, GArray *out)
{
  gint64 s0 = -1, e0 = -1;
  double scale;

  for (guint i = 0; i < th_timing_n_segments (tt); i++) {
    const ThSegment *s = th_timing_segment (tt, i);
    if (is_pause (s))
      continue;
    if (s0 < 0)
      s0 = s->start;
    e0 = s->start + s->duration;
  }
  if (s0 < 0 || e0 <= s0)
    return FALSE;
  scale = MIN ((double) (end - start) / (e0 - s0), TH_ALIGN_MAX_STRETCH);
  for (guint i = 0; i < th_timing_n_segments (tt); i++) {
    const ThSegment *s = th_timing_segment (tt, i);
    gint64 a = MAX (s->start, s0), b = MIN (s->start + s->duration, e0);
    if (b <= a)
      continue;
    seg_add (out, start + llround ((a - s0) * scale), MIN (end, start + llround ((b - s0) * scale)),
             s->symbol, s->flags);
  }
  return TRUE;
}

ThTiming *
th_align_spread_words (const ThAlignOptions *opts, const ThTiming *words, GError **error)
{
  ThAlignOptions defaults;
  g_autoptr (GArray) segs = seg_array_new ();
  g_autoptr (GArray) spoken_words = seg_array_new ();

  g_return_val_if_fail (words != NULL, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);
  if (opts == NULL) {
    th_align_options_init (&defaults);
    opts = &defaults;
  }
  for (guint w = 0; w < th_timing_n_segments (words); w++) {
    const ThSegment *s = th_timing_segment (words, w);
    g_autofree gint16 *tts = NULL;
    g_autoptr (ThTiming) tt = NULL;
    GError *local = NULL;
    gsize n_tts;

    if (is_pause (s) || s->duration <= 0)
      continue;
    if (!synthesize (opts, s->symbol, &tts, &n_tts, &tt, &local)) {
      /* a word of only punctuation or symbols espeak-ng does not speak: silence */
      if (g_error_matches (local, TH_ALIGN_ERROR, TH_ALIGN_ERROR_TRANSCRIPT)) {
        g_clear_error (&local);
        continue;
      }
      g_propagate_prefixed_error (error, local, "word \"%s\" at %.3f s: ", s->symbol,
                                  (double) s->start / TH_SECOND);
      return NULL;
    }
    if (spread_word (tt, s->start, s->start + s->duration, segs))
      seg_add (spoken_words, s->start, s->start + s->duration, s->symbol, 0);
  }
  if (segs->len == 0) {
    g_set_error (error, TH_ALIGN_ERROR, TH_ALIGN_ERROR_WORDS,
                 "espeak-ng speaks none of the %u words given", th_timing_n_segments (words));
    return NULL;
  }
  return build_result (segs, spoken_words, th_timing_end (words), words->text, error);
}

/* ---- evaluation ------------------------------------------------------------ */

double
th_align_quantile (double *v, guint n, double q)
{
  double pos;
  guint k;

  if (n == 0)
    return NAN;
  for (guint i = 1; i < n; i++) { /* insertion sort: n is small to moderate */
    double x = v[i];
    guint j = i;
    while (j > 0 && v[j - 1] > x) {
      v[j] = v[j - 1];
      j--;
    }
    v[j] = x;
  }
  pos = CLAMP (q, 0.0, 1.0) * (n - 1);
  k = (guint) floor (pos);
  if (k + 1 >= n)
    return v[n - 1];
  return v[k] + (pos - k) * (v[k + 1] - v[k]);
}

/* Longest common subsequence matching of two key sequences: pairs (i, j). */
static GArray *
lcs_pairs (const guint *a, guint na, const guint *b, guint nb)
{
  g_autofree guint *L = g_new0 (guint, (gsize) (na + 1) * (nb + 1));
  GArray *pairs = g_array_new (FALSE, FALSE, sizeof (guint) * 2);
  guint i, j;

#define AT(x, y) L[(gsize) (x) * (nb + 1) + (y)]
  for (i = na; i-- > 0;)
    for (j = nb; j-- > 0;)
      AT (i, j) = a[i] == b[j] ? AT (i + 1, j + 1) + 1 : MAX (AT (i + 1, j), AT (i, j + 1));
  i = 0;
  j = 0;
  while (i < na && j < nb) {
    if (a[i] == b[j]) {
      guint p[2] = { i, j };
      g_array_append_val (pairs, p);
      i++;
      j++;
    } else if (AT (i + 1, j) >= AT (i, j + 1)) {
      i++;
    } else {
      j++;
    }
  }
#undef AT
  return pairs;
}

static guint
word_key (const char *w)
{
  g_autofree char *f = g_utf8_casefold (w, -1);
  return g_quark_from_string (g_strstrip (f));
}

/* The non-pause entries of ARRAY (of ThSegment). */
static GPtrArray *
spoken (const GArray *array)
{
  GPtrArray *p = g_ptr_array_new ();

  for (guint i = 0; array && i < array->len; i++) {
    const ThSegment *s = &g_array_index (array, ThSegment, i);
    if (!is_pause (s))
      g_ptr_array_add (p, (gpointer) s);
  }
  return p;
}

guint
th_align_word_errors (const ThTiming *hyp, const ThTiming *truth, GArray *errors_ms)
{
  g_autoptr (GPtrArray) tw = spoken (truth->kind == TH_TIMING_WORDS ? truth->segments
                                                                      : truth->words);
  g_autoptr (GPtrArray) hw = spoken (hyp->kind == TH_TIMING_WORDS ? hyp->segments : hyp->words);
  g_autofree guint *ka = g_new (guint, tw->len + 1), *kb = g_new (guint, hw->len + 1);
  g_autoptr (GArray) pairs = NULL;
  guint added = 0;

  for (guint i = 0; i < tw->len; i++)
    ka[i] = word_key (((ThSegment *) tw->pdata[i])->symbol);
  for (guint i = 0; i < hw->len; i++)
    kb[i] = word_key (((ThSegment *) hw->pdata[i])->symbol);
  if (tw->len == hw->len) {
    pairs = g_array_new (FALSE, FALSE, sizeof (guint) * 2);
    for (guint i = 0; i < tw->len; i++) {
      guint p[2] = { i, i };
      g_array_append_val (pairs, p);
    }
  } else {
    pairs = lcs_pairs (ka, tw->len, kb, hw->len);
  }
  for (guint k = 0; k < pairs->len; k++) {
    const guint *p = &g_array_index (pairs, guint, 2 * k);
    const ThSegment *t = tw->pdata[p[0]], *h = hw->pdata[p[1]];
    double e1 = fabs ((double) (t->start - h->start)) / 1e6;
    double e2 = fabs ((double) (t->start + t->duration - h->start - h->duration)) / 1e6;
    g_array_append_val (errors_ms, e1);
    g_array_append_val (errors_ms, e2);
    added += 2;
  }
  return added;
}

guint
th_align_phoneme_errors (const ThTiming *hyp, const ThTiming *truth, GArray *errors_ms)
{
  g_autoptr (GPtrArray) ts = spoken (truth->segments);
  g_autoptr (GPtrArray) hs = spoken (hyp->segments);
  g_autofree guint *ka = g_new (guint, ts->len + 1), *kb = g_new (guint, hs->len + 1);
  g_autoptr (GArray) pairs = NULL;
  guint added = 0;

  for (guint i = 0; i < ts->len; i++)
    ka[i] = ((ThSegment *) ts->pdata[i])->phoneme;
  for (guint i = 0; i < hs->len; i++)
    kb[i] = ((ThSegment *) hs->pdata[i])->phoneme;
  pairs = lcs_pairs (ka, ts->len, kb, hs->len);
  for (guint k = 0; k < pairs->len; k++) {
    const guint *p = &g_array_index (pairs, guint, 2 * k);
    const ThSegment *t = ts->pdata[p[0]], *h = hs->pdata[p[1]];
    const ThSegment *tl = &g_array_index (truth->segments, ThSegment, truth->segments->len - 1);
    double e = fabs ((double) (t->start - h->start)) / 1e6;
    gboolean before_pause;
    g_array_append_val (errors_ms, e);
    added++;
    /* the end too, where a pause (or nothing) follows in the truth */
    before_pause = t == tl;
    if (!before_pause) {
      const ThSegment *next = t + 1;
      before_pause = is_pause (next) || next->start > t->start + t->duration;
    }
    if (before_pause) {
      e = fabs ((double) (t->start + t->duration - h->start - h->duration)) / 1e6;
      g_array_append_val (errors_ms, e);
      added++;
    }
  }
  return added;
}
