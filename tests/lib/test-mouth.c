/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-mouth-features (PCA, geometry) and th-mouth-track (head-motion
 * compensation) on synthetic data with known answers. */
#include <math.h>
#include <string.h>

#include "th-analysis.h"
#include "th-check.h"
#include "th-mouth-features.h"
#include "th-mouth-track.h"

/* ---- PCA ------------------------------------------------------------------ */

/* Standard normal numbers from a GRand (Box-Muller). */
static double
gauss (GRand *r)
{
  double u = g_rand_double_range (r, 1e-12, 1.0), v = g_rand_double (r);
  return sqrt (-2 * log (u)) * cos (2 * G_PI * v);
}

/* An orthonormal basis of R^dim (Gram-Schmidt on random vectors), rows. */
static double *
random_basis (GRand *r, guint dim)
{
  double *q = g_new (double, (gsize) dim * dim);
  for (guint i = 0; i < dim; i++) {
    double *v = q + (gsize) i * dim, norm = 0;
    for (guint k = 0; k < dim; k++)
      v[k] = gauss (r);
    for (guint j = 0; j < i; j++) {
      const double *u = q + (gsize) j * dim;
      double d = 0;
      for (guint k = 0; k < dim; k++)
        d += v[k] * u[k];
      for (guint k = 0; k < dim; k++)
        v[k] -= d * u[k];
    }
    for (guint k = 0; k < dim; k++)
      norm += v[k] * v[k];
    for (guint k = 0; k < dim; k++)
      v[k] /= sqrt (norm);
  }
  return q;
}

START_TEST (test_eigen)
{
  /* A = Q^T diag(l) Q with known eigenvalues */
  enum { N = 12 };
  g_autoptr (GRand) r = g_rand_new_with_seed (3);
  g_autofree double *q = random_basis (r, N);
  double a[N * N] = { 0 }, vals[N], vecs[N * N];
  const double l[N] = { 9, 7, 7, 5, 3, 2, 1, 0.5, 0, -1, -2, -4 };

  for (int i = 0; i < N; i++)
    for (int j = 0; j < N; j++)
      for (int k = 0; k < N; k++)
        a[i * N + j] += q[k * N + i] * l[k] * q[k * N + j];
  th_symmetric_eigen (a, N, vals, vecs);
  for (int k = 0; k < N; k++) {
    double av[N] = { 0 }, err = 0;
    ck_assert_double_eq_tol (vals[k], l[k], 1e-9);
    /* A v = lambda v */
    for (int i = 0; i < N; i++)
      for (int j = 0; j < N; j++)
        av[i] += a[i * N + j] * vecs[k * N + j];
    for (int i = 0; i < N; i++)
      err = fmax (err, fabs (av[i] - vals[k] * vecs[k * N + i]));
    ck_assert_double_le (err, 1e-9);
  }
}
END_TEST

