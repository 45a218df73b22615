/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-color-match and th-sharpness: the pull-push membrane, colour
 * matching that removes a seam, detail matching that restores a blurred
 * patch's sharpness without over-sharpening, and the Laplacian focus measure. */
#include <math.h>
#include <string.h>

#include "th-blend.h"
#include "th-check.h"
#include "th-color-match.h"
#include "th-sharpness.h"
#include "th-warp.h"

#define MW 64
#define MH 48
#define FW 160
#define FH 120

/* ---- pull-push ----------------------------------------------------------- */

/* Known on the border of a square: the inside is filled, smoothly, between the
 * border's values; known samples stay as they are. */
START_TEST (test_pull_push_membrane)
{
  enum { N = 32 };
  float d[N * N * 3], wt[N * N];

  for (guint pass = 0; pass < 2; pass++) {
    for (gint j = 0; j < N; j++)
      for (gint i = 0; i < N; i++) {
        gsize k = (gsize) j * N + i;
        gboolean border = i == 0 || j == 0 || i == N - 1 || j == N - 1;
        /* pass 0: a constant; pass 1: a ramp 10 .. 72 along x */
        float v = pass == 0 ? 42.f : 10.f + 2.f * i;
        wt[k] = border ? 1.f : 0.f;
        for (guint c = 0; c < 3; c++)
          d[k * 3 + c] = border ? v + c : -999.f;
      }
    th_pull_push (d, wt, N, N);
    for (gint j = 0; j < N; j++)
      for (gint i = 0; i < N; i++) {
        gsize k = (gsize) j * N + i;
        gboolean border = i == 0 || j == 0 || i == N - 1 || j == N - 1;
        ck_assert_float_eq (wt[k], 1.f);
        for (guint c = 0; c < 3; c++) {
          float v = pass == 0 ? 42.f : 10.f + 2.f * i;
          if (border || pass == 0)
            ck_assert_float_eq_tol (d[k * 3 + c], v + c, 1e-3f);
          else
            /* between the extremes, and near the linear interpolation */
            ck_assert_msg (d[k * 3 + c] >= 10.f + c && d[k * 3 + c] <= 72.f + c
                           && fabsf (d[k * 3 + c] - (v + c)) < 12.f,
                           "(%d, %d): %.1f for %.1f", i, j, d[k * 3 + c], v + c);
        }
      }
  }
  /* nothing known: nothing changes */
  for (gsize k = 0; k < N * N; k++) {
    wt[k] = 0.f;
    d[k * 3] = d[k * 3 + 1] = d[k * 3 + 2] = 7.f;
  }
  th_pull_push (d, wt, N, N);
  ck_assert_float_eq (d[5 * 3], 7.f);
}
END_TEST

/* ---- colour matching ------------------------------------------------------ */

typedef struct {
  guint8 rgb[FW * FH * 3];
  ThPlane planes[3];
} Frame;

static void
frame_init (Frame *f, double (*bg) (gint x, gint y, guint c))
{
  for (gint y = 0; y < FH; y++)
    for (gint x = 0; x < FW; x++)
      for (guint c = 0; c < 3; c++)
        f->rgb[(y * FW + x) * 3 + c] = (guint8) CLAMP (lrint (bg (x, y, c)), 0, 255);
  for (guint c = 0; c < 3; c++)
    f->planes[c] = (ThPlane) { f->rgb + c, FW * 3, 3, FW, FH, 0, 0 };
}

static double
shaded_skin (gint x, gint y, guint c)
{
  return (c == 0 ? 180 : c == 1 ? 130 : 110) + 0.4 * x - 0.3 * y;
}

static double
grain (gint x, gint y, guint c)
{
  guint32 h = (guint32) (x * 73856093u) ^ (guint32) (y * 19349663u) ^ (c * 83492791u);
  h ^= h >> 13;
  h *= 0x5bd1e995;
  h ^= h >> 15;
  return 128 + (gint) (h % 61) - 30;
}

