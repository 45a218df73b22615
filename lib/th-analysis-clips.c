/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-clips.c: the run over the clips of the analysis on threads: each
 * clip's timing, tracking and features, and its silent closed run offered to the
 * background track (th-analysis-build.h). */
#include "th-analysis-build-private.h"

#include <gio/gio.h>

#include "th-landmarks.h"

typedef struct {
  ThAnalysisBuild *b;
  ThAnalysisClip *c;
  ThClipAnalysis *analysis;
  ThLandmarker *lm;        /* this thread's, or NULL */
  const ThTiming *timing;
  guint8 *phonemes;        /* per frame, sampled as far as n_phonemes */
  guint n_phonemes;
  GByteArray *frames;      /* background clips: every frame */
  GByteArray *silent;      /* other clips: the silent frames (rest-run candidates) */
  GArray *silent_index;    /* guint: which frames SILENT holds */
  gboolean started;
} ClipRun;

/* The phoneme timing of a clip. The audio is always decoded: a recording without
 * audio is no recording. */
static ThTiming *
clip_timing (ThAnalysisBuild *b, ThAnalysisClip *c, GError **error)
{
  ThAnalysisBuildPrivate *priv = b->priv;
  g_autofree float *samples = NULL;
  gsize n = 0;
  gboolean proportional = FALSE;
  ThTiming *t;

  if (!priv->media.decode_audio (priv->media_data, c->video, TH_ANALYSIS_AUDIO_RATE, &samples,
                                 &n, error)) {
    g_prefix_error (error, "no audio: ");
    return NULL;
  }
  t = th_analysis_clip_timing (&priv->align, samples, n, TH_ANALYSIS_AUDIO_RATE, c->transcript,
                               c->align, &proportional, error);
  if (proportional)
    g_atomic_int_inc (&b->n_proportional);
  return t;
}

/* The first frame's face: the lips' box of the landmarks (or the Haar face without
 * them) turned into the registered face region, as for the reference. */
static gboolean
clip_face (ClipRun *r, const guint8 *rgb, guint width, guint height, ThRect *face,
           GError **error)
{
  if (r->lm != NULL) {
    ThLandmarks pts;
    ThRect mouth;
    if (!th_landmarker_detect (r->lm, rgb, width, height, NULL, &pts, error))
      return FALSE;
    th_landmarks_lip_box (&pts, &mouth);
    th_mouth_face_from_mouth (&mouth, width, height, face);
    return TRUE;
  }
  return th_mouth_find_face (rgb, width, height, NULL, face, NULL, error);
}

/* the frame count is known only at the end: the phonemes are sampled ahead */
static gboolean
frame_is_silent (ClipRun *r, const ThAnalysisFrameInfo *info, guint index)
{
  if (index >= r->n_phonemes) {
    g_free (r->phonemes);
    r->n_phonemes = index + 256;
    r->phonemes = th_timing_sample_frames (r->timing, info->fps_n, info->fps_d, r->n_phonemes);
  }
  return r->phonemes[index] == TH_PH_SIL;
}

static gboolean
on_frame (const ThAnalysisFrameInfo *info, guint index, const guint8 *rgb, gpointer user_data,
          GError **error)
{
  ClipRun *r = user_data;
  ThAnalysisBuild *b = r->b;
  ThAnalysisClip *c = r->c;
  gsize frame_bytes = (gsize) info->width * info->height * 3;

  if (!r->started) {
    ThRect face;
    const ThRect *facep = NULL;
    c->width = info->width;
    c->height = info->height;
    if (c->truth.have) {
      th_mouth_face_from_mouth (&c->truth.mouth0, info->width, info->height, &face);
      facep = &face;
    } else if (!b->opts.have_roi) {
      if (!clip_face (r, rgb, info->width, info->height, &face, error))
        return FALSE;
      facep = &face;
    }
    th_clip_analysis_start (r->analysis, facep);
    r->started = TRUE;
  }
  if (!th_clip_analysis_push (r->analysis, rgb, info->width, info->height, error))
    return FALSE;
  if (r->frames != NULL)
    g_byte_array_append (r->frames, rgb, (guint) frame_bytes);
  else if (r->silent != NULL && info->fps_n > 0 && frame_is_silent (r, info, index)) {
    g_byte_array_append (r->silent, rgb, (guint) frame_bytes);
    g_array_append_val (r->silent_index, index);
  }
  return TRUE;
}

