/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-build.h: the analysis run over a recordings folder, the steps of
 * th-build-db in the order it takes them (docs/analysis.md):
 *
 *   th_analysis_build_new             the clips of a ThRecordings
 *   th_analysis_build_find_reference  the reference frame: face, mouth, mouth image size
 *   th_analysis_build_run             per clip on threads: phoneme timing, tracking,
 *                                     features, its silent closed run offered to the
 *                                     background track
 *   th_analysis_build_merge           clips of another frame rate drop, --held-out N
 *   th_analysis_build_features        texture PCA, feature vectors, weights k_d
 *   th_analysis_build_fill_writer     units and the background track into a ThDbWriter
 *
 * Plain C: the recordings are decoded by the caller through ThAnalysisMedia
 * (th-build-db hands in tools/th-media-audio.c and th-media-video.c), so lib/
 * never links GStreamer. Options, progress and the report are the tool's.
 */
#pragma once

#include <glib.h>

#include "th-align.h"
#include "th-analysis.h"
#include "th-db.h"
#include "th-mouth-features.h"
#include "th-mouth-track.h"
#include "th-recordings.h"
#include "th-timing.h"

G_BEGIN_DECLS

/* The rate the audio is decoded at for the alignment. */
#define TH_ANALYSIS_AUDIO_RATE 16000
/* A clip whose registration fails on more frames than this fraction is dropped. */
#define TH_ANALYSIS_MAX_LOST_FRACTION 0.2
/* A mouth is closed at or below this fraction of its clip's opening range (as
 * th-avcheck measures an output). */
#define TH_ANALYSIS_CLOSED_FRACTION 0.15f
/* A rest run shorter than this (0.32 s at 25 frames/s) is no background track:
 * then the reference clip is, as without landmarks. */
#define TH_ANALYSIS_MIN_REST_FRAMES 8

/* ---- decoding, the caller's ------------------------------------------------ */

typedef struct {
  guint width, height;   /* pixels */
  int fps_n, fps_d;      /* from the stream; 0/1 when unknown */
} ThAnalysisFrameInfo;

/* One decoded frame: RGB, rows top-down without padding, valid during the call
 * only. FALSE (setting ERROR) stops decoding. */
typedef gboolean (*ThAnalysisFrameFunc) (const ThAnalysisFrameInfo *info, guint index,
                                         const guint8 *rgb, gpointer user_data,
                                         GError **error);

/* Both are called from several threads at once, each on its own file. */
typedef struct {
  /* PATH's audio, mono float at RATE Hz, into *SAMPLES (g_free). */
  gboolean (*decode_audio) (gpointer media, const char *path, guint rate, float **samples,
                            gsize *n_samples, GError **error);
  /* PATH's frames in order into FUNC; on success INFO and *N_FRAMES (either may be
   * NULL). A stream without a frame rate or without frames is an error. */
  gboolean (*foreach_frame) (gpointer media, const char *path, ThAnalysisFrameFunc func,
                             gpointer user_data, ThAnalysisFrameInfo *info, guint *n_frames,
                             GError **error);
} ThAnalysisMedia;

/* ---- options ----------------------------------------------------------------- */

typedef struct {
  /* the motion model and window; mouth_width/height only with SIZE_GIVEN */
  ThMouthTrackParams track;
  gboolean size_given;       /* else the mouth image follows the recording's scale */
  double window_aspect;      /* the window's height over its width (0.75) */
  gboolean have_roi;
  ThRect roi;                /* the lips' box in the reference frame */
  const char *shape_model;   /* dlib model: landmarks on; NULL: image geometry only */
  guint texture_factor;      /* the PCA's texture vector: luma box-filtered by this */
  double variance;           /* the fraction of the texture variance the PCA keeps */
  gboolean background_given; /* --background: clips marked background are the track */
  /* Gaussian of this many frames over each clip's placements before the mouths are
   * cut out (th_analysis_smooth_placements); 0: the registration's own */
  float placement_smoothing;
} ThAnalysisOptions;

/* Placements smoothed over this many frames by default: the mouth no longer
 * jitters against the face (docs/realism.md: on GRID s1 the motion cue fell from
 * +4.4 to +1.8 SDs, the jerk from +1.6 to +1.1, closures stayed at 100%). */
#define TH_ANALYSIS_DEFAULT_SMOOTHING 2.f

/* th-build-db's defaults: euclidean motion, the 1.6 x 1.2 window at the recording's
 * scale, landmarks off (set SHAPE_MODEL), texture factor 2, 90% of the variance,
 * placements smoothed over TH_ANALYSIS_DEFAULT_SMOOTHING frames. */
