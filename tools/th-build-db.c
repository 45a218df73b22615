/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-build-db: the analysis. Turns a directory of recordings of one speaker into
 * a speaker database (paper section 2.1).
 *
 *   th-build-db RECORDINGS_DIR -o speaker.thdb [--held-out N | --held-out-list FILE]
 *               [--mouth-roi X,Y,W,H] [--mouth-size WxH] [--window W[xH]] [--jobs 2]
 *               [--background ID]
 *               [--shape-model FILE] [--no-landmarks]
 *
 * A recordings directory (DESIGN.md, "Recordings"): ID.<video> or video/ID.<video>
 * (any container GStreamer reads, with audio), transcripts.tsv (id<TAB>text) and
 * optionally align/ID.<ext>: phoneme timings (TextGrid, HTK .lab, JSON) are taken
 * as they are, word timings (GRID .align) are refined to phonemes inside the word
 * boundaries by th-align; without them the transcript is aligned to the audio.
 * Synthetic recordings (th-record-synthetic) carry truth/ID.json: its first
 * frame's mouth box is the mouth hint, and the truth measures the analysis
 * (placement error, opening correlation; never copied into the database).
 *
 * Per clip: phonemes per video frame; the face and mouth in the first frame (dlib
 * landmarks, th-landmarks.h; the Haar cascade with --no-landmarks); head motion
 * against the reference frame (ECC on the face above the mouth); a normalized
 * mouth image per frame at the recording's scale with its placement; the lip
 * geometry from the landmarks (lib/th-analysis-track.c). Over all clips: PCA
 * texture parameters (>= 90% of the variance), feature weights k_d
 * (th_unit_table_discrimination_weights), the background track from the longest
 * silent run with the mouth closed (lib/th-analysis-rest.c), then the database.
 * Clips run on --jobs threads and are merged in order; a clip that fails is
 * reported by name and the others go on. docs/analysis.md has the details.
 *
 * GRID clips: M. Cooke, J. Barker, S. Cunningham, X. Shao, "An audio-visual corpus
 * for speech perception and automatic speech recognition", J. Acoust. Soc. Am.
 * 120(5), 2006, pp. 2421-2424, CC BY 4.0.
 */
#include <errno.h>
#include <gio/gio.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gst/gst.h>

#include "th-align.h"
#include "th-analysis.h"
#include "th-atomic-file.h"
#include "th-db.h"
#include "th-landmarks.h"
#include "th-media-audio.h"
#include "th-media-video.h"
#include "th-metrics.h"
#include "th-mouth-features.h"
#include "th-mouth-track.h"
#include "th-recordings.h"
#include "th-timing.h"
#include "th-tts.h"
#include "th-units.h"

#define AUDIO_RATE 16000
/* a clip whose registration fails on more frames than this is dropped */
#define MAX_LOST_FRACTION 0.2
/* a mouth is closed at or below this fraction of its clip's opening range (as
 * th-avcheck measures an output) */
#define CLOSED_FRACTION 0.15f
/* a rest run shorter than this (0.32 s at 25 frames/s) is no background track:
 * then the reference clip is, as without landmarks */
#define MIN_REST_FRAMES 8


typedef struct {
  char *id;
  char *video;            /* path or NULL */
  char *align;            /* path or NULL */
  char *truth;            /* path or NULL */
  const char *transcript; /* owned by the recordings, or NULL */
  gboolean held_out;
  gboolean background;

  /* results */
  gboolean ok;
  char *error;
  guint n_frames;
  int fps_n, fps_d;
  guint8 *phonemes;       /* n_frames */
  guint8 *mouths;         /* n_frames * mouth bytes */
  float *texture;         /* n_frames * texture dim */
  float *geometry;        /* n_frames * 4 */
  float *placements;      /* n_frames * 6 */
  float *openings;        /* n_frames * TH_ANALYSIS_N_OPENINGS */
  guint8 *frames;         /* background clips: the frames */
  guint width, height;
  guint lost, landmark_failures;
  float scale;            /* frame pixels per mouth-image pixel */
  double seconds, align_s, video_s;
  ThSynthTruth t;
  ThTiming *timing;
} Clip;

/* The background track cut from a clip's silent, closed frames. */
typedef struct {
  guint clip;             /* index, G_MAXUINT: none yet */
  guint first, n;         /* frames of that clip */
  guint8 *frames;         /* n frames, RGB */
  float *placements;      /* n x 6 */
} RestRun;

typedef struct {
  const char *dir;
  ThMouthReference *ref;
  const char *shape_model; /* dlib model: landmarks on; NULL: image geometry only */
  ThRect ref_face;         /* landmark face box in the reference frame */
  float lip_thickness;     /* its closed lips' outer height, pixels */
  gboolean background_given;
  gboolean size_given;     /* --mouth-size: else the recording's scale */
  double window_aspect;    /* --window: the window's height over its width */
  RestRun rest;            /* under LOCK */
  ThRect roi;
  gboolean have_roi;
  guint mouth_w, mouth_h, texture_factor, texture_dim;
  ThAlignOptions align;
  char *write_align;       /* directory for the alignments used, or NULL */

  Clip *clips;
  guint n_clips;
  gint next;               /* atomic: next clip to analyse */
  GMutex lock;
  GCond done_cond;
  guint n_done, frames_done;
  gint n_proportional;     /* atomic: clips whose words th-align could not refine */
} Build;

/* ---- inputs ---------------------------------------------------------------- */

/* ---- one clip ---------------------------------------------------------------- */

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

/* The phoneme timing of a clip: a phoneme alignment as it is; words (GRID) or
 * nothing: aligned to the audio by th-align. The audio is always decoded: a
 * recording without audio is no recording. */
