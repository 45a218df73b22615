/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-warp.c: the mouth image resampled into the patch, in one step.
 *
 * Two loops compute the same resampling: axis-aligned placements (no rotation,
 * the common case of a placement from the properties) filter rows, then
 * columns, so that each output pixel costs 2 x taps instead of taps^2; any
 * other placement samples each pixel with the full 2-D tensor kernel. */
#include "th-warp.h"

#include <math.h>
#include <string.h>

/* the widest shrink the kernel follows, and so the most taps per axis */
#define MAX_STRETCH 8.f
#define MAX_TAPS 48
/* Lanczos-3 table: samples per source pixel */
#define LANCZOS_RES 1024

const char *
th_warp_kernel_name (ThWarpKernel kernel)
{
  switch (kernel) {
    case TH_WARP_BILINEAR: return "bilinear";
    case TH_WARP_BICUBIC: return "bicubic";
    case TH_WARP_LANCZOS3: return "lanczos3";
  }
  return "?";
}

static float
kernel_radius (ThWarpKernel kernel)
{
  switch (kernel) {
    case TH_WARP_BILINEAR: return 1.f;
    case TH_WARP_BICUBIC: return 2.f;
    case TH_WARP_LANCZOS3: return 3.f;
  }
  return 1.f;
}

static double
sinc (double x)
{
  return x == 0.0 ? 1.0 : sin (G_PI * x) / (G_PI * x);
}

/* sinc (x) sinc (x / 3) on [0, 3], exactly 0 at whole numbers but 0 */
static const float *
lanczos_table (void)
{
  static float table[3 * LANCZOS_RES + 2];
  static gsize done = 0;

  if (g_once_init_enter (&done)) {
    for (guint i = 0; i <= 3 * LANCZOS_RES + 1; i++) {
      double x = (double) i / LANCZOS_RES;
      table[i] = i % LANCZOS_RES == 0 && i > 0 ? 0.f
                 : x >= 3.0 ? 0.f : (float) (sinc (x) * sinc (x / 3.0));
    }
    g_once_init_leave (&done, 1);
  }
  return table;
}

static inline float
weight (ThWarpKernel kernel, const float *lanczos, float x)
{
  x = fabsf (x);
  switch (kernel) {
    case TH_WARP_BILINEAR:
      return x < 1.f ? 1.f - x : 0.f;
    case TH_WARP_BICUBIC:
      if (x < 1.f)
        return (1.5f * x - 2.5f) * x * x + 1.f;
      if (x < 2.f)
        return ((-0.5f * x + 2.5f) * x - 4.f) * x + 2.f;
      return 0.f;
    case TH_WARP_LANCZOS3: {
      float t = x * LANCZOS_RES;
      gint i = (gint) t;
      if (i >= 3 * LANCZOS_RES)
        return 0.f;
      t -= i;
      return lanczos[i] + t * (lanczos[i + 1] - lanczos[i]);
    }
  }
  return 0.f;
}

float
th_warp_kernel_weight (ThWarpKernel kernel, float x)
{
  return weight (kernel, kernel == TH_WARP_LANCZOS3 ? lanczos_table () : NULL, x);
}

/* The taps of one axis: source samples FIRST .. FIRST + N - 1 (not yet clamped
 * to the image) with their normalized weights. */
typedef struct {
  gint first;
  guint n;
  float w[MAX_TAPS];
} Taps;

/* The kernel at source position POS (in sample indices: pixel centre i is at
 * i), stretched by STRETCH >= 1. */
static inline __attribute__ ((always_inline)) void
taps_at (ThWarpKernel kernel, const float *lanczos, float radius, float stretch, float pos,
         Taps *t)
{
  float reach = radius * stretch, sum = 0.f;

  t->first = (gint) floorf (pos - reach) + 1;
  t->n = MIN ((guint) (2.f * ceilf (reach)), MAX_TAPS);
  for (guint k = 0; k < t->n; k++) {
    t->w[k] = weight (kernel, lanczos, (t->first + (gint) k - pos) / stretch);
    sum += t->w[k];
  }
  if (sum != 0.f && sum != 1.f)
    for (guint k = 0; k < t->n; k++)
      t->w[k] /= sum;
}

