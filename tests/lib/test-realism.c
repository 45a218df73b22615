/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-realism (measures on frames) and th-classifier (the machine Turing test). */
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-classifier.h"
#include "th-phoneme.h"
#include "th-realism.h"

#define W 160
#define H 128

/* A face-like frame: flat skin with mild noise, a dark mouth of half-gap GAP
 * around (80, 64), lip width 40 px; 68 landmarks placed where a detector would put
 * them (only 48-67 matter here, and the ring of the seam measure). */
typedef struct {
  guint8 rgb[W * H * 3];
  float x[68], y[68];
} Frame;

static guint32
lcg (guint32 *s)
{
  *s = *s * 1664525u + 1013904223u;
  return *s >> 8;
}

static void
frame_init (Frame *f, float gap, float noise, guint32 seed)
{
  const float cx = 80, cy = 64, hw = 20;
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++) {
      guint8 *p = f->rgb + (y * W + x) * 3;
      float v = 170;
      /* the lips: a darker band, the inner mouth darker still */
      float dx = (x + 0.5f - cx) / hw, dy = y + 0.5f - cy;
      if (fabsf (dx) < 1 && fabsf (dy) < gap + 4)
        v = 120;
      if (fabsf (dx) < 0.8f && fabsf (dy) < gap)
        v = 40;
      v += noise * ((lcg (&seed) % 1000) / 1000.f - 0.5f);
      p[0] = (guint8) CLAMP (v + 20, 0, 255);
      p[1] = (guint8) CLAMP (v, 0, 255);
      p[2] = (guint8) CLAMP (v - 20, 0, 255);
    }
  for (int i = 0; i < 68; i++) {
    f->x[i] = cx;
    f->y[i] = cy;
  }
  /* the face's outline at the cheeks' height, well outside them */
  for (int i = 2; i <= 3; i++) {
    f->x[i] = cx - 75;
    f->x[16 - i] = cx + 75;
    f->y[i] = f->y[16 - i] = cy - 10;
  }
  /* outer lip 48-59: corners 48 (left) and 54 (right) */
  for (int i = 0; i < 12; i++) {
    float a = (float) G_PI * i / 6.f;
    f->x[48 + i] = cx - hw * cosf (a);
    f->y[48 + i] = cy - (gap + 4) * sinf (a);
  }
  /* inner lip 60-67: 61-63 upper, 65-67 lower */
  f->x[60] = cx - 16; f->y[60] = cy;
  f->x[64] = cx + 16; f->y[64] = cy;
  for (int k = 0; k < 3; k++) {
    f->x[61 + k] = cx - 8 + 8 * k;
    f->y[61 + k] = cy - gap;
    f->x[67 - k] = cx - 8 + 8 * k;
    f->y[67 - k] = cy + gap;
  }
}

START_TEST (test_opening_and_width)
{
  static Frame f;
  ThFrameMeasure m;
  frame_init (&f, 5, 4, 1);
  th_realism_measure_frame (f.rgb, NULL, W, H, f.x, f.y, &m);
  ck_assert (m.valid);
  ck_assert_float_eq_tol (m.opening, 10.f, 1e-4f);
  ck_assert_float_eq_tol (m.width, 40.f, 1e-4f);
  ck_assert (isnan (m.mouth_change));
  ck_assert (!th_realism_is_closed (&m));
  frame_init (&f, 0.5f, 4, 1);
  th_realism_measure_frame (f.rgb, NULL, W, H, f.x, f.y, &m);
  ck_assert (th_realism_is_closed (&m));
}
END_TEST

/* A blurred mouth in a sharp face reads as less sharp, relative to the cheek. */
START_TEST (test_sharpness_relative_to_cheek)
{
  static Frame sharp, soft;
  ThFrameMeasure a, b;
  frame_init (&sharp, 5, 30, 7);
  soft = sharp;
  /* box-blur the mouth region of SOFT (3x3, twice) */
  for (int pass = 0; pass < 2; pass++) {
    static guint8 tmp[W * H * 3];
    memcpy (tmp, soft.rgb, sizeof tmp);
    for (int y = 50; y < 80; y++)
      for (int x = 56; x < 104; x++)
        for (int c = 0; c < 3; c++) {
          int s = 0;
          for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++)
              s += tmp[((y + dy) * W + x + dx) * 3 + c];
          soft.rgb[(y * W + x) * 3 + c] = (guint8) (s / 9);
        }
  }
  th_realism_measure_frame (sharp.rgb, NULL, W, H, sharp.x, sharp.y, &a);
  th_realism_measure_frame (soft.rgb, NULL, W, H, soft.x, soft.y, &b);
  ck_assert_float_eq_tol (a.cheek_sharpness, b.cheek_sharpness, 1e-3f);
  ck_assert_msg (b.mouth_sharpness < 0.5f * a.mouth_sharpness, "sharp %g soft %g",
                 a.mouth_sharpness, b.mouth_sharpness);
}
END_TEST

/* The cheek boxes stay on the face: with the outline 45 px beside the mouth (a
 * narrow face, the background beyond it a flat blue), they move in and read the
 * skin, not the outline's edge. */
