/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-color-match.c: contrast gain and pull-push membrane against the background. */
#include "th-color-match.h"

#include <math.h>
#include <string.h>

/* One level of the pyramid: the coarse level of a W x H field (DATA 3 per
 * sample, WT its weights). */
typedef struct {
  gint w, h;
  float *d, *wt;
} Level;

/* pull: 2x2 weighted means of the fine level into the coarse one (zeroed) */
static inline void
pull_sample (const float *d, const float *wt, gint w, gint i, gint j, float *cd, float *cwt,
             gint cw)
{
  gsize k = (gsize) j * w + i, ck = (gsize) (j / 2) * cw + i / 2;

  cwt[ck] += wt[k];
  for (guint c = 0; c < 3; c++)
    cd[ck * 3 + c] += wt[k] * d[k * 3 + c];
}

/* (KNOWN, N_KNOWN: where WT > 0, row-major, when the caller has the list) */
static void
pull (const float *d, const float *wt, gint w, gint h, float *cd, float *cwt, gint cw, gint ch,
      const gint *known, guint n_known)
{
  if (known) {
    for (guint r = 0; r < n_known; r++)
      pull_sample (d, wt, w, known[r] % w, known[r] / w, cd, cwt, cw);
  } else {
    for (gint j = 0; j < h; j++) {
      const float *wrow = wt + (gsize) j * w;
      for (gint i = 0; i < w; i++)
        if (wrow[i] > 0.f)
          pull_sample (d, wt, w, i, j, cd, cwt, cw);
    }
  }
  for (gsize ck = 0; ck < (gsize) cw * ch; ck++)
    if (cwt[ck] > 0.f) {
      for (guint c = 0; c < 3; c++)
        cd[ck * 3 + c] /= cwt[ck];
      cwt[ck] = MIN (cwt[ck], 1.f);
    }
}

/* Coarse row Y interpolated to the fine columns (their coarse neighbours CX0,
 * CX1 and weights CAX) into OUT, 3 per fine column. */
static void
coarse_row (const float *cd, gint cw, gint y, gint lo, gint hi, const gint *cx0, const gint *cx1,
            const float *cax, float *out)
{
  const float *row = cd + (gsize) y * cw * 3;

  for (gint i = lo; i < hi; i++) {
    const float *t0 = row + cx0[i] * 3, *t1 = row + cx1[i] * 3;
    for (guint c = 0; c < 3; c++)
      out[i * 3 + c] = t0[c] + cax[i] * (t1[c] - t0[c]);
  }
}

/* The finest level of th_color_match: the patch whose val the field is added
 * to, its rows' spans, and the known samples (the mask's edge, row-major). */
typedef struct {
  const ThPatch *patch;
  const gint *spans;
  const gint *known;
  guint n_known;
  const float *gain, *mean; /* the gain to apply first, or NULL */
} AddTo;

/* push: bilinear from the coarse level where the fine one is not known. A
 * coarse row interpolated to the fine columns serves up to four fine rows, so
 * it is made once (two are kept: the rows above and below). */
