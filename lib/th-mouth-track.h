/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mouth-track.h: finding the face and mouth of a speaker, compensating head
 * motion and cutting out normalized mouth images (a C API over OpenCV).
 *
 * Images are RGB, 3 bytes a pixel, rows top-down without padding. Coordinates
 * are those of the speaker database (th-db.h): pixel (i, j) covers [i, i+1) x
 * [j, j+1), so its centre is (i + 0.5, j + 0.5); a ThRect (x, y, w, h) covers
 * [x, x+w) x [y, y+h).
 *
 * Built only with OpenCV (meson option 'opencv'); th_mouth_track_dep in lib/meson.build.
 *
 * The analysis works against one reference frame of the speaker (a ThMouthReference,
 * immutable and shared between threads): the face outside the mouth in the
 * reference frame is the template that every frame is registered to (ECC,
 * cv::findTransformECC, on a mask that leaves out the mouth, the jaw and the chin),
 * and the normalized mouth image is a fixed-size window of the reference frame
 * around the mouth. The placement of a frame, a 2x3 affine
 *
 *     px = p[0] u + p[1] v + p[2],   py = p[3] u + p[4] v + p[5]
 *
 * maps mouth-image pixels (u, v) into that frame: it is the inverse of the
 * normalization, and what a compositor needs to paste a mouth image back.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_MOUTH_TRACK_ERROR (th_mouth_track_error_quark ())
GQuark th_mouth_track_error_quark (void);

typedef enum {
  TH_MOUTH_TRACK_ERROR_NO_FACE,   /* no face found in the frame */
  TH_MOUTH_TRACK_ERROR_CASCADE,   /* the Haar cascade files cannot be loaded */
  TH_MOUTH_TRACK_ERROR_INVALID,   /* a region outside the image, a bad size */
  TH_MOUTH_TRACK_ERROR_LOST,      /* registration failed on a frame */
  TH_MOUTH_TRACK_ERROR_MODEL,     /* the landmark model file cannot be loaded */
} ThMouthTrackError;

typedef struct {
  float x, y, w, h;  /* top left corner and size, pixels */
} ThRect;

/* Motion model of the head in the image. */
typedef enum {
  TH_MOTION_TRANSLATION,  /* 2 parameters */
  TH_MOTION_EUCLIDEAN,    /* rotation + translation, 3 */
  TH_MOTION_AFFINE,       /* 6: also scale (head towards the camera) and shear */
} ThMotionModel;

typedef struct {
  guint mouth_width, mouth_height;  /* the normalized mouth image, pixels */
  /* size of the normalized window in the reference frame, relative to the mouth
   * (lips) width: 1.6 = the window is 1.6 mouth widths wide */
  float window_scale;
  ThMotionModel model;
  guint pyramid_levels;             /* ECC coarse-to-fine levels on the first frame */
  guint max_iterations;             /* ECC iterations per level */
  double epsilon;                   /* ECC convergence */
  /* The registered region: face rows from this fraction of the face height down
   * to just above the mouth. 0.52 (the default) keeps the nose and cheeks and
   * leaves out eyes, brows and hair line, which move on their own or carry
   * little texture; 0 registers the whole upper face. */
  float register_from;
} ThMouthTrackParams;

/* 64x48 mouth images, window 1.6 mouth widths, Euclidean motion (on the synthetic
 * speaker 1.15 px mean placement error against 1.97 px of affine: the smooth face
 * does not pin down scale and shear), 3 levels. */
void th_mouth_track_params_init (ThMouthTrackParams *params);

/* The directory of OpenCV's Haar cascades: $TH_HAARCASCADES_DIR, else the first of
 * /usr/share/opencv4/haarcascades and /usr/share/opencv/haarcascades that exists. */
const char *th_mouth_cascade_dir (void);

