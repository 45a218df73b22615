/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-sharpness.c: detail matching in the border ring; the Laplacian focus measure. */
#include "th-sharpness.h"

#include <math.h>
#include <string.h>

static inline gboolean
inside (const ThPatch *p, gint i, gint j)
{
  return i >= 0 && j >= 0 && i < p->w && j < p->h && p->alpha[(gsize) j * p->w + i] > 0.f;
}

/* luma of the patch (val, or the detail layer in corr) at (i, j) */
static inline float
luma_at (const float *v3, const ThPatch *p, gint i, gint j, const float luma[3])
{
  const float *v = v3 + ((gsize) j * p->w + i) * 3;
  return luma[0] * v[0] + luma[1] * v[1] + luma[2] * v[2];
}

static inline float
background_luma (const ThPlane planes[3], gint x, gint y, const float luma[3])
{
  float l = 0.f;
  for (guint c = 0; c < 3; c++)
    if (luma[c] != 0.f)
      l += luma[c] * *th_plane_at (&planes[c], x, y);
  return l;
}

/* The detail layer at (i, j) into corr: val minus its 1-2-1 binomial blur over
 * the mask's pixels (renormalized where neighbours lie outside); weight marks it
 * done. */
static inline void
detail_at (ThPatch *p, gint i, gint j)
{
  gsize q = (gsize) j * p->w + i;
  const float *v = p->val + q * 3;
  float sum[3] = { 0.f, 0.f, 0.f }, wsum = 0.f;

  if (p->weight[q] > 0.f)
    return;
  p->weight[q] = 1.f;
  if (p->dist[q] > 2.f && i > 0 && j > 0 && i + 1 < p->w && j + 1 < p->h) {
    /* deep inside: every neighbour is in the mask */
    gsize row = (gsize) p->w * 3;

    for (guint c = 0; c < 3; c++) {
      const float *m = v + c;
      float t = m[-(gssize) row - 3] + 2.f * m[-(gssize) row] + m[-(gssize) row + 3]
                + 2.f * (m[-3] + m[3]) + 4.f * m[0]
                + m[row - 3] + 2.f * m[row] + m[row + 3];
      p->corr[q * 3 + c] = v[c] - t * (1.f / 16.f);
    }
    return;
  }
  for (gint dj = -1; dj <= 1; dj++)
    for (gint di = -1; di <= 1; di++) {
      float w = (di == 0 ? 2.f : 1.f) * (dj == 0 ? 2.f : 1.f);
      const float *n;
      if (!inside (p, i + di, j + dj))
        continue;
      n = p->val + ((gsize) (j + dj) * p->w + i + di) * 3;
      sum[0] += w * n[0];
      sum[1] += w * n[1];
      sum[2] += w * n[2];
      wsum += w;
    }
  for (guint c = 0; c < 3; c++)
    p->corr[q * 3 + c] = v[c] - sum[c] / wsum;
}

/* Is (i, j) a ring pixel the fit measures on: in the ring, its 4-neighbours
 * in the mask, the background's 4-neighbours in the frame? */
static inline gboolean
ring_pixel (const ThPatch *p, const ThPlane planes[3], float ring, gint i, gint j)
{
  gsize q = (gsize) j * p->w + i;
  gint x = p->x0 + i, y = p->y0 + j;

  return p->alpha[q] > 0.f && p->dist[q] <= ring && inside (p, i - 1, j)
         && inside (p, i + 1, j) && inside (p, i, j - 1) && inside (p, i, j + 1) && x >= 1
         && y >= 1 && x + 1 < planes[0].width << planes[0].ws
         && y + 1 < planes[0].height << planes[0].hs;
}

static inline float
laplacian (const float *v3, const ThPatch *p, gint i, gint j, const float luma[3])
{
  return luma_at (v3, p, i - 1, j, luma) + luma_at (v3, p, i + 1, j, luma)
         + luma_at (v3, p, i, j - 1, luma) + luma_at (v3, p, i, j + 1, luma)
         - 4.f * luma_at (v3, p, i, j, luma);
}