static void
push (float *d, float *wt, gint w, gint h, const float *cd, gint cw, gint ch, float *scratch,
      const AddTo *add_to)
{
  gint *cx0 = g_new (gint, w), *cx1 = g_new (gint, w);
  float *cax = g_new (float, w), *rows[2] = { scratch, scratch + (gsize) w * 3 };
  float *coarse = scratch + (gsize) w * 6;
  gint have[2] = { -1, -1 };
  guint next_known = 0;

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
    const float *top, *bottom;
    const float *wrow = wt + (gsize) j * w;
    float *drow = d + (gsize) j * w * 3;

    for (guint s = 0; s < 2; s++) {
      gint y = s == 0 ? y0 : y1;
      if (have[0] != y && have[1] != y) {
        /* replace the row not needed now */
        guint slot = have[0] == y0 || have[0] == y1 ? 1 : 0;
        gint lo = 0, hi = w;
        if (add_to) {
          /* only the columns of the fine rows that use it (2y - 1 .. 2y + 2) */
          lo = w;
          hi = 0;
          for (gint f = MAX (0, 2 * y - 2); f <= MIN (h - 1, 2 * y + 3); f++)
            if (add_to->spans[2 * f] < add_to->spans[2 * f + 1]) {
              lo = MIN (lo, add_to->spans[2 * f]);
              hi = MAX (hi, add_to->spans[2 * f + 1]);
            }
        }
        coarse_row (cd, cw, y, lo, hi, cx0, cx1, cax, rows[slot]);
        have[slot] = y;
      }
    }
    top = rows[have[0] == y0 ? 0 : 1];
    bottom = rows[have[0] == y1 ? 0 : 1];
    if (add_to) {
      /* the finest level of th_color_match: the field is only needed on the
       * mask, where it is added to val at once */
      gint lo = add_to->spans[2 * j], hi = add_to->spans[2 * j + 1];
      float *v = add_to->patch->val + (gsize) j * w * 3;
      for (gsize e = (gsize) lo * 3; e < (gsize) hi * 3; e++)
        coarse[e] = top[e] + ay * (bottom[e] - top[e]);
      /* the known samples (weight 1) take their own value */
      for (; next_known < add_to->n_known && add_to->known[next_known] / w <= j; next_known++) {
        gint i = add_to->known[next_known] % w;
        if (i >= lo && i < hi)
          for (guint c = 0; c < 3; c++)
            coarse[i * 3 + c] = drow[i * 3 + c];
      }
      if (add_to->gain)
        th_color_gain_row (v, coarse, lo, hi, add_to->gain, add_to->mean);
      else
        for (gsize e = (gsize) lo * 3; e < (gsize) hi * 3; e++)
          v[e] += coarse[e];
      continue;
    }
    for (gsize e = 0; e < (gsize) w * 3; e++)
      coarse[e] = top[e] + ay * (bottom[e] - top[e]);
    for (gint i = 0; i < w; i++) {
      float keep = MIN (wrow[i], 1.f);
      if (keep >= 1.f)
        continue;
      for (guint c = 0; c < 3; c++)
        drow[i * 3 + c] = keep > 0.f ? keep * drow[i * 3 + c] + (1 - keep) * coarse[i * 3 + c]
                                     : coarse[i * 3 + c];
      wt[(gsize) j * w + i] = 1.f;
    }
  }
  g_free (cx0);
  g_free (cx1);
  g_free (cax);
}

/* th_pull_push; with ADD_TO (D and WT its patch's corr and weight, WT 1 at
 * its known samples and read nowhere else) the field is added to the
 * patch's val on its mask instead of filling D and WT at the finest level. */
