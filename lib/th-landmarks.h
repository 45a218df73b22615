/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-landmarks.h: 68 facial landmarks (dlib's shape predictor, iBUG 300-W
 * markup) and the lip geometry measured on them.
 *
 * Points 0-16 jaw, 17-26 brows, 27-35 nose, 36-47 eyes, 48-59 outer lip
 * (48 and 54 the corners), 60-67 inner lip (60 and 64 the inner corners, 61-63
 * upper, 65-67 lower: 61-67, 62-66, 63-65 face each other).
 *
 * Built only with dlib and OpenCV (th_mouth_track_dep in lib/meson.build,
 * have_landmarks). Coordinates as in th-mouth-track.h: pixel i covers [i, i+1).
 */
#pragma once

#include <glib.h>

#include "th-mouth-track.h"   /* ThRect */

G_BEGIN_DECLS

#define TH_LANDMARKS_N 68

typedef struct {
  /* iBUG 300-W order, image pixel coordinates (pixel i covers [i, i+1)) */
  float x[TH_LANDMARKS_N], y[TH_LANDMARKS_N];
  /* the face box the shape was predicted in: the detector's, or the one fitted to
   * the points (the box to hint the next frame with) */
  ThRect face;
} ThLandmarks;

/* $TH_DLIB_SHAPE_MODEL, else /usr/share/dlib/shape_predictor_68_face_landmarks.dat
 * (Debian: libdlib-data). */
const char *th_landmarks_default_model (void);

/* A face detector (dlib's HOG frontal face detector) and the shape model. The
 * model (100 MB) is loaded once per process and path and shared; a ThLandmarker
 * is NOT shareable between threads: one per thread. */
typedef struct _ThLandmarker ThLandmarker;

/* MODEL_PATH NULL = th_landmarks_default_model (). A missing or unreadable model is
 * an error (TH_MOUTH_TRACK_ERROR_MODEL) naming the file and how to install it. */
ThLandmarker *th_landmarker_new (const char *model_path, GError **error);
void th_landmarker_free (ThLandmarker *lm);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThLandmarker, th_landmarker_free)

/* RGB, 3 bytes/pixel, top-down rows, no padding. FACE_HINT: a face box (e.g. the
 * previous frame's OUT->face) used instead of detection; NULL = detect the largest
 * frontal face (HOG; an image under 480 rows is upsampled once first:
 * the detector's window is 80 px and GRID's faces are about that). No face: FALSE with TH_MOUTH_TRACK_ERROR_NO_FACE. */
gboolean th_landmarker_detect (ThLandmarker *lm, const guint8 *rgb, guint width, guint height,
                               const ThRect *face_hint, ThLandmarks *out, GError **error);

typedef struct {
  float inner_gap;   /* mean inner-lip distance of 61-67, 62-66, 63-65, pixels */
  float outer_gap;   /* mean outer-lip distance of 50-58, 51-57, 52-56, pixels */
  float width;       /* corner distance 48-54, pixels */
  float inner_area;  /* area of the inner-lip polygon 60-67, square pixels */
  float center_x, center_y;  /* the lip line's centre: mean of 48, 54, 60, 64 */
  float angle;       /* the lip line's angle (corners 48 -> 54), radians, y down */
} ThLipGeometry;

/* From points 48-67. */
void th_lip_geometry (const ThLandmarks *lm, ThLipGeometry *geo);

/* The box of the outer lip (points 48-59): the pixels that cover them, so its
 * centre is the points' centre (a mouth box for th_mouth_reference_new). */
void th_landmarks_lip_box (const ThLandmarks *lm, ThRect *mouth);

G_END_DECLS