static inline gint
clampi (gint v, gint hi)
{
  return v < 0 ? 0 : v > hi ? hi : v;
}

static inline float
stretch_of (double scale)
{
  /* scale: frame pixels per mouth pixel; a shrink widens the kernel */
  double f = scale > 0 && scale < 1.0 ? 1.0 / scale : 1.0;
  return (float) MIN (f, MAX_STRETCH);
}

/* th_color_transform_apply with the three components in the lanes of one
 * vector: the same products and sums, in the same order, per lane. */
typedef float Vec4 __attribute__ ((vector_size (16)));

typedef struct {
  Vec4 col[3], off;
} ColorMatrix4;

static void
color_matrix4 (const ThColorTransform *ct, ColorMatrix4 *m4)
{
  for (guint k = 0; k < 3; k++)
    m4->col[k] = (Vec4) { ct->m[0][k], ct->m[1][k], ct->m[2][k], 0.f };
  m4->off = (Vec4) { ct->off[0], ct->off[1], ct->off[2], 0.f };
}

static inline void
color_apply4 (const ColorMatrix4 *m4, const float rgb[3], float out[3])
{
  Vec4 v = m4->col[0] * rgb[0] + m4->col[1] * rgb[1] + m4->col[2] * rgb[2] + m4->off;
  memcpy (out, &v, 3 * sizeof (float));
}

/* color_apply4 of four pixels (12 floats, RGB RGB ..) at once: the three
 * output vectors hold the components of pixels 0 0 0 1, 1 1 2 2, 2 3 3 3,
 * their lanes the products and sums of color_apply4 in its order. */
typedef struct {
  Vec4 m[3][3], off[3]; /* output vector v: column k's coefficients, the offsets */
} ColorMatrix4x4;

static void
color_matrix4x4 (const ThColorTransform *ct, ColorMatrix4x4 *m)
{
  for (guint v = 0; v < 3; v++)
    for (guint l = 0; l < 4; l++) {
      guint c = (v * 4 + l) % 3; /* the output component of lane l */
      for (guint k = 0; k < 3; k++)
        m->m[v][k][l] = ct->m[c][k];
      m->off[v][l] = ct->off[c];
    }
}

static inline void
color_apply_4px (const ColorMatrix4x4 *m, const float *rgb, float *out)
{
  Vec4 a0, a1, a2, o[3];
  /* the pixels' R, G, B per lane of each output vector */
  memcpy (&a0, rgb, sizeof (a0));
  memcpy (&a1, rgb + 4, sizeof (a1));
  memcpy (&a2, rgb + 8, sizeof (a2));
  {
    Vec4 r0 = __builtin_shufflevector (a0, a0, 0, 0, 0, 3);
    Vec4 g0 = __builtin_shufflevector (a0, a1, 1, 1, 1, 4);
    Vec4 b0 = __builtin_shufflevector (a0, a1, 2, 2, 2, 5);
    Vec4 r1 = __builtin_shufflevector (a0, a1, 3, 3, 6, 6);
    Vec4 g1 = __builtin_shufflevector (a1, a1, 0, 0, 3, 3);
    Vec4 b1 = __builtin_shufflevector (a1, a2, 1, 1, 4, 4);
    Vec4 r2 = __builtin_shufflevector (a1, a2, 2, 5, 5, 5);
    Vec4 g2 = __builtin_shufflevector (a1, a2, 3, 6, 6, 6);
    Vec4 b2 = __builtin_shufflevector (a2, a2, 0, 3, 3, 3);
    o[0] = m->m[0][0] * r0 + m->m[0][1] * g0 + m->m[0][2] * b0 + m->off[0];
    o[1] = m->m[1][0] * r1 + m->m[1][1] * g1 + m->m[1][2] * b1 + m->off[1];
    o[2] = m->m[2][0] * r2 + m->m[2][1] * g2 + m->m[2][2] * b2 + m->off[2];
  }
  memcpy (out, o, sizeof (o));
}

