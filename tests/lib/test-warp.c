/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-warp and th-color: kernel properties, exact copies at 1:1,
 * accuracy against an analytic image under scale and rotation, detail kept on a
 * half-pixel shift, no aliasing when shrinking, the colour components. */
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-warp.h"

#define MW 64
#define MH 48

static const ThWarpKernel kernels[] = { TH_WARP_BILINEAR, TH_WARP_BICUBIC, TH_WARP_LANCZOS3 };

/* A patch over the whole W x H frame, alpha 1 wherever the mouth lies. */
static void
place (ThPatch *p, const float a[6], gint w, gint h)
{
  th_patch_init (p);
  ck_assert (th_patch_place (p, a, MW, MH, w, h, 0.f, 1));
}

static guint8 *
image_new (double (*f) (double u, double v, guint c))
{
  guint8 *img = g_malloc (MW * MH * 3);
  for (guint v = 0; v < MH; v++)
    for (guint u = 0; u < MW; u++)
      for (guint c = 0; c < 3; c++)
        img[(v * MW + u) * 3 + c] = (guint8) CLAMP (lrint (f (u + 0.5, v + 0.5, c)), 0, 255);
  return img;
}

static double
noise (double u, double v, guint c)
{
  guint32 h = (guint32) (u * 7919 + v * 104729 + c * 1299709);
  h ^= h >> 13;
  h *= 0x5bd1e995;
  h ^= h >> 15;
  return h % 256;
}

static double
smooth (double u, double v, guint c)
{
  return 128 + 60 * sin (2 * G_PI * u / 16 + c) * cos (2 * G_PI * v / 12);
}

static double
stripes (double u, double v, guint c)
{
  (void) v;
  (void) c;
  /* period 4 pixels, 64 .. 192 */
  return 128 + 64 * sin (2 * G_PI * (u - 0.5) / 4 + G_PI / 4) * G_SQRT2;
}

static double
checker (double u, double v, guint c)
{
  (void) c;
  return (((gint) u + (gint) v) & 1) ? 200 : 56;
}

START_TEST (test_kernel_weights)
{
  for (guint k = 0; k < G_N_ELEMENTS (kernels); k++) {
    ck_assert_float_eq (th_warp_kernel_weight (kernels[k], 0.f), 1.f);
    for (gint n = 1; n <= 3; n++) {
      ck_assert_float_eq (th_warp_kernel_weight (kernels[k], (float) n), 0.f);
      ck_assert_float_eq (th_warp_kernel_weight (kernels[k], (float) -n), 0.f);
    }
    ck_assert_float_eq (th_warp_kernel_weight (kernels[k], 3.5f), 0.f);
  }
  /* bilinear and Catmull-Rom are partitions of unity */
  for (float t = 0.05f; t < 1.f; t += 0.1f) {
    double sum_l = 0, sum_c = 0;
    for (gint i = -2; i <= 3; i++) {
      sum_l += th_warp_kernel_weight (TH_WARP_BILINEAR, i - t);
      sum_c += th_warp_kernel_weight (TH_WARP_BICUBIC, i - t);
    }
    ck_assert_double_eq_tol (sum_l, 1.0, 1e-6);
    ck_assert_double_eq_tol (sum_c, 1.0, 1e-6);
  }
  ck_assert_str_eq (th_warp_kernel_name (TH_WARP_LANCZOS3), "lanczos3");
}
END_TEST

/* 1:1 at a whole-pixel offset copies the image exactly, with every kernel,
 * unrotated (separable loop) and turned by 90 degrees (the per-pixel loop). */
