/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-jaw-warp: the background's chin moved to the pasted mouth's. */
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-jaw-warp.h"

#define FW 96
#define FH 128
/* a 40 x 30 mouth image at frame (28, 30) 1:1: its centre at (48, 45) */
static const float placement[6] = { 1, 0, 28, 0, 1, 30 };
#define MW 40
#define MH 30

/* An outline whose only news is the chin at mouth image (U, V). */
static void
chin_at (ThOutline *o, float u, float v)
{
  th_outline_unknown (o);
  o->chin_u = u;
  o->chin_v = v;
}

/* A luma plane: skin (200) above frame row EDGE, dark (40) from it on (the
 * chin's edge), a linear ramp of one pixel between. */
static void
edge_plane (guint8 *data, float edge)
{
  for (gint y = 0; y < FH; y++)
    for (gint x = 0; x < FW; x++) {
      float t = CLAMP (y + 0.5f - edge, 0.f, 1.f);
      data[y * FW + x] = (guint8) lrintf (200.f - 160.f * t);
    }
}

/* Where column X of PLANE crosses 120 going down, frame rows (sub-pixel). */
static float
edge_row (const guint8 *data, gint stride, gint pstride, gint h, gint x)
{
  for (gint y = 1; y < h; y++) {
    float a = data[(y - 1) * stride + x * pstride], b = data[y * stride + x * pstride];
    if (a >= 120.f && b < 120.f)
      return y - 1 + 0.5f + (a - 120.f) / (a - b);
  }
  return NAN;
}

static ThPlane
plane_of (guint8 *data, gint w, gint h, guint ws, guint hs)
{
  return (ThPlane) { .data = data, .stride = (gsize) w, .pstride = 1, .width = w, .height = h,
                     .ws = ws, .hs = hs };
}

/* The chin's edge moves by the chins' difference; the face above the nose, the
 * scene beside the jaw and the neck far below do not move. */
START_TEST (test_chin_moves)
{
  g_autoptr (GByteArray) scratch = g_byte_array_new ();
  guint8 *img = g_malloc (FW * FH), *orig = g_malloc (FW * FH);
  ThOutline bg, unit;
  ThJawWarp w;
  ThPlane p = plane_of (img, FW, FH, 0, 0);
  float before, after;

  /* the background's chin at mouth (20, 50): frame row 80, 35 px below the
   * mouth's centre (D = 35); the unit's 4 px lower */
  chin_at (&bg, 20.f, 50.f);
  chin_at (&unit, 20.f, 54.f);
  ck_assert (th_jaw_warp_init (&w, placement, MW, MH, &bg, &unit, FW, FH));
  ck_assert_float_eq_tol (w.d, 35.f, 1e-4f);
  ck_assert_float_eq_tol (th_jaw_warp_weight (&w, 20.f, 50.f), 1.f, 1e-5f);
  ck_assert_float_eq (th_jaw_warp_weight (&w, 20.f, 15.f - 0.46f * 35.f), 0.f);
  ck_assert_float_eq (th_jaw_warp_weight (&w, 20.f + 1.31f * 35.f, 50.f), 0.f);
  ck_assert_float_eq (th_jaw_warp_weight (&w, 20.f, 50.f + 0.81f * 35.f), 0.f);

  edge_plane (img, 80.f);
  memcpy (orig, img, FW * FH);
  before = edge_row (img, FW, 1, FH, 48);
  th_jaw_warp_apply (&w, &p, 1, scratch);
  after = edge_row (img, FW, 1, FH, 48);
  ck_assert_msg (fabsf (after - before - 4.f) < 0.15f, "edge at %.2f, was %.2f", after, before);
  /* halfway to the jaw's side it moves less, past it not at all */
  ck_assert_float_gt (edge_row (img, FW, 1, FH, 48 + 28) - before, 0.3f);
  ck_assert_float_lt (edge_row (img, FW, 1, FH, 48 + 28) - before, 3.9f);
  ck_assert_float_eq_tol (edge_row (img, FW, 1, FH, 2), before, 1e-4f);
  /* the rows above the field's top (0.45 D above the centre) are untouched */
  ck_assert_mem_eq (img, orig, (gsize) FW * 28);

  g_free (img);
  g_free (orig);
}
END_TEST

/* A chroma plane subsampled 2 x 2 moves by the same frame distance: half the
 * samples. A packed plane (pixel stride 3) moves its own component only. */
