/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-patch and th-blend: the box and its alignment, the elliptical
 * mask and its feather, blending into full-resolution, chroma-subsampled and
 * packed planes, the alpha plane. */
#include <math.h>
#include <string.h>

#include "th-blend.h"
#include "th-check.h"

#define MW 64
#define MH 48

START_TEST (test_box)
{
  /* 1:1 at (10.3, 20.7): the box covers [10.3, 74.3) x [20.7, 68.7) */
  const float a[6] = { 1, 0, 10.3f, 0, 1, 20.7f };
  const float far[6] = { 1, 0, 500, 0, 1, 20 };
  ThPatch p;

  th_patch_init (&p);
  ck_assert (th_patch_place (&p, a, MW, MH, 160, 120, 4.f, 1));
  ck_assert_int_eq (p.x0, 10);
  ck_assert_int_eq (p.y0, 20);
  ck_assert_int_eq (p.w, 65);
  ck_assert_int_eq (p.h, 49);
  /* aligned to 2 (4:2:0): even edges */
  ck_assert (th_patch_place (&p, a, MW, MH, 160, 120, 4.f, 2));
  ck_assert_int_eq (p.x0, 10);
  ck_assert_int_eq (p.y0, 20);
  ck_assert_int_eq (p.w % 2, 0);
  ck_assert_int_eq (p.h % 2, 0);
  ck_assert_int_ge (p.x0 + p.w, 75);
  /* clipped to the frame */
  ck_assert (th_patch_place (&p, a, MW, MH, 50, 40, 4.f, 1));
  ck_assert_int_eq (p.x0 + p.w, 50);
  ck_assert_int_eq (p.y0 + p.h, 40);
  /* nothing in the frame */
  ck_assert (!th_patch_place (&p, far, MW, MH, 160, 120, 4.f, 1));
  th_patch_clear (&p);
}
END_TEST

/* Inside the ellipse the mask is 1 deeper than the feather, 0 outside, and
 * rises smoothly (smoothstep of the distance to the edge) across the feather. */
START_TEST (test_mask_feather)
{
  /* 2x: the ellipse's half axes are 64 and 48 frame pixels, centre (100.5, 80.5),
   * the centre of pixel (100, 80) */
  const float a[6] = { 2, 0, 36.5f, 0, 2, 32.5f };
  const float feather = 8.f;
  ThPatch p;
  guint inner = 0, soft = 0;

  th_patch_init (&p);
  ck_assert (th_patch_place (&p, a, MW, MH, 320, 240, feather, 1));
  for (gint j = 0; j < p.h; j++)
    for (gint i = 0; i < p.w; i++) {
      gsize q = (gsize) j * p.w + i;
      double dx = (p.x0 + i + 0.5 - 100.5) / 64, dy = (p.y0 + j + 0.5 - 80.5) / 48;
      double r = sqrt (dx * dx + dy * dy);
      if (r >= 1.0) {
        ck_assert_float_eq (p.alpha[q], 0.f);
        continue;
      }
      if (r < 1.0 - 10.0 / 48) {
        ck_assert_float_eq (p.alpha[q], 1.f);
        inner++;
      }
      if (fabs (dy) < 1e-9 && p.dist[q] < feather) {
        /* on the horizontal axis the distance is exact: 64 (1 - r) */
        double d = 64 * (1 - r), t = d / feather;
        ck_assert_double_eq_tol (p.dist[q], d, 1e-3);
        ck_assert_double_eq_tol (p.alpha[q], t * t * (3 - 2 * t), 1e-4);
        soft++;
      }
    }
  ck_assert_uint_gt (inner, 5000);
  ck_assert_uint_eq (soft, 2 * 7); /* 57 .. 63 pixels from the centre, both ways */
  th_patch_clear (&p);

  /* no feather: at most one pixel of antialiasing */
  th_patch_init (&p);
  ck_assert (th_patch_place (&p, a, MW, MH, 320, 240, 0.f, 1));
  for (gsize q = 0; q < (gsize) p.w * p.h; q++)
    if (p.alpha[q] > 0.f && p.alpha[q] < 1.f)
      ck_assert_float_le (p.dist[q], 0.5f + 1e-4f);
  th_patch_clear (&p);
}
END_TEST

