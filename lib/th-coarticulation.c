/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-coarticulation.c: targets, dominance parameters and the blending. */
#include "th-coarticulation.h"

#include <math.h>

static const char *const articulator_names[TH_N_ARTICULATORS] = {
  "jaw", "lip_open", "width", "round", "upper_lip", "tongue", "labiodental", "closure",
};

const char *
th_articulator_name (ThArticulator a)
{
  g_return_val_if_fail (a < TH_N_ARTICULATORS, NULL);
  return articulator_names[a];
}

/* Classes that share dominance parameters. */
typedef enum {
  CLASS_SIL, CLASS_VOWEL, CLASS_ROUND_VOWEL, CLASS_BILABIAL, CLASS_LABIODENTAL,
  CLASS_DENTAL, CLASS_ALVEOLAR, CLASS_SIBILANT, CLASS_POSTALVEOLAR, CLASS_BACK,
  CLASS_W, CLASS_R, CLASS_Y, N_CLASSES
} PhClass;

static PhClass
phoneme_class (ThPhoneme ph)
{
  switch (ph) {
  case TH_PH_SIL: return CLASS_SIL;
  case TH_PH_AO: case TH_PH_OH: case TH_PH_UH: case TH_PH_UW: case TH_PH_OY:
  case TH_PH_OW: case TH_PH_ER: case TH_PH_AW:
    return CLASS_ROUND_VOWEL;
  case TH_PH_P: case TH_PH_B: case TH_PH_M: return CLASS_BILABIAL;
  case TH_PH_F: case TH_PH_V: return CLASS_LABIODENTAL;
  case TH_PH_TH: case TH_PH_DH: return CLASS_DENTAL;
  case TH_PH_T: case TH_PH_D: case TH_PH_N: case TH_PH_L: return CLASS_ALVEOLAR;
  case TH_PH_S: case TH_PH_Z: return CLASS_SIBILANT;
  case TH_PH_SH: case TH_PH_ZH: case TH_PH_CH: case TH_PH_JH: return CLASS_POSTALVEOLAR;
  case TH_PH_K: case TH_PH_G: case TH_PH_NG: case TH_PH_HH: return CLASS_BACK;
  case TH_PH_W: return CLASS_W;
  case TH_PH_R: return CLASS_R;
  case TH_PH_Y: return CLASS_Y;
  default: return CLASS_VOWEL;
  }
}

/* Dominance strength alpha per class and articulator. Articulators a class
 * really controls get a large alpha (the lips of p b m, the tongue of l t d n,
 * the lower lip of f v, the rounding of w and rounded vowels); the others get a
 * small one, so they follow the context: that is the coarticulation. */
static const float class_alpha[N_CLASSES][TH_N_ARTICULATORS] = {
  /*                   jaw  lip   wid  rnd  upl  tng  lab  clo */
  [CLASS_SIL]        = { 2.0, 3.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0 },
  [CLASS_VOWEL]      = { 1.5, 1.2, 1.2, 1.0, 0.8, 0.6, 0.5, 0.6 },
  [CLASS_ROUND_VOWEL]= { 1.5, 1.2, 1.2, 2.5, 0.8, 0.6, 0.5, 0.6 },
  [CLASS_BILABIAL]   = { 0.4, 60., 0.3, 0.3, 0.8, 0.3, 2.0, 60. },
  [CLASS_LABIODENTAL]= { 0.5, 12., 0.4, 0.3, 6.0, 0.3, 30., 2.0 },
  [CLASS_DENTAL]     = { 0.8, 1.5, 0.4, 0.3, 1.0, 20., 1.0, 1.0 },
  [CLASS_ALVEOLAR]   = { 0.6, 0.6, 0.3, 0.2, 0.5, 10., 1.0, 1.0 },
  [CLASS_SIBILANT]   = { 1.2, 0.8, 0.6, 0.2, 1.0, 1.0, 1.0, 1.0 },
  [CLASS_POSTALVEOLAR]={ 1.0, 0.8, 1.0, 2.5, 1.5, 1.0, 1.0, 1.0 },
  [CLASS_BACK]       = { 0.3, 0.3, 0.2, 0.1, 0.3, 0.3, 1.0, 1.0 },
  [CLASS_W]          = { 0.6, 1.0, 2.0, 5.0, 0.5, 0.3, 1.0, 1.0 },
  [CLASS_R]          = { 0.6, 0.6, 1.0, 1.8, 0.5, 0.3, 1.0, 1.0 },
  [CLASS_Y]          = { 0.6, 0.6, 1.5, 0.5, 0.5, 0.3, 1.0, 1.0 },
};

