/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-eval-video.c: th-eval --video, realism measured on what the viewer sees.
 *
 * Each held-out sentence of the database is rendered through the real elements
 * (th-eval-render.c) from the sentence's own alignment (the database's frame
 * labels), encoded as th-say encodes, decoded again, and measured frame by frame
 * with facial landmarks (th-eval-measure.c, th-realism.h) against the sentence's
 * real recording, measured the same way. Reported per sentence and overall:
 *
 *   opening_r        lip opening (inner-lip gap) correlation with the recording over speech
 *   range_ratio      the opening's range (p95 - p5), animated over real
 *   sharpness_ratio  mouth/cheek sharpness (Laplacian variance ratio), animated over real
 *   seam             the strongest ring around the mouth over the median ring (real: its own)
 *   closed           /p b m/ segments closed where the recording closes
 *   rest             silence frames (2+ frames from speech) with closed lips
 *   CIR              the machine Turing test: a logistic regression on the clips'
 *                    within-clip cues (th-realism.h), cross-validated leaving whole
 *                    sentences out (th-classifier.h); the share of animated clips it
 *                    finds out. The same classifier on real clips against real clips
 *                    (the held-out recordings split in two halves) is the chance
 *                    level the figure is read against.
 */
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <json-glib/json-glib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <errno.h>
#include <unistd.h>

#include "th-json-number.h"
#include "th-classifier.h"
#include "th-eval-video.h"
#include "th-phoneme.h"
#include "th-plot.h"

/* The L2 penalty of the classifier on standardised cues: mild, so that a real
 * difference in one cue is found with 40 + 40 clips. */
#define CLASSIFIER_LAMBDA 1.0
#define CLASSIFIER_FOLDS 10

typedef struct {
  ThEvalVideoSentence s;
  ThFrameMeasure *anim, *real;
  guint n_anim, n_real, n;
  guint8 *kinds;
  ThRealismCompare cmp;
  double cues_anim[TH_N_CUES], cues_real[TH_N_CUES];
  gboolean ok;
} Sentence;

static void
sentence_clear (Sentence *s)
{
  th_eval_video_sentence_clear (&s->s);
  g_free (s->anim);
  g_free (s->real);
  g_free (s->kinds);
}

static gboolean
load_sentence (ThDb *db, const char *name, const char *recordings, Sentence *out, GError **error)
{
  gint seq = th_db_find_sequence (db, name);
  guint first, n;

  if (seq < 0) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_NOENT, "%s is not in the database", name);
    return FALSE;
  }
  out->s.name = g_strdup (name);
  out->s.recording = th_eval_video_find_recording (recordings, name);
  if (!out->s.recording) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_NOENT,
                 "no recording of %s in %s (looked for %s.mpg, .mkv, .mp4 ... there and in video/)",
                 name, recordings, name);
    return FALSE;
  }
  th_db_sequence_units (db, seq, &first, &n);
  out->s.n_frames = n;
  out->s.phonemes = g_new (guint8, MAX (n, 1));
  for (guint i = 0; i < n; i++) {
    ThDbUnit u;
    th_db_get_unit (db, first + i, &u);
    out->s.phonemes[i] = u.phoneme;
  }
  return TRUE;
}

static double
mean_of (const double *v, guint n)
{
  double s = 0;
  guint k = 0;
  for (guint i = 0; i < n; i++)
    if (isfinite (v[i])) {
      s += v[i];
      k++;
    }
  return k ? s / k : NAN;
}

/* The machine Turing test on sentences OK[]: animated (1) against real (0), and
 * real against real (two halves of the sentences) for the chance level. */