START_TEST (test_subsampled_and_packed)
{
  g_autoptr (GByteArray) scratch = g_byte_array_new ();
  guint8 chroma[(FW / 2) * (FH / 2)], packed[FW * FH * 3];
  ThOutline bg, unit;
  ThJawWarp w;
  ThPlane pc = plane_of (chroma, FW / 2, FH / 2, 1, 1);
  ThPlane pp = { .data = packed + 1, .stride = FW * 3, .pstride = 3, .width = FW, .height = FH };
  float before;

  chin_at (&bg, 20.f, 50.f);
  chin_at (&unit, 20.f, 46.f); /* 4 px up: the mouth closes */
  ck_assert (th_jaw_warp_init (&w, placement, MW, MH, &bg, &unit, FW, FH));

  for (gint y = 0; y < FH / 2; y++)
    for (gint x = 0; x < FW / 2; x++)
      chroma[y * (FW / 2) + x] = y < 40 ? 200 : 40; /* the edge at frame row 80 */
  before = edge_row (chroma, FW / 2, 1, FH / 2, 24);
  th_jaw_warp_apply (&w, &pc, 1, scratch);
  ck_assert_float_eq_tol (edge_row (chroma, FW / 2, 1, FH / 2, 24) - before, -2.f, 0.15f);

  for (gint y = 0; y < FH; y++)
    for (gint x = 0; x < FW; x++) {
      guint8 *px = packed + (y * FW + x) * 3;
      px[0] = px[2] = 77;
      px[1] = y < 80 ? 200 : 40;
    }
  before = edge_row (packed + 1, FW * 3, 3, FH, 48);
  th_jaw_warp_apply (&w, &pp, 1, scratch);
  ck_assert_float_eq_tol (edge_row (packed + 1, FW * 3, 3, FH, 48) - before, -4.f, 0.15f);
  for (gint i = 0; i < FW * FH; i++)
    ck_assert (packed[3 * i] == 77 && packed[3 * i + 2] == 77);
}
END_TEST

/* Nothing to move: no chin on either side, the same chin, a chin above the mouth
 * (a failed detection). A move beyond TH_JAW_WARP_MAX_MOVE D is cut to it. */
START_TEST (test_limits)
{
  ThOutline bg, unit;
  ThJawWarp w;
  float dy;

  th_outline_unknown (&bg);
  chin_at (&unit, 20.f, 54.f);
  ck_assert (!th_jaw_warp_init (&w, placement, MW, MH, &bg, &unit, FW, FH));
  chin_at (&bg, 20.f, 50.f);
  ck_assert (!th_jaw_warp_init (&w, placement, MW, MH, &bg, &bg, FW, FH));
  chin_at (&bg, 20.f, 10.f);
  ck_assert (!th_jaw_warp_init (&w, placement, MW, MH, &bg, &unit, FW, FH));

  chin_at (&bg, 20.f, 50.f);
  chin_at (&unit, 20.f, 150.f);
  ck_assert (th_jaw_warp_init (&w, placement, MW, MH, &bg, &unit, FW, FH));
  ck_assert_float_eq_tol (w.dv, TH_JAW_WARP_MAX_MOVE * 35.f, 1e-3f);
  {
    float dx;
    th_jaw_warp_displacement (&w, 48.f, 80.f, &dx, &dy);
    ck_assert_float_eq_tol (dy, TH_JAW_WARP_MAX_MOVE * 35.f, 1e-3f);
  }
}
END_TEST

/* Even at the largest move the field does not fold: a vertical ramp stays
 * monotonic down every column, so no skin is duplicated or lost out of order. */
START_TEST (test_no_fold)
{
  g_autoptr (GByteArray) scratch = g_byte_array_new ();
  guint8 *img = g_malloc (FW * FH);
  ThOutline bg, unit;
  ThJawWarp w;
  ThPlane p = plane_of (img, FW, FH, 0, 0);

  for (int sign = -1; sign <= 1; sign += 2) {
    chin_at (&bg, 20.f, 50.f);
    chin_at (&unit, 23.f, 50.f + sign * 100.f);
    ck_assert (th_jaw_warp_init (&w, placement, MW, MH, &bg, &unit, FW, FH));
    for (gint y = 0; y < FH; y++)
      for (gint x = 0; x < FW; x++)
        img[y * FW + x] = (guint8) (y * 2);
    th_jaw_warp_apply (&w, &p, 1, scratch);
    for (gint x = 0; x < FW; x++)
      for (gint y = 1; y < FH; y++)
        ck_assert_msg (img[y * FW + x] >= img[(y - 1) * FW + x], "fold at %d, %d", x, y);
  }
  g_free (img);
}
END_TEST

static Suite *
jaw_warp_suite (void)
{
  Suite *s = suite_create ("jaw-warp");
  TCase *tc = tcase_create ("jaw-warp");
  tcase_add_test (tc, test_chin_moves);
  tcase_add_test (tc, test_subsampled_and_packed);
  tcase_add_test (tc, test_limits);
  tcase_add_test (tc, test_no_fold);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (jaw_warp_suite)