/* Fall-off rates (1/s): vowels spread further into their neighbours than
 * consonants; rounding is anticipated earlier than it is carried over. */
static void
class_theta (PhClass cls, ThArticulator a, float *before, float *after)
{
  float th = cls == CLASS_SIL ? 12.f
           : (cls == CLASS_VOWEL || cls == CLASS_ROUND_VOWEL) ? 14.f
           : 22.f;
  /* a strong dominance must also be brief, or it swamps its neighbours: the
   * lips close for p b m and open again for the vowel beside them */
  if (class_alpha[cls][a] > 3.f)
    th = 65.f;
  *after = th;
  *before = a == TH_ART_ROUND ? th * 0.6f : th;
}

typedef struct {
  ThArticulators target[TH_N_PHONEMES];
  ThDominance dominance[TH_N_PHONEMES][TH_N_ARTICULATORS];
} Tables;

static void
make_target (ThPhoneme ph, ThArticulators *t)
{
  const ThArticulation *a = th_phoneme_articulation (ph);
  PhClass cls = phoneme_class (ph);
  float *v = t->v;

  v[TH_ART_JAW] = a->opening * (th_phoneme_is_vowel (ph) ? 1.f : 0.6f);
  v[TH_ART_LIP_OPEN] = a->opening * (1.f - a->closure);
  v[TH_ART_WIDTH] = a->spreading;
  v[TH_ART_ROUND] = a->rounding;
  v[TH_ART_UPPER_LIP] = 0.35f * a->teeth;
  v[TH_ART_TONGUE] = a->tongue;
  v[TH_ART_LABIODENTAL] = 0.f;
  v[TH_ART_CLOSURE] = cls == CLASS_BILABIAL ? 1.f : 0.f;

  switch (cls) {
  case CLASS_SIL:
    /* rest: lips lightly together, jaw a little dropped, neutral width */
    v[TH_ART_JAW] = 0.05f;
    v[TH_ART_LIP_OPEN] = 0.f;
    v[TH_ART_WIDTH] = 0.35f;
    v[TH_ART_ROUND] = 0.1f;
    v[TH_ART_UPPER_LIP] = 0.f;
    break;
  case CLASS_BILABIAL:
    v[TH_ART_LIP_OPEN] = 0.f;
    v[TH_ART_UPPER_LIP] = 0.f;
    break;
  case CLASS_LABIODENTAL:
    v[TH_ART_LIP_OPEN] = 0.2f;
    v[TH_ART_UPPER_LIP] = 0.6f;
    v[TH_ART_LABIODENTAL] = 1.f;
    break;
  case CLASS_DENTAL:
    v[TH_ART_LIP_OPEN] = 0.25f;
    v[TH_ART_UPPER_LIP] = 0.4f;
    break;
  default:
    break;
  }
}

static gpointer
tables_init (gpointer data)
{
  Tables *t = g_new0 (Tables, 1);

  for (int ph = 0; ph < TH_N_PHONEMES; ph++) {
    PhClass cls = phoneme_class (ph);
    make_target (ph, &t->target[ph]);
    for (int a = 0; a < TH_N_ARTICULATORS; a++) {
      ThDominance *d = &t->dominance[ph][a];
      d->alpha = class_alpha[cls][a];
      d->c = 1.f;
      class_theta (cls, a, &d->theta_before, &d->theta_after);
    }
  }
  return t;
}

static const Tables *
tables_get (void)
{
  static GOnce once = G_ONCE_INIT;
  return g_once (&once, tables_init, NULL);
}

const ThArticulators *
th_coart_target (ThPhoneme ph)
{
  g_return_val_if_fail (ph < TH_N_PHONEMES, NULL);
  return &tables_get ()->target[ph];
}

const ThDominance *
th_coart_dominance (ThPhoneme ph, ThArticulator a)
{
  g_return_val_if_fail (ph < TH_N_PHONEMES && a < TH_N_ARTICULATORS, NULL);
  return &tables_get ()->dominance[ph][a];
}

/* A segment as the model sees it; gaps and the ends are silence. */
typedef struct {
  double start, end;  /* s */
  ThPhoneme ph;
} Span;

/* Farther than this from t a segment has no say (exp (-12 * 0.6) < 1e-3). */
#define REACH 0.6