static void
turing_tests (Sentence *ss, guint n, ThClassifierResult *anim_vs_real,
              ThClassifierResult *real_vs_real)
{
  g_autofree double *x = g_new (double, (gsize) 2 * MAX (n, 1) * TH_N_CUES);
  g_autofree guint8 *labels = g_new (guint8, 2 * MAX (n, 1));
  g_autofree guint *groups = g_new (guint, 2 * MAX (n, 1));
  guint rows = 0, real_rows = 0;

  for (guint i = 0; i < n; i++) {
    if (!ss[i].ok)
      continue;
    memcpy (x + (gsize) rows * TH_N_CUES, ss[i].cues_anim, sizeof ss[i].cues_anim);
    labels[rows] = 1;
    groups[rows++] = i;
    memcpy (x + (gsize) rows * TH_N_CUES, ss[i].cues_real, sizeof ss[i].cues_real);
    labels[rows] = 0;
    groups[rows++] = i;
  }
  th_logreg_cross_validate (x, labels, groups, rows, TH_N_CUES, CLASSIFIER_LAMBDA,
                            CLASSIFIER_FOLDS, NULL, anim_vs_real);

  /* real against real: every other sentence's recording plays "synthesized";
   * pairs of neighbours share a group, as a sentence's two clips do above */
  for (guint i = 0; i < n; i++) {
    if (!ss[i].ok)
      continue;
    memcpy (x + (gsize) real_rows * TH_N_CUES, ss[i].cues_real, sizeof ss[i].cues_real);
    labels[real_rows] = real_rows % 2;
    groups[real_rows] = real_rows / 2;
    real_rows++;
  }
  th_logreg_cross_validate (x, labels, groups, real_rows, TH_N_CUES, CLASSIFIER_LAMBDA,
                            CLASSIFIER_FOLDS, NULL, real_vs_real);
}

/* Per cue, (mean animated - mean real) / the pooled standard deviation over the
 * sentences where both are finite: the cues the classifier reads most easily. */
static void
cue_separation (const Sentence *ss, guint n, double out[TH_N_CUES])
{
  for (guint c = 0; c < TH_N_CUES; c++) {
    double sa = 0, sr = 0, qa = 0, qr = 0, var;
    guint k = 0;
    for (guint i = 0; i < n; i++)
      if (ss[i].ok && isfinite (ss[i].cues_anim[c]) && isfinite (ss[i].cues_real[c])) {
        sa += ss[i].cues_anim[c];
        sr += ss[i].cues_real[c];
        qa += ss[i].cues_anim[c] * ss[i].cues_anim[c];
        qr += ss[i].cues_real[c] * ss[i].cues_real[c];
        k++;
      }
    if (k < 2) {
      out[c] = NAN;
      continue;
    }
    sa /= k;
    sr /= k;
    var = 0.5 * ((qa / k - sa * sa) + (qr / k - sr * sr));
    out[c] = var > 0 ? (sa - sr) / sqrt (var) : NAN;
  }
}

static void
add_classifier (JsonBuilder *b, const char *name, const ThClassifierResult *r)
{
  json_builder_set_member_name (b, name);
  json_builder_begin_object (b);
  th_json_add_number (b, "cir", r->cir);
  th_json_add_number (b, "cir_lo", r->cir_lo);
  th_json_add_number (b, "cir_hi", r->cir_hi);
  th_json_add_number (b, "accuracy", r->accuracy);
  json_builder_set_member_name (b, "synthesized");
  json_builder_add_int_value (b, r->n_synth);
  json_builder_set_member_name (b, "synthesized_found");
  json_builder_add_int_value (b, r->synth_called_synth);
  json_builder_set_member_name (b, "real");
  json_builder_add_int_value (b, r->n_real);
  json_builder_set_member_name (b, "real_called_real");
  json_builder_add_int_value (b, r->real_called_real);
  json_builder_end_object (b);
}

/* One field of the frames' measures (null where no face was found or it is undefined). */
static void
add_series (JsonBuilder *b, const char *name, const ThFrameMeasure *m, guint n, gsize offset)
{
  json_builder_set_member_name (b, name);
  json_builder_begin_array (b);
  for (guint i = 0; i < n; i++) {
    float v = *(const float *) ((const char *) &m[i] + offset);
    if (m[i].valid && isfinite (v))
      json_builder_add_double_value (b, v);
    else
      json_builder_add_null_value (b);
  }
  json_builder_end_array (b);
}

