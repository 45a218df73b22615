/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-background.c: the background track's silent run, chosen as the
 * most typical take among the long ones (th-analysis-build.h). */
#include "th-analysis-build-private.h"
#include "th-realism.h"

#include <gio/gio.h>
#include <math.h>
#include <string.h>

/* A run shorter than this share of the longest loops too soon to compete. */
#define LONG_ENOUGH 0.6
/* Takes whose detail is within this of the typical one (log ratio: 10%) are
 * as typical: measured over 8-40 frames the detail varies about as much. */
#define TYPICAL_ENOUGH 0.1f
/* Every this many frames of a clip are measured for its typical detail. */
#define DETAIL_STRIDE 4

float
th_analysis_skin_detail (const guint8 *rgb, guint mw, guint mh)
{
  double s = 0, ss = 0, n = 0;
  const float cx = 0.5f * mw, cy = 0.5f * mh;

  if (mw < 5 || mh < 5)
    return NAN;
  for (guint y = 1; y + 1 < mh; y++)
    for (guint x = 1; x + 1 < mw; x++) {
      float ex = (x + 0.5f - cx) / cx, ey = (y + 0.5f - cy) / cy;
      const guint8 *p = rgb + ((gsize) y * mw + x) * 3;
      float l;
      if (ex * ex + ey * ey <= 1.f)
        continue; /* the lips' ellipse: only the skin around them */
#define LUMA(q) (0.299f * (q)[0] + 0.587f * (q)[1] + 0.114f * (q)[2])
      l = 4.f * LUMA (p) - LUMA (p - 3) - LUMA (p + 3) - LUMA (p - 3 * (gsize) mw)
          - LUMA (p + 3 * (gsize) mw);
#undef LUMA
      s += l;
      ss += (double) l * l;
      n++;
    }
  return n > 0 ? (float) (ss / n - (s / n) * (s / n)) : NAN;
}

/* The median detail of frames FIRST, FIRST + STRIDE, ... below END of C: the
 * lips' sharpness over the cheeks' where the landmarks found them (the pasted
 * mouths are the speaker's typical lips: a take whose own cheeks are typical
 * against its lips frames them as a recording would), else the skin around the
 * lips in the mouth image. */
static float
clip_detail (const ThAnalysisBuild *b, const ThAnalysisClip *c, guint first, guint end,
             guint stride)
{
  gsize image = (gsize) b->mouth_w * b->mouth_h * 3;
  g_autofree double *v = g_new (double, MAX (end - first, 1));
  gboolean cheeks = b->opts.shape_model != NULL && c->lip_cheek_ratio != NULL;
  guint n = 0;

  for (guint f = first; f < end; f += stride) {
    float d = cheeks ? c->lip_cheek_ratio[f]
                     : th_analysis_skin_detail (c->mouths + f * image, b->mouth_w, b->mouth_h);
    if (isfinite (d) && d > 0.f)
      v[n++] = d;
  }
  return (float) th_quantile (v, n, 0.5);
}

typedef struct {
  guint first, n;
  guint8 *frames;
  gsize frame_bytes;
} Collect;

static gboolean
collect_frame (const ThAnalysisFrameInfo *info, guint index, const guint8 *rgb,
               gpointer user_data, GError **error)
{
  Collect *k = user_data;
  if (info->width * info->height * 3 != k->frame_bytes) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA, "the frames changed size");
    return FALSE;
  }
  if (index >= k->first && index < k->first + k->n)
    memcpy (k->frames + (gsize) (index - k->first) * k->frame_bytes, rgb, k->frame_bytes);
  return TRUE;
}

void
th_analysis_offer_rest_run (ThAnalysisBuild *b, guint clip, guint first, guint n)
{
  ThAnalysisRestCandidate cand = { clip, first, n };
  g_mutex_lock (&b->priv->lock);
  g_array_append_val (b->priv->rest_candidates, cand);
  g_mutex_unlock (&b->priv->lock);
}