/* One pixel of the general warp: the image sampled at (U, V) (sample indices)
 * with the taps of taps_at and the sums of the straightforward loops (a tap of
 * weight 0 adds an exact 0, so none is skipped), the three components in the
 * lanes of one vector. Inlined with KERNEL and STRETCH known, so that the
 * taps' loops unroll. */
static inline __attribute__ ((always_inline)) void
general_pixel (const Vec4 *img, guint mw, guint mh, ThWarpKernel kernel, const float *lanczos,
               float stretch, float u, float v, const ColorMatrix4 *m4, float *out)
{
  float radius = kernel_radius (kernel);
  guint xo[MAX_TAPS];
  Vec4 acc = { 0.f, 0.f, 0.f, 0.f };
  Taps tx, ty;

  taps_at (kernel, lanczos, radius, stretch, u, &tx);
  taps_at (kernel, lanczos, radius, stretch, v, &ty);
  for (guint c = 0; c < tx.n; c++)
    xo[c] = (guint) clampi (tx.first + (gint) c, (gint) mw - 1);
  for (guint r = 0; r < ty.n; r++) {
    const Vec4 *row = img + (gsize) clampi (ty.first + (gint) r, (gint) mh - 1) * mw;
    Vec4 h = { 0.f, 0.f, 0.f, 0.f };
    for (guint c = 0; c < tx.n; c++)
      h += tx.w[c] * row[xo[c]];
    acc += ty.w[r] * h;
  }
  {
    float rgb[4];
    memcpy (rgb, &acc, sizeof (rgb));
    color_apply4 (m4, rgb, out);
  }
}

typedef float Vec8 __attribute__ ((vector_size (32)));
typedef gint32 Vec8i __attribute__ ((vector_size (32)));

/* taps_at for bicubic with N taps (4 to 8: a stretch up to 2), the
 * weights in the lanes of one vector: the same distances and divisions per
 * lane, each lane weight ()'s branch for its distance, the sum taken in
 * taps_at's order. */
static inline __attribute__ ((always_inline)) void
bicubic_taps (float pos, float stretch, guint n, gint *first, Vec8 *out)
{
  gint f = (gint) floorf (pos - 2.f * stretch) + 1;
  Vec8i k = (Vec8i) { f, f + 1, f + 2, f + 3, f + 4, f + 5, f + 6, f + 7 };
  Vec8i used = (Vec8i) { 0, 1, 2, 3, 4, 5, 6, 7 } < (gint) n;
  Vec8 x = (__builtin_convertvector (k, Vec8) - pos) / stretch, near, far, w;
  float sum = 0.f;

  x = (Vec8) ((Vec8i) x & 0x7fffffff); /* fabsf */
  near = (1.5f * x - 2.5f) * x * x + 1.f;
  far = ((-0.5f * x + 2.5f) * x - 4.f) * x + 2.f;
  w = (Vec8) ((((Vec8i) near & (x < 1.f)) | ((Vec8i) far & ((x >= 1.f) & (x < 2.f)))) & used);
  for (guint l = 0; l < n; l++)
    sum += w[l];
  if (sum != 0.f && sum != 1.f)
    w = w / sum;
  *first = f;
  *out = w;
}