/* Offers the clip's longest silent, closed run to the background track: the
 * longest over all clips wins, the earlier clip on a tie (so the choice does not
 * depend on which thread finished first). */
static void
offer_rest_run (ThAnalysisBuild *b, ThAnalysisClip *c, guint clip_index, ClipRun *r)
{
  ThAnalysisRestRun *rest = &b->rest;
  guint first = 0, n;
  gsize fb = (gsize) c->width * c->height * 3;
  guint k0 = 0;

  if (r->silent == NULL || r->silent_index->len == 0)
    return;
  n = th_analysis_rest_run (c->phonemes, c->geometry + TH_DB_GEOMETRY_OPENING,
                            TH_ANALYSIS_N_GEOMETRY, c->n_frames, TH_ANALYSIS_CLOSED_FRACTION,
                            &first);
  if (n == 0)
    return;
  /* the kept frames hold every silent frame, in order: find the run's first */
  while (k0 < r->silent_index->len && g_array_index (r->silent_index, guint, k0) != first)
    k0++;
  if (k0 + n > r->silent_index->len)
    return;
  g_mutex_lock (&b->priv->lock);
  if (n > rest->n || (n == rest->n && clip_index < rest->clip)) {
    g_free (rest->frames);
    g_free (rest->placements);
    g_free (rest->outlines);
    rest->clip = clip_index;
    rest->first = first;
    rest->n = n;
    rest->frames = g_memdup2 (r->silent->data + k0 * fb, n * fb);
    rest->placements = g_memdup2 (c->placements + 6 * first, sizeof (float) * 6 * n);
    rest->outlines = c->outlines ? g_memdup2 (c->outlines + TH_OUTLINE_N_VALUES * first,
                                              sizeof (float) * TH_OUTLINE_N_VALUES * n)
                                 : NULL;
  }
  g_mutex_unlock (&b->priv->lock);
}