START_TEST (test_pca_variance_kept)
{
  /* variances 100, 60, 30, then small ones: 90% of the total needs exactly 3 */
  enum { DIM = 20, N = 6000 };
  static const double var[DIM] = { 100, 60, 30, 3, 3, 2, 2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
                                   0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1 };
  g_autoptr (GRand) r = g_rand_new_with_seed (11);
  g_autofree double *q = random_basis (r, DIM);
  g_autofree float *x = g_new (float, (gsize) N * DIM);
  g_autoptr (ThPca) pca = NULL;
  double total = 0, sample_trace = 0, mean[DIM] = { 0 };
  g_autoptr (GError) error = NULL;

  for (int k = 0; k < DIM; k++)
    total += var[k];
  for (int s = 0; s < N; s++) {
    for (int i = 0; i < DIM; i++)
      x[s * DIM + i] = 5.f; /* an offset the mean takes away */
    for (int k = 0; k < DIM; k++) {
      double c = sqrt (var[k]) * gauss (r);
      for (int i = 0; i < DIM; i++)
        x[s * DIM + i] += (float) (c * q[k * DIM + i]);
    }
  }
  for (int s = 0; s < N; s++)
    for (int i = 0; i < DIM; i++)
      mean[i] += x[s * DIM + i] / (double) N;
  for (int s = 0; s < N; s++)
    for (int i = 0; i < DIM; i++)
      sample_trace += pow (x[s * DIM + i] - mean[i], 2) / N;

  pca = th_pca_fit (x, N, DIM, 0.9, 0, 2, &error);
  ck_assert_msg (pca != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (pca->n_components, 3);
  ck_assert_double_ge (pca->kept, 0.9);
  /* the total is the sample covariance's trace, and near the model's */
  ck_assert_double_eq_tol (pca->total_variance, sample_trace, 1e-3 * sample_trace);
  ck_assert_double_eq_tol (pca->total_variance, total, 0.05 * total);
  ck_assert_double_eq_tol (pca->kept, 190.0 / total, 0.02);
  /* the components are the model's directions (up to sign), variances within 5% */
  for (guint c = 0; c < pca->n_components; c++) {
    double d = 0;
    for (int i = 0; i < DIM; i++)
      d += pca->components[c * DIM + i] * q[c * DIM + i];
    ck_assert_double_ge (fabs (d), 0.99);
    ck_assert_double_eq_tol (pca->variances[c], var[c], 0.05 * var[c]);
  }
  /* 100% asks for every component */
  th_pca_free (g_steal_pointer (&pca));
  pca = th_pca_fit (x, N, DIM, 1.0, 0, 1, NULL);
  ck_assert_uint_eq (pca->n_components, DIM);
  ck_assert_double_eq_tol (pca->kept, 1.0, 1e-9);
}
END_TEST

START_TEST (test_pca_gram)
{
  /* fewer samples than dimensions (the Gram path): rank-2 data is exact with 2 */
  enum { DIM = 300, N = 40 };
  g_autoptr (GRand) r = g_rand_new_with_seed (5);
  g_autofree float *x = g_new (float, (gsize) N * DIM);
  float u[DIM], v[DIM], coeffs[DIM], back[DIM];
  g_autoptr (ThPca) pca = NULL;
  g_autoptr (GError) error = NULL;

  for (int i = 0; i < DIM; i++) {
    u[i] = (float) sin (0.05 * i);
    v[i] = (float) cos (0.11 * i + 0.3);
  }
  for (int s = 0; s < N; s++) {
    float a = (float) gauss (r) * 3, b = (float) gauss (r);
    for (int i = 0; i < DIM; i++)
      x[s * DIM + i] = 10 + a * u[i] + b * v[i];
  }
  pca = th_pca_fit (x, N, DIM, 0.999, 0, 1, &error);
  ck_assert_msg (pca != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (pca->n_components, 2);
  ck_assert_double_eq_tol (pca->kept, 1.0, 1e-4);
  th_pca_project (pca, x + 7 * DIM, coeffs);
  th_pca_reconstruct (pca, coeffs, back);
  for (int i = 0; i < DIM; i++)
    ck_assert_float_eq_tol (back[i], x[7 * DIM + i], 1e-3f);
  /* the components are unit vectors */
  for (guint c = 0; c < 2; c++) {
    double n2 = 0;
    for (int i = 0; i < DIM; i++)
      n2 += pow (pca->components[c * DIM + i], 2);
    ck_assert_double_eq_tol (n2, 1.0, 1e-4);
  }
  /* bad input */
  ck_assert_ptr_null (th_pca_fit (x, 1, DIM, 0.9, 0, 1, NULL));
  ck_assert_ptr_null (th_pca_fit (x, N, DIM, 1.5, 0, 1, NULL));
}
END_TEST

/* ---- geometry --------------------------------------------------------------- */

enum { MW = 64, MH = 48 };

static void
put (guint8 *img, int x, int y, guint8 r, guint8 g, guint8 b)
{
  guint8 *p = img + ((gsize) y * MW + x) * 3;
  p[0] = r;
  p[1] = g;
  p[2] = b;
}

/* Skin, red lips (an ellipse 44 x OPEN + 12) and a dark inner mouth (an ellipse 30 x
 * OPEN), with TEETH_ROWS rows of white teeth at the top of the opening. Returns
 * the number of teeth pixels drawn. */
static guint
draw_mouth (guint8 *img, float open, int teeth_rows)
{
  const float cx = 31.5f, cy = 23.5f;
  guint teeth = 0;
  for (int y = 0; y < MH; y++)
    for (int x = 0; x < MW; x++) {
      float dx = x + 0.5f - (cx + 0.5f), dy = y + 0.5f - (cy + 0.5f);
      float lips = (dx * dx) / (22.f * 22.f) + (dy * dy) / powf ((open + 12) / 2, 2);
      float inner = open > 0 ? (dx * dx) / (15.f * 15.f) + (dy * dy) / powf (open / 2, 2) : 2;
      if (inner <= 1) {
        int top = (int) floorf (cy + 0.5f - open / 2);
        if (y < top + teeth_rows) {
          put (img, x, y, 235, 232, 225);
          teeth++;
        } else {
          put (img, x, y, 45, 15, 20);
        }
      } else if (lips <= 1) {
        put (img, x, y, 190, 95, 95);
      } else {
        put (img, x, y, 215, 160, 135);
      }
    }
  return teeth;
}

START_TEST (test_geometry_opening)
{
  guint8 img[MW * MH * 3];
  ThMouthGeometry g;
  float prev = -1;

  for (float open = 4; open <= 20; open += 4) {
    draw_mouth (img, open, 0);
    th_mouth_geometry_measure (img, MW, MH, NULL, &g);
    /* the mean over the middle half of the columns of an ellipse of height OPEN:
     * a bit less than OPEN itself */
    ck_assert_msg (g.opening > 0.85f * open - 1 && g.opening <= open + 1,
                   "drawn opening %.0f, measured %.2f", open, g.opening);
    ck_assert_float_gt (g.opening, prev);
    prev = g.opening;
    ck_assert_float_eq_tol (g.width, 30.f, 2.f);
    ck_assert_float_eq_tol (g.inner_area, (float) G_PI / 4 * 30 * open, 0.15f * 30 * open);
    ck_assert_float_eq (g.teeth_area, 0.f);
  }
}
END_TEST

START_TEST (test_geometry_teeth_and_closed)
{
  guint8 img[MW * MH * 3];
  ThMouthGeometry g;
  guint teeth = draw_mouth (img, 16, 4);

  th_mouth_geometry_measure (img, MW, MH, NULL, &g);
  ck_assert_uint_gt (teeth, 40);
  ck_assert_float_eq_tol (g.teeth_area, (float) teeth, 0.1f * teeth);
  /* the teeth count as inner mouth: the opening stays that of the ellipse */
  ck_assert_float_eq_tol (g.opening, 15.f, 2.f);

  /* a closed mouth: lips only, then a dark lip line of one row */
  draw_mouth (img, 0, 0);
  th_mouth_geometry_measure (img, MW, MH, NULL, &g);
  ck_assert_float_eq (g.opening, 0.f);
  ck_assert_float_eq (g.inner_area, 0.f);
  for (int x = 14; x < 50; x++)
    put (img, x, 24, 60, 25, 25);
  th_mouth_geometry_measure (img, MW, MH, NULL, &g);
  ck_assert_float_eq_tol (g.opening, 1.f, 0.01f);
  ck_assert_float_eq_tol (g.width, 36.f, 0.01f);
}
END_TEST

/* ---- motion compensation ------------------------------------------------------- */

enum { FW = 240, FH = 220 };

/* A smooth "face" in reference coordinates (x, y): blobs and ripples for the
 * registration, and a mouth at (120, 160) whose opening OPEN changes per frame. */
static float
face_value (float x, float y, float open)
{
  static const float blobs[][4] = {
    { 90, 70, 12, 120 }, { 150, 70, 12, 120 }, { 120, 110, 9, -70 }, { 70, 40, 20, 60 },
    { 170, 45, 18, -50 }, { 120, 30, 25, 40 }, { 100, 125, 7, -60 }, { 140, 125, 7, -60 },
  };
  float v = 110 + 25 * sinf (x * 0.09f) * cosf (y * 0.07f) + 12 * sinf (0.05f * (x + 2 * y));
  for (guint i = 0; i < G_N_ELEMENTS (blobs); i++) {
    float dx = x - blobs[i][0], dy = y - blobs[i][1];
    v += blobs[i][3] * expf (-(dx * dx + dy * dy) / (2 * blobs[i][2] * blobs[i][2]));
  }
  /* the mouth: lips and a dark opening, different in every frame */
  {
    float dx = (x - 120) / 24, dy = (y - 160) / (4 + open / 2);
    float d = dx * dx + dy * dy;
    if (d < 1)
      v = 150 - 100 * (open / 12) * (1 - d);
    /* the jaw and chin move too */
    if (y > 172)
      v += 20 * sinf (x * 0.2f + open);
  }
  return CLAMP (v, 0, 255);
}

/* Frame of MOTION (reference -> frame affine, database pixel convention). */
static void
render_frame (const float motion[6], float open, guint8 *rgb)
{
  float inv[6];
  ck_assert (th_affine_invert (motion, inv));
  for (int y = 0; y < FH; y++)
    for (int x = 0; x < FW; x++) {
      float rx, ry, v;
      /* the value at the pixel centre, in reference coordinates */
      th_affine_apply (inv, x + 0.5f, y + 0.5f, &rx, &ry);
      v = face_value (rx, ry, open);
      rgb[((gsize) y * FW + x) * 3 + 0] = (guint8) (v + 0.5f);
      rgb[((gsize) y * FW + x) * 3 + 1] = (guint8) (0.8f * v + 0.5f);
      rgb[((gsize) y * FW + x) * 3 + 2] = (guint8) (0.6f * v + 0.5f);
    }
}

static void
similarity (float angle_deg, float scale, float tx, float ty, float m[6])
{
  /* rotation and scale about the face centre (120, 110), then a shift */
  float a = angle_deg * (float) G_PI / 180, c = scale * cosf (a), s = scale * sinf (a);
  m[0] = c;
  m[1] = -s;
  m[3] = s;
  m[4] = c;
  m[2] = 120 - (c * 120 - s * 110) + tx;
  m[5] = 110 - (s * 120 + c * 110) + ty;
}

static void
check_tracking (ThMotionModel model, gboolean with_scale)
{
  static const float moves[][4] = {
    /* angle (deg), scale - 1, tx, ty */
    { 0, 0, 0, 0 }, { 0.5f, 0, 1.3f, -0.7f }, { 1.5f, 0.01f, 2.8f, -1.9f },
    { 3.0f, 0.02f, 4.2f, 1.5f }, { 2.0f, -0.02f, -3.4f, 3.6f }, { -1.0f, 0.0f, -5.7f, 2.2f },
    { -3.0f, 0.03f, -2.2f, -4.4f }, { -0.5f, 0.01f, 0.6f, -6.1f }, { 0, 0, 0, 0 },
  };
  g_autofree guint8 *rgb = g_malloc ((gsize) FW * FH * 3);
  ThMouthTrackParams params;
  ThRect face = { 60, 20, 120, 180 }, mouth = { 96, 150, 48, 20 };
  g_autoptr (ThMouthReference) ref = NULL;
  g_autoptr (ThMouthTracker) tracker = NULL;
  g_autoptr (GError) error = NULL;
  float ident[6] = { 1, 0, 0, 0, 1, 0 }, refp[6];
  guint8 mouth_rgb[64 * 48 * 3];

  th_mouth_track_params_init (&params);
  /* the test face carries its texture all over: register all of it */
  params.register_from = 0.f;
  params.model = model;
  render_frame (ident, 0, rgb);
  ref = th_mouth_reference_new (&params, rgb, FW, FH, &face, &mouth, &error);
  ck_assert_msg (ref != NULL, "%s", error ? error->message : "");
  th_mouth_reference_placement (ref, refp);
  /* the window: 1.6 mouth widths wide around the mouth centre (120, 160) */
  {
    float px, py;
    th_affine_apply (refp, 32, 24, &px, &py);
    ck_assert_float_eq_tol (px, 120.f, 0.01f);
    ck_assert_float_eq_tol (py, 160.f, 0.01f);
    ck_assert_float_eq_tol (refp[0], 1.6f * 48 / 64, 1e-5f);
  }

  tracker = th_mouth_tracker_new (ref);
  for (guint f = 0; f < G_N_ELEMENTS (moves); f++) {
    float truth[6], motion[6], placement[6], expect[6], err = 0;
    double score;
    similarity (moves[f][0], 1 + (with_scale ? moves[f][1] : 0), moves[f][2], moves[f][3],
                truth);
    render_frame (truth, (float) (f * 5 % 13), rgb);
    ck_assert_msg (th_mouth_tracker_process (tracker, rgb, FW, FH, motion, placement,
                                             mouth_rgb, &score, &error),
                   "frame %u: %s", f, error ? error->message : "");
    ck_assert_double_gt (score, 0.9);
    /* the motion moves the face's points where the truth does */
    for (float y = 30; y <= 200; y += 34)
      for (float x = 70; x <= 170; x += 25) {
        float ex, ey, tx, ty;
        th_affine_apply (motion, x, y, &ex, &ey);
        th_affine_apply (truth, x, y, &tx, &ty);
        err = fmaxf (err, hypotf (ex - tx, ey - ty));
      }
    ck_assert_msg (err < 0.5f, "frame %u: motion off by %.3f px", f, err);
    /* the placement is the motion after the reference window */
    th_affine_compose (truth, refp, expect);
    for (float v = 0; v <= 48; v += 24)
      for (float u = 0; u <= 64; u += 32) {
        float ex, ey, tx, ty;
        th_affine_apply (placement, u, v, &ex, &ey);
        th_affine_apply (expect, u, v, &tx, &ty);
        ck_assert_msg (hypotf (ex - tx, ey - ty) < 0.5f, "frame %u: placement off", f);
      }
  }
}

START_TEST (test_track_affine)
{
  check_tracking (TH_MOTION_AFFINE, TRUE);
}
END_TEST

START_TEST (test_track_euclidean)
{
  check_tracking (TH_MOTION_EUCLIDEAN, FALSE);
}
END_TEST

START_TEST (test_extract)
{
  /* a pure shift by (10, 5): the extracted image is the frame's pixels */
  g_autofree guint8 *rgb = g_malloc ((gsize) FW * FH * 3);
  float p[6] = { 1, 0, 10, 0, 1, 5 };
  guint8 out[16 * 8 * 3];
  for (gsize i = 0; i < (gsize) FW * FH * 3; i++)
    rgb[i] = (guint8) (i * 7 % 251);
  ck_assert (th_mouth_extract (rgb, FW, FH, p, 16, 8, out, NULL));
  for (int y = 0; y < 8; y++)
    for (int x = 0; x < 16; x++)
      for (int c = 0; c < 3; c++)
        ck_assert_uint_eq (out[(y * 16 + x) * 3 + c], rgb[((y + 5) * FW + x + 10) * 3 + c]);
  p[2] = NAN;
  ck_assert (!th_mouth_extract (rgb, FW, FH, p, 16, 8, out, NULL));
}
END_TEST

/* The analysis smooths a clip's placements over time: a uniform motion is kept
 * away from the clip's ends, frame-to-frame registration noise is averaged out. */
START_TEST (test_smooth_placements)
{
  enum { N = 40 };
  float raw[N * 6], out[N * 6];
  double noise_in = 0, noise_out = 0;

  for (int i = 0; i < N; i++) {
    const float jitter = (i % 2 ? 0.4f : -0.4f);   /* the worst case: alternating */
    const float p[6] = { 1.03f, -0.1f, 130.f + 0.25f * i + jitter,
                         0.1f, 1.03f, 185.f - 0.1f * i };
    memcpy (raw + 6 * i, p, sizeof p);
  }
  th_analysis_smooth_placements (raw, N, 2.f, out);
  for (int i = 0; i < N; i++) {
    /* the constant parts stay exactly (up to rounding) */
    ck_assert_float_eq_tol (out[6 * i + 0], 1.03f, 1e-5f);
    ck_assert_float_eq_tol (out[6 * i + 1], -0.1f, 1e-5f);
    if (i >= 6 && i < N - 6) {
      /* the uniform motion: interior frames keep it */
      ck_assert_float_eq_tol (out[6 * i + 5], 185.f - 0.1f * i, 1e-3f);
      noise_in += fabs (raw[6 * i + 2] - (130.f + 0.25f * i));
      noise_out += fabs (out[6 * i + 2] - (130.f + 0.25f * i));
    }
  }
  ck_assert_msg (noise_out < 0.05 * noise_in, "jitter %.3f -> %.3f px per frame",
                 noise_in / (N - 12), noise_out / (N - 12));
  /* sigma 0: the placements as they are */
  th_analysis_smooth_placements (raw, N, 0.f, out);
  ck_assert_int_eq (memcmp (out, raw, sizeof raw), 0);
  /* one frame: itself */
  th_analysis_smooth_placements (raw, 1, 2.f, out);
  for (int c = 0; c < 6; c++)
    ck_assert_float_eq (out[c], raw[c]);
}
END_TEST

START_TEST (test_reference_invalid)
{
  g_autofree guint8 *rgb = g_malloc0 ((gsize) FW * FH * 3);
  ThRect face = { 60, 20, 120, 180 }, mouth = { 96, 150, 48, 20 }, off = { 500, 10, 40, 20 };
  g_autoptr (GError) error = NULL;
  ck_assert_ptr_null (th_mouth_reference_new (NULL, rgb, FW, FH, &face, &off, &error));
  ck_assert_error_matches (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID);
  g_clear_error (&error);
  /* a mouth at the top of the face leaves nothing rigid above it */
  mouth.y = 22;
  ck_assert_ptr_null (th_mouth_reference_new (NULL, rgb, FW, FH, &face, &mouth, &error));
  ck_assert_error_matches (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID);
}
END_TEST

static Suite *
mouth_suite (void)
{
  Suite *s = suite_create ("mouth");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 120);
  tcase_add_test (tc, test_eigen);
  tcase_add_test (tc, test_pca_variance_kept);
  tcase_add_test (tc, test_pca_gram);
  tcase_add_test (tc, test_geometry_opening);
  tcase_add_test (tc, test_geometry_teeth_and_closed);
  tcase_add_test (tc, test_track_affine);
  tcase_add_test (tc, test_track_euclidean);
  tcase_add_test (tc, test_extract);
  tcase_add_test (tc, test_reference_invalid);
  tcase_add_test (tc, test_smooth_placements);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (mouth_suite)