/* general_pixel for bicubic with N taps per axis: the same sums. */
static inline __attribute__ ((always_inline)) void
bicubic_pixel (const Vec4 *img, guint mw, guint mh, float stretch, guint n, float u, float v,
               const ColorMatrix4 *m4, float *out)
{
  gint fx, fy;
  Vec8 wx, wy;
  Vec4 acc = { 0.f, 0.f, 0.f, 0.f };
  guint xo[8];
  float rgb[4];

  bicubic_taps (u, stretch, n, &fx, &wx);
  bicubic_taps (v, stretch, n, &fy, &wy);
  for (guint c = 0; c < n; c++)
    xo[c] = (guint) clampi (fx + (gint) c, (gint) mw - 1);
  for (guint r = 0; r < n; r++) {
    const Vec4 *row = img + (gsize) clampi (fy + (gint) r, (gint) mh - 1) * mw;
    Vec4 h = { 0.f, 0.f, 0.f, 0.f };
    for (guint c = 0; c < n; c++)
      h += wx[c] * row[xo[c]];
    acc += wy[r] * h;
  }
  memcpy (rgb, &acc, sizeof (rgb));
  color_apply4 (m4, rgb, out);
}

/* The pixels of the mask; N: bicubic's taps per axis when 4 to 8 (else the
 * general loops). */
static inline __attribute__ ((always_inline)) void
general_rows (ThPatch *p, const Vec4 *img, guint mw, guint mh, const float affine[6],
              const double inv[4], ThWarpKernel kernel, const float *lanczos, float stretch,
              guint n, const ColorMatrix4 *m4)
{
  for (gint j = 0; j < p->h; j++) {
    double Y = p->y0 + j + 0.5 - affine[5];
    gint lo, hi;
    th_patch_row_span (p, j, &lo, &hi);
    for (gint i = lo; i < hi; i++) {
      gsize k = (gsize) j * p->w + i;
      double X = p->x0 + i + 0.5 - affine[2];
      float u, v;

      if (p->alpha[k] <= 0.f)
        continue;
      /* pixel centres of the image at integer + 0.5 */
      u = (float) (inv[0] * X + inv[1] * Y) - 0.5f;
      v = (float) (inv[2] * X + inv[3] * Y) - 0.5f;
      if (kernel == TH_WARP_BICUBIC && n >= 4 && n <= 8)
        bicubic_pixel (img, mw, mh, stretch, n, u, v, m4, p->val + k * 3);
      else
        general_pixel (img, mw, mh, kernel, lanczos, stretch, u, v, m4, p->val + k * 3);
    }
  }
}

/* Each pixel on its own: any affine placement. The image is read as floats,
 * a vector per pixel (each is read by up to taps^2 patch pixels). */
static void
warp_general (ThPatch *p, const guint8 *rgb, guint mw, guint mh, const float affine[6],
              const double inv[4], ThWarpKernel kernel, const ThColorTransform *ct)
{
  const float *lanczos = kernel == TH_WARP_LANCZOS3 ? lanczos_table () : NULL;
  float stretch = stretch_of (sqrt (fabs ((double) affine[0] * affine[4]
                                          - (double) affine[1] * affine[3])));
  gsize n_px = (gsize) mw * mh;
  Vec4 *img = g_new (Vec4, n_px);
  ColorMatrix4 m4;
  guint n;

  for (gsize q = 0; q < n_px; q++)
    img[q] = (Vec4) { rgb[q * 3], rgb[q * 3 + 1], rgb[q * 3 + 2], 0.f };
  color_matrix4 (ct, &m4);
  /* the common cases with the kernel and the number of taps as constants */
  n = MIN ((guint) (2.f * ceilf (kernel_radius (kernel) * stretch)), MAX_TAPS);
  if (kernel == TH_WARP_BICUBIC && n == 4)
    general_rows (p, img, mw, mh, affine, inv, TH_WARP_BICUBIC, NULL, 1.f, 4, &m4);
  else if (kernel == TH_WARP_BICUBIC && n == 6 && stretch <= 1.2f)
    /* the sixth tap is at least (5 - 2 stretch) / stretch > 2 away: its
     * weight is 0 (adds nothing, to the sum neither) */
    general_rows (p, img, mw, mh, affine, inv, TH_WARP_BICUBIC, NULL, stretch, 5, &m4);
  else if (kernel == TH_WARP_BICUBIC && n == 6)
    general_rows (p, img, mw, mh, affine, inv, TH_WARP_BICUBIC, NULL, stretch, 6, &m4);
  else if (kernel == TH_WARP_BICUBIC && n == 8)
    general_rows (p, img, mw, mh, affine, inv, TH_WARP_BICUBIC, NULL, stretch, 8, &m4);
  else if (kernel == TH_WARP_BILINEAR && stretch == 1.f)
    general_rows (p, img, mw, mh, affine, inv, TH_WARP_BILINEAR, NULL, 1.f, 0, &m4);
  else if (kernel == TH_WARP_LANCZOS3 && stretch == 1.f)
    general_rows (p, img, mw, mh, affine, inv, TH_WARP_LANCZOS3, lanczos, 1.f, 0, &m4);
  else
    general_rows (p, img, mw, mh, affine, inv, kernel, lanczos, stretch, 0, &m4);
  g_free (img);
}

