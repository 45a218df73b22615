/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-outline: the face's outline across a mouth window, from landmarks. */
#include <math.h>

#include "th-check.h"
#include "th-landmarks.h"
#include "th-outline.h"

/* A jaw of straight halves: from the ears (0 and 16) at (10, 0) and (90, 0) down
 * to the chin (8) at (50, 80), the points evenly along them; the other 51
 * landmarks NaN (the outline reads the jaw only). */
static void
v_jaw (float *x, float *y)
{
  for (guint i = 0; i < TH_LANDMARKS_N; i++)
    x[i] = y[i] = NAN;
  for (guint i = 0; i <= 8; i++) {
    float t = i / 8.f;
    x[i] = 10.f + 40.f * t;
    y[i] = 80.f * t;
    x[16 - i] = 90.f - 40.f * t;
    y[16 - i] = 80.f * t;
  }
}

START_TEST (test_from_landmarks)
{
  /* mouth image pixel (u, v) at frame (u + 20, v + 30): a 40-row window from y 30 */
  static const float shift[6] = { 1, 0, 20, 0, 1, 30 };
  /* twice as large: mouth pixel (u, v) at frame (2u + 20, 2v + 30) */
  static const float scale2[6] = { 2, 0, 20, 0, 2, 30 };
  float x[TH_LANDMARKS_N], y[TH_LANDMARKS_N];
  ThOutline o;

  v_jaw (x, y);
  th_outline_from_landmarks (x, y, shift, 40, &o);
  ck_assert (th_outline_known (&o));
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    float yf = 30.f + (k + 0.5f) * 40.f / TH_OUTLINE_ROWS; /* the row in the frame */
    float half = 40.f * (1.f - yf / 80.f);                 /* the V's half width there */
    ck_assert_float_eq_tol (o.left[k], 50.f - half - 20.f, 1e-3f);
    ck_assert_float_eq_tol (o.right[k], 50.f + half - 20.f, 1e-3f);
  }
  /* rows below the chin (frame y > 80) are empty */
  th_outline_from_landmarks (x, y, scale2, 40, &o);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    float yf = 30.f + 2.f * (k + 0.5f) * 40.f / TH_OUTLINE_ROWS;
    if (yf > 80.f) {
      ck_assert_msg (o.left[k] >= o.right[k], "row %u below the chin has a face", k);
    } else {
      float half = 40.f * (1.f - yf / 80.f);
      ck_assert_float_eq_tol (o.left[k], (50.f - half - 20.f) / 2.f, 1e-3f);
      ck_assert_float_eq_tol (o.right[k], (50.f + half - 20.f) / 2.f, 1e-3f);
    }
  }
  /* above the ears: the ears' columns */
  {
    static const float above[6] = { 1, 0, 0, 0, 1, -100 };
    th_outline_from_landmarks (x, y, above, 40, &o);
    ck_assert_float_eq_tol (o.left[0], 10.f, 1e-4f);
    ck_assert_float_eq_tol (o.right[0], 90.f, 1e-4f);
  }
  /* failed landmarks, a singular placement: unknown */
  x[3] = NAN;
  th_outline_from_landmarks (x, y, shift, 40, &o);
  ck_assert (!th_outline_known (&o));
  v_jaw (x, y);
  {
    static const float singular[6] = { 1, 1, 0, 1, 1, 0 };
    th_outline_from_landmarks (x, y, singular, 40, &o);
    ck_assert (!th_outline_known (&o));
  }
}
END_TEST

