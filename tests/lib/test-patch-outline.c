/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th_patch_place_clipped: the mask stays inside the face's outline
 * (both sides, rotated placements, rows below the chin), the ring with it, an
 * unknown outline (or row) clips nothing, and a new outline is a new mask. */
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-patch.h"

#define MW 64
#define MH 48
#define FEATHER 4.f
#define MARGIN (TH_PATCH_OUTLINE_MARGIN + FEATHER)

/* 2x: the ellipse's half axes are 64 and 48 frame pixels around (100.5, 80.5);
 * mouth u maps to frame x = 2 u + 36.5, v to y = 2 v + 32.5 */
static const float scale2[6] = { 2, 0, 36.5f, 0, 2, 32.5f };

static void
outline_fill (ThOutline *o, float left, float right)
{
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    o->left[k] = left;
    o->right[k] = right;
  }
}

static guint
count_alpha (const ThPatch *p)
{
  guint n = 0;
  for (gsize q = 0; q < (gsize) p->w * p->h; q++)
    n += p->alpha[q] > 0.f;
  return n;
}

/* The outline at u = 12 and 50 (frame x 60.5 and 136.5) cuts the ellipse on
 * both sides: nothing of the mask within the margin of it or beyond, all of it
 * still there in between, and the distance is the one to the inset outline. */
START_TEST (test_clip_both_sides)
{
  ThOutline o;
  ThPatch p, plain;
  guint cut_left = 0, cut_right = 0, inner = 0;

  outline_fill (&o, 12.f, 50.f);
  th_patch_init (&p);
  th_patch_init (&plain);
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 1, &o));
  ck_assert (th_patch_place (&plain, scale2, MW, MH, 320, 240, FEATHER, 1));
  ck_assert_int_eq (p.x0, plain.x0);
  ck_assert_int_eq (p.w, plain.w);
  for (gint j = 0; j < p.h; j++)
    for (gint i = 0; i < p.w; i++) {
      gsize q = (gsize) j * p.w + i;
      float x = p.x0 + i + 0.5f;
      if (x - 60.5f <= MARGIN || 136.5f - x <= MARGIN) {
        ck_assert_msg (p.alpha[q] == 0.f && p.dist[q] < 0.f, "pixel (%d, %d) is beyond the outline",
                       p.x0 + i, p.y0 + j);
        if (plain.alpha[q] > 0.f)
          (*(x < 100.f ? &cut_left : &cut_right))++;
        continue;
      }
      /* the clip never adds to the ellipse */
      ck_assert_float_le (p.alpha[q], plain.alpha[q]);
      if (p.y0 + j == 80) {
        /* on the centre row the edge is vertical: the distance is exact */
        float d = MIN (x - 60.5f, 136.5f - x) - MARGIN;
        if (d < FEATHER) {
          float t = d / FEATHER;
          ck_assert_float_eq_tol (p.dist[q], d, 1e-3f);
          ck_assert_float_eq_tol (p.alpha[q], t * t * (3 - 2 * t), 1e-4f);
        }
      }
      if (fabs (x - 98.5f) < 20 && abs (p.y0 + j - 80) < 20)
        inner += p.alpha[q] == 1.f;
    }
  /* the ellipse reached beyond the outline on both sides */
  ck_assert_uint_gt (cut_left, 200);
  ck_assert_uint_gt (cut_right, 200);
  ck_assert_uint_eq (inner, 39 * 39);
  th_patch_clear (&p);
  th_patch_clear (&plain);
}
END_TEST

/* Rotated by 20 degrees and a slanted outline (the jaw of a turned head): v
 * changes along each row, and still no pixel of the mask comes within the
 * margin of the outline (measured along u: the distance across is no more). */