void th_analysis_options_init (ThAnalysisOptions *opts);

/* ---- the clips --------------------------------------------------------------- */

typedef struct {
  /* input (from the ThRecording; HELD_OUT and BACKGROUND the caller may set
   * before th_analysis_build_run) */
  char *id;
  char *video;               /* path or NULL */
  char *align;               /* path or NULL */
  char *truth_path;          /* path or NULL */
  char *transcript;          /* NULL: none */
  gboolean held_out;
  gboolean background;       /* its frames are kept (the background track) */

  /* results: OK, else ERROR says why */
  gboolean ok;
  char *error;
  guint n_frames;
  int fps_n, fps_d;
  guint width, height;       /* of the frames */
  guint8 *phonemes;          /* n_frames */
  guint8 *mouths;            /* n_frames x mouth image (RGB) */
  float *texture;            /* n_frames x texture dim */
  float *geometry;           /* n_frames x TH_ANALYSIS_N_GEOMETRY */
  float *placements;         /* n_frames x 6 */
  float *outlines;           /* n_frames x TH_OUTLINE_N_VALUES (th-outline.h) */
  float *openings;           /* n_frames x TH_ANALYSIS_N_OPENINGS */
  float *lip_cheek_ratio;    /* n_frames (ThClipResult's), NaN without landmarks */
  guint8 *frames;            /* background clips: the frames (RGB) */
  guint lost, landmark_failures;
  float scale;               /* frame pixels per mouth-image pixel */
  double seconds, align_s, video_s;  /* wall time: all, audio + alignment, the rest */
  ThSynthTruth truth;        /* the synthetic speaker's, when truth_path is there */
  ThTiming *timing;          /* the phoneme timing used */
} ThAnalysisClip;

/* The background track cut from a clip's silent, closed frames. */
typedef struct {
  guint clip;                /* index, G_MAXUINT: none */
  guint first, n;            /* frames of that clip */
  guint8 *frames;            /* n frames, RGB */
  float *placements;         /* n x 6 */
  float *outlines;           /* n x TH_OUTLINE_N_VALUES */
  /* its detail (the lips' over the cheeks' sharpness with landmarks, else
   * th_analysis_skin_detail; median over the run) and the speaker's typical one
   * (the median over the clips) */
  float detail, typical_detail;
} ThAnalysisRestRun;

/* The Laplacian variance of the luma of an MW x MH RGB mouth image outside the
 * ellipse inscribed in it: the skin around the lips, how sharp the take is. */
float th_analysis_skin_detail (const guint8 *rgb, guint mw, guint mh);

typedef struct _ThAnalysisBuildPrivate ThAnalysisBuildPrivate;

/* The fields are the steps' results, to be read by the caller after the step
 * that fills them. */
typedef struct {
  ThAnalysisOptions opts;
  ThAnalysisClip *clips;
  guint n_clips;

  /* th_analysis_build_find_reference */
  ThMouthReference *ref;
  guint ref_index;           /* G_MAXUINT: none yet */
  ThRect ref_face, ref_mouth; /* the registered face region and the lips' box */
  const char *ref_how;       /* where the mouth came from ("landmarks", ...) */
  guint mouth_w, mouth_h, texture_dim;

  /* th_analysis_build_run */
  gint n_proportional;       /* clips whose words th-align could not refine */
  ThAnalysisRestRun rest;    /* th_analysis_build_choose_background's */

  /* th_analysis_build_merge */
  guint n_ok, n_units;

  /* th_analysis_build_features */
  ThPca *pca;
  guint groups[3];           /* texture components | opening, width, inner area | teeth */
  guint dim;                 /* features per unit */
  float *features;           /* n_units x dim, merged clips in order */
  gsize *unit_offset;        /* per clip: its first unit in FEATURES */
  float k[3];                /* feature weights k_d */

  /* th_analysis_build_fill_writer */
  gboolean use_rest;         /* the background track is REST (else background clips) */
  guint n_background;        /* background frames written */

  ThAnalysisBuildPrivate *priv;
} ThAnalysisBuild;

/* The clips of RECORDINGS in order; MEDIA and MEDIA_DATA decode them. */
ThAnalysisBuild *th_analysis_build_new (const ThAnalysisOptions *opts,
                                        const ThAnalysisMedia *media, gpointer media_data,
                                        const ThRecordings *recordings);