static gboolean
write_json (const char *path, const ThEvalVideoReport *rep, Sentence *ss, guint n, GError **error)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = NULL;

  json_builder_begin_object (b);
  json_builder_set_member_name (b, "summary");
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "sentences");
  json_builder_add_int_value (b, rep->n_sentences);
  th_json_add_number (b, "opening_r", rep->opening_r);
  th_json_add_number (b, "range_ratio", rep->range_ratio);
  th_json_add_number (b, "sharpness_ratio", rep->sharpness_ratio);
  th_json_add_number (b, "seam", rep->seam);
  th_json_add_number (b, "seam_real", rep->seam_real);
  th_json_add_number (b, "closed_share", rep->closed_share);
  json_builder_set_member_name (b, "closures");
  json_builder_add_int_value (b, rep->closures);
  th_json_add_number (b, "rest_share", rep->rest_share);
  json_builder_set_member_name (b, "silence_frames");
  json_builder_add_int_value (b, rep->silence_frames);
  add_classifier (b, "turing", &rep->turing);
  add_classifier (b, "turing_real_vs_real", &rep->turing_control);
  json_builder_set_member_name (b, "cue_separation");
  json_builder_begin_object (b);
  for (guint c = 0; c < TH_N_CUES; c++)
    th_json_add_number (b, th_realism_cue_name (c), rep->cue_separation[c]);
  json_builder_end_object (b);
  json_builder_end_object (b);

  json_builder_set_member_name (b, "sentences");
  json_builder_begin_array (b);
  for (guint i = 0; i < n; i++) {
    const Sentence *s = &ss[i];
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "name");
    json_builder_add_string_value (b, s->s.name);
    json_builder_set_member_name (b, "ok");
    json_builder_add_boolean_value (b, s->ok);
    if (s->ok) {
      th_json_add_number (b, "opening_r", s->cmp.opening_r);
      th_json_add_number (b, "range_ratio", s->cmp.range_ratio);
      th_json_add_number (b, "sharpness_ratio", s->cmp.sharpness_ratio);
      th_json_add_number (b, "seam", s->cmp.seam);
      th_json_add_number (b, "seam_real", s->cmp.seam_real);
      json_builder_set_member_name (b, "closures");
      json_builder_add_int_value (b, s->cmp.closures);
      json_builder_set_member_name (b, "closures_closed");
      json_builder_add_int_value (b, s->cmp.closures_closed);
      json_builder_set_member_name (b, "silence_frames");
      json_builder_add_int_value (b, s->cmp.silence_frames);
      json_builder_set_member_name (b, "silence_closed");
      json_builder_add_int_value (b, s->cmp.silence_closed);
      json_builder_set_member_name (b, "cues");
      json_builder_begin_object (b);
      for (guint c = 0; c < TH_N_CUES; c++) {
        g_autofree char *real = g_strconcat (th_realism_cue_name (c), "_real", NULL);
        th_json_add_number (b, th_realism_cue_name (c), s->cues_anim[c]);
        th_json_add_number (b, real, s->cues_real[c]);
      }
      json_builder_end_object (b);
      json_builder_set_member_name (b, "phonemes");
      json_builder_begin_array (b);
      for (guint f = 0; f < s->n; f++)
        json_builder_add_string_value (b, th_phoneme_name (s->s.phonemes[f]));
      json_builder_end_array (b);
      add_series (b, "opening", s->anim, s->n, G_STRUCT_OFFSET (ThFrameMeasure, opening));
      add_series (b, "opening_real", s->real, s->n, G_STRUCT_OFFSET (ThFrameMeasure, opening));
      add_series (b, "width", s->anim, s->n, G_STRUCT_OFFSET (ThFrameMeasure, width));
      add_series (b, "width_real", s->real, s->n, G_STRUCT_OFFSET (ThFrameMeasure, width));
      add_series (b, "mouth_change", s->anim, s->n, G_STRUCT_OFFSET (ThFrameMeasure, mouth_change));
      add_series (b, "mouth_change_real", s->real, s->n,
                  G_STRUCT_OFFSET (ThFrameMeasure, mouth_change));
      add_series (b, "face_change", s->anim, s->n, G_STRUCT_OFFSET (ThFrameMeasure, face_change));
      add_series (b, "face_change_real", s->real, s->n,
                  G_STRUCT_OFFSET (ThFrameMeasure, face_change));
    }
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  json_builder_end_object (b);

  root = json_builder_get_root (b);
  json_generator_set_root (gen, root);
  json_generator_set_pretty (gen, TRUE);
  return json_generator_to_file (gen, path, error);
}