START_TEST (test_clip_rotated)
{
  const double a = 20 * G_PI / 180, k = 2.2;
  const float affine[6] = { (float) (k * cos (a)), (float) (-k * sin (a)), 120.f,
                            (float) (k * sin (a)), (float) (k * cos (a)), 40.f };
  ThOutline o;
  ThPatch p, plain;
  double det = (double) affine[0] * affine[4] - (double) affine[1] * affine[3];
  guint cut = 0, kept = 0;

  for (guint r = 0; r < TH_OUTLINE_ROWS; r++) {
    o.left[r] = 4.f + 2.f * r;     /* the jaw slants inwards towards the chin */
    o.right[r] = 56.f - 1.5f * r;
  }
  th_patch_init (&p);
  th_patch_init (&plain);
  ck_assert (th_patch_place_clipped (&p, affine, MW, MH, 320, 240, FEATHER, 1, &o));
  ck_assert (th_patch_place (&plain, affine, MW, MH, 320, 240, FEATHER, 1));
  for (gint j = 0; j < p.h; j++)
    for (gint i = 0; i < p.w; i++) {
      gsize q = (gsize) j * p.w + i;
      double X = p.x0 + i + 0.5 - affine[2], Y = p.y0 + j + 0.5 - affine[5];
      float u = (float) ((affine[4] * X - affine[1] * Y) / det);
      float v = (float) ((-affine[3] * X + affine[0] * Y) / det), l, r;
      ck_assert (th_outline_at (&o, MH, v, &l, &r));
      if (MIN (u - l, r - u) * k <= MARGIN) {
        ck_assert_float_eq (p.alpha[q], 0.f);
        cut += plain.alpha[q] > 0.f;
      } else if (p.alpha[q] > 0.f) {
        kept++;
      }
    }
  ck_assert_uint_gt (cut, 300);
  ck_assert_uint_gt (kept, 5000);
  th_patch_clear (&p);
  th_patch_clear (&plain);
}
END_TEST

/* The ring (where the matching steps measure the background) lies inside the
 * inset outline: it follows the cut instead of crossing the jaw. */
START_TEST (test_ring_inside)
{
  ThOutline o;
  ThPatch p, plain;
  guint n_ring = 0, n_plain = 0, on_cut = 0, crossing = 0;
  const gint *ring, *plain_ring;

  outline_fill (&o, 12.f, 50.f);
  th_patch_init (&p);
  th_patch_init (&plain);
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 1, &o));
  ck_assert (th_patch_place (&plain, scale2, MW, MH, 320, 240, FEATHER, 1));
  ring = th_patch_ring (&p, FEATHER, &n_ring);
  plain_ring = th_patch_ring (&plain, FEATHER, &n_plain);
  ck_assert (ring != NULL && plain_ring != NULL);
  for (guint r = 0; r < n_ring; r++) {
    float x = p.x0 + ring[r] % p.w + 0.5f;
    ck_assert_float_gt (x - 60.5f, MARGIN);
    ck_assert_float_gt (136.5f - x, MARGIN);
    ck_assert_float_le (p.dist[ring[r]], th_patch_ring_width (FEATHER));
    /* along the cut, not only the ellipse's own edge */
    on_cut += x - 60.5f < MARGIN + th_patch_ring_width (FEATHER);
  }
  for (guint r = 0; r < n_plain; r++) {
    float x = plain.x0 + plain_ring[r] % plain.w + 0.5f;
    crossing += x - 60.5f <= MARGIN;
  }
  ck_assert_uint_gt (on_cut, 100);
  ck_assert_uint_gt (crossing, 20); /* without the clip the ring crosses the outline */
  /* the fit and the deep runs hold only pixels of the clipped mask */
  ck_assert (th_patch_fit (&p, FEATHER, 320, 240, &n_ring) != NULL);
  for (guint r = 0; r < n_ring; r++)
    ck_assert_float_gt (p.alpha[p.fit[r]], 0.f);
  for (gint j = 0; j < p.h; j++)
    for (gint i = p.deep[2 * j]; i >= 0 && i < p.deep[2 * j + 1]; i++)
      ck_assert_float_gt (p.dist[(gsize) j * p.w + i], 2.f);
  th_patch_clear (&p);
  th_patch_clear (&plain);
}
END_TEST