static GArray *
make_spans (const ThTiming *timing)
{
  GArray *spans = g_array_new (FALSE, FALSE, sizeof (Span));
  double prev_end = -1e6;

  for (guint i = 0; i < th_timing_n_segments (timing); i++) {
    const ThSegment *seg = th_timing_segment (timing, i);
    Span s = { (double) seg->start / TH_SECOND,
               (double) (seg->start + seg->duration) / TH_SECOND, seg->phoneme };
    if (s.start > prev_end + 1e-9) {
      Span gap = { prev_end, s.start, TH_PH_SIL };
      g_array_append_val (spans, gap);
    }
    g_array_append_val (spans, s);
    prev_end = s.end;
  }
  {
    Span tail = { prev_end, 1e6, TH_PH_SIL };
    g_array_append_val (spans, tail);
  }
  return spans;
}

/* Time outside a span's core: silences and closures hold their target over the
 * whole segment, other phonemes over their middle half. */
static double
core_distance (const Span *s, double t, double *signed_side)
{
  double core = s->ph == TH_PH_SIL ? 1.0 : phoneme_class (s->ph) == CLASS_BILABIAL ? 0.8 : 0.5;
  double mid = 0.5 * (s->start + s->end), half = core * 0.5 * (s->end - s->start);
  double d = fabs (t - mid) - half;
  *signed_side = t - mid;
  return d > 0 ? d : 0;
}

static void
blend (const Tables *tab, const Span *spans, guint n, guint first, double t,
       ThArticulators *out)
{
  for (int a = 0; a < TH_N_ARTICULATORS; a++) {
    double logd[64], max = -G_MAXDOUBLE, num = 0, den = 0;
    guint m = 0;

    for (guint i = first; i < n && m < G_N_ELEMENTS (logd); i++) {
      const Span *s = &spans[i];
      const ThDominance *d = &tab->dominance[s->ph][a];
      double side, tau;
      if (s->start > t + REACH)
        break;
      tau = core_distance (s, t, &side);
      /* before the segment (t < mid) is anticipation */
      logd[m] = log (d->alpha) - (side < 0 ? d->theta_before : d->theta_after) * pow (tau, d->c);
      max = MAX (max, logd[m]);
      m++;
    }
    m = 0;
    for (guint i = first; i < n && m < G_N_ELEMENTS (logd); i++, m++) {
      double w;
      if (spans[i].start > t + REACH)
        break;
      /* relative to the strongest: no underflow deep in a long pause */
      w = exp (logd[m] - max);
      num += w * tab->target[spans[i].ph].v[a];
      den += w;
    }
    out->v[a] = den > 0 ? (float) (num / den) : tab->target[TH_PH_SIL].v[a];
  }
}

/* First span that reaches T. */
static guint
first_span (const Span *spans, guint n, guint from, double t)
{
  while (from + 1 < n && spans[from].end < t - REACH)
    from++;
  return from;
}

void
th_coarticulate_at (const ThTiming *timing, gint64 t, ThArticulators *out)
{
  g_autoptr (GArray) spans = NULL;
  double ts = (double) t / TH_SECOND;

  g_return_if_fail (timing != NULL && out != NULL);

  spans = make_spans (timing);
  blend (tables_get (), (Span *) spans->data, spans->len,
         first_span ((Span *) spans->data, spans->len, 0, ts), ts, out);
}

gint64
th_coarticulate_frame_time (guint64 frame, int fps_n, int fps_d)
{
  gint64 start = th_frame_time (frame, fps_n, fps_d);
  return start + (th_frame_time (frame + 1, fps_n, fps_d) - start) / 2;
}

ThArticulators *
th_coarticulate_frames (const ThTiming *timing, int fps_n, int fps_d, guint64 n_frames)
{
  g_autoptr (GArray) spans = NULL;
  ThArticulators *frames;
  guint first = 0;

  g_return_val_if_fail (timing != NULL, NULL);
  g_return_val_if_fail (fps_n > 0 && fps_d > 0, NULL);

  spans = make_spans (timing);
  frames = g_new0 (ThArticulators, MAX (n_frames, 1));
  for (guint64 i = 0; i < n_frames; i++) {
    double t = (double) th_coarticulate_frame_time (i, fps_n, fps_d) / TH_SECOND;
    first = first_span ((Span *) spans->data, spans->len, first, t);
    blend (tables_get (), (Span *) spans->data, spans->len, first, t, &frames[i]);
  }
  return frames;
}