static gboolean
analyse_clip (ThAnalysisBuild *b, ThAnalysisClip *c, guint clip_index, ThLandmarker *lm,
              GError **error)
{
  ThAnalysisBuildPrivate *priv = b->priv;
  g_autoptr (ThTiming) timing = NULL;
  ThAnalysisFrameInfo info;
  guint n_frames = 0;
  ClipRun r = { 0 };
  ThClipResult res = { 0 };
  gboolean ok;
  gint64 t0 = g_get_monotonic_time ();

  if (c->video == NULL) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND, "video missing");
    return FALSE;
  }
  if (c->transcript == NULL) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND, "transcript missing");
    return FALSE;
  }
  if (c->truth_path != NULL && !c->truth.have &&
      !th_synth_truth_read (c->truth_path, &c->truth, error))
    return FALSE;

  timing = clip_timing (b, c, error);
  if (timing == NULL)
    return FALSE;
  c->align_s = (g_get_monotonic_time () - t0) / 1e6;

  r.b = b;
  r.c = c;
  r.lm = lm;
  r.timing = timing;
  r.analysis = th_clip_analysis_new (b->ref, lm, lm ? &priv->lm_face : NULL,
                                     priv->lip_thickness, b->opts.texture_factor,
                                     b->opts.placement_smoothing);
  r.frames = c->background ? g_byte_array_new () : NULL;
  /* only silent frames can be the rest run: the others are not kept */
  if (!c->background && !b->opts.background_given) {
    r.silent = g_byte_array_new ();
    r.silent_index = g_array_new (FALSE, FALSE, sizeof (guint));
  }
  ok = priv->media.foreach_frame (priv->media_data, c->video, on_frame, &r, &info, &n_frames,
                                  error);
  th_clip_analysis_finish (r.analysis, &res);
  th_clip_analysis_free (r.analysis);
  g_free (r.phonemes);
  c->lost = res.lost;
  c->landmark_failures = res.landmark_failures;
  if (ok && c->lost > TH_ANALYSIS_MAX_LOST_FRACTION * n_frames) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_LOST,
                 "head tracking lost on %u of %u frames", c->lost, n_frames);
    ok = FALSE;
  }
  if (ok) {
    c->n_frames = n_frames;
    c->fps_n = info.fps_n;
    c->fps_d = info.fps_d;
    c->phonemes = th_timing_sample_frames (timing, info.fps_n, info.fps_d, n_frames);
    c->mouths = g_steal_pointer (&res.mouths);
    c->texture = g_steal_pointer (&res.texture);
    c->geometry = g_steal_pointer (&res.geometry);
    c->placements = g_steal_pointer (&res.placements);
    c->outlines = g_steal_pointer (&res.outlines);
    c->openings = g_steal_pointer (&res.openings);
    c->scale = res.scale;
    c->frames = r.frames ? g_byte_array_free (g_steal_pointer (&r.frames), FALSE) : NULL;
    c->timing = g_steal_pointer (&timing);
    offer_rest_run (b, c, clip_index, &r);
    c->seconds = (g_get_monotonic_time () - t0) / 1e6;
    c->video_s = c->seconds - c->align_s;
  }
  th_clip_result_clear (&res);
  if (r.frames)
    g_byte_array_free (r.frames, TRUE);
  if (r.silent)
    g_byte_array_free (r.silent, TRUE);
  if (r.silent_index)
    g_array_free (r.silent_index, TRUE);
  return ok;
}

static gpointer
worker (gpointer user_data)
{
  ThAnalysisBuild *b = user_data;
  ThAnalysisBuildPrivate *priv = b->priv;
  g_autoptr (ThLandmarker) lm = NULL;

  /* a landmarker is one thread's; the model itself is loaded once and shared */
  if (b->opts.shape_model != NULL)
    lm = th_landmarker_new (b->opts.shape_model, NULL);
  for (;;) {
    guint i = (guint) g_atomic_int_add (&priv->next, 1);
    ThAnalysisClip *c;
    GError *err = NULL;
    if (i >= b->n_clips)
      break;
    c = &b->clips[i];
    c->ok = analyse_clip (b, c, i, lm, &err);
    if (!c->ok) {
      c->error = g_strdup (err ? err->message : "failed");
      g_clear_error (&err);
    }
    g_mutex_lock (&priv->lock);
    priv->n_done++;
    priv->frames_done += c->ok ? c->n_frames : 0;
    g_cond_signal (&priv->done_cond);
    g_mutex_unlock (&priv->lock);
  }
  return NULL;
}

void
th_analysis_build_run (ThAnalysisBuild *b, guint jobs, ThAnalysisProgressFunc progress,
                       gpointer user_data)
{
  ThAnalysisBuildPrivate *priv;
  g_autofree GThread **threads = NULL;

  g_return_if_fail (b != NULL && b->ref != NULL && jobs >= 1);
  priv = b->priv;
  threads = g_new0 (GThread *, jobs);
  for (guint j = 0; j < jobs; j++)
    threads[j] = g_thread_new ("th-build-db", worker, b);
  g_mutex_lock (&priv->lock);
  while (priv->n_done < b->n_clips) {
    gint64 deadline = g_get_monotonic_time () + G_TIME_SPAN_SECOND / 2;
    g_cond_wait_until (&priv->done_cond, &priv->lock, deadline);
    if (progress != NULL)
      progress (b, priv->n_done, priv->frames_done, user_data);
  }
  g_mutex_unlock (&priv->lock);
  for (guint j = 0; j < jobs; j++)
    g_thread_join (threads[j]);
}