/* The mouth image: a lip-like dark band on a flat skin far off the background's. */
static guint8 *
mouth_image (void)
{
  guint8 *img = g_malloc (MW * MH * 3);
  for (gint v = 0; v < MH; v++)
    for (gint u = 0; u < MW; u++)
      for (guint c = 0; c < 3; c++) {
        gboolean lips = abs (v - MH / 2) < 4 && abs (u - MW / 2) < 20;
        img[(v * MW + u) * 3 + c] = lips ? 60 : (c == 0 ? 120 : 90);
      }
  return img;
}

/* Mean absolute step between neighbours across the mask's edge minus the
 * background's own there: what a seam adds. */
static double
seam (const Frame *out, const Frame *bg, const ThPatch *p)
{
  double s_out = 0, s_bg = 0;
  guint n = 0;

  for (gint j = 0; j < p->h; j++)
    for (gint i = 0; i + 1 < p->w; i++) {
      gsize q = (gsize) j * p->w + i;
      gint x = p->x0 + i, y = p->y0 + j;
      /* a pixel pair that straddles the edge */
      if ((p->alpha[q] > 0.f) == (p->alpha[q + 1] > 0.f))
        continue;
      for (guint c = 0; c < 3; c++) {
        gsize a = (y * FW + x) * 3 + c, b = a + 3;
        s_out += fabs ((double) out->rgb[a] - out->rgb[b]);
        s_bg += fabs ((double) bg->rgb[a] - bg->rgb[b]);
      }
      n++;
    }
  ck_assert_uint_gt (n, 20);
  return (s_out - s_bg) / (3.0 * n);
}

static void
composite (Frame *f, ThPatch *p, const guint8 *mouth, gboolean match, float feather)
{
  const float a[6] = { 1.5f, 0, 32.2f, 0, 1.5f, 24.6f };
  ThColorTransform ct;

  th_color_transform_identity (&ct);
  th_patch_init (p);
  ck_assert (th_patch_place (p, a, MW, MH, FW, FH, feather, 1));
  ck_assert (th_warp_patch (p, mouth, MW, MH, a, TH_WARP_BICUBIC, &ct));
  if (match)
    th_color_match (p, f->planes, feather);
  th_blend_patch (p, f->planes);
}

START_TEST (test_color_match_seam)
{
  g_autofree guint8 *mouth = mouth_image ();
  static Frame bg, plain, matched;
  ThPatch p;
  double s_plain, s_matched;

  frame_init (&bg, shaded_skin);
  /* with a hard edge, so that what is not matched shows at once */
  frame_init (&plain, shaded_skin);
  composite (&plain, &p, mouth, FALSE, 0.f);
  s_plain = seam (&plain, &bg, &p);
  th_patch_clear (&p);
  frame_init (&matched, shaded_skin);
  composite (&matched, &p, mouth, TRUE, 0.f);
  s_matched = seam (&matched, &bg, &p);
  /* the mouth's dark lips stay dark: the match is a membrane, not a fill */
  {
    gint cx = (gint) (32.2f + 1.5f * MW / 2), cy = (gint) (24.6f + 1.5f * MH / 2);
    /* (12 frame pixels up is the mouth image's skin) */
    ck_assert_int_lt (matched.rgb[(cy * FW + cx) * 3] + 40, matched.rgb[((cy - 12) * FW + cx) * 3]);
  }
  th_patch_clear (&p);
  ck_assert_msg (s_plain > 20.0, "unmatched seam %.2f", s_plain);
  ck_assert_msg (s_matched < 1.0, "matched seam %.2f (unmatched %.2f)", s_matched, s_plain);
}
END_TEST

/* ---- sharpness ------------------------------------------------------------ */

