/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-jaw-warp.c: the background's jaw moved to the pasted mouth's. */
#include "th-jaw-warp.h"

#include <math.h>
#include <string.h>

/* The field's extent, in D (the background's mouth-centre-to-chin distance):
 * from the nose's base (0.45 D above the mouth centre) it grows to 1 at 0.15 D
 * above the chin, holds to 0.2 D below it (so the chin's edge moves by the whole
 * difference), then falls back to 0 over 0.6 D of the neck; sideways it is whole
 * within 0.55 D of the chin's line and gone at 1.3 D, past the jaw's angles. The
 * slopes, 1.5 / (length in D) x TH_JAW_WARP_MAX_MOVE, stay under 1: no fold. */
#define FIELD_TOP 0.45f
#define FIELD_HOLD_ABOVE 0.15f
#define FIELD_HOLD_BELOW 0.2f
#define FIELD_NECK 0.6f
#define FIELD_HALF_IN 0.55f
#define FIELD_HALF_OUT 1.3f

static inline float
smoothstep01 (float t)
{
  t = CLAMP (t, 0.f, 1.f);
  return t * t * (3.f - 2.f * t);
}

static gboolean
invert (const float a[6], float inv[6])
{
  double det = (double) a[0] * a[4] - (double) a[1] * a[3];
  if (!(fabs (det) > 1e-9))
    return FALSE;
  inv[0] = (float) (a[4] / det);
  inv[1] = (float) (-a[1] / det);
  inv[3] = (float) (-a[3] / det);
  inv[4] = (float) (a[0] / det);
  inv[2] = -(inv[0] * a[2] + inv[1] * a[5]);
  inv[5] = -(inv[3] * a[2] + inv[4] * a[5]);
  return TRUE;
}

gboolean
th_jaw_warp_init (ThJawWarp *w, const float placement[6], guint mw, guint mh,
                  const ThOutline *background, const ThOutline *target, gint frame_w,
                  gint frame_h)
{
  float du, dv, len, reach, corner_x[4], corner_y[4], mx, my;
  float fx0 = G_MAXFLOAT, fy0 = G_MAXFLOAT, fx1 = -G_MAXFLOAT, fy1 = -G_MAXFLOAT;

  g_return_val_if_fail (w != NULL && placement != NULL && background != NULL && target != NULL,
                        FALSE);
  memset (w, 0, sizeof *w);
  if (!th_outline_has_chin (background) || !th_outline_has_chin (target) || mw == 0 || mh == 0
      || frame_w <= 0 || frame_h <= 0)
    return FALSE;
  memcpy (w->affine, placement, sizeof w->affine);
  if (!invert (placement, w->inverse))
    return FALSE;
  w->cu = 0.5f * mw;
  w->cv = 0.5f * mh;
  w->chin_u = background->chin_u;
  w->chin_v = background->chin_v;
  w->d = background->chin_v - w->cv;
  /* a chin above the mouth's centre, or nearer than a tenth of the window: a
   * failed detection */
  if (!(w->d > 0.1f * mh))
    return FALSE;
  du = target->chin_u - background->chin_u;
  dv = target->chin_v - background->chin_v;
  len = hypotf (du, dv);
  if (len > TH_JAW_WARP_MAX_MOVE * w->d) {
    du *= TH_JAW_WARP_MAX_MOVE * w->d / len;
    dv *= TH_JAW_WARP_MAX_MOVE * w->d / len;
  }
  w->du = du;
  w->dv = dv;
  /* the move in frame pixels */
  mx = placement[0] * du + placement[1] * dv;
  my = placement[3] * du + placement[4] * dv;
  if (!(hypotf (mx, my) >= 0.05f))
    return FALSE;

  /* the frame box of the field's support, grown by the move and the kernel */
  {
    float cx = background->chin_u, u0 = cx - FIELD_HALF_OUT * w->d, u1 = cx + FIELD_HALF_OUT * w->d;
    float v0 = w->cv - FIELD_TOP * w->d, v1 = w->chin_v + (FIELD_HOLD_BELOW + FIELD_NECK) * w->d;
    const float us[4] = { u0, u1, u0, u1 }, vs[4] = { v0, v0, v1, v1 };
    for (int k = 0; k < 4; k++) {
      corner_x[k] = placement[0] * us[k] + placement[1] * vs[k] + placement[2];
      corner_y[k] = placement[3] * us[k] + placement[4] * vs[k] + placement[5];
      fx0 = MIN (fx0, corner_x[k]);
      fx1 = MAX (fx1, corner_x[k]);
      fy0 = MIN (fy0, corner_y[k]);
      fy1 = MAX (fy1, corner_y[k]);
    }
  }
  reach = fabsf (mx) + fabsf (my) + 2.f;
  w->x0 = (gint) CLAMP (floorf (fx0 - reach), 0, frame_w);
  w->y0 = (gint) CLAMP (floorf (fy0 - reach), 0, frame_h);
  w->x1 = (gint) CLAMP (ceilf (fx1 + reach), 0, frame_w);
  w->y1 = (gint) CLAMP (ceilf (fy1 + reach), 0, frame_h);
  return w->x1 > w->x0 && w->y1 > w->y0;
}

