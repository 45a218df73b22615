/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-blend.c: the patch blended into the frame's planes. */
#include "th-blend.h"
#include <math.h>

static inline guint8
to_u8 (float v)
{
  return (guint8) CLAMP ((gint) (v + 0.5f), 0, 255);
}

/* A component at frame resolution: one patch pixel per sample. */
static void
blend_full (const ThPatch *p, const ThPlane *plane, guint c)
{
  for (gint j = 0; j < p->h; j++) {
    guint8 *dst = th_plane_at (plane, p->x0, p->y0 + j);
    const float *a = p->alpha + (gsize) j * p->w, *v = p->val + (gsize) j * p->w * 3 + c;
    gint lo, hi;
    th_patch_row_span (p, j, &lo, &hi);
    if (plane->pstride == 1) {
      /* planar: a loop the compiler vectorizes */
      for (gint i = lo; i < hi; i++)
        if (a[i] > 0.f)
          dst[i] = to_u8 (dst[i] + a[i] * (v[i * 3] - dst[i]));
      continue;
    }
    for (gint i = lo; i < hi; i++)
      if (a[i] > 0.f) {
        guint8 *d = dst + (gsize) i * plane->pstride;
        *d = to_u8 (*d + a[i] * (v[i * 3] - *d));
      }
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

/* A subsampled component: the mean mask and premultiplied value per sample. */
static void
blend_subsampled (const ThPatch *p, const ThPlane *plane, guint c)
{
  gint bw = 1 << plane->ws, bh = 1 << plane->hs;
  gint cx0 = p->x0 >> plane->ws, cy0 = p->y0 >> plane->hs;
  gint cx1 = MIN (plane->width, (p->x0 + p->w + bw - 1) >> plane->ws);
  gint cy1 = MIN (plane->height, (p->y0 + p->h + bh - 1) >> plane->hs);
  float inv_n = 1.f / (bw * bh);

  for (gint cy = cy0; cy < cy1; cy++) {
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
      continue;
    for (gint cx = MAX (cx0, (p->x0 + lo) >> plane->ws);
         cx < MIN (cx1, ((p->x0 + hi - 1) >> plane->ws) + 1); cx++) {
      gint x_first = (cx << plane->ws) - p->x0, x_end = ((cx + 1) << plane->ws) - p->x0;
      float sa = 0.f, sap = 0.f, a;
      guint8 *dst;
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

void
th_blend_patch (const ThPatch *p, const ThPlane planes[3])
{
  for (guint c = 0; c < 3; c++) {
    if (planes[c].ws == 0 && planes[c].hs == 0)
      blend_full (p, &planes[c], c);
    else
      blend_subsampled (p, &planes[c], c);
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