START_TEST (test_at)
{
  ThOutline o;
  float l, r, values[TH_OUTLINE_N_VALUES];

  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    o.left[k] = (float) k;
    o.right[k] = 100.f - k;
  }
  /* MH 80: rows every 10 pixels, row k at v = 10 k + 5 */
  ck_assert (th_outline_at (&o, 80, 5.f, &l, &r));
  ck_assert_float_eq_tol (l, 0.f, 1e-6f);
  ck_assert (th_outline_at (&o, 80, 20.f, &l, &r));
  ck_assert_float_eq_tol (l, 1.5f, 1e-5f);
  ck_assert_float_eq_tol (r, 98.5f, 1e-5f);
  /* held beyond the first and last rows */
  ck_assert (th_outline_at (&o, 80, 0.f, &l, &r));
  ck_assert_float_eq_tol (l, 0.f, 1e-6f);
  ck_assert (th_outline_at (&o, 80, 80.f, &l, &r));
  ck_assert_float_eq_tol (r, 93.f, 1e-6f);
  /* an unknown row is not known next to it */
  o.left[3] = NAN;
  ck_assert (!th_outline_at (&o, 80, 33.f, &l, &r));
  ck_assert (th_outline_at (&o, 80, 55.f, &l, &r));
  /* the values' layout round trips */
  th_outline_to_values (&o, values);
  ck_assert_float_eq (values[TH_OUTLINE_ROWS + 2], 98.f);
  {
    ThOutline back;
    th_outline_from_values (values, TH_OUTLINE_N_VALUES, &back);
    ck_assert_mem_eq (&back, &o, sizeof o);
  }
  th_outline_unknown (&o);
  ck_assert (!th_outline_known (&o));
}
END_TEST

START_TEST (test_intersect)
{
  ThOutline a, b, c;

  th_outline_unknown (&a);
  th_outline_unknown (&b);
  a.left[0] = 1.f, a.right[0] = 50.f;
  b.left[0] = 5.f, b.right[0] = 60.f;
  a.left[1] = 2.f, a.right[1] = 40.f;  /* known in A only */
  b.left[2] = 3.f, b.right[2] = 30.f;  /* in B only */
  th_outline_intersect (&a, &b, &c);
  ck_assert_float_eq (c.left[0], 5.f);
  ck_assert_float_eq (c.right[0], 50.f);
  ck_assert_float_eq (c.left[1], 2.f);
  ck_assert_float_eq (c.right[1], 40.f);
  ck_assert_float_eq (c.left[2], 3.f);
  ck_assert_float_eq (c.right[2], 30.f);
  ck_assert (isnan (c.left[3]) && isnan (c.right[3]));
  th_outline_intersect (&a, &b, &a); /* in place */
  ck_assert_mem_eq (&a, &c, sizeof c);
}
END_TEST

/* The chin rides along: point 8 in mouth image pixels, through the values and
 * back; a record of the rows alone (a file written before the chin) has none. */
START_TEST (test_chin)
{
  static const float shift[6] = { 1, 0, 20, 0, 1, 30 };
  static const float scale2[6] = { 2, 0, 20, 0, 2, 30 };
  float x[TH_LANDMARKS_N], y[TH_LANDMARKS_N], values[TH_OUTLINE_N_VALUES];
  ThOutline o, back;

  v_jaw (x, y);
  th_outline_from_landmarks (x, y, shift, 40, &o);
  ck_assert (th_outline_has_chin (&o));
  ck_assert_float_eq_tol (o.chin_u, 30.f, 1e-4f);
  ck_assert_float_eq_tol (o.chin_v, 50.f, 1e-4f);
  th_outline_from_landmarks (x, y, scale2, 40, &o);
  ck_assert_float_eq_tol (o.chin_u, 15.f, 1e-4f);
  ck_assert_float_eq_tol (o.chin_v, 25.f, 1e-4f);

  th_outline_to_values (&o, values);
  th_outline_from_values (values, TH_OUTLINE_N_VALUES, &back);
  ck_assert_float_eq (back.chin_u, 15.f);
  ck_assert_float_eq (back.chin_v, 25.f);
  th_outline_from_values (values, TH_OUTLINE_N_ROW_VALUES, &back);
  ck_assert (th_outline_known (&back));
  ck_assert (!th_outline_has_chin (&back));

  /* a detection that fails has no chin either */
  x[8] = NAN;
  th_outline_from_landmarks (x, y, shift, 40, &o);
  ck_assert (!th_outline_has_chin (&o));
}
END_TEST

static Suite *
outline_suite (void)
{
  Suite *s = suite_create ("outline");
  TCase *tc = tcase_create ("outline");
  tcase_add_test (tc, test_from_landmarks);
  tcase_add_test (tc, test_at);
  tcase_add_test (tc, test_intersect);
  tcase_add_test (tc, test_chin);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (outline_suite)