/* P's box and mask are those of a fresh patch placed with these arguments. */
static void
assert_mask_as_fresh (const ThPatch *p, const float affine[6], guint mh, gint frame_w,
                      float feather, gint align)
{
  ThPatch fresh;

  th_patch_init (&fresh);
  ck_assert (th_patch_place (&fresh, affine, MW, mh, frame_w, 240, feather, align));
  ck_assert_int_eq (p->x0, fresh.x0);
  ck_assert_int_eq (p->y0, fresh.y0);
  ck_assert_int_eq (p->w, fresh.w);
  ck_assert_int_eq (p->h, fresh.h);
  ck_assert (memcmp (p->alpha, fresh.alpha, (gsize) p->w * p->h * sizeof (float)) == 0);
  ck_assert (memcmp (p->dist, fresh.dist, (gsize) p->w * p->h * sizeof (float)) == 0);
  ck_assert_uint_eq (p->n_ring, fresh.n_ring);
  ck_assert (memcmp (p->ring, fresh.ring, p->n_ring * sizeof (gint)) == 0);
  ck_assert_uint_eq (p->n_fit, fresh.n_fit);
  ck_assert (memcmp (p->fit, fresh.fit, p->n_fit * sizeof (gint)) == 0);
  th_patch_clear (&fresh);
}

/* The mask is computed once per placement: placing the same again keeps it,
 * a change of any argument recomputes it (as a fresh patch would have it), with
 * its ring and fit lists. */
START_TEST (test_mask_per_placement)
{
  const float a[6] = { 2.3f, 0, 30.4f, 0, 2.1f, 20.2f };
  const float b[6] = { 1.5f, 0.4f, 60.f, -0.4f, 1.5f, 40.f };
  ThPatch p;
  guint n_ring, n_fit;
  const gint *ring;

  th_patch_init (&p);
  ck_assert (th_patch_place (&p, a, MW, MH, 320, 240, 4.f, 2));
  /* the steps never touch the mask: a changed one stays changed when nothing moved */
  p.alpha[0] = 0.5f;
  ck_assert (th_patch_place (&p, a, MW, MH, 320, 240, 4.f, 2));
  ck_assert_float_eq (p.alpha[0], 0.5f);
  /* each argument on its own (each call changes one) */
  ck_assert (th_patch_place (&p, b, MW, MH, 320, 240, 4.f, 2));
  assert_mask_as_fresh (&p, b, MH, 320, 4.f, 2);
  ck_assert (th_patch_place (&p, a, MW, MH, 320, 240, 4.f, 2));
  assert_mask_as_fresh (&p, a, MH, 320, 4.f, 2);
  ck_assert (th_patch_place (&p, a, MW, MH, 320, 240, 2.f, 2));
  assert_mask_as_fresh (&p, a, MH, 320, 2.f, 2);
  ck_assert (th_patch_place (&p, a, MW, MH - 8, 320, 240, 2.f, 2));
  assert_mask_as_fresh (&p, a, MH - 8, 320, 2.f, 2);
  ck_assert (th_patch_place (&p, a, MW, MH - 8, 320, 240, 2.f, 1));
  assert_mask_as_fresh (&p, a, MH - 8, 320, 2.f, 1);
  ck_assert (th_patch_place (&p, a, MW, MH - 8, 120, 240, 2.f, 1));
  assert_mask_as_fresh (&p, a, MH - 8, 120, 2.f, 1);
  ck_assert (th_patch_place (&p, a, MW, MH, 320, 240, 4.f, 2));
  assert_mask_as_fresh (&p, a, MH, 320, 4.f, 2);
  /* the lists: every ring pixel of the mask, and only those */
  ring = th_patch_ring (&p, 4.f, &n_ring);
  ck_assert (ring != NULL);
  for (guint r = 0, k = 0; k < (guint) (p.w * p.h); k++)
    if (p.alpha[k] > 0.f && p.dist[k] <= th_patch_ring_width (4.f)) {
      ck_assert_uint_lt (r, n_ring);
      ck_assert_int_eq (ring[r++], (gint) k);
    }
  ck_assert (th_patch_fit (&p, 4.f, 320, 240, &n_fit) != NULL);
  ck_assert_uint_gt (n_fit, 100);
  /* another feather or frame: no lists (the steps scan instead) */
  ck_assert (th_patch_ring (&p, 3.f, &n_ring) == NULL);
  ck_assert (th_patch_fit (&p, 4.f, 321, 240, &n_fit) == NULL);
  /* nothing in the frame is remembered too */
  ck_assert (!th_patch_place (&p, (const float[6]) { 1, 0, 900, 0, 1, 20 }, MW, MH, 320, 240,
                              4.f, 2));
  ck_assert (th_patch_ring (&p, 4.f, &n_ring) == NULL);
  th_patch_clear (&p);
}
END_TEST