START_TEST (test_cheeks_inside_the_outline)
{
  static Frame face, narrow;
  ThFrameMeasure a, b;
  frame_init (&face, 5, 10, 11);
  narrow = face;
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++)
      if (fabsf (x + 0.5f - 80) > 45) {
        guint8 *p = narrow.rgb + (y * W + x) * 3;
        p[0] = 20; p[1] = 120; p[2] = 200;
      }
  for (int i = 2; i <= 3; i++) {
    narrow.x[i] = 80 - 45;
    narrow.x[16 - i] = 80 + 45;
  }
  th_realism_measure_frame (face.rgb, NULL, W, H, face.x, face.y, &a);
  th_realism_measure_frame (narrow.rgb, NULL, W, H, narrow.x, narrow.y, &b);
  ck_assert_msg (b.cheek_sharpness < 1.5f * a.cheek_sharpness && b.cheek_sharpness > 0.5f * a.cheek_sharpness,
                 "skin %g, narrow face %g (the outline's edge read)", a.cheek_sharpness,
                 b.cheek_sharpness);
}
END_TEST

/* An elliptical patch pasted with a brightness step at its edge is a seam. */
START_TEST (test_seam)
{
  static Frame clean, pasted;
  ThFrameMeasure a, b;
  frame_init (&clean, 5, 6, 3);
  pasted = clean;
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++) {
      float u = (x + 0.5f - 80) / (0.8f * 40), v = (y + 0.5f - 64) / (0.6f * 40);
      if (u * u + v * v < 1.f)
        for (int c = 0; c < 3; c++) {
          guint8 *p = &pasted.rgb[(y * W + x) * 3 + c];
          *p = (guint8) MIN (255, *p + 25);
        }
    }
  th_realism_measure_frame (clean.rgb, NULL, W, H, clean.x, clean.y, &a);
  th_realism_measure_frame (pasted.rgb, NULL, W, H, pasted.x, pasted.y, &b);
  ck_assert_msg (b.seam > 2.f * a.seam, "clean %g pasted %g", a.seam, b.seam);
}
END_TEST

/* The image change of the mouth between frames against the cheeks'. */
START_TEST (test_changes_and_cues)
{
  static Frame f[40];
  ThFrameMeasure m[40];
  double cues[TH_N_CUES], still_cues[TH_N_CUES];
  for (int i = 0; i < 40; i++) {
    frame_init (&f[i], 3 + 3 * sinf (i * 0.5f), 4, 11 + i);
    th_realism_measure_frame (f[i].rgb, i ? f[i - 1].rgb : NULL, W, H, f[i].x, f[i].y, &m[i]);
  }
  ck_assert (m[5].mouth_change > m[5].face_change);
  ck_assert (th_realism_clip_cues (m, 40, cues));
  for (guint c = 0; c < TH_N_CUES; c++)
    ck_assert_msg (isfinite (cues[c]), "cue %s", th_realism_cue_name (c));
  /* a smooth sinusoid: little jerk; its range is 6 px of 40 */
  ck_assert (cues[TH_CUE_JERK] < 1.0);
  ck_assert_double_eq_tol (cues[TH_CUE_RANGE], 12.0 / 40.0, 0.03);
  ck_assert_msg (cues[TH_CUE_STILLNESS] < 0.35, "stillness %g", cues[TH_CUE_STILLNESS]);

  /* the same mouth held: still */
  for (int i = 0; i < 40; i++) {
    frame_init (&f[i], 3, 4, 11 + i);
    th_realism_measure_frame (f[i].rgb, i ? f[i - 1].rgb : NULL, W, H, f[i].x, f[i].y, &m[i]);
  }
  ck_assert (th_realism_clip_cues (m, 40, still_cues));
  ck_assert (still_cues[TH_CUE_MOTION] < cues[TH_CUE_MOTION]);
  ck_assert (still_cues[TH_CUE_STILLNESS] > cues[TH_CUE_STILLNESS]);

  /* too few valid frames */
  for (int i = 0; i < 40; i++)
    th_frame_measure_invalid (&m[i]);
  ck_assert (!th_realism_clip_cues (m, 40, cues));
  ck_assert (isnan (cues[0]));
}
END_TEST