float
th_jaw_warp_weight (const ThJawWarp *w, float u, float v)
{
  float top = w->cv - FIELD_TOP * w->d, full = w->chin_v - FIELD_HOLD_ABOVE * w->d;
  float hold = w->chin_v + FIELD_HOLD_BELOW * w->d, side = fabsf (u - w->chin_u), wv, wh;

  if (v <= top || v >= hold + FIELD_NECK * w->d)
    return 0.f;
  wv = v < full ? smoothstep01 ((v - top) / (full - top))
                : 1.f - smoothstep01 ((v - hold) / (FIELD_NECK * w->d));
  wh = 1.f - smoothstep01 ((side - FIELD_HALF_IN * w->d) / ((FIELD_HALF_OUT - FIELD_HALF_IN) * w->d));
  return wv * wh;
}

void
th_jaw_warp_displacement (const ThJawWarp *w, float x, float y, float *dx, float *dy)
{
  float u = w->inverse[0] * x + w->inverse[1] * y + w->inverse[2];
  float v = w->inverse[3] * x + w->inverse[4] * y + w->inverse[5];
  float k = th_jaw_warp_weight (w, u, v);
  *dx = k * (w->affine[0] * w->du + w->affine[1] * w->dv);
  *dy = k * (w->affine[3] * w->du + w->affine[4] * w->dv);
}

static inline void
catmull_rom (float t, float k[4])
{
  float t2 = t * t, t3 = t2 * t;
  k[0] = 0.5f * (-t3 + 2.f * t2 - t);
  k[1] = 0.5f * (3.f * t3 - 5.f * t2 + 2.f);
  k[2] = 0.5f * (-3.f * t3 + 4.f * t2 + t);
  k[3] = 0.5f * (t3 - t2);
}

static void
warp_plane (const ThJawWarp *w, const ThPlane *p, GByteArray *scratch)
{
  const float sx_scale = (float) (1 << p->ws), sy_scale = (float) (1 << p->hs);
  float mx = fabsf (w->affine[0] * w->du + w->affine[1] * w->dv);
  float my = fabsf (w->affine[3] * w->du + w->affine[4] * w->dv);
  /* the samples written, and the copy they read (the move and the kernel more) */
  gint s0 = w->x0 >> p->ws, s1 = MIN ((w->x1 + (1 << p->ws) - 1) >> p->ws, p->width);
  gint t0 = w->y0 >> p->hs, t1 = MIN ((w->y1 + (1 << p->hs) - 1) >> p->hs, p->height);
  gint cx0 = MAX (0, s0 - (gint) ceilf (mx / sx_scale) - 2);
  gint cy0 = MAX (0, t0 - (gint) ceilf (my / sy_scale) - 2);
  gint cx1 = MIN (p->width, s1 + (gint) ceilf (mx / sx_scale) + 2);
  gint cy1 = MIN (p->height, t1 + (gint) ceilf (my / sy_scale) + 2);
  gint cw = cx1 - cx0, ch = cy1 - cy0;
  guint8 *copy;

  if (s1 <= s0 || t1 <= t0 || cw <= 0 || ch <= 0)
    return;
  g_byte_array_set_size (scratch, (guint) (cw * ch));
  copy = scratch->data;
  for (gint y = 0; y < ch; y++) {
    const guint8 *row = p->data + (gsize) (cy0 + y) * p->stride + (gsize) cx0 * p->pstride;
    for (gint x = 0; x < cw; x++)
      copy[(gsize) y * cw + x] = row[(gsize) x * p->pstride];
  }

  for (gint sy = t0; sy < t1; sy++) {
    guint8 *row = p->data + (gsize) sy * p->stride;
    for (gint sx = s0; sx < s1; sx++) {
      float dx, dy, fx, fy, kx[4], ky[4], acc = 0.f;
      gint ix, iy;
      th_jaw_warp_displacement (w, (sx + 0.5f) * sx_scale, (sy + 0.5f) * sy_scale, &dx, &dy);
      if (fabsf (dx) + fabsf (dy) < 0.01f)
        continue;
      /* the source, in samples of this plane and of the copy */
      fx = sx - dx / sx_scale - cx0;
      fy = sy - dy / sy_scale - cy0;
      ix = (gint) floorf (fx);
      iy = (gint) floorf (fy);
      catmull_rom (fx - ix, kx);
      catmull_rom (fy - iy, ky);
      for (gint j = 0; j < 4; j++) {
        gint yy = CLAMP (iy - 1 + j, 0, ch - 1);
        const guint8 *src = copy + (gsize) yy * cw;
        float racc = 0.f;
        for (gint i = 0; i < 4; i++)
          racc += kx[i] * src[CLAMP (ix - 1 + i, 0, cw - 1)];
        acc += ky[j] * racc;
      }
      row[(gsize) sx * p->pstride] = (guint8) CLAMP (lrintf (acc), 0, 255);
    }
  }
}

void
th_jaw_warp_apply (const ThJawWarp *w, const ThPlane *planes, guint n_planes,
                   GByteArray *scratch)
{
  g_return_if_fail (w != NULL && planes != NULL && scratch != NULL);
  for (guint i = 0; i < n_planes; i++)
    warp_plane (w, &planes[i], scratch);
}