/* A patch of W x H pixels at (X0, Y0), value VAL everywhere, mask ALPHA. */
static void
solid_patch (ThPatch *p, gint x0, gint y0, gint w, gint h, const float val[3], float alpha)
{
  /* a little larger, then clipped by the frame's edge to exactly W x H */
  const float a[6] = { (w + 0.5f) / MW, 0, (float) x0, 0, (h + 0.5f) / MH, (float) y0 };

  th_patch_init (p);
  ck_assert (th_patch_place (p, a, MW, MH, x0 + w, y0 + h, 0.f, 1));
  ck_assert_int_eq (p->x0, x0);
  ck_assert_int_eq (p->y0, y0);
  ck_assert_int_eq (p->w, w);
  ck_assert_int_eq (p->h, h);
  for (gsize q = 0; q < (gsize) p->w * p->h; q++) {
    p->alpha[q] = alpha;
    memcpy (p->val + q * 3, val, 3 * sizeof (float));
  }
}

/* I420-like planes: Y at full resolution, U and V at half in both directions.
 * A patch at an odd offset covers some chroma samples partly. */
START_TEST (test_blend_subsampled)
{
  enum { FW = 16, FH = 12 };
  guint8 y[FW * FH], u[(FW / 2) * (FH / 2)], v[(FW / 2) * (FH / 2)];
  ThPlane planes[3] = {
    { y, FW, 1, FW, FH, 0, 0 },
    { u, FW / 2, 1, FW / 2, FH / 2, 1, 1 },
    { v, FW / 2, 1, FW / 2, FH / 2, 1, 1 },
  };
  const float val[3] = { 200.f, 40.f, 240.f };
  ThPatch p;

  memset (y, 100, sizeof (y));
  memset (u, 128, sizeof (u));
  memset (v, 128, sizeof (v));
  /* frame pixels x 3 .. 8, y 2 .. 7, fully opaque */
  solid_patch (&p, 3, 2, 6, 6, val, 1.f);
  th_blend_patch (&p, planes);
  for (gint j = 0; j < FH; j++)
    for (gint i = 0; i < FW; i++) {
      gboolean in = i >= 3 && i < 9 && j >= 2 && j < 8;
      ck_assert_int_eq (y[j * FW + i], in ? 200 : 100);
    }
  for (gint cy = 0; cy < FH / 2; cy++)
    for (gint cx = 0; cx < FW / 2; cx++) {
      /* covered pixels of the 2x2 block */
      gint n = 0;
      for (gint j = 2 * cy; j < 2 * cy + 2; j++)
        for (gint i = 2 * cx; i < 2 * cx + 2; i++)
          n += i >= 3 && i < 9 && j >= 2 && j < 8;
      ck_assert_int_eq (u[cy * (FW / 2) + cx], (gint) lrint (128 + n / 4.0 * (40 - 128)));
      ck_assert_int_eq (v[cy * (FW / 2) + cx], (gint) lrint (128 + n / 4.0 * (240 - 128)));
    }
  th_patch_clear (&p);
}
END_TEST

