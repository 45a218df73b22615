/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-track.c: one clip of the analysis, frame after frame (th-analysis.h). */
#include "th-analysis.h"

#include <math.h>
#include <string.h>

#include "th-db.h"
#include "th-mouth-features.h"
#ifdef TH_HAVE_LANDMARKS
#include "th-landmarks.h"
#include "th-outline.h"
#include "th-realism.h"
#endif

/* The opening stored as TH_DB_GEOMETRY_OPENING. Measured on 30 GRID s1 clips (62
 * interior /p b m/ frames, closed = at most 15% of the clip's opening range): the
 * inner-lip gap of the landmarks says closed on 9.7%, the outer-lip height above
 * the closed lips' 43.5%, their mean 24.2%, the mouth image's dark extent 74.2%;
 * on the synthetic speaker all correlate with the true lip gap at 0.95-0.98. dlib's
 * inner-lip points do not meet on a small closed mouth; the image measure stays. */
#define OPENING_STORED TH_OPENING_IMAGE

/* The placements of a clip may be smoothed over time (ThAnalysisOptions'
 * placement_smoothing, th-build-db --smooth-placements) before the mouths are cut
 * out. Registration noise moves a frame's placement by 0.2-0.5 px and its roll by
 * up to 3 degrees while the head is still (GRID s1's silent frames): cut out with
 * it, the mouth jitters against the face. Measured (docs/realism.md): on the
 * synthetic speaker's truth 2 frames take the placement error from 0.53 to 0.38
 * px; on GRID s1 the output moved like the real one more closely but closed fewer
 * /p b m/ (the background track chosen changed with it), so it is not the default. */

struct _ThClipAnalysis {
  ThMouthReference *ref;
  ThMouthTracker *tracker;
  ThLandmarker *lm;           /* not owned; NULL: image geometry only */
  ThRect ref_face;            /* landmark face box in the reference frame */
  float lip_thickness;        /* outer-lip height of the closed mouth, pixels */
  guint mouth_w, mouth_h, texture_factor, texture_dim;
  guint8 *mouth;              /* a frame's mouth image */
  float *tex;
  guint width, height;        /* of the frames */
  /* per frame until finish: the frame itself, the registration's placement, the
   * landmark values (NAN: none) */
  GArray *frames, *raw_placements, *landmark_values;
  GArray *jaw;                /* per frame: landmarks 0 .. 16, x then y, frame pixels
                               * (NAN: none) */
  GArray *outlines;
  GArray *mouths, *texture, *geometry, *placements, *openings, *lip_cheek_ratio;
  guint n_frames, lost, landmark_failures;
  double scale_sum;
  float ref_scale;            /* the reference frame's placement scale */
  float smoothing;            /* frames; 0: none */
};

ThClipAnalysis *
th_clip_analysis_new (ThMouthReference *ref, ThLandmarker *lm, const ThRect *ref_face,
                      float lip_thickness, guint texture_factor, float placement_smoothing)
{
  const ThMouthTrackParams *p;
  ThClipAnalysis *a;

  g_return_val_if_fail (ref != NULL && texture_factor >= 1, NULL);
  g_return_val_if_fail (lm == NULL || ref_face != NULL, NULL);
  p = th_mouth_reference_params (ref);
  a = g_new0 (ThClipAnalysis, 1);
  a->ref = th_mouth_reference_ref (ref);
  a->tracker = th_mouth_tracker_new (ref);
  a->lm = lm;
  if (ref_face != NULL)
    a->ref_face = *ref_face;
  a->lip_thickness = lip_thickness;
  a->smoothing = placement_smoothing;
  {
    float rp[6];
    th_mouth_reference_placement (ref, rp);
    a->ref_scale = sqrtf (fabsf (rp[0] * rp[4] - rp[1] * rp[3]));
  }
  a->mouth_w = p->mouth_width;
  a->mouth_h = p->mouth_height;
  a->texture_factor = texture_factor;
  a->texture_dim = th_mouth_texture_dim (a->mouth_w, a->mouth_h, texture_factor);
  a->mouth = g_malloc ((gsize) a->mouth_w * a->mouth_h * 3);
  a->tex = g_new (float, a->texture_dim);
  a->mouths = g_array_new (FALSE, FALSE, 1);
  a->texture = g_array_new (FALSE, FALSE, sizeof (float));
  a->geometry = g_array_new (FALSE, FALSE, sizeof (float));
  a->placements = g_array_new (FALSE, FALSE, sizeof (float));
  a->openings = g_array_new (FALSE, FALSE, sizeof (float));
  a->lip_cheek_ratio = g_array_new (FALSE, FALSE, sizeof (float));
  a->frames = g_array_new (FALSE, FALSE, 1);
  a->raw_placements = g_array_new (FALSE, FALSE, sizeof (float));
  a->landmark_values = g_array_new (FALSE, FALSE, sizeof (float));
  a->jaw = g_array_new (FALSE, FALSE, sizeof (float));
  a->outlines = g_array_new (FALSE, FALSE, sizeof (float));
  return a;
}