START_TEST (test_exact_copy)
{
  g_autofree guint8 *img = image_new (noise);
  ThColorTransform ct;
  th_color_transform_identity (&ct);

  for (guint k = 0; k < G_N_ELEMENTS (kernels); k++)
    for (guint turn = 0; turn < 2; turn++) {
      /* turned: (u, v) -> (100 - v, 20 + u) */
      const float straight[6] = { 1, 0, 10, 0, 1, 7 }, turned[6] = { 0, -1, 100, 1, 0, 20 };
      const float *a = turn ? turned : straight;
      ThPatch p;
      guint checked = 0;

      place (&p, a, 160, 120);
      ck_assert (th_warp_patch (&p, img, MW, MH, a, kernels[k], &ct));
      for (gint j = 0; j < p.h; j++)
        for (gint i = 0; i < p.w; i++) {
          gsize q = (gsize) j * p.w + i;
          gint x = p.x0 + i, y = p.y0 + j, u, v;
          if (p.alpha[q] <= 0.f)
            continue;
          u = turn ? y - 20 : x - 10;
          v = turn ? 100 - 1 - x : y - 7;
          ck_assert (u >= 0 && u < MW && v >= 0 && v < MH);
          for (guint c = 0; c < 3; c++)
            ck_assert_msg (fabsf (p.val[q * 3 + c] - img[(v * MW + u) * 3 + c]) < 1e-3f,
                           "%s turn %u (%d, %d) c %u: %.3f vs %u",
                           th_warp_kernel_name (kernels[k]), turn, x, y, c, p.val[q * 3 + c],
                           img[(v * MW + u) * 3 + c]);
          checked++;
        }
      ck_assert_uint_gt (checked, 2000);
      th_patch_clear (&p);
    }
}
END_TEST

/* RMS error against the analytic image at the mapped points, pixels well inside. */
static double
warp_error (ThWarpKernel kernel, const float a[6], double *max_err)
{
  g_autofree guint8 *img = image_new (smooth);
  double det = a[0] * a[4] - a[1] * a[3], sum = 0;
  ThColorTransform ct;
  ThPatch p;
  guint n = 0;

  th_color_transform_identity (&ct);
  place (&p, a, 320, 240);
  ck_assert (th_warp_patch (&p, img, MW, MH, a, kernel, &ct));
  *max_err = 0;
  for (gint j = 0; j < p.h; j++)
    for (gint i = 0; i < p.w; i++) {
      gsize q = (gsize) j * p.w + i;
      double X = p.x0 + i + 0.5 - a[2], Y = p.y0 + j + 0.5 - a[5];
      double u = (a[4] * X - a[1] * Y) / det, v = (-a[3] * X + a[0] * Y) / det;
      if (p.alpha[q] <= 0.f || u < 3 || v < 3 || u > MW - 3 || v > MH - 3)
        continue;
      for (guint c = 0; c < 3; c++) {
        double e = p.val[q * 3 + c] - smooth (u, v, c);
        sum += e * e;
        *max_err = MAX (*max_err, fabs (e));
        n++;
      }
    }
  th_patch_clear (&p);
  ck_assert_uint_gt (n, 3000);
  return sqrt (sum / n);
}

START_TEST (test_accuracy)
{
  /* 1.7x, turned by 20 degrees, at a fractional offset */
  double c = cos (20 * G_PI / 180) * 1.7, s = sin (20 * G_PI / 180) * 1.7, max_l, max_c, max_3;
  const float a[6] = { (float) c, (float) -s, 130.3f, (float) s, (float) c, 40.6f };
  double e_l = warp_error (TH_WARP_BILINEAR, a, &max_l);
  double e_c = warp_error (TH_WARP_BICUBIC, a, &max_c);
  double e_3 = warp_error (TH_WARP_LANCZOS3, a, &max_3);

  /* (measured: bilinear 1.17 RMS, 3.5 max; bicubic 0.24, 0.68; Lanczos-3 0.30,
   * 0.88; the image itself is rounded to whole levels) */
  ck_assert_msg (e_c < 0.5 && max_c < 1.5, "bicubic: RMS %.2f, max %.2f", e_c, max_c);
  ck_assert_msg (e_3 < 0.5 && max_3 < 1.5, "lanczos3: RMS %.2f, max %.2f", e_3, max_3);
  ck_assert_msg (e_c < 0.4 * e_l, "bicubic %.2f against bilinear %.2f", e_c, e_l);
}
END_TEST

