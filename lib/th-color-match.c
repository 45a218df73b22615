/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-color-match.c: contrast gain and pull-push membrane against the background. */
#include "th-color-match.h"

#include <math.h>

void
th_pull_push (float *d, float *wt, gint w, gint h)
{
  gint cw = (w + 1) / 2, ch = (h + 1) / 2;
  gboolean any = FALSE;
  float *cd, *cwt;

  if (w <= 1 && h <= 1)
    return;
  for (gsize k = 0; k < (gsize) w * h && !any; k++)
    any = wt[k] > 0.f;
  if (!any)
    return;
  cd = g_new0 (float, (gsize) cw * ch * 3);
  cwt = g_new0 (float, (gsize) cw * ch);
  /* pull: 2x2 weighted means */
  for (gint j = 0; j < h; j++)
    for (gint i = 0; i < w; i++) {
      gsize k = (gsize) j * w + i, ck = (gsize) (j / 2) * cw + i / 2;
      if (wt[k] <= 0.f)
        continue;
      cwt[ck] += wt[k];
      for (guint c = 0; c < 3; c++)
        cd[ck * 3 + c] += wt[k] * d[k * 3 + c];
    }
  for (gsize ck = 0; ck < (gsize) cw * ch; ck++)
    if (cwt[ck] > 0.f) {
      for (guint c = 0; c < 3; c++)
        cd[ck * 3 + c] /= cwt[ck];
      cwt[ck] = MIN (cwt[ck], 1.f);
    }
  th_pull_push (cd, cwt, cw, ch);
  /* push: bilinear from the coarse level where the fine one is not known (the
   * columns' coarse neighbours and weights once per level) */
  {
    gint *cx0 = g_new (gint, w), *cx1 = g_new (gint, w);
    float *cax = g_new (float, w);
    for (gint i = 0; i < w; i++) {
      float fx = CLAMP ((i + 0.5f) / 2.f - 0.5f, 0.f, (float) (cw - 1));
      cx0[i] = (gint) fx;
      cx1[i] = MIN (cx0[i] + 1, cw - 1);
      cax[i] = fx - cx0[i];
    }
    for (gint j = 0; j < h; j++) {
      float fy = CLAMP ((j + 0.5f) / 2.f - 0.5f, 0.f, (float) (ch - 1));
      gint y0 = (gint) fy, y1 = MIN (y0 + 1, ch - 1);
      float ay = fy - y0;
      const float *top_row = cd + (gsize) y0 * cw * 3, *bottom_row = cd + (gsize) y1 * cw * 3;
      for (gint i = 0; i < w; i++) {
        gsize k = (gsize) j * w + i;
        float ax = cax[i], keep = MIN (wt[k], 1.f);
        const float *t0 = top_row + cx0[i] * 3, *t1 = top_row + cx1[i] * 3;
        const float *b0 = bottom_row + cx0[i] * 3, *b1 = bottom_row + cx1[i] * 3;
        if (keep >= 1.f)
          continue;
        for (guint c = 0; c < 3; c++) {
          float top = t0[c] + ax * (t1[c] - t0[c]);
          float bottom = b0[c] + ax * (b1[c] - b0[c]);
          float coarse = top + ay * (bottom - top);
          d[k * 3 + c] = keep > 0.f ? keep * d[k * 3 + c] + (1 - keep) * coarse : coarse;
        }
        wt[k] = 1.f;
      }
    }
    g_free (cx0);
    g_free (cx1);
    g_free (cax);
  }
  g_free (cd);
  g_free (cwt);
}

void
th_color_match (ThPatch *p, const ThPlane planes[3], float feather)
{
  gsize n = (gsize) p->w * p->h;
  float ring = th_patch_ring_width (feather), gain[3], mean_v[3];
  guint known = 0;

  {
    double sv[3] = { 0 }, svv[3] = { 0 }, sb[3] = { 0 }, sbb[3] = { 0 };
    guint cnt = 0;
    for (gint j = 0; j < p->h; j++)
      for (gint i = 0; i < p->w; i++) {
        gsize k = (gsize) j * p->w + i;
        if (p->alpha[k] <= 0.f || p->dist[k] > ring)
          continue;
        for (guint c = 0; c < 3; c++) {
          double v = p->val[k * 3 + c], b = *th_plane_at (&planes[c], p->x0 + i, p->y0 + j);
          sv[c] += v;
          svv[c] += v * v;
          sb[c] += b;
          sbb[c] += b * b;
        }
        cnt++;
      }
    if (cnt < 8)
      return;
    for (guint c = 0; c < 3; c++) {
      double var_v = svv[c] / cnt - (sv[c] / cnt) * (sv[c] / cnt);
      double var_b = sbb[c] / cnt - (sb[c] / cnt) * (sb[c] / cnt);
      mean_v[c] = (float) (sv[c] / cnt);
      gain[c] = var_v > 0.25 ? (float) sqrt (MAX (var_b, 0.0) / var_v) : 1.f;
      gain[c] = CLAMP (gain[c], TH_COLOR_MATCH_MIN_GAIN, TH_COLOR_MATCH_MAX_GAIN);
    }
  }

  /* the difference on the edge (the outer 1.5 pixels of the mask) */
  for (gint j = 0; j < p->h; j++)
    for (gint i = 0; i < p->w; i++) {
      gsize k = (gsize) j * p->w + i;
      if (p->alpha[k] <= 0.f) {
        p->weight[k] = 0.f;
        continue;
      }
      for (guint c = 0; c < 3; c++)
        p->val[k * 3 + c] = (p->val[k * 3 + c] - mean_v[c]) * gain[c] + mean_v[c];
      if (p->dist[k] <= 1.5f) {
        for (guint c = 0; c < 3; c++)
          p->corr[k * 3 + c] = *th_plane_at (&planes[c], p->x0 + i, p->y0 + j)
                               - p->val[k * 3 + c];
        p->weight[k] = 1.f;
        known++;
      } else {
        p->weight[k] = 0.f;
      }
    }
  if (known == 0)
    return;
  th_pull_push (p->corr, p->weight, p->w, p->h);
  for (gsize k = 0; k < n; k++)
    if (p->alpha[k] > 0.f)
      for (guint c = 0; c < 3; c++)
        p->val[k * 3 + c] += p->corr[k * 3 + c];
}