static void
pull_push (float *d, float *wt, gint w, gint h, const AddTo *add_to)
{
  const gint *known = add_to ? add_to->known : NULL;
  guint n_known = add_to ? add_to->n_known : 0;
  Level levels[32];
  guint n = 0;
  gsize total = 0, scratch_len = (gsize) w * 9;
  gboolean any = FALSE;
  float *block, *scratch, *at;

  if (w <= 1 && h <= 1) {
    /* one sample: it is known (th_color_match calls with a known one) */
    if (add_to && add_to->gain)
      th_color_gain_row (add_to->patch->val, d, 0, 1, add_to->gain, add_to->mean);
    else if (add_to)
      for (guint c = 0; c < 3; c++)
        add_to->patch->val[c] += d[c];
    return;
  }
  if (known)
    any = n_known > 0;
  for (gsize k = 0; k < (gsize) w * h && !any; k++)
    any = wt[k] > 0.f;
  if (!any)
    return;
  /* the coarse levels, down to one sample (or a level with nothing known,
   * where the recursion of the definition stops), in one zeroed block */
  {
    gint lw = w, lh = h;
    while ((lw > 1 || lh > 1) && n < G_N_ELEMENTS (levels)) {
      lw = (lw + 1) / 2;
      lh = (lh + 1) / 2;
      levels[n].w = lw;
      levels[n].h = lh;
      total += (gsize) lw * lh * 4;
      n++;
    }
  }
  block = g_new0 (float, total);
  scratch = g_new (float, scratch_len);
  at = block;
  for (guint l = 0; l < n; l++) {
    levels[l].d = at;
    at += (gsize) levels[l].w * levels[l].h * 3;
    levels[l].wt = at;
    at += (gsize) levels[l].w * levels[l].h;
  }
  /* pull down as far as something is known and the level is more than a sample */
  {
    guint l;
    const float *fd = d, *fwt = wt;
    gint fw = w, fh = h;
    for (l = 0; l < n; l++) {
      gboolean any_known = FALSE;
      pull (fd, fwt, fw, fh, levels[l].d, levels[l].wt, levels[l].w, levels[l].h,
            l == 0 ? known : NULL, n_known);
      if (levels[l].w <= 1 && levels[l].h <= 1)
        break;
      for (gsize k = 0; k < (gsize) levels[l].w * levels[l].h && !any_known; k++)
        any_known = levels[l].wt[k] > 0.f;
      if (!any_known)
        break;
      fd = levels[l].d;
      fwt = levels[l].wt;
      fw = levels[l].w;
      fh = levels[l].h;
    }
    /* l: the coarsest level pulled; push back up from it */
    if (l == n)
      l = n - 1;
    for (gint m = (gint) l; m >= 0; m--) {
      float *pd = m > 0 ? levels[m - 1].d : d, *pwt = m > 0 ? levels[m - 1].wt : wt;
      gint pw = m > 0 ? levels[m - 1].w : w, ph = m > 0 ? levels[m - 1].h : h;
      push (pd, pwt, pw, ph, levels[m].d, levels[m].w, levels[m].h, scratch,
            m == 0 ? add_to : NULL);
    }
  }
  g_free (scratch);
  g_free (block);
}

void
th_pull_push (float *d, float *wt, gint w, gint h)
{
  pull_push (d, wt, w, h, NULL);
}

/* Adds ring pixel Q's patch and background values to the sums. */
static inline void
ring_sums (const ThPatch *p, const ThPlane planes[3], gint q, double sv[3], double svv[3],
           double sb[3], double sbb[3])
{
  gint i = q % p->w, j = q / p->w;

  for (guint c = 0; c < 3; c++) {
    double v = p->val[(gsize) q * 3 + c], b = *th_plane_at (&planes[c], p->x0 + i, p->y0 + j);
    sv[c] += v;
    svv[c] += v * v;
    sb[c] += b;
    sbb[c] += b * b;
  }
}

/* The background minus the patch at pixel Q of the mask's edge, known to the
 * membrane; the patch's value with GAIN about MEAN (NULL: as it is). */
static inline void
edge_difference (ThPatch *p, const ThPlane planes[3], gint q, const float *gain,
                 const float *mean)
{
  gint i = q % p->w, j = q / p->w;

  for (guint c = 0; c < 3; c++) {
    float v = p->val[(gsize) q * 3 + c];
    if (gain)
      v = (v - mean[c]) * gain[c] + mean[c];
    p->corr[(gsize) q * 3 + c] = *th_plane_at (&planes[c], p->x0 + i, p->y0 + j) - v;
  }
  p->weight[q] = 1.f;
}

typedef float Vec4 __attribute__ ((vector_size (16)));

/* val = (val - MEAN) GAIN + MEAN over the pixels LO .. HI - 1 of a row V, plus
 * ADD where not NULL: four pixels (three vectors, whose lanes cycle through
 * the channels) at a time. */