gboolean
th_analysis_build_choose_background (ThAnalysisBuild *b, GError **error)
{
  GArray *cands = b->priv->rest_candidates;
  g_autofree double *details = g_new (double, MAX (b->n_clips, 1));
  guint n_details = 0, longest = 0, best = G_MAXUINT;
  float typical, best_dist = G_MAXFLOAT;
  ThAnalysisRestRun *rest = &b->rest;
  ThAnalysisClip *c;
  Collect k;
  guint got = 0;

  if (cands->len == 0)
    return TRUE;
  /* the speaker's typical take: the median over the clips of each one's median */
  for (guint i = 0; i < b->n_clips; i++)
    if (b->clips[i].ok && b->clips[i].mouths) {
      float d = clip_detail (b, &b->clips[i], 0, b->clips[i].n_frames, DETAIL_STRIDE);
      if (isfinite (d))
        details[n_details++] = d;
    }
  typical = (float) th_quantile (details, n_details, 0.5);
  for (guint i = 0; i < cands->len; i++)
    longest = MAX (longest, g_array_index (cands, ThAnalysisRestCandidate, i).n);
  for (guint i = 0; i < cands->len; i++) {
    ThAnalysisRestCandidate *r = &g_array_index (cands, ThAnalysisRestCandidate, i);
    ThAnalysisRestCandidate *w = best < cands->len ? &g_array_index (cands, ThAnalysisRestCandidate, best) : NULL;
    float dist;
    if (r->n < TH_ANALYSIS_MIN_REST_FRAMES || r->n < LONG_ENOUGH * longest)
      continue;
    r->detail = clip_detail (b, &b->clips[r->clip], r->first, r->first + r->n, 1);
    dist = isfinite (r->detail) && isfinite (typical) ? fabsf (logf (r->detail / typical)) : 0.f;
    /* as typical as any within TYPICAL_ENOUGH: then the longer run wins (it loops
     * less often), then the earlier clip (the same choice whichever thread
     * finished first) */
    dist = MAX (dist, TYPICAL_ENOUGH);
    if (w == NULL || dist < best_dist
        || (dist == best_dist && (r->n > w->n || (r->n == w->n && r->clip < w->clip)))) {
      best = i;
      best_dist = dist;
    }
  }
  if (best == G_MAXUINT)
    return TRUE;

  {
    ThAnalysisRestCandidate *r = &g_array_index (cands, ThAnalysisRestCandidate, best);
    c = &b->clips[r->clip];
    rest->clip = r->clip;
    rest->first = r->first;
    rest->n = r->n;
    rest->detail = r->detail;
    rest->typical_detail = typical;
  }
  /* the run's frames, decoded again (only the chosen one's are ever held) */
  k.first = rest->first;
  k.n = rest->n;
  k.frame_bytes = (gsize) c->width * c->height * 3;
  k.frames = g_malloc (k.frame_bytes * rest->n);
  if (!b->priv->media.foreach_frame (b->priv->media_data, c->video, collect_frame, &k, NULL,
                                     &got, error)
      || got < rest->first + rest->n) {
    if (error && *error == NULL)
      g_set_error (error, G_IO_ERROR, G_IO_ERROR_FAILED,
                   "%s has %u frames now, %u when it was analysed", c->video, got, c->n_frames);
    g_prefix_error (error, "background track from %s: ", c->id);
    g_free (k.frames);
    rest->clip = G_MAXUINT;
    rest->n = 0;
    return FALSE;
  }
  rest->frames = k.frames;
  rest->placements = g_memdup2 (c->placements + 6 * rest->first, sizeof (float) * 6 * rest->n);
  rest->outlines = c->outlines ? g_memdup2 (c->outlines + TH_OUTLINE_N_VALUES * rest->first,
                                            sizeof (float) * TH_OUTLINE_N_VALUES * rest->n)
                               : NULL;
  return TRUE;
}
