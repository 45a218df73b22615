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
    for (gint i = 0; i < p->w; i++, dst += plane->pstride, a++, v += 3)
      if (*a > 0.f)
        *dst = to_u8 (*dst + *a * (*v - *dst));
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
    for (gint cx = cx0; cx < cx1; cx++) {
      float sa = 0.f, sap = 0.f, a;
      guint8 *dst;
      for (gint y = (cy << plane->hs) - p->y0; y < ((cy + 1) << plane->hs) - p->y0; y++) {
        if (y < 0 || y >= p->h)
          continue;
        for (gint x = (cx << plane->ws) - p->x0; x < ((cx + 1) << plane->ws) - p->x0; x++) {
          gsize k;
          if (x < 0 || x >= p->w)
            continue;
          k = (gsize) y * p->w + x;
          if (p->alpha[k] > 0.f) {
            sa += p->alpha[k];
            sap += p->alpha[k] * p->val[k * 3 + c];
          }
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