START_TEST (test_frame_kinds_and_compare)
{
  /* sil x4, AA x3, M x2, AA x2, sil x5 */
  static const guint8 ph[] = { TH_PH_SIL, TH_PH_SIL, TH_PH_SIL, TH_PH_SIL, TH_PH_AA, TH_PH_AA,
                               TH_PH_AA, TH_PH_M, TH_PH_M, TH_PH_AA, TH_PH_AA, TH_PH_SIL,
                               TH_PH_SIL, TH_PH_SIL, TH_PH_SIL, TH_PH_SIL };
  const guint n = G_N_ELEMENTS (ph);
  g_autofree guint8 *kinds = th_realism_frame_kinds (ph, n);
  ThFrameMeasure anim[16], real[16];
  ThRealismCompare c;

  ck_assert_uint_eq (kinds[0], TH_REALISM_FRAME_SILENCE);
  ck_assert_uint_eq (kinds[1], TH_REALISM_FRAME_SILENCE);
  ck_assert_uint_eq (kinds[2], TH_REALISM_FRAME_NEAR_SILENCE);
  ck_assert_uint_eq (kinds[4], TH_REALISM_FRAME_SPEECH);
  ck_assert_uint_eq (kinds[7], TH_REALISM_FRAME_CLOSURE);
  ck_assert_uint_eq (kinds[13], TH_REALISM_FRAME_SILENCE);

  for (guint i = 0; i < n; i++) {
    memset (&real[i], 0, sizeof real[i]);
    real[i].valid = TRUE;
    real[i].width = 40;
    real[i].opening = kinds[i] == TH_REALISM_FRAME_SPEECH ? 8 + i % 3 : 0.5f;
    real[i].mouth_sharpness = 200;
    real[i].cheek_sharpness = 100;
    real[i].seam = 1.5f;
    anim[i] = real[i];
    anim[i].mouth_sharpness = 100;
  }
  /* the animation opens in the first silence frame and misses the closure */
  anim[0].opening = 6;
  anim[7].opening = anim[8].opening = 5;
  th_realism_compare (anim, real, kinds, n, &c);
  ck_assert_uint_eq (c.closures, 1);
  ck_assert_uint_eq (c.closures_closed, 0);
  ck_assert_uint_eq (c.silence_frames, 2 + 3);
  ck_assert_uint_eq (c.silence_closed, 4);
  ck_assert_double_eq_tol (c.sharpness_ratio, 0.5, 1e-9);
  ck_assert (c.opening_r > 0.5);

  anim[8].opening = 0.5f;
  th_realism_compare (anim, real, kinds, n, &c);
  ck_assert_uint_eq (c.closures_closed, 1);
}
END_TEST

static double
gauss (guint32 *s)
{
  double u = (lcg (s) + 1.0) / 16777218.0, v = (lcg (s) + 1.0) / 16777218.0;
  return sqrt (-2 * log (u)) * cos (2 * G_PI * v);
}

/* Two classes apart in one feature are found out; two of the same are not. */
START_TEST (test_classifier)
{
  enum { N = 80, D = 3 };
  static double x[N * D];
  guint8 labels[N];
  guint groups[N];
  ThClassifierResult r;
  guint32 seed = 5;

  for (guint i = 0; i < N; i++) {
    labels[i] = i % 2;
    groups[i] = i / 2;
    for (guint j = 0; j < D; j++)
      x[i * D + j] = gauss (&seed) + (j == 1 && labels[i] ? 3.0 : 0.0);
  }
  th_logreg_cross_validate (x, labels, groups, N, D, 1.0, 10, NULL, &r);
  ck_assert_uint_eq (r.n_synth, 40);
  ck_assert_uint_eq (r.n_real, 40);
  ck_assert_msg (r.cir > 0.85, "separable: CIR %g", r.cir);

  for (guint i = 0; i < N; i++)
    for (guint j = 0; j < D; j++)
      x[i * D + j] = gauss (&seed);
  th_logreg_cross_validate (x, labels, groups, N, D, 1.0, 10, NULL, &r);
  ck_assert_msg (r.accuracy > 0.25 && r.accuracy < 0.75, "same: accuracy %g", r.accuracy);

  /* a row with a missing cue is left out, not a crash */
  x[0] = NAN;
  th_logreg_cross_validate (x, labels, groups, N, D, 1.0, 10, NULL, &r);
  ck_assert_uint_eq (r.n_synth + r.n_real, N - 1);
}
END_TEST

START_TEST (test_wilson)
{
  double lo, hi;
  /* 58 of 100: 48.2% .. 67.2% */
  th_wilson_interval (58, 100, &lo, &hi);
  ck_assert_double_eq_tol (lo, 0.4821, 5e-4);
  ck_assert_double_eq_tol (hi, 0.6721, 5e-4);
  th_wilson_interval (0, 0, &lo, &hi);
  ck_assert (lo == 0 && hi == 1);
}
END_TEST

START_TEST (test_quantile)
{
  const double v[] = { 5, NAN, 1, 3, 2, 4 };
  ck_assert_double_eq (th_quantile (v, 6, 0.5), 3);
  ck_assert_double_eq (th_quantile (v, 6, 0), 1);
  ck_assert_double_eq (th_quantile (v, 6, 1), 5);
  ck_assert_double_eq_tol (th_quantile (v, 6, 0.25), 2, 1e-12);
  ck_assert (isnan (th_quantile (v + 1, 1, 0.5)));
}
END_TEST

static Suite *
realism_suite (void)
{
  Suite *s = suite_create ("realism");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_opening_and_width);
  tcase_add_test (tc, test_sharpness_relative_to_cheek);
  tcase_add_test (tc, test_seam);
  tcase_add_test (tc, test_cheeks_inside_the_outline);
  tcase_add_test (tc, test_changes_and_cues);
  tcase_add_test (tc, test_frame_kinds_and_compare);
  tcase_add_test (tc, test_classifier);
  tcase_add_test (tc, test_wilson);
  tcase_add_test (tc, test_quantile);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (realism_suite)
