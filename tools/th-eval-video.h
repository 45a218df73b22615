/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-eval-video.h: the parts of th-eval's output-video mode (th-eval --video):
 * rendering a held-out sentence through the elements, and measuring a video's
 * frames with facial landmarks. */
#pragma once

#include <glib.h>

#include "th-db.h"
#include "th-landmarks.h"
#include "th-realism.h"

G_BEGIN_DECLS

/* A held-out sentence: its frames' phonemes (the database's labels, from the
 * recording's own alignment) and its recording. */
typedef struct {
  char *name;          /* the database's sequence name = the recording's id */
  char *recording;     /* the video file */
  guint n_frames;
  guint8 *phonemes;    /* n_frames ThPhoneme values */
} ThEvalVideoSentence;

void th_eval_video_sentence_clear (ThEvalVideoSentence *s);

/* The recording of ID in DIR: DIR/ID.EXT or DIR/video/ID.EXT for a video
 * extension GStreamer reads; NULL if none. */
char *th_eval_video_find_recording (const char *dir, const char *id);

/* Renders S through phonemesrc (its timing) ! unitselect ! mouthcompositor, with
 * speakersrc's background, all on DATABASE, and H.264 (x264enc as th-say sets it)
 * in Matroska into OUT_PATH; PROPS: extra "element.property=value" settings
 * (NULL-terminated, may be NULL), e.g. "unitselect.wtc=2". */
gboolean th_eval_video_render (const char *database, const ThEvalVideoSentence *s, int fps_n,
                               int fps_d, const char *const *props, const char *out_path,
                               GError **error);

/* Decodes PATH and measures every frame (landmarks tracked from frame to frame).
 * Returns *N_FRAMES measures. */
ThFrameMeasure *th_eval_video_measure (ThLandmarker *lm, const char *path, guint *n_frames,
                                       GError **error);

/* th-eval --video: options and the figures of a run. */
typedef struct {
  const char *database;       /* path (or random:...) as the elements take it */
  const char *recordings;     /* the folder with the held-out sentences' recordings */
  const char *keep_dir;       /* keep the rendered videos here (NULL: a temporary folder) */
  const char *const *props;   /* ELEMENT.PROPERTY=VALUE for the rendering pipeline */
  const char *landmark_model; /* NULL: th_landmarks_default_model () */
  const char *json, *plot;    /* outputs, may be NULL */
  int fps_n, fps_d;           /* the database's frame rate */
} ThEvalVideoOptions;

#include "th-classifier.h"

typedef struct {
  guint n_sentences;          /* measured */
  double opening_r, range_ratio, sharpness_ratio, seam, seam_real;  /* means over sentences */
  guint closures;             /* /p b m/ segments the recordings close */
  double closed_share;        /* of them, closed in the animation too */
  guint silence_frames;
  double rest_share;          /* silence frames at rest */
  ThClassifierResult turing;          /* animated against real */
  ThClassifierResult turing_control;  /* real against real: the chance level */
  /* what gives the animation away: per cue (th-realism.h) the separation of the
   * animated and the real clips, (mean animated - mean real) / pooled SD */
  double cue_separation[TH_N_CUES];
} ThEvalVideoReport;

/* Renders, measures and reports the N sentences NAMES of DB (prints a table). */
gboolean th_eval_video_run (const ThEvalVideoOptions *options, ThDb *db, const char *const *names,
                            guint n, ThEvalVideoReport *report, GError **error);

G_END_DECLS