/* The detail layer of row J's pixels LO .. HI - 1 into corr: the deep ones
 * (every neighbour in the mask) in runs that the compiler vectorizes, with
 * detail_at's arithmetic, detail_at the others; 0 where the mask is not. */
static void
detail_deep (ThPatch *p, gint j, gint i, gint end)
{
  gsize row = (gsize) p->w * 3, q0 = (gsize) j * p->w;
  const float *m = p->val + q0 * 3;
  float *out = p->corr + q0 * 3;

  for (gsize e = (gsize) i * 3; e < (gsize) end * 3; e++) {
    float t = m[e - row - 3] + 2.f * m[e - row] + m[e - row + 3]
              + 2.f * (m[e - 3] + m[e + 3]) + 4.f * m[e]
              + m[e + row - 3] + 2.f * m[e + row] + m[e + row + 3];
    out[e] = m[e] - t * (1.f / 16.f);
  }
}

/* detail_at for pixel I of row J (those with weight set are done), 0 off the mask */
static inline void
detail_edge (ThPatch *p, gint i, gint j)
{
  gsize q = (gsize) j * p->w + i;

  if (p->alpha[q] > 0.f)
    detail_at (p, i, j);
  else
    p->corr[q * 3] = p->corr[q * 3 + 1] = p->corr[q * 3 + 2] = 0.f;
}

static void
detail_row (ThPatch *p, gint j, gint lo, gint hi, gboolean have_deep)
{
  gsize q0 = (gsize) j * p->w;
  const float *dist = p->dist + q0;
  gint i = lo;

  if (have_deep && p->deep[2 * j] >= 0) {
    /* the placement's run of deep pixels */
    gint dlo = MAX (p->deep[2 * j], lo), dhi = MIN (p->deep[2 * j + 1], hi);
    if (dlo < dhi) {
      for (i = lo; i < dlo; i++)
        detail_edge (p, i, j);
      detail_deep (p, j, dlo, dhi);
      for (i = dhi; i < hi; i++)
        detail_edge (p, i, j);
      return;
    }
  }
  while (i < hi) {
    gint end = i;
    if (j > 0 && j + 1 < p->h && i > 0)
      while (end < hi && end + 1 < p->w && dist[end] > 2.f)
        end++;
    if (end > i) {
      detail_deep (p, j, i, end);
      i = end;
      continue;
    }
    detail_edge (p, i, j);
    i++;
  }
}

/* val += K corr over row J's pixels LO .. HI - 1 (corr 0 off the mask). */
static void
sharpen_row (ThPatch *p, gint j, gint lo, gint hi, float k)
{
  float *v = p->val + (gsize) j * p->w * 3;
  const float *d = p->corr + (gsize) j * p->w * 3;

  for (gsize e = (gsize) lo * 3; e < (gsize) hi * 3; e++)
    v[e] += k * d[e];
}

/* The ring pixels the fit measures on (ring_pixel), as indices into the patch:
 * found by a quick test of dist, row by row (most pixels are deeper). */
static GArray *
ring_pixels (const ThPatch *p, const ThPlane planes[3], float feather, float ring)
{
  GArray *list = g_array_new (FALSE, FALSE, sizeof (gint));
  guint n;
  const gint *known = th_patch_fit (p, feather, planes[0].width << planes[0].ws,
                                    planes[0].height << planes[0].hs, &n);

  if (known) {
    /* the placement's list: ring_pixel holds for these */
    g_array_append_vals (list, known, n);
    return list;
  }
  known = th_patch_ring (p, feather, &n);
  if (known) {
    /* the placement's list: the mask's pixels within the ring */
    for (guint r = 0; r < n; r++) {
      gint q = known[r];
      if (ring_pixel (p, planes, ring, q % p->w, q / p->w))
        g_array_append_val (list, q);
    }
    return list;
  }
  for (gint j = 0; j < p->h; j++) {
    const float *dist = p->dist + (gsize) j * p->w;
    for (gint i = 0; i < p->w; i++)
      if (dist[i] <= ring && ring_pixel (p, planes, ring, i, j)) {
        gint q = j * p->w + i;
        g_array_append_val (list, q);
      }
  }
  return list;
}

