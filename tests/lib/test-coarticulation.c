/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-coarticulation: targets are reached where they must be, and the
 * context changes a phoneme's shape. */
#include "th-check.h"
#include "th-coarticulation.h"

static ThTiming *
timing_of (const char *const *symbols, const int *ms)
{
  ThTiming *t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_INTERNAL);
  gint64 at = 0;
  for (guint i = 0; symbols[i]; i++) {
    ck_assert (th_timing_append (t, at, ms[i] * G_GINT64_CONSTANT (1000000), symbols[i],
                                 g_str_equal (symbols[i], "SIL") ? TH_SEGMENT_PAUSE : 0, NULL));
    at += ms[i] * G_GINT64_CONSTANT (1000000);
  }
  return t;
}

static float
at_middle (const ThTiming *t, guint seg, ThArticulator a)
{
  const ThSegment *s = th_timing_segment (t, seg);
  ThArticulators v;
  th_coarticulate_at (t, s->start + s->duration / 2, &v);
  return v.v[a];
}

START_TEST (test_opening)
{
  const char *syms[] = { "SIL", "M", "AA", "P", "AA", "B", "AE", "SIL", NULL };
  const int ms[] = { 400, 80, 160, 90, 170, 80, 180, 500 };
  g_autoptr (ThTiming) t = timing_of (syms, ms);

  /* open vowels open, closures close whatever is around them, silence rests */
  ck_assert_float_gt (at_middle (t, 2, TH_ART_LIP_OPEN), 0.45f);
  ck_assert_float_gt (at_middle (t, 4, TH_ART_LIP_OPEN), 0.45f);
  ck_assert_float_gt (at_middle (t, 6, TH_ART_LIP_OPEN), 0.35f);
  ck_assert_float_gt (at_middle (t, 2, TH_ART_JAW), 0.5f);
  ck_assert_float_lt (at_middle (t, 1, TH_ART_LIP_OPEN), 0.05f);
  ck_assert_float_lt (at_middle (t, 3, TH_ART_LIP_OPEN), 0.05f);
  ck_assert_float_lt (at_middle (t, 5, TH_ART_LIP_OPEN), 0.05f);
  ck_assert_float_gt (at_middle (t, 3, TH_ART_CLOSURE), 0.9f);
  ck_assert_float_lt (at_middle (t, 0, TH_ART_LIP_OPEN), 0.02f);
  ck_assert_float_lt (at_middle (t, 7, TH_ART_LIP_OPEN), 0.02f);
  /* far outside the segments: rest */
  {
    ThArticulators v;
    th_coarticulate_at (t, 100 * TH_SECOND, &v);
    ck_assert_float_lt (v.v[TH_ART_LIP_OPEN], 0.01f);
  }
}
END_TEST

START_TEST (test_context)
{
  /* /s/ before /u/ is rounded, before /i/ it is spread: anticipatory rounding */
  const char *su[] = { "SIL", "S", "UW", "SIL", NULL };
  const char *si[] = { "SIL", "S", "IY", "SIL", NULL };
  const int ms[] = { 300, 110, 200, 300 };
  g_autoptr (ThTiming) a = timing_of (su, ms);
  g_autoptr (ThTiming) b = timing_of (si, ms);

  ck_assert_float_gt (at_middle (a, 1, TH_ART_ROUND) - at_middle (b, 1, TH_ART_ROUND), 0.2f);
  ck_assert_float_gt (at_middle (b, 1, TH_ART_WIDTH), at_middle (a, 1, TH_ART_WIDTH));
}
END_TEST

START_TEST (test_frames)
{
  const char *syms[] = { "SIL", "L", "AA", "F", "AX", "SIL", NULL };
  const int ms[] = { 200, 80, 150, 100, 90, 300 };
  g_autoptr (ThTiming) t = timing_of (syms, ms);
  guint64 n = th_frame_count (th_timing_end (t), 25, 1);
  g_autofree ThArticulators *f = th_coarticulate_frames (t, 25, 1, n);

  ck_assert_uint_eq (n, 23);
  for (guint64 i = 0; i < n; i++) {
    ThArticulators one;
    /* taken at the middle of the frame */
    ck_assert_int_eq (th_coarticulate_frame_time (i, 25, 1), (gint64) i * 40000000 + 20000000);
    th_coarticulate_at (t, th_coarticulate_frame_time (i, 25, 1), &one);
    for (int k = 0; k < TH_N_ARTICULATORS; k++) {
      ck_assert_float_eq_tol (f[i].v[k], one.v[k], 1e-6f);
      ck_assert (f[i].v[k] >= 0.f && f[i].v[k] <= 1.f);
    }
  }
  /* the tongue tip is up for /l/, the lower lip tucked for /f/ */
  ck_assert_float_gt (at_middle (t, 1, TH_ART_TONGUE), 0.5f);
  ck_assert_float_gt (at_middle (t, 3, TH_ART_LABIODENTAL), 0.7f);
  ck_assert_str_eq (th_articulator_name (TH_ART_JAW), "jaw");
}
END_TEST

static Suite *
coarticulation_suite (void)
{
  Suite *s = suite_create ("coarticulation");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_opening);
  tcase_add_test (tc, test_context);
  tcase_add_test (tc, test_frames);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (coarticulation_suite)