static ThTiming *
clip_timing (Build *b, Clip *c, GError **error)
{
  g_autofree float *samples = NULL;
  gsize n = 0;
  g_autoptr (ThTiming) given = NULL;
  GError *err = NULL;

  if (!th_media_audio_decode_float (c->video, AUDIO_RATE, &samples, &n, &err)) {
    g_set_error (error, TH_MEDIA_AUDIO_ERROR, err->code, "no audio: %s", err->message);
    g_error_free (err);
    return NULL;
  }
  if (c->align != NULL) {
    given = th_timing_read_file (c->align, NULL, error);
    if (given == NULL)
      return NULL;
    if (given->kind == TH_TIMING_PHONEMES || given->kind == TH_TIMING_VISEMES)
      return g_steal_pointer (&given);
  }
  {
    ThTiming *t = th_align (&b->align, samples, n, AUDIO_RATE, c->transcript, given, &err);
    if (t != NULL || given == NULL || given->kind != TH_TIMING_WORDS) {
      if (t == NULL)
        g_propagate_error (error, err);
      return t;
    }
    /* th-align could not place the phonemes of a word inside its interval: the
     * words' espeak phonemes spread over their intervals in espeak's proportions */
    g_atomic_int_inc (&b->n_proportional);
    g_clear_error (&err);
    return proportional_timing (given, error);
  }
}

