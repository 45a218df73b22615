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
  GByteArray *frames;      /* background clips: every frame */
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
  return TRUE;
}

/* Offers the clip's longest silent, closed run to the background track
 * (th_analysis_build_choose_background picks one of those offered). */
static void
offer_rest_run (ThAnalysisBuild *b, ThAnalysisClip *c, guint clip_index)
{
  guint first = 0, n;

  if (c->background || b->opts.background_given)
    return;
  n = th_analysis_rest_run (c->phonemes, c->geometry + TH_DB_GEOMETRY_OPENING,
                            TH_ANALYSIS_N_GEOMETRY, c->n_frames, TH_ANALYSIS_CLOSED_FRACTION,
                            &first);
  if (n > 0)
    th_analysis_offer_rest_run (b, clip_index, first, n);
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
  r.analysis = th_clip_analysis_new (b->ref, lm, lm ? &priv->lm_face : NULL,
                                     priv->lip_thickness, b->opts.texture_factor,
                                     b->opts.placement_smoothing);
  r.frames = c->background ? g_byte_array_new () : NULL;
  ok = priv->media.foreach_frame (priv->media_data, c->video, on_frame, &r, &info, &n_frames,
                                  error);
  th_clip_analysis_finish (r.analysis, &res);
  th_clip_analysis_free (r.analysis);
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
    c->lip_cheek_ratio = g_steal_pointer (&res.lip_cheek_ratio);
    c->scale = res.scale;
    c->frames = r.frames ? g_byte_array_free (g_steal_pointer (&r.frames), FALSE) : NULL;
    c->timing = g_steal_pointer (&timing);
    offer_rest_run (b, c, clip_index);
    c->seconds = (g_get_monotonic_time () - t0) / 1e6;
    c->video_s = c->seconds - c->align_s;
  }
  th_clip_result_clear (&res);
  if (r.frames)
    g_byte_array_free (r.frames, TRUE);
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

gboolean
th_analysis_build_run (ThAnalysisBuild *b, guint jobs, ThAnalysisProgressFunc progress,
                       gpointer user_data, GError **error)
{
  ThAnalysisBuildPrivate *priv;
  g_autofree GThread **threads = NULL;

  g_return_val_if_fail (b != NULL && b->ref != NULL && jobs >= 1, FALSE);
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
  return th_analysis_build_choose_background (b, error);
}
