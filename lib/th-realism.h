/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-realism.h: how real a talking-head video looks, measured on its frames (what
 * the viewer sees), against a real recording of the same sentence.
 *
 * Per frame, from the frame's RGB and its 68 facial landmarks (iBUG 300-W order,
 * th-landmarks.h; frame pixel coordinates):
 *
 *   opening          inner-lip gap: mean of the distances 61-67, 62-66, 63-65
 *   width            lip corner distance 48-54
 *   mouth_sharpness  variance of the Laplacian of the luma over the lip box (the
 *                    bounding box of points 48-59)
 *   cheek_sharpness  the same over two cheek boxes beside the mouth, outside any
 *                    compositing patch (TH_REALISM_CHEEK_*)
 *   seam             how much a ring of the lower face stands out: the radial
 *                    gradient energy on elliptical rings around the mouth (the shape
 *                    of mouthcompositor's mask, semi-axes in mouth widths) from 0.85
 *                    to 1.45, the largest ring's energy over the median ring's. A
 *                    pasted patch with an edge adds a ring of gradient; a real face
 *                    has only its own structures (nose, chin)
 *   mouth_change     mean |luma difference| to the previous frame over the lip box
 *   face_change      the same over the cheek boxes (camera noise, head motion)
 *
 * Per clip, the within-clip cues a viewer (or a classifier) can read without the
 * real recording (ThRealismCue). Between a clip and the real recording of its
 * sentence, frame by frame (the same frame grid): th_realism_compare.
 *
 * Plain C; the landmarks come from the caller.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_REALISM_N_POINTS 68

typedef struct {
  gboolean valid;          /* landmarks were found on this frame */
  float opening, width;    /* frame pixels */
  float mouth_sharpness;   /* luma^2 */
  float cheek_sharpness;
  float seam;              /* >= 1 */
  float mouth_change;      /* luma levels; NAN on a clip's first frame */
  float face_change;
} ThFrameMeasure;

/* Measures one frame (RGB, 3 bytes a pixel, rows top-down, no padding). PREV_RGB:
 * the clip's previous frame (same size) or NULL. LX, LY: the 68 landmarks. */
void th_realism_measure_frame (const guint8 *rgb, const guint8 *prev_rgb, guint width,
                               guint height, const float *lx, const float *ly,
                               ThFrameMeasure *m);

/* An invalid frame (no face). */
void th_frame_measure_invalid (ThFrameMeasure *m);

typedef enum {
  TH_CUE_SHARPNESS = 0, /* log (median mouth / median cheek sharpness) */
  TH_CUE_SEAM,          /* median seam */
  TH_CUE_JERK,          /* mean |third difference| / mean |first difference| of the opening */
  TH_CUE_JUMPS,         /* 95th percentile / median of mouth_change - face_change */
  TH_CUE_MOTION,        /* log (median mouth_change / median face_change) */
  TH_CUE_RANGE,         /* (95th - 5th percentile of the opening) / median width */
  TH_CUE_STILLNESS,     /* share of frames whose mouth_change <= face_change (a held image) */
  TH_N_CUES
} ThRealismCue;

/* "sharpness", "seam", "jerk", "jumps", "motion", "range", "stillness". */
const char *th_realism_cue_name (ThRealismCue cue);

/* The cues of a clip of N frames (invalid frames are skipped). Returns FALSE when
 * fewer than 8 frames are valid (CUES are then NAN). */
gboolean th_realism_clip_cues (const ThFrameMeasure *m, guint n, double cues[TH_N_CUES]);

/* What a frame of the clip shows at the frame's time, from the timing: */
typedef enum {
  TH_REALISM_FRAME_SPEECH = 0,
  TH_REALISM_FRAME_SILENCE,    /* silence at least TH_REALISM_REST_MARGIN frames from speech */
  TH_REALISM_FRAME_NEAR_SILENCE, /* silence next to speech (the mouth may be moving) */
  TH_REALISM_FRAME_CLOSURE,    /* a bilabial /p b m/ */
} ThRealismFrameKind;

#define TH_REALISM_REST_MARGIN 2      /* frames, 80 ms at 25 fps */
/* Closed lips: an inner-lip gap of at most this share of the lip width. On GRID's
 * small mouths (40 px wide) dlib puts closed inner lips 1-2.5 px apart (0.03-0.06
 * of the width in silence), bilabial closures read up to 0.08. */
#define TH_REALISM_CLOSED_RATIO 0.08f

gboolean th_realism_is_closed (const ThFrameMeasure *m);

/* A clip against the real recording of its sentence (frame i with frame i). */
typedef struct {
  double opening_r;        /* Pearson r of the openings over speech (and closure) frames */
  double range_ratio;      /* (p95 - p5) of the clip's opening over the real one's */
  double sharpness_ratio;  /* median mouth/cheek sharpness, clip over real */
  double seam, seam_real;  /* median seam of each */
  guint closures;          /* /p b m/ segments where the real recording closes */
  guint closures_closed;   /* ... and the clip closes too (a closed frame within the
                            * segment or one frame beside it, for both) */
  guint silence_frames;    /* TH_REALISM_FRAME_SILENCE frames */
  guint silence_closed;    /* ... where the clip's lips are closed */
} ThRealismCompare;

/* KINDS: n values of ThRealismFrameKind. N: the frames both clips have. */
void th_realism_compare (const ThFrameMeasure *clip, const ThFrameMeasure *real,
                         const guint8 *kinds, guint n, ThRealismCompare *out);

/* The frame kinds of a clip from its per-frame phoneme labels (th_timing_sample_frames). */
guint8 *th_realism_frame_kinds (const guint8 *phonemes, guint n);

/* The q-quantile (0..1) of N values (NANs skipped; NAN if none). */
double th_quantile (const double *v, guint n, double q);

G_END_DECLS