void
th_color_gain_row (float *v, const float *add, gint lo, gint hi, const float gain[3],
                   const float mean[3])
{
  const Vec4 m[3] = { { mean[0], mean[1], mean[2], mean[0] },
                      { mean[1], mean[2], mean[0], mean[1] },
                      { mean[2], mean[0], mean[1], mean[2] } };
  const Vec4 g[3] = { { gain[0], gain[1], gain[2], gain[0] },
                      { gain[1], gain[2], gain[0], gain[1] },
                      { gain[2], gain[0], gain[1], gain[2] } };
  gint i = lo;

  for (; i + 4 <= hi; i += 4)
    for (guint k = 0; k < 3; k++) {
      Vec4 x, y;
      memcpy (&x, v + i * 3 + 4 * k, sizeof (x));
      x = (x - m[k]) * g[k] + m[k];
      if (add) {
        memcpy (&y, add + i * 3 + 4 * k, sizeof (y));
        x = x + y;
      }
      memcpy (v + i * 3 + 4 * k, &x, sizeof (x));
    }
  for (; i < hi; i++)
    for (guint c = 0; c < 3; c++) {
      float x = (v[i * 3 + c] - mean[c]) * gain[c] + mean[c];
      v[i * 3 + c] = add ? x + add[i * 3 + c] : x;
    }
}

TH_PIXEL_STEP void
th_color_match (ThPatch *p, const ThPlane planes[3], float feather)
{
  float ring = th_patch_ring_width (feather), gain[3], mean_v[3];
  guint n_ring = 0, n_edge = 0;
  const gint *ring_list = th_patch_ring (p, feather, &n_ring);
  gint *edge, *spans;

  {
    double sv[3] = { 0 }, svv[3] = { 0 }, sb[3] = { 0 }, sbb[3] = { 0 };
    guint cnt = 0;
    if (ring_list) {
      /* the placement's list of the same pixels */
      for (guint r = 0; r < n_ring; r++)
        ring_sums (p, planes, ring_list[r], sv, svv, sb, sbb);
      cnt = n_ring;
    } else {
      for (gint j = 0; j < p->h; j++) {
        const float *dist = p->dist + (gsize) j * p->w;
        for (gint i = 0; i < p->w; i++) {
          gsize k = (gsize) j * p->w + i;
          if (dist[i] > ring || p->alpha[k] <= 0.f)
            continue;
          ring_sums (p, planes, (gint) k, sv, svv, sb, sbb);
          cnt++;
        }
      }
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

  /* (pixels of a row's span off the mask may change too: val is only read on it) */
  spans = g_new (gint, (gsize) p->h * 2);
  for (gint j = 0; j < p->h; j++)
    th_patch_row_span (p, j, &spans[2 * j], &spans[2 * j + 1]);
  edge = g_new (gint, MAX (ring_list ? n_ring : (guint) (p->w * p->h), 1u));
  if (ring_list) {
    /* the edge (the outer 1.5 pixels of the mask) is in the ring: its pixels
     * from the placement's list, their difference to the background after
     * the gain; the membrane reads the weights of these only, and applies
     * the gain to the others as it adds itself */
    for (guint r = 0; r < n_ring; r++)
      if (p->dist[ring_list[r]] <= 1.5f) {
        edge_difference (p, planes, ring_list[r], gain, mean_v);
        edge[n_edge++] = ring_list[r];
      }
  } else {
    /* the gain, and the difference on the edge */
    for (gint j = 0; j < p->h; j++) {
      gsize q0 = (gsize) j * p->w;
      gint lo = spans[2 * j], hi = spans[2 * j + 1];
      th_color_gain_row (p->val + q0 * 3, NULL, lo, hi, gain, mean_v);
      for (gint i = 0; i < p->w; i++) {
        gsize k = q0 + i;
        if (i >= lo && i < hi && p->alpha[k] > 0.f && p->dist[k] <= 1.5f) {
          edge_difference (p, planes, (gint) k, NULL, NULL);
          edge[n_edge++] = (gint) k;
        } else {
          p->weight[k] = 0.f;
        }
      }
    }
  }
  if (n_edge > 0) {
    /* the membrane, added to val */
    AddTo add_to = { p, spans, edge, n_edge, ring_list ? gain : NULL, mean_v };
    pull_push (p->corr, p->weight, p->w, p->h, &add_to);
  } else if (ring_list) {
    for (gint j = 0; j < p->h; j++)
      th_color_gain_row (p->val + (gsize) j * p->w * 3, NULL, spans[2 * j], spans[2 * j + 1],
                         gain, mean_v);
  }
  g_free (edge);
  g_free (spans);
}