/* No rotation: the same kernel applied to rows, then columns. */
static void
warp_separable (ThPatch *p, const guint8 *rgb, guint mw, guint mh, const float affine[6],
                ThWarpKernel kernel, const ThColorTransform *ct)
{
  const float *lanczos = kernel == TH_WARP_LANCZOS3 ? lanczos_table () : NULL;
  float radius = kernel_radius (kernel);
  Taps *cols = g_new (Taps, p->w), *rows = g_new (Taps, p->h);
  gint r_min = G_MAXINT, r_max = -1, n_rows;
  float *hor, *acc, *tap_w;
  guint *tap_start, *tap_off;
  ColorMatrix4 m4;
  ColorMatrix4x4 m44;
  Vec4 *rowv;

  for (gint i = 0; i < p->w; i++)
    taps_at (kernel, lanczos, radius, stretch_of (fabs (affine[0])),
             (float) ((p->x0 + i + 0.5 - affine[2]) / affine[0]) - 0.5f, &cols[i]);
  for (gint j = 0; j < p->h; j++) {
    Taps *t = &rows[j];
    gboolean any = FALSE;
    taps_at (kernel, lanczos, radius, stretch_of (fabs (affine[4])),
             (float) ((p->y0 + j + 0.5 - affine[5]) / affine[4]) - 0.5f, t);
    for (gint i = 0; i < p->w && !any; i++)
      any = p->alpha[(gsize) j * p->w + i] > 0.f;
    if (!any) {
      t->n = 0; /* no pixel of this row is drawn */
      continue;
    }
    for (guint r = 0; r < t->n; r++) {
      gint y = clampi (t->first + (gint) r, (gint) mh - 1);
      r_min = MIN (r_min, y);
      r_max = MAX (r_max, y);
    }
  }
  if (r_max < 0) {
    g_free (cols);
    g_free (rows);
    return;
  }

  /* the rows of the image the columns need, filtered horizontally */
  n_rows = r_max - r_min + 1;
  hor = g_new (float, (gsize) n_rows * p->w * 3 + 1);
  /* the columns' taps with a weight, their pixels in a row, packed */
  tap_start = g_new (guint, p->w + 1);
  tap_off = g_new (guint, (gsize) p->w * MAX_TAPS);
  tap_w = g_new (float, (gsize) p->w * MAX_TAPS);
  tap_start[0] = 0;
  for (gint i = 0; i < p->w; i++) {
    const Taps *t = &cols[i];
    guint n = tap_start[i];
    for (guint c = 0; c < t->n; c++)
      if (t->w[c] != 0.f) {
        tap_off[n] = (guint) clampi (t->first + (gint) c, (gint) mw - 1);
        tap_w[n++] = t->w[c];
      }
    tap_start[i + 1] = n;
  }
  /* each image row as a float vector per pixel (the same products as from
   * the bytes), filtered into hor a pixel's three components at a time */
  rowv = g_new (Vec4, mw);
  for (gint y = r_min; y <= r_max; y++) {
    const guint8 *row = rgb + (gsize) y * mw * 3;
    float *out = hor + (gsize) (y - r_min) * p->w * 3;
    for (guint q = 0; q < mw; q++)
      rowv[q] = (Vec4) { row[q * 3], row[q * 3 + 1], row[q * 3 + 2], 0.f };
    for (gint i = 0; i < p->w; i++, out += 3) {
      Vec4 h = { 0.f, 0.f, 0.f, 0.f };
      for (guint c = tap_start[i]; c < tap_start[i + 1]; c++)
        h += tap_w[c] * rowv[tap_off[c]];
      /* (16 bytes: the fourth lands on the next pixel, written next, or on
       * hor's padding) */
      memcpy (out, &h, sizeof (h));
    }
  }
  g_free (rowv);
  g_free (tap_start);
  g_free (tap_off);
  g_free (tap_w);
  /* the columns a row at a time (a loop over the row's floats that the
   * compiler vectorizes: the same sums as pixel by pixel), then the colour
   * transform of the row's pixels in the mask */
  acc = g_new (float, (gsize) p->w * 3);
  color_matrix4 (ct, &m4);
  color_matrix4x4 (ct, &m44);
  for (gint j = 0; j < p->h; j++) {
    const Taps *t = &rows[j];
    gint lo, hi;
    th_patch_row_span (p, j, &lo, &hi);
    if (lo >= hi)
      continue;
    {
      const float *h[MAX_TAPS];
      float w[MAX_TAPS];
      guint nz = 0;
      for (guint r = 0; r < t->n; r++)
        if (t->w[r] != 0.f) {
          w[nz] = t->w[r];
          h[nz++] = hor + (gsize) (clampi (t->first + (gint) r, (gint) mh - 1) - r_min) * p->w * 3;
        }
      if (nz == 4) {
        /* bicubic's four rows in one pass (the sums in the same order) */
        for (gsize e = (gsize) lo * 3; e < (gsize) hi * 3; e++)
          acc[e] = 0.f + w[0] * h[0][e] + w[1] * h[1][e] + w[2] * h[2][e] + w[3] * h[3][e];
      } else {
        for (gsize e = (gsize) lo * 3; e < (gsize) hi * 3; e++)
          acc[e] = 0.f;
        for (guint r = 0; r < nz; r++)
          for (gsize e = (gsize) lo * 3; e < (gsize) hi * 3; e++)
            acc[e] += w[r] * h[r][e];
      }
    }
    for (gint i = lo; i < hi; i++) {
      gsize k = (gsize) j * p->w + i;
      if (i + 4 <= hi && p->alpha[k] > 0.f && p->alpha[k + 1] > 0.f && p->alpha[k + 2] > 0.f
          && p->alpha[k + 3] > 0.f) {
        color_apply_4px (&m44, acc + (gsize) i * 3, p->val + k * 3);
        i += 3;
        continue;
      }
      if (p->alpha[k] > 0.f)
        color_apply4 (&m4, acc + (gsize) i * 3, p->val + k * 3);
    }
  }
  g_free (acc);
  g_free (hor);
  g_free (cols);
  g_free (rows);
}

TH_PIXEL_STEP gboolean
th_warp_patch (ThPatch *p, const guint8 *rgb, guint mw, guint mh, const float affine[6],
               ThWarpKernel kernel, const ThColorTransform *ct)
{
  double det = (double) affine[0] * affine[4] - (double) affine[1] * affine[3];
  double inv[4];

  g_return_val_if_fail (p != NULL && rgb != NULL && mw > 0 && mh > 0 && ct != NULL, FALSE);
  if (!(fabs (det) >= 1e-6))
    return FALSE;
  if (p->w <= 0 || p->h <= 0)
    return TRUE;
  if (affine[1] == 0.f && affine[3] == 0.f) {
    warp_separable (p, rgb, mw, mh, affine, kernel, ct);
    return TRUE;
  }
  inv[0] = affine[4] / det;
  inv[1] = -affine[1] / det;
  inv[2] = -affine[3] / det;
  inv[3] = affine[0] / det;
  warp_general (p, rgb, mw, mh, affine, inv, kernel, ct);
  return TRUE;
}
