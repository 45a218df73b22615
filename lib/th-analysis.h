/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis.h: the steps of the analysis (th-build-db) that are not decoding or
 * writing: one clip's frames to mouth images, placements and geometry; the closed
 * mouth of a clip; the choice of the background track among non-speaking frames.
 *
 * Built with th-mouth-track (OpenCV); the landmark geometry where dlib is there
 * (TH_HAVE_LANDMARKS, th-landmarks.h).
 */
#pragma once

#include <glib.h>

#include "th-mouth-track.h"
#include "th-phoneme.h"

G_BEGIN_DECLS

/* Per-frame geometry values, in the order of TH_DB_GEOMETRY_* (th-db.h), mouth-image
 * pixels. */
#define TH_ANALYSIS_N_GEOMETRY 4

/* The candidate openings: the inner-lip gap, the outer-lip height above the closed
 * lips', their mean (landmarks), the mouth image's dark extent. */
typedef enum {
  TH_OPENING_INNER,
  TH_OPENING_OUTER,
  TH_OPENING_MEAN,
  TH_OPENING_IMAGE,
  TH_ANALYSIS_N_OPENINGS
} ThOpeningKind;

typedef struct _ThLandmarker ThLandmarker;

/* One clip, frame after frame: the head motion against the reference (ECC), the
 * normalized mouth image, its texture vector, the geometry and the placement. With
 * a landmarker, the 68 points are predicted in the reference frame's landmark face box carried by the
 * head motion; the teeth area, and everything without one, from the image
 * (th_mouth_geometry_measure). The frames are kept until th_clip_analysis_finish,
 * which smooths the clip's placements over time by PLACEMENT_SMOOTHING frames (0:
 * not; registration noise makes the cut-out mouths jitter against the face) and
 * only then cuts the mouths out and measures them. Stored: the width (lip corners) from the landmarks;
 * opening, inner and teeth area from the image, which measured closures best (the
 * candidates are in ThClipResult.openings; th-analysis-track.c has the figures).
 * One per thread. */
typedef struct _ThClipAnalysis ThClipAnalysis;

/* REF_FACE: the landmark face box in the reference frame (NULL without LM);
 * LIP_THICKNESS: the outer-lip height of the closed mouth, frame pixels (the
 * reference frame's outer-lip height less its inner-lip gap). */
ThClipAnalysis *th_clip_analysis_new (ThMouthReference *ref, ThLandmarker *lm,
                                      const ThRect *ref_face, float lip_thickness,
                                      guint texture_factor, float placement_smoothing);
void th_clip_analysis_free (ThClipAnalysis *a);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThClipAnalysis, th_clip_analysis_free)

/* The first frame starts from the motion that moves the reference face onto FACE
 * (NULL: none); call before the first frame. */
void th_clip_analysis_start (ThClipAnalysis *a, const ThRect *face);

/* One frame (the reference's size). A frame whose registration does not converge
 * keeps the previous motion and counts as lost; a frame whose landmarks fail keeps
 * the image geometry and counts in landmark_failures. Errors: a frame of another
 * size. */
gboolean th_clip_analysis_push (ThClipAnalysis *a, const guint8 *rgb, guint width,
                                guint height, GError **error);

typedef struct {
  guint n_frames;
  guint lost;                /* frames whose registration failed */
  guint landmark_failures;   /* frames measured on the image instead */
  guint8 *mouths;            /* n_frames x mouth image (RGB) */
  float *texture;            /* n_frames x texture dim */
  float *geometry;           /* n_frames x TH_ANALYSIS_N_GEOMETRY */
  float *placements;         /* n_frames x 6: mouth image -> frame */
  float *outlines;           /* n_frames x TH_OUTLINE_N_VALUES: the face's outline in
                              * the mouth image's coordinates (th-outline.h), NaN
                              * where the landmarks failed */
  /* n_frames x TH_ANALYSIS_N_OPENINGS: the openings the stored one is chosen from
   * (th-build-db compares their closures), mouth-image pixels */
  float *openings;
  /* n_frames: the lips' Laplacian variance over the cheeks' beside the mouth,
   * measured as the realism measures do (th_realism_measure_frame's
   * mouth_sharpness / cheek_sharpness), NaN where the landmarks failed: how
   * sharp the take's face is against its mouth */
  float *lip_cheek_ratio;
  float scale;               /* mean frame pixels per mouth-image pixel */
} ThClipResult;