void
th_clip_analysis_free (ThClipAnalysis *a)
{
  if (a == NULL)
    return;
  th_mouth_tracker_free (a->tracker);
  th_mouth_reference_unref (a->ref);
  g_free (a->mouth);
  g_free (a->tex);
  g_array_free (a->mouths, TRUE);
  g_array_free (a->texture, TRUE);
  g_array_free (a->geometry, TRUE);
  g_array_free (a->placements, TRUE);
  g_array_free (a->openings, TRUE);
  g_array_free (a->lip_cheek_ratio, TRUE);
  g_array_free (a->frames, TRUE);
  g_array_free (a->raw_placements, TRUE);
  g_array_free (a->landmark_values, TRUE);
  g_array_free (a->jaw, TRUE);
  g_array_free (a->outlines, TRUE);
  g_free (a);
}

void
th_clip_analysis_start (ThClipAnalysis *a, const ThRect *face)
{
  g_return_if_fail (a != NULL);
  th_mouth_tracker_start (a->tracker, face);
}

#ifdef TH_HAVE_LANDMARKS
/* The reference face box carried into this frame by the head motion (reference ->
 * frame): its centre mapped, its size scaled. The landmark cascade then starts from
 * the same part of the face in every frame, whatever the mouth does. */
static void
moved_box (const ThRect *r, const float motion[6], ThRect *out)
{
  float cx, cy, s = sqrtf (fabsf (motion[0] * motion[4] - motion[1] * motion[3]));
  th_affine_apply (motion, r->x + 0.5f * r->w, r->y + 0.5f * r->h, &cx, &cy);
  out->w = r->w * s;
  out->h = r->h * s;
  out->x = cx - 0.5f * out->w;
  out->y = cy - 0.5f * out->h;
}
#endif

/* dlib's jaw points 0 .. 16 (th_outline_from_landmarks) */
#define TH_JAW_N 17

/* Landmark values per frame, in this order (NAN where the landmarks failed). */
enum { LM_INNER, LM_OUTER, LM_MEAN, LM_WIDTH, LM_CHEEK, N_LM };

gboolean
th_clip_analysis_push (ThClipAnalysis *a, const guint8 *rgb, guint width, guint height,
                       GError **error)
{
  float motion[6], placement[6], lmv[N_LM] = { NAN, NAN, NAN, NAN, NAN }, jaw[2 * TH_JAW_N];
  GError *err = NULL;

  g_return_val_if_fail (a != NULL && rgb != NULL, FALSE);
  if (a->n_frames > 0 && (width != a->width || height != a->height)) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                 "frame %u is %ux%u, the clip's frames %ux%u", a->n_frames, width, height,
                 a->width, a->height);
    return FALSE;
  }
  for (guint j = 0; j < 2 * TH_JAW_N; j++)
    jaw[j] = NAN;
  if (!th_mouth_tracker_process (a->tracker, rgb, width, height, motion, placement, NULL,
                                 NULL, &err)) {
    if (err->domain != TH_MOUTH_TRACK_ERROR || err->code != TH_MOUTH_TRACK_ERROR_LOST) {
      g_propagate_error (error, err);
      return FALSE;
    }
    a->lost++;
    g_clear_error (&err);
  }