/* Stripes of a 4-pixel period shifted by half a pixel: the contrast that stays. */
static double
shifted_contrast (ThWarpKernel kernel)
{
  g_autofree guint8 *img = image_new (stripes);
  const float a[6] = { 1, 0, 20.5f, 0, 1, 10 };
  double lo = 255, hi = 0;
  ThColorTransform ct;
  ThPatch p;

  th_color_transform_identity (&ct);
  place (&p, a, 160, 120);
  ck_assert (th_warp_patch (&p, img, MW, MH, a, kernel, &ct));
  for (gint i = 12; i < 52; i++) {
    /* the middle row, away from the image's edges */
    gsize q = (gsize) (24 + 10 - p.y0) * p.w + (20 + i - p.x0);
    lo = MIN (lo, p.val[q * 3]);
    hi = MAX (hi, p.val[q * 3]);
  }
  th_patch_clear (&p);
  /* against the sinusoid's full swing, which the shifted samples hit at its peaks */
  return (hi - lo) / (2 * 64 * G_SQRT2);
}

START_TEST (test_detail_kept)
{
  double l = shifted_contrast (TH_WARP_BILINEAR), c = shifted_contrast (TH_WARP_BICUBIC);
  double s = shifted_contrast (TH_WARP_LANCZOS3);

  /* bilinear: cos (pi / 4) = 0.71; Catmull-Rom 0.88; Lanczos-3 more */
  ck_assert_msg (l < 0.75, "bilinear keeps %.2f", l);
  ck_assert_msg (c > 0.85, "bicubic keeps %.2f", c);
  ck_assert_msg (s > c, "lanczos3 keeps %.2f, bicubic %.2f", s, c);
}
END_TEST

/* Shrinking a checkerboard (all Nyquist) by 2 gives its mean, not a pattern. */
START_TEST (test_shrink_no_alias)
{
  g_autofree guint8 *img = image_new (checker);
  const float a[6] = { 0.5f, 0, 30.25f, 0, 0.5f, 20.25f };
  ThColorTransform ct;

  th_color_transform_identity (&ct);
  for (guint k = 0; k < G_N_ELEMENTS (kernels); k++) {
    double sum = 0, sum2 = 0;
    guint n = 0;
    ThPatch p;
    place (&p, a, 160, 120);
    ck_assert (th_warp_patch (&p, img, MW, MH, a, kernels[k], &ct));
    for (gsize q = 0; q < (gsize) p.w * p.h; q++)
      if (p.alpha[q] >= 1.f) {
        sum += p.val[q * 3];
        sum2 += p.val[q * 3] * p.val[q * 3];
        n++;
      }
    ck_assert_uint_gt (n, 100);
    {
      double mean = sum / n, sd = sqrt (MAX (sum2 / n - mean * mean, 0.0));
      ck_assert_msg (fabs (mean - 128) < 3 && sd < 6, "%s: mean %.1f, sd %.1f",
                     th_warp_kernel_name (kernels[k]), mean, sd);
    }
    th_patch_clear (&p);
  }
}
END_TEST

START_TEST (test_ycbcr)
{
  static const int offset[3] = { 16, 128, 128 }, scale[3] = { 219, 224, 224 };
  const float white[3] = { 255, 255, 255 }, red[3] = { 255, 0, 0 };
  ThColorTransform ct;
  float out[3];

  th_color_transform_ycbcr (&ct, 0.299, 0.114, offset, scale);
  th_color_transform_apply (&ct, white, out);
  ck_assert_float_eq_tol (out[0], 235.f, 1e-3f);
  ck_assert_float_eq_tol (out[1], 128.f, 1e-3f);
  ck_assert_float_eq_tol (out[2], 128.f, 1e-3f);
  th_color_transform_apply (&ct, red, out);
  ck_assert_float_eq_tol (out[0], 16.f + 219.f * 0.299f, 1e-3f);
  ck_assert_float_eq_tol (out[2], 240.f, 1e-3f); /* Cr of pure red: the top */
}
END_TEST