/* Hands over what the frames gave (the caller frees the arrays with
 * th_clip_result_clear); the analysis is then empty. */
void th_clip_analysis_finish (ThClipAnalysis *a, ThClipResult *out);

/* PLACEMENTS (N x 6 affine maps) smoothed over time into OUT: each point of the
 * mouth image goes to the Gaussian-weighted (SIGMA frames) mean of where the
 * frames around put it, an element-wise mean of the maps, the weights
 * renormalized at the clip's ends. A constant or uniformly moving placement is
 * kept (away from the ends); frame-to-frame noise is averaged out. */
void th_analysis_smooth_placements (const float *placements, guint n, float sigma, float *out);
void th_clip_result_clear (ThClipResult *r);

/* ---- closed mouths -------------------------------------------------------- */

/* The opening at or below which a mouth of this clip is closed: lo + FRACTION
 * (hi - lo), lo the smallest opening, hi the 98th percentile (one mistracked frame
 * cannot stretch the range); as th-avcheck measures an output (0.15). */
float th_analysis_closed_threshold (const float *opening, guint n, float fraction);

typedef struct {
  guint frames;   /* interior /p b m/ frames (the first and last of a run of 3 or more
                   * leave out: they straddle the closing and opening movement) */
  guint closed;   /* of them at or below the clip's closed threshold */
} ThClosure;

/* Adds the /p b m/ frames of one clip (PHONEMES per frame, OPENING per frame,
 * stride STRIDE floats) to OUT. */
void th_analysis_bilabial_closure (const guint8 *phonemes, const float *opening, guint stride,
                                   guint n, float fraction, ThClosure *out);

/* ---- the background track ------------------------------------------------- */

/* The longest run of frames that are silent (PHONEMES TH_PH_SIL) and closed
 * (opening at or below the clip's threshold, FRACTION as above): *FIRST and the
 * length returned (0 when none). The background track is cut from such a run, so
 * the take's own speech never shows behind the composited mouth. */
guint th_analysis_rest_run (const guint8 *phonemes, const float *opening, guint stride,
                            guint n, float fraction, guint *first);

/* ---- the synthetic speaker's truth ------------------------------------------ */

/* truth/ID.json of th-record-synthetic: per frame the mouth plane's affine
 * (mouth-plane cm -> pixels) and the true lip gap; frame 0's outer lip box. */
typedef struct {
  gboolean have;
  guint n_frames;
  float (*affine)[6];     /* per frame: mouth-plane cm -> pixels */
  float *opening;         /* per frame: lip gap, cm */
  ThRect mouth0;          /* the first frame's outer lip box */
} ThSynthTruth;

gboolean th_synth_truth_read (const char *path, ThSynthTruth *t, GError **error);
void th_synth_truth_clear (ThSynthTruth *t);

/* Placement error (nine mouth-plane points, 5 x 2 cm, through the truth's affine and
 * the estimated placement, against the reference frame) and the opening beside the
 * true lip gap, gathered over clips. Zero-initialise; th_truth_measures_clear. */
typedef struct {
  double err_sum, err_max;
  guint n_err;
  GArray *err_all;        /* double, px */
  GArray *est, *truth;    /* double: measured opening, true lip gap */
} ThTruthMeasures;

/* REF: the reference clip's truth (frame 0 is the reference frame) and its
 * placement; T, PLACEMENTS (6 per frame) and OPENING (stride STRIDE): a clip. */
void th_truth_measure_clip (const ThSynthTruth *ref, const float ref_placement[6],
                            const ThSynthTruth *t, const float *placements, const float *opening,
                            guint stride, guint n_frames, ThTruthMeasures *m);
void th_truth_measures_clear (ThTruthMeasures *m);

G_END_DECLS