#ifdef TH_HAVE_LANDMARKS
  if (a->lm != NULL) {
    /* frame pixels per mouth-image pixel */
    float scale = sqrtf (fabsf (placement[0] * placement[4] - placement[1] * placement[3]));
    ThRect box;
    ThLandmarks pts;
    moved_box (&a->ref_face, motion, &box);
    if (th_landmarker_detect (a->lm, rgb, width, height, &box, &pts, NULL) && scale > 0) {
      ThLipGeometry lip;
      float outer;
      th_lip_geometry (&pts, &lip);
      outer = MAX (0.f, lip.outer_gap - a->lip_thickness * scale / a->ref_scale);
      lmv[LM_INNER] = lip.inner_gap / scale;
      lmv[LM_OUTER] = outer / scale;
      lmv[LM_MEAN] = 0.5f * (lip.inner_gap + outer) / scale;
      lmv[LM_WIDTH] = lip.width / scale;
      for (guint j = 0; j < TH_JAW_N; j++) {
        jaw[j] = pts.x[j];
        jaw[TH_JAW_N + j] = pts.y[j];
      }
      {
        ThFrameMeasure m;
        th_realism_measure_frame (rgb, NULL, width, height, pts.x, pts.y, &m);
        lmv[LM_CHEEK] = m.valid && m.cheek_sharpness > 0.f ? m.mouth_sharpness / m.cheek_sharpness : NAN;
      }
    } else {
      a->landmark_failures++;
    }
  }
#endif
  a->width = width;
  a->height = height;
  g_array_append_vals (a->frames, rgb, (gsize) width * height * 3);
  g_array_append_vals (a->raw_placements, placement, 6);
  g_array_append_vals (a->landmark_values, lmv, N_LM);
  g_array_append_vals (a->jaw, jaw, 2 * TH_JAW_N);
  a->n_frames++;
  return TRUE;
}

void
th_analysis_smooth_placements (const float *placements, guint n, float sigma, float *out)
{
  int reach = (int) ceilf (3 * sigma);
  if (n == 0)
    return;
  if (!(sigma > 0)) {
    memmove (out, placements, sizeof (float) * 6 * n);
    return;
  }
  for (guint i = 0; i < n; i++) {
    double sum[6] = { 0 }, wsum = 0;
    for (int d = -reach; d <= reach; d++) {
      int k = (int) i + d;
      double w;
      if (k < 0 || k >= (int) n)
        continue;
      w = exp (-0.5 * d * d / (sigma * sigma));
      for (int c = 0; c < 6; c++)
        sum[c] += w * placements[6 * k + c];
      wsum += w;
    }
    for (int c = 0; c < 6; c++)
      out[6 * i + c] = (float) (sum[c] / wsum);
  }
}

