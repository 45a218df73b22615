/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-blend.c: the patch blended into the frame's planes. */
#include "th-blend.h"
#include <math.h>
#include <string.h>

static inline guint8
to_u8 (float v)
{
  return (guint8) CLAMP ((gint) (v + 0.5f), 0, 255);
}

typedef float Vec4 __attribute__ ((vector_size (16)));
typedef gint32 Vec4i __attribute__ ((vector_size (16)));

/* to_u8 of each lane (as an integer 0 .. 255) */
static inline Vec4i
to_u8_4 (Vec4 v)
{
  Vec4i t = __builtin_convertvector (v + 0.5f, Vec4i), low, high;

  low = t < 0;
  t &= ~low;
  high = t > 255;
  return (t & ~high) | (high & 255);
}

/* Four samples of a planar component at once: blend_full's arithmetic and
 * to_u8's rounding and clamping per lane, kept where the mask is 0. */
static inline void
blend4 (guint8 *dst, const float *a, const float *v)
{
  Vec4 va, vv, vd, r;
  Vec4i t, old, on;

  memcpy (&va, a, sizeof (va));
  vv = (Vec4) { v[0], v[3], v[6], v[9] };
  old = (Vec4i) { dst[0], dst[1], dst[2], dst[3] };
  vd = __builtin_convertvector (old, Vec4);
  r = vd + va * (vv - vd);
  t = to_u8_4 (r);
  on = va > 0.f;
  t = (t & on) | (old & ~on);
  dst[0] = (guint8) t[0];
  dst[1] = (guint8) t[1];
  dst[2] = (guint8) t[2];
  dst[3] = (guint8) t[3];
}

/* Row J of the patch into a component at frame resolution: one patch pixel
 * per sample. */
static void
blend_full_row (const ThPatch *p, const ThPlane *plane, guint c, gint j)
{
  guint8 *dst = th_plane_at (plane, p->x0, p->y0 + j);
  const float *a = p->alpha + (gsize) j * p->w, *v = p->val + (gsize) j * p->w * 3 + c;
  gint lo, hi, i;

  th_patch_row_span (p, j, &lo, &hi);
  i = lo;
  if (plane->pstride == 1)
    for (; i + 4 <= hi; i += 4)
      blend4 (dst + i, a + i, v + (gsize) i * 3);
  for (; i < hi; i++)
    if (a[i] > 0.f) {
      guint8 *d = dst + (gsize) i * plane->pstride;
      *d = to_u8 (*d + a[i] * (v[i * 3] - *d));
    }
}

/* Adds patch pixel K to a sample's sums (the pixels off the mask add nothing). */
static inline void
add_pixel (const ThPatch *p, gsize k, guint c, float *sa, float *sap)
{
  if (p->alpha[k] > 0.f) {
    *sa += p->alpha[k];
    *sap += p->alpha[k] * p->val[k * 3 + c];
  }
}

/* The pixels of patch row Y, columns X .. X + 7, split into the left (even)
 * and right (odd) pixels of four samples 2 wide: mask and component C, the
 * component 0 where the mask is (so that it adds nothing). */
static inline void
pairs4 (const ThPatch *p, gint y, gint x, guint c, Vec4 *a_even, Vec4 *a_odd, Vec4 *av_even,
        Vec4 *av_odd)
{
  const float *a = p->alpha + (gsize) y * p->w + x, *v = p->val + ((gsize) y * p->w + x) * 3 + c;
  Vec4 ae = { a[0], a[2], a[4], a[6] }, ao = { a[1], a[3], a[5], a[7] };
  Vec4 ve = { v[0], v[6], v[12], v[18] }, vo = { v[3], v[9], v[15], v[21] };
  Vec4i on_e = ae > 0.f, on_o = ao > 0.f;
  Vec4i pe, po;

  /* (the mask off: no sum at all, as add_pixel; + 0 changes no sum) */
  memcpy (&pe, &ae, sizeof (pe));
  memcpy (&po, &ao, sizeof (po));
  pe &= on_e;
  po &= on_o;
  memcpy (a_even, &pe, sizeof (pe));
  memcpy (a_odd, &po, sizeof (po));
  ve = ae * ve;
  vo = ao * vo;
  memcpy (&pe, &ve, sizeof (pe));
  memcpy (&po, &vo, sizeof (po));
  pe &= on_e;
  po &= on_o;
  memcpy (av_even, &pe, sizeof (pe));
  memcpy (av_odd, &po, sizeof (po));
}

/* Four samples of a component subsampled 2 wide (1 or 2 high, BH) at once,
 * their pixels all in the patch from row Y, column X: blend_subsampled's sums in
 * its order, and its blend, per lane. */
static void
blend_2x_4 (const ThPatch *p, gint y, gint x, gint bh, guint c, guint8 *dst, guint pstride)
{
  Vec4 sa = { 0.f, 0.f, 0.f, 0.f }, sap = sa, ae, ao, ve, vo, inv_n = sa + 1.f / (2 * bh);

  for (gint r = 0; r < bh; r++) {
    pairs4 (p, y + r, x, c, &ae, &ao, &ve, &vo);
    sa = sa + ae;
    sa = sa + ao;
    sap = sap + ve;
    sap = sap + vo;
  }
  {
    Vec4i old = { dst[0], dst[pstride], dst[2 * pstride], dst[3 * pstride] };
    Vec4 a = sa * inv_n, d = __builtin_convertvector (old, Vec4);
    Vec4i t = to_u8_4 (d * (1.f - a) + sap * inv_n), on = sa > 0.f;
    t = (t & on) | (old & ~on);
    for (guint l = 0; l < 4; l++)
      dst[l * pstride] = (guint8) t[l];
  }
}

