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
  w->top = w->cv - FIELD_TOP * w->d;
  w->full = w->chin_v - FIELD_HOLD_ABOVE * w->d;
  w->hold = w->chin_v + FIELD_HOLD_BELOW * w->d;
  w->bottom = w->hold + FIELD_NECK * w->d;
  w->half_in = FIELD_HALF_IN * w->d;
  w->r_up = 1.f / (w->full - w->top);
  w->r_neck = 1.f / (FIELD_NECK * w->d);
  w->r_side = 1.f / ((FIELD_HALF_OUT - FIELD_HALF_IN) * w->d);
  /* the move in frame pixels */
  mx = placement[0] * du + placement[1] * dv;
  my = placement[3] * du + placement[4] * dv;
  if (!(hypotf (mx, my) >= TH_JAW_WARP_MIN_MOVE))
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

static inline float
weight_at (const ThJawWarp *w, float u, float v)
{
  float side, wv, wh;

  if (v <= w->top || v >= w->bottom)
    return 0.f;
  side = fabsf (u - w->chin_u) - w->half_in;
  if (side * w->r_side >= 1.f)
    return 0.f;
  wv = v < w->full ? smoothstep01 ((v - w->top) * w->r_up)
                   : 1.f - smoothstep01 ((v - w->hold) * w->r_neck);
  wh = 1.f - smoothstep01 (side * w->r_side);
  return wv * wh;
}

float
th_jaw_warp_weight (const ThJawWarp *w, float u, float v)
{
  return weight_at (w, u, v);
}

void
th_jaw_warp_displacement (const ThJawWarp *w, float x, float y, float *dx, float *dy)
{
  float u = w->inverse[0] * x + w->inverse[1] * y + w->inverse[2];
  float v = w->inverse[3] * x + w->inverse[4] * y + w->inverse[5];
  float k = weight_at (w, u, v);
  *dx = k * (w->affine[0] * w->du + w->affine[1] * w->dv);
  *dy = k * (w->affine[3] * w->du + w->affine[4] * w->dv);
}

/* Catmull-Rom weights at PHASES phases of a sample: a table lookup instead
 * of two cubics per sample and pass. */
#define PHASES 256
static float kernel_table[PHASES + 1][4];

static gpointer
init_kernel_table (gpointer data)
{
  for (int i = 0; i <= PHASES; i++) {
    float t = (float) i / PHASES, t2 = t * t, t3 = t2 * t;
    kernel_table[i][0] = 0.5f * (-t3 + 2.f * t2 - t);
    kernel_table[i][1] = 0.5f * (3.f * t3 - 5.f * t2 + 2.f);
    kernel_table[i][2] = 0.5f * (-3.f * t3 + 4.f * t2 + t);
    kernel_table[i][3] = 0.5f * (t3 - t2);
  }
  return NULL;
}

static inline const float *
kernel_at (float frac)
{
  return kernel_table[(int) (frac * PHASES + 0.5f)];
}

/* One plane in two 1-D passes, down the columns by dy then along the rows by dx
 * (each 4 taps, Catmull-Rom): for a displacement this smooth and small the
 * difference from the 2-D resampling is of second order, and it costs a
 * quarter. The copy of what is read (the samples written, grown by the move and
 * the kernel) and the vertical pass's result live in SCRATCH. */