START_TEST (test_singular)
{
  g_autofree guint8 *img = image_new (noise);
  const float flat[6] = { 1, 0, 10, 0, 0, 10 }, ok[6] = { 1, 0, 10, 0, 1, 10 };
  ThColorTransform ct;
  ThPatch p;

  th_color_transform_identity (&ct);
  th_patch_init (&p);
  ck_assert (!th_patch_place (&p, flat, MW, MH, 160, 120, 4.f, 1));
  ck_assert (th_patch_place (&p, ok, MW, MH, 160, 120, 4.f, 1));
  ck_assert (!th_warp_patch (&p, img, MW, MH, flat, TH_WARP_BICUBIC, &ct));
  th_patch_clear (&p);
}
END_TEST

/* The general warp as straightforward loops (the code it was before it was
 * made fast): the fast one must give the same floats, bit for bit. */
static void
reference_taps (ThWarpKernel kernel, float radius, float stretch, float pos, gint *first,
                guint *n, float w[48])
{
  float reach = radius * stretch, sum = 0.f;

  *first = (gint) floorf (pos - reach) + 1;
  *n = MIN ((guint) (2.f * ceilf (reach)), 48u);
  for (guint k = 0; k < *n; k++) {
    w[k] = th_warp_kernel_weight (kernel, (*first + (gint) k - pos) / stretch);
    sum += w[k];
  }
  if (sum != 0.f && sum != 1.f)
    for (guint k = 0; k < *n; k++)
      w[k] /= sum;
}

static void
reference_general (ThPatch *p, const guint8 *rgb, const float a[6], ThWarpKernel kernel,
                   const ThColorTransform *ct)
{
  double det = (double) a[0] * a[4] - (double) a[1] * a[3], scale = sqrt (fabs (det));
  double inv[4] = { a[4] / det, -a[1] / det, -a[3] / det, a[0] / det };
  float radius = kernel == TH_WARP_BILINEAR ? 1.f : kernel == TH_WARP_BICUBIC ? 2.f : 3.f;
  float stretch = (float) MIN (scale > 0 && scale < 1.0 ? 1.0 / scale : 1.0, 8.0);

  for (gint j = 0; j < p->h; j++)
    for (gint i = 0; i < p->w; i++) {
      gsize k = (gsize) j * p->w + i;
      double X = p->x0 + i + 0.5 - a[2], Y = p->y0 + j + 0.5 - a[5];
      float acc[3] = { 0.f, 0.f, 0.f }, wx[48], wy[48];
      gint fx, fy;
      guint nx, ny;
      if (p->alpha[k] <= 0.f)
        continue;
      reference_taps (kernel, radius, stretch, (float) (inv[0] * X + inv[1] * Y) - 0.5f, &fx,
                      &nx, wx);
      reference_taps (kernel, radius, stretch, (float) (inv[2] * X + inv[3] * Y) - 0.5f, &fy,
                      &ny, wy);
      for (guint r = 0; r < ny; r++) {
        const guint8 *row = rgb + (gsize) CLAMP (fy + (gint) r, 0, MH - 1) * MW * 3;
        float h[3] = { 0.f, 0.f, 0.f };
        if (wy[r] == 0.f)
          continue;
        for (guint c = 0; c < nx; c++) {
          const guint8 *s = row + (gsize) CLAMP (fx + (gint) c, 0, MW - 1) * 3;
          if (wx[c] == 0.f)
            continue;
          h[0] += wx[c] * s[0];
          h[1] += wx[c] * s[1];
          h[2] += wx[c] * s[2];
        }
        acc[0] += wy[r] * h[0];
        acc[1] += wy[r] * h[1];
        acc[2] += wy[r] * h[2];
      }
      th_color_transform_apply (ct, acc, p->val + k * 3);
    }
}

/* The separable warp (no rotation) as straightforward loops: each image row
 * filtered along x (taps of weight 0 skipped), then the columns along y, then
 * the colour transform. */