typedef struct {
  Build *b;
  Clip *c;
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
frame_is_silent (ClipRun *r, const ThMediaVideoInfo *info, guint index)
{
  if (index >= r->n_phonemes) {
    g_free (r->phonemes);
    r->n_phonemes = index + 256;
    r->phonemes = th_timing_sample_frames (r->timing, info->fps_n, info->fps_d, r->n_phonemes);
  }
  return r->phonemes[index] == TH_PH_SIL;
}

static gboolean
on_frame (const ThMediaVideoInfo *info, guint index, const guint8 *rgb, gpointer user_data,
          GError **error)
{
  ClipRun *r = user_data;
  Build *b = r->b;
  Clip *c = r->c;
  gsize frame_bytes = (gsize) info->width * info->height * 3;

  if (!r->started) {
    ThRect face;
    const ThRect *facep = NULL;
    c->width = info->width;
    c->height = info->height;
    if (c->t.have) {
      th_mouth_face_from_mouth (&c->t.mouth0, info->width, info->height, &face);
      facep = &face;
    } else if (!b->have_roi) {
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
offer_rest_run (Build *b, Clip *c, guint clip_index, ClipRun *r)
{
  guint first = 0, n;
  gsize fb = (gsize) c->width * c->height * 3;
  guint k0 = 0;

  if (r->silent == NULL || r->silent_index->len == 0)
    return;
  n = th_analysis_rest_run (c->phonemes, c->geometry + TH_DB_GEOMETRY_OPENING,
                            TH_ANALYSIS_N_GEOMETRY, c->n_frames, CLOSED_FRACTION, &first);
  if (n == 0)
    return;
  /* the kept frames hold every silent frame, in order: find the run's first */
  while (k0 < r->silent_index->len && g_array_index (r->silent_index, guint, k0) != first)
    k0++;
  if (k0 + n > r->silent_index->len)
    return;
  g_mutex_lock (&b->lock);
  if (n > b->rest.n || (n == b->rest.n && clip_index < b->rest.clip)) {
    g_free (b->rest.frames);
    g_free (b->rest.placements);
    b->rest.clip = clip_index;
    b->rest.first = first;
    b->rest.n = n;
    b->rest.frames = g_memdup2 (r->silent->data + k0 * fb, n * fb);
    b->rest.placements = g_memdup2 (c->placements + 6 * first, sizeof (float) * 6 * n);
  }
  g_mutex_unlock (&b->lock);
}

static gboolean
analyse_clip (Build *b, Clip *c, guint clip_index, ThLandmarker *lm, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  ThMediaVideoInfo info;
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
  if (c->truth != NULL && !c->t.have && !th_synth_truth_read (c->truth, &c->t, error))
    return FALSE;

  timing = clip_timing (b, c, error);
  if (timing == NULL)
    return FALSE;
  c->align_s = (g_get_monotonic_time () - t0) / 1e6;

  r.b = b;
  r.c = c;
  r.lm = lm;
  r.timing = timing;
  r.analysis = th_clip_analysis_new (b->ref, lm, lm ? &b->ref_face : NULL, b->lip_thickness,
                                     b->texture_factor);
  r.frames = c->background ? g_byte_array_new () : NULL;
  if (!c->background && !b->background_given) {
    r.silent = g_byte_array_new ();
    r.silent_index = g_array_new (FALSE, FALSE, sizeof (guint));
  }
  ok = th_media_video_foreach (c->video, on_frame, &r, &info, &n_frames, error);
  th_clip_analysis_finish (r.analysis, &res);
  th_clip_analysis_free (r.analysis);
  g_free (r.phonemes);
  c->lost = res.lost;
  c->landmark_failures = res.landmark_failures;
  if (ok && c->lost > MAX_LOST_FRACTION * n_frames) {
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
  Build *b = user_data;
  g_autoptr (ThLandmarker) lm = NULL;

  /* the model was loaded once by main: this only makes the thread's detector */
  if (b->shape_model != NULL)
    lm = th_landmarker_new (b->shape_model, NULL);
  for (;;) {
    guint i = (guint) g_atomic_int_add (&b->next, 1);
    Clip *c;
    GError *err = NULL;
    if (i >= b->n_clips)
      break;
    c = &b->clips[i];
    c->ok = analyse_clip (b, c, i, lm, &err);
    if (!c->ok) {
      c->error = g_strdup (err ? err->message : "failed");
      g_clear_error (&err);
    }
    g_mutex_lock (&b->lock);
    b->n_done++;
    b->frames_done += c->ok ? c->n_frames : 0;
    g_cond_signal (&b->done_cond);
    g_mutex_unlock (&b->lock);
  }
  return NULL;
}

/* ---- the reference frame --------------------------------------------------- */

static gboolean
first_frame (const ThMediaVideoInfo *info, guint index, const guint8 *rgb,
             gpointer user_data, GError **error)
{
  ThMediaVideo *v = user_data;
  if (index == 0) {
    v->info = *info;
    v->n_frames = 1;
    v->frame_size = (gsize) info->width * info->height * 3;
    v->rgb = g_memdup2 (rgb, v->frame_size);
  }
  return TRUE;
}

/* Mouth images at the recording's own scale: the window (window_scale mouth widths)
 * maps onto about as many mouth-image pixels, so compositing back is close to
 * 1:1 and the mouth is resampled once. Width a multiple of 8 in 32..256, height
 * ASPECT of it (a multiple of 4). */
static void
mouth_size_for (const ThRect *mouth, double aspect, ThMouthTrackParams *p)
{
  double w = p->window_scale * mouth->w;
  guint mw = (guint) CLAMP (8 * lround (w / 8), 32, 256);
  p->mouth_width = mw;
  p->mouth_height = (guint) MAX (16, 4 * lround (aspect * mw / 4));
}

/* --window W or WxH: mouth widths, W in 1..4, H in 0.5..W. */
static gboolean
parse_window (const char *s, float *width, double *aspect)
{
  char *end;
  double w = g_ascii_strtod (s, &end), h = 0.75 * w;
  if (end == s)
    return FALSE;
  if (*end == 'x') {
    const char *hs = end + 1;
    h = g_ascii_strtod (hs, &end);
    if (end == hs)
      return FALSE;
  }
  if (*end != '\0' || !(w >= 1 && w <= 4) || !(h >= 0.5 && h <= w))
    return FALSE;
  *width = (float) w;
  *aspect = h / w;
  return TRUE;
}

/* The reference: the first frame of clip C, its face and mouth from the ROI, the
 * synthetic hint, the landmarks (the lips' box) or the Haar cascade. With
 * landmarks the reference frame's landmark face box is kept: every frame's points
 * are predicted in it, carried by the head motion. */
static ThMouthReference *
make_reference (Build *b, Clip *c, const ThMouthTrackParams *params, ThLandmarker *lm,
                GError **error)
{
  ThMediaVideo v = { 0 };
  ThRect face, mouth;
  ThMouthReference *ref = NULL;
  ThMouthTrackParams p = *params;
  ThLandmarks pts;
  const char *how;

  if (c->video == NULL || c->transcript == NULL) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND, "%s: %s missing", c->id,
                 c->video == NULL ? "video" : "transcript");
    return NULL;
  }
  if (!th_media_video_foreach (c->video, first_frame, &v, NULL, NULL, error))
    goto out;
  if (c->truth != NULL && !c->t.have && !th_synth_truth_read (c->truth, &c->t, error))
    goto out;
  if (lm != NULL) {
    if (!th_landmarker_detect (lm, v.rgb, v.info.width, v.info.height, NULL, &pts, error)) {
      g_prefix_error (error, "%s frame 0: ", c->id);
      goto out;
    }
    b->ref_face = pts.face;
    {
      ThLipGeometry lip;
      th_lip_geometry (&pts, &lip);
      b->lip_thickness = MAX (0.f, lip.outer_gap - lip.inner_gap);
    }
  }
  if (b->have_roi) {
    mouth = b->roi;
    how = "--mouth-roi";
    th_mouth_face_from_mouth (&mouth, v.info.width, v.info.height, &face);
  } else if (c->t.have) {
    mouth = c->t.mouth0;
    how = "truth hint";
    th_mouth_face_from_mouth (&mouth, v.info.width, v.info.height, &face);
  } else if (lm != NULL) {
    th_landmarks_lip_box (&pts, &mouth);
    how = "landmarks";
    th_mouth_face_from_mouth (&mouth, v.info.width, v.info.height, &face);
  } else if (th_mouth_find_face (v.rgb, v.info.width, v.info.height, NULL, &face, &mouth,
                                 error)) {
    how = "Haar cascade";
  } else {
    g_prefix_error (error, "%s: ", c->id);
    goto out;
  }
  if (!b->size_given)
    mouth_size_for (&mouth, b->window_aspect, &p);
  ref = th_mouth_reference_new (&p, v.rgb, v.info.width, v.info.height, &face, &mouth, error);
  if (ref != NULL)
    g_print ("reference: %s frame 0, face %.0f,%.0f %.0fx%.0f, mouth %.1f,%.1f %.1fx%.1f (%s)\n",
             c->id, face.x, face.y, face.w, face.h, mouth.x, mouth.y, mouth.w, mouth.h, how);
out:
  g_free (v.rgb);
  return ref;
}

/* ---- truth measures ----------------------------------------------------------- */

/* ---- writing ------------------------------------------------------------------ */

typedef struct {
  ThDbWriter *writer;
  Clip *clips;
  guint n_clips;
  guint *seq_index;
  float *features;     /* per clip offset table below */
  gsize *unit_offset;  /* first unit of each clip in FEATURES */
  guint dim;
  gsize mouth_bytes;
  guint worker, n_workers;
  char *error;
} AddWork;

static gpointer
add_worker (gpointer user_data)
{
  AddWork *w = user_data;
  for (guint i = w->worker; i < w->n_clips; i += w->n_workers) {
    Clip *c = &w->clips[i];
    if (!c->ok)
      continue;
    for (guint f = 0; f < c->n_frames; f++) {
      GError *err = NULL;
      const float *feat = w->features + (w->unit_offset[i] + f) * w->dim;
      if (!th_db_writer_add_unit (w->writer, w->seq_index[i], f, (ThPhoneme) c->phonemes[f],
                                  feat, c->geometry + 4 * f, c->mouths + f * w->mouth_bytes,
                                  &err)) {
        if (w->error == NULL)
          w->error = g_strdup_printf ("%s frame %u: %s", c->id, f, err->message);
        g_error_free (err);
        return NULL;
      }
    }
  }
  return NULL;
}

/* ---- main ------------------------------------------------------------------- */

static gboolean
parse_roi (const char *s, ThRect *r)
{
  return s != NULL && sscanf (s, "%f,%f,%f,%f", &r->x, &r->y, &r->w, &r->h) == 4 &&
         r->w >= 4 && r->h >= 2 && r->x >= 0 && r->y >= 0;
}

static gboolean
parse_size (const char *s, guint *w, guint *h)
{
  return s != NULL && sscanf (s, "%ux%u", w, h) == 2 && *w >= 16 && *h >= 16 && *w <= 512 &&
         *h <= 512;
}

static void
clip_clear (Clip *c)
{
  g_free (c->id);
  g_free (c->video);
  g_free (c->align);
  g_free (c->truth);
  g_free (c->error);
  g_free (c->phonemes);
  g_free (c->mouths);
  g_free (c->texture);
  g_free (c->geometry);
  g_free (c->placements);
  g_free (c->openings);
  g_free (c->frames);
  if (c->timing)
    th_timing_free (c->timing);
  th_synth_truth_clear (&c->t);
}

int
main (int argc, char **argv)
{
  g_autofree char *out = NULL, *held_list = NULL, *roi_s = NULL, *size_s = NULL;
  g_autofree char *window_s = NULL;
  g_autofree char *background = NULL, *motion_s = NULL, *write_align = NULL;
  g_autofree char *shape_model = NULL;
  gboolean no_landmarks = FALSE;
  g_autoptr (ThLandmarker) main_lm = NULL;
  int held_n = 0, jobs = 2, max_clips = 0, texture_factor = 2;
  double variance = 0.9;
  gboolean quiet = FALSE;
  GOptionEntry entries[] = {
    { "output", 'o', 0, G_OPTION_ARG_FILENAME, &out, "database to write", "FILE" },
    { "held-out", 0, 0, G_OPTION_ARG_INT, &held_n,
      "hold out N clips (evenly spread) for training", "N" },
    { "held-out-list", 0, 0, G_OPTION_ARG_FILENAME, &held_list,
      "hold out the clip ids listed in FILE (one per line)", "FILE" },
    { "mouth-roi", 0, 0, G_OPTION_ARG_STRING, &roi_s,
      "the mouth (lips) box in the reference frame instead of face finding", "X,Y,W,H" },
    { "mouth-size", 0, 0, G_OPTION_ARG_STRING, &size_s,
      "normalized mouth image size (default: the recording's scale, the window "
      "1.6 mouth widths mapped 1:1)", "WxH" },
    { "window", 0, 0, G_OPTION_ARG_STRING, &window_s,
      "the normalized window (what the compositor pastes) in mouth widths, width or "
      "width x height (default 1.6x1.2)", "W[xH]" },
    { "jobs", 'j', 0, G_OPTION_ARG_INT, &jobs, "clips analysed at once (default 2)", "N" },
    { "background", 0, 0, G_OPTION_ARG_STRING, &background,
      "clip(s) whose frames become the background track (comma-separated; default the "
      "longest silent run with the mouth closed over all clips)", "ID[,ID...]" },
    { "shape-model", 0, 0, G_OPTION_ARG_FILENAME, &shape_model,
      "dlib 68-point shape predictor (default $TH_DLIB_SHAPE_MODEL or Debian "
      "libdlib-data's)", "FILE" },
    { "no-landmarks", 0, 0, G_OPTION_ARG_NONE, &no_landmarks,
      "measure the lips on the mouth image (darkness threshold) instead of landmarks", NULL },
    { "motion", 0, 0, G_OPTION_ARG_STRING, &motion_s,
      "head motion model: euclidean (default), affine, translation", "MODEL" },
    { "variance", 0, 0, G_OPTION_ARG_DOUBLE, &variance,
      "fraction of the texture variance the PCA keeps (default 0.9)", "F" },
    { "texture-factor", 0, 0, G_OPTION_ARG_INT, &texture_factor,
      "the PCA's texture vector: mouth luma box-filtered by this factor (default 2)", "N" },
    { "max-clips", 0, 0, G_OPTION_ARG_INT, &max_clips, "analyse the first N clips only", "N" },
    { "write-alignments", 0, 0, G_OPTION_ARG_FILENAME, &write_align,
      "write each clip's phoneme alignment as DIR/ID.TextGrid", "DIR" },
    { "quiet", 'q', 0, G_OPTION_ARG_NONE, &quiet, "no progress line", NULL },
    { NULL }
  };
  g_autoptr (GOptionContext) ctx =
      g_option_context_new ("RECORDINGS_DIR - build a speaker database from recordings");
  g_autoptr (GError) error = NULL;
  g_autoptr (GHashTable) held = NULL, bg = NULL;
  g_autoptr (ThRecordings) recs = NULL;
  ThMouthTrackParams params;
  Build b = { 0 };
  GThread **threads;
  gint64 t_start = g_get_monotonic_time ();
  guint n_ok = 0, n_units = 0, ref_index = G_MAXUINT, n_bg = 0;
  ThPca *pca = NULL;
  float k[3] = { 0 };
  int status = 0;
  double analysis_s, wall_s, last_print = 0;
  guint last_done = G_MAXUINT;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 2;
  }
  if (argc != 2 || out == NULL) {
    g_printerr ("usage: th-build-db RECORDINGS_DIR -o speaker.thdb [options] (--help)\n");
    return 2;
  }
  th_mouth_track_params_init (&params);
  b.window_aspect = 0.75;
  if (window_s != NULL && !parse_window (window_s, &params.window_scale, &b.window_aspect)) {
    g_printerr ("th-build-db: --window wants W or WxH in mouth widths (W 1..4, H 0.5..W), "
                "not %s\n", window_s);
    return 2;
  }
  if (size_s != NULL && !parse_size (size_s, &params.mouth_width, &params.mouth_height)) {
    g_printerr ("th-build-db: --mouth-size wants WxH in 16..512, not %s\n", size_s);
    return 2;
  }
  if (roi_s != NULL && !parse_roi (roi_s, &b.roi)) {
    g_printerr ("th-build-db: --mouth-roi wants X,Y,W,H (pixels), not %s\n", roi_s);
    return 2;
  }
  b.have_roi = roi_s != NULL;
  b.size_given = size_s != NULL;
  b.background_given = background != NULL;
  b.rest.clip = G_MAXUINT;
  if (!no_landmarks) {
    /* loaded once here (100 MB); the workers' landmarkers share it */
    main_lm = th_landmarker_new (shape_model, &error);
    if (main_lm == NULL) {
      g_printerr ("th-build-db: %s (or --no-landmarks)\n", error->message);
      return 1;
    }
    b.shape_model = shape_model ? shape_model : th_landmarks_default_model ();
  }
  if (motion_s != NULL) {
    if (strcmp (motion_s, "affine") == 0)
      params.model = TH_MOTION_AFFINE;
    else if (strcmp (motion_s, "euclidean") == 0)
      params.model = TH_MOTION_EUCLIDEAN;
    else if (strcmp (motion_s, "translation") == 0)
      params.model = TH_MOTION_TRANSLATION;
    else {
      g_printerr ("th-build-db: --motion is affine, euclidean or translation\n");
      return 2;
    }
  }
  if (jobs < 1 || jobs > 64 || held_n < 0 || !(variance > 0 && variance <= 1) ||
      texture_factor < 1 || texture_factor > 8) {
    g_printerr ("th-build-db: --jobs 1..64, --held-out >= 0, --variance in (0, 1], "
                "--texture-factor 1..8\n");
    return 2;
  }
  if (!th_media_audio_init (&error)) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }

  b.dir = argv[1];
  b.mouth_w = params.mouth_width;
  b.mouth_h = params.mouth_height;
  b.texture_factor = (guint) texture_factor;
  b.texture_dim = th_mouth_texture_dim (b.mouth_w, b.mouth_h, b.texture_factor);
  b.write_align = write_align;
  th_align_options_init (&b.align);
  if (write_align != NULL && g_mkdir_with_parents (write_align, 0755) != 0) {
    g_printerr ("th-build-db: cannot create %s: %s\n", write_align, g_strerror (errno));
    return 1;
  }

  recs = th_recordings_open (b.dir, &error);
  if (recs == NULL) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }
  if (recs->transcripts_error != NULL)
    g_printerr ("th-build-db: %s (every clip will fail: transcript missing)\n",
                recs->transcripts_error);
  if (max_clips > 0 && recs->items->len > (guint) max_clips)
    g_ptr_array_set_size (recs->items, max_clips);
  if (recs->items->len == 0) {
    g_printerr ("th-build-db: no recordings in %s\n", b.dir);
    return 1;
  }

  held = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, NULL);
  if (held_list != NULL) {
    g_autofree char *data = NULL;
    g_auto (GStrv) lines = NULL;
    if (!g_file_get_contents (held_list, &data, NULL, &error)) {
      g_printerr ("th-build-db: %s\n", error->message);
      return 1;
    }
    lines = g_strsplit (data, "\n", -1);
    for (guint i = 0; lines[i]; i++) {
      g_strstrip (lines[i]);
      if (lines[i][0] != '\0' && lines[i][0] != '#')
        g_hash_table_add (held, g_strdup (lines[i]));
    }
  }
  bg = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, NULL);
  if (background != NULL) {
    g_auto (GStrv) parts = g_strsplit (background, ",", -1);
    for (guint i = 0; parts[i]; i++)
      if (*g_strstrip (parts[i]))
        g_hash_table_add (bg, g_strdup (parts[i]));
  }

  b.n_clips = recs->items->len;
  b.clips = g_new0 (Clip, b.n_clips);
  for (guint i = 0; i < b.n_clips; i++) {
    const ThRecording *rec = recs->items->pdata[i];
    Clip *c = &b.clips[i];
    c->id = g_strdup (rec->id);
    c->video = g_strdup (rec->media);
    c->align = g_strdup (rec->align);
    c->truth = g_strdup (rec->truth);
    c->transcript = rec->transcript;
    if (held_list != NULL)
      c->held_out = g_hash_table_contains (held, c->id);
    c->background = g_hash_table_contains (bg, c->id);
  }

  /* the reference frame: the first background clip, else the first clip that has one */
  for (guint pass = 0; pass < 2 && b.ref == NULL; pass++)
    for (guint i = 0; i < b.n_clips && b.ref == NULL; i++) {
      Clip *c = &b.clips[i];
      if (pass == 0 && !c->background)
        continue;
      if (c->video == NULL || c->transcript == NULL)
        continue;
      b.ref = make_reference (&b, c, &params, main_lm, &error);
      if (b.ref == NULL) {
        g_printerr ("th-build-db: no reference in %s: %s\n", c->id, error->message);
        g_clear_error (&error);
      } else {
        ref_index = i;
      }
      if (pass == 0)
        break;
    }
  if (b.ref == NULL) {
    g_printerr ("th-build-db: no clip gives a reference frame (face and mouth)\n");
    return 1;
  }
  /* the reference clip keeps its frames: the background track when no rest run is
   * found */
  if (background == NULL)
    b.clips[ref_index].background = TRUE;
  b.mouth_w = th_mouth_reference_params (b.ref)->mouth_width;
  b.mouth_h = th_mouth_reference_params (b.ref)->mouth_height;
  b.texture_dim = th_mouth_texture_dim (b.mouth_w, b.mouth_h, b.texture_factor);

  /* analysis on JOBS threads, the progress line here */
  g_mutex_init (&b.lock);
  g_cond_init (&b.done_cond);
  threads = g_new0 (GThread *, jobs);
  for (int j = 0; j < jobs; j++)
    threads[j] = g_thread_new ("th-build-db", worker, &b);
  g_mutex_lock (&b.lock);
  while (b.n_done < b.n_clips) {
    gint64 deadline = g_get_monotonic_time () + G_TIME_SPAN_SECOND / 2;
    double s;
    g_cond_wait_until (&b.done_cond, &b.lock, deadline);
    s = (g_get_monotonic_time () - t_start) / 1e6;
    if (b.n_done == last_done && s < last_print + 5)
      continue;
    last_done = b.n_done;
    last_print = s;
    if (!quiet)
      fprintf (stderr, "\r[%u/%u clips] %u frames, %.0f frames/s, %.0f s   ", b.n_done,
               b.n_clips, b.frames_done, s > 0 ? b.frames_done / s : 0, s);
  }
  g_mutex_unlock (&b.lock);
  for (int j = 0; j < jobs; j++)
    g_thread_join (threads[j]);
  g_free (threads);
  if (!quiet)
    fprintf (stderr, "\n");
  analysis_s = (g_get_monotonic_time () - t_start) / 1e6;

  /* merge in order; clips of another frame rate or size than the reference's drop */
  for (guint i = 0; i < b.n_clips; i++) {
    Clip *c = &b.clips[i];
    Clip *r = &b.clips[ref_index];
    if (c->ok && r->ok && (c->fps_n * r->fps_d != r->fps_n * c->fps_d)) {
      c->ok = FALSE;
      c->error = g_strdup_printf ("frame rate %d/%d, not the reference's %d/%d", c->fps_n,
                                  c->fps_d, r->fps_n, r->fps_d);
    }
    if (!c->ok) {
      g_printerr ("th-build-db: %s failed: %s\n", c->id, c->error);
      continue;
    }
    n_ok++;
    n_units += c->n_frames;
    if (write_align != NULL && c->timing != NULL) {
      g_autofree char *p = g_strdup_printf ("%s/%s.TextGrid", write_align, c->id);
      GError *err = NULL;
      if (!th_timing_write_file (c->timing, p, "textgrid", &err)) {
        g_printerr ("th-build-db: %s\n", err->message);
        g_error_free (err);
      }
    }
  }
  /* --held-out N: N of the clips that worked, evenly spread */
  if (held_list == NULL && held_n > 0)
    for (guint i = 0, j = 0; i < b.n_clips; i++)
      if (b.clips[i].ok) {
        b.clips[i].held_out = (guint) (((guint64) (j + 1) * held_n) / n_ok) !=
                              (guint) (((guint64) j * held_n) / n_ok);
        j++;
      }
  if (n_ok == 0 || !b.clips[ref_index].ok) {
    g_printerr ("th-build-db: %s\n", n_ok == 0 ? "no clip could be analysed"
                                               : "the reference clip failed");
    status = 1;
    goto done;
  }

  {
    guint dim, groups[3];
    float *tex = g_new (float, (gsize) n_units * b.texture_dim);
    float *features;
    gsize *offset = g_new0 (gsize, b.n_clips);
    guint *seq = g_new0 (guint, b.n_clips);
    gsize u = 0;
    g_autoptr (ThDbWriter) writer = NULL;
    g_autoptr (ThUnitTable) table = NULL;
    GThread **aw_threads;
    AddWork *aw;
    gsize db_size = 0;
    gint64 t_load;
    double pca_s, write_s, load_ms = -1;
    gint64 t1 = g_get_monotonic_time ();
    Clip *rc = &b.clips[ref_index];
    ThTruthMeasures m = { 0 };
    gboolean use_rest;

    for (guint i = 0; i < b.n_clips; i++) {
      Clip *c = &b.clips[i];
      if (!c->ok)
        continue;
      offset[i] = u;
      memcpy (tex + u * b.texture_dim, c->texture,
              sizeof (float) * b.texture_dim * c->n_frames);
      u += c->n_frames;
    }
    pca = th_pca_fit (tex, n_units, b.texture_dim, variance, 0, (guint) jobs, &error);
    if (pca == NULL) {
      g_printerr ("th-build-db: PCA: %s\n", error->message);
      g_free (tex);
      g_free (offset);
      g_free (seq);
      status = 1;
      goto done;
    }
    groups[0] = pca->n_components;
    groups[1] = 3; /* opening, width, inner area */
    groups[2] = 1; /* teeth area */
    dim = groups[0] + groups[1] + groups[2];
    features = g_new (float, (gsize) n_units * dim);
    for (gsize v = 0; v < n_units; v++) {
      float *f = features + v * dim;
      th_pca_project (pca, tex + v * b.texture_dim, f);
    }
    g_free (tex);
    for (guint i = 0; i < b.n_clips; i++) {
      Clip *c = &b.clips[i];
      if (!c->ok)
        continue;
      for (guint f = 0; f < c->n_frames; f++) {
        float *x = features + (offset[i] + f) * dim + groups[0];
        const float *g = c->geometry + 4 * f;
        x[0] = g[TH_DB_GEOMETRY_OPENING];
        x[1] = g[TH_DB_GEOMETRY_WIDTH];
        x[2] = g[TH_DB_GEOMETRY_INNER_AREA];
        x[3] = g[TH_DB_GEOMETRY_TEETH_AREA];
      }
    }

    /* k_d from the selectable units' discrimination (docs/unit-selection.md) */
    table = th_unit_table_new (3, groups);
    for (guint i = 0, s = 0; i < b.n_clips; i++) {
      Clip *c = &b.clips[i];
      if (!c->ok || c->held_out)
        continue;
      for (guint f = 0; f < c->n_frames; f++)
        th_unit_table_add (table, s, f, (ThPhoneme) c->phonemes[f],
                           features + (offset[i] + f) * dim, NULL);
      s++;
    }
    if (th_unit_table_size (table) == 0 || !th_unit_table_finish (table, &error)) {
      g_printerr ("th-build-db: %s\n", error ? error->message : "every clip is held out");
      g_free (features);
      g_free (offset);
      g_free (seq);
      status = 1;
      goto done;
    }
    th_unit_table_discrimination_weights (table, k);
    pca_s = (g_get_monotonic_time () - t1) / 1e6;

    t1 = g_get_monotonic_time ();
    writer = th_db_writer_new ((guint) rc->fps_n, (guint) rc->fps_d, b.mouth_w, b.mouth_h, 3,
                               groups);
    th_db_writer_set_feature_weights (writer, k);
    for (guint i = 0; i < b.n_clips; i++)
      if (b.clips[i].ok)
        seq[i] = th_db_writer_add_sequence (writer, b.clips[i].id, b.clips[i].held_out);
    aw = g_new0 (AddWork, jobs);
    aw_threads = g_new0 (GThread *, jobs);
    for (int j = 0; j < jobs; j++) {
      aw[j] = (AddWork) { writer, b.clips, b.n_clips, seq, features, offset, dim,
                          (gsize) b.mouth_w * b.mouth_h * 3, (guint) j, (guint) jobs, NULL };
      aw_threads[j] = g_thread_new ("th-db-add", add_worker, &aw[j]);
    }
    for (int j = 0; j < jobs; j++)
      g_thread_join (aw_threads[j]);
    for (int j = 0; j < jobs; j++)
      if (aw[j].error != NULL) {
        if (status == 0)
          g_printerr ("th-build-db: %s\n", aw[j].error);
        status = 1;
        g_free (aw[j].error);
      }
    g_free (aw);
    g_free (aw_threads);
    /* the background track: --background's clips; else the longest silent run with
     * the mouth closed (the take's own speech never shows behind the composited
     * mouth); else, when no run is long enough, the reference clip */
    use_rest = !b.background_given && b.rest.n >= MIN_REST_FRAMES &&
               b.rest.clip < b.n_clips && b.clips[b.rest.clip].ok;
    if (use_rest) {
      Clip *c = &b.clips[b.rest.clip];
      for (guint f = 0; f < b.rest.n && status == 0; f++)
        if (!th_db_writer_add_background_frame (writer, c->width, c->height,
                                                b.rest.frames + (gsize) f * c->width * c->height * 3,
                                                b.rest.placements + 6 * f, &error)) {
          g_printerr ("th-build-db: background %s: %s\n", c->id, error->message);
          status = 1;
        } else {
          n_bg++;
        }
    }
    for (guint i = 0; i < b.n_clips && status == 0 && !use_rest; i++) {
      Clip *c = &b.clips[i];
      if (!c->ok || !c->background || c->frames == NULL)
        continue;
      for (guint f = 0; f < c->n_frames && status == 0; f++)
        if (!th_db_writer_add_background_frame (writer, c->width, c->height,
                                                c->frames + (gsize) f * c->width * c->height * 3,
                                                c->placements + 6 * f, &error)) {
          g_printerr ("th-build-db: background %s: %s\n", c->id, error->message);
          status = 1;
        } else {
          n_bg++;
        }
    }
    /* SIGINT/SIGTERM while writing leave neither the output nor its temporary */
    th_atomic_file_cleanup_on_signals ();
    if (status == 0 && !th_db_writer_write (writer, out, &error)) {
      g_printerr ("th-build-db: %s\n", error->message);
      status = 1;
    }
    write_s = (g_get_monotonic_time () - t1) / 1e6;
    if (status == 0) {
      ThDb *db;
      t_load = g_get_monotonic_time ();
      db = th_db_open (out, &error);
      if (db == NULL) {
        g_printerr ("th-build-db: the written database does not open: %s\n", error->message);
        status = 1;
      } else {
        load_ms = (g_get_monotonic_time () - t_load) / 1e3;
        db_size = th_db_file_size (db);
        th_db_unref (db);
      }
    }

    /* the summary */
    wall_s = (g_get_monotonic_time () - t_start) / 1e6;
    g_print ("clips: %u ok, %u failed (of %u)\n", n_ok, b.n_clips - n_ok, b.n_clips);
    for (guint i = 0; i < b.n_clips; i++)
      if (!b.clips[i].ok)
        g_print ("  failed %s: %s\n", b.clips[i].id, b.clips[i].error);
    {
      guint n_held = 0, lost = 0;
      for (guint i = 0; i < b.n_clips; i++)
        if (b.clips[i].ok) {
          n_held += b.clips[i].held_out;
          lost += b.clips[i].lost;
        }
      if (b.n_proportional > 0)
        g_print ("alignment: th-align could not refine the words of %d clips: their "
                 "phonemes are spread over the word intervals\n", b.n_proportional);
      g_print ("units: %u (%u sequences, %u held out), %u background frames, "
               "%u frames with failed registration\n",
               n_units, n_ok, n_held, n_bg, lost);
    }
    {
      ThClosure cl = { 0 };
      double scale = 0;
      guint lm_fail = 0;
      g_autofree char *fail_s = NULL;
      for (guint i = 0; i < b.n_clips; i++)
        if (b.clips[i].ok) {
          th_analysis_bilabial_closure (b.clips[i].phonemes,
                                        b.clips[i].geometry + TH_DB_GEOMETRY_OPENING,
                                        TH_ANALYSIS_N_GEOMETRY, b.clips[i].n_frames,
                                        CLOSED_FRACTION, &cl);
          scale += b.clips[i].scale / n_ok;
          lm_fail += b.clips[i].landmark_failures;
        }
      (void) fail_s;
      if (use_rest)
        g_print ("background: %s frames %u-%u (%u frames: silent, mouth closed)\n",
                 b.clips[b.rest.clip].id, b.rest.first, b.rest.first + b.rest.n - 1, b.rest.n);
      else if (!b.background_given)
        g_print ("background: %s, all frames (no silent run with the mouth closed of %d "
                 "frames or more)\n", rc->id, MIN_REST_FRAMES);
      g_print ("lips: %s%s; /p b m/ closed on %u of %u interior frames (%.1f%%; closed = "
               "at most %.0f%% of the clip's opening range)\n",
               b.shape_model ? "width from the 68-point landmarks, opening from the mouth image"
                             : "mouth image (darkness threshold)",
               lm_fail ? (fail_s = g_strdup_printf (" (%u frames on the image: landmarks "
                                                    "failed)", lm_fail)) : "",
               cl.closed, cl.frames, cl.frames ? 100.0 * cl.closed / cl.frames : 0,
               100 * CLOSED_FRACTION);
      {
        static const char *const names[] = { "inner-lip gap", "outer-lip height",
                                              "their mean", "mouth image" };
        GString *line = g_string_new ("closure by opening:");
        for (int kind = 0; kind < TH_ANALYSIS_N_OPENINGS; kind++) {
          ThClosure ck = { 0 };
          for (guint i = 0; i < b.n_clips; i++)
            if (b.clips[i].ok)
              th_analysis_bilabial_closure (b.clips[i].phonemes, b.clips[i].openings + kind,
                                            TH_ANALYSIS_N_OPENINGS, b.clips[i].n_frames,
                                            CLOSED_FRACTION, &ck);
          g_string_append_printf (line, "%s %s %.1f%%", kind ? "," : "", names[kind],
                                  ck.frames ? 100.0 * ck.closed / ck.frames : 0);
        }
        g_print ("%s\n", line->str);
        g_string_free (line, TRUE);
      }
      g_print ("mouth scale: %.3f recording pixels per mouth-image pixel\n", scale);
    }
    g_print ("mouth images: %ux%u; texture PCA on %u values (luma /%d): %u components keep "
             "%.1f%% of the variance\n",
             b.mouth_w, b.mouth_h, b.texture_dim, texture_factor, pca->n_components,
             100 * pca->kept);
    g_print ("feature weights k_d: texture %.4g, geometry (opening, width, inner area) %.4g, "
             "teeth %.4g\n", k[0], k[1], k[2]);
    if (status == 0)
      g_print ("database: %s, %.1f MB, %.0f bytes/unit, opens in %.1f ms\n", out,
               db_size / 1e6, n_units ? (double) db_size / n_units : 0, load_ms);
    {
      double align_s = 0, video_s = 0;
      for (guint i = 0; i < b.n_clips; i++)
        if (b.clips[i].ok) {
          align_s += b.clips[i].align_s;
          video_s += b.clips[i].video_s;
        }
      g_print ("time: analysis %.1f s (%.0f frames/s on %d threads; per thread: audio + "
               "alignment %.1f s, video + tracking + features %.1f s), PCA + k_d %.1f s, "
               "writing %.1f s, wall %.1f s: %.0f frames/s overall\n",
               analysis_s, n_units / analysis_s, jobs, align_s / jobs, video_s / jobs, pca_s,
               write_s, wall_s, n_units / wall_s);
    }

    {
      float refp[6];
      th_mouth_reference_placement (b.ref, refp);
      for (guint i = 0; i < b.n_clips; i++)
        if (b.clips[i].ok)
          th_truth_measure_clip (&rc->t, refp, &b.clips[i].t, b.clips[i].placements,
                                 b.clips[i].geometry + TH_DB_GEOMETRY_OPENING,
                                 TH_ANALYSIS_N_GEOMETRY, b.clips[i].n_frames, &m);
    }
    if (m.n_err > 0) {
      double *e = (double *) m.err_all->data;
      g_print ("truth: mouth placement error mean %.3f px, 95%% %.3f px, max %.3f px over "
               "%u frames; opening correlation %.3f\n",
               m.err_sum / m.n_err, th_align_quantile (e, m.err_all->len, 0.95), m.err_max,
               m.n_err, th_pearson ((double *) m.est->data, (double *) m.truth->data, m.est->len));
    }
    th_truth_measures_clear (&m);
    g_free (features);
    g_free (offset);
    g_free (seq);
  }

done:
  th_pca_free (pca);
  g_free (b.rest.frames);
  g_free (b.rest.placements);
  th_mouth_reference_unref (b.ref);
  for (guint i = 0; i < b.n_clips; i++)
    clip_clear (&b.clips[i]);
  g_free (b.clips);
  g_mutex_clear (&b.lock);
  g_cond_clear (&b.done_cond);
  return status;
}