/* Laplacian energy of the patch's red over its ring, as th_sharpness_match sees it. */
static double
ring_energy_patch (const ThPatch *p, float feather)
{
  float ring = th_patch_ring_width (feather);
  double e = 0;
  guint n = 0;

  for (gint j = 1; j + 1 < p->h; j++)
    for (gint i = 1; i + 1 < p->w; i++) {
      gsize q = (gsize) j * p->w + i;
      double l;
      if (p->alpha[q] <= 0.f || p->dist[q] > ring || p->alpha[q - 1] <= 0.f
          || p->alpha[q + 1] <= 0.f || p->alpha[q - p->w] <= 0.f || p->alpha[q + p->w] <= 0.f)
        continue;
      l = p->val[(q - 1) * 3] + p->val[(q + 1) * 3] + p->val[(q - p->w) * 3]
          + p->val[(q + p->w) * 3] - 4.0 * p->val[q * 3];
      e += l * l;
      n++;
    }
  return e / MAX (n, 1);
}

static double
ring_energy_frame (const Frame *f, const ThPatch *p, float feather)
{
  float ring = th_patch_ring_width (feather);
  double e = 0;
  guint n = 0;

  for (gint j = 1; j + 1 < p->h; j++)
    for (gint i = 1; i + 1 < p->w; i++) {
      gsize q = (gsize) j * p->w + i;
      gint x = p->x0 + i, y = p->y0 + j;
      const guint8 *px = f->rgb + (y * FW + x) * 3;
      double l;
      if (p->alpha[q] <= 0.f || p->dist[q] > ring || p->alpha[q - 1] <= 0.f
          || p->alpha[q + 1] <= 0.f || p->alpha[q - p->w] <= 0.f || p->alpha[q + p->w] <= 0.f)
        continue;
      l = (double) px[-3] + px[3] + px[-FW * 3] + px[FW * 3] - 4.0 * px[0];
      e += l * l;
      n++;
    }
  return e / MAX (n, 1);
}

/* The patch is the background's own grain, blurred: detail matching brings its
 * ring's Laplacian energy back to the background's. */
static void
grain_patch (ThPatch *p, const Frame *bg, float feather, gint blur_passes)
{
  const float a[6] = { 1, 0, 40, 0, 1, 30 };

  th_patch_init (p);
  ck_assert (th_patch_place (p, a, MW, MH, FW, FH, feather, 1));
  for (gint j = 0; j < p->h; j++)
    for (gint i = 0; i < p->w; i++)
      for (guint c = 0; c < 3; c++)
        p->val[((gsize) j * p->w + i) * 3 + c] = bg->rgb[((p->y0 + j) * FW + p->x0 + i) * 3 + c];
  for (gint pass = 0; pass < blur_passes; pass++) {
    /* 1-2-1 horizontally and vertically, in place through a copy */
    gsize n = (gsize) p->w * p->h * 3;
    float *t = g_memdup2 (p->val, n * sizeof (float));
    for (gint j = 1; j + 1 < p->h; j++)
      for (gint i = 1; i + 1 < p->w; i++)
        for (guint c = 0; c < 3; c++) {
          float s = 0;
          for (gint dj = -1; dj <= 1; dj++)
            for (gint di = -1; di <= 1; di++)
              s += (di ? 1 : 2) * (dj ? 1 : 2) * t[(((gsize) (j + dj)) * p->w + i + di) * 3 + c];
          p->val[((gsize) j * p->w + i) * 3 + c] = s / 16;
        }
    g_free (t);
  }
}