void th_analysis_build_free (ThAnalysisBuild *b);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThAnalysisBuild, th_analysis_build_free)

/* The reference frame: the first frame of the first background clip, else of the
 * first clip that gives one (with video and transcript). Its face and mouth come
 * from the ROI, the synthetic truth's hint, the landmarks (LM, the lips' box; the
 * landmark face box is kept, every frame's points are predicted in it) or the
 * Haar cascade; the mouth image size from the mouth unless SIZE_GIVEN. Each
 * candidate that fails appends "no reference in ID: why" to FAILURES (may be
 * NULL). Without background clips (BACKGROUND_GIVEN unset) the reference clip keeps
 * its frames: the background track when no rest run is found. */
gboolean th_analysis_build_find_reference (ThAnalysisBuild *b, ThLandmarker *lm,
                                           GPtrArray *failures, GError **error);

/* Called in the thread of th_analysis_build_run at least every half second and
 * when a clip is done, with the run's lock held (the workers wait: keep it short). */
typedef void (*ThAnalysisProgressFunc) (const ThAnalysisBuild *b, guint n_done,
                                        guint frames_done, gpointer user_data);

/* Analyses every clip on JOBS threads (each with its own landmarker); a clip that
 * fails keeps its ERROR and the others go on. Then, without --background, the
 * background track's run (th_analysis_build_choose_background). FALSE only when
 * that run's frames cannot be decoded again. */
gboolean th_analysis_build_run (ThAnalysisBuild *b, guint jobs, ThAnalysisProgressFunc progress,
                                gpointer user_data, GError **error);

/* REST from the silent, closed runs the clips offered: of those at least 0.6 as
 * long as the longest, the one whose detail (its lips' sharpness over its
 * cheeks' beside the mouth where the landmarks found them, as the realism
 * measure compares them; else the skin around the lips in the mouth images) is
 * nearest the speaker's typical take (the median over the
 * clips; within 10% counts as nearest), so that neither a soft nor an unusually
 * sharp take frames every mouth (the mouths come from all of them);
 * then the longer, then the earlier clip. Its frames are decoded again. No
 * candidate: REST stays empty (TRUE). */
gboolean th_analysis_build_choose_background (ThAnalysisBuild *b, GError **error);

/* Clips of another frame rate than the reference's fail; N_OK and N_UNITS count
 * the others; HELD_OUT_N > 0 holds out that many of them, evenly spread. */
void th_analysis_build_merge (ThAnalysisBuild *b, guint held_out_n);

/* The texture PCA (on JOBS threads) over every merged frame, the feature vectors
 * and k_d from the selectable units' discrimination (docs/unit-selection.md).
 * Call when N_OK > 0 (again after another merge). Errors: the PCA's, every clip
 * held out (TH_UNITS_ERROR_EMPTY). */
gboolean th_analysis_build_features (ThAnalysisBuild *b, guint jobs, GError **error);

/* A writer for the database: the reference clip's frame rate, the mouth image
 * size, the feature groups and k_d. */
ThDbWriter *th_analysis_build_new_writer (const ThAnalysisBuild *b);

/* Every merged clip as a sequence of units (on JOBS threads), then the background
 * track: --background's clips; else the chosen silent run with the mouth closed
 * (th_analysis_build_choose_background: the take's own speech never shows behind
 * the composited mouth); else, when no run is long enough, the reference clip. */
gboolean th_analysis_build_fill_writer (ThAnalysisBuild *b, ThDbWriter *writer, guint jobs,
                                        GError **error);

/* ---- steps of one clip (th-analysis-timing.c) ---------------------------------- */

/* A clip's phoneme timing: ALIGN_PATH's phonemes (TextGrid, HTK, JSON) as they are;
 * its words (GRID) or none: the transcript aligned to SAMPLES by th-align. Words
 * th-align cannot refine have their espeak-ng phonemes spread over the word
 * intervals in espeak's proportions (*PROPORTIONAL set). */
ThTiming *th_analysis_clip_timing (const ThAlignOptions *align, const float *samples,
                                   gsize n_samples, guint rate, const char *transcript,
                                   const char *align_path, gboolean *proportional,
                                   GError **error);

/* The mouth image size at the recording's own scale (th-analysis-reference.c):
 * the window (P->window_scale mouth widths) maps onto about as many mouth-image
 * pixels; the width a multiple of 8 in 32..256, the height ASPECT of it. */
void th_analysis_mouth_size (const ThRect *mouth, double aspect, ThMouthTrackParams *p);

G_END_DECLS