/* Row CY of a subsampled component: the mean mask and premultiplied value
 * per sample. */
static void
blend_subsampled_row (const ThPatch *p, const ThPlane *plane, guint c, gint cy)
{
  gint bw = 1 << plane->ws, bh = 1 << plane->hs;
  gint cx0 = p->x0 >> plane->ws;
  gint cx1 = MIN (plane->width, (p->x0 + p->w + bw - 1) >> plane->ws);
  float inv_n = 1.f / (bw * bh);

  {
    guint8 *row = plane->data + (gsize) cy * plane->stride;
    gint y_first = (cy << plane->hs) - p->y0, y_end = ((cy + 1) << plane->hs) - p->y0;
    gint lo = p->w, hi = 0;
    /* the samples whose pixels may be on the mask: the rows' spans */
    for (gint y = MAX (y_first, 0); y < MIN (y_end, p->h); y++) {
      gint l, h;
      th_patch_row_span (p, y, &l, &h);
      if (l < h) {
        lo = MIN (lo, l);
        hi = MAX (hi, h);
      }
    }
    if (lo >= hi)
      return;
    for (gint cx = MAX (cx0, (p->x0 + lo) >> plane->ws), cx_end = MIN (cx1,
             ((p->x0 + hi - 1) >> plane->ws) + 1); cx < cx_end; cx++) {
      gint x_first = (cx << plane->ws) - p->x0, x_end = ((cx + 1) << plane->ws) - p->x0;
      float sa = 0.f, sap = 0.f, a;
      guint8 *dst;
      if (bw == 2 && cx + 4 <= cx_end && x_first >= 0 && x_first + 8 <= p->w && y_first >= 0
          && y_end <= p->h) {
        blend_2x_4 (p, y_first, x_first, bh, c, row + (gsize) cx * plane->pstride,
                    plane->pstride);
        cx += 3;
        continue;
      }
      if (bw == 2 && x_first >= 0 && x_end <= p->w && y_first >= 0 && y_end <= p->h) {
        /* 4:2:x inside the patch, the loops unrolled (the same order of sums) */
        gsize k = (gsize) y_first * p->w + x_first;
        add_pixel (p, k, c, &sa, &sap);
        add_pixel (p, k + 1, c, &sa, &sap);
        if (bh == 2) {
          add_pixel (p, k + p->w, c, &sa, &sap);
          add_pixel (p, k + p->w + 1, c, &sa, &sap);
        }
      } else {
        for (gint y = y_first; y < y_end; y++) {
          if (y < 0 || y >= p->h)
            continue;
          for (gint x = x_first; x < x_end; x++)
            if (x >= 0 && x < p->w)
              add_pixel (p, (gsize) y * p->w + x, c, &sa, &sap);
        }
      }
      if (sa <= 0.f)
        continue;
      a = sa * inv_n;
      dst = row + (gsize) cx * plane->pstride;
      *dst = to_u8 (*dst * (1.f - a) + sap * inv_n);
    }
  }
}

/* The components a band of rows at a time (the rows of one subsampled sample
 * high), so that each row of val is read from the cache by all three. */
TH_PIXEL_STEP void
th_blend_patch (const ThPatch *p, const ThPlane planes[3])
{
  guint hs = MAX (planes[0].hs, MAX (planes[1].hs, planes[2].hs));
  gint band = 1 << hs;

  for (gint by = p->y0 >> hs << hs; by < p->y0 + p->h; by += band)
    for (guint c = 0; c < 3; c++) {
      const ThPlane *plane = &planes[c];
      if (plane->ws == 0 && plane->hs == 0) {
        for (gint y = MAX (by, p->y0); y < MIN (by + band, p->y0 + p->h); y++)
          blend_full_row (p, plane, c, y - p->y0);
      } else {
        gint cy0 = p->y0 >> plane->hs;
        gint cy1 = MIN (plane->height, (p->y0 + p->h + (1 << plane->hs) - 1) >> plane->hs);
        for (gint cy = MAX (cy0, by >> plane->hs); cy < MIN (cy1, (by + band) >> plane->hs); cy++)
          blend_subsampled_row (p, plane, c, cy);
      }
    }
}

void
th_blend_write_alpha (const ThPatch *p, const ThPlane *alpha)
{
  for (gint y = 0; y < alpha->height; y++) {
    guint8 *a = alpha->data + (gsize) y * alpha->stride;
    for (gint x = 0; x < alpha->width; x++, a += alpha->pstride)
      *a = 0;
  }
  if (!p)
    return;
  for (gint j = 0; j < p->h; j++) {
    guint8 *a = th_plane_at (alpha, p->x0, p->y0 + j);
    for (gint i = 0; i < p->w; i++, a += alpha->pstride)
      *a = to_u8 (p->alpha[(gsize) j * p->w + i] * 255.f);
  }
}

void
th_blend_mix_images (guint8 *a, const guint8 *b, gsize n, float w)
{
  int wb = (int) lrintf (CLAMP (w, 0.f, 1.f) * 256.f), wa = 256 - wb;
  for (gsize i = 0; i < n; i++)
    a[i] = (guint8) ((wa * a[i] + wb * b[i] + 128) >> 8);
}