static void
assert_same_mask (const ThPatch *p, const ThPatch *q)
{
  gsize n = (gsize) p->w * p->h;

  ck_assert_int_eq (p->x0, q->x0);
  ck_assert_int_eq (p->y0, q->y0);
  ck_assert_int_eq (p->w, q->w);
  ck_assert_int_eq (p->h, q->h);
  ck_assert (memcmp (p->alpha, q->alpha, n * sizeof (float)) == 0);
  ck_assert (memcmp (p->dist, q->dist, n * sizeof (float)) == 0);
  ck_assert_uint_eq (p->n_ring, q->n_ring);
  ck_assert (memcmp (p->ring, q->ring, p->n_ring * sizeof (gint)) == 0);
  ck_assert_uint_eq (p->n_fit, q->n_fit);
  ck_assert (memcmp (p->fit, q->fit, p->n_fit * sizeof (gint)) == 0);
  ck_assert (memcmp (p->deep, q->deep, (gsize) p->h * 2 * sizeof (gint)) == 0);
}

/* An unknown outline (NULL, all NaN) is the unclipped mask, bit for bit; in
 * an outline known on some rows only, the unknown ones are not clipped. */
START_TEST (test_unknown_outline)
{
  const float b[6] = { 1.5f, 0.4f, 60.f, -0.4f, 1.5f, 40.f };
  ThOutline o;
  ThPatch p, plain;
  guint top_clip = 0, bottom_clip = 0;

  th_patch_init (&p);
  th_patch_init (&plain);
  ck_assert (th_patch_place (&plain, b, MW, MH, 320, 240, FEATHER, 2));
  th_outline_unknown (&o);
  ck_assert (th_patch_place_clipped (&p, b, MW, MH, 320, 240, FEATHER, 2, &o));
  assert_same_mask (&p, &plain);
  th_patch_clear (&p); /* (a fresh one: the same mask from nothing) */
  ck_assert (th_patch_place_clipped (&p, b, MW, MH, 320, 240, FEATHER, 2, NULL));
  assert_same_mask (&p, &plain);

  /* rows 0 .. 3 unknown (v < 24: th_outline_at interpolates NaN into 3 .. 4),
   * rows 4 .. 7 cut at u = 12 and 50 */
  th_patch_clear (&p);
  outline_fill (&o, 12.f, 50.f);
  for (guint k = 0; k < 4; k++)
    o.left[k] = o.right[k] = NAN;
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 1, &o));
  ck_assert (th_patch_place (&plain, scale2, MW, MH, 320, 240, FEATHER, 1));
  for (gint j = 0; j < p.h; j++)
    for (gint i = 0; i < p.w; i++) {
      gsize q = (gsize) j * p.w + i;
      float v = (p.y0 + j + 0.5f - 32.5f) / 2;
      if (v < 3.5f * MH / TH_OUTLINE_ROWS)
        ck_assert_float_eq (p.alpha[q], plain.alpha[q]);
      if (p.alpha[q] != plain.alpha[q])
        (*(v < MH / 2.f ? &top_clip : &bottom_clip))++;
    }
  ck_assert_uint_eq (top_clip, 0);
  ck_assert_uint_gt (bottom_clip, 200);
  th_patch_clear (&p);
  th_patch_clear (&plain);
}
END_TEST

/* Rows 6 and 7 below the chin (left = right): from row 6's centre (v = 39,
 * frame y 110.5) down nothing is left, and row 5 .. 6 narrows towards it. */