START_TEST (test_sharpness_restores)
{
  static Frame bg;
  const float luma[3] = { 1.f, 0.f, 0.f }, feather = 4.f;
  double before, after, target;
  ThPatch p;
  float k;

  frame_init (&bg, grain);
  grain_patch (&p, &bg, feather, 1);
  before = ring_energy_patch (&p, feather);
  target = ring_energy_frame (&bg, &p, feather);
  ck_assert_msg (before < 0.5 * target, "blurred %.1f, sharp %.1f", before, target);
  k = th_sharpness_match (&p, bg.planes, feather, luma, 10.f);
  after = ring_energy_patch (&p, feather);
  ck_assert_msg (k > 0.3f, "k %.2f", k);
  ck_assert_msg (fabs (after - target) < 0.02 * target, "after %.1f, target %.1f (before %.1f)",
                 after, target, before);
  th_patch_clear (&p);

  /* bounded: a heavy blur gets at most the bound */
  grain_patch (&p, &bg, feather, 4);
  k = th_sharpness_match (&p, bg.planes, feather, luma, TH_SHARPNESS_MAX_AMOUNT);
  ck_assert_float_eq (k, TH_SHARPNESS_MAX_AMOUNT);
  th_patch_clear (&p);
}
END_TEST

static double
flat (gint x, gint y, guint c)
{
  (void) x;
  (void) y;
  return 100 + c;
}

/* Never a blur, and nothing against a background with less detail. */
START_TEST (test_sharpness_never_blurs)
{
  static Frame bg, textured;
  const float luma[3] = { 0.299f, 0.587f, 0.114f }, feather = 4.f;
  ThPatch p;
  float *copy;
  gsize n;

  frame_init (&textured, grain);
  frame_init (&bg, flat);
  grain_patch (&p, &textured, feather, 0);
  n = (gsize) p.w * p.h * 3;
  copy = g_memdup2 (p.val, n * sizeof (float));
  /* a flat background: k = 0, the patch as it was */
  ck_assert_float_eq (th_sharpness_match (&p, bg.planes, feather, luma, 1.5f), 0.f);
  for (gsize q = 0; q < (gsize) p.w * p.h; q++)
    if (p.alpha[q] > 0.f)
      ck_assert_float_eq (p.val[q * 3], copy[q * 3]);
  /* the same detail: nothing to add (k ~ 0) */
  ck_assert_float_lt (th_sharpness_match (&p, textured.planes, feather, luma, 1.5f), 0.02f);
  g_free (copy);
  th_patch_clear (&p);
}
END_TEST

START_TEST (test_laplacian_variance)
{
  enum { N = 20 };
  guint8 img[N * N], mask[N * N];
  ThPlane plane = { img, N, 1, N, N, 0, 0 };
  guint n;

  /* a checkerboard of +-1 around 100: the Laplacian is -+8 */
  for (gint k = 0; k < N * N; k++)
    img[k] = ((k / N + k % N) & 1) ? 101 : 99;
  ck_assert_double_eq_tol (th_laplacian_variance (&plane, NULL, 0, &n), 64.0, 1e-9);
  ck_assert_uint_eq (n, (N - 2) * (N - 2));
  /* only the left half, flat up to one column beyond it (the neighbours) */
  memset (mask, 0, sizeof (mask));
  for (gint k = 0; k < N * N; k++) {
    if (k % N <= N / 2)
      img[k] = 77;
    if (k % N < N / 2)
      mask[k] = 1;
  }
  ck_assert_double_eq_tol (th_laplacian_variance (&plane, mask, N, &n), 0.0, 1e-9);
  ck_assert_uint_eq (n, (N / 2 - 1) * (N - 2));
  memset (mask, 0, sizeof (mask));
  ck_assert_double_eq (th_laplacian_variance (&plane, mask, N, &n), 0.0);
  ck_assert_uint_eq (n, 0);
}
END_TEST

static Suite *
color_match_suite (void)
{
  Suite *s = suite_create ("color-match");
  TCase *tc = tcase_create ("general");

  tcase_add_test (tc, test_pull_push_membrane);
  tcase_add_test (tc, test_color_match_seam);
  tcase_add_test (tc, test_sharpness_restores);
  tcase_add_test (tc, test_sharpness_never_blurs);
  tcase_add_test (tc, test_laplacian_variance);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (color_match_suite)