TH_PIXEL_STEP float
th_sharpness_match (ThPatch *p, const ThPlane planes[3], float feather, const float luma[3],
                    float max_amount)
{
  float ring = th_patch_ring_width (feather);
  gsize n_px = (gsize) p->w * p->h;
  double a = 0, b = 0, c = 0, e = 0, k;
  g_autoptr (GArray) list = NULL;
  gint prev_lo = 0, prev_hi = 0;
  guint n_ring;
  gboolean have_deep = th_patch_ring (p, feather, &n_ring) != NULL;

  /* Laplacian energies over the ring: of val (a) and of the background (e)
   * first (a background no sharper than the patch ends it here, cheaply), then
   * of the detail (c) and the cross term (b): the sharpened patch's is
   * a + 2 k b + k^2 c */
  list = ring_pixels (p, planes, feather, ring);
  for (guint r = 0; r < list->len; r++) {
    gint q = g_array_index (list, gint, r), i = q % p->w, j = q / p->w;
    gint x = p->x0 + i, y = p->y0 + j;
    float lv = laplacian (p->val, p, i, j, luma);
    float lb = background_luma (planes, x - 1, y, luma) + background_luma (planes, x + 1, y, luma)
               + background_luma (planes, x, y - 1, luma) + background_luma (planes, x, y + 1, luma)
               - 4.f * background_luma (planes, x, y, luma);
    a += (double) lv * lv;
    e += (double) lb * lb;
  }
  if (list->len < 8 || e <= a)
    return 0.f;
  /* the detail is needed at the ring pixels and their 4-neighbours */
  memset (p->weight, 0, n_px * sizeof (float));
  for (guint r = 0; r < list->len; r++) {
    gint q = g_array_index (list, gint, r), i = q % p->w, j = q / p->w;
    float lv, lh;
    detail_at (p, i, j);
    detail_at (p, i - 1, j);
    detail_at (p, i + 1, j);
    detail_at (p, i, j - 1);
    detail_at (p, i, j + 1);
    lv = laplacian (p->val, p, i, j, luma);
    lh = laplacian (p->corr, p, i, j, luma);
    b += (double) lv * lh;
    c += (double) lh * lh;
  }
  if (c <= 0)
    return 0.f;
  /* the root k >= 0 of c k^2 + 2 b k + (a - e) = 0 (a - e < 0: one of each sign) */
  k = (-b + sqrt (b * b - c * (a - e))) / c;
  k = CLAMP (k, 0.0, (double) max_amount);
  if (k <= 0)
    return 0.f;
  /* the detail of every pixel from the values before any is changed: row j - 1
   * is sharpened once row j's detail (the last that reads it) is known */
  for (gint j = 0; j < p->h; j++) {
    gint lo, hi;
    th_patch_row_span (p, j, &lo, &hi);
    detail_row (p, j, lo, hi, have_deep);
    if (j > 0)
      sharpen_row (p, j - 1, prev_lo, prev_hi, (float) k);
    prev_lo = lo;
    prev_hi = hi;
  }
  if (p->h > 0)
    sharpen_row (p, p->h - 1, prev_lo, prev_hi, (float) k);
  return (float) k;
}

double
th_laplacian_variance (const ThPlane *plane, const guint8 *mask, gsize mask_stride, guint *n_out)
{
  double s = 0, ss = 0;
  guint n = 0;

  for (gint y = 1; y + 1 < plane->height; y++) {
    const guint8 *row = plane->data + (gsize) y * plane->stride;
    for (gint x = 1; x + 1 < plane->width; x++) {
      const guint8 *q = row + (gsize) x * plane->pstride;
      double l;
      if (mask && !mask[(gsize) y * mask_stride + x])
        continue;
      l = (double) q[-(gssize) plane->pstride] + q[plane->pstride] + q[-(gssize) plane->stride]
          + q[plane->stride] - 4.0 * q[0];
      s += l;
      ss += l * l;
      n++;
    }
  }
  if (n_out)
    *n_out = n;
  if (n == 0)
    return 0;
  return MAX (ss / n - (s / n) * (s / n), 0.0);
}