static void
reference_separable (ThPatch *p, const guint8 *rgb, const float a[6], ThWarpKernel kernel,
                     const ThColorTransform *ct)
{
  float radius = kernel == TH_WARP_BILINEAR ? 1.f : kernel == TH_WARP_BICUBIC ? 2.f : 3.f;
  float sx = (float) MIN (fabs (a[0]) < 1.0 ? 1.0 / fabs (a[0]) : 1.0, 8.0);
  float sy = (float) MIN (fabs (a[4]) < 1.0 ? 1.0 / fabs (a[4]) : 1.0, 8.0);
  g_autofree float *hor = g_new (float, (gsize) MH * p->w * 3);

  for (gint i = 0; i < p->w; i++) {
    float w[48];
    gint first;
    guint n;
    reference_taps (kernel, radius, sx, (float) ((p->x0 + i + 0.5 - a[2]) / a[0]) - 0.5f,
                    &first, &n, w);
    for (gint y = 0; y < MH; y++) {
      float h[3] = { 0.f, 0.f, 0.f };
      for (guint c = 0; c < n; c++) {
        const guint8 *s = rgb + ((gsize) y * MW + CLAMP (first + (gint) c, 0, MW - 1)) * 3;
        if (w[c] == 0.f)
          continue;
        h[0] += w[c] * s[0];
        h[1] += w[c] * s[1];
        h[2] += w[c] * s[2];
      }
      memcpy (hor + ((gsize) y * p->w + i) * 3, h, sizeof (h));
    }
  }
  for (gint j = 0; j < p->h; j++) {
    float w[48];
    gint first;
    guint n;
    reference_taps (kernel, radius, sy, (float) ((p->y0 + j + 0.5 - a[5]) / a[4]) - 0.5f,
                    &first, &n, w);
    for (gint i = 0; i < p->w; i++) {
      gsize k = (gsize) j * p->w + i;
      float acc[3] = { 0.f, 0.f, 0.f };
      if (p->alpha[k] <= 0.f)
        continue;
      for (guint r = 0; r < n; r++) {
        const float *h = hor + ((gsize) CLAMP (first + (gint) r, 0, MH - 1) * p->w + i) * 3;
        if (w[r] == 0.f)
          continue;
        acc[0] += w[r] * h[0];
        acc[1] += w[r] * h[1];
        acc[2] += w[r] * h[2];
      }
      th_color_transform_apply (ct, acc, p->val + k * 3);
    }
  }
}

START_TEST (test_separable_matches_reference)
{
  static const int offset[3] = { 16, 128, 128 }, scale[3] = { 219, 224, 224 };
  /* scale x, scale y, offsets: enlarging (the compositor benchmark's 5x),
   * near 1:1, shrinking, partly out of the frame */
  static const float placements[][4] = {
    { 2.5f, 2.5f, 0.3f, -10.2f }, { 1.0f, 1.0f, 20.5f, 10.25f }, { 1.37f, 1.2f, 30.7f, 20.1f },
    { 0.6f, 0.75f, 40.2f, 30.9f }, { 1.6f, 1.6f, -25.3f, 70.8f },
  };
  g_autofree guint8 *img = image_new (noise);
  guint compared = 0;

  for (guint t = 0; t < G_N_ELEMENTS (placements); t++)
    for (guint k = 0; k < G_N_ELEMENTS (kernels); k++) {
      const float a[6] = { placements[t][0], 0, placements[t][2], 0, placements[t][1],
                           placements[t][3] };
      ThColorTransform ct;
      ThPatch p, q;
      th_color_transform_ycbcr (&ct, 0.299, 0.114, offset, scale);
      th_patch_init (&p);
      th_patch_init (&q);
      ck_assert (th_patch_place (&p, a, MW, MH, 160, 120, 4.f, 2));
      ck_assert (th_patch_place (&q, a, MW, MH, 160, 120, 4.f, 2));
      ck_assert (th_warp_patch (&p, img, MW, MH, a, kernels[k], &ct));
      reference_separable (&q, img, a, kernels[k], &ct);
      for (gsize i = 0; i < (gsize) p.w * p.h; i++)
        if (p.alpha[i] > 0.f) {
          ck_assert_msg (memcmp (p.val + i * 3, q.val + i * 3, 3 * sizeof (float)) == 0,
                         "%s, placement %u, pixel %" G_GSIZE_FORMAT ": %.9g %.9g %.9g "
                         "against %.9g %.9g %.9g", th_warp_kernel_name (kernels[k]), t, i,
                         p.val[i * 3], p.val[i * 3 + 1], p.val[i * 3 + 2], q.val[i * 3],
                         q.val[i * 3 + 1], q.val[i * 3 + 2]);
          compared++;
        }
      th_patch_clear (&p);
      th_patch_clear (&q);
    }
  ck_assert_uint_gt (compared, 20000);
}
END_TEST

