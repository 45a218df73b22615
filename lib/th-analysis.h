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

typedef struct _ThLandmarker ThLandmarker;

/* One clip, frame after frame: the head motion against the reference (ECC), the
 * normalized mouth image, its texture vector, the geometry and the placement. With
 * a landmarker, the lip geometry (opening, width, inner area) comes from the 68
 * points, predicted in the reference frame's landmark face box carried by the
 * head motion; the teeth area, and everything without one, from the image
 * (th_mouth_geometry_measure). The opening is the mean of the inner-lip gap and
 * the outer-lip height above the closed lips' (LIP_THICKNESS): on GRID's 40 px
 * mouths dlib's inner-lip points stay 2-2.5 px apart on a /b/ (1.2 at rest, 9 on
 * an open vowel) while the outer contour returns to its rest height. One per
 * thread. */
typedef struct _ThClipAnalysis ThClipAnalysis;

/* REF_FACE: the landmark face box in the reference frame (NULL without LM);
 * LIP_THICKNESS: the outer-lip height of the closed mouth, frame pixels (the
 * reference frame's outer-lip height less its inner-lip gap). */
ThClipAnalysis *th_clip_analysis_new (ThMouthReference *ref, ThLandmarker *lm,
                                      const ThRect *ref_face, float lip_thickness,
                                      guint texture_factor);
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
  float scale;               /* mean frame pixels per mouth-image pixel */
} ThClipResult;

/* Hands over what the frames gave (the caller frees the arrays with
 * th_clip_result_clear); the analysis is then empty. */
void th_clip_analysis_finish (ThClipAnalysis *a, ThClipResult *out);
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

G_END_DECLS