/* Finds the largest frontal face (Haar cascade, haarcascade_frontalface_default
 * then _alt2) and the mouth in it: placed by the proportions of a frontal face,
 * then moved onto the darkest horizontal band (the lip line) of the lower face.
 * CASCADE_DIR NULL = th_mouth_cascade_dir (). MOUTH may be NULL. Thread-safe. */
gboolean th_mouth_find_face (const guint8 *rgb, guint width, guint height,
                             const char *cascade_dir, ThRect *face, ThRect *mouth,
                             GError **error);

/* The face region that a mouth (lips) box implies, for when only the mouth is known
 * (a --mouth-roi override, a synthetic recording's hint). Clipped to the image. */
void th_mouth_face_from_mouth (const ThRect *mouth, guint width, guint height, ThRect *face);

typedef struct _ThMouthReference ThMouthReference;

/* The reference of a speaker: frame RGB (WIDTH x HEIGHT, copied), the FACE region
 * whose rigid part is registered and the MOUTH (lips) box; PARAMS NULL = defaults.
 * The normalized window is centred on the mouth box with the mouth image's aspect. */
ThMouthReference *th_mouth_reference_new (const ThMouthTrackParams *params,
                                          const guint8 *rgb, guint width, guint height,
                                          const ThRect *face, const ThRect *mouth,
                                          GError **error);
ThMouthReference *th_mouth_reference_ref (ThMouthReference *ref);
void th_mouth_reference_unref (ThMouthReference *ref);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThMouthReference, th_mouth_reference_unref)

const ThMouthTrackParams *th_mouth_reference_params (const ThMouthReference *ref);
/* The placement of the reference frame itself (normalized window -> reference). */
void th_mouth_reference_placement (const ThMouthReference *ref, float placement[6]);
void th_mouth_reference_face (const ThMouthReference *ref, ThRect *face);
void th_mouth_reference_mouth (const ThMouthReference *ref, ThRect *mouth);

/* Registers frames of one recording against a reference, frame after frame: each
 * frame starts from the previous one's motion. One tracker per thread. */
typedef struct _ThMouthTracker ThMouthTracker;

ThMouthTracker *th_mouth_tracker_new (ThMouthReference *ref);
void th_mouth_tracker_free (ThMouthTracker *tracker);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThMouthTracker, th_mouth_tracker_free)

/* Starts a recording: its first frame is searched coarse to fine from the motion
 * that moves the reference face box onto FACE (NULL = no motion). */
void th_mouth_tracker_start (ThMouthTracker *tracker, const ThRect *face);

/* Registers one frame (WIDTH x HEIGHT as the reference): writes the reference ->
 * frame motion into MOTION (may be NULL), the placement into PLACEMENT and the
 * normalized mouth image (mouth_width x mouth_height RGB) into MOUTH_RGB (may be
 * NULL). *SCORE (may be NULL) gets the ECC correlation in [-1, 1]. A frame where
 * ECC does not converge keeps the previous motion and fails with
 * TH_MOUTH_TRACK_ERROR_LOST (the outputs are still written). */
gboolean th_mouth_tracker_process (ThMouthTracker *tracker, const guint8 *rgb,
                                   guint width, guint height, float motion[6],
                                   float placement[6], guint8 *mouth_rgb, double *score,
                                   GError **error);

/* Cuts the OUT_W x OUT_H image at PLACEMENT (mouth image -> frame) out of RGB
 * (bicubic, so a mouth stored at the recording's scale keeps its sharpness: the
 * one resampling between recording and database; pixels outside the frame
 * replicate the border). */
gboolean th_mouth_extract (const guint8 *rgb, guint width, guint height,
                           const float placement[6], guint out_w, guint out_h,
                           guint8 *out, GError **error);

/* C = A o B for 2x3 affines (apply B first); and the inverse of A. */
void th_affine_compose (const float a[6], const float b[6], float c[6]);
gboolean th_affine_invert (const float a[6], float inv[6]);
void th_affine_apply (const float a[6], float x, float y, float *px, float *py);

G_END_DECLS