/* Packed RGBA: each component every 4 bytes; blending touches R, G, B only,
 * by alpha; the alpha plane gets the mask and 0 elsewhere. */
START_TEST (test_blend_packed_alpha)
{
  enum { FW = 10, FH = 8 };
  guint8 rgba[FW * FH * 4];
  ThPlane planes[4];
  const float val[3] = { 0.f, 100.f, 255.f };
  ThPatch p;

  for (guint c = 0; c < 4; c++)
    planes[c] = (ThPlane) { rgba + c, FW * 4, 4, FW, FH, 0, 0 };
  memset (rgba, 50, sizeof (rgba));
  solid_patch (&p, 2, 1, 4, 3, val, 0.5f);
  th_blend_patch (&p, planes);
  for (gint j = 0; j < FH; j++)
    for (gint i = 0; i < FW; i++) {
      const guint8 *px = rgba + (j * FW + i) * 4;
      gboolean in = i >= 2 && i < 6 && j >= 1 && j < 4;
      ck_assert_int_eq (px[0], in ? 25 : 50);
      ck_assert_int_eq (px[1], in ? 75 : 50);
      ck_assert_int_eq (px[2], in ? 153 : 50);
      ck_assert_int_eq (px[3], 50);
    }
  th_blend_write_alpha (&p, &planes[3]);
  for (gint j = 0; j < FH; j++)
    for (gint i = 0; i < FW; i++) {
      gboolean in = i >= 2 && i < 6 && j >= 1 && j < 4;
      ck_assert_int_eq (rgba[(j * FW + i) * 4 + 3], in ? 128 : 0);
      ck_assert_int_eq (rgba[(j * FW + i) * 4 + 1], in ? 75 : 50);
    }
  th_blend_write_alpha (NULL, &planes[3]);
  for (gint k = 0; k < FW * FH; k++)
    ck_assert_int_eq (rgba[k * 4 + 3], 0);
  th_patch_clear (&p);
}
END_TEST

/* Values beyond 0 .. 255 (the kernels' overshoot) are clamped. */
START_TEST (test_blend_clamps)
{
  guint8 y[4 * 4];
  ThPlane plane[3] = {
    { y, 4, 1, 4, 4, 0, 0 }, { y, 4, 1, 4, 4, 0, 0 }, { y, 4, 1, 4, 4, 0, 0 },
  };
  const float hot[3] = { 300.f, 300.f, 300.f }, cold[3] = { -40.f, -40.f, -40.f };
  ThPatch p;

  memset (y, 128, sizeof (y));
  solid_patch (&p, 0, 0, 2, 4, hot, 1.f);
  th_blend_patch (&p, plane);
  ck_assert_int_eq (y[0], 255);
  th_patch_clear (&p);
  solid_patch (&p, 2, 0, 2, 4, cold, 1.f);
  th_blend_patch (&p, plane);
  ck_assert_int_eq (y[3], 0);
  th_patch_clear (&p);
}
END_TEST

static Suite *
blend_suite (void)
{
  Suite *s = suite_create ("blend");
  TCase *tc = tcase_create ("general");

  tcase_add_test (tc, test_box);
  tcase_add_test (tc, test_mask_feather);
  tcase_add_test (tc, test_mask_per_placement);
  tcase_add_test (tc, test_blend_subsampled);
  tcase_add_test (tc, test_blend_packed_alpha);
  tcase_add_test (tc, test_blend_clamps);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (blend_suite)