/* Real (black) and animated (red) lip opening per sentence, silence shaded. */
static gboolean
write_plot (const char *path, Sentence *ss, guint n, GError **error)
{
  static const guint8 black[3] = { 0, 0, 0 }, red[3] = { 220, 30, 30 }, grey[3] = { 225, 225, 225 };
  guint shown = MIN (n, 16), cols = MIN (MAX (shown, 1), 4), rows = (shown + cols - 1) / cols;
  const int pw = 300, ph = 150, top = 40;
  g_autoptr (ThCanvas) c = th_canvas_new (cols * pw, top + MAX (rows, 1) * ph);

  th_canvas_text (c, 10, 8, 2, "INNER LIP GAP PX - REAL BLACK", black);
  th_canvas_text (c, 10 + th_canvas_text_width ("INNER LIP GAP PX - REAL BLACK ", 2), 8, 2,
                  "ANIMATED RED", red);
  th_canvas_text (c, 10, 26, 1, "GREY - SILENCE", black);
  for (guint i = 0; i < shown; i++) {
    const Sentence *s = &ss[i];
    int ox = (i % cols) * pw, oy = top + (i / cols) * ph;
    double ymax = 2;
    char title[96];
    g_autofree double *x = NULL, *yr = NULL, *ya = NULL;
    ThPlotArea a;
    if (!s->ok)
      continue;
    x = g_new (double, s->n);
    yr = g_new (double, s->n);
    ya = g_new (double, s->n);
    for (guint f = 0; f < s->n; f++) {
      x[f] = f;
      yr[f] = s->real[f].valid ? s->real[f].opening : NAN;
      ya[f] = s->anim[f].valid ? s->anim[f].opening : NAN;
      ymax = MAX (ymax, MAX (isfinite (yr[f]) ? yr[f] : 0, isfinite (ya[f]) ? ya[f] : 0));
    }
    a = (ThPlotArea) { ox + 40, oy + 30, ox + pw - 10, oy + ph - 25, 0, MAX (s->n, 2) - 1, 0, ymax };
    for (guint f = 0; f < s->n; f++)
      if (s->kinds[f] == TH_REALISM_FRAME_SILENCE) {
        int px0, px1, py0, py1;
        th_plot_map (&a, f - 0.5, ymax, &px0, &py0);
        th_plot_map (&a, f + 0.5, 0, &px1, &py1);
        th_canvas_box (c, px0, py0, MAX (px1 - px0, 1), MAX (py1 - py0, 1), grey);
      }
    g_snprintf (title, sizeof title, "%s R %.2f", s->s.name, s->cmp.opening_r);
    th_plot_axes (c, &a, "FRAME", "PX", NULL);
    th_canvas_text (c, ox + 40, oy + 10, 1, title, black);
    th_plot_polyline (c, &a, x, yr, s->n, black);
    th_plot_polyline (c, &a, x, ya, s->n, red);
  }
  return th_canvas_write_png (c, path, error);
}

static gboolean
measure_sentence (const ThEvalVideoOptions *o, ThLandmarker *lm, const char *work, Sentence *s,
                  GError **error)
{
  g_autofree char *file = g_strdup_printf ("%s.mkv", s->s.name);
  g_autofree char *out = g_build_filename (work, file, NULL);

  if (!th_eval_video_render (o->database, &s->s, o->fps_n, o->fps_d, o->props, out, error))
    return FALSE;
  s->anim = th_eval_video_measure (lm, out, &s->n_anim, error);
  if (!s->anim)
    return FALSE;
  if (!o->keep_dir)
    g_unlink (out);
  s->real = th_eval_video_measure (lm, s->s.recording, &s->n_real, error);
  if (!s->real)
    return FALSE;
  s->n = MIN (MIN (s->n_anim, s->n_real), s->s.n_frames);
  if (s->n < 8) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_INVAL,
                 "%s: only %u frames rendered (%u in the recording, %u labelled)", s->s.name,
                 s->n_anim, s->n_real, s->s.n_frames);
    return FALSE;
  }
  s->kinds = th_realism_frame_kinds (s->s.phonemes, s->n);
  th_realism_compare (s->anim, s->real, s->kinds, s->n, &s->cmp);
  th_realism_clip_cues (s->anim, s->n, s->cues_anim);
  th_realism_clip_cues (s->real, s->n, s->cues_real);
  return TRUE;
}