static void
warp_plane (const ThJawWarp *w, const ThPlane *p, GByteArray *scratch)
{
  const float sx_scale = (float) (1 << p->ws), sy_scale = (float) (1 << p->hs);
  float mx = fabsf (w->affine[0] * w->du + w->affine[1] * w->dv);
  float my = fabsf (w->affine[3] * w->du + w->affine[4] * w->dv);
  gint s0 = w->x0 >> p->ws, s1 = MIN ((w->x1 + (1 << p->ws) - 1) >> p->ws, p->width);
  gint t0 = w->y0 >> p->hs, t1 = MIN ((w->y1 + (1 << p->hs) - 1) >> p->hs, p->height);
  gint cx0 = MAX (0, s0 - (gint) ceilf (mx / sx_scale) - 2);
  gint cy0 = MAX (0, t0 - (gint) ceilf (my / sy_scale) - 2);
  gint cx1 = MIN (p->width, s1 + (gint) ceilf (mx / sx_scale) + 2);
  gint cy1 = MIN (p->height, t1 + (gint) ceilf (my / sy_scale) + 2);
  gint cw = cx1 - cx0, ch = cy1 - cy0, bw = s1 - s0, bh = t1 - t0;
  gboolean sideways = mx >= 0.01f;
  const float move_x = w->affine[0] * w->du + w->affine[1] * w->dv;
  const float move_y = w->affine[3] * w->du + w->affine[4] * w->dv;
  guint8 *copy;
  float *dxs, *mid;

  if (bw <= 0 || bh <= 0 || cw <= 0 || ch <= 0)
    return;
  /* the copy (cw x ch bytes), then per sample of the box its dx (floats), then
   * the vertical pass over the copy's columns (floats, ch rows... only bh used) */
  g_byte_array_set_size (scratch, (guint) (cw * ch + 4 * ((gsize) bw * bh + (gsize) cw * bh) + 16));
  copy = scratch->data;
  dxs = (float *) (scratch->data + ((cw * ch + 15) & ~15));
  mid = dxs + (gsize) bw * bh;
  for (gint y = 0; y < ch; y++) {
    const guint8 *row = p->data + (gsize) (cy0 + y) * p->stride + (gsize) cx0 * p->pstride;
    guint8 *out = copy + (gsize) y * cw;
    if (p->pstride == 1)
      memcpy (out, row, (gsize) cw);
    else
      for (gint x = 0; x < cw; x++)
        out[x] = row[(gsize) x * p->pstride];
  }

  /* down the columns: mid (the copy's columns cx0 .. cx1, the box's rows) */
  for (gint sy = t0; sy < t1; sy++) {
    float *mrow = mid + (gsize) (sy - t0) * cw;
    float *drow = dxs + (gsize) (sy - t0) * bw;
    gint sx_first = MAX (s0 - 2, cx0);
    float fy0 = (sy + 0.5f) * sy_scale, fx0 = (sx_first + 0.5f) * sx_scale;
    /* u, v of the sample centres along the row: one step of the inverse each */
    float u = w->inverse[0] * fx0 + w->inverse[1] * fy0 + w->inverse[2];
    float v = w->inverse[3] * fx0 + w->inverse[4] * fy0 + w->inverse[5];
    const float du_step = w->inverse[0] * sx_scale, dv_step = w->inverse[3] * sx_scale;
    for (gint x = 0; x < cw; x++)
      mrow[x] = copy[(gsize) (sy - cy0) * cw + x];
    for (gint sx = sx_first; sx < MIN (s1 + 2, cx1); sx++, u += du_step, v += dv_step) {
      float dx, dy, fy, kw = weight_at (w, u, v);
      gint iy;
      const float *k;
      dx = kw * move_x;
      dy = kw * move_y;
      if (sx >= s0 && sx < s1)
        drow[sx - s0] = dx / sx_scale;
      if (fabsf (dy) < 0.01f)
        continue;
      fy = sy - dy / sy_scale - cy0;
      iy = (gint) floorf (fy);
      k = kernel_at (fy - iy);
      {
        const guint8 *c = copy + (sx - cx0);
        gint r0 = CLAMP (iy - 1, 0, ch - 1), r1 = CLAMP (iy, 0, ch - 1);
        gint r2 = CLAMP (iy + 1, 0, ch - 1), r3 = CLAMP (iy + 2, 0, ch - 1);
        mrow[sx - cx0] = k[0] * c[(gsize) r0 * cw] + k[1] * c[(gsize) r1 * cw]
                         + k[2] * c[(gsize) r2 * cw] + k[3] * c[(gsize) r3 * cw];
      }
    }
  }

  /* along the rows, into the plane */
  for (gint sy = t0; sy < t1; sy++) {
    const float *mrow = mid + (gsize) (sy - t0) * cw;
    const float *drow = dxs + (gsize) (sy - t0) * bw;
    guint8 *row = p->data + (gsize) sy * p->stride;
    for (gint sx = s0; sx < s1; sx++) {
      float v;
      if (sideways && fabsf (drow[sx - s0]) >= 0.01f) {
        float fx = sx - drow[sx - s0] - cx0;
        gint ix = (gint) floorf (fx);
        const float *k = kernel_at (fx - ix);
        v = k[0] * mrow[CLAMP (ix - 1, 0, cw - 1)] + k[1] * mrow[CLAMP (ix, 0, cw - 1)]
            + k[2] * mrow[CLAMP (ix + 1, 0, cw - 1)] + k[3] * mrow[CLAMP (ix + 2, 0, cw - 1)];
      } else {
        v = mrow[sx - cx0];
      }
      /* rounded without libm's lrintf (a call per sample) */
      row[(gsize) sx * p->pstride] = (guint8) (CLAMP (v, 0.f, 255.f) + 0.5f);
    }
  }
}

void
th_jaw_warp_apply (const ThJawWarp *w, const ThPlane *planes, guint n_planes,
                   GByteArray *scratch)
{
  static GOnce once = G_ONCE_INIT;

  g_return_if_fail (w != NULL && planes != NULL && scratch != NULL);
  g_once (&once, init_kernel_table, NULL);
  for (guint i = 0; i < n_planes; i++)
    warp_plane (w, &planes[i], scratch);
}