START_TEST (test_row_without_face)
{
  ThOutline o;
  ThPatch p, plain;
  guint below = 0;

  outline_fill (&o, -10.f, 74.f); /* beyond the ellipse: clips only the chin rows */
  o.left[6] = o.right[6] = o.left[7] = o.right[7] = 32.f;
  th_patch_init (&p);
  th_patch_init (&plain);
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 1, &o));
  ck_assert (th_patch_place (&plain, scale2, MW, MH, 320, 240, FEATHER, 1));
  for (gint j = 0; j < p.h; j++)
    for (gint i = 0; i < p.w; i++) {
      gsize q = (gsize) j * p.w + i;
      float y = p.y0 + j + 0.5f;
      if (y >= 110.5f) {
        ck_assert_float_eq (p.alpha[q], 0.f);
        below += plain.alpha[q] > 0.f;
      } else if (y < 96.f - 2.f * (TH_PATCH_OUTLINE_MARGIN + FEATHER)) {
        /* above row 5's centre (v 33, y 96) the outline lies beyond the
         * ellipse, and more than the inset above where it starts to narrow
         * (nearer, the distance to its slant is smaller than the rows say) */
        ck_assert_float_eq (p.alpha[q], plain.alpha[q]);
      }
    }
  ck_assert_uint_gt (below, 1000);
  /* the steps read the 8 neighbours of a pixel deeper than 2 unchecked (the
   * outline's first-order distance was optimistic along the chin's slant) */
  for (gint j = 1; j + 1 < p.h; j++)
    for (gint i = 1; i + 1 < p.w; i++)
      if (p.dist[(gsize) j * p.w + i] > 2.f)
        for (gint dj = -1; dj <= 1; dj++)
          for (gint di = -1; di <= 1; di++)
            ck_assert_msg (p.alpha[(gsize) (j + dj) * p.w + i + di] > 0.f,
                           "pixel %d %d at %.2f from the edge, its neighbour %+d %+d outside", i,
                           j, p.dist[(gsize) j * p.w + i], di, dj);
  /* a row's span is empty there */
  for (gint j = 0; j < p.h; j++) {
    gint lo, hi;
    th_patch_row_span (&p, j, &lo, &hi);
    if (p.y0 + j + 0.5f >= 110.5f)
      ck_assert_int_eq (lo, hi);
  }
  /* no face on any row: no mask at all, still a patch */
  outline_fill (&o, 32.f, 32.f);
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 1, &o));
  ck_assert_uint_eq (count_alpha (&p), 0);
  ck_assert_uint_eq (p.n_ring, 0);
  th_patch_clear (&p);
  th_patch_clear (&plain);
}
END_TEST

/* The cache: the same placement and outline keep the mask, another outline
 * (or none) recomputes it as a fresh patch has it. */
START_TEST (test_cache_outline)
{
  ThOutline a, b;
  ThPatch p, fresh;
  guint n_a;

  outline_fill (&a, 12.f, 50.f);
  outline_fill (&b, 20.f, 44.f);
  th_patch_init (&p);
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 2, &a));
  p.alpha[0] = 0.5f; /* kept when nothing changed */
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 2, &a));
  ck_assert_float_eq (p.alpha[0], 0.5f);
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 2, &b));
  th_patch_init (&fresh);
  ck_assert (th_patch_place_clipped (&fresh, scale2, MW, MH, 320, 240, FEATHER, 2, &b));
  assert_same_mask (&p, &fresh);
  {
    /* and it is another mask than A's */
    ThPatch pa;
    th_patch_init (&pa);
    ck_assert (th_patch_place_clipped (&pa, scale2, MW, MH, 320, 240, FEATHER, 2, &a));
    n_a = count_alpha (&pa);
    ck_assert_uint_lt (count_alpha (&fresh), n_a);
    th_patch_clear (&pa);
  }
  /* one value changed */
  b.right[3] = 40.f;
  ck_assert (th_patch_place_clipped (&p, scale2, MW, MH, 320, 240, FEATHER, 2, &b));
  th_patch_clear (&fresh);
  th_patch_init (&fresh);
  ck_assert (th_patch_place_clipped (&fresh, scale2, MW, MH, 320, 240, FEATHER, 2, &b));
  assert_same_mask (&p, &fresh);
  /* no outline again: the plain ellipse */
  ck_assert (th_patch_place (&p, scale2, MW, MH, 320, 240, FEATHER, 2));
  th_patch_clear (&fresh);
  th_patch_init (&fresh);
  ck_assert (th_patch_place (&fresh, scale2, MW, MH, 320, 240, FEATHER, 2));
  assert_same_mask (&p, &fresh);
  ck_assert_uint_gt (count_alpha (&p), n_a);
  th_patch_clear (&p);
  th_patch_clear (&fresh);
}
END_TEST

static Suite *
patch_outline_suite (void)
{
  Suite *s = suite_create ("patch-outline");
  TCase *tc = tcase_create ("general");

  tcase_add_test (tc, test_clip_both_sides);
  tcase_add_test (tc, test_clip_rotated);
  tcase_add_test (tc, test_ring_inside);
  tcase_add_test (tc, test_unknown_outline);
  tcase_add_test (tc, test_row_without_face);
  tcase_add_test (tc, test_cache_outline);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (patch_outline_suite)