static void
summarize (Sentence *ss, guint n, ThEvalVideoReport *rep)
{
  g_autofree double *v = g_new (double, MAX (n, 1));
  guint closures = 0, closed = 0, silence = 0, rest = 0, k = 0;

#define MEAN_OF(field, out)                                    \
  do {                                                         \
    guint m_ = 0;                                              \
    for (guint i = 0; i < n; i++)                              \
      if (ss[i].ok)                                            \
        v[m_++] = ss[i].cmp.field;                             \
    out = mean_of (v, m_);                                     \
  } while (0)

  MEAN_OF (opening_r, rep->opening_r);
  MEAN_OF (range_ratio, rep->range_ratio);
  MEAN_OF (sharpness_ratio, rep->sharpness_ratio);
  MEAN_OF (seam, rep->seam);
  MEAN_OF (seam_real, rep->seam_real);
#undef MEAN_OF
  for (guint i = 0; i < n; i++)
    if (ss[i].ok) {
      k++;
      closures += ss[i].cmp.closures;
      closed += ss[i].cmp.closures_closed;
      silence += ss[i].cmp.silence_frames;
      rest += ss[i].cmp.silence_closed;
    }
  rep->n_sentences = k;
  rep->closures = closures;
  rep->closed_share = closures ? (double) closed / closures : NAN;
  rep->silence_frames = silence;
  rep->rest_share = silence ? (double) rest / silence : NAN;
  turing_tests (ss, n, &rep->turing, &rep->turing_control);
  cue_separation (ss, n, rep->cue_separation);
}

static void
print_table (const ThEvalVideoReport *rep, Sentence *ss, guint n)
{
  printf ("%-10s %6s %7s %7s %7s %11s %8s %8s\n", "sentence", "frames", "open_r", "range",
          "sharp", "seam/real", "closed", "rest");
  for (guint i = 0; i < n; i++) {
    const Sentence *s = &ss[i];
    if (!s->ok) {
      printf ("%-10s (failed)\n", s->s.name);
      continue;
    }
    printf ("%-10s %6u %7.3f %7.2f %7.2f %5.2f/%-5.2f %4u/%-3u %4u/%-3u\n", s->s.name, s->n,
            s->cmp.opening_r, s->cmp.range_ratio, s->cmp.sharpness_ratio, s->cmp.seam,
            s->cmp.seam_real, s->cmp.closures_closed, s->cmp.closures, s->cmp.silence_closed,
            s->cmp.silence_frames);
  }
  printf ("\n%u sentences (animated against their real recordings, measured on the frames):\n",
          rep->n_sentences);
  printf ("  lip opening correlation over speech   %.3f\n", rep->opening_r);
  printf ("  opening range, animated / real        %.2f\n", rep->range_ratio);
  printf ("  mouth/cheek sharpness, animated/real  %.2f\n", rep->sharpness_ratio);
  printf ("  seam (strongest ring / median)        %.2f (real %.2f)\n", rep->seam, rep->seam_real);
  printf ("  /p b m/ closed where the real closes  %.1f%% of %u\n", 100 * rep->closed_share,
          rep->closures);
  printf ("  silence frames at rest                %.1f%% of %u\n", 100 * rep->rest_share,
          rep->silence_frames);
  printf ("  machine Turing test CIR               %.1f%% [%.1f, %.1f] of %u animated clips found out"
          " (real called real %u/%u)\n",
          100 * rep->turing.cir, 100 * rep->turing.cir_lo, 100 * rep->turing.cir_hi,
          rep->turing.n_synth, rep->turing.real_called_real, rep->turing.n_real);
  printf ("  the same classifier, real against real %.1f%% [%.1f, %.1f] (chance)\n",
          100 * rep->turing_control.cir, 100 * rep->turing_control.cir_lo,
          100 * rep->turing_control.cir_hi);
  printf ("  what gives it away (cue separation, animated - real, in SDs):");
  for (guint c = 0; c < TH_N_CUES; c++)
    printf (" %s %+.2f", th_realism_cue_name (c), rep->cue_separation[c]);
  printf ("\n");
}