/* Frame I's mouth cut out at PLACEMENT, measured and appended to the results. */
static void
measure_frame (ThClipAnalysis *a, guint i, const float placement[6])
{
  const float *lmv = &g_array_index (a->landmark_values, float, (gsize) i * N_LM);
  const guint8 *rgb = (const guint8 *) a->frames->data + (gsize) i * a->width * a->height * 3;
  float gv[TH_ANALYSIS_N_GEOMETRY], op[TH_ANALYSIS_N_OPENINGS];
  ThMouthGeometry g;

  th_mouth_extract (rgb, a->width, a->height, placement, a->mouth_w, a->mouth_h, a->mouth,
                    NULL);
  th_mouth_geometry_measure (a->mouth, a->mouth_w, a->mouth_h, NULL, &g);
  gv[TH_DB_GEOMETRY_OPENING] = g.opening;
  gv[TH_DB_GEOMETRY_WIDTH] = g.width;
  gv[TH_DB_GEOMETRY_INNER_AREA] = g.inner_area;
  gv[TH_DB_GEOMETRY_TEETH_AREA] = g.teeth_area;
  for (int k = 0; k < TH_ANALYSIS_N_OPENINGS; k++)
    op[k] = g.opening;
  if (!isnan (lmv[LM_WIDTH])) {
    op[TH_OPENING_INNER] = lmv[LM_INNER];
    op[TH_OPENING_OUTER] = lmv[LM_OUTER];
    op[TH_OPENING_MEAN] = lmv[LM_MEAN];
    gv[TH_DB_GEOMETRY_OPENING] = op[OPENING_STORED];
    /* the corners: the image's dark extent is only the lip line's visible part;
     * the inner area stays the image's, which closes with the lips (the
     * landmark polygon keeps the inner points' 2 px) */
    gv[TH_DB_GEOMETRY_WIDTH] = lmv[LM_WIDTH];
  }
  th_mouth_texture_vector (a->mouth, a->mouth_w, a->mouth_h, a->texture_factor, a->tex);
  g_array_append_vals (a->mouths, a->mouth, a->mouth_w * a->mouth_h * 3);
  g_array_append_vals (a->texture, a->tex, a->texture_dim);
  g_array_append_vals (a->geometry, gv, TH_ANALYSIS_N_GEOMETRY);
  g_array_append_vals (a->placements, placement, 6);
  g_array_append_vals (a->openings, op, TH_ANALYSIS_N_OPENINGS);
  g_array_append_vals (a->lip_cheek_ratio, &lmv[LM_CHEEK], 1);
  {
    const float *jaw = &g_array_index (a->jaw, float, (gsize) i * 2 * TH_JAW_N);
    float values[TH_OUTLINE_N_VALUES];
    ThOutline outline;
    th_outline_from_landmarks (jaw, jaw + TH_JAW_N, placement, a->mouth_h, &outline);
    th_outline_to_values (&outline, values);
    g_array_append_vals (a->outlines, values, TH_OUTLINE_N_VALUES);
  }
  a->scale_sum += sqrtf (fabsf (placement[0] * placement[4] - placement[1] * placement[3]));
}

void
th_clip_analysis_finish (ThClipAnalysis *a, ThClipResult *out)
{
  g_return_if_fail (a != NULL && out != NULL);
  {
    g_autofree float *smooth = g_new (float, 6 * MAX (a->n_frames, 1));
    th_analysis_smooth_placements ((const float *) a->raw_placements->data, a->n_frames,
                                   a->smoothing, smooth);
    for (guint i = 0; i < a->n_frames; i++)
      measure_frame (a, i, smooth + 6 * i);
  }
  g_array_set_size (a->frames, 0);
  g_array_set_size (a->raw_placements, 0);
  g_array_set_size (a->landmark_values, 0);
  g_array_set_size (a->jaw, 0);
  out->n_frames = a->n_frames;
  out->lost = a->lost;
  out->landmark_failures = a->landmark_failures;
  out->scale = a->n_frames ? (float) (a->scale_sum / a->n_frames) : 0;
  out->mouths = (guint8 *) g_array_free (a->mouths, FALSE);
  out->texture = (float *) g_array_free (a->texture, FALSE);
  out->geometry = (float *) g_array_free (a->geometry, FALSE);
  out->placements = (float *) g_array_free (a->placements, FALSE);
  out->openings = (float *) g_array_free (a->openings, FALSE);
  out->lip_cheek_ratio = (float *) g_array_free (a->lip_cheek_ratio, FALSE);
  out->outlines = (float *) g_array_free (a->outlines, FALSE);
  a->openings = g_array_new (FALSE, FALSE, sizeof (float));
  a->lip_cheek_ratio = g_array_new (FALSE, FALSE, sizeof (float));
  a->outlines = g_array_new (FALSE, FALSE, sizeof (float));
  a->mouths = g_array_new (FALSE, FALSE, 1);
  a->texture = g_array_new (FALSE, FALSE, sizeof (float));
  a->geometry = g_array_new (FALSE, FALSE, sizeof (float));
  a->placements = g_array_new (FALSE, FALSE, sizeof (float));
  a->n_frames = a->lost = a->landmark_failures = 0;
  a->scale_sum = 0;
}

void
th_clip_result_clear (ThClipResult *r)
{
  if (r == NULL)
    return;
  g_free (r->mouths);
  g_free (r->texture);
  g_free (r->geometry);
  g_free (r->placements);
  g_free (r->openings);
  g_free (r->lip_cheek_ratio);
  g_free (r->outlines);
  memset (r, 0, sizeof *r);
}
