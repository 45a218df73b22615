/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-reference.c: the reference frame of the analysis, which every
 * frame of every clip is registered to (th-analysis-build.h). */
#include "th-analysis-build-private.h"

#include <gio/gio.h>
#include <math.h>

#include "th-landmarks.h"

void
th_analysis_mouth_size (const ThRect *mouth, double aspect, ThMouthTrackParams *p)
{
  double w = p->window_scale * mouth->w;
  guint mw = (guint) CLAMP (8 * lround (w / 8), 32, 256);
  p->mouth_width = mw;
  p->mouth_height = (guint) MAX (16, 4 * lround (aspect * mw / 4));
}

typedef struct {
  ThAnalysisFrameInfo info;
  guint8 *rgb;
} FirstFrame;

/* keeps frame 0; the clip is decoded to its end, so a clip that does not decode
 * is no reference */
static gboolean
first_frame (const ThAnalysisFrameInfo *info, guint index, const guint8 *rgb,
             gpointer user_data, GError **error)
{
  FirstFrame *f = user_data;
  if (index == 0) {
    f->info = *info;
    f->rgb = g_memdup2 (rgb, (gsize) info->width * info->height * 3);
  }
  return TRUE;
}

/* The first frame of clip C as the reference: its face and mouth from the ROI,
 * the synthetic hint, the landmarks (the lips' box) or the Haar cascade. */
static ThMouthReference *
make_reference (ThAnalysisBuild *b, ThAnalysisClip *c, ThLandmarker *lm, GError **error)
{
  ThAnalysisBuildPrivate *priv = b->priv;
  FirstFrame v = { 0 };
  ThRect face, mouth;
  ThMouthReference *ref = NULL;
  ThMouthTrackParams p = b->opts.track;
  ThLandmarks pts;
  const char *how;

  if (c->video == NULL || c->transcript == NULL) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND, "%s: %s missing", c->id,
                 c->video == NULL ? "video" : "transcript");
    return NULL;
  }
  if (!priv->media.foreach_frame (priv->media_data, c->video, first_frame, &v, NULL, NULL,
                                  error))
    goto out;
  if (c->truth_path != NULL && !c->truth.have &&
      !th_synth_truth_read (c->truth_path, &c->truth, error))
    goto out;
  if (lm != NULL) {
    ThLipGeometry lip;
    if (!th_landmarker_detect (lm, v.rgb, v.info.width, v.info.height, NULL, &pts, error)) {
      g_prefix_error (error, "%s frame 0: ", c->id);
      goto out;
    }
    priv->lm_face = pts.face;
    th_lip_geometry (&pts, &lip);
    priv->lip_thickness = MAX (0.f, lip.outer_gap - lip.inner_gap);
  }
  if (b->opts.have_roi) {
    mouth = b->opts.roi;
    how = "--mouth-roi";
    th_mouth_face_from_mouth (&mouth, v.info.width, v.info.height, &face);
  } else if (c->truth.have) {
    mouth = c->truth.mouth0;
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
  if (!b->opts.size_given)
    th_analysis_mouth_size (&mouth, b->opts.window_aspect, &p);
  ref = th_mouth_reference_new (&p, v.rgb, v.info.width, v.info.height, &face, &mouth, error);
  if (ref != NULL) {
    b->ref_face = face;
    b->ref_mouth = mouth;
    b->ref_how = how;
  }
out:
  g_free (v.rgb);
  return ref;
}

gboolean
th_analysis_build_find_reference (ThAnalysisBuild *b, ThLandmarker *lm, GPtrArray *failures,
                                  GError **error)
{
  const ThMouthTrackParams *p;

  g_return_val_if_fail (b != NULL && b->ref == NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);
  /* pass 0: the first background clip only; pass 1: the first clip that gives one */
  for (guint pass = 0; pass < 2 && b->ref == NULL; pass++)
    for (guint i = 0; i < b->n_clips && b->ref == NULL; i++) {
      ThAnalysisClip *c = &b->clips[i];
      GError *err = NULL;
      if (pass == 0 && !c->background)
        continue;
      if (c->video == NULL || c->transcript == NULL)
        continue;
      b->ref = make_reference (b, c, lm, &err);
      if (b->ref == NULL) {
        if (failures != NULL)
          g_ptr_array_add (failures,
                           g_strdup_printf ("no reference in %s: %s", c->id, err->message));
        g_error_free (err);
      } else {
        b->ref_index = i;
      }
      if (pass == 0)
        break;
    }
  if (b->ref == NULL) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_NO_FACE,
                 "no clip gives a reference frame (face and mouth)");
    return FALSE;
  }
  if (!b->opts.background_given)
    b->clips[b->ref_index].background = TRUE;
  p = th_mouth_reference_params (b->ref);
  b->mouth_w = p->mouth_width;
  b->mouth_h = p->mouth_height;
  b->texture_dim = th_mouth_texture_dim (b->mouth_w, b->mouth_h, b->opts.texture_factor);
  return TRUE;
}