START_TEST (test_general_matches_reference)
{
  static const int offset[3] = { 16, 128, 128 }, scale[3] = { 219, 224, 224 };
  /* turned placements (the general path) shrinking (bicubic's 4, 5 of 6, 6, 8
   * and 10 taps), near 1:1 and enlarging, some partly out of the frame (the
   * image's edge pixels repeated) */
  static const double turns[][4] = {
    { 0.4, 10, 60.3, 50.7 }, { 0.93, -3, 41.1, 30.2 }, { 1.0, 2.5, 20.5, 10.5 },
    { 1.37, 7, 50.25, 40.75 }, { 2.2, -25, 30.6, 20.4 }, { 1.6, 40, -30.3, -12.8 },
    { 0.6, 15, 45.5, 35.2 }, { 0.974, 0.4, 25.1, 18.3 }, { 0.8, -8, 33.3, 27.9 },
    { 0.84, 5, 28.6, 22.2 },
  };
  g_autofree guint8 *img = image_new (noise);
  guint compared = 0;

  for (guint t = 0; t < G_N_ELEMENTS (turns); t++)
    for (guint k = 0; k < G_N_ELEMENTS (kernels); k++)
      for (guint y = 0; y < 2; y++) {
        double c = cos (turns[t][1] * G_PI / 180) * turns[t][0];
        double s = sin (turns[t][1] * G_PI / 180) * turns[t][0];
        const float a[6] = { (float) c, (float) -s, (float) turns[t][2],
                             (float) s, (float) c, (float) turns[t][3] };
        ThColorTransform ct;
        ThPatch p, q;
        if (y)
          th_color_transform_ycbcr (&ct, 0.299, 0.114, offset, scale);
        else
          th_color_transform_identity (&ct);
        th_patch_init (&p);
        th_patch_init (&q);
        ck_assert (th_patch_place (&p, a, MW, MH, 160, 120, 2.f, 2));
        ck_assert (th_patch_place (&q, a, MW, MH, 160, 120, 2.f, 2));
        ck_assert (th_warp_patch (&p, img, MW, MH, a, kernels[k], &ct));
        reference_general (&q, img, a, kernels[k], &ct);
        for (gsize i = 0; i < (gsize) p.w * p.h; i++)
          if (p.alpha[i] > 0.f) {
            ck_assert_msg (memcmp (p.val + i * 3, q.val + i * 3, 3 * sizeof (float)) == 0,
                           "%s, placement %u, pixel %" G_GSIZE_FORMAT ": %.9g %.9g %.9g "
                           "against %.9g %.9g %.9g", th_warp_kernel_name (kernels[k]), t, i,
                           p.val[i * 3], p.val[i * 3 + 1], p.val[i * 3 + 2], q.val[i * 3],
                           q.val[i * 3 + 1], q.val[i * 3 + 2]);
            compared++;
          }
        th_patch_clear (&p);
        th_patch_clear (&q);
      }
  ck_assert_uint_gt (compared, 20000);
}
END_TEST

static Suite *
warp_suite (void)
{
  Suite *s = suite_create ("warp");
  TCase *tc = tcase_create ("general");

  tcase_add_test (tc, test_kernel_weights);
  tcase_add_test (tc, test_exact_copy);
  tcase_add_test (tc, test_accuracy);
  tcase_add_test (tc, test_detail_kept);
  tcase_add_test (tc, test_shrink_no_alias);
  tcase_add_test (tc, test_ycbcr);
  tcase_add_test (tc, test_singular);
  tcase_add_test (tc, test_general_matches_reference);
  tcase_add_test (tc, test_separable_matches_reference);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (warp_suite)