typedef struct {
  const ThEvalVideoOptions *o;
  ThDb *db;
  const char *const *names;
  guint n;
  const char *work;
  Sentence *ss;
  gint next;           /* the next sentence to take (atomic) */
  guint done;          /* under lock */
  GMutex lock;
  gboolean tty;
  GError *error;       /* the first landmarker error, under lock */
} Work;

/* One thread: its own landmarker, sentences taken in turn. */
static gpointer
worker (gpointer data)
{
  Work *w = data;
  g_autoptr (GError) e = NULL;
  g_autoptr (ThLandmarker) lm = th_landmarker_new (w->o->landmark_model, &e);
  gint i;

  if (!lm) {
    g_mutex_lock (&w->lock);
    if (!w->error)
      w->error = g_steal_pointer (&e);
    g_mutex_unlock (&w->lock);
    return NULL;
  }
  while ((i = g_atomic_int_add (&w->next, 1)) < (gint) w->n) {
    Sentence *s = &w->ss[i];
    s->ok = load_sentence (w->db, w->names[i], w->o->recordings, s, &e)
            && measure_sentence (w->o, lm, w->work, s, &e);
    g_mutex_lock (&w->lock);
    w->done++;
    if (!s->ok) {
      if (!s->s.name)
        s->s.name = g_strdup (w->names[i]);
      fprintf (stderr, "%sth-eval: %s\n", w->tty ? "\n" : "", e->message);
      g_clear_error (&e);
    }
    if (w->tty)
      fprintf (stderr, "\rth-eval: %u of %u sentences rendered and measured   ", w->done, w->n);
    g_mutex_unlock (&w->lock);
  }
  return NULL;
}

gboolean
th_eval_video_run (const ThEvalVideoOptions *o, ThDb *db, const char *const *names, guint n,
                   ThEvalVideoReport *rep, GError **error)
{
  g_autofree char *tmp = NULL;
  Work w = { .o = o, .db = db, .names = names, .n = n, .tty = isatty (fileno (stderr)) };
  guint n_threads = CLAMP (g_get_num_processors (), 1, 4);
  GThread *threads[4];
  gboolean ok;

  memset (rep, 0, sizeof *rep);
  if (o->keep_dir) {
    if (g_mkdir_with_parents (o->keep_dir, 0755) != 0) {
      g_set_error (error, G_FILE_ERROR, g_file_error_from_errno (errno), "cannot make %s: %s",
                   o->keep_dir, g_strerror (errno));
      return FALSE;
    }
    w.work = o->keep_dir;
  } else {
    tmp = g_dir_make_tmp ("th-eval-video-XXXXXX", error);
    if (!tmp)
      return FALSE;
    w.work = tmp;
  }

  w.ss = g_new0 (Sentence, MAX (n, 1));
  g_mutex_init (&w.lock);
  for (guint t = 0; t < n_threads; t++)
    threads[t] = g_thread_new ("th-eval-video", worker, &w);
  for (guint t = 0; t < n_threads; t++)
    g_thread_join (threads[t]);
  g_mutex_clear (&w.lock);
  if (w.tty)
    fprintf (stderr, "\n");

  if (w.error) {
    g_propagate_error (error, w.error);
    ok = FALSE;
  } else {
    summarize (w.ss, n, rep);
    print_table (rep, w.ss, n);
    ok = rep->n_sentences > 0;
    if (!ok)
      g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_INVAL, "no sentence could be measured");
    if (ok && o->json && !write_json (o->json, rep, w.ss, n, error))
      ok = FALSE;
    if (ok && o->plot && !write_plot (o->plot, w.ss, n, error))
      ok = FALSE;
  }
  for (guint i = 0; i < n; i++)
    sentence_clear (&w.ss[i]);
  g_free (w.ss);
  if (tmp)
    g_rmdir (tmp);
  return ok;
}
